/* test_render.c - the camera, the renderer's (u, v), shading, AOVs,
 * supersampling, threads and cancellation, on tiny scenes whose answers are
 * computed here independently: rays, ray-sphere and ray-plane hits in long
 * double from the formulas documented in render.h and the chapter, then the
 * chapter's (u, v) formulas, barycentric and bilinear interpolation, and the
 * closed-form Lambert law. Tolerances are multiples of UVT_REAL_EPSILON
 * (plus the float rounding of the stored image). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace.h"
#include "uvtrace/render.h"
#include "uvtrace/scene.h"

typedef long double ld;

#define EPS ((double)UVT_REAL_EPSILON)
#define FLT_STORE (double)FLT_EPSILON /* the image stores float */
#define PI_L 3.141592653589793238462643383279502884L

static uint64_t rng_state = 0x9E3779B97F4A7C15u;

static double rnd(void)
{
    return (double)(test_splitmix(&rng_state) >> 11) * (1.0 / 9007199254740992.0);
}

/* ---- long double references ------------------------------------------------ */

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
static v3l lnorm(v3l a) { return lscale(a, 1 / sqrtl(ldot(a, a))); }

/* The pinhole camera exactly as camera.h documents it. */
static v3l ref_dir(const uvt_camera *c, ld px, ld py)
{
    v3l w = lnorm(lsub(LV(c->look_at), LV(c->eye)));
    v3l r = lnorm(lcross(w, LV(c->up)));
    v3l s = lcross(r, w);
    ld h = tanl((ld)c->vfov_deg * PI_L / 360), aspect = (ld)c->width / (ld)c->height;
    ld sx = (2 * px / c->width - 1) * h * aspect, sy = (1 - 2 * py / c->height) * h;
    return lnorm(ladd(w, ladd(lscale(r, sx), lscale(s, sy))));
}

/* Ray (unit d) vs sphere: t of the first hit > 0, or -1; *cosi = cosine of
 * the incidence angle, *miss_margin = (distance of the ray from c) / r - 1. */
static ld ref_sphere(v3l o, v3l d, v3l c, ld r, ld *cosi, ld *margin)
{
    v3l f = lsub(o, c);
    ld b = ldot(f, d);
    v3l perp = lsub(f, lscale(d, b));
    ld disc = r * r - ldot(perp, perp);
    *margin = sqrtl(ldot(perp, perp)) / r - 1;
    if (disc < 0) {
        *cosi = 0;
        return -1;
    }
    *cosi = sqrtl(disc) / r;
    return -b - sqrtl(disc);
}

/* The chapter's section 15.1 code, literally. */
static void ref_sphere_uv(v3l x, v3l c, ld r, ld *u, ld *v)
{
    ld theta = atan2l(-(x.z - c.z), x.x - c.x);
    ld phi = acosl(-(x.y - c.y) / r);
    *u = (theta + PI_L) / (2 * PI_L);
    *v = phi / PI_L;
}

/* ---- scene building -------------------------------------------------------- */

static uvt_camera make_camera(uvt_vec3 eye, uvt_vec3 at, uvt_real vfov, int w, int h)
{
    uvt_camera c;
    c.eye = eye;
    c.look_at = at;
    c.up = uvt_v3(0, 1, 0);
    c.vfov_deg = vfov;
    c.width = w;
    c.height = h;
    return c;
}

static void scene_empty(uvt_scene *s)
{
    memset(s, 0, sizeof *s);
    s->camera = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 60, 32, 24);
}

static uvt_material material(uvt_real r, uvt_real g, uvt_real b)
{
    uvt_material m;
    memset(&m, 0, sizeof m);
    m.color = uvt_v3(r, g, b);
    m.texture = -1;
    m.sampler.filter = UVT_FILTER_NEAREST;
    m.sampler.wrap_u = m.sampler.wrap_v = UVT_WRAP_REPEAT;
    m.specular = 0;
    m.shininess = 32;
    return m;
}

static uvt_status render(const uvt_renderer *r, const uvt_camera *cam, uvt_aov aov, int spp,
                         int threads, uvt_image *out)
{
    uvt_render_options opt;
    uvt_render_options_init(&opt);
    opt.aov = aov;
    opt.spp = spp;
    opt.threads = threads;
    return uvt_render(r, cam, &opt, out);
}

static bool image_finite(const uvt_image *img)
{
    size_t i, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    for (i = 0; i < n; i++)
        if (!(img->data[i] - img->data[i] == 0)) return false;
    return true;
}

/* ---- tests ------------------------------------------------------------------ */

static void test_names_options(void)
{
    uvt_render_options opt;
    uvt_aov a = UVT_AOV_COLOR;
    int i;
    memset(&opt, 0x55, sizeof opt);
    uvt_render_options_init(&opt);
    CHECK_INT(opt.spp, 1);
    CHECK_INT(opt.threads, 0);
    CHECK_INT(opt.aov, UVT_AOV_COLOR);
    CHECK(opt.progress == NULL && opt.cancelled == NULL && opt.progress_user == NULL);
    CHECK(opt.cancel_user == NULL);
    CHECK_STR(uvt_aov_name(UVT_AOV_COLOR), "color");
    CHECK_STR(uvt_aov_name(UVT_AOV_UV), "uv");
    CHECK_STR(uvt_aov_name(UVT_AOV_NORMAL), "normal");
    CHECK_STR(uvt_aov_name(UVT_AOV_DEPTH), "depth");
    CHECK_STR(uvt_aov_name(UVT_AOV_BARYCENTRIC), "barycentric");
    CHECK_STR(uvt_aov_name(UVT_AOV_LOD), "lod");
    CHECK_STR(uvt_aov_name((uvt_aov)99), "unknown");
    CHECK_STR(uvt_aov_name((uvt_aov)6), "unknown");
    for (i = 0; i <= (int)UVT_AOV_LOD; i++) {
        CHECK(uvt_aov_parse(uvt_aov_name((uvt_aov)i), &a));
        CHECK_INT(a, i);
    }
    a = UVT_AOV_DEPTH;
    CHECK(!uvt_aov_parse("UV", &a));
    CHECK(!uvt_aov_parse("", &a));
    CHECK(!uvt_aov_parse(NULL, &a));
    CHECK_INT(a, UVT_AOV_DEPTH);
}

/* The worked numbers of camera.h, and the degenerate cameras. */
static void test_camera(void)
{
    uvt_camera c = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 90, 200, 100);
    uvt_ray r;
    ld s6 = 1 / sqrtl(6);
    int i;
    double worst = 0;

    r = uvt_camera_ray(&c, 100, 50);
    CHECK_NEAR(r.dir.x, 0, 2 * EPS);
    CHECK_NEAR(r.dir.y, 0, 2 * EPS);
    CHECK_NEAR(r.dir.z, -1, 2 * EPS);
    CHECK(r.origin.x == 0 && r.origin.y == 0 && r.origin.z == 0);
    r = uvt_camera_ray(&c, 0, 0);
    CHECK_NEAR(r.dir.x, (double)(-2 * s6), 8 * EPS);
    CHECK_NEAR(r.dir.y, (double)s6, 8 * EPS);
    CHECK_NEAR(r.dir.z, (double)-s6, 8 * EPS);
    r = uvt_camera_ray(&c, 200, 100);
    CHECK_NEAR(r.dir.x, (double)(2 * s6), 8 * EPS);
    CHECK_NEAR(r.dir.y, (double)-s6, 8 * EPS);
    CHECK_NEAR(r.dir.z, (double)-s6, 8 * EPS);
    r = uvt_camera_ray(&c, 150, 50); /* halfway to the right: 45 degrees */
    CHECK_NEAR(r.dir.x, (double)(1 / sqrtl(2)), 8 * EPS);
    CHECK_NEAR(r.dir.y, 0, 8 * EPS);
    CHECK_NEAR(r.dir.z, (double)(-1 / sqrtl(2)), 8 * EPS);

    /* A general camera against the long double reference. */
    c = make_camera(uvt_v3(1, 2, 3), uvt_v3(-2, (uvt_real)0.5, -1), 37, 64, 48);
    c.up = uvt_v3((uvt_real)0.1, 1, (uvt_real)0.2);
    for (i = 0; i < 1000; i++) {
        uvt_real px = (uvt_real)(rnd() * 64), py = (uvt_real)(rnd() * 48);
        v3l want = ref_dir(&c, px, py);
        r = uvt_camera_ray(&c, px, py);
        if (fabsl(r.dir.x - want.x) > worst) worst = (double)fabsl(r.dir.x - want.x);
        if (fabsl(r.dir.y - want.y) > worst) worst = (double)fabsl(r.dir.y - want.y);
        if (fabsl(r.dir.z - want.z) > worst) worst = (double)fabsl(r.dir.z - want.z);
    }
    printf("camera: worst direction error %.2f eps over 1000 rays\n", worst / EPS);
    CHECK(worst <= 16 * EPS);

    /* Degenerate: eye == look_at; up parallel; up zero; NaN vfov; 0 size. */
    {
        uvt_camera d[5];
        int k;
        d[0] = make_camera(uvt_v3(1, 1, 1), uvt_v3(1, 1, 1), 45, 10, 10);
        d[1] = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 5, 0), 45, 10, 10);
        d[2] = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 45, 10, 10);
        d[2].up = uvt_v3(0, 0, 0);
        d[3] = make_camera(uvt_v3(0, 0, 0), uvt_v3(1, 0, 0), (uvt_real)NAN, 10, 10);
        d[4] = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, -1, 0), 180, 0, -3);
        d[4].up = uvt_v3(0, -2, 0);
        for (k = 0; k < 5; k++) {
            uvt_vec3 dir;
            r = uvt_camera_ray(&d[k], 3, 7);
            dir = r.dir;
            CHECK(uvt_v3_is_finite(dir));
            CHECK_NEAR(uvt_v3_length(dir), 1, 4 * EPS);
        }
        /* eye == look_at looks down -z: the centre ray is <0 0 -1>. */
        r = uvt_camera_ray(&d[0], 5, 5);
        CHECK_NEAR(r.dir.z, -1, 2 * EPS);
        /* Looking straight up with up = +y: fallback up = -z, so the image's
         * top (py = 0) leans toward -z. */
        r = uvt_camera_ray(&d[1], 5, 0);
        CHECK(r.dir.z < 0);
        CHECK_NEAR(r.dir.x, 0, 2 * EPS);
        /* Non-finite pixel coordinates give the view direction. */
        r = uvt_camera_ray(&d[2], (uvt_real)NAN, 1);
        CHECK_NEAR(r.dir.z, -1, 2 * EPS);
    }
}

