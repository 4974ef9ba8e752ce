/* texfilter.c - the renderer's MIP pyramids and filtered lookups (see
 * texfilter.h and "FILTERED TEXTURES" in uvtrace/render.h). */
#include <stdlib.h>

#include "texfilter.h"

static bool is_filtered(uvt_filter f) { return f == UVT_FILTER_TRILINEAR || f == UVT_FILTER_EWA; }

/* Any value other than repeat and mirror samples as clamp (image.h). */
static int wrap_index(uvt_wrap w) { return w == UVT_WRAP_REPEAT ? 0 : w == UVT_WRAP_MIRROR ? 2 : 1; }
static uvt_wrap wrap_of(int i) { return i == 0 ? UVT_WRAP_REPEAT : i == 2 ? UVT_WRAP_MIRROR : UVT_WRAP_CLAMP; }

/* The slot of (texture, wraps), or NULL when the material needs none. */
static uvt_mipmap *slot(const uvt__texfilter *tf, const uvt_material *mat)
{
    if (!is_filtered(mat->sampler.filter) || mat->texture < 0 || (size_t)mat->texture >= tf->n_textures)
        return NULL;
    return &tf->mips[(size_t)mat->texture * 9 + (size_t)(wrap_index(mat->sampler.wrap_u) * 3) +
                     (size_t)wrap_index(mat->sampler.wrap_v)];
}

uvt_status uvt__texfilter_init(uvt__texfilter *tf, const uvt_scene *scene)
{
    tf->n_textures = 0;
    tf->mips = NULL;
    if (scene->n_textures == 0) return UVT_OK;
    if (scene->n_textures > ((size_t)-1) / (9 * sizeof *tf->mips)) return UVT_ERR_LIMIT;
    tf->mips = (uvt_mipmap *)calloc(scene->n_textures * 9, sizeof *tf->mips);
    if (!tf->mips) return UVT_ERR_NOMEM;
    tf->n_textures = scene->n_textures;
    return UVT_OK;
}

uvt_status uvt__texfilter_update(uvt__texfilter *tf, const uvt_scene *scene)
{
    size_t i;
    for (i = 0; i < scene->n_materials; i++) {
        const uvt_material *mat = &scene->materials[i];
        uvt_mipmap *m = slot(tf, mat);
        size_t k;
        uvt_status st;
        if (!m || m->n_levels > 0) continue;
        k = (size_t)(m - tf->mips) % 9;
        st = uvt_mipmap_build(m, &scene->textures[mat->texture].image, wrap_of((int)(k / 3)),
                              wrap_of((int)(k % 3)));
        if (st) return st;
    }
    return UVT_OK;
}

bool uvt__texfilter_missing(const uvt__texfilter *tf, const uvt_scene *scene)
{
    size_t i;
    for (i = 0; i < scene->n_materials; i++) {
        const uvt_mipmap *m = slot(tf, &scene->materials[i]);
        if (m && m->n_levels == 0) return true;
    }
    return false;
}

void uvt__texfilter_free(uvt__texfilter *tf)
{
    size_t i;
    if (!tf) return;
    for (i = 0; i < tf->n_textures * 9; i++) uvt_mipmap_free(&tf->mips[i]);
    free(tf->mips);
    tf->mips = NULL;
    tf->n_textures = 0;
}

uvt_color uvt__texfilter_sample(const uvt__texfilter *tf, const uvt_scene *scene,
                                const uvt_material *mat, const uvt_intersection *sh,
                                const uvt_ray_differential *rd, float *lod)
{
    const uvt_mipmap *m = slot(tf, mat);
    *lod = 0;
    if (m && m->n_levels > 0) {
        uvt_footprint fp;
        /* On failure fp is zero: the base level (footprint.h). */
        (void)uvt_intersection_footprint(scene, sh, rd, &fp);
        return uvt_mipmap_sample(m, mat->sampler, sh->uv, fp, lod);
    }
    return uvt_image_sample(&scene->textures[mat->texture].image, mat->sampler, sh->uv);
}
