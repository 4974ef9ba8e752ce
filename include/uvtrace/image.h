/* uvtrace/image.h - float images, and sampling them at (u, v): the last step
 * of the pipeline, (u, v) -> texel -> colour.
 *
 * TEXTURE SPACE (CONVENTIONS 6 in uvtrace.h). (u, v) = (0, 0) is the
 * image's bottom-left corner, (1, 1) its top-right. The same rule holds on
 * both axes: on an axis of N texels the continuous coordinate is s N (s = u
 * counted from the left, s = v counted from the BOTTOM), and texel k of the
 * axis covers [k, k + 1), closed at its low end, that is s in
 * [k / N, (k + 1) / N). With W columns and H rows,
 *
 *     x = u W,   y = v H   (y from the bottom),
 *
 * column i covers x in [i, i+1) and row r (from the bottom) y in [r, r+1),
 * centres u = (i + 0.5) / W, v = (r + 0.5) / H. Rows are stored top to
 * bottom, so row r from the bottom is stored row j = H - 1 - r; the flip is
 * made on the integer index, after the wrap (k -> N - 1 - k commutes with
 * every wrap mode, so before would give the same row).
 *
 * Worked numbers for a 6 x 5 image: texel (0, 0), the first one stored, is
 * the top-left one (row 4 from the bottom), centre (u, v) = (0.0833, 0.9);
 * texel (5, 4), the last one stored, is the bottom-right one (row 0),
 * centre (0.9167, 0.1); (u, v) = (0.5, 0.5) is x = 3, y = 2.5: column 3,
 * row 2 from the bottom = stored row 2. v = 0.4 is y = 2 exactly: the low
 * edge of row 2 (stored row 2), as u = 0.5 is the left edge of column 3.
 *
 * FILTERS.
 *   Nearest:  column floor(x), row floor(y) from the bottom, each index
 *             then wrapped, the row then flipped to its stored index.
 *             u = 0.49 on W = 2: x = 0.98 -> column 0; u = 0.5 -> column 1;
 *             likewise v = 0.49 on H = 2: the bottom row, v = 0.5 the top.
 *   Bilinear: the four texels around (x - 0.5, y - 0.5) (pbrt's texel
 *             addressing, on both axes): i0 = floor(x - 0.5),
 *             fx = (x - 0.5) - i0, the same for y with rows r0 and r0 + 1
 *             from the bottom, each index wrapped, blended with the lerp
 *             form a + f (b - a), first along the rows, then between them:
 *                 lower = lerp(T(i0, r0), T(i0+1, r0), fx)
 *                 upper = lerp(T(i0, r0+1), T(i0+1, r0+1), fx)
 *                 colour = lerp(lower, upper, fy)
 *             u = 0.5 on W = 2: x - 0.5 = 0.5 -> the mean of columns 0 and 1;
 *             u = 0.25 -> x - 0.5 = 0 -> exactly column 0.
 *             The lerp form reproduces a constant texture exactly (b - a is
 *             0), and f = 0 returns texel i0 exactly; the four-weight form
 *             (1-fx)(1-fy) a + ... does neither (see tests/test_image.c).
 *             A texture coordinate known to the precision of uvt_real has an
 *             absolute error of about UVT_REAL_EPSILON, that is N epsilon
 *             texels on an axis of N texels. So a fraction within
 *             4 N UVT_REAL_EPSILON of a texel centre is snapped onto it
 *             (f <= tau -> 0; f >= 1 - tau -> the next texel with f = 0).
 *             This is what makes u = (i + 0.5) / W, although rounded, return
 *             texel i exactly. tau is 5.8e-11 texels for N = 65536 in double,
 *             4.9e-4 for N = 1024 in float. The snap is part of the
 *             definition: the accuracy below is stated against it.
 *
 * WRAP MODES, per axis, applied to the integer texel index k on an axis of
 * N texels (the "straightforward definitions"):
 *   UVT_WRAP_REPEAT  k mod N (mathematical mod, in [0, N-1]): the texture
 *                    tiles; u and u + 1 sample alike.
 *   UVT_WRAP_CLAMP   min(max(k, 0), N - 1): the edge texels extend forever.
 *   UVT_WRAP_MIRROR  m = k mod 2N, then m if m < N, else 2N - 1 - m: the
 *                    texture alternates with its mirror image, period 2 in
 *                    u; columns ..., 1, 0 | 0, 1, ..., N-1 | N-1, ..., 0 | 0.
 *   Any other value of uvt_wrap behaves as UVT_WRAP_CLAMP. The filtered
 *   modes UVT_FILTER_TRILINEAR and UVT_FILTER_EWA need a footprint and a
 *   MIP pyramid (mip.h); uvt_image_sample knows neither, so here they
 *   sample as UVT_FILTER_BILINEAR, bit for bit. Any other value of
 *   uvt_filter behaves as UVT_FILTER_NEAREST.
 * Worked numbers, W = 4, nearest: u = -0.25 gives x = -1, column -1, which
 * is 3 (repeat), 0 (clamp), 0 (mirror); u = 1 gives x = 4, column 4: 0, 3, 3;
 * u = 1024.3 gives column 4097: 1, 3, 1. Rows, by the same rule: v = 0 is
 * row 0, the bottom row, in every mode; v = 1 is row H: the bottom row again
 * under repeat, the top row under clamp and mirror (mirror reflects row H
 * onto row H - 1); v = 2 is row 2H: bottom (repeat), top (clamp), bottom
 * (mirror); v = -0.25 on H = 4 is row -1: the top row under repeat, the
 * bottom row under clamp and mirror.
 *
 * HOW IT STAYS EXACT. (int)-0.25 is 0 in C
 * and -1 % 4 is -1, so indices are floored in floating point and wrapped with
 * a mathematical mod. Far from the origin an ulp of u is a large part of a
 * texel, so u is first reduced by whole periods, which is exact (fmod is
 * always exact): u - trunc(u) for repeat, u - 2 trunc(u / 2) for mirror, a
 * clamp to [-1, 2] for clamp; only then is it multiplied by W. The nearest
 * index is floor of the exact product u W even when the rounded product
 * lands on an integer (the rounding error is recovered with an fma and the
 * index corrected; in the float build the product is formed in double,
 * where it is exact): it equals a binary128 evaluation of the definitions
 * above for every finite input. The bilinear coordinates u W - 0.5 and
 * v H - 0.5 are formed in double in both builds (in float they would lose
 * the low bits of a small v or u), so the float build's bilinear error
 * against binary128 is that of its float lerps, about an ulp. Every index
 * is wrapped last, as an integer, so no input reads outside the image.
 * Measured: docs/NUMERICS.md, section "Sampling the texture".
 *
 * DEGENERATE INPUT, defined and tested:
 *   - a non-finite u or v (NaN, +inf, -inf) is treated as 0 before wrapping.
 *     (u, v) = (0, 0) is the bottom-left corner, x = 0, y = 0: the
 *     bottom-left texel, stored (0, H-1), in every wrap mode.
 *   - a NULL image, NULL data, a size < 1 or above UVT_IMAGE_MAX_DIM, or a
 *     channel count outside 1..4 samples as UVT_COLOR_MISSING, opaque
 *     magenta (1, 0, 1, 1), the conventional "missing texture" colour.
 *   - a 1 x 1 image is a constant colour in every mode and filter.
 */
