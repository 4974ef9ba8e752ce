/* tests/bench/bench_render.c - whole renders (issue 5, parts 2 and 3).
 *
 * Part 2: rays per second of uvt_renderer_intersect (primary rays) and
 * uvt_renderer_occluded (shadow rays toward a point light) on Spot
 * (triangles and quads) and on generated closed meshes of about 10^4, 10^5
 * and 10^6 faces, on one thread and on all cores; the BVH build time and
 * bytes per primitive; ns per ray against log2(primitives).
 *
 * Part 3: image error against time. A checker floor tiled to the horizon
 * and a distant textured sphere, rendered with nearest and bilinear
 * filtering at 1, 4, 16 and 64 samples per pixel; the RMSE of each against
 * a 1024-spp render with the same filter (what the setting converges to),
 * and the render time; plus the RMSE between the two converged images.
 *
 * Usage: bench_render [--quick] [--dir CSVDIR] [--spot SPOTDIR] [--textures DIR]
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "uvtrace/imageio.h"
#include "uvtrace/obj.h"

/* ---- Threads ------------------------------------------------------------ */

typedef struct job {
    const uvt_renderer *r;
    const uvt_ray *rays;
    const uvt_ray *shadow; /* NULL: primary rays */
    size_t begin, end;
    long hits;
} job;

static void run_job(job *j)
{
    size_t i;
    long hits = 0;
    for (i = j->begin; i < j->end; i++) {
        if (j->shadow) {
            hits += uvt_renderer_occluded(j->r, j->shadow[i], 0, 1);
        } else {
            uvt_intersection h;
            if (uvt_renderer_intersect(j->r, j->rays[i], 0, UVT_REAL_MAX, &h)) {
                hits++;
                bench_sink += (double)h.hit.t;
            }
        }
    }
    j->hits = hits;
}

static void *thread_main(void *p)
{
    run_job((job *)p);
    return NULL;
}

/* Traces n rays on `threads` threads (1 = the calling thread); returns the
 * seconds taken and the number of hits. */
static double trace(const uvt_renderer *r, const uvt_ray *rays, const uvt_ray *shadow, size_t n, int threads,
                    long *hits)
{
    job jobs[64];
    pthread_t tid[64];
    double t0 = bench_now();
    int k;
    if (threads > 64) threads = 64;
    for (k = 0; k < threads; k++) {
        jobs[k].r = r, jobs[k].rays = rays, jobs[k].shadow = shadow;
        jobs[k].begin = n * (size_t)k / (size_t)threads;
        jobs[k].end = n * (size_t)(k + 1) / (size_t)threads;
    }
    if (threads == 1) {
        run_job(&jobs[0]);
    } else {
        for (k = 0; k < threads; k++) pthread_create(&tid[k], NULL, thread_main, &jobs[k]);
        for (k = 0; k < threads; k++) pthread_join(tid[k], NULL);
    }
    *hits = 0;
    for (k = 0; k < threads; k++) *hits += jobs[k].hits;
    return bench_now() - t0;
}

/* Mrays/s: median [min max] over bench_reps() repetitions after a warm-up. */
static bench_stats mrays(const uvt_renderer *r, const uvt_ray *rays, const uvt_ray *shadow, size_t n, int threads,
                         long *hits)
{
    double v[16];
    int i, reps = bench_reps();
    trace(r, rays, shadow, n, threads, hits);
    for (i = 0; i < reps; i++) v[i] = (double)n / trace(r, rays, shadow, n, threads, hits) * 1e-6;
    return bench_stats_of(v, reps);
}

/* ---- Part 2 ------------------------------------------------------------- */

static FILE *csv_render;

