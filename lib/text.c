/* text.c - whole-file reading and strict number parsing for the text
 * readers. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "internal.h"
#include "text.h"
#include "uvtrace/vec.h"

/* What a non-regular file is, for the message. */
static const char *file_kind(mode_t m)
{
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISSOCK(m)) return "a socket";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    return "not a file";
}

static uvt_status check_regular(const char *path, const struct stat *st, uvt_diag *diag)
{
    if (S_ISDIR(st->st_mode))
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot read: %s (a directory, not a file)",
                         UVT__ERRNO_TEXT(EISDIR));
    if (!S_ISREG(st->st_mode))
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0,
                         "cannot read: not a regular file (%s); only regular files are read",
                         file_kind(st->st_mode));
    return UVT_OK;
}

uvt_status uvt__open_regular(const char *path, int *fd, unsigned long long *size,
                             uvt_diag *diag)
{
    struct stat st;
    uvt_status s;
    int e, flags;
    *fd = -1;
    *size = 0;
    if (stat(path, &st) != 0) {
        e = errno;
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot open: %s", UVT__ERRNO_TEXT(e));
    }
    if ((s = check_regular(path, &st, diag))) return s;
    *fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY);
    if (*fd < 0) {
        e = errno;
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot open: %s", UVT__ERRNO_TEXT(e));
    }
    if (fstat(*fd, &st) != 0 || (s = check_regular(path, &st, diag))) {
        e = errno;
        close(*fd);
        *fd = -1;
        return s ? s : uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot stat: %s", UVT__ERRNO_TEXT(e));
    }
    flags = fcntl(*fd, F_GETFL);
    if (flags >= 0) (void)fcntl(*fd, F_SETFL, flags & ~O_NONBLOCK);
    *size = (unsigned long long)st.st_size;
    return UVT_OK;
}

bool uvt__openable(const char *path, char *why, size_t size)
{
    uvt_diag d;
    unsigned long long n;
    const char *m;
    int fd;
    memset(&d, 0, sizeof d);
    if (uvt__open_regular(path, &fd, &n, &d) == UVT_OK) {
        close(fd);
        return true;
    }
    m = d.message;
    if (strncmp(m, "cannot open: ", 13) == 0) m += 13;
    else if (strncmp(m, "cannot read: ", 13) == 0) m += 13;
    snprintf(why, size, "%s", m);
    return false;
}

uvt_status uvt__read_file(const char *path, size_t max_bytes, char **data, size_t *len,
                          uvt_diag *diag)
{
    FILE *f;
    char *buf = NULL;
    size_t n = 0, cap = 0, limit;
    unsigned long long size;
    int fd;
    uvt_status s;
    *data = NULL;
    *len = 0;
    if ((s = uvt__open_regular(path, &fd, &size, diag))) return s;
    if (size > (unsigned long long)max_bytes) {
        close(fd);
        return uvt__fail(diag, UVT_ERR_LIMIT, path, 0, 0, "file is larger than %lu bytes",
                         (unsigned long)max_bytes);
    }
    errno = 0;
    f = fdopen(fd, "rb");
    if (!f) {
        int e = errno;
        close(fd);
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot open: %s",
                         e ? UVT__ERRNO_TEXT(e) : "unknown reason");
    }
    /* The size above may be stale (the file can grow while it is read), so
     * the limit is enforced on what is read: up to max_bytes + 1 bytes, the
     * one extra byte telling "exactly max_bytes" from "more". The buffer
     * keeps one byte for the NUL, so it never needs more than max_bytes + 2
     * (a file of exactly max_bytes = 2^k - 1 once hit a check on the
     * capacity instead and was refused). */
    limit = max_bytes < (size_t)-1 - 2 ? max_bytes + 2 : (size_t)-1;
    for (;;) {
        size_t got;
        if (n > max_bytes) {
            free(buf);
            fclose(f);
            return uvt__fail(diag, UVT_ERR_LIMIT, path, 0, 0, "file is larger than %lu bytes",
                             (unsigned long)max_bytes);
        }
        if (n + 1 >= cap) { /* full: n <= max_bytes, so cap < limit and it can grow */
            size_t ncap = cap ? (cap <= limit / 2 ? 2 * cap : limit) : 16384;
            char *q;
            if (ncap > limit) ncap = limit;
            q = realloc(buf, ncap);
            if (!q) {
                free(buf);
                fclose(f);
                return uvt__fail(diag, UVT_ERR_NOMEM, path, 0, 0, "out of memory");
            }
            buf = q;
            cap = ncap;
        }
        got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) break;
    }
    if (ferror(f)) {
        int err = errno;
        free(buf);
        fclose(f);
        return uvt__fail(diag, UVT_ERR_IO, path, 0, 0, "cannot read: %s",
                         err ? UVT__ERRNO_TEXT(err) : "read error");
    }
    fclose(f);
    if (n > max_bytes) {
        free(buf);
        return uvt__fail(diag, UVT_ERR_LIMIT, path, 0, 0, "file is larger than %lu bytes",
                         (unsigned long)max_bytes);
    }
    buf[n] = '\0';
    *data = buf;
    *len = n;
    return UVT_OK;
}

