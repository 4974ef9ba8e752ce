/* triangle.c - ray-triangle intersection: the watertight test of Woop,
 * Benthin and Wald (JCGT 2013) and Moeller-Trumbore (1997); barycentric
 * coordinates (s, t, w) and the interpolation of section 15.2.
 *
 * The derivations, step by step with worked numbers, are in
 * include/uvtrace/triangle.h; the comments here point at those steps.
 */
#include "uvtrace/triangle.h"

#include "watertight.h"

static bool tri_is_finite(uvt_triangle tri)
{
    return uvt_v3_is_finite(tri.p[0]) && uvt_v3_is_finite(tri.p[1]) && uvt_v3_is_finite(tri.p[2]);
}

/* The unit normal normalize((p1 - p0) x (p2 - p0)); false when the cross
 * product is exactly zero or not finite (a degenerate triangle). */
static bool tri_normal(uvt_triangle tri, uvt_vec3 *n)
{
    uvt_vec3 N = uvt_v3_cross(uvt_v3_sub(tri.p[1], tri.p[0]), uvt_v3_sub(tri.p[2], tri.p[0]));
    *n = uvt_v3_normalize(N);
    return !uvt_v3_is_zero(*n);
}

bool uvt__triangle_normal(uvt_vec3 p0, uvt_vec3 p1, uvt_vec3 p2, uvt_vec3 *n)
{
    uvt_triangle tri;
    tri.p[0] = p0;
    tri.p[1] = p1;
    tri.p[2] = p2;
    return tri_normal(tri, n);
}

/* Steps 1 to 7 are in watertight.h (uvt__wt_prepare, uvt__wt_test), shared
 * with the BVH, which computes the per-ray steps 1 and 2 once per ray. */
bool uvt_triangle_hit(uvt_triangle tri, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt__wt_ray pre;
    uvt__wt_cand c;
    uvt_real p[3][3];
    uvt_vec3 n;
    int i;

    if (!uvt_v3_is_finite(ray.origin) || !uvt_v3_is_finite(ray.dir) || !tri_is_finite(tri))
        return false;
    if (!uvt__wt_prepare(ray, &pre)) return false; /* zero direction */
    for (i = 0; i < 3; i++) {
        p[i][0] = tri.p[i].x;
        p[i][1] = tri.p[i].y;
        p[i][2] = tri.p[i].z;
    }
    if (!uvt__wt_test(&pre, p[0], p[1], p[2], tmin, tmax, &c)) return false;
    /* A zero-area triangle can still leave a rounding-noise det: reject it
     * here, where the normal is needed anyway. */
    if (!tri_normal(tri, &n)) return false;

    /* Step 8: normalised barycentrics. */
    if (hit) uvt__wt_record(ray, &c, n, hit);
    return true;
}

bool uvt_triangle_hit_mt(uvt_triangle tri, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 n, e1, e2, pv, tv, qv;
    uvt_real det, u, v, s, t;

    if (!uvt_v3_is_finite(ray.origin) || !uvt_v3_is_finite(ray.dir) || !tri_is_finite(tri))
        return false;

    /* Cramer's rule on  t dir - u e1 - v e2 = p0 - origin. */
    e1 = uvt_v3_sub(tri.p[1], tri.p[0]);
    e2 = uvt_v3_sub(tri.p[2], tri.p[0]);
    pv = uvt_v3_cross(ray.dir, e2);
    det = uvt_v3_dot(e1, pv);
    if (det == 0 || !uvt_real_is_finite(det)) return false; /* parallel, or overflow */

    tv = uvt_v3_sub(ray.origin, tri.p[0]);
    u = uvt_v3_dot(tv, pv) / det; /* weight of p1 */
    if (!(u >= 0 && u <= 1)) return false;
    qv = uvt_v3_cross(tv, e1);
    v = uvt_v3_dot(ray.dir, qv) / det; /* weight of p2 */
    if (!(v >= 0)) return false;
    s = 1 - u - v; /* weight of p0 */
    if (!(s >= 0)) return false;
    t = uvt_v3_dot(e2, qv) / det;
    if (!(t > tmin && t < tmax)) return false;
    if (!tri_normal(tri, &n)) return false; /* zero area: never a hit */

    if (hit) {
        hit->t = t;
        hit->point = uvt_ray_at(ray, t);
        hit->normal = n;
        hit->coords = uvt_v3(s, u, v);
    }
    return true;
}

bool uvt_triangle_barycentric(uvt_triangle tri, uvt_vec3 p, uvt_vec3 *stw)
{
    uvt_vec3 N, n, a, b, c;
    uvt_real len;

    if (!tri_is_finite(tri) || !uvt_v3_is_finite(p)) return false;
    N = uvt_v3_cross(uvt_v3_sub(tri.p[1], tri.p[0]), uvt_v3_sub(tri.p[2], tri.p[0]));
    len = uvt_v3_length(N); /* twice the area, computed without overflow */
    if (!(len > 0) || len > UVT_REAL_MAX) return false;
    n = uvt_v3_scale(N, 1 / len);

    /* Signed sub-triangle areas (times 2) along n, over the whole. */
    a = uvt_v3_sub(tri.p[0], p);
    b = uvt_v3_sub(tri.p[1], p);
    c = uvt_v3_sub(tri.p[2], p);
    if (stw)
        *stw = uvt_v3(uvt_v3_dot(n, uvt_v3_cross(b, c)) / len, uvt_v3_dot(n, uvt_v3_cross(c, a)) / len,
                      uvt_v3_dot(n, uvt_v3_cross(a, b)) / len);
    return true;
}

uvt_vec2 uvt_triangle_interpolate_v2(uvt_vec3 stw, uvt_vec2 u0, uvt_vec2 u1, uvt_vec2 u2)
{
    return uvt_v2(stw.x * u0.x + stw.y * u1.x + stw.z * u2.x, stw.x * u0.y + stw.y * u1.y + stw.z * u2.y);
}

uvt_vec3 uvt_triangle_interpolate_v3(uvt_vec3 stw, uvt_vec3 n0, uvt_vec3 n1, uvt_vec3 n2)
{
    return uvt_v3(stw.x * n0.x + stw.y * n1.x + stw.z * n2.x, stw.x * n0.y + stw.y * n1.y + stw.z * n2.y,
                  stw.x * n0.z + stw.y * n1.z + stw.z * n2.z);
}
