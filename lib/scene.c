/* scene.c - the scene model: what uvt_scene holds, its lifetime, and
 * building a scene in code (uvt_scene_add_*), each builder checking what
 * the file format checks. Reading the scene format is in scene_read.c.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "scene_internal.h"
#include "uvtrace/mesh.h"
#include "uvtrace/scene.h"

/* ---- The scene and the building API ------------------------------------ */

void uvt_scene_init(uvt_scene *scene)
{
    if (!scene) return;
    memset(scene, 0, sizeof *scene);
    scene->camera.eye = uvt_v3(0, 0, 0);
    scene->camera.look_at = uvt_v3(0, 0, -1);
    scene->camera.up = uvt_v3(0, 1, 0);
    scene->camera.vfov_deg = 45;
    scene->camera.width = 640;
    scene->camera.height = 480;
    scene->background = uvt_v3(0, 0, 0);
    scene->ambient = uvt_v3(0, 0, 0);
    scene->lights = NULL;
    scene->textures = NULL;
    scene->materials = NULL;
    scene->spheres = NULL;
    scene->meshes = NULL;
}

void uvt_scene_free(uvt_scene *scene)
{
    size_t i;
    if (!scene) return;
    for (i = 0; i < scene->n_textures; i++) {
        free(scene->textures[i].path);
        uvt_image_free(&scene->textures[i].image);
    }
    for (i = 0; i < scene->n_meshes; i++) uvt_mesh_free(&scene->meshes[i]);
    free(scene->lights);
    free(scene->textures);
    free(scene->materials);
    free(scene->spheres);
    free(scene->meshes);
    uvt_scene_init(scene);
}

uvt_material uvt_material_default(void)
{
    uvt_material m;
    memset(&m, 0, sizeof m);
    m.color = uvt_v3(UVT_R(0.8), UVT_R(0.8), UVT_R(0.8));
    m.texture = -1;
    m.sampler.filter = UVT_FILTER_BILINEAR;
    m.sampler.wrap_u = UVT_WRAP_REPEAT;
    m.sampler.wrap_v = UVT_WRAP_REPEAT;
    m.specular = 0;
    m.shininess = 32;
    return m;
}

/* Makes room for element n of an array of *cap elements (the scene's
 * cap_* field). The array is full when n >= *cap, which includes a
 * capacity of 0 with arrays set up by hand: then it grows to 2n (1 for
 * n = 0), so appending stays amortized O(1). */
static uvt_status sc_reserve(void **arr, size_t n, size_t *cap, size_t elem)
{
    size_t ncap, bytes;
    void *q;
    if (n >= (size_t)UVT_SCENE_MAX_ITEMS) return UVT_ERR_LIMIT;
    if (n < *cap) return UVT_OK;
    ncap = n ? 2 * n : 1;
    if (!uvt__mul_size(ncap, elem, &bytes)) return UVT_ERR_NOMEM;
    q = realloc(*arr, bytes);
    if (!q) return UVT_ERR_NOMEM;
    *arr = q;
    *cap = ncap;
    return UVT_OK;
}

static bool sc_color_ok(uvt_vec3 c)
{
    return uvt_v3_is_finite(c) && c.x >= 0 && c.y >= 0 && c.z >= 0;
}

/* An object's material: -1 (the default material, as the renderer draws
 * it) or an existing index. */
static bool sc_material_ok(const uvt_scene *scene, int m)
{
    return m == -1 || (m >= 0 && (size_t)m < scene->n_materials);
}

uvt_status uvt__scene_push_texture(uvt_scene *scene, uvt_image image, char *path, int *index)
{
    uvt_status st = sc_reserve((void **)&scene->textures, scene->n_textures, &scene->cap_textures,
                    sizeof *scene->textures);
    if (st) {
        uvt_image_free(&image);
        free(path);
        return st;
    }
    scene->textures[scene->n_textures].path = path;
    scene->textures[scene->n_textures].image = image;
    if (index) *index = (int)scene->n_textures;
    scene->n_textures++;
    return UVT_OK;
}

