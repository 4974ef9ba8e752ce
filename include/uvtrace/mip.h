/* uvtrace/mip.h - MIP pyramids and filtered texture lookups: what a pixel
 * sees of a texture when the texture is smaller on screen than it is in
 * memory.
 *
 * WHY. uvt_image_sample reads a texture at one point. When a pixel covers
 * many texels (a floor going to the horizon, a warp that shrinks its
 * input), one point per pixel picks an arbitrary texel among them, and a
 * fine pattern turns into moire. The pixel should show the AVERAGE of the
 * texels it covers. Averaging them one by one costs as many reads as
 * texels; a MIP pyramid (Williams 1983, "Pyramidal parametrics") stores
 * the averages in advance, each level half the size of the one below, so a
 * lookup reads a few texels of the level whose texels are as large as the
 * pixel's footprint.
 *
 * THE PYRAMID. Level 0 is a copy of the image; level l + 1 has
 *     W' = max(1, floor(W / 2)),   H' = max(1, floor(H / 2))
 * texels (the rounding of OpenGL and pbrt), down to a 1 x 1 level holding
 * the mean colour: 1 + floor(log2(max(W, H))) levels. Worked numbers:
 * 1024 x 1024 has 11 levels (1024, 512, ..., 2, 1), 1000 x 600 has 10
 * (1000x600, 500x300, 250x150, 125x75, 62x37, 31x18, 15x9, 7x4, 3x2, 1x1),
 * 7 x 1 has 3 (7x1, 3x1, 1x1). Levels are linear float, with the base's
 * channel count. Memory: a square power of two needs
 * (1 + 1/4 + 1/16 + ...) < 4/3 of the base; other shapes a little more
 * (1000 x 600: 1.3332; a strip N x 1 tends to 2, its levels halving along
 * one axis only).
 *
 * How a level is reduced: separably, along x then along y, with the same
 * filter on each axis. Output texel i of an axis of n input texels
 * (n' output texels, s = n / n') is centred at c = (i + 0.5) s input
 * texels and is the average of the input under a tent (triangle) of
 * half-width s about c, each input texel weighted by the area of the tent
 * over it. For every even n, s = 2 and the weights are
 *     1/8, 3/8, 3/8, 1/8   on texels 2i - 1, 2i, 2i + 1, 2i + 2,
 * exact in binary. For odd n (n = 2m + 1 -> m texels) s = 2 + 1/m is not an
 * integer: the tent then straddles 4 to 8 texels (7 for 3 -> 1) with
 * weights that vary from texel to texel but still sum to 1. A tent is the
 * smallest such filter that blends neighbours across the 2 x 2 block it
 * reduces, which a box average (1/2, 1/2) never does: a box keeps aliasing
 * that the tent removes, and a box never reads past the image, so it could
 * not honour the wrap modes, which the tent does:
 *
 * BORDERS. Texels 2i - 1 and 2i + 2 can lie outside the image (i = 0 reads
 * texel -1, i = n' - 1 reads texel n); they are read through the wrap mode
 * passed to uvt_mipmap_build, with the index code of uvt_image_sample:
 * repeat reads the opposite edge (a tiling texture stays seamless at every
 * level), clamp and mirror read the edge texel itself (for these 4-tap
 * kernels the two coincide; they differ on odd sizes, whose kernels reach
 * two texels out). Pass the wrap modes the texture will be sampled with.
 *
 * EXACTNESS. Each weighted sum is formed in double in the difference form
 *     t_ref + sum_k w_k (t_k - t_ref),     t_ref the tap with the largest w,
 * so a constant texture is exactly constant at every level, every size and
 * every wrap mode (every difference is 0, whatever the weights' rounding),
 * including an infinite constant. The mean is preserved to rounding in
 * repeat mode (each input texel's weights sum to 1/2 per axis); clamp and
 * mirror weigh the edge texels a little more.
 *
 * THE FOOTPRINT. A pixel at screen position (x, y) sees the texture at
 * (u(x, y), v(x, y)). Its neighbours one pixel to the right and one pixel
 * down see it at about (u, v) + duv_dx and (u, v) + duv_dy, the partial
 * derivatives of (u, v) with respect to x and y (from ray differentials in
 * the renderer, from the inverse map's Jacobian in the warp). Those two
 * vectors are the footprint: they span the parallelogram of texture the
 * pixel stands for. In texels of level 0 they are
 *     a = (du/dx W, -dv/dx H),   b = (du/dy W, -dv/dy H)
 * (stored rows run down the image while v runs up, hence the minus; the
 * levels address their texels by the rule of CONVENTIONS 6 as level 0 does).
 *
 * TRILINEAR (isotropic). The footprint's size is its larger axis,
 * L = max(|a|, |b|) texels, and the level is lod = log2(L): L texels of
 * level 0 are one texel of level log2(L). The two levels around lod are
 * sampled bilinearly (uvt_image_sample on each, so CONVENTIONS 6 holds on
 * every level) and blended: colour = lerp(level floor(lod), level
 * floor(lod) + 1, lod - floor(lod)). Worked numbers on a 1024 x 1024
 * texture: du/dx = 1/256, dv/dy = 1/1024 (the other derivatives 0):
 * a = (4, 0), b = (0, -1), L = 4 texels, lod = 2: level 2 (256 x 256)
 * alone. du/dx = 3/1024: L = 3, lod = 1.585: 41.5% of level 1 and 58.5% of
 * level 2. L <= 1 (the pixel is smaller than a texel: magnification) gives
 * lod = 0, exactly the bilinear lookup of level 0. A large L stops at the
 * top level, the mean colour. Trilinear uses the larger axis, so a
 * footprint long in one direction and thin in the other (a floor seen at a
 * grazing angle) is blurred in both: that is what EWA fixes.
 *
 * EWA (elliptical weighted average; Heckbert 1989, "Fundamentals of Texture
 * Mapping and Image Warping", section 3.5.8; the form of pbrt-v4's
 * MIPMap::EWA). The footprint is the ellipse { a s + b t : s^2 + t^2 <= 1 },
 * the image of the pixel's unit disc under the Jacobian J = [a b]. Its
 * matrix is M = J J^T = [a.x^2 + b.x^2, a.x a.y + b.x b.y; ..., a.y^2 +
 * b.y^2]: a texel at offset p from the lookup lies inside when
 * p^T M^-1 p <= 1, and the ellipse's semi-axes are the square roots of M's
 * eigenvalues, major = sqrt(lmax), minor = sqrt(lmin) (lmin = det(J)^2 /
 * lmax, without the cancellation of a c - b^2).
 *   1. Anisotropy clamp: when major > k minor, k = the sampler's
 *      max_anisotropy (default UVT_DEFAULT_ANISOTROPY = 16, see image.h),
 *      the minor axis is widened to major / k (M gains (lmin' - lmin) times
 *      the projection onto the minor axis), so no lookup reads more than
 *      about 2 k texels along the major axis: a footprint 4 texels by 0 (a
 *      line) becomes 4 by 0.25.
 *   2. Level: from the (clamped) minor axis, lod = log2(minor) (0 when
 *      minor < 1): on that level the ellipse is 1 to 2 texels across its
 *      minor axis and at most 2 k along its major axis.
 *   3. On each of the two levels around lod (blended as for trilinear) the
 *      ellipse is scaled to that level's texels (by W_l / W and H_l / H) and
 *      the unit circle of a bilinear reconstruction is added to it,
 *      Q = S M S + I (Heckbert: the variances of the prefilter and of the
 *      reconstruction filter add). Every texel centre inside Q's ellipse
 *      (r^2 = p^T Q^-1 p < 1) is weighted by the Gaussian
 *      exp(-2 r^2) - exp(-2) (0 on the ellipse; alpha = 2 as in pbrt; read
 *      from a table of 1025 values, linearly interpolated, within 4.8e-7),
 *      the weights are normalised, and the sum is formed in the difference
 *      form above, so a constant texture comes back exactly. Only texels
 *      inside are visited: row dy holds the chord
 *      dx = (q_b dy +- sqrt(det Q (q_c - dy^2))) / q_c. The texels are
 *      addressed through the sampler's wrap modes like any lookup. The
 *      loops are bounded: each chord and the rows are cut to one period of
 *      the level (only reached when a level is smaller than the footprint,
 *      near the top of a thin strip's pyramid).
 * Worked numbers on a 1024 x 1024 texture: du/dx = 16/1024, dv/dy = 1/1024:
 * a = (16, 0), b = (0, -1), major 16, minor 1, within k = 16, lod = 0;
 * Q = diag(257, 2) on level 0: rows dy = -1, 0, 1 and chords of
 * +-sqrt(257 (1 - dy^2 / 2)) = +-11.3 and +-16.03 texels: 79 texels read
 * when the lookup falls on a texel centre. du/dx = 64/1024 (major 64): the
 * clamp widens the minor axis to 64 / 16 = 4, lod = 2, and on level 2 the
 * ellipse is again 16 by 1 texels: the same 79 reads. A footprint with
 * major <= 1 texel (magnification) gives exactly the bilinear lookup of
 * level 0, so EWA, like trilinear, steps from bilinear at major = 1 (by at
 * most the difference between a bilinear read and a 2-texel-wide
 * Gaussian).
 *
 * DEGENERATE FOOTPRINTS, defined and tested: zero (0, 0, 0, 0) -> the
 * bilinear lookup of level 0, bit for bit; NaN or infinite components ->
 * the same (nothing is known about the footprint); finite but so large that
 * it overflows in texels (1e300), or larger than the texture -> the top
 * level, the texture's mean colour; a footprint of zero area (b = 0, or
 * a parallel to b) -> EWA clamps it to major / k wide, trilinear does not
 * care. Every lookup returns a finite colour for finite texels.
 */
