/* fe_curve_edit — edits of an intensity curve (the `curve` param of an
 * fg.intensity.curve/1 node), in the JSON forms lib/curve reads.
 *
 * Two layers.  The pure functions take a curve value (cJSON, not changed)
 * and return a new one (the caller owns it), or NULL with a one-line reason
 * in why[why_size]; every value they return parses with fg_curve_parse.
 * The fe_curve_doc_* wrappers read the node's curve from the document,
 * apply one of them and set the param with fe_doc_set_param (a caller that
 * wants one undo step per gesture brackets them with fe_history_begin/end).
 *
 * Keys stay sorted and at least FE_CURVE_MIN_GAP apart; values are clamped
 * to [0, FG_CURVE_MAX_INTENSITY]; a keyed curve always keeps one key. */
#ifndef FE_CURVE_EDIT_H
#define FE_CURVE_EDIT_H

#include <cjson/cJSON.h>
#include <stddef.h>

#include "fg_curve.h"

/* Key times are kept on a 1e-6 s grid, at least two steps apart: lib/curve
 * needs 1e-6 s, and two steps survive the rounding of t / 1e6. */
#define FE_CURVE_MIN_GAP 2e-6
/* Most keys a generator is turned into (fe_curve_to_keys). */
#define FE_CURVE_MAX_SAMPLED_KEYS 64

typedef struct fe_doc fe_doc;

/* The generators and their params, for widgets: NULL-terminated. */
extern const char *const fe_curve_generators[];
typedef struct fe_curve_gen_param {
    const char *name; /* JSON key, e.g. "from"                           */
    double def, min, max;
    const char *unit; /* "s" or NULL                                     */
} fe_curve_gen_param;
/* The params of generator `gen` (count in *n), or NULL for an unknown one. */
const fe_curve_gen_param *fe_curve_generator_params(const char *gen, size_t *n);

/* What a curve value is: FG_CURVE_KEYS or a generator kind; -1 if it does
 * not parse (reason in why).  A bare number counts as "constant". */
int fe_curve_kind(const cJSON *curve, char *why, size_t why_size);
/* Number of keys of a keyed curve (0 otherwise), and key i. */
size_t fe_curve_key_count(const cJSON *curve);
int fe_curve_key(const cJSON *curve, size_t i, double *t, double *v);

/* Add a key at (t, v); *index_out gets its index.  A key within
 * FE_CURVE_MIN_GAP of an existing one is refused. */
cJSON *fe_curve_add_key(const cJSON *curve, double t, double v, size_t *index_out, char *why, size_t why_size);
/* Move key i to (t, v), kept strictly between its neighbours. */
cJSON *fe_curve_move_key(const cJSON *curve, size_t i, double t, double v, char *why, size_t why_size);
/* Remove key i (refused for the last key). */
cJSON *fe_curve_remove_key(const cJSON *curve, size_t i, char *why, size_t why_size);
/* "step" | "linear" | "monotone" (keyed curves only). */
cJSON *fe_curve_set_interp(const cJSON *curve, const char *interp, char *why, size_t why_size);
/* Switch to generator `gen` with params fitted to the keys (constant: their
 * mean; ease: first to last key; pulse: lowest to highest; random walk:
 * their range); a generator switched to another keeps what both share. */
cJSON *fe_curve_to_generator(const cJSON *curve, const char *gen, char *why, size_t why_size);
/* Switch a generator back to keys sampled from it over [0, duration], as
 * few as keep the linear curve within 0.01 of it (at most
 * FE_CURVE_MAX_SAMPLED_KEYS), so nothing jumps.  A keyed curve is copied. */
cJSON *fe_curve_to_keys(const cJSON *curve, double duration, char *why, size_t why_size);
/* Set a generator's param (clamped to its range; random walk keeps
 * min <= mean <= max). */
cJSON *fe_curve_set_generator_param(const cJSON *curve, const char *param, double value, char *why, size_t why_size);

/* Sample the curve at n points evenly over [0, duration] (n >= 2: the
 * first at 0, the last at duration) into out[n], as the node evaluates it.
 * Returns 0, or -1 with the reason. */
int fe_curve_sample(const cJSON *curve, double duration, size_t n, float *out, char *why, size_t why_size);

/* ---- on the document: node is an fg.intensity.curve/1 node id -------- */

/* The node's curve value (its param, or the descriptor's default), owned by
 * the caller; NULL with a reason. */
cJSON *fe_curve_doc_get(const fe_doc *doc, const char *node, char *why, size_t why_size);
/* Apply new_value (taken) as the node's curve.  Returns 0, or -1 with the
 * reason (new_value NULL: -1 and why kept as the pure function set it). */
int fe_curve_doc_set(fe_doc *doc, const char *node, cJSON *new_value, char *why, size_t why_size);

int fe_curve_doc_add_key(fe_doc *doc, const char *node, double t, double v, size_t *index_out, char *why,
                         size_t why_size);
int fe_curve_doc_move_key(fe_doc *doc, const char *node, size_t i, double t, double v, char *why, size_t why_size);
int fe_curve_doc_remove_key(fe_doc *doc, const char *node, size_t i, char *why, size_t why_size);
int fe_curve_doc_set_interp(fe_doc *doc, const char *node, const char *interp, char *why, size_t why_size);
int fe_curve_doc_to_generator(fe_doc *doc, const char *node, const char *gen, char *why, size_t why_size);
int fe_curve_doc_to_keys(fe_doc *doc, const char *node, double duration, char *why, size_t why_size);
int fe_curve_doc_set_generator_param(fe_doc *doc, const char *node, const char *param, double value, char *why,
                                     size_t why_size);

#endif
