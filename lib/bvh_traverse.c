/* bvh_traverse.c - the queries on the bounding volume hierarchy: closest
 * hit and occlusion (see bvh.h for the layout; bvh_build.c and bvh.c build
 * it).
 *
 * Exactness. The BVH must return the same first hit as a brute-force loop
 * over all faces, bit for bit. Three things make that true:
 *   1. Every face is tested with the caller's own (tmin, tmax), never with a
 *      tmax shrunk to the best hit so far, so a face's reported t does not
 *      depend on the traversal order.
 *   2. The winner is the minimum of (t, global index) in lexicographic order,
 *      a total order, so the order in which faces are met does not matter.
 *   3. A box is skipped only when no face inside it can report a t that
 *      could win. The slab test errs toward entering: it treats a NaN slab
 *      bound (0 * inf, a ray in a slab's plane) as no bound (Williams, Barrus,
 *      Morley, Shirley, "An Efficient and Robust Ray-Box Intersection
 *      Algorithm", JGT 2005, with the sign taken from 1/d); it runs in
 *      float in both builds, with the origin rounded toward the side that
 *      shortens the entry and lengthens the exit distance (double build),
 *      and enters a box when its entry is at most its exit plus a per-ray
 *      margin E = 12 u (G + |tmin| + slack) + FLT_MIN, G = (|o|_max + scale) / |d|_max
 *      the farthest any box point can be, which exceeds the three roundings
 *      in (b - o) * (1/d) at both ends (pbrt-v4, Bounds3::IntersectP, bounds
 *      them by gamma_3; box4 gives the argument); and it widens the
 *      interval by an absolute
 *      slack of 1024 UVT_REAL_EPSILON (|o|_max + scale) / |d|_max for the
 *      faces' own rounding error in t. For the watertight triangle test
 *      t = sum e_i z_i / sum e_i is a convex combination of the vertices'
 *      sheared distances along the dominant axis kz of d, so its error is a
 *      few ulps of (|o| + |p|) / |d_kz|, and |d_kz| = |d|_max; the factor 1024
 *      also leaves room for the bilinear-patch test.
 *   The boxes themselves are stored as floats rounded outward, so they
 *   contain every vertex exactly. A watertight triangle hit lies inside its
 *   triangle exactly; the bilinear-patch test's root checks round, so it
 *   refuses by itself a root whose ray this box test would not let reach
 *   the quad (uvt__bl_box_admits below). Where the test's products can underflow
 *   (a uniformly tiny scene, ray_prepare) the relative bound does not hold
 *   and the slack becomes infinite: boxes are then skipped only when the
 *   ray's line misses them. (A scene mixing sizes 1 and 1e-15 near the
 *   origin is not covered by that check.)
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "internal.h"
#include "uvtrace/quad.h"
#include "uvtrace/triangle.h"
#include "bvh_simd.h"
#include "watertight.h"

/* This file is compiled once per SIMD path, and the two queries are named
 * after it: uvt__bvh_intersect_sse2 (or _portable) from this file itself,
 * uvt__bvh_intersect_avx2 from bvh_traverse_avx2.c, which defines
 * UVT__TRAVERSE_NAME and includes this file in a translation unit built
 * with -mavx2. bvh_dispatch.c defines the unsuffixed uvt__bvh_intersect
 * and uvt__bvh_occluded that query.c calls. Everything else here must
 * stay static, so the copies do not clash at link time. */
#ifndef UVT__TRAVERSE_NAME
#define UVT__TRAVERSE_BASELINE 1 /* this copy also defines uvt__bl_box_admits */
#if UVT__BVH_SSE
#define UVT__TRAVERSE_NAME(f) f##_sse2
#else
#define UVT__TRAVERSE_NAME(f) f##_portable
#endif
#endif

/* ---- traversal ---------------------------------------------------------- */

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define UVT__REAL_MIN_NORMAL FLT_MIN
#define UVT__BOX_FLOAT_RAY 0 /* the ray is float already */
#else
#define UVT__REAL_MIN_NORMAL DBL_MIN
#define UVT__BOX_FLOAT_RAY 1
#endif

/* The box test's margin (box4): 6 FLT_EPSILON = 12 u of the ray's distance
 * bound X, plus FLT_MIN for distances in float's subnormal range. */
#define UVT__BOX_REL (6 * FLT_EPSILON)

#if UVT__BVH_SSE
/* A ray constant broadcast to the lanes of a box test: four, or eight in
 * the 8-wide copy (bvh_traverse_avx2.c defines UVT__TRAVERSE_WIDE8 and
 * tests eight boxes at once). */
#ifdef UVT__TRAVERSE_WIDE8
typedef __m256 box_row;
#else
typedef __m128 box_row;
#endif
#endif

/* What a query computes once per ray, not once per box or face. */
typedef struct ray_pre {
#if UVT__BVH_SSE
    /* on, inv (and of in the double build) broadcast to the lanes. */
    box_row on4[3], inv4[3];
#if UVT__BOX_FLOAT_RAY
    box_row of4[3];
#endif
#endif
    /* The box test's ray, in float: on[k] the origin used against the near
     * planes, of[k] against the far ones (the same in the float build),
     * inv[k] = 1 / d_k (see box4). */
    float on[3], of[3], inv[3];
    /* nr[k], fr[k]: the byte offsets in a node of the rows of b[][] holding
     * the near and the far slab planes of axis k (row k for the low planes,
     * 3 + k for the high ones; the high one is near when inv[k] < 0), so no
     * per-box select is needed (pbrt's dirIsNeg, Pharr, Jakob, Humphreys,
     * 4th ed., section 6.1.2) and no index is scaled per box. */
    size_t nr[3], fr[3];
    float margin; /* the box test's E (box4) */
    uvt_real slack;
    /* The triangle tests' per-ray half is set up at the first leaf (many
     * rays end before one): wt_ready, and what it is made from. */
    bool wt_ready;
    uvt_ray ray;
    uvt_real tmin, tmax;
#if UVT__BOX_FLOAT_RAY
    /* False when the ray does not fit the float test's range (box4_real). */
    bool fast;
    uvt_real o[3], invr[3];
#endif
    uvt__wt_ray4 wt; /* the triangle tests' per-ray half (watertight.h, bvh_simd.h) */
} ray_pre;

