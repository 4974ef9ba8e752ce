/* warp.c - the inverse-mapping image warp of the chapter's opening
 * (Out[x][y] = In[U(x, y)][V(x, y)]) and its built-in inverse maps: affine,
 * projective, quad-to-rectangle and rectangle-to-quad. Conventions and
 * worked numbers are in include/uvtrace/warp.h. */
#include <stdint.h>
#include <string.h>

#include "image_internal.h"
#include "internal.h"
#include "uvtrace/quad.h"
#include "uvtrace/warp.h"


/* Whether the float arrays of a and b overlap (compared as addresses). */
static bool storage_overlaps(const uvt_image *a, const uvt_image *b)
{
    uintptr_t a0 = (uintptr_t)a->data, b0 = (uintptr_t)b->data;
    uintptr_t a1 = a0 + (size_t)a->width * (size_t)a->height * (size_t)a->channels * sizeof(float);
    uintptr_t b1 = b0 + (size_t)b->width * (size_t)b->height * (size_t)b->channels * sizeof(float);
    return a0 < b1 && b0 < a1;
}

static bool filtered(uvt_filter f) { return f == UVT_FILTER_TRILINEAR || f == UVT_FILTER_EWA; }

/* map's derivative along one axis by a central difference over one output
 * pixel, (map(p + d/2) - map(p - d/2)), one-sided where one side has no
 * preimage, 0 where neither has (warp.h). */
static uvt_vec2 central_difference(uvt_inverse_map map, void *user, uvt_vec2 p, uvt_vec2 at, uvt_vec2 half)
{
    uvt_vec2 a, b;
    bool ha = map(user, uvt_v2_add(p, half), &a) && uvt_v2_is_finite(a);
    bool hb = map(user, uvt_v2_sub(p, half), &b) && uvt_v2_is_finite(b);
    if (ha && hb) return uvt_v2_sub(a, b);
    if (ha) return uvt_v2_scale(uvt_v2_sub(a, at), 2);
    if (hb) return uvt_v2_scale(uvt_v2_sub(at, b), 2);
    return uvt_v2(0, 0);
}

/* The chapter's loop: one visit, one colour per output pixel; with a
 * filtered sampler, over the pixel's footprint in a pyramid of in. */
static uvt_status warp_core(const uvt_image *in, uvt_image *out, uvt_sampler sampler, uvt_inverse_map map,
                            uvt_inverse_jacobian jacobian, void *user, uvt_color background)
{
    int i, j;
    bool filt = filtered(sampler.filter);
    uvt_mipmap mip;
    if (!uvt__image_ok(in) || !uvt__image_ok(out) || (!map && !jacobian) || storage_overlaps(in, out))
        return UVT_ERR_ARG;
    memset(&mip, 0, sizeof mip);
    if (filt) {
        uvt_status st = uvt_mipmap_build(&mip, in, sampler.wrap_u, sampler.wrap_v);
        if (st != UVT_OK) return st;
    }
    for (j = 0; j < out->height; j++)
        for (i = 0; i < out->width; i++) {
            uvt_vec2 centre = uvt_v2((uvt_real)i + UVT_R(0.5), (uvt_real)j + UVT_R(0.5)), src;
            uvt_color c = background;
            uvt_footprint fp;
            bool hit;
            fp.duv_dx = fp.duv_dy = uvt_v2(0, 0);
            if (jacobian) {
                hit = jacobian(user, centre, &src, &fp) && uvt_v2_is_finite(src);
            } else {
                hit = map(user, centre, &src) && uvt_v2_is_finite(src);
                if (hit && filt) {
                    fp.duv_dx = central_difference(map, user, centre, src, uvt_v2(UVT_R(0.5), 0));
                    fp.duv_dy = central_difference(map, user, centre, src, uvt_v2(0, UVT_R(0.5)));
                }
            }
            if (hit)
                c = filt ? uvt_mipmap_sample_px(&mip, sampler, src, fp, NULL)
                         : uvt_image_sample_px(in, sampler, src);
            uvt_image_set(out, i, j, c);
        }
    uvt_mipmap_free(&mip);
    return UVT_OK;
}

