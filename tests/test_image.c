/* test_image.c - images, texture sampling (nearest, bilinear; repeat, clamp,
 * mirror) and the sRGB curves, checked against a binary128 (__float128)
 * evaluation of the definitions in image.h, written here independently:
 * x = u W, y = (1 - v) H computed exactly, floored, wrapped with a true mod.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <quadmath.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <uvtrace.h>

#include "check.h"
#include "testutil.h"

typedef __float128 quad;

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define next_real nextafterf
#else
#define next_real nextafter
#endif

static const uvt_real eps = UVT_REAL_EPSILON;

/* splitmix64: a fixed-seed generator, so every run tests the same cases. */
static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}
static double rng_unit(void) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0); }
static int rng_int(int n) { return (int)(rng_next() % (uint64_t)n); }

/* Rounds on purpose through a volatile (docs/NUMERICS.md: GCC 12 SLP). */
static uvt_real to_real(double d)
{
    volatile uvt_real r = (uvt_real)d;
    return r;
}

static const uvt_wrap wraps[3] = { UVT_WRAP_REPEAT, UVT_WRAP_CLAMP, UVT_WRAP_MIRROR };
static const char *wrap_name[3] = { "repeat", "clamp", "mirror" };

static uvt_sampler sampler(uvt_filter f, uvt_wrap wu, uvt_wrap wv)
{
    uvt_sampler s;
    s.filter = f;
    s.wrap_u = wu;
    s.wrap_v = wv;
    return s;
}

/* floor(s n) of the exact product, in binary128. */
static int floor_ref(uvt_real s, int n) { return (int)floorq((quad)s * n); }

static int same_color(uvt_color a, uvt_color b)
{
    return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a;
}

/* ---------------------------------------------------------------------
 * The reference: straightforward definitions in binary128. */

static int is_finite_q(uvt_real s) { return s - s == 0; }

/* Integer-valued k wrapped onto [0, n-1]. */
static int ref_wrap(quad k, int n, uvt_wrap w)
{
    quad m;
    if (w == UVT_WRAP_CLAMP) return k < 0 ? 0 : k >= n ? n - 1 : (int)k;
    if (w == UVT_WRAP_REPEAT) {
        m = fmodq(k, (quad)n);
        if (m < 0) m += n;
        return (int)m;
    }
    m = fmodq(k, (quad)(2 * n));
    if (m < 0) m += 2 * n;
    return m < n ? (int)m : 2 * n - 1 - (int)m;
}

typedef struct qcolor { quad c[4]; } qcolor;

static qcolor ref_texel(const uvt_image *img, int i, int j)
{
    /* expansion written out again from image.h's table */
    const float *t = img->data + ((size_t)j * (size_t)img->width + (size_t)i) * (size_t)img->channels;
    qcolor q;
    switch (img->channels) {
    case 1: q.c[0] = q.c[1] = q.c[2] = t[0]; q.c[3] = 1; break;
    case 2: q.c[0] = q.c[1] = q.c[2] = t[0]; q.c[3] = t[1]; break;
    case 3: q.c[0] = t[0]; q.c[1] = t[1]; q.c[2] = t[2]; q.c[3] = 1; break;
    default: q.c[0] = t[0]; q.c[1] = t[1]; q.c[2] = t[2]; q.c[3] = t[3]; break;
    }
    return q;
}

/* image.h's snap of a bilinear fraction, on the exact fraction: f <= tau
 * -> 0, f >= 1 - tau -> the next texel with f = 0, tau = 4 N epsilon. */
static void ref_snap(quad *i0, quad *f, int n)
{
    quad tau = 4 * (quad)n * (quad)eps;
    if (*f <= tau) *f = 0;
    else if (*f >= 1 - tau) *i0 += 1, *f = 0;
}

/* The stored row of row k: k itself (pixel coordinates, y down), or
 * H - 1 - wrap(k) when k counts from the bottom (texture space). */
static int ref_row(quad k, int H, uvt_wrap w, int from_bottom)
{
    int r = ref_wrap(k, H, w);
    return from_bottom ? H - 1 - r : r;
}

/* Sample at exact continuous texel coordinates: x to the right, y down
 * (from_bottom = 0) or up from the bottom (from_bottom = 1), the same rule
 * on both axes: texel k covers [k, k + 1). */
static qcolor ref_sample_xy(const uvt_image *img, uvt_sampler s, quad x, quad y, int from_bottom)
{
    int W = img->width, H = img->height, c;
    qcolor r, t00, t10, t01, t11;
    if (s.filter == UVT_FILTER_NEAREST)
        return ref_texel(img, ref_wrap(floorq(x), W, s.wrap_u), ref_row(floorq(y), H, s.wrap_v, from_bottom));
    {
        quad xs = x - (quad)0.5, ys = y - (quad)0.5, i0 = floorq(xs), j0 = floorq(ys);
        quad fx = xs - i0, fy = ys - j0;
        int a0, a1, b0, b1;
        ref_snap(&i0, &fx, W);
        ref_snap(&j0, &fy, H);
        a0 = ref_wrap(i0, W, s.wrap_u), a1 = ref_wrap(i0 + 1, W, s.wrap_u);
        b0 = ref_row(j0, H, s.wrap_v, from_bottom), b1 = ref_row(j0 + 1, H, s.wrap_v, from_bottom);
        t00 = ref_texel(img, a0, b0);
        t10 = ref_texel(img, a1, b0);
        t01 = ref_texel(img, a0, b1);
        t11 = ref_texel(img, a1, b1);
        for (c = 0; c < 4; c++)
            r.c[c] = (1 - fx) * (1 - fy) * t00.c[c] + fx * (1 - fy) * t10.c[c] +
                     (1 - fx) * fy * t01.c[c] + fx * fy * t11.c[c];
    }
    return r;
}

static qcolor ref_sample(const uvt_image *img, uvt_sampler s, uvt_real u, uvt_real v)
{
    /* x = u W, y = v H from the bottom: exact in binary128 (53 + 17 bits) */
    quad qu = is_finite_q(u) ? (quad)u : 0, qv = is_finite_q(v) ? (quad)v : 0;
    return ref_sample_xy(img, s, qu * img->width, qv * img->height, 1);
}

static qcolor ref_sample_px(const uvt_image *img, uvt_sampler s, uvt_real x, uvt_real y)
{
    return ref_sample_xy(img, s, is_finite_q(x) ? (quad)x : 0, is_finite_q(y) ? (quad)y : 0, 0);
}

static double color_diff(uvt_color g, qcolor w)
{
    double d = 0, e;
    e = fabs((double)((quad)g.r - w.c[0])); if (!(e <= d)) d = e;
    e = fabs((double)((quad)g.g - w.c[1])); if (!(e <= d)) d = e;
    e = fabs((double)((quad)g.b - w.c[2])); if (!(e <= d)) d = e;
    e = fabs((double)((quad)g.a - w.c[3])); if (!(e <= d)) d = e;
    return d;
}

/* Bilinear tolerance against the reference above, which applies the snap
 * to the exact fractions: the texel coordinates are computed in double in
 * both builds (one or two roundings, 2^-53 relative), so each fraction is
 * off by about N 2^-52 texels before it is rounded to float; then the two
 * float lerps, a few FLT_EPSILON for values in [0, 1]. The old float build
 * formed (1 - v) H in float: a fraction off by N FLT_EPSILON, 4096 FLT_EPSILON
 * on a 4096-texel axis, which this bound rejects. */
static double bilinear_tol(const uvt_image *img)
{
    return 8.0 * FLT_EPSILON + 8.0 * (double)(img->width + img->height) * DBL_EPSILON;
}

/* ---------------------------------------------------------------------
 * The 6 x 5 'F', red on blue, plus a distinct value per texel in green
 * and alpha, to expose flips, mirrors, transposes and channel swaps. */

#define FW 6
#define FH 5
static const char *const f_rows[FH] = {
    "#####.",
    "#.....",
    "###...",
    "#.....",
    "#.....",
};

