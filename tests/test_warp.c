/* test_warp.c - the inverse-mapping warp: identity, whole-pixel shifts and
 * quarter turns against plain index arithmetic, affine and projective
 * inversion, homographies from four points, the two quad warps, the
 * background, and one write per output pixel; filtered warps: the
 * Jacobians of the built-in maps against differences in binary128, the
 * shrunk checker, constants, central differences for user maps. */
#include <float.h>
#include <math.h>
#include <quadmath.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <uvtrace.h>

#include "check.h"
#include "testutil.h"

static const uvt_real eps = UVT_REAL_EPSILON;

static uint64_t rng_state = 0x2545f4914f6cdd1du;
static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}
static uvt_real rng_real(double lo, double hi)
{
    volatile uvt_real r = (uvt_real)(lo + (hi - lo) * (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0));
    return r;
}

static uvt_sampler sampler(uvt_filter f, uvt_wrap wu, uvt_wrap wv)
{
    uvt_sampler s;
    s.filter = f;
    s.wrap_u = wu;
    s.wrap_v = wv;
    s.max_anisotropy = 0;
    return s;
}

static int same_color(uvt_color a, uvt_color b) { return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a; }

/* An asymmetric W x H image: an 'F'-like mark in red on blue, and a
 * distinct green and alpha per pixel, so a flip, a transpose or a channel
 * swap shows. Values are fixed by (i, j) alone: expected() recomputes them. */
static uvt_color expected(int i, int j)
{
    int ink = i == 0 || j == 0 || (j == 2 && i < 3);
    return uvt_rgba(ink ? 1.0f : 0.0f, (float)(j * 64 + i + 1) / 4096.0f, ink ? 0.0f : 1.0f,
                    0.25f + (float)(i * 8 + j) / 1024.0f);
}

static void make_test_image(uvt_image *img, int W, int H)
{
    int i, j;
    CHECK_INT(uvt_image_new(img, W, H, 4), UVT_OK);
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float *t = uvt_image_texel(img, i, j);
            uvt_color c = expected(i, j);
            t[0] = c.r; t[1] = c.g; t[2] = c.b; t[3] = c.a;
        }
}

static void fill_random(uvt_image *img)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    for (k = 0; k < n; k++) img->data[k] = (rng_next() & 3) ? (float)rng_real(0, 1) : 0.0f;
}

static int images_equal(const uvt_image *a, const uvt_image *b)
{
    int i, j, bad = 0;
    if (a->width != b->width || a->height != b->height) return 0;
    for (j = 0; j < a->height; j++)
        for (i = 0; i < a->width; i++)
            if (!same_color(uvt_image_get(a, i, j), uvt_image_get(b, i, j))) {
                if (bad++ < 3) fprintf(stderr, "  pixel (%d,%d) differs\n", i, j);
            }
    return bad == 0;
}

static bool identity_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    (void)user;
    *in_xy = out_xy;
    return true;
}

static const uvt_color bg = { 0.5f, 0.25f, 0.125f, 0.0f };

/* ------------------------------------------------------------------------ */

