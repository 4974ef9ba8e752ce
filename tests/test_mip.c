/* test_mip.c - MIP pyramids (uvt_mipmap_build) and the filtered lookups
 * (uvt_mipmap_sample, _px: trilinear and EWA), and the filter names.
 * References are written here again from the definitions in mip.h, in
 * binary128: the tent weights by integrating the tent piece by piece, the
 * wrap modes with a true mod, the EWA sum over every texel of the level.
 */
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
#include "../lib/ewa_table.h"

typedef __float128 quad;

static uint64_t rng_state = 0x6d69706d6170u;
static double rng_unit(void) { return (double)(test_splitmix(&rng_state) >> 11) * (1.0 / 9007199254740992.0); }
static int rng_int(int n) { return (int)(test_splitmix(&rng_state) % (uint64_t)n); }

static const uvt_wrap wraps[3] = { UVT_WRAP_REPEAT, UVT_WRAP_CLAMP, UVT_WRAP_MIRROR };

static uvt_sampler sampler(uvt_filter f, uvt_wrap wu, uvt_wrap wv)
{
    uvt_sampler s;
    memset(&s, 0, sizeof s);
    s.filter = f;
    s.wrap_u = wu;
    s.wrap_v = wv;
    return s;
}

static uvt_footprint footprint(double ax, double ay, double bx, double by)
{
    uvt_footprint f;
    f.duv_dx = uvt_v2((uvt_real)ax, (uvt_real)ay);
    f.duv_dy = uvt_v2((uvt_real)bx, (uvt_real)by);
    return f;
}

static int same_color(uvt_color a, uvt_color b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static int finite_color(uvt_color c)
{
    return isfinite(c.r) && isfinite(c.g) && isfinite(c.b) && isfinite(c.a);
}

static double max_diff(uvt_color a, uvt_color b)
{
    double d = fabs((double)a.r - b.r), e;
    e = fabs((double)a.g - b.g); if (e > d) d = e;
    e = fabs((double)a.b - b.b); if (e > d) d = e;
    e = fabs((double)a.a - b.a); if (e > d) d = e;
    return d;
}

static void fill_random(uvt_image *img)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    for (k = 0; k < n; k++) img->data[k] = (float)rng_unit();
}

/* A checker of squares `sq` texels wide, 0 and 1, gray. */
static void fill_checker(uvt_image *img, int sq)
{
    int i, j;
    for (j = 0; j < img->height; j++)
        for (i = 0; i < img->width; i++)
            img->data[(size_t)j * (size_t)img->width + (size_t)i] = (float)(((i / sq) + (j / sq)) & 1);
}

/* ---------------------------------------------------------------------
 * References. */

static int ref_wrap(long k, int n, uvt_wrap w)
{
    long m;
    if (w == UVT_WRAP_REPEAT) {
        m = k % n;
        return (int)(m < 0 ? m + n : m);
    }
    if (w == UVT_WRAP_MIRROR) {
        m = k % (2L * n);
        if (m < 0) m += 2L * n;
        return (int)(m < n ? m : 2L * n - 1 - m);
    }
    return k < 0 ? 0 : k >= n ? n - 1 : (int)k;
}

/* The tent of half-width s about c, normalised to area 1, at x. */
static quad tent(quad x, quad c, quad s)
{
    quad d = fabsq(x - c) / s;
    return d >= 1 ? 0 : (1 - d) / s;
}

/* Its integral over [k, k + 1): the tent is linear between its breakpoints
 * c - s, c, c + s, so the integral of each piece is its length times the
 * value at its midpoint (exact for a linear function). */
static quad tent_weight(int k, quad c, quad s)
{
    quad cut[5], lo = k, hi = (quad)k + 1, sum = 0;
    int n = 0, a;
    cut[n++] = lo;
    if (c - s > lo && c - s < hi) cut[n++] = c - s;
    if (c > lo && c < hi) cut[n++] = c;
    if (c + s > lo && c + s < hi) cut[n++] = c + s;
    cut[n++] = hi;
    for (a = 0; a + 1 < n; a++) sum += (cut[a + 1] - cut[a]) * tent((cut[a] + cut[a + 1]) / 2, c, s);
    return sum;
}

/* Level l + 1 from level l by the definition: the tent of each axis applied
 * to every input texel, in binary128, one channel. */
static quad ref_reduced(const uvt_image *src, int w2, int h2, int i, int j, int ch, uvt_wrap wu, uvt_wrap wv)
{
    quad sx = (quad)src->width / w2, sy = (quad)src->height / h2, cx = (i + (quad)0.5) * sx,
         cy = (j + (quad)0.5) * sy, sum = 0;
    long kx, ky;
    for (ky = (long)floorq(cy - sy) - 1; ky <= (long)ceilq(cy + sy) + 1; ky++) {
        quad wy = src->height == 1 ? (ky == 0) : tent_weight((int)ky, cy, sy);
        if (wy == 0) continue;
        for (kx = (long)floorq(cx - sx) - 1; kx <= (long)ceilq(cx + sx) + 1; kx++) {
            quad wx = src->width == 1 ? (kx == 0) : tent_weight((int)kx, cx, sx);
            if (wx == 0) continue;
            sum += wx * wy *
                   src->data[((size_t)ref_wrap(ky, src->height, wv) * (size_t)src->width +
                              (size_t)ref_wrap(kx, src->width, wu)) * (size_t)src->channels + (size_t)ch];
        }
    }
    return sum;
}

/* ---------------------------------------------------------------------
 * Names. */

