/* uvtrace.h - ray-traced texture mapping in C99: the umbrella header.
 *
 * A ray tracer supplies the inverse map from an output pixel to a point on a
 * model; uvtrace supplies the rest, from that point to texture coordinates
 * (u, v) and from (u, v) to a colour. The headers follow the flow of data:
 *
 *   pixel -> ray -> hit -> (u, v) -> texel -> colour
 *   camera.h ray.h  sphere.h        image.h
 *                   triangle.h      (sampling)
 *                   quad.h, mesh.h
 *
 * plus mip.h (MIP pyramids, trilinear and EWA lookups over a footprint),
 * warp.h (the chapter's inverse-mapping image warp), imageio.h (image
 * files), and for whole scenes scene.h (what a scene holds, and its file
 * format), obj.h (OBJ meshes), render.h (BVH, shading, AOVs) and
 * footprint.h (how much texture a pixel covers, for filtered lookups).
 *
 * CONVENTIONS - stated here once, and tested in tests/test_conventions.c.
 *
 *  1. Space is right-handed; y is up. Angles are radians, except the camera's
 *     field of view, which a person types in degrees.
 *  2. A ray is origin + t dir with dir of any non-zero length. A hit counts
 *     only when tmin < t < tmax (both ends open). Hit tests return bool and
 *     write their uvt_hit * (which may be NULL) only when they return true.
 *  3. Sphere map (chapter section 15.1): theta is measured in the horizontal
 *     x-z plane from the +x axis, phi from the south pole (0, -r, 0) to the
 *     north pole (0, +r, 0):
 *         x(theta, phi) = c + r (cos theta sin phi, -cos phi, -sin theta sin phi)
 *         u = (theta + pi) / 2 pi,   v = phi / pi.
 *     So +x is u = 0.5, +z is u = 0.25, -z is u = 0.75, and -x is the seam:
 *     u is always in [0, 1), the seam reads u = 0 (never 1). At the poles
 *     themselves u is 0.5. v = 0 at the south pole, 1 at the north pole.
 *  4. Barycentric coordinates are (s, t, w), the weights of p0, p1, p2:
 *     x = s p0 + t p1 + w p2 with s + t + w = 1, and
 *     u_x = s u_0 + t u_1 + w u_2 (section 15.2).
 *  5. A quad is a bilinear patch p0 = P(0,0), p1 = P(1,0), p2 = P(1,1),
 *     p3 = P(0,1), the order of an OBJ face:
 *     P(a, b) = (1-a)(1-b) p0 + a(1-b) p1 + a b p2 + (1-a) b p3,
 *     and per-vertex (u, v) are interpolated with the same weights.
 *  6. Texture space: (0, 0) is the image's bottom-left corner, (1, 1) its
 *     top-right; u runs along rows, v up the image. The same rule on both
 *     axes: x = u W from the left, y = v H from the bottom (continuous
 *     texel coordinates), and column i covers x in [i, i + 1), row r from
 *     the bottom y in [r, r + 1), each closed at its low end. Images are
 *     stored rows top to bottom, so row r is stored row j = H - 1 - r, and
 *     texel (i, j) has its centre at u = (i + 0.5) / W, v = 1 - (j + 0.5) / H.
 *     Nearest takes column floor(x), row floor(y), each wrapped; bilinear
 *     blends the four texels around (x - 0.5, y - 0.5). So v = 0 is the
 *     bottom row in every wrap mode, and v = 1 is the bottom row under
 *     repeat, the top row under clamp and mirror (as u = 1 is the left
 *     column under repeat, the right one under clamp and mirror).
 *  7. Colours are linear RGBA floats inside the library. 8-bit files are
 *     sRGB-encoded: decoded when read and encoded when written (unless a
 *     file is a data texture, UVT_IO_RAW). Float files (PFM, EXR, HDR) are
 *     linear.
 *  8. Functions that can fail return uvt_status (UVT_OK = 0) and never print;
 *     file readers also fill a uvt_diag with file:line:column. Every _new /
 *     _load has a _free that accepts NULL.
 *  9. uvt_real is double, or float in a `make REAL=float` build; both pass
 *     the same tests with tolerances derived from UVT_REAL_EPSILON.
 */
#ifndef UVTRACE_H
#define UVTRACE_H

#include "uvtrace/version.h"
#include "uvtrace/base.h"
#include "uvtrace/vec.h"
#include "uvtrace/ray.h"
#include "uvtrace/camera.h"
#include "uvtrace/sphere.h"
#include "uvtrace/triangle.h"
#include "uvtrace/quad.h"
#include "uvtrace/mesh.h"
#include "uvtrace/image.h"
#include "uvtrace/mip.h"
#include "uvtrace/warp.h"
#include "uvtrace/imageio.h"
#include "uvtrace/scene.h"
#include "uvtrace/obj.h"
#include "uvtrace/render.h"
#include "uvtrace/footprint.h"
#include "uvtrace/explain.h"

#endif
