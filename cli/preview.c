/* preview.c - `uvtrace preview SCENE`: the scene in a window, refined while
 * the view stays still, with the pixels of `uvtrace render`.
 *
 * TWO THREADS. A render thread owns the scene and the renderer; the window's
 * thread (GLFW requires it to be the main thread) only polls events, uploads
 * finished frames as a texture and draws it on a full-window quad. They share
 * one small struct under a mutex (pv_shared):
 *   - the request: the view (camera, filter and wrap overrides, AOV, target
 *     spp) and a generation number, bumped by every change;
 *   - the cancel flag that uvt_render asks (pv_cancelled) before each 32 x 32 tile
 *     (render.h), set when the request changes, so work in flight stops
 *     within one tile;
 *   - the newest finished frame, handed over by pointer (the UI frees the
 *     one it replaces), with glfwPostEmptyEvent() to wake the UI.
 *
 * PROGRESSIVE REFINEMENT. For each request the render thread runs
 *   step 0   the camera at 1/d of the size (d = 4 at first, adapted between
 *            4 and 32 so that this frame takes ~10-40 ms), 1 spp: the first
 *            picture, shown magnified; it is never cancelled, so that a
 *            continuous drag still shows a new picture every few frames;
 *   step k   the full size at min(4^(k-1), target) spp: 1, 4, 16, ... target.
 * Every step is a whole uvt_render() with the options `uvtrace render`
 * uses, so the last frame at spp N is bit for bit `uvtrace render --spp N`
 * of the same camera (the samples depend only on pixel and sample index,
 * render.h), and its 8-bit display values are the codes the 8-bit writer
 * would put in a file: colour sRGB-encoded, the data AOVs raw, depth divided
 * by the largest depth (render_cmd.c's rules, imageio.h's rounding).
 *
 * FILTER AND WRAP. Each material owns a uvt_sampler. The render thread,
 * between two renders (never during one), sets every material's sampler to
 * the scene's own with the overrides applied (N/B/F: filter, W: wrap); the
 * scene's samplers are kept to go back to. A trilinear or EWA sampler needs
 * the texture's MIP pyramid for its wrap modes: the same thread then calls
 * uvt_renderer_update_textures (render.h), which builds the pyramids not
 * built yet (once each, kept for later switches), before the render.
 *
 * EXACT PIXELS ON SCREEN. The window's framebuffer is made the size of the
 * image when it fits on the monitor; the image is uploaded as an RGB8
 * texture (no GL sRGB conversion) and drawn with nearest magnification
 * when the scale is a whole number, so pixel (i, j) of the framebuffer is
 * image pixel (i, j). `--screenshot` reads the framebuffer back with
 * glReadPixels (whose rows run bottom to top, so they are flipped) and
 * writes the bytes unchanged (UVT_IO_RAW: no second sRGB encoding).
 *
 * The command line and --help are cli_preview_parse's (cli/args.c,
 * compiled in every build, so the fuzzer reaches it without GLFW). Without
 * GLFW (no -DUVT_WITH_GLFW=1) the command prints one line saying how to get
 * it and exits 1, whatever its arguments.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "preview.h"

#if defined(UVT_WITH_GLFW) && UVT_WITH_GLFW

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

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

static const char *const pv_filter_names[] = {"nearest", "bilinear", "trilinear", "ewa"};
static const char *const pv_wrap_names[] = {"repeat", "clamp", "mirror"};

static double pv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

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

static void pv_frame_free(pv_frame *f)
{
    if (!f) return;
    uvt_image_free(&f->image);
    free(f->rgb);
    free(f);
}

/* The largest finite value of an image (0 if none is > 0): the divisor of
 * `uvtrace render`'s 8-bit depth output. */
static float pv_max_finite(const uvt_image *img)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    float max = 0.0f;
    for (k = 0; k < n; k++)
        if (isfinite(img->data[k]) && img->data[k] > max) max = img->data[k];
    return max;
}

/* depth / max for finite depths when max > 0, else 0: render_cmd.c's rule. */
static float pv_depth_scaled(float d, float max)
{
    return (max > 0.0f && isfinite(d)) ? d / max : 0.0f;
}

/* The display codes of an image rendered for aov, as an 8-bit file of
 * `uvtrace render` would hold them. */
static void pv_encode(const uvt_image *img, uvt_aov aov, unsigned char *rgb)
{
    size_t p, n = (size_t)img->width * (size_t)img->height;
    int ch = img->channels, c;
    bool raw = aov != UVT_AOV_COLOR;
    float max = aov == UVT_AOV_DEPTH ? pv_max_finite(img) : 0.0f;
    for (p = 0; p < n; p++) {
        float lod[3];
        if (aov == UVT_AOV_LOD) cli_lod_color(img->data[p * (size_t)ch], lod);
        for (c = 0; c < 3; c++) {
            float v = img->data[p * (size_t)ch + (size_t)(c < ch ? c : ch - 1)];
            if (aov == UVT_AOV_DEPTH) v = pv_depth_scaled(v, max);
            if (aov == UVT_AOV_LOD) v = lod[c];
            rgb[p * 3 + (size_t)c] = uvt_quantize8(v, raw ? UVT_IO_RAW : 0u);
        }
    }
}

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

/* uvt_render_options.cancelled: called from uvt_render's workers, so the
 * flag (written by the UI thread) is read under the mutex that guards it. */
