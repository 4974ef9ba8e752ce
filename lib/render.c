/* render.c - the renderer: scene checks and the BVH build, shading, AOVs,
 * stratified supersampling and the tiled multi-threaded render loop (the
 * ray queries, with (u, v) and normals at the hit, are in query.c). The
 * behaviour is documented in uvtrace/render.h. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bvh.h"
#include "internal.h"
#include "render_internal.h"
#include "texfilter.h"
#include "uvtrace/render.h"

/* ---- names and options -------------------------------------------------- */

static const char *const aov_names[] = {"color", "uv", "normal", "depth", "barycentric", "lod"};

const char *uvt_aov_name(uvt_aov aov)
{
    if ((int)aov < 0 || (int)aov >= (int)(sizeof aov_names / sizeof aov_names[0])) return "unknown";
    return aov_names[aov];
}

bool uvt_aov_parse(const char *name, uvt_aov *out)
{
    int i;
    if (!name) return false;
    for (i = 0; i < (int)(sizeof aov_names / sizeof aov_names[0]); i++) {
        if (strcmp(name, aov_names[i]) == 0) {
            if (out) *out = (uvt_aov)i;
            return true;
        }
    }
    return false;
}

void uvt_render_options_init(uvt_render_options *opt)
{
    if (!opt) return;
    opt->spp = 1;
    opt->threads = 0;
    opt->aov = UVT_AOV_COLOR;
    opt->progress = NULL;
    opt->progress_user = NULL;
    opt->cancelled = NULL;
    opt->cancel_user = NULL;
    opt->region[0] = opt->region[1] = opt->region[2] = opt->region[3] = 0;
    opt->coverage = 0;
}

/* ---- construction ------------------------------------------------------- */

static bool index_ok(int32_t i, size_t n) { return i >= 0 && (size_t)i < n; }

static bool material_index_ok(const uvt_scene *scene, int m)
{
    return m == -1 || (m >= 0 && (size_t)m < scene->n_materials);
}

static uvt_real vmax_abs(uvt_vec3 p)
{
    uvt_real m = uvt_abs(p.x);
    if (uvt_abs(p.y) > m) m = uvt_abs(p.y);
    if (uvt_abs(p.z) > m) m = uvt_abs(p.z);
    return m;
}

#define RN_FN "uvt_renderer_new"

/* Checks every index the renderer follows; see uvt_renderer_new in
 * render.h for the list. Also returns the geometry's size. The first fault
 * is named in diag (objects and indices counted from 0). */
