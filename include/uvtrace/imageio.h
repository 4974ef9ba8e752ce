/* uvtrace/imageio.h - reading and writing image files: the built-in binary
 * PGM/PPM (P5, P6) and PFM codecs, and OpenImageIO for everything else when
 * the library is built with it.
 *
 * OPENIMAGEIO AS A MODULE. libuvtrace does not link OpenImageIO: a build
 *   with it (WITH_OIIO=1) also makes the module libuvtrace-oiio.so.VERSION,
 *   installed beside the library, and the first file whose format needs
 *   OpenImageIO loads it (dlopen, once per process, thread-safe). A program
 *   that reads and writes only PPM/PGM/PFM, or no image at all, never maps
 *   OpenImageIO: `uvtrace --version` starts in ~2 ms instead of ~0.2 s. The
 *   module is looked for beside libuvtrace (the shared library, or the
 *   program the static library is linked into), beside the running program,
 *   in its ../lib, then in the configured LIBDIR; the environment variable
 *   UVT_OIIO_MODULE=/path/to/module overrides all of them. A module or an
 *   OpenImageIO that cannot be loaded gives UVT_ERR_UNSUPPORTED with e.g.
 *   "PNG files need OpenImageIO, but its module ... could not be loaded
 *   (...): install it (make deps, ...) and rebuild, or use .ppm or .pfm";
 *   the built-in formats keep working.
 *
 * FORMATS, chosen by the file extension (case-insensitive):
 *   .ppm .pgm .pnm .pfm   always built in. On reading, the file's magic
 *                         number decides (a .ppm holding "Pf" data loads).
 *   .png .jpg .jpeg .tif .tiff .exr .hdr .bmp .tga ... and any other
 *                         extension OpenImageIO knows: only in a build with
 *                         OpenImageIO (uvt_imageio_has_oiio()); without it
 *                         they fail with UVT_ERR_UNSUPPORTED and the message
 *                         "PNG files need OpenImageIO: install it (make deps,
 *                         or apt-get install libopenimageio-dev) and rebuild,
 *                         or use .ppm or .pfm".
 *   anything else         UVT_ERR_UNSUPPORTED, "unknown image file extension".
 *
 * COLOUR (CONVENTIONS 7 in uvtrace.h). Images in memory are linear floats.
 *   Integer files (8-bit PPM/PGM/PNG/JPEG/..., 16-bit PPM/PNG/TIFF) hold
 *   sRGB-encoded codes: code k of a file with maximum M reads as
 *   uvt_srgb_to_linear(k / M): 8-bit 188 -> 0.7373 -> 0.5029 linear,
 *   255 -> 1.0, 0 -> 0.0. With UVT_IO_RAW (data textures: normal maps,
 *   masks) the value is k / M as it is: 188 -> 0.7373.
 *   Float files (PFM, EXR, HDR) are linear and read unchanged; a NaN or
 *   infinite value in any of them is rejected (UVT_ERR_FORMAT) with its
 *   texel's position, "x.exr: texel (3, 1) channel 2 is NaN ..." (the
 *   check covers every float format; Radiance HDR's RGBE codes cannot
 *   hold either, EXR and TIFF float can).
 *   A file its decoder reports as damaged or short (a truncated JPEG,
 *   which libjpeg would finish in grey) is UVT_ERR_FORMAT too.
 *   Alpha (the last channel of a 2- or 4-channel image) is never sRGB-coded.
 *
 * WRITING 8-bit files: each colour value is clamped to [0, 1] (NaN -> 0),
 *   sRGB-encoded unless UVT_IO_RAW, and rounded to the nearest code:
 *   linear 0.5 -> sRGB 0.7354 -> 187.5... -> 188; raw 0.5 -> 128.
 *   The round trip 8-bit -> linear -> 8-bit returns every code unchanged.
 *   Which formats are 8-bit: .ppm .pgm .pnm .png .jpg .jpeg .bmp .tga .gif
 *   .tif .tiff (TIFF is written as 8-bit, its most common form; use .exr or
 *   .pfm for float output). Float: .pfm, .exr (32-bit float, exact), .hdr.
 *   Channel mapping of the built-in writers:
 *     .ppm  P6 RGB: gray (1-2 channels) is repeated into R, G, B; alpha is
 *           dropped.
 *     .pgm  P5 gray: RGB is reduced to its linear luminance
 *           Y = 0.2126 R + 0.7152 G + 0.0722 B; alpha is dropped.
 *     .pnm  P5 for 1-2 channels, P6 for 3-4.
 *     .pfm  "Pf" for 1-2 channels, "PF" for 3-4; alpha dropped. Written
 *           little-endian (scale -1.0); NaN is written as 0 and +-infinity
 *           as +-FLT_MAX, so uvtrace reads back every PFM it writes.
 *   OpenImageIO formats keep all 1-4 channels, except that alpha is dropped
 *   where the format has none (JPEG, HDR) and gray is repeated into RGB
 *   where it has no gray (HDR, GIF, WebP). Size limits of the formats
 *   themselves (UVT_ERR_LIMIT, known before any pixel is computed with
 *   uvt_image_save_check): JPEG 65500 pixels a side, WebP 16383, GIF, TGA
 *   and SGI 65535, ICO 256.
 *
 * SAFE OUTPUT. uvt_image_save never leaves a half-written file under the
 *   destination's name: it writes "<dir>/.<name>.tmp-XXXXXX.<ext>" in the
 *   destination's folder, flushes it to disk (fsync), and renames it over
 *   the destination, which rename() does atomically. On any failure the
 *   temporary file is removed and an existing destination is untouched.
 *   (A SIGKILL or a crash in the middle can leave the temporary file
 *   behind; a program that can be interrupted should block its signals
 *   around the save, as uvtrace does, and ignore SIGXFSZ, so that a file
 *   size limit gives UVT_ERR_IO "File too large" instead of killing it.)
 *   The temporary name keeps at most 200 bytes of the destination's name,
 *   so every name up to NAME_MAX (255 bytes) can be written; no message
 *   names the temporary file.
 * OUTPUT FILES, decided before anything is written (the same answer for
 *   every format):
 *   - missing: created, 0666 minus the umask;
 *   - an existing regular file: replaced, keeping its permission bits;
 *     one this process may not write (access W_OK: read-only, or on a
 *     read-only file system) is refused, UVT_ERR_IO "cannot replace:
 *     Permission denied (the file is read-only)", and left as it is;
 *   - a symbolic link: followed; the file it leads to is replaced as
 *     above (in that file's folder) and the link is kept; a dangling link
 *     is refused;
 *   - a directory, FIFO, socket or device (also behind a link): refused,
 *     UVT_ERR_IO, never written into or replaced - so `-o /dev/null` or a
 *     FIFO cannot block or swallow the output, and no device node is ever
 *     renamed over.
 *
 * BUILT-IN READER RULES (the full Netpbm/PFM grammar, checked):
 *   magic "P6" (RGB), "P5" (gray), "PF" (RGB float), "Pf" (gray float), then
 *   whitespace-separated width, height and maxval (P5/P6) or scale (PFM);
 *   '#' starts a comment up to the end of the line, anywhere between tokens;
 *   exactly one whitespace byte follows the maxval or scale, then the raster.
 *   Numbers are plain decimal digits (no sign); width and height are
 *   1..UVT_IMAGE_MAX_DIM, width * height * channels <= UVT_IMAGE_MAX_TEXELS,
 *   both checked before anything is allocated (UVT_ERR_LIMIT otherwise).
 *   maxval is 1..65535: up to 255 one byte per value, else two, big-endian;
 *   a value above maxval is an error. The PFM scale's sign is the byte
 *   order (negative = little-endian); its magnitude is ignored; 0 is an
 *   error. PFM rows are stored bottom to top and are flipped on reading and
 *   writing, so row 0 of a uvt_image is always the top. A NaN or infinite
 *   PFM value is rejected with its texel position. Bytes after the raster
 *   are ignored for P5/P6 (Netpbm allows several images in one file: the
 *   first is read) and an error for PFM (usually a wrong width or height).
 *   ASCII P1-P3, bitmaps P4 and PAM P7 give UVT_ERR_UNSUPPORTED.
 *
 * ERRORS fill the optional uvt_diag: header errors with line and column,
 *   e.g. "big.ppm:1:4: width 100000 exceeds the limit 65536"; data errors
 *   without them, e.g. "x.pfm: texel (2, 0) channel 1 is NaN ...".
 *   Status codes: UVT_ERR_IO (missing, directory, not a regular file -
 *   FIFO, socket, device, refused before reading, so nothing blocks or
 *   reads forever -, unreadable, write or rename failed; the message
 *   carries the system's strerror text),
 *   UVT_ERR_FORMAT (malformed), UVT_ERR_LIMIT (too large),
 *   UVT_ERR_UNSUPPORTED (format not in this build), UVT_ERR_ARG (NULL or an
 *   invalid image), UVT_ERR_NOMEM.
 *
 *   uvtrace never prints, but one library below it does: OpenImageIO 2.4
 *   leaves libpng's default error printer in place, so a corrupt PNG also
 *   writes "libpng error: ..." to stderr.
 *
 * THREADS. Every function here may be called from several threads at once
 * on different images and files.
 */
