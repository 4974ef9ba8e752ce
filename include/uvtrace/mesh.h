/* uvtrace/mesh.h - a mesh of triangles and quads with per-vertex (u, v):
 * the shape behind the hit step for everything that is not a sphere.
 *
 *   pixel -> ray -> hit -> (u, v) -> texel -> colour
 *                   triangle.h, quad.h: one face; mesh.h: many
 *
 * A mesh is indexed arrays, the way an OBJ file writes it: positions, uvs
 * (section 15.2's explicit texture coordinates) and normals, each shared by
 * the faces that name it, and faces of 3 or 4 corners, each corner naming a
 * position, and optionally a uv and a normal, by index from 0. Nothing here
 * reads a file (obj.h does) or knows a scene (scene.h holds meshes); this
 * is what both of them build on: a mesh's lifetime, the split of folded
 * quads, and smooth normals.
 *
 * Worked example, the unit square as one quad with its texture once across:
 *     positions = {<0 0 0>, <1 0 0>, <1 1 0>, <0 1 0>},  n_positions = 4
 *     uvs       = {(0, 0), (1, 0), (1, 1), (0, 1)},      n_uvs = 4
 *     faces     = {{ .n = 4, .v = {0, 1, 2, 3}, .vt = {0, 1, 2, 3},
 *                    .vn = {-1, -1, -1, -1} }},          n_faces = 1
 * The quad is the bilinear patch P(a, b) of quad.h, so the point
 * <0.25 0.5 0> has (a, b) = (0.25, 0.5) and (u, v) = (0.25, 0.5); the
 * same face written as the two triangles {0, 1, 2} and {0, 2, 3} gives the
 * same (u, v) there, since the map is affine on a planar parallelogram.
 */
#ifndef UVTRACE_MESH_H
#define UVTRACE_MESH_H

#include <stddef.h>
#include <stdint.h>

#include "vec.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* Elements of each kind (positions, uvs, normals, faces) a mesh may have:
 * 2^26, checked before memory is allocated, so that every index fits an
 * int32_t with room to spare and a BVH leaf's face index cannot overflow. */
#define UVT_MESH_MAX_ELEMENTS (1L << 26)

/* One face: n = 3 (a triangle) or 4 (a quad, traced as a bilinear patch).
 * v[], vt[], vn[] index the mesh's arrays from 0; vt[0] (vn[0]) is -1 when
 * the face has no texture coordinates (normals). Entries past n are -1. */
typedef struct uvt_face {
    int32_t v[4], vt[4], vn[4];
    int n;
} uvt_face;

typedef struct uvt_mesh {
    uvt_vec3 *positions;
    size_t n_positions;
    uvt_vec2 *uvs;
    size_t n_uvs;
    uvt_vec3 *normals;
    size_t n_normals;
    uvt_face *faces;
    size_t n_faces;
    int material; /* in a scene: an index into scene->materials, or -1 (the default) */
    /* NULL (every face has `material`), or n_faces entries, one per face: in
     * a scene, an index into scene->materials, or -1 for `material`. From
     * uvt_mesh_load_obj_refs (obj.h), an index into the OBJ's usemtl names.
     * Owned by the mesh (uvt_mesh_free). */
    int32_t *face_materials;
} uvt_mesh;

/* An empty mesh: every pointer NULL, every count 0, material -1. NULL is a
 * no-op. */
void uvt_mesh_init(uvt_mesh *mesh);

/* Frees the mesh's arrays (each came from malloc) and leaves it as
 * uvt_mesh_init does (material -1); NULL is a no-op. */
void uvt_mesh_free(uvt_mesh *mesh);