uvt_status uvt_scene_add_texture(uvt_scene *scene, uvt_image *image, int *index)
{
    uvt_image img;
    if (!image) return UVT_ERR_ARG;
    img = *image;
    memset(image, 0, sizeof *image); /* moved: the caller's struct is empty from here on */
    if (!scene || img.width < 1 || img.height < 1 || img.channels < 1 || img.channels > 4 ||
        !img.data) {
        uvt_image_free(&img);
        return UVT_ERR_ARG;
    }
    return uvt__scene_push_texture(scene, img, NULL, index);
}

/* sc_reserve for a builder: the fault named in diag as fn's ("more than
 * 1048576 spheres", "out of memory"). */
static uvt_status sc_reserve_diag(void **arr, size_t n, size_t *cap, size_t elem, const char *fn,
                                  const char *what, uvt_diag *diag)
{
    uvt_status st = sc_reserve(arr, n, cap, elem);
    if (st == UVT_ERR_LIMIT)
        return uvt__fail(diag, st, fn, 0, 0, "more than %ld %s", (long)UVT_SCENE_MAX_ITEMS, what);
    if (st) return uvt__fail(diag, st, fn, 0, 0, "out of memory");
    return UVT_OK;
}

/* "color (0.5 -1 0) must be finite and >= 0 in each component" */
static uvt_status sc_color_fail(uvt_diag *diag, const char *fn, const char *field, uvt_vec3 c)
{
    return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                     "%s (%g %g %g) must be finite and >= 0 in each component", field,
                     (double)c.x, (double)c.y, (double)c.z);
}

static uvt_status sc_material_fail(uvt_diag *diag, const char *fn, const uvt_scene *scene, int m)
{
    return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                     "material %d does not exist (the scene has %lu; -1 is the default)", m,
                     (unsigned long)scene->n_materials);
}

static bool sc_wrap_ok(uvt_wrap w)
{
    return w == UVT_WRAP_REPEAT || w == UVT_WRAP_CLAMP || w == UVT_WRAP_MIRROR;
}

#define SC_API_MATERIAL "uvt_scene_add_material"

uvt_status uvt_scene_add_material_diag(uvt_scene *scene, uvt_material m, int *index,
                                       uvt_diag *diag)
{
    const char *fn = SC_API_MATERIAL;
    uvt_status st;
    if (!scene) return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "no scene given");
    if (!sc_color_ok(m.color)) return sc_color_fail(diag, fn, "color", m.color);
    if (m.texture != -1 && (m.texture < 0 || (size_t)m.texture >= scene->n_textures))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                         "texture %d does not exist (the scene has %lu; -1 is none)", m.texture,
                         (unsigned long)scene->n_textures);
    if (m.sampler.filter != UVT_FILTER_NEAREST && m.sampler.filter != UVT_FILTER_BILINEAR &&
        m.sampler.filter != UVT_FILTER_TRILINEAR && m.sampler.filter != UVT_FILTER_EWA)
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                         "sampler.filter %d is not nearest, bilinear, trilinear or ewa",
                         (int)m.sampler.filter);
    if (!(m.sampler.max_anisotropy == 0 ||
          (m.sampler.max_anisotropy >= 1 && m.sampler.max_anisotropy <= UVT_MAX_ANISOTROPY)))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                         "sampler.max_anisotropy %d is not 0 (the default) or in 1 .. %d",
                         (int)m.sampler.max_anisotropy, (int)UVT_MAX_ANISOTROPY);
    if (!sc_wrap_ok(m.sampler.wrap_u) || !sc_wrap_ok(m.sampler.wrap_v))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                         "sampler.wrap_%c %d is not repeat, clamp or mirror",
                         sc_wrap_ok(m.sampler.wrap_u) ? 'v' : 'u',
                         (int)(sc_wrap_ok(m.sampler.wrap_u) ? m.sampler.wrap_v : m.sampler.wrap_u));
    if (!uvt_real_is_finite(m.specular) || m.specular < 0)
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "specular %g must be finite and >= 0",
                         (double)m.specular);
    if (!uvt_real_is_finite(m.shininess) || !(m.shininess > 0))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "shininess %g must be finite and > 0",
                         (double)m.shininess);
    st = sc_reserve_diag((void **)&scene->materials, scene->n_materials, &scene->cap_materials,
                         sizeof *scene->materials, fn, "materials", diag);
    if (st) return st;
    scene->materials[scene->n_materials] = m;
    if (index) *index = (int)scene->n_materials;
    scene->n_materials++;
    return UVT_OK;
}

