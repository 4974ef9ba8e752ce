/* bvh_build.c - step 1 of the BVH build (bvh.h): the binary tree by the
 * binned surface area heuristic over every face of a scene. Step 2, the
 * collapse into 4-wide nodes and the copy of the faces' corners, is in
 * bvh.c, which calls uvt__bvh_build_binary().
 *
 * How the build spends its time, and what keeps it short.
 *  - A face is a 32-byte build item: its box in float, already rounded
 *    outward from the uvt_real corners (round_down / round_up below), its
 *    number and whether it is a quad. The union of such boxes is exact in
 *    float (a minimum or maximum of floats is one of them), and rounding
 *    is monotonic, so a node's box is the same float box as rounding the
 *    node's exact uvt_real bounds outward: it still contains every corner.
 *    The centroid is the float midpoint 0.5 lo + 0.5 hi (no overflow: each
 *    half is at most FLT_MAX / 2), used only to choose splits.
 *  - One pass over a node's items bins all three axes at once (Wald 2007
 *    bins one axis at a time in the description; the counts are the
 *    same). A bin holds a float box and two counts (faces, quads), so the
 *    SAH weight, faces + (UVT__BVH_QUAD_COST - 1) quads, is exact and
 *    does not depend on the order the items are visited in.
 *  - The sweep visits only the bins that hold faces, and a node of two
 *    faces (1201 of the 2875 inner nodes of Spot's quads, whose SAH wants
 *    nearly one quad per leaf) is split without bins (pair_split); both
 *    give the bits of the sweep over every plane (sah_split says why).
 *  - The chosen split partitions the items in place, in the order of a
 *    two-sided scan, and the children's boxes and weights come from the
 *    bins' sweep; the children's centroid bounds are grown after the
 *    partition. No node rereads its items to find its own bounds.
 *  - Few branches on the data. On Spot's quads the build's time followed
 *    its mispredicted branches as much as its instructions (the partition
 *    below without a branch: 8.40 M -> 8.61 M instructions in float, but
 *    976-1012 -> 851-856 us): the side of an item in the partition,
 *    whether a plane beats the best, whether a bin is empty, whether a
 *    coordinate rounds down. Each is arithmetic now (masks, the MINSD /
 *    MAXSD forms, a listed partition), with the same bits. Binary build
 *    of Spot's quads, one thread, before and after these changes
 *    (callgrind: instructions, mispredicted branches of its simulation;
 *    CPU time, median of 400 builds): float 11.03 M, 70.2 k, 1233-1255 us
 *    -> 8.77 M, 45.4 k, 844-846 us; double 11.41 M, 83.8 k, 1394-1421 us
 *    -> 9.12 M, 46.0 k, 870-894 us.
 *  - Threads: a node of at least UVT__BVH_PAR_MIN faces, when more than
 *    one thread is left to it, builds its second subtree on a new thread
 *    (pthreads) into a node array of its own, and appends it after the
 *    first subtree, adding the first subtree's size to the second's child
 *    links. Every split depends only on the items of its node, in the
 *    order the (sequential) partition of its parent left them, so the
 *    nodes and the leaf order are the same bytes for any thread count. A
 *    thread that cannot be started (or memory for its array) means the
 *    subtree is built on the calling thread: the same result, later.
 *  The face boxes of the first pass are computed by up to the same
 *  threads, over fixed slices of the faces (again the same bytes).
 */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bvh.h"
#include "internal.h"

/* A face during the build (32 bytes): its float box rounded outward,
 * its index in scene order (0 .. n - 1) and 1 for a quad, 0 otherwise. */
typedef struct build_item {
    float lo[3];
    uint32_t id;
    float hi[3];
    uint32_t quad;
} build_item;

/* Four float lanes: SSE2 registers where bvh.h enables them, else a
 * struct. Every operation gives the same bits in both: min(a, b) is
 * a < b ? a : b and max(a, b) is a > b ? a : b per lane (what MINPS and
 * MAXPS do, NaN and signed zeros included), +, - and * are single IEEE
 * operations (no contraction), and truncation is only applied to lanes
 * already clamped to 0 .. UVT__BVH_BINS - 1. Lane 3 is unused. */
#if UVT__BVH_SSE
typedef __m128 v4f;
/* The three coordinates of an item's corner, lane 3 (the item's id or
 * quad flag, denormal as a float: slow in arithmetic) cleared. */
