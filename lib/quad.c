/* quad.c - quadrilaterals as bilinear patches: ray-patch intersection after
 * Reshetov, "Cool Patches: A Geometric Approach to Ray/Bilinear Patch
 * Intersections", Ray Tracing Gems (2019), ch. 8; the inverse bilinear map
 * p -> (alpha, beta); and bilinear interpolation of per-vertex values
 * (chapter section 15.2, last paragraph).
 *
 * The derivations and the error analysis are in include/uvtrace/quad.h; the
 * hit test itself is in bilinear.h, split for the BVH.
 */
#include <math.h>

#include "bilinear.h"
#include "robust.h"
#include "uvtrace/quad.h"

static bool corner_flat2(uvt_vec2 a, uvt_vec2 b)
{
    const uvt_real k = 16 * UVT_REAL_EPSILON;
    uvt_real n = uvt_v2_cross(a, b);
    return n * n <= (k * k) * uvt_v2_dot(a, a) * uvt_v2_dot(b, b);
}

/* The two halves of bilinear.h: what depends on the corners alone, then
 * the ray's part. The BVH calls the same two (the first at build time). */
bool uvt_quad_hit(uvt_quad q, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 p[4];
    uvt__bl_cand c;
    bool mirror = false;

    if (!uvt__bl_prepare(q, p, &mirror)) return false;
    if (!uvt_v3_is_finite(ray.origin) || !uvt_v3_is_finite(ray.dir)) return false;
    if (!uvt__bl_test(p, ray.origin, ray.dir, tmin, tmax, &c)) return false;
    if (hit) uvt__bl_record(ray, &c, mirror, hit);
    return true;
}

uvt_vec3 uvt_quad_point(uvt_quad q, uvt_real alpha, uvt_real beta)
{
    return uvt_v3_lerp(uvt_v3_lerp(q.p[0], q.p[1], alpha), uvt_v3_lerp(q.p[3], q.p[2], alpha),
                       beta);
}

/* Distance (L-infinity) from (a, b) to the unit square; 0 inside. */
static uvt_real square_distance(uvt_real a, uvt_real b)
{
    uvt_real dist = 0;
    if (-a > dist) dist = -a;
    if (a - 1 > dist) dist = a - 1;
    if (-b > dist) dist = -b;
    if (b - 1 > dist) dist = b - 1;
    return dist;
}

/* The inverse's last step, in the float build: Newton on
 * F(a, b) = a e1 + b e3 + a b g - h = 0 with F evaluated in double, where the
 * corner differences and the products of float inputs are exact. The
 * quadratic's root is accurate to a few eps times the condition number of
 * the map (skewed quads: up to ~50, so 1.2e-6 in float); one or two steps
 * against a residual computed more precisely than the inputs bring it to
 * about half an ulp of (alpha, beta) whatever the conditioning. A step is
 * kept only if it shrinks |F|, so near the fold of the map (where the
 * Jacobian vanishes and Newton could jump) the root is left as it was.
 * The double build does without it: there the root is already within
 * 2e-15 on the same cases, and a long double residual cost about nine
 * times the whole inverse (make bench). */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define QUAD_REFINE 1
typedef double quad_wide;
#else
#define QUAD_REFINE 0
typedef uvt_real quad_wide;
#endif

static quad_wide wide_abs(quad_wide x) { return x < 0 ? -x : x; }

