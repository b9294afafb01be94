/* fg_gltf_export — a head mesh and its vertex-space motion as glTF 2.0,
 * the weights animated with one LINEAR keyframe per frame, so every viewer
 * reproduces our frames exactly.  Viewers, DCCs and engines clamp morph
 * weights to [0, 1], so each motion shape becomes up to two targets,
 * "<name>+" (hi × shape, weight max(w, 0) / hi) and "<name>-" (lo × shape,
 * weight max(-w, 0) / -lo), hi and lo the shape's weight range over the
 * clip; a part that stays 0 and a shape that is zero everywhere are left
 * out.  Every target has NORMAL deltas: the normals of rest + target minus
 * the rest normals. */
#ifndef FG_GLTF_EXPORT_H
#define FG_GLTF_EXPORT_H
#include <facegraph/plugin.h>

typedef struct fg_gltf_export_opts {
    int binary;           /* 1: .glb, 0: .gltf with the buffer embedded            */
    int metres;           /* 1: node scale turns model units into metres (glTF's
                     unit) using mesh_scale; 0: scale 1                    */
    const fg_track *pose; /* rigid head pose (qx qy qz qw tx ty tz) or NULL:
                             the node's rotation and translation animation */
} fg_gltf_export_opts;

/* motion may be NULL (a still mesh).  Returns FG_OK or a negative FG_E*
 * code with a message in err (the path or the input at fault). */
int fg_gltf_export(const fg_mesh *mesh, const fg_motion *motion, const char *path, const fg_gltf_export_opts *o,
                   char *err, size_t err_size);

/* The same written to fd (a host's temporary output, committed by the
 * caller); messages name path. */
int fg_gltf_export_fd(const fg_mesh *mesh, const fg_motion *motion, int fd, const char *path,
                      const fg_gltf_export_opts *o, char *err, size_t err_size);

/* How many morph targets the export writes for `motion`. */
size_t fg_gltf_export_target_count(const fg_motion *motion);

#endif
