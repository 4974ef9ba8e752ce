/* uvtrace/triangle.h - ray-triangle intersection, barycentric coordinates
 * (s, t, w) and the chapter's interpolation u_x = s u_0 + t u_1 + w u_2
 * (section 15.2).
 *
 * Pipeline step 2 -> 3: a ray gives a hit on a triangle, the hit gives its
 * barycentric weights (s, t, w), and the weights blend the per-vertex
 * texture coordinates into the hit's (u, v).
 *
 * Barycentric coordinates, named once (umbrella header, convention 4):
 * (s, t, w) are the weights of p0, p1, p2 in that order,
 *
 *     x = s p0 + t p1 + w p2,     s + t + w = 1,
 *
 * and each weight is the signed area of the sub-triangle opposite its vertex
 * divided by the whole triangle's area:
 *
 *     s = area(x, p1, p2) / area(p0, p1, p2)      (edge p1p2 is opposite p0)
 *     t = area(p0, x, p2) / area(p0, p1, p2)      (edge p2p0 is opposite p1)
 *     w = area(p0, p1, x) / area(p0, p1, p2)      (edge p0p1 is opposite p2)
 *
 * So s is 1 at p0 and 0 all along the edge p1p2; the point is inside (or on
 * the boundary) exactly when all three are >= 0.
 *
 * Worked numbers used throughout this header: the unit right triangle
 *
 *     p0 = <0 0 0>,  p1 = <1 0 0>,  p2 = <0 1 0>   (counter-clockwise from +z)
 *
 * and the ray origin <0.25 0.5 1>, direction <0 0 -1>. It hits at t = 1, at
 * x = <0.25 0.5 0> = 0.25 p0 + 0.25 p1 + 0.5 p2, so (s, t, w) =
 * (0.25, 0.25, 0.5); the normal is <0 0 1>.
 *
 * Degenerate input, defined for every function below: a triangle whose
 * computed normal (p1 - p0) x (p2 - p0) is exactly zero (a repeated vertex,
 * all three the same, three exactly collinear points) or not finite has no
 * area and no barycentric coordinates: it is never hit, and
 * uvt_triangle_barycentric() returns false. Any NaN or infinite coordinate,
 * a zero direction, or a NaN tmin/tmax give "no hit", never a NaN.
 */
#ifndef UVTRACE_TRIANGLE_H
#define UVTRACE_TRIANGLE_H

#include "ray.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

typedef struct uvt_triangle {
    uvt_vec3 p[3]; /* p0, p1, p2, counter-clockwise seen from the front */
} uvt_triangle;

