/* test_conventions.c - every item of the CONVENTIONS block at the top of
 * include/uvtrace.h, checked once, in the order it is stated there. If one of
 * these fails, either the code or the documentation is wrong. (Last, the
 * finiteness test every "never NaN" rule rests on.) */
#include <float.h>

#include <uvtrace.h>

#include "check.h"

static const double eps = (double)UVT_REAL_EPSILON;

static void vector_conventions(void)
{
    uvt_vec3 z = uvt_v3_cross(uvt_v3(1, 0, 0), uvt_v3(0, 1, 0));
    uvt_vec3 n;
    /* 1. right-handed */
    CHECK(z.x == 0 && z.y == 0 && z.z == 1);
    /* The documented answer for a zero vector: the zero vector. */
    n = uvt_v3_normalize(uvt_v3(0, 0, 0));
    CHECK(uvt_v3_is_zero(n));
    n = uvt_v3_normalize(uvt_v3(NAN, 1, 0));
    CHECK(uvt_v3_is_zero(n));
    n = uvt_v3_normalize(uvt_v3(3, 4, 0));
    CHECK_NEAR(n.x, 0.6, 2 * eps);
    CHECK_NEAR(n.y, 0.8, 2 * eps);
    /* length survives tiny and huge vectors */
    CHECK_NEAR(uvt_v3_length(uvt_v3(UVT_R(3e-30), UVT_R(4e-30), 0)) / 1e-30, 5.0, 4 * eps);
    CHECK_NEAR(uvt_v3_length(uvt_v3(UVT_R(3e30), UVT_R(4e30), 0)) / 1e30, 5.0, 4 * eps);
}

static void open_interval(void)
{
    /* 2. tmin < t < tmax, both ends open; the hit record untouched on a miss. */
    uvt_sphere s = { { 0, 0, -3 }, 1 };   /* front surface at t = 2 */
    uvt_ray r = uvt_ray_make(uvt_v3(0, 0, 0), uvt_v3(0, 0, -1));
    uvt_triangle tri = { { { -1, -1, -2 }, { 1, -1, -2 }, { 0, 1, -2 } } };
    uvt_quad q = { { { -1, -1, -2 }, { 1, -1, -2 }, { 1, 1, -2 }, { -1, 1, -2 } } };
    uvt_hit h;

    h.t = -7;
    CHECK(!uvt_sphere_hit(s, r, 0, 2, &h)); /* t == tmax: no */
    CHECK(h.t == -7);
    CHECK(uvt_sphere_hit(s, r, 0, UVT_R(2.5), &h));
    CHECK_NEAR(h.t, 2, 4 * eps);
    CHECK(uvt_sphere_hit(s, r, 2, 10, &h)); /* t == tmin: skipped, far side */
    CHECK_NEAR(h.t, 4, 8 * eps);

    h.t = -7;
    CHECK(!uvt_triangle_hit(tri, r, 0, 2, &h));
    CHECK(!uvt_triangle_hit(tri, r, 2, 3, &h));
    CHECK(h.t == -7);
    CHECK(uvt_triangle_hit(tri, r, 0, 3, &h));
    CHECK_NEAR(h.t, 2, 4 * eps);
    CHECK(!uvt_quad_hit(q, r, 0, 2, &h));
    CHECK(uvt_quad_hit(q, r, 0, 3, &h));
    CHECK_NEAR(h.t, 2, 8 * eps);
    /* hit tests accept a NULL hit record */
    CHECK(uvt_sphere_hit(s, r, 0, 10, NULL));
    CHECK(uvt_triangle_hit(tri, r, 0, 10, NULL));
    CHECK(uvt_quad_hit(q, r, 0, 10, NULL));
    /* any non-zero direction length: t scales, the point does not */
    r.dir = uvt_v3(0, 0, -4);
    CHECK(uvt_sphere_hit(s, r, 0, 10, &h));
    CHECK_NEAR(h.t, 0.5, 4 * eps);
    CHECK_NEAR(h.point.z, -2, 4 * eps);
}

