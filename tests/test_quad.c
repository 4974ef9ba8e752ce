/* test_quad.c - bilinear patches: worked numbers, ray-patch intersection
 * against a binary128 reference (planar, nearly planar, saddle, degenerate,
 * random rays), agreement with two triangles on planar quads, the inverse
 * bilinear map at scales 1e-2 .. 1e2 far from the origin, and interpolation.
 *
 * Errors are measured in units of UVT_REAL_EPSILON times the problem's own
 * condition number, so the same bounds hold in both precisions. Figures for
 * the notes (worst errors, the textbook quadratic and the threshold-switch
 * inverse as baselines) are printed, not asserted.
 */
#include <quadmath.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace/obj.h"
#include "uvtrace/quad.h"
#include "uvtrace/triangle.h"

#include "../lib/bilinear.h"

typedef __float128 Q;
typedef struct q3 { Q x, y, z; } q3;
typedef struct q2 { Q x, y; } q2;

static const double eps = UVT_REAL_EPSILON;

/* ---- binary128 vector helpers ---- */
static q3 q3_make(Q x, Q y, Q z) { q3 r; r.x = x; r.y = y; r.z = z; return r; }
static q3 q3_of(uvt_vec3 a) { return q3_make(a.x, a.y, a.z); }
static q3 q3_add(q3 a, q3 b) { return q3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static q3 q3_sub(q3 a, q3 b) { return q3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static q3 q3_scale(q3 a, Q s) { return q3_make(a.x * s, a.y * s, a.z * s); }
static Q q3_dot(q3 a, q3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static q3 q3_cross(q3 a, q3 b)
{
    return q3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static Q q3_len(q3 a) { return sqrtq(q3_dot(a, a)); }
static Q qabs(Q x) { return x < 0 ? -x : x; }
static Q qdet3(q3 a, q3 b, q3 c) { return q3_dot(a, q3_cross(b, c)); }

/* P(a, b) with the four weights of the convention, in binary128. */
static q3 qpatch(const uvt_quad *q, Q a, Q b)
{
    q3 r = q3_scale(q3_of(q->p[0]), (1 - a) * (1 - b));
    r = q3_add(r, q3_scale(q3_of(q->p[1]), a * (1 - b)));
    r = q3_add(r, q3_scale(q3_of(q->p[2]), a * b));
    return q3_add(r, q3_scale(q3_of(q->p[3]), (1 - a) * b));
}
static q3 qpatch_da(const uvt_quad *q, Q b)
{
    return q3_add(q3_scale(q3_sub(q3_of(q->p[1]), q3_of(q->p[0])), 1 - b),
                  q3_scale(q3_sub(q3_of(q->p[2]), q3_of(q->p[3])), b));
}
static q3 qpatch_db(const uvt_quad *q, Q a)
{
    return q3_add(q3_scale(q3_sub(q3_of(q->p[3]), q3_of(q->p[0])), 1 - a),
                  q3_scale(q3_sub(q3_of(q->p[2]), q3_of(q->p[1])), a));
}

/* ---- a fixed-seed PRNG (splitmix64) ---- */
static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}
static double rnd(double lo, double hi)
{
    return lo + (hi - lo) * ((double)(rng_next() >> 11) * (1.0 / 9007199254740992.0));
}
/* Rounds to uvt_real on purpose, through a volatile (docs/NUMERICS.md: GCC 12's
 * SLP vectorizer can drop adjacent round trips). */
static uvt_real to_real(Q x)
{
    volatile uvt_real r = (uvt_real)x;
    return r;
}
static uvt_real rndr(double lo, double hi) { return to_real(rnd(lo, hi)); }
static uvt_vec3 v3_of_q(q3 a) { return uvt_v3(to_real(a.x), to_real(a.y), to_real(a.z)); }

/* ---- the binary128 reference for ray vs patch ----
 * f(u) = (Pa(u) - o) . (d x E(u)) is exactly quadratic in u, so it is fitted
 * from f(0), f(1/2), f(1) (a different route to the coefficients than the
 * library's); each root gets v and t on its ruling, and three Newton steps
 * on o + t d = P(u, v) polish them. All roots are kept, in range or not, so
 * a caller can see how close a ray passes to the patch boundary. */
typedef struct ref_hits {
    int n;
    Q t[2], u[2], v[2];
} ref_hits;

static Q ref_f(const uvt_quad *q, q3 o, q3 d, Q u)
{
    q3 pa = q3_add(q3_of(q->p[0]), q3_scale(q3_sub(q3_of(q->p[1]), q3_of(q->p[0])), u));
    q3 pb = q3_add(q3_of(q->p[3]), q3_scale(q3_sub(q3_of(q->p[2]), q3_of(q->p[3])), u));
    return q3_dot(q3_sub(pa, o), q3_cross(d, q3_sub(pb, pa)));
}

static void ref_patch_hits(const uvt_quad *q, uvt_ray ray, ref_hits *out)
{
    q3 o = q3_of(ray.origin), d = q3_of(ray.dir);
    Q f0 = ref_f(q, o, d, 0), fh = ref_f(q, o, d, ((Q)0.5)), f1 = ref_f(q, o, d, 1);
    Q c = 2 * f0 - 4 * fh + 2 * f1, b = f1 - f0 - c, a = f0, us[2];
    int nu = 0, i, k;
    out->n = 0;
    if (c == 0) {
        if (b != 0) us[nu++] = -a / b;
    } else {
        Q disc = b * b - 4 * a * c, qq;
        if (disc < 0) return;
        qq = -(b + (b < 0 ? -sqrtq(disc) : sqrtq(disc))) / 2;
        if (qq != 0) us[nu++] = a / qq;
        us[nu++] = qq / c;
    }
    for (i = 0; i < nu; i++) {
        Q u = us[i], v, t, nn;
        q3 pa, e, m;
        if (!(qabs(u) < ((Q)1e6))) continue;
        pa = q3_sub(q3_add(q3_of(q->p[0]), q3_scale(q3_sub(q3_of(q->p[1]), q3_of(q->p[0])), u)), o);
        e = qpatch_db(q, u);
        m = q3_cross(d, e);
        nn = q3_dot(m, m);
        if (!(nn > 0)) continue;
        v = q3_dot(m, q3_cross(pa, d)) / nn;
        t = q3_dot(m, q3_cross(pa, e)) / nn;
        for (k = 0; k < 3; k++) {
            /* F = P(u, v) - o - t d; J = [dP/du, dP/dv, -d]; Cramer. */
            q3 f = q3_sub(q3_sub(qpatch(q, u, v), o), q3_scale(d, t));
            q3 ju = qpatch_da(q, v), jv = qpatch_db(q, u), jt = q3_scale(d, -1);
            Q det = qdet3(ju, jv, jt);
            if (det == 0) break;
            u -= qdet3(f, jv, jt) / det;
            v -= qdet3(ju, f, jt) / det;
            t -= qdet3(ju, jv, f) / det;
        }
        out->t[out->n] = t;
        out->u[out->n] = u;
        out->v[out->n] = v;
        out->n++;
    }
}

/* The nearest root inside [0,1]^2 with tmin < t < tmax; -1 if none. Sets
 * *clear to false when the decision is within `margin` of changing (a root
 * near the boundary of the square or of the t interval, or two hits with
 * nearly the same t). */
static int ref_nearest(const ref_hits *r, Q tmin, Q tmax, Q margin, bool *clear)
{
    int i, best = -1;
    *clear = true;
    for (i = 0; i < r->n; i++) {
        Q u = r->u[i], v = r->v[i], t = r->t[i];
        Q du = qabs(u) < qabs(u - 1) ? qabs(u) : qabs(u - 1);
        Q dv = qabs(v) < qabs(v - 1) ? qabs(v) : qabs(v - 1);
        bool inside = u >= 0 && u <= 1 && v >= 0 && v <= 1;
        if (du < margin || dv < margin) *clear = false;
        if (qabs(t - tmin) < margin * qabs(t) || qabs(t - tmax) < margin * qabs(t)) *clear = false;
        if (!inside || !(t > tmin && t < tmax)) continue;
        if (best >= 0 && qabs(t - r->t[best]) < margin * qabs(t)) *clear = false;
        if (best < 0 || t < r->t[best]) best = i;
    }
    return best;
}

/* ---- the textbook baseline: the same coefficients, roots (-b +- sqrt)/2c ---- */
static bool naive_quad_hit(uvt_quad q, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 o = ray.origin, d = ray.dir;
    uvt_vec3 e10 = uvt_v3_sub(q.p[1], q.p[0]), e00 = uvt_v3_sub(q.p[3], q.p[0]);
    uvt_vec3 e11 = uvt_v3_sub(q.p[2], q.p[1]);
    uvt_vec3 qn = uvt_v3_cross(e10, uvt_v3_sub(q.p[3], q.p[2]));
    uvt_vec3 a0 = uvt_v3_sub(q.p[0], o), a1 = uvt_v3_sub(q.p[1], o);
    uvt_real a = uvt_v3_dot(a0, uvt_v3_cross(d, e00));
    uvt_real c = uvt_v3_dot(qn, d);
    uvt_real b = uvt_v3_dot(a1, uvt_v3_cross(d, e11)) - a - c;
    uvt_real disc = b * b - 4 * a * c, roots[2];
    bool found = false;
    int i;
    if (disc < 0) return false;
    roots[0] = (-b - uvt_sqrt(disc)) / (2 * c);
    roots[1] = (-b + uvt_sqrt(disc)) / (2 * c);
    for (i = 0; i < 2; i++) {
        uvt_real u = roots[i], v, t, nn;
        uvt_vec3 pa, e, m;
        if (!(u >= 0 && u <= 1)) continue;
        pa = uvt_v3_add(a0, uvt_v3_scale(e10, u));
        e = uvt_v3_lerp(e00, e11, u);
        m = uvt_v3_cross(d, e);
        nn = uvt_v3_length2(m);
        v = uvt_v3_dot(m, uvt_v3_cross(pa, d)) / nn;
        t = uvt_v3_dot(m, uvt_v3_cross(pa, e)) / nn;
        if (!(v >= 0 && v <= 1 && t > tmin && t < tmax)) continue;
        if (found && !(t < hit->t)) continue;
        found = true;
        hit->t = t;
        hit->coords = uvt_v3(u, v, 0);
    }
    return found;
}

/* ---- Moeller-Trumbore (1997), for the two-triangle comparison ---- */
static bool mt_hit(uvt_vec3 p0, uvt_vec3 p1, uvt_vec3 p2, uvt_ray r, uvt_real *t)
{
    uvt_vec3 e1 = uvt_v3_sub(p1, p0), e2 = uvt_v3_sub(p2, p0);
    uvt_vec3 pv = uvt_v3_cross(r.dir, e2), tv, qv;
    uvt_real det = uvt_v3_dot(e1, pv), inv, s, w, tt;
    if (det == 0) return false;
    inv = 1 / det;
    tv = uvt_v3_sub(r.origin, p0);
    s = uvt_v3_dot(tv, pv) * inv;
    if (s < 0 || s > 1) return false;
    qv = uvt_v3_cross(tv, e1);
    w = uvt_v3_dot(r.dir, qv) * inv;
    if (w < 0 || s + w > 1) return false;
    tt = uvt_v3_dot(e2, qv) * inv;
    if (!(tt > 0)) return false;
    *t = tt;
    return true;
}

static uvt_quad quad_make(uvt_vec3 p0, uvt_vec3 p1, uvt_vec3 p2, uvt_vec3 p3)
{
    uvt_quad q;
    q.p[0] = p0;
    q.p[1] = p1;
    q.p[2] = p2;
    q.p[3] = p3;
    return q;
}


/* ---- 1. worked numbers (as in include/uvtrace/quad.h) ---- */
static void worked_numbers(void)
{
    uvt_quad sq = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 1, 0));
    uvt_quad sk = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 0), uvt_v3(3, 2, 0), uvt_v3(0, 1, 0));
    uvt_quad saddle = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 1), uvt_v3(1, 1, 0), uvt_v3(0, 1, 1));
    uvt_vec2 c2[4], ab;
    uvt_vec3 p;
    uvt_hit h;
    int i;

    p = uvt_quad_point(sq, UVT_R(0.25), UVT_R(0.5));
    CHECK(p.x == UVT_R(0.25) && p.y == UVT_R(0.5) && p.z == 0);
    /* skewed: P(0.5, 0.5) = (0 + 2 + 3 + 0, 0 + 0 + 2 + 1) / 4 = (1.25, 0.75) */
    p = uvt_quad_point(sk, UVT_R(0.5), UVT_R(0.5));
    CHECK(p.x == UVT_R(1.25) && p.y == UVT_R(0.75) && p.z == 0);
    for (i = 0; i < 4; i++) { /* corners exactly */
        static const int ca[4] = { 0, 1, 1, 0 }, cb[4] = { 0, 0, 1, 1 };
        p = uvt_quad_point(sk, (uvt_real)ca[i], (uvt_real)cb[i]);
        CHECK(p.x == sk.p[i].x && p.y == sk.p[i].y && p.z == sk.p[i].z);
    }

    /* unit square, ray from (0.25, 0.5, 1) along (0, 0, -2): t = 0.5 */
    h.t = -1;
    CHECK(uvt_quad_hit(sq, uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 1), uvt_v3(0, 0, -2)), 0, 10, &h));
    CHECK_NEAR(h.t, 0.5, 2 * eps);
    CHECK_NEAR(h.coords.x, 0.25, 2 * eps);
    CHECK_NEAR(h.coords.y, 0.5, 2 * eps);
    CHECK(h.coords.z == 0);
    CHECK_NEAR(h.point.x, 0.25, 2 * eps);
    CHECK_NEAR(h.point.z, 0, 2 * eps);
    CHECK_NEAR(h.normal.z, 1, 2 * eps);
    /* from behind: the normal is not flipped toward the ray */
    CHECK(uvt_quad_hit(sq, uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), -1), uvt_v3(0, 0, 1)), 0, 10, &h));
    CHECK_NEAR(h.t, 1, 2 * eps);
    CHECK_NEAR(h.normal.z, 1, 2 * eps);
    /* skewed quad, straight down at (1.25, 0.75): (alpha, beta) = (0.5, 0.5) */
    CHECK(uvt_quad_hit(sk, uvt_ray_make(uvt_v3(UVT_R(1.25), UVT_R(0.75), 3), uvt_v3(0, 0, -1)), 0, 10, &h));
    CHECK_NEAR(h.t, 3, 4 * eps);
    CHECK_NEAR(h.coords.x, 0.5, 8 * eps);
    CHECK_NEAR(h.coords.y, 0.5, 8 * eps);
    CHECK_NEAR(h.normal.z, 1, 4 * eps);
    /* saddle z = a + b - 2ab: at (0.5, 0.5) z = 0.5, normal (0, 0, 1) */
    CHECK(uvt_quad_hit(saddle, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 2), uvt_v3(0, 0, -1)), 0, 10, &h));
    CHECK_NEAR(h.t, 1.5, 4 * eps);
    CHECK_NEAR(h.normal.z, 1, 4 * eps);
    /* at (0.25, 0.75): z = 0.625, so t = 1.375; dP/da = (1, 0, -0.5),
     * dP/db = (0, 1, 0.5), normal (0.5, -0.5, 1) / sqrt(1.5) */
    CHECK(uvt_quad_hit(saddle, uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.75), 2), uvt_v3(0, 0, -1)), 0, 10, &h));
    CHECK_NEAR(h.t, 1.375, 4 * eps);
    CHECK_NEAR(h.coords.x, 0.25, 8 * eps);
    CHECK_NEAR(h.coords.y, 0.75, 8 * eps);
    CHECK_NEAR(h.normal.x, 0.5 / sqrt(1.5), 4 * eps);
    CHECK_NEAR(h.normal.y, -0.5 / sqrt(1.5), 4 * eps);
    CHECK_NEAR(h.normal.z, 1 / sqrt(1.5), 4 * eps);
    /* a horizontal ray through the saddle crosses it twice: along y = 0.5,
     * z = a + 0.5 - a = 0.5 for every a, so the ray at z = 0.25 ... use x:
     * the ray (t, 0.25, 0.3) meets z(a, 0.25) = 0.25 + 0.5 a = 0.3 at a = 0.1. */
    CHECK(uvt_quad_hit(saddle, uvt_ray_make(uvt_v3(-1, UVT_R(0.25), UVT_R(0.3)), uvt_v3(1, 0, 0)), 0, 10, &h));
    CHECK_NEAR(h.t, 1.1, 8 * eps);
    CHECK_NEAR(h.coords.x, 0.1, 8 * eps);
    CHECK_NEAR(h.coords.y, 0.25, 8 * eps);

    /* inverse, unit square: exact on dyadic points */
    c2[0] = uvt_v2(0, 0);
    c2[1] = uvt_v2(1, 0);
    c2[2] = uvt_v2(1, 1);
    c2[3] = uvt_v2(0, 1);
    CHECK(uvt_bilinear_inverse(c2, uvt_v2(UVT_R(0.25), UVT_R(0.75)), &ab));
    CHECK(ab.x == UVT_R(0.25) && ab.y == UVT_R(0.75));
    /* slightly outside: extrapolated, not refused */
    CHECK(uvt_bilinear_inverse(c2, uvt_v2(UVT_R(-0.125), UVT_R(1.0625)), &ab));
    CHECK(ab.x == UVT_R(-0.125) && ab.y == UVT_R(1.0625));
    /* skewed: -2 a^2 - 1.5 a + 1.25 = 0 has roots 0.5 and -1.25; the one in
     * [0, 1] wins, (0.5, 0.5); the other pairs with beta = -3. */
    c2[1] = uvt_v2(2, 0);
    c2[2] = uvt_v2(3, 2);
    CHECK(uvt_bilinear_inverse(c2, uvt_v2(UVT_R(1.25), UVT_R(0.75)), &ab));
    CHECK_NEAR(ab.x, 0.5, 4 * eps);
    CHECK_NEAR(ab.y, 0.5, 4 * eps);
    {
        uvt_quad q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 0), uvt_v3(3, 2, 0), uvt_v3(0, 1, 0));
        q3 pq = qpatch(&q, ((Q)-1.25), -3); /* the second root is a genuine preimage */
        CHECK(pq.x == ((Q)1.25) && pq.y == ((Q)0.75));
        CHECK(uvt_quad_inverse(q, uvt_v3(UVT_R(1.25), UVT_R(0.75), 0), &ab));
        CHECK_NEAR(ab.x, 0.5, 4 * eps);
        CHECK_NEAR(ab.y, 0.5, 4 * eps);
    }

    /* interpolation: per-vertex (u, v) of the unit square reproduce (a, b);
     * scalar-like values 1, 2, 4, 8 at the centre average to 3.75. */
    {
        uvt_vec2 uv[4];
        uvt_vec3 val[4], r;
        uvt_vec2 got;
        uv[0] = uvt_v2(0, 0);
        uv[1] = uvt_v2(1, 0);
        uv[2] = uvt_v2(1, 1);
        uv[3] = uvt_v2(0, 1);
        got = uvt_quad_interpolate_v2(uvt_v2(UVT_R(0.75), UVT_R(0.25)), uv);
        CHECK(got.x == UVT_R(0.75) && got.y == UVT_R(0.25));
        val[0] = uvt_v3(1, 0, 0);
        val[1] = uvt_v3(2, 0, 1);
        val[2] = uvt_v3(4, 0, 1);
        val[3] = uvt_v3(8, 0, 0);
        r = uvt_quad_interpolate_v3(uvt_v2(UVT_R(0.5), UVT_R(0.5)), val);
        CHECK(r.x == UVT_R(3.75) && r.y == 0 && r.z == UVT_R(0.5));
        /* (a, b) = (0.25, 0.75): weights 0.1875, 0.0625, 0.1875, 0.5625 */
        r = uvt_quad_interpolate_v3(uvt_v2(UVT_R(0.25), UVT_R(0.75)), val);
        CHECK(r.x == UVT_R(5.5625)); /* 1.25 + 0.75 (7 - 1.25), all exact */
        CHECK_NEAR(r.z, 0.25, 2 * eps);
    }
}

