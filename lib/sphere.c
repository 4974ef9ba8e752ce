/* sphere.c - ray-sphere intersection (robust and textbook) and the sphere
 * map of chapter 15.1 (forward x(theta, phi) and inverse p -> (u, v)).
 *
 * The robust test follows Haines, Guenther and Akenine-Moeller, "Precision
 * Improvements for Ray/Sphere Intersection", Ray Tracing Gems (2019), ch. 7,
 * plus error-free products (fused multiply-add) for f.f - r^2 and f.d; the
 * error analysis is in include/uvtrace/sphere.h and docs/NUMERICS.md.
 */
#include <math.h>

#include "uvtrace/sphere.h"

/* The magnitudes of f, r and d for which the robust test needs no scaling:
 * fourth powers stay within 2^+-96 (float) or 2^+-960 (double). */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define UVT__SAFE_LO 0x1p-24f
#define UVT__SAFE_HI 0x1p24f
#else
#define UVT__SAFE_LO 0x1p-240
#define UVT__SAFE_HI 0x1p240
#endif

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define uvt__frexp frexpf
#define uvt__ldexp ldexpf
#define uvt__hypot hypotf
#else
#define uvt__frexp frexp
#define uvt__ldexp ldexp
#define uvt__hypot hypot
#endif

/* ---- error-free transformations (Ogita, Rump, Oishi, "Accurate sum and dot
 * product", SIAM J. Sci. Comput. 26, 2005). With round-to-nearest and no
 * contraction, a * b = *hi + *lo and a + b = *hi + *lo exactly. */

static void two_prod(uvt_real a, uvt_real b, uvt_real *hi, uvt_real *lo)
{
    *hi = a * b;
    *lo = uvt_fma(a, b, -*hi);
}

/* Knuth's TwoSum: no condition on the magnitudes of a and b. */
static void two_sum(uvt_real a, uvt_real b, uvt_real *hi, uvt_real *lo)
{
    uvt_real s = a + b;
    uvt_real bb = s - a;
    *hi = s;
    *lo = (a - (s - bb)) + (b - bb);
}

/* Sum2 of four terms given as hi/lo pairs: about as accurate as if computed
 * in twice the working precision and then rounded. */
static uvt_real sum4_accurate(const uvt_real hi[4], const uvt_real lo[4])
{
    uvt_real s = hi[0], err = lo[0], e;
    int i;
    for (i = 1; i < 4; i++) {
        two_sum(s, hi[i], &s, &e);
        err += e + lo[i];
    }
    return s + err;
}

/* The k with m 2^-k in [0.5, 1). Scaling by a power of two is exact, so it
 * changes no rounding and only keeps squares away from overflow and
 * underflow. */
static int scale_exponent(uvt_real m)
{
    int e = 0;
    (void)uvt__frexp(m, &e);
    return e;
}

/* The largest |component|. */
static uvt_real max3(uvt_vec3 v)
{
    uvt_real m = uvt_abs(v.x);
    if (uvt_abs(v.y) > m) m = uvt_abs(v.y);
    if (uvt_abs(v.z) > m) m = uvt_abs(v.z);
    return m;
}

static bool inputs_ok(uvt_sphere s, uvt_ray ray)
{
    return uvt_v3_is_finite(s.center) && uvt_real_is_finite(s.radius) && s.radius > 0 &&
           uvt_v3_is_finite(ray.origin) && uvt_v3_is_finite(ray.dir) && !uvt_v3_is_zero(ray.dir);
}

/* ---- the inverse map, from a direction (dx, dy, dz) out of the centre ---- */

