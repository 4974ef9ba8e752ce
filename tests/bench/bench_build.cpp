// tests/bench/bench_build.cpp - BVH build time beside Embree 3 on the same
// meshes, with 1 and 2 threads (issue 15), and the SAH cost of the tree.
//
// For each mesh (Spot's triangles and quads, the generated meshes of 10^4,
// 10^5 and 10^6 triangles of tests/bench/common.c), the median of REPS runs:
//   binary T    the binary SAH tree alone (lib/bvh_build.c) with T threads;
//   renderer    uvt_renderer_new's BVH build (uvt_bvh_stats.build_seconds:
//               the binary tree with one thread per core, then the collapse
//               and the face copy of lib/bvh.c);
//   embree T    rtcNewScene .. rtcCommitScene with a device of T threads,
//               on shared buffers of float corners and indices made before
//               (bench_peers.cpp also times the copy into Embree's buffers:
//               a few ms at 10^6 faces).
// uvtrace / embree 1 thr: (renderer - binary 2 + binary 1) / embree 1 (the
// renderer's build with a one-thread binary tree); 2 thr: renderer / embree
// 2. CPU s: process CPU time of one build with one thread (binary tree,
// Embree), less disturbed than wall time by other processes' load; CPU s
// renderer: all the threads of uvt_renderer_new's build (the work it does).
// "same" says whether the binary trees of every thread count are the same
// bytes (nodes and prims). SAH cost: the tree's expected cost per ray by
// the build's own model, in units of a triangle test:
//   sum over inner nodes of UVT__BVH_TRAVERSE_COST A(node) / A(root)
//   + sum over leaves of A(leaf) / A(root) * (its faces' test costs).
//
// Usage: bench_build [--spot DIR] [--reps N] [--only NAME] [--threads T]
//                    [--once]    (one binary build of --only with --threads,
//                                 nothing else: for callgrind)
// Built with -DBENCH_OLD_BUILD against a library whose bvh_build.c has no
// uvt__bvh_build_binary_threads (the builder before issue 15), the binary
// tree is built by uvt__bvh_build_binary with whatever threads it uses.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "common.h"
#include "uvtrace/obj.h"

extern "C" {
#include "../../lib/bvh.h"
}

#ifdef BENCH_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

static int reps = 5;

static uvt_status build_binary(const uvt_scene *s, const size_t *fg, size_t n, int threads, uvt__bvh_binary *out)
{
#ifdef BENCH_OLD_BUILD
    (void)threads;
    return uvt__bvh_build_binary(s, fg, n, out);
#else
    return uvt__bvh_build_binary_threads(s, fg, n, threads, out);
#endif
}

static double half_area(const float *b)
{
    double dx = (double)b[3] - b[0], dy = (double)b[4] - b[1], dz = (double)b[5] - b[2];
    if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0)) return 0;
    return dx * dy + dy * dz + dz * dx;
}

static double sah_cost(const uvt__bvh_binary &b, const uvt_scene &s)
{
    double root = half_area(b.nodes[0].box), sum = 0;
    if (!(root > 0)) return 0;
    for (size_t i = 0; i < b.n_nodes; i++) {
        const uvt__bvh_node &nd = b.nodes[i];
        double a = half_area(nd.box) / root;
        if (nd.count == 0) {
            sum += UVT__BVH_TRAVERSE_COST * a;
        } else {
            double w = 0;
            for (uint32_t k = 0; k < nd.count; k++) {
                const uvt__bvh_prim &p = b.prims[nd.offset + k];
                w += s.meshes[p.mesh].faces[p.face].n == 4 ? UVT__BVH_QUAD_COST : 1;
            }
            sum += a * w;
        }
    }
    return sum;
}

static bool same_tree(const uvt__bvh_binary &a, const uvt__bvh_binary &b, size_t n)
{
    return a.n_nodes == b.n_nodes && a.n_leaves == b.n_leaves && a.max_depth == b.max_depth &&
           !memcmp(a.nodes, b.nodes, a.n_nodes * sizeof *a.nodes) && !memcmp(a.prims, b.prims, n * sizeof *a.prims);
}

