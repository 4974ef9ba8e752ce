/* imageio.c - uvt_image_load / uvt_image_save: choosing a codec by the file
 * extension, reading files whole, and atomic output (a temporary file in the
 * destination's folder, fsync, rename), with every decision about the
 * destination made before a byte is written (plan_output). The codecs live
 * in pnm.c and, when built with OpenImageIO, in the module built from
 * imageio_oiio.cpp, which oiio_module.c loads on first use.
 */
#define _XOPEN_SOURCE 700 /* realpath */

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include "imageio_internal.h"
#include "internal.h"
#include "text.h"

#if defined(UVT_WITH_OIIO) && UVT_WITH_OIIO
#define UVT__HAVE_OIIO 1
#else
#define UVT__HAVE_OIIO 0
#endif

/* How a file extension is handled. */
typedef enum ext_kind {
    EXT_NONE,     /* no extension at all */
    EXT_UNKNOWN,  /* not a format we know of */
    EXT_PPM,      /* built in: P6 */
    EXT_PGM,      /* built in: P5 */
    EXT_PNM,      /* built in: P5 or P6 by channel count */
    EXT_PFM,      /* built in: PF or Pf */
    EXT_OIIO8,    /* OpenImageIO, written as 8-bit sRGB */
    EXT_OIIOFLOAT /* OpenImageIO, written as linear float */
} ext_kind;

typedef struct ext_info {
    const char *ext;  /* lower case, no dot */
    const char *name; /* for "PNG files need OpenImageIO" */
    ext_kind kind;
    int max_side;     /* the format's own limit on width and height, or 0:
                         only UVT_IMAGE_MAX_DIM */
} ext_info;

/* Format limits (known before any work is done, uvt_image_save_check):
 * JPEG 65500 pixels a side (libjpeg's JPEG_MAX_DIMENSION), WebP 16383 (its
 * 14-bit fields), GIF and TGA 65535 (16-bit fields), ICO 256. */
static const ext_info ext_table[] = {
    {"ppm", "PPM", EXT_PPM, 0},           {"pgm", "PGM", EXT_PGM, 0},
    {"pnm", "PNM", EXT_PNM, 0},           {"pfm", "PFM", EXT_PFM, 0},
    {"png", "PNG", EXT_OIIO8, 0},         {"jpg", "JPEG", EXT_OIIO8, 65500},
    {"jpeg", "JPEG", EXT_OIIO8, 65500},   {"jpe", "JPEG", EXT_OIIO8, 65500},
    {"tif", "TIFF", EXT_OIIO8, 0},        {"tiff", "TIFF", EXT_OIIO8, 0},
    {"bmp", "BMP", EXT_OIIO8, 0},         {"tga", "TGA", EXT_OIIO8, 65535},
    {"gif", "GIF", EXT_OIIO8, 65535},     {"webp", "WebP", EXT_OIIO8, 16383},
    {"psd", "PSD", EXT_OIIO8, 0},         {"sgi", "SGI", EXT_OIIO8, 65535},
    {"jp2", "JPEG 2000", EXT_OIIO8, 0},   {"j2k", "JPEG 2000", EXT_OIIO8, 0},
    {"heic", "HEIF", EXT_OIIO8, 0},       {"avif", "AVIF", EXT_OIIO8, 0},
    {"ico", "ICO", EXT_OIIO8, 256},       {"dpx", "DPX", EXT_OIIO8, 0},
    {"tx", "TIFF texture", EXT_OIIO8, 0}, {"dds", "DDS", EXT_OIIO8, 0},
    {"exr", "OpenEXR", EXT_OIIOFLOAT, 0}, {"sxr", "OpenEXR", EXT_OIIOFLOAT, 0},
    {"hdr", "Radiance HDR", EXT_OIIOFLOAT, 0}, {"rgbe", "Radiance HDR", EXT_OIIOFLOAT, 0},
};

/* The extension of path's last component, lower-cased into ext (at most
 * size - 1 characters; longer ones are cut, which no known one is). A
 * leading dot (".profile") is not an extension. */