/* The uv AOV of a sphere, pixel by pixel, against the chapter's formula at
 * the long double hit point. Two cameras: frontal, and one that sees the
 * seam. */
static void test_sphere_uv(void)
{
    uvt_scene s;
    uvt_sphere_object so;
    uvt_material mat = material(1, 1, 1);
    uvt_renderer *r = NULL;
    uvt_camera cams[2];
    int k;

    scene_empty(&s);
    so.sphere.center = uvt_v3((uvt_real)0.2, (uvt_real)-0.1, -3);
    so.sphere.radius = 1;
    so.material = 0;
    s.spheres = &so;
    s.n_spheres = 1;
    s.materials = &mat;
    s.n_materials = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    cams[0] = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 60, 32, 24);
    cams[1] = make_camera(uvt_v3(-3, (uvt_real)1.5, -2), uvt_v3((uvt_real)0.2, (uvt_real)-0.1, -3), 50, 32, 24);
    for (k = 0; k < 2; k++) {
        uvt_image img;
        int x, y, checked = 0, bad = 0, misses_ok = 0;
        double worst_u = 0, worst_v = 0;
        CHECK_INT(render(r, &cams[k], UVT_AOV_UV, 1, 1, &img), UVT_OK);
        CHECK_INT(img.channels, 3);
        for (y = 0; y < img.height; y++)
            for (x = 0; x < img.width; x++) {
                const float *px = uvt_image_texel(&img, x, y);
                v3l o = LV(cams[k].eye), d = ref_dir(&cams[k], x + 0.5L, y + 0.5L), p;
                ld cosi, margin, t = ref_sphere(o, d, LV(so.sphere.center), 1, &cosi, &margin);
                ld u, v, sinphi, du, dv, tol_u, tol_v;
                if (t < 0) {
                    if (margin > 0.01L) {
                        misses_ok += px[0] == 0 && px[1] == 0 && px[2] == 0;
                        bad += !(px[0] == 0 && px[1] == 0 && px[2] == 0);
                    }
                    continue;
                }
                if (cosi < 0.2L) continue; /* near the silhouette */
                p = ladd(o, lscale(d, t));
                ref_sphere_uv(p, LV(so.sphere.center), 1, &u, &v);
                sinphi = sinl(v * PI_L);
                if (sinphi < 0.1L) continue; /* near a pole, u is ill-conditioned */
                du = fabsl(px[0] - u);
                if (du > 0.5L) du = 1 - du; /* across the seam */
                dv = fabsl(px[1] - v);
                /* The hit point is off by a few ulps; 1/cos for sliding along
                 * the surface, 1/(2 pi sin phi) from x to u. */
                tol_u = 64 * EPS / (cosi * sinphi) + FLT_STORE;
                tol_v = 64 * EPS / cosi + FLT_STORE;
                if (du > worst_u) worst_u = (double)du;
                if (dv > worst_v) worst_v = (double)dv;
                if (du > tol_u || dv > tol_v || px[2] != 0) {
                    if (bad < 3)
                        fprintf(stderr, "    pixel (%d, %d): uv (%.9g, %.9g), expected (%.9Lg, %.9Lg)\n", x,
                                y, px[0], px[1], u, v);
                    bad++;
                }
                checked++;
            }
        printf("sphere uv, camera %d: %d pixels checked, %d misses, worst |du| %.3g, |dv| %.3g "
               "(%.2f, %.2f float ulps of 1; tolerance 64 eps / (cos sin phi) + 1 float ulp)\n",
               k, checked, misses_ok, worst_u, worst_v, worst_u / FLT_STORE, worst_v / FLT_STORE);
        CHECK(checked > 100);
        CHECK(misses_ok > 50);
        CHECK_INT(bad, 0);
        uvt_image_free(&img);
    }
    uvt_renderer_free(r);
}

/* A textured quad (bilinear vt) and a triangle (barycentric vt): the uv AOV
 * against the long double plane hit, and the colour AOV against the texel
 * the uv selects (nearest filtering, ambient 1, no lights). */
