/* test_bvh.c - the renderer's BVH returns bit for bit the first hit that a
 * brute-force loop over all primitives returns (render.h, ORDER OF HITS):
 * the same t, the same primitive, the same point, normal and coordinates,
 * on random rays (fixed-seed PRNG) into generated meshes, on rays aimed at
 * shared edges and vertices (and one ulp beside them), on axis-parallel
 * rays, on Spot, and on degenerate scenes; and occluded() agrees with
 * intersect() on every ray. The brute force here is written independently
 * of lib/, from the public hit tests and the documented tie rule. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"
#include "uvtrace/obj.h"
#include "uvtrace/render.h"
#include "uvtrace/scene.h"

/* ---- PRNG (splitmix64) ---------------------------------------------------- */

static uint64_t rng_state = 0x243F6A8885A308D3u;

static uint64_t rng_next(void)
{
    return test_splitmix(&rng_state);
}

static double rnd(void) { return (double)(rng_next() >> 11) * (1.0 / 9007199254740992.0); }
static double rnd_in(double a, double b) { return a + (b - a) * rnd(); }

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- brute force with the documented tie rule ----------------------------- */

typedef struct ref_hit {
    uvt_hit hit;
    size_t primitive;
} ref_hit;

static uvt_vec3 pos(const uvt_mesh *m, const uvt_face *f, int k) { return m->positions[f->v[k]]; }

static bool face_hit(const uvt_mesh *m, const uvt_face *f, uvt_ray ray, uvt_real tmin,
                     uvt_real tmax, uvt_hit *h)
{
    if (f->n == 3) {
        uvt_triangle tri;
        tri.p[0] = pos(m, f, 0);
        tri.p[1] = pos(m, f, 1);
        tri.p[2] = pos(m, f, 2);
        return uvt_triangle_hit(tri, ray, tmin, tmax, h);
    } else {
        uvt_quad q;
        int k;
        for (k = 0; k < 4; k++) q.p[k] = pos(m, f, k);
        return uvt_quad_hit(q, ray, tmin, tmax, h);
    }
}

/* Global numbers: spheres, then faces mesh by mesh; smaller t wins, equal t
 * -> smaller number. Scanning in increasing number order and replacing only
 * on strictly smaller t implements exactly that. */
static bool brute(const uvt_scene *s, uvt_ray ray, uvt_real tmin, uvt_real tmax, ref_hit *out)
{
    size_t i, m, f, g = 0;
    bool found = false;
    uvt_hit h;
    for (i = 0; i < s->n_spheres; i++, g++) {
        if (uvt_sphere_hit(s->spheres[i].sphere, ray, tmin, tmax, &h) &&
            (!found || h.t < out->hit.t)) {
            out->hit = h;
            out->primitive = g;
            found = true;
        }
    }
    for (m = 0; m < s->n_meshes; m++) {
        for (f = 0; f < s->meshes[m].n_faces; f++, g++) {
            if (face_hit(&s->meshes[m], &s->meshes[m].faces[f], ray, tmin, tmax, &h) &&
                (!found || h.t < out->hit.t)) {
                out->hit = h;
                out->primitive = g;
                found = true;
            }
        }
    }
    return found;
}

static bool same_bits(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

static bool same_hit(const uvt_hit *a, const uvt_hit *b)
{
    return same_bits(&a->t, &b->t, sizeof a->t) &&
           same_bits(&a->point, &b->point, sizeof a->point) &&
           same_bits(&a->normal, &b->normal, sizeof a->normal) &&
           same_bits(&a->coords, &b->coords, sizeof a->coords);
}

/* Every field of two records, bit for bit. */
static bool same_intersection(const uvt_intersection *a, const uvt_intersection *b)
{
    return same_hit(&a->hit, &b->hit) && a->kind == b->kind && a->object == b->object &&
           a->face == b->face && a->primitive == b->primitive && same_bits(&a->uv, &b->uv, sizeof a->uv) &&
           same_bits(&a->shading_normal, &b->shading_normal, sizeof a->shading_normal) &&
           a->material == b->material;
}

static uvt_real ulp_nudge(uvt_real x, int dir);

/* uvt_renderer_closest and uvt_renderer_record against
 * uvt_renderer_intersect's answer (hit: whether it hit, got: its record):
 * the same hit or miss, the same t, coords and primitive, and the record
 * made afterwards the same bits. Also: a closest with its t one ulp off is
 * refused. False on any difference. */
static bool closest_agrees(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax, bool hit,
                           const uvt_intersection *got)
{
    uvt_closest c;
    uvt_intersection rec;
    if (uvt_renderer_closest(r, ray, tmin, tmax, &c) != hit) return false;
    if (!hit) return true;
    if (!same_bits(&c.t, &got->hit.t, sizeof c.t) || !same_bits(&c.coords, &got->hit.coords, sizeof c.coords) ||
        c.primitive != got->primitive)
        return false;
    if (uvt_renderer_record(r, ray, tmin, tmax, &c, &rec) != UVT_OK || !same_intersection(&rec, got)) return false;
    c.t = ulp_nudge(c.t, 1);
    return uvt_renderer_record(r, ray, tmin, tmax, &c, &rec) == UVT_ERR_ARG;
}

/* Counters for one batch of rays. */
typedef struct tally {
    long rays, hits, wrong_hitmiss, wrong_prim, wrong_bits, wrong_occluded, wrong_closest, ties;
    double t_bvh, t_brute;
} tally;

static void check_ray(const uvt_renderer *r, const uvt_scene *s, uvt_ray ray, uvt_real tmin,
                      uvt_real tmax, tally *ta)
{
    ref_hit ref;
    uvt_intersection got;
    bool hb, hr, occ;
    double t0 = now();
    hr = uvt_renderer_intersect(r, ray, tmin, tmax, &got);
    occ = uvt_renderer_occluded(r, ray, tmin, tmax);
    ta->t_bvh += now() - t0;
    if (!closest_agrees(r, ray, tmin, tmax, hr, &got)) ta->wrong_closest++;
    t0 = now();
    hb = brute(s, ray, tmin, tmax, &ref);
    ta->t_brute += now() - t0;
    ta->rays++;
    if (hb) ta->hits++;
    if (occ != hr) {
        if (ta->wrong_occluded < 3)
            fprintf(stderr, "    occluded %d, intersect %d\n", (int)occ, (int)hr);
        ta->wrong_occluded++;
    }
    if (hb != hr) {
        if (ta->wrong_hitmiss < 3)
            fprintf(stderr, "    ray <%.9g %.9g %.9g> <%.9g %.9g %.9g>: bvh %d, brute %d\n",
                    (double)ray.origin.x, (double)ray.origin.y, (double)ray.origin.z,
                    (double)ray.dir.x, (double)ray.dir.y, (double)ray.dir.z, (int)hr, (int)hb);
        ta->wrong_hitmiss++;
        return;
    }
    if (!hb) return;
    if (got.primitive != ref.primitive) {
        if (ta->wrong_prim < 3)
            fprintf(stderr, "    primitive: bvh %lu (t %.17g), brute %lu (t %.17g)\n",
                    (unsigned long)got.primitive, (double)got.hit.t,
                    (unsigned long)ref.primitive, (double)ref.hit.t);
        ta->wrong_prim++;
    } else if (!same_hit(&got.hit, &ref.hit)) {
        ta->wrong_bits++;
    }
}

/* Counts rays where two or more primitives report exactly the winner's t. */
static void count_tie(const uvt_scene *s, uvt_ray ray, uvt_real tmin, uvt_real tmax, tally *ta)
{
    size_t m, f;
    int n = 0;
    ref_hit ref;
    uvt_hit h;
    if (!brute(s, ray, tmin, tmax, &ref)) return;
    for (m = 0; m < s->n_meshes; m++)
        for (f = 0; f < s->meshes[m].n_faces; f++)
            if (face_hit(&s->meshes[m], &s->meshes[m].faces[f], ray, tmin, tmax, &h) &&
                h.t == ref.hit.t)
                n++;
    if (n >= 2) ta->ties++;
}

static void report(const char *name, const tally *ta)
{
    printf("%-34s rays %7ld  hits %7ld  ties %5ld  wrong: hit/miss %ld prim %ld bits %ld "
           "occluded %ld closest %ld  (bvh %.2f us/ray, brute %.2f us/ray)\n",
           name, ta->rays, ta->hits, ta->ties, ta->wrong_hitmiss, ta->wrong_prim, ta->wrong_bits,
           ta->wrong_occluded, ta->wrong_closest, 1e6 * ta->t_bvh / (double)(ta->rays ? ta->rays : 1),
           1e6 * ta->t_brute / (double)(ta->rays ? ta->rays : 1));
    CHECK_INT(ta->wrong_hitmiss, 0);
    CHECK_INT(ta->wrong_prim, 0);
    CHECK_INT(ta->wrong_bits, 0);
    CHECK_INT(ta->wrong_occluded, 0);
    CHECK_INT(ta->wrong_closest, 0);
}

/* ---- generated meshes ----------------------------------------------------- */

typedef struct mesh_buf {
    uvt_vec3 *p;
    uvt_face *f;
    size_t np, nf, capp, capf;
} mesh_buf;

static void mb_init(mesh_buf *b, size_t capp, size_t capf)
{
    b->p = (uvt_vec3 *)malloc(capp * sizeof *b->p);
    b->f = (uvt_face *)malloc(capf * sizeof *b->f);
    b->np = b->nf = 0;
    b->capp = capp;
    b->capf = capf;
    if (!b->p || !b->f) abort();
}

static int mb_vertex(mesh_buf *b, uvt_vec3 p)
{
    if (b->np >= b->capp) abort();
    b->p[b->np] = p;
    return (int)b->np++;
}

static void mb_face(mesh_buf *b, int n, int a, int c, int d, int e)
{
    uvt_face *f;
    int k;
    if (b->nf >= b->capf) abort();
    f = &b->f[b->nf++];
    memset(f, 0, sizeof *f);
    f->n = n;
    f->v[0] = a;
    f->v[1] = c;
    f->v[2] = d;
    f->v[3] = n == 4 ? e : 0;
    for (k = 0; k < 4; k++) f->vt[k] = f->vn[k] = -1;
}

static uvt_mesh mb_mesh(mesh_buf *b)
{
    uvt_mesh m;
    memset(&m, 0, sizeof m);
    m.positions = b->p;
    m.n_positions = b->np;
    m.faces = b->f;
    m.n_faces = b->nf;
    m.material = -1;
    return m;
}

static void mesh_release(uvt_mesh *m)
{
    free(m->positions);
    free(m->faces);
    memset(m, 0, sizeof *m);
}

/* An n x n jittered grid of vertices (z jittered too), two triangles per
 * cell, alternating diagonals: shared edges everywhere. */
static uvt_mesh make_grid(int n, double z0)
{
    mesh_buf b;
    int i, j;
    mb_init(&b, (size_t)(n + 1) * (size_t)(n + 1), (size_t)2 * (size_t)n * (size_t)n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++)
            mb_vertex(&b, uvt_v3((uvt_real)(-1 + 2.0 * (i + (i > 0 && i < n ? rnd_in(-0.3, 0.3) : 0)) / n),
                                 (uvt_real)(-1 + 2.0 * (j + (j > 0 && j < n ? rnd_in(-0.3, 0.3) : 0)) / n),
                                 (uvt_real)(z0 + rnd_in(-0.05, 0.05))));
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i, c = a + 1, d = a + n + 2, e = a + n + 1;
            if ((i + j) % 2) {
                mb_face(&b, 3, a, c, d, 0);
                mb_face(&b, 3, a, d, e, 0);
            } else {
                mb_face(&b, 3, a, c, e, 0);
                mb_face(&b, 3, c, d, e, 0);
            }
        }
    return mb_mesh(&b);
}

