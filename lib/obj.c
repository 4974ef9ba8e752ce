/* obj.c - a strict reader for the Wavefront OBJ subset documented in
 * include/uvtrace/obj.h: positions, texture coordinates, normals and faces.
 *
 * One pass over the text, line by line; numbers go through strtod/strtof on
 * a bounded copy of the token after a grammar check, so "1.0abc", "0x10",
 * "nan" and "inf" are rejected instead of being half-read.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "robust.h"
#include "reader.h"
#include "uvtrace/obj.h"

typedef struct obj_parser {
    uvt__reader r; /* name, diag, line, and the segments of a joined line */
    uvt_mesh *mesh;
    size_t cap_pos, cap_uv, cap_nrm, cap_face;
    int32_t *corners; /* 3 per corner of the current face: v, vt, vn */
    size_t cap_corners;
    /* A line continued with '\': its physical lines joined in join[] (their
     * offsets and line numbers in r.seg_off, r.seg_line). */
    char *join;
    size_t join_len, join_cap;
    /* mtllib / usemtl, when asked for (refs not NULL) */
    uvt_obj_refs *refs;
    int32_t cur_mtl;
    size_t cap_libs, cap_names, cap_fmat;
} obj_parser;

/* Grows *arr (element size elem, capacity *cap) to hold one more than
 * count; the capacity doubles from 64. */
static uvt_status obj_grow(void **arr, size_t *cap, size_t count, size_t elem)
{
    size_t ncap, bytes;
    void *q;
    if (count < *cap) return UVT_OK;
    ncap = *cap ? 2 * *cap : 64;
    if (!uvt__mul_size(ncap, elem, &bytes)) return UVT_ERR_NOMEM;
    q = realloc(*arr, bytes);
    if (!q) return UVT_ERR_NOMEM;
    *arr = q;
    *cap = ncap;
    return UVT_OK;
}

static uvt_status obj_nomem(obj_parser *p)
{
    return uvt__reader_fail(&p->r, UVT_ERR_NOMEM, 0, "out of memory");
}

/* v, vt, vn: every argument is a number; bit k of `allowed` says k
 * numbers are accepted (v: 3, 4 or 6; vt: 1 to 3; vn: 3). */
static uvt_status obj_numbers(obj_parser *p, const uvt__token *kw, const char *line, const char *s,
                              const char *e, unsigned allowed, uvt_real *x, int *count)
{
    uvt__token tok[8];
    bool more;
    size_t n = uvt__tokens(line, s, e, tok, 8, &more), i;
    int lo = 0, hi = 0;
    for (i = 0; i < 8; i++)
        if (allowed & (1u << i)) {
            if (!lo) lo = (int)i;
            hi = (int)i;
        }
    for (i = 0; i < n; i++) {
        uvt_status st = uvt__reader_number(&p->r, &tok[i], &x[i]);
        if (st) return st;
    }
    if ((int)n < lo)
        return uvt__reader_count_fail(&p->r, kw, lo, 0, (int)n);
    if (more || (int)n > hi)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[hi].col,
                                "too many numbers after '%.*s' (at most %d)", (int)kw->n, kw->s,
                                hi);
    if (!(allowed & (1u << n)))
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "'%.*s' takes 3, 4 or 6 numbers, got %d", (int)kw->n, kw->s,
                                (int)n);
    *count = (int)n;
    return UVT_OK;
}

/* One corner index: [-] digits, then the position after it in *i. Returns
 * 0 and the value, or -1 when there are no digits. */
static int obj_index(const char *s, size_t n, size_t *i, long long *val)
{
    bool neg = false;
    long long v = 0;
    size_t d = 0;
    if (*i < n && s[*i] == '-') neg = true, (*i)++;
    while (*i < n && s[*i] >= '0' && s[*i] <= '9') {
        if (v < 10000000000LL) v = v * 10 + (s[*i] - '0');
        (*i)++, d++;
    }
    if (d == 0) return -1;
    *val = neg ? -v : v;
    return 0;
}

/* Turns an OBJ index (1-based, or negative = relative) into a 0-based one;
 * text/n is the index as written, for the message. */