uvt_status uvt_warp(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                    uvt_inverse_map map, void *user, uvt_color background)
{
    if (!map) return UVT_ERR_ARG;
    return warp_core(in, out, sampler, map, NULL, user, background);
}

uvt_status uvt_warp_jacobian(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                             uvt_inverse_jacobian jacobian, void *user, uvt_color background)
{
    if (!jacobian) return UVT_ERR_ARG;
    return warp_core(in, out, sampler, NULL, jacobian, user, background);
}

/* ------------------------------------------------------------------------
 * Affine. */

static uvt_affine affine6(uvt_real a, uvt_real b, uvt_real c, uvt_real d, uvt_real e, uvt_real f)
{
    uvt_affine m;
    m.m[0][0] = a;
    m.m[0][1] = b;
    m.m[0][2] = c;
    m.m[1][0] = d;
    m.m[1][1] = e;
    m.m[1][2] = f;
    return m;
}

uvt_affine uvt_affine_identity(void) { return affine6(1, 0, 0, 0, 1, 0); }

uvt_affine uvt_affine_translate(uvt_real tx, uvt_real ty) { return affine6(1, 0, tx, 0, 1, ty); }

uvt_affine uvt_affine_scale(uvt_real sx, uvt_real sy) { return affine6(sx, 0, 0, 0, sy, 0); }

uvt_affine uvt_affine_rotate(uvt_real angle, uvt_vec2 center)
{
    uvt_real c = uvt_cos(angle), s = uvt_sin(angle);
    if (uvt_abs(c) < UVT_REAL_EPSILON) c = 0;
    if (uvt_abs(s) < UVT_REAL_EPSILON) s = 0;
    /* translate(c) * R * translate(-c): p' = c + R (p - c), R = [c s; -s c] */
    return affine6(c, s, center.x - (c * center.x + s * center.y),
                   -s, c, center.y - (-s * center.x + c * center.y));
}

uvt_affine uvt_affine_mul(uvt_affine a, uvt_affine b)
{
    uvt_affine r;
    int i;
    for (i = 0; i < 2; i++) {
        r.m[i][0] = a.m[i][0] * b.m[0][0] + a.m[i][1] * b.m[1][0];
        r.m[i][1] = a.m[i][0] * b.m[0][1] + a.m[i][1] * b.m[1][1];
        r.m[i][2] = a.m[i][0] * b.m[0][2] + a.m[i][1] * b.m[1][2] + a.m[i][2];
    }
    return r;
}

uvt_vec2 uvt_affine_apply(uvt_affine a, uvt_vec2 p)
{
    return uvt_v2(a.m[0][0] * p.x + a.m[0][1] * p.y + a.m[0][2], a.m[1][0] * p.x + a.m[1][1] * p.y + a.m[1][2]);
}

bool uvt_affine_invert(uvt_affine a, uvt_affine *inv)
{
    uvt_real A = a.m[0][0], B = a.m[0][1], C = a.m[1][0], D = a.m[1][1];
    uvt_real ad = A * D, bc = B * C, det = ad - bc, k;
    uvt_affine r;
    int i, j;
    /* The computed det is within about epsilon (|ad| + |bc|) of the true
     * one; a det no larger than that is indistinguishable from 0. */
    if (!uvt_real_is_finite(det) || !(uvt_abs(det) > 4 * UVT_REAL_EPSILON * (uvt_abs(ad) + uvt_abs(bc)))) return false;
    k = 1 / det;
    r.m[0][0] = D * k;
    r.m[0][1] = -B * k;
    r.m[1][0] = -C * k;
    r.m[1][1] = A * k;
    r.m[0][2] = -(r.m[0][0] * a.m[0][2] + r.m[0][1] * a.m[1][2]);
    r.m[1][2] = -(r.m[1][0] * a.m[0][2] + r.m[1][1] * a.m[1][2]);
    for (i = 0; i < 2; i++)
        for (j = 0; j < 3; j++)
            if (!uvt_real_is_finite(r.m[i][j])) return false;
    if (inv) *inv = r;
    return true;
}

bool uvt_affine_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    uvt_vec2 p;
    if (!user) return false;
    p = uvt_affine_apply(*(const uvt_affine *)user, out_xy);
    if (!uvt_v2_is_finite(p)) return false;
    *in_xy = p;
    return true;
}