static bool path_extension(const char *path, char *ext, size_t size)
{
    const char *base = strrchr(path, '/'), *dot;
    size_t i;
    base = base ? base + 1 : path;
    dot = strrchr(base, '.');
    if (!dot || dot == base || dot[1] == '\0') return false;
    for (i = 0; dot[1 + i] && i + 1 < size; i++) {
        char c = dot[1 + i];
        ext[i] = (char)(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    }
    ext[i] = '\0';
    return true;
}

/* Classifies path; *info is the table row, or NULL. Only an extension
 * that is not built in asks OpenImageIO (loading its module). */
static ext_kind classify(const char *path, char *ext, size_t size, const ext_info **info)
{
    size_t i;
#if UVT__HAVE_OIIO
    const uvt__oiio_module *m;
    const char *why;
#endif
    *info = NULL;
    if (!path_extension(path, ext, size)) return EXT_NONE;
    for (i = 0; i < sizeof ext_table / sizeof ext_table[0]; i++) {
        if (strcmp(ext, ext_table[i].ext) == 0) {
            *info = &ext_table[i];
#if UVT__HAVE_OIIO
            /* In the table but missing from this OpenImageIO build (e.g.
             * no WebP plugin): unknown to us. A module that cannot be
             * loaded is reported when the file is read or written. */
            if (ext_table[i].kind >= EXT_OIIO8 && (m = uvt__oiio_get(&why)) != NULL &&
                !m->knows_extension(ext))
                return EXT_UNKNOWN;
#endif
            return ext_table[i].kind;
        }
    }
#if UVT__HAVE_OIIO
    if ((m = uvt__oiio_get(&why)) != NULL && m->knows_extension(ext)) return EXT_OIIO8;
#endif
    return EXT_UNKNOWN;
}

/* The error for a path this build cannot handle. */
static uvt_status extension_error(const char *path, ext_kind kind, const char *ext,
                                  const ext_info *info, uvt_diag *diag)
{
    if (kind == EXT_NONE)
        return uvt__fail(diag, UVT_ERR_UNSUPPORTED, path, 0, 0,
                         "no file extension: cannot tell the image format (use .ppm, .pfm%s)",
                         UVT__HAVE_OIIO ? ", .png, .exr, ..." : "");
    if (kind == EXT_UNKNOWN || !info)
        return uvt__fail(diag, UVT_ERR_UNSUPPORTED, path, 0, 0,
                         "unknown image file extension '.%s': this build handles %s", ext,
                         UVT__HAVE_OIIO ? ".ppm, .pgm, .pnm, .pfm and the formats of OpenImageIO"
                                        : ".ppm, .pgm, .pnm and .pfm");
#if UVT__HAVE_OIIO
    {
        const char *why;
        (void)uvt__oiio_get(&why);
        return uvt__fail(diag, UVT_ERR_UNSUPPORTED, path, 0, 0,
                         "%s files need OpenImageIO, but %s: install it (make deps, or apt-get "
                         "install libopenimageio-dev) and rebuild, or use .ppm or .pfm",
                         info->name, why);
    }
#else
    return uvt__fail(diag, UVT_ERR_UNSUPPORTED, path, 0, 0,
                     "%s files need OpenImageIO: install it (make deps, or apt-get install "
                     "libopenimageio-dev) and rebuild, or use .ppm or .pfm",
                     info->name);
#endif
}

/* The module, or NULL after the "needs OpenImageIO" error. */
#if UVT__HAVE_OIIO
static const uvt__oiio_module *need_oiio(const char *path, ext_kind kind, const char *ext,
                                         const ext_info *info, uvt_diag *diag)
{
    const char *why;
    const uvt__oiio_module *m = uvt__oiio_get(&why);
    if (!m) (void)extension_error(path, kind, ext, info, diag);
    return m;
}
#endif

bool uvt_imageio_has_oiio(void) { return UVT__HAVE_OIIO != 0; }

const char *uvt_imageio_backend(void)
{
#if UVT__HAVE_OIIO
    return "OpenImageIO " UVT_OIIO_VERSION " (module " UVT_MODULE_NAME ", loaded on first use) "
           "+ built-in PPM/PGM/PFM";
#else
    return "built-in PPM/PGM/PFM only";
#endif
}

/* No built-in file can be larger than this and still be within the limits:
 * 4-byte PFM floats for UVT_IMAGE_MAX_TEXELS values, plus room for a
 * header (and, for P5/P6, ignored trailing bytes). */
#define UVT__MAX_FILE_BYTES ((size_t)UVT_IMAGE_MAX_TEXELS * 4u + ((size_t)1 << 20))

/* Reads the whole regular file into a malloc'ed buffer (the caller frees
 * it); the size limit is checked before anything is allocated or read. */
static uvt_status read_whole_file(const char *path, unsigned char **out, size_t *out_size,
                                  uvt_diag *diag)
{
    unsigned long long size;
    int fd, e;
    uvt_status s;
    unsigned char *buf;
    size_t len = 0;
    *out = NULL;
    *out_size = 0;
    if ((s = uvt__open_regular(path, &fd, &size, diag))) return s;
    if (size > (unsigned long long)UVT__MAX_FILE_BYTES) {
        close(fd);
        return uvt__fail(diag, UVT_ERR_LIMIT, path, 0, 0,
                         "file of %llu bytes is larger than any image within the limits", size);
    }
    /* Its size plus one byte, so that EOF shows on the first pass; a file
     * that grows while it is read is cut there. */
    buf = (unsigned char *)malloc((size_t)size + 1);
    if (!buf) {
        close(fd);
        return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory reading the file");
    }
    while (len < (size_t)size + 1) {
        ssize_t n = read(fd, buf + len, (size_t)size + 1 - len);
        if (n < 0) {
            if (errno == EINTR) continue;
            e = errno;
            free(buf);
            close(fd);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot read: %s", UVT__ERRNO_TEXT(e));
        }
        if (n == 0) break;
        len += (size_t)n;
    }
    close(fd);
    if (len > (size_t)size) len = (size_t)size;
    *out = buf;
    *out_size = len;
    return UVT_OK;
}

#if UVT__HAVE_OIIO
/* The same rule for every format as the PFM reader's: a NaN or infinite
 * value is rejected with its position (OpenImageIO passes EXR and HDR
 * values through as stored). */
static uvt_status check_finite(const char *path, const uvt_image *img, uvt_diag *diag)
{
    const int C = img->channels;
    size_t i, n = (size_t)img->width * (size_t)img->height * (size_t)C;
    for (i = 0; i < n; i++)
        if (!isfinite(img->data[i])) {
            size_t t = i / (size_t)C;
            return uvt__fail(diag, UVT_ERR_FORMAT, path, 0, 0,
                             "texel (%d, %d) channel %d is %s (texels count from the top-left)",
                             (int)(t % (size_t)img->width), (int)(t / (size_t)img->width),
                             (int)(i % (size_t)C), isnan(img->data[i]) ? "NaN" : "infinite");
        }
    return UVT_OK;
}

#endif

#if UVT__HAVE_OIIO
/* OpenImageIO gives k / (2^n - 1) for integer files; decode the sRGB curve
 * on the colour channels (alpha, the last of 2 or 4, stays linear). 8-bit
 * codes are recovered exactly (k = v 255 rounded) and go through the same
 * table as the PPM reader, so a PNG and a PPM of the same codes load the
 * same floats. */
static void srgb_decode_colour(uvt_image *img, int bits)
{
    const int C = img->channels;
    const int colour = (C == 2 || C == 4) ? C - 1 : C;
    size_t i, n = (size_t)img->width * (size_t)img->height;
    int c;
    for (i = 0; i < n; i++)
        for (c = 0; c < colour; c++) {
            float *v = &img->data[i * (size_t)C + (size_t)c];
            if (bits == 8)
                *v = uvt_srgb8_to_linear(uvt_quantize8(*v, UVT_IO_RAW));
            else
                *v = uvt_srgb_to_linear(*v);
        }
}
#endif

uvt_status uvt_image_load(const char *path, unsigned flags, uvt_image *img, uvt_diag *diag)
{
    char ext[16];
    const ext_info *info;
    ext_kind kind;
    uvt_status s;
    if (img) {
        img->width = img->height = img->channels = 0;
        img->data = NULL;
    }
    if (!path || !path[0]) return uvt__fail(diag, UVT_ERR_ARG, "", 0, 0, "no file name");
    if (!img) return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "no image to load into");
    kind = classify(path, ext, sizeof ext, &info);
    if (kind >= EXT_PPM && kind <= EXT_PFM) {
        unsigned char *bytes;
        size_t size;
        if ((s = read_whole_file(path, &bytes, &size, diag))) return s;
        s = uvt_image_decode_pnm(bytes, size, path, flags, img, diag);
        free(bytes);
        return s;
    }
#if !UVT__HAVE_OIIO
    if (kind == EXT_OIIO8 || kind == EXT_OIIOFLOAT) {
        /* The file itself first, as with OpenImageIO: a missing file, a
         * directory or a FIFO says so; a real one needs OpenImageIO. */
        int fd;
        unsigned long long size;
        if ((s = uvt__open_regular(path, &fd, &size, diag))) return s;
        close(fd);
    }
#else
    if (kind == EXT_OIIO8 || kind == EXT_OIIOFLOAT) {
        char msg[512];
        int fd, int_bits = 0;
        unsigned long long size;
        const uvt__oiio_module *m;
        /* Our own checks first, so a missing file, a directory, a FIFO or
         * a device reads the same whatever the format, and OpenImageIO
         * never sees a stream it could spin or block on. */
        if ((s = uvt__open_regular(path, &fd, &size, diag))) return s;
        close(fd);
        /* OIIO 2.4.7 reads uninitialised bytes when sniffing an empty
         * file (valgrind shows it); say what it is before that. */
        if (size == 0) return uvt__fail(diag, UVT_ERR_FORMAT, path, 0, 0, "empty file (0 bytes)");
        if (!(m = need_oiio(path, kind, ext, info, diag))) return UVT_ERR_UNSUPPORTED;
        msg[0] = '\0';
        if ((s = m->read(path, img, &int_bits, msg, sizeof msg)))
            return uvt__fail(diag, s, path, 0, 0, "%s", msg);
        if (!int_bits && (s = check_finite(path, img, diag))) {
            uvt_image_free(img);
            return s;
        }
        if (int_bits && !(flags & UVT_IO_RAW)) srgb_decode_colour(img, int_bits);
        return UVT_OK;
    }
#endif
    return extension_error(path, kind, ext, info, diag);
}

