/* mip.c - MIP pyramids and the filtered lookups on them: trilinear and EWA.
 * The definitions, the level choice and the worked numbers are in
 * include/uvtrace/mip.h. Texels are addressed by image_internal.h, the same
 * code as uvt_image_sample, so a level obeys CONVENTIONS 6 exactly. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "image_internal.h"
#include "ewa_table.h"
#include "internal.h"
#include "uvtrace/mip.h"

/* Inlining forced where it matters with GCC and Clang, which otherwise
 * keep one generic copy of the EWA row loop and its channel loop (40% more
 * instructions per texel, measured with callgrind). */
#if defined(__GNUC__)
#define EWA_INLINE static inline __attribute__((always_inline))
#else
#define EWA_INLINE static inline
#endif

/* ------------------------------------------------------------------------
 * The reduction filter, one axis at a time.
 *
 * Output texel i of an axis reduced from n to n' = max(1, floor(n / 2))
 * texels has its centre at c = (i + 0.5) s in input texels, s = n / n', and
 * takes the tent (triangle) of half-width s centred there, integrated over
 * each input texel [k, k + 1) (an area-sampled tent: the box of the input
 * texel convolved with the triangle). With the tent's integral
 *     G(d) = (1 + d)^2 / 2 for d in [-1, 0],  1 - (1 - d)^2 / 2 for d in [0, 1],
 * 0 below -1 and 1 above 1, texel k weighs G((k + 1 - c) / s) - G((k - c) / s).
 * The weights telescope to G(1) - G(-1) = 1. For n even, s = 2 and they are
 * 1/8, 3/8, 3/8, 1/8 on texels 2i - 1 .. 2i + 2, exact in binary; for n odd
 * s is not an integer and up to 8 texels (n = 3 -> 1) take part. Texels
 * outside [0, n - 1] are read through the wrap mode, like any lookup.
 */
#define MIP_MAX_TAPS 8

typedef struct mip_taps {
    int first;  /* unwrapped index of the first texel */
    int count;  /* 1 .. MIP_MAX_TAPS */
    int ref;    /* the tap with the largest weight */
    double w[MIP_MAX_TAPS];
} mip_taps;

static double tent_cdf(double d)
{
    if (d <= -1) return 0;
    if (d >= 1) return 1;
    return d < 0 ? 0.5 * (1 + d) * (1 + d) : 1 - 0.5 * (1 - d) * (1 - d);
}

static void axis_taps(mip_taps *t, int i, int n, int n2)
{
    double s = (double)n / (double)n2, c = ((double)i + 0.5) * s;
    int k0 = (int)floor(c - s), k1 = (int)ceil(c + s) - 1, k, best = 0;
    if (n == 1) { /* an axis of one texel stays as it is */
        t->first = 0;
        t->count = 1;
        t->ref = 0;
        t->w[0] = 1;
        return;
    }
    t->first = k0;
    t->count = k1 - k0 + 1;
    for (k = 0; k < t->count; k++) {
        t->w[k] = tent_cdf(((double)(k0 + k) + 1 - c) / s) - tent_cdf(((double)(k0 + k) - c) / s);
        if (t->w[k] > t->w[best]) best = k;
    }
    t->ref = best;
}

/* The weighted sum of v[0..count-1] (stride apart) in the difference form
 * v_ref + sum_k w_k (v_k - v_ref): a constant comes back exactly (every
 * difference is 0, whatever the weights' rounding), and an infinite
 * constant too (equal values are skipped, so inf - inf never appears). */
static double weighted(const mip_taps *t, const double *const *rows, size_t at)
{
    double ref = rows[t->ref][at], acc = 0;
    int k;
    for (k = 0; k < t->count; k++) {
        double v = rows[k][at];
        if (k != t->ref && v != ref) acc += t->w[k] * (v - ref);
    }
    return acc == 0 ? ref : ref + acc;
}

/* A cache of input rows reduced along x, in double: each output row needs
 * up to MIP_MAX_TAPS of them, and neighbouring output rows share some. */
