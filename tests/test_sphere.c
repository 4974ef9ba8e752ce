/* test_sphere.c - the sphere module: worked (u, v) numbers, the forward /
 * inverse round trip, the robust ray-sphere test against a binary128
 * reference (far spheres, a huge ground sphere, rays from inside and from the
 * surface, tangent and unnormalized rays, bad input), the poles and the seam.
 *
 * Every reference is computed in __float128 from the very uvt_real inputs the
 * library sees, so the figures measure the algorithm, not the input rounding.
 * Lines starting "measured:" are figures for the notes (docs/NUMERICS.md); they
 * are printed, not asserted, when they describe the textbook/chapter forms.
 */
#include <quadmath.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace/sphere.h"

typedef __float128 quad;

static const double eps = UVT_REAL_EPSILON;
static quad QPI; /* pi in binary128, set in main() */
static const double PI_D = 3.14159265358979323846;

/* ---- helpers ---- */

/* splitmix64: a fixed-seed generator, so every run tests the same cases. */
static uint64_t rng_state = 0x5eed5eed12345678ULL;
static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}
/* uniform in [0, 1) */
static double rng_unit(void) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0); }
static double rng_range(double lo, double hi) { return lo + (hi - lo) * rng_unit(); }

/* Rounds a binary128 value to uvt_real through a volatile, so that no
 * optimisation can skip the rounding (docs/NUMERICS.md, the GCC 12 SLP bug). */
static uvt_real to_real(quad x)
{
    volatile uvt_real r = (uvt_real)x;
    return r;
}

static uvt_vec3 to_real3(quad x, quad y, quad z) { return uvt_v3(to_real(x), to_real(y), to_real(z)); }

/* ulp of a uvt_real of magnitude |x|: 2^(exponent) * epsilon. */
static double ulp_of(double x)
{
    int e;
    x = fabs(x);
    if (x == 0) return 0;
    (void)frexp(x, &e); /* x = m 2^e, m in [0.5, 1) */
    return ldexp(eps, e - 1);
}

static double max_abs3(uvt_vec3 v)
{
    double m = fabs((double)v.x);
    if (fabs((double)v.y) > m) m = fabs((double)v.y);
    if (fabs((double)v.z) > m) m = fabs((double)v.z);
    return m;
}

