/* preview_render.c - the preview's render thread (cli/preview.c tells the
 * whole story: TWO THREADS, PROGRESSIVE REFINEMENT, FILTER AND WRAP): the
 * state it shares with the window's thread under one mutex, the steps of a
 * refinement, and the frames it hands over with their 8-bit display codes.
 * Only this file takes the mutex.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#if defined(UVT_WITH_GLFW) && UVT_WITH_GLFW

#include <time.h>

#include "preview_internal.h"

double pv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ---- Frames: a rendered image and its display bytes ---------------------- */

void pv_frame_free(pv_frame *f)
{
    if (!f) return;
    uvt_image_free(&f->image);
    free(f->rgb);
    free(f);
}

bool pv_image_8bit(const uvt_image *img, uvt_aov aov, uvt_image *copy, const uvt_image **use)
{
    size_t bytes = (size_t)img->width * (size_t)img->height * (size_t)img->channels * sizeof(float);
    copy->width = copy->height = copy->channels = 0;
    copy->data = NULL;
    *use = img;
    if (aov != UVT_AOV_DEPTH && aov != UVT_AOV_LOD) return true;
    if (uvt_image_new(copy, img->width, img->height, img->channels) != UVT_OK) return false;
    memcpy(copy->data, img->data, bytes);
    cli_aov_to_8bit(copy, aov);
    *use = copy;
    return true;
}

/* The display codes of an image rendered for aov, as an 8-bit file of
 * `uvtrace render` would hold them: cli_aov_to_8bit's rule (through
 * pv_image_8bit), then the writer's rounding, sRGB for colour and raw for
 * the data AOVs. False when out of memory. */
static bool pv_encode(const uvt_image *img, uvt_aov aov, unsigned char *rgb)
{
    uvt_image copy;
    const uvt_image *src;
    size_t p, n = (size_t)img->width * (size_t)img->height;
    int ch = img->channels, c;
    unsigned flags = aov != UVT_AOV_COLOR ? UVT_IO_RAW : 0u;
    if (!pv_image_8bit(img, aov, &copy, &src)) return false;
    for (p = 0; p < n; p++)
        for (c = 0; c < 3; c++)
            rgb[p * 3 + (size_t)c] =
                uvt_quantize8(src->data[p * (size_t)ch + (size_t)(c < ch ? c : ch - 1)], flags);
    uvt_image_free(&copy);
    return true;
}

/* ---- State shared by the two threads -------------------------------------- */

/* uvt_render_options.cancelled: called from uvt_render's workers, so the
 * flag (written by the UI thread) is read under the mutex that guards it. */
static bool pv_cancelled(void *user)
{
    pv_shared *sh = (pv_shared *)user;
    bool c;
    pthread_mutex_lock(&sh->mutex);
    c = sh->cancel;
    pthread_mutex_unlock(&sh->mutex);
    return c;
}

/* Every material's sampler = the scene's own with the overrides applied. */
static void pv_apply_samplers(pv_worker *w, int filter, int wrap)
{
    size_t i;
    for (i = 0; i < w->scene->n_materials; i++) {
        uvt_sampler s = w->scene_samplers[i];
        if (filter != PV_KEEP) s.filter = (uvt_filter)filter;
        if (wrap != PV_KEEP) s.wrap_u = s.wrap_v = (uvt_wrap)wrap;
        w->scene->materials[i].sampler = s;
    }
}

/* Step `step` of the refinement of view v: the camera and spp to render,
 * and whether it is the last step. */
static void pv_plan(const pv_view *v, int step, int quick_div, uvt_camera *cam, int *spp,
                    bool *last)
{
    *cam = v->camera;
    if (step == 0) {
        cam->width = v->camera.width / quick_div > 0 ? v->camera.width / quick_div : 1;
        cam->height = v->camera.height / quick_div > 0 ? v->camera.height / quick_div : 1;
        *spp = 1;
        *last = false;
    } else {
        long s = 1;
        int k;
        for (k = 1; k < step && s < v->spp; k++) s *= 4;
        *spp = s < v->spp ? (int)s : v->spp;
        *last = *spp >= v->spp;
    }
}

