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
 * same for vn. Triangles are kept as they are; quads too (uvt_face.n = 4,
 * traced as the bilinear patch p0 p1 p2 p3 in file order), except planar
 * quads that are not convex, which are split (uvt_mesh_split_quads, mesh.h).
 *
 * POLYGONS. A face of k >= 5 corners (at most UVT_OBJ_MAX_CORNERS) becomes
 * k - 2 triangles by ear clipping, each made of three of its corners with
 * their own vt and vn, wound like the polygon. The polygon is projected
 * along the largest component of its Newell normal (the sum of
 * (p_i - p_0) x (p_i+1 - p_0): twice its vector area) by dropping that
 * coordinate, and every turn is decided by an exact orientation test on the
 * projected coordinates, so:
 *   - a simple polygon (planar or not, convex or not) is covered exactly:
 *     no triangle reaches outside its projected outline, none overlaps
 *     another, no gap; a ring cut open by a slit, stars, combs and spirals
 *     are tested against an exact point-in-polygon count
 *     (tests/test_obj.c). A convex polygon gives the fan of its first
 *     corner, (c1 c2 c3) (c1 c3 c4) ...;
 *   - a non-planar polygon is triangulated as its projection is: the
 *     triangles join its corners, so they follow the surface only as well
 *     as its corners do;
 *   - corners on a straight line or repeated give zero-area triangles
 *     (never hit), so the count stays k - 2;
 *   - a self-intersecting or self-overlapping outline (a pentagram written
 *     1 3 5 2 4, a figure eight) has no ear to find at some point; then the
 *     first convex corner (else any) is cut. The result is still k - 2
 *     triangles of the polygon's own corners, but which of the overlapping
 *     regions they cover is not specified.
 *   v 2 0 0 / v 1 1 0 / v 2 2 0 / v 0 2 0 / v 0 0 0 / f 1 2 3 4 5 (the
 *   square [0,2]^2 with the notch (2 0) (1 1) (2 2) cut out of it):
 *   -> (2 3 4) (2 4 5) (2 5 1): three triangles of area 1 about the notch's
 *   corner (1 1), together the polygon's area 3; a fan about corner 1
 *   would have begun with (1 2 3), the notch itself.
 *
 *   v 0 0 0 / v 1 0 0 / v 1 1 0 / v 0 1 0 / f 1 2 3 4
 *     -> one face, n = 4, v = {0, 1, 2, 3}, vt = vn = {-1, -1, -1, -1}
 *   ... / f -4 -3 -2     (after the 4 vertices above)
 *     -> n = 3, v = {0, 1, 2}
 *
 * Ignored without an error: g, o, s, l, p, vp, usemtl and mtllib (read by
 * uvt_mesh_load_obj_refs below, and by the scene reader) and any
 * other statement whose keyword is ASCII letters, digits and '_' (vendor
 * extensions), and '#' comments. Rejected: a keyword with any other byte,
 * NUL and control characters anywhere (binary data), malformed numbers
 * ("1.0abc", "nan", "inf", "1e999"), index 0, out-of-range or forward
 * indices, faces of fewer than 3 corners, mixed corner forms, UTF-16 text
 * (a byte-order mark FF FE or FE FF, or NULs in every other byte of the
 * first line: "the file is UTF-16LE text; save it as UTF-8"). Lines end in
 * LF or CR LF; the last one may lack it. A '\' as the last byte of a line
 * (before the CR LF) continues it on the next line, the '\' counting as a
 * space ("v 1\" + "5 2" is v 1 5 2), except on a line with a '#' comment,
 * whose '\' is part of the comment; the joined line obeys the same length
 * limit, and errors in it name the physical line and column of the token
 * ("f 1 \" / "2 \" / "  9" on lines 4-6: 6:3, vertex index 9 ...).
 *
 * Errors fill the uvt_diag with the OBJ's name, the line and the column of
 * the offending token: "spot.obj:12:7: vertex index 9 is out of range (8
 * defined so far)".
 */
#ifndef UVTRACE_OBJ_H
#define UVTRACE_OBJ_H

#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* Limits, checked before memory is allocated. */
#define UVT_OBJ_MAX_ELEMENTS UVT_MESH_MAX_ELEMENTS /* of each of v, vt, vn, and faces: 2^26 */
#define UVT_OBJ_MAX_LINE 65536          /* bytes per line, without the EOL */
#define UVT_OBJ_MAX_CORNERS 4096        /* corners per face */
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

/* ---- Materials: mtllib, usemtl and the MTL files they name ------------- */

#define UVT_OBJ_MAX_NAME 63      /* bytes per usemtl / newmtl name and per mtllib file name */
#define UVT_OBJ_MAX_NAMES 65536  /* distinct usemtl names, mtllib files, newmtl entries: each */

/* A name from the OBJ file and where it was written (for messages). */
typedef struct uvt_obj_name {
    char *name; /* owned, NUL-terminated */
    int line, column;
} uvt_obj_name;

/* What an OBJ says about its materials: every mtllib file name in file
 * order, and the distinct usemtl names in order of first use. */
typedef struct uvt_obj_refs {
    uvt_obj_name *mtllibs;
    size_t n_mtllibs;
    uvt_obj_name *materials;
    size_t n_materials;
} uvt_obj_refs;

/* uvt_mesh_parse_obj / uvt_mesh_load_obj that also read "mtllib f1 [f2
 * ...]" and "usemtl name" (one name, no spaces, at most UVT_OBJ_MAX_NAME
 * bytes) into *refs, and give the mesh face_materials: for each face the
 * index of its usemtl name in refs->materials, or -1 for faces before any
 * usemtl. (The plain readers ignore both statements and leave
 * face_materials NULL.) The faces a polygon or a folded quad becomes share
 * its entry. On failure *refs is empty too. Free with uvt_obj_refs_free.
 *   mtllib m.mtl / f 1 2 3 / usemtl red / f 1 2 3 / usemtl blue / f 1 2 3 /
 *   usemtl red / f 1 2 3  -> materials {red, blue}, face_materials
 *   {-1, 0, 1, 0}, mtllibs {m.mtl at 1:8} */
uvt_status uvt_mesh_parse_obj_refs(const char *text, size_t len, const char *name, uvt_mesh *mesh,
                                   uvt_obj_refs *refs, uvt_diag *diag);
uvt_status uvt_mesh_load_obj_refs(const char *path, uvt_mesh *mesh, uvt_obj_refs *refs,
                                  uvt_diag *diag);
void uvt_obj_refs_free(uvt_obj_refs *refs); /* NULL is a no-op */

/* One MTL material (newmtl), the parts uvtrace reads:
 *   Kd r g b        diffuse colour (one number r means r r r), linear RGB,
 *                   default 0.8 0.8 0.8, or 1 1 1 when map_Kd is given and Kd
 *                   is not (an exporter's Kd multiplies its map_Kd)
 *   Ks r g b        specular colour, default 0 0 0: its mean becomes the
 *                   Blinn-Phong weight (uvt_material.specular)
 *   Ns x            specular exponent (uvt_material.shininess), default 32;
 *                   Ns <= 0 (Blender writes 0 for no highlight) reads as 1
 *   map_Kd [-clamp on|off] file   the diffuse texture, relative to the MTL
 *                   file's folder, sRGB-decoded like a scene texture;
 *                   -clamp on clamps (u, v) to the edge (wrap clamp),
 *                   otherwise it repeats
 * Ignored without an error: Ka, Ke, Tf, Ni, d, Tr, illum, sharpness, map_Ka,
 * map_Ks, map_Ns, map_d, map_Bump, bump, disp, decal, refl, the PBR
 * extensions (Pr, Pm, Ps, Pc, Pcr, aniso, anisor, norm, map_Pr, ...) and any
 * other keyword of letters, digits and '_'; '#' comments. Errors (with the
 * MTL's file:line:column): a statement before the first newmtl, a newmtl
 * name given twice, malformed or negative numbers, Kd/Ks "spectral" or
 * "xyz" forms, a map_Kd option other than -clamp (-blendu, -o, -s, -mm ...)
 * or without a file name, binary data, lines past UVT_OBJ_MAX_LINE. */
typedef struct uvt_mtl_material {
    char name[UVT_OBJ_MAX_NAME + 1];
    uvt_vec3 kd, ks;
    uvt_real ns;
    bool has_kd;
    char *map_kd; /* resolved path (owned) or NULL */
    bool clamp;   /* map_Kd -clamp on */
    int line;     /* of its newmtl */
    int map_line, map_column; /* of the map_Kd file name */
} uvt_mtl_material;

typedef struct uvt_mtl {
    uvt_mtl_material *items;
    size_t n;
} uvt_mtl;

/* Reads an MTL file's text; name is for messages (NULL = "<mtl>"), base_dir
 * the folder map_Kd paths are resolved against (NULL or "" = as written).
 * Statuses and diag as for the OBJ reader; on failure *mtl is empty. */
uvt_status uvt_mtl_parse(const char *text, size_t len, const char *name, const char *base_dir,
                         uvt_mtl *mtl, uvt_diag *diag);
/* The same from a file; paths resolve against the file's folder. */
uvt_status uvt_mtl_load(const char *path, uvt_mtl *mtl, uvt_diag *diag);
void uvt_mtl_free(uvt_mtl *mtl); /* NULL is a no-op */

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