/* A "cube sphere": each cube face an n x n grid of quads, projected onto
 * a sphere of radius rad at c. Vertices shared within a cube face. */
static uvt_mesh make_quad_sphere(int n, uvt_vec3 c, double rad)
{
    mesh_buf b;
    int face, i, j;
    mb_init(&b, (size_t)6 * (size_t)(n + 1) * (size_t)(n + 1), (size_t)6 * (size_t)n * (size_t)n);
    for (face = 0; face < 6; face++) {
        int base = (int)b.np, axis = face / 2;
        double sgn = face % 2 ? -1 : 1;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                double a = -1 + 2.0 * i / n, bb = -1 + 2.0 * j / n, q[3], len;
                q[axis] = sgn;
                q[(axis + 1) % 3] = sgn * a;
                q[(axis + 2) % 3] = bb;
                len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
                mb_vertex(&b, uvt_v3((uvt_real)(c.x + rad * q[0] / len), (uvt_real)(c.y + rad * q[1] / len),
                                     (uvt_real)(c.z + rad * q[2] / len)));
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int a = base + j * (n + 1) + i;
                mb_face(&b, 4, a, a + 1, a + n + 2, a + n + 1);
            }
    }
    return mb_mesh(&b);
}

/* A height field z = h(x, y) with cells alternately one non-planar quad
 * and two triangles, sharing the grid's vertices. */
static uvt_mesh make_mixed(int n)
{
    mesh_buf b;
    int i, j;
    mb_init(&b, (size_t)(n + 1) * (size_t)(n + 1), (size_t)2 * (size_t)n * (size_t)n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
            mb_vertex(&b, uvt_v3((uvt_real)x, (uvt_real)(0.3 * sin(3 * x) * cos(2 * y) + rnd_in(-0.02, 0.02)),
                                 (uvt_real)y));
        }
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i, c = a + 1, d = a + n + 2, e = a + n + 1;
            if ((i + 2 * j) % 3 == 0) {
                mb_face(&b, 4, a, c, d, e);
            } else {
                mb_face(&b, 3, a, c, d, 0);
                mb_face(&b, 3, a, d, e, 0);
            }
        }
    return mb_mesh(&b);
}

/* ---- ray generators --------------------------------------------------------- */

/* A random point of face f (inside, on an edge, or at a vertex). */
static uvt_vec3 face_point(const uvt_mesh *m, const uvt_face *f, int where)
{
    uvt_vec3 p0 = pos(m, f, 0), p1 = pos(m, f, 1), p2 = pos(m, f, 2);
    if (where == 2) return pos(m, f, (int)(rng_next() % (uint64_t)f->n)); /* a vertex */
    if (where == 1) {                                                      /* an edge */
        int k = (int)(rng_next() % (uint64_t)f->n);
        return uvt_v3_lerp(pos(m, f, k), pos(m, f, (k + 1) % f->n), (uvt_real)rnd());
    }
    if (f->n == 3) {
        double s = rnd(), t = rnd();
        if (s + t > 1) {
            s = 1 - s;
            t = 1 - t;
        }
        return uvt_v3_add(p0, uvt_v3_add(uvt_v3_scale(uvt_v3_sub(p1, p0), (uvt_real)s),
                                         uvt_v3_scale(uvt_v3_sub(p2, p0), (uvt_real)t)));
    } else {
        uvt_quad q;
        int k;
        for (k = 0; k < 4; k++) q.p[k] = pos(m, f, k);
        return uvt_quad_point(q, (uvt_real)rnd(), (uvt_real)rnd());
    }
}

static uvt_vec3 rnd_point(double lo, double hi)
{
    return uvt_v3((uvt_real)rnd_in(lo, hi), (uvt_real)rnd_in(lo, hi), (uvt_real)rnd_in(lo, hi));
}

static uvt_real ulp_nudge(uvt_real x, int dir)
{
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    return nextafterf(x, dir > 0 ? HUGE_VALF : -HUGE_VALF);
#else
    return nextafter(x, dir > 0 ? HUGE_VAL : -HUGE_VAL);
#endif
}

/* Runs the standard mix of rays against a scene:
 *   n_random   origins in [-lo, lo]^3 scaled box, directions to random points
 *   n_aimed    origins outside, aimed at face interiors, edges and vertices,
 *              half of them with one direction component moved by one ulp
 *   n_axis     axis-parallel directions (zero components) through face points */
