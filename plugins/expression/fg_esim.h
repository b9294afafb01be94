/* fg_esim — the simulated capture session (paper §II; docs/architecture.md §6).
 *
 * An actress wearing the 103 capture markers (fg_capture_layout.h) reads N
 * phoneme-balanced sentences (fg_vocab.h) in 7 emotions at 100 fps.  Per
 * take: speech motion from the TTS phoneme timings and the viseme model
 * (fg_visemes.h: knots + spline, marker displacement = mean + basisᵀα),
 * emotion motion from FACS prototypes (fg_au.h) whose intensity varies
 * smoothly over time with a slight left/right asymmetry, a rigid head
 * motion, Gaussian marker noise, and the 11 lost markers recorded as NaN.
 * Frames are stored raw, as captured — nothing is aligned.
 *
 * Timing: FG_ESIM_TIMING_RATE (default) re-synthesizes each emotion at its
 * own espeak-ng speaking rate (fg_esim_rates: sad slower, angry faster);
 * FG_ESIM_TIMING_WARP plays the neutral take through a known smooth,
 * monotone time warp per take (mean rate from the same table), so tests
 * can check the recovered alignment against it (sim_truth.time_map). */
#ifndef FG_ESIM_H
#define FG_ESIM_H
#include <stddef.h>
#include <stdint.h>

#include "fg_eutil.h"

enum { FG_ESIM_TIMING_RATE = 0, FG_ESIM_TIMING_WARP = 1 };

/* Speaking rate per emotion (words per minute), fg_emotion_names order. */
extern const int fg_esim_rates[FG_EMOTION_COUNT];

typedef struct fg_esim_opts {
    size_t sentences; /* N (the paper: 539)                           */
    uint64_t seed;
    int timing;        /* FG_ESIM_TIMING_*                             */
    double noise_mm;   /* marker noise σ per axis (0.1 mm)             */
    double fps;        /* 100                                          */
    unsigned emotions; /* bit mask of emotions to record (0 = all)     */
    fg_core_progress_fn progress;
    void *progress_ctx;
    void (*log)(void *ctx, const char *msg); /* optional                  */
} fg_esim_opts;

void fg_esim_defaults(fg_esim_opts *o);

/* Record a session into a new database file at path (must not exist; on
 * failure nothing is left there). */
int fg_esim_run(const char *path, const fg_esim_opts *o, char *err, size_t err_len);

/* Rigid head pose at time t for a take's seed: p' = R p + t (row-major R). */
void fg_esim_head(uint64_t take_seed, double t, double R[9], double tr[3]);

#endif
