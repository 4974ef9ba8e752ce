// tests/bench/bench_peers.cpp - uvtrace beside the best existing systems, in
// one process, on the same inputs (issue 5, part 4).
//
//   Embree 3 (rtcIntersect1, single-ray): the same meshes (Spot and the
//   generated ones), the same primary rays, one thread and all cores
//   (uvt_renderer_closest, which returns what rtcIntersect1 does, and
//   uvt_renderer_intersect with the whole record, "with record"); the
//   leak count on the edge-aimed rays of the generated closed meshes (Embree
//   default and with RTC_SCENE_FLAG_ROBUST); uvtrace's ratio.
//   OpenImageIO TextureSystem: the same float texture, the same (u, v)
//   lookups, bilinear, no MIP mapping, periodic wrap; lookups per second and
//   the largest difference from uvt_image_sample; uvtrace's ratio.
//
// Conventions matched for OIIO: its (s, t) has t = 0 at the top row, so
// t = 1 - v; both put texel i's centre at (i + 0.5) / W.
//
// A peer that is not installed is reported as missing, not as a failure.
// Usage: bench_peers [--quick] [--dir CSVDIR] [--spot SPOTDIR]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "common.h"
#include "uvtrace/obj.h"

#ifdef BENCH_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif
#ifdef BENCH_HAVE_OIIO
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#endif

static FILE *csv;
static std::string outdir = "build/bench";

template <class F> static bench_stats rate(F &&run, double count)
{
    double v[16];
    int reps = bench_reps();
    run(); // warm-up
    for (int i = 0; i < reps; i++) {
        double t0 = bench_now();
        run();
        v[i] = count / (bench_now() - t0) * 1e-6;
    }
    return bench_stats_of(v, reps);
}

// Splits [0, n) over `threads` threads (1 = the calling thread).
template <class F> static void parallel(size_t n, int threads, F &&body)
{
    if (threads <= 1) {
        body(size_t(0), n);
        return;
    }
    std::vector<std::thread> t;
    for (int k = 0; k < threads; k++)
        t.emplace_back([&, k] { body(n * size_t(k) / size_t(threads), n * size_t(k + 1) / size_t(threads)); });
    for (auto &th : t) th.join();
}

static void row(const char *peer, const char *name, size_t prims, int threads, bench_stats u, bench_stats p,
                size_t n, long uleaks, long pleaks, long probust, long disagree, double ubuild, double pbuild,
                double maxdiff)
{
    double ratio = u.median / p.median;
    printf("%-8s %-26s %8zu %2d  uvtrace %8.3f [%7.3f %7.3f]  %s %8.3f [%7.3f %7.3f]  ratio %5.2f", peer, name, prims,
           threads, u.median, u.min, u.max, peer, p.median, p.min, p.max, ratio);
    if (uleaks >= 0) printf("  leaks %ld / %ld (robust %ld)", uleaks, pleaks, probust);
    if (maxdiff >= 0) printf("  max diff %.3g", maxdiff);
    printf("\n");
    fflush(stdout);
    fprintf(csv, "%s,%s,%s,%zu,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%zu,%ld,%ld,%ld,%ld,%.6f,%.6f,%.6g\n",
            UVT_REAL_NAME, peer, name, prims, threads, u.median, u.min, u.max, p.median, p.min, p.max, ratio, n,
            uleaks, pleaks, probust, disagree, ubuild, pbuild, maxdiff);
}

/* ---- Embree ------------------------------------------------------------- */
#ifdef BENCH_HAVE_EMBREE
struct embree_scene {
    RTCScene scene = nullptr;
    double build = 0;
};