typedef struct row_cache {
    double *buf[MIP_MAX_TAPS];
    int row[MIP_MAX_TAPS];
    long stamp[MIP_MAX_TAPS];
} row_cache;

static void reduce_row_x(const uvt_image *src, int y, const mip_taps *tx, int w2, uvt_wrap wrap_u,
                         double *out)
{
    int C = src->channels, i, k, c;
    for (i = 0; i < w2; i++) {
        const mip_taps *t = &tx[i];
        const float *p[MIP_MAX_TAPS];
        for (k = 0; k < t->count; k++)
            p[k] = uvt_image_texel(src, uvt__wrap_index(t->first + k, src->width, wrap_u), y);
        for (c = 0; c < C; c++) {
            double ref = (double)p[t->ref][c], acc = 0;
            for (k = 0; k < t->count; k++) {
                double v = (double)p[k][c];
                if (k != t->ref && v != ref) acc += t->w[k] * (v - ref);
            }
            out[(size_t)i * (size_t)C + (size_t)c] = acc == 0 ? ref : ref + acc;
        }
    }
}

static const double *cached_row(row_cache *rc, const uvt_image *src, int y, const mip_taps *tx, int w2,
                                uvt_wrap wrap_u, long now)
{
    int k, victim = 0;
    for (k = 0; k < MIP_MAX_TAPS; k++)
        if (rc->row[k] == y) {
            rc->stamp[k] = now;
            return rc->buf[k];
        }
    for (k = 1; k < MIP_MAX_TAPS; k++)
        if (rc->stamp[k] < rc->stamp[victim]) victim = k;
    reduce_row_x(src, y, tx, w2, wrap_u, rc->buf[victim]);
    rc->row[victim] = y;
    rc->stamp[victim] = now;
    return rc->buf[victim];
}

/* dst (w2 x h2, allocated) from src, separably: x then y. */
static uvt_status reduce_level(const uvt_image *src, uvt_image *dst, uvt_wrap wrap_u, uvt_wrap wrap_v)
{
    int w2 = dst->width, h2 = dst->height, C = src->channels, i, j, k;
    size_t rowlen = (size_t)w2 * (size_t)C, at;
    mip_taps *tx = (mip_taps *)malloc(sizeof(mip_taps) * (size_t)w2), ty;
    row_cache rc;
    uvt_status st = UVT_OK;
    memset(&rc, 0, sizeof rc);
    if (!tx) return UVT_ERR_NOMEM;
    for (k = 0; k < MIP_MAX_TAPS; k++) {
        rc.buf[k] = (double *)malloc(sizeof(double) * rowlen);
        rc.row[k] = -1;
        rc.stamp[k] = -1;
        if (!rc.buf[k]) st = UVT_ERR_NOMEM;
    }
    if (st == UVT_OK) {
        for (i = 0; i < w2; i++) axis_taps(&tx[i], i, src->width, w2);
        for (j = 0; j < h2; j++) {
            const double *rows[MIP_MAX_TAPS];
            float *out = uvt_image_texel(dst, 0, j);
            axis_taps(&ty, j, src->height, h2);
            for (k = 0; k < ty.count; k++)
                rows[k] = cached_row(&rc, src, uvt__wrap_index(ty.first + k, src->height, wrap_v), tx, w2,
                                     wrap_u, (long)j);
            for (at = 0; at < rowlen; at++) out[at] = (float)weighted(&ty, rows, at);
        }
    }
    for (k = 0; k < MIP_MAX_TAPS; k++) free(rc.buf[k]);
    free(tx);
    return st;
}

static int level_count(int w, int h)
{
    int n = 1;
    while (w > 1 || h > 1) {
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
        n++;
    }
    return n;
}

