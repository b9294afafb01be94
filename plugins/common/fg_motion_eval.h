/* fg_motion_eval — evaluate a linear motion (fg.motion) frame by frame.
 *
 * out[f][d] = base[d] + sum_j weights[(f0+f)*J + j] * shapes[j*D + d]
 * for frames f0 .. f0+n-1: one OpenBLAS sgemm (n×J)·(J×D), which is the
 * physical limit for this step.  Renderer and exporters call this. */
#ifndef FG_MOTION_EVAL_H
#define FG_MOTION_EVAL_H
#include <facegraph/plugin.h>

/* base: D values (e.g. rest positions) or NULL for pure displacements.
 * out: n × D floats.  Returns FG_OK, or FG_EINVAL if the frame range
 * lies outside the motion. */
int fg_motion_eval(const fg_motion *m, const float *base, size_t f0, size_t n, float *out);

#endif
