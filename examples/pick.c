/* pick.c - which primitive is under each pixel, and the whole record of
 * one of them: the two steps of a closest-hit query (render.h).
 *
 * uvt_renderer_closest finds the hit and returns only t, the primitive's
 * coordinates and its global number, which is all a pick buffer, a depth
 * map or a hit count needs. uvt_renderer_record then makes the record of a
 * hit you keep (the point, the unit normal, (u, v), the shading normal, the
 * material): the same bits uvt_renderer_intersect would have returned.
 *
 * The scene: a sphere (global number 0: spheres come first) standing on a
 * floor quad (number 1), with a triangle behind it (number 2). The program
 * prints the pick buffer of a 56 x 20 view as characters (. nothing,
 * S sphere, F floor, T triangle), the number of pixels on each primitive,
 * and the record of the centre pixel.
 *
 *   cc pick.c $(pkg-config --cflags --libs uvtrace) -o pick && ./pick
 */
#include <stdio.h>

#include <uvtrace.h>
#include <uvtrace/render.h>
#include <uvtrace/scene.h>

static uvt_status build_scene(uvt_scene *scene)
{
    uvt_status st;
    uvt_sphere_object ball;
    const uvt_vec3 floor[4] = {{-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, {-3, 0, -3}};
    const uvt_vec2 floor_uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    const uvt_vec3 tri[3] = {{-2.5, 0, -2}, {2.5, 0, -2}, {0, 2.5, -2}};
    const uvt_vec2 tri_uv[3] = {{0, 0}, {1, 0}, {0.5, 1}};

    scene->camera.eye = uvt_v3(0, 1.2, 3.2);
    scene->camera.look_at = uvt_v3(0, 0.8, 0);
    scene->camera.up = uvt_v3(0, 1, 0);
    scene->camera.vfov_deg = 50;
    scene->camera.width = 56;
    scene->camera.height = 20;
    ball.sphere.center = uvt_v3(0, 0.8, 0);
    ball.sphere.radius = 0.8;
    ball.material = -1;
    if ((st = uvt_scene_add_sphere(scene, ball))) return st;
    if ((st = uvt_scene_add_quad(scene, floor, floor_uv, -1, NULL))) return st;
    return uvt_scene_add_triangle(scene, tri, tri_uv, -1, NULL);
}

int main(void)
{
    static const char mark[] = "SFT";
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_status st;
    long count[3] = {0, 0, 0}, none = 0;
    int x, y;

    uvt_scene_init(&scene);
    st = build_scene(&scene);
    if (st == UVT_OK) st = uvt_renderer_new(&scene, &r);
    if (st != UVT_OK) {
        fprintf(stderr, "pick: %s\n", uvt_strerror(st));
        uvt_scene_free(&scene);
        return 1;
    }

    /* Step 1 for every pixel: which primitive, no record. */
    for (y = 0; y < scene.camera.height; y++) {
        char line[64]; /* width + 1 */
        for (x = 0; x < scene.camera.width; x++) {
            uvt_closest c;
            uvt_ray ray = uvt_camera_ray(&scene.camera, x + 0.5, y + 0.5);
            if (uvt_renderer_closest(r, ray, 0, UVT_REAL_MAX, &c) && c.primitive < 3) {
                line[x] = mark[c.primitive];
                count[c.primitive]++;
            } else {
                line[x] = '.';
                none++;
            }
        }
        line[x] = '\0';
        printf("%s\n", line);
    }
    printf("pixels: sphere %ld, floor %ld, triangle %ld, nothing %ld\n", count[0], count[1], count[2], none);

    /* Step 2 for one pixel: the record of the hit found in step 1. */
    {
        uvt_ray ray = uvt_camera_ray(&scene.camera, scene.camera.width / 2.0, scene.camera.height / 2.0);
        uvt_closest c;
        uvt_intersection rec;
        if (uvt_renderer_closest(r, ray, 0, UVT_REAL_MAX, &c) &&
            uvt_renderer_record(r, ray, 0, UVT_REAL_MAX, &c, &rec) == UVT_OK) {
            printf("centre: primitive %lu (%s) at t = %.4f, point (%.4f, %.4f, %.4f), normal (%.4f, %.4f, %.4f), "
                   "uv (%.4f, %.4f)\n",
                   (unsigned long)c.primitive,
                   rec.kind == UVT_KIND_SPHERE ? "sphere" : rec.kind == UVT_KIND_QUAD ? "quad" : "triangle",
                   (double)c.t, (double)rec.hit.point.x, (double)rec.hit.point.y, (double)rec.hit.point.z,
                   (double)rec.hit.normal.x, (double)rec.hit.normal.y, (double)rec.hit.normal.z, (double)rec.uv.x,
                   (double)rec.uv.y);
        } else {
            printf("centre: nothing\n");
        }
    }
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
    return 0;
}