uvt_status uvt_mipmap_build(uvt_mipmap *out, const uvt_image *base, uvt_wrap wrap_u, uvt_wrap wrap_v)
{
    int n, l;
    uvt_status st;
    if (!out) return UVT_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!uvt__image_ok(base)) return UVT_ERR_ARG;
    n = level_count(base->width, base->height);
    out->levels = (uvt_image *)calloc((size_t)n, sizeof(uvt_image));
    if (!out->levels) return UVT_ERR_NOMEM;
    out->n_levels = n;
    out->wrap_u = wrap_u;
    out->wrap_v = wrap_v;
    st = uvt_image_new(&out->levels[0], base->width, base->height, base->channels);
    if (st == UVT_OK)
        memcpy(out->levels[0].data, base->data,
               sizeof(float) * (size_t)base->width * (size_t)base->height * (size_t)base->channels);
    for (l = 1; l < n && st == UVT_OK; l++) {
        const uvt_image *src = &out->levels[l - 1];
        int w2 = src->width > 1 ? src->width / 2 : 1, h2 = src->height > 1 ? src->height / 2 : 1;
        st = uvt_image_new(&out->levels[l], w2, h2, src->channels);
        if (st == UVT_OK) st = reduce_level(src, &out->levels[l], wrap_u, wrap_v);
    }
    if (st != UVT_OK) uvt_mipmap_free(out);
    return st;
}

void uvt_mipmap_free(uvt_mipmap *m)
{
    int l;
    if (!m) return;
    if (m->levels)
        for (l = 0; l < m->n_levels; l++) uvt_image_free(&m->levels[l]);
    free(m->levels);
    memset(m, 0, sizeof *m);
}

size_t uvt_mipmap_texels(const uvt_mipmap *m)
{
    size_t n = 0;
    int l;
    if (!m || !m->levels) return 0;
    for (l = 0; l < m->n_levels; l++) n += (size_t)m->levels[l].width * (size_t)m->levels[l].height;
    return n;
}

/* ------------------------------------------------------------------------
 * Lookups.
 */

static bool mip_ok(const uvt_mipmap *m)
{
    return m && m->levels && m->n_levels >= 1 && m->n_levels <= 64 && uvt__image_ok(&m->levels[0]);
}

static bool finite_d(double s) { return s - s == 0; }

/* Where a lookup is: either texture coordinates (u, v) or level-0 pixel
 * coordinates (x, y down), each reduced by whole wrap periods exactly, as
 * uvt_image_sample and uvt_image_sample_px do. */
typedef struct mip_at {
    bool px;
    uvt_vec2 p;    /* as the caller gave it */
    uvt_real r, s; /* reduced: (u, v), or (x, y) in level-0 pixels */
} mip_at;

static uvt_color level_bilinear(const uvt_mipmap *m, uvt_sampler s, const mip_at *at, int l)
{
    const uvt_image *img = &m->levels[l];
    s.filter = UVT_FILTER_BILINEAR;
    if (l == 0) return at->px ? uvt_image_sample_px(img, s, at->p) : uvt_image_sample(img, s, at->p);
    if (!at->px) return uvt_image_sample(img, s, at->p);
    return uvt_image_sample_px(img, s,
                               uvt_v2(at->r * (uvt_real)img->width / (uvt_real)m->levels[0].width,
                                      at->s * (uvt_real)img->height / (uvt_real)m->levels[0].height));
}

/* a + f (b - a), channel by channel, exact where a == b (see image.c). */
static float lerp_eq(float a, float b, float f) { return a == b ? a : a + f * (b - a); }

static uvt_color blend_levels(uvt_color a, uvt_color b, float f)
{
    return uvt_rgba(lerp_eq(a.r, b.r, f), lerp_eq(a.g, b.g, f), lerp_eq(a.b, b.b, f),
                    lerp_eq(a.a, b.a, f));
}

