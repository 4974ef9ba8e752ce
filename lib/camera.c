/* camera.c - the pinhole camera: continuous pixel position -> primary ray,
 * the first step of the pipeline (pixel -> ray), and the ray's
 * differentials (how its direction changes from one pixel to the next). The
 * formulas, worked numbers and the fallbacks for degenerate cameras are
 * documented in uvtrace/camera.h. */
#include "uvtrace/camera.h"

#include "camera_internal.h"

typedef uvt__camera_frame camera_frame;

static camera_frame frame_of(const uvt_camera *cam)
{
    camera_frame f;
    f.eye = cam->eye;
    uvt_real vfov = cam->vfov_deg;
    int width = cam->width > 0 ? cam->width : 1;
    int height = cam->height > 0 ? cam->height : 1;

    /* View direction; eye == look_at has none, so look down -z. */
    f.w = uvt_v3_normalize(uvt_v3_sub(cam->look_at, cam->eye));
    if (uvt_v3_is_zero(f.w)) f.w = uvt_v3(0, 0, -1);

    /* right = w x up; when up is zero, non-finite or parallel to w the cross
     * product vanishes (or is NaN, which normalize turns into zero): fall
     * back to +y, or to -z when w is within about 25 degrees of the y axis,
     * which is then far from parallel to w. */
    f.right = uvt_v3_normalize(uvt_v3_cross(f.w, cam->up));
    if (uvt_v3_is_zero(f.right)) {
        uvt_vec3 alt = uvt_abs(f.w.y) > UVT_R(0.9) ? uvt_v3(0, 0, -1) : uvt_v3(0, 1, 0);
        f.right = uvt_v3_normalize(uvt_v3_cross(f.w, alt));
    }
    f.up = uvt_v3_cross(f.right, f.w); /* unit: right and w are orthonormal */

    if (!(vfov > 0 && vfov < 180)) vfov = 45;
    f.half_h = uvt_tan(vfov * (UVT_PI / 360));
    f.half_w = f.half_h * ((uvt_real)width / (uvt_real)height);
    f.width = (uvt_real)width;
    f.height = (uvt_real)height;
    return f;
}

/* The unnormalized direction w + sx right + sy up through (px, py): the
 * image plane at distance 1, x from -half_w (left) to +half_w, y from
 * +half_h (top row, py = 0) to -half_h (py = height). */
static uvt_vec3 plane_point(const camera_frame *f, uvt_real px, uvt_real py)
{
    uvt_real sx = (2 * px / f->width - 1) * f->half_w;
    uvt_real sy = (1 - 2 * py / f->height) * f->half_h;
    return uvt_v3_add(f->w, uvt_v3_add(uvt_v3_scale(f->right, sx), uvt_v3_scale(f->up, sy)));
}

uvt_ray uvt_camera_ray(const uvt_camera *cam, uvt_real px, uvt_real py)
{
    camera_frame f = frame_of(cam);
    uvt_vec3 dir = uvt_v3_normalize(plane_point(&f, px, py));
    if (uvt_v3_is_zero(dir)) dir = f.w;
    return uvt_ray_make(cam->eye, dir);
}

void uvt__camera_frame_of(const uvt_camera *cam, uvt__camera_frame *f) { *f = frame_of(cam); }

/* D = d / |d| with d = w + sx right + sy up. Differentiating,
 *     dD = (dd - D (D . dd)) / |d|,
 * the part of dd perpendicular to D, over |d| (Igehy 1999, eq. 9 for a
 * normalized direction); dd/dpx = (2 half_w / width) right and
 * dd/dpy = -(2 half_h / height) up, since sx and sy are linear in px, py. */
uvt_ray_differential uvt__camera_frame_differential(const uvt__camera_frame *f, uvt_real px, uvt_real py)
{
    uvt_ray_differential rd;
    uvt_vec3 d = plane_point(f, px, py), dir = uvt_v3_normalize(d);
    uvt_vec3 ddx = uvt_v3_scale(f->right, 2 * f->half_w / f->width);
    uvt_vec3 ddy = uvt_v3_scale(f->up, -2 * f->half_h / f->height);
    uvt_real len = uvt_v3_length(d);

    rd.dorigin_dx = uvt_v3(0, 0, 0);
    rd.dorigin_dy = uvt_v3(0, 0, 0);
    if (uvt_v3_is_zero(dir)) {
        /* non-finite (px, py): the ray is w, and it has no neighbours */
        rd.ray = uvt_ray_make(f->eye, f->w);
        rd.ddir_dx = uvt_v3(0, 0, 0);
        rd.ddir_dy = uvt_v3(0, 0, 0);
        return rd;
    }
    rd.ray = uvt_ray_make(f->eye, dir);
    rd.ddir_dx = uvt_v3_scale(uvt_v3_sub(ddx, uvt_v3_scale(dir, uvt_v3_dot(dir, ddx))), 1 / len);
    rd.ddir_dy = uvt_v3_scale(uvt_v3_sub(ddy, uvt_v3_scale(dir, uvt_v3_dot(dir, ddy))), 1 / len);
    return rd;
}

uvt_ray_differential uvt_camera_ray_differential(const uvt_camera *cam, uvt_real px, uvt_real py)
{
    camera_frame f = frame_of(cam);
    return uvt__camera_frame_differential(&f, px, py);
}
