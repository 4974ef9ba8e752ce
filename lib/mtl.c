/* mtl.c - a strict reader for the part of the Wavefront MTL format that
 * include/uvtrace/obj.h documents: newmtl, Kd, Ks, Ns and map_Kd (with
 * -clamp); everything else an exporter writes is skipped. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "text.h"
#include "uvtrace/obj.h"

typedef struct mtl_tok {
    const char *s;
    size_t n;
    int col;
} mtl_tok;

typedef struct mtl_parser {
    const char *name, *base_dir;
    uvt_diag *diag;
    uvt_mtl *mtl;
    size_t cap;
    int line;
} mtl_parser;

static uvt_status mtl_fail(mtl_parser *p, uvt_status st, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static uvt_status mtl_fail(mtl_parser *p, uvt_status st, int col, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    st = uvt__failv(p->diag, st, p->name, p->line, col, fmt, ap);
    va_end(ap);
    return st;
}

#define MTL_SHOW(t) ((t)->n > 40 ? 40 : (int)(t)->n), (t)->s

static bool mtl_is(const mtl_tok *t, const char *w)
{
    return strlen(w) == t->n && memcmp(t->s, w, t->n) == 0;
}

/* Tokens of [s, e) split at spaces and tabs, up to a '#'. */
static size_t mtl_tokens(const char *line, const char *e, mtl_tok *tok, size_t max)
{
    const char *s = line;
    size_t n = 0;
    for (;;) {
        const char *b;
        while (s < e && (*s == ' ' || *s == '\t')) s++;
        if (s == e || *s == '#' || n == max) return n;
        b = s;
        while (s < e && *s != ' ' && *s != '\t') s++;
        tok[n].s = b;
        tok[n].n = (size_t)(s - b);
        tok[n].col = (int)(b - line) + 1;
        n++;
    }
}

static uvt_status mtl_number(mtl_parser *p, const mtl_tok *t, uvt_real *x)
{
    uvt__number r = uvt__parse_real(t->s, t->n, x);
    if (r == UVT__NUMBER_OK) {
        if (!(*x >= 0))
            return mtl_fail(p, UVT_ERR_FORMAT, t->col, "'%.*s' must not be negative", MTL_SHOW(t));
        return UVT_OK;
    }
    if (r == UVT__NUMBER_NONFINITE)
        return mtl_fail(p, UVT_ERR_FORMAT, t->col, "'%.*s' is not a finite number", MTL_SHOW(t));
    if (r == UVT__NUMBER_RANGE)
        return mtl_fail(p, UVT_ERR_FORMAT, t->col, "number '%.*s' is out of range", MTL_SHOW(t));
    return mtl_fail(p, UVT_ERR_FORMAT, t->col, "malformed number '%.*s'", MTL_SHOW(t));
}

/* Kd / Ks: r [g b] */
static uvt_status mtl_color(mtl_parser *p, const mtl_tok *tok, size_t n, uvt_vec3 *c)
{
    uvt_real x[3];
    size_t i;
    if (n >= 2 && (mtl_is(&tok[1], "spectral") || mtl_is(&tok[1], "xyz")))
        return mtl_fail(p, UVT_ERR_FORMAT, tok[1].col, "'%.*s %.*s' colours are not supported (give r g b)",
                        MTL_SHOW(&tok[0]), MTL_SHOW(&tok[1]));
    if (n != 2 && n != 4)
        return mtl_fail(p, UVT_ERR_FORMAT, tok[0].col, "expected 1 or 3 numbers after '%.*s', got %d",
                        MTL_SHOW(&tok[0]), (int)n - 1);
    for (i = 1; i < n; i++) {
        uvt_status st = mtl_number(p, &tok[i], &x[i - 1]);
        if (st) return st;
    }
    *c = n == 2 ? uvt_v3(x[0], x[0], x[0]) : uvt_v3(x[0], x[1], x[2]);
    return UVT_OK;
}

