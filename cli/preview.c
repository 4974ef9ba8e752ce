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
 * by the largest depth, lod colour-coded (cli_aov_to_8bit, the rule of
 * `uvtrace render`; imageio.h's rounding).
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
 * THE FILES. This one has the window: its size, drawing, the main loop and
 * the scripted runs; cli/preview_render.c the render thread and the lock it
 * shares with this thread; cli/preview_input.c the keys and the mouse;
 * cli/preview_shot.c the S key's files and --screenshot. What they share is
 * in cli/preview_internal.h.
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
#include <signal.h>

#include "preview_internal.h"

static volatile sig_atomic_t pv_interrupted;

static void pv_on_signal(int sig)
{
    (void)sig;
    pv_interrupted = 1;
}

/* The title's word for a filter (wrap false) or wrap mode: "ewa" when the
 * view sets it, "bilinear (scene)" when the scene's materials all use it,
 * else "as scene". */
static void pv_mode_label(char *buf, size_t size, bool wrap, int mode, int scene_mode)
{
    int m = mode != PV_KEEP ? mode : scene_mode;
    const char *name = wrap ? cli_wrap_name((uvt_wrap)m) : uvt_filter_name((uvt_filter)m);
    if (m == PV_KEEP)
        snprintf(buf, size, "as scene");
    else
        snprintf(buf, size, "%s%s", name, mode == PV_KEEP ? " (scene)" : "");
}

void pv_update_title(pv_ui *ui)
{
    char title[512], filt[32], wrap[32], spp[48];
    const char *name = strrchr(ui->po->scene, '/');
    name = name ? name + 1 : ui->po->scene;

    pv_mode_label(filt, sizeof filt, false, ui->view.filter, ui->scene_filter);
    pv_mode_label(wrap, sizeof wrap, true, ui->view.wrap, ui->scene_wrap);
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
void pv_draw(pv_ui *ui)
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

/* Takes the newest frame from the render thread, if any. */
static void pv_take_frame(pv_ui *ui)
{
    pv_frame *f;
    uvt_status err;
    f = pv_shared_take(ui->sh, &err);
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
    pthread_t thread;
    struct sigaction sa;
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

    if (!cli_load_scene(po.scene, -1, &scene, &renderer)) {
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
    pv_shared_init(&sh);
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
    pv_input_attach(&ui);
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
        pv_render_stop(&sh, thread);
        if (po.verbose)
            fprintf(stderr, "preview: %d frames shown, %d renders cancelled\n", ui.frames_shown,
                    sh.cancelled);
    }
    pv_frame_free(ui.shown);
    pv_shared_destroy(&sh);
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
