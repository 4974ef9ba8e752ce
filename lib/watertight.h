/* watertight.h - the watertight ray-triangle test of Woop, Benthin and Wald
 * ("Watertight Ray/Triangle Intersection", JCGT 2(1), 2013) split into its
 * per-ray and per-triangle halves (internal, not installed).
 *
 * uvt_triangle_hit() (triangle.c) and the BVH (bvh_traverse.c) both call these two
 * functions, so the BVH performs exactly the floating-point operations of
 * the public function, in the same order, and its results are the same bits
 * (tests/test_bvh.c compares them against brute-force calls).
 *
 * Why split. Steps 1 and 2 of the test (the permutation kx, ky, kz making
 * the largest direction component z, and the shear Sx = dx/dz, Sy = dy/dz,
 * Sz = 1/dz) depend on the ray only. A BVH query tests tens of triangles
 * with one ray; computing them once per ray saves three divisions and the
 * branches of the permutation per triangle (worked example: d = <1, -3, 2>
 * gives kz = 1 (|-3| is largest), kx = 2, ky = 0, and since dz = -3 < 0 the
 * winding is kept by swapping: kx = 0, ky = 2; Sx = 1/-3, Sy = 2/-3,
 * Sz = 1/-3).
 *
 * Why arrays. The vertices and the origin are read as uvt_real[3] indexed by
 * kx, ky, kz: a plain load, where uvt_v3_get(v, k) is a chain of selects.
 * Indexing changes no arithmetic.
 *
 * Why the candidate. The test returns only what decides the closest hit, t,
 * and the edge values U, V, W with their sum det; the hit record (point,
 * normal, normalised barycentrics) is built once, for the winner, by
 * uvt__wt_record() with the same operations uvt_triangle_hit() uses.
 */
#ifndef UVT_WATERTIGHT_H
#define UVT_WATERTIGHT_H

#include "uvtrace/ray.h"
#include "uvtrace/vec.h"

/* The wider type for re-evaluating an edge function that rounded to 0. */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
typedef double uvt__wide;
#else
typedef long double uvt__wide;
#endif

/* The per-ray constants (steps 1 and 2) and the origin as an array. */
typedef struct uvt__wt_ray {
    int kx, ky, kz;
    uvt_real sx, sy, sz;
    uvt_real o[3];
} uvt__wt_ray;

/* What one triangle test decides: the hit distance t and the unnormalised
 * barycentrics (U, V, W) with det = U + V + W. */
typedef struct uvt__wt_cand {
    uvt_real t, u, v, w, det;
} uvt__wt_cand;

/* Steps 1 and 2. False for a zero direction. The ray must be finite (the
 * callers check it). */
static inline bool uvt__wt_prepare(uvt_ray ray, uvt__wt_ray *pre)
{
    uvt_real d[3], dkz;
    int kx, ky, kz;
    d[0] = ray.dir.x;
    d[1] = ray.dir.y;
    d[2] = ray.dir.z;
    /* Step 1: the largest direction component becomes z; keep the winding. */
    kz = uvt_v3_max_dim(ray.dir);
    kx = kz == 2 ? 0 : kz + 1;
    ky = kx == 2 ? 0 : kx + 1;
    dkz = d[kz];
    if (dkz == 0) return false; /* zero direction */
    if (dkz < 0) {
        int swap = kx;
        kx = ky;
        ky = swap;
    }
    /* Step 2: shear constants, |Sx|, |Sy| <= 1. */
    pre->kx = kx;
    pre->ky = ky;
    pre->kz = kz;
    pre->sx = d[kx] / dkz;
    pre->sy = d[ky] / dkz;
    pre->sz = 1 / dkz;
    pre->o[0] = ray.origin.x;
    pre->o[1] = ray.origin.y;
    pre->o[2] = ray.origin.z;
    return true;
}

/* The 2D edge function a x b = ax by - ay bx (step 4). Swapping a and b
 * gives exactly the negated value: the same two products, subtracted the
 * other way round. An exact 0 is re-evaluated in the wider type, where the
 * products of two uvt_reals are exact (float build) or nearly so. */
