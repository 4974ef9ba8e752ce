/* uvtrace/footprint.h - how much texture one pixel covers: from a ray's
 * differentials (scene.h) to the (u, v) footprint that a filtered lookup
 * (mip.h) averages over.
 *
 *   pixel -> ray + differentials -> hit -> dp/dx, dp/dy -> du/dx, dv/dx,
 *                                                          du/dy, dv/dy
 *
 * STEP 1, THE TRANSFER (Igehy, "Tracing Ray Differentials", SIGGRAPH 1999,
 * section 3.1). A hit is p = o + t d on the surface whose tangent plane at p
 * has normal n. Move the pixel by dx: the ray becomes o + do, d + dd, and it
 * meets the same plane at p + dp with, to first order,
 *     v  = do + t dd,
 *     dp = v - d (n . v) / (n . d),
 * the point the moved ray would reach at the old t, slid back along d onto
 * the plane. dp lies in the plane (n . dp = 0). Worked: camera at the
 * origin looking down -z at the plane z = -2 (n = <0 0 1>), centre ray
 * d = <0 0 -1>, t = 2, ddir_dx = <0.02 0 0>: v = <0.04 0 0>, n . v = 0, so
 * dp/dx = <0.04 0 0>: one pixel is 0.04 scene units on the plane. Seen at
 * an angle the footprint stretches by 1 / cos: n = <0 0.6 0.8> (tilted
 * 36.87 degrees), dp/dy for ddir_dy = <0 -0.02 0> is
 * <0 -0.04 0> - <0 0 -1> (0.6 (-0.04)) / (-0.8) = <0 -0.04 0.03>, of length
 * 0.05 = 0.04 / 0.8.
 *
 * STEP 2, THE SURFACE'S MAP dp -> (du, dv), per shape.
 *   Sphere (CONVENTIONS 3): with q = (p - c) / |p - c| (unit) and
 *   rho^2 = qx^2 + qz^2, differentiating theta = atan2(-qz, qx) and
 *   phi = atan2(rho, -qy) gives, for a displacement dp (e = dp / |p - c|),
 *       du = (qz ex - qx ez) / (2 pi rho^2),
 *       dv = (rho^2 ey - qy (qx ex + qz ez)) / (pi rho).
 *   These have no seam: u jumps from 1 to 0 across theta = +-pi, its
 *   derivative does not (a difference of two hits' u would read 1 there and
 *   pick the coarsest level: a grey seam line). Worked, unit sphere, p on
 *   the equator at +z (q = <0 0 1>, rho = 1): e = <0.01 0 0> gives
 *   du = 0.01 / 2 pi = 0.0015915, dv = 0; e = <0 0.01 0> gives du = 0,
 *   dv = 0.01 / pi = 0.0031831. Near the poles du/dx grows as 1 / rho: it is
 *   clamped to [-1, 1] (one period of u, the whole texture width: no
 *   filter needs more), and at the pole itself (rho = 0, where u is the
 *   constant 0.5 of CONVENTIONS 3) du = 1 and dv = |e| / pi.
 *   Triangle: with e1 = p1 - p0, e2 = p2 - p0 and N = e1 x e2, dp splits as
 *   dp = dt e1 + dw e2 (t, w the barycentric weights of p1, p2) by
 *       dt = (dp x e2) . N / |N|^2,   dw = (e1 x dp) . N / |N|^2,
 *   and (du, dv) = dt (uv1 - uv0) + dw (uv2 - uv0). Solving for the
 *   surface's own coordinates first (always possible: a triangle that is
 *   hit has N != 0) means (u, v) are never inverted, so degenerate texture
 *   coordinates (three equal or collinear uv, zero uv area) give a finite
 *   footprint: a point or a segment in texture space, which is exactly how
 *   the texture varies over such a triangle. Worked: the unit right
 *   triangle p0 = <0 0 0>, p1 = <1 0 0>, p2 = <0 1 0> with uv = 2 p
 *   (uv0 = (0, 0), uv1 = (2, 0), uv2 = (0, 2)): dp = <0.01 0.02 0> gives
 *   dt = 0.01, dw = 0.02, (du, dv) = (0.02, 0.04).
 *   Quad (quad.h): at (alpha, beta) the tangents are
 *   Pa = lerp(p1 - p0, p2 - p3, beta), Pb = lerp(p3 - p0, p2 - p1, alpha);
 *   dp = da Pa + db Pb is solved as for the triangle, and the corner (u, v)
 *   blend uvt_quad_interpolate_v2 has the derivatives
 *   Ua = lerp(uv1 - uv0, uv2 - uv3, beta), Ub = lerp(uv3 - uv0, uv2 - uv1, alpha),
 *   so (du, dv) = da Ua + db Ub. Degenerate corner (u, v): finite, as for
 *   the triangle. Faces without texture coordinates use their own
 *   coordinates as (u, v) (render.h: (t, w) on a triangle, (alpha, beta) on
 *   a quad), i.e. the corner uv (0,0) (1,0) (0,1) and (0,0) (1,0) (1,1) (0,1).
 *
 * HARD CASES, all with a finite answer (tests/test_footprint.c):
 *   - grazing rays: n . d -> 0 makes dp grow as 1 / cos; the footprint is
 *     large but finite, and every component of the result is clamped to
 *     [-UVT_FOOTPRINT_MAX, UVT_FOOTPRINT_MAX]; a component that comes out
 *     NaN from finite input (n . d = 0 exactly: inf - inf) is read as
 *     UVT_FOOTPRINT_MAX, "larger than any texture";
 *   - the sphere's poles and seam: see above;
 *   - NaN or infinite input anywhere (the hit, the differentials): no
 *     footprint, the functions return false and the footprint is zero, which
 *     every filter reads as "the base level" (mip.h): never a NaN colour.
 */
