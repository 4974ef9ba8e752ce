/* mtl.c - a strict reader for the part of the Wavefront MTL format that
 * include/uvtrace/obj.h documents: newmtl, Kd, Ks, Ns and map_Kd (with
 * -clamp); everything else an exporter writes is skipped. */
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "reader.h"
#include "uvtrace/obj.h"

typedef struct mtl_parser {
    uvt__reader r;
    const char *base_dir;
    uvt_mtl *mtl;
    size_t cap;
} mtl_parser;

/* A number, >= 0. */
static uvt_status mtl_number(mtl_parser *p, const uvt__token *t, uvt_real *x)
{
    uvt_status st = uvt__reader_number(&p->r, t, x);
    if (!st && !(*x >= 0))
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, t->col, "'%.*s' must not be negative",
                                UVT__SHOW(t));
    return st;
}

/* Kd / Ks: r [g b] */
static uvt_status mtl_color(mtl_parser *p, const uvt__token *tok, size_t n, uvt_vec3 *c)
{
    uvt_real x[3];
    size_t i;
    if (n >= 2 && (uvt__token_is(&tok[1], "spectral") || uvt__token_is(&tok[1], "xyz")))
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[1].col,
                                "'%.*s %.*s' colours are not supported (give r g b)",
                                UVT__SHOW(&tok[0]), UVT__SHOW(&tok[1]));
    if (n != 2 && n != 4) return uvt__reader_count_fail(&p->r, &tok[0], 1, 3, (int)n - 1);
    for (i = 1; i < n; i++) {
        uvt_status st = mtl_number(p, &tok[i], &x[i - 1]);
        if (st) return st;
    }
    *c = n == 2 ? uvt_v3(x[0], x[0], x[0]) : uvt_v3(x[0], x[1], x[2]);
    return UVT_OK;
}

static uvt_status mtl_map(mtl_parser *p, const uvt__token *tok, size_t n, uvt_mtl_material *m)
{
    size_t i = 1;
    const uvt__token *f;
    bool clamp = false;
    uvt_status st;
    while (i < n && tok[i].n > 1 && tok[i].s[0] == '-') {
        if (!uvt__token_is(&tok[i], "-clamp"))
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[i].col,
                                    "map_Kd option '%.*s' is not supported (only -clamp on|off)",
                                    UVT__SHOW(&tok[i]));
        if (i + 1 >= n || !(uvt__token_is(&tok[i + 1], "on") || uvt__token_is(&tok[i + 1], "off")))
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, i + 1 < n ? tok[i + 1].col : tok[i].col,
                                    "expected 'on' or 'off' after '-clamp'");
        clamp = uvt__token_is(&tok[i + 1], "on");
        i += 2;
    }
    if (i >= n) return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[0].col,
                                        "expected a file name after 'map_Kd'");
    if (i + 1 < n)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[i + 1].col,
                                "unexpected '%.*s' after the file name (names with spaces are not supported)",
                                UVT__SHOW(&tok[i + 1]));
    f = &tok[i];
    free(m->map_kd);
    st = uvt__join_path(p->base_dir, f->s, f->n, 4095, &m->map_kd);
    if (st == UVT_ERR_LIMIT)
        return uvt__reader_fail(&p->r, st, f->col, "path is longer than 4095 bytes");
    if (st) return uvt__reader_fail(&p->r, st, f->col, "out of memory");
    m->clamp = clamp;
    m->map_line = p->r.line;
    m->map_column = f->col;
    return UVT_OK;
}