static void test_identity(void)
{
    static const int sizes[3][2] = { { 6, 5 }, { 37, 23 }, { 1, 1 } };
    int s, f;
    for (s = 0; s < 3; s++)
        for (f = 0; f < 2; f++) {
            uvt_image in, out;
            uvt_vec2 quad[4];
            int W = sizes[s][0], H = sizes[s][1];
            uvt_sampler sm = sampler((uvt_filter)f, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
            if (s == 0) make_test_image(&in, W, H);
            else {
                CHECK_INT(uvt_image_new(&in, W, H, 4), UVT_OK);
                fill_random(&in);
            }
            CHECK_INT(uvt_image_new(&out, W, H, 4), UVT_OK);
            CHECK_INT(uvt_warp(&in, &out, sm, identity_map, NULL, bg), UVT_OK);
            CHECK(images_equal(&in, &out));
            CHECK_INT(uvt_warp_affine(&in, &out, sm, uvt_affine_identity(), bg), UVT_OK);
            CHECK(images_equal(&in, &out));
            CHECK_INT(uvt_warp_homography(&in, &out, sm, uvt_homography_from_affine(uvt_affine_identity()), bg),
                      UVT_OK);
            CHECK(images_equal(&in, &out));
            /* quad-to-rect with the quad being the input's full rectangle */
            quad[0] = uvt_v2(0, 0);
            quad[1] = uvt_v2((uvt_real)W, 0);
            quad[2] = uvt_v2((uvt_real)W, (uvt_real)H);
            quad[3] = uvt_v2(0, (uvt_real)H);
            CHECK_INT(uvt_warp_quad_to_rect(&in, &out, sm, quad, bg), UVT_OK);
            CHECK(images_equal(&in, &out));
            /* rect-to-quad with the output's full rectangle: also the identity */
            CHECK_INT(uvt_warp_rect_to_quad(&in, &out, sm, quad, bg), UVT_OK);
            CHECK(images_equal(&in, &out));
            uvt_image_free(&in);
            uvt_image_free(&out);
        }
}

/* The wrap modes on an integer index, from image.h's definitions. */
static int wrap_int(int k, int n, uvt_wrap w)
{
    int m;
    if (w == UVT_WRAP_CLAMP) return k < 0 ? 0 : k >= n ? n - 1 : k;
    m = ((k % n) + n) % n;
    if (w == UVT_WRAP_REPEAT) return m;
    m = ((k % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
}

static void test_translation(void)
{
    static const int shifts[4][2] = { { 2, -1 }, { -3, 4 }, { 0, 0 }, { 13, -9 } };
    static const uvt_wrap wr[3] = { UVT_WRAP_REPEAT, UVT_WRAP_CLAMP, UVT_WRAP_MIRROR };
    uvt_image in, out;
    int s, f, w, i, j, bad = 0;
    make_test_image(&in, 6, 5);
    CHECK_INT(uvt_image_new(&out, 9, 7, 4), UVT_OK);
    for (s = 0; s < 4; s++)
        for (f = 0; f < 2; f++)
            for (w = 0; w < 3; w++) {
                int tx = shifts[s][0], ty = shifts[s][1];
                uvt_sampler sm = sampler((uvt_filter)f, wr[w], wr[(w + 1) % 3]);
                CHECK_INT(uvt_warp_affine(&in, &out, sm, uvt_affine_translate((uvt_real)tx, (uvt_real)ty), bg),
                          UVT_OK);
                /* forward p -> p + t: output (i, j) shows input (i - tx, j - ty) */
                for (j = 0; j < out.height; j++)
                    for (i = 0; i < out.width; i++) {
                        uvt_color want = expected(wrap_int(i - tx, 6, sm.wrap_u), wrap_int(j - ty, 5, sm.wrap_v));
                        if (!same_color(uvt_image_get(&out, i, j), want)) bad++;
                    }
            }
    CHECK_INT(bad, 0);
    uvt_image_free(&in);
    uvt_image_free(&out);
}

static void test_rotation(void)
{
    uvt_image in, out;
    int f, i, j, bad90 = 0, bad180 = 0, bad270 = 0;
    int W = 6, H = 5;
    make_test_image(&in, W, H);
    for (f = 0; f < 2; f++) {
        uvt_sampler sm = sampler((uvt_filter)f, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
        /* 90 degrees counter-clockwise as displayed: W x H -> H x W. The top
         * edge becomes the left edge, read bottom to top: forward
         * (x, y) -> (y, W - x), so input pixel (i, j) lands on output pixel
         * (j, W - 1 - i). */
        uvt_affine fwd = uvt_affine_mul(uvt_affine_translate(0, (uvt_real)W),
                                        uvt_affine_rotate(UVT_PI / 2, uvt_v2(0, 0)));
        CHECK_INT(uvt_image_new(&out, H, W, 4), UVT_OK);
        CHECK_INT(uvt_warp_affine(&in, &out, sm, fwd, bg), UVT_OK);
        for (j = 0; j < H; j++)
            for (i = 0; i < W; i++)
                if (!same_color(uvt_image_get(&out, j, W - 1 - i), expected(i, j))) bad90++;
        /* the F's vertical stroke (column 0) is now the bottom row */
        CHECK(uvt_image_get(&out, 2, W - 1).r == 1 && uvt_image_get(&out, 2, 0).r == 0);
        uvt_image_free(&out);
        /* 180 degrees about the image centre: (i, j) -> (W-1-i, H-1-j) */
        CHECK_INT(uvt_image_new(&out, W, H, 4), UVT_OK);
        CHECK_INT(uvt_warp_affine(&in, &out, sm, uvt_affine_rotate(UVT_PI, uvt_v2(UVT_R(3), UVT_R(2.5))), bg),
                  UVT_OK);
        for (j = 0; j < H; j++)
            for (i = 0; i < W; i++)
                if (!same_color(uvt_image_get(&out, W - 1 - i, H - 1 - j), expected(i, j))) bad180++;
        uvt_image_free(&out);
        /* 270 (= -90) degrees: (x, y) -> (H - y, x), pixel (i, j) -> (H - 1 - j, i) */
        CHECK_INT(uvt_image_new(&out, H, W, 4), UVT_OK);
        CHECK_INT(uvt_warp_affine(&in, &out, sm,
                                  uvt_affine_mul(uvt_affine_translate((uvt_real)H, 0),
                                                 uvt_affine_rotate(-UVT_PI / 2, uvt_v2(0, 0))),
                                  bg),
                  UVT_OK);
        for (j = 0; j < H; j++)
            for (i = 0; i < W; i++)
                if (!same_color(uvt_image_get(&out, H - 1 - j, i), expected(i, j))) bad270++;
        uvt_image_free(&out);
    }
    CHECK_INT(bad90, 0);
    CHECK_INT(bad180, 0);
    CHECK_INT(bad270, 0);
    /* the rotation's worked numbers: (1, 0) -> (0, -1) about the origin */
    {
        uvt_vec2 p = uvt_affine_apply(uvt_affine_rotate(UVT_PI / 2, uvt_v2(0, 0)), uvt_v2(1, 0));
        CHECK(p.x == 0 && p.y == -1);
        p = uvt_affine_apply(uvt_affine_rotate(UVT_PI / 6, uvt_v2(0, 0)), uvt_v2(1, 0));
        CHECK_NEAR(p.x, sqrt(3.0) / 2, 2 * eps);
        CHECK_NEAR(p.y, -0.5, 2 * eps);
    }
    uvt_image_free(&in);
}

static uvt_real affine_dist_identity(uvt_affine m)
{
    uvt_affine id = uvt_affine_identity();
    uvt_real d = 0;
    int i, j;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 3; j++) {
            uvt_real e = uvt_abs(m.m[i][j] - id.m[i][j]);
            if (!(e <= d)) d = e;
        }
    return d;
}

static void test_affine_invert(void)
{
    int k, bad = 0;
    double worst = 0;
    uvt_affine inv, untouched;
    for (k = 0; k < 2000; k++) {
        /* a well-conditioned random map: rotation, scales in [0.5, 2], shear,
         * translation up to 1000 pixels */
        uvt_affine a = uvt_affine_mul(
            uvt_affine_translate(rng_real(-1000, 1000), rng_real(-1000, 1000)),
            uvt_affine_mul(uvt_affine_rotate(rng_real(-4, 4), uvt_v2(rng_real(-50, 50), rng_real(-50, 50))),
                           uvt_affine_scale(rng_real(0.5, 2), rng_real(0.5, 2))));
        uvt_vec2 p = uvt_v2(rng_real(-500, 500), rng_real(-500, 500)), q;
        uvt_real d1, d2, tol;
        a.m[0][1] += rng_real(-0.3, 0.3);
        if (!uvt_affine_invert(a, &inv)) {
            bad++;
            continue;
        }
        /* inv * a and a * inv: identity up to a few eps, the translation
         * column scaled by its magnitude (~2000 pixels) */
        d1 = affine_dist_identity(uvt_affine_mul(inv, a));
        d2 = affine_dist_identity(uvt_affine_mul(a, inv));
        tol = 64 * eps * 2000;
        if (!(d1 <= tol && d2 <= tol)) bad++;
        if ((double)(d1 > d2 ? d1 : d2) / (double)(eps * 2000) > worst) worst = (double)(d1 > d2 ? d1 : d2) / (double)(eps * 2000);
        q = uvt_affine_apply(inv, uvt_affine_apply(a, p));
        if (!(uvt_abs(q.x - p.x) <= tol && uvt_abs(q.y - p.y) <= tol)) bad++;
    }
    CHECK_INT(bad, 0);
    printf("# affine invert: worst |inv a - I| = %.3g eps x 2000 px (tolerance 64)\n", worst);
    /* an exact case: scale(2, 4) then translate(1, 1) */
    CHECK(uvt_affine_invert(uvt_affine_mul(uvt_affine_translate(1, 1), uvt_affine_scale(2, 4)), &inv));
    CHECK(inv.m[0][0] == UVT_R(0.5) && inv.m[1][1] == UVT_R(0.25) && inv.m[0][2] == UVT_R(-0.5) &&
          inv.m[1][2] == UVT_R(-0.25) && inv.m[0][1] == 0 && inv.m[1][0] == 0);
    /* singular maps fail and leave the output alone */
    untouched = uvt_affine_translate(7, 7);
    inv = untouched;
    CHECK(!uvt_affine_invert(uvt_affine_scale(0, 1), &inv));
    {
        uvt_affine s = uvt_affine_identity();
        s.m[0][1] = 2;
        s.m[1][0] = 2;
        s.m[1][1] = 4; /* [1 2; 2 4] */
        CHECK(!uvt_affine_invert(s, &inv));
        s = uvt_affine_identity();
        s.m[0][1] = 1;
        s.m[1][0] = 1;
        s.m[1][1] = 1 + eps; /* [1 1; 1 1+eps]: det = eps, below its error bound */
        CHECK(!uvt_affine_invert(s, &inv));
        s = uvt_affine_identity();
        s.m[0][2] = (uvt_real)NAN;
        CHECK(!uvt_affine_invert(s, &inv));
        s = uvt_affine_identity();
        s.m[0][0] = (uvt_real)INFINITY;
        CHECK(!uvt_affine_invert(s, &inv));
        /* a tiny but well-conditioned map is fine: scale 1e-20 (1e-10 in float) */
        CHECK(uvt_affine_invert(uvt_affine_scale(UVT_R(1e-10), UVT_R(1e-10)), NULL));
    }
    CHECK(memcmp(&inv, &untouched, sizeof inv) == 0);
    {
        uvt_image a, b;
        make_test_image(&a, 4, 4);
        CHECK_INT(uvt_image_new(&b, 4, 4, 4), UVT_OK);
        CHECK_INT(uvt_warp_affine(&a, &b, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                  uvt_affine_scale(0, 0), bg),
                  UVT_ERR_ARG);
        uvt_image_free(&a);
        uvt_image_free(&b);
    }
}

/* ------------------------------------------------------------------------
 * Homographies. The reference maps points in binary128. */

typedef __float128 quad;

static void ref_apply(const uvt_homography *h, uvt_vec2 p, quad *x, quad *y)
{
    quad X = (quad)h->m[0][0] * p.x + (quad)h->m[0][1] * p.y + h->m[0][2];
    quad Y = (quad)h->m[1][0] * p.x + (quad)h->m[1][1] * p.y + h->m[1][2];
    quad w = (quad)h->m[2][0] * p.x + (quad)h->m[2][1] * p.y + h->m[2][2];
    *x = X / w;
    *y = Y / w;
}

static void test_homography(void)
{
    uvt_vec2 src[4], dst[4];
    uvt_homography h, untouched;
    int k, t, bad = 0, fails = 0;
    double worst = 0;
    /* worked numbers: unit square -> square of side 2 */
    src[0] = uvt_v2(0, 0); src[1] = uvt_v2(1, 0); src[2] = uvt_v2(1, 1); src[3] = uvt_v2(0, 1);
    for (k = 0; k < 4; k++) dst[k] = uvt_v2_scale(src[k], 2);
    CHECK(uvt_homography_from_points(src, dst, &h));
    CHECK_NEAR(h.m[0][0], 2, 16 * eps);
    CHECK_NEAR(h.m[1][1], 2, 16 * eps);
    CHECK_NEAR(h.m[2][2], 1, 16 * eps);
    CHECK_NEAR(h.m[0][1], 0, 16 * eps);
    CHECK_NEAR(h.m[0][2], 0, 16 * eps);
    CHECK_NEAR(h.m[1][0], 0, 16 * eps);
    CHECK_NEAR(h.m[1][2], 0, 16 * eps);
    CHECK_NEAR(h.m[2][0], 0, 16 * eps);
    CHECK_NEAR(h.m[2][1], 0, 16 * eps);
    /* random convex quads, about 500 pixels across, maps the points exactly
     * up to rounding; measured in units of eps x the coordinate scale */
    for (t = 0; t < 3000; t++) {
        uvt_real cx = rng_real(-300, 300), cy = rng_real(-300, 300), r = rng_real(50, 300);
        int affine = t % 3 == 0;
        uvt_affine A = uvt_affine_mul(uvt_affine_translate(rng_real(-500, 500), rng_real(-500, 500)),
                                      uvt_affine_mul(uvt_affine_rotate(rng_real(-3, 3), uvt_v2(0, 0)),
                                                     uvt_affine_scale(rng_real(0.3, 3), rng_real(0.3, 3))));
        for (k = 0; k < 4; k++) {
            /* corners of a jittered square, counter-clockwise */
            uvt_real ang = (uvt_real)k * UVT_PI / 2 + UVT_PI / 4 + rng_real(-0.3, 0.3);
            src[k] = uvt_v2(cx + r * uvt_cos(ang), cy + r * uvt_sin(ang));
            if (affine) dst[k] = uvt_affine_apply(A, src[k]);
        }
        /* a general dst: another jittered convex quad (convexity checked,
         * redrawn if not: a convex src cannot map onto a non-convex dst
         * with w > 0 at all four points) */
        while (!affine) {
            int convex = 1;
            uvt_real dx = cx + rng_real(-100, 100), r2 = rng_real(50, 300);
            for (k = 0; k < 4; k++) {
                uvt_real ang2 = (uvt_real)k * UVT_PI / 2 + UVT_PI / 4 + rng_real(-0.3, 0.3);
                uvt_real rk = r2 * rng_real(0.6, 1.4);
                dst[k] = uvt_v2(dx + rk * uvt_cos(ang2), cy + rk * uvt_sin(ang2));
            }
            for (k = 0; k < 4; k++)
                if (!(uvt_v2_cross(uvt_v2_sub(dst[(k + 1) % 4], dst[k]), uvt_v2_sub(dst[(k + 2) % 4], dst[(k + 1) % 4])) >
                      1000))
                    convex = 0;
            if (convex) break;
        }
        if (!uvt_homography_from_points(src, dst, &h)) {
            fails++;
            continue;
        }
        for (k = 0; k < 4; k++) {
            quad x, y;
            double e, scale = 1000;
            uvt_vec2 q;
            ref_apply(&h, src[k], &x, &y);
            e = fabs((double)(x - dst[k].x));
            if (fabs((double)(y - dst[k].y)) > e) e = fabs((double)(y - dst[k].y));
            if (e / ((double)eps * scale) > worst) worst = e / ((double)eps * scale);
            if (!(e <= 32 * (double)eps * scale)) bad++;
            if (!uvt_homography_apply(h, src[k], &q)) bad++;
        }
        if (affine) {
            /* last row (0, 0, 1): h20, h21 are per-pixel quantities */
            if (!(uvt_abs(h.m[2][0]) <= 256 * eps / 1000 && uvt_abs(h.m[2][1]) <= 256 * eps / 1000 &&
                  uvt_abs(h.m[2][2] - 1) <= 256 * eps))
                bad++;
        }
    }
    CHECK_INT(fails, 0);
    CHECK_INT(bad, 0);
    printf("# homography from 4 points: worst point error %.3g eps x 1000 px over 3000 quads (tolerance 32)\n",
           worst);
    /* a known projective map is recovered (up to the w = 1 scaling) */
    {
        uvt_homography g;
        uvt_real wc;
        int i, j;
        g.m[0][0] = UVT_R(1.2); g.m[0][1] = UVT_R(0.1); g.m[0][2] = 5;
        g.m[1][0] = UVT_R(-0.2); g.m[1][1] = UVT_R(0.9); g.m[1][2] = 3;
        g.m[2][0] = UVT_R(0.001); g.m[2][1] = UVT_R(0.002); g.m[2][2] = 1;
        src[0] = uvt_v2(0, 0); src[1] = uvt_v2(100, 0); src[2] = uvt_v2(100, 80); src[3] = uvt_v2(0, 80);
        for (k = 0; k < 4; k++) CHECK(uvt_homography_apply(g, src[k], &dst[k]));
        CHECK(uvt_homography_from_points(src, dst, &h));
        /* g scaled so that w = 1 at the centroid (50, 40) */
        wc = g.m[2][0] * 50 + g.m[2][1] * 40 + g.m[2][2];
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) CHECK_NEAR(h.m[i][j], g.m[i][j] / wc, 1e3 * eps * (uvt_abs(g.m[i][j]) + 1e-3));
        /* the inverse takes dst back to src, and has w > 0 there */
        {
            uvt_homography hi;
            uvt_vec2 p;
            CHECK(uvt_homography_invert(h, &hi));
            for (k = 0; k < 4; k++) {
                CHECK(uvt_homography_apply(hi, dst[k], &p));
                CHECK_NEAR(p.x, src[k].x, 256 * eps * 100);
                CHECK_NEAR(p.y, src[k].y, 256 * eps * 100);
            }
        }
    }
    /* degenerate configurations fail and leave *h alone */
    memset(&untouched, 0, sizeof untouched);
    untouched.m[0][0] = 7;
    h = untouched;
    src[0] = uvt_v2(0, 0); src[1] = uvt_v2(1, 0); src[2] = uvt_v2(1, 1); src[3] = uvt_v2(0, 1);
    dst[0] = uvt_v2(0, 0); dst[1] = uvt_v2(2, 0); dst[2] = uvt_v2(2, 2); dst[3] = uvt_v2(0, 2);
    {
        uvt_vec2 s2[4], d2[4];
        memcpy(s2, src, sizeof s2);
        s2[2] = uvt_v2(2, 0); /* three collinear src points */
        CHECK(!uvt_homography_from_points(s2, dst, &h));
        memcpy(s2, src, sizeof s2);
        s2[1] = s2[0]; /* coincident */
        CHECK(!uvt_homography_from_points(s2, dst, &h));
        for (k = 0; k < 4; k++) s2[k] = uvt_v2(3, 3); /* all one point */
        CHECK(!uvt_homography_from_points(s2, dst, &h));
        memcpy(d2, dst, sizeof d2);
        d2[3] = uvt_v2(1, 1); /* three collinear dst points */
        CHECK(!uvt_homography_from_points(src, d2, &h));
        memcpy(d2, dst, sizeof d2);
        d2[2] = uvt_v2(0, 2); d2[3] = uvt_v2(2, 2); /* bowtie */
        CHECK(!uvt_homography_from_points(src, d2, &h));
        memcpy(s2, src, sizeof s2);
        s2[0].x = (uvt_real)NAN;
        CHECK(!uvt_homography_from_points(s2, dst, &h));
        CHECK(!uvt_homography_from_points(NULL, dst, &h));
    }
    CHECK(memcmp(&h, &untouched, sizeof h) == 0);
    /* a singular homography does not invert */
    CHECK(!uvt_homography_invert(untouched, NULL));
}

/* Beyond the horizon: forward x' = x / (0.1 x + 1) squeezes the whole
 * half-plane x > -10 into x' < 10; output pixels at x >= 10 have w <= 0
 * under the inverse and get the background. */
static void test_horizon(void)
{
    uvt_image in, out;
    uvt_homography g;
    int i, j, bad = 0;
    memset(&g, 0, sizeof g);
    g.m[0][0] = 1; g.m[1][1] = 1; g.m[2][2] = 1; g.m[2][0] = UVT_R(0.1);
    make_test_image(&in, 6, 5);
    CHECK_INT(uvt_image_new(&out, 20, 5, 4), UVT_OK);
    CHECK_INT(uvt_warp_homography(&in, &out, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), g, bg),
              UVT_OK);
    for (j = 0; j < 5; j++)
        for (i = 0; i < 20; i++) {
            int is_bg = same_color(uvt_image_get(&out, i, j), uvt_rgba(bg.r, bg.g, bg.b, bg.a));
            if (is_bg != (i >= 10)) bad++;
        }
    CHECK_INT(bad, 0);
    /* apply refuses w <= 0 and leaves the output alone */
    {
        uvt_vec2 p = uvt_v2(42, 42);
        uvt_homography hi;
        CHECK(uvt_homography_invert(g, &hi));
        CHECK(!uvt_homography_apply(hi, uvt_v2(10, 0), &p));
        CHECK(!uvt_homography_apply(hi, uvt_v2(15, 0), &p));
        CHECK(p.x == 42 && p.y == 42);
        CHECK(uvt_homography_apply(hi, uvt_v2(5, 0), &p));
        CHECK_NEAR(p.x, 10, 8 * eps * 10); /* 5 = 10 / (0.1 * 10 + 1) */
    }
    uvt_image_free(&in);
    uvt_image_free(&out);
}

/* ------------------------------------------------------------------------
 * Quads. */

static void test_quads(void)
{
    uvt_quad_warp q;
    uvt_vec2 p;
    uvt_image in, mid, back;
    uvt_vec2 quad4[4];
    uvt_sampler nc = sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
    int i, j, bad = 0, inside = 0, outside = 0;
    /* the worked numbers of warp.h */
    q.corner[0] = uvt_v2(10, 10); q.corner[1] = uvt_v2(30, 10);
    q.corner[2] = uvt_v2(30, 20); q.corner[3] = uvt_v2(10, 20);
    q.width = 4;
    q.height = 2;
    CHECK(uvt_quad_to_rect_map(&q, uvt_v2(UVT_R(0.5), UVT_R(0.5)), &p));
    CHECK(p.x == UVT_R(12.5) && p.y == UVT_R(12.5));
    /* the full rectangle (0,0) (W,0) (W,H) (0,H) onto a W x H output: the
     * map returns every pixel centre exactly (the division comes last) */
    for (i = 1; i <= 300; i++) {
        int k;
        q.corner[0] = uvt_v2(0, 0); q.corner[1] = uvt_v2((uvt_real)i, 0);
        q.corner[2] = uvt_v2((uvt_real)i, (uvt_real)(i + 7)); q.corner[3] = uvt_v2(0, (uvt_real)(i + 7));
        q.width = (uvt_real)i;
        q.height = (uvt_real)(i + 7);
        for (k = 0; k < i; k++) {
            uvt_vec2 c = uvt_v2((uvt_real)k + UVT_R(0.5), (uvt_real)((k * 5) % (i + 7)) + UVT_R(0.5));
            if (!uvt_quad_to_rect_map(&q, c, &p) || p.x != c.x || p.y != c.y) bad++;
        }
    }
    CHECK_INT(bad, 0);
    /* a general quad: P(a, b) against the bilinear formula in binary128 */
    q.corner[0] = uvt_v2(3, 2); q.corner[1] = uvt_v2(41, 7);
    q.corner[2] = uvt_v2(37, 33); q.corner[3] = uvt_v2(1, 29);
    q.width = 10;
    q.height = 8;
    for (i = 0; i < 100; i++) {
        uvt_vec2 o = uvt_v2(rng_real(0, 10), rng_real(0, 8));
        quad a = (quad)o.x / 10, b = (quad)o.y / 8, x, y;
        x = (1 - a) * (1 - b) * q.corner[0].x + a * (1 - b) * q.corner[1].x + a * b * q.corner[2].x +
            (1 - a) * b * q.corner[3].x;
        y = (1 - a) * (1 - b) * q.corner[0].y + a * (1 - b) * q.corner[1].y + a * b * q.corner[2].y +
            (1 - a) * b * q.corner[3].y;
        CHECK(uvt_quad_to_rect_map(&q, o, &p));
        if (!(fabs((double)(x - p.x)) <= 16 * (double)eps * 41 && fabs((double)(y - p.y)) <= 16 * (double)eps * 41))
            bad++;
    }
    CHECK_INT(bad, 0);

    /* rect-to-quad (paste an 8 x 6 image into a convex quad of a 64 x 56
     * canvas, about 6x magnified), then quad-to-rect back: with nearest the
     * round trip returns every pixel exactly. */
    make_test_image(&in, 8, 6);
    CHECK_INT(uvt_image_new(&mid, 64, 56, 4), UVT_OK);
    CHECK_INT(uvt_image_new(&back, 8, 6, 4), UVT_OK);
    quad4[0] = uvt_v2(UVT_R(4.3), UVT_R(6.1));
    quad4[1] = uvt_v2(UVT_R(58.2), UVT_R(2.7));
    quad4[2] = uvt_v2(UVT_R(61.4), UVT_R(50.2));
    quad4[3] = uvt_v2(UVT_R(7.9), UVT_R(45.6));
    CHECK_INT(uvt_warp_rect_to_quad(&in, &mid, nc, quad4, bg), UVT_OK);
    CHECK_INT(uvt_warp_quad_to_rect(&mid, &back, nc, quad4, bg), UVT_OK);
    CHECK(images_equal(&in, &back));
    /* outside the quad: the background; the quad's corners show the image's
     * corners (p0 the top-left pixel, p2 the bottom-right) */
    for (j = 0; j < 56; j++)
        for (i = 0; i < 64; i++) {
            int is_bg = same_color(uvt_image_get(&mid, i, j), bg);
            if (is_bg) outside++;
            else inside++;
        }
    CHECK(outside > 0 && inside > 0);
    CHECK(same_color(uvt_image_get(&mid, 0, 0), bg));
    CHECK(same_color(uvt_image_get(&mid, 63, 55), bg));
    CHECK(same_color(uvt_image_get(&mid, 6, 8), expected(0, 0)));
    CHECK(same_color(uvt_image_get(&mid, 58, 48), expected(7, 5)));
    CHECK(same_color(uvt_image_get(&mid, 56, 5), expected(7, 0)));
    CHECK(same_color(uvt_image_get(&mid, 9, 44), expected(0, 5)));
    /* the pasted area is about the quad's area (shoelace), within its
     * perimeter's worth of boundary pixels */
    {
        double area = 0;
        int k;
        for (k = 0; k < 4; k++)
            area += (double)quad4[k].x * (double)quad4[(k + 1) % 4].y - (double)quad4[(k + 1) % 4].x * (double)quad4[k].y;
        area = fabs(area) / 2;
        CHECK(fabs(inside - area) < 200);
    }
    /* rect_to_quad_map: a point outside is refused, a degenerate quad too */
    q.corner[0] = quad4[0]; q.corner[1] = quad4[1]; q.corner[2] = quad4[2]; q.corner[3] = quad4[3];
    q.width = 8;
    q.height = 6;
    p = uvt_v2(-1, -1);
    CHECK(!uvt_rect_to_quad_map(&q, uvt_v2(1, 1), &p));
    CHECK(p.x == -1 && p.y == -1);
    CHECK(uvt_rect_to_quad_map(&q, uvt_v2(30, 25), &p));
    CHECK(p.x > 0 && p.x < 8 && p.y > 0 && p.y < 6);
    q.corner[2] = q.corner[1];
    q.corner[3] = q.corner[0]; /* collapsed to a segment */
    CHECK(!uvt_rect_to_quad_map(&q, uvt_v2(30, 4), &p));
    CHECK_INT(uvt_warp_rect_to_quad(&in, &mid, nc, NULL, bg), UVT_ERR_ARG);
    uvt_image_free(&in);
    uvt_image_free(&mid);
    uvt_image_free(&back);
}

/* ------------------------------------------------------------------------
 * One write per output pixel; the background; argument checks. */

typedef struct counter {
    int W, H;
    int *calls;
    int order_ok, last;
} counter;

static bool counting_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    counter *c = (counter *)user;
    int i = (int)floor((double)out_xy.x), j = (int)floor((double)out_xy.y);
    if (out_xy.x != (uvt_real)i + UVT_R(0.5) || out_xy.y != (uvt_real)j + UVT_R(0.5) || i < 0 || j < 0 ||
        i >= c->W || j >= c->H) {
        c->order_ok = 0;
        return false;
    }
    c->calls[j * c->W + i]++;
    if (j * c->W + i != c->last + 1) c->order_ok = 0;
    c->last = j * c->W + i;
    if ((i + j) % 3 == 0) return false;        /* no preimage */
    if ((i + 2 * j) % 7 == 0) {                /* "true" with a non-finite position */
        *in_xy = uvt_v2((uvt_real)NAN, 0);
        return true;
    }
    *in_xy = uvt_v2((uvt_real)(i % 6) + UVT_R(0.5), (uvt_real)(j % 5) + UVT_R(0.5));
    return true;
}