/* ---- saving ---------------------------------------------------------- */

static uvt_status check_image(const char *path, const uvt_image *img, uvt_diag *diag)
{
    size_t n;
    if (!img) return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "no image to save");
    if (!img->data) return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "invalid image: no data");
    if (img->width < 1 || img->height < 1 || img->width > UVT_IMAGE_MAX_DIM ||
        img->height > UVT_IMAGE_MAX_DIM)
        return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "invalid image: size %d x %d",
                         img->width, img->height);
    if (img->channels < 1 || img->channels > 4)
        return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "invalid image: %d channels (1-4)",
                         img->channels);
    if (!uvt__mul_size((size_t)img->width * (size_t)img->height, (size_t)img->channels, &n) ||
        n > (size_t)UVT_IMAGE_MAX_TEXELS)
        return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0,
                         "invalid image: %d x %d x %d values exceed the limit %ld", img->width,
                         img->height, img->channels, (long)UVT_IMAGE_MAX_TEXELS);
    return UVT_OK;
}

/* splitmix64 (Steele, Lea, Flood 2014): spreads a seed into the random
 * part of a temporary name. */
static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* Creates "<dir>/.<base>.tmp-XXXXXX.<ext>" with O_EXCL (mode 0666 minus
 * the umask); the name keeps the extension last so that OpenImageIO picks
 * the format from it. mkstemps would do this but is not POSIX. */
