/* pnm.c - the built-in image codecs: binary PGM (P5) and PPM (P6) after the
 * Netpbm specification (netpbm.sourceforge.net/doc/ppm.html, pgm.html), and
 * PFM, the float variant of Debevec's HDR Shop (www.pauldebevec.com/
 * Research/HDR/PFM/). These are the formats uvtrace always has, with or
 * without OpenImageIO, so every input is checked before it is trusted.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "imageio_internal.h"
#include "internal.h"

/* The PFM decoder reinterprets 4 bytes as an IEEE 754 binary32. */
typedef char uvt__float_is_4_bytes[sizeof(float) == 4 ? 1 : -1];

typedef struct pnm_reader {
    const unsigned char *data;
    size_t size, pos;
    const char *name;
    uvt_diag *diag;
} pnm_reader;

typedef struct pnm_header {
    char magic;          /* '5', '6', 'F' (PF, RGB float) or 'f' (Pf, gray float) */
    unsigned long width, height;
    unsigned long maxval; /* P5/P6 only */
    int channels;
    bool little_endian;  /* PFM only: a negative scale */
} pnm_header;

/* Line and column (both from 1) of byte offset pos: headers are short, so a
 * scan from the start costs nothing and keeps the reader simple. */
static void pnm_locate(const pnm_reader *r, size_t pos, int *line, int *column)
{
    size_t i;
    long l = 1, c = 1;
    for (i = 0; i < pos && i < r->size; i++) {
        if (r->data[i] == '\n') {
            l++;
            c = 1;
        } else if (c < 0x7fffffffL) {
            c++;
        }
        if (l >= 0x7fffffffL) break;
    }
    *line = (int)l;
    *column = (int)c;
}

/* A header error at byte pos: "name:line:column: message". */
static uvt_status pnm_fail_at(const pnm_reader *r, size_t pos, uvt_status status,
                              const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static uvt_status pnm_fail_at(const pnm_reader *r, size_t pos, uvt_status status,
                              const char *fmt, ...)
{
    char msg[256];
    int line, column;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    pnm_locate(r, pos, &line, &column);
    return uvt__fail(r->diag, status, r->name, line, column, "%s", msg);
}

/* The byte at pos as a reader would name it: 'x', byte 0x07, or the end of
 * the file. */
static const char *pnm_describe(const pnm_reader *r, size_t pos, char buf[32])
{
    unsigned c;
    if (pos >= r->size) return "the end of the file";
    c = r->data[pos];
    if (c > 32 && c < 127 && c != '\'')
        snprintf(buf, 32, "'%c'", (char)c);
    else
        snprintf(buf, 32, "byte 0x%02x", c);
    return buf;
}

/* Netpbm's whitespace: blank, tab, CR, LF, vertical tab, form feed. */
static bool pnm_is_space(unsigned c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

static bool pnm_is_digit(unsigned c) { return c >= '0' && c <= '9'; }

/* Skips whitespace and '#' comments (to the end of the line). */
static void pnm_skip_blank(pnm_reader *r)
{
    while (r->pos < r->size) {
        unsigned c = r->data[r->pos];
        if (pnm_is_space(c)) {
            r->pos++;
        } else if (c == '#') {
            while (r->pos < r->size && r->data[r->pos] != '\n' && r->data[r->pos] != '\r')
                r->pos++;
        } else {
            break;
        }
    }
}

/* After a token: the next byte must be whitespace or a comment; `last`
 * (the maxval, the PFM scale) must be followed by exactly one whitespace
 * byte, which is consumed: the raster starts right after it. */
static uvt_status pnm_end_token(pnm_reader *r, const char *what, bool last)
{
    char b[32];
    if (r->pos >= r->size) {
        if (last)
            return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT,
                               "truncated file: no pixel data after the %s", what);
        return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT,
                           "truncated header: the file ends after the %s", what);
    }
    if (pnm_is_space(r->data[r->pos])) {
        if (last) r->pos++;
        return UVT_OK;
    }
    if (!last && r->data[r->pos] == '#') return UVT_OK;
    return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT, "expected whitespace after the %s, found %s",
                       what, pnm_describe(r, r->pos, b));
}