static void test_names(void)
{
    static const char *names[4] = { "nearest", "bilinear", "trilinear", "ewa" };
    uvt_filter f;
    int k;
    for (k = 0; k < 4; k++) {
        CHECK_STR(uvt_filter_name((uvt_filter)k), names[k]);
        f = (uvt_filter)99;
        CHECK(uvt_filter_parse(names[k], &f));
        CHECK_INT(f, k);
    }
    CHECK_STR(uvt_filter_name((uvt_filter)7), "unknown");
    CHECK_STR(uvt_filter_name((uvt_filter)-1), "unknown");
    f = UVT_FILTER_EWA;
    CHECK(!uvt_filter_parse("Bilinear", &f));
    CHECK(!uvt_filter_parse("ewa ", &f));
    CHECK(!uvt_filter_parse("", &f));
    CHECK(!uvt_filter_parse(NULL, &f));
    CHECK(!uvt_filter_parse("nearest", NULL));
    CHECK_INT(f, UVT_FILTER_EWA); /* untouched */
    CHECK_INT(UVT_DEFAULT_ANISOTROPY, 16);
}

/* uvt_image_sample knows no footprint: TRILINEAR and EWA are BILINEAR. */
static void test_image_sample_filtered_is_bilinear(void)
{
    uvt_image img;
    int k, w, bad = 0;
    CHECK_INT(uvt_image_new(&img, 7, 5, 3), UVT_OK);
    fill_random(&img);
    for (w = 0; w < 3; w++)
        for (k = 0; k < 2000; k++) {
            uvt_vec2 uv = uvt_v2((uvt_real)(rng_unit() * 3 - 1), (uvt_real)(rng_unit() * 3 - 1));
            uvt_color b = uvt_image_sample(&img, sampler(UVT_FILTER_BILINEAR, wraps[w], wraps[w]), uv);
            uvt_color t = uvt_image_sample(&img, sampler(UVT_FILTER_TRILINEAR, wraps[w], wraps[w]), uv);
            uvt_color e = uvt_image_sample(&img, sampler(UVT_FILTER_EWA, wraps[w], wraps[w]), uv);
            uvt_color bp = uvt_image_sample_px(&img, sampler(UVT_FILTER_BILINEAR, wraps[w], wraps[w]), uv);
            uvt_color ep = uvt_image_sample_px(&img, sampler(UVT_FILTER_EWA, wraps[w], wraps[w]), uv);
            if (!same_color(b, t) || !same_color(b, e) || !same_color(bp, ep)) bad++;
        }
    CHECK_INT(bad, 0);
    uvt_image_free(&img);
}

/* ---------------------------------------------------------------------
 * Pyramid. */

static void test_level_sizes(void)
{
    static const int sizes[][2] = { { 1024, 1024 }, { 1000, 600 }, { 7, 1 }, { 1, 1 }, { 1, 9 },
                                    { 3, 5 }, { 65, 2 }, { 2, 2 } };
    size_t k;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        uvt_image img;
        uvt_mipmap m;
        int W = sizes[k][0], H = sizes[k][1], l, w = W, h = H, levels = 1, big = W > H ? W : H;
        while (big >>= 1) levels++; /* 1 + floor(log2(max(W, H))) */
        CHECK_INT(uvt_image_new(&img, W, H, 1), UVT_OK);
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_CLAMP), UVT_OK);
        CHECK_INT(m.n_levels, levels);
        CHECK_INT(m.wrap_u, UVT_WRAP_REPEAT);
        CHECK_INT(m.wrap_v, UVT_WRAP_CLAMP);
        for (l = 0; l < m.n_levels; l++) {
            CHECK_INT(m.levels[l].width, w);
            CHECK_INT(m.levels[l].height, h);
            CHECK_INT(m.levels[l].channels, 1);
            w = w / 2 > 1 ? w / 2 : 1;
            h = h / 2 > 1 ? h / 2 : 1;
        }
        CHECK_INT(m.levels[m.n_levels - 1].width, 1);
        CHECK_INT(m.levels[m.n_levels - 1].height, 1);
        uvt_mipmap_free(&m);
        CHECK(m.levels == NULL && m.n_levels == 0);
        uvt_mipmap_free(&m); /* twice: harmless */
        uvt_image_free(&img);
    }
    /* the header's worked numbers */
    {
        uvt_image img;
        uvt_mipmap m;
        CHECK_INT(uvt_image_new(&img, 1000, 600, 1), UVT_OK);
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
        CHECK_INT(m.n_levels, 10);
        CHECK_INT(m.levels[4].width, 62);
        CHECK_INT(m.levels[4].height, 37);
        CHECK_INT(m.levels[8].width, 3);
        CHECK_INT(m.levels[8].height, 2);
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
}