static uvt_status mtl_map(mtl_parser *p, const mtl_tok *tok, size_t n, uvt_mtl_material *m)
{
    size_t i = 1, nb = 0, total;
    const mtl_tok *f;
    bool clamp = false;
    while (i < n && tok[i].n > 1 && tok[i].s[0] == '-') {
        if (!mtl_is(&tok[i], "-clamp"))
            return mtl_fail(p, UVT_ERR_FORMAT, tok[i].col,
                            "map_Kd option '%.*s' is not supported (only -clamp on|off)", MTL_SHOW(&tok[i]));
        if (i + 1 >= n || !(mtl_is(&tok[i + 1], "on") || mtl_is(&tok[i + 1], "off")))
            return mtl_fail(p, UVT_ERR_FORMAT, i + 1 < n ? tok[i + 1].col : tok[i].col,
                            "expected 'on' or 'off' after '-clamp'");
        clamp = mtl_is(&tok[i + 1], "on");
        i += 2;
    }
    if (i >= n) return mtl_fail(p, UVT_ERR_FORMAT, tok[0].col, "expected a file name after 'map_Kd'");
    if (i + 1 < n)
        return mtl_fail(p, UVT_ERR_FORMAT, tok[i + 1].col,
                        "unexpected '%.*s' after the file name (names with spaces are not supported)",
                        MTL_SHOW(&tok[i + 1]));
    f = &tok[i];
    if (!(f->n >= 1 && (f->s[0] == '/' || f->s[0] == '\\')) && p->base_dir) nb = strlen(p->base_dir);
    total = nb + 1 + f->n;
    if (total > 4095) return mtl_fail(p, UVT_ERR_LIMIT, f->col, "path is longer than 4095 bytes");
    free(m->map_kd);
    m->map_kd = malloc(total + 1);
    if (!m->map_kd) return mtl_fail(p, UVT_ERR_NOMEM, f->col, "out of memory");
    memcpy(m->map_kd, p->base_dir, nb);
    if (nb && p->base_dir[nb - 1] != '/' && p->base_dir[nb - 1] != '\\') m->map_kd[nb++] = '/';
    memcpy(m->map_kd + nb, f->s, f->n);
    m->map_kd[nb + f->n] = '\0';
    m->clamp = clamp;
    m->map_line = p->line;
    m->map_column = f->col;
    return UVT_OK;
}

static uvt_status mtl_line(mtl_parser *p, const char *line, const char *e)
{
    mtl_tok tok[16];
    size_t n, i;
    const char *s;
    uvt_mtl *mt = p->mtl;
    uvt_mtl_material *m;
    uvt_status st;
    for (s = line; s < e; s++) {
        unsigned char c = (unsigned char)*s;
        if ((c < 0x20 && c != '\t') || c == 0x7f)
            return mtl_fail(p, UVT_ERR_FORMAT, (int)(s - line) + 1,
                            "control character 0x%02x (binary data?)", c);
    }
    n = mtl_tokens(line, e, tok, 16);
    if (n == 0) return UVT_OK;
    for (i = 0; i < tok[0].n; i++) {
        char c = tok[0].s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'))
            return mtl_fail(p, UVT_ERR_FORMAT, tok[0].col + (int)i,
                            "byte 0x%02x where an MTL keyword was expected (binary data?)",
                            (unsigned char)c);
    }
    if (mtl_is(&tok[0], "newmtl")) {
        if (n != 2)
            return mtl_fail(p, UVT_ERR_FORMAT, n < 2 ? tok[0].col : tok[2].col,
                            n < 2 ? "expected a material name after 'newmtl'"
                                  : "'newmtl' takes one name (names with spaces are not supported)");
        if (tok[1].n > (size_t)UVT_OBJ_MAX_NAME)
            return mtl_fail(p, UVT_ERR_LIMIT, tok[1].col, "name is longer than %d bytes", UVT_OBJ_MAX_NAME);
        for (i = 0; i < mt->n; i++)
            if (strlen(mt->items[i].name) == tok[1].n && memcmp(mt->items[i].name, tok[1].s, tok[1].n) == 0)
                return mtl_fail(p, UVT_ERR_FORMAT, tok[1].col, "material '%.*s' is already defined (line %d)",
                                MTL_SHOW(&tok[1]), mt->items[i].line);
        if (mt->n >= (size_t)UVT_OBJ_MAX_NAMES)
            return mtl_fail(p, UVT_ERR_LIMIT, tok[0].col, "more than %d materials", UVT_OBJ_MAX_NAMES);
        if (mt->n == p->cap) {
            size_t ncap = p->cap ? 2 * p->cap : 8;
            uvt_mtl_material *q = realloc(mt->items, ncap * sizeof *q);
            if (!q) return mtl_fail(p, UVT_ERR_NOMEM, tok[0].col, "out of memory");
            mt->items = q;
            p->cap = ncap;
        }
        m = &mt->items[mt->n++];
        memset(m, 0, sizeof *m);
        memcpy(m->name, tok[1].s, tok[1].n);
        m->name[tok[1].n] = '\0';
        m->kd = uvt_v3(UVT_R(0.8), UVT_R(0.8), UVT_R(0.8));
        m->ks = uvt_v3(0, 0, 0);
        m->ns = 32;
        m->map_kd = NULL;
        m->line = p->line;
        return UVT_OK;
    }
    if (!(mtl_is(&tok[0], "Kd") || mtl_is(&tok[0], "Ks") || mtl_is(&tok[0], "Ns") ||
          mtl_is(&tok[0], "map_Kd")))
        return UVT_OK; /* everything else is ignored (obj.h) */
    if (mt->n == 0)
        return mtl_fail(p, UVT_ERR_FORMAT, tok[0].col, "'%.*s' before the first 'newmtl'",
                        MTL_SHOW(&tok[0]));
    m = &mt->items[mt->n - 1];
    if (mtl_is(&tok[0], "Kd")) {
        st = mtl_color(p, tok, n, &m->kd);
        m->has_kd = true;
        return st;
    }
    if (mtl_is(&tok[0], "Ks")) return mtl_color(p, tok, n, &m->ks);
    if (mtl_is(&tok[0], "Ns")) {
        if (n != 2)
            return mtl_fail(p, UVT_ERR_FORMAT, tok[0].col, "expected 1 number after 'Ns', got %d", (int)n - 1);
        st = mtl_number(p, &tok[1], &m->ns);
        if (!st && !(m->ns > 0)) m->ns = 1;
        return st;
    }
    return mtl_map(p, tok, n, m);
}