static bool finite3(uvt_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

static bool hit_finite(const uvt_hit *h)
{
    return isfinite(h->t) && finite3(h->point) && finite3(h->normal) && finite3(h->coords);
}

/* Distance of p from the sphere's surface, in binary128. */
static quad residual_q(uvt_sphere s, uvt_vec3 p)
{
    quad dx = (quad)p.x - s.center.x, dy = (quad)p.y - s.center.y, dz = (quad)p.z - s.center.z;
    return fabsq(sqrtq(dx * dx + dy * dy + dz * dz) - (quad)s.radius);
}

/* The binary128 reference for a ray and a sphere, from the uvt_real inputs:
 * disc4 = (b'^2 - a c) / a = r^2 - |f - (f.d / a) d|^2 (its sign decides),
 * the impact parameter |f - (f.d / a) d|, and both roots. */
typedef struct ref_hit {
    quad disc, impact, t0, t1;
} ref_hit;

static ref_hit ref_sphere(uvt_sphere s, uvt_ray ray)
{
    ref_hit h;
    quad fx = (quad)ray.origin.x - s.center.x, fy = (quad)ray.origin.y - s.center.y,
         fz = (quad)ray.origin.z - s.center.z;
    quad dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z, r = s.radius;
    quad a = dx * dx + dy * dy + dz * dz;
    quad b = fx * dx + fy * dy + fz * dz;
    quad c = fx * fx + fy * fy + fz * fz - r * r;
    quad gx = fx - b / a * dx, gy = fy - b / a * dy, gz = fz - b / a * dz;
    quad gg = gx * gx + gy * gy + gz * gz;
    h.impact = sqrtq(gg);
    h.disc = r * r - gg;
    if (h.disc >= 0) {
        quad q = -(b + (b < 0 ? -1 : 1) * sqrtq(a * h.disc));
        quad t0 = q != 0 ? c / q : 0, t1 = q / a;
        h.t0 = t0 < t1 ? t0 : t1;
        h.t1 = t0 < t1 ? t1 : t0;
    } else {
        h.t0 = h.t1 = 0;
    }
    return h;
}

/* The reference angles of a direction (dx, dy, dz), in binary128. */
static quad ref_phi(quad dx, quad dy, quad dz) { return atan2q(sqrtq(dx * dx + dz * dz), -dy); }
static quad ref_u(quad dx, quad dz)
{
    quad u = (atan2q(-dz, dx) + QPI) / (2 * QPI);
    return u >= 1 ? u - 1 : u;
}

/* |a - b| on the circle of circumference 1 (u wraps at the seam). */
static double circ_dist(double a, double b)
{
    double d = fabs(a - b);
    d = d - floor(d);
    return d < 1 - d ? d : 1 - d;
}

static const uvt_sphere unit = { { 0, 0, 0 }, 1 };

/* ---- 1. worked numbers of the sphere map ---- */

static void worked_uv(void)
{
    uvt_vec2 uv;
    uvt_sphere s = { { 1, 2, 3 }, 2 };

    /* unit sphere at the origin: CONVENTIONS item 3 */
    uv = uvt_sphere_uv(unit, uvt_v3(1, 0, 0)); /* theta = 0, phi = pi/2 */
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0.5, eps);
    uv = uvt_sphere_uv(unit, uvt_v3(0, 0, 1)); /* theta = -pi/2 */
    CHECK_NEAR(uv.x, 0.25, eps);
    CHECK_NEAR(uv.y, 0.5, eps);
    uv = uvt_sphere_uv(unit, uvt_v3(0, 0, -1)); /* theta = +pi/2 */
    CHECK_NEAR(uv.x, 0.75, eps);
    CHECK_NEAR(uv.y, 0.5, eps);
    uv = uvt_sphere_uv(unit, uvt_v3(-1, 0, 0)); /* the seam reads 0 */
    CHECK_NEAR(uv.x, 0, 0);
    CHECK_NEAR(uv.y, 0.5, eps);
    uv = uvt_sphere_uv(unit, uvt_v3(0, -1, 0)); /* south pole */
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0, 0);
    uv = uvt_sphere_uv(unit, uvt_v3(0, 1, 0)); /* north pole */
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 1, 0);
    uv = uvt_sphere_uv(unit, uvt_v3(UVT_R(-0.0), 1, UVT_R(-0.0))); /* signed zeros at a pole */
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 1, 0);
    /* (1, 1, 0)/sqrt2 direction: theta = 0, phi = 3 pi / 4 */
    uv = uvt_sphere_uv(unit, uvt_v3(1, 1, 0));
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0.75, 2 * eps);
    /* (1, 0, -1): theta = pi/4, u = 5/8 */
    uv = uvt_sphere_uv(unit, uvt_v3(1, 0, -1));
    CHECK_NEAR(uv.x, 0.625, 2 * eps);

    /* only the direction from the centre matters: points off the sphere */
    uv = uvt_sphere_uv(unit, uvt_v3(1000, 0, 0));
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0.5, eps);
    uv = uvt_sphere_uv(unit, uvt_v3(0, UVT_R(-1e-3), 0));
    CHECK_NEAR(uv.y, 0, 0);

    /* a sphere away from the origin, radius 2 */
    uv = uvt_sphere_uv(s, uvt_v3(1, 2, 5)); /* +z */
    CHECK_NEAR(uv.x, 0.25, eps);
    uv = uvt_sphere_uv(s, uvt_v3(1, 0, 3)); /* south pole */
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0, 0);

    /* the documented answer for non-finite input and for the centre */
    {
        uvt_real qnan = (uvt_real)nan(""), inf = (uvt_real)INFINITY;
        uvt_sphere bad = { { qnan, 0, 0 }, 1 };
        uv = uvt_sphere_uv(unit, uvt_v3(qnan, 0, 1));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        uv = uvt_sphere_uv(unit, uvt_v3(0, inf, 0));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        uv = uvt_sphere_uv(bad, uvt_v3(1, 0, 0));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        uv = uvt_sphere_uv(unit, uvt_v3(0, 0, 0));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        uv = uvt_sphere_uv_chapter(unit, uvt_v3(qnan, 0, 1));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        uv = uvt_sphere_uv_chapter(unit, uvt_v3(1, inf, 1));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
        bad.center.x = 0;
        bad.radius = 0;
        uv = uvt_sphere_uv_chapter(bad, uvt_v3(1, 0, 0));
        CHECK(uv.x == 0.5 && uv.y == 0.5);
    }
    /* huge coordinates: neither hypot nor atan2 overflows */
    uv = uvt_sphere_uv(unit, uvt_v3(UVT_R(3e37), UVT_R(-3e37), 0));
    CHECK_NEAR(uv.x, 0.5, 0);
    CHECK_NEAR(uv.y, 0.25, 2 * eps);
    uv = uvt_sphere_uv(unit, uvt_v3(UVT_R(3e-37), UVT_R(3e-37), 0));
    CHECK_NEAR(uv.y, 0.75, 2 * eps);
}

/* ---- 2. forward map, and the round trip over a grid of (theta, phi) ---- */

static void forward_and_round_trip(void)
{
    uvt_sphere s = { { 1, 2, 3 }, 2 };
    uvt_vec3 p;
    int i, j;
    double worst_u = 0, worst_v = 0;

    p = uvt_sphere_point(unit, 0, UVT_PI / 2); /* +x */
    CHECK_NEAR(p.x, 1, eps);
    CHECK_NEAR(p.y, 0, eps);
    CHECK_NEAR(p.z, 0, 0);
    p = uvt_sphere_point(unit, -UVT_PI / 2, UVT_PI / 2); /* +z, u = 0.25 */
    CHECK_NEAR(p.x, 0, eps);
    CHECK_NEAR(p.z, 1, eps);
    p = uvt_sphere_point(s, UVT_R(1.234), 0); /* phi = 0: south pole, any theta */
    CHECK_NEAR(p.x, 1, 0);
    CHECK_NEAR(p.y, 0, 0);
    CHECK_NEAR(p.z, 3, 0);
    p = uvt_sphere_point(s, 0, UVT_PI); /* north pole */
    CHECK_NEAR(p.y, 4, 2 * eps);
    /* NaN propagates through the forward map (as through sin and cos) */
    p = uvt_sphere_point(unit, (uvt_real)nan(""), 1);
    CHECK(!finite3(p));

    /* Round trip. The point carries an absolute error of about 2 eps r per
     * component; theta = atan2(-z, x) turns that into about 2 eps / sin(phi)
     * radians (the horizontal radius is r sin(phi)), u = theta / 2 pi, and
     * phi is within about 2 eps: tolerances 2 eps (1 + 1 / sin phi) for u
     * and 4 eps for v (each also covers the final division). */
    for (i = 0; i <= 64; i++) {
        for (j = 1; j < 32; j++) {
            uvt_real th = to_real(-QPI + 2 * QPI * i / 64);
            uvt_real ph = to_real(QPI * j / 32);
            uvt_vec2 uv;
            double du, dv, tu, tv;
            p = uvt_sphere_point(s, th, ph);
            uv = uvt_sphere_uv(s, p);
            CHECK(uv.x >= 0 && uv.x < 1 && uv.y >= 0 && uv.y <= 1);
            du = circ_dist(uv.x, (double)(((quad)th + QPI) / (2 * QPI)));
            dv = fabs(uv.y - (double)((quad)ph / QPI));
            tu = 2 * eps * (1 + 1 / sin((double)ph));
            tv = 4 * eps;
            if (!(du <= tu) || !(dv <= tv)) {
                CHECK(du <= tu && dv <= tv);
                fprintf(stderr, "    theta %.9g phi %.9g: u %.9g v %.9g\n", (double)th, (double)ph,
                        (double)uv.x, (double)uv.y);
            }
            if (du / tu > worst_u) worst_u = du / tu;
            if (dv / eps > worst_v) worst_v = dv / eps;
        }
    }
    CHECK(worst_u <= 1);
    printf("measured: round trip worst |v - phi/pi| = %.2f eps, u within %.2f of its tolerance\n",
           worst_v, worst_u);
}

