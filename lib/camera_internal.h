/* camera_internal.h - what the renderer (lib/render.c, lib/explain.c)
 * shares with the camera (lib/camera.c): the camera's frame, made once per
 * render instead of once per sample. Not installed. */
#ifndef UVT_CAMERA_INTERNAL_H
#define UVT_CAMERA_INTERNAL_H

#include "uvtrace/camera.h"

/* The eye, the orthonormal frame (w the view direction, right, up) and the
 * image plane's half sizes at distance 1, with the fallbacks of camera.h
 * applied: everything a ray of the camera needs but its pixel position.
 * Making it takes a tangent and two normalizations: 280 of the 476
 * instructions of a ray differential in the double build (callgrind). */
typedef struct uvt__camera_frame {
    uvt_vec3 eye, w, right, up;
    uvt_real half_w, half_h;
    uvt_real width, height;
} uvt__camera_frame;

void uvt__camera_frame_of(const uvt_camera *cam, uvt__camera_frame *f);

/* uvt_camera_ray_differential(cam, px, py) for f = the frame of cam: the
 * same operations, so the same bits. */
uvt_ray_differential uvt__camera_frame_differential(const uvt__camera_frame *f, uvt_real px, uvt_real py);

#endif
