/* scene_read.c - reading the line-oriented scene format of
 * examples/scenes/README.md into a uvt_scene (uvt_scene_parse,
 * uvt_scene_load).
 *
 * The reader validates each line as UTF-8 without control characters,
 * splits it into words and quoted strings, and checks every statement
 * against the grammar before it touches the scene; the first error stops
 * the load, frees the half-built scene and names file:line:column. What it
 * shares with the OBJ and MTL readers (the failure function, the number
 * messages) is in reader.h; the scene itself is built through the
 * uvt_scene_add_* functions of scene.c.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "reader.h"
#include "scene_internal.h"
#include "uvtrace/imageio.h"
#include "uvtrace/obj.h"
#include "uvtrace/scene.h"

/* ---- The reader ---------------------------------------------------------- */

/* A name table: open addressing on an FNV-1a hash, so that a scene with
 * many materials is still read in linear time. */
typedef struct sc_name {
    char name[UVT_SCENE_MAX_NAME + 1];
    int line;
} sc_name;

typedef struct sc_names {
    sc_name *items; /* item i is the texture / material with index i */
    size_t n, cap;
    int32_t *slots; /* item index + 1, 0 = empty */
    size_t n_slots;
} sc_names;

typedef struct sc_parser {
    uvt__reader r; /* name, diag, line */
    const char *base_dir;
    unsigned flags;
    uvt_scene *scene;
    uvt__token *tok;
    size_t n_tok, cap_tok, pos;
    sc_names textures, materials;
    int camera_line, background_line, ambient_line;
} sc_parser;

static uvt_status sc_item_fail(sc_parser *p, uvt_status st, int col, const char *what)
{
    if (st == UVT_ERR_LIMIT)
        return uvt__reader_fail(&p->r, st, col, "too many %s (at most %ld)", what,
                                (long)UVT_SCENE_MAX_ITEMS);
    if (st == UVT_ERR_NOMEM) return uvt__reader_fail(&p->r, st, col, "out of memory");
    return uvt__reader_fail(&p->r, st, col, "invalid %s", what);
}

/* The Levenshtein distance between a and b (each at most 63 bytes),
 * for "did you mean" hints. */
static size_t sc_edit_distance(const char *a, size_t na, const char *b, size_t nb)
{
    size_t row[64], i, j;
    if (na > 63 || nb > 63) return 1000;
    for (j = 0; j <= nb; j++) row[j] = j;
    for (i = 1; i <= na; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (j = 1; j <= nb; j++) {
            size_t up = row[j];
            size_t best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[nb];
}

/* The closest candidate within distance 2 (less than the word's length), or
 * NULL. */
static const char *sc_suggest(const uvt__token *t, const char *const *cands, size_t n_cands)
{
    const char *best = NULL;
    size_t best_d = 3, i;
    for (i = 0; i < n_cands; i++) {
        size_t d = sc_edit_distance(t->s, t->n, cands[i], strlen(cands[i]));
        if (d < best_d && d < t->n) best_d = d, best = cands[i];
    }
    return best;
}

static uvt_status sc_unknown(sc_parser *p, const uvt__token *t, const char *what,
                             const char *const *cands, size_t n_cands)
{
    const char *hint;
    if (t->string)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "expected %s, got a quoted string",
                                what);
    hint = sc_suggest(t, cands, n_cands);
    if (hint)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                "unknown %s '%.*s' (did you mean '%s'?)", what, UVT__SHOW(t), hint);
    return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "unknown %s '%.*s'", what, UVT__SHOW(t));
}

/* -- names -- */

static uint32_t sc_hash(const char *s, size_t n)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) h = (h ^ (unsigned char)s[i]) * 16777619u;
    return h;
}

static int sc_names_find(const sc_names *t, const char *s, size_t n)
{
    size_t i;
    if (!t->n_slots) return -1;
    for (i = sc_hash(s, n) & (t->n_slots - 1);; i = (i + 1) & (t->n_slots - 1)) {
        int32_t k = t->slots[i];
        if (k == 0) return -1;
        if (strlen(t->items[k - 1].name) == n && memcmp(t->items[k - 1].name, s, n) == 0)
            return k - 1;
    }
}

static uvt_status sc_names_add(sc_names *t, const char *s, size_t n, int line)
{
    size_t i;
    if (t->n == t->cap) {
        size_t ncap = t->cap ? 2 * t->cap : 16, bytes;
        sc_name *q;
        if (!uvt__mul_size(ncap, sizeof *q, &bytes)) return UVT_ERR_NOMEM;
        q = realloc(t->items, bytes);
        if (!q) return UVT_ERR_NOMEM;
        t->items = q;
        t->cap = ncap;
    }
    if (2 * (t->n + 1) > t->n_slots) { /* keep the table at most half full */
        size_t ns = t->n_slots ? 2 * t->n_slots : 32, k;
        int32_t *slots = calloc(ns, sizeof *slots);
        if (!slots) return UVT_ERR_NOMEM;
        for (k = 0; k < t->n; k++) {
            const char *nm = t->items[k].name;
            for (i = sc_hash(nm, strlen(nm)) & (ns - 1); slots[i]; i = (i + 1) & (ns - 1)) {
            }
            slots[i] = (int32_t)(k + 1);
        }
        free(t->slots);
        t->slots = slots;
        t->n_slots = ns;
    }
    memcpy(t->items[t->n].name, s, n);
    t->items[t->n].name[n] = '\0';
    t->items[t->n].line = line;
    for (i = sc_hash(s, n) & (t->n_slots - 1); t->slots[i]; i = (i + 1) & (t->n_slots - 1)) {
    }
    t->slots[i] = (int32_t)(t->n + 1);
    t->n++;
    return UVT_OK;
}

static void sc_names_free(sc_names *t)
{
    free(t->items);
    free(t->slots);
}

/* The nearest defined name, for "undefined material 'rde' (did you mean
 * 'red'?)"; only looked for on the error path. */
static const char *sc_names_suggest(const sc_names *t, const uvt__token *tok)
{
    const char *best = NULL;
    size_t best_d = 3, i;
    for (i = 0; i < t->n; i++) {
        size_t d = sc_edit_distance(tok->s, tok->n, t->items[i].name, strlen(t->items[i].name));
        if (d < best_d && d < tok->n) best_d = d, best = t->items[i].name;
    }
    return best;
}

