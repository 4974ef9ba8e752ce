/* bvh.c - building and traversing the bounding volume hierarchy over a
 * scene's triangles and quads (see bvh.h for the layout).
 *
 * Exactness. The BVH must return the same first hit as a brute-force loop
 * over all faces, bit for bit. Three things make that true:
 *   1. Every face is tested with the caller's own (tmin, tmax), never with a
 *      tmax shrunk to the best hit so far, so a face's reported t does not
 *      depend on the traversal order.
 *   2. The winner is the minimum of (t, global index) in lexicographic order,
 *      a total order, so the order in which faces are met does not matter.
 *   3. A box is skipped only when no face inside it can report a t that
 *      could win. The slab test errs toward entering: it treats a NaN slab
 *      bound (0 * inf, a ray in a slab's plane) as no bound (Williams, Barrus,
 *      Morley, Shirley, "An Efficient and Robust Ray-Box Intersection
 *      Algorithm", JGT 2005, with the sign taken from 1/d); it runs in
 *      float in both builds, with the origin rounded toward the side that
 *      shortens the entry and lengthens the exit distance (double build),
 *      and widens both by 4 FLT_EPSILON relative, more than the 2 gamma_3
 *      bound of the three roundings in (b - o) * (1/d) (pbrt-v4,
 *      Bounds3::IntersectP), plus a tiny absolute term for subnormal
 *      distances (box4 gives the argument); and it widens the interval by an absolute
 *      slack of 1024 UVT_REAL_EPSILON (|o|_max + scale) / |d|_max for the
 *      faces' own rounding error in t. For the watertight triangle test
 *      t = sum e_i z_i / sum e_i is a convex combination of the vertices'
 *      sheared distances along the dominant axis kz of d, so its error is a
 *      few ulps of (|o| + |p|) / |d_kz|, and |d_kz| = |d|_max; the factor 1024
 *      also leaves room for the bilinear-patch test.
 *   The boxes themselves are stored as floats rounded outward, so they
 *   contain every vertex exactly. Where the test's products can underflow
 *   (a uniformly tiny scene, ray_prepare) the relative bound does not hold
 *   and the slack becomes infinite: boxes are then skipped only when the
 *   ray's line misses them. (A scene mixing sizes 1 and 1e-15 near the
 *   origin is not covered by that check.)
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "internal.h"
#include "uvtrace/quad.h"
#include "uvtrace/triangle.h"
#include "bvh_simd.h"
#include "watertight.h"

/* The node layouts of bvh.h: 32 bytes (binary, build only) and 112 bytes
 * (wide) in both precisions; a leaf packet 160 / 304 bytes; a leaf of
 * UVT__BVH_MAX_LEAF triangles fits the 3 count bits of its word (8
 * packets). */
typedef char uvt__bvh_node_is_32_bytes[sizeof(uvt__bvh_node) == 32 ? 1 : -1];
typedef char uvt__bvh4_node_is_112_bytes[sizeof(uvt__bvh4_node) == 112 ? 1 : -1];
typedef char uvt__bvh_tri4_is_packed[sizeof(uvt__bvh_tri4) == 36 * sizeof(uvt_real) + 16 ? 1 : -1];
typedef char uvt__bvh_leaf_fits_word[UVT__BVH_MAX_LEAF <= 32 ? 1 : -1];

/* ---- faces -------------------------------------------------------------- */

bool uvt__face_hit(const uvt_mesh *mesh, const uvt_face *face, uvt_ray ray, uvt_real tmin,
                   uvt_real tmax, uvt_hit *hit)
{
    if (face->n == 3) {
        uvt_triangle tri;
        tri.p[0] = mesh->positions[face->v[0]];
        tri.p[1] = mesh->positions[face->v[1]];
        tri.p[2] = mesh->positions[face->v[2]];
        return uvt_triangle_hit(tri, ray, tmin, tmax, hit);
    } else {
        uvt_quad q;
        q.p[0] = mesh->positions[face->v[0]];
        q.p[1] = mesh->positions[face->v[1]];
        q.p[2] = mesh->positions[face->v[2]];
        q.p[3] = mesh->positions[face->v[3]];
        return uvt_quad_hit(q, ray, tmin, tmax, hit);
    }
}

/* ---- collapse to 4-wide nodes (see bvh.h) ------------------------------ */

/* Half the surface area of a node's box (0 for an empty or NaN box). */
static double half_area_f(const float b[6])
{
    double dx = (double)b[3] - b[0], dy = (double)b[4] - b[1], dz = (double)b[5] - b[2];
    if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0)) return 0;
    return dx * dy + dy * dz + dz * dx;
}

/* What the collapse carries: the binary tree, the wide nodes written so
 * far, and the face arrays the leaves are appended to. */
typedef struct collapse_ctx {
    const uvt__bvh_node *bin;
    const uvt__bvh_prim *prims;
    const uvt_scene *scene;
    uvt__bvh *bvh;
    int max_depth;
} collapse_ctx;