bool uvt_affine_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    const uvt_affine *a = (const uvt_affine *)user;
    if (!uvt_affine_map(user, out_xy, in_xy)) return false;
    jac->duv_dx = uvt_v2(a->m[0][0], a->m[1][0]);
    jac->duv_dy = uvt_v2(a->m[0][1], a->m[1][1]);
    return true;
}

uvt_status uvt_warp_affine(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                           uvt_affine forward, uvt_color background)
{
    uvt_affine inverse;
    if (!uvt_affine_invert(forward, &inverse)) return UVT_ERR_ARG;
    return uvt_warp_jacobian(in, out, sampler, uvt_affine_map_jacobian, &inverse, background);
}

/* ------------------------------------------------------------------------
 * Homographies. */

uvt_homography uvt_homography_from_affine(uvt_affine a)
{
    uvt_homography h;
    int j;
    for (j = 0; j < 3; j++) {
        h.m[0][j] = a.m[0][j];
        h.m[1][j] = a.m[1][j];
        h.m[2][j] = j == 2 ? 1 : 0;
    }
    return h;
}

bool uvt_homography_apply(uvt_homography h, uvt_vec2 p, uvt_vec2 *out)
{
    uvt_real X = h.m[0][0] * p.x + h.m[0][1] * p.y + h.m[0][2];
    uvt_real Y = h.m[1][0] * p.x + h.m[1][1] * p.y + h.m[1][2];
    uvt_real w = h.m[2][0] * p.x + h.m[2][1] * p.y + h.m[2][2];
    uvt_vec2 r;
    if (!(w > 0) || !uvt_real_is_finite(w)) return false;
    r = uvt_v2(X / w, Y / w);
    if (!uvt_v2_is_finite(r)) return false;
    if (out) *out = r;
    return true;
}