/* The float next to f toward -inf (dir < 0) or +inf (dir > 0), for a
 * finite or infinite f that is not NaN (nextafterf without the call: the
 * bit pattern of a float is monotone in its magnitude). */
static inline float float_step(float f, int dir)
{
    uint32_t bits;
    if (f == 0) return dir > 0 ? 0x1p-149f : -0x1p-149f;
    if (f == (dir > 0 ? INFINITY : -INFINITY)) return f;
    memcpy(&bits, &f, sizeof bits);
    bits = (f > 0) == (dir > 0) ? bits + 1 : bits - 1;
    memcpy(&f, &bits, sizeof f);
    return f;
}

/* x rounded to float toward -inf (down) or +inf (up); in the float
 * build x is a float and comes back unchanged. */
static inline float float_down(double x)
{
    float f = (float)x;
    return (double)f > x ? float_step(f, -1) : f;
}

static inline float float_up(double x)
{
    float f = (float)x;
    return (double)f < x ? float_step(f, 1) : f;
}

#if UVT__BVH_SSE
/* Lanes 0, 1, 2 of v, each broadcast to the lanes of a box_row. */
static inline void broadcast3(__m128 v, box_row out[3])
{
#ifdef UVT__TRAVERSE_WIDE8
    out[0] = _mm256_broadcastss_ps(v);
    out[1] = _mm256_broadcastss_ps(_mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 1, 1, 1)));
    out[2] = _mm256_broadcastss_ps(_mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 2, 2, 2)));
#else
    out[0] = _mm_shuffle_ps(v, v, _MM_SHUFFLE(0, 0, 0, 0));
    out[1] = _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 1, 1, 1));
    out[2] = _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 2, 2, 2));
#endif
}

/* The byte offsets of the rows of the near and the far planes (ray_pre.nr,
 * fr: row r at r * 16 bytes) for each sign pattern of 1 / d, bit k set
 * when inv_k < 0; copied whole, so the set-up does no per-axis work for
 * them (the loop that scaled row numbers cost 30 instructions a ray). */
#define UVT__ROW(r) ((r) * sizeof(float[4]))
#define UVT__ROWS(a, b, c, d, e, f) {UVT__ROW(a), UVT__ROW(b), UVT__ROW(c), UVT__ROW(d), UVT__ROW(e), UVT__ROW(f)}
static const size_t near_far_rows[8][6] = {
    UVT__ROWS(0, 1, 2, 3, 4, 5), UVT__ROWS(3, 1, 2, 0, 4, 5), UVT__ROWS(0, 4, 2, 3, 1, 5),
    UVT__ROWS(3, 4, 2, 0, 1, 5), UVT__ROWS(0, 1, 5, 3, 4, 2), UVT__ROWS(3, 1, 5, 0, 4, 2),
    UVT__ROWS(0, 4, 5, 3, 1, 2), UVT__ROWS(3, 4, 5, 0, 1, 2)};
#undef UVT__ROWS
#undef UVT__ROW
#endif

/* The per-ray set-up for a scene of the given scale (the largest
 * coordinate of any vertex); tiny_rule: the underflow rule below, which
 * uvt__bl_box_admits leaves out. The caller (query.c) has checked that
 * the ray is finite with a non-zero direction. Out of line (GCC's choice
 * now that uvt__bl_box_admits calls it too); forcing it inline measured
 * worse: float shadow rays 601 -> 630 instructions on Spot, 1468 -> 1556
 * on the generated mesh (callgrind). */
