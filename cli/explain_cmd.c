/* explain_cmd.c - `uvtrace explain SCENE --pixel X Y`: one sample of one
 * pixel through the inverse map (uvtrace/explain.h), printed step by step
 * in the chapter's names, or as one JSON object (--json; the keys are
 * listed in README.md, "uvtrace explain"). Every number printed comes from
 * uvt_render_explain; nothing is computed here except the products that
 * spell a formula out (u_0 s + ...), which are printed beside the
 * renderer's result, never instead of it.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char *const kind_names[] = {"sphere", "triangle", "quad"};

/* ---- text ---------------------------------------------------------------- */

/* Numbers for people: %.9g keeps every float exact and doubles to 9 digits
 * (--json prints 17). */
static void v3(const char *before, uvt_vec3 v, const char *after)
{
    printf("%s(%.9g, %.9g, %.9g)%s", before, (double)v.x, (double)v.y, (double)v.z, after);
}

static void text_camera(const uvt_explain *e, const uvt_camera *cam)
{
    printf("1. the camera ray (render.h, THE CAMERA)\n");
    printf("   sample %d of %d at   px = %.9g, py = %.9g%s\n", e->sample, e->spp, (double)e->px,
           (double)e->py, e->spp == 1 ? "   (the pixel centre: x + 0.5, y + 0.5)" : "");
    v3("   eye                 ", cam->eye, "");
    v3(", look_at ", cam->look_at, "");
    v3(", up ", cam->up, "\n");
    v3("   w = normalize(look_at - eye)      = ", e->cam_w, "\n");
    v3("   r = normalize(w x up)             = ", e->cam_r, "\n");
    v3("   s = r x w                         = ", e->cam_s, "\n");
    printf("   h = tan(fov / 2) = tan(%.9g deg) = %.9g; h W / H = %.9g x %d / %d = %.9g\n",
           (double)cam->vfov_deg / 2, (double)e->half_h, (double)e->half_h, e->width, e->height,
           (double)e->half_w);
    printf("   a = (2 px / W - 1) h W / H        = (2 x %.9g / %d - 1) x %.9g = %.9g\n",
           (double)e->px, e->width, (double)e->half_w, (double)e->sx);
    printf("   b = (1 - 2 py / H) h              = (1 - 2 x %.9g / %d) x %.9g = %.9g\n",
           (double)e->py, e->height, (double)e->half_h, (double)e->sy);
    v3("   origin = eye                      = ", e->ray.origin, "\n");
    v3("   dir = normalize(w + a r + b s)    = ", e->ray.dir, "\n\n");
}

static void text_hit(const uvt_explain *e)
{
    const uvt_intersection *sh = &e->sh;
    int k;
    printf("2. the hit (the closest of all primitives, render.h ORDER OF HITS)\n");
    if (sh->kind == UVT_KIND_SPHERE) {
        printf("   sphere %zu (primitive %zu)", sh->object, sh->primitive);
        v3(", centre ", e->sphere.center, "");
        printf(", radius %.9g\n", (double)e->sphere.radius);
    } else {
        printf("   %s: mesh %zu, face %zu (primitive %zu), corners", kind_names[sh->kind], sh->object,
               sh->face, sh->primitive);
        for (k = 0; k < e->n_corners; k++) printf(" v%d", e->vertex[k] + 1);
        printf(" (OBJ numbering)\n");
        for (k = 0; k < e->n_corners; k++) {
            printf("   p%d = ", k);
            v3("", e->corner[k], "\n");
        }
    }
    printf("   t                   %.17g\n", (double)sh->hit.t);
    v3("   point = o + t dir   ", sh->hit.point, "\n");
    v3("   geometric normal    ", sh->hit.normal, "\n");
    v3("   shading normal      ", sh->shading_normal, "\n\n");
}

