/* uvtrace/sphere.h - ray-sphere intersection and the chapter's sphere map
 * (section 15.1): hit point x -> (theta, phi) -> (u, v).
 *
 * Pipeline step 2 -> 3: a ray gives a hit on the sphere, the hit gives the
 * texture coordinates (u, v) that image.h samples.
 *
 * THE SPHERE MAP (chapter 15.1; CONVENTIONS item 3 in uvtrace.h)
 *
 * theta is the angle around the vertical (y) axis, measured in the x-z
 * plane from +x, -pi <= theta <= pi; phi is the angle from the south pole
 * S = c + (0, -r, 0), 0 <= phi <= pi, so phi = pi is the north pole
 * N = c + (0, r, 0). The forward map is
 *
 *     x(theta, phi) = c + r (cos theta sin phi, -cos phi, -sin theta sin phi)
 *
 * and the texture coordinates are
 *
 *     u = (theta + pi) / 2 pi,     v = phi / pi.
 *
 * Since z / x = -tan theta, theta = atan2(-(z - cz), x - cx); the chapter
 * takes phi = acos(-(y - cy) / r). Worked, unit sphere at the origin:
 *
 *     point          theta    phi      (u, v)
 *     ( 1,  0,  0)    0       pi/2     (0.50, 0.50)   +x faces the middle
 *     ( 0,  0,  1)   -pi/2    pi/2     (0.25, 0.50)
 *     ( 0,  0, -1)    pi/2    pi/2     (0.75, 0.50)
 *     ( 1,  0, -1)    pi/4    pi/2     (0.625, 0.50)  (any length: only the
 *                                                      direction counts)
 *     (-1,  0,  0)   +-pi     pi/2     (0.00, 0.50)   the seam
 *     ( 0, -1,  0)    --      0        (0.50, 0.00)   south pole
 *     ( 1,  1,  0)    0       3pi/4    (0.50, 0.75)
 *     ( 0,  1,  0)    --      pi       (0.50, 1.00)   north pole
 *
 * Two places need a decision the chapter leaves open:
 *   - The seam. On -x, theta is -pi or +pi depending on the sign of the zero
 *     in z (atan2(-0, -1) = -pi, atan2(+0, -1) = +pi), and just short of +pi
 *     (theta + pi) / 2 pi rounds to exactly 1.0, which would index texel W.
 *     uvt_sphere_uv folds 1 to 0: u is always in [0, 1), and +0 and -0 in z
 *     both read u = 0.
 *   - The poles (x = cx and z = cz), where theta is undefined: u = 0.5.
 *
 * WHY NOT acos (docs/NUMERICS.md)
 *
 * acos(w) is ill-conditioned near w = +-1, i.e. at the poles: a point at
 * polar angle phi has -y / r = cos phi = 1 - phi^2 / 2, which rounds to 1 as
 * soon as phi^2 / 2 < eps / 2, so phi < sqrt(eps) = 3.4e-4 (float) or
 * 1.5e-8 (double) comes back as 0: 100% relative error. And a point
 * reprojected onto the sphere can have |y - cy| > r by an ulp: acos of a
 * number above 1 is NaN. The same angle is
 *
 *     phi = atan2(sqrt((x - cx)^2 + (z - cz)^2), -(y - cy)),
 *
 * whose two arguments each carry an ulp or so of relative error, and atan2
 * is well-conditioned in both: measured within 2 ulps of phi down to
 * phi = 1e-30, in both precisions (tests/test_sphere.c). It needs neither
 * r nor a point exactly on the sphere. The chapter's form is kept, with its
 * acos argument clamped to [-1, 1], as uvt_sphere_uv_chapter(); its relative
 * phi error measured at phi = 1e-3: 0.09 (float), 1.9e-10 (double); at
 * phi = 1e-4 (float) and 1e-10 (double) and below: 1, i.e. phi = 0.
 *
 * RAY-SPHERE (Haines, Guenther, Akenine-Moeller, "Precision Improvements
 * for Ray/Sphere Intersection", Ray Tracing Gems, 2019, ch. 7)
 *
 * With f = o - c, the points o + t d on the sphere solve
 *
 *     a t^2 + 2 b' t + c' = 0,   a = d.d,  b' = f.d,  c' = f.f - r^2.
 *
 * The textbook formula t = (-b -+ sqrt(b^2 - 4 a c')) / 2a (b = 2 b') fails
 * in two ways. For a sphere far away (distance D >> r), b^2 and 4 a c' are
 * both about 4 D^2 |d|^4 and their difference, which decides hit or miss,
 * is about r^2: float loses it for D beyond about sqrt(r^2 / eps) ~ 3000 r
 * (measured, unit sphere, impact parameters 0..1.2: 3.2% of the decisions
 * wrong at D = 1000, 11.7% at 2000, 39% at 1e4; hit points up to 589 radii
 * off the surface at D = 1e6). And -b + sqrt(...) cancels for the root near
 * the origin when 4 a c' is small.
 *
 * The robust test:
 *   1. disc = r^2 - |f - (b' / a) d|^2: the vector g = f - (b'/a) d is the
 *      part of f perpendicular to the ray, of length the impact parameter,
 *      so the subtraction happens on vectors before squaring and the error
 *      is about eps |g| |f| instead of eps |f|^2. (b'^2 - a c' = a disc.)
 *   2. q = -(b' + sign(b') sqrt(a disc)) adds two numbers of one sign, and
 *      the roots are t0 = c' / q and t1 = q / a (Vieta: t0 t1 = c' / a).
 *   3. For a huge sphere seen from just above it (a ground plane R = 1e6,
 *      the eye 1 above), c' = f.f - r^2 is a small difference of two large
 *      numbers: uvtrace splits each square exactly with an FMA (x*x = hi +
 *      lo) and sums the pairs with Sum2 (Ogita, Rump, Oishi 2005), and takes
 *      b' the same way. For rays nearly perpendicular to f (grazing the
 *      ground), step 1's error eps |g| |f| ~ eps r^2 is again too large, so
 *      there disc = b'^2 / a - c' is used, with error ~ eps b'^2 / a; the
 *      test picks whichever form has the smaller error estimate.
 *   4. f and r are scaled by one power of two, d by another (exact), so
 *      squares neither overflow nor underflow: |d| from 1e-30 to 1e30 and
 *      spheres of any size give the same answer.
 * Measured: the ground sphere's t within 1.5 eps in both precisions (the
 * textbook: 6.2e-2 in float, 1.3e-10 in double), and for the far unit
 * sphere no wrong hit/miss decision up to D = 1e6; what each of the steps
 * above contributes: docs/NUMERICS.md, section "Ray-sphere".
 */
