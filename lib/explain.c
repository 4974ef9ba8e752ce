/* explain.c - one sample of one pixel through the inverse map, with the
 * renderer's own numbers (uvtrace/explain.h). The hit comes from
 * uvt_renderer_intersect, the shading terms from the renderer's shading
 * function (render_internal.h), every AOV from uvt_renderer_shade_ray and the pixel
 * from uvt_render_pixel. What is derived here for display (camera terms,
 * sphere angles, texel indices) follows the formulas of render.h, sphere.h
 * and image.h, and the texture lookup is checked against the renderer's. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "image_internal.h"
#include "internal.h"
#include "render_internal.h"
#include "uvtrace/imageio.h"

const char *uvt_explain_outcome_name(uvt_explain_light_outcome outcome)
{
    switch (outcome) {
    case UVT_EXPLAIN_LIT: return "lit";
    case UVT_EXPLAIN_AT_POINT: return "at the light";
    case UVT_EXPLAIN_BEHIND: return "behind the surface";
    case UVT_EXPLAIN_AWAY: return "behind the shading normal";
    case UVT_EXPLAIN_SHADOWED: return "in shadow";
    }
    return "unknown";
}

void uvt_explain_free(uvt_explain *out)
{
    if (!out) return;
    free(out->lights);
    memset(out, 0, sizeof *out);
}

/* The camera's terms, as camera.h writes the formula (camera.c computes
 * the same, with the same fallbacks). */
static void camera_terms(const uvt_camera *cam, uvt_explain *e)
{
    uvt_vec3 w, right;
    uvt_real vfov = cam->vfov_deg;
    int width = cam->width > 0 ? cam->width : 1, height = cam->height > 0 ? cam->height : 1;
    w = uvt_v3_normalize(uvt_v3_sub(cam->look_at, cam->eye));
    if (uvt_v3_is_zero(w)) w = uvt_v3(0, 0, -1);
    right = uvt_v3_normalize(uvt_v3_cross(w, cam->up));
    if (uvt_v3_is_zero(right)) {
        uvt_vec3 alt = uvt_abs(w.y) > UVT_R(0.9) ? uvt_v3(0, 0, -1) : uvt_v3(0, 1, 0);
        right = uvt_v3_normalize(uvt_v3_cross(w, alt));
    }
    if (!(vfov > 0 && vfov < 180)) vfov = 45;
    e->cam_w = w;
    e->cam_r = right;
    e->cam_s = uvt_v3_cross(right, w);
    e->half_h = uvt_tan(vfov * (UVT_PI / 360));
    e->half_w = e->half_h * ((uvt_real)width / (uvt_real)height);
    e->sx = (2 * e->px / (uvt_real)width - 1) * e->half_w;
    e->sy = (1 - 2 * e->py / (uvt_real)height) * e->half_h;
}

/* The face's corners and their uvs. */
static void face_corners(const uvt_scene *scene, uvt_explain *e)
{
    const uvt_mesh *mesh = &scene->meshes[e->sh.object];
    const uvt_face *face = &mesh->faces[e->sh.face];
    int k;
    e->n_corners = face->n;
    e->has_corner_uv = face->vt[0] >= 0;
    for (k = 0; k < face->n; k++) {
        e->vertex[k] = face->v[k];
        e->corner[k] = mesh->positions[face->v[k]];
        e->uv_index[k] = e->has_corner_uv ? face->vt[k] : -1;
        if (e->has_corner_uv) e->corner_uv[k] = mesh->uvs[face->vt[k]];
    }
}

/* ---- the texture lookup, step by step (image.h) ---------------------------
 * The addressing (period reduction, nearest index, bilinear position and
 * snap, index wrap) is image.c's own, shared through image_internal.h, so
 * there is one copy of it; the blend is written out again from image.h and
 * the result is checked against the renderer's. */

static float lerp(float a, float b, float f)
{
    if (f == 0 || a == b) return a;
    return a + f * (b - a);
}

static bool same_color(uvt_color a, uvt_color b)
{
    return memcmp(&a, &b, sizeof a) == 0 ||
           (a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a);
}