#ifndef UVTRACE_MIP_H
#define UVTRACE_MIP_H

#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* A MIP pyramid: levels[0] is a copy of the base image, levels[l] is
 * max(1, floor(W / 2^l)) x max(1, floor(H / 2^l)) (rounding at every step),
 * down to levels[n_levels - 1], 1 x 1. All levels have the base's channel
 * count. wrap_u and wrap_v are the wrap modes the reduction read borders
 * with. */
typedef struct uvt_mipmap {
    int n_levels;            /* level 0 is a copy of the base image */
    uvt_image *levels;       /* owned: n_levels images */
    uvt_wrap wrap_u, wrap_v; /* the wrap modes the reduction respected at borders */
} uvt_mipmap;

/* Builds the pyramid of base into *out (the top of this header describes
 * the reduction). The caller frees it with uvt_mipmap_free; base is not
 * kept (level 0 is a copy). Cost: about 4/3 of the base's memory, and one
 * pass over each level (BENCHMARKS.md has the time per megatexel).
 * Fails, leaving *out = {0}, with UVT_ERR_ARG (out NULL, base NULL or not a
 * valid image, as in image.h) or UVT_ERR_NOMEM. */
uvt_status uvt_mipmap_build(uvt_mipmap *out, const uvt_image *base, uvt_wrap wrap_u, uvt_wrap wrap_v);

