/* bvh_traverse_avx2.c - the BVH queries for CPUs with AVX2 (bvh.h: the
 * SIMD paths), on the 8-wide tree the build makes for this path (bvh8.c).
 *
 * Not a copy: this file includes bvh_traverse.c for its per-ray set-up,
 * leaf tests and records, and defines the two queries
 * uvt__bvh_intersect_avx2 / uvt__bvh_occluded_avx2 below. The Makefile
 * builds this object alone with -mavx2 (and, like every object,
 * -ffp-contract=off and no -mfma), and defines UVT_BVH_AVX2 for the whole
 * library only on x86-64 compilers that take the flag. The compiler then
 * VEX-encodes the SSE intrinsics of the leaf tests (three operands:
 * `vsubps x, y, z` where SSE needs a copy and `subps`) and bvh_simd.h
 * takes a 256-bit register per packet row in the double build.
 * bvh_dispatch.c calls these queries only when the CPU and the OS support
 * AVX2. Elsewhere (SIMD=portable, other targets, the sanitizer builds of
 * tests/tsan.sh that do not pass the flag) the file is empty. */
#if defined(UVT_BVH_AVX2) && !defined(UVT_SIMD_PORTABLE)
#if !defined(__AVX2__)
#error "bvh_traverse_avx2.c must be compiled with -mavx2 where UVT_BVH_AVX2 is defined (see the Makefile)"
#endif
#define UVT__TRAVERSE_NAME(f) f##_avx2
#define UVT__TRAVERSE_WIDE8 1 /* the helpers of bvh_traverse.c, not its 4-wide queries */
#include "bvh_traverse.c"

/* ---- 8-wide traversal (bvh.h: uvt__bvh8_node) ---------------------------- */

/* box4 of bvh_traverse.c on eight lanes: per lane the same operations on
 * the same operands in the same order (vsubps, vmulps, vmaxps / vminps
 * with the NaN-taking operand second, vaddps, and an ordered <=), so each
 * lane decides as box4 decides that box, and box4's argument (the
 * conservative float test, the margin E, the origins rounded per plane in
 * the double build) holds lane by lane. No FMA: vmulps then vaddps, each
 * rounded, as -ffp-contract=off keeps them. Empty slots (low +inf, high
 * -inf) give tn = +inf against tf = -inf: never entered, as in box4.
 * uvt__bl_box_admits (bvh_traverse.c) argues with box4's decisions, which
 * are these. The rows: the 4-wide byte offset off (ray_pre.nr, fr) of the
 * same row, doubled (32 bytes a row; the doubling folds into the load's
 * address). */
#define UVT__BOX8_ROW(nd, off) _mm256_loadu_ps((const float *)(const void *)((const char *)(nd)->b + 2 * (off)))
static inline unsigned box8(const uvt__bvh8_node *nd, const ray_pre *pre, const box_interval *iv, __m256 *tn_out)
{
    const __m256 nx = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->nr[0]), pre->on4[0]), pre->inv4[0]);
    const __m256 ny = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->nr[1]), pre->on4[1]), pre->inv4[1]);
    const __m256 nz = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->nr[2]), pre->on4[2]), pre->inv4[2]);
    const __m256 fx = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->fr[0]), UVT__BOX_OF4(pre, 0)), pre->inv4[0]);
    const __m256 fy = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->fr[1]), UVT__BOX_OF4(pre, 1)), pre->inv4[1]);
    const __m256 fz = _mm256_mul_ps(_mm256_sub_ps(UVT__BOX8_ROW(nd, pre->fr[2]), UVT__BOX_OF4(pre, 2)), pre->inv4[2]);
    const __m256 tn = _mm256_max_ps(_mm256_max_ps(nx, ny), _mm256_max_ps(nz, iv->t0));
    const __m256 tf = _mm256_min_ps(_mm256_min_ps(fx, fy), _mm256_min_ps(fz, iv->t1));
    *tn_out = tn;
    return (unsigned)_mm256_movemask_ps(_mm256_cmp_ps(tn, _mm256_add_ps(tf, iv->e), _CMP_LE_OQ));
}