static void test_face_uv(void)
{
    uvt_scene s;
    uvt_vec3 p[7];
    uvt_vec2 vt[7];
    uvt_face f[2];
    uvt_mesh m;
    uvt_material mat;
    uvt_texture tex;
    uvt_renderer *r = NULL;
    uvt_image img, col;
    int x, y, i, checked_q = 0, checked_t = 0, checked_c = 0, bad = 0;
    double worst = 0;
    static const float texels[4 * 3][3] = {
        {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1},
        {0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f}, {0.25f, 0.75f, 0}, {0.75f, 0, 0.25f}, {1, 1, 1}};

    /* The quad: the square [-1, 1]^2 at z = -2, so alpha = (x + 1) / 2 and
     * beta = (y + 1) / 2 exactly; vt not a parallelogram (truly bilinear). */
    p[0] = uvt_v3(-1, -1, -2);
    p[1] = uvt_v3(1, -1, -2);
    p[2] = uvt_v3(1, 1, -2);
    p[3] = uvt_v3(-1, 1, -2);
    vt[0] = uvt_v2((uvt_real)0.1, (uvt_real)0.2);
    vt[1] = uvt_v2((uvt_real)0.9, (uvt_real)0.1);
    vt[2] = uvt_v2((uvt_real)0.8, (uvt_real)0.95);
    vt[3] = uvt_v2((uvt_real)0.2, (uvt_real)0.85);
    /* The triangle, tilted, in front of the quad's lower-left part. */
    p[4] = uvt_v3((uvt_real)-1.1, (uvt_real)-0.8, (uvt_real)-1.5);
    p[5] = uvt_v3((uvt_real)-0.2, (uvt_real)-0.9, (uvt_real)-1.7);
    p[6] = uvt_v3((uvt_real)-0.6, (uvt_real)-0.1, (uvt_real)-1.6);
    vt[4] = uvt_v2(0, 0);
    vt[5] = uvt_v2((uvt_real)0.7, (uvt_real)0.1);
    vt[6] = uvt_v2((uvt_real)0.3, (uvt_real)0.9);
    memset(f, 0, sizeof f);
    f[0].n = 4;
    f[1].n = 3;
    for (i = 0; i < 4; i++) f[0].v[i] = f[0].vt[i] = i;
    for (i = 0; i < 3; i++) f[1].v[i] = f[1].vt[i] = 4 + i;
    f[0].vn[0] = f[1].vn[0] = -1;
    f[1].v[3] = f[1].vt[3] = 0;
    memset(&m, 0, sizeof m);
    m.positions = p;
    m.n_positions = 7;
    m.uvs = vt;
    m.n_uvs = 7;
    m.faces = f;
    m.n_faces = 2;
    m.material = 0;

    CHECK_INT(uvt_image_new(&tex.image, 4, 3, 3), UVT_OK);
    for (y = 0; y < 3; y++)
        for (x = 0; x < 4; x++)
            uvt_image_set(&tex.image, x, y, uvt_rgba(texels[y * 4 + x][0], texels[y * 4 + x][1], texels[y * 4 + x][2], 1));
    tex.path = NULL;
    mat = material(1, 1, 1);
    mat.texture = 0;

    scene_empty(&s);
    s.meshes = &m;
    s.n_meshes = 1;
    s.materials = &mat;
    s.n_materials = 1;
    s.textures = &tex;
    s.n_textures = 1;
    s.ambient = uvt_v3(1, 1, 1);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_UV, 1, 2, &img), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_COLOR, 1, 2, &col), UVT_OK);

    for (y = 0; y < img.height; y++)
        for (x = 0; x < img.width; x++) {
            const float *px = uvt_image_texel(&img, x, y), *pc = uvt_image_texel(&col, x, y);
            v3l o = LV(s.camera.eye), d = ref_dir(&s.camera, x + 0.5L, y + 0.5L);
            ld u = 0, v = 0, tt, st[3], tq, a, b;
            bool on_tri = false, on_quad = false;
            /* Triangle: plane hit, then sub-triangle areas. */
            {
                v3l a0 = LV(p[4]), a1 = LV(p[5]), a2 = LV(p[6]);
                v3l n = lcross(lsub(a1, a0), lsub(a2, a0)), x0;
                ld area2 = ldot(n, n);
                tt = ldot(n, lsub(a0, o)) / ldot(n, d);
                x0 = ladd(o, lscale(d, tt));
                st[0] = ldot(n, lcross(lsub(a1, x0), lsub(a2, x0))) / area2;
                st[1] = ldot(n, lcross(lsub(a2, x0), lsub(a0, x0))) / area2;
                st[2] = ldot(n, lcross(lsub(a0, x0), lsub(a1, x0))) / area2;
                if (tt > 0 && st[0] > 0.03L && st[1] > 0.03L && st[2] > 0.03L) on_tri = true;
                else if (st[0] > -0.03L && st[1] > -0.03L && st[2] > -0.03L) continue; /* edge */
            }
            tq = (-2 - o.z) / d.z;
            a = (o.x + tq * d.x + 1) / 2;
            b = (o.y + tq * d.y + 1) / 2;
            if (!on_tri) {
                if (a > 0.02L && a < 0.98L && b > 0.02L && b < 0.98L) on_quad = true;
                else continue;
            }
            if (on_tri) {
                u = st[0] * vt[4].x + st[1] * vt[5].x + st[2] * vt[6].x;
                v = st[0] * vt[4].y + st[1] * vt[5].y + st[2] * vt[6].y;
                checked_t++;
            } else if (on_quad) {
                u = (1 - a) * (1 - b) * vt[0].x + a * (1 - b) * vt[1].x + a * b * vt[2].x + (1 - a) * b * vt[3].x;
                v = (1 - a) * (1 - b) * vt[0].y + a * (1 - b) * vt[1].y + a * b * vt[2].y + (1 - a) * b * vt[3].y;
                checked_q++;
            }
            {
                ld err = fabsl(px[0] - u) > fabsl(px[1] - v) ? fabsl(px[0] - u) : fabsl(px[1] - v);
                if (err > worst) worst = (double)err;
                if (err > 64 * EPS + FLT_STORE) {
                    if (bad < 3)
                        fprintf(stderr, "    pixel (%d, %d) on %s: uv (%.9g, %.9g), expected (%.9Lg, %.9Lg)\n",
                                x, y, on_tri ? "triangle" : "quad", px[0], px[1], u, v);
                    bad++;
                }
            }
            /* Colour: the nearest texel, unless the uv is near a texel border. */
            {
                /* column floor(u W), row floor(v H) from the bottom = stored row H - 1 - it */
                ld tx = u * 4, ty = v * 3;
                int ix = (int)floorl(tx), iy = 2 - (int)floorl(ty);
                if (fabsl(tx - floorl(tx + 0.5L)) > 1e-3L && fabsl(ty - floorl(ty + 0.5L)) > 1e-3L) {
                    const float *want = texels[iy * 4 + ix];
                    checked_c++;
                    if (pc[0] != want[0] || pc[1] != want[1] || pc[2] != want[2]) {
                        if (bad < 3)
                            fprintf(stderr, "    pixel (%d, %d): colour (%g %g %g), texel (%d, %d) is (%g %g %g)\n",
                                    x, y, pc[0], pc[1], pc[2], ix, iy, want[0], want[1], want[2]);
                        bad++;
                    }
                }
            }
        }
    printf("face uv: %d quad and %d triangle pixels, worst uv error %.3g (%.2f float ulps of 1; "
           "tolerance 64 eps + 1 float ulp), %d texel colours checked\n",
           checked_q, checked_t, worst, worst / FLT_STORE, checked_c);
    CHECK(checked_q > 100);
    CHECK(checked_t > 10);
    CHECK(checked_c > 100);
    CHECK_INT(bad, 0);

    /* uvt_renderer_intersect's uv on faces without vt: (t, w) and (alpha,
     * beta). */
    uvt_image_free(&img);
    uvt_image_free(&col);
    uvt_renderer_free(r);
    f[0].vt[0] = f[1].vt[0] = -1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    {
        uvt_intersection h;
        /* Quad at alpha = 0.75, beta = 0.25: x = 0.5, y = -0.5. */
        CHECK(uvt_renderer_intersect(r, uvt_ray_make(uvt_v3((uvt_real)0.5, (uvt_real)-0.5, 0), uvt_v3(0, 0, -1)),
                                     0, UVT_REAL_MAX, &h));
        CHECK_INT(h.kind, UVT_KIND_QUAD);
        CHECK_INT(h.face, 0);
        CHECK_NEAR(h.uv.x, 0.75, 8 * EPS);
        CHECK_NEAR(h.uv.y, 0.25, 8 * EPS);
        CHECK_NEAR(h.hit.t, 2, 8 * EPS);
        CHECK_NEAR(h.shading_normal.z, 1, 8 * EPS);
        /* Triangle centroid: (s, t, w) = 1/3 each, uv = (t, w). */
        {
            uvt_vec3 cen = uvt_v3_scale(uvt_v3_add(p[4], uvt_v3_add(p[5], p[6])), (uvt_real)(1.0 / 3));
            uvt_vec3 o = uvt_v3(0, 0, 0);
            CHECK(uvt_renderer_intersect(r, uvt_ray_make(o, cen), 0, UVT_REAL_MAX, &h));
            CHECK_INT(h.kind, UVT_KIND_TRIANGLE);
            CHECK_INT(h.face, 1);
            CHECK_INT(h.primitive, 1);
            CHECK_NEAR(h.uv.x, 1.0 / 3, 16 * EPS);
            CHECK_NEAR(h.uv.y, 1.0 / 3, 16 * EPS);
        }
    }
    uvt_renderer_free(r);
    uvt_image_free(&tex.image);
}

/* The sphere of the Lambert / AOV tests: centre <0 0 -3>, radius 1, seen
 * from the origin; 33 x 25 pixels so pixel (16, 12) looks straight down -z
 * and hits <0 0 -2> with normal <0 0 1>. */
static void lambert_scene(uvt_scene *s, uvt_sphere_object *so, uvt_material *mat, uvt_light *lights)
{
    scene_empty(s);
    s->camera = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 60, 33, 25);
    so->sphere.center = uvt_v3(0, 0, -3);
    so->sphere.radius = 1;
    so->material = 0;
    *mat = material((uvt_real)0.5, (uvt_real)0.7, (uvt_real)0.9);
    s->spheres = so;
    s->n_spheres = 1;
    s->materials = mat;
    s->n_materials = 1;
    s->ambient = uvt_v3((uvt_real)0.1, (uvt_real)0.1, (uvt_real)0.1);
    s->background = uvt_v3((uvt_real)0.25, (uvt_real)0.5, (uvt_real)0.75);
    memset(&lights[0], 0, sizeof lights[0]);
    lights[0].kind = UVT_LIGHT_DIRECTIONAL;
    lights[0].direction = uvt_v3(1, -1, -1); /* travels right, down, away */
    lights[0].color = uvt_v3(1, 1, 1);
    s->lights = lights;
    s->n_lights = 1;
}