/* Watertight test (Woop, Benthin, Wald, "Watertight Ray/Triangle
 * Intersection", JCGT 2(1), 2013), the default.
 *
 * Returns true when the ray hits the triangle at tmin < t < tmax (both ends
 * open) and then, if hit is not NULL, writes
 *     hit->t       the ray parameter (in multiples of |dir|),
 *     hit->point   origin + t dir,
 *     hit->normal  normalize((p1 - p0) x (p2 - p0)), NOT flipped toward the
 *                  ray (both faces are hit; dot(normal, dir) < 0 is the front),
 *     hit->coords  (s, t, w), the weights of p0, p1, p2; they sum to 1 up to
 *                  rounding (a few ulps).
 * On a miss hit is left untouched.
 *
 * Watertight means: on a mesh whose neighbouring triangles share their
 * vertices exactly, a ray that passes through a shared edge or vertex hits at
 * least one of the triangles around it, in floating point - no ray slips
 * through a crack. (It may hit two; the caller keeps the nearer.)
 *
 * The algorithm, with the worked numbers from the top of this file:
 *
 * 1. Permute the axes so the direction's largest component |d_kz| is the
 *    last one, and swap the other two when d_kz < 0 so the triangle's
 *    winding (the sign of the determinant) is kept:
 *        kz = argmax |d_k|, kx = kz + 1 mod 3, ky = kx + 1 mod 3,
 *        if d_kz < 0 swap(kx, ky).
 *    d = <0 0 -1>: kz = 2 (z), then kx = 0, ky = 1, swapped to kx = 1 (y),
 *    ky = 0 (x).
 * 2. Shear constants that send the ray to the +z axis through the origin:
 *        Sx = d_kx / d_kz,  Sy = d_ky / d_kz,  Sz = 1 / d_kz,
 *    all of magnitude <= 1 (this is why kz is the largest component).
 *    Here Sx = 0, Sy = 0, Sz = -1.
 * 3. Translate the vertices by the origin and shear them into the ray's
 *    frame: for each vertex P (A = p0, B = p1, C = p2), Q = P - origin and
 *        Px = Q_kx - Sx Q_kz,   Py = Q_ky - Sy Q_kz.
 *    The ray is now the z axis; (Px, Py) is where P sits relative to it.
 *    A = <-0.25 -0.5 -1> -> (Ax, Ay) = (-0.5, -0.25),
 *    B = < 0.75 -0.5 -1> -> (Bx, By) = (-0.5,  0.75),
 *    C = <-0.25  0.5 -1> -> (Cx, Cy) = ( 0.5, -0.25).
 * 4. The 2D edge functions, twice the signed areas of the sub-triangles that
 *    the ray's trace (0, 0) makes with each edge:
 *        U = Cx By - Cy Bx   (edge BC, opposite A: the weight of p0)
 *        V = Ax Cy - Ay Cx   (edge CA, opposite B: the weight of p1)
 *        W = Bx Ay - By Ax   (edge AB, opposite C: the weight of p2)
 *    U = 0.375 - 0.125 = 0.25,  V = 0.125 + 0.125 = 0.25,
 *    W = 0.125 + 0.375 = 0.5.
 *    An edge function that comes out exactly 0 may be a rounding artefact
 *    (the two products rounded to the same number), so it is evaluated again
 *    in a wider type: double in the float build, long double in the double
 *    build (80-bit on x86; where long double is just double - MSVC, or
 *    running under valgrind - the second evaluation changes nothing and the
 *    test stays watertight, the zero is simply accepted as "on the edge").
 *    Each edge function depends only on the two vertices of its edge, and the
 *    neighbour across that edge evaluates the same two products in the
 *    opposite order, so it gets exactly the negated value - including in the
 *    wide re-evaluation, which is done per edge. That exact agreement is the
 *    whole watertightness argument; fused multiply-adds would break it (each
 *    side would round a different product), hence -ffp-contract=off.
 * 5. Mixed signs (some < 0 and some > 0) mean the ray passes outside: no
 *    hit. Zeros are accepted, so a ray exactly on an edge hits both sides.
 * 6. det = U + V + W is twice the signed area of the projected triangle; 0
 *    means the triangle is seen edge-on (the ray is parallel to its plane) or
 *    is degenerate: no hit. Here det = 1.
 * 7. The hit distance, interpolated from the vertices' scaled z:
 *        T = U Az + V Bz + W Cz  with  Pz = Sz Q_kz,    t = T / det.
 *    Az = Bz = Cz = (-1)(-1) = 1, so T = 1 and t = 1.
 *    The interval test is done before dividing, on T and det with det's sign
 *    folded in (T' = T sign(det), |det|):  tmin |det| < T' < tmax |det|,
 *    exact in its sign logic as in the paper; then t = T / det is checked
 *    once more against tmin < t < tmax, so the returned t always satisfies
 *    the open interval even when the division rounds onto an end.
 * 8. (s, t, w) = (U, V, W) / det = (0.25, 0.25, 0.5).
 *
 * Cost: about 18 multiplications, 22 additions and 7 divisions (3 of them
 * depend on the ray alone, so a caller testing one ray against many
 * triangles could hoist them), plus the normal on a hit. */
bool uvt_triangle_hit(uvt_triangle tri, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit);