static uvt_color f_expected(int i, int j)
{
    int ink = f_rows[j][i] == '#';
    return uvt_rgba(ink ? 1.0f : 0.0f, (float)(j * FW + i + 1) / 64.0f, ink ? 0.0f : 1.0f,
                    0.5f + (float)(i * FH + j) / 128.0f);
}

static void make_f(uvt_image *img)
{
    int i, j;
    CHECK_INT(uvt_image_new(img, FW, FH, 4), UVT_OK);
    for (j = 0; j < FH; j++)
        for (i = 0; i < FW; i++) {
            float *t = img->data + ((size_t)j * FW + (size_t)i) * 4; /* written by hand, not via set */
            uvt_color c = f_expected(i, j);
            t[0] = c.r; t[1] = c.g; t[2] = c.b; t[3] = c.a;
        }
}

static void test_f_image(void)
{
    uvt_image img;
    int i, j, f, a, b, bad = 0;
    uvt_color c;
    make_f(&img);
    /* Every texel centre returns that texel exactly: both filters, all
     * nine wrap combinations. */
    for (f = 0; f < 2; f++)
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                for (j = 0; j < FH; j++)
                    for (i = 0; i < FW; i++) {
                        uvt_real u = (i + UVT_R(0.5)) / FW, v = 1 - (j + UVT_R(0.5)) / FH;
                        c = uvt_image_sample(&img, sampler((uvt_filter)f, wraps[a], wraps[b]), uvt_v2(u, v));
                        if (!same_color(c, f_expected(i, j))) {
                            if (bad++ < 5)
                                fprintf(stderr, "  texel (%d,%d) filter %d %s/%s: got %g %g %g %g\n", i, j, f,
                                        wrap_name[a], wrap_name[b], c.r, c.g, c.b, c.a);
                        }
                        /* the same centre in pixel coordinates */
                        c = uvt_image_sample_px(&img, sampler((uvt_filter)f, wraps[a], wraps[b]),
                                                uvt_v2(i + UVT_R(0.5), j + UVT_R(0.5)));
                        if (!same_color(c, f_expected(i, j))) bad++;
                    }
    CHECK_INT(bad, 0);
    /* The top-left stored texel is at (u, v) ~ (0, 1) and is ink (red);
     * the bottom-right one is at (1, 0) and is background (blue). */
    c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                         uvt_v2(UVT_R(0.01), UVT_R(0.99)));
    CHECK(c.r == 1 && c.b == 0 && c.g == 1.0f / 64);
    c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                         uvt_v2(UVT_R(0.99), UVT_R(0.01)));
    CHECK(c.r == 0 && c.b == 1 && c.g == 30.0f / 64);
    /* The F's top bar runs along v ~ 0.9 from u = 0 to 5/6: ink at
     * (0.75, 0.9), background at (0.9, 0.9); the middle bar is shorter. */
    c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                         uvt_v2(UVT_R(0.75), UVT_R(0.9)));
    CHECK(c.r == 1);
    c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                         uvt_v2(UVT_R(0.9), UVT_R(0.9)));
    CHECK(c.r == 0);
    c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                         uvt_v2(UVT_R(0.75), UVT_R(0.5)));
    CHECK(c.r == 0);
    /* uvt_image_get reads stored (column, row) and agrees with set */
    c = uvt_image_get(&img, 2, 1);
    CHECK(same_color(c, f_expected(2, 1)));
    CHECK(img.data[(1 * 6 + 2) * 4 + 1] == 9.0f / 64); /* header's layout example, in RGBA */
    uvt_image_free(&img);
}

/* Texel centres on larger images with arbitrary values (zeros next to
 * non-zeros, non-dyadic): u = (i + 0.5) / W and v = 1 - (j + 0.5) / H are
 * rounded, yet both filters must return the texel exactly. */
static void test_centres_exact(void)
{
    static const int sizes[5][2] = { { 37, 23 }, { 1000, 7 }, { 3, 999 }, { 4096, 3 }, { 1, 4096 } };
    int s, i, j, f, bad = 0, n = 0;
    for (s = 0; s < 5; s++) {
        uvt_image img;
        int W = sizes[s][0], H = sizes[s][1];
        size_t k;
        CHECK_INT(uvt_image_new(&img, W, H, 4), UVT_OK);
        for (k = 0; k < (size_t)W * (size_t)H * 4; k++) img.data[k] = rng_int(3) ? (float)rng_unit() : 0.0f;
        for (f = 0; f < 2; f++)
            for (j = 0; j < H; j++)
                for (i = 0; i < W; i++) {
                    uvt_sampler sm = sampler((uvt_filter)f, wraps[(i + j) % 3], wraps[(i + 2 * j) % 3]);
                    uvt_real u = (i + UVT_R(0.5)) / (uvt_real)W, v = 1 - (j + UVT_R(0.5)) / (uvt_real)H;
                    uvt_color want = uvt_image_get(&img, i, j);
                    n++;
                    if (!same_color(uvt_image_sample(&img, sm, uvt_v2(u, v)), want)) {
                        if (bad++ < 5) fprintf(stderr, "  centre (%d,%d) of %dx%d filter %d\n", i, j, W, H, f);
                    }
                }
        uvt_image_free(&img);
    }
    CHECK_INT(bad, 0);
    printf("# texel centres: %d samples, %d not exactly the texel\n", n, bad);
}

/* The 2 x 2 worked numbers of image.h. */
static void test_worked_numbers(void)
{
    uvt_image img;
    int i;
    uvt_sampler nc = sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
    uvt_sampler bc = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
    uvt_sampler nr = sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    uvt_sampler nm = sampler(UVT_FILTER_NEAREST, UVT_WRAP_MIRROR, UVT_WRAP_MIRROR);
    CHECK_INT(uvt_image_new(&img, 2, 2, 1), UVT_OK);
    for (i = 0; i < 4; i++) img.data[i] = (float)(i + 1);
    CHECK(uvt_image_sample(&img, nc, uvt_v2(UVT_R(0.25), UVT_R(0.75))).r == 1);
    CHECK(uvt_image_sample(&img, nc, uvt_v2(UVT_R(0.25), UVT_R(0.25))).r == 3);
    CHECK(uvt_image_sample(&img, nc, uvt_v2(UVT_R(0.49), UVT_R(0.75))).r == 1);
    CHECK(uvt_image_sample(&img, nc, uvt_v2(UVT_R(0.5), UVT_R(0.75))).r == 2);
    CHECK(uvt_image_sample(&img, bc, uvt_v2(UVT_R(0.5), UVT_R(0.5))).r == 2.5f);
    CHECK(uvt_image_sample(&img, bc, uvt_v2(UVT_R(0.5), UVT_R(0.25))).r == 3.5f);
    /* NaN is 0: the corner (0, 0), the bottom-left texel in every wrap mode
     * (before the rule was the same on both axes, repeat gave the top-left, 1) */
    CHECK(uvt_image_sample(&img, nc, uvt_v2((uvt_real)NAN, (uvt_real)NAN)).r == 3);
    CHECK(uvt_image_sample(&img, nm, uvt_v2((uvt_real)NAN, (uvt_real)NAN)).r == 3);
    CHECK(uvt_image_sample(&img, nr, uvt_v2((uvt_real)NAN, (uvt_real)NAN)).r == 3);
    uvt_image_free(&img);
    /* W = 4 row: u = -0.25, 1, 1024.3 -> columns (repeat, clamp, mirror) */
    CHECK_INT(uvt_image_new(&img, 4, 1, 1), UVT_OK);
    for (i = 0; i < 4; i++) img.data[i] = (float)i;
    {
        static const double us[3] = { -0.25, 1.0, 1024.3 };
        static const int want[3][3] = { { 3, 0, 0 }, { 0, 3, 3 }, { 1, 3, 1 } };
        int k, w;
        for (k = 0; k < 3; k++)
            for (w = 0; w < 3; w++) {
                uvt_color c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, wraps[w], UVT_WRAP_CLAMP),
                                               uvt_v2(to_real(us[k]), UVT_R(0.5)));
                CHECK_INT((int)c.r, want[k][w]);
            }
    }
    uvt_image_free(&img);
}

