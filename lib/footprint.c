/* footprint.c - ray differentials at a hit: the transfer onto the tangent
 * plane (Igehy 1999) and the derivatives of (u, v) per shape. The maths,
 * worked numbers and hard cases are documented in uvtrace/footprint.h. */
#include "uvtrace/footprint.h"

/* A footprint component within [-m, m]; NaN (an unbounded derivative that
 * came out as 0/0 or inf - inf from finite input) reads as m. */
static uvt_real saturate(uvt_real x, uvt_real m)
{
    if (x != x) return m;
    if (x > m) return m;
    if (x < -m) return -m;
    return x;
}

static uvt_vec2 saturate2(uvt_vec2 a, uvt_real m) { return uvt_v2(saturate(a.x, m), saturate(a.y, m)); }

bool uvt_footprint_dp(const uvt_ray_differential *rd, const uvt_hit *hit, uvt_vec3 *dpdx,
                      uvt_vec3 *dpdy)
{
    uvt_vec3 n, d, vx, vy;
    uvt_real nd, dlen, min_nd;
    *dpdx = uvt_v3(0, 0, 0);
    *dpdy = uvt_v3(0, 0, 0);
    if (!rd || !hit) return false;
    if (!uvt_v3_is_finite(rd->ray.origin) || !uvt_v3_is_finite(rd->ray.dir) ||
        !uvt_v3_is_finite(rd->dorigin_dx) || !uvt_v3_is_finite(rd->dorigin_dy) ||
        !uvt_v3_is_finite(rd->ddir_dx) || !uvt_v3_is_finite(rd->ddir_dy) ||
        !uvt_real_is_finite(hit->t) || !uvt_v3_is_finite(hit->normal))
        return false;
    n = uvt_v3_normalize(hit->normal);
    d = rd->ray.dir;
    dlen = uvt_v3_length(d);
    if (uvt_v3_is_zero(n) || !(dlen > 0) || dlen > UVT_REAL_MAX) return false;
    /* The stretch 1 / cos is capped at 1 / epsilon: a ray closer than that
     * to the plane hits a point known to no better than its own length. */
    nd = uvt_v3_dot(n, d);
    min_nd = UVT_REAL_EPSILON * dlen;
    if (uvt_abs(nd) < min_nd) nd = nd < 0 ? -min_nd : min_nd;
    vx = uvt_v3_add(rd->dorigin_dx, uvt_v3_scale(rd->ddir_dx, hit->t));
    vy = uvt_v3_add(rd->dorigin_dy, uvt_v3_scale(rd->ddir_dy, hit->t));
    *dpdx = uvt_v3_sub(vx, uvt_v3_scale(d, uvt_v3_dot(n, vx) / nd));
    *dpdy = uvt_v3_sub(vy, uvt_v3_scale(d, uvt_v3_dot(n, vy) / nd));
    return true;
}

uvt_vec2 uvt_sphere_uv_differential(uvt_sphere s, uvt_vec3 p, uvt_vec3 dp)
{
    uvt_vec3 q = uvt_v3_sub(p, s.center), e;
    uvt_real len, rho2, rho, du, dv;
    if (!uvt_v3_is_finite(q) || !uvt_v3_is_finite(dp)) return uvt_v2(0, 0);
    len = uvt_v3_length(q);
    if (!(len > 0) || len > UVT_REAL_MAX) return uvt_v2(0, 0);
    q = uvt_v3_scale(q, 1 / len);
    e = uvt_v3_scale(dp, 1 / len);
    rho2 = q.x * q.x + q.z * q.z;
    if (rho2 > 0) {
        rho = uvt_sqrt(rho2);
        du = (q.z * e.x - q.x * e.z) / (2 * UVT_PI * rho2);
        dv = (rho2 * e.y - q.y * (q.x * e.x + q.z * e.z)) / (UVT_PI * rho);
    } else {
        /* At the pole every direction is a meridian: phi changes by the
         * length of the (horizontal) step, and u covers the whole circle. */
        du = 1;
        dv = uvt_v3_length(e) / UVT_PI;
    }
    return uvt_v2(saturate(du, 1), saturate(dv, 1));
}

/* dp = da a + db b in the plane of a and b (its normal component dropped):
 * da = (dp x b) . N / |N|^2, db = (a x dp) . N / |N|^2 with N = a x b,
 * evaluated as ((dp x b) . n) / |N| with n = N / |N| so that tiny and huge
 * tangents neither underflow nor overflow in |N|^2. */
static bool solve_tangent(uvt_vec3 a, uvt_vec3 b, uvt_vec3 dp, uvt_real *da, uvt_real *db)
{
    uvt_vec3 N = uvt_v3_cross(a, b), n;
    uvt_real len = uvt_v3_length(N);
    *da = 0;
    *db = 0;
    if (!(len > 0) || len > UVT_REAL_MAX) return false;
    n = uvt_v3_scale(N, 1 / len);
    *da = uvt_v3_dot(uvt_v3_cross(dp, b), n) / len;
    *db = uvt_v3_dot(uvt_v3_cross(a, dp), n) / len;
    return true;
}

