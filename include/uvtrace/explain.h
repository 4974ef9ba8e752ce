/* uvtrace/explain.h - one sample of one pixel followed through the whole
 * inverse map, with every number of every step, as the renderer computed it:
 *
 *   pixel -> ray -> hit -> (u, v) -> texel -> colour
 *
 * This is what `uvtrace explain SCENE --pixel X Y` prints. It is for
 * teaching (follow a pixel through chapter 15 one number at a time) and for
 * checking another tracer against this one.
 *
 * WHOSE NUMBERS. The ray is uvt_camera_ray's, the hit is
 * uvt_renderer_intersect's record, the shading terms (albedo, the ambient
 * term, each light's l, 1/d^2, n.l, shadow test, diffuse and specular
 * terms, the final colour) are recorded by the renderer's own shading
 * function while it runs, and aov[] holds uvt_renderer_shade_ray's value of this
 * sample for every AOV. So for spp = 1, aov[UVT_AOV_UV] and
 * aov[UVT_AOV_BARYCENTRIC] are exactly the floats uvt_render (and so
 * `uvtrace render --aov uv`) writes for the pixel, and pixel is exactly its
 * colour (tests/test_explain.c checks this for every pixel of every example
 * scene at a reduced size). Some terms are derived here from those records,
 * by the formulas of the modules' headers, for display only, and say so:
 *   - the camera terms (w, r, s, h, the image-plane offsets): camera.h;
 *   - theta and phi of a sphere hit from the hit point: sphere.h;
 *   - the texel coordinates and indices of the lookup: image.h. For the
 *     nearest and bilinear filters the texels found are blended again here
 *     and compared, bit for bit, with the colour the renderer sampled
 *     (recorded while it shaded): lookup_matches is true when they agree.
 *     For the filtered modes (trilinear, EWA: mip.h, footprint.h) only the
 *     filter, the MIP level the renderer used (lod) and its colour are
 *     reported; n_texels is 0 and lookup_matches false.
 */
#ifndef UVTRACE_EXPLAIN_H
#define UVTRACE_EXPLAIN_H

#include "render.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* What happened to one light (render.h, uvt_renderer_shade_ray, has the rules). */
typedef enum uvt_explain_light_outcome {
    UVT_EXPLAIN_LIT,       /* it adds diffuse (and specular) light */
    UVT_EXPLAIN_AT_POINT,  /* a point light exactly at the hit point (d = 0): skipped */
    UVT_EXPLAIN_BEHIND,    /* on the far side of the geometric normal: ng . l <= 0 */
    UVT_EXPLAIN_AWAY,      /* behind the shading normal: n . l <= 0 */
    UVT_EXPLAIN_SHADOWED   /* the shadow ray hit something */
} uvt_explain_light_outcome;

typedef struct uvt_explain_light {
    uvt_light_kind kind;
    uvt_explain_light_outcome outcome;
    uvt_vec3 l;            /* unit direction from the hit to the light */
    uvt_real distance;     /* d; 1 for a directional light */
    uvt_real falloff;      /* 1 / d^2; 1 for a directional light */
    uvt_real ng_dot_l;     /* (flipped) geometric normal . l */
    uvt_real n_dot_l;      /* (flipped) shading normal . l */
    uvt_vec3 radiance;     /* light colour x falloff (when lit) */
    uvt_vec3 diffuse;      /* radiance x albedo x n.l (when lit) */
    uvt_real n_dot_h;      /* n . normalize(l + view); 0 when not computed */
    uvt_vec3 specular;     /* radiance x specular x (n.h)^shininess; 0 if none */
} uvt_explain_light;

/* Indices of uvt_explain.aov[]: the uvt_aov values. */
#define UVT_EXPLAIN_N_AOVS ((int)UVT_AOV_LOD + 1)

