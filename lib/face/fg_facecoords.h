/* fg_facecoords — normalised face coordinates from feature points (docs/architecture.md §3.1).
 *
 * x runs from the subject's right (0) to left (1) with the midline at 0.5 and
 * the outer eye corners at about 0.25 / 0.75; y runs from the chin (0) to the
 * forehead feature point (1).  Both come from the neutral face's feature
 * points only, so a layout means the same thing on every mesh. */
#ifndef FG_FACECOORDS_H
#define FG_FACECOORDS_H
#include <facegraph/plugin.h>

typedef struct fg_face_frame {
    double origin[3]; /* point with x = 0.5 on the midline, y = 0 at the chin */
    double ex[3];     /* unit axis towards the subject's left                 */
    double ey[3];     /* unit axis towards the forehead (orthogonal to ex)    */
    double x_scale;   /* face-x units per model unit                          */
    double y_scale;   /* face-y units per model unit                          */
} fg_face_frame;

/* Build the frame from feature point positions (fg_feature order).
 * Returns 0, or -1 if the points are degenerate (coincident eyes, chin at
 * the forehead). */
int fg_face_frame_from_features(const float fp[FG_FP_COUNT][3], fg_face_frame *out);

/* Face coordinates of n points (n×3) into xy (n×2). */
void fg_face_coords(const fg_face_frame *f, const float *pts, size_t n, float *xy);

#endif