static uvt_status mtl_line(mtl_parser *p, const char *line, const char *e)
{
    uvt__token tok[16];
    size_t n, i;
    uvt_mtl *mt = p->mtl;
    uvt_mtl_material *m;
    uvt_status st;
    if ((st = uvt__reader_no_controls(&p->r, line, e)) != UVT_OK) return st;
    n = uvt__tokens(line, line, e, tok, 16, NULL);
    if (n == 0) return UVT_OK;
    if ((st = uvt__reader_keyword(&p->r, &tok[0], "MTL")) != UVT_OK) return st;
    if (uvt__token_is(&tok[0], "newmtl")) {
        if (n != 2)
            return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, n < 2 ? tok[0].col : tok[2].col,
                                    n < 2 ? "expected a material name after 'newmtl'"
                                          : "'newmtl' takes one name (names with spaces are not "
                                            "supported)");
        if (tok[1].n > (size_t)UVT_OBJ_MAX_NAME)
            return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, tok[1].col,
                                    "name is longer than %d bytes", UVT_OBJ_MAX_NAME);
        for (i = 0; i < mt->n; i++)
            if (strlen(mt->items[i].name) == tok[1].n && memcmp(mt->items[i].name, tok[1].s, tok[1].n) == 0)
                return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[1].col,
                                        "material '%.*s' is already defined (line %d)",
                                        UVT__SHOW(&tok[1]), mt->items[i].line);
        if (mt->n >= (size_t)UVT_OBJ_MAX_NAMES)
            return uvt__reader_fail(&p->r, UVT_ERR_LIMIT, tok[0].col, "more than %d materials",
                                    UVT_OBJ_MAX_NAMES);
        if (mt->n == p->cap) {
            size_t ncap = p->cap ? 2 * p->cap : 8;
            uvt_mtl_material *q = realloc(mt->items, ncap * sizeof *q);
            if (!q) return uvt__reader_fail(&p->r, UVT_ERR_NOMEM, tok[0].col, "out of memory");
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
        m->line = p->r.line;
        return UVT_OK;
    }
    if (!(uvt__token_is(&tok[0], "Kd") || uvt__token_is(&tok[0], "Ks") || uvt__token_is(&tok[0], "Ns") ||
          uvt__token_is(&tok[0], "map_Kd")))
        return UVT_OK; /* everything else is ignored (obj.h) */
    if (mt->n == 0)
        return uvt__reader_fail(&p->r, UVT_ERR_FORMAT, tok[0].col,
                                "'%.*s' before the first 'newmtl'", UVT__SHOW(&tok[0]));
    m = &mt->items[mt->n - 1];
    if (uvt__token_is(&tok[0], "Kd")) {
        st = mtl_color(p, tok, n, &m->kd);
        m->has_kd = true;
        return st;
    }
    if (uvt__token_is(&tok[0], "Ks")) return mtl_color(p, tok, n, &m->ks);
    if (uvt__token_is(&tok[0], "Ns")) {
        if (n != 2)
            return uvt__reader_count_fail(&p->r, &tok[0], 1, 0, (int)n - 1);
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
    const char *s, *end;
    uvt_status st = UVT_OK;
    if (!name) name = "<mtl>";
    if (!mtl) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no MTL to read into");
    mtl->items = NULL;
    mtl->n = 0;
    st = uvt__reader_text(text, len, UVT_OBJ_MAX_FILE, "UTF-8 (or ASCII)", name, diag, &s, &end);
    if (st) return st;
    memset(&p, 0, sizeof p);
    uvt__reader_init(&p.r, name, diag);
    p.base_dir = base_dir && base_dir[0] ? base_dir : NULL;
    p.mtl = mtl;
    while (s < end && !st) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *e = nl ? nl : end;
        p.r.line++;
        if (e > s && e[-1] == '\r') e--;
        if (e - s > UVT_OBJ_MAX_LINE)
            st = uvt__reader_fail(&p.r, UVT_ERR_LIMIT, UVT_OBJ_MAX_LINE + 1,
                                  "line is longer than %d bytes", UVT_OBJ_MAX_LINE);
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
    size_t len;
    uvt_status st;
    if (mtl) mtl->items = NULL, mtl->n = 0;
    if (!path || !mtl) return uvt__fail(diag, UVT_ERR_ARG, path ? path : "", 0, 0, "no path or MTL given");
    st = uvt__read_file(path, (size_t)UVT_OBJ_MAX_FILE, &buf, &len, diag);
    if (st) return st;
    dir = uvt__dir_of(path);
    if (!dir) {
        free(buf);
        return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
    }
    st = uvt_mtl_parse(buf, len, path, dir, mtl, diag);
    free(dir);
    free(buf);
    return st;
}
