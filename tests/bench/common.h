/* tests/bench/common.h - shared pieces of the uvtrace benchmarks (make bench):
 * a monotonic clock, a fixed-seed PRNG, repetition statistics, CSV output,
 * and the generated meshes and rays that uvtrace and the peers (Embree)
 * both trace, so every system sees exactly the same inputs.
 *
 * Timing rules (issue 5): CLOCK_MONOTONIC, one warm-up repetition, then at
 * least five timed repetitions; we report the median and the spread
 * (min and max). Results are folded into bench_sink, a volatile, so the
 * compiler cannot drop the work being timed.
 */
#ifndef UVT_BENCH_COMMON_H
#define UVT_BENCH_COMMON_H

#include <stdint.h>
#include <stdio.h>

#include "uvtrace.h"
#include "uvtrace/render.h"

#ifdef __cplusplus
extern "C" {
#endif

extern volatile double bench_sink;

double bench_now(void); /* seconds, CLOCK_MONOTONIC */

/* splitmix64 (Steele, Lea, Flood 2014): a fixed seed gives the same inputs
 * on every run and in every program. */
typedef struct bench_rng { uint64_t s; } bench_rng;
uint64_t bench_rng_next(bench_rng *r);
double bench_rng_unit(bench_rng *r);                     /* [0, 1) */
double bench_rng_range(bench_rng *r, double lo, double hi);
uvt_vec3 bench_rng_dir(bench_rng *r);                    /* uniform unit vector */

/* Statistics of repeated timings: median, min, max of n values (sorted in
 * place). */
typedef struct bench_stats { double median, min, max; int n; } bench_stats;
bench_stats bench_stats_of(double *v, int n);

/* p-quantile (0..1) of n values (sorted in place), nearest rank. */
double bench_quantile(double *v, size_t n, double p);

/* Number of repetitions: 5 in quick mode, 7 otherwise. */
extern int bench_quick;
int bench_reps(void);

/* The threads the machine has online. */
int bench_cores(void);

/* Progress on stderr: "[prim double] sphere robust ... ". */
void bench_progress(const char *fmt, ...);

/* A generated closed mesh: a sphere-like surface of revolution with a
 * bumpy radius, n_lat x n_lon vertex grid with poles, faces sharing their
 * vertices exactly (watertight as an input), coordinates representable in
 * float so that the float and double builds and Embree see the same
 * geometry. quads = 1 gives quads (non-planar bilinear patches) with
 * triangle fans at the poles; quads = 0 splits every quad into two
 * triangles. The number of faces is close to `target`. Free with
 * uvt_mesh_free. */
uvt_status bench_mesh_generate(size_t target, int quads, uvt_mesh *mesh);

/* Bounding sphere of the mesh's positions (centre and radius). */
void bench_mesh_bounds(const uvt_mesh *m, uvt_vec3 *centre, uvt_real *radius);

/* n primary rays of a camera looking at the mesh's bounding sphere from
 * 2.5 radii away, on a width x height grid (n = width * height). */
void bench_primary_rays(const uvt_mesh *m, int width, int height, uvt_ray *rays);

/* n rays from outside the mesh aimed at points on shared edges (within one
 * ulp of uvt_real; every third one at a vertex), each coming from the
 * direction of a point within 0.2 radii of the centre. For a closed mesh
 * that is star-shaped about every such point (the generated meshes) each
 * ray crosses the surface at its edge point, so a miss is a leak. */
void bench_edge_rays(const uvt_mesh *m, size_t n, uint64_t seed, uvt_ray *rays);

/* n incoherent rays: each starts at a random point of a random face (the
 * barycentric mean of its corners with random weights) and goes in a
 * uniformly random unit direction. Trace them with tmin = 1e-4 radii (the
 * bounding sphere's, bench_mesh_bounds) so the start face is not hit at
 * t = 0. Primary rays alone flatter every BVH; these do not. */
void bench_surface_rays(const uvt_mesh *m, size_t n, uint64_t seed, uvt_ray *rays);

/* A scene with one mesh (ownership passes) and the default material. */
uvt_status bench_scene_of_mesh(uvt_mesh mesh, uvt_scene *scene);

#ifdef __cplusplus
}
#endif

#endif
