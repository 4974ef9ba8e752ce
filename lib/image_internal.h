/* image_internal.h - the texel addressing of image.c, shared with mip.c so
 * that a MIP level is addressed by exactly the same code as a plain image
 * (CONVENTIONS 6; the definitions and worked numbers are in
 * include/uvtrace/image.h). Not installed. */
#ifndef UVT_IMAGE_INTERNAL_H
#define UVT_IMAGE_INTERNAL_H

#include <math.h>

#include "uvtrace/image.h"

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define uvt__fmod fmodf
#define uvt__trunc truncf
#else
#define uvt__fmod fmod
#define uvt__trunc trunc
#endif

static inline bool uvt__image_ok(const uvt_image *img)
{
    return img && img->data && img->width >= 1 && img->height >= 1 &&
           img->width <= UVT_IMAGE_MAX_DIM && img->height <= UVT_IMAGE_MAX_DIM &&
           img->channels >= 1 && img->channels <= 4;
}

/* One stored texel, expanded to RGBA (gray -> (g, g, g), no alpha -> 1). */
static inline uvt_color uvt__expand(const float *t, int channels)
{
    switch (channels) {
    case 1: return uvt_rgba(t[0], t[0], t[0], 1.0f);
    case 2: return uvt_rgba(t[0], t[0], t[0], t[1]);
    case 3: return uvt_rgba(t[0], t[1], t[2], 1.0f);
    default: return uvt_rgba(t[0], t[1], t[2], t[3]);
    }
}

/* ------------------------------------------------------------------------
 * Addressing. Each axis is handled alone: a coordinate is reduced by whole
 * wrap periods (exactly), scaled to texels, floored to an integer index,
 * and the index is wrapped last as an integer, which is what keeps every
 * read inside the image whatever the input.
 */

/* Non-finite -> 0 (the documented rule); inf - inf and NaN - NaN are NaN. */
static inline uvt_real uvt__finite_or_zero(uvt_real s) { return uvt_real_is_finite(s) ? s : 0; }

/* s minus a whole number of wrap periods, in pixels (period = N): fmod is
 * exact in IEEE arithmetic, so nothing is lost however far s is from the
 * origin. repeat: |result| < N; mirror: |result| < 2N (the mirror's true
 * period); clamp: s clamped to [-N, 2N], which changes no clamped index. */
static inline uvt_real uvt__reduce(uvt_real s, uvt_wrap wrap, uvt_real period)
{
    switch (wrap) {
    case UVT_WRAP_REPEAT: return uvt__fmod(s, period);
    case UVT_WRAP_MIRROR: return uvt__fmod(s, 2 * period);
    default:
        if (s < -period) return -period;
        if (s > 2 * period) return 2 * period;
        return s;
    }
}

/* The same in texture space, where the periods are 1 and 2 and a cheaper
 * exact reduction exists: s - trunc(s) is exact (for |s| >= 1, trunc(s)
 * lies in [s/2, s], so Sterbenz's lemma applies; below 1 it is 0), and so
 * is s - 2 trunc(s/2) by the same argument. Values already inside one
 * period (the usual case) are returned as they are. */
static inline uvt_real uvt__reduce_uv(uvt_real s, uvt_wrap wrap)
{
    switch (wrap) {
    case UVT_WRAP_REPEAT:
        if (s >= 0 && s < 1) return s;
        return s - uvt__trunc(s);
    case UVT_WRAP_MIRROR:
        if (s >= 0 && s < 2) return s;
        return s - 2 * uvt__trunc(s / 2);
    default:
        if (s < -1) return -1;
        if (s > 2) return 2;
        return s;
    }
}

/* The integer index k wrapped onto [0, n-1]. |k| is at most about 3n here,
 * so nothing overflows; the mod is made mathematical (C's -1 % 4 is -1).
 * Speed: for repeat, an index within one period of the image (the usual
 * case: -1 and n are the neighbours of the edge texels) is wrapped by one
 * compare and add, the same value as the mod without an integer division
 * (tens of cycles). */
