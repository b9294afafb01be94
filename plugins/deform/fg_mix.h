/* fg_mix — the region mixer's core (paper §V.A last step, §V.C).
 *
 * Per-vertex region weights from the layout at each vertex's face
 * coordinates (eq. 4–5, nested splits multiply); per-marker keep flags:
 * a marker keeps its motion in region r's input iff its weight for r is
 * > 0 (inside the region or in one of its joints — the paper's rule), else
 * it is zeroed.  A marker's weight is that of the vertex it is bound to,
 * so the deformer, which sees only the per-vertex weights, applies the
 * same flags (fg_mix_keep_from_weights).
 *
 * The mixed motion concatenates the shapes of every connected region
 * (masked), with shape_region = the region index and names
 * "<region>.<input shape name>".  All inputs must share fps; the output has
 * the longest input's frame count and a shorter input holds its last
 * frame's weights (a clip whose expression ends early keeps its final
 * pose rather than snapping to neutral). */
#ifndef FG_MIX_H
#define FG_MIX_H
#include <facegraph/plugin.h>
#include "fg_layout.h"

typedef void *(*fg_mix_alloc_fn)(void *ctx, size_t bytes); /* zeroed */

/* vertex_w: V × R weights; marker_keep: K × R flags (1 keep, 0 zeroed).
 * Returns FG_OK or FG_EINVAL (degenerate feature points) with err. */
int fg_mix_fields(const fg_layout_tree *t, const fg_mesh *m, float *vertex_w, float *marker_keep, char *err,
                  size_t err_size);

/* The keep flags from per-vertex weights: marker k is kept for region r
 * iff its bound vertex has weight > 0 for r.  The mixer's masks, and the
 * markers that take part in deforming region r's shapes
 * (fg_deform_region_shapes).  keep: K × R. */
void fg_mix_keep_from_weights(const fg_mesh *m, const float *vertex_w, size_t R, float *keep);

/* in[r]: region r's marker motion or NULL (neutral).  Fills out's fields
 * after the header (space, fps, frames, shapes, weights, names, regions).
 * Errors name the region's input port. */
int fg_mix_motion(const fg_layout_tree *t, const fg_mesh *m, const float *marker_keep, const fg_motion *const *in,
                  fg_motion *out, fg_mix_alloc_fn alloc, void *ctx, char *err, size_t err_size);

#endif
