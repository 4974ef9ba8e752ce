/* internal.h - helpers shared between lib/ files; not installed. */
#ifndef UVT_INTERNAL_H
#define UVT_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>

#include "uvtrace/base.h"

/* Fills diag (if not NULL) with file, line, column and a printf-style
 * message. Returns status, so a reader can `return uvt__fail(...)`. */
uvt_status uvt__fail(uvt_diag *diag, uvt_status status, const char *file, int line,
                     int column, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* The same with a va_list, for readers that wrap it in their own
 * printf-style failure function. */
uvt_status uvt__failv(uvt_diag *diag, uvt_status status, const char *file, int line,
                      int column, const char *fmt, va_list ap);

/* The system's words for errno value e ("No such file or directory"),
 * written into buf (n bytes, always NUL-terminated) and returned. The
 * library never calls strerror, which glibc marks MT-unsafe (it may share
 * one static buffer between threads): this uses the POSIX strerror_r, and
 * "error E" when the system has no words for e. */
const char *uvt__errno_text(int e, char *buf, size_t n);

/* uvt__errno_text with a buffer that lives until the end of the enclosing
 * block (a C99 compound literal), for use as a printf argument. */
#define UVT__ERRNO_TEXT(e) uvt__errno_text((e), (char[128]){0}, 128)

/* a * b into *out when it fits in size_t; false on overflow. */
static inline bool uvt__mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > (size_t)-1 / a) return false;
    *out = a * b;
    return true;
}

#endif