static inline uvt_real uvt__wt_edge(uvt_real ax, uvt_real ay, uvt_real bx, uvt_real by)
{
    uvt_real e = ax * by - ay * bx;
    if (e == 0) {
        uvt__wide wide = (uvt__wide)ax * (uvt__wide)by - (uvt__wide)ay * (uvt__wide)bx;
        e = (uvt_real)wide;
    }
    return e;
}

/* Steps 3 to 7 for the finite triangle p0 p1 p2: true (and *c written) when
 * the ray meets it with tmin < t < tmax. The caller still rejects a
 * zero-area triangle (uvt_triangle_hit does it through the normal, the BVH
 * once at build time, which is the same test on the same vertices). */
static inline bool uvt__wt_test(const uvt__wt_ray *pre, const uvt_real p0[3], const uvt_real p1[3],
                                const uvt_real p2[3], uvt_real tmin, uvt_real tmax, uvt__wt_cand *c)
{
    const int kx = pre->kx, ky = pre->ky, kz = pre->kz;
    const uvt_real sx = pre->sx, sy = pre->sy;
    uvt_real az, bz, cz, ax, ay, bx, by, cx, cy, u, v, w, det, absdet, tt, t;

    /* Step 3: vertices relative to the origin, sheared into the ray frame.
     * Every triangle sharing a vertex computes the same (Px, Py) for it. */
    az = p0[kz] - pre->o[kz];
    bz = p1[kz] - pre->o[kz];
    cz = p2[kz] - pre->o[kz];
    ax = (p0[kx] - pre->o[kx]) - sx * az;
    ay = (p0[ky] - pre->o[ky]) - sy * az;
    bx = (p1[kx] - pre->o[kx]) - sx * bz;
    by = (p1[ky] - pre->o[ky]) - sy * bz;
    cx = (p2[kx] - pre->o[kx]) - sx * cz;
    cy = (p2[ky] - pre->o[ky]) - sy * cz;

    /* Step 4: U for edge BC (weight of p0), V for CA (p1), W for AB (p2). */
    u = uvt__wt_edge(cx, cy, bx, by);
    v = uvt__wt_edge(ax, ay, cx, cy);
    w = uvt__wt_edge(bx, by, ax, ay);

    /* Step 5: the ray's trace must be on the same side of all three edges. */
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;

    /* Step 6: edge-on (parallel ray) or degenerate; also overflow. */
    det = u + v + w;
    if (det == 0 || !uvt_real_is_finite(det)) return false;

    /* Step 7: T = U Az + V Bz + W Cz, compared with det's sign folded in. */
    tt = u * (pre->sz * az) + v * (pre->sz * bz) + w * (pre->sz * cz);
    if (det < 0) {
        tt = -tt;
        absdet = -det;
    } else {
        absdet = det;
    }
    if (!(tt > tmin * absdet) || !(tt < tmax * absdet)) return false;
    t = tt / absdet;
    if (!(t > tmin && t < tmax)) return false;
    c->t = t;
    c->u = u;
    c->v = v;
    c->w = w;
    c->det = det;
    return true;
}

/* Step 8: the hit record of a candidate, n being the triangle's unit
 * normal. */
static inline uvt_vec3 uvt__wt_coords(const uvt__wt_cand *c)
{
    return uvt_v3(c->u / c->det, c->v / c->det, c->w / c->det);
}

static inline void uvt__wt_record(uvt_ray ray, const uvt__wt_cand *c, uvt_vec3 n, uvt_hit *hit)
{
    hit->t = c->t;
    hit->point = uvt_ray_at(ray, c->t);
    hit->normal = n;
    hit->coords = uvt__wt_coords(c);
}

/* The unit normal normalize((p1 - p0) x (p2 - p0)); false when the cross
 * product is exactly zero or not finite (a degenerate triangle, which is
 * never hit). Defined in triangle.c. */
bool uvt__triangle_normal(uvt_vec3 p0, uvt_vec3 p1, uvt_vec3 p2, uvt_vec3 *n);

#endif