/* -- the line -- */

/* Checks that [s, e) is UTF-8 (RFC 3629: no overlongs, no surrogates, at
 * most U+10FFFF) with no control characters but tab. */
static uvt_status sc_check_bytes(sc_parser *p, const char *line, const char *e)
{
    const unsigned char *s = (const unsigned char *)line, *u = (const unsigned char *)e;
    while (s < u) {
        unsigned c = *s;
        size_t len, k;
        unsigned cp, min;
        if (c < 0x80) {
            if ((c < 0x20 && c != '\t') || c == 0x7f)
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT,
                                        (int)(s - (const unsigned char *)line) + 1,
                                        "control character 0x%02x (is this a binary file?)", c);
            s++;
            continue;
        }
        if (c >= 0xc2 && c <= 0xdf) len = 2, cp = c & 0x1f, min = 0x80;
        else if (c >= 0xe0 && c <= 0xef) len = 3, cp = c & 0x0f, min = 0x800;
        else if (c >= 0xf0 && c <= 0xf4) len = 4, cp = c & 0x07, min = 0x10000;
        else goto bad;
        if ((size_t)(u - s) < len) goto bad;
        for (k = 1; k < len; k++) {
            if ((s[k] & 0xc0) != 0x80) goto bad;
            cp = (cp << 6) | (s[k] & 0x3fu);
        }
        if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) goto bad;
        s += len;
        continue;
    bad:
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, (int)(s - (const unsigned char *)line) + 1,
                                "invalid UTF-8 byte 0x%02x (save the file as UTF-8)", c);
    }
    return UVT_OK;
}

static uvt_status uvt__tokenize(sc_parser *p, const char *line, const char *e)
{
    const char *s = line;
    p->n_tok = 0;
    p->pos = 0;
    for (;;) {
        uvt__token t;
        while (s < e && (*s == ' ' || *s == '\t')) s++;
        if (s == e || *s == '#') return UVT_OK;
        t.col = (int)(s - line) + 1;
        if (*s == '"') {
            const char *q = s + 1;
            while (q < e && *q != '"') q++;
            if (q == e) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t.col,
                                                "unterminated string");
            t.s = s + 1;
            t.n = (size_t)(q - s - 1);
            t.string = true;
            s = q + 1;
            if (s < e && *s != ' ' && *s != '\t' && *s != '#')
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, (int)(s - line) + 1,
                                        "expected a space after the closing quote");
        } else {
            const char *b = s;
            while (s < e && *s != ' ' && *s != '\t' && *s != '#' && *s != '"') s++;
            if (s < e && *s == '"')
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, (int)(s - line) + 1,
                                        "expected a space before the opening quote");
            t.s = b;
            t.n = (size_t)(s - b);
            t.string = false;
        }
        if (p->n_tok == p->cap_tok) {
            size_t ncap = p->cap_tok ? 2 * p->cap_tok : 32;
            uvt__token *q = realloc(p->tok, ncap * sizeof *q);
            if (!q) return uvt__reader_fail(&p->r, UVT_ERR_NOMEM, t.col, "out of memory");
            p->tok = q;
            p->cap_tok = ncap;
        }
        p->tok[p->n_tok++] = t;
    }
}

static const uvt__token *sc_peek(const sc_parser *p)
{
    return p->pos < p->n_tok ? &p->tok[p->pos] : NULL;
}

static const uvt__token *sc_next(sc_parser *p)
{
    return p->pos < p->n_tok ? &p->tok[p->pos++] : NULL;
}

/* The column just past the last token, where a missing one would go. */
static int sc_end_col(const sc_parser *p)
{
    const uvt__token *t;
    if (!p->n_tok) return 1;
    t = &p->tok[p->n_tok - 1];
    return t->col + (int)t->n + (t->string ? 2 : 0);
}

/* -- numbers -- */

/* Does the token start like a number? Names and keywords start with a
 * letter or '_', so this never takes one of them for a number (except
 * nan and inf, which are numbers the reader rejects). */
static bool sc_numberish(const uvt__token *t)
{
    char c;
    if (!t || t->string || t->n == 0) return false;
    c = t->s[0];
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' ||
           uvt__nonfinite_word(t->s, t->n);
}

/* Reads the numbers after keyword kw: all the number-like tokens that
 * follow (so that a count error says how many there were), which must be
 * exactly `want` or, when want2 > 0, want2 of them. cols (may be NULL)
 * receives their columns. */
static uvt_status sc_numbers2(sc_parser *p, const uvt__token *kw, int want, int want2, uvt_real *x,
                              int *cols, int *got_out)
{
    int got = 0, max = want > want2 ? want : want2;
    while (sc_numberish(sc_peek(p))) {
        const uvt__token *t = sc_next(p);
        uvt_real v = 0;
        uvt_status st = uvt__reader_number(&p->r, t, &v);
        if (st) return st;
        if (got < max) {
            x[got] = v;
            if (cols) cols[got] = t->col;
        }
        got++;
    }
    if (got != want && (want2 <= 0 || got != want2))
        return uvt__reader_count_fail(&p->r, kw, want, want2, got);
    if (got_out) *got_out = got;
    return UVT_OK;
}

static uvt_status sc_numbers(sc_parser *p, const uvt__token *kw, int want, uvt_real *x, int *cols)
{
    return sc_numbers2(p, kw, want, 0, x, cols, NULL);
}

static uvt_status sc_vec3(sc_parser *p, const uvt__token *kw, uvt_vec3 *v, int *cols)
{
    uvt_real x[3];
    uvt_status st = sc_numbers(p, kw, 3, x, cols);
    if (!st) *v = uvt_v3(x[0], x[1], x[2]);
    return st;
}