static void sphere_map(void)
{
    /* 3. the chapter's sphere map, centre c, radius r */
    uvt_sphere s = { { 1, 2, 3 }, 2 };
    uvt_vec2 uv;
    uvt_vec3 p;
    uv = uvt_sphere_uv(s, uvt_v3(3, 2, 3));           /* +x */
    CHECK_NEAR(uv.x, 0.5, 2 * eps);
    CHECK_NEAR(uv.y, 0.5, 2 * eps);
    uv = uvt_sphere_uv(s, uvt_v3(1, 2, 5));           /* +z */
    CHECK_NEAR(uv.x, 0.25, 2 * eps);
    uv = uvt_sphere_uv(s, uvt_v3(1, 2, 1));           /* -z */
    CHECK_NEAR(uv.x, 0.75, 2 * eps);
    uv = uvt_sphere_uv(s, uvt_v3(-1, 2, 3));          /* -x, the seam */
    CHECK(uv.x == 0);
    {
        uvt_sphere o = { { 0, 0, 0 }, 1 };
        uv = uvt_sphere_uv(o, uvt_v3(-1, 0, UVT_R(-0.0)));
        CHECK(uv.x == 0);
        uv = uvt_sphere_uv(o, uvt_v3(-1, 0, UVT_R(0.0)));
        CHECK(uv.x == 0);
        uv = uvt_sphere_uv(o, uvt_v3(-1, 0, UVT_R(1e-30)));   /* just past the seam */
        CHECK(uv.x >= 0 && uv.x < 1);
        uv = uvt_sphere_uv(o, uvt_v3(-1, 0, UVT_R(-1e-30)));
        CHECK(uv.x >= 0 && uv.x < 1);
    }
    uv = uvt_sphere_uv(s, uvt_v3(1, 0, 3));           /* south pole */
    CHECK(uv.y == 0);
    CHECK_NEAR(uv.x, 0.5, 0);
    uv = uvt_sphere_uv(s, uvt_v3(1, 4, 3));           /* north pole */
    CHECK(uv.y == 1);
    CHECK_NEAR(uv.x, 0.5, 0);
    /* forward map: x = c + r (cos th sin ph, -cos ph, -sin th sin ph) */
    p = uvt_sphere_point(s, UVT_R(0.5), UVT_R(1.0));
    CHECK_NEAR(p.x, 1 + 2 * cos(0.5) * sin(1.0), 8 * eps);
    CHECK_NEAR(p.y, 2 - 2 * cos(1.0), 8 * eps);
    CHECK_NEAR(p.z, 3 - 2 * sin(0.5) * sin(1.0), 8 * eps);
    uv = uvt_sphere_uv(s, p);
    CHECK_NEAR(uv.x, (0.5 + 3.14159265358979323846) / (2 * 3.14159265358979323846), 8 * eps);
    CHECK_NEAR(uv.y, 1.0 / 3.14159265358979323846, 8 * eps);
    /* a sphere hit carries (u, v, 0) */
    {
        uvt_hit h;
        uvt_ray r = uvt_ray_make(uvt_v3(10, 2, 3), uvt_v3(-1, 0, 0));
        CHECK(uvt_sphere_hit(s, r, 0, 100, &h));
        CHECK_NEAR(h.coords.x, 0.5, 4 * eps);
        CHECK_NEAR(h.coords.y, 0.5, 4 * eps);
        CHECK_NEAR(h.normal.x, 1, 4 * eps);   /* outward */
    }
}

static void barycentrics(void)
{
    /* 4. (s, t, w) weigh p0, p1, p2 in that order */
    uvt_triangle tri = { { { 0, 0, 0 }, { 4, 0, 0 }, { 0, 4, 0 } } };
    uvt_ray r = uvt_ray_make(uvt_v3(1, 2, 5), uvt_v3(0, 0, -1)); /* x = (1, 2, 0) */
    uvt_hit h;
    uvt_vec2 uv;
    CHECK(uvt_triangle_hit(tri, r, 0, 10, &h));
    CHECK_NEAR(h.coords.x, 0.25, 4 * eps);  /* s */
    CHECK_NEAR(h.coords.y, 0.25, 4 * eps);  /* t: weight of p1 = x / 4 */
    CHECK_NEAR(h.coords.z, 0.5, 4 * eps);   /* w: weight of p2 = y / 4 */
    CHECK_NEAR(h.normal.z, 1, 4 * eps);     /* counter-clockwise: front is +z */
    CHECK(uvt_triangle_hit_mt(tri, r, 0, 10, &h));
    CHECK_NEAR(h.coords.x, 0.25, 4 * eps);
    CHECK_NEAR(h.coords.y, 0.25, 4 * eps);
    CHECK_NEAR(h.coords.z, 0.5, 4 * eps);
    uv = uvt_triangle_interpolate_v2(uvt_v3(UVT_R(0.2), UVT_R(0.3), UVT_R(0.5)), uvt_v2(0, 0), uvt_v2(1, 0), uvt_v2(0, 1));
    CHECK_NEAR(uv.x, 0.3, 2 * eps);
    CHECK_NEAR(uv.y, 0.5, 2 * eps);
}

