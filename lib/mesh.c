/* mesh.c - what a mesh is, apart from any file format: its lifetime
 * (uvt_mesh_init, uvt_mesh_free), the split of folded quads into triangles
 * and smooth vertex normals. The OBJ reader (obj.c) and the scene builders
 * (scene.c) both use it. Documented in include/uvtrace/mesh.h.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "uvtrace/mesh.h"
#include "uvtrace/quad.h"

void uvt_mesh_init(uvt_mesh *mesh)
{
    if (!mesh) return;
    memset(mesh, 0, sizeof *mesh);
    mesh->positions = NULL;
    mesh->uvs = NULL;
    mesh->normals = NULL;
    mesh->faces = NULL;
    mesh->face_materials = NULL;
    mesh->material = -1;
}

void uvt_mesh_free(uvt_mesh *mesh)
{
    if (!mesh) return;
    free(mesh->positions);
    free(mesh->uvs);
    free(mesh->normals);
    free(mesh->faces);
    free(mesh->face_materials);
    uvt_mesh_init(mesh);
}

/* ---- Folded quads (uvt_quad_classify) become two triangles --------------- */

static bool mesh_valid(const uvt_mesh *m)
{
    size_t i;
    int k;
    if ((m->n_positions && !m->positions) || (m->n_faces && !m->faces) ||
        (m->n_uvs && !m->uvs) || (m->n_normals && !m->normals))
        return false;
    for (i = 0; i < m->n_faces; i++) {
        const uvt_face *f = &m->faces[i];
        if (f->n != 3 && f->n != 4) return false;
        for (k = 0; k < f->n; k++) {
            if (f->v[k] < 0 || (size_t)f->v[k] >= m->n_positions) return false;
            if (f->vt[0] >= 0 && (f->vt[k] < 0 || (size_t)f->vt[k] >= m->n_uvs)) return false;
            if (f->vn[0] >= 0 && (f->vn[k] < 0 || (size_t)f->vn[k] >= m->n_normals)) return false;
        }
    }
    return true;
}

static uvt_quad mesh_face_quad(const uvt_mesh *m, const uvt_face *f)
{
    uvt_quad q;
    int k;
    for (k = 0; k < 4; k++) q.p[k] = m->positions[f->v[k]];
    return q;
}

/* Grows a copy of arr (count elements) by extra; NULL on failure. */
static void *mesh_copy_grow(const void *arr, size_t count, size_t extra, size_t elem)
{
    size_t bytes;
    void *q;
    if (!uvt__mul_size(count + extra, elem, &bytes) || bytes == 0) return NULL;
    q = malloc(bytes);
    if (q && count) memcpy(q, arr, count * elem);
    return q;
}

/* Face f's corners a, b, c (0..3 of the quad, or 4 for the crossing X). */
static uvt_face mesh_tri(const uvt_face *f, const int *c, int32_t xv, int32_t xt, int32_t xn)
{
    uvt_face t;
    int k;
    t.n = 3;
    for (k = 0; k < 4; k++) {
        int j = k < 3 ? c[k] : -1;
        t.v[k] = j < 0 ? -1 : j == 4 ? xv : f->v[j];
        t.vt[k] = j < 0 || f->vt[0] < 0 ? -1 : j == 4 ? xt : f->vt[j];
        t.vn[k] = j < 0 || f->vn[0] < 0 ? -1 : j == 4 ? xn : f->vn[j];
    }
    return t;
}

