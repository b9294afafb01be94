/* fg_curve — the changing-expression (intensity) curve, paper §V.A (end).
 *
 * JSON forms (the FG_PARAM_CURVE value):
 *   {"keys": [[t, v], ...], "interp": "step" | "linear" | "monotone"}
 *       t in seconds, strictly increasing; v in [0, 2] (1 is the captured
 *       expression, above 1 exaggerates it for animators).  Before the first
 *       key the first value holds, after the last the last.  "monotone" is
 *       Fritsch–Carlson monotone cubic Hermite: between two keys it stays
 *       between their values, so it never leaves [0, 2].
 *   {"generator": "constant", "value": 1}
 *   {"generator": "ease_in_out", "from": 0, "to": 1, "start": 0, "duration": 1}
 *   {"generator": "pulse", "low": 0, "high": 1, "period": 2, "duty": 0.5, "ramp": 0.2}
 *   {"generator": "random_walk", "seed": 1, "mean": 0.6, "sigma": 0.25,
 *                                "step": 0.5, "min": 0, "max": 1}
 *       a seeded mean-reverting walk with a knot every `step` seconds,
 *       interpolated monotone-cubically (smooth, inside [min, max]).
 * Every number is finite; times (key times, start, duration, period, ramp,
 * step, tau) lie within 1e6 s of zero and keys at least 1e-6 s apart, so
 * the curve is defined (in [0, FG_CURVE_MAX_INTENSITY]) everywhere. */
#ifndef FG_CURVE_H
#define FG_CURVE_H
#include <stddef.h>
#include <stdint.h>


/* Highest intensity a curve may reach: 1 plays the expression as captured,
 * 2 doubles its displacement. */
#define FG_CURVE_MAX_INTENSITY 2.0

typedef enum fg_curve_kind {
    FG_CURVE_KEYS = 0,
    FG_CURVE_CONSTANT,
    FG_CURVE_EASE,
    FG_CURVE_PULSE,
    FG_CURVE_RANDOM_WALK
} fg_curve_kind;
typedef enum fg_curve_interp { FG_INTERP_STEP = 0, FG_INTERP_LINEAR, FG_INTERP_MONOTONE } fg_curve_interp;

typedef struct fg_curve {
    int kind;
    int interp;
    size_t count;      /* keys (random_walk: knots made on demand)     */
    double *t, *v, *m; /* key times, values, Hermite tangents           */
    double p[6];       /* generator params (see fg_curve.c)             */
    uint64_t seed;
} fg_curve;

/* Parse and validate.  Returns FG_OK, or FG_EINVAL / FG_ENOMEM with one
 * line in err (err_len bytes; 512 hold any message) and a JSON path
 * relative to the curve value ("keys[2][1]", "" for the whole value) in
 * path_buf. */
int fg_curve_parse(const char *json, fg_curve *c, char *path_buf, size_t path_len, char *err, size_t err_len);
/* Prepare a random walk for [0, duration] (no-op for other kinds). */
int fg_curve_prepare(fg_curve *c, double duration);
double fg_curve_eval(const fg_curve *c, double t);
void fg_curve_free(fg_curve *c);

/* Build a keyed curve directly (tests): copies the arrays. */
int fg_curve_from_keys(fg_curve *c, const double *t, const double *v, size_t n, int interp);

#endif
