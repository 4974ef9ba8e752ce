/* bvh8.c - step 2 of the build for the AVX2 path: the binary SAH tree of
 * bvh_build.c collapsed into 8-wide nodes (uvt__bvh8_node, bvh.h), which
 * bvh_traverse_avx2.c tests eight boxes to a __m256. The leaves are those
 * of the 4-wide collapse (bvh.c, uvt__bvh_leaf_word: the same packets,
 * quads and words), so the leaf tests are shared; only the inner nodes
 * differ. Built instead of the 4-wide tree, never beside it (bvh.c).
 *
 * Which binary nodes become wide nodes. The 4-wide collapse's greedy rule
 * (open the inner child of largest area until the node is full) leaves
 * 8-wide nodes half empty: each small inner child it did not open becomes
 * a node of its own with two or three children. Measured on Spot (5856
 * triangles, 1362 leaves): 517 nodes, 45 % of the slots used, 68.8 bytes
 * per face in float, 113.0 in double (over the 64 / 112 budget), and more
 * instructions per primary ray than the 4-wide tree (774 against 732).
 * Instead the choice is made by dynamic programming over the binary tree
 * (Ylitie, Karras, Laine, "Efficient Incoherent Ray Traversal on GPUs
 * Through Compressed Wide BVHs", HPG 2017, section 4, without their leaf
 * merging: the leaves stay as built). A ray tests a wide node when it
 * enters the node's box, so the expected number of node tests is, up to a
 * constant, the sum of the surface areas of the binary nodes that become
 * wide nodes; the leaf tests do not depend on the choice. For a binary
 * node n and i = 1..8 slots let
 *     S(n, i) = the least sum of areas below n when n's subtree fills at
 *               most i slots of its parent (0 for a leaf: one slot),
 *     N(n)    = A(n) + D(n, 8): n made a wide node of its own,
 *     D(n, j) = min over k = 1..j-1 of S(left, k) + S(right, j - k):
 *               n opened, its children sharing j slots,
 * with S(n, 1) = N(n) and S(n, i) = min(N(n), D(n, i)). The root is a
 * wide node; the tree is then written top down from the recorded choices.
 * Ties open rather than make a node (fewer nodes). Cost: 9 choice bytes
 * per binary node during the build (freed before the build returns), the
 * costs of one path on the stack, and about 30 additions and comparisons
 * a node. */
#include <math.h>
#include <stdlib.h>

#include "bvh.h"

/* The choices of the dynamic program for one binary node: split[j - 1]
 * (j = 2..8) the k of D(n, j)'s minimum, open bit i - 1 set when
 * S(n, i) = D(n, i) (opened) rather than N(n). */
typedef struct dp_choice {
    unsigned char split[8];
    unsigned char open;
} dp_choice;

typedef struct dp_ctx {
    uvt__bvh_collapse_ctx *cx;
    const dp_choice *ch;
} dp_ctx;

/* A box's area as the program reads it: half_area's 0 for an empty box,
 * and no NaN (an infinite box, from coordinates beyond float's range,
 * can give inf * 0) or inf: at most 1e290, so a sum over the at most 2^28
 * nodes stays finite and comparable. */
static double dp_area(const float b[6])
{
    double a = uvt__bvh_half_area(b);
    return a < 1e290 ? a : 1e290;
}

static uint32_t write_node(const dp_ctx *dc, size_t bi, int depth);

/* Appends to kids[] the slots of binary node m's subtree given i slots. */
static void gather(const dp_ctx *dc, size_t m, int i, size_t *kids, int *nk)
{
    const uvt__bvh_node *bin = dc->cx->bin;
    if (bin[m].count > 0 || i == 1 || !(dc->ch[m].open >> (i - 1) & 1u)) {
        kids[(*nk)++] = m;
        return;
    }
    {
        int k = dc->ch[m].split[i - 1];
        gather(dc, m + 1, k, kids, nk);
        gather(dc, bin[m].offset, i - k, kids, nk);
    }
}