/* Can uvt_triangle_hit() hit the triangle (a, b, c) for some ray? It
 * rejects a triangle with a corner that is not finite or whose normal
 * uvt__triangle_normal() cannot form. That normal is the cross product
 * N = (b - a) x (c - a) scaled to unit length; computed here with the same
 * operations, so with the same bits. When m = max |N_k| lies in
 * [2^-100, 2^100], N is finite (so are the corners: a corner that is not
 * finite makes an edge, and then every component of N it enters, inf or
 * NaN), 1 / m is finite, the scaled squared length lies in [1, 3] (up to
 * rounding), and the length m sqrt(.) is finite and > 0, so the unit normal
 * exists: accepted without the square root and the divisions. Every other
 * triangle (degenerate, tiny, huge or not finite; rare) takes the full
 * test. */
static bool tri_hittable(uvt_vec3 a, uvt_vec3 b, uvt_vec3 c)
{
    uvt_vec3 N = uvt_v3_cross(uvt_v3_sub(b, a), uvt_v3_sub(c, a)), nrm;
    uvt_real m = uvt_abs(N.x);
    if (uvt_abs(N.y) > m) m = uvt_abs(N.y);
    if (uvt_abs(N.z) > m) m = uvt_abs(N.z);
    if (m >= (uvt_real)0x1p-100 && m <= (uvt_real)0x1p100) return true;
    return uvt_v3_is_finite(a) && uvt_v3_is_finite(b) && uvt_v3_is_finite(c) &&
           uvt__triangle_normal(a, b, c, &nrm);
}

/* Appends the faces of the binary leaf bi (triangles as packets of four,
 * then quads) and returns its child word (bvh.h). A face no ray can hit
 * (bvh.h) is left out: a quad with a corner that is not finite, a triangle
 * tri_hittable() rejects. */
static uint32_t leaf_word(collapse_ctx *cx, size_t bi)
{
    uvt__bvh *bvh = cx->bvh;
    const uvt__bvh_prim *pr = cx->prims + cx->bin[bi].offset;
    uint32_t count = cx->bin[bi].count, i;
    size_t tri_first = bvh->n_tri4, quad_first = bvh->n_quads;
    uvt__bvh_tri4 *pk = bvh->tri4 + tri_first; /* the packet being filled */
    int lane = 0, r;
    for (i = 0; i < count; i++) {
        const uvt_mesh *mesh = &cx->scene->meshes[pr[i].mesh];
        const uvt_face *face = &mesh->faces[pr[i].face];
        const uvt_vec3 *pos = mesh->positions;
        uvt_vec3 a = pos[face->v[0]], b = pos[face->v[1]], c = pos[face->v[2]];
        if (face->n == 4) {
            uvt_vec3 d = pos[face->v[3]];
            uvt__bvh_quad *q;
            if (!uvt_v3_is_finite(a) || !uvt_v3_is_finite(b) || !uvt_v3_is_finite(c) ||
                !uvt_v3_is_finite(d))
                continue;
            q = &bvh->quads[bvh->n_quads++];
            q->p[0] = a.x, q->p[1] = a.y, q->p[2] = a.z;
            q->p[3] = b.x, q->p[4] = b.y, q->p[5] = b.z;
            q->p[6] = c.x, q->p[7] = c.y, q->p[8] = c.z;
            q->p[9] = d.x, q->p[10] = d.y, q->p[11] = d.z;
            q->global = pr[i].global;
        } else if (tri_hittable(a, b, c)) {
            pk->p[0][lane] = a.x, pk->p[1][lane] = a.y, pk->p[2][lane] = a.z;
            pk->p[3][lane] = b.x, pk->p[4][lane] = b.y, pk->p[5][lane] = b.z;
            pk->p[6][lane] = c.x, pk->p[7][lane] = c.y, pk->p[8][lane] = c.z;
            pk->global[lane] = pr[i].global;
            if (++lane == 4) {
                pk++;
                lane = 0;
            }
        }
    }
    if (lane > 0) {
        /* Pad with lane 0 (bvh.h). */
        for (; lane < 4; lane++) {
            for (r = 0; r < 9; r++) pk->p[r][lane] = pk->p[r][0];
            pk->global[lane] = pk->global[0];
        }
        pk++;
    }
    bvh->n_tri4 = (size_t)(pk - bvh->tri4);
    if (bvh->n_quads == quad_first && bvh->n_tri4 > tri_first)
        return UVT__BVH4_LEAF | (uint32_t)(bvh->n_tri4 - tri_first - 1) << UVT__BVH4_COUNT_SHIFT |
               (uint32_t)tri_first;
    {
        uvt__bvh_leaf *lf = &bvh->leaves[bvh->n_mixed];
        lf->tri4_first = (uint32_t)tri_first;
        lf->quad_first = (uint32_t)quad_first;
        lf->n_tri4 = (uint16_t)(bvh->n_tri4 - tri_first);
        lf->n_quads = (uint16_t)(bvh->n_quads - quad_first);
        return UVT__BVH4_LEAF | UVT__BVH4_MIXED | (uint32_t)bvh->n_mixed++;
    }
}