static void text_uv(const uvt_explain *e)
{
    const uvt_intersection *sh = &e->sh;
    const uvt_vec3 c = sh->hit.coords;
    int k;
    printf("3. the texture coordinates\n");
    if (sh->kind == UVT_KIND_SPHERE) {
        uvt_vec3 d = uvt_v3_sub(sh->hit.point, e->sphere.center);
        printf("   the sphere map (section 15.1, sphere.h), from p - c = (%.9g, %.9g, %.9g):\n",
               (double)d.x, (double)d.y, (double)d.z);
        printf("   theta = atan2(-(z - cz), x - cx)              = %.17g rad\n", (double)e->theta);
        printf("   phi   = atan2(hypot(x - cx, z - cz), -(y - cy)) = %.17g rad\n", (double)e->phi);
        printf("   u = (theta + pi) / 2 pi = %.17g%s\n", (double)sh->uv.x,
               (double)e->theta >= 3.14159265358979 ? "   (the seam: folded to 0)" : "");
        printf("   v = phi / pi            = %.17g\n\n", (double)sh->uv.y);
        return;
    }
    if (sh->kind == UVT_KIND_TRIANGLE) {
        printf("   barycentric weights (s, t, w) = (%.17g, %.17g, %.17g) of p0, p1, p2\n",
               (double)c.x, (double)c.y, (double)c.z);
        if (!e->has_corner_uv) {
            printf("   the face has no vt: (u, v) = (t, w) = (%.17g, %.17g)\n\n", (double)sh->uv.x,
                   (double)sh->uv.y);
            return;
        }
        for (k = 0; k < 3; k++)
            printf("   (u%d, v%d) = (%.9g, %.9g)   (vt %d)\n", k, k, (double)e->corner_uv[k].x,
                   (double)e->corner_uv[k].y, e->uv_index[k] + 1);
        printf("   u = s u0 + t u1 + w u2 = %.9g x %.9g + %.9g x %.9g + %.9g x %.9g = %.17g\n",
               (double)c.x, (double)e->corner_uv[0].x, (double)c.y, (double)e->corner_uv[1].x,
               (double)c.z, (double)e->corner_uv[2].x, (double)sh->uv.x);
        printf("   v = s v0 + t v1 + w v2 = %.9g x %.9g + %.9g x %.9g + %.9g x %.9g = %.17g\n\n",
               (double)c.x, (double)e->corner_uv[0].y, (double)c.y, (double)e->corner_uv[1].y,
               (double)c.z, (double)e->corner_uv[2].y, (double)sh->uv.y);
        return;
    }
    printf("   bilinear patch coordinates (alpha, beta) = (%.17g, %.17g)\n", (double)c.x, (double)c.y);
    if (!e->has_corner_uv) {
        printf("   the face has no vt: (u, v) = (alpha, beta)\n\n");
        return;
    }
    for (k = 0; k < 4; k++)
        printf("   (u%d, v%d) = (%.9g, %.9g)   (vt %d)\n", k, k, (double)e->corner_uv[k].x,
               (double)e->corner_uv[k].y, e->uv_index[k] + 1);
    {
        double a = (double)c.x, b = (double)c.y;
        printf("   weights (1-alpha)(1-beta), alpha(1-beta), alpha beta, (1-alpha) beta\n"
               "         = %.9g, %.9g, %.9g, %.9g\n",
               (1 - a) * (1 - b), a * (1 - b), a * b, (1 - a) * b);
    }
    printf("   (u, v) = the blend of the four (uk, vk) with these weights = (%.17g, %.17g)\n\n",
           (double)sh->uv.x, (double)sh->uv.y);
}

