/* fg_resample — a motion's weights at another frame rate, for exporters.
 *
 * Output frame i shows time i / fps (the clip's length (F − 1) / in->fps
 * kept: floor(T · fps + 1e-9) + 1 frames), its weights interpolated
 * linearly between the two nearest input frames; except that every closure
 * and every peak of the mouth's opening (a local minimum or maximum of
 * `opening`, one value per input frame, that stands out by at least 2 % of
 * the clip's range of opening) is moved whole onto the nearest output frame
 * free for it (at most one output frame away), so that a short bilabial
 * closure or the widest opening of a syllable is never blended away.
 * The shapes are shared with `in`, not copied. */
#ifndef FG_RESAMPLE_H
#define FG_RESAMPLE_H
#include <facegraph/plugin.h>

typedef struct fg_resampled {
    fg_motion motion; /* shapes, names, regions: `in`'s; weights owned */
    size_t kept;      /* extrema moved onto a frame                    */
    size_t lost;      /* extrema with no free frame near them          */
} fg_resampled;

/* Rates an exporter may write. */
int fg_resample_rate_ok(double fps);

/* The inner-lip distance of a vertex-space motion at each of its frames
 * (F values, malloc'd), from the mesh's lip feature points; NULL when out of
 * memory or the mesh has no such points. */
float *fg_resample_mouth_opening(const fg_mesh *mesh, const fg_motion *m);

/* Resample `in` to `fps` (any positive rate; the same rate copies).
 * opening may be NULL (plain linear interpolation).  Returns FG_OK or
 * FG_ENOMEM. */
int fg_resample_motion(const fg_motion *in, const float *opening, double fps, fg_resampled *out);
void fg_resampled_free(fg_resampled *r);

#endif