/* The EWA weight of a texel at squared elliptical radius r2 < 1: a Gaussian
 * exp(-alpha r2) shifted down to reach 0 on the ellipse (Heckbert 1989,
 * section 3.5.8; alpha = 2 as in pbrt-v4's MIPMap::EWA). It is read from a
 * table of EWA_TABLE + 1 values at r2 = k / EWA_TABLE, a static constant
 * (lib/ewa_table.h, written by lib/tables/gen_tables.c in binary128: no
 * run-time initialisation, so no POSIX threads), and interpolated
 * linearly: the interpolation error is at most h^2 / 8 max |w''| = alpha^2 / (8 EWA_TABLE^2) = 4.8e-7 (h =
 * 1 / 1024), and the lookup costs a few instructions instead of expf's
 * thirty, half of the EWA loop (callgrind). */
#define EWA_TABLE UVT__EWA_TABLE

EWA_INLINE float ewa_weight(float r2)
{
    float f = r2 * (float)EWA_TABLE, t;
    int k;
    if (!(f > 0)) return uvt__ewa_table[0]; /* r2 <= 0: rounding, the centre */
    k = (int)f;
    t = f - (float)k;
    return uvt__ewa_table[k] + t * (uvt__ewa_table[k + 1] - uvt__ewa_table[k]);
}

/* floor and ceil of a bounded double as int (see image_internal.h's
 * uvt__floor_int_d: floor() and ceil() are calls or long sequences without
 * SSE4.1). */
static inline int floor_i(double x)
{
    int i = (int)x;
    return (double)i > x ? i - 1 : i;
}

static inline int ceil_i(double x)
{
    int i = (int)x;
    return (double)i < x ? i + 1 : i;
}

/* The EWA accumulation over row jj of img, columns base + x0 .. base + x1
 * (unwrapped; dx = x - cxf with cxf the centre's offset from base), on C
 * channels: acc += w (t - ref), wsum += w. With a finite reference every
 * difference of a constant texture is exactly 0, so nothing is tested per
 * channel; a non-finite reference (an infinite texel: careful = true)
 * skips equal values instead, so inf - inf never appears. Inline, and
 * called with constant C and careful, so each case compiles to its own
 * loop (EWA_INLINE). */
EWA_INLINE void ewa_row(const uvt_image *img, uvt_wrap wrap_u, int jj, int base, int x0, int x1, float dy,
                        float cxf, float ia, float ib, float ic, const float *ref, float *acc, float *wsum, int C,
                        bool careful)
{
    int W = img->width, i;
    const float *row = uvt_image_texel(img, 0, jj);
    float yy = ic * dy * dy, by = ib * dy, ws = *wsum;
    float a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
    bool inside = base + x0 >= 0 && base + x1 < W; /* no column needs wrapping */
    for (i = x0; i <= x1; i++) {
        float dx = (float)i - cxf;
        float r2 = (ia * dx + by) * dx + yy;
        if (r2 < 1) {
            float w = ewa_weight(r2);
            int col = inside ? i + base : uvt__wrap_index(i + base, W, wrap_u);
            const float *t = row + (size_t)col * (size_t)C;
            /* one statement per channel (C is a constant here) */
            if (!careful || t[0] != ref[0]) a0 += w * (t[0] - ref[0]);
            if (C > 1 && (!careful || t[1] != ref[1])) a1 += w * (t[1] - ref[1]);
            if (C > 2 && (!careful || t[2] != ref[2])) a2 += w * (t[2] - ref[2]);
            if (C > 3 && (!careful || t[3] != ref[3])) a3 += w * (t[3] - ref[3]);
            ws += w;
        }
    }
    acc[0] = a0, acc[1] = a1, acc[2] = a2, acc[3] = a3;
    *wsum = ws;
}

/* One EWA sum on level l. (cx, cy) is the lookup's continuous texel position
 * on that level minus 0.5 (texel centres at integers, as for bilinear), and
 * the ellipse is p^T Q^-1 p <= 1 with Q = [qa qb; qb qc] in that level's
 * texels: the footprint's plus the unit circle of the reconstruction.
 * Row by row: the texels of row dy = j - cy inside the ellipse are the dx
 * with qc dx^2 - 2 qb dy dx + qa dy^2 - det Q < 0, the chord
 *     dx = (qb dy +- sqrt(det Q (qc - dy^2))) / qc,
 * so only texels inside the ellipse are visited (a thin diagonal ellipse
 * fills a small part of its bounding box). Rows span dy^2 < qc. */
