/* test_scene.c - the scene model and its file format: every statement and
 * its defaults, CR LF, comments, the C building API, freeing a half-built
 * scene, loading a real folder (a PPM texture and an OBJ mesh resolved
 * relative to the scene file), the shipped examples, and every error with
 * its status, file:line:column and message.
 *
 * Expected columns are found by searching the offending token in the test
 * text; expected transforms are computed in binary128.
 */
#include <dirent.h>
#include <math.h>
#include <quadmath.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace/imageio.h"
#include "uvtrace/obj.h"
#include "uvtrace/render.h"
#include "uvtrace/scene.h"

#define EPS UVT_REAL_EPSILON

static uvt_status parse(const char *text, uvt_scene *s, uvt_diag *d)
{
    memset(d, 0, sizeof *d);
    return uvt_scene_parse(text, strlen(text), "t.scene", "base/dir", UVT_SCENE_NO_FILES, s, d);
}

static bool v3_is(uvt_vec3 v, double x, double y, double z)
{
    return v.x == (uvt_real)x && v.y == (uvt_real)y && v.z == (uvt_real)z;
}

static bool scene_is_empty(const uvt_scene *s)
{
    return s->n_lights == 0 && s->n_textures == 0 && s->n_materials == 0 && s->n_spheres == 0 &&
           s->n_meshes == 0 && !s->lights && !s->textures && !s->materials && !s->spheres &&
           !s->meshes && s->camera.width == 640 && s->camera.height == 480;
}


static const char *full_scene =
    "# every statement\n"
    "camera eye 0 1.5 6 look_at 0 0.75 0 up 0 2 0 fov 40 size 800 600\n"
    "background 0.05 0.25 0.5\n"
    "ambient 0.125 0.25 0.5   # a comment after a statement\n"
    "light point 4 6 5 color 30 30 30\n"
    "light directional -1 -2 -2\n"
    "texture earth \"../../textures/earth.jpg\"\n"
    "texture bump \"/abs/data#1.png\" raw\n"
    "material globe texture earth filter nearest wrap repeat clamp specular 0.25 shininess 40\n"
    "material red color 0.75 0.125 0.5\n"
    "material mir wrap mirror texture bump color 0.5 0.5 0.5\n"
    "sphere center 0 1 -2 radius 1.5 material globe\n"
    "sphere material red radius 0.25 center 3 0 0\n"
    "triangle material red v 0 0 0 uv 0 0 v 1 0 0 uv 1 0 v 0 1 0 uv 0 1\n"
    "quad v -5 0 -5 v 5 0 -5 v 5 0 5 v -5 0 5 material mir\n"
    "mesh \"spot.obj\" material globe scale 1 smooth rotate_y 180 translate 1.5 0.7 0\n";

static void check_full(const uvt_scene *s)
{
    const uvt_material *m;
    uvt_real third = 1 / uvt_sqrt(UVT_R(9)); /* (-1 -2 -2) / 3 */
    CHECK(v3_is(s->camera.eye, 0, 1.5, 6));
    CHECK(v3_is(s->camera.look_at, 0, 0.75, 0));
    CHECK(v3_is(s->camera.up, 0, 2, 0)); /* as given */
    CHECK(s->camera.vfov_deg == 40);
    CHECK_INT(s->camera.width, 800);
    CHECK_INT(s->camera.height, 600);
    CHECK_NEAR(s->background.x, 0.05, 0.05 * EPS);
    CHECK(s->background.y == UVT_R(0.25) && s->background.z == UVT_R(0.5));
    CHECK(v3_is(s->ambient, 0.125, 0.25, 0.5));
    CHECK_INT(s->n_lights, 2);
    if (s->n_lights == 2) {
        CHECK_INT(s->lights[0].kind, UVT_LIGHT_POINT);
        CHECK(v3_is(s->lights[0].position, 4, 6, 5));
        CHECK(v3_is(s->lights[0].color, 30, 30, 30));
        CHECK_INT(s->lights[1].kind, UVT_LIGHT_DIRECTIONAL);
        CHECK_NEAR(s->lights[1].direction.x, -third, 2 * EPS);
        CHECK_NEAR(s->lights[1].direction.y, -2 * third, 2 * EPS);
        CHECK_NEAR(s->lights[1].direction.z, -2 * third, 2 * EPS);
        CHECK(v3_is(s->lights[1].color, 1, 1, 1)); /* default */
    }
    CHECK_INT(s->n_textures, 2);
    if (s->n_textures == 2) {
        CHECK_STR(s->textures[0].path, "base/dir/../../textures/earth.jpg");
        CHECK_STR(s->textures[1].path, "/abs/data#1.png"); /* absolute, '#' inside quotes */
        CHECK(s->textures[0].image.data == NULL && s->textures[0].image.width == 0);
    }
    CHECK_INT(s->n_materials, 3);
    if (s->n_materials == 3) {
        m = &s->materials[0];
        CHECK_INT(m->texture, 0);
        CHECK(v3_is(m->color, 1, 1, 1)); /* default with a texture */
        CHECK_INT(m->sampler.filter, UVT_FILTER_NEAREST);
        CHECK_INT(m->sampler.wrap_u, UVT_WRAP_REPEAT);
        CHECK_INT(m->sampler.wrap_v, UVT_WRAP_CLAMP);
        CHECK(m->specular == UVT_R(0.25) && m->shininess == 40);
        m = &s->materials[1];
        CHECK_INT(m->texture, -1);
        CHECK(v3_is(m->color, 0.75, 0.125, 0.5));
        CHECK_INT(m->sampler.filter, UVT_FILTER_BILINEAR);
        CHECK(m->specular == 0 && m->shininess == 32);
        m = &s->materials[2];
        CHECK_INT(m->texture, 1);
        CHECK(v3_is(m->color, 0.5, 0.5, 0.5)); /* given colour wins */
        CHECK_INT(m->sampler.wrap_u, UVT_WRAP_MIRROR);
        CHECK_INT(m->sampler.wrap_v, UVT_WRAP_MIRROR);
    }
    CHECK_INT(s->n_spheres, 2);
    if (s->n_spheres == 2) {
        CHECK(v3_is(s->spheres[0].sphere.center, 0, 1, -2));
        CHECK(s->spheres[0].sphere.radius == UVT_R(1.5));
        CHECK_INT(s->spheres[0].material, 0);
        CHECK(v3_is(s->spheres[1].sphere.center, 3, 0, 0));
        CHECK(s->spheres[1].sphere.radius == UVT_R(0.25));
        CHECK_INT(s->spheres[1].material, 1);
    }
    CHECK_INT(s->n_meshes, 3);
    if (s->n_meshes == 3) {
        const uvt_mesh *t = &s->meshes[0], *q = &s->meshes[1], *o = &s->meshes[2];
        CHECK_INT(t->n_positions, 3);
        CHECK_INT(t->n_uvs, 3);
        CHECK_INT(t->n_normals, 0);
        CHECK_INT(t->n_faces, 1);
        CHECK_INT(t->material, 1);
        if (t->n_faces == 1 && t->n_uvs == 3) {
            CHECK_INT(t->faces[0].n, 3);
            CHECK(t->faces[0].v[0] == 0 && t->faces[0].v[1] == 1 && t->faces[0].v[2] == 2);
            CHECK(t->faces[0].vt[0] == 0 && t->faces[0].vt[2] == 2 && t->faces[0].vn[0] == -1);
            CHECK(v3_is(t->positions[1], 1, 0, 0));
            CHECK(t->uvs[2].x == 0 && t->uvs[2].y == 1);
        }
        CHECK_INT(q->n_positions, 4);
        CHECK_INT(q->n_uvs, 0);
        CHECK_INT(q->material, 2);
        if (q->n_faces == 1) {
            CHECK_INT(q->faces[0].n, 4);
            CHECK(q->faces[0].v[3] == 3 && q->faces[0].vt[0] == -1);
            CHECK(v3_is(q->positions[2], 5, 0, 5));
        }
        /* NO_FILES: the mesh statement becomes an empty mesh. */
        CHECK(o->n_positions == 0 && o->n_faces == 0 && o->faces == NULL);
        CHECK_INT(o->material, 0);
    }
}