static void run_rays(const char *name, const uvt_renderer *r, const uvt_scene *s, double box,
                     long n_random, long n_aimed, long n_axis)
{
    tally ta;
    long i;
    size_t n_faces_total = 0, m;
    memset(&ta, 0, sizeof ta);
    for (m = 0; m < s->n_meshes; m++) n_faces_total += s->meshes[m].n_faces;

    for (i = 0; i < n_random; i++) {
        uvt_vec3 o = rnd_point(-box, box), to = rnd_point(-box / 2, box / 2);
        uvt_ray ray = uvt_ray_make(o, uvt_v3_sub(to, o));
        check_ray(r, s, ray, 0, UVT_REAL_MAX, &ta);
    }
    for (i = 0; i < n_aimed && n_faces_total; i++) {
        size_t g = (size_t)(rng_next() % (uint64_t)n_faces_total);
        const uvt_mesh *mesh = NULL;
        uvt_vec3 o, target;
        uvt_ray ray;
        for (m = 0; m < s->n_meshes; m++) {
            if (g < s->meshes[m].n_faces) {
                mesh = &s->meshes[m];
                break;
            }
            g -= s->meshes[m].n_faces;
        }
        target = face_point(mesh, &mesh->faces[g], (int)(i % 3));
        o = rnd_point(-2 * box, 2 * box);
        ray = uvt_ray_make(o, uvt_v3_sub(target, o));
        if (i % 2) {
            int k = (int)(rng_next() % 3);
            if (k == 0) ray.dir.x = ulp_nudge(ray.dir.x, (int)(i % 4) - 2);
            else if (k == 1) ray.dir.y = ulp_nudge(ray.dir.y, (int)(i % 4) - 2);
            else ray.dir.z = ulp_nudge(ray.dir.z, (int)(i % 4) - 2);
        }
        if (i % 7 == 0) count_tie(s, ray, 0, UVT_REAL_MAX, &ta);
        check_ray(r, s, ray, 0, UVT_REAL_MAX, &ta);
        /* The same ray with a finite interval ending just past the target. */
        check_ray(r, s, ray, (uvt_real)0.25, 1 + 64 * UVT_REAL_EPSILON, &ta);
    }
    for (i = 0; i < n_axis && n_faces_total; i++) {
        size_t g = (size_t)(rng_next() % (uint64_t)n_faces_total);
        const uvt_mesh *mesh = NULL;
        uvt_vec3 target, d = uvt_v3(0, 0, 0), o;
        int axis = (int)(i % 3);
        for (m = 0; m < s->n_meshes; m++) {
            if (g < s->meshes[m].n_faces) {
                mesh = &s->meshes[m];
                break;
            }
            g -= s->meshes[m].n_faces;
        }
        target = face_point(mesh, &mesh->faces[g], (int)((i / 3) % 3));
        if (axis == 0) d.x = i % 2 ? -1 : 1;
        else if (axis == 1) d.y = i % 2 ? -1 : 1;
        else d.z = (i % 2) ? -1 : 1;
        o = uvt_v3_sub(target, uvt_v3_scale(d, (uvt_real)(3 * box)));
        /* -0 components too: 1/-0 = -inf must pick the right slab plane. */
        if (i % 4 == 1) {
            if (axis != 0) d.x = -(uvt_real)0;
            if (axis != 1) d.y = -(uvt_real)0;
            if (axis != 2) d.z = -(uvt_real)0;
        }
        check_ray(r, s, uvt_ray_make(o, d), 0, UVT_REAL_MAX, &ta);
        /* From the target itself, in the plane of axis-aligned boxes. */
        check_ray(r, s, uvt_ray_make(target, d), -1, UVT_REAL_MAX, &ta);
    }
    report(name, &ta);
}

/* The node width of the path renderers built now take (lib/bvh.h). */
static size_t wide_width(void) { return strcmp(uvt_bvh_simd(), "avx2") == 0 ? 8 : 4; }

/* Trees of one node holding 5 to 8 leaves seen (only 8-wide nodes can). */
static int wide8_roots;

static void print_stats(const char *name, const uvt_renderer *r)
{
    uvt_bvh_stats st;
    uvt_renderer_stats(r, &st);
    printf("%-34s %lu primitives, %lu nodes, %lu leaves, depth %d, %lu bytes (%.1f B/prim), "
           "build %.3f ms\n",
           name, (unsigned long)st.primitives, (unsigned long)st.nodes, (unsigned long)st.leaves,
           st.max_depth, (unsigned long)st.bytes,
           st.primitives ? (double)st.bytes / (double)st.primitives : 0.0, 1e3 * st.build_seconds);
    /* W-wide nodes (W = 8 on the avx2 path, lib/bvh8.c; 4 on the others):
     * every node but a lone root has 2 to W children, each a node or a
     * leaf, so nodes <= leaves <= (W - 1) nodes + 1, and a tree of at most
     * W leaves is one node (the collapse opens inner children until W); a
     * leaf holds 1 to 16 faces. */
    const size_t w = wide_width();
    CHECK(st.primitives == 0 || (st.nodes >= 1 && st.nodes <= st.leaves));
    CHECK(st.primitives == 0 || st.leaves <= (w - 1) * st.nodes + 1);
    CHECK(st.primitives == 0 || st.leaves > w || st.nodes == 1);
    if (st.nodes == 1 && st.leaves > 4) wide8_roots++;
    CHECK(st.leaves <= st.primitives && st.primitives <= 16 * st.leaves);
    CHECK(st.max_depth <= 96);
}

static void empty_scene(uvt_scene *s)
{
    memset(s, 0, sizeof *s);
    s->camera.vfov_deg = 45;
    s->camera.width = 64;
    s->camera.height = 48;
    s->camera.look_at = uvt_v3(0, 0, -1);
    s->camera.up = uvt_v3(0, 1, 0);
}

/* ---- tests ------------------------------------------------------------------ */

static void test_generated(void)
{
    uvt_scene s;
    uvt_mesh meshes[3];
    uvt_sphere_object sph[2];
    uvt_renderer *r = NULL;

    empty_scene(&s);
    meshes[0] = make_grid(24, 0.0);
    meshes[1] = make_quad_sphere(8, uvt_v3((uvt_real)0.3, (uvt_real)0.2, (uvt_real)0.1), 0.6);
    meshes[2] = make_mixed(20);

    /* Each mesh alone. */
    s.meshes = &meshes[0];
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("grid of triangles", r);
    run_rays("grid of triangles", r, &s, 1.5, 3000, 3000, 600);
    uvt_renderer_free(r);

    s.meshes = &meshes[1];
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("sphere of quads", r);
    run_rays("sphere of quads", r, &s, 1.5, 3000, 3000, 600);
    uvt_renderer_free(r);

    s.meshes = &meshes[2];
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("mixed triangles + quads", r);
    run_rays("mixed triangles + quads", r, &s, 1.5, 3000, 3000, 600);
    uvt_renderer_free(r);

    /* All three together, with two spheres; the second sphere touches the
     * grid plane region so spheres and faces compete. */
    sph[0].sphere.center = uvt_v3((uvt_real)-0.5, (uvt_real)-0.4, (uvt_real)0.4);
    sph[0].sphere.radius = (uvt_real)0.35;
    sph[0].material = -1;
    sph[1].sphere.center = uvt_v3((uvt_real)0.6, (uvt_real)-0.6, 0);
    sph[1].sphere.radius = (uvt_real)0.3;
    sph[1].material = -1;
    s.meshes = meshes;
    s.n_meshes = 3;
    s.spheres = sph;
    s.n_spheres = 2;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("all three + 2 spheres", r);
    run_rays("all three + 2 spheres", r, &s, 1.5, 2000, 2000, 400);
    {
        /* A ray from far away (|o| = 1e4): the slack grows with |o|. */
        tally ta;
        int i;
        memset(&ta, 0, sizeof ta);
        for (i = 0; i < 1000; i++) {
            uvt_vec3 o = uvt_v3_scale(uvt_v3_normalize(rnd_point(-1, 1)), (uvt_real)1e4);
            uvt_vec3 to = rnd_point(-1, 1);
            check_ray(r, &s, uvt_ray_make(o, uvt_v3_sub(to, o)), 0, UVT_REAL_MAX, &ta);
        }
        report("far origins (|o| = 1e4)", &ta);
    }
    uvt_renderer_free(r);

    mesh_release(&meshes[0]);
    mesh_release(&meshes[1]);
    mesh_release(&meshes[2]);
}