static void test_lambert(void)
{
    uvt_scene s;
    uvt_sphere_object so;
    uvt_material mat;
    uvt_light lights[2];
    uvt_renderer *r = NULL;
    uvt_image img;
    const float *px;
    int x, y, checked = 0, bad = 0;
    double worst = 0, c3 = 1 / sqrt(3.0);

    lambert_scene(&s, &so, &mat, lights);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_COLOR, 1, 1, &img), UVT_OK);
    /* Centre: n = <0 0 1>, l = <-1 1 1> / sqrt 3, cos = 1 / sqrt 3. */
    px = uvt_image_texel(&img, 16, 12);
    CHECK_NEAR(px[0], 0.5 * (0.1 + c3), 16 * EPS + FLT_STORE);
    CHECK_NEAR(px[1], 0.7 * (0.1 + c3), 16 * EPS + FLT_STORE);
    CHECK_NEAR(px[2], 0.9 * (0.1 + c3), 16 * EPS + FLT_STORE);
    /* Corner: background. */
    px = uvt_image_texel(&img, 0, 0);
    CHECK(px[0] == 0.25f && px[1] == 0.5f && px[2] == 0.75f);
    /* Every clearly-hit pixel: ambient + max(0, n . l), with n from the long
     * double hit point. No self-shadowing on the lit side (acne). */
    for (y = 0; y < img.height; y++)
        for (x = 0; x < img.width; x++) {
            v3l o = L3(0, 0, 0), d = ref_dir(&s.camera, x + 0.5L, y + 0.5L), n, l = lnorm(L3(-1, 1, 1));
            ld cosi, margin, t = ref_sphere(o, d, L3(0, 0, -3), 1, &cosi, &margin), ndl, want, err;
            if (t < 0 || cosi < 0.2L) continue;
            n = lsub(ladd(o, lscale(d, t)), L3(0, 0, -3));
            ndl = ldot(n, l);
            if (fabsl(ndl) < 0.01L) continue; /* the terminator */
            want = 0.5L * (0.1L + (ndl > 0 ? ndl : 0));
            px = uvt_image_texel(&img, x, y);
            err = fabsl(px[0] - want);
            if (err > worst) worst = (double)err;
            if (err > 64 * EPS / cosi + FLT_STORE) bad++;
            checked++;
        }
    printf("lambert: %d sphere pixels, worst error %.3g (%.2f float ulps of 1)\n", checked, worst,
           worst / FLT_STORE);
    CHECK(checked > 150);
    CHECK_INT(bad, 0);
    uvt_image_free(&img);

    /* AOVs at the centre pixel. */
    CHECK_INT(render(r, &s.camera, UVT_AOV_DEPTH, 1, 1, &img), UVT_OK);
    CHECK_NEAR(uvt_image_texel(&img, 16, 12)[0], 2, 8 * EPS + 2 * FLT_STORE);
    CHECK(uvt_image_texel(&img, 0, 0)[0] == 0);
    uvt_image_free(&img);
    CHECK_INT(render(r, &s.camera, UVT_AOV_NORMAL, 1, 1, &img), UVT_OK);
    px = uvt_image_texel(&img, 16, 12);
    CHECK_NEAR(px[0], 0.5, 8 * EPS + FLT_STORE);
    CHECK_NEAR(px[1], 0.5, 8 * EPS + FLT_STORE);
    CHECK_NEAR(px[2], 1, 8 * EPS + FLT_STORE);
    uvt_image_free(&img);
    CHECK_INT(render(r, &s.camera, UVT_AOV_BARYCENTRIC, 1, 1, &img), UVT_OK);
    px = uvt_image_texel(&img, 16, 12);
    CHECK(px[0] == 0 && px[1] == 0 && px[2] == 0); /* spheres are black */
    uvt_image_free(&img);
    uvt_renderer_free(r);

    /* A point light at the eye, colour 4: d = 2, 4 / d^2 = 1, cos = 1, and
     * Blinn-Phong with h = <0 0 1>: + specular. */
    memset(&lights[0], 0, sizeof lights[0]);
    lights[0].kind = UVT_LIGHT_POINT;
    lights[0].position = uvt_v3(0, 0, 0);
    lights[0].color = uvt_v3(4, 4, 4);
    mat.specular = (uvt_real)0.25;
    mat.shininess = 10;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    {
        uvt_vec3 c = uvt_render_pixel(r, &s.camera, NULL, 16, 12);
        CHECK_NEAR(c.x, 0.5 * 1.1 + 0.25, 16 * EPS + FLT_STORE);
        CHECK_NEAR(c.y, 0.7 * 1.1 + 0.25, 16 * EPS + FLT_STORE);
        CHECK_NEAR(c.z, 0.9 * 1.1 + 0.25, 16 * EPS + FLT_STORE);
    }
    /* Two lights add. */
    lights[1] = lights[0];
    s.n_lights = 2;
    {
        uvt_vec3 c = uvt_render_pixel(r, &s.camera, NULL, 16, 12);
        CHECK_NEAR(c.x, 0.5 * 2.1 + 0.5, 32 * EPS + FLT_STORE);
    }
    /* From inside the sphere (two-sided): the eye at the centre sees the
     * inside, normal flipped toward it, the point light at the eye: d = 1,
     * radiance 4, cos 1. */
    s.n_lights = 1;
    {
        uvt_vec3 c = uvt_renderer_shade_ray(r, uvt_ray_make(uvt_v3(0, 0, -3), uvt_v3(0, 0, -1)), UVT_AOV_COLOR);
        uvt_vec3 n = uvt_renderer_shade_ray(r, uvt_ray_make(uvt_v3(0, 0, -3), uvt_v3(0, 0, -1)), UVT_AOV_NORMAL);
        lights[0].position = uvt_v3(0, 0, -3);
        c = uvt_renderer_shade_ray(r, uvt_ray_make(uvt_v3(0, 0, -3), uvt_v3(0, 0, -1)), UVT_AOV_COLOR);
        CHECK_NEAR(c.x, 0.5 * 0.1 + 0.5 * 4 + 0.25 * 4, 32 * EPS);
        CHECK_NEAR(n.z, 0, 8 * EPS); /* AOV normal not flipped: outward <0 0 -1> -> 0 */
    }
    uvt_renderer_free(r);
}

/* Shadows: a sphere between a directional light and a floor; no acne on the
 * lit floor; no light leaking through the floor from a light below it;
 * 1/d^2 for a point light. */
static void test_shadow(void)
{
    uvt_scene s;
    uvt_sphere_object so;
    uvt_material mats[2];
    uvt_light light;
    uvt_vec3 fp[4];
    uvt_face face;
    uvt_mesh floor_mesh;
    uvt_renderer *r = NULL;
    int i, k, in_shadow = 0, lit = 0, bad = 0;
    const uvt_vec3 eye = uvt_v3(0, 2, 0);
    const ld c45 = sqrtl(0.5L);

    scene_empty(&s);
    fp[0] = uvt_v3(-10, -1, 2);
    fp[1] = uvt_v3(10, -1, 2);
    fp[2] = uvt_v3(10, -1, -20);
    fp[3] = uvt_v3(-10, -1, -20);
    memset(&face, 0, sizeof face);
    face.n = 4;
    for (k = 0; k < 4; k++) face.v[k] = k;
    face.vt[0] = face.vn[0] = -1;
    memset(&floor_mesh, 0, sizeof floor_mesh);
    floor_mesh.positions = fp;
    floor_mesh.n_positions = 4;
    floor_mesh.faces = &face;
    floor_mesh.n_faces = 1;
    floor_mesh.material = 1;
    so.sphere.center = uvt_v3(0, 0, -4);
    so.sphere.radius = (uvt_real)0.5;
    so.material = 0;
    mats[0] = material(1, 1, 1);
    mats[1] = material((uvt_real)0.6, (uvt_real)0.6, (uvt_real)0.6);
    memset(&light, 0, sizeof light);
    light.kind = UVT_LIGHT_DIRECTIONAL;
    light.direction = uvt_v3(1, -1, 0);
    light.color = uvt_v3(1, 1, 1);
    s.spheres = &so;
    s.n_spheres = 1;
    s.meshes = &floor_mesh;
    s.n_meshes = 1;
    s.materials = mats;
    s.n_materials = 2;
    s.lights = &light;
    s.n_lights = 1;
    s.ambient = uvt_v3((uvt_real)0.2, (uvt_real)0.2, (uvt_real)0.2);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);

    for (i = 0; i < 4000; i++) {
        /* A floor point; where is it relative to the shadow? The line from it
         * toward the light, l = <-1 1 0> / sqrt 2, passes the centre at
         * distance dist. */
        ld fx = -3 + 6 * rnd(), fz = -8 + 7 * rnd();
        v3l f = L3(fx, -1, fz), l = lnorm(L3(-1, 1, 0)), rel = lsub(L3(0, 0, -4), f), perp, v, e = LV(eye);
        ld dist, want, vd;
        uvt_vec3 got;
        perp = lsub(rel, lscale(l, ldot(rel, l)));
        dist = sqrtl(ldot(perp, perp));
        /* Skip floor points hidden from the eye by the sphere. */
        v = lnorm(lsub(f, e));
        rel = lsub(L3(0, 0, -4), e);
        vd = sqrtl(ldot(lsub(rel, lscale(v, ldot(rel, v))), lsub(rel, lscale(v, ldot(rel, v)))));
        if (vd < 0.52L) continue;
        if (fabsl(dist - 0.5L) < 0.02L) continue; /* the shadow's edge */
        want = dist < 0.5L ? 0.6L * 0.2L : 0.6L * (0.2L + c45);
        got = uvt_renderer_shade_ray(r, uvt_ray_make(eye, uvt_v3_sub(uvt_v3((uvt_real)fx, -1, (uvt_real)fz), eye)),
                             UVT_AOV_COLOR);
        if (dist < 0.5L) in_shadow++;
        else lit++;
        if (fabsl(got.x - want) > 64 * EPS) {
            if (bad < 3)
                fprintf(stderr, "    floor (%.4Lf, %.4Lf): %.9g, expected %.9Lg (%s)\n", fx, fz,
                        (double)got.x, want, dist < 0.5L ? "shadow" : "lit");
            bad++;
        }
    }
    printf("shadow: %d floor points in the umbra, %d lit, %d wrong\n", in_shadow, lit, bad);
    CHECK(in_shadow > 50);
    CHECK(lit > 1000);
    CHECK_INT(bad, 0);

    /* The lit half of the sphere is not shadowed by itself. */
    bad = 0;
    for (i = 0; i < 2000; i++) {
        /* A point on the sphere facing both the eye and the light. */
        v3l n = lnorm(L3(2 * rnd() - 1, 2 * rnd() - 1, 2 * rnd() - 1)), l = lnorm(L3(-1, 1, 0));
        v3l pt = ladd(L3(0, 0, -4), lscale(n, 0.5L)), e = LV(eye);
        ld ndl = ldot(n, l), ndv = ldot(n, lnorm(lsub(e, pt))), want;
        uvt_vec3 got;
        if (ndl < 0.05L || ndv < 0.2L) continue;
        want = 0.2L + ndl;
        got = uvt_renderer_shade_ray(r, uvt_ray_make(eye, uvt_v3_sub(uvt_v3((uvt_real)pt.x, (uvt_real)pt.y, (uvt_real)pt.z), eye)),
                             UVT_AOV_COLOR);
        if (fabsl(got.x - want) > 256 * EPS) bad++;
    }
    CHECK_INT(bad, 0);
    uvt_renderer_free(r);

    /* Without the sphere: a point light below the floor leaks nothing; one
     * above gives 1/d^2. */
    s.n_spheres = 0;
    light.kind = UVT_LIGHT_POINT;
    light.position = uvt_v3(0, -3, -4);
    light.color = uvt_v3(4, 4, 4);
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    {
        uvt_vec3 got = uvt_renderer_shade_ray(r, uvt_ray_make(eye, uvt_v3(0, -3, -4)), UVT_AOV_COLOR);
        CHECK_NEAR(got.x, 0.6 * 0.2, 4 * EPS);
        light.position = uvt_v3(0, 1, -4); /* 2 above the floor point (0, -1, -4) */
        got = uvt_renderer_shade_ray(r, uvt_ray_make(eye, uvt_v3(0, -3, -4)), UVT_AOV_COLOR);
        CHECK_NEAR(got.x, 0.6 * (0.2 + 1), 16 * EPS);
        /* Seen from below, the floor is two-sided: flipped normal, the light
         * above is on the far side -> ambient only. */
        got = uvt_renderer_shade_ray(r, uvt_ray_make(uvt_v3(0, -2, -4), uvt_v3(0, 1, 0)), UVT_AOV_COLOR);
        CHECK_NEAR(got.x, 0.6 * 0.2, 4 * EPS);
    }
    uvt_renderer_free(r);
}

