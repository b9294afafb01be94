/* fg_bsolve — a linear motion solved onto a blendshape basis, frame by frame.
 *
 * The motion to fit is linear like every facegraph motion: frame f is
 * y_f = sum_k in_weights[f·K + k] · in_shapes[k]  (K shapes of D numbers).
 * For each frame the solver finds weights w_f in [0, 1]^J minimising
 *     |B^T w_f − y_f|^2 + λ |w_f − w_{f−1}|^2
 * (B: the J basis shapes; λ = smooth · trace(B B^T) / J, so `smooth` has no
 * unit; w_{−1} = 0).  The frame never needs to be formed: only the J × J
 * Gram matrix B B^T and the J × K products B S^T are, with BLAS, and each
 * frame is a J-variable box-constrained quadratic solved exactly by an
 * active-set method warm-started from the previous frame. */
#ifndef FG_BSOLVE_H
#define FG_BSOLVE_H
#include <stddef.h>

typedef struct fg_bsolve_problem {
    size_t shape_count;       /* J basis shapes                              */
    size_t dim;               /* D numbers per shape                         */
    const float *shapes;      /* J × D                                       */
    size_t in_count;          /* K shapes of the motion to fit               */
    const float *in_shapes;   /* K × D                                       */
    size_t frames;            /* F                                           */
    const float *in_weights;  /* F × K                                       */
    double smooth;            /* >= 0: temporal smoothness (0: none)         */
    const unsigned char *use; /* D flags (1: fit this number) or NULL (all)  */
} fg_bsolve_problem;

typedef struct fg_bsolve_stats {
    /* Over the numbers fitted (D, or those `use` flags): */
    double rms_motion;   /* sqrt(mean over frames of |y_f|^2 / D)       */
    double rms_residual; /* the same for the residual y_f − B^T w_f     */
    double max_residual; /* largest per-frame |y_f − B^T w_f| / sqrt(D) */
    size_t max_residual_frame;
    size_t iterations;  /* active-set steps over all frames            */
    size_t unconverged; /* frames that hit the step limit (kept feasible) */
} fg_bsolve_stats;

/* Solve `p` into weights[F × J] (each in [0, 1]).  Returns 0, or -1 with a
 * message in err (bad sizes, non-finite input, out of memory). */
int fg_bsolve(const fg_bsolve_problem *p, float *weights, fg_bsolve_stats *stats, char *err, size_t err_size);

#endif