#ifndef UVTRACE_IMAGE_H
#define UVTRACE_IMAGE_H

#include "vec.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* Linear RGBA, straight (not premultiplied) alpha. */
typedef struct uvt_color {
    float r, g, b, a;
} uvt_color;

static inline uvt_color uvt_rgba(float r, float g, float b, float a)
{
    uvt_color c;
    c.r = r;
    c.g = g;
    c.b = b;
    c.a = a;
    return c;
}

/* What sampling or reading an invalid image returns: opaque magenta. */
#define UVT_COLOR_MISSING uvt_rgba(1.0f, 0.0f, 1.0f, 1.0f)

/* Limits checked before any allocation. */
#define UVT_IMAGE_MAX_DIM 65536                 /* width and height */
#define UVT_IMAGE_MAX_TEXELS (1L << 28)         /* width * height * channels */

/* width x height texels of `channels` floats (1 gray, 2 gray+alpha, 3 RGB,
 * 4 RGBA), rows top to bottom, interleaved: texel (x, y) channel c is
 * data[((size_t)y * width + x) * channels + c]. A 6 x 5 RGB image keeps
 * texel (2, 1) green at data[(1 * 6 + 2) * 3 + 1] = data[25]. */
typedef struct uvt_image {
    int width, height, channels;
    float *data;
} uvt_image;

