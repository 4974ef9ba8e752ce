/* bvh.h - the bounding volume hierarchy over a scene's triangles and quads
 * (internal, not installed; used by query.c and render.c).
 *
 * Build, in two steps.
 *  1. (bvh_build.c) A binary tree by the binned surface area heuristic (Wald, "On fast
 *     Construction of SAH-based Bounding Volume Hierarchies", IEEE RT
 *     2007): 16 bins over the centroid bounds per axis, cost
 *     UVT__BVH_TRAVERSE_COST per traversal step and 1 per face test, leaves
 *     of at most UVT__BVH_MAX_LEAF faces, an object-median split where the
 *     SAH cannot separate the centroids. Flattened depth first
 *     (uvt__bvh_node): an inner node's first child follows it, its second
 *     child is at `offset`. Used only during the build. All three axes
 *     are binned in one pass over 32-byte float items (fewer bins than 16
 *     for nodes of fewer faces), and subtrees of 4096 faces or more are
 *     built on threads of their own: the same bytes for any thread count
 *     (bvh_build.c explains both).
 *  2. Collapsed into 4-wide nodes (uvt__bvh4_node, bvh.c: collapse): a wide
 *     node takes a binary node's two children and opens the inner child of
 *     largest surface area until it has four. Leaves keep their faces. As
 *     the collapse meets each leaf, its faces' corners are copied: the
 *     triangles as packets of four (uvt__bvh_tri4, structure of arrays),
 *     the quads one by one (uvt__bvh_quad), so a leaf's faces are adjacent
 *     in memory and nearby leaves are near each other. On the AVX2 path
 *     (uvt__bvh.simd) the tree is collapsed into 8-wide nodes instead
 *     (uvt__bvh8_node, bvh8.c), with the same leaves and the same words.
 *
 * Traversal (bvh_traverse.c; the 8-wide one in bvh_traverse_avx2.c, the
 * same steps with eight boxes and UVT__BVH8_STACK entries): iterative with
 * a fixed stack (UVT__BVH4_STACK entries of 8
 * bytes), the four child boxes of a node tested at once in float in both
 * builds (SSE2, or the portable loop that decides the same; the double
 * build rounds the ray's origin to float up or down per plane so the test
 * stays conservative, bvh_traverse.c: box4), the entered children visited nearest
 * first, the others pushed with their entry distance and skipped on pop
 * when that is beyond the best hit (plus the slack and the margin of bvh_traverse.c); occlusion
 * queries push them unsorted and stop at the first hit. A leaf's triangle
 * packets are tested four triangles at a time with the operations of the
 * scalar watertight test (bvh_simd.h), its quads with the per-ray half of
 * uvt_quad_hit (bilinear.h; the per-quad half was done by the build). The
 * per-ray constants are computed once per ray, the slab test is
 * conservative so a box holding a winner is never missed, and the tie rule
 * of render.h (smaller t, then smaller global number) picks the winner, so
 * the result equals brute force bit for bit, whatever the visiting order.
 *
 * Worked example: one node, one traversal step, one leaf packet. A node
 * (112 bytes):
 *     bytes   0..15  b[0] low x of children 0..3    {0, 2, 0, +inf}
 *            16..31  b[1] low y                     {0, 0, 2, +inf}
 *            32..47  b[2] low z                     {0, 0, 0, +inf}
 *            48..63  b[3] high x                    {1, 3, 1, -inf}
 *            64..79  b[4] high y                    {1, 1, 3, -inf}
 *            80..95  b[5] high z                    {1, 1, 1, -inf}
 *            96..111 child[0..3]  {5, 0x88000028, 9, 0xFFFFFFFF}
 * i.e. child 0 is node 5 with box [0,1]x[0,1]x[0,1]; child 1 the leaf of
 * the triangle packets 40 and 41 (0x80000000 | (2 - 1) << 27 | 40) in
 * [2,3]x[0,1]x[0,1]; child 2 node 9 in [0,1]x[2,3]x[0,1]; slot 3 unused.
 * The ray o = (-1, 0.5, 0.5), d = (1, 0, 0) has 1/d = (1, +inf, +inf), so
 * the near planes are the low rows b[0..2] and the far ones b[3..5]. Per
 * lane:
 *     x: near (b[0] - -1) * 1 = {1, 3, 1, +inf}, far {2, 4, 2, -inf}
 *     y: near (b[1] - 0.5) * inf = {-inf, -inf, +inf, +inf},
 *        far (b[4] - 0.5) * inf = {+inf, +inf, +inf, -inf}
 *     z: near {-inf, -inf, -inf, +inf}, far {+inf, +inf, +inf, -inf}
 * With the ray's interval [0, inf) (widened by the slack) the entry is the
 * largest near value, {1, 3, +inf, +inf}, the exit the smallest far value,
 * {2, 4, 2, -inf}, and a child is entered when entry <= exit + E (E, a
 * per-ray margin of a few float ulps of the scene's size, bvh_traverse.c):
 * children 0 and 1 are entered (mask 0b0011), child 2 is
 * missed (y: the ray's 0.5 is below its slab [2, 3]), slot 3 never enters.
 * Nearest first: node 5 is visited next and the leaf is pushed with entry
 * distance 3. If node 5's faces give a hit at t = 1.5, the leaf is popped
 * and dropped (3 > 1.5 + slack + E) without testing a face.
 * (In the double build an origin x of 0.1 is used as 0.100000001490116
 * against the near planes and 0.0999999940395355 against the far ones: the
 * floats just above and below, as d_x > 0.)
 *
 * A leaf packet (uvt__bvh_tri4, float: 160 bytes; double: 304): row r =
 * 3 v + k at bytes 16 r .. 16 r + 15 (32 r in double) holds coordinate k
 * of corner v of lanes 0..3, then global[0..3] at bytes 144..159 (288..303).
 * Packet 41 above with the triangles 17, 18, 19 of the mesh holds lanes
 * {17, 18, 19, 17}: the fourth lane repeats lane 0. One packet test gives
 * a hit mask, say 0b1011 with t = {2.5, 2.75, -, 2.5} (lane 3 is lane 0
 * again); the lanes are taken in order under the tie rule: t = 2.5 for 17,
 * 2.75 does not beat it, lane 3's 2.5 with number 17 does not either.
 *
 * Memory (uvt_bvh_stats.bytes counts all of it): per wide node 112 bytes,
 * about one per 9 triangles with UVT__BVH_TRAVERSE_COST 3 (Spot: 644 nodes
 * for 5856 triangles, 12 bytes per face); per triangle packet 160 / 304
 * bytes, 40 / 76 per triangle when full (Spot's are 82 % full: 1796
 * packets); per quad 56 / 104 bytes and per leaf holding quads a 12-byte
 * record. Spot's triangles: 61.4 bytes per face in float, 105.6 in double;
 * the generated 1e5-triangle mesh 61.2 and 105.2; Spot's quads (tested as
 * bilinear patches, so the SAH keeps their leaves small): 122.9 and 170.9.
 *
 * The 8-wide node of the AVX2 path (uvt__bvh8_node, 224 bytes): the same
 * rows with eight lanes, one __m256 each, then the eight child words:
 *     bytes   0..31  b[0] low x of children 0..7
 *            32..63  b[1] low y      64..95  b[2] low z
 *            96..127 b[3] high x    128..159 b[4] high y   160..191 b[5] high z
 *           192..223 child[0..7]
 * The node of the example above as an 8-wide root holds the same three
 * children in lanes 0..2 and +inf / -inf / UVT__BVH4_EMPTY in lanes 3..7;
 * the test of each lane is box4's on that lane (bvh_traverse_avx2.c), so
 * it enters children 0 and 1 as before. Which binary nodes become 8-wide
 * nodes is chosen by dynamic programming (bvh8.c), not by the greedy rule
 * above, which left half the slots empty. Spot's triangles: 265 nodes
 * (644 4-wide), 6.1 children each, 59.2 bytes per face in float, 103.4 in
 * double; the generated 1e5-triangle mesh 4245 nodes (10922), 58.5 and
 * 102.5; Spot's quads 570 (1442), 111.4 and 159.4.
 */