/* A scene with everything, for the thread, spp and NaN tests. */
typedef struct big_scene {
    uvt_scene s;
    uvt_sphere_object so[3];
    uvt_material mats[3];
    uvt_light lights[2];
    uvt_texture tex;
    uvt_vec3 p[9];
    uvt_vec2 vt[9];
    uvt_vec3 vn[9];
    uvt_face f[3];
    uvt_mesh m;
} big_scene;

static void make_big(big_scene *b)
{
    int i, x, y;
    scene_empty(&b->s);
    b->s.camera = make_camera(uvt_v3(0, (uvt_real)0.5, 1), uvt_v3(0, 0, -3), 60, 70, 50);
    for (i = 0; i < 3; i++) {
        b->so[i].sphere.center = uvt_v3((uvt_real)(i - 1) * (uvt_real)1.1, 0, -3);
        b->so[i].sphere.radius = (uvt_real)0.5;
        b->so[i].material = i;
    }
    b->mats[0] = material(1, 1, 1);
    b->mats[0].texture = 0;
    b->mats[0].sampler.filter = UVT_FILTER_BILINEAR;
    b->mats[1] = material((uvt_real)0.9, (uvt_real)0.3, (uvt_real)0.2);
    b->mats[1].specular = (uvt_real)0.5;
    b->mats[1].shininess = 20;
    b->mats[2] = material((uvt_real)0.2, (uvt_real)0.8, (uvt_real)0.3);
    uvt_image_new(&b->tex.image, 8, 8, 3);
    for (y = 0; y < 8; y++)
        for (x = 0; x < 8; x++)
            uvt_image_set(&b->tex.image, x, y, (x + y) % 2 ? uvt_rgba(1, 1, 1, 1) : uvt_rgba(0.1f, 0.2f, 0.8f, 1));
    b->tex.path = NULL;
    /* A floor quad (with vt, texture 0 via material 0) and two triangles
     * with per-vertex normals. */
    b->p[0] = uvt_v3(-4, (uvt_real)-0.5, 0);
    b->p[1] = uvt_v3(4, (uvt_real)-0.5, 0);
    b->p[2] = uvt_v3(4, (uvt_real)-0.5, -8);
    b->p[3] = uvt_v3(-4, (uvt_real)-0.5, -8);
    b->vt[0] = uvt_v2(0, 0);
    b->vt[1] = uvt_v2(4, 0);
    b->vt[2] = uvt_v2(4, 4);
    b->vt[3] = uvt_v2(0, 4);
    b->p[4] = uvt_v3((uvt_real)-1.5, (uvt_real)0.6, (uvt_real)-2.5);
    b->p[5] = uvt_v3((uvt_real)-0.5, (uvt_real)0.7, (uvt_real)-2.8);
    b->p[6] = uvt_v3((uvt_real)-1.0, (uvt_real)1.3, (uvt_real)-2.6);
    b->p[7] = uvt_v3((uvt_real)0.2, (uvt_real)1.2, (uvt_real)-2.4);
    for (i = 0; i < 9; i++) b->vn[i] = uvt_v3_normalize(uvt_v3((uvt_real)(i % 3) * (uvt_real)0.2, (uvt_real)0.3, 1));
    memset(b->f, 0, sizeof b->f);
    b->f[0].n = 4;
    for (i = 0; i < 4; i++) b->f[0].v[i] = b->f[0].vt[i] = i;
    b->f[0].vn[0] = -1;
    b->f[1].n = 3;
    b->f[1].v[0] = 4;
    b->f[1].v[1] = 5;
    b->f[1].v[2] = 6;
    b->f[1].vt[0] = -1;
    b->f[1].vn[0] = 0;
    b->f[1].vn[1] = 1;
    b->f[1].vn[2] = 2;
    b->f[2].n = 3;
    b->f[2].v[0] = 5;
    b->f[2].v[1] = 7;
    b->f[2].v[2] = 6;
    b->f[2].vt[0] = b->f[2].vn[0] = -1;
    memset(&b->m, 0, sizeof b->m);
    b->m.positions = b->p;
    b->m.n_positions = 8;
    b->m.uvs = b->vt;
    b->m.n_uvs = 4;
    b->m.normals = b->vn;
    b->m.n_normals = 9;
    b->m.faces = b->f;
    b->m.n_faces = 3;
    b->m.material = 0;
    memset(b->lights, 0, sizeof b->lights);
    b->lights[0].kind = UVT_LIGHT_DIRECTIONAL;
    b->lights[0].direction = uvt_v3(-1, -2, -1);
    b->lights[0].color = uvt_v3((uvt_real)0.8, (uvt_real)0.8, (uvt_real)0.8);
    b->lights[1].kind = UVT_LIGHT_POINT;
    b->lights[1].position = uvt_v3(2, 3, 0);
    b->lights[1].color = uvt_v3(10, 9, 8);
    b->s.spheres = b->so;
    b->s.n_spheres = 3;
    b->s.materials = b->mats;
    b->s.n_materials = 3;
    b->s.textures = &b->tex;
    b->s.n_textures = 1;
    b->s.meshes = &b->m;
    b->s.n_meshes = 1;
    b->s.lights = b->lights;
    b->s.n_lights = 2;
    b->s.ambient = uvt_v3((uvt_real)0.05, (uvt_real)0.05, (uvt_real)0.05);
    b->s.background = uvt_v3((uvt_real)0.1, (uvt_real)0.1, (uvt_real)0.2);
}

static bool same_image(const uvt_image *a, const uvt_image *b)
{
    return a->width == b->width && a->height == b->height && a->channels == b->channels &&
           memcmp(a->data, b->data, (size_t)a->width * (size_t)a->height * (size_t)a->channels * sizeof(float)) == 0;
}

static void test_threads_and_nan(void)
{
    static big_scene b;
    uvt_renderer *r = NULL;
    uvt_image ref, img;
    static const int counts[4] = {2, 3, 7, 0};
    int i, a;

    make_big(&b);
    CHECK_INT(uvt_renderer_new(&b.s, &r), UVT_OK);
    for (a = 0; a <= (int)UVT_AOV_LOD; a++) {
        int spp = a == 0 ? 4 : 2;
        CHECK_INT(render(r, &b.s.camera, (uvt_aov)a, spp, 1, &ref), UVT_OK);
        CHECK(image_finite(&ref));
        for (i = 0; i < 4; i++) {
            CHECK_INT(render(r, &b.s.camera, (uvt_aov)a, spp, counts[i], &img), UVT_OK);
            if (!same_image(&ref, &img)) fprintf(stderr, "    aov %s, %d threads differ\n", uvt_aov_name((uvt_aov)a), counts[i]);
            CHECK(same_image(&ref, &img));
            uvt_image_free(&img);
        }
        /* uvt_render_pixel gives what uvt_render writes. */
        {
            uvt_render_options opt;
            uvt_vec3 c;
            uvt_render_options_init(&opt);
            opt.aov = (uvt_aov)a;
            opt.spp = spp;
            c = uvt_render_pixel(r, &b.s.camera, &opt, 37, 29);
            CHECK(c.x == uvt_image_texel(&ref, 37, 29)[0] && c.y == uvt_image_texel(&ref, 37, 29)[1] &&
                  c.z == uvt_image_texel(&ref, 37, 29)[2]);
        }
        uvt_image_free(&ref);
    }
    /* Degenerate cameras, odd sizes, many samples: still no NaN. */
    {
        uvt_camera cams[3];
        cams[0] = make_camera(uvt_v3(0, 0, -3), uvt_v3(0, 0, -3), 45, 9, 7);
        cams[1] = make_camera(uvt_v3(0, 5, -3), uvt_v3(0, 0, -3), 45, 1, 1);
        cams[2] = make_camera(uvt_v3(0, 0, 1), uvt_v3(0, 0, 0), 179, 40, 3);
        for (i = 0; i < 3; i++)
            for (a = 0; a <= (int)UVT_AOV_LOD; a++) {
                CHECK_INT(render(r, &cams[i], (uvt_aov)a, 5, 2, &img), UVT_OK);
                CHECK(image_finite(&img));
                uvt_image_free(&img);
            }
    }
    uvt_renderer_free(r);
    uvt_image_free(&b.tex.image);
}