/* ---- 3. far spheres: hit/miss decisions and hit residuals ---- */

static void far_spheres(void)
{
    static const double dist[] = { 10, 100, 1e3, 2e3, 1e4, 1e5, 1e6 };
    const int n = 20000;
    size_t k;
    for (k = 0; k < sizeof dist / sizeof dist[0]; k++) {
        double D = dist[k];
        int i, wrong = 0, tb_wrong = 0, decided = 0, tb_nan = 0, tb_hits = 0;
        double worst_res = 0, tb_worst_res = 0, worst_t = 0;
        for (i = 0; i < n; i++) {
            /* the centre at distance D in a random direction, the origin
             * near 0, and a ray aimed at a random point at impact parameter
             * b in [0, 1.2] radii, with a direction of random length */
            double wx = rng_range(-1, 1), wy = rng_range(-1, 1), wz = rng_range(-1, 1);
            double wl = sqrt(wx * wx + wy * wy + wz * wz);
            double px = rng_range(-1, 1), py = rng_range(-1, 1), pz = rng_range(-1, 1), pw, b, len;
            uvt_sphere s;
            uvt_ray ray;
            uvt_hit h, ht;
            ref_hit ref;
            bool ref_hit_, got, tb;
            double band, scale;
            if (wl < 0.1) {
                i--;
                continue;
            }
            wx /= wl;
            wy /= wl;
            wz /= wl;
            pw = px * wx + py * wy + pz * wz; /* perpendicular unit vector */
            px -= pw * wx;
            py -= pw * wy;
            pz -= pw * wz;
            pw = sqrt(px * px + py * py + pz * pz);
            if (pw < 0.1) {
                i--;
                continue;
            }
            px /= pw;
            py /= pw;
            pz /= pw;
            b = rng_range(0, 1.2);
            len = rng_range(0.25, 4) / D;
            s.center = to_real3(D * wx, D * wy, D * wz);
            s.radius = 1;
            ray.origin = to_real3(rng_range(-1, 1), rng_range(-1, 1), rng_range(-1, 1));
            ray.dir = to_real3(((quad)s.center.x + b * px - ray.origin.x) * len,
                               ((quad)s.center.y + b * py - ray.origin.y) * len,
                               ((quad)s.center.z + b * pz - ray.origin.z) * len);
            ref = ref_sphere(s, ray);
            ref_hit_ = ref.disc >= 0;
            got = uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h);
            tb = uvt_sphere_hit_textbook(s, ray, 0, (uvt_real)INFINITY, &ht);
            /* a few ulps of the coordinates around the silhouette are a
             * band where either answer is right */
            scale = max_abs3(s.center);
            band = 2 * ulp_of(scale);
            if (fabsq(ref.impact - 1) > band) {
                decided++;
                if (got != ref_hit_) wrong++;
                if (tb != ref_hit_) tb_wrong++;
            }
            if (got) {
                double res = (double)residual_q(s, h.point) / ulp_of(max_abs3(h.point));
                if (!hit_finite(&h) || !(h.t > 0)) CHECK(hit_finite(&h) && h.t > 0);
                if (res > worst_res) worst_res = res;
                /* t itself where the ray is well inside the silhouette: t =
                 * c / q with c to ~2 eps, q = -beta + sqrt(a disc) adding
                 * two positives, beta to ~1 eps and disc to about
                 * 4 eps r D, which is 2 eps / sqrt(1 - b^2) relative in q:
                 * at b <= 0.9 all of it is below 8 eps. */
                if (ref.impact < 0.9) {
                    double te = (double)fabsq((h.t - ref.t0) / ref.t0) / eps;
                    if (te > worst_t) worst_t = te;
                }
            }
            if (tb) {
                double res;
                tb_hits++;
                if (!hit_finite(&ht)) tb_nan++;
                res = (double)residual_q(s, ht.point) / ulp_of(max_abs3(ht.point));
                if (res > tb_worst_res) tb_worst_res = res;
            }
        }
        if (wrong) fprintf(stderr, "    D = %g: %d wrong decisions\n", D, wrong);
        CHECK_INT(wrong, 0);
        CHECK_NEAR(worst_res, 0, 2);
        CHECK_NEAR(worst_t, 0, 8);
        CHECK_INT(tb_nan, 0);
        printf("measured: D = %-7g robust: %d/%d decisions wrong, worst residual %.2f ulp, "
               "worst t %.2f eps | textbook: %d wrong (%.1f%%), worst residual %.3g ulp (%.3g radii)\n",
               D, wrong, decided, worst_res, worst_t, tb_wrong, 100.0 * tb_wrong / decided,
               tb_worst_res, tb_worst_res * ulp_of(D));
    }
}

