/* fg_gltf_export — a head mesh and its vertex-space motion as glTF 2.0,
 * the weights animated with one LINEAR keyframe per frame, so every viewer
 * reproduces our frames exactly.  Viewers, DCCs and engines clamp morph
 * weights to [0, 1], so each motion shape becomes up to two targets,
 * "<name>+" (hi × shape, weight max(w, 0) / hi) and "<name>-" (lo × shape,
 * weight max(-w, 0) / -lo), hi and lo the shape's weight range over the
 * clip; a part that stays 0 and a shape that is zero everywhere are left
 * out.  Every target has NORMAL deltas: the normals of rest + target minus
 * the rest normals.
 *
 * The file leaves out what moves too little to show: since every weight
 * lies in [0, 1], the mesh at any time is off from the motion's by at most
 * the sum over the targets of what was left out at a vertex, and that sum
 * is kept under FG_GLTF_DROP_POSITION × the mesh's size (its bounding box's
 * longest side) at every vertex; the normal deltas left out sum to under
 * FG_GLTF_DROP_NORMAL at every vertex, and the deltas written are those of
 * the displacements written.  Half the 1e-4 of the face's size a viewer may
 * be off by, the other half left to float rounding.
 *
 * A rig (opts.rig) is the same for every line that animates the same
 * shapes on the same mesh: every non-zero shape becomes "<name>+" and
 * "<name>-", each scaled to move its farthest vertex by FG_GLTF_RIG_REACH
 * of the mesh's size, whatever the line.  The bound above holds while the
 * weights stay within 1, which takes a line moving a vertex that far;
 * beyond it the bound grows with the largest weight (opts.peak). */
#ifndef FG_GLTF_EXPORT_H
#define FG_GLTF_EXPORT_H
#include <facegraph/plugin.h>
#include <fg_gltf.h>

#define FG_GLTF_DROP_POSITION 5e-5
#define FG_GLTF_DROP_NORMAL 5e-5
/* A rig's target at weight 1 moves its farthest vertex by this much of the
 * mesh's size: farther than any part of a face moves. */
#define FG_GLTF_RIG_REACH 0.1

typedef struct fg_gltf_export_opts {
    int binary;           /* 1: .glb, 0: .gltf with the buffer embedded            */
    int metres;           /* 1: node scale turns model units into metres (glTF's
                     unit) using mesh_scale; 0: scale 1                    */
    const fg_track *pose; /* rigid head pose (qx qy qz qw tx ty tz) or NULL:
                             the node's rotation and translation animation */
    /* Write a rig and its clip (fg_gltf_write_rigged_fd; the _fd call
     * only): the rig's bytes go to rig(rig_user, ...). */
    fg_gltf_rig_fn rig;
    void *rig_user;
    double *peak; /* if not NULL: the largest target weight written */
} fg_gltf_export_opts;

/* motion may be NULL (a still mesh).  Returns FG_OK or a negative FG_E*
 * code with a message in err (the path or the input at fault). */
int fg_gltf_export(const fg_mesh *mesh, const fg_motion *motion, const char *path, const fg_gltf_export_opts *o,
                   char *err, size_t err_size);

/* The same written to fd (a host's temporary output, committed by the
 * caller); messages name path. */
int fg_gltf_export_fd(const fg_mesh *mesh, const fg_motion *motion, int fd, const char *path,
                      const fg_gltf_export_opts *o, char *err, size_t err_size);

/* The same handed to sink (fg_gltf.h), which writes it. */
int fg_gltf_export_to(const fg_mesh *mesh, const fg_motion *motion, fg_gltf_sink_fn sink, void *sink_user,
                      const char *path, const fg_gltf_export_opts *o, char *err, size_t err_size);

/* A rig's targets are kept for the next export of the same mesh and shapes
 * (in this process); this drops them, and the next rig is made afresh. */
void fg_gltf_export_forget_rig(void);

/* How many morph targets the export writes for `motion`, as a rig's when
 * `rig`. */
size_t fg_gltf_export_target_count(const fg_motion *motion, int rig);

#endif
