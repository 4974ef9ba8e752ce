/* bilinear.h - the ray / bilinear-patch test of uvt_quad_hit() (quad.c)
 * split into its per-quad and per-ray halves (internal, not installed).
 *
 * uvt_quad_hit() and the BVH (bvh.c at build time, bvh_traverse.c per ray)
 * both call these functions, so the BVH performs exactly the
 * floating-point operations of the public function, in the same order and
 * the same precision, and its hits are the same bits (tests/test_bvh.c
 * compares them against brute-force calls of uvt_quad_hit()).
 *
 * Why split. Part of the test depends on the four corners only:
 *   - the finiteness of the corners,
 *   - the mirror decision (the shorter end ruling goes to u = 0, see
 *     uvt__bl_prepare) and the corner swap it implies,
 *   - the flatness rejection: all four corner normals within sin 16 eps of
 *     zero (four cross products, twelve squared lengths).
 * That is about 40 % of the instructions of a test that misses (callgrind
 * on Spot's quads). uvt__bl_prepare() does it once per quad: the BVH calls
 * it while it copies a leaf's faces and stores the swapped corners and the
 * mirror flag; a quad it rejects can be hit by no ray and is left out, as
 * the triangles rejected by tri_hittable (bvh.c) are. uvt__bl_test() is
 * the rest, from the edges on, and is what the traversal calls.
 *
 * Why the result is the same bits. uvt_quad_hit(q, ray) is
 *     uvt__bl_prepare(q) -> (p', mirror); checks of the ray;
 *     uvt__bl_test(p', ray) -> candidate; uvt__bl_record(candidate, mirror).
 * The BVH computes p' and mirror from the same corners with the same
 * function (copies of floating-point numbers are exact), the traversal
 * calls the same uvt__bl_test on the same p' (query.c has already checked
 * that the ray is finite, and uvt_quad_hit rejects only non-finite rays
 * there), the box condition of a root (uvt__bl_box_ok) depends only on
 * p', the ray, tmin and the root's t, and the winner's record is made by
 * the same uvt__bl_record. Each function is static inline in this one
 * header (but uvt__bl_box_admits, one out-of-line function in
 * bvh_traverse.c that every caller shares) and compiled with the same
 * flags (no contraction, -ffp-contract=off; the fmas of
 * uvt__bl_diff_of_products are explicit, correctly rounded calls): the
 * same operations on the same inputs, rounded the same way, give the same
 * bits.
 *
 * What is stored. The swapped corners (12 uvt_reals) and the mirror flag:
 * the BVH's quad grows from 52 to 56 bytes in float (104 in double, where
 * the flag takes the padding). The edges (12 subtractions) and the cross
 * product qn are recomputed per ray: storing them would cost 36 / 72 more
 * bytes per quad for about 25 instructions of some 300.
 *
 * Per-ray constants. The test has none beyond the ray's finiteness, which
 * query.c checks once per ray: every other product mixes the ray with an
 * edge or a corner (d x e00, qn . d, ...), so nothing else can be hoisted
 * out of the loop over a leaf's quads without changing an operation.
 *
 * Worked example (every number below is exact in binary but v = 0.4, which
 * is 0.4 rounded; tests/test_quad.c checks them). The quad p0 = (0,0,0),
 * p1 = (2,0,0), p2 = (2,1,0), p3 = (0,2,0): |p2 - p1|^2 = 1 < |p3 - p0|^2
 * = 4, so it is mirrored and
 * stored as p' = p1 p0 p3 p2 = (2,0,0) (0,0,0) (0,2,0) (2,1,0). Edges
 * e10 = (-2,0,0), e23 = (-2,1,0), e00 = (0,1,0), e11 = (0,2,0); the corner
 * normal e10 x e00 = (0,0,-2) is not zero, so the quad is kept. The ray
 * o = (1.5, 0.5, 1), d = (0, 0, -1):
 *     a0 = p'0 - o = (0.5, -0.5, -1),  a1 = p'1 - o = (-1.5, -0.5, -1),
 *     qn = e10 x -e23 = (0, 0, 2),     c = qn . d = -2,
 *     a = a0 . (d x e00) = a0 . (1, 0, 0) = 0.5,
 *     b = a1 . (d x e11) - a - c = -3 - 0.5 + 2 = -1.5;
 *     -2 u^2 - 1.5 u + 0.5 = 0: disc = 2.25 + 4 = 6.25, q = -(-1.5 - 2.5) / 2
 *     = 2, roots a / q = 0.25 and q / c = -1 (outside [0, 1], dropped).
 * At u = 0.25: pa = a0 + u e10 = (0, -0.5, -1), E = lerp(e00, e11, u) =
 * (0, 1.25, 0), m = d x E = (1.25, 0, 0), |m|^2 = 1.5625,
 * v = m . (pa x d) / |m|^2 = 0.625 / 1.5625 = 0.4, t = m . (pa x E) / |m|^2
 * = 1; the normal of p' there is normalize(lerp(e10, e23, v) x E) =
 * (0, 0, -1). uvt__bl_record undoes the mirror: alpha = 1 - 0.25 = 0.75,
 * beta = 0.4, normal (0, 0, 1), the point (1.5, 0.5, 0) = P(0.75, 0.4) of
 * the original corners.
 */
