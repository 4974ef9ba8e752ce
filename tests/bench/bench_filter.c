/* tests/bench/bench_filter.c - image error against render time for the four
 * texture filters (issue 9).
 *
 * Scenes, each W x H pixels (256 x 192; 128 x 96 with --quick):
 *   floor  a checkerboard floor to the horizon (checker.ppm repeated 250
 *          times each way on one 2000 x 2000 quad, seen from 1 above it);
 *   globe  a distant earth-mapped sphere (earth.ppm, 800 x 400, about 70
 *          pixels across: the map minified about 5 times);
 *   spot   Spot the cow seen small (its 512 x 512 texture on about 60
 *          pixels).
 * ONE reference per scene for every filter: a bilinear render at 4096 spp
 * (1024 with --quick), which approximates the exact pixel-box average of
 * the texture, cached as DIR/filter_ref_SCENE_WxH_SPP.pfm (delete the file
 * after changing a scene here). For nearest, bilinear, trilinear and EWA at
 * 1, 4, 16 and 64 spp: the RMSE of the linear RGB image against it, over
 * the whole image (rmse) and over the pixels that lie wholly on one
 * textured object (rmse_tex: the rays through the pixel's centre and its
 * four corners all hit the same sphere or mesh), and the render time (all
 * cores, median of 3 renders, 1 at 64 spp), into DIR/filter_double.csv.
 * rmse_tex is the error a texture filter can remove: a silhouette against
 * the background aliases in every filter alike and only more samples fix
 * it. The targets of the issue are printed for both:
 *   - at equal time, bilinear's RMSE over EWA's (bilinear's RMSE at EWA's
 *     1-spp render time, interpolated log-log between its own points);
 *   - the time to reach RMSE 0.01 (log-log interpolation along the spp
 *     series), bilinear's over EWA's; "> t" when a filter never gets there
 *     within 64 spp.
 *   warp   a minifying warp (warp.h): a 1024 x 1024 checker of 3-pixel
 *          squares, scaled by 0.2 and turned by 0.3 radians, into W x H.
 *          The warp has no samples per pixel of its own, so "N spp" is an
 *          output rendered n x n times larger (n = sqrt N, the footprint
 *          scaled by 1 / n) and box-averaged down; the reference is the
 *          bilinear warp at 64 x 64 = 4096 samples per pixel (32 x 32 with
 *          --quick), done a row at a time. One thread (uvt_warp is
 *          single-threaded); times include the pyramid build of each
 *          filtered warp.
 *
 * Usage: bench_filter [--quick] [--dir DIR] [--spot SPOTDIR] [--textures DIR]
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "uvtrace/imageio.h"

#define N_FILTERS 4
#define N_SPP 4

static const int spps[N_SPP] = {1, 4, 16, 64};
static const uvt_filter filters[N_FILTERS] = {UVT_FILTER_NEAREST, UVT_FILTER_BILINEAR, UVT_FILTER_TRILINEAR,
                                              UVT_FILTER_EWA};

/* The scene text for scene k (0 floor, 1 globe, 2 spot), paths absolute or
 * relative to the current folder. */
static int scene_text(int k, const char *tex, const char *spot, char *buf, size_t size)
{
    static const char *const head = "background 0.55 0.68 0.85\nambient 0.35 0.35 0.35\n"
                                    "light directional 0.4 -1 -0.3 color 0.7 0.7 0.7\n";
    if (k == 0)
        return snprintf(buf, size,
                        "camera eye 0 1 0 look_at 0 0.55 -20 fov 45 size 256 192\n%s"
                        "texture checker \"%s/checker.ppm\"\n"
                        "material floor texture checker wrap repeat\n"
                        "quad material floor v -1000 0 1000 uv 0 0 v 1000 0 1000 uv 250 0 "
                        "v 1000 0 -1000 uv 250 250 v -1000 0 -1000 uv 0 250\n",
                        head, tex);
    if (k == 1)
        return snprintf(buf, size,
                        "camera eye 0 0 0 look_at 0 0 -30 fov 10 size 256 192\n%s"
                        "texture earth \"%s/earth.ppm\"\n"
                        "material globe texture earth wrap repeat clamp\n"
                        "sphere center -1 0.2 -30 radius 1.2 material globe\n",
                        head, tex);
    return snprintf(buf, size,
                    "camera eye 2.2 1.0 5.0 look_at 0 0.15 0 fov 14 size 256 192\n%s"
                    "texture spot \"%s/spot_texture.ppm\"\n"
                    "material spot texture spot wrap repeat\n"
                    "mesh \"%s/spot_triangulated.obj\" material spot rotate_y 150\n",
                    head, tex, spot);
}