#ifndef UVT_BVH_H
#define UVT_BVH_H

#include <stdint.h>

#include "bilinear.h" /* uvt__bvh_quad holds its per-quad half; the traversal calls the rest */
#include "uvtrace/render.h"
#include "watertight.h"

/* The path of the box and triangle-packet tests. At build time: SSE2
 * (part of every x86-64, so no -march flag; double packets take two
 * __m128d) unless UVT_SIMD_PORTABLE is defined (`make SIMD=portable`) or
 * the target has no SSE2; then plain C99. At run time, on x86-64 builds
 * where the compiler takes -mavx2 (the Makefile then defines
 * UVT_BVH_AVX2): bvh_traverse.c's helpers compiled a second time with
 * -mavx2 (bvh_traverse_avx2.c), VEX-encoded, with one __m256d per packet
 * row in double (bvh_simd.h) and its own queries on 8-wide nodes (eight
 * boxes to a __m256, uvt__bvh8_node), taken when the CPU and the OS
 * support AVX2 (bvh_dispatch.c). All three decide every box identically
 * (bvh_traverse.c, box4) and compute the same bits in every packet lane
 * (bvh_simd.h), so they give the same hits; `make check-simd` compares
 * them. */
#if !defined(UVT_SIMD_PORTABLE) && (defined(__SSE2__) || defined(_M_X64))
#define UVT__BVH_SSE 1
#include <emmintrin.h>
#include <xmmintrin.h>
#if defined(__AVX__)
#include <immintrin.h>
#endif
#else
#define UVT__BVH_SSE 0
#endif