static void test_valid(void)
{
    uvt_scene s;
    uvt_diag d;
    uvt_status st;
    char crlf[4096];
    size_t i, j = 0;
    st = parse(full_scene, &s, &d);
    CHECK_INT(st, UVT_OK);
    if (st) fprintf(stderr, "    %d:%d: %s\n", d.line, d.column, d.message);
    check_full(&s);
    uvt_scene_free(&s);
    CHECK(scene_is_empty(&s));

    /* Windows line endings, a byte-order mark, no final line ending. */
    memcpy(crlf, "\xEF\xBB\xBF", 3);
    j = 3;
    for (i = 0; full_scene[i]; i++) {
        if (full_scene[i] == '\n') crlf[j++] = '\r';
        crlf[j++] = full_scene[i];
    }
    j -= 2; /* drop the last CR LF */
    st = uvt_scene_parse(crlf, j, "t.scene", "base/dir", UVT_SCENE_NO_FILES, &s, &d);
    CHECK_INT(st, UVT_OK);
    check_full(&s);
    uvt_scene_free(&s);

    /* Defaults, free order of camera parameters, tabs, comments. */
    st = parse("\t# only a camera\n\ncamera  size 10 20\tlook_at 0 0 0 eye 1 2 3#x\n", &s, &d);
    CHECK_INT(st, UVT_OK);
    CHECK(v3_is(s.camera.eye, 1, 2, 3));
    CHECK(v3_is(s.camera.up, 0, 1, 0));
    CHECK(s.camera.vfov_deg == 45);
    CHECK_INT(s.camera.width, 10);
    CHECK_INT(s.camera.height, 20);
    CHECK(v3_is(s.background, 0, 0, 0) && v3_is(s.ambient, 0, 0, 0));
    CHECK(s.n_lights + s.n_textures + s.n_materials + s.n_spheres + s.n_meshes == 0);
    uvt_scene_free(&s);

    /* The edges of the ranges: fov just inside (0, 180), size 1 and 16384. */
    st = parse("camera eye 0 0 0 look_at 0 0 -1 fov 179.999 size 1 16384\n"
               "material m specular 0 shininess 0.001\n"
               "sphere center 0 0 0 radius 1e-30 material m\n",
               &s, &d);
    CHECK_INT(st, UVT_OK);
    CHECK_INT(s.camera.height, 16384);
    uvt_scene_free(&s);

    /* A line of exactly 65536 bytes is allowed. */
    {
        char *big = malloc(UVT_SCENE_MAX_LINE + 64);
        if (big) {
            const char *cam = "camera eye 0 0 1 look_at 0 0 0";
            size_t n = strlen(cam);
            memcpy(big, cam, n);
            memset(big + n, ' ', UVT_SCENE_MAX_LINE - n - 2);
            memcpy(big + UVT_SCENE_MAX_LINE - 2, "#x\n", 4);
            CHECK_INT(parse(big, &s, &d), UVT_OK);
            uvt_scene_free(&s);
            memcpy(big + UVT_SCENE_MAX_LINE - 2, "#xx\n", 5);
            CHECK_INT(parse(big, &s, &d), UVT_ERR_LIMIT);
            CHECK_INT(d.line, 1);
            CHECK_INT(d.column, UVT_SCENE_MAX_LINE + 1);
            CHECK(strstr(d.message, "longer than 65536 bytes") != NULL);
            free(big);
        }
    }
}

/* ---- errors ------------------------------------------------------------ */

typedef struct bad_case {
    const char *text;
    uvt_status status;
    int line;
    const char *needle; /* offending token, searched in that line; NULL: col */
    int col;
    const char *message;
} bad_case;

#define CAM "camera eye 0 0 5 look_at 0 0 0\n"
#define MAT CAM "material m\n"