bool uvt_homography_invert(uvt_homography h, uvt_homography *inv)
{
    uvt_real(*m)[3] = h.m;
    uvt_homography r;
    uvt_real det, bound, k;
    int i, j;
    /* adjugate: r[j][i] = cofactor (i, j) */
    r.m[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    r.m[0][1] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
    r.m[0][2] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
    r.m[1][0] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    r.m[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
    r.m[1][2] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
    r.m[2][0] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    r.m[2][1] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
    r.m[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    det = m[0][0] * r.m[0][0] + m[0][1] * r.m[1][0] + m[0][2] * r.m[2][0];
    /* The rounding error of det is bounded by a few epsilon times the sum
     * of the magnitudes of its six products (the permanent of |m|). */
    bound = uvt_abs(m[0][0]) * (uvt_abs(m[1][1] * m[2][2]) + uvt_abs(m[1][2] * m[2][1])) +
            uvt_abs(m[0][1]) * (uvt_abs(m[1][2] * m[2][0]) + uvt_abs(m[1][0] * m[2][2])) +
            uvt_abs(m[0][2]) * (uvt_abs(m[1][0] * m[2][1]) + uvt_abs(m[1][1] * m[2][0]));
    if (!uvt_real_is_finite(det) || !(uvt_abs(det) > 8 * UVT_REAL_EPSILON * bound)) return false;
    k = 1 / det;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            r.m[i][j] *= k;
            if (!uvt_real_is_finite(r.m[i][j])) return false;
        }
    if (inv) *inv = r;
    return true;
}

/* Hartley normalization of four points: T p = s (p - c), with c the
 * centroid and s making the mean distance from c equal to sqrt 2. */
static bool normalize4(const uvt_vec2 p[4], uvt_vec2 q[4], uvt_vec2 *c, uvt_real *s)
{
    uvt_real d = 0;
    int k;
    *c = uvt_v2(0, 0);
    for (k = 0; k < 4; k++) *c = uvt_v2_add(*c, p[k]);
    *c = uvt_v2_scale(*c, UVT_R(0.25));
    for (k = 0; k < 4; k++) {
        uvt_vec2 e = uvt_v2_sub(p[k], *c);
        d += uvt_sqrt(uvt_v2_dot(e, e));
    }
    d *= UVT_R(0.25);
    if (!(d > 0) || !uvt_real_is_finite(d)) return false;
    *s = uvt_sqrt(UVT_R(2)) / d;
    if (!uvt_real_is_finite(*s)) return false;
    for (k = 0; k < 4; k++) q[k] = uvt_v2_scale(uvt_v2_sub(p[k], *c), *s);
    return true;
}

/* Solves the 8 x 8 system a x = a[.][8] in place (x in a[.][8]) by Gaussian
 * elimination with partial pivoting. False when a pivot is below 256 epsilon
 * times the largest coefficient: the points are degenerate. */
static bool solve8(uvt_real a[8][9])
{
    uvt_real big = 0, x[8];
    int r, c, k, p;
    for (r = 0; r < 8; r++)
        for (c = 0; c < 8; c++)
            if (uvt_abs(a[r][c]) > big) big = uvt_abs(a[r][c]);
    if (!(big > 0) || !uvt_real_is_finite(big)) return false;
    for (c = 0; c < 8; c++) {
        p = c;
        for (r = c + 1; r < 8; r++)
            if (uvt_abs(a[r][c]) > uvt_abs(a[p][c])) p = r;
        if (!(uvt_abs(a[p][c]) > 256 * UVT_REAL_EPSILON * big)) return false;
        if (p != c)
            for (k = 0; k < 9; k++) {
                uvt_real t = a[p][k];
                a[p][k] = a[c][k];
                a[c][k] = t;
            }
        for (r = c + 1; r < 8; r++) {
            uvt_real f = a[r][c] / a[c][c];
            if (f == 0) continue;
            for (k = c; k < 9; k++) a[r][k] -= f * a[c][k];
        }
    }
    for (r = 7; r >= 0; r--) {
        uvt_real s = a[r][8];
        for (k = r + 1; k < 8; k++) s -= a[r][k] * x[k];
        x[r] = s / a[r][r];
        if (!uvt_real_is_finite(x[r])) return false;
    }
    for (r = 0; r < 8; r++) a[r][8] = x[r];
    return true;
}

bool uvt_homography_from_points(const uvt_vec2 src[4], const uvt_vec2 dst[4], uvt_homography *h)
{
    uvt_vec2 ps[4], pd[4], cs, cd;
    uvt_real ss, sd, a[8][9], n[3][3], t[3][3];
    uvt_homography r;
    int k, i, j;
    if (!src || !dst) return false;
    for (k = 0; k < 4; k++)
        if (!uvt_v2_is_finite(src[k]) || !uvt_v2_is_finite(dst[k])) return false;
    if (!normalize4(src, ps, &cs, &ss) || !normalize4(dst, pd, &cd, &sd)) return false;
    for (k = 0; k < 4; k++) {
        uvt_real x = ps[k].x, y = ps[k].y, X = pd[k].x, Y = pd[k].y;
        uvt_real *r0 = a[2 * k], *r1 = a[2 * k + 1];
        r0[0] = x; r0[1] = y; r0[2] = 1; r0[3] = 0; r0[4] = 0; r0[5] = 0;
        r0[6] = -x * X; r0[7] = -y * X; r0[8] = X;
        r1[0] = 0; r1[1] = 0; r1[2] = 0; r1[3] = x; r1[4] = y; r1[5] = 1;
        r1[6] = -x * Y; r1[7] = -y * Y; r1[8] = Y;
    }
    if (!solve8(a)) return false;
    for (k = 0; k < 8; k++) n[k / 3][k % 3] = a[k][8];
    n[2][2] = 1;
    /* Degeneracy, judged in the normalized frame where a good configuration
     * has entries of order 1 and every entry carries an absolute error of a
     * few epsilon: (1) n numerically singular, |det n| against the product
     * of its row lengths (Hadamard's bound, 1 for orthogonal rows): three
     * collinear dst points give det ~ epsilon; (2) a src point sent to (or
     * beyond) infinity, w no larger than its own error. */
    {
        uvt_real rows = 1, det;
        for (i = 0; i < 3; i++)
            rows *= uvt_sqrt(n[i][0] * n[i][0] + n[i][1] * n[i][1] + n[i][2] * n[i][2]);
        det = n[0][0] * (n[1][1] * n[2][2] - n[1][2] * n[2][1]) - n[0][1] * (n[1][0] * n[2][2] - n[1][2] * n[2][0]) +
              n[0][2] * (n[1][0] * n[2][1] - n[1][1] * n[2][0]);
        if (!(uvt_abs(det) > 256 * UVT_REAL_EPSILON * rows)) return false;
        for (k = 0; k < 4; k++) {
            uvt_real tx = n[2][0] * ps[k].x, ty = n[2][1] * ps[k].y;
            if (!(tx + ty + 1 > 256 * UVT_REAL_EPSILON * (uvt_abs(tx) + uvt_abs(ty) + 1))) return false;
        }
    }
    /* r = Td^-1 n Ts, Ts = [ss 0 -ss csx; 0 ss -ss csy; 0 0 1],
     * Td^-1 = [1/sd 0 cdx; 0 1/sd cdy; 0 0 1]. First t = n Ts. */
    for (i = 0; i < 3; i++) {
        t[i][0] = n[i][0] * ss;
        t[i][1] = n[i][1] * ss;
        t[i][2] = n[i][2] - ss * (n[i][0] * cs.x + n[i][1] * cs.y);
    }
    for (j = 0; j < 3; j++) {
        r.m[0][j] = t[0][j] / sd + cd.x * t[2][j];
        r.m[1][j] = t[1][j] / sd + cd.y * t[2][j];
        r.m[2][j] = t[2][j];
    }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (!uvt_real_is_finite(r.m[i][j])) return false;
    /* A singular result (e.g. three collinear src points and a general dst)
     * or a fold through the horizon is not a usable correspondence. */
    if (!uvt_homography_invert(r, NULL)) return false;
    for (k = 0; k < 4; k++)
        if (!uvt_homography_apply(r, src[k], NULL)) return false;
    if (h) *h = r;
    return true;
}

bool uvt_homography_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    if (!user) return false;
    return uvt_homography_apply(*(const uvt_homography *)user, out_xy, in_xy);
}

bool uvt_homography_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    const uvt_homography *h = (const uvt_homography *)user;
    uvt_vec2 p;
    uvt_real w;
    if (!uvt_homography_map(user, out_xy, &p)) return false;
    w = h->m[2][0] * out_xy.x + h->m[2][1] * out_xy.y + h->m[2][2]; /* > 0: the map succeeded */
    jac->duv_dx = uvt_v2((h->m[0][0] - p.x * h->m[2][0]) / w, (h->m[1][0] - p.y * h->m[2][0]) / w);
    jac->duv_dy = uvt_v2((h->m[0][1] - p.x * h->m[2][1]) / w, (h->m[1][1] - p.y * h->m[2][1]) / w);
    *in_xy = p;
    return true;
}

