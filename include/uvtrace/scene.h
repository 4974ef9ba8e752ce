/* uvtrace/scene.h - what a scene holds, and loading it: a camera (camera.h), lights,
 * materials (a colour or a texture), spheres, and meshes of triangles and
 * quads with per-vertex (u, v). Nothing else: a scene holds exactly what it
 * declares. The file format is documented in examples/scenes/README.md.
 */
#ifndef UVTRACE_SCENE_H
#define UVTRACE_SCENE_H

#include <stdint.h>

#include "camera.h"
#include "image.h"
#include "mesh.h"
#include "sphere.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

typedef enum uvt_light_kind { UVT_LIGHT_POINT, UVT_LIGHT_DIRECTIONAL } uvt_light_kind;

typedef struct uvt_light {
    uvt_light_kind kind;
    uvt_vec3 position;  /* UVT_LIGHT_POINT: where it is */
    uvt_vec3 direction; /* UVT_LIGHT_DIRECTIONAL: the way its light travels */
    uvt_vec3 color;     /* linear RGB radiance scale (point lights fall off as 1/d^2) */
} uvt_light;

typedef struct uvt_texture {
    char *path;      /* as resolved when loaded (owned), or NULL */
    uvt_image image; /* owned */
} uvt_texture;

typedef struct uvt_material {
    uvt_vec3 color;      /* linear RGB albedo; multiplies the texture */
    int texture;         /* index into scene->textures, or -1 */
    uvt_sampler sampler; /* how the texture is filtered and wrapped */
    uvt_real specular;   /* Blinn-Phong weight, 0 = pure Lambert */
    uvt_real shininess;  /* Blinn-Phong exponent */
} uvt_material;

typedef struct uvt_sphere_object {
    uvt_sphere sphere;
    int material;
} uvt_sphere_object;

/* The object arrays: each x has a count n_x and a capacity cap_x, the
 * number of elements allocated (cap_x >= n_x; the builders set it). All
 * arrays are owned by the scene and freed by uvt_scene_free, so an array
 * you set up by hand must come from malloc; set its cap_x to its true
 * length or to 0 ("exactly n_x"): with cap_x <= n_x the next
 * uvt_scene_add_* reallocates instead of writing past the end.
 * Example: spheres = malloc(3 * sizeof *spheres), n_spheres = 3,
 * cap_spheres = 0; uvt_scene_add_sphere then grows the array to 6. */
typedef struct uvt_scene {
    uvt_camera camera;
    uvt_vec3 background; /* linear RGB */
    uvt_vec3 ambient;    /* linear RGB, added to every lit surface */
    uvt_light *lights;
    size_t n_lights, cap_lights;
    uvt_texture *textures;
    size_t n_textures, cap_textures;
    uvt_material *materials;
    size_t n_materials, cap_materials;
    uvt_sphere_object *spheres;
    size_t n_spheres, cap_spheres;
    uvt_mesh *meshes;
    size_t n_meshes, cap_meshes;
} uvt_scene;

/* An empty scene: no objects, black background and ambient, a 640x480
 * camera at the origin looking down -z (up +y) with a 45 degree field of
 * view. Every pointer NULL, every count and capacity 0. */
void uvt_scene_init(uvt_scene *scene);

/* Frees everything the scene owns (texture paths and images, mesh arrays,
 * the object arrays) and re-initializes it; NULL is a no-op. Safe on a
 * half-built scene: a failed uvt_scene_add_* leaves the scene valid. */
void uvt_scene_free(uvt_scene *scene);

/* ---- Loading a scene file (format: examples/scenes/README.md) ---------- */

/* Limits of the scene format (see the README for the full list). */
#define UVT_SCENE_MAX_LINE 65536         /* bytes per line, without the EOL */
#define UVT_SCENE_MAX_NAME 63            /* bytes per texture/material name */
#define UVT_SCENE_MAX_PATH 4095          /* bytes per path, as written and resolved */
#define UVT_SCENE_MAX_SIZE 16384         /* camera width and height, each */
#define UVT_SCENE_MAX_ITEMS 1048576L     /* lights, textures, materials, spheres, meshes: each */
#define UVT_SCENE_MAX_FILE (256L << 20)  /* bytes per scene file */

