/* args.c - the command lines of `uvtrace render`, `warp` and `preview`,
 * parsed into structs (cli.h) without opening a file, so that the fuzzer
 * (tests/fuzz/fuzz_cli.c) and the regression tests run the very parsers
 * the command runs. Only usage messages (stderr) and --help (stdout) are
 * printed; the options themselves are matched by cli/options.c.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* ---- render ------------------------------------------------------------- */

static const char render_help[] =
    "usage: uvtrace render SCENE -o OUT [options]\n"
    "\n"
    "Traces the scene file SCENE (format: examples/scenes/README.md) and writes\n"
    "the image OUT; the format follows OUT's extension (.ppm and .pfm always,\n"
    ".png .jpg .exr .hdr .tif ... with OpenImageIO). 8-bit files are sRGB for\n"
    "the colour AOV and raw (linear) data for the others; float files (.pfm,\n"
    ".exr, .hdr) are linear.\n"
    "\n"
    "options:\n"
    "  -o, --output OUT     the image to write (required)\n"
    "  -s, --spp N          samples per pixel, 1..65536, stratified (default 1:\n"
    "                       one ray through each pixel centre)\n"
    "  -t, --threads N      worker threads, 0 = one per core (default 0)\n"
    "  -a, --aov NAME       what to write (default color):\n"
    "                         color        the shaded image\n"
    "                         uv           (u, v, 0) of the hit, red = u, green = v\n"
    "                         normal       0.5 + 0.5 n of the shading normal\n"
    "                         depth        distance from the eye (8-bit files:\n"
    "                                      divided by the largest depth)\n"
    "                         barycentric  (s, t, w) on triangles, (alpha, beta, 0)\n"
    "                                      on quads\n"
    "                         lod          the MIP level of the texture lookup\n"
    "                                      (8-bit files: one colour per level,\n"
    "                                      0 dark blue, 1 blue, 2 cyan, 3 green,\n"
    "                                      4 yellow, 5 orange, 6 red, 7 magenta,\n"
    "                                      8 and more white)\n"
    "                       all but color: .png .exr .tif get an alpha channel,\n"
    "                       the fraction of the pixel's samples that hit (a miss\n"
    "                       is 0 in every channel); .ppm and .pfm have no alpha\n"
    "  -f, --filter NAME    texture filter for every material, overriding the\n"
    "                       scene: nearest, bilinear, trilinear or ewa\n"
    "      --size WxH       image size, overriding the scene's camera (default:\n"
    "                       the camera's 'size')\n"
    "  -q, --quiet          no progress bar and no summary line\n"
    "      --tile K/N       render only piece K (1..N) of N: the image cut into N\n"
    "                       bands of whole 32-row tiles (N at most the number of\n"
    "                       bands, ceil(height / 32)); OUT is the band, and\n"
    "                       OUT.piece says where it goes (see 'uvtrace assemble')\n"
    "      --region X0 Y0 X1 Y1\n"
    "                       render only columns X0..X1-1 and rows Y0..Y1-1; OUT is\n"
    "                       that window, with OUT.piece as for --tile\n"
    "                       (pieces and windows hold exactly the pixels of the\n"
    "                       whole render; with --aov depth they need a float OUT,\n"
    "                       as 8-bit depth is scaled by the whole image's range)\n"
    "  -h, --help           this text\n"
    "\n"
    "A progress bar is drawn on stderr when stderr is a terminal. Ctrl-C (or\n"
    "SIGTERM, SIGHUP) stops the render without writing OUT.\n"
    "\n"
    "OUT is checked before the render starts. It is written to a temporary file\n"
    "beside it, then renamed over it, so it is either the old file or the whole\n"
    "new image. An existing OUT keeps its permissions; a read-only one is refused.\n"
    "A symbolic link is followed (the file it points to is replaced, the link\n"
    "kept). A directory, FIFO or device is refused, never written into.\n"
    "exit status: 0 written, 1 failed (bad scene, missing file, unwritable OUT,\n"
    "interrupted), 2 usage error\n";