/* Frees every level and zeroes *m. NULL and an empty (zeroed) pyramid are
 * no-ops; freeing twice is harmless. */
void uvt_mipmap_free(uvt_mipmap *m);

/* The number of texels in all levels: 1398101 for 1024 x 1024 (4/3 of
 * 1048576, less a third of a texel). 0 for NULL or an empty pyramid. */
size_t uvt_mipmap_texels(const uvt_mipmap *m);

/* The texture-space footprint of one sample: partial derivatives of (u, v)
 * with respect to the pixel coordinates x (right) and y (down), in (u, v)
 * units per pixel, already scaled by the caller for the sample count (with
 * n samples per pixel in a sqrt(n) x sqrt(n) pattern, the differentials of
 * one pixel divided by sqrt(n)). */
typedef struct uvt_footprint {
    uvt_vec2 duv_dx, duv_dy;
} uvt_footprint;

/* The filtered colour of the pyramid at (u, v).
 *   NEAREST, BILINEAR (and any unknown filter): exactly
 *     uvt_image_sample(&m->levels[0], sampler, uv); fp is ignored.
 *   TRILINEAR, EWA: as described at the top of this header, with
 *     sampler.max_anisotropy for EWA (image.h: 0 = 16).
 * A non-finite footprint gives the bilinear lookup of level 0. Addressing,
 * wrap modes and non-finite (u, v) are those of uvt_image_sample on every
 * level; sample with the wrap modes the pyramid was built with.
 * *lod (may be NULL) receives the continuous MIP level used: 0 for nearest
 * and bilinear and for magnification, up to n_levels - 1. An invalid or
 * NULL pyramid gives UVT_COLOR_MISSING and lod 0. Thread-safe (reads only).
 * Worked numbers: 1024 x 1024, TRILINEAR, fp = ((1/256, 0), (0, 1/1024))
 * -> lod 2, the bilinear lookup of level 2. */
uvt_color uvt_mipmap_sample(const uvt_mipmap *m, uvt_sampler sampler, uvt_vec2 uv, uvt_footprint fp,
                            float *lod);

/* The same lookup at level-0 pixel coordinates xy (x right, y DOWN, as
 * uvt_image_sample_px), with the footprint in level-0 PIXELS per output
 * pixel (y down, so no sign flip): the warp's convention. Level l is read
 * at xy scaled by (W_l / W, H_l / H) after reducing xy by whole periods.
 * NEAREST and BILINEAR are exactly uvt_image_sample_px on level 0. The
 * worked numbers above read: fp = ((4, 0), (0, 1)) -> lod 2. */
uvt_color uvt_mipmap_sample_px(const uvt_mipmap *m, uvt_sampler sampler, uvt_vec2 xy, uvt_footprint fp,
                               float *lod);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
