/* assemble_cmd.c - `uvtrace assemble -o OUT PIECE...`: the pieces of a
 * render split by `uvtrace render --tile K/N` (or --region windows) put back
 * into the whole image. Every check comes before OUT is touched: the
 * sidecars (cli/piece.h) must agree on the render (scene hash, size, spp,
 * AOV, precision), the windows must cover the image exactly once, and each
 * image must be the one its sidecar describes (size and file hash). OUT is
 * then written the way `uvtrace render` writes it: the colour AOV
 * sRGB-encoded in 8-bit files, the others raw, depth divided by the largest
 * depth of the whole image in 8-bit files.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "piece.h"

typedef struct piece_file {
    char sidecar[4096], image[4096];
    cli_piece p;
} piece_file;

/* PIECE is the image or its sidecar: "a.pfm" or "a.pfm.piece". */
static bool piece_paths(const char *arg, piece_file *pf)
{
    size_t n = strlen(arg);
    if (n >= sizeof pf->image - 7) {
        cli_error("%s: path too long", arg);
        return false;
    }
    if (n > 6 && strcmp(arg + n - 6, ".piece") == 0) {
        snprintf(pf->sidecar, sizeof pf->sidecar, "%s", arg);
        snprintf(pf->image, sizeof pf->image, "%.*s", (int)(n - 6), arg);
    } else {
        snprintf(pf->image, sizeof pf->image, "%s", arg);
        snprintf(pf->sidecar, sizeof pf->sidecar, "%s.piece", arg);
    }
    return true;
}

/* The first setting in which b differs from a, as "spp 4, not 1", or NULL. */
static const char *differs(const cli_piece *a, const cli_piece *b, char *buf, size_t size)
{
    if (a->full_w != b->full_w || a->full_h != b->full_h)
        snprintf(buf, size, "image size %dx%d, not %dx%d", b->full_w, b->full_h, a->full_w, a->full_h);
    else if (a->scene_hash != b->scene_hash)
        snprintf(buf, size, "another scene file (or an edited one)");
    else if (a->spp != b->spp)
        snprintf(buf, size, "spp %d, not %d", b->spp, a->spp);
    else if (a->aov != b->aov)
        snprintf(buf, size, "aov %s, not %s", uvt_aov_name(b->aov), uvt_aov_name(a->aov));
    else if (a->filter != b->filter)
        snprintf(buf, size, "--filter %s, not %s", b->filter < 0 ? "(the scene's)" : uvt_filter_name((uvt_filter)b->filter),
                 a->filter < 0 ? "(the scene's)" : uvt_filter_name((uvt_filter)a->filter));
    else if (strcmp(a->real, b->real) != 0)
        snprintf(buf, size, "a %s build, not %s", b->real, a->real);
    else if (a->n != b->n && a->n && b->n)
        snprintf(buf, size, "one of %d pieces, not of %d", b->n, a->n);
    else
        return NULL;
    return buf;
}

static bool overlap(const int a[4], const int b[4], int out[4])
{
    out[0] = a[0] > b[0] ? a[0] : b[0];
    out[1] = a[1] > b[1] ? a[1] : b[1];
    out[2] = a[2] < b[2] ? a[2] : b[2];
    out[3] = a[3] < b[3] ? a[3] : b[3];
    return out[0] < out[2] && out[1] < out[3];
}

static bool covers(const piece_file *pf, int n, int x, int y)
{
    int i;
    for (i = 0; i < n; i++) {
        const int *r = pf[i].p.region;
        if (x >= r[0] && x < r[2] && y >= r[1] && y < r[3]) return true;
    }
    return false;
}

/* With no overlaps, the pieces cover the image iff their areas add up to
 * it. Otherwise names what is missing: the numbers K of absent --tile
 * pieces when all are tiles of the same N, else the first uncovered pixel
 * (which lies on row 0 or a piece's bottom edge, in column 0 or at a
 * piece's right edge, so only those candidates are tried). */
static bool check_coverage(const piece_file *pf, int n)
{
    const cli_piece *p0 = &pf[0].p;
    double area = 0;
    int i, j;
    bool all_tiles = true;
    for (i = 0; i < n; i++) {
        const int *r = pf[i].p.region;
        area += (double)(r[2] - r[0]) * (double)(r[3] - r[1]);
        if (pf[i].p.n == 0 || pf[i].p.n != p0->n) all_tiles = false;
    }
    if (area == (double)p0->full_w * (double)p0->full_h) return true;
    if (all_tiles) {
        char list[512];
        size_t used = 0;
        int missing = 0, k, first = 0;
        list[0] = '\0';
        for (k = 1; k <= p0->n; k++) {
            bool found = false;
            for (i = 0; i < n && !found; i++) found = pf[i].p.k == k;
            if (found) continue;
            if (!missing) first = k;
            missing++;
            if (used < sizeof list - 16)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%d", used ? ", " : "", k);
        }
        if (used >= sizeof list - 16) snprintf(list + used, sizeof list - used, ", ...");
        {
            int reg[4];
            cli_piece_band(p0->full_w, p0->full_h, first, p0->n, reg);
            if (missing == 1)
                cli_error("missing piece %d of %d (rows %d..%d): render it with 'uvtrace render "
                          "SCENE --tile %d/%d' and the same options", first, p0->n, reg[1],
                          reg[3] - 1, first, p0->n);
            else
                cli_error("missing pieces %s of %d (piece %d is rows %d..%d): render each with "
                          "'uvtrace render SCENE --tile K/%d' and the same options", list, p0->n,
                          first, reg[1], reg[3] - 1, p0->n);
        }
        return false;
    }
    for (i = -1; i < n; i++) {
        int y = i < 0 ? 0 : pf[i].p.region[3];
        if (y >= p0->full_h) continue;
        for (j = -1; j < n; j++) {
            int x = j < 0 ? 0 : pf[j].p.region[2];
            if (x >= p0->full_w || covers(pf, n, x, y)) continue;
            cli_error("pixel (%d, %d) of the %dx%d image is in no piece", x, y, p0->full_w,
                      p0->full_h);
            return false;
        }
    }
    cli_error("the pieces do not cover the %dx%d image", p0->full_w, p0->full_h);
    return false;
}

