/* uvtrace/warp.h - the inverse-mapping image warp that opens the chapter:
 * for every output pixel (x, y), (u, v) = (U(x, y), V(x, y)) and
 * Out[x][y] = In[u][v].
 *
 * WHY INVERSE. People describe a warp forwards, from the input to the
 * output: x = X(u, v), y = Y(u, v) ("rotate by 30 degrees, scale by 2").
 * Pushing every input pixel forward leaves holes and overlaps in the output.
 * The chapter's algorithm runs the other way: it visits every output pixel
 * once and pulls its colour from the input through functions U, V that
 * exactly invert X, Y (u = U[X(u, v), Y(u, v)]). That supplies one colour
 * for every output pixel, guaranteed. So uvtrace asks you for the FORWARD
 * transform (uvt_affine, uvt_homography) and inverts it itself.
 *
 * COORDINATES. Both images use pixel coordinates, x to the right, y DOWN,
 * in pixels: pixel (i, j) covers [i, i+1) x [j, j+1) and its centre is
 * (i + 0.5, j + 0.5); (0, 0) is the top-left corner of the image and
 * (W, H) its bottom-right corner. For output pixel (i, j) uvt_warp calls
 *
 *     map(user, (i + 0.5, j + 0.5), &in_xy)
 *
 * and samples the input at in_xy in its pixel coordinates, which is the
 * texture-space sample at (u, v) = (x / W_in, 1 - y / H_in) (image.h's
 * CONVENTIONS 6; uvt_image_sample_px does it without rounding the division).
 * The sampler's filter and wrap modes apply: with UVT_WRAP_CLAMP the input's
 * edge pixels extend, with UVT_WRAP_REPEAT it tiles. A map that returns
 * false, or a non-finite in_xy, gives the background colour instead.
 *
 * FILTERED WARPS. A warp that shrinks its input has the aliasing of any
 * minified texture: an output pixel stands for many input pixels, but one
 * point sample picks one of them (a fine checker shrunk 4 times comes out
 * as moire, or as a solid colour with nearest). With a sampler filter of
 * UVT_FILTER_TRILINEAR or UVT_FILTER_EWA the warp builds a MIP pyramid of
 * the input (mip.h; with the sampler's wrap modes) and samples it over each
 * output pixel's footprint: the Jacobian of the inverse map,
 *     J = [d in / d x, d in / d y]   (input pixels per output pixel),
 * handed to uvt_mipmap_sample_px. The built-in maps give J analytically
 * (the *_jacobian maps below); for a plain user map, uvt_warp takes
 * central differences over one output pixel,
 *     d in / d x = map(x + 1/2, y) - map(x - 1/2, y),  likewise for y,
 * one-sided (2 (map(x + 1/2) - map(x))) where one side has no preimage, and
 * 0 on an axis where neither has one. Worked numbers: scale(0.25, 0.25) has
 * the inverse map 4 x, J = [4 0; 0 4]: 4 input pixels per output pixel,
 * MIP level 2, where the checker of 1-pixel squares is its mean grey.
 *
 * Worked numbers: translating by (+2, +1) (forward) shows input pixel (0, 0)
 * at output pixel (2, 1): output centre (2.5, 1.5) maps back to (0.5, 0.5).
 * Scaling by 2 about the origin: output centre (0.5, 0.5) maps back to
 * (0.25, 0.25), inside input pixel (0, 0); output pixels (0..1, 0..1) all
 * show input pixel (0, 0) with nearest.
 */
#ifndef UVTRACE_WARP_H
#define UVTRACE_WARP_H

#include "image.h"
#include "mip.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* An inverse map: output pixel position -> input pixel position. Returns
 * false where the output pixel has no preimage (it gets the background).
 * It is called exactly once per output pixel, in row order (row 0 first,
 * left to right), with out_xy the pixel's centre, from the calling thread. */
typedef bool (*uvt_inverse_map)(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy);

/* An inverse map that also gives its Jacobian: *in_xy as for
 * uvt_inverse_map, and jac->duv_dx = d in_xy / d x, jac->duv_dy =
 * d in_xy / d y at out_xy, in input pixels per output pixel (y down in
 * both images). Same return rule; *jac is read only when it returns true. */
typedef bool (*uvt_inverse_jacobian)(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac);

