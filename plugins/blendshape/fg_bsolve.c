/* fg_bsolve — bounded, temporally smooth least squares onto a blendshape
 * basis (fg_bsolve.h). */
#include "fg_bsolve.h"

#include <cblas.h>
#include <lapacke.h>

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Columns converted to double at a time: the Gram products are exact in
 * double while the float inputs are never copied whole. */
#define CHUNK 4096

static int fail(char *err, size_t n, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    if (err && n) vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}

/* Copy columns [c0, c0+nc) of a rows × dim float matrix into a rows × nc
 * double one; 0 if every value is finite. */
static int chunk_to_double(const float *m, size_t rows, size_t dim, size_t c0, size_t nc, const unsigned char *use,
                           double *out) {
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < nc; c++) {
            float v = m[r * dim + c0 + c];
            if (!isfinite(v)) return -1;
            out[r * nc + c] = !use || use[c0 + c] ? v : 0.0;
        }
    return 0;
}

/* G = B B^T (J × J), C = B S^T (J × K), H = S S^T (K × K), accumulated
 * over column chunks. */
static int gram_products(const fg_bsolve_problem *p, double *G, double *C, double *H, char *err, size_t n) {
    size_t J = p->shape_count, K = p->in_count, D = p->dim;
    size_t nc = D < CHUNK ? D : CHUNK;
    double *b = malloc(J * nc * sizeof *b), *s = malloc((K ? K : 1) * nc * sizeof *s);
    int rc = 0;
    if (!b || !s) {
        rc = fail(err, n, "out of memory");
        goto done;
    }
    for (size_t c0 = 0; c0 < D; c0 += nc) {
        size_t w = D - c0 < nc ? D - c0 : nc;
        if (chunk_to_double(p->shapes, J, D, c0, w, p->use, b)) {
            rc = fail(err, n, "the basis has a non-finite value");
            goto done;
        }
        if (chunk_to_double(p->in_shapes, K, D, c0, w, p->use, s)) {
            rc = fail(err, n, "the motion has a non-finite shape value");
            goto done;
        }
        double beta = c0 ? 1.0 : 0.0;
        cblas_dsyrk(CblasRowMajor, CblasUpper, CblasNoTrans, (int)J, (int)w, 1.0, b, (int)w, beta, G, (int)J);
        if (K) {
            cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)J, (int)K, (int)w, 1.0, b, (int)w, s, (int)w,
                        beta, C, (int)K);
            cblas_dsyrk(CblasRowMajor, CblasUpper, CblasNoTrans, (int)K, (int)w, 1.0, s, (int)w, beta, H, (int)K);
        }
    }
    for (size_t i = 0; i < J; i++)
        for (size_t j = 0; j < i; j++) G[i * J + j] = G[j * J + i];
    for (size_t i = 0; i < K; i++)
        for (size_t j = 0; j < i; j++) H[i * K + j] = H[j * K + i];
done:
    free(b);
    free(s);
    return rc;
}

/* Per-frame workspace of the active-set solve. */
typedef struct qp {
    size_t J;
    const double *A;   /* J × J, symmetric positive definite */
    double *sub, *rhs; /* the free block and its right-hand side */
    int *freeidx;
} qp;

/* Minimise ½ xᵀAx − bᵀx over the box [0, 1]^J.  `x` and `state` (0 free,
 * −1 at 0, +1 at 1) come in feasible and consistent (the previous frame's)
 * and leave optimal.  Returns the number of steps, or −steps when the
 * limit was hit (x still feasible). */
static long box_qp(qp *q, const double *b, double *x, signed char *state, double tol) {
    size_t J = q->J;
    const double *A = q->A;
    long limit = 10 * (long)J + 20, steps = 0;
    for (; steps < limit; steps++) {
        size_t nf = 0;
        for (size_t j = 0; j < J; j++)
            if (!state[j]) q->freeidx[nf++] = (int)j;
        /* z_F solves A_FF z_F = b_F − A_FB x_B. */
        for (size_t a = 0; a < nf; a++) {
            size_t i = (size_t)q->freeidx[a];
            double r = b[i];
            for (size_t j = 0; j < J; j++)
                if (state[j]) r -= A[i * J + j] * x[j];
            q->rhs[a] = r;
            for (size_t c = 0; c < nf; c++) q->sub[a * nf + c] = A[i * J + (size_t)q->freeidx[c]];
        }
        if (nf && LAPACKE_dposv(LAPACK_ROW_MAJOR, 'U', (lapack_int)nf, 1, q->sub, (lapack_int)nf, q->rhs, 1) != 0)
            return -(steps + 1);
        double alpha = 1.0;
        int block = -1;
        for (size_t a = 0; a < nf; a++) {
            size_t i = (size_t)q->freeidx[a];
            double zi = q->rhs[a], d = zi - x[i];
            if (zi < 0 && d < 0 && -x[i] / d < alpha) {
                alpha = -x[i] / d;
                block = (int)a;
            }
            if (zi > 1 && d > 0 && (1 - x[i]) / d < alpha) {
                alpha = (1 - x[i]) / d;
                block = (int)a;
            }
        }
        for (size_t a = 0; a < nf; a++) {
            size_t i = (size_t)q->freeidx[a];
            x[i] += alpha * (q->rhs[a] - x[i]);
        }
        if (block >= 0) { /* a step to the box's face: that variable is bound now */
            size_t i = (size_t)q->freeidx[block];
            state[i] = q->rhs[block] < 0 ? -1 : 1;
            x[i] = state[i] < 0 ? 0.0 : 1.0;
            continue;
        }
        /* Optimal on the free set: free the bound variable whose gradient
         * points most into the box, or stop. */
        int worst = -1;
        double most = tol;
        for (size_t j = 0; j < J; j++) {
            if (!state[j]) continue;
            double g = -b[j];
            for (size_t k = 0; k < J; k++) g += A[j * J + k] * x[k];
            double pull = state[j] < 0 ? -g : g;
            if (pull > most) {
                most = pull;
                worst = (int)j;
            }
        }
        if (worst < 0) return steps + 1;
        state[worst] = 0;
    }
    return -steps;
}