/* Reads an unsigned decimal token of digits only. The value is accumulated
 * only while it stays <= limit (<= 65536, so value * 10 + 9 cannot
 * overflow), so a 30-digit number is reported, not wrapped around. A value
 * above the limit, or below `min`, fails with `range_status`. */
static uvt_status pnm_read_uint(pnm_reader *r, const char *what, unsigned long min,
                                unsigned long limit, uvt_status range_status, bool last,
                                unsigned long *out)
{
    char b[32];
    size_t start;
    unsigned long v = 0;
    bool over = false;
    pnm_skip_blank(r);
    start = r->pos;
    if (r->pos >= r->size)
        return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT,
                           "truncated header: expected the %s, found the end of the file", what);
    if (r->data[r->pos] == '-')
        return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT, "the %s must not be negative", what);
    if (!pnm_is_digit(r->data[r->pos]))
        return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT, "expected the %s (digits), found %s", what,
                           pnm_describe(r, r->pos, b));
    while (r->pos < r->size && pnm_is_digit(r->data[r->pos])) {
        if (!over) {
            v = v * 10 + (unsigned long)(r->data[r->pos] - '0');
            if (v > limit) over = true;
        }
        r->pos++;
    }
    if (over) {
        /* Quote the token as written, shortened if it is very long. */
        size_t n = r->pos - start;
        int shown = n > 40 ? 40 : (int)n;
        if (range_status == UVT_ERR_LIMIT)
            return pnm_fail_at(r, start, range_status, "%s %.*s%s exceeds the limit %lu", what,
                               shown, (const char *)(r->data + start), n > 40 ? "..." : "",
                               limit);
        return pnm_fail_at(r, start, range_status, "%s %.*s%s is outside %lu..%lu", what, shown,
                           (const char *)(r->data + start), n > 40 ? "..." : "", min, limit);
    }
    if (v < min)
        return pnm_fail_at(r, start, UVT_ERR_FORMAT, "%s %lu is outside %lu..%lu", what, v, min,
                           limit);
    *out = v;
    return pnm_end_token(r, what, last);
}

/* The PFM scale: [+-]digits[.digits][(e|E)[+-]digits], parsed by hand so
 * the C locale's decimal point cannot matter. Only its sign is used (the
 * byte order); its magnitude is ignored, as most readers do. Zero is
 * rejected: it names no byte order. */
static uvt_status pnm_read_scale(pnm_reader *r, bool *little_endian)
{
    char b[32];
    size_t start, p;
    bool negative = false, nonzero = false, digits = false;
    pnm_skip_blank(r);
    start = p = r->pos;
    if (p >= r->size)
        return pnm_fail_at(r, p, UVT_ERR_FORMAT,
                           "truncated header: expected the scale, found the end of the file");
    if (r->data[p] == '+' || r->data[p] == '-') negative = r->data[p++] == '-';
    while (p < r->size && pnm_is_digit(r->data[p])) {
        digits = true;
        nonzero = nonzero || r->data[p] != '0';
        p++;
    }
    if (p < r->size && r->data[p] == '.') {
        p++;
        while (p < r->size && pnm_is_digit(r->data[p])) {
            digits = true;
            nonzero = nonzero || r->data[p] != '0';
            p++;
        }
    }
    if (!digits)
        return pnm_fail_at(r, start, UVT_ERR_FORMAT,
                           "expected the scale (a number such as -1.0), found %s",
                           pnm_describe(r, start, b));
    if (p < r->size && (r->data[p] == 'e' || r->data[p] == 'E')) {
        size_t e = ++p;
        if (p < r->size && (r->data[p] == '+' || r->data[p] == '-')) p++;
        if (p >= r->size || !pnm_is_digit(r->data[p]))
            return pnm_fail_at(r, e, UVT_ERR_FORMAT, "expected the scale's exponent, found %s",
                               pnm_describe(r, p, b));
        while (p < r->size && pnm_is_digit(r->data[p])) p++;
    }
    r->pos = p;
    if (!nonzero)
        return pnm_fail_at(r, start, UVT_ERR_FORMAT,
                           "the scale is 0: its sign must give the byte order "
                           "(-1.0 little-endian, 1.0 big-endian)");
    *little_endian = negative;
    return pnm_end_token(r, "scale", true);
}

