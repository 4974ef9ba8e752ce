/* fuzz_cli.c - libFuzzer harness for the uvtrace command's command lines:
 * the parsers the command itself runs, cli_render_parse, cli_warp_parse
 * and cli_preview_parse (cli/args.c, over the option matcher and number
 * parsers of cli/options.c). They open no file, so they are called as they
 * are.
 *
 * The input is an argument vector: its first byte is skipped (it picked a
 * parser in the harness's first version; the committed inputs keep it), the
 * rest is split at NUL bytes into at most FUZZ_MAX_ARGS arguments, and the
 * vector goes to all three parsers. Each must return -1 (go ahead), 0
 * (--help) or 2 (usage error), and on -1 its struct must hold what cli.h
 * promises: every count and size in its documented range, the strings
 * pointing into argv, a warp transform inverted, and the inverse giving
 * finite positions wherever it reports a hit (uvtrace/warp.h).
 * Usage messages go to stderr and --help to stdout: run with
 * -close_fd_mask=3. Replayed without libFuzzer by tests/test_regress.c over
 * tests/fuzz/corpus/cli/ and tests/regress/cli/.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../../cli/cli.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_MAX_ARGS 64

/* The argument strings of one input, for "points into argv". */
typedef struct fuzz_argv {
    const char *lo, *hi; /* [lo, hi) holds every argument */
} fuzz_argv;

static void fuzz_need(bool ok)
{
    if (!ok) abort();
}

static bool fuzz_in_argv(const fuzz_argv *fa, const char *s)
{
    return s && s >= fa->lo && s < fa->hi;
}

static bool fuzz_valid_size(int w, int h)
{
    if (w == 0 && h == 0) return true;
    return w >= 1 && h >= 1 && w <= UVT_IMAGE_MAX_DIM && h <= UVT_IMAGE_MAX_DIM &&
           (double)w * (double)h * 4.0 <= (double)UVT_IMAGE_MAX_TEXELS;
}

static bool fuzz_valid_aov(uvt_aov aov)
{
    return (int)aov >= (int)UVT_AOV_COLOR && (int)aov <= (int)UVT_AOV_BARYCENTRIC;
}

static void fuzz_status_ok(int rc)
{
    fuzz_need(rc == -1 || rc == CLI_EXIT_OK || rc == CLI_EXIT_USAGE);
}

static void fuzz_render(const fuzz_argv *fa, int argc, char **argv)
{
    cli_render_args ra;
    int rc = cli_render_parse(argc, argv, &ra);
    fuzz_status_ok(rc);
    if (rc != -1) return;
    fuzz_need(fuzz_in_argv(fa, ra.scene) && fuzz_in_argv(fa, ra.out) && ra.out[0] != '\0');
    fuzz_need(ra.spp >= 1 && ra.spp <= UVT_RENDER_MAX_SPP);
    fuzz_need(ra.threads >= 0 && ra.threads <= 4096);
    fuzz_need(fuzz_valid_size(ra.width, ra.height));
    fuzz_need(fuzz_valid_aov(ra.aov));
    (void)cli_path_is_float(ra.out);
}

/* The inverse map at a few output positions: a reported hit is finite. */
static void fuzz_exercise_inverse(cli_warp_args *wa)
{
    static const uvt_real pts[4][2] = {{0.5, 0.5}, {0, 0}, {17.25, 3}, {-2, 1e4}};
    uvt_quad_warp q = wa->quad;
    int k;
    q.width = 64;
    q.height = 48;
    for (k = 0; k < 4; k++) {
        uvt_vec2 p, xy = uvt_v2(pts[k][0], pts[k][1]);
        bool hit = false;
        switch (wa->kind) {
        case CLI_WARP_AFFINE: hit = uvt_affine_map(&wa->affine, xy, &p); break;
        case CLI_WARP_HOMOGRAPHY: hit = uvt_homography_map(&wa->homography, xy, &p); break;
        case CLI_WARP_QUAD: hit = uvt_quad_to_rect_map(&q, xy, &p); break;
        default: abort();
        }
        if (hit) fuzz_need(isfinite(p.x) && isfinite(p.y));
    }
}