/* Allocates a zero-filled image: uvt_image_new(&img, 640, 480, 3) holds
 * 921600 floats (3.5 MiB). The caller owns img->data: free it with
 * uvt_image_free.
 * Fails, leaving *img = {0, 0, 0, NULL}, with
 *   UVT_ERR_ARG    img is NULL, width or height < 1, channels not in 1..4;
 *   UVT_ERR_LIMIT  width or height > UVT_IMAGE_MAX_DIM (65536), or
 *                  width * height * channels > UVT_IMAGE_MAX_TEXELS (2^28,
 *                  1 GiB of floats), checked without overflow before
 *                  allocating: 65536 x 65536 x 4 is refused, not wrapped;
 *   UVT_ERR_NOMEM  the allocation failed. */
uvt_status uvt_image_new(uvt_image *img, int width, int height, int channels);

/* Frees img->data and zeroes *img; NULL and an empty image are no-ops, and
 * freeing twice is harmless. */
void uvt_image_free(uvt_image *img);

/* Pointer to texel (x, y); no bounds check. */
static inline float *uvt_image_texel(const uvt_image *img, int x, int y)
{
    return img->data + ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)img->channels;
}

typedef enum uvt_wrap { UVT_WRAP_REPEAT, UVT_WRAP_CLAMP, UVT_WRAP_MIRROR } uvt_wrap;

/* The texture filters. NEAREST and BILINEAR are the chapter's and are
 * described above; TRILINEAR and EWA filter over a footprint on a MIP
 * pyramid and are described in mip.h. */
typedef enum uvt_filter {
    UVT_FILTER_NEAREST,
    UVT_FILTER_BILINEAR,
    UVT_FILTER_TRILINEAR,
    UVT_FILTER_EWA
} uvt_filter;

/* The largest ratio of the major to the minor axis of an EWA footprint
 * ellipse when a sampler leaves max_anisotropy at 0. 16 is the largest
 * anisotropy GPU samplers offer, so it is what users compare against, and
 * it bounds the work of one lookup: the minor axis then spans one to two
 * texels of the level read and the major at most 32 (mip.h). */
#define UVT_DEFAULT_ANISOTROPY 16

/* The largest max_anisotropy honoured; larger values are clamped to it. */
#define UVT_MAX_ANISOTROPY 64

/* How to sample: the filter, a wrap mode for each axis (wrap_u along rows,
 * wrap_v up the image), and for UVT_FILTER_EWA the largest ratio of the
 * footprint ellipse's axes (mip.h). max_anisotropy = 0, what a 3-field
 * initializer { filter, wrap_u, wrap_v } gives, and NaN or a negative value
 * mean UVT_DEFAULT_ANISOTROPY; values in (0, 1] mean 1 (every footprint made
 * round); values above UVT_MAX_ANISOTROPY mean UVT_MAX_ANISOTROPY. */
typedef struct uvt_sampler {
    uvt_filter filter;
    uvt_wrap wrap_u, wrap_v;
    float max_anisotropy;
} uvt_sampler;

/* The filter's name as scene files and the CLI spell it: "nearest",
 * "bilinear", "trilinear", "ewa"; "unknown" for any other value. Never
 * NULL, never free it. */
const char *uvt_filter_name(uvt_filter f);

/* The filter called name (one of the four names above, lower case, exactly)
 * into *out. False, and *out untouched, for any other string or NULL. */
bool uvt_filter_parse(const char *name, uvt_filter *out);