/* Fills every pixel of out (allocated by the caller, any size and channel
 * count) from in through map: out(i, j) = sample(in, map(i + 0.5, j + 0.5)),
 * or background where map returns false or a non-finite position. Colours
 * are stored with uvt_image_set, as many channels as out has (a 1-channel
 * out keeps the red value). Each output pixel is written exactly once.
 * With a TRILINEAR or EWA sampler, the footprint comes from central
 * differences of map (see FILTERED WARPS above): map is then called five
 * times per output pixel, at the centre and at +-1/2 pixel along x and y,
 * still from the calling thread and row by row.
 * Returns UVT_ERR_ARG, and writes nothing, when in or out is NULL or not a
 * valid image (NULL data, size < 1 or above UVT_IMAGE_MAX_DIM, channels not
 * in 1..4), when map is NULL, or when in and out share storage (the warp
 * cannot run in place); UVT_ERR_NOMEM, writing nothing, when a filtered
 * sampler's pyramid (4/3 of the input) cannot be allocated. */
uvt_status uvt_warp(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                    uvt_inverse_map map, void *user, uvt_color background);

/* uvt_warp with a map that supplies its own Jacobian: jacobian is called
 * once per output pixel (at its centre, row by row) and gives both the
 * position and the footprint. With a NEAREST or BILINEAR sampler the
 * Jacobian is ignored and the result equals uvt_warp's with the same
 * positions. Same failures as uvt_warp (jacobian NULL is UVT_ERR_ARG). */
uvt_status uvt_warp_jacobian(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                             uvt_inverse_jacobian jacobian, void *user, uvt_color background);

/* ------------------------------------------------------------------------
 * Affine maps: p' = A p + t, stored as the 2 x 3 matrix
 *     [ m[0][0] m[0][1] m[0][2] ]     x' = m00 x + m01 y + m02
 *     [ m[1][0] m[1][1] m[1][2] ]     y' = m10 x + m11 y + m12
 */
typedef struct uvt_affine {
    uvt_real m[2][3];
} uvt_affine;

uvt_affine uvt_affine_identity(void);

/* (x, y) -> (x + tx, y + ty). */
uvt_affine uvt_affine_translate(uvt_real tx, uvt_real ty);

/* (x, y) -> (sx x, sy y), about the origin (the image's top-left corner):
 * scale(2, 2) maps (3, 1) to (6, 2). */
uvt_affine uvt_affine_scale(uvt_real sx, uvt_real sy);

/* Rotation by angle radians about center, COUNTER-CLOCKWISE AS DISPLAYED
 * (y points down, so the matrix is [cos sin; -sin cos]):
 *     x' = cx + cos a (x - cx) + sin a (y - cy)
 *     y' = cy - sin a (x - cx) + cos a (y - cy)
 * rotate(pi/2, (0, 0)) maps (1, 0), right of the centre, to (0, -1), above
 * it on the screen. A sine or cosine smaller than UVT_REAL_EPSILON is set to
 * 0: the angle carries that much rounding (pi/2 in double is 6e-17 short),
 * and this way quarter turns are exact permutations of pixels. */
uvt_affine uvt_affine_rotate(uvt_real angle, uvt_vec2 center);

/* a after b: (a b)(p) = a(b(p)). rotate-about-c equals
 * translate(c) * rotate(angle, 0) * translate(-c). */
uvt_affine uvt_affine_mul(uvt_affine a, uvt_affine b);

/* A p + t: translate(2, 1) maps (0.5, 0.5) to (2.5, 1.5). */
uvt_vec2 uvt_affine_apply(uvt_affine a, uvt_vec2 p);

/* The inverse map: [A t]^-1 = [A^-1, -A^-1 t], with
 * A^-1 = [d -b; -c a] / (a d - b c). Returns false (and leaves *inv alone)
 * when A is singular: its determinant is not finite, or not larger than its
 * own rounding error, |a d - b c| <= 4 epsilon (|a d| + |b c|), which
 * catches scale(0, 1), [1 2; 2 4] and [1 1; 1 1+epsilon] (condition
 * number 4 / epsilon). Also false
 * when a result is not finite. inv may be NULL (then it only tests). */
bool uvt_affine_invert(uvt_affine a, uvt_affine *inv);

/* The affine inverse map for uvt_warp: user is a const uvt_affine * holding
 * the map from OUTPUT to INPUT positions (the result of uvt_affine_invert). */
bool uvt_affine_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy);