/* Rays through exactly shared edges of a regular (unjittered) grid, where
 * both neighbours report the very same t: the smaller face number must win,
 * in brute force and in the BVH. */
static void test_ties(void)
{
    uvt_scene s;
    uvt_mesh grid;
    mesh_buf b;
    uvt_renderer *r = NULL;
    int i, j, n = 16;
    tally ta;
    long ties_seen = 0, smaller_wins = 0;

    empty_scene(&s);
    mb_init(&b, (size_t)(n + 1) * (size_t)(n + 1), (size_t)2 * (size_t)n * (size_t)n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++)
            mb_vertex(&b, uvt_v3((uvt_real)i / 8, (uvt_real)j / 8, 0));
    /* Faces in a scrambled order so BVH order != index order. */
    for (j = n - 1; j >= 0; j--)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i;
            mb_face(&b, 3, a + n + 2, a + n + 1, a, 0);
            mb_face(&b, 3, a, a + 1, a + n + 2, 0);
        }
    grid = mb_mesh(&b);
    s.meshes = &grid;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    memset(&ta, 0, sizeof ta);
    for (i = 0; i < 20000; i++) {
        /* Grid lines x = k/8, y = k/8 and diagonals: all exactly representable. */
        int k = (int)(rng_next() % (uint64_t)(n + 1)), kind = i % 3;
        uvt_real a = (uvt_real)(rng_next() % 1024) / 512; /* multiples of 1/512 in [0, 2) */
        uvt_vec3 target, o;
        uvt_ray ray;
        ref_hit ref;
        uvt_intersection got;
        if (kind == 0) target = uvt_v3((uvt_real)k / 8, a, 0);
        else if (kind == 1) target = uvt_v3(a, (uvt_real)k / 8, 0);
        else target = uvt_v3((uvt_real)k / 8, (uvt_real)(rng_next() % (uint64_t)(n + 1)) / 8, 0);
        o = uvt_v3((uvt_real)rnd_in(-1, 3), (uvt_real)rnd_in(-1, 3), (uvt_real)rnd_in(0.5, 3));
        /* Vertical rays keep the edge exactly on the ray in floating point. */
        if (i % 2) o = uvt_v3(target.x, target.y, (uvt_real)(1 + (i % 5)));
        ray = uvt_ray_make(o, uvt_v3_sub(target, o));
        check_ray(r, &s, ray, 0, UVT_REAL_MAX, &ta);
        if (i % 2 && brute(&s, ray, 0, UVT_REAL_MAX, &ref) &&
            uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &got)) {
            /* Every face that reports the winning t has a larger number. */
            size_t f;
            int count = 0;
            bool ok = true;
            for (f = 0; f < grid.n_faces; f++) {
                uvt_hit h;
                if (face_hit(&grid, &grid.faces[f], ray, 0, UVT_REAL_MAX, &h) && h.t == got.hit.t) {
                    count++;
                    if (f < got.primitive) ok = false;
                }
            }
            if (count >= 2) ties_seen++;
            if (count >= 2 && ok) smaller_wins++;
        }
    }
    report("exact ties on a regular grid", &ta);
    printf("    vertical rays through edges/vertices with >= 2 equal t: %ld, smallest index won: %ld\n",
           ties_seen, smaller_wins);
    CHECK(ties_seen > 1000);
    CHECK_INT(smaller_wins, ties_seen);
    uvt_renderer_free(r);
    mesh_release(&grid);
}

/* The stack keeps a child whose float entry distance is within the box
 * test's margin of the best hit (bvh_traverse.c, box4). A flat grid of
 * float vertices at z = 0, rays from random (double) origins aimed at
 * points on its lines, so that the winner often lies on a box side shared
 * by two leaves: the face of the second leaf ties with the first one's
 * (or beats it by a rounding of t), and its leaf's entry, computed in
 * float from another slab, can exceed the best t by a float rounding, far
 * more than the slack of 1024 double ulps. Dropping that leaf picks the
 * wrong face. */
static void test_stack_margin(void)
{
    uvt_scene s;
    uvt_mesh grid;
    mesh_buf b;
    uvt_renderer *r = NULL;
    int i, j, n = 32;
    tally ta;

    empty_scene(&s);
    mb_init(&b, (size_t)(n + 1) * (size_t)(n + 1), (size_t)2 * (size_t)n * (size_t)n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) mb_vertex(&b, uvt_v3((uvt_real)i / 8, (uvt_real)j / 8, 0));
    for (j = 0; j < n; j++)
        for (i = n - 1; i >= 0; i--) {
            int a = j * (n + 1) + i;
            mb_face(&b, 3, a, a + 1, a + n + 2, 0);
            mb_face(&b, 3, a + n + 2, a + n + 1, a, 0);
        }
    grid = mb_mesh(&b);
    s.meshes = &grid;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    memset(&ta, 0, sizeof ta);
    for (i = 0; i < 20000; i++) {
        int k = (int)(rng_next() % (uint64_t)(n + 1));
        uvt_real a = (uvt_real)rnd_in(0, (double)n / 8);
        uvt_vec3 target = i % 2 ? uvt_v3((uvt_real)k / 8, a, 0) : uvt_v3(a, (uvt_real)k / 8, 0), o;
        if (i % 5 == 0) target = uvt_v3((uvt_real)k / 8, (uvt_real)(rng_next() % (uint64_t)(n + 1)) / 8, 0);
        o = uvt_v3((uvt_real)rnd_in(-2, 8), (uvt_real)rnd_in(-2, 8), (uvt_real)rnd_in(0.1, 4));
        /* t near a random value, not 1: just below a power of two the
         * float spacing is half the relative size. */
        check_ray(r, &s, uvt_ray_make(o, uvt_v3_scale(uvt_v3_sub(target, o), (uvt_real)(1 / rnd_in(0.7, 3)))), 0,
                  UVT_REAL_MAX, &ta);
    }
    report("rays at leaf boundaries (stack)", &ta);
    uvt_renderer_free(r);
    mesh_release(&grid);
}

/* Identical copies of one triangle (identical centroids: the SAH cannot
 * split, the object median takes over) and faces collapsed to one point. */
