/* render_internal.h - what the renderer's files share: the renderer itself
 * (made and shaded by lib/render.c, queried by lib/query.c), and what
 * lib/explain.c takes from the shading: the renderer's own shading, run
 * with a record of its terms, and its sample placement. Not installed. */
#ifndef UVT_RENDER_INTERNAL_H
#define UVT_RENDER_INTERNAL_H

#include "bvh.h"
#include "camera_internal.h"
#include "texfilter.h"
#include "uvtrace/explain.h"

struct uvt_renderer {
    const uvt_scene *scene;
    size_t *first_global; /* per mesh: global number of its face 0 */
    uvt__bvh bvh;
    uvt_real size;        /* max |coordinate| over all geometry, for epsilons */
    uvt_material default_material;
    uvt_bvh_stats stats;
    uvt__texfilter tex;   /* MIP pyramids of filtered materials (texfilter.h) */
};

/* The scene a renderer was built from, and the material of a hit
 * (-1: the default material). */
const uvt_scene *uvt__renderer_scene(const uvt_renderer *r);
const uvt_material *uvt__renderer_material(const uvt_renderer *r, int material);

/* uvt_renderer_shade_ray_differential(r, rd, UVT_AOV_COLOR) for a ray known to
 * hit, with its hit record sh (from uvt_renderer_intersect), recording the
 * shading terms into tr: tex_color and lod (textured materials), albedo,
 * ambient, flipped, ng, n, view, shadow_eps and, when tr->lights is not
 * NULL, lights[0 .. scene->n_lights - 1]. Returns the same value. */
uvt_vec3 uvt__shade_explain(const uvt_renderer *r, const uvt_ray_differential *rd,
                            const uvt_intersection *sh, uvt_explain *tr);

/* Where sample k of pixel (x, y) lies for spp samples (render.h), and the
 * ray differential uvt_render traces for it, for the camera's frame
 * (camera_internal.h). */
void uvt__sample_position(int x, int y, int k, int spp, uvt_real *px, uvt_real *py);
uvt_ray_differential uvt__sample_ray(const uvt__camera_frame *cam, int x, int y, int k, int spp);

#endif