static const bad_case bad_cases[] = {
    {CAM "camra eye 0 0 5\n", UVT_ERR_FORMAT, 2, "camra", 0,
     "unknown statement 'camra' (did you mean 'camera'?)"},
    {CAM "spheer\n", UVT_ERR_FORMAT, 2, "spheer", 0, "(did you mean 'sphere'?)"},
    {CAM "frobnicate 1 2\n", UVT_ERR_FORMAT, 2, "frobnicate", 0, "unknown statement 'frobnicate'"},
    {"camera eye 0 0 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "eye", 0,
     "expected 3 numbers after 'eye', got 2"},
    {"camera eye 0 0 5 6 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "eye", 0,
     "expected 3 numbers after 'eye', got 4"},
    {"camera eye 0 1.0abc 5 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "1.0abc", 0,
     "malformed number '1.0abc'"},
    {"camera eye 0 0x1p3 5 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "0x1p3", 0, "malformed number"},
    {"camera eye 0 nan 5 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "nan", 0,
     "'nan' is not a finite number"},
    {"camera eye 0 0 -Infinity look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "-Inf", 0,
     "not a finite number"},
    {"camera eye 0 0 1e999 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "1e999", 0,
     "number '1e999' is out of range"},
    {"camera lookat 0 0 0 eye 0 0 5\n", UVT_ERR_FORMAT, 1, "lookat", 0,
     "unknown camera parameter 'lookat' (did you mean 'look_at'?)"},
    {"camera eye 0 0 5 look_at 0 0 0 eye 1 1 1\n", UVT_ERR_FORMAT, 1, "eye 1", 0, "'eye' given twice"},
    {"camera look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "camera", 0, "camera needs 'eye x y z'"},
    {"camera eye 1 2 3 look_at 1 2 3\n", UVT_ERR_FORMAT, 1, "look_at", 0, "'look_at' equals 'eye'"},
    {"camera eye 0 0 5 look_at 0 0 0 up 0 0 0\n", UVT_ERR_FORMAT, 1, "up", 0,
     "'up' is the zero vector"},
    {"camera eye 0 0 5 look_at 0 0 0 up 0 0 -3\n", UVT_ERR_FORMAT, 1, "up", 0,
     "'up' is parallel to the view direction"},
    {"camera eye 0 5 0 look_at 0 0 0\n", UVT_ERR_FORMAT, 1, "camera", 0,
     "the default up 0 1 0 is parallel to the view direction"},
    {"camera eye 0 0 5 look_at 0 0 0 fov 180\n", UVT_ERR_FORMAT, 1, "180", 0,
     "fov must be in (0, 180) degrees, got 180"},
    {"camera eye 0 0 5 look_at 0 0 0 fov 0\n", UVT_ERR_FORMAT, 1, NULL, 36, "fov must be in (0, 180)"},
    {"camera eye 0 0 5 look_at 0 0 0 fov -5\n", UVT_ERR_FORMAT, 1, "-5", 0, "got -5"},
    {"camera eye 0 0 5 look_at 0 0 0 size 0 600\n", UVT_ERR_FORMAT, 1, "0 600", 0,
     "image width must be in 1..16384, got 0"},
    {"camera eye 0 0 5 look_at 0 0 0 size 800 20000\n", UVT_ERR_LIMIT, 1, "20000", 0,
     "image height must be in 1..16384, got 20000"},
    {"camera eye 0 0 5 look_at 0 0 0 size 800.5 600\n", UVT_ERR_FORMAT, 1, "800.5", 0,
     "image width must be a whole number, got '800.5'"},
    {"camera eye 0 0 5 look_at 0 0 0 size 800\n", UVT_ERR_FORMAT, 1, "size", 0,
     "expected 2 numbers after 'size', got 1"},
    {CAM CAM, UVT_ERR_FORMAT, 2, "camera", 0, "second 'camera' statement (the first is on line 1)"},
    {"background 0 0 0\n", UVT_ERR_FORMAT, 0, NULL, 0, "no 'camera' statement"},
    {"", UVT_ERR_FORMAT, 0, NULL, 0, "no 'camera' statement"},
    {CAM "background 0 -0.5 0\n", UVT_ERR_FORMAT, 2, "-0.5", 0,
     "colour components must be >= 0, got -0.5"},
    {CAM "background 0 0 0 1\n", UVT_ERR_FORMAT, 2, "background", 0,
     "expected 3 numbers after 'background', got 4"},
    {CAM "ambient 1 1 1\nambient 1 1 1\n", UVT_ERR_FORMAT, 3, "ambient", 0,
     "second 'ambient' statement (the first is on line 2)"},
    {CAM "background 0 0 0 red\n", UVT_ERR_FORMAT, 2, "red", 0, "unexpected 'red'"},
    {CAM "light spot 0 0 0\n", UVT_ERR_FORMAT, 2, "spot", 0, "unknown light kind 'spot'"},
    {CAM "light\n", UVT_ERR_FORMAT, 2, NULL, 6, "expected 'point' or 'directional'"},
    {CAM "light directional 0 0 0\n", UVT_ERR_FORMAT, 2, "0", 0, "non-zero direction"},
    {CAM "light point 1 2 3 color 1 1\n", UVT_ERR_FORMAT, 2, "color", 0,
     "expected 3 numbers after 'color', got 2"},
    {CAM "light point 1 2 3 colour 1 1 1\n", UVT_ERR_FORMAT, 2, "colour", 0, "(did you mean 'color'?)"},
    {MAT "sphere center 0 0 0 radius -0 material m\n", UVT_ERR_FORMAT, 3, "-0", 0,
     "radius must be > 0, got -0"},
    {MAT "sphere center 0 0 0 radius 0 material m\n", UVT_ERR_FORMAT, 3, "0 material", 0,
     "radius must be > 0, got 0"},
    {MAT "sphere center 0 0 0 material m\n", UVT_ERR_FORMAT, 3, "sphere", 0, "sphere needs 'radius r'"},
    {MAT "sphere center 0 0 0 radius 1 material red\n", UVT_ERR_FORMAT, 3, "red", 0,
     "undefined material 'red'"},
    {CAM "material red\nsphere center 0 0 0 radius 1 material rde\n", UVT_ERR_FORMAT, 3, "rde", 0,
     "undefined material 'rde' (did you mean 'red'?)"},
    {CAM "material red\nmaterial red color 1 0 0\n", UVT_ERR_FORMAT, 3, "red", 0,
     "material 'red' is already defined (line 2)"},
    {CAM "texture t \"a.png\"\ntexture t \"b.png\"\n", UVT_ERR_FORMAT, 3, "t ", 0,
     "texture 't' is already defined (line 2)"},
    {CAM "texture earth \"e.png\"\nmaterial m texture eart\n", UVT_ERR_FORMAT, 3, "eart", 0,
     "undefined texture 'eart' (did you mean 'earth'?)"},
    {CAM "material m colour 1 0 0\n", UVT_ERR_FORMAT, 2, "colour", 0,
     "unknown material parameter 'colour' (did you mean 'color'?)"},
    {CAM "material m filter linear\n", UVT_ERR_FORMAT, 2, "linear", 0,
     "expected 'nearest', 'bilinear', 'trilinear' or 'ewa' after 'filter'"},
    {CAM "material m filter\n", UVT_ERR_FORMAT, 2, NULL, 18, "after 'filter'"},
    {CAM "material m filter ewa anisotropy 0.5\n", UVT_ERR_FORMAT, 2, "0.5", 0,
     "anisotropy must be from 1 to 64, got 0.5"},
    {CAM "material m anisotropy 65\n", UVT_ERR_FORMAT, 2, "65", 0, "anisotropy must be from 1 to 64, got 65"},
    {CAM "material m anisotropy\n", UVT_ERR_FORMAT, 2, "anisotropy", 0,
     "expected 1 number after 'anisotropy', got 0"},
    {CAM "material m anisotropy 4 anisotropy 4\n", UVT_ERR_FORMAT, 2, NULL, 25, "'anisotropy' given twice"},
    {CAM "material m anisotropi 4\n", UVT_ERR_FORMAT, 2, "anisotropi", 0,
     "unknown material parameter 'anisotropi' (did you mean 'anisotropy'?)"},
    {CAM "material m wrap clamp tile\n", UVT_ERR_FORMAT, 2, "tile", 0,
     "unknown material parameter 'tile'"},
    {CAM "material m wrap\n", UVT_ERR_FORMAT, 2, NULL, 16, "expected 'repeat', 'clamp' or 'mirror'"},
    {CAM "material m shininess 0\n", UVT_ERR_FORMAT, 2, "0", 0, "shininess must be > 0"},
    {CAM "material m specular -1\n", UVT_ERR_FORMAT, 2, "-1", 0, "specular must be >= 0"},
    {CAM "material 1abc\n", UVT_ERR_FORMAT, 2, "1abc", 0, "expected a material name after 'material'"},
    {CAM "material red!\n", UVT_ERR_FORMAT, 2, "red!", 0, "'red!' is not a valid material name"},
    {CAM "material \"red\"\n", UVT_ERR_FORMAT, 2, "\"red\"", 0, "written without quotes"},
    {CAM "texture t \"abc.png\n", UVT_ERR_FORMAT, 2, "\"", 0, "unterminated string"},
    {CAM "texture t \"\"\n", UVT_ERR_FORMAT, 2, "\"", 0, "empty path"},
    {CAM "texture t abc.png\n", UVT_ERR_FORMAT, 2, "abc.png", 0, "expected a quoted path after 'texture'"},
    {CAM "texture t \"a.png\" rwa\n", UVT_ERR_FORMAT, 2, "rwa", 0,
     "unknown texture option 'rwa' (did you mean 'raw'?)"},
    {CAM "texture t \"a.png\"x\n", UVT_ERR_FORMAT, 2, NULL, 18, "expected a space after the closing quote"},
    {MAT "triangle material m v 0 0 0 v 1 0 0\n", UVT_ERR_FORMAT, 3, "triangle", 0,
     "a triangle needs 3 corners ('v x y z'), got 2"},
    {MAT "quad material m v 0 0 0 v 1 0 0 v 1 1 0 v 0 1 0 v 9 9 9\n", UVT_ERR_FORMAT, 3, "v 9", 0,
     "a quad has exactly 4 corners: one 'v' too many"},
    {MAT "triangle material m v 0 0 0 uv 0 0 v 1 0 0 v 0 1 0 uv 0 1\n", UVT_ERR_FORMAT, 3, "triangle",
     0, "give 'uv' on every corner of the triangle or on none (corner 2 differs)"},
    {MAT "triangle material m uv 0 0 v 0 0 0 v 1 0 0 v 0 1 0\n", UVT_ERR_FORMAT, 3, "uv", 0,
     "'uv' must follow a corner's 'v x y z'"},
    {MAT "triangle v 0 0 0 v 1 0 0 v 0 1 0\n", UVT_ERR_FORMAT, 3, "triangle", 0,
     "triangle needs 'material name'"},
    {MAT "triangle material m v 0 0 0 v 1 0 0 v 0 1 0 n 0 0 1\n", UVT_ERR_FORMAT, 3, "n 0", 0,
     "unknown triangle parameter 'n'"},
    {MAT "mesh spot.obj material m\n", UVT_ERR_FORMAT, 3, "spot.obj", 0,
     "expected a quoted path after 'mesh'"},
    {MAT "mesh \"spot.obj\" material m scale 1 0 1\n", UVT_ERR_FORMAT, 3, "0 1", 0,
     "scale factors must not be zero"},
    {MAT "mesh \"spot.obj\" material m scale 1 2\n", UVT_ERR_FORMAT, 3, "scale", 0,
     "expected 1 or 3 numbers after 'scale', got 2"},
    {MAT "mesh \"spot.obj\" material m rotate 90\n", UVT_ERR_FORMAT, 3, "rotate", 0,
     "unknown mesh parameter 'rotate'"},
    {MAT "mesh \"spot.obj\" material m smoth\n", UVT_ERR_FORMAT, 3, "smoth", 0,
     "unknown mesh parameter 'smoth' (did you mean 'smooth'?)"},
    /* mesh(1-4) "spot.obj"(6-15) smooth(17-22) material(24-31) m(33) smooth(35) */
    {MAT "mesh \"spot.obj\" smooth material m smooth\n", UVT_ERR_FORMAT, 3, NULL, 35,
     "'smooth' given twice"},
    {MAT "mesh \"spot.obj\" material m smooth 1\n", UVT_ERR_FORMAT, 3, "1", 0,
     "unknown mesh parameter '1'"},
    {CAM "\"camera\"\n", UVT_ERR_FORMAT, 2, "\"", 0, "expected statement, got a quoted string"},
    {CAM "\xff\xfe" "camera\n", UVT_ERR_FORMAT, 2, NULL, 1, "invalid UTF-8 byte 0xff"},
    {CAM "# caf\xe9\n", UVT_ERR_FORMAT, 2, NULL, 6, "invalid UTF-8 byte 0xe9 (save the file as UTF-8)"},
    {CAM "# overlong \xc0\xaf\n", UVT_ERR_FORMAT, 2, NULL, 12, "invalid UTF-8 byte 0xc0"},
    {CAM "\xc3\xa9t\xc3\xa9 1\n", UVT_ERR_FORMAT, 2, NULL, 1, "unknown statement '\xc3\xa9t\xc3\xa9'"},
    {CAM "camera\x01\n", UVT_ERR_FORMAT, 2, NULL, 7, "control character 0x01"},
    {CAM "background 1 1 1\r\r\n", UVT_ERR_FORMAT, 2, NULL, 17, "control character 0x0d"},
    {"camera eye 0 0 5 look_at 0 0 0\r\nbackground 1 1\r\n", UVT_ERR_FORMAT, 2, "background", 0,
     "expected 3 numbers after 'background', got 2"},
};

static void test_errors(void)
{
    size_t i;
    for (i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *c = &bad_cases[i];
        uvt_scene s;
        uvt_diag d;
        int col = c->needle ? test_column_of(c->text, c->line, c->needle) : c->col;
        uvt_status st = parse(c->text, &s, &d);
        bool ok = st == c->status && d.line == c->line && d.column == col &&
                  strstr(d.message, c->message) != NULL && strcmp(d.file, "t.scene") == 0;
        CHECK_INT(st, c->status);
        CHECK_INT(d.line, c->line);
        CHECK_INT(d.column, col);
        CHECK(strstr(d.message, c->message) != NULL);
        CHECK(scene_is_empty(&s));
        if (!ok)
            fprintf(stderr, "    case %lu: got %d at %s:%d:%d \"%s\"\n    expected %d at %d:%d \"%s\"\n",
                    (unsigned long)i, (int)st, d.file, d.line, d.column, d.message, (int)c->status,
                    c->line, col, c->message);
    }
    printf("%lu malformed scenes rejected\n", (unsigned long)(sizeof bad_cases / sizeof bad_cases[0]));
}

/* ---- the C building API -------------------------------------------- */

static uvt_mesh one_triangle(int material)
{
    uvt_mesh m;
    memset(&m, 0, sizeof m);
    m.positions = malloc(3 * sizeof *m.positions);
    m.faces = malloc(sizeof *m.faces);
    m.uvs = NULL;
    m.normals = NULL;
    if (m.positions && m.faces) {
        int k;
        m.n_positions = 3;
        m.n_faces = 1;
        m.positions[0] = uvt_v3(0, 0, 0);
        m.positions[1] = uvt_v3(1, 0, 0);
        m.positions[2] = uvt_v3(0, 1, 0);
        m.faces[0].n = 3;
        for (k = 0; k < 4; k++) {
            m.faces[0].v[k] = k < 3 ? k : -1;
            m.faces[0].vt[k] = -1;
            m.faces[0].vn[k] = -1;
        }
    }
    m.material = material;
    return m;
}

static void test_build(void)
{
    uvt_scene s;
    uvt_material m = uvt_material_default(), bad;
    uvt_image img;
    uvt_light l;
    uvt_sphere_object so;
    uvt_mesh mesh;
    int index = -7, i;
    uvt_real z = 0;

    uvt_scene_init(&s);
    CHECK(v3_is(s.camera.eye, 0, 0, 0) && v3_is(s.camera.look_at, 0, 0, -1));
    CHECK(v3_is(s.camera.up, 0, 1, 0) && s.camera.vfov_deg == 45);
    CHECK(scene_is_empty(&s));

    CHECK_NEAR(m.color.x, 0.8, 0.8 * EPS);
    CHECK(m.color.x == m.color.y && m.color.y == m.color.z);
    CHECK_INT(m.texture, -1);
    CHECK_INT(m.sampler.filter, UVT_FILTER_BILINEAR);
    CHECK(m.sampler.wrap_u == UVT_WRAP_REPEAT && m.sampler.wrap_v == UVT_WRAP_REPEAT);
    CHECK(m.specular == 0);

    /* Textures are moved in: the caller's image is empty afterwards, on
     * success and on failure alike, so freeing it again is harmless (ASan
     * and valgrind check that nothing is freed twice or leaked). */
    CHECK_INT(uvt_image_new(&img, 2, 2, 3), UVT_OK);
    CHECK_INT(uvt_scene_add_texture(&s, &img, &index), UVT_OK);
    CHECK_INT(index, 0);
    CHECK(img.data == NULL && img.width == 0 && img.height == 0 && img.channels == 0);
    uvt_image_free(&img);
    CHECK(s.textures[0].path == NULL && s.textures[0].image.width == 2);
    CHECK_INT(uvt_image_new(&img, 2, 2, 3), UVT_OK);
    img.channels = 5;
    CHECK_INT(uvt_scene_add_texture(&s, &img, &index), UVT_ERR_ARG);
    CHECK(img.data == NULL && img.width == 0 && img.channels == 0);
    uvt_image_free(&img);
    memset(&img, 0, sizeof img);
    CHECK_INT(uvt_scene_add_texture(&s, &img, NULL), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_texture(&s, NULL, NULL), UVT_ERR_ARG);
    CHECK_INT(uvt_image_new(&img, 2, 2, 3), UVT_OK);
    CHECK_INT(uvt_scene_add_texture(NULL, &img, NULL), UVT_ERR_ARG);
    CHECK(img.data == NULL);
    CHECK_INT(s.n_textures, 1);

    /* Materials. */
    bad = m;
    bad.texture = 1;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.color.y = z / z; /* NaN */
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.color.z = -1;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.shininess = 0;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.sampler.wrap_v = (uvt_wrap)9;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.sampler.filter = (uvt_filter)4;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad = m;
    bad.sampler.filter = UVT_FILTER_EWA;
    bad.sampler.max_anisotropy = 0.5f;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad.sampler.max_anisotropy = (float)(z / z);
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    bad.sampler.max_anisotropy = UVT_MAX_ANISOTROPY + 1;
    CHECK_INT(uvt_scene_add_material(&s, bad, NULL), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_material(&s, m, &index), UVT_OK);
    CHECK_INT(index, 0);
    m.texture = 0;
    CHECK_INT(uvt_scene_add_material(&s, m, &index), UVT_OK);
    CHECK_INT(index, 1);
    CHECK_INT(s.n_materials, 2);

    /* Lights: a directional light is stored normalized. */
    memset(&l, 0, sizeof l);
    l.kind = UVT_LIGHT_DIRECTIONAL;
    l.direction = uvt_v3(0, -2, 0);
    l.color = uvt_v3(1, 1, 1);
    CHECK_INT(uvt_scene_add_light(&s, l), UVT_OK);
    CHECK(s.n_lights == 1 && v3_is(s.lights[0].direction, 0, -1, 0));
    l.direction = uvt_v3(0, 0, 0);
    CHECK_INT(uvt_scene_add_light(&s, l), UVT_ERR_ARG);
    l.kind = UVT_LIGHT_POINT;
    l.position = uvt_v3(1 / z, 0, 0);
    CHECK_INT(uvt_scene_add_light(&s, l), UVT_ERR_ARG);
    l.kind = (uvt_light_kind)7;
    CHECK_INT(uvt_scene_add_light(&s, l), UVT_ERR_ARG);

    /* Spheres. */
    memset(&so, 0, sizeof so);
    so.material = 0;
    so.sphere.radius = 0;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    so.sphere.radius = -z;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    so.sphere.radius = 1 / z;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    so.sphere.radius = 1;
    so.material = 2;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    /* Many, so the arrays grow through several doublings. */
    for (i = 0; i < 1000; i++) {
        so.material = i % 2;
        so.sphere.center = uvt_v3((uvt_real)i, 0, 0);
        if (uvt_scene_add_sphere(&s, so) != UVT_OK) break;
    }
    CHECK_INT(s.n_spheres, 1000);
    for (i = 0; i < (int)s.n_spheres; i++)
        if (s.spheres[i].sphere.center.x != (uvt_real)i || s.spheres[i].material != i % 2) break;
    CHECK_INT(i, 1000);
    /* A centre with a NaN, +inf or -inf coordinate (each of x, y, z) is
     * refused with UVT_ERR_ARG and leaves the scene as it was: the scene
     * parser rejects such numbers as text, so only the C API can pass them. */
    {
        uvt_sphere_object *before = (uvt_sphere_object *)malloc(1000 * sizeof *before);
        const uvt_sphere_object *array = s.spheres;
        uvt_real bad_value[3];
        int axis, kind, refused = 0, unchanged = 0;
        bad_value[0] = z / z;  /* NaN */
        bad_value[1] = 1 / z;  /* +inf */
        bad_value[2] = -1 / z; /* -inf */
        CHECK(before != NULL);
        if (before) memcpy(before, s.spheres, 1000 * sizeof *before);
        for (axis = 0; axis < 3; axis++)
            for (kind = 0; kind < 3; kind++) {
                uvt_sphere_object c = so;
                uvt_real v[3] = {1, 2, 3};
                v[axis] = bad_value[kind];
                c.material = 0;
                c.sphere.radius = 1;
                c.sphere.center = uvt_v3(v[0], v[1], v[2]);
                if (uvt_scene_add_sphere(&s, c) == UVT_ERR_ARG) refused++;
                else fprintf(stderr, "    centre coordinate %d = %g accepted\n", axis, (double)v[axis]);
                if (s.n_spheres == 1000 && s.spheres == array && before &&
                    memcmp(before, s.spheres, 1000 * sizeof *before) == 0)
                    unchanged++;
            }
        CHECK_INT(refused, 9);
        CHECK_INT(unchanged, 9);
        free(before);
    }

    /* Meshes are moved in: the caller's mesh is empty afterwards, on
     * success and on failure alike, so the natural cleanup is harmless. */
    mesh = one_triangle(1);
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_OK);
    CHECK(mesh.positions == NULL && mesh.faces == NULL && mesh.n_positions == 0 && mesh.n_faces == 0);
    uvt_mesh_free(&mesh);
    mesh = one_triangle(1);
    mesh.faces[0].v[2] = 3;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    CHECK(mesh.positions == NULL && mesh.uvs == NULL && mesh.faces == NULL && mesh.n_faces == 0);
    uvt_mesh_free(&mesh);
    mesh = one_triangle(1);
    mesh.faces[0].n = 5;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    mesh = one_triangle(1);
    mesh.faces[0].vt[1] = 0; /* vt[0] = -1 but vt[1] set */
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    mesh = one_triangle(1);
    mesh.positions[1].y = z / z;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    mesh = one_triangle(2);
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    mesh = one_triangle(-2);
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_ERR_ARG);
    CHECK_INT(s.n_meshes, 1);
    /* Material -1 is the default material, as the renderer draws it (and as
     * uvt_mesh_load_obj leaves a mesh): accepted for meshes and spheres. */
    mesh = one_triangle(-1);
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_OK);
    CHECK(mesh.positions == NULL);
    CHECK_INT(s.n_meshes, 2);
    CHECK_INT(s.meshes[1].material, -1);
    so.material = -1;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_OK);
    CHECK_INT(s.spheres[s.n_spheres - 1].material, -1);
    so.material = -2;
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    /* The reported case: an OBJ (material -1) added, then freed by the
     * caller as usual. */
    {
        static const char obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        CHECK_INT(uvt_mesh_parse_obj(obj, sizeof obj - 1, "t.obj", &mesh, NULL), UVT_OK);
        CHECK_INT(mesh.material, -1);
        CHECK_INT(uvt_scene_add_mesh(&s, &mesh, NULL), UVT_OK);
        uvt_mesh_free(&mesh);
        CHECK_INT(s.n_meshes, 3);
    }

    CHECK_INT(uvt_scene_add_sphere(NULL, so), UVT_ERR_ARG);
    mesh = one_triangle(0);
    CHECK_INT(uvt_scene_add_mesh(NULL, &mesh, NULL), UVT_ERR_ARG);
    CHECK(mesh.positions == NULL);
    CHECK_INT(uvt_scene_add_mesh(&s, NULL, NULL), UVT_ERR_ARG);

    /* Freeing the half-built scene (run under valgrind: no leak). */
    uvt_scene_free(&s);
    CHECK(scene_is_empty(&s));
    uvt_scene_free(&s);
    uvt_scene_free(NULL);
}