/* The node's entered children: box8, or in the double build, for a ray
 * outside the float test's range, bvh_traverse.c's box_real on eight
 * lanes (t0, t1 then the uvt_real ends), as node_test does for four. */
static inline unsigned node_test8(const uvt__bvh8_node *nd, const ray_pre *pre, const box_interval *iv,
                                  uvt_real t0, uvt_real t1, float tn[8])
{
    __m256 v;
    unsigned mask;
#if UVT__BOX_FLOAT_RAY
    if (!pre->fast) return box_real(&nd->b[0][0], 8, pre, t0, t1, tn);
#else
    (void)t0, (void)t1;
#endif
    mask = box8(nd, pre, iv, &v);
    _mm256_storeu_ps(tn, v);
    return mask;
}

/* The end of a closest-hit query: false when nothing beat the caller's
 * best, else the winner's hit (for a triangle only t and coords, bvh.h)
 * and where it was found; the same steps as the end of bvh_traverse.c's
 * 4-wide query. (Kept inline there: calling this function from it changed
 * GCC's inlining of that query, 772 -> 797 instructions per primary ray on
 * the SSE2 path, float Spot, callgrind.) */
static inline bool finish_hit(const uvt__bvh *bvh, const best_state *b, uvt_hit *hit, uvt__bvh_winner *win)
{
    size_t m;
    if (!b->pk && !b->quad) return false;
    if (b->quad) {
        *hit = b->qhit;
    } else {
        hit->t = b->c.t;
        hit->coords = uvt__wt_coords(&b->c);
    }
    win->pk = b->pk;
    win->lane = b->lane;
    m = uvt__bvh_mesh_of(bvh->first_global, bvh->n_meshes, b->global);
    win->prim.mesh = (uint32_t)m;
    win->prim.face = (uint32_t)(b->global - bvh->first_global[m]);
    win->prim.global = b->global;
    return true;
}

/* The lowest set bit of a non-zero 8-bit mask. */
static inline unsigned low_lane8(unsigned m)
{
#if defined(__GNUC__) || defined(__clang__)
    return (unsigned)__builtin_ctz(m);
#else
    return m & 15u ? low_lane[m & 15u] : 4u + low_lane[m >> 4];
#endif
}

/* The closest hit, as bvh_traverse.c's 4-wide query (the same interval,
 * the same pruning on pop with t1 + E, the same leaf tests and tie rule),
 * on 8-wide nodes: one child entered is taken, two are ordered by entry
 * distance, three to eight are pushed and sorted far to near and the
 * nearest taken. The stack holds at most 7 siblings a level
 * (UVT__BVH8_STACK). */