static uvt_vec2 uv_from_dir(uvt_real dx, uvt_real dy, uvt_real dz)
{
    uvt_real u, v, phi;
    if (!uvt_real_is_finite(dx) || !uvt_real_is_finite(dy) || !uvt_real_is_finite(dz) ||
        (dx == 0 && dy == 0 && dz == 0))
        return uvt_v2(UVT_R(0.5), UVT_R(0.5));
    if (dx == 0 && dz == 0) {
        u = UVT_R(0.5); /* a pole: theta is undefined, CONVENTIONS item 3 */
    } else {
        /* theta = atan2(-dz, dx) in [-pi, pi]; u = (theta + pi) / 2 pi.
         * On the seam (dx < 0, dz = +-0) theta is -pi or +pi: u = 0 or 1,
         * and 1 (or anything that rounds to 1 just below the seam) is
         * folded to 0 so that u is in [0, 1). */
        uvt_real theta = uvt_atan2(-dz, dx);
        u = (theta + UVT_PI) / (2 * UVT_PI);
        if (!(u < 1) || !(u >= 0)) u = 0;
    }
    /* phi = atan2(sqrt(dx^2 + dz^2), -dy): both arguments are computed to a
     * relative error of an ulp or so and atan2 is well-conditioned in each,
     * so phi has a small relative error even a hair from a pole, where the
     * chapter's acos(-dy / r) has none left. hypot neither overflows nor
     * underflows. */
    phi = uvt_atan2(uvt__hypot(dx, dz), -dy);
    v = phi / UVT_PI;
    if (v > 1) v = 1;
    if (!(v >= 0)) v = 0;
    return uvt_v2(u, v);
}

uvt_vec2 uvt_sphere_uv(uvt_sphere s, uvt_vec3 p)
{
    if (!uvt_v3_is_finite(s.center)) return uvt_v2(UVT_R(0.5), UVT_R(0.5));
    return uv_from_dir(p.x - s.center.x, p.y - s.center.y, p.z - s.center.z);
}

uvt_vec2 uvt_sphere_uv_chapter(uvt_sphere s, uvt_vec3 p)
{
    uvt_real theta, u, arg, phi, v;
    if (!uvt_v3_is_finite(s.center) || !uvt_v3_is_finite(p) || !uvt_real_is_finite(s.radius) ||
        !(s.radius > 0))
        return uvt_v2(UVT_R(0.5), UVT_R(0.5));
    /* Chapter 15.1, literally. */
    theta = uvt_atan2(-(p.z - s.center.z), p.x - s.center.x);
    u = (theta + UVT_PI) / (2 * UVT_PI);
    arg = -(p.y - s.center.y) / s.radius;
    if (arg > 1) arg = 1; /* a point a rounding error off the sphere */
    if (arg < -1) arg = -1;
    phi = uvt_acos(arg);
    v = phi / UVT_PI;
    return uvt_v2(u, v);
}

uvt_vec3 uvt_sphere_point(uvt_sphere s, uvt_real theta, uvt_real phi)
{
    uvt_real sp = uvt_sin(phi);
    uvt_vec3 x = uvt_v3(uvt_cos(theta) * sp, -uvt_cos(phi), -uvt_sin(theta) * sp);
    return uvt_v3_add(s.center, uvt_v3_scale(x, s.radius));
}

/* ---- the robust ray-sphere test ---- */

/* A quick, certain miss, before the accurate test below (which spends its
 * compensated products on every ray). The squared distance from the centre
 * to the ray's line is |g|^2 = f.f - (f.d)^2 / d.d; computed plainly it is
 * off by at most about 13 eps (f.f), the accurate test's own discriminant
 * by a few eps (f.f + r^2). So where r^2 - |g|^2, computed plainly, is
 * below -1024 eps (f.f + r^2), the exact discriminant is negative by far
 * more than either error and the accurate test reports a miss too: the
 * early return changes no result, only the time of a miss (the demo's
 * globe: 543 instructions per miss before, about 30 now). Called on the
 * scaled f, d, r, whose magnitudes lie in [2^-24, 2^24] (float) or
 * [2^-240, 2^240] (double): no square overflows, and the margin stays far
 * above any underflow. */
static bool surely_misses(uvt_vec3 f, uvt_vec3 d, uvt_real r)
{
    const uvt_real a = uvt_v3_dot(d, d), b = uvt_v3_dot(f, d), ff = uvt_v3_dot(f, f), rr = r * r;
    return rr - (ff - b * (b / a)) < -1024 * UVT_REAL_EPSILON * (ff + rr);
}