#ifndef UVTRACE_FOOTPRINT_H
#define UVTRACE_FOOTPRINT_H

#include "mip.h"
#include "quad.h"
#include "render.h"
#include "sphere.h"
#include "triangle.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* The largest magnitude of a footprint component, in (u, v) units per
 * pixel. A component of 1 already spans the whole texture (the coarsest
 * MIP level), so 1024 periods means "more than the whole texture" while
 * squares of it in texels (1024 x 65536 = 2^26, squared 2^52) stay finite
 * in float. */
#define UVT_FOOTPRINT_MAX 1024

/* Step 1: dp/dx and dp/dy, the footprint of one pixel on the tangent plane
 * at hit->point with normal hit->normal (any orientation, need not face the
 * ray), for the ray rd->ray that made the hit with parameter hit->t.
 * Writes *dpdx and *dpdy (neither may be NULL) and returns true; returns
 * false and writes zero vectors when any input is NaN or infinite, or the
 * normal is zero. Grazing rays: each component clamped as described at the
 * top. Worked: see STEP 1 above. */
bool uvt_footprint_dp(const uvt_ray_differential *rd, const uvt_hit *hit, uvt_vec3 *dpdx,
                      uvt_vec3 *dpdy);

/* Step 2 for the sphere map: (du, dv) for a small displacement dp of the
 * point p on (or near: only the direction from the centre counts) sphere
 * s. Formulas, clamps and worked numbers at the top. p == c or non-finite
 * input: (0, 0). */
uvt_vec2 uvt_sphere_uv_differential(uvt_sphere s, uvt_vec3 p, uvt_vec3 dp);

/* Step 2 for a triangle with per-vertex uv[0..2] (NULL: the barycentric
 * (t, w) themselves, as render.h does for faces without vt). dp is taken in
 * the triangle's plane (its normal component drops out). Returns false and
 * writes (0, 0) for a degenerate triangle (triangle.h) or non-finite input. */
bool uvt_triangle_uv_differential(uvt_triangle tri, const uvt_vec2 *uv, uvt_vec3 dp, uvt_vec2 *duv);

/* Step 2 for a quad at patch coordinates ab = (alpha, beta) with corner
 * uv[0..3] (NULL: (alpha, beta) themselves). Returns false and writes
 * (0, 0) where the patch has no tangent plane (its tangents are parallel:
 * a degenerate quad, or a collapsed corner) or for non-finite input. */
bool uvt_quad_uv_differential(uvt_quad q, const uvt_vec2 *uv, uvt_vec2 ab, uvt_vec3 dp,
                              uvt_vec2 *duv);

/* Steps 1 and 2 for a hit returned by uvt_renderer_intersect on `scene`
 * (the scene the renderer was built from), for the ray differential rd that
 * made it: the (u, v) footprint fp of one pixel (or of one sample's stratum,
 * when rd was scaled), in (u, v) units per pixel, each component within
 * +-UVT_FOOTPRINT_MAX. Returns false and writes a zero footprint (the base
 * level, mip.h) for NaN or infinite input, an index out of range, or a
 * primitive without a tangent plane. Worked: the unit sphere at <0 0 -3>
 * seen from the origin by the 200 x 100, 90 degree camera of scene.h; the
 * centre ray hits <0 0 -2> at t = 2 (u = 0.25, v = 0.5), dp/dx = <0.04 0 0>,
 * so duv_dx = (0.04 / 2 pi, 0) = (0.0063662, 0) and
 * duv_dy = (0, -0.04 / pi) = (0, -0.0127324): on a 256 x 128 map one pixel
 * spans 1.63 texels across and 1.63 texels up. */
bool uvt_intersection_footprint(const uvt_scene *scene, const uvt_intersection *sh,
                             const uvt_ray_differential *rd, uvt_footprint *fp);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