/* ---- 2. random rays against a quad family, versus the reference ---- */
typedef struct ray_stats {
    long rays, checked, hits, wrong, nan;
    double max_t, max_ab, max_res; /* in units of eps x cond_t or cond_ab */
    long naive_wrong, naive_nan;
    double naive_max_ab; /* absolute */
} ray_stats;

/* Each ray aims at P(a*, b*) for (a*, b*) in [-0.25, 1.25]^2, from a random
 * direction at least acos(0.1) from grazing and a distance up to 4 sizes,
 * with a direction of random length in [0.3, 3] sizes (t is then not near 1).
 * Hit/miss decisions are compared only for rays whose every reference root
 * is more than `margin` (4096 eps x the aim's conditioning) from the edges of
 * [0,1]^2; errors of hits are measured in units of eps x the conditioning at
 * the reference hit (cond_t, cond_ab below). */
static void ray_family(const char *name, uvt_quad q, int nrays, bool report_naive)
{
    ray_stats s;
    Q size = 0;
    int i, k;
    memset(&s, 0, sizeof s);
    for (k = 0; k < 4; k++) {
        Q l = q3_len(q3_sub(q3_of(q.p[(k + 1) % 4]), q3_of(q.p[k])));
        if (l > size) size = l;
    }
    for (i = 0; i < nrays; i++) {
        Q as = rnd(-0.25, 1.25), bs = rnd(-0.25, 1.25), dist, cosi, cond, margin;
        q3 x = qpatch(&q, as, bs), nq = q3_cross(qpatch_da(&q, bs), qpatch_db(&q, as)), dir;
        uvt_ray ray;
        uvt_hit h, hn;
        ref_hits ref;
        bool got, clear, ngot;
        int best;
        do {
            dir = q3_make(rnd(-1, 1), rnd(-1, 1), rnd(-1, 1));
            cosi = q3_len(dir) > 0 && q3_len(nq) > 0
                       ? q3_dot(dir, nq) / (q3_len(dir) * q3_len(nq)) : 0;
        } while (q3_len(dir) > 1 || qabs(cosi) < ((Q)0.1));
        dir = q3_scale(dir, 1 / q3_len(dir));
        dist = size * (Q)rnd(0.5, 4);
        ray.origin = v3_of_q(q3_add(x, q3_scale(dir, dist)));
        ray.dir = v3_of_q(q3_scale(dir, -(Q)rnd(0.3, 3) * size));
        cond = (dist / size + 1) / qabs(cosi);
        margin = 4096 * eps * cond;
        ref_patch_hits(&q, ray, &ref);
        best = ref_nearest(&ref, 0, UVT_REAL_MAX, margin, &clear);
        h.t = -12345;
        got = uvt_quad_hit(q, ray, 0, UVT_REAL_MAX, &h);
        s.rays++;
        if (!got && h.t != -12345) s.wrong++; /* written on a miss */
        if (got && (h.t != h.t || h.coords.x != h.coords.x || h.coords.y != h.coords.y ||
                    h.normal.x != h.normal.x))
            s.nan++;
        /* the contract, on every hit: t in the open interval, (alpha, beta)
         * in [0,1]^2, coords.z = 0, a unit normal, point = o + t d */
        if (got && !(h.t > 0 && h.coords.x >= 0 && h.coords.x <= 1 && h.coords.y >= 0 &&
                     h.coords.y <= 1 && h.coords.z == 0 &&
                     fabs((double)uvt_v3_length(h.normal) - 1) <= 4 * eps &&
                     uvt_v3_length(uvt_v3_sub(h.point, uvt_ray_at(ray, h.t))) == 0))
            s.wrong++;
        memset(&hn, 0, sizeof hn);
        ngot = naive_quad_hit(q, ray, 0, UVT_REAL_MAX, &hn);
        if (ngot && (hn.t != hn.t || hn.coords.x != hn.coords.x)) s.naive_nan++;
        if (!clear) continue;
        s.checked++;
        if (got != (best >= 0)) {
            s.wrong++;
            if (s.wrong < 4)
                fprintf(stderr, "  %s ray %d: got %s, reference %s\n", name, i,
                        got ? "hit" : "miss", best >= 0 ? "hit" : "miss");
            continue;
        }
        if (ngot != (best >= 0)) s.naive_wrong++;
        if (got && best >= 0) {
            /* cond at the reference hit: cond_t = (distance / size + 1) /
             * |cos incidence|; cond_ab adds the Jacobian's conditioning
             * |J|_F size / |dP/da x dP/db| (large near a collapsed edge). */
            q3 ju = qpatch_da(&q, ref.v[best]), jv = qpatch_db(&q, ref.u[best]);
            q3 nref = q3_cross(ju, jv);
            Q dl = q3_len(q3_of(ray.dir)), nl = q3_len(nref);
            Q ch = qabs(q3_dot(q3_of(ray.dir), nref)) / (dl * nl);
            Q cond_t = (ref.t[best] * dl / size + 1) / ch;
            Q cond_ab = cond_t * sqrtq(q3_dot(ju, ju) + q3_dot(jv, jv)) * size / nl;
            /* t's error as a distance along the ray, relative to the
             * distance plus the size (the scale of the coordinates involved) */
            Q et = qabs(h.t - ref.t[best]) * dl / (ref.t[best] * dl + size);
            Q ea = qabs(h.coords.x - ref.u[best]), eb = qabs(h.coords.y - ref.v[best]);
            q3 pt = q3_add(q3_of(ray.origin), q3_scale(q3_of(ray.dir), h.t));
            Q res = q3_len(q3_sub(pt, qpatch(&q, h.coords.x, h.coords.y))) / size;
            Q en = q3_len(q3_sub(q3_of(h.normal), q3_scale(nref, 1 / nl)));
            double ut = eps * (double)cond_t, uab = eps * (double)cond_ab;
            s.hits++;
            if ((double)et / ut > s.max_t) s.max_t = (double)et / ut;
            if ((double)ea / uab > s.max_ab) s.max_ab = (double)ea / uab;
            if ((double)eb / uab > s.max_ab) s.max_ab = (double)eb / uab;
            if ((double)res / ut > s.max_res) s.max_res = (double)res / ut;
            if ((double)en / uab > s.max_ab) s.max_ab = (double)en / uab;
            if (ngot) {
                Q na = qabs(hn.coords.x - ref.u[best]);
                if ((double)na > s.naive_max_ab) s.naive_max_ab = (double)na;
            }
        }
    }
    printf("  %-26s %ld rays, %ld clear of the boundary, %ld hits: wrong %ld, NaN %ld;"
           " max err / (eps cond): t %.1f, (alpha, beta, normal) %.1f, residual %.1f\n",
           name, s.rays, s.checked, s.hits, s.wrong, s.nan, s.max_t, s.max_ab, s.max_res);
    if (report_naive)
        printf("  %-26s textbook (-b +- sqrt(disc)) / 2c: wrong hit/miss %ld of %ld (%.2f%%),"
               " NaN %ld, max |alpha error| %.3g\n",
               "", s.naive_wrong, s.checked, 100.0 * (double)s.naive_wrong / (double)s.checked,
               s.naive_nan, s.naive_max_ab);
    /* Bound: a, b, c are triple products of differences of the inputs, so
     * to first order each carries a few roundings relative to its largest
     * term |p - o| |d| |e|, which exceeds f'(u) at the root by about cond;
     * u, then v and t on the ruling, add a few more. 16 roundings in units
     * of eps cond is that count with room to spare (measured: under 2). */
    CHECK_INT(s.wrong, 0);
    CHECK_INT(s.nan, 0);
    CHECK(s.max_t <= 16);
    CHECK(s.max_ab <= 16);
    CHECK(s.max_res <= 16);
    CHECK(s.checked > nrays / 2);
}