static uvt_status obj_resolve(obj_parser *p, long long v, size_t count, const char *what,
                              const char *text, size_t n, int col, int32_t *out)
{
    int shown = n > 24 ? 24 : (int)n;
    if (v == 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                                "%s index 0 is not valid (OBJ indices start at 1)", what);
    if (v > 0 && (unsigned long long)v <= count) {
        *out = (int32_t)(v - 1);
        return UVT_OK;
    }
    if (v < 0 && (unsigned long long)(-v) <= count) {
        *out = (int32_t)((long long)count + v);
        return UVT_OK;
    }
    return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                            "%s index %.*s%s is out of range (%lu defined so far)", what, shown,
                            text, (size_t)shown < n ? "..." : "", (unsigned long)count);
}

static uvt_status obj_push_face(obj_parser *p, const int32_t *c0, const int32_t *c1,
                                const int32_t *c2, const int32_t *c3)
{
    uvt_mesh *m = p->mesh;
    uvt_face *f;
    const int32_t *c[4];
    int k;
    if (m->n_faces >= (size_t)UVT_OBJ_MAX_ELEMENTS)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, 1, "more than %ld faces",
                                (long)UVT_OBJ_MAX_ELEMENTS);
    if (obj_grow((void **)&m->faces, &p->cap_face, m->n_faces, sizeof *m->faces))
        return obj_nomem(p);
    if (p->refs) {
        if (obj_grow((void **)&m->face_materials, &p->cap_fmat, m->n_faces, sizeof *m->face_materials))
            return obj_nomem(p);
        m->face_materials[m->n_faces] = p->cur_mtl;
    }
    f = &m->faces[m->n_faces++];
    c[0] = c0, c[1] = c1, c[2] = c2, c[3] = c3;
    f->n = c3 ? 4 : 3;
    for (k = 0; k < 4; k++) {
        f->v[k] = k < f->n ? c[k][0] : -1;
        f->vt[k] = k < f->n ? c[k][1] : -1;
        f->vn[k] = k < f->n ? c[k][2] : -1;
    }
    return UVT_OK;
}

/* ---- Polygons of 5 or more corners: ear clipping --------------------------
 *
 * Meisters' two-ears theorem (G. H. Meisters, "Polygons have ears", Amer.
 * Math. Monthly 82, 1975): every simple polygon of k >= 4 corners has two
 * non-overlapping ears, corners b whose triangle (a, b, c) with its two
 * neighbours is convex and holds no other corner; cutting one off leaves a
 * simple polygon of k - 1 corners, so k - 2 cuts triangulate it. It
 * suffices to test the reflex (and straight) corners against the candidate
 * triangle: if none lies in it, no corner does (D. Eberly, "Triangulation by
 * Ear Clipping", Geometric Tools, 2002).
 *
 * The polygon is cut in 2D: its Newell normal N = sum over corners of
 * (p_i - p_0) x (p_i+1 - p_0) (twice its vector area; M. Newell, see Sutherland,
 * Sproull, Schumacker, "A Characterization of Ten Hidden-Surface Algorithms",
 * 1974) picks the axis along which it is largest, and dropping that
 * coordinate projects the polygon onto a plane where it keeps its shape up
 * to an affine map. The projected coordinates are the input numbers
 * themselves, so every orientation test (uvt__orient2d, exact) is the true
 * answer for the projected outline: a simple projected outline is always
 * triangulated exactly, with no triangle outside it and no gap. */

typedef struct obj_ring {
    double x, y;   /* the projected corner */
    int prev, next;
    int convex;    /* sign of the turn at this corner times the winding: 1, 0 or -1 */
} obj_ring;

static int obj_turn(const obj_ring *r, int i, int s)
{
    const obj_ring *a = &r[r[i].prev], *b = &r[i], *c = &r[r[i].next];
    return s * uvt__orient2d(a->x, a->y, b->x, b->y, c->x, c->y);
}

static bool obj_same_point(const obj_ring *a, const obj_ring *b)
{
    return a->x == b->x && a->y == b->y;
}

/* Is convex corner i an ear: no reflex or straight corner of the remaining
 * polygon inside or on its triangle? Corners at the same point as one of
 * the triangle's (the two ends of a slit or a bridge) do not count. */