/* The same texel rule on both axes (CONVENTIONS 6): texel k of an axis of
 * N covers [k / N, (k + 1) / N), closed at its low end, in u (from the left)
 * and in v (from the bottom). On a 3 x 4 image whose value is the row
 * counted from the bottom (10 r) plus the column: v = 0 is the bottom row in
 * every wrap mode; v = 1 is the bottom row under repeat, the top row under
 * clamp and mirror; v = k / 4 exactly starts row k. Every v check here
 * failed with the old rule, which floored y = (1 - v) H from the top. */
static void test_same_rule_both_axes(void)
{
    uvt_image img;
    int i, j, w, k;
    CHECK_INT(uvt_image_new(&img, 3, 4, 1), UVT_OK);
    for (j = 0; j < 4; j++)
        for (i = 0; i < 3; i++) img.data[j * 3 + i] = (float)(10 * (3 - j) + i);
    for (w = 0; w < 3; w++) {
        uvt_sampler sm = sampler(UVT_FILTER_NEAREST, wraps[w], wraps[w]);
        /* v = 0 and -0: the bottom row, like u = 0 is the left column */
        CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(0, 0)).r, 0);
        CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(-UVT_R(0.0), -UVT_R(0.0))).r, 0);
        /* v = k / 4 exactly: row k from the bottom; just below: row k - 1
         * (the same as u = k / 3 and just below it, on the columns) */
        for (k = 1; k < 4; k++) {
            uvt_real v = (uvt_real)k / 4, vb = next_real(v, 0);
            CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(UVT_R(0.5), v)).r, 10 * k + 1);
            CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(UVT_R(0.5), vb)).r, 10 * (k - 1) + 1);
        }
        for (k = 1; k < 3; k++) {
            uvt_real u = (uvt_real)k / 3, ub = next_real(u, 0);
            int want = floor_ref(u, 3);
            CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(u, UVT_R(0.1))).r, want);
            CHECK_INT((int)uvt_image_sample(&img, sm, uvt_v2(ub, UVT_R(0.1))).r, floor_ref(ub, 3));
        }
    }
    /* v = 1 (and u = 1): repeat wraps to the bottom row (left column),
     * clamp and mirror give the top row (right column) */
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                    uvt_v2(1, 1)).r, 0);
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                    uvt_v2(1, 1)).r, 32);
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_MIRROR, UVT_WRAP_MIRROR),
                                    uvt_v2(1, 1)).r, 32);
    /* mirror: v = 2 is the bottom row again, v = 1.25 the row below the top */
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_MIRROR, UVT_WRAP_MIRROR),
                                    uvt_v2(UVT_R(0.5), 2)).r, 1);
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_MIRROR, UVT_WRAP_MIRROR),
                                    uvt_v2(UVT_R(0.5), UVT_R(1.25))).r, 21);
    /* repeat: v = -0.25 is row 3 (the top), as u = -1/3 is column 2 */
    CHECK_INT((int)uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                    uvt_v2(UVT_R(0.5), UVT_R(-0.25))).r, 31);
    /* Bilinear, v H - 0.5 from the bottom: v = 0.125 is the bottom row's
     * centre, exactly; v = 0.25 halfway between rows 0 and 1 (from the
     * bottom); v = 0 under repeat: halfway between the bottom row and the
     * top row (wrapped), under clamp the bottom row. */
    {
        uvt_sampler br = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_REPEAT);
        uvt_sampler bc = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
        uvt_real uc = UVT_R(0.5); /* column 1's centre */
        CHECK(uvt_image_sample(&img, bc, uvt_v2(uc, UVT_R(0.125))).r == 1.0f);
        CHECK(uvt_image_sample(&img, bc, uvt_v2(uc, UVT_R(0.25))).r == 6.0f);
        CHECK(uvt_image_sample(&img, br, uvt_v2(uc, 0)).r == 16.0f);
        CHECK(uvt_image_sample(&img, bc, uvt_v2(uc, 0)).r == 1.0f);
    }
    /* uvt_image_sample_px (y down from the top) keeps its definition:
     * y = 0 is the top row, y = 4 wraps to it under repeat */
    CHECK_INT((int)uvt_image_sample_px(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                       uvt_v2(0, 0)).r, 30);
    CHECK_INT((int)uvt_image_sample_px(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                       uvt_v2(0, 4)).r, 30);
    CHECK_INT((int)uvt_image_sample_px(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                       uvt_v2(0, 4)).r, 0);
    uvt_image_free(&img);
}

/* ---------------------------------------------------------------------
 * Hard coordinates against the reference, on 1x1, 3x5, 4096x3 and 3x4096. */

static void fill_distinct(uvt_image *img)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    for (k = 0; k < n; k++) img->data[k] = (float)rng_unit();
}

static int n_special;
static uvt_real special[32];

static void make_specials(void)
{
    int n = 0;
    special[n++] = -1;
    special[n++] = UVT_R(-0.25);
    special[n++] = 0;
    special[n++] = -UVT_R(0.0);
    special[n++] = next_real(UVT_R(1), UVT_R(0)); /* 1 - ulp */
    special[n++] = 1;
    special[n++] = next_real(UVT_R(1), UVT_R(2));
    special[n++] = to_real(1024.3);
    special[n++] = to_real(-1024.3);
    special[n++] = (uvt_real)NAN;
    special[n++] = (uvt_real)INFINITY;
    special[n++] = -(uvt_real)INFINITY;
    special[n++] = to_real(-1e-30);
    special[n++] = to_real(1e-30);
    special[n++] = UVT_R(0.5);
    special[n++] = UVT_R(1) / 3;
    special[n++] = UVT_R(2) / 3;
    special[n++] = next_real(UVT_R(2), UVT_R(0));
    special[n++] = 2;
    special[n++] = to_real(-1.75);
    special[n++] = to_real(12345.6789);
    special[n++] = to_real(1e15);
    special[n++] = to_real(-3.3e14 - 0.25);
    special[n++] = to_real(5e6 + 0.5);
    n_special = n;
}

/* Beyond what the binary128 reference evaluates exactly (1 - v needs more
 * than 113 bits): only checked for staying in bounds and being a texel. */
static const double extremes[] = { 1e300, -1e300, 3e38, -3e38, 1e-310, -1e-310, 1e-45, -1e-45 };
#define N_EXTREMES ((int)(sizeof extremes / sizeof extremes[0]))

typedef struct stats {
    long samples, nearest_bad, bilinear_bad;
    double worst_bilinear; /* in units of the tolerance */
} stats;

static void compare_one(const uvt_image *img, uvt_sampler s, uvt_real u, uvt_real v, int px, stats *st)
{
    uvt_color g = px ? uvt_image_sample_px(img, s, uvt_v2(u, v)) : uvt_image_sample(img, s, uvt_v2(u, v));
    qcolor w = px ? ref_sample_px(img, s, u, v) : ref_sample(img, s, u, v);
    double d = color_diff(g, w), tol = bilinear_tol(img);
    st->samples++;
    if (s.filter == UVT_FILTER_NEAREST) {
        if (d != 0) {
            if (st->nearest_bad++ < 5)
                fprintf(stderr, "  nearest %dx%d %s/%s px=%d (%.9g, %.9g): got %.9g want %.9g\n", img->width,
                        img->height, wrap_name[s.wrap_u], wrap_name[s.wrap_v], px, (double)u, (double)v,
                        (double)g.r, (double)w.c[0]);
        }
    } else {
        if (!(d / tol <= st->worst_bilinear)) st->worst_bilinear = d / tol;
        if (!(d <= tol)) {
            if (st->bilinear_bad++ < 5)
                fprintf(stderr, "  bilinear %dx%d %s/%s px=%d (%.9g, %.9g): got %.9g want %.9g\n", img->width,
                        img->height, wrap_name[s.wrap_u], wrap_name[s.wrap_v], px, (double)u, (double)v,
                        (double)g.r, (double)w.c[0]);
        }
    }
}