static uvt_color ewa_level(const uvt_image *img, uvt_sampler s, double cx, double cy, double qa, double qb,
                           double qc)
{
    int W = img->width, H = img->height, C = img->channels, j, c, y0, y1;
    int ir = uvt__wrap_index(floor_i(cx + 0.5), W, s.wrap_u);
    int jr = uvt__wrap_index(floor_i(cy + 0.5), H, s.wrap_v);
    const float *ref = uvt_image_texel(img, ir, jr);
    double det = qa * qc - qb * qb, hy = sqrt(qc);
    float ia = (float)(qc / det), ib = (float)(-2 * qb / det), ic = (float)(qa / det);
    float acc[4] = { 0, 0, 0, 0 }, wsum = 0, v[4], cxf;
    bool ref_finite = true;
    double xbase = (double)floor_i(cx);
    for (c = 0; c < C; c++) ref_finite = ref_finite && ref[c] - ref[c] == 0;
    /* More than one period on an axis would add nothing new (mip.h). */
    if (hy > H) hy = H;
    y0 = ceil_i(cy - hy);
    y1 = floor_i(cy + hy);
    /* dx is formed in float relative to floor(cx), exactly representable */
    cxf = (float)(cx - xbase);
    for (j = y0; j <= y1; j++) {
        double dy = (double)j - cy, q = qc - dy * dy, mid, half;
        int x0, x1, jj;
        if (!(q > 0)) continue;
        mid = cx + qb * dy / qc;
        half = sqrt(det * q) / qc;
        if (half > W) half = W;
        x0 = ceil_i(mid - half);
        x1 = floor_i(mid + half);
        jj = uvt__wrap_index(j, H, s.wrap_v);
        /* columns relative to xbase, so (float)i - cxf is the true dx */
        x0 -= (int)xbase;
        x1 -= (int)xbase;
        if (!ref_finite)
            ewa_row(img, s.wrap_u, jj, (int)xbase, x0, x1, (float)dy, cxf, ia, ib, ic, ref, acc, &wsum, C, true);
        else if (C == 3)
            ewa_row(img, s.wrap_u, jj, (int)xbase, x0, x1, (float)dy, cxf, ia, ib, ic, ref, acc, &wsum, 3, false);
        else if (C == 4)
            ewa_row(img, s.wrap_u, jj, (int)xbase, x0, x1, (float)dy, cxf, ia, ib, ic, ref, acc, &wsum, 4, false);
        else if (C == 1)
            ewa_row(img, s.wrap_u, jj, (int)xbase, x0, x1, (float)dy, cxf, ia, ib, ic, ref, acc, &wsum, 1, false);
        else
            ewa_row(img, s.wrap_u, jj, (int)xbase, x0, x1, (float)dy, cxf, ia, ib, ic, ref, acc, &wsum, 2, false);
    }
    for (c = 0; c < C; c++) v[c] = acc[c] == 0 ? ref[c] : ref[c] + acc[c] / wsum;
    return uvt__expand(v, C);
}

static float anisotropy_of(uvt_sampler s)
{
    float k = s.max_anisotropy;
    if (!(k > 0)) return (float)UVT_DEFAULT_ANISOTROPY;
    if (k < 1) return 1;
    if (k > (float)UVT_MAX_ANISOTROPY) return (float)UVT_MAX_ANISOTROPY;
    return k;
}

/* The continuous lookup position on level l, minus 0.5, in that level's
 * texels. */
