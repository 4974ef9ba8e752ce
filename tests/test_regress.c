/* test_regress.c - hostile input, replayed without libFuzzer (issue 6).
 *
 * 1. Every file in tests/regress/<target>/ (crashers found by fuzzing,
 *    kept once fixed) and tests/fuzz/corpus/<target>/ (the seeds) goes
 *    through the fuzz harness of its target - the same code libFuzzer runs,
 *    included below with its entry point renamed - so plain `make test`
 *    checks them in both precisions. The harnesses abort() when an
 *    invariant breaks (a NaN pixel, an out-of-range face index, a failed
 *    parse that leaves data behind); each file's name is printed first, so
 *    the output of a crashed run ends with the culprit. The parser is also
 *    called directly to check its contract: a status among the documented
 *    ones and, on failure, a non-empty message.
 * 2. A catalogue of bad inputs the unit tests of the readers do not cover,
 *    each with its exact status, line, column and message: lines of a
 *    megabyte, bytes that are not UTF-8, NUL and CR bytes, CR LF line ends.
 *
 * Run from the repository root (make test does), or set UVT_SOURCE_DIR.
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "uvtrace.h"
#include "uvtrace/obj.h"
#include "uvtrace/scene.h"

#define LLVMFuzzerTestOneInput uvt_fuzz_scene
#include "fuzz/fuzz_scene.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput uvt_fuzz_obj
#include "fuzz/fuzz_obj.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput uvt_fuzz_pnm
#include "fuzz/fuzz_pnm.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput uvt_fuzz_cli
#include "fuzz/fuzz_cli.c"
#undef LLVMFuzzerTestOneInput
/* the command-line parsers the CLI harness drives, as the command links
 * them (no I/O but usage messages on stderr and --help on stdout) */
#include "../cli/options.c"
#include "../cli/args.c"

/* ---- 1. Replay --------------------------------------------------------- */