static void test_hard_coordinates(void)
{
    static const int sizes[5][2] = { { 1, 1 }, { 3, 5 }, { 4096, 3 }, { 3, 4096 }, { 7, 2 } };
    stats st;
    int s, f, a, b, i, k;
    memset(&st, 0, sizeof st);
    make_specials();
    for (s = 0; s < 5; s++) {
        uvt_image img;
        CHECK_INT(uvt_image_new(&img, sizes[s][0], sizes[s][1], 4), UVT_OK);
        fill_distinct(&img);
        for (f = 0; f < 2; f++)
            for (a = 0; a < 3; a++)
                for (b = 0; b < 3; b++) {
                    uvt_sampler sm = sampler((uvt_filter)f, wraps[a], wraps[b]);
                    /* every special u against every special v */
                    for (i = 0; i < n_special; i++)
                        for (k = 0; k < n_special; k++) {
                            compare_one(&img, sm, special[i], special[k], 0, &st);
                            compare_one(&img, sm, special[i] * img.width, special[k] * img.height, 1, &st);
                        }
                    /* texel boundaries k / N and their neighbours, where a
                     * rounded u N lands on an integer */
                    for (i = 0; i < 400; i++) {
                        int n = img.width > img.height ? img.width : img.height;
                        uvt_real e = (uvt_real)(rng_int(3 * n + 1) - n) / (uvt_real)n, o;
                        int steps = rng_int(5) - 2;
                        uvt_real base2 = (uvt_real)(rng_int(3 * n + 1) - n) / (uvt_real)n;
                        while (steps > 0) { e = next_real(e, UVT_REAL_MAX); steps--; }
                        while (steps < 0) { e = next_real(e, -UVT_REAL_MAX); steps++; }
                        o = to_real(rng_unit() * 3 - 1);
                        compare_one(&img, sm, e, o, 0, &st);
                        compare_one(&img, sm, o, e, 0, &st);
                        compare_one(&img, sm, e, base2, 0, &st);
                    }
                    /* random coordinates at many scales */
                    for (i = 0; i < 300; i++) {
                        double mag = pow(10.0, rng_unit() * 7 - 2);
                        uvt_real u = to_real((rng_unit() * 2 - 1) * mag);
                        uvt_real v = to_real((rng_unit() * 2 - 1) * mag);
                        compare_one(&img, sm, u, v, 0, &st);
                        compare_one(&img, sm, u * img.width, v * img.height, 1, &st);
                    }
                }
        uvt_image_free(&img);
    }
    CHECK_INT(st.nearest_bad, 0);
    CHECK_INT(st.bilinear_bad, 0);
    printf("# hard coordinates: %ld samples vs binary128, nearest mismatches %ld, worst bilinear error %.3g of its tolerance\n",
           st.samples, st.nearest_bad, st.worst_bilinear);
}

/* What the fma correction buys: floor(fl(u W)) without it, on texel
 * boundaries u = k / W rounded, disagrees with floor of the exact product. */
static void measure_naive_floor(void)
{
    long naive_bad = 0, total = 0, ours_bad = 0;
    int W, k;
    uvt_image img;
    for (W = 1; W <= 300; W++) {
        CHECK_INT(uvt_image_new(&img, W, 1, 1), UVT_OK);
        for (k = 0; k < W; k++) img.data[k] = (float)k;
        for (k = 0; k <= W; k++) {
            uvt_real u = (uvt_real)k / (uvt_real)W;
            quad exact = floorq((quad)u * W);
            uvt_real p = u * (uvt_real)W;
            int naive = (int)uvt_floor(p), ours;
            uvt_color c = uvt_image_sample(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                           uvt_v2(u, UVT_R(0.5)));
            int want = exact < 0 ? 0 : exact >= W ? W - 1 : (int)exact;
            naive = naive < 0 ? 0 : naive >= W ? W - 1 : naive;
            ours = (int)c.r;
            total++;
            if (naive != want) naive_bad++;
            if (ours != want) ours_bad++;
        }
        uvt_image_free(&img);
    }
    CHECK_INT(ours_bad, 0);
    printf("# texel boundaries k/W, W <= 300: naive floor(fl(uW)) wrong in %ld of %ld, ours in %ld\n", naive_bad,
           total, ours_bad);
}

/* ---------------------------------------------------------------------
 * Constant textures: the lerp form is exact; the four-weight form is not. */

static void test_constant(void)
{
    static const float vals[4] = { 0.3f, 0.7f, 1.0f / 3.0f, 0.123456f };
    uvt_image img;
    int i, j, f, a, bad = 0, naive_bad = 0, naive_total = 0;
    CHECK_INT(uvt_image_new(&img, 7, 5, 4), UVT_OK);
    for (j = 0; j < 5; j++)
        for (i = 0; i < 7; i++) {
            float *t = uvt_image_texel(&img, i, j);
            t[0] = vals[0]; t[1] = vals[1]; t[2] = vals[2]; t[3] = vals[3];
        }
    for (f = 0; f < 2; f++)
        for (a = 0; a < 3; a++)
            for (i = 0; i < 3000; i++) {
                double mag = i < 1500 ? 2.0 : 1e5;
                uvt_real u = to_real((rng_unit() * 2 - 1) * mag), v = to_real((rng_unit() * 2 - 1) * mag);
                uvt_color c = uvt_image_sample(&img, sampler((uvt_filter)f, wraps[a], wraps[(a + i) % 3]),
                                               uvt_v2(u, v));
                if (c.r != vals[0] || c.g != vals[1] || c.b != vals[2] || c.a != vals[3]) bad++;
            }
    CHECK_INT(bad, 0);
    /* the four-weight form on the same kind of fractions, in float */
    for (i = 0; i < 100000; i++) {
        volatile float fx = (float)rng_unit(), fy = (float)rng_unit();
        int c;
        for (c = 0; c < 4; c++) {
            float x = vals[c];
            float w = (1 - fx) * (1 - fy) * x + fx * (1 - fy) * x + (1 - fx) * fy * x + fx * fy * x;
            naive_total++;
            if (w != x) naive_bad++;
        }
    }
    CHECK(naive_bad > 0); /* the hazard is real, or this test would be pointless */
    printf("# constant texture: lerp form inexact in %d of 18000 samples; four-weight form inexact in %.1f%%\n", bad,
           100.0 * naive_bad / naive_total);
    uvt_image_free(&img);
}

/* ---------------------------------------------------------------------
 * Means, symmetries, 1x1. */

