/* texfilter.h - the renderer's filtered texture lookups (internal, not
 * installed): the MIP pyramids of the textures that filtered materials use,
 * one per texture and pair of wrap modes, and the lookup that joins a hit's
 * footprint (footprint.h) to a pyramid (mip.h). The behaviour is documented
 * in uvtrace/render.h ("FILTERED TEXTURES"). */
#ifndef UVT_TEXFILTER_H
#define UVT_TEXFILTER_H

#include "uvtrace/footprint.h"
#include "uvtrace/mip.h"
#include "uvtrace/render.h"

/* n_textures x 9 pyramids (wrap_u x wrap_v), empty (n_levels 0) until a
 * material needs one. */
typedef struct uvt__texfilter {
    size_t n_textures;
    uvt_mipmap *mips;
} uvt__texfilter;

/* Sizes the table for the scene's textures (all empty). */
uvt_status uvt__texfilter_init(uvt__texfilter *tf, const uvt_scene *scene);

/* Builds every pyramid that a material of the scene now asks for
 * (filter trilinear or ewa, with a texture) and that is not built yet.
 * Not thread-safe: call it between renders. */
uvt_status uvt__texfilter_update(uvt__texfilter *tf, const uvt_scene *scene);

/* Whether a material asks for a pyramid that is not built. */
bool uvt__texfilter_missing(const uvt__texfilter *tf, const uvt_scene *scene);

void uvt__texfilter_free(uvt__texfilter *tf);

/* The texture colour of material mat (mat->texture >= 0) at the hit sh made
 * by the ray differential rd: trilinear or EWA through the pyramid with the
 * hit's footprint, else uvt_image_sample. *lod (not NULL) receives the MIP
 * level used (0 without a pyramid). Thread-safe (reads only). */
uvt_color uvt__texfilter_sample(const uvt__texfilter *tf, const uvt_scene *scene,
                                const uvt_material *mat, const uvt_intersection *sh,
                                const uvt_ray_differential *rd, float *lod);

#endif