static void test_once_and_background(void)
{
    uvt_image in, out;
    counter c;
    int i, j, bad = 0, ch;
    make_test_image(&in, 6, 5);
    for (ch = 1; ch <= 4; ch++) {
        CHECK_INT(uvt_image_new(&out, 23, 17, ch), UVT_OK);
        for (i = 0; i < 23 * 17 * ch; i++) out.data[i] = (float)NAN; /* a sentinel every write replaces */
        c.W = 23;
        c.H = 17;
        c.calls = (int *)calloc(23 * 17, sizeof(int));
        c.order_ok = 1;
        c.last = -1;
        CHECK_INT(uvt_warp(&in, &out, sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), counting_map,
                           &c, bg),
                  UVT_OK);
        CHECK(c.order_ok);
        for (j = 0; j < 17; j++)
            for (i = 0; i < 23; i++) {
                uvt_color got = uvt_image_get(&out, i, j), want;
                if (c.calls[j * 23 + i] != 1) bad++;
                if ((i + j) % 3 == 0 || (i + 2 * j) % 7 == 0) want = bg;
                else want = expected(i % 6, j % 5);
                /* stored with as many channels as out has */
                switch (ch) {
                case 1: want = uvt_rgba(want.r, want.r, want.r, 1); break;
                case 2: want = uvt_rgba(want.r, want.r, want.r, want.a); break;
                case 3: want.a = 1; break;
                default: break;
                }
                if (!same_color(got, want)) bad++;
            }
        free(c.calls);
        uvt_image_free(&out);
    }
    CHECK_INT(bad, 0);
    /* a gray input into an RGBA output: expanded */
    {
        uvt_image g;
        CHECK_INT(uvt_image_new(&g, 2, 2, 1), UVT_OK);
        g.data[3] = 0.75f;
        CHECK_INT(uvt_image_new(&out, 2, 2, 4), UVT_OK);
        CHECK_INT(uvt_warp(&g, &out, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), identity_map, NULL,
                           bg),
                  UVT_OK);
        CHECK(same_color(uvt_image_get(&out, 1, 1), uvt_rgba(0.75f, 0.75f, 0.75f, 1)));
        uvt_image_free(&g);
        uvt_image_free(&out);
    }
    /* argument checks: nothing is written */
    {
        uvt_sampler s = sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP);
        uvt_image empty, bad5;
        CHECK_INT(uvt_image_new(&out, 3, 3, 4), UVT_OK);
        memset(&empty, 0, sizeof empty);
        bad5 = in;
        bad5.channels = 5;
        CHECK_INT(uvt_warp(NULL, &out, s, identity_map, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&in, NULL, s, identity_map, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&in, &out, s, NULL, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&empty, &out, s, identity_map, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&in, &empty, s, identity_map, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&bad5, &out, s, identity_map, NULL, bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp(&in, &in, s, identity_map, NULL, bg), UVT_ERR_ARG); /* in place */
        for (i = 0; i < 3 * 3 * 4; i++)
            if (out.data[i] != 0) bad++;
        CHECK_INT(bad, 0);
        CHECK_INT(uvt_warp_affine(NULL, &out, s, uvt_affine_identity(), bg), UVT_ERR_ARG);
        CHECK_INT(uvt_warp_homography(&in, NULL, s, uvt_homography_from_affine(uvt_affine_identity()), bg),
                  UVT_ERR_ARG);
        CHECK(!uvt_affine_map(NULL, uvt_v2(0, 0), NULL));
        CHECK(!uvt_homography_map(NULL, uvt_v2(0, 0), NULL));
        CHECK(!uvt_quad_to_rect_map(NULL, uvt_v2(0, 0), NULL));
        CHECK(!uvt_rect_to_quad_map(NULL, uvt_v2(0, 0), NULL));
        uvt_image_free(&out);
    }
    uvt_image_free(&in);
}

