/* tests/bench/bench_threads.c - thread scaling of a whole render (issue 15):
 * the demo scene and Spot alone (tests/bench/spot.scene) at 1024 x 768,
 * 4 spp, rendered with 1 and with 2 threads, alternately (1, 2, 1, 2, ...)
 * so that both see the same load from other processes. Prints, per scene:
 * the scene load and uvt_renderer_new times (serial parts: file reading,
 * texture decode, BVH build), the render's wall time with 1 and 2 threads
 * (median of REPS, and min), its CPU time (all threads; 2 threads doing
 * more work than 1 -- a lock, false sharing -- shows here even when other
 * processes take the cores) and CPU / wall (how many cores it got), the
 * speed-up median(1 thread) / median(2 threads), and the load
 * average before and after. Images of 1 and 2 threads are compared byte
 * for byte (the project's guarantee).
 *
 * Usage: bench_threads [--reps N] [--size WxH] [--spp N] [SCENE ...]
 *        (default scenes: examples/scenes/demo.scene tests/bench/spot.scene) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"
#include "uvtrace.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void print_load(const char *when)
{
    FILE *f = fopen("/proc/loadavg", "r");
    char buf[64] = "?";
    if (f) {
        if (!fgets(buf, sizeof buf, f)) strcpy(buf, "?");
        fclose(f);
    }
    printf("load %s: %s", when, buf);
    if (!strchr(buf, '\n')) printf("\n");
}

static void run_scene(const char *path, int w, int h, int spp, int reps)
{
    uvt_scene scene;
    uvt_renderer *r = NULL;
    uvt_camera cam;
    uvt_diag diag;
    double t0, t_load, t_new, wall[2][64], cpu[2][64];
    int rep, k, same = 1;
    uvt_image first;
    memset(&first, 0, sizeof first);
    memset(&diag, 0, sizeof diag);
    t0 = bench_now();
    if (uvt_scene_load(path, &scene, &diag) != UVT_OK) {
        printf("%s: cannot load\n", path);
        return;
    }
    t_load = bench_now() - t0;
    t0 = bench_now();
    if (uvt_renderer_new(&scene, &r) != UVT_OK) {
        printf("%s: no renderer\n", path);
        uvt_scene_free(&scene);
        return;
    }
    t_new = bench_now() - t0;
    cam = scene.camera;
    cam.width = w;
    cam.height = h;
    for (rep = 0; rep < reps; rep++)
        for (k = 0; k < 2; k++) {
            uvt_render_options opt;
            uvt_image img;
            double c0 = cpu_now();
            uvt_render_options_init(&opt);
            opt.spp = spp;
            opt.threads = k + 1;
            t0 = bench_now();
            if (uvt_render(r, &cam, &opt, &img) != UVT_OK) {
                printf("%s: render failed\n", path);
                break;
            }
            wall[k][rep] = bench_now() - t0;
            cpu[k][rep] = cpu_now() - c0;
            if (rep == 0 && k == 0) {
                first = img;
                continue;
            }
            if (memcmp(first.data, img.data, (size_t)w * (size_t)h * 3 * sizeof(float)) != 0) same = 0;
            uvt_image_free(&img);
        }
    {
        double m1, m2, mn1, mn2, c1, c2;
        bench_stats s1 = bench_stats_of(wall[0], reps), s2 = bench_stats_of(wall[1], reps);
        m1 = s1.median;
        mn1 = s1.min;
        m2 = s2.median;
        mn2 = s2.min;
        c1 = bench_stats_of(cpu[0], reps).median;
        c2 = bench_stats_of(cpu[1], reps).median;
        printf("| %s | %s | %dx%d %d spp | %.3f | %.4f | %.3f [%.3f] | %.3f [%.3f] | %.3f / %.3f | %.2f / %.2f | "
               "**%.2f** (min/min %.2f) | %s |\n",
               UVT_REAL_NAME, path, w, h, spp, t_load, t_new, m1, mn1, m2, mn2, c1, c2, c1 / m1, c2 / m2, m1 / m2,
               mn1 / mn2, same ? "yes" : "NO");
        fflush(stdout);
    }
    uvt_image_free(&first);
    uvt_renderer_free(r);
    uvt_scene_free(&scene);
}

int main(int argc, char **argv)
{
    int reps = 5, w = 1024, h = 768, spp = 4, i, n_scenes = 0;
    const char *scenes[16];
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--spp") && i + 1 < argc) spp = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &w, &h) != 2) return 2;
        } else if (argv[i][0] != '-' && n_scenes < 16) scenes[n_scenes++] = argv[i];
        else {
            fprintf(stderr, "usage: bench_threads [--reps N] [--size WxH] [--spp N] [SCENE ...]\n");
            return 2;
        }
    }
    if (reps < 1) reps = 1;
    if (reps > 64) reps = 64;
    if (!n_scenes) {
        scenes[n_scenes++] = "examples/scenes/demo.scene";
        scenes[n_scenes++] = "tests/bench/spot.scene";
    }
    print_load("before");
    printf("| precision | scene | size | load s | renderer_new s | 1 thread s median [min] | 2 threads s median [min] | "
           "CPU s 1 / 2 | CPU / wall 1 / 2 | speed-up | same image |\n|---|---|---|--:|--:|--:|--:|--:|--:|--:|---|\n");
    for (i = 0; i < n_scenes; i++) run_scene(scenes[i], w, h, spp, reps);
    print_load("after");
    return 0;
}
