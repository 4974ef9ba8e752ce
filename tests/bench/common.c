/* tests/bench/common.c - clock, PRNG, statistics and the generated meshes
 * and rays shared by the benchmark programs (see common.h). */
#include "common.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "uvtrace/obj.h"

volatile double bench_sink;
int bench_quick;

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

uint64_t bench_rng_next(bench_rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double bench_rng_unit(bench_rng *r) { return (double)(bench_rng_next(r) >> 11) * (1.0 / 9007199254740992.0); }

double bench_rng_range(bench_rng *r, double lo, double hi) { return lo + (hi - lo) * bench_rng_unit(r); }

uvt_vec3 bench_rng_dir(bench_rng *r)
{
    /* Uniform on the sphere (Archimedes): z uniform in [-1, 1], angle uniform. */
    double z = bench_rng_range(r, -1.0, 1.0), a = bench_rng_range(r, 0.0, 6.283185307179586);
    double s = sqrt(1.0 - z * z);
    return uvt_v3((uvt_real)(s * cos(a)), (uvt_real)(s * sin(a)), (uvt_real)z);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y ? 1 : 0;
}

bench_stats bench_stats_of(double *v, int n)
{
    bench_stats s;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    s.n = n;
    s.min = v[0];
    s.max = v[n - 1];
    s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    return s;
}

double bench_quantile(double *v, size_t n, double p)
{
    size_t k;
    if (n == 0)
        return 0.0;
    qsort(v, n, sizeof *v, cmp_double);
    k = (size_t)ceil(p * (double)n);
    if (k < 1)
        k = 1;
    if (k > n)
        k = n;
    return v[k - 1];
}

int bench_reps(void) { return bench_quick ? 5 : 7; }

int bench_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (int)n;
}