static bool args_parse_tile(const char *s, int *k, int *n);

int cli_render_parse(int argc, char **argv, cli_render_args *ra)
{
    cli_args a;
    const char *v[1], *rv[4];
    uvt_filter filter;
    int rc;

    memset(ra, 0, sizeof *ra);
    ra->spp = 1;
    ra->threads = 0;
    ra->aov = UVT_AOV_COLOR;
    ra->filter = -1;
    cli_args_begin(&a, "render", argc, argv);
    while (cli_args_next(&a)) {
        cli_match_result m;
        if (cli_args_help(&a, render_help, &rc)) return rc;
        if ((m = cli_match_path(&a, "--output", "-o", &ra->out)) ||
            (m = cli_match_int(&a, "--spp", "-s", 1, UVT_RENDER_MAX_SPP, &ra->spp)) ||
            (m = cli_match_int(&a, "--threads", "-t", 0, 4096, &ra->threads)) ||
            (m = cli_match_aov(&a, &ra->aov)) ||
            (m = cli_match_size(&a, "--size", NULL, &ra->width, &ra->height)) ||
            (m = cli_match_flag(&a, "--quiet", "-q", &ra->quiet))) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            continue;
        }
        if ((m = cli_match_filter(&a, "-f", &filter)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            ra->filter = (int)filter;
            continue;
        }
        if ((m = cli_match(&a, "--tile", NULL, 1, v)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR || !args_parse_tile(v[0], &ra->tile_k, &ra->tile_n))
                return CLI_EXIT_USAGE;
            continue;
        }
        if ((m = cli_match(&a, "--region", NULL, 4, rv)) != CLI_NO_MATCH) {
            int k;
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            for (k = 0; k < 4; k++)
                if (!cli_parse_int("render", "--region", rv[k], 0, UVT_IMAGE_MAX_DIM, &ra->region[k]))
                    return CLI_EXIT_USAGE;
            if (ra->region[2] <= ra->region[0] || ra->region[3] <= ra->region[1])
                return cli_usage("render", "--region %d %d %d %d is empty (want X0 < X1 and Y0 < Y1)",
                                 ra->region[0], ra->region[1], ra->region[2], ra->region[3]);
            ra->have_region = true;
            continue;
        }
        if ((rc = cli_args_scene(&a, &ra->scene)) >= 0) return rc;
    }
    if (!ra->scene) return cli_usage("render", "missing SCENE");
    if (!ra->out) return cli_usage("render", "missing -o OUT");
    if (ra->tile_n && ra->have_region) return cli_usage("render", "give --tile or --region, not both");
    if ((ra->tile_n || ra->have_region) && ra->aov == UVT_AOV_DEPTH && !cli_path_is_float(ra->out))
        return cli_usage("render", "--%s with --aov depth needs a float OUT (.pfm, .exr): 8-bit "
                         "depth is divided by the largest depth of the whole image",
                         ra->tile_n ? "tile" : "region");
    return -1;
}

/* "K/N" with 1 <= K <= N <= 65536. */
static bool args_parse_tile(const char *s, int *k, int *n)
{
    char buf[32];
    const char *slash = strchr(s, '/');
    size_t len;
    if (!slash || (len = (size_t)(slash - s)) == 0 || len >= sizeof buf) {
        cli_usage("render", "--tile: expected K/N (e.g. 3/8: the third of 8 pieces), got '%s'", s);
        return false;
    }
    memcpy(buf, s, len);
    buf[len] = '\0';
    if (!cli_parse_int("render", "--tile N", slash + 1, 1, 65536, n)) return false;
    if (!cli_parse_int("render", "--tile K", buf, 1, *n, k)) return false;
    return true;
}

/* ---- assemble -------------------------------------------------------------- */

