/* test_footprint.c - ray differentials (scene.h) and (u, v) footprints
 * (footprint.h). The camera's differentials are checked against central
 * differences of a binary128 evaluation of camera.h's camera formula; the
 * footprints at hits against central differences of REAL hits: the
 * neighbouring rays are traced through the renderer, and their (u, v)
 * differenced (unwrapped across the sphere's seam, where the naive
 * difference is shown to be wrong by a whole period). Sphere, triangle and
 * bilinear patch, at ordinary points, near the seam and near the poles;
 * then the worked numbers of the headers and the hard cases: the pole
 * itself, degenerate (u, v), grazing and tangent rays, NaN and inf input. */
#include <float.h>
#include <quadmath.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"
#include "uvtrace/footprint.h"

/* References in binary128 (software, so also exact under valgrind). */
typedef __float128 ld;

#define EPS ((double)UVT_REAL_EPSILON)
#define PI_L 3.141592653589793238462643383279502884
#define IS_FLOAT (sizeof(uvt_real) == sizeof(float))

static uint64_t rng_state = 0x51ED2701F00Du;

static double rnd(void)
{
    return (double)(test_splitmix(&rng_state) >> 11) * (1.0 / 9007199254740992.0);
}

static bool finite2(uvt_vec2 a) { return isfinite((double)a.x) && isfinite((double)a.y); }
static bool fp_finite(uvt_footprint f) { return finite2(f.duv_dx) && finite2(f.duv_dy); }
static bool fp_zero(uvt_footprint f)
{
    return f.duv_dx.x == 0 && f.duv_dx.y == 0 && f.duv_dy.x == 0 && f.duv_dy.y == 0;
}
static bool same_v3(uvt_vec3 a, uvt_vec3 b) { return memcmp(&a, &b, sizeof a) == 0; }

static uvt_camera camera(uvt_vec3 eye, uvt_vec3 at, uvt_vec3 up, double vfov, int w, int h)
{
    uvt_camera c;
    c.eye = eye;
    c.look_at = at;
    c.up = up;
    c.vfov_deg = (uvt_real)vfov;
    c.width = w;
    c.height = h;
    return c;
}

/* ---- the camera's differentials ------------------------------------------ */

