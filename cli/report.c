/* report.c - the messages of failed library calls, written the same way by
 * every subcommand (cli.h): a uvt_diag as "file:line:column: message"; the
 * scene loaded and prepared for rendering, or the reason why not; OUT
 * checked and written, or the reason why not. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

void cli_report(const char *path, uvt_diag *diag, uvt_status st)
{
    char msg[1024];
    if (diag->file[0] == '\0') snprintf(diag->file, sizeof diag->file, "%s", path);
    if (diag->message[0] == '\0') snprintf(diag->message, sizeof diag->message, "%s", uvt_strerror(st));
    cli_error("%s", uvt_diag_format(diag, msg, sizeof msg));
}

bool cli_load_scene(const char *path, int filter, uvt_scene *scene, uvt_renderer **renderer)
{
    uvt_diag diag;
    uvt_status st;

    memset(&diag, 0, sizeof diag);
    st = uvt_scene_load(path, scene, &diag);
    if (st != UVT_OK) {
        cli_report(path, &diag, st);
        return false;
    }
    if (filter >= 0) {
        size_t i;
        for (i = 0; i < scene->n_materials; i++) scene->materials[i].sampler.filter = (uvt_filter)filter;
    }
    st = uvt_renderer_new(scene, renderer);
    if (st != UVT_OK) {
        cli_error("%s: cannot prepare the scene: %s", path, uvt_strerror(st));
        uvt_scene_free(scene);
        return false;
    }
    return true;
}

bool cli_check_out(const char *path, int width, int height, int channels)
{
    uvt_diag diag;
    uvt_status st;

    memset(&diag, 0, sizeof diag);
    st = cli_save_check(path, width, height, channels, &diag);
    if (st == UVT_OK) return true;
    cli_report(path, &diag, st);
    return false;
}

bool cli_write(const char *path, const uvt_image *img, unsigned flags)
{
    uvt_diag diag;
    uvt_status st;

    memset(&diag, 0, sizeof diag);
    st = cli_save(path, img, flags, &diag);
    if (st != UVT_OK) {
        cli_report(path, &diag, st);
        return false;
    }
    if (cli_interrupted()) {
        cli_error("interrupted while writing %s, which was finished first", path);
        return false;
    }
    return true;
}