static embree_scene embree_build(RTCDevice dev, const uvt_mesh &m, bool quads, bool robust)
{
    embree_scene es;
    double t0 = bench_now();
    es.scene = rtcNewScene(dev);
    if (robust) rtcSetSceneFlags(es.scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(dev, quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = (float *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                m.n_positions);
    for (size_t i = 0; i < m.n_positions; i++) {
        v[3 * i] = (float)m.positions[i].x, v[3 * i + 1] = (float)m.positions[i].y;
        v[3 * i + 2] = (float)m.positions[i].z;
    }
    unsigned *ix = (unsigned *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                                       quads ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3,
                                                       (quads ? 4 : 3) * sizeof(unsigned), m.n_faces);
    for (size_t i = 0; i < m.n_faces; i++) {
        const uvt_face &f = m.faces[i];
        if (quads) {
            // A triangle in a quad mesh (the generated meshes' pole fans) is
            // the quad with its last vertex repeated (Embree's convention).
            for (int c = 0; c < 4; c++) ix[4 * i + c] = (unsigned)f.v[c < f.n ? c : 2];
        } else {
            for (int c = 0; c < 3; c++) ix[3 * i + c] = (unsigned)f.v[c];
        }
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(es.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(es.scene);
    es.build = bench_now() - t0;
    return es;
}

static bool embree_hit(RTCScene s, const uvt_ray &r, float *t)
{
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = (float)r.origin.x, rh.ray.org_y = (float)r.origin.y, rh.ray.org_z = (float)r.origin.z;
    rh.ray.dir_x = (float)r.dir.x, rh.ray.dir_y = (float)r.dir.y, rh.ray.dir_z = (float)r.dir.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = INFINITY;
    rh.ray.time = 0;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s, &ctx, &rh);
    *t = rh.ray.tfar;
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

// rtcIntersect1 / rtcOccluded1 with the ray's own [tnear, tfar].
static void embree_ray(const uvt_ray &r, float tnear, float tfar, RTCRay *ray)
{
    ray->org_x = (float)r.origin.x, ray->org_y = (float)r.origin.y, ray->org_z = (float)r.origin.z;
    ray->dir_x = (float)r.dir.x, ray->dir_y = (float)r.dir.y, ray->dir_z = (float)r.dir.z;
    ray->tnear = tnear;
    ray->tfar = tfar;
    ray->time = 0;
    ray->mask = 0xffffffffu;
    ray->id = 0;
    ray->flags = 0;
}

static bool embree_hit_range(RTCScene s, const uvt_ray &r, float tnear, float tfar, float *t)
{
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    embree_ray(r, tnear, tfar, &rh.ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s, &ctx, &rh);
    *t = rh.ray.tfar;
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

static bool embree_occluded(RTCScene s, const uvt_ray &r, float tnear, float tfar)
{
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray;
    embree_ray(r, tnear, tfar, &ray);
    rtcOccluded1(s, &ctx, &ray);
    return ray.tfar < 0; // Embree sets tfar = -inf on an occluded ray
}

// Shadow rays (from the primary hits toward a point light, t in (0, 1),
// rtcOccluded1) and incoherent rays (bench_surface_rays: closest hit and
// occlusion), uvtrace against Embree on the same rays, one thread and all
// cores. Rows named "<mesh>: <rays> <query>" (no comma: the CSV is unquoted).
static void embree_more(RTCScene es, double ebuild, const uvt_renderer *r, const uvt_mesh &mesh, const char *name,
                        const std::vector<uvt_ray> &primary, double ubuild)
{
    int cores = bench_cores();
    size_t n = primary.size();
    uvt_vec3 c;
    uvt_real rad;
    bench_mesh_bounds(&mesh, &c, &rad);
    uvt_vec3 light = uvt_v3_add(c, uvt_v3(-2 * rad, 3 * rad, 2 * rad));
    std::vector<uvt_ray> shadow(n), inco(n);
    for (size_t i = 0; i < n; i++) {
        uvt_intersection h;
        uvt_vec3 o = primary[i].origin;
        if (uvt_renderer_intersect(r, primary[i], 0, UVT_REAL_MAX, &h)) {
            uvt_vec3 nn = h.hit.normal;
            if (uvt_v3_dot(nn, uvt_v3_sub(light, h.hit.point)) < 0) nn = uvt_v3_neg(nn);
            o = uvt_v3_add(h.hit.point, uvt_v3_scale(nn, UVT_R(1e-4) * rad));
        }
        shadow[i] = uvt_ray_make(o, uvt_v3_sub(light, o));
    }
    bench_surface_rays(&mesh, n, 0x1c0e, inco.data());
    const uvt_real ieps = UVT_R(1e-4) * rad;
    for (int kind = 0; kind < 3; kind++) {
        const std::vector<uvt_ray> &rays = kind == 0 ? shadow : inco;
        uvt_real t0 = kind == 0 ? 0 : ieps, t1 = kind == 0 ? 1 : UVT_REAL_MAX;
        float f0 = (float)t0, f1 = kind == 0 ? 1.0f : INFINITY;
        bool occl = kind != 1;
        long disagree = 0;
        for (size_t i = 0; i < n; i++) {
            float t;
            bool u = occl ? uvt_renderer_occluded(r, rays[i], t0, t1) : uvt_renderer_intersect(r, rays[i], t0, t1, nullptr);
            bool p = occl ? embree_occluded(es, rays[i], f0, f1) : embree_hit_range(es, rays[i], f0, f1, &t);
            disagree += u != p;
        }
        char label[96];
        snprintf(label, sizeof label, "%s: %s %s", name, kind == 0 ? "shadow" : "incoherent",
                 occl ? "occluded" : "closest");
        for (int tc = 0; tc < 2; tc++) {
            int threads = tc ? cores : 1;
            if (tc && cores == 1) continue;
            bench_progress("embree vs uvtrace: %s, %d thread(s)", label, threads);
            bench_stats u = rate(
                [&] {
                    parallel(n, threads, [&](size_t b, size_t e) {
                        double acc = 0;
                        uvt_closest h;
                        for (size_t i = b; i < e; i++) {
                            if (occl) acc += uvt_renderer_occluded(r, rays[i], t0, t1);
                            else if (uvt_renderer_closest(r, rays[i], t0, t1, &h)) acc += (double)h.t;
                        }
                        bench_sink += acc;
                    });
                },
                (double)n);
            bench_stats p = rate(
                [&] {
                    parallel(n, threads, [&](size_t b, size_t e) {
                        double acc = 0;
                        float t;
                        for (size_t i = b; i < e; i++) {
                            if (occl) acc += embree_occluded(es, rays[i], f0, f1);
                            else if (embree_hit_range(es, rays[i], f0, f1, &t)) acc += (double)t;
                        }
                        bench_sink += acc;
                    });
                },
                (double)n);
            row("embree", label, mesh.n_faces, threads, u, p, n, -1, -1, -1, disagree, ubuild, ebuild, -1);
        }
    }
}

static void embree_mesh(RTCDevice dev, const char *name, uvt_mesh mesh, bool quads, bool leak_test, int res)
{
    int cores = bench_cores();
    size_t n = size_t(res) * size_t(res), prims = mesh.n_faces;
    std::vector<uvt_ray> rays(n), edge;
    bench_primary_rays(&mesh, res, res, rays.data());
    size_t ne = leak_test ? (bench_quick ? 20000 : 100000) : 0;
    edge.resize(ne);
    if (ne) bench_edge_rays(&mesh, ne, 0x1ea4, edge.data());
    embree_scene es = embree_build(dev, mesh, quads, false);
    embree_scene er = leak_test ? embree_build(dev, mesh, quads, true) : embree_scene();
    uvt_scene scene;
    uvt_renderer *r = nullptr;
    if (bench_scene_of_mesh(mesh, &scene) || uvt_renderer_new(&scene, &r)) {
        printf("embree   %-26s: uvtrace could not build the renderer\n", name);
        return;
    }
    uvt_bvh_stats st;
    uvt_renderer_stats(r, &st);
    // hit/miss agreement on the primary rays, and the leaks
    long disagree = 0, ul = -1, pl = -1, prl = -1;
    for (size_t i = 0; i < n; i++) {
        float t;
        if (uvt_renderer_intersect(r, rays[i], 0, UVT_REAL_MAX, nullptr) != embree_hit(es.scene, rays[i], &t))
            disagree++;
    }
    if (ne) {
        ul = pl = prl = 0;
        for (size_t i = 0; i < ne; i++) {
            float t;
            ul += !uvt_renderer_intersect(r, edge[i], 0, UVT_REAL_MAX, nullptr);
            pl += !embree_hit(es.scene, edge[i], &t);
            prl += !embree_hit(er.scene, edge[i], &t);
        }
    }
    for (int tc = 0; tc < 2; tc++) {
        int threads = tc ? cores : 1;
        if (tc && cores == 1) continue;
        bench_progress("embree vs uvtrace: %s, %d thread(s)", name, threads);
        // uvt_renderer_closest returns what rtcIntersect1 does (t, the
        // barycentrics, the primitive); the row "with record" below times
        // uvt_renderer_intersect, which also makes the whole record.
        bench_stats u = rate(
            [&] {
                parallel(n, threads, [&](size_t b, size_t e) {
                    double acc = 0;
                    uvt_closest h;
                    for (size_t i = b; i < e; i++)
                        if (uvt_renderer_closest(r, rays[i], 0, UVT_REAL_MAX, &h)) acc += (double)h.t;
                    bench_sink += acc;
                });
            },
            (double)n);
        bench_stats ur = rate(
            [&] {
                parallel(n, threads, [&](size_t b, size_t e) {
                    double acc = 0;
                    uvt_intersection h;
                    for (size_t i = b; i < e; i++)
                        if (uvt_renderer_intersect(r, rays[i], 0, UVT_REAL_MAX, &h)) acc += (double)h.hit.t;
                    bench_sink += acc;
                });
            },
            (double)n);
        bench_stats p = rate(
            [&] {
                parallel(n, threads, [&](size_t b, size_t e) {
                    double acc = 0;
                    float t;
                    for (size_t i = b; i < e; i++)
                        if (embree_hit(es.scene, rays[i], &t)) acc += (double)t;
                    bench_sink += acc;
                });
            },
            (double)n);
        row("embree", name, prims, threads, u, p, n, ul, pl, prl, disagree, st.build_seconds, es.build, -1);
        std::string rec = std::string(name) + ": primary with record";
        row("embree", rec.c_str(), prims, threads, ur, p, n, -1, -1, -1, disagree, st.build_seconds, es.build, -1);
    }
    embree_more(es.scene, es.build, r, scene.meshes[0], name, rays, st.build_seconds);
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
    rtcReleaseScene(es.scene);
    if (er.scene) rtcReleaseScene(er.scene);
}

static void bench_embree(const char *spot, FILE *ver)
{
    RTCDevice dev = rtcNewDevice(nullptr);
    if (!dev) {
        printf("embree: rtcNewDevice failed; skipped\n");
        fprintf(ver, "embree,unavailable (rtcNewDevice failed)\n");
        return;
    }
    long v = (long)rtcGetDeviceProperty(dev, RTC_DEVICE_PROPERTY_VERSION);
    fprintf(ver, "embree,%ld.%ld.%ld\n", v / 10000, (v / 100) % 100, v % 100);
    int res = bench_quick ? 128 : 384;
    for (int q = 0; q < 2; q++) {
        uvt_mesh m;
        std::string path = std::string(spot) + (q ? "/spot_quadrangulated.obj" : "/spot_triangulated.obj");
        if (uvt_mesh_load_obj(path.c_str(), &m, nullptr) == UVT_OK)
            embree_mesh(dev, q ? "spot (quads)" : "spot (triangles)", m, q, false, res);
        else
            printf("embree: Spot not found at %s; skipped\n", path.c_str());
    }
    static const size_t sizes[3] = { 10000, 100000, 1000000 };
    for (int k = 0; k < 3; k++)
        for (int q = 0; q < 2; q++) {
            if (bench_quick && k == 2) continue;
            uvt_mesh m;
            char name[64];
            if (bench_mesh_generate(sizes[k], q, &m)) continue;
            snprintf(name, sizeof name, "generated 1e%d (%s)", k + 4, q ? "quads" : "triangles");
            embree_mesh(dev, name, m, q, true, res);
        }
    rtcReleaseDevice(dev);
}
#endif

/* ---- OpenImageIO TextureSystem ------------------------------------------ */
#ifdef BENCH_HAVE_OIIO
using namespace OIIO;

static void bench_oiio(FILE *ver)
{
    fprintf(ver, "openimageio,%s\n", OIIO_VERSION_STRING);
    const int W = 1024, H = 1024;
    uvt_image img;
    if (uvt_image_new(&img, W, H, 3)) return;
    // A smooth random texture: the sum of a few random sinusoids plus noise.
    bench_rng g;
    g.s = 0x0110;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int c = 0; c < 3; c++)
                img.data[(size_t(y) * W + x) * 3 + c] =
                    (float)(0.5 + 0.25 * std::sin(0.05 * x + c) * std::cos(0.031 * y) + 0.2 * bench_rng_unit(&g));
    std::string path = outdir + "/peer_texture.exr";
    {
        auto out = ImageOutput::create(path);
        if (!out) {
            printf("openimageio: cannot write %s; skipped\n", path.c_str());
            uvt_image_free(&img);
            return;
        }
        ImageSpec spec(W, H, 3, TypeDesc::FLOAT);
        spec.tile_width = spec.tile_height = 64;
        out->open(path, spec);
        out->write_image(TypeDesc::FLOAT, img.data);
        out->close();
    }
    TextureSystem *ts = TextureSystem::create(false);
    ts->attribute("automip", 0);
    ustring name(path);
    TextureSystem::TextureHandle *th = ts->get_texture_handle(name);
    TextureOpt opt;
    opt.interpmode = TextureOpt::InterpBilinear;
    opt.mipmode = TextureOpt::MipModeNoMIP;
    opt.swrap = opt.twrap = TextureOpt::WrapPeriodic;
    size_t n = bench_quick ? 200000 : 2000000;
    std::vector<uvt_vec2> uv(n);
    g.s = 0x0111;
    for (size_t i = 0; i < n; i++)
        uv[i] = uvt_v2((uvt_real)bench_rng_unit(&g), (uvt_real)bench_rng_unit(&g));
    uvt_sampler smp;
    smp.filter = UVT_FILTER_BILINEAR;
    smp.wrap_u = smp.wrap_v = UVT_WRAP_REPEAT;
    // agreement
    double maxdiff = 0;
    {
        TextureSystem::Perthread *pt = ts->get_perthread_info();
        for (size_t i = 0; i < n; i++) {
            float res[3] = { 0, 0, 0 };
            uvt_color c = uvt_image_sample(&img, smp, uv[i]);
            ts->texture(th, pt, opt, (float)uv[i].x, 1.0f - (float)uv[i].y, 0, 0, 0, 0, 3, res);
            double d = std::fmax(std::fabs((double)c.r - res[0]),
                                 std::fmax(std::fabs((double)c.g - res[1]), std::fabs((double)c.b - res[2])));
            if (d > maxdiff) maxdiff = d;
        }
    }
    int cores = bench_cores();
    for (int tc = 0; tc < 2; tc++) {
        int threads = tc ? cores : 1;
        if (tc && cores == 1) continue;
        bench_progress("OIIO TextureSystem vs uvtrace bilinear, %d thread(s)", threads);
        bench_stats u = rate(
            [&] {
                parallel(n, threads, [&](size_t b, size_t e) {
                    double acc = 0;
                    for (size_t i = b; i < e; i++) acc += (double)uvt_image_sample(&img, smp, uv[i]).g;
                    bench_sink += acc;
                });
            },
            (double)n);
        bench_stats p = rate(
            [&] {
                parallel(n, threads, [&](size_t b, size_t e) {
                    TextureSystem::Perthread *pt = ts->get_perthread_info();
                    double acc = 0;
                    float res[3];
                    for (size_t i = b; i < e; i++) {
                        ts->texture(th, pt, opt, (float)uv[i].x, 1.0f - (float)uv[i].y, 0, 0, 0, 0, 3, res);
                        acc += (double)res[1];
                    }
                    bench_sink += acc;
                });
            },
            (double)n);
        row("oiio", "bilinear lookups 1024^2 RGB", 1, threads, u, p, n, -1, -1, -1, 0, 0, 0, maxdiff);
    }
    TextureSystem::destroy(ts);
    uvt_image_free(&img);
}
#endif

int main(int argc, char **argv)
{
    const char *spot = "textures/spot";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) bench_quick = 1;
        else if (!strcmp(argv[i], "--dir") && i + 1 < argc) outdir = argv[++i];
        else if (!strcmp(argv[i], "--spot") && i + 1 < argc) spot = argv[++i];
    }
    std::string p = outdir + "/peers_" + UVT_REAL_NAME + ".csv";
    csv = fopen(p.c_str(), "w");
    std::string vp = outdir + "/peers_versions.txt";
    FILE *ver = fopen(vp.c_str(), "w");
    if (!csv || !ver) {
        perror(p.c_str());
        return 1;
    }
    fprintf(csv, "precision,peer,test,primitives,threads,uvt_median,uvt_min,uvt_max,peer_median,peer_min,peer_max,"
                 "ratio,n,uvt_leaks,peer_leaks,peer_robust_leaks,hit_disagreements,uvt_build_s,peer_build_s,"
                 "max_diff\n");
    printf("\nPeers, uvt_real = %s: millions per second (median [min max] of %d), ratio = uvtrace / peer\n",
           UVT_REAL_NAME, bench_reps());
    printf("uvtrace BVH: %s, box and triangle-packet tests %s\n",
           strcmp(uvt_bvh_simd(), "avx2") == 0 ? "8-wide" : "4-wide", uvt_bvh_simd());
    fprintf(ver, "uvtrace_bvh_simd,%s\n", uvt_bvh_simd());
#ifdef BENCH_HAVE_EMBREE
    bench_embree(spot, ver);
#else
    (void)spot;
    printf("embree: MISSING (Embree 3 was not found when bench_peers was built; `make deps` installs "
           "libembree-dev)\n");
    fprintf(ver, "embree,missing\n");
#endif
#ifdef BENCH_HAVE_OIIO
    bench_oiio(ver);
#else
    printf("openimageio: MISSING (OpenImageIO was not found by pkg-config; `make deps` installs "
           "libopenimageio-dev)\n");
    fprintf(ver, "openimageio,missing\n");
#endif
    fclose(ver);
    fclose(csv);
    return 0;
}
