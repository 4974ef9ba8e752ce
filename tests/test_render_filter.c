/* test_render_filter.c - the renderer with trilinear and EWA materials
 * (render.h, FILTERED TEXTURES): no seam line on the sphere (the filtered
 * colour is continuous across u = 0 | 1, where a footprint from naive
 * differences of u jumps to the coarsest level); the lod AOV against the
 * footprint of footprint.h's worked example; the footprint shrinking with
 * the sample count (lod falls by log2 of the strata: 2 at 16 spp); the
 * pyramids built for materials changed after uvt_renderer_new; renders
 * bit-identical for any thread count and equal to uvt_render_pixel;
 * nearest and bilinear renders unchanged by the differentials. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "uvtrace.h"

#define PI_D 3.14159265358979323846

static uvt_camera camera(uvt_vec3 eye, uvt_vec3 at, double vfov, int w, int h)
{
    uvt_camera c;
    c.eye = eye;
    c.look_at = at;
    c.up = uvt_v3(0, 1, 0);
    c.vfov_deg = (uvt_real)vfov;
    c.width = w;
    c.height = h;
    return c;
}

/* A W x H texture whose colour depends on u only: 0.5 + 0.5 cos(2 pi u),
 * 1 at the seam, 0 at u = 0.5, mean 0.5 (what the coarsest level holds). */
static uvt_image cos_texture(int w, int h)
{
    uvt_image img;
    int x, y;
    if (uvt_image_new(&img, w, h, 3) != UVT_OK) return img;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float c = (float)(0.5 + 0.5 * cos(2 * PI_D * (x + 0.5) / w));
            uvt_image_set(&img, x, y, uvt_rgba(c, c, c, 1));
        }
    return img;
}

/* A checkerboard of n x n squares on a W x W texture. */
static uvt_image checker_texture(int w, int n)
{
    uvt_image img;
    int x, y;
    if (uvt_image_new(&img, w, w, 3) != UVT_OK) return img;
    for (y = 0; y < w; y++)
        for (x = 0; x < w; x++) {
            int on = ((x * n / w) + (y * n / w)) & 1;
            uvt_image_set(&img, x, y, on ? uvt_rgba(0.9f, 0.9f, 0.9f, 1) : uvt_rgba(0.05f, 0.05f, 0.05f, 1));
        }
    return img;
}

/* ambient 1, no lights: a pixel's colour is the material's texture colour. */
static int add_textured(uvt_scene *s, uvt_image tex, uvt_filter f)
{
    uvt_material m = uvt_material_default();
    int ti = -1, mi = -1;
    s->ambient = uvt_v3(1, 1, 1);
    CHECK_INT(uvt_scene_add_texture(s, &tex, &ti), UVT_OK);
    m.color = uvt_v3(1, 1, 1);
    m.texture = ti;
    m.sampler.filter = f;
    CHECK_INT(uvt_scene_add_material(s, m, &mi), UVT_OK);
    return mi;
}

static void add_sphere(uvt_scene *s, uvt_vec3 c, double r, int material)
{
    uvt_sphere_object so;
    so.sphere.center = c;
    so.sphere.radius = (uvt_real)r;
    so.material = material;
    CHECK_INT(uvt_scene_add_sphere(s, so), UVT_OK);
}

static void add_floor(uvt_scene *s, int material)
{
    static const char obj[] = "v -500 0 500\nv 500 0 500\nv 500 0 -500\nv -500 0 -500\n"
                              "vt 0 0\nvt 250 0\nvt 250 250\nvt 0 250\nf 1/1 2/2 3/3 4/4\n";
    uvt_mesh m;
    CHECK_INT(uvt_mesh_parse_obj(obj, sizeof obj - 1, "floor.obj", &m, NULL), UVT_OK);
    m.material = material;
    CHECK_INT(uvt_scene_add_mesh(s, &m, NULL), UVT_OK);
}

static uvt_status render(const uvt_renderer *r, const uvt_camera *cam, int spp, int threads,
                         uvt_aov aov, uvt_image *out)
{
    uvt_render_options opt;
    uvt_render_options_init(&opt);
    opt.spp = spp;
    opt.threads = threads;
    opt.aov = aov;
    return uvt_render(r, cam, &opt, out);
}

static bool same_image(const uvt_image *a, const uvt_image *b)
{
    return a->data && b->data && a->width == b->width && a->height == b->height &&
           memcmp(a->data, b->data, (size_t)a->width * (size_t)a->height * 3 * sizeof(float)) == 0;
}