static void test_degenerate(void)
{
    uvt_scene s;
    uvt_mesh m;
    mesh_buf b;
    uvt_renderer *r = NULL;
    uvt_bvh_stats st;
    uvt_intersection h;
    int i;
    tally ta;

    /* Empty scene. */
    empty_scene(&s);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_stats(r, &st);
    CHECK_INT(st.primitives, 0);
    CHECK_INT(st.nodes, 0);
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1)), 0, UVT_REAL_MAX, &h));
    CHECK(!uvt_renderer_occluded(r, uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1)), 0, UVT_REAL_MAX));
    uvt_renderer_free(r);
    uvt_renderer_free(NULL);
    uvt_renderer_stats(NULL, &st);
    CHECK_INT(st.nodes, 0);

    /* One triangle. */
    mb_init(&b, 3, 1);
    mb_vertex(&b, uvt_v3(0, 0, -2));
    mb_vertex(&b, uvt_v3(1, 0, -2));
    mb_vertex(&b, uvt_v3(0, 1, -2));
    mb_face(&b, 3, 0, 1, 2, 0);
    m = mb_mesh(&b);
    s.meshes = &m;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_stats(r, &st);
    CHECK_INT(st.primitives, 1);
    CHECK_INT(st.nodes, 1);
    CHECK_INT(st.leaves, 1);
    /* The worked example of triangle.h, moved to z = -2: (s, t, w) =
     * (0.25, 0.25, 0.5) at t = 3 from <0.25 0.5 1>. */
    CHECK(uvt_renderer_intersect(r, uvt_ray_make(uvt_v3((uvt_real)0.25, (uvt_real)0.5, 1), uvt_v3(0, 0, -1)),
                                 0, UVT_REAL_MAX, &h));
    CHECK_NEAR(h.hit.t, 3, 4 * UVT_REAL_EPSILON);
    CHECK_INT(h.kind, UVT_KIND_TRIANGLE);
    CHECK_INT(h.primitive, 0);
    CHECK_NEAR(h.uv.x, 0.25, 4 * UVT_REAL_EPSILON); /* no vt: uv = (t, w) */
    CHECK_NEAR(h.uv.y, 0.5, 4 * UVT_REAL_EPSILON);
    {
        /* The same hit without its record, then its record (render.h's
         * example); a closest that is not this query's is refused. */
        const uvt_ray ray = uvt_ray_make(uvt_v3((uvt_real)0.25, (uvt_real)0.5, 1), uvt_v3(0, 0, -1));
        uvt_closest c, c2;
        uvt_intersection rec;
        CHECK(uvt_renderer_closest(r, ray, 0, UVT_REAL_MAX, &c));
        CHECK(uvt_renderer_closest(r, ray, 0, UVT_REAL_MAX, NULL));
        CHECK_NEAR(c.t, 3, 4 * UVT_REAL_EPSILON);
        CHECK_NEAR(c.coords.x, 0.25, 4 * UVT_REAL_EPSILON);
        CHECK_NEAR(c.coords.y, 0.25, 4 * UVT_REAL_EPSILON);
        CHECK_NEAR(c.coords.z, 0.5, 4 * UVT_REAL_EPSILON);
        CHECK_INT(c.primitive, 0);
        CHECK_INT(uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, &c, &rec), UVT_OK);
        CHECK(same_intersection(&rec, &h));
        CHECK_NEAR(rec.uv.x, 0.25, 4 * UVT_REAL_EPSILON);
        CHECK_NEAR(rec.uv.y, 0.5, 4 * UVT_REAL_EPSILON);
        CHECK(rec.hit.normal.x == 0 && rec.hit.normal.y == 0 && rec.hit.normal.z == 1);
        CHECK_INT(uvt_renderer_record(NULL, ray, 0, UVT_REAL_MAX, &c, &rec), UVT_ERR_ARG);
        CHECK_INT(uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, NULL, &rec), UVT_ERR_ARG);
        CHECK_INT(uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, &c, NULL), UVT_ERR_ARG);
        CHECK_INT(uvt_renderer_record(r, ray, 0, 3, &c, &rec), UVT_ERR_ARG); /* t = 3 not in (0, 3) */
        CHECK_INT(uvt_renderer_record(r, ray, 3, 0, &c, &rec), UVT_ERR_ARG);
        c2 = c;
        c2.primitive = 1; /* no such primitive */
        CHECK_INT(uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, &c2, &rec), UVT_ERR_ARG);
        c2 = c;
        c2.coords.x = ulp_nudge(c2.coords.x, 1);
        CHECK_INT(uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, &c2, &rec), UVT_ERR_ARG);
        /* Another ray: its own closest differs, so c is not its hit. */
        CHECK_INT(uvt_renderer_record(r, uvt_ray_make(uvt_v3((uvt_real)0.25, (uvt_real)0.25, 1), uvt_v3(0, 0, -1)),
                                      0, UVT_REAL_MAX, &c, &rec),
                  UVT_ERR_ARG);
        CHECK(!uvt_renderer_closest(r, uvt_ray_make(uvt_v3(2, 2, 1), uvt_v3(0, 0, -1)), 0, UVT_REAL_MAX, &c2));
        CHECK(!uvt_renderer_closest(NULL, ray, 0, UVT_REAL_MAX, &c2));
    }
    /* Open interval: t = 3 is not inside (0, 3). */
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3((uvt_real)0.25, (uvt_real)0.5, 1), uvt_v3(0, 0, -1)),
                                  0, 3, &h));
    /* Zero, NaN direction; NaN interval. */
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, 0)), 0, UVT_REAL_MAX, &h));
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3((uvt_real)NAN, 0, -1)), 0,
                                  UVT_REAL_MAX, &h));
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3((uvt_real)0.2, (uvt_real)0.2, 0), uvt_v3(0, 0, -1)),
                                  (uvt_real)NAN, UVT_REAL_MAX, &h));
    run_rays("single triangle", r, &s, 3, 5000, 5000, 1000);
    uvt_renderer_free(r);
    mesh_release(&m);

    /* 200 copies of one triangle: all tie, face 0 must always win. */
    mb_init(&b, 600, 200);
    for (i = 0; i < 200; i++) {
        int a = mb_vertex(&b, uvt_v3(-1, -1, -2));
        mb_vertex(&b, uvt_v3(1, -1, -2));
        mb_vertex(&b, uvt_v3(0, 1, -2));
        mb_face(&b, 3, a, a + 1, a + 2, 0);
    }
    m = mb_mesh(&b);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("200 identical triangles", r);
    memset(&ta, 0, sizeof ta);
    {
        long wrong = 0;
        for (i = 0; i < 3000; i++) {
            uvt_vec3 o = rnd_point(-3, 3), to = uvt_v3((uvt_real)rnd_in(-1, 1), (uvt_real)rnd_in(-1, 1), -2);
            uvt_ray ray = uvt_ray_make(o, uvt_v3_sub(to, o));
            check_ray(r, &s, ray, 0, UVT_REAL_MAX, &ta);
            if (uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &h) && h.primitive != 0) wrong++;
        }
        CHECK_INT(wrong, 0);
        CHECK(ta.hits > 100);
    }
    report("200 identical triangles", &ta);
    uvt_renderer_free(r);
    mesh_release(&m);

    /* 300 faces with all vertices in one point (zero-size boxes, never hit),
     * plus one real triangle elsewhere. */
    mb_init(&b, 4, 301);
    mb_vertex(&b, uvt_v3((uvt_real)0.5, (uvt_real)0.5, (uvt_real)0.5));
    for (i = 0; i < 300; i++) mb_face(&b, i % 2 ? 3 : 4, 0, 0, 0, 0);
    mb_vertex(&b, uvt_v3(-1, -1, -1));
    mb_vertex(&b, uvt_v3(1, -1, -1));
    mb_vertex(&b, uvt_v3(0, 1, -1));
    mb_face(&b, 3, 1, 2, 3, 0);
    m = mb_mesh(&b);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("300 faces in one point + 1", r);
    memset(&ta, 0, sizeof ta);
    for (i = 0; i < 3000; i++) {
        uvt_vec3 o = rnd_point(-2, 2), to = i % 2 ? uvt_v3((uvt_real)0.5, (uvt_real)0.5, (uvt_real)0.5)
                                                  : rnd_point(-1, 1);
        check_ray(r, &s, uvt_ray_make(o, uvt_v3_sub(to, o)), 0, UVT_REAL_MAX, &ta);
    }
    report("300 faces in one point + 1", &ta);
    uvt_renderer_free(r);
    mesh_release(&m);

    /* Only point faces: no hit anywhere, build terminates. */
    mb_init(&b, 1, 100);
    mb_vertex(&b, uvt_v3(0, 0, 0));
    for (i = 0; i < 100; i++) mb_face(&b, 3, 0, 0, 0, 0);
    m = mb_mesh(&b);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_stats(r, &st);
    CHECK_INT(st.primitives, 100);
    CHECK(!uvt_renderer_intersect(r, uvt_ray_make(uvt_v3(0, 0, 1), uvt_v3(0, 0, -1)), 0, UVT_REAL_MAX, &h));
    uvt_renderer_free(r);
    mesh_release(&m);
}