/* Arrays set up by hand (the struct is public), of lengths that are not
 * powers of two, then appended to: the builders must grow them rather than
 * write past the end (ASan reports the overflow that a hidden power-of-two
 * capacity caused). Each length 3, 5, 6, 7 is tried with cap 0 and with the
 * true length. */
static void test_hand_built(void)
{
    static const size_t lengths[] = {3, 5, 6, 7};
    size_t li, k;
    int with_cap;
    for (with_cap = 0; with_cap < 2; with_cap++)
        for (li = 0; li < sizeof lengths / sizeof lengths[0]; li++) {
            size_t n = lengths[li], cap = with_cap ? n : 0;
            uvt_scene s;
            uvt_sphere_object so;
            uvt_light l;
            uvt_mesh mesh;
            uvt_image img;
            bool ok = true;
            uvt_scene_init(&s);
            s.materials = (uvt_material *)malloc(n * sizeof *s.materials);
            s.spheres = (uvt_sphere_object *)malloc(n * sizeof *s.spheres);
            s.lights = (uvt_light *)malloc(n * sizeof *s.lights);
            s.meshes = (uvt_mesh *)calloc(n, sizeof *s.meshes);
            s.textures = (uvt_texture *)calloc(n, sizeof *s.textures);
            CHECK(s.materials && s.spheres && s.lights && s.meshes && s.textures);
            if (!(s.materials && s.spheres && s.lights && s.meshes && s.textures)) {
                uvt_scene_free(&s);
                continue;
            }
            memset(&so, 0, sizeof so);
            so.sphere.radius = 1;
            memset(&l, 0, sizeof l);
            l.kind = UVT_LIGHT_POINT;
            l.color = uvt_v3(1, 1, 1);
            for (k = 0; k < n; k++) {
                s.materials[k] = uvt_material_default();
                so.sphere.center = uvt_v3((uvt_real)k, 0, 0);
                s.spheres[k] = so;
                s.lights[k] = l;
            }
            s.n_materials = s.n_spheres = s.n_lights = s.n_meshes = s.n_textures = n;
            s.cap_materials = s.cap_spheres = s.cap_lights = s.cap_meshes = s.cap_textures = cap;
            /* Several appends each, across the next doubling. */
            for (k = 0; k < n + 2; k++) {
                so.sphere.center = uvt_v3((uvt_real)(n + k), 0, 0);
                ok = ok && uvt_scene_add_material(&s, uvt_material_default(), NULL) == UVT_OK;
                ok = ok && uvt_scene_add_sphere(&s, so) == UVT_OK;
                ok = ok && uvt_scene_add_light(&s, l) == UVT_OK;
                mesh = one_triangle(0);
                ok = ok && uvt_scene_add_mesh(&s, &mesh, NULL) == UVT_OK;
                ok = ok && uvt_image_new(&img, 1, 1, 3) == UVT_OK;
                ok = ok && uvt_scene_add_texture(&s, &img, NULL) == UVT_OK;
            }
            CHECK(ok);
            CHECK_INT(s.n_spheres, 2 * n + 2);
            CHECK_INT(s.n_meshes, 2 * n + 2);
            CHECK_INT(s.n_textures, 2 * n + 2);
            CHECK(s.cap_spheres >= s.n_spheres && s.cap_meshes >= s.n_meshes &&
                  s.cap_textures >= s.n_textures && s.cap_lights >= s.n_lights &&
                  s.cap_materials >= s.n_materials);
            for (k = 0; k < s.n_spheres; k++)
                if (s.spheres[k].sphere.center.x != (uvt_real)k) break;
            CHECK_INT(k, s.n_spheres);
            uvt_scene_free(&s);
            CHECK(s.cap_spheres == 0 && s.cap_meshes == 0 && s.spheres == NULL);
        }
}