/* Moeller-Trumbore ("Fast, Minimum Storage Ray/Triangle Intersection",
 * journal of graphics tools 2(1), 1997), kept for teaching and comparison.
 * Same outputs, conventions and degenerate cases as uvt_triangle_hit(), but
 * NOT watertight: a ray through a shared edge or vertex can miss both
 * triangles (tests/test_triangle.c counts how often).
 *
 * It solves  origin + t dir = (1 - u - v) p0 + u p1 + v p2  by Cramer's rule
 * with e1 = p1 - p0, e2 = p2 - p0, T = origin - p0:
 *        P = dir x e2,   det = e1 . P,   Q = T x e1,
 *        u = (T . P) / det,   v = (dir . Q) / det,   t = (e2 . Q) / det.
 * MT's (u, v) are the weights of p1 and p2, so in this library's order
 * (s, t, w) = (1 - u - v, u, v). det = 0 is a ray parallel to the plane (or
 * a degenerate triangle): no hit. Inside means u >= 0, v >= 0, s >= 0.
 *
 * Worked numbers (top of file): e1 = <1 0 0>, e2 = <0 1 0>,
 * P = <0 0 -1> x <0 1 0> = <1 0 0>, det = 1, T = <0.25 0.5 1>, u = 0.25,
 * Q = T x e1 = <0 1 -0.5>, v = dir . Q = 0.5, t = e2 . Q = 1,
 * s = 1 - 0.25 - 0.5 = 0.25.
 *
 * Cost: about 24 multiplications, 27 additions and 3 divisions, plus the
 * normal on a hit. */
bool uvt_triangle_hit_mt(uvt_triangle tri, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit);

/* Barycentric coordinates (s, t, w) of a point in the triangle's plane.
 *
 * With N = (p1 - p0) x (p2 - p0) (|N| is twice the area) and n = N / |N|:
 *        s = n . ((p1 - x) x (p2 - x)) / |N|
 *        t = n . ((p2 - x) x (p0 - x)) / |N|
 *        w = n . ((p0 - x) x (p1 - x)) / |N|
 * each a signed sub-triangle area over the whole area. A point off the plane
 * is first projected onto it orthogonally (the component of x - p along n
 * drops out of every dot product), so the answer is that of the nearest
 * point of the plane. Working with differences from x keeps the products
 * small for points on the triangle, and dividing by |N| only at the end
 * (computed with scaling, vec.h) keeps tiny and huge triangles in range.
 *
 * Worked numbers (top of file): x = <0.25 0.5 0> -> (0.25, 0.25, 0.5);
 * x = <0.25 0.5 7> (above the plane) -> the same; x = <1 1 0> (outside,
 * beyond the hypotenuse) -> (-1, 1, 1); x = p2 -> (0, 0, 1).
 *
 * Returns true and writes *stw (if stw is not NULL); returns false, leaving
 * *stw untouched, for a degenerate triangle (see the top of the file) or a
 * non-finite x. */
bool uvt_triangle_barycentric(uvt_triangle tri, uvt_vec3 p, uvt_vec3 *stw);

/* u_x = s u_0 + t u_1 + w u_2 with stw = (s, t, w) (section 15.2): blends a
 * per-vertex attribute - texture coordinates (_v2), or normals or colours
 * (_v3) - at a point with barycentric weights stw.
 *
 *   stw = (0.2, 0.3, 0.5), u0 = (0, 0), u1 = (1, 0), u2 = (0, 1)
 *     -> 0.2 (0, 0) + 0.3 (1, 0) + 0.5 (0, 1) = (0.3, 0.5);
 *   stw = (1, 0, 0) -> u0 exactly; the hit at the centroid
 *     (1/3, 1/3, 1/3) -> the average of the three.
 *
 * The weights are used as given (the chapter's formula, no renormalising):
 * a constant attribute c comes back as c (s + t + w), which is c to within
 * the few ulps by which a hit's s + t + w misses 1. An interpolated normal is
 * not unit length; normalize it (uvt_v3_normalize). */
uvt_vec2 uvt_triangle_interpolate_v2(uvt_vec3 stw, uvt_vec2 u0, uvt_vec2 u1, uvt_vec2 u2);
uvt_vec3 uvt_triangle_interpolate_v3(uvt_vec3 stw, uvt_vec3 n0, uvt_vec3 n1, uvt_vec3 n2);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