static void test_memory(void)
{
    uvt_image img;
    uvt_mipmap m;
    int p;
    for (p = 0; p <= 10; p++) {
        int n = 1 << p;
        size_t base = (size_t)n * (size_t)n;
        CHECK_INT(uvt_image_new(&img, n, n, 1), UVT_OK);
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
        /* exactly (4 base - 1) / 3: the geometric series 1 + 1/4 + ... */
        CHECK_INT(uvt_mipmap_texels(&m), (4 * base - 1) / 3);
        CHECK(3 * uvt_mipmap_texels(&m) < 4 * base);
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
    CHECK_INT(uvt_mipmap_texels(&m), 0);
    CHECK_INT(uvt_mipmap_texels(NULL), 0);
    /* 1000 x 600 (mip.h): 1.3332 of the base */
    CHECK_INT(uvt_image_new(&img, 1000, 600, 1), UVT_OK);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
    CHECK_NEAR((double)uvt_mipmap_texels(&m) / 600000.0, 1.3332, 0.00005);
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

static void test_bad_build(void)
{
    uvt_image img = { 0, 0, 0, NULL }, ok;
    uvt_mipmap m;
    memset(&m, 0x55, sizeof m);
    CHECK_INT(uvt_mipmap_build(&m, NULL, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_ERR_ARG);
    CHECK(m.levels == NULL && m.n_levels == 0);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_ERR_ARG);
    CHECK_INT(uvt_image_new(&ok, 2, 2, 1), UVT_OK);
    CHECK_INT(uvt_mipmap_build(NULL, &ok, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_ERR_ARG);
    ok.channels = 5;
    CHECK_INT(uvt_mipmap_build(&m, &ok, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_ERR_ARG);
    ok.channels = 1;
    uvt_image_free(&ok);
    uvt_mipmap_free(NULL);
    /* an invalid pyramid samples as the missing colour */
    {
        float lod = 5;
        uvt_color c = uvt_mipmap_sample(NULL, sampler(UVT_FILTER_EWA, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                        uvt_v2(0.5, 0.5), footprint(0, 0, 0, 0), &lod);
        CHECK(same_color(c, UVT_COLOR_MISSING));
        CHECK(lod == 0);
        m.n_levels = 0;
        m.levels = NULL;
        c = uvt_mipmap_sample_px(&m, sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT),
                                 uvt_v2(0.5, 0.5), footprint(0, 0, 0, 0), NULL);
        CHECK(same_color(c, UVT_COLOR_MISSING));
    }
}

/* Constants stay constant, bit for bit, at every level: every size from
 * 1 to 19 on each axis, every wrap pair, 1 to 4 channels, values that are
 * not representable sums (0.1f), negative, huge and infinite. */
static void test_constant_levels(void)
{
    static const float values[] = { 0.1f, -3.7e-3f, 1.0f / 3.0f, 3e38f, 1e-40f };
    int W, H, wu, wv, bad = 0, builds = 0;
    for (W = 1; W <= 19; W++)
        for (H = 1; H <= 19; H += (W % 3) + 1)
            for (wu = 0; wu < 3; wu++)
                for (wv = 0; wv < 3; wv++) {
                    uvt_image img;
                    uvt_mipmap m;
                    int C = 1 + (W + H + wu) % 4, l;
                    float v = values[(W * 7 + H + wv) % 5];
                    size_t k, n;
                    if (uvt_image_new(&img, W, H, C) != UVT_OK) { bad++; continue; }
                    n = (size_t)W * (size_t)H * (size_t)C;
                    for (k = 0; k < n; k++) img.data[k] = (k % (size_t)C == 1) ? -v : v;
                    if (uvt_mipmap_build(&m, &img, wraps[wu], wraps[wv]) != UVT_OK) { bad++; uvt_image_free(&img); continue; }
                    builds++;
                    for (l = 0; l < m.n_levels; l++) {
                        const uvt_image *L = &m.levels[l];
                        n = (size_t)L->width * (size_t)L->height * (size_t)C;
                        for (k = 0; k < n; k++)
                            if (memcmp(&L->data[k], (k % (size_t)C == 1) ? &(float){ -v } : &v, sizeof v) != 0) {
                                if (bad < 5)
                                    fprintf(stderr, "    %dx%d level %d texel %zu: %.9g, not %.9g\n", W, H, l, k,
                                            (double)L->data[k], (double)v);
                                bad++;
                            }
                    }
                    uvt_mipmap_free(&m);
                    uvt_image_free(&img);
                }
    CHECK_INT(bad, 0);
    CHECK(builds > 1000);
    /* an infinite constant */
    {
        uvt_image img;
        uvt_mipmap m;
        int l;
        CHECK_INT(uvt_image_new(&img, 5, 3, 1), UVT_OK);
        for (l = 0; l < 15; l++) img.data[l] = INFINITY;
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_MIRROR, UVT_WRAP_REPEAT), UVT_OK);
        for (l = 0; l < m.n_levels; l++) CHECK(m.levels[l].data[0] == INFINITY);
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
}

/* Every level against the binary128 definition, on random textures of odd
 * and even sizes, every wrap mode. */
static void test_levels_against_reference(void)
{
    static const int sizes[][2] = { { 8, 8 }, { 7, 5 }, { 3, 3 }, { 12, 1 }, { 1, 6 }, { 9, 16 }, { 33, 17 } };
    size_t k;
    int w;
    double worst = 0;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++)
        for (w = 0; w < 9; w++) {
            uvt_image img;
            uvt_mipmap m;
            uvt_wrap wu = wraps[w % 3], wv = wraps[w / 3];
            int l, i, j, c;
            CHECK_INT(uvt_image_new(&img, sizes[k][0], sizes[k][1], 2), UVT_OK);
            fill_random(&img);
            CHECK_INT(uvt_mipmap_build(&m, &img, wu, wv), UVT_OK);
            for (l = 1; l < m.n_levels; l++) {
                const uvt_image *src = &m.levels[l - 1], *dst = &m.levels[l];
                for (j = 0; j < dst->height; j++)
                    for (i = 0; i < dst->width; i++)
                        for (c = 0; c < 2; c++) {
                            quad want = ref_reduced(src, dst->width, dst->height, i, j, c, wu, wv);
                            double d = fabs((double)((quad)dst->data[((size_t)j * dst->width + i) * 2 + c] - want));
                            if (d > worst) worst = d;
                        }
            }
            uvt_mipmap_free(&m);
            uvt_image_free(&img);
        }
    /* values in [0, 1): one float rounding of the result, plus the double
     * sums (negligible) */
    CHECK_NEAR(worst, 0, 1.0 * FLT_EPSILON);
}

/* The wrap modes at the borders, with the even kernel 1/8 3/8 3/8 1/8: an
 * 8-wide row, 1 at column 7 only: level 1 column 0 reads column -1, which
 * is 7 under repeat (weight 1/8) and 0 under clamp and mirror (0). */
static void test_border_wraps(void)
{
    uvt_image img;
    uvt_mipmap m;
    CHECK_INT(uvt_image_new(&img, 8, 1, 1), UVT_OK);
    img.data[7] = 1;
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
    CHECK(m.levels[1].data[0] == 0.125f);
    CHECK(m.levels[1].data[3] == 0.375f);
    uvt_mipmap_free(&m);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_CLAMP, UVT_WRAP_REPEAT), UVT_OK);
    CHECK(m.levels[1].data[0] == 0.0f);
    CHECK(m.levels[1].data[3] == 0.5f); /* 3/8 + 1/8 from column 8 -> 7 */
    uvt_mipmap_free(&m);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_MIRROR, UVT_WRAP_REPEAT), UVT_OK);
    CHECK(m.levels[1].data[0] == 0.0f);
    CHECK(m.levels[1].data[3] == 0.5f);
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
    /* odd: 5 -> 2 reads two texels out, where clamp and mirror differ:
     * column -2 is 0 (clamp) or 1 (mirror) */
    CHECK_INT(uvt_image_new(&img, 5, 1, 1), UVT_OK);
    img.data[1] = 1;
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP), UVT_OK);
    {
        float clampv = m.levels[1].data[0];
        uvt_mipmap_free(&m);
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_MIRROR, UVT_WRAP_CLAMP), UVT_OK);
        CHECK(m.levels[1].data[0] > clampv);
        CHECK_NEAR(m.levels[1].data[0] - clampv, (double)tent_weight(-2, (quad)1.25, (quad)2.5), 1e-7);
    }
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

