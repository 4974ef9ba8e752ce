/* image.c - float images, texture sampling with wrap modes, and the sRGB
 * transfer functions. The conventions and the worked numbers are in
 * include/uvtrace/image.h; the numerical hazards are docs/NUMERICS.md,
 * "Sampling the texture". */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "image_internal.h"
#include "srgb8_table.h"

uvt_status uvt_image_new(uvt_image *img, int width, int height, int channels)
{
    size_t n;
    if (!img) return UVT_ERR_ARG;
    img->width = img->height = img->channels = 0;
    img->data = NULL;
    if (width < 1 || height < 1 || channels < 1 || channels > 4) return UVT_ERR_ARG;
    if (width > UVT_IMAGE_MAX_DIM || height > UVT_IMAGE_MAX_DIM) return UVT_ERR_LIMIT;
    if (!uvt__mul_size((size_t)width, (size_t)height, &n) || !uvt__mul_size(n, (size_t)channels, &n) ||
        n > (size_t)UVT_IMAGE_MAX_TEXELS || n > (size_t)-1 / sizeof(float))
        return UVT_ERR_LIMIT;
    img->data = (float *)calloc(n, sizeof(float));
    if (!img->data) return UVT_ERR_NOMEM;
    img->width = width;
    img->height = height;
    img->channels = channels;
    return UVT_OK;
}

void uvt_image_free(uvt_image *img)
{
    if (!img) return;
    free(img->data);
    img->data = NULL;
    img->width = img->height = img->channels = 0;
}

uvt_color uvt_image_get(const uvt_image *img, int x, int y)
{
    if (!uvt__image_ok(img) || x < 0 || y < 0 || x >= img->width || y >= img->height)
        return UVT_COLOR_MISSING;
    return uvt__expand(uvt_image_texel(img, x, y), img->channels);
}

void uvt_image_set(uvt_image *img, int x, int y, uvt_color c)
{
    float *t;
    if (!uvt__image_ok(img) || x < 0 || y < 0 || x >= img->width || y >= img->height) return;
    t = uvt_image_texel(img, x, y);
    t[0] = c.r;
    switch (img->channels) {
    case 2: t[1] = c.a; break;
    case 3: t[1] = c.g; t[2] = c.b; break;
    case 4: t[1] = c.g; t[2] = c.b; t[3] = c.a; break;
    default: break;
    }
}

/* ------------------------------------------------------------------------
 * Sampling. The per-axis addressing (period reduction, flooring, index
 * wrapping) is in image_internal.h, shared with the MIP levels of mip.c.
 */

static const char *const filter_names[4] = { "nearest", "bilinear", "trilinear", "ewa" };

const char *uvt_filter_name(uvt_filter f)
{
    return (int)f >= 0 && (int)f < 4 ? filter_names[f] : "unknown";
}

bool uvt_filter_parse(const char *name, uvt_filter *out)
{
    int k;
    if (!name || !out) return false;
    for (k = 0; k < 4; k++)
        if (strcmp(name, filter_names[k]) == 0) {
            *out = (uvt_filter)k;
            return true;
        }
    return false;
}

/* Whether a sampler blends four texels: BILINEAR, and the filtered modes,
 * which without a footprint are bilinear (image.h). */
static inline bool blends(uvt_filter f)
{
    return f == UVT_FILTER_BILINEAR || f == UVT_FILTER_TRILINEAR || f == UVT_FILTER_EWA;
}

/* a + f (b - a) for f != 0 (the callers handle f = 0, where the result is
 * a): exact for a == b (also when a == b is infinite, where b - a would be
 * NaN, or a signed zero, where -0 + 0 would give +0). Both values are
 * computed and then one is selected, so the compiler can use a compare mask
 * instead of a branch that random texels would mispredict. */
static inline float lerp_nz(float a, float b, float f)
{
    float r = a + f * (b - a);
    return a == b ? a : r;
}

/* The blend of blend4 below on C channels into v. Inline, and called with
 * a constant C for the usual 3 and 4, so the compiler unrolls the channel
 * loops; the fx = 0 and fy = 0 tests are made once, not per channel. */
static inline void blend_channels(float *v, const uvt_image *img, int i0, int i1, int j0,
                                  int j1, float fx, float fy, int C)
{
    const float *t00 = uvt_image_texel(img, i0, j0), *t10 = uvt_image_texel(img, i1, j0);
    int c;
    if (fx != 0)
        for (c = 0; c < C; c++) v[c] = lerp_nz(t00[c], t10[c], fx);
    else
        for (c = 0; c < C; c++) v[c] = t00[c];
    if (fy != 0) {
        const float *t01 = uvt_image_texel(img, i0, j1), *t11 = uvt_image_texel(img, i1, j1);
        if (fx != 0)
            for (c = 0; c < C; c++) v[c] = lerp_nz(v[c], lerp_nz(t01[c], t11[c], fx), fy);
        else
            for (c = 0; c < C; c++) v[c] = lerp_nz(v[c], t01[c], fy);
    }
}