uvt_status uvt_warp_homography(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                               uvt_homography forward, uvt_color background)
{
    uvt_homography inverse;
    if (!uvt_homography_invert(forward, &inverse)) return UVT_ERR_ARG;
    return uvt_warp_jacobian(in, out, sampler, uvt_homography_map_jacobian, &inverse, background);
}

/* ------------------------------------------------------------------------
 * Quads. */

bool uvt_quad_to_rect_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    const uvt_quad_warp *q = (const uvt_quad_warp *)user;
    uvt_vec2 top, bot, p;
    if (!q || !(q->width > 0) || !(q->height > 0)) return false;
    /* p0 + (p1 - p0) a with a = x / width, the division last (warp.h) */
    top = uvt_v2_add(q->corner[0], uvt_v2((q->corner[1].x - q->corner[0].x) * out_xy.x / q->width,
                                          (q->corner[1].y - q->corner[0].y) * out_xy.x / q->width));
    bot = uvt_v2_add(q->corner[3], uvt_v2((q->corner[2].x - q->corner[3].x) * out_xy.x / q->width,
                                          (q->corner[2].y - q->corner[3].y) * out_xy.x / q->width));
    p = uvt_v2_add(top, uvt_v2((bot.x - top.x) * out_xy.y / q->height, (bot.y - top.y) * out_xy.y / q->height));
    if (!uvt_v2_is_finite(p)) return false;
    *in_xy = p;
    return true;
}