static v4f v4_item(const float *p)
{
    const __m128 keep3 = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    return _mm_and_ps(_mm_loadu_ps(p), keep3);
}
static v4f v4_set(float x) { return _mm_set1_ps(x); }
static v4f v4_min(v4f a, v4f b) { return _mm_min_ps(a, b); }
static v4f v4_max(v4f a, v4f b) { return _mm_max_ps(a, b); }
static v4f v4_add(v4f a, v4f b) { return _mm_add_ps(a, b); }
static v4f v4_sub(v4f a, v4f b) { return _mm_sub_ps(a, b); }
static v4f v4_mul(v4f a, v4f b) { return _mm_mul_ps(a, b); }
static void v4_get(v4f a, float out[4]) { _mm_storeu_ps(out, a); }
static v4f v4_of(const float in[4]) { return _mm_loadu_ps(in); }
static void v4_trunc(v4f a, int out[4]) { _mm_storeu_si128((__m128i *)(void *)out, _mm_cvttps_epi32(a)); }
#else
typedef struct v4f {
    float f[4];
} v4f;
/* the three coordinates of an item's corner; lane 3 = 0 */
static v4f v4_item(const float *p)
{
    v4f r;
    r.f[0] = p[0];
    r.f[1] = p[1];
    r.f[2] = p[2];
    r.f[3] = 0;
    return r;
}
static v4f v4_set(float x)
{
    v4f r;
    int k;
    for (k = 0; k < 4; k++) r.f[k] = x;
    return r;
}
static v4f v4_min(v4f a, v4f b)
{
    int k;
    for (k = 0; k < 4; k++) a.f[k] = a.f[k] < b.f[k] ? a.f[k] : b.f[k];
    return a;
}
static v4f v4_max(v4f a, v4f b)
{
    int k;
    for (k = 0; k < 4; k++) a.f[k] = a.f[k] > b.f[k] ? a.f[k] : b.f[k];
    return a;
}
static v4f v4_add(v4f a, v4f b)
{
    int k;
    for (k = 0; k < 4; k++) a.f[k] = a.f[k] + b.f[k];
    return a;
}
static v4f v4_sub(v4f a, v4f b)
{
    int k;
    for (k = 0; k < 4; k++) a.f[k] = a.f[k] - b.f[k];
    return a;
}
static v4f v4_mul(v4f a, v4f b)
{
    int k;
    for (k = 0; k < 4; k++) a.f[k] = a.f[k] * b.f[k];
    return a;
}
static void v4_get(v4f a, float out[4]) { memcpy(out, a.f, sizeof a.f); }
static v4f v4_of(const float in[4])
{
    v4f r;
    memcpy(r.f, in, sizeof r.f);
    return r;
}
static void v4_trunc(v4f a, int out[4])
{
    int k;
    for (k = 0; k < 4; k++) out[k] = (int)a.f[k];
}
#endif

typedef struct box3 {
    v4f lo, hi;
} box3;

/* A node's faces as its parent's split found them: their box, their
 * centroids' box, how many faces and how many of them quads. */
typedef struct range_info {
    box3 box, cbox;
    size_t n, nq;
} range_info;

/* A bin of one axis (32 bytes). */
typedef struct sah_bin {
    box3 box;
    uint32_t n, nq;
} sah_bin;

/* One builder: the shared items, its own node array, and how many
 * threads it may use (itself included). */
typedef struct build_task {
    build_item *items;
    uint32_t *scratch; /* one per face of the task's range: sah_split's partition */
    uvt__bvh_node *nodes;
    size_t n_nodes, n_leaves;
    int max_depth, threads;
    /* a subtree handed to a new thread */
    size_t begin, end;
    int depth;
    range_info info;
} build_task;

/* Limits on thread use: a subtree of fewer faces than UVT__BVH_PAR_MIN is
 * built on the thread that reached it (starting a thread takes some tens
 * of microseconds, a subtree of 4096 faces about 1.5 ms of one core:
 * tests/bench/bench_build.cpp, Spot's 5856 triangles in 2.5 ms), and at
 * most UVT__BVH_MAX_THREADS threads are used. */
#define UVT__BVH_PAR_MIN 4096
#define UVT__BVH_MAX_THREADS 64

/* f, or if go is 1 nextafterf(f, -INFINITY) (step_down) or nextafterf(f,
 * INFINITY) (step_up), for a finite f, by one step of its bits: a libm
 * call per coordinate that is not a float took 262 k of the double
 * build's 11.4 M instructions on Spot's quads, and whether to step is a
 * coin toss there (8.4 k of its 71 k mispredicted branches, callgrind's
 * branch simulation), so it is arithmetic. Zero (either sign) steps to
 * the smallest subnormal of the direction's sign; otherwise the bits move
 * away from zero or towards it (-0 from the smallest negative subnormal
 * upwards, as nextafterf gives). */