/* uvt_affine_map with its Jacobian, the constant linear part of the map:
 * jac = ((m00, m10), (m01, m11)), the images of the output's x and y steps.
 * The inverse of scale(0.25, 0.25) gives ((4, 0), (0, 4)). */
bool uvt_affine_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac);

/* uvt_warp through the inverse of forward (input -> output positions), with
 * the analytic Jacobian for filtered samplers (uvt_affine_map_jacobian).
 * UVT_ERR_ARG when forward is singular, or for uvt_warp's reasons. */
uvt_status uvt_warp_affine(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                           uvt_affine forward, uvt_color background);

/* ------------------------------------------------------------------------
 * Projective maps (homographies): (x, y) -> (X / w, Y / w) with
 *     [X Y w]^T = m [x y 1]^T.
 * A homography maps straight lines to straight lines: a rectangle to any
 * convex quad, the perspective view of a plane. m and s m (s != 0) are the
 * same map, but uvtrace keeps the sign: points with w <= 0 lie beyond the
 * horizon (behind the viewer) and have no image.
 */
typedef struct uvt_homography {
    uvt_real m[3][3];
} uvt_homography;

/* The same map as a homography: last row (0, 0, 1). */
uvt_homography uvt_homography_from_affine(uvt_affine a);

/* (X / w, Y / w) into *out (may be NULL). False, and *out untouched, when
 * w <= 0 or w, X / w, Y / w are not finite. */
bool uvt_homography_apply(uvt_homography h, uvt_vec2 p, uvt_vec2 *out);

/* The exact inverse m^-1 = adj(m) / det(m): not rescaled, so w keeps its
 * sign through the round trip (a point with w > 0 under h maps back with
 * w = 1 / w_h > 0). False when det is not finite or not larger than its
 * rounding error bound, 8 epsilon times the sum of the six products'
 * magnitudes, or when a result is not finite. inv may be NULL. */
bool uvt_homography_invert(uvt_homography h, uvt_homography *inv);

/* The homography mapping src[k] to dst[k], k = 0..3. Method: both point
 * sets are normalized (Hartley 1997: centroid to the origin, mean distance
 * to sqrt 2), the 8 x 8 linear system
 *     h00 x + h01 y + h02 - h20 x X - h21 y X = X
 *     h10 x + h11 y + h12 - h20 x Y - h21 y Y = Y     (h22 = 1)
 * is solved by Gaussian elimination with partial pivoting, and the
 * normalizations are undone. h22 = 1 in the normalized frame means w = 1 at
 * the centroid of src: the result has w(centroid of src) = 1, and an affine
 * correspondence gives last row (0, 0, 1) up to rounding. Worked numbers:
 * the unit square (0,0) (1,0) (1,1) (0,1) to (0,0) (2,0) (2,2) (0,2) gives
 * m = [2 0 0; 0 2 0; 0 0 1].
 * Returns false (and leaves *h alone) for degenerate configurations: a
 * non-finite coordinate, three collinear points (or coincident points) in
 * src or dst (a pivot below 256 epsilon times the matrix's largest entry),
 * and correspondences no homography realizes with w > 0 at all four src
 * points, such as a convex src and a self-intersecting dst. */
bool uvt_homography_from_points(const uvt_vec2 src[4], const uvt_vec2 dst[4], uvt_homography *h);

/* The projective inverse map for uvt_warp: user is a const uvt_homography *
 * from OUTPUT to INPUT positions (uvt_homography_invert of the forward one).
 * False where w <= 0 or the result is not finite. */
bool uvt_homography_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy);

/* uvt_homography_map with its Jacobian. For (X, Y, w) = m (x, y, 1) and
 * p = (X / w, Y / w), the quotient rule gives
 *     d p / d x = ((m00 - p.x m20) / w, (m10 - p.y m20) / w),
 *     d p / d y = ((m01 - p.x m21) / w, (m11 - p.y m21) / w):
 * the footprint grows as 1 / w towards the horizon (w -> 0). For an affine
 * m (last row 0 0 1) it is the affine Jacobian. Same return rule as
 * uvt_homography_map. */
bool uvt_homography_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac);

/* uvt_warp through the inverse of forward (input -> output positions), with
 * the analytic Jacobian for filtered samplers.
 * UVT_ERR_ARG when forward is singular, or for uvt_warp's reasons. */
uvt_status uvt_warp_homography(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                               uvt_homography forward, uvt_color background);