/* The child word of binary node bi: its leaf word, or (inner) the index of
 * the wide node collapsed from it. */
static uint32_t collapse(collapse_ctx *cx, size_t bi, int depth);

static uint32_t child_word(collapse_ctx *cx, size_t bi, int depth)
{
    if (cx->bin[bi].count > 0) return leaf_word(cx, bi);
    return collapse(cx, bi, depth);
}

/* Wide node from binary node bi (a leaf only at the root): start from its
 * two children and open the inner child of largest surface area until
 * there are four (Wald, Benthin, Boulos, "Getting Rid of Packets", IEEE RT
 * 2008, build the wide tree this way from a binary SAH tree). Children keep
 * the binary tree's left-to-right order; leaves are written as they are
 * met, depth first, so the faces of nearby leaves are near in memory. */
static uint32_t collapse(collapse_ctx *cx, size_t bi, int depth)
{
    const uvt__bvh_node *bin = cx->bin;
    uvt__bvh4_node *out = cx->bvh->nodes + cx->bvh->n_nodes;
    size_t kids[4], idx = cx->bvh->n_nodes++;
    double area[4]; /* half_area_f of an inner kid, -1 for a leaf */
    int nk, i, k;
    if (depth > cx->max_depth) cx->max_depth = depth;
    if (bin[bi].count > 0) {
        kids[0] = bi;
        nk = 1;
        area[0] = -1;
    } else {
        kids[0] = bi + 1;
        kids[1] = bin[bi].offset;
        nk = 2;
        for (i = 0; i < 2; i++) area[i] = bin[kids[i]].count > 0 ? -1 : half_area_f(bin[kids[i]].box);
    }
    while (nk < 4) {
        int best = -1;
        double best_area = -1;
        for (i = 0; i < nk; i++)
            if (area[i] > best_area) {
                best_area = area[i];
                best = i;
            }
        if (best < 0) break;
        for (i = nk; i > best + 1; i--) {
            kids[i] = kids[i - 1];
            area[i] = area[i - 1];
        }
        kids[best + 1] = bin[kids[best]].offset;
        kids[best] = kids[best] + 1;
        for (i = best; i < best + 2; i++) area[i] = bin[kids[i]].count > 0 ? -1 : half_area_f(bin[kids[i]].box);
        nk++;
    }
    for (i = 0; i < nk; i++) {
        const float *box = bin[kids[i]].box;
        out->child[i] = child_word(cx, kids[i], depth + 1);
        for (k = 0; k < 6; k++) out->b[k][i] = box[k];
    }
    for (; i < 4; i++) {
        /* An empty slot: low +inf, high -inf, a box no ray enters. */
        for (k = 0; k < 3; k++) {
            out->b[k][i] = INFINITY;
            out->b[3 + k][i] = -INFINITY;
        }
        out->child[i] = UVT__BVH4_EMPTY;
    }
    return (uint32_t)idx;
}

/* realloc from max to n elements of size sz (at least one), keeping the
 * old block when shrinking fails or when it is full. A full block is the
 * common case with the bounds below, and leaving it alone matters beyond
 * the call: a block shrunk after it was mapped (a large one) is freed at
 * its smaller size, and the next build's block of the larger size is
 * mapped afresh, every page faulted in again (about 2 us a page measured
 * on the 10^5-triangle mesh: 1184 pages); freed at the size it was asked
 * for, the allocator hands it out again. */
static void *shrink(void *p, size_t n, size_t max, size_t sz)
{
    void *q;
    if (n == max) return p;
    q = realloc(p, (n ? n : 1) * sz);
    return q ? q : p;
}