static void test_mean_and_symmetry(void)
{
    uvt_image img;
    int i, j, a, bad_mirror = 0, bad_repeat = 0;
    uvt_sampler bc = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
    CHECK_INT(uvt_image_new(&img, 5, 4, 1), UVT_OK);
    for (i = 0; i < 20; i++) img.data[i] = (float)((i * 7) % 20) / 16.0f;
    /* halfway between horizontal neighbours (i, j) and (i+1, j) */
    for (j = 0; j < 4; j++)
        for (i = 0; i + 1 < 5; i++) {
            uvt_real u = (uvt_real)(i + 1) / 5, v = 1 - (j + UVT_R(0.5)) / 4;
            float want = (uvt_image_get(&img, i, j).r + uvt_image_get(&img, i + 1, j).r) / 2;
            CHECK_NEAR(uvt_image_sample(&img, bc, uvt_v2(u, v)).r, want, 2 * FLT_EPSILON + 40 * eps);
        }
    /* halfway between vertical neighbours (i, j) and (i, j+1) */
    for (j = 0; j + 1 < 4; j++)
        for (i = 0; i < 5; i++) {
            uvt_real u = (i + UVT_R(0.5)) / 5, v = 1 - (uvt_real)(j + 1) / 4;
            float want = (uvt_image_get(&img, i, j).r + uvt_image_get(&img, i, j + 1).r) / 2;
            CHECK_NEAR(uvt_image_sample(&img, bc, uvt_v2(u, v)).r, want, 2 * FLT_EPSILON + 40 * eps);
        }
    /* repeat: u and u + k alike; mirror: u, -u, 2 - u and u + 2 alike. With
     * u a multiple of 2^-10 every step is exact, so equality is exact. */
    for (a = 0; a < 2; a++)
        for (i = 0; i < 2000; i++) {
            uvt_sampler s = sampler((uvt_filter)a, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
            uvt_sampler m = sampler((uvt_filter)a, UVT_WRAP_MIRROR, UVT_WRAP_MIRROR);
            uvt_real u = (uvt_real)(rng_int(2048) - 1024) / 1024, v = (uvt_real)(rng_int(2048) - 1024) / 1024;
            uvt_real k = (uvt_real)(rng_int(11) - 5), l = (uvt_real)(rng_int(11) - 5);
            uvt_color c0 = uvt_image_sample(&img, s, uvt_v2(u, v));
            if (!same_color(c0, uvt_image_sample(&img, s, uvt_v2(u + k, v + l)))) bad_repeat++;
            c0 = uvt_image_sample(&img, m, uvt_v2(u, v));
            if (!same_color(c0, uvt_image_sample(&img, m, uvt_v2(u + 2 * k, v + 2 * l)))) bad_mirror++;
            if (a == 1) { /* bilinear: symmetric about every integer u */
                if (!same_color(c0, uvt_image_sample(&img, m, uvt_v2(-u, v)))) bad_mirror++;
                if (!same_color(c0, uvt_image_sample(&img, m, uvt_v2(2 - u, 2 - v)))) bad_mirror++;
            } else {
                /* nearest: the same away from texel boundaries */
                uvt_real w = (uvt_real)(rng_int(1000) + UVT_R(0.37)) / 1000 * 2 - 1;
                c0 = uvt_image_sample(&img, m, uvt_v2(w, v + UVT_R(0.01)));
                if (!same_color(c0, uvt_image_sample(&img, m, uvt_v2(-w, v + UVT_R(0.01))))) bad_mirror++;
            }
        }
    CHECK_INT(bad_repeat, 0);
    CHECK_INT(bad_mirror, 0);
    /* mirror reflects: just past u = 1 reads the last column, not the first */
    {
        uvt_sampler m = sampler(UVT_FILTER_NEAREST, UVT_WRAP_MIRROR, UVT_WRAP_CLAMP);
        uvt_sampler r = sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_CLAMP);
        CHECK(uvt_image_sample(&img, m, uvt_v2(UVT_R(1.05), UVT_R(0.9))).r == uvt_image_get(&img, 4, 0).r);
        CHECK(uvt_image_sample(&img, r, uvt_v2(UVT_R(1.05), UVT_R(0.9))).r == uvt_image_get(&img, 0, 0).r);
        CHECK(uvt_image_sample(&img, m, uvt_v2(UVT_R(-0.05), UVT_R(0.9))).r == uvt_image_get(&img, 0, 0).r);
        CHECK(uvt_image_sample(&img, r, uvt_v2(UVT_R(-0.05), UVT_R(0.9))).r == uvt_image_get(&img, 4, 0).r);
    }
    uvt_image_free(&img);
}

static void test_one_by_one(void)
{
    uvt_image img;
    int f, a, b, i, k, bad = 0;
    uvt_color want = uvt_rgba(0.25f, 0.5f, 0.75f, 0.125f);
    CHECK_INT(uvt_image_new(&img, 1, 1, 4), UVT_OK);
    uvt_image_set(&img, 0, 0, want);
    make_specials();
    special[n_special++] = UVT_REAL_MAX;
    special[n_special++] = -UVT_REAL_MAX;
    for (f = 0; f < 2; f++)
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                for (i = 0; i < n_special; i++)
                    for (k = 0; k < n_special; k++) {
                        uvt_sampler s = sampler((uvt_filter)f, wraps[a], wraps[b]);
                        if (!same_color(uvt_image_sample(&img, s, uvt_v2(special[i], special[k])), want)) bad++;
                        if (!same_color(uvt_image_sample_px(&img, s, uvt_v2(special[i], special[k])), want)) bad++;
                    }
    CHECK_INT(bad, 0);
    uvt_image_free(&img);
}

/* Extreme coordinates (and UVT_REAL_MAX): nearest returns one of the texels,
 * bilinear a value within the texel range; ASan and valgrind watch the reads. */
static void test_extremes(void)
{
    uvt_image img;
    uvt_real xs[N_EXTREMES + 4];
    int n = 0, i, k, f, a, b, j, bad = 0;
    for (i = 0; i < N_EXTREMES; i++) xs[n++] = to_real(extremes[i]);
    xs[n++] = UVT_REAL_MAX;
    xs[n++] = -UVT_REAL_MAX;
    xs[n++] = to_real(0.999999);
    xs[n++] = to_real(-0.999999);
    CHECK_INT(uvt_image_new(&img, 3, 5, 1), UVT_OK);
    for (i = 0; i < 15; i++) img.data[i] = (float)(i + 1);
    for (f = 0; f < 2; f++)
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                for (i = 0; i < n; i++)
                    for (k = 0; k < n; k++) {
                        uvt_sampler s = sampler((uvt_filter)f, wraps[a], wraps[b]);
                        float r[2];
                        r[0] = uvt_image_sample(&img, s, uvt_v2(xs[i], xs[k])).r;
                        r[1] = uvt_image_sample_px(&img, s, uvt_v2(xs[i], xs[k])).r;
                        for (j = 0; j < 2; j++) {
                            if (!(r[j] >= 1 && r[j] <= 15)) bad++;
                            if (f == 0 && r[j] != floorf(r[j])) bad++;
                        }
                    }
    CHECK_INT(bad, 0);
    uvt_image_free(&img);
}

/* ---------------------------------------------------------------------
 * Channels, get/set, invalid images. */

static void test_channels(void)
{
    uvt_image img;
    uvt_color c, in = uvt_rgba(0.25f, 0.5f, 0.75f, 0.125f);
    int ch;
    for (ch = 1; ch <= 4; ch++) {
        CHECK_INT(uvt_image_new(&img, 3, 2, ch), UVT_OK);
        uvt_image_set(&img, 2, 1, in);
        c = uvt_image_get(&img, 2, 1);
        switch (ch) {
        case 1: CHECK(c.r == 0.25f && c.g == 0.25f && c.b == 0.25f && c.a == 1); break;
        case 2: CHECK(c.r == 0.25f && c.g == 0.25f && c.b == 0.25f && c.a == 0.125f); break;
        case 3: CHECK(c.r == 0.25f && c.g == 0.5f && c.b == 0.75f && c.a == 1); break;
        default: CHECK(same_color(c, in)); break;
        }
        CHECK(img.data[(1 * 3 + 2) * (size_t)ch] == 0.25f);
        /* zero-filled elsewhere; the get -> set round trip is the identity */
        c = uvt_image_get(&img, 0, 0);
        CHECK(c.r == 0 && c.g == 0 && c.b == 0 && c.a == (ch == 2 || ch == 4 ? 0.0f : 1.0f));
        uvt_image_set(&img, 0, 0, uvt_image_get(&img, 2, 1));
        CHECK(same_color(uvt_image_get(&img, 0, 0), uvt_image_get(&img, 2, 1)));
        /* out of range: magenta, and set writes nothing */
        c = uvt_image_get(&img, 3, 0);
        CHECK(same_color(c, uvt_rgba(1, 0, 1, 1)));
        CHECK(same_color(uvt_image_get(&img, -1, 0), uvt_rgba(1, 0, 1, 1)));
        CHECK(same_color(uvt_image_get(&img, 0, 2), uvt_rgba(1, 0, 1, 1)));
        uvt_image_set(&img, 3, 0, in);
        uvt_image_set(&img, -1, -1, in);
        uvt_image_set(&img, 0, 2, in);
        CHECK(uvt_image_get(&img, 1, 0).r == 0 && uvt_image_get(&img, 0, 1).r == 0);
        uvt_image_free(&img);
    }
    /* invalid images sample as magenta */
    {
        uvt_sampler s = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
        uvt_image bad;
        float texel[4] = { 0, 0, 0, 0 };
        uvt_color m = uvt_rgba(1, 0, 1, 1);
        CHECK(same_color(uvt_image_sample(NULL, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), m));
        memset(&bad, 0, sizeof bad);
        CHECK(same_color(uvt_image_sample(&bad, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), m));
        bad.width = bad.height = 1;
        bad.channels = 5;
        bad.data = texel;
        CHECK(same_color(uvt_image_sample(&bad, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), m));
        CHECK(same_color(uvt_image_sample_px(&bad, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), m));
        bad.channels = 4;
        bad.width = 0;
        CHECK(same_color(uvt_image_sample(&bad, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), m));
        CHECK(same_color(uvt_image_get(&bad, 0, 0), m));
        bad.width = 1;
        CHECK(same_color(uvt_image_sample(&bad, s, uvt_v2(UVT_R(0.5), UVT_R(0.5))), uvt_rgba(0, 0, 0, 0)));
        CHECK(same_color(uvt_image_get(NULL, 0, 0), m));
        uvt_image_set(NULL, 0, 0, m); /* harmless */
    }
}