/* The run-time choice, made when a renderer is built (uvt__bvh.simd):
 * 0 the build's baseline (sse2, or portable), 1 the AVX2 copy. */
enum { UVT__BVH_SIMD_BASE = 0, UVT__BVH_SIMD_AVX2 = 1 };

#define UVT__BVH_BINS 16
#ifndef UVT__BVH_MAX_LEAF
#define UVT__BVH_MAX_LEAF 8
#endif
/* The SAH's cost of a traversal step, relative to a triangle test.
 * Measured with the 4-wide tree and leaf packets of four triangles
 * (callgrind, tests/bench/ray_batch.c, Spot, float build, 12288 rays):
 * cost 2.25 needs 15.7 M instructions and 66.7 bytes per face (the
 * packets of small leaves are partly empty), 3 16.0 M and 61.4 bytes,
 * 4 16.4 M and 57.9 bytes. 3 keeps the float build under 64 bytes per
 * triangle. The constants can be overridden with -D for such
 * experiments. */
#ifndef UVT__BVH_TRAVERSE_COST
#define UVT__BVH_TRAVERSE_COST 3
#endif
/* The cost of a bilinear-patch test in triangle tests, for the SAH.
 * Measured again with the per-ray half of bilinear.h (the per-quad half
 * done at build time; about 330 instructions a test in float, against 580
 * before): callgrind, ray_batch textures/spot quad 64, instructions per
 * ray (primary / shadow / incoherent, float; double in brackets), wide
 * nodes, bytes per face in float:
 *     1: 1619 / 1550 / 4958   (1780 / 1721 / 5053),  352   (not inlined)
 *     2: 1201 / 1063 / 3243   (1402 / 1245 / 3464),  641,  86.1
 *     3: 1097 /  952 / 2788   (1299 / 1136 / 3014), 1092, 106.8
 *     4: 1049 /  898 / 2601   (1252 / 1083 / 2829), 1442, 122.9
 *     6: 1049 /  898 / 2597   (1252 / 1083 / 2825), 1466, 124.1
 * (On the traversal loop of main at 39c1283, cost 4 gives 875 / 757 /
 * 2326 with leaf_quads kept out of line, 856 / 757 / 2200 inlined, as it
 * is; main itself there: 1043 / 1036 / 3069.) A quad test still costs
 * several box tests, so the SAH
 * still wants nearly one quad per leaf; 6 and 8 give the same within
 * 0.2 %. (Four quads tested at once with SSE, same bits per lane, were
 * tried: about 490 instructions a packet, but most lanes of a packet miss,
 * and the best, cost 2, gave 1223 / 1048 / 3202.) */