/* ---- 4. a huge ground sphere, the origin 1 above it ---- */

static void huge_ground(void)
{
    /* Ground sphere R = 1e6 centred at (0, -1e6, 0); the origin (x, 1, z)
     * with |x|, |z| <= 10, so f = o - c = (x, 1e6 + 1, z) is exact even in
     * float. Rays go down at alpha below the horizontal, from 3e-3 (about
     * twice the tangent angle sqrt(2 / R) = 1.41e-3) to pi / 2.
     *
     * The bound: with f exact, beta = f.d and c = f.f - r^2 are computed to
     * about 1 and 2 eps (error-free products and Sum2); the discriminant
     * form chosen has an error of about eps beta^2 / a (or eps |g| |f|),
     * relative to a disc >= (1 - (1.41 / 3)^2) beta^2 / a at alpha >= 3e-3,
     * so at most ~2 eps relative; the square root halves it, q adds two
     * positives, t0 = c / q one more rounding: below 8 eps in all.
     * The hit point is o + t d here (r >> |o| + |t d|), so its distance from
     * the surface is |t d| times t's error along a ray whose slope is at
     * most 1 (|t d| sin alpha <= ~1, the height of the origin), plus the
     * rounding of o + t d: 2 ulps of max(|o|, |p|), the coordinates in
     * play. (c + r n would be ulp(1e6) off, 1e4 to 1e6 such ulps.) */
    const int n = 20000;
    int i, tb_miss = 0, miss = 0;
    double worst = 0, tb_worst = 0, worst_res = 0;
    uvt_sphere g;
    g.center = uvt_v3(0, UVT_R(-1e6), 0);
    g.radius = UVT_R(1e6);
    for (i = 0; i < n; i++) {
        double alpha = 3e-3 * pow((PI_D / 2) / 3e-3, rng_unit());
        double az = rng_range(-PI_D, PI_D);
        uvt_ray ray;
        uvt_hit h, ht;
        ref_hit ref;
        ray.origin = to_real3(rng_range(-10, 10), 1, rng_range(-10, 10));
        ray.dir = to_real3(cos(alpha) * cos(az), -sin(alpha), cos(alpha) * sin(az));
        ref = ref_sphere(g, ray);
        CHECK(ref.disc > 0 && ref.t0 > 0);
        if (uvt_sphere_hit(g, ray, 0, (uvt_real)INFINITY, &h)) {
            double e = (double)fabsq((h.t - ref.t0) / ref.t0) / eps;
            double m = max_abs3(h.point) > max_abs3(ray.origin) ? max_abs3(h.point) : max_abs3(ray.origin);
            double res = (double)residual_q(g, h.point) / ulp_of(m);
            if (e > worst) worst = e;
            if (res > worst_res) worst_res = res;
            if (!hit_finite(&h)) CHECK(hit_finite(&h));
        } else {
            miss++;
        }
        if (uvt_sphere_hit_textbook(g, ray, 0, (uvt_real)INFINITY, &ht)) {
            double e = (double)fabsq((ht.t - ref.t0) / ref.t0);
            if (e > tb_worst) tb_worst = e;
        } else {
            tb_miss++;
        }
    }
    CHECK_INT(miss, 0);
    CHECK_NEAR(worst, 0, 8);
    CHECK_NEAR(worst_res, 0, 2);
    printf("measured: ground sphere R = 1e6: robust worst relative t error %.2f eps (%.3g), "
           "residual %.2f ulp, %d misses | textbook worst %.3g, %d misses\n",
           worst, worst * eps, worst_res, miss, tb_worst, tb_miss);
}

/* ---- 5. inside, on the surface, tangent, unnormalized, bad input ---- */