static void refine_inverse(const uvt_vec2 corner[4], uvt_vec2 p, uvt_real *alpha, uvt_real *beta)
{
    const quad_wide x0 = corner[0].x, y0 = corner[0].y;
    const quad_wide e1x = (quad_wide)corner[1].x - x0, e1y = (quad_wide)corner[1].y - y0;
    const quad_wide e3x = (quad_wide)corner[3].x - x0, e3y = (quad_wide)corner[3].y - y0;
    const quad_wide gx = ((quad_wide)corner[2].x - corner[3].x) - e1x;
    const quad_wide gy = ((quad_wide)corner[2].y - corner[3].y) - e1y;
    const quad_wide hx = (quad_wide)p.x - x0, hy = (quad_wide)p.y - y0;
    quad_wide a = *alpha, b = *beta;
    quad_wide fx = a * e1x + b * e3x + a * b * gx - hx;
    quad_wide fy = a * e1y + b * e3y + a * b * gy - hy;
    int step;
    for (step = 0; step < 2; step++) {
        quad_wide j00 = e1x + b * gx, j01 = e3x + a * gx;
        quad_wide j10 = e1y + b * gy, j11 = e3y + a * gy;
        quad_wide det = j00 * j11 - j01 * j10, na, nb, nx, ny;
        if (fx == 0 && fy == 0) break;
        if (!(det != 0)) break;
        na = a - (fx * j11 - fy * j01) / det;
        nb = b - (j00 * fy - j10 * fx) / det;
        if (!(na - na == 0) || !(nb - nb == 0)) break;
        nx = na * e1x + nb * e3x + na * nb * gx - hx;
        ny = na * e1y + nb * e3y + na * nb * gy - hy;
        if (!(wide_abs(nx) + wide_abs(ny) < wide_abs(fx) + wide_abs(fy))) break;
        a = na;
        b = nb;
        fx = nx;
        fy = ny;
    }
    *alpha = (uvt_real)a;
    *beta = (uvt_real)b;
}

bool uvt_bilinear_inverse(const uvt_vec2 corner[4], uvt_vec2 p, uvt_vec2 *ab)
{
    uvt_vec2 e1, e3, e23, e12, g, h;
    uvt_real k0, k1, k2, roots[2];
    uvt_real best_a = 0, best_b = 0, best_dist = 0;
    bool found = false;
    int i, n;

    if (!corner) return false;
    for (i = 0; i < 4; i++)
        if (!uvt_v2_is_finite(corner[i])) return false;
    if (!uvt_v2_is_finite(p)) return false;

    /* Relative to p0 (differences of nearby coordinates are exact, so a quad
     * far from the origin loses nothing here):
     *     h = p - p0 = alpha e1 + beta e3 + alpha beta g,
     * e1 = p1 - p0, e3 = p3 - p0, g = (p2 - p3) - (p1 - p0). */
    e1 = uvt_v2_sub(corner[1], corner[0]);
    e3 = uvt_v2_sub(corner[3], corner[0]);
    e23 = uvt_v2_sub(corner[2], corner[3]);
    e12 = uvt_v2_sub(corner[2], corner[1]);
    g = uvt_v2_sub(e23, e1);
    h = uvt_v2_sub(p, corner[0]);

    /* The Jacobian cross(dP/dalpha, dP/dbeta) is affine in (alpha, beta);
     * zero at all four corners means zero everywhere: a quad collapsed to a
     * line or a point, for which no inverse exists. */
    if (corner_flat2(e1, e3) && corner_flat2(e1, e12) && corner_flat2(e23, e3) &&
        corner_flat2(e23, e12))
        return false;

    /* h - alpha e1 = beta (e3 + alpha g): the two sides are parallel, so
     *     cross(h - alpha e1, e3 + alpha g) = 0
     *     k2 alpha^2 + k1 alpha + k0 = 0,
     *     k2 = cross(g, e1), k1 = cross(h, g) - cross(e1, e3), k0 = cross(h, e3).
     * For a parallelogram g = 0 and k2 = 0 exactly: uvt__bl_quadratic then
     * returns the single root -k0 / k1, Cramer's rule, with no threshold. */
    k2 = uvt_v2_cross(g, e1);
    k1 = uvt_v2_cross(h, g) - uvt_v2_cross(e1, e3);
    k0 = uvt_v2_cross(h, e3);
    n = uvt__bl_quadratic(k0, k1, k2, roots);
    if (n == 0 && k0 == 0 && k1 == 0 && k2 == 0) {
        /* Every alpha satisfies the equation (p sits on a collapsed edge of a
         * quad that is otherwise not degenerate): take alpha = 0. */
        roots[0] = 0;
        n = 1;
    }
    for (i = 0; i < n; i++) {
        uvt_real a = roots[i], b, ww, dist;
        uvt_vec2 w, r;
        /* beta from h - alpha e1 = beta w by least squares (projection on w,
         * w = dP/dbeta at this alpha). w = 0 is a collapsed edge: the
         * quadratic has the root there whatever p is, and it is a preimage
         * only when p is the edge's point itself (then take beta = 0). */
        w = uvt_v2_add(e3, uvt_v2_scale(g, a));
        r = uvt_v2_sub(h, uvt_v2_scale(e1, a));
        ww = uvt_v2_dot(w, w);
        if (ww > 0)
            b = uvt_v2_dot(r, w) / ww;
        else if (r.x == 0 && r.y == 0)
            b = 0;
        else
            continue;
        if (!uvt_real_is_finite(a) || !uvt_real_is_finite(b)) continue;
        dist = square_distance(a, b);
        if (!found || dist < best_dist) {
            found = true;
            best_a = a;
            best_b = b;
            best_dist = dist;
        }
    }
    if (!found) return false;
    if (QUAD_REFINE) refine_inverse(corner, p, &best_a, &best_b);
    if (ab) *ab = uvt_v2(best_a, best_b);
    return true;
}