/* Three colour components, each >= 0. */
static uvt_status sc_rgb(sc_parser *p, const uvt__token *kw, uvt_vec3 *c)
{
    uvt_real x[3];
    int cols[3], k;
    uvt_status st = sc_numbers(p, kw, 3, x, cols);
    if (st) return st;
    for (k = 0; k < 3; k++)
        if (!(x[k] >= 0))
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[k],
                                    "colour components must be >= 0, got %.*s",
                                    UVT__SHOW(&p->tok[p->pos - 3 + (size_t)k]));
    *c = uvt_v3(x[0], x[1], x[2]);
    return UVT_OK;
}

/* Camera width or height: digits only, in 1..UVT_SCENE_MAX_SIZE. */
static uvt_status sc_size(sc_parser *p, const uvt__token *t, const char *what, int *out)
{
    long v = 0;
    size_t i;
    for (i = 0; i < t->n; i++) {
        if (t->s[i] < '0' || t->s[i] > '9')
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                    "image %s must be a whole number, got '%.*s'", what,
                                    UVT__SHOW(t));
        if (v <= UVT_SCENE_MAX_SIZE) v = v * 10 + (t->s[i] - '0');
    }
    if (v < 1)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                "image %s must be in 1..%d, got %.*s", what, UVT_SCENE_MAX_SIZE,
                                UVT__SHOW(t));
    if (v > UVT_SCENE_MAX_SIZE)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, t->col, "image %s must be in 1..%d, got %.*s",
                                what, UVT_SCENE_MAX_SIZE, UVT__SHOW(t));
    *out = (int)v;
    return UVT_OK;
}

/* -- names and paths -- */

static uvt_status sc_name_token(sc_parser *p, const uvt__token *kw, const char *what,
                                const uvt__token **out)
{
    const uvt__token *t = sc_next(p);
    size_t i;
    if (!t || sc_numberish(t))
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t ? t->col : sc_end_col(p),
                                "expected a %s name after '%.*s'", what, UVT__SHOW(kw));
    if (t->string)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                "a %s name is written without quotes", what);
    if (t->n > UVT_SCENE_MAX_NAME)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, t->col, "%s name is longer than %d bytes",
                                what, UVT_SCENE_MAX_NAME);
    for (i = 0; i < t->n; i++) {
        char c = t->s[i];
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
                  (i > 0 && ((c >= '0' && c <= '9') || c == '.' || c == '-'));
        if (!ok)
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                    "'%.*s' is not a valid %s name (letters, digits, '_', '.', '-', "
                                    "starting with a letter or '_')",
                                    UVT__SHOW(t), what);
    }
    *out = t;
    return UVT_OK;
}

/* Looks a name up; "undefined material 'rde' (did you mean 'red'?)". */
static uvt_status sc_lookup(sc_parser *p, const sc_names *names, const uvt__token *kw,
                            const char *what, int *index)
{
    const uvt__token *t;
    const char *hint;
    uvt_status st = sc_name_token(p, kw, what, &t);
    if (st) return st;
    *index = sc_names_find(names, t->s, t->n);
    if (*index >= 0) return UVT_OK;
    hint = sc_names_suggest(names, t);
    if (hint)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                "undefined %s '%.*s' (did you mean '%s'?)", what, UVT__SHOW(t),
                                hint);
    return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                            "undefined %s '%.*s' (define it on a line above)", what, UVT__SHOW(t));
}

/* The path token after kw, resolved against base_dir; *out is malloc'd. */
static uvt_status sc_path(sc_parser *p, const uvt__token *kw, const uvt__token **tok_out, char **out)
{
    const uvt__token *t = sc_next(p);
    uvt_status st;
    char *r;
    if (!t || !t->string)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t ? t->col : sc_end_col(p),
                                "expected a quoted path after '%.*s', like \"%s\"", UVT__SHOW(kw),
                                uvt__token_is(kw, "mesh") ? "model.obj" : "image.ppm");
    if (t->n == 0) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "empty path");
    if (t->n > UVT_SCENE_MAX_PATH)
        return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, t->col, "path is longer than %d bytes",
                                UVT_SCENE_MAX_PATH);
    st = uvt__join_path(p->base_dir, t->s, t->n, UVT_SCENE_MAX_PATH, &r);
    if (st == UVT_ERR_LIMIT)
        return uvt__reader_fail(&p->r, st, t->col, "resolved path is longer than %d bytes",
                                UVT_SCENE_MAX_PATH);
    if (st) return uvt__reader_fail(&p->r, st, t->col, "out of memory");
    *tok_out = t;
    *out = r;
    return UVT_OK;
}

/* "'eye' given twice" */
static uvt_status sc_once(sc_parser *p, const uvt__token *t, bool *seen)
{
    if (*seen) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "'%.*s' given twice",
                                       UVT__SHOW(t));
    *seen = true;
    return UVT_OK;
}

static uvt_status sc_at_most_once(sc_parser *p, const uvt__token *kw, int *first_line)
{
    if (*first_line)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "second '%.*s' statement (the first is on line %d)", UVT__SHOW(kw),
                                *first_line);
    *first_line = p->r.line;
    return UVT_OK;
}

/* -- statements -- */