/* The checks of uvt_renderer_new. */
static void test_validation(void)
{
    uvt_scene s;
    uvt_vec3 p[3];
    uvt_vec2 uv[3];
    uvt_face f;
    uvt_mesh m;
    uvt_material mat;
    uvt_sphere_object so;
    uvt_renderer *r = (uvt_renderer *)&s; /* must be set to NULL on failure */

    p[0] = uvt_v3(0, 0, 0);
    p[1] = uvt_v3(1, 0, 0);
    p[2] = uvt_v3(0, 1, 0);
    uv[0] = uv[1] = uv[2] = uvt_v2(0, 0);
    memset(&f, 0, sizeof f);
    f.n = 3;
    f.v[0] = 0;
    f.v[1] = 1;
    f.v[2] = 2;
    f.vt[0] = f.vn[0] = -1;
    memset(&m, 0, sizeof m);
    m.positions = p;
    m.n_positions = 3;
    m.uvs = uv;
    m.n_uvs = 3;
    m.faces = &f;
    m.n_faces = 1;
    m.material = -1;
    empty_scene(&s);
    s.meshes = &m;
    s.n_meshes = 1;

    CHECK_INT(uvt_renderer_new(NULL, &r), UVT_ERR_ARG);
    CHECK(r == NULL);
    CHECK_INT(uvt_renderer_new(&s, NULL), UVT_ERR_ARG);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_free(r);
    f.v[2] = 3; /* out of range */
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    CHECK(r == NULL);
    f.v[2] = -1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    f.v[2] = 2;
    f.n = 5;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    f.n = 3;
    f.vt[0] = 0;
    f.vt[1] = 1;
    f.vt[2] = 3; /* out of range */
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    f.vt[2] = 2;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_free(r);
    f.vn[0] = 0; /* no normals in the mesh */
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    f.vn[0] = -1;
    m.material = 0; /* no materials */
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    memset(&mat, 0, sizeof mat);
    mat.texture = 0; /* no textures */
    s.materials = &mat;
    s.n_materials = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    mat.texture = -1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_free(r);
    p[1].x = (uvt_real)NAN;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    p[1].x = 1;
    so.sphere.center = uvt_v3(0, 0, 0);
    so.sphere.radius = 0;
    so.material = -1;
    s.spheres = &so;
    s.n_spheres = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    so.sphere.radius = 1;
    so.material = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
    so.material = 0;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_renderer_free(r);
}

static void test_spot(void)
{
    static const char *const files[2] = {"spot_triangulated.obj", "spot_quadrangulated.obj"};
    int i;
    for (i = 0; i < 2; i++) {
        uvt_scene s;
        uvt_mesh m;
        uvt_renderer *r = NULL;
        char name[64];
        if (!test_load_spot(files[i], &m)) {
            printf("SKIP Spot (%s not found; set UVT_SPOT)\n", files[i]);
            continue;
        }
        empty_scene(&s);
        s.meshes = &m;
        s.n_meshes = 1;
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        snprintf(name, sizeof name, "Spot %s", i ? "quads" : "triangles");
        print_stats(name, r);
        run_rays(name, r, &s, 1.2, 500, 1500, 300);
        uvt_renderer_free(r);
        uvt_mesh_free(&m);
    }
}

/* The 4-wide layout (lib/bvh.h): the box-test path this build runs (SSE2
 * or the portable C99 one, `make SIMD=portable`; the suite runs in both),
 * roots with unused child slots (1 to 4 children), and the conservative
 * box test at extreme scales: tiny and huge meshes, a mesh far from the
 * origin, and (double) coordinates beyond the float range, where the float
 * boxes saturate to +-FLT_MAX / +-inf. Every ray against brute force. */
static void test_wide(void)
{
    static const double scales[] = {1, 1e-15, 1e15, 1, 1e39};
    static const double shifts[] = {0, 0, 0, 1e6, 0};
    uvt_scene s;
    uvt_mesh m;
    uvt_renderer *r = NULL;
    int n, k;
    size_t v;
    char name[64];
#if defined(UVT_SIMD_PORTABLE)
    CHECK(strcmp(uvt_bvh_simd(), "portable") == 0);
#elif defined(__SSE2__)
    CHECK(strcmp(uvt_bvh_simd(), "sse2") == 0 || strcmp(uvt_bvh_simd(), "avx2") == 0);
#endif
    printf("box tests: %s\n", uvt_bvh_simd());
    /* 2, 8, 18, 32, 50, 72 and 98 triangles: leaves of up to 8, so roots
     * with 1 to 4 children, and on the avx2 path (8-wide nodes) roots with
     * 5 to 8 children and empty slots. */
    wide8_roots = 0;
    for (n = 1; n <= 7; n++) {
        empty_scene(&s);
        m = make_grid(n, -1);
        s.meshes = &m;
        s.n_meshes = 1;
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        snprintf(name, sizeof name, "wide: %d triangles", 2 * n * n);
        print_stats(name, r);
        run_rays(name, r, &s, 3, 2000, 2000, 300);
        uvt_renderer_free(r);
        mesh_release(&m);
    }
    /* The avx2 path really runs the 8-wide tree: some of these roots hold
     * more than four leaves; the 4-wide paths never. */
    if (wide_width() == 8) CHECK(wide8_roots > 0);
    else CHECK_INT(wide8_roots, 0);
    for (k = 0; k < (int)(sizeof scales / sizeof scales[0]); k++) {
        double sc = scales[k], sh = shifts[k];
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
        if (sc > 1e30) continue; /* beyond float: not a float scene */
#endif
        empty_scene(&s);
        m = make_grid(12, -1);
        for (v = 0; v < m.n_positions; v++) {
            uvt_vec3 *p = &m.positions[v];
            *p = uvt_v3((uvt_real)((double)p->x * sc + sh), (uvt_real)((double)p->y * sc + sh),
                        (uvt_real)((double)p->z * sc));
        }
        s.meshes = &m;
        s.n_meshes = 1;
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        snprintf(name, sizeof name, "wide: grid x %g + %g", sc, sh);
        print_stats(name, r);
        run_rays(name, r, &s, 3 * sc + sh, 3000, 3000, 500);
        uvt_renderer_free(r);
        mesh_release(&m);
    }
}

/* Leaf packets (bvh.h: triangles tested four at a time, bvh_simd.h).
 * k = 1 .. 9 copies of one triangle fill 1 to 3 packets (the SAH cannot
 * split equal centroids below the leaf size), partly empty packets repeat
 * lane 0; every copy reports the same t, so the tie rule inside a packet
 * must give the first copy. Then the same copies mixed with zero-area
 * triangles and quads (never hit, left out of the packets) and a quad in
 * the same plane (a mixed leaf), against brute force. */
static void test_packets(void)
{
    uvt_scene s;
    uvt_mesh m;
    mesh_buf b;
    uvt_renderer *r = NULL;
    uvt_intersection h;
    int k, i, variant;
    char name[64];
    for (variant = 0; variant < 2; variant++)
        for (k = 1; k <= 9; k++) {
            tally ta;
            long wrong = 0;
            int first_real = -1;
            empty_scene(&s);
            mb_init(&b, 4 * (size_t)k + 16, 2 * (size_t)k + 8);
            for (i = 0; i < k; i++) {
                int a;
                if (variant == 1 && i % 2 == 0) {
                    /* Before each other copy: a zero-area triangle (never
                     * hit, left out of the packets) and (i = 0, 2) a quad
                     * collapsed to a point. */
                    a = mb_vertex(&b, uvt_v3(0, 0, -2));
                    mb_vertex(&b, uvt_v3(1, 1, -2));
                    mb_vertex(&b, uvt_v3(2, 2, -2));
                    mb_face(&b, 3, a, a + 1, a + 2, 0);
                    if (i < 4) mb_face(&b, 4, a, a, a, a);
                }
                if (first_real < 0) first_real = (int)b.nf;
                a = mb_vertex(&b, uvt_v3(-1, -1, -2));
                mb_vertex(&b, uvt_v3(1, -1, -2));
                mb_vertex(&b, uvt_v3(0, 1, -2));
                mb_face(&b, 3, a, a + 1, a + 2, 0);
            }
            if (variant == 1) {
                int a = mb_vertex(&b, uvt_v3(-1, -1, -2));
                mb_vertex(&b, uvt_v3(1, -1, -2));
                mb_vertex(&b, uvt_v3(1, 1, -2));
                mb_vertex(&b, uvt_v3(-1, 1, -2));
                mb_face(&b, 4, a, a + 1, a + 2, a + 3);
            }
            m = mb_mesh(&b);
            s.meshes = &m;
            s.n_meshes = 1;
            CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
            snprintf(name, sizeof name, "packets: %d copies%s", k, variant ? " + bad faces + quad" : "");
            memset(&ta, 0, sizeof ta);
            for (i = 0; i < 1500; i++) {
                uvt_vec3 o = rnd_point(-3, 3),
                         to = uvt_v3((uvt_real)rnd_in(-1.2, 1.2), (uvt_real)rnd_in(-1.2, 1.2), -2);
                uvt_ray ray = uvt_ray_make(o, uvt_v3_sub(to, o));
                ref_hit ref;
                check_ray(r, &s, ray, 0, UVT_REAL_MAX, &ta);
                /* Only triangles: the first real copy wins every tie. */
                if (variant == 0 && uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &h) &&
                    h.primitive != (size_t)first_real)
                    wrong++;
                (void)ref;
            }
            CHECK_INT(wrong, 0);
            CHECK(ta.hits > 100);
            report(name, &ta);
            run_rays(name, r, &s, 3, 500, 1500, 300);
            uvt_renderer_free(r);
            mesh_release(&m);
        }
}