/* spp 4 vs spp 1 with flat colours (ambient only): identical except on
 * pixels the silhouette crosses, where spp 4 lies between the two colours. */
static void test_spp(void)
{
    uvt_scene s;
    uvt_sphere_object so;
    uvt_material mat;
    uvt_light lights[1];
    uvt_renderer *r = NULL;
    uvt_image one, four, nine;
    int x, y, edge = 0, edge_differ = 0, bad = 0, interior = 0;

    lambert_scene(&s, &so, &mat, lights);
    s.n_lights = 0;
    s.ambient = uvt_v3(1, 1, 1); /* colour = albedo exactly */
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_COLOR, 1, 1, &one), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_COLOR, 4, 3, &four), UVT_OK);
    CHECK_INT(render(r, &s.camera, UVT_AOV_COLOR, 9, 2, &nine), UVT_OK);
    for (y = 0; y < one.height; y++)
        for (x = 0; x < one.width; x++) {
            int i, j, hits = 0;
            bool near_edge = false;
            const float *a = uvt_image_texel(&one, x, y), *b = uvt_image_texel(&four, x, y),
                        *c = uvt_image_texel(&nine, x, y);
            for (j = 0; j <= 2; j++)
                for (i = 0; i <= 2; i++) {
                    ld cosi, margin;
                    v3l d = ref_dir(&s.camera, x + 0.5L * i, y + 0.5L * j);
                    if (ref_sphere(L3(0, 0, 0), d, L3(0, 0, -3), 1, &cosi, &margin) > 0) hits++;
                    if (fabsl(margin) < 0.01L) near_edge = true;
                }
            if (hits != 0 && hits != 9) near_edge = true;
            if (near_edge) {
                edge++;
                if (memcmp(a, b, 3 * sizeof(float)) != 0) edge_differ++;
                for (i = 0; i < 3; i++) {
                    float lo = i == 0 ? 0.25f : i == 1 ? 0.5f : 0.75f, hi = i == 0 ? 0.5f : i == 1 ? 0.7f : 0.9f;
                    if (lo > hi) {
                        float t = lo;
                        lo = hi;
                        hi = t;
                    }
                    if (!(b[i] >= lo - 1e-6f && b[i] <= hi + 1e-6f)) bad++;
                    if (!(c[i] >= lo - 1e-6f && c[i] <= hi + 1e-6f)) bad++;
                }
            } else {
                interior++;
                if (memcmp(a, b, 3 * sizeof(float)) != 0 || memcmp(a, c, 3 * sizeof(float)) != 0) {
                    if (bad < 3) fprintf(stderr, "    pixel (%d, %d) away from the edge differs\n", x, y);
                    bad++;
                }
            }
        }
    printf("spp: %d edge pixels (%d changed by spp 4), %d pixels away from edges identical\n", edge,
           edge_differ, interior);
    CHECK(edge_differ > 10);
    CHECK(interior > 500);
    CHECK_INT(bad, 0);
    uvt_image_free(&one);
    uvt_image_free(&four);
    uvt_image_free(&nine);
    uvt_renderer_free(r);
}

typedef struct progress_log {
    int calls, last_done, total, monotonic, cancel_after;
    int cancel;
} progress_log;

static void on_progress(void *user, int done, int total)
{
    progress_log *log = (progress_log *)user;
    log->calls++;
    if (done != log->last_done + 1) log->monotonic = 0;
    log->last_done = done;
    log->total = total;
    if (log->cancel_after && done >= log->cancel_after) log->cancel = 1;
}

/* Called under the same mutex as on_progress (render.h), so log->cancel
 * needs no lock of its own. */
static bool log_cancelled(void *user) { return ((progress_log *)user)->cancel != 0; }

static bool always_cancelled(void *user)
{
    (*(int *)user)++;
    return true;
}

static void test_cancel_and_errors(void)
{
    static big_scene b;
    uvt_renderer *r = NULL;
    uvt_render_options opt;
    uvt_image img;
    progress_log log;
    int cancel_calls = 0;
    uvt_camera cam;

    make_big(&b);
    CHECK_INT(uvt_renderer_new(&b.s, &r), UVT_OK);
    cam = b.s.camera;
    cam.width = 100;
    cam.height = 70; /* 4 x 3 = 12 tiles */

    uvt_render_options_init(&opt);
    memset(&log, 0, sizeof log);
    log.monotonic = 1;
    opt.progress = on_progress;
    opt.progress_user = &log;
    opt.threads = 3;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_OK);
    CHECK_INT(log.calls, 12);
    CHECK_INT(log.last_done, 12);
    CHECK_INT(log.total, 12);
    CHECK_INT(log.monotonic, 1);
    uvt_image_free(&img);

    /* Cancelled before the start: each of the 3 workers asks once. */
    opt.cancelled = always_cancelled;
    opt.cancel_user = &cancel_calls;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_CANCELLED);
    CHECK(img.data == NULL && img.width == 0);
    CHECK(cancel_calls >= 1 && cancel_calls <= 3);
    /* Cancelled from the progress callback after 3 tiles. */
    memset(&log, 0, sizeof log);
    log.monotonic = 1;
    log.cancel_after = 3;
    opt.cancelled = log_cancelled;
    opt.cancel_user = &log;
    opt.threads = 2;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_CANCELLED);
    CHECK(img.data == NULL);
    CHECK(log.calls >= 3 && log.calls < 12);

    /* Arguments. */
    uvt_render_options_init(&opt);
    CHECK_INT(uvt_render(NULL, &cam, &opt, &img), UVT_ERR_ARG);
    CHECK_INT(uvt_render(r, NULL, &opt, &img), UVT_ERR_ARG);
    CHECK_INT(uvt_render(r, &cam, &opt, NULL), UVT_ERR_ARG);
    opt.spp = 0;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    opt.spp = UVT_RENDER_MAX_SPP + 1;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    opt.spp = 1;
    opt.threads = -1;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    opt.threads = 1;
    opt.aov = (uvt_aov)17;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    opt.aov = (uvt_aov)((int)UVT_AOV_LOD + 1);
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    opt.aov = UVT_AOV_COLOR;
    cam.width = 0;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_ARG);
    CHECK(img.data == NULL);
    cam.width = UVT_IMAGE_MAX_DIM + 1;
    CHECK_INT(uvt_render(r, &cam, &opt, &img), UVT_ERR_LIMIT);
    /* NULL options = defaults. */
    cam.width = 8;
    cam.height = 4;
    CHECK_INT(uvt_render(r, &cam, NULL, &img), UVT_OK);
    CHECK(img.width == 8 && img.height == 4 && img.channels == 3);
    uvt_image_free(&img);
    uvt_renderer_free(r);
    uvt_image_free(&b.tex.image);
}

/* ---- ties between spheres, and between a sphere and a face -------------- */
/* ORDER OF HITS (render.h): on exactly equal t the smaller global primitive
 * number wins, and spheres are numbered before faces. Two identical spheres
 * report bit-identical t, so the first (material 0, red) must win over the
 * second (material 1, green). The ray from the origin along -z meets the
 * sphere of centre (0, 0, -3), radius 1, at t = c / q = 8 / 4 = 2 exactly
 * (a = 1, beta = -3, c = 8, disc 1, q = 4), and the triangle in the plane
 * z = -2 at T / det = 2 det / det = 2 exactly (every sheared depth is 2, and
 * doubling commutes with rounding): the tangent triangle ties with the
 * sphere, which must win. Each is checked through uvt_renderer_intersect
 * and through uvt_render_pixel on a 1 x 1 camera, whose single ray is the
 * axis (ambient 1, no lights: the colour is the winner's albedo). */