static const char assemble_help[] =
    "usage: uvtrace assemble -o OUT PIECE...\n"
    "\n"
    "Puts together the pieces written by 'uvtrace render --tile K/N' (or\n"
    "--region) into the whole image OUT. Each PIECE is a piece's image or its\n"
    "PIECE.piece sidecar. The pieces must come from the same render (same scene\n"
    "file, size, spp, AOV, --filter and precision), cover the image exactly once\n"
    "(no gap, no overlap) and be unchanged since they were written (each sidecar\n"
    "holds a hash of its image). OUT is then bit for bit what one 'uvtrace render'\n"
    "to OUT writes. Any format for OUT, as for 'render'.\n"
    "\n"
    "options:\n"
    "  -o, --output OUT     the image to write (required)\n"
    "  -q, --quiet          no summary line\n"
    "  -h, --help           this text\n"
    "\n"
    "exit status: 0 written, 1 failed (a piece missing, damaged or from another\n"
    "render, gaps or overlaps; OUT is then not written), 2 usage error\n";

void cli_assemble_args_free(cli_assemble_args *aa)
{
    if (!aa) return;
    free(aa->pieces);
    aa->pieces = NULL;
    aa->n_pieces = 0;
}

int cli_assemble_parse(int argc, char **argv, cli_assemble_args *aa)
{
    cli_args a;
    int rc;

    memset(aa, 0, sizeof *aa);
    aa->pieces = (const char **)calloc(argc > 0 ? (size_t)argc : 1, sizeof *aa->pieces);
    if (!aa->pieces) {
        cli_error("out of memory");
        return CLI_EXIT_FAIL;
    }
    cli_args_begin(&a, "assemble", argc, argv);
    while (cli_args_next(&a)) {
        cli_match_result m;
        if (cli_args_help(&a, assemble_help, &rc)) return rc;
        if ((m = cli_match_path(&a, "--output", "-o", &aa->out)) ||
            (m = cli_match_flag(&a, "--quiet", "-q", &aa->quiet))) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            continue;
        }
        if (cli_is_option(&a)) return cli_usage("assemble", "unknown option '%s'", argv[a.i]);
        if (argv[a.i][0] == '\0') return cli_usage("assemble", "empty PIECE name");
        aa->pieces[aa->n_pieces++] = argv[a.i];
    }
    if (!aa->out) return cli_usage("assemble", "missing -o OUT");
    if (aa->n_pieces == 0) return cli_usage("assemble", "no PIECE given");
    return -1;
}

/* ---- explain --------------------------------------------------------------- */

static const char explain_help[] =
    "usage: uvtrace explain SCENE --pixel X Y [options]\n"
    "\n"
    "Follows one sample of one pixel through the inverse map, printing every\n"
    "step with its numbers: the camera ray, the hit (primitive, t, point), the\n"
    "texture coordinates (sphere: theta, phi; triangle: (s, t, w); quad:\n"
    "(alpha, beta)), the texture lookup (x = u W, y = v H, the wrap, the\n"
    "texels and their weights), and the shading (texture colour, each light's\n"
    "terms, the linear colour and the 8-bit code written). The numbers are the\n"
    "renderer's own: the colour, (u, v) and barycentrics are those that\n"
    "'uvtrace render --spp N' writes for this sample.\n"
    "\n"
    "options:\n"
    "      --pixel X Y      the pixel, (0, 0) the top-left one (required)\n"
    "      --sample K       sample K (0..N-1) of the render's N samples (default 0)\n"
    "  -s, --spp N          the sampling that K belongs to, 1..65536 (default 1:\n"
    "                       the pixel centre)\n"
    "      --size WxH       image size, overriding the scene's camera\n"
    "      --json           one JSON object on stdout instead of text (keys:\n"
    "                       README.md, 'uvtrace explain')\n"
    "  -h, --help           this text\n"
    "\n"
    "exit status: 0 explained (a miss too), 1 failed (bad scene), 2 usage error\n";