void bench_progress(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("  .. ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    fflush(stderr);
    va_end(ap);
}

/* Rounds to float through a volatile (docs/NUMERICS.md: the SLP vectorizer can
 * drop adjacent float round trips at -O2). */
static uvt_real to_float_real(double x)
{
    volatile float f = (float)x;
    return (uvt_real)f;
}

uvt_status bench_mesh_generate(size_t target, int quads, uvt_mesh *mesh)
{
    /* Rings k = 1 .. nlat-1 at polar angle phi = pi k / nlat, nlon vertices
     * each, plus the two poles: (nlat - 2) nlon quads between rings (or twice
     * as many triangles) and 2 nlon pole triangles. With nlon = 2 nlat the
     * face count is about 2 nlat^2 (quads) or 4 nlat^2 (triangles). */
    size_t nlat = (size_t)floor(sqrt((double)target / (quads ? 2.0 : 4.0)) + 0.5), nlon, nv, nf, k, j, f = 0;
    const double pi = 3.14159265358979323846;
    memset(mesh, 0, sizeof *mesh);
    mesh->material = -1;
    if (nlat < 3)
        nlat = 3;
    nlon = 2 * nlat;
    nv = (nlat - 1) * nlon + 2;
    nf = (nlat - 2) * nlon * (quads ? 1 : 2) + 2 * nlon;
    mesh->positions = malloc(nv * sizeof *mesh->positions);
    mesh->faces = malloc(nf * sizeof *mesh->faces);
    mesh->uvs = malloc(nv * sizeof *mesh->uvs);
    if (!mesh->positions || !mesh->faces || !mesh->uvs) {
        uvt_mesh_free(mesh);
        return UVT_ERR_NOMEM;
    }
    mesh->n_positions = mesh->n_uvs = nv;
    mesh->n_faces = nf;
    for (k = 1; k < nlat; k++)
        for (j = 0; j < nlon; j++) {
            double phi = pi * (double)k / (double)nlat, th = 2 * pi * (double)j / (double)nlon;
            /* bumps that fade out toward the poles, so the surface stays a
             * simple closed surface (star-shaped about the origin) */
            double sp = sin(phi), rad = 1.0 + sp * sp * (0.08 * sin(5 * th) * sin(4 * phi) + 0.03 * cos(11 * th + 3 * phi));
            size_t i = (k - 1) * nlon + j;
            mesh->positions[i] = uvt_v3(to_float_real(rad * sin(phi) * cos(th)), to_float_real(-rad * cos(phi)),
                                        to_float_real(-rad * sin(phi) * sin(th)));
            mesh->uvs[i] = uvt_v2((uvt_real)((double)j / (double)nlon), (uvt_real)((double)k / (double)nlat));
        }
    mesh->positions[nv - 2] = uvt_v3(0, -1, 0); /* south pole */
    mesh->positions[nv - 1] = uvt_v3(0, 1, 0);  /* north pole */
    mesh->uvs[nv - 2] = uvt_v2(0.5, 0);
    mesh->uvs[nv - 1] = uvt_v2(0.5, 1);
#define BENCH_V(k, j) ((int32_t)(((k) - 1) * nlon + ((j) % nlon)))
    for (j = 0; j < nlon; j++) {
        uvt_face *a = &mesh->faces[f++], *b = &mesh->faces[f++];
        a->n = b->n = 3;
        a->v[0] = (int32_t)(nv - 2), a->v[1] = BENCH_V(1, j + 1), a->v[2] = BENCH_V(1, j);
        b->v[0] = (int32_t)(nv - 1), b->v[1] = BENCH_V(nlat - 1, j), b->v[2] = BENCH_V(nlat - 1, j + 1);
        a->v[3] = b->v[3] = 0;
    }
    for (k = 1; k + 1 < nlat; k++)
        for (j = 0; j < nlon; j++) {
            int32_t c0 = BENCH_V(k, j), c1 = BENCH_V(k, j + 1), c2 = BENCH_V(k + 1, j + 1), c3 = BENCH_V(k + 1, j);
            if (quads) {
                uvt_face *q = &mesh->faces[f++];
                q->n = 4;
                q->v[0] = c0, q->v[1] = c1, q->v[2] = c2, q->v[3] = c3;
            } else {
                uvt_face *a = &mesh->faces[f++], *b = &mesh->faces[f++];
                a->n = b->n = 3;
                a->v[0] = c0, a->v[1] = c1, a->v[2] = c2, a->v[3] = 0;
                b->v[0] = c0, b->v[1] = c2, b->v[2] = c3, b->v[3] = 0;
            }
        }
#undef BENCH_V
    for (k = 0; k < nf; k++) {
        int c;
        for (c = 0; c < 4; c++) {
            mesh->faces[k].vt[c] = c < mesh->faces[k].n ? mesh->faces[k].v[c] : 0;
            mesh->faces[k].vn[c] = -1;
        }
    }
    return UVT_OK;
}

void bench_mesh_bounds(const uvt_mesh *m, uvt_vec3 *centre, uvt_real *radius)
{
    uvt_vec3 lo = m->positions[0], hi = m->positions[0], c;
    uvt_real r2 = 0;
    size_t i;
    for (i = 1; i < m->n_positions; i++) {
        lo = uvt_v3_min(lo, m->positions[i]);
        hi = uvt_v3_max(hi, m->positions[i]);
    }
    c = uvt_v3_scale(uvt_v3_add(lo, hi), UVT_R(0.5));
    for (i = 0; i < m->n_positions; i++) {
        uvt_real d = uvt_v3_length2(uvt_v3_sub(m->positions[i], c));
        if (d > r2)
            r2 = d;
    }
    *centre = c;
    *radius = (uvt_real)sqrt((double)r2);
}

void bench_primary_rays(const uvt_mesh *m, int width, int height, uvt_ray *rays)
{
    uvt_camera cam;
    uvt_vec3 c;
    uvt_real r;
    int x, y;
    bench_mesh_bounds(m, &c, &r);
    cam.eye = uvt_v3_add(c, uvt_v3_scale(uvt_v3_normalize(uvt_v3(0.6, 0.35, 1.0)), UVT_R(2.5) * r));
    cam.look_at = c;
    cam.up = uvt_v3(0, 1, 0);
    cam.vfov_deg = 45;
    cam.width = width;
    cam.height = height;
    for (y = 0; y < height; y++)
        for (x = 0; x < width; x++)
            rays[(size_t)y * (size_t)width + (size_t)x] =
                uvt_camera_ray(&cam, (uvt_real)x + UVT_R(0.5), (uvt_real)y + UVT_R(0.5));
}

void bench_edge_rays(const uvt_mesh *m, size_t n, uint64_t seed, uvt_ray *rays)
{
    bench_rng rng;
    uvt_vec3 c;
    uvt_real r;
    size_t i;
    rng.s = seed;
    bench_mesh_bounds(m, &c, &r);
    for (i = 0; i < n; i++) {
        const uvt_face *f = &m->faces[bench_rng_next(&rng) % m->n_faces];
        int e = (int)(bench_rng_next(&rng) % (uint64_t)f->n);
        uvt_vec3 a = m->positions[f->v[e]], b = m->positions[f->v[(e + 1) % f->n]], p, o;
        if (i % 3 == 2) {
            p = a; /* a vertex */
        } else {
            double s = bench_rng_range(&rng, 0.001, 0.999);
            /* a + s (b - a), evaluated in double and rounded once: within
             * half an ulp of uvt_real of the exact edge point. */
            p = uvt_v3((uvt_real)((double)a.x + s * ((double)b.x - (double)a.x)),
                       (uvt_real)((double)a.y + s * ((double)b.y - (double)a.y)),
                       (uvt_real)((double)a.z + s * ((double)b.z - (double)a.z)));
        }
        {
            /* Toward a point q near the centre, about which the generated
             * surface is star-shaped: the line from q through p meets the
             * surface only at p, so the ray from outside crosses the surface
             * there (it cannot just touch a convex edge or vertex). */
            uvt_vec3 q = uvt_v3_add(c, uvt_v3_scale(bench_rng_dir(&rng), UVT_R(0.2) * r)), w;
            w = uvt_v3_normalize(uvt_v3_sub(p, q));
            o = uvt_v3_add(q, uvt_v3_scale(w, UVT_R(3.0) * r));
        }
        rays[i] = uvt_ray_make(o, uvt_v3_sub(p, o));
    }
}

void bench_surface_rays(const uvt_mesh *m, size_t n, uint64_t seed, uvt_ray *rays)
{
    bench_rng rng;
    size_t i;
    rng.s = seed;
    for (i = 0; i < n; i++) {
        const uvt_face *f = &m->faces[bench_rng_next(&rng) % m->n_faces];
        double w[4], sum = 0, p[3] = { 0, 0, 0 };
        int v;
        for (v = 0; v < f->n; v++) sum += (w[v] = bench_rng_range(&rng, 0.05, 1.0));
        for (v = 0; v < f->n; v++) {
            uvt_vec3 q = m->positions[f->v[v]];
            p[0] += w[v] / sum * (double)q.x;
            p[1] += w[v] / sum * (double)q.y;
            p[2] += w[v] / sum * (double)q.z;
        }
        rays[i] = uvt_ray_make(uvt_v3((uvt_real)p[0], (uvt_real)p[1], (uvt_real)p[2]), bench_rng_dir(&rng));
    }
}

uvt_status bench_scene_of_mesh(uvt_mesh mesh, uvt_scene *scene)
{
    uvt_status st;
    int mi;
    uvt_scene_init(scene);
    st = uvt_scene_add_material(scene, uvt_material_default(), &mi);
    if (st) {
        uvt_mesh_free(&mesh);
        return st;
    }
    mesh.material = mi;
    return uvt_scene_add_mesh(scene, &mesh, NULL);
}