typedef struct v3l {
    ld x, y, z;
} v3l;
static v3l L3(ld x, ld y, ld z)
{
    v3l r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
static v3l LV(uvt_vec3 a) { return L3(a.x, a.y, a.z); }
static v3l ladd(v3l a, v3l b) { return L3(a.x + b.x, a.y + b.y, a.z + b.z); }
static v3l lsub(v3l a, v3l b) { return L3(a.x - b.x, a.y - b.y, a.z - b.z); }
static v3l lscale(v3l a, ld s) { return L3(a.x * s, a.y * s, a.z * s); }
static ld ldot(v3l a, v3l b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3l lcross(v3l a, v3l b)
{
    return L3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static v3l lnorm(v3l a) { return lscale(a, 1 / sqrtq(ldot(a, a))); }

/* camera.h's camera formula in binary128 (a camera without fallbacks). */
static v3l ref_dir(const uvt_camera *c, ld px, ld py)
{
    v3l w = lnorm(lsub(LV(c->look_at), LV(c->eye)));
    v3l r = lnorm(lcross(w, LV(c->up)));
    v3l s = lcross(r, w);
    ld h = tanq((ld)c->vfov_deg * (4 * atanq(1)) / 360), aspect = (ld)c->width / (ld)c->height;
    ld sx = (2 * px / c->width - 1) * h * aspect, sy = (1 - 2 * py / c->height) * h;
    return lnorm(ladd(w, ladd(lscale(r, sx), lscale(s, sy))));
}

/* (-f(2h) + 8 f(h) - 8 f(-h) + f(-2h)) / 12 h along (hx, hy). */
static v3l diff5(const uvt_camera *c, ld px, ld py, ld hx, ld hy)
{
    v3l a = ref_dir(c, px + 2 * hx, py + 2 * hy), b = ref_dir(c, px + hx, py + hy);
    v3l m = ref_dir(c, px - hx, py - hy), n = ref_dir(c, px - 2 * hx, py - 2 * hy);
    v3l s = ladd(lsub(lscale(lsub(b, m), 8), a), n);
    return lscale(s, 1 / (12 * (hx + hy)));
}

static void test_camera_differentials(void)
{
    uvt_camera cams[3];
    int ci, k, bad_ray = 0, n = 0;
    double worst = 0;
    cams[0] = camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), uvt_v3(0, 1, 0), 90, 200, 100);
    cams[1] = camera(uvt_v3(1, 2, 3), uvt_v3(-2, 0.5, -7), uvt_v3(0.1, 1, 0.2), 30, 64, 48);
    cams[2] = camera(uvt_v3(-5, 9, 2), uvt_v3(0, 0, 0), uvt_v3(0, 1, 0), 120, 37, 91);

    /* The worked numbers of scene.h. */
    {
        uvt_ray_differential rd = uvt_camera_ray_differential(&cams[0], 100, 50);
        double c = 1.0 / (150.0 * sqrt(6.0));
        CHECK_NEAR(rd.ray.dir.z, -1, 2 * EPS);
        CHECK_NEAR(rd.ddir_dx.x, 0.02, 4 * EPS);
        CHECK_NEAR(rd.ddir_dx.y, 0, 4 * EPS);
        CHECK_NEAR(rd.ddir_dy.y, -0.02, 4 * EPS);
        CHECK_NEAR(rd.ddir_dy.x, 0, 4 * EPS);
        CHECK(uvt_v3_is_zero(rd.dorigin_dx) && uvt_v3_is_zero(rd.dorigin_dy));
        rd = uvt_camera_ray_differential(&cams[0], 0, 0);
        CHECK_NEAR(rd.ddir_dx.x, c, 8 * EPS * c);
        CHECK_NEAR(rd.ddir_dx.y, c, 8 * EPS * c);
        CHECK_NEAR(rd.ddir_dx.z, -c, 8 * EPS * c);
    }
    /* Against the five-point central difference of the binary128 camera,
     * h = 1e-2 pixels: truncation ~h^4 |d^(5)| and rounding ~1e-34 / h,
     * both far below the tolerance. */
    for (ci = 0; ci < 3; ci++) {
        const uvt_camera *c = &cams[ci];
        for (k = 0; k < 200; k++) {
            ld px = (ld)(rnd() * c->width), py = (ld)(rnd() * c->height), h = (ld)0.01;
            uvt_ray_differential rd = uvt_camera_ray_differential(c, (uvt_real)px, (uvt_real)py);
            uvt_ray ray = uvt_camera_ray(c, (uvt_real)px, (uvt_real)py);
            v3l fx = diff5(c, px, py, h, 0), fy = diff5(c, px, py, 0, h);
            v3l ex = lsub(LV(rd.ddir_dx), fx), ey = lsub(LV(rd.ddir_dy), fy);
            double e = (double)(sqrtq(ldot(ex, ex)) / sqrtq(ldot(fx, fx)));
            double e2 = (double)(sqrtq(ldot(ey, ey)) / sqrtq(ldot(fy, fy)));
            if (e2 > e) e = e2;
            if (e > worst) worst = e;
            if (!same_v3(rd.ray.dir, ray.dir) || !same_v3(rd.ray.origin, ray.origin)) bad_ray++;
            n++;
        }
    }
    CHECK_INT(bad_ray, 0); /* the same ray as uvt_camera_ray, bit for bit */
    CHECK_NEAR(worst, 0, 256 * EPS);
    CHECK_INT(n, 600);
    /* Non-finite pixel: the view direction, no differentials. */
    {
        uvt_ray_differential rd = uvt_camera_ray_differential(&cams[0], (uvt_real)NAN, 3);
        CHECK(rd.ray.dir.z == -1 && uvt_v3_is_zero(rd.ddir_dx) && uvt_v3_is_zero(rd.ddir_dy));
    }
}

/* ---- footprints against central differences of real hits ----------------- */

typedef struct fd_stats {
    int tested, missed, worst_kind;
    double worst; /* max |analytic - difference| / scale */
    double naive_seam_gap; /* the largest |naive - unwrapped| du seen */
} fd_stats;

/* Whether the hits of two rays are on the same primitive. */
static bool hit_uv(const uvt_renderer *r, uvt_ray ray, size_t prim, uvt_vec2 *uv)
{
    uvt_intersection sh;
    if (!uvt_renderer_intersect(r, ray, 0, UVT_REAL_MAX, &sh) || sh.primitive != prim) return false;
    *uv = sh.uv;
    return true;
}

static double unwrap(double d)
{
    if (d > 0.5) return d - 1;
    if (d < -0.5) return d + 1;
    return d;
}

/* One pixel position: the footprint against (uv(p + h) - uv(p - h)) / 2h
 * along each axis. scale: the footprint's size (|duv_dx| + |duv_dy|), so the
 * tolerance is relative. Returns false if any neighbour left the
 * primitive. */
static bool fd_one(const uvt_renderer *r, const uvt_scene *scene, const uvt_camera *cam, double px,
                   double py, double h, fd_stats *st, int want_kind)
{
    uvt_ray_differential rd = uvt_camera_ray_differential(cam, (uvt_real)px, (uvt_real)py);
    uvt_intersection sh;
    uvt_footprint fp;
    uvt_vec2 a, b, c, d;
    double fx[2], fy[2], scale, err;
    int i;
    if (!uvt_renderer_intersect(r, rd.ray, 0, UVT_REAL_MAX, &sh) || sh.kind != want_kind) return false;
    /* Near a sphere's silhouette the surface curves away within h: the
     * difference, not the derivative, is inaccurate there. */
    if (sh.kind == UVT_KIND_SPHERE && fabs((double)uvt_v3_dot(sh.hit.normal, rd.ray.dir)) < 0.3)
        return false;
    if (!hit_uv(r, uvt_camera_ray(cam, (uvt_real)(px + h), (uvt_real)py), sh.primitive, &a) ||
        !hit_uv(r, uvt_camera_ray(cam, (uvt_real)(px - h), (uvt_real)py), sh.primitive, &b) ||
        !hit_uv(r, uvt_camera_ray(cam, (uvt_real)px, (uvt_real)(py + h)), sh.primitive, &c) ||
        !hit_uv(r, uvt_camera_ray(cam, (uvt_real)px, (uvt_real)(py - h)), sh.primitive, &d)) {
        st->missed++;
        return false;
    }
    if (!uvt_intersection_footprint(scene, &sh, &rd, &fp)) {
        st->missed++;
        return false;
    }
    fx[0] = (double)a.x - (double)b.x;
    fx[1] = (double)a.y - (double)b.y;
    fy[0] = (double)c.x - (double)d.x;
    fy[1] = (double)c.y - (double)d.y;
    if (sh.kind == UVT_KIND_SPHERE) {
        double g = fabs(fx[0] - unwrap(fx[0]));
        if (fabs(fy[0] - unwrap(fy[0])) > g) g = fabs(fy[0] - unwrap(fy[0]));
        if (g / (2 * h) > st->naive_seam_gap) st->naive_seam_gap = g / (2 * h);
        fx[0] = unwrap(fx[0]);
        fy[0] = unwrap(fy[0]);
    }
    for (i = 0; i < 2; i++) {
        fx[i] /= 2 * h;
        fy[i] /= 2 * h;
    }
    scale = fabs(fx[0]) + fabs(fx[1]) + fabs(fy[0]) + fabs(fy[1]);
    err = fabs((double)fp.duv_dx.x - fx[0]) + fabs((double)fp.duv_dx.y - fx[1]) +
          fabs((double)fp.duv_dy.x - fy[0]) + fabs((double)fp.duv_dy.y - fy[1]);
    if (!(scale > 0)) return false;
    err /= scale;
    if (!(err <= st->worst)) {
        if (err != err || err > st->worst) st->worst = err != err ? 1e300 : err;
    }
    st->tested++;
    return true;
}

/* n random pixels of the camera, keeping those that hit want_kind. */
static fd_stats fd_run(const uvt_scene *scene, const uvt_camera *cam, int n, int want_kind,
                       double x0, double y0, double x1, double y1)
{
    uvt_renderer *r = NULL;
    fd_stats st;
    double h = IS_FLOAT ? 0.05 : 1e-3;
    int k;
    memset(&st, 0, sizeof st);
    if (uvt_renderer_new(scene, &r) != UVT_OK) return st;
    for (k = 0; k < n; k++) {
        double px = x0 + rnd() * (x1 - x0), py = y0 + rnd() * (y1 - y0);
        fd_one(r, scene, cam, px, py, h, &st, want_kind);
    }
    uvt_renderer_free(r);
    return st;
}

static double u_at(const uvt_renderer *r, const uvt_camera *cam, double px, double py)
{
    uvt_intersection sh;
    if (!uvt_renderer_intersect(r, uvt_camera_ray(cam, (uvt_real)px, (uvt_real)py), 0, UVT_REAL_MAX, &sh))
        return -1;
    return (double)sh.uv.x;
}

/* Right at the seam: on each row 14..34 the column where u jumps from 1 to
 * 0 is found by bisection, and the footprint is checked a quarter step to
 * either side of it, so that the differences straddle the jump. */
static fd_stats seam_run(const uvt_scene *scene, const uvt_camera *cam)
{
    uvt_renderer *r = NULL;
    fd_stats st;
    double h = IS_FLOAT ? 0.05 : 1e-3;
    int row;
    memset(&st, 0, sizeof st);
    if (uvt_renderer_new(scene, &r) != UVT_OK) return st;
    for (row = 14; row <= 34; row++) {
        double py = row + 0.5, a = 20, b = 44;
        int k;
        for (k = 0; k < 60; k++) { /* u > 0.5 left of the seam, < 0.5 right of it */
            double m = 0.5 * (a + b);
            if (u_at(r, cam, m, py) > 0.5) a = m;
            else b = m;
        }
        if (!(u_at(r, cam, a - 0.5, py) > 0.9 && u_at(r, cam, b + 0.5, py) < 0.1)) continue;
        fd_one(r, scene, cam, a - 0.25 * h, py, h, &st, UVT_KIND_SPHERE);
        fd_one(r, scene, cam, b + 0.25 * h, py, h, &st, UVT_KIND_SPHERE);
    }
    uvt_renderer_free(r);
    return st;
}

/* UVT_TEST_VERBOSE=1 prints the measured worst differences. */
static void note(const char *what, const fd_stats *st)
{
    if (getenv("UVT_TEST_VERBOSE"))
        fprintf(stderr, "%s: %d tested, worst relative difference %.3g, naive seam gap %.3g\n", what,
                st->tested, st->worst, st->naive_seam_gap);
}

/* The tolerance on the relative difference: central differences with
 * h = 1e-3 pixels (double) or 0.05 (float) have a truncation error of
 * about (h / L)^2 for a surface that curves over L pixels, and a rounding
 * error of about eps / (h |du/dx|). */
#define FD_TOL (IS_FLOAT ? 5e-3 : 1e-5)

/* Material 0, the default, made on first use. */
static int default_material(uvt_scene *s)
{
    if (s->n_materials == 0) CHECK_INT(uvt_scene_add_material(s, uvt_material_default(), NULL), UVT_OK);
    return 0;
}

static void add_sphere(uvt_scene *s, double cx, double cy, double cz, double r)
{
    uvt_sphere_object so;
    so.sphere.center = uvt_v3((uvt_real)cx, (uvt_real)cy, (uvt_real)cz);
    so.sphere.radius = (uvt_real)r;
    so.material = default_material(s);
    CHECK_INT(uvt_scene_add_sphere(s, so), UVT_OK);
}

static void add_obj(uvt_scene *s, const char *text)
{
    uvt_mesh m;
    CHECK_INT(uvt_mesh_parse_obj(text, strlen(text), "t.obj", &m, NULL), UVT_OK);
    m.material = default_material(s);
    CHECK_INT(uvt_scene_add_mesh(s, &m, NULL), UVT_OK);
}

static void test_sphere_fd(void)
{
    uvt_scene s;
    uvt_camera front, seam, north, south;
    fd_stats st;
    uvt_scene_init(&s);
    add_sphere(&s, 0, 0, -4, 1.5);
    front = camera(uvt_v3(0.2, 0.3, 1), uvt_v3(0, 0, -4), uvt_v3(0, 1, 0), 40, 64, 48);
    /* Looking at -x, where the seam u = 0 | 1 runs down the middle. */
    seam = camera(uvt_v3(-6, 0.5, -4), uvt_v3(0, 0, -4), uvt_v3(0, 1, 0), 40, 64, 48);
    north = camera(uvt_v3(0.3, 6, -4.2), uvt_v3(0, 0, -4), uvt_v3(0, 0, -1), 40, 64, 48);
    south = camera(uvt_v3(-0.2, -6, -3.9), uvt_v3(0, 0, -4), uvt_v3(0, 0, -1), 40, 64, 48);

    st = fd_run(&s, &front, 400, UVT_KIND_SPHERE, 8, 4, 56, 44);
    note("front UVT_KIND_SPHERE", &st);
    CHECK(st.tested > 200);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    /* Near the seam: columns 30..34 straddle it. The naive difference of u
     * is a whole period off (about 1 / 2h per pixel); the unwrapped one
     * agrees with the analytic derivative. */
    st = fd_run(&s, &seam, 400, UVT_KIND_SPHERE, 28, 8, 36, 40);
    note("seam UVT_KIND_SPHERE", &st);
    CHECK(st.tested > 200);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    st = seam_run(&s, &seam);
    note("seam", &st);
    CHECK_INT(st.tested, 2 * 21);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    CHECK(st.naive_seam_gap > 0.9 / (2 * (IS_FLOAT ? 0.05 : 1e-3)));
    /* Near the poles (the pole projects near the image centre): within
     * about 10 pixels, where |du/dx| is still below the clamp of 1. */
    st = fd_run(&s, &north, 400, UVT_KIND_SPHERE, 20, 12, 44, 36);
    note("north UVT_KIND_SPHERE", &st);
    CHECK(st.tested > 200);
    CHECK_NEAR(st.worst, 0, 5 * FD_TOL);
    st = fd_run(&s, &south, 400, UVT_KIND_SPHERE, 20, 12, 44, 36);
    note("south UVT_KIND_SPHERE", &st);
    CHECK(st.tested > 200);
    CHECK_NEAR(st.worst, 0, 5 * FD_TOL);
    uvt_scene_free(&s);
}

static void test_mesh_fd(void)
{
    uvt_scene s;
    uvt_camera cam, graze;
    fd_stats st;
    uvt_scene_init(&s);
    /* A tilted triangle with a sheared, non-uniform (u, v) layout, and a
     * saddle patch with four unrelated corner (u, v). */
    add_obj(&s,
            "v -2 -1 -5\nv 1 -1.5 -6\nv -0.5 2 -5.5\n"
            "vt 0.1 0.2\nvt 3.0 0.7\nvt -0.4 2.5\n"
            "f 1/1 2/2 3/3\n");
    add_obj(&s,
            "v 1.5 -1 -5\nv 3.5 -1 -4\nv 3.5 1.2 -6\nv 1.5 1 -4.5\n"
            "vt 0 0\nvt 2 0.3\nvt 1.7 2.2\nvt 0.1 1.5\n"
            "f 1/1 2/2 3/3 4/4\n");
    cam = camera(uvt_v3(0.5, 0.2, 2), uvt_v3(0.5, 0, -5), uvt_v3(0, 1, 0), 60, 64, 48);
    st = fd_run(&s, &cam, 3000, UVT_KIND_TRIANGLE, 0, 0, 64, 48);
    note("cam UVT_KIND_TRIANGLE", &st);
    CHECK(st.tested > 100);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    st = fd_run(&s, &cam, 3000, UVT_KIND_QUAD, 0, 0, 64, 48);
    note("cam UVT_KIND_QUAD", &st);
    CHECK(st.tested > 100);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    uvt_scene_free(&s);

    /* A floor to the horizon, 2 triangles and one quad beside them, seen
     * from 1 unit above: footprints from 0.01 to thousands of (u, v) per
     * pixel towards the horizon. */
    uvt_scene_init(&s);
    add_obj(&s,
            "v -100 0 0\nv 0 0 0\nv 0 0 -1000\nv -100 0 -1000\n"
            "vt 0 0\nvt 100 0\nvt 100 1000\nvt 0 1000\n"
            "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    add_obj(&s,
            "v 0 0 0\nv 100 0 0\nv 100 0 -1000\nv 0 0 -1000\n"
            "vt 0 0\nvt 100 0\nvt 100 1000\nvt 0 1000\n"
            "f 1/1 2/2 3/3 4/4\n");
    graze = camera(uvt_v3(0, 1, 0), uvt_v3(0, 0.9, -10), uvt_v3(0, 1, 0), 50, 64, 48);
    st = fd_run(&s, &graze, 600, UVT_KIND_TRIANGLE, 0, 26, 64, 48);
    note("graze UVT_KIND_TRIANGLE", &st);
    CHECK(st.tested > 100);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    st = fd_run(&s, &graze, 600, UVT_KIND_QUAD, 0, 26, 64, 48);
    note("graze UVT_KIND_QUAD", &st);
    CHECK(st.tested > 100);
    CHECK_NEAR(st.worst, 0, FD_TOL);
    uvt_scene_free(&s);
}

/* ---- worked numbers of footprint.h -------------------------------------- */

static uvt_ray_differential rdiff(uvt_vec3 o, uvt_vec3 d, uvt_vec3 ddx, uvt_vec3 ddy)
{
    uvt_ray_differential rd;
    rd.ray = uvt_ray_make(o, d);
    rd.dorigin_dx = uvt_v3(0, 0, 0);
    rd.dorigin_dy = uvt_v3(0, 0, 0);
    rd.ddir_dx = ddx;
    rd.ddir_dy = ddy;
    return rd;
}

static uvt_hit mkhit(uvt_real t, uvt_vec3 p, uvt_vec3 n)
{
    uvt_hit h;
    h.t = t;
    h.point = p;
    h.normal = n;
    h.coords = uvt_v3(0, 0, 0);
    return h;
}

static void test_worked(void)
{
    uvt_ray_differential rd = rdiff(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), uvt_v3(0.02, 0, 0),
                                    uvt_v3(0, -0.02, 0));
    uvt_hit h = mkhit(2, uvt_v3(0, 0, -2), uvt_v3(0, 0, 1));
    uvt_vec3 dx, dy;
    uvt_vec2 d;
    uvt_sphere unit;
    uvt_triangle tri;
    uvt_vec2 tuv[3];

    CHECK(uvt_footprint_dp(&rd, &h, &dx, &dy));
    CHECK_NEAR(dx.x, 0.04, 4 * EPS);
    CHECK_NEAR(dx.y, 0, 4 * EPS);
    CHECK_NEAR(dx.z, 0, 4 * EPS);
    CHECK_NEAR(dy.y, -0.04, 4 * EPS);
    h.normal = uvt_v3(0, (uvt_real)0.6, (uvt_real)0.8);
    CHECK(uvt_footprint_dp(&rd, &h, &dx, &dy));
    CHECK_NEAR(dy.x, 0, 4 * EPS);
    CHECK_NEAR(dy.y, -0.04, 4 * EPS);
    CHECK_NEAR(dy.z, 0.03, 8 * EPS);
    CHECK_NEAR(uvt_v3_length(dy), 0.05, 8 * EPS);

    unit.center = uvt_v3(0, 0, 0);
    unit.radius = 1;
    d = uvt_sphere_uv_differential(unit, uvt_v3(0, 0, 1), uvt_v3((uvt_real)0.01, 0, 0));
    CHECK_NEAR(d.x, 0.01 / (2 * PI_L), 4 * EPS * 0.0016);
    CHECK_NEAR(d.y, 0, 4 * EPS);
    d = uvt_sphere_uv_differential(unit, uvt_v3(0, 0, 1), uvt_v3(0, (uvt_real)0.01, 0));
    CHECK_NEAR(d.x, 0, 4 * EPS);
    CHECK_NEAR(d.y, 0.01 / PI_L, 4 * EPS * 0.0032);

    tri.p[0] = uvt_v3(0, 0, 0);
    tri.p[1] = uvt_v3(1, 0, 0);
    tri.p[2] = uvt_v3(0, 1, 0);
    tuv[0] = uvt_v2(0, 0);
    tuv[1] = uvt_v2(2, 0);
    tuv[2] = uvt_v2(0, 2);
    CHECK(uvt_triangle_uv_differential(tri, tuv, uvt_v3((uvt_real)0.01, (uvt_real)0.02, 0), &d));
    CHECK_NEAR(d.x, 0.02, 8 * EPS);
    CHECK_NEAR(d.y, 0.04, 8 * EPS);
    /* The normal component of dp drops out. */
    CHECK(uvt_triangle_uv_differential(tri, tuv, uvt_v3((uvt_real)0.01, (uvt_real)0.02, 5), &d));
    CHECK_NEAR(d.x, 0.02, 8 * EPS);
    CHECK_NEAR(d.y, 0.04, 8 * EPS);
    /* No texture coordinates: (t, w) themselves. */
    CHECK(uvt_triangle_uv_differential(tri, NULL, uvt_v3((uvt_real)0.01, (uvt_real)0.02, 0), &d));
    CHECK_NEAR(d.x, 0.01, 8 * EPS);
    CHECK_NEAR(d.y, 0.02, 8 * EPS);

    /* The scene-level example: unit sphere at <0 0 -3>, the 200 x 100 camera. */
    {
        uvt_scene s;
        uvt_renderer *r = NULL;
        uvt_camera cam = camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), uvt_v3(0, 1, 0), 90, 200, 100);
        uvt_intersection sh;
        uvt_footprint fp;
        uvt_scene_init(&s);
        add_sphere(&s, 0, 0, -3, 1);
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        rd = uvt_camera_ray_differential(&cam, 100, 50);
        CHECK(uvt_renderer_intersect(r, rd.ray, 0, UVT_REAL_MAX, &sh));
        CHECK(uvt_intersection_footprint(&s, &sh, &rd, &fp));
        CHECK_NEAR(fp.duv_dx.x, 0.04 / (2 * PI_L), 16 * EPS * 0.0064);
        CHECK_NEAR(fp.duv_dx.y, 0, 16 * EPS * 0.0064);
        CHECK_NEAR(fp.duv_dy.x, 0, 16 * EPS * 0.0064);
        CHECK_NEAR(fp.duv_dy.y, -0.04 / PI_L, 16 * EPS * 0.0128);
        uvt_renderer_free(r);
        uvt_scene_free(&s);
    }
}