static bool ray_prepare(uvt_real scale, bool tiny_rule, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                        ray_pre *pre)
{
    uvt_real omax, dmax, g, o[3], d[3];
    pre->wt_ready = false;
    pre->ray = ray;
    pre->tmin = tmin;
    pre->tmax = tmax;
    o[0] = ray.origin.x, o[1] = ray.origin.y, o[2] = ray.origin.z;
    d[0] = ray.dir.x, d[1] = ray.dir.y, d[2] = ray.dir.z;
#if UVT__BOX_FLOAT_RAY && !UVT__BVH_SSE
    /* The float test's range (box4): |o_k|, the scene's scale and |d_k| (a
     * non-zero one) within [2^-60, 2^60]. */
    {
        const double a0 = uvt_abs(d[0]), a1 = uvt_abs(d[1]), a2 = uvt_abs(d[2]);
        const double om = uvt_abs(o[0]) > uvt_abs(o[1]) ? uvt_abs(o[0]) : uvt_abs(o[1]);
        const double dm = a0 > a1 ? a0 : a1;
        /* Bitwise & and |: one branch, not nine. */
        pre->fast = ((scale <= 0x1p60) & (om <= 0x1p60) & (uvt_abs(o[2]) <= 0x1p60) & (dm <= 0x1p60) &
                     (a2 <= 0x1p60) & ((a0 >= 0x1p-60) | (a0 == 0)) & ((a1 >= 0x1p-60) | (a1 == 0)) &
                     ((a2 >= 0x1p-60) | (a2 == 0))) != 0;
    }
#endif
#if UVT__BVH_SSE && !UVT__BOX_FLOAT_RAY
    {
        /* The portable loop below in four lanes (the float build with SSE, where
         * only the broadcast rows and the offsets are read): divps rounds
         * each 1 / d_k as divss does, and the sign of each inv lane picks
         * the rows. */
        const __m128 o4 = _mm_setr_ps(o[0], o[1], o[2], 0), one = _mm_set1_ps(1);
        const __m128 i4 = _mm_div_ps(one, _mm_setr_ps(d[0], d[1], d[2], 1));
        const unsigned neg = (unsigned)_mm_movemask_ps(_mm_cmplt_ps(i4, _mm_setzero_ps()));
        broadcast3(o4, pre->on4);
        broadcast3(i4, pre->inv4);
        memcpy(pre->nr, near_far_rows[neg], sizeof pre->nr);
        memcpy(pre->fr, near_far_rows[neg] + 3, sizeof pre->fr);
    }
#elif UVT__BVH_SSE
    {
        /* The portable loop below with SSE2 in the double build: x and y in one
         * register, z in another. divpd rounds each 1 / d_k as divsd does
         * and cvtpd2ps rounds to nearest as the cast does (a lane beyond
         * float's range becomes inf, where the cast would be undefined;
         * such values are read only by a ray that is not fast, and then
         * not at all). The sign bit of each float inv, kept when it
         * underflows to -0, is the sign of the double inv and picks the
         * rows (movmskps) and the origins (a mask made from it). */
#if defined(__AVX__)
        /* The same lanes in one 256-bit register (the AVX2 copy): x, y, z
         * and a fourth lane (o 0, d 0, so 1 / d = inf there) that only
         * fills it; vdivpd, vcvtpd2ps and the rest round lane by lane as
         * the two-register form below does. The registers are loaded from
         * memory: built with _mm256_setr_pd, GCC moves lanes with a
         * register form of vmovq that valgrind 3.19 cannot decode. */
        const __m256d o4 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(o)), _mm_load_sd(o + 2), 1);
        const __m256d d4 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(d)), _mm_load_sd(d + 2), 1);
        const __m256d sign = _mm256_set1_pd(-0.0), id = _mm256_div_pd(_mm256_set1_pd(1), d4);
        const __m256d w = _mm256_add_pd(_mm256_mul_pd(_mm256_andnot_pd(sign, o4), _mm256_set1_pd(0x1p-23)),
                                        _mm256_set1_pd(0x1p-149));
        const __m128 up = _mm256_cvtpd_ps(_mm256_add_pd(o4, w)), down = _mm256_cvtpd_ps(_mm256_sub_pd(o4, w));
        const __m128 i4 = _mm256_cvtpd_ps(id);
        /* The float test's range (box4); the fourth lane (d = o = 0)
         * passes it. */
        const __m256d ad = _mm256_andnot_pd(sign, d4);
        const __m256d out = _mm256_or_pd(
            _mm256_cmp_pd(_mm256_max_pd(ad, _mm256_andnot_pd(sign, o4)), _mm256_set1_pd(0x1p60), _CMP_GT_OQ),
            _mm256_and_pd(_mm256_cmp_pd(ad, _mm256_set1_pd(0x1p-60), _CMP_LT_OQ),
                          _mm256_cmp_pd(ad, _mm256_setzero_pd(), _CMP_GT_OQ)));
        pre->fast = scale <= 0x1p60 && !_mm256_movemask_pd(out);
        _mm_storeu_pd(pre->invr, _mm256_castpd256_pd128(id));
        _mm_store_sd(pre->invr + 2, _mm256_extractf128_pd(id, 1));
#else
        const __m128d oxy = _mm_setr_pd(o[0], o[1]), oz = _mm_set_sd(o[2]), one = _mm_set1_pd(1);
        const __m128d ixy = _mm_div_pd(one, _mm_setr_pd(d[0], d[1])), iz = _mm_div_sd(one, _mm_set_sd(d[2]));
        const __m128d sign = _mm_set1_pd(-0.0), k23 = _mm_set1_pd(0x1p-23), sub = _mm_set1_pd(0x1p-149);
        const __m128d wxy = _mm_add_pd(_mm_mul_pd(_mm_andnot_pd(sign, oxy), k23), sub);
        const __m128d wz = _mm_add_pd(_mm_mul_pd(_mm_andnot_pd(sign, oz), k23), sub);
        const __m128 up = _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(oxy, wxy)), _mm_cvtpd_ps(_mm_add_pd(oz, wz)));
        const __m128 down = _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(oxy, wxy)), _mm_cvtpd_ps(_mm_sub_pd(oz, wz)));
        const __m128 i4 = _mm_movelh_ps(_mm_cvtpd_ps(ixy), _mm_cvtpd_ps(iz));
        /* The float test's range (box4): |o_k|, the scene's scale and |d_k|
         * (a non-zero one) within [2^-60, 2^60]. */
        const __m128d big = _mm_set1_pd(0x1p60), small = _mm_set1_pd(0x1p-60), zero = _mm_setzero_pd();
        const __m128d axy = _mm_andnot_pd(sign, _mm_setr_pd(d[0], d[1])), az = _mm_andnot_pd(sign, _mm_set_sd(d[2]));
        const __m128d outxy = _mm_or_pd(_mm_cmpgt_pd(_mm_max_pd(axy, _mm_andnot_pd(sign, oxy)), big),
                                        _mm_and_pd(_mm_cmplt_pd(axy, small), _mm_cmpgt_pd(axy, zero)));
        const __m128d outz = _mm_or_pd(_mm_cmpgt_sd(_mm_max_sd(az, _mm_andnot_pd(sign, oz)), big),
                                       _mm_and_pd(_mm_cmplt_sd(az, small), _mm_cmpgt_sd(az, zero)));
        pre->fast = scale <= 0x1p60 && !(_mm_movemask_pd(outxy) | (_mm_movemask_pd(outz) & 1));
        _mm_storeu_pd(pre->invr, ixy);
        _mm_store_sd(pre->invr + 2, iz);
#endif
        {
            /* Either form: the origins per plane and the rows from the
             * signs of the float inv. */
            const __m128 negm = _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(i4), 31));
            const __m128 on = _mm_or_ps(_mm_and_ps(negm, down), _mm_andnot_ps(negm, up));
            const __m128 of = _mm_or_ps(_mm_and_ps(negm, up), _mm_andnot_ps(negm, down));
            const unsigned neg = (unsigned)_mm_movemask_ps(i4) & 7u;
            broadcast3(on, pre->on4);
            broadcast3(of, pre->of4);
            broadcast3(i4, pre->inv4);
            memcpy(pre->nr, near_far_rows[neg], sizeof pre->nr);
            memcpy(pre->fr, near_far_rows[neg] + 3, sizeof pre->fr);
            memcpy(pre->o, o, sizeof pre->o);
        }
    }