void uvt_mtl_free(uvt_mtl *mtl)
{
    size_t i;
    if (!mtl) return;
    for (i = 0; i < mtl->n; i++) free(mtl->items[i].map_kd);
    free(mtl->items);
    mtl->items = NULL;
    mtl->n = 0;
}

uvt_status uvt_mtl_parse(const char *text, size_t len, const char *name, const char *base_dir,
                         uvt_mtl *mtl, uvt_diag *diag)
{
    mtl_parser p;
    const char *s, *end, *kind;
    uvt_status st = UVT_OK;
    if (!name) name = "<mtl>";
    if (!mtl) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no MTL to read into");
    mtl->items = NULL;
    mtl->n = 0;
    if (!text && len > 0) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no text to parse");
    if (len > (size_t)UVT_OBJ_MAX_FILE)
        return uvt__fail(diag, UVT_ERR_LIMIT, name, 0, 0, "file is larger than %ld bytes",
                         (long)UVT_OBJ_MAX_FILE);
    memset(&p, 0, sizeof p);
    p.name = name;
    p.base_dir = base_dir && base_dir[0] ? base_dir : NULL;
    p.diag = diag;
    p.mtl = mtl;
    s = text;
    end = text + len;
    if (len >= 3 && memcmp(s, "\xEF\xBB\xBF", 3) == 0) s += 3;
    kind = uvt__utf16_kind(s, (size_t)(end - s));
    if (kind)
        return uvt__fail(diag, UVT_ERR_FORMAT, name, 1, 1,
                         "the file is %s text; save it as UTF-8 (or ASCII)", kind);
    while (s < end && !st) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *e = nl ? nl : end;
        p.line++;
        if (e > s && e[-1] == '\r') e--;
        if (e - s > UVT_OBJ_MAX_LINE)
            st = mtl_fail(&p, UVT_ERR_LIMIT, UVT_OBJ_MAX_LINE + 1, "line is longer than %d bytes",
                          UVT_OBJ_MAX_LINE);
        else
            st = mtl_line(&p, s, e);
        s = nl ? nl + 1 : end;
    }
    if (st) uvt_mtl_free(mtl);
    return st;
}

uvt_status uvt_mtl_load(const char *path, uvt_mtl *mtl, uvt_diag *diag)
{
    char *buf, *dir;
    size_t len, nd;
    const char *slash;
    uvt_status st;
    if (mtl) mtl->items = NULL, mtl->n = 0;
    if (!path || !mtl) return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0, "no path or MTL given");
    st = uvt__read_file(path, (size_t)UVT_OBJ_MAX_FILE, &buf, &len, diag);
    if (st) return st;
    slash = strrchr(path, '/');
    nd = slash ? (size_t)(slash - path) + 1 : 0;
    dir = malloc(nd + 1);
    if (!dir) {
        free(buf);
        return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
    }
    memcpy(dir, path, nd);
    dir[nd] = '\0';
    st = uvt_mtl_parse(buf, len, path, dir, mtl, diag);
    free(dir);
    free(buf);
    return st;
}