static void test_new_limits(void)
{
    uvt_image img;
    size_t k;
    int zero = 1;
#define EXPECT_FAIL(w, h, c, st)                                                                 \
    do {                                                                                         \
        img.width = img.height = img.channels = 7;                                               \
        img.data = (float *)&img;                                                                \
        CHECK_INT(uvt_image_new(&img, (w), (h), (c)), (st));                                     \
        CHECK(img.width == 0 && img.height == 0 && img.channels == 0 && img.data == NULL);       \
    } while (0)
    EXPECT_FAIL(0, 5, 3, UVT_ERR_ARG);
    EXPECT_FAIL(5, 0, 3, UVT_ERR_ARG);
    EXPECT_FAIL(-1, 5, 3, UVT_ERR_ARG);
    EXPECT_FAIL(5, -7, 3, UVT_ERR_ARG);
    EXPECT_FAIL(INT_MIN, INT_MIN, 3, UVT_ERR_ARG);
    EXPECT_FAIL(5, 5, 0, UVT_ERR_ARG);
    EXPECT_FAIL(5, 5, 5, UVT_ERR_ARG);
    EXPECT_FAIL(5, 5, -1, UVT_ERR_ARG);
    EXPECT_FAIL(70000, 1, 1, UVT_ERR_LIMIT);
    EXPECT_FAIL(1, 70000, 1, UVT_ERR_LIMIT);
    EXPECT_FAIL(65537, 1, 1, UVT_ERR_LIMIT);
    EXPECT_FAIL(INT_MAX, INT_MAX, 4, UVT_ERR_LIMIT);
    EXPECT_FAIL(65536, 65536, 4, UVT_ERR_LIMIT);   /* 2^34 floats */
    EXPECT_FAIL(65536, 65536, 1, UVT_ERR_LIMIT);   /* 2^32: wraps to 0 in 32-bit size_t arithmetic */
    EXPECT_FAIL(16384, 16385, 1, UVT_ERR_LIMIT);   /* just above 2^28 */
    EXPECT_FAIL(8192, 8192, 5, UVT_ERR_ARG);       /* channels checked before size */
    CHECK_INT(uvt_image_new(NULL, 1, 1, 1), UVT_ERR_ARG);
#undef EXPECT_FAIL
    /* the limits themselves are allowed: a 65536 x 1 row */
    CHECK_INT(uvt_image_new(&img, 65536, 1, 4), UVT_OK);
    CHECK(img.width == 65536 && img.height == 1 && img.channels == 4 && img.data != NULL);
    for (k = 0; k < (size_t)65536 * 4; k++)
        if (img.data[k] != 0) zero = 0;
    CHECK(zero);
    uvt_image_free(&img);
    CHECK(img.data == NULL && img.width == 0 && img.height == 0 && img.channels == 0);
    uvt_image_free(&img);
    uvt_image_free(NULL);
}

/* ---------------------------------------------------------------------
 * The textbook sampler, uvt_image_sample_chapter (image.h, "THE TEXTBOOK
 * VERSION"): its own definitions in binary128 (its rounding error), and
 * where it agrees with the exact sampler and where it differs. */

/* The textbook's coordinate wrap, exactly. */
static quad ref_chapter_wrap(quad s, uvt_wrap w)
{
    quad t;
    if (w == UVT_WRAP_REPEAT) return s - floorq(s);
    if (w == UVT_WRAP_MIRROR) {
        t = s - 2 * floorq(s / 2);
        return t > 1 ? 2 - t : t;
    }
    return s < 0 ? 0 : s > 1 ? 1 : s;
}

static qcolor ref_chapter(const uvt_image *img, uvt_sampler s, uvt_real u, uvt_real v)
{
    int W = img->width, H = img->height, c;
    quad x = ref_chapter_wrap(is_finite_q(u) ? (quad)u : 0, s.wrap_u) * W;
    quad y = (1 - ref_chapter_wrap(is_finite_q(v) ? (quad)v : 0, s.wrap_v)) * H;
    quad i0 = floorq(x), j0 = floorq(y), fx = x - i0, fy = y - j0;
    qcolor r, t00, t10, t01, t11;
    if (s.filter == UVT_FILTER_NEAREST) return ref_texel(img, ref_wrap(i0, W, s.wrap_u), ref_wrap(j0, H, s.wrap_v));
    t00 = ref_texel(img, ref_wrap(i0, W, s.wrap_u), ref_wrap(j0, H, s.wrap_v));
    t10 = ref_texel(img, ref_wrap(i0 + 1, W, s.wrap_u), ref_wrap(j0, H, s.wrap_v));
    t01 = ref_texel(img, ref_wrap(i0, W, s.wrap_u), ref_wrap(j0 + 1, H, s.wrap_v));
    t11 = ref_texel(img, ref_wrap(i0 + 1, W, s.wrap_u), ref_wrap(j0 + 1, H, s.wrap_v));
    for (c = 0; c < 4; c++)
        r.c[c] = (1 - fx) * (1 - fy) * t00.c[c] + fx * (1 - fy) * t10.c[c] + (1 - fx) * fy * t01.c[c] +
                 fx * fy * t11.c[c];
    return r;
}