static void ray_patch_random(void)
{
    uvt_quad q;
    printf("ray vs patch (%s):\n", UVT_REAL_NAME);
    /* planar rectangle, tilted: c = d . qn = 0 exactly for every ray */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 1), uvt_v3(2, 1, 1), uvt_v3(0, 1, 0));
    ray_family("planar parallelogram", q, 10000, true);
    /* planar trapezoid in z = 0.5 x + 0.25 y + 1 (exact dyadic coordinates) */
    q = quad_make(uvt_v3(0, 0, 1), uvt_v3(1, 0, UVT_R(1.5)), uvt_v3(UVT_R(0.75), 1, UVT_R(1.625)),
                  uvt_v3(UVT_R(0.25), 1, UVT_R(1.375)));
    ray_family("planar trapezoid", q, 6000, true);
    /* planar, no two edges parallel (c != 0), same plane */
    q = quad_make(uvt_v3(0, 0, 1), uvt_v3(1, UVT_R(0.125), UVT_R(1.53125)),
                  uvt_v3(UVT_R(0.875), 1, UVT_R(1.6875)), uvt_v3(UVT_R(0.125), UVT_R(0.75), UVT_R(1.25)));
    ray_family("planar general", q, 6000, true);
    /* unit square with p2 lifted by 1e-6: c is ~1e-6 of b */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, UVT_R(1e-6)), uvt_v3(0, 1, 0));
    ray_family("nearly planar (1e-6)", q, 10000, true);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, UVT_R(1e-3)), uvt_v3(0, 1, 0));
    ray_family("nearly planar (1e-3)", q, 6000, true);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 1), uvt_v3(1, 1, 0), uvt_v3(0, 1, 1));
    ray_family("saddle", q, 10000, false);
    /* a skewed non-planar quad far from the origin (differences exact) */
    q = quad_make(uvt_v3(100, 200, 300), uvt_v3(UVT_R(102.5), 200, UVT_R(300.5)),
                  uvt_v3(UVT_R(101.75), UVT_R(201.25), 300), uvt_v3(UVT_R(99.5), 201, UVT_R(300.25)));
    ray_family("skewed, far from origin", q, 6000, false);
    /* random non-planar quads at scale 1e-2 and 1e2 */
    {
        int k;
        for (k = 0; k < 2; k++) {
            uvt_real sc = k ? UVT_R(100) : UVT_R(0.01);
            int j;
            for (j = 0; j < 4; j++) {
                static const double cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
                q.p[j] = uvt_v3(to_real((cx[j] + rnd(-0.3, 0.3)) * sc),
                                to_real((cy[j] + rnd(-0.3, 0.3)) * sc), to_real(rnd(-0.5, 0.5) * sc));
            }
            ray_family(k ? "random, scale 1e2" : "random, scale 1e-2", q, 6000, false);
        }
    }
    /* a collapsed edge (p3 = p0): a triangle-shaped patch still gets hit */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, UVT_R(0.25)), uvt_v3(0, 0, 0));
    ray_family("collapsed edge (p3 = p0)", q, 6000, false);
    /* The same triangle-shaped surface with each of the four edges
     * collapsed (the corners relabelled), in the plane and curved, and far
     * from the origin: accuracy must not depend on which edge it is. */
    {
        static const char *const names[4] = {"collapsed edge (p0 = p1)", "collapsed edge (p1 = p2)",
                                             "collapsed edge (p2 = p3)", "collapsed edge (p3 = p0)"};
        uvt_vec3 a = uvt_v3(0, 0, 0), b = uvt_v3(1, 0, 0), c = uvt_v3(1, 1, UVT_R(0.25)),
                 e = uvt_v3(UVT_R(0.25), 1, 0);
        int k, j;
        for (j = 0; j < 3; j++) {
            for (k = 0; k < 4; k++) {
                uvt_vec3 p[4], off = j == 2 ? uvt_v3(100, -50, 25) : uvt_v3(0, 0, 0);
                char name[80];
                int i;
                /* corners k and k+1 coincide; the others go round a, b, c */
                p[k] = p[(k + 1) % 4] = a;
                p[(k + 2) % 4] = b;
                p[(k + 3) % 4] = j == 1 ? e : c;
                for (i = 0; i < 4; i++) p[i] = uvt_v3_add(p[i], off);
                q = quad_make(p[0], p[1], p[2], p[3]);
                sprintf(name, "%s%s", names[k], j == 1 ? ", planar" : j == 2 ? ", far" : "");
                ray_family(name, q, 6000, false);
            }
        }
    }
}

