/* fg_render_node — what the two render plugins' nodes share: the camera
 * and look params, reading them, checking the mesh and motion inputs.
 * fg.render.frames/1 (fg_render.so) and fg.playback/1 (fg_playback.so)
 * live in separate plugin files so that rendering frames does not load
 * SDL2. */
#ifndef FG_RENDER_NODE_H
#define FG_RENDER_NODE_H
#include <facegraph/plugin.h>

#include "fg_raster.h"
#include "fg_render_args.h"

/* The camera group (fg_render_args.h) and the look of the picture. */
#define FG_RENDER_CAMERA_PARAMS                                                                             \
    FG_CAMERA_PARAMS,                                                                                       \
        FG_PARAM_STRING(                                                                                    \
            "background", "gradient",                                                                       \
            "\"gradient\", a solid \"#rrggbb\" or a vertical gradient \"#rrggbb,#rrggbb\" (top, bottom)."), \
        FG_PARAM_BOOL("antialias", "true", "2×2 supersampled edges (off: one sample per pixel).")

/* Read the camera and look params.  Returns FG_OK or FG_EINVAL with the
 * error reported. */
int fg_render_read_look(const fg_params *ps, fg_camera *cam, fg_raster_opts *o, const fg_host *h);
/* Where a rasterizer error points (a param path), or NULL. */
const char *fg_render_error_path(const char *msg);
/* Check the mesh (and the motion, if connected) the renderer depends on. */
int fg_render_check_inputs(const fg_mesh *mesh, const fg_motion *mo, const fg_host *h);
/* Begin the output `path` and write the image into its temporary file,
 * checking every write and the close; the output is then left open for
 * output_commit.  Returns FG_OK, or an error reported with the output
 * aborted. */
int fg_render_write_png_output(const fg_host *h, const char *path, int width, int height, const uint8_t *rgb);
/* Nodes without instance state. */
int fg_render_no_create(const fg_params *ps, void **inst, const fg_host *h);
void fg_render_no_destroy(void *inst, const fg_host *h);

#endif