#else
    {
        const size_t row = sizeof(float[4]); /* a row of uvt__bvh4_node.b */
        uvt_real inv[3];
        int k;
        for (k = 0; k < 3; k++) {
            /* A zero component gives +-inf; the sign of inv (not of d, which
             * may be -0) picks the near slab plane. */
            inv[k] = 1 / d[k];
            pre->nr[k] = (size_t)(inv[k] < 0 ? 3 + k : k) * row;
            pre->fr[k] = (size_t)(inv[k] < 0 ? k : 3 + k) * row;
#if UVT__BOX_FLOAT_RAY
            pre->o[k] = o[k];
            pre->invr[k] = inv[k];
            if (pre->fast) {
                /* Against a near plane the origin moves along d (up for
                 * d > 0), against a far plane against d: see box4. A float at
                 * or above o: o + w rounded to nearest, w = |o| 2^-23 + 2^-149
                 * (two float ulps of o, or the smallest subnormal), exceeds
                 * o by more than the rounding to float can take back; likewise
                 * o - w rounds to a float at or below o. No branch, unlike
                 * rounding to nearest and stepping (float_up). */
                const uvt_real w = uvt_abs(o[k]) * 0x1p-23 + 0x1p-149;
                const float up = (float)(o[k] + w), down = (float)(o[k] - w);
                pre->on[k] = inv[k] < 0 ? down : up;
                pre->of[k] = inv[k] < 0 ? up : down;
                pre->inv[k] = (float)inv[k];
            } else {
                pre->on[k] = pre->of[k] = pre->inv[k] = 0; /* box4_real reads o and invr */
            }
#else
            pre->on[k] = pre->of[k] = o[k];
            pre->inv[k] = inv[k];
#endif
        }
    }
#endif
    omax = uvt_abs(o[0]);
    if (uvt_abs(o[1]) > omax) omax = uvt_abs(o[1]);
    if (uvt_abs(o[2]) > omax) omax = uvt_abs(o[2]);
    dmax = uvt_abs(d[0]);
    if (uvt_abs(d[1]) > dmax) dmax = uvt_abs(d[1]);
    if (uvt_abs(d[2]) > dmax) dmax = uvt_abs(d[2]);
    if (dmax == 0) return false; /* the watertight test's kz component */
    /* G: no point of a box is farther than G along the ray (box4). */
    g = (omax + scale) / dmax;
    pre->slack = 1024 * UVT_REAL_EPSILON * g;
    if (!(pre->slack < UVT_REAL_MAX)) pre->slack = UVT_REAL_MAX;
    /* Underflow. The bound above is relative: it fails where the
     * watertight test's products underflow (edge values ~ s^2, T ~ s^3 / |d|
     * for coordinates of size s; a mesh of size 1e-15 in float makes T
     * subnormal and rounds t to 0 where it is 1e-16). Within 2^10 / eps of
     * the smallest normal number the distances prune nothing: every box the
     * ray's line meets is searched, which is still exact. */
    {
        uvt_real sc = omax + scale, tiny = UVT__REAL_MIN_NORMAL * (1024 / UVT_REAL_EPSILON);
        if (tiny_rule && (!(sc * sc > tiny) || !(sc * sc * (sc / dmax) > tiny))) pre->slack = UVT_REAL_MAX;
    }
    {
        /* E = 12 u X + FLT_MIN with X = G + |tmin| + slack, at least
         * G + |t0| for t0 = tmin - slack (box4), and made of terms that each
         * grow with the scale, so a smaller scale never gives a larger E
         * (uvt__bl_box_admits relies on it). x carries at most three
         * roundings (x >= X (1 - 3 u)), the product and the rounding to
         * float two more: E >= 12 u X (1 - 5 u), more than the 7 u X box4
         * needs. An X beyond float's range gives E = inf: every box the
         * ray's line meets is entered. */
        uvt_real x = g + uvt_abs(tmin) + pre->slack;
        pre->margin = x < (uvt_real)FLT_MAX ? (float)((uvt_real)UVT__BOX_REL * x) + FLT_MIN : INFINITY;
    }
    return true;
}

/* The triangle tests' per-ray half (watertight.h, bvh_simd.h), made at the
 * first leaf a query reaches. The direction is not zero (ray_prepare), so
 * uvt__wt_prepare succeeds. */
static inline void tri_prepare(ray_pre *pre)
{
    if (pre->wt_ready) return;
    (void)uvt__wt_prepare(pre->ray, &pre->wt.wt);
    uvt__wt_ray4_set(&pre->wt, pre->tmin, pre->tmax);
    pre->wt_ready = true;
}