static uvt_status create_temp(const char *user, const char *path, const char *ext,
                              char **tmp_out, int *fd_out, uvt_diag *diag)
{
    static const char digits[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    const char *slash = strrchr(path, '/');
    size_t dir_len = slash ? (size_t)(slash - path) + 1 : 0; /* with the '/' */
    const char *base = path + dir_len;
    size_t len = strlen(path) + strlen(ext) + 16;
    char *tmp = (char *)malloc(len);
    struct timespec now;
    uint64_t seed;
    int attempt, e = 0;
    *tmp_out = NULL;
    *fd_out = -1;
    if (!tmp) return uvt__fail(diag, UVT_ERR_NOMEM, user, 0, 0, "out of memory");
    /* No shared state, so threads need no lock: time in ns, the process,
     * and this call's stack address (distinct per thread). O_EXCL makes a
     * collision harmless: it only costs another try. */
    if (clock_gettime(CLOCK_REALTIME, &now) != 0) now.tv_sec = now.tv_nsec = 0;
    seed = (uint64_t)now.tv_sec * 1000000000u + (uint64_t)now.tv_nsec;
    seed ^= (uint64_t)getpid() << 40 ^ (uint64_t)(uintptr_t)&now;
    for (attempt = 0; attempt < 100; attempt++) {
        char rnd[7];
        uint64_t r = splitmix64(&seed);
        int i, fd;
        for (i = 0; i < 6; i++, r /= 36) rnd[i] = digits[r % 36];
        rnd[6] = '\0';
        /* At most 200 bytes of the name, so that the temporary name stays
         * within NAME_MAX (255) for any destination name that does. */
        snprintf(tmp, len, "%.*s.%.200s.tmp-%s.%s", (int)dir_len, path, base, rnd, ext);
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
        if (fd >= 0) {
            *tmp_out = tmp;
            *fd_out = fd;
            return UVT_OK;
        }
        e = errno;
        if (e != EEXIST && e != EINTR) break;
    }
    free(tmp);
    if (dir_len)
        return uvt__fail(diag, UVT_ERR_IO, user, 0, 0, "cannot create a file in '%.*s': %s",
                         (int)(dir_len > 1 ? dir_len - 1 : dir_len), path, UVT__ERRNO_TEXT(e));
    return uvt__fail(diag, UVT_ERR_IO, user, 0, 0,
                     "cannot create a file in the current folder: %s", UVT__ERRNO_TEXT(e));
}

/* The image as 8-bit codes for OpenImageIO: colour sRGB-encoded unless
 * raw, alpha (last of 2 or 4 channels) linear. */
#if UVT__HAVE_OIIO
static unsigned char *to_8bit(const uvt_image *img, unsigned flags)
{
    const int C = img->channels;
    const int colour = (C == 2 || C == 4) ? C - 1 : C;
    size_t i, n = (size_t)img->width * (size_t)img->height * (size_t)C;
    unsigned char *out = (unsigned char *)malloc(n ? n : 1);
    if (!out) return NULL;
    for (i = 0; i < n; i++) {
        int c = (int)(i % (size_t)C);
        out[i] = uvt_quantize8(img->data[i], (c >= colour || (flags & UVT_IO_RAW)) ? UVT_IO_RAW : 0u);
    }
    return out;
}
#endif

/* Writes the image into the open temporary file fd/tmp; closes fd. */
static uvt_status write_temp(const char *path, const char *tmp, int fd, ext_kind kind,
                             const uvt__oiio_module *oiio, const uvt_image *img, unsigned flags,
                             uvt_diag *diag)
{
    int e;
    if (kind >= EXT_PPM && kind <= EXT_PFM) {
        uvt__pnm_kind pk = kind == EXT_PPM   ? UVT__PNM_P6
                           : kind == EXT_PGM ? UVT__PNM_P5
                           : kind == EXT_PFM ? UVT__PNM_PFM
                                             : (img->channels >= 3 ? UVT__PNM_P6 : UVT__PNM_P5);
        FILE *f = fdopen(fd, "wb");
        uvt_status s;
        if (!f) {
            e = errno;
            close(fd);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot write: %s", UVT__ERRNO_TEXT(e));
        }
        s = uvt__pnm_write(f, path, pk, img, flags, diag);
        if (!s && fflush(f) != 0) {
            e = errno;
            s = uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "write failed: %s", UVT__ERRNO_TEXT(e));
        }
        if (!s && fsync(fileno(f)) != 0) {
            e = errno;
            s = uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot flush to disk: %s", UVT__ERRNO_TEXT(e));
        }
        if (fclose(f) != 0 && !s) {
            e = errno;
            s = uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "write failed: %s", UVT__ERRNO_TEXT(e));
        }
        return s;
    }
