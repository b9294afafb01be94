/* fg_ebuild — the paper's processing of a capture database (§II):
 *   1. reference: the neutral frame with the smallest mouth opening (mean
 *      upper-lip to lower-lip distance, which head motion does not change),
 *      searched in the pauses (mouth at rest) and, if none, everywhere,
 *      brought onto the layout's rest positions by a similarity fit;
 *   2. every frame of every take aligned to the reference (similarity fit
 *      on the stable markers, fg_au_stable_markers), removing head motion,
 *      then low-pass filtered along time (9-tap binomial, -3 dB at about
 *      9 Hz) against marker noise;
 *   3. every expressive take time-warped phoneme by phoneme onto the
 *      neutral take of the same sentence (phonemes matched by symbol, LCS;
 *      monotone cubic time map through the matched boundaries) and resampled
 *      at the neutral frames;
 *   4. pure expression = warped expressive − neutral (lost markers zero);
 *   5. PCA to 5 dimensions per emotion, variance covered reported, and the
 *      coefficient sequence of every take.
 * All derived tables are rewritten in one transaction. */
#ifndef FG_EBUILD_H
#define FG_EBUILD_H
#include <stddef.h>
#include <stdint.h>

#include "fg_edb.h"
#include "fg_eutil.h"

typedef struct fg_ebuild_report {
    int64_t reference_take;
    size_t reference_frame;
    double reference_opening_mm;
    size_t takes_used[FG_EMOTION_COUNT];
    size_t frames[FG_EMOTION_COUNT];
    double covered[FG_EMOTION_COUNT]; /* variance covered by 5 PCs, 0..1  */
    size_t skipped;                   /* expressive takes with no neutral */
} fg_ebuild_report;

typedef struct fg_ebuild_opts {
    fg_core_progress_fn progress;
    void *progress_ctx;
    void (*log)(void *ctx, const char *msg);
    /* Tests only: called (with progress_ctx) once every take is read,
     * before anything is written; non-zero aborts the build. */
    int (*before_write)(void *ctx, const char *path, char *err, size_t err_len);
} fg_ebuild_opts;

int fg_ebuild_run(const char *path, const fg_ebuild_opts *o, fg_ebuild_report *rep, char *err, size_t err_len);

/* Knots of the phoneme-by-phoneme time map from a neutral take (times t)
 * to an expressive take (times τ): matched phoneme boundaries, plus the two
 * ends; strictly increasing in both.  kn/kt need room for 2·(nn + nt) + 2.
 * Returns the knot count. */
size_t fg_ebuild_time_knots(const fg_edb_phone *neu, size_t nn, double Tn, const fg_edb_phone *take, size_t nt,
                            double Tt, double *kn, double *kt);
/* Evaluation of the map: monotone cubic Hermite (Fritsch–Carlson) through
 * the knots, so it is monotone and smooth; held past the ends. */
double fg_ebuild_time_eval(const double *kn, const double *kt, size_t n, double t);

/* Align one take's raw frames (F × K × 3, NaN = missing) to `ref` (K × 3)
 * on the stable markers; lost markers come out zero.  FG_EINVAL (with the
 * frame and marker named) on a missing sample of a used marker. */
int fg_ebuild_align(const float *raw, size_t F, size_t K, const float *ref, const uint8_t *stable, const uint8_t *lost,
                    float *aligned, const char *where, char *err, size_t err_len);

#endif
