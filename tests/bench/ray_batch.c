/* tests/bench/ray_batch.c - one fixed batch of rays, traced once, for
 * counting instructions per ray under callgrind (issue 15): the counts do
 * not depend on the machine's load, so a speed-up can be explained, not
 * only timed.
 *
 *   valgrind --tool=callgrind --toggle-collect=uvt_renderer_intersect \
 *            --toggle-collect=uvt_renderer_occluded --toggle-collect=uvt_renderer_closest \
 *            build/bench/double/ray_batch textures/spot tri 64
 *   callgrind_annotate callgrind.out.PID | head
 *
 * Ir of the two functions (inclusive) / the ray counts printed = instructions
 * per ray. Batches: res x res primary rays (intersect), as many shadow rays
 * toward a point light (occluded) and incoherent rays (intersect, see
 * bench_surface_rays). Meshes: tri, quad (Spot from SPOTDIR), gen (a generated
 * 1e5-triangle mesh).
 *
 * Usage: ray_batch SPOTDIR tri|quad|gen RES [all|primary|shadow|incoherent|closest]
 * (the last: which batches are traced; all by default, the shadow batch
 * needs the primary one for its origins, so it traces both; closest: the
 * primary rays through uvt_renderer_closest, the hit without its record).
 */
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "uvtrace/obj.h"

int main(int argc, char **argv)
{
    uvt_mesh mesh;
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_ray *rays, *inco;
    uvt_vec3 c, light;
    uvt_real rad;
    size_t n, i;
    long hits = 0, shadowed = 0, ihits = 0;
    int res, do_primary = 1, do_shadow = 1, do_inco = 1, do_closest = 0;
    char path[1024];
    if (argc != 4 && argc != 5) {
        fprintf(stderr, "usage: ray_batch SPOTDIR tri|quad|gen RES [all|primary|shadow|incoherent|closest]\n");
        return 2;
    }
    if (argc == 5 && strcmp(argv[4], "all")) {
        do_primary = !strcmp(argv[4], "primary") || !strcmp(argv[4], "shadow");
        do_shadow = !strcmp(argv[4], "shadow");
        do_inco = !strcmp(argv[4], "incoherent");
        do_closest = !strcmp(argv[4], "closest");
        if (!do_primary && !do_inco && !do_closest) {
            fprintf(stderr, "ray_batch: the batch must be all, primary, shadow, incoherent or closest\n");
            return 2;
        }
    }
    res = atoi(argv[3]);
    if (res < 1 || res > 4096) {
        fprintf(stderr, "ray_batch: RES must be 1 .. 4096\n");
        return 2;
    }
    if (!strcmp(argv[2], "gen")) {
        if (bench_mesh_generate(100000, 0, &mesh)) return 1;
    } else {
        snprintf(path, sizeof path, "%s/%s", argv[1],
                 strcmp(argv[2], "quad") ? "spot_triangulated.obj" : "spot_quadrangulated.obj");
        if (uvt_mesh_load_obj(path, &mesh, NULL) != UVT_OK) {
            fprintf(stderr, "ray_batch: cannot load %s\n", path);
            return 1;
        }
    }
    n = (size_t)res * (size_t)res;
    rays = malloc(n * sizeof *rays);
    inco = malloc(n * sizeof *inco);
    if (!rays || !inco) return 1;
    bench_primary_rays(&mesh, res, res, rays);
    bench_surface_rays(&mesh, n, 0x1c0e, inco);
    bench_mesh_bounds(&mesh, &c, &rad);
    light = uvt_v3_add(c, uvt_v3(-2 * rad, 3 * rad, 2 * rad));
    if (bench_scene_of_mesh(mesh, &scene) || uvt_renderer_new(&scene, &r)) return 1;
    {
        uvt_bvh_stats st;
        uvt_renderer_stats(r, &st);
        printf("ray_batch %s: %zu faces, %zu nodes, %zu leaves, depth %d, %.1f bytes per face, build %.3f ms\n",
               argv[2], st.primitives, st.nodes, st.leaves, st.max_depth,
               (double)st.bytes / (double)st.primitives, 1e3 * st.build_seconds);
    }
    for (i = 0; do_primary && i < n; i++) {
        uvt_intersection h;
        uvt_vec3 o = rays[i].origin;
        if (uvt_renderer_intersect(r, rays[i], 0, UVT_REAL_MAX, &h)) {
            uvt_vec3 nn = h.hit.normal;
            hits++;
            if (uvt_v3_dot(nn, uvt_v3_sub(light, h.hit.point)) < 0) nn = uvt_v3_neg(nn);
            o = uvt_v3_add(h.hit.point, uvt_v3_scale(nn, UVT_R(1e-4) * rad));
        }
        if (do_shadow) shadowed += uvt_renderer_occluded(r, uvt_ray_make(o, uvt_v3_sub(light, o)), 0, 1);
    }
    for (i = 0; do_closest && i < n; i++) hits += uvt_renderer_closest(r, rays[i], 0, UVT_REAL_MAX, NULL);
    for (i = 0; do_inco && i < n; i++) ihits += uvt_renderer_intersect(r, inco[i], UVT_R(1e-4) * rad, UVT_REAL_MAX, NULL);
    printf("ray_batch %s, uvt_real = %s, box and packet tests %s: %zu primary (%ld hits), %zu shadow (%ld occluded), "
           "%zu incoherent (%ld hits); intersect calls %zu, occluded calls %zu\n",
           argv[2], UVT_REAL_NAME, uvt_bvh_simd(), do_primary || do_closest ? n : 0, hits, do_shadow ? n : 0, shadowed,
           do_inco ? n : 0, ihits, (size_t)(do_primary + do_inco + do_closest) * n, do_shadow ? n : 0);
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
    free(rays);
    free(inco);
    return 0;
}