#if UVT__HAVE_OIIO
    {
        char msg[512];
        uvt_status s;
        unsigned char *bytes = NULL;
        const void *pixels = img->data;
        close(fd); /* the name stays reserved; OpenImageIO rewrites it */
        if (kind == EXT_OIIO8) {
            bytes = to_8bit(img, flags);
            if (!bytes) return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
            pixels = bytes;
        }
        msg[0] = '\0';
        s = oiio->write(tmp, img->width, img->height, img->channels, pixels,
                        kind == EXT_OIIO8, msg, sizeof msg);
        free(bytes);
        if (s) return uvt__fail(diag, s, path, 0, 0, "%s", msg);
        fd = open(tmp, O_RDONLY);
        if (fd < 0 || fsync(fd) != 0) {
            e = errno;
            if (fd >= 0) close(fd);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot flush to disk: %s",
                             UVT__ERRNO_TEXT(e));
        }
        close(fd);
        return UVT_OK;
    }
#else
    (void)tmp;
    (void)oiio;
    close(fd);
    return uvt__fail(diag, UVT_ERR_UNSUPPORTED, path, 0, 0, "no codec");
#endif
}

/* Best effort: make the rename itself durable by syncing the folder. */
static void sync_folder(const char *path)
{
    const char *slash = strrchr(path, '/');
    char dir[4096];
    int fd;
    if (!slash) {
        snprintf(dir, sizeof dir, ".");
    } else {
        size_t n = (size_t)(slash - path);
        if (n >= sizeof dir) return;
        memcpy(dir, path, n);
        dir[n ? n : 1] = '\0';
        if (n == 0) dir[0] = '/';
    }
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

/* What uvt_image_save and uvt_image_save_check decide before writing. */
typedef struct output_plan {
    char ext[16];
    const ext_info *info;
    ext_kind kind;
    const uvt__oiio_module *oiio; /* for the OpenImageIO formats */
    char *target;                 /* the file to replace: path, or where its link leads
                                     (malloc'ed) */
    bool exists;
    mode_t mode;                  /* the existing file's permission bits */
} output_plan;

static void plan_free(output_plan *p)
{
    free(p->target);
    p->target = NULL;
}

/* The checks that need no pixels: the destination (see OUTPUT FILES in
 * imageio.h), the format, and the format's size limit. */
static uvt_status plan_output(const char *path, int width, int height, output_plan *p,
                              uvt_diag *diag)
{
    struct stat st;
    size_t len;
    int e;
    memset(p, 0, sizeof *p);
    p->kind = EXT_NONE;
    if (!path || !path[0]) return uvt__fail(diag, UVT_ERR_ARG, "", 0, 0, "no file name");
    len = strlen(path);
    if (path[len - 1] == '/')
        return uvt__fail(diag, UVT_ERR_ARG, path, 0, 0, "the path names a folder, not a file");
    if (lstat(path, &st) == 0) {
        if (S_ISLNK(st.st_mode)) {
            /* A link is followed: its target is replaced, the link kept. */
            p->target = realpath(path, NULL);
            if (!p->target) {
                e = errno;
                return uvt__fail(diag, UVT_ERR_IO, path, 0, 0,
                                 "cannot follow the symbolic link: %s", UVT__ERRNO_TEXT(e));
            }
            if (stat(p->target, &st) != 0) {
                e = errno;
                plan_free(p);
                return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot follow the symbolic link: %s",
                                 UVT__ERRNO_TEXT(e));
            }
        }
        if (S_ISDIR(st.st_mode)) {
            plan_free(p);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot replace: %s (a directory)",
                             UVT__ERRNO_TEXT(EISDIR));
        }
        if (!S_ISREG(st.st_mode)) {
            plan_free(p);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0,
                             "cannot replace: not a regular file (%s); images are written only "
                             "to regular files",
                             S_ISFIFO(st.st_mode)   ? "a FIFO"
                             : S_ISSOCK(st.st_mode) ? "a socket"
                             : S_ISCHR(st.st_mode)  ? "a character device"
                             : S_ISBLK(st.st_mode)  ? "a block device"
                                                    : "not a file");
        }
        if (access(p->target ? p->target : path, W_OK) != 0 && (errno == EACCES || errno == EROFS)) {
            e = errno;
            plan_free(p);
            return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot replace: %s (the file is %s)",
                             UVT__ERRNO_TEXT(e), e == EACCES ? "read-only" : "on a read-only file system");
        }
        p->exists = true;
        p->mode = st.st_mode & 07777;
    } else if (errno != ENOENT) {
        e = errno;
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot write: %s", UVT__ERRNO_TEXT(e));
    }
    if (!p->target) {
        if (!(p->target = (char *)malloc(len + 1)))
            return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
        memcpy(p->target, path, len + 1);
    }
    p->kind = classify(path, p->ext, sizeof p->ext, &p->info);
    if (p->kind < EXT_PPM || (!UVT__HAVE_OIIO && p->kind > EXT_PFM)) {
        plan_free(p);
        return extension_error(path, p->kind, p->ext, p->info, diag);
    }
