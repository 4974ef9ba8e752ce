/* bvh.h - the bounding volume hierarchy over a scene's triangles and quads
 * (internal, not installed; used by render.c).
 *
 * Build: binned surface area heuristic (Wald, "On fast Construction of
 * SAH-based Bounding Volume Hierarchies", IEEE RT 2007): 16 bins over the
 * centroid bounds per axis, cost 1 per traversal step and 1 per primitive
 * test, leaves of at most UVT__BVH_MAX_LEAF primitives, an object-median split
 * where the SAH cannot separate the centroids. Nodes are flattened depth
 * first: an inner node's first child follows it, its second child is at
 * `offset`.
 *
 * Traversal: iterative with a fixed stack, nearer child first, the
 * watertight test's per-ray constants computed once per ray (watertight.h), a
 * conservative slab test (see bvh.c) so a box is never missed, and the
 * deterministic tie rule of render.h (smaller t, then smaller global index),
 * so the result equals brute force bit for bit.
 */
#ifndef UVT_BVH_H
#define UVT_BVH_H

#include <stdint.h>

#include "uvtrace/render.h"

/* The box-test path, chosen at build time: SSE2 (part of every x86-64, so
 * no -march flag) unless UVT_SIMD_PORTABLE is defined (`make
 * SIMD=portable`) or the target has no SSE2; then plain C99. Both decide
 * every box identically (bvh.c, box4), so they give the same hits. */
#if !defined(UVT_SIMD_PORTABLE) && (defined(__SSE2__) || defined(_M_X64))
#define UVT__BVH_SSE 1
#include <emmintrin.h>
#include <xmmintrin.h>
#else
#define UVT__BVH_SSE 0
#endif

#define UVT__BVH_BINS 16
#ifndef UVT__BVH_MAX_LEAF
#define UVT__BVH_MAX_LEAF 8
#endif
/* The SAH's cost of a traversal step, relative to a face test. Measured
 * with the 4-wide tree (callgrind, tests/bench/ray_batch.c, Spot, float
 * build): cost 1 with leaves of at most 4 needs the fewest instructions per
 * ray (15.2 M for the batch) but 74 bytes per face; cost 2 with leaves of at
 * most 8 needs 7% more and 62-64 bytes; cost 3, 19% more and 56 bytes. The
 * middle one keeps the memory target of 64 bytes per face (float). Both can
 * be overridden with -D for such experiments. */
#ifndef UVT__BVH_TRAVERSE_COST
#define UVT__BVH_TRAVERSE_COST 2
#endif
#define UVT__BVH_SAH_DEPTH 56 /* deeper than this, split at the object median */
#define UVT__BVH_STACK 96     /* >= UVT__BVH_SAH_DEPTH + 32 + 1 */
/* A wide node's path from the root is no longer than the binary tree's
 * (each wide level consumes at least one binary level), and each level
 * leaves at most 3 siblings on the stack. */
#define UVT__BVH4_STACK (3 * UVT__BVH_STACK + 1)

/* 32 bytes. The box is float in both precisions, rounded outward from the
 * primitives' uvt_real bounds: box[0..2] the low corner, box[3..5] the high
 * one (one array, so the traversal can pick the near planes by offset). count = 0:
 * inner node, second child at offset; count > 0: leaf of
 * prims[offset .. offset + count - 1]. */
typedef struct uvt__bvh_node {
    float box[6];
    uint32_t offset;
    uint32_t count;
} uvt__bvh_node;

/* The wide node the traversal reads: 112 bytes in both precisions.
 * b[k][j], k = 0, 1, 2: the low x, y, z plane of child j; k = 3, 4, 5: its
 * high x, y, z plane; floats rounded outward as in uvt__bvh_node. One row
 * holds one plane of all four children, so an SSE register loads it whole.
 * child[j] is the child's word:
 *   bit 31 clear: an inner child, the index of its node in nodes[];
 *   bit 31 set:   a leaf of faces[first .. first + count - 1], with
 *                 first = bits 0..26 and count - 1 = bits 27..30;
 * an unused slot has the box low = +inf, high = -inf, which no ray enters,
 * and the word UVT__BVH4_EMPTY (never read). */
typedef struct uvt__bvh4_node {
    float b[6][4];
    uint32_t child[4];
} uvt__bvh4_node;

#define UVT__BVH4_LEAF 0x80000000u
#define UVT__BVH4_EMPTY 0xFFFFFFFFu
#define UVT__BVH4_COUNT_SHIFT 27
#define UVT__BVH4_COUNT_MASK 15u
#define UVT__BVH4_FIRST_MASK 0x07FFFFFFu
#define UVT__BVH4_MAX_PRIMS ((size_t)1 << 27) /* faces addressable by a leaf word */

/* One BVH primitive: face `face` of mesh `mesh`, global number `global`
 * (spheres first, see render.h). */
typedef struct uvt__bvh_prim {
    uint32_t mesh, face, global;
} uvt__bvh_prim;

typedef struct uvt__bvh {
    uvt__bvh4_node *nodes; /* nodes[0] is the root */
    size_t n_nodes, n_leaves;
    /* The faces in leaf order (face i = the i-th of the leaves, left to
     * right): their corners copied to verts[off[i] .. off[i + 1] - 1] (see
     * above), their global numbers in global[i]. */
    uint32_t *off;   /* n_prims + 1 entries */
    uint32_t *global;
    uvt_real *verts;
    size_t *first_global; /* the renderer's, copied: mesh and face of a global number */
    size_t n_meshes;
    size_t n_prims;
    int max_depth;    /* of the wide tree, root = 0 */
    int binary_depth; /* of the binary tree it was collapsed from */
    size_t bytes;     /* nodes, prims and faces */
    uvt_real scale; /* max |coordinate| of every vertex (0 for no faces) */
} uvt__bvh;

/* Builds over every face of scene->meshes (indices already validated).
 * global number of face f of mesh m = first_global[m] + f. On failure *bvh
 * is zeroed. */
uvt_status uvt__bvh_build(uvt__bvh *bvh, const uvt_scene *scene, const size_t *first_global);

void uvt__bvh_free(uvt__bvh *bvh);

/* Closest face hit with tmin < t < tmax; on a hit writes *hit, *prim and
 * returns true. `best_t` / `best_global` carry an already-found hit (e.g. a
 * sphere) that a face must beat under the tie rule; pass tmax and
 * UINT32_MAX for none. */
bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_prim *prim);

/* Any face hit with tmin < t < tmax. */
bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax);

/* "sse2" or "portable": the path the box tests take (see above). Declared
 * in render.h. */

/* The hit test of one face (n = 3: uvt_triangle_hit, n = 4: uvt_quad_hit). */
bool uvt__face_hit(const uvt_mesh *mesh, const uvt_face *face, uvt_ray ray, uvt_real tmin,
                   uvt_real tmax, uvt_hit *hit);

#endif