static void special_rays(void)
{
    uvt_hit h, keep;
    uvt_ray ray;
    int i;
    double worst_in = 0, worst_surf = 0;

    /* from the centre: t = r / |d| */
    ray = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, 2));
    CHECK(uvt_sphere_hit(unit, ray, 0, 10, &h));
    CHECK_NEAR(h.t, 0.5, eps);
    CHECK_NEAR(h.point.z, 1, eps);
    CHECK_NEAR(h.normal.z, 1, eps);
    CHECK_NEAR(h.coords.x, 0.25, 2 * eps);
    CHECK_NEAR(h.coords.y, 0.5, 2 * eps);
    CHECK(uvt_sphere_hit_textbook(unit, ray, 0, 10, &h));
    CHECK_NEAR(h.t, 0.5, eps);

    /* worked: unit sphere at (0, 0, -3), ray down -z from the origin: near
     * root 2, far root 4; tmin between them gives the far one; tmax below
     * the near one, a miss */
    {
        uvt_sphere s = { { 0, 0, -3 }, 1 };
        ray = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1));
        CHECK(uvt_sphere_hit(s, ray, 0, 100, &h));
        CHECK_NEAR(h.t, 2, 2 * eps);
        CHECK_NEAR(h.normal.z, 1, eps);
        CHECK_NEAR(h.point.z, -2, 2 * eps);
        CHECK_NEAR(h.coords.x, 0.25, 2 * eps);
        CHECK_NEAR(h.coords.y, 0.5, 2 * eps);
        CHECK_NEAR(h.coords.z, 0, 0);
        CHECK(uvt_sphere_hit(s, ray, 3, 100, &h));
        CHECK_NEAR(h.t, 4, 4 * eps);
        CHECK_NEAR(h.normal.z, -1, eps);
        CHECK(!uvt_sphere_hit(s, ray, 0, UVT_R(1.5), &h));
        CHECK(!uvt_sphere_hit(s, ray, 5, 100, &h));
        CHECK(!uvt_sphere_hit_textbook(s, ray, 0, UVT_R(1.5), &h));
        CHECK(uvt_sphere_hit_textbook(s, ray, 3, 100, &h));
        CHECK_NEAR(h.t, 4, 4 * eps);
        /* pointing away: both roots negative */
        ray.dir = uvt_v3(0, 0, 1);
        CHECK(!uvt_sphere_hit(s, ray, 0, 100, &h));
        CHECK(!uvt_sphere_hit_textbook(s, ray, 0, 100, &h));
        CHECK(uvt_sphere_hit(s, ray, -100, 100, &h)); /* the interval is the caller's */
        CHECK_NEAR(h.t, -4, 4 * eps); /* the first root after tmin */
    }

    /* rays from inside, random: always a hit, the far (only positive) root */
    for (i = 0; i < 2000; i++) {
        uvt_sphere s = { { 3, -2, 5 }, 2 };
        ref_hit ref;
        ray.origin = to_real3(3 + rng_range(-1.1, 1.1), -2 + rng_range(-1.1, 1.1), 5 + rng_range(-1.1, 1.1));
        ray.dir = to_real3(rng_range(-1, 1), rng_range(-1, 1), rng_range(-1, 1));
        ref = ref_sphere(s, ray);
        if (!CHECK(uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h))) continue;
        CHECK(h.t > 0 && hit_finite(&h));
        {
            double e = (double)fabsq((h.t - ref.t1) / ref.t1) / eps;
            if (e > worst_in) worst_in = e;
        }
    }
    CHECK_NEAR(worst_in, 0, 8);

    /* from a point on the surface (rounded, so a hair off it), inward: with
     * tmin a small epsilon the hit is the far side, never t ~ 0; outward:
     * nothing */
    for (i = 0; i < 2000; i++) {
        uvt_sphere s = { { 1, 2, 3 }, 2 };
        uvt_real th = to_real(rng_range(-PI_D, PI_D)), ph = to_real(rng_range(0.01, PI_D - 0.01));
        uvt_vec3 p = uvt_sphere_point(s, th, ph);
        uvt_vec3 nrm = uvt_v3_scale(uvt_v3_sub(p, s.center), UVT_R(0.5));
        uvt_vec3 tang = uvt_v3(rng_range(-0.5, 0.5), rng_range(-0.5, 0.5), rng_range(-0.5, 0.5));
        uvt_real tmin = UVT_R(1e-3);
        ref_hit ref;
        ray = uvt_ray_make(p, uvt_v3_sub(tang, nrm));
        ref = ref_sphere(s, ray);
        if (!CHECK(uvt_sphere_hit(s, ray, tmin, (uvt_real)INFINITY, &h))) continue;
        {
            double e = (double)fabsq((h.t - ref.t1) / ref.t1) / eps;
            if (e > worst_surf) worst_surf = e;
        }
        CHECK(h.t > tmin && h.t > 0.1 && hit_finite(&h));
        CHECK(uvt_sphere_hit_textbook(s, ray, tmin, (uvt_real)INFINITY, &h) && h.t > tmin);
        ray.dir = uvt_v3_add(nrm, uvt_v3_scale(tang, UVT_R(0.5)));
        CHECK(!uvt_sphere_hit(s, ray, tmin, (uvt_real)INFINITY, &h));
    }
    CHECK_NEAR(worst_surf, 0, 8);
    printf("measured: rays from inside worst t %.2f eps; from the surface (far side) %.2f eps\n",
           worst_in, worst_surf);

    /* on the surface exactly, tmin = 0: the root t = 0 is not in (0, tmax) */
    ray = uvt_ray_make(uvt_v3(0, 0, 1), uvt_v3(0, 0, -1));
    CHECK(uvt_sphere_hit(unit, ray, 0, 10, &h));
    CHECK_NEAR(h.t, 2, 2 * eps);
    CHECK_NEAR(h.point.z, -1, eps);
    CHECK(uvt_sphere_hit_textbook(unit, ray, 0, 10, &h));
    CHECK_NEAR(h.t, 2, 2 * eps);
    /* on the surface, tangent: both roots 0 (q = 0), no hit in (0, 10) */
    ray = uvt_ray_make(uvt_v3(0, 0, 1), uvt_v3(1, 0, 0));
    h.t = -7;
    CHECK(!uvt_sphere_hit(unit, ray, 0, 10, &h));
    CHECK(uvt_sphere_hit(unit, ray, -1, 10, &h)); /* t = 0 is a hit in (-1, 10) */
    CHECK_NEAR(h.t, 0, 0);
    CHECK(hit_finite(&h));

    /* tangent from outside: (-5, 1, 0) along +x touches (0, 1, 0) at t = 5,
     * which counts as a hit (disc = 0); one ulp higher misses, one lower
     * hits */
    ray = uvt_ray_make(uvt_v3(-5, 1, 0), uvt_v3(1, 0, 0));
    CHECK(uvt_sphere_hit(unit, ray, 0, 10, &h));
    CHECK_NEAR(h.t, 5, 4 * eps);
    CHECK_NEAR(h.point.y, 1, eps);
    CHECK_NEAR(h.coords.y, 1, eps);
    CHECK(uvt_sphere_hit_textbook(unit, ray, 0, 10, &h));
    ray.origin.y = 1 + UVT_REAL_EPSILON;
    CHECK(!uvt_sphere_hit(unit, ray, 0, 10, &h));
    ray.origin.y = 1 - UVT_REAL_EPSILON / 2;
    CHECK(uvt_sphere_hit(unit, ray, 0, 10, &h));
    CHECK(hit_finite(&h) && h.t > 4 && h.t < 5);

    /* unnormalized directions, |d| from 1e-3 to 1e3: t scales as 1 / |d|
     * and the point stays put (tolerance: rounding d moves its direction by
     * about eps, the point by eps |p - o|, ~5 eps here, plus the point's own
     * ulp) */
    {
        uvt_sphere s = { { UVT_R(0.3), UVT_R(-0.2), -5 }, 1 };
        uvt_vec3 d0 = uvt_v3(UVT_R(0.1), UVT_R(-0.1), -1);
        uvt_hit h0;
        double sc;
        ray = uvt_ray_make(uvt_v3(0, 0, 0), d0);
        CHECK(uvt_sphere_hit(s, ray, 0, 100, &h0));
        for (sc = 1e-3; sc <= 1.0001e3; sc *= 3.7) {
            ray.dir = uvt_v3_scale(d0, (uvt_real)sc);
            if (!CHECK(uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h))) continue;
            CHECK_NEAR(h.t * sc, h0.t, 8 * eps * h0.t);
            CHECK_NEAR(h.point.x, h0.point.x, 16 * eps * 5);
            CHECK_NEAR(h.point.y, h0.point.y, 16 * eps * 5);
            CHECK_NEAR(h.point.z, h0.point.z, 16 * eps * 5);
            if (!CHECK(uvt_sphere_hit_textbook(s, ray, 0, (uvt_real)INFINITY, &h))) continue;
            CHECK_NEAR(h.point.z, h0.point.z, 64 * eps * 5);
        }
        /* tiny and huge lengths that would underflow / overflow d.d */
        ray.dir = uvt_v3_scale(d0, UVT_R(1e-30));
        CHECK(uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h) && hit_finite(&h));
        CHECK_NEAR(h.point.z, h0.point.z, 16 * eps * 5);
        ray.dir = uvt_v3_scale(d0, UVT_R(1e30));
        CHECK(uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h) && hit_finite(&h));
        CHECK_NEAR(h.point.z, h0.point.z, 16 * eps * 5);
        /* a tiny and a huge sphere, same picture scaled by 2^-100 / 2^100
         * (exact): same t, points scaled */
        {
            uvt_real k = (uvt_real)ldexp(1.0, 100);
            uvt_sphere big = { uvt_v3_scale(s.center, k), s.radius * k };
            uvt_sphere small = { uvt_v3_scale(s.center, 1 / k), s.radius / k };
            ray.dir = d0;
            CHECK(uvt_sphere_hit(big, ray, 0, (uvt_real)INFINITY, &h) && hit_finite(&h));
            CHECK_NEAR(h.t / k, h0.t, 0);
            CHECK(uvt_sphere_hit(small, ray, 0, (uvt_real)INFINITY, &h) && hit_finite(&h));
            CHECK_NEAR(h.t * k, h0.t, 0);
            CHECK_NEAR(h.point.z * k, h0.point.z, 0);
        }
    }

    /* bad input: no hit, and the record is not touched */
    {
        uvt_real qnan = (uvt_real)nan(""), inf = (uvt_real)INFINITY;
        uvt_sphere s = { { 0, 0, -3 }, 1 };
        struct {
            uvt_sphere s;
            uvt_vec3 o, d;
            uvt_real tmin, tmax;
        } bad[14];
        size_t j, nb = 0;
        uvt_vec3 o = uvt_v3(0, 0, 0), d = uvt_v3(0, 0, -1);
#define BAD(S, O, D, T0, T1) \
    (bad[nb].s = (S), bad[nb].o = (O), bad[nb].d = (D), bad[nb].tmin = (T0), bad[nb].tmax = (T1), nb++)
        BAD(s, o, uvt_v3(0, 0, 0), 0, 100);               /* zero-length dir */
        BAD(s, uvt_v3(qnan, 0, 0), d, 0, 100);             /* NaN origin */
        BAD(s, uvt_v3(0, inf, 0), d, 0, 100);             /* inf origin */
        BAD(s, uvt_v3(0, 0, -inf), d, 0, 100);            /* inf origin, along the ray */
        BAD(s, o, uvt_v3(0, 0, qnan), 0, 100);             /* NaN dir */
        BAD(s, o, uvt_v3(0, 0, -inf), 0, 100);            /* inf dir */
        BAD(s, o, d, qnan, 100);                           /* NaN tmin */
        BAD(s, o, d, 0, qnan);                             /* NaN tmax */
        BAD(s, o, d, 50, 10);                             /* empty interval */
        s.radius = 0;
        BAD(s, o, d, 0, 100);                             /* radius 0 */
        s.radius = -1;
        BAD(s, o, d, 0, 100);                             /* negative radius */
        s.radius = qnan;
        BAD(s, o, d, 0, 100);
        s.radius = inf;
        BAD(s, o, d, 0, 100);
        s.radius = 1;
        s.center.x = qnan;
        BAD(s, o, d, 0, 100);
#undef BAD
        memset(&keep, 0x5a, sizeof keep);
        for (j = 0; j < nb; j++) {
            ray = uvt_ray_make(bad[j].o, bad[j].d);
            h = keep;
            CHECK(!uvt_sphere_hit(bad[j].s, ray, bad[j].tmin, bad[j].tmax, &h));
            CHECK(memcmp(&h, &keep, sizeof h) == 0);
            CHECK(!uvt_sphere_hit_textbook(bad[j].s, ray, bad[j].tmin, bad[j].tmax, &h));
            CHECK(memcmp(&h, &keep, sizeof h) == 0);
        }
        /* a miss leaves the record alone too; NULL is accepted */
        s.center.x = 0;
        ray = uvt_ray_make(o, uvt_v3(1, 0, 0));
        h = keep;
        CHECK(!uvt_sphere_hit(s, ray, 0, 100, &h));
        CHECK(memcmp(&h, &keep, sizeof h) == 0);
        ray.dir = d;
        CHECK(uvt_sphere_hit(s, ray, 0, 100, NULL));
        CHECK(uvt_sphere_hit_textbook(s, ray, 0, 100, NULL));
    }
}