void *pv_render_thread(void *arg)
{
    pv_worker *w = (pv_worker *)arg;
    pv_shared *sh = w->sh;
    pv_view job;
    unsigned long gen = 0;
    int step = 0;
    bool finished = true; /* nothing to do until the first request */

    memset(&job, 0, sizeof job);
    pthread_mutex_lock(&sh->mutex);
    for (;;) {
        uvt_camera cam;
        uvt_render_options opt;
        uvt_image img = {0, 0, 0, NULL};
        uvt_status st;
        pv_frame *f = NULL;
        int spp;
        bool last, quick;
        double t0, secs;

        while (!sh->quit && sh->request_gen == gen && finished)
            pthread_cond_wait(&sh->wake, &sh->mutex);
        if (sh->quit) break;
        if (sh->request_gen != gen) {
            job = sh->request;
            gen = sh->request_gen;
            step = 0;
            finished = false;
            sh->cancel = false;
        }
        quick = step == 0;
        sh->in_quick = quick;
        pthread_mutex_unlock(&sh->mutex);

        pv_apply_samplers(w, job.filter, job.wrap);
        st = uvt_renderer_update_textures(w->renderer);
        pv_plan(&job, step, w->quick_div, &cam, &spp, &last);
        uvt_render_options_init(&opt);
        opt.spp = spp;
        opt.threads = w->threads;
        opt.aov = job.aov;
        opt.cancelled = quick ? NULL : pv_cancelled;
        opt.cancel_user = sh;
        t0 = pv_now();
        if (st == UVT_OK) st = uvt_render(w->renderer, &cam, &opt, &img);
        secs = pv_now() - t0;
        if (st == UVT_OK) {
            f = (pv_frame *)calloc(1, sizeof *f);
            if (f) f->rgb = (unsigned char *)malloc((size_t)img.width * (size_t)img.height * 3);
            if (!f || !f->rgb || !pv_encode(&img, job.aov, f->rgb)) {
                pv_frame_free(f);
                f = NULL;
                uvt_image_free(&img);
                st = UVT_ERR_NOMEM;
            } else {
                f->image = img;
                f->view = job;
                f->spp = spp;
                f->quick = quick;
                f->final = last;
                f->gen = gen;
                f->seconds = secs;
            }
        }
        if (w->verbose && st == UVT_OK)
            fprintf(stderr, "preview: rendered %dx%d, %d spp, %s in %.3f s\n", cam.width, cam.height,
                    spp, uvt_aov_name(job.aov), secs);
        if (quick && st == UVT_OK) {
            /* Aim step 0 at 10-40 ms: a drag then shows a new picture at
             * least every few display frames. */
            if (secs > 0.04 && w->quick_div < 32) w->quick_div *= 2;
            else if (secs < 0.01 && w->quick_div > 4) w->quick_div /= 2;
        }

        pthread_mutex_lock(&sh->mutex);
        sh->in_quick = false;
        if (st == UVT_OK && (gen == sh->request_gen || quick)) {
            /* A stale quick frame is still shown: feedback during a drag. */
            pv_frame_free(sh->ready);
            sh->ready = f;
            f = NULL;
            if (gen == sh->request_gen) {
                step++;
                finished = last;
            }
            glfwPostEmptyEvent();
        } else if (st == UVT_OK || st == UVT_ERR_CANCELLED) {
            sh->cancelled++;
            if (w->verbose)
                fprintf(stderr, "preview: cancelled the %dx%d %d spp render (view changed)\n",
                        cam.width, cam.height, spp);
        } else {
            sh->error = st;
            finished = true;
            glfwPostEmptyEvent();
        }
        pv_frame_free(f);
    }
    pthread_mutex_unlock(&sh->mutex);
    return NULL;
}


void pv_shared_init(pv_shared *sh)
{
    memset(sh, 0, sizeof *sh);
    pthread_mutex_init(&sh->mutex, NULL);
    pthread_cond_init(&sh->wake, NULL);
    sh->error = UVT_OK;
}

void pv_shared_destroy(pv_shared *sh)
{
    pv_frame_free(sh->ready);
    sh->ready = NULL;
    pthread_cond_destroy(&sh->wake);
    pthread_mutex_destroy(&sh->mutex);
}

void pv_render_stop(pv_shared *sh, pthread_t thread)
{
    pthread_mutex_lock(&sh->mutex);
    sh->quit = true;
    sh->cancel = true;
    pthread_cond_signal(&sh->wake);
    pthread_mutex_unlock(&sh->mutex);
    pthread_join(thread, NULL);
}

pv_frame *pv_shared_take(pv_shared *sh, uvt_status *error)
{
    pv_frame *f;
    pthread_mutex_lock(&sh->mutex);
    f = sh->ready;
    sh->ready = NULL;
    *error = sh->error;
    sh->error = UVT_OK;
    pthread_mutex_unlock(&sh->mutex);
    return f;
}

void pv_request(pv_ui *ui)
{
    pv_shared *sh = ui->sh;
    pthread_mutex_lock(&sh->mutex);
    sh->request = ui->view;
    sh->request_gen = ++ui->gen;
    if (!sh->in_quick) sh->cancel = true; /* step 0 finishes: a drag keeps its feedback */
    pthread_cond_signal(&sh->wake);
    pthread_mutex_unlock(&sh->mutex);
    ui->done = false;
    ui->frames_this_gen = 0;
    ui->note[0] = '\0';
}


#endif
