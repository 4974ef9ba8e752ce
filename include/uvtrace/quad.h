/* uvtrace/quad.h - quadrilaterals as bilinear patches: ray-patch
 * intersection, the inverse map point -> (alpha, beta), and bilinear
 * interpolation of per-vertex (u, v) (end of section 15.2: "a bilinear
 * interpolation scheme can be used to get interpolated (u, v) coordinates
 * for quadrilateral polygons").
 *
 * THE PATCH. Four corners in OBJ face order (uvtrace.h, convention 5):
 *
 *     p3 = P(0,1) ------- p2 = P(1,1)        beta
 *       |                    |                ^
 *       |                    |                |
 *     p0 = P(0,0) ------- p1 = P(1,0)         +--> alpha
 *
 *     P(a, b) = (1-a)(1-b) p0 + a(1-b) p1 + a b p2 + (1-a) b p3
 *             = lerp(lerp(p0, p1, a), lerp(p3, p2, a), b).
 *
 * A planar quad with parallel opposite sides (a parallelogram) is exactly the
 * affine map p0 + a (p1 - p0) + b (p3 - p0); otherwise P is curved (a
 * hyperbolic paraboloid, "saddle") or, when planar, a non-uniform grid.
 * For every fixed a, P(a, .) is a straight line segment, the ruling
 *     L(a):  Pa(a) + b E(a),   Pa(a) = lerp(p0, p1, a),  E(a) = lerp(p3 - p0, p2 - p1, a),
 * and the tangents are
 *     dP/da = lerp(p1 - p0, p2 - p3, b),     dP/db = E(a).
 * Their cross product, the (unnormalized) normal, is the bilinear blend of
 * the four corner normals (p1-p0)x(p3-p0), (p1-p0)x(p2-p1), (p2-p3)x(p3-p0),
 * (p2-p3)x(p2-p1). A quad whose four corner normals all vanish (each corner's
 * two edges parallel to within sin 16 eps, or of zero length) has collapsed
 * to a line or a point: it is DEGENERATE, has no surface, is never hit and
 * has no inverse. One collapsed edge (p3 = p0, a triangle-shaped patch) is
 * not degenerate.
 *
 * WORKED NUMBERS used below (all checked in tests/test_quad.c):
 *     unit square  S = (0,0,0) (1,0,0) (1,1,0) (0,1,0):  P(0.25, 0.5) = (0.25, 0.5, 0)
 *     skewed       K = (0,0,0) (2,0,0) (3,2,0) (0,1,0):  P(0.5, 0.5) = (5, 3, 0) / 4 = (1.25, 0.75, 0)
 *     saddle       D = (0,0,0) (1,0,1) (1,1,0) (0,1,1):  z(a, b) = a + b - 2ab
 *
 * RANGE. The hit test forms products of four coordinate differences; keep
 * coordinates (relative to the ray origin) below about 1e9 in float and 1e75
 * in double.
 */
#ifndef UVTRACE_QUAD_H
#define UVTRACE_QUAD_H

#include "ray.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* p[0] = P(0,0), p[1] = P(1,0), p[2] = P(1,1), p[3] = P(0,1): the order an OBJ
 * face lists them. P(a, b) = (1-a)(1-b) p0 + a(1-b) p1 + a b p2 + (1-a) b p3. */
typedef struct uvt_quad {
    uvt_vec3 p[4];
} uvt_quad;