/* ---- no seam line ---------------------------------------------------------- */

/* The naive footprint: the difference of the (u, v) of the pixel to the
 * right (below) and this one, as a renderer without analytic derivatives
 * would compute it. */
static bool naive_footprint(const uvt_renderer *r, const uvt_camera *cam, double px, double py,
                            uvt_vec2 uv, uvt_footprint *fp)
{
    uvt_intersection a, b;
    if (!uvt_renderer_intersect(r, uvt_camera_ray(cam, (uvt_real)(px + 1), (uvt_real)py), 0, UVT_REAL_MAX, &a) ||
        !uvt_renderer_intersect(r, uvt_camera_ray(cam, (uvt_real)px, (uvt_real)(py + 1)), 0, UVT_REAL_MAX, &b))
        return false;
    fp->duv_dx = uvt_v2_sub(a.uv, uv);
    fp->duv_dy = uvt_v2_sub(b.uv, uv);
    return true;
}

static void test_seam(uvt_filter filter)
{
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_image img = {0, 0, 0, NULL};
    uvt_mipmap mip;
    /* Looking at the sphere's -x side: the seam runs down column ~32. */
    uvt_camera cam = camera(uvt_v3(-5, 0, 0), uvt_v3(0, 0, 0), 30, 64, 64);
    uvt_sampler smp;
    int x, y, seam_rows = 0;
    double worst_step = 0, worst_naive = 0;

    uvt_scene_init(&s);
    add_sphere(&s, uvt_v3(0, 0, 0), 1, add_textured(&s, cos_texture(256, 128), filter));
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    if (!r) return;
    CHECK_INT(render(r, &cam, 1, 1, UVT_AOV_COLOR, &img), UVT_OK);
    smp = s.materials[0].sampler;
    CHECK_INT(uvt_mipmap_build(&mip, &s.textures[0].image, smp.wrap_u, smp.wrap_v), UVT_OK);
    /* Rows through the middle of the sphere, away from the poles and the
     * silhouette: the colour between neighbouring pixels changes by the
     * texture's slope only, 0.5 * 2 pi * du per pixel ~ 0.02 here; the
     * naive footprint's lookup at the seam reads the coarsest levels,
     * mean 0.5 instead of ~1. */
    for (y = 20; y < 44; y++) {
        bool crossed = false;
        for (x = 20; x < 44; x++) {
            uvt_intersection a, b;
            double step;
            if (!uvt_renderer_intersect(r, uvt_camera_ray(&cam, (uvt_real)(x + 0.5), (uvt_real)(y + 0.5)), 0,
                                        UVT_REAL_MAX, &a) ||
                !uvt_renderer_intersect(r, uvt_camera_ray(&cam, (uvt_real)(x + 1.5), (uvt_real)(y + 0.5)), 0,
                                        UVT_REAL_MAX, &b))
                continue;
            step = fabs((double)uvt_image_texel(&img, x + 1, y)[0] - (double)uvt_image_texel(&img, x, y)[0]);
            if (step > worst_step) worst_step = step;
            if (fabs((double)a.uv.x - (double)b.uv.x) > 0.5) {
                uvt_footprint fp;
                crossed = true;
                if (naive_footprint(r, &cam, x + 0.5, y + 0.5, a.uv, &fp)) {
                    uvt_color c = uvt_mipmap_sample(&mip, smp, a.uv, fp, NULL);
                    double d = fabs((double)c.r - (double)uvt_image_texel(&img, x, y)[0]);
                    if (d > worst_naive) worst_naive = d;
                }
            }
        }
        if (crossed) seam_rows++;
    }
    if (getenv("UVT_TEST_VERBOSE"))
        fprintf(stderr, "seam, %s: largest step between neighbours %.4f; naive footprint off by %.4f\n",
                uvt_filter_name(filter), worst_step, worst_naive);
    CHECK_INT(seam_rows, 24);
    CHECK(worst_step < 0.05);
    if (worst_step >= 0.05) fprintf(stderr, "    %s: a step of %g across the seam\n", uvt_filter_name(filter), worst_step);
    /* The same lookup with the naive footprint would show the line. */
    CHECK(worst_naive > 0.3);
    uvt_mipmap_free(&mip);
    uvt_image_free(&img);
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* ---- the lod AOV -------------------------------------------------------------- */

static void test_lod(void)
{
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_camera cam = camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 90, 201, 101);
    uvt_vec3 v;
    uvt_render_options opt;
    uvt_scene_init(&s);
    add_sphere(&s, uvt_v3(0, 0, -3), 1, add_textured(&s, cos_texture(256, 128), UVT_FILTER_TRILINEAR));
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    uvt_render_options_init(&opt);
    opt.aov = UVT_AOV_LOD;
    /* footprint.h's example with an odd-sized image, so that pixel
     * (100, 50) is centred on the axis: half height 1, a pixel is 2 / 101
     * of the image plane both ways, the hit at t = 2, so dp = 4 / 101 and
     * du = dp / 2 pi, dv = dp / pi: on a 256 x 128 map
     * 4 / 101 / (2 pi) 256 = 1.6136 texels both ways: lod 0.6903. */
    v = uvt_render_pixel(r, &cam, &opt, 100, 50);
    CHECK_NEAR(v.x, log2(4.0 / 101 / (2 * PI_D) * 256), 1e-5);
    CHECK(v.x == v.y && v.y == v.z);
    v = uvt_render_pixel(r, &cam, &opt, 0, 0); /* background */
    CHECK(v.x == 0 && v.y == 0 && v.z == 0);
    /* Bilinear: level 0. */
    s.materials[0].sampler.filter = UVT_FILTER_BILINEAR;
    v = uvt_render_pixel(r, &cam, &opt, 100, 50);
    CHECK(v.x == 0);
    CHECK_STR(uvt_aov_name(UVT_AOV_LOD), "lod");
    {
        uvt_aov a;
        CHECK(uvt_aov_parse("lod", &a) && a == UVT_AOV_LOD);
    }
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* The footprint is scaled by the stratum: 16 spp = 4 x 4 strata, each a
 * quarter of a pixel across, so the level falls by log2(4) = 2. */
static void test_lod_shrinks_with_spp(void)
{
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_camera cam = camera(uvt_v3(0, 1, 0), uvt_v3(0, 0.8, -10), 50, 64, 48);
    uvt_image one = {0, 0, 0, NULL}, sixteen = {0, 0, 0, NULL};
    int x, y, n = 0;
    double worst = 0;
    uvt_scene_init(&s);
    add_floor(&s, add_textured(&s, checker_texture(512, 8), UVT_FILTER_TRILINEAR));
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    CHECK_INT(render(r, &cam, 1, 1, UVT_AOV_LOD, &one), UVT_OK);
    CHECK_INT(render(r, &cam, 16, 1, UVT_AOV_LOD, &sixteen), UVT_OK);
    for (y = 0; y < 48; y++)
        for (x = 0; x < 64; x++) {
            double a = uvt_image_texel(&one, x, y)[0], b = uvt_image_texel(&sixteen, x, y)[0];
            /* well inside the pyramid (9 levels below 512) and on a smooth
             * part of the floor */
            if (a < 3 || a > 7) continue;
            n++;
            if (fabs(a - 2 - b) > worst) worst = fabs(a - 2 - b);
        }
    CHECK(n > 200);
    CHECK_NEAR(worst, 0, 0.1);
    uvt_image_free(&one);
    uvt_image_free(&sixteen);
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* ---- pyramids for changed materials, threads, render_pixel --------------------- */

static void test_update_and_threads(void)
{
    static const int threads[] = {2, 3, 5};
    uvt_scene s;
    uvt_renderer *r = NULL, *fresh = NULL;
    uvt_camera cam = camera(uvt_v3(0, 1, 0), uvt_v3(0, 0.8, -10), 50, 70, 40);
    uvt_image bil = {0, 0, 0, NULL}, ref = {0, 0, 0, NULL}, img = {0, 0, 0, NULL};
    uvt_image before = {0, 0, 0, NULL};
    uvt_render_options opt;
    int mi, f, k;
    uvt_vec3 p;

    uvt_scene_init(&s);
    mi = add_textured(&s, checker_texture(256, 8), UVT_FILTER_BILINEAR);
    add_floor(&s, mi);
    add_sphere(&s, uvt_v3(1, 1, -6), 0.7, mi);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    if (!r) return;
    CHECK_INT(render(r, &cam, 4, 1, UVT_AOV_COLOR, &bil), UVT_OK);

    for (f = UVT_FILTER_TRILINEAR; f <= UVT_FILTER_EWA; f++) {
        /* Switched after uvt_renderer_new: uvt_render refuses until the
         * pyramid is built. */
        s.materials[mi].sampler.filter = (uvt_filter)f;
        s.materials[mi].sampler.wrap_v = f == UVT_FILTER_EWA ? UVT_WRAP_MIRROR : UVT_WRAP_REPEAT;
        CHECK_INT(render(r, &cam, 1, 1, UVT_AOV_COLOR, &img), UVT_ERR_ARG);
        CHECK(img.data == NULL);
        CHECK_INT(uvt_renderer_update_textures(r), UVT_OK);
        CHECK_INT(render(r, &cam, 4, 1, UVT_AOV_COLOR, &ref), UVT_OK);
        /* The same as a renderer made with the material as it now is. */
        CHECK_INT(uvt_renderer_new(&s, &fresh), UVT_OK);
        CHECK_INT(render(fresh, &cam, 4, 1, UVT_AOV_COLOR, &img), UVT_OK);
        CHECK(same_image(&ref, &img));
        uvt_image_free(&img);
        uvt_renderer_free(fresh);
        fresh = NULL;
        /* Filtering changed the picture (the far floor). */
        CHECK(!same_image(&ref, &bil));
        /* Any thread count, the same bytes; and uvt_render_pixel agrees. */
        for (k = 0; k < 3; k++) {
            CHECK_INT(render(r, &cam, 4, threads[k], UVT_AOV_COLOR, &img), UVT_OK);
            if (!check_report_(same_image(&ref, &img), __FILE__, __LINE__, "same bytes for any thread count"))
                fprintf(stderr, "    %s, %d threads\n", uvt_filter_name((uvt_filter)f), threads[k]);
            uvt_image_free(&img);
        }
        uvt_render_options_init(&opt);
        opt.spp = 4;
        p = uvt_render_pixel(r, &cam, &opt, 33, 19);
        CHECK(p.x == uvt_image_texel(&ref, 33, 19)[0] && p.z == uvt_image_texel(&ref, 33, 19)[2]);
        p = uvt_render_pixel(r, &cam, &opt, 69, 39);
        CHECK(p.x == uvt_image_texel(&ref, 69, 39)[0]);
        uvt_image_free(&ref);
    }
    /* Back to bilinear: exactly the first picture again. */
    s.materials[mi].sampler.filter = UVT_FILTER_BILINEAR;
    s.materials[mi].sampler.wrap_v = UVT_WRAP_REPEAT;
    CHECK_INT(render(r, &cam, 4, 2, UVT_AOV_COLOR, &before), UVT_OK);
    CHECK(same_image(&before, &bil));
    CHECK_INT(uvt_renderer_update_textures(NULL), UVT_ERR_ARG);
    uvt_image_free(&before);
    uvt_image_free(&bil);
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* Bilinear and nearest ignore the differentials: uvt_renderer_shade_ray (no
 * differentials) and uvt_renderer_shade_ray_differential agree bit for bit. */
static void test_unfiltered_unchanged(void)
{
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_camera cam = camera(uvt_v3(0, 1, 0), uvt_v3(0, 0.8, -10), 50, 64, 48);
    int mi, k, bad = 0;
    uvt_scene_init(&s);
    mi = add_textured(&s, checker_texture(256, 8), UVT_FILTER_BILINEAR);
    add_floor(&s, mi);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    for (k = 0; k < 2 * 64 * 48; k++) {
        uvt_real px = (uvt_real)(k % 64) + UVT_R(0.25), py = (uvt_real)((k / 64) % 48) + UVT_R(0.5);
        uvt_ray_differential rd = uvt_camera_ray_differential(&cam, px, py);
        uvt_vec3 a, b;
        s.materials[mi].sampler.filter = k < 64 * 48 ? UVT_FILTER_BILINEAR : UVT_FILTER_NEAREST;
        a = uvt_renderer_shade_ray(r, uvt_camera_ray(&cam, px, py), UVT_AOV_COLOR);
        b = uvt_renderer_shade_ray_differential(r, &rd, UVT_AOV_COLOR);
        if (memcmp(&a, &b, sizeof a) != 0) bad++;
    }
    CHECK_INT(bad, 0);
    {
        uvt_vec3 z = uvt_renderer_shade_ray_differential(r, NULL, UVT_AOV_COLOR);
        CHECK(z.x == 0 && z.y == 0 && z.z == 0);
    }
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

int main(void)
{
    printf("test_render_filter (uvt_real = %s)\n", UVT_REAL_NAME);
    test_seam(UVT_FILTER_TRILINEAR);
    test_seam(UVT_FILTER_EWA);
    test_lod();
    test_lod_shrinks_with_spp();
    test_update_and_threads();
    test_unfiltered_unchanged();
    return check_done();
}