/* Splits every quad face that would fold as a bilinear patch into two
 * triangles, by the rule of uvt_quad_classify (uvtrace/quad.h): a planar
 * quad with one reflex corner k (a dart) becomes (k, k+1, k+2) and
 * (k+2, k+3, k), cut along the diagonal that lies inside; a planar quad
 * whose edges p_k+1 p_k+2 and p_k+3 p_k cross (a bow-tie) becomes
 * (k, k+1, X) and (X, k+2, k+3), where X is a new position at the crossing,
 * lerp(p_k+1, p_k+2, tau), with a new vt (and vn) interpolated along the
 * same edge when the face has them. Convex and curved quads, triangles and
 * the order of the faces are kept; the two halves of a split quad replace
 * it in place (so face numbers after it shift by one per split).
 *
 *   v 0 0 0 / v 2 1 0 / v 0.5 0.5 0 / v 1 2 0 / f 1 2 3 4  (a dart)
 *     -> 2 faces: v = {2, 3, 0}, {0, 1, 2}
 *   v 0 0 0 / v 1 0 0 / v 0 1 0 / v 1 1 0 / f 1 2 3 4      (a bow-tie)
 *     -> position 4 = (0.5 0.5 0); faces {0, 1, 4}, {4, 2, 3}
 *
 * The OBJ reader applies it to every mesh it returns, and uvt_scene_add_mesh
 * to every mesh added to a scene (after the scene reader's transform, which
 * keeps planarity and convexity), so quads from files and from the C API
 * are treated alike. Idempotent: a second call changes nothing.
 * Returns UVT_OK; UVT_ERR_ARG for a NULL mesh or an invalid one (a face
 * with n other than 3 or 4, an index out of range, a NULL array with a
 * nonzero count); UVT_ERR_LIMIT when a count would pass
 * UVT_MESH_MAX_ELEMENTS; UVT_ERR_NOMEM. On failure the mesh is unchanged. */
uvt_status uvt_mesh_split_quads(uvt_mesh *mesh);

/* Smooth shading for a mesh without (or with unwanted) normals: replaces
 * mesh->normals by one unit normal per position (n_normals = n_positions,
 * normal i belongs to position i) and points every face corner's vn[k] at
 * it (vn[k] = v[k]; -1 past the face's n corners). Faces that share a
 * position index share its normal; faces that merely touch at a copy of
 * the position (a UV seam written as two vertices) do not, and may show a
 * crease there. Texture coordinates and positions are not touched.
 *
 * The normals are angle-weighted (Thuermer and Wuethrich 1998): each
 * corner of each face adds its own unit normal times the face's angle
 * there, and the sum is normalized. A corner's normal is the cross product
 * of its two edges, next x previous, so counter-clockwise faces give
 * normals on the side the geometric normal (p1 - p0) x (p2 - p0) points to;
 * a non-planar quad gives each of its corners its own plane. Because only
 * angles count, splitting a planar face into triangles changes nothing:
 *
 *   a unit cube of 6 counter-clockwise quads (or of 12 triangles, with any
 *   choice of diagonals): at corner (1 1 1) three faces of angle pi/2 with
 *   normals <1 0 0>, <0 1 0>, <0 0 1>  ->  <1 1 1> / sqrt 3 = <0.577 0.577 0.577>
 *   the quad (0 0 0) (1 0 0) (1 1 1) (0 1 0), alone: its corner (1 1 1) has
 *   edges <-1 0 -1> and <0 -1 -1>  ->  <-1 -1 1> / sqrt 3
 *
 * Degenerate faces: a corner with a zero-length edge, or with its two edges
 * parallel to within rounding (sin of its angle <= 16 epsilon), adds
 * nothing, so a zero-area face adds nothing anywhere. A position left with
 * no contribution (all its corners degenerate, or contributions that cancel
 * exactly, as on two coincident faces of opposite winding) takes the unit
 * vector area of the first face in file order that uses it and has one
 * ((p1 - p0) x (p2 - p0), or (p2 - p0) x (p3 - p1) for a quad: the
 * repeated corner of the collapsed quad p0 p1 p2 p2 gets the triangle's
 * normal); failing that, and for positions no face uses, <0 1 0>.
 *
 * The positions are used as they are: call this after any transform
 * (normals computed before a non-uniform scale would have to be
 * transformed by the inverse transpose; computed after, they need not be).
 *
 * Returns UVT_OK; UVT_ERR_ARG for a NULL mesh, a NULL array with a nonzero
 * count, a face with n other than 3 or 4 or a position index out of range;
 * UVT_ERR_NOMEM when the n_positions normals cannot be allocated (or their
 * size overflows). On any failure the mesh is unchanged. The old normals
 * array is freed; the new one is the mesh's, freed by uvt_mesh_free. */
uvt_status uvt_mesh_compute_normals(uvt_mesh *mesh);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