static void quad_order(void)
{
    /* 5. p0 = P(0,0), p1 = P(1,0), p2 = P(1,1), p3 = P(0,1) */
    uvt_quad q = { { { 0, 0, 0 }, { 2, 0, 0 }, { 2, 1, 0 }, { 0, 1, 0 } } };
    uvt_vec3 p = uvt_quad_point(q, 1, 0);
    uvt_vec2 uvs[4];
    uvt_vec2 uv;
    uvt_hit h;
    CHECK(p.x == 2 && p.y == 0);
    p = uvt_quad_point(q, 0, 1);
    CHECK(p.x == 0 && p.y == 1);
    CHECK(uvt_quad_hit(q, uvt_ray_make(uvt_v3(UVT_R(1.5), UVT_R(0.25), 1), uvt_v3(0, 0, -1)), 0, 10, &h));
    CHECK_NEAR(h.coords.x, 0.75, 8 * eps);   /* alpha along p0 -> p1 */
    CHECK_NEAR(h.coords.y, 0.25, 8 * eps);   /* beta along p0 -> p3 */
    CHECK_NEAR(h.normal.z, 1, 8 * eps);
    uvs[0] = uvt_v2(0, 0);
    uvs[1] = uvt_v2(1, 0);
    uvs[2] = uvt_v2(1, 1);
    uvs[3] = uvt_v2(0, 1);
    uv = uvt_quad_interpolate_v2(uvt_v2(UVT_R(0.75), UVT_R(0.25)), uvs);
    CHECK_NEAR(uv.x, 0.75, 2 * eps);
    CHECK_NEAR(uv.y, 0.25, 2 * eps);
}

static void texture_space(void)
{
    /* 6. (0,0) bottom-left, rows stored top to bottom: a 2x2 image whose
     * stored first texel (row 0, column 0) is the TOP-left one. */
    uvt_image img;
    uvt_sampler near = { UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP, 0 };
    uvt_sampler bil = { UVT_FILTER_BILINEAR, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP, 0 };
    uvt_color c;
    int i;
    CHECK_INT(uvt_image_new(&img, 2, 2, 1), UVT_OK);
    for (i = 0; i < 4; i++) img.data[i] = (float)(i + 1); /* 1 2 / 3 4 */
    c = uvt_image_sample(&img, near, uvt_v2(UVT_R(0.25), UVT_R(0.75)));
    CHECK(c.r == 1);                     /* top-left */
    c = uvt_image_sample(&img, near, uvt_v2(UVT_R(0.75), UVT_R(0.75)));
    CHECK(c.r == 2);                     /* top-right */
    c = uvt_image_sample(&img, near, uvt_v2(UVT_R(0.25), UVT_R(0.25)));
    CHECK(c.r == 3);                     /* bottom-left: (u, v) near (0, 0) */
    c = uvt_image_sample(&img, bil, uvt_v2(UVT_R(0.25), UVT_R(0.25)));
    CHECK(c.r == 3);                     /* a texel centre returns the texel */
    c = uvt_image_sample(&img, bil, uvt_v2(UVT_R(0.5), UVT_R(0.5)));
    CHECK(c.r == 2.5f);                  /* the middle: mean of four */
    c = uvt_image_sample(&img, bil, uvt_v2(UVT_R(0.5), UVT_R(0.25)));
    CHECK(c.r == 3.5f);                  /* halfway along the bottom row */
    /* The same rule on both axes: a texel's interval is closed at its low
     * end, column floor(u W) from the left, row floor(v H) from the bottom.
     * (0, 0) is the bottom-left texel in every wrap mode (the old rule,
     * y = (1 - v) H floored from the top, gave the top-left under repeat);
     * (1, 1) the bottom-left under repeat, the top-right under clamp and
     * mirror; v = 0.5 exactly starts the top row, as u = 0.5 the right
     * column (the old rule gave the bottom row). */
    {
        static const uvt_wrap w3[3] = { UVT_WRAP_REPEAT, UVT_WRAP_CLAMP, UVT_WRAP_MIRROR };
        static const float at11[3] = { 3, 2, 2 };
        int w;
        for (w = 0; w < 3; w++) {
            uvt_sampler s = { UVT_FILTER_NEAREST, UVT_WRAP_CLAMP, UVT_WRAP_CLAMP, 0 };
            s.wrap_u = s.wrap_v = w3[w];
            CHECK(uvt_image_sample(&img, s, uvt_v2(0, 0)).r == 3);
            CHECK(uvt_image_sample(&img, s, uvt_v2(1, 1)).r == at11[w]);
            CHECK(uvt_image_sample(&img, s, uvt_v2(UVT_R(0.5), UVT_R(0.25))).r == 4);
            CHECK(uvt_image_sample(&img, s, uvt_v2(UVT_R(0.25), UVT_R(0.5))).r == 1);
        }
    }
    uvt_image_free(&img);
    CHECK(img.data == NULL && img.width == 0);
    uvt_image_free(&img);                /* twice is harmless */
    uvt_image_free(NULL);
}

