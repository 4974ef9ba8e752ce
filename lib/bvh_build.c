/* bvh_build.c - step 1 of the BVH build (bvh.h): the binary tree by the
 * binned surface area heuristic over every face of a scene. Step 2, the
 * collapse into 4-wide nodes and the copy of the faces' corners, is in
 * bvh.c, which calls uvt__bvh_build_binary().
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "internal.h"

/* ---- build -------------------------------------------------------------- */

/* A primitive during the build: its reference, bounds and centroid. */
typedef struct build_item {
    uvt__bvh_prim prim;
    double lo[3], hi[3], c[3];
    double cost; /* of its test: 1 (triangle) or UVT__BVH_QUAD_COST */
} build_item;

typedef struct build_ctx {
    build_item *items;
    uvt__bvh_node *nodes;
    size_t n_nodes, n_leaves;
    int max_depth;
} build_ctx;

/* The largest float <= x (the smallest >= x for round_up), saturating. */
static float round_down(double x)
{
    float f;
    if (x > FLT_MAX) return FLT_MAX;
    if (x < -FLT_MAX) return -INFINITY;
    f = (float)x;
    if ((double)f > x) f = nextafterf(f, -INFINITY);
    return f;
}

static float round_up(double x)
{
    float f;
    if (x < -FLT_MAX) return -FLT_MAX;
    if (x > FLT_MAX) return INFINITY;
    f = (float)x;
    if ((double)f < x) f = nextafterf(f, INFINITY);
    return f;
}

/* Half the surface area of a box (the SAH only uses ratios). */
static double half_area(const double lo[3], const double hi[3])
{
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0)) return 0;
    return dx * dy + dy * dz + dz * dx;
}

static void box_empty(double lo[3], double hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
}

static void box_grow(double lo[3], double hi[3], const double plo[3], const double phi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        if (plo[k] < lo[k]) lo[k] = plo[k];
        if (phi[k] > hi[k]) hi[k] = phi[k];
    }
}

/* Bin of centroid coordinate c on [cmin, cmin + extent): the same formula is
 * used for counting and for partitioning, so they always agree. */
static int bin_of(double c, double cmin, double k)
{
    int b = (int)((c - cmin) * k);
    if (b < 0) b = 0;
    if (b > UVT__BVH_BINS - 1) b = UVT__BVH_BINS - 1;
    return b;
}

/* Orders items by centroid along axis, ties by global index: a strict
 * total order, so the median split is deterministic. */
static bool item_less(const build_item *a, const build_item *b, int axis)
{
    if (a->c[axis] != b->c[axis]) return a->c[axis] < b->c[axis];
    return a->prim.global < b->prim.global;
}

static void item_swap(build_item *a, build_item *b)
{
    build_item t = *a;
    *a = *b;
    *b = t;
}

/* Quickselect: afterwards items[k] is the k-th smallest and everything
 * before it is smaller (Hoare 1961, "Algorithm 65: Find"). */
static void select_kth(build_item *items, size_t n, size_t k, int axis)
{
    size_t lo = 0, hi = n - 1;
    while (hi > lo) {
        size_t mid = lo + (hi - lo) / 2, i, store;
        /* Median of three as the pivot, moved to hi. */
        if (item_less(&items[mid], &items[lo], axis)) item_swap(&items[mid], &items[lo]);
        if (item_less(&items[hi], &items[lo], axis)) item_swap(&items[hi], &items[lo]);
        if (item_less(&items[mid], &items[hi], axis)) item_swap(&items[mid], &items[hi]);
        store = lo;
        for (i = lo; i < hi; i++)
            if (item_less(&items[i], &items[hi], axis)) item_swap(&items[i], &items[store++]);
        item_swap(&items[store], &items[hi]);
        if (store == k) return;
        if (store < k) lo = store + 1;
        else hi = store - 1;
    }
}

static void make_leaf(build_ctx *ctx, size_t node, size_t begin, size_t end)
{
    ctx->nodes[node].offset = (uint32_t)begin;
    ctx->nodes[node].count = (uint32_t)(end - begin);
    ctx->n_leaves++;
}