static bool obj_is_ear(const obj_ring *r, int i, int s)
{
    const obj_ring *a = &r[r[i].prev], *b = &r[i], *c = &r[r[i].next];
    int j;
    for (j = r[c - r].next; j != r[i].prev; j = r[j].next) {
        const obj_ring *q = &r[j];
        if (q->convex > 0 || obj_same_point(q, a) || obj_same_point(q, b) || obj_same_point(q, c))
            continue;
        if (s * uvt__orient2d(a->x, a->y, b->x, b->y, q->x, q->y) >= 0 &&
            s * uvt__orient2d(b->x, b->y, c->x, c->y, q->x, q->y) >= 0 &&
            s * uvt__orient2d(c->x, c->y, a->x, a->y, q->x, q->y) >= 0)
            return false;
    }
    return true;
}

static uvt_status obj_triangulate(obj_parser *p, size_t nc)
{
    const uvt_vec3 *P = p->mesh->positions;
    const int32_t *C = p->corners;
    obj_ring *r;
    double n[3] = {0, 0, 0}, best = -1;
    int axis = 2, s, cur, left = (int)nc, k;
    size_t i;
    uvt_status st = UVT_OK;
    uvt_vec3 p0 = P[C[0]];
    for (i = 1; i + 1 < nc; i++) {
        double ax = (double)P[C[3 * i]].x - p0.x, ay = (double)P[C[3 * i]].y - p0.y,
               az = (double)P[C[3 * i]].z - p0.z;
        double bx = (double)P[C[3 * i + 3]].x - p0.x, by = (double)P[C[3 * i + 3]].y - p0.y,
               bz = (double)P[C[3 * i + 3]].z - p0.z;
        n[0] += ay * bz - az * by;
        n[1] += az * bx - ax * bz;
        n[2] += ax * by - ay * bx;
    }
    for (k = 0; k < 3; k++)
        if (fabs(n[k]) > best) best = fabs(n[k]), axis = k;
    /* Seen from the side N points to, the outline runs counter-clockwise in
     * the (x, y), (y, z) or (z, x) plane when N's component is positive. */
    s = n[axis] < 0 ? -1 : 1;
    r = malloc(nc * sizeof *r);
    if (!r) return obj_nomem(p);
    for (i = 0; i < nc; i++) {
        uvt_vec3 q = P[C[3 * i]];
        r[i].x = axis == 0 ? q.y : axis == 1 ? q.z : q.x;
        r[i].y = axis == 0 ? q.z : axis == 1 ? q.x : q.y;
        r[i].prev = (int)((i + nc - 1) % nc);
        r[i].next = (int)((i + 1) % nc);
    }
    for (i = 0; i < nc; i++) r[i].convex = obj_turn(r, (int)i, s);
    cur = 1;
    while (left > 3 && !st) {
        int j = cur, pick = -1, steps;
        /* The first straight corner (its triangle has no area, and cutting
         * it leaves the same outline) or convex ear from cur on; cur moves
         * on to the next corner after a cut, so a convex polygon becomes the
         * fan (1 2 3) (1 3 4) ... of its first corner. */
        for (steps = 0; steps < left && pick < 0; steps++, j = r[j].next)
            if (r[j].convex == 0 || (r[j].convex > 0 && obj_is_ear(r, j, s))) pick = j;
        /* No ear: the outline is not simple (it crosses or overlaps
         * itself). Cut the first convex corner, else cur; every cut still
         * uses only the polygon's corners and removes one of them. */
        for (steps = 0, j = cur; pick < 0 && steps < left; steps++, j = r[j].next)
            if (r[j].convex > 0) pick = j;
        if (pick < 0) pick = cur;
        st = obj_push_face(p, &C[3 * r[pick].prev], &C[3 * pick], &C[3 * r[pick].next], NULL);
        r[r[pick].prev].next = r[pick].next;
        r[r[pick].next].prev = r[pick].prev;
        left--;
        cur = r[pick].next;
        r[r[pick].prev].convex = obj_turn(r, r[pick].prev, s);
        r[cur].convex = obj_turn(r, cur, s);
    }
    if (!st) st = obj_push_face(p, &C[3 * r[cur].prev], &C[3 * cur], &C[3 * r[cur].next], NULL);
    free(r);
    return st;
}