static void level_pos(const uvt_mipmap *m, const mip_at *at, int l, double *cx, double *cy)
{
    double W = m->levels[l].width, H = m->levels[l].height;
    if (at->px) {
        *cx = (double)at->r * (W / m->levels[0].width) - 0.5;
        *cy = (double)at->s * (H / m->levels[0].height) - 0.5;
    } else {
        /* in stored rows (y down): y = H - v H, v H counted from the bottom
         * (CONVENTIONS 6); the EWA sum is continuous, so a row boundary
         * needs no rule here, and v H is exact in double in the float build */
        *cx = (double)at->r * W - 0.5;
        *cy = (H - (double)at->s * H) - 0.5;
    }
}

/* The filtered lookup, with the footprint (ax, ay), (bx, by) in level-0
 * texels per pixel, y down. */
static uvt_color mip_filtered(const uvt_mipmap *m, uvt_sampler s, const mip_at *at, double ax, double ay,
                              double bx, double by, float *lod_out)
{
    int top = m->n_levels - 1, l;
    double lod;
    uvt_color c0, c1;
    if (!finite_d(ax) || !finite_d(ay) || !finite_d(bx) || !finite_d(by)) {
        /* A finite footprint that overflowed on the way to texels: larger
         * than any level, so the top one (its mean colour). */
        *lod_out = (float)top;
        return level_bilinear(m, s, at, top);
    }
    if (s.filter == UVT_FILTER_TRILINEAR) {
        double la = ax * ax + ay * ay, lb = bx * bx + by * by, L2 = la > lb ? la : lb;
        if (!(L2 > 1)) {
            *lod_out = 0;
            return level_bilinear(m, s, at, 0);
        }
        lod = 0.5 * log2(L2); /* inf for an overflowed L2: the top level */
        if (!(lod < top)) {
            *lod_out = (float)top;
            return level_bilinear(m, s, at, top);
        }
        l = (int)lod;
        *lod_out = (float)lod;
        c0 = level_bilinear(m, s, at, l);
        if (lod == l) return c0;
        c1 = level_bilinear(m, s, at, l + 1);
        return blend_levels(c0, c1, (float)(lod - l));
    } else {
        /* M = J J^T, J = [a b]: the footprint ellipse {J w : |w| <= 1}. */
        double ma = ax * ax + bx * bx, mb = ax * ay + bx * by, mc = ay * ay + by * by;
        double half = 0.5 * (ma + mc), dh = 0.5 * (ma - mc), detj = ax * by - ay * bx;
        double lmax = half + sqrt(dh * dh + mb * mb), lmin, k = anisotropy_of(s), minor;
        double sx, sy, cx, cy;
        if (!finite_d(ma) || !finite_d(mc) || !finite_d(lmax) || !finite_d(detj * detj)) {
            *lod_out = (float)top;
            return level_bilinear(m, s, at, top);
        }
        if (!(lmax > 1)) {
            *lod_out = 0;
            return level_bilinear(m, s, at, 0);
        }
        lmin = detj * detj / lmax; /* det M / lmax, without a c - b^2 cancelling */
        if (lmax > k * k * lmin) {
            /* Widen the minor axis to lmax / k^2: M += (lmin' - lmin) P, P
             * the projection onto the minor axis, (lmax I - M) / (lmax - lmin). */
            double lnew = lmax / (k * k), g = (lnew - lmin) / (lmax - lmin);
            ma += g * (lmax - ma);
            mb += g * (-mb);
            mc += g * (lmax - mc);
            lmin = lnew;
        }
        minor = sqrt(lmin);
        lod = minor > 1 ? log2(minor) : 0;
        if (!(lod < top)) {
            *lod_out = (float)top;
            return level_bilinear(m, s, at, top);
        }
        *lod_out = (float)lod;
        l = (int)lod;
        sx = (double)m->levels[l].width / m->levels[0].width;
        sy = (double)m->levels[l].height / m->levels[0].height;
        level_pos(m, at, l, &cx, &cy);
        /* Q = S M S + I. det Q = det(S M S) + tr(S M S) + 1 >= 1 + tr, so
         * ewa_level's q_a q_c - q_b^2 (in double) loses at most about
         * epsilon q_a q_c <= epsilon tr^2, under 1e-11 of det Q: on the
         * level read the axes are at most 2 k + 1 texels, tr < 2 (2 k + 1)^2. */
        c0 = ewa_level(&m->levels[l], s, cx, cy, ma * sx * sx + 1, mb * sx * sy, mc * sy * sy + 1);
        if (lod == l) return c0;
        sx = (double)m->levels[l + 1].width / m->levels[0].width;
        sy = (double)m->levels[l + 1].height / m->levels[0].height;
        level_pos(m, at, l + 1, &cx, &cy);
        c1 = ewa_level(&m->levels[l + 1], s, cx, cy, ma * sx * sx + 1, mb * sx * sy, mc * sy * sy + 1);
        return blend_levels(c0, c1, (float)(lod - l));
    }
}

