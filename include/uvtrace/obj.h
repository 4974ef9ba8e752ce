/* uvtrace/obj.h - reading Wavefront OBJ meshes: positions, texture
 * coordinates (section 15.2's explicit per-vertex (u, v)), normals, and
 * faces of 3 or 4 corners.
 *
 * The subset read:
 *   v x y z [w]        a position (w ignored; "v x y z r g b", the common
 *                      vertex-colour extension, is accepted, colours ignored)
 *   vt u [v [w]]       texture coordinates (v = 0 when absent, w ignored)
 *   vn x y z           a normal, kept exactly as given (not normalized)
 *   f c1 c2 c3 ...     a face; each corner is v, v/vt, v//vn or v/vt/vn
 *
 * Indices start at 1; a negative index counts back from the newest element
 * defined so far (-1 is the last one). Only elements defined above the face
 * may be referenced. All corners of a face carry a vt, or none does; the
 * same for vn. Triangles and quads are kept as they are (uvt_face.n = 3 or
 * 4; a quad is traced as the bilinear patch p0 p1 p2 p3 in file order);
 * a face of k >= 5 corners becomes the k - 2 triangles (c1, ci, ci+1).
 *
 *   v 0 0 0 / v 1 0 0 / v 1 1 0 / v 0 1 0 / f 1 2 3 4
 *     -> one face, n = 4, v = {0, 1, 2, 3}, vt = vn = {-1, -1, -1, -1}
 *   ... / f -4 -3 -2     (after the 4 vertices above)
 *     -> n = 3, v = {0, 1, 2}
 *
 * Ignored without an error: g, o, s, usemtl, mtllib, l, p, vp and any
 * other statement whose keyword is ASCII letters, digits and '_' (vendor
 * extensions), and '#' comments. Rejected: a keyword with any other byte,
 * NUL and control characters anywhere (binary data), malformed numbers
 * ("1.0abc", "nan", "inf", "1e999"), index 0, out-of-range or forward
 * indices, faces of fewer than 3 corners, mixed corner forms. Lines end in
 * LF or CR LF; the last one may lack it. Line continuation ('\') is not
 * supported.
 *
 * Errors fill the uvt_diag with the OBJ's name, the line and the column of
 * the offending token: "spot.obj:12:7: vertex index 9 is out of range (8
 * defined so far)".
 */
#ifndef UVTRACE_OBJ_H
#define UVTRACE_OBJ_H

#include "scene.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* Limits, checked before memory is allocated. */
#define UVT_OBJ_MAX_ELEMENTS (1L << 26) /* of each of v, vt, vn, and faces */
#define UVT_OBJ_MAX_LINE 65536          /* bytes per line, without the EOL */
#define UVT_OBJ_MAX_FILE 2147483647L    /* bytes per file */

/* Reads the OBJ file at path into *mesh (mesh->material = -1). Status
 * UVT_ERR_IO when the file cannot be opened or read (the message carries the
 * OS reason), UVT_ERR_FORMAT for malformed contents, UVT_ERR_LIMIT beyond
 * the limits above, UVT_ERR_NOMEM, UVT_ERR_ARG for NULL path or mesh.
 * On failure *mesh is empty (all zero, material -1) and diag (if not NULL)
 * says where and why. On success free the mesh with uvt_mesh_free. */
uvt_status uvt_mesh_load_obj(const char *path, uvt_mesh *mesh, uvt_diag *diag);

/* The same from len bytes of text (need not be NUL-terminated); name is
 * used in diagnostics only (NULL reads as "<obj>"). */
uvt_status uvt_mesh_parse_obj(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                              uvt_diag *diag);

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

/* Frees the mesh's arrays and zeroes it (material -1); NULL is a no-op. */
void uvt_mesh_free(uvt_mesh *mesh);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