static uvt_status obj_face(obj_parser *p, const uvt__token *kw, const char *line, const char *s,
                           const char *e)
{
    uvt_mesh *m = p->mesh;
    size_t nc = 0;
    bool has_vt = false, has_vn = false;
    uvt_status st;
    for (;;) {
        uvt__token t;
        bool more;
        size_t i = 0, a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
        long long iv, it = 0, in = 0;
        int form; /* bit 1: vt present, bit 2: vn present */
        int32_t *c;
        const char *after;
        if (uvt__tokens(line, s, e, &t, 1, &more) == 0) break;
        after = t.s + t.n;
        if (obj_index(t.s, t.n, &i, &iv) != 0) goto bad_corner;
        b[0] = i;
        form = 0;
        if (i < t.n) {
            if (t.s[i] != '/') goto bad_corner;
            i++;
            if (i < t.n && t.s[i] != '/') {
                a[1] = i;
                if (obj_index(t.s, t.n, &i, &it) != 0) goto bad_corner;
                b[1] = i;
                form |= 1;
            }
            if (i < t.n) {
                if (t.s[i] != '/') goto bad_corner;
                i++;
                a[2] = i;
                if (obj_index(t.s, t.n, &i, &in) != 0 || i != t.n) goto bad_corner;
                b[2] = i;
                form |= 2;
            } else if (!(form & 1)) {
                goto bad_corner; /* "3/" */
            }
        }
        if (nc == 0) {
            has_vt = (form & 1) != 0;
            has_vn = (form & 2) != 0;
        } else if (has_vt != ((form & 1) != 0)) {
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t.col,
                                    "face mixes corners with and without texture coordinates");
        } else if (has_vn != ((form & 2) != 0)) {
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t.col,
                                    "face mixes corners with and without normals");
        }
        if (obj_grow((void **)&p->corners, &p->cap_corners, 3 * nc + 2, sizeof *p->corners))
            return obj_nomem(p);
        c = &p->corners[3 * nc];
        st = obj_resolve(p, iv, m->n_positions, "vertex", t.s, b[0], t.col, &c[0]);
        if (st) return st;
        c[1] = c[2] = -1;
        if (form & 1) {
            st = obj_resolve(p, it, m->n_uvs, "texture coordinate", t.s + a[1], b[1] - a[1],
                             t.col + (int)a[1], &c[1]);
            if (st) return st;
        }
        if (form & 2) {
            st = obj_resolve(p, in, m->n_normals, "normal", t.s + a[2], b[2] - a[2],
                             t.col + (int)a[2], &c[2]);
            if (st) return st;
        }
        nc++;
        s = after;
        continue;
    bad_corner:
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t.col,
                                "malformed face corner '%.*s' (expected v, v/vt, v//vn or v/vt/vn)",
                                t.n > 40 ? 40 : (int)t.n, t.s);
    }
    if (nc < 3)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "a face needs at least 3 corners, got %lu", (unsigned long)nc);
    if (nc > (size_t)UVT_OBJ_MAX_CORNERS)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, kw->col, "a face has more than %d corners",
                                UVT_OBJ_MAX_CORNERS);
    if (nc <= 4)
        return obj_push_face(p, &p->corners[0], &p->corners[3], &p->corners[6],
                             nc == 4 ? &p->corners[9] : NULL);
    return obj_triangulate(p, nc);
}

/* A name as a uvt_obj_name (copied); the name's bytes must be printable
 * (no control characters: checked for the whole line already). */
static uvt_status obj_add_name(obj_parser *p, uvt_obj_name **arr, size_t *n, size_t *cap,
                               const uvt__token *t)
{
    uvt_obj_name *e;
    if (t->n > (size_t)UVT_OBJ_MAX_NAME)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, t->col, "name is longer than %d bytes",
                                UVT_OBJ_MAX_NAME);
    if (*n >= (size_t)UVT_OBJ_MAX_NAMES)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, t->col,
                                "more than %d material names or libraries", UVT_OBJ_MAX_NAMES);
    if (obj_grow((void **)arr, cap, *n, sizeof **arr)) return obj_nomem(p);
    e = &(*arr)[*n];
    e->name = malloc(t->n + 1);
    if (!e->name) return obj_nomem(p);
    memcpy(e->name, t->s, t->n);
    e->name[t->n] = '\0';
    uvt__reader_where(&p->r, t->col, &e->line, &e->column); /* where the token is */
    (*n)++;
    return UVT_OK;
}

