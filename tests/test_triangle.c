/* test_triangle.c - ray-triangle intersection, barycentrics (s, t, w) and
 * their interpolation (triangle.h), in whichever precision uvt_real has.
 *
 * What is measured:
 *  - worked numbers computed by hand (header), the centroid, normals,
 *    winding, the open t-interval, the untouched hit record on a miss;
 *  - degenerate triangles, parallel rays, NaN/inf input: no hit, no NaN;
 *  - leaks: rays aimed within one ulp of the shared interior edges, and
 *    exactly at the shared vertices, of a 512-triangle jittered grid (at the
 *    origin and translated by 1e3). The watertight test must leak none;
 *    Moeller-Trumbore's leaks are printed, not asserted;
 *  - accuracy of t and (s, t, w) against a binary128 (__float128)
 *    reference on ordinary, sliver and needle triangles, against an error
 *    bound derived below from UVT_REAL_EPSILON and a condition number;
 *  - the open interval after rounding: no hit at tmin = t or tmax = t;
 *  - the wider-precision fallback: edge functions that round to exactly 0
 *    but are not 0 (binary128), where exactly the face on the exact side
 *    must be hit, alone and through a renderer's BVH.
 */
#include <quadmath.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace/render.h"
#include "uvtrace/triangle.h"

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define NEXTAFTER nextafterf
#else
#define NEXTAFTER nextafter
#endif

static const double eps = UVT_REAL_EPSILON;

typedef bool (*hit_fn)(uvt_triangle, uvt_ray, uvt_real, uvt_real, uvt_hit *);

/* ---- a fixed-seed PRNG (splitmix64) ---- */
static uint64_t rng_state = 0x5eed7a1e2013ULL;
static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}
/* uniform in [0, 1) */
static double rnd(void) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0); }
static double rnd_in(double lo, double hi) { return lo + (hi - lo) * rnd(); }
static uvt_vec3 rnd_v3(double lo, double hi)
{
    double x = rnd_in(lo, hi), y = rnd_in(lo, hi), z = rnd_in(lo, hi);
    return uvt_v3((uvt_real)x, (uvt_real)y, (uvt_real)z);
}
/* a random unit vector (double precision, then rounded) */
static uvt_vec3 rnd_unit(void)
{
    double x, y, z, l2;
    do {
        x = rnd_in(-1, 1);
        y = rnd_in(-1, 1);
        z = rnd_in(-1, 1);
        l2 = x * x + y * y + z * z;
    } while (l2 > 1 || l2 < 1e-3);
    l2 = sqrt(l2);
    return uvt_v3((uvt_real)(x / l2), (uvt_real)(y / l2), (uvt_real)(z / l2));
}

/* ---- binary128 reference ---- */
__extension__ typedef __float128 qreal;
typedef struct qv3 { qreal x, y, z; } qv3;