static bool pv_cancelled(void *user)
{
    pv_shared *sh = (pv_shared *)user;
    bool c;
    pthread_mutex_lock(&sh->mutex);
    c = sh->cancel;
    pthread_mutex_unlock(&sh->mutex);
    return c;
}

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

/* Every material's sampler = the scene's own with the overrides applied. */
static void pv_apply_samplers(pv_worker *w, int filter, int wrap)
{
    size_t i;
    for (i = 0; i < w->scene->n_materials; i++) {
        uvt_sampler s = w->scene_samplers[i];
        if (filter != PV_KEEP) s.filter = (uvt_filter)filter;
        if (wrap != PV_KEEP) s.wrap_u = s.wrap_v = (uvt_wrap)wrap;
        w->scene->materials[i].sampler = s;
    }
}

/* Step `step` of the refinement of view v: the camera and spp to render,
 * and whether it is the last step. */
static void pv_plan(const pv_view *v, int step, int quick_div, uvt_camera *cam, int *spp,
                    bool *last)
{
    *cam = v->camera;
    if (step == 0) {
        cam->width = v->camera.width / quick_div > 0 ? v->camera.width / quick_div : 1;
        cam->height = v->camera.height / quick_div > 0 ? v->camera.height / quick_div : 1;
        *spp = 1;
        *last = false;
    } else {
        long s = 1;
        int k;
        for (k = 1; k < step && s < v->spp; k++) s *= 4;
        *spp = s < v->spp ? (int)s : v->spp;
        *last = *spp >= v->spp;
    }
}

static void *pv_render_thread(void *arg)
{
    pv_worker *w = (pv_worker *)arg;
    pv_shared *sh = w->sh;
    pv_view job;
    unsigned long gen = 0;
    int step = 0;
    bool finished = true; /* nothing to do until the first request */

    memset(&job, 0, sizeof job);
    pthread_mutex_lock(&sh->mutex);
    for (;;) {
        uvt_camera cam;
        uvt_render_options opt;
        uvt_image img = {0, 0, 0, NULL};
        uvt_status st;
        pv_frame *f = NULL;
        int spp;
        bool last, quick;
        double t0, secs;

        while (!sh->quit && sh->request_gen == gen && finished)
            pthread_cond_wait(&sh->wake, &sh->mutex);
        if (sh->quit) break;
        if (sh->request_gen != gen) {
            job = sh->request;
            gen = sh->request_gen;
            step = 0;
            finished = false;
            sh->cancel = false;
        }
        quick = step == 0;
        sh->in_quick = quick;
        pthread_mutex_unlock(&sh->mutex);

        pv_apply_samplers(w, job.filter, job.wrap);
        st = uvt_renderer_update_textures(w->renderer);
        pv_plan(&job, step, w->quick_div, &cam, &spp, &last);
        uvt_render_options_init(&opt);
        opt.spp = spp;
        opt.threads = w->threads;
        opt.aov = job.aov;
        opt.cancelled = quick ? NULL : pv_cancelled;
        opt.cancel_user = sh;
        t0 = pv_now();
        if (st == UVT_OK) st = uvt_render(w->renderer, &cam, &opt, &img);
        secs = pv_now() - t0;
        if (st == UVT_OK) {
            f = (pv_frame *)calloc(1, sizeof *f);
            if (f) f->rgb = (unsigned char *)malloc((size_t)img.width * (size_t)img.height * 3);
            if (!f || !f->rgb) {
                pv_frame_free(f);
                f = NULL;
                uvt_image_free(&img);
                st = UVT_ERR_NOMEM;
            } else {
                pv_encode(&img, job.aov, f->rgb);
                f->image = img;
                f->view = job;
                f->spp = spp;
                f->quick = quick;
                f->final = last;
                f->gen = gen;
                f->seconds = secs;
            }
        }
        if (w->verbose && st == UVT_OK)
            fprintf(stderr, "preview: rendered %dx%d, %d spp, %s in %.3f s\n", cam.width, cam.height,
                    spp, uvt_aov_name(job.aov), secs);
        if (quick && st == UVT_OK) {
            /* Aim step 0 at 10-40 ms: a drag then shows a new picture at
             * least every few display frames. */
            if (secs > 0.04 && w->quick_div < 32) w->quick_div *= 2;
            else if (secs < 0.01 && w->quick_div > 4) w->quick_div /= 2;
        }

        pthread_mutex_lock(&sh->mutex);
        sh->in_quick = false;
        if (st == UVT_OK && (gen == sh->request_gen || quick)) {
            /* A stale quick frame is still shown: feedback during a drag. */
            pv_frame_free(sh->ready);
            sh->ready = f;
            f = NULL;
            if (gen == sh->request_gen) {
                step++;
                finished = last;
            }
            glfwPostEmptyEvent();
        } else if (st == UVT_OK || st == UVT_ERR_CANCELLED) {
            sh->cancelled++;
            if (w->verbose)
                fprintf(stderr, "preview: cancelled the %dx%d %d spp render (view changed)\n",
                        cam.width, cam.height, spp);
        } else {
            sh->error = st;
            finished = true;
            glfwPostEmptyEvent();
        }
        pv_frame_free(f);
    }
    pthread_mutex_unlock(&sh->mutex);
    return NULL;
}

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

static volatile sig_atomic_t pv_interrupted;