int cli_explain_parse(int argc, char **argv, cli_explain_args *ea)
{
    cli_args a;
    const char *v[2];
    bool have_pixel = false;
    int rc;

    memset(ea, 0, sizeof *ea);
    ea->spp = 1;
    cli_args_begin(&a, "explain", argc, argv);
    while (cli_args_next(&a)) {
        cli_match_result m;
        if (cli_args_help(&a, explain_help, &rc)) return rc;
        if ((m = cli_match(&a, "--pixel", NULL, 2, v)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR ||
                !cli_parse_int("explain", "--pixel X", v[0], 0, UVT_IMAGE_MAX_DIM - 1, &ea->x) ||
                !cli_parse_int("explain", "--pixel Y", v[1], 0, UVT_IMAGE_MAX_DIM - 1, &ea->y))
                return CLI_EXIT_USAGE;
            have_pixel = true;
            continue;
        }
        if ((m = cli_match_int(&a, "--sample", NULL, 0, UVT_RENDER_MAX_SPP - 1, &ea->sample)) ||
            (m = cli_match_int(&a, "--spp", "-s", 1, UVT_RENDER_MAX_SPP, &ea->spp)) ||
            (m = cli_match_size(&a, "--size", NULL, &ea->width, &ea->height)) ||
            (m = cli_match_flag(&a, "--json", NULL, &ea->json))) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            continue;
        }
        if ((rc = cli_args_scene(&a, &ea->scene)) >= 0) return rc;
    }
    if (!ea->scene) return cli_usage("explain", "missing SCENE");
    if (!have_pixel) return cli_usage("explain", "missing --pixel X Y");
    if (ea->sample >= ea->spp) /* never for the default 0: spp >= 1 */
        return cli_usage("explain", "--sample %d: a render with --spp %d has samples 0..%d (give --spp)",
                         ea->sample, ea->spp, ea->spp - 1);
    return -1;
}

/* ---- warp ---------------------------------------------------------------- */

static const char warp_help[] =
    "usage: uvtrace warp IN OUT TRANSFORM [options]\n"
    "\n"
    "Warps the image IN into OUT by inverse mapping: for each output pixel the\n"
    "inverse of the forward TRANSFORM gives the input position to sample. Pixel\n"
    "positions: (0, 0) the top-left corner, x right, y down, pixel (i, j) centred\n"
    "at (i + 0.5, j + 0.5). Formats follow the extensions, as for 'render'.\n"
    "\n"
    "TRANSFORM (exactly one), forward: input position -> output position:\n"
    "  --affine a b c d e f          x' = a x + b y + c,  y' = d x + e y + f\n"
    "  --homography h0 h1 ... h8     [x' y' w'] = H [x y 1], H = [h0 h1 h2; h3 h4 h5;\n"
    "                                h6 h7 h8] row by row, then x'/w', y'/w'\n"
    "  --quad x0 y0 x1 y1 x2 y2 x3 y3\n"
    "                                the input region bounded by the quad is mapped\n"
    "                                onto the whole output: (x0, y0) to its top-left\n"
    "                                corner, then top-right, bottom-right,\n"
    "                                bottom-left (a bilinear patch, section 15.2)\n"
    "options:\n"
    "      --size WxH                output size (default: the input's size)\n"
    "      --filter nearest|bilinear|trilinear|ewa\n"
    "                                how to sample the input (default bilinear);\n"
    "                                trilinear and ewa filter each output pixel's\n"
    "                                footprint on a MIP pyramid: use them when the\n"
    "                                warp shrinks the input\n"
    "      --anisotropy K            ewa: the largest ratio of the footprint's axes,\n"
    "                                1 to 64 (default 16)\n"
    "      --wrap repeat|clamp|mirror\n"
    "                                how the input extends past its borders\n"
    "                                (default clamp)\n"
    "      --background r g b        linear colour of output pixels whose preimage\n"
    "                                falls outside the input (default: none, the\n"
    "                                input is extended by --wrap)\n"
    "      --raw                     8-bit files hold data: no sRGB decoding and\n"
    "                                encoding (default: off, blend in linear light)\n"
    "  -h, --help                    this text\n"
    "\n"
    "examples:\n"
    "  uvtrace warp in.png out.png --affine 1 0.3 0 0 1 0          (shear)\n"
    "  uvtrace warp in.png small.png --affine 0.25 0 0 0 0.25 0 --size 256x256 --filter ewa\n"
    "  uvtrace warp in.png out.png --affine -1 0 640 0 1 0         (mirror a 640-wide image)\n"
    "  uvtrace warp photo.jpg page.png --quad 120 80 900 60 940 700 100 720 --size 800x600\n"
    "exit status: 0 written, 1 failed (unreadable IN, unwritable OUT), 2 usage error\n";