/* The colour of img at (u, v), channels expanded as in uvt_image_get. v = 0
 * is the bottom row. See the top of this header for the filters, the wrap
 * modes and the degenerate cases. On a 2 x 2 gray image stored 1 2 / 3 4:
 * nearest (0.25, 0.75) -> 1 (top-left), (0.25, 0.25) -> 3 (bottom-left);
 * bilinear (0.5, 0.5) -> 2.5, (0.5, 0.25) -> 3.5. Thread-safe (reads only). */
uvt_color uvt_image_sample(const uvt_image *img, uvt_sampler sampler, uvt_vec2 uv);

/* The same sampling at continuous pixel coordinates xy = (x, y): x to the
 * right, y DOWN, in texels, texel (i, j) covering [i, i+1) x [j, j+1) (the
 * same rule, on stored rows). It is uvt_image_sample(img, sampler,
 * (x / W, 1 - y / H)) in exact arithmetic wherever y is not an integer;
 * on a row boundary y = j the two differ, since v = 1 - j / H is the low
 * edge of stored row j - 1 counted from the bottom: pixel coordinates
 * close each row at its top, texture space at its bottom. There is no
 * division to round: the periods are W and H (2W, 2H for mirror) and fmod
 * reduces by them exactly; x - 0.5 and y - 0.5 are formed in double. (2.5, 0.5) on a 6 x 5 image is
 * the centre of texel (2, 0) in both filters. Non-finite x or y is treated
 * as 0 (the top-left corner of the image). The warp (warp.h) samples this
 * way. */
uvt_color uvt_image_sample_px(const uvt_image *img, uvt_sampler sampler, uvt_vec2 xy);

/* THE TEXTBOOK VERSION, for teaching and comparison (as uvt_sphere_uv_chapter
 * is for the sphere map). The chapter says only that (u, v) in [0, 1]
 * index the texture, In[u][v]. This is that sentence taken literally on a
 * W x H image stored top to bottom, as most texts then write it, and for
 * bilinear the weights as four products (those of quad.h's P(a, b)):
 *   wrap      s = u - floor(u) (repeat), u clamped to [0, 1] (clamp),
 *             t = u - 2 floor(u / 2) then 2 - t if t > 1 (mirror); the
 *             same for v; in uvt_real;
 *   position  x = s W, y = (1 - t) H (stored rows, from the top), in
 *             uvt_real;
 *   nearest   texel (floor(x), floor(y));
 *   bilinear  i0 = floor(x), fx = x - i0, the same for y, and
 *             (1-fx)(1-fy) T(i0, j0) + fx (1-fy) T(i0+1, j0)
 *               + (1-fx) fy T(i0, j0+1) + fx fy T(i0+1, j0+1), in float.
 * The integer indices (0 .. N here) are then wrapped by the sampler's mode,
 * so no read leaves the image; as for uvt_image_sample, non-finite u or v
 * is 0, an invalid image gives UVT_COLOR_MISSING, TRILINEAR and EWA sample
 * as BILINEAR and any other filter as NEAREST. Where the two differ, with
 * worked numbers (2 x 2 gray image stored 1 2 / 3 4, repeat unless said):
 *   - Texel centres. The textbook blend puts texel i at x = i, its corner;
 *     the exact one at i + 0.5, its centre. So bilinear (0.5, 0.5) is 4
 *     here, 2.5 exact; at the top-left texel's centre (0.25, 0.75) it is
 *     2.5, the mean of all four, where the exact one gives 1. Inside
 *     [0, 1] the textbook image is the exact one moved by half a texel:
 *     textbook(u, v) = exact(u + 0.5 / W, v - 0.5 / H), up to rounding.
 *     Nearest agrees on every texel centre.
 *   - Rows from the bottom. Flipping the coordinate, (1 - v) H, closes a
 *     row's interval at its top, not at its bottom: nearest at v = 0.5 is
 *     the bottom row here, the top row exact (the row of v = r / H is row
 *     r - 1 from the bottom, not r). And v = 0 gives y = H, which repeat
 *     wraps to the TOP row; the exact one reads the bottom row.
 *   - Wrap, and rounding near 1.0. s = u - floor(u) is 1.0 for a tiny
 *     negative u (u = -1e-30: x = W, column 0 under repeat where the exact
 *     one gives W - 1), and 1 - v is 1.0 for 0 < v <= 2^-54 = 5.6e-17 in
 *     double, 2^-25 = 3.0e-8 in float (v = 1e-20; in float v = 1e-8 too),
 *     so under repeat such a v reads the top row. floor(x) of a product that rounded up onto an integer
 *     reads the next texel (the exact sampler corrects it).
 *   - Large textures in float. x = s W and 1 - v are rounded in float: on
 *     an axis of N texels each rounding moves the fraction by up to
 *     N FLT_EPSILON / 4 texels (2e-3 for N = 65535), and a lookup between
 *     a 0 and a 1 texel is off by as much; the exact sampler forms the
 *     position in double.
 *   - The four-weight blend returns a constant texture inexactly; the
 *     exact lerps never do.
 * Measured: docs/NUMERICS.md, section "Sampling the texture"; make bench. */