static qv3 qv(uvt_vec3 a)
{
    qv3 r;
    r.x = (qreal)a.x;
    r.y = (qreal)a.y;
    r.z = (qreal)a.z;
    return r;
}
static qv3 qsub(qv3 a, qv3 b)
{
    qv3 r;
    r.x = a.x - b.x;
    r.y = a.y - b.y;
    r.z = a.z - b.z;
    return r;
}
static qv3 qcross(qv3 a, qv3 b)
{
    qv3 r;
    r.x = a.y * b.z - a.z * b.y;
    r.y = a.z * b.x - a.x * b.z;
    r.z = a.x * b.y - a.y * b.x;
    return r;
}
static qreal qdot(qv3 a, qv3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static qreal qlen(qv3 a) { return sqrtq(qdot(a, a)); }
static qreal qmax(qreal a, qreal b) { return a > b ? a : b; }

/* The exact-input intersection of the ray's line with the triangle's
 * plane, by Cramer's rule in binary128, and the condition number
 *     cond = R L |d| / |N . d|
 * (R: largest vertex distance from the origin, L: longest edge, N the
 * unnormalised normal) that the error bounds below scale with. */
typedef struct ref_hit {
    bool ok; /* the line meets the plane */
    double t, stw[3], cond, R;
} ref_hit;

static ref_hit reference(uvt_triangle tri, uvt_ray ray)
{
    ref_hit r;
    qv3 p0 = qv(tri.p[0]), p1 = qv(tri.p[1]), p2 = qv(tri.p[2]);
    qv3 o = qv(ray.origin), d = qv(ray.dir);
    qv3 e1 = qsub(p1, p0), e2 = qsub(p2, p0), pv = qcross(d, e2), tv = qsub(o, p0);
    qv3 qq = qcross(tv, e1);
    qreal det = qdot(e1, pv), u, v, R, L;
    memset(&r, 0, sizeof r);
    if (det == 0) return r;
    u = qdot(tv, pv) / det;
    v = qdot(d, qq) / det;
    r.ok = true;
    r.t = (double)(qdot(e2, qq) / det);
    r.stw[0] = (double)(1 - u - v);
    r.stw[1] = (double)u;
    r.stw[2] = (double)v;
    R = qmax(qlen(qsub(p0, o)), qmax(qlen(qsub(p1, o)), qlen(qsub(p2, o))));
    L = qmax(qlen(e1), qmax(qlen(e2), qlen(qsub(p2, p1))));
    r.R = (double)R;
    r.cond = (double)(R * L * qlen(d) / fabsq(det));
    return r;
}

/* Error bounds, first order in eps = UVT_REAL_EPSILON (u = eps / 2 per
 * rounding), for a ray that hits the triangle (so every sheared vertex
 * coordinate is within 2L of the ray's trace):
 *  - translating by the origin and shearing (step 3) moves each sheared
 *    coordinate by at most 6 u R (two roundings of values <= R, the shear
 *    constant's rounding, the product's and the difference's);
 *  - each edge function (step 4) then errs by at most 4 (6 u R)(2 L) from
 *    the inputs plus 16 u L^2 <= 32 u R L from its own roundings: 80 u R L;
 *  - det = U + V + W errs by at most 3 times that, and s = U / det by
 *    (80 + 240 |s|) u R L / |det| + u <= 160 eps R L / |det| + eps, where
 *    the sheared det is |N . d| / |d_kz| >= |N . d| / |d|: K_BARY = 160.
 *  - t = sum s_i z_i with |z_i| <= R / |d_kz| <= sqrt(3) R / |d|: the
 *    distance error |dt| |d| <= sqrt(3) (3 * 160 cond + 2) eps R, K_T = 1000.
 * Moeller-Trumbore's Cramer quotients satisfy the same bounds with smaller
 * constants (its det is exactly -N . d). The bounds are loose on purpose:
 * they are proved, not fitted; the measured worst cases are printed. */
#define K_BARY 160.0
#define K_T 1000.0

/* ---- worked numbers, by hand (triangle.h) ---- */
static uvt_triangle unit_tri(void)
{
    uvt_triangle tri;
    tri.p[0] = uvt_v3(0, 0, 0);
    tri.p[1] = uvt_v3(1, 0, 0);
    tri.p[2] = uvt_v3(0, 1, 0);
    return tri;
}

static void worked_numbers(hit_fn fn, const char *name)
{
    uvt_triangle tri = unit_tri(), flipped;
    uvt_ray r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 1), uvt_v3(0, 0, -1));
    uvt_hit h;
    uvt_real third = UVT_R(1) / 3;
    uvt_vec3 x;

    printf("worked numbers: %s\n", name);
    /* Every intermediate value of the header's example is a dyadic
     * rational, so the answers are exact. */
    CHECK(fn(tri, r, 0, 10, &h));
    CHECK(h.t == 1);
    CHECK(h.coords.x == UVT_R(0.25) && h.coords.y == UVT_R(0.25) && h.coords.z == UVT_R(0.5));
    CHECK(h.point.x == UVT_R(0.25) && h.point.y == UVT_R(0.5) && h.point.z == 0);
    CHECK(h.normal.x == 0 && h.normal.y == 0 && h.normal.z == 1);

    /* the centroid: stw = (1/3, 1/3, 1/3), point = s p0 + t p1 + w p2 */
    r = uvt_ray_make(uvt_v3(third, third, 1), uvt_v3(0, 0, -1));
    CHECK(fn(tri, r, 0, 10, &h));
    CHECK_NEAR(h.coords.x, 1.0 / 3, 4 * eps);
    CHECK_NEAR(h.coords.y, 1.0 / 3, 4 * eps);
    CHECK_NEAR(h.coords.z, 1.0 / 3, 4 * eps);
    CHECK_NEAR(h.coords.x + h.coords.y + h.coords.z, 1, 4 * eps);
    x = uvt_v3_add(uvt_v3_add(uvt_v3_scale(tri.p[0], h.coords.x), uvt_v3_scale(tri.p[1], h.coords.y)),
                   uvt_v3_scale(tri.p[2], h.coords.z));
    CHECK_NEAR(h.point.x, x.x, 4 * eps);
    CHECK_NEAR(h.point.y, x.y, 4 * eps);
    CHECK_NEAR(h.point.z, x.z, 4 * eps);
    CHECK_NEAR(h.t, 1, 4 * eps);

    /* from below: still hit, the normal is not flipped toward the ray */
    r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), -2), uvt_v3(0, 0, 1));
    CHECK(fn(tri, r, 0, 10, &h));
    CHECK(h.t == 2);
    CHECK(h.normal.z == 1);
    CHECK(uvt_v3_dot(h.normal, r.dir) > 0); /* the back face */
    CHECK(h.coords.x == UVT_R(0.25) && h.coords.y == UVT_R(0.25) && h.coords.z == UVT_R(0.5));

    /* clockwise order (p0, p2, p1): the normal turns, t and w swap */
    flipped = tri;
    flipped.p[1] = tri.p[2];
    flipped.p[2] = tri.p[1];
    r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 1), uvt_v3(0, 0, -1));
    CHECK(fn(flipped, r, 0, 10, &h));
    CHECK(h.normal.z == -1);
    CHECK(h.coords.x == UVT_R(0.25) && h.coords.y == UVT_R(0.5) && h.coords.z == UVT_R(0.25));

    /* t counts multiples of |dir|: dir * 4 -> t / 4, same point */
    r.dir = uvt_v3(0, 0, -4);
    CHECK(fn(tri, r, 0, 10, &h));
    CHECK(h.t == UVT_R(0.25));
    CHECK(h.point.x == UVT_R(0.25) && h.point.y == UVT_R(0.5) && h.point.z == 0);

    /* a direction whose largest component is x, and one along -y */
    {
        uvt_triangle wall;
        wall.p[0] = uvt_v3(2, 0, 0);
        wall.p[1] = uvt_v3(2, 1, 0);
        wall.p[2] = uvt_v3(2, 0, 1); /* (p1 - p0) x (p2 - p0) = +x */
        r = uvt_ray_make(uvt_v3(0, UVT_R(0.25), UVT_R(0.5)), uvt_v3(1, 0, 0));
        CHECK(fn(wall, r, 0, 10, &h));
        CHECK(h.t == 2);
        CHECK(h.normal.x == 1);
        CHECK(h.coords.x == UVT_R(0.25) && h.coords.y == UVT_R(0.25) && h.coords.z == UVT_R(0.5));
        wall.p[0] = uvt_v3(0, -3, 0);
        wall.p[1] = uvt_v3(1, -3, 0);
        wall.p[2] = uvt_v3(0, -3, 1); /* <1 0 0> x <0 0 1> = <0 -1 0> */
        /* x = <0.5 -3 0.25> = s p0 + t p1 + w p2 = <t -3 w> */
        r = uvt_ray_make(uvt_v3(UVT_R(0.5), 0, UVT_R(0.25)), uvt_v3(0, -1, 0));
        CHECK(fn(wall, r, 0, 10, &h));
        CHECK(h.t == 3);
        CHECK(h.normal.y == -1);
        CHECK(h.coords.x == UVT_R(0.25) && h.coords.y == UVT_R(0.5) && h.coords.z == UVT_R(0.25));
    }
}

