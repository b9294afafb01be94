/* bench_blendshape — fg_bsolve, the solve of fg.blendshape.solve/1, on a
 * 10 s clip (1000 frames at 100 fps) of a 25-shape vertex motion (mostly
 * made of the basis, plus noise) onto a 57-shape basis of 28,151 vertices (the ICT FaceKit character's size),
 * and onto the 92 used markers, against one OpenBLAS sgemm that evaluates
 * the fitted clip (frames x shapes x 3*vertices): the least any consumer
 * of the weights does with them.  One thread.  Target: the vertex-space
 * solve of a 10 s clip in under 200 ms.
 *
 * usage: bench_blendshape [frames] [runs] [vertices]   (default 1000 9 28151) */
#define _GNU_SOURCE /* clock_gettime */
#include "bench_stats.h"
#include "fg_bsolve.h"

#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static unsigned long long rng = 0x2545F4914F6CDD1Dull;
static double uniform(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* J shapes over D numbers, each moving a random third of them. */
static float *shapes(size_t J, size_t D) {
    float *b = calloc(J * D, sizeof *b);
    for (size_t j = 0; j < J; j++) {
        size_t start = (size_t)(uniform() * (double)(D / 2)) / 3 * 3;
        for (size_t i = start; i < start + D / 3 && i < D; i++) b[j * D + i] = (float)(uniform() * 2 - 1);
    }
    return b;
}

static float *curves(size_t F, size_t K) {
    float *w = malloc(F * K * sizeof *w);
    for (size_t k = 0; k < K; k++) {
        double f0 = 0.5 + 3 * uniform(), ph = 6.28 * uniform();
        for (size_t f = 0; f < F; f++) w[f * K + k] = (float)(0.5 + 0.5 * sin(f0 * (double)f / 100.0 + ph));
    }
    return w;
}

/* A motion the basis can mostly explain: each of its K shapes a few basis
 * shapes mixed, plus 10 % of shape-sized noise. */
static float *motion_shapes(const float *B, size_t J, size_t K, size_t D) {
    float *S = shapes(K, D);
    for (size_t k = 0; k < K; k++) {
        for (size_t i = 0; i < D; i++) S[k * D + i] *= 0.1f;
        for (int m = 0; m < 3; m++) {
            size_t j = (size_t)(uniform() * (double)J) % J;
            float c = (float)(0.2 + 0.3 * uniform());
            for (size_t i = 0; i < D; i++) S[k * D + i] += c * B[j * D + i];
        }
    }
    return S;
}

static void run(const char *what, size_t F, size_t J, size_t K, size_t D, int runs) {
    float *B = shapes(J, D), *S = motion_shapes(B, J, K, D), *W = curves(F, K), *w = malloc(F * J * sizeof *w);
    float *out = malloc(F * D * sizeof *out);
    double *ts = malloc(runs * sizeof *ts), *tg = malloc(runs * sizeof *tg);
    fg_bsolve_problem p = {.shape_count = J,
                           .dim = D,
                           .shapes = B,
                           .in_count = K,
                           .in_shapes = S,
                           .frames = F,
                           .in_weights = W,
                           .smooth = 0.01};
    fg_bsolve_stats st;
    char err[256];
    for (int r = 0; r < runs; r++) {
        double t0 = now_ms();
        if (fg_bsolve(&p, w, &st, err, sizeof err)) {
            fprintf(stderr, "bench_blendshape: %s\n", err);
            exit(1);
        }
        ts[r] = now_ms() - t0;
        t0 = now_ms();
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)F, (int)D, (int)J, 1.0f, w, (int)J, B, (int)D, 0.0f,
                    out, (int)D);
        tg[r] = now_ms() - t0;
    }
    double ms = bench_median(ts, runs), mg = bench_median(tg, runs);
    printf("%-8s %4zu frames, %2zu -> %2zu shapes, %6zu numbers: solve %8.2f ms, sgemm %8.2f ms, ratio %.2f "
           "(%.1f active-set steps a frame, residual %.1f%%)\n",
           what, F, K, J, D, ms, mg, ms / mg, (double)st.iterations / (double)F,
           st.rms_motion > 0 ? 100 * st.rms_residual / st.rms_motion : 0.0);
    if (D > 1000)
        printf("         target: a 10 s clip (1000 frames) in < 200 ms: %s\n", F < 1000 ? "(not measured at this size)"
                                                                               : ms < 200 ? "met"
                                                                                          : "NOT met");
    free(B);
    free(S);
    free(W);
    free(w);
    free(out);
    free(ts);
    free(tg);
}

int main(int argc, char **argv) {
    size_t F = argc > 1 ? (size_t)atol(argv[1]) : 1000;
    int runs = argc > 2 ? atoi(argv[2]) : 9;
    size_t V = argc > 3 ? (size_t)atol(argv[3]) : 28151;
    if (!F || runs < 1 || !V) {
        fprintf(stderr, "usage: bench_blendshape [frames] [runs] [vertices]\n");
        return 2;
    }
    setenv("OPENBLAS_NUM_THREADS", "1", 0); /* read at load: a hint only when already loaded */
    printf("fg_bsolve, median of %d runs:\n", runs);
    run("vertices", F, 57, 25, 3 * V, runs);
    run("markers", F, 57, 25, 3 * 92, runs);
    return 0;
}