/* Conservative slab test of a node's four child boxes against [t0, t1],
 * in float in both builds: bit j of the result is set when child j is
 * entered, and tn[j] is then its entry distance. Per child:
 *     n_k = (near plane_k - on_k) * inv_k,  f_k = (far plane_k - of_k) * inv_k,
 *     tn = max(max(n_x, n_y), max(n_z, t0)),
 *     tf = min(min(f_x, f_y), min(f_z, t1)),
 *     entered  <=>  tn <= tf + E,
 * with max(a, b) = `a > b ? a : b` and min(a, b) = `a < b ? a : b`, which
 * give b when a is NaN (0 * inf: a ray in a slab's plane), so a NaN slab
 * gives no bound (and may drop its partner's: a smaller tn, a larger tf,
 * which only enters more). E is the per-ray margin of ray_prepare,
 * E = 12 u X + FLT_MIN (u = FLT_EPSILON / 2), X = G + |tmin| + slack (at least G + |t0|), where
 * G = (|o|_max + scale) / |d|_max bounds the distance |t| of every point of
 * every box (such a point p has |p - o|_max <= scale + |o|_max, since the
 * boxes are rounded outward from vertices no larger than scale: add 2 u,
 * covered below).
 *
 * Why it never skips a box the ray enters. Take d_k > 0 (d_k < 0 is the
 * mirror image, 0 below). The near plane's exact distance is
 * (lo - o) / d_k. In the float build on = o. In the double build o is
 * rounded up to float (on >= o), so lo - on <= lo - o: the exact
 * n*_k = (lo - on) / d_k is at most the true distance; the far origin is
 * rounded down (of <= o), so f*_k = (hi - of) / d_k is at least the true
 * far distance, and the interval [Tn, Tf] of the starred values contains
 * the true one. The float arithmetic adds three roundings (1 / d_k to
 * float, the subtraction, the product): n_k = n*_k (1 + e), |e| <= 3 u +
 * O(u^2) (pbrt-v4, Bounds3::IntersectP, argues the same gamma_3). If the
 * box is entered, Tn <= Tf, Tn >= t0, and Tf is at most the exit
 * distance, a point of the box, so Tf <= G; every |Tn|, |Tf| is at most X.
 * Each n*_k <= Tn, so n_k <= Tn + 3 u |Tn| (if n*_k >= -X its size is at
 * most X; a more negative one stays below -X (1 - 3 u) <= Tn + 3 u X), and
 * likewise every f_k >= Tf - 3 u X: the computed tn <= tf + 6 u X, and the
 * rounded sum tf + E loses at most u (X + E) more, within 7 u X. A
 * distance that rounds into float's subnormal range has an absolute error
 * up to 2^-149 instead, which FLT_MIN covers. With d_k = 0
 * (inv = +-inf) a ray inside the slab gets -inf / +inf or NaN (no bound),
 * one outside it +inf as entry or -inf as exit: missed, as it should be.
 * t0 is rounded down to float, t1 up, so [t0, t1] contains the uvt_real
 * interval. The same bound keeps the stack exact: a box whose entry tn is
 * beyond t1 + E (t1 the best hit so far plus the slack) holds no winner.
 * Overflow: the double build uses this test only when |o_k|, the scene's
 * scale (so every plane) and every non-zero |d_k| lie within 2^-60 ..
 * 2^60 (ray_prepare): |plane - o| <= 2^61 (1 + u), |inv_k| <= 2^60, so no
 * distance overflows. Other rays take box4_real, the same test in double.
 * An E of 12 u X replaces the widening of both ends by 4 eps_f
 * relative that this test had before: two operations per node instead of
 * eight, on the path from a node to the next.
 *
 * SSE's maxps / minps compute exactly `a > b ? a : b` / `a < b ? a : b`
 * (the second operand when either is NaN), subps / mulps / addps round as
 * the scalar operations do, so the SSE and the portable path decide every
 * lane identically. */
#if UVT__BOX_FLOAT_RAY
#define UVT__BOX_OF4(pre, k) ((pre)->of4[k])
#else
#define UVT__BOX_OF4(pre, k) ((pre)->on4[k])
#endif
#ifndef UVT__TRAVERSE_WIDE8 /* bvh_traverse_avx2.c has box8 instead */
#if UVT__BVH_SSE
/* A row of four planes at byte offset off of the node. */
#define UVT__BOX_ROW(nd, off) _mm_loadu_ps((const float *)(const void *)((const char *)(nd)->b + (off)))
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, __m128 t0, __m128 t1, __m128 e,
                            __m128 *tn_out)
{
    const __m128 nx = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->nr[0]), pre->on4[0]), pre->inv4[0]);
    const __m128 ny = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->nr[1]), pre->on4[1]), pre->inv4[1]);
    const __m128 nz = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->nr[2]), pre->on4[2]), pre->inv4[2]);
    const __m128 fx = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->fr[0]), UVT__BOX_OF4(pre, 0)), pre->inv4[0]);
    const __m128 fy = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->fr[1]), UVT__BOX_OF4(pre, 1)), pre->inv4[1]);
    const __m128 fz = _mm_mul_ps(_mm_sub_ps(UVT__BOX_ROW(nd, pre->fr[2]), UVT__BOX_OF4(pre, 2)), pre->inv4[2]);
    const __m128 tn = _mm_max_ps(_mm_max_ps(nx, ny), _mm_max_ps(nz, t0));
    const __m128 tf = _mm_min_ps(_mm_min_ps(fx, fy), _mm_min_ps(fz, t1));
    *tn_out = tn;
    return (unsigned)_mm_movemask_ps(_mm_cmple_ps(tn, _mm_add_ps(tf, e)));
}
#else
/* The same decisions one lane at a time. */
static inline float box_max(float a, float b) { return a > b ? a : b; }
static inline float box_min(float a, float b) { return a < b ? a : b; }
static inline float box_plane(const uvt__bvh4_node *nd, size_t off, int j)
{
    return ((const float *)(const void *)((const char *)nd->b + off))[j];
}
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, float t0, float t1, float e,
                            float tn_out[4])
{
    unsigned mask = 0;
    int j;
    for (j = 0; j < 4; j++) {
        float nx = (box_plane(nd, pre->nr[0], j) - pre->on[0]) * pre->inv[0];
        float ny = (box_plane(nd, pre->nr[1], j) - pre->on[1]) * pre->inv[1];
        float nz = (box_plane(nd, pre->nr[2], j) - pre->on[2]) * pre->inv[2];
        float fx = (box_plane(nd, pre->fr[0], j) - pre->of[0]) * pre->inv[0];
        float fy = (box_plane(nd, pre->fr[1], j) - pre->of[1]) * pre->inv[1];
        float fz = (box_plane(nd, pre->fr[2], j) - pre->of[2]) * pre->inv[2];
        float tn = box_max(box_max(nx, ny), box_max(nz, t0));
        float tf = box_min(box_min(fx, fy), box_min(fz, t1));
        tn_out[j] = tn;
        if (tn <= tf + e) mask |= 1u << j;
    }
    return mask;
}
#endif
#endif /* !UVT__TRAVERSE_WIDE8 */