static bool args_parse_reals(const char *what, const char **s, int n, double *out)
{
    int k;
    for (k = 0; k < n; k++)
        if (!cli_parse_real("warp", what, s[k], &out[k])) return false;
    return true;
}

int cli_warp_parse(int argc, char **argv, cli_warp_args *wa)
{
    const char *v[9];
    double fwd[9];
    cli_args a;
    int rc, k;

    memset(wa, 0, sizeof *wa);
    wa->kind = CLI_WARP_NONE;
    wa->sampler.filter = UVT_FILTER_BILINEAR;
    wa->sampler.wrap_u = wa->sampler.wrap_v = UVT_WRAP_CLAMP;
    cli_args_begin(&a, "warp", argc, argv);
    while (cli_args_next(&a)) {
        cli_match_result m;
        cli_warp_kind this_kind = CLI_WARP_NONE;
        int n = 0;
        const char *name = NULL;

        if (cli_args_help(&a, warp_help, &rc)) return rc;
        if ((m = cli_match(&a, "--affine", NULL, 6, v)) != CLI_NO_MATCH)
            this_kind = CLI_WARP_AFFINE, n = 6, name = "--affine";
        else if ((m = cli_match(&a, "--homography", NULL, 9, v)) != CLI_NO_MATCH)
            this_kind = CLI_WARP_HOMOGRAPHY, n = 9, name = "--homography";
        else if ((m = cli_match(&a, "--quad", NULL, 8, v)) != CLI_NO_MATCH)
            this_kind = CLI_WARP_QUAD, n = 8, name = "--quad";
        if (this_kind != CLI_WARP_NONE) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            if (wa->kind != CLI_WARP_NONE)
                return cli_usage("warp", "give exactly one of --affine, --homography, --quad");
            if (!args_parse_reals(name, v, n, fwd)) return CLI_EXIT_USAGE;
            wa->kind = this_kind;
            continue;
        }
        if ((m = cli_match_size(&a, "--size", NULL, &wa->width, &wa->height)) ||
            (m = cli_match_filter(&a, NULL, &wa->sampler.filter)) ||
            (m = cli_match_flag(&a, "--raw", NULL, &wa->raw))) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            continue;
        }
        if ((m = cli_match(&a, "--anisotropy", NULL, 1, v)) != CLI_NO_MATCH) {
            double aniso;
            if (m == CLI_MATCH_ERROR || !cli_parse_real("warp", "--anisotropy", v[0], &aniso)) return CLI_EXIT_USAGE;
            if (!(aniso >= 1 && aniso <= UVT_MAX_ANISOTROPY))
                return cli_usage("warp", "--anisotropy: %s is not in 1..%d", v[0], UVT_MAX_ANISOTROPY);
            wa->sampler.max_anisotropy = (float)aniso;
            continue;
        }
        if ((m = cli_match(&a, "--wrap", NULL, 1, v)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            if (!cli_wrap_parse(v[0], &wa->sampler.wrap_u))
                return cli_usage("warp", "--wrap: unknown '%s' (repeat, clamp or mirror)", v[0]);
            wa->sampler.wrap_v = wa->sampler.wrap_u;
            continue;
        }
        if ((m = cli_match(&a, "--background", NULL, 3, v)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR || !args_parse_reals("--background", v, 3, wa->background))
                return CLI_EXIT_USAGE;
            wa->have_background = true;
            continue;
        }
        if (cli_is_option(&a)) return cli_usage("warp", "unknown option '%s'", argv[a.i]);
        if (!wa->in)
            wa->in = argv[a.i];
        else if (!wa->out)
            wa->out = argv[a.i];
        else
            return cli_usage("warp", "unexpected argument '%s' (IN and OUT only)", argv[a.i]);
    }
    if (!wa->in) return cli_usage("warp", "missing IN and OUT");
    if (!wa->out) return cli_usage("warp", "missing OUT");
    if (wa->kind == CLI_WARP_NONE)
        return cli_usage("warp", "missing the transform (--affine, --homography or --quad)");
    if (wa->kind == CLI_WARP_AFFINE) {
        uvt_affine f;
        for (k = 0; k < 6; k++) f.m[k / 3][k % 3] = (uvt_real)fwd[k];
        if (!uvt_affine_invert(f, &wa->affine))
            return cli_usage("warp", "--affine: the transform is not invertible (a e - b d is 0)");
    } else if (wa->kind == CLI_WARP_HOMOGRAPHY) {
        uvt_homography h;
        /* H and -H are the same homography, but uvtrace keeps the sign of
         * w (w <= 0 is beyond the horizon). Choose the sign that gives the
         * input's origin a positive w (h8 > 0), so either way works. */
        double sign = fwd[8] < 0 ? -1.0 : 1.0;
        for (k = 0; k < 9; k++) h.m[k / 3][k % 3] = (uvt_real)(sign * fwd[k]);
        if (!uvt_homography_invert(h, &wa->homography))
            return cli_usage("warp", "--homography: the matrix is singular");
    } else {
        /* A quad whose four corners lie on one line (all equal, in the
         * worst case) bounds no region: like a singular --affine, there is
         * no map to invert. Twice the signed area of each of the four
         * triangles of three corners; all zero means collinear. */
        static const int tri[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};
        bool flat = true;
        for (k = 0; k < 4; k++) {
            const double *p = &fwd[2 * tri[k][0]], *q = &fwd[2 * tri[k][1]], *r = &fwd[2 * tri[k][2]];
            if ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]) != 0) flat = false;
        }
        if (flat)
            return cli_usage("warp", "--quad: the four corners lie on one line, so the quad "
                                     "bounds no region");
        for (k = 0; k < 4; k++)
            wa->quad.corner[k] = uvt_v2((uvt_real)fwd[2 * k], (uvt_real)fwd[2 * k + 1]);
    }
    return -1;
}