/* Magnify by 2 about the origin: output pixels (2i..2i+1, 2j..2j+1) show
 * input pixel (i, j) with nearest (warp.h's worked numbers). */
static void test_scale(void)
{
    uvt_image in, out;
    int i, j, bad = 0;
    make_test_image(&in, 6, 5);
    CHECK_INT(uvt_image_new(&out, 12, 10, 4), UVT_OK);
    CHECK_INT(uvt_warp_affine(&in, &out, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                              uvt_affine_scale(2, 2), bg),
              UVT_OK);
    for (j = 0; j < 10; j++)
        for (i = 0; i < 12; i++)
            if (!same_color(uvt_image_get(&out, i, j), expected(i / 2, j / 2))) bad++;
    CHECK_INT(bad, 0);
    /* minify by 2: output centre (i + 0.5) maps back to 2i + 1, an input
     * pixel boundary, which belongs to pixel 2i + 1 (half-open cells) */
    uvt_image_free(&out);
    CHECK_INT(uvt_image_new(&out, 3, 2, 4), UVT_OK);
    CHECK_INT(uvt_warp_affine(&in, &out, sampler(UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                              uvt_affine_scale(UVT_R(0.5), UVT_R(0.5)), bg),
              UVT_OK);
    for (j = 0; j < 2; j++)
        for (i = 0; i < 3; i++)
            if (!same_color(uvt_image_get(&out, i, j), expected(2 * i + 1, 2 * j + 1))) bad++;
    CHECK_INT(bad, 0);
    uvt_image_free(&in);
    uvt_image_free(&out);
}

/* ---------------------------------------------------------------------
 * Filtered warps. */

static void fill_checker(uvt_image *img, int sq)
{
    int i, j, c;
    for (j = 0; j < img->height; j++)
        for (i = 0; i < img->width; i++)
            for (c = 0; c < img->channels; c++)
                uvt_image_texel(img, i, j)[c] = (float)(((i / sq) + (j / sq)) & 1);
}

/* The Jacobians of the built-in maps against central differences of the
 * same maps evaluated in binary128 from their definitions (warp.h), with a
 * step of 1e-6 pixel (truncation error ~1e-12 relative, far below the
 * tolerance, which is the jacobian's own rounding). */
typedef struct qmap {
    int kind; /* 0 affine, 1 homography, 2 quad-to-rect, 3 rect-to-quad */
    quad m[3][3];
    quad c[4][2], w, h;
} qmap;

static void qmap_apply(const qmap *q, quad x, quad y, quad *ox, quad *oy)
{
    if (q->kind == 0 || q->kind == 1) {
        quad X = q->m[0][0] * x + q->m[0][1] * y + q->m[0][2], Y = q->m[1][0] * x + q->m[1][1] * y + q->m[1][2];
        quad W = q->kind == 0 ? 1 : q->m[2][0] * x + q->m[2][1] * y + q->m[2][2];
        *ox = X / W;
        *oy = Y / W;
    } else if (q->kind == 2) {
        quad a = x / q->w, b = y / q->h;
        *ox = (1 - a) * (1 - b) * q->c[0][0] + a * (1 - b) * q->c[1][0] + a * b * q->c[2][0] + (1 - a) * b * q->c[3][0];
        *oy = (1 - a) * (1 - b) * q->c[0][1] + a * (1 - b) * q->c[1][1] + a * b * q->c[2][1] + (1 - a) * b * q->c[3][1];
    } else {
        /* invert P(a, b) = (x, y) by Newton from the centre, in binary128 */
        quad a = (quad)0.5, b = (quad)0.5;
        int it;
        for (it = 0; it < 60; it++) {
            quad px = (1 - a) * (1 - b) * q->c[0][0] + a * (1 - b) * q->c[1][0] + a * b * q->c[2][0] + (1 - a) * b * q->c[3][0] - x;
            quad py = (1 - a) * (1 - b) * q->c[0][1] + a * (1 - b) * q->c[1][1] + a * b * q->c[2][1] + (1 - a) * b * q->c[3][1] - y;
            quad dax = (1 - b) * (q->c[1][0] - q->c[0][0]) + b * (q->c[2][0] - q->c[3][0]);
            quad day = (1 - b) * (q->c[1][1] - q->c[0][1]) + b * (q->c[2][1] - q->c[3][1]);
            quad dbx = (1 - a) * (q->c[3][0] - q->c[0][0]) + a * (q->c[2][0] - q->c[1][0]);
            quad dby = (1 - a) * (q->c[3][1] - q->c[0][1]) + a * (q->c[2][1] - q->c[1][1]);
            quad det = dax * dby - day * dbx;
            a -= (dby * px - dbx * py) / det;
            b -= (-day * px + dax * py) / det;
        }
        *ox = a * q->w;
        *oy = b * q->h;
    }
}

static void test_jacobians(void)
{
    int kind, k;
    double worst[4] = { 0, 0, 0, 0 };
    for (kind = 0; kind < 4; kind++)
        for (k = 0; k < 200; k++) {
            qmap q;
            uvt_affine af;
            uvt_homography ho;
            uvt_quad_warp qw;
            void *user;
            uvt_inverse_jacobian jf;
            uvt_vec2 p = uvt_v2(rng_real(5, 60), rng_real(5, 40)), got;
            uvt_footprint J;
            quad hstep = (quad)1e-6, x0, y0, x1, y1, ref[4], scale = 0;
            int a, b, e;
            memset(&q, 0, sizeof q);
            q.kind = kind;
            if (kind <= 1) {
                for (a = 0; a < 3; a++)
                    for (b = 0; b < 3; b++) {
                        uvt_real v = rng_real(-2, 2);
                        if (a == 2) v = kind == 0 ? (b == 2 ? 1 : 0) : (b == 2 ? rng_real(0.5, 1.5) : rng_real(-0.004, 0.004));
                        if (a < 2) af.m[a][b] = v;
                        ho.m[a][b] = v;
                        q.m[a][b] = v;
                    }
                user = kind == 0 ? (void *)&af : (void *)&ho;
                jf = kind == 0 ? uvt_affine_map_jacobian : uvt_homography_map_jacobian;
            } else {
                /* a convex quad around (10..60, 5..45) */
                const double base[4][2] = { { 8, 4 }, { 62, 2 }, { 66, 47 }, { 4, 44 } };
                for (a = 0; a < 4; a++) {
                    qw.corner[a] = uvt_v2(rng_real(base[a][0] - 3, base[a][0] + 3), rng_real(base[a][1] - 3, base[a][1] + 3));
                    q.c[a][0] = qw.corner[a].x;
                    q.c[a][1] = qw.corner[a].y;
                }
                qw.width = 40;
                qw.height = 30;
                q.w = 40;
                q.h = 30;
                user = &qw;
                jf = kind == 2 ? uvt_quad_to_rect_map_jacobian : uvt_rect_to_quad_map_jacobian;
                if (kind == 2) p = uvt_v2(rng_real(1, 39), rng_real(1, 29));
            }
            if (!jf(user, p, &got, &J)) continue;
            qmap_apply(&q, (quad)p.x + hstep, p.y, &x1, &y1);
            qmap_apply(&q, (quad)p.x - hstep, p.y, &x0, &y0);
            ref[0] = (x1 - x0) / (2 * hstep);
            ref[1] = (y1 - y0) / (2 * hstep);
            qmap_apply(&q, p.x, (quad)p.y + hstep, &x1, &y1);
            qmap_apply(&q, p.x, (quad)p.y - hstep, &x0, &y0);
            ref[2] = (x1 - x0) / (2 * hstep);
            ref[3] = (y1 - y0) / (2 * hstep);
            for (e = 0; e < 4; e++) scale = fabsq(ref[e]) > scale ? fabsq(ref[e]) : scale;
            {
                double d[4] = { (double)fabsq((quad)J.duv_dx.x - ref[0]), (double)fabsq((quad)J.duv_dx.y - ref[1]),
                                (double)fabsq((quad)J.duv_dy.x - ref[2]), (double)fabsq((quad)J.duv_dy.y - ref[3]) };
                for (e = 0; e < 4; e++) {
                    double rel = d[e] / (double)(scale > 1 ? scale : 1);
                    if (rel > worst[kind]) worst[kind] = rel;
                }
            }
        }
    /* a few dozen roundings of uvt_real, and the Newton inverse's rounding
     * for rect-to-quad */
    for (kind = 0; kind < 4; kind++) CHECK_NEAR(worst[kind], 0, 2000 * (double)eps);
    /* the worked numbers of warp.h */
    {
        uvt_quad_warp qw;
        uvt_vec2 in;
        uvt_footprint J;
        uvt_affine inv;
        qw.corner[0] = uvt_v2(10, 10);
        qw.corner[1] = uvt_v2(30, 10);
        qw.corner[2] = uvt_v2(30, 20);
        qw.corner[3] = uvt_v2(10, 20);
        qw.width = 4;
        qw.height = 2;
        CHECK(uvt_quad_to_rect_map_jacobian(&qw, uvt_v2(0.5, 0.5), &in, &J));
        CHECK(J.duv_dx.x == 5 && J.duv_dx.y == 0 && J.duv_dy.x == 0 && J.duv_dy.y == 5);
        CHECK(uvt_affine_invert(uvt_affine_scale(0.25, 0.25), &inv));
        CHECK(uvt_affine_map_jacobian(&inv, uvt_v2(3, 7), &in, &J));
        CHECK(J.duv_dx.x == 4 && J.duv_dx.y == 0 && J.duv_dy.x == 0 && J.duv_dy.y == 4);
        CHECK(!uvt_affine_map_jacobian(NULL, uvt_v2(3, 7), &in, &J));
    }
}

/* A 0.25x shrink of a checker of 2-pixel squares, turned by 7 degrees so
 * that point samples do not fall on a lucky phase: trilinear and EWA give
 * the mean grey, nearest and bilinear give moire. Level 1 of this checker
 * is a checker of 1-texel squares 0.25 and 0.75 (kernel 1/8 3/8 3/8 1/8:
 * (1 + 0 + 0 + 1) / 8 and (0 + 3 + 3 + 0) / 8), level 2 is exactly 0.5, and
 * the footprint is 4 pixels: level 2. The tolerance 1e-4 allows the
 * rounding of the rotation, which puts lod a hair below 2 (a blend with
 * level 1 of weight ~1e-7); reading level 1 would be off by 0.25. */
static void test_shrunk_checker(void)
{
    uvt_image in, out;
    int f, k;
    uvt_affine fwd = uvt_affine_mul(uvt_affine_rotate(UVT_R(0.12217304763960307), uvt_v2(32, 32)),
                                    uvt_affine_scale(UVT_R(0.25), UVT_R(0.25)));
    CHECK_INT(uvt_image_new(&in, 256, 256, 1), UVT_OK);
    fill_checker(&in, 2);
    CHECK_INT(uvt_image_new(&out, 64, 64, 1), UVT_OK);
    for (f = 0; f < 4; f++) {
        double worst = 0;
        CHECK_INT(uvt_warp_affine(&in, &out, sampler((uvt_filter)f, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), fwd, bg),
                  UVT_OK);
        for (k = 0; k < 64 * 64; k++)
            if (fabs(out.data[k] - 0.5) > worst) worst = fabs(out.data[k] - 0.5);
        printf("# 0.25x shrink of a 2-pixel checker, %s: worst |grey - 0.5| = %.4g\n", uvt_filter_name((uvt_filter)f),
               worst);
        if (f >= UVT_FILTER_TRILINEAR) {
            CHECK_NEAR(worst, 0, 1e-4);
        } else {
            CHECK(worst > 0.3); /* the aliasing the filter removes */
        }
    }
    /* and the same through a user map (central differences) */
    {
        uvt_affine inv;
        double worst = 0;
        CHECK(uvt_affine_invert(fwd, &inv));
        CHECK_INT(uvt_warp(&in, &out, sampler(UVT_FILTER_EWA, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), uvt_affine_map,
                           &inv, bg),
                  UVT_OK);
        for (k = 0; k < 64 * 64; k++)
            if (fabs(out.data[k] - 0.5) > worst) worst = fabs(out.data[k] - 0.5);
        CHECK_NEAR(worst, 0, 1e-4);
    }
    uvt_image_free(&in);
    uvt_image_free(&out);
}

/* Central differences of an affine map are exact up to rounding: the user
 * map gives what the analytic Jacobian gives; and a constant input stays
 * exactly constant through any filtered warp. */
static uvt_affine diff_affine;
static int diff_calls;
static bool plain_affine(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    (void)user;
    diff_calls++;
    return uvt_affine_map(&diff_affine, out_xy, in_xy);
}

static void test_filtered_user_map(void)
{
    uvt_image in, a, b;
    uvt_affine fwd = uvt_affine_mul(uvt_affine_rotate(UVT_R(0.5), uvt_v2(10, 10)), uvt_affine_scale(UVT_R(0.3), UVT_R(0.2)));
    int f, k;
    CHECK_INT(uvt_image_new(&in, 96, 80, 3), UVT_OK);
    fill_random(&in);
    CHECK_INT(uvt_image_new(&a, 40, 30, 3), UVT_OK);
    CHECK_INT(uvt_image_new(&b, 40, 30, 3), UVT_OK);
    CHECK(uvt_affine_invert(fwd, &diff_affine));
    for (f = UVT_FILTER_TRILINEAR; f <= UVT_FILTER_EWA; f++) {
        double worst = 0;
        uvt_sampler s = sampler((uvt_filter)f, UVT_WRAP_MIRROR, UVT_WRAP_REPEAT);
        CHECK_INT(uvt_warp_affine(&in, &a, s, fwd, bg), UVT_OK);
        diff_calls = 0;
        CHECK_INT(uvt_warp(&in, &b, s, plain_affine, NULL, bg), UVT_OK);
        CHECK_INT(diff_calls, 5 * 40 * 30); /* warp.h: five calls per pixel */
        for (k = 0; k < 40 * 30 * 3; k++)
            if (fabs(a.data[k] - b.data[k]) > worst) worst = fabs(a.data[k] - b.data[k]);
        CHECK_NEAR(worst, 0, 1e-3);
    }
    /* bilinear: the map once per pixel, and uvt_warp_jacobian ignores the
     * Jacobian (the same image as uvt_warp) */
    diff_calls = 0;
    CHECK_INT(uvt_warp(&in, &b, sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), plain_affine, NULL, bg),
              UVT_OK);
    CHECK_INT(diff_calls, 40 * 30);
    CHECK_INT(uvt_warp_jacobian(&in, &a, sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                uvt_affine_map_jacobian, &diff_affine, bg),
              UVT_OK);
    CHECK(images_equal(&a, &b));
    CHECK_INT(uvt_warp_jacobian(&in, &a, sampler(UVT_FILTER_EWA, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), NULL, NULL, bg),
              UVT_ERR_ARG);
    CHECK_INT(uvt_warp(&in, &in, sampler(UVT_FILTER_EWA, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), plain_affine, NULL, bg),
              UVT_ERR_ARG);
    /* a constant stays exact, whatever the footprint (a homography to the
     * horizon: huge footprints near it) */
    {
        uvt_homography h;
        int bad = 0;
        for (k = 0; k < 96 * 80 * 3; k++) in.data[k] = 0.3f;
        h.m[0][0] = 1; h.m[0][1] = 0.2; h.m[0][2] = 0;
        h.m[1][0] = 0; h.m[1][1] = 1; h.m[1][2] = 0;
        h.m[2][0] = 0; h.m[2][1] = 0.03; h.m[2][2] = 1;
        for (f = UVT_FILTER_TRILINEAR; f <= UVT_FILTER_EWA; f++) {
            CHECK_INT(uvt_warp_homography(&in, &a, sampler((uvt_filter)f, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), h, bg),
                      UVT_OK);
            for (k = 0; k < 40 * 30 * 3; k++)
                if (a.data[k] != 0.3f) bad++;
        }
        CHECK_INT(bad, 0);
    }
    /* the identity through a filtered warp is the bilinear one, bit for
     * bit: a footprint of one pixel is not a minification */
    {
        uvt_image c, d;
        fill_random(&in);
        CHECK_INT(uvt_image_new(&c, 96, 80, 3), UVT_OK);
        CHECK_INT(uvt_image_new(&d, 96, 80, 3), UVT_OK);
        CHECK_INT(uvt_warp_affine(&in, &c, sampler(UVT_FILTER_EWA, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                  uvt_affine_translate(UVT_R(0.3), UVT_R(-0.7)), bg),
                  UVT_OK);
        CHECK_INT(uvt_warp_affine(&in, &d, sampler(UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP),
                                  uvt_affine_translate(UVT_R(0.3), UVT_R(-0.7)), bg),
                  UVT_OK);
        CHECK(images_equal(&c, &d));
        uvt_image_free(&c);
        uvt_image_free(&d);
    }
    uvt_image_free(&in);
    uvt_image_free(&a);
    uvt_image_free(&b);
}

int main(void)
{
    test_identity();
    test_translation();
    test_rotation();
    test_scale();
    test_affine_invert();
    test_homography();
    test_horizon();
    test_quads();
    test_once_and_background();
    test_jacobians();
    test_shrunk_checker();
    test_filtered_user_map();
    return check_done();
}