static uvt_status check_scene(const uvt_scene *scene, uvt_real *size, uvt_diag *diag)
{
    size_t i, f;
    uvt_real s = 0;
    if ((scene->n_lights && !scene->lights) || (scene->n_textures && !scene->textures) ||
        (scene->n_materials && !scene->materials) || (scene->n_spheres && !scene->spheres) ||
        (scene->n_meshes && !scene->meshes))
        return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                         "a scene array is NULL but its count is not 0");
    for (i = 0; i < scene->n_materials; i++) {
        int t = scene->materials[i].texture;
        if (t == -1) continue;
        if (t < 0 || (size_t)t >= scene->n_textures)
            return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                             "material %lu: texture %d does not exist (the scene has %lu)",
                             (unsigned long)i, t, (unsigned long)scene->n_textures);
        {
            const uvt_image *img = &scene->textures[t].image;
            if (!img->data || img->width < 1 || img->height < 1 || img->channels < 1 ||
                img->channels > 4)
                return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                 "material %lu: texture %d has no pixels", (unsigned long)i, t);
        }
    }
    for (i = 0; i < scene->n_spheres; i++) {
        const uvt_sphere_object *so = &scene->spheres[i];
        uvt_real r = so->sphere.radius, m;
        if (!uvt_v3_is_finite(so->sphere.center) || !(r > 0 && r <= UVT_REAL_MAX))
            return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                             "sphere %lu: centre not finite or radius not > 0", (unsigned long)i);
        if (!material_index_ok(scene, so->material))
            return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                             "sphere %lu: material %d does not exist (the scene has %lu; -1 is the default)",
                             (unsigned long)i, so->material, (unsigned long)scene->n_materials);
        m = vmax_abs(so->sphere.center) + r;
        if (m > s) s = m;
    }
    for (i = 0; i < scene->n_meshes; i++) {
        const uvt_mesh *mesh = &scene->meshes[i];
        if (!material_index_ok(scene, mesh->material))
            return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                             "mesh %lu: material %d does not exist (the scene has %lu; -1 is the default)",
                             (unsigned long)i, mesh->material, (unsigned long)scene->n_materials);
        for (f = 0; mesh->face_materials && f < mesh->n_faces; f++)
            if (!material_index_ok(scene, mesh->face_materials[f]))
                return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                 "mesh %lu, face %lu: material %ld does not exist (the scene has %lu)",
                                 (unsigned long)i, (unsigned long)f, (long)mesh->face_materials[f],
                                 (unsigned long)scene->n_materials);
        if (mesh->n_faces && !mesh->faces)
            return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0, "mesh %lu: faces is NULL",
                             (unsigned long)i);
        for (f = 0; f < mesh->n_faces; f++) {
            const uvt_face *face = &mesh->faces[f];
            int k;
            if (face->n != 3 && face->n != 4)
                return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                 "mesh %lu, face %lu: n = %d corners (3 or 4)", (unsigned long)i,
                                 (unsigned long)f, face->n);
            for (k = 0; k < face->n; k++) {
                uvt_vec3 p;
                if (!index_ok(face->v[k], mesh->n_positions) || !mesh->positions)
                    return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                     "mesh %lu, face %lu: position index of corner %d is %ld, "
                                     "not in 0 .. %ld",
                                     (unsigned long)i, (unsigned long)f, k, (long)face->v[k],
                                     (long)mesh->n_positions - 1);
                p = mesh->positions[face->v[k]];
                if (!uvt_v3_is_finite(p))
                    return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                     "mesh %lu: position %ld is not finite", (unsigned long)i,
                                     (long)face->v[k]);
                if (vmax_abs(p) > s) s = vmax_abs(p);
                if (face->vt[0] != -1 && (!index_ok(face->vt[k], mesh->n_uvs) || !mesh->uvs))
                    return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                     "mesh %lu, face %lu: uv index of corner %d is %ld, "
                                     "not in 0 .. %ld",
                                     (unsigned long)i, (unsigned long)f, k, (long)face->vt[k],
                                     (long)mesh->n_uvs - 1);
                if (face->vn[0] != -1 && (!index_ok(face->vn[k], mesh->n_normals) || !mesh->normals))
                    return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0,
                                     "mesh %lu, face %lu: normal index of corner %d is %ld, "
                                     "not in 0 .. %ld",
                                     (unsigned long)i, (unsigned long)f, k, (long)face->vn[k],
                                     (long)mesh->n_normals - 1);
            }
        }
    }
    *size = s;
    return UVT_OK;
}