static const char *const scene_names[3] = {"floor", "globe", "spot"};

/* RMSE over the pixels whose mask is set (all when mask is NULL). */
static double rmse(const uvt_image *a, const uvt_image *b, const unsigned char *mask)
{
    size_t i, n = (size_t)a->width * (size_t)a->height, used = 0;
    double s = 0;
    for (i = 0; i < n; i++) {
        int c;
        if (mask && !mask[i]) continue;
        used++;
        for (c = 0; c < 3; c++) {
            double d = (double)a->data[3 * i + c] - (double)b->data[3 * i + c];
            s += d * d;
        }
    }
    return used ? sqrt(s / (3.0 * (double)used)) : 0;
}

/* The object a ray hits: 1 + sphere index, or -1 - mesh index; 0 nothing. */
static long object_at(const uvt_renderer *r, const uvt_camera *cam, double px, double py)
{
    uvt_intersection h;
    if (!uvt_renderer_intersect(r, uvt_camera_ray(cam, (uvt_real)px, (uvt_real)py), 0, UVT_REAL_MAX, &h)) return 0;
    return h.kind == UVT_KIND_SPHERE ? 1 + (long)h.object : -1 - (long)h.object;
}

/* 1 for pixels wholly on one object (centre and four corners agree). */
static unsigned char *interior_mask(const uvt_renderer *r, const uvt_camera *cam, size_t *count)
{
    unsigned char *m = (unsigned char *)calloc((size_t)cam->width * (size_t)cam->height, 1);
    int x, y;
    *count = 0;
    if (!m) return NULL;
    for (y = 0; y < cam->height; y++)
        for (x = 0; x < cam->width; x++) {
            long o = object_at(r, cam, x + 0.5, y + 0.5);
            if (o != 0 && object_at(r, cam, x, y) == o && object_at(r, cam, x + 1, y) == o &&
                object_at(r, cam, x, y + 1) == o && object_at(r, cam, x + 1, y + 1) == o) {
                m[(size_t)y * (size_t)cam->width + (size_t)x] = 1;
                ++*count;
            }
        }
    return m;
}

static void set_filter(uvt_scene *sc, uvt_filter f)
{
    size_t i;
    for (i = 0; i < sc->n_materials; i++) sc->materials[i].sampler.filter = f;
}

/* log-log interpolation of y at x through the points (x[i], y[i]), x
 * increasing; clamped to the ends. */
static double interp_loglog(const double *x, const double *y, int n, double at)
{
    int i;
    if (at <= x[0]) return y[0];
    for (i = 1; i < n; i++)
        if (at <= x[i]) {
            double t = (log(at) - log(x[i - 1])) / (log(x[i]) - log(x[i - 1]));
            return exp(log(y[i - 1]) + t * (log(y[i]) - log(y[i - 1])));
        }
    return y[n - 1];
}

/* The time at which the series first reaches RMSE target (log-log
 * interpolation between the two points around it); -1 if never. */
static double time_to(const double *t, const double *e, int n, double target)
{
    int i;
    if (e[0] <= target) return t[0];
    for (i = 1; i < n; i++)
        if (e[i] <= target) {
            double a = (log(target) - log(e[i - 1])) / (log(e[i]) - log(e[i - 1]));
            return exp(log(t[i - 1]) + a * (log(t[i]) - log(t[i - 1])));
        }
    return -1;
}

/* ---- the warp ----------------------------------------------------------- */

/* Output supersample (i + 0.5, k + 0.5) of an n-times larger output whose
 * row 0 is output row `row`: output position (x / n, row + y / n). */
typedef struct super_map {
    uvt_affine inv; /* output -> input */
    int n, row;
} super_map;

static bool super_jacobian(void *user, uvt_vec2 out_xy, uvt_vec2 *in_xy, uvt_footprint *jac)
{
    const super_map *m = (const super_map *)user;
    uvt_real k = 1 / (uvt_real)m->n;
    uvt_vec2 p = uvt_v2(out_xy.x * k, (uvt_real)m->row + out_xy.y * k);
    *in_xy = uvt_affine_apply(m->inv, p);
    jac->duv_dx = uvt_v2(m->inv.m[0][0] * k, m->inv.m[1][0] * k);
    jac->duv_dy = uvt_v2(m->inv.m[0][1] * k, m->inv.m[1][1] * k);
    return true;
}