uvt_status uvt__bvh_build(uvt__bvh *bvh, const uvt_scene *scene, const size_t *first_global)
{
    size_t n = 0, m, i, b_tri4, b_quads, b_leaves, b_first, b_wide, n_wide_max, n_tri4_max = 0;
    uvt__bvh_binary bin;
    collapse_ctx cx;
    uvt_status st;

    memset(bvh, 0, sizeof *bvh);
    for (m = 0; m < scene->n_meshes; m++) {
        if (scene->meshes[m].n_faces > (size_t)UINT32_MAX - n) return UVT_ERR_LIMIT;
        n += scene->meshes[m].n_faces;
    }
    if (n == 0) return UVT_OK;
    if (n > UVT__BVH4_MAX_PRIMS) return UVT_ERR_LIMIT;
    /* Every byte count checked for overflow (a 32-bit size_t runs out
     * first). At most one packet, one quad and one leaf record per face. */
    if (!uvt__mul_size(n, sizeof *bvh->tri4, &b_tri4) || !uvt__mul_size(n, sizeof *bvh->quads, &b_quads) ||
        !uvt__mul_size(n, sizeof *bvh->leaves, &b_leaves) ||
        !uvt__mul_size(scene->n_meshes, sizeof *bvh->first_global, &b_first))
        return UVT_ERR_LIMIT;

    st = uvt__bvh_build_binary(scene, first_global, n, &bin);
    if (st != UVT_OK) return st;
    /* At most one wide node per binary inner node (each consumes at least
     * one), and one for a root that is a leaf. */
    n_wide_max = bin.n_nodes - bin.n_leaves;
    if (n_wide_max == 0) n_wide_max = 1;
    if (!uvt__mul_size(n_wide_max, sizeof *bvh->nodes, &b_wide)) {
        uvt__bvh_binary_free(&bin);
        return UVT_ERR_LIMIT;
    }
    /* A leaf of c faces fills at most ceil(c / 4) packets (exactly that
     * when they are triangles, none left out), and makes at most one leaf
     * record. Not above the per-face bounds checked before. */
    for (i = 0; i < bin.n_nodes; i++) n_tri4_max += (bin.nodes[i].count + 3) / 4;
    b_tri4 = n_tri4_max * sizeof *bvh->tri4;
    b_leaves = bin.n_leaves * sizeof *bvh->leaves;
    bvh->nodes = (uvt__bvh4_node *)malloc(b_wide);
    bvh->tri4 = (uvt__bvh_tri4 *)malloc(b_tri4);
    bvh->quads = (uvt__bvh_quad *)malloc(b_quads);
    bvh->leaves = (uvt__bvh_leaf *)malloc(b_leaves);
    bvh->first_global = (size_t *)malloc(b_first);
    if (!bvh->nodes || !bvh->tri4 || !bvh->quads || !bvh->leaves || !bvh->first_global) {
        uvt__bvh_binary_free(&bin);
        uvt__bvh_free(bvh);
        return UVT_ERR_NOMEM;
    }
    memcpy(bvh->first_global, first_global, b_first);
    bvh->n_meshes = scene->n_meshes;

    cx.bin = bin.nodes;
    cx.prims = bin.prims;
    cx.scene = scene;
    cx.bvh = bvh;
    cx.max_depth = 0;
    collapse(&cx, 0, 0);
    bvh->nodes = (uvt__bvh4_node *)shrink(bvh->nodes, bvh->n_nodes, n_wide_max, sizeof *bvh->nodes);
    bvh->tri4 = (uvt__bvh_tri4 *)shrink(bvh->tri4, bvh->n_tri4, n_tri4_max, sizeof *bvh->tri4);
    bvh->quads = (uvt__bvh_quad *)shrink(bvh->quads, bvh->n_quads, n, sizeof *bvh->quads);
    bvh->leaves = (uvt__bvh_leaf *)shrink(bvh->leaves, bvh->n_mixed, bin.n_leaves, sizeof *bvh->leaves);
    bvh->max_depth = cx.max_depth;
    bvh->n_leaves = bin.n_leaves;
    bvh->n_prims = n;
    bvh->binary_depth = bin.max_depth;
    bvh->scale = (uvt_real)bin.scale;
    uvt__bvh_binary_free(&bin);
    bvh->bytes = bvh->n_nodes * sizeof *bvh->nodes + bvh->n_tri4 * sizeof *bvh->tri4 +
                 bvh->n_quads * sizeof *bvh->quads + bvh->n_mixed * sizeof *bvh->leaves + b_first;
    return UVT_OK;
}

void uvt__bvh_free(uvt__bvh *bvh)
{
    if (!bvh) return;
    free(bvh->nodes);
    free(bvh->tri4);
    free(bvh->quads);
    free(bvh->leaves);
    free(bvh->first_global);
    memset(bvh, 0, sizeof *bvh);
}

const char *uvt_bvh_simd(void)
{
#if UVT__BVH_SSE
    return "sse2";
#else
    return "portable";
#endif
}

/* ---- traversal ---------------------------------------------------------- */

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define UVT__REAL_MIN_NORMAL FLT_MIN
#define UVT__BOX_FLOAT_RAY 0 /* the ray is float already */
#else
#define UVT__REAL_MIN_NORMAL DBL_MIN
#define UVT__BOX_FLOAT_RAY 1
#endif

/* The box test's widening: relative 4 FLT_EPSILON, and an absolute 2^-100
 * (times that) for distances near float's underflow (see box4). */
#define UVT__BOX_REL (4 * FLT_EPSILON)
#define UVT__BOX_ABS 0x1p-100f

/* What a query computes once per ray, not once per box or face. */
typedef struct ray_pre {
    /* The box test's ray, in float: on[k] the origin used against the near
     * planes, of[k] against the far ones, inv[k] = 1 / d_k (see box4). */
    float on[3], of[3], inv[3];
    /* nr[k], fr[k]: the rows of a node's b[][] holding the near and the far
     * slab planes of axis k (k for the low planes, 3 + k for the high ones;
     * the high one is near when inv[k] < 0), so no per-box select is needed
     * (pbrt's dirIsNeg, Pharr, Jakob, Humphreys, 4th ed., section 6.1.2). */
    size_t nr[3], fr[3];
    uvt_real slack;
#if UVT__BOX_FLOAT_RAY
    /* False when the ray does not fit the float test's range (box4_real). */
    bool fast;
    uvt_real o[3], invr[3];
#endif
#if UVT__BVH_SSE
    __m128 on4[3], of4[3], inv4[3];
#endif
    uvt__wt_ray4 wt; /* the triangle tests' per-ray half (watertight.h, bvh_simd.h) */
} ray_pre;

