/* test_extreme.c - numbers that stay sane (issue 6, item 6): scenes with
 * extreme but finite values, read by the scene parser and rendered through
 * the public API (uvt_scene_parse, uvt_renderer_new, uvt_render) at 9 x 7
 * pixels, in every AOV, with 1 and 4 samples per pixel. Each scene either
 * renders with every pixel finite (colours also >= 0) or is rejected by the
 * parser with the expected message; a NaN or an infinity in any pixel is a
 * failure. Where the geometry makes the answer known in closed form, the
 * depth of the centre pixel (whose ray is exactly the view direction, the
 * image being 9 x 7 with the centre at (4.5, 3.5)) is checked too, to a
 * tolerance of a few ulps of the distances involved (UVT_REAL_EPSILON).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"
#include "uvtrace/render.h"
#include "uvtrace/scene.h"

/* The largest colour a file can hold in this precision, written so that it
 * parses (1e300 overflows a float). */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define HUGE_NUM "3e38"
#define FAR_NUM "1e30"
/* a triangle TINY_NUM across, and a field of view it fills: in float the
 * edge functions of a 1e-30 triangle (products of two coordinates, 1e-60)
 * underflow to zero and the triangle is missed, which is no NaN but
 * cannot be rendered; 1e-15 is the float analogue */
#define TINY_NUM "1e-15"
#define TINY_FOV "1e-14"
#else
#define HUGE_NUM "1e300"
#define FAR_NUM "1e150"
#define TINY_NUM "1e-30"
#define TINY_FOV "1e-28"
#endif

#define W 9
#define H 7
#define MAT "material m color 0.5 0.5 0.5\n"

typedef struct extreme_case {
    const char *label;
    const char *scene;
    /* rejection: the status and a part of the message (line 1 unless line) */
    uvt_status status;
    int line;
    const char *message;
    /* > 0: expected depth of the centre pixel, to rel_ulps * eps * scale */
    double depth;
    double rel_ulps, scale;
} extreme_case;

