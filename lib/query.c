/* query.c - the renderer's ray queries (render.h): the closest hit over
 * the spheres (brute force) and the faces (the BVH, bvh.h), with or without
 * its record, the record of a hit found before, and occlusion.
 *
 * Two ways to the same record. uvt_renderer_intersect makes the record
 * where the traversal ends, from the winner's candidate. uvt_renderer_closest
 * stops before: it returns t, the primitive's coordinates and its number,
 * which is what Embree's rtcIntersect1 returns (t, u, v, the primitive and
 * an unnormalised normal), and skips the point, the unit normal (a square
 * root and a division), uv, the shading normal and the material. uvt_renderer_record then makes the record of one such hit
 * by running the primitive's own hit test again on the same ray and
 * interval: the BVH reports what that test reports, bit for bit (bvh.h,
 * tests/test_bvh.c), so the record is the one uvt_renderer_intersect
 * gives, and a hit that the test does not report (a closest from another
 * ray) is refused instead of turned into a wrong record. */
#include <string.h>

#include "bvh.h"
#include "internal.h"
#include "render_internal.h"
#include "uvtrace/quad.h"
#include "uvtrace/render.h"
#include "uvtrace/triangle.h"

/* Each query's own copy of the shared steps below: out of line, their
 * out-pointers cost a float primary ray on Spot 821 instructions instead of
 * 772 (callgrind, tests/bench/ray_batch.c). Inlining changes no operation. */
#if defined(__GNUC__)
#define QUERY_INLINE static inline __attribute__((always_inline))
#else
#define QUERY_INLINE static inline
#endif

/* Fills uv, shading normal and material of a face hit (see uvt_intersection). */
QUERY_INLINE void face_attributes(const uvt_mesh *mesh, const uvt_face *face, uvt_intersection *sh)
{
    uvt_vec3 c = sh->hit.coords, n;
    n = sh->hit.normal;
    if (face->n == 3) {
        if (face->vt[0] >= 0)
            sh->uv = uvt_triangle_interpolate_v2(c, mesh->uvs[face->vt[0]], mesh->uvs[face->vt[1]],
                                                 mesh->uvs[face->vt[2]]);
        else
            sh->uv = uvt_v2(c.y, c.z);
        if (face->vn[0] >= 0)
            n = uvt_v3_normalize(uvt_triangle_interpolate_v3(c, mesh->normals[face->vn[0]],
                                                             mesh->normals[face->vn[1]],
                                                             mesh->normals[face->vn[2]]));
    } else {
        uvt_vec2 ab = uvt_v2(c.x, c.y);
        if (face->vt[0] >= 0) {
            uvt_vec2 t[4];
            int k;
            for (k = 0; k < 4; k++) t[k] = mesh->uvs[face->vt[k]];
            sh->uv = uvt_quad_interpolate_v2(ab, t);
        } else {
            sh->uv = ab;
        }
        if (face->vn[0] >= 0) {
            uvt_vec3 v[4];
            int k;
            for (k = 0; k < 4; k++) v[k] = mesh->normals[face->vn[k]];
            n = uvt_v3_normalize(uvt_quad_interpolate_v3(ab, v));
        }
    }
    sh->shading_normal = uvt_v3_is_zero(n) ? sh->hit.normal : n;
    sh->material = mesh->face_materials && mesh->face_materials[face - mesh->faces] >= 0
                       ? mesh->face_materials[face - mesh->faces]
                       : mesh->material;
}

/* The record of a hit h on face `face` of mesh `mesh`, global number g. */
QUERY_INLINE void face_record(const uvt_scene *scene, size_t mesh, size_t face, size_t g, uvt_hit h,
                        uvt_intersection *out)
{
    const uvt_mesh *m = &scene->meshes[mesh];
    const uvt_face *f = &m->faces[face];
    memset(out, 0, sizeof *out);
    out->hit = h;
    out->kind = f->n == 3 ? UVT_KIND_TRIANGLE : UVT_KIND_QUAD;
    out->object = mesh;
    out->face = face;
    out->primitive = g;
    face_attributes(m, f, out);
}

/* The record of a hit h on sphere i (global number i). */
QUERY_INLINE void sphere_record(const uvt_scene *scene, size_t i, uvt_hit h, uvt_intersection *out)
{
    memset(out, 0, sizeof *out);
    out->hit = h;
    out->kind = UVT_KIND_SPHERE;
    out->object = i;
    out->face = 0;
    out->primitive = i;
    out->uv = uvt_v2(h.coords.x, h.coords.y);
    out->shading_normal = h.normal;
    out->material = scene->spheres[i].material;
}

/* Coordinates compared by value (a hit's are finite; the test run again
 * gives the same bits, so this only refuses a closest from another ray). */