/* ---- 6. the poles and the seam ---- */

static void poles_and_seam(void)
{
    uvt_sphere cs[2];
    int k, ci;
    double worst = 0, worst_n = 0, ch_worst[31];
    cs[0] = unit;
    cs[1].center = uvt_v3(10, -3, 7);
    cs[1].radius = 2;
    for (k = 0; k <= 30; k++) ch_worst[k] = 0;

    /* Points at polar angle phi = 10^-k from the south pole. The reference
     * phi is atan2(|(dx, dz)|, -dy) in binary128 from the rounded point; the
     * library's phi is recovered as v * UVT_PI (exact up to half an ulp).
     * hypot and atan2 are each within an ulp or so: 4 ulps in all. The
     * subtraction p - c is exact for both spheres (Sterbenz). */
    for (ci = 0; ci < 2; ci++) {
        uvt_sphere s = cs[ci];
        for (k = 1; k <= 30; k++) {
            int i;
            for (i = 0; i < 50; i++) {
                quad ph = powq(10, -k) * (1 + 0.5 * rng_unit());
                quad th = rng_range(-PI_D, PI_D);
                uvt_vec3 p = to_real3(s.center.x + s.radius * cosq(th) * sinq(ph),
                                      s.center.y - s.radius * cosq(ph),
                                      s.center.z - s.radius * sinq(th) * sinq(ph));
                quad dx = (quad)p.x - s.center.x, dy = (quad)p.y - s.center.y,
                     dz = (quad)p.z - s.center.z;
                quad pr = ref_phi(dx, dy, dz);
                uvt_vec2 uv = uvt_sphere_uv(s, p), uc = uvt_sphere_uv_chapter(s, p);
                double e, ec;
                if (dx == 0 && dz == 0) continue; /* rounded onto the pole itself */
                e = (double)(fabsq((quad)uv.y * (quad)UVT_PI - pr) / ulp_of((double)pr));
                ec = (double)fabsq(((quad)uc.y * QPI - pr) / pr);
                if (e > worst) worst = e;
                if (ec > ch_worst[k]) ch_worst[k] = ec;
                CHECK(isfinite(uc.x) && isfinite(uc.y));
                if (!(e <= 4)) {
                    CHECK(e <= 4);
                    fprintf(stderr, "    phi %.6g: got v %.9g, %.2f ulps\n", (double)pr, (double)uv.y, e);
                }
                /* the north pole: v near 1, absolute error of an ulp or two */
                p = to_real3(s.center.x + s.radius * cosq(th) * sinq(ph), s.center.y + s.radius * cosq(ph),
                             s.center.z - s.radius * sinq(th) * sinq(ph));
                dx = (quad)p.x - s.center.x;
                dy = (quad)p.y - s.center.y;
                dz = (quad)p.z - s.center.z;
                uv = uvt_sphere_uv(s, p);
                e = (double)fabsq((quad)uv.y - ref_phi(dx, dy, dz) / QPI) / eps;
                if (e > worst_n) worst_n = e;
            }
        }
    }
    CHECK_NEAR(worst, 0, 4);
    CHECK_NEAR(worst_n, 0, 2);
    printf("measured: phi near the south pole (1e-1 .. 1e-30), worst %.2f ulp; v near the north pole %.2f eps\n",
           worst, worst_n);
    printf("measured: chapter acos form, worst relative phi error at phi = 1e-k:");
    for (k = 1; k <= 30; k += (k < 6 ? 1 : 4)) printf(" k=%d %.2g", k, ch_worst[k]);
    printf("\n");

    /* The seam: (-1, y, +-z) for tiny z and signed zeros; u in [0, 1), and
     * close (on the circle) to the binary128 u. */
    {
        static const double zs[] = { 0.0, -0.0, 1e-30, -1e-30, 1e-10, -1e-10, 1e-7, -1e-7,
                                     1e-5, -1e-5, 1e-38, -1e-38 };
        size_t j;
        for (j = 0; j < sizeof zs / sizeof zs[0]; j++) {
            uvt_real z = (uvt_real)zs[j];
            uvt_vec2 uv = uvt_sphere_uv(unit, uvt_v3(-1, UVT_R(0.25), z));
            double want = (double)ref_u(-1, z);
            CHECK(uv.x >= 0 && uv.x < 1);
            CHECK_NEAR(circ_dist(uv.x, want), 0, 2 * eps);
            if (z == 0) CHECK(uv.x == 0); /* +0 and -0 read the same */
        }
        /* theta a hair below pi, where (theta + pi) / 2 pi rounds to 1 */
        for (j = 1; j <= 64; j++) {
            uvt_real z = -(uvt_real)j * UVT_REAL_EPSILON / 64;
            uvt_vec2 uv = uvt_sphere_uv(unit, uvt_v3(-1, 0, z));
            CHECK(uv.x >= 0 && uv.x < 1);
            CHECK_NEAR(circ_dist(uv.x, (double)ref_u(-1, z)), 0, 2 * eps);
        }
        /* the chapter's literal form gives u = 1 for -0 (what item 3 fixes) */
        {
            uvt_vec2 uv = uvt_sphere_uv_chapter(unit, uvt_v3(-1, 0, UVT_R(-0.0)));
            printf("measured: chapter form at the seam, z = -0: u = %g (robust: 0)\n", (double)uv.x);
        }
    }

    /* No NaN for points on or near the sphere, including points reprojected
     * a few ulps outside / inside and exactly at the poles; and the chapter
     * and robust forms agree away from the poles and the seam (acos loses
     * eps / sin(phi): tolerance 4 eps / sin(phi)). */
    {
        int i, bad = 0, ch_bad = 0;
        double worst_agree = 0;
        for (i = 0; i < 20000; i++) {
            quad th = rng_range(-PI_D, PI_D), ph = rng_range(0, PI_D);
            quad f = 1 + (quad)eps * (int)(rng_next() % 9 - 4);
            uvt_sphere s = cs[i & 1];
            uvt_vec3 p;
            uvt_vec2 uv, uc;
            if (i % 100 == 0) ph = (i % 200 == 0) ? 0 : QPI;
            p = to_real3(s.center.x + f * s.radius * cosq(th) * sinq(ph),
                         s.center.y - f * s.radius * cosq(ph),
                         s.center.z - f * s.radius * sinq(th) * sinq(ph));
            uv = uvt_sphere_uv(s, p);
            uc = uvt_sphere_uv_chapter(s, p);
            if (!(uv.x >= 0 && uv.x < 1 && uv.y >= 0 && uv.y <= 1)) bad++;
            if (!(uc.x >= 0 && uc.x <= 1 && uc.y >= 0 && uc.y <= 1)) ch_bad++;
            if (ph > 0.1 && ph < QPI - 0.1 && fabsq(th) < QPI - 0.1) {
                double tol = 4 * eps / sin((double)ph);
                double du = fabs(uv.x - uc.x), dv = fabs(uv.y - uc.y);
                if (!(du <= 4 * eps) || !(dv <= tol)) bad++;
                if (dv / tol > worst_agree) worst_agree = dv / tol;
            }
        }
        CHECK_INT(bad, 0);
        CHECK_INT(ch_bad, 0);
        printf("measured: chapter vs robust v away from the poles: %.2f of the tolerance\n", worst_agree);
    }
    /* the chapter form clamps the acos argument: a point just outside the
     * south pole, -y / r = 1 + eps, gives phi = 0, not NaN */
    {
        uvt_vec2 uc = uvt_sphere_uv_chapter(unit, uvt_v3(0, -1 - UVT_REAL_EPSILON, 0));
        CHECK(uc.y == 0);
        uc = uvt_sphere_uv_chapter(unit, uvt_v3(0, 1 + UVT_REAL_EPSILON, 0));
        CHECK(uc.y == 1);
    }
}