/* Ray vs bilinear patch (Reshetov, "Cool Patches: A Geometric Approach to
 * Ray/Bilinear Patch Intersections", Ray Tracing Gems 2019, ch. 8).
 *
 * Returns true for the nearest hit with tmin < t < tmax (both open) and
 * alpha, beta in [0, 1], and then (only then) fills *hit if hit is not NULL:
 *     t       in multiples of |dir| (any non-zero length works),
 *     point   origin + t dir,
 *     normal  normalize(dP/dalpha x dP/dbeta) at the hit, NOT flipped toward
 *             the ray. For a planar quad listed counter-clockwise seen from
 *             the front it is (p1 - p0) x (p3 - p0) normalized, everywhere:
 *             the same side as the triangle convention's (p1-p0)x(p2-p0).
 *     coords  (alpha, beta, 0).
 * No hit (false, *hit untouched) for: a degenerate quad (above), a NaN or
 * infinite coordinate, tmin or tmax NaN, a zero direction, a ray lying in a
 * planar quad's plane, and a point where the normal vanishes (the fold of a
 * self-intersecting quad).
 *
 * THE METHOD. The ray meets the ruling L(u) exactly when the ray and the
 * ruling lie in one plane, i.e. when the triple product vanishes:
 *     f(u) = (Pa(u) - o) . (d x E(u)) = 0.
 * f is a quadratic c u^2 + b u + a with
 *     a = f(0) = (p0 - o) . (d x (p3 - p0)),
 *     c = d . ((p1 - p0) x (p3 - p2)),
 *     a + b + c = f(1) = (p1 - o) . (d x (p2 - p1)).
 * c vanishes whenever p0p1 is parallel to p3p2 (every parallelogram and
 * trapezoid, for every ray), and is tiny for nearly planar quads, so the
 * roots are taken in the form that never divides by c:
 *     q = -(b + sign(b) sqrt(b^2 - 4ac)) / 2,   u1 = a / q,   u2 = q / c,
 * (b^2 - 4ac by Kahan's fma-based 2x2 determinant). For each root u in
 * [0, 1], the ray and the ruling o + t d = Pa + v E are solved with
 * m = d x E:
 *     t = m . ((Pa - o) x E) / |m|^2,    v = m . ((Pa - o) x d) / |m|^2,
 * and the nearest valid (t, u, v) wins.
 *
 * COLLAPSED EDGES. f has a root wherever the ruling E(u) vanishes. With
 * p3 = p0 that root is u = 0 and a = 0 exactly; with p2 = p1 it is u = 1,
 * a + b + c = 0 only up to rounding, and a hit near that edge has two
 * nearly equal roots: it kept only about half its digits (docs/NUMERICS.md,
 * "Bilinear patches"). So the shorter end
 * ruling always goes to u = 0: when |p2 - p1| < |p3 - p0| the patch is
 * traced as P(1 - a', b) (corners p1 p0 p3 p2), alpha = 1 - a', the normal
 * negated back. Every collapse position (p0 = p1, p1 = p2, p2 = p3,
 * p3 = p0) then meets the bounds below.
 *
 * Worked numbers:
 *   S, ray (0.25, 0.5, 1) + t (0, 0, -2):  t = 0.5, (alpha, beta) = (0.25, 0.5),
 *      normal (0, 0, 1); from below, (0.25, 0.5, -1) + t (0, 0, 1): t = 1 and
 *      still normal (0, 0, 1).
 *   K, ray (1.25, 0.75, 3) + t (0, 0, -1):  t = 3, (alpha, beta) = (0.5, 0.5).
 *   D, ray (0.25, 0.75, 2) + t (0, 0, -1):  z = 0.25 + 0.75 - 2 (0.1875) =
 *      0.625, so t = 1.375; dP/da = (1, 0, -0.5), dP/db = (0, 1, 0.5),
 *      normal (0.5, -0.5, 1) / sqrt(1.5) = (0.408, -0.408, 0.816).
 *   D, ray (-1, 0.25, 0.3) + t (1, 0, 0): z(a, 0.25) = 0.25 + 0.5 a = 0.3 at
 *      a = 0.1, so t = 1.1, (alpha, beta) = (0.1, 0.25).
 *
 * A root is kept only when the ray's segment up to it can meet the box of
 * the four corners (the BVH's own conservative box test: rounding in the
 * root checks cannot report a hit off the patch that a BVH would not
 * find; docs/NUMERICS.md, "Roots outside the box").
 *
 * ACCURACY: t, alpha, beta and the normal within about eps x cond of a
 * binary128 reference (eps = UVT_REAL_EPSILON, cond = (distance + size) /
 * (size |cos incidence|)), the point within about 2 eps x cond of
 * P(alpha, beta), and no wrong hit/miss decision away from the edges, on
 * planar, nearly planar, saddle, skewed and collapsed-edge patches. The
 * textbook roots (-b +- sqrt(b^2 - 4ac)) / 2c miss every hit on
 * parallelograms and trapezoids (c = 0). Measured: docs/NUMERICS.md,
 * section "Bilinear patches".
 */
bool uvt_quad_hit(uvt_quad q, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit);