/* ---- hard cases ----------------------------------------------------------- */

static void test_poles(void)
{
    uvt_sphere s;
    uvt_vec2 d;
    double rho;
    s.center = uvt_v3(1, 2, 3);
    s.radius = 2;
    /* Exactly at the poles: du = 1 (the whole circle), dv = |e| / pi. */
    d = uvt_sphere_uv_differential(s, uvt_v3(1, 4, 3), uvt_v3((uvt_real)0.02, 0, 0));
    CHECK(d.x == 1);
    CHECK_NEAR(d.y, 0.01 / PI_L, 8 * EPS * 0.0032);
    d = uvt_sphere_uv_differential(s, uvt_v3(1, 0, 3), uvt_v3(0, 0, (uvt_real)0.02));
    CHECK(d.x == 1);
    CHECK_NEAR(d.y, 0.01 / PI_L, 8 * EPS * 0.0032);
    /* Approaching the pole du/dx grows as 1 / rho, then stays at the clamp;
     * dv/dx stays bounded; never NaN. */
    for (rho = 1e-1; rho > 1e-40; rho *= 0.1) {
        uvt_real a = (uvt_real)rho;
        uvt_vec3 p = uvt_v3(1 + 2 * a, 2 + 2 * uvt_sqrt(1 - a * a), 3);
        d = uvt_sphere_uv_differential(s, p, uvt_v3(0, 0, (uvt_real)0.02));
        CHECK(finite2(d) && fabs((double)d.x) <= 1 && fabs((double)d.y) <= 1);
        d = uvt_sphere_uv_differential(s, p, uvt_v3((uvt_real)0.02, 0, 0));
        CHECK(finite2(d) && fabs((double)d.x) <= 1 && fabs((double)d.y) <= 1);
    }
    /* p == c and non-finite input: (0, 0). */
    d = uvt_sphere_uv_differential(s, s.center, uvt_v3(1, 0, 0));
    CHECK(d.x == 0 && d.y == 0);
    d = uvt_sphere_uv_differential(s, uvt_v3(1, 4, 3), uvt_v3((uvt_real)NAN, 0, 0));
    CHECK(d.x == 0 && d.y == 0);
    /* A ray straight at the pole through the renderer: a finite footprint. */
    {
        uvt_scene sc;
        uvt_renderer *r = NULL;
        uvt_camera cam = camera(uvt_v3(0, 5, 0), uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 40, 33, 33);
        uvt_ray_differential rd = uvt_camera_ray_differential(&cam, 16.5, 16.5);
        uvt_intersection sh;
        uvt_footprint fp;
        uvt_scene_init(&sc);
        add_sphere(&sc, 0, 0, 0, 1);
        CHECK_INT(uvt_renderer_new(&sc, &r), UVT_OK);
        CHECK(uvt_renderer_intersect(r, rd.ray, 0, UVT_REAL_MAX, &sh));
        CHECK(uvt_intersection_footprint(&sc, &sh, &rd, &fp));
        CHECK(fp_finite(fp));
        CHECK(fabs((double)fp.duv_dx.x) <= 1 && fabs((double)fp.duv_dy.x) <= 1);
        uvt_renderer_free(r);
        uvt_scene_free(&sc);
    }
}

