/* reader.h - what the three line-oriented text readers (the scene reader
 * scene_read.c, the OBJ reader obj.c and the MTL reader mtl.c) share: where
 * an error is (file:line:column, also on an OBJ line continued with '\'),
 * the failure function that says so, tokens split at blanks, and the words
 * for a bad number or a wrong count of numbers, so that the three formats
 * report the same fault in the same words. Not installed. (Reading a whole
 * file and the number grammar itself are in text.h.)
 */
#ifndef UVT_READER_H
#define UVT_READER_H

#include <stdbool.h>
#include <stddef.h>

#include "text.h"
#include "uvtrace/base.h"

/* Where a reader is: the file's name for messages, the diag to fill (may
 * be NULL) and the current line (from 1). A logical line joined from
 * several physical ones (an OBJ line ending in '\') is n_segs segments, the
 * k-th starting at byte seg_off[k] of it, written on physical line
 * seg_line[k]; n_segs = 0 for an ordinary line. seg_off and seg_line are
 * owned by the reader that joins lines (free them with uvt__reader_free). */
typedef struct uvt__reader {
    const char *name;
    uvt_diag *diag;
    int line;
    size_t *seg_off;
    int *seg_line;
    size_t n_segs, cap_segs;
} uvt__reader;

/* The span [*s, *end) a reader reads from len bytes at text: text NULL
 * with len 0 is an empty file (never NULL + 0, which C leaves undefined),
 * with len > 0 UVT_ERR_ARG ("no text to parse"); more than max bytes is
 * UVT_ERR_LIMIT ("file is larger than 256 bytes"); a UTF-8 byte-order mark
 * is skipped; UTF-16 text is UVT_ERR_FORMAT at 1:1, "the file is UTF-16LE
 * text; save it as " save_as. diag is filled with name on failure. */
uvt_status uvt__reader_text(const char *text, size_t len, long max, const char *save_as,
                            const char *name, uvt_diag *diag, const char **s, const char **end);

/* A reader of name filling diag, at line 0, no segments. */
void uvt__reader_init(uvt__reader *r, const char *name, uvt_diag *diag);
void uvt__reader_free(uvt__reader *r);

/* The physical line and column of column col (from 1) of the current
 * logical line: col 9 of "f 1 \" + "2 3" joined (second segment at byte 5)
 * is seg_line[1], column 5. col <= 0 ("no column") gives r->line (the
 * last physical line read) and col. */
void uvt__reader_where(const uvt__reader *r, int col, int *line, int *column);

/* Fills r->diag with name:line:column (through uvt__reader_where) and the
 * printf-style message; returns st. */
uvt_status uvt__reader_fail(const uvt__reader *r, uvt_status st, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* A word of a line: bytes [s, s + n) starting at column col (from 1). The
 * scene format also has quoted strings (string true, s and n without the
 * quotes, col at the opening quote). */
typedef struct uvt__token {
    const char *s;
    size_t n;
    int col;
    bool string;
} uvt__token;

/* Up to 40 bytes of a token, for a "%.*s" in messages. */
#define UVT__SHOW(t) ((t)->n > 40 ? 40 : (int)(t)->n), (t)->s

/* Is t the bare (unquoted) word `word`? False for NULL. */
bool uvt__token_is(const uvt__token *t, const char *word);

/* Splits [s, e) of the line that starts at `line` into words at spaces and
 * tabs; a word starting with '#' ends the line. Stores at most max tokens
 * and returns how many; *more (may be NULL) says whether words were left. */
size_t uvt__tokens(const char *line, const char *s, const char *e, uvt__token *tok, size_t max,
                   bool *more);

/* A number token to uvt_real, correctly rounded (uvt__parse_real), or the
 * reason it is not one, at its column:
 *   "'nan' is not a finite number", "number '1e999' is out of range",
 *   "number '1234...' is too long" (128 characters or more),
 *   "malformed number '1.0abc'". */
uvt_status uvt__reader_number(const uvt__reader *r, const uvt__token *t, uvt_real *out);

/* A statement `kw` with got numbers where want (or, when want2 > 0, want
 * or want2) were expected, at kw's column:
 *   "expected 3 numbers after 'eye', got 2",
 *   "expected 1 or 3 numbers after 'scale', got 2". */
uvt_status uvt__reader_count_fail(const uvt__reader *r, const uvt__token *kw, int want, int want2,
                                  int got);

/* Bytes below 0x20 but tab, and 0x7f, anywhere in [line, e): "control
 * character 0x01 (binary data?)" at its column. (The scene reader checks
 * UTF-8 as well, with its own words.) */
uvt_status uvt__reader_no_controls(const uvt__reader *r, const char *line, const char *e);

/* A keyword is ASCII letters, digits and '_'; otherwise "byte 0xc3 where
 * an OBJ keyword was expected (binary data?)", format being "OBJ" or
 * "MTL". */
uvt_status uvt__reader_keyword(const uvt__reader *r, const uvt__token *kw, const char *format);

/* Is the path s[0, n) absolute: "/x", "\\x", or a drive "C:..."? */
bool uvt__path_is_absolute(const char *s, size_t n);

/* s[0, n) resolved against base_dir (NULL or "" = as written; an absolute
 * s is kept as it is), with a '/' between them unless base_dir ends in one:
 * ("scenes", "tex/a.png") -> "scenes/tex/a.png". *out is malloc'ed.
 * UVT_ERR_LIMIT when strlen(base_dir) + 1 + n > max (the readers' 4095
 * bytes; nothing is allocated), UVT_ERR_NOMEM. */
uvt_status uvt__join_path(const char *base_dir, const char *s, size_t n, size_t max, char **out);

/* The folder of path, everything up to and including its last '/' (and
 * '\' on Windows), as a malloc'ed string ("" for a bare file name); NULL
 * when out of memory. "scenes/demo.scene" -> "scenes/". */
char *uvt__dir_of(const char *path);

#endif