uvt_status uvt_mesh_split_quads(uvt_mesh *mesh)
{
    size_t i, nf = 0, nx = 0, nxt = 0, nxn = 0, extra = 0;
    uvt_face *faces;
    uvt_vec3 *pos = NULL, *nrm = NULL;
    uvt_vec2 *uvs = NULL;
    int32_t *fm = NULL;
    if (!mesh || !mesh_valid(mesh)) return UVT_ERR_ARG;
    for (i = 0; i < mesh->n_faces; i++) {
        const uvt_face *f = &mesh->faces[i];
        uvt_quad_shape sh;
        if (f->n != 4) continue;
        sh = uvt_quad_classify(mesh_face_quad(mesh, f), NULL, NULL);
        if (sh == UVT_QUAD_PATCH) continue;
        extra++;
        if (sh == UVT_QUAD_BOWTIE) {
            nx++;
            nxt += f->vt[0] >= 0;
            nxn += f->vn[0] >= 0;
        }
    }
    if (!extra) return UVT_OK;
    if (mesh->n_faces + extra > (size_t)UVT_MESH_MAX_ELEMENTS ||
        mesh->n_positions + nx > (size_t)UVT_MESH_MAX_ELEMENTS ||
        mesh->n_uvs + nxt > (size_t)UVT_MESH_MAX_ELEMENTS ||
        mesh->n_normals + nxn > (size_t)UVT_MESH_MAX_ELEMENTS)
        return UVT_ERR_LIMIT;
    faces = mesh_copy_grow(NULL, 0, mesh->n_faces + extra, sizeof *faces);
    if (nx) pos = mesh_copy_grow(mesh->positions, mesh->n_positions, nx, sizeof *pos);
    if (nxt) uvs = mesh_copy_grow(mesh->uvs, mesh->n_uvs, nxt, sizeof *uvs);
    if (nxn) nrm = mesh_copy_grow(mesh->normals, mesh->n_normals, nxn, sizeof *nrm);
    if (mesh->face_materials) fm = mesh_copy_grow(NULL, 0, mesh->n_faces + extra, sizeof *fm);
    if (!faces || (nx && !pos) || (nxt && !uvs) || (nxn && !nrm) || (mesh->face_materials && !fm)) {
        free(fm);
        free(faces);
        free(pos);
        free(uvs);
        free(nrm);
        return UVT_ERR_NOMEM;
    }
    /* Nothing fails from here on: the grown copies replace the arrays. */
    if (pos) free(mesh->positions), mesh->positions = pos;
    if (uvs) free(mesh->uvs), mesh->uvs = uvs;
    if (nrm) free(mesh->normals), mesh->normals = nrm;
    for (i = 0; i < mesh->n_faces; i++) {
        const uvt_face *f = &mesh->faces[i];
        uvt_quad_shape sh = UVT_QUAD_PATCH;
        int k = 0;
        uvt_real tau = 0;
        if (f->n == 4) sh = uvt_quad_classify(mesh_face_quad(mesh, f), &k, &tau);
        if (fm) {
            fm[nf] = mesh->face_materials[i];
            if (sh != UVT_QUAD_PATCH) fm[nf + 1] = mesh->face_materials[i];
        }
        if (sh == UVT_QUAD_DART) {
            int c1[3], c2[3];
            c1[0] = k, c1[1] = (k + 1) & 3, c1[2] = (k + 2) & 3;
            c2[0] = (k + 2) & 3, c2[1] = (k + 3) & 3, c2[2] = k;
            faces[nf++] = mesh_tri(f, c1, -1, -1, -1);
            faces[nf++] = mesh_tri(f, c2, -1, -1, -1);
        } else if (sh == UVT_QUAD_BOWTIE) {
            int a = (k + 1) & 3, b = (k + 2) & 3, c1[3], c2[3];
            int32_t xv = (int32_t)mesh->n_positions, xt = -1, xn = -1;
            mesh->positions[mesh->n_positions++] =
                uvt_v3_lerp(mesh->positions[f->v[a]], mesh->positions[f->v[b]], tau);
            if (f->vt[0] >= 0) {
                xt = (int32_t)mesh->n_uvs;
                mesh->uvs[mesh->n_uvs++] =
                    uvt_v2_lerp(mesh->uvs[f->vt[a]], mesh->uvs[f->vt[b]], tau);
            }
            if (f->vn[0] >= 0) {
                xn = (int32_t)mesh->n_normals;
                mesh->normals[mesh->n_normals++] =
                    uvt_v3_lerp(mesh->normals[f->vn[a]], mesh->normals[f->vn[b]], tau);
            }
            c1[0] = k, c1[1] = a, c1[2] = 4;
            c2[0] = 4, c2[1] = b, c2[2] = (k + 3) & 3;
            faces[nf++] = mesh_tri(f, c1, xv, xt, xn);
            faces[nf++] = mesh_tri(f, c2, xv, xt, xn);
        } else {
            faces[nf++] = *f;
        }
    }
    free(mesh->faces);
    mesh->faces = faces;
    mesh->n_faces = nf;
    if (fm) {
        free(mesh->face_materials);
        mesh->face_materials = fm;
    }
    return UVT_OK;
}