static void bench_mesh(const char *name, uvt_mesh mesh, int res)
{
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_bvh_stats st;
    size_t n = (size_t)res * (size_t)res, i, nprim = mesh.n_faces;
    uvt_ray *rays = malloc(n * sizeof *rays), *shadow = malloc(n * sizeof *shadow);
    uvt_vec3 c, light;
    uvt_real rad;
    int kind, cores = bench_cores(), tc;
    bench_primary_rays(&mesh, res, res, rays);
    bench_mesh_bounds(&mesh, &c, &rad);
    light = uvt_v3_add(c, uvt_v3(-2 * rad, 3 * rad, 2 * rad));
    if (bench_scene_of_mesh(mesh, &scene) || uvt_renderer_new(&scene, &r)) {
        printf("%-22s could not build the renderer\n", name);
        free(rays), free(shadow);
        uvt_scene_free(&scene);
        return;
    }
    uvt_renderer_stats(r, &st);
    /* Shadow rays: from each primary hit, moved off the surface along the
     * normal (toward the light's side), to the light; a primary miss gives a
     * shadow ray from the eye's side of the scene. */
    for (i = 0; i < n; i++) {
        uvt_intersection h;
        uvt_vec3 o = rays[i].origin;
        if (uvt_renderer_intersect(r, rays[i], 0, UVT_REAL_MAX, &h)) {
            uvt_vec3 nn = h.hit.normal;
            if (uvt_v3_dot(nn, uvt_v3_sub(light, h.hit.point)) < 0) nn = uvt_v3_neg(nn);
            o = uvt_v3_add(h.hit.point, uvt_v3_scale(nn, UVT_R(1e-4) * rad));
        }
        shadow[i] = uvt_ray_make(o, uvt_v3_sub(light, o));
    }
    for (kind = 0; kind < 2; kind++)
        for (tc = 0; tc < 2; tc++) {
            int threads = tc ? cores : 1;
            long hits;
            bench_stats s;
            if (tc && cores == 1) continue;
            bench_progress("render %s, %s rays, %d thread(s)", name, kind ? "shadow" : "primary", threads);
            s = mrays(r, rays, kind ? shadow : NULL, n, threads, &hits);
            printf("%-24s %9zu %-8s %3d  %8.3f [%7.3f %7.3f] Mrays/s  %7.1f ns/ray  hits %5.3f  build %7.3f s  "
                   "%5.1f B/prim\n",
                   name, nprim, kind ? "shadow" : "primary", threads, s.median, s.min, s.max,
                   1e3 / s.median * threads, (double)hits / (double)n, st.build_seconds,
                   (double)st.bytes / (double)nprim);
            fflush(stdout);
            fprintf(csv_render, "%s,%s,%zu,%s,%d,%.5f,%.5f,%.5f,%d,%zu,%.5f,%.6f,%zu,%zu,%d\n", UVT_REAL_NAME, name, nprim,
                    kind ? "shadow" : "primary", threads, s.median, s.min, s.max, s.n, n, (double)hits / (double)n,
                    st.build_seconds, st.bytes, st.nodes, st.max_depth);
        }
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
    free(rays), free(shadow);
}

/* ---- Part 3 ------------------------------------------------------------- */

static uvt_status load_tex(uvt_scene *sc, const char *dir, const char *file, int *idx)
{
    char path[1024];
    uvt_image img;
    uvt_status s;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    s = uvt_image_load(path, 0, &img, NULL);
    if (s) return s;
    return uvt_scene_add_texture(sc, &img, idx);
}

/* The floor: one quad 2000 x 2000 with the 8x8 checker repeated 500 times
 * (a tile of 4 x 4 units); the sphere: radius 3, the earth map, 60 away. */
