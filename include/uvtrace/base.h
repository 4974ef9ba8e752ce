/* uvtrace/base.h - the scalar type, status codes and diagnostics shared by
 * every module.
 *
 * uvt_real is double unless the library is built with `make REAL=float`,
 * which defines UVT_REAL_FLOAT=1 and is the library libuvtrace-float
 * (uvtrace-float.pc passes the definition on to programs that
 * link the float build).
 */
#ifndef UVTRACE_BASE_H
#define UVTRACE_BASE_H

#include <float.h>
#include <stdbool.h>
#include <stddef.h>

/* -ffast-math (also implied by -Ofast) and -ffinite-math-only let the
 * compiler assume that no value is NaN or infinite (and -ffast-math
 * reassociate sums): every finiteness test and every "never NaN" promise in
 * these headers, and the watertight triangle test's exact signs, would
 * silently stop holding (docs/NUMERICS.md). */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "uvtrace must not be compiled with -ffast-math, -Ofast or -ffinite-math-only: it relies on IEEE NaN, infinity and rounding"
#endif

/* Symbol visibility. libuvtrace is built with -fvisibility=hidden, so only
 * what is declared between UVT_API_BEGIN and UVT_API_END (placed beside each
 * public header's extern "C" block) is exported from libuvtrace.so; the
 * library's internal uvt__ functions stay private to it. For a program that
 * includes these headers the pragmas change nothing (its own code keeps the
 * compiler's default), and static inline functions are never exported. */
#if defined(__GNUC__) || defined(__clang__)
#define UVT_API_BEGIN _Pragma("GCC visibility push(default)")
#define UVT_API_END _Pragma("GCC visibility pop")
#else
#define UVT_API_BEGIN
#define UVT_API_END
#endif

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
typedef float uvt_real;
#define UVT_REAL_EPSILON FLT_EPSILON /* 2^-23: ulp(1) */
#define UVT_REAL_MAX FLT_MAX
#define UVT_REAL_NAME "float"
#else
typedef double uvt_real;
#define UVT_REAL_EPSILON DBL_EPSILON /* 2^-52: ulp(1) */
#define UVT_REAL_MAX DBL_MAX
#define UVT_REAL_NAME "double"
#endif

/* A literal of type uvt_real: UVT_R(0.5). */
#define UVT_R(x) ((uvt_real)(x))

#define UVT_PI UVT_R(3.14159265358979323846264338327950288)

/* What every fallible function returns. UVT_OK is 0, so `if (status)` reads
 * as "if it failed". uvt_strerror() turns a code into a sentence. */
typedef enum uvt_status {
    UVT_OK = 0,
    UVT_ERR_NOMEM,       /* an allocation failed */
    UVT_ERR_IO,          /* a file could not be opened, read or written */
    UVT_ERR_FORMAT,      /* a file's contents are malformed */
    UVT_ERR_LIMIT,       /* a size exceeds a documented limit, or overflows */
    UVT_ERR_ARG,         /* an argument is invalid (NULL, NaN, negative size) */
    UVT_ERR_UNSUPPORTED, /* this build cannot do it (e.g. PNG without OpenImageIO) */
    UVT_ERR_CANCELLED    /* the caller asked the work to stop */
} uvt_status;

/* A constant English sentence for a status code; never NULL, never free it.
 * uvt_strerror(UVT_ERR_NOMEM) -> "out of memory". */
const char *uvt_strerror(uvt_status status);

/* Where and why an input file was rejected. Functions that read files take
 * an optional `uvt_diag *` (NULL is allowed) and fill it only on failure:
 * file is the path as given, line and column count from 1 (0 = not known),
 * message is one lower-case sentence without the location. The CLI prints
 * it as "file:line:column: message". */
typedef struct uvt_diag {
    char file[512];
    int line;
    int column;
    char message[256];
} uvt_diag;

/* Formats a diagnostic into buf (always NUL-terminated, truncated to size):
 * "scene.txt:3:7: expected 3 numbers, got 2", or "img.ppm: truncated data"
 * when line is 0. Returns buf. */
char *uvt_diag_format(const uvt_diag *diag, char *buf, size_t size);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
