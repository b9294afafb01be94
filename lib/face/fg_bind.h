/* fg_bind — turn any triangle mesh plus a binding file into a complete
 * fg_mesh: feature points, the capture → model similarity D (eq. 1), every
 * capture marker bound to the surface, face coordinates, and the cuts that
 * keep surface distances from crossing a closed mouth or closed eyelids.
 *
 * BINDING FILE (JSON, also docs/binding.md):
 *   {
 *     "fg_binding": 1,                      required, format version
 *     "mesh": "canonical_face_model.glb",   optional, informational
 *     "features": {                         required, all 11 of fg_feature:
 *       "right_eye_outer": 33, "right_eye_inner": 133, "left_eye_inner": 362,
 *       "left_eye_outer": 263, "nose_tip": 4, "right_mouth_corner": 61,
 *       "left_mouth_corner": 291, "upper_lip_inner": 13,
 *       "lower_lip_inner": 14, "chin": 152, "forehead": 10 },
 *     "upper_inner_lip": [78, 191, ..., 308],  optional (both or neither):
 *     "lower_inner_lip": [78, 95, ..., 308],   the inner lip contours, corner
 *                                              to corner, where the mouth is
 *                                              not a hole in the mesh
 *     "eyelids": [ {"upper": [...], "lower": [...]} ],  optional, corner to
 *                                              corner, for closed eye slits
 *     "match_tolerance": 0.01                  optional, model units
 *   }
 * A vertex is given either by index (an integer) or by position ([x, y, z]
 * in model units: the nearest vertex, which must lie within
 * match_tolerance, default 1e-3 of the bounding box diagonal).  Positions
 * make one binding work for every vertex order of the same mesh (the
 * MediaPipe face as written by assimp).
 *
 * Cuts: vertices near the mouth are labelled lip_side 1 (above the inner
 * lip contour) or 2 (below), between the mouth corners; edges joining the
 * two sides and edges joining an upper to a lower eyelid contour are cut
 * edges.  Marker binding: capture marker c → D(c) → the nearest point on
 * the surface; upper-lip markers never bind to triangles touching the lower
 * side and lower-lip markers never to the upper side. */
#ifndef FG_BIND_H
#define FG_BIND_H
#include <facegraph/plugin.h>

/* Zeroed memory; the bound mesh's arrays all come from here. */
typedef void *(*fg_bind_alloc_fn)(void *ctx, size_t bytes);

typedef struct fg_bind_input {
    size_t vertex_count;
    const float *positions; /* V × 3                                      */
    const float *normals;   /* V × 3 or NULL (computed from the faces)    */
    const float *uvs;       /* V × 2 or NULL                              */
    size_t triangle_count;
    const uint32_t *indices; /* T × 3, already range-checked               */
    const char *name;        /* mesh name                                  */
    const float *colors;     /* V × 3 linear RGB, or NULL (skin and lips
                                coloured by part)                          */
} fg_bind_input;

/* Parse the binding (binding_text, read from binding_path which is only
 * used in messages) and fill every field of *out after the header.
 * Returns FG_OK, or FG_EINVAL / FG_ENOMEM with "<binding_path>:line:col:
 * <json path>: message" or "<binding_path>: <json path>: message" in err. */
int fg_bind_head(const fg_bind_input *in, const char *binding_path, const char *binding_text, fg_mesh *out,
                 fg_bind_alloc_fn alloc, void *ctx, char *err, size_t err_size);

/* Names of fg_feature values as used in binding files. */
extern const char *const fg_feature_names[FG_FP_COUNT];

#endif