static void text_texture(const uvt_explain *e, const uvt_scene *scene)
{
    int k;
    printf("4. the texture lookup (image.h)\n");
    printf("   material %d", e->material);
    v3(": colour ", e->material_color, "");
    if (e->texture < 0) {
        printf(", no texture: the albedo is the colour\n\n");
        return;
    }
    printf(", texture %d (%s), %d x %d texels\n", e->texture,
           scene->textures[e->texture].path ? scene->textures[e->texture].path : "made in code",
           e->tex_width, e->tex_height);
    printf("   filter %s (uvt_filter %d), wrap %s in u, %s in v\n", uvt_filter_name(e->sampler.filter),
           (int)e->sampler.filter, cli_wrap_name(e->sampler.wrap_u), cli_wrap_name(e->sampler.wrap_v));
    printf("   (u, v) = (%.17g, %.17g); less whole wrap periods: (%.17g, %.17g)\n",
           (double)e->sh.uv.x, (double)e->sh.uv.y, (double)e->uv_reduced.x, (double)e->uv_reduced.y);
    printf("   x = u W = %.17g,   y = v H = %.17g (rows from the bottom)\n", (double)e->tex_x, (double)e->tex_y);
    if (e->n_texels == 0) {
        printf("   %s: a footprint over the MIP pyramid (mip.h, footprint.h); the renderer used\n"
               "   level %.9g; the texels are not listed one by one for this filter\n",
               uvt_filter_name(e->sampler.filter), (double)e->lod);
    } else if (e->n_texels == 1) {
        printf("   nearest: column floor(x) = %d -> %d, row floor(y) = %d from the bottom, stored row\n"
               "   H - 1 - %d = %d -> %d after the wrap\n",
               e->texel_raw[0][0], e->texel[0][0], e->tex_height - 1 - e->texel_raw[0][1],
               e->tex_height - 1 - e->texel_raw[0][1], e->texel_raw[0][1], e->texel[0][1]);
    } else {
        printf("   bilinear: x - 0.5 = %.9g -> i0 = %d, fx = %.9g;  y - 0.5 = %.9g -> r0 = %d, fy = %.9g\n"
               "   (rows r0 and r0 + 1 from the bottom: stored rows %d and %d before the wrap)\n",
               (double)e->tex_x - 0.5, e->texel_raw[0][0], (double)e->fx, (double)e->tex_y - 0.5,
               e->tex_height - 1 - e->texel_raw[0][1], (double)e->fy, e->texel_raw[0][1], e->texel_raw[2][1]);
    }
    for (k = 0; k < e->n_texels; k++) {
        uvt_color t = e->texel_value[k];
        printf("   texel (%d, %d)", e->texel[k][0], e->texel[k][1]);
        if (e->texel[k][0] != e->texel_raw[k][0] || e->texel[k][1] != e->texel_raw[k][1])
            printf(" [wrapped from (%d, %d)]", e->texel_raw[k][0], e->texel_raw[k][1]);
        printf(": linear (%.9g, %.9g, %.9g)", (double)t.r, (double)t.g, (double)t.b);
        printf(", sRGB 8-bit (%d, %d, %d)", uvt_quantize8(t.r, 0), uvt_quantize8(t.g, 0),
               uvt_quantize8(t.b, 0));
        if (e->n_texels == 4) printf(", weight %.9g", (double)e->weight[k]);
        printf("\n");
    }
    if (e->n_texels == 4)
        printf("   blend: lower = lerp(T00, T10, fx), upper = lerp(T01, T11, fx), lerp(lower, upper, fy)\n");
    printf("   (an 8-bit sRGB texture was decoded when loaded: linear = ((k / 255 + 0.055) / 1.055)^2.4,\n"
           "    or k / 255 / 12.92 for k / 255 <= 0.04045; 'raw' textures are k / 255)\n");
    printf("   the renderer sampled (%.9g, %.9g, %.9g)%s\n\n", (double)e->tex_color.r,
           (double)e->tex_color.g, (double)e->tex_color.b,
           e->lookup_matches ? "; the texels above blend to exactly this"
           : e->n_texels == 0 ? ""
                              : "; WARNING: the texels above do not blend to it");
}

static void text_shading(const uvt_explain *e, const uvt_scene *scene)
{
    size_t i;
    uvt_vec3 sum;
    printf("5. the shading (render.h, uvt_renderer_shade_ray: ambient + Lambert + Blinn-Phong)\n");
    v3("   albedo = material colour x texture colour = ", e->albedo, "\n");
    v3("   ambient term = ambient ", scene->ambient, "");
    v3(" x albedo = ", e->ambient, "\n");
    if (e->flipped) printf("   seen from behind the geometric normal: both normals flipped\n");
    v3("   ng = ", e->ng, "");
    v3(", n = ", e->n, "");
    v3(", view = ", e->view, "\n");
    printf("   shadow rays start at p + eps ng, eps = %.9g\n", (double)e->shadow_eps);
    sum = e->ambient;
    for (i = 0; i < e->n_lights; i++) {
        const uvt_explain_light *L = &e->lights[i];
        const uvt_light *SL = &scene->lights[i];
        printf("   light %zu, %s", i, L->kind == UVT_LIGHT_POINT ? "point at " : "directional ");
        v3("", L->kind == UVT_LIGHT_POINT ? SL->position : SL->direction, "");
        v3(", colour ", SL->color, "");
        printf(": %s\n", uvt_explain_outcome_name(L->outcome));
        if (L->outcome == UVT_EXPLAIN_AT_POINT) continue;
        v3("      l = ", L->l, "");
        printf(", d = %.9g, 1 / d^2 = %.9g, ng . l = %.9g, n . l = %.9g\n", (double)L->distance,
               (double)L->falloff, (double)L->ng_dot_l, (double)L->n_dot_l);
        if (L->outcome != UVT_EXPLAIN_LIT) continue;
        v3("      diffuse = colour / d^2 x albedo x n.l = ", L->diffuse, "\n");
        sum = uvt_v3_add(sum, L->diffuse);
        if (e->specular > 0) {
            printf("      n . h = %.9g, h = normalize(l + view)\n", (double)L->n_dot_h);
            printf("      specular = colour / d^2 x %.9g x (n.h)^%.9g", (double)e->specular,
                   (double)e->shininess);
            v3(" = ", L->specular, "\n");
            sum = uvt_v3_add(sum, L->specular);
        }
    }
    v3("   colour = ambient + the lights' terms = ", e->color, " (linear)\n\n");
    (void)sum;
}