bool uvt_sphere_hit(uvt_sphere s, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 f, d, g, n;
    uvt_real r, a, beta, c, ff, gg, bb_a, ad, q, t0, t1, t, hi[4], lo[4];
    int ef, ed;

    if (!inputs_ok(s, ray)) return false;
    f = uvt_v3_sub(ray.origin, s.center);
    if (!uvt_v3_is_finite(f)) return false;

    /* Scale f and r by one power of two and d by another (exact), solve
     * |f' + t' d'| = r', and undo: t = t' 2^(ef - ed). Power-of-two scaling
     * commutes with every rounding below, so when the magnitudes are already
     * in a range where no square, fourth power or FMA low part can overflow
     * or underflow it is skipped: the answer is bit for bit the same. */
    {
        uvt_real mf = max3(f), md = max3(ray.dir);
        if (s.radius > mf) mf = s.radius;
        if (mf >= UVT__SAFE_LO && mf <= UVT__SAFE_HI && md >= UVT__SAFE_LO && md <= UVT__SAFE_HI) {
            ef = ed = 0;
            r = s.radius;
            d = ray.dir;
        } else {
            ef = scale_exponent(mf);
            ed = scale_exponent(md);
            f = uvt_v3(uvt__ldexp(f.x, -ef), uvt__ldexp(f.y, -ef), uvt__ldexp(f.z, -ef));
            r = uvt__ldexp(s.radius, -ef);
            d = uvt_v3(uvt__ldexp(ray.dir.x, -ed), uvt__ldexp(ray.dir.y, -ed),
                       uvt__ldexp(ray.dir.z, -ed));
        }
    }

    if (surely_misses(f, d, r)) return false;

    /* a t^2 + 2 beta t + c = 0 with a = d.d, beta = f.d, c = f.f - r^2. */
    a = uvt_v3_dot(d, d);

    /* beta, accurately: with f nearly perpendicular to d (grazing rays on a
     * huge sphere) f.d cancels and a plain dot product loses digits. */
    two_prod(f.x, d.x, &hi[0], &lo[0]);
    two_prod(f.y, d.y, &hi[1], &lo[1]);
    two_prod(f.z, d.z, &hi[2], &lo[2]);
    hi[3] = 0;
    lo[3] = 0;
    beta = sum4_accurate(hi, lo);

    /* c = f.f - r^2, accurately: for an origin near the surface of a sphere
     * much larger than the distance to it, f.f and r^2 agree in most of
     * their digits. Each square is split exactly, hi + lo, by an FMA and the
     * four pairs are summed with Sum2. */
    two_prod(f.x, f.x, &hi[0], &lo[0]);
    two_prod(f.y, f.y, &hi[1], &lo[1]);
    two_prod(f.z, f.z, &hi[2], &lo[2]);
    two_prod(r, r, &hi[3], &lo[3]);
    ff = hi[0] + hi[1] + hi[2];
    hi[3] = -hi[3];
    lo[3] = -lo[3];
    c = sum4_accurate(hi, lo);

    /* The discriminant, as a * disc = beta^2 - a c. Two forms, each good
     * where the other is poor:
     *   vector (RTG ch. 7): disc = r^2 - |g|^2, g = f - (beta / a) d, the
     *     component of f perpendicular to the ray. Its error is about
     *     eps |g| |f|: far small spheres, and rays aimed near the centre.
     *   scalar: disc = beta^2 / a - c with the accurate c. Its error is
     *     about eps beta^2 / a: rays nearly perpendicular to f, e.g.
     *     grazing a huge ground sphere from just above it.
     * Take the one whose error estimate is smaller. */
    g = uvt_v3_sub(f, uvt_v3_scale(d, beta / a));
    gg = uvt_v3_dot(g, g);
    bb_a = beta * beta / a;
    if (bb_a * bb_a < gg * ff)
        ad = beta * beta - a * c;
    else
        ad = a * uvt_fma(r, r, -gg);
    if (!(ad >= 0)) return false; /* a miss; disc = 0 (tangent) counts */

    /* Stable roots: q = -(beta + sign(beta) sqrt(a disc)) adds two numbers
     * of the same sign, so nothing cancels; t0 = c / q and t1 = q / a are
     * the two roots (t0 t1 = c / a). */
    q = -(beta + (beta < 0 ? -uvt_sqrt(ad) : uvt_sqrt(ad)));
    if (q == 0) {
        t0 = 0; /* beta = 0 and disc = 0: tangent at the origin, c = 0 */
        t1 = 0;
    } else {
        t0 = c / q;
        t1 = q / a;
        if (t0 > t1) {
            t = t0;
            t0 = t1;
            t1 = t;
        }
    }
    /* Back to the caller's units; keep the scaled root for the normal. */
    {
        uvt_real u0 = ef == ed ? t0 : uvt__ldexp(t0, ef - ed);
        uvt_real u1 = ef == ed ? t1 : uvt__ldexp(t1, ef - ed);
        if (tmin < u0 && u0 < tmax)
            t = t0;
        else if (tmin < u1 && u1 < tmax)
            t = t1;
        else
            return false;
    }

    if (hit) {
        /* The outward normal, from the scaled problem (no overflow). */
        uvt_real tu = ef == ed ? t : uvt__ldexp(t, ef - ed);
        uvt_vec3 td = uvt_v3_scale(ray.dir, tu);
        n = uvt_v3_normalize(uvt_v3_add(f, uvt_v3_scale(d, t)));
        if (uvt_v3_is_zero(n)) n = uvt_v3_normalize(uvt_v3_neg(ray.dir));
        hit->t = tu;
        /* The point: the rounding error of c + r n (the point moved onto the
         * surface along n) is about eps (|c| + r), that of o + t d about
         * eps (|o| + |t d|) plus the error in t. The first wins for small
         * and far spheres (o + t d can be a radius off); the second for a
         * huge sphere hit close to the origin of the coordinates, e.g. the
         * ground R = 1e6 seen from 1 above it, where c + r n is ulp(1e6)
         * off and o + t d is ulp(|p|) off. */
        if (s.radius > 4 * (max3(ray.origin) + max3(td)))
            hit->point = uvt_v3_add(ray.origin, td);
        else
            hit->point = uvt_v3_add(s.center, uvt_v3_scale(n, s.radius));
        hit->normal = n;
        {
            uvt_vec2 uv = uv_from_dir(n.x, n.y, n.z);
            hit->coords = uvt_v3(uv.x, uv.y, 0);
        }
    }
    return true;
}

