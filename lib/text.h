/* text.h - what the text readers (scene.c, obj.c) share: reading a whole
 * file with a size limit, and strict decimal numbers. Not installed. */
#ifndef UVT_TEXT_H
#define UVT_TEXT_H

#include "uvtrace/base.h"

/* Opens path for reading only when it is a regular file: a directory, a
 * FIFO, a socket or a device (/dev/zero, /dev/urandom behind any name,
 * through a symbolic link or not) is refused BEFORE anything is read, so a
 * FIFO without a writer cannot block and an endless device cannot be read
 * into memory. The file is stat()ed first (a socket cannot even be
 * opened), then opened with O_NONBLOCK (a FIFO swapped in between cannot
 * block the open) and fstat()ed again. UVT_ERR_IO with the system's words
 * ("Is a directory", or "not a regular file (a FIFO)"); on success *fd is
 * open (blocking mode) and *size is the file's size in bytes. */
uvt_status uvt__open_regular(const char *path, int *fd, unsigned long long *size,
                             uvt_diag *diag);

/* Can path be opened by uvt__open_regular? The file is opened and closed
 * again; on failure why (size bytes) gets the reason in the words of the
 * system, e.g. "No such file or directory", or "not a regular file (a
 * FIFO); only regular files are read". */
bool uvt__openable(const char *path, char *why, size_t size);

/* Reads all of path into a malloc'ed buffer (*data, freed by the caller;
 * NUL-terminated, *len excludes the NUL). Fails with UVT_ERR_IO (cannot open
 * or read, the OS reason in the message; not a regular file: see
 * uvt__open_regular), UVT_ERR_LIMIT (more than max_bytes, known from the
 * size before anything is read) or UVT_ERR_NOMEM; *data is NULL then. */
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