#ifndef UVT__BVH_QUAD_COST
#define UVT__BVH_QUAD_COST 4
#endif
#define UVT__BVH_SAH_DEPTH 56 /* deeper than this, split at the object median */
#define UVT__BVH_STACK 96     /* >= UVT__BVH_SAH_DEPTH + 32 + 1 */
/* A wide node's path from the root is no longer than the binary tree's
 * (each wide level consumes at least one binary level), and each level
 * leaves at most 3 siblings on the stack. */
#define UVT__BVH4_STACK (3 * UVT__BVH_STACK + 1)
/* The same argument with 8-wide nodes: at most 7 siblings a level. */
#define UVT__BVH8_STACK (7 * UVT__BVH_STACK + 1)

/* The binary tree of the build (step 1 above). 32 bytes. The box is float
 * in both precisions, rounded outward from the
 * primitives' uvt_real bounds: box[0..2] the low corner, box[3..5] the high
 * one (one array, so the traversal can pick the near planes by offset). count = 0:
 * inner node, second child at offset; count > 0: leaf of the
 * build's items[offset .. offset + count - 1] (the faces in leaf order). */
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
 *   bit 31 set, bit 30 clear: a leaf of triangles only, the packets
 *                 tri4[first .. first + count - 1], first = bits 0..26,
 *                 count - 1 = bits 27..29;
 *   bits 31 and 30 set: any other leaf (quads, or triangles and quads, or
 *                 no face a ray can hit), described by leaves[bits 0..29];
 * an unused slot has the box low = +inf, high = -inf, which no ray enters,
 * and the word UVT__BVH4_EMPTY (never read). */
typedef struct uvt__bvh4_node {
    float b[6][4];
    uint32_t child[4];
} uvt__bvh4_node;

/* The 8-wide node of the AVX2 path: 224 bytes, b[k][j] and child[j] as in
 * uvt__bvh4_node for eight children (one row fills a __m256). */
typedef struct uvt__bvh8_node {
    float b[6][8];
    uint32_t child[8];
} uvt__bvh8_node;

#define UVT__BVH4_LEAF 0x80000000u
#define UVT__BVH4_MIXED 0x40000000u
#define UVT__BVH4_EMPTY 0xFFFFFFFFu
#define UVT__BVH4_COUNT_SHIFT 27
#define UVT__BVH4_COUNT_MASK 7u
#define UVT__BVH4_FIRST_MASK 0x07FFFFFFu
#define UVT__BVH4_MIXED_MASK 0x3FFFFFFFu
#define UVT__BVH4_MAX_PRIMS ((size_t)1 << 27) /* faces addressable by a leaf word */

/* Four triangles of one leaf, structure of arrays: p[3 v + k][l] is
 * coordinate k (x, y, z) of corner v of lane l's triangle, global[l] its
 * global number (render.h). A leaf of n triangles fills ceil(n / 4)
 * packets; the unused lanes of its last packet repeat that packet's lane
 * 0 (the same triangle and number: an equal candidate, which the tie rule
 * drops). 160 bytes in float, 304 in double. */
typedef struct uvt__bvh_tri4 {
    uvt_real p[9][4];
    uint32_t global[4];
} uvt__bvh_tri4;

/* A quad face, tested as a bilinear patch: the per-quad half of the test
 * done at build time (bilinear.h, uvt__bl_prepare), so p[] holds the
 * corners in the order the per-ray half uses (p1 p0 p3 p2 when mirror is
 * set) and only quads some ray can hit are stored. 56 bytes in float, 104
 * in double (the flag fills the padding). */
typedef struct uvt__bvh_quad {
    uvt_vec3 p[4];
    uint32_t mirror; /* 1: p[] are the face's corners mirrored, alpha = 1 - u */
    uint32_t global;
} uvt__bvh_quad;

/* A leaf that is not triangles only: n_tri4 packets from tri4[tri4_first],
 * then n_quads quads from quads[quad_first]. */
typedef struct uvt__bvh_leaf {
    uint32_t tri4_first, quad_first;
    uint16_t n_tri4, n_quads;
} uvt__bvh_leaf;

