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
 *      and widens both by 4 FLT_EPSILON relative, more than the 2 gamma_3
 *      bound of the three roundings in (b - o) * (1/d) (pbrt-v4,
 *      Bounds3::IntersectP), plus a tiny absolute term for subnormal
 *      distances (box4 gives the argument); and it widens the interval by an absolute
 *      slack of 1024 UVT_REAL_EPSILON (|o|_max + scale) / |d|_max for the
 *      faces' own rounding error in t. For the watertight triangle test
 *      t = sum e_i z_i / sum e_i is a convex combination of the vertices'
 *      sheared distances along the dominant axis kz of d, so its error is a
 *      few ulps of (|o| + |p|) / |d_kz|, and |d_kz| = |d|_max; the factor 1024
 *      also leaves room for the bilinear-patch test.
 *   The boxes themselves are stored as floats rounded outward, so they
 *   contain every vertex exactly. Where the test's products can underflow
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

const char *uvt_bvh_simd(void)
{
#if UVT__BVH_SSE
    return "sse2";
#else
    return "portable";
#endif
}

/* ---- traversal ---------------------------------------------------------- */

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define UVT__REAL_MIN_NORMAL FLT_MIN
#define UVT__BOX_FLOAT_RAY 0 /* the ray is float already */
#else
#define UVT__REAL_MIN_NORMAL DBL_MIN
#define UVT__BOX_FLOAT_RAY 1
#endif

/* The box test's widening: relative 4 FLT_EPSILON, and an absolute 2^-100
 * (times that) for distances near float's underflow (see box4). */
#define UVT__BOX_REL (4 * FLT_EPSILON)
#define UVT__BOX_ABS 0x1p-100f