int fg_bsolve(const fg_bsolve_problem *p, float *weights, fg_bsolve_stats *stats, char *err, size_t err_size) {
    memset(stats, 0, sizeof *stats);
    size_t J = p->shape_count, K = p->in_count, D = p->dim, F = p->frames;
    if (!J || !D) return fail(err, err_size, "the basis is empty (%zu shapes of %zu numbers)", J, D);
    if (J > 4096 || K > 65536) return fail(err, err_size, "too many shapes (%zu basis, %zu motion)", J, K);
    if (!(p->smooth >= 0) || !isfinite(p->smooth)) return fail(err, err_size, "smooth %g is not >= 0", p->smooth);
    for (size_t i = 0; i < F * K; i++)
        if (!isfinite(p->in_weights[i]))
            return fail(err, err_size, "the motion has a non-finite weight (frame %zu)", i / K);
    int rc = -1;
    double *G = calloc(J * J, sizeof *G), *C = calloc(J * (K ? K : 1), sizeof *C);
    double *H = calloc((K ? K : 1) * (K ? K : 1), sizeof *H), *A = calloc(J * J, sizeof *A);
    double *R = calloc((F ? F : 1) * J, sizeof *R), *x = calloc(J, sizeof *x), *win = calloc(K ? K : 1, sizeof *win);
    double *bvec = calloc(J, sizeof *bvec);
    signed char *state = calloc(J, 1);
    qp q = {J, A, malloc(J * J * sizeof(double)), malloc(J * sizeof(double)), malloc(J * sizeof(int))};
    if (!G || !C || !H || !A || !R || !x || !win || !bvec || !state || !q.sub || !q.rhs || !q.freeidx) {
        fail(err, err_size, "out of memory");
        goto done;
    }
    if (gram_products(p, G, C, H, err, err_size)) goto done;

    double trace = 0;
    for (size_t j = 0; j < J; j++) trace += G[j * J + j];
    double scale = trace > 0 ? trace / (double)J : 1.0;
    /* A tiny ridge keeps A definite when a shape does not move the fitted
     * elements at all (e.g. a pupil shape seen through face markers). */
    double lambda = p->smooth * scale, ridge = 1e-12 * scale;
    for (size_t i = 0; i < J * J; i++) A[i] = G[i];
    for (size_t j = 0; j < J; j++) A[j * J + j] += lambda + ridge;
    /* R = W_in C^T: B y_f for every frame. */
    if (F && K) {
        double *wd = malloc(F * K * sizeof *wd);
        if (!wd) {
            fail(err, err_size, "out of memory");
            goto done;
        }
        for (size_t i = 0; i < F * K; i++) wd[i] = p->in_weights[i];
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)F, (int)J, (int)K, 1.0, wd, (int)K, C, (int)K, 0.0, R,
                    (int)J);
        free(wd);
    }
    size_t used = D;
    if (p->use) {
        used = 0;
        for (size_t i = 0; i < D; i++) used += p->use[i] != 0;
        if (!used) used = 1;
    }
    double sum_y = 0, sum_r = 0;
    for (size_t f = 0; f < F; f++) {
        const double *c = R + f * J;
        double bmax = 0;
        for (size_t j = 0; j < J; j++) {
            bvec[j] = c[j] + lambda * x[j];
            if (fabs(bvec[j]) > bmax) bmax = fabs(bvec[j]);
        }
        long steps = box_qp(&q, bvec, x, state, 1e-12 * (bmax + scale));
        stats->iterations += (size_t)labs(steps);
        if (steps < 0) stats->unconverged++;
        /* |y|² = w_inᵀ H w_in, |r|² = |y|² − 2 wᵀc + wᵀ G w. */
        double yy = 0, wc = 0, wgw = 0;
        for (size_t k = 0; k < K; k++) win[k] = p->in_weights[f * K + k];
        for (size_t a = 0; a < K; a++)
            for (size_t b = 0; b < K; b++) yy += win[a] * H[a * K + b] * win[b];
        for (size_t j = 0; j < J; j++) {
            wc += x[j] * c[j];
            for (size_t k = 0; k < J; k++) wgw += x[j] * G[j * J + k] * x[k];
        }
        double rr = fmax(0.0, yy - 2 * wc + wgw);
        sum_y += yy;
        sum_r += rr;
        double frame_res = sqrt(rr / (double)used);
        if (frame_res > stats->max_residual) {
            stats->max_residual = frame_res;
            stats->max_residual_frame = f;
        }
        for (size_t j = 0; j < J; j++) weights[f * J + j] = (float)fmin(1.0, fmax(0.0, x[j]));
    }
    if (F) {
        stats->rms_motion = sqrt(sum_y / ((double)F * (double)used));
        stats->rms_residual = sqrt(sum_r / ((double)F * (double)used));
    }
    rc = 0;
done:
    free(G);
    free(C);
    free(H);
    free(A);
    free(R);
    free(x);
    free(win);
    free(bvec);
    free(state);
    free(q.sub);
    free(q.rhs);
    free(q.freeidx);
    return rc;
}