static uvt_status sc_camera(sc_parser *p, const uvt__token *kw)
{
    static const char *const keys[] = {"eye", "look_at", "up", "fov", "size"};
    uvt_camera cam = p->scene->camera;
    bool seen[5] = {false, false, false, false, false};
    int cols[5] = {0, 0, 0, 0, 0};
    uvt_vec3 view, nv, nu, c;
    uvt_status st = sc_at_most_once(p, kw, &p->camera_line);
    const uvt__token *t;
    int k;
    if (st) return st;
    cam.up = uvt_v3(0, 1, 0);
    cam.vfov_deg = 45;
    cam.width = 640;
    cam.height = 480;
    while ((t = sc_next(p)) != NULL) {
        for (k = 0; k < 5 && !uvt__token_is(t, keys[k]); k++) {
        }
        if (k == 5) return sc_unknown(p, t, "camera parameter", keys, 5);
        if ((st = sc_once(p, t, &seen[k])) != UVT_OK) return st;
        cols[k] = t->col;
        if (k == 0) st = sc_vec3(p, t, &cam.eye, NULL);
        else if (k == 1) st = sc_vec3(p, t, &cam.look_at, NULL);
        else if (k == 2) st = sc_vec3(p, t, &cam.up, NULL);
        else if (k == 3) {
            int col;
            st = sc_numbers(p, t, 1, &cam.vfov_deg, &col);
            if (!st && !(cam.vfov_deg > 0 && cam.vfov_deg < 180))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                                        "fov must be in (0, 180) degrees, got %.*s",
                                        UVT__SHOW(&p->tok[p->pos - 1]));
        } else {
            const uvt__token *w, *h;
            int got = 0;
            while (p->pos + (size_t)got < p->n_tok && sc_numberish(&p->tok[p->pos + (size_t)got]))
                got++;
            if (got != 2)
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                        "expected 2 numbers after 'size', got %d", got);
            w = sc_next(p);
            h = sc_next(p);
            st = sc_size(p, w, "width", &cam.width);
            if (!st) st = sc_size(p, h, "height", &cam.height);
        }
        if (st) return st;
    }
    if (!seen[0]) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                          "camera needs 'eye x y z'");
    if (!seen[1]) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                          "camera needs 'look_at x y z'");
    view = uvt_v3_sub(cam.look_at, cam.eye);
    nv = uvt_v3_normalize(view);
    if (nv.x == 0 && nv.y == 0 && nv.z == 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[1],
                                "'look_at' equals 'eye' (or is out of range): no view direction");
    nu = uvt_v3_normalize(cam.up);
    if (nu.x == 0 && nu.y == 0 && nu.z == 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[2], "'up' is the zero vector");
    /* |nv x nu| is the sine of the angle between them; below 1e-4 (0.006
     * degrees) the camera's right vector nv x nu has no reliable direction. */
    c = uvt_v3_cross(nv, nu);
    if (uvt_v3_length(c) < UVT_R(1e-4)) {
        if (seen[2])
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[2],
                                    "'up' is parallel to the view direction");
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "the default up 0 1 0 is parallel to the view direction: give 'up'");
    }
    p->scene->camera = cam;
    return UVT_OK;
}

static uvt_status sc_light(sc_parser *p, const uvt__token *kw)
{
    static const char *const kinds[] = {"point", "directional"};
    static const char *const keys[] = {"color"};
    const uvt__token *t = sc_next(p);
    uvt_light light;
    int cols[3];
    bool seen = false;
    uvt_status st;
    memset(&light, 0, sizeof light);
    light.color = uvt_v3(1, 1, 1);
    if (!t)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, sc_end_col(p),
                                "expected 'point' or 'directional' after 'light'");
    if (uvt__token_is(t, "point")) {
        light.kind = UVT_LIGHT_POINT;
        st = sc_vec3(p, t, &light.position, cols);
    } else if (uvt__token_is(t, "directional")) {
        light.kind = UVT_LIGHT_DIRECTIONAL;
        st = sc_vec3(p, t, &light.direction, cols);
        if (!st && light.direction.x == 0 && light.direction.y == 0 && light.direction.z == 0)
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[0],
                                    "a directional light needs a non-zero direction");
    } else {
        return sc_unknown(p, t, "light kind", kinds, 2);
    }
    if (st) return st;
    while ((t = sc_next(p)) != NULL) {
        if (!uvt__token_is(t, "color")) return sc_unknown(p, t, "light parameter", keys, 1);
        if ((st = sc_once(p, t, &seen)) != UVT_OK) return st;
        if ((st = sc_rgb(p, t, &light.color)) != UVT_OK) return st;
    }
    st = uvt_scene_add_light(p->scene, light);
    if (st == UVT_ERR_ARG)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "the light's direction is out of range");
    if (st) return sc_item_fail(p, st, kw->col, "lights");
    return UVT_OK;
}

static uvt_status sc_texture(sc_parser *p, const uvt__token *kw)
{
    const uvt__token *name, *pt, *t;
    char *path = NULL;
    unsigned io_flags = 0;
    uvt_image img;
    int dup, index;
    uvt_status st = sc_name_token(p, kw, "texture", &name);
    if (st) return st;
    dup = sc_names_find(&p->textures, name->s, name->n);
    if (dup >= 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, name->col,
                                "texture '%.*s' is already defined (line %d)", UVT__SHOW(name),
                                p->textures.items[dup].line);
    if ((st = sc_path(p, kw, &pt, &path)) != UVT_OK) return st;
    if ((t = sc_next(p)) != NULL) {
        static const char *const keys[] = {"raw"};
        if (!uvt__token_is(t, "raw")) {
            free(path);
            return sc_unknown(p, t, "texture option", keys, 1);
        }
        io_flags = UVT_IO_RAW;
        if ((t = sc_next(p)) != NULL) {
            free(path);
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "unexpected '%.*s' after 'raw'",
                                    UVT__SHOW(t));
        }
    }
    memset(&img, 0, sizeof img);
    img.data = NULL;
    if (!(p->flags & UVT_SCENE_NO_FILES)) {
        uvt_diag idiag;
        char why[256];
        if (!uvt__openable(path, why, sizeof why)) {
            st = uvt__reader_fail(&p->r, UVT_ERR_IO, pt->col, "cannot open texture \"%s\": %s",
                                  path, why);
            free(path);
            return st;
        }
        memset(&idiag, 0, sizeof idiag);
        st = uvt_image_load(path, io_flags, &img, &idiag);
        if (st) {
            uvt_status r = uvt__reader_fail(&p->r, st, pt->col, "cannot load texture \"%s\": %s",
                                            path,
                                            idiag.message[0] ? idiag.message : uvt_strerror(st));
            free(path);
            return r;
        }
    }
    st = uvt__scene_push_texture(p->scene, img, path, &index);
    if (st) return sc_item_fail(p, st, kw->col, "textures");
    if (sc_names_add(&p->textures, name->s, name->n, p->r.line))
        return uvt__reader_fail(&p->r, UVT_ERR_NOMEM, kw->col, "out of memory");
    return UVT_OK;
}

static bool sc_wrap_word(const uvt__token *t, uvt_wrap *w)
{
    if (uvt__token_is(t, "repeat")) *w = UVT_WRAP_REPEAT;
    else if (uvt__token_is(t, "clamp")) *w = UVT_WRAP_CLAMP;
    else if (uvt__token_is(t, "mirror")) *w = UVT_WRAP_MIRROR;
    else return false;
    return true;
}

