/* testutil.h - small helpers several test programs share: a fixed-seed
 * random generator, a column finder for checking diagnostics, the
 * template of a temporary folder under $TMPDIR, and Spot's OBJ files. */
#ifndef UVT_TESTUTIL_H
#define UVT_TESTUTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "uvtrace/obj.h"

/* A mkdtemp() template under $TMPDIR, or /tmp when TMPDIR is unset or
 * empty: test_tmp_template(buf, sizeof buf, "uvt_test_scene") gives
 * "$TMPDIR/uvt_test_scene_XXXXXX". Returns buf, or NULL (buf = "") when the
 * template does not fit in size bytes. */
static inline char *test_tmp_template(char *buf, size_t size, const char *name)
{
    const char *dir = getenv("TMPDIR");
    int n;
    if (!dir || !*dir) dir = "/tmp";
    n = snprintf(buf, size, "%s/%s_XXXXXX", dir, name);
    if (n < 0 || (size_t)n >= size) {
        if (size > 0) buf[0] = '\0';
        return NULL;
    }
    return buf;
}

/* splitmix64 (Steele, Lea, Flood 2014) on the caller's state: each test
 * keeps its own seed, so every run draws the same cases. */
static inline uint64_t test_splitmix(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* The 1-based column of needle in line `line` (1-based) of text, or -1:
 * where a diagnostic should point, found independently of the parser. */
static inline int test_column_of(const char *text, int line, const char *needle)
{
    const char *s = text, *e, *hit;
    size_t nn = strlen(needle);
    int l;
    for (l = 1; l < line; l++) {
        s = strchr(s, '\n');
        if (!s) return -1;
        s++;
    }
    e = strchr(s, '\n');
    if (!e) e = s + strlen(s);
    for (hit = s; hit + nn <= e; hit++)
        if (memcmp(hit, needle, nn) == 0) return (int)(hit - s) + 1;
    return -1;
}

/* Loads Spot's OBJ file `file` (spot_triangulated.obj or
 * spot_quadrangulated.obj) from $UVT_SPOT, else from textures/spot (the
 * tests run from the repository root); false if neither has it. */
static inline bool test_load_spot(const char *file, uvt_mesh *m)
{
    const char *dirs[2];
    char path[1024];
    int i;
    dirs[0] = getenv("UVT_SPOT");
    dirs[1] = "textures/spot";
    for (i = 0; i < 2; i++) {
        if (!dirs[i]) continue;
        snprintf(path, sizeof path, "%s/%s", dirs[i], file);
        if (uvt_mesh_load_obj(path, m, NULL) == UVT_OK) return true;
    }
    return false;
}

#endif