static void texture_lookup(const uvt_image *img, uvt_explain *e)
{
    uvt_sampler s = e->sampler;
    uvt_real W = (uvt_real)img->width, H = (uvt_real)img->height;
    uvt_real su = uvt__reduce_uv(uvt__finite_or_zero(e->sh.uv.x), s.wrap_u);
    uvt_real sv = uvt__reduce_uv(uvt__finite_or_zero(e->sh.uv.y), s.wrap_v);
    uvt_color c;
    int k;
    e->tex_width = img->width;
    e->tex_height = img->height;
    e->uv_reduced = uvt_v2(su, sv);
    e->tex_x = su * W;
    e->tex_y = sv * H;
    if (s.filter == UVT_FILTER_TRILINEAR || s.filter == UVT_FILTER_EWA) {
        e->n_texels = 0; /* a footprint over a pyramid: not spelled out */
        e->lookup_matches = false;
        return;
    }
    /* Rows are counted from the bottom (r) and reported as stored rows,
     * H - 1 - r, unwrapped: the flip commutes with every wrap mode. */
    if (s.filter != UVT_FILTER_BILINEAR) {
        e->n_texels = 1;
        e->texel_raw[0][0] = uvt__floor_product(su, img->width);
        e->texel_raw[0][1] = img->height - 1 - uvt__floor_product(sv, img->height);
        e->weight[0] = 1;
    } else {
        uvt__axis ax = uvt__axis_at(uvt__texel_t(su, img->width), img->width);
        uvt__axis ay = uvt__axis_at(uvt__texel_t(sv, img->height), img->height);
        e->fx = (float)ax.f;
        e->fy = (float)ay.f;
        e->n_texels = 4;
        for (k = 0; k < 4; k++) {
            e->texel_raw[k][0] = ax.i0 + (k & 1);
            e->texel_raw[k][1] = img->height - 1 - (ay.i0 + (k >> 1));
        }
        e->weight[0] = (1 - e->fx) * (1 - e->fy);
        e->weight[1] = e->fx * (1 - e->fy);
        e->weight[2] = (1 - e->fx) * e->fy;
        e->weight[3] = e->fx * e->fy;
    }
    for (k = 0; k < e->n_texels; k++) {
        e->texel[k][0] = uvt__wrap_index(e->texel_raw[k][0], img->width, s.wrap_u);
        e->texel[k][1] = uvt__wrap_index(e->texel_raw[k][1], img->height, s.wrap_v);
        e->texel_value[k] = uvt_image_get(img, e->texel[k][0], e->texel[k][1]);
    }
    /* The check: the texels, blended as image.h says (lerp along the rows,
     * then between them), must give the renderer's colour. */
    if (e->n_texels == 1) {
        c = e->texel_value[0];
    } else {
        const uvt_color *t = e->texel_value;
        c.r = lerp(lerp(t[0].r, t[1].r, e->fx), lerp(t[2].r, t[3].r, e->fx), e->fy);
        c.g = lerp(lerp(t[0].g, t[1].g, e->fx), lerp(t[2].g, t[3].g, e->fx), e->fy);
        c.b = lerp(lerp(t[0].b, t[1].b, e->fx), lerp(t[2].b, t[3].b, e->fx), e->fy);
        c.a = lerp(lerp(t[0].a, t[1].a, e->fx), lerp(t[2].a, t[3].a, e->fx), e->fy);
    }
    e->lookup_matches = same_color(c, e->tex_color); /* tex_color: the renderer's */
}

/* ---- the whole sample ------------------------------------------------------ */

uvt_status uvt_render_explain(const uvt_renderer *r, const uvt_camera *camera,
                              const uvt_render_options *opt, int x, int y, int sample,
                              uvt_explain *out)
{
    const uvt_scene *scene;
    uvt_render_options def;
    uvt__camera_frame frame;
    uvt_explain *e = out;
    int a;

    if (out) memset(out, 0, sizeof *out);
    if (!r || !camera || !out) return UVT_ERR_ARG;
    if (!opt) {
        uvt_render_options_init(&def);
        opt = &def;
    }
    if (opt->spp < 1 || opt->spp > UVT_RENDER_MAX_SPP || sample < 0 || sample >= opt->spp)
        return UVT_ERR_ARG;
    if (camera->width < 1 || camera->height < 1 || x < 0 || y < 0 || x >= camera->width ||
        y >= camera->height)
        return UVT_ERR_ARG;
    scene = uvt__renderer_scene(r);

    e->x = x;
    e->y = y;
    e->sample = sample;
    e->spp = opt->spp;
    e->width = camera->width;
    e->height = camera->height;
    uvt__sample_position(x, y, sample, opt->spp, &e->px, &e->py);
    camera_terms(camera, e);
    uvt__camera_frame_of(camera, &frame);
    e->rd = uvt__sample_ray(&frame, x, y, sample, opt->spp);
    e->ray = e->rd.ray;
    e->background = scene->background;
    e->material = -1;
    e->texture = -1;

    for (a = 0; a < UVT_EXPLAIN_N_AOVS; a++)
        e->aov[a] = uvt_renderer_shade_ray_differential(r, &e->rd, (uvt_aov)a);
    e->color = e->aov[UVT_AOV_COLOR];
    {
        uvt_render_options po = *opt;
        po.aov = UVT_AOV_COLOR;
        e->pixel = uvt_render_pixel(r, camera, &po, x, y);
        e->rgb8[0] = uvt_quantize8((float)e->pixel.x, 0);
        e->rgb8[1] = uvt_quantize8((float)e->pixel.y, 0);
        e->rgb8[2] = uvt_quantize8((float)e->pixel.z, 0);
    }

    e->hit = uvt_renderer_intersect(r, e->ray, 0, UVT_REAL_MAX, &e->sh);
    if (!e->hit) return UVT_OK;

    if (e->sh.kind == UVT_KIND_SPHERE) {
        uvt_vec3 d;
        e->sphere = scene->spheres[e->sh.object].sphere;
        d = uvt_v3_sub(e->sh.hit.point, e->sphere.center);
        /* sphere.h: theta = atan2(-(z - cz), x - cx),
         * phi = atan2(hypot(x - cx, z - cz), -(y - cy)). */
        e->theta = uvt_atan2(-d.z, d.x);
        e->phi = uvt_atan2(uvt_sqrt(d.x * d.x + d.z * d.z), -d.y);
    } else {
        face_corners(scene, e);
    }

    {
        const uvt_material *mat = uvt__renderer_material(r, e->sh.material);
        e->material = e->sh.material;
        e->material_color = mat->color;
        e->specular = mat->specular;
        e->shininess = mat->shininess;
        e->sampler = mat->sampler;
        e->texture = mat->texture;
    }

    if (scene->n_lights) {
        e->lights = (uvt_explain_light *)calloc(scene->n_lights, sizeof *e->lights);
        if (!e->lights) {
            memset(out, 0, sizeof *out);
            return UVT_ERR_NOMEM;
        }
        e->n_lights = scene->n_lights;
    }
    /* The renderer's shading, recording its terms (and the texture colour
     * it sampled, which the lookup below is checked against). */
    (void)uvt__shade_explain(r, &e->rd, &e->sh, e);
    if (e->texture >= 0) texture_lookup(&scene->textures[e->texture].image, e);
    return UVT_OK;
}
