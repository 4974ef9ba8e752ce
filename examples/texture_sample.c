/* texture_sample.c - the last step of the pipeline, (u, v) -> texel ->
 * colour, on an image small enough to check by hand.
 *
 * A 4 x 2 gray image is built in code; each texel's value names it:
 * value = 4 * (stored row) + column, rows stored top to bottom, so
 *
 *     stored row 0 (the top, v in [0.5, 1)):     0  1  2  3
 *     stored row 1 (the bottom, v in [0, 0.5)):  4  5  6  7
 *
 * It then shows
 *   1. nearest against bilinear at a few (u, v), with how each is found;
 *   2. the three wrap modes on coordinates outside [0, 1];
 *   3. the textbook sampler (floor(u W), (1 - v) H, the four-weight blend)
 *      beside the exact one, where the two differ.
 * The rules are at the top of include/uvtrace/image.h.
 *
 * Run:  make examples && build/double/examples/texture_sample
 */
#include <math.h>
#include <stdio.h>

#include "uvtrace/image.h"

#define W 4
#define H 2

static uvt_sampler sampler(uvt_filter f, uvt_wrap w)
{
    uvt_sampler s = { UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT, 0 };
    s.filter = f;
    s.wrap_u = s.wrap_v = w;
    return s;
}

static float at(const uvt_image *img, uvt_filter f, uvt_wrap w, double u, double v)
{
    return uvt_image_sample(img, sampler(f, w), uvt_v2((uvt_real)u, (uvt_real)v)).r;
}

static float at_textbook(const uvt_image *img, uvt_filter f, uvt_wrap w, double u, double v)
{
    return uvt_image_sample_chapter(img, sampler(f, w), uvt_v2((uvt_real)u, (uvt_real)v)).r;
}

int main(void)
{
    static const char *wrap_name[3] = { "repeat", "clamp", "mirror" };
    /* (u, v) for part 1, each with what it shows */
    static const struct { double u, v; const char *why; } pts[] = {
        { 0.125, 0.75, "centre of texel (0, 0): both give the texel" },
        { 0.25, 0.75, "u on the edge of columns 0 | 1: nearest takes 1, bilinear the mean" },
        { 0.5, 0.5, "the middle: nearest column 2 of the top row; bilinear the mean of 1 2 5 6" },
        { 0.3, 0.1, "near the bottom: bilinear reaches across the wrap to the top row" },
    };
    static const double us[4] = { -0.125, 1.125, 1.625, -1.875 };
    /* part 3: the textbook sampler at (u, v), the exact one at (u + du, v + dv) */
    static const struct { uvt_filter f; double u, v, du, dv; const char *why; } cmp[] = {
        { UVT_FILTER_BILINEAR, 0.5, 0.5, 0, 0, "texel i sits at x = i, not i + 0.5" },
        { UVT_FILTER_BILINEAR, 0.375, 0.5, 0.5 / W, -0.5 / H, "half a texel over, the same" },
        { UVT_FILTER_NEAREST, 0.3, 0.5, 0, 0, "(1 - v) H closes rows at the top" },
        { UVT_FILTER_NEAREST, 0.125, 0, 0, 0, "v = 0: y = H wraps to the top row" },
        { UVT_FILTER_NEAREST, -1e-30, 0.75, 0, 0, "u - floor(u) rounds to 1" },
    };
    uvt_image img;
    int i, j, w;

    if (uvt_image_new(&img, W, H, 1) != UVT_OK) return 1;
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) uvt_image_texel(&img, i, j)[0] = (float)(W * j + i);

    printf("1. nearest against bilinear (repeat); x = u W, y = v H from the bottom\n");
    for (i = 0; i < (int)(sizeof pts / sizeof pts[0]); i++)
        printf("   (u, v) = (%.3f, %.3f)  x = %.2f, y = %.2f  nearest %g  bilinear %g   %s\n", pts[i].u, pts[i].v,
               pts[i].u * W, pts[i].v * H, (double)at(&img, UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, pts[i].u, pts[i].v),
               (double)at(&img, UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, pts[i].u, pts[i].v), pts[i].why);
    /* Bilinear at (0.3, 0.1): x - 0.5 = 0.7 (columns 0, 1, f = 0.7) and
     * y - 0.5 = -0.3 (rows -1, 0 from the bottom, f = 0.7). Row -1 wraps
     * to the top row under repeat: lerp(0, 1, 0.7) = 0.7, the bottom row
     * lerp(4, 5, 0.7) = 4.7, and lerp(0.7, 4.7, 0.7) = 3.5. Clamp keeps
     * row -1 on the bottom row: 4.7. */
    printf("   (0.300, 0.100) bilinear under clamp %g: row -1 is the bottom row again\n",
           (double)at(&img, UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, 0.3, 0.1));

    printf("2. wrap modes, nearest along the top row (v = 0.75): column floor(u W), then wrapped\n");
    printf("   %-8s", "u");
    for (i = 0; i < 4; i++) printf(" %7.3f", us[i]);
    printf("\n   %-8s", "column");
    for (i = 0; i < 4; i++) printf(" %7d", (int)floor(us[i] * W));
    printf("\n");
    for (w = 0; w < 3; w++) {
        printf("   %-8s", wrap_name[w]);
        for (i = 0; i < 4; i++) printf(" %7g", (double)at(&img, UVT_FILTER_NEAREST, (uvt_wrap)w, us[i], 0.75));
        printf("\n");
    }
    /* At the left edge the bilinear footprint straddles column -1 and 0. */
    printf("   bilinear at (0, 0.75), columns -1 and 0 half each:");
    for (w = 0; w < 3; w++)
        printf(" %s %g", wrap_name[w], (double)at(&img, UVT_FILTER_BILINEAR, (uvt_wrap)w, 0.0, 0.75));
    printf("\n");

    printf("3. the textbook sampler against the exact one (repeat)\n");
    for (i = 0; i < (int)(sizeof cmp / sizeof cmp[0]); i++) {
        float tb = at_textbook(&img, cmp[i].f, UVT_WRAP_REPEAT, cmp[i].u, cmp[i].v);
        float ex = at(&img, cmp[i].f, UVT_WRAP_REPEAT, cmp[i].u + cmp[i].du, cmp[i].v + cmp[i].dv);
        printf("   %-8s (%g, %g): textbook %g, exact", cmp[i].f == UVT_FILTER_NEAREST ? "nearest" : "bilinear",
               cmp[i].u, cmp[i].v, (double)tb);
        if (cmp[i].du != 0 || cmp[i].dv != 0) printf(" at (%g, %g)", cmp[i].u + cmp[i].du, cmp[i].v + cmp[i].dv);
        printf(" %g (%s)\n", (double)ex, cmp[i].why);
    }
    uvt_image_free(&img);
    return 0;
}