/* WHICH QUADS ARE PATCHES. A planar quad that is not convex is not a good
 * patch: for a dart (one reflex corner) or a bow-tie (two opposite edges
 * crossing) the normal dP/da x dP/db changes sign inside [0,1]^2, and the
 * patch folds over itself and out of its outline (a dart of 0.3 size
 * spilled 302 pixels in a small render). Meshes therefore trace such quads
 * as two triangles (uvt_mesh_split_quads in mesh.h, applied by the OBJ reader
 * and by uvt_scene_add_mesh, so files and the C API alike); this function is
 * the rule:
 *
 *   PLANAR means every corner lies within 64 eps (UVT_REAL_EPSILON) times
 *   the largest corner coordinate of the plane of the others, i.e. planar
 *   up to the rounding of the coordinates: |det(p1-p0, p2-p0, p3-p0)| <=
 *   64 eps max|p_ij| |n|, n the longest of the vector area (p2-p0) x (p3-p1)
 *   and the four corner normals. A curved quad (a corner lifted by more
 *   than that) stays a patch, convex or not: its normal does not vanish
 *   on a generic curved patch, so it does not fold flat.
 *   In the plane (the coordinate along n's largest component dropped),
 *   the turn at each corner, orient(p_k-1, p_k, p_k+1), is taken exactly.
 *   All turns of one sign (zeros allowed: a straight corner or a collapsed
 *   edge) -> UVT_QUAD_PATCH.
 *   One turn against at least two of the other sign -> UVT_QUAD_DART,
 *   *corner = k, the reflex corner; the diagonal from p_k to p_k+2 lies
 *   inside, and the triangles are (p_k, p_k+1, p_k+2), (p_k+2, p_k+3, p_k).
 *   Two and two -> UVT_QUAD_BOWTIE: corners k and k+1 turn alike, so the
 *   edges p_k+1 p_k+2 and p_k+3 p_k cross, at X = lerp(p_k+1, p_k+2, *tau);
 *   neither diagonal lies inside, and the outline is the two triangles
 *   (p_k, p_k+1, X), (X, p_k+2, p_k+3); *corner = k (0 or 1).
 *   Anything else (a NaN, a degenerate quad, one turn against one) ->
 *   UVT_QUAD_PATCH.
 * corner and tau may be NULL; they are written only for DART (corner) and
 * BOWTIE (both; tau in [0, 1]). Indices are mod 4.
 *
 *   S (unit square), K, D (saddle)             -> PATCH
 *   (0,0,0) (2,1,0) (0.5,0.5,0) (1,2,0): corner 2 turns clockwise, the
 *      others counter-clockwise -> DART, corner 2: (p2 p3 p0) (p0 p1 p2)
 *   (0,0,0) (1,0,0) (0,1,0) (1,1,0): the edges p1p2 and p3p0 cross at
 *      (0.5, 0.5, 0) -> BOWTIE, corner 0, tau 0.5: (p0 p1 X) (X p2 p3)
 *   the same with p3 lifted to (1,1,0.25)       -> PATCH (curved) */
typedef enum uvt_quad_shape {
    UVT_QUAD_PATCH = 0, /* traced as the bilinear patch */
    UVT_QUAD_DART,      /* planar, one reflex corner: two triangles */
    UVT_QUAD_BOWTIE     /* planar, two edges crossing: two triangles at X */
} uvt_quad_shape;

uvt_quad_shape uvt_quad_classify(uvt_quad q, int *corner, uvt_real *tau);

/* P(alpha, beta) = lerp(lerp(p0, p1, alpha), lerp(p3, p2, alpha), beta):
 * exact at the four corners. Any (alpha, beta) works (outside [0,1]^2 it
 * extrapolates). S at (0.25, 0.5) -> (0.25, 0.5, 0); K at (0.5, 0.5) ->
 * (1.25, 0.75, 0); K at (-1.25, -3) -> (1.25, 0.75, 0) too (see below). */
uvt_vec3 uvt_quad_point(uvt_quad q, uvt_real alpha, uvt_real beta);