bool uvt_quad_inverse(uvt_quad q, uvt_vec3 p, uvt_vec2 *ab)
{
    uvt_vec3 nrm, c;
    uvt_vec2 flat[4], pp;
    int axis, i;

    for (i = 0; i < 4; i++)
        if (!uvt_v3_is_finite(q.p[i])) return false;
    if (!uvt_v3_is_finite(p)) return false;

    /* The patch's vector area, the mean of dP/dalpha x dP/dbeta over the unit
     * square, is half the cross product of the diagonals. Dropping its largest
     * component is a parallel projection, which maps the patch to the 2D
     * bilinear patch of the projected corners with the same (alpha, beta).
     * Should the diagonals be parallel (a bow tie), the largest corner
     * normal stands in. */
    nrm = uvt_v3_cross(uvt_v3_sub(q.p[2], q.p[0]), uvt_v3_sub(q.p[3], q.p[1]));
    if (uvt_v3_is_zero(nrm)) {
        uvt_vec3 cn[4];
        cn[0] = uvt_v3_cross(uvt_v3_sub(q.p[1], q.p[0]), uvt_v3_sub(q.p[3], q.p[0]));
        cn[1] = uvt_v3_cross(uvt_v3_sub(q.p[1], q.p[0]), uvt_v3_sub(q.p[2], q.p[1]));
        cn[2] = uvt_v3_cross(uvt_v3_sub(q.p[2], q.p[3]), uvt_v3_sub(q.p[2], q.p[1]));
        cn[3] = uvt_v3_cross(uvt_v3_sub(q.p[2], q.p[3]), uvt_v3_sub(q.p[3], q.p[0]));
        for (i = 0; i < 4; i++)
            if (uvt_v3_length2(cn[i]) > uvt_v3_length2(nrm)) nrm = cn[i];
        if (uvt_v3_is_zero(nrm)) return false;
    }
    axis = uvt_v3_max_dim(nrm);
    for (i = 0; i < 4; i++) {
        c = q.p[i];
        flat[i] = axis == 0 ? uvt_v2(c.y, c.z) : axis == 1 ? uvt_v2(c.z, c.x) : uvt_v2(c.x, c.y);
    }
    pp = axis == 0 ? uvt_v2(p.y, p.z) : axis == 1 ? uvt_v2(p.z, p.x) : uvt_v2(p.x, p.y);
    return uvt_bilinear_inverse(flat, pp, ab);
}

uvt_vec2 uvt_quad_interpolate_v2(uvt_vec2 ab, const uvt_vec2 v[4])
{
    return uvt_v2_lerp(uvt_v2_lerp(v[0], v[1], ab.x), uvt_v2_lerp(v[3], v[2], ab.x), ab.y);
}

uvt_vec3 uvt_quad_interpolate_v3(uvt_vec2 ab, const uvt_vec3 v[4])
{
    return uvt_v3_lerp(uvt_v3_lerp(v[0], v[1], ab.x), uvt_v3_lerp(v[3], v[2], ab.x), ab.y);
}

/* ---- Which quads are patches (quad.h) ------------------------------------ */

typedef struct quad_d3 {
    double x, y, z;
} quad_d3;

static quad_d3 d3_sub(uvt_vec3 a, uvt_vec3 b)
{
    quad_d3 r;
    r.x = (double)a.x - b.x;
    r.y = (double)a.y - b.y;
    r.z = (double)a.z - b.z;
    return r;
}

static quad_d3 d3_cross(quad_d3 a, quad_d3 b)
{
    quad_d3 r;
    r.x = a.y * b.z - a.z * b.y;
    r.y = a.z * b.x - a.x * b.z;
    r.z = a.x * b.y - a.y * b.x;
    return r;
}

