/* test_bvh_build.c - the binary SAH tree of lib/bvh_build.c
 * (uvt__bvh_build_binary_threads, lib/bvh.h):
 *  - 1, 2, 3 and 8 threads (and the default) give the same bytes: nodes,
 *    prims, counts and depth, on meshes large enough that subtrees are
 *    built on other threads (more than 2 x 65536 faces);
 *  - the tree is well formed: every face in exactly one leaf, prims in leaf
 *    order, first child after its parent, every node's float box contains
 *    its children's boxes and every finite corner of its faces exactly
 *    (compared in uvt_real, no rounding);
 *  - its SAH cost is at most 1% above that of a reference builder written
 *    here independently of lib/ (the binned SAH in double precision, one
 *    pass per axis, as the library built before it used float items), on
 *    Spot (triangles and quads) and on generated meshes;
 *  - degenerate input: no faces, one face, faces that all coincide, a corner
 *    at infinity or NaN, meshes with no faces between others;
 *  - the collapse's face copy (uvt__bvh_build, lib/bvh.c) keeps exactly the
 *    triangles whose normal uvt__triangle_normal can form and the quads
 *    with finite corners, each once with its corners, at the edges of the
 *    square-root-free acceptance (normals of size near 2^-100 and 2^100,
 *    subnormal, overflowing, zero), in triangle and mixed leaves.
 * Speed is measured in tests/bench/bench_build.cpp, not here. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"
#include "uvtrace/obj.h"
#include "uvtrace/scene.h"

#include "../lib/bvh.h"
#include "../lib/watertight.h"

static uint64_t rng_state = 0x6a09e667f3bcc908u;

static double rnd(void) { return (double)(test_splitmix(&rng_state) >> 11) * (1.0 / 9007199254740992.0); }

/* ---- meshes --------------------------------------------------------------- */

/* n faces in clusters: cluster centres uniform in [-10, 10]^3, faces of
 * size about 0.05 .. 0.5 around them, every fifth face a quad when quads is
 * set. Non-uniform on purpose, so SAH splits differ from median ones. */
static uvt_mesh make_clusters(size_t n, int quads)
{
    uvt_mesh m;
    size_t f, np = 0;
    double cx = 0, cy = 0, cz = 0;
    memset(&m, 0, sizeof m);
    m.material = -1;
    m.positions = (uvt_vec3 *)malloc((4 * n + 1) * sizeof *m.positions);
    m.faces = (uvt_face *)calloc(n + 1, sizeof *m.faces);
    if (!m.positions || !m.faces) abort();
    for (f = 0; f < n; f++) {
        uvt_face *fc = &m.faces[f];
        double s = 0.05 + 0.45 * rnd();
        int k;
        if (f % 97 == 0) {
            cx = 20 * rnd() - 10;
            cy = 20 * rnd() - 10;
            cz = 20 * rnd() - 10;
        }
        fc->n = quads && f % 5 == 0 ? 4 : 3;
        for (k = 0; k < 4; k++) fc->vt[k] = fc->vn[k] = -1;
        for (k = 0; k < fc->n; k++) {
            m.positions[np] = uvt_v3((uvt_real)(cx + s * (rnd() - 0.5) + 0.7 * rnd()),
                                     (uvt_real)(cy + s * (rnd() - 0.5) + 0.7 * rnd()),
                                     (uvt_real)(cz + s * (rnd() - 0.5)));
            fc->v[k] = (int32_t)np++;
        }
    }
    m.n_positions = np;
    m.n_faces = n;
    return m;
}

static uvt_scene scene_of(uvt_mesh *meshes, size_t n_meshes)
{
    uvt_scene s;
    memset(&s, 0, sizeof s);
    s.meshes = meshes;
    s.n_meshes = n_meshes;
    return s;
}

/* ---- tree checks ---------------------------------------------------------- */