static uvt_status pnm_read_header(pnm_reader *r, pnm_header *h)
{
    char b[32];
    uvt_status st;
    const unsigned char *d = r->data;
    unsigned long dim = UVT_IMAGE_MAX_DIM;
    if (r->size == 0) return uvt__fail(r->diag, UVT_ERR_FORMAT, r->name, 0, 0, "empty file (0 bytes)");
    if (r->size < 2 || d[0] != 'P' || !(d[1] == '5' || d[1] == '6' || d[1] == 'F' || d[1] == 'f')) {
        if (r->size >= 2 && d[0] == 'P' && (d[1] >= '1' && d[1] <= '4'))
            return pnm_fail_at(r, 0, UVT_ERR_UNSUPPORTED,
                               "P%c (%s Netpbm) is not supported: only binary P5 (PGM), "
                               "P6 (PPM) and PFM (PF, Pf)",
                               (char)d[1], d[1] == '4' ? "bitmap" : "plain-text");
        if (r->size >= 2 && d[0] == 'P' && d[1] == '7')
            return pnm_fail_at(r, 0, UVT_ERR_UNSUPPORTED,
                               "P7 (PAM) is not supported: only binary P5 (PGM), P6 (PPM) "
                               "and PFM (PF, Pf)");
        if (r->size < 2 && d[0] == 'P')
            return pnm_fail_at(r, 1, UVT_ERR_FORMAT,
                               "truncated header: the file ends inside the magic number");
        return pnm_fail_at(r, d[0] == 'P' ? 1 : 0, UVT_ERR_FORMAT,
                           "not a PPM, PGM or PFM file: expected 'P6', 'P5', 'PF' or 'Pf', "
                           "found %s",
                           pnm_describe(r, d[0] == 'P' ? 1 : 0, b));
    }
    h->magic = (char)d[1];
    h->channels = (h->magic == '6' || h->magic == 'F') ? 3 : 1;
    h->maxval = 0;
    h->little_endian = false;
    r->pos = 2;
    if (r->pos < r->size && !pnm_is_space(d[r->pos]) && d[r->pos] != '#')
        return pnm_fail_at(r, r->pos, UVT_ERR_FORMAT,
                           "expected whitespace after the magic number, found %s",
                           pnm_describe(r, r->pos, b));
    if ((st = pnm_read_uint(r, "width", 1, dim, UVT_ERR_LIMIT, false, &h->width))) return st;
    if ((st = pnm_read_uint(r, "height", 1, dim, UVT_ERR_LIMIT, false, &h->height))) return st;
    if (h->magic == '5' || h->magic == '6') {
        if ((st = pnm_read_uint(r, "maxval", 1, 65535, UVT_ERR_FORMAT, true, &h->maxval)))
            return st;
    } else {
        if ((st = pnm_read_scale(r, &h->little_endian))) return st;
    }
    return UVT_OK;
}

