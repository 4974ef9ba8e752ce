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
 *      Algorithm", JGT 2005, with the sign taken from 1/d); it widens the
 *      entry and exit distances by 4 UVT_REAL_EPSILON relative, more than the
 *      2 gamma_3 bound of the three roundings in (b - o) * (1/d) (pbrt-v4,
 *      Bounds3::IntersectP); and it widens the interval by an absolute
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
#include "watertight.h"

/* The node layouts of bvh.h: 32 bytes (binary, build only) and 112 bytes
 * (wide) in both precisions. */
typedef char uvt__bvh_node_is_32_bytes[sizeof(uvt__bvh_node) == 32 ? 1 : -1];
typedef char uvt__bvh4_node_is_112_bytes[sizeof(uvt__bvh4_node) == 112 ? 1 : -1];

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

/* The child word of binary node bi: its leaf code, or (inner) the index of
 * the wide node collapsed from it. */
static uint32_t collapse(const uvt__bvh_node *bin, size_t bi, uvt__bvh4_node *out, size_t *n_out,
                         int depth, int *max_depth);

static uint32_t child_word(const uvt__bvh_node *bin, size_t bi, uvt__bvh4_node *out, size_t *n_out,
                           int depth, int *max_depth)
{
    if (bin[bi].count > 0)
        return UVT__BVH4_LEAF | (bin[bi].count - 1) << UVT__BVH4_COUNT_SHIFT | bin[bi].offset;
    return collapse(bin, bi, out, n_out, depth, max_depth);
}

/* Wide node from binary node bi (a leaf only at the root): start from its
 * two children and open the inner child of largest surface area until
 * there are four (Wald, Benthin, Boulos, "Getting Rid of Packets", IEEE RT
 * 2008, build the wide tree this way from a binary SAH tree). Children keep
 * the binary tree's left-to-right order. */
static uint32_t collapse(const uvt__bvh_node *bin, size_t bi, uvt__bvh4_node *out, size_t *n_out,
                         int depth, int *max_depth)
{
    size_t kids[4], idx = (*n_out)++;
    int nk, i, k;
    if (depth > *max_depth) *max_depth = depth;
    if (bin[bi].count > 0) {
        kids[0] = bi;
        nk = 1;
    } else {
        kids[0] = bi + 1;
        kids[1] = bin[bi].offset;
        nk = 2;
    }
    while (nk < 4) {
        int best = -1;
        double best_area = -1;
        for (i = 0; i < nk; i++) {
            double a;
            if (bin[kids[i]].count > 0) continue;
            a = half_area_f(bin[kids[i]].box);
            if (a > best_area) {
                best_area = a;
                best = i;
            }
        }
        if (best < 0) break;
        for (i = nk; i > best + 1; i--) kids[i] = kids[i - 1];
        kids[best + 1] = bin[kids[best]].offset;
        kids[best] = kids[best] + 1;
        nk++;
    }
    for (i = 0; i < 4; i++) {
        uint32_t word = UVT__BVH4_EMPTY;
        if (i < nk) word = child_word(bin, kids[i], out, n_out, depth + 1, max_depth);
        for (k = 0; k < 3; k++) {
            /* An empty slot: low +inf, high -inf, a box no ray enters. */
            out[idx].b[k][i] = i < nk ? bin[kids[i]].box[k] : INFINITY;
            out[idx].b[3 + k][i] = i < nk ? bin[kids[i]].box[3 + k] : -INFINITY;
        }
        out[idx].child[i] = word;
    }
    return (uint32_t)idx;
}

/* The corners of prim's face, written to out[] (9 or 12 uvt_reals, see
 * bvh.h); returns how many were written: 0 for a face that no ray can hit
 * (a corner that is not finite, or a triangle uvt_triangle_hit rejects
 * whatever the ray: the same test on the same vertices). */