static bool filtered(uvt_filter f) { return f == UVT_FILTER_TRILINEAR || f == UVT_FILTER_EWA; }

uvt_color uvt_mipmap_sample(const uvt_mipmap *m, uvt_sampler sampler, uvt_vec2 uv, uvt_footprint fp,
                            float *lod)
{
    float lod_dummy;
    double W, H, ax, ay, bx, by;
    mip_at at;
    if (!lod) lod = &lod_dummy;
    *lod = 0;
    if (!mip_ok(m)) return UVT_COLOR_MISSING;
    if (!filtered(sampler.filter)) return uvt_image_sample(&m->levels[0], sampler, uv);
    W = m->levels[0].width;
    H = m->levels[0].height;
    /* Texels per pixel in stored rows, which run down while v runs up:
     * dy = -dv H. */
    ax = (double)fp.duv_dx.x * W;
    ay = -(double)fp.duv_dx.y * H;
    bx = (double)fp.duv_dy.x * W;
    by = -(double)fp.duv_dy.y * H;
    if (!(finite_d((double)fp.duv_dx.x) && finite_d((double)fp.duv_dx.y) && finite_d((double)fp.duv_dy.x) &&
          finite_d((double)fp.duv_dy.y))) {
        sampler.filter = UVT_FILTER_BILINEAR;
        return uvt_image_sample(&m->levels[0], sampler, uv);
    }
    at.px = false;
    at.p = uv;
    at.r = uvt__reduce_uv(uvt__finite_or_zero(uv.x), sampler.wrap_u);
    at.s = uvt__reduce_uv(uvt__finite_or_zero(uv.y), sampler.wrap_v);
    return mip_filtered(m, sampler, &at, ax, ay, bx, by, lod);
}

uvt_color uvt_mipmap_sample_px(const uvt_mipmap *m, uvt_sampler sampler, uvt_vec2 xy, uvt_footprint fp,
                               float *lod)
{
    float lod_dummy;
    mip_at at;
    if (!lod) lod = &lod_dummy;
    *lod = 0;
    if (!mip_ok(m)) return UVT_COLOR_MISSING;
    if (!filtered(sampler.filter)) return uvt_image_sample_px(&m->levels[0], sampler, xy);
    if (!(finite_d((double)fp.duv_dx.x) && finite_d((double)fp.duv_dx.y) && finite_d((double)fp.duv_dy.x) &&
          finite_d((double)fp.duv_dy.y))) {
        sampler.filter = UVT_FILTER_BILINEAR;
        return uvt_image_sample_px(&m->levels[0], sampler, xy);
    }
    at.px = true;
    at.p = xy;
    at.r = uvt__reduce(uvt__finite_or_zero(xy.x), sampler.wrap_u, (uvt_real)m->levels[0].width);
    at.s = uvt__reduce(uvt__finite_or_zero(xy.y), sampler.wrap_v, (uvt_real)m->levels[0].height);
    return mip_filtered(m, sampler, &at, (double)fp.duv_dx.x, (double)fp.duv_dx.y, (double)fp.duv_dy.x,
                        (double)fp.duv_dy.y, lod);
}
