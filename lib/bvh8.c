/* bvh8.c - step 2 of the build for the AVX2 path: the binary SAH tree of
 * bvh_build.c collapsed into 8-wide nodes (uvt__bvh8_node, bvh.h), which
 * bvh_traverse_avx2.c tests eight boxes to a __m256. The leaves are those
 * of the 4-wide collapse (bvh.c, uvt__bvh_leaf_word: the same packets,
 * quads and words), so the leaf tests are shared; only the inner nodes
 * differ. Built instead of the 4-wide tree, never beside it (bvh.c).
 */
#include <math.h>

#include "bvh.h"

/* Wide node from binary node bi (a leaf only at the root), as bvh.c's
 * collapse with eight slots: start from bi's two children and open the
 * inner child of largest surface area until there are eight or only
 * leaves are left. Children keep the binary tree's left-to-right order and
 * leaves are written as they are met, depth first, as in bvh.c, so a tree
 * with at most eight leaves is one node. Unused slots get the empty box
 * (low +inf, high -inf) that no ray enters, and UVT__BVH4_EMPTY. */
uint32_t uvt__bvh8_collapse(uvt__bvh_collapse_ctx *cx, size_t bi, int depth)
{
    const uvt__bvh_node *bin = cx->bin;
    uvt__bvh8_node *out = cx->bvh->nodes8 + cx->bvh->n_nodes;
    size_t kids[8], idx = cx->bvh->n_nodes++;
    double area[8]; /* uvt__bvh_half_area of an inner kid, -1 for a leaf */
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
    while (nk < 8) {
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
        for (k = 0; k < 6; k++) out->b[k][i] = box[k];
        out->child[i] = bin[kids[i]].count > 0 ? uvt__bvh_leaf_word(cx, kids[i])
                                               : uvt__bvh8_collapse(cx, kids[i], depth + 1);
    }
    for (; i < 8; i++) {
        for (k = 0; k < 3; k++) {
            out->b[k][i] = INFINITY;
            out->b[3 + k][i] = -INFINITY;
        }
        out->child[i] = UVT__BVH4_EMPTY;
    }
    return (uint32_t)idx;
}