/* usemtl name: the faces that follow have this material. */
static uvt_status obj_usemtl(obj_parser *p, const uvt__token *kw, const char *line, const char *s,
                             const char *e)
{
    uvt__token t[2];
    bool more;
    size_t n = uvt__tokens(line, s, e, t, 2, &more), i;
    uvt_obj_refs *r = p->refs;
    if (n == 0) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                        "expected a material name after 'usemtl'");
    if (n > 1)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t[1].col,
                                "'usemtl' takes one material name (names with spaces are not supported)");
    for (i = 0; i < r->n_materials; i++)
        if (strlen(r->materials[i].name) == t[0].n && memcmp(r->materials[i].name, t[0].s, t[0].n) == 0)
            break;
    if (i == r->n_materials) {
        uvt_status st = obj_add_name(p, &r->materials, &r->n_materials, &p->cap_names, &t[0]);
        if (st) return st;
    }
    p->cur_mtl = (int32_t)i;
    return UVT_OK;
}

/* mtllib file [file ...] */
static uvt_status obj_mtllib(obj_parser *p, const uvt__token *kw, const char *line, const char *s,
                             const char *e)
{
    uvt__token t;
    bool more;
    size_t got = 0;
    uvt_obj_refs *r = p->refs;
    while (uvt__tokens(line, s, e, &t, 1, &more) == 1) {
        uvt_status st = obj_add_name(p, &r->mtllibs, &r->n_mtllibs, &p->cap_libs, &t);
        if (st) return st;
        s = t.s + t.n;
        got++;
    }
    if (!got) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                      "expected an MTL file name after 'mtllib'");
    return UVT_OK;
}

static uvt_status obj_line(obj_parser *p, const char *line, const char *e)
{
    uvt_mesh *m = p->mesh;
    const char *s;
    uvt__token kw;
    bool more;
    uvt_real x[8];
    int n;
    uvt_status st;
    if ((st = uvt__reader_no_controls(&p->r, line, e)) != UVT_OK) return st;
    if (uvt__tokens(line, line, e, &kw, 1, &more) == 0) return UVT_OK;
    s = kw.s + kw.n;
    if ((st = uvt__reader_keyword(&p->r, &kw, "OBJ")) != UVT_OK) return st;
    if (kw.n == 1 && kw.s[0] == 'v') {
        st = obj_numbers(p, &kw, line, s, e, 0x58u, x, &n);
        if (st) return st;
        if (m->n_positions >= (size_t)UVT_OBJ_MAX_ELEMENTS)
            return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, kw.col, "more than %ld vertices",
                                    (long)UVT_OBJ_MAX_ELEMENTS);
        if (obj_grow((void **)&m->positions, &p->cap_pos, m->n_positions, sizeof *m->positions))
            return obj_nomem(p);
        m->positions[m->n_positions++] = uvt_v3(x[0], x[1], x[2]);
    } else if (kw.n == 2 && kw.s[0] == 'v' && kw.s[1] == 't') {
        st = obj_numbers(p, &kw, line, s, e, 0x0Eu, x, &n);
        if (st) return st;
        if (m->n_uvs >= (size_t)UVT_OBJ_MAX_ELEMENTS)
            return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, kw.col,
                                    "more than %ld texture coordinates",
                                    (long)UVT_OBJ_MAX_ELEMENTS);
        if (obj_grow((void **)&m->uvs, &p->cap_uv, m->n_uvs, sizeof *m->uvs)) return obj_nomem(p);
        m->uvs[m->n_uvs++] = uvt_v2(x[0], n >= 2 ? x[1] : 0);
    } else if (kw.n == 2 && kw.s[0] == 'v' && kw.s[1] == 'n') {
        st = obj_numbers(p, &kw, line, s, e, 0x08u, x, &n);
        if (st) return st;
        if (m->n_normals >= (size_t)UVT_OBJ_MAX_ELEMENTS)
            return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, kw.col, "more than %ld normals",
                                    (long)UVT_OBJ_MAX_ELEMENTS);
        if (obj_grow((void **)&m->normals, &p->cap_nrm, m->n_normals, sizeof *m->normals))
            return obj_nomem(p);
        m->normals[m->n_normals++] = uvt_v3(x[0], x[1], x[2]);
    } else if (kw.n == 1 && kw.s[0] == 'f') {
        return obj_face(p, &kw, line, s, e);
    } else if (p->refs && kw.n == 6 && memcmp(kw.s, "usemtl", 6) == 0) {
        return obj_usemtl(p, &kw, line, s, e);
    } else if (p->refs && kw.n == 6 && memcmp(kw.s, "mtllib", 6) == 0) {
        return obj_mtllib(p, &kw, line, s, e);
    }
    /* Everything else (g, o, s, l, p, vp, extensions; usemtl and mtllib
     * unless asked for) is ignored. */
    return UVT_OK;
}