/* ---- 3. degenerate patches, bad input, the open interval ---- */
static void ray_patch_degenerate(void)
{
    uvt_quad lines[4], q;
    uvt_hit h;
    int i, k, nan_or_hit = 0;
    lines[0] = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 1, 1), uvt_v3(2, 2, 2), uvt_v3(3, 3, 3));
    lines[1] = quad_make(uvt_v3(UVT_R(0.1), UVT_R(0.2), UVT_R(0.3)), uvt_v3(UVT_R(0.3), UVT_R(0.6), UVT_R(0.9)),
                         uvt_v3(UVT_R(0.7), UVT_R(1.4), UVT_R(2.1)), uvt_v3(UVT_R(0.2), UVT_R(0.4), UVT_R(0.6)));
    lines[2] = quad_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, 0), uvt_v3(1, 2, 0), uvt_v3(1, 2, 0));
    lines[3] = quad_make(uvt_v3(UVT_R(0.7), 1, 2), uvt_v3(UVT_R(0.7), 1, 2), uvt_v3(UVT_R(0.7), 1, 2),
                         uvt_v3(UVT_R(0.7), 1, 2));
    for (k = 0; k < 4; k++) {
        for (i = 0; i < 2000; i++) {
            /* aim exactly at a point of the segment (or the point) */
            uvt_vec3 target = uvt_quad_point(lines[k], rndr(0, 1), rndr(0, 1));
            uvt_vec3 o = uvt_v3(rndr(-3, 3), rndr(-3, 3), rndr(-3, 3));
            uvt_ray r = uvt_ray_make(o, uvt_v3_sub(target, o));
            h.t = -7;
            if (uvt_quad_hit(lines[k], r, 0, 10, &h) || h.t != -7) nan_or_hit++;
        }
    }
    CHECK_INT(nan_or_hit, 0);

    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 1, 0));
    h.t = -7;
    /* zero direction; NaN and inf anywhere; NaN limits */
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, 0)), 0, 10, &h));
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, (uvt_real)NAN)), 0, 10, &h));
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), (uvt_real)INFINITY, 1), uvt_v3(0, 0, -1)), 0, 10, &h));
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), (uvt_real)NAN, 10, &h));
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 0, (uvt_real)NAN, &h));
    q.p[2].x = (uvt_real)NAN;
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 0, 10, &h));
    q.p[2].x = (uvt_real)INFINITY;
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 0, 10, &h));
    q.p[2].x = 1;
    /* open interval: the hit is at t = 1 exactly */
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 0, 1, &h));
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 1, 10, &h));
    /* a ray in the plane of a planar quad: no hit, no NaN */
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(-1, UVT_R(0.5), 0), uvt_v3(1, 0, 0)), 0, 10, &h));
    /* parallel to the plane, off it */
    CHECK(!uvt_quad_hit(q, uvt_ray_make(uvt_v3(-1, UVT_R(0.5), 1), uvt_v3(1, 0, 0)), 0, 10, &h));
    CHECK(h.t == -7);
    /* hit tests accept NULL */
    CHECK(uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1)), 0, 10, NULL));
    /* the direction's length scales t, not the point */
    CHECK(uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.3), UVT_R(0.6), 1), uvt_v3(0, 0, UVT_R(-1e-3))), 0, UVT_REAL_MAX, &h));
    CHECK_NEAR(h.t / 1000, 1, 4 * eps);
    CHECK_NEAR(h.coords.x, 0.3, 2 * eps);
    CHECK(uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(0.3), UVT_R(0.6), 1), uvt_v3(0, 0, UVT_R(-1e3))), 0, 10, &h));
    CHECK_NEAR(h.t * 1000, 1, 4 * eps);
    CHECK_NEAR(h.point.z, 0, 4 * eps);
}

/* ---- 4. planar convex quads agree with their two triangles ---- */
static void two_triangles(void)
{
    long checked = 0, disagree = 0;
    double max_t = 0;
    int i, j;
    for (j = 0; j < 50; j++) {
        /* a convex quad on a 2^-8 grid in the plane z = 0.5 x + 0.25 y + 1,
         * so every coordinate, and the planarity, is exact */
        uvt_quad q;
        static const double cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
        int k;
        bool convex;
        do {
            for (k = 0; k < 4; k++) {
                double x = floor((cx[k] + rnd(-0.3, 0.3)) * 256) / 256;
                double y = floor((cy[k] + rnd(-0.3, 0.3)) * 256) / 256;
                q.p[k] = uvt_v3((uvt_real)x, (uvt_real)y, (uvt_real)(0.5 * x + 0.25 * y + 1));
            }
            convex = true;
            for (k = 0; k < 4; k++) {
                uvt_vec3 a = uvt_v3_sub(q.p[(k + 1) % 4], q.p[k]);
                uvt_vec3 b = uvt_v3_sub(q.p[(k + 2) % 4], q.p[(k + 1) % 4]);
                if (!(a.x * b.y - a.y * b.x > 0)) convex = false;
            }
        } while (!convex);
        for (i = 0; i < 400; i++) {
            uvt_vec3 o = uvt_v3(rndr(-0.5, 1.5), rndr(-0.5, 1.5), rndr(3, 5));
            uvt_vec3 target = uvt_v3(rndr(-0.3, 1.3), rndr(-0.3, 1.3), rndr(0, 2));
            uvt_ray r = uvt_ray_make(o, uvt_v3_sub(target, o));
            uvt_hit h;
            uvt_real t1 = 0, t2 = 0, tt;
            ref_hits ref;
            bool clear, got, g1, g2;
            int best;
            ref_patch_hits(&q, r, &ref);
            best = ref_nearest(&ref, 0, UVT_REAL_MAX, 4096 * eps, &clear);
            if (!clear) continue;
            got = uvt_quad_hit(q, r, 0, UVT_REAL_MAX, &h);
            g1 = mt_hit(q.p[0], q.p[1], q.p[2], r, &t1);
            g2 = mt_hit(q.p[0], q.p[2], q.p[3], r, &t2);
            checked++;
            (void)best;
            if (got != (g1 || g2)) {
                disagree++;
                continue;
            }
            if (!got) continue;
            tt = g1 ? t1 : t2;
            if (fabs((double)(h.t - tt)) / (double)tt > max_t) max_t = fabs((double)(h.t - tt)) / (double)tt;
        }
    }
    printf("two triangles: %ld planar rays, %ld disagree, max |t_quad - t_tri| / t = %.3g (%.1f eps)\n",
           checked, disagree, max_t, max_t / eps);
    CHECK_INT(disagree, 0);
    CHECK(max_t <= 64 * eps);
    CHECK(checked > 10000);
}

/* ---- 5. inverse bilinear ---- */
/* Newton in binary128 on h = a e1 + b e3 + a b g (the exact preimage of the
 * rounded p for the rounded corners, near the starting (a, b)). */
static void ref_newton2(const uvt_vec2 c[4], uvt_vec2 p, Q *a, Q *b)
{
    int k;
    q2 e1, e3, g, h;
    e1.x = (Q)c[1].x - c[0].x; e1.y = (Q)c[1].y - c[0].y;
    e3.x = (Q)c[3].x - c[0].x; e3.y = (Q)c[3].y - c[0].y;
    g.x = ((Q)c[2].x - c[3].x) - e1.x; g.y = ((Q)c[2].y - c[3].y) - e1.y;
    h.x = (Q)p.x - c[0].x; h.y = (Q)p.y - c[0].y;
    for (k = 0; k < 6; k++) {
        Q fx = *a * e1.x + *b * e3.x + *a * *b * g.x - h.x;
        Q fy = *a * e1.y + *b * e3.y + *a * *b * g.y - h.y;
        Q jax = e1.x + *b * g.x, jay = e1.y + *b * g.y; /* dP/da */
        Q jbx = e3.x + *a * g.x, jby = e3.y + *a * g.y; /* dP/db */
        Q det = jax * jby - jay * jbx;
        if (det == 0) return;
        *a -= (fx * jby - fy * jbx) / det;
        *b -= (jax * fy - jay * fx) / det;
    }
}

static Q qsquare_dist(Q a, Q b)
{
    Q d = 0;
    if (-a > d) d = -a;
    if (a - 1 > d) d = a - 1;
    if (-b > d) d = -b;
    if (b - 1 > d) d = b - 1;
    return d;
}

/* The reference answer under the documented rule: of the (up to two) exact
 * preimages, the one closest to [0,1]^2. The first comes from Newton started
 * at the (a, b) the point was made from; the second from the other root of
 * the binary128 quadratic, polished the same way. *tie is the difference of
 * the two distances (large when there is no second preimage). */
static void ref_inverse(const uvt_vec2 c[4], uvt_vec2 p, Q *a, Q *b, Q *tie)
{
    Q e1x = (Q)c[1].x - c[0].x, e1y = (Q)c[1].y - c[0].y;
    Q e3x = (Q)c[3].x - c[0].x, e3y = (Q)c[3].y - c[0].y;
    Q gx = ((Q)c[2].x - c[3].x) - e1x, gy = ((Q)c[2].y - c[3].y) - e1y;
    Q hx = (Q)p.x - c[0].x, hy = (Q)p.y - c[0].y;
    Q k2 = gx * e1y - gy * e1x, k1 = (hx * gy - hy * gx) - (e1x * e3y - e1y * e3x);
    Q k0 = hx * e3y - hy * e3x, disc = k1 * k1 - 4 * k0 * k2;
    *tie = 1e30;
    ref_newton2(c, p, a, b);
    if (k2 != 0 && disc >= 0) {
        Q sum = -k1 / k2, a2 = sum - *a, b2, wx, wy; /* the roots add to -k1/k2 */
        wx = e3x + a2 * gx;
        wy = e3y + a2 * gy;
        if (wx * wx + wy * wy > 0 && qabs(a2) < 1e6) {
            b2 = ((hx - a2 * e1x) * wx + (hy - a2 * e1y) * wy) / (wx * wx + wy * wy);
            ref_newton2(c, p, &a2, &b2);
            *tie = qabs(qsquare_dist(a2, b2) - qsquare_dist(*a, *b));
            if (qsquare_dist(a2, b2) < qsquare_dist(*a, *b)) {
                *a = a2;
                *b = b2;
            }
        }
    }
}

/* |J^-1| size: how much a relative perturbation eps of the quad's size moves
 * (a, b). */
static Q inverse_cond(const uvt_vec2 c[4], Q a, Q b)
{
    Q e1x = (Q)c[1].x - c[0].x, e1y = (Q)c[1].y - c[0].y;
    Q e3x = (Q)c[3].x - c[0].x, e3y = (Q)c[3].y - c[0].y;
    Q gx = ((Q)c[2].x - c[3].x) - e1x, gy = ((Q)c[2].y - c[3].y) - e1y;
    Q jax = e1x + b * gx, jay = e1y + b * gy, jbx = e3x + a * gx, jby = e3y + a * gy;
    Q det = qabs(jax * jby - jay * jbx);
    Q fro = sqrtq(jax * jax + jay * jay + jbx * jbx + jby * jby);
    Q size = sqrtq(e1x * e1x + e1y * e1y) + sqrtq(e3x * e3x + e3y * e3y);
    return fro * size / det;
}