static void test_degenerate_uv(void)
{
    uvt_triangle tri;
    uvt_quad q;
    uvt_vec2 same[4], line[4], d;
    int k;
    tri.p[0] = uvt_v3(0, 0, 0);
    tri.p[1] = uvt_v3(2, 0, 0);
    tri.p[2] = uvt_v3(0, 3, 1);
    q.p[0] = uvt_v3(0, 0, 0);
    q.p[1] = uvt_v3(1, 0, 0);
    q.p[2] = uvt_v3(1, 1, 0.3f);
    q.p[3] = uvt_v3(0, 1, 0);
    for (k = 0; k < 4; k++) {
        same[k] = uvt_v2((uvt_real)0.3, (uvt_real)0.7);
        line[k] = uvt_v2((uvt_real)(0.1 * k), (uvt_real)(0.2 * k)); /* collinear */
    }
    /* All (u, v) equal: the texture is constant over the face, footprint 0. */
    CHECK(uvt_triangle_uv_differential(tri, same, uvt_v3(0.1f, 0.2f, 0), &d));
    CHECK(d.x == 0 && d.y == 0);
    CHECK(uvt_quad_uv_differential(q, same, uvt_v2(0.3f, 0.6f), uvt_v3(0.1f, 0.2f, 0), &d));
    CHECK(d.x == 0 && d.y == 0);
    /* Collinear (u, v): a segment along (1, 2) in texture space. */
    CHECK(uvt_triangle_uv_differential(tri, line, uvt_v3(0.1f, 0.2f, 0), &d));
    CHECK(finite2(d));
    CHECK_NEAR(d.y, 2 * d.x, 8 * EPS);
    CHECK(d.x != 0);
    CHECK(uvt_quad_uv_differential(q, line, uvt_v2(0.3f, 0.6f), uvt_v3(0.1f, 0.2f, 0), &d));
    CHECK(finite2(d));
    CHECK_NEAR(d.y, 2 * d.x, 8 * EPS);
    /* A degenerate triangle or quad (never hit) has no tangent plane. */
    tri.p[2] = tri.p[1];
    CHECK(!uvt_triangle_uv_differential(tri, line, uvt_v3(0.1f, 0.2f, 0), &d));
    CHECK(d.x == 0 && d.y == 0);
    for (k = 0; k < 4; k++) q.p[k] = uvt_v3((uvt_real)k, 0, 0);
    CHECK(!uvt_quad_uv_differential(q, line, uvt_v2(0.3f, 0.6f), uvt_v3(0.1f, 0.2f, 0), &d));
    /* Non-finite (u, v) or displacement. */
    tri.p[2] = uvt_v3(0, 3, 1);
    CHECK(!uvt_triangle_uv_differential(tri, line, uvt_v3((uvt_real)INFINITY, 0, 0), &d));
    CHECK(d.x == 0 && d.y == 0);
}