static void text_written(const uvt_explain *e)
{
    printf("%s. what 'uvtrace render' writes for the pixel\n", e->hit ? "6" : "3");
    if (e->spp > 1)
        printf("   (the mean of its %d samples, of which this was sample %d)\n", e->spp, e->sample);
    v3("   colour, linear (.pfm, .exr)  ", e->pixel, "\n");
    printf("   8-bit sRGB (.png, .ppm)      (%d, %d, %d)   (1.055 c^(1/2.4) - 0.055, x 255, rounded)\n",
           e->rgb8[0], e->rgb8[1], e->rgb8[2]);
    printf("   this sample's AOVs:");
    v3(" uv ", e->aov[UVT_AOV_UV], ",");
    v3(" barycentric ", e->aov[UVT_AOV_BARYCENTRIC], ",\n");
    v3("      normal ", e->aov[UVT_AOV_NORMAL], ",");
    printf(" depth %.9g\n", (double)e->aov[UVT_AOV_DEPTH].x);
}

static void print_text(const cli_explain_args *ea, const uvt_explain *e, const uvt_camera *cam,
                       const uvt_scene *scene)
{
    printf("uvtrace explain %s, pixel (%d, %d) of %d x %d, uvt_real = %s\n\n", ea->scene, e->x, e->y,
           e->width, e->height, uvt_real_size() == 4 ? "float" : "double");
    text_camera(e, cam);
    if (!e->hit) {
        printf("2. the ray hits nothing: the pixel gets the background");
        v3(" ", e->background, "\n\n");
        text_written(e);
        return;
    }
    text_hit(e);
    text_uv(e);
    text_texture(e, scene);
    text_shading(e, scene);
    text_written(e);
}

/* ---- JSON ---------------------------------------------------------------- */

/* 17 significant digits: every double (and float) reads back exactly.
 * Non-finite values (never produced for a hit) print as null. */
static void jn(double v)
{
    if (v - v == 0) printf("%.17g", v);
    else printf("null");
}

/* A list of n numbers: [1, 0.5, 2]. */
static void jlist(const double *v, int n)
{
    int k;
    printf("[");
    for (k = 0; k < n; k++) {
        if (k) printf(", ");
        jn(v[k]);
    }
    printf("]");
}

static void jvec3(uvt_vec3 v)
{
    double a[3];
    a[0] = (double)v.x;
    a[1] = (double)v.y;
    a[2] = (double)v.z;
    jlist(a, 3);
}

static void jvec2(uvt_vec2 v)
{
    double a[2];
    a[0] = (double)v.x;
    a[1] = (double)v.y;
    jlist(a, 2);
}

static void jv3(const char *key, uvt_vec3 v, bool comma)
{
    printf("\"%s\": ", key);
    jvec3(v);
    printf("%s", comma ? ", " : "");
}

static void jcolor(const char *key, uvt_color c, bool comma)
{
    double a[4];
    a[0] = c.r;
    a[1] = c.g;
    a[2] = c.b;
    a[3] = c.a;
    printf("\"%s\": ", key);
    jlist(a, 4);
    printf("%s", comma ? ", " : "");
}

static void jkey(const char *key, double v, bool comma)
{
    printf("\"%s\": ", key);
    jn(v);
    if (comma) printf(", ");
}