/* Quads the BVH treats specially (bilinear.h): it stores their corners
 * mirrored when p2 - p1 is the shorter end ruling and leaves out quads no
 * ray can hit. A bumpy n x n grid of quads sharing edges, jittered so
 * about half are mirrored, with cells of other kinds: a quad with p2 = p1
 * (a triangle's shape, always mirrored) or with p3 = p0 (never), each with
 * a triangle filling the rest of its cell; a bow tie (p2 and p3 swapped:
 * a fold inside); and on top of every fifth cell, faces left out at build
 * time: a quad collapsed to the segment a c, one collapsed to a point, and
 * a sliver whose corners lie within an ulp of a c. Rays at random, aimed
 * at points, edges and corners of the faces (an ulp beside them too) and
 * along the axes: the BVH must give brute force's hit bit for bit. */
static void test_hard_quads(void)
{
    const int n = 12;
    uvt_scene s;
    uvt_mesh m;
    mesh_buf b;
    uvt_renderer *r = NULL;
    int i, j, kinds[5] = {0, 0, 0, 0, 0};
    empty_scene(&s);
    mb_init(&b, (size_t)(n + 1) * (size_t)(n + 1) + 4 * (size_t)n * (size_t)n, 6 * (size_t)n * (size_t)n);
    for (j = 0; j <= n; j++)
        for (i = 0; i <= n; i++) {
            double x = -1 + 2.0 * (i + (i > 0 && i < n ? rnd_in(-0.3, 0.3) : 0)) / n;
            double y = -1 + 2.0 * (j + (j > 0 && j < n ? rnd_in(-0.3, 0.3) : 0)) / n;
            mb_vertex(&b, uvt_v3((uvt_real)x, (uvt_real)y, (uvt_real)(0.2 * sin(2 * x) * cos(3 * y) + rnd_in(-0.05, 0.05))));
        }
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            int a = j * (n + 1) + i, c = a + 1, d = a + n + 2, e = a + n + 1, kind = (i * 7 + j * 3) % 5;
            kinds[kind]++;
            if (kind == 1) { /* p2 = p1: mirrored; the triangle c d e fills the cell */
                mb_face(&b, 4, a, c, c, e);
                mb_face(&b, 3, c, d, e, 0);
            } else if (kind == 2) { /* p3 = p0 */
                mb_face(&b, 4, a, c, d, a);
                mb_face(&b, 3, a, d, e, 0);
            } else if (kind == 3) { /* a bow tie */
                mb_face(&b, 4, a, c, e, d);
            } else {
                mb_face(&b, 4, a, c, d, e);
            }
            if ((i + j) % 5 == 0) {
                /* Faces no ray can hit, over the cell's edge a c. */
                uvt_vec3 pa = b.p[a], pc = b.p[c];
                int k = mb_vertex(&b, uvt_v3_lerp(pa, pc, (uvt_real)0.25)), q;
                mb_vertex(&b, uvt_v3_lerp(pa, pc, (uvt_real)0.75));
                q = mb_vertex(&b, uvt_v3(pa.x, ulp_nudge(pa.y, 1), pa.z));
                mb_vertex(&b, uvt_v3(pc.x, pc.y, ulp_nudge(pc.z, -1)));
                mb_face(&b, 4, a, k, k + 1, c);         /* collapsed to the segment a c */
                mb_face(&b, 4, c, c, c, c);             /* to a point */
                mb_face(&b, 4, q, k, q + 1, k + 1);     /* a sliver along a c */
            }
        }
    m = mb_mesh(&b);
    s.meshes = &m;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("hard quads", r);
    run_rays("hard quads", r, &s, 1.5, 3000, 4000, 900);
    CHECK(kinds[0] > 0 && kinds[1] > 0 && kinds[2] > 0 && kinds[3] > 0);
    uvt_renderer_free(r);
    mesh_release(&m);
}

/* The box test runs in float in both builds (bvh_traverse.c, box4): in the double
 * build the origin is rounded to float, up against a near plane and down
 * against a far one. Axis-aligned triangles make flat boxes (near = far
 * on one axis, so a rounding the wrong way would lose the box), with
 * corners on float values; the rays hit points within an ulp of a box's
 * edge from origins that are not floats (double), including a vertex
 * itself. Then (double) rays whose direction has a component below 2^-60
 * or every component above 2^60, which take the double slab test. */