/* ---- the textbook quadratic ---- */

bool uvt_sphere_hit_textbook(uvt_sphere s, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 f, p, n;
    uvt_real a, b, c, disc, sq, t;

    if (!inputs_ok(s, ray)) return false;
    f = uvt_v3_sub(ray.origin, s.center);
    a = uvt_v3_dot(ray.dir, ray.dir);
    b = 2 * uvt_v3_dot(f, ray.dir);
    c = uvt_v3_dot(f, f) - s.radius * s.radius;
    disc = b * b - 4 * a * c;
    if (!(disc >= 0) || !(a > 0)) return false; /* also NaN, overflow */
    sq = uvt_sqrt(disc);
    t = (-b - sq) / (2 * a);
    if (!(tmin < t && t < tmax)) {
        t = (-b + sq) / (2 * a);
        if (!(tmin < t && t < tmax)) return false;
    }
    p = uvt_ray_at(ray, t);
    n = uvt_v3_normalize(uvt_v3_sub(p, s.center));
    if (!uvt_v3_is_finite(p) || uvt_v3_is_zero(n)) return false;
    if (hit) {
        uvt_vec2 uv = uvt_sphere_uv(s, p);
        hit->t = t;
        hit->point = p;
        hit->normal = n;
        hit->coords = uvt_v3(uv.x, uv.y, 0);
    }
    return true;
}