static void make_quad2(int kind, double scale, double offx, double offy, uvt_vec2 c[4])
{
    static const double cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
    double x[4], y[4];
    int k;
    if (kind == 0) { /* parallelogram: p2 = p1 + p3 - p0, sheared and stretched */
        double ax = rnd(0.5, 2), ay = rnd(-0.5, 0.5), bx = rnd(-0.5, 0.5), by = rnd(0.5, 2);
        x[0] = 0; y[0] = 0;
        x[1] = ax; y[1] = ay;
        x[3] = bx; y[3] = by;
        x[2] = ax + bx; y[2] = ay + by;
    } else if (kind == 1) { /* skewed: a strong trapezoid / perspective quad,
                             * every corner at least asin(0.3) from straight
                             * (flatter corners are near-degenerate quads,
                             * whose conditioning is not the algorithm's) */
        double top, shift;
        int flat;
        do {
            top = rnd(0.1, 0.6);
            shift = rnd(-0.3, 0.3);
            x[0] = 0; y[0] = 0;
            x[1] = 1; y[1] = rnd(-0.2, 0.2);
            x[2] = 0.5 + shift + top / 2; y[2] = rnd(0.7, 1.2);
            x[3] = 0.5 + shift - top / 2; y[3] = rnd(0.7, 1.2);
            flat = 0;
            for (k = 0; k < 4; k++) {
                double ax = x[(k + 1) % 4] - x[k], ay = y[(k + 1) % 4] - y[k];
                double bx = x[(k + 3) % 4] - x[k], by = y[(k + 3) % 4] - y[k];
                if (ax * by - ay * bx < 0.3 * sqrt((ax * ax + ay * ay) * (bx * bx + by * by))) flat = 1;
            }
        } while (flat);
    } else if (kind == 2) { /* general convex: square corners moved by 0.25 */
        for (k = 0; k < 4; k++) {
            x[k] = cx[k] + rnd(-0.25, 0.25);
            y[k] = cy[k] + rnd(-0.25, 0.25);
        }
    } else { /* nearly a parallelogram: |k2| tiny, where threshold switches fail */
        double d = rnd(-1, 1) * 1e-3;
        x[0] = 0; y[0] = 0;
        x[1] = 1; y[1] = 0.1;
        x[3] = 0.2; y[3] = 1;
        x[2] = 1.2 + d; y[2] = 1.1 - d;
    }
    for (k = 0; k < 4; k++) c[k] = uvt_v2(to_real(x[k] * scale + offx), to_real(y[k] * scale + offy));
}

/* The common switch, for comparison: "if |k2| < 0.001 treat it as linear". */
static bool threshold_inverse(const uvt_vec2 c[4], uvt_vec2 p, uvt_vec2 *ab)
{
    uvt_vec2 e1 = uvt_v2_sub(c[1], c[0]), e3 = uvt_v2_sub(c[3], c[0]);
    uvt_vec2 g = uvt_v2_sub(uvt_v2_sub(c[2], c[3]), e1), h = uvt_v2_sub(p, c[0]);
    uvt_real k2 = uvt_v2_cross(g, e1), k1 = uvt_v2_cross(h, g) - uvt_v2_cross(e1, e3);
    uvt_real k0 = uvt_v2_cross(h, e3), a, disc;
    uvt_vec2 w;
    if (uvt_abs(k2) < UVT_R(0.001)) {
        a = -k0 / k1;
    } else {
        disc = k1 * k1 - 4 * k0 * k2;
        if (disc < 0) return false;
        a = (-k1 - uvt_sqrt(disc)) / (2 * k2);
        if (a < 0 || a > 1) a = (-k1 + uvt_sqrt(disc)) / (2 * k2);
    }
    w = uvt_v2_add(e3, uvt_v2_scale(g, a));
    *ab = uvt_v2(a, uvt_v2_dot(uvt_v2_sub(h, uvt_v2_scale(e1, a)), w) / uvt_v2_dot(w, w));
    return true;
}

static void inverse_bilinear(void)
{
    static const char *kinds[4] = { "parallelogram", "skewed", "general convex", "near-parallelogram" };
    static const double scales[5] = { 1e-2, 1e-1, 1, 1e1, 1e2 };
    double worst_all = 0, worst_rt = 0, worst_norm = 0, worst_cond8 = 0, max_cond = 0;
    int kind, si, oi, i, j;
    long fails = 0, nan = 0, thr_bad = 0, thr_n = 0, ties = 0;
    printf("inverse bilinear (%s):\n", UVT_REAL_NAME);
    for (kind = 0; kind < 4; kind++) {
        double worst_kind = 0, worst_kind_norm = 0;
        for (si = 0; si < 5; si++) {
            for (oi = 0; oi < 3; oi++) {
                double s = scales[si];
                double offx = oi == 0 ? 0 : oi == 1 ? 300 * s : 1000;
                double offy = oi == 0 ? 0 : oi == 1 ? -170 * s : 1000;
                for (j = 0; j < 20; j++) {
                    uvt_vec2 c[4];
                    uvt_quad q3d;
                    make_quad2(kind, s, offx, offy, c);
                    for (i = 0; i < 4; i++) q3d.p[i] = uvt_v3(c[i].x, c[i].y, 0);
                    for (i = 0; i < 50; i++) {
                        Q a0 = rnd(-0.05, 1.05), b0 = rnd(-0.05, 1.05), ar = a0, br = b0, cond, err, tie;
                        q3 pq = qpatch(&q3d, a0, b0);
                        uvt_vec2 p = uvt_v2(to_real(pq.x), to_real(pq.y)), ab = uvt_v2(-9, -9), tab;
                        ref_inverse(c, p, &ar, &br, &tie);
                        if (tie < (Q)1e-3) {
                            ties++;
                            continue;
                        }
                        cond = inverse_cond(c, ar, br);
                        if (!uvt_bilinear_inverse(c, p, &ab)) {
                            fails++;
                            continue;
                        }
                        if (ab.x != ab.x || ab.y != ab.y) nan++;
                        err = qabs(ab.x - ar) > qabs(ab.y - br) ? qabs(ab.x - ar) : qabs(ab.y - br);
                        if ((double)err > worst_kind) worst_kind = (double)err;
                        if (cond <= 8 && (double)err > worst_cond8) worst_cond8 = (double)err;
                        if ((double)cond > max_cond) max_cond = (double)cond;
                        if ((double)(err / cond) > worst_kind_norm) worst_kind_norm = (double)(err / cond);
                        /* round trip: P(inverse(p)) back to p, relative to size */
                        {
                            q3 back = qpatch(&q3d, ab.x, ab.y);
                            Q rt = (qabs(back.x - p.x) + qabs(back.y - p.y)) / s;
                            if ((double)rt > worst_rt) worst_rt = (double)rt;
                        }
                        if (kind == 2 && oi == 0 && threshold_inverse(c, p, &tab)) {
                            thr_n += si == 0;
                            if (si == 0 && !(qabs(tab.x - ar) <= ((Q)1e-2) && qabs(tab.y - br) <= ((Q)1e-2))) thr_bad++;
                        }
                    }
                }
            }
        }
        printf("  %-20s worst |(alpha, beta) error| %.3g (%.2f eps), worst error / cond %.2f eps\n",
               kinds[kind], worst_kind, worst_kind / eps, worst_kind_norm / eps);
        if (worst_kind > worst_all) worst_all = worst_kind;
        if (worst_kind_norm > worst_norm) worst_norm = worst_kind_norm;
    }
    printf("  skipped %ld points whose two preimages are within 1e-3 of the same distance to [0,1]^2\n", ties);
    printf("  round trip |P(inverse(p)) - p| / size: worst %.3g (%.2f eps)\n", worst_rt, worst_rt / eps);
    printf("  baseline \"|k2| < 0.001 -> linear\" at scale 0.01 (general convex): %ld of %ld "
           "(%.1f%%) off by more than 1e-2\n", thr_bad, thr_n, 100.0 * (double)thr_bad / (double)thr_n);
    CHECK_INT(fails, 0);
    CHECK_INT(nan, 0);
    /* Bound: a few roundings in k0, k1, k2 (each a sum of two 2x2 cross
     * products of exact or once-rounded differences), the stable root and the
     * projection for beta: ~8 eps relative to the size, times cond
     * (measured: about 1). */
    CHECK(worst_norm <= 8 * eps);
    CHECK(worst_rt <= 16 * eps);
    /* The absolute targets, 1e-6 in float and 1e-12 in double, over every
     * hard case, skewed quads of condition number ~50 included. In float
     * the Newton step with a double residual (lib/quad.c) makes the result
     * about half an ulp whatever the conditioning (without it: 1.18e-6 on
     * the most skewed quads); in double eps x cond is 1e-14 at worst. */
    printf("  worst error over all %.3g; over points with cond <= 8: %.3g; max cond %.1f\n",
           worst_all, worst_cond8, max_cond);
    CHECK(worst_all <= (sizeof(uvt_real) == 4 ? 1e-6 : 1e-12));
    CHECK(worst_cond8 <= (sizeof(uvt_real) == 4 ? 1e-6 : 1e-12));
}

static void inverse_degenerate(void)
{
    uvt_vec2 c[4], ab = uvt_v2(-9, -9);
    uvt_quad q;
    int i, bad = 0;
    /* collapsed to a line, through the origin or not, and to a point */
    c[0] = uvt_v2(0, 0); c[1] = uvt_v2(1, 1); c[2] = uvt_v2(2, 2); c[3] = uvt_v2(3, 3);
    for (i = 0; i < 200; i++) {
        uvt_vec2 p = uvt_v2(rndr(-3, 3), rndr(-3, 3));
        if (i == 0) p = uvt_v2(UVT_R(1.5), UVT_R(1.5)); /* on the line */
        if (uvt_bilinear_inverse(c, p, &ab)) bad++;
    }
    c[0] = uvt_v2(UVT_R(0.1), UVT_R(0.3)); c[1] = uvt_v2(UVT_R(0.2), UVT_R(0.6));
    c[2] = uvt_v2(UVT_R(0.7), UVT_R(2.1)); c[3] = uvt_v2(UVT_R(0.3), UVT_R(0.9));
    for (i = 0; i < 200; i++)
        if (uvt_bilinear_inverse(c, uvt_v2(rndr(-3, 3), rndr(-3, 3)), &ab)) bad++;
    if (uvt_bilinear_inverse(c, uvt_v2(UVT_R(0.2), UVT_R(0.6)), &ab)) bad++;
    for (i = 0; i < 4; i++) c[i] = uvt_v2(UVT_R(0.7), 2);
    if (uvt_bilinear_inverse(c, uvt_v2(UVT_R(0.7), 2), &ab)) bad++;
    if (uvt_bilinear_inverse(c, uvt_v2(1, 2), &ab)) bad++;
    CHECK_INT(bad, 0);
    CHECK(ab.x == -9 && ab.y == -9); /* never written on failure */
    /* NaN / inf input, NULL corners */
    c[0] = uvt_v2(0, 0); c[1] = uvt_v2(1, 0); c[2] = uvt_v2(1, 1); c[3] = uvt_v2(0, 1);
    CHECK(!uvt_bilinear_inverse(c, uvt_v2((uvt_real)NAN, 0), &ab));
    CHECK(!uvt_bilinear_inverse(c, uvt_v2(0, (uvt_real)INFINITY), &ab));
    CHECK(!uvt_bilinear_inverse(NULL, uvt_v2(0, 0), &ab));
    c[2].y = (uvt_real)NAN;
    CHECK(!uvt_bilinear_inverse(c, uvt_v2(0, 0), &ab));
    CHECK(ab.x == -9 && ab.y == -9);
    /* ab may be NULL: then it only answers whether a preimage exists */
    c[2].y = 1;
    CHECK(uvt_bilinear_inverse(c, uvt_v2(UVT_R(0.5), UVT_R(0.5)), NULL));
    /* a triangle-shaped quad (p3 = p0): its apex p0 maps to (0, 0) */
    c[3] = c[0];
    CHECK(uvt_bilinear_inverse(c, uvt_v2(0, 0), &ab));
    CHECK(ab.x == 0 && ab.y == 0);
    CHECK(uvt_bilinear_inverse(c, uvt_v2(UVT_R(0.5), UVT_R(0.25)), &ab)); /* P(0.5, 0.5) */
    CHECK_NEAR(ab.x, 0.5, 4 * eps);
    CHECK_NEAR(ab.y, 0.5, 4 * eps);
    /* a point beyond the fold has no real preimage: for the kite (0,0)
     * (1,0) (2,2) (0,1) and p = (-1, -2), k2 = -1, k1 = 0, k0 = -1, so
     * k1^2 - 4 k0 k2 = -4 < 0 */
    c[0] = uvt_v2(0, 0); c[1] = uvt_v2(1, 0); c[2] = uvt_v2(2, 2); c[3] = uvt_v2(0, 1);
    ab = uvt_v2(-9, -9);
    CHECK(!uvt_bilinear_inverse(c, uvt_v2(-1, -2), &ab));
    CHECK(ab.x == -9);
    /* 3D: collapsed quads refuse, NaN refuses */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 1, 1), uvt_v3(2, 2, 2), uvt_v3(3, 3, 3));
    CHECK(!uvt_quad_inverse(q, uvt_v3(1, 1, 1), &ab));
    q = quad_make(uvt_v3(1, 2, 3), uvt_v3(1, 2, 3), uvt_v3(1, 2, 3), uvt_v3(1, 2, 3));
    CHECK(!uvt_quad_inverse(q, uvt_v3(1, 2, 3), &ab));
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 1, 0));
    CHECK(!uvt_quad_inverse(q, uvt_v3(0, (uvt_real)NAN, 0), &ab));
    CHECK(ab.x == -9);
}

