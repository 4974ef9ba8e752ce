/* test_explain.c - uvt_render_explain reports the renderer's numbers, and
 * uvt_render_options.region renders exactly a window of the full image.
 *
 * For every pixel of every example scene (at a fifth of its size, so a few
 * tens of thousands of pixels each), the (u, v), barycentrics and colour
 * that explain reports for spp 1 must be bit for bit the floats uvt_render
 * writes for the uv, barycentric and colour AOVs, and the texture lookup it
 * spells out (texel indices, bilinear weights) must blend to the colour the
 * renderer used. Its own derived numbers are checked against the chapter's
 * formulas: the triangle's s u0 + t u1 + w u2 and the quad's bilinear blend
 * of the recorded corner uvs give the renderer's (u, v), and the sphere's
 * (theta + pi) / 2 pi and phi / pi give it to a few ulps. With 4 samples a
 * pixel, the mean of the four samples' colours is the pixel uvt_render
 * writes. Region renders are compared with crops of the full render. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"

static const char *const scenes[] = {
    "examples/scenes/demo.scene",      "examples/scenes/filters.scene",
    "examples/scenes/quads.scene",     "examples/scenes/sphere_map.scene",
    "examples/scenes/triangle_uv.scene", "examples/scenes/wrap_modes.scene",
    "examples/scenes/horizon.scene",   "tests/cli/golden/golden.scene"};

static bool same_float(float a, double b) { return memcmp(&a, &(float){(float)b}, sizeof a) == 0; }

static bool same_px(const float *img, uvt_vec3 v)
{
    return same_float(img[0], v.x) && same_float(img[1], v.y) && same_float(img[2], v.z);
}

static uvt_status render_aov(const uvt_renderer *r, const uvt_camera *cam, uvt_aov aov, int spp,
                             uvt_image *out)
{
    uvt_render_options opt;
    uvt_render_options_init(&opt);
    opt.aov = aov;
    opt.spp = spp;
    opt.threads = 2;
    return uvt_render(r, cam, &opt, out);
}

typedef struct counts {
    long pixels, hits, misses, textured, bilinear, nearest, filtered, spheres, triangles, quads, lit,
        shadowed, skipped;
} counts;

static void check_scene(const char *path, counts *c)
{
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_camera cam;
    uvt_image img[3];
    uvt_diag diag;
    uvt_status st;
    int x, y, k, bad_uv = 0, bad_bary = 0, bad_color = 0, bad_lookup = 0, bad_corner = 0,
                 bad_sphere = 0, bad_sample = 0;
    const uvt_aov aovs[3] = {UVT_AOV_UV, UVT_AOV_BARYCENTRIC, UVT_AOV_COLOR};

    memset(&diag, 0, sizeof diag);
    st = uvt_scene_load(path, &scene, &diag);
    if (st != UVT_OK) {
        /* Only a build without OpenImageIO may skip a scene (its PNG
         * textures); any other failure to load is a failure. */
        char msg[1024];
        if (st == UVT_ERR_UNSUPPORTED) {
            printf("SKIP %s: %s\n", path, uvt_diag_format(&diag, msg, sizeof msg));
            c->skipped++;
        } else {
            printf("    %s: %s\n", path, uvt_diag_format(&diag, msg, sizeof msg));
            CHECK(st == UVT_OK);
        }
        return;
    }
    CHECK_INT(uvt_renderer_new(&scene, &r), UVT_OK);
    cam = scene.camera;
    cam.width = cam.width / 5 > 0 ? cam.width / 5 : 1;
    cam.height = cam.height / 5 > 0 ? cam.height / 5 : 1;
    for (k = 0; k < 3; k++) CHECK_INT(render_aov(r, &cam, aovs[k], 1, &img[k]), UVT_OK);

    for (y = 0; y < cam.height; y++)
        for (x = 0; x < cam.width; x++) {
            uvt_explain e;
            if (uvt_render_explain(r, &cam, NULL, x, y, 0, &e) != UVT_OK) {
                CHECK(!"uvt_render_explain failed");
                continue;
            }
            c->pixels++;
            bad_uv += !same_px(uvt_image_texel(&img[0], x, y), e.aov[UVT_AOV_UV]);
            bad_bary += !same_px(uvt_image_texel(&img[1], x, y), e.aov[UVT_AOV_BARYCENTRIC]);
            bad_color += !same_px(uvt_image_texel(&img[2], x, y), e.pixel) ||
                         !same_px(uvt_image_texel(&img[2], x, y), e.color);
            if (!e.hit) {
                c->misses++;
                bad_color += !same_px(uvt_image_texel(&img[2], x, y), e.background);
                uvt_explain_free(&e);
                continue;
            }
            c->hits++;
            /* The barycentric AOV is the hit's own coordinates. */
            if (e.sh.kind == UVT_KIND_TRIANGLE) {
                c->triangles++;
                bad_bary += !same_px(uvt_image_texel(&img[1], x, y), e.sh.hit.coords);
                if (e.has_corner_uv) {
                    uvt_vec2 uv = uvt_triangle_interpolate_v2(e.sh.hit.coords, e.corner_uv[0], e.corner_uv[1],
                                                   e.corner_uv[2]);
                    bad_corner += uv.x != e.sh.uv.x || uv.y != e.sh.uv.y;
                }
            } else if (e.sh.kind == UVT_KIND_QUAD) {
                c->quads++;
                if (e.has_corner_uv) {
                    uvt_vec2 uv = uvt_quad_interpolate_v2(uvt_v2(e.sh.hit.coords.x, e.sh.hit.coords.y),
                                                   e.corner_uv);
                    bad_corner += uv.x != e.sh.uv.x || uv.y != e.sh.uv.y;
                }
            } else {
                /* u = (theta + pi) / 2 pi (folded to 0 on the seam), v = phi / pi. */
                double u = ((double)e.theta + 3.14159265358979323846) / (2 * 3.14159265358979323846);
                double v = (double)e.phi / 3.14159265358979323846;
                double tol = 8 * (double)UVT_REAL_EPSILON;
                c->spheres++;
                if (u >= 1 - tol) u -= 1;
                bad_sphere += fabs(u - (double)e.sh.uv.x) > tol || fabs(v - (double)e.sh.uv.y) > tol;
            }
            if (e.texture >= 0) {
                c->textured++;
                if (e.n_texels == 4) c->bilinear++;
                else if (e.n_texels == 1) c->nearest++;
                else c->filtered++;
                /* Spelled out texel by texel for these two filters only
                 * (explain.h); any other mode must at least say it does
                 * not match rather than show wrong texels. */
                if (e.sampler.filter == UVT_FILTER_NEAREST || e.sampler.filter == UVT_FILTER_BILINEAR)
                    bad_lookup += !e.lookup_matches;
                for (k = 0; k < e.n_texels; k++)
                    bad_lookup += e.texel[k][0] < 0 || e.texel[k][0] >= e.tex_width ||
                                  e.texel[k][1] < 0 || e.texel[k][1] >= e.tex_height;
            }
            for (k = 0; k < (int)e.n_lights; k++) {
                c->lit += e.lights[k].outcome == UVT_EXPLAIN_LIT;
                c->shadowed += e.lights[k].outcome == UVT_EXPLAIN_SHADOWED;
            }
            uvt_explain_free(&e);
        }
    /* Supersampling: every fifth pixel of every seventh row, 4 samples. */
    {
        uvt_image img4;
        uvt_render_options opt;
        CHECK_INT(render_aov(r, &cam, UVT_AOV_COLOR, 4, &img4), UVT_OK);
        uvt_render_options_init(&opt);
        opt.spp = 4;
        for (y = 0; y < cam.height; y += 7)
            for (x = 0; x < cam.width; x += 5) {
                double sum[3] = {0, 0, 0};
                for (k = 0; k < 4; k++) {
                    uvt_explain e;
                    CHECK_INT(uvt_render_explain(r, &cam, &opt, x, y, k, &e), UVT_OK);
                    sum[0] += e.color.x;
                    sum[1] += e.color.y;
                    sum[2] += e.color.z;
                    bad_sample += !same_px(uvt_image_texel(&img4, x, y), e.pixel);
                    uvt_explain_free(&e);
                }
                bad_sample += !same_px(uvt_image_texel(&img4, x, y),
                                       uvt_v3(sum[0] / 4, sum[1] / 4, sum[2] / 4));
            }
        uvt_image_free(&img4);
    }
    if (bad_uv || bad_bary || bad_color || bad_lookup || bad_corner || bad_sphere || bad_sample)
        fprintf(stderr, "%s (%dx%d): mismatches: uv %d, barycentric %d, colour %d, lookup %d, "
                        "corner uv %d, sphere angles %d, samples %d\n",
                path, cam.width, cam.height, bad_uv, bad_bary, bad_color, bad_lookup, bad_corner,
                bad_sphere, bad_sample);
    CHECK_INT(bad_uv, 0);
    CHECK_INT(bad_bary, 0);
    CHECK_INT(bad_color, 0);
    CHECK_INT(bad_lookup, 0);
    CHECK_INT(bad_corner, 0);
    CHECK_INT(bad_sphere, 0);
    CHECK_INT(bad_sample, 0);
    for (k = 0; k < 3; k++) uvt_image_free(&img[k]);
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
}