static void pv_on_signal(int sig)
{
    (void)sig;
    pv_interrupted = 1;
}

static void pv_request(pv_ui *ui)
{
    pv_shared *sh = ui->sh;
    pthread_mutex_lock(&sh->mutex);
    sh->request = ui->view;
    sh->request_gen = ++ui->gen;
    if (!sh->in_quick) sh->cancel = true; /* step 0 finishes: a drag keeps its feedback */
    pthread_cond_signal(&sh->wake);
    pthread_mutex_unlock(&sh->mutex);
    ui->done = false;
    ui->frames_this_gen = 0;
    ui->note[0] = '\0';
}

static void pv_update_title(pv_ui *ui)
{
    char title[512], filt[32], wrap[32], spp[48];
    const char *name = strrchr(ui->po->scene, '/');
    name = name ? name + 1 : ui->po->scene;

    if (ui->view.filter != PV_KEEP)
        snprintf(filt, sizeof filt, "%s", pv_filter_names[ui->view.filter]);
    else if (ui->scene_filter != PV_KEEP)
        snprintf(filt, sizeof filt, "%s (scene)", pv_filter_names[ui->scene_filter]);
    else
        snprintf(filt, sizeof filt, "as scene");
    if (ui->view.wrap != PV_KEEP)
        snprintf(wrap, sizeof wrap, "%s", pv_wrap_names[ui->view.wrap]);
    else if (ui->scene_wrap != PV_KEEP)
        snprintf(wrap, sizeof wrap, "%s (scene)", pv_wrap_names[ui->scene_wrap]);
    else
        snprintf(wrap, sizeof wrap, "as scene");
    if (!ui->shown || ui->shown->gen != ui->gen)
        snprintf(spp, sizeof spp, "0/%d spp", ui->view.spp);
    else if (ui->shown->quick)
        snprintf(spp, sizeof spp, "1/%d spp at 1/%d size", ui->view.spp,
                 ui->view.camera.width / (ui->shown->image.width > 0 ? ui->shown->image.width : 1));
    else
        snprintf(spp, sizeof spp, "%d/%d spp%s", ui->shown->spp, ui->view.spp,
                 ui->shown->final ? " done" : "");
    snprintf(title, sizeof title,
             "uvtrace preview %s | filter %s | wrap %s | aov %s | %s%s%s | "
             "N/B/F filter, W wrap, A aov, +/- spp, R reset, S save, Q quit",
             name, filt, wrap, uvt_aov_name(ui->view.aov), spp, ui->note[0] ? " | " : "", ui->note);
    glfwSetWindowTitle(ui->win, title);
}

/* A failed uvt_image_save, with the writer's message: "x.png: ...". */
static void pv_report_save(const char *path, const uvt_diag *diag, uvt_status st)
{
    char msg[1024];
    if (diag->file[0] != '\0')
        cli_error("%s", uvt_diag_format(diag, msg, sizeof msg));
    else
        cli_error("%s: %s", path, diag->message[0] ? diag->message : uvt_strerror(st));
}

/* The next free uvtrace-preview-NNN.EXT in the current folder. */
static void pv_default_save_name(pv_ui *ui, char *buf, size_t size)
{
    const char *ext = uvt_imageio_has_oiio() ? "png" : "ppm";
    do {
        ui->save_count++;
        snprintf(buf, size, "uvtrace-preview-%03d.%s", ui->save_count, ext);
    } while (access(buf, F_OK) == 0 && ui->save_count < 100000);
}

/* S: the shown frame through uvt_image_save with `uvtrace render`'s rules:
 * colour sRGB, the data AOVs raw, 8-bit depth and lod through
 * cli_aov_to_8bit. */
static void pv_save(pv_ui *ui)
{
    char path[4096];
    uvt_image copy = {0, 0, 0, NULL};
    const uvt_image *img;
    const pv_frame *f = ui->shown;
    uvt_diag diag;
    uvt_status st;
    unsigned flags;

    if (!f) {
        cli_error("preview: nothing to save yet");
        return;
    }
    if (ui->po->output)
        snprintf(path, sizeof path, "%s", ui->po->output);
    else
        pv_default_save_name(ui, path, sizeof path);
    img = &f->image;
    flags = f->view.aov == UVT_AOV_COLOR ? 0u : UVT_IO_RAW;
    if ((f->view.aov == UVT_AOV_DEPTH || f->view.aov == UVT_AOV_LOD) && !cli_path_is_float(path)) {
        size_t bytes = (size_t)img->width * (size_t)img->height * (size_t)img->channels * sizeof(float);
        if (uvt_image_new(&copy, img->width, img->height, img->channels) != UVT_OK) {
            cli_error("preview: out of memory");
            ui->status = CLI_EXIT_FAIL;
            return;
        }
        memcpy(copy.data, img->data, bytes);
        cli_aov_to_8bit(&copy, f->view.aov);
        img = &copy;
    }
    memset(&diag, 0, sizeof diag);
    st = uvt_image_save(path, img, flags, &diag);
    uvt_image_free(&copy);
    if (st != UVT_OK) {
        pv_report_save(path, &diag, st);
        snprintf(ui->note, sizeof ui->note, "save failed");
        ui->status = CLI_EXIT_FAIL;
        return;
    }
    fprintf(stderr, "uvtrace: saved %s: %dx%d, %d spp, %s%s\n", path, f->image.width,
            f->image.height, f->spp, uvt_aov_name(f->view.aov),
            f->quick ? " (the reduced first frame)" : "");
    snprintf(ui->note, sizeof ui->note, "saved %.120s", path);
}