static bool same_coords(uvt_vec3 a, uvt_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* A finite ray with a non-zero direction. */
static inline bool ray_valid(uvt_ray ray)
{
    return uvt_v3_is_finite(ray.origin) && uvt_v3_is_finite(ray.dir) && !uvt_v3_is_zero(ray.dir);
}

/* The spheres' closest hit (brute force; on equal t the earlier sphere
 * stays): its number, or UINT32_MAX for none; *h and *t get its record
 * and t (*t must come in as tmax, and stays so for none). The faces must then beat it under
 * the tie rule (render.h), which uvt__bvh_intersect applies. */
QUERY_INLINE uint32_t spheres_closest(const uvt_scene *scene, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                                      uvt_real *t, uvt_hit *h)
{
    uint32_t best = UINT32_MAX;
    size_t i;
    if (scene->n_spheres) memset(h, 0, sizeof *h);
    for (i = 0; i < scene->n_spheres; i++) {
        uvt_hit sh;
        if (uvt_sphere_hit(scene->spheres[i].sphere, ray, tmin, tmax, &sh) && sh.t < *t) {
            *h = sh;
            *t = sh.t;
            best = (uint32_t)i;
        }
    }
    return best;
}

bool uvt_renderer_intersect(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                            uvt_intersection *out)
{
    uvt_hit best, h;
    uvt_real best_t = tmax;
    uint32_t best_global;
    uvt__bvh_winner win;

    if (!r || !(tmin < tmax) || !ray_valid(ray)) return false;
    best_global = spheres_closest(r->scene, ray, tmin, tmax, &best_t, &best);
    if (uvt__bvh_intersect(&r->bvh, r->scene, ray, tmin, tmax, best_t, best_global, &h, &win)) {
        if (out) {
            uvt__bvh_winner_record(&win, ray, &h);
            face_record(r->scene, win.prim.mesh, win.prim.face, win.prim.global, h, out);
        }
        return true;
    }
    if (best_global == UINT32_MAX) return false;
    if (out) sphere_record(r->scene, best_global, best, out);
    return true;
}

bool uvt_renderer_closest(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                          uvt_closest *out)
{
    uvt_hit best;
    uvt_real best_t = tmax;
    uint32_t best_global;
    uvt__bvh_winner win;

    if (!r || !(tmin < tmax) || !ray_valid(ray)) return false;
    best_global = spheres_closest(r->scene, ray, tmin, tmax, &best_t, &best);
    if (uvt__bvh_intersect(&r->bvh, r->scene, ray, tmin, tmax, best_t, best_global, &best, &win))
        best_global = win.prim.global;
    else if (best_global == UINT32_MAX)
        return false;
    if (out) {
        out->t = best.t;
        out->coords = best.coords;
        out->primitive = best_global;
    }
    return true;
}

uvt_status uvt_renderer_record(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                               const uvt_closest *c, uvt_intersection *out)
{
    const uvt_scene *scene;
    uvt_hit h;
    size_t mesh = 0, face = 0;
    bool hit;
    if (!r || !c || !out || !(tmin < tmax) || !ray_valid(ray)) return UVT_ERR_ARG;
    scene = r->scene;
    if (c->primitive < scene->n_spheres) {
        hit = uvt_sphere_hit(scene->spheres[c->primitive].sphere, ray, tmin, tmax, &h);
    } else {
        if (scene->n_meshes == 0) return UVT_ERR_ARG;
        mesh = uvt__bvh_mesh_of(r->first_global, scene->n_meshes, c->primitive);
        if (c->primitive < r->first_global[mesh]) return UVT_ERR_ARG;
        face = c->primitive - r->first_global[mesh];
        if (face >= scene->meshes[mesh].n_faces) return UVT_ERR_ARG;
        hit = uvt__face_hit(&scene->meshes[mesh], &scene->meshes[mesh].faces[face], ray, tmin, tmax, &h);
    }
    /* The primitive must report exactly c's hit for this ray and interval. */
    if (!hit || h.t != c->t || !same_coords(h.coords, c->coords)) return UVT_ERR_ARG;
    if (c->primitive < scene->n_spheres) sphere_record(scene, c->primitive, h, out);
    else face_record(scene, mesh, face, c->primitive, h, out);
    return UVT_OK;
}

bool uvt_renderer_occluded(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax)
{
    size_t i;
    if (!r || !(tmin < tmax) || !ray_valid(ray)) return false;
    for (i = 0; i < r->scene->n_spheres; i++)
        if (uvt_sphere_hit(r->scene->spheres[i].sphere, ray, tmin, tmax, NULL)) return true;
    return uvt__bvh_occluded(&r->bvh, r->scene, ray, tmin, tmax);
}