/* Flag for uvt_scene_parse: parse and validate only, open no file. Each
 * texture is then recorded with its resolved path and an EMPTY image
 * (0 x 0, data NULL), each mesh statement becomes an empty mesh (no
 * positions, no faces) with its material (without one, a default material
 * added for it: the MTL is not read). For tests and fuzzing; such a
 * scene cannot be rendered. */
#define UVT_SCENE_NO_FILES 1u

/* Reads the scene file at path into *scene, loading its textures
 * (uvt_image_load) and OBJ meshes (uvt_mesh_load_obj), relative paths
 * resolved against the scene file's folder. *scene is overwritten (free an
 * old scene first). Status: UVT_ERR_IO (a file cannot be read; the message
 * has the resolved path and the OS reason), UVT_ERR_FORMAT (malformed
 * contents), UVT_ERR_LIMIT (a documented limit), UVT_ERR_NOMEM, UVT_ERR_ARG
 * (NULL path or scene), or a texture loader's status. On failure *scene is
 * empty (as after uvt_scene_init) and diag (if not NULL) holds
 * file:line:column of the offending token and the reason, e.g.
 *   "demo.scene:1:8: expected 3 numbers after 'eye', got 2".
 * Errors inside an OBJ file carry the OBJ's own file:line:column (and
 * inside an MTL file, the MTL's: a mesh without 'material' takes its
 * faces' materials from the OBJ's mtllib files, see the format README).
 * On success free the scene with uvt_scene_free. */
uvt_status uvt_scene_load(const char *path, uvt_scene *scene, uvt_diag *diag);

/* The same from len bytes of text (need not be NUL-terminated; NULL with
 * len 0 reads as an empty file, which fails for lack of a camera). name is
 * the file name used in diagnostics (NULL reads as "<scene>"); base_dir is
 * the folder relative paths are resolved against (NULL or "" = the current
 * directory). flags: 0 or UVT_SCENE_NO_FILES. */
uvt_status uvt_scene_parse(const char *text, size_t len, const char *name, const char *base_dir,
                           unsigned flags, uvt_scene *scene, uvt_diag *diag);

/* ---- Building a scene in code ------------------------------------------ */
/* Each uvt_scene_add_* checks what the file format checks and returns
 * UVT_ERR_ARG (invalid value), UVT_ERR_LIMIT (UVT_SCENE_MAX_ITEMS) or
 * UVT_ERR_NOMEM; on failure the scene is unchanged (and still valid).
 * The object arrays grow by doubling and record their capacity in the
 * scene's cap_* fields (see uvt_scene above), so arrays set up by hand are
 * safe to append to. */

/* The default material: colour 0.8 0.8 0.8, no texture (-1), bilinear
 * filtering, repeat in u and v, specular 0, shininess 32. */
uvt_material uvt_material_default(void);

/* Appends a texture made from *image, MOVING it in: on return *image is
 * empty (all zero, data NULL) on success and on failure alike, so the
 * caller's natural cleanup (uvt_image_free(image)) is always safe and
 * never a double free; on failure the pixels have been freed. The image
 * must be non-empty: width, height >= 1, channels 1..4, data not NULL.
 * Writes the new texture's index to *index (may be NULL). The texture's
 * path is NULL. image NULL: UVT_ERR_ARG, nothing freed. Example:
 *     uvt_image img;  int t;
 *     uvt_image_new(&img, 2, 2, 3);               ... fill img.data ...
 *     st = uvt_scene_add_texture(&scene, &img, &t);  (img is now empty) */
uvt_status uvt_scene_add_texture(uvt_scene *scene, uvt_image *image, int *index);

/* Appends a copy of material: colour components finite and >= 0, texture
 * -1 or an existing texture index, valid filter and wrap enums, the
 * sampler's max_anisotropy 0 (the default, UVT_DEFAULT_ANISOTROPY) or from
 * 1 to UVT_MAX_ANISOTROPY (image.h), specular finite >= 0, shininess
 * finite > 0. Writes its index to *index (may be NULL). */
uvt_status uvt_scene_add_material(uvt_scene *scene, uvt_material material, int *index);

/* Appends a light: colour finite and >= 0; a point light's position finite;
 * a directional light's direction finite and not zero (it is stored
 * normalized: <0 -2 0> is stored as <0 -1 0>). */
uvt_status uvt_scene_add_light(uvt_scene *scene, uvt_light light);

/* Appends a sphere: centre finite, radius finite and > 0, material -1
 * (the default material, uvt_material_default(), as the renderer draws it)
 * or an existing material index. */