/* The worked numbers of image.h, on the 2 x 2 gray image 1 2 / 3 4. */
static void test_chapter_worked(void)
{
    uvt_image img;
    uvt_sampler n = sampler(UVT_FILTER_NEAREST, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    uvt_sampler b = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    int k;
    CHECK_INT(uvt_image_new(&img, 2, 2, 1), UVT_OK);
    for (k = 0; k < 4; k++) img.data[k] = (float)(k + 1);
    /* texel centres: x = 1, y = 1 is texel (1, 1) = 4 exactly; the centre
     * of the top-left texel, x = y = 0.5, the mean of the four */
    CHECK_NEAR(uvt_image_sample_chapter(&img, b, uvt_v2(UVT_R(0.5), UVT_R(0.5))).r, 4, 0);
    CHECK_NEAR(uvt_image_sample(&img, b, uvt_v2(UVT_R(0.5), UVT_R(0.5))).r, 2.5, 0);
    CHECK_NEAR(uvt_image_sample_chapter(&img, b, uvt_v2(UVT_R(0.25), UVT_R(0.75))).r, 2.5, 0);
    CHECK_NEAR(uvt_image_sample(&img, b, uvt_v2(UVT_R(0.25), UVT_R(0.75))).r, 1, 0);
    /* rows: v = 0.5 is y = 1, stored row 1 (bottom) here, the top row exact */
    CHECK_NEAR(uvt_image_sample_chapter(&img, n, uvt_v2(UVT_R(0.25), UVT_R(0.5))).r, 3, 0);
    CHECK_NEAR(uvt_image_sample(&img, n, uvt_v2(UVT_R(0.25), UVT_R(0.5))).r, 1, 0);
    /* v = 0: y = H, wrapped to the top row under repeat; bottom under clamp */
    CHECK_NEAR(uvt_image_sample_chapter(&img, n, uvt_v2(UVT_R(0.25), 0)).r, 1, 0);
    CHECK_NEAR(uvt_image_sample(&img, n, uvt_v2(UVT_R(0.25), 0)).r, 3, 0);
    CHECK_NEAR(uvt_image_sample_chapter(&img, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                        uvt_v2(UVT_R(0.25), 0)).r, 3, 0);
    /* u = -1e-30: u - floor(u) = 1, x = W, column 0; exact column W - 1 */
    CHECK_NEAR(uvt_image_sample_chapter(&img, n, uvt_v2(UVT_R(-1e-30), UVT_R(0.75))).r, 1, 0);
    CHECK_NEAR(uvt_image_sample(&img, n, uvt_v2(UVT_R(-1e-30), UVT_R(0.75))).r, 2, 0);
    /* v below half an ulp of 1: 1 - v = 1, the top row under repeat */
    CHECK_NEAR(uvt_image_sample_chapter(&img, n, uvt_v2(UVT_R(0.75), UVT_R(1e-20))).r, 2, 0);
    CHECK_NEAR(uvt_image_sample(&img, n, uvt_v2(UVT_R(0.75), UVT_R(1e-20))).r, 4, 0);
    /* degenerate input as uvt_image_sample: NaN is 0, a NULL image magenta */
    CHECK(same_color(uvt_image_sample_chapter(&img, n, uvt_v2(NAN, NAN)),
                     uvt_image_sample_chapter(&img, n, uvt_v2(0, 0))));
    CHECK(same_color(uvt_image_sample_chapter(NULL, b, uvt_v2(0, 0)), UVT_COLOR_MISSING));
    CHECK(same_color(uvt_image_sample_chapter(&img, sampler(UVT_FILTER_EWA, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                              uvt_v2(UVT_R(0.3), UVT_R(0.6))),
                     uvt_image_sample_chapter(&img, b, uvt_v2(UVT_R(0.3), UVT_R(0.6)))));
    CHECK(same_color(uvt_image_sample_chapter(&img, sampler((uvt_filter)7, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                              uvt_v2(UVT_R(0.3), UVT_R(0.6))),
                     uvt_image_sample_chapter(&img, n, uvt_v2(UVT_R(0.3), UVT_R(0.6)))));
    uvt_image_free(&img);
}

/* Texel centres and boundaries, every wrap mode, several sizes. */
static void test_chapter_agreement(void)
{
    static const int sizes[][2] = { { 1, 1 }, { 3, 5 }, { 4, 4 }, { 7, 2 }, { 64, 32 } };
    int z, a, i, r, centre_bad = 0, row_shift_bad = 0, rows_checked = 0;
    uvt_image img;
    for (z = 0; z < 5; z++) {
        int W = sizes[z][0], H = sizes[z][1];
        CHECK_INT(uvt_image_new(&img, W, H, 1), UVT_OK);
        for (i = 0; i < W * H; i++) img.data[i] = (float)i;
        for (a = 0; a < 3; a++) {
            uvt_sampler n = sampler(UVT_FILTER_NEAREST, wraps[a], wraps[(a + 1) % 3]);
            /* nearest agrees on every texel centre */
            for (r = 0; r < H; r++)
                for (i = 0; i < W; i++) {
                    uvt_vec2 uv = uvt_v2(((uvt_real)i + UVT_R(0.5)) / (uvt_real)W,
                                         ((uvt_real)r + UVT_R(0.5)) / (uvt_real)H);
                    if (!same_color(uvt_image_sample_chapter(&img, n, uv), uvt_image_sample(&img, n, uv)))
                        centre_bad++;
                }
            /* on a row boundary v = r / H (exact for H a power of two) the
             * textbook reads row r - 1 from the bottom, the exact one row r */
            if ((H & (H - 1)) == 0)
                for (r = 1; r < H; r++) {
                    uvt_vec2 uv = uvt_v2(UVT_R(0.5) / (uvt_real)W, (uvt_real)r / (uvt_real)H);
                    int got = (int)uvt_image_sample_chapter(&img, n, uv).r / W;   /* stored row */
                    int exact = (int)uvt_image_sample(&img, n, uv).r / W;
                    rows_checked++;
                    if (got != H - r || exact != H - 1 - r) row_shift_bad++;
                }
        }
        uvt_image_free(&img);
    }
    CHECK_INT(centre_bad, 0);
    CHECK(rows_checked > 40);
    CHECK_INT(row_shift_bad, 0);
}

/* Random lookups: the textbook against its binary128 definition (its own
 * rounding), against the exact sampler at the same (u, v) (the half-texel
 * shift) and at (u + 0.5 / W, v - 0.5 / H) (the shift removed). Returns
 * the worst of each in *own, *same, *shifted. */
static void chapter_errors(const uvt_image *img, uvt_wrap w, int n, double lo, double hi, double *own,
                           double *same, double *shifted)
{
    uvt_sampler b = sampler(UVT_FILTER_BILINEAR, w, w);
    int k;
    *own = *same = *shifted = 0;
    for (k = 0; k < n; k++) {
        uvt_real u = to_real(lo + (hi - lo) * rng_unit()), v = to_real(lo + (hi - lo) * rng_unit());
        uvt_color c = uvt_image_sample_chapter(img, b, uvt_v2(u, v));
        qcolor q = ref_sample_xy(img, b, (quad)u * img->width + (quad)0.5, (quad)v * img->height - (quad)0.5, 1);
        double e = color_diff(c, ref_chapter(img, b, u, v));
        if (e > *own) *own = e;
        e = color_diff(c, ref_sample(img, b, u, v));
        if (e > *same) *same = e;
        e = color_diff(c, q);
        if (e > *shifted) *shifted = e;
    }
}

static void test_chapter_measured(void)
{
    uvt_image img;
    double own, same, shifted, exact_err = 0;
    int a, k, bad = 0, total = 0, naive = 0, W;
    /* a 64 x 48 random RGBA texture, every wrap mode, u, v in [0, 1) */
    CHECK_INT(uvt_image_new(&img, 64, 48, 4), UVT_OK);
    fill_distinct(&img);
    for (a = 0; a < 3; a++) {
        chapter_errors(&img, wraps[a], 20000, 0, 1, &own, &same, &shifted);
        /* four float products and three sums of values in [0, 1) */
        CHECK_NEAR(own / FLT_EPSILON, 0, 8 + 4.0 * 64 * eps / FLT_EPSILON);
        /* the shift is the whole difference, up to both roundings and
         * the exact sampler's snap (4 N eps texels) */
        CHECK_NEAR(shifted / FLT_EPSILON, 0, 16 + 16.0 * 64 * eps / FLT_EPSILON);
        CHECK(same > 0.05); /* half a texel of a random texture */
        printf("measured: textbook bilinear (%s, 64x48 random RGBA): vs its binary128 definition %.2f FLT_EPSILON, "
               "vs the exact sampler at the same (u, v) %.3f, at (u + 0.5/W, v - 0.5/H) %.2f FLT_EPSILON\n",
               wrap_name[a], own / FLT_EPSILON, same, shifted / FLT_EPSILON);
    }
    uvt_image_free(&img);
    /* a large texture: 65535 x 2 and 2 x 65535, alternating 0 and 1, so an
     * error in the fraction is an error in the colour (65535, not 65536:
     * s 65536 is exact in float, s 65535 is not) */
    for (k = 0; k < 2; k++) {
        int w = k ? 2 : 65535, h = k ? 65535 : 2, i;
        uvt_sampler b = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
        CHECK_INT(uvt_image_new(&img, w, h, 1), UVT_OK);
        for (i = 0; i < w * h; i++) img.data[i] = (float)((i % w + i / w) & 1);
        chapter_errors(&img, UVT_WRAP_REPEAT, 20000, 0, 1, &own, &same, &shifted);
        for (i = 0; i < 20000; i++) {
            uvt_real u = to_real(rng_unit()), v = to_real(rng_unit());
            double e = color_diff(uvt_image_sample(&img, b, uvt_v2(u, v)), ref_sample(&img, b, u, v));
            if (e > exact_err) exact_err = e;
        }
        /* the fraction rounded in uvt_real: about N eps / 2 texels */
        CHECK_NEAR(own, 0, 65536.0 * eps + 8 * FLT_EPSILON);
        CHECK_NEAR(exact_err, 0, bilinear_tol(&img));
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
        CHECK(own > 100 * FLT_EPSILON); /* the hazard is real in float */
#endif
        printf("measured: textbook bilinear on a %dx%d 0/1 texture: %.3g (%.0f FLT_EPSILON) against its binary128 "
               "definition; the exact sampler %.2f FLT_EPSILON\n",
               w, h, own, own / FLT_EPSILON, exact_err / FLT_EPSILON);
        uvt_image_free(&img);
    }
    /* nearest at the rounded texel boundaries k / W, W <= 300 (clamp): the
     * textbook floor(fl(u W)) against floor of the exact product */
    for (W = 1; W <= 300; W++) {
        uvt_sampler n = sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
        CHECK_INT(uvt_image_new(&img, W, 1, 1), UVT_OK);
        for (k = 0; k < W; k++) img.data[k] = (float)k;
        for (k = 0; k < W; k++) {
            uvt_real u = (uvt_real)k / (uvt_real)W;
            int want = floor_ref(u, W), got = (int)uvt_image_sample_chapter(&img, n, uvt_v2(u, UVT_R(0.5))).r;
            if (want > W - 1) want = W - 1;
            total++;
            if (got != want) naive++;
            if ((int)ref_chapter(&img, n, u, UVT_R(0.5)).c[0] != want) bad++; /* the definition is right */
        }
        uvt_image_free(&img);
    }
    CHECK_INT(bad, 0);
    printf("measured: textbook nearest at texel boundaries k/W, W <= 300: %d of %d read the next texel\n", naive,
           total);
    /* a constant texture: the four-weight blend is inexact, the lerps exact */
    CHECK_INT(uvt_image_new(&img, 7, 5, 1), UVT_OK);
    for (k = 0; k < 35; k++) img.data[k] = 0.7f;
    bad = naive = 0;
    for (k = 0; k < 20000; k++) {
        uvt_vec2 uv = uvt_v2(to_real(rng_unit() * 4 - 2), to_real(rng_unit() * 4 - 2));
        uvt_sampler b = sampler(UVT_FILTER_BILINEAR, wraps[k % 3], wraps[(k / 3) % 3]);
        if (uvt_image_sample_chapter(&img, b, uv).r != 0.7f) naive++;
        if (uvt_image_sample(&img, b, uv).r != 0.7f) bad++;
    }
    CHECK_INT(bad, 0);
    CHECK(naive > 0);
    printf("measured: constant texture 0.7: textbook blend inexact in %.1f%% of 20000 lookups, exact sampler in %d\n",
           100.0 * naive / 20000, bad);
    uvt_image_free(&img);
}

/* ---------------------------------------------------------------------
 * sRGB. */

/* Exact decimal constants in binary128 (ISO C has no quad literals). */
#define QDEC(n, d) ((quad)(n) / (quad)(d))
static quad ref_to_linear(quad s)
{
    return s <= QDEC(4045, 100000) ? s / QDEC(1292, 100)
                                   : powq((s + QDEC(55, 1000)) / QDEC(1055, 1000), QDEC(24, 10));
}
static quad ref_to_srgb(quad l)
{
    return l <= QDEC(31308, 10000000) ? QDEC(1292, 100) * l
                                      : QDEC(1055, 1000) * powq(l, QDEC(10, 24)) - QDEC(55, 1000);
}

static void test_srgb(void)
{
    int k, bad_table = 0, bad_trip = 0, bad_mono = 0, bad_nearest = 0, bad_quant = 0;
    double worst = 0;
    float prev;
    /* the 8-bit table against binary128, and the round trip */
    for (k = 0; k < 256; k++) {
        float l = uvt_srgb8_to_linear((unsigned char)k);
        quad want = ref_to_linear((quad)k / 255);
        double rel = want > 0 ? fabs((double)(((quad)l - want) / want)) : fabs((double)l);
        if (rel > worst) worst = rel;
        if (!(rel <= FLT_EPSILON)) bad_table++; /* within one rounding */
        if (l != (float)want) bad_nearest++;    /* and the float nearest it */
        if (uvt_quantize8(l, 0) != k) bad_quant++;
        if (uvt_quantize8((float)k / 255.0f, UVT_IO_RAW) != k) bad_quant++;
        if ((int)lround(255.0 * (double)uvt_linear_to_srgb(l)) != k) bad_trip++;
        if (fabs((double)(uvt_srgb_to_linear((float)k / 255.0f) - l)) > 2 * FLT_EPSILON * (double)l + 1e-12) bad_table++;
    }
    CHECK_INT(bad_table, 0);
    CHECK_INT(bad_nearest, 0);
    CHECK_INT(bad_trip, 0);
    CHECK_INT(bad_quant, 0);
    /* uvt_quantize8's worked numbers (image.h) */
    CHECK_INT(uvt_quantize8(0.5f, 0), 188);
    CHECK_INT(uvt_quantize8(0.5f, UVT_IO_RAW), 128);
    CHECK_INT(uvt_quantize8(NAN, 0), 0);
    CHECK_INT(uvt_quantize8(-1.0f, UVT_IO_RAW), 0);
    CHECK_INT(uvt_quantize8(7.0f, 0), 255);
    printf("# sRGB 8-bit table: worst relative error %.3g (FLT_EPSILON %.3g)\n", worst, (double)FLT_EPSILON);
    /* known values */
    CHECK_NEAR(uvt_linear_to_srgb(0.5f), 0.735357, 1e-6);
    CHECK_NEAR(uvt_srgb_to_linear(0.5f), 0.214041, 1e-6);
    CHECK_NEAR(uvt_srgb_to_linear(0.04045f), 0.0031308, 1e-7);
    CHECK_NEAR(uvt_srgb8_to_linear(10), 0.003035, 1e-6);
    CHECK_NEAR(uvt_srgb8_to_linear(128), 0.215861, 1e-6);
    CHECK_NEAR(uvt_srgb8_to_linear(188), 0.502886, 1e-6);
    CHECK(uvt_srgb8_to_linear(0) == 0 && uvt_srgb8_to_linear(255) == 1);
    CHECK(uvt_srgb_to_linear(0) == 0 && uvt_srgb_to_linear(1) == 1);
    CHECK(uvt_linear_to_srgb(0) == 0 && uvt_linear_to_srgb(1) == 1);
    /* the two pieces of each curve meet (continuity at the breakpoints) */
    CHECK_NEAR((double)(powq((QDEC(4045, 100000) + QDEC(55, 1000)) / QDEC(1055, 1000), QDEC(24, 10)) - QDEC(4045, 100000) / QDEC(1292, 100)), 0, 1e-7);
    CHECK_NEAR(uvt_linear_to_srgb(0.0031308f), 0.04045, 1e-6);
    /* clamping and NaN */
    CHECK(uvt_srgb_to_linear(NAN) == 0 && uvt_linear_to_srgb(NAN) == 0);
    CHECK(uvt_srgb_to_linear(-0.5f) == 0 && uvt_linear_to_srgb(-0.5f) == 0);
    CHECK(uvt_srgb_to_linear(2.0f) == 1 && uvt_linear_to_srgb(7.0f) == 1);
    CHECK(uvt_srgb_to_linear(INFINITY) == 1 && uvt_linear_to_srgb(INFINITY) == 1);
    CHECK(uvt_linear_to_srgb(-INFINITY) == 0);
    /* both monotonic over [0, 1], and accurate against binary128 */
    prev = -1;
    for (k = 0; k <= 100000; k++) {
        float x = (float)k / 100000.0f, l = uvt_srgb_to_linear(x), s = uvt_linear_to_srgb(x);
        quad wl = ref_to_linear((quad)x), ws = ref_to_srgb((quad)x);
        if (l < prev) bad_mono++;
        prev = l;
        if (fabs((double)((quad)l - wl)) > FLT_EPSILON * (double)wl) bad_mono++;
        if (fabs((double)((quad)s - ws)) > FLT_EPSILON * (double)ws) bad_mono++;
    }
    CHECK_INT(bad_mono, 0);
}

int main(void)
{
    test_f_image();
    test_worked_numbers();
    test_same_rule_both_axes();
    test_centres_exact();
    test_hard_coordinates();
    measure_naive_floor();
    test_constant();
    test_mean_and_symmetry();
    test_one_by_one();
    test_extremes();
    test_channels();
    test_new_limits();
    test_srgb();
    test_chapter_worked();
    test_chapter_agreement();
    test_chapter_measured();
    return check_done();
}
