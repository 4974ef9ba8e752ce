/* uvtrace/version.h - the one place the version number lives.
 *
 * The Makefile reads UVT_VERSION_STRING from this file for the shared
 * library's soname and for uvtrace.pc, so a release changes only these lines.
 */
#ifndef UVTRACE_VERSION_H
#define UVTRACE_VERSION_H

#define UVT_VERSION_MAJOR 0
#define UVT_VERSION_MINOR 1
#define UVT_VERSION_PATCH 0
#define UVT_VERSION_STRING "0.1.0"

/* Packs a version as one comparable integer: 0.1.0 -> 100. */
#define UVT_VERSION_NUMBER \
    (UVT_VERSION_MAJOR * 10000 + UVT_VERSION_MINOR * 100 + UVT_VERSION_PATCH)

#include "base.h" /* UVT_API_BEGIN, UVT_API_END */

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* The version of the library actually linked, as "MAJOR.MINOR.PATCH"; compare
 * with UVT_VERSION_STRING to catch a header/library mismatch. Static storage:
 * never free it. */
const char *uvt_version(void);

/* sizeof(uvt_real) the library was built with (8 for double, 4 for float).
 * A program compiled with the other precision sees a mismatch here. */
int uvt_real_size(void);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