/* 3D inverse: random non-planar quads in random orientations; the reference
 * is the binary128 closest point (Gauss-Newton), which for a point on the
 * patch is its (alpha, beta). */
static void inverse_3d(void)
{
    double worst = 0;
    int j, i;
    long fails = 0;
    for (j = 0; j < 200; j++) {
        static const double cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
        uvt_quad q;
        q3 ax = q3_make(rnd(-1, 1), rnd(-1, 1), rnd(-1, 1)), ay, az;
        int k;
        ax = q3_scale(ax, 1 / q3_len(ax));
        ay = q3_cross(ax, q3_make(((Q)0.3), ((Q)0.5), ((Q)0.7)));
        ay = q3_scale(ay, 1 / q3_len(ay));
        az = q3_cross(ax, ay);
        for (k = 0; k < 4; k++) {
            q3 pt = q3_add(q3_add(q3_scale(ax, cx[k] + rnd(-0.2, 0.2)), q3_scale(ay, cy[k] + rnd(-0.2, 0.2))),
                           q3_scale(az, rnd(-0.2, 0.2)));
            q.p[k] = v3_of_q(q3_add(pt, q3_make(5, -3, 2)));
        }
        for (i = 0; i < 50; i++) {
            Q a = rnd(0, 1), b = rnd(0, 1), err;
            uvt_vec3 p = v3_of_q(qpatch(&q, a, b));
            uvt_vec2 ab;
            q3 pq = q3_of(p);
            for (k = 0; k < 6; k++) { /* Gauss-Newton on |P(a, b) - p|^2 */
                q3 f = q3_sub(qpatch(&q, a, b), pq), ja = qpatch_da(&q, b), jb = qpatch_db(&q, a);
                Q aa = q3_dot(ja, ja), abq = q3_dot(ja, jb), bb = q3_dot(jb, jb);
                Q ra = q3_dot(ja, f), rb = q3_dot(jb, f), det = aa * bb - abq * abq;
                a -= (bb * ra - abq * rb) / det;
                b -= (aa * rb - abq * ra) / det;
            }
            if (!uvt_quad_inverse(q, p, &ab)) {
                fails++;
                continue;
            }
            err = qabs(ab.x - a) > qabs(ab.y - b) ? qabs(ab.x - a) : qabs(ab.y - b);
            if ((double)err > worst) worst = (double)err;
        }
    }
    printf("  3D inverse on tilted non-planar quads: worst |(alpha, beta) error| %.3g (%.1f eps)\n",
           worst, worst / eps);
    CHECK_INT(fails, 0);
    /* the point is rounded to uvt_real coordinates ~6 in size: its distance
     * off the patch, up to ~6 eps, moves the projected and the closest-point
     * answers apart by that over the tilt; 256 eps covers tilts to ~45 deg */
    CHECK(worst <= 256 * eps);
}

/* ---- 6. interpolation reproduces constants exactly ---- */
static void interpolation(void)
{
    int i, inexact = 0;
    double worst = 0;
    for (i = 0; i < 20000; i++) {
        uvt_vec2 ab = uvt_v2(rndr(-0.5, 1.5), rndr(-0.5, 1.5));
        uvt_real cst = rndr(-10, 10);
        uvt_vec2 v2[4], r2;
        uvt_vec3 v3[4], r3;
        Q a = ab.x, b = ab.y, want;
        int k;
        for (k = 0; k < 4; k++) {
            v2[k] = uvt_v2(cst, UVT_R(0.1));
            v3[k] = uvt_v3(rndr(-1, 1), cst, UVT_R(0.1));
        }
        r2 = uvt_quad_interpolate_v2(ab, v2);
        r3 = uvt_quad_interpolate_v3(ab, v3);
        if (r2.x != cst || r2.y != UVT_R(0.1) || r3.y != cst || r3.z != UVT_R(0.1)) inexact++;
        want = (1 - a) * (1 - b) * v3[0].x + a * (1 - b) * v3[1].x + a * b * v3[2].x + (1 - a) * b * v3[3].x;
        if ((double)qabs(r3.x - want) > worst) worst = (double)qabs(r3.x - want);
    }
    printf("interpolation: %d constants reproduced inexactly; worst error on values in [-1, 1]: %.3g (%.1f eps)\n",
           inexact, worst, worst / eps);
    CHECK_INT(inexact, 0);
    /* three lerps, each |error| <= eps |term| with terms up to ~4 in size
     * at (a, b) in [-0.5, 1.5]^2 */
    CHECK(worst <= 16 * eps);
}

/* ---- the closed parameter square: edges and corners are hit ----
 * uvt_quad_hit accepts alpha, beta in [0, 1] with both ends included (quad.h),
 * so a ray through an edge or a corner of the patch hits it, with those
 * coordinates; just outside (by 2^-10 of the size) it misses. Rays along -z
 * at (a, b) on the unit square, on a trapezoid (p0 p1 parallel to p3 p2,
 * c = 0) and on a saddle, whose edges are straight lines between the
 * corners, so every edge point is P(a, b) for a or b in {0, 1}. */
static void closed_edges(void)
{
    uvt_quad qs[3];
    static const double ab[5] = {0, 0.25, 0.5, 0.75, 1};
    int k, i, j, edge_hits = 0, edge_rays = 0, outside_hits = 0, far_off = 0;
    qs[0] = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 1, 0));
    qs[1] = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 0), uvt_v3(UVT_R(1.5), 1, 0), uvt_v3(UVT_R(0.5), 1, 0));
    qs[2] = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 1), uvt_v3(1, 1, 0), uvt_v3(0, 1, 1));
    for (k = 0; k < 3; k++)
        for (j = 0; j < 5; j++)
            for (i = 0; i < 5; i++) {
                uvt_real a = (uvt_real)ab[i], b = (uvt_real)ab[j];
                uvt_vec3 p = uvt_quad_point(qs[k], a, b);
                uvt_hit h;
                if (i != 0 && i != 4 && j != 0 && j != 4) continue; /* the boundary only */
                edge_rays++;
                if (uvt_quad_hit(qs[k], uvt_ray_make(uvt_v3(p.x, p.y, 5), uvt_v3(0, 0, -1)), 0, 10, &h)) {
                    edge_hits++;
                    if (fabs((double)h.coords.x - ab[i]) > 8 * eps || fabs((double)h.coords.y - ab[j]) > 8 * eps)
                        far_off++;
                } else {
                    fprintf(stderr, "    quad %d: no hit at the edge point (alpha, beta) = (%g, %g)\n", k, ab[i], ab[j]);
                }
                /* Outside, across the edge or the corner. */
                {
                    uvt_real da = i == 0 ? -1 : i == 4 ? 1 : 0, db = j == 0 ? -1 : j == 4 ? 1 : 0;
                    uvt_vec3 q = uvt_quad_point(qs[k], a + da / 1024, b + db / 1024);
                    if (uvt_quad_hit(qs[k], uvt_ray_make(uvt_v3(q.x, q.y, 5), uvt_v3(0, 0, -1)), 0, 10, NULL))
                        outside_hits++;
                }
            }
    printf("closed edges: %d of %d edge and corner rays hit, %d outside hit\n", edge_hits, edge_rays,
           outside_hits);
    CHECK_INT(edge_rays, 3 * 16);
    CHECK_INT(edge_hits, edge_rays);
    CHECK_INT(far_off, 0);
    CHECK_INT(outside_hits, 0);
}

/* ---- 4. folded quads: classification and the split, against an exact
 * point-in-polygon count ----
 *
 * A grid of rays straight down onto a planar quad in z = 0: how many hit
 * outside the outline or miss inside it (the even-odd crossing number of
 * the four edges, binary128), for the bilinear patch itself and for the
 * faces uvt_mesh_split_quads makes of it. Points within 1e-9 of an edge
 * (of the outline or of a triangle) are not counted. */