#ifdef BENCH_HAVE_EMBREE
// The mesh as Embree reads it: float corners, and 3 or 4 indices per face
// (a triangle of a quad mesh repeats its last corner, Embree's convention).
struct embree_input {
    std::vector<float> v;
    std::vector<unsigned> ix;
    bool quads = false;
};

static embree_input embree_input_of(const uvt_mesh &m, bool quads)
{
    embree_input in;
    in.quads = quads;
    for (size_t i = 0; i < m.n_positions; i++)
        for (double c : { (double)m.positions[i].x, (double)m.positions[i].y, (double)m.positions[i].z })
            in.v.push_back((float)c);
    in.v.push_back(0); // Embree reads 16 bytes at the last vertex
    size_t nc = quads ? 4 : 3;
    for (size_t i = 0; i < m.n_faces; i++)
        for (size_t c = 0; c < nc; c++) in.ix.push_back((unsigned)m.faces[i].v[c < (size_t)m.faces[i].n ? c : 2]);
    return in;
}

// Seconds from rtcNewScene to rtcCommitScene over the shared buffers: the
// BVH build, without converting the mesh (done once, before).
static double embree_build_s(RTCDevice dev, const embree_input &in)
{
    size_t nc = in.quads ? 4 : 3;
    double t0 = bench_now();
    RTCScene sc = rtcNewScene(dev);
    RTCGeometry g = rtcNewGeometry(dev, in.quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, in.v.data(), 0, 3 * sizeof(float),
                               (in.v.size() - 1) / 3);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, in.quads ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3,
                               in.ix.data(), 0, nc * sizeof(unsigned), in.ix.size() / nc);
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(sc);
    double t = bench_now() - t0;
    rtcReleaseScene(sc);
    return t;
}
#endif

static double cpu_now()
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// The median wall time of reps runs of f (which returns its own wall time);
// *cpu: the median CPU time of the process (all its threads) over a run.
template <class F> static double median_of(F &&f, double *cpu = nullptr)
{
    std::vector<double> v((size_t)reps), c((size_t)reps);
    for (int i = 0; i < reps; i++) {
        double c0 = cpu_now();
        v[(size_t)i] = f();
        c[(size_t)i] = cpu_now() - c0;
    }
    if (cpu) *cpu = bench_stats_of(c.data(), reps).median;
    return bench_stats_of(v.data(), reps).median;
}