/* The float next to f toward -inf (dir < 0) or +inf (dir > 0), for a
 * finite or infinite f that is not NaN (nextafterf without the call: the
 * bit pattern of a float is monotone in its magnitude). */
static inline float float_step(float f, int dir)
{
    uint32_t bits;
    if (f == 0) return dir > 0 ? 0x1p-149f : -0x1p-149f;
    if (f == (dir > 0 ? INFINITY : -INFINITY)) return f;
    memcpy(&bits, &f, sizeof bits);
    bits = (f > 0) == (dir > 0) ? bits + 1 : bits - 1;
    memcpy(&f, &bits, sizeof f);
    return f;
}

/* x rounded to float toward -inf (down) or +inf (up); in the float
 * build x is a float and comes back unchanged. */
static inline float float_down(double x)
{
    float f = (float)x;
    return (double)f > x ? float_step(f, -1) : f;
}

static inline float float_up(double x)
{
    float f = (float)x;
    return (double)f < x ? float_step(f, 1) : f;
}

/* The caller (render.c) has checked that the ray is finite with a non-zero
 * direction. */
static bool ray_prepare(const uvt__bvh *bvh, uvt_ray ray, uvt_real tmin, uvt_real tmax, ray_pre *pre)
{
    uvt_real omax, dmax, o[3], d[3], inv[3];
    int k;
    if (!uvt__wt_prepare(ray, &pre->wt.wt)) return false;
    uvt__wt_ray4_set(&pre->wt, tmin, tmax);
    o[0] = ray.origin.x, o[1] = ray.origin.y, o[2] = ray.origin.z;
    d[0] = ray.dir.x, d[1] = ray.dir.y, d[2] = ray.dir.z;
#if UVT__BOX_FLOAT_RAY
    /* The float test's range (box4): |o_k|, the scene's scale and |d_k| (a
     * non-zero one) within [2^-60, 2^60]. */
    pre->fast = bvh->scale <= 0x1p60;
#endif
    for (k = 0; k < 3; k++) {
        /* A zero component gives +-inf; the sign of inv (not of d, which
         * may be -0) picks the near slab plane. */
        inv[k] = 1 / d[k];
        pre->nr[k] = (size_t)(inv[k] < 0 ? 3 + k : k);
        pre->fr[k] = (size_t)(inv[k] < 0 ? k : 3 + k);
#if UVT__BOX_FLOAT_RAY
        pre->o[k] = o[k];
        pre->invr[k] = inv[k];
        if (!(uvt_abs(o[k]) <= 0x1p60) ||
            (d[k] != 0 && !(uvt_abs(d[k]) >= 0x1p-60 && uvt_abs(d[k]) <= 0x1p60)))
            pre->fast = false;
        /* Against a near plane the origin moves along d (rounded up for
         * d > 0), against a far plane against d: see box4. */
        pre->on[k] = inv[k] < 0 ? float_down(o[k]) : float_up(o[k]);
        pre->of[k] = inv[k] < 0 ? float_up(o[k]) : float_down(o[k]);
        pre->inv[k] = (float)inv[k];
#else
        pre->on[k] = pre->of[k] = o[k];
        pre->inv[k] = inv[k];
#endif
#if UVT__BVH_SSE
        pre->on4[k] = _mm_set1_ps(pre->on[k]);
        pre->of4[k] = _mm_set1_ps(pre->of[k]);
        pre->inv4[k] = _mm_set1_ps(pre->inv[k]);
#endif
    }
    omax = uvt_abs(o[0]);
    if (uvt_abs(o[1]) > omax) omax = uvt_abs(o[1]);
    if (uvt_abs(o[2]) > omax) omax = uvt_abs(o[2]);
    dmax = uvt_abs(d[pre->wt.wt.kz]); /* kz: the largest |d| component */
    pre->slack = 1024 * UVT_REAL_EPSILON * ((omax + bvh->scale) / dmax);
    if (!(pre->slack < UVT_REAL_MAX)) pre->slack = UVT_REAL_MAX;
    /* Underflow. The bound above is relative: it fails where the
     * watertight test's products underflow (edge values ~ s^2, T ~ s^3 / |d|
     * for coordinates of size s; a mesh of size 1e-15 in float makes T
     * subnormal and rounds t to 0 where it is 1e-16). Within 2^10 / eps of
     * the smallest normal number the distances prune nothing: every box the
     * ray's line meets is searched, which is still exact. */
    {
        uvt_real sc = omax + bvh->scale, tiny = UVT__REAL_MIN_NORMAL * (1024 / UVT_REAL_EPSILON);
        if (!(sc * sc > tiny) || !(sc * sc * (sc / dmax) > tiny)) pre->slack = UVT_REAL_MAX;
    }
    return true;
}