/* What a query computes once per ray, not once per box or face. */
typedef struct ray_pre {
    /* The box test's ray, in float: on[k] the origin used against the near
     * planes, of[k] against the far ones, inv[k] = 1 / d_k (see box4). */
    float on[3], of[3], inv[3];
    /* nr[k], fr[k]: the rows of a node's b[][] holding the near and the far
     * slab planes of axis k (k for the low planes, 3 + k for the high ones;
     * the high one is near when inv[k] < 0), so no per-box select is needed
     * (pbrt's dirIsNeg, Pharr, Jakob, Humphreys, 4th ed., section 6.1.2). */
    size_t nr[3], fr[3];
    uvt_real slack;
#if UVT__BOX_FLOAT_RAY
    /* False when the ray does not fit the float test's range (box4_real). */
    bool fast;
    uvt_real o[3], invr[3];
#endif
#if UVT__BVH_SSE
    __m128 on4[3], of4[3], inv4[3];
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

/* The caller (render.c) has checked that the ray is finite with a non-zero
 * direction. */
static bool ray_prepare(const uvt__bvh *bvh, uvt_ray ray, uvt_real tmin, uvt_real tmax, ray_pre *pre)
{
    uvt_real omax, dmax, o[3], d[3], inv[3];
    int k;
    if (!uvt__wt_prepare(ray, &pre->wt.wt)) return false;
    uvt__wt_ray4_set(&pre->wt, tmin, tmax);
    o[0] = ray.origin.x, o[1] = ray.origin.y, o[2] = ray.origin.z;
    d[0] = ray.dir.x, d[1] = ray.dir.y, d[2] = ray.dir.z;
#if UVT__BOX_FLOAT_RAY
    /* The float test's range (box4): |o_k|, the scene's scale and |d_k| (a
     * non-zero one) within [2^-60, 2^60]. */
    pre->fast = bvh->scale <= 0x1p60;
#endif
    for (k = 0; k < 3; k++) {
        /* A zero component gives +-inf; the sign of inv (not of d, which
         * may be -0) picks the near slab plane. */
        inv[k] = 1 / d[k];
        pre->nr[k] = (size_t)(inv[k] < 0 ? 3 + k : k);
        pre->fr[k] = (size_t)(inv[k] < 0 ? k : 3 + k);
#if UVT__BOX_FLOAT_RAY
        pre->o[k] = o[k];
        pre->invr[k] = inv[k];
        if (!(uvt_abs(o[k]) <= 0x1p60) ||
            (d[k] != 0 && !(uvt_abs(d[k]) >= 0x1p-60 && uvt_abs(d[k]) <= 0x1p60)))
            pre->fast = false;
        /* Against a near plane the origin moves along d (rounded up for
         * d > 0), against a far plane against d: see box4. */
        pre->on[k] = inv[k] < 0 ? float_down(o[k]) : float_up(o[k]);
        pre->of[k] = inv[k] < 0 ? float_up(o[k]) : float_down(o[k]);
        pre->inv[k] = (float)inv[k];
#else
        pre->on[k] = pre->of[k] = o[k];
        pre->inv[k] = inv[k];
#endif
#if UVT__BVH_SSE
        pre->on4[k] = _mm_set1_ps(pre->on[k]);
        pre->of4[k] = _mm_set1_ps(pre->of[k]);
        pre->inv4[k] = _mm_set1_ps(pre->inv[k]);
#endif
    }
    omax = uvt_abs(o[0]);
    if (uvt_abs(o[1]) > omax) omax = uvt_abs(o[1]);
    if (uvt_abs(o[2]) > omax) omax = uvt_abs(o[2]);
    dmax = uvt_abs(d[pre->wt.wt.kz]); /* kz: the largest |d| component */
    pre->slack = 1024 * UVT_REAL_EPSILON * ((omax + bvh->scale) / dmax);
    if (!(pre->slack < UVT_REAL_MAX)) pre->slack = UVT_REAL_MAX;
    /* Underflow. The bound above is relative: it fails where the
     * watertight test's products underflow (edge values ~ s^2, T ~ s^3 / |d|
     * for coordinates of size s; a mesh of size 1e-15 in float makes T
     * subnormal and rounds t to 0 where it is 1e-16). Within 2^10 / eps of
     * the smallest normal number the distances prune nothing: every box the
     * ray's line meets is searched, which is still exact. */
    {
        uvt_real sc = omax + bvh->scale, tiny = UVT__REAL_MIN_NORMAL * (1024 / UVT_REAL_EPSILON);
        if (!(sc * sc > tiny) || !(sc * sc * (sc / dmax) > tiny)) pre->slack = UVT_REAL_MAX;
    }
    return true;
}

/* Conservative slab test of a node's four child boxes against [t0, t1],
 * in float in both builds: bit j of the result is set when child j is
 * entered, and tn[j] is then its (widened) entry distance. Per child:
 *     n_k = (near plane_k - on_k) * inv_k,  f_k = (far plane_k - of_k) * inv_k,
 *     tn = max(n_x, n_y, n_z, t0),  tf = min(f_x, f_y, f_z, t1),
 *     entered  <=>  tn - (|tn| + 2^-100) 4 eps_f <= tf + (|tf| + 2^-100) 4 eps_f,
 * with the max written `n > tn ? n : tn` (and the min likewise), which keeps
 * tn for a NaN n (0 * inf: a ray in a slab's plane): the NaN slab gives no
 * bound.
 *
 * Why it never skips a box the ray enters. Take d_k > 0 (d_k < 0 is the
 * mirror image, 0 below). The near plane's exact distance is
 * (lo - o) / d_k. In the float build on = o. In the double build o is
 * rounded up to float (on >= o), so lo - on <= lo - o: the exact
 * (lo - on) / d_k is at most the true distance; the far origin is rounded
 * down (of <= o), so (hi - of) / d_k is at least the true far distance.
 * The float arithmetic then adds three roundings (1 / d_k to float,
 * the subtraction, the product), a relative error of at most
 * 3 u + O(u^2) with u = eps_f / 2, and the widening by 4 eps_f = 8 u,
 * itself rounded twice, moves tn below and tf above their exact values
 * (the gamma_3 argument of pbrt-v4, Bounds3::IntersectP). A distance that
 * rounds into float's subnormal range has an absolute error up to 2^-149
 * instead, which the 2^-100 4 eps_f = 2^-121 term covers. With d_k = 0
 * (inv = +-inf) a ray inside the slab gets -inf / +inf or NaN (no bound),
 * one outside it +inf as entry: missed, as it should be. t0 is rounded
 * down to float, t1 up, so [t0, t1] contains the uvt_real interval.
 * Overflow: the double build uses this test only when |o_k|, the scene's
 * scale (so every plane) and every non-zero |d_k| lie within 2^-60 ..
 * 2^60 (ray_prepare): |plane - o| <= 2^61 (1 + u), |inv_k| <= 2^60, so no
 * distance overflows. Other rays take box4_real, the same test in double.
 *
 * SSE's maxps / minps compute exactly `a > b ? a : b` / `a < b ? a : b`
 * (the second operand when either is NaN), subps / mulps round as the
 * scalar operations do, so the SSE and the portable path decide every lane
 * identically. */
#if UVT__BVH_SSE
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, float t0, float t1,
                            float tn_out[4])
{
    const __m128 sign = _mm_set1_ps(-0.0f), w = _mm_set1_ps(UVT__BOX_REL), a = _mm_set1_ps(UVT__BOX_ABS);
    __m128 tn = _mm_set1_ps(t0), tf = _mm_set1_ps(t1);
    /* Written out per axis: GCC kept a loop over k and re-read the row
     * indices each time. */
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[0]]), pre->on4[0]), pre->inv4[0]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[0]]), pre->of4[0]), pre->inv4[0]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[1]]), pre->on4[1]), pre->inv4[1]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[1]]), pre->of4[1]), pre->inv4[1]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[2]]), pre->on4[2]), pre->inv4[2]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[2]]), pre->of4[2]), pre->inv4[2]), tf);
    tn = _mm_sub_ps(tn, _mm_mul_ps(_mm_add_ps(_mm_andnot_ps(sign, tn), a), w));
    tf = _mm_add_ps(tf, _mm_mul_ps(_mm_add_ps(_mm_andnot_ps(sign, tf), a), w));
    _mm_storeu_ps(tn_out, tn);
    return (unsigned)_mm_movemask_ps(_mm_cmple_ps(tn, tf));
}
#endif