/* The builders' and the renderer's messages: which face, index, corner or
 * material is wrong. Expected texts are written out here, from the
 * documented formats, never copied from output. */
static void test_build_messages(void)
{
    uvt_scene s;
    uvt_diag d;
    uvt_mesh mesh;
    uvt_renderer *r = NULL;
    uvt_vec3 p[4];
    uvt_vec2 uv[4];
    uvt_real z = 0;
    int mi = -5;
    uvt_scene_init(&s);
    memset(&d, 0, sizeof d);
    CHECK_INT(uvt_scene_add_material(&s, uvt_material_default(), &mi), UVT_OK);

    mesh = one_triangle(0);
    mesh.faces[0].v[2] = 3;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, &d), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_mesh");
    CHECK_STR(d.message, "face 0: position (v) index of corner 2 is 3, not in 0 .. 2");
    mesh = one_triangle(4);
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "material 4 does not exist (the scene has 1; -1 is the default)");
    mesh = one_triangle(0);
    mesh.faces[0].n = 5;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "face 0 has n = 5 corners (3 or 4)");
    mesh = one_triangle(0);
    mesh.faces[0].vt[1] = 0;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "face 0: uv (vt) index of corner 1 is 0 but corner 0's is -1 (all -1 or all valid)");
    mesh = one_triangle(0);
    mesh.positions[1].y = z / z;
    CHECK_INT(uvt_scene_add_mesh(&s, &mesh, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "position 1 is not finite");
    CHECK_INT(uvt_scene_add_mesh(&s, NULL, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "no mesh given");
    CHECK_INT(s.n_meshes, 0);

    /* Triangles and quads: one face each, as the file's statements make. */
    p[0] = uvt_v3(-1, 0, 1);
    p[1] = uvt_v3(1, 0, 1);
    p[2] = uvt_v3(1, 0, -1);
    p[3] = uvt_v3(-1, 0, -1);
    uv[0] = uvt_v2(0, 0);
    uv[1] = uvt_v2(3, 0);
    uv[2] = uvt_v2(3, 3);
    uv[3] = uvt_v2(0, 3);
    CHECK_INT(uvt_scene_add_quad(&s, p, uv, mi, &d), UVT_OK);
    CHECK_INT(uvt_scene_add_triangle(&s, p, NULL, -1, &d), UVT_OK);
    CHECK_INT(s.n_meshes, 2);
    if (s.n_meshes == 2) {
        const uvt_mesh *q = &s.meshes[0], *t = &s.meshes[1];
        CHECK(q->n_positions == 4 && q->n_uvs == 4 && q->n_faces == 1 && q->faces[0].n == 4);
        CHECK(v3_is(q->positions[2], 1, 0, -1) && q->uvs[2].x == 3 && q->uvs[2].y == 3);
        CHECK(q->faces[0].v[3] == 3 && q->faces[0].vt[3] == 3 && q->faces[0].vn[0] == -1);
        CHECK_INT(q->material, mi);
        CHECK(t->n_positions == 3 && t->n_uvs == 0 && t->uvs == NULL && t->faces[0].n == 3);
        CHECK(t->faces[0].vt[0] == -1 && t->faces[0].v[2] == 2 && t->faces[0].v[3] == -1);
        CHECK_INT(t->material, -1);
    }
    p[2].y = z / z;
    CHECK_INT(uvt_scene_add_quad(&s, p, uv, mi, &d), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_quad");
    CHECK_STR(d.message, "corner 2 is not finite");
    p[2].y = 0;
    uv[1].x = 1 / z;
    CHECK_INT(uvt_scene_add_triangle(&s, p, uv, mi, &d), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_triangle");
    CHECK_STR(d.message, "the uv of corner 1 is not finite");
    CHECK_INT(uvt_scene_add_triangle(&s, p, NULL, 3, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "material 3 does not exist (the scene has 1; -1 is the default)");
    CHECK_INT(uvt_scene_add_quad(&s, NULL, NULL, 0, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_quad(NULL, p, NULL, 0, NULL), UVT_ERR_ARG);
    CHECK_INT(s.n_meshes, 2);

    /* The renderer checks the same things on a scene edited by hand. */
    CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_OK);
    uvt_renderer_free(r);
    if (s.n_meshes == 2) {
        s.meshes[0].faces[0].vt[1] = 9;
        CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_ERR_ARG);
        CHECK(r == NULL);
        CHECK_STR(d.file, "uvt_renderer_new");
        CHECK_STR(d.message, "mesh 0, face 0: uv index of corner 1 is 9, not in 0 .. 3");
        s.meshes[0].faces[0].vt[1] = 1;
        s.meshes[1].material = 7;
        CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_ERR_ARG);
        CHECK_STR(d.message, "mesh 1: material 7 does not exist (the scene has 1; -1 is the default)");
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_ERR_ARG);
        s.meshes[1].material = -1;
        s.meshes[1].faces[0].v[0] = -3;
        CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_ERR_ARG);
        CHECK_STR(d.message, "mesh 1, face 0: position index of corner 0 is -3, not in 0 .. 2");
        s.meshes[1].faces[0].v[0] = 0;
    }
    s.materials[0].texture = 2;
    CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "material 0: texture 2 does not exist (the scene has 0)");
    s.materials[0].texture = -1;
    CHECK_INT(uvt_renderer_new_diag(&s, &r, &d), UVT_OK);
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

