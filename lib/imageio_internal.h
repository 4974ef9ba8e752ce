/* imageio_internal.h - what lib/pnm.c, lib/imageio.c and lib/imageio_oiio.cpp
 * share; not installed. The OpenImageIO part is a small C interface so that
 * the C++ file is the only one that sees C++: it catches every exception,
 * never prints, and hands OIIO's own error text back in a caller's buffer.
 */
#ifndef UVT_IMAGEIO_INTERNAL_H
#define UVT_IMAGEIO_INTERNAL_H

#include <stdio.h>

#include "uvtrace/imageio.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The three built-in file layouts uvt__pnm_write can produce. */
typedef enum uvt__pnm_kind {
    UVT__PNM_P5, /* binary PGM, 8-bit gray */
    UVT__PNM_P6, /* binary PPM, 8-bit RGB */
    UVT__PNM_PFM /* PFM, 32-bit float; "Pf" for 1-2 channels, "PF" for 3-4 */
} uvt__pnm_kind;

/* Writes img to the open stream f (not closed, not flushed). name is only
 * for diagnostics. Checks ferror(f) at the end; UVT_ERR_IO then. */
uvt_status uvt__pnm_write(FILE *f, const char *name, uvt__pnm_kind kind, const uvt_image *img,
                          unsigned flags, uvt_diag *diag);


/* ---- The OpenImageIO module ----------------------------------------------
 * imageio_oiio.cpp is built as a shared module of its own (WITH_OIIO=1:
 * libuvtrace-oiio.so.VERSION, installed beside libuvtrace), so that neither
 * libuvtrace nor a program linked with it depends on OpenImageIO or the C++
 * runtime at link time. oiio_module.c dlopen()s it on the first file whose
 * format needs it. The module exports one object, uvt__oiio_module_v1, and
 * uses nothing of libuvtrace: images come back in memory from calloc, which
 * uvt_image_free releases, and its messages in the caller's buffers. */
#define UVT__OIIO_ABI 1 /* bumped whenever this interface changes */
#define UVT__OIIO_SYMBOL "uvt__oiio_module_v1"

typedef struct uvt__oiio_module {
    int abi; /* UVT__OIIO_ABI of the module's build */

    /* Reads subimage 0 of path as floats into *img (data from calloc;
     * keeps the first min(channels, 4) channels; sizes checked against
     * UVT_IMAGE_MAX_DIM / UVT_IMAGE_MAX_TEXELS before allocating). *int_bits
     * is set to the bits of an integer format (8, 16, 32: sRGB-encoded by
     * convention), 0 for float/half. Values are as OIIO converts them: an
     * integer code k of an n-bit format becomes k / (2^n - 1). Alpha is read
     * unassociated (straight), as uvt_image keeps it. A decoder that reports
     * damaged or missing data (a truncated JPEG's "premature end") is an
     * error, not a partly grey image. On failure *img is empty and msg holds
     * one sentence (OIIO's text). */
    uvt_status (*read)(const char *path, uvt_image *img, int *int_bits, char *msg,
                       size_t msgsize);

    /* Writes width x height x channels texels to path; the format comes from
     * path's extension. pixels are unsigned char when is_uint8, else float.
     * Alpha (the last of 2 or 4 channels) is dropped when the format cannot
     * store it (JPEG, HDR); gray is repeated into RGB where the format has
     * no gray (HDR, GIF, WebP). On failure msg holds one sentence. */
    uvt_status (*write)(const char *path, int width, int height, int channels,
                        const void *pixels, int is_uint8, char *msg, size_t msgsize);

    /* Does OIIO have a reader or writer for this extension (no dot)? */
    int (*knows_extension)(const char *ext);

    /* "OpenImageIO 2.4.7.1": the version the module was compiled with. */
    const char *version;
} uvt__oiio_module;

/* The module, loaded on the first call (thread-safe, once per process), or
 * NULL when this build has no OpenImageIO or the module cannot be loaded;
 * then *why (never NULL) says why in one sentence, e.g. "module
 * libuvtrace-oiio.so.1.0.0 not found beside libuvtrace or the program".
 * Where it is looked for: oiio_module.c. */
const uvt__oiio_module *uvt__oiio_get(const char **why);

#ifdef __cplusplus
}
#endif

#endif