uvt_status uvt_image_decode_pnm(const void *data, size_t size, const char *name, unsigned flags,
                                uvt_image *img, uvt_diag *diag)
{
    pnm_reader r;
    pnm_header h;
    uvt_status st;
    size_t n, values, bytes_per, bytes, avail;
    const unsigned char *p;
    int x, y, c;

    if (!img) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no image to decode into");
    img->width = img->height = img->channels = 0;
    img->data = NULL;
    if (!name) name = "(memory)";
    if (!data && size > 0)
        return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no data (NULL with %lu bytes)",
                         (unsigned long)size);
    r.data = (const unsigned char *)data;
    r.size = data ? size : 0;
    r.pos = 0;
    r.name = name;
    r.diag = diag;
    if ((st = pnm_read_header(&r, &h))) return st;

    /* Size limits before any allocation; w, h <= 65536 and channels <= 3,
     * so the product fits in 64 bits for the message. */
    if (!uvt__mul_size((size_t)h.width, (size_t)h.height, &n) ||
        !uvt__mul_size(n, (size_t)h.channels, &values) || values > (size_t)UVT_IMAGE_MAX_TEXELS)
        return uvt__fail(diag, UVT_ERR_LIMIT, name, 0, 0,
                         "%lu x %lu x %d = %llu values exceed the limit %ld", h.width, h.height,
                         h.channels,
                         (unsigned long long)h.width * h.height * (unsigned long long)h.channels,
                         (long)UVT_IMAGE_MAX_TEXELS);
    bytes_per = (h.magic == 'F' || h.magic == 'f') ? 4 : (h.maxval < 256 ? 1 : 2);
    if (!uvt__mul_size(values, bytes_per, &bytes))
        return uvt__fail(diag, UVT_ERR_LIMIT, name, 0, 0, "the image is too large for memory");
    avail = r.size - r.pos;
    if (avail < bytes)
        return uvt__fail(diag, UVT_ERR_FORMAT, name, 0, 0,
                         "truncated data: %lu x %lu x %d values need %llu bytes, the file has "
                         "%llu after the header",
                         h.width, h.height, h.channels, (unsigned long long)bytes,
                         (unsigned long long)avail);
    /* Trailing bytes: Netpbm allows several images in one stream, so after
     * a P5/P6 raster they are ignored (only the first image is read). PFM
     * has no such convention, and extra bytes there usually mean a wrong
     * width or height, so they are an error. */
    if (bytes_per == 4 && avail > bytes)
        return uvt__fail(diag, UVT_ERR_FORMAT, name, 0, 0,
                         "%llu bytes of trailing data after the pixels (wrong width or height?)",
                         (unsigned long long)(avail - bytes));

    if ((st = uvt_image_new(img, (int)h.width, (int)h.height, h.channels)))
        return uvt__fail(diag, st, name, 0, 0, "cannot allocate a %lu x %lu image", h.width,
                         h.height);
    p = r.data + r.pos;

    if (bytes_per == 4) {
        /* PFM rows run bottom to top: file row k is image row H - 1 - k. */
        const int W = img->width, H = img->height, C = img->channels;
        for (y = 0; y < H; y++) {
            float *row = img->data + (size_t)(H - 1 - y) * (size_t)W * (size_t)C;
            for (x = 0; x < W * C; x++, p += 4) {
                uint32_t u;
                float f;
                if (h.little_endian)
                    u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                        (uint32_t)p[3] << 24;
                else
                    u = (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 |
                        (uint32_t)p[0] << 24;
                memcpy(&f, &u, sizeof f);
                if (!isfinite(f)) {
                    uvt_image_free(img);
                    return uvt__fail(diag, UVT_ERR_FORMAT, name, 0, 0,
                                     "texel (%d, %d) channel %d is %s (texels count from the "
                                     "top-left; PFM stores rows bottom to top, this is file "
                                     "row %d)",
                                     x / C, H - 1 - y, x % C, isnan(f) ? "NaN" : "infinite", y);
                }
                row[x] = f;
            }
        }
        return UVT_OK;
    }

    {
        /* 8- and 16-bit codes k in 0..maxval: k / maxval, then the sRGB
         * curve unless raw. One table entry per code. */
        const int W = img->width, H = img->height, C = img->channels;
        const unsigned maxval = (unsigned)h.maxval;
        float *table = (float *)malloc(((size_t)maxval + 1) * sizeof *table);
        unsigned k;
        float *out = img->data;
        if (!table) {
            uvt_image_free(img);
            return uvt__fail(diag, UVT_ERR_NOMEM, name, 0, 0, "out of memory");
        }
        for (k = 0; k <= maxval; k++) {
            float v = (float)((double)k / (double)maxval);
            if (flags & UVT_IO_RAW)
                table[k] = v;
            else if (maxval == 255)
                table[k] = uvt_srgb8_to_linear((unsigned char)k); /* as every 8-bit reader */
            else
                table[k] = uvt_srgb_to_linear(v);
        }
        for (y = 0; y < H; y++) {
            for (x = 0; x < W; x++) {
                for (c = 0; c < C; c++) {
                    unsigned code;
                    if (bytes_per == 1) {
                        code = *p++;
                    } else {
                        code = (unsigned)p[0] << 8 | p[1]; /* big-endian */
                        p += 2;
                    }
                    if (code > maxval) {
                        free(table);
                        uvt_image_free(img);
                        return uvt__fail(diag, UVT_ERR_FORMAT, name, 0, 0,
                                         "texel (%d, %d) channel %d: value %u exceeds the "
                                         "maxval %u",
                                         x, y, c, code, maxval);
                    }
                    *out++ = table[code];
                }
            }
        }
        free(table);
    }
    return UVT_OK;
}