/* ---- 7. hits carry the sphere map ---- */

static void hit_coords(void)
{
    int i;
    double worst = 0;
    uvt_sphere s = { { 1, 2, 3 }, 2 };
    for (i = 0; i < 2000; i++) {
        uvt_ray ray;
        uvt_hit h;
        ref_hit ref;
        quad px, py, pz, pr;
        ray.origin = to_real3(rng_range(-9, 9), rng_range(-9, 9), rng_range(-9, 9));
        ray.dir = uvt_v3_sub(to_real3(1 + rng_range(-2, 2), 2 + rng_range(-2, 2), 3 + rng_range(-2, 2)),
                             ray.origin);
        ref = ref_sphere(s, ray);
        if (!uvt_sphere_hit(s, ray, 0, (uvt_real)INFINITY, &h)) continue;
        if (ref.disc < 1e-3) continue;
        CHECK_NEAR(h.coords.z, 0, 0);
        px = (quad)ray.origin.x + (ref.t0 > 0 ? ref.t0 : ref.t1) * ray.dir.x - s.center.x;
        py = (quad)ray.origin.y + (ref.t0 > 0 ? ref.t0 : ref.t1) * ray.dir.y - s.center.y;
        pz = (quad)ray.origin.z + (ref.t0 > 0 ? ref.t0 : ref.t1) * ray.dir.z - s.center.z;
        pr = ref_phi(px, py, pz);
        {
            double e = fabs((double)(h.coords.y - pr / QPI));
            double sp = (double)(sqrtq(px * px + pz * pz) / 2);
            double eu = circ_dist(h.coords.x, (double)ref_u(px, pz));
            /* v to about 16 eps here (the hit point's own error, a few eps
             * relative, dominates), u to that over sin(phi) */
            if (e / eps > worst) worst = e / eps;
            if (!(e <= 16 * eps) || !(eu <= 16 * eps / sp)) CHECK(e <= 16 * eps && eu <= 16 * eps / sp);
        }
        /* unit outward normal */
        CHECK_NEAR(uvt_v3_length(h.normal), 1, 2 * eps);
    }
    printf("measured: hit (u, v) vs the binary128 hit point: worst v error %.2f eps\n", worst);
}

int main(void)
{
    QPI = 4 * atanq(1);
    printf("uvt_real = %s\n", UVT_REAL_NAME);
    worked_uv();
    forward_and_round_trip();
    far_spheres();
    huge_ground();
    special_rays();
    poles_and_seam();
    hit_coords();
    return check_done();
}
