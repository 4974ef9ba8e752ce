/* quad_bilinear.c - texture coordinates on a quadrilateral, both ways.
 *
 * Shows the end of the chapter's section 15.2 on a non-planar, skewed quad:
 *   1. a ray hits the quad as a bilinear patch and reports its patch
 *      coordinates (alpha, beta);
 *   2. the per-vertex (u, v) are interpolated with the same bilinear weights;
 *   3. the inverse map: given a point of the quad, find (alpha, beta) again,
 *      the step an image warp does for every output pixel.
 *
 * Run:  make examples && build/double/examples/quad_bilinear
 */
#include <stdio.h>

#include "uvtrace/quad.h"

int main(void)
{
    /* Corners in OBJ face order: p0 = P(0,0), p1 = P(1,0), p2 = P(1,1),
     * p3 = P(0,1). p2 is lifted 0.5 out of the z = 0 plane, so this is a
     * gently curved saddle, not two flat triangles. */
    uvt_quad q = { { { 0, 0, 0 }, { 2, 0, 0 }, { 3, 2, UVT_R(0.5) }, { 0, 1, 0 } } };

    /* Per-vertex texture coordinates: the whole texture, stretched over the
     * quad (texture space: (0, 0) bottom-left, (1, 1) top-right). */
    uvt_vec2 uv[4] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };

    /* A camera ray looking straight down at the point above (1.25, 0.75). */
    uvt_ray ray = uvt_ray_make(uvt_v3(UVT_R(1.25), UVT_R(0.75), 5), uvt_v3(0, 0, -1));
    uvt_hit hit;
    uvt_vec2 ab, tex, back;

    if (!uvt_quad_hit(q, ray, 0, 100, &hit)) {
        printf("the ray missed the quad\n");
        return 1;
    }
    ab = uvt_v2(hit.coords.x, hit.coords.y);
    printf("ray hit at t = %.6f, point (%.6f, %.6f, %.6f)\n", (double)hit.t, (double)hit.point.x,
           (double)hit.point.y, (double)hit.point.z);
    printf("  patch coordinates (alpha, beta) = (%.6f, %.6f)\n", (double)ab.x, (double)ab.y);
    printf("  normal (%.6f, %.6f, %.6f)\n", (double)hit.normal.x, (double)hit.normal.y,
           (double)hit.normal.z);

    /* (u, v) = lerp(lerp(uv0, uv1, alpha), lerp(uv3, uv2, alpha), beta). With
     * these corner values (u, v) equals (alpha, beta); any other per-vertex
     * values (an atlas tile, a rotated texture) go through the same call. */
    tex = uvt_quad_interpolate_v2(ab, uv);
    printf("  interpolated texture coordinates (u, v) = (%.6f, %.6f)\n", (double)tex.x, (double)tex.y);

    /* The inverse: the hit point back to (alpha, beta). A warp would call
     * this for each output pixel and then sample the texture at the result;
     * for a point outside the quad it extrapolates, so test the range. */
    if (!uvt_quad_inverse(q, hit.point, &back)) {
        printf("no inverse (degenerate quad)\n");
        return 1;
    }
    printf("inverse bilinear of the hit point: (alpha, beta) = (%.6f, %.6f)%s\n", (double)back.x,
           (double)back.y,
           back.x >= 0 && back.x <= 1 && back.y >= 0 && back.y <= 1 ? ", inside the quad" : ", outside");

    /* And a point of the flat footprint given in 2D, just past the p1-p2 edge. */
    {
        uvt_vec2 corner[4] = { { 0, 0 }, { 2, 0 }, { 3, 2 }, { 0, 1 } };
        uvt_vec2 p = uvt_v2(UVT_R(2.6), UVT_R(1.0));
        if (uvt_bilinear_inverse(corner, p, &back))
            printf("2D inverse of (2.6, 1.0): (alpha, beta) = (%.6f, %.6f), just outside (alpha > 1)\n",
                   (double)back.x, (double)back.y);
    }
    return 0;
}