static uint32_t face_copy(const uvt_mesh *mesh, const uvt__bvh_prim *prim, uvt_real *out)
{
    const uvt_face *face = &mesh->faces[prim->face];
    uvt_vec3 p[4];
    int v;
    for (v = 0; v < face->n; v++) {
        p[v] = mesh->positions[face->v[v]];
        if (!uvt_v3_is_finite(p[v])) return 0;
    }
    if (face->n == 3) {
        uvt_vec3 nrm;
        if (!uvt__triangle_normal(p[0], p[1], p[2], &nrm)) return 0;
    }
    for (v = 0; v < face->n; v++) {
        out[3 * v] = p[v].x;
        out[3 * v + 1] = p[v].y;
        out[3 * v + 2] = p[v].z;
    }
    return (uint32_t)(3 * face->n);
}

uvt_status uvt__bvh_build(uvt__bvh *bvh, const uvt_scene *scene, const size_t *first_global)
{
    size_t n = 0, m, i, n_reals = 0, b_off, b_global, b_verts, b_first;
    uvt__bvh_binary bin;
    uvt_status st;

    memset(bvh, 0, sizeof *bvh);
    for (m = 0; m < scene->n_meshes; m++) {
        if (scene->meshes[m].n_faces > (size_t)UINT32_MAX - n) return UVT_ERR_LIMIT;
        n += scene->meshes[m].n_faces;
    }
    if (n == 0) return UVT_OK;
    if (n > UVT__BVH4_MAX_PRIMS) return UVT_ERR_LIMIT;
    /* Every byte count checked for overflow (a 32-bit size_t runs out first). */
    if (!uvt__mul_size(n + 1, sizeof *bvh->off, &b_off) ||
        !uvt__mul_size(n, sizeof *bvh->global, &b_global) ||
        !uvt__mul_size(scene->n_meshes, sizeof *bvh->first_global, &b_first))
        return UVT_ERR_LIMIT;
    /* At most 12 corners' coordinates per face; n <= 2^27 keeps 12 n below
     * 2^32, the reach of off[]. */
    if (!uvt__mul_size(12 * n, sizeof *bvh->verts, &b_verts)) return UVT_ERR_LIMIT;

    st = uvt__bvh_build_binary(scene, first_global, n, &bin);
    if (st != UVT_OK) return st;
    bvh->off = (uint32_t *)malloc(b_off);
    bvh->global = (uint32_t *)malloc(b_global);
    bvh->verts = (uvt_real *)malloc(b_verts);
    bvh->first_global = (size_t *)malloc(b_first);
    if (!bvh->off || !bvh->global || !bvh->verts || !bvh->first_global) {
        uvt__bvh_binary_free(&bin);
        uvt__bvh_free(bvh);
        return UVT_ERR_NOMEM;
    }
    memcpy(bvh->first_global, first_global, b_first);
    bvh->n_meshes = scene->n_meshes;

    for (i = 0; i < n; i++) {
        const uvt__bvh_prim *pr = &bin.prims[i];
        bvh->off[i] = (uint32_t)n_reals;
        bvh->global[i] = pr->global;
        n_reals += face_copy(&scene->meshes[pr->mesh], pr, bvh->verts + n_reals);
    }
    bvh->off[n] = (uint32_t)n_reals;
    if (n_reals < 12 * n) {
        uvt_real *shrunk = (uvt_real *)realloc(bvh->verts, (n_reals ? n_reals : 1) * sizeof *bvh->verts);
        if (shrunk) bvh->verts = shrunk;
    }

    /* Collapse the binary tree into 4-wide nodes: at most one per binary
     * inner node (each wide node consumes at least one), and one for a root
     * that is a leaf. */
    {
        size_t n_wide_max = bin.n_nodes - bin.n_leaves, b_wide;
        int depth = 0;
        if (n_wide_max == 0) n_wide_max = 1;
        if (!uvt__mul_size(n_wide_max, sizeof *bvh->nodes, &b_wide) ||
            !(bvh->nodes = (uvt__bvh4_node *)malloc(b_wide))) {
            uvt__bvh_binary_free(&bin);
            uvt__bvh_free(bvh);
            return UVT_ERR_NOMEM;
        }
        bvh->n_nodes = 0;
        collapse(bin.nodes, 0, bvh->nodes, &bvh->n_nodes, 0, &depth);
        if (bvh->n_nodes < n_wide_max) {
            uvt__bvh4_node *shrunk =
                (uvt__bvh4_node *)realloc(bvh->nodes, bvh->n_nodes * sizeof *bvh->nodes);
            if (shrunk) bvh->nodes = shrunk;
        }
        bvh->max_depth = depth;
    }
    bvh->n_leaves = bin.n_leaves;
    bvh->n_prims = n;
    bvh->binary_depth = bin.max_depth;
    bvh->scale = (uvt_real)bin.scale;
    uvt__bvh_binary_free(&bin);
    bvh->bytes = bvh->n_nodes * sizeof *bvh->nodes + (n + 1) * sizeof *bvh->off +
                 n * sizeof *bvh->global + n_reals * sizeof *bvh->verts + b_first;
    return UVT_OK;
}