/* A JSON string: quotes, backslashes and control bytes escaped. */
static void jstr(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') printf("\\%c", ch);
        else if (ch < 0x20) printf("\\u%04x", ch);
        else putchar(ch);
    }
    putchar('"');
}

static void print_json(const cli_explain_args *ea, const uvt_explain *e, const uvt_scene *scene)
{
    int k;
    size_t i;
    printf("{\"scene\": ");
    jstr(ea->scene);
    printf(", \"precision\": \"%s\", \"size\": [%d, %d], \"pixel\": [%d, %d], \"sample\": %d, "
           "\"spp\": %d,\n",
           uvt_real_size() == 4 ? "float" : "double", e->width, e->height, e->x, e->y, e->sample,
           e->spp);
    printf(" \"ray\": {\"position\": [");
    jn((double)e->px);
    printf(", ");
    jn((double)e->py);
    printf("], ");
    jv3("w", e->cam_w, true);
    jv3("r", e->cam_r, true);
    jv3("s", e->cam_s, true);
    jkey("half_h", (double)e->half_h, true);
    jkey("half_w", (double)e->half_w, true);
    jkey("a", (double)e->sx, true);
    jkey("b", (double)e->sy, true);
    jv3("origin", e->ray.origin, true);
    jv3("dir", e->ray.dir, false);
    printf("},\n");
    if (!e->hit) {
        printf(" \"hit\": null, \"uv\": null, \"texel\": null, \"shading\": null,\n");
    } else {
        const uvt_intersection *sh = &e->sh;
        printf(" \"hit\": {\"kind\": \"%s\", \"object\": %zu, \"face\": %zu, \"primitive\": %zu, ",
               kind_names[sh->kind], sh->object, sh->face, sh->primitive);
        jkey("t", (double)sh->hit.t, true);
        jv3("point", sh->hit.point, true);
        jv3("normal", sh->hit.normal, true);
        jv3("shading_normal", sh->shading_normal, true);
        jv3("coords", sh->hit.coords, true);
        if (sh->kind == UVT_KIND_SPHERE) {
            jv3("center", e->sphere.center, true);
            jkey("radius", (double)e->sphere.radius, false);
        } else {
            printf("\"vertices\": [");
            for (k = 0; k < e->n_corners; k++) printf("%s%d", k ? ", " : "", e->vertex[k]);
            printf("], \"corners\": [");
            for (k = 0; k < e->n_corners; k++) {
                printf("%s", k ? ", " : "");
                jvec3(e->corner[k]);
            }
            printf("]");
        }
        printf("},\n \"uv\": {");
        jkey("u", (double)sh->uv.x, true);
        jkey("v", (double)sh->uv.y, sh->kind == UVT_KIND_SPHERE || e->has_corner_uv);
        if (sh->kind == UVT_KIND_SPHERE) {
            jkey("theta", (double)e->theta, true);
            jkey("phi", (double)e->phi, false);
        } else if (e->has_corner_uv) {
            printf("\"corner_uv\": [");
            for (k = 0; k < e->n_corners; k++) {
                printf("%s", k ? ", " : "");
                jvec2(e->corner_uv[k]);
            }
            printf("]");
        }
        printf("},\n");
        if (e->texture < 0) {
            printf(" \"texel\": null,\n");
        } else {
            printf(" \"texel\": {\"texture\": %d, \"path\": ", e->texture);
            if (scene->textures[e->texture].path) jstr(scene->textures[e->texture].path);
            else printf("null");
            printf(", \"size\": [%d, %d], \"filter\": \"%s\", \"wrap\": [\"%s\", \"%s\"], ", e->tex_width,
                   e->tex_height, uvt_filter_name(e->sampler.filter), cli_wrap_name(e->sampler.wrap_u),
                   cli_wrap_name(e->sampler.wrap_v));
            printf("\"uv_reduced\": ");
            jvec2(e->uv_reduced);
            printf(", ");
            jkey("x", (double)e->tex_x, true);
            jkey("y", (double)e->tex_y, true);
            jkey("lod", e->lod, true);
            jkey("fx", e->fx, true);
            jkey("fy", e->fy, true);
            printf("\"texels\": [");
            for (k = 0; k < e->n_texels; k++) {
                printf("%s{\"raw\": [%d, %d], \"index\": [%d, %d], ", k ? ", " : "", e->texel_raw[k][0],
                       e->texel_raw[k][1], e->texel[k][0], e->texel[k][1]);
                jcolor("value", e->texel_value[k], true);
                jkey("weight", e->weight[k], false);
                printf("}");
            }
            printf("], ");
            jcolor("value", e->tex_color, true);
            printf("\"matches\": %s},\n", e->lookup_matches ? "true" : "false");
        }
        printf(" \"shading\": {\"material\": %d, ", e->material);
        jv3("material_color", e->material_color, true);
        jv3("albedo", e->albedo, true);
        jv3("ambient", e->ambient, true);
        printf("\"flipped\": %s, ", e->flipped ? "true" : "false");
        jv3("ng", e->ng, true);
        jv3("n", e->n, true);
        jv3("view", e->view, true);
        jkey("shadow_eps", (double)e->shadow_eps, true);
        jkey("specular", (double)e->specular, true);
        jkey("shininess", (double)e->shininess, true);
        printf("\"lights\": [");
        for (i = 0; i < e->n_lights; i++) {
            const uvt_explain_light *L = &e->lights[i];
            printf("%s\n   {\"kind\": \"%s\", \"outcome\": \"%s\", ", i ? "," : "",
                   L->kind == UVT_LIGHT_POINT ? "point" : "directional",
                   uvt_explain_outcome_name(L->outcome));
            jv3("l", L->l, true);
            jkey("distance", (double)L->distance, true);
            jkey("falloff", (double)L->falloff, true);
            jkey("ng_dot_l", (double)L->ng_dot_l, true);
            jkey("n_dot_l", (double)L->n_dot_l, true);
            jv3("radiance", L->radiance, true);
            jv3("diffuse", L->diffuse, true);
            jkey("n_dot_h", (double)L->n_dot_h, true);
            jv3("specular", L->specular, false);
            printf("}");
        }
        printf("]},\n");
    }
    printf(" \"color\": {");
    jv3("sample", e->color, true);
    jv3("pixel", e->pixel, true);
    printf("\"srgb8\": [%d, %d, %d], ", e->rgb8[0], e->rgb8[1], e->rgb8[2]);
    jv3("background", e->background, false);
    printf("},\n \"aov\": {");
    for (k = 0; k < UVT_EXPLAIN_N_AOVS; k++) jv3(uvt_aov_name((uvt_aov)k), e->aov[k], k + 1 < UVT_EXPLAIN_N_AOVS);
    printf("}}\n");
}