/* Conservative slab test of a node's four child boxes against [t0, t1],
 * in float in both builds: bit j of the result is set when child j is
 * entered, and tn[j] is then its (widened) entry distance. Per child:
 *     n_k = (near plane_k - on_k) * inv_k,  f_k = (far plane_k - of_k) * inv_k,
 *     tn = max(n_x, n_y, n_z, t0),  tf = min(f_x, f_y, f_z, t1),
 *     entered  <=>  tn - (|tn| + 2^-100) 4 eps_f <= tf + (|tf| + 2^-100) 4 eps_f,
 * with the max written `n > tn ? n : tn` (and the min likewise), which keeps
 * tn for a NaN n (0 * inf: a ray in a slab's plane): the NaN slab gives no
 * bound.
 *
 * Why it never skips a box the ray enters. Take d_k > 0 (d_k < 0 is the
 * mirror image, 0 below). The near plane's exact distance is
 * (lo - o) / d_k. In the float build on = o. In the double build o is
 * rounded up to float (on >= o), so lo - on <= lo - o: the exact
 * (lo - on) / d_k is at most the true distance; the far origin is rounded
 * down (of <= o), so (hi - of) / d_k is at least the true far distance.
 * The float arithmetic then adds three roundings (1 / d_k to float,
 * the subtraction, the product), a relative error of at most
 * 3 u + O(u^2) with u = eps_f / 2, and the widening by 4 eps_f = 8 u,
 * itself rounded twice, moves tn below and tf above their exact values
 * (the gamma_3 argument of pbrt-v4, Bounds3::IntersectP). A distance that
 * rounds into float's subnormal range has an absolute error up to 2^-149
 * instead, which the 2^-100 4 eps_f = 2^-121 term covers. With d_k = 0
 * (inv = +-inf) a ray inside the slab gets -inf / +inf or NaN (no bound),
 * one outside it +inf as entry: missed, as it should be. t0 is rounded
 * down to float, t1 up, so [t0, t1] contains the uvt_real interval.
 * Overflow: the double build uses this test only when |o_k|, the scene's
 * scale (so every plane) and every non-zero |d_k| lie within 2^-60 ..
 * 2^60 (ray_prepare): |plane - o| <= 2^61 (1 + u), |inv_k| <= 2^60, so no
 * distance overflows. Other rays take box4_real, the same test in double.
 *
 * SSE's maxps / minps compute exactly `a > b ? a : b` / `a < b ? a : b`
 * (the second operand when either is NaN), subps / mulps round as the
 * scalar operations do, so the SSE and the portable path decide every lane
 * identically. */
#if UVT__BVH_SSE
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, float t0, float t1,
                            float tn_out[4])
{
    const __m128 sign = _mm_set1_ps(-0.0f), w = _mm_set1_ps(UVT__BOX_REL), a = _mm_set1_ps(UVT__BOX_ABS);
    __m128 tn = _mm_set1_ps(t0), tf = _mm_set1_ps(t1);
    /* Written out per axis: GCC kept a loop over k and re-read the row
     * indices each time. */
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[0]]), pre->on4[0]), pre->inv4[0]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[0]]), pre->of4[0]), pre->inv4[0]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[1]]), pre->on4[1]), pre->inv4[1]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[1]]), pre->of4[1]), pre->inv4[1]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[2]]), pre->on4[2]), pre->inv4[2]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[2]]), pre->of4[2]), pre->inv4[2]), tf);
    tn = _mm_sub_ps(tn, _mm_mul_ps(_mm_add_ps(_mm_andnot_ps(sign, tn), a), w));
    tf = _mm_add_ps(tf, _mm_mul_ps(_mm_add_ps(_mm_andnot_ps(sign, tf), a), w));
    _mm_storeu_ps(tn_out, tn);
    return (unsigned)_mm_movemask_ps(_mm_cmple_ps(tn, tf));
}
#endif

/* The slab test one lane at a time in type T: the portable box4 (float)
 * and box4_real (double) below. |x| is written x < 0 ? -x : x, which gives
 * what andps with ~sign gives for every value the sum then uses. */
#define UVT__BOX4_LOOP(T, ON, OF, INV, ABSW, REL)                                                  \
    unsigned mask = 0;                                                                             \
    int j, k;                                                                                      \
    for (j = 0; j < 4; j++) {                                                                      \
        T tn = t0, tf = t1;                                                                        \
        for (k = 0; k < 3; k++) {                                                                  \
            T a = ((T)nd->b[pre->nr[k]][j] - (ON)[k]) * (INV)[k];                                  \
            T c = ((T)nd->b[pre->fr[k]][j] - (OF)[k]) * (INV)[k];                                  \
            tn = a > tn ? a : tn;                                                                  \
            tf = c < tf ? c : tf;                                                                  \
        }                                                                                          \
        tn = tn - ((tn < 0 ? -tn : tn) + (ABSW)) * (REL);                                          \
        tf = tf + ((tf < 0 ? -tf : tf) + (ABSW)) * (REL);                                          \
        tn_out[j] = float_down(tn);                                                                \
        if (tn <= tf) mask |= 1u << j;                                                             \
    }                                                                                              \
    return mask