void uvt__bvh_free(uvt__bvh *bvh)
{
    if (!bvh) return;
    free(bvh->nodes);
    free(bvh->off);
    free(bvh->global);
    free(bvh->verts);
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
#else
#define UVT__REAL_MIN_NORMAL DBL_MIN
#endif

/* What a query computes once per ray, not once per box or face. */
typedef struct ray_pre {
    uvt_real o[3], inv[3];
    /* nr[k], fr[k]: the rows of a node's b[][] holding the near and the far
     * slab planes of axis k (k for the low planes, 3 + k for the high ones;
     * the high one is near when inv[k] < 0), so no per-box select is needed
     * (pbrt's dirIsNeg, Pharr, Jakob, Humphreys, 4th ed., section 6.1.2). */
    size_t nr[3], fr[3];
    uvt_real slack;
#if UVT__BVH_SSE && defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    __m128 o4[3], inv4[3];
#elif UVT__BVH_SSE
    __m128d o2[3], inv2[3];
#endif
    uvt__wt_ray wt; /* the watertight test's per-ray half (watertight.h) */
} ray_pre;

/* The caller (render.c) has checked that the ray is finite with a non-zero
 * direction. */
static bool ray_prepare(const uvt__bvh *bvh, uvt_ray ray, ray_pre *pre)
{
    uvt_real omax, dmax;
    int k;
    if (!uvt__wt_prepare(ray, &pre->wt)) return false;
    pre->o[0] = ray.origin.x;
    pre->o[1] = ray.origin.y;
    pre->o[2] = ray.origin.z;
    /* A zero component gives +-inf; the sign of inv (not of d, which may be
     * -0) picks the near slab plane below. */
    pre->inv[0] = 1 / ray.dir.x;
    pre->inv[1] = 1 / ray.dir.y;
    pre->inv[2] = 1 / ray.dir.z;
    for (k = 0; k < 3; k++) {
        pre->nr[k] = (size_t)(pre->inv[k] < 0 ? 3 + k : k);
        pre->fr[k] = (size_t)(pre->inv[k] < 0 ? k : 3 + k);
#if UVT__BVH_SSE && defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
        pre->o4[k] = _mm_set1_ps(pre->o[k]);
        pre->inv4[k] = _mm_set1_ps(pre->inv[k]);
#elif UVT__BVH_SSE
        pre->o2[k] = _mm_set1_pd(pre->o[k]);
        pre->inv2[k] = _mm_set1_pd(pre->inv[k]);
#endif
    }
    omax = uvt_abs(ray.origin.x);
    if (uvt_abs(ray.origin.y) > omax) omax = uvt_abs(ray.origin.y);
    if (uvt_abs(ray.origin.z) > omax) omax = uvt_abs(ray.origin.z);
    dmax = uvt_abs(uvt_v3_get(ray.dir, pre->wt.kz)); /* kz: the largest |d| component */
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

/* Conservative slab test of a node's four child boxes against [t0, t1]:
 * bit j of the result is set when child j is entered, and tn[j] is then its
 * (widened) entry distance. Per child, in uvt_real:
 *     n_k = (near plane_k - o_k) * inv_k,  f_k = (far plane_k - o_k) * inv_k,
 *     tn = max(n_x, n_y, n_z, t0),  tf = min(f_x, f_y, f_z, t1),
 *     entered  <=>  tn - |tn| 4 eps <= tf + |tf| 4 eps,
 * with the max written `n > tn ? n : tn` (and the min likewise), which keeps
 * tn for a NaN n (0 * inf: a ray in a slab's plane): the NaN slab gives no
 * bound. The distances keep the form (b - o) * (1/d) that the exactness
 * argument at the top of this file bounds. SSE's maxps / minps compute
 * exactly `a > b ? a : b` / `a < b ? a : b` (the second operand when either
 * is NaN), subps / mulps / cvtps2pd round as the scalar operations do, so
 * the SSE and the portable path decide every lane identically. */
#if UVT__BVH_SSE && defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                            uvt_real tn_out[4])
{
    const __m128 sign = _mm_set1_ps(-0.0f), w = _mm_set1_ps(4 * UVT_REAL_EPSILON);
    __m128 tn = _mm_set1_ps(t0), tf = _mm_set1_ps(t1);
    /* Written out per axis: GCC kept a loop over k and re-read the row
     * indices each time. */
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[0]]), pre->o4[0]), pre->inv4[0]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[0]]), pre->o4[0]), pre->inv4[0]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[1]]), pre->o4[1]), pre->inv4[1]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[1]]), pre->o4[1]), pre->inv4[1]), tf);
    tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->nr[2]]), pre->o4[2]), pre->inv4[2]), tn);
    tf = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(nd->b[pre->fr[2]]), pre->o4[2]), pre->inv4[2]), tf);
    tn = _mm_sub_ps(tn, _mm_mul_ps(_mm_andnot_ps(sign, tn), w));
    tf = _mm_add_ps(tf, _mm_mul_ps(_mm_andnot_ps(sign, tf), w));
    _mm_storeu_ps(tn_out, tn);
    return (unsigned)_mm_movemask_ps(_mm_cmple_ps(tn, tf));
}
#elif UVT__BVH_SSE
/* Two lanes of doubles at a time: the float planes of children 2h, 2h + 1
 * widened exactly to double (cvtps2pd). */