/* The slab test one lane at a time in type T: the portable box4 (float)
 * and box4_real (double) below. |x| is written x < 0 ? -x : x, which gives
 * what andps with ~sign gives for every value the sum then uses. */
#define UVT__BOX4_LOOP(T, ON, OF, INV, ABSW, REL)                                                  \
    unsigned mask = 0;                                                                             \
    int j, k;                                                                                      \
    for (j = 0; j < 4; j++) {                                                                      \
        T tn = t0, tf = t1;                                                                        \
        for (k = 0; k < 3; k++) {                                                                  \
            T a = ((T)nd->b[pre->nr[k]][j] - (ON)[k]) * (INV)[k];                                  \
            T c = ((T)nd->b[pre->fr[k]][j] - (OF)[k]) * (INV)[k];                                  \
            tn = a > tn ? a : tn;                                                                  \
            tf = c < tf ? c : tf;                                                                  \
        }                                                                                          \
        tn = tn - ((tn < 0 ? -tn : tn) + (ABSW)) * (REL);                                          \
        tf = tf + ((tf < 0 ? -tf : tf) + (ABSW)) * (REL);                                          \
        tn_out[j] = float_down(tn);                                                                \
        if (tn <= tf) mask |= 1u << j;                                                             \
    }                                                                                              \
    return mask

#if !UVT__BVH_SSE
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, float t0, float t1,
                            float tn_out[4])
{
    UVT__BOX4_LOOP(float, pre->on, pre->of, pre->inv, UVT__BOX_ABS, UVT__BOX_REL);
}
#endif

#if UVT__BOX_FLOAT_RAY
/* The double build's test for a ray outside the float test's range: the
 * same slab test in double on the float planes (widened exactly), with
 * the widening 4 DBL_EPSILON (|t| + 2^-1000) (the same argument, all three
 * roundings in double, 2^-1074 the absolute error below DBL_MIN). The entry
 * distances are rounded down to float for the stack. Rare (a direction
 * component below 2^-60, a scene beyond 2^60), so plain C. */
static unsigned box4_real(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                          float tn_out[4])
{
    UVT__BOX4_LOOP(double, pre->o, pre->o, pre->invr, 0x1p-1000, 4 * DBL_EPSILON);
}
#endif

/* The bilinear-patch test of a quad face: the per-ray half of
 * uvt_quad_hit (bilinear.h) on the corners the build prepared, so the same
 * bits as the public function (the ray is finite, render.c checks it).
 * hit may be NULL. */
static inline bool quad_face_hit(const uvt__bvh_quad *qf, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                                 uvt_hit *hit)
{
    uvt__bl_cand c;
    if (!uvt__bl_test(qf->p, ray.origin, ray.dir, tmin, tmax, &c)) return false;
    if (hit) uvt__bl_record(ray, &c, qf->mirror != 0, hit);
    return true;
}

typedef struct stack_entry {
    uint32_t word; /* a child word (bvh.h) */
    float tnear;   /* its widened entry distance (box4) */
} stack_entry;