/* The wide node of binary node bi (a leaf only at the root), its children
 * in the binary tree's left-to-right order and its leaves written as they
 * are met, depth first, as in bvh.c. Unused slots get the empty box (low
 * +inf, high -inf) that no ray enters, and UVT__BVH4_EMPTY. */
static uint32_t write_node(const dp_ctx *dc, size_t bi, int depth)
{
    uvt__bvh_collapse_ctx *cx = dc->cx;
    const uvt__bvh_node *bin = cx->bin;
    uvt__bvh8_node *out = cx->bvh->nodes8 + cx->bvh->n_nodes;
    size_t kids[8], idx = cx->bvh->n_nodes++;
    int nk = 0, i, k;
    if (depth > cx->max_depth) cx->max_depth = depth;
    if (bin[bi].count > 0) {
        kids[nk++] = bi;
    } else {
        int s = dc->ch[bi].split[7];
        gather(dc, bi + 1, s, kids, &nk);
        gather(dc, bin[bi].offset, 8 - s, kids, &nk);
    }
    for (i = 0; i < nk; i++) {
        const float *box = bin[kids[i]].box;
        for (k = 0; k < 6; k++) out->b[k][i] = box[k];
        out->child[i] = bin[kids[i]].count > 0 ? uvt__bvh_leaf_word(cx, kids[i])
                                               : write_node(dc, kids[i], depth + 1);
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

/* S(n, 1..8) of binary node n into s[0..7] (a leaf: 0), and the choices
 * of n's subtree into ch[], children first. Recursive, so the costs live
 * on the stack along one path (the tree is at most UVT__BVH_STACK deep,
 * bvh.h) rather than in an array of 64 bytes per binary node: that array
 * (368 KB for Spot's quads) came fresh from the kernel at every build,
 * and its page faults cost Spot's quads 0.7 ms a build, more than the
 * rest of the collapse (perf stat: 26776 page faults for 101 builds
 * against 1103 for the 4-wide collapse). */
static void dp_costs(const uvt__bvh_node *bin, size_t n, double s[8], dp_choice *ch)
{
    double sl[8], sr[8], d[9], node;
    int i, j, k;
    if (bin[n].count > 0) {
        for (i = 0; i < 8; i++) s[i] = 0;
        return;
    }
    dp_costs(bin, n + 1, sl, ch);
    dp_costs(bin, bin[n].offset, sr, ch);
    /* No branch on the costs (a comparison of two sums is a coin toss
     * for the branch predictor): selects, the same choices. */
    for (j = 2; j <= 8; j++) {
        double best = sl[0] + sr[j - 2];
        int best_k = 1;
        for (k = 2; k < j; k++) {
            const double c = sl[k - 1] + sr[j - k - 1];
            const int lt = c < best;
            best_k = lt ? k : best_k;
            best = lt ? c : best;
        }
        d[j] = best;
        ch[n].split[j - 1] = (unsigned char)best_k;
    }
    node = dp_area(bin[n].box) + d[8];
    s[0] = node;
    for (i = 2; i <= 8; i++) {
        const unsigned le = d[i] <= node;
        s[i - 1] = le ? d[i] : node;
        ch[n].open = (unsigned char)(ch[n].open | le << (i - 1));
    }
}

uvt_status uvt__bvh8_collapse(uvt__bvh_collapse_ctx *cx, size_t n_bin)
{
    dp_choice *ch = (dp_choice *)calloc(n_bin, sizeof *ch);
    dp_ctx dc;
    double s[8];
    if (!ch) return UVT_ERR_NOMEM;
    dp_costs(cx->bin, 0, s, ch);
    dc.cx = cx;
    dc.ch = ch;
    (void)write_node(&dc, 0, 0);
    free(ch);
    return UVT_OK;
}