bool uvt_triangle_uv_differential(uvt_triangle tri, const uvt_vec2 *uv, uvt_vec3 dp, uvt_vec2 *duv)
{
    uvt_real dt, dw;
    *duv = uvt_v2(0, 0);
    if (!uvt_v3_is_finite(tri.p[0]) || !uvt_v3_is_finite(tri.p[1]) || !uvt_v3_is_finite(tri.p[2]) ||
        !uvt_v3_is_finite(dp))
        return false;
    if (!solve_tangent(uvt_v3_sub(tri.p[1], tri.p[0]), uvt_v3_sub(tri.p[2], tri.p[0]), dp, &dt, &dw))
        return false;
    if (!uv) {
        *duv = uvt_v2(dt, dw);
        return true;
    }
    *duv = uvt_v2_add(uvt_v2_scale(uvt_v2_sub(uv[1], uv[0]), dt),
                      uvt_v2_scale(uvt_v2_sub(uv[2], uv[0]), dw));
    return true;
}

static uvt_vec2 v2_lerp(uvt_vec2 a, uvt_vec2 b, uvt_real t)
{
    return uvt_v2(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
}

bool uvt_quad_uv_differential(uvt_quad q, const uvt_vec2 *uv, uvt_vec2 ab, uvt_vec3 dp,
                              uvt_vec2 *duv)
{
    uvt_vec3 pa, pb;
    uvt_real da, db;
    int k;
    *duv = uvt_v2(0, 0);
    for (k = 0; k < 4; k++)
        if (!uvt_v3_is_finite(q.p[k])) return false;
    if (!uvt_v3_is_finite(dp) || !uvt_real_is_finite(ab.x) || !uvt_real_is_finite(ab.y)) return false;
    pa = uvt_v3_lerp(uvt_v3_sub(q.p[1], q.p[0]), uvt_v3_sub(q.p[2], q.p[3]), ab.y);
    pb = uvt_v3_lerp(uvt_v3_sub(q.p[3], q.p[0]), uvt_v3_sub(q.p[2], q.p[1]), ab.x);
    if (!solve_tangent(pa, pb, dp, &da, &db)) return false;
    if (!uv) {
        *duv = uvt_v2(da, db);
        return true;
    }
    for (k = 0; k < 4; k++)
        if (!uvt_real_is_finite(uv[k].x) || !uvt_real_is_finite(uv[k].y)) return false;
    *duv = uvt_v2_add(uvt_v2_scale(v2_lerp(uvt_v2_sub(uv[1], uv[0]), uvt_v2_sub(uv[2], uv[3]), ab.y), da),
                      uvt_v2_scale(v2_lerp(uvt_v2_sub(uv[3], uv[0]), uvt_v2_sub(uv[2], uv[1]), ab.x), db));
    return true;
}

static bool vt_ok(const uvt_mesh *mesh, const uvt_face *face, uvt_vec2 *uv)
{
    int k;
    for (k = 0; k < face->n; k++) {
        int32_t i = face->vt[k];
        if (i < 0 || (size_t)i >= mesh->n_uvs || !mesh->uvs) return false;
        uv[k] = mesh->uvs[i];
    }
    return true;
}

bool uvt_intersection_footprint(const uvt_scene *scene, const uvt_intersection *sh,
                             const uvt_ray_differential *rd, uvt_footprint *fp)
{
    uvt_vec3 dx, dy;
    uvt_vec2 ax, ay;
    if (!fp) return false;
    fp->duv_dx = uvt_v2(0, 0);
    fp->duv_dy = uvt_v2(0, 0);
    if (!scene || !sh || !rd) return false;
    if (!uvt_footprint_dp(rd, &sh->hit, &dx, &dy)) return false;
    if (sh->kind == UVT_KIND_SPHERE) {
        uvt_sphere s;
        if (sh->object >= scene->n_spheres || !scene->spheres) return false;
        s = scene->spheres[sh->object].sphere;
        ax = uvt_sphere_uv_differential(s, sh->hit.point, dx);
        ay = uvt_sphere_uv_differential(s, sh->hit.point, dy);
    } else {
        const uvt_mesh *mesh;
        const uvt_face *face;
        uvt_vec2 uv[4];
        bool has_uv;
        int k;
        if (sh->object >= scene->n_meshes || !scene->meshes) return false;
        mesh = &scene->meshes[sh->object];
        if (sh->face >= mesh->n_faces || !mesh->faces || !mesh->positions) return false;
        face = &mesh->faces[sh->face];
        if (face->n != 3 && face->n != 4) return false;
        for (k = 0; k < face->n; k++)
            if (face->v[k] < 0 || (size_t)face->v[k] >= mesh->n_positions) return false;
        has_uv = face->vt[0] >= 0;
        if (has_uv && !vt_ok(mesh, face, uv)) return false;
        if (face->n == 3) {
            uvt_triangle tri;
            for (k = 0; k < 3; k++) tri.p[k] = mesh->positions[face->v[k]];
            if (!uvt_triangle_uv_differential(tri, has_uv ? uv : NULL, dx, &ax) ||
                !uvt_triangle_uv_differential(tri, has_uv ? uv : NULL, dy, &ay))
                return false;
        } else {
            uvt_quad q;
            uvt_vec2 ab = uvt_v2(sh->hit.coords.x, sh->hit.coords.y);
            for (k = 0; k < 4; k++) q.p[k] = mesh->positions[face->v[k]];
            if (!uvt_quad_uv_differential(q, has_uv ? uv : NULL, ab, dx, &ax) ||
                !uvt_quad_uv_differential(q, has_uv ? uv : NULL, ab, dy, &ay))
                return false;
        }
    }
    fp->duv_dx = saturate2(ax, UVT_FOOTPRINT_MAX);
    fp->duv_dy = saturate2(ay, UVT_FOOTPRINT_MAX);
    return true;
}
