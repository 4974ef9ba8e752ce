/* test_obj.c - the OBJ reader: every face form, relative indices, ear
 * clipping of polygons against an exact point-in-polygon count, quads kept
 * as quads, line endings, every error with its
 * status, line, column and message, and the two Spot meshes checked against
 * an independent count of their lines; uvt_mesh_compute_normals on a flat
 * grid, a cube, a tessellated sphere, a skew quad and degenerate faces,
 * against closed forms and binary128 references.
 *
 * Expected columns are found by searching the offending token in the test
 * text itself, never copied from the reader's output.
 */
#include <float.h>
#include <sys/stat.h>
#include <unistd.h>
#include <quadmath.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "testutil.h"
#include "uvtrace/obj.h"
#include "uvtrace/render.h"
#include "uvtrace/triangle.h"

static uvt_status parse(const char *text, uvt_mesh *m, uvt_diag *d)
{
    memset(d, 0, sizeof *d);
    return uvt_mesh_parse_obj(text, strlen(text), "t.obj", m, d);
}


static void check_face(const uvt_face *f, int n, int v0, int v1, int v2, int v3, int t0, int t1,
                       int t2, int t3, int n0, int n1, int n2, int n3)
{
    CHECK_INT(f->n, n);
    CHECK_INT(f->v[0], v0);
    CHECK_INT(f->v[1], v1);
    CHECK_INT(f->v[2], v2);
    CHECK_INT(f->v[3], v3);
    CHECK_INT(f->vt[0], t0);
    CHECK_INT(f->vt[1], t1);
    CHECK_INT(f->vt[2], t2);
    CHECK_INT(f->vt[3], t3);
    CHECK_INT(f->vn[0], n0);
    CHECK_INT(f->vn[1], n1);
    CHECK_INT(f->vn[2], n2);
    CHECK_INT(f->vn[3], n3);
}