static double d3_dot(quad_d3 a, quad_d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

uvt_quad_shape uvt_quad_classify(uvt_quad q, int *corner, uvt_real *tau)
{
    double px[4], py[4], big = 0, m = 0, det, len;
    quad_d3 nrm[5], n;
    int o[4], pos = 0, neg = 0, k, axis, best = 0;
    for (k = 0; k < 4; k++) {
        if (!uvt_v3_is_finite(q.p[k])) return UVT_QUAD_PATCH;
        if (fabs((double)q.p[k].x) > m) m = fabs((double)q.p[k].x);
        if (fabs((double)q.p[k].y) > m) m = fabs((double)q.p[k].y);
        if (fabs((double)q.p[k].z) > m) m = fabs((double)q.p[k].z);
    }
    /* The vector area and the four corner normals (next - p) x (prev - p);
     * the longest stands for the plane's normal. */
    nrm[4] = d3_cross(d3_sub(q.p[2], q.p[0]), d3_sub(q.p[3], q.p[1]));
    for (k = 0; k < 4; k++)
        nrm[k] = d3_cross(d3_sub(q.p[(k + 1) & 3], q.p[k]), d3_sub(q.p[(k + 3) & 3], q.p[k]));
    for (k = 0; k < 5; k++)
        if (d3_dot(nrm[k], nrm[k]) > big) big = d3_dot(nrm[k], nrm[k]), best = k;
    if (!(big > 0)) return UVT_QUAD_PATCH; /* collapsed to a line or a point */
    n = nrm[best];
    len = sqrt(big);
    det = d3_dot(d3_sub(q.p[1], q.p[0]),
                 d3_cross(d3_sub(q.p[2], q.p[0]), d3_sub(q.p[3], q.p[0])));
    if (!(fabs(det) <= 64 * (double)UVT_REAL_EPSILON * m * len)) return UVT_QUAD_PATCH;
    axis = fabs(n.x) >= fabs(n.y) && fabs(n.x) >= fabs(n.z) ? 0 : fabs(n.y) >= fabs(n.z) ? 1 : 2;
    for (k = 0; k < 4; k++) {
        uvt_vec3 c = q.p[k];
        px[k] = axis == 0 ? c.y : axis == 1 ? c.z : c.x;
        py[k] = axis == 0 ? c.z : axis == 1 ? c.x : c.y;
    }
    for (k = 0; k < 4; k++) {
        int a = (k + 3) & 3, b = (k + 1) & 3;
        o[k] = uvt__orient2d(px[a], py[a], px[k], py[k], px[b], py[b]);
        pos += o[k] > 0;
        neg += o[k] < 0;
    }
    if (!pos || !neg) return UVT_QUAD_PATCH;
    if ((pos == 1 && neg >= 2) || (neg == 1 && pos >= 2)) {
        int odd = pos == 1 ? 1 : -1;
        for (k = 0; k < 4 && o[k] != odd; k++) {
        }
        if (corner) *corner = k;
        return UVT_QUAD_DART;
    }
    if (pos == 2 && neg == 2) {
        int a, b, c, d;
        double ex, ey, fx, fy, den, t;
        k = o[0] == o[1] ? 0 : o[1] == o[2] ? 1 : -1;
        if (k < 0) return UVT_QUAD_PATCH;
        /* X on p_k+1 p_k+2 and on p_k+3 p_k:
         * tau = cross(p_k+3 - p_k+1, p_k - p_k+3) / cross(p_k+2 - p_k+1, p_k - p_k+3). */
        a = (k + 1) & 3, b = (k + 2) & 3, c = (k + 3) & 3, d = k;
        ex = px[b] - px[a], ey = py[b] - py[a];
        fx = px[d] - px[c], fy = py[d] - py[c];
        den = ex * fy - ey * fx;
        t = den != 0 ? ((px[c] - px[a]) * fy - (py[c] - py[a]) * fx) / den : 0.5;
        if (!(t >= 0)) t = 0;
        if (t > 1) t = 1;
        if (corner) *corner = k;
        if (tau) *tau = (uvt_real)t;
        return UVT_QUAD_BOWTIE;
    }
    return UVT_QUAD_PATCH;
}