/* Rodrigues' rotation of v about the unit axis k by angle a (radians):
 * v cos a + (k x v) sin a + k (k . v)(1 - cos a).
 * <1 0 0> about <0 1 0> by pi/2 -> <0 0 -1>. */
static uvt_vec3 pv_rotate(uvt_vec3 v, uvt_vec3 k, double a)
{
    uvt_real c = (uvt_real)cos(a), s = (uvt_real)sin(a);
    return uvt_v3_add(uvt_v3_add(uvt_v3_scale(v, c), uvt_v3_scale(uvt_v3_cross(k, v), s)),
                      uvt_v3_scale(k, uvt_v3_dot(k, v) * (1 - c)));
}

/* Orbit the eye about look_at: yaw radians about the camera's up axis, then
 * pitch radians about its right axis, keeping the eye between 1 degree of
 * either pole of the up axis. Positive yaw moves the eye to the right of the
 * view, positive pitch moves it down. */
static void pv_orbit(uvt_camera *cam, double yaw, double pitch)
{
    uvt_vec3 up = uvt_v3_normalize(cam->up);
    uvt_vec3 o = uvt_v3_sub(cam->eye, cam->look_at);
    uvt_vec3 r;
    double len = (double)uvt_v3_length(o), polar, lim = 3.14159265358979323846 / 180.0;
    if (!(len > 0) || uvt_v3_is_zero(up)) return;
    o = pv_rotate(o, up, -yaw);
    polar = acos(fmax(-1.0, fmin(1.0, (double)uvt_v3_dot(o, up) / len)));
    if (polar + pitch > 3.14159265358979323846 - lim) pitch = 3.14159265358979323846 - lim - polar;
    if (polar + pitch < lim) pitch = lim - polar;
    r = uvt_v3_cross(uvt_v3_neg(o), up); /* w x up, w the view direction */
    if (uvt_v3_length(r) > 0) o = pv_rotate(o, uvt_v3_normalize(r), -pitch);
    cam->eye = uvt_v3_add(cam->look_at, o);
}

/* Pan by (dx, dy) window units, of a window `height` units high: the point
 * at look_at's depth follows the pointer. */
static void pv_pan(uvt_camera *cam, double dx, double dy, double height)
{
    uvt_vec3 o = uvt_v3_sub(cam->eye, cam->look_at);
    uvt_vec3 w = uvt_v3_normalize(uvt_v3_neg(o));
    uvt_vec3 r = uvt_v3_normalize(uvt_v3_cross(w, cam->up));
    uvt_vec3 s = uvt_v3_cross(r, w);
    double per = 2.0 * (double)uvt_v3_length(o) *
                 tan((double)cam->vfov_deg * 3.14159265358979323846 / 360.0) /
                 (height > 1 ? height : 1);
    uvt_vec3 d = uvt_v3_add(uvt_v3_scale(r, (uvt_real)(-dx * per)), uvt_v3_scale(s, (uvt_real)(dy * per)));
    cam->eye = uvt_v3_add(cam->eye, d);
    cam->look_at = uvt_v3_add(cam->look_at, d);
}

/* Zoom: the eye moves to factor times its distance from look_at. */
static void pv_zoom(uvt_camera *cam, double factor)
{
    uvt_vec3 o = uvt_v3_scale(uvt_v3_sub(cam->eye, cam->look_at), (uvt_real)factor);
    if (uvt_v3_length(o) > 1e-4) cam->eye = uvt_v3_add(cam->look_at, o);
}