/* The bilinear blend of the four texels at stored columns i0, i1 and
 * stored rows j0, j1 (wrapped): first along the rows, then between them,
 * v = lerp(lerp(T(i0, j0), T(i1, j0), fx), lerp(T(i0, j1), T(i1, j1), fx), fy).
 * Speed: the blend runs on the stored channels and expands to RGBA once at
 * the end, instead of expanding four texels and blending four channels.
 * It is the same value: uvt__expand() only copies a channel (gray into r, g, b)
 * or adds a constant alpha of 1, and blending copies of one value gives
 * copies of one result, while blending 1 with 1 gives 1 (a == b). Row j1
 * is not read when fy = 0, column i1 not when fx = 0. */
static uvt_color blend4(const uvt_image *img, int i0, int i1, int j0, int j1, float fx, float fy)
{
    int C = img->channels;
    float v[4];
    if (C == 3) blend_channels(v, img, i0, i1, j0, j1, fx, fy, 3);
    else if (C == 4) blend_channels(v, img, i0, i1, j0, j1, fx, fy, 4);
    else blend_channels(v, img, i0, i1, j0, j1, fx, fy, C);
    return uvt__expand(v, C);
}

uvt_color uvt_image_sample(const uvt_image *img, uvt_sampler sampler, uvt_vec2 uv)
{
    uvt_real su, sv;
    int W, H;
    if (!uvt__image_ok(img)) return UVT_COLOR_MISSING;
    W = img->width;
    H = img->height;
    su = uvt__reduce_uv(uvt__finite_or_zero(uv.x), sampler.wrap_u);
    sv = uvt__reduce_uv(uvt__finite_or_zero(uv.y), sampler.wrap_v);
    if (!blends(sampler.filter)) {
        /* column floor(u W); row from the bottom floor(v H), stored H - 1 - it */
        int i = uvt__wrap_index(uvt__floor_product(su, W), W, sampler.wrap_u);
        int j = H - 1 - uvt__wrap_index(uvt__floor_product(sv, H), H, sampler.wrap_v);
        return uvt__expand(uvt_image_texel(img, i, j), img->channels);
    } else {
        /* u W - 0.5 and v H - 0.5 (rows from the bottom); reducing u or v
         * by whole periods moved them by whole multiples of W, H. Rows r0
         * and r0 + 1 from the bottom are stored rows H - 1 - r0, H - 2 - r0. */
        uvt__axis ax = uvt__axis_at(uvt__texel_t(su, W), W);
        uvt__axis ay = uvt__axis_at(uvt__texel_t(sv, H), H);
        float fx = (float)ax.f, fy = (float)ay.f;
        int i0 = uvt__wrap_index(ax.i0, W, sampler.wrap_u), i1 = i0, j0, j1;
        if (fx != 0) i1 = uvt__wrap_index(ax.i0 + 1, W, sampler.wrap_u);
        j0 = H - 1 - uvt__wrap_index(ay.i0, H, sampler.wrap_v);
        j1 = j0;
        if (fy != 0) j1 = H - 1 - uvt__wrap_index(ay.i0 + 1, H, sampler.wrap_v);
        return blend4(img, i0, i1, j0, j1, fx, fy);
    }
}

uvt_color uvt_image_sample_px(const uvt_image *img, uvt_sampler sampler, uvt_vec2 xy)
{
    uvt_real sx, sy;
    if (!uvt__image_ok(img)) return UVT_COLOR_MISSING;
    sx = uvt__reduce(uvt__finite_or_zero(xy.x), sampler.wrap_u, (uvt_real)img->width);
    sy = uvt__reduce(uvt__finite_or_zero(xy.y), sampler.wrap_v, (uvt_real)img->height);
    if (!blends(sampler.filter)) {
        int i = uvt__wrap_index((int)uvt_floor(sx), img->width, sampler.wrap_u);
        int j = uvt__wrap_index((int)uvt_floor(sy), img->height, sampler.wrap_v);
        return uvt__expand(uvt_image_texel(img, i, j), img->channels);
    } else {
        uvt__axis ax = uvt__axis_at((double)sx - 0.5, img->width);
        uvt__axis ay = uvt__axis_at((double)sy - 0.5, img->height);
        float fx = (float)ax.f, fy = (float)ay.f;
        int i0 = uvt__wrap_index(ax.i0, img->width, sampler.wrap_u), i1 = i0;
        int j0 = uvt__wrap_index(ay.i0, img->height, sampler.wrap_v), j1 = j0;
        if (fx != 0) i1 = uvt__wrap_index(ax.i0 + 1, img->width, sampler.wrap_u);
        if (fy != 0) j1 = uvt__wrap_index(ay.i0 + 1, img->height, sampler.wrap_v);
        return blend4(img, i0, i1, j0, j1, fx, fy);
    }
}

