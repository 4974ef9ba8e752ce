/* options.c - the uvtrace command's option parser and strict number parsing.
 *
 * POSIX getopt() stops at the first positional argument and knows no long
 * options; uvtrace accepts `uvtrace render scene.txt -o out.png --spp 4`, so
 * it walks argv itself. Numbers go through strtol/strtod with end-pointer,
 * errno and range checks: "4x", " 4", "", "1e999", "nan" are all rejected.
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

/* "uvtrace: <message>\n" on stderr, for cli_error and cli_usage. */
static void error_line(const char *fmt, va_list ap)
{
    fputs("uvtrace: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    error_line(fmt, ap);
    va_end(ap);
}

int cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    error_line(fmt, ap);
    va_end(ap);
    if (cmd)
        fprintf(stderr, "try 'uvtrace %s --help'\n", cmd);
    else
        fputs("try 'uvtrace --help'\n", stderr);
    return CLI_EXIT_USAGE;
}

void cli_args_begin(cli_args *a, const char *cmd, int argc, char **argv)
{
    a->cmd = cmd;
    a->argc = argc;
    a->argv = argv;
    a->i = -1;
    a->no_more_options = false;
}

bool cli_args_next(cli_args *a)
{
    while (++a->i < a->argc) {
        if (a->no_more_options || strcmp(a->argv[a->i], "--") != 0) return true;
        a->no_more_options = true;
    }
    return false;
}

bool cli_args_help(cli_args *a, const char *help, int *status)
{
    const char *v[1];
    cli_match_result m = cli_match(a, "--help", "-h", 0, v);
    if (m == CLI_NO_MATCH) return false;
    if (m == CLI_MATCH) fputs(help, stdout);
    *status = m == CLI_MATCH ? CLI_EXIT_OK : CLI_EXIT_USAGE;
    return true;
}

bool cli_is_option(const cli_args *a)
{
    const char *s = a->argv[a->i];
    return !a->no_more_options && s[0] == '-' && s[1] != '\0';
}

int cli_args_scene(cli_args *a, const char **scene)
{
    const char *arg = a->argv[a->i];
    if (cli_is_option(a)) return cli_usage(a->cmd, "unknown option '%s'", arg);
    if (*scene) return cli_usage(a->cmd, "unexpected argument '%s' (one SCENE only)", arg);
    *scene = arg;
    return -1;
}

cli_match_result cli_match(cli_args *a, const char *long_name, const char *short_name,
                           int nvalues, const char **values)
{
    const char *arg = a->argv[a->i];
    const char *attached = NULL; /* "=4" of --spp=4, or "4" of -o4 */
    size_t n;
    int k;

    if (a->no_more_options) return CLI_NO_MATCH;
    n = strlen(long_name);
    if (strncmp(arg, long_name, n) == 0 && (arg[n] == '\0' || arg[n] == '=')) {
        if (arg[n] == '=') attached = arg + n + 1;
    } else if (short_name && strncmp(arg, short_name, 2) == 0) {
        if (arg[2] != '\0') {
            if (nvalues != 1) return CLI_NO_MATCH; /* "-ox" is not "-o" */
            attached = arg + 2;
        }
    } else {
        return CLI_NO_MATCH;
    }

    if (nvalues == 0) {
        if (attached) {
            cli_usage(a->cmd, "option '%s' takes no value", long_name);
            return CLI_MATCH_ERROR;
        }
        return CLI_MATCH;
    }
    if (attached) {
        if (nvalues != 1) {
            cli_usage(a->cmd, "option '%s' takes %d values separated by spaces", long_name,
                      nvalues);
            return CLI_MATCH_ERROR;
        }
        values[0] = attached;
        return CLI_MATCH;
    }
    if (a->i + nvalues >= a->argc) {
        if (nvalues == 1)
            cli_usage(a->cmd, "option '%s' needs a value", long_name);
        else
            cli_usage(a->cmd, "option '%s' needs %d values, got %d", long_name, nvalues,
                      a->argc - a->i - 1);
        return CLI_MATCH_ERROR;
    }
    for (k = 0; k < nvalues; k++) values[k] = a->argv[++a->i];
    return CLI_MATCH;
}

cli_match_result cli_match_int(cli_args *a, const char *long_name, const char *short_name, long min,
                               long max, int *out)
{
    const char *v[1];
    cli_match_result m = cli_match(a, long_name, short_name, 1, v);
    if (m == CLI_MATCH && !cli_parse_int(a->cmd, long_name, v[0], min, max, out)) return CLI_MATCH_ERROR;
    return m;
}

cli_match_result cli_match_size(cli_args *a, const char *long_name, const char *short_name, int *w,
                                int *h)
{
    const char *v[1];
    cli_match_result m = cli_match(a, long_name, short_name, 1, v);
    if (m == CLI_MATCH && !cli_parse_size(a->cmd, long_name, v[0], w, h)) return CLI_MATCH_ERROR;
    return m;
}

cli_match_result cli_match_flag(cli_args *a, const char *long_name, const char *short_name, bool *out)
{
    cli_match_result m = cli_match(a, long_name, short_name, 0, NULL);
    if (m == CLI_MATCH) *out = true;
    return m;
}

