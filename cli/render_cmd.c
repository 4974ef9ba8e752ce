/* render_cmd.c - `uvtrace render SCENE -o OUT`: load a scene file, trace it
 * (uvtrace/render.h), write the image. The command line is parsed by
 * cli_render_parse (cli/args.c), which also holds the --help text.
 *
 * What goes into OUT, by its extension:
 *   .pfm .exr .hdr   linear floats, every AOV exactly as rendered (depth in
 *                    scene units);
 *   anything else    8 bits per channel: the colour AOV sRGB-encoded; the
 *                    data AOVs (uv, normal, barycentric) written raw, so an
 *                    8-bit red of k means u = k / 255 (not sRGB-encoded);
 *                    depth divided by the largest finite depth in the image
 *                    (the background, depth 0, stays black), also raw; the
 *                    lod AOV colour-coded, one colour per MIP level
 *                    (cli/aov8.c), blended linearly between levels.
 *
 * OUT is checked before the scene is loaded and again, with the image's
 * size, before the render starts (uvt_image_save_check: the folder, the
 * format, its size limit, an existing read-only file, a directory, FIFO or
 * device), so a bad -o costs nothing. Nothing is written
 * unless the render finished: a SIGINT, SIGTERM or SIGHUP sets the flag
 * that the renderer's cancelled callback reads, the render stops at the
 * next tile, and the
 * command exits 1 with "interrupted", leaving any existing OUT untouched
 * (uvt_image_save itself replaces OUT atomically; signals during the write:
 * cli/signals.c).
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "piece.h"

/* ---- Progress ------------------------------------------------------------ */

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

typedef struct progress_state {
    double start;
    double last_draw; /* time of the last redraw */
    int last_percent;
    bool drawn;       /* something is on the line */
    char label[64];   /* "rendering" or "piece 3/8" */
} progress_state;

static void format_duration(char *buf, size_t size, double s)
{
    if (s < 60.0)
        snprintf(buf, size, "%.1f s", s);
    else if (s < 3600.0)
        snprintf(buf, size, "%dm%02ds", (int)(s / 60.0), (int)fmod(s, 60.0));
    else
        snprintf(buf, size, "%dh%02dm", (int)(s / 3600.0), (int)fmod(s / 60.0, 60.0));
}

/* Called by uvt_render from its worker threads, one call at a time (under
 * the renderer's mutex, see render.h), so the state needs no lock. Redraws
 * one line with '\r', at most ten times a second and at 100 %. */
static void on_progress(void *user, int done, int total)
{
    progress_state *p = (progress_state *)user;
    double t = now_seconds(), elapsed = t - p->start;
    int percent = total > 0 ? (int)((100.0 * done) / total) : 100;
    char el[32], left[32], bar[26];
    int k, filled;

    if (done < total && (t - p->last_draw < 0.1 || percent == p->last_percent)) return;
    p->last_draw = t;
    p->last_percent = percent;
    filled = percent / 4;
    for (k = 0; k < 25; k++) bar[k] = k < filled ? '#' : '.';
    bar[25] = '\0';
    format_duration(el, sizeof el, elapsed);
    if (done > 0)
        format_duration(left, sizeof left, elapsed * (double)(total - done) / (double)done);
    else
        snprintf(left, sizeof left, "?");
    fprintf(stderr, "\r%s %3d%% [%s] elapsed %s, left %s   ", p->label, percent, bar, el, left);
    fflush(stderr);
    p->drawn = true;
}

static void progress_clear(progress_state *p)
{
    if (p->drawn) {
        fprintf(stderr, "\r%90s\r", "");
        fflush(stderr);
        p->drawn = false;
    }
}

/* ---- The command ----------------------------------------------------------- */

