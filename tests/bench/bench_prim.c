/* tests/bench/bench_prim.c - speed and error of every primitive uvtrace
 * offers, in the precision this program is compiled for (uvt_real), on the
 * same inputs for every variant (issue 5, part 1).
 *
 *   sphere          textbook quadratic  vs  robust (Haines et al. 2019)
 *   triangle        Moeller-Trumbore    vs  watertight (Woop et al. 2013)
 *   quad            bilinear patch      vs  two watertight triangles
 *   inverse bilin.  textbook (|k2| < 1e-3 switch, written here) vs library
 *   sphere (u, v)   chapter acos        vs  atan2 (well-conditioned)
 *   sampling        nearest             vs  bilinear, each also as the
 *                   textbook version (uvt_image_sample_chapter), measured
 *                   against the exact sampler's definition
 *
 * For each variant and input set: median ns per call over bench_reps()
 * timed repetitions after a warm-up (min and max shown), and the error
 * against a binary128 (__float128) reference of the same rounded inputs:
 * max and p99.99, wrong hit/miss decisions, leaks and NaNs.
 *
 * Usage: bench_prim [--quick] [--sampling] [--csv FILE] (--sampling: only
 * the texture lookups). The table goes to stdout, the progress to stderr,
 * one CSV row per (variant, inputs) to FILE.
 */
#include <math.h>
#include <quadmath.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

typedef __float128 Q;
typedef struct q3 { Q x, y, z; } q3;

