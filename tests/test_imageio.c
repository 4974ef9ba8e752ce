/* test_imageio.c - image files: the built-in PPM/PGM/PFM codecs against
 * hand-built files, a catalogue of bad inputs (each with its exact status
 * and a message substring), atomic saving, and, when the library has it,
 * the OpenImageIO bridge (PNG, EXR, JPEG, TIFF, HDR).
 *
 * References are independent of the library: the sRGB curve is evaluated in
 * double from IEC 61966-2-1, expected file bytes are written out by hand,
 * and files are inspected byte by byte. Image data are float in both
 * precisions of uvt_real, so tolerances are in units of FLT_EPSILON.
 *
 * The test works in a fresh temporary folder and removes it at the end.
 */
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <uvtrace.h>

#include "check.h"
#include "testutil.h"

/* ---- independent references ----------------------------------------- */

/* IEC 61966-2-1 in double. */
static double ref_encode(double v)
{
    if (v <= 0.0031308) return 12.92 * v;
    return 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

static double ref_decode(double s)
{
    if (s <= 0.04045) return s / 12.92;
    return pow((s + 0.055) / 1.055, 2.4);
}

/* The 8-bit code the writer must produce for linear v, or -1 when v lies
 * within 1e-4 of a rounding tie, where a float implementation may go
 * either way (then either neighbour is accepted). */
static int ref_code(double v, int raw, int *alt)
{
    double s, x, fl;
    if (v != v || v < 0) v = 0;
    if (v > 1) v = 1;
    s = raw ? v : ref_encode(v);
    x = s * 255.0;
    fl = floor(x);
    *alt = -1;
    if (fabs(x - fl - 0.5) < 1e-4) *alt = (int)fl;
    return (int)floor(x + 0.5);
}

/* Float-level tolerance for values computed by the library's sRGB
 * functions in single precision. */
#define SRGB_TOL (16.0 * FLT_EPSILON)

/* ---- test images ---------------------------------------------------- */

/* A 6x5 'F', asymmetric under every flip and rotation. */
static const char *const F_rows[5] = {".####.", ".#....", ".###..", ".#....", ".#...."};

static int F_on(int x, int y) { return F_rows[y][x] == '#'; }

/* Red on blue with values that differ from texel to texel, alpha too. */
static void F_colour(int x, int y, float *rgba)
{
    if (F_on(x, y)) {
        rgba[0] = 0.55f + 0.07f * (float)x + 0.01f * (float)y;
        rgba[1] = 0.02f + 0.013f * (float)x + 0.017f * (float)y;
        rgba[2] = 0.04f + 0.005f * (float)(x + y);
    } else {
        rgba[0] = 0.01f + 0.009f * (float)x + 0.004f * (float)y;
        rgba[1] = 0.03f + 0.011f * (float)y + 0.002f * (float)x;
        rgba[2] = 0.45f + 0.06f * (float)y + 0.015f * (float)x;
    }
    rgba[3] = 0.25f + 0.03f * (float)x + 0.1f * (float)y;
}

static float F_gray(int x, int y)
{
    return F_on(x, y) ? 0.8f - 0.03f * (float)x - 0.02f * (float)y
                      : 0.1f + 0.02f * (float)x + 0.03f * (float)y;
}

/* The F with 1 (gray), 2 (gray + alpha), 3 (RGB) or 4 (RGBA) channels. */
static void make_F(uvt_image *img, int channels)
{
    int x, y, c;
    uvt_status s = uvt_image_new(img, 6, 5, channels);
    CHECK_INT(s, UVT_OK);
    if (s) exit(1);
    for (y = 0; y < 5; y++)
        for (x = 0; x < 6; x++) {
            float rgba[4], *t = uvt_image_texel(img, x, y);
            F_colour(x, y, rgba);
            if (channels <= 2) {
                t[0] = F_gray(x, y);
                if (channels == 2) t[1] = rgba[3];
            } else {
                for (c = 0; c < channels; c++) t[c] = rgba[c];
            }
        }
}

/* ---- files ---------------------------------------------------------- */

static char tmpdir[256];

static const char *tpath(const char *name)
{
    static char buf[8][512];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f) return;
    if (n) CHECK(fwrite(data, 1, n, f) == n);
    CHECK(fclose(f) == 0);
}

/* The whole file, malloc'ed (NULL when it cannot be read). */
static unsigned char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    size_t cap = 1024, n = 0, got;
    *size = 0;
    if (!f) return NULL;
    buf = (unsigned char *)malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            unsigned char *b = (unsigned char *)realloc(buf, cap * 2);
            if (!b) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap *= 2;
        }
    }
    fclose(f);
    *size = n;
    return buf;
}

/* How many entries of tmpdir (or a subfolder) look like leftover
 * temporary files: any name holding ".tmp-". */
static int count_temp_files(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    CHECK(d != NULL);
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp-")) {
            fprintf(stderr, "    leftover temporary file: %s/%s\n", dir, e->d_name);
            n++;
        }
    closedir(d);
    return n;
}

static void remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) return;
    while ((e = readdir(d)) != NULL) {
        char p[768];
        struct stat st;
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
            remove_tree(p);
        else
            unlink(p);
    }
    closedir(d);
    rmdir(dir);
}

/* ---- checking failures ---------------------------------------------- */

/* A failed decode must leave *img empty and say why. */
#define CHECK_FAILS(status_expr, img, diag, want_status, want_sub)                            \
    do {                                                                                        \
        uvt_status got_ = (status_expr);                                                        \
        CHECK_INT(got_, want_status);                                                           \
        CHECK((img).data == NULL && (img).width == 0 && (img).height == 0 &&                    \
              (img).channels == 0);                                                             \
        if (!check_report_(strstr((diag).message, (want_sub)) != NULL, __FILE__, __LINE__,      \
                           "message contains \"" want_sub "\""))                                \
            fprintf(stderr, "    got \"%s\"\n", (diag).message);                               \
        uvt_image_free(&(img));                                                                 \
    } while (0)

static uvt_status decode_str(const char *text, size_t n, unsigned flags, uvt_image *img,
                             uvt_diag *diag)
{
    memset(diag, 0, sizeof *diag);
    img->width = img->height = img->channels = 77; /* must be reset */
    img->data = NULL;
    return uvt_image_decode_pnm(text, n, "bad.ppm", flags, img, diag);
}

/* A text header (with NULs impossible) followed by `extra` zero bytes. */
static uvt_status decode_hdr(const char *hdr, size_t extra, uvt_image *img, uvt_diag *diag)
{
    size_t n = strlen(hdr);
    char *buf = (char *)calloc(n + extra + 1, 1);
    uvt_status s;
    memcpy(buf, hdr, n);
    s = decode_str(buf, n + extra, 0, img, diag);
    free(buf);
    return s;
}

/* ---- the built-in codecs -------------------------------------------- */

/* Every written code against the reference; returns the worst distance in
 * sRGB-encoded units of 1/255 between what load gives back and what went
 * in (must be <= 0.5). */
static double check_ppm_F(unsigned flags)
{
    uvt_image img, back;
    uvt_diag diag;
    const char *path = tpath(flags ? "f_raw.ppm" : "f.ppm");
    const char *hdr = "P6\n6 5\n255\n";
    size_t size, hl = strlen(hdr);
    unsigned char *bytes;
    int x, y, c, raw = (flags & UVT_IO_RAW) != 0;
    double worst = 0;

    make_F(&img, 3);
    CHECK_INT(uvt_image_save(path, &img, flags, &diag), UVT_OK);
    bytes = slurp(path, &size);
    CHECK(bytes != NULL);
    CHECK_INT(size, hl + 6 * 5 * 3);
    if (bytes && size == hl + 90) {
        CHECK(memcmp(bytes, hdr, hl) == 0);
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < 3; c++) {
                    int alt, want = ref_code(uvt_image_texel(&img, x, y)[c], raw, &alt);
                    int got = bytes[hl + (size_t)(y * 6 + x) * 3 + (size_t)c];
                    if (got != want && got != alt) CHECK_INT(got, want);
                }
    }
    free(bytes);

    CHECK_INT(uvt_image_load(path, flags, &back, &diag), UVT_OK);
    CHECK_INT(back.width, 6);
    CHECK_INT(back.height, 5);
    CHECK_INT(back.channels, 3);
    if (back.data && back.channels == 3)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < 3; c++) {
                    double g = uvt_image_texel(&back, x, y)[c];
                    double w = uvt_image_texel(&img, x, y)[c];
                    double d = raw ? fabs(g - w) : fabs(ref_encode(g) - ref_encode(w));
                    d *= 255.0;
                    if (d > worst) worst = d;
                    CHECK_NEAR(d, 0.0, 0.5 + 1e-4);
                }
    /* The F reads the right way up: the top bar is red, (4, 1) is blue. */
    if (back.data) {
        CHECK(uvt_image_texel(&back, 4, 0)[0] > uvt_image_texel(&back, 4, 0)[2]);
        CHECK(uvt_image_texel(&back, 4, 1)[0] < uvt_image_texel(&back, 4, 1)[2]);
        CHECK(uvt_image_texel(&back, 1, 4)[0] > uvt_image_texel(&back, 1, 4)[2]);
    }
    uvt_image_free(&back);
    uvt_image_free(&img);
    return worst;
}