/* ------------------------------------------------------------------------
 * The textbook sampler (image.h, "THE TEXTBOOK VERSION"): the coordinate
 * wrapped in uvt_real, scaled and floored in uvt_real, rows by (1 - v) H,
 * the four-weight blend in float. The integer wrap at the end only keeps
 * the reads inside the image (the indices are in [0, N] here).
 */

/* The textbook's wrap of a coordinate onto one period, in uvt_real:
 * repeat s - floor(s) (which rounds to 1 for a tiny negative s), clamp to
 * [0, 1], mirror by reflecting s - 2 floor(s / 2) at 1. */
static uvt_real chapter_wrap(uvt_real s, uvt_wrap wrap)
{
    uvt_real t;
    switch (wrap) {
    case UVT_WRAP_REPEAT: return s - uvt_floor(s);
    case UVT_WRAP_MIRROR:
        t = s - 2 * uvt_floor(s / 2);
        return t > 1 ? 2 - t : t;
    default: return s < 0 ? 0 : s > 1 ? 1 : s;
    }
}

uvt_color uvt_image_sample_chapter(const uvt_image *img, uvt_sampler sampler, uvt_vec2 uv)
{
    uvt_real x, y;
    int W, H, i0, j0, i1, j1, c;
    const float *t00, *t10, *t01, *t11;
    float fx, fy, w00, w10, w01, w11, v[4];
    if (!uvt__image_ok(img)) return UVT_COLOR_MISSING;
    W = img->width;
    H = img->height;
    x = chapter_wrap(uvt__finite_or_zero(uv.x), sampler.wrap_u) * (uvt_real)W;
    y = (1 - chapter_wrap(uvt__finite_or_zero(uv.y), sampler.wrap_v)) * (uvt_real)H;
    i0 = (int)uvt_floor(x);
    j0 = (int)uvt_floor(y);
    if (!blends(sampler.filter))
        return uvt__expand(uvt_image_texel(img, uvt__wrap_index(i0, W, sampler.wrap_u),
                                           uvt__wrap_index(j0, H, sampler.wrap_v)),
                           img->channels);
    fx = (float)(x - (uvt_real)i0);
    fy = (float)(y - (uvt_real)j0);
    i1 = uvt__wrap_index(i0 + 1, W, sampler.wrap_u);
    j1 = uvt__wrap_index(j0 + 1, H, sampler.wrap_v);
    i0 = uvt__wrap_index(i0, W, sampler.wrap_u);
    j0 = uvt__wrap_index(j0, H, sampler.wrap_v);
    t00 = uvt_image_texel(img, i0, j0);
    t10 = uvt_image_texel(img, i1, j0);
    t01 = uvt_image_texel(img, i0, j1);
    t11 = uvt_image_texel(img, i1, j1);
    w00 = (1 - fx) * (1 - fy);
    w10 = fx * (1 - fy);
    w01 = (1 - fx) * fy;
    w11 = fx * fy;
    for (c = 0; c < img->channels; c++)
        v[c] = w00 * t00[c] + w10 * t10[c] + w01 * t01[c] + w11 * t11[c];
    return uvt__expand(v, img->channels);
}

/* ------------------------------------------------------------------------
 * sRGB (IEC 61966-2-1). Evaluated in double whatever uvt_real is: these are
 * colour values, always float in and out.
 */

static double srgb_to_linear_d(double s)
{
    return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
}

float uvt_srgb_to_linear(float v)
{
    if (!(v > 0)) return 0.0f; /* NaN and negatives */
    if (v >= 1) return 1.0f;
    return (float)srgb_to_linear_d((double)v);
}

float uvt_linear_to_srgb(float v)
{
    double l;
    if (!(v > 0)) return 0.0f;
    if (v >= 1) return 1.0f;
    l = (double)v;
    return (float)(l <= 0.0031308 ? 12.92 * l : 1.055 * pow(l, 1.0 / 2.4) - 0.055);
}

/* A static constant table (lib/srgb8_table.h, written by
 * lib/tables/gen_tables.c from binary128), so the math core needs no
 * run-time initialisation and no POSIX threads. */
float uvt_srgb8_to_linear(unsigned char v) { return uvt__srgb8_table[v]; }

unsigned char uvt_quantize8(float v, unsigned flags)
{
    bool raw = (flags & UVT_IO_RAW) != 0;
    if (!(v > 0.0f)) return 0; /* also NaN */
    if (v > 1.0f) v = 1.0f;
    if (!raw) {
        v = uvt_linear_to_srgb(v);
        if (!(v > 0.0f)) return 0;
        if (v > 1.0f) v = 1.0f;
    }
    return (unsigned char)(v * 255.0f + 0.5f);
}