static uvt_status sc_material(sc_parser *p, const uvt__token *kw)
{
    static const char *const keys[] = {"color",    "texture",   "filter",    "wrap",
                                       "specular", "shininess", "anisotropy"};
    uvt_material m = uvt_material_default();
    bool seen[7] = {false, false, false, false, false, false, false};
    const uvt__token *name, *t;
    int dup, index;
    uvt_status st = sc_name_token(p, kw, "material", &name);
    if (st) return st;
    dup = sc_names_find(&p->materials, name->s, name->n);
    if (dup >= 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, name->col,
                                "material '%.*s' is already defined (line %d)", UVT__SHOW(name),
                                p->materials.items[dup].line);
    while ((t = sc_next(p)) != NULL) {
        int k, col;
        for (k = 0; k < 7 && !uvt__token_is(t, keys[k]); k++) {
        }
        if (k == 7) return sc_unknown(p, t, "material parameter", keys, 7);
        if ((st = sc_once(p, t, &seen[k])) != UVT_OK) return st;
        if (k == 0) {
            st = sc_rgb(p, t, &m.color);
        } else if (k == 1) {
            st = sc_lookup(p, &p->textures, t, "texture", &m.texture);
        } else if (k == 2) {
            const uvt__token *w = sc_next(p);
            if (uvt__token_is(w, "nearest")) m.sampler.filter = UVT_FILTER_NEAREST;
            else if (uvt__token_is(w, "bilinear")) m.sampler.filter = UVT_FILTER_BILINEAR;
            else if (uvt__token_is(w, "trilinear")) m.sampler.filter = UVT_FILTER_TRILINEAR;
            else if (uvt__token_is(w, "ewa")) m.sampler.filter = UVT_FILTER_EWA;
            else
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, w ? w->col : sc_end_col(p),
                                        "expected 'nearest', 'bilinear', 'trilinear' or 'ewa' after 'filter'");
        } else if (k == 3) {
            const uvt__token *w = sc_next(p);
            if (!sc_wrap_word(w, &m.sampler.wrap_u))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, w ? w->col : sc_end_col(p),
                                        "expected 'repeat', 'clamp' or 'mirror' after 'wrap'");
            m.sampler.wrap_v = m.sampler.wrap_u;
            if (sc_wrap_word(sc_peek(p), &m.sampler.wrap_v)) p->pos++;
        } else if (k == 4) {
            st = sc_numbers(p, t, 1, &m.specular, &col);
            if (!st && !(m.specular >= 0))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                                        "specular must be >= 0, got %.*s",
                                        UVT__SHOW(&p->tok[p->pos - 1]));
        } else if (k == 5) {
            st = sc_numbers(p, t, 1, &m.shininess, &col);
            if (!st && !(m.shininess > 0))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                                        "shininess must be > 0, got %.*s",
                                        UVT__SHOW(&p->tok[p->pos - 1]));
        } else {
            uvt_real a;
            st = sc_numbers(p, t, 1, &a, &col);
            if (!st && !(a >= 1 && a <= UVT_MAX_ANISOTROPY))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col,
                                        "anisotropy must be from 1 to %d, got %.*s",
                                        UVT_MAX_ANISOTROPY, UVT__SHOW(&p->tok[p->pos - 1]));
            m.sampler.max_anisotropy = (float)a;
        }
        if (st) return st;
    }
    if (!seen[0] && m.texture >= 0) m.color = uvt_v3(1, 1, 1);
    st = uvt_scene_add_material(p->scene, m, &index);
    if (st) return sc_item_fail(p, st, kw->col, "materials");
    if (sc_names_add(&p->materials, name->s, name->n, p->r.line))
        return uvt__reader_fail(&p->r, UVT_ERR_NOMEM, kw->col, "out of memory");
    return UVT_OK;
}

static uvt_status sc_sphere(sc_parser *p, const uvt__token *kw)
{
    static const char *const keys[] = {"center", "radius", "material"};
    bool seen[3] = {false, false, false};
    uvt_sphere_object s;
    const uvt__token *t;
    uvt_status st;
    memset(&s, 0, sizeof s);
    while ((t = sc_next(p)) != NULL) {
        int k, col;
        for (k = 0; k < 3 && !uvt__token_is(t, keys[k]); k++) {
        }
        if (k == 3) return sc_unknown(p, t, "sphere parameter", keys, 3);
        if ((st = sc_once(p, t, &seen[k])) != UVT_OK) return st;
        if (k == 0) {
            st = sc_vec3(p, t, &s.sphere.center, NULL);
        } else if (k == 1) {
            st = sc_numbers(p, t, 1, &s.sphere.radius, &col);
            if (!st && !(s.sphere.radius > 0))
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, col, "radius must be > 0, got %.*s",
                                        UVT__SHOW(&p->tok[p->pos - 1]));
        } else {
            st = sc_lookup(p, &p->materials, t, "material", &s.material);
        }
        if (st) return st;
    }
    if (!seen[0]) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                          "sphere needs 'center x y z'");
    if (!seen[1]) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                          "sphere needs 'radius r'");
    if (!seen[2]) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                          "sphere needs 'material name'");
    st = uvt_scene_add_sphere(p->scene, s);
    if (st) return sc_item_fail(p, st, kw->col, "spheres");
    return UVT_OK;
}