/* Inverse bilinear in 2D: finds (alpha, beta) with P(alpha, beta) = p for the
 * 2D patch of corner[0..3] (same order as uvt_quad), writes it to *ab (if ab
 * is not NULL) and returns true; on false *ab is untouched.
 *
 * THE METHOD. With h = p - p0, e1 = p1 - p0, e3 = p3 - p0 and
 * g = (p2 - p3) - (p1 - p0) (zero for a parallelogram),
 *     h = alpha e1 + beta (e3 + alpha g),
 * so h - alpha e1 is parallel to e3 + alpha g; their 2D cross product is
 *     k2 alpha^2 + k1 alpha + k0 = 0,
 *     k2 = cross(g, e1),  k1 = cross(h, g) - cross(e1, e3),  k0 = cross(h, e3).
 * Both roots come from the stable formulas above (q = -(k1 + sign(k1)
 * sqrt(k1^2 - 4 k0 k2)) / 2, alpha = k0 / q and q / k2), which for k2 = 0
 * reduce to alpha = -k0 / k1, Cramer's rule: there is NO "|k2| small, treat
 * it as linear" switch, whose fixed threshold is not scale-invariant (at a
 * quad size of 0.01 such a switch erred by more than 1e-2 for most of the
 * points of the test's general convex quads). beta follows by projecting
 * h - alpha e1 on w = e3 + alpha g. Of the (up to two) solutions the one
 * nearest to [0,1]^2 (max-norm distance; 0 inside) is returned; for a convex
 * quad the other one lies outside the square. Differences are taken first, so
 * a quad far from the origin loses nothing to its offset.
 *
 * EXTRAPOLATION. A point outside the quad still gets its (alpha, beta), then
 * outside [0, 1]: image warps need values just past the edges. The caller
 * tests 0 <= alpha, beta <= 1 to know whether p is inside.
 *
 * Returns false exactly when:
 *   - corner is NULL, or a coordinate of a corner or of p is NaN or infinite;
 *   - the quad is degenerate (collapsed to a line or a point: all four corner
 *     cross products within 16 eps of zero relative to their edges);
 *   - p has no preimage: k1^2 - 4 k0 k2 < 0, which happens only for
 *     non-parallelograms, beyond the fold curve of the extended map (outside
 *     a convex quad, typically far from it);
 *   - no root gives a finite (alpha, beta) (a root on a collapsed edge that is
 *     not p itself).
 *
 * Worked numbers:
 *   unit square, p = (0.25, 0.75) -> (0.25, 0.75) exactly; p = (-0.125,
 *   1.0625) -> (-0.125, 1.0625) (extrapolated).
 *   K in 2D, p = (1.25, 0.75): e1 = (2, 0), e3 = (0, 1), g = (1, 1), h = p:
 *   k2 = -2, k1 = 0.5 - 2 = -1.5, k0 = 1.25, and -2 a^2 - 1.5 a + 1.25 = 0
 *   has roots 0.5 and -1.25. alpha = 0.5 gives w = (0.5, 1.5),
 *   h - alpha e1 = (0.25, 0.75) = 0.5 w, so (0.5, 0.5) is returned; the other
 *   root pairs with beta = -3: P(-1.25, -3) = p as well, but far outside.
 *   Kite (0,0) (1,0) (2,2) (0,1), p = (-1, -2): k2 = -1, k1 = 0, k0 = -1,
 *   k1^2 - 4 k0 k2 = -4 < 0: false.
 *
 * ACCURACY: the root of the quadratic is within about eps x cond of the
 * exact preimage of the given (rounded) inputs, cond = |J|_F (|e1| + |e3|) /
 * |det J| (up to ~50 on strongly skewed quads: 1.2e-6 in float). In the
 * float build a final Newton step on P(alpha, beta) = p, with the residual
 * evaluated in double, removes the factor cond: the float result is
 * correctly rounded. Measured: docs/NUMERICS.md, section "Bilinear
 * patches". */
bool uvt_bilinear_inverse(const uvt_vec2 corner[4], uvt_vec2 p, uvt_vec2 *ab);

/* Inverse bilinear of a point on (or near) a 3D quad: drops the coordinate
 * along which the quad's vector area (p2 - p0) x (p3 - p1) is largest (a
 * parallel projection, under which the patch projects onto the 2D patch of
 * the projected corners with the same (alpha, beta)) and calls
 * uvt_bilinear_inverse. A point off the patch is thus moved along that axis
 * onto it. Same return rules; also false when the quad's vector area and all
 * corner normals are zero. K, p = (1.25, 0.75, 0) -> (0.5, 0.5). */
bool uvt_quad_inverse(uvt_quad q, uvt_vec3 p, uvt_vec2 *ab);

/* Bilinear interpolation of per-vertex values with the weights of P,
 * v[0..3] at p0..p3 and ab = (alpha, beta), written as three lerps,
 *     lerp(lerp(v0, v1, alpha), lerp(v3, v2, alpha), beta),
 * a + t (b - a) each: a constant is reproduced exactly, and so are the corner
 * values at the corners (the four-weight sum (1-a)(1-b) v0 + ... is inexact
 * for a constant in about a third of the cases; docs/NUMERICS.md).
 *   uv = (0,0) (1,0) (1,1) (0,1) at (0.75, 0.25) -> (0.75, 0.25);
 *   values 1, 2, 4, 8 at (0.5, 0.5) -> 3.75, the mean;
 *   values 1, 2, 4, 8 at (0.25, 0.75): weights 0.1875, 0.0625, 0.1875,
 *   0.5625 -> 0.1875 + 0.125 + 0.75 + 4.5 = 5.5625. */
uvt_vec2 uvt_quad_interpolate_v2(uvt_vec2 ab, const uvt_vec2 v[4]);
uvt_vec3 uvt_quad_interpolate_v3(uvt_vec2 ab, const uvt_vec3 v[4]);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