/* ------------------------------------------------------------------------
 * Quadrilaterals (bilinear, CONVENTIONS 5): a quad of four pixel positions
 * p0 = P(0,0), p1 = P(1,0), p2 = P(1,1), p3 = P(0,1),
 *     P(a, b) = (1-a)(1-b) p0 + a(1-b) p1 + a b p2 + (1-a) b p3,
 * stands for a rectangle of the other image, a along its x (left to right),
 * b along its y (top to bottom). So p0 goes with the rectangle's top-left
 * corner, p1 top-right, p2 bottom-right, p3 bottom-left: list the quad
 * clockwise as displayed, starting at the corner that should be top-left,
 * and the picture is neither flipped nor turned. Unlike a homography, a
 * bilinear quad keeps equal steps along each edge equal (it does not
 * foreshorten); its inner lines of constant a or b are straight, but the
 * diagonals curve.
 */
typedef struct uvt_quad_warp {
    uvt_vec2 corner[4]; /* p0..p3, in pixels of the image the quad is in */
    uvt_real width;     /* size of the rectangle's image, in pixels */
    uvt_real height;
} uvt_quad_warp;

/* QUAD-TO-RECTANGLE ("unwarp", e.g. straighten a photographed page): the
 * output rectangle shows the input region bounded by the quad. user is a
 * const uvt_quad_warp * with corner[] in INPUT pixels and width, height
 * the OUTPUT size. Output position (x, y) -> (a, b) = (x / width,
 * y / height) -> in_xy = P(a, b), evaluated as
 *     top = p0 + (p1 - p0) x / width,  bottom = p3 + (p2 - p3) x / width,
 *     P   = top + (bottom - top) y / height
 * (the division last, so that when the quad is the input's full rectangle
 * (0,0) (W,0) (W,H) (0,H) and the output is W x H, P is exactly (x, y) and
 * the warp is the identity). Always true for finite results.
 * Worked numbers: corners (10,10) (30,10) (30,20) (10,20) and a 4 x 2
 * output: output centre (0.5, 0.5) -> (a, b) = (0.125, 0.25) -> (12.5, 12.5). */
bool uvt_quad_to_rect_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy);

/* RECTANGLE-TO-QUAD ("paste", e.g. put a poster onto a wall): the whole
 * input image appears inside the quad of the output. user is a const
 * uvt_quad_warp * with corner[] in OUTPUT pixels and width, height the
 * INPUT size. Output position p -> (a, b) with P(a, b) = p, by
 * uvt_bilinear_inverse (quad.h) -> in_xy = (a width, b height). False
 * outside the quad: no (a, b) in [0, 1]^2 (a margin of 16 epsilon is
 * allowed, so an edge through a pixel centre keeps its pixels whatever the
 * rounding), or a degenerate quad. */
bool uvt_rect_to_quad_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy);

/* The two quad maps with their Jacobians (same user, same results).
 * Quad-to-rectangle differentiates P(a, b) with a = x / width,
 * b = y / height:
 *     d P / d x = ((1 - b)(p1 - p0) + b (p2 - p3)) / width,
 *     d P / d y = ((1 - a)(p3 - p0) + a (p2 - p1)) / height.
 * Rectangle-to-quad inverts the patch's 2 x 2 derivative [dP/da dP/db] at
 * the (a, b) found and scales by the input size: d in / d out =
 * diag(width, height) [dP/da dP/db]^-1; where that matrix is singular (a
 * collapsed edge) the Jacobian is non-finite, and the lookup falls back to
 * bilinear (mip.h). Worked numbers: quad-to-rect of the corners (10,10)
 * (30,10) (30,20) (10,20) onto 4 x 2 pixels: J = ((5, 0), (0, 5)). */
bool uvt_quad_to_rect_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac);
bool uvt_rect_to_quad_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac);

/* uvt_warp with the quad maps: quad[] in input pixels (quad-to-rect, the
 * whole out shows the region) or in output pixels (rect-to-quad, the rest
 * of out gets the background). UVT_ERR_ARG when quad is NULL, or for
 * uvt_warp's reasons. */
uvt_status uvt_warp_quad_to_rect(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                                 const uvt_vec2 quad[4], uvt_color background);
uvt_status uvt_warp_rect_to_quad(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                                 const uvt_vec2 quad[4], uvt_color background);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