/* A float that every reader accepts: NaN -> 0, +-inf -> +-FLT_MAX. */
static float pnm_finite(float v)
{
    if (v != v) return 0.0f;
    if (v > FLT_MAX) return FLT_MAX;
    if (v < -FLT_MAX) return -FLT_MAX;
    return v;
}

uvt_status uvt__pnm_write(FILE *f, const char *name, uvt__pnm_kind kind, const uvt_image *img,
                          unsigned flags, uvt_diag *diag)
{
    const int W = img->width, H = img->height, C = img->channels;
    const bool raw = (flags & UVT_IO_RAW) != 0;
    const int out_ch = kind == UVT__PNM_P6 ? 3 : kind == UVT__PNM_P5 ? 1 : (C >= 3 ? 3 : 1);
    const size_t row_bytes = (size_t)W * (size_t)out_ch * (kind == UVT__PNM_PFM ? 4u : 1u);
    unsigned char *row = (unsigned char *)malloc(row_bytes);
    int x, y, c;
    if (!row) return uvt__fail(diag, UVT_ERR_NOMEM, name, 0, 0, "out of memory");

    if (kind == UVT__PNM_PFM)
        /* Little-endian (negative scale) whatever the host, so the output
         * is byte-for-byte the same everywhere. */
        fprintf(f, "%s\n%d %d\n-1.0\n", out_ch == 3 ? "PF" : "Pf", W, H);
    else
        fprintf(f, "%s\n%d %d\n255\n", kind == UVT__PNM_P6 ? "P6" : "P5", W, H);

    for (y = 0; y < H; y++) {
        /* PFM is written bottom row first. */
        const float *src = uvt_image_texel(img, 0, kind == UVT__PNM_PFM ? H - 1 - y : y);
        unsigned char *dst = row;
        for (x = 0; x < W; x++, src += C) {
            float v[3];
            if (C >= 3) {
                v[0] = src[0];
                v[1] = src[1];
                v[2] = src[2];
            } else {
                v[0] = v[1] = v[2] = src[0];
            }
            if (out_ch == 1 && C >= 3)
                /* Gray of a colour image: the luminance of linear Rec. 709 /
                 * sRGB primaries, Y = 0.2126 R + 0.7152 G + 0.0722 B. */
                v[0] = 0.2126f * v[0] + 0.7152f * v[1] + 0.0722f * v[2];
            for (c = 0; c < out_ch; c++) {
                if (kind == UVT__PNM_PFM) {
                    float fv = pnm_finite(v[c]);
                    uint32_t u;
                    memcpy(&u, &fv, sizeof u);
                    *dst++ = (unsigned char)(u & 0xffu);
                    *dst++ = (unsigned char)(u >> 8 & 0xffu);
                    *dst++ = (unsigned char)(u >> 16 & 0xffu);
                    *dst++ = (unsigned char)(u >> 24 & 0xffu);
                } else {
                    *dst++ = uvt_quantize8(v[c], raw ? UVT_IO_RAW : 0u);
                }
            }
        }
        if (fwrite(row, 1, row_bytes, f) != row_bytes) break;
    }
    free(row);
    if (ferror(f)) {
        int e = errno;
        return uvt__fail(diag, UVT_ERR_IO, name, 0, 0, "write failed: %s",
                         e ? UVT__ERRNO_TEXT(e) : "unknown error");
    }
    return UVT_OK;
}