static void fuzz_warp(const fuzz_argv *fa, int argc, char **argv)
{
    cli_warp_args wa;
    int rc = cli_warp_parse(argc, argv, &wa), k;
    fuzz_status_ok(rc);
    if (rc != -1) return;
    fuzz_need(fuzz_in_argv(fa, wa.in) && fuzz_in_argv(fa, wa.out));
    fuzz_need(wa.kind == CLI_WARP_AFFINE || wa.kind == CLI_WARP_HOMOGRAPHY || wa.kind == CLI_WARP_QUAD);
    fuzz_need(fuzz_valid_size(wa.width, wa.height));
    fuzz_need(wa.sampler.filter == UVT_FILTER_NEAREST || wa.sampler.filter == UVT_FILTER_BILINEAR ||
              wa.sampler.filter == UVT_FILTER_TRILINEAR || wa.sampler.filter == UVT_FILTER_EWA);
    fuzz_need(wa.sampler.max_anisotropy == 0 ||
              (wa.sampler.max_anisotropy >= 1 && wa.sampler.max_anisotropy <= UVT_MAX_ANISOTROPY));
    fuzz_need(wa.sampler.wrap_u == wa.sampler.wrap_v &&
         (wa.sampler.wrap_u == UVT_WRAP_REPEAT || wa.sampler.wrap_u == UVT_WRAP_CLAMP ||
          wa.sampler.wrap_u == UVT_WRAP_MIRROR));
    for (k = 0; k < 3; k++) fuzz_need(isfinite(wa.background[k]));
    fuzz_need(wa.have_background || (wa.background[0] == 0 && wa.background[1] == 0 && wa.background[2] == 0));
    fuzz_need(wa.quad.width == 0 && wa.quad.height == 0);
    fuzz_exercise_inverse(&wa);
    (void)cli_path_is_float(wa.out);
}

static void fuzz_preview(const fuzz_argv *fa, int argc, char **argv)
{
    cli_preview_args pa;
    int rc = cli_preview_parse(argc, argv, &pa), k;
    fuzz_status_ok(rc);
    if (rc == -1) {
        fuzz_need(fuzz_in_argv(fa, pa.scene));
        fuzz_need(!pa.output || (fuzz_in_argv(fa, pa.output) && pa.output[0] != '\0'));
        fuzz_need(!pa.screenshot || (fuzz_in_argv(fa, pa.screenshot) && pa.screenshot[0] != '\0'));
        fuzz_need(!pa.screenshot || pa.frames > 0 || pa.until_done);
        fuzz_need(pa.spp >= 1 && pa.spp <= UVT_RENDER_MAX_SPP);
        fuzz_need(pa.threads >= 0 && pa.threads <= 4096);
        fuzz_need(pa.frames >= 0 && pa.frames <= 1000000);
        fuzz_need(fuzz_valid_size(pa.width, pa.height) && fuzz_valid_size(pa.resize_w, pa.resize_h));
        fuzz_need(fuzz_valid_aov(pa.aov));
        fuzz_need(pa.n_keys >= 0 && (pa.n_keys == 0 || pa.keys != NULL));
        for (k = 0; k < pa.n_keys; k++)
            fuzz_need(pa.keys[k].cmd > CLI_PREVIEW_NONE && pa.keys[k].cmd <= CLI_PREVIEW_FILTER_NEXT);
    }
    cli_preview_args_free(&pa); /* on every outcome: a leak is a finding */
    fuzz_need(pa.keys == NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf, *argv[FUZZ_MAX_ARGS + 1];
    int argc = 0;
    size_t k, start;
    fuzz_argv fa;

    if (size < 1) return 0;
    /* a private, NUL-terminated copy: the arguments are C strings */
    buf = (char *)malloc(size);
    if (!buf) return 0;
    memcpy(buf, data + 1, size - 1);
    buf[size - 1] = '\0';
    for (start = 0, k = 0; k < size && argc < FUZZ_MAX_ARGS; k++) {
        if (buf[k] == '\0') {
            argv[argc++] = buf + start;
            start = k + 1;
            if (start >= size - 1) break;
        }
    }
    argv[argc] = NULL;
    fa.lo = buf;
    fa.hi = buf + size;
    fuzz_render(&fa, argc, argv);
    fuzz_warp(&fa, argc, argv);
    fuzz_preview(&fa, argc, argv);
    free(buf);
    return 0;
}