static inline unsigned box2(const uvt__bvh4_node *nd, const ray_pre *pre, int h, __m128d t0,
                            __m128d t1, uvt_real tn_out[2])
{
    const __m128d sign = _mm_set1_pd(-0.0), w = _mm_set1_pd(4 * UVT_REAL_EPSILON);
    __m128d tn = t0, tf = t1;
#define UVT__PLANE(row) (h ? _mm_cvtps_pd(_mm_movehl_ps(_mm_loadu_ps(row), _mm_loadu_ps(row))) \
                           : _mm_cvtps_pd(_mm_loadu_ps(row)))
    tn = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->nr[0]]), pre->o2[0]), pre->inv2[0]), tn);
    tf = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->fr[0]]), pre->o2[0]), pre->inv2[0]), tf);
    tn = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->nr[1]]), pre->o2[1]), pre->inv2[1]), tn);
    tf = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->fr[1]]), pre->o2[1]), pre->inv2[1]), tf);
    tn = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->nr[2]]), pre->o2[2]), pre->inv2[2]), tn);
    tf = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(UVT__PLANE(nd->b[pre->fr[2]]), pre->o2[2]), pre->inv2[2]), tf);
#undef UVT__PLANE
    tn = _mm_sub_pd(tn, _mm_mul_pd(_mm_andnot_pd(sign, tn), w));
    tf = _mm_add_pd(tf, _mm_mul_pd(_mm_andnot_pd(sign, tf), w));
    _mm_storeu_pd(tn_out, tn);
    return (unsigned)_mm_movemask_pd(_mm_cmple_pd(tn, tf));
}