/* Loading with and without RAW reads the same code as k/255 or as
 * decode(k/255). */
static void test_raw_vs_srgb(void)
{
    static const unsigned char file[] = {'P', '6', '\n', '2', ' ', '1', '\n', '2', '5', '5', '\n',
                                         0, 10, 11, 128, 188, 255};
    uvt_image a, b;
    uvt_diag diag;
    int i;
    CHECK_INT(uvt_image_decode_pnm(file, sizeof file, "rv.ppm", UVT_IO_RAW, &a, &diag), UVT_OK);
    CHECK_INT(uvt_image_decode_pnm(file, sizeof file, "rv.ppm", 0, &b, &diag), UVT_OK);
    if (a.data && b.data)
        for (i = 0; i < 6; i++) {
            double k = file[11 + i];
            CHECK_NEAR(a.data[i], k / 255.0, FLT_EPSILON * k / 255.0);
            CHECK_NEAR(b.data[i], ref_decode(k / 255.0), SRGB_TOL);
        }
    /* The worked number of imageio.h: 188 -> 0.5029 linear. */
    if (b.data) CHECK_NEAR(b.data[4], 0.5029, 5e-5);
    uvt_image_free(&a);
    uvt_image_free(&b);
}

/* 8-bit -> linear -> 8-bit gives every code back, sRGB and raw. */
static void test_all_codes(void)
{
    unsigned char file[16 + 256];
    const char *hdr = "P5\n256 1\n255\n";
    unsigned flags[2] = {0, UVT_IO_RAW};
    int i, f;
    size_t hl = strlen(hdr);
    memcpy(file, hdr, hl);
    for (i = 0; i < 256; i++) file[hl + (size_t)i] = (unsigned char)i;
    for (f = 0; f < 2; f++) {
        uvt_image img;
        uvt_diag diag;
        size_t size;
        unsigned char *bytes;
        int bad = 0;
        CHECK_INT(uvt_image_decode_pnm(file, hl + 256, "codes.pgm", flags[f], &img, &diag),
                  UVT_OK);
        CHECK_INT(img.channels, 1);
        CHECK_INT(uvt_image_save(tpath("codes.pgm"), &img, flags[f], &diag), UVT_OK);
        bytes = slurp(tpath("codes.pgm"), &size);
        CHECK_INT(size, hl + 256);
        if (bytes && size == hl + 256) {
            CHECK(memcmp(bytes, hdr, hl) == 0);
            for (i = 0; i < 256; i++)
                if (bytes[hl + (size_t)i] != i) {
                    if (!bad) CHECK_INT(bytes[hl + (size_t)i], i);
                    bad++;
                }
            CHECK_INT(bad, 0);
        }
        free(bytes);
        uvt_image_free(&img);
    }
}

/* 16-bit and odd maxvals, written by hand. */
static void test_16bit(void)
{
    static const unsigned char p6[] = {'P', '6', ' ', '2', ' ', '1', ' ', '6', '5', '5', '3', '5',
                                       '\n', 0x00, 0x00, 0xFF, 0xFF, 0x12, 0x34,
                                       0x80, 0x00, 0x00, 0xFF, 0xFF, 0x00};
    static const unsigned codes[6] = {0x0000, 0xFFFF, 0x1234, 0x8000, 0x00FF, 0xFF00};
    static const unsigned char p5[] = {'P', '5', '\n', '3', ' ', '1', '\n', '1', '0', '0', '0',
                                       '\n', 0x00, 0x00, 0x01, 0xF4, 0x03, 0xE8};
    static const unsigned char p5_15[] = {'P', '5', '\n', '3', ' ', '1', '\n', '1', '5', '\n',
                                          0, 5, 15};
    uvt_image img;
    uvt_diag diag;
    int i;
    CHECK_INT(uvt_image_decode_pnm(p6, sizeof p6, "16.ppm", UVT_IO_RAW, &img, &diag), UVT_OK);
    CHECK_INT(img.width, 2);
    CHECK_INT(img.channels, 3);
    if (img.data)
        for (i = 0; i < 6; i++)
            CHECK_NEAR(img.data[i], codes[i] / 65535.0, FLT_EPSILON * codes[i] / 65535.0);
    uvt_image_free(&img);
    CHECK_INT(uvt_image_decode_pnm(p6, sizeof p6, "16.ppm", 0, &img, &diag), UVT_OK);
    if (img.data)
        for (i = 0; i < 6; i++) CHECK_NEAR(img.data[i], ref_decode(codes[i] / 65535.0), SRGB_TOL);
    uvt_image_free(&img);

    /* maxval 1000 (> 255: two bytes), codes 0, 500, 1000. */
    CHECK_INT(uvt_image_decode_pnm(p5, sizeof p5, "1000.pgm", UVT_IO_RAW, &img, &diag), UVT_OK);
    CHECK_INT(img.channels, 1);
    if (img.data) {
        CHECK_NEAR(img.data[0], 0.0, 0.0);
        CHECK_NEAR(img.data[1], 0.5, 0.0);
        CHECK_NEAR(img.data[2], 1.0, 0.0);
    }
    uvt_image_free(&img);
    /* maxval 15 (one byte). */
    CHECK_INT(uvt_image_decode_pnm(p5_15, sizeof p5_15, "15.pgm", 0, &img, &diag), UVT_OK);
    if (img.data) {
        CHECK_NEAR(img.data[0], 0.0, 0.0);
        CHECK_NEAR(img.data[1], ref_decode(5.0 / 15.0), SRGB_TOL);
        CHECK_NEAR(img.data[2], 1.0, SRGB_TOL);
    }
    uvt_image_free(&img);

    /* The 255/256 boundary: a maxval of 256 or more takes two bytes per
     * sample, big-endian (the Netpbm rule). Codes 0x0100 = 256 and
     * 0x0080 = 128 of maxval 256 read, raw, as 256 / 256 = 1 and
     * 128 / 256 = 0.5 (both exact in float). Two data bytes are one sample,
     * not two: the file is truncated. Maxval 255 beside it: one byte each. */
    {
        static const unsigned char m256[] = {'P', '5', ' ', '2', ' ', '1', ' ', '2', '5', '6', '\n',
                                             0x01, 0x00, 0x00, 0x80};
        static const unsigned char m255[] = {'P', '5', ' ', '2', ' ', '1', ' ', '2', '5', '5', '\n',
                                             0xFF, 0x80};
        memset(&img, 0, sizeof img);
        CHECK_INT(uvt_image_decode_pnm(m256, sizeof m256, "256.pgm", UVT_IO_RAW, &img, &diag), UVT_OK);
        CHECK_INT(img.width, 2);
        CHECK_INT(img.height, 1);
        CHECK_INT(img.channels, 1);
        if (img.data && img.width == 2 && img.height == 1 && img.channels == 1) {
            CHECK(img.data[0] == 1.0f);
            CHECK(img.data[1] == 0.5f);
        }
        uvt_image_free(&img);
        CHECK_FAILS(uvt_image_decode_pnm(m256, sizeof m256 - 2, "256.pgm", UVT_IO_RAW, &img, &diag), img,
                    diag, UVT_ERR_FORMAT, "need 4 bytes, the file has 2");
        CHECK_INT(uvt_image_decode_pnm(m255, sizeof m255, "255.pgm", UVT_IO_RAW, &img, &diag), UVT_OK);
        if (img.data && img.width == 2 && img.channels == 1) {
            CHECK(img.data[0] == 1.0f);
            CHECK_NEAR(img.data[1], 128.0 / 255.0, FLT_EPSILON);
        }
        uvt_image_free(&img);
    }
}

static uint32_t float_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static void put_float(unsigned char *p, float f, int little)
{
    uint32_t u = float_bits(f);
    int i;
    for (i = 0; i < 4; i++) p[little ? i : 3 - i] = (unsigned char)(u >> (8 * i));
}

/* PFM written by uvtrace: exact, little-endian, bottom row first. */
static void test_pfm_roundtrip(int channels)
{
    uvt_image img, back;
    uvt_diag diag;
    const char *path = tpath(channels == 1 ? "g.pfm" : "f.pfm");
    const char *hdr = channels == 1 ? "Pf\n6 5\n-1.0\n" : "PF\n6 5\n-1.0\n";
    const int oc = channels >= 3 ? 3 : 1;
    size_t size, hl = strlen(hdr);
    unsigned char *bytes;
    int x, y, c, mism = 0;

    make_F(&img, channels);
    CHECK_INT(uvt_image_save(path, &img, 0, &diag), UVT_OK);
    bytes = slurp(path, &size);
    CHECK_INT(size, hl + (size_t)(6 * 5 * oc * 4));
    if (bytes && size == hl + (size_t)(6 * 5 * oc * 4)) {
        CHECK(memcmp(bytes, hdr, hl) == 0);
        /* File row k holds image row 4 - k. */
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < oc; c++) {
                    unsigned char want[4];
                    put_float(want, uvt_image_texel(&img, x, 4 - y)[c], 1);
                    if (memcmp(bytes + hl + (size_t)((y * 6 + x) * oc + c) * 4, want, 4)) mism++;
                }
        CHECK_INT(mism, 0);
    }
    free(bytes);
    CHECK_INT(uvt_image_load(path, 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, oc);
    mism = 0;
    if (back.data && back.channels == oc)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < oc; c++)
                    if (float_bits(uvt_image_texel(&back, x, y)[c]) !=
                        float_bits(uvt_image_texel(&img, x, y)[c]))
                        mism++;
    CHECK_INT(mism, 0);
    uvt_image_free(&back);
    uvt_image_free(&img);
}