static double now_seconds(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

uvt_status uvt_renderer_new(const uvt_scene *scene, uvt_renderer **out)
{
    return uvt_renderer_new_diag(scene, out, NULL);
}

uvt_status uvt_renderer_new_diag(const uvt_scene *scene, uvt_renderer **out, uvt_diag *diag)
{
    uvt_renderer *r;
    uvt_status st;
    size_t m, total;
    uvt_real size = 0;
    double t0;

    if (out) *out = NULL;
    if (!scene || !out) return uvt__fail(diag, UVT_ERR_ARG, RN_FN, 0, 0, "no scene or no out given");
    st = check_scene(scene, &size, diag);
    if (st) return st;

    /* Global numbers: spheres, then the faces of each mesh. */
    total = scene->n_spheres;
    for (m = 0; m < scene->n_meshes; m++) {
        if (scene->meshes[m].n_faces > (size_t)UINT32_MAX - 1 - total)
            return uvt__fail(diag, UVT_ERR_LIMIT, RN_FN, 0, 0,
                             "more than 2^32 - 2 spheres and faces together");
        total += scene->meshes[m].n_faces;
    }

    r = (uvt_renderer *)calloc(1, sizeof *r);
    if (!r) return UVT_ERR_NOMEM;
    r->scene = scene;
    r->size = size;
    r->default_material = uvt_material_default();
    if (scene->n_meshes) {
        r->first_global = (size_t *)malloc(scene->n_meshes * sizeof *r->first_global);
        if (!r->first_global) {
            free(r);
            return UVT_ERR_NOMEM;
        }
        total = scene->n_spheres;
        for (m = 0; m < scene->n_meshes; m++) {
            r->first_global[m] = total;
            total += scene->meshes[m].n_faces;
        }
    }
    t0 = now_seconds();
    st = uvt__bvh_build(&r->bvh, scene, r->first_global);
    r->stats.build_seconds = now_seconds() - t0;
    if (!st) st = uvt__texfilter_init(&r->tex, scene);
    if (!st) st = uvt__texfilter_update(&r->tex, scene);
    if (st) {
        uvt_renderer_free(r);
        return st;
    }
    r->stats.primitives = r->bvh.n_prims;
    r->stats.spheres = scene->n_spheres;
    r->stats.nodes = r->bvh.n_nodes;
    r->stats.leaves = r->bvh.n_leaves;
    r->stats.max_depth = r->bvh.max_depth;
    r->stats.bytes = r->bvh.bytes;
    *out = r;
    return UVT_OK;
}

void uvt_renderer_free(uvt_renderer *r)
{
    if (!r) return;
    uvt__texfilter_free(&r->tex);
    uvt__bvh_free(&r->bvh);
    free(r->first_global);
    free(r);
}

uvt_status uvt_renderer_update_textures(uvt_renderer *r)
{
    if (!r) return UVT_ERR_ARG;
    return uvt__texfilter_update(&r->tex, r->scene);
}

void uvt_renderer_stats(const uvt_renderer *r, uvt_bvh_stats *stats)
{
    if (!stats) return;
    if (!r) {
        memset(stats, 0, sizeof *stats);
        return;
    }
    *stats = r->stats;
}

/* ---- shading ------------------------------------------------------------ */

static uvt_real wrap01(uvt_real x)
{
    if (x >= 0 && x <= 1) return x;
    return x - uvt_floor(x);
}

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define uvt_pow powf
#else
#define uvt_pow pow
#endif

static const uvt_material *material_of(const uvt_renderer *r, const uvt_intersection *sh)
{
    return sh->material >= 0 ? &r->scene->materials[sh->material] : &r->default_material;
}

/* Lambert + Blinn-Phong + ambient at a hit (formula in render.h). tr is
 * NULL while rendering; `uvtrace explain` passes a record that the lines
 * marked "trace" fill (render_internal.h), and nothing else changes. */
static uvt_vec3 shade(const uvt_renderer *r, const uvt_ray_differential *rd, const uvt_intersection *sh,
                      uvt_explain *tr)
{
    const uvt_scene *scene = r->scene;
    const uvt_material *mat = material_of(r, sh);
    uvt_ray ray = rd->ray;
    uvt_vec3 albedo = mat->color, col, ng = sh->hit.normal, n = sh->shading_normal, view, p, o;
    uvt_real eps;
    size_t i;

    if (mat->texture >= 0) {
        float lod;
        uvt_color tc = uvt__texfilter_sample(&r->tex, scene, mat, sh, rd, &lod);
        albedo = uvt_v3_mul(albedo, uvt_v3(tc.r, tc.g, tc.b));
        if (tr) { /* trace */
            tr->tex_color = tc;
            tr->lod = lod;
        }
    }
    col = uvt_v3_mul(scene->ambient, albedo);

    /* Two-sided: seen from behind the geometric normal, flip both. */
    if (uvt_v3_dot(ng, ray.dir) > 0) {
        ng = uvt_v3_neg(ng);
        n = uvt_v3_neg(n);
    }
    view = uvt_v3_normalize(uvt_v3_neg(ray.dir));
    p = sh->hit.point;
    /* The shadow ray starts off the surface, on the viewer's side, by a
     * margin above the rounding error of the hit point: a few hundred ulps
     * of the largest magnitude involved (the point, the ray origin, the
     * scene). */
    eps = 128 * UVT_REAL_EPSILON * (vmax_abs(p) + vmax_abs(ray.origin) + r->size);
    o = uvt_v3_add(p, uvt_v3_scale(ng, eps));
    if (tr) { /* trace */
        tr->albedo = albedo;
        tr->ambient = col;
        tr->flipped = uvt_v3_dot(sh->hit.normal, ray.dir) > 0;
        tr->ng = ng;
        tr->n = n;
        tr->view = view;
        tr->shadow_eps = eps;
    }

    for (i = 0; i < scene->n_lights; i++) {
        const uvt_light *L = &scene->lights[i];
        uvt_vec3 l, radiance = L->color;
        uvt_real ndl, falloff = 1, d = 1;
        uvt_ray shadow;
        uvt_explain_light *lt = tr && tr->lights ? &tr->lights[i] : NULL; /* trace */
        if (lt) lt->kind = L->kind;                                         /* trace */
        if (L->kind == UVT_LIGHT_POINT) {
            uvt_vec3 to = uvt_v3_sub(L->position, p);
            d = uvt_v3_length(to);
            if (!(d > 0)) {
                if (lt) lt->outcome = UVT_EXPLAIN_AT_POINT; /* trace */
                continue;
            }
            l = uvt_v3_scale(to, 1 / d);
            falloff = 1 / (d * d);
        } else {
            l = uvt_v3_normalize(uvt_v3_neg(L->direction));
        }
        ndl = uvt_v3_dot(n, l);
        if (lt) { /* trace */
            lt->l = l;
            lt->distance = d;
            lt->falloff = falloff;
            lt->ng_dot_l = uvt_v3_dot(ng, l);
            lt->n_dot_l = ndl;
            lt->outcome = !(lt->ng_dot_l > 0) ? UVT_EXPLAIN_BEHIND
                        : !(ndl > 0)          ? UVT_EXPLAIN_AWAY
                                              : UVT_EXPLAIN_SHADOWED;
        }
        /* The light must be on the viewer's side of the real surface, and
         * in front of the shading normal. */
        if (!(uvt_v3_dot(ng, l) > 0)) continue;
        if (!(ndl > 0)) continue;
        if (L->kind == UVT_LIGHT_POINT) {
            shadow = uvt_ray_make(o, uvt_v3_sub(L->position, o));
            if (uvt_renderer_occluded(r, shadow, 0, 1)) continue;
        } else {
            shadow = uvt_ray_make(o, l);
            if (uvt_renderer_occluded(r, shadow, 0, UVT_REAL_MAX)) continue;
        }
        radiance = uvt_v3_scale(radiance, falloff);
        col = uvt_v3_add(col, uvt_v3_mul(radiance, uvt_v3_scale(albedo, ndl)));
        if (lt) { /* trace */
            lt->outcome = UVT_EXPLAIN_LIT;
            lt->radiance = radiance;
            lt->diffuse = uvt_v3_mul(radiance, uvt_v3_scale(albedo, ndl));
        }
        if (mat->specular > 0) {
            uvt_vec3 hv = uvt_v3_normalize(uvt_v3_add(l, view));
            uvt_real ndh = uvt_v3_dot(n, hv);
            if (lt) lt->n_dot_h = ndh; /* trace */
            if (ndh > 0) {
                uvt_vec3 spec = uvt_v3_scale(radiance, mat->specular * uvt_pow(ndh, mat->shininess));
                col = uvt_v3_add(col, spec);
                if (lt) lt->specular = spec; /* trace */
            }
        }
    }
    return col;
}

/* An overflow saturates: +-inf (ambient 1e30 times a colour of 1e308) is
 * +-UVT_REAL_MAX, which the pixel store then turns into +-FLT_MAX; only
 * NaN, which has no magnitude, becomes 0. */
static uvt_real saturate(uvt_real v)
{
    if (v > UVT_REAL_MAX) return UVT_REAL_MAX;
    if (v < -UVT_REAL_MAX) return -UVT_REAL_MAX;
    return v == v ? v : 0;
}

static uvt_vec3 finite_or_zero(uvt_vec3 c)
{
    c.x = saturate(c.x);
    c.y = saturate(c.y);
    c.z = saturate(c.z);
    return c;
}

/* ---- what lib/explain.c shares (render_internal.h) ------------------------ */

const uvt_scene *uvt__renderer_scene(const uvt_renderer *r) { return r->scene; }

const uvt_material *uvt__renderer_material(const uvt_renderer *r, int material)
{
    return material >= 0 ? &r->scene->materials[material] : &r->default_material;
}

uvt_vec3 uvt__shade_explain(const uvt_renderer *r, const uvt_ray_differential *rd,
                            const uvt_intersection *sh, uvt_explain *tr)
{
    return finite_or_zero(shade(r, rd, sh, tr));
}

/* The value of one sample, and whether its ray hit (*hit, for coverage). */
static uvt_vec3 sample_value(const uvt_renderer *r, const uvt_ray_differential *rd, uvt_aov aov, bool *hit)
{
    uvt_intersection sh;
    uvt_vec3 c = uvt_v3(0, 0, 0);
    uvt_ray ray;
    *hit = false;
    if (!r || !rd) return c;
    ray = rd->ray;
    if (!uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &sh))
        return aov == UVT_AOV_COLOR ? finite_or_zero(r->scene->background) : c;
    *hit = true;
    switch (aov) {
    case UVT_AOV_COLOR: c = shade(r, rd, &sh, NULL); break;
    case UVT_AOV_UV: c = uvt_v3(wrap01(sh.uv.x), wrap01(sh.uv.y), 0); break;
    case UVT_AOV_NORMAL:
        c = uvt_v3(UVT_R(0.5) + UVT_R(0.5) * sh.shading_normal.x,
                   UVT_R(0.5) + UVT_R(0.5) * sh.shading_normal.y,
                   UVT_R(0.5) + UVT_R(0.5) * sh.shading_normal.z);
        break;
    case UVT_AOV_DEPTH: {
        uvt_real d = sh.hit.t * uvt_v3_length(ray.dir);
        c = uvt_v3(d, d, d);
        break;
    }
    case UVT_AOV_BARYCENTRIC:
        if (sh.kind == UVT_KIND_TRIANGLE) c = sh.hit.coords;
        else if (sh.kind == UVT_KIND_QUAD) c = uvt_v3(sh.hit.coords.x, sh.hit.coords.y, 0);
        break;
    case UVT_AOV_LOD: {
        const uvt_material *mat = material_of(r, &sh);
        float lod = 0;
        if (mat->texture >= 0) (void)uvt__texfilter_sample(&r->tex, r->scene, mat, &sh, rd, &lod);
        c = uvt_v3(lod, lod, lod);
        break;
    }
    }
    return finite_or_zero(c);
}

