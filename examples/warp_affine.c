/* warp_affine.c - the chapter's inverse-mapping warp, with an affine map.
 *
 * Shows: you describe the warp FORWARDS, input -> output ("rotate by 30
 * degrees about the centre, then scale by 1.5"); the library inverts it
 * (U, V invert X, Y) and visits every output pixel once, pulling its colour
 * from the input, so no output pixel is left empty or written twice. Pixels
 * whose preimage falls outside the input get the background, because the
 * inverse map below refuses them.
 *
 * Build and run:  make examples && build/double/examples/warp_affine [out.ppm]
 * With a file name it also writes the result (PPM is always built in; .png
 * needs OpenImageIO).
 */
#include <stdio.h>

#include <uvtrace.h>

/* The affine inverse map of warp.h, plus a test: positions outside the
 * input image have no preimage, so they get the background instead of the
 * clamped edge colour. */
typedef struct inside_map {
    uvt_affine inverse; /* output -> input positions */
    uvt_real width, height;
} inside_map;

static bool map_inside(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    const inside_map *m = (const inside_map *)user;
    uvt_vec2 p = uvt_affine_apply(m->inverse, out_xy);
    if (p.x < 0 || p.y < 0 || p.x >= m->width || p.y >= m->height) return false;
    *in_xy = p;
    return true;
}

int main(int argc, char **argv)
{
    const int W = 48, H = 32;
    uvt_image in, out;
    uvt_sampler bilinear = { UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP, 0 };
    uvt_color grey = uvt_rgba(0.2f, 0.2f, 0.2f, 1.0f);
    uvt_vec2 centre = uvt_v2((uvt_real)W / 2, (uvt_real)H / 2);
    uvt_affine forward;
    inside_map m;
    int i, j;
    uvt_status st;

    /* The input: a red-to-green ramp along x, a blue ramp down y, and a
     * white 'F' near the top-left corner, so that turns and flips show. */
    if (uvt_image_new(&in, W, H, 3) != UVT_OK) return 1;
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            int f = (i >= 4 && i < 7 && j >= 4 && j < 20) ||  /* stem */
                    (i >= 4 && i < 16 && j >= 4 && j < 7) ||  /* top bar */
                    (i >= 4 && i < 13 && j >= 10 && j < 13); /* middle bar */
            float x = (float)i / (float)(W - 1), y = (float)j / (float)(H - 1);
            uvt_image_set(&in, i, j, f ? uvt_rgba(1, 1, 1, 1) : uvt_rgba(1 - x, x, y, 1));
        }

    /* Forward: rotate 30 degrees counter-clockwise (as displayed) about the
     * centre, then scale by 1.5 about the centre, into a 72 x 48 output
     * whose centre is the image centre moved by (12, 8). Composition reads
     * right to left: rotate first. */
    forward = uvt_affine_mul(uvt_affine_translate(centre.x + 12, centre.y + 8),
              uvt_affine_mul(uvt_affine_scale(UVT_R(1.5), UVT_R(1.5)),
              uvt_affine_mul(uvt_affine_rotate(UVT_PI / 6, uvt_v2(0, 0)),
                             uvt_affine_translate(-centre.x, -centre.y))));
    if (!uvt_affine_invert(forward, &m.inverse)) return 1;
    m.width = (uvt_real)W;
    m.height = (uvt_real)H;

    if (uvt_image_new(&out, 72, 48, 3) != UVT_OK) return 1;
    st = uvt_warp(&in, &out, bilinear, map_inside, &m, grey);
    if (st != UVT_OK) {
        fprintf(stderr, "warp: %s\n", uvt_strerror(st));
        return 1;
    }

    /* A few output pixels: where each one's centre came from, and its
     * colour. The input's centre (24, 16) maps to the output point (36, 24),
     * so output pixel (36, 24) reads just beside it; the output's corner
     * (0, 0) comes from above the input and gets the background. */
    {
        static const int probe[4][2] = { { 36, 24 }, { 0, 0 }, { 20, 14 }, { 60, 30 } };
        int k;
        for (k = 0; k < 4; k++) {
            uvt_vec2 c = uvt_v2(probe[k][0] + UVT_R(0.5), probe[k][1] + UVT_R(0.5));
            uvt_vec2 p = uvt_affine_apply(m.inverse, c);
            uvt_color col = uvt_image_get(&out, probe[k][0], probe[k][1]);
            printf("out (%2d,%2d) <- in (%6.2f,%6.2f): %.3f %.3f %.3f\n", probe[k][0], probe[k][1], (double)p.x,
                   (double)p.y, col.r, col.g, col.b);
        }
    }

    /* A picture, if asked for. */
    if (argc > 1) {
        uvt_diag diag;
        st = uvt_image_save(argv[1], &out, 0, &diag);
        if (st != UVT_OK) {
            char buf[800];
            fprintf(stderr, "%s\n", uvt_diag_format(&diag, buf, sizeof buf));
        } else {
            printf("wrote %s\n", argv[1]);
        }
    }

    uvt_image_free(&in);
    uvt_image_free(&out);
    return st == UVT_OK ? 0 : 1;
}