static void colour_and_status(void)
{
    int s;
    uvt_diag d;
    char buf[600];
    /* 7. sRGB: linear 0.5 is sRGB 0.7354 */
    CHECK_NEAR(uvt_linear_to_srgb(0.5f), 0.735357, 1e-5);
    CHECK_NEAR(uvt_srgb_to_linear(0.735357f), 0.5, 1e-5);
    /* 8. status codes: every one has a sentence */
    for (s = UVT_OK; s <= UVT_ERR_CANCELLED; s++) CHECK(uvt_strerror((uvt_status)s)[0] != '\0');
    CHECK_STR(uvt_strerror(UVT_ERR_NOMEM), "out of memory");
    memset(&d, 0, sizeof d);
    strcpy(d.file, "scene.txt");
    d.line = 3;
    d.column = 7;
    strcpy(d.message, "expected 3 numbers, got 2");
    CHECK_STR(uvt_diag_format(&d, buf, sizeof buf), "scene.txt:3:7: expected 3 numbers, got 2");
    d.column = 0;
    CHECK_STR(uvt_diag_format(&d, buf, sizeof buf), "scene.txt:3: expected 3 numbers, got 2");
    d.line = 0;
    CHECK_STR(uvt_diag_format(&d, buf, sizeof buf), "scene.txt: expected 3 numbers, got 2");
    /* 9. the precision the library was built with is the one we compiled for */
    CHECK_INT(uvt_real_size(), sizeof(uvt_real));
    CHECK_STR(uvt_version(), UVT_VERSION_STRING);
}

/* 10. uvt_real_is_finite, the library's one finiteness test (vec.h): NaN
 * and both infinities are not finite; the largest finite value, the
 * smallest normal, the smallest subnormal and zero are, in the precision
 * of the build (float or double). */
static void finiteness(void)
{
    volatile uvt_real zero = 0, big = UVT_REAL_MAX;
    uvt_real inf = big * 2, nan_ = zero / zero;
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    uvt_real tiny_normal = FLT_MIN, tiny_sub = FLT_MIN * FLT_EPSILON; /* 2^-149 */
#else
    uvt_real tiny_normal = DBL_MIN, tiny_sub = DBL_MIN * DBL_EPSILON; /* 2^-1074 */
#endif
    CHECK(inf > UVT_REAL_MAX && nan_ != nan_); /* the inputs are what they say */
    CHECK(tiny_sub > 0 && tiny_sub < tiny_normal && tiny_sub / 2 == 0);
    CHECK(!uvt_real_is_finite(nan_));
    CHECK(!uvt_real_is_finite(inf));
    CHECK(!uvt_real_is_finite(-inf));
    CHECK(uvt_real_is_finite(UVT_REAL_MAX));
    CHECK(uvt_real_is_finite(-UVT_REAL_MAX));
    CHECK(uvt_real_is_finite(tiny_normal));
    CHECK(uvt_real_is_finite(tiny_sub));
    CHECK(uvt_real_is_finite(-tiny_sub));
    CHECK(uvt_real_is_finite(0) && uvt_real_is_finite(-zero));
    CHECK(uvt_v2_is_finite(uvt_v2(1, UVT_REAL_MAX)) && !uvt_v2_is_finite(uvt_v2(nan_, 0)));
    CHECK(uvt_v3_is_finite(uvt_v3(tiny_sub, -UVT_REAL_MAX, 0)));
    CHECK(!uvt_v3_is_finite(uvt_v3(0, 0, -inf)) && !uvt_v3_is_finite(uvt_v3(nan_, 0, 0)));
}

int main(void)
{
    vector_conventions();
    open_interval();
    sphere_map();
    barycentrics();
    quad_order();
    texture_space();
    colour_and_status();
    finiteness();
    return check_done();
}