/* triangle / quad: 3 or 4 corners "v x y z [uv u v]" and a material. */
static uvt_status sc_face(sc_parser *p, const uvt__token *kw, int corners)
{
    static const char *const keys[] = {"material", "v", "uv"};
    const char *what = corners == 3 ? "triangle" : "quad";
    uvt_vec3 pos[4];
    uvt_vec2 uv[4];
    bool has_uv[4] = {false, false, false, false}, seen_mat = false;
    int n = 0, material = -1, k;
    const uvt__token *t;
    uvt_status st;
    while ((t = sc_next(p)) != NULL) {
        if (uvt__token_is(t, "material")) {
            if ((st = sc_once(p, t, &seen_mat)) != UVT_OK) return st;
            st = sc_lookup(p, &p->materials, t, "material", &material);
        } else if (uvt__token_is(t, "v")) {
            if (n == corners)
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                        "a %s has exactly %d corners: one 'v' too many", what,
                                        corners);
            st = sc_vec3(p, t, &pos[n], NULL);
            n++;
        } else if (uvt__token_is(t, "uv")) {
            uvt_real x[2];
            if (n == 0 || has_uv[n - 1])
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                        "'uv' must follow a corner's 'v x y z'");
            st = sc_numbers(p, t, 2, x, NULL);
            if (st) return st;
            uv[n - 1] = uvt_v2(x[0], x[1]);
            has_uv[n - 1] = true;
        } else {
            return sc_unknown(p, t, corners == 3 ? "triangle parameter" : "quad parameter", keys, 3);
        }
        if (st) return st;
    }
    if (n < corners)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                "a %s needs %d corners ('v x y z'), got %d", what, corners, n);
    for (k = 1; k < corners; k++)
        if (has_uv[k] != has_uv[0])
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                    "give 'uv' on every corner of the %s or on none (corner %d differs)",
                                    what, has_uv[0] ? k + 1 : 1);
    if (!seen_mat) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                           "%s needs 'material name'", what);
    st = corners == 3 ? uvt_scene_add_triangle(p->scene, pos, has_uv[0] ? uv : NULL, material, NULL)
                      : uvt_scene_add_quad(p->scene, pos, has_uv[0] ? uv : NULL, material, NULL);
    if (st) return sc_item_fail(p, st, kw->col, "meshes");
    return UVT_OK;
}

/* cos and sin of an angle in degrees, exact at multiples of 90 degrees (so
 * that rotate_y 180 maps (1, 0, 0) to exactly (-1, 0, 0)). */
static void sc_cos_sin_deg(uvt_real deg, uvt_real *c, uvt_real *s)
{
    double r = fmod((double)deg, 360.0), a;
    if (r < 0) r += 360.0;
    if (r == 0) *c = 1, *s = 0;
    else if (r == 90) *c = 0, *s = 1;
    else if (r == 180) *c = -1, *s = 0;
    else if (r == 270) *c = 0, *s = -1;
    else {
        a = r * (3.14159265358979323846 / 180.0);
        *c = (uvt_real)cos(a);
        *s = (uvt_real)sin(a);
    }
}

/* A mesh without 'material': its OBJ's usemtl names, looked up in its
 * mtllib files (read relative to the OBJ's folder), become scene materials
 * (examples/scenes/README.md, uvtrace/obj.h); faces before any usemtl get
 * the default material. Errors inside the OBJ or an MTL carry that file's
 * own file:line:column. */
static uvt_status sc_mesh_mtl(sc_parser *p, const uvt__token *kw, const uvt__token *pt,
                              const char *path, uvt_mesh *m, int *material)
{
    uvt_obj_refs refs;
    uvt_mtl *libs = NULL;
    char **lib_paths = NULL;
    int *index = NULL, fallback = -1;
    uvt_diag odiag;
    uvt_status st;
    size_t i, j, n_dir;
    const char *slash = strrchr(path, '/');
    memset(&odiag, 0, sizeof odiag);
    st = uvt_mesh_load_obj_refs(path, m, &refs, &odiag);
    if (st) {
        if (odiag.line > 0) {
            if (p->r.diag) *p->r.diag = odiag;
            return st;
        }
        return uvt__reader_fail(&p->r, st, pt->col, "OBJ file \"%s\": %s", path, odiag.message);
    }
    if (m->n_faces == 0) {
        st = uvt__reader_fail(&p->r, UVT_ERR_FORMAT, pt->col, "OBJ file \"%s\" has no faces", path);
        goto done;
    }
    if (refs.n_materials == 0) {
        st = uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                              "mesh needs 'material name' (its OBJ file names no usemtl material)");
        goto done;
    }
    n_dir = slash ? (size_t)(slash - path) + 1 : 0;
    libs = calloc(refs.n_mtllibs ? refs.n_mtllibs : 1, sizeof *libs);
    lib_paths = calloc(refs.n_mtllibs ? refs.n_mtllibs : 1, sizeof *lib_paths);
    index = malloc(refs.n_materials * sizeof *index);
    if (!libs || !lib_paths || !index) {
        st = uvt__reader_fail(&p->r, UVT_ERR_NOMEM, kw->col, "out of memory");
        goto done;
    }
    for (i = 0; i < refs.n_mtllibs; i++) {
        const uvt_obj_name *ln = &refs.mtllibs[i];
        size_t nl = strlen(ln->name);
        char *mp = malloc(n_dir + nl + 1);
        uvt_diag mdiag;
        if (!mp) {
            st = uvt__reader_fail(&p->r, UVT_ERR_NOMEM, kw->col, "out of memory");
            goto done;
        }
        if (ln->name[0] == '/') n_dir = 0;
        memcpy(mp, path, n_dir);
        memcpy(mp + n_dir, ln->name, nl + 1);
        memset(&mdiag, 0, sizeof mdiag);
        st = uvt_mtl_load(mp, &libs[i], &mdiag);
        if (st) {
            if (mdiag.line > 0) {
                if (p->r.diag) *p->r.diag = mdiag;
            } else {
                uvt__fail(p->r.diag, st, path, ln->line, ln->column, "MTL file \"%s\": %s", mp,
                          mdiag.message);
            }
            free(mp);
            goto done;
        }
        lib_paths[i] = mp;
        n_dir = slash ? (size_t)(slash - path) + 1 : 0;
    }
    for (j = 0; j < refs.n_materials; j++) {
        const uvt_obj_name *un = &refs.materials[j];
        const uvt_mtl_material *mm = NULL;
        const char *in_lib = "";
        uvt_material mat = uvt_material_default();
        for (i = 0; i < refs.n_mtllibs && !mm; i++) {
            size_t k;
            for (k = 0; k < libs[i].n && !mm; k++)
                if (strcmp(libs[i].items[k].name, un->name) == 0)
                    mm = &libs[i].items[k], in_lib = lib_paths[i];
        }
        if (!mm) {
            st = uvt__fail(p->r.diag, UVT_ERR_FORMAT, path, un->line, un->column,
                           "material '%s' is not defined in %s", un->name,
                           refs.n_mtllibs ? "the OBJ's mtllib files" : "any MTL file (no mtllib)");
            goto done;
        }
        mat.color = mm->map_kd && !mm->has_kd ? uvt_v3(1, 1, 1) : mm->kd;
        mat.specular = (mm->ks.x + mm->ks.y + mm->ks.z) / 3;
        mat.shininess = mm->ns;
        if (mm->map_kd) {
            uvt_image img;
            uvt_diag idiag;
            char *tp = malloc(strlen(mm->map_kd) + 1);
            memset(&idiag, 0, sizeof idiag);
            if (!tp) {
                st = uvt__reader_fail(&p->r, UVT_ERR_NOMEM, kw->col, "out of memory");
                goto done;
            }
            strcpy(tp, mm->map_kd);
            st = uvt_image_load(tp, 0, &img, &idiag);
            if (st) {
                uvt__fail(p->r.diag, st, in_lib, mm->map_line, mm->map_column,
                          "cannot load texture \"%s\": %s", tp,
                          idiag.message[0] ? idiag.message : uvt_strerror(st));
                free(tp);
                goto done;
            }
            st = uvt__scene_push_texture(p->scene, img, tp, &mat.texture);
            if (st) {
                st = sc_item_fail(p, st, kw->col, "textures");
                goto done;
            }
            if (mm->clamp) mat.sampler.wrap_u = mat.sampler.wrap_v = UVT_WRAP_CLAMP;
        }
        st = uvt_scene_add_material(p->scene, mat, &index[j]);
        if (st) {
            st = sc_item_fail(p, st, kw->col, "materials");
            goto done;
        }
    }
    for (i = 0; i < m->n_faces; i++) {
        int32_t f = m->face_materials[i];
        if (f < 0 && fallback < 0) {
            st = uvt_scene_add_material(p->scene, uvt_material_default(), &fallback);
            if (st) {
                st = sc_item_fail(p, st, kw->col, "materials");
                goto done;
            }
        }
        m->face_materials[i] = f < 0 ? fallback : index[f];
    }
    *material = fallback >= 0 ? fallback : index[0];
    st = UVT_OK;