/* Loads piece i's image and copies it into full. full is allocated by the
 * first piece: 4 channels when that piece has an alpha channel (2 or 4
 * channels: the coverage that uvtrace render writes into PNG, EXR, TIFF),
 * else 3. */
static bool paste(const piece_file *pf, unsigned flags, uvt_image *full)
{
    const int *r = pf->p.region;
    uvt_image img;
    uvt_diag diag;
    uvt_status st;
    uint64_t h;
    int x, y;

    if (!cli_hash_file(pf->image, &h)) return false;
    if (h != pf->p.image_hash) {
        cli_error("%s: the image is not the one %s describes (changed or truncated since it was "
                  "written); render the piece again", pf->image, pf->sidecar);
        return false;
    }
    memset(&diag, 0, sizeof diag);
    st = uvt_image_load(pf->image, flags, &img, &diag);
    if (st != UVT_OK) {
        cli_report(pf->image, &diag, st);
        return false;
    }
    if (img.width != r[2] - r[0] || img.height != r[3] - r[1]) {
        cli_error("%s: %dx%d pixels, but its sidecar says %dx%d", pf->image, img.width, img.height,
                  r[2] - r[0], r[3] - r[1]);
        uvt_image_free(&img);
        return false;
    }
    if (!full->data) {
        st = uvt_image_new(full, pf->p.full_w, pf->p.full_h, img.channels == 2 || img.channels == 4 ? 4 : 3);
        if (st != UVT_OK) {
            cli_error("%dx%d: %s", pf->p.full_w, pf->p.full_h, uvt_strerror(st));
            uvt_image_free(&img);
            return false;
        }
    }
    for (y = 0; y < img.height; y++)
        for (x = 0; x < img.width; x++)
            uvt_image_set(full, r[0] + x, r[1] + y, uvt_image_get(&img, x, y));
    uvt_image_free(&img);
    return true;
}

int cli_assemble_main(int argc, char **argv)
{
    cli_assemble_args aa;
    piece_file *pf = NULL;
    uvt_image full = {0, 0, 0, NULL};
    uvt_diag diag;
    uvt_status st;
    char why[128];
    unsigned flags;
    int rc, i, j, n;

    if ((rc = cli_assemble_parse(argc, argv, &aa)) >= 0) {
        cli_assemble_args_free(&aa);
        return rc;
    }
    rc = CLI_EXIT_FAIL;
    n = aa.n_pieces;
    pf = (piece_file *)calloc((size_t)n, sizeof *pf);
    if (!pf) {
        cli_error("out of memory");
        goto done;
    }
    for (i = 0; i < n; i++)
        if (!piece_paths(aa.pieces[i], &pf[i]) || !cli_piece_read(pf[i].sidecar, &pf[i].p)) goto done;
    for (i = 1; i < n; i++) {
        const char *d = differs(&pf[0].p, &pf[i].p, why, sizeof why);
        if (d) {
            cli_error("%s is not from the same render as %s: %s", pf[i].image, pf[0].image, d);
            goto done;
        }
    }
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            int o[4];
            if (overlap(pf[i].p.region, pf[j].p.region, o)) {
                cli_error("%s and %s overlap in columns %d..%d, rows %d..%d%s", pf[i].image,
                          pf[j].image, o[0], o[2] - 1, o[1], o[3] - 1,
                          pf[i].p.k && pf[i].p.k == pf[j].p.k ? " (the same piece twice?)" : "");
                goto done;
            }
        }
    if (!check_coverage(pf, n)) goto done;

    flags = pf[0].p.aov == UVT_AOV_COLOR ? 0 : UVT_IO_RAW;
    for (i = 0; i < n; i++)
        if (!paste(&pf[i], flags, &full)) goto done;
    if (!cli_path_is_float(aa.out)) cli_aov_to_8bit(&full, pf[0].p.aov);
    memset(&diag, 0, sizeof diag);
    st = uvt_image_save(aa.out, &full, flags, &diag);
    if (st != UVT_OK) {
        cli_report(aa.out, &diag, st);
        goto done;
    }
    rc = CLI_EXIT_OK;
    if (!aa.quiet)
        fprintf(stderr, "uvtrace: wrote %s: %dx%d from %d piece%s, %d spp, %s\n", aa.out, full.width,
                full.height, n, n == 1 ? "" : "s", pf[0].p.spp, uvt_aov_name(pf[0].p.aov));
done:
    uvt_image_free(&full);
    free(pf);
    cli_assemble_args_free(&aa);
    return rc;
}