cli_match_result cli_match_path(cli_args *a, const char *long_name, const char *short_name,
                                const char **out)
{
    const char *v[1];
    cli_match_result m = cli_match(a, long_name, short_name, 1, v);
    if (m != CLI_MATCH) return m;
    if (v[0][0] == '\0') {
        cli_usage(a->cmd, "%s: empty file name", long_name);
        return CLI_MATCH_ERROR;
    }
    *out = v[0];
    return m;
}

cli_match_result cli_match_aov(cli_args *a, uvt_aov *out)
{
    const char *v[1];
    cli_match_result m = cli_match(a, "--aov", "-a", 1, v);
    if (m == CLI_MATCH && !uvt_aov_parse(v[0], out)) {
        cli_usage(a->cmd, "--aov: unknown '%s' (color, uv, normal, depth, barycentric or lod)", v[0]);
        return CLI_MATCH_ERROR;
    }
    return m;
}

cli_match_result cli_match_filter(cli_args *a, const char *short_name, uvt_filter *out)
{
    const char *v[1];
    cli_match_result m = cli_match(a, "--filter", short_name, 1, v);
    if (m == CLI_MATCH && !uvt_filter_parse(v[0], out)) {
        cli_usage(a->cmd, "--filter: unknown '%s' (nearest, bilinear, trilinear or ewa)", v[0]);
        return CLI_MATCH_ERROR;
    }
    return m;
}

/* After strtol or strtod stopped at end: was all of s the number (not
 * empty, no leading space, nothing after it)? Else "WHAT: expected KIND,
 * got 'S'". */
static bool parsed_whole(const char *cmd, const char *what, const char *s, const char *end,
                         const char *kind)
{
    if (*s != '\0' && !isspace((unsigned char)*s) && *end == '\0') return true;
    cli_usage(cmd, "%s: expected %s, got '%s'", what, kind, s);
    return false;
}

bool cli_parse_int(const char *cmd, const char *what, const char *s, long min, long max, int *out)
{
    char *end;
    long v;

    errno = 0;
    v = strtol(s, &end, 10);
    if (!parsed_whole(cmd, what, s, end, "an integer")) return false;
    if (errno == ERANGE || v < min || v > max || v < INT_MIN || v > INT_MAX) {
        cli_usage(cmd, "%s: %s is out of range (%ld to %ld)", what, s, min, max);
        return false;
    }
    *out = (int)v;
    return true;
}

bool cli_parse_real(const char *cmd, const char *what, const char *s, double *out)
{
    char *end;
    double v;

    errno = 0;
    v = strtod(s, &end);
    if (!parsed_whole(cmd, what, s, end, "a number")) return false;
    /* ERANGE with a huge result is overflow ("1e999"); with a tiny one it is
     * underflow to a subnormal or zero, which is a fine number here. */
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0)) {
        cli_usage(cmd, "%s: '%s' is not a finite number", what, s);
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_size(const char *cmd, const char *what, const char *s, int *w, int *h)
{
    char buf[64];
    const char *x = strchr(s, 'x');
    size_t n;
    int ww, hh;

    if (!x || (n = (size_t)(x - s)) == 0 || n >= sizeof buf) {
        cli_usage(cmd, "%s: expected WIDTHxHEIGHT (e.g. 800x600), got '%s'", what, s);
        return false;
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (!cli_parse_int(cmd, what, buf, 1, UVT_IMAGE_MAX_DIM, &ww)) return false;
    if (!cli_parse_int(cmd, what, x + 1, 1, UVT_IMAGE_MAX_DIM, &hh)) return false;
    if ((double)ww * (double)hh * 4.0 > (double)UVT_IMAGE_MAX_TEXELS) {
        cli_usage(cmd, "%s: %s is too large (at most %ld pixels)", what, s,
                  (long)(UVT_IMAGE_MAX_TEXELS / 4));
        return false;
    }
    *w = ww;
    *h = hh;
    return true;
}

static const char *const wrap_names[] = {"repeat", "clamp", "mirror"}; /* uvt_wrap order */

const char *cli_wrap_name(uvt_wrap w)
{
    return (int)w >= 0 && (int)w < 3 ? wrap_names[w] : "clamp";
}

bool cli_wrap_parse(const char *name, uvt_wrap *out)
{
    int k;
    for (k = 0; k < 3; k++)
        if (strcmp(name, wrap_names[k]) == 0) {
            *out = (uvt_wrap)k;
            return true;
        }
    return false;
}

/* Whether path's extension (case-insensitive) is one of the n in ext. */
static bool ext_is_one_of(const char *path, const char *const *ext, size_t n)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    size_t k;

    if (!dot || (slash && dot < slash)) return false;
    for (k = 0; k < n; k++) {
        const char *e = ext[k], *p = dot + 1;
        while (*e && *p && tolower((unsigned char)*p) == *e) e++, p++;
        if (*e == '\0' && *p == '\0') return true;
    }
    return false;
}

bool cli_path_is_float(const char *path)
{
    static const char *const float_ext[] = {"pfm", "exr", "hdr"};
    return ext_is_one_of(path, float_ext, sizeof float_ext / sizeof float_ext[0]);
}

bool cli_path_has_alpha(const char *path)
{
    static const char *const alpha_ext[] = {"png", "exr", "tif", "tiff"};
    return ext_is_one_of(path, alpha_ext, sizeof alpha_ext / sizeof alpha_ext[0]);
}
