/* fg_visemes — the viseme model and the viseme spline (paper §IV).
 *
 * Model: every viseme (fg_ipa.h) is an articulatory description (jaw
 * opening, lip spread, rounding, protrusion, upper-lip raise, lower-lip
 * tuck, lip press) turned into displacements of the capture markers.  The
 * paper's "synthetic viseme database" is built from jittered samples of
 * every viseme (intensity changes and co-articulation blends toward other
 * visemes) and reduced by PCA to FG_VISEME_PARAMS parameters α.  A viseme's
 * α is the projection of its canonical shape; the pause viseme is the
 * neutral closed mouth, i.e. the projection of zero displacement.
 * Marker displacement = mean + basisᵀ·α (capture mm).
 *
 * Spline: knots exactly as the paper places them (fg_viseme_knots), merged
 * where they coincide, then a natural cubic spline per α component, held
 * constant before the first and after the last knot. */
#ifndef FG_VISEMES_H
#define FG_VISEMES_H
#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

#include "fg_ipa.h"

#define FG_VISEME_PARAMS 6
/* Samples per viseme in the synthetic database (the first is canonical). */
#define FG_VISEME_DB_SAMPLES 16
/* Knots closer than this (seconds) are one knot: times and α averaged. */
#define FG_VISEME_KNOT_EPS 1e-3

/* An articulatory description of a mouth shape. */
typedef struct fg_articulation {
    float jaw_deg;     /* jaw rotation about the hinge, degrees (opening)  */
    float spread_mm;   /* mouth corners outward                            */
    float round_mm;    /* mouth corners inward (rounding)                  */
    float protrude_mm; /* lips forward                                     */
    float raise_mm;    /* upper lip up                                     */
    float tuck_mm;     /* lower lip up and back under the upper teeth      */
    float press_mm;    /* lips pressed together                            */
} fg_articulation;

/* The articulation of viseme v (fg_viseme), or NULL. */
const fg_articulation *fg_viseme_articulation(int v);

/* Marker displacements (count × 3, capture mm) for articulation `a` on a
 * layout given by positions (count × 3), groups (fg_marker_group) and lost
 * flags (lost markers get zero).  Returns 0, or -1 if the layout has no lip
 * markers to place the mouth from. */
int fg_viseme_displace(const fg_articulation *a, const float *pos, const uint8_t *groups, const uint8_t *lost,
                       size_t count, float *disp);

typedef struct fg_viseme_model {
    size_t marker_count;
    size_t dim;                                   /* 3 × marker_count      */
    float *mean;                                  /* dim                   */
    float *basis;                                 /* PARAMS × dim, rows    */
    double alpha[FG_VIS_COUNT][FG_VISEME_PARAMS]; /* per-viseme α          */
    double variance[FG_VISEME_PARAMS];            /* per component         */
    double total_variance;
    double covered; /* fraction in [0, 1]    */
    size_t samples; /* database rows         */
} fg_viseme_model;

/* Build the synthetic database on a layout and reduce it by PCA.
 * Deterministic.  Returns 0, or -1 with a message in err. */
int fg_viseme_model_build(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count,
                          fg_viseme_model *m, char *err, size_t errlen);
/* The same on the 103-site capture layout (fg_capture_layout.h). */
int fg_viseme_model_default(fg_viseme_model *m, char *err, size_t errlen);
void fg_viseme_model_free(fg_viseme_model *m);

/* Project a displacement (dim) onto the model: α = basis·(d − mean). */
void fg_viseme_project(const fg_viseme_model *m, const float *disp, double alpha[FG_VISEME_PARAMS]);

typedef struct fg_viseme_knot {
    double t;   /* seconds                          */
    int viseme; /* fg_viseme, -1 after merging two different ones */
    double alpha[FG_VISEME_PARAMS];
} fg_viseme_knot;

/* Upper bound of the knots fg_viseme_knots writes for n phonemes. */
#define FG_VISEME_KNOTS_MAX(n) (3 * (n) + 2)

/* Place the knots of the paper for phonemes ph[0..n) (sorted, covering
 * [0, T]): vowel/consonant: one at the median; diphthong: first viseme at
 * Q1, second at Q3; /h/: none; pause: at the start (index 0) t = 0, Q1, Q2;
 * at the end (index n−1) Q2, Q3, t = T; elsewhere Q1, Q2, Q3 (a lone pause
 * is both: 0, Q1, Q2, Q3, T).  Then sorts (stable) and merges knots within
 * FG_VISEME_KNOT_EPS (mean time, mean α).  out has room for
 * FG_VISEME_KNOTS_MAX(n); returns the count (0 if no phoneme makes one). */
size_t fg_viseme_knots(const fg_phoneme *ph, size_t n, double T, const fg_viseme_model *m, fg_viseme_knot *out);

/* Merge step alone (k sorted by t); returns the new count. */
size_t fg_viseme_knots_merge(fg_viseme_knot *k, size_t n, double eps);

/* α at frames f = 0..frames−1 (t = f/fps) into out (frames × PARAMS):
 * natural cubic spline through the knots, held outside them; with one knot
 * constant, with none the pause α of `m` (m may be NULL only if n > 0).
 * Returns 0, or -1 on allocation failure / bad arguments. */
int fg_viseme_spline_eval(const fg_viseme_knot *k, size_t n, const fg_viseme_model *m, double fps, size_t frames,
                          float *out);

#endif