static void grid_count(const char *name, uvt_quad q, bool expect_split, bool patch_folds)
{
    enum { G = 150 };
    uvt_mesh m;
    uvt_face f;
    long patch_out = 0, patch_in_missed = 0, out = 0, missed = 0, twice = 0, inside = 0;
    double minx = 1e30, maxx = -1e30, miny = 1e30, maxy = -1e30;
    int i, k;
    size_t j;
    memset(&m, 0, sizeof m);
    m.positions = malloc(4 * sizeof *m.positions);
    m.faces = malloc(sizeof *m.faces);
    if (!m.positions || !m.faces) return;
    for (k = 0; k < 4; k++) {
        m.positions[k] = q.p[k];
        f.v[k] = k;
        f.vt[k] = f.vn[k] = -1;
        if (q.p[k].x < minx) minx = q.p[k].x;
        if (q.p[k].x > maxx) maxx = q.p[k].x;
        if (q.p[k].y < miny) miny = q.p[k].y;
        if (q.p[k].y > maxy) maxy = q.p[k].y;
    }
    f.n = 4;
    m.faces[0] = f;
    m.n_positions = 4;
    m.n_faces = 1;
    m.material = -1;
    CHECK_INT(uvt_mesh_split_quads(&m), UVT_OK);
    CHECK_INT(m.n_faces, expect_split ? 2 : 1);
    for (i = 0; i < G * G; i++) {
        double px = minx - 0.05 + (maxx - minx + 0.1) * ((i % G) + 0.5) / G;
        double py = miny - 0.05 + (maxy - miny + 0.1) * ((i / G) + 0.5) / G;
        uvt_ray ray;
        bool in = false, near = false;
        int hits = 0, a, b;
        for (a = 0, b = 3; a < 4; b = a++) {
            Q ax = q.p[a].x, ay = q.p[a].y, bx = q.p[b].x, by = q.p[b].y;
            Q ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
            Q t = l2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0, dx, dy;
            if ((ay > py) != (by > py)) {
                Q c = (bx - ax) * (py - ay) - (px - ax) * (by - ay);
                if ((c > 0) == (by > ay)) in = !in;
            }
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            dx = px - (ax + t * ex), dy = py - (ay + t * ey);
            if (dx * dx + dy * dy < (Q)1e-18) near = true;
        }
        ray.origin = uvt_v3(to_real(px), to_real(py), 1);
        ray.dir = uvt_v3(0, 0, -1);
        for (j = 0; j < m.n_faces; j++) {
            const uvt_face *g = &m.faces[j];
            if (g->n == 4) {
                uvt_quad gq;
                for (k = 0; k < 4; k++) gq.p[k] = m.positions[g->v[k]];
                hits += uvt_quad_hit(gq, ray, 0, 10, NULL);
            } else {
                uvt_triangle tri;
                for (k = 0; k < 3; k++) {
                    int c0 = g->v[k], c1 = g->v[(k + 1) % 3];
                    double ex = (double)m.positions[c1].x - m.positions[c0].x;
                    double ey = (double)m.positions[c1].y - m.positions[c0].y;
                    double l2 = ex * ex + ey * ey;
                    double t = l2 > 0 ? ((px - m.positions[c0].x) * ex + (py - m.positions[c0].y) * ey) / l2 : 0;
                    double dx, dy;
                    t = t < 0 ? 0 : t > 1 ? 1 : t;
                    dx = px - (m.positions[c0].x + t * ex), dy = py - (m.positions[c0].y + t * ey);
                    if (dx * dx + dy * dy < 1e-14) near = true;
                    tri.p[k] = m.positions[g->v[k]];
                }
                hits += uvt_triangle_hit(tri, ray, 0, 10, NULL);
            }
        }
        if (near) continue;
        inside += in;
        if (uvt_quad_hit(q, ray, 0, 10, NULL) != in) {
            if (in) patch_in_missed++;
            else patch_out++;
        }
        if (hits && !in) out++;
        if (!hits && in) missed++;
        if (hits > 1) twice++;
    }
    printf("  %-24s %ld of %d points inside; as a patch: %ld outside hit, %ld inside missed;"
           " as built: %ld, %ld, hit twice %ld\n",
           name, inside, G * G, patch_out, patch_in_missed, out, missed, twice);
    if (expect_split) {
        CHECK_INT(out, 0);
        CHECK_INT(missed, 0);
        CHECK_INT(twice, 0);
        if (patch_folds) CHECK(patch_out + patch_in_missed > 0); /* it does fold out */
    }
    CHECK(inside > G * G / 20);
    uvt_mesh_free(&m);
}

static void folded_quads(void)
{
    uvt_quad q;
    int corner = -7, k;
    uvt_real tau = -7;
    printf("folded quads (%s):\n", UVT_REAL_NAME);
    /* the worked examples of quad.h */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 1, 0));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_PATCH);
    CHECK_INT(corner, -7);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 0), uvt_v3(3, 2, 0), uvt_v3(0, 1, 0));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 1), uvt_v3(1, 1, 0), uvt_v3(0, 1, 1));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 1, 0), uvt_v3(UVT_R(0.5), UVT_R(0.5), 0), uvt_v3(1, 2, 0));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_DART);
    CHECK_INT(corner, 2);
    CHECK(tau == -7);
    grid_count("dart", q, true, true);
    /* every corner as the reflex one, both windings */
    for (k = 0; k < 8; k++) {
        uvt_quad r;
        int j;
        for (j = 0; j < 4; j++) r.p[j] = k < 4 ? q.p[(j + 4 - k) % 4] : q.p[(k - j + 8) % 4];
        corner = -7;
        CHECK_INT(uvt_quad_classify(r, &corner, NULL), UVT_QUAD_DART);
        CHECK_INT(corner, k < 4 ? (2 + k) % 4 : (k - 2 + 8) % 4);
    }
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(0, 1, 0), uvt_v3(1, 1, 0));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_BOWTIE);
    CHECK_INT(corner, 0);
    CHECK(tau == UVT_R(0.5));
    /* (its patch x = a (1 - b) + (1 - a) b, y = b covers the outline
     * |x - 1/2| <= |y - 1/2| exactly, folded along b = 1/2) */
    grid_count("bow-tie", q, true, false);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(UVT_R(0.25), 1, 0), uvt_v3(1, 0, 0), uvt_v3(UVT_R(0.75), 1, 0));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_BOWTIE);
    CHECK_INT(corner, 0); /* p1 p2 crosses p3 p0 */
    grid_count("bow-tie, uneven", q, true, true);
    q = quad_make(uvt_v3(UVT_R(0.25), 1, 0), uvt_v3(1, 0, 0), uvt_v3(UVT_R(0.75), 1, 0), uvt_v3(0, 0, 0));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_BOWTIE);
    CHECK_INT(corner, 1); /* p2 p3 crosses p0 p1 */
    grid_count("bow-tie, uneven, k = 1", q, true, true);
    /* far from the origin, written in decimals (rounded): still planar */
    q = quad_make(uvt_v3(UVT_R(1000.1), UVT_R(2000.3), 0), uvt_v3(UVT_R(1002.1), UVT_R(2001.3), 0),
                  uvt_v3(UVT_R(1000.6), UVT_R(2000.8), 0), uvt_v3(UVT_R(1001.1), UVT_R(2002.3), 0));
    CHECK_INT(uvt_quad_classify(q, &corner, NULL), UVT_QUAD_DART);
    grid_count("dart, far, decimals", q, true, true);
    /* the same dart tilted out of z = 0 exactly by z = x - y: still a dart */
    {
        uvt_quad t = q;
        for (k = 0; k < 4; k++) t.p[k].z = UVT_R(0.125) * (t.p[k].x - t.p[k].y);
        CHECK_INT(uvt_quad_classify(t, &corner, NULL), UVT_QUAD_DART);
    }
    /* curved: a bow-tie with p3 lifted, a dart with its reflex corner lifted */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(0, 1, 0), uvt_v3(1, 1, UVT_R(0.25)));
    CHECK_INT(uvt_quad_classify(q, &corner, &tau), UVT_QUAD_PATCH);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 1, 0), uvt_v3(UVT_R(0.5), UVT_R(0.5), UVT_R(1e-3)), uvt_v3(1, 2, 0));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    /* convex quads stay patches, also with a straight corner or a collapsed edge */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(2, 0, 0), uvt_v3(1, 1, 0));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(1, 1, 0), uvt_v3(0, 0, 0));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(3, 0, 0), uvt_v3(2, 2, 0), uvt_v3(UVT_R(0.5), 1, 0));
    grid_count("convex", q, false, false);
    /* degenerate and bad input */
    q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), uvt_v3(2, 0, 0), uvt_v3(3, 0, 0));
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
    q.p[2].x = (uvt_real)NAN;
    CHECK_INT(uvt_quad_classify(q, NULL, NULL), UVT_QUAD_PATCH);
}

/* ---- 12. the split of bilinear.h: the same bits as before ----
 * uvt_quad_hit is uvt__bl_prepare + uvt__bl_test + uvt__bl_record, and the
 * BVH calls the same three on the corners uvt__bl_prepare stored. Here:
 * (a) the worked example of bilinear.h, number by number; (b) on many
 * hard cases (mirrored and unmirrored quads, collapsed edges, quads near
 * the flatness threshold, rays through edges and corners and an ulp
 * beside them, saddles, planar quads, quads far from the origin) the
 * three halves called the BVH's way give the bytes uvt_quad_hit gives,
 * and a digest of all those bytes equals the one the function gave before
 * the split (measured on the unsplit quad.c of 2026-12-22, so a change of
 * one bit anywhere fails). */

static uint64_t fnv_bytes(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < n; i++) h = (h ^ c[i]) * 0x100000001b3u;
    return h;
}

static uint64_t fnv_hit(uint64_t h, bool got, const uvt_hit *hit)
{
    unsigned char g = got ? 1 : 0;
    h = fnv_bytes(h, &g, 1);
    if (!got) return h;
    h = fnv_bytes(h, &hit->t, sizeof hit->t);
    h = fnv_bytes(h, &hit->point, sizeof hit->point);
    h = fnv_bytes(h, &hit->normal, sizeof hit->normal);
    return fnv_bytes(h, &hit->coords, sizeof hit->coords);
}

/* The BVH's way: prepare once, then the per-ray half and the record. */
static bool split_hit(uvt_quad q, uvt_ray ray, uvt_real tmin, uvt_real tmax, uvt_hit *hit)
{
    uvt_vec3 p[4];
    bool mirror = false;
    uvt__bl_cand c;
    if (!uvt__bl_prepare(q, p, &mirror)) return false;
    if (!uvt__bl_test(p, ray.origin, ray.dir, tmin, tmax, &c)) return false;
    uvt__bl_record(ray, &c, mirror, hit);
    return true;
}

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define NEXT_REAL nextafterf
#else
#define NEXT_REAL nextafter
#endif

/* Quad number i of the hard cases (kind = i % 8). st: the cases' own PRNG. */
static uvt_quad split_quad(int i, uint64_t *st)
{
    uvt_quad q;
    int k, kind = i % 8;
#define SR(lo, hi) ((uvt_real)((lo) + ((hi) - (lo)) * ((double)(test_splitmix(st) >> 11) * (1.0 / 9007199254740992.0))))
    for (k = 0; k < 4; k++) q.p[k] = uvt_v3(SR(-1, 1), SR(-1, 1), SR(-1, 1));
    switch (kind) {
    case 0: /* random saddle, mirrored or not */
        break;
    case 1: /* planar, p3 - p0 longer than p2 - p1: mirrored */
        q = quad_make(uvt_v3(0, 0, 0), uvt_v3(SR(1, 2), SR(-0.2, 0.2), 0), uvt_v3(SR(1, 2), SR(0.5, 1), 0),
                      uvt_v3(SR(-0.2, 0.2), SR(1.5, 3), 0));
        break;
    case 2: /* the same with p2 - p1 longer: not mirrored */
        q = quad_make(uvt_v3(0, 0, 0), uvt_v3(SR(1, 2), SR(-0.2, 0.2), 0), uvt_v3(SR(1, 2), SR(1.5, 3), 0),
                      uvt_v3(SR(-0.2, 0.2), SR(0.5, 1), 0));
        break;
    case 3: /* a collapsed edge: p2 = p1 (mirrored) or p3 = p0 */
        if (test_splitmix(st) & 1) q.p[2] = q.p[1];
        else q.p[3] = q.p[0];
        break;
    case 4: { /* near the flatness threshold: corners on a line, moved off it by k eps */
        uvt_vec3 a = q.p[0], dir = uvt_v3_sub(q.p[1], q.p[0]);
        static const double off[6] = {0, 1, 8, 16, 24, 256};
        double s = off[(i / 8) % 6] * UVT_REAL_EPSILON;
        for (k = 1; k < 4; k++) {
            uvt_vec3 side = uvt_v3(SR(-1, 1), SR(-1, 1), SR(-1, 1));
            q.p[k] = uvt_v3_add(uvt_v3_add(a, uvt_v3_scale(dir, SR(0.2, 1.5))), uvt_v3_scale(side, (uvt_real)s));
        }
        break;
    }
    case 5: /* integer corners: rays through edges and corners exactly */
        for (k = 0; k < 4; k++)
            q.p[k] = uvt_v3((uvt_real)(int)SR(-4, 5), (uvt_real)(int)SR(-4, 5), (uvt_real)(int)SR(-4, 5));
        break;
    case 6: /* far from the origin, small */
        for (k = 0; k < 4; k++) q.p[k] = uvt_v3_add(uvt_v3(1000, -500, 250), uvt_v3_scale(q.p[k], (uvt_real)0.01));
        break;
    default: /* nearly planar: a square bent by a little */
        q = quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 0, SR(-1e-4, 1e-4)), uvt_v3(1, 1, 0), uvt_v3(0, SR(0.9, 1.1), 0));
        break;
    }