uvt_vec3 uvt_renderer_shade_ray_differential(const uvt_renderer *r, const uvt_ray_differential *rd,
                                     uvt_aov aov)
{
    bool hit;
    return sample_value(r, rd, aov, &hit);
}

uvt_vec3 uvt_renderer_shade_ray(const uvt_renderer *r, uvt_ray ray, uvt_aov aov)
{
    uvt_ray_differential rd;
    memset(&rd, 0, sizeof rd);
    rd.ray = ray;
    return uvt_renderer_shade_ray_differential(r, &rd, aov);
}

/* ---- sampling ----------------------------------------------------------- */

/* splitmix64's finalizer (Steele, Lea, Flood, "Fast splittable pseudorandom
 * number generators", OOPSLA 2014). */
static uint64_t mix64(uint64_t z)
{
    z += UINT64_C(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

/* The strata of spp samples: gx = ceil(sqrt spp) columns, gy rows. */
static void strata(int spp, int *gx_out, int *gy_out)
{
    int gx;
    if (spp <= 1) {
        *gx_out = *gy_out = 1;
        return;
    }
    gx = (int)sqrt((double)spp);
    while (gx * gx < spp) gx++;
    while (gx > 1 && (gx - 1) * (gx - 1) >= spp) gx--;
    *gx_out = gx;
    *gy_out = (spp + gx - 1) / gx;
}

/* Sample k of pixel (x, y) in continuous pixel coordinates. */
static void sample_position(int x, int y, int k, int spp, uvt_real *px, uvt_real *py)
{
    int gx, gy;
    uint64_t h;
    uvt_real jx, jy;
    if (spp <= 1) {
        *px = (uvt_real)x + UVT_R(0.5);
        *py = (uvt_real)y + UVT_R(0.5);
        return;
    }
    strata(spp, &gx, &gy);
    h = mix64(mix64(mix64((uint64_t)(uint32_t)x) ^ (uint64_t)(uint32_t)y) ^ (uint64_t)(uint32_t)k);
    /* 24-bit fractions: exact in float, so always < 1. */
    jx = (uvt_real)(h >> 40) * (UVT_R(1) / 16777216);
    jy = (uvt_real)((h >> 16) & 0xFFFFFFu) * (UVT_R(1) / 16777216);
    *px = (uvt_real)x + ((uvt_real)(k % gx) + jx) / (uvt_real)gx;
    *py = (uvt_real)y + ((uvt_real)(k / gx) + jy) / (uvt_real)gy;
}

/* The ray differential of sample k of pixel (x, y): the camera's, with each
 * sample's filter covering its stratum, 1/gx by 1/gy pixels. What every
 * sample of uvt_render traces, and what `uvtrace explain` follows. */
uvt_ray_differential uvt__sample_ray(const uvt__camera_frame *cam, int x, int y, int k, int spp)
{
    uvt_ray_differential rd;
    uvt_real px, py;
    int gx, gy;
    strata(spp, &gx, &gy);
    sample_position(x, y, k, spp, &px, &py);
    rd = uvt__camera_frame_differential(cam, px, py);
    if (gx > 1) {
        rd.ddir_dx = uvt_v3_scale(rd.ddir_dx, 1 / (uvt_real)gx);
        rd.dorigin_dx = uvt_v3_scale(rd.dorigin_dx, 1 / (uvt_real)gx);
    }
    if (gy > 1) {
        rd.ddir_dy = uvt_v3_scale(rd.ddir_dy, 1 / (uvt_real)gy);
        rd.dorigin_dy = uvt_v3_scale(rd.dorigin_dy, 1 / (uvt_real)gy);
    }
    return rd;
}

void uvt__sample_position(int x, int y, int k, int spp, uvt_real *px, uvt_real *py)
{
    sample_position(x, y, k, spp, px, py);
}

/* A pixel is stored as float: a finite mean beyond the float range (a
 * depth of 1e90, a background of 1e300 in a double build, or a sum of
 * samples that overflowed) saturates to +-FLT_MAX instead of becoming
 * infinite, as the PFM writer does; NaN cannot arise (every sample is
 * finite) but would be written as 0. */
static float to_pixel_float(double v)
{
    if (v > FLT_MAX) return FLT_MAX;
    if (v < -FLT_MAX) return -FLT_MAX;
    if (!(v == v)) return 0.0f;
    return (float)v;
}

/* The pixel's AOV into px[0..2] and, when coverage, the fraction of its
 * samples that hit into px[3]. */
static void pixel_value(const uvt_renderer *r, const uvt__camera_frame *cam, int spp, uvt_aov aov, int x,
                        int y, float *px, bool coverage)
{
    double sum[3] = {0, 0, 0};
    int k, hits = 0;
    for (k = 0; k < spp; k++) {
        uvt_ray_differential rd = uvt__sample_ray(cam, x, y, k, spp);
        bool hit;
        uvt_vec3 c = sample_value(r, &rd, aov, &hit);
        sum[0] += c.x;
        sum[1] += c.y;
        sum[2] += c.z;
        hits += hit;
    }
    px[0] = to_pixel_float(sum[0] / spp);
    px[1] = to_pixel_float(sum[1] / spp);
    px[2] = to_pixel_float(sum[2] / spp);
    if (coverage) px[3] = (float)((double)hits / spp);
}

uvt_vec3 uvt_render_pixel(const uvt_renderer *r, const uvt_camera *camera,
                          const uvt_render_options *opt, int x, int y)
{
    uvt_render_options def;
    uvt__camera_frame frame;
    float rgb[3];
    if (!r || !camera) return uvt_v3(0, 0, 0);
    if (!opt) {
        uvt_render_options_init(&def);
        opt = &def;
    }
    uvt__camera_frame_of(camera, &frame);
    pixel_value(r, &frame, opt->spp < 1 ? 1 : opt->spp > UVT_RENDER_MAX_SPP ? UVT_RENDER_MAX_SPP : opt->spp,
                opt->aov, x, y, rgb, false);
    return uvt_v3(rgb[0], rgb[1], rgb[2]);
}

/* ---- the render loop ---------------------------------------------------- */

typedef struct render_job {
    const uvt_renderer *r;
    uvt__camera_frame cam; /* made once for the whole render */
    const uvt_render_options *opt;
    uvt_image *out;
    int x0, y0; /* the window's top-left pixel in the full image */
    int tiles_x, total, next, done;
    bool cancelled;
    pthread_mutex_t lock;
} render_job;

static void render_tile(render_job *job, int tile)
{
    int tx = tile % job->tiles_x, ty = tile / job->tiles_x;
    int x0 = tx * UVT_RENDER_TILE, y0 = ty * UVT_RENDER_TILE, x, y;
    int x1 = x0 + UVT_RENDER_TILE, y1 = y0 + UVT_RENDER_TILE;
    if (x1 > job->out->width) x1 = job->out->width;
    if (y1 > job->out->height) y1 = job->out->height;
    for (y = y0; y < y1; y++)
        for (x = x0; x < x1; x++)
            pixel_value(job->r, &job->cam, job->opt->spp, job->opt->aov, job->x0 + x, job->y0 + y,
                        uvt_image_texel(job->out, x, y), job->out->channels == 4);
}

static void *render_worker(void *arg)
{
    render_job *job = (render_job *)arg;
    for (;;) {
        int tile;
        pthread_mutex_lock(&job->lock);
        /* Under job->lock, like progress: one call at a time. */
        if (!job->cancelled && job->opt->cancelled && job->opt->cancelled(job->opt->cancel_user))
            job->cancelled = true;
        if (job->cancelled || job->next >= job->total) {
            pthread_mutex_unlock(&job->lock);
            break;
        }
        tile = job->next++;
        pthread_mutex_unlock(&job->lock);

        render_tile(job, tile);

        pthread_mutex_lock(&job->lock);
        job->done++;
        if (job->opt->progress) job->opt->progress(job->opt->progress_user, job->done, job->total);
        pthread_mutex_unlock(&job->lock);
    }
    return NULL;
}

#define MAX_THREADS 256

uvt_status uvt_render(const uvt_renderer *r, const uvt_camera *camera,
                      const uvt_render_options *opt, uvt_image *out)
{
    uvt_render_options def;
    render_job job;
    pthread_t threads[MAX_THREADS];
    int n_threads, started = 0, i, tiles_y, x0 = 0, y0 = 0, x1, y1;
    uvt_status st;

    if (out) memset(out, 0, sizeof *out);
    if (!r || !camera || !out) return UVT_ERR_ARG;
    if (!opt) {
        uvt_render_options_init(&def);
        opt = &def;
    }
    if (camera->width < 1 || camera->height < 1) return UVT_ERR_ARG;
    if (opt->spp < 1 || opt->spp > UVT_RENDER_MAX_SPP || opt->threads < 0) return UVT_ERR_ARG;
    if ((int)opt->aov < 0 || (int)opt->aov > (int)UVT_AOV_LOD) return UVT_ERR_ARG;
    if (uvt__texfilter_missing(&r->tex, r->scene)) return UVT_ERR_ARG;
    if (camera->width > UVT_IMAGE_MAX_DIM || camera->height > UVT_IMAGE_MAX_DIM) return UVT_ERR_LIMIT;
    x1 = camera->width;
    y1 = camera->height;
    if (opt->region[0] || opt->region[1] || opt->region[2] || opt->region[3]) {
        x0 = opt->region[0];
        y0 = opt->region[1];
        x1 = opt->region[2];
        y1 = opt->region[3];
        if (x0 < 0 || y0 < 0 || x1 <= x0 || y1 <= y0 || x1 > camera->width || y1 > camera->height)
            return UVT_ERR_ARG;
    }
    st = uvt_image_new(out, x1 - x0, y1 - y0, opt->coverage ? 4 : 3);
    if (st) return st;

    job.r = r;
    uvt__camera_frame_of(camera, &job.cam);
    job.opt = opt;
    job.out = out;
    job.x0 = x0;
    job.y0 = y0;
    job.tiles_x = (out->width + UVT_RENDER_TILE - 1) / UVT_RENDER_TILE;
    tiles_y = (out->height + UVT_RENDER_TILE - 1) / UVT_RENDER_TILE;
    job.total = job.tiles_x * tiles_y;
    job.next = 0;
    job.done = 0;
    job.cancelled = false;
    if (pthread_mutex_init(&job.lock, NULL) != 0) {
        uvt_image_free(out);
        return UVT_ERR_NOMEM;
    }

    n_threads = opt->threads;
    if (n_threads == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        n_threads = n > 0 ? (n > MAX_THREADS ? MAX_THREADS : (int)n) : 1;
    }
    if (n_threads > MAX_THREADS) n_threads = MAX_THREADS;
    if (n_threads > job.total) n_threads = job.total;
    /* The calling thread is worker 0; the others are started here. If a
     * thread cannot be started, the ones that run do all the tiles. */
    for (i = 1; i < n_threads; i++) {
        if (pthread_create(&threads[started], NULL, render_worker, &job) != 0) break;
        started++;
    }
    render_worker(&job);
    for (i = 0; i < started; i++) pthread_join(threads[i], NULL);
    pthread_mutex_destroy(&job.lock);

    if (job.cancelled) {
        uvt_image_free(out);
        return UVT_ERR_CANCELLED;
    }
    return UVT_OK;
}