int cli_render_main(int argc, char **argv)
{
    cli_render_args ra;
    uvt_scene scene;
    uvt_renderer *renderer = NULL;
    uvt_camera camera;
    uvt_render_options opt;
    uvt_image img = {0, 0, 0, NULL};
    uvt_status st;
    progress_state prog;
    double t0, t_render, seconds;
    int rc, threads_used;
    unsigned flags;

    if ((rc = cli_render_parse(argc, argv, &ra)) >= 0) return rc;

    if (!cli_install_handlers()) {
        cli_error("cannot install signal handlers: %s", strerror(errno));
        return CLI_EXIT_FAIL;
    }

    /* OUT before the scene (whose meshes may take a while to load), with
     * the --size if there is one; again below with the camera's size. */
    if (!cli_check_out(ra.out, ra.width > 0 ? ra.width : 1, ra.width > 0 ? ra.height : 1, 3))
        return CLI_EXIT_FAIL;

    t0 = now_seconds();
    if (!cli_load_scene(ra.scene, ra.filter, &scene, &renderer)) return CLI_EXIT_FAIL;

    camera = scene.camera;
    if (ra.width > 0) {
        camera.width = ra.width;
        camera.height = ra.height;
    }
    if (!cli_check_out(ra.out, camera.width, camera.height, 3)) {
        uvt_renderer_free(renderer);
        uvt_scene_free(&scene);
        return CLI_EXIT_FAIL;
    }
    uvt_render_options_init(&opt);
    opt.spp = ra.spp;
    opt.threads = ra.threads;
    opt.aov = ra.aov;
    /* alpha = coverage (render.h) for the data AOVs; a colour image's miss
     * is already the background colour, and its edge pixels blend that in */
    opt.coverage = ra.aov != UVT_AOV_COLOR && cli_path_has_alpha(ra.out);
    opt.cancelled = cli_cancelled;
    memset(&prog, 0, sizeof prog);
    prog.last_percent = -1;
    snprintf(prog.label, sizeof prog.label, "rendering");
    if ((ra.tile_n || ra.have_region) &&
        !cli_piece_setup(&ra, &camera, opt.region, prog.label, sizeof prog.label)) {
        uvt_renderer_free(renderer);
        uvt_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    if (!ra.quiet && isatty(STDERR_FILENO)) {
        opt.progress = on_progress;
        opt.progress_user = &prog;
    }

    t_render = now_seconds();
    prog.start = t_render;
    rc = CLI_EXIT_FAIL;
    st = cli_interrupted() ? UVT_ERR_CANCELLED : uvt_render(renderer, &camera, &opt, &img);
    seconds = now_seconds() - t_render;
    progress_clear(&prog);

    if (st == UVT_ERR_CANCELLED || (st == UVT_OK && cli_interrupted())) {
        cli_error("interrupted; %s not written", ra.out);
    } else if (st != UVT_OK) {
        cli_error("%s: render failed: %s", ra.scene, uvt_strerror(st));
    } else {
        bool is_float = cli_path_is_float(ra.out);
        flags = 0;
        if (ra.aov != UVT_AOV_COLOR) flags = UVT_IO_RAW;
        if (!is_float) cli_aov_to_8bit(&img, ra.aov);
        if (cli_write(ra.out, &img, flags)) {
            rc = CLI_EXIT_OK;
            if (!ra.quiet) {
                double rays = (double)img.width * (double)img.height * (double)ra.spp;
                threads_used = ra.threads;
                if (threads_used == 0) {
                    long n = sysconf(_SC_NPROCESSORS_ONLN);
                    threads_used = n > 0 ? (int)n : 1;
                }
                fprintf(stderr,
                        "uvtrace: wrote %s: %dx%d, %d spp, %d thread%s, %s, %.2f s "
                        "(+%.2f s loading), %.2f Mrays/s (camera rays)\n",
                        ra.out, img.width, img.height, ra.spp, threads_used,
                        threads_used == 1 ? "" : "s", uvt_aov_name(ra.aov), seconds,
                        t_render - t0, seconds > 0 ? rays / seconds * 1e-6 : 0.0);
            }
        }
    }
    /* A piece: its sidecar, once the image is written (cli/piece.h). */
    if (rc == CLI_EXIT_OK && (ra.tile_n || ra.have_region)) {
        if (!cli_piece_finish(&ra, &camera, opt.region))
            rc = CLI_EXIT_FAIL;
        else if (!ra.quiet)
            fprintf(stderr, "uvtrace: %s: columns %d..%d, rows %d..%d of %dx%d; sidecar %s.piece\n",
                    prog.label, opt.region[0], opt.region[2] - 1, opt.region[1], opt.region[3] - 1,
                    camera.width, camera.height, ra.out);
    }
    uvt_image_free(&img);
    uvt_renderer_free(renderer);
    uvt_scene_free(&scene);
    return rc;
}