static void test_ties(void)
{
    uvt_scene s;
    uvt_sphere_object so[2];
    uvt_material mats[3];
    uvt_vec3 pos[3];
    uvt_face f;
    uvt_mesh m;
    uvt_renderer *r = NULL;
    uvt_intersection sh;
    uvt_ray axis = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1));
    uvt_camera cam = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 60, 1, 1);
    uvt_render_options opt;
    uvt_vec3 c;
    uvt_sphere ball;
    int pass;

    ball.center = uvt_v3(0, 0, -3);
    ball.radius = 1;
    mats[0] = material(1, 0, 0);
    mats[1] = material(0, 1, 0);
    mats[2] = material(0, 0, 1);
    pos[0] = uvt_v3(-1, -1, -2);
    pos[1] = uvt_v3(1, -1, -2);
    pos[2] = uvt_v3(0, 1, -2);
    memset(&f, 0, sizeof f);
    f.n = 3;
    f.v[0] = 0;
    f.v[1] = 1;
    f.v[2] = 2;
    f.vt[0] = f.vn[0] = -1;
    memset(&m, 0, sizeof m);
    m.positions = pos;
    m.n_positions = 3;
    m.faces = &f;
    m.n_faces = 1;
    m.material = 2;
    uvt_render_options_init(&opt);
    opt.threads = 1;

    /* The two references: t = 2 for the sphere and for the triangle. */
    {
        uvt_hit h;
        uvt_triangle tri;
        tri.p[0] = pos[0];
        tri.p[1] = pos[1];
        tri.p[2] = pos[2];
        CHECK(uvt_sphere_hit(ball, axis, 0, UVT_REAL_MAX, &h) && h.t == 2);
        CHECK(uvt_triangle_hit(tri, axis, 0, UVT_REAL_MAX, &h) && h.t == 2);
    }

    /* pass 0: two identical spheres; pass 1: a sphere and the tangent
     * triangle; pass 2: both spheres and the triangle. */
    for (pass = 0; pass < 3; pass++) {
        scene_empty(&s);
        so[0].sphere = ball;
        so[0].material = 0;
        so[1] = so[0];
        so[1].material = 1;
        s.spheres = so;
        s.n_spheres = pass == 1 ? 1 : 2;
        s.materials = mats;
        s.n_materials = 3;
        s.ambient = uvt_v3(1, 1, 1);
        if (pass > 0) {
            s.meshes = &m;
            s.n_meshes = 1;
        }
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        if (!r) continue;
        CHECK(uvt_renderer_intersect(r, axis, 0, UVT_REAL_MAX, &sh));
        CHECK(sh.hit.t == 2);
        CHECK_INT(sh.kind, UVT_KIND_SPHERE);
        CHECK_INT(sh.object, 0);
        CHECK_INT(sh.primitive, 0);
        CHECK_INT(sh.material, 0);
        c = uvt_render_pixel(r, &cam, &opt, 0, 0);
        if (!(c.x == 1 && c.y == 0 && c.z == 0)) {
            fprintf(stderr, "    tie pass %d: pixel (%g, %g, %g), expected the first sphere's red\n", pass,
                    (double)c.x, (double)c.y, (double)c.z);
            CHECK(!"the first sphere wins the tie");
        }
        /* From tmin = 2 on (open), neither the tie nor the triangle
         * counts: the sphere's far side at t = 4. */
        if (pass == 1) {
            CHECK(uvt_renderer_intersect(r, axis, 2, UVT_REAL_MAX, &sh) && sh.kind == UVT_KIND_SPHERE &&
                  sh.hit.t == 4); /* beyond the tie: the sphere's far side */
        }
        uvt_renderer_free(r);
        r = NULL;
    }
}

/* ---- the sample positions: one per stratum, in the documented order ----
 * render.h: spp = N > 1 uses gx x gy strata, gx = ceil(sqrt N),
 * gy = ceil(N / gx); sample k lies in stratum (k mod gx, k div gx),
 * jittered within it by a hash of (pixel x, pixel y, k) alone. The samples
 * themselves are not visible through the API, only the mean of a pixel, so
 * each stratum is probed on its own: a quad that covers exactly that
 * stratum of the pixel (its corners are the camera rays through the
 * stratum's corners, met with the plane z = -1; the pixel-to-plane map is
 * affine, so the quad is a rectangle and its (alpha, beta) are the sample's
 * fractions across the stratum), with vt = its corners' (alpha, beta).
 *   NORMAL AOV: each sample on the quad gives 0.5 in red, a miss 0, so the
 *     pixel's red is 0.5 count / N: the number of samples in the stratum;
 *   UV AOV: a lone sample gives (u, v) = its jitter (jx, jy) in [0, 1)^2,
 *     the pixel N times less.
 * The order is then checked through the jitter: it depends on (x, y, k)
 * only, not on N, so sample k must show the same (jx, jy) in its stratum
 * under every N > k; with another order (column-major, say) the strata of
 * sample k differ between N = 4 and N = 5 and the jitters do not match. */
static void stratum_probe(const uvt_camera *cam, int x, int y, int spp, int gx, int gy, int i, int j,
                          int *count, double *jx, double *jy)
{
    uvt_vec3 pos[4];
    uvt_vec2 vt[4];
    uvt_face f;
    uvt_mesh m;
    uvt_scene s;
    uvt_renderer *r = NULL;
    uvt_render_options opt;
    uvt_vec3 nrm, uv;
    int k;
    static const int cx[4] = {0, 1, 1, 0}, cy[4] = {0, 0, 1, 1};
    for (k = 0; k < 4; k++) {
        uvt_ray ray = uvt_camera_ray(cam, (uvt_real)x + (uvt_real)(i + cx[k]) / (uvt_real)gx,
                                     (uvt_real)y + (uvt_real)(j + cy[k]) / (uvt_real)gy);
        pos[k] = uvt_v3_scale(ray.dir, -1 / ray.dir.z);
        vt[k] = uvt_v2((uvt_real)cx[k], (uvt_real)cy[k]);
    }
    memset(&f, 0, sizeof f);
    f.n = 4;
    for (k = 0; k < 4; k++) f.v[k] = f.vt[k] = k;
    f.vn[0] = -1;
    memset(&m, 0, sizeof m);
    m.positions = pos;
    m.n_positions = 4;
    m.uvs = vt;
    m.n_uvs = 4;
    m.faces = &f;
    m.n_faces = 1;
    m.material = -1;
    scene_empty(&s);
    s.meshes = &m;
    s.n_meshes = 1;
    *count = -1;
    *jx = *jy = -1;
    if (uvt_renderer_new(&s, &r) != UVT_OK) {
        CHECK(!"uvt_renderer_new (stratum probe)");
        return;
    }
    uvt_render_options_init(&opt);
    opt.spp = spp;
    opt.aov = UVT_AOV_NORMAL;
    nrm = uvt_render_pixel(r, cam, &opt, x, y);
    opt.aov = UVT_AOV_UV;
    uv = uvt_render_pixel(r, cam, &opt, x, y);
    uvt_renderer_free(r);
    *count = (int)lround(2.0 * spp * (double)nrm.x);
    *jx = (double)uv.x * spp;
    *jy = (double)uv.y * spp;
}

static void test_strata(void)
{
    static const int spps[4] = {4, 9, 2, 5}, grid[4][2] = {{2, 2}, {3, 3}, {2, 1}, {3, 2}};
    static const int pixels[3][2] = {{0, 0}, {3, 1}, {1, 2}};
    uvt_camera cam = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 90, 4, 3);
    int p, a, probes = 0, bad_count = 0, bad_range = 0, bad_order = 0, matched = 0, distinct = 1;
    for (p = 0; p < 3; p++) {
        int x = pixels[p][0], y = pixels[p][1];
        double jit[9][2];
        bool known[9];
        int k;
        for (k = 0; k < 9; k++) known[k] = false;
        for (a = 0; a < 4; a++) {
            int N = spps[a], gx = grid[a][0], gy = grid[a][1], i, j;
            for (j = 0; j < gy; j++)
                for (i = 0; i < gx; i++) {
                    int count, want;
                    double jx, jy;
                    k = j * gx + i; /* the sample the order puts here */
                    want = k < N ? 1 : 0;
                    stratum_probe(&cam, x, y, N, gx, gy, i, j, &count, &jx, &jy);
                    probes++;
                    if (count != want) {
                        if (bad_count++ < 4)
                            fprintf(stderr, "    pixel (%d, %d) spp %d stratum (%d, %d): %d samples, expected %d\n",
                                    x, y, N, i, j, count, want);
                        continue;
                    }
                    if (!want) continue;
                    if (!(jx >= 0 && jx < 1 && jy >= 0 && jy < 1)) {
                        bad_range++;
                        continue;
                    }
                    if (!known[k]) {
                        known[k] = true;
                        jit[k][0] = jx;
                        jit[k][1] = jy;
                    } else if (fabs(jit[k][0] - jx) > 1e-4 || fabs(jit[k][1] - jy) > 1e-4) {
                        if (bad_order++ < 4)
                            fprintf(stderr,
                                    "    pixel (%d, %d) spp %d: stratum (%d, %d) holds jitter (%.6f, %.6f), "
                                    "sample %d had (%.6f, %.6f) at a smaller spp\n",
                                    x, y, N, i, j, jx, jy, k, jit[k][0], jit[k][1]);
                    } else {
                        matched++;
                    }
                }
        }
        /* The hash must move the samples: not all jitters alike. */
        for (k = 1; k < 9; k++)
            if (known[k] && known[0] && fabs(jit[k][0] - jit[0][0]) < 1e-3 && fabs(jit[k][1] - jit[0][1]) < 1e-3)
                distinct = 0;
    }
    printf("strata: %d probes (spp 4, 9, 2, 5 at 3 pixels), %d jitters matched across spp\n", probes, matched);
    CHECK_INT(probes, 3 * (4 + 9 + 2 + 6));
    CHECK_INT(bad_count, 0);
    CHECK_INT(bad_range, 0);
    CHECK_INT(bad_order, 0);
    /* Samples 0, 1 appear under 4 spp values, 2, 3 under 3, 4 under 2:
     * 3 + 3 + 2 + 2 + 1 matches per pixel. */
    CHECK_INT(matched, 3 * 11);
    CHECK(distinct);
}

/* ---- the uv AOV keeps [0, 1] closed; the light must be on the surface's side ----
 * render.h: in the uv AOV, values in [0, 1] are kept as they are, others
 * reduced to u - floor(u), so u = 1 stays 1 (a texture's right edge), 2 is
 * 0 and -0.25 is 0.75. A quad whose four vt are equal has that (u, v) at
 * every point, exactly (the blend of equal values is the value). */