static void pv_command(pv_ui *ui, cli_preview_cmd cmd)
{
    const double step = 10.0 * 3.14159265358979323846 / 180.0;
    pv_view *v = &ui->view;
    switch (cmd) {
    case CLI_PREVIEW_NONE: return;
    case CLI_PREVIEW_NEAREST: v->filter = UVT_FILTER_NEAREST; break;
    case CLI_PREVIEW_BILINEAR: v->filter = UVT_FILTER_BILINEAR; break;
    case CLI_PREVIEW_FILTER_NEXT: {
        /* nearest -> bilinear -> trilinear -> ewa -> nearest, from the
         * filter now shown (the scene's, when not overridden and uniform) */
        int cur = v->filter != PV_KEEP ? v->filter : ui->scene_filter;
        v->filter = cur == PV_KEEP ? UVT_FILTER_NEAREST : (cur + 1) % 4;
        break;
    }
    case CLI_PREVIEW_WRAP_NEXT: {
        /* repeat -> clamp -> mirror, then back to the scene's own; when the
         * scene uses one mode X everywhere the cycle is X+1, X+2, scene (X). */
        int next = (v->wrap + 1) % 3;
        if (v->wrap == PV_KEEP)
            v->wrap = ui->scene_wrap == PV_KEEP ? UVT_WRAP_REPEAT : (ui->scene_wrap + 1) % 3;
        else if (ui->scene_wrap == PV_KEEP ? v->wrap == UVT_WRAP_MIRROR : next == ui->scene_wrap)
            v->wrap = PV_KEEP;
        else
            v->wrap = next;
        break;
    }
    case CLI_PREVIEW_AOV_NEXT: v->aov = (uvt_aov)(((int)v->aov + 1) % 6); break;
    case CLI_PREVIEW_AOV_PREV: v->aov = (uvt_aov)(((int)v->aov + 5) % 6); break;
    case CLI_PREVIEW_SPP_UP:
        if (v->spp >= UVT_RENDER_MAX_SPP) return;
        v->spp = v->spp * 2 < UVT_RENDER_MAX_SPP ? v->spp * 2 : UVT_RENDER_MAX_SPP;
        break;
    case CLI_PREVIEW_SPP_DOWN:
        if (v->spp <= 1) return;
        v->spp /= 2;
        break;
    case CLI_PREVIEW_RESET: v->camera = ui->home; break;
    case CLI_PREVIEW_SAVE:
        pv_save(ui);
        pv_update_title(ui);
        return;
    case CLI_PREVIEW_QUIT: ui->quit = true; return;
    case CLI_PREVIEW_ORBIT_LEFT: pv_orbit(&v->camera, step, 0); break;
    case CLI_PREVIEW_ORBIT_RIGHT: pv_orbit(&v->camera, -step, 0); break;
    case CLI_PREVIEW_ORBIT_UP: pv_orbit(&v->camera, 0, step); break;
    case CLI_PREVIEW_ORBIT_DOWN: pv_orbit(&v->camera, 0, -step); break;
    case CLI_PREVIEW_ZOOM_IN: pv_zoom(&v->camera, 1.0 / 1.25); break;
    case CLI_PREVIEW_ZOOM_OUT: pv_zoom(&v->camera, 1.25); break;
    }
    pv_request(ui);
    pv_update_title(ui);
}

/* Keys that type no character. */
static cli_preview_cmd pv_key_command(int key)
{
    switch (key) {
    case GLFW_KEY_ESCAPE: return CLI_PREVIEW_QUIT;
    case GLFW_KEY_LEFT: return CLI_PREVIEW_ORBIT_LEFT;
    case GLFW_KEY_RIGHT: return CLI_PREVIEW_ORBIT_RIGHT;
    case GLFW_KEY_UP: return CLI_PREVIEW_ORBIT_UP;
    case GLFW_KEY_DOWN: return CLI_PREVIEW_ORBIT_DOWN;
    case GLFW_KEY_PAGE_UP: return CLI_PREVIEW_ZOOM_IN;
    case GLFW_KEY_PAGE_DOWN: return CLI_PREVIEW_ZOOM_OUT;
    default: return CLI_PREVIEW_NONE;
    }
}

static void pv_on_char(GLFWwindow *win, unsigned int ch)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    pv_command(ui, cli_preview_char_command(ch));
}

static void pv_on_key(GLFWwindow *win, int key, int scancode, int action, int mods)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    (void)scancode;
    (void)mods;
    if (action == GLFW_PRESS || action == GLFW_REPEAT) pv_command(ui, pv_key_command(key));
}

static void pv_on_button(GLFWwindow *win, int button, int action, int mods)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    if (action == GLFW_PRESS) {
        glfwGetCursorPos(win, &ui->mouse_x, &ui->mouse_y);
        if (button == GLFW_MOUSE_BUTTON_LEFT && !(mods & GLFW_MOD_SHIFT))
            ui->dragging_orbit = true;
        else if (button == GLFW_MOUSE_BUTTON_LEFT || button == GLFW_MOUSE_BUTTON_RIGHT ||
                 button == GLFW_MOUSE_BUTTON_MIDDLE)
            ui->dragging_pan = true;
    } else if (action == GLFW_RELEASE) {
        ui->dragging_orbit = ui->dragging_pan = false;
    }
}

static void pv_on_cursor(GLFWwindow *win, double x, double y)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    double dx = x - ui->mouse_x, dy = y - ui->mouse_y;
    int ww, wh;
    ui->mouse_x = x;
    ui->mouse_y = y;
    if (!ui->dragging_orbit && !ui->dragging_pan) return;
    if (dx == 0 && dy == 0) return;
    glfwGetWindowSize(win, &ww, &wh);
    if (ui->dragging_orbit) {
        /* Half a turn per window width, the same rate vertically. */
        double per = 3.14159265358979323846 / (ww > 1 ? ww : 1);
        pv_orbit(&ui->view.camera, -dx * per, -dy * per);
    } else {
        pv_pan(&ui->view.camera, dx, dy, wh);
    }
    pv_request(ui);
    pv_update_title(ui);
}

static void pv_on_scroll(GLFWwindow *win, double xoff, double yoff)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    (void)xoff;
    if (yoff == 0) return;
    pv_zoom(&ui->view.camera, pow(0.9, yoff));
    pv_request(ui);
    pv_update_title(ui);
}

static void pv_draw(pv_ui *ui);

/* The window needs its contents again (exposed, resized): draw at once, since
 * some systems run no event loop of ours while a window is being resized. */
static void pv_on_damage(GLFWwindow *win)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    pv_draw(ui);
    glfwSwapBuffers(win);
    ui->dirty = false;
}

static void pv_on_fb_size(GLFWwindow *win, int w, int h)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    (void)w;
    (void)h;
    ui->dirty = true;
}