#undef SR
    return q;
}

static void split_bits(void)
{
    /* (a) bilinear.h's worked example. */
    uvt_quad q = quad_make(uvt_v3(0, 0, 0), uvt_v3(2, 0, 0), uvt_v3(2, 1, 0), uvt_v3(0, 2, 0));
    uvt_ray ray = uvt_ray_make(uvt_v3(UVT_R(1.5), UVT_R(0.5), 1), uvt_v3(0, 0, -1));
    uvt_vec3 p[4];
    uvt__bl_cand c;
    uvt_hit h, h2;
    bool mirror = false;
    uint64_t st = 0x5851F42D4C957F2Du, digest = 0xcbf29ce484222325u;
    long cases = 0, hits = 0, differ = 0, mirrored = 0, left_out = 0;
    int i, j;
    memset(&c, 0, sizeof c);
    CHECK(uvt__bl_prepare(q, p, &mirror));
    CHECK(mirror);
    CHECK(p[0].x == 2 && p[1].x == 0 && p[2].y == 2 && p[3].x == 2 && p[3].y == 1);
    CHECK(uvt__bl_test(p, ray.origin, ray.dir, 0, 10, &c));
    CHECK(c.t == 1 && c.u == UVT_R(0.25) && c.v == UVT_R(0.4) && c.n.z == -1);
    uvt__bl_record(ray, &c, mirror, &h);
    CHECK(h.coords.x == UVT_R(0.75) && h.coords.y == UVT_R(0.4) && h.normal.z == 1);
    CHECK(h.point.x == UVT_R(1.5) && h.point.y == UVT_R(0.5) && h.point.z == 0);
    CHECK(uvt_quad_hit(q, ray, 0, 10, &h2) && memcmp(&h, &h2, sizeof h) == 0);
    /* A quad collapsed to a segment is rejected by the per-quad half. */
    CHECK(!uvt__bl_prepare(quad_make(uvt_v3(0, 0, 0), uvt_v3(1, 1, 1), uvt_v3(2, 2, 2), uvt_v3(3, 3, 3)), p,
                           &mirror));

    /* (c) rounding outside the box. The ray runs along y one float ulp
     * below the corners' smallest z (p1's), so it misses their box and the
     * quad; the patch test alone accepted it in float, at t = 4.5, which
     * the BVH, whose box test is exact there, could never return (found
     * by tests/test_bvh.c's hard quads). One ulp above that z (inside the
     * box, the same x) the ray still hits near p1. */
    {
        uvt_quad gq = quad_make(uvt_v3(UVT_R(-0x1.91d5cap-3), -1, UVT_R(0x1.d1552cp-4)),
                                uvt_v3(UVT_R(-0x1.fc51ap-8), -1, UVT_R(-0x1.8cd162p-6)),
                                uvt_v3(UVT_R(0x1.0520aep-7), UVT_R(-0x1.ac160ap-1), UVT_R(0x1.058c26p-5)),
                                uvt_v3(UVT_R(-0x1.ad611p-3), UVT_R(-0x1.b3b136p-1), UVT_R(0x1.492d26p-4)));
        uvt_ray gr = uvt_ray_make(uvt_v3(UVT_R(-0x1.fc51ap-8), UVT_R(-5.5), UVT_R(-0x1.8cd164p-6)), uvt_v3(0, 1, 0));
        CHECK(!uvt_quad_hit(gq, gr, 0, 100, &h));
        CHECK(!uvt_quad_hit(gq, gr, -1, 100, &h));
        gr.origin.z = UVT_R(-0x1.8cd160p-6);
        CHECK(uvt_quad_hit(gq, gr, 0, 100, &h) && h.t > UVT_R(4.49) && h.t < UVT_R(4.51));
    }

    /* (d) the box condition itself, on the box [0, 1]^3 of a bent quad.
     * It admits a point inside, a point on a face and, on a flat quad, a
     * point on its edge (what edge-aimed rays need); it refuses a point
     * 2^-80 beyond the face x = 1, whose o + t d rounds onto the face (the
     * quick answer must not take the rounded point for the exact one). */
    {
        const uvt_vec3 bent[4] = {{0, 0, 0}, {1, 0, 1}, {1, 1, 0}, {0, 1, 1}};
        const uvt_vec3 flat[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
        CHECK(uvt__bl_box_ok(bent, uvt_v3(UVT_R(0.5), UVT_R(0.5), UVT_R(-0.5)), uvt_v3(0, 0, 1), 0, 1));
        CHECK(uvt__bl_box_ok(bent, uvt_v3(1, UVT_R(0.5), UVT_R(-0.5)), uvt_v3(0, 0, 1), 0, 1));
        CHECK(uvt__bl_box_ok(flat, uvt_v3(1, UVT_R(0.5), -1), uvt_v3(0, 0, 1), 0, 1));
        CHECK(!uvt__bl_box_ok(flat, uvt_v3(UVT_R(1.5), UVT_R(0.5), -1), uvt_v3(0, 0, 1), 0, 1));
        CHECK(!uvt__bl_box_ok(bent, uvt_v3(1, UVT_R(0.5), UVT_R(-0.5)), uvt_v3(UVT_R(0x1p-80), 0, 1), 0, 1));
        /* The full test alone gives the same answers. */
        CHECK(uvt__bl_box_admits(bent, uvt_v3(UVT_R(0.5), UVT_R(0.5), UVT_R(-0.5)), uvt_v3(0, 0, 1), 0, 1));
        CHECK(uvt__bl_box_admits(flat, uvt_v3(1, UVT_R(0.5), -1), uvt_v3(0, 0, 1), 0, 1));
        CHECK(!uvt__bl_box_admits(bent, uvt_v3(1, UVT_R(0.5), UVT_R(-0.5)), uvt_v3(UVT_R(0x1p-80), 0, 1), 0, 1));
    }

    /* (b) the hard cases. */
    for (i = 0; i < 4000; i++) {
        bool m = false;
        q = split_quad(i, &st);
        if (!uvt__bl_prepare(q, p, &m)) left_out++;
        else if (m) mirrored++;
        for (j = 0; j < 24; j++) {
            uvt_real a = (uvt_real)((double)(test_splitmix(&st) >> 11) * (1.0 / 9007199254740992.0));
            uvt_real b = (uvt_real)((double)(test_splitmix(&st) >> 11) * (1.0 / 9007199254740992.0));
            uvt_vec3 o, target;
            uvt_real tmax = 100;
            bool g1, g2;
            switch (j % 6) {
            case 1: a = (uvt_real)(j % 2); break;   /* an edge at alpha = 0 or 1 */
            case 2: b = (uvt_real)(j / 6 % 2); break; /* an edge at beta = 0 or 1 */
            case 3: a = (uvt_real)(j % 2), b = (uvt_real)(j / 6 % 2); break; /* a corner */
            case 4: a = NEXT_REAL((uvt_real)(j % 2), j % 4 < 2 ? (uvt_real)INFINITY : -(uvt_real)INFINITY); break;  /* an ulp beside an edge */
            default: break;
            }
            target = uvt_quad_point(q, a, b);
            o = uvt_v3_add(target, uvt_v3((uvt_real)((int)(test_splitmix(&st) % 7) - 3) * UVT_R(0.5),
                                          (uvt_real)((int)(test_splitmix(&st) % 7) - 3) * UVT_R(0.5),
                                          (uvt_real)((int)(test_splitmix(&st) % 5) + 1) * UVT_R(0.5)));
            if (j % 6 == 5) {
                /* Along an edge's line from beyond its end. */
                uvt_vec3 e = uvt_v3_sub(q.p[(j / 6) % 4], q.p[(j / 6 + 1) % 4]);
                o = uvt_v3_add(q.p[(j / 6) % 4], e);
                target = q.p[(j / 6 + 1) % 4];
            }
            if (j == 23) tmax = uvt_v3_length(uvt_v3_sub(target, o)) * UVT_R(0.5); /* the interval cuts */
            ray = uvt_ray_make(o, uvt_v3_sub(target, o));
            memset(&h, 0x5a, sizeof h);
            memset(&h2, 0x5a, sizeof h2);
            g1 = uvt_quad_hit(q, ray, 0, tmax, &h);
            g2 = split_hit(q, ray, 0, tmax, &h2);
            if (g1 != g2 || memcmp(&h, &h2, sizeof h) != 0) differ++;
            digest = fnv_hit(digest, g1, &h);
            cases++;
            hits += g1;
        }
    }
    CHECK_INT(differ, 0);
    CHECK(mirrored > 4000 / 5 && left_out > 20 && left_out < 4000 / 8);
    CHECK(hits > cases / 3);
    printf("split: %ld rays, %ld hits, %ld of 4000 quads mirrored, %ld left out, digest %016llx\n", cases, hits,
           mirrored, left_out, (unsigned long long)digest);
    /* The digest of every record. It moved once on purpose: the box
     * condition (bvh_traverse.c, uvt__bl_box_admits) turned 124 (float) and
     * 86 (double) of these hits into misses, each checked in exact rational
     * arithmetic to be a ray whose segment misses the corners' box, or
     * meets it only beyond the reported t (1.4 % to 500 times later), so a
     * point no bilinear patch of those corners has. */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    CHECK(digest == 0xab838e57b247ac1bu);
#else
    CHECK(digest == 0x4ae1f0aa17ac955eu);
#endif
}

int main(void)
{
    worked_numbers();
    ray_patch_random();
    ray_patch_degenerate();
    folded_quads();
    two_triangles();
    closed_edges();
    inverse_bilinear();
    inverse_degenerate();
    inverse_3d();
    interpolation();
    split_bits();
    return check_done();
}