/* Appends the physical line [b, e) to the joined line, its final '\'
 * (when cont) turned into a space. */
static uvt_status obj_join(obj_parser *p, const char *b, const char *e, bool cont)
{
    size_t n = (size_t)(e - b);
    if (p->join_len + n > (size_t)UVT_OBJ_MAX_LINE) {
        p->r.n_segs = 0;
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, 0,
                                "continued line is longer than %d bytes in all", UVT_OBJ_MAX_LINE);
    }
    if (p->r.n_segs == p->r.cap_segs) {
        size_t ncap = p->r.cap_segs ? 2 * p->r.cap_segs : 8;
        size_t *off = realloc(p->r.seg_off, ncap * sizeof *off);
        int *ln;
        if (!off) return obj_nomem(p);
        p->r.seg_off = off;
        ln = realloc(p->r.seg_line, ncap * sizeof *ln);
        if (!ln) return obj_nomem(p);
        p->r.seg_line = ln;
        p->r.cap_segs = ncap;
    }
    if (p->join_len + n + 1 > p->join_cap) {
        size_t ncap = 2 * (p->join_len + n + 1);
        char *q = realloc(p->join, ncap);
        if (!q) return obj_nomem(p);
        p->join = q;
        p->join_cap = ncap;
    }
    p->r.seg_off[p->r.n_segs] = p->join_len;
    p->r.seg_line[p->r.n_segs] = p->r.line;
    p->r.n_segs++;
    memcpy(p->join + p->join_len, b, n);
    if (cont) p->join[p->join_len + n - 1] = ' ';
    p->join_len += n;
    return UVT_OK;
}

/* Gives back the unused tail of a growable array (a failed shrink keeps
 * the larger block, which is harmless). */
static void *obj_shrink(void *arr, size_t count, size_t elem)
{
    void *q;
    if (!arr || count == 0) {
        free(arr);
        return NULL;
    }
    q = realloc(arr, count * elem);
    return q ? q : arr;
}

void uvt_obj_refs_free(uvt_obj_refs *refs)
{
    size_t i;
    if (!refs) return;
    for (i = 0; i < refs->n_mtllibs; i++) free(refs->mtllibs[i].name);
    for (i = 0; i < refs->n_materials; i++) free(refs->materials[i].name);
    free(refs->mtllibs);
    free(refs->materials);
    memset(refs, 0, sizeof *refs);
    refs->mtllibs = refs->materials = NULL;
}

static uvt_status obj_parse(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                            uvt_obj_refs *refs, uvt_diag *diag);

uvt_status uvt_mesh_parse_obj(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                              uvt_diag *diag)
{
    return obj_parse(text, len, name, mesh, NULL, diag);
}

uvt_status uvt_mesh_parse_obj_refs(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                                   uvt_obj_refs *refs, uvt_diag *diag)
{
    uvt_status st;
    if (!refs) {
        if (mesh) uvt_mesh_init(mesh);
        return uvt__fail(diag, UVT_ERR_ARG, name ? name : "<obj>", 0, 0, "no refs to fill");
    }
    memset(refs, 0, sizeof *refs);
    refs->mtllibs = refs->materials = NULL;
    st = obj_parse(text, len, name, mesh, refs, diag);
    if (st) uvt_obj_refs_free(refs);
    return st;
}