uvt_status uvt_scene_add_material(uvt_scene *scene, uvt_material m, int *index)
{
    return uvt_scene_add_material_diag(scene, m, index, NULL);
}

#define SC_API_LIGHT "uvt_scene_add_light"

uvt_status uvt_scene_add_light_diag(uvt_scene *scene, uvt_light light, uvt_diag *diag)
{
    const char *fn = SC_API_LIGHT;
    uvt_status st;
    if (!scene) return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "no scene given");
    if (light.kind != UVT_LIGHT_POINT && light.kind != UVT_LIGHT_DIRECTIONAL)
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                         "kind %d is not UVT_LIGHT_POINT or UVT_LIGHT_DIRECTIONAL",
                         (int)light.kind);
    if (!sc_color_ok(light.color)) return sc_color_fail(diag, fn, "color", light.color);
    if (light.kind == UVT_LIGHT_POINT) {
        if (!uvt_v3_is_finite(light.position))
            return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "a point light's position is not finite");
    } else {
        if (!uvt_v3_is_finite(light.direction))
            return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                             "a directional light's direction is not finite");
        light.direction = uvt_v3_normalize(light.direction);
        if (uvt_v3_is_zero(light.direction))
            return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0,
                             "a directional light's direction is zero (it has no direction)");
    }
    st = sc_reserve_diag((void **)&scene->lights, scene->n_lights, &scene->cap_lights,
                         sizeof *scene->lights, fn, "lights", diag);
    if (st) return st;
    scene->lights[scene->n_lights++] = light;
    return UVT_OK;
}

uvt_status uvt_scene_add_light(uvt_scene *scene, uvt_light light)
{
    return uvt_scene_add_light_diag(scene, light, NULL);
}

#define SC_API_SPHERE "uvt_scene_add_sphere"

uvt_status uvt_scene_add_sphere_diag(uvt_scene *scene, uvt_sphere_object s, uvt_diag *diag)
{
    const char *fn = SC_API_SPHERE;
    uvt_status st;
    if (!scene) return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "no scene given");
    if (!uvt_v3_is_finite(s.sphere.center))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "sphere.center is not finite");
    if (!uvt_real_is_finite(s.sphere.radius) || !(s.sphere.radius > 0))
        return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "sphere.radius %g must be finite and > 0",
                         (double)s.sphere.radius);
    if (!sc_material_ok(scene, s.material)) return sc_material_fail(diag, fn, scene, s.material);
    st = sc_reserve_diag((void **)&scene->spheres, scene->n_spheres, &scene->cap_spheres,
                         sizeof *scene->spheres, fn, "spheres", diag);
    if (st) return st;
    scene->spheres[scene->n_spheres++] = s;
    return UVT_OK;
}

uvt_status uvt_scene_add_sphere(uvt_scene *scene, uvt_sphere_object s)
{
    return uvt_scene_add_sphere_diag(scene, s, NULL);
}

/* One index array of a face: all -1 (allowed only when may_be_absent), or
 * all n in [0, count). On failure *bad is the first corner at fault (0 for
 * a mix of -1 and indices). */
