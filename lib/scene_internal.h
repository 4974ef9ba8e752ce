/* scene_internal.h - what the scene reader (scene_read.c) needs from the
 * scene model (scene.c) beyond the public builders. Not installed. */
#ifndef UVT_SCENE_INTERNAL_H
#define UVT_SCENE_INTERNAL_H

#include "uvtrace/scene.h"

/* Appends a texture without checking the image (the UVT_SCENE_NO_FILES
 * placeholder is empty, which uvt_scene_add_texture refuses); image and
 * path (malloc'ed, may be NULL) are owned by the scene from here on, and
 * freed on failure. UVT_ERR_LIMIT or UVT_ERR_NOMEM. */
uvt_status uvt__scene_push_texture(uvt_scene *scene, uvt_image image, char *path, int *index);

#endif