/* Hand-built PFMs: both byte orders; the last row in the file is the top. */
static void test_pfm_handmade(void)
{
    static const float v[2][2][3] = {/* file row 0 (bottom), file row 1 (top) */
                                     {{1.5f, -2.0f, 0.25f}, {3.0f, 1e-30f, -0.0f}},
                                     {{7.0f, 8.5f, 1e30f}, {-9.75f, 0.125f, 6.0f}}};
    const char *hdr[3] = {"PF\n2 2\n1.0\n", "PF\n2 2\n-1.0\n", "PF 2 2 -0.5e+0\n"};
    int order, x, y, c;
    for (order = 0; order < 3; order++) {
        unsigned char buf[64 + 48];
        size_t hl = strlen(hdr[order]);
        int little = order > 0;
        uvt_image img;
        uvt_diag diag;
        memcpy(buf, hdr[order], hl);
        for (y = 0; y < 2; y++)
            for (x = 0; x < 2; x++)
                for (c = 0; c < 3; c++)
                    put_float(buf + hl + (size_t)((y * 2 + x) * 3 + c) * 4, v[y][x][c], little);
        CHECK_INT(uvt_image_decode_pnm(buf, hl + 48, "h.pfm", 0, &img, &diag), UVT_OK);
        CHECK_INT(img.channels, 3);
        if (img.data)
            for (y = 0; y < 2; y++)
                for (x = 0; x < 2; x++)
                    for (c = 0; c < 3; c++)
                        CHECK(float_bits(uvt_image_texel(&img, x, 1 - y)[c]) ==
                              float_bits(v[y][x][c]));
        /* Specifically: image (0, 0) is the first texel of the LAST file row. */
        if (img.data) CHECK_NEAR(img.data[0], 7.0, 0.0);
        uvt_image_free(&img);
    }
    {
        /* Gray "Pf", 1 x 3, big-endian: file 1, 2, 3 -> image top to bottom 3, 2, 1. */
        unsigned char buf[32];
        const char *h = "Pf\n1 3\n1\n";
        size_t hl = strlen(h);
        uvt_image img;
        uvt_diag diag;
        memcpy(buf, h, hl);
        put_float(buf + hl, 1.0f, 0);
        put_float(buf + hl + 4, 2.0f, 0);
        put_float(buf + hl + 8, 3.0f, 0);
        CHECK_INT(uvt_image_decode_pnm(buf, hl + 12, "g.pfm", 0, &img, &diag), UVT_OK);
        CHECK_INT(img.channels, 1);
        CHECK_INT(img.height, 3);
        if (img.data) {
            CHECK_NEAR(img.data[0], 3.0, 0.0);
            CHECK_NEAR(img.data[1], 2.0, 0.0);
            CHECK_NEAR(img.data[2], 1.0, 0.0);
        }
        uvt_image_free(&img);
    }
}