static float step_down(float f, uint32_t go)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    if (f == 0) {
        if (go) u = 0x80000001u;
    } else
        u += (0u - go) & ((u >> 31) * 2u - 1u); /* - go for f > 0, + go for f < 0 */
    memcpy(&f, &u, sizeof f);
    return f;
}

static float step_up(float f, uint32_t go)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    if (f == 0) {
        if (go) u = 1;
    } else
        u += (0u - go) & (1u - (u >> 31) * 2u); /* + go for f > 0, - go for f < 0 */
    memcpy(&f, &u, sizeof f);
    return f;
}

/* The largest float <= x (the smallest >= x for round_up), saturating. */
static float round_down(double x)
{
    float f;
    if (x > FLT_MAX) return FLT_MAX;
    if (x < -FLT_MAX) return -INFINITY;
    f = (float)x; /* finite: x is in [-FLT_MAX, FLT_MAX] (or NaN: kept) */
    return step_down(f, (double)f > x);
}

static float round_up(double x)
{
    float f;
    if (x < -FLT_MAX) return -FLT_MAX;
    if (x > FLT_MAX) return INFINITY;
    f = (float)x;
    return step_up(f, (double)f < x);
}

/* Half the surface area of a box scaled by s per axis (the SAH only uses
 * ratios of areas, so s = 1 / the parent's largest extent keeps them in
 * [0, 3] whatever the scene's scale: no overflow in float). */