/* Repeat preserves the mean: each input texel's weights sum to 1/2 per axis. */
static void test_mean(void)
{
    int p, l;
    for (p = 1; p <= 7; p++) {
        uvt_image img;
        uvt_mipmap m;
        int n = 1 << p;
        quad base = 0;
        size_t k;
        CHECK_INT(uvt_image_new(&img, n, n / 2 > 0 ? n / 2 : 1, 1), UVT_OK);
        fill_random(&img);
        for (k = 0; k < (size_t)img.width * img.height; k++) base += img.data[k];
        base /= (quad)img.width * img.height;
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
        for (l = 1; l < m.n_levels; l++) {
            quad mean = 0;
            const uvt_image *L = &m.levels[l];
            for (k = 0; k < (size_t)L->width * L->height; k++) mean += L->data[k];
            mean /= (quad)L->width * L->height;
            CHECK_NEAR((double)(mean - base), 0, 4 * l * FLT_EPSILON);
        }
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
}

/* ---------------------------------------------------------------------
 * Lookups. */

/* A footprint under one texel, or zero: exactly bilinear on level 0. */
static void test_small_footprint_is_bilinear(void)
{
    uvt_image img;
    uvt_mipmap m;
    int w, k, f, bad = 0, badlod = 0;
    CHECK_INT(uvt_image_new(&img, 37, 20, 4), UVT_OK);
    fill_random(&img);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
    for (w = 0; w < 3; w++)
        for (f = 0; f < 4; f++)
            for (k = 0; k < 1000; k++) {
                uvt_sampler s = sampler((uvt_filter)f, wraps[w], wraps[(w + 1) % 3]);
                uvt_sampler b = sampler(f == 0 ? UVT_FILTER_NEAREST : UVT_FILTER_BILINEAR, wraps[w], wraps[(w + 1) % 3]);
                uvt_vec2 uv = uvt_v2((uvt_real)(rng_unit() * 4 - 2), (uvt_real)(rng_unit() * 4 - 2));
                uvt_vec2 xy = uvt_v2((uvt_real)(rng_unit() * 120 - 40), (uvt_real)(rng_unit() * 60 - 20));
                /* |a|, |b| <= 0.99 texels; k = 0: zero */
                double r = k == 0 ? 0 : 0.99 * rng_unit(), t = rng_unit() * 6.283;
                uvt_footprint fp = footprint(r * cos(t) / 37, r * sin(t) / 20, -r * sin(t) / 37 * 0.5,
                                             r * cos(t) / 20 * 0.5);
                uvt_footprint fpx = footprint(r * cos(t), r * sin(t), -r * sin(t) * 0.5, r * cos(t) * 0.5);
                float lod = -1;
                if (!same_color(uvt_mipmap_sample(&m, s, uv, fp, &lod), uvt_image_sample(&img, b, uv))) bad++;
                if (lod != 0) badlod++;
                if (!same_color(uvt_mipmap_sample_px(&m, s, xy, fpx, &lod), uvt_image_sample_px(&img, b, xy))) bad++;
                if (lod != 0) badlod++;
            }
    CHECK_INT(bad, 0);
    CHECK_INT(badlod, 0);
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

/* Constant textures come back exactly for every footprint. */
static void test_constant_lookup(void)
{
    uvt_image img;
    uvt_mipmap m;
    int k, bad = 0, sz;
    for (sz = 0; sz < 3; sz++) {
        int W = sz == 0 ? 64 : sz == 1 ? 45 : 1, H = sz == 0 ? 64 : sz == 1 ? 13 : 7;
        uvt_color want = uvt_rgba(0.1f, 1.0f / 3.0f, 0.7f, 0.3f);
        CHECK_INT(uvt_image_new(&img, W, H, 4), UVT_OK);
        for (k = 0; k < W * H; k++) {
            img.data[4 * k] = want.r;
            img.data[4 * k + 1] = want.g;
            img.data[4 * k + 2] = want.b;
            img.data[4 * k + 3] = want.a;
        }
        CHECK_INT(uvt_mipmap_build(&m, &img, wraps[sz], wraps[(sz + 2) % 3]), UVT_OK);
        for (k = 0; k < 3000; k++) {
            uvt_sampler s = sampler(k & 1 ? UVT_FILTER_EWA : UVT_FILTER_TRILINEAR, wraps[k % 3], wraps[(k / 3) % 3]);
            double scale = pow(10, rng_unit() * 8 - 5);
            uvt_footprint fp = footprint((rng_unit() - 0.5) * scale, (rng_unit() - 0.5) * scale,
                                         (rng_unit() - 0.5) * scale * rng_unit(), (rng_unit() - 0.5) * scale);
            uvt_vec2 uv = uvt_v2((uvt_real)(rng_unit() * 10 - 5), (uvt_real)(rng_unit() * 10 - 5));
            s.max_anisotropy = (float)(k % 5 == 0 ? 1 : k % 5 == 1 ? 64 : 0);
            if (!same_color(uvt_mipmap_sample(&m, s, uv, fp, NULL), want)) bad++;
            if (!same_color(uvt_mipmap_sample_px(&m, s, uv, fp, NULL), want)) bad++;
        }
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
    CHECK_INT(bad, 0);
}

/* Huge, NaN and infinite footprints. */
static void test_degenerate_footprints(void)
{
    uvt_image img;
    uvt_mipmap m;
    int f, k;
    const double big[] = { 1e30, 1e300, -1e300, 3e38, 1e6 };
    CHECK_INT(uvt_image_new(&img, 32, 16, 3), UVT_OK);
    fill_random(&img);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
    for (f = UVT_FILTER_TRILINEAR; f <= UVT_FILTER_EWA; f++) {
        uvt_sampler s = sampler((uvt_filter)f, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
        uvt_sampler b = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
        uvt_vec2 uv = uvt_v2(0.3, 0.6);
        uvt_color top = uvt_image_get(&m.levels[m.n_levels - 1], 0, 0);
        float lod = -1;
        /* NaN and inf: bilinear on level 0 */
        CHECK(same_color(uvt_mipmap_sample(&m, s, uv, footprint(NAN, 0, 0, 0.5), &lod), uvt_image_sample(&img, b, uv)));
        CHECK(lod == 0);
        CHECK(same_color(uvt_mipmap_sample(&m, s, uv, footprint(0.5, INFINITY, 0, 0), &lod), uvt_image_sample(&img, b, uv)));
        CHECK(same_color(uvt_mipmap_sample(&m, s, uv, footprint(0.5, 0, -INFINITY, 0), NULL), uvt_image_sample(&img, b, uv)));
        CHECK(same_color(uvt_mipmap_sample_px(&m, s, uv, footprint(0.5, 0, 0, NAN), &lod), uvt_image_sample_px(&img, b, uv)));
        /* huge finite: the top level (the mean) */
        for (k = 0; k < 5; k++) {
            uvt_color c;
            if (!isfinite((uvt_real)big[k])) continue; /* 1e300 is inf as a float: tested above */
            c = uvt_mipmap_sample(&m, s, uv, footprint(big[k], big[k] * 0.5, -big[k], 0), &lod);
            CHECK(finite_color(c));
            if (!same_color(c, top) || lod != (float)(m.n_levels - 1))
                fprintf(stderr, "    filter %d, footprint %g: lod %g, r %.9g (top %.9g)\n", f, big[k], (double)lod,
                        (double)c.r, (double)top.r);
            CHECK(same_color(c, top));
            CHECK(lod == (float)(m.n_levels - 1));
            c = uvt_mipmap_sample(&m, s, uv, footprint(big[k], 0, 0, 0), &lod);
            CHECK(finite_color(c));
            c = uvt_mipmap_sample_px(&m, s, uv, footprint(big[k], big[k], big[k], -big[k]), &lod);
            CHECK(same_color(c, top));
        }
        /* NaN and huge positions */
        CHECK(finite_color(uvt_mipmap_sample(&m, s, uvt_v2(NAN, 1e30), footprint(0.1, 0, 0, 0.1), NULL)));
        CHECK(finite_color(uvt_mipmap_sample_px(&m, s, uvt_v2(-1e30, INFINITY), footprint(5, 0, 0, 5), NULL)));
    }
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

/* The level choice: mip.h's worked numbers. */
static void test_level_choice(void)
{
    uvt_image img;
    uvt_mipmap m;
    uvt_sampler tri = sampler(UVT_FILTER_TRILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    uvt_sampler ewa = sampler(UVT_FILTER_EWA, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    uvt_sampler bil = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
    uvt_vec2 uv = uvt_v2(0.3071, 0.777);
    float lod = -1;
    uvt_color c, c1, c2;
    int k;
    CHECK_INT(uvt_image_new(&img, 1024, 1024, 1), UVT_OK);
    fill_random(&img);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
    /* du/dx = 1/256 -> 4 texels -> level 2 alone */
    c = uvt_mipmap_sample(&m, tri, uv, footprint(1.0 / 256, 0, 0, 1.0 / 1024), &lod);
    CHECK(lod == 2.0f);
    CHECK(same_color(c, uvt_image_sample(&m.levels[2], bil, uv)));
    c = uvt_mipmap_sample_px(&m, tri, uvt_v2(100.25, 3.5), footprint(4, 0, 0, 1), &lod);
    CHECK(lod == 2.0f);
    CHECK(same_color(c, uvt_image_sample_px(&m.levels[2], bil, uvt_v2(25.0625, 0.875))));
    /* the larger axis decides, in either slot and either sign */
    uvt_mipmap_sample(&m, tri, uv, footprint(0, 1.0 / 1024, 0, -8.0 / 1024), &lod);
    CHECK(lod == 3.0f);
    /* du/dx = 3/1024: lod log2 3, a blend of levels 1 and 2 */
    c = uvt_mipmap_sample(&m, tri, uv, footprint(3.0 / 1024, 0, 0, 0), &lod);
    CHECK_NEAR(lod, log2(3.0), 1e-6);
    c1 = uvt_image_sample(&m.levels[1], bil, uv);
    c2 = uvt_image_sample(&m.levels[2], bil, uv);
    CHECK_NEAR(c.r, c1.r + (log2(3.0) - 1) * ((double)c2.r - c1.r), 4 * FLT_EPSILON);
    /* a diagonal footprint: its length, not its components */
    uvt_mipmap_sample(&m, tri, uv, footprint(4.0 / 1024, 4.0 / 1024, 0, 0), &lod);
    CHECK_NEAR(lod, 2.5, 1e-6);
    /* EWA: the level from the minor axis */
    uvt_mipmap_sample(&m, ewa, uv, footprint(16.0 / 1024, 0, 0, 1.0 / 1024), &lod);
    CHECK(lod == 0.0f);
    uvt_mipmap_sample(&m, ewa, uv, footprint(16.0 / 1024, 0, 0, 4.0 / 1024), &lod);
    CHECK_NEAR(lod, 2.0, 1e-6);
    uvt_mipmap_sample(&m, ewa, uv, footprint(8.0 / 1024, 8.0 / 1024, -2.0 / 1024, 2.0 / 1024), &lod);
    CHECK_NEAR(lod, 1.5, 1e-6); /* axes sqrt(128) and sqrt(8): minor 2^1.5 */
    /* the true ellipse minor axis, not the shorter vector: a = (8, 0),
     * b = (8, 1) span an ellipse with lmin = det^2 / lmax = 64 / lmax */
    uvt_mipmap_sample(&m, ewa, uv, footprint(8.0 / 1024, 0, 8.0 / 1024, 1.0 / 1024), &lod);
    {
        double ma = 128, mb = -8, mc = 1, lmax = 0.5 * (ma + mc) + sqrt(0.25 * (ma - mc) * (ma - mc) + mb * mb);
        double lmin = 64 / lmax, want = lmax > 256 * lmin ? 0.5 * log2(lmax / 256) : 0.5 * log2(lmin);
        CHECK_NEAR(lod, want < 0 ? 0 : want, 1e-5);
    }
    /* anisotropy clamp: 64 x 1 texels -> minor 64 / 16 = 4 -> level 2 */
    uvt_mipmap_sample(&m, ewa, uv, footprint(64.0 / 1024, 0, 0, 1.0 / 1024), &lod);
    CHECK_NEAR(lod, 2.0, 1e-6);
    for (k = 0; k < 6; k++) {
        static const float kk[6] = { 0, 16, 4, 64, 1000, 0.5f };
        static const double want[6] = { 2, 2, 4, 0, 0, 6 }; /* 1000 -> 64; 0.5 -> 1 */
        ewa.max_anisotropy = kk[k];
        uvt_mipmap_sample(&m, ewa, uv, footprint(64.0 / 1024, 0, 0, 1.0 / 1024), &lod);
        CHECK_NEAR(lod, want[k], 1e-6);
    }
    ewa.max_anisotropy = NAN;
    uvt_mipmap_sample(&m, ewa, uv, footprint(64.0 / 1024, 0, 0, 1.0 / 1024), &lod);
    CHECK_NEAR(lod, 2.0, 1e-6);
    ewa.max_anisotropy = 0;
    /* a footprint of zero area: a line 32 texels long -> minor 2 -> level 1 */
    uvt_mipmap_sample(&m, ewa, uv, footprint(32.0 / 1024, 32.0 / 1024 * 0, 0, 0), &lod);
    CHECK_NEAR(lod, 1.0, 1e-6);
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

/* The EWA weight table, a static constant (lib/ewa_table.h): every entry
 * is the float nearest exp(-2 k / 1024) - exp(-2) in binary128, the last
 * two are 0, and the weights fall strictly from the centre to the rim. */
static void test_ewa_table(void)
{
    int k, bad = 0, bad_mono = 0;
    CHECK_INT((int)(sizeof uvt__ewa_table / sizeof uvt__ewa_table[0]), UVT__EWA_TABLE + 2);
    for (k = 0; k <= UVT__EWA_TABLE; k++) {
        quad w = expq(-(quad)UVT__EWA_ALPHA * k / UVT__EWA_TABLE) - expq(-(quad)UVT__EWA_ALPHA);
        if (uvt__ewa_table[k] != (float)w) {
            if (bad++ < 3) fprintf(stderr, "    ewa_table[%d] = %a, want %a\n", k, (double)uvt__ewa_table[k], (double)(float)w);
        }
        if (k > 0 && !(uvt__ewa_table[k] < uvt__ewa_table[k - 1])) bad_mono++;
    }
    CHECK_INT(bad, 0);
    CHECK_INT(bad_mono, 0);
    CHECK(uvt__ewa_table[UVT__EWA_TABLE] == 0 && uvt__ewa_table[UVT__EWA_TABLE + 1] == 0);
    CHECK_NEAR(uvt__ewa_table[0], 0.8646647167633873, 1e-7); /* 1 - exp(-2) */
}

/* The EWA sum against its definition, written out here over every texel of
 * the level (no bounding box), in binary128. The lookups are placed where
 * lod is an integer, so one level is read. */
static void test_ewa_weights(void)
{
    uvt_image img;
    uvt_mipmap m;
    int k, w;
    double worst = 0;
    CHECK_INT(uvt_image_new(&img, 64, 32, 1), UVT_OK);
    fill_random(&img);
    for (w = 0; w < 3; w++) {
        uvt_sampler ewa = sampler(UVT_FILTER_EWA, wraps[w], wraps[(w + 1) % 3]);
        CHECK_INT(uvt_mipmap_build(&m, &img, ewa.wrap_u, ewa.wrap_v), UVT_OK);
        for (k = 0; k < 300; k++) {
            /* a = major (rotated), b = the minor, with minor 1 or 2 texels
             * (lod 0 or 1) and a ratio up to 12 */
            int l = k & 1, i, j;
            double t = rng_unit() * 6.283185307179586, minor = l ? 2 : 1, major = minor * (1 + 11 * rng_unit());
            double ax = major * cos(t), ay = major * sin(t), bx = -minor * sin(t), by = minor * cos(t);
            double u = rng_unit() * 1.2 - 0.1, v = rng_unit() * 1.2 - 0.1;
            const uvt_image *L = &m.levels[l];
            double sx = (double)L->width / 64, sy = (double)L->height / 32;
            /* the level's ellipse Q = S J J^T S + I */
            quad qa = (quad)(ax * ax + bx * bx) * sx * sx + 1, qb = (quad)(ax * ay + bx * by) * sx * sy,
                 qc = (quad)(ay * ay + by * by) * sy * sy + 1, det = qa * qc - qb * qb;
            /* centre from the bottom, v H - 0.5 (CONVENTIONS 6); row j from
             * the bottom is stored row H - 1 - wrap(j); the footprint's y
             * runs down, so dy from the bottom is minus the stored one */
            quad cx = (quad)u * L->width - (quad)0.5, cy = (quad)v * L->height - (quad)0.5, sum = 0, wsum = 0;
            float lod = -1;
            uvt_color got;
            /* footprint in uv: x texels per pixel = du W, y = -dv H */
            got = uvt_mipmap_sample(&m, ewa, uvt_v2((uvt_real)u, (uvt_real)v),
                                    footprint(ax / 64, -ay / 32, bx / 64, -by / 32), &lod);
            if (fabs(lod - l) > 1e-5) {
                fprintf(stderr, "    lod %g, expected %d\n", (double)lod, l);
                worst = 1;
                continue;
            }
            for (j = -L->height; j < 2 * L->height; j++)
                for (i = -L->width; i < 2 * L->width; i++) {
                    quad dx = i - cx, dy = -(j - cy), r2 = (qc * dx * dx - 2 * qb * dx * dy + qa * dy * dy) / det;
                    if (r2 < 1) {
                        quad wt = expq(-2 * r2) - expq(-2);
                        sum += wt * L->data[(size_t)(L->height - 1 - ref_wrap(j, L->height, ewa.wrap_v)) * L->width +
                                            (size_t)ref_wrap(i, L->width, ewa.wrap_u)];
                        wsum += wt;
                    }
                }
            if (fabs((double)((quad)got.r - sum / wsum)) > worst) worst = fabs((double)((quad)got.r - sum / wsum));
        }
        uvt_mipmap_free(&m);
    }
    /* float weights and sums of at most ~ 200 terms of values in [0, 1):
     * a few hundred float epsilons at most */
    CHECK_NEAR(worst, 0, 2e-5);
    uvt_image_free(&img);
}

/* The levels follow the texel rule of level 0 (CONVENTIONS 6), the same
 * on both axes: trilinear with a footprint of exactly 2^l texels reads
 * level l alone, bilinearly around (u W_l - 0.5, v H_l - 0.5) with v
 * counted from the bottom, checked against binary128 (with image.h's snap
 * of the exact fractions) at v near 0, where the old float build formed
 * (1 - v) H in float and lost the low bits of v (an error of about
 * H FLT_EPSILON on an H-texel level: measured 9 FLT_EPSILON, against the 4
 * allowed here for the two float lerps). Nearest through the pyramid: v = 0 under repeat is the bottom row
 * (the old rule read the top one). */
static quad ref_level_bilinear(const uvt_image *L, uvt_wrap wu, uvt_wrap wv, quad u, quad v)
{
    quad xs = u * L->width - (quad)0.5, ys = v * L->height - (quad)0.5, i0 = floorq(xs), j0 = floorq(ys);
    quad fx = xs - i0, fy = ys - j0, tx = 4 * (quad)L->width * UVT_REAL_EPSILON,
         ty = 4 * (quad)L->height * UVT_REAL_EPSILON, t[2][2];
    int a, b;
    if (fx <= tx) fx = 0;
    else if (fx >= 1 - tx) i0 += 1, fx = 0;
    if (fy <= ty) fy = 0;
    else if (fy >= 1 - ty) j0 += 1, fy = 0;
    for (b = 0; b < 2; b++)
        for (a = 0; a < 2; a++)
            t[b][a] = L->data[(size_t)(L->height - 1 - ref_wrap((long)j0 + b, L->height, wv)) * L->width +
                              (size_t)ref_wrap((long)i0 + a, L->width, wu)];
    return (1 - fy) * ((1 - fx) * t[0][0] + fx * t[0][1]) + fy * ((1 - fx) * t[1][0] + fx * t[1][1]);
}

static void test_level_rows(void)
{
    uvt_image img;
    uvt_mipmap m;
    int w, k, l;
    double worst = 0, tol = 4 * FLT_EPSILON + 8 * 512 * DBL_EPSILON;
    CHECK_INT(uvt_image_new(&img, 256, 256, 1), UVT_OK);
    fill_random(&img);
    for (w = 0; w < 3; w++) {
        uvt_sampler tri = sampler(UVT_FILTER_TRILINEAR, wraps[w], wraps[w]);
        CHECK_INT(uvt_mipmap_build(&m, &img, wraps[w], wraps[w]), UVT_OK);
        for (k = 0; k < 3000; k++) {
            const uvt_image *L;
            double sc, d;
            uvt_real u = (uvt_real)rng_unit(), v = (uvt_real)(rng_unit() * (k & 1 ? 0.01 : 1));
            float lod = -1;
            uvt_color got;
            l = 1 + rng_int(4);
            L = &m.levels[l];
            sc = (double)(1 << l) / 256;
            got = uvt_mipmap_sample(&m, tri, uvt_v2(u, v), footprint(sc, 0, 0, sc), &lod);
            CHECK_NEAR(lod, l, 0);
            d = fabs((double)((quad)got.r - ref_level_bilinear(L, wraps[w], wraps[w], (quad)u, (quad)v)));
            if (d > worst) worst = d;
        }
        uvt_mipmap_free(&m);
    }
    CHECK_NEAR(worst, 0, tol);
    printf("# levels 1-4 of a 256 x 256 pyramid, trilinear at integer lod vs binary128: worst %.3g (%.2f FLT_EPSILON)\n",
           worst, worst / FLT_EPSILON);
    /* nearest through the pyramid, v = 0 and u = 0 under repeat: the
     * bottom-left texel (stored row 255), like clamp and mirror */
    for (w = 0; w < 3; w++) {
        uvt_sampler near = sampler(UVT_FILTER_NEAREST, wraps[w], wraps[w]);
        CHECK_INT(uvt_mipmap_build(&m, &img, wraps[w], wraps[w]), UVT_OK);
        CHECK(uvt_mipmap_sample(&m, near, uvt_v2(0, 0), footprint(0, 0, 0, 0), NULL).r == img.data[255 * 256]);
        uvt_mipmap_free(&m);
    }
    uvt_image_free(&img);
}

/* A checker of 1-texel squares seen at 1/64: every texel of the level read
 * averages whole squares, so the lookup is the mean, 0.5. Also squares of 7
 * texels on a 1000 x 1000 texture (not a power of two, not aligned with any
 * level) seen at 1/50 (lod 5.64, a blend of two levels): the tent leaves a
 * residue of the pattern, stated here as 0.01 (measured: see the output). */
static void test_checker_minified(void)
{
    int pass, f, k;
    for (pass = 0; pass < 2; pass++) {
        uvt_image img;
        uvt_mipmap m;
        int N = pass ? 1000 : 1024, sq = pass ? 7 : 1;
        double worst = 0, tol = pass ? 0.01 : 1e-6, scale = pass ? 50 : 64;
        CHECK_INT(uvt_image_new(&img, N, N, 1), UVT_OK);
        fill_checker(&img, sq);
        CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT), UVT_OK);
        for (f = UVT_FILTER_TRILINEAR; f <= UVT_FILTER_EWA; f++)
            for (k = 0; k < 400; k++) {
                uvt_sampler s = sampler((uvt_filter)f, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
                double t = rng_unit() * 6.283185307179586;
                uvt_footprint fp = footprint(scale / N * cos(t), scale / N * sin(t), -scale / N * sin(t),
                                             scale / N * cos(t));
                uvt_vec2 uv = uvt_v2((uvt_real)rng_unit(), (uvt_real)rng_unit());
                uvt_color c = uvt_mipmap_sample(&m, s, uv, fp, NULL);
                if (fabs(c.r - 0.5) > worst) worst = fabs(c.r - 0.5);
            }
        printf("# checker of %d-texel squares on %d^2 at 1/%g: worst |lookup - 0.5| = %.3g (tolerance %.3g)\n",
               sq, N, scale, worst, tol);
        CHECK_NEAR(worst, 0, tol);
        /* and bilinear, the aliasing it replaces, is far off */
        {
            uvt_sampler b = sampler(UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT);
            double bw = 0;
            for (k = 0; k < 400; k++) {
                uvt_color c = uvt_mipmap_sample(&m, b, uvt_v2((uvt_real)rng_unit(), (uvt_real)rng_unit()),
                                                footprint(64.0 / N, 0, 0, 64.0 / N), NULL);
                if (fabs(c.r - 0.5) > bw) bw = fabs(c.r - 0.5);
            }
            CHECK(bw > 0.3);
        }
        uvt_mipmap_free(&m);
        uvt_image_free(&img);
    }
}

/* The same lookup through (u, v) and through pixels agrees: the footprint
 * conversion (dy = -dv H) and the level positions. */
static void test_uv_px_agree(void)
{
    uvt_image img;
    uvt_mipmap m;
    int k;
    double worst = 0;
    CHECK_INT(uvt_image_new(&img, 128, 64, 3), UVT_OK);
    fill_random(&img);
    CHECK_INT(uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_MIRROR), UVT_OK);
    for (k = 0; k < 2000; k++) {
        uvt_sampler s = sampler(k & 1 ? UVT_FILTER_EWA : UVT_FILTER_TRILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_MIRROR);
        double ax = (rng_unit() - 0.5) * 40, ay = (rng_unit() - 0.5) * 40, bx = (rng_unit() - 0.5) * 10,
               by = (rng_unit() - 0.5) * 10, x = rng_unit() * 128, y = rng_unit() * 64;
        float l1, l2;
        uvt_color a = uvt_mipmap_sample_px(&m, s, uvt_v2((uvt_real)x, (uvt_real)y), footprint(ax, ay, bx, by), &l1);
        uvt_color b = uvt_mipmap_sample(&m, s, uvt_v2((uvt_real)(x / 128), (uvt_real)(1 - y / 64)),
                                        footprint(ax / 128, -ay / 64, bx / 128, -by / 64), &l2);
        if (max_diff(a, b) > worst) worst = max_diff(a, b);
        if (fabs(l1 - l2) > 1e-5) worst = 1;
    }
    CHECK_NEAR(worst, 0, 1e-4);
    uvt_mipmap_free(&m);
    uvt_image_free(&img);
}

int main(void)
{
    test_names();
    test_image_sample_filtered_is_bilinear();
    test_level_sizes();
    test_memory();
    test_bad_build();
    test_constant_levels();
    test_levels_against_reference();
    test_border_wraps();
    test_mean();
    test_small_footprint_is_bilinear();
    test_constant_lookup();
    test_degenerate_footprints();
    test_level_choice();
    test_ewa_table();
    test_ewa_weights();
    test_level_rows();
    test_checker_minified();
    test_uv_px_agree();
    (void)rng_int;
    return check_done();
}
