/* bvh_traverse_avx2.c - the BVH queries of bvh_traverse.c compiled a
 * second time, for CPUs with AVX2 (bvh.h: the SIMD paths).
 *
 * Not a copy: this file names the copy's two queries
 * uvt__bvh_intersect_avx2 / uvt__bvh_occluded_avx2 and includes
 * bvh_traverse.c. The Makefile builds this object alone with -mavx2 (and,
 * like every object, -ffp-contract=off and no -mfma), and defines
 * UVT_BVH_AVX2 for the whole library only on x86-64 compilers that take
 * the flag. The compiler then VEX-encodes the same SSE intrinsics (three
 * operands: `vsubps x, y, z` where SSE needs a copy and `subps`) and
 * bvh_simd.h takes a 256-bit register per packet row in the double build.
 * bvh_dispatch.c calls this copy only when the CPU and the OS support
 * AVX2. Elsewhere (SIMD=portable, other targets, the sanitizer builds of
 * tests/tsan.sh that do not pass the flag) the file is empty. */
#if defined(UVT_BVH_AVX2) && !defined(UVT_SIMD_PORTABLE)
#if !defined(__AVX2__)
#error "bvh_traverse_avx2.c must be compiled with -mavx2 where UVT_BVH_AVX2 is defined (see the Makefile)"
#endif
#define UVT__TRAVERSE_NAME(f) f##_avx2
#include "bvh_traverse.c"
#else
/* ISO C wants at least one declaration in a translation unit. */
typedef int uvt__bvh_traverse_avx2_empty;
#endif