static void pv_upload(pv_ui *ui)
{
    const pv_frame *f = ui->shown;
    glBindTexture(GL_TEXTURE_2D, ui->tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (f->image.width != ui->tex_w || f->image.height != ui->tex_h) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, f->image.width, f->image.height, 0, GL_RGB,
                     GL_UNSIGNED_BYTE, f->rgb);
        ui->tex_w = f->image.width;
        ui->tex_h = f->image.height;
    } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, f->image.width, f->image.height, GL_RGB,
                        GL_UNSIGNED_BYTE, f->rgb);
    }
}

/* The image, aspect kept, as large as the framebuffer allows, centred. */
static void pv_draw(pv_ui *ui)
{
    int fw, fh;
    glfwGetFramebufferSize(ui->win, &fw, &fh);
    glViewport(0, 0, fw, fh);
    glClearColor(0.12f, 0.12f, 0.12f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (ui->shown && ui->tex_w > 0 && fw > 0 && fh > 0) {
        double W = ui->shown->view.camera.width, H = ui->shown->view.camera.height;
        double scale = fmin(fw / W, fh / H);
        int dw = (int)(W * scale + 0.5), dh = (int)(H * scale + 0.5);
        bool whole = dw % ui->tex_w == 0 && dh % ui->tex_h == 0;
        if (dw < 1) dw = 1;
        if (dh < 1) dh = 1;
        glViewport((fw - dw) / 2, (fh - dh) / 2, dw, dh);
        glMatrixMode(GL_PROJECTION);
        glLoadIdentity();
        glMatrixMode(GL_MODELVIEW);
        glLoadIdentity();
        glBindTexture(GL_TEXTURE_2D, ui->tex);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, whole ? GL_NEAREST : GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, dw >= ui->tex_w ? GL_NEAREST : GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
        glEnable(GL_TEXTURE_2D);
        /* Texture row 0 is the image's top row, so t = 0 goes on top. */
        glBegin(GL_QUADS);
        glTexCoord2f(0.0f, 1.0f);
        glVertex2f(-1.0f, -1.0f);
        glTexCoord2f(1.0f, 1.0f);
        glVertex2f(1.0f, -1.0f);
        glTexCoord2f(1.0f, 0.0f);
        glVertex2f(1.0f, 1.0f);
        glTexCoord2f(0.0f, 0.0f);
        glVertex2f(-1.0f, 1.0f);
        glEnd();
        glDisable(GL_TEXTURE_2D);
    }
}

/* Reads the back buffer (just drawn, not yet swapped) and writes it,
 * rows flipped to top-first, each byte k as k / 255 with UVT_IO_RAW so the
 * writer stores k again. */
static bool pv_screenshot(pv_ui *ui, const char *path)
{
    int fw, fh, x, y, c;
    unsigned char *bytes;
    uvt_image img;
    uvt_diag diag;
    uvt_status st;
    GLenum err;

    glfwGetFramebufferSize(ui->win, &fw, &fh);
    if (fw < 1 || fh < 1) {
        cli_error("preview: --screenshot: the window has no pixels (%dx%d)", fw, fh);
        return false;
    }
    bytes = (unsigned char *)malloc((size_t)fw * (size_t)fh * 3);
    if (!bytes || uvt_image_new(&img, fw, fh, 3) != UVT_OK) {
        free(bytes);
        cli_error("preview: out of memory");
        return false;
    }
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, bytes);
    if ((err = glGetError()) != GL_NO_ERROR) {
        cli_error("preview: --screenshot: glReadPixels failed (OpenGL error 0x%x)", (unsigned)err);
        free(bytes);
        uvt_image_free(&img);
        return false;
    }
    for (y = 0; y < fh; y++)
        for (x = 0; x < fw; x++)
            for (c = 0; c < 3; c++)
                uvt_image_texel(&img, x, y)[c] =
                    (float)bytes[((size_t)(fh - 1 - y) * (size_t)fw + (size_t)x) * 3 + (size_t)c] / 255.0f;
    free(bytes);
    memset(&diag, 0, sizeof diag);
    st = uvt_image_save(path, &img, UVT_IO_RAW, &diag);
    uvt_image_free(&img);
    if (st != UVT_OK) {
        pv_report_save(path, &diag, st);
        return false;
    }
    if (ui->po->verbose) fprintf(stderr, "preview: screenshot %s: %dx%d\n", path, fw, fh);
    return true;
}

/* Takes the newest frame from the render thread, if any. */
static void pv_take_frame(pv_ui *ui)
{
    pv_frame *f;
    uvt_status err;
    pthread_mutex_lock(&ui->sh->mutex);
    f = ui->sh->ready;
    ui->sh->ready = NULL;
    err = ui->sh->error;
    ui->sh->error = UVT_OK;
    pthread_mutex_unlock(&ui->sh->mutex);
    if (err != UVT_OK) {
        cli_error("preview: %s: render failed: %s", ui->po->scene, uvt_strerror(err));
        ui->status = CLI_EXIT_FAIL;
        ui->quit = true;
    }
    if (!f) return;
    pv_frame_free(ui->shown);
    ui->shown = f;
    pv_upload(ui);
    ui->frames_shown++;
    if (f->gen == ui->gen) {
        ui->frames_this_gen++;
        ui->done = f->final;
    }
    ui->dirty = true;
    if (ui->po->verbose)
        fprintf(stderr, "preview: frame %d: %dx%d, %d spp, %s, rendered in %.3f s, %.3f s after start%s%s\n",
                ui->frames_shown, f->image.width, f->image.height, f->spp, uvt_aov_name(f->view.aov),
                f->seconds, pv_now() - ui->t_start, f->gen != ui->gen ? " (stale)" : "",
                f->final ? " (done)" : "");
    pv_update_title(ui);
}