#if UVT__BOX_FLOAT_RAY
/* The double build's test for a ray outside the float test's range: the
 * slab test in double on the float planes (exact in double), each end
 * widened by 4 DBL_EPSILON (|t| + 2^-1000) (the argument of box4 with all
 * three roundings in double and a relative widening, 2^-1074 the absolute
 * error below DBL_MIN). The entry distances are rounded down to float for
 * the stack. Rare (a direction component below 2^-60, a scene beyond
 * 2^60), so plain C. The rows of b (w lanes each: 4, or 8 for the
 * 8-wide nodes of bvh_traverse_avx2.c) are found from the 4-wide offsets
 * nr, fr. */
static unsigned box_real(const float *b, int w, const ray_pre *pre, uvt_real t0, uvt_real t1, float *tn_out)
{
    unsigned mask = 0;
    int j, k;
    for (j = 0; j < w; j++) {
        double tn = t0, tf = t1;
        for (k = 0; k < 3; k++) {
            const float *lo = b + pre->nr[k] / sizeof(float[4]) * (size_t)w;
            const float *hi = b + pre->fr[k] / sizeof(float[4]) * (size_t)w;
            double a = ((double)lo[j] - pre->o[k]) * pre->invr[k];
            double c = ((double)hi[j] - pre->o[k]) * pre->invr[k];
            tn = a > tn ? a : tn;
            tf = c < tf ? c : tf;
        }
        tn = tn - ((tn < 0 ? -tn : tn) + 0x1p-1000) * (4 * DBL_EPSILON);
        tf = tf + ((tf < 0 ? -tf : tf) + 0x1p-1000) * (4 * DBL_EPSILON);
        tn_out[j] = float_down(tn);
        if (tn <= tf) mask |= 1u << j;
    }
    return mask;
}

static inline unsigned box4_real(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                                 float tn_out[4])
{
    return box_real(&nd->b[0][0], 4, pre, t0, t1, tn_out);
}
#endif

/* The ends of the box test's interval and its margin, as box4 takes them
 * (broadcast to four lanes in the SSE path, eight for box8), and t1 + E
 * for the stack. */
#if UVT__BVH_SSE
typedef box_row box_lanes;
#ifdef UVT__TRAVERSE_WIDE8
static inline box_lanes box_bcast(float x) { return _mm256_set1_ps(x); }
#else
static inline box_lanes box_bcast(float x) { return _mm_set1_ps(x); }
#endif
#else
typedef float box_lanes;
static inline box_lanes box_bcast(float x) { return x; }
#endif
typedef struct box_interval {
    box_lanes t0, t1, e;
    float t1e;
} box_interval;

static inline void box_interval_set(box_interval *iv, float t0, float t1, float e)
{
    iv->t0 = box_bcast(t0);
    iv->t1 = box_bcast(t1);
    iv->e = box_bcast(e);
    iv->t1e = t1 + e;
}

#ifndef UVT__TRAVERSE_WIDE8
/* The node's entered children (box4, or box4_real for a ray outside the
 * float test's range; t0 and t1 are then the uvt_real ends). */
static inline unsigned node_test(const uvt__bvh4_node *nd, const ray_pre *pre, const box_interval *iv,
                                 uvt_real t0, uvt_real t1, float tn[4])
{
#if UVT__BOX_FLOAT_RAY
    if (!pre->fast) return box4_real(nd, pre, t0, t1, tn);
#else
    (void)t0, (void)t1;
#endif
#if UVT__BVH_SSE
    {
        __m128 v;
        unsigned mask = box4(nd, pre, iv->t0, iv->t1, iv->e, &v);
        _mm_storeu_ps(tn, v);
        return mask;
    }
#else
    return box4(nd, pre, iv->t0, iv->t1, iv->e, tn);
#endif
}
#endif

#ifdef UVT__TRAVERSE_BASELINE
/* The box condition of the bilinear-patch test (bilinear.h): true when
 * the ray's segment [tmin - s, t + s] may meet the box of the corners
 * p[], decided by this file's own box test with the quad's own scale.
 *
 * Why the patch test needs it. The test accepts a root when its computed
 * u, v and t pass their range checks, and rounding can accept a ray that
 * passes just outside the quad: o = (x1, -5.5, z1 - 1 ulp), d = (0, 1, 0),
 * with p1 = (x1, -1, z1) the corner of smallest z, is a hit at t = 4.5 in
 * float, yet the ray misses the corners' box by one ulp in z, so the BVH,
 * whose box test is exact on that axis (inv_z = inf), never reaches the
 * quad. The quad test now asks the BVH's question itself, so the two
 * cannot disagree:
 *   - the same test (ray_prepare, box4 or box4_real) on a box inside every
 *     BVH box that holds the quad: the quad's float box rounded outward as
 *     bvh_build.c rounds it, with every plane the same or further in;
 *   - with a scale (the largest corner coordinate) no larger than the
 *     scene's, so G, the slack s, the interval [tmin - s, t + s] and E are
 *     each no larger than the BVH's (ray_prepare: each grows with the
 *     scale; t is below the best hit the BVH prunes with), and the
 *     underflow rule, which only widens, is left out;
 *   - in the double build box4_real always, and box4 too where the ray is
 *     in its range: a ray in box4's range for the scene is in it for the
 *     quad, whichever test the BVH runs this one has passed.
 * Every step of the test only enters more with a larger box, interval or
 * margin, so a ray this test admits enters every node above the quad.
 * Conversely the test is conservative: a ray whose exact segment meets the
 * box is admitted, so a true hit (inside the quad, within the slack in t)
 * is never turned away. Most hits never come here: bilinear.h's
 * uvt__bl_box_ok admits a point o + t d that lies inside the corners' box
 * by more than its rounding bound, as this test would. */