static void test_forms(void)
{
    uvt_mesh m;
    uvt_diag d;
    const char *text = "# four vertices, two uvs, one normal\n"
                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                       "vt 0.5\nvt 0.25 0.75 1\n"
                       "vn 0 0 2\n"
                       "f 1 2 3\n"
                       "f 1/1 2/2 3/1\n"
                       "f 1//1 3//1 4//1\n"
                       "f 1/2/1 2/1/1 3/2/1 4/1/1\n";
    CHECK_INT(parse(text, &m, &d), UVT_OK);
    CHECK_INT(m.n_positions, 4);
    CHECK_INT(m.n_uvs, 2);
    CHECK_INT(m.n_normals, 1);
    CHECK_INT(m.n_faces, 4);
    CHECK_INT(m.material, -1);
    if (m.n_faces == 4 && m.n_uvs == 2 && m.n_positions == 4 && m.n_normals == 1) {
        CHECK(m.positions[2].x == 1 && m.positions[2].y == 1 && m.positions[2].z == 0);
        CHECK(m.uvs[0].x == UVT_R(0.5) && m.uvs[0].y == 0); /* "vt u": v = 0 */
        CHECK(m.uvs[1].x == UVT_R(0.25) && m.uvs[1].y == UVT_R(0.75)); /* w ignored */
        CHECK(m.normals[0].z == 2); /* kept as given, not normalized */
        check_face(&m.faces[0], 3, 0, 1, 2, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        check_face(&m.faces[1], 3, 0, 1, 2, -1, 0, 1, 0, -1, -1, -1, -1, -1);
        check_face(&m.faces[2], 3, 0, 2, 3, -1, -1, -1, -1, -1, 0, 0, 0, -1);
        check_face(&m.faces[3], 4, 0, 1, 2, 3, 1, 0, 1, 0, 0, 0, 0, 0);
    }
    uvt_mesh_free(&m);
    CHECK(m.positions == NULL && m.faces == NULL && m.n_faces == 0 && m.n_positions == 0);
    uvt_mesh_free(&m); /* twice is harmless */
    uvt_mesh_free(NULL);
}

static void test_relative_and_fan(void)
{
    uvt_mesh m;
    uvt_diag d;
    /* Relative indices count from the elements defined so far: the face
     * after 3 vertices sees -1 = vertex 3, the one after 5 sees -1 = 5. */
    const char *rel = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                      "v 5 5 5\nv 6 6 6\nvt 0 0\nvt 1 0\nvt 1 1\n"
                      "f -1/-3 -2/-2 1/-1\n";
    const char *penta = "v 1 0 0\nv 0.309 0.951 0\nv -0.809 0.588 0\nv -0.809 -0.588 0\n"
                        "v 0.309 -0.951 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                        "f 1/1 2/2 3/3 4/4 5/5\n"
                        "f 1 2 3 4 5 1 2\n";
    CHECK_INT(parse(rel, &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 2);
    if (m.n_faces == 2) {
        check_face(&m.faces[0], 3, 0, 1, 2, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        check_face(&m.faces[1], 3, 4, 3, 0, -1, 0, 1, 2, -1, -1, -1, -1, -1);
    }
    uvt_mesh_free(&m);

    /* A pentagon becomes the fan (1 2 3) (1 3 4) (1 4 5); a heptagon with
     * repeated corners the 5 triangles of its fan, degenerate ones kept. */
    CHECK_INT(parse(penta, &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 3 + 5);
    if (m.n_faces == 8) {
        check_face(&m.faces[0], 3, 0, 1, 2, -1, 0, 1, 2, -1, -1, -1, -1, -1);
        check_face(&m.faces[1], 3, 0, 2, 3, -1, 0, 2, 3, -1, -1, -1, -1, -1);
        check_face(&m.faces[2], 3, 0, 3, 4, -1, 0, 3, 4, -1, -1, -1, -1, -1);
        check_face(&m.faces[7], 3, 0, 0, 1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    }
    uvt_mesh_free(&m);
}

/* The same mesh written with LF, CR LF, no final newline, a byte-order
 * mark, tabs, comments and statements that are ignored. */
static void test_layout(void)
{
    static const char *const texts[] = {
        "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/1 4/2\n",
        "v 0 0 0\r\nv 2 0 0\r\nv 2 2 0\r\nv 0 2 0\r\nvt 0 0\r\nvt 1 1\r\nf 1/1 2/2 3/1 4/2\r\n",
        "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/1 4/2",
        "v 0 0 0\r\nv 2 0 0\r\nv 2 2 0\r\nv 0 2 0\r\nvt 0 0\r\nvt 1 1\r\nf 1/1 2/2 3/1 4/2",
        "\xEF\xBB\xBFv 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nvt 0 0\nvt 1 1\nf 1/1 2/2 3/1 4/2\n",
        "# Blender export\nmtllib a.mtl\no Plane\n\n  \t\nv\t0 0 0\n  v 2 0 0   # right\n"
        "v 2.0 2e0 0.0 1\nv 0 2 0 0.5 0.5 0.5\ng grp\nusemtl mat\ns off\nvt 0 0\nvt 1 1 0\n"
        "l 1 2\np 1\nvp 0.5\nvendor_ext 1 2 3\nf\t1/1 2/2\t3/1  4/2 # quad\n#end",
    };
    size_t i;
    for (i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        uvt_mesh m;
        uvt_diag d;
        uvt_status st = parse(texts[i], &m, &d);
        CHECK_INT(st, UVT_OK);
        if (st) fprintf(stderr, "    text %lu: %d:%d: %s\n", (unsigned long)i, d.line, d.column, d.message);
        CHECK_INT(m.n_positions, 4);
        CHECK_INT(m.n_uvs, 2);
        CHECK_INT(m.n_faces, 1);
        if (m.n_faces == 1 && m.n_positions == 4 && m.n_uvs == 2) {
            check_face(&m.faces[0], 4, 0, 1, 2, 3, 0, 1, 0, 1, -1, -1, -1, -1);
            CHECK(m.positions[2].x == 2 && m.positions[2].y == 2 && m.positions[3].y == 2);
            CHECK(m.uvs[1].x == 1 && m.uvs[1].y == 1);
        }
        uvt_mesh_free(&m);
    }
}

static void test_numbers(void)
{
    uvt_mesh m;
    uvt_diag d;
    CHECK_INT(parse("v 1e-3 .5 -0\nv +2. 1E+2 -7.25e1\nv 0.1 1e-999 3\n", &m, &d), UVT_OK);
    if (m.n_positions == 3) {
        CHECK_NEAR(m.positions[0].x, 0.001, 0.001 * UVT_REAL_EPSILON);
        CHECK(m.positions[0].y == UVT_R(0.5));
        CHECK(m.positions[0].z == 0);
        CHECK(m.positions[1].x == 2 && m.positions[1].y == 100 && m.positions[1].z == UVT_R(-72.5));
        CHECK_NEAR(m.positions[2].x, 0.1, 0.1 * UVT_REAL_EPSILON);
        CHECK(m.positions[2].y == 0); /* underflow becomes 0 */
    }
    uvt_mesh_free(&m);
    /* 1e39 fits a double but not a float. */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    CHECK_INT(parse("v 1e39 0 0\n", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "out of range") != NULL);
    CHECK_INT(parse("v 3.4e38 0 0\n", &m, &d), UVT_OK);
#else
    CHECK_INT(parse("v 1e39 0 0\n", &m, &d), UVT_OK);
    uvt_mesh_free(&m);
    CHECK_INT(parse("v 1e309 0 0\n", &m, &d), UVT_ERR_FORMAT);
#endif
    uvt_mesh_free(&m);
    CHECK_INT(parse("", &m, &d), UVT_OK);
    CHECK_INT(m.n_positions + m.n_faces, 0);
    uvt_mesh_free(&m);
}

typedef struct bad_case {
    const char *text;
    uvt_status status;
    int line;
    const char *needle; /* the offending token, searched in that line */
    int col;            /* used when needle is NULL */
    const char *message;
} bad_case;

#define TRI "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

static const bad_case bad_cases[] = {
    {TRI "f 0 1 2\n", UVT_ERR_FORMAT, 4, "0", 0, "index 0 is not valid"},
    {TRI "f 1 2 4\n", UVT_ERR_FORMAT, 4, "4", 0, "vertex index 4 is out of range (3 defined so far)"},
    {"f 1 2 3\n" TRI, UVT_ERR_FORMAT, 1, "1", 0, "vertex index 1 is out of range (0 defined so far)"},
    {TRI "f 1 2 3 -4\n", UVT_ERR_FORMAT, 4, "-4", 0, "vertex index -4 is out of range"},
    {TRI "f 1 2 99999999999999999999\n", UVT_ERR_FORMAT, 4, "999", 0,
     "vertex index 99999999999999999999 is out of range"},
    {TRI "f 1 2 -9999999999999999999999999999\n", UVT_ERR_FORMAT, 4, "-999", 0,
     "vertex index -99999999999999999999999... is out of range"},
    {TRI "vt 0 0\nf 1/1 2/2 3/1\n", UVT_ERR_FORMAT, 5, NULL, 9,
     "texture coordinate index 2 is out of range (1 defined so far)"},
    {TRI "vn 0 0 1\nf 1//1 2//1 3//2\n", UVT_ERR_FORMAT, 5, NULL, 16, "normal index 2 is out of range"},
    {TRI "vt 0 0\nf 1/1 2 3/1\n", UVT_ERR_FORMAT, 5, "2", 0,
     "face mixes corners with and without texture coordinates"},
    {TRI "vn 0 0 1\nf 1//1 2//1 3\n", UVT_ERR_FORMAT, 5, "3", 0,
     "face mixes corners with and without normals"},
    {TRI "f 1 2\n", UVT_ERR_FORMAT, 4, "f", 0, "a face needs at least 3 corners, got 2"},
    {TRI "f\n", UVT_ERR_FORMAT, 4, "f", 0, "at least 3 corners, got 0"},
    {TRI "f 1/ 2 3\n", UVT_ERR_FORMAT, 4, "1/", 0, "malformed face corner '1/'"},
    {TRI "f 1//  2// 3//\n", UVT_ERR_FORMAT, 4, "1//", 0, "malformed face corner"},
    {TRI "f 1/1/1/1 2 3\n", UVT_ERR_FORMAT, 4, "1/1/1/1", 0, "malformed face corner"},
    {TRI "f 1.5 2 3\n", UVT_ERR_FORMAT, 4, "1.5", 0, "malformed face corner '1.5'"},
    {TRI "f a b c\n", UVT_ERR_FORMAT, 4, "a", 0, "malformed face corner 'a'"},
    {"v 1.0abc 0 0\n", UVT_ERR_FORMAT, 1, "1.0abc", 0, "malformed number '1.0abc'"},
    {"v 0x10 0 0\n", UVT_ERR_FORMAT, 1, "0x10", 0, "malformed number '0x10'"},
    {"v 1,5 0 0\n", UVT_ERR_FORMAT, 1, "1,5", 0, "malformed number"},
    {"v 1e 0 0\n", UVT_ERR_FORMAT, 1, "1e", 0, "malformed number"},
    {"v . 0 0\n", UVT_ERR_FORMAT, 1, ".", 0, "malformed number"},
    {"v nan 0 0\n", UVT_ERR_FORMAT, 1, "nan", 0, "'nan' is not a finite number"},
    {"v 0 -INF 0\n", UVT_ERR_FORMAT, 1, "-INF", 0, "not a finite number"},
    {"v 0 0 1e999\n", UVT_ERR_FORMAT, 1, "1e999", 0, "number '1e999' is out of range"},
    {"v 1 2\n", UVT_ERR_FORMAT, 1, "v", 0, "expected 3 numbers after 'v', got 2"},
    {"v 1 2 3 4 5\n", UVT_ERR_FORMAT, 1, "v", 0, "'v' takes 3, 4 or 6 numbers, got 5"},
    {"v 1 2 3 4 5 6 7\n", UVT_ERR_FORMAT, 1, "7", 0, "too many numbers after 'v'"},
    {"vt\n", UVT_ERR_FORMAT, 1, "vt", 0, "expected 1 number after 'vt', got 0"},
    {"vt 1 2 3 4\n", UVT_ERR_FORMAT, 1, "4", 0, "too many numbers after 'vt'"},
    {"vn 0 1\n", UVT_ERR_FORMAT, 1, "vn", 0, "expected 3 numbers after 'vn', got 2"},
    {"vn 0 1 0 0\n", UVT_ERR_FORMAT, 1, NULL, 10, "too many numbers after 'vn'"},
    {"\x89PNG\r\n\x1a\n", UVT_ERR_FORMAT, 1, NULL, 1, "byte 0x89 where an OBJ keyword was expected"},
    {"v 0 0 0\nv\xC3\xA9 1 2 3\n", UVT_ERR_FORMAT, 2, NULL, 2, "byte 0xc3"},
    {"v 0 0 0\nv 1 2 3\rv 4 5 6\n", UVT_ERR_FORMAT, 2, NULL, 8, "control character 0x0d"},
    {"# ok\n# \x01\n", UVT_ERR_FORMAT, 2, NULL, 3, "control character 0x01"},
    {TRI "f 1 2 3\r\n\r\nf 1 2 5\r\n", UVT_ERR_FORMAT, 6, "5", 0, "vertex index 5"},
};

static void test_errors(void)
{
    size_t i;
    for (i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case *c = &bad_cases[i];
        uvt_mesh m;
        uvt_diag d;
        int col = c->col;
        uvt_status st;
        if (c->needle) col = test_column_of(c->text, c->line, c->needle);
        st = parse(c->text, &m, &d);
        CHECK_INT(st, c->status);
        CHECK_INT(d.line, c->line);
        CHECK_INT(d.column, col);
        CHECK_STR(d.file, "t.obj");
        CHECK(strstr(d.message, c->message) != NULL);
        if (st != c->status || d.line != c->line || d.column != col || !strstr(d.message, c->message))
            fprintf(stderr, "    case %lu: got %d at %d:%d \"%s\", expected \"%s\"\n",
                    (unsigned long)i, (int)st, d.line, d.column, d.message, c->message);
        /* On failure the mesh is empty. */
        CHECK(m.positions == NULL && m.uvs == NULL && m.normals == NULL && m.faces == NULL);
        CHECK(m.n_positions == 0 && m.n_faces == 0 && m.material == -1);
    }
}

static void test_limits(void)
{
    size_t n = UVT_OBJ_MAX_LINE + 10, i;
    char *text = malloc(n + 32);
    uvt_mesh m;
    uvt_diag d;
    if (!text) return;
    /* A comment line of exactly the limit is fine, one byte more is not. */
    text[0] = '#';
    for (i = 1; i < (size_t)UVT_OBJ_MAX_LINE; i++) text[i] = 'a';
    memcpy(text + UVT_OBJ_MAX_LINE, "\r\nv 1 2 3\n", 11);
    CHECK_INT(uvt_mesh_parse_obj(text, strlen(text), "t.obj", &m, &d), UVT_OK);
    CHECK_INT(m.n_positions, 1);
    uvt_mesh_free(&m);
    memcpy(text + UVT_OBJ_MAX_LINE, "a\nv 1 2 3\n", 11);
    CHECK_INT(uvt_mesh_parse_obj(text, strlen(text), "t.obj", &m, &d), UVT_ERR_LIMIT);
    CHECK_INT(d.line, 1);
    CHECK_INT(d.column, UVT_OBJ_MAX_LINE + 1);
    CHECK(strstr(d.message, "longer than 65536") != NULL);
    free(text);
    /* A NUL byte inside the text (so it is passed with an explicit length). */
    CHECK_INT(uvt_mesh_parse_obj("v 1 2 3\0\n", 9, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK_INT(d.column, 8);
    CHECK(strstr(d.message, "0x00") != NULL);
    /* Arguments. */
    CHECK_INT(uvt_mesh_parse_obj(NULL, 5, "t.obj", &m, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_mesh_parse_obj("v 1 2 3", 7, NULL, NULL, &d), UVT_ERR_ARG);
    CHECK_INT(uvt_mesh_parse_obj("v 1 2", 5, NULL, &m, &d), UVT_ERR_FORMAT);
    CHECK_STR(d.file, "<obj>");
    CHECK_INT(uvt_mesh_parse_obj("v 1 2", 5, NULL, &m, NULL), UVT_ERR_FORMAT); /* diag optional */
    CHECK_INT(uvt_mesh_load_obj("/nonexistent/dir/x.obj", &m, &d), UVT_ERR_IO);
    CHECK_STR(d.file, "/nonexistent/dir/x.obj");
    CHECK_INT(d.line, 0);
    CHECK(strstr(d.message, "No such file") != NULL);
    CHECK_INT(uvt_mesh_load_obj(NULL, &m, &d), UVT_ERR_ARG);
}

/* ---- Spot, against an independent reading of the file ---------------- */

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) buf[n] = '\0', *len = (size_t)n;
    return buf;
}

static void test_spot_file(const char *dir, const char *file, int corners)
{
    char path[1024];
    size_t len = 0, nf = 0, nv = 0, nvt = 0, i, bad_index = 0, bad_uv = 0, no_uv = 0, bad_n = 0;
    size_t outside = 0, far = 0;
    char *text, *s;
    int fv[4] = {0, 0, 0, 0}, ft[4] = {0, 0, 0, 0}, k;
    double v1[3] = {0, 0, 0};
    uvt_mesh m;
    uvt_diag d;
    uvt_status st;
    clock_t t0;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    text = read_all(path, &len);
    if (!text) {
        printf("SKIP %s: cannot read\n", path);
        return;
    }
    /* Count the statements line by line; remember the first face and the
     * first vertex, read with sscanf. */
    for (s = text; *s; s = strchr(s, '\n') ? strchr(s, '\n') + 1 : s + strlen(s)) {
        if (s[0] == 'f' && s[1] == ' ') {
            if (nf == 0) {
                if (corners == 3)
                    sscanf(s, "f %d/%d %d/%d %d/%d", &fv[0], &ft[0], &fv[1], &ft[1], &fv[2], &ft[2]);
                else
                    sscanf(s, "f %d/%d %d/%d %d/%d %d/%d", &fv[0], &ft[0], &fv[1], &ft[1], &fv[2],
                           &ft[2], &fv[3], &ft[3]);
            }
            nf++;
        } else if (s[0] == 'v' && s[1] == ' ') {
            if (nv == 0) sscanf(s, "v %lf %lf %lf", &v1[0], &v1[1], &v1[2]);
            nv++;
        } else if (s[0] == 'v' && s[1] == 't' && s[2] == ' ') {
            double u = 0, v = 0;
            if (sscanf(s, "vt %lf %lf", &u, &v) == 2 && !(u >= 0 && u <= 1 && v >= 0 && v <= 1))
                outside++;
            nvt++;
        }
    }
    t0 = clock();
    st = uvt_mesh_load_obj(path, &m, &d);
    printf("%s: %lu faces, %lu vertices, %lu uvs in %.2f ms\n", file, (unsigned long)m.n_faces,
           (unsigned long)m.n_positions, (unsigned long)m.n_uvs,
           1000.0 * (double)(clock() - t0) / CLOCKS_PER_SEC);
    CHECK_INT(st, UVT_OK);
    CHECK_INT(m.n_faces, nf);
    CHECK_INT(m.n_positions, nv);
    CHECK_INT(m.n_uvs, nvt);
    CHECK_INT(m.n_normals, 0);
    for (i = 0; i < m.n_faces; i++) {
        const uvt_face *f = &m.faces[i];
        if (f->n != corners) bad_n++;
        if (f->vt[0] < 0) no_uv++;
        for (k = 0; k < f->n; k++) {
            if (f->v[k] < 0 || (size_t)f->v[k] >= m.n_positions) bad_index++;
            if (f->vt[k] < 0 || (size_t)f->vt[k] >= m.n_uvs) bad_index++;
        }
    }
    /* Spot's uvs lie in [0, 1] up to a few that overshoot slightly (4 in
     * each file, down to u = -0.052 and up to v = 1.00065): the loader must
     * find exactly the ones sscanf finds, and none far outside. */
    for (i = 0; i < m.n_uvs; i++) {
        uvt_vec2 t = m.uvs[i];
        if (!(t.x >= 0 && t.x <= 1 && t.y >= 0 && t.y <= 1)) bad_uv++;
        if (!(t.x >= -0.1 && t.x <= 1.1 && t.y >= -0.1 && t.y <= 1.1)) far++;
    }
    printf("%s: %lu uvs outside [0, 1] (sscanf finds %lu)\n", file, (unsigned long)bad_uv,
           (unsigned long)outside);
    CHECK_INT(bad_n, 0);
    CHECK_INT(no_uv, 0);
    CHECK_INT(bad_index, 0);
    CHECK_INT(bad_uv, outside);
    CHECK_INT(far, 0);
    if (m.n_faces > 0) {
        for (k = 0; k < corners; k++) {
            CHECK_INT(m.faces[0].v[k], fv[k] - 1);
            CHECK_INT(m.faces[0].vt[k], ft[k] - 1);
        }
    }
    if (m.n_positions > 0) {
        CHECK_NEAR(m.positions[0].x, v1[0], 1e-6 * UVT_REAL_EPSILON / DBL_EPSILON + 1e-15);
        CHECK_NEAR(m.positions[0].y, v1[1], 1e-6 * UVT_REAL_EPSILON / DBL_EPSILON + 1e-15);
        CHECK_NEAR(m.positions[0].z, v1[2], 1e-6 * UVT_REAL_EPSILON / DBL_EPSILON + 1e-15);
    }
    /* Smooth normals: Spot is a closed surface with consistently
     * counter-clockwise faces and no fold sharper than 90 degrees, so at
     * every corner the vertex normal must lie on the front of the face. */
    if (st == UVT_OK) {
        size_t back = 0, not_unit = 0;
        double worst = 0;
        CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
        CHECK_INT(m.n_normals, m.n_positions);
        for (i = 0; i < m.n_normals; i++) {
            double e = fabs((double)uvt_v3_length(m.normals[i]) - 1);
            if (e > worst) worst = e;
            if (e > 4 * UVT_REAL_EPSILON) not_unit++;
        }
        for (i = 0; i < m.n_faces; i++) {
            const uvt_face *f = &m.faces[i];
            const uvt_vec3 *P = m.positions;
            uvt_vec3 g = f->n == 3 ? uvt_v3_cross(uvt_v3_sub(P[f->v[1]], P[f->v[0]]),
                                                  uvt_v3_sub(P[f->v[2]], P[f->v[0]]))
                                   : uvt_v3_cross(uvt_v3_sub(P[f->v[2]], P[f->v[0]]),
                                                  uvt_v3_sub(P[f->v[3]], P[f->v[1]]));
            for (k = 0; k < f->n; k++) {
                if (f->vn[k] != f->v[k]) bad_index++;
                if (!(uvt_v3_dot(g, m.normals[f->vn[k]]) > 0)) back++;
            }
        }
        printf("%s smooth: %lu corners behind their face, worst | |n| - 1 | = %.2g eps\n", file,
               (unsigned long)back, worst / UVT_REAL_EPSILON);
        CHECK_INT(back, 0);
        CHECK_INT(not_unit, 0);
        CHECK_INT(bad_index, 0);
    }
    uvt_mesh_free(&m);
    free(text);
}

static void test_spot(void)
{
    const char *env = getenv("UVT_SPOT");
    const char *dirs[2];
    int i;
    FILE *f;
    char probe[1024];
    dirs[0] = env && env[0] ? env : "textures/spot";
    dirs[1] = NULL;
    for (i = 0; dirs[i]; i++) {
        snprintf(probe, sizeof probe, "%s/spot_triangulated.obj", dirs[i]);
        f = fopen(probe, "rb");
        if (f) {
            fclose(f);
            break;
        }
    }
    if (!dirs[i]) {
        printf("SKIP spot: no spot_triangulated.obj in %s (set UVT_SPOT)\n", dirs[0]);
        return;
    }
    test_spot_file(dirs[i], "spot_triangulated.obj", 3);
    test_spot_file(dirs[i], "spot_quadrangulated.obj", 4);
}

/* ---- Smooth vertex normals (uvt_mesh_compute_normals) ------------------ */

#define EPS ((double)UVT_REAL_EPSILON)

/* An empty mesh with room for np positions and nf faces, counts 0. */
static uvt_mesh mesh_new(size_t np, size_t nf)
{
    uvt_mesh m;
    memset(&m, 0, sizeof m);
    m.positions = malloc((np ? np : 1) * sizeof *m.positions);
    m.faces = malloc((nf ? nf : 1) * sizeof *m.faces);
    m.uvs = NULL;
    m.normals = NULL;
    m.material = -1;
    if (!m.positions || !m.faces) {
        fprintf(stderr, "out of memory in the test\n");
        exit(2);
    }
    return m;
}

static void add_face(uvt_mesh *m, int n, int a, int b, int c, int d)
{
    uvt_face *f = &m->faces[m->n_faces++];
    int k;
    f->n = n;
    f->v[0] = a, f->v[1] = b, f->v[2] = c, f->v[3] = n == 4 ? d : -1;
    for (k = 0; k < 4; k++) f->vt[k] = f->vn[k] = -1;
}

/* n_normals == n_positions, every vn[k] == v[k] (and -1 past n), every
 * normal of unit length within 4 eps; returns the worst | |n| - 1 |. */
static double check_normal_layout(const uvt_mesh *m)
{
    size_t i, bad = 0;
    double worst = 0;
    int k;
    CHECK_INT(m->n_normals, m->n_positions);
    for (i = 0; i < m->n_faces; i++)
        for (k = 0; k < 4; k++)
            if (m->faces[i].vn[k] != (k < m->faces[i].n ? m->faces[i].v[k] : -1)) bad++;
    CHECK_INT(bad, 0);
    for (i = 0; i < m->n_normals; i++) {
        uvt_vec3 n = m->normals[i];
        __float128 l = sqrtq((__float128)n.x * n.x + (__float128)n.y * n.y + (__float128)n.z * n.z);
        double e = fabs((double)(l - 1));
        if (e > worst) worst = e;
    }
    CHECK(worst <= 4 * EPS);
    return worst;
}

static bool v3_exact(uvt_vec3 a, double x, double y, double z)
{
    return a.x == x && a.y == y && a.z == z;
}

/* The angle between a and the direction (x, y, z), in binary128. */
static double angle_to(uvt_vec3 a, __float128 x, __float128 y, __float128 z)
{
    __float128 cx = (__float128)a.y * z - (__float128)a.z * y;
    __float128 cy = (__float128)a.z * x - (__float128)a.x * z;
    __float128 cz = (__float128)a.x * y - (__float128)a.y * x;
    __float128 d = (__float128)a.x * x + (__float128)a.y * y + (__float128)a.z * z;
    return (double)atan2q(sqrtq(cx * cx + cy * cy + cz * cz), d);
}

static unsigned long long nrm_rng = 0x243F6A8885A308D3ULL;
static double nrm_uniform(void) /* [0, 1) */
{
    unsigned long long z = (nrm_rng += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return (double)((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
}

/* A 9 x 7 grid in the plane y = 0.3 with jittered x and z, half its cells
 * quads and half split into two triangles along a random diagonal, every
 * face counter-clockwise seen from +y. The in-plane edges have y = 0
 * exactly, so every corner normal is exactly <0 1 0> and so is every
 * vertex normal; reversed faces give exactly <0 -1 0>. The mesh starts
 * with two stale normals that must be replaced. */
static void test_normals_flat(void)
{
    enum { NX = 9, NZ = 7 };
    int pass;
    for (pass = 0; pass < 2; pass++) {
        uvt_mesh m = mesh_new(NX * NZ, 2 * (NX - 1) * (NZ - 1));
        size_t i, wrong = 0;
        int x, z;
        for (z = 0; z < NZ; z++)
            for (x = 0; x < NX; x++)
                m.positions[m.n_positions++] =
                    uvt_v3((uvt_real)(x + 0.6 * (nrm_uniform() - 0.5)), UVT_R(0.3),
                           (uvt_real)(z + 0.6 * (nrm_uniform() - 0.5)));
        for (z = 0; z + 1 < NZ; z++)
            for (x = 0; x + 1 < NX; x++) {
                /* (x, z) -> (x, z+1) -> (x+1, z+1) -> (x+1, z): counter-
                 * clockwise from +y, (0 0 1) x (1 0 0) = (0 1 0). */
                int a = z * NX + x, b = (z + 1) * NX + x, c = b + 1, d = a + 1, t;
                if (pass == 1) t = b, b = d, d = t;
                if ((x + z) % 2 == 0) {
                    add_face(&m, 4, a, b, c, d);
                } else if (nrm_uniform() < 0.5) {
                    add_face(&m, 3, a, b, c, 0);
                    add_face(&m, 3, a, c, d, 0);
                } else {
                    add_face(&m, 3, a, b, d, 0);
                    add_face(&m, 3, b, c, d, 0);
                }
            }
        m.normals = malloc(2 * sizeof *m.normals);
        if (m.normals) {
            m.n_normals = 2;
            m.normals[0] = m.normals[1] = uvt_v3(1, 0, 0);
            m.faces[0].vn[0] = m.faces[0].vn[1] = m.faces[0].vn[2] = m.faces[0].vn[3] = 1;
        }
        CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
        check_normal_layout(&m);
        for (i = 0; i < m.n_normals; i++)
            if (!v3_exact(m.normals[i], 0, pass ? -1 : 1, 0)) wrong++;
        CHECK_INT(wrong, 0);
        uvt_mesh_free(&m);
    }
}

/* The cube [-1, 1]^3 with outward counter-clockwise faces. Angle weights:
 * three faces of angle pi/2 meet at each corner, so the vertex normal is
 * the corner's diagonal sign(p) / sqrt 3. Split into triangles along
 * random diagonals the answer must not change (a corner touched by both
 * triangles of a face gets pi/4 + pi/4 from it); area weights, or plain
 * averages of face normals, would tilt it towards the face split twice. */
static void test_normals_cube(void)
{
    int pass;
    double worst = 0, unit = 0;
    for (pass = 0; pass < 2; pass++) {
        uvt_mesh m = mesh_new(8, 12);
        int i, axis;
        size_t vtx;
        for (i = 0; i < 8; i++)
            m.positions[m.n_positions++] = uvt_v3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
        for (axis = 0; axis < 3; axis++) {
            int sgn;
            for (sgn = -1; sgn <= 1; sgn += 2) {
                /* The face at coordinate axis = sgn; u, v the next two axes
                 * cyclically, so u x v = +e_axis: corners (-u -v) (+u -v)
                 * (+u +v) (-u +v) are counter-clockwise seen from +e_axis. */
                int ua = 1 << ((axis + 1) % 3), va = 1 << ((axis + 2) % 3);
                int base = sgn > 0 ? 1 << axis : 0;
                int c[4], t;
                c[0] = base, c[1] = base | ua, c[2] = base | ua | va, c[3] = base | va;
                if (sgn < 0) t = c[1], c[1] = c[3], c[3] = t;
                if (pass == 0) {
                    add_face(&m, 4, c[0], c[1], c[2], c[3]);
                } else if (nrm_uniform() < 0.5) {
                    add_face(&m, 3, c[0], c[1], c[2], 0);
                    add_face(&m, 3, c[0], c[2], c[3], 0);
                } else {
                    add_face(&m, 3, c[0], c[1], c[3], 0);
                    add_face(&m, 3, c[1], c[2], c[3], 0);
                }
            }
        }
        CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
        unit = fmax(unit, check_normal_layout(&m));
        for (vtx = 0; vtx < 8; vtx++) {
            __float128 r = 1 / sqrtq(3);
            uvt_vec3 p = m.positions[vtx], n = m.normals[vtx];
            double e = fmax(fabs((double)(n.x - p.x * r)),
                            fmax(fabs((double)(n.y - p.y * r)), fabs((double)(n.z - p.z * r))));
            if (e > worst) worst = e;
        }
        uvt_mesh_free(&m);
    }
    printf("cube: worst component error %.2g eps (quads and triangles), | |n| - 1 | <= %.2g eps\n",
           worst / EPS, unit / EPS);
    CHECK(worst <= 4 * EPS);
}

/* A latitude-longitude sphere of radius 2 about (0.5 -1 0.25): quads
 * between rings, triangle fans at the poles, outward. Every face is
 * inscribed in the sphere, so its normal is within its angular
 * circumradius rho (the angle between the face's plane normal and the
 * radius to any of its corners) of the radial direction at each corner;
 * a weighted mean of unit vectors within rho of r is within rho of r, so
 * max rho bounds the error (plus rounding of the positions). The poles are
 * symmetric: their normals are +-y to rounding. The same sphere with the
 * quads split into triangles must give the same normals (the quads are
 * planar up to the rounding of their corners). */
static void test_normals_sphere(void)
{
    enum { NLAT = 24, NLON = 48 };
    const __float128 pi = acosq(-1), R = 2, cx = 0.5, cy = -1, cz = 0.25;
    __float128 rho_max = 0;
    double worst = 0, pole = 0, split = 0, hmin = 1e9;
    uvt_vec3 *first = NULL;
    int pass;
    for (pass = 0; pass < 2; pass++) {
        uvt_mesh m = mesh_new(2 + (NLAT - 1) * NLON, 2 * NLAT * NLON);
        int i, j;
        size_t v;
        /* 0: north pole (0 R 0); 1 + (i-1) NLON + j: ring i (theta = i pi /
         * NLAT from +y), longitude phi = 2 pi j / NLON; last: south pole. */
        int south = 1 + (NLAT - 1) * NLON;
        m.positions[m.n_positions++] = uvt_v3((uvt_real)cx, (uvt_real)(cy + R), (uvt_real)cz);
        for (i = 1; i < NLAT; i++)
            for (j = 0; j < NLON; j++) {
                __float128 th = pi * i / NLAT, ph = 2 * pi * j / NLON;
                m.positions[m.n_positions++] =
                    uvt_v3((uvt_real)(cx + R * sinq(th) * cosq(ph)), (uvt_real)(cy + R * cosq(th)),
                           (uvt_real)(cz + R * sinq(th) * sinq(ph)));
            }
        m.positions[m.n_positions++] = uvt_v3((uvt_real)cx, (uvt_real)(cy - R), (uvt_real)cz);
        for (j = 0; j < NLON; j++) {
            int j1 = (j + 1) % NLON;
            /* Outward order: (theta_i, phi_j) (theta_i, phi_j+1)
             * (theta_i+1, phi_j+1) (theta_i+1, phi_j), since d/dphi x
             * d/dtheta points out. */
            add_face(&m, 3, 0, 1 + j1, 1 + j, 0);
            for (i = 1; i + 1 < NLAT; i++) {
                int a = 1 + (i - 1) * NLON + j, b = 1 + (i - 1) * NLON + j1;
                int c = b + NLON, d = a + NLON;
                if (pass == 0) {
                    add_face(&m, 4, a, b, c, d);
                } else if (nrm_uniform() < 0.5) {
                    add_face(&m, 3, a, b, c, 0);
                    add_face(&m, 3, a, c, d, 0);
                } else {
                    add_face(&m, 3, a, b, d, 0);
                    add_face(&m, 3, b, c, d, 0);
                }
                if (pass == 0) {
                    /* rho of this quad, exactly: the plane through its
                     * exact corners, |n . (p - centre)| = R cos rho. */
                    __float128 t0 = pi * i / NLAT, t1 = pi * (i + 1) / NLAT;
                    __float128 p0 = 2 * pi * j / NLON, p1 = 2 * pi * (j + 1) / NLON;
                    __float128 A[3], C[3], B[3], D[3], e1[3], e2[3], n[3], len, dist, rho;
                    A[0] = sinq(t0) * cosq(p0), A[1] = cosq(t0), A[2] = sinq(t0) * sinq(p0);
                    B[0] = sinq(t0) * cosq(p1), B[1] = cosq(t0), B[2] = sinq(t0) * sinq(p1);
                    C[0] = sinq(t1) * cosq(p1), C[1] = cosq(t1), C[2] = sinq(t1) * sinq(p1);
                    D[0] = sinq(t1) * cosq(p0), D[1] = cosq(t1), D[2] = sinq(t1) * sinq(p0);
                    e1[0] = C[0] - A[0], e1[1] = C[1] - A[1], e1[2] = C[2] - A[2];
                    e2[0] = D[0] - B[0], e2[1] = D[1] - B[1], e2[2] = D[2] - B[2];
                    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
                    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
                    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
                    len = sqrtq(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                    dist = fabsq(n[0] * A[0] + n[1] * A[1] + n[2] * A[2]) / len;
                    rho = acosq(dist);
                    if (rho > rho_max) rho_max = rho;
                    /* The shortest edge, in units of R, for the rounding. */
                    len = sqrtq((B[0] - A[0]) * (B[0] - A[0]) + (B[2] - A[2]) * (B[2] - A[2]));
                    if ((double)len < hmin) hmin = (double)len;
                }
            }
            add_face(&m, 3, south - NLON + j, south - NLON + j1, south, 0);
        }
        CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
        check_normal_layout(&m);
        for (v = 0; v < m.n_positions; v++) {
            __float128 x, y, z;
            double e;
            if (v == 0) x = 0, y = 1, z = 0;
            else if ((int)v == south) x = 0, y = -1, z = 0;
            else {
                __float128 th = pi * (int)(1 + (v - 1) / NLON) / NLAT;
                __float128 ph = 2 * pi * (int)((v - 1) % NLON) / NLON;
                x = sinq(th) * cosq(ph), y = cosq(th), z = sinq(th) * sinq(ph);
            }
            e = angle_to(m.normals[v], x, y, z);
            if (v == 0 || (int)v == south) pole = fmax(pole, e);
            if (e > worst) worst = e;
            if (pass == 1 && first)
                split = fmax(split, angle_to(m.normals[v], first[v].x, first[v].y, first[v].z));
        }
        if (pass == 0) {
            first = malloc(m.n_positions * sizeof *first);
            if (first) memcpy(first, m.normals, m.n_positions * sizeof *first);
        }
        uvt_mesh_free(&m);
    }
    free(first);
    printf("sphere %dx%d: worst angle to the radius %.3g rad (bound rho = %.3g), poles %.2g eps, "
           "quads vs triangles %.2g eps (shortest edge %.3g R)\n",
           NLAT, NLON, worst, (double)rho_max, pole / EPS, split / EPS, hmin);
    /* Position rounding moves a corner by eps R, turning an edge of length
     * h R by up to eps / h; 8 such turns is a generous budget. */
    CHECK(worst <= (double)rho_max + 8 * EPS / hmin);
    CHECK(pole <= 16 * EPS);
    CHECK(split <= 8 * EPS / hmin);
}

/* One skew quad (0 0 0) (1 0 0) (1 1 1) (0 1 0): alone, each vertex gets
 * its own corner's normal, next edge x previous edge, normalized:
 *   p0: <1 0 0> x <0 1 0>     = <0 0 1>
 *   p1: <0 1 1> x <-1 0 0>    = <0 -1 1> / sqrt 2
 *   p2: <-1 0 -1> x <0 -1 -1> = <-1 -1 1> / sqrt 3
 *   p3: <0 -1 0> x <1 0 1>    = <-1 0 1> / sqrt 2 */
static void test_normals_skew_quad(void)
{
    uvt_mesh m = mesh_new(4, 1);
    const double r2 = 1 / sqrt(2.0), r3 = 1 / sqrt(3.0);
    m.positions[0] = uvt_v3(0, 0, 0);
    m.positions[1] = uvt_v3(1, 0, 0);
    m.positions[2] = uvt_v3(1, 1, 1);
    m.positions[3] = uvt_v3(0, 1, 0);
    m.n_positions = 4;
    add_face(&m, 4, 0, 1, 2, 3);
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    check_normal_layout(&m);
    if (m.n_normals == 4) {
        CHECK(v3_exact(m.normals[0], 0, 0, 1));
        CHECK_NEAR(m.normals[1].x, 0, 0);
        CHECK_NEAR(m.normals[1].y, -r2, 2 * EPS);
        CHECK_NEAR(m.normals[1].z, r2, 2 * EPS);
        CHECK_NEAR(m.normals[2].x, -r3, 2 * EPS);
        CHECK_NEAR(m.normals[2].y, -r3, 2 * EPS);
        CHECK_NEAR(m.normals[2].z, r3, 2 * EPS);
        CHECK_NEAR(m.normals[3].x, -r2, 2 * EPS);
        CHECK_NEAR(m.normals[3].y, 0, 0);
        CHECK_NEAR(m.normals[3].z, r2, 2 * EPS);
    }
    uvt_mesh_free(&m);
}

/* Degenerate faces add nothing; the fallbacks are the first usable face's
 * direction, then <0 1 0>; bad meshes are refused and left unchanged. */
static void test_normals_degenerate(void)
{
    uvt_mesh m;
    int k;
    /* The triangle 0 1 2 (normal +z), with degenerate faces on its
     * vertices: a repeated index (1 0 1), an exactly collinear triangle
     * (0 1 3), and three points collinear up to the rounding of 0.1 0.2
     * 0.3 (4 5 6). Vertex 3 and 4..6 only have degenerate faces (no face
     * direction either): <0 1 0>; vertex 7 is used by no face: <0 1 0>. */
    m = mesh_new(8, 4);
    m.positions[0] = uvt_v3(0, 0, 0);
    m.positions[1] = uvt_v3(1, 0, 0);
    m.positions[2] = uvt_v3(0, 1, 0);
    m.positions[3] = uvt_v3(2, 0, 0);
    m.positions[4] = uvt_v3(UVT_R(0.1), UVT_R(0.2), UVT_R(0.3));
    m.positions[5] = uvt_v3(UVT_R(0.3), UVT_R(0.6), UVT_R(0.9));
    m.positions[6] = uvt_v3(UVT_R(0.2), UVT_R(0.4), UVT_R(0.6));
    m.positions[7] = uvt_v3(5, 5, 5);
    m.n_positions = 8;
    add_face(&m, 3, 1, 0, 1, 0);
    add_face(&m, 3, 0, 1, 2, 0);
    add_face(&m, 3, 0, 1, 3, 0);
    add_face(&m, 3, 4, 5, 6, 0);
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    check_normal_layout(&m);
    if (m.n_normals == 8) {
        for (k = 0; k < 3; k++) CHECK(v3_exact(m.normals[k], 0, 0, 1));
        for (k = 3; k < 8; k++) CHECK(v3_exact(m.normals[k], 0, 1, 0));
    }
    uvt_mesh_free(&m);

    /* The collapsed quad p0 p1 p2 p2 is the triangle p0 p1 p2: corners 2 and
     * 3 have a zero edge, so vertex 2 takes the quad's direction
     * (p2 - p0) x (p3 - p1) = <0 1 0> x <-1 1 0> = <0 0 1>. */
    m = mesh_new(3, 1);
    m.positions[0] = uvt_v3(0, 0, 0);
    m.positions[1] = uvt_v3(1, 0, 0);
    m.positions[2] = uvt_v3(0, 1, 0);
    m.n_positions = 3;
    add_face(&m, 4, 0, 1, 2, 2);
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    check_normal_layout(&m);
    if (m.n_normals == 3)
        for (k = 0; k < 3; k++) CHECK(v3_exact(m.normals[k], 0, 0, 1));
    uvt_mesh_free(&m);

    /* Two coincident faces of opposite winding cancel exactly at every
     * vertex: each takes the first face's direction, +z here. */
    m = mesh_new(3, 2);
    m.positions[0] = uvt_v3(UVT_R(0.1), UVT_R(0.2), 1);
    m.positions[1] = uvt_v3(UVT_R(1.3), UVT_R(0.2), 1);
    m.positions[2] = uvt_v3(UVT_R(0.1), UVT_R(1.7), 1);
    m.n_positions = 3;
    add_face(&m, 3, 0, 1, 2, 0);
    add_face(&m, 3, 0, 2, 1, 0);
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    check_normal_layout(&m);
    if (m.n_normals == 3)
        for (k = 0; k < 3; k++) CHECK(v3_exact(m.normals[k], 0, 0, 1));
    uvt_mesh_free(&m);

    /* No positions, no faces: nothing to do, no array. */
    memset(&m, 0, sizeof m);
    m.positions = NULL, m.uvs = NULL, m.normals = NULL, m.faces = NULL;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    CHECK(m.normals == NULL && m.n_normals == 0);

    /* Refused, unchanged: NULL, an index out of range, a 5-gon, and a size
     * whose array would overflow (n_positions * sizeof(uvt_vec3)). */
    CHECK_INT(uvt_mesh_compute_normals(NULL), UVT_ERR_ARG);
    m = mesh_new(3, 1);
    m.positions[0] = uvt_v3(0, 0, 0);
    m.positions[1] = uvt_v3(1, 0, 0);
    m.positions[2] = uvt_v3(0, 1, 0);
    m.n_positions = 3;
    add_face(&m, 3, 0, 1, 3, 0);
    m.faces[0].vn[0] = 7;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_ERR_ARG);
    CHECK(m.normals == NULL && m.n_normals == 0 && m.faces[0].vn[0] == 7);
    m.faces[0].v[2] = -1;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_ERR_ARG);
    m.faces[0].v[2] = 2;
    m.faces[0].n = 5;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_ERR_ARG);
    CHECK(m.normals == NULL && m.faces[0].vn[0] == 7);
    m.faces[0].n = 3;
    m.n_faces = 0;
    m.n_positions = (size_t)-1 / 8;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_ERR_NOMEM);
    CHECK(m.normals == NULL && m.n_normals == 0);
    m.n_positions = 3;
    m.n_faces = 1;
    CHECK_INT(uvt_mesh_compute_normals(&m), UVT_OK);
    CHECK(m.faces[0].vn[0] == 0 && m.faces[0].vn[3] == -1);
    uvt_mesh_free(&m);
}

/* ---- Robustness: random damage never crashes, and a failure leaves an
 * empty mesh and a location inside the text. ---------------------------- */

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;
static uint64_t splitmix(void)
{
    return test_splitmix(&rng_state);
}

static void test_mutations(void)
{
    const char *base = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                       "f 1/1/1 2/2/1 3/3/1\nf -4/-3/-1 -3/-2/-1 -2/-1/-1 -1/-1/-1\n"
                       "f 1 2 3 4 1 2\n";
    static const char alphabet[] = "0123456789/-+.eE \t\r\n#vftn\x01\x80";
    size_t n = strlen(base), ok = 0, failed = 0, bad = 0, i;
    char buf[256];
    for (i = 0; i < 20000; i++) {
        uvt_mesh m;
        uvt_diag d;
        int edits = 1 + (int)(splitmix() % 4), e, lines = 1;
        size_t len = n, k;
        memcpy(buf, base, n);
        for (e = 0; e < edits; e++) {
            size_t at = (size_t)(splitmix() % len);
            buf[at] = alphabet[splitmix() % (sizeof alphabet - 1)];
        }
        for (k = 0; k < len; k++) lines += buf[k] == '\n';
        if (uvt_mesh_parse_obj(buf, len, "m.obj", &m, &d) == UVT_OK) {
            size_t f;
            ok++;
            for (f = 0; f < m.n_faces; f++)
                for (k = 0; k < (size_t)m.faces[f].n; k++)
                    if (m.faces[f].v[k] < 0 || (size_t)m.faces[f].v[k] >= m.n_positions) bad++;
        } else {
            failed++;
            if (m.faces || m.positions || d.line < 1 || d.line > lines || d.column < 1) bad++;
        }
        uvt_mesh_free(&m);
    }
    printf("mutations: %lu parsed, %lu rejected\n", (unsigned long)ok, (unsigned long)failed);
    CHECK_INT(bad, 0);
    CHECK(ok > 0 && failed > 0);
}

/* ---- Polygons: ear clipping against an exact point-in-polygon count ----
 *
 * Each polygon is written as one OBJ face "f 1/1 2/2 ... k/k" (so a
 * triangle corner's vt must equal its v), read back, and checked:
 *   - k - 2 triangles, each of three distinct corners of the polygon, with
 *     the corner's own vt;
 *   - the triangles' areas (binary128, from the positions as read) add up to
 *     the polygon's shoelace area, and each triangle winds like the polygon,
 *     so none overlaps another or sticks out;
 *   - a G x G grid of rays cast straight down with uvt_triangle_hit onto
 *     the triangles, against the even-odd crossing number of the outline in
 *     binary128: no point outside the polygon is hit, no point inside is
 *     missed, no point is hit twice, except within 1e-9 (relative) of an
 *     edge of the outline or of a triangle. */
typedef struct poly2 {
    double x[600], y[600];
    int k;
} poly2;

static void poly_add(poly2 *pg, double x, double y)
{
    pg->x[pg->k] = x;
    pg->y[pg->k] = y;
    pg->k++;
}

/* Distance from (px, py) to the segment a b (only to keep grid points off
 * the edges, so double suffices). */
static double seg_dist(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy, t = 0, ex, ey;
    if (l2 > 0) t = ((px - ax) * dx + (py - ay) * dy) / l2;
    if (t < 0) t = 0;
    if (t > 1) t = 1;
    ex = px - (ax + t * dx);
    ey = py - (ay + t * dy);
    return sqrt(ex * ex + ey * ey);
}

/* even-odd crossing number of the outline (qx, qy)[0..k) */
static bool crossing_inside(const __float128 *qx, const __float128 *qy, int k, __float128 px,
                            __float128 py)
{
    bool in = false;
    int i, j;
    for (i = 0, j = k - 1; i < k; j = i++) {
        if ((qy[i] > py) != (qy[j] > py)) {
            __float128 c = (qx[j] - qx[i]) * (py - qy[i]) - (px - qx[i]) * (qy[j] - qy[i]);
            if ((c > 0) == (qy[j] > qy[i])) in = !in;
        }
    }
    return in;
}

/* How the polygon is placed in 3D: 0 in z = 0; 1 in the plane y = z
 * (the projection axis is a tie, broken to y, which mirrors the outline);
 * 2 in z = 0 with every corner lifted by a small pseudo-random amount
 * (non-planar). The grid test uses (x, y) of the positions as read. */
static void check_polygon(const char *name, const poly2 *pg, int place, bool reverse)
{
    enum { G = 128 };
    static __float128 qx[600], qy[600];
    char *text, *s;
    uvt_mesh m;
    uvt_diag d;
    int i, k = pg->k;
    size_t f;
    long out_hit = 0, in_missed = 0, twice = 0, near = 0, inside = 0;
    __float128 area_poly = 0, area_tri = 0, minx = 1e30, maxx = -1e30, miny = 1e30, maxy = -1e30,
               size;
    bool faces_ok = true, winding_ok = true;
    text = malloc((size_t)k * 120 + 64);
    if (!text) return;
    s = text;
    for (i = 0; i < k; i++) {
        int j = reverse ? k - 1 - i : i;
        double z = place == 1 ? pg->y[j] : place == 2 ? 1e-3 * sin(7.0 * j) : 0;
        s += sprintf(s, "v %.17g %.17g %.17g\nvt %d 0\n", pg->x[j], pg->y[j], z, j);
    }
    s += sprintf(s, "f");
    for (i = 0; i < k; i++) s += sprintf(s, " %d/%d", i + 1, i + 1);
    s += sprintf(s, "\n");
    CHECK_INT(parse(text, &m, &d), UVT_OK);
    free(text);
    CHECK_INT(m.n_faces, k - 2);
    if (m.n_faces != (size_t)(k - 2)) {
        uvt_mesh_free(&m);
        return;
    }
    for (i = 0; i < k; i++) {
        qx[i] = m.positions[i].x;
        qy[i] = m.positions[i].y;
        if (qx[i] < minx) minx = qx[i];
        if (qx[i] > maxx) maxx = qx[i];
        if (qy[i] < miny) miny = qy[i];
        if (qy[i] > maxy) maxy = qy[i];
    }
    size = maxx - minx > maxy - miny ? maxx - minx : maxy - miny;
    for (i = 0; i < k; i++) {
        int j = (i + 1) % k;
        area_poly += qx[i] * qy[j] - qx[j] * qy[i];
    }
    for (f = 0; f < m.n_faces; f++) {
        const uvt_face *fc = &m.faces[f];
        int a = fc->v[0], b = fc->v[1], c = fc->v[2];
        __float128 ar;
        if (fc->n != 3 || a == b || b == c || a == c || fc->vt[0] != a || fc->vt[1] != b ||
            fc->vt[2] != c || a < 0 || b < 0 || c < 0 || a >= k || b >= k || c >= k) {
            faces_ok = false;
            continue;
        }
        ar = (qx[b] - qx[a]) * (qy[c] - qy[a]) - (qx[c] - qx[a]) * (qy[b] - qy[a]);
        if ((ar < 0 && area_poly > 0) || (ar > 0 && area_poly < 0)) winding_ok = false;
        area_tri += ar;
    }
    CHECK(faces_ok);
    CHECK(winding_ok);
    CHECK(fabsq(area_tri - area_poly) <= 1e-24 * size * size);
    for (i = 0; i < G * G; i++) {
        __float128 px = minx + (maxx - minx) * ((i % G) + 0.5 + 0.1234567 * sin(i)) / G;
        __float128 py = miny + (maxy - miny) * ((i / G) + 0.5 + 0.1234567 * cos(i)) / G;
        double dmin = 1e30;
        bool in = crossing_inside(qx, qy, k, px, py);
        int hits = 0, j;
        uvt_ray ray;
        for (j = 0; j < k; j++) {
            double dd = seg_dist((double)px, (double)py, (double)qx[j], (double)qy[j],
                                 (double)qx[(j + 1) % k], (double)qy[(j + 1) % k]);
            if (dd < dmin) dmin = dd;
        }
        for (f = 0; f < m.n_faces; f++) {
            const uvt_face *fc = &m.faces[f];
            uvt_triangle tri;
            for (j = 0; j < 3; j++) {
                int a = fc->v[j], b = fc->v[(j + 1) % 3];
                double dd = seg_dist((double)px, (double)py, (double)qx[a], (double)qy[a],
                                     (double)qx[b], (double)qy[b]);
                if (dd < dmin) dmin = dd;
                /* the triangle flattened into z = 0 (positions as read) */
                tri.p[j] = uvt_v3(m.positions[a].x, m.positions[a].y, 0);
            }
            ray.origin = uvt_v3((uvt_real)px, (uvt_real)py, 1);
            ray.dir = uvt_v3(0, 0, -1);
            if (uvt_triangle_hit(tri, ray, 0, 10, NULL)) hits++;
        }
        if (dmin <= 1e-9 * (double)size) {
            near++;
            continue;
        }
        inside += in;
        if (hits && !in) out_hit++;
        if (!hits && in) in_missed++;
        if (hits > 1) twice++;
    }
    printf("  %-28s %3d corners: %ld of %d points inside, outside but hit %ld, inside but missed %ld,"
           " hit twice %ld (%ld on edges)\n",
           name, k, inside, G * G, out_hit, in_missed, twice, near);
    CHECK_INT(out_hit, 0);
    CHECK_INT(in_missed, 0);
    CHECK_INT(twice, 0);
    CHECK(inside > G * G / 50);
    uvt_mesh_free(&m);
}

static void test_polygons(void)
{
    static poly2 pg;
    int i, place;
    const double pi = 3.14159265358979323846;
    printf("polygons (%s):\n", UVT_REAL_NAME);
    for (place = 0; place < 3; place++) {
        static const char *const where[3] = {"z = 0", "plane y = z", "non-planar"};
        char name[80];
        int rev;
        for (rev = 0; rev < 2; rev++) {
            const char *o = rev ? "cw" : "ccw";
            /* a ring with a slit: 33 corners out, 33 back (66) */
            pg.k = 0;
            for (i = 0; i <= 32; i++) {
                double a = 0.05 + (2 * pi - 0.1) * i / 32;
                poly_add(&pg, cos(a), sin(a));
            }
            for (i = 32; i >= 0; i--) {
                double a = 0.05 + (2 * pi - 0.1) * i / 32;
                poly_add(&pg, 0.5 * cos(a), 0.5 * sin(a));
            }
            sprintf(name, "ring with slit, %s, %s", where[place], o);
            check_polygon(name, &pg, place, rev);
            /* a 12-point star */
            pg.k = 0;
            for (i = 0; i < 24; i++) {
                double a = pi * i / 12, r = i % 2 ? 0.25 : 1;
                poly_add(&pg, r * cos(a), r * sin(a));
            }
            sprintf(name, "star, %s, %s", where[place], o);
            check_polygon(name, &pg, place, rev);
            /* a comb of 16 teeth on a bar */
            pg.k = 0;
            poly_add(&pg, 0, 0);
            poly_add(&pg, 16, 0);
            for (i = 15; i >= 0; i--) {
                poly_add(&pg, i + 1, 3);
                poly_add(&pg, i + 0.5, 3);
                poly_add(&pg, i + 0.5, 0.5);
                poly_add(&pg, i, 0.5);
            }
            pg.k--; /* the last (0, 0.5) becomes the bar's corner */
            poly_add(&pg, 0, 3);
            sprintf(name, "comb, %s, %s", where[place], o);
            check_polygon(name, &pg, place, rev);
            /* a spiral arm two turns long, 0.06 wide */
            pg.k = 0;
            for (i = 0; i <= 100; i++) {
                double a = 4 * pi * i / 100, r = 0.2 + 0.15 * a;
                poly_add(&pg, r * cos(a), r * sin(a));
            }
            for (i = 100; i >= 0; i--) {
                double a = 4 * pi * i / 100, r = 0.14 + 0.15 * a;
                poly_add(&pg, r * cos(a), r * sin(a));
            }
            sprintf(name, "spiral, %s, %s", where[place], o);
            check_polygon(name, &pg, place, rev);
        }
    }
}

/* Polygons with no simple outline still give k - 2 triangles of their own
 * corners; collinear and repeated corners give zero-area triangles; a face
 * of more than UVT_OBJ_MAX_CORNERS corners is refused. */
static void test_polygons_degenerate(void)
{
    uvt_mesh m;
    uvt_diag d;
    size_t f;
    char *text, *s;
    int i, n;
    clock_t t0;
    /* the pentagram 1 3 5 2 4 of a regular pentagon crosses itself 5 times */
    const char *star5 = "v 1 0 0\nv 0.309 0.951 0\nv -0.809 0.588 0\nv -0.809 -0.588 0\n"
                        "v 0.309 -0.951 0\nf 1 3 5 2 4\n";
    /* five corners on one line, and a square with every corner repeated */
    const char *line5 = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 4 0 0\nf 1 2 3 4 5\n";
    const char *rep = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 1 2 2 3 3 4 4\n";
    /* obj.h's worked example: the square [0,2]^2 with a notch */
    CHECK_INT(parse("v 2 0 0\nv 1 1 0\nv 2 2 0\nv 0 2 0\nv 0 0 0\nf 1 2 3 4 5\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 3);
    if (m.n_faces == 3) {
        check_face(&m.faces[0], 3, 1, 2, 3, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        check_face(&m.faces[1], 3, 1, 3, 4, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        check_face(&m.faces[2], 3, 1, 4, 0, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    }
    uvt_mesh_free(&m);
    CHECK_INT(parse(star5, &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 3);
    for (f = 0; f < m.n_faces; f++) {
        CHECK_INT(m.faces[f].n, 3);
        CHECK(m.faces[f].v[0] != m.faces[f].v[1] && m.faces[f].v[1] != m.faces[f].v[2] &&
              m.faces[f].v[0] != m.faces[f].v[2]);
    }
    uvt_mesh_free(&m);
    CHECK_INT(parse(line5, &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 3);
    uvt_mesh_free(&m);
    /* the repeated square: 6 triangles, of which exactly two have area
     * (together the unit square) */
    CHECK_INT(parse(rep, &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 6);
    {
        double area = 0;
        int with_area = 0;
        for (f = 0; f < m.n_faces; f++) {
            uvt_vec3 a = m.positions[m.faces[f].v[0]], b = m.positions[m.faces[f].v[1]],
                     c = m.positions[m.faces[f].v[2]];
            double ar = 0.5 * ((double)(b.x - a.x) * (c.y - a.y) - (double)(c.x - a.x) * (b.y - a.y));
            if (ar != 0) with_area++;
            area += ar;
        }
        CHECK_INT(with_area, 2);
        CHECK_NEAR(area, 1, 0);
    }
    uvt_mesh_free(&m);
    /* the biggest face allowed: a comb of 1023 teeth, 4094 corners, then
     * one corner too many */
    text = malloc(64 * 4200);
    if (!text) return;
    for (n = 0; n < 2; n++) {
        int teeth = 1023, k = 0;
        s = text;
        s += sprintf(s, "v 0 0 0\nv %d 0 0\n", teeth);
        k = 2;
        for (i = teeth - 1; i >= 0; i--) {
            s += sprintf(s, "v %d 3 0\nv %d.5 3 0\nv %d.5 0.5 0\nv %d 0.5 0\n", i + 1, i, i, i);
            k += 4;
        }
        s += sprintf(s, "v -1 0.5 0\n");
        k++;
        if (n) s += sprintf(s, "v -1 0.25 0\nv -1 0.125 0\n"), k += 2;
        s += sprintf(s, "f");
        for (i = 1; i <= k; i++) s += sprintf(s, " %d", i);
        s += sprintf(s, "\n");
        t0 = clock();
        if (!n) {
            CHECK_INT(k, 4095);
            CHECK_INT(parse(text, &m, &d), UVT_OK);
            CHECK_INT(m.n_faces, (size_t)k - 2);
            printf("  comb of %d corners triangulated in %.1f ms\n", k,
                   1e3 * (double)(clock() - t0) / CLOCKS_PER_SEC);
        } else {
            CHECK_INT(k, 4097);
            CHECK_INT(parse(text, &m, &d), UVT_ERR_LIMIT);
            CHECK(strstr(d.message, "more than 4096 corners") != NULL);
            CHECK_INT(d.line, k + 1);
        }
        uvt_mesh_free(&m);
    }
    free(text);
}

/* Folded quads are split by the reader and by uvt_scene_add_mesh (obj.h's
 * worked examples); convex ones are kept. */
static void test_split_quads(void)
{
    uvt_mesh m;
    uvt_diag d;
    uvt_scene sc;
    int mat;
    CHECK_INT(parse("v 0 0 0\nv 2 1 0\nv 0.5 0.5 0\nv 1 2 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                    "f 1/1 2/2 3/3 4/4\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 2);
    if (m.n_faces == 2) {
        check_face(&m.faces[0], 3, 2, 3, 0, -1, 2, 3, 0, -1, -1, -1, -1, -1);
        check_face(&m.faces[1], 3, 0, 1, 2, -1, 0, 1, 2, -1, -1, -1, -1, -1);
    }
    uvt_mesh_free(&m);
    CHECK_INT(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                    "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf 1 2 4 3\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 3);
    CHECK_INT(m.n_positions, 5);
    CHECK_INT(m.n_uvs, 5);
    CHECK_INT(m.n_normals, 2);
    if (m.n_faces == 3 && m.n_positions == 5 && m.n_uvs == 5) {
        check_face(&m.faces[0], 3, 0, 1, 4, -1, 0, 1, 4, -1, 0, 0, 1, -1);
        check_face(&m.faces[1], 3, 4, 2, 3, -1, 4, 2, 3, -1, 1, 0, 0, -1);
        check_face(&m.faces[2], 4, 0, 1, 3, 2, -1, -1, -1, -1, -1, -1, -1, -1);
        CHECK(m.positions[4].x == UVT_R(0.5) && m.positions[4].y == UVT_R(0.5) && m.positions[4].z == 0);
        CHECK(m.uvs[4].x == UVT_R(0.5) && m.uvs[4].y == UVT_R(0.5));
        CHECK(m.normals[1].z == 1);
    }
    /* a second call changes nothing */
    CHECK_INT(uvt_mesh_split_quads(&m), UVT_OK);
    CHECK_INT(m.n_faces, 3);
    uvt_mesh_free(&m);
    CHECK_INT(uvt_mesh_split_quads(NULL), UVT_ERR_ARG);
    /* the C API: a dart handed to uvt_scene_add_mesh */
    uvt_scene_init(&sc);
    CHECK_INT(uvt_scene_add_material(&sc, uvt_material_default(), &mat), UVT_OK);
    memset(&m, 0, sizeof m);
    m.positions = malloc(4 * sizeof *m.positions);
    m.faces = malloc(sizeof *m.faces);
    if (m.positions && m.faces) {
        int k;
        m.positions[0] = uvt_v3(0, 0, 0);
        m.positions[1] = uvt_v3(2, 1, 0);
        m.positions[2] = uvt_v3(UVT_R(0.5), UVT_R(0.5), 0);
        m.positions[3] = uvt_v3(1, 2, 0);
        m.n_positions = 4;
        m.faces[0].n = 4;
        for (k = 0; k < 4; k++) m.faces[0].v[k] = k, m.faces[0].vt[k] = m.faces[0].vn[k] = -1;
        m.n_faces = 1;
        m.material = mat;
        CHECK_INT(uvt_scene_add_mesh(&sc, &m, NULL), UVT_OK);
        CHECK_INT(sc.n_meshes, 1);
        if (sc.n_meshes == 1) {
            CHECK_INT(sc.meshes[0].n_faces, 2);
            check_face(&sc.meshes[0].faces[0], 3, 2, 3, 0, -1, -1, -1, -1, -1, -1, -1, -1, -1);
        }
    } else {
        uvt_mesh_free(&m);
    }
    uvt_scene_free(&sc);
}

/* Line continuations: '\' at the end of a line joins the next one; errors
 * in a joined line name the physical line and column, and later lines keep
 * their numbers. UTF-16 files are named as such. */
static void test_continuation(void)
{
    uvt_mesh m;
    uvt_diag d;
    static const char le[] = "v\0 \0\x31\0 \0\x32\0 \0\x33\0\n\0";
    static const char be[] = "\0v\0 \0\x31\0 \0\x32\0 \0\x33\0\n";
    CHECK_INT(parse(TRI "f 1 2 \\\n3\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_faces, 1);
    uvt_mesh_free(&m);
    CHECK_INT(parse("v 1 \\\n 2\\\r\n 3\nv 4 5 6 \\", &m, &d), UVT_OK);
    CHECK_INT(m.n_positions, 2);
    if (m.n_positions == 2) {
        CHECK(m.positions[0].x == 1 && m.positions[0].y == 2 && m.positions[0].z == 3);
        CHECK(m.positions[1].z == 6);
    }
    uvt_mesh_free(&m);
    /* "1\" followed by "5" is two numbers, 1 and 5: the '\' separates */
    CHECK_INT(parse("v 1\\\n5 2\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_positions, 1);
    if (m.n_positions == 1) CHECK(m.positions[0].x == 1 && m.positions[0].y == 5);
    uvt_mesh_free(&m);
    /* a comment's trailing '\' is its own (a Windows path), not a join */
    CHECK_INT(parse("# C:\\models\\\nv 1 2 3\n", &m, &d), UVT_OK);
    CHECK_INT(m.n_positions, 1);
    uvt_mesh_free(&m);
    /* an error on the third physical line of a joined face */
    CHECK_INT(parse(TRI "f 1 \\\n2 \\\n  9\n", &m, &d), UVT_ERR_FORMAT);
    CHECK_INT(d.line, 6);
    CHECK_INT(d.column, 3);
    CHECK(strstr(d.message, "vertex index 9 is out of range") != NULL);
    /* ... on the first */
    CHECK_INT(parse(TRI "f 1 x \\\n2 3\n", &m, &d), UVT_ERR_FORMAT);
    CHECK_INT(d.line, 4);
    CHECK_INT(d.column, 5);
    /* ... and on a line after a join */
    CHECK_INT(parse("v 1 \\\n2 3\n\nv 1 2\n", &m, &d), UVT_ERR_FORMAT);
    CHECK_INT(d.line, 4);
    CHECK_INT(d.column, 1);
    CHECK(strstr(d.message, "expected 3 numbers after 'v', got 2") != NULL);
    /* UTF-16, with and without a byte-order mark */
    CHECK_INT(uvt_mesh_parse_obj("\xFF\xFEv\0 \0", 6, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "UTF-16LE") != NULL);
    CHECK_INT(d.line, 1);
    CHECK_INT(uvt_mesh_parse_obj("\xFE\xFF\0v\0 ", 6, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "UTF-16BE") != NULL);
    CHECK_INT(uvt_mesh_parse_obj(le, sizeof le - 1, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "UTF-16LE") != NULL);
    CHECK_INT(uvt_mesh_parse_obj(be, sizeof be - 1, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "UTF-16BE") != NULL);
    CHECK(m.n_positions == 0 && m.positions == NULL);
    /* the scene reader shares the test */
    {
        uvt_scene sc;
        static const char sle[] = "\xFF\xFE" "c\0a\0m\0";
        CHECK_INT(uvt_scene_parse(sle, sizeof sle - 1, "t.scene", NULL, UVT_SCENE_NO_FILES, &sc, &d),
                  UVT_ERR_FORMAT);
        CHECK(strstr(d.message, "UTF-16LE") != NULL);
        CHECK_INT(d.line, 1);
        CHECK_INT(uvt_scene_parse(be, sizeof be - 1, "t.scene", NULL, UVT_SCENE_NO_FILES, &sc, &d),
                  UVT_ERR_FORMAT);
        CHECK(strstr(d.message, "UTF-16BE") != NULL);
        CHECK(sc.n_meshes == 0 && sc.meshes == NULL);
    }
    /* a lone NUL is still binary data, not UTF-16 */
    CHECK_INT(uvt_mesh_parse_obj("v 1 2 3\0\n", 9, "t.obj", &m, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "0x00") != NULL);
}

/* ---- MTL materials --------------------------------------------------- */

typedef struct mtl_bad {
    const char *text;
    uvt_status status;
    int line;
    const char *needle; /* the token the column points at */
    const char *message;
} mtl_bad;

static const mtl_bad mtl_bad_cases[] = {
    {"Kd 1 1 1\n", UVT_ERR_FORMAT, 1, "Kd", "'Kd' before the first 'newmtl'"},
    {"newmtl a\nKd 1 x 1\n", UVT_ERR_FORMAT, 2, "x", "malformed number 'x'"},
    {"newmtl a\nKd 1 -1 1\n", UVT_ERR_FORMAT, 2, "-1", "'-1' must not be negative"},
    {"newmtl a\nKs 1 1 inf\n", UVT_ERR_FORMAT, 2, "inf", "'inf' is not a finite number"},
    {"newmtl a\nKd spectral f.spd\n", UVT_ERR_FORMAT, 2, "spectral",
     "'Kd spectral' colours are not supported"},
    {"newmtl a\nKd 1 1\n", UVT_ERR_FORMAT, 2, "Kd", "expected 1 or 3 numbers after 'Kd', got 2"},
    {"newmtl a\nNs\n", UVT_ERR_FORMAT, 2, "Ns", "expected 1 number after 'Ns', got 0"},
    /* The same words as the OBJ and scene readers (reader.c): a 130-digit
     * number is too long, not malformed. */
    {"newmtl a\nNs 1111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111111\n", UVT_ERR_FORMAT, 2, "1111",
     "number '1111111111111111111111111111111111111111...' is too long"},
    {"newmtl a\nKd 1 1 1\nnewmtl a\n", UVT_ERR_FORMAT, 3, "a", "material 'a' is already defined (line 1)"},
    {"newmtl\n", UVT_ERR_FORMAT, 1, "newmtl", "expected a material name after 'newmtl'"},
    {"newmtl a b\n", UVT_ERR_FORMAT, 1, "b", "'newmtl' takes one name"},
    {"newmtl a\nmap_Kd -s 2 2 1 t.png\n", UVT_ERR_FORMAT, 2, "-s", "map_Kd option '-s' is not supported"},
    {"newmtl a\nmap_Kd\n", UVT_ERR_FORMAT, 2, "map_Kd", "expected a file name after 'map_Kd'"},
    {"newmtl a\nmap_Kd -clamp t.png\n", UVT_ERR_FORMAT, 2, "t.png", "expected 'on' or 'off' after '-clamp'"},
    {"newmtl a\nmap_Kd my tex.png\n", UVT_ERR_FORMAT, 2, "tex.png", "names with spaces are not supported"},
    {"newmtl a\n# \x01\n", UVT_ERR_FORMAT, 2, "\x01", "control character 0x01"},
    {"newmtl a\nK\xe9 1\n", UVT_ERR_FORMAT, 2, "\xe9", "byte 0xe9 where an MTL keyword was expected"},
};

static void test_mtl(void)
{
    uvt_mtl mt;
    uvt_diag d;
    uvt_mesh m;
    uvt_obj_refs refs;
    size_t i;
    const char *good = "# exported\nnewmtl a\nKa 0 0 0\nKd 0.5 0.25 1\nKs 0.3\nNs 10\n"
                       "map_Kd -clamp on tex/a.ppm\nillum 2\n\nnewmtl b\r\nmap_Kd b.png\r\nNs 0\n"
                       "d 0.5\nmap_Bump -bm 1 n.png\nPr 0.5\n";
    memset(&d, 0, sizeof d);
    CHECK_INT(uvt_mtl_parse(good, strlen(good), "t.mtl", "dir", &mt, &d), UVT_OK);
    CHECK_INT(mt.n, 2);
    if (mt.n == 2) {
        const uvt_mtl_material *a = &mt.items[0], *b = &mt.items[1];
        CHECK_STR(a->name, "a");
        CHECK(a->has_kd && a->kd.x == UVT_R(0.5) && a->kd.y == UVT_R(0.25) && a->kd.z == 1);
        CHECK(a->ks.x == UVT_R(0.3) && a->ks.y == UVT_R(0.3) && a->ks.z == UVT_R(0.3));
        CHECK(a->ns == 10);
        CHECK_STR(a->map_kd, "dir/tex/a.ppm");
        CHECK(a->clamp);
        CHECK_INT(a->line, 2);
        CHECK_INT(a->map_line, 7);
        CHECK_STR(b->name, "b");
        CHECK(!b->has_kd && b->kd.x == UVT_R(0.8));
        CHECK_STR(b->map_kd, "dir/b.png");
        CHECK(!b->clamp);
        CHECK(b->ns == 1); /* Ns 0 reads as 1 */
        CHECK(b->ks.x == 0);
    }
    uvt_mtl_free(&mt);
    uvt_mtl_free(NULL);
    /* map_Kd paths resolve as the scene's do (reader.c): a drive letter is
     * absolute, and no folder (NULL) means as written. */
    {
        static const char *const text = "newmtl a\nmap_Kd C:/t/a.png\nnewmtl b\nmap_Kd t\\b.png\n";
        const char *const dirs[2] = {"dir/", NULL};
        const char *const want_b[2] = {"dir/t\\b.png", "t\\b.png"};
        int k;
        for (k = 0; k < 2; k++) {
            CHECK_INT(uvt_mtl_parse(text, strlen(text), "t.mtl", dirs[k], &mt, &d), UVT_OK);
            CHECK_INT(mt.n, 2);
            if (mt.n == 2) {
                CHECK_STR(mt.items[0].map_kd, "C:/t/a.png");
                CHECK_STR(mt.items[1].map_kd, want_b[k]);
            }
            uvt_mtl_free(&mt);
        }
    }
    for (i = 0; i < sizeof mtl_bad_cases / sizeof mtl_bad_cases[0]; i++) {
        const mtl_bad *c = &mtl_bad_cases[i];
        int col = test_column_of(c->text, c->line, c->needle);
        uvt_status st = uvt_mtl_parse(c->text, strlen(c->text), "t.mtl", NULL, &mt, &d);
        CHECK_INT(st, c->status);
        CHECK_INT(d.line, c->line);
        CHECK_INT(d.column, col);
        CHECK(strstr(d.message, c->message) != NULL);
        CHECK(mt.n == 0 && mt.items == NULL);
        if (st != c->status || d.line != c->line || d.column != col || !strstr(d.message, c->message))
            fprintf(stderr, "    MTL case %lu: got %d at %d:%d \"%s\"\n", (unsigned long)i, (int)st,
                    d.line, d.column, d.message);
    }
    CHECK_INT(uvt_mtl_parse("\xff\xfen\0", 4, "t.mtl", NULL, &mt, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "UTF-16LE") != NULL);
    CHECK_INT(uvt_mtl_load("/nonexistent/x.mtl", &mt, &d), UVT_ERR_IO);

    /* obj.h's worked example of the refs */
    {
        const char *t = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl red\nf 1 2 3\n"
                        "usemtl blue\nf 1 2 3\nusemtl red\nf 1 2 3\nv 1 1 0\nusemtl blue\nf 1 2 4 3\n"
                        "v 0.5 0.5 0\nf 1 2 4 5 3\n";
        CHECK_INT(uvt_mesh_parse_obj_refs(t, strlen(t), "t.obj", &m, &refs, &d), UVT_OK);
        CHECK_INT(refs.n_mtllibs, 1);
        CHECK_INT(refs.n_materials, 2);
        CHECK_INT(m.n_faces, 4 + 1 + 3);
        if (refs.n_mtllibs == 1 && refs.n_materials == 2 && m.n_faces == 8 && m.face_materials) {
            static const int want[8] = {-1, 0, 1, 0, 1, 1, 1, 1};
            int k;
            CHECK_STR(refs.mtllibs[0].name, "m.mtl");
            CHECK_INT(refs.mtllibs[0].line, 1);
            CHECK_INT(refs.mtllibs[0].column, 8);
            CHECK_STR(refs.materials[0].name, "red");
            CHECK_STR(refs.materials[1].name, "blue");
            CHECK_INT(refs.materials[1].line, 8);
            for (k = 0; k < 8; k++) CHECK_INT(m.face_materials[k], want[k]);
        }
        uvt_mesh_free(&m);
        uvt_obj_refs_free(&refs);
        /* the plain reader ignores both */
        CHECK_INT(parse(t, &m, &d), UVT_OK);
        CHECK(m.face_materials == NULL);
        uvt_mesh_free(&m);
        CHECK_INT(uvt_mesh_parse_obj_refs("usemtl\n", 7, "t.obj", &m, &refs, &d), UVT_ERR_FORMAT);
        CHECK(strstr(d.message, "expected a material name after 'usemtl'") != NULL);
        CHECK(refs.n_materials == 0 && refs.materials == NULL);
        CHECK_INT(uvt_mesh_parse_obj_refs("usemtl a b\n", 11, "t.obj", &m, &refs, &d), UVT_ERR_FORMAT);
        CHECK_INT(d.column, 10);
        CHECK_INT(uvt_mesh_parse_obj_refs("mtllib\n", 7, "t.obj", &m, &refs, &d), UVT_ERR_FORMAT);
        CHECK(strstr(d.message, "MTL file name after 'mtllib'") != NULL);
        CHECK_INT(uvt_mesh_parse_obj_refs("v 1 2 3\n", 8, "t.obj", &m, NULL, &d), UVT_ERR_ARG);
    }
}

static bool write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    bool ok;
    if (!f) return false;
    ok = fwrite(text, 1, strlen(text), f) == strlen(text);
    return fclose(f) == 0 && ok;
}

/* A scene whose mesh takes its materials from the OBJ's MTL file, the
 * override, and the MTL errors with their file:line:column. */
static void test_mtl_scene(void)
{
    char dir[200];
    char p_obj[256], p_mtl[256], p_tex[256], p_scn[256], p_sub[256], want[300];
    const char *obj = "mtllib sub/m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n"
                      "f 1 2 3\nusemtl tex\nf 1/1 2/2 3/3\nusemtl shiny\nf 1 3 4\nf 1 2 3 4\n";
    const char *mtl = "newmtl shiny\nKd 0.2 0.4 0.6\nKs 0.3 0.6 0.9\nNs 50\n"
                      "newmtl tex\nmap_Kd -clamp on t.ppm\nnewmtl unused\nKd 1 0 0\n";
    static const char ppm[] = "P6\n2 1\n255\n\xff\x00\x80\x00\x00\x00";
    uvt_scene s;
    uvt_diag d;
    FILE *f;
    if (!test_tmp_template(dir, sizeof dir, "uvt_test_mtl") || !mkdtemp(dir)) {
        printf("SKIP MTL scene: mkdtemp failed\n");
        return;
    }
    snprintf(p_sub, sizeof p_sub, "%s/sub", dir);
    snprintf(p_obj, sizeof p_obj, "%s/m.obj", dir);
    snprintf(p_mtl, sizeof p_mtl, "%s/sub/m.mtl", dir);
    snprintf(p_tex, sizeof p_tex, "%s/sub/t.ppm", dir);
    snprintf(p_scn, sizeof p_scn, "%s/t.scene", dir);
    if (mkdir(p_sub, 0700) != 0 || !write_text(p_obj, obj) || !write_text(p_mtl, mtl) ||
        !(f = fopen(p_tex, "wb"))) {
        printf("SKIP MTL scene: cannot write files\n");
        return;
    }
    fwrite(ppm, 1, sizeof ppm - 1, f);
    fclose(f);
    /* no 'material': the MTL's */
    write_text(p_scn, "camera eye 0 0 5 look_at 0 0 0\nmesh \"m.obj\"\n");
    memset(&d, 0, sizeof d);
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_OK);
    if (d.message[0]) fprintf(stderr, "    %s:%d:%d: %s\n", d.file, d.line, d.column, d.message);
    CHECK_INT(s.n_meshes, 1);
    CHECK_INT(s.n_materials, 3); /* tex, shiny, and the default for the first face */
    CHECK_INT(s.n_textures, 1);
    if (s.n_meshes == 1 && s.n_materials == 3 && s.meshes[0].face_materials && s.meshes[0].n_faces == 4) {
        const uvt_mesh *me = &s.meshes[0];
        const uvt_material *tx = &s.materials[me->face_materials[1]];
        const uvt_material *sh = &s.materials[me->face_materials[2]];
        const uvt_material *df = &s.materials[me->face_materials[0]];
        CHECK_INT(me->face_materials[3], me->face_materials[2]);
        CHECK_INT(me->material, me->face_materials[0]);
        CHECK(tx->texture == 0 && tx->color.x == 1 && tx->sampler.wrap_u == UVT_WRAP_CLAMP &&
              tx->sampler.wrap_v == UVT_WRAP_CLAMP);
        CHECK(sh->texture == -1 && sh->color.x == UVT_R(0.2) && sh->color.z == UVT_R(0.6));
        CHECK_NEAR(sh->specular, 0.6, 1e-6);
        CHECK(sh->shininess == 50);
        CHECK(df->texture == -1 && df->color.x == UVT_R(0.8));
        /* sRGB-decoded as a scene texture: 0xff -> 1, 0x80 -> 0.2158 */
        if (s.n_textures == 1) CHECK_NEAR(s.textures[0].image.data[2], 0.21586, 1e-4);
    }
    uvt_scene_free(&s);
    /* 'material' on the mesh line overrides the MTL, which is then not read */
    write_text(p_mtl, "this is not an MTL file\n");
    write_text(p_scn, "camera eye 0 0 5 look_at 0 0 0\nmaterial g\nmesh \"m.obj\" material g\n");
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_OK);
    CHECK(s.n_meshes == 1 && s.n_materials == 1 && s.meshes[0].face_materials == NULL);
    uvt_scene_free(&s);
    /* a malformed MTL: its own file:line:column */
    write_text(p_mtl, "newmtl tex\nKd 1 1\n");
    write_text(p_scn, "camera eye 0 0 5 look_at 0 0 0\nmesh \"m.obj\"\n");
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_ERR_FORMAT);
    CHECK_STR(d.file, p_mtl);
    CHECK_INT(d.line, 2);
    CHECK_INT(d.column, 1);
    CHECK(s.n_meshes == 0 && s.n_materials == 0);
    /* a usemtl name the MTL does not define: the OBJ's file:line:column */
    write_text(p_mtl, "newmtl tex\nKd 1 1 1\n");
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_ERR_FORMAT);
    CHECK_STR(d.file, p_obj);
    CHECK_INT(d.line, 12);
    CHECK_INT(d.column, 8);
    CHECK(strstr(d.message, "material 'shiny' is not defined") != NULL);
    /* a missing texture: the MTL's map_Kd line */
    write_text(p_mtl, "newmtl tex\nmap_Kd nothere.ppm\nnewmtl shiny\n");
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_ERR_IO);
    CHECK_STR(d.file, p_mtl);
    CHECK_INT(d.line, 2);
    CHECK_INT(d.column, 8);
    /* a missing MTL: the OBJ's mtllib token */
    remove(p_mtl);
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_ERR_IO);
    CHECK_STR(d.file, p_obj);
    CHECK_INT(d.line, 1);
    CHECK_INT(d.column, 8);
    snprintf(want, sizeof want, "MTL file \"%s\"", p_mtl);
    CHECK(strstr(d.message, want) != NULL);
    /* no usemtl at all and no 'material': the old message */
    write_text(p_obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    CHECK_INT(uvt_scene_load(p_scn, &s, &d), UVT_ERR_FORMAT);
    CHECK(strstr(d.message, "mesh needs 'material name'") != NULL);
    CHECK_INT(d.line, 2);
    remove(p_obj);
    remove(p_tex);
    remove(p_scn);
    rmdir(p_sub);
    rmdir(dir);
}

/* The renderer takes each face's material from face_materials. */
static void test_face_materials_render(void)
{
    uvt_scene sc;
    uvt_mesh m;
    uvt_renderer *r = NULL;
    int a, b, k;
    uvt_scene_init(&sc);
    CHECK_INT(uvt_scene_add_material(&sc, uvt_material_default(), &a), UVT_OK);
    CHECK_INT(uvt_scene_add_material(&sc, uvt_material_default(), &b), UVT_OK);
    memset(&m, 0, sizeof m);
    m.positions = malloc(4 * sizeof *m.positions);
    m.faces = malloc(2 * sizeof *m.faces);
    m.face_materials = malloc(2 * sizeof *m.face_materials);
    if (!m.positions || !m.faces || !m.face_materials) {
        uvt_mesh_free(&m);
        return;
    }
    m.positions[0] = uvt_v3(0, 0, 0);
    m.positions[1] = uvt_v3(1, 0, 0);
    m.positions[2] = uvt_v3(1, 1, 0);
    m.positions[3] = uvt_v3(0, 1, 0);
    m.n_positions = 4;
    for (k = 0; k < 4; k++) m.faces[0].vt[k] = m.faces[0].vn[k] = m.faces[1].vt[k] = m.faces[1].vn[k] = -1;
    m.faces[0].n = m.faces[1].n = 3;
    m.faces[0].v[0] = 0, m.faces[0].v[1] = 1, m.faces[0].v[2] = 2, m.faces[0].v[3] = -1;
    m.faces[1].v[0] = 0, m.faces[1].v[1] = 2, m.faces[1].v[2] = 3, m.faces[1].v[3] = -1;
    m.n_faces = 2;
    m.material = a;
    m.face_materials[0] = -1; /* the mesh's */
    m.face_materials[1] = b;
    CHECK_INT(uvt_scene_add_mesh(&sc, &m, NULL), UVT_OK);
    CHECK_INT(uvt_renderer_new(&sc, &r), UVT_OK);
    if (r) {
        uvt_intersection h;
        uvt_ray ray;
        ray.dir = uvt_v3(0, 0, -1);
        ray.origin = uvt_v3(UVT_R(0.75), UVT_R(0.25), 1);
        CHECK(uvt_renderer_intersect(r, ray, 0, 10, &h) && h.material == a);
        ray.origin = uvt_v3(UVT_R(0.25), UVT_R(0.75), 1);
        CHECK(uvt_renderer_intersect(r, ray, 0, 10, &h) && h.material == b);
        uvt_renderer_free(r);
    }
    /* an entry out of range is refused by uvt_scene_add_mesh */
    memset(&m, 0, sizeof m);
    m.positions = malloc(3 * sizeof *m.positions);
    m.faces = malloc(sizeof *m.faces);
    m.face_materials = malloc(sizeof *m.face_materials);
    if (m.positions && m.faces && m.face_materials) {
        for (k = 0; k < 3; k++) m.positions[k] = uvt_v3((uvt_real)(k == 1), (uvt_real)(k == 2), 0);
        m.n_positions = 3;
        m.faces[0] = sc.meshes[0].faces[0];
        m.n_faces = 1;
        m.material = a;
        m.face_materials[0] = 2;
        {
            uvt_diag d;
            memset(&d, 0, sizeof d);
            CHECK_INT(uvt_scene_add_mesh(&sc, &m, &d), UVT_ERR_ARG);
            CHECK_STR(d.message, "face 0: material 2 does not exist (the scene has 2; -1 is the "
                                 "mesh's material)");
            CHECK(m.face_materials == NULL && m.positions == NULL);
        }
        CHECK_INT(sc.n_meshes, 1);
    } else {
        uvt_mesh_free(&m);
    }
    uvt_scene_free(&sc);
}

/* mesh.h: uvt_mesh_init, and its worked example, the unit square as one
 * quad or as two triangles: the point <0.25 0.5 0> reads (u, v) =
 * (0.25, 0.5) either way. */
static void test_mesh_header(void)
{
    static const uvt_vec3 pos[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    static const uvt_vec2 uvs[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    int split;
    uvt_mesh m;
    memset(&m, 0x5a, sizeof m);
    uvt_mesh_init(&m);
    CHECK(m.positions == NULL && m.uvs == NULL && m.normals == NULL && m.faces == NULL &&
          m.face_materials == NULL);
    CHECK(m.n_positions == 0 && m.n_uvs == 0 && m.n_normals == 0 && m.n_faces == 0);
    CHECK_INT(m.material, -1);
    uvt_mesh_init(NULL);
    uvt_mesh_free(&m); /* an initialized mesh frees as a no-op */
    {
        /* No text at all reads as an empty file in all three readers
         * (reader.c; NULL + 0 is undefined in C, UBSan reports it). */
        uvt_diag d;
        uvt_mtl mt;
        memset(&d, 0, sizeof d);
        CHECK_INT(uvt_mesh_parse_obj(NULL, 0, "t.obj", &m, &d), UVT_OK);
        CHECK(m.n_faces == 0 && m.faces == NULL);
        CHECK_INT(uvt_mtl_parse(NULL, 0, "t.mtl", NULL, &mt, &d), UVT_OK);
        CHECK(mt.n == 0);
        uvt_mtl_free(&mt);
        CHECK_INT(uvt_mesh_parse_obj(NULL, 5, "t.obj", &m, &d), UVT_ERR_ARG);
        CHECK_STR(d.message, "no text to parse");
    }
    CHECK(m.positions == NULL && m.material == -1);
    for (split = 0; split < 2; split++) {
        uvt_scene s;
        uvt_renderer *r = NULL;
        uvt_intersection sh;
        int k, f;
        uvt_mesh_init(&m);
        m.positions = malloc(sizeof pos);
        m.uvs = malloc(sizeof uvs);
        m.faces = calloc(2, sizeof *m.faces);
        if (!m.positions || !m.uvs || !m.faces) {
            CHECK(!"out of memory");
            uvt_mesh_free(&m);
            return;
        }
        memcpy(m.positions, pos, sizeof pos);
        memcpy(m.uvs, uvs, sizeof uvs);
        m.n_positions = m.n_uvs = 4;
        m.n_faces = split ? 2 : 1;
        for (f = 0; f < (int)m.n_faces; f++) {
            /* one quad {0 1 2 3}, or the triangles {0 1 2} and {0 2 3} */
            static const int32_t corners[3][4] = {{0, 1, 2, 3}, {0, 1, 2, -1}, {0, 2, 3, -1}};
            const int32_t *c = corners[split ? 1 + f : 0];
            m.faces[f].n = split ? 3 : 4;
            for (k = 0; k < 4; k++) {
                m.faces[f].v[k] = m.faces[f].vt[k] = c[k];
                m.faces[f].vn[k] = -1;
            }
        }
        uvt_scene_init(&s);
        CHECK_INT(uvt_scene_add_mesh(&s, &m, NULL), UVT_OK);
        CHECK_INT(uvt_renderer_new(&s, &r), UVT_OK);
        CHECK(uvt_renderer_intersect(r, uvt_ray_make(uvt_v3(UVT_R(0.25), UVT_R(0.5), 1), uvt_v3(0, 0, -1)),
                                     0, UVT_REAL_MAX, &sh));
        CHECK_NEAR(sh.uv.x, 0.25, 4 * UVT_REAL_EPSILON);
        CHECK_NEAR(sh.uv.y, 0.5, 4 * UVT_REAL_EPSILON);
        CHECK_INT(sh.kind, split ? UVT_KIND_TRIANGLE : UVT_KIND_QUAD);
        CHECK_INT((int)sh.face, split ? 1 : 0); /* y > x: the second triangle */
        uvt_renderer_free(r);
        uvt_scene_free(&s);
    }
}

int main(void)
{
    printf("test_obj (uvt_real = %s)\n", UVT_REAL_NAME);
    test_forms();
    test_relative_and_fan();
    test_polygons();
    test_polygons_degenerate();
    test_split_quads();
    test_mesh_header();
    test_continuation();
    test_mtl();
    test_mtl_scene();
    test_face_materials_render();
    test_layout();
    test_numbers();
    test_errors();
    test_limits();
    test_normals_flat();
    test_normals_cube();
    test_normals_sphere();
    test_normals_skew_quad();
    test_normals_degenerate();
    test_spot();
    test_mutations();
    return check_done();
}