static void build_node(build_ctx *ctx, size_t begin, size_t end, int depth)
{
    size_t node = ctx->n_nodes++, n = end - begin, i, mid = 0;
    double lo[3], hi[3], clo[3], chi[3], total = 0;
    int k, best_axis = -1, best_plane = 0;
    bool split = false;

    if (depth > ctx->max_depth) ctx->max_depth = depth;
    box_empty(lo, hi);
    box_empty(clo, chi);
    for (i = begin; i < end; i++) {
        box_grow(lo, hi, ctx->items[i].lo, ctx->items[i].hi);
        box_grow(clo, chi, ctx->items[i].c, ctx->items[i].c);
        total += ctx->items[i].cost;
    }
    for (k = 0; k < 3; k++) {
        ctx->nodes[node].box[k] = round_down(lo[k]);
        ctx->nodes[node].box[3 + k] = round_up(hi[k]);
    }
    ctx->nodes[node].count = 0;
    ctx->nodes[node].offset = 0;

    if (n <= 1) {
        make_leaf(ctx, node, begin, end);
        return;
    }

    if (depth < UVT__BVH_SAH_DEPTH) {
        /* Binned SAH (Wald 2007): per axis, count primitives and grow boxes
         * in 16 bins of centroid position, then sweep the 15 planes between
         * bins. Cost of a split = 1 + (A_L N_L + A_R N_R) / A, of a leaf N. */
        double parent = half_area(lo, hi), best_cost = total;
        for (k = 0; k < 3; k++) {
            double extent = chi[k] - clo[k], scale, blo[UVT__BVH_BINS][3], bhi[UVT__BVH_BINS][3];
            double rlo[3], rhi[3], right_area[UVT__BVH_BINS];
            size_t count[UVT__BVH_BINS], right_n[UVT__BVH_BINS], left_n = 0;
            double wsum[UVT__BVH_BINS], right_w[UVT__BVH_BINS], left_w = 0;
            double llo[3], lhi[3];
            int b;
            if (!(extent > 0)) continue;
            scale = UVT__BVH_BINS * (1 - 1e-9) / extent;
            for (b = 0; b < UVT__BVH_BINS; b++) {
                count[b] = 0;
                wsum[b] = 0;
                box_empty(blo[b], bhi[b]);
            }
            for (i = begin; i < end; i++) {
                b = bin_of(ctx->items[i].c[k], clo[k], scale);
                count[b]++;
                wsum[b] += ctx->items[i].cost;
                box_grow(blo[b], bhi[b], ctx->items[i].lo, ctx->items[i].hi);
            }
            /* right_area[b], right_n[b]: everything in bins b .. BINS-1. */
            box_empty(rlo, rhi);
            {
                size_t rn = 0;
                double rw = 0;
                for (b = UVT__BVH_BINS - 1; b >= 1; b--) {
                    box_grow(rlo, rhi, blo[b], bhi[b]);
                    rn += count[b];
                    rw += wsum[b];
                    right_w[b] = rw;
                    right_area[b] = half_area(rlo, rhi);
                    right_n[b] = rn;
                }
            }
            box_empty(llo, lhi);
            for (b = 1; b < UVT__BVH_BINS; b++) {
                double cost;
                box_grow(llo, lhi, blo[b - 1], bhi[b - 1]);
                left_n += count[b - 1];
                left_w += wsum[b - 1];
                if (left_n == 0 || right_n[b] == 0) continue;
                /* flat boxes (parent = 0): any split that separates is fine */
                cost = parent > 0 ? UVT__BVH_TRAVERSE_COST + (half_area(llo, lhi) * left_w +
                                                              right_area[b] * right_w[b]) /
                                                                 parent
                                  : UVT__BVH_TRAVERSE_COST + total;
                if (cost < best_cost || (best_axis < 0 && n > UVT__BVH_MAX_LEAF)) {
                    best_cost = cost;
                    best_axis = k;
                    best_plane = b;
                }
            }
        }
        if (best_axis >= 0 && (best_cost < total || n > UVT__BVH_MAX_LEAF)) {
            double scale = UVT__BVH_BINS * (1 - 1e-9) / (chi[best_axis] - clo[best_axis]);
            size_t l = begin, r = end;
            while (l < r) {
                if (bin_of(ctx->items[l].c[best_axis], clo[best_axis], scale) < best_plane) {
                    l++;
                } else {
                    r--;
                    item_swap(&ctx->items[l], &ctx->items[r]);
                }
            }
            mid = l;
            split = mid > begin && mid < end;
        }
    }
    if (!split) {
        if (n <= UVT__BVH_MAX_LEAF) {
            make_leaf(ctx, node, begin, end);
            return;
        }
        /* Object median along the widest centroid axis: halves the count,
         * so the depth stays below UVT__BVH_SAH_DEPTH + log2(n). */
        k = 0;
        if (chi[1] - clo[1] > chi[k] - clo[k]) k = 1;
        if (chi[2] - clo[2] > chi[k] - clo[k]) k = 2;
        mid = begin + n / 2;
        select_kth(ctx->items + begin, n, n / 2, k);
    }
    build_node(ctx, begin, mid, depth + 1);
    ctx->nodes[node].offset = (uint32_t)ctx->n_nodes;
    build_node(ctx, mid, end, depth + 1);
}

