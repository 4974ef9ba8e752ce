/* bvh_simd.h - the watertight triangle test on a packet of four triangles
 * (internal, not installed; used by bvh_traverse.c).
 *
 * A leaf's triangles are stored as packets of four (uvt__bvh_tri4, bvh.h):
 * row 3 v + k holds coordinate k of corner v of the four triangles, so
 * one SIMD load fetches the same coordinate of four corners. The packet
 * test performs, lane by lane, exactly the operations of uvt__wt_test
 * (watertight.h) in the same order and the same precision: the
 * subtractions of step 3, the products and the difference of each edge
 * function, the sum (U + V) + W, the products and sums of T, the
 * comparisons and the division. SSE's addps / subps / mulps / divps (and
 * the pd forms) round each lane as the scalar operation does, no FMA is
 * formed from intrinsics, and the per-ray permutation kx, ky, kz only
 * picks which rows are read, so every lane's t, U, V, W and det are the
 * bits the scalar test returns for that triangle (tests/test_bvh.c checks
 * it against uvt_triangle_hit through the brute-force oracle).
 *
 * The two places where the scalar test branches per triangle are kept:
 *   - an edge value that rounds to exactly 0 is re-evaluated in the wider
 *     type; a packet with such a lane stores its edge values and calls
 *     uvt__wt_edge for that lane (rare: rays through an edge or a vertex);
 *   - the early rejections (step 5 signs, det = 0, overflow, the t range)
 *     become lane masks; a rejected lane's later values are computed and
 *     ignored, which changes nothing for the lanes kept.
 *
 * Paths (bvh.h, UVT__BVH_SSE): float, one __m128 per row; double, two
 * __m128d per row (lanes 0-1 and 2-3); portable, the scalar test called
 * per lane on the packet's corners. The AVX2 copy of the traversal
 * (bvh_traverse_avx2.c, chosen at run time by bvh_dispatch.c) compiles
 * the same code with -mavx2: in float the same __m128 operations, now
 * VEX-encoded (three operands, so fewer register copies); in double one
 * __m256d per row. Either way each lane sees the same IEEE operation on
 * the same operands in the same order (no FMA: -mavx2 does not enable
 * it, and -ffp-contract=off forbids contraction), so the lanes' bits do
 * not depend on the register width. Example, double, row 0 (x of corner
 * A) of a packet = {0, 2, 0, 0.1} and ox = 0.3: SSE2 computes
 * subpd({0, 2}, {0.3, 0.3}) = {-0.3, 1.7} and subpd({0, 0.1}, {0.3, 0.3})
 * = {-0.3, -0.19999999999999998}; AVX computes vsubpd({0, 2, 0, 0.1},
 * {0.3 x 4}) = {-0.3, 1.7, -0.3, -0.19999999999999998}: the same four
 * correctly rounded differences (0.1 - 0.3 is not -0.2 in binary, and
 * both paths round it to the same neighbour), one instruction, not two.
 * movemask of the 256-bit compare gives the four lane bits at once, as
 * the two 128-bit masks joined (m_a | m_b << 2) do.
 *
 * Worked example (float): o = (0.25, 0.25, -1), d = (0, 0, 1): kz = 2,
 * kx = 0, ky = 1, Sx = Sy = 0, Sz = 1. Lane 0 the triangle (0,0,0) (1,0,0)
 * (0,1,0): Az = Bz = Cz = 1, A = (-0.25, -0.25), B = (0.75, -0.25),
 * C = (-0.25, 0.75); U = Cx By - Cy Bx = 0.0625 - 0.5625 = -0.5,
 * V = Ax Cy - Ay Cx = -0.1875 - 0.0625 = -0.25, W = Bx Ay - By Ax =
 * -0.1875 - 0.0625 = -0.25, det = -1; T = -0.5 - 0.25 - 0.25 = -1 is
 * negated with det: t = 1 / 1 = 1, the lane's bit is set. A lane holding a
 * triangle at z = 5 gives t = 6; the caller then keeps the smaller t (the
 * tie rule of render.h on equal t).
 */
#ifndef UVT_BVH_SIMD_H
#define UVT_BVH_SIMD_H

#include "bvh.h"
#include "watertight.h"

/* What a packet test decides per lane (valid where the mask bit is set). */
typedef struct uvt__wt_cand4 {
    uvt_real t[4], u[4], v[4], w[4], det[4];
} uvt__wt_cand4;