#if UVT__HAVE_OIIO
    if (p->kind >= EXT_OIIO8 && !(p->oiio = need_oiio(path, p->kind, p->ext, p->info, diag))) {
        plan_free(p);
        return UVT_ERR_UNSUPPORTED;
    }
#endif
    if (p->info && p->info->max_side > 0 && (width > p->info->max_side || height > p->info->max_side)) {
        plan_free(p);
        return uvt__fail(diag, UVT_ERR_LIMIT, path, 0, 0,
                         "%s images are at most %d pixels wide and high, not %d x %d",
                         p->info->name, p->info->max_side, width, height);
    }
    return UVT_OK;
}

uvt_status uvt_image_save_check(const char *path, int width, int height, int channels,
                                uvt_diag *diag)
{
    output_plan p;
    uvt_status s;
    char *tmp;
    int fd;
    if (width < 1 || height < 1 || width > UVT_IMAGE_MAX_DIM || height > UVT_IMAGE_MAX_DIM ||
        channels < 1 || channels > 4)
        return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0,
                         "invalid image: %d x %d x %d", width, height, channels);
    if ((s = plan_output(path, width, height, &p, diag))) return s;
    /* The folder must take a new file: the same temporary name as a save
     * would use, created and removed at once. */
    s = create_temp(path, p.target, p.ext, &tmp, &fd, diag);
    if (!s) {
        close(fd);
        (void)unlink(tmp);
        free(tmp);
    }
    plan_free(&p);
    return s;
}

uvt_status uvt_image_save(const char *path, const uvt_image *img, unsigned flags, uvt_diag *diag)
{
    output_plan p;
    uvt_status s;
    char *tmp;
    int fd, e;

    if (!path || !path[0]) return uvt__fail(diag, UVT_ERR_ARG, "", 0, 0, "no file name");
    if ((s = check_image(path, img, diag))) return s;
    if ((s = plan_output(path, img->width, img->height, &p, diag))) return s;
    if ((s = create_temp(path, p.target, p.ext, &tmp, &fd, diag))) {
        plan_free(&p);
        return s;
    }
    s = write_temp(path, tmp, fd, p.kind, p.oiio, img, flags, diag);
    /* The old file's permission bits, set once the data is written (a
     * read-only mode set earlier would lock OpenImageIO out of the file). */
    if (!s && p.exists) (void)chmod(tmp, p.mode);
    if (!s && rename(tmp, p.target) != 0) {
        e = errno;
        s = uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot replace: %s", UVT__ERRNO_TEXT(e));
    }
    if (s) {
        (void)unlink(tmp);
    } else {
        sync_folder(p.target);
    }
    free(tmp);
    plan_free(&p);
    return s;
}