/* ---- preview ------------------------------------------------------------- */

static const char preview_help[] =
    "usage: uvtrace preview SCENE [options]\n"
    "\n"
    "Opens a window onto the scene file SCENE and renders it progressively with\n"
    "the same library calls as 'uvtrace render': first a picture at 1/4 of the\n"
    "size or less (kept under ~40 ms) at 1 sample per pixel, then the full size\n"
    "at 1, 4, 16, ... samples up to --spp. The last frame is exactly what\n"
    "'uvtrace render --spp N' writes for the same view.\n"
    "\n"
    "mouse:\n"
    "  left drag                  orbit around the look-at point\n"
    "  right or middle drag,\n"
    "  shift + left drag          pan\n"
    "  wheel                      zoom (move towards the look-at point)\n"
    "keys (also shown in the window title):\n"
    "  N / B                      nearest / bilinear texture filtering\n"
    "  F                          next filter (nearest, bilinear, trilinear, ewa)\n"
    "  W                          next wrap mode (repeat, clamp, mirror, as in the scene)\n"
    "  A / shift+A                next / previous AOV (color, uv, normal, depth,\n"
    "                             barycentric, lod)\n"
    "  + / -                      double / halve the target spp\n"
    "  arrows, Page Up/Down       orbit by 10 degrees, zoom in / out\n"
    "  R                          reset the view to the scene's camera\n"
    "  S                          save the current image (as 'uvtrace render' writes it)\n"
    "  Esc / Q                    quit\n"
    "Any change restarts the refinement at once, cancelling the work in flight.\n"
    "\n"
    "options:\n"
    "  -s, --spp N          target samples per pixel, 1..65536 (default 16)\n"
    "  -t, --threads N      render threads, 0 = one per core (default 0)\n"
    "  -a, --aov NAME       AOV to start with (default color)\n"
    "      --size WxH       image size, overriding the scene's camera\n"
    "  -o, --output FILE    where S saves (default uvtrace-preview-NNN.png, or .ppm\n"
    "                       in a build without OpenImageIO)\n"
    "scripted runs (tests, no person at the window):\n"
    "      --frames N       quit after N frames have been shown\n"
    "      --until-done     quit when the refinement has finished\n"
    "      --keys LIST      press these keys, comma separated, each once the\n"
    "                       refinement has finished (a '!' before a key: as soon\n"
    "                       as the next frame is shown); keys are N B F W A a + -\n"
    "                       R S Q and LEFT RIGHT UP DOWN PAGEUP PAGEDOWN ESC,\n"
    "                       e.g. --keys 'N,A,!A,S'\n"
    "      --resize WxH     resize the window once it is open (the image keeps its\n"
    "                       size and aspect, drawn as large as fits, centred)\n"
    "      --screenshot FILE  when the preview ends, read the window's pixels back\n"
    "                       (OpenGL) and write them to FILE; implies --until-done\n"
    "                       unless --frames is given\n"
    "  -v, --verbose        one line per frame on stderr (size, spp, timings)\n"
    "  -h, --help           this text\n"
    "\n"
    "exit status: 0 done, 1 failed (bad scene, no display, unwritable file),\n"
    "2 usage error\n";