/* One BVH primitive: face `face` of mesh `mesh`, global number `global`
 * (spheres first, see render.h). */
typedef struct uvt__bvh_prim {
    uint32_t mesh, face, global;
} uvt__bvh_prim;

typedef struct uvt__bvh {
    uvt__bvh4_node *nodes; /* nodes[0] is the root; NULL when nodes8 is used */
    uvt__bvh8_node *nodes8; /* the AVX2 path's tree instead (bvh8.c), else NULL */
    size_t n_nodes, n_leaves; /* n_nodes: of whichever tree was built */
    /* The faces, copied leaf by leaf in the order the collapse meets the
     * leaves (so a leaf's faces are adjacent, read with no mesh -> face ->
     * position indirection: three dependent loads, each a likely cache
     * miss on a large mesh). A face no ray can hit (a corner that is not
     * finite, a triangle uvt_triangle_hit() rejects whatever the ray, or a
     * quad uvt_quad_hit() does: the same test on the same vertices, made
     * once here) is left out. */
    uvt__bvh_tri4 *tri4;
    uvt__bvh_quad *quads;
    uvt__bvh_leaf *leaves;
    size_t n_tri4, n_quads, n_mixed;
    size_t *first_global; /* the renderer's, copied: mesh and face of a global number */
    size_t n_meshes;
    size_t n_prims;
    int max_depth;    /* of the wide tree, root = 0 */
    int binary_depth; /* of the binary tree it was collapsed from */
    size_t bytes;     /* nodes, prims and faces */
    uvt_real scale; /* max |coordinate| of every vertex (0 for no faces) */
    int simd;       /* UVT__BVH_SIMD_*: the queries' path (bvh_dispatch.c) */
} uvt__bvh;

/* Step 1 of the build (bvh_build.c): the binary SAH tree over all n faces
 * of scene->meshes. nodes[0] is the root (n_nodes of them, n_leaves
 * leaves, depth max_depth); a leaf's faces are prims[offset .. offset +
 * count - 1], so prims lists every face in leaf order. scale: the largest
 * |coordinate| of any vertex. Paired with uvt__bvh_binary_free. */
typedef struct uvt__bvh_binary {
    uvt__bvh_node *nodes;
    size_t n_nodes, n_leaves;
    int max_depth;
    uvt__bvh_prim *prims;
    double scale;
} uvt__bvh_binary;

uvt_status uvt__bvh_build_binary(const uvt_scene *scene, const size_t *first_global, size_t n,
                                 uvt__bvh_binary *out);

/* The same tree built with up to `threads` threads (0: one per online
 * core; bvh_build.c says where they are used). The nodes and prims are the
 * same bytes for every thread count; uvt__bvh_build_binary is this with
 * threads = 0. */
uvt_status uvt__bvh_build_binary_threads(const uvt_scene *scene, const size_t *first_global, size_t n,
                                         int threads, uvt__bvh_binary *out);

void uvt__bvh_binary_free(uvt__bvh_binary *bin);

/* Step 2's state (bvh.c): the binary tree, the wide nodes written so far
 * (bvh->n_nodes), and the face arrays the leaves are appended to. */
typedef struct uvt__bvh_collapse_ctx {
    const uvt__bvh_node *bin;
    const uvt__bvh_prim *prims;
    const uvt_scene *scene;
    uvt__bvh *bvh;
    int max_depth;
} uvt__bvh_collapse_ctx;

/* Appends the faces of the binary leaf bi and returns its child word
 * (bvh.c); shared by both collapses, so both trees have the same leaves. */
uint32_t uvt__bvh_leaf_word(uvt__bvh_collapse_ctx *cx, size_t bi);

/* Half the surface area of a float box (0 for an empty or NaN box). */
double uvt__bvh_half_area(const float b[6]);

/* The 8-wide collapse of the whole binary tree (n_bin nodes) into
 * bvh->nodes8 (bvh8.c), root first; UVT_ERR_NOMEM when its temporary
 * tables cannot be had. */
uvt_status uvt__bvh8_collapse(uvt__bvh_collapse_ctx *cx, size_t n_bin);