static inline int uvt__wrap_index(int k, int n, uvt_wrap wrap)
{
    int m;
    switch (wrap) {
    case UVT_WRAP_REPEAT:
        if (k >= 0 && k < n) return k;
        if (k >= -n && k < 0) return k + n;
        if (k >= n && k < 2 * n) return k - n;
        m = k % n;
        return m < 0 ? m + n : m;
    case UVT_WRAP_MIRROR:
        /* Within one image of the edges: k itself, or its reflection
         * (k in [-n, -1] -> -1 - k; k in [n, 2n - 1] -> 2n - 1 - k). */
        if (k >= 0 && k < n) return k;
        if (k >= -n && k < 0) return -1 - k;
        if (k >= n && k < 2 * n) return 2 * n - 1 - k;
        m = k % (2 * n);
        if (m < 0) m += 2 * n;
        return m < n ? m : 2 * n - 1 - m;
    default:
        return k < 0 ? 0 : k >= n ? n - 1 : k;
    }
}

/* ------------------------------------------------------------------------
 * Texel coordinates (CONVENTIONS 6): the same rule on both axes. A reduced
 * texture coordinate s (u, or v) on an axis of n texels has the continuous
 * coordinate s n, counted from the left (u) or from the BOTTOM (v); texel k
 * of the axis covers [k, k + 1), closed at its low end on both axes. A row
 * counted from the bottom, r, is stored row n - 1 - r; the flip may be made
 * before or after wrapping (k -> n - 1 - k commutes with every wrap mode).
 * Everything here is computed exactly or in double, whatever uvt_real is:
 * in the float build s n is exact in double (24 + 17 bits), so a small v
 * keeps its low bits (the old y = (1 - v) H in float lost them).
 */

/* floor(x) as an integer for |x| < 2^31 (every caller's x is bounded by a
 * few image sizes, UVT_IMAGE_MAX_DIM at most): truncate, then step once
 * toward -inf when the truncation went the other way. The same integer as
 * floor(), but without SSE4.1's roundsd (not in the x86-64 baseline) GCC
 * expands that into about 17 instructions with branches. */
static inline int uvt__floor_int_d(double x)
{
    int i = (int)x;
    return (double)i > x ? i - 1 : i;
}

/* The nearest index floor(s n) of the exact product, unwrapped. In the
 * float build the double product is exact. In double, the rounded product p
 * can only cross an integer by landing on it (rounding is monotonic and the
 * integers up to 3n are representable), so floor(p) is wrong only when p is
 * an integer and the exact product is below it; fma(s, n, -p) is that
 * rounding error, exactly. Example: s = 1.0 / 3 (just below 1/3), n = 3:
 * p = 1.0, error -5.6e-17, so the index is 0, not 1. */
static inline int uvt__floor_product(uvt_real s, int n)
{
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    return uvt__floor_int_d((double)s * (double)n);
#else
    double p = s * (double)n;
    int i = uvt__floor_int_d(p);
    if (p == (double)i && fma(s, (double)n, -p) < 0) i--;
    return i;
#endif
}

/* The bilinear position on one axis: t = (continuous coordinate) - 0.5, in
 * double; i0 = floor(t) (unwrapped) and f = t - i0, snapped onto a texel
 * centre when within tau = 4 n UVT_REAL_EPSILON of it (image.h explains
 * why): f <= tau -> 0, f >= 1 - tau -> i0 + 1 with f = 0. */
typedef struct uvt__axis {
    int i0;
    double f;
} uvt__axis;

static inline uvt__axis uvt__axis_at(double t, int n)
{
    uvt__axis a;
    double tau = 4 * (double)n * (double)UVT_REAL_EPSILON;
    a.i0 = uvt__floor_int_d(t);
    a.f = t - (double)a.i0;
    if (a.f <= tau) {
        a.f = 0;
    } else if (a.f >= 1 - tau) {
        a.i0++;
        a.f = 0;
    }
    return a;
}

/* t = s n - 0.5 for a reduced texture coordinate: one rounding in double
 * in the float build (the product is exact), two in the double build. */
static inline double uvt__texel_t(uvt_real s, int n) { return (double)s * (double)n - 0.5; }

#endif