/* --frames, --until-done and --keys: what a script does after each wake. */
static void pv_script_step(pv_ui *ui)
{
    const cli_preview_args *po = ui->po;
    if (ui->key_next < po->n_keys) {
        const cli_preview_key *k = &po->keys[ui->key_next];
        if (k->immediate ? ui->frames_this_gen > 0 : ui->done) {
            ui->key_next++;
            pv_command(ui, k->cmd);
        }
    } else if (po->until_done && ui->done) {
        ui->quit = true;
    }
    if (po->frames > 0 && ui->frames_shown >= po->frames) ui->quit = true;
}

/* The filter (which == 0) or wrap mode (1) shared by every material, or
 * PV_KEEP when they differ or there is no material. */
static int pv_uniform(const uvt_sampler *s, size_t n, int which)
{
    size_t i;
    int mode = PV_KEEP;
    for (i = 0; i < n; i++) {
        int m = which == 0 ? (int)s[i].filter : (int)s[i].wrap_u;
        if (which == 1 && s[i].wrap_v != s[i].wrap_u) return PV_KEEP;
        if (i == 0) mode = m;
        else if (m != mode) return PV_KEEP;
    }
    return mode;
}

/* The window size: the image's, scaled down to fit 90 % of the monitor. */
static void pv_window_size(int W, int H, int *ww, int *wh)
{
    int mw = 1280, mh = 1024;
    double s = 1.0;
    GLFWmonitor *mon = glfwGetPrimaryMonitor();
    const GLFWvidmode *mode = mon ? glfwGetVideoMode(mon) : NULL;
    if (mode && mode->width > 0 && mode->height > 0) {
        mw = mode->width * 9 / 10;
        mh = mode->height * 9 / 10;
    }
    if (W > mw) s = (double)mw / W;
    if (H * s > mh) s = (double)mh / H;
    *ww = (int)(W * s) > 0 ? (int)(W * s) : 1;
    *wh = (int)(H * s) > 0 ? (int)(H * s) : 1;
}