static bool sc_face_indices_ok(const int32_t *ix, int n, size_t count, bool may_be_absent, int *bad)
{
    int k;
    if (ix[0] == -1 && may_be_absent) {
        for (k = 1; k < n; k++)
            if (ix[k] != -1) {
                *bad = k;
                return false;
            }
        return true;
    }
    for (k = 0; k < n; k++)
        if (ix[k] < 0 || (size_t)ix[k] >= count) {
            *bad = k;
            return false;
        }
    return true;
}

#define SC_API_MESH "uvt_scene_add_mesh"

/* The mesh's first fault, named in diag (file = the function's name;
 * indices from 0, as in the arrays). */
static uvt_status sc_check_mesh(const uvt_scene *scene, const uvt_mesh *m, uvt_diag *diag)
{
    static const char *const what[3] = {"position (v)", "uv (vt)", "normal (vn)"};
    size_t i;
    if (!sc_material_ok(scene, m->material))
        return sc_material_fail(diag, SC_API_MESH, scene, m->material);
    if ((m->n_positions && !m->positions) || (m->n_uvs && !m->uvs) ||
        (m->n_normals && !m->normals) || (m->n_faces && !m->faces))
        return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0,
                         "an array is NULL but its count is not 0");
    if (m->n_positions > (size_t)UVT_MESH_MAX_ELEMENTS || m->n_uvs > (size_t)UVT_MESH_MAX_ELEMENTS ||
        m->n_normals > (size_t)UVT_MESH_MAX_ELEMENTS || m->n_faces > (size_t)UVT_MESH_MAX_ELEMENTS)
        return uvt__fail(diag, UVT_ERR_LIMIT, SC_API_MESH, 0, 0,
                         "more than %ld positions, uvs, normals or faces",
                         (long)UVT_MESH_MAX_ELEMENTS);
    for (i = 0; i < m->n_positions; i++)
        if (!uvt_v3_is_finite(m->positions[i]))
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0, "position %lu is not finite",
                             (unsigned long)i);
    for (i = 0; i < m->n_normals; i++)
        if (!uvt_v3_is_finite(m->normals[i]))
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0, "normal %lu is not finite",
                             (unsigned long)i);
    for (i = 0; i < m->n_uvs; i++)
        if (!uvt_v2_is_finite(m->uvs[i]))
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0, "uv %lu is not finite",
                             (unsigned long)i);
    for (i = 0; i < m->n_faces; i++) {
        const uvt_face *f = &m->faces[i];
        const int32_t *ix[3];
        size_t count[3];
        int j, bad = 0;
        if (m->face_materials && !sc_material_ok(scene, m->face_materials[i]))
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0,
                             "face %lu: material %ld does not exist (the scene has %lu; -1 is the "
                             "mesh's material)",
                             (unsigned long)i, (long)m->face_materials[i],
                             (unsigned long)scene->n_materials);
        if (f->n != 3 && f->n != 4)
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0,
                             "face %lu has n = %d corners (3 or 4)", (unsigned long)i, f->n);
        ix[0] = f->v, ix[1] = f->vt, ix[2] = f->vn;
        count[0] = m->n_positions, count[1] = m->n_uvs, count[2] = m->n_normals;
        for (j = 0; j < 3; j++) {
            if (sc_face_indices_ok(ix[j], f->n, count[j], j > 0, &bad)) continue;
            if (j > 0 && ix[j][0] == -1)
                return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0,
                                 "face %lu: %s index of corner %d is %ld but corner 0's is -1 "
                                 "(all -1 or all valid)",
                                 (unsigned long)i, what[j], bad, (long)ix[j][bad]);
            return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0,
                             "face %lu: %s index of corner %d is %ld, not in 0 .. %ld",
                             (unsigned long)i, what[j], bad, (long)ix[j][bad], (long)count[j] - 1);
        }
    }
    return UVT_OK;
}

