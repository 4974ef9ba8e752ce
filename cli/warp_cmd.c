/* warp_cmd.c - `uvtrace warp IN OUT TRANSFORM`: the inverse-mapping image
 * warp that opens the chapter. The user gives the FORWARD map (input pixel
 * position -> output pixel position); the command line parser inverts it
 * (cli_warp_parse, cli/args.c) and, for every output pixel, the command
 * samples the input at U(x, y), V(x, y):
 *
 *   for each output pixel centre (x, y):  (u, v) = inverse(x, y);
 *                                          Out[x][y] = In[u][v]
 *
 * so every output pixel gets exactly one colour (no holes, unlike pushing
 * input pixels forward).
 *
 * Pixel positions are continuous: (0, 0) is the top-left corner of an
 * image, x to the right, y down, pixel (i, j) covers [i, i + 1) x [j, j + 1)
 * and has its centre at (i + 0.5, j + 0.5).
 *
 * OUT is checked (uvt_image_save_check) before IN is read and again, with
 * the output's size, before the warp; SIGINT, SIGTERM and SIGHUP stop the
 * command before OUT is written, as for `uvtrace render` (cli/signals.c).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

/* The inverse map handed to uvt_warp: one of the library's inverse maps
 * (warp.h), and optionally the clip to the input's rectangle for
 * --background. */
typedef struct warp_map {
    cli_warp_kind kind;
    uvt_affine affine;         /* AFFINE: output -> input (the inverse) */
    uvt_homography homography; /* HOMOGRAPHY: output -> input (the inverse) */
    uvt_quad_warp quad;        /* QUAD: input corners, output size */
    double in_w, in_h;
    bool clip;                 /* preimages outside the input get the background */
} warp_map;

/* Output pixel position -> input pixel position, with the map's Jacobian
 * (the footprint of the output pixel, for --filter trilinear and ewa). */
static bool warp_inverse(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    warp_map *w = (warp_map *)user;
    uvt_vec2 p;
    bool hit;

    switch (w->kind) {
    case CLI_WARP_AFFINE: hit = uvt_affine_map_jacobian(&w->affine, out_xy, &p, jac); break;
    case CLI_WARP_HOMOGRAPHY: hit = uvt_homography_map_jacobian(&w->homography, out_xy, &p, jac); break;
    case CLI_WARP_QUAD: hit = uvt_quad_to_rect_map_jacobian(&w->quad, out_xy, &p, jac); break;
    default: hit = false; break;
    }
    if (!hit) return false;
    if (w->clip && !(p.x >= 0 && p.y >= 0 && p.x <= w->in_w && p.y <= w->in_h)) return false;
    *in_xy = p;
    return true;
}

int cli_warp_main(int argc, char **argv)
{
    cli_warp_args wa;
    warp_map map;
    uvt_image in = {0, 0, 0, NULL}, out = {0, 0, 0, NULL};
    uvt_diag diag;
    uvt_status st;
    int rc, out_w, out_h;

    if ((rc = cli_warp_parse(argc, argv, &wa)) >= 0) return rc;
    if (!cli_install_handlers()) {
        cli_error("cannot install signal handlers: %s", strerror(errno));
        return CLI_EXIT_FAIL;
    }
    memset(&map, 0, sizeof map);
    map.kind = wa.kind;
    map.affine = wa.affine;
    map.homography = wa.homography;
    map.quad = wa.quad;

    /* OUT before IN is read (with --size if given), and again below with
     * the output's final size. */
    if (!cli_check_out(wa.out, wa.width > 0 ? wa.width : 1, wa.width > 0 ? wa.height : 1, 1))
        return CLI_EXIT_FAIL;
    memset(&diag, 0, sizeof diag);
    st = uvt_image_load(wa.in, wa.raw ? UVT_IO_RAW : 0u, &in, &diag);
    if (st != UVT_OK) {
        cli_report(wa.in, &diag, st);
        return CLI_EXIT_FAIL;
    }
    out_w = wa.width;
    out_h = wa.height;
    if (out_w == 0) {
        out_w = in.width;
        out_h = in.height;
    }
    map.quad.width = (uvt_real)out_w;
    map.quad.height = (uvt_real)out_h;
    map.in_w = in.width;
    map.in_h = in.height;
    map.clip = wa.have_background;

    if (!cli_check_out(wa.out, out_w, out_h, in.channels)) {
        uvt_image_free(&in);
        return CLI_EXIT_FAIL;
    }

    rc = CLI_EXIT_FAIL;
    st = uvt_image_new(&out, out_w, out_h, in.channels);
    if (st == UVT_OK)
        st = uvt_warp_jacobian(&in, &out, wa.sampler, warp_inverse, &map,
                               uvt_rgba((float)wa.background[0], (float)wa.background[1],
                                        (float)wa.background[2], 1.0f));
    if (st != UVT_OK) {
        cli_error("%s: warp failed: %s", wa.in, uvt_strerror(st));
    } else if (cli_interrupted()) {
        cli_error("interrupted; %s not written", wa.out);
    } else if (cli_write(wa.out, &out, wa.raw ? UVT_IO_RAW : 0u)) {
        rc = CLI_EXIT_OK;
    }
    uvt_image_free(&in);
    uvt_image_free(&out);
    return rc;
}