#ifndef UVTRACE_IMAGEIO_H
#define UVTRACE_IMAGEIO_H

#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* The flags of uvt_image_load / uvt_image_save / uvt_image_decode_pnm:
 * 0 or UVT_IO_RAW (a data texture), defined in image.h beside
 * uvt_quantize8, the 8-bit code every 8-bit writer here stores. */

/* Reads the image file at path into *img (rows top to bottom, 1-4 channels:
 * P5 and Pf give 1, P6 and PF give 3, OpenImageIO files keep their first
 * min(channels, 4) channels). flags: 0 or UVT_IO_RAW.
 * On success the caller owns img->data: free it with uvt_image_free.
 * On failure *img is {0, 0, 0, NULL} and diag (may be NULL) says why. */
uvt_status uvt_image_load(const char *path, unsigned flags, uvt_image *img, uvt_diag *diag);

/* Writes img (1-4 channels, sizes within the limits, data not NULL: else
 * UVT_ERR_ARG) to path, in the format of path's extension, atomically (see
 * SAFE OUTPUT above). flags: 0 or UVT_IO_RAW. img is not modified and
 * stays owned by the caller. */
uvt_status uvt_image_save(const char *path, const uvt_image *img, unsigned flags, uvt_diag *diag);

/* The checks uvt_image_save makes before it writes, for an image of width
 * x height x channels, made now: the name, the destination (OUTPUT FILES
 * above), the format (loading OpenImageIO's module when the format needs
 * it), the format's size limit, and that the destination's folder takes a
 * new file (a temporary one is created and removed). A program calls it
 * before work that may take minutes, such as a render, so that a bad -o
 * fails at once. Same status codes and messages as uvt_image_save; the
 * messages name path, never a temporary file. */
uvt_status uvt_image_save_check(const char *path, int width, int height, int channels,
                                uvt_diag *diag);

/* Decodes a whole P5, P6, PF or Pf file held in memory (data, size bytes),
 * the reader uvt_image_load uses for .ppm/.pgm/.pnm/.pfm; meant for tests
 * and fuzzing. name is only used in diagnostics (NULL: "(memory)"). data is
 * not kept. Same ownership and failure contract as uvt_image_load. */
uvt_status uvt_image_decode_pnm(const void *data, size_t size, const char *name, unsigned flags,
                                uvt_image *img, uvt_diag *diag);

/* true when this library was built with OpenImageIO (its module may still
 * be missing at run time; the first PNG then fails with the reason). */
bool uvt_imageio_has_oiio(void);

/* A constant description of the codecs, known without loading anything:
 * "OpenImageIO 2.4.7.1 (module libuvtrace-oiio.so.1.0.0, loaded on first
 * use) + built-in PPM/PGM/PFM", or "built-in PPM/PGM/PFM only". Never
 * NULL, never free. */
const char *uvt_imageio_backend(void);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