/* ---- Smooth vertex normals ---------------------------------------------
 *
 * Angle-weighted pseudo-normals (G. Thuermer and C. A. Wuethrich,
 * "Computing vertex normals from polygonal facets", Journal of Graphics
 * Tools 3(1), 1998): every corner of every face adds its unit normal times
 * the angle the face makes there,
 *     N(v) = sum over corners c at v of  theta_c * n_c,   n(v) = N / |N|.
 * Unlike area or plain averaging this depends only on the surface, not on
 * how it was cut into faces: a planar quad split into two triangles, or a
 * face split at any interior line, adds the same angle sum at each vertex.
 */

/* v / |v| by division (not by a reciprocal), so an axis-aligned vector
 * gives exactly +-1: <0 0 -3> -> <0 0 -1>. The zero vector and one whose
 * length is not finite give <0 0 0>. */
static uvt_vec3 mesh_unit(uvt_vec3 v)
{
    uvt_real m = uvt_abs(v.x), len;
    if (uvt_abs(v.y) > m) m = uvt_abs(v.y);
    if (uvt_abs(v.z) > m) m = uvt_abs(v.z);
    if (!(m > 0) || m > UVT_REAL_MAX) return uvt_v3(0, 0, 0);
    v = uvt_v3(v.x / m, v.y / m, v.z / m);
    len = uvt_sqrt(uvt_v3_dot(v, v));
    return uvt_v3(v.x / len, v.y / len, v.z / len);
}

/* The corner normal and angle at corner k of face f: with the unit edges
 * a = (p[k+1] - p[k]) / |.| and b = (p[k-1] - p[k]) / |.| (indices mod n),
 * n_c = (a x b) / |a x b| and theta = atan2(|a x b|, a . b), which keeps
 * its accuracy near 0 and pi where acos(a . b) does not. For a triangle
 * every corner's n_c is the face normal (p1 - p0) x (p2 - p0) / |.|; for a
 * non-planar quad each corner has its own plane. Worked numbers: the unit
 * square's corner 0, a = <1 0 0>, b = <0 1 0>: n_c = <0 0 1>, theta = pi/2.
 * Returns false for a degenerate corner: a zero-length edge, or edges
 * parallel to within rounding (|a x b| = sin theta <= 16 eps), whose plane
 * the rounded positions do not determine. */
static bool mesh_corner(const uvt_mesh *m, const uvt_face *f, int k, uvt_vec3 *n, uvt_real *theta)
{
    uvt_vec3 p = m->positions[f->v[k]];
    uvt_vec3 a = mesh_unit(uvt_v3_sub(m->positions[f->v[(k + 1) % f->n]], p));
    uvt_vec3 b = mesh_unit(uvt_v3_sub(m->positions[f->v[(k + f->n - 1) % f->n]], p));
    uvt_vec3 c;
    uvt_real s;
    if (uvt_v3_is_zero(a) || uvt_v3_is_zero(b)) return false;
    c = uvt_v3_cross(a, b);
    s = uvt_v3_length(c);
    if (!(s > 16 * UVT_REAL_EPSILON)) return false;
    *n = mesh_unit(c);
    *theta = uvt_atan2(s, uvt_v3_dot(a, b));
    return true;
}

/* The direction of the face's vector area: (p1 - p0) x (p2 - p0) for a
 * triangle, (p2 - p0) x (p3 - p1) for a quad (exact for a planar quad,
 * the usual definition for a skew one), from unit edges and diagonals so
 * that nothing overflows; <0 0 0> when it vanishes (the same 16 eps test
 * as a corner's: the unit diagonals are parallel to within rounding). */