static uvt_status grazing_scene(const char *texdir, uvt_filter filter, uvt_scene *sc, uvt_camera *cam)
{
    uvt_material m = uvt_material_default();
    uvt_mesh mesh;
    uvt_light l;
    uvt_sphere_object so;
    int t0, t1, m0, m1, k;
    uvt_status s;
    static const double P[4][2] = { { -1000, 1000 }, { 1000, 1000 }, { 1000, -1000 }, { -1000, -1000 } };
    uvt_scene_init(sc);
    sc->background = uvt_v3(0.6, 0.7, 0.9);
    sc->ambient = uvt_v3(0.3, 0.3, 0.3);
    if ((s = load_tex(sc, texdir, "checker_8x8.ppm", &t0)) || (s = load_tex(sc, texdir, "earth.ppm", &t1))) return s;
    m.color = uvt_v3(1, 1, 1);
    m.sampler.filter = filter;
    m.texture = t0;
    if ((s = uvt_scene_add_material(sc, m, &m0))) return s;
    m.texture = t1;
    if ((s = uvt_scene_add_material(sc, m, &m1))) return s;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = malloc(4 * sizeof *mesh.positions);
    mesh.uvs = malloc(4 * sizeof *mesh.uvs);
    mesh.faces = malloc(sizeof *mesh.faces);
    if (!mesh.positions || !mesh.uvs || !mesh.faces) return UVT_ERR_NOMEM;
    mesh.n_positions = mesh.n_uvs = 4;
    mesh.n_faces = 1;
    for (k = 0; k < 4; k++) {
        mesh.positions[k] = uvt_v3((uvt_real)P[k][0], 0, (uvt_real)P[k][1]);
        mesh.uvs[k] = uvt_v2((uvt_real)((P[k][0] + 1000) / 4), (uvt_real)((1000 - P[k][1]) / 4));
        mesh.faces[0].v[k] = mesh.faces[0].vt[k] = k;
        mesh.faces[0].vn[k] = -1;
    }
    mesh.faces[0].n = 4;
    mesh.material = m0;
    if ((s = uvt_scene_add_mesh(sc, &mesh, NULL))) return s;
    so.sphere.center = uvt_v3(8, 4, -60);
    so.sphere.radius = 3;
    so.material = m1;
    if ((s = uvt_scene_add_sphere(sc, so))) return s;
    memset(&l, 0, sizeof l);
    l.kind = UVT_LIGHT_DIRECTIONAL;
    l.direction = uvt_v3(-0.3, -1, -0.4);
    l.color = uvt_v3(0.8, 0.8, 0.8);
    if ((s = uvt_scene_add_light(sc, l))) return s;
    cam->eye = uvt_v3(0, 1.5, 0);
    cam->look_at = uvt_v3(0, 1.0, -20);
    cam->up = uvt_v3(0, 1, 0);
    cam->vfov_deg = 40;
    return UVT_OK;
}

static double rmse(const uvt_image *a, const uvt_image *b)
{
    size_t i, n = (size_t)a->width * (size_t)a->height * (size_t)a->channels;
    double s = 0;
    for (i = 0; i < n; i++) {
        double d = (double)a->data[i] - (double)b->data[i];
        s += d * d;
    }
    return sqrt(s / (double)n);
}

