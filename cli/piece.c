/* piece.c - the bands of `uvtrace render --tile K/N` and the OUT.piece
 * sidecar; the format is documented in cli/piece.h. */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "piece.h"

int cli_piece_bands(int height)
{
    return (height + UVT_RENDER_TILE - 1) / UVT_RENDER_TILE;
}

void cli_piece_band(int width, int height, int k, int n, int region[4])
{
    long rows = cli_piece_bands(height);
    long t0 = (long)(k - 1) * rows / n, t1 = (long)k * rows / n;
    long y1 = t1 * UVT_RENDER_TILE;
    region[0] = 0;
    region[1] = (int)(t0 * UVT_RENDER_TILE);
    region[2] = width;
    region[3] = y1 > height ? height : (int)y1;
}

/* FNV-1a, 64-bit: offset basis 14695981039346656037, prime 2^40 + 435. */
#define FNV_BASIS UINT64_C(14695981039346656037)
#define FNV_PRIME UINT64_C(1099511628211)

bool cli_hash_file(const char *path, uint64_t *hash)
{
    unsigned char buf[65536];
    uint64_t h = FNV_BASIS;
    size_t n, i;
    FILE *f = fopen(path, "rb");
    if (!f) {
        cli_error("%s: %s", path, strerror(errno));
        return false;
    }
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        for (i = 0; i < n; i++) h = (h ^ buf[i]) * FNV_PRIME;
    if (ferror(f)) {
        cli_error("%s: read error", path);
        fclose(f);
        return false;
    }
    fclose(f);
    *hash = h;
    return true;
}

bool cli_piece_write(const char *image_path, const cli_piece *p)
{
    char path[4096], tmp[4200];
    FILE *f;
    int n = snprintf(path, sizeof path, "%s.piece", image_path);
    bool ok;
    if (n < 0 || (size_t)n >= sizeof path) {
        cli_error("%s: path too long", image_path);
        return false;
    }
    snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid());
    f = fopen(tmp, "w");
    if (!f) {
        cli_error("%s: %s", tmp, strerror(errno));
        return false;
    }
    fprintf(f, "uvtrace-piece 1\nfull %d %d\nregion %d %d %d %d\ntile %d %d\nspp %d\naov %s\n"
               "filter %s\nreal %s\nscene %016" PRIx64 "\nimage %016" PRIx64 "\n",
            p->full_w, p->full_h, p->region[0], p->region[1], p->region[2], p->region[3], p->k,
            p->n, p->spp, uvt_aov_name(p->aov), p->filter < 0 ? "scene" : uvt_filter_name((uvt_filter)p->filter),
            p->real, p->scene_hash, p->image_hash);
    ok = !ferror(f);
    ok = fflush(f) == 0 && ok;
    ok = fsync(fileno(f)) == 0 && ok;
    ok = fclose(f) == 0 && ok;
    if (!ok || rename(tmp, path) != 0) {
        cli_error("%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        return false;
    }
    return true;
}

/* Reads the next line of f into buf without its LF; false at the end or
 * for a line longer than the buffer. */
static bool read_line(FILE *f, char *buf, size_t size, bool *too_long)
{
    size_t len;
    *too_long = false;
    if (!fgets(buf, (int)size, f)) return false;
    len = strlen(buf);
    if (len > 0 && buf[len - 1] == '\n') {
        buf[len - 1] = '\0';
        return true;
    }
    if (!feof(f)) *too_long = true;
    return !*too_long;
}

static bool parse_hex64(const char *s, uint64_t *out)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < 16; i++) {
        char c = s[i];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
        if (d < 0) return false;
        v = (v << 4) | (uint64_t)d;
    }
    if (s[16] != '\0') return false;
    *out = v;
    return true;
}