static void run_mesh(const char *name, uvt_mesh mesh, bool quads, bool once, int once_threads)
{
    uvt_scene scene;
    if (bench_scene_of_mesh(mesh, &scene)) {
        printf("%s: no scene\n", name);
        return;
    }
    size_t n = scene.meshes[0].n_faces, fg = 0;
    if (once) {
        uvt__bvh_binary b;
        if (build_binary(&scene, &fg, n, once_threads, &b) == UVT_OK)
            printf("%s: %zu faces, %zu nodes, SAH cost %.4f\n", name, n, b.n_nodes, sah_cost(b, scene));
        uvt__bvh_binary_free(&b);
        uvt_scene_free(&scene);
        return;
    }
    double tb[2], cb[2], ce1 = -1, cr = -1;
    uvt__bvh_binary ref;
    bool same = true;
    if (build_binary(&scene, &fg, n, 1, &ref) != UVT_OK) {
        printf("%s: build failed\n", name);
        uvt_scene_free(&scene);
        return;
    }
    for (int t = 1; t <= 2; t++) {
        tb[t - 1] = median_of([&] {
            uvt__bvh_binary b;
            double t0 = bench_now();
            uvt_status st = build_binary(&scene, &fg, n, t, &b);
            double dt = bench_now() - t0;
            if (st != UVT_OK || !same_tree(ref, b, n)) same = false;
            uvt__bvh_binary_free(&b);
            return dt;
        }, &cb[t - 1]);
    }
    for (int t = 3; t <= 8; t += 5) {
        uvt__bvh_binary b;
        if (build_binary(&scene, &fg, n, t, &b) != UVT_OK || !same_tree(ref, b, n)) same = false;
        uvt__bvh_binary_free(&b);
    }
    double tr = median_of([&] {
        uvt_renderer *r = nullptr;
        uvt_bvh_stats st;
        if (uvt_renderer_new(&scene, &r) != UVT_OK) return -1.0;
        uvt_renderer_stats(r, &st);
        uvt_renderer_free(r);
        return st.build_seconds;
    }, &cr);
    double te[2] = { -1, -1 };
#ifdef BENCH_HAVE_EMBREE
    embree_input in = embree_input_of(scene.meshes[0], quads);
    for (int t = 1; t <= 2; t++) {
        RTCDevice dev = rtcNewDevice(t == 1 ? "threads=1" : "threads=2");
        if (!dev) continue;
        embree_build_s(dev, in); // warm the thread pool
        double ce;
        te[t - 1] = median_of([&] { return embree_build_s(dev, in); }, &ce);
        if (t == 1) ce1 = ce;
        rtcReleaseDevice(dev);
    }
#endif
    printf("| %s | %s | %zu | %.4g | %.4g | %.4g | %.4g | %.4g | %.2f | %.2f | %.4g / %.4g = %.2f | %.4g / %.4g = %.2f | "
           "%.4f | %zu | %s |\n",
           UVT_REAL_NAME, name, n, tb[0], tb[1], tr, te[0], te[1], te[0] > 0 ? (tr - tb[1] + tb[0]) / te[0] : -1,
           te[1] > 0 ? tr / te[1] : -1, cb[0], ce1, ce1 > 0 ? cb[0] / ce1 : -1, cr, ce1, ce1 > 0 ? cr / ce1 : -1,
           sah_cost(ref, scene), ref.n_nodes, same ? "yes" : "NO");
    fflush(stdout);
    uvt__bvh_binary_free(&ref);
    uvt_scene_free(&scene);
}

int main(int argc, char **argv)
{
    const char *spot = "textures/spot", *only = nullptr;
    bool once = false;
    int threads = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--spot") && i + 1 < argc) spot = argv[++i];
        else if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--once")) once = true;
        else {
            fprintf(stderr, "usage: bench_build [--spot DIR] [--reps N] [--only NAME] [--threads T] [--once]\n");
            return 2;
        }
    }
    if (reps < 1) reps = 1;
    if (!once) {
        printf("BVH build, median of %d; load %s", reps, "");
        {
            FILE *f = fopen("/proc/loadavg", "r");
            char buf[64] = "";
            if (f && fgets(buf, sizeof buf, f)) printf("%s", buf);
            else printf("?\n");
            if (f) fclose(f);
        }
        printf("| precision | mesh | faces | binary 1 thr s | binary 2 thr s | renderer s | embree 1 thr s | embree 2 thr "
               "s | uvtrace / embree 1 thr | uvtrace / embree 2 thr | CPU s binary / embree, 1 thr | CPU s renderer / "
               "embree 1 thr | SAH cost | binary nodes | same for 1, 2, 3, 8 threads |\n"
               "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|\n");
    }
    for (int q = 0; q < 2; q++) {
        const char *name = q ? "spot-quads" : "spot-tris";
        if (only && strcmp(only, name)) continue;
        uvt_mesh m;
        std::string path = std::string(spot) + (q ? "/spot_quadrangulated.obj" : "/spot_triangulated.obj");
        if (uvt_mesh_load_obj(path.c_str(), &m, nullptr) == UVT_OK) run_mesh(name, m, q, once, threads);
        else printf("Spot not found at %s; skipped\n", path.c_str());
    }
    static const size_t sizes[3] = { 10000, 100000, 1000000 };
    static const char *names[3] = { "1e4", "1e5", "1e6" };
    for (int k = 0; k < 3; k++) {
        if (only && strcmp(only, names[k])) continue;
        uvt_mesh m;
        if (bench_mesh_generate(sizes[k], 0, &m) == UVT_OK) run_mesh(names[k], m, false, once, threads);
    }
    return 0;
}
