/* base.c - version, status messages and diagnostics formatting. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "internal.h"
#include "uvtrace/base.h"
#include "uvtrace/version.h"

const char *uvt_version(void) { return UVT_VERSION_STRING; }

int uvt_real_size(void) { return (int)sizeof(uvt_real); }

const char *uvt_strerror(uvt_status status)
{
    switch (status) {
    case UVT_OK: return "success";
    case UVT_ERR_NOMEM: return "out of memory";
    case UVT_ERR_IO: return "input/output error";
    case UVT_ERR_FORMAT: return "malformed input";
    case UVT_ERR_LIMIT: return "size exceeds a limit";
    case UVT_ERR_ARG: return "invalid argument";
    case UVT_ERR_UNSUPPORTED: return "not supported by this build";
    case UVT_ERR_CANCELLED: return "cancelled";
    }
    return "unknown status";
}

char *uvt_diag_format(const uvt_diag *diag, char *buf, size_t size)
{
    if (!buf || size == 0) return buf;
    if (!diag) {
        buf[0] = '\0';
        return buf;
    }
    if (diag->line > 0 && diag->column > 0)
        snprintf(buf, size, "%s:%d:%d: %s", diag->file, diag->line, diag->column, diag->message);
    else if (diag->line > 0)
        snprintf(buf, size, "%s:%d: %s", diag->file, diag->line, diag->message);
    else if (diag->file[0])
        snprintf(buf, size, "%s: %s", diag->file, diag->message);
    else
        snprintf(buf, size, "%s", diag->message);
    return buf;
}

uvt_status uvt__failv(uvt_diag *diag, uvt_status status, const char *file, int line,
                      int column, const char *fmt, va_list ap)
{
    if (!diag) return status;
    snprintf(diag->file, sizeof diag->file, "%s", file ? file : "");
    diag->line = line;
    diag->column = column;
    vsnprintf(diag->message, sizeof diag->message, fmt, ap);
    return status;
}

uvt_status uvt__fail(uvt_diag *diag, uvt_status status, const char *file, int line,
                     int column, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    status = uvt__failv(diag, status, file, line, column, fmt, ap);
    va_end(ap);
    return status;
}

const char *uvt__errno_text(int e, char *buf, size_t n)
{
    if (!buf || n == 0) return "";
    buf[0] = '\0';
#if defined(_GNU_SOURCE)
    {
        /* glibc's GNU variant returns its string, which may not be buf. */
        const char *r = strerror_r(e, buf, n);
        if (r != buf) snprintf(buf, n, "%s", r ? r : "");
    }
#else
    if (strerror_r(e, buf, n) != 0) buf[0] = '\0';
#endif
    if (!buf[0]) snprintf(buf, n, "error %d", e);
    return buf;
}