#ifndef UVT_BILINEAR_H
#define UVT_BILINEAR_H

#include <float.h>

#include "uvtrace/quad.h"
#include "uvtrace/vec.h"

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define UVT__BL_MIN_NORMAL FLT_MIN
#else
#define UVT__BL_MIN_NORMAL DBL_MIN
#endif

/* The per-ray half is inlined where it is called, with GCC and Clang,
 * which otherwise keep one out-of-line copy (its calls pass the ray's
 * vectors through registers and the stack: callgrind on Spot's quads, 3 %
 * fewer instructions per primary ray inlined, 5 % per shadow and
 * incoherent ray). Inlining changes no operation. */
#if defined(__GNUC__)
#define UVT__BL_INLINE static inline __attribute__((always_inline))
#else
#define UVT__BL_INLINE static inline
#endif

/* a b - c d with one rounding error instead of a catastrophic cancellation
 * when a b ~ c d (Kahan; see Jeannerod, Louvet, Muller, "Further analysis of
 * Kahan's algorithm for the accurate computation of 2x2 determinants", Math.
 * Comp. 82, 2013: relative error at most 2 ulp). The fma is an explicit call,
 * so -ffp-contract=off does not affect it. */
static inline uvt_real uvt__bl_diff_of_products(uvt_real a, uvt_real b, uvt_real c, uvt_real d)
{
    uvt_real cd = c * d;
    uvt_real err = uvt_fma(-c, d, cd); /* cd - c d exactly */
    uvt_real dop = uvt_fma(a, b, -cd);
    return dop + err;
}

/* Roots of c x^2 + b x + a = 0 (note the order: a is the constant term)
 * without dividing by a vanishing leading coefficient:
 *     q = -(b + sign(b) sqrt(b^2 - 4 a c)) / 2,   x1 = a / q,   x2 = q / c.
 * b and sign(b) sqrt(...) have the same sign, so q suffers no cancellation;
 * x1 is the root that tends to the linear root -a/b as c -> 0, and x2 goes to
 * infinity and is dropped (only written when c != 0). Returns the number of
 * roots written to x[] (0, 1 or 2); 0 also when the discriminant is negative
 * or NaN, or when all three coefficients vanish (every x is a root). Used
 * by the hit test and by the inverse map (quad.c). */
static inline int uvt__bl_quadratic(uvt_real a, uvt_real b, uvt_real c, uvt_real x[2])
{
    uvt_real disc = uvt__bl_diff_of_products(b, b, 4 * a, c);
    uvt_real q;
    int n = 0;
    if (!(disc >= 0)) return 0;
    q = -(b + (b < 0 ? -uvt_sqrt(disc) : uvt_sqrt(disc))) / 2;
    if (q != 0) {
        x[n++] = a / q;
        if (c != 0) x[n++] = q / c;
    } else if (c != 0) {
        /* q = 0 means b = 0 and a c = 0, so a = 0: the double root 0. */
        x[n++] = 0;
    }
    return n;
}

/* sin^2 of the angle between the edges a and b at a corner is at most
 * (16 eps)^2, or an edge is zero: |n|^2 <= (16 eps)^2 |a|^2 |b|^2 with
 * n = a x b. */
static inline bool uvt__bl_corner_flat(uvt_vec3 a, uvt_vec3 b)
{
    const uvt_real k = 16 * UVT_REAL_EPSILON;
    uvt_vec3 n = uvt_v3_cross(a, b);
    return uvt_v3_length2(n) <= (k * k) * uvt_v3_length2(a) * uvt_v3_length2(b);
}

/* The per-quad half. False when no ray can hit q: a corner that is not
 * finite, or a patch collapsed to a line or a point (below); then p[] may
 * be partly written and *mirror is untouched. Otherwise writes the corners
 * the test works on, p[0..3], and whether they are q's mirrored (*mirror). */