uvt_status uvt_scene_add_sphere(uvt_scene *scene, uvt_sphere_object sphere);

/* The same three, and on failure diag (if not NULL) names the function as
 * its file and the first field at fault, as uvt_scene_add_mesh does:
 *   "uvt_scene_add_material: color (0.5 -1 0) must be finite and >= 0 in each component"
 *   "uvt_scene_add_material: texture 3 does not exist (the scene has 1; -1 is none)"
 *   "uvt_scene_add_material: sampler.wrap_v 7 is not repeat, clamp or mirror"
 *   "uvt_scene_add_material: shininess 0 must be finite and > 0"
 *   "uvt_scene_add_light: a directional light's direction is zero (it has no direction)"
 *   "uvt_scene_add_sphere: sphere.radius -1 must be finite and > 0"
 *   "uvt_scene_add_sphere: material 4 does not exist (the scene has 2; -1 is the default)".
 * Separate names (as uvt_renderer_new_diag), so that calls without a diag
 * stay as they are; the statuses are the same. */
uvt_status uvt_scene_add_material_diag(uvt_scene *scene, uvt_material material, int *index,
                                       uvt_diag *diag);
uvt_status uvt_scene_add_light_diag(uvt_scene *scene, uvt_light light, uvt_diag *diag);
uvt_status uvt_scene_add_sphere_diag(uvt_scene *scene, uvt_sphere_object sphere, uvt_diag *diag);

/* Appends the mesh *mesh, MOVING its arrays in: on return *mesh is empty
 * (all zero) on success and on failure alike (on failure the arrays have
 * been freed with uvt_mesh_free), so freeing your mesh afterwards is a
 * harmless no-op, never a double free. mesh NULL: UVT_ERR_ARG, nothing
 * freed. Checked: material -1 (the default material, which is what
 * uvt_mesh_load_obj leaves) or an existing index; every position, uv and
 * normal finite; a non-zero count needs a non-NULL array; face_materials
 * NULL or each entry -1 or an existing material index; every face has
 * n = 3 or 4, indices in range, vt[] all -1 or all valid (the same for
 * vn[]); counts at most 2^26 (UVT_MESH_MAX_ELEMENTS, uvtrace/mesh.h). Planar
 * quads that are not convex (darts, bow-ties) are then split into two
 * triangles each (uvt_mesh_split_quads, uvtrace/mesh.h).
 * On failure diag (if not NULL) names the function as its file and the
 * first fault, indices counted from 0 as in the arrays, e.g.
 *   "uvt_scene_add_mesh: face 1: position (v) index of corner 2 is 7, not in 0 .. 3"
 *   "uvt_scene_add_mesh: material 5 does not exist (the scene has 2; -1 is the default)". */
uvt_status uvt_scene_add_mesh(uvt_scene *scene, uvt_mesh *mesh, uvt_diag *diag);

/* One triangle (p[0], p[1], p[2]) or one quad, appended as a mesh of one
 * face, exactly what the file's `triangle` and `quad` statements make
 * (examples/scenes/README.md). A quad's corners are p[0] = P(0,0),
 * p[1] = P(1,0), p[2] = P(1,1), p[3] = P(0,1) of the bilinear patch (quad.h),
 * the order of an OBJ face; it need not be planar. uv gives each corner's
 * (u, v), or is NULL for none. Corners and uvs must be finite; material as
 * for uvt_scene_add_mesh; the arrays are copied. Example, a 2 x 2 floor at
 * y = 0 with the texture repeated 3 times across:
 *     uvt_vec3 p[4] = {{-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}};
 *     uvt_vec2 uv[4] = {{0, 0}, {3, 0}, {3, 3}, {0, 3}};
 *     st = uvt_scene_add_quad(&scene, p, uv, floor_material, &diag);
 * A NaN in p[2] fails with UVT_ERR_ARG and the message
 * "uvt_scene_add_quad: corner 2 is not finite". */
uvt_status uvt_scene_add_triangle(uvt_scene *scene, const uvt_vec3 p[3], const uvt_vec2 uv[3],
                                  int material, uvt_diag *diag);
uvt_status uvt_scene_add_quad(uvt_scene *scene, const uvt_vec3 p[4], const uvt_vec2 uv[4],
                              int material, uvt_diag *diag);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