/* A unit sphere straight ahead, textured with a 2 x 2 image, one light:
 * the numbers of the pixel centre are known in closed form. */
static void test_worked_example(void)
{
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_camera cam;
    uvt_explain e;
    uvt_image tex;
    uvt_material m = uvt_material_default();
    uvt_light L;
    uvt_sphere_object so;
    int tex_index = -1, mat = -1;
    float v[4] = {0.25f, 0.5f, 0.75f, 1.0f};
    int k;

    uvt_scene_init(&s);
    CHECK_INT(uvt_image_new(&tex, 2, 2, 1), UVT_OK);
    for (k = 0; k < 4; k++) tex.data[k] = v[k];
    CHECK_INT(uvt_scene_add_texture(&s, &tex, &tex_index), UVT_OK);
    m.texture = tex_index;
    m.color = uvt_v3(1, 1, 1);
    m.sampler.filter = UVT_FILTER_NEAREST;
    CHECK_INT(uvt_scene_add_material(&s, m, &mat), UVT_OK);
    so.sphere.center = uvt_v3(0, 0, 0);
    so.sphere.radius = 1;
    so.material = mat;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_OK);
    L.kind = UVT_LIGHT_POINT;
    L.position = uvt_v3(0, 0, 3);
    L.direction = uvt_v3(0, 0, 0);
    L.color = uvt_v3(4, 4, 4);
    CHECK_INT(uvt_scene_add_light(&s, L), UVT_OK);
    s.camera.eye = uvt_v3(0, 0, 4);
    s.camera.look_at = uvt_v3(0, 0, 0);
    s.camera.up = uvt_v3(0, 1, 0);
    s.camera.vfov_deg = 40;
    s.camera.width = 5;
    s.camera.height = 5;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    cam = s.camera;

    /* The centre pixel (2, 2): px = py = 2.5, the ray <0 0 -1> hits
     * (0, 0, 1) at t = 3: theta = -pi/2, phi = pi/2, (u, v) = (0.25, 0.5)
     * (v exactly 0.5 in both builds): x = u W = 0.5, y = v H = 1 on the
     * 2 x 2 texture: row 1 from the bottom, its interval [1, 2) closed at
     * the low end as for the columns, so stored row 0, texel (0, 0) = 0.25
     * (the old rule, y = (1 - v) H floored from the top, read row 1 = 0.75).
     * The light at distance 2 gives 4 / 4 x 0.25 x 1 = 0.25. */
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 2, 2, 0, &e), UVT_OK);
    CHECK_NEAR(e.px, 2.5, 0);
    CHECK_NEAR(e.sx, 0, 1e-15);
    CHECK_NEAR(e.ray.dir.z, -1, 4 * UVT_REAL_EPSILON);
    CHECK(e.hit);
    CHECK_INT(e.sh.kind, UVT_KIND_SPHERE);
    CHECK_NEAR(e.sh.hit.t, 3, 8 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.theta, -3.14159265358979323846 / 2, 4 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.phi, 3.14159265358979323846 / 2, 4 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.sh.uv.x, 0.25, 4 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.sh.uv.y, 0.5, 0);
    CHECK_INT(e.n_texels, 1);
    CHECK_INT(e.texel[0][0], 0);
    CHECK_INT(e.texel_raw[0][1], 0);
    CHECK_INT(e.texel[0][1], 0);
    CHECK_NEAR(e.tex_y, 1, 0);
    CHECK_NEAR(e.tex_color.r, 0.25, 0);
    CHECK(e.lookup_matches);
    CHECK_INT((int)e.n_lights, 1);
    CHECK_INT(e.lights[0].outcome, UVT_EXPLAIN_LIT);
    CHECK_NEAR(e.lights[0].distance, 2, 16 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.lights[0].falloff, 0.25, 16 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.lights[0].n_dot_l, 1, 16 * UVT_REAL_EPSILON);
    CHECK_NEAR(e.color.x, 0.25, 64 * UVT_REAL_EPSILON);
    CHECK_INT(e.rgb8[0], uvt_quantize8(0.25f, 0)); /* 1.055 0.25^(1/2.4) - 0.055 = 0.5371 -> 137 */
    CHECK_INT(e.rgb8[0], 137);
    uvt_explain_free(&e);
    CHECK(e.lights == NULL);

    /* A corner pixel misses: the background, and no hit record. */
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 0, 0, 0, &e), UVT_OK);
    CHECK(!e.hit);
    CHECK(e.lights == NULL);
    uvt_explain_free(&e);

    /* Bad arguments. */
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 5, 0, 0, &e), UVT_ERR_ARG);
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 0, -1, 0, &e), UVT_ERR_ARG);
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 0, 0, 1, &e), UVT_ERR_ARG);
    CHECK_INT(uvt_render_explain(NULL, &cam, NULL, 0, 0, 0, &e), UVT_ERR_ARG);
    CHECK_INT(uvt_render_explain(r, NULL, NULL, 0, 0, 0, &e), UVT_ERR_ARG);
    CHECK_INT(uvt_render_explain(r, &cam, NULL, 0, 0, 0, NULL), UVT_ERR_ARG);
    uvt_explain_free(NULL);
    CHECK_STR(uvt_explain_outcome_name(UVT_EXPLAIN_SHADOWED), "in shadow");
    CHECK_STR(uvt_explain_outcome_name((uvt_explain_light_outcome)99), "unknown");
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* Windows of the golden scene against crops of the full render. */
static void test_region(void)
{
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_camera cam;
    uvt_image full, win;
    uvt_render_options opt;
    uint64_t rng = 12345;
    int n, x, y, bad = 0;

    if (uvt_scene_load("tests/cli/golden/golden.scene", &scene, NULL) != UVT_OK) {
        printf("SKIP region: golden scene not found\n");
        return;
    }
    CHECK_INT(uvt_renderer_new(&scene, &r), UVT_OK);
    cam = scene.camera;
    uvt_render_options_init(&opt);
    opt.spp = 3;
    opt.aov = UVT_AOV_COLOR;
    CHECK_INT(uvt_render(r, &cam, &opt, &full), UVT_OK);
    for (n = 0; n < 40; n++) {
        int x0 = (int)(test_splitmix(&rng) % (uint64_t)cam.width);
        int y0 = (int)(test_splitmix(&rng) % (uint64_t)cam.height);
        int x1 = x0 + 1 + (int)(test_splitmix(&rng) % (uint64_t)(cam.width - x0));
        int y1 = y0 + 1 + (int)(test_splitmix(&rng) % (uint64_t)(cam.height - y0));
        opt.region[0] = x0;
        opt.region[1] = y0;
        opt.region[2] = x1;
        opt.region[3] = y1;
        opt.threads = 1 + n % 3;
        if (!CHECK(uvt_render(r, &cam, &opt, &win) == UVT_OK)) continue;
        CHECK_INT(win.width, x1 - x0);
        CHECK_INT(win.height, y1 - y0);
        for (y = 0; y < win.height; y++)
            for (x = 0; x < win.width; x++)
                bad += memcmp(uvt_image_texel(&win, x, y), uvt_image_texel(&full, x0 + x, y0 + y),
                              3 * sizeof(float)) != 0;
        uvt_image_free(&win);
    }
    CHECK_INT(bad, 0);
    /* The whole image as a region is the whole image. */
    opt.region[0] = 0;
    opt.region[1] = 0;
    opt.region[2] = cam.width;
    opt.region[3] = cam.height;
    CHECK_INT(uvt_render(r, &cam, &opt, &win), UVT_OK);
    CHECK(win.data && memcmp(win.data, full.data, (size_t)cam.width * cam.height * 3 * sizeof(float)) == 0);
    uvt_image_free(&win);
    /* Empty or outside: UVT_ERR_ARG and an empty image. */
    {
        const int bad_regions[][4] = {{0, 0, 0, 1}, {5, 0, 5, 4},  {0, 4, 4, 4},  {-1, 0, 4, 4},
                                      {0, 0, 65, 4}, {0, 0, 4, 49}, {10, 10, 5, 20}, {0, -2, 4, 4}};
        int i;
        for (i = 0; i < (int)(sizeof bad_regions / sizeof bad_regions[0]); i++) {
            memcpy(opt.region, bad_regions[i], sizeof opt.region);
            CHECK_INT(uvt_render(r, &cam, &opt, &win), UVT_ERR_ARG);
            CHECK(win.data == NULL && win.width == 0);
        }
    }
    uvt_render_options_init(&opt);
    CHECK(opt.region[0] == 0 && opt.region[1] == 0 && opt.region[2] == 0 && opt.region[3] == 0);
    uvt_image_free(&full);
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
}

int main(void)
{
    counts c;
    size_t i;
    memset(&c, 0, sizeof c);
    test_worked_example();
    test_region();
    for (i = 0; i < sizeof scenes / sizeof scenes[0]; i++) check_scene(scenes[i], &c);
    printf("explained %ld pixels: %ld hits (%ld spheres, %ld triangles, %ld quads), %ld misses; "
           "%ld textured (%ld bilinear, %ld nearest, %ld trilinear or EWA); light records: %ld lit, "
           "%ld in shadow\n",
           c.pixels, c.hits, c.spheres, c.triangles, c.quads, c.misses, c.textured, c.bilinear,
           c.nearest, c.filtered, c.lit, c.shadowed);
    /* The scenes must exercise every kind of step, or the test proves little. */
    if (c.skipped > 0)
        printf("SKIP coverage of every kind of step: %ld scene(s) need OpenImageIO\n", c.skipped);
    else {
        CHECK(c.spheres > 100 && c.triangles > 100 && c.quads > 100 && c.misses > 100);
        CHECK(c.bilinear > 100 && c.nearest > 100 && c.lit > 100 && c.shadowed > 10);
    }
    return check_done();
}