static int bench_image(const char *texdir, FILE *out)
{
    static const int spps[4] = { 1, 4, 16, 64 };
    static const char *fname[2] = { "nearest", "bilinear" };
    uvt_scene sc[2];
    uvt_renderer *r[2] = { NULL, NULL };
    uvt_camera cam;
    uvt_render_options opt;
    uvt_image ref[2];
    int f, k, ref_spp = bench_quick ? 256 : 1024;
    double t0, tref;
    for (f = 0; f < 2; f++) {
        uvt_status s = grazing_scene(texdir, f ? UVT_FILTER_BILINEAR : UVT_FILTER_NEAREST, &sc[f], &cam);
        if (s || (s = uvt_renderer_new(&sc[f], &r[f]))) {
            printf("image error: cannot build the grazing scene from %s: %s\n", texdir, uvt_strerror(s));
            return 1;
        }
    }
    cam.width = bench_quick ? 160 : 320;
    cam.height = bench_quick ? 90 : 180;
    uvt_render_options_init(&opt);
    opt.threads = 0;
    printf("\nImage error against time (%d x %d, all cores; each filter against its own %d-spp render)\n", cam.width,
           cam.height, ref_spp);
    printf("%-9s %5s %10s %10s %10s\n", "filter", "spp", "RMSE", "seconds", "ns/sample");
    for (f = 0; f < 2; f++) {
        opt.spp = ref_spp;
        bench_progress("image error: %s, %d-spp reference, %d x %d", fname[f], ref_spp, cam.width, cam.height);
        t0 = bench_now();
        if (uvt_render(r[f], &cam, &opt, &ref[f])) return 1;
        tref = bench_now() - t0;
        printf("%-9s %5d %10s %10.3f %10.1f\n", fname[f], ref_spp, "(ref)", tref,
               tref * 1e9 / ((double)cam.width * cam.height * ref_spp));
        fprintf(out, "%s,%d,0,%.6f,%d,%d\n", fname[f], ref_spp, tref, cam.width, cam.height);
        for (k = 0; k < 4; k++) {
            uvt_image img;
            double v[8];
            int reps = spps[k] >= 64 ? 1 : 3, i;
            bench_stats s;
            opt.spp = spps[k];
            bench_progress("image error: %s, %d spp", fname[f], spps[k]);
            for (i = 0; i < reps; i++) {
                t0 = bench_now();
                if (uvt_render(r[f], &cam, &opt, &img)) return 1;
                v[i] = bench_now() - t0;
                if (i + 1 < reps) uvt_image_free(&img);
            }
            s = bench_stats_of(v, reps);
            printf("%-9s %5d %10.5f %10.3f %10.1f\n", fname[f], spps[k], rmse(&img, &ref[f]), s.median,
                   s.median * 1e9 / ((double)cam.width * cam.height * spps[k]));
            fprintf(out, "%s,%d,%.6g,%.6f,%d,%d\n", fname[f], spps[k], rmse(&img, &ref[f]), s.median, cam.width,
                    cam.height);
            uvt_image_free(&img);
        }
    }
    printf("converged nearest vs converged bilinear (%d spp each): RMSE %.5f\n", ref_spp, rmse(&ref[0], &ref[1]));
    fprintf(out, "nearest-vs-bilinear,%d,%.6g,0,%d,%d\n", ref_spp, rmse(&ref[0], &ref[1]), cam.width, cam.height);
    uvt_image_free(&ref[0]);
    uvt_image_free(&ref[1]);
    for (f = 0; f < 2; f++) {
        uvt_renderer_free(r[f]);
        uvt_scene_free(&sc[f]);
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *dir = "build/bench", *spot = "textures/spot", *texdir = "textures/ppm";
    char path[1024];
    FILE *img_csv;
    static const size_t sizes[3] = { 10000, 100000, 1000000 };
    int i, q, k, rc;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) bench_quick = 1;
        else if (!strcmp(argv[i], "--dir") && i + 1 < argc) dir = argv[++i];
        else if (!strcmp(argv[i], "--spot") && i + 1 < argc) spot = argv[++i];
        else if (!strcmp(argv[i], "--textures") && i + 1 < argc) texdir = argv[++i];
    }
    snprintf(path, sizeof path, "%s/render_%s.csv", dir, UVT_REAL_NAME);
    csv_render = fopen(path, "w");
    if (!csv_render) { perror(path); return 1; }
    fprintf(csv_render, "precision,mesh,primitives,rays,threads,mrays_median,mrays_min,mrays_max,reps,n_rays,hit_rate,"
                        "build_s,bvh_bytes,bvh_nodes,bvh_depth\n");
    printf("\nWhole renders, uvt_real = %s: Mrays/s (median [min max] of %d), ns/ray = per thread\n", UVT_REAL_NAME,
           bench_reps());
    printf("BVH: %s, box and packet tests %s\n", strcmp(uvt_bvh_simd(), "avx2") == 0 ? "8-wide" : "4-wide",
           uvt_bvh_simd());
    for (q = 0; q < 2; q++) {
        uvt_mesh m;
        uvt_diag dg;
        snprintf(path, sizeof path, "%s/%s", spot, q ? "spot_quadrangulated.obj" : "spot_triangulated.obj");
        if (uvt_mesh_load_obj(path, &m, &dg) == UVT_OK) {
            bench_mesh(q ? "spot (quads)" : "spot (triangles)", m, bench_quick ? 128 : 384);
        } else {
            char msg[1024];
            printf("Spot not found (%s): skipped\n", uvt_diag_format(&dg, msg, sizeof msg));
        }
    }
    for (k = 0; k < 3; k++)
        for (q = 0; q < 2; q++) {
            uvt_mesh m;
            char name[64];
            if (bench_quick && k == 2) continue;
            if (bench_mesh_generate(sizes[k], q, &m)) continue;
            snprintf(name, sizeof name, "generated 1e%d (%s)", k + 4, q ? "quads" : "triangles");
            bench_mesh(name, m, bench_quick ? 128 : 384);
        }
    fclose(csv_render);
    if (bench_quick && strcmp(UVT_REAL_NAME, "double")) return 0;
    snprintf(path, sizeof path, "%s/image_%s.csv", dir, UVT_REAL_NAME);
    img_csv = fopen(path, "w");
    if (!img_csv) { perror(path); return 1; }
    fprintf(img_csv, "filter,spp,rmse,seconds,width,height\n");
    rc = bench_image(texdir, img_csv);
    fclose(img_csv);
    return rc;
}