static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                            uvt_real tn_out[4])
{
    __m128d a = _mm_set1_pd(t0), b = _mm_set1_pd(t1);
    return box2(nd, pre, 0, a, b, tn_out) | box2(nd, pre, 1, a, b, tn_out + 2) << 2;
}
#else
static inline unsigned box4(const uvt__bvh4_node *nd, const ray_pre *pre, uvt_real t0, uvt_real t1,
                            uvt_real tn_out[4])
{
    unsigned mask = 0;
    int j, k;
    for (j = 0; j < 4; j++) {
        uvt_real tn = t0, tf = t1;
        for (k = 0; k < 3; k++) {
            uvt_real a = ((uvt_real)nd->b[pre->nr[k]][j] - pre->o[k]) * pre->inv[k];
            uvt_real c = ((uvt_real)nd->b[pre->fr[k]][j] - pre->o[k]) * pre->inv[k];
            tn = a > tn ? a : tn;
            tf = c < tf ? c : tf;
        }
        tn = tn - uvt_abs(tn) * (4 * UVT_REAL_EPSILON);
        tf = tf + uvt_abs(tf) * (4 * UVT_REAL_EPSILON);
        tn_out[j] = tn;
        if (tn <= tf) mask |= 1u << j;
    }
    return mask;
}
#endif

/* The bilinear-patch test of a quad face (the public function: its
 * per-candidate work is dominated by the quadratic, not by per-ray set-up). */
static bool quad_face_hit(const uvt_real *p, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                          uvt_hit *hit)
{
    uvt_quad q;
    int v;
    for (v = 0; v < 4; v++) q.p[v] = uvt_v3(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
    return uvt_quad_hit(q, ray, tmin, tmax, hit);
}

typedef struct stack_entry {
    uint32_t word; /* a child word (bvh.h) */
    uvt_real tnear;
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
static inline int order_lanes(unsigned mask, const uvt_real tn[4], int ord[4])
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

bool uvt__bvh_intersect(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                        uvt_real tmax, uvt_real best_t, uint32_t best_global, uvt_hit *hit,
                        uvt__bvh_prim *prim)
{
    ray_pre pre;
    stack_entry stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0, best_i = UINT32_MAX; /* word 0: the root node */
    uvt_real lo_t;
    uvt_hit best_hit;           /* the winner's record, when it is a quad */
    uvt__wt_cand best_c;        /* the winner's candidate, when it is a triangle */

    (void)scene; /* the faces are copied into the BVH (bvh.h) */
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    memset(&best_hit, 0, sizeof best_hit);
    memset(&best_c, 0, sizeof best_c);

    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            uvt_real tn[4];
            unsigned mask = box4(nd, &pre, lo_t, best_t + pre.slack, tn);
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
            uint32_t i = word & UVT__BVH4_FIRST_MASK;
            uint32_t end = i + (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1;
            for (; i < end; i++) {
                const uvt_real *p = bvh->verts + bvh->off[i];
                uint32_t size = bvh->off[i + 1] - bvh->off[i], g;
                if (size == 9) {
                    /* Only t and the edge values per candidate; the full
                     * record is built once, for the winner, below. */
                    uvt__wt_cand c;
                    if (!uvt__wt_test(&pre.wt, p, p + 3, p + 6, tmin, tmax, &c)) continue;
                    g = bvh->global[i];
                    if (!(c.t < best_t || (c.t == best_t && g < best_global))) continue;
                    best_c = c;
                    best_t = c.t;
                } else if (size == 12) {
                    uvt_hit h;
                    if (!quad_face_hit(p, ray, tmin, tmax, &h)) continue;
                    g = bvh->global[i];
                    if (!(h.t < best_t || (h.t == best_t && g < best_global))) continue;
                    best_hit = h;
                    best_t = h.t;
                } else {
                    continue; /* never hit (bvh.h) */
                }
                best_global = g;
                best_i = i;
            }
        }
        /* Pop the next child that can still hold a winner. */
        for (;;) {
            if (sp == 0) goto done;
            sp--;
            if (stack[sp].tnear <= best_t + pre.slack) break;
        }
        word = stack[sp].word;
    }
done:
    if (best_i == UINT32_MAX) return false;
    if (hit) {
        const uvt_real *p = bvh->verts + bvh->off[best_i];
        if (bvh->off[best_i + 1] - bvh->off[best_i] == 9) {
            /* The record uvt_triangle_hit would have returned for this face:
             * the same candidate and the same normal computation. The normal
             * is non-zero (zero-area faces are never hit, bvh.h). */
            uvt_vec3 nrm;
            (void)uvt__triangle_normal(uvt_v3(p[0], p[1], p[2]), uvt_v3(p[3], p[4], p[5]),
                                       uvt_v3(p[6], p[7], p[8]), &nrm);
            uvt__wt_record(ray, &best_c, nrm, hit);
        } else {
            *hit = best_hit;
        }
    }
    if (prim) {
        /* The mesh: the last with first_global <= the winner's number (a
         * mesh without faces shares its first_global with the next one). */
        size_t lo = 0, hi = bvh->n_meshes - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo + 1) / 2;
            if (bvh->first_global[mid] <= best_global) lo = mid;
            else hi = mid - 1;
        }
        prim->mesh = (uint32_t)lo;
        prim->face = (uint32_t)(best_global - bvh->first_global[lo]);
        prim->global = best_global;
    }
    return true;
}