static size_t count_faces(const uvt_scene *s)
{
    size_t m, n = 0;
    for (m = 0; m < s->n_meshes; m++) n += s->meshes[m].n_faces;
    return n;
}

typedef struct walk {
    const uvt__bvh_binary *b;
    const uvt_scene *s;
    size_t next_prim, nodes, leaves;
    int depth;
    long bad_child, bad_box, bad_leaf, bad_corner;
} walk;

static bool inside(const float *outer, const float *inner)
{
    int k;
    for (k = 0; k < 3; k++)
        if (!(outer[k] <= inner[k]) || !(inner[3 + k] <= outer[3 + k])) return false;
    return true;
}

static void walk_node(walk *w, size_t i, int depth)
{
    const uvt__bvh_node *nd = &w->b->nodes[i];
    w->nodes++;
    if (depth > w->depth) w->depth = depth;
    if (nd->count == 0) {
        size_t second = nd->offset;
        if (i + 1 >= w->b->n_nodes || second <= i + 1 || second >= w->b->n_nodes) {
            w->bad_child++;
            return;
        }
        if (!inside(nd->box, w->b->nodes[i + 1].box) || !inside(nd->box, w->b->nodes[second].box)) w->bad_box++;
        walk_node(w, i + 1, depth + 1);
        walk_node(w, second, depth + 1);
        return;
    }
    w->leaves++;
    /* leaves left to right cover prims 0 .. n - 1 in order */
    if (nd->offset != w->next_prim || nd->count > count_faces(w->s) - w->next_prim) {
        w->bad_leaf++;
        return;
    }
    w->next_prim += nd->count;
    {
        uint32_t k;
        for (k = 0; k < nd->count; k++) {
            const uvt__bvh_prim *p = &w->b->prims[nd->offset + k];
            const uvt_mesh *m = &w->s->meshes[p->mesh];
            const uvt_face *f = &m->faces[p->face];
            int v;
            for (v = 0; v < f->n; v++) {
                uvt_vec3 q = m->positions[f->v[v]];
                uvt_real c[3];
                int a;
                c[0] = q.x;
                c[1] = q.y;
                c[2] = q.z;
                for (a = 0; a < 3; a++)
                    if (isfinite(c[a]) && !((uvt_real)nd->box[a] <= c[a] && c[a] <= (uvt_real)nd->box[3 + a]))
                        w->bad_corner++;
            }
        }
    }
}

/* Checks the tree of scene s (first_global: the mesh offsets given to the
 * build); prints what is wrong under `name`. */
static void check_tree(const char *name, const uvt__bvh_binary *b, const uvt_scene *s, const size_t *first_global)
{
    size_t n = count_faces(s), i;
    unsigned char *seen;
    long dup = 0, bad_global = 0;
    walk w;
    if (n == 0) {
        CHECK(b->n_nodes == 0 && b->nodes == NULL && b->prims == NULL);
        return;
    }
    memset(&w, 0, sizeof w);
    w.b = b;
    w.s = s;
    CHECK(b->n_nodes >= 1 && b->n_nodes <= 2 * n - 1);
    walk_node(&w, 0, 0);
    CHECK_INT(w.bad_child, 0);
    CHECK_INT(w.bad_box, 0);
    CHECK_INT(w.bad_leaf, 0);
    CHECK_INT(w.bad_corner, 0);
    CHECK_INT(w.next_prim, n);
    CHECK_INT(w.nodes, b->n_nodes);
    CHECK_INT(w.leaves, b->n_leaves);
    CHECK_INT(w.depth, b->max_depth);
    CHECK(b->max_depth <= UVT__BVH_SAH_DEPTH + 32);
    /* every face exactly once */
    seen = (unsigned char *)calloc(n, 1);
    if (!seen) abort();
    for (i = 0; i < n; i++) {
        const uvt__bvh_prim *p = &b->prims[i];
        size_t g;
        if (p->mesh >= s->n_meshes || p->face >= s->meshes[p->mesh].n_faces ||
            p->global != first_global[p->mesh] + p->face) {
            bad_global++;
            continue;
        }
        g = p->global - first_global[0];
        if (g >= n || seen[g]++) dup++;
    }
    free(seen);
    CHECK_INT(bad_global, 0);
    CHECK_INT(dup, 0);
    if (w.bad_child || w.bad_box || w.bad_leaf || w.bad_corner || dup || bad_global)
        fprintf(stderr, "    in %s\n", name);
}