#if !UVT__BVH_SSE
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, float t0, float t1,
                            float tn_out[4])
{
    UVT__BOX4_LOOP(float, pre->on, pre->of, pre->inv, UVT__BOX_ABS, UVT__BOX_REL);
}
#endif

#if UVT__BOX_FLOAT_RAY
/* The double build's test for a ray outside the float test's range: the
 * same slab test in double on the float planes (widened exactly), with
 * the widening 4 DBL_EPSILON (|t| + 2^-1000) (the same argument, all three
 * roundings in double, 2^-1074 the absolute error below DBL_MIN). The entry
 * distances are rounded down to float for the stack. Rare (a direction
 * component below 2^-60, a scene beyond 2^60), so plain C. */
static unsigned box4_real(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                          float tn_out[4])
{
    UVT__BOX4_LOOP(double, pre->o, pre->o, pre->invr, 0x1p-1000, 4 * DBL_EPSILON);
}
#endif

/* The bilinear-patch test of a quad face (the public function: its
 * per-candidate work is dominated by the quadratic, not by per-ray set-up). */
static bool quad_face_hit(const uvt__bvh_quad *qf, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                          uvt_hit *hit)
{
    uvt_quad q;
    int v;
    for (v = 0; v < 4; v++) q.p[v] = uvt_v3(qf->p[3 * v], qf->p[3 * v + 1], qf->p[3 * v + 2]);
    return uvt_quad_hit(q, ray, tmin, tmax, hit);
}

typedef struct stack_entry {
    uint32_t word; /* a child word (bvh.h) */
    float tnear;   /* its widened entry distance (box4) */
} stack_entry;

