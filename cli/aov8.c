/* aov8.c - what an AOV image becomes on its way into an 8-bit file, the one
 * rule that `uvtrace render`, `uvtrace assemble` and the preview's S key
 * share (cli.h): depth divided by the largest finite depth of the image,
 * the lod AOV colour-coded; every other AOV unchanged. */
#include <math.h>
#include <stddef.h>

#include "cli.h"

/* For 8-bit output of the lod AOV: the classic picture of coloured MIP
 * levels. Level k gets lod_colors[k] (raw values), a fractional level the
 * linear blend of its two neighbours; level 8 and above is white. */
static const float lod_colors[][3] = {
    {0.0f, 0.0f, 0.5f}, /* 0 dark blue: the full-resolution texture */
    {0.0f, 0.3f, 1.0f}, /* 1 blue */
    {0.0f, 0.8f, 0.8f}, /* 2 cyan */
    {0.0f, 0.8f, 0.0f}, /* 3 green */
    {0.9f, 0.9f, 0.0f}, /* 4 yellow */
    {1.0f, 0.5f, 0.0f}, /* 5 orange */
    {0.9f, 0.0f, 0.0f}, /* 6 red */
    {0.8f, 0.0f, 0.8f}, /* 7 magenta */
    {1.0f, 1.0f, 1.0f}  /* 8 and more: white */
};

void cli_lod_color(float lod, float rgb[3])
{
    size_t i, last = sizeof lod_colors / sizeof lod_colors[0] - 1;
    float f;
    int c;
    if (!(lod > 0)) lod = 0;
    if (lod > (float)last) lod = (float)last;
    i = (size_t)lod;
    if (i >= last) i = last - 1;
    f = lod - (float)i;
    for (c = 0; c < 3; c++) rgb[c] = lod_colors[i][c] + f * (lod_colors[i + 1][c] - lod_colors[i][c]);
}

void cli_aov_to_8bit(uvt_image *img, uvt_aov aov)
{
    size_t k, n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    size_t C = (size_t)img->channels;
    if (aov == UVT_AOV_DEPTH) {
        /* the three depth channels; a 4th, the coverage alpha, stays */
        float max = 0.0f;
        for (k = 0; k < n; k++)
            if (k % C < 3 && isfinite(img->data[k]) && img->data[k] > max) max = img->data[k];
        for (k = 0; k < n; k++) {
            float d = img->data[k];
            if (k % C < 3) img->data[k] = (max > 0.0f && isfinite(d)) ? d / max : 0.0f;
        }
    } else if (aov == UVT_AOV_LOD) {
        for (k = 0; k < n; k += C) {
            float rgb[3];
            size_t c;
            cli_lod_color(img->data[k], rgb);
            for (c = 0; c < 3 && c < C; c++) img->data[k + c] = rgb[c];
        }
    }
}