typedef struct uvt_explain {
    /* The sample. */
    int x, y;              /* the pixel */
    int sample, spp;       /* sample k of spp (render.h: strata and jitter) */
    uvt_real px, py;       /* its continuous image position; (x + 0.5, y + 0.5) for spp 1 */
    int width, height;     /* the camera's image size */

    /* The camera (camera.h): dir = normalize(w + sx r + sy s) with
     * sx = (2 px / width - 1) half_w, sy = (1 - 2 py / height) half_h,
     * half_h = tan(vfov / 2), half_w = half_h width / height. Derived. */
    uvt_vec3 cam_w, cam_r, cam_s;
    uvt_real half_h, half_w, sx, sy;
    uvt_ray ray;           /* uvt_camera_ray(camera, px, py): the renderer's */
    uvt_ray_differential rd; /* the ray and the differentials uvt_render traces */

    /* The hit. When hit is false, nothing below is set except background,
     * color, aov[], pixel and rgb8. */
    bool hit;
    uvt_intersection sh;      /* the renderer's record: t, point, normals, coords, uv */
    int n_corners;         /* 3 (triangle), 4 (quad), 0 (sphere) */
    int vertex[4];         /* position indices of the face's corners (OBJ v - 1) */
    uvt_vec3 corner[4];    /* their positions */
    bool has_corner_uv;    /* the face has vt: corner_uv holds them */
    int uv_index[4];       /* their uv indices (OBJ vt - 1), -1 without */
    uvt_vec2 corner_uv[4];
    uvt_sphere sphere;     /* kind sphere: the sphere */
    uvt_real theta, phi;   /* kind sphere: the angles of the hit point (derived) */

    /* The material and the texture lookup (image.h). */
    int material;          /* index, or -1 for the default material */
    uvt_vec3 material_color;
    uvt_real specular, shininess;
    int texture;           /* index, or -1: no texture */
    uvt_sampler sampler;
    int tex_width, tex_height;
    uvt_vec2 uv_reduced;   /* (u, v) after removing whole wrap periods */
    uvt_real tex_x, tex_y; /* x = u W, y = v H (rows from the bottom) of the reduced (u, v) */
    int n_texels;          /* 1 (nearest), 4 (bilinear), 0 (a filtered mode) */
    int texel_raw[4][2];   /* unwrapped column, stored row (H - 1 - row from the bottom) */
    int texel[4][2];       /* after the wrap: the texel read */
    uvt_color texel_value[4];
    float weight[4];       /* bilinear: (1-fx)(1-fy), fx(1-fy), (1-fx)fy, fx fy */
    float fx, fy;          /* bilinear fractions (after snapping to texel centres) */
    uvt_color tex_color;   /* the sampled colour the renderer used (recorded) */
    float lod;             /* the MIP level it used (0 without a pyramid; recorded) */
    bool lookup_matches;   /* the texels above blend to exactly tex_color */

    /* The shading (render.h, uvt_renderer_shade_ray), recorded by the renderer. */
    uvt_vec3 albedo;       /* material colour x texture colour */
    uvt_vec3 ambient;      /* scene ambient x albedo */
    bool flipped;          /* seen from behind: both normals flipped */
    uvt_vec3 ng, n;        /* the geometric and shading normals, after the flip */
    uvt_vec3 view;         /* unit, towards the eye */
    uvt_real shadow_eps;   /* the shadow ray's offset along ng */
    size_t n_lights;
    uvt_explain_light *lights; /* n_lights of them (owned: uvt_explain_free) */

    uvt_vec3 background;   /* scene->background */
    uvt_vec3 color;        /* the sample's colour (uvt_renderer_shade_ray, UVT_AOV_COLOR) */
    uvt_vec3 aov[UVT_EXPLAIN_N_AOVS]; /* the sample's value of every AOV */
    uvt_vec3 pixel;        /* the pixel's colour as uvt_render writes it (mean of spp) */
    unsigned char rgb8[3]; /* pixel as an 8-bit sRGB file stores it (uvt_quantize8) */
} uvt_explain;

/* Follows sample `sample` of pixel (x, y) of camera's image through the
 * renderer r, with the sampling of opt->spp (opt NULL: spp 1, the pixel
 * centre), and fills *out (free with uvt_explain_free). Returns
 *   UVT_OK        *out is filled (a miss too: out->hit is false);
 *   UVT_ERR_ARG   r, camera or out NULL; (x, y) outside the image; spp not in
 *                 1 .. UVT_RENDER_MAX_SPP; sample not in 0 .. spp - 1;
 *   UVT_ERR_NOMEM the light records could not be allocated.
 * On failure *out is zeroed (lights NULL). Thread-safe (reads only). */
uvt_status uvt_render_explain(const uvt_renderer *r, const uvt_camera *camera,
                              const uvt_render_options *opt, int x, int y, int sample,
                              uvt_explain *out);

/* Frees out->lights and zeroes *out; NULL is a no-op. */
void uvt_explain_free(uvt_explain *out);

/* "lit", "at the light", "behind the surface", "behind the shading normal",
 * "in shadow"; "unknown" otherwise. Static storage. */
const char *uvt_explain_outcome_name(uvt_explain_light_outcome outcome);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