bool uvt__bl_box_admits(const uvt_vec3 p[4], uvt_vec3 o, uvt_vec3 d, uvt_real tmin, uvt_real t)
{
    uvt__bvh4_node nd;
    ray_pre pre;
    box_interval iv;
    float tn[4];
    const uvt_vec3 lo3 = uvt_v3_min(uvt_v3_min(p[0], p[1]), uvt_v3_min(p[2], p[3]));
    const uvt_vec3 hi3 = uvt_v3_max(uvt_v3_max(p[0], p[1]), uvt_v3_max(p[2], p[3]));
    uvt_real lo[3], hi[3], scale, lo_t, hi_t;
    uvt_ray ray;
    int j, k;
    lo[0] = lo3.x, lo[1] = lo3.y, lo[2] = lo3.z;
    hi[0] = hi3.x, hi[1] = hi3.y, hi[2] = hi3.z;
    scale = 0;
    for (k = 0; k < 3; k++) {
        if (-lo[k] > scale) scale = -lo[k];
        if (hi[k] > scale) scale = hi[k];
    }
    for (k = 0; k < 3; k++)
        for (j = 0; j < 4; j++) {
            nd.b[k][j] = float_down(lo[k]);
            nd.b[3 + k][j] = float_up(hi[k]);
        }
    for (j = 0; j < 4; j++) nd.child[j] = UVT__BVH4_EMPTY;
    ray.origin = o;
    ray.dir = d;
    if (!ray_prepare(scale, false, ray, tmin, t, &pre)) return false;
    lo_t = tmin - pre.slack;
    hi_t = t + pre.slack;
#if UVT__BOX_FLOAT_RAY
    if (!(box4_real(&nd, &pre, lo_t, hi_t, tn) & 1u)) return false;
    if (!pre.fast) return true;
#endif
    box_interval_set(&iv, float_down(lo_t), float_up(hi_t), pre.margin);
    return (node_test(&nd, &pre, &iv, lo_t, hi_t, tn) & 1u) != 0;
}
#endif

/* Whether the ray hits a quad face (occlusion): the per-ray half of
 * uvt_quad_hit (bilinear.h) on the corners the build prepared, so the same
 * decision as the public function (the ray is finite, query.c checks
 * it). */
static inline bool quad_face_hits(const uvt__bvh_quad *qf, uvt_ray ray, uvt_real tmin, uvt_real tmax)
{
    uvt__bl_cand c;
    return uvt__bl_test(qf->p, ray.origin, ray.dir, tmin, tmax, &c);
}

typedef struct stack_entry {
    uint32_t word; /* a child word (bvh.h) */
    float tnear;   /* its entry distance (box4) */
} stack_entry;

/* The lowest set lane of each non-zero 4-bit mask. */
static const unsigned char low_lane[16] = {0, 0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0};

/* Puts the n entries s[0 .. n - 1] in order of decreasing entry distance,
 * so the nearest is on top (n = 3 or 4, up to 8 for 8-wide nodes; the
 * order only affects speed, never the result). */
static inline void sort_far_to_near(stack_entry *s, int n)
{
    int i, j;
    for (i = 1; i < n; i++) {
        stack_entry x = s[i];
        for (j = i; j > 0 && s[j - 1].tnear < x.tnear; j--) s[j] = s[j - 1];
        s[j] = x;
    }
}

/* The closest-hit state of a query: the winner so far under the tie rule. */
typedef struct best_state {
    uvt_real t;
    uint32_t global;
    const uvt__bvh_tri4 *pk; /* the winner's packet and lane, when a triangle */
    int lane;
    const uvt__bvh_quad *quad; /* the winner, when a quad */
    uvt__wt_cand c;            /* the triangle winner's candidate */
    uvt_hit qhit;              /* the quad winner's record */
} best_state;

/* The triangles of n packets against the ray, each lane's candidate kept
 * when it beats the winner (smaller t, then smaller global number). */
static inline bool leaf_tri4(ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n, best_state *b)
{
    bool better = false;
    uint32_t i;
    tri_prepare(pre);
    for (i = 0; i < n; i++) {
        uvt__wt_cand4 c;
        unsigned m = uvt__wt_test4(&pre->wt, &pk[i], &c);
        while (m) {
            int l = low_lane[m];
            uint32_t g = pk[i].global[l];
            m &= m - 1;
            if (!(c.t[l] < b->t || (c.t[l] == b->t && g < b->global))) continue;
            b->t = c.t[l];
            b->global = g;
            b->pk = &pk[i];
            b->lane = l;
            b->quad = NULL;
            b->c.t = c.t[l];
            b->c.u = c.u[l];
            b->c.v = c.v[l];
            b->c.w = c.w[l];
            b->c.det = c.det[l];
            better = true;
        }
    }
    return better;
}

/* The n quads q[0 .. n - 1] against the ray (bilinear patches), each hit
 * kept when it beats the winner under the same rule; the record is made
 * only for a hit that does. */
static bool leaf_quads(const uvt__bvh_quad *q, uint32_t n, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                       best_state *b)
{
    bool better = false;
    uint32_t i;
    for (i = 0; i < n; i++) {
        uvt__bl_cand c;
        if (!uvt__bl_test(q[i].p, ray.origin, ray.dir, tmin, tmax, &c)) continue;
        if (!(c.t < b->t || (c.t == b->t && q[i].global < b->global))) continue;
        b->t = c.t;
        b->global = q[i].global;
        b->quad = &q[i];
        b->pk = NULL;
        uvt__bl_record(ray, &c, q[i].mirror != 0, &b->qhit);
        better = true;
    }
    return better;
}

/* The 4-wide queries; bvh_traverse_avx2.c has 8-wide ones instead
 * (UVT__TRAVERSE_WIDE8) and takes the helpers above. */