#ifndef UVTRACE_SPHERE_H
#define UVTRACE_SPHERE_H

#include "ray.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* A sphere: centre and radius, by value. */
typedef struct uvt_sphere {
    uvt_vec3 center;
    uvt_real radius; /* > 0 */
} uvt_sphere;

/* Robust ray-sphere test (the default; see the top of this header).
 *
 * Returns true when the ray origin + t dir meets the sphere at some t with
 * tmin < t < tmax (both ends open), and then writes the smallest such root
 * into *hit (hit may be NULL); on false *hit is not touched.
 *   t       the root, in multiples of |dir| (dir need not be unit length)
 *   point   on the surface: c + r n (the ray point moved onto the sphere
 *           along n), or o + t d when the sphere is so large compared with
 *           |o| + |t d| that c + r n would carry the larger rounding error
 *           (r > 4 (|o| + |t d|), componentwise maxima); either way within
 *           about an ulp of the coordinates of the surface
 *   normal  the unit outward normal n = (p - c) / |p - c|
 *   coords  (u, v, 0), uvt_sphere_uv() of the hit
 * A ray that starts inside gets the far root; a ray that starts on the
 * surface and moves inward gets the far side (with tmin = 0 the root t = 0
 * does not count, and with tmin a small epsilon nor does a root a rounding
 * error away from 0); a tangent ray (disc = 0) counts as a hit at its
 * single root.
 * No hit, never NaN: dir of length 0, any NaN or infinite component of the
 * origin, dir or centre, radius <= 0, NaN or infinite, NaN tmin or tmax.
 *
 * Worked: unit sphere at (0, 0, -3), ray <0 0 0> -> <0 0 -1>: roots 2 and 4;
 * (tmin, tmax) = (0, 100) gives t = 2, point (0, 0, -2), normal (0, 0, 1),
 * coords (0.25, 0.5, 0); (3, 100) gives t = 4, point (0, 0, -4); (0, 1.5)
 * no hit. The same ray with dir <0 0 -4> gives t = 0.5, the same point. */