cli_preview_cmd cli_preview_char_command(unsigned int ch)
{
    switch (ch) {
    case 'n': case 'N': return CLI_PREVIEW_NEAREST;
    case 'b': case 'B': return CLI_PREVIEW_BILINEAR;
    case 'f': case 'F': return CLI_PREVIEW_FILTER_NEXT;
    case 'w': case 'W': return CLI_PREVIEW_WRAP_NEXT;
    case 'a': return CLI_PREVIEW_AOV_NEXT;
    case 'A': return CLI_PREVIEW_AOV_PREV;
    case '+': case '=': return CLI_PREVIEW_SPP_UP;
    case '-': case '_': return CLI_PREVIEW_SPP_DOWN;
    case 'r': case 'R': return CLI_PREVIEW_RESET;
    case 's': case 'S': return CLI_PREVIEW_SAVE;
    case 'q': case 'Q': return CLI_PREVIEW_QUIT;
    default: return CLI_PREVIEW_NONE;
    }
}

void cli_preview_args_free(cli_preview_args *pa)
{
    if (!pa) return;
    free(pa->keys);
    pa->keys = NULL;
    pa->n_keys = 0;
}

/* Parses --keys: "N,A,!A,LEFT". */
static bool args_parse_keys(const char *s, cli_preview_args *pa)
{
    static const struct { const char *name; cli_preview_cmd cmd; } named[] = {
        {"ESC", CLI_PREVIEW_QUIT}, {"LEFT", CLI_PREVIEW_ORBIT_LEFT},
        {"RIGHT", CLI_PREVIEW_ORBIT_RIGHT}, {"UP", CLI_PREVIEW_ORBIT_UP},
        {"DOWN", CLI_PREVIEW_ORBIT_DOWN}, {"PAGEUP", CLI_PREVIEW_ZOOM_IN},
        {"PAGEDOWN", CLI_PREVIEW_ZOOM_OUT}};
    size_t len = strlen(s), n = 1, i;
    const char *p = s;
    for (i = 0; i < len; i++) n += s[i] == ',';
    free(pa->keys);
    pa->keys = (cli_preview_key *)calloc(n, sizeof *pa->keys);
    pa->n_keys = 0;
    if (!pa->keys) {
        cli_error("out of memory");
        return false;
    }
    for (;;) {
        const char *end = strchr(p, ',');
        size_t tl = end ? (size_t)(end - p) : strlen(p), j;
        cli_preview_key k;
        k.immediate = tl > 0 && p[0] == '!';
        if (k.immediate) {
            p++;
            tl--;
        }
        k.cmd = CLI_PREVIEW_NONE;
        if (tl == 1) k.cmd = cli_preview_char_command((unsigned char)p[0]);
        for (j = 0; j < sizeof named / sizeof named[0] && k.cmd == CLI_PREVIEW_NONE; j++)
            if (strlen(named[j].name) == tl && strncmp(named[j].name, p, tl) == 0)
                k.cmd = named[j].cmd;
        if (k.cmd == CLI_PREVIEW_NONE) {
            cli_usage("preview", "--keys: unknown key '%.*s' (N B F W A a + - R S Q LEFT RIGHT UP "
                      "DOWN PAGEUP PAGEDOWN ESC)", (int)tl, p);
            return false;
        }
        pa->keys[pa->n_keys++] = k;
        if (!end) break;
        p = end + 1;
    }
    return true;
}