static const extreme_case cases[] = {
    {"sphere of radius 1e-6 filling the view",
     "camera eye 0 0 1e-5 look_at 0 0 0 fov 40\n" MAT "light point 0 0 1 color 1 1 1\n"
     "sphere center 0 0 0 radius 1e-6 material m\n",
     UVT_OK, 0, NULL, 9e-6, 16, 1e-5},
    {"sphere of radius 1e-6 seen from 1 away (fov 1e-4 degrees)",
     "camera eye 0 0 1 look_at 0 0 0 fov 1e-4\n" MAT "light directional 0 0 -1\n"
     "sphere center 0 0 0 radius 1e-6 material m\n",
     UVT_OK, 0, NULL, 1 - 1e-6, 16, 1},
    {"sphere of radius 1e-6 seen from 1e8 away (a speck)",
     "camera eye 0 0 1e8 look_at 0 0 0\n" MAT "light directional 0 0 -1\n"
     "sphere center 0 0 0 radius 1e-6 material m\n",
     UVT_OK, 0, NULL, 0, 0, 0},
    {"sphere of radius 1e8 seen from outside",
     "camera eye 0 0 3e8 look_at 0 0 0 fov 60\n" MAT "light point 0 0 4e8 color 1e16 1e16 1e16\n"
     "sphere center 0 0 0 radius 1e8 material m\n",
     UVT_OK, 0, NULL, 2e8, 16, 3e8},
    {"camera inside a sphere of radius 1e8",
     "camera eye 0 0 0 look_at 0 0 -1 fov 90\n" MAT "light point 0 0 0 color 1 1 1\n"
     "sphere center 0 0 0 radius 1e8 material m\n",
     UVT_OK, 0, NULL, 1e8, 16, 1e8},
    {"camera 1e7 away from a unit sphere (fov 1e-5 degrees)",
     "camera eye 0 0 1e7 look_at 0 0 0 fov 1e-5\n" MAT "light directional 0 0 -1\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 1e7 - 1, 16, 1e7},
    {"camera 1e7 away, looking at a point off the origin",
     "camera eye 1e7 -1e7 1e7 look_at 1 2 3 fov 0.001\n" MAT "light point 1e7 1e7 1e7\n"
     "sphere center 1 2 3 radius 1 material m\n"
     "quad material m v -1e7 0 -1e7 v 1e7 0 -1e7 v 1e7 0 1e7 v -1e7 0 1e7\n",
     UVT_OK, 0, NULL, 0, 0, 0},
    {"fov 179.9 degrees",
     "camera eye 0 0 2 look_at 0 0 0 fov 179.9\n" MAT "light point 0 3 3\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 1, 16, 2},
    {"fov 179.9999 degrees, 1 x 16384 camera",
     "camera eye 0 0 2 look_at 0 0 0 fov 179.9999 size 1 16384\n" MAT "light point 0 3 3\n"
     "sphere center 0 0 0 radius 1 material m\n"
     "triangle material m v -1 -1 -1 v 1 -1 -1 v 0 1 -1\n",
     UVT_OK, 0, NULL, 1, 16, 2},
    {"fov 1e-30 degrees",
     "camera eye 0 0 2 look_at 0 0 0 fov 1e-30\n" MAT "light point 0 3 3\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 1, 16, 2},
    {"up 0.06 degrees from the view direction (accepted)",
     "camera eye 0 5 0 look_at 0 0 0 up 1e-3 1 0\n" MAT "light point 0 3 3\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 4, 16, 5},
    {"up 0.00006 degrees from the view direction",
     "camera eye 0 5 0 look_at 0 0 0 up 1e-6 1 0\n" MAT "sphere center 0 0 0 radius 1 material m\n",
     UVT_ERR_FORMAT, 1, "'up' is parallel to the view direction", 0, 0, 0},
    {"up exactly along the view direction",
     "camera eye 0 5 0 look_at 0 0 0 up 0 -7 0\n" MAT "sphere center 0 0 0 radius 1 material m\n",
     UVT_ERR_FORMAT, 1, "'up' is parallel to the view direction", 0, 0, 0},
    {"the default up along the view direction",
     "camera eye 0 0 0 look_at 0 -1e-30 0\n" MAT "sphere center 0 0 0 radius 1 material m\n",
     UVT_ERR_FORMAT, 1, "the default up 0 1 0 is parallel to the view direction", 0, 0, 0},
    {"up of length 1e-300 (float: 1e-38)",
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
     "camera eye 0 0 5 look_at 0 0 0 up 1e-38 1e-38 0\n"
#else
     "camera eye 0 0 5 look_at 0 0 0 up 1e-300 1e-300 0\n"
#endif
     MAT "light point 0 3 3\nsphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 4, 16, 5},
    {"eye and look_at 1e-30 apart",
     "camera eye 0 0 1e-30 look_at 0 0 0\n" MAT "light point 0 3 3\n"
     "sphere center 0 0 -3 radius 1 material m\n",
     UVT_OK, 0, NULL, 2, 16, 3},
    {"fov 180 (rejected)",
     "camera eye 0 0 5 look_at 0 0 0 fov 180\n" MAT,
     UVT_ERR_FORMAT, 1, "fov must be in (0, 180) degrees, got 180", 0, 0, 0},
    {"a point light exactly on the surface (1/d^2 = inf)",
     "camera eye 0 0 5 look_at 0 0 0\n" MAT "light point 0 0 1 color 1 1 1\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 4, 16, 5},
    {"light, background and ambient of " HUGE_NUM,
     "camera eye 0 0 5 look_at 0 0 0\nbackground " HUGE_NUM " " HUGE_NUM " " HUGE_NUM "\n"
     "ambient " HUGE_NUM " " HUGE_NUM " " HUGE_NUM "\n"
     "material m color " HUGE_NUM " 1 0 specular " HUGE_NUM " shininess 1e-30\n"
     "light point 0 0 1.5 color " HUGE_NUM " " HUGE_NUM " " HUGE_NUM "\n"
     "light directional 0 0 -1 color " HUGE_NUM " " HUGE_NUM " " HUGE_NUM "\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 4, 16, 5},
    {"shininess 1e30 and specular 1e30",
     "camera eye 0 0 5 look_at 0 0 0\n"
     "material m specular 1e30 shininess 1e30\nlight point 0 0 5 color 1 1 1\n"
     "sphere center 0 0 0 radius 1 material m\n",
     UVT_OK, 0, NULL, 4, 16, 5},
    {"objects near the top of the range (" FAR_NUM ")",
     "camera eye 0 0 0 look_at 0 0 -1\n" MAT "light point 0 0 0\n"
     "sphere center 0 0 -" FAR_NUM " radius 1e-3 material m\n"
     "sphere center " FAR_NUM " " FAR_NUM " -" FAR_NUM " radius " FAR_NUM " material m\n"
     "triangle material m v -" FAR_NUM " -" FAR_NUM " -5 v " FAR_NUM " -" FAR_NUM
     " -5 v 0 " FAR_NUM " -5\n",
     UVT_OK, 0, NULL, 0, 0, 0},
    {"a triangle " TINY_NUM " across and a quad collapsed to a line",
     "camera eye 0 0 1 look_at 0 0 0 fov " TINY_FOV "\n" MAT "light point 0 0 1\n"
     "triangle material m v -" TINY_NUM " -" TINY_NUM " 0 v " TINY_NUM " -" TINY_NUM " 0 v 0 "
     TINY_NUM " 0\n"
     "quad material m v -1 0 -1 v 1 0 -1 v 1 0 -1 v -1 0 -1\n",
     UVT_OK, 0, NULL, 1, 16, 1},
    {"a sliver triangle (collinear) and a bow-tie quad",
     "camera eye 0 0 5 look_at 0 0 0\n" MAT "light point 0 0 5\n"
     "triangle material m v -1 0 0 uv 0 0 v 0 0 0 uv 1e30 1 v 1 0 0 uv 0 1\n"
     "quad material m v -1 -1 0 uv 0 0 v 1 1 0 uv 1 0 v 1 -1 0 uv 1 1 v -1 1 0 uv 0 1\n",
     UVT_OK, 0, NULL, 0, 0, 0},
};

/* Counts the non-finite values (and negative colours) of an image. */
static size_t bad_values(const uvt_image *img, bool color, double *example)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels, bad = 0;
    for (k = 0; k < n; k++) {
        float v = img->data[k];
        if (!isfinite(v) || (color && v < 0)) {
            if (bad == 0) *example = v;
            bad++;
        }
    }
    return bad;
}

static void run_case_in(const extreme_case *c, const char *dir);

static void run_case(const extreme_case *c)
{
    run_case_in(c, NULL);
}

/* dir NULL: parse only (UVT_SCENE_NO_FILES); else load files from dir. */
static void run_case_in(const extreme_case *c, const char *dir)
{
    uvt_scene scene;
    uvt_diag d;
    uvt_status st;
    uvt_renderer *r = NULL;
    int aov, spp;

    memset(&d, 0, sizeof d);
    st = uvt_scene_parse(c->scene, strlen(c->scene), "x.scene", dir ? dir : "",
                         dir ? 0u : UVT_SCENE_NO_FILES, &scene, &d);
    if (c->status != UVT_OK) {
        bool ok = st == c->status && d.line == c->line && strstr(d.message, c->message) != NULL;
        if (!check_report_(ok, __FILE__, __LINE__, c->label))
            fprintf(stderr, "    got status %d at line %d: \"%s\", expected %d at line %d: \"%s\"\n",
                    (int)st, d.line, d.message, (int)c->status, c->line, c->message);
        uvt_scene_free(&scene);
        return;
    }
    if (!check_report_(st == UVT_OK, __FILE__, __LINE__, c->label)) {
        fprintf(stderr, "    parse failed: %d:%d: %s\n", d.line, d.column, d.message);
        return;
    }
    st = uvt_renderer_new(&scene, &r);
    if (!check_report_(st == UVT_OK, __FILE__, __LINE__, c->label)) {
        fprintf(stderr, "    uvt_renderer_new: %s\n", uvt_strerror(st));
        uvt_scene_free(&scene);
        return;
    }
    for (spp = 1; spp <= 4; spp += 3) {
        for (aov = UVT_AOV_COLOR; aov <= UVT_AOV_BARYCENTRIC; aov++) {
            uvt_camera cam = scene.camera;
            uvt_render_options opt;
            uvt_image img = {0, 0, 0, NULL};
            double example = 0;
            size_t bad;
            cam.width = W;
            cam.height = H;
            uvt_render_options_init(&opt);
            opt.spp = spp;
            opt.threads = 1;
            opt.aov = (uvt_aov)aov;
            st = uvt_render(r, &cam, &opt, &img);
            if (!check_report_(st == UVT_OK, __FILE__, __LINE__, c->label)) {
                fprintf(stderr, "    uvt_render (%s, spp %d): %s\n", uvt_aov_name((uvt_aov)aov),
                        spp, uvt_strerror(st));
                continue;
            }
            bad = bad_values(&img, aov == UVT_AOV_COLOR, &example);
            if (!check_report_(bad == 0, __FILE__, __LINE__, c->label))
                fprintf(stderr, "    %s, spp %d: %lu bad values, e.g. %g\n",
                        uvt_aov_name((uvt_aov)aov), spp, (unsigned long)bad, example);
            if (aov == UVT_AOV_DEPTH && spp == 1 && c->depth > 0) {
                /* the centre pixel (4, 3): its ray is the view direction */
                double got = img.data[((size_t)3 * W + 4) * 3];
                double tol = c->rel_ulps * (double)UVT_REAL_EPSILON * c->scale;
                /* the AOV is stored as float: add its rounding */
                tol += 2.0 * (double)FLT_EPSILON * c->depth;
                if (!check_report_(fabs(got - c->depth) <= tol, __FILE__, __LINE__, c->label))
                    fprintf(stderr, "    centre depth %.9g, expected %.9g (tolerance %.3g)\n", got,
                            c->depth, tol);
            }
            uvt_image_free(&img);
        }
    }
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
}

/* The C API accepts what the parser rejects; the camera falls back instead
 * (render.h: eye == look_at, a zero or NaN up, a fov outside (0, 180)). Such
 * renders must still be finite. */
static void test_api_fallbacks(void)
{
    static const char text[] = "camera eye 0 0 5 look_at 0 0 0\n" MAT "light point 0 3 3\n"
                               "sphere center 0 0 0 radius 1 material m\n";
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_diag d;
    int k;
    CHECK_INT(uvt_scene_parse(text, sizeof text - 1, "x.scene", "", UVT_SCENE_NO_FILES, &scene, &d),
              UVT_OK);
    CHECK_INT(uvt_renderer_new(&scene, &r), UVT_OK);
    if (!r) {
        uvt_scene_free(&scene);
        return;
    }
    for (k = 0; k < 6; k++) {
        uvt_camera cam = scene.camera;
        uvt_render_options opt;
        uvt_image img = {0, 0, 0, NULL};
        double example = 0;
        cam.width = W;
        cam.height = H;
        switch (k) {
        case 0: cam.look_at = cam.eye; break;
        case 1: cam.up = uvt_v3(0, 0, 0); break;
        case 2: cam.up = uvt_v3((uvt_real)NAN, 0, 0); break;
        case 3: cam.vfov_deg = 180; break;
        case 4: cam.vfov_deg = (uvt_real)NAN; break;
        case 5: cam.eye = uvt_v3((uvt_real)INFINITY, 0, 0); break;
        }
        uvt_render_options_init(&opt);
        opt.threads = 1;
        CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_OK);
        if (img.data) {
            size_t bad = bad_values(&img, true, &example);
            if (!check_report_(bad == 0, __FILE__, __LINE__, "degenerate API camera renders finite"))
                fprintf(stderr, "    camera fallback %d: %lu bad values, e.g. %g\n", k,
                        (unsigned long)bad, example);
        }
        uvt_image_free(&img);
    }
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
}

/* A mesh from an OBJ file under extreme transforms (scale, rotate_y by a
 * huge angle, translate far away): the loader applies them once, so this
 * needs a real file, written to a fresh temporary folder. Each scene must
 * render finite, or be rejected (scale 0). */
static void test_mesh_transforms(void)
{
    static const char obj[] = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                              "f 1/1/1 2/2/1 3/3/1 4/4/1\nf 1/1/1 2/2/1 3/3/1\n";
    static const char *const transforms[] = {
        "scale 1e-20 rotate_y 1e30", "scale 1e20 1e-20 1 rotate_y -7e5",
        "scale -1 1 1e-30 translate 1e7 -1e7 1e7", "rotate_y 90 scale 1e30 translate 0 0 -1e30"};
    char dir[256], path[320], text[512];
    FILE *f;
    size_t k;
    if (!check_report_(test_tmp_template(dir, sizeof dir, "uvt_extreme") && mkdtemp(dir) != NULL,
                       __FILE__, __LINE__, "mkdtemp under $TMPDIR")) return;
    snprintf(path, sizeof path, "%s/q.obj", dir);
    f = fopen(path, "wb");
    if (!check_report_(f != NULL, __FILE__, __LINE__, "write q.obj")) return;
    fwrite(obj, 1, sizeof obj - 1, f);
    fclose(f);
    for (k = 0; k <= sizeof transforms / sizeof transforms[0]; k++) {
        extreme_case c;
        memset(&c, 0, sizeof c);
        c.label = k < 4 ? transforms[k] : "scale 0 (rejected)";
        snprintf(text, sizeof text,
                 "camera eye 0 0 5 look_at 0 0 0\n" MAT "light point 0 0 5\n"
                 "mesh \"q.obj\" material m %s\n",
                 k < 4 ? transforms[k] : "scale 1 0 1");
        c.scene = text;
        if (k == 4) {
            c.status = UVT_ERR_FORMAT;
            c.line = 4;
            c.message = "scale factors must not be zero";
        }
        run_case_in(&c, dir);
    }
    remove(path);
    rmdir(dir);
}

int main(void)
{
    size_t k;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) run_case(&cases[k]);
    test_api_fallbacks();
    test_mesh_transforms();
    return check_done();
}