/* The set lanes of each 4-bit mask, in lane order, and their number. */
static const unsigned char lane_n[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
static const unsigned char lane_of[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
    {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
    {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};

/* The entered children of a node, nearest first: ord[0 .. count - 1] are
 * the lanes of mask sorted by tn (equal tn: lower lane first; the order
 * only affects speed, never the result). */
static inline int order_lanes(unsigned mask, const float tn[4], int ord[4])
{
    int n = lane_n[mask], i, j;
    const unsigned char *l = lane_of[mask];
    if (n == 1) {
        ord[0] = l[0];
    } else if (n == 2) {
        int swap = tn[l[1]] < tn[l[0]];
        ord[0] = l[swap];
        ord[1] = l[1 - swap];
    } else {
        for (j = 0; j < n; j++) {
            for (i = j; i > 0 && tn[ord[i - 1]] > tn[l[j]]; i--) ord[i] = ord[i - 1];
            ord[i] = l[j];
        }
    }
    return n;
}

/* The node's entered children (box4, or box4_real for a ray outside the
 * float test's range). */
static inline unsigned node_test(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                                 float t0f, float t1f, float tn[4])
{
#if UVT__BOX_FLOAT_RAY
    if (!pre->fast) return box4_real(nd, pre, t0, t1, tn);
#else
    (void)t0, (void)t1;
#endif
    return box4(nd, pre, t0f, t1f, tn);
}

/* The closest-hit state of a query: the winner so far under the tie rule. */
typedef struct best_state {
    uvt_real t;
    uint32_t global;
    const uvt__bvh_tri4 *pk; /* the winner's packet and lane, when a triangle */
    int lane;
    const uvt__bvh_quad *quad; /* the winner, when a quad */
    uvt__wt_cand c;            /* the triangle winner's candidate */
    uvt_hit qhit;              /* the quad winner's record */
} best_state;

/* The triangles of n packets against the ray, each lane's candidate kept
 * when it beats the winner (smaller t, then smaller global number). */
static inline bool leaf_tri4(const ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n, best_state *b)
{
    bool better = false;
    uint32_t i;
    for (i = 0; i < n; i++) {
        uvt__wt_cand4 c;
        unsigned m = uvt__wt_test4(&pre->wt, &pk[i], &c);
        while (m) {
            int l = lane_of[m][0];
            uint32_t g = pk[i].global[l];
            m &= m - 1;
            if (!(c.t[l] < b->t || (c.t[l] == b->t && g < b->global))) continue;
            b->t = c.t[l];
            b->global = g;
            b->pk = &pk[i];
            b->lane = l;
            b->quad = NULL;
            b->c.t = c.t[l];
            b->c.u = c.u[l];
            b->c.v = c.v[l];
            b->c.w = c.w[l];
            b->c.det = c.det[l];
            better = true;
        }
    }
    return better;
}

bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_prim *prim)
{
    ray_pre pre;
    stack_entry stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0; /* word 0: the root node */
    uvt_real lo_t;
    float t0f, t1f;
    best_state b;

    (void)scene; /* the faces are copied into the BVH (bvh.h) */
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    t0f = float_down(lo_t);
    t1f = float_up(best_t + pre.slack);
    b.t = best_t;
    b.global = best_global;
    b.pk = NULL;
    b.quad = NULL;
    b.lane = 0;
    memset(&b.c, 0, sizeof b.c);
    memset(&b.qhit, 0, sizeof b.qhit);

    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, lo_t, b.t + pre.slack, t0f, t1f, tn);
            if (mask) {
                int ord[4] = {0, 0, 0, 0}, n = order_lanes(mask, tn, ord), j;
                /* Farther children wait on the stack, farthest deepest. */
                for (j = n - 1; j >= 1; j--) {
                    stack[sp].word = nd->child[ord[j]];
                    stack[sp].tnear = tn[ord[j]];
                    sp++;
                }
                word = nd->child[ord[0]];
                continue;
            }
        } else {
            bool better;
            if (!(word & UVT__BVH4_MIXED)) {
                better = leaf_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                                   (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1, &b);
            } else {
                const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
                uint32_t i;
                better = leaf_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4, &b);
                for (i = 0; i < lf->n_quads; i++) {
                    const uvt__bvh_quad *q = &bvh->quads[lf->quad_first + i];
                    uvt_hit h;
                    if (!quad_face_hit(q, ray, tmin, tmax, &h)) continue;
                    if (!(h.t < b.t || (h.t == b.t && q->global < b.global))) continue;
                    b.t = h.t;
                    b.global = q->global;
                    b.quad = q;
                    b.pk = NULL;
                    b.qhit = h;
                    better = true;
                }
            }
            if (better) t1f = float_up(b.t + pre.slack);
        }
        /* Pop the next child that can still hold a winner. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].tnear <= t1f) break;
        }
        word = stack[sp].word;
    }
done:
    if (!b.pk && !b.quad) return false;
    if (hit) {
        if (b.pk) {
            /* The record uvt_triangle_hit would have returned for this face:
             * the same candidate and the same normal computation. The normal
             * is non-zero (zero-area faces are never hit, bvh.h). */
            const uvt__bvh_tri4 *pk = b.pk;
            const int l = b.lane;
            uvt_vec3 nrm;
            (void)uvt__triangle_normal(uvt_v3(pk->p[0][l], pk->p[1][l], pk->p[2][l]),
                                       uvt_v3(pk->p[3][l], pk->p[4][l], pk->p[5][l]),
                                       uvt_v3(pk->p[6][l], pk->p[7][l], pk->p[8][l]), &nrm);
            uvt__wt_record(ray, &b.c, nrm, hit);
        } else {
            *hit = b.qhit;
        }
    }
    if (prim) {
        /* The mesh: the last with first_global <= the winner's number (a
         * mesh without faces shares its first_global with the next one). */
        size_t lo = 0, hi = bvh->n_meshes - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo + 1) / 2;
            if (bvh->first_global[mid] <= b.global) lo = mid;
            else hi = mid - 1;
        }
        prim->mesh = (uint32_t)lo;
        prim->face = (uint32_t)(b.global - bvh->first_global[lo]);
        prim->global = b.global;
    }
    return true;
}

/* Any triangle of n packets hit. */
static inline bool any_tri4(const ray_pre *pre, const uvt__bvh_tri4 *pk, uint32_t n)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        uvt__wt_cand4 c;
        if (uvt__wt_test4(&pre->wt, &pk[i], &c)) return true;
    }
    return false;
}

bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax)
{
    ray_pre pre;
    uint32_t stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0;
    uvt_real lo_t, hi_t;
    float t0f, t1f;

    (void)scene;
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    hi_t = tmax + pre.slack;
    t0f = float_down(lo_t);
    t1f = float_up(hi_t);
    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            float tn[4];
            unsigned mask = node_test(nd, &pre, lo_t, hi_t, t0f, t1f, tn);
            if (mask) {
                /* Any order finds an occluder: children in lane order, no
                 * sorting. */
                const unsigned char *l = lane_of[mask];
                int n = lane_n[mask], j;
                for (j = n - 1; j >= 1; j--) stack[sp++] = nd->child[l[j]];
                word = nd->child[l[0]];
                continue;
            }
        } else if (!(word & UVT__BVH4_MIXED)) {
            /* Any hit ends the query: no record, no closest-hit order. */
            if (any_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                         (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1))
                return true;
        } else {
            const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
            uint32_t i;
            if (any_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4)) return true;
            for (i = 0; i < lf->n_quads; i++)
                if (quad_face_hit(&bvh->quads[lf->quad_first + i], ray, tmin, tmax, NULL)) return true;
        }
        if (sp == 0) return false;
        word = stack[--sp];
    }
}
