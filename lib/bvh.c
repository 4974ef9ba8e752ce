/* bvh.c - step 2 of the build: the binary SAH tree of bvh_build.c
 * collapsed into the 4-wide nodes and leaf packets the traversal reads
 * (see bvh.h for the layout; bvh_traverse.c holds the queries and the
 * argument that they are exact). For the AVX2 path bvh8.c collapses it
 * into 8-wide nodes instead, with the leaves made here (uvt__bvh_leaf_word).
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bilinear.h"
#include "bvh.h"
#include "internal.h"
#include "uvtrace/quad.h"
#include "uvtrace/triangle.h"
#include "watertight.h"

/* The node layouts of bvh.h: 32 bytes (binary, build only) and 112 bytes
 * (wide) in both precisions; a leaf packet 160 / 304 bytes; a leaf of
 * UVT__BVH_MAX_LEAF triangles fits the 3 count bits of its word (8
 * packets). */
typedef char uvt__bvh_node_is_32_bytes[sizeof(uvt__bvh_node) == 32 ? 1 : -1];
typedef char uvt__bvh4_node_is_112_bytes[sizeof(uvt__bvh4_node) == 112 ? 1 : -1];
typedef char uvt__bvh8_node_is_224_bytes[sizeof(uvt__bvh8_node) == 224 ? 1 : -1];
typedef char uvt__bvh_tri4_is_packed[sizeof(uvt__bvh_tri4) == 36 * sizeof(uvt_real) + 16 ? 1 : -1];
typedef char uvt__bvh_leaf_fits_word[UVT__BVH_MAX_LEAF <= 32 ? 1 : -1];
typedef char uvt__bvh_quad_is_packed[sizeof(uvt__bvh_quad) == 12 * sizeof(uvt_real) + 8 ? 1 : -1];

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

/* bvh.h */
double uvt__bvh_half_area(const float b[6])
{
    double dx = (double)b[3] - b[0], dy = (double)b[4] - b[1], dz = (double)b[5] - b[2];
    if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0)) return 0;
    return dx * dy + dy * dz + dz * dx;
}

typedef uvt__bvh_collapse_ctx collapse_ctx; /* bvh.h */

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
 * (bvh.h) is left out: a quad uvt__bl_prepare() rejects (a corner that is
 * not finite, or collapsed to a line or a point), a triangle tri_hittable()
 * rejects. */
uint32_t uvt__bvh_leaf_word(collapse_ctx *cx, size_t bi)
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
            uvt__bvh_quad *q = &bvh->quads[bvh->n_quads];
            uvt_quad face_q;
            bool mirror = false;
            face_q.p[0] = a;
            face_q.p[1] = b;
            face_q.p[2] = c;
            face_q.p[3] = pos[face->v[3]];
            /* The per-quad half of uvt_quad_hit (bilinear.h): the slot is
             * kept only for a quad it accepts. */
            if (!uvt__bl_prepare(face_q, q->p, &mirror)) continue;
            q->mirror = mirror;
            q->global = pr[i].global;
            bvh->n_quads++;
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
    if (cx->bin[bi].count > 0) return uvt__bvh_leaf_word(cx, bi);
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
    double area[4]; /* uvt__bvh_half_area of an inner kid, -1 for a leaf */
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
        for (i = 0; i < 2; i++) area[i] = bin[kids[i]].count > 0 ? -1 : uvt__bvh_half_area(bin[kids[i]].box);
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
        for (i = best; i < best + 2; i++) area[i] = bin[kids[i]].count > 0 ? -1 : uvt__bvh_half_area(bin[kids[i]].box);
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
    size_t node_size;
    uvt__bvh_binary bin;
    collapse_ctx cx;
    uvt_status st;

    memset(bvh, 0, sizeof *bvh);
    bvh->simd = uvt__bvh_simd_choose(); /* the queries' path (bvh_dispatch.c) */
    /* The AVX2 path reads 8-wide nodes (bvh8.c), the others 4-wide ones. */
    node_size = bvh->simd == UVT__BVH_SIMD_AVX2 ? sizeof *bvh->nodes8 : sizeof *bvh->nodes;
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
    if (!uvt__mul_size(n_wide_max, node_size, &b_wide)) {
        uvt__bvh_binary_free(&bin);
        return UVT_ERR_LIMIT;
    }
    /* A leaf of c faces fills at most ceil(c / 4) packets (exactly that
     * when they are triangles, none left out), and makes at most one leaf
     * record. Not above the per-face bounds checked before. */
    for (i = 0; i < bin.n_nodes; i++) n_tri4_max += (bin.nodes[i].count + 3) / 4;
    b_tri4 = n_tri4_max * sizeof *bvh->tri4;
    b_leaves = bin.n_leaves * sizeof *bvh->leaves;
    if (bvh->simd == UVT__BVH_SIMD_AVX2) bvh->nodes8 = (uvt__bvh8_node *)malloc(b_wide);
    else bvh->nodes = (uvt__bvh4_node *)malloc(b_wide);
    bvh->tri4 = (uvt__bvh_tri4 *)malloc(b_tri4);
    bvh->quads = (uvt__bvh_quad *)malloc(b_quads);
    bvh->leaves = (uvt__bvh_leaf *)malloc(b_leaves);
    bvh->first_global = (size_t *)malloc(b_first);
    if ((!bvh->nodes && !bvh->nodes8) || !bvh->tri4 || !bvh->quads || !bvh->leaves || !bvh->first_global) {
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
    if (bvh->nodes8) {
        st = uvt__bvh8_collapse(&cx, bin.n_nodes);
        if (st != UVT_OK) {
            uvt__bvh_binary_free(&bin);
            uvt__bvh_free(bvh);
            return st;
        }
        bvh->nodes8 = (uvt__bvh8_node *)shrink(bvh->nodes8, bvh->n_nodes, n_wide_max, node_size);
    } else {
        collapse(&cx, 0, 0);
        bvh->nodes = (uvt__bvh4_node *)shrink(bvh->nodes, bvh->n_nodes, n_wide_max, node_size);
    }
    bvh->tri4 = (uvt__bvh_tri4 *)shrink(bvh->tri4, bvh->n_tri4, n_tri4_max, sizeof *bvh->tri4);
    bvh->quads = (uvt__bvh_quad *)shrink(bvh->quads, bvh->n_quads, n, sizeof *bvh->quads);
    bvh->leaves = (uvt__bvh_leaf *)shrink(bvh->leaves, bvh->n_mixed, bin.n_leaves, sizeof *bvh->leaves);
    bvh->max_depth = cx.max_depth;
    bvh->n_leaves = bin.n_leaves;
    bvh->n_prims = n;
    bvh->binary_depth = bin.max_depth;
    bvh->scale = (uvt_real)bin.scale;
    uvt__bvh_binary_free(&bin);
    bvh->bytes = bvh->n_nodes * node_size + bvh->n_tri4 * sizeof *bvh->tri4 +
                 bvh->n_quads * sizeof *bvh->quads + bvh->n_mixed * sizeof *bvh->leaves + b_first;
    return UVT_OK;
}

void uvt__bvh_free(uvt__bvh *bvh)
{
    if (!bvh) return;
    free(bvh->nodes);
    free(bvh->nodes8);
    free(bvh->tri4);
    free(bvh->quads);
    free(bvh->leaves);
    free(bvh->first_global);
    memset(bvh, 0, sizeof *bvh);
}