/* The forms with one register per row: uvt__v4 is W, holding four R, and
 * the operations are the intrinsics P_op_S (P _mm or _mm256, S ps or pd,
 * so `P##_add_##S` is _mm_add_ps or _mm256_add_pd). The comparisons are
 * spelled differently in the two forms and are added after the macro. */
#define UVT__V4_ONE_REGISTER(R, W, P, S)                                                           \
    typedef W uvt__v4;                                                                             \
    static inline uvt__v4 uvt__v4_load(const R *p) { return P##_loadu_##S(p); }                   \
    static inline uvt__v4 uvt__v4_set1(R a) { return P##_set1_##S(a); }                           \
    static inline void uvt__v4_store(R *p, uvt__v4 a) { P##_storeu_##S(p, a); }                   \
    static inline uvt__v4 uvt__v4_add(uvt__v4 a, uvt__v4 b) { return P##_add_##S(a, b); }         \
    static inline uvt__v4 uvt__v4_sub(uvt__v4 a, uvt__v4 b) { return P##_sub_##S(a, b); }         \
    static inline uvt__v4 uvt__v4_mul(uvt__v4 a, uvt__v4 b) { return P##_mul_##S(a, b); }         \
    static inline uvt__v4 uvt__v4_div(uvt__v4 a, uvt__v4 b) { return P##_div_##S(a, b); }         \
    static inline uvt__v4 uvt__v4_and(uvt__v4 a, uvt__v4 b) { return P##_and_##S(a, b); }         \
    static inline uvt__v4 uvt__v4_or(uvt__v4 a, uvt__v4 b) { return P##_or_##S(a, b); }           \
    static inline uvt__v4 uvt__v4_andnot(uvt__v4 a, uvt__v4 b) { return P##_andnot_##S(a, b); }   \
    static inline uvt__v4 uvt__v4_xor(uvt__v4 a, uvt__v4 b) { return P##_xor_##S(a, b); }         \
    static inline unsigned uvt__v4_mask(uvt__v4 a) { return (unsigned)P##_movemask_##S(a); }

#if UVT__BVH_SSE && defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
/* Float: one __m128 per row (VEX-encoded in the AVX2 copy). */
UVT__V4_ONE_REGISTER(float, __m128, _mm, ps)
static inline uvt__v4 uvt__v4_lt(uvt__v4 a, uvt__v4 b) { return _mm_cmplt_ps(a, b); }
static inline uvt__v4 uvt__v4_eq(uvt__v4 a, uvt__v4 b) { return _mm_cmpeq_ps(a, b); }
#define UVT__V4_VECTOR 1
#elif UVT__BVH_SSE && defined(__AVX__)
/* The AVX copy (bvh_traverse_avx2.c, built with -mavx2): one __m256d per
 * row, the four lanes in one register. vaddpd / vsubpd / vmulpd / vdivpd
 * on a 256-bit register round each of its four lanes exactly as addpd /
 * subpd / mulpd / divpd round each of their two, and the compare
 * predicates below are cmpltpd's and cmpeqpd's (LT_OS, EQ_OQ), so this
 * row gives the bits of the two __m128d halves of the SSE2 path. */
UVT__V4_ONE_REGISTER(double, __m256d, _mm256, pd)
static inline uvt__v4 uvt__v4_lt(uvt__v4 a, uvt__v4 b) { return _mm256_cmp_pd(a, b, _CMP_LT_OS); }
static inline uvt__v4 uvt__v4_eq(uvt__v4 a, uvt__v4 b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
#define UVT__V4_VECTOR 1
#elif UVT__BVH_SSE
typedef struct uvt__v4 {
    __m128d a, b; /* lanes 0, 1 and 2, 3 */
} uvt__v4;
#define UVT__V4_OP(name, op)                                                                       \
    static inline uvt__v4 name(uvt__v4 x, uvt__v4 y)                                               \
    {                                                                                              \
        uvt__v4 r;                                                                                 \
        r.a = op(x.a, y.a);                                                                        \
        r.b = op(x.b, y.b);                                                                        \
        return r;                                                                                  \
    }
UVT__V4_OP(uvt__v4_add, _mm_add_pd)
UVT__V4_OP(uvt__v4_sub, _mm_sub_pd)
UVT__V4_OP(uvt__v4_mul, _mm_mul_pd)
UVT__V4_OP(uvt__v4_div, _mm_div_pd)
UVT__V4_OP(uvt__v4_lt, _mm_cmplt_pd)
UVT__V4_OP(uvt__v4_eq, _mm_cmpeq_pd)
UVT__V4_OP(uvt__v4_and, _mm_and_pd)
UVT__V4_OP(uvt__v4_or, _mm_or_pd)
UVT__V4_OP(uvt__v4_andnot, _mm_andnot_pd)
UVT__V4_OP(uvt__v4_xor, _mm_xor_pd)
#undef UVT__V4_OP
static inline uvt__v4 uvt__v4_load(const double *p)
{
    uvt__v4 r;
    r.a = _mm_loadu_pd(p);
    r.b = _mm_loadu_pd(p + 2);
    return r;
}
static inline uvt__v4 uvt__v4_set1(double x)
{
    uvt__v4 r;
    r.a = r.b = _mm_set1_pd(x);
    return r;
}
static inline void uvt__v4_store(double *p, uvt__v4 x)
{
    _mm_storeu_pd(p, x.a);
    _mm_storeu_pd(p + 2, x.b);
}
static inline unsigned uvt__v4_mask(uvt__v4 x)
{
    return (unsigned)(_mm_movemask_pd(x.a) | _mm_movemask_pd(x.b) << 2);
}
#define UVT__V4_VECTOR 1
#else
#define UVT__V4_VECTOR 0
#endif

/* The per-ray constants of the packet test: the watertight test's (steps
 * 1 and 2, watertight.h) and the interval (tmin, tmax), and in the vector
 * paths the same values broadcast to four lanes, once per ray. */
typedef struct uvt__wt_ray4 {
    uvt__wt_ray wt;
    uvt_real t0, t1;
#if UVT__V4_VECTOR
    uvt__v4 ox, oy, oz, sx, sy, sz, tmin, tmax;
#endif
} uvt__wt_ray4;

static inline void uvt__wt_ray4_set(uvt__wt_ray4 *r, uvt_real tmin, uvt_real tmax)
{
    r->t0 = tmin;
    r->t1 = tmax;
#if UVT__V4_VECTOR
    r->ox = uvt__v4_set1(r->wt.o[r->wt.kx]);
    r->oy = uvt__v4_set1(r->wt.o[r->wt.ky]);
    r->oz = uvt__v4_set1(r->wt.o[r->wt.kz]);
    r->sx = uvt__v4_set1(r->wt.sx);
    r->sy = uvt__v4_set1(r->wt.sy);
    r->sz = uvt__v4_set1(r->wt.sz);
    r->tmin = uvt__v4_set1(tmin);
    r->tmax = uvt__v4_set1(tmax);
#endif
}

#if UVT__V4_VECTOR
/* Steps 3 to 7 of uvt__wt_test for the four lanes of pk (see above):
 * bit l of the result is set when lane l is hit with t0 < t < t1, and
 * then c->t[l], u, v, w, det are what uvt__wt_test returns for it. */
static inline unsigned uvt__wt_test4(const uvt__wt_ray4 *pre, const uvt__bvh_tri4 *pk, uvt__wt_cand4 *c)
{
    const int kx = pre->wt.kx, ky = pre->wt.ky, kz = pre->wt.kz;
    const uvt__v4 ox = pre->ox, oy = pre->oy, oz = pre->oz, sx = pre->sx, sy = pre->sy, sz = pre->sz,
                  zero = uvt__v4_set1(0), sign = uvt__v4_set1(-(uvt_real)0);
    uvt__v4 az, bz, cz, ax, ay, bx, by, cx, cy, u, v, w, det, tt, absdet, t, bad, dsign;
    unsigned m;

    /* Step 3. */
    az = uvt__v4_sub(uvt__v4_load(pk->p[kz]), oz);
    bz = uvt__v4_sub(uvt__v4_load(pk->p[3 + kz]), oz);
    cz = uvt__v4_sub(uvt__v4_load(pk->p[6 + kz]), oz);
    ax = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[kx]), ox), uvt__v4_mul(sx, az));
    ay = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[ky]), oy), uvt__v4_mul(sy, az));
    bx = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[3 + kx]), ox), uvt__v4_mul(sx, bz));
    by = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[3 + ky]), oy), uvt__v4_mul(sy, bz));
    cx = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[6 + kx]), ox), uvt__v4_mul(sx, cz));
    cy = uvt__v4_sub(uvt__v4_sub(uvt__v4_load(pk->p[6 + ky]), oy), uvt__v4_mul(sy, cz));

    /* Step 4: U = Cx By - Cy Bx, V = Ax Cy - Ay Cx, W = Bx Ay - By Ax. */
    u = uvt__v4_sub(uvt__v4_mul(cx, by), uvt__v4_mul(cy, bx));
    v = uvt__v4_sub(uvt__v4_mul(ax, cy), uvt__v4_mul(ay, cx));
    w = uvt__v4_sub(uvt__v4_mul(bx, ay), uvt__v4_mul(by, ax));
    m = uvt__v4_mask(uvt__v4_or(uvt__v4_or(uvt__v4_eq(u, zero), uvt__v4_eq(v, zero)), uvt__v4_eq(w, zero)));
    if (m) {
        /* An exact 0: that lane's edge values again through uvt__wt_edge. */
        uvt_real a[6][4], e[3][4];
        int l;
        uvt__v4_store(a[0], ax);
        uvt__v4_store(a[1], ay);
        uvt__v4_store(a[2], bx);
        uvt__v4_store(a[3], by);
        uvt__v4_store(a[4], cx);
        uvt__v4_store(a[5], cy);
        for (l = 0; l < 4; l++) {
            e[0][l] = uvt__wt_edge(a[4][l], a[5][l], a[2][l], a[3][l]);
            e[1][l] = uvt__wt_edge(a[0][l], a[1][l], a[4][l], a[5][l]);
            e[2][l] = uvt__wt_edge(a[2][l], a[3][l], a[0][l], a[1][l]);
        }
        u = uvt__v4_load(e[0]);
        v = uvt__v4_load(e[1]);
        w = uvt__v4_load(e[2]);
    }

    /* Step 5: a lane is rejected when its signs differ. */
    bad = uvt__v4_and(uvt__v4_or(uvt__v4_or(uvt__v4_lt(u, zero), uvt__v4_lt(v, zero)), uvt__v4_lt(w, zero)),
                      uvt__v4_or(uvt__v4_or(uvt__v4_lt(zero, u), uvt__v4_lt(zero, v)), uvt__v4_lt(zero, w)));
    if (uvt__v4_mask(bad) == 15) return 0;

    /* Step 6: det = 0 or not finite (det - det == 0 fails for inf, NaN). */
    det = uvt__v4_add(uvt__v4_add(u, v), w);
    bad = uvt__v4_or(bad, uvt__v4_eq(det, zero));
    bad = uvt__v4_or(bad, uvt__v4_andnot(uvt__v4_eq(uvt__v4_sub(det, det), zero), sign));

    /* Step 7: T with det's sign folded in (negation flips the sign bit,
     * exactly as unary minus does), then the range and t = T / |det|. */
    tt = uvt__v4_add(uvt__v4_add(uvt__v4_mul(u, uvt__v4_mul(sz, az)), uvt__v4_mul(v, uvt__v4_mul(sz, bz))),
                     uvt__v4_mul(w, uvt__v4_mul(sz, cz)));
    dsign = uvt__v4_and(det, sign);
    tt = uvt__v4_xor(tt, dsign);
    absdet = uvt__v4_xor(det, dsign);
    {
        const uvt__v4 lo = pre->tmin, hi = pre->tmax;
        uvt__v4 ok = uvt__v4_and(uvt__v4_lt(uvt__v4_mul(lo, absdet), tt), uvt__v4_lt(tt, uvt__v4_mul(hi, absdet)));
        ok = uvt__v4_andnot(bad, ok);
        if (!uvt__v4_mask(ok)) return 0;
        t = uvt__v4_div(tt, absdet);
        ok = uvt__v4_and(ok, uvt__v4_and(uvt__v4_lt(lo, t), uvt__v4_lt(t, hi)));
        m = uvt__v4_mask(ok);
    }
    if (m) {
        uvt__v4_store(c->t, t);
        uvt__v4_store(c->u, u);
        uvt__v4_store(c->v, v);
        uvt__v4_store(c->w, w);
        uvt__v4_store(c->det, det);
    }
    return m;
}
#else
/* Portable: the scalar test on each lane's corners. */
static inline unsigned uvt__wt_test4(const uvt__wt_ray4 *pre, const uvt__bvh_tri4 *pk, uvt__wt_cand4 *c)
{
    unsigned m = 0;
    int l, r;
    for (l = 0; l < 4; l++) {
        uvt_real p[9];
        uvt__wt_cand cl;
        for (r = 0; r < 9; r++) p[r] = pk->p[r][l];
        if (!uvt__wt_test(&pre->wt, p, p + 3, p + 6, pre->t0, pre->t1, &cl)) continue;
        c->t[l] = cl.t;
        c->u[l] = cl.u;
        c->v[l] = cl.v;
        c->w[l] = cl.w;
        c->det[l] = cl.det;
        m |= 1u << l;
    }
    return m;
}
#endif

#endif