#ifndef UVT__TRAVERSE_WIDE8
bool UVT__TRAVERSE_NAME(uvt__bvh_intersect)(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_winner *win)
{
    ray_pre pre;
    stack_entry stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0; /* word 0: the root node */
    uvt_real lo_t;
    box_interval iv;
    best_state b;

    (void)scene; /* the faces are copied into the BVH (bvh.h) */
    if (bvh->n_nodes == 0 || !ray_prepare(bvh->scale, true, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    box_interval_set(&iv, float_down(lo_t), float_up(best_t + pre.slack), pre.margin);
    b.t = best_t;
    b.global = best_global;
    b.pk = NULL;
    b.quad = NULL;
    b.lane = 0; /* b.c and b.qhit are written with b.pk and b.quad */

    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, &iv, lo_t, b.t + pre.slack, tn), a, c;
            if (mask) {
                a = low_lane[mask];
                mask &= mask - 1;
                if (!mask) {
                    word = nd->child[a];
                    continue;
                }
                c = low_lane[mask];
                mask &= mask - 1;
                if (!mask) {
                    /* Two: the nearer next (equal: the lower lane), the
                     * other waits. */
                    if (tn[c] < tn[a]) {
                        unsigned s = a;
                        a = c;
                        c = s;
                    }
                    stack[sp].tnear = tn[c];
                    stack[sp++].word = nd->child[c];
                    word = nd->child[a];
                    continue;
                }
                /* Three or four: all pushed, the nearest brought to the
                 * top and taken. */
                {
                    int first = sp;
                    stack[sp].word = nd->child[a];
                    stack[sp++].tnear = tn[a];
                    stack[sp].word = nd->child[c];
                    stack[sp++].tnear = tn[c];
                    for (; mask; mask &= mask - 1) {
                        stack[sp].word = nd->child[low_lane[mask]];
                        stack[sp++].tnear = tn[low_lane[mask]];
                    }
                    sort_far_to_near(stack + first, sp - first);
                    word = stack[--sp].word;
                    continue;
                }
            }
        } else {
            bool better;
            if (!(word & UVT__BVH4_MIXED)) {
                better = leaf_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                                   (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1, &b);
            } else {
                const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
                better = leaf_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4, &b);
                if (leaf_quads(bvh->quads + lf->quad_first, lf->n_quads, ray, tmin, tmax, &b)) better = true;
            }
            if (better) {
                float t1f = float_up(b.t + pre.slack);
                iv.t1 = box_bcast(t1f);
                iv.t1e = t1f + pre.margin;
            }
        }
        /* Pop the next child that can still hold a winner. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].tnear <= iv.t1e) break;
        }
        word = stack[sp].word;
    }
done:
    if (!b.pk && !b.quad) return false;
    if (b.quad) {
        *hit = b.qhit;
    } else {
        /* uvt__wt_record's t and coords; uvt__bvh_winner_record makes the
         * point and the unit normal when they are asked for. */
        hit->t = b.c.t;
        hit->coords = uvt__wt_coords(&b.c);
    }
    win->pk = b.pk;
    win->lane = b.lane;
    {
        const size_t m = uvt__bvh_mesh_of(bvh->first_global, bvh->n_meshes, b.global);
        win->prim.mesh = (uint32_t)m;
        win->prim.face = (uint32_t)(b.global - bvh->first_global[m]);
        win->prim.global = b.global;
    }
    return true;
}
#endif

/* Any triangle of n packets hit. */
static inline bool any_tri4(ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n)
{
    uint32_t i;
    tri_prepare(pre);
    for (i = 0; i < n; i++) {
        uvt__wt_cand4 c;
        if (uvt__wt_test4(&pre->wt, &pk[i], &c)) return true;
    }
    return false;
}

/* Any of the n quads q[0 .. n - 1] hit. */
static bool any_quad(const uvt__bvh_quad *q, uint32_t n, uvt_ray ray, uvt_real tmin, uvt_real tmax)
{
    uint32_t i;
    for (i = 0; i < n; i++)
        if (quad_face_hits(&q[i], ray, tmin, tmax)) return true;
    return false;
}

#ifndef UVT__TRAVERSE_WIDE8
bool UVT__TRAVERSE_NAME(uvt__bvh_occluded)(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax)
{
    ray_pre pre;
    uint32_t stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0;
    uvt_real lo_t, hi_t;
    box_interval iv;

    (void)scene;
    if (bvh->n_nodes == 0 || !ray_prepare(bvh->scale, true, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    hi_t = tmax + pre.slack;
    box_interval_set(&iv, float_down(lo_t), float_up(hi_t), pre.margin);
    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, &iv, lo_t, hi_t, tn);
            if (mask) {
                /* Any order finds an occluder (the order only affects
                 * speed): the entered child whose box begins farthest
                 * along the ray next, the others pushed unsorted. A shadow
                 * ray starts on a surface that it leaves, so the boxes
                 * nearest its origin hold that surface and seldom its
                 * occluder. Callgrind, float, sse2, instructions per ray
                 * against the lowest lane first: shadow rays (ray_batch)
                 * Spot triangles 580 -> 558, Spot quads 779 -> 723, the
                 * generated 1e5 triangles 1448 -> 1214; incoherent rays
                 * (random directions from the surface, any hit) 1201 ->
                 * 1204, 1712 -> 1726, 1702 -> 1613. */
                unsigned far = low_lane[mask], m2;
                for (m2 = mask & (mask - 1); m2; m2 &= m2 - 1)
                    if (tn[low_lane[m2]] > tn[far]) far = low_lane[m2];
                word = nd->child[far];
                for (; mask; mask &= mask - 1)
                    if (low_lane[mask] != far) stack[sp++] = nd->child[low_lane[mask]];
                continue;
            }
        } else if (!(word & UVT__BVH4_MIXED)) {
            /* Any hit ends the query: no record, no closest-hit order. */
            if (any_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                         (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1))
                return true;
        } else {
            const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
            if (any_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4)) return true;
            if (any_quad(bvh->quads + lf->quad_first, lf->n_quads, ray, tmin, tmax)) return true;
        }
        if (sp == 0) return false;
        word = stack[--sp];
    }
}
#endif