bool uvt__bvh_intersect_avx2(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                             uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                             uvt__bvh_winner *win)
{
    ray_pre pre;
    stack_entry stack[UVT__BVH8_STACK];
    int sp = 0;
    uint32_t word = 0; /* word 0: the root node */
    uvt_real lo_t;
    box_interval iv;
    best_state b;

    (void)scene; /* the faces are copied into the BVH (bvh.h) */
    if (bvh->n_nodes == 0 || !ray_prepare(bvh->scale, true, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    box_interval_set(&iv, float_down(lo_t), float_up(best_t + pre.slack), pre.margin);
    b.t = best_t;
    b.global = best_global;
    b.pk = NULL;
    b.quad = NULL;
    b.lane = 0; /* b.c and b.qhit are written with b.pk and b.quad */

    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh8_node *nd = &bvh->nodes8[word];
            float tn[8];
            unsigned mask = node_test8(nd, &pre, &iv, lo_t, b.t + pre.slack, tn), a, c;
            if (mask) {
                a = low_lane8(mask);
                mask &= mask - 1;
                if (!mask) {
                    word = nd->child[a];
                    continue;
                }
                c = low_lane8(mask);
                mask &= mask - 1;
                if (!mask) {
                    /* Two: the nearer next (equal: the lower lane). */
                    if (tn[c] < tn[a]) {
                        unsigned s = a;
                        a = c;
                        c = s;
                    }
                    stack[sp].tnear = tn[c];
                    stack[sp++].word = nd->child[c];
                    word = nd->child[a];
                    continue;
                }
                {
                    int first = sp;
                    stack[sp].word = nd->child[a];
                    stack[sp++].tnear = tn[a];
                    stack[sp].word = nd->child[c];
                    stack[sp++].tnear = tn[c];
                    for (; mask; mask &= mask - 1) {
                        const unsigned l = low_lane8(mask);
                        stack[sp].word = nd->child[l];
                        stack[sp++].tnear = tn[l];
                    }
                    sort_far_to_near(stack + first, sp - first);
                    word = stack[--sp].word;
                    continue;
                }
            }
        } else {
            bool better;
            if (!(word & UVT__BVH4_MIXED)) {
                better = leaf_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                                   (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1, &b);
            } else {
                const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
                better = leaf_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4, &b);
                if (leaf_quads(bvh->quads + lf->quad_first, lf->n_quads, ray, tmin, tmax, &b)) better = true;
            }
            if (better) {
                float t1f = float_up(b.t + pre.slack);
                iv.t1 = box_bcast(t1f);
                iv.t1e = t1f + pre.margin;
            }
        }
        /* Pop the next child that can still hold a winner. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].tnear <= iv.t1e) break;
        }
        word = stack[sp].word;
    }
done:
    return finish_hit(bvh, &b, hit, win);
}

/* Any face hit: the farthest entered child next, the others pushed
 * unsorted; the first hit ends it. */
bool uvt__bvh_occluded_avx2(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                            uvt_real tmax)
{
    ray_pre pre;
    uint32_t stack[UVT__BVH8_STACK];
    int sp = 0;
    uint32_t word = 0;
    uvt_real lo_t, hi_t;
    box_interval iv;

    (void)scene;
    if (bvh->n_nodes == 0 || !ray_prepare(bvh->scale, true, ray, tmin, tmax, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    hi_t = tmax + pre.slack;
    box_interval_set(&iv, float_down(lo_t), float_up(hi_t), pre.margin);
    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh8_node *nd = &bvh->nodes8[word];
            float tn[8];
            unsigned mask = node_test8(nd, &pre, &iv, lo_t, hi_t, tn);
            if (mask) {
                /* The child that begins farthest along the ray first, as
                 * in bvh_traverse.c's occlusion query (which says why). */
                unsigned far = low_lane8(mask), m2;
                for (m2 = mask & (mask - 1); m2; m2 &= m2 - 1)
                    if (tn[low_lane8(m2)] > tn[far]) far = low_lane8(m2);
                word = nd->child[far];
                for (; mask; mask &= mask - 1)
                    if (low_lane8(mask) != far) stack[sp++] = nd->child[low_lane8(mask)];
                continue;
            }
        } else if (!(word & UVT__BVH4_MIXED)) {
            if (any_tri4(&pre, bvh->tri4 + (word & UVT__BVH4_FIRST_MASK),
                         (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1))
                return true;
        } else {
            const uvt__bvh_leaf *lf = &bvh->leaves[word & UVT__BVH4_MIXED_MASK];
            if (any_tri4(&pre, bvh->tri4 + lf->tri4_first, lf->n_tri4)) return true;
            if (any_quad(bvh->quads + lf->quad_first, lf->n_quads, ray, tmin, tmax)) return true;
        }
        if (sp == 0) return false;
        word = stack[--sp];
    }
}
#else
/* ISO C wants at least one declaration in a translation unit. */
typedef int uvt__bvh_traverse_avx2_empty;
#endif