/* Channel mapping of the writers, and non-finite values in PFM output. */
static void test_channel_mapping(void)
{
    uvt_image img, back;
    uvt_diag diag;
    size_t size;
    unsigned char *bytes;
    int x, y, alt, want;

    /* Gray into .ppm: R = G = B. */
    make_F(&img, 1);
    CHECK_INT(uvt_image_save(tpath("gray.ppm"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("gray.ppm"), &size);
    CHECK_INT(size, 11 + 90);
    if (bytes && size == 101)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++) {
                const unsigned char *t = bytes + 11 + (y * 6 + x) * 3;
                want = ref_code(F_gray(x, y), 0, &alt);
                CHECK(t[0] == t[1] && t[1] == t[2]);
                if (t[0] != want && t[0] != alt) CHECK_INT(t[0], want);
            }
    free(bytes);
    uvt_image_free(&img);

    /* RGBA into .ppm drops alpha; into .pgm gives the luminance. */
    make_F(&img, 4);
    CHECK_INT(uvt_image_save(tpath("rgba.ppm"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("rgba.ppm"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 3);
    uvt_image_free(&back);
    CHECK_INT(uvt_image_save(tpath("rgba.pgm"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("rgba.pgm"), &size);
    CHECK_INT(size, 11 + 30);
    if (bytes && size == 41) {
        CHECK(memcmp(bytes, "P5\n6 5\n255\n", 11) == 0);
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++) {
                float c[4];
                double lum;
                F_colour(x, y, c);
                lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
                want = ref_code(lum, 0, &alt);
                /* The library sums in float: allow the neighbouring code
                 * only when the reference is within 1e-4 of a tie. */
                if (bytes[11 + y * 6 + x] != want && bytes[11 + y * 6 + x] != alt)
                    CHECK_INT(bytes[11 + y * 6 + x], want);
            }
    }
    free(bytes);
    /* .pnm picks P6 for 4 channels, P5 for 2. */
    CHECK_INT(uvt_image_save(tpath("rgba.pnm"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("rgba.pnm"), &size);
    CHECK(bytes && size > 2 && bytes[1] == '6');
    free(bytes);
    uvt_image_free(&img);
    make_F(&img, 2);
    CHECK_INT(uvt_image_save(tpath("ga.pnm"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("ga.pnm"), &size);
    CHECK(bytes && size > 2 && bytes[1] == '5');
    free(bytes);
    /* 2 channels into .pfm: "Pf", alpha dropped. */
    CHECK_INT(uvt_image_save(tpath("ga.pfm"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("ga.pfm"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 1);
    if (back.data) CHECK(float_bits(back.data[7]) == float_bits(img.data[14]));
    uvt_image_free(&back);
    uvt_image_free(&img);

    /* NaN and infinities written to PFM come back readable: 0 and
     * +-FLT_MAX. 8-bit: NaN -> 0, +inf -> 255, -inf -> 0, 2 -> 255. */
    CHECK_INT(uvt_image_new(&img, 4, 1, 1), UVT_OK);
    img.data[0] = (float)NAN;
    img.data[1] = (float)INFINITY;
    img.data[2] = -(float)INFINITY;
    img.data[3] = 2.0f;
    CHECK_INT(uvt_image_save(tpath("nonfinite.pfm"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("nonfinite.pfm"), 0, &back, &diag), UVT_OK);
    if (back.data) {
        CHECK_NEAR(back.data[0], 0.0, 0.0);
        CHECK(back.data[1] == FLT_MAX);
        CHECK(back.data[2] == -FLT_MAX);
        CHECK_NEAR(back.data[3], 2.0, 0.0);
    }
    uvt_image_free(&back);
    CHECK_INT(uvt_image_save(tpath("nonfinite.pgm"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("nonfinite.pgm"), &size);
    CHECK_INT(size, 11 + 4);
    if (bytes && size == 15) {
        CHECK_INT(bytes[11], 0);
        CHECK_INT(bytes[12], 255);
        CHECK_INT(bytes[13], 0);
        CHECK_INT(bytes[14], 255);
    }
    free(bytes);
    uvt_image_free(&img);
}

/* Comments, unusual whitespace and trailing bytes that are accepted. */
static void test_header_variants(void)
{
    static const char with_comments[] = "P6# magic\n#full line\n 2\t# w\n1\r\n# m\n255\n"
                                        "\x01\x02\x03\x04\x05\x06";
    static const char trailing[] = "P5\n1 1\n255\n\x40 trailing bytes: a second image";
    uvt_image img;
    uvt_diag diag;
    CHECK_INT(uvt_image_decode_pnm(with_comments, sizeof with_comments - 1, "c.ppm", UVT_IO_RAW,
                                   &img, &diag),
              UVT_OK);
    CHECK_INT(img.width, 2);
    CHECK_INT(img.height, 1);
    if (img.data) {
        CHECK_NEAR(img.data[0], 1.0 / 255.0, FLT_EPSILON);
        CHECK_NEAR(img.data[5], 6.0 / 255.0, FLT_EPSILON);
    }
    uvt_image_free(&img);
    /* The whitespace byte after maxval may itself look like data: a space
     * followed by a raster starting with '\n' (0x0a). */
    {
        static const char sp[] = "P5 1 1 255 \n";
        CHECK_INT(uvt_image_decode_pnm(sp, sizeof sp - 1, "s.pgm", UVT_IO_RAW, &img, &diag),
                  UVT_OK);
        if (img.data) CHECK_NEAR(img.data[0], 10.0 / 255.0, FLT_EPSILON);
        uvt_image_free(&img);
    }
    CHECK_INT(uvt_image_decode_pnm(trailing, sizeof trailing - 1, "t.pgm", UVT_IO_RAW, &img,
                                   &diag),
              UVT_OK);
    if (img.data) CHECK_NEAR(img.data[0], 64.0 / 255.0, FLT_EPSILON);
    uvt_image_free(&img);
    /* Uppercase extension, and a .ppm holding PFM data (the magic decides). */
    {
        unsigned char buf[32];
        const char *h = "Pf\n1 1\n-1\n";
        size_t hl = strlen(h);
        memcpy(buf, h, hl);
        put_float(buf + hl, 0.75f, 1);
        write_bytes(tpath("IS_PFM.PPM"), buf, hl + 4);
        CHECK_INT(uvt_image_load(tpath("IS_PFM.PPM"), 0, &img, &diag), UVT_OK);
        CHECK_INT(img.channels, 1);
        if (img.data) CHECK_NEAR(img.data[0], 0.75, 0.0);
        uvt_image_free(&img);
    }
}

/* ---- the catalogue of bad inputs ------------------------------------ */

typedef struct bad_case {
    const char *what;
    const char *data; /* text header */
    size_t extra;     /* zero bytes appended */
    uvt_status status;
    const char *message; /* substring */
    int line, column;    /* 0: not checked; -1: must be 0 (no location) */
} bad_case;

static int catalogue_size;

static void test_bad_catalogue(void)
{
    static const bad_case cases[] = {
        {"0-byte file", "", 0, UVT_ERR_FORMAT, "empty file", -1, -1},
        {"bad magic P9", "P9\n1 1\n255\n", 3, UVT_ERR_FORMAT, "not a PPM, PGM or PFM file", 1, 2},
        {"bad magic GIF", "GIF89a", 0, UVT_ERR_FORMAT, "found 'G'", 1, 1},
        {"lone P", "P", 0, UVT_ERR_FORMAT, "truncated header", 1, 2},
        {"ASCII P3", "P3\n1 1\n255\n0 0 0\n", 0, UVT_ERR_UNSUPPORTED, "P3 (plain-text", 1, 1},
        {"bitmap P4", "P4\n8 1\n", 1, UVT_ERR_UNSUPPORTED, "P4 (bitmap", 1, 1},
        {"PAM P7", "P7\nWIDTH 1\n", 0, UVT_ERR_UNSUPPORTED, "P7 (PAM)", 1, 1},
        {"magic only", "P6", 0, UVT_ERR_FORMAT, "truncated header: expected the width", 1, 3},
        {"no space after magic", "P66 5 255\n", 90, UVT_ERR_FORMAT,
         "expected whitespace after the magic number, found '6'", 1, 3},
        {"truncated header after height", "P6\n6 5", 0, UVT_ERR_FORMAT,
         "truncated header: the file ends after the height", 2, 4},
        {"truncated header before maxval", "P6\n6 5\n", 0, UVT_ERR_FORMAT,
         "truncated header: expected the maxval", 3, 1},
        {"no byte after maxval", "P6\n6 5\n255", 0, UVT_ERR_FORMAT,
         "truncated file: no pixel data after the maxval", 3, 4},
        {"truncated data", "P6\n6 5\n255\n", 89, UVT_ERR_FORMAT,
         "truncated data: 6 x 5 x 3 values need 90 bytes, the file has 89", -1, -1},
        {"no data at all", "P5\n6 5\n255\n", 0, UVT_ERR_FORMAT, "need 30 bytes, the file has 0",
         -1, -1},
        {"16-bit truncated", "P5\n2 1\n65535\n", 3, UVT_ERR_FORMAT, "need 4 bytes", -1, -1},
        {"width 0", "P6\n0 5\n255\n", 0, UVT_ERR_FORMAT, "width 0 is outside 1..65536", 2, 1},
        {"height 0", "P6\n6 0\n255\n", 0, UVT_ERR_FORMAT, "height 0 is outside 1..65536", 2, 3},
        {"100000 x 100000", "P6 100000 100000 255\n", 0, UVT_ERR_LIMIT,
         "width 100000 exceeds the limit 65536", 1, 4},
        {"height 100000", "P6\n# c\n10 100000 255\n", 0, UVT_ERR_LIMIT,
         "height 100000 exceeds the limit 65536", 3, 4},
        {"65537 wide", "P5 65537 1 255\n", 65537, UVT_ERR_LIMIT, "width 65537 exceeds", 1, 4},
        {"60000 x 60000 x 3 values", "P6\n60000 60000\n255\n", 0, UVT_ERR_LIMIT,
         "60000 x 60000 x 3 = 10800000000 values exceed the limit 268435456", -1, -1},
        {"65536 x 65536 PFM", "Pf\n65536 65536\n-1\n", 0, UVT_ERR_LIMIT,
         "65536 x 65536 x 1 = 4294967296 values exceed", -1, -1},
        {"maxval 0", "P6\n6 5\n0\n", 90, UVT_ERR_FORMAT, "maxval 0 is outside 1..65535", 3, 1},
        {"maxval 70000", "P6\n6 5\n70000\n", 180, UVT_ERR_FORMAT,
         "maxval 70000 is outside 1..65535", 3, 1},
        {"30-digit width", "P6\n123456789012345678901234567890 5\n255\n", 0, UVT_ERR_LIMIT,
         "width 123456789012345678901234567890 exceeds the limit 65536", 2, 1},
        {"30-digit maxval", "P5 1 1 999999999999999999999999999999\n", 2, UVT_ERR_FORMAT,
         "maxval 999999999999999999999999999999 is outside 1..65535", 1, 8},
        {"50-digit height (quoted shortened)",
         "P5 1 99999999999999999999999999999999999999999999999999 255\n", 1, UVT_ERR_LIMIT,
         "height 9999999999999999999999999999999999999999... exceeds the limit 65536", 1, 6},
        {"leading zeros are fine, then too little data",
         "P5 1 00000000000000000000000000000000000000000000000007 255\n", 1, UVT_ERR_FORMAT,
         "need 7 bytes, the file has 1", -1, -1},
        {"negative width", "P6\n-6 5\n255\n", 90, UVT_ERR_FORMAT, "the width must not be negative",
         2, 1},
        {"negative maxval", "P6\n6 5\n-255\n", 90, UVT_ERR_FORMAT,
         "the maxval must not be negative", 3, 1},
        {"plus sign", "P6\n+6 5\n255\n", 90, UVT_ERR_FORMAT, "expected the width (digits), found '+'",
         2, 1},
        {"letters in width", "P6\n6x 5\n255\n", 90, UVT_ERR_FORMAT,
         "expected whitespace after the width, found 'x'", 2, 2},
        {"decimal point", "P6\n6.0 5\n255\n", 90, UVT_ERR_FORMAT,
         "expected whitespace after the width, found '.'", 2, 2},
        {"comment after maxval", "P5 1 1 255#c\n", 1, UVT_ERR_FORMAT,
         "expected whitespace after the maxval, found '#'", 1, 11},
        {"PFM scale 0", "PF\n1 1\n0.0\n", 12, UVT_ERR_FORMAT, "the scale is 0", 3, 1},
        {"PFM scale -0", "Pf 1 1 -0\n", 4, UVT_ERR_FORMAT, "the scale is 0", 1, 8},
        {"PFM scale word", "PF\n1 1\nabc\n", 12, UVT_ERR_FORMAT, "expected the scale", 3, 1},
        {"PFM scale nan", "PF\n1 1\nnan\n", 12, UVT_ERR_FORMAT, "expected the scale", 3, 1},
        {"PFM scale exponent", "PF\n1 1\n1e\n", 12, UVT_ERR_FORMAT, "exponent", 3, 3},
        {"PFM no scale", "PF\n1 1\n", 0, UVT_ERR_FORMAT, "expected the scale", 3, 1},
        {"PFM truncated data", "PF\n2 2\n-1.0\n", 47, UVT_ERR_FORMAT,
         "2 x 2 x 3 values need 48 bytes, the file has 47", -1, -1},
        {"PFM trailing data", "Pf\n2 2\n-1.0\n", 17, UVT_ERR_FORMAT,
         "1 bytes of trailing data after the pixels", -1, -1},
        {"PFM width 0", "PF\n0 1\n-1.0\n", 0, UVT_ERR_FORMAT, "width 0 is outside", 2, 1},
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        uvt_image img;
        uvt_diag diag;
        uvt_status s = decode_hdr(cases[i].data, cases[i].extra, &img, &diag);
        if (s != cases[i].status) fprintf(stderr, "    case: %s\n", cases[i].what);
        CHECK_FAILS(s, img, diag, cases[i].status, "");
        if (!strstr(diag.message, cases[i].message)) {
            fprintf(stderr, "    case: %s\n", cases[i].what);
            CHECK_STR(diag.message, cases[i].message);
        }
        CHECK_STR(diag.file, "bad.ppm");
        if (cases[i].line) {
            int wl = cases[i].line < 0 ? 0 : cases[i].line;
            int wc = cases[i].column < 0 ? 0 : cases[i].column;
            if (diag.line != wl || diag.column != wc) {
                fprintf(stderr, "    case: %s (%s)\n", cases[i].what, diag.message);
                CHECK_INT(diag.line, wl);
                CHECK_INT(diag.column, wc);
            }
        }
        catalogue_size++;
    }
}

/* Bad inputs that need binary contents or real files. */
static void test_bad_binary_and_files(void)
{
    uvt_image img;
    uvt_diag diag;
    char buf[600];

    /* The brief's worked diagnostic, formatted as the CLI prints it. */
    {
        static const char big[] = "P6 100000 100000 255\n";
        write_bytes(tpath("big.ppm"), big, sizeof big - 1);
        memset(&diag, 0, sizeof diag);
        CHECK_FAILS(uvt_image_load(tpath("big.ppm"), 0, &img, &diag), img, diag, UVT_ERR_LIMIT,
                    "exceeds the limit");
        uvt_diag_format(&diag, buf, sizeof buf);
        {
            char want[600];
            snprintf(want, sizeof want, "%s:1:4: width 100000 exceeds the limit 65536",
                     tpath("big.ppm"));
            CHECK_STR(buf, want);
        }
        catalogue_size++;
    }
    /* Binary garbage, fixed-seed xorshift, starting with PNG's signature. */
    {
        unsigned char g[256];
        uint32_t x = 2463534242u;
        int i;
        for (i = 0; i < 256; i++) {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            g[i] = (unsigned char)(x >> 24);
        }
        g[0] = 0x89;
        g[1] = 'P';
        CHECK_FAILS(decode_str((const char *)g, sizeof g, 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "found byte 0x89");
        catalogue_size++;
        /* Garbage after a valid magic: a non-digit where the width goes. */
        g[0] = 'P';
        g[1] = '6';
        g[2] = ' ';
        g[3] = 0xff;
        CHECK_FAILS(decode_str((const char *)g, sizeof g, 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "expected the width (digits), found byte 0xff");
        catalogue_size++;
    }
    /* A value above maxval. */
    {
        static const char over[] = "P5\n2 1\n100\n\x32\xc8";
        CHECK_FAILS(decode_str(over, sizeof over - 1, 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "texel (1, 0) channel 0: value 200 exceeds the maxval 100");
        catalogue_size++;
    }
    /* PFM with a NaN and with an infinity, at a known texel: image (1, 0)
     * is file row 1 (the last of 2), channel 2. */
    {
        unsigned char p[16 + 48];
        const char *h = "PF\n2 2\n-1.0\n";
        size_t hl = strlen(h);
        int i;
        memcpy(p, h, hl);
        for (i = 0; i < 12; i++) put_float(p + hl + 4 * i, 0.5f, 1);
        put_float(p + hl + 4 * (6 + 3 + 2), (float)NAN, 1);
        CHECK_FAILS(decode_str((const char *)p, hl + 48, 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "texel (1, 0) channel 2 is NaN");
        catalogue_size++;
        put_float(p + hl + 4 * (6 + 3 + 2), 0.5f, 1);
        put_float(p + hl + 4 * 1, -(float)INFINITY, 1); /* file row 0 = image row 1 */
        CHECK_FAILS(decode_str((const char *)p, hl + 48, 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "texel (0, 1) channel 1 is infinite");
        catalogue_size++;
    }
    /* Arguments. */
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_decode_pnm("P5", 2, "x", 0, NULL, &diag), UVT_ERR_ARG);
    CHECK_FAILS(uvt_image_decode_pnm(NULL, 10, "x", 0, &img, &diag), img, diag, UVT_ERR_ARG,
                "no data");
    CHECK_FAILS(uvt_image_decode_pnm(NULL, 0, NULL, 0, &img, &diag), img, diag, UVT_ERR_FORMAT,
                "empty file");
    CHECK_STR(diag.file, "(memory)");
    CHECK_INT(uvt_image_decode_pnm("P5 1 1 255\n", 11, "x", 0, &img, NULL), UVT_ERR_FORMAT);
    catalogue_size += 4;

    /* Files. */
    {
        char want[300];
        write_bytes(tpath("empty.ppm"), "", 0);
        CHECK_FAILS(uvt_image_load(tpath("empty.ppm"), 0, &img, &diag), img, diag,
                    UVT_ERR_FORMAT, "empty file (0 bytes)");
        CHECK_STR(diag.file, tpath("empty.ppm"));
        catalogue_size++;

        snprintf(want, sizeof want, "cannot open: %s", strerror(ENOENT));
        CHECK_FAILS(uvt_image_load(tpath("missing.ppm"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                    "cannot open");
        CHECK_STR(diag.message, want);
        CHECK_STR(diag.file, tpath("missing.ppm"));
        catalogue_size++;

        CHECK(mkdir(tpath("adir.ppm"), 0777) == 0);
        CHECK_FAILS(uvt_image_load(tpath("adir.ppm"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                    "a directory, not a file");
        CHECK(strstr(diag.message, strerror(EISDIR)) != NULL);
        catalogue_size++;

        /* A parent that is a regular file (root can read anything, so
         * permissions cannot be tested; ENOTDIR can). */
        snprintf(want, sizeof want, "%s", tpath("empty.ppm/inside.ppm"));
        CHECK_FAILS(uvt_image_load(want, 0, &img, &diag), img, diag, UVT_ERR_IO, "cannot open");
        CHECK(strstr(diag.message, strerror(ENOTDIR)) != NULL);
        catalogue_size++;

        CHECK_FAILS(uvt_image_load(tpath("noext"), 0, &img, &diag), img, diag,
                    UVT_ERR_UNSUPPORTED, "no file extension");
        CHECK_FAILS(uvt_image_load(tpath("f.xyz"), 0, &img, &diag), img, diag,
                    UVT_ERR_UNSUPPORTED, "unknown image file extension '.xyz'");
        CHECK_FAILS(uvt_image_load(NULL, 0, &img, &diag), img, diag, UVT_ERR_ARG, "no file name");
        CHECK_INT(uvt_image_load(tpath("f.ppm"), 0, NULL, &diag), UVT_ERR_ARG);
        CHECK_INT(uvt_image_load(tpath("missing.ppm"), 0, &img, NULL), UVT_ERR_IO);
        catalogue_size += 5;
    }
}

/* ---- atomic saving -------------------------------------------------- */

static int file_equals(const char *path, const char *text)
{
    size_t size;
    unsigned char *b = slurp(path, &size);
    int ok = b && size == strlen(text) && memcmp(b, text, size) == 0;
    free(b);
    return ok;
}

static void test_atomic_save(void)
{
    uvt_image img, bad;
    uvt_diag diag;
    struct stat st;
    const char *keep = "precious contents\n";
    char path[600];

    make_F(&img, 3);
    CHECK_INT(count_temp_files(tmpdir), 0);

    /* A folder that does not exist. */
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("nodir/out.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, strerror(ENOENT)) != NULL);
    CHECK(strstr(diag.message, "nodir") != NULL);
    CHECK(stat(tpath("nodir"), &st) != 0);
    /* A parent that is a regular file. */
    CHECK_INT(uvt_image_save(tpath("empty.ppm/out.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, strerror(ENOTDIR)) != NULL);
    CHECK(file_equals(tpath("empty.ppm"), ""));

    /* An existing destination stays untouched on every failure. */
    write_bytes(tpath("keep.ppm"), keep, strlen(keep));
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), NULL, 0, &diag), UVT_ERR_ARG);
    bad = img;
    bad.channels = 5;
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &bad, 0, &diag), UVT_ERR_ARG);
    CHECK(strstr(diag.message, "5 channels") != NULL);
    bad = img;
    bad.data = NULL;
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &bad, 0, &diag), UVT_ERR_ARG);
    bad = img;
    bad.width = 0;
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &bad, 0, &diag), UVT_ERR_ARG);
    bad = img;
    bad.width = UVT_IMAGE_MAX_DIM + 1;
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &bad, 0, &diag), UVT_ERR_ARG);
    bad.width = 60000;
    bad.height = 60000;
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &bad, 0, &diag), UVT_ERR_ARG);
    CHECK(strstr(diag.message, "exceed the limit") != NULL);
    CHECK(file_equals(tpath("keep.ppm"), keep));
    write_bytes(tpath("keep.xyz"), keep, strlen(keep));
    CHECK_INT(uvt_image_save(tpath("keep.xyz"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    CHECK(strstr(diag.message, "unknown image file extension '.xyz'") != NULL);
    CHECK(file_equals(tpath("keep.xyz"), keep));
    CHECK_INT(uvt_image_save(tpath("noext"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    CHECK(stat(tpath("noext"), &st) != 0);
    CHECK_INT(uvt_image_save(NULL, &img, 0, &diag), UVT_ERR_ARG);
    CHECK_INT(uvt_image_save(tpath("dir/"), &img, 0, &diag), UVT_ERR_ARG);
    /* A destination that is a folder. */
    CHECK_INT(uvt_image_save(tpath("adir.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, strerror(EISDIR)) != NULL);
    CHECK(stat(tpath("adir.ppm"), &st) == 0 && S_ISDIR(st.st_mode));
    CHECK_INT(count_temp_files(tmpdir), 0);

    /* Success replaces the file and keeps its permission bits. */
    CHECK(chmod(tpath("keep.ppm"), 0640) == 0);
    CHECK_INT(uvt_image_save(tpath("keep.ppm"), &img, 0, &diag), UVT_OK);
    CHECK(!file_equals(tpath("keep.ppm"), keep));
    CHECK(stat(tpath("keep.ppm"), &st) == 0 && (st.st_mode & 07777) == 0640);
    {
        uvt_image back;
        CHECK_INT(uvt_image_load(tpath("keep.ppm"), 0, &back, &diag), UVT_OK);
        CHECK_INT(back.width, 6);
        uvt_image_free(&back);
    }
    /* A new file: 0666 minus the umask. */
    {
        mode_t mask = umask(022);
        CHECK_INT(uvt_image_save(tpath("new.pfm"), &img, 0, &diag), UVT_OK);
        CHECK(stat(tpath("new.pfm"), &st) == 0 && (st.st_mode & 07777) == 0644);
        umask(mask);
    }
    /* A relative path (no folder part) goes to the current folder. */
    {
        char cwd[512];
        if (getcwd(cwd, sizeof cwd) && chdir(tmpdir) == 0) {
            CHECK_INT(uvt_image_save("rel.ppm", &img, 0, &diag), UVT_OK);
            CHECK_INT(count_temp_files("."), 0);
            CHECK(chdir(cwd) == 0);
            CHECK(stat(tpath("rel.ppm"), &st) == 0);
        }
    }
    /* A 250-byte file name (NAME_MAX is 255): the temporary name must not
     * be longer than the destination's limit allows. */
    {
        char name[251];
        memset(name, 'n', 246);
        memcpy(name + 246, ".ppm", 5);
        CHECK_INT(uvt_image_save(tpath(name), &img, 0, &diag), UVT_OK);
        CHECK(stat(tpath(name), &st) == 0);
    }
    /* Saving into a subfolder. */
    CHECK(mkdir(tpath("sub"), 0777) == 0);
    snprintf(path, sizeof path, "%s", tpath("sub/deep.pgm"));
    CHECK_INT(uvt_image_save(path, &img, 0, &diag), UVT_OK);
    CHECK_INT(count_temp_files(tpath("sub")), 0);
    CHECK_INT(count_temp_files(tmpdir), 0);
    uvt_image_free(&img);
}

/* ---- OpenImageIO ---------------------------------------------------- */

static void test_without_oiio(void)
{
    uvt_image img;
    uvt_diag diag;
    static const char *const ext[5] = {"x.png", "x.JPG", "x.tif", "x.exr", "x.hdr"};
    static const char *const name[5] = {"PNG", "JPEG", "TIFF", "OpenEXR", "Radiance HDR"};
    int i;
    CHECK_STR(uvt_imageio_backend(), "built-in PPM/PGM/PFM only");
    make_F(&img, 3);
    for (i = 0; i < 5; i++) {
        char want[256];
        snprintf(want, sizeof want,
                 "%s files need OpenImageIO: install it (make deps, or apt-get install "
                 "libopenimageio-dev) and rebuild, or use .ppm or .pfm",
                 name[i]);
        CHECK_INT(uvt_image_save(tpath(ext[i]), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
        CHECK_STR(diag.message, want);
        write_bytes(tpath(ext[i]), "data", 4);
        {
            uvt_image back;
            CHECK_INT(uvt_image_load(tpath(ext[i]), 0, &back, &diag), UVT_ERR_UNSUPPORTED);
            CHECK_STR(diag.message, want);
        }
    }
    uvt_image_free(&img);
    CHECK_INT(count_temp_files(tmpdir), 0);
}

/* Round trip through an 8-bit OIIO format: every value within half an
 * 8-bit step after sRGB (alpha: linear). Returns the worst, in steps. */
static double oiio_8bit_roundtrip(const char *name, int channels, unsigned flags)
{
    uvt_image img, back;
    uvt_diag diag;
    int x, y, c, raw = (flags & UVT_IO_RAW) != 0;
    double worst = 0;
    make_F(&img, channels);
    CHECK_INT(uvt_image_save(tpath(name), &img, flags, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath(name), flags, &back, &diag), UVT_OK);
    CHECK_INT(back.width, 6);
    CHECK_INT(back.height, 5);
    CHECK_INT(back.channels, channels);
    if (back.data && back.channels == channels)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < channels; c++) {
                    double g = uvt_image_texel(&back, x, y)[c];
                    double w = uvt_image_texel(&img, x, y)[c];
                    int alpha = (channels == 2 || channels == 4) && c == channels - 1;
                    double d = (raw || alpha) ? fabs(g - w) : fabs(ref_encode(g) - ref_encode(w));
                    d *= 255.0;
                    if (d > worst) worst = d;
                    if (d > 0.5 + 1e-4) {
                        fprintf(stderr, "    %s texel (%d, %d) channel %d\n", name, x, y, c);
                        CHECK_NEAR(d, 0.0, 0.5 + 1e-4);
                    }
                }
    uvt_image_free(&back);
    uvt_image_free(&img);
    return worst;
}

/* CRC-32 (ISO 3309, as PNG uses), bit by bit. */
static uint32_t crc32_png(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* A PNG claiming width x height RGB 8-bit, with an IDAT chunk that holds
 * only a zlib header (so the header reads, the pixels do not). */
static void write_png_header(const char *path, uint32_t width, uint32_t height)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    unsigned char f[8 + 25 + 14 + 12];
    memcpy(f, sig, 8);
    put_be32(f + 8, 13);
    memcpy(f + 12, "IHDR", 4);
    put_be32(f + 16, width);
    put_be32(f + 20, height);
    f[24] = 8; /* bit depth */
    f[25] = 2; /* colour type RGB */
    f[26] = f[27] = f[28] = 0;
    put_be32(f + 29, crc32_png(f + 12, 17));
    put_be32(f + 33, 2);
    memcpy(f + 37, "IDAT", 4);
    f[41] = 0x78;
    f[42] = 0x9C;
    put_be32(f + 43, crc32_png(f + 37, 6));
    put_be32(f + 47, 0);
    memcpy(f + 51, "IEND", 4);
    put_be32(f + 55, crc32_png(f + 51, 4));
    write_bytes(path, f, sizeof f);
}

static void test_with_oiio(void)
{
    uvt_image img, back;
    uvt_diag diag;
    int x, y, c, mism;
    double w;

    CHECK(strncmp(uvt_imageio_backend(), "OpenImageIO ", 12) == 0);
    w = oiio_8bit_roundtrip("f.png", 3, 0);
    printf("PNG RGB round trip: worst %.3f of an 8-bit step (sRGB)\n", w);
    w = oiio_8bit_roundtrip("f4.png", 4, 0);
    printf("PNG RGBA round trip: worst %.3f of an 8-bit step\n", w);
    oiio_8bit_roundtrip("f2.png", 2, 0);
    oiio_8bit_roundtrip("f1.png", 1, UVT_IO_RAW);
    oiio_8bit_roundtrip("fraw.png", 3, UVT_IO_RAW);
    oiio_8bit_roundtrip("f.tif", 4, 0);
    oiio_8bit_roundtrip("f.TGA", 3, 0);
    oiio_8bit_roundtrip("f.bmp", 3, 0);

    /* PNG holds the same codes as the built-in PPM, and loads to the same
     * floats, raw and sRGB. */
    for (c = 0; c < 2; c++) {
        uvt_image a, b;
        unsigned fl = c ? UVT_IO_RAW : 0;
        CHECK_INT(uvt_image_load(tpath("f.png"), fl, &a, &diag), UVT_OK);
        CHECK_INT(uvt_image_load(tpath("f.ppm"), fl, &b, &diag), UVT_OK);
        mism = 0;
        if (a.data && b.data && a.channels == 3 && b.channels == 3)
            for (x = 0; x < 90; x++)
                if (fabs(a.data[x] - b.data[x]) > (c ? FLT_EPSILON : 0.0)) mism++;
        CHECK_INT(mism, 0);
        uvt_image_free(&a);
        uvt_image_free(&b);
    }

    /* EXR: float, exact, all four channels. */
    make_F(&img, 4);
    CHECK_INT(uvt_image_save(tpath("f.exr"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("f.exr"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 4);
    mism = 0;
    if (back.data && back.channels == 4)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++)
                for (c = 0; c < 4; c++)
                    if (float_bits(uvt_image_texel(&back, x, y)[c]) !=
                        float_bits(uvt_image_texel(&img, x, y)[c]))
                        mism++;
    CHECK_INT(mism, 0);
    uvt_image_free(&back);
    uvt_image_free(&img);

    /* HDR (RGBE: 8-bit mantissas with a shared exponent): relative error
     * below 2^-7 of the largest channel. */
    make_F(&img, 3);
    CHECK_INT(uvt_image_save(tpath("f.hdr"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("f.hdr"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 3);
    if (back.data && back.channels == 3)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++) {
                const float *t = uvt_image_texel(&img, x, y);
                double m = fmax(t[0], fmax(t[1], t[2]));
                for (c = 0; c < 3; c++)
                    CHECK_NEAR(uvt_image_texel(&back, x, y)[c], t[c], m / 128.0);
            }
    uvt_image_free(&back);
    uvt_image_free(&img);

    /* JPEG: lossy, so a flat 16 x 16 colour must survive within 3 codes,
     * and the F keeps its size with colour only (alpha dropped). */
    CHECK_INT(uvt_image_new(&img, 16, 16, 4), UVT_OK);
    for (x = 0; x < 16 * 16; x++) {
        img.data[4 * x + 0] = 0.6f;
        img.data[4 * x + 1] = 0.2f;
        img.data[4 * x + 2] = 0.05f;
        img.data[4 * x + 3] = 0.5f;
    }
    CHECK_INT(uvt_image_save(tpath("flat.jpg"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("flat.jpg"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 3);
    if (back.data && back.channels == 3)
        for (c = 0; c < 3; c++)
            CHECK_NEAR(ref_encode(back.data[(8 * 16 + 8) * 3 + c]),
                       ref_encode(img.data[(8 * 16 + 8) * 4 + c]), 3.0 / 255.0);
    uvt_image_free(&back);
    uvt_image_free(&img);
    make_F(&img, 3);
    CHECK_INT(uvt_image_save(tpath("f.jpeg"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("f.jpeg"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.width, 6);
    CHECK_INT(back.height, 5);
    CHECK_INT(back.channels, 3);
    uvt_image_free(&back);
    uvt_image_free(&img);

    /* Errors through OIIO. */
    write_bytes(tpath("garbage.png"), "this is not a PNG file at all", 29);
    CHECK_FAILS(uvt_image_load(tpath("garbage.png"), 0, &img, &diag), img, diag, UVT_ERR_FORMAT,
                "OpenImageIO");
    CHECK_STR(diag.file, tpath("garbage.png"));
    write_bytes(tpath("empty.png"), "", 0);
    CHECK_FAILS(uvt_image_load(tpath("empty.png"), 0, &img, &diag), img, diag, UVT_ERR_FORMAT,
                "empty file (0 bytes)");
    /* Limits before allocating: a PNG that claims 100000 x 100000 (libpng
     * allows up to 10^6 per side), and 20000 x 20000 x 3 > 2^28. A valid
     * header with no pixel data fails when read. */
    write_png_header(tpath("huge.png"), 100000, 100000);
    CHECK_FAILS(uvt_image_load(tpath("huge.png"), 0, &img, &diag), img, diag, UVT_ERR_LIMIT,
                "100000 x 100000 x 3 values exceed the limits");
    write_png_header(tpath("huge2.png"), 20000, 20000);
    CHECK_FAILS(uvt_image_load(tpath("huge2.png"), 0, &img, &diag), img, diag, UVT_ERR_LIMIT,
                "20000 x 20000 x 3 values exceed");
    /* (libpng itself prints "libpng error: Not enough image data" to
     * stderr here: OpenImageIO 2.4 keeps libpng's default error printer.) */
    write_png_header(tpath("nodata.png"), 4, 4);
    CHECK_FAILS(uvt_image_load(tpath("nodata.png"), 0, &img, &diag), img, diag, UVT_ERR_FORMAT,
                "OpenImageIO");
    CHECK_FAILS(uvt_image_load(tpath("missing.png"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                "cannot open");
    CHECK_FAILS(uvt_image_load(tpath("adir.ppm"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                "directory");
    CHECK(mkdir(tpath("adir.png"), 0777) == 0);
    CHECK_FAILS(uvt_image_load(tpath("adir.png"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                "directory");
    CHECK_FAILS(uvt_image_load(tpath("f.xyz"), 0, &img, &diag), img, diag, UVT_ERR_UNSUPPORTED,
                "unknown image file extension '.xyz'");
    make_F(&img, 3);
    CHECK_INT(uvt_image_save(tpath("f.xyz"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    CHECK_INT(uvt_image_save(tpath("nodir/f.png"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, strerror(ENOENT)) != NULL);
    /* An existing PNG stays untouched when the save fails. */
    write_bytes(tpath("keep.png"), "old", 3);
    {
        uvt_image bad = img;
        bad.channels = 0;
        CHECK_INT(uvt_image_save(tpath("keep.png"), &bad, 0, &diag), UVT_ERR_ARG);
        CHECK(file_equals(tpath("keep.png"), "old"));
    }
    /* Failures after the temporary file exists: a read-only format (PSD)
     * and a JPEG wider than libjpeg allows (which would otherwise exit()).
     * The temporary file goes, the old file stays. */
    write_bytes(tpath("keep.psd"), "old", 3);
    CHECK_INT(uvt_image_save(tpath("keep.psd"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    CHECK(strstr(diag.message, "cannot write this format") != NULL);
    CHECK(file_equals(tpath("keep.psd"), "old"));
    CHECK_INT(count_temp_files(tmpdir), 0);
    uvt_image_free(&img);
    CHECK_INT(uvt_image_new(&img, 65501, 1, 1), UVT_OK);
    write_bytes(tpath("wide.jpg"), "old", 3);
    CHECK_INT(uvt_image_save(tpath("wide.jpg"), &img, 0, &diag), UVT_ERR_LIMIT);
    CHECK(strstr(diag.message, "65500") != NULL);
    CHECK(file_equals(tpath("wide.jpg"), "old"));
    CHECK_INT(count_temp_files(tmpdir), 0);
    uvt_image_free(&img);
    /* Formats that are not image files, though OIIO lists them. */
    make_F(&img, 3);
    CHECK_INT(uvt_image_save(tpath("f.term"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    CHECK_INT(uvt_image_save(tpath("f.null"), &img, 0, &diag), UVT_ERR_UNSUPPORTED);
    uvt_image_free(&img);
    /* Gray into HDR (RGB only) comes back as three equal channels. */
    make_F(&img, 2);
    CHECK_INT(uvt_image_save(tpath("g.hdr"), &img, 0, &diag), UVT_OK);
    CHECK_INT(uvt_image_load(tpath("g.hdr"), 0, &back, &diag), UVT_OK);
    CHECK_INT(back.channels, 3);
    if (back.data && back.channels == 3)
        for (y = 0; y < 5; y++)
            for (x = 0; x < 6; x++) {
                const float *t = uvt_image_texel(&back, x, y);
                CHECK(t[0] == t[1] && t[1] == t[2]);
                CHECK_NEAR(t[0], F_gray(x, y), F_gray(x, y) / 128.0);
            }
    uvt_image_free(&back);
    uvt_image_free(&img);
    /* A corrupt JPEG is an error, not an exit. */
    {
        static const unsigned char jpg[] = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I',
                                            'F', 0x00, 0x01, 0x01, 0x00, 0x00, 0x01, 0x00, 0x01,
                                            0x00, 0x00, 0xFF, 0xC0, 0x00, 0x0B, 0x08, 0xFF};
        write_bytes(tpath("bad.jpg"), jpg, sizeof jpg);
        CHECK_FAILS(uvt_image_load(tpath("bad.jpg"), 0, &back, &diag), back, diag,
                    UVT_ERR_FORMAT, "OpenImageIO");
    }
    CHECK_INT(count_temp_files(tmpdir), 0);
}

/* ---- files that are not regular, output destinations, format limits --- */

/* Non-regular inputs are refused before anything is read: a FIFO (which
 * would block the open or the read), a device behind an image name
 * (/dev/zero never ends), whatever the format. */
static void test_non_regular_inputs(void)
{
    static const char *const names[] = {"fifo.ppm", "fifo.png", "zero.ppm", "zero.png", "null.pfm"};
    uvt_image img = {0, 0, 0, NULL};
    uvt_diag diag;
    size_t k;
    CHECK(mkfifo(tpath("fifo.ppm"), 0666) == 0);
    CHECK(mkfifo(tpath("fifo.png"), 0666) == 0);
    CHECK(symlink("/dev/zero", tpath("zero.ppm")) == 0);
    CHECK(symlink("/dev/zero", tpath("zero.png")) == 0);
    CHECK(symlink("/dev/null", tpath("null.pfm")) == 0);
    for (k = 0; k < sizeof names / sizeof names[0]; k++) {
        const char *want = names[k][0] == 'f' ? "not a regular file (a FIFO)"
                                              : "not a regular file (a character device)";
        memset(&diag, 0, sizeof diag);
        CHECK_INT(uvt_image_load(tpath(names[k]), 0, &img, &diag), UVT_ERR_IO);
        CHECK(img.data == NULL && img.width == 0);
        if (!CHECK(strstr(diag.message, want) != NULL))
            fprintf(stderr, "    %s: got \"%s\", want \"%s\"\n", names[k], diag.message, want);
        CHECK_STR(diag.file, tpath(names[k]));
        catalogue_size++;
    }
    /* A directory reads as one, with the system's words. */
    memset(&diag, 0, sizeof diag);
    CHECK(mkdir(tpath("d.png"), 0777) == 0);
    CHECK_FAILS(uvt_image_load(tpath("d.png"), 0, &img, &diag), img, diag, UVT_ERR_IO,
                "a directory, not a file");
    for (k = 0; k < sizeof names / sizeof names[0]; k++) unlink(tpath(names[k]));
    rmdir(tpath("d.png"));
}

/* Where uvt_image_save and uvt_image_save_check may write (OUTPUT FILES in
 * imageio.h). */
static void test_output_destinations(void)
{
    uvt_image img;
    uvt_diag diag;
    struct stat st;
    char longname[300], path[900];
    size_t n;
    make_F(&img, 3);

    /* A FIFO, a device, a directory: refused, left as they were. */
    CHECK(mkfifo(tpath("out_fifo.ppm"), 0666) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("out_fifo.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, "not a regular file (a FIFO)") != NULL);
    CHECK(lstat(tpath("out_fifo.ppm"), &st) == 0 && S_ISFIFO(st.st_mode));
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save_check(tpath("out_fifo.ppm"), 6, 5, 3, &diag), UVT_ERR_IO);
    CHECK(symlink("/dev/null", tpath("out_null.ppm")) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("out_null.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, "not a regular file (a character device)") != NULL);
    CHECK(lstat(tpath("out_null.ppm"), &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(mkdir(tpath("out_dir.c"), 0777) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save_check(tpath("out_dir.c"), 6, 5, 3, &diag), UVT_ERR_IO);
    if (!CHECK(strstr(diag.message, "a directory") != NULL))
        fprintf(stderr, "    got \"%s\"\n", diag.message);

    /* A link is followed: the target is replaced, the link stays a link. */
    write_bytes(tpath("target.ppm"), "old", 3);
    CHECK(symlink("target.ppm", tpath("link.ppm")) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("link.ppm"), &img, 0, &diag), UVT_OK);
    CHECK(lstat(tpath("link.ppm"), &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(stat(tpath("target.ppm"), &st) == 0 && st.st_size == 11 + 6 * 5 * 3); /* "P6\n6 5\n255\n" + RGB */
    CHECK(symlink("nowhere.ppm", tpath("dangling.ppm")) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("dangling.ppm"), &img, 0, &diag), UVT_ERR_IO);
    CHECK(strstr(diag.message, "cannot follow the symbolic link") != NULL);

    /* The permission bits of a replaced file are kept (0640 here), set
     * after the data are written. */
    CHECK(chmod(tpath("target.ppm"), 0640) == 0);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("target.ppm"), &img, 0, &diag), UVT_OK);
    CHECK(stat(tpath("target.ppm"), &st) == 0 && (st.st_mode & 07777) == 0640);
    /* A read-only one is refused (root may write anything: not testable
     * as root). */
    if (geteuid() != 0) {
        CHECK(chmod(tpath("target.ppm"), 0444) == 0);
        memset(&diag, 0, sizeof diag);
        CHECK_INT(uvt_image_save_check(tpath("target.ppm"), 6, 5, 3, &diag), UVT_ERR_IO);
        CHECK(strstr(diag.message, "read-only") != NULL);
        CHECK_INT(uvt_image_save(tpath("target.ppm"), &img, 0, &diag), UVT_ERR_IO);
    }

    /* Names of 237 to 255 bytes (NAME_MAX): the temporary name is cut to
     * fit, and no message names it. */
    for (n = 237; n <= 255; n += 18) {
        memset(longname, 'q', n - 4);
        memcpy(longname + n - 4, ".ppm", 5);
        snprintf(path, sizeof path, "%s/%s", tmpdir, longname);
        memset(&diag, 0, sizeof diag);
        CHECK_INT(uvt_image_save_check(path, 6, 5, 3, &diag), UVT_OK);
        CHECK_INT(uvt_image_save(path, &img, 0, &diag), UVT_OK);
        CHECK(stat(path, &st) == 0 && S_ISREG(st.st_mode));
        unlink(path);
    }
    /* A missing folder: the message names the user's path, not a
     * temporary one. */
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save_check(tpath("nope/x.ppm"), 6, 5, 3, &diag), UVT_ERR_IO);
    CHECK_STR(diag.file, tpath("nope/x.ppm"));
    CHECK(strstr(diag.message, ".tmp-") == NULL);
    /* Format limits, known before any pixel: JPEG is at most 65500 a side
     * (only with OpenImageIO; without, the format itself is missing). */
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save_check(tpath("wide.jpg"), 65501, 1, 3, &diag),
              uvt_imageio_has_oiio() ? UVT_ERR_LIMIT : UVT_ERR_UNSUPPORTED);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save_check(tpath("wide.ppm"), 65536, 1, 3, &diag), UVT_OK);
    CHECK_INT(uvt_image_save_check(tpath("bad.ppm"), 0, 1, 3, &diag), UVT_ERR_ARG);

    unlink(tpath("out_fifo.ppm"));
    unlink(tpath("out_null.ppm"));
    rmdir(tpath("out_dir.c"));
    unlink(tpath("link.ppm"));
    unlink(tpath("dangling.ppm"));
    chmod(tpath("target.ppm"), 0644);
    unlink(tpath("target.ppm"));
    uvt_image_free(&img);
    CHECK_INT(count_temp_files(tmpdir), 0);
}

/* With OpenImageIO: NaN and infinite texels in EXR are rejected with their
 * position, as in PFM; a truncated JPEG is an error, not a grey tail. */
static void test_oiio_damaged(void)
{
    uvt_image img, back = {0, 0, 0, NULL};
    uvt_diag diag;
    unsigned char *bytes;
    size_t size;
    int x, y;
    CHECK_INT(uvt_image_new(&img, 3, 2, 3), UVT_OK);
    img.data[(1 * 3 + 2) * 3 + 1] = (float)NAN; /* texel (2, 1), channel 1 */
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_save(tpath("nan.exr"), &img, 0, &diag), UVT_OK);
    memset(&diag, 0, sizeof diag);
    CHECK_FAILS(uvt_image_load(tpath("nan.exr"), 0, &back, &diag), back, diag, UVT_ERR_FORMAT,
                "texel (2, 1) channel 1 is NaN");
    img.data[(1 * 3 + 2) * 3 + 1] = 0.0f;
    img.data[0] = (float)-INFINITY;
    CHECK_INT(uvt_image_save(tpath("inf.exr"), &img, 0, &diag), UVT_OK);
    memset(&diag, 0, sizeof diag);
    CHECK_FAILS(uvt_image_load(tpath("inf.exr"), 0, &back, &diag), back, diag, UVT_ERR_FORMAT,
                "texel (0, 0) channel 0 is infinite");
    uvt_image_free(&img);

    /* A 256 x 256 JPEG of noise-like values, cut in half. */
    CHECK_INT(uvt_image_new(&img, 256, 256, 3), UVT_OK);
    for (y = 0; y < 256; y++)
        for (x = 0; x < 256 * 3; x++)
            img.data[(size_t)y * 768 + (size_t)x] = (float)((x * 37 + y * 91) % 256) / 255.0f;
    CHECK_INT(uvt_image_save(tpath("whole.jpg"), &img, 0, &diag), UVT_OK);
    bytes = slurp(tpath("whole.jpg"), &size);
    CHECK(bytes != NULL && size > 1000);
    if (bytes) write_bytes(tpath("half.jpg"), bytes, size / 2);
    free(bytes);
    memset(&diag, 0, sizeof diag);
    CHECK_INT(uvt_image_load(tpath("whole.jpg"), 0, &back, &diag), UVT_OK);
    uvt_image_free(&back);
    memset(&diag, 0, sizeof diag);
    CHECK_FAILS(uvt_image_load(tpath("half.jpg"), 0, &back, &diag), back, diag, UVT_ERR_FORMAT,
                "damaged or missing data");
    uvt_image_free(&img);
    unlink(tpath("nan.exr"));
    unlink(tpath("inf.exr"));
    unlink(tpath("whole.jpg"));
    unlink(tpath("half.jpg"));
}

int main(void)
{
    double worst_ppm, worst_raw;
    if (!test_tmp_template(tmpdir, sizeof tmpdir, "uvt_test_imageio") || !mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    printf("backend: %s\n", uvt_imageio_backend());

    worst_ppm = check_ppm_F(0);
    worst_raw = check_ppm_F(UVT_IO_RAW);
    printf("PPM 8-bit round trip: worst %.3f (sRGB) and %.3f (raw) of an 8-bit step\n",
           worst_ppm, worst_raw);
    test_raw_vs_srgb();
    test_all_codes();
    test_16bit();
    test_pfm_roundtrip(3);
    test_pfm_roundtrip(1);
    test_pfm_handmade();
    test_channel_mapping();
    test_header_variants();
    test_bad_catalogue();
    test_bad_binary_and_files();
    printf("bad-input catalogue: %d cases\n", catalogue_size);
    test_atomic_save();
    test_non_regular_inputs();
    test_output_destinations();
    if (uvt_imageio_has_oiio()) {
        test_with_oiio();
        test_oiio_damaged();
    } else {
        printf("SKIP OpenImageIO tests: this build has no OpenImageIO\n");
        test_without_oiio();
    }
    CHECK_INT(count_temp_files(tmpdir), 0);
    remove_tree(tmpdir);
    return check_done();
}