uvt_status uvt_scene_add_mesh(uvt_scene *scene, uvt_mesh *moved, uvt_diag *diag)
{
    uvt_mesh mesh;
    uvt_status st;
    if (!moved) return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0, "no mesh given");
    mesh = *moved;
    memset(moved, 0, sizeof *moved); /* moved: the caller's struct is empty from here on */
    if (!scene) {
        uvt_mesh_free(&mesh);
        return uvt__fail(diag, UVT_ERR_ARG, SC_API_MESH, 0, 0, "no scene given");
    }
    st = sc_check_mesh(scene, &mesh, diag);
    if (!st && (st = uvt_mesh_split_quads(&mesh)) != UVT_OK) /* darts and bow-ties: two triangles */
        uvt__fail(diag, st, SC_API_MESH, 0, 0, "cannot split the mesh's non-convex quads: %s",
                  uvt_strerror(st));
    if (!st) {
        st = sc_reserve_diag((void **)&scene->meshes, scene->n_meshes, &scene->cap_meshes,
                             sizeof *scene->meshes, SC_API_MESH, "meshes", diag);
    }
    if (st) {
        uvt_mesh_free(&mesh);
        return st;
    }
    scene->meshes[scene->n_meshes++] = mesh;
    return UVT_OK;
}

/* One face of n corners as a mesh of its own, like the file's triangle and
 * quad statements. */
static uvt_status sc_add_face(uvt_scene *scene, int n, const uvt_vec3 *p, const uvt_vec2 *uv,
                              int material, uvt_diag *diag)
{
    uvt_mesh m;
    int k;
    const char *fn = n == 3 ? "uvt_scene_add_triangle" : "uvt_scene_add_quad";
    uvt_status st;
    if (!scene || !p) return uvt__fail(diag, UVT_ERR_ARG, fn, 0, 0, "no scene or no corners given");
    memset(&m, 0, sizeof m);
    m.positions = malloc((size_t)n * sizeof *m.positions);
    m.uvs = uv ? malloc((size_t)n * sizeof *m.uvs) : NULL;
    m.faces = malloc(sizeof *m.faces);
    if (!m.positions || !m.faces || (uv && !m.uvs)) {
        uvt_mesh_free(&m);
        return uvt__fail(diag, UVT_ERR_NOMEM, fn, 0, 0, "out of memory");
    }
    m.n_positions = (size_t)n;
    m.n_uvs = uv ? (size_t)n : 0;
    m.n_faces = 1;
    m.faces[0].n = n;
    for (k = 0; k < 4; k++) {
        m.faces[0].v[k] = k < n ? k : -1;
        m.faces[0].vt[k] = k < n && uv ? k : -1;
        m.faces[0].vn[k] = -1;
        if (k < n) {
            m.positions[k] = p[k];
            if (uv) m.uvs[k] = uv[k];
        }
    }
    m.material = material;
    st = uvt_scene_add_mesh(scene, &m, diag);
    if (st && diag) {
        /* The same fault in the words of this call: corners, not arrays. */
        char why[sizeof diag->message];
        snprintf(why, sizeof why, "%s", diag->message);
        if (strncmp(why, "position ", 9) == 0)
            uvt__fail(diag, st, fn, 0, 0, "corner %s", why + 9);
        else if (strncmp(why, "uv ", 3) == 0)
            uvt__fail(diag, st, fn, 0, 0, "the uv of corner %s", why + 3);
        else
            uvt__fail(diag, st, fn, 0, 0, "%s", why);
    }
    return st;
}

uvt_status uvt_scene_add_triangle(uvt_scene *scene, const uvt_vec3 p[3], const uvt_vec2 uv[3],
                                  int material, uvt_diag *diag)
{
    return sc_add_face(scene, 3, p, uv, material, diag);
}

uvt_status uvt_scene_add_quad(uvt_scene *scene, const uvt_vec3 p[4], const uvt_vec2 uv[4],
                              int material, uvt_diag *diag)
{
    return sc_add_face(scene, 4, p, uv, material, diag);
}