/* Box average of n x n blocks of big (W n x rows n) into rows of out,
 * starting at output row row0. */
static void box_down(const uvt_image *big, int n, uvt_image *out, int row0)
{
    int x, y, i, j, c;
    for (y = 0; y < big->height / n; y++)
        for (x = 0; x < out->width; x++) {
            double acc[3] = {0, 0, 0};
            for (j = 0; j < n; j++)
                for (i = 0; i < n; i++) {
                    const float *t = uvt_image_texel(big, x * n + i, y * n + j);
                    for (c = 0; c < 3; c++) acc[c] += t[c];
                }
            for (c = 0; c < 3; c++) uvt_image_texel(out, x, row0 + y)[c] = (float)(acc[c] / ((double)n * n));
        }
}

/* The warp of in into out (W x H) with n x n samples per pixel. */
static uvt_status warp_n(const uvt_image *in, uvt_sampler smp, uvt_affine inv, int n, uvt_image *out)
{
    super_map m;
    uvt_image big;
    uvt_status st;
    m.inv = inv;
    m.n = n;
    m.row = 0;
    if (n == 1) return uvt_warp_jacobian(in, out, smp, super_jacobian, &m, uvt_rgba(0, 0, 0, 1));
    if ((st = uvt_image_new(&big, out->width * n, out->height * n, 3))) return st;
    st = uvt_warp_jacobian(in, &big, smp, super_jacobian, &m, uvt_rgba(0, 0, 0, 1));
    if (!st) box_down(&big, n, out, 0);
    uvt_image_free(&big);
    return st;
}

/* The bilinear reference, n x n per pixel, one output row at a time. */
static uvt_status warp_reference(const uvt_image *in, uvt_affine inv, int n, uvt_image *out)
{
    uvt_sampler smp = {UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT, 0};
    super_map m;
    uvt_image strip;
    uvt_status st;
    int row;
    m.inv = inv;
    m.n = n;
    if ((st = uvt_image_new(&strip, out->width * n, n, 3))) return st;
    for (row = 0; row < out->height && !st; row++) {
        m.row = row;
        st = uvt_warp_jacobian(in, &strip, smp, super_jacobian, &m, uvt_rgba(0, 0, 0, 1));
        if (!st) box_down(&strip, n, out, row);
    }
    uvt_image_free(&strip);
    return st;
}

static int bench_warp(FILE *csv, int width, int height)
{
    static const int ns[N_SPP] = {1, 2, 4, 8};
    uvt_image in, ref, img;
    uvt_affine fwd, inv;
    double t[N_FILTERS][N_SPP], e[N_FILTERS][N_SPP], t0;
    int x, y, f, s, ref_n = bench_quick ? 32 : 64;
    uvt_status st;
    if (uvt_image_new(&in, 1024, 1024, 3)) return 1;
    for (y = 0; y < 1024; y++)
        for (x = 0; x < 1024; x++) {
            float v = ((x / 3 + y / 3) & 1) ? 0.9f : 0.05f;
            uvt_image_set(&in, x, y, uvt_rgba(v, v, v, 1));
        }
    fwd = uvt_affine_mul(uvt_affine_rotate((uvt_real)0.3, uvt_v2(0, 0)), uvt_affine_scale((uvt_real)0.2, (uvt_real)0.2));
    if (!uvt_affine_invert(fwd, &inv)) return 1;
    if (uvt_image_new(&ref, width, height, 3) || uvt_image_new(&img, width, height, 3)) return 1;
    bench_progress("filters: warp, the bilinear %d x %d reference", ref_n, ref_n);
    t0 = bench_now();
    if ((st = warp_reference(&in, inv, ref_n, &ref))) {
        printf("warp: reference failed: %s\n", uvt_strerror(st));
        return 1;
    }
    printf("warp: reference (%d spp) in %.1f s\n", ref_n * ref_n, bench_now() - t0);
    fprintf(csv, "warp,reference,%d,0,0,%.6f,%d,%d,%d,0\n", ref_n * ref_n, bench_now() - t0, width, height,
            ref_n * ref_n);
    for (f = 0; f < N_FILTERS; f++) {
        uvt_sampler smp = {UVT_FILTER_BILINEAR, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT, 0};
        smp.filter = filters[f];
        for (s = 0; s < N_SPP; s++) {
            double v[3];
            int reps = ns[s] >= 8 ? 1 : 3, j;
            bench_stats bs;
            bench_progress("filters: warp, %s, %d spp", uvt_filter_name(filters[f]), ns[s] * ns[s]);
            for (j = 0; j < reps; j++) {
                double t1 = bench_now();
                if ((st = warp_n(&in, smp, inv, ns[s], &img))) {
                    printf("warp failed: %s\n", uvt_strerror(st));
                    return 1;
                }
                v[j] = bench_now() - t1;
            }
            bs = bench_stats_of(v, reps);
            t[f][s] = bs.median;
            e[f][s] = rmse(&img, &ref, NULL);
            printf("%-6s %-9s %5d %10.5f %10.5f %10.4f\n", "warp", uvt_filter_name(filters[f]), ns[s] * ns[s], e[f][s],
                   e[f][s], t[f][s]);
            fprintf(csv, "warp,%s,%d,%.6g,%.6g,%.6f,%d,%d,%d,%d\n", uvt_filter_name(filters[f]), ns[s] * ns[s],
                    e[f][s], e[f][s], t[f][s], width, height, ref_n * ref_n, width * height);
        }
    }
    {
        double bil_at = interp_loglog(t[1], e[1], N_SPP, t[3][0]);
        printf("warp: at EWA's 1-spp time (%.4f s) bilinear's RMSE is %.5f, EWA's %.5f: %.1fx lower\n", t[3][0],
               bil_at, e[3][0], bil_at / e[3][0]);
    }
    uvt_image_free(&in);
    uvt_image_free(&ref);
    uvt_image_free(&img);
    return 0;
}