/* Builds over every face of scene->meshes (indices already validated).
 * global number of face f of mesh m = first_global[m] + f. On failure *bvh
 * is zeroed. */
uvt_status uvt__bvh_build(uvt__bvh *bvh, const uvt_scene *scene, const size_t *first_global);

void uvt__bvh_free(uvt__bvh *bvh);

/* The winner of a closest-hit query: its face, and where the traversal
 * found it. pk, lane: the packet and lane of a triangle (pk NULL for a
 * quad). */
typedef struct uvt__bvh_winner {
    uvt__bvh_prim prim;
    const uvt__bvh_tri4 *pk;
    int lane;
} uvt__bvh_winner;

/* The ray must be finite with a non-zero direction (query.c checks it).
 * Closest face hit with tmin < t < tmax; on a hit writes *hit, *win and
 * returns true. `best_t` / `best_global` carry an already-found hit (e.g. a
 * sphere) that a face must beat under the tie rule; pass tmax and
 * UINT32_MAX for none. *hit is the face's hit test's record, but for a
 * triangle only t and coords: uvt__bvh_winner_record adds the point and
 * the unit normal, for the callers that want them (uvt_renderer_closest
 * does not). */
bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_winner *win);

/* The mesh of global number g (render.h): the last m < n_meshes with
 * first_global[m] <= g (a mesh without faces shares its first_global with
 * the next one), by bisection; n_meshes > 0. */
static inline size_t uvt__bvh_mesh_of(const size_t *first_global, size_t n_meshes, size_t g)
{
    size_t lo = 0, hi = n_meshes - 1;
    while (lo < hi) {
        const size_t mid = lo + (hi - lo + 1) / 2;
        if (first_global[mid] <= g) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

/* Completes the record of uvt__bvh_intersect's hit: for a triangle, the
 * point and the normal uvt_triangle_hit would have returned (the same
 * operations on the same copies of the corners, watertight.h; the normal
 * is non-zero, since zero-area faces are never hit). */
static inline void uvt__bvh_winner_record(const uvt__bvh_winner *win, uvt_ray ray, uvt_hit *hit)
{
    const uvt__bvh_tri4 *pk = win->pk;
    const int l = win->lane;
    if (!pk) return;
    (void)uvt__triangle_normal(uvt_v3(pk->p[0][l], pk->p[1][l], pk->p[2][l]),
                               uvt_v3(pk->p[3][l], pk->p[4][l], pk->p[5][l]),
                               uvt_v3(pk->p[6][l], pk->p[7][l], pk->p[8][l]), &hit->normal);
    hit->point = uvt_ray_at(ray, hit->t);
}

/* Any face hit with tmin < t < tmax. */
bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax);

/* The copies of the two queries, one per path (bvh_traverse.c names
 * them); the unsuffixed ones above forward to one of them. */
#define UVT__BVH_QUERIES(suffix)                                                                   \
    bool uvt__bvh_intersect##suffix(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray,     \
                                    uvt_real tmin, uvt_real tmax, uvt_real best_t,                 \
                                    uint32_t best_global, uvt_hit *hit, uvt__bvh_winner *win);     \
    bool uvt__bvh_occluded##suffix(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray,      \
                                   uvt_real tmin, uvt_real tmax)
UVT__BVH_QUERIES(_sse2);
UVT__BVH_QUERIES(_avx2);
UVT__BVH_QUERIES(_portable);

/* The path a renderer built now takes (UVT__BVH_SIMD_*): AVX2 where it
 * was compiled in and the CPU and the OS support it, unless the
 * environment variable UVT_SIMD names the baseline ("sse2" or
 * "portable"); read at each call (each renderer build), never cached. */
int uvt__bvh_simd_choose(void);

/* "avx2", "sse2" or "portable": the name of uvt__bvh_simd_choose()'s
 * path. Declared in render.h as uvt_bvh_simd(). */

/* The hit test of one face (n = 3: uvt_triangle_hit, n = 4: uvt_quad_hit). */
bool uvt__face_hit(const uvt_mesh *mesh, const uvt_face *face, uvt_ray ray, uvt_real tmin,
                   uvt_real tmax, uvt_hit *hit);

#endif