int cli_preview_parse(int argc, char **argv, cli_preview_args *pa)
{
    cli_args a;
    const char *v[1];
    int rc;

    memset(pa, 0, sizeof *pa);
    pa->spp = 16;
    pa->aov = UVT_AOV_COLOR;
    cli_args_begin(&a, "preview", argc, argv);
    while (cli_args_next(&a)) {
        cli_match_result m;
        if (cli_args_help(&a, preview_help, &rc)) return rc;
        if ((m = cli_match_int(&a, "--spp", "-s", 1, UVT_RENDER_MAX_SPP, &pa->spp)) ||
            (m = cli_match_int(&a, "--threads", "-t", 0, 4096, &pa->threads)) ||
            (m = cli_match_aov(&a, &pa->aov)) ||
            (m = cli_match_size(&a, "--size", NULL, &pa->width, &pa->height)) ||
            (m = cli_match_path(&a, "--output", "-o", &pa->output)) ||
            (m = cli_match_int(&a, "--frames", NULL, 1, 1000000, &pa->frames)) ||
            (m = cli_match_flag(&a, "--until-done", NULL, &pa->until_done)) ||
            (m = cli_match_size(&a, "--resize", NULL, &pa->resize_w, &pa->resize_h)) ||
            (m = cli_match_path(&a, "--screenshot", NULL, &pa->screenshot)) ||
            (m = cli_match_flag(&a, "--verbose", "-v", &pa->verbose))) {
            if (m == CLI_MATCH_ERROR) return CLI_EXIT_USAGE;
            continue;
        }
        if ((m = cli_match(&a, "--keys", NULL, 1, v)) != CLI_NO_MATCH) {
            if (m == CLI_MATCH_ERROR || !args_parse_keys(v[0], pa)) return CLI_EXIT_USAGE;
            continue;
        }
        if ((rc = cli_args_scene(&a, &pa->scene)) >= 0) return rc;
    }
    if (!pa->scene) return cli_usage("preview", "missing SCENE");
    if (pa->screenshot && pa->frames == 0) pa->until_done = true;
    return -1;
}