static float rel_area(const box3 *b, v4f s)
{
    float d[4];
    v4_get(v4_mul(v4_sub(b->hi, b->lo), s), d);
    return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

static void box_empty(box3 *b)
{
    b->lo = v4_set(INFINITY);
    b->hi = v4_set(-INFINITY);
}

static void box_grow(box3 *b, v4f lo, v4f hi)
{
    b->lo = v4_min(lo, b->lo);
    b->hi = v4_max(hi, b->hi);
}

static void box_add(box3 *b, const box3 *c) { box_grow(b, c->lo, c->hi); }

/* An item's centroid: 0.5 lo + 0.5 hi per lane. */
static v4f centroid(const build_item *it)
{
    v4f half = v4_set(0.5f);
    return v4_add(v4_mul(v4_item(it->lo), half), v4_mul(v4_item(it->hi), half));
}

/* Bin numbers of centroid c on each axis, given the node's lowest centroid
 * cmin and scale = bins / extent per axis: clamped to 0 .. nb - 1 before
 * truncation (NaN, from a face with a corner at infinity, goes to 0). The
 * same formula is used for counting and for partitioning, so they always
 * agree. */
static void bins_of(v4f c, v4f cmin, v4f scale, v4f top, int out[4])
{
    v4f x = v4_mul(v4_sub(c, cmin), scale);
    x = v4_min(v4_max(x, v4_set(0)), top);
    v4_trunc(x, out);
}

/* The SAH weight of n faces of which nq are quads. */
static double weight(size_t n, size_t nq)
{
    return (double)(n - nq) + UVT__BVH_QUAD_COST * (double)nq;
}

static void info_of(const build_item *items, size_t begin, size_t end, range_info *info)
{
    size_t i;
    box_empty(&info->box);
    box_empty(&info->cbox);
    info->n = end - begin;
    info->nq = 0;
    for (i = begin; i < end; i++) {
        v4f c = centroid(&items[i]);
        box_grow(&info->box, v4_item(items[i].lo), v4_item(items[i].hi));
        box_grow(&info->cbox, c, c);
        info->nq += items[i].quad;
    }
}

/* Orders items by centroid along axis, ties by index: a strict total
 * order, so the median split is deterministic. */
static bool item_less(const build_item *a, const build_item *b, int axis)
{
    float ca = 0.5f * a->lo[axis] + 0.5f * a->hi[axis], cb = 0.5f * b->lo[axis] + 0.5f * b->hi[axis];
    if (ca != cb) return ca < cb;
    return a->id < b->id;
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

/* weight() of a bin's counts: the same value (every count is exact in a
 * double), without the conversions of 64-bit unsigned integers. */
static double bin_weight(uint32_t n, uint32_t nq)
{
    return (double)(n - nq) + UVT__BVH_QUAD_COST * (double)nq;
}

/* sah_split of a node of two faces a = items[begin], b = items[begin + 1]
 * (1201 of the 2875 inner nodes of Spot's quads: the SAH wants nearly one
 * quad per leaf), without bins. With nb = 2, an axis whose scale sc[k] is
 * > 0 has two distinct centroids (a NaN centroid does not enter the
 * centroid box, which then has extent 0): the lower one is in bin 0 (its
 * x is 0, or NaN = 0 * inf, clamped to 0), the other in bin 1 (x =
 * extent * (2 (1 - 1e-6) / extent), within a few ulps of 1.999998, or inf
 * where the scale overflows; an extent that overflows makes the scale 0,
 * an axis not considered).
 * Every such axis offers the one plane between the two faces, at the same
 * cost (the same two boxes and weights; a + b = b + a), so the sweep takes
 * the first such axis or none, and its partition puts the lower face
 * first (swapping the two if needed). The boxes are grown from empty as
 * the bins are. The same bits as the sweep: the trees are the same bytes
 * (tests/test_bvh_build.c prints their hashes). */
static size_t pair_split(build_item *items, size_t begin, const range_info *info, const float sc[4], v4f rel,
                         double parent, double total, range_info *left, range_info *right)
{
    const build_item *a, *b;
    float ca[4], cb[4];
    double cost;
    int k;
    for (k = 0; k < 3 && !(sc[k] > 0); k++) continue;
    if (k == 3) return begin;
    v4_get(centroid(&items[begin]), ca);
    v4_get(centroid(&items[begin + 1]), cb);
    a = &items[begin];
    b = &items[begin + 1];
    if (!(ca[k] < cb[k])) {
        a = &items[begin + 1];
        b = &items[begin];
    }
    box_empty(&left->box);
    box_grow(&left->box, v4_item(a->lo), v4_item(a->hi));
    box_empty(&right->box);
    box_grow(&right->box, v4_item(b->lo), v4_item(b->hi));
    cost = parent > 0 ? UVT__BVH_TRAVERSE_COST + ((double)rel_area(&left->box, rel) * bin_weight(1, a->quad) +
                                                  (double)rel_area(&right->box, rel) * bin_weight(1, b->quad)) /
                                                     parent
                      : UVT__BVH_TRAVERSE_COST + total;
    if (!(cost < total || info->n > UVT__BVH_MAX_LEAF)) return begin;
    left->n = right->n = 1;
    left->nq = a->quad;
    right->nq = b->quad;
    box_empty(&left->cbox);
    box_empty(&right->cbox);
    {
        v4f c = centroid(a);
        box_grow(&left->cbox, c, c);
        c = centroid(b);
        box_grow(&right->cbox, c, c);
    }
    if (a != &items[begin]) item_swap(&items[begin], &items[begin + 1]);
    return begin + 1;
}

/* The binned SAH split of items[begin .. end - 1] (Wald 2007): count the
 * faces and grow boxes in nb bins of centroid position on all three axes
 * in one pass, then sweep the nb - 1 planes between bins. nb is
 * UVT__BVH_BINS, or the node's face count when that is smaller (a node of
 * 5 faces has at most 4 useful planes per axis; its 5 bins cost a third of
 * 16). Cost of a split = UVT__BVH_TRAVERSE_COST + (A_L W_L + A_R W_R) / A,
 * of a leaf W (W: the faces' test costs). If a split is taken (cheaper
 * than the leaf, or the node has more than UVT__BVH_MAX_LEAF faces),
 * partitions the items in place, fills the children's infos and returns
 * the index of the first right item; otherwise returns begin. */
static size_t sah_split(build_item *items, uint32_t *scratch, size_t begin, size_t end, const range_info *info,
                        range_info *left, range_info *right)
{
    sah_bin bins[3][UVT__BVH_BINS];
    box3 rbox[UVT__BVH_BINS], lb[UVT__BVH_BINS];
    size_t rn[UVT__BVH_BINS], rq[UVT__BVH_BINS];
    double wb[UVT__BVH_BINS], rw[UVT__BVH_BINS], parent, total = weight(info->n, info->nq), best_cost = total;
    float clo[4], chi[4], sc[4], ra[UVT__BVH_BINS], lo[4], hi[4], big;
    v4f scale, cmin = info->cbox.lo, top, rel;
    int k, b, nb = info->n < UVT__BVH_BINS ? (int)info->n : UVT__BVH_BINS, best_axis = -1, best_plane = 0;
    int ne[UVT__BVH_BINS]; /* the bins of one axis that hold faces */
    int forced = info->n > UVT__BVH_MAX_LEAF; /* a split must be taken */
    size_t i;

    v4_get(info->box.lo, lo);
    v4_get(info->box.hi, hi);
    big = hi[0] - lo[0];
    if (hi[1] - lo[1] > big) big = hi[1] - lo[1];
    if (hi[2] - lo[2] > big) big = hi[2] - lo[2];
    rel = v4_set(big >= FLT_MIN && big <= FLT_MAX ? 1 / big : 0);
    parent = rel_area(&info->box, rel);
    v4_get(info->cbox.lo, clo);
    v4_get(info->cbox.hi, chi);
    for (k = 0; k < 3; k++) {
        float extent = chi[k] - clo[k];
        sc[k] = extent > 0 ? (float)nb * (1 - 1e-6f) / extent : 0;
    }
    if (info->n == 2) return pair_split(items, begin, info, sc, rel, parent, total, left, right);
    for (k = 0; k < 3; k++)
        for (b = 0; b < nb; b++) {
            box_empty(&bins[k][b].box);
            bins[k][b].n = bins[k][b].nq = 0;
        }
    sc[3] = 0;
    scale = v4_of(sc);
    top = v4_set((float)(nb - 1));
    for (i = begin; i < end; i++) {
        const build_item *it = &items[i];
        v4f ilo = v4_item(it->lo), ihi = v4_item(it->hi);
        uint32_t q = it->quad;
        int bi[4];
        sah_bin *b0, *b1, *b2;
        bins_of(centroid(it), cmin, scale, top, bi);
        b0 = &bins[0][bi[0]];
        b1 = &bins[1][bi[1]];
        b2 = &bins[2][bi[2]];
        box_grow(&b0->box, ilo, ihi);
        box_grow(&b1->box, ilo, ihi);
        box_grow(&b2->box, ilo, ihi);
        b0->n++;
        b1->n++;
        b2->n++;
        b0->nq += q;
        b1->nq += q;
        b2->nq += q;
    }
    for (k = 0; k < 3; k++) {
        box3 lbox;
        double lw = 0;
        int m = 0, t, taken;
        if (!(sc[k] > 0)) continue;
        /* The sweep visits only the bins that hold faces (ne[0 .. m - 1]):
         * a plane after an empty bin separates the same faces as the plane
         * before that bin (equal boxes, counts and weights, so an equal
         * cost, never taken by the strict < below), or none (ln = 0). Adding
         * an empty bin changes no box (min and max with +-inf) and no
         * weight sum (+ 0), so the costs, the plane taken and the
         * children's boxes and counts are the bits of the sweep over every
         * plane. Empty, of the bins of the sweeps (after pair_split):
         * Spot's quads 10287 of 36870 (7509 of 23238 in nodes of fewer
         * than 16 faces), its triangles 26382 of 67213. */
        for (b = 0; b < nb; b++) {
            ne[m] = b; /* no branch: whether a small node's bin is empty is hard to predict */
            m += bins[k][b].n != 0;
        }
        if (m < 2) continue;
        for (t = 0; t < m; t++) wb[t] = bin_weight(bins[k][ne[t]].n, bins[k][ne[t]].nq);
        /* rbox, rn, rq, rw, ra [t]: everything in the bins ne[t .. m - 1],
         * summed from the top down as over every bin. */
        rbox[m - 1] = bins[k][ne[m - 1]].box;
        rn[m - 1] = bins[k][ne[m - 1]].n;
        rq[m - 1] = bins[k][ne[m - 1]].nq;
        rw[m - 1] = wb[m - 1];
        ra[m - 1] = rel_area(&rbox[m - 1], rel);
        for (t = m - 2; t >= 1; t--) {
            rbox[t] = rbox[t + 1];
            box_add(&rbox[t], &bins[k][ne[t]].box);
            rn[t] = rn[t + 1] + bins[k][ne[t]].n;
            rq[t] = rq[t + 1] + bins[k][ne[t]].nq;
            rw[t] = rw[t + 1] + wb[t];
            ra[t] = rel_area(&rbox[t], rel);
        }
        /* The plane taken is chosen without a branch on the cost (whether
         * a plane beats the best so far is a coin toss); lb[t] keeps the
         * left box of each plane for the children's infos. */
        box_empty(&lbox);
        taken = 0;
        for (t = 1; t < m; t++) {
            double cost;
            int better;
            box_add(&lbox, &bins[k][ne[t - 1]].box);
            lb[t] = lbox;
            lw += wb[t - 1];
            /* flat boxes (parent = 0): any split that separates is fine */
            cost = parent > 0 ? UVT__BVH_TRAVERSE_COST +
                                    ((double)rel_area(&lbox, rel) * lw + (double)ra[t] * rw[t]) / parent
                              : UVT__BVH_TRAVERSE_COST + total;
            if (forced && best_axis < 0 && taken == 0) {
                /* the first plane of a node too big for a leaf */
                best_cost = cost;
                taken = t;
            } else {
                /* cost < best_cost ? cost : best_cost is MINSD's form */
                better = cost < best_cost;
                best_cost = cost < best_cost ? cost : best_cost;
                taken += (t - taken) & -better;
            }
        }
        if (taken > 0) {
            best_axis = k;
            best_plane = ne[taken - 1] + 1;
            left->box = lb[taken];
            left->n = info->n - rn[taken]; /* every face is in one bin of each axis */
            left->nq = info->nq - rq[taken];
            right->box = rbox[taken];
            right->n = rn[taken];
            right->nq = rq[taken];
        }
    }
    if (best_axis < 0 || !(best_cost < total || info->n > UVT__BVH_MAX_LEAF)) return begin;

    /* Partition: items of bins < best_plane to the front, as the two-sided
     * scan (Hoare) would: it swaps the k-th right item before mid (the
     * first left->n positions) with the k-th left item counted from the
     * end, and nothing else, so the same order is made here without a
     * branch on which side an item is on (half of them mispredicted:
     * 11 k of the 57 k of Spot's quads, callgrind's simulation): the
     * positions of both kinds are listed (in scratch, relative to begin),
     * then swapped in pairs. The scan grew the left centroid box in
     * ascending and the right one in descending position, as here. */
    {
        size_t mid = begin + left->n, nr = 0, nl = 0, j;
        uint32_t *lefts = scratch + left->n; /* at most min(left->n, right->n) of each */
        for (i = begin; i < mid; i++) {
            int bi[4];
            bins_of(centroid(&items[i]), cmin, scale, top, bi);
            scratch[nr] = (uint32_t)(i - begin);
            nr += bi[best_axis] >= best_plane;
        }
        for (i = end; i > mid; i--) {
            int bi[4];
            bins_of(centroid(&items[i - 1]), cmin, scale, top, bi);
            lefts[nl] = (uint32_t)(i - 1 - begin);
            nl += bi[best_axis] < best_plane;
        }
        for (j = 0; j < nr; j++) item_swap(&items[begin + scratch[j]], &items[begin + lefts[j]]);
        box_empty(&left->cbox);
        box_empty(&right->cbox);
        for (i = begin; i < mid; i++) {
            v4f c = centroid(&items[i]);
            box_grow(&left->cbox, c, c);
        }
        for (i = end; i > mid; i--) {
            v4f c = centroid(&items[i - 1]);
            box_grow(&right->cbox, c, c);
        }
        return mid;
    }
}

static void make_leaf(build_task *t, size_t node, size_t begin, size_t end)
{
    t->nodes[node].offset = (uint32_t)begin;
    t->nodes[node].count = (uint32_t)(end - begin);
    t->n_leaves++;
}

static void build_node(build_task *t, size_t begin, size_t end, int depth, const range_info *info);

static void *task_main(void *arg)
{
    build_task *t = (build_task *)arg;
    build_node(t, t->begin, t->end, t->depth, &t->info);
    return NULL;
}

/* Builds the second child, items[mid .. end - 1], on a new thread while
 * this one builds the first; false (nothing done) if no thread or memory
 * could be had. */
static bool build_pair_parallel(build_task *t, size_t node, size_t begin, size_t mid, size_t end, int depth,
                                const range_info *linfo, const range_info *rinfo)
{
    build_task sub;
    pthread_t th;
    size_t j, base;
    int keep = t->threads;

    memset(&sub, 0, sizeof sub);
    sub.items = t->items;
    /* the node array, then the scratch (a multiple of 4 bytes in) */
    sub.nodes = (uvt__bvh_node *)malloc((2 * (end - mid) - 1) * sizeof *sub.nodes + (end - mid) * sizeof *sub.scratch);
    if (!sub.nodes) return false;
    sub.scratch = (uint32_t *)(void *)(sub.nodes + 2 * (end - mid) - 1);
    sub.threads = keep / 2;
    sub.begin = mid;
    sub.end = end;
    sub.depth = depth + 1;
    sub.info = *rinfo;
    sub.max_depth = 0;
    if (pthread_create(&th, NULL, task_main, &sub) != 0) {
        free(sub.nodes);
        return false;
    }
    t->threads = keep - keep / 2;
    build_node(t, begin, mid, depth + 1, linfo);
    t->threads = keep;
    pthread_join(th, NULL);

    base = t->n_nodes;
    t->nodes[node].offset = (uint32_t)base;
    for (j = 0; j < sub.n_nodes; j++) {
        uvt__bvh_node nd = sub.nodes[j];
        if (nd.count == 0) nd.offset += (uint32_t)base;
        t->nodes[base + j] = nd;
    }
    t->n_nodes += sub.n_nodes;
    t->n_leaves += sub.n_leaves;
    if (sub.max_depth > t->max_depth) t->max_depth = sub.max_depth;
    free(sub.nodes);
    return true;
}

static void build_node(build_task *t, size_t begin, size_t end, int depth, const range_info *info)
{
    size_t node = t->n_nodes++, n = end - begin, mid = begin;
    range_info linfo, rinfo;
    int k;

    if (depth > t->max_depth) t->max_depth = depth;
    {
        float lo[4], hi[4];
        v4_get(info->box.lo, lo);
        v4_get(info->box.hi, hi);
        for (k = 0; k < 3; k++) {
            t->nodes[node].box[k] = lo[k];
            t->nodes[node].box[3 + k] = hi[k];
        }
    }
    t->nodes[node].count = 0;
    t->nodes[node].offset = 0;

    if (n <= 1) {
        make_leaf(t, node, begin, end);
        return;
    }
    if (depth < UVT__BVH_SAH_DEPTH) mid = sah_split(t->items, t->scratch, begin, end, info, &linfo, &rinfo);
    if (mid == begin) {
        float lo[4], hi[4];
        if (n <= UVT__BVH_MAX_LEAF) {
            make_leaf(t, node, begin, end);
            return;
        }
        /* Object median along the widest centroid axis: halves the count,
         * so the depth stays below UVT__BVH_SAH_DEPTH + log2(n). */
        v4_get(info->cbox.lo, lo);
        v4_get(info->cbox.hi, hi);
        k = 0;
        if (hi[1] - lo[1] > hi[k] - lo[k]) k = 1;
        if (hi[2] - lo[2] > hi[k] - lo[k]) k = 2;
        mid = begin + n / 2;
        select_kth(t->items + begin, n, n / 2, k);
        info_of(t->items, begin, mid, &linfo);
        info_of(t->items, mid, end, &rinfo);
    }
    if (t->threads > 1 && n >= UVT__BVH_PAR_MIN &&
        build_pair_parallel(t, node, begin, mid, end, depth, &linfo, &rinfo))
        return;
    build_node(t, begin, mid, depth + 1, &linfo);
    t->nodes[node].offset = (uint32_t)t->n_nodes;
    build_node(t, mid, end, depth + 1, &rinfo);
}

/* ---- the first pass: one item per face ---------------------------------- */

typedef struct setup_job {
    const uvt_scene *scene;
    const size_t *first_global;
    build_item *items;
    uvt__bvh_prim *prims;
    size_t begin, end; /* items, in scene order */
    double scale;
} setup_job;

static void *setup_items(void *arg)
{
    setup_job *job = (setup_job *)arg;
    const uvt_scene *scene = job->scene;
    size_t m = 0, start = 0, i = job->begin, f;
    double scale = 0;

    while (start + scene->meshes[m].n_faces <= i) start += scene->meshes[m++].n_faces;
    for (; i < job->end; m++, start += scene->meshes[m - 1].n_faces) {
        const uvt_mesh *mesh = &scene->meshes[m];
        for (f = i - start; f < mesh->n_faces && i < job->end; f++, i++) {
            const uvt_face *face = &mesh->faces[f];
            build_item *it = &job->items[i];
            /* The bounds in uvt_real (converting to double is exact and
             * keeps the order, so they are the double bounds), a NaN
             * coordinate never taken. The largest |coordinate| of the
             * corners on an axis is max(-lo, hi) when lo <= hi (some
             * coordinate is not NaN). */
            uvt_real lo[3], hi[3];
            int v, k;
            job->prims[i].mesh = (uint32_t)m;
            job->prims[i].face = (uint32_t)f;
            job->prims[i].global = (uint32_t)(job->first_global[m] + f);
            lo[0] = lo[1] = lo[2] = (uvt_real)HUGE_VAL;
            hi[0] = hi[1] = hi[2] = -(uvt_real)HUGE_VAL;
            for (v = 0; v < face->n; v++) {
                /* written as x < y ? x : y, the form of MINSD / MAXSD: no
                 * branch on the data */
                uvt_vec3 p = mesh->positions[face->v[v]];
                lo[0] = p.x < lo[0] ? p.x : lo[0];
                hi[0] = p.x > hi[0] ? p.x : hi[0];
                lo[1] = p.y < lo[1] ? p.y : lo[1];
                hi[1] = p.y > hi[1] ? p.y : hi[1];
                lo[2] = p.z < lo[2] ? p.z : lo[2];
                hi[2] = p.z > hi[2] ? p.z : hi[2];
            }
            for (k = 0; k < 3; k++) {
                double l = lo[k], h = hi[k], a = -l > h ? -l : h;
                if (l <= h) scale = a > scale ? a : scale;
                it->lo[k] = round_down(l);
                it->hi[k] = round_up(h);
            }
            it->id = (uint32_t)i;
            it->quad = face->n == 4;
        }
    }
    job->scale = scale;
    return NULL;
}

static int default_threads(void)
{
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    return c < 1 ? 1 : c > UVT__BVH_MAX_THREADS ? UVT__BVH_MAX_THREADS : (int)c;
}

uvt_status uvt__bvh_build_binary(const uvt_scene *scene, const size_t *first_global, size_t n,
                                 uvt__bvh_binary *out)
{
    return uvt__bvh_build_binary_threads(scene, first_global, n, 0, out);
}

uvt_status uvt__bvh_build_binary_threads(const uvt_scene *scene, const size_t *first_global, size_t n,
                                         int threads, uvt__bvh_binary *out)
{
    size_t i, b_items, b_nodes, b_prims;
    build_task task;
    range_info info;
    uvt__bvh_prim *scene_prims;
    setup_job jobs[UVT__BVH_MAX_THREADS];
    pthread_t th[UVT__BVH_MAX_THREADS];
    int n_jobs, started = 0, j;
    double scale = 0;

    memset(out, 0, sizeof *out);
    if (n == 0) return UVT_OK;
    if (threads <= 0) threads = default_threads();
    if (threads > UVT__BVH_MAX_THREADS) threads = UVT__BVH_MAX_THREADS;
    /* Every byte count checked for overflow (a 32-bit size_t runs out first). */
    if (!uvt__mul_size(n, sizeof *task.items + sizeof *task.scratch, &b_items) ||
        !uvt__mul_size(2 * n - 1, sizeof *task.nodes, &b_nodes) ||
        !uvt__mul_size(n, sizeof *out->prims, &b_prims))
        return UVT_ERR_LIMIT;
    memset(&task, 0, sizeof task);
    task.items = (build_item *)malloc(b_items); /* the items, then the scratch */
    task.scratch = task.items ? (uint32_t *)(void *)(task.items + n) : NULL;
    task.nodes = (uvt__bvh_node *)malloc(b_nodes);
    scene_prims = (uvt__bvh_prim *)malloc(b_prims);
    out->prims = (uvt__bvh_prim *)malloc(b_prims);
    if (!task.items || !task.nodes || !scene_prims || !out->prims) {
        free(task.items);
        free(task.nodes);
        free(scene_prims);
        free(out->prims);
        out->prims = NULL;
        return UVT_ERR_NOMEM;
    }

    /* Fixed slices of UVT__BVH_PAR_MIN faces or more; a slice whose thread
     * does not start is done here. */
    n_jobs = (int)(n / UVT__BVH_PAR_MIN);
    if (n_jobs > threads) n_jobs = threads;
    if (n_jobs < 1) n_jobs = 1;
    for (j = 0; j < n_jobs; j++) {
        jobs[j].scene = scene;
        jobs[j].first_global = first_global;
        jobs[j].items = task.items;
        jobs[j].prims = scene_prims;
        jobs[j].begin = n / (size_t)n_jobs * (size_t)j;
        jobs[j].end = j == n_jobs - 1 ? n : n / (size_t)n_jobs * (size_t)(j + 1);
    }
    for (j = 1; j < n_jobs; j++) {
        if (pthread_create(&th[j], NULL, setup_items, &jobs[j]) != 0) break;
        started = j;
    }
    setup_items(&jobs[0]);
    for (j = started + 1; j < n_jobs; j++) setup_items(&jobs[j]);
    for (j = 1; j <= started; j++) pthread_join(th[j], NULL);
    for (j = 0; j < n_jobs; j++)
        if (jobs[j].scale > scale) scale = jobs[j].scale;

    task.threads = threads;
    info_of(task.items, 0, n, &info);
    build_node(&task, 0, n, 0, &info);

    for (i = 0; i < n; i++) out->prims[i] = scene_prims[task.items[i].id];
    free(scene_prims);
    free(task.items);
    out->nodes = task.nodes;
    out->n_nodes = task.n_nodes;
    out->n_leaves = task.n_leaves;
    out->max_depth = task.max_depth;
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