bool uvt__nonfinite_word(const char *s, size_t n)
{
    static const char *const words[] = { "nan", "inf", "infinity" };
    size_t w, k;
    if (n > 0 && (s[0] == '+' || s[0] == '-')) s++, n--;
    for (w = 0; w < sizeof words / sizeof words[0]; w++) {
        if (strlen(words[w]) != n) continue;
        for (k = 0; k < n; k++) {
            char c = s[k];
            if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
            if (c != words[w][k]) break;
        }
        if (k == n) return true;
    }
    return false;
}

/* The decimal grammar [+-]? (d+ [. d*]? | . d+) ([eE] [+-]? d+)?, checked
 * first so that strtod never sees hex, nan, inf or trailing junk. */
static bool number_syntax(const char *s, size_t n)
{
    size_t i = 0, digits = 0;
    if (i < n && (s[i] == '+' || s[i] == '-')) i++;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') i++, digits++;
    }
    if (digits == 0) return false;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        size_t e = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') i++, e++;
        if (e == 0) return false;
    }
    return i == n;
}

uvt__number uvt__parse_real(const char *s, size_t n, uvt_real *out)
{
    char buf[128];
    char *end;
    uvt_real x;
    if (uvt__nonfinite_word(s, n)) return UVT__NUMBER_NONFINITE;
    if (!number_syntax(s, n)) return UVT__NUMBER_MALFORMED;
    if (n >= sizeof buf) return UVT__NUMBER_TOO_LONG;
    memcpy(buf, s, n);
    buf[n] = '\0';
    errno = 0;
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
    x = strtof(buf, &end);
#else
    x = strtod(buf, &end);
#endif
    if (end != buf + n) return UVT__NUMBER_MALFORMED;
    /* ERANGE with a magnitude <= 1 is underflow to 0 or a subnormal: kept. */
    if (!(uvt_abs(x) <= UVT_REAL_MAX) || (errno == ERANGE && uvt_abs(x) > 1))
        return UVT__NUMBER_RANGE;
    *out = x;
    return UVT__NUMBER_OK;
}

const char *uvt__utf16_kind(const char *s, size_t n)
{
    const unsigned char *u = (const unsigned char *)s;
    size_t i, m = n < 64 ? n : 64, zero_even = 0, zero_odd = 0, pairs = 0;
    if (n >= 2 && u[0] == 0xFF && u[1] == 0xFE) return "UTF-16LE";
    if (n >= 2 && u[0] == 0xFE && u[1] == 0xFF) return "UTF-16BE";
    /* ASCII text in UTF-16: each character's high byte is 0. Count pairs up
     * to the first newline (a UTF-16 newline is 0A 00 or 00 0A). */
    for (i = 0; i + 1 < m; i += 2) {
        if (u[i] == 0 && u[i + 1] == 0) break;
        zero_even += u[i] == 0;
        zero_odd += u[i + 1] == 0;
        pairs++;
        if (u[i] == '\n' || u[i + 1] == '\n') break;
    }
    if (pairs >= 2 && zero_odd == pairs && zero_even == 0) return "UTF-16LE";
    if (pairs >= 2 && zero_even == pairs && zero_odd == 0) return "UTF-16BE";
    return NULL;
}