bool uvt_rect_to_quad_map(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy)
{
    const uvt_quad_warp *q = (const uvt_quad_warp *)user;
    const uvt_real margin = 16 * UVT_REAL_EPSILON;
    uvt_vec2 ab, p;
    if (!q || !(q->width > 0) || !(q->height > 0)) return false;
    if (!uvt_bilinear_inverse(q->corner, out_xy, &ab)) return false;
    if (!(ab.x >= -margin && ab.x <= 1 + margin && ab.y >= -margin && ab.y <= 1 + margin)) return false;
    if (ab.x < 0) ab.x = 0;
    if (ab.x > 1) ab.x = 1;
    if (ab.y < 0) ab.y = 0;
    if (ab.y > 1) ab.y = 1;
    p = uvt_v2(ab.x * q->width, ab.y * q->height);
    if (!uvt_v2_is_finite(p)) return false;
    *in_xy = p;
    return true;
}

bool uvt_quad_to_rect_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    const uvt_quad_warp *q = (const uvt_quad_warp *)user;
    const uvt_vec2 *c;
    uvt_real a, b;
    if (!uvt_quad_to_rect_map(user, out_xy, in_xy)) return false;
    c = q->corner;
    a = out_xy.x / q->width;
    b = out_xy.y / q->height;
    jac->duv_dx = uvt_v2_scale(uvt_v2_add(uvt_v2_scale(uvt_v2_sub(c[1], c[0]), 1 - b),
                                          uvt_v2_scale(uvt_v2_sub(c[2], c[3]), b)), 1 / q->width);
    jac->duv_dy = uvt_v2_scale(uvt_v2_add(uvt_v2_scale(uvt_v2_sub(c[3], c[0]), 1 - a),
                                          uvt_v2_scale(uvt_v2_sub(c[2], c[1]), a)), 1 / q->height);
    return true;
}

bool uvt_rect_to_quad_map_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    const uvt_quad_warp *q = (const uvt_quad_warp *)user;
    const uvt_vec2 *c;
    uvt_vec2 pa, pb;
    uvt_real a, b, det;
    if (!uvt_rect_to_quad_map(user, out_xy, in_xy)) return false;
    c = q->corner;
    a = in_xy->x / q->width;
    b = in_xy->y / q->height;
    /* [pa pb] = dP / d(a, b); its inverse is [pb.y -pb.x; -pa.y pa.x] / det */
    pa = uvt_v2_add(uvt_v2_scale(uvt_v2_sub(c[1], c[0]), 1 - b), uvt_v2_scale(uvt_v2_sub(c[2], c[3]), b));
    pb = uvt_v2_add(uvt_v2_scale(uvt_v2_sub(c[3], c[0]), 1 - a), uvt_v2_scale(uvt_v2_sub(c[2], c[1]), a));
    det = pa.x * pb.y - pa.y * pb.x;
    jac->duv_dx = uvt_v2(q->width * pb.y / det, -q->height * pa.y / det);
    jac->duv_dy = uvt_v2(-q->width * pb.x / det, q->height * pa.x / det);
    return true;
}

static uvt_status warp_quad(const uvt_image *in, uvt_image *out, uvt_sampler sampler, const uvt_vec2 quad[4],
                            uvt_color background, bool to_rect)
{
    uvt_quad_warp q;
    int k;
    if (!quad || !uvt__image_ok(in) || !uvt__image_ok(out)) return UVT_ERR_ARG;
    for (k = 0; k < 4; k++) q.corner[k] = quad[k];
    q.width = (uvt_real)(to_rect ? out->width : in->width);
    q.height = (uvt_real)(to_rect ? out->height : in->height);
    return uvt_warp_jacobian(in, out, sampler, to_rect ? uvt_quad_to_rect_map_jacobian : uvt_rect_to_quad_map_jacobian,
                             &q, background);
}

uvt_status uvt_warp_quad_to_rect(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                                 const uvt_vec2 quad[4], uvt_color background)
{
    return warp_quad(in, out, sampler, quad, background, true);
}

uvt_status uvt_warp_rect_to_quad(const uvt_image *in, uvt_image *out, uvt_sampler sampler,
                                 const uvt_vec2 quad[4], uvt_color background)
{
    return warp_quad(in, out, sampler, quad, background, false);
}
