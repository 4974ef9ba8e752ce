/* preview_internal.h - what the files of `uvtrace preview` share (built
 * only with -DUVT_WITH_GLFW=1; cli/preview.c says how the preview works):
 *
 *   cli/preview.c         the window: its size, drawing, the main loop and
 *                         the scripted runs (--frames, --keys, --until-done)
 *   cli/preview_render.c  the render thread, the lock it shares with the
 *                         window's thread, and the frames it hands over
 *   cli/preview_input.c   keys and mouse: what each command does to the view
 *   cli/preview_shot.c    files: S (save the shown frame) and --screenshot
 *                         (the window read back)
 */
#ifndef UVT_CLI_PREVIEW_INTERNAL_H
#define UVT_CLI_PREVIEW_INTERNAL_H

#include <pthread.h>

#include "cli.h"

/* GLFW's and the system's GL headers are not ours to keep -pedantic clean. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#if defined(__APPLE__)
#include <OpenGL/gl.h>
#else
#include <GL/gl.h>
#endif
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#ifndef GL_CLAMP_TO_EDGE
#define GL_CLAMP_TO_EDGE 0x812F /* OpenGL 1.2; Windows' gl.h stops at 1.1 */
#endif

/* ---- Settings ------------------------------------------------------------ */

enum { PV_KEEP = -1 }; /* filter or wrap "as in the scene" */

/* Everything a frame depends on. */
typedef struct pv_view {
    uvt_camera camera;
    int filter; /* PV_KEEP or a uvt_filter */
    int wrap;   /* PV_KEEP or a uvt_wrap, for u and v */
    uvt_aov aov;
    int spp;    /* target */
} pv_view;

/* Seconds on the monotonic clock, for --verbose and the step-0 timing. */
double pv_now(void);

/* ---- Frames: a rendered image and its display bytes ---------------------- */

typedef struct pv_frame {
    uvt_image image;     /* linear, as uvt_render wrote it (owned) */
    unsigned char *rgb;  /* width * height * 3 display codes, rows top to bottom */
    pv_view view;        /* what it shows */
    int spp;             /* samples of this frame */
    bool quick;          /* the reduced-size first frame */
    bool final;          /* the last step of its refinement */
    unsigned long gen;   /* the request it answers */
    double seconds;      /* render time */
} pv_frame;

/* Frees a frame and its buffers; NULL is fine. */
void pv_frame_free(pv_frame *f);

/* What an image rendered for aov becomes on its way to 8 bits, without
 * touching img: depth and lod go through cli_aov_to_8bit on a copy, made in
 * *copy (free it with uvt_image_free; it stays empty for the other AOVs),
 * and *use is set to the image to read (img or copy). False when the copy
 * cannot be allocated. */
bool pv_image_8bit(const uvt_image *img, uvt_aov aov, uvt_image *copy, const uvt_image **use);

/* ---- State shared by the two threads -------------------------------------- */

typedef struct pv_shared {
    pthread_mutex_t mutex;
    pthread_cond_t wake;   /* the render thread waits here for work */
    pv_view request;       /* the latest view asked for */
    unsigned long request_gen;
    bool quit;
    bool in_quick;         /* the render thread is on a step-0 frame */
    bool cancel;           /* read by uvt_render's workers through pv_cancelled */
    pv_frame *ready;       /* newest finished frame the UI has not taken */
    uvt_status error;      /* a render failure other than cancellation */
    int cancelled;         /* renders stopped by a change, for --verbose */
} pv_shared;

/* The render thread's own state. */
typedef struct pv_worker {
    pv_shared *sh;
    uvt_scene *scene;            /* its materials' samplers are set here */
    uvt_renderer *renderer;      /* its pyramids are updated between renders */
    uvt_sampler *scene_samplers; /* the samplers as loaded, one per material */
    int threads;
    int quick_div;               /* step 0 renders width / quick_div */
    bool verbose;
} pv_worker;

/* The shared state before the render thread starts (its mutex and wake
 * condition initialised, no request, no error), and after it ended. */
void pv_shared_init(pv_shared *sh);
void pv_shared_destroy(pv_shared *sh);

/* The render thread's body (pthread_create's start routine; arg is the
 * pv_worker): waits for a request, refines it step by step, hands each
 * frame over in sh->ready, and returns when sh->quit is set. */
void *pv_render_thread(void *arg);

/* Asks the render thread to stop (cancelling the render in flight) and
 * waits for it to end. */
void pv_render_stop(pv_shared *sh, pthread_t thread);

/* Takes the newest finished frame (NULL when there is none; the caller owns
 * it) and the render error since the last call (UVT_OK when none). */
pv_frame *pv_shared_take(pv_shared *sh, uvt_status *error);

/* ---- The window ---------------------------------------------------------- */

/* What the keys do (cli.h's cli_preview_cmd): the GLFW callbacks and
 * --keys both go through pv_command(). */
typedef struct pv_ui {
    GLFWwindow *win;
    pv_shared *sh;
    const cli_preview_args *po;
    pv_view view;              /* the current settings */
    uvt_camera home;           /* the scene's camera, for R */
    int scene_filter;          /* the scene's filter if all materials agree, else PV_KEEP */
    int scene_wrap;            /* the same for the wrap mode (u and v alike) */
    unsigned long gen;         /* of the latest request */
    pv_frame *shown;           /* on screen (owned) */
    GLuint tex;
    int tex_w, tex_h;          /* 0 until the first upload */
    bool dirty;                /* redraw needed */
    bool dragging_orbit, dragging_pan;
    double mouse_x, mouse_y;
    int frames_shown;          /* all frames, for --frames */
    int frames_this_gen;       /* frames of the latest request */
    bool done;                 /* the latest request's last frame is shown */
    int key_next;              /* index into po->keys */
    int save_count;
    char note[160];            /* a line for the title: "saved x.png" */
    double t_start;
    bool quit;
    int status;                /* exit status so far */
} pv_ui;

/* ui->view becomes the render thread's request: a new generation, the
 * render in flight cancelled (unless it is a step-0 frame), the UI's
 * per-request counters reset (cli/preview_render.c). */
void pv_request(pv_ui *ui);

/* The window's title: scene, filter, wrap, AOV, spp progress, the note and
 * the keys (cli/preview.c). */
void pv_update_title(pv_ui *ui);

/* Draws the shown frame into the back buffer (cli/preview.c). */
void pv_draw(pv_ui *ui);

/* Does what cmd says to ui->view and asks for the new view; S saves, Q
 * quits (cli/preview_input.c). */
void pv_command(pv_ui *ui, cli_preview_cmd cmd);

/* Sets the window's keyboard, mouse and scroll callbacks; the window's user
 * pointer is ui (cli/preview_input.c). */
void pv_input_attach(pv_ui *ui);

/* S: the shown frame through uvt_image_save with `uvtrace render`'s rules,
 * to -o or the next free uvtrace-preview-NNN file; a failure is reported,
 * noted in the title and makes the exit status 1 (cli/preview_shot.c). */
void pv_save(pv_ui *ui);

/* --screenshot: the back buffer, just drawn, written to path unchanged;
 * false (reported) on failure (cli/preview_shot.c). */
bool pv_screenshot(pv_ui *ui, const char *path);

#endif