static q3 q3_make(Q x, Q y, Q z) { q3 r; r.x = x; r.y = y; r.z = z; return r; }
static q3 q3_of(uvt_vec3 a) { return q3_make(a.x, a.y, a.z); }
static q3 q3_sub(q3 a, q3 b) { return q3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static q3 q3_add(q3 a, q3 b) { return q3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static q3 q3_scale(q3 a, Q s) { return q3_make(a.x * s, a.y * s, a.z * s); }
static Q q3_dot(q3 a, q3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static q3 q3_cross(q3 a, q3 b)
{
    return q3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static Q qabs(Q x) { return x < 0 ? -x : x; }
static Q qmax(Q a, Q b) { return a > b ? a : b; }

static const double EPS = UVT_REAL_EPSILON;

/* ulp of uvt_real at magnitude m (m > 0): the spacing of uvt_real there. */
static double ulp_at(double m)
{
    int e;
    if (!(m > 0))
        return (double)UVT_REAL_EPSILON * 1e-30;
    frexp(m, &e); /* m = f 2^e, 0.5 <= f < 1 */
    return ldexp((double)UVT_REAL_EPSILON, e - 1);
}

static double max3abs(uvt_vec3 a)
{
    double m = fabs((double)a.x);
    if (fabs((double)a.y) > m) m = fabs((double)a.y);
    if (fabs((double)a.z) > m) m = fabs((double)a.z);
    return m;
}

static bool hit_has_nan(const uvt_hit *h)
{
    return isnan(h->t) || isnan(h->point.x) || isnan(h->point.y) || isnan(h->point.z) || isnan(h->normal.x) ||
           isnan(h->normal.y) || isnan(h->normal.z) || isnan(h->coords.x) || isnan(h->coords.y) ||
           isnan(h->coords.z);
}

static uvt_real rr(bench_rng *g, double lo, double hi) { return (uvt_real)bench_rng_range(g, lo, hi); }

/* ---- Results ------------------------------------------------------------ */

typedef struct result {
    const char *prim, *variant, *inputs, *unit;
    size_t n;
    bench_stats ns;
    double err_max, err_p9999;
    long wrong, leaks, nans;
    double hit_rate;
} result;

static FILE *csv;

static void emit(const result *r)
{
    printf("%-15s %-22s %-14s %8.2f [%7.2f %7.2f] %11.3g %11.3g %-9s %7ld %6ld %5ld %6.3f\n", r->prim, r->variant,
           r->inputs, r->ns.median, r->ns.min, r->ns.max, r->err_max, r->err_p9999, r->unit, r->wrong, r->leaks,
           r->nans, r->hit_rate);
    fflush(stdout);
    if (csv)
        fprintf(csv, "%s,%s,%s,%s,%zu,%.4f,%.4f,%.4f,%d,%.6g,%.6g,%s,%ld,%ld,%ld,%.5f\n", UVT_REAL_NAME, r->prim,
                r->variant, r->inputs, r->n, r->ns.median, r->ns.min, r->ns.max, r->ns.n, r->err_max, r->err_p9999,
                r->unit, r->wrong, r->leaks, r->nans, r->hit_rate);
}

/* Error samples of one run, and their max and p99.99. */
typedef struct errs { double *v; size_t n; } errs;
static void errs_add(errs *e, double x) { e->v[e->n++] = x; }
static void errs_finish(errs *e, result *r)
{
    size_t i;
    r->err_max = 0;
    for (i = 0; i < e->n; i++)
        if (e->v[i] > r->err_max) r->err_max = e->v[i];
    r->err_p9999 = bench_quantile(e->v, e->n, 0.9999);
}

/* ---- Timing ------------------------------------------------------------- */

typedef void (*kernel_fn)(const void *in, size_t n);

/* Median ns per call: a warm-up pass that also picks the number of passes
 * over the inputs per repetition (so one repetition lasts >= 10 ms, 3 ms in
 * quick mode), then bench_reps() timed repetitions. */
static bench_stats time_kernel(kernel_fn k, const void *in, size_t n)
{
    double t0, dt, target = bench_quick ? 0.003 : 0.010, v[16];
    int reps = bench_reps(), loops = 1, i, j;
    t0 = bench_now();
    k(in, n);
    dt = bench_now() - t0;
    if (dt < target)
        loops = (int)(target / (dt > 1e-7 ? dt : 1e-7)) + 1;
    for (i = 0; i < reps; i++) {
        t0 = bench_now();
        for (j = 0; j < loops; j++)
            k(in, n);
        v[i] = (bench_now() - t0) / ((double)loops * (double)n) * 1e9;
    }
    return bench_stats_of(v, reps);
}

/* ---- Ray-sphere --------------------------------------------------------- */

typedef struct sph_case { uvt_sphere s; uvt_ray r; } sph_case;

#define HIT_KERNEL(name, type, call)                                                                            \
    static void name(const void *in_, size_t n)                                                                 \
    {                                                                                                           \
        const type *in = (const type *)in_;                                                                     \
        double acc = 0;                                                                                         \
        size_t i;                                                                                               \
        for (i = 0; i < n; i++) {                                                                               \
            uvt_hit h;                                                                                          \
            if (call) acc += (double)h.t + (double)h.coords.x;                                                  \
        }                                                                                                       \
        bench_sink += acc;                                                                                      \
    }

HIT_KERNEL(k_sph_robust, sph_case, uvt_sphere_hit(in[i].s, in[i].r, 0, UVT_REAL_MAX, &h))
HIT_KERNEL(k_sph_text, sph_case, uvt_sphere_hit_textbook(in[i].s, in[i].r, 0, UVT_REAL_MAX, &h))

/* Inputs: "random": unit-size spheres 2 to 10 away, impact parameters 0 to
 * 1.2 r; "far": unit sphere at D = 1e3 .. 1e6 (log-uniform), impact 0 to
 * 1.2; "ground": R = 1e6 with the eye 1 above it, rays from 60 degrees
 * above the horizon to straight down (docs/NUMERICS.md). */
static void sph_generate(int set, sph_case *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        uvt_vec3 dir, o, perp, target;
        double D, b, R;
        if (set == 2) {
            double el = bench_rng_range(&g, -1.5707, 1.0472), az = bench_rng_range(&g, 0, 6.2831853);
            R = 1e6;
            c[i].s.center = uvt_v3(0, (uvt_real)-R, 0);
            c[i].s.radius = (uvt_real)R;
            o = uvt_v3(rr(&g, -10, 10), 1, rr(&g, -10, 10));
            dir = uvt_v3((uvt_real)(cos(el) * cos(az)), (uvt_real)sin(el), (uvt_real)(cos(el) * sin(az)));
            c[i].r = uvt_ray_make(o, dir);
            continue;
        }
        R = set == 0 ? bench_rng_range(&g, 0.5, 2) : 1.0;
        D = set == 0 ? bench_rng_range(&g, 2, 10) * R : pow(10.0, bench_rng_range(&g, 3, 6));
        c[i].s.center = uvt_v3_scale(bench_rng_dir(&g), (uvt_real)D);
        c[i].s.radius = (uvt_real)R;
        o = uvt_v3(rr(&g, -1, 1), rr(&g, -1, 1), rr(&g, -1, 1));
        dir = uvt_v3_normalize(uvt_v3_sub(c[i].s.center, o));
        perp = uvt_v3_normalize(uvt_v3_cross(dir, bench_rng_dir(&g)));
        b = bench_rng_range(&g, 0, 1.2) * R;
        target = uvt_v3_add(c[i].s.center, uvt_v3_scale(perp, (uvt_real)b));
        c[i].r = uvt_ray_make(o, uvt_v3_scale(uvt_v3_sub(target, o), (uvt_real)bench_rng_range(&g, 0.2, 5)));
    }
}

typedef struct ref_sph { bool hit, ambiguous; Q t; } ref_sph;

/* In binary128: f = o - c, a = d.d, b = f.d, c' = f.f - r^2, disc = b^2 - a c'
 * (products of the rounded inputs are nearly exact in 113 bits), the smaller
 * positive root. The decision is ambiguous within 4 ulps of the
 * coordinates' magnitude of the silhouette. */
static ref_sph sph_reference(uvt_sphere s, uvt_ray ray)
{
    ref_sph r;
    q3 f = q3_sub(q3_of(ray.origin), q3_of(s.center)), d = q3_of(ray.dir);
    Q a = q3_dot(d, d), b = q3_dot(f, d), c = q3_dot(f, f) - (Q)s.radius * s.radius, disc = b * b - a * c;
    Q g2 = disc / a; /* r^2 - impact^2 */
    double mag = fmax(max3abs(ray.origin), max3abs(s.center));
    r.ambiguous = fabs((double)g2) < 8.0 * (double)s.radius * ulp_at(mag);
    r.hit = false;
    r.t = 0;
    if (disc >= 0) {
        Q sq = sqrtq(disc), t0 = (-b - sq) / a, t1 = (-b + sq) / a;
        if (t0 > 0) r.hit = true, r.t = t0;
        else if (t1 > 0) r.hit = true, r.t = t1;
    }
    return r;
}

static void bench_sphere(size_t n)
{
    static const char *set_name[3] = { "random", "far 1e3-1e6", "ground 1e6" };
    sph_case *c = malloc(n * sizeof *c);
    errs e;
    int set, var;
    e.v = malloc(n * sizeof *e.v);
    for (set = 0; set < 3; set++) {
        sph_generate(set, c, n, 0x5beef + (uint64_t)set);
        for (var = 0; var < 2; var++) {
            result r;
            size_t i, hits = 0;
            memset(&r, 0, sizeof r);
            r.prim = "sphere";
            r.variant = var ? "robust" : "textbook";
            r.inputs = set_name[set];
            r.unit = "ulp";
            r.n = n;
            bench_progress("sphere %s, %s inputs", r.variant, r.inputs);
            r.ns = time_kernel(var ? k_sph_robust : k_sph_text, c, n);
            e.n = 0;
            for (i = 0; i < n; i++) {
                uvt_hit h;
                bool got = var ? uvt_sphere_hit(c[i].s, c[i].r, 0, UVT_REAL_MAX, &h)
                               : uvt_sphere_hit_textbook(c[i].s, c[i].r, 0, UVT_REAL_MAX, &h);
                ref_sph ref = sph_reference(c[i].s, c[i].r);
                if (got) hits++;
                if (got && hit_has_nan(&h)) { r.nans++; continue; }
                if (got != ref.hit) {
                    if (!ref.ambiguous) r.wrong++;
                    continue;
                }
                if (got) {
                    /* Geometric residual of o + t d (from the returned t) from the
                     * surface, in ulps of the hit point's coordinates. */
                    q3 p = q3_add(q3_of(c[i].r.origin), q3_scale(q3_of(c[i].r.dir), (Q)h.t));
                    q3 f = q3_sub(p, q3_of(c[i].s.center));
                    Q res = qabs(sqrtq(q3_dot(f, f)) - (Q)c[i].s.radius);
                    double mag = fmax((double)qmax(qmax(qabs(p.x), qabs(p.y)), qabs(p.z)), (double)c[i].s.radius);
                    errs_add(&e, (double)res / ulp_at(mag));
                }
            }
            r.hit_rate = (double)hits / (double)n;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    free(e.v);
    free(c);
}

/* ---- Ray-triangle ------------------------------------------------------- */

typedef struct tri_case { uvt_triangle t; uvt_ray r; } tri_case;

HIT_KERNEL(k_tri_wt, tri_case, uvt_triangle_hit(in[i].t, in[i].r, 0, UVT_REAL_MAX, &h))
HIT_KERNEL(k_tri_mt, tri_case, uvt_triangle_hit_mt(in[i].t, in[i].r, 0, UVT_REAL_MAX, &h))

typedef struct ref_tri { bool hit; Q t, margin; } ref_tri;

/* Edge functions in binary128 (exact enough: products of differences of
 * rounded inputs). margin = the smallest barycentric weight. */
static ref_tri tri_reference(uvt_triangle tr, uvt_ray ray)
{
    ref_tri r;
    q3 o = q3_of(ray.origin), d = q3_of(ray.dir), p0 = q3_of(tr.p[0]), p1 = q3_of(tr.p[1]), p2 = q3_of(tr.p[2]);
    q3 e1 = q3_sub(p1, p0), e2 = q3_sub(p2, p0), pv = q3_cross(d, e2), tv, qv;
    Q det = q3_dot(e1, pv), u, v, w;
    r.hit = false;
    r.t = 0;
    r.margin = 0;
    if (det == 0) return r;
    tv = q3_sub(o, p0);
    u = q3_dot(tv, pv) / det;
    qv = q3_cross(tv, e1);
    v = q3_dot(d, qv) / det;
    w = 1 - u - v;
    r.t = q3_dot(e2, qv) / det;
    r.margin = u < v ? u : v;
    if (w < r.margin) r.margin = w;
    r.hit = r.margin >= 0 && r.t > 0;
    return r;
}

static double tri_residual(uvt_triangle tr, uvt_ray ray, uvt_real t)
{
    q3 p0 = q3_of(tr.p[0]), nrm = q3_cross(q3_sub(q3_of(tr.p[1]), p0), q3_sub(q3_of(tr.p[2]), p0));
    q3 x = q3_add(q3_of(ray.origin), q3_scale(q3_of(ray.dir), (Q)t));
    Q dist = qabs(q3_dot(q3_sub(x, p0), nrm)) / sqrtq(q3_dot(nrm, nrm));
    double mag = fmax(fmax(max3abs(tr.p[0]), max3abs(tr.p[1])), max3abs(tr.p[2]));
    return (double)dist / ulp_at(mag);
}

/* Random triangles in [-1, 1]^3 (and 1e3 away for a third of them), rays
 * from about 3 away at points with barycentrics in [-0.2, 1.2]. */
static void tri_generate(tri_case *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        uvt_vec3 off = i % 3 == 2 ? uvt_v3_scale(bench_rng_dir(&g), 1000) : uvt_v3(0, 0, 0), tgt, o;
        double s = bench_rng_range(&g, -0.2, 1.2), t = bench_rng_range(&g, -0.2, 1.2 - s);
        int k;
        for (k = 0; k < 3; k++)
            c[i].t.p[k] = uvt_v3_add(off, uvt_v3(rr(&g, -1, 1), rr(&g, -1, 1), rr(&g, -1, 1)));
        tgt = uvt_v3_add(c[i].t.p[0], uvt_v3_add(uvt_v3_scale(uvt_v3_sub(c[i].t.p[1], c[i].t.p[0]), (uvt_real)s),
                                                 uvt_v3_scale(uvt_v3_sub(c[i].t.p[2], c[i].t.p[0]), (uvt_real)t)));
        o = uvt_v3_add(tgt, uvt_v3_scale(bench_rng_dir(&g), 3));
        c[i].r = uvt_ray_make(o, uvt_v3_sub(tgt, o));
    }
}

/* The faces of m as triangles (a quad as two: p0 p1 p2 and p0 p2 p3). */
static uvt_triangle *mesh_triangles(const uvt_mesh *m, size_t *count)
{
    uvt_triangle *t = malloc(2 * m->n_faces * sizeof *t);
    size_t i, k = 0;
    for (i = 0; i < m->n_faces; i++) {
        const uvt_face *f = &m->faces[i];
        t[k].p[0] = m->positions[f->v[0]], t[k].p[1] = m->positions[f->v[1]], t[k].p[2] = m->positions[f->v[2]];
        k++;
        if (f->n == 4) {
            t[k].p[0] = m->positions[f->v[0]], t[k].p[1] = m->positions[f->v[2]];
            t[k].p[2] = m->positions[f->v[3]];
            k++;
        }
    }
    *count = k;
    return t;
}

/* Rays aimed within an ulp of the shared edges and vertices of a closed
 * 512-triangle mesh: a ray that hits none of its triangles is a leak. For
 * timing, each ray is paired with a triangle next to its edge point. */
static void bench_triangle(size_t n)
{
    tri_case *c = malloc(n * sizeof *c);
    uvt_ray *rays = malloc(n * sizeof *rays);
    uvt_mesh mesh;
    uvt_triangle *tris;
    size_t ntri, i, j;
    errs e;
    int set, var;
    e.v = malloc(n * sizeof *e.v);
    bench_mesh_generate(512, 0, &mesh);
    tris = mesh_triangles(&mesh, &ntri);
    for (set = 0; set < 2; set++) {
        size_t nl = set ? (bench_quick ? n / 10 : n / 4) : n;
        if (set == 0) {
            tri_generate(c, n, 0x7a1e);
        } else {
            bench_edge_rays(&mesh, nl, 0xed6e, rays);
            for (i = 0; i < nl; i++) {
                /* pair with the triangle whose hit is nearest (by watertight test),
                 * else any triangle: the timing then mixes hits and misses. */
                c[i].r = rays[i];
                c[i].t = tris[i % ntri];
                for (j = 0; j < ntri; j++)
                    if (tri_reference(tris[j], rays[i]).margin > -1e-9 && tri_reference(tris[j], rays[i]).hit) {
                        c[i].t = tris[j];
                        break;
                    }
            }
        }
        for (var = 0; var < 2; var++) {
            result r;
            size_t hits = 0;
            memset(&r, 0, sizeof r);
            r.prim = "triangle";
            r.variant = var ? "watertight" : "Moeller-Trumbore";
            r.inputs = set ? "edge-aimed" : "random";
            r.unit = "ulp";
            r.n = nl;
            bench_progress("triangle %s, %s inputs", r.variant, r.inputs);
            r.ns = time_kernel(var ? k_tri_wt : k_tri_mt, c, nl);
            e.n = 0;
            for (i = 0; i < nl; i++) {
                uvt_hit h;
                bool got = var ? uvt_triangle_hit(c[i].t, c[i].r, 0, UVT_REAL_MAX, &h)
                               : uvt_triangle_hit_mt(c[i].t, c[i].r, 0, UVT_REAL_MAX, &h);
                if (got) hits++;
                if (got && hit_has_nan(&h)) { r.nans++; continue; }
                if (set == 0) {
                    ref_tri ref = tri_reference(c[i].t, c[i].r);
                    if (got != ref.hit) {
                        if (fabs((double)ref.margin) > 64 * EPS) r.wrong++;
                        continue;
                    }
                } else {
                    /* leak test against the whole closed mesh */
                    bool any = false;
                    for (j = 0; j < ntri && !any; j++) {
                        uvt_hit hh;
                        any = var ? uvt_triangle_hit(tris[j], rays[i], 0, UVT_REAL_MAX, &hh)
                                  : uvt_triangle_hit_mt(tris[j], rays[i], 0, UVT_REAL_MAX, &hh);
                        if (any && hit_has_nan(&hh)) r.nans++;
                    }
                    if (!any) r.leaks++;
                }
                if (got) errs_add(&e, tri_residual(c[i].t, c[i].r, h.t));
            }
            r.hit_rate = (double)hits / (double)nl;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    uvt_mesh_free(&mesh);
    free(tris);
    free(rays);
    free(e.v);
    free(c);
}

/* ---- Ray-quad ----------------------------------------------------------- */

typedef struct quad_case { uvt_quad q; uvt_ray r; } quad_case;

HIT_KERNEL(k_quad_patch, quad_case, uvt_quad_hit(in[i].q, in[i].r, 0, UVT_REAL_MAX, &h))

static bool quad_two_tris(uvt_quad q, uvt_ray r, uvt_hit *h)
{
    uvt_triangle a, b;
    uvt_hit ha, hb;
    bool ga, gb;
    a.p[0] = q.p[0], a.p[1] = q.p[1], a.p[2] = q.p[2];
    b.p[0] = q.p[0], b.p[1] = q.p[2], b.p[2] = q.p[3];
    ga = uvt_triangle_hit(a, r, 0, UVT_REAL_MAX, &ha);
    gb = uvt_triangle_hit(b, r, 0, ga ? ha.t : UVT_REAL_MAX, &hb);
    if (gb) { *h = hb; return true; }
    if (ga) { *h = ha; return true; }
    return false;
}

static void k_quad_tris(const void *in_, size_t n)
{
    const quad_case *in = (const quad_case *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        uvt_hit h;
        if (quad_two_tris(in[i].q, in[i].r, &h)) acc += (double)h.t;
    }
    bench_sink += acc;
}

typedef struct ref_quad { bool hit; Q t, margin, a, b; int nr; Q rt[2], ra[2], rb[2], rm[2]; } ref_quad;

/* dP/da x dP/db of the patch at (a, b), in binary128. */
static q3 quad_normal(uvt_quad qd, Q a, Q b)
{
    q3 p0 = q3_of(qd.p[0]), p1 = q3_of(qd.p[1]), p2 = q3_of(qd.p[2]), p3 = q3_of(qd.p[3]);
    q3 da = q3_add(q3_scale(q3_sub(p1, p0), 1 - b), q3_scale(q3_sub(p2, p3), b));
    q3 db = q3_add(q3_scale(q3_sub(p3, p0), 1 - a), q3_scale(q3_sub(p2, p1), a));
    return q3_cross(da, db);
}

/* Ray-patch in binary128. With P(a, b) = p0 + a e1 + b e3 + a b g and two
 * vectors u1, u2 perpendicular to d, P(a, b) - o is on the ray when
 *     A_i + a B_i + b (C_i + a D_i) = 0,   i = 1, 2
 * (A = (p0 - o).u, B = e1.u, C = e3.u, D = g.u); eliminating b leaves a
 * quadratic in a. margin = distance of (a, b) from the square's boundary. */
static ref_quad quad_reference(uvt_quad qd, uvt_ray ray)
{
    ref_quad r;
    q3 o = q3_of(ray.origin), d = q3_of(ray.dir), p0 = q3_of(qd.p[0]);
    q3 e1 = q3_sub(q3_of(qd.p[1]), p0), e3 = q3_sub(q3_of(qd.p[3]), p0);
    q3 g = q3_sub(q3_sub(q3_of(qd.p[2]), q3_of(qd.p[3])), e1), ax, u1, u2, w = q3_sub(p0, o);
    Q A1, B1, C1, D1, A2, B2, C2, D2, k2, k1, k0, roots[2];
    int nr = 0, k;
    r.hit = false;
    r.t = 0;
    r.margin = -1;
    r.a = r.b = 0;
    r.nr = 0;
    ax = qabs(d.x) <= qabs(d.y) && qabs(d.x) <= qabs(d.z) ? q3_make(1, 0, 0)
         : qabs(d.y) <= qabs(d.z)                       ? q3_make(0, 1, 0)
                                                        : q3_make(0, 0, 1);
    u1 = q3_cross(d, ax);
    u2 = q3_cross(d, u1);
    A1 = q3_dot(w, u1), B1 = q3_dot(e1, u1), C1 = q3_dot(e3, u1), D1 = q3_dot(g, u1);
    A2 = q3_dot(w, u2), B2 = q3_dot(e1, u2), C2 = q3_dot(e3, u2), D2 = q3_dot(g, u2);
    k2 = B1 * D2 - B2 * D1;
    k1 = A1 * D2 + B1 * C2 - A2 * D1 - B2 * C1;
    k0 = A1 * C2 - A2 * C1;
    if (qabs(k2) <= (Q)1e-30 * (qabs(k1) + qabs(k0))) {
        if (k1 != 0) roots[nr++] = -k0 / k1;
    } else {
        Q disc = k1 * k1 - 4 * k2 * k0;
        if (disc >= 0) {
            Q qq = -(k1 + (k1 < 0 ? -sqrtq(disc) : sqrtq(disc))) / 2;
            if (qq != 0) roots[nr++] = k0 / qq;
            roots[nr++] = qq / k2;
        }
    }
    for (k = 0; k < nr; k++) {
        Q a = roots[k], den1 = C1 + a * D1, den2 = C2 + a * D2, b, t, m;
        q3 P;
        if (qabs(den1) >= qabs(den2)) {
            if (den1 == 0) continue;
            b = -(A1 + a * B1) / den1;
        } else {
            b = -(A2 + a * B2) / den2;
        }
        P = q3_add(q3_add(p0, q3_scale(e1, a)), q3_add(q3_scale(e3, b), q3_scale(g, a * b)));
        t = q3_dot(q3_sub(P, o), d) / q3_dot(d, d);
        m = a;
        if (1 - a < m) m = 1 - a;
        if (b < m) m = b;
        if (1 - b < m) m = 1 - b;
        if (t <= 0) continue;
        r.rt[r.nr] = t, r.ra[r.nr] = a, r.rb[r.nr] = b, r.rm[r.nr] = m, r.nr++;
        if (m >= 0 && (!r.hit || t < r.t)) r.hit = true, r.t = t, r.margin = m, r.a = a, r.b = b;
        else if (!r.hit && m > r.margin) r.margin = m; /* closest miss */
    }
    return r;
}

static uvt_vec3 rot(uvt_vec3 p, double a, double b)
{
    /* rotation about y by a, then about x by b */
    double x = cos(a) * (double)p.x + sin(a) * (double)p.z, z = -sin(a) * (double)p.x + cos(a) * (double)p.z;
    double y = cos(b) * (double)p.y - sin(b) * z;
    return uvt_v3((uvt_real)x, (uvt_real)y, (uvt_real)(sin(b) * (double)p.y + cos(b) * z));
}

/* "random": perturbed unit squares (corners moved up to 0.3, so non-planar),
 * rotated; "nearly planar": squares, parallelograms and trapezoids, half
 * of them with one corner lifted by 1e-6 of their size, at scales 1e-2 to
 * 1e2, offset up to 300 sizes from the origin. Rays from 3 sizes away at
 * P(a, b) with a, b in [-0.2, 1.2]. */
static void quad_generate(int set, quad_case *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        static const double base[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
        double s = set ? pow(10.0, bench_rng_range(&g, -2, 2)) : bench_rng_range(&g, 0.5, 2);
        double ra = bench_rng_range(&g, 0, 6.28), rb = bench_rng_range(&g, -1.5, 1.5);
        double a = bench_rng_range(&g, -0.2, 1.2), b = bench_rng_range(&g, -0.2, 1.2), shear = 0, taper = 0;
        uvt_vec3 off = set ? uvt_v3_scale(bench_rng_dir(&g), (uvt_real)(s * bench_rng_range(&g, 0, 300)))
                           : uvt_v3(0, 0, 0),
                 tgt, o;
        int k, kind = (int)(i % 3);
        if (set) {
            if (kind == 1) shear = bench_rng_range(&g, -0.5, 0.5);
            if (kind == 2) taper = bench_rng_range(&g, -0.4, 0.4);
        }
        for (k = 0; k < 4; k++) {
            double x = base[k][0], y = base[k][1], z = 0;
            if (set) {
                x += shear * y;
                if (k >= 2) x += (k == 2 ? -taper : taper);
                if (k == 2 && i % 2) z = 1e-6;
            } else {
                x += bench_rng_range(&g, -0.3, 0.3), y += bench_rng_range(&g, -0.3, 0.3),
                    z = bench_rng_range(&g, -0.3, 0.3);
            }
            c[i].q.p[k] = uvt_v3_add(off, rot(uvt_v3((uvt_real)(s * x), (uvt_real)(s * y), (uvt_real)(s * z)), ra, rb));
        }
        tgt = uvt_quad_point(c[i].q, (uvt_real)a, (uvt_real)b);
        o = uvt_v3_add(tgt, uvt_v3_scale(bench_rng_dir(&g), (uvt_real)(3 * s)));
        c[i].r = uvt_ray_make(o, uvt_v3_sub(tgt, o));
    }
}

static bool face_hit(const uvt_mesh *m, size_t fi, uvt_ray r, int patch, uvt_hit *h)
{
    const uvt_face *f = &m->faces[fi];
    if (f->n == 3) {
        uvt_triangle t;
        t.p[0] = m->positions[f->v[0]], t.p[1] = m->positions[f->v[1]], t.p[2] = m->positions[f->v[2]];
        return uvt_triangle_hit(t, r, 0, UVT_REAL_MAX, h);
    } else {
        uvt_quad q;
        int k;
        for (k = 0; k < 4; k++) q.p[k] = m->positions[f->v[k]];
        return patch ? uvt_quad_hit(q, r, 0, UVT_REAL_MAX, h) : quad_two_tris(q, r, h);
    }
}

static void bench_quad(size_t n)
{
    static const char *set_name[3] = { "random", "nearly planar", "edge-aimed" };
    quad_case *c = malloc(n * sizeof *c);
    uvt_ray *rays = malloc(n * sizeof *rays);
    uvt_mesh mesh;
    errs e;
    int set, var;
    size_t i, j;
    e.v = malloc(n * sizeof *e.v);
    bench_mesh_generate(256, 1, &mesh);
    for (set = 0; set < 3; set++) {
        size_t nl = set == 2 ? (bench_quick ? n / 10 : n / 4) : n;
        if (set < 2) {
            quad_generate(set, c, n, 0x9a4d + (uint64_t)set);
        } else {
            size_t q = 0;
            bench_edge_rays(&mesh, nl, 0xed6f, rays);
            for (i = 0; i < mesh.n_faces && mesh.faces[i].n != 4; i++) {}
            q = i;
            for (i = 0; i < nl; i++) {
                int k;
                c[i].r = rays[i];
                for (j = 0; j < mesh.n_faces; j++) {
                    size_t fj = (j + i) % mesh.n_faces;
                    uvt_quad qq;
                    if (mesh.faces[fj].n != 4) continue;
                    for (k = 0; k < 4; k++) qq.p[k] = mesh.positions[mesh.faces[fj].v[k]];
                    if (quad_reference(qq, rays[i]).margin > -1e-6) { q = fj; break; }
                }
                for (k = 0; k < 4; k++) c[i].q.p[k] = mesh.positions[mesh.faces[q].v[k]];
            }
        }
        for (var = 0; var < 2; var++) {
            result r;
            size_t hits = 0;
            memset(&r, 0, sizeof r);
            r.prim = "quad";
            r.variant = var ? "bilinear patch" : "two triangles";
            r.inputs = set_name[set];
            r.unit = "ulp";
            r.n = nl;
            bench_progress("quad %s, %s inputs", r.variant, r.inputs);
            r.ns = time_kernel(var ? k_quad_patch : k_quad_tris, c, nl);
            e.n = 0;
            for (i = 0; i < nl; i++) {
                uvt_hit h;
                bool got = var ? uvt_quad_hit(c[i].q, c[i].r, 0, UVT_REAL_MAX, &h) : quad_two_tris(c[i].q, c[i].r, &h);
                ref_quad ref = quad_reference(c[i].q, c[i].r);
                if (got) hits++;
                if (got && hit_has_nan(&h)) { r.nans++; continue; }
                if (set == 2) {
                    bool any = false;
                    for (j = 0; j < mesh.n_faces && !any; j++) {
                        uvt_hit hh;
                        any = face_hit(&mesh, j, rays[i], var, &hh);
                    }
                    if (!any) r.leaks++;
                } else if (got != ref.hit) {
                    if (fabs((double)ref.margin) > 1e-4) r.wrong++;
                    continue;
                }
                if (got) {
                    /* distance of o + t d from the patch, to first order: the
                     * distance along the ray to the true intersection nearest to
                     * it (of the patch's surface, within 1e-3 of the square)
                     * times the cosine of the incidence there, in ulps of the
                     * coordinates' magnitude */
                    double mag = fmax(fmax(max3abs(c[i].q.p[0]), max3abs(c[i].q.p[2])), max3abs(h.point));
                    q3 d = q3_of(c[i].r.dir), nq;
                    int k, best = -1;
                    Q dl;
                    for (k = 0; k < ref.nr; k++)
                        if (ref.rm[k] > (Q)-1e-3 && (best < 0 || qabs(ref.rt[k] - (Q)h.t) < qabs(ref.rt[best] - (Q)h.t)))
                            best = k;
                    if (best < 0) { r.wrong++; continue; }
                    nq = quad_normal(c[i].q, ref.ra[best], ref.rb[best]);
                    dl = qabs((Q)h.t - ref.rt[best]) * qabs(q3_dot(d, nq)) / sqrtq(q3_dot(nq, nq));
                    errs_add(&e, (double)dl / ulp_at(mag));
                }
            }
            r.hit_rate = (double)hits / (double)nl;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    uvt_mesh_free(&mesh);
    free(rays);
    free(e.v);
    free(c);
}

/* ---- Inverse bilinear --------------------------------------------------- */

typedef struct inv_case { uvt_vec2 c[4]; uvt_vec2 p; } inv_case;

/* The textbook inverse (as in many tutorials): the same quadratic
 * k2 a^2 + k1 a + k0 = 0 as the library, but solved with
 * (-k1 -+ sqrt(k1^2 - 4 k0 k2)) / 2 k2 and a fixed switch to the linear
 * root when |k2| < 1e-3. Written here for comparison; not in the library. */
static bool inverse_textbook(const uvt_vec2 c[4], uvt_vec2 p, uvt_vec2 *ab)
{
    uvt_vec2 e1 = uvt_v2_sub(c[1], c[0]), e3 = uvt_v2_sub(c[3], c[0]), h = uvt_v2_sub(p, c[0]);
    uvt_vec2 g = uvt_v2_sub(uvt_v2_sub(c[2], c[3]), e1), w;
    uvt_real k2 = uvt_v2_cross(g, e1), k1 = uvt_v2_cross(h, g) - uvt_v2_cross(e1, e3), k0 = uvt_v2_cross(h, e3), a;
    if (uvt_abs(k2) < UVT_R(1e-3)) {
        if (k1 == 0) return false;
        a = -k0 / k1;
    } else {
        uvt_real disc = k1 * k1 - 4 * k0 * k2, sq;
        if (disc < 0) return false;
        sq = uvt_sqrt(disc);
        a = (-k1 - sq) / (2 * k2);
        if (a < 0 || a > 1) a = (-k1 + sq) / (2 * k2);
    }
    w = uvt_v2_add(e3, uvt_v2_scale(g, a));
    ab->x = a;
    ab->y = uvt_v2_dot(uvt_v2_sub(h, uvt_v2_scale(e1, a)), w) / uvt_v2_dot(w, w);
    return true;
}

static void k_inv_lib(const void *in_, size_t n)
{
    const inv_case *in = (const inv_case *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        uvt_vec2 ab;
        if (uvt_bilinear_inverse(in[i].c, in[i].p, &ab)) acc += (double)ab.x + (double)ab.y;
    }
    bench_sink += acc;
}

static void k_inv_text(const void *in_, size_t n)
{
    const inv_case *in = (const inv_case *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        uvt_vec2 ab;
        if (inverse_textbook(in[i].c, in[i].p, &ab)) acc += (double)ab.x + (double)ab.y;
    }
    bench_sink += acc;
}

/* Reference preimage of the rounded p, in binary128: the root nearest to
 * the unit square. */
static bool inv_reference(const inv_case *ic, Q *ra, Q *rb)
{
    Q x0 = ic->c[0].x, y0 = ic->c[0].y;
    Q e1x = (Q)ic->c[1].x - x0, e1y = (Q)ic->c[1].y - y0, e3x = (Q)ic->c[3].x - x0, e3y = (Q)ic->c[3].y - y0;
    Q gx = (Q)ic->c[2].x - ic->c[3].x - e1x, gy = (Q)ic->c[2].y - ic->c[3].y - e1y;
    Q hx = (Q)ic->p.x - x0, hy = (Q)ic->p.y - y0;
    Q k2 = gx * e1y - gy * e1x, k1 = (hx * gy - hy * gx) - (e1x * e3y - e1y * e3x), k0 = hx * e3y - hy * e3x;
    Q roots[2], best = (Q)1e30;
    int nr = 0, k;
    bool ok = false;
    if (k2 == 0) {
        if (k1 == 0) return false;
        roots[nr++] = -k0 / k1;
    } else {
        Q disc = k1 * k1 - 4 * k0 * k2, qq;
        if (disc < 0) return false;
        qq = -(k1 + (k1 < 0 ? -sqrtq(disc) : sqrtq(disc))) / 2;
        if (qq != 0) roots[nr++] = k0 / qq;
        roots[nr++] = qq / k2;
    }
    for (k = 0; k < nr; k++) {
        Q a = roots[k], wx = e3x + a * gx, wy = e3y + a * gy, b, dist;
        if (wx * wx + wy * wy == 0) continue;
        b = ((hx - a * e1x) * wx + (hy - a * e1y) * wy) / (wx * wx + wy * wy);
        dist = qmax(qmax(-a, a - 1), qmax(-b, b - 1));
        if (dist < 0) dist = 0;
        if (dist < best) best = dist, *ra = a, *rb = b, ok = true;
    }
    return ok;
}

/* "random": convex quads (unit square corners moved up to 0.25) near the
 * origin; "hard": the same shapes at scale 1e-2, nearly parallelograms
 * (corners moved by 1e-5), and quads offset by (1000, 1000). p = P(a, b)
 * with a, b uniform in [0, 1], rounded. */
static void inv_generate(int set, inv_case *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        static const double base[4][2] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
        int kind = set ? (int)(i % 3) : -1, k;
        double s = kind == 0 ? 0.01 : 1, jit = kind == 1 ? 1e-5 : 0.25, ox = kind == 2 ? 1000 : 0;
        double a = bench_rng_unit(&g), b = bench_rng_unit(&g), P[4][2], x, y;
        for (k = 0; k < 4; k++) {
            P[k][0] = ox + s * (base[k][0] + bench_rng_range(&g, -jit, jit));
            P[k][1] = ox + s * (base[k][1] + bench_rng_range(&g, -jit, jit));
            c[i].c[k] = uvt_v2((uvt_real)P[k][0], (uvt_real)P[k][1]);
        }
        x = (1 - a) * (1 - b) * (double)c[i].c[0].x + a * (1 - b) * (double)c[i].c[1].x + a * b * (double)c[i].c[2].x +
            (1 - a) * b * (double)c[i].c[3].x;
        y = (1 - a) * (1 - b) * (double)c[i].c[0].y + a * (1 - b) * (double)c[i].c[1].y + a * b * (double)c[i].c[2].y +
            (1 - a) * b * (double)c[i].c[3].y;
        c[i].p = uvt_v2((uvt_real)x, (uvt_real)y);
    }
}

static void bench_inverse(size_t n)
{
    static const char *set_name[2] = { "random", "small/skew/far" };
    inv_case *c = malloc(n * sizeof *c);
    errs e;
    int set, var;
    e.v = malloc(n * sizeof *e.v);
    for (set = 0; set < 2; set++) {
        inv_generate(set, c, n, 0x1b1 + (uint64_t)set);
        for (var = 0; var < 2; var++) {
            result r;
            size_t i, ok = 0;
            memset(&r, 0, sizeof r);
            r.prim = "inverse bilin.";
            r.variant = var ? "stable (library)" : "textbook |k2|<1e-3";
            r.inputs = set_name[set];
            r.unit = "eps";
            r.n = n;
            bench_progress("inverse bilinear %s, %s inputs", r.variant, r.inputs);
            r.ns = time_kernel(var ? k_inv_lib : k_inv_text, c, n);
            e.n = 0;
            for (i = 0; i < n; i++) {
                uvt_vec2 ab;
                Q ra, rb;
                bool got = var ? uvt_bilinear_inverse(c[i].c, c[i].p, &ab) : inverse_textbook(c[i].c, c[i].p, &ab);
                bool ref = inv_reference(&c[i], &ra, &rb);
                if (got) ok++;
                if (got && (isnan(ab.x) || isnan(ab.y))) { r.nans++; continue; }
                if (got != ref) { r.wrong++; continue; }
                if (got) {
                    double err = fmax(fabs((double)((Q)ab.x - ra)), fabs((double)((Q)ab.y - rb)));
                    if (err > 1e-2) r.wrong++; /* a different (or no) preimage */
                    errs_add(&e, err / EPS);
                }
            }
            r.hit_rate = (double)ok / (double)n;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    free(e.v);
    free(c);
}

/* ---- Sphere (u, v) ------------------------------------------------------ */

typedef struct uv_case { uvt_sphere s; uvt_vec3 p; } uv_case;

static void k_uv_lib(const void *in_, size_t n)
{
    const uv_case *in = (const uv_case *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        uvt_vec2 uv = uvt_sphere_uv(in[i].s, in[i].p);
        acc += (double)uv.x + (double)uv.y;
    }
    bench_sink += acc;
}

static void k_uv_chapter(const void *in_, size_t n)
{
    const uv_case *in = (const uv_case *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        uvt_vec2 uv = uvt_sphere_uv_chapter(in[i].s, in[i].p);
        acc += (double)uv.x + (double)uv.y;
    }
    bench_sink += acc;
}

/* "random": points c + r dir, dir uniform; "poles": polar angle from either
 * pole log-uniform in 1e-30 .. 1e-1, a third of the points moved off the
 * sphere by +-2 ulps radially, and points on the seam (z = +-0, tiny z). */
static void uv_generate(int set, uv_case *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        double r = bench_rng_range(&g, 0.5, 2), th, ph, sc = 1;
        c[i].s.center = uvt_v3(rr(&g, -3, 3), rr(&g, -3, 3), rr(&g, -3, 3));
        c[i].s.radius = (uvt_real)r;
        th = bench_rng_range(&g, -3.14159265358979, 3.14159265358979);
        if (set == 0) {
            ph = acos(bench_rng_range(&g, -1, 1));
        } else {
            ph = pow(10.0, bench_rng_range(&g, -30, -1));
            if (i % 2) ph = 3.14159265358979323846 - ph;
            if (i % 3 == 1) sc = 1 + (i % 2 ? 2 : -2) * EPS;
            if (i % 7 == 3) th = 3.14159265358979323846, ph = bench_rng_range(&g, 0.1, 3.0);
        }
        c[i].p = uvt_v3_add(c[i].s.center, uvt_v3((uvt_real)(sc * r * cos(th) * sin(ph)), (uvt_real)(-sc * r * cos(ph)),
                                                  (uvt_real)(-sc * r * sin(th) * sin(ph))));
        if (set && i % 7 == 3) {
            /* on the seam: z - cz = -0 or a tiny negative number, where
             * (theta + pi) / 2 pi rounds to 1 */
            c[i].s.center.z = 0;
            c[i].p.z = i % 2 ? -UVT_R(0.0) : -UVT_R(1e-30);
        }
    }
}

static void bench_sphere_uv(size_t n)
{
    static const char *set_name[2] = { "random", "poles/seam" };
    uv_case *c = malloc(n * sizeof *c);
    errs e;
    int set, var;
    e.v = malloc(n * sizeof *e.v);
    for (set = 0; set < 2; set++) {
        uv_generate(set, c, n, 0xa7a2 + (uint64_t)set);
        for (var = 0; var < 2; var++) {
            result r;
            size_t i;
            memset(&r, 0, sizeof r);
            r.prim = "sphere uv";
            r.variant = var ? "atan2 (library)" : "chapter acos";
            r.inputs = set_name[set];
            r.unit = "eps";
            r.n = n;
            bench_progress("sphere (u, v) %s, %s inputs", r.variant, r.inputs);
            r.ns = time_kernel(var ? k_uv_lib : k_uv_chapter, c, n);
            e.n = 0;
            for (i = 0; i < n; i++) {
                uvt_vec2 uv = var ? uvt_sphere_uv(c[i].s, c[i].p) : uvt_sphere_uv_chapter(c[i].s, c[i].p);
                Q dx = (Q)c[i].p.x - c[i].s.center.x, dy = (Q)c[i].p.y - c[i].s.center.y, dz = (Q)c[i].p.z - c[i].s.center.z;
                Q pi = 4 * atanq(1), uref = (atan2q(-dz, dx) + pi) / (2 * pi);
                Q vref = atan2q(sqrtq(dx * dx + dz * dz), -dy) / pi, du;
                if (isnan(uv.x) || isnan(uv.y)) { r.nans++; continue; }
                if (!(uv.x >= 0 && uv.x < 1)) r.wrong++; /* u = 1 indexes texel W */
                if (dx == 0 && dz == 0) uref = (Q)uv.x;  /* the poles: any u */
                du = qabs((Q)uv.x - uref);
                if (1 - du < du) du = 1 - du; /* u is periodic */
                errs_add(&e, fmax((double)du, fabs((double)((Q)uv.y - vref))) / EPS);
            }
            r.hit_rate = 1;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    free(e.v);
    free(c);
}

/* ---- Texture sampling --------------------------------------------------- */

static uvt_image tex;
static uvt_sampler samp_near, samp_bil;

/* One kernel for the four samplers: the function and the sampler of the
 * variant being timed (an indirect call, predicted; the library's calls are
 * not inlined into this program either way). */
static uvt_color (*samp_fn)(const uvt_image *, uvt_sampler, uvt_vec2);
static uvt_sampler samp_cur;

static void k_samp(const void *in_, size_t n)
{
    const uvt_vec2 *in = (const uvt_vec2 *)in_;
    double acc = 0;
    size_t i;
    for (i = 0; i < n; i++) acc += (double)samp_fn(&tex, samp_cur, in[i]).g;
    bench_sink += acc;
}

/* Reference in binary128 with wrap = repeat (CONVENTIONS 6): x = u W,
 * y = v H counted from the bottom, the same rule on both axes; nearest
 * texel (floor x, floor y), bilinear around (x - 0.5, y - 0.5) with image.h's
 * snap of the exact fractions (f <= 4 N epsilon -> 0, f >= 1 - 4 N epsilon
 * -> the next texel), which is part of the definition. Row r from the
 * bottom is stored row H - 1 - (r mod H). Returns channel ch; *ix = the
 * nearest texel's index (for decisions). */
static Q tex_at(long i, long r, int ch)
{
    long W = tex.width, H = tex.height, j;
    i = ((i % W) + W) % W;
    j = H - 1 - ((r % H) + H) % H;
    return (Q)tex.data[((size_t)j * (size_t)W + (size_t)i) * 3 + (size_t)ch];
}

static void samp_snap(Q *i0, Q *f, int n)
{
    Q tau = 4 * (Q)n * (Q)UVT_REAL_EPSILON;
    if (*f <= tau) *f = 0;
    else if (*f >= 1 - tau) *i0 += 1, *f = 0;
}

static Q samp_reference(int bil, uvt_vec2 uv, Q dx, Q dy, int ch, long *ix)
{
    /* Without wrapping first: u W and v H are exact in binary128 for
     * |u|, |v| up to 1e4, and the integer indices are wrapped afterwards.
     * (dx, dy) moves the point by that many texels, exactly. */
    Q x = (Q)uv.x * tex.width + dx, y = (Q)uv.y * tex.height + dy;
    if (!bil) {
        long i = (long)floorq(x), r = (long)floorq(y);
        *ix = (tex.height - 1 - ((r % tex.height) + tex.height) % tex.height) * tex.width +
              ((i % tex.width) + tex.width) % tex.width;
        return tex_at(i, r, ch);
    } else {
        Q xs = x - (Q)0.5, ys = y - (Q)0.5, fi = floorq(xs), fj = floorq(ys), fx = xs - fi, fy = ys - fj;
        long i, j;
        samp_snap(&fi, &fx, tex.width);
        samp_snap(&fj, &fy, tex.height);
        i = (long)fi, j = (long)fj;
        *ix = 0;
        return (1 - fy) * ((1 - fx) * tex_at(i, j, ch) + fx * tex_at(i + 1, j, ch)) +
               fy * ((1 - fx) * tex_at(i, j + 1, ch) + fx * tex_at(i + 1, j + 1, ch));
    }
}

/* "random": (u, v) uniform in [0, 1)^2; "edges/far": texel boundaries
 * i / W exactly and an ulp either side, u = 0, -0, 1, just below 1, negative
 * coordinates, and repeats far out (|u| up to 1e4). */
static void samp_generate(int set, uvt_vec2 *c, size_t n, uint64_t seed)
{
    bench_rng g;
    size_t i;
    g.s = seed;
    for (i = 0; i < n; i++) {
        if (set == 0) {
            c[i] = uvt_v2(rr(&g, 0, 1), rr(&g, 0, 1));
            continue;
        }
        switch (i % 5) {
        case 0: {
            uvt_real u = (uvt_real)(bench_rng_next(&g) % (uint64_t)(tex.width + 1)) / (uvt_real)tex.width;
            uvt_real v = (uvt_real)(bench_rng_next(&g) % (uint64_t)(tex.height + 1)) / (uvt_real)tex.height;
            int k = (int)(bench_rng_next(&g) % 3);
            if (k == 1) u = (uvt_real)nextafter(u, 2), v = (uvt_real)nextafter(v, -1);
            if (k == 2) u = (uvt_real)nextafter(u, -1), v = (uvt_real)nextafter(v, 2);
            c[i] = uvt_v2(u, v);
            break;
        }
        case 1: {
            static const double sp[6] = { 0.0, -0.0, 1.0, 0.99999999999999989, 0.99999994, -0.5 };
            c[i] = uvt_v2((uvt_real)sp[bench_rng_next(&g) % 6], (uvt_real)sp[bench_rng_next(&g) % 6]);
            break;
        }
        case 2: c[i] = uvt_v2(rr(&g, -3, 0), rr(&g, -3, 0)); break;
        default: c[i] = uvt_v2(rr(&g, -1e4, 1e4), rr(&g, -1e4, 1e4)); break;
        }
    }
}

static void bench_sampling(size_t n)
{
    static const char *set_name[2] = { "random", "edges/far" };
    uvt_vec2 *c = malloc(n * sizeof *c);
    bench_rng g;
    errs e;
    int set, var;
    size_t i;
    g.s = 0x7e7;
    uvt_image_new(&tex, 512, 512, 3);
    for (i = 0; i < (size_t)512 * 512 * 3; i++) tex.data[i] = (float)bench_rng_unit(&g);
    samp_near.filter = UVT_FILTER_NEAREST;
    samp_bil.filter = UVT_FILTER_BILINEAR;
    samp_near.wrap_u = samp_near.wrap_v = samp_bil.wrap_u = samp_bil.wrap_v = UVT_WRAP_REPEAT;
    e.v = malloc(n * sizeof *e.v);
    for (set = 0; set < 2; set++) {
        samp_generate(set, c, n, 0x5a3 + (uint64_t)set);
        for (var = 0; var < 5; var++) {
            /* 0, 1: the exact sampler; 2, 3: the textbook one against the
             * same definition (what changes for a user who swaps them); 4:
             * the textbook bilinear against the definition moved by its
             * half texel (x + 0.5, y - 0.5), which leaves its rounding */
            static const char *vname[5] = { "nearest", "bilinear", "nearest (textbook)", "bilinear (textbook)",
                                            "textbook bil. moved" };
            int bil = var == 1 || var >= 3, chapter = var >= 2;
            Q dx = var == 4 ? (Q)0.5 : 0, dy = var == 4 ? -(Q)0.5 : 0;
            result r;
            memset(&r, 0, sizeof r);
            r.prim = "sampling";
            r.variant = vname[var];
            r.inputs = set_name[set];
            r.unit = "float eps";
            r.n = n;
            bench_progress("sampling %s, %s inputs", r.variant, r.inputs);
            samp_fn = chapter ? uvt_image_sample_chapter : uvt_image_sample;
            samp_cur = bil ? samp_bil : samp_near;
            r.ns = time_kernel(k_samp, c, n);
            e.n = 0;
            for (i = 0; i < n; i++) {
                uvt_color col = samp_fn(&tex, samp_cur, c[i]);
                float got[3];
                double err = 0;
                int ch;
                long ix;
                got[0] = col.r, got[1] = col.g, got[2] = col.b;
                if (isnan(col.r) || isnan(col.g) || isnan(col.b)) { r.nans++; continue; }
                for (ch = 0; ch < 3; ch++) {
                    double d = fabs((double)((Q)got[ch] - samp_reference(bil, c[i], dx, dy, ch, &ix)));
                    if (d > err) err = d;
                }
                if (err > 1.0 / 1024) r.wrong++; /* a visibly different colour */
                errs_add(&e, err / FLT_EPSILON);
            }
            r.hit_rate = 1;
            errs_finish(&e, &r);
            emit(&r);
        }
    }
    uvt_image_free(&tex);
    free(e.v);
    free(c);
}

int main(int argc, char **argv)
{
    const char *csv_path = NULL;
    size_t n;
    int i, sampling_only = 0;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) bench_quick = 1;
        else if (!strcmp(argv[i], "--sampling")) sampling_only = 1; /* only the texture lookups */
        else if (!strcmp(argv[i], "--csv") && i + 1 < argc) csv_path = argv[++i];
    }
    if (csv_path) {
        csv = fopen(csv_path, "w");
        if (!csv) { perror(csv_path); return 1; }
        fprintf(csv, "precision,primitive,variant,inputs,n,ns_median,ns_min,ns_max,reps,err_max,err_p9999,err_unit,"
                     "wrong,leaks,nans,hit_rate\n");
    }
    n = bench_quick ? 20000 : 200000;
    printf("\nPrimitives, uvt_real = %s: ns per call (median [min max] of %d repetitions), error against binary128\n",
           UVT_REAL_NAME, bench_reps());
    printf("%-15s %-22s %-14s %8s %17s %11s %11s %-9s %7s %6s %5s %6s\n", "primitive", "variant", "inputs", "ns",
           "[min max]", "err max", "err p99.99", "unit", "wrong", "leaks", "NaN", "hits");
    if (!sampling_only) {
        bench_sphere(n);
        bench_triangle(n);
        bench_quad(n);
        bench_inverse(n);
        bench_sphere_uv(n);
    }
    bench_sampling(n);
    if (csv) fclose(csv);
    return 0;
}
