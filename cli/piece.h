/* piece.h - a piece of a render split across processes or machines
 * (`uvtrace render --tile K/N` or `--region`), and the sidecar file that
 * says where it belongs, for `uvtrace assemble`.
 *
 * THE BANDS. `--tile K/N` cuts the image into N bands of whole rows of the
 * renderer's 32 x 32 tiles (UVT_RENDER_TILE): with R = ceil(height / 32)
 * tile rows, piece K (1 .. N) holds the tile rows
 *     floor((K - 1) R / N)  ..  floor(K R / N) - 1,
 * that is the pixel rows 32 floor((K - 1) R / N) up to (not including)
 * min(height, 32 floor(K R / N)), and every column. N may not exceed R, so
 * no piece is empty. Worked: 600 rows are R = 19 tile rows; N = 4 gives
 * tile rows 0-3, 4-8, 9-13, 14-18, i.e. pixel rows 0-127, 128-287, 288-447
 * and 448-599. Bands keep each piece's work in whole tiles and need no
 * stitching beyond a copy of rows.
 *
 * THE SIDECAR. Beside a piece's image OUT, OUT.piece holds one `key values`
 * line each, in this order (text, LF line ends; written after the image, via
 * a temporary file renamed into place, so a sidecar never describes an image
 * still being written):
 *     uvtrace-piece 1                 format and its version
 *     full 800 600                    the whole image's size
 *     region 0 128 800 288            x0 y0 x1 y1, half-open, in full pixels
 *     tile 2 4                        K N (0 0 for a --region window)
 *     spp 4
 *     aov color
 *     filter scene                    --filter's override, or "scene" (none)
 *     real double                     the build's precision (uvt_real)
 *     scene 9f2c...                   FNV-1a 64 of the scene file's bytes
 *     image 03be...                   FNV-1a 64 of the piece image file's bytes
 * The scene hash covers the scene file itself (not the textures and OBJ
 * files it names: keep those the same on every machine). The image hash lets
 * assemble refuse an image that was replaced or truncated after its sidecar
 * was written. FNV-1a (Fowler, Noll, Vo) is a checksum against mistakes, not
 * a defence against forgery.
 */
#ifndef UVT_CLI_PIECE_H
#define UVT_CLI_PIECE_H

#include <stdint.h>

#include "cli.h"

typedef struct cli_piece {
    int full_w, full_h;
    int region[4];          /* x0 y0 x1 y1, half-open */
    int k, n;               /* 0, 0 for a --region window */
    int spp;
    uvt_aov aov;
    int filter;             /* --filter: a uvt_filter, or -1 for the scene's own */
    char real[8];           /* "double" or "float" */
    uint64_t scene_hash, image_hash;
} cli_piece;

/* The number of 32-row bands of an image `height` rows high. */
int cli_piece_bands(int height);

/* The region {x0, y0, x1, y1} of piece k (1..n) of a width x height image
 * (see THE BANDS). Requires 1 <= k <= n <= cli_piece_bands(height). */
void cli_piece_band(int width, int height, int k, int n, int region[4]);

/* FNV-1a 64 of the bytes of the file at path. false, with a message
 * printed ("uvtrace: PATH: reason"), when it cannot be read. */
bool cli_hash_file(const char *path, uint64_t *hash);

/* Writes image_path + ".piece" (atomically: temporary file, then rename).
 * false with a message printed on failure (no file is left behind). */
bool cli_piece_write(const char *image_path, const cli_piece *p);

/* Reads a sidecar. false with a message "uvtrace: PATH:LINE: reason"
 * printed when it is missing or malformed. */
bool cli_piece_read(const char *sidecar_path, cli_piece *p);

/* For `uvtrace render`: the window of --tile or --region for the camera's
 * image size (a usage error is reported, and false returned, when --tile's
 * N exceeds the bands or --region is not inside the image), and the label
 * of the progress bar ("piece 3/8"). */
bool cli_piece_setup(const cli_render_args *ra, const uvt_camera *cam, int region[4], char *label,
                     size_t label_size);

/* After `uvtrace render` wrote ra->out: its sidecar ra->out + ".piece". */
bool cli_piece_finish(const cli_render_args *ra, const uvt_camera *cam, const int region[4]);

#endif
