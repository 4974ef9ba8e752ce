/* bvh_dispatch.c - which copy of the BVH queries a renderer runs (bvh.h:
 * the SIMD paths).
 *
 * bvh_traverse.c is compiled once for the build's baseline (SSE2 on
 * x86-64, or plain C99) and, where the Makefile defines UVT_BVH_AVX2, a
 * second time with -mavx2 (bvh_traverse_avx2.c). Only those two objects
 * hold AVX instructions, and they run only when this file has seen that
 * the CPU has AVX2 and that the OS saves the YMM registers on a context
 * switch: GCC's and clang's __builtin_cpu_supports("avx2") checks both
 * (the CPUID bit, and XCR0's SSE and AVX state bits through XGETBV), from
 * data that libgcc / compiler-rt fill in by a constructor before main.
 *
 * When. The path is chosen when a renderer's BVH is built (uvt__bvh_build
 * stores it in uvt__bvh.simd) and is then fixed for that renderer: every
 * query of every thread reads one int written before any of them could
 * start, so there is no global state, no lock and no once-flag to race
 * on, and two renderers may even take different paths (the tests build
 * one per path). The cost per query is one well-predicted branch before a
 * tail call.
 *
 * Forcing. The environment variable UVT_SIMD, read at each renderer
 * build: unset, empty or "avx2" takes the best path the machine runs;
 * any other value ("sse2", "portable") the build's baseline. So
 * `UVT_SIMD=sse2 uvtrace info` names the other path, `make check-simd`
 * runs the tests under each, and tests/test_bvh.c sets it (setenv) between
 * its rounds. The library never writes the environment, so its getenv
 * calls race with nothing of its own.
 *
 * What it buys (callgrind, instructions per query inside
 * uvt_renderer_intersect / uvt_renderer_occluded, tests/bench/ray_batch.c
 * textures/spot tri 64, 4096 rays per batch; sse2 -> avx2):
 *     double: primary 1055 -> 877, shadow rays alone 917 -> 704,
 *             incoherent 2632 -> 1888 (one vsubpd / vmulpd per packet
 *             row where SSE2 needs two, and no register copies);
 *     float:  primary 772 -> 732, shadow alone 601 -> 554, incoherent
 *             1838 -> 1703 (the same 128-bit operations, VEX-encoded).
 * Spot's quads gain 7-10 % (float primary 908 -> 846, double 1059 ->
 * 983): the patch test (bilinear.h) is inlined into each copy.
 * Counted instructions, not time. Where the floating-point units are 256
 * bits wide (Intel since Haswell, AMD since Zen 2) a 256-bit vsubpd or
 * vmulpd issues like a 128-bit one, so fewer instructions should mean
 * less time (AMD's Zen 1 splits it in two); the benchmarks, not this
 * comment, have to show it. The dispatch itself adds 3 instructions per
 * query.
 *
 * Those figures are the 4-wide tree VEX-encoded. The path now also picks
 * the tree (bvh.c): the avx2 path's renderer gets 8-wide nodes (bvh8.c,
 * tested eight boxes to a __m256 in bvh_traverse_avx2.c), the others the
 * 4-wide tree. Same rays, avx2 4-wide -> 8-wide: double primary 876 ->
 * 862, shadow alone 704 -> 661, incoherent 1888 -> 1743; float 731 ->
 * 718, 554 -> 519, 1703 -> 1580; the generated 1e5-triangle mesh, double
 * 1630 -> 1503, 1557 -> 1339, 2542 -> 2264 (issue 15). */
#include <stdlib.h>
#include <string.h>

#include "bvh.h"

/* The same condition as bvh_traverse_avx2.c's, plus a compiler with
 * __builtin_cpu_supports. */
#if defined(UVT_BVH_AVX2) && !defined(UVT_SIMD_PORTABLE) && (defined(__GNUC__) || defined(__clang__)) && \
    (defined(__x86_64__) || defined(__i386__))
#define UVT__DISPATCH_AVX2 1
#else
#define UVT__DISPATCH_AVX2 0
#endif

/* The baseline's copy: _sse2, or _portable where bvh.h chose plain C. */
#if UVT__BVH_SSE
#define UVT__BASE(f) f##_sse2
#define UVT__BASE_NAME "sse2"
#else
#define UVT__BASE(f) f##_portable
#define UVT__BASE_NAME "portable"
#endif

int uvt__bvh_simd_choose(void)
{
#if UVT__DISPATCH_AVX2
    const char *env = getenv("UVT_SIMD");
    if (env && *env && strcmp(env, "avx2") != 0) return UVT__BVH_SIMD_BASE;
    if (__builtin_cpu_supports("avx2")) return UVT__BVH_SIMD_AVX2;
#endif
    return UVT__BVH_SIMD_BASE;
}

const char *uvt_bvh_simd(void)
{
    return uvt__bvh_simd_choose() == UVT__BVH_SIMD_AVX2 ? "avx2" : UVT__BASE_NAME;
}

bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_winner *win)
{
#if UVT__DISPATCH_AVX2
    if (bvh->simd == UVT__BVH_SIMD_AVX2)
        return uvt__bvh_intersect_avx2(bvh, scene, ray, tmin, tmax, best_t, best_global, hit, win);
#endif
    return UVT__BASE(uvt__bvh_intersect)(bvh, scene, ray, tmin, tmax, best_t, best_global, hit, win);
}

bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax)
{
#if UVT__DISPATCH_AVX2
    if (bvh->simd == UVT__BVH_SIMD_AVX2) return uvt__bvh_occluded_avx2(bvh, scene, ray, tmin, tmax);
#endif
    return UVT__BASE(uvt__bvh_occluded)(bvh, scene, ray, tmin, tmax);
}