static void test_grazing_and_bad_input(void)
{
    uvt_ray_differential rd = rdiff(uvt_v3(0, 1, 0), uvt_v3(0, 0, -1), uvt_v3(0.001f, 0, 0),
                                    uvt_v3(0, -0.001f, 0));
    uvt_hit h = mkhit(1000, uvt_v3(0, 0, -1000), uvt_v3(0, 1, 0));
    uvt_vec3 dx, dy;
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_intersection sh;
    uvt_footprint fp;
    uvt_camera cam;
    int k, bad = 0;

    /* A ray exactly parallel to the plane (n . d = 0): capped, finite. */
    CHECK(uvt_footprint_dp(&rd, &h, &dx, &dy));
    CHECK(uvt_v3_is_finite(dx) && uvt_v3_is_finite(dy));
    CHECK(uvt_v3_length(dy) > 1e5);
    /* NaN or infinite anywhere: false and zero. */
    rd.ddir_dx.x = (uvt_real)NAN;
    CHECK(!uvt_footprint_dp(&rd, &h, &dx, &dy));
    CHECK(uvt_v3_is_zero(dx) && uvt_v3_is_zero(dy));
    rd.ddir_dx.x = 0;
    h.t = (uvt_real)INFINITY;
    CHECK(!uvt_footprint_dp(&rd, &h, &dx, &dy));
    h.t = 1000;
    h.normal = uvt_v3(0, 0, 0);
    CHECK(!uvt_footprint_dp(&rd, &h, &dx, &dy));

    /* A floor seen at grazing angles through the renderer: every footprint
     * finite and within the clamp, for rays down to 1e-7 radians above the
     * horizon; a NaN differential gives the zero footprint. */
    uvt_scene_init(&s);
    add_obj(&s,
            "v -1e6 0 1\nv 1e6 0 1\nv 1e6 0 -1e7\nv -1e6 0 -1e7\n"
            "vt 0 0\nvt 1e4 0\nvt 1e4 1e5\nvt 0 1e5\n"
            "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    cam = camera(uvt_v3(0, 1, 0), uvt_v3(0, 1, -1), uvt_v3(0, 1, 0), 30, 64, 48);
    for (k = 0; k < 2000; k++) {
        double px = rnd() * 64, py = 24 + pow(10.0, -7.0 * rnd()) * 24;
        uvt_ray_differential d2 = uvt_camera_ray_differential(&cam, (uvt_real)px, (uvt_real)py);
        if (!uvt_renderer_intersect(r, d2.ray, 0, UVT_REAL_MAX, &sh)) continue;
        if (!uvt_intersection_footprint(&s, &sh, &d2, &fp) || !fp_finite(fp) ||
            fabs((double)fp.duv_dx.x) > UVT_FOOTPRINT_MAX || fabs((double)fp.duv_dy.y) > UVT_FOOTPRINT_MAX)
            bad++;
    }
    CHECK_INT(bad, 0);
    {
        uvt_ray_differential d2 = uvt_camera_ray_differential(&cam, 32, 40);
        CHECK(uvt_renderer_intersect(r, d2.ray, 0, UVT_REAL_MAX, &sh));
        d2.ddir_dy.z = (uvt_real)-INFINITY;
        CHECK(!uvt_intersection_footprint(&s, &sh, &d2, &fp));
        CHECK(fp_zero(fp));
        d2.ddir_dy.z = 0;
        sh.object = 7; /* out of range */
        CHECK(!uvt_intersection_footprint(&s, &sh, &d2, &fp));
        CHECK(fp_zero(fp));
        CHECK(!uvt_intersection_footprint(NULL, &sh, &d2, &fp));
        CHECK(!uvt_intersection_footprint(&s, &sh, &d2, NULL));
    }
    uvt_renderer_free(r);
    uvt_scene_free(&s);
}

int main(void)
{
    test_camera_differentials();
    test_worked();
    test_sphere_fd();
    test_mesh_fd();
    test_poles();
    test_degenerate_uv();
    test_grazing_and_bad_input();
    return check_done();
}