bool uvt_sphere_hit(uvt_sphere s, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit);

/* The textbook quadratic, kept for teaching and comparison:
 *     a = d.d,  b = 2 f.d,  c = f.f - r^2,  f = o - center,
 *     t = (-b - sqrt(b^2 - 4ac)) / 2a, else (-b + sqrt(b^2 - 4ac)) / 2a,
 * the first in (tmin, tmax). Same contract as uvt_sphere_hit (open
 * interval, hit written only on true, no NaN out, the same bad-input
 * rules), but the point is o + t d as computed, not moved onto the sphere,
 * and the normal is normalize(point - center). Accurate for spheres near
 * the origin of the ray; see the top of this header for how it fails far
 * away (float: 11.7% of the hit/miss decisions wrong for a unit sphere at
 * D = 2000). */
bool uvt_sphere_hit_textbook(uvt_sphere s, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit);

/* Forward map x(theta, phi) of section 15.1, angles in radians:
 *     c + r (cos theta sin phi, -cos phi, -sin theta sin phi).
 * Unit sphere at the origin: (0, pi/2) -> (1, 0, 0); (-pi/2, pi/2) ->
 * (0, 0, 1); (anything, 0) -> (0, -1, 0), the south pole. Any finite angles
 * are accepted (the map is 2 pi periodic in theta); NaN or infinite angles
 * give a non-finite point, as sin and cos do. */
uvt_vec3 uvt_sphere_point(uvt_sphere s, uvt_real theta, uvt_real phi);

/* Inverse map, well-conditioned: point -> (u, v), with
 *     theta = atan2(-(z - cz), x - cx),   u = (theta + pi) / 2 pi,
 *     phi = atan2(hypot(x - cx, z - cz), -(y - cy)),   v = phi / pi.
 * u in [0, 1) always (the seam reads 0, for +0 and -0 in z alike), u = 0.5
 * at the poles, v in [0, 1]. Only the direction p - c is used, so points a
 * little off the sphere (or anywhere else) are fine and the radius is not
 * read. Worked: centre (1, 2, 3), p = (1, 2, 5) -> (0.25, 0.5); see the
 * table at the top. p == c, or any NaN or infinite component of p, of the
 * centre or of p - c: returns (0.5, 0.5). Never NaN. */
uvt_vec2 uvt_sphere_uv(uvt_sphere s, uvt_vec3 p);

/* Inverse map, the chapter's code literally, for comparison:
 *     u = (atan2(-(z - cz), x - cx) + pi) / 2 pi,  v = acos(-(y - cy) / r) / pi,
 * with the acos argument clamped to [-1, 1] so that a point an ulp outside
 * the sphere gives v = 0 or 1, not NaN. Ill-conditioned at the poles (see
 * the top of this header: phi = 0 for phi < 3.4e-4 in float) and it does
 * not fold the seam: (-1, 0, -0) on the unit sphere gives u = 1. Non-finite
 * input or a radius that is not > 0: (0.5, 0.5). */
uvt_vec2 uvt_sphere_uv_chapter(uvt_sphere s, uvt_vec3 p);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