static void test_float_boxes(void)
{
    uvt_scene s;
    uvt_mesh m;
    mesh_buf b;
    uvt_renderer *r = NULL;
    tally ta;
    int i, axis, near_edge = 0;
    empty_scene(&s);
    mb_init(&b, 64, 32);
    /* On each axis, four unit right triangles in the planes c = 1, 2, 3, 4
     * (c the axis' coordinate), offset so their boxes are disjoint. */
    for (axis = 0; axis < 3; axis++)
        for (i = 0; i < 4; i++) {
            uvt_real q[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
            int a = 0, v;
            for (v = 0; v < 3; v++) {
                uvt_real c[3];
                c[axis] = (uvt_real)(1 + i);
                c[(axis + 1) % 3] = q[v][0] + (uvt_real)(2 * i);
                c[(axis + 2) % 3] = q[v][1] - (uvt_real)(2 * axis);
                if (v == 0) a = mb_vertex(&b, uvt_v3(c[0], c[1], c[2]));
                else mb_vertex(&b, uvt_v3(c[0], c[1], c[2]));
            }
            mb_face(&b, 3, a, a + 1, a + 2, 0);
        }
    m = mb_mesh(&b);
    s.meshes = &m;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    print_stats("float boxes", r);
    memset(&ta, 0, sizeof ta);
    for (i = 0; i < 40000; i++) {
        const uvt_face *f = &m.faces[rng_next() % m.n_faces];
        uvt_vec3 p0 = pos(&m, f, 0), p1 = pos(&m, f, 1), p2 = pos(&m, f, 2), target, o, d;
        /* A point on the edge p0 p1 or p0 p2 (a side of the face's box) or
         * within 2^-40 of it toward the centroid: within a float ulp of
         * the box's boundary; a quarter exactly on it, some at a vertex. */
        double w = (i % 4 == 0) ? 0 : rnd() * 0x1p-40, a = (i % 8 == 1) ? 1 : rnd();
        uvt_vec3 q = i % 2 ? p1 : p2, ctr = uvt_v3_scale(uvt_v3_add(uvt_v3_add(p0, p1), p2), (uvt_real)(1.0 / 3));
        uvt_vec3 e = uvt_v3_add(uvt_v3_scale(p0, (uvt_real)a), uvt_v3_scale(q, (uvt_real)(1 - a)));
        ref_hit ref;
        target = uvt_v3_add(uvt_v3_scale(e, (uvt_real)(1 - w)), uvt_v3_scale(ctr, (uvt_real)w));
        d = uvt_v3((uvt_real)rnd_in(-1, 1), (uvt_real)rnd_in(-1, 1), (uvt_real)rnd_in(-1, 1));
        o = uvt_v3_sub(target, uvt_v3_scale(d, (uvt_real)rnd_in(0.3, 3)));
        check_ray(r, &s, uvt_ray_make(o, d), 0, UVT_REAL_MAX, &ta);
        if (brute(&s, uvt_ray_make(o, d), 0, UVT_REAL_MAX, &ref)) {
            /* Count hits within a float ulp of the winner's box. */
            const uvt_face *g = &m.faces[ref.primitive];
            uvt_vec3 hp = ref.hit.point, lo = pos(&m, g, 0), hi = lo;
            int v;
            for (v = 1; v < 3; v++) {
                uvt_vec3 c = pos(&m, g, v);
                lo = uvt_v3(c.x < lo.x ? c.x : lo.x, c.y < lo.y ? c.y : lo.y, c.z < lo.z ? c.z : lo.z);
                hi = uvt_v3(c.x > hi.x ? c.x : hi.x, c.y > hi.y ? c.y : hi.y, c.z > hi.z ? c.z : hi.z);
            }
            {
                /* The distance to the nearest in-plane box side (the flat
                 * axis is at distance 0 always). */
                int fa = lo.x == hi.x ? 0 : lo.y == hi.y ? 1 : 2, k2;
                double best = 1e300;
                for (k2 = 0; k2 < 3; k2++) {
                    double hv = k2 == 0 ? (double)hp.x : k2 == 1 ? (double)hp.y : (double)hp.z;
                    double l2 = k2 == 0 ? (double)lo.x : k2 == 1 ? (double)lo.y : (double)lo.z;
                    double h2 = k2 == 0 ? (double)hi.x : k2 == 1 ? (double)hi.y : (double)hi.z;
                    if (k2 == fa) continue;
                    if (fabs(hv - l2) < best) best = fabs(hv - l2);
                    if (fabs(hv - h2) < best) best = fabs(hv - h2);
                }
                if (best <= 8 * FLT_EPSILON) near_edge++;
            }
        }
    }
    report("float boxes: hits at box edges", &ta);
    printf("    hits within 8 float ulps of the winner's box boundary: %d\n", near_edge);
    CHECK(near_edge > 10000);
#if !(defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT)
    memset(&ta, 0, sizeof ta);
    for (i = 0; i < 6000; i++) {
        const uvt_face *f = &m.faces[rng_next() % m.n_faces];
        uvt_vec3 target = face_point(&m, f, i % 3), d, o;
        int k = (int)(rng_next() % 3);
        d = uvt_v3((uvt_real)rnd_in(-1, 1), (uvt_real)rnd_in(-1, 1), (uvt_real)rnd_in(-1, 1));
        o = uvt_v3_sub(target, d);
        if (i % 2) {
            /* One component below 2^-60 (not zero). */
            if (k == 0) d.x = (d.x < 0 ? -1 : 1) * 0x1p-70;
            else if (k == 1) d.y = (d.y < 0 ? -1 : 1) * 0x1p-70;
            else d.z = (d.z < 0 ? -1 : 1) * 0x1p-70;
            o = uvt_v3_sub(target, d);
        } else {
            d = uvt_v3_scale(d, 0x1p70); /* every component beyond 2^60 */
        }
        check_ray(r, &s, uvt_ray_make(o, d), 0, UVT_REAL_MAX, &ta);
    }
    report("float boxes: double slab fallback", &ta);
    CHECK(ta.hits > 1000);
#endif
    uvt_renderer_free(r);
    mesh_release(&m);
}

/* A digest of every hit record and occlusion answer for a fixed set of
 * rays (its own generator, so it does not depend on the tests before it)
 * over a mixed mesh of triangles and quads: `make check-simd` compares the
 * lines of every SIMD path (avx2, sse2 from this build, portable from
 * SIMD=portable), which must give the same bits. FNV-1a over the bytes of
 * each answer. */
static void test_digest(void)
{
    uvt_scene s;
    uvt_mesh m;
    uvt_renderer *r = NULL;
    uint64_t h = 0xcbf29ce484222325u, g = 0x9e3779b97f4a7c15u, saved = rng_state;
    long i, hits = 0;
    empty_scene(&s);
    /* The mesh's jitter comes from the shared PRNG: from a fixed state, so
     * that tests added before this one leave the digest as it was. */
    rng_state = 0x13198A2E03707344u;
    m = make_mixed(24);
    rng_state = saved;
    s.meshes = &m;
    s.n_meshes = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    for (i = 0; i < 20000; i++) {
        double c[6];
        int k;
        uvt_intersection sh;
        uvt_ray ray;
        unsigned char rec[1 + sizeof(size_t) + 10 * sizeof(uvt_real)];
        uvt_real v[10];
        size_t n = 0, j;
        for (k = 0; k < 6; k++) {
            g = g * 6364136223846793005u + 1442695040888963407u;
            c[k] = (double)(g >> 11) * (1.0 / 9007199254740992.0) * 6 - 3;
        }
        ray = uvt_ray_make(uvt_v3((uvt_real)c[0], (uvt_real)c[1], (uvt_real)c[2]),
                           uvt_v3((uvt_real)(c[3] - c[0]), (uvt_real)(c[4] - c[1]), (uvt_real)(c[5] - c[2])));
        memset(rec, 0, sizeof rec);
        memset(&sh, 0, sizeof sh);
        rec[n++] = (unsigned char)(uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &sh) |
                                   uvt_renderer_occluded(r, ray, 0, UVT_REAL_MAX) << 1);
        hits += rec[0] & 1;
        memcpy(rec + n, &sh.primitive, sizeof(size_t));
        n += sizeof(size_t);
        v[0] = sh.hit.t, v[1] = sh.hit.point.x, v[2] = sh.hit.point.y, v[3] = sh.hit.point.z;
        v[4] = sh.hit.normal.x, v[5] = sh.hit.normal.y, v[6] = sh.hit.normal.z;
        v[7] = sh.hit.coords.x, v[8] = sh.hit.coords.y, v[9] = sh.hit.coords.z;
        memcpy(rec + n, v, sizeof v);
        n += sizeof v;
        for (j = 0; j < n; j++) h = (h ^ rec[j]) * 0x100000001b3u;
    }
    printf("hits digest (%s, %s): %016llx over %ld hits\n", UVT_REAL_NAME, uvt_bvh_simd(), (unsigned long long)h,
           hits);
    CHECK(hits > 1000);
    uvt_renderer_free(r);
    mesh_release(&m);
}

/* Every test against brute force once per SIMD path this machine runs
 * (lib/bvh.h): a renderer takes the path UVT_SIMD names when it is built
 * (lib/bvh_dispatch.c), so setting it before each round picks the copy of
 * the traversal under test, and each round starts from the same random
 * state, so every path meets the same rays. A path the build or the CPU
 * lacks is reported as another name and skipped; which ones must run is
 * known here: avx2 where it was compiled in (UVT_BVH_AVX2) and the CPU
 * has AVX2, sse2 on every other SSE2 build, portable in SIMD=portable. */
int main(void)
{
    static const char *const paths[3] = {"avx2", "sse2", "portable"};
    int expect[3] = {0, 0, 1}, ran[3] = {0, 0, 0};
    const uint64_t seed = rng_state;
    int p;
#if !defined(UVT_SIMD_PORTABLE) && defined(__SSE2__)
    expect[1] = 1, expect[2] = 0;
#if defined(UVT_BVH_AVX2) && (defined(__GNUC__) || defined(__clang__))
    expect[0] = __builtin_cpu_supports("avx2") != 0;
#endif
#endif
    printf("uvt_real = %s\n", UVT_REAL_NAME);
    test_validation();
    for (p = 0; p < 3; p++) {
        if (setenv("UVT_SIMD", paths[p], 1) != 0 || strcmp(uvt_bvh_simd(), paths[p]) != 0) continue;
        printf("== the %s path\n", paths[p]);
        rng_state = seed;
        test_degenerate();
        test_ties();
        test_stack_margin();
        test_generated();
        test_spot();
        test_wide();
        test_packets();
        test_hard_quads();
        test_float_boxes();
        test_digest();
        ran[p] = 1;
    }
    unsetenv("UVT_SIMD");
    for (p = 0; p < 3; p++) {
        printf("%s path: %s\n", paths[p], ran[p] ? "tested" : "not on this build or CPU");
        CHECK_INT(ran[p], expect[p]);
    }
    return check_done();
}
