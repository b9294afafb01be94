/* fg_render_args — the params of the nodes that draw the head: the camera
 * param group and its reader, and the parsing of the text params (frame
 * selections and background colours), kept apart so tests check it. */
#ifndef FG_RENDER_ARGS_H
#define FG_RENDER_ARGS_H
#include <facegraph/plugin.h>
#include <stddef.h>

/* The camera params, declared once for every node that draws the head
 * (fg.render.frames/1, fg.playback/1, fg.export.video/1): expand
 * FG_CAMERA_PARAMS inside an fg_param_desc array, read them with
 * fg_render_read_camera. */
#define FG_CAMERA_PARAMS                                                                                    \
    FG_PARAM_FLOAT("yaw", "0", -180, 180, "deg",                                                            \
                   "Camera turn about the vertical axis; positive looks from the subject's left. "          \
                   "0 = front view."),                                                                      \
        FG_PARAM_FLOAT("pitch", "0", -89, 89, "deg", "Camera elevation; positive looks down from above."),  \
        FG_PARAM_FLOAT("distance", "0", 0, 1e6, "model units",                                              \
                       "Camera distance from the head's centre; 0 frames the face (chin to forehead fills " \
                       "most of the frame height; fg.playback/1 frames the whole head)."),                  \
        FG_PARAM_FLOAT("fov", "25", 1, 120, "deg", "Vertical field of view.")

/* The camera the FG_CAMERA_PARAMS of ps give: fg_camera_default() with
 * their yaw, pitch, distance (0: frame automatically) and field of view. */
struct fg_camera;
void fg_render_read_camera(const fg_params *ps, struct fg_camera *cam);

/* Frame selection: "all", or comma-separated items, each a frame index N,
 * a range A:B (A included, B excluded, either may be omitted: "10:", ":50")
 * or a stepped range A:B:S ("::5" = every 5th frame).  With total == 0 only
 * the syntax is checked.  Otherwise *out (malloc'd, caller frees) receives
 * the selected frames in the order written, and every index must be below
 * total.  Returns 0, or -1 with err set. */
int fg_render_parse_frames(const char *spec, size_t total, size_t **out, size_t *count, char *err, size_t err_len);

/* Background: "gradient" (the default dark gradient), "#rrggbb" (solid) or
 * "#rrggbb,#rrggbb" (top, bottom).  Writes sRGB in [0,1].  Returns 0 or -1. */
int fg_render_parse_background(const char *spec, float top[3], float bottom[3], char *err, size_t err_len);

/* The default camera: frames the face rather than the whole head.  From
 * the mesh's feature points (chin, forehead, eye corners) it aims cam at
 * the face's centre, a little above the mid-point of chin and forehead,
 * and sets the distance so that chin to forehead fills 69 % of the frame
 * height (the face from chin to crown nearly all of it), or the face's
 * width fits when the frame is narrow.  Keeps cam's yaw, pitch and field
 * of view.  Returns 0, or -1 (cam unchanged) when the feature points give
 * no usable face. */
struct fg_mesh;
int fg_render_frame_face(const struct fg_mesh *mesh, int width, int height, struct fg_camera *cam);

#endif