static void test_uv_aov_ends(void)
{
    static const double cases[][4] = {/* vt u, v -> AOV u, v */
                                      {1, 1, 1, 1},       {1, 0, 1, 0},      {0, 1, 0, 1},
                                      {0.5, 1, 0.5, 1},   {2, 0.5, 0, 0.5},  {-0.25, 3.5, 0.75, 0.5},
                                      {1.25, -1, 0.25, 0}};
    uvt_ray axis = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1));
    size_t n;
    for (n = 0; n < sizeof cases / sizeof cases[0]; n++) {
        uvt_vec3 pos[4];
        uvt_vec2 vt[4];
        uvt_face f;
        uvt_mesh m;
        uvt_scene s;
        uvt_renderer *r = NULL;
        uvt_vec3 c;
        int k;
        pos[0] = uvt_v3(-1, -1, -2);
        pos[1] = uvt_v3(1, -1, -2);
        pos[2] = uvt_v3(1, 1, -2);
        pos[3] = uvt_v3(-1, 1, -2);
        memset(&f, 0, sizeof f);
        f.n = 4;
        for (k = 0; k < 4; k++) {
            vt[k] = uvt_v2((uvt_real)cases[n][0], (uvt_real)cases[n][1]);
            f.v[k] = f.vt[k] = k;
        }
        f.vn[0] = -1;
        memset(&m, 0, sizeof m);
        m.positions = pos;
        m.n_positions = 4;
        m.uvs = vt;
        m.n_uvs = 4;
        m.faces = &f;
        m.n_faces = 1;
        m.material = -1;
        scene_empty(&s);
        s.meshes = &m;
        s.n_meshes = 1;
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        if (!r) continue;
        c = uvt_renderer_shade_ray(r, axis, UVT_AOV_UV);
        if (!(c.x == (uvt_real)cases[n][2] && c.y == (uvt_real)cases[n][3] && c.z == 0)) {
            fprintf(stderr, "    uv AOV of vt (%g, %g): got (%g, %g, %g), expected (%g, %g, 0)\n", cases[n][0],
                    cases[n][1], (double)c.x, (double)c.y, (double)c.z, cases[n][2], cases[n][3]);
            CHECK(!"uv AOV value");
        }
        uvt_renderer_free(r);
    }
}

/* render.h: a light on the far side of the (flipped) geometric normal
 * contributes nothing even if an interpolated normal leans toward it. The
 * triangle in z = -2 faces the eye (geometric normal +z); its vertex normals
 * all lean to +x, n = (1, 0, 0.2) / |.|. A directional light travelling along
 * (-1, 0, 0.001) comes from l = (1, 0, -0.001) / |.|: behind the surface
 * (ng . l < 0) yet n . l > 0. The colour must be the ambient term alone,
 * 0.25 x albedo 1. The eye's axis ray hits at x = 0, and the triangle's edge
 * is at x = 64 UVT_REAL_EPSILON: the shadow ray, started 128 eps (|p| + ...)
 * above the plane, crosses it only about 1000 times that far along +x,
 * beyond the edge, so the shadow test alone cannot hide the light here (a
 * silhouette edge); only the side test does. A light from the front,
 * travelling along -z (l = +z), adds n . l = 0.2 / |(1, 0, 0.2)| = 0.19612. */
/* Coverage (render.h): with opt.coverage the image has a 4th channel, the
 * fraction of the pixel's samples whose ray hit. Reference: each sample's
 * hit as uvt_render_explain traces it again (the same sample positions).
 * The three AOV channels are bit for bit those of the 3-channel render, and
 * a miss in the uv AOV, (0, 0, 0), is told apart from a hit by alpha 0. */
static void test_coverage(void)
{
    static const uvt_aov aovs[3] = { UVT_AOV_UV, UVT_AOV_DEPTH, UVT_AOV_COLOR };
    uvt_scene s;
    uvt_sphere_object so;
    uvt_material mat = material(1, 1, 1);
    uvt_renderer *r = NULL;
    uvt_camera cam;
    int a, spp, x, y, bad = 0, bad_rgb = 0, partial = 0, zeros = 0, ones = 0;
    scene_empty(&s);
    so.sphere.center = uvt_v3(0, 0, -3);
    so.sphere.radius = 1;
    so.material = 0;
    s.spheres = &so;
    s.n_spheres = 1;
    s.materials = &mat;
    s.n_materials = 1;
    CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
    cam = make_camera(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1), 60, 20, 14);
    for (a = 0; a < 3; a++)
        for (spp = 1; spp <= 4; spp += 3) {
            uvt_image img3, img4;
            uvt_render_options opt;
            uvt_render_options_init(&opt);
            CHECK_INT(opt.coverage, 0);
            opt.aov = aovs[a];
            opt.spp = spp;
            opt.threads = 2;
            CHECK_INT(uvt_render(r, &cam, &opt, &img3), UVT_OK);
            opt.coverage = 1;
            CHECK_INT(uvt_render(r, &cam, &opt, &img4), UVT_OK);
            CHECK_INT(img3.channels, 3);
            CHECK_INT(img4.channels, 4);
            for (y = 0; y < img4.height; y++)
                for (x = 0; x < img4.width; x++) {
                    const float *p3 = uvt_image_texel(&img3, x, y), *p4 = uvt_image_texel(&img4, x, y);
                    int k, hits = 0;
                    for (k = 0; k < spp; k++) {
                        uvt_explain e;
                        CHECK_INT(uvt_render_explain(r, &cam, &opt, x, y, k, &e), UVT_OK);
                        hits += e.hit;
                        uvt_explain_free(&e);
                    }
                    if (memcmp(p3, p4, 3 * sizeof(float)) != 0) bad_rgb++;
                    if (p4[3] != (float)hits / (float)spp) {
                        if (bad++ < 3)
                            fprintf(stderr, "    pixel (%d, %d) spp %d: alpha %g, %d of %d samples hit\n", x, y,
                                    spp, (double)p4[3], hits, spp);
                    }
                    partial += p4[3] > 0 && p4[3] < 1;
                    zeros += p4[3] == 0;
                    ones += p4[3] == 1;
                }
            uvt_image_free(&img3);
            uvt_image_free(&img4);
        }
    CHECK_INT(bad, 0);
    CHECK_INT(bad_rgb, 0);
    CHECK(partial > 0 && zeros > 0 && ones > 0); /* the test sees edges, background and surface */
    printf("coverage: alpha = the fraction of hits in every pixel; %d edge, %d background, %d covered pixel(s)\n",
           partial, zeros, ones);
    uvt_renderer_free(r);
}

static void test_light_side(void)
{
    uvt_vec3 pos[3], nrm[3];
    uvt_face f;
    uvt_mesh m;
    uvt_scene s;
    uvt_material mat = material(1, 1, 1);
    uvt_light light;
    uvt_renderer *r = NULL;
    uvt_ray axis = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1));
    uvt_vec3 c;
    int k, pass;
    pos[0] = uvt_v3(-1, 0, -2);
    pos[1] = uvt_v3(64 * UVT_REAL_EPSILON, -1, -2);
    pos[2] = uvt_v3(64 * UVT_REAL_EPSILON, 1, -2);
    for (k = 0; k < 3; k++) nrm[k] = uvt_v3(1, 0, UVT_R(0.2));
    memset(&f, 0, sizeof f);
    f.n = 3;
    for (k = 0; k < 3; k++) f.v[k] = f.vn[k] = k;
    f.vt[0] = -1;
    memset(&m, 0, sizeof m);
    m.positions = pos;
    m.n_positions = 3;
    m.normals = nrm;
    m.n_normals = 3;
    m.faces = &f;
    m.n_faces = 1;
    m.material = 0;
    for (pass = 0; pass < 2; pass++) {
        memset(&light, 0, sizeof light);
        light.kind = UVT_LIGHT_DIRECTIONAL;
        light.direction = pass == 0 ? uvt_v3(-1, 0, UVT_R(0.001)) : uvt_v3(0, 0, -1);
        light.color = uvt_v3(1, 1, 1);
        scene_empty(&s);
        s.meshes = &m;
        s.n_meshes = 1;
        s.materials = &mat;
        s.n_materials = 1;
        s.lights = &light;
        s.n_lights = 1;
        s.ambient = uvt_v3(UVT_R(0.25), UVT_R(0.25), UVT_R(0.25));
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        if (!r) continue;
        c = uvt_renderer_shade_ray(r, axis, UVT_AOV_COLOR);
        if (pass == 0) {
            CHECK_NEAR(c.x, 0.25, 0);
            CHECK_NEAR(c.y, 0.25, 0);
        } else {
            CHECK_NEAR(c.x, 0.25 + 0.2 / sqrt(1.04), 8 * EPS);
        }
        uvt_renderer_free(r);
        r = NULL;
    }
}

int main(void)
{
    printf("uvt_real = %s\n", UVT_REAL_NAME);
    test_names_options();
    test_camera();
    test_sphere_uv();
    test_face_uv();
    test_lambert();
    test_shadow();
    test_spp();
    test_ties();
    test_strata();
    test_uv_aov_ends();
    test_light_side();
    test_coverage();
    test_threads_and_nan();
    test_cancel_and_errors();
    return check_done();
}
