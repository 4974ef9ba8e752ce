/* reader.c - the diagnostics, tokens and number messages the scene, OBJ and
 * MTL readers share (reader.h). */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "reader.h"

uvt_status uvt__reader_text(const char *text, size_t len, long max, const char *save_as,
                            const char *name, uvt_diag *diag, const char **s, const char **end)
{
    const char *kind;
    if (!text && len > 0) return uvt__fail(diag, UVT_ERR_ARG, name, 0, 0, "no text to parse");
    if (len > (size_t)max)
        return uvt__fail(diag, UVT_ERR_LIMIT, name, 0, 0, "file is larger than %ld bytes", max);
    if (!text) text = "";
    *s = text;
    *end = text + len;
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) *s += 3; /* UTF-8 byte-order mark */
    kind = uvt__utf16_kind(*s, (size_t)(*end - *s));
    if (kind)
        return uvt__fail(diag, UVT_ERR_FORMAT, name, 1, 1, "the file is %s text; save it as %s",
                         kind, save_as);
    return UVT_OK;
}

void uvt__reader_init(uvt__reader *r, const char *name, uvt_diag *diag)
{
    memset(r, 0, sizeof *r);
    r->name = name;
    r->diag = diag;
    r->seg_off = NULL;
    r->seg_line = NULL;
}

void uvt__reader_free(uvt__reader *r)
{
    free(r->seg_off);
    free(r->seg_line);
    r->seg_off = NULL;
    r->seg_line = NULL;
    r->n_segs = r->cap_segs = 0;
}

void uvt__reader_where(const uvt__reader *r, int col, int *line, int *column)
{
    size_t off, k;
    *line = r->line;
    *column = col;
    if (!r->n_segs || col <= 0) return;
    off = (size_t)col - 1;
    k = r->n_segs - 1;
    while (k > 0 && r->seg_off[k] > off) k--;
    *line = r->seg_line[k];
    *column = (int)(off - r->seg_off[k]) + 1;
}

uvt_status uvt__reader_fail(const uvt__reader *r, uvt_status st, int col, const char *fmt, ...)
{
    va_list ap;
    int line, column;
    uvt__reader_where(r, col, &line, &column);
    va_start(ap, fmt);
    st = uvt__failv(r->diag, st, r->name, line, column, fmt, ap);
    va_end(ap);
    return st;
}

bool uvt__token_is(const uvt__token *t, const char *word)
{
    return t && !t->string && strlen(word) == t->n && memcmp(t->s, word, t->n) == 0;
}

size_t uvt__tokens(const char *line, const char *s, const char *e, uvt__token *tok, size_t max,
                   bool *more)
{
    size_t n = 0;
    if (more) *more = false;
    for (;;) {
        const char *b;
        while (s < e && (*s == ' ' || *s == '\t')) s++;
        if (s == e || *s == '#') return n;
        if (n == max) {
            if (more) *more = true;
            return n;
        }
        b = s;
        while (s < e && *s != ' ' && *s != '\t') s++;
        tok[n].s = b;
        tok[n].n = (size_t)(s - b);
        tok[n].col = (int)(b - line) + 1;
        tok[n].string = false;
        n++;
    }
}

uvt_status uvt__reader_number(const uvt__reader *r, const uvt__token *t, uvt_real *out)
{
    switch (uvt__parse_real(t->s, t->n, out)) {
    case UVT__NUMBER_OK: return UVT_OK;
    case UVT__NUMBER_NONFINITE:
        return uvt__reader_fail(r, UVT_ERR_FORMAT, t->col, "'%.*s' is not a finite number",
                                UVT__SHOW(t));
    case UVT__NUMBER_TOO_LONG:
        return uvt__reader_fail(r, UVT_ERR_FORMAT, t->col, "number '%.*s...' is too long",
                                UVT__SHOW(t));
    case UVT__NUMBER_RANGE:
        return uvt__reader_fail(r, UVT_ERR_FORMAT, t->col, "number '%.*s' is out of range",
                                UVT__SHOW(t));
    case UVT__NUMBER_MALFORMED: break;
    }
    return uvt__reader_fail(r, UVT_ERR_FORMAT, t->col, "malformed number '%.*s'", UVT__SHOW(t));
}

uvt_status uvt__reader_count_fail(const uvt__reader *r, const uvt__token *kw, int want, int want2,
                                  int got)
{
    if (want2 > 0)
        return uvt__reader_fail(r, UVT_ERR_FORMAT, kw->col,
                                "expected %d or %d numbers after '%.*s', got %d", want, want2,
                                UVT__SHOW(kw), got);
    return uvt__reader_fail(r, UVT_ERR_FORMAT, kw->col, "expected %d number%s after '%.*s', got %d",
                            want, want == 1 ? "" : "s", UVT__SHOW(kw), got);
}

uvt_status uvt__reader_no_controls(const uvt__reader *r, const char *line, const char *e)
{
    const char *s;
    for (s = line; s < e; s++) {
        unsigned char c = (unsigned char)*s;
        if ((c < 0x20 && c != '\t') || c == 0x7f)
            return uvt__reader_fail(r, UVT_ERR_FORMAT, (int)(s - line) + 1,
                                    "control character 0x%02x (binary data?)", c);
    }
    return UVT_OK;
}

uvt_status uvt__reader_keyword(const uvt__reader *r, const uvt__token *kw, const char *format)
{
    size_t i;
    for (i = 0; i < kw->n; i++) {
        char c = kw->s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_'))
            return uvt__reader_fail(r, UVT_ERR_FORMAT, kw->col + (int)i,
                                    "byte 0x%02x where an %s keyword was expected (binary data?)",
                                    (unsigned char)c, format);
    }
    return UVT_OK;
}

bool uvt__path_is_absolute(const char *s, size_t n)
{
    if (n >= 1 && (s[0] == '/' || s[0] == '\\')) return true;
    return n >= 2 && s[1] == ':' && ((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z'));
}

uvt_status uvt__join_path(const char *base_dir, const char *s, size_t n, size_t max, char **out)
{
    size_t nb = 0;
    char *r;
    *out = NULL;
    if (!uvt__path_is_absolute(s, n) && base_dir && base_dir[0]) nb = strlen(base_dir);
    if (nb + 1 + n > max) return UVT_ERR_LIMIT;
    r = malloc(nb + 1 + n + 1);
    if (!r) return UVT_ERR_NOMEM;
    if (nb) memcpy(r, base_dir, nb); /* never from a NULL base_dir, not even 0 bytes */
    if (nb && r[nb - 1] != '/' && r[nb - 1] != '\\') r[nb++] = '/';
    memcpy(r + nb, s, n);
    r[nb + n] = '\0';
    *out = r;
    return UVT_OK;
}

char *uvt__dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t nd;
    char *dir;
#if defined(_WIN32)
    {
        const char *bs = strrchr(path, '\\');
        if (bs && (!slash || bs > slash)) slash = bs;
    }
#endif
    nd = slash ? (size_t)(slash - path) + 1 : 0;
    dir = malloc(nd + 1);
    if (!dir) return NULL;
    memcpy(dir, path, nd);
    dir[nd] = '\0';
    return dir;
}