bool uvt__bvh_occluded(const uvt__bvh *bvh, const uvt_scene *scene, uvt_ray ray, uvt_real tmin,
                       uvt_real tmax)
{
    ray_pre pre;
    uint32_t stack[UVT__BVH4_STACK];
    int sp = 0;
    uint32_t word = 0;
    uvt_real lo_t, hi_t;

    (void)scene;
    if (bvh->n_nodes == 0 || !ray_prepare(bvh, ray, &pre)) return false;
    if (!(tmin < tmax)) return false;
    lo_t = tmin - pre.slack;
    hi_t = tmax + pre.slack;
    for (;;) {
        if (!(word & UVT__BVH4_LEAF)) {
            const uvt__bvh4_node *nd = &bvh->nodes[word];
            uvt_real tn[4];
            unsigned mask = box4(nd, &pre, lo_t, hi_t, tn);
            if (mask) {
                int ord[4] = {0, 0, 0, 0}, n = order_lanes(mask, tn, ord), j;
                for (j = n - 1; j >= 1; j--) stack[sp++] = nd->child[ord[j]];
                word = nd->child[ord[0]];
                continue;
            }
        } else {
            /* Any hit ends the query: no record, no closest-hit order. */
            uint32_t i = word & UVT__BVH4_FIRST_MASK;
            uint32_t end = i + (word >> UVT__BVH4_COUNT_SHIFT & UVT__BVH4_COUNT_MASK) + 1;
            for (; i < end; i++) {
                const uvt_real *p = bvh->verts + bvh->off[i];
                uint32_t size = bvh->off[i + 1] - bvh->off[i];
                uvt__wt_cand c;
                if (size == 9 && uvt__wt_test(&pre.wt, p, p + 3, p + 6, tmin, tmax, &c)) return true;
                if (size == 12 && quad_face_hit(p, ray, tmin, tmax, NULL)) return true;
            }
        }
        if (sp == 0) return false;
        word = stack[--sp];
    }
}