done:
    if (st) uvt_mesh_free(m);
    for (i = 0; libs && i < refs.n_mtllibs; i++) uvt_mtl_free(&libs[i]);
    for (i = 0; lib_paths && i < refs.n_mtllibs; i++) free(lib_paths[i]);
    free(lib_paths);
    free(libs);
    free(index);
    uvt_obj_refs_free(&refs);
    return st;
}

static uvt_status sc_mesh(sc_parser *p, const uvt__token *kw)
{
    static const char *const keys[] = {"material", "scale", "rotate_y", "translate", "smooth"};
    bool seen[5] = {false, false, false, false, false};
    uvt_vec3 scale = uvt_v3(1, 1, 1), trans = uvt_v3(0, 0, 0);
    uvt_real rot = 0, c, s;
    int material = -1;
    const uvt__token *t, *pt;
    char *path = NULL;
    uvt_mesh m;
    size_t i;
    uvt_status st = sc_path(p, kw, &pt, &path);
    if (st) return st;
    while ((t = sc_next(p)) != NULL) {
        int k, cols[3] = {0, 0, 0}, got;
        uvt_real x[3];
        for (k = 0; k < 5 && !uvt__token_is(t, keys[k]); k++) {
        }
        if (k == 5) {
            st = sc_unknown(p, t, "mesh parameter", keys, 5);
        } else if ((st = sc_once(p, t, &seen[k])) != UVT_OK) {
        } else if (k == 4) {
            /* smooth: a flag, no arguments; applied after the transform. */
        } else if (k == 0) {
            st = sc_lookup(p, &p->materials, t, "material", &material);
        } else if (k == 1) {
            st = sc_numbers2(p, t, 1, 3, x, cols, &got);
            if (!st) {
                int j;
                if (got == 1) x[1] = x[2] = x[0], cols[1] = cols[2] = cols[0];
                for (j = 0; j < 3 && st == UVT_OK; j++)
                    if (x[j] == 0)
                        st = uvt__reader_fail(&p->r, UVT_ERR_FORMAT, cols[j],
                                              "scale factors must not be zero");
                scale = uvt_v3(x[0], x[1], x[2]);
            }
        } else if (k == 2) {
            st = sc_numbers(p, t, 1, &rot, NULL);
        } else {
            st = sc_vec3(p, t, &trans, NULL);
        }
        if (st) {
            free(path);
            return st;
        }
    }
    memset(&m, 0, sizeof m);
    m.positions = NULL;
    m.uvs = NULL;
    m.normals = NULL;
    m.faces = NULL;
    m.face_materials = NULL;
    if (!seen[0] && (p->flags & UVT_SCENE_NO_FILES)) {
        /* the MTL is not read: a default material stands in */
        st = uvt_scene_add_material(p->scene, uvt_material_default(), &material);
        if (st) {
            free(path);
            return sc_item_fail(p, st, kw->col, "materials");
        }
    }
    if (!seen[0] && !(p->flags & UVT_SCENE_NO_FILES)) {
        st = sc_mesh_mtl(p, kw, pt, path, &m, &material);
        free(path);
        path = NULL;
        if (st) return st;
    } else if (!(p->flags & UVT_SCENE_NO_FILES)) {
        uvt_diag odiag;
        char why[256];
        if (!uvt__openable(path, why, sizeof why)) {
            st = uvt__reader_fail(&p->r, UVT_ERR_IO, pt->col, "cannot open OBJ file \"%s\": %s",
                                  path, why);
            free(path);
            return st;
        }
        memset(&odiag, 0, sizeof odiag);
        st = uvt_mesh_load_obj(path, &m, &odiag);
        if (st) {
            if (odiag.line > 0) { /* inside the OBJ: its own file:line:column */
                if (p->r.diag) *p->r.diag = odiag;
            } else {
                uvt__reader_fail(&p->r, st, pt->col, "OBJ file \"%s\": %s", path, odiag.message);
            }
            free(path);
            return st;
        }
        if (m.n_faces == 0) {
            st = uvt__reader_fail(&p->r, UVT_ERR_FORMAT, pt->col, "OBJ file \"%s\" has no faces",
                                  path);
            uvt_mesh_free(&m);
            free(path);
            return st;
        }
    }
    free(path);
    /* p' = R (S p) + T; normals get the inverse transpose, R S^-1 n. */
    sc_cos_sin_deg(rot, &c, &s);
    for (i = 0; i < m.n_positions; i++) {
        uvt_vec3 q = uvt_v3_mul(m.positions[i], scale);
        q = uvt_v3(c * q.x + s * q.z, q.y, -s * q.x + c * q.z);
        m.positions[i] = uvt_v3_add(q, trans);
        if (!uvt_v3_is_finite(m.positions[i])) {
            uvt_mesh_free(&m);
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                    "a transformed vertex is out of range (vertex %lu)",
                                    (unsigned long)i + 1);
        }
    }
    /* smooth replaces the OBJ's normals by angle-weighted ones computed
     * from the transformed positions, so they need no inverse transpose. */
    for (i = 0; !seen[4] && i < m.n_normals; i++) {
        uvt_vec3 n = m.normals[i];
        n = uvt_v3(n.x / scale.x, n.y / scale.y, n.z / scale.z);
        m.normals[i] = uvt_v3(c * n.x + s * n.z, n.y, -s * n.x + c * n.z);
        if (!uvt_v3_is_finite(m.normals[i])) {
            uvt_mesh_free(&m);
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, kw->col,
                                    "a transformed normal is out of range (normal %lu)",
                                    (unsigned long)i + 1);
        }
    }
    if (seen[4] && (st = uvt_mesh_compute_normals(&m)) != UVT_OK) {
        uvt_mesh_free(&m);
        return uvt__reader_fail(&p->r, st, kw->col, "out of memory computing the mesh's normals");
    }
    m.material = material;
    st = uvt_scene_add_mesh(p->scene, &m, NULL);
    if (st) return sc_item_fail(p, st, kw->col, "meshes");
    return UVT_OK;
}

