/* text.h - what the text readers (scene.c, obj.c) share: reading a whole
 * file with a size limit, and strict decimal numbers. Not installed. */
#ifndef UVT_TEXT_H
#define UVT_TEXT_H

#include "uvtrace/base.h"

/* Reads all of path into a malloc'ed buffer (*data, freed by the caller;
 * NUL-terminated, *len excludes the NUL). Fails with UVT_ERR_IO (cannot open
 * or read, the OS reason in the message; a directory fails here),
 * UVT_ERR_LIMIT (more than max_bytes) or UVT_ERR_NOMEM; *data is NULL then. */
uvt_status uvt__read_file(const char *path, size_t max_bytes, char **data, size_t *len,
                          uvt_diag *diag);

/* Is s[0, n) "nan", "inf" or "infinity", any case, with an optional sign? */
bool uvt__nonfinite_word(const char *s, size_t n);

/* What uvt__parse_real found. */
typedef enum uvt__number {
    UVT__NUMBER_OK,
    UVT__NUMBER_NONFINITE, /* nan, inf */
    UVT__NUMBER_MALFORMED, /* not [+-]? (d+ [. d*]? | . d+) ([eE] [+-]? d+)? */
    UVT__NUMBER_TOO_LONG,  /* 128 characters or more */
    UVT__NUMBER_RANGE      /* overflows uvt_real (1e999; 1e39 in float) */
} uvt__number;

/* Parses exactly the n characters at s as a decimal number, correctly
 * rounded to uvt_real (strtof in a float build: no double rounding). No
 * hex, no nan or inf, no trailing junk; underflow to 0 or a subnormal is
 * kept. *out is written only on UVT__NUMBER_OK. */
uvt__number uvt__parse_real(const char *s, size_t n, uvt_real *out);

/* Does the text look like UTF-16 rather than ASCII or UTF-8? Returns
 * "UTF-16LE" or "UTF-16BE" for a byte-order mark (FF FE, FE FF) or, without
 * one, for NUL bytes in every other position of the first line (up to 64
 * bytes: "v\0 \0" is UTF-16LE, "\0v\0 " UTF-16BE), else NULL. The readers
 * report it as such instead of as "control character 0x00". */
const char *uvt__utf16_kind(const char *s, size_t n);

#endif