int uvt_cli_preview(int argc, char **argv)
{
    cli_preview_args po;
    pv_shared sh;
    pv_worker worker;
    pv_ui ui;
    uvt_scene scene;
    uvt_renderer *renderer = NULL;
    uvt_diag diag;
    uvt_status st;
    pthread_t thread;
    struct sigaction sa;
    char msg[1024];
    const char *gl_err = NULL;
    int rc, thread_rc = -1, ww = 1, wh = 1;
    GLint max_tex = 0;
    size_t i;
    double t_start = pv_now();

    rc = cli_preview_parse(argc - 1, argv + 1, &po);
    if (rc >= 0) {
        cli_preview_args_free(&po);
        return rc;
    }

    memset(&diag, 0, sizeof diag);
    st = uvt_scene_load(po.scene, &scene, &diag);
    if (st != UVT_OK) {
        if (diag.file[0] == '\0') snprintf(diag.file, sizeof diag.file, "%s", po.scene);
        if (diag.message[0] == '\0') snprintf(diag.message, sizeof diag.message, "%s", uvt_strerror(st));
        cli_error("%s", uvt_diag_format(&diag, msg, sizeof msg));
        cli_preview_args_free(&po);
        return CLI_EXIT_FAIL;
    }
    st = uvt_renderer_new(&scene, &renderer);
    if (st != UVT_OK) {
        cli_error("%s: cannot prepare the scene: %s", po.scene, uvt_strerror(st));
        uvt_scene_free(&scene);
        cli_preview_args_free(&po);
        return CLI_EXIT_FAIL;
    }

    memset(&worker, 0, sizeof worker);
    worker.scene_samplers = (uvt_sampler *)malloc((scene.n_materials ? scene.n_materials : 1) * sizeof(uvt_sampler));
    if (!worker.scene_samplers) {
        cli_error("out of memory");
        uvt_renderer_free(renderer);
        uvt_scene_free(&scene);
        cli_preview_args_free(&po);
        return CLI_EXIT_FAIL;
    }
    for (i = 0; i < scene.n_materials; i++) worker.scene_samplers[i] = scene.materials[i].sampler;

    memset(&ui, 0, sizeof ui);
    ui.po = &po;
    ui.t_start = t_start;
    ui.status = CLI_EXIT_OK;
    ui.home = scene.camera;
    if (po.width > 0) {
        ui.home.width = po.width;
        ui.home.height = po.height;
    }
    ui.view.camera = ui.home;
    ui.view.filter = PV_KEEP;
    ui.view.wrap = PV_KEEP;
    ui.view.aov = po.aov;
    ui.view.spp = po.spp;
    ui.scene_filter = pv_uniform(worker.scene_samplers, scene.n_materials, 0);
    ui.scene_wrap = pv_uniform(worker.scene_samplers, scene.n_materials, 1);

    if (!glfwInit()) {
        glfwGetError(&gl_err);
        cli_error("preview: cannot open a window: %s (run it on a desktop, or under "
                  "xvfb-run for --screenshot)", gl_err ? gl_err : "GLFW failed to start");
        free(worker.scene_samplers);
        uvt_renderer_free(renderer);
        uvt_scene_free(&scene);
        cli_preview_args_free(&po);
        return CLI_EXIT_FAIL;
    }

    /* The render thread starts before the window is made (which takes
     * ~0.2 s with Mesa), so the first frame is ready when the window is. */
    memset(&sh, 0, sizeof sh);
    pthread_mutex_init(&sh.mutex, NULL);
    pthread_cond_init(&sh.wake, NULL);
    sh.error = UVT_OK;
    ui.sh = &sh;
    worker.sh = &sh;
    worker.scene = &scene;
    worker.renderer = renderer;
    worker.threads = po.threads;
    worker.quick_div = 4;
    worker.verbose = po.verbose;
    thread_rc = pthread_create(&thread, NULL, pv_render_thread, &worker);
    if (thread_rc != 0) {
        cli_error("preview: cannot start the render thread: %s", strerror(thread_rc));
        ui.status = CLI_EXIT_FAIL;
        goto done;
    }
    pv_request(&ui);

    pv_window_size(ui.home.width, ui.home.height, &ww, &wh);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    ui.win = glfwCreateWindow(ww, wh, "uvtrace preview", NULL, NULL);
    if (!ui.win) {
        glfwGetError(&gl_err);
        cli_error("preview: cannot open a window: %s", gl_err ? gl_err : "unknown GLFW error");
        ui.status = CLI_EXIT_FAIL;
        goto done;
    }
    glfwMakeContextCurrent(ui.win);
    glfwSwapInterval(1);
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_tex);
    if (max_tex > 0 && (ui.home.width > max_tex || ui.home.height > max_tex)) {
        cli_error("preview: the image (%dx%d) exceeds this OpenGL's largest texture (%d); use --size",
                  ui.home.width, ui.home.height, (int)max_tex);
        ui.status = CLI_EXIT_FAIL;
        goto done;
    }
    glGenTextures(1, &ui.tex);
    if (po.resize_w > 0) glfwSetWindowSize(ui.win, po.resize_w, po.resize_h);
    glfwSetWindowUserPointer(ui.win, &ui);
    glfwSetKeyCallback(ui.win, pv_on_key);
    glfwSetCharCallback(ui.win, pv_on_char);
    glfwSetMouseButtonCallback(ui.win, pv_on_button);
    glfwSetCursorPosCallback(ui.win, pv_on_cursor);
    glfwSetScrollCallback(ui.win, pv_on_scroll);
    glfwSetWindowRefreshCallback(ui.win, pv_on_damage);
    glfwSetFramebufferSizeCallback(ui.win, pv_on_fb_size);
    if (po.verbose) {
        int fw, fh;
        glfwGetFramebufferSize(ui.win, &fw, &fh);
        fprintf(stderr, "preview: window %dx%d (framebuffer %dx%d), OpenGL %s (%s), %.3f s after start\n",
                ww, wh, fw, fh, (const char *)glGetString(GL_VERSION),
                (const char *)glGetString(GL_RENDERER), pv_now() - t_start);
    }

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = pv_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    pv_update_title(&ui);
    ui.dirty = true;
    while (!ui.quit) {
        if (ui.dirty) {
            pv_draw(&ui);
            glfwSwapBuffers(ui.win);
            ui.dirty = false;
        }
        glfwWaitEventsTimeout(0.1);
        if (glfwWindowShouldClose(ui.win)) ui.quit = true;
        if (pv_interrupted) {
            ui.quit = true;
            if (po.frames > 0 || po.until_done) {
                cli_error("preview: interrupted");
                ui.status = CLI_EXIT_FAIL;
            }
        }
        pv_take_frame(&ui);
        if (!ui.quit) pv_script_step(&ui);
    }
    if (po.screenshot && ui.status == CLI_EXIT_OK) {
        pv_draw(&ui);
        if (!pv_screenshot(&ui, po.screenshot)) ui.status = CLI_EXIT_FAIL;
        glfwSwapBuffers(ui.win);
    }

done:
    if (thread_rc == 0) {
        pthread_mutex_lock(&sh.mutex);
        sh.quit = true;
        sh.cancel = true;
        pthread_cond_signal(&sh.wake);
        pthread_mutex_unlock(&sh.mutex);
        pthread_join(thread, NULL);
        if (po.verbose)
            fprintf(stderr, "preview: %d frames shown, %d renders cancelled\n", ui.frames_shown,
                    sh.cancelled);
    }
    pv_frame_free(sh.ready);
    pv_frame_free(ui.shown);
    pthread_cond_destroy(&sh.wake);
    pthread_mutex_destroy(&sh.mutex);
    if (ui.win) {
        if (ui.tex) glDeleteTextures(1, &ui.tex);
        glfwDestroyWindow(ui.win);
    }
    glfwTerminate();
    free(worker.scene_samplers);
    uvt_renderer_free(renderer);
    uvt_scene_free(&scene);
    cli_preview_args_free(&po);
    return ui.status;
}

#else /* no GLFW */

int uvt_cli_preview(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    cli_error("preview: this uvtrace was built without GLFW and OpenGL; install them "
              "(make deps, or apt-get install libglfw3-dev libgl1-mesa-dev) and rebuild");
    return CLI_EXIT_FAIL;
}

#endif