static inline bool uvt__bl_prepare(uvt_quad q, uvt_vec3 p[4], bool *mirror)
{
    uvt_vec3 e10, e00, e11, e23;
    bool mir;
    int i;
    for (i = 0; i < 4; i++)
        if (!uvt_v3_is_finite(q.p[i])) return false;

    /* The quadratic of uvt__bl_test always has a root where the ruling
     * E(u) vanishes. At u = 0 (p3 = p0) that root is a = f(0) = 0 exactly
     * and costs nothing; at u = 1 (p2 = p1) it is a + b + c = 0 only up to
     * the rounding of b, and near that edge the true root and the spurious
     * one u = 1 coalesce: the hit lost about half its digits there (float:
     * residual 1e-5 relative). So the shorter end ruling is put at u = 0:
     * when |p2 - p1| < |p3 - p0| the patch is traced as P'(a', b) =
     * P(1 - a', b), corners p1 p0 p3 p2, and alpha = 1 - a', with the
     * normal negated (dP/da' = -dP/da). */
    mir = uvt_v3_length2(uvt_v3_sub(q.p[2], q.p[1])) < uvt_v3_length2(uvt_v3_sub(q.p[3], q.p[0]));
    if (mir) {
        p[0] = q.p[1];
        p[1] = q.p[0];
        p[2] = q.p[3];
        p[3] = q.p[2];
    } else {
        for (i = 0; i < 4; i++) p[i] = q.p[i];
    }

    /* dP/dalpha x dP/dbeta is the bilinear blend of the four corner normals
     * e10 x e00, e10 x e11, e23 x e00, e23 x e11 (the edges of
     * uvt__bl_test); when all four vanish the patch has collapsed to a line
     * or a point and has no surface to hit. */
    e10 = uvt_v3_sub(p[1], p[0]);
    e23 = uvt_v3_sub(p[2], p[3]);
    e00 = uvt_v3_sub(p[3], p[0]);
    e11 = uvt_v3_sub(p[2], p[1]);
    if (uvt__bl_corner_flat(e10, e00) && uvt__bl_corner_flat(e10, e11) &&
        uvt__bl_corner_flat(e23, e00) && uvt__bl_corner_flat(e23, e11))
        return false;
    *mirror = mir;
    return true;
}

/* What the per-ray half decides: the hit distance t, the root u and v on
 * the prepared corners (not yet mirrored back) and the unit normal there. */
typedef struct uvt__bl_cand {
    uvt_real t, u, v;
    uvt_vec3 n;
} uvt__bl_cand;

/* True when the ray (o, d) may meet the box of p[] within [tmin, t], by
 * the BVH's box test (defined in bvh_traverse.c, which explains why). */
bool uvt__bl_box_admits(const uvt_vec3 p[4], uvt_vec3 o, uvt_vec3 d, uvt_real tmin, uvt_real t);

/* The exact o_k + t d_k lies in [lo, hi]: the rounded pk = o + t d is
 * within 2 eps (|o| + |t d|) of it (two roundings of at most u = eps / 2
 * each, plus the smallest normal number for an underflowed product), and
 * twice that, summed and compared in rounded arithmetic, still bounds it. */
static inline bool uvt__bl_axis_inside(uvt_real o, uvt_real d, uvt_real t, uvt_real lo, uvt_real hi)
{
    const uvt_real q = t * d, pk = o + q;
    const uvt_real err = 4 * UVT_REAL_EPSILON * (uvt_abs(o) + uvt_abs(q)) + UVT__BL_MIN_NORMAL;
    return pk - err >= lo && pk + err <= hi;
}

/* The box condition of a root at t: true at once when the point at t is
 * certainly inside the corners' box (then the exact segment meets the
 * box, and uvt__bl_box_admits, which admits every such ray, would say
 * true), else uvt__bl_box_admits. The same answer either way. */
UVT__BL_INLINE bool uvt__bl_box_ok(const uvt_vec3 p[4], uvt_vec3 o, uvt_vec3 d, uvt_real tmin, uvt_real t)
{
    const uvt_vec3 lo = uvt_v3_min(uvt_v3_min(p[0], p[1]), uvt_v3_min(p[2], p[3]));
    const uvt_vec3 hi = uvt_v3_max(uvt_v3_max(p[0], p[1]), uvt_v3_max(p[2], p[3]));
    if (uvt__bl_axis_inside(o.x, d.x, t, lo.x, hi.x) && uvt__bl_axis_inside(o.y, d.y, t, lo.y, hi.y) &&
        uvt__bl_axis_inside(o.z, d.z, t, lo.z, hi.z))
        return true;
    return uvt__bl_box_admits(p, o, d, tmin, t);
}