/* ---- the open interval, the untouched record, NULL ---- */
static void interval_and_record(hit_fn fn)
{
    uvt_triangle tri = unit_tri();
    uvt_ray r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 1), uvt_v3(0, 0, -1)); /* t = 1 exactly */
    uvt_hit h, sentinel;

    memset(&sentinel, 0x5a, sizeof sentinel);
    h = sentinel;
    CHECK(!fn(tri, r, 0, 1, &h));             /* t == tmax: no */
    CHECK(!fn(tri, r, 1, 10, &h));            /* t == tmin: no */
    CHECK(!fn(tri, r, 2, 10, &h));            /* behind tmin */
    CHECK(!fn(tri, r, -10, UVT_R(0.5), &h));  /* beyond tmax */
    CHECK(!fn(tri, r, 0, 0, &h));             /* empty interval */
    CHECK(memcmp(&h, &sentinel, sizeof h) == 0);
    CHECK(fn(tri, r, 0, NEXTAFTER(UVT_R(1), UVT_R(2)), &h)); /* one ulp beyond: yes */
    CHECK(h.t == 1);
    CHECK(fn(tri, r, NEXTAFTER(UVT_R(1), UVT_R(0)), 10, &h));
    CHECK(fn(tri, r, -UVT_REAL_MAX, UVT_REAL_MAX, &h));
    CHECK(fn(tri, r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
    CHECK(fn(tri, r, 0, 10, NULL));
    /* origin behind: negative t only counts if tmin allows it */
    r.origin.z = -1;
    CHECK(!fn(tri, r, 0, 10, &h));
    CHECK(fn(tri, r, -10, 0, &h));
    CHECK(h.t == -1);
    /* a miss outside the triangle leaves the record alone */
    h = sentinel;
    r = uvt_ray_make(uvt_v3(UVT_R(0.75), UVT_R(0.5), 1), uvt_v3(0, 0, -1));
    CHECK(!fn(tri, r, 0, 10, &h));
    CHECK(memcmp(&h, &sentinel, sizeof h) == 0);
}

/* ---- degenerate triangles, parallel rays, NaN and infinity ---- */
static void degenerate(hit_fn fn)
{
    uvt_hit h, sentinel;
    uvt_triangle tri, bad[4];
    uvt_vec3 p0 = uvt_v3(UVT_R(0.375), UVT_R(-1.25), UVT_R(2.5));
    uvt_vec3 e = uvt_v3(UVT_R(0.5), UVT_R(-0.25), UVT_R(0.125));
    uvt_ray r;
    int i, k, hits = 0, hits_bary = 0;
    uvt_real nan = (uvt_real)NAN, inf = (uvt_real)HUGE_VAL;

    memset(&sentinel, 0x5a, sizeof sentinel);
    /* exactly collinear (edge vectors e and 3e, exact in binary), a
     * repeated vertex, all three the same, collinear with p0 in the middle */
    bad[0].p[0] = p0;
    bad[0].p[1] = uvt_v3_add(p0, e);
    bad[0].p[2] = uvt_v3_add(p0, uvt_v3_scale(e, 3));
    bad[1].p[0] = p0;
    bad[1].p[1] = p0;
    bad[1].p[2] = uvt_v3(1, 2, 3);
    bad[2].p[0] = p0;
    bad[2].p[1] = p0;
    bad[2].p[2] = p0;
    bad[3].p[0] = uvt_v3_add(p0, e);
    bad[3].p[1] = uvt_v3_sub(p0, e);
    bad[3].p[2] = p0;
    for (k = 0; k < 4; k++) {
        for (i = 0; i < 200; i++) {
            /* aim at a point of the segment (or at the point) */
            uvt_vec3 target = uvt_v3_lerp(bad[k].p[0], bad[k].p[1], (uvt_real)rnd());
            uvt_vec3 o = uvt_v3_add(target, uvt_v3_scale(rnd_unit(), 3));
            if (i == 0) target = bad[k].p[2];
            r = uvt_ray_make(o, uvt_v3_sub(target, o));
            h = sentinel;
            if (fn(bad[k], r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h)) hits++;
            if (memcmp(&h, &sentinel, sizeof h) != 0) hits++;
        }
        CHECK(!uvt_triangle_barycentric(bad[k], p0, NULL));
        if (uvt_triangle_barycentric(bad[k], p0, &h.coords)) hits_bary++;
    }
    CHECK_INT(hits, 0);
    CHECK_INT(hits_bary, 0);

    /* rays parallel to the plane z = 0: above it, and inside it, through
     * the triangle */
    tri = unit_tri();
    h = sentinel;
    r = uvt_ray_make(uvt_v3(-1, UVT_R(0.25), 1), uvt_v3(1, UVT_R(0.125), 0));
    CHECK(!fn(tri, r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
    r.origin.z = 0;
    CHECK(!fn(tri, r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
    r = uvt_ray_make(uvt_v3(UVT_R(0.25), -1, 0), uvt_v3(0, 1, 0));
    CHECK(!fn(tri, r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
    /* the same in the plane z = 0.1 (not exact in binary) */
    for (k = 0; k < 3; k++) tri.p[k].z = UVT_R(0.1);
    r = uvt_ray_make(uvt_v3(-1, UVT_R(0.25), UVT_R(0.1)), uvt_v3(1, UVT_R(0.375), 0));
    CHECK(!fn(tri, r, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
    CHECK(memcmp(&h, &sentinel, sizeof h) == 0);

    /* NaN / infinity anywhere, and a zero direction */
    tri = unit_tri();
    r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.25), 1), uvt_v3(0, 0, -1));
    CHECK(fn(tri, r, 0, 10, NULL)); /* the baseline hits */
    {
        uvt_ray rr = r;
        uvt_triangle tt = tri;
        rr.dir.x = nan;
        CHECK(!fn(tri, rr, 0, 10, &h));
        rr = r;
        rr.dir.z = -inf;
        CHECK(!fn(tri, rr, 0, 10, &h));
        rr = r;
        rr.origin.y = nan;
        CHECK(!fn(tri, rr, 0, 10, &h));
        rr = r;
        rr.origin.z = inf;
        CHECK(!fn(tri, rr, 0, 10, &h));
        rr = r;
        rr.dir = uvt_v3(0, 0, 0);
        CHECK(!fn(tri, rr, (uvt_real)-HUGE_VAL, (uvt_real)HUGE_VAL, &h));
        tt.p[1].x = nan;
        CHECK(!fn(tt, r, 0, 10, &h));
        tt = tri;
        tt.p[2].y = inf;
        CHECK(!fn(tt, r, 0, 10, &h));
        CHECK(!fn(tri, r, nan, 10, &h));
        CHECK(!fn(tri, r, 0, nan, &h));
        CHECK(memcmp(&h, &sentinel, sizeof h) == 0);
    }
}

/* ---- the leak test ---- */
#define GRID 16                        /* 16 x 16 cells, 2 triangles each */
#define NVERT ((GRID + 1) * (GRID + 1))
#define NTRI (2 * GRID * GRID)         /* 512 */

typedef struct mesh {
    uvt_vec3 v[NVERT];
    int tri[NTRI][3];
    uvt_triangle t[NTRI];
    int edges[3 * NTRI][2]; /* interior edges (shared by two triangles) */
    int nedges;
} mesh;

static int cmp_edge(const void *a, const void *b)
{
    const int *x = (const int *)a, *y = (const int *)b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    if (x[1] != y[1]) return x[1] < y[1] ? -1 : 1;
    return 0;
}

/* A height field over the unit square: interior vertices jittered by up to
 * a quarter cell in x and y, every vertex by up to 1/20 cell in z, so no
 * triangle is steeper than about 0.3 and every ray below (slope > 0.45)
 * crosses the surface exactly once, inside it. All coordinates are rounded
 * to uvt_real once, after adding the offset, and shared by index. */
static void mesh_build(mesh *m, uvt_vec3 offset)
{
    int i, j, k, n = 0, all[3 * NTRI][2];
    double cell = 1.0 / GRID;
    for (j = 0; j <= GRID; j++)
        for (i = 0; i <= GRID; i++) {
            double x = i * cell, y = j * cell, z = rnd_in(-0.05, 0.05) * cell;
            if (i > 0 && i < GRID && j > 0 && j < GRID) {
                x += rnd_in(-0.25, 0.25) * cell;
                y += rnd_in(-0.25, 0.25) * cell;
            }
            m->v[j * (GRID + 1) + i] = uvt_v3_add(offset, uvt_v3((uvt_real)x, (uvt_real)y, (uvt_real)z));
        }
    for (j = 0; j < GRID; j++)
        for (i = 0; i < GRID; i++) {
            int v00 = j * (GRID + 1) + i, v10 = v00 + 1, v01 = v00 + GRID + 1, v11 = v01 + 1;
            int *a = m->tri[n], *b = m->tri[n + 1];
            if ((i + j) % 2 == 0) { /* diagonal v00-v11 */
                a[0] = v00, a[1] = v10, a[2] = v11;
                b[0] = v00, b[1] = v11, b[2] = v01;
            } else { /* diagonal v10-v01 */
                a[0] = v00, a[1] = v10, a[2] = v01;
                b[0] = v10, b[1] = v11, b[2] = v01;
            }
            n += 2;
        }
    for (k = 0; k < NTRI; k++) {
        for (i = 0; i < 3; i++) {
            int a = m->tri[k][i], b = m->tri[k][(i + 1) % 3];
            m->t[k].p[i] = m->v[a];
            all[3 * k + i][0] = a < b ? a : b;
            all[3 * k + i][1] = a < b ? b : a;
        }
    }
    qsort(all, 3 * NTRI, sizeof all[0], cmp_edge);
    m->nedges = 0;
    for (k = 0; k + 1 < 3 * NTRI; k++)
        if (all[k][0] == all[k + 1][0] && all[k][1] == all[k + 1][1]) {
            m->edges[m->nedges][0] = all[k][0];
            m->edges[m->nedges][1] = all[k][1];
            m->nedges++;
        }
}

/* Moves each coordinate by -1, 0 or +1 ulp at random. */
static uvt_real jiggle(uvt_real x)
{
    uint64_t r = rng_next() % 3;
    if (r == 0) return NEXTAFTER(x, (uvt_real)-HUGE_VAL);
    if (r == 1) return NEXTAFTER(x, (uvt_real)HUGE_VAL);
    return x;
}

/* An origin above (or below) the surface, at height 1..2, over
 * [-0.5, 1.5]^2: the ray to any point of the mesh falls with slope > 0.45,
 * and its largest direction component is sometimes x or y. */
static uvt_vec3 leak_origin(uvt_vec3 offset)
{
    double side = rng_next() & 1 ? 1 : -1;
    uvt_vec3 o = uvt_v3((uvt_real)rnd_in(-0.5, 1.5), (uvt_real)rnd_in(-0.5, 1.5), (uvt_real)(side * rnd_in(1, 2)));
    return uvt_v3_add(offset, o);
}

static bool ray_hits_mesh(const mesh *m, uvt_ray r, hit_fn fn)
{
    int k;
    for (k = 0; k < NTRI; k++)
        if (fn(m->t[k], r, 0, (uvt_real)HUGE_VAL, NULL)) return true;
    return false;
}

static void leaks(uvt_vec3 offset, const char *label)
{
    static mesh m;
    int i, nedge_rays = 6000, nvert_rays = 3000;
    long wt_edge = 0, wt_vert = 0, mt_edge = 0, mt_vert = 0;

    mesh_build(&m, offset);
    CHECK_INT(m.nedges, 3 * GRID * GRID - 2 * GRID); /* 736 interior edges */

    for (i = 0; i < nedge_rays; i++) {
        const int *e = m.edges[rng_next() % (uint64_t)m.nedges];
        uvt_vec3 x = uvt_v3_lerp(m.v[e[0]], m.v[e[1]], (uvt_real)rnd_in(0.001, 0.999));
        uvt_vec3 o = leak_origin(offset);
        uvt_ray r;
        x = uvt_v3(jiggle(x.x), jiggle(x.y), jiggle(x.z));
        r = uvt_ray_make(o, uvt_v3_sub(x, o));
        if (!ray_hits_mesh(&m, r, uvt_triangle_hit)) wt_edge++;
        if (!ray_hits_mesh(&m, r, uvt_triangle_hit_mt)) mt_edge++;
    }
    for (i = 0; i < nvert_rays; i++) {
        int vi = 1 + (int)(rng_next() % (GRID - 1)), vj = 1 + (int)(rng_next() % (GRID - 1));
        uvt_vec3 x = m.v[vj * (GRID + 1) + vi];
        uvt_vec3 o = leak_origin(offset);
        uvt_ray r = uvt_ray_make(o, uvt_v3_sub(x, o));
        if (!ray_hits_mesh(&m, r, uvt_triangle_hit)) wt_vert++;
        if (!ray_hits_mesh(&m, r, uvt_triangle_hit_mt)) mt_vert++;
    }
    printf("leaks (%s, %s, %d triangles): watertight %ld/%d at edges, %ld/%d at vertices; "
           "Moeller-Trumbore %ld/%d (%.2f%%) at edges, %ld/%d (%.2f%%) at vertices\n",
           UVT_REAL_NAME, label, NTRI, wt_edge, nedge_rays, wt_vert, nvert_rays, mt_edge, nedge_rays,
           100.0 * (double)mt_edge / nedge_rays, mt_vert, nvert_rays, 100.0 * (double)mt_vert / nvert_rays);
    CHECK_INT(wt_edge, 0);
    CHECK_INT(wt_vert, 0);
}

/* ---- accuracy against binary128 ---- */
enum { ORDINARY, SLIVER, NEEDLE, FAR_AWAY, NKINDS };
static const char *kind_name[NKINDS] = { "ordinary", "sliver", "needle", "far (1e3)" };

static uvt_triangle random_triangle(int kind)
{
    uvt_triangle tri;
    uvt_vec3 n;
    do {
        if (kind == ORDINARY || kind == FAR_AWAY) {
            tri.p[0] = rnd_v3(-1, 1);
            tri.p[1] = rnd_v3(-1, 1);
            tri.p[2] = rnd_v3(-1, 1);
            if (kind == FAR_AWAY) {
                uvt_vec3 off = uvt_v3(1000, -1000, 1000);
                tri.p[0] = uvt_v3_add(tri.p[0], off);
                tri.p[1] = uvt_v3_add(tri.p[1], off);
                tri.p[2] = uvt_v3_add(tri.p[2], off);
            }
        } else if (kind == SLIVER) {
            /* p2 lifted off the segment p0p1 by 1e-4 .. 1e-2 of its length */
            uvt_vec3 a = rnd_v3(-1, 1), b = rnd_v3(-1, 1), ab = uvt_v3_sub(b, a);
            uvt_vec3 perp = uvt_v3_normalize(uvt_v3_cross(ab, rnd_unit()));
            double h = pow(10, rnd_in(-4, -2)) * (double)uvt_v3_length(ab);
            tri.p[0] = a;
            tri.p[1] = b;
            tri.p[2] = uvt_v3_add(uvt_v3_lerp(a, b, (uvt_real)rnd_in(0.1, 0.9)), uvt_v3_scale(perp, (uvt_real)h));
        } else {
            /* a needle: p1 within 1e-4 .. 1e-2 of p0, p2 far */
            uvt_vec3 a = rnd_v3(-1, 1);
            double len = pow(10, rnd_in(-4, -2));
            tri.p[0] = a;
            tri.p[1] = uvt_v3_add(a, uvt_v3_scale(rnd_unit(), (uvt_real)len));
            tri.p[2] = uvt_v3_add(a, uvt_v3_scale(rnd_unit(), (uvt_real)rnd_in(1, 2)));
        }
        n = uvt_v3_normalize(uvt_v3_cross(uvt_v3_sub(tri.p[1], tri.p[0]), uvt_v3_sub(tri.p[2], tri.p[0])));
    } while (uvt_v3_is_zero(n));
    return tri;
}

typedef struct acc_stats {
    double worst_bary, worst_t, worst_bary_ratio, worst_t_ratio, worst_sum;
    long hits, wrong, over;
} acc_stats;

static void accuracy_one(hit_fn fn, uvt_triangle tri, uvt_ray r, acc_stats *st)
{
    ref_hit ref = reference(tri, r);
    uvt_hit h;
    bool got;
    double margin, mn, dlen, tb, bb, be = 0, te;
    int k;
    if (!ref.ok) return;
    margin = K_BARY * eps * (ref.cond + 1);
    mn = ref.stw[0] < ref.stw[1] ? ref.stw[0] : ref.stw[1];
    mn = mn < ref.stw[2] ? mn : ref.stw[2];
    got = fn(tri, r, 0, (uvt_real)HUGE_VAL, &h);
    /* a decision that the error bound says cannot be a rounding effect */
    if ((mn > margin && ref.t > 1e-3 && !got) || (mn < -margin && got)) st->wrong++;
    if (!got) return;
    st->hits++;
    dlen = (double)uvt_v3_length(r.dir);
    for (k = 0; k < 3; k++) {
        double e = fabs((double)uvt_v3_get(h.coords, k) - ref.stw[k]);
        be = e > be ? e : be;
    }
    te = fabs((double)h.t - ref.t) * dlen / ref.R; /* distance error / R */
    bb = K_BARY * eps * (ref.cond + 1);
    tb = K_T * eps * (ref.cond + 1);
    if (be > bb || te > tb || !(h.t - h.t == 0)) st->over++;
    if (be > st->worst_bary) st->worst_bary = be;
    if (te > st->worst_t) st->worst_t = te;
    if (be / (eps * (ref.cond + 1)) > st->worst_bary_ratio) st->worst_bary_ratio = be / (eps * (ref.cond + 1));
    if (te / (eps * (ref.cond + 1)) > st->worst_t_ratio) st->worst_t_ratio = te / (eps * (ref.cond + 1));
    be = fabs((double)h.coords.x + (double)h.coords.y + (double)h.coords.z - 1);
    if (be > st->worst_sum) st->worst_sum = be;
}

static void accuracy(void)
{
    int kind, i, a;
    const int nrays = 20000;
    for (kind = 0; kind < NKINDS; kind++) {
        acc_stats st[2];
        memset(st, 0, sizeof st);
        for (i = 0; i < nrays; i++) {
            uvt_triangle tri = random_triangle(kind);
            /* a target on a simplex enlarged by 20%, so some rays miss */
            double b1 = rnd(), b2 = rnd(), lo = b1 < b2 ? b1 : b2, hi = b1 < b2 ? b2 : b1;
            double s = 1.2 * lo - 0.2 / 3, t = 1.2 * (hi - lo) - 0.2 / 3, w = 1 - s - t;
            uvt_vec3 x = uvt_v3_add(uvt_v3_add(uvt_v3_scale(tri.p[0], (uvt_real)s), uvt_v3_scale(tri.p[1], (uvt_real)t)),
                                    uvt_v3_scale(tri.p[2], (uvt_real)w));
            uvt_vec3 n = uvt_v3_normalize(
                uvt_v3_cross(uvt_v3_sub(tri.p[1], tri.p[0]), uvt_v3_sub(tri.p[2], tri.p[0])));
            uvt_vec3 dir;
            uvt_ray r;
            do dir = rnd_unit();
            while (fabs((double)uvt_v3_dot(dir, n)) < 0.05);
            r.origin = uvt_v3_sub(x, uvt_v3_scale(dir, (uvt_real)rnd_in(0.5, 5)));
            r.dir = uvt_v3_scale(dir, (uvt_real)rnd_in(0.1, 10)); /* any length */
            accuracy_one(uvt_triangle_hit, tri, r, &st[0]);
            accuracy_one(uvt_triangle_hit_mt, tri, r, &st[1]);
        }
        for (a = 0; a < 2; a++) {
            printf("accuracy (%s, %-9s %s): %ld hits of %d; worst |stw - ref| %.3g (%.3g eps cond), "
                   "worst |dt| |d| / R %.3g (%.3g eps cond), worst |s+t+w-1| %.3g, %ld wrong decisions\n",
                   UVT_REAL_NAME, kind_name[kind], a == 0 ? "watertight" : "Moeller-Trumbore", st[a].hits, nrays,
                   st[a].worst_bary, st[a].worst_bary_ratio, st[a].worst_t, st[a].worst_t_ratio, st[a].worst_sum,
                   st[a].wrong);
            CHECK(st[a].hits > nrays / 2);
            CHECK_INT(st[a].over, 0);
            CHECK_INT(st[a].wrong, 0);
            CHECK(st[a].worst_sum <= 8 * eps);
        }
    }
}

/* ---- uvt_triangle_barycentric ---- */
static void barycentric(void)
{
    uvt_triangle tri = unit_tri();
    uvt_vec3 stw, keep;
    int i, k;
    double worst = 0, worst_ratio = 0;
    long over = 0;

    CHECK(uvt_triangle_barycentric(tri, uvt_v3(UVT_R(0.25), UVT_R(0.5), 0), &stw));
    CHECK(stw.x == UVT_R(0.25) && stw.y == UVT_R(0.25) && stw.z == UVT_R(0.5));
    CHECK(uvt_triangle_barycentric(tri, uvt_v3(UVT_R(0.25), UVT_R(0.5), 7), &stw)); /* off the plane */
    CHECK(stw.x == UVT_R(0.25) && stw.y == UVT_R(0.25) && stw.z == UVT_R(0.5));
    CHECK(uvt_triangle_barycentric(tri, uvt_v3(1, 1, 0), &stw)); /* outside */
    CHECK(stw.x == -1 && stw.y == 1 && stw.z == 1);
    for (k = 0; k < 3; k++) {
        CHECK(uvt_triangle_barycentric(tri, tri.p[k], &stw));
        CHECK(uvt_v3_get(stw, k) == 1 && uvt_v3_get(stw, (k + 1) % 3) == 0 && uvt_v3_get(stw, (k + 2) % 3) == 0);
    }
    /* tiny and huge triangles stay in range */
    {
        uvt_triangle small = tri, big = tri;
        uvt_real sc = (uvt_real)(sizeof(uvt_real) == 4 ? 1e-15 : 1e-120);
        for (k = 0; k < 3; k++) {
            small.p[k] = uvt_v3_scale(tri.p[k], sc);
            big.p[k] = uvt_v3_scale(tri.p[k], 1 / sc);
        }
        CHECK(uvt_triangle_barycentric(small, uvt_v3_scale(uvt_v3(UVT_R(0.25), UVT_R(0.5), 0), sc), &stw));
        CHECK_NEAR(stw.x, 0.25, 4 * eps);
        CHECK_NEAR(stw.z, 0.5, 4 * eps);
        CHECK(uvt_triangle_barycentric(big, uvt_v3_scale(uvt_v3(UVT_R(0.25), UVT_R(0.5), 0), 1 / sc), &stw));
        CHECK_NEAR(stw.x, 0.25, 4 * eps);
        CHECK_NEAR(stw.z, 0.5, 4 * eps);
    }
    /* NaN point: false, *stw untouched */
    keep = uvt_v3(7, 7, 7);
    stw = keep;
    CHECK(!uvt_triangle_barycentric(tri, uvt_v3((uvt_real)NAN, 0, 0), &stw));
    CHECK(stw.x == keep.x && stw.y == keep.y && stw.z == keep.z);

    /* random triangles and points (in or near the plane) vs binary128; the
     * bound: each sub-area errs by about 4 L^2 eps (differences <= L,
     * products, sums), the whole by the same, so |d stw| <= c L^2 eps / |N|
     * with c = 16 */
    for (i = 0; i < 20000; i++) {
        uvt_triangle t = random_triangle(i % 3);
        double b1 = rnd(), b2 = rnd(), lo = b1 < b2 ? b1 : b2, hi = b1 < b2 ? b2 : b1;
        uvt_vec3 x = uvt_v3_add(uvt_v3_add(uvt_v3_scale(t.p[0], (uvt_real)lo), uvt_v3_scale(t.p[1], (uvt_real)(hi - lo))),
                                uvt_v3_scale(t.p[2], (uvt_real)(1 - hi)));
        qv3 p0 = qv(t.p[0]), p1 = qv(t.p[1]), p2 = qv(t.p[2]), q = qv(x);
        qv3 N = qcross(qsub(p1, p0), qsub(p2, p0));
        qreal nn = qdot(N, N), L;
        double ref[3], cond;
        L = qmax(qlen(qsub(p1, p0)), qmax(qlen(qsub(p2, p0)), qlen(qsub(p2, p1))));
        /* the orthogonal projection's weights: N . (area vectors) / N . N */
        ref[0] = (double)(qdot(N, qcross(qsub(p1, q), qsub(p2, q))) / nn);
        ref[1] = (double)(qdot(N, qcross(qsub(p2, q), qsub(p0, q))) / nn);
        ref[2] = (double)(qdot(N, qcross(qsub(p0, q), qsub(p1, q))) / nn);
        cond = (double)(L * L / sqrtq(nn));
        CHECK(uvt_triangle_barycentric(t, x, &stw));
        for (k = 0; k < 3; k++) {
            double e = fabs((double)uvt_v3_get(stw, k) - ref[k]);
            if (e > worst) worst = e;
            if (e / (eps * (cond + 1)) > worst_ratio) worst_ratio = e / (eps * (cond + 1));
            if (!(e <= 16 * eps * (cond + 1))) over++;
        }
    }
    printf("barycentric (%s): worst |stw - ref| %.3g (%.3g eps L^2/|N|)\n", UVT_REAL_NAME, worst, worst_ratio);
    CHECK_INT(over, 0);
}

/* ---- interpolation, section 15.2 ---- */
static void interpolation(void)
{
    uvt_vec2 u0 = uvt_v2(0, 0), u1 = uvt_v2(1, 0), u2 = uvt_v2(0, 1), uv;
    uvt_vec3 n;
    uvt_triangle tri = unit_tri();
    uvt_hit h;
    uvt_ray r;

    uv = uvt_triangle_interpolate_v2(uvt_v3(UVT_R(0.2), UVT_R(0.3), UVT_R(0.5)), u0, u1, u2);
    CHECK_NEAR(uv.x, 0.3, eps);
    CHECK_NEAR(uv.y, 0.5, eps);
    /* the vertices reproduce their own attribute exactly */
    uv = uvt_triangle_interpolate_v2(uvt_v3(1, 0, 0), uvt_v2(UVT_R(0.1), UVT_R(0.7)), u1, u2);
    CHECK(uv.x == UVT_R(0.1) && uv.y == UVT_R(0.7));
    uv = uvt_triangle_interpolate_v2(uvt_v3(0, 0, 1), u0, u1, uvt_v2(UVT_R(0.3), UVT_R(0.9)));
    CHECK(uv.x == UVT_R(0.3) && uv.y == UVT_R(0.9));
    /* asymmetric uv (0.1, 0.2), (0.9, 0.3), (0.4, 0.8) at stw = (0.5, 0.25, 0.25):
     * u = 0.05 + 0.225 + 0.1 = 0.375, v = 0.1 + 0.075 + 0.2 = 0.375 */
    uv = uvt_triangle_interpolate_v2(uvt_v3(UVT_R(0.5), UVT_R(0.25), UVT_R(0.25)), uvt_v2(UVT_R(0.1), UVT_R(0.2)),
                          uvt_v2(UVT_R(0.9), UVT_R(0.3)), uvt_v2(UVT_R(0.4), UVT_R(0.8)));
    CHECK_NEAR(uv.x, 0.375, 2 * eps);
    CHECK_NEAR(uv.y, 0.375, 2 * eps);
    n = uvt_triangle_interpolate_v3(uvt_v3(UVT_R(0.2), UVT_R(0.3), UVT_R(0.5)), uvt_v3(1, 0, 0), uvt_v3(0, 1, 0),
                         uvt_v3(0, 0, 2));
    CHECK_NEAR(n.x, 0.2, eps);
    CHECK_NEAR(n.y, 0.3, eps);
    CHECK_NEAR(n.z, 1.0, 2 * eps);
    /* end to end: the hit at (0.25, 0.5) on the unit triangle with
     * uv = vertex positions gives back (0.25, 0.5) */
    r = uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 3), uvt_v3(0, 0, -1));
    CHECK(uvt_triangle_hit(tri, r, 0, 10, &h));
    uv = uvt_triangle_interpolate_v2(h.coords, u0, u1, u2);
    CHECK_NEAR(uv.x, 0.25, 2 * eps);
    CHECK_NEAR(uv.y, 0.5, 2 * eps);
}

/* ---- the two tests agree with each other and with the barycentric map ---- */
static void consistency(void)
{
    int i, disagree = 0, far_off = 0;
    for (i = 0; i < 5000; i++) {
        uvt_triangle tri = random_triangle(ORDINARY);
        uvt_vec3 target = rnd_v3(-1, 1), o = uvt_v3_scale(rnd_unit(), 4);
        uvt_ray r = uvt_ray_make(o, uvt_v3_sub(target, o));
        uvt_hit a, b;
        uvt_vec3 stw;
        ref_hit ref = reference(tri, r);
        bool ha = uvt_triangle_hit(tri, r, 0, (uvt_real)HUGE_VAL, &a);
        bool hb = uvt_triangle_hit_mt(tri, r, 0, (uvt_real)HUGE_VAL, &b);
        double tol = 2 * K_BARY * eps * (ref.cond + 1);
        if (ha != hb) {
            /* only allowed within rounding of an edge */
            double mn = ref.stw[0] < ref.stw[1] ? ref.stw[0] : ref.stw[1];
            mn = mn < ref.stw[2] ? mn : ref.stw[2];
            if (fabs(mn) > tol && ref.t > 0) disagree++;
            continue;
        }
        if (!ha) continue;
        if (fabs((double)(a.coords.x - b.coords.x)) > tol || fabs((double)(a.coords.y - b.coords.y)) > tol ||
            fabs((double)(a.coords.z - b.coords.z)) > tol || a.normal.x != b.normal.x)
            far_off++;
        /* the hit point's barycentrics are the hit's coords */
        if (!uvt_triangle_barycentric(tri, a.point, &stw) || fabs((double)(stw.x - a.coords.x)) > tol ||
            fabs((double)(stw.y - a.coords.y)) > tol || fabs((double)(stw.z - a.coords.z)) > tol)
            far_off++;
    }
    CHECK_INT(disagree, 0);
    CHECK_INT(far_off, 0);
}

/* ---- the open interval at rounding distance ---- */
/* interval_and_record() checks t == tmin with t = 1 exact, where the
 * comparison T > tmin * |det| before the division already decides. After
 * the division, t = T / |det| can round onto tmin although T > tmin |det|;
 * a hit must still not be reported at t == tmin (or t == tmax): a shadow
 * ray started at tmin = t must not find the surface it left. For random
 * hits, tmin = t and tmax = t must both give no hit. */
static void interval_at_t(hit_fn fn, const char *name)
{
    int n, hits = 0, bad_lo = 0, bad_hi = 0;
    for (n = 0; n < 20000; n++) {
        uvt_triangle tri;
        uvt_ray r;
        uvt_hit h;
        uvt_vec3 target;
        double a = rnd_in(0.05, 0.9), b = rnd_in(0.05, 0.9 - a);
        tri.p[0] = rnd_v3(-4, 4);
        tri.p[1] = rnd_v3(-4, 4);
        tri.p[2] = rnd_v3(-4, 4);
        target = uvt_v3_add(tri.p[0], uvt_v3_add(uvt_v3_scale(uvt_v3_sub(tri.p[1], tri.p[0]), (uvt_real)a),
                                                   uvt_v3_scale(uvt_v3_sub(tri.p[2], tri.p[0]), (uvt_real)b)));
        r.origin = rnd_v3(-8, 8);
        r.dir = uvt_v3_sub(target, r.origin);
        if (!fn(tri, r, -UVT_REAL_MAX, UVT_REAL_MAX, &h)) continue;
        hits++;
        if (fn(tri, r, h.t, UVT_REAL_MAX, NULL)) bad_lo++;
        if (fn(tri, r, -UVT_REAL_MAX, h.t, NULL)) bad_hi++;
    }
    printf("%s: %d random hits, none at tmin = t or tmax = t: %d, %d\n", name, hits, bad_lo, bad_hi);
    CHECK(hits > 15000);
    CHECK_INT(bad_lo, 0);
    CHECK_INT(bad_hi, 0);
}

/* ---- the wider-precision fallback of the watertight edge functions ----
 * The edge function of a ray and an edge A B is ax by - ay bx in the ray's
 * sheared frame. When both products round to the same uvt_real, the
 * difference is exactly 0 although the exact value is not: the ray's trace
 * misses the edge by less than the rounding of a product. Treated as 0, the
 * trace would count as ON the edge, and both triangles sharing it would be
 * hit. watertight.h re-evaluates an exact 0 in a wider type (double for the
 * float build, long double for the double build), which decides the side.
 *
 * The cases: a ray from the origin along a coordinate axis, so the shear
 * constants are 0 and the sheared coordinates are the vertex coordinates
 * themselves, exactly. A and B lie on either side of the origin on a line
 * through it (up to the rounding of the products); C1 and C2 lie on either
 * side of that line, at the distance |B - A| from it. T1 = (A, B, C1) and
 * T2 = (B, A, C2) share the edge AB. The exact sign of E = bx ay - by ax,
 * computed in binary128 (a product of two uvt_reals is exact there), says
 * on which side of AB the origin lies, hence which triangle is hit: the
 * origin is on the side of C1 when E < 0 (see the sign derivation in
 * fallback_case). Exactly that one must be hit, by uvt_triangle_hit and by
 * a renderer (its BVH) over a mesh holding both faces, in either order.
 *
 * The double build's wider type, x87 long double, has a 64-bit significand:
 * each product is rounded there by at most 2^-64 of itself, so the sign of
 * the re-evaluated difference is exact when |E| > 2^-62 |bx ay|. The
 * generated cases keep that margin; the float build's re-evaluation in
 * double is exact (24 + 24 bits fit in 53) and needs none. */
typedef struct fb_stats {
    int cases, one_hit, right_face, renderer_right;
} fb_stats;

/* The 2D setup placed in 3D: the ray runs along axis `axis` (0, 1, 2), in
 * direction sign `sgn` (+1, -1); the 2D coordinates (x, y) go to the other
 * two axes in the order the watertight test's permutation uses them
 * (kx = axis + 1, ky = axis + 2 mod 3, swapped for a negative direction),
 * so that the 2D edge function above is the one the test computes, and the
 * depth along the ray axis is sgn * z. */
static uvt_vec3 fb_place(int axis, int sgn, uvt_real x, uvt_real y, uvt_real z)
{
    uvt_real c[3];
    int kx = axis == 2 ? 0 : axis + 1, ky = kx == 2 ? 0 : kx + 1;
    if (sgn < 0) {
        int t = kx;
        kx = ky;
        ky = t;
    }
    c[axis] = sgn * z;
    c[kx] = x;
    c[ky] = y;
    return uvt_v3(c[0], c[1], c[2]);
}

static void fallback_case(uvt_real ax, uvt_real ay, uvt_real bx, uvt_real by, int axis, int sgn,
                          fb_stats *st)
{
    /* C1 = (-dy, dx) with (dx, dy) = B - A: the left normal of AB, about
     * |B - A| away from the line. The orientation of (A, B, X) is
     * cross(B - A, X - A); for X = C1 it is |B - A|^2 - E > 0 (E is tiny),
     * for X = origin it is by ax - bx ay = -E. So the origin is on C1's side
     * of AB exactly when -E > 0. Both orientations are evaluated in
     * binary128 on the vertices as rounded. */
    uvt_real dx = bx - ax, dy = by - ay;
    uvt_real c1x = -dy, c1y = dx, c2x = dy, c2y = -dx;
    qreal E = (qreal)bx * (qreal)ay - (qreal)by * (qreal)ax;
    qreal o1 = ((qreal)bx - ax) * ((qreal)c1y - ay) - ((qreal)by - ay) * ((qreal)c1x - ax);
    qreal o2 = ((qreal)ax - bx) * ((qreal)c2y - by) - ((qreal)ay - by) * ((qreal)c2x - bx);
    /* T2 = (B, A, C2): the origin's orientation there is +E. */
    bool want1 = (-E > 0) == (o1 > 0), want2 = (E > 0) == (o2 > 0);
    uvt_real z[4];
    uvt_triangle t1, t2;
    uvt_ray ray;
    bool h1, h2;
    int order;

    z[0] = (uvt_real)rnd_in(1, 4);
    z[1] = (uvt_real)rnd_in(1, 4);
    z[2] = (uvt_real)rnd_in(1, 4);
    z[3] = (uvt_real)rnd_in(1, 4);
    t1.p[0] = fb_place(axis, sgn, ax, ay, z[0]);
    t1.p[1] = fb_place(axis, sgn, bx, by, z[1]);
    t1.p[2] = fb_place(axis, sgn, c1x, c1y, z[2]);
    t2.p[0] = t1.p[1];
    t2.p[1] = t1.p[0];
    t2.p[2] = fb_place(axis, sgn, c2x, c2y, z[3]);
    ray = uvt_ray_make(uvt_v3(0, 0, 0), fb_place(axis, sgn, 0, 0, 1));

    st->cases++;
    CHECK(E != 0 && want1 != want2); /* the setup: one side, not the edge */
    h1 = uvt_triangle_hit(t1, ray, 0, UVT_REAL_MAX, NULL);
    h2 = uvt_triangle_hit(t2, ray, 0, UVT_REAL_MAX, NULL);
    if (h1 != h2) st->one_hit++;
    if (h1 == want1 && h2 == want2) st->right_face++;
    else if (st->cases - st->right_face <= 3)
        fprintf(stderr, "    fallback: A (%.17g, %.17g) B (%.17g, %.17g) axis %d%c: hits %d %d, want %d %d\n",
                (double)ax, (double)ay, (double)bx, (double)by, axis, sgn > 0 ? '+' : '-', h1, h2, want1,
                want2);

    /* The same through a renderer: one mesh, both faces, in both orders
     * (so that neither the tie rule nor the order can pick the face). */
    for (order = 0; order < 2; order++) {
        uvt_vec3 pos[4];
        uvt_face f[2];
        uvt_mesh m;
        uvt_scene s;
        uvt_renderer *r = NULL;
        uvt_intersection sh;
        int k;
        pos[0] = t1.p[0];
        pos[1] = t1.p[1];
        pos[2] = t1.p[2];
        pos[3] = t2.p[2];
        memset(f, 0, sizeof f);
        for (k = 0; k < 2; k++) {
            int which = order == 0 ? k : 1 - k; /* 0 = T1, 1 = T2 */
            f[k].n = 3;
            f[k].v[0] = which == 0 ? 0 : 1;
            f[k].v[1] = which == 0 ? 1 : 0;
            f[k].v[2] = which == 0 ? 2 : 3;
            f[k].vt[0] = f[k].vn[0] = -1;
        }
        memset(&m, 0, sizeof m);
        m.positions = pos;
        m.n_positions = 4;
        m.faces = f;
        m.n_faces = 2;
        m.material = -1;
        memset(&s, 0, sizeof s);
        s.meshes = &m;
        s.n_meshes = 1;
        if (uvt_renderer_new(&s, &r) != UVT_OK) {
            CHECK(!"uvt_renderer_new failed");
            continue;
        }
        if (uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &sh)) {
            int which = order == 0 ? (int)sh.face : 1 - (int)sh.face;
            if ((which == 0 && want1) || (which == 1 && want2)) st->renderer_right++;
        }
        uvt_renderer_free(r);
    }
}

static uvt_real rnd_real_mag(double lo, double hi)
{
    uvt_real v = (uvt_real)rnd_in(lo, hi);
    return rnd() < 0.5 ? -v : v;
}

static void watertight_fallback(void)
{
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    const uvt_real h = UVT_R(1) / 4096; /* 2^-12 */
    const qreal margin = 0;             /* double holds both products exactly */
#else
    const uvt_real h = UVT_R(1) / 1073741824; /* 2^-30 */
    const qreal margin = 1 / (qreal)4611686018427387904.0; /* 2^-62 */
#endif
    fb_stats st;
    int axis, sgn, tries = 0, n;
    memset(&st, 0, sizeof st);

    /* The worked case: A = (-1, -(1 + h)), B = (1 + h, 1 + 2h): the
     * products (1 + h)^2 = 1 + 2h + h^2 and 1 + 2h round to the same
     * uvt_real (h^2 is below half an ulp of 1, or exactly half with the
     * even neighbour 1 + 2h), the exact edge function is -h^2, so the
     * origin is on C1's side, in T1. */
    {
        uvt_real ax = -1, ay = -(1 + h), bx = 1 + h, by = 1 + 2 * h;
        uvt_real p = bx * ay, q = by * ax;
        qreal E = (qreal)bx * (qreal)ay - (qreal)by * (qreal)ax;
        CHECK(p == q);                           /* rounds to 0 in uvt_real */
        CHECK(E == -((qreal)h * (qreal)h));      /* exactly -h^2 */
        for (axis = 0; axis < 3; axis++)
            for (sgn = -1; sgn <= 1; sgn += 2) fallback_case(ax, ay, bx, by, axis, sgn, &st);
    }

    /* Generated cases: B random, A = -s B, then ay moved ulp by ulp around
     * ax by / bx until bx ay and by ax round to the same uvt_real while
     * the exact difference is not 0 (and keeps the margin). */
    for (n = 0; n < 300 && tries < 200000; tries++) {
        uvt_real bx = rnd_real_mag(0.5, 2), by = rnd_real_mag(0.5, 2);
        uvt_real s = (uvt_real)rnd_in(0.5, 2), ax = -s * bx, ay0 = -s * by, ay;
        int k;
        ay = ay0;
        for (k = 0; k < 8; k++) ay = NEXTAFTER(ay, -UVT_REAL_MAX);
        for (k = 0; k < 17; k++, ay = NEXTAFTER(ay, UVT_REAL_MAX)) {
            uvt_real p = bx * ay, q = by * ax;
            qreal E = (qreal)bx * (qreal)ay - (qreal)by * (qreal)ax;
            qreal P = (qreal)bx * (qreal)ay;
            if (p != q || E == 0) continue;
            if (fabsq(E) <= margin * fabsq(P)) continue;
            fallback_case(ax, ay, bx, by, n % 3, (n / 3) % 2 ? -1 : 1, &st);
            n++;
            break;
        }
    }
    printf("watertight fallback: %d edge functions that round to 0 (exactly not): one face hit in %d, the "
           "right one in %d; renderer (2 face orders) right in %d of %d\n",
           st.cases, st.one_hit, st.right_face, st.renderer_right, 2 * st.cases);
    CHECK(st.cases >= 300);
    CHECK_INT(st.one_hit, st.cases);
    CHECK_INT(st.right_face, st.cases);
    CHECK_INT(st.renderer_right, 2 * st.cases);
}

int main(void)
{
    printf("test_triangle: uvt_real = %s\n", UVT_REAL_NAME);
    worked_numbers(uvt_triangle_hit, "watertight");
    worked_numbers(uvt_triangle_hit_mt, "Moeller-Trumbore");
    interval_and_record(uvt_triangle_hit);
    interval_and_record(uvt_triangle_hit_mt);
    degenerate(uvt_triangle_hit);
    degenerate(uvt_triangle_hit_mt);
    leaks(uvt_v3(0, 0, 0), "at the origin");
    leaks(uvt_v3(1000, -1000, 1000), "translated by 1e3");
    accuracy();
    barycentric();
    interpolation();
    consistency();
    interval_at_t(uvt_triangle_hit, "watertight");
    interval_at_t(uvt_triangle_hit_mt, "Moeller-Trumbore");
    watertight_fallback();
    return check_done();
}