/* The set lanes of each 4-bit mask, in lane order, and their number. */
static const unsigned char lane_n[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
static const unsigned char lane_of[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
    {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
    {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};

/* The entered children of a node, nearest first: ord[0 .. count - 1] are
 * the lanes of mask sorted by tn (equal tn: lower lane first; the order
 * only affects speed, never the result). */
static inline int order_lanes(unsigned mask, const float tn[4], int ord[4])
{
    int n = lane_n[mask], i, j;
    const unsigned char *l = lane_of[mask];
    if (n == 1) {
        ord[0] = l[0];
    } else if (n == 2) {
        int swap = tn[l[1]] < tn[l[0]];
        ord[0] = l[swap];
        ord[1] = l[1 - swap];
    } else {
        for (j = 0; j < n; j++) {
            for (i = j; i > 0 && tn[ord[i - 1]] > tn[l[j]]; i--) ord[i] = ord[i - 1];
            ord[i] = l[j];
        }
    }
    return n;
}

/* The node's entered children (box4, or box4_real for a ray outside the
 * float test's range). */
static inline unsigned node_test(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                                 float t0f, float t1f, float tn[4])
{
#if UVT__BOX_FLOAT_RAY
    if (!pre->fast) return box4_real(nd, pre, t0, t1, tn);
#else
    (void)t0, (void)t1;
#endif
    return box4(nd, pre, t0f, t1f, tn);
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
static inline bool leaf_tri4(const ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n, best_state *b)
{
    bool better = false;
    uint32_t i;
    for (i = 0; i < n; i++) {
        uvt__wt_cand4 c;
        unsigned m = uvt__wt_test4(&pre->wt, &pk[i], &c);
        while (m) {
            int l = lane_of[m][0];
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

bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_prim *prim)
{
    ray_pre pre;
    stack_entry stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0; /* word 0: the root node */
    uvt_real lo_t;
    float t0f, t1f;
    best_state b;

    (void)scene; /* the faces are copied into the BVH (bvh.h) */
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    t0f = float_down(lo_t);
    t1f = float_up(best_t + pre.slack);
    b.t = best_t;
    b.global = best_global;
    b.pk = NULL;
    b.quad = NULL;
    b.lane = 0;
    memset(&b.c, 0, sizeof b.c);
    memset(&b.qhit, 0, sizeof b.qhit);

    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, lo_t, b.t + pre.slack, t0f, t1f, tn);
            if (mask) {
                int ord[4] = {0, 0, 0, 0}, n = order_lanes(mask, tn, ord), j;
                /* Farther children wait on the stack, farthest deepest. */
                for (j = n - 1; j >= 1; j--) {
                    stack[sp].word = nd->child[ord[j]];
                    stack[sp].tnear = tn[ord[j]];
                    sp++;
                }
                word = nd->child[ord[0]];
                continue;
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
            if (better) t1f = float_up(b.t + pre.slack);
        }
        /* Pop the next child that can still hold a winner. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].tnear <= t1f) break;
        }
        word = stack[sp].word;
    }
done:
    if (!b.pk && !b.quad) return false;
    if (hit) {
        if (b.pk) {
            /* The record uvt_triangle_hit would have returned for this face:
             * the same candidate and the same normal computation. The normal
             * is non-zero (zero-area faces are never hit, bvh.h). */
            const uvt__bvh_tri4 *pk = b.pk;
            const int l = b.lane;
            uvt_vec3 nrm;
            (void)uvt__triangle_normal(uvt_v3(pk->p[0][l], pk->p[1][l], pk->p[2][l]),
                                       uvt_v3(pk->p[3][l], pk->p[4][l], pk->p[5][l]),
                                       uvt_v3(pk->p[6][l], pk->p[7][l], pk->p[8][l]), &nrm);
            uvt__wt_record(ray, &b.c, nrm, hit);
        } else {
            *hit = b.qhit;
        }
    }
    if (prim) {
        /* The mesh: the last with first_global <= the winner's number (a
         * mesh without faces shares its first_global with the next one). */
        size_t lo = 0, hi = bvh->n_meshes - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo + 1) / 2;
            if (bvh->first_global[mid] <= b.global) lo = mid;
            else hi = mid - 1;
        }
        prim->mesh = (uint32_t)lo;
        prim->face = (uint32_t)(b.global - bvh->first_global[lo]);
        prim->global = b.global;
    }
    return true;
}

/* Any triangle of n packets hit. */
static inline bool any_tri4(const ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n)
{
    uint32_t i;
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
        if (quad_face_hit(&q[i], ray, tmin, tmax, NULL)) return true;
    return false;
}

bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax)
{
    ray_pre pre;
    uint32_t stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0;
    uvt_real lo_t, hi_t;
    float t0f, t1f;

    (void)scene;
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    hi_t = tmax + pre.slack;
    t0f = float_down(lo_t);
    t1f = float_up(hi_t);
    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, lo_t, hi_t, t0f, t1f, tn);
            if (mask) {
                /* Any order finds an occluder: children in lane order, no
                 * sorting. */
                const unsigned char *l = lane_of[mask];
                int n = lane_n[mask], j;
                for (j = n - 1; j >= 1; j--) stack[sp++] = nd->child[l[j]];
                word = nd->child[l[0]];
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
