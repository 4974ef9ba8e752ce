/* uvtrace/camera.h - pipeline step 1: a pixel gives a ray.
 *
 *   pixel -> ray -> hit -> (u, v) -> texel -> colour
 *   camera.h
 *
 * A ray tracer supplies the inverse map from an output pixel to the scene;
 * this is its first half, from a pixel position to the ray through it (the
 * hit tests of sphere.h, triangle.h and quad.h do the second half). The
 * scene holds one camera (scene.h), and uvt_render takes one apart from the
 * scene (render.h), so that a preview can move it without rebuilding
 * anything.
 *
 * THE FORMULA. A pinhole at `eye` looking at `look_at`;
 * w = normalize(look_at - eye) is the view direction, r = normalize(w x up)
 * points to the right of the image and s = r x w to its top. The image
 * plane is at distance 1 with half-height h = tan(vfov_deg / 2) and
 * half-width h * width / height, so continuous pixel (px, py), with (0, 0)
 * the top-left corner and y down, gives
 *     dir = normalize(w + (2 px / width - 1) h (width / height) r
 *                       + (1 - 2 py / height) h s).
 * Worked numbers: eye <0 0 0>, look_at <0 0 -1>, up <0 1 0>, vfov 90 degrees
 * (h = 1), 200 x 100 pixels (so the half-width is 2):
 *     (100, 50), the image centre      -> dir <0 0 -1>
 *     (0, 0), the top-left corner      -> <-2 1 -1> / sqrt 6
 *                                       = <-0.8165 0.4082 -0.4082>
 *     (200, 100), bottom-right corner  -> <2 -1 -1> / sqrt 6
 *     (150, 50), halfway to the right  -> <1 0 -1> / sqrt 2 (45 degrees).
 * The origin of every ray is the eye. Degenerate cameras never give NaN:
 *     eye == look_at (or a non-finite difference)  -> w = <0 0 -1>;
 *     up parallel to w, zero or non-finite          -> up = <0 1 0>, or
 *                                                     <0 0 -1> when |w.y| > 0.9;
 *     vfov_deg not in (0, 180) or NaN               -> 45 degrees;
 *     width or height < 1                           -> 1;
 *     non-finite px, py                             -> dir = w.
 * The scene loader rejects such cameras; the fallbacks exist for the C API.
 */
#ifndef UVTRACE_CAMERA_H
#define UVTRACE_CAMERA_H

#include "ray.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* A pinhole camera. Pixel (px, py) with (0, 0) the top-left corner of the
 * image and (width, height) the bottom-right, continuous coordinates:
 * the centre of pixel (i, j) is (i + 0.5, j + 0.5). */
typedef struct uvt_camera {
    uvt_vec3 eye, look_at, up;
    uvt_real vfov_deg; /* vertical field of view, degrees, in (0, 180) */
    int width, height; /* pixels */
} uvt_camera;

/* The primary ray through continuous pixel position (px, py): origin = eye,
 * unit dir, never NaN; the formula, worked numbers and fallbacks are at the
 * top of this header. */
uvt_ray uvt_camera_ray(const uvt_camera *cam, uvt_real px, uvt_real py);

/* A ray with its differentials (Igehy, "Tracing Ray Differentials",
 * SIGGRAPH 1999): how its origin and direction change when the pixel
 * position moves, per pixel in x (right) and in y (down). A texture filter
 * needs them to know how much of the texture one pixel covers
 * (uvtrace/footprint.h). For several samples per pixel the renderer scales
 * them by the size of a sample's stratum (1 / gx, 1 / gy; render.h), so the
 * filter shrinks as the sample count grows. */
typedef struct uvt_ray_differential {
    uvt_ray ray;                     /* the ray itself */
    uvt_vec3 dorigin_dx, dorigin_dy; /* d origin / d px, d py (scene units per pixel) */
    uvt_vec3 ddir_dx, ddir_dy;       /* d dir / d px, d py (per pixel) */
} uvt_ray_differential;

/* The primary ray through (px, py), exactly uvt_camera_ray(cam, px, py),
 * and its derivatives. The pinhole's origin does not move (dorigin = 0).
 * With d = w + sx r + sy s the unnormalized direction of the formula above
 * (sx, sy linear in px, py), dir = d / |d| and
 *     dd/dpx = (2 half_w / width) r,     dd/dpy = -(2 half_h / height) s,
 *     ddir/dpx = (dd/dpx - dir (dir . dd/dpx)) / |d|     (the same for py),
 * the part of dd perpendicular to dir, shrunk by |d|: a pixel subtends
 * less angle towards the corners of a wide image.
 * Worked numbers, the camera above (eye <0 0 0>, look_at <0 0 -1>,
 * up <0 1 0>, 90 degrees, 200 x 100, so half_w = 2, half_h = 1):
 *     (100, 50), the centre: dir <0 0 -1>, ddir_dx = <0.02 0 0>,
 *                            ddir_dy = <0 -0.02 0>;
 *     (0, 0), the corner:    d = <-2 1 -1>, |d| = sqrt 6,
 *         ddir_dx = (<0.02 0 0> - dir (-0.04 / sqrt 6)) / sqrt 6
 *                 = <1 1 -1> / (150 sqrt 6) = <0.002722 0.002722 -0.002722>.
 * A non-finite px or py gives the ray <eye, w> and zero differentials. */
uvt_ray_differential uvt_camera_ray_differential(const uvt_camera *cam, uvt_real px, uvt_real py);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