uvt_status uvt__bvh_build_binary(const uvt_scene *scene, const size_t *first_global, size_t n,
                                 uvt__bvh_binary *out)
{
    size_t m, f, i, b_items, b_nodes, b_prims;
    build_ctx ctx;
    double scale = 0;

    memset(out, 0, sizeof *out);
    if (n == 0) return UVT_OK;
    /* Every byte count checked for overflow (a 32-bit size_t runs out first). */
    if (!uvt__mul_size(n, sizeof *ctx.items, &b_items) ||
        !uvt__mul_size(2 * n - 1, sizeof *ctx.nodes, &b_nodes) ||
        !uvt__mul_size(n, sizeof *out->prims, &b_prims))
        return UVT_ERR_LIMIT;
    ctx.items = (build_item *)malloc(b_items);
    ctx.nodes = (uvt__bvh_node *)malloc(b_nodes);
    out->prims = (uvt__bvh_prim *)malloc(b_prims);
    if (!ctx.items || !ctx.nodes || !out->prims) {
        free(ctx.items);
        free(ctx.nodes);
        free(out->prims);
        out->prims = NULL;
        return UVT_ERR_NOMEM;
    }
    ctx.n_nodes = ctx.n_leaves = 0;
    ctx.max_depth = 0;

    i = 0;
    for (m = 0; m < scene->n_meshes; m++) {
        const uvt_mesh *mesh = &scene->meshes[m];
        for (f = 0; f < mesh->n_faces; f++, i++) {
            const uvt_face *face = &mesh->faces[f];
            build_item *it = &ctx.items[i];
            int v, k;
            it->prim.mesh = (uint32_t)m;
            it->prim.face = (uint32_t)f;
            it->prim.global = (uint32_t)(first_global[m] + f);
            box_empty(it->lo, it->hi);
            for (v = 0; v < face->n; v++) {
                uvt_vec3 p = mesh->positions[face->v[v]];
                double c[3];
                c[0] = p.x;
                c[1] = p.y;
                c[2] = p.z;
                box_grow(it->lo, it->hi, c, c);
                for (k = 0; k < 3; k++)
                    if (fabs(c[k]) > scale) scale = fabs(c[k]);
            }
            for (k = 0; k < 3; k++) it->c[k] = 0.5 * it->lo[k] + 0.5 * it->hi[k];
            it->cost = face->n == 4 ? UVT__BVH_QUAD_COST : 1;
        }
    }

    build_node(&ctx, 0, n, 0);

    for (i = 0; i < n; i++) out->prims[i] = ctx.items[i].prim;
    free(ctx.items);
    out->nodes = ctx.nodes;
    out->n_nodes = ctx.n_nodes;
    out->n_leaves = ctx.n_leaves;
    out->max_depth = ctx.max_depth;
    out->scale = scale;
    return UVT_OK;
}

void uvt__bvh_binary_free(uvt__bvh_binary *bin)
{
    if (!bin) return;
    free(bin->nodes);
    free(bin->prims);
    memset(bin, 0, sizeof *bin);
}
