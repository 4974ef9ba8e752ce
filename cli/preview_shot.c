/* preview_shot.c - the files the preview writes. S saves the shown frame
 * as `uvtrace render` would write it (its rules: colour sRGB-encoded, the
 * data AOVs raw, 8-bit depth and lod through cli_aov_to_8bit), to -o or to
 * the next free uvtrace-preview-NNN file. --screenshot reads the window
 * back with glReadPixels and writes its bytes unchanged (UVT_IO_RAW: no
 * second sRGB encoding), which is how tests/preview/ compares the window
 * with `uvtrace render`.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#if defined(UVT_WITH_GLFW) && UVT_WITH_GLFW

#include <unistd.h>

#include "preview_internal.h"

/* The next free uvtrace-preview-NNN.EXT in the current folder. */
static void pv_default_save_name(pv_ui *ui, char *buf, size_t size)
{
    const char *ext = uvt_imageio_has_oiio() ? "png" : "ppm";
    do {
        ui->save_count++;
        snprintf(buf, size, "uvtrace-preview-%03d.%s", ui->save_count, ext);
    } while (access(buf, F_OK) == 0 && ui->save_count < 100000);
}

/* S: the shown frame through uvt_image_save with `uvtrace render`'s rules:
 * colour sRGB, the data AOVs raw, 8-bit depth and lod through
 * cli_aov_to_8bit. */
void pv_save(pv_ui *ui)
{
    char path[4096];
    uvt_image copy = {0, 0, 0, NULL};
    const uvt_image *img;
    const pv_frame *f = ui->shown;
    uvt_diag diag;
    uvt_status st;
    unsigned flags;

    if (!f) {
        cli_error("preview: nothing to save yet");
        return;
    }
    if (ui->po->output)
        snprintf(path, sizeof path, "%s", ui->po->output);
    else
        pv_default_save_name(ui, path, sizeof path);
    img = &f->image;
    flags = f->view.aov == UVT_AOV_COLOR ? 0u : UVT_IO_RAW;
    if (!cli_path_is_float(path) && !pv_image_8bit(&f->image, f->view.aov, &copy, &img)) {
        cli_error("preview: out of memory");
        ui->status = CLI_EXIT_FAIL;
        return;
    }
    memset(&diag, 0, sizeof diag);
    st = uvt_image_save(path, img, flags, &diag);
    uvt_image_free(&copy);
    if (st != UVT_OK) {
        cli_report(path, &diag, st);
        snprintf(ui->note, sizeof ui->note, "save failed");
        ui->status = CLI_EXIT_FAIL;
        return;
    }
    fprintf(stderr, "uvtrace: saved %s: %dx%d, %d spp, %s%s\n", path, f->image.width,
            f->image.height, f->spp, uvt_aov_name(f->view.aov),
            f->quick ? " (the reduced first frame)" : "");
    snprintf(ui->note, sizeof ui->note, "saved %.120s", path);
}


/* Reads the back buffer (just drawn, not yet swapped) and writes it,
 * rows flipped to top-first, each byte k as k / 255 with UVT_IO_RAW so the
 * writer stores k again. */
bool pv_screenshot(pv_ui *ui, const char *path)
{
    int fw, fh, x, y, c;
    unsigned char *bytes;
    uvt_image img;
    uvt_diag diag;
    uvt_status st;
    GLenum err;

    glfwGetFramebufferSize(ui->win, &fw, &fh);
    if (fw < 1 || fh < 1) {
        cli_error("preview: --screenshot: the window has no pixels (%dx%d)", fw, fh);
        return false;
    }
    bytes = (unsigned char *)malloc((size_t)fw * (size_t)fh * 3);
    if (!bytes || uvt_image_new(&img, fw, fh, 3) != UVT_OK) {
        free(bytes);
        cli_error("preview: out of memory");
        return false;
    }
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, bytes);
    if ((err = glGetError()) != GL_NO_ERROR) {
        cli_error("preview: --screenshot: glReadPixels failed (OpenGL error 0x%x)", (unsigned)err);
        free(bytes);
        uvt_image_free(&img);
        return false;
    }
    for (y = 0; y < fh; y++)
        for (x = 0; x < fw; x++)
            for (c = 0; c < 3; c++)
                uvt_image_texel(&img, x, y)[c] =
                    (float)bytes[((size_t)(fh - 1 - y) * (size_t)fw + (size_t)x) * 3 + (size_t)c] / 255.0f;
    free(bytes);
    memset(&diag, 0, sizeof diag);
    st = uvt_image_save(path, &img, UVT_IO_RAW, &diag);
    uvt_image_free(&img);
    if (st != UVT_OK) {
        cli_report(path, &diag, st);
        return false;
    }
    if (ui->po->verbose) fprintf(stderr, "preview: screenshot %s: %dx%d\n", path, fw, fh);
    return true;
}

#endif