static uvt_status obj_parse(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                            uvt_obj_refs *refs, uvt_diag *diag)
{
    obj_parser p;
    const char *s, *end;
    uvt_status st = UVT_OK;
    if (!name) name = "<obj>";
    if (!mesh) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no mesh to read into");
    uvt_mesh_init(mesh);
    st = uvt__reader_text(text, len, UVT_OBJ_MAX_FILE, "UTF-8 (or ASCII)", name, diag, &s, &end);
    if (st) return st;
    memset(&p, 0, sizeof p);
    p.corners = NULL;
    p.join = NULL;
    p.refs = refs;
    p.cur_mtl = -1;
    uvt__reader_init(&p.r, name, diag);
    p.mesh = mesh;
    while (s < end && !st) {
        const char *b = s, *nl = memchr(s, '\n', (size_t)(end - s));
        const char *e = nl ? nl : end;
        bool cont;
        p.r.line++;
        s = nl ? nl + 1 : end;
        if (e > b && e[-1] == '\r') e--;
        if (e - b > UVT_OBJ_MAX_LINE) {
            p.r.n_segs = 0;
            st = uvt__reader_fail(&p.r, UVT_ERR_LIMIT, UVT_OBJ_MAX_LINE + 1,
                                  "line is longer than %d bytes", UVT_OBJ_MAX_LINE);
            break;
        }
        /* '\' as the last byte continues the line onto the next one (but
         * not at the end of a comment, where it is the comment's own) */
        cont = e > b && e[-1] == '\\' && !memchr(b, '#', (size_t)(e - b));
        if (!cont && !p.r.n_segs) {
            st = obj_line(&p, b, e);
            continue;
        }
        st = obj_join(&p, b, e, cont);
        if (!st && (!cont || s == end)) {
            st = obj_line(&p, p.join, p.join + p.join_len);
            p.r.n_segs = 0;
            p.join_len = 0;
        }
    }
    free(p.join);
    uvt__reader_free(&p.r);
    free(p.corners);
    if (st) {
        uvt_mesh_free(mesh);
        return st;
    }
    mesh->positions = obj_shrink(mesh->positions, mesh->n_positions, sizeof *mesh->positions);
    mesh->uvs = obj_shrink(mesh->uvs, mesh->n_uvs, sizeof *mesh->uvs);
    mesh->normals = obj_shrink(mesh->normals, mesh->n_normals, sizeof *mesh->normals);
    mesh->faces = obj_shrink(mesh->faces, mesh->n_faces, sizeof *mesh->faces);
    if (mesh->face_materials)
        mesh->face_materials = obj_shrink(mesh->face_materials, mesh->n_faces,
                                          sizeof *mesh->face_materials);
    st = uvt_mesh_split_quads(mesh);
    if (st) {
        uvt_mesh_free(mesh);
        return uvt__fail(diag, st, name, 0, 0, "%s while splitting folded quads",
                         st == UVT_ERR_LIMIT ? "too many faces or vertices" : "out of memory");
    }
    return UVT_OK;
}

uvt_status uvt_mesh_load_obj_refs(const char *path, uvt_mesh *mesh, uvt_obj_refs *refs,
                                  uvt_diag *diag)
{
    char *buf;
    size_t len;
    uvt_status st;
    if (refs) memset(refs, 0, sizeof *refs), refs->mtllibs = refs->materials = NULL;
    if (!path || !mesh || !refs) {
        if (mesh) uvt_mesh_init(mesh);
        return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0, "no path, mesh or refs given");
    }
    uvt_mesh_init(mesh);
    st = uvt__read_file(path, (size_t)UVT_OBJ_MAX_FILE, &buf, &len, diag);
    if (st) return st;
    st = uvt_mesh_parse_obj_refs(buf, len, path, mesh, refs, diag);
    free(buf);
    return st;
}

uvt_status uvt_mesh_load_obj(const char *path, uvt_mesh *mesh, uvt_diag *diag)
{
    char *buf;
    size_t len;
    uvt_status st;
    if (!path || !mesh) {
        if (mesh) uvt_mesh_init(mesh);
        return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0, "no path or no mesh given");
    }
    uvt_mesh_init(mesh);
    st = uvt__read_file(path, (size_t)UVT_OBJ_MAX_FILE, &buf, &len, diag);
    if (st) return st;
    st = uvt_mesh_parse_obj(buf, len, path, mesh, diag);
    free(buf);
    return st;
}