static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL;
    size_t cap = 0, n = 0;
    if (!f) return NULL;
    for (;;) {
        size_t got;
        if (n == cap) {
            unsigned char *q = realloc(buf, cap ? 2 * cap : 4096);
            if (!q) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = q;
            cap = cap ? 2 * cap : 4096;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    fclose(f);
    *len = n;
    return buf;
}

static bool known_status(uvt_status st)
{
    return st == UVT_OK || st == UVT_ERR_FORMAT || st == UVT_ERR_LIMIT || st == UVT_ERR_NOMEM ||
           st == UVT_ERR_UNSUPPORTED;
}

/* The parser's contract on one input, checked outside the harness. */
static void check_contract(const char *target, const unsigned char *data, size_t len)
{
    uvt_diag d;
    uvt_status st;
    memset(&d, 0, sizeof d);
    if (strcmp(target, "scene") == 0) {
        uvt_scene s;
        st = uvt_scene_parse((const char *)data, len, "r.scene", "", UVT_SCENE_NO_FILES, &s, &d);
        uvt_scene_free(&s);
    } else if (strcmp(target, "obj") == 0) {
        uvt_mesh m;
        st = uvt_mesh_parse_obj((const char *)data, len, "r.obj", &m, &d);
        uvt_mesh_free(&m);
    } else if (strcmp(target, "pnm") == 0) {
        uvt_image img;
        st = uvt_image_decode_pnm(data, len, "r.ppm", 0, &img, &d);
        uvt_image_free(&img);
    } else {
        return; /* cli: the harness is the check */
    }
    CHECK(known_status(st));
    if (st != UVT_OK && !check_report_(d.message[0] != '\0', __FILE__, __LINE__, "message set"))
        fprintf(stderr, "    status %d with an empty message\n", (int)st);
}

/* Replays every regular file of dir; returns how many. */
static int replay_dir(const char *root, const char *sub, const char *target,
                      int (*one)(const uint8_t *, size_t))
{
    char dir[4096], path[8192];
    DIR *dp;
    struct dirent *e;
    int n = 0;
    snprintf(dir, sizeof dir, "%s/%s/%s", root, sub, target);
    dp = opendir(dir);
    if (!dp) return -1;
    while ((e = readdir(dp)) != NULL) {
        unsigned char *data;
        size_t len = 0;
        if (e->d_name[0] == '.') continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        data = read_all(path, &len);
        if (!data) continue; /* a folder, or unreadable: not an input */
        printf("replay %s (%lu bytes)\n", path, (unsigned long)len);
        fflush(stdout);
        CHECK_INT(one(data, len), 0);
        check_contract(target, data, len);
        free(data);
        n++;
    }
    closedir(dp);
    return n;
}

static void test_replay(void)
{
    static const struct {
        const char *name;
        int (*one)(const uint8_t *, size_t);
    } targets[] = {{"scene", uvt_fuzz_scene}, {"obj", uvt_fuzz_obj}, {"pnm", uvt_fuzz_pnm},
                   {"cli", uvt_fuzz_cli}};
    const char *root = getenv("UVT_SOURCE_DIR");
    size_t k;
    int total = 0;
    if (!root || !*root) root = ".";
    for (k = 0; k < sizeof targets / sizeof targets[0]; k++) {
        int seeds = replay_dir(root, "tests/fuzz/corpus", targets[k].name, targets[k].one);
        int crashers = replay_dir(root, "tests/regress", targets[k].name, targets[k].one);
        /* Both folders must exist (run from the repository root): a replay
         * that finds nothing would pass without testing anything. */
        if (!check_report_(seeds > 0, __FILE__, __LINE__, "seed corpus found"))
            fprintf(stderr, "    no files in %s/tests/fuzz/corpus/%s\n", root, targets[k].name);
        if (!check_report_(crashers >= 0, __FILE__, __LINE__, "regress folder found"))
            fprintf(stderr, "    no folder %s/tests/regress/%s\n", root, targets[k].name);
        total += (seeds > 0 ? seeds : 0) + (crashers > 0 ? crashers : 0);
    }
    printf("replayed %d inputs\n", total);
}

/* ---- 2. The catalogue ---------------------------------------------------- */

typedef struct bad_case {
    const char *label;
    const char *text; /* may hold NUL bytes: len is explicit */
    size_t len;
    uvt_status status;
    int line, column;
    const char *message; /* the exact message; NULL for a success */
} bad_case;

#define BAD(label, lit, st, line, col, msg) {label, lit, sizeof lit - 1, st, line, col, msg}
#define CAM "camera eye 0 0 5 look_at 0 0 0\n"

static const bad_case scene_cases[] = {
    BAD("Latin-1 e-acute in a comment", CAM "# caf\xe9\n", UVT_ERR_FORMAT, 2, 6,
        "invalid UTF-8 byte 0xe9 (save the file as UTF-8)"),
    BAD("overlong NUL C0 80", CAM "# \xc0\x80\n", UVT_ERR_FORMAT, 2, 3,
        "invalid UTF-8 byte 0xc0 (save the file as UTF-8)"),
    BAD("UTF-16 surrogate ED A0 80", CAM "# \xed\xa0\x80\n", UVT_ERR_FORMAT, 2, 3,
        "invalid UTF-8 byte 0xed (save the file as UTF-8)"),
    BAD("above U+10FFFF", CAM "# \xf4\x90\x80\x80\n", UVT_ERR_FORMAT, 2, 3,
        "invalid UTF-8 byte 0xf4 (save the file as UTF-8)"),
    BAD("sequence cut by the end of file", CAM "# \xe2\x82", UVT_ERR_FORMAT, 2, 3,
        "invalid UTF-8 byte 0xe2 (save the file as UTF-8)"),
    BAD("sequence cut by the end of line", CAM "# \xe2\x82\nbackground 0 0 0\n", UVT_ERR_FORMAT, 2,
        3, "invalid UTF-8 byte 0xe2 (save the file as UTF-8)"),
    BAD("a lone continuation byte", CAM "sphere\x80\n", UVT_ERR_FORMAT, 2, 7,
        "invalid UTF-8 byte 0x80 (save the file as UTF-8)"),
    BAD("NUL byte", CAM "#\0\n", UVT_ERR_FORMAT, 2, 2,
        "control character 0x00 (is this a binary file?)"),
    BAD("DEL byte", CAM "#\x7f\n", UVT_ERR_FORMAT, 2, 2,
        "control character 0x7f (is this a binary file?)"),
    BAD("old Mac line ends (CR only)", "camera eye 0 0 5 look_at 0 0 0\rbackground 1 1 1\r",
        UVT_ERR_FORMAT, 1, 31, "control character 0x0d (is this a binary file?)"),
    BAD("CR LF: the error's column ignores the CR", CAM "background 1 1\r\n", UVT_ERR_FORMAT, 2, 1,
        "expected 3 numbers after 'background', got 2"),
    BAD("CR LF: blank lines", "camera eye 0 0 5 look_at 0 0 0\r\n\r\n\r\n", UVT_OK, 0, 0, NULL),
    BAD("CR CR LF: the first CR is a control character", CAM "background 1 1 1\r\r\n",
        UVT_ERR_FORMAT, 2, 17, "control character 0x0d (is this a binary file?)"),
    BAD("valid UTF-8 in comments and strings",
        CAM "# caf\xc3\xa9 \xf0\x9f\x98\x80\ntexture t \"caf\xc3\xa9.ppm\"\n", UVT_OK, 0, 0, NULL),
    BAD("PNG signature as a scene", "\x89PNG\r\n\x1a\n", UVT_ERR_FORMAT, 1, 1,
        "invalid UTF-8 byte 0x89 (save the file as UTF-8)"),
    BAD("UTF-16LE scene", "\xff\xfe" "c\0a\0m\0", UVT_ERR_FORMAT, 1, 1,
        "the file is UTF-16LE text; save it as UTF-8"),
};

static const bad_case obj_cases[] = {
    BAD("NUL inside a number", "v 1 2 3\nv 1 2\0 3\n", UVT_ERR_FORMAT, 2, 6,
        "control character 0x00 (binary data?)"),
    BAD("old Mac line ends (CR only)", "v 1 2 3\rv 1 2 3\r", UVT_ERR_FORMAT, 1, 8,
        "control character 0x0d (binary data?)"),
    BAD("CR LF: the error's column ignores the CR", "v 1 2 3\r\nv 1 2\r\n", UVT_ERR_FORMAT, 2, 1,
        "expected 3 numbers after 'v', got 2"),
    /* OBJ comments and names are not text the reader interprets: any byte
     * but NUL and control characters is accepted there (Latin-1 exports). */
    BAD("Latin-1 in a comment", "v 1 2 3\n# caf\xe9\n", UVT_OK, 0, 0, NULL),
    BAD("Latin-1 in a group name", "v 1 2 3\ng caf\xe9\n", UVT_OK, 0, 0, NULL),
    BAD("UTF-16LE with a byte-order mark", "\xff\xfev\0 \0\x31\0", UVT_ERR_FORMAT, 1, 1,
        "the file is UTF-16LE text; save it as UTF-8 (or ASCII)"),
    BAD("UTF-16BE without one", "\0v\0 \0\x31\0 \0\x32", UVT_ERR_FORMAT, 1, 1,
        "the file is UTF-16BE text; save it as UTF-8 (or ASCII)"),
    BAD("a continued face, error on its second line", "v 1 2 3\nf 1 \\\n 1 7\n", UVT_ERR_FORMAT, 3,
        4, "vertex index 7 is out of range (1 defined so far)"),
    BAD("a continued line followed by a bad one", "v 1 \\\n2 3\nv 1\n", UVT_ERR_FORMAT, 3, 1,
        "expected 3 numbers after 'v', got 1"),
    BAD("a comment's trailing backslash", "# C:\\obj\\\nv 1 2\n", UVT_ERR_FORMAT, 2, 1,
        "expected 3 numbers after 'v', got 2"),
};

static const bad_case mtl_cases[] = {
    BAD("NUL inside a colour", "newmtl a\nKd 1 1\0 1\n", UVT_ERR_FORMAT, 2, 7,
        "control character 0x00 (binary data?)"),
    BAD("UTF-16LE MTL", "\xff\xfen\0e\0w\0", UVT_ERR_FORMAT, 1, 1,
        "the file is UTF-16LE text; save it as UTF-8 (or ASCII)"),
    BAD("CR LF: the error's column ignores the CR", "newmtl a\r\nNs\r\n", UVT_ERR_FORMAT, 2, 1,
        "expected 1 number after 'Ns', got 0"),
    BAD("a texture option uvtrace does not apply", "newmtl a\nmap_Kd -o 0.5 0.5 t.png\n",
        UVT_ERR_FORMAT, 2, 8, "map_Kd option '-o' is not supported (only -clamp on|off)"),
    BAD("Latin-1 in a comment, PBR extensions", "# caf\xe9\nnewmtl a\nPr 0.5\nmap_Pr r.png\n", UVT_OK,
        0, 0, NULL),
};

static const bad_case pnm_cases[] = {
    BAD("NUL in the header", "P5\n1\0 1 255\n\x10", UVT_ERR_FORMAT, 2, 2,
        "expected whitespace after the width, found byte 0x00"),
    BAD("Latin-1 in a comment", "P5\n# caf\xe9\n1 1 255\n\x10", UVT_OK, 0, 0, NULL),
    BAD("CR LF in the header, CR after maxval", "P5\r\n1 1\r\n255\r\x10", UVT_OK, 0, 0, NULL),
};

static void check_case(const char *what, const bad_case *c, uvt_status st, const uvt_diag *d)
{
    bool ok = st == c->status;
    if (c->message)
        ok = ok && d->line == c->line && d->column == c->column && strcmp(d->message, c->message) == 0;
    if (!check_report_(ok, __FILE__, __LINE__, c->label))
        fprintf(stderr, "    %s: got status %d %d:%d \"%s\", expected %d %d:%d \"%s\"\n", what,
                (int)st, d->line, d->column, d->message, (int)c->status, c->line, c->column,
                c->message ? c->message : "");
}

static void test_catalogue(void)
{
    size_t k;
    for (k = 0; k < sizeof scene_cases / sizeof scene_cases[0]; k++) {
        uvt_scene s;
        uvt_diag d;
        uvt_status st;
        memset(&d, 0, sizeof d);
        st = uvt_scene_parse(scene_cases[k].text, scene_cases[k].len, "t.scene", "",
                             UVT_SCENE_NO_FILES, &s, &d);
        check_case("scene", &scene_cases[k], st, &d);
        if (st == UVT_OK) CHECK(strcmp(d.file, "t.scene") != 0 || d.message[0] == '\0');
        uvt_scene_free(&s);
    }
    for (k = 0; k < sizeof obj_cases / sizeof obj_cases[0]; k++) {
        uvt_mesh m;
        uvt_diag d;
        uvt_status st;
        memset(&d, 0, sizeof d);
        st = uvt_mesh_parse_obj(obj_cases[k].text, obj_cases[k].len, "t.obj", &m, &d);
        check_case("obj", &obj_cases[k], st, &d);
        if (st == UVT_OK) CHECK_INT(m.n_positions, 1);
        uvt_mesh_free(&m);
    }
    for (k = 0; k < sizeof mtl_cases / sizeof mtl_cases[0]; k++) {
        uvt_mtl mt;
        uvt_diag d;
        uvt_status st;
        memset(&d, 0, sizeof d);
        st = uvt_mtl_parse(mtl_cases[k].text, mtl_cases[k].len, "t.mtl", "", &mt, &d);
        check_case("mtl", &mtl_cases[k], st, &d);
        if (st == UVT_OK) CHECK_INT(mt.n, 1);
        uvt_mtl_free(&mt);
    }
    for (k = 0; k < sizeof pnm_cases / sizeof pnm_cases[0]; k++) {
        uvt_image img;
        uvt_diag d;
        uvt_status st;
        memset(&d, 0, sizeof d);
        st = uvt_image_decode_pnm(pnm_cases[k].text, pnm_cases[k].len, "t.ppm", UVT_IO_RAW, &img,
                                  &d);
        check_case("pnm", &pnm_cases[k], st, &d);
        if (st == UVT_OK) {
            /* one gray texel, code 0x10 = 16 of 255, raw */
            CHECK(img.width == 1 && img.height == 1 && img.channels == 1);
            if (img.data) CHECK_NEAR(img.data[0], 16.0 / 255.0, 1e-7);
        }
        uvt_image_free(&img);
    }
}

/* A line of a megabyte: rejected by the text readers with the documented
 * limit (scene.h, obj.h: 65536 bytes) at column 65537, the first byte past
 * it, before the line is tokenized; a megabyte comment in a PNM header is
 * fine (Netpbm has no comment limit and nothing is allocated for it). */
static void test_megabyte_lines(void)
{
    const size_t mb = (size_t)1 << 20;
    char *big = malloc(mb + 64);
    uvt_diag d;
    uvt_status st;
    if (!check_report_(big != NULL, __FILE__, __LINE__, "malloc")) return;

    {
        uvt_scene s;
        memcpy(big, CAM "#", 32);
        memset(big + 32, 'x', mb);
        memcpy(big + 32 + mb, "\r\n", 2);
        memset(&d, 0, sizeof d);
        st = uvt_scene_parse(big, 34 + mb, "t.scene", "", UVT_SCENE_NO_FILES, &s, &d);
        CHECK_INT(st, UVT_ERR_LIMIT);
        CHECK_INT(d.line, 2);
        CHECK_INT(d.column, UVT_SCENE_MAX_LINE + 1);
        CHECK_STR(d.message, "line is longer than 65536 bytes");
        CHECK(s.n_spheres == 0 && s.n_lights == 0);
        uvt_scene_free(&s);
        /* without any line end at all */
        memset(&d, 0, sizeof d);
        st = uvt_scene_parse(big + 31, mb + 1, "t.scene", "", UVT_SCENE_NO_FILES, &s, &d);
        CHECK_INT(st, UVT_ERR_LIMIT);
        CHECK_INT(d.line, 1);
        uvt_scene_free(&s);
    }
    {
        uvt_mesh m;
        memcpy(big, "v 1 2 3\n#", 9);
        memset(big + 9, 'x', mb);
        big[9 + mb] = '\n';
        memset(&d, 0, sizeof d);
        st = uvt_mesh_parse_obj(big, 10 + mb, "t.obj", &m, &d);
        CHECK_INT(st, UVT_ERR_LIMIT);
        CHECK_INT(d.line, 2);
        CHECK_INT(d.column, UVT_OBJ_MAX_LINE + 1);
        CHECK_STR(d.message, "line is longer than 65536 bytes");
        CHECK(m.positions == NULL && m.n_positions == 0);
        uvt_mesh_free(&m);
    }
    {
        uvt_image img;
        memcpy(big, "P5\n#", 4);
        memset(big + 4, 'x', mb);
        memcpy(big + 4 + mb, "\n1 1 255\n\x10", 10);
        memset(&d, 0, sizeof d);
        st = uvt_image_decode_pnm(big, 14 + mb, "t.pgm", UVT_IO_RAW, &img, &d);
        CHECK_INT(st, UVT_OK);
        CHECK(img.width == 1 && img.height == 1);
        uvt_image_free(&img);
    }
    free(big);
}

int main(void)
{
    test_catalogue();
    test_megabyte_lines();
    test_replay();
    return check_done();
}