static uvt_status sc_statement(sc_parser *p)
{
    static const char *const statements[] = {"camera", "background", "ambient", "light",
                                             "texture", "material", "sphere", "triangle",
                                             "quad", "mesh"};
    const uvt__token *kw = sc_next(p), *t;
    uvt_status st;
    if (!kw) return UVT_OK;
    if (uvt__token_is(kw, "camera")) st = sc_camera(p, kw);
    else if (uvt__token_is(kw, "background") || uvt__token_is(kw, "ambient")) {
        bool bg = uvt__token_is(kw, "background");
        st = sc_at_most_once(p, kw, bg ? &p->background_line : &p->ambient_line);
        if (!st) st = sc_rgb(p, kw, bg ? &p->scene->background : &p->scene->ambient);
        if (!st && (t = sc_next(p)) != NULL)
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col,
                                    "unexpected '%.*s' after the colour", UVT__SHOW(t));
    } else if (uvt__token_is(kw, "light")) st = sc_light(p, kw);
    else if (uvt__token_is(kw, "texture")) st = sc_texture(p, kw);
    else if (uvt__token_is(kw, "material")) st = sc_material(p, kw);
    else if (uvt__token_is(kw, "sphere")) st = sc_sphere(p, kw);
    else if (uvt__token_is(kw, "triangle")) st = sc_face(p, kw, 3);
    else if (uvt__token_is(kw, "quad")) st = sc_face(p, kw, 4);
    else if (uvt__token_is(kw, "mesh")) st = sc_mesh(p, kw);
    else st = sc_unknown(p, kw, "statement", statements, 10);
    return st;
}

uvt_status uvt_scene_parse(const char *text, size_t len, const char *name, const char *base_dir,
                           unsigned flags, uvt_scene *scene, uvt_diag *diag)
{
    sc_parser p;
    const char *s, *end;
    uvt_status st = UVT_OK;
    if (!name) name = "<scene>";
    if (!scene) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no scene to read into");
    uvt_scene_init(scene);
    st = uvt__reader_text(text, len, UVT_SCENE_MAX_FILE, "UTF-8", name, diag, &s, &end);
    if (st) return st;
    memset(&p, 0, sizeof p);
    uvt__reader_init(&p.r, name, diag);
    p.base_dir = base_dir;
    p.flags = flags;
    p.scene = scene;
    p.tok = NULL;
    p.textures.items = p.materials.items = NULL;
    p.textures.slots = p.materials.slots = NULL;
    while (s < end) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *e = nl ? nl : end;
        p.r.line++;
        if (e > s && e[-1] == '\r') e--;
        if (e - s > UVT_SCENE_MAX_LINE) {
            st = uvt__reader_fail(&p.r, UVT_ERR_LIMIT, UVT_SCENE_MAX_LINE + 1,
                                  "line is longer than %d bytes", UVT_SCENE_MAX_LINE);
            break;
        }
        st = sc_check_bytes(&p, s, e);
        if (!st) st = uvt__tokenize(&p, s, e);
        if (!st) st = sc_statement(&p);
        if (st) break;
        s = nl ? nl + 1 : end;
    }
    if (!st && !p.camera_line)
        st = uvt__fail(diag, UVT_ERR_FORMAT, name, 0, 0,
                       "no 'camera' statement (exactly one is required)");
    free(p.tok);
    sc_names_free(&p.textures);
    sc_names_free(&p.materials);
    if (st) uvt_scene_free(scene);
    return st;
}

uvt_status uvt_scene_load(const char *path, uvt_scene *scene, uvt_diag *diag)
{
    char *buf = NULL, *dir = NULL;
    size_t len = 0;
    uvt_status st;
    if (scene) uvt_scene_init(scene);
    if (!path || !scene)
        return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0, "no path or no scene given");
    st = uvt__read_file(path, (size_t)UVT_SCENE_MAX_FILE, &buf, &len, diag);
    if (st) return st;
    dir = uvt__dir_of(path); /* the scene file's folder */
    if (!dir) {
        free(buf);
        return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
    }
    st = uvt_scene_parse(buf, len, path, dir, 0, scene, diag);
    free(dir);
    free(buf);
    return st;
}