/* ---- the reference builder and the SAH cost ------------------------------- */

typedef struct ref_item {
    double lo[3], hi[3], c[3], w;
    size_t id;
} ref_item;

static double area_d(const double lo[3], const double hi[3])
{
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0)) return 0;
    return dx * dy + dy * dz + dz * dx;
}

static void grow_d(double lo[3], double hi[3], const double plo[3], const double phi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = plo[k] < lo[k] ? plo[k] : lo[k];
        hi[k] = phi[k] > hi[k] ? phi[k] : hi[k];
    }
}

static void empty_d(double lo[3], double hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
}

static int sort_axis;

static int cmp_ref(const void *pa, const void *pb)
{
    const ref_item *a = (const ref_item *)pa, *b = (const ref_item *)pb;
    if (a->c[sort_axis] != b->c[sort_axis]) return a->c[sort_axis] < b->c[sort_axis] ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

/* The SAH cost, times the root's area, of the subtree over it[0 .. n-1]:
 * 16 bins per axis over the centroids' extent, one pass per axis, the
 * split of least cost (traversal UVT__BVH_TRAVERSE_COST, a face its test
 * cost), a leaf when that is cheaper and n <= UVT__BVH_MAX_LEAF, the
 * object median when no plane separates the centroids. */
static double ref_build(ref_item *it, size_t n, int depth)
{
    double lo[3], hi[3], clo[3], chi[3], total = 0, area, best;
    size_t i, mid = 0;
    int k, best_axis = -1, best_plane = 0;
    empty_d(lo, hi);
    empty_d(clo, chi);
    for (i = 0; i < n; i++) {
        grow_d(lo, hi, it[i].lo, it[i].hi);
        grow_d(clo, chi, it[i].c, it[i].c);
        total += it[i].w;
    }
    area = area_d(lo, hi);
    if (n <= 1) return area * total;
    best = total;
    for (k = 0; k < 3 && depth < UVT__BVH_SAH_DEPTH; k++) {
        double ext = chi[k] - clo[k], blo[16][3], bhi[16][3], bw[16];
        size_t bn[16];
        int b, p;
        if (!(ext > 0)) continue;
        for (b = 0; b < 16; b++) {
            empty_d(blo[b], bhi[b]);
            bw[b] = 0;
            bn[b] = 0;
        }
        for (i = 0; i < n; i++) {
            b = (int)((it[i].c[k] - clo[k]) / ext * 16);
            if (b > 15) b = 15;
            if (b < 0) b = 0;
            grow_d(blo[b], bhi[b], it[i].lo, it[i].hi);
            bw[b] += it[i].w;
            bn[b]++;
        }
        for (p = 1; p < 16; p++) {
            double llo[3], lhi[3], rlo[3], rhi[3], lw = 0, rw = 0, cost;
            size_t ln = 0, rn = 0;
            empty_d(llo, lhi);
            empty_d(rlo, rhi);
            for (b = 0; b < 16; b++) {
                if (b < p) {
                    grow_d(llo, lhi, blo[b], bhi[b]);
                    lw += bw[b];
                    ln += bn[b];
                } else {
                    grow_d(rlo, rhi, blo[b], bhi[b]);
                    rw += bw[b];
                    rn += bn[b];
                }
            }
            if (!ln || !rn) continue;
            cost = area > 0 ? UVT__BVH_TRAVERSE_COST + (area_d(llo, lhi) * lw + area_d(rlo, rhi) * rw) / area
                            : UVT__BVH_TRAVERSE_COST + total;
            if (cost < best || (best_axis < 0 && n > UVT__BVH_MAX_LEAF)) {
                best = cost;
                best_axis = k;
                best_plane = p;
            }
        }
    }
    if (best_axis >= 0 && (best < total || n > UVT__BVH_MAX_LEAF)) {
        /* stable: sort by bin, then by centroid (any order within a side) */
        sort_axis = best_axis;
        qsort(it, n, sizeof *it, cmp_ref);
        for (mid = 0; mid < n; mid++) {
            int b = (int)((it[mid].c[best_axis] - clo[best_axis]) / (chi[best_axis] - clo[best_axis]) * 16);
            if (b > 15) b = 15;
            if (b >= best_plane) break;
        }
    } else if (n <= UVT__BVH_MAX_LEAF) {
        return area * total;
    } else {
        sort_axis = 0;
        for (k = 1; k < 3; k++)
            if (chi[k] - clo[k] > chi[sort_axis] - clo[sort_axis]) sort_axis = k;
        qsort(it, n, sizeof *it, cmp_ref);
        mid = n / 2;
    }
    return UVT__BVH_TRAVERSE_COST * area + ref_build(it, mid, depth + 1) + ref_build(it + mid, n - mid, depth + 1);
}

static double ref_cost(const uvt_scene *s)
{
    size_t n = count_faces(s), m, f, i = 0;
    ref_item *it = (ref_item *)malloc(n * sizeof *it);
    double lo[3], hi[3], c;
    if (!it) abort();
    empty_d(lo, hi);
    for (m = 0; m < s->n_meshes; m++)
        for (f = 0; f < s->meshes[m].n_faces; f++, i++) {
            const uvt_face *fc = &s->meshes[m].faces[f];
            int v, k;
            empty_d(it[i].lo, it[i].hi);
            for (v = 0; v < fc->n; v++) {
                uvt_vec3 q = s->meshes[m].positions[fc->v[v]];
                double p[3];
                p[0] = q.x;
                p[1] = q.y;
                p[2] = q.z;
                grow_d(it[i].lo, it[i].hi, p, p);
            }
            for (k = 0; k < 3; k++) it[i].c[k] = 0.5 * it[i].lo[k] + 0.5 * it[i].hi[k];
            it[i].w = fc->n == 4 ? UVT__BVH_QUAD_COST : 1;
            it[i].id = i;
            grow_d(lo, hi, it[i].lo, it[i].hi);
        }
    c = ref_build(it, n, 0) / area_d(lo, hi);
    free(it);
    return c;
}

static double box_area(const float *b)
{
    double dx = (double)b[3] - b[0], dy = (double)b[4] - b[1], dz = (double)b[5] - b[2];
    return dx * dy + dy * dz + dz * dx;
}

/* The same cost of a built tree, from its (float) node boxes. */
static double tree_cost(const uvt__bvh_binary *b, const uvt_scene *s)
{
    double root = box_area(b->nodes[0].box), sum = 0;
    size_t i;
    for (i = 0; i < b->n_nodes; i++) {
        const uvt__bvh_node *nd = &b->nodes[i];
        double a = box_area(nd->box) / root;
        if (nd->count == 0) {
            sum += UVT__BVH_TRAVERSE_COST * a;
        } else {
            uint32_t k;
            for (k = 0; k < nd->count; k++) {
                const uvt__bvh_prim *p = &b->prims[nd->offset + k];
                sum += a * (s->meshes[p->mesh].faces[p->face].n == 4 ? UVT__BVH_QUAD_COST : 1);
            }
        }
    }
    return sum;
}

/* ---- tests ---------------------------------------------------------------- */

static bool same_tree(const uvt__bvh_binary *a, const uvt__bvh_binary *b, size_t n)
{
    return a->n_nodes == b->n_nodes && a->n_leaves == b->n_leaves && a->max_depth == b->max_depth &&
           a->scale == b->scale && memcmp(a->nodes, b->nodes, a->n_nodes * sizeof *a->nodes) == 0 &&
           memcmp(a->prims, b->prims, n * sizeof *a->prims) == 0;
}

/* FNV-1a over the tree's nodes and prims: printed, so that the SSE2 and
 * the portable build (make SIMD=portable) can be seen to build the same
 * bytes (bvh_build.c promises it; one program cannot run both paths). */
static unsigned long long tree_hash(const uvt__bvh_binary *b, size_t n)
{
    unsigned long long h = 1469598103934665603ull;
    const unsigned char *p = (const unsigned char *)b->nodes;
    size_t i;
    for (i = 0; i < b->n_nodes * sizeof *b->nodes; i++) h = (h ^ p[i]) * 1099511628211ull;
    p = (const unsigned char *)b->prims;
    for (i = 0; i < n * sizeof *b->prims; i++) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

/* Builds with 1, 2, 3, 8 and the default number of threads: the same
 * bytes each time; checks the tree, and its SAH cost against the
 * reference (ref: compare; max_ratio: the margin). */
static void test_scene(const char *name, const uvt_scene *s, const size_t *first_global, bool ref)
{
    static const int threads[4] = {2, 3, 8, 0};
    size_t n = count_faces(s);
    uvt__bvh_binary one, other;
    int i;
    CHECK_INT(uvt__bvh_build_binary_threads(s, first_global, n, 1, &one), UVT_OK);
    check_tree(name, &one, s, first_global);
    for (i = 0; i < 4; i++) {
        CHECK_INT(uvt__bvh_build_binary_threads(s, first_global, n, threads[i], &other), UVT_OK);
        if (!CHECK(same_tree(&one, &other, n)))
            fprintf(stderr, "    %s: %d threads give another tree than 1\n", name, threads[i]);
        uvt__bvh_binary_free(&other);
    }
    if (ref && n > 0) {
        double got = tree_cost(&one, s), want = ref_cost(s);
        printf("%-26s faces %7lu  nodes %7lu  depth %2d  SAH cost %.4f (reference %.4f, ratio %.4f)  tree %016llx\n",
               name, (unsigned long)n, (unsigned long)one.n_nodes, one.max_depth, got, want, got / want,
               tree_hash(&one, n));
        if (!CHECK(got <= 1.01 * want)) fprintf(stderr, "    %s: SAH cost %g, reference %g\n", name, got, want);
    }
    else if (n > 0)
        printf("%-26s faces %7lu  nodes %7lu  depth %2d  tree %016llx\n", name, (unsigned long)n,
               (unsigned long)one.n_nodes, one.max_depth, tree_hash(&one, n));
    uvt__bvh_binary_free(&one);
}

static void test_spot(void)
{
    static const char *const files[2] = {"spot_triangulated.obj", "spot_quadrangulated.obj"};
    int i;
    for (i = 0; i < 2; i++) {
        uvt_mesh m;
        uvt_scene s;
        size_t fg = 0;
        if (!test_load_spot(files[i], &m)) {
            printf("SKIP Spot (%s not found; set UVT_SPOT)\n", files[i]);
            continue;
        }
        s = scene_of(&m, 1);
        test_scene(i ? "Spot quads" : "Spot triangles", &s, &fg, true);
        uvt_mesh_free(&m);
    }
}

static void test_generated(void)
{
    uvt_mesh m[2];
    uvt_scene s;
    size_t fg[2] = {0, 0};
    m[0] = make_clusters(20000, 0);
    s = scene_of(m, 1);
    test_scene("clusters 2e4 triangles", &s, fg, true);
    uvt_mesh_free(&m[0]);
    m[0] = make_clusters(20000, 1);
    test_scene("clusters 2e4 with quads", &s, fg, true);
    uvt_mesh_free(&m[0]);

    /* two meshes after 7 spheres, large enough for subtrees on threads */
    m[0] = make_clusters(150000, 1);
    m[1] = make_clusters(30000, 0);
    fg[0] = 7;
    fg[1] = 7 + m[0].n_faces;
    s = scene_of(m, 2);
    test_scene("clusters 1.8e5, two meshes", &s, fg, false);
    uvt_mesh_free(&m[0]);
    uvt_mesh_free(&m[1]);
}

static void test_degenerate(void)
{
    uvt_mesh m[3];
    uvt_scene s;
    size_t fg[3] = {0, 0, 0}, i;
    uvt__bvh_binary b;
    const uvt_real inf = (uvt_real)INFINITY;

    /* no faces at all */
    s = scene_of(NULL, 0);
    CHECK_INT(uvt__bvh_build_binary_threads(&s, fg, 0, 2, &b), UVT_OK);
    CHECK(b.nodes == NULL && b.prims == NULL && b.n_nodes == 0 && b.scale == 0);
    uvt__bvh_binary_free(&b);
    uvt__bvh_binary_free(NULL);

    /* one face: a leaf at the root, its box the face's */
    m[0] = make_clusters(1, 0);
    s = scene_of(m, 1);
    test_scene("one triangle", &s, fg, false);
    CHECK_INT(uvt__bvh_build_binary_threads(&s, fg, 1, 1, &b), UVT_OK);
    CHECK_INT(b.n_nodes, 1);
    CHECK_INT(b.nodes[0].count, 1);
    uvt__bvh_binary_free(&b);
    uvt_mesh_free(&m[0]);

    /* 1000 copies of one triangle: no plane separates them; object-median
     * splits down to leaves of UVT__BVH_MAX_LEAF, depth about log2(1000/8) */
    m[0] = make_clusters(1000, 0);
    for (i = 0; i < m[0].n_faces; i++) {
        m[0].faces[i].v[0] = 0;
        m[0].faces[i].v[1] = 1;
        m[0].faces[i].v[2] = 2;
    }
    s = scene_of(m, 1);
    test_scene("1000 coincident triangles", &s, fg, false);
    CHECK_INT(uvt__bvh_build_binary_threads(&s, fg, 1000, 1, &b), UVT_OK);
    CHECK(b.max_depth <= 8);
    CHECK(b.n_leaves >= 1000 / UVT__BVH_MAX_LEAF);
    uvt__bvh_binary_free(&b);
    uvt_mesh_free(&m[0]);

    /* corners at infinity and NaN between finite faces, and an empty mesh
     * between two others: every face still in exactly one leaf, the finite
     * corners inside their boxes; scale ignores NaN */
    m[0] = make_clusters(300, 1);
    m[1] = make_clusters(0, 0);
    m[2] = make_clusters(200, 0);
    m[0].positions[m[0].faces[10].v[1]].x = inf;
    m[0].positions[m[0].faces[11].v[0]].y = -inf;
    m[0].positions[m[0].faces[12].v[2]].z = (uvt_real)NAN;
    m[2].positions[m[2].faces[0].v[0]] = uvt_v3((uvt_real)NAN, (uvt_real)NAN, (uvt_real)NAN);
    fg[0] = 0;
    fg[1] = 300;
    fg[2] = 300;
    s = scene_of(m, 3);
    test_scene("corners at inf and NaN", &s, fg, false);
    CHECK_INT(uvt__bvh_build_binary_threads(&s, fg, 500, 1, &b), UVT_OK);
    CHECK(isinf(b.scale));
    uvt__bvh_binary_free(&b);
    for (i = 0; i < 3; i++) uvt_mesh_free(&m[i]);
}

/* The faces the wide BVH keeps (lib/bvh.c, leaf_word). Triangles
 * (0, 0, 0), (x, 0, 0), (y u, y, 0) rotated about z by a random angle (so
 * the normal stays on z, |N| = |x y| up to rounding, and the edges are not
 * axis-aligned) at heights 0.001 k, with x y = 2^e (or 0.75 2^e) for
 * exponents e straddling 2^-100 and 2^100, subnormal or overflowing in
 * float, or zero area; quads among them with a corner at infinity or NaN
 * (set after the scene check, as uvt__bvh_build accepts any corner). Each
 * face must be kept exactly when the reference rule says so (a triangle:
 * finite corners and uvt__triangle_normal true; a quad: the per-quad half
 * of uvt_quad_hit accepts it, i.e. finite corners and not collapsed to a
 * line or a point, as the zero-area ones here are), once, with its own
 * corners in its packet lane or quad record (a quad's mirrored when
 * bilinear.h mirrors it). */
static void test_leaf_faces(void)
{
    static const double ex[] = {-100, -100.5, -99.5, 100, 100.5, 99.5, -126, -140, -150, 127, 128, 129, 0, 20};
    const size_t n = 600;
    uvt_mesh m;
    uvt_scene s;
    uvt__bvh bvh;
    size_t fg[1] = {0}, f, i, kept = 0, wrong = 0, expect = 0;
    unsigned char *seen;
    int l;
    memset(&m, 0, sizeof m);
    m.material = -1;
    m.positions = (uvt_vec3 *)malloc(4 * n * sizeof *m.positions);
    m.faces = (uvt_face *)calloc(n, sizeof *m.faces);
    seen = (unsigned char *)calloc(n, 1);
    if (!m.positions || !m.faces || !seen) abort();
    for (f = 0; f < n; f++) {
        uvt_face *fc = &m.faces[f];
        double e = ex[f % (sizeof ex / sizeof ex[0])], x = ldexp(1, (int)floor(e / 2)),
               y = ldexp(1, (int)ceil(e / 2)) * (e == floor(e) ? 1 + (rnd() < 0.5 ? 0 : 1e-6) : 0.75),
               a = 6.283185307179586 * rnd(), c = cos(a), sn = sin(a), u = rnd() - 0.5,
               px[4], py[4];
        int k;
        if (f % 7 == 3) y = 0; /* zero area */
        px[0] = 0, py[0] = 0, px[1] = x, py[1] = 0, px[2] = y * u, py[2] = y, px[3] = -x, py[3] = y;
        fc->n = f % 5 == 4 ? 4 : 3;
        for (k = 0; k < 4; k++) fc->vt[k] = fc->vn[k] = -1;
        for (k = 0; k < fc->n; k++) {
            double X = c * px[k] - sn * py[k], Y = sn * px[k] + c * py[k];
            m.positions[4 * f + (size_t)k] = uvt_v3((uvt_real)X, (uvt_real)Y, (uvt_real)(0.001 * (double)(f % 13)));
            fc->v[k] = (int32_t)(4 * f + (size_t)k);
        }
    }
    m.n_positions = 4 * n;
    m.n_faces = n;
    for (f = 9; f < n; f += 40) m.positions[4 * f + 1].x = (uvt_real)INFINITY;
    for (f = 24; f < n; f += 40) m.positions[4 * f + 2].y = (uvt_real)NAN;
    s = scene_of(&m, 1);
    CHECK_INT(uvt__bvh_build(&bvh, &s, fg), UVT_OK);
    for (i = 0; i < bvh.n_tri4; i++)
        for (l = 0; l < 4; l++) {
            const uvt__bvh_tri4 *pk = &bvh.tri4[i];
            uint32_t g = pk->global[l];
            int v;
            if (g >= n || m.faces[g].n != 3) {
                wrong++;
                continue;
            }
            if (l == 0 || g != pk->global[0]) {
                if (seen[g]++) wrong++;
                kept++;
            }
            for (v = 0; v < 3; v++) {
                uvt_vec3 p = m.positions[m.faces[g].v[v]];
                if (!(pk->p[3 * v][l] == p.x && pk->p[3 * v + 1][l] == p.y && pk->p[3 * v + 2][l] == p.z))
                    wrong++;
            }
        }
    for (i = 0; i < bvh.n_quads; i++) {
        const uvt__bvh_quad *q = &bvh.quads[i];
        int v;
        if (q->global >= n || m.faces[q->global].n != 4) {
            wrong++;
            continue;
        }
        if (seen[q->global]++) wrong++;
        kept++;
        {
            /* Stored mirrored (corners 1 0 3 2) exactly when p2 - p1 is the
             * shorter end ruling (bilinear.h). */
            static const int order[2][4] = {{0, 1, 2, 3}, {1, 0, 3, 2}};
            const uvt_vec3 *c = m.positions;
            const int32_t *fv = m.faces[q->global].v;
            bool mir = uvt_v3_length2(uvt_v3_sub(c[fv[2]], c[fv[1]])) < uvt_v3_length2(uvt_v3_sub(c[fv[3]], c[fv[0]]));
            if (q->mirror != (uint32_t)mir) wrong++;
            for (v = 0; v < 4; v++) {
                uvt_vec3 p = c[fv[order[mir][v]]];
                if (!(q->p[v].x == p.x && q->p[v].y == p.y && q->p[v].z == p.z)) wrong++;
            }
        }
    }
    for (f = 0; f < n; f++) {
        const uvt_face *fc = &m.faces[f];
        const uvt_vec3 *p = m.positions;
        bool fin = true, keep;
        uvt_vec3 nrm;
        int k;
        for (k = 0; k < fc->n; k++) fin = fin && uvt_v3_is_finite(p[fc->v[k]]);
        if (fc->n == 4) {
            uvt_quad q;
            uvt_vec3 pp[4];
            bool mir;
            for (k = 0; k < 4; k++) q.p[k] = p[fc->v[k]];
            keep = uvt__bl_prepare(q, pp, &mir);
            if (!keep && fin) {
                /* Left out as collapsed: uvt_quad_hit misses it, also
                 * aimed at its corners and its centre. */
                for (k = 0; k < 5; k++) {
                    uvt_vec3 to = k < 4 ? q.p[k] : uvt_quad_point(q, (uvt_real)0.5, (uvt_real)0.5);
                    uvt_vec3 o = uvt_v3_add(to, uvt_v3(UVT_R(0.25), UVT_R(-0.5), 1));
                    if (uvt_quad_hit(q, uvt_ray_make(o, uvt_v3_sub(to, o)), 0, 10, NULL)) wrong++;
                }
            }
        } else {
            keep = fin && uvt__triangle_normal(p[fc->v[0]], p[fc->v[1]], p[fc->v[2]], &nrm);
        }
        if (keep) expect++;
        if (keep != (seen[f] != 0)) {
            if (wrong < 5)
                printf("  leaf faces: face %lu (n = %d, exponent %g) %s, expected %s\n", (unsigned long)f,
                       fc->n, ex[f % (sizeof ex / sizeof ex[0])], seen[f] ? "kept" : "left out",
                       keep ? "kept" : "left out");
            wrong++;
        }
    }
    CHECK_INT(wrong, 0);
    CHECK_INT(kept, expect);
    CHECK(expect > n / 2 && expect < n - 50); /* both outcomes occur */
    CHECK(bvh.n_mixed > 0);
    printf("leaf faces: %lu of %lu kept, %lu packets, %lu quads, %lu mixed leaves\n", (unsigned long)kept,
           (unsigned long)n, (unsigned long)bvh.n_tri4, (unsigned long)bvh.n_quads, (unsigned long)bvh.n_mixed);
    uvt__bvh_free(&bvh);
    uvt__bvh_free(NULL);
    free(seen);
    uvt_mesh_free(&m);
}

int main(void)
{
    test_degenerate();
    test_leaf_faces();
    test_spot();
    test_generated();
    return check_done();
}