static uvt_vec3 mesh_face_direction(const uvt_mesh *m, const uvt_face *f)
{
    const uvt_vec3 *P = m->positions;
    uvt_vec3 d1, d2;
    if (f->n == 3) {
        d1 = uvt_v3_sub(P[f->v[1]], P[f->v[0]]);
        d2 = uvt_v3_sub(P[f->v[2]], P[f->v[0]]);
    } else {
        d1 = uvt_v3_sub(P[f->v[2]], P[f->v[0]]);
        d2 = uvt_v3_sub(P[f->v[3]], P[f->v[1]]);
    }
    d1 = uvt_v3_cross(mesh_unit(d1), mesh_unit(d2));
    if (!(uvt_v3_length(d1) > 16 * UVT_REAL_EPSILON)) return uvt_v3(0, 0, 0);
    return mesh_unit(d1);
}

uvt_status uvt_mesh_compute_normals(uvt_mesh *mesh)
{
    uvt_vec3 *nrm = NULL;
    size_t bytes, i;
    int k;
    if (!mesh || (mesh->n_positions && !mesh->positions) || (mesh->n_faces && !mesh->faces))
        return UVT_ERR_ARG;
    for (i = 0; i < mesh->n_faces; i++) {
        const uvt_face *f = &mesh->faces[i];
        if (f->n != 3 && f->n != 4) return UVT_ERR_ARG;
        for (k = 0; k < f->n; k++)
            if (f->v[k] < 0 || (size_t)f->v[k] >= mesh->n_positions) return UVT_ERR_ARG;
    }
    if (mesh->n_positions) {
        if (!uvt__mul_size(mesh->n_positions, sizeof *nrm, &bytes)) return UVT_ERR_NOMEM;
        nrm = malloc(bytes);
        if (!nrm) return UVT_ERR_NOMEM;
    }
    for (i = 0; i < mesh->n_positions; i++) nrm[i] = uvt_v3(0, 0, 0);
    for (i = 0; i < mesh->n_faces; i++) {
        const uvt_face *f = &mesh->faces[i];
        for (k = 0; k < f->n; k++) {
            uvt_vec3 n;
            uvt_real theta;
            if (mesh_corner(mesh, f, k, &n, &theta))
                nrm[f->v[k]] = uvt_v3_add(nrm[f->v[k]], uvt_v3_scale(n, theta));
        }
    }
    for (i = 0; i < mesh->n_positions; i++) nrm[i] = mesh_unit(nrm[i]);
    /* A vertex where every corner is degenerate, or whose contributions
     * cancel exactly (two coincident faces of opposite winding), takes the
     * direction of the first face, in file order, that uses it and has a
     * nonzero vector area: the vertex repeated in the collapsed quad
     * p0 p1 p2 p2 gets the normal of the triangle p0 p1 p2. */
    for (i = 0; i < mesh->n_faces; i++) {
        const uvt_face *f = &mesh->faces[i];
        uvt_vec3 d;
        bool need = false;
        for (k = 0; k < f->n; k++) need = need || uvt_v3_is_zero(nrm[f->v[k]]);
        if (!need) continue;
        d = mesh_face_direction(mesh, f);
        if (uvt_v3_is_zero(d)) continue;
        for (k = 0; k < f->n; k++)
            if (uvt_v3_is_zero(nrm[f->v[k]])) nrm[f->v[k]] = d;
    }
    /* Nothing usable at all (only fully degenerate faces, or no face): +y. */
    for (i = 0; i < mesh->n_positions; i++)
        if (uvt_v3_is_zero(nrm[i])) nrm[i] = uvt_v3(0, 1, 0);
    free(mesh->normals);
    mesh->normals = nrm;
    mesh->n_normals = mesh->n_positions;
    for (i = 0; i < mesh->n_faces; i++) {
        uvt_face *f = &mesh->faces[i];
        for (k = 0; k < 4; k++) f->vn[k] = k < f->n ? f->v[k] : -1;
    }
    return UVT_OK;
}