int main(int argc, char **argv)
{
    const char *dir = "build/bench", *spot = "textures/spot", *tex = "textures/ppm";
    char path[2048], text[4096];
    FILE *csv;
    int i, k, f, s, rc = 0;
    int ref_spp;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) bench_quick = 1;
        else if (!strcmp(argv[i], "--dir") && i + 1 < argc) dir = argv[++i];
        else if (!strcmp(argv[i], "--spot") && i + 1 < argc) spot = argv[++i];
        else if (!strcmp(argv[i], "--textures") && i + 1 < argc) tex = argv[++i];
    }
    ref_spp = bench_quick ? 1024 : 4096;
    snprintf(path, sizeof path, "%s/filter_%s.csv", dir, UVT_REAL_NAME);
    csv = fopen(path, "w");
    if (!csv) {
        perror(path);
        return 1;
    }
    fprintf(csv, "scene,filter,spp,rmse,rmse_tex,seconds,width,height,ref_spp,tex_pixels\n");
    printf("\nTexture filters: RMSE against ONE bilinear %d-spp reference per scene, and render time "
           "(all cores)\n", ref_spp);
    for (k = 0; k < 3; k++) {
        uvt_scene sc;
        uvt_renderer *r = NULL;
        uvt_diag dg;
        uvt_camera cam;
        uvt_render_options opt;
        uvt_image ref = {0, 0, 0, NULL};
        double t[N_FILTERS][N_SPP], e[N_FILTERS][N_SPP], et[N_FILTERS][N_SPP];
        unsigned char *mask = NULL;
        size_t n_tex = 0;
        uvt_status st;
        scene_text(k, tex, spot, text, sizeof text);
        memset(&dg, 0, sizeof dg);
        st = uvt_scene_parse(text, strlen(text), scene_names[k], "", 0, &sc, &dg);
        if (st) {
            char msg[1024];
            printf("%s: skipped (%s)\n", scene_names[k], uvt_diag_format(&dg, msg, sizeof msg));
            continue;
        }
        cam = sc.camera;
        if (bench_quick) cam.width = 128, cam.height = 96;
        /* Built with EWA materials, the renderer has every pyramid; the
         * filters are then switched between renders. */
        set_filter(&sc, UVT_FILTER_EWA);
        if ((st = uvt_renderer_new(&sc, &r))) {
            printf("%s: cannot build the renderer: %s\n", scene_names[k], uvt_strerror(st));
            uvt_scene_free(&sc);
            rc = 1;
            continue;
        }
        uvt_render_options_init(&opt);
        opt.threads = 0;

        /* The reference, cached. */
        snprintf(path, sizeof path, "%s/filter_ref_%s_%dx%d_%d.pfm", dir, scene_names[k], cam.width, cam.height,
                 ref_spp);
        if (uvt_image_load(path, 0, &ref, NULL) != UVT_OK || ref.width != cam.width || ref.height != cam.height ||
            ref.channels != 3) {
            double t0;
            uvt_image_free(&ref);
            set_filter(&sc, UVT_FILTER_BILINEAR);
            opt.spp = ref_spp;
            bench_progress("filters: %s, the bilinear %d-spp reference", scene_names[k], ref_spp);
            t0 = bench_now();
            if ((st = uvt_render(r, &cam, &opt, &ref))) {
                printf("%s: reference render failed: %s\n", scene_names[k], uvt_strerror(st));
                rc = 1;
                goto next;
            }
            printf("%s: reference rendered in %.1f s, cached as %s\n", scene_names[k], bench_now() - t0, path);
            fprintf(csv, "%s,reference,%d,0,0,%.6f,%d,%d,%d,0\n", scene_names[k], ref_spp, bench_now() - t0,
                    cam.width, cam.height, ref_spp);
            if (uvt_image_save(path, &ref, 0, NULL) != UVT_OK) printf("(could not write %s)\n", path);
        } else {
            printf("%s: reference from %s\n", scene_names[k], path);
        }

        mask = interior_mask(r, &cam, &n_tex);
        if (!mask) {
            rc = 1;
            goto next;
        }
        printf("%s: %zu of %d pixels wholly on one object\n", scene_names[k], n_tex, cam.width * cam.height);
        printf("%-6s %-9s %5s %10s %10s %10s\n", "scene", "filter", "spp", "RMSE", "RMSE tex", "seconds");
        for (f = 0; f < N_FILTERS; f++) {
            set_filter(&sc, filters[f]);
            for (s = 0; s < N_SPP; s++) {
                uvt_image img = {0, 0, 0, NULL};
                double v[3];
                int reps = spps[s] >= 64 ? 1 : 3, j;
                bench_stats bs;
                opt.spp = spps[s];
                bench_progress("filters: %s, %s, %d spp", scene_names[k], uvt_filter_name(filters[f]), spps[s]);
                for (j = 0; j < reps; j++) {
                    double t0 = bench_now();
                    uvt_image_free(&img);
                    if ((st = uvt_render(r, &cam, &opt, &img))) {
                        printf("render failed: %s\n", uvt_strerror(st));
                        rc = 1;
                        goto next;
                    }
                    v[j] = bench_now() - t0;
                }
                bs = bench_stats_of(v, reps);
                t[f][s] = bs.median;
                e[f][s] = rmse(&img, &ref, NULL);
                et[f][s] = rmse(&img, &ref, mask);
                printf("%-6s %-9s %5d %10.5f %10.5f %10.4f\n", scene_names[k], uvt_filter_name(filters[f]), spps[s],
                       e[f][s], et[f][s], t[f][s]);
                fprintf(csv, "%s,%s,%d,%.6g,%.6g,%.6f,%d,%d,%d,%zu\n", scene_names[k], uvt_filter_name(filters[f]),
                        spps[s], e[f][s], et[f][s], t[f][s], cam.width, cam.height, ref_spp, n_tex);
                uvt_image_free(&img);
            }
        }
        for (i = 0; i < 2; i++) {
            /* The targets, bilinear (1) against EWA (3). */
            double(*E)[N_SPP] = i ? et : e;
            const char *what = i ? "RMSE tex" : "RMSE";
            double bil_at = interp_loglog(t[1], E[1], N_SPP, t[3][0]);
            double tb = time_to(t[1], E[1], N_SPP, 0.01), te = time_to(t[3], E[3], N_SPP, 0.01);
            printf("%s, %s: at EWA's 1-spp time (%.4f s) bilinear's is %.5f, EWA's %.5f: %.1fx lower\n",
                   scene_names[k], what, t[3][0], bil_at, E[3][0], bil_at / E[3][0]);
            if (te > 0 && tb > 0)
                printf("%s, %s: time to 0.01: bilinear %.4f s, EWA %.4f s: %.1fx shorter\n", scene_names[k], what,
                       tb, te, tb / te);
            else if (te > 0)
                printf("%s, %s: time to 0.01: bilinear > %.4f s (not reached at 64 spp), EWA %.4f s: > %.1fx "
                       "shorter\n", scene_names[k], what, t[1][N_SPP - 1], te, t[1][N_SPP - 1] / te);
            else
                printf("%s, %s: time to 0.01: EWA does not reach it within 64 spp\n", scene_names[k], what);
        }
    next:
        free(mask);
        uvt_image_free(&ref);
        uvt_renderer_free(r);
        uvt_scene_free(&sc);
    }
    if (bench_warp(csv, bench_quick ? 128 : 256, bench_quick ? 96 : 192)) rc = 1;
    fclose(csv);
    return rc;
}