uvt_color uvt_image_sample_chapter(const uvt_image *img, uvt_sampler sampler, uvt_vec2 uv);

/* Texel (x, y) as a colour, channels expanded:
 *   1 channel  g       -> (g, g, g, 1)
 *   2 channels g, a    -> (g, g, g, a)
 *   3 channels r, g, b -> (r, g, b, 1)
 *   4 channels         -> (r, g, b, a)
 * Out of range (x, y) or an invalid image gives UVT_COLOR_MISSING. */
uvt_color uvt_image_get(const uvt_image *img, int x, int y);

/* Stores c into texel (x, y), keeping as many channels as the image has:
 *   1 channel  c.r (the red value, NOT a luminance: gray colours (g, g, g)
 *              and uvt_image_get's output store back unchanged; weigh the
 *              channels yourself if you want luminance)
 *   2 channels c.r, c.a
 *   3 channels c.r, c.g, c.b
 *   4 channels c.r, c.g, c.b, c.a
 * Out of range (x, y) or an invalid image: nothing is written. */
void uvt_image_set(uvt_image *img, int x, int y, uvt_color c);

/* sRGB transfer functions (IEC 61966-2-1), piecewise:
 *   to linear:  s <= 0.04045   ? s / 12.92  : ((s + 0.055) / 1.055)^2.4
 *   to sRGB:    l <= 0.0031308 ? 12.92 l    : 1.055 l^(1/2.4) - 0.055
 * Worked numbers: linear 0.5 -> sRGB 0.735357; sRGB 0.5 -> linear 0.214041;
 * 0.04045 -> 0.00313080 (the two pieces meet there); 0 -> 0, 1 -> 1.
 * Both clamp their argument to [0, 1] and map NaN to 0 (the curves are
 * defined on [0, 1] only; an HDR value above 1 encodes as 1). Evaluated in
 * double, rounded once to float. */
float uvt_srgb_to_linear(float v);
float uvt_linear_to_srgb(float v);

/* uvt_srgb_to_linear(v / 255) for an 8-bit code, from a 256-entry static
 * constant table (no initialisation, so thread-safe without locks), each
 * entry the float nearest the exact value (checked against binary128): 0 -> 0,
 * 10 -> 0.003035, 128 -> 0.215861, 188 -> 0.502886, 255 -> 1. For
 * decoders: uvt_linear_to_srgb(uvt_srgb8_to_linear(k)) * 255, rounded,
 * gives k back for every k. */
float uvt_srgb8_to_linear(unsigned char v);

/* A flag of uvt_quantize8 and of the readers and writers of imageio.h: a
 * data texture (normal maps, masks), whose integer values are not sRGB
 * codes and are neither decoded nor encoded. */
#define UVT_IO_RAW 1u

/* The 8-bit code every 8-bit writer stores for a linear value v, the
 * inverse of uvt_srgb8_to_linear: clamped to [0, 1] (NaN gives 0),
 * sRGB-encoded unless flags has UVT_IO_RAW, then clamped again and
 * rounded to nearest. 0.5 -> sRGB 0.7354 -> 187.5... -> 188; with
 * UVT_IO_RAW 0.5 -> 127.5 -> 128. uvt_quantize8(uvt_srgb8_to_linear(k), 0)
 * is k for every k. */
unsigned char uvt_quantize8(float v, unsigned flags);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
