/* triangle_barycentric.c - from a ray to a texture coordinate on a triangle
 * (chapter section 15.2): intersect, read the hit's barycentric weights
 * (s, t, w), and blend the three vertices' (u, v) with them,
 *
 *     u_x = s u_0 + t u_1 + w u_2.
 *
 * Run it from the repository:
 *
 *   make examples && build/double/examples/triangle_barycentric
 *
 * (or build/float/... after `make REAL=float examples`, to see the same
 * numbers in single precision).
 */
#include <stdio.h>

#include <uvtrace.h>

int main(void)
{
    /* A triangle in the plane z = -2, counter-clockwise seen from +z (the
     * side the ray comes from), with a (u, v) at each vertex. */
    uvt_triangle tri = { { { 0, 0, -2 }, { 4, 0, -2 }, { 0, 4, -2 } } };
    uvt_vec2 uv0 = uvt_v2(UVT_R(0.1), UVT_R(0.2));
    uvt_vec2 uv1 = uvt_v2(UVT_R(0.9), UVT_R(0.3));
    uvt_vec2 uv2 = uvt_v2(UVT_R(0.4), UVT_R(0.8));

    /* A ray from <0 1 1> along <1 1 -3>: at t = 1 it is at <1 2 -2>. */
    uvt_ray ray = uvt_ray_make(uvt_v3(0, 1, 1), uvt_v3(1, 1, -3));
    uvt_hit hit;
    uvt_vec2 uv;

    /* The watertight test; only hits with 0 < t < 100 count. */
    if (!uvt_triangle_hit(tri, ray, 0, 100, &hit)) {
        printf("missed\n");
        return 1;
    }
    printf("hit at t = %g, point <%g %g %g>, normal <%g %g %g>\n", (double)hit.t, (double)hit.point.x,
           (double)hit.point.y, (double)hit.point.z, (double)hit.normal.x, (double)hit.normal.y,
           (double)hit.normal.z);

    /* <1 2 -2> = s p0 + t p1 + w p2 with t = 1/4 (x / 4), w = 1/2 (y / 4),
     * s = 1 - t - w = 1/4: expect (0.25, 0.25, 0.5). */
    printf("(s, t, w) = (%g, %g, %g)\n", (double)hit.coords.x, (double)hit.coords.y, (double)hit.coords.z);

    /* u = 0.25 * 0.1 + 0.25 * 0.9 + 0.5 * 0.4 = 0.45,
     * v = 0.25 * 0.2 + 0.25 * 0.3 + 0.5 * 0.8 = 0.525. */
    uv = uvt_triangle_interpolate_v2(hit.coords, uv0, uv1, uv2);
    printf("(u, v) = (%g, %g)\n", (double)uv.x, (double)uv.y);

    /* Moeller-Trumbore gives the same weights here (it differs only by
     * rounding, and at shared edges of a mesh, where it can let rays slip
     * through); and the point alone gives them back too. */
    if (uvt_triangle_hit_mt(tri, ray, 0, 100, &hit))
        printf("Moeller-Trumbore: (s, t, w) = (%g, %g, %g)\n", (double)hit.coords.x, (double)hit.coords.y,
               (double)hit.coords.z);
    if (uvt_triangle_barycentric(tri, uvt_v3(1, 2, -2), &hit.coords))
        printf("barycentric of <1 2 -2>: (%g, %g, %g)\n", (double)hit.coords.x, (double)hit.coords.y,
               (double)hit.coords.z);
    return 0;
}