/* uvt_scene_add_material_diag, _light_diag and _sphere_diag name the field
 * at fault (the examples of scene.h), leave the scene unchanged, and give
 * the same status as the functions without a diag. */
static void test_builder_diags(void)
{
    uvt_scene s;
    uvt_diag d;
    uvt_material m;
    uvt_light l;
    uvt_sphere_object so;
    uvt_real z = 0;
    int idx = -5;
    uvt_scene_init(&s);
    memset(&d, 0, sizeof d);

    m = uvt_material_default();
    m.color = uvt_v3(UVT_R(0.5), -1, 0);
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_material(&s, m, &idx), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_material");
    CHECK_STR(d.message, "color (0.5 -1 0) must be finite and >= 0 in each component");
    m = uvt_material_default();
    m.texture = 3;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "texture 3 does not exist (the scene has 0; -1 is none)");
    m = uvt_material_default();
    m.sampler.filter = (uvt_filter)9;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "sampler.filter 9 is not nearest, bilinear, trilinear or ewa");
    m = uvt_material_default();
    m.sampler.max_anisotropy = UVT_MAX_ANISOTROPY + 1;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK(strstr(d.message, "sampler.max_anisotropy ") == d.message &&
          strstr(d.message, " is not 0 (the default) or in 1 .. ") != NULL);
    m = uvt_material_default();
    m.sampler.wrap_v = (uvt_wrap)7;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "sampler.wrap_v 7 is not repeat, clamp or mirror");
    m.sampler.wrap_v = UVT_WRAP_CLAMP;
    m.sampler.wrap_u = (uvt_wrap)-2;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "sampler.wrap_u -2 is not repeat, clamp or mirror");
    m = uvt_material_default();
    m.specular = -UVT_R(0.5);
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "specular -0.5 must be finite and >= 0");
    m = uvt_material_default();
    m.shininess = 0;
    CHECK_INT(uvt_scene_add_material_diag(&s, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "shininess 0 must be finite and > 0");
    CHECK_INT(uvt_scene_add_material_diag(NULL, m, &idx, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "no scene given");
    CHECK_INT(s.n_materials, 0);
    CHECK_INT(idx, -5);
    CHECK_INT(uvt_scene_add_material_diag(&s, uvt_material_default(), &idx, &d), UVT_OK);
    CHECK_INT(uvt_scene_add_material_diag(&s, uvt_material_default(), NULL, NULL), UVT_OK);
    CHECK_INT(idx, 0);
    CHECK_INT(s.n_materials, 2);

    memset(&l, 0, sizeof l);
    l.kind = UVT_LIGHT_DIRECTIONAL;
    l.color = uvt_v3(1, 1, 1);
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_light(&s, l), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_light");
    CHECK_STR(d.message, "a directional light's direction is zero (it has no direction)");
    l.direction = uvt_v3(0, 1 / z, 0);
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "a directional light's direction is not finite");
    l.kind = UVT_LIGHT_POINT;
    l.position = uvt_v3(z / z, 0, 0);
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "a point light's position is not finite");
    l.position = uvt_v3(0, 2, 0);
    l.color = uvt_v3(1, 1, -3);
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "color (1 1 -3) must be finite and >= 0 in each component");
    l.color = uvt_v3(1, 1, 1);
    l.kind = (uvt_light_kind)5;
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "kind 5 is not UVT_LIGHT_POINT or UVT_LIGHT_DIRECTIONAL");
    CHECK_INT(s.n_lights, 0);
    l.kind = UVT_LIGHT_POINT;
    CHECK_INT(uvt_scene_add_light_diag(&s, l, &d), UVT_OK);
    CHECK_INT(s.n_lights, 1);

    memset(&so, 0, sizeof so);
    so.sphere.center = uvt_v3(0, 0, -3);
    so.sphere.radius = -1;
    CHECK_INT(uvt_scene_add_sphere_diag(&s, so, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_scene_add_sphere(&s, so), UVT_ERR_ARG);
    CHECK_STR(d.file, "uvt_scene_add_sphere");
    CHECK_STR(d.message, "sphere.radius -1 must be finite and > 0");
    so.sphere.radius = 1;
    so.sphere.center.z = -1 / z;
    CHECK_INT(uvt_scene_add_sphere_diag(&s, so, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "sphere.center is not finite");
    so.sphere.center.z = -3;
    so.material = 4;
    CHECK_INT(uvt_scene_add_sphere_diag(&s, so, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "material 4 does not exist (the scene has 2; -1 is the default)");
    CHECK_INT(uvt_scene_add_sphere_diag(NULL, so, &d), UVT_ERR_ARG);
    CHECK_STR(d.message, "no scene given");
    CHECK_INT(s.n_spheres, 0);
    so.material = 1;
    CHECK_INT(uvt_scene_add_sphere_diag(&s, so, &d), UVT_OK);
    CHECK_INT(s.n_spheres, 1);
    uvt_scene_free(&s);
}

/* Arguments documented as allowed that once reached undefined behaviour
 * (the SAN=1 build's UBSan stops at it): a NULL base_dir with a relative
 * path (memcpy from NULL), and no text at all (NULL + 0). */
static void test_null_arguments(void)
{
    static const char text[] = "camera eye 0 0 5 look_at 0 0 0 up 0 1 0 fov 40 size 8 8\n"
                               "texture t \"a.ppm\"\n";
    uvt_scene s;
    uvt_diag d;
    memset(&d, 0, sizeof d);
    CHECK_INT(uvt_scene_parse(text, sizeof text - 1, "n.scene", NULL, UVT_SCENE_NO_FILES, &s, &d),
              UVT_OK);
    CHECK_INT(s.n_textures, 1);
    if (s.n_textures == 1) CHECK_STR(s.textures[0].path, "a.ppm");
    uvt_scene_free(&s);
    CHECK_INT(uvt_scene_parse(text, sizeof text - 1, "n.scene", "", UVT_SCENE_NO_FILES, &s, &d),
              UVT_OK);
    if (s.n_textures == 1) CHECK_STR(s.textures[0].path, "a.ppm");
    uvt_scene_free(&s);
    /* No text: an empty file, which lacks the required camera. */
    CHECK_INT(uvt_scene_parse(NULL, 0, NULL, NULL, 0, &s, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "no 'camera'") != NULL);
    CHECK(scene_is_empty(&s));
    CHECK_INT(uvt_scene_parse(NULL, 5, NULL, NULL, 0, &s, &d), UVT_ERR_ARG);
}

/* ---- a real folder: texture and OBJ resolved next to the scene --------- */

static bool write_file(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    bool ok;
    if (!f) return false;
    ok = fwrite(data, 1, n, f) == n;
    return fclose(f) == 0 && ok;
}

static void test_files(void)
{
    char dir[256];
    char path[512], sub[512], tex[512], obj[512], bad[512], scn[512];
    static const unsigned char ppm[] = "P6\n2 1\n255\n\xff\x00\x80\x00\x00\x00";
    const char *objtext = "v 1 0 0\r\nv 0 0 1\r\nv 0 1 0\r\nvn 1 0 0\r\nvn 0 1 1\r\n"
                          "vt 0 0\r\nvt 1 0\r\nvt 0 1\r\nf 1/1/1 2/2/2 3/3/1";
    const char *scene =
        "camera eye 0 0 5 look_at 0 0 0\n"
        "texture t \"tex/t.ppm\"\n"
        "texture r \"tex/t.ppm\" raw\n"
        "material m texture t\n"
        "mesh \"m.obj\" material m scale 2 rotate_y 90 translate 1 2 3\n"
        "mesh \"m.obj\" material m scale 1 2 4 rotate_y 30\n"
        "mesh \"m.obj\" material m smooth scale 1 2 4 rotate_y 90 translate 1 2 3\n";
    uvt_scene s;
    uvt_diag d;
    uvt_status st;
    char msg[1024];
    if (!test_tmp_template(dir, sizeof dir, "uvt_test_scene") || !mkdtemp(dir)) {
        printf("SKIP files: mkdtemp failed\n");
        return;
    }
    snprintf(sub, sizeof sub, "%s/tex", dir);
    snprintf(tex, sizeof tex, "%s/tex/t.ppm", dir);
    snprintf(obj, sizeof obj, "%s/m.obj", dir);
    snprintf(bad, sizeof bad, "%s/bad.obj", dir);
    snprintf(scn, sizeof scn, "%s/s.scene", dir);
    CHECK(mkdir(sub, 0700) == 0);
    CHECK(write_file(tex, ppm, sizeof ppm - 1));
    CHECK(write_file(obj, objtext, strlen(objtext)));
    CHECK(write_file(bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n", 24));
    CHECK(write_file(scn, scene, strlen(scene)));

    st = uvt_scene_load(scn, &s, &d);
    CHECK_INT(st, UVT_OK);
    if (st) fprintf(stderr, "    %s\n", uvt_diag_format(&d, msg, sizeof msg));
    CHECK_INT(s.n_textures, 2);
    CHECK_INT(s.n_meshes, 3);
    if (s.n_textures == 2) {
        const uvt_image *a = &s.textures[0].image, *b = &s.textures[1].image;
        snprintf(path, sizeof path, "%s/tex/t.ppm", dir);
        CHECK_STR(s.textures[0].path, path);
        CHECK(a->width == 2 && a->height == 1 && a->data != NULL);
        CHECK(b->width == 2 && b->height == 1 && b->data != NULL);
        if (a->data && b->data && a->channels >= 3 && b->channels >= 3) {
            /* 0xff and 0x00 decode to 1 and 0 either way; 0x80 is sRGB
             * decoded, ((128/255 + 0.055) / 1.055)^2.4, except when raw. */
            double srgb = pow((128.0 / 255.0 + 0.055) / 1.055, 2.4);
            CHECK_NEAR(a->data[0], 1.0, 1e-6);
            CHECK_NEAR(a->data[1], 0.0, 1e-6);
            CHECK_NEAR(a->data[2], srgb, 1e-5);
            CHECK_NEAR(b->data[2], 128.0 / 255.0, 1e-6);
        }
    }
    if (s.n_meshes == 3 && s.meshes[2].n_positions == 3 && s.meshes[2].n_normals == 3) {
        /* smooth: the OBJ's normals are dropped and recomputed from the
         * transformed positions. scale (1 2 4): (1 0 0) (0 0 4) (0 2 0);
         * rotate_y 90 maps (x y z) to (z y -x), translate adds (1 2 3):
         * p0 = (1 2 2), p1 = (5 2 3), p2 = (1 4 3). The one face's normal,
         * (p1 - p0) x (p2 - p0) = (4 0 1) x (0 2 1) = (-2 -4 8), i.e.
         * (-1 -2 4) / sqrt 21, at all three corners; vn = v. */
        const uvt_mesh *m2 = &s.meshes[2];
        double r = 1 / sqrt(21.0);
        int k;
        CHECK(v3_is(m2->positions[0], 1, 2, 2));
        CHECK(v3_is(m2->positions[1], 5, 2, 3));
        CHECK(v3_is(m2->positions[2], 1, 4, 3));
        for (k = 0; k < 3; k++) {
            CHECK_NEAR(m2->normals[k].x, -r, 4 * EPS);
            CHECK_NEAR(m2->normals[k].y, -2 * r, 4 * EPS);
            CHECK_NEAR(m2->normals[k].z, 4 * r, 4 * EPS);
            CHECK_INT(m2->faces[0].vn[k], m2->faces[0].v[k]);
        }
        CHECK_INT(m2->faces[0].vn[3], -1);
        CHECK_INT(m2->n_uvs, 3);
        CHECK_INT(m2->faces[0].vt[1], 1);
    } else {
        CHECK(!"third mesh: smooth normals missing");
    }
    if (s.n_meshes == 3 && s.meshes[0].n_positions == 3 && s.meshes[1].n_normals == 2) {
        const uvt_mesh *m0 = &s.meshes[0], *m1 = &s.meshes[1];
        __float128 a = 30 * acosq(-1) / 180, c = cosq(a), sn = sinq(a);
        double tol = 4 * EPS;
        /* scale 2, rotate_y 90 (+z turns to +x), translate (1 2 3):
         * (1 0 0) -> (2 0 0) -> (0 0 -2) -> (1 2 1);
         * (0 0 1) -> (0 0 2) -> (2 0 0) -> (3 2 3). Exact. */
        CHECK(v3_is(m0->positions[0], 1, 2, 1));
        CHECK(v3_is(m0->positions[1], 3, 2, 3));
        CHECK(v3_is(m0->positions[2], 1, 4, 3));
        /* Normals: divided by the scale, rotated: (1 0 0) -> (0 0 -0.5). */
        CHECK(v3_is(m0->normals[0], 0, 0, -0.5));
        CHECK_INT(m0->n_uvs, 3);
        CHECK_INT(m0->faces[0].vn[1], 1);
        /* scale (1 2 4), rotate_y 30: (0 0 1) -> (0 0 4) -> (4 sin a, 0, 4 cos a);
         * normal (0 1 1) -> (0 0.5 0.25) -> (0.25 sin a, 0.5, 0.25 cos a). */
        CHECK_NEAR(m1->positions[1].x, (double)(4 * sn), tol * 4);
        CHECK_NEAR(m1->positions[1].z, (double)(4 * c), tol * 4);
        CHECK_NEAR(m1->positions[0].x, (double)c, tol);
        CHECK_NEAR(m1->positions[0].z, (double)-sn, tol);
        CHECK(m1->positions[2].y == 2);
        CHECK_NEAR(m1->normals[1].x, (double)(sn / 4), tol);
        CHECK_NEAR(m1->normals[1].y, 0.5, tol);
        CHECK_NEAR(m1->normals[1].z, (double)(c / 4), tol);
    }
    uvt_scene_free(&s);

    /* Missing texture: the resolved path and the OS reason. */
    {
        const char *t = "camera eye 0 0 5 look_at 0 0 0\ntexture t \"tex/none.ppm\"\n";
        snprintf(path, sizeof path, "%s/tex/none.ppm", dir);
        CHECK(write_file(scn, t, strlen(t)));
        CHECK_INT(uvt_scene_load(scn, &s, &d), UVT_ERR_IO);
        CHECK_STR(d.file, scn);
        CHECK_INT(d.line, 2);
        CHECK_INT(d.column, 11);
        CHECK(strstr(d.message, path) != NULL);
        CHECK(strstr(d.message, "No such file or directory") != NULL);
        CHECK(scene_is_empty(&s));
    }
    /* Missing OBJ. */
    {
        const char *t = "camera eye 0 0 5 look_at 0 0 0\nmaterial m\nmesh \"nope.obj\" material m\n";
        snprintf(path, sizeof path, "%s/nope.obj", dir);
        CHECK(write_file(scn, t, strlen(t)));
        CHECK_INT(uvt_scene_load(scn, &s, &d), UVT_ERR_IO);
        CHECK_INT(d.line, 3);
        CHECK_INT(d.column, 6);
        CHECK(strstr(d.message, path) != NULL);
        CHECK(strstr(d.message, "No such file or directory") != NULL);
    }
    /* An error inside the OBJ is reported at the OBJ's own line:column. */
    {
        const char *t = "camera eye 0 0 5 look_at 0 0 0\nmaterial m\nmesh \"bad.obj\" material m\n";
        CHECK(write_file(scn, t, strlen(t)));
        CHECK_INT(uvt_scene_load(scn, &s, &d), UVT_ERR_FORMAT);
        CHECK_STR(d.file, bad);
        CHECK_INT(d.line, 3);
        CHECK_INT(d.column, 7);
        CHECK(strstr(d.message, "vertex index 3 is out of range (2 defined so far)") != NULL);
        CHECK(scene_is_empty(&s));
    }
    /* An OBJ without faces. */
    {
        const char *t = "camera eye 0 0 5 look_at 0 0 0\nmaterial m\nmesh \"tex/none.obj\" material m\n";
        snprintf(path, sizeof path, "%s/tex/none.obj", dir);
        CHECK(write_file(path, "v 1 2 3\n", 8));
        CHECK(write_file(scn, t, strlen(t)));
        CHECK_INT(uvt_scene_load(scn, &s, &d), UVT_ERR_FORMAT);
        CHECK(strstr(d.message, "has no faces") != NULL);
        remove(path);
    }
    CHECK_INT(uvt_scene_load("/nonexistent/x.scene", &s, &d), UVT_ERR_IO);
    CHECK_INT(d.line, 0);
    CHECK(strstr(d.message, "No such file") != NULL);
    CHECK_INT(uvt_scene_load(NULL, &s, &d), UVT_ERR_ARG);

    remove(tex);
    remove(obj);
    remove(bad);
    remove(scn);
    rmdir(sub);
    rmdir(dir);
}

/* Every scene shipped in examples/scenes parses (files not opened). */
static void test_examples(void)
{
    const char *dirname = "examples/scenes";
    DIR *dir = opendir(dirname);
    struct dirent *e;
    int n = 0;
    if (!dir) {
        printf("SKIP examples: no %s folder here\n", dirname);
        return;
    }
    while ((e = readdir(dir)) != NULL) {
        size_t len = strlen(e->d_name), got;
        char path[1024], *text;
        FILE *f;
        uvt_scene s;
        uvt_diag d;
        uvt_status st;
        if (len < 7 || strcmp(e->d_name + len - 6, ".scene") != 0) continue;
        snprintf(path, sizeof path, "%s/%s", dirname, e->d_name);
        f = fopen(path, "rb");
        if (!f) continue;
        text = malloc(1 << 20);
        got = text ? fread(text, 1, 1 << 20, f) : 0;
        fclose(f);
        st = uvt_scene_parse(text, got, path, dirname, UVT_SCENE_NO_FILES, &s, &d);
        CHECK_INT(st, UVT_OK);
        if (st) fprintf(stderr, "    %s:%d:%d: %s\n", d.file, d.line, d.column, d.message);
        uvt_scene_free(&s);
        free(text);
        n++;
    }
    closedir(dir);
    printf("%d example scenes parsed\n", n);
}

/* ---- random damage never crashes; a failure leaves an empty scene ------ */

static uint64_t rng_state = 0x2545F4914F6CDD1DULL;
static uint64_t splitmix(void)
{
    return test_splitmix(&rng_state);
}

static void test_mutations(void)
{
    static const char alphabet[] = "0123456789.-+e \t\r\n#\"vmqxz_\x01\x80\xc3";
    size_t n = strlen(full_scene), ok = 0, failed = 0, bad = 0, i;
    char *buf = malloc(n + 1);
    if (!buf) return;
    for (i = 0; i < 20000; i++) {
        uvt_scene s;
        uvt_diag d;
        int edits = 1 + (int)(splitmix() % 3), e, lines = 1;
        size_t k;
        memcpy(buf, full_scene, n);
        for (e = 0; e < edits; e++) buf[splitmix() % n] = alphabet[splitmix() % (sizeof alphabet - 1)];
        for (k = 0; k < n; k++) lines += buf[k] == '\n';
        if (uvt_scene_parse(buf, n, "m.scene", "", UVT_SCENE_NO_FILES, &s, &d) == UVT_OK) {
            ok++;
            for (k = 0; k < s.n_spheres; k++)
                if (!(s.spheres[k].sphere.radius > 0) || s.spheres[k].material < 0 ||
                    (size_t)s.spheres[k].material >= s.n_materials)
                    bad++;
        } else {
            failed++;
            if (!scene_is_empty(&s) || d.line < 0 || d.line > lines) bad++;
        }
        uvt_scene_free(&s);
    }
    free(buf);
    printf("mutations: %lu parsed, %lu rejected\n", (unsigned long)ok, (unsigned long)failed);
    CHECK_INT(bad, 0);
    CHECK(ok > 0 && failed > 0);
}

/* The filtered modes and anisotropy of issue 9. */
static void test_filters(void)
{
    static const char text[] = CAM
        "texture t \"a.png\"\n"
        "material a texture t filter trilinear\n"
        "material b texture t filter ewa anisotropy 8 wrap clamp\n"
        "material c filter ewa\n"
        "material d anisotropy 1 filter nearest\n";
    uvt_scene s;
    uvt_diag d;
    uvt_status st = parse(text, &s, &d);
    CHECK_INT(st, UVT_OK);
    if (st) fprintf(stderr, "    %d:%d: %s\n", d.line, d.column, d.message);
    CHECK_INT(s.n_materials, 4);
    if (s.n_materials == 4) {
        CHECK_INT(s.materials[0].sampler.filter, UVT_FILTER_TRILINEAR);
        CHECK(s.materials[0].sampler.max_anisotropy == 0); /* the default */
        CHECK_INT(s.materials[1].sampler.filter, UVT_FILTER_EWA);
        CHECK(s.materials[1].sampler.max_anisotropy == 8);
        CHECK_INT(s.materials[1].sampler.wrap_v, UVT_WRAP_CLAMP);
        CHECK_INT(s.materials[2].sampler.filter, UVT_FILTER_EWA);
        CHECK_INT(s.materials[3].sampler.filter, UVT_FILTER_NEAREST);
        CHECK(s.materials[3].sampler.max_anisotropy == 1);
    }
    uvt_scene_free(&s);
    CHECK(uvt_material_default().sampler.max_anisotropy == 0);
}

int main(void)
{
    printf("test_scene (uvt_real = %s)\n", UVT_REAL_NAME);
    test_valid();
    test_filters();
    test_errors();
    test_build();
    test_hand_built();
    test_null_arguments();
    test_build_messages();
    test_builder_diags();
    test_files();
    test_examples();
    test_mutations();
    return check_done();
}