/* ---- the command ------------------------------------------------------------ */

int cli_explain_main(int argc, char **argv)
{
    cli_explain_args ea;
    uvt_scene scene;
    uvt_renderer *renderer = NULL;
    uvt_camera camera;
    uvt_render_options opt;
    uvt_explain e;
    uvt_status st;
    int rc;

    if ((rc = cli_explain_parse(argc, argv, &ea)) >= 0) return rc;
    if (!cli_load_scene(ea.scene, -1, &scene, &renderer)) return CLI_EXIT_FAIL;
    camera = scene.camera;
    if (ea.width > 0) {
        camera.width = ea.width;
        camera.height = ea.height;
    }
    rc = CLI_EXIT_FAIL;
    if (ea.x >= camera.width || ea.y >= camera.height) {
        rc = cli_usage("explain", "--pixel %d %d is outside the %dx%d image (0..%d, 0..%d)", ea.x, ea.y,
                       camera.width, camera.height, camera.width - 1, camera.height - 1);
    } else {
        uvt_render_options_init(&opt);
        opt.spp = ea.spp;
        st = uvt_render_explain(renderer, &camera, &opt, ea.x, ea.y, ea.sample, &e);
        if (st != UVT_OK) {
            cli_error("%s: %s", ea.scene, uvt_strerror(st));
        } else {
            if (ea.json) print_json(&ea, &e, &scene);
            else print_text(&ea, &e, &camera, &scene);
            uvt_explain_free(&e);
            rc = fflush(stdout) == 0 && !ferror(stdout) ? CLI_EXIT_OK : CLI_EXIT_FAIL;
            if (rc != CLI_EXIT_OK) cli_error("cannot write to stdout");
        }
    }
    uvt_renderer_free(renderer);
    uvt_scene_free(&scene);
    return rc;
}