/* The per-ray half, for corners p[] from uvt__bl_prepare and a finite ray
 * (o, d): true, and *c written, for the nearest hit with tmin < t < tmax. */
UVT__BL_INLINE bool uvt__bl_test(const uvt_vec3 p[4], uvt_vec3 o, uvt_vec3 d, uvt_real tmin,
                                 uvt_real tmax, uvt__bl_cand *c)
{
    uvt_vec3 e10, e00, e11, e23, qn, a0, a1;
    uvt_real qa, qb, qc, roots[2];
    uvt__bl_cand best;
    bool found = false;
    int i, n;

    /* Edges: e10 runs along alpha at beta = 0, e23 along alpha at beta = 1,
     * e00 along beta at alpha = 0, e11 along beta at alpha = 1. */
    e10 = uvt_v3_sub(p[1], p[0]);
    e23 = uvt_v3_sub(p[2], p[3]);
    e00 = uvt_v3_sub(p[3], p[0]);
    e11 = uvt_v3_sub(p[2], p[1]);

    /* The ruling L(u) joins Pa(u) = lerp(p0, p1, u) to Pb(u) = lerp(p3, p2, u),
     * with direction E(u) = lerp(e00, e11, u). The ray meets L(u) only when
     * both lie in one plane:
     *     f(u) = (Pa(u) - o) . (d x E(u)) = a + b u + c u^2 = 0,
     * with a = f(0), a + b + c = f(1) and c = d . (e10 x (p3 - p2)). */
    a0 = uvt_v3_sub(p[0], o);
    a1 = uvt_v3_sub(p[1], o);
    qn = uvt_v3_cross(e10, uvt_v3_neg(e23));
    qa = uvt_v3_dot(a0, uvt_v3_cross(d, e00));
    qc = uvt_v3_dot(qn, d);
    qb = uvt_v3_dot(a1, uvt_v3_cross(d, e11)) - qa - qc;

    n = uvt__bl_quadratic(qa, qb, qc, roots);
    for (i = 0; i < n; i++) {
        uvt_real u = roots[i], v, t, nn;
        uvt_vec3 pa, e, m, pu, nrm;
        if (!(u >= 0 && u <= 1)) continue;
        /* On the ruling: o + t d = Pa + v E. Crossing with E and with d
         * and dotting with m = d x E isolates t and v:
         *     t = m . ((Pa - o) x E) / |m|^2,  v = m . ((Pa - o) x d) / |m|^2. */
        pa = uvt_v3_add(a0, uvt_v3_scale(e10, u));
        e = uvt_v3_lerp(e00, e11, u);
        m = uvt_v3_cross(d, e);
        nn = uvt_v3_length2(m);
        if (!(nn > 0)) continue; /* ray parallel to the ruling */
        v = uvt_v3_dot(m, uvt_v3_cross(pa, d)) / nn;
        if (!(v >= 0 && v <= 1)) continue;
        t = uvt_v3_dot(m, uvt_v3_cross(pa, e)) / nn;
        if (!(t > tmin && t < tmax)) continue;
        if (found && !(t < best.t)) continue;
        /* A root whose ray cannot meet the corners' box is rounding, not a
         * hit (uvt__bl_box_ok; bvh_traverse.c, uvt__bl_box_admits: the BVH's own test). */
        if (!uvt__bl_box_ok(p, o, d, tmin, t)) continue;
        /* dP/dalpha = lerp(e10, e23, v), dP/dbeta = E(u). */
        pu = uvt_v3_lerp(e10, e23, v);
        nrm = uvt_v3_normalize(uvt_v3_cross(pu, e));
        if (uvt_v3_is_zero(nrm)) continue; /* a fold: no tangent plane */
        found = true;
        best.t = t;
        best.u = u;
        best.v = v;
        best.n = nrm;
    }
    if (found) *c = best;
    return found;
}

/* The hit record of a candidate, the mirror undone: t, the point o + t d,
 * the normal and (alpha, beta, 0). */
static inline void uvt__bl_record(uvt_ray ray, const uvt__bl_cand *c, bool mirror, uvt_hit *hit)
{
    hit->t = c->t;
    hit->point = uvt_ray_at(ray, c->t);
    hit->normal = mirror ? uvt_v3_neg(c->n) : c->n;
    hit->coords = uvt_v3(mirror ? 1 - c->u : c->u, c->v, 0);
}

#endif
