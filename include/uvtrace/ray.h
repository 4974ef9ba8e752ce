/* uvtrace/ray.h - rays and the hit record every intersection test fills.
 *
 * Pipeline step 1 -> 2: a pixel gives a ray (the camera, camera.h), and a
 * ray gives a hit (sphere.h, triangle.h, quad.h).
 */
#ifndef UVTRACE_RAY_H
#define UVTRACE_RAY_H

#include "vec.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* The points origin + t * dir. dir need not be unit length: t is measured in
 * multiples of |dir|, and every hit test accepts any non-zero dir. */
typedef struct uvt_ray {
    uvt_vec3 origin;
    uvt_vec3 dir;
} uvt_ray;

static inline uvt_ray uvt_ray_make(uvt_vec3 origin, uvt_vec3 dir)
{
    uvt_ray r;
    r.origin = origin;
    r.dir = dir;
    return r;
}

/* origin + t dir: ray <0 0 0> -> <0 0 -2> at t = 1.5 is <0 0 -3>. */
static inline uvt_vec3 uvt_ray_at(uvt_ray r, uvt_real t)
{
    return uvt_v3_add(r.origin, uvt_v3_scale(r.dir, t));
}

/* What a hit test writes, and only when it returns true.
 *
 *   t       the ray parameter of the hit, with tmin < t < tmax (open).
 *   point   origin + t dir (for the sphere, the computed point is moved onto
 *           the surface; see sphere.h).
 *   normal  the unit geometric normal: outward for a sphere; for a triangle
 *           normalize((p1 - p0) x (p2 - p0)), so counter-clockwise vertices
 *           seen from the front; for a quad dP/dalpha x dP/dbeta at the hit.
 *           It is not flipped toward the ray: test dot(normal, dir) < 0 for
 *           the front side.
 *   coords  the primitive's own surface coordinates at the hit:
 *             sphere    (u, v, 0), the chapter's sphere map (sphere.h)
 *             triangle  (s, t, w), the barycentric weights of p0, p1, p2
 *             quad      (alpha, beta, 0), the bilinear patch coordinates
 */
typedef struct uvt_hit {
    uvt_real t;
    uvt_vec3 point;
    uvt_vec3 normal;
    uvt_vec3 coords;
} uvt_hit;

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
