/* render_in_code.c - a scene built in C instead of read from a file: one
 * textured sphere (the chapter's sphere map, section 15.1) on a textured
 * floor quad (explicit per-vertex (u, v), section 15.2), lit by a point
 * light, rendered and written as a PPM.
 *
 * Both textures are made here, pixel by pixel, so the program needs no
 * image file and no OpenImageIO. Build it against the installed library and
 * run it:
 *
 *   cc render_in_code.c $(pkg-config --cflags --libs uvtrace) -o render_in_code
 *   ./render_in_code out.ppm
 *
 * (`make` in the repository also builds it as build/double/examples/render_in_code.)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <uvtrace.h>
#include <uvtrace/render.h>
#include <uvtrace/scene.h>

/* A w x h image of square cells of size texels, colours a and b. */
static uvt_status make_checker(uvt_image *img, int w, int h, int size, uvt_color a, uvt_color b)
{
    int x, y;
    uvt_status st = uvt_image_new(img, w, h, 3);
    if (st != UVT_OK) return st;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) uvt_image_set(img, x, y, ((x / size + y / size) % 2) ? a : b);
    return UVT_OK;
}

/* Adds a texture image to the scene and a material that uses it. The scene
 * moves the image's pixels in and leaves *img empty (also on failure), so
 * there is nothing to free. */
static uvt_status add_textured_material(uvt_scene *scene, uvt_image *img, uvt_wrap wrap, int *material)
{
    uvt_material m = uvt_material_default();
    uvt_status st = uvt_scene_add_texture(scene, img, &m.texture);
    if (st != UVT_OK) return st;
    m.color = uvt_v3(1, 1, 1); /* the texture's colour as it is */
    m.sampler.filter = UVT_FILTER_BILINEAR;
    m.sampler.wrap_u = wrap;
    m.sampler.wrap_v = wrap;
    return uvt_scene_add_material(scene, m, material);
}

static uvt_status build_scene(uvt_scene *scene)
{
    uvt_image img;
    uvt_status st;
    int ball, floor;
    uvt_sphere_object sphere;
    uvt_light light;

    /* The camera: 480 x 360 pixels, looking at the ball from the front. */
    scene->camera.eye = uvt_v3(0, 1.4, 4.5);
    scene->camera.look_at = uvt_v3(0, 0.7, 0);
    scene->camera.up = uvt_v3(0, 1, 0);
    scene->camera.vfov_deg = 40;
    scene->camera.width = 480;
    scene->camera.height = 360;
    scene->background = uvt_v3(0.5, 0.6, 0.8);
    scene->ambient = uvt_v3(0.1, 0.1, 0.1);

    /* Sphere texture: 16 x 8 cells over 256 x 128 texels, so every cell spans
     * 22.5 degrees of longitude (u) and of latitude (v). */
    if ((st = make_checker(&img, 256, 128, 16, uvt_rgba(0.9f, 0.3f, 0.1f, 1), uvt_rgba(0.95f, 0.9f, 0.8f, 1))))
        return st;
    if ((st = add_textured_material(scene, &img, UVT_WRAP_REPEAT, &ball))) return st;

    /* Floor texture: a 2 x 2 checker repeated, uv 0..6 across the floor. */
    if ((st = make_checker(&img, 64, 64, 32, uvt_rgba(0.1f, 0.1f, 0.1f, 1), uvt_rgba(0.7f, 0.7f, 0.7f, 1))))
        return st;
    if ((st = add_textured_material(scene, &img, UVT_WRAP_REPEAT, &floor))) return st;

    sphere.sphere.center = uvt_v3(0, 0.8, 0);
    sphere.sphere.radius = 0.8;
    sphere.material = ball;
    if ((st = uvt_scene_add_sphere(scene, sphere))) return st;

    /* The floor: one quad, corners p0 = P(0,0), p1 = P(1,0), p2 = P(1,1),
     * p3 = P(0,1), counter-clockwise seen from above, each with its (u, v).
     * No normals: the geometric one is used. */
    {
        const uvt_vec3 p[4] = {{-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}};
        const uvt_vec2 uv[4] = {{0, 0}, {6, 0}, {6, 6}, {0, 6}};
        if ((st = uvt_scene_add_quad(scene, p, uv, floor, NULL))) return st;
    }

    /* A point light up and to the right; its light falls off as 1 / d^2. */
    light.kind = UVT_LIGHT_POINT;
    light.position = uvt_v3(3, 5, 4);
    light.direction = uvt_v3(0, -1, 0);
    light.color = uvt_v3(45, 45, 45);
    return uvt_scene_add_light(scene, light);
}

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "render_in_code.ppm";
    uvt_scene scene;
    uvt_renderer *renderer = NULL;
    uvt_render_options opt;
    uvt_image img = {0, 0, 0, NULL};
    uvt_diag diag;
    uvt_status st;
    char msg[1024];

    uvt_scene_init(&scene);
    memset(&diag, 0, sizeof diag);
    st = build_scene(&scene);
    /* The _diag form says which object is wrong if the scene was edited badly. */
    if (st == UVT_OK) st = uvt_renderer_new_diag(&scene, &renderer, &diag);
    if (st == UVT_OK) {
        uvt_render_options_init(&opt); /* 1 sample per pixel, one thread per core */
        opt.spp = 4;
        st = uvt_render(renderer, &scene.camera, &opt, &img);
    }
    if (st != UVT_OK) {
        fprintf(stderr, "render_in_code: %s\n",
                diag.message[0] ? uvt_diag_format(&diag, msg, sizeof msg) : uvt_strerror(st));
    } else if ((st = uvt_image_save(out, &img, 0, &diag)) != UVT_OK) {
        fprintf(stderr, "render_in_code: %s\n", uvt_diag_format(&diag, msg, sizeof msg));
    } else {
        printf("wrote %s (%dx%d)\n", out, img.width, img.height);
    }
    uvt_image_free(&img);
    uvt_renderer_free(renderer);
    uvt_scene_free(&scene);
    return st == UVT_OK ? 0 : 1;
}