bool cli_piece_read(const char *path, cli_piece *p)
{
    static const char *const keys[] = {"uvtrace-piece", "full", "region", "tile", "spp",
                                       "aov", "filter", "real", "scene", "image"};
    char line[256], word[32], rest[200], extra[2];
    FILE *f = fopen(path, "r");
    int ln;
    bool too_long;

    memset(p, 0, sizeof *p);
    if (!f) {
        if (errno == ENOENT)
            cli_error("%s: no such file (every piece has a sidecar PIECE.piece, written by "
                      "'uvtrace render --tile')", path);
        else
            cli_error("%s: %s", path, strerror(errno));
        return false;
    }
    for (ln = 1; ln <= (int)(sizeof keys / sizeof keys[0]); ln++) {
        const char *key = keys[ln - 1];
        bool ok = false;
        if (!read_line(f, line, sizeof line, &too_long)) {
            cli_error("%s:%d: %s", path, ln,
                      too_long ? "line too long" : ln == 1 ? "empty file, not a piece sidecar"
                                                          : "file ends early (truncated?)");
            fclose(f);
            return false;
        }
        if (sscanf(line, "%31s %199[^\n]", word, rest) != 2 || strcmp(word, key) != 0) {
            cli_error("%s:%d: expected '%s ...'%s", path, ln, key,
                      ln == 1 ? " (not a uvtrace piece sidecar)" : "");
            fclose(f);
            return false;
        }
        switch (ln) {
        case 1: ok = strcmp(rest, "1") == 0; break;
        case 2: ok = sscanf(rest, "%d %d %1s", &p->full_w, &p->full_h, extra) == 2 &&
                     p->full_w >= 1 && p->full_h >= 1 && p->full_w <= UVT_IMAGE_MAX_DIM &&
                     p->full_h <= UVT_IMAGE_MAX_DIM;
            break;
        case 3: ok = sscanf(rest, "%d %d %d %d %1s", &p->region[0], &p->region[1], &p->region[2],
                            &p->region[3], extra) == 4 &&
                     p->region[0] >= 0 && p->region[1] >= 0 && p->region[0] < p->region[2] &&
                     p->region[1] < p->region[3] && p->region[2] <= p->full_w &&
                     p->region[3] <= p->full_h;
            break;
        case 4: ok = sscanf(rest, "%d %d %1s", &p->k, &p->n, extra) == 2 &&
                     ((p->k == 0 && p->n == 0) || (p->k >= 1 && p->k <= p->n));
            break;
        case 5: ok = sscanf(rest, "%d %1s", &p->spp, extra) == 1 && p->spp >= 1 &&
                     p->spp <= UVT_RENDER_MAX_SPP;
            break;
        case 6: ok = uvt_aov_parse(rest, &p->aov); break;
        case 7: {
            uvt_filter flt;
            p->filter = -1;
            ok = strcmp(rest, "scene") == 0 || uvt_filter_parse(rest, &flt);
            if (ok && strcmp(rest, "scene") != 0) p->filter = (int)flt;
            break;
        }
        case 8: ok = strcmp(rest, "double") == 0 || strcmp(rest, "float") == 0;
            if (ok) memcpy(p->real, rest, strlen(rest) + 1);
            break;
        case 9: ok = parse_hex64(rest, &p->scene_hash); break;
        default: ok = parse_hex64(rest, &p->image_hash); break;
        }
        if (!ok) {
            cli_error("%s:%d: bad value '%s' for '%s'%s", path, ln, rest, key,
                      ln == 1 ? " (this uvtrace reads version 1)" : "");
            fclose(f);
            return false;
        }
    }
    fclose(f);
    return true;
}

/* ---- `uvtrace render --tile K/N` and `--region` ------------------------- */
bool cli_piece_setup(const cli_render_args *ra, const uvt_camera *cam, int region[4],
                     char *label, size_t label_size)
{
    if (ra->tile_n) {
        int bands = cli_piece_bands(cam->height);
        if (ra->tile_n > bands) {
            cli_usage("render", "--tile %d/%d: a %d-row image has only %d band%s of %d rows; "
                      "N can be at most %d", ra->tile_k, ra->tile_n, cam->height, bands,
                      bands == 1 ? "" : "s", UVT_RENDER_TILE, bands);
            return false;
        }
        cli_piece_band(cam->width, cam->height, ra->tile_k, ra->tile_n, region);
        snprintf(label, label_size, "piece %d/%d", ra->tile_k, ra->tile_n);
    } else {
        memcpy(region, ra->region, 4 * sizeof *region);
        if (region[2] > cam->width || region[3] > cam->height) {
            cli_usage("render", "--region %d %d %d %d is not inside the %dx%d image", region[0],
                      region[1], region[2], region[3], cam->width, cam->height);
            return false;
        }
        snprintf(label, label_size, "window %d %d %d %d", region[0], region[1], region[2], region[3]);
    }
    return true;
}

/* After OUT is written: its sidecar OUT.piece. */
bool cli_piece_finish(const cli_render_args *ra, const uvt_camera *cam, const int region[4])
{
    cli_piece p;
    memset(&p, 0, sizeof p);
    p.full_w = cam->width;
    p.full_h = cam->height;
    memcpy(p.region, region, sizeof p.region);
    p.k = ra->tile_k;
    p.n = ra->tile_n;
    p.spp = ra->spp;
    p.aov = ra->aov;
    p.filter = ra->filter;
    snprintf(p.real, sizeof p.real, "%s", UVT_REAL_NAME);
    return cli_hash_file(ra->scene, &p.scene_hash) && cli_hash_file(ra->out, &p.image_hash) &&
           cli_piece_write(ra->out, &p);
}
