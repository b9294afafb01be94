/* The blendshape solve (fg_bsolve) and the ARKit name matching (fg_arkit):
 * a motion made from the basis itself comes back to 1e-5; weights stay in
 * [0, 1] when the motion asks for more; a 10 s clip takes milliseconds. */
#define _POSIX_C_SOURCE 200809L
#include "fg_arkit.h"
#include "fg_bsolve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fg_check.h"

static unsigned long long rng = 88172645463325252ull;
static double uniform(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/* A basis of J localised shapes over D numbers, like a rig's targets:
 * each moves a random patch of elements. */
static float *make_basis(size_t J, size_t D) {
    float *b = calloc(J * D, sizeof *b);
    for (size_t j = 0; j < J; j++) {
        size_t start = (size_t)(uniform() * (double)(D / 2)) / 3 * 3, len = D / 3;
        for (size_t i = start; i < start + len && i < D; i++) b[j * D + i] = (float)(uniform() * 2 - 1);
    }
    return b;
}

/* Smooth weight curves in [0, 1] that rest at 0 and reach 1 in places. */
static float *make_curves(size_t F, size_t J) {
    float *w = malloc(F * J * sizeof *w);
    for (size_t j = 0; j < J; j++) {
        double freq = 0.5 + 3 * uniform(), phase = 6.28 * uniform();
        for (size_t f = 0; f < F; f++) {
            double v = 1.3 * sin(freq * (double)f / 100.0 + phase);
            w[f * J + j] = (float)fmin(1.0, fmax(0.0, v));
        }
    }
    return w;
}

/* The frame f of the motion (K shapes, weights win) minus the fit. */
static double worst_position_error(const float *basis, const float *w, const float *shapes, const float *win, size_t J,
                                   size_t K, size_t D, size_t F) {
    double worst = 0;
    for (size_t f = 0; f < F; f += 7)
        for (size_t i = 0; i < D; i++) {
            double y = 0, fit = 0;
            for (size_t k = 0; k < K; k++) y += (double)win[f * K + k] * shapes[k * D + i];
            for (size_t j = 0; j < J; j++) fit += (double)w[f * J + j] * basis[j * D + i];
            worst = fmax(worst, fabs(y - fit));
        }
    return worst;
}

static void test_reproduces_basis_motion(void) {
    size_t J = 52, D = 3 * 600, F = 300;
    float *B = make_basis(J, D), *truth = make_curves(F, J), *w = malloc(F * J * sizeof *w);
    fg_bsolve_problem p = {
        .shape_count = J, .dim = D, .shapes = B, .in_count = J, .in_shapes = B, .frames = F, .in_weights = truth};
    fg_bsolve_stats st;
    char err[256];
    CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == 0, "solve: %s", err);
    double werr = 0;
    for (size_t i = 0; i < F * J; i++) werr = fmax(werr, fabs(w[i] - truth[i]));
    double perr = worst_position_error(B, w, B, truth, J, J, D, F);
    printf("basis motion: worst weight error %.3g, worst position error %.3g, residual rms %.3g of %.3g, "
           "%zu steps\n",
           werr, perr, st.rms_residual, st.rms_motion, st.iterations);
    CHECK(werr < 1e-5, "weights come back to %.3g, not 1e-5", werr);
    CHECK(perr < 1e-5, "positions come back to %.3g, not 1e-5", perr);
    CHECK(st.rms_residual < 1e-5 * st.rms_motion, "residual %.3g of %.3g", st.rms_residual, st.rms_motion);
    CHECK(st.unconverged == 0, "%zu frames did not converge", st.unconverged);

    /* With smoothness the same motion still comes back closely (the curves
     * are smooth), and the fit never leaves [0, 1]. */
    p.smooth = 0.01;
    CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == 0, "solve: %s", err);
    printf("basis motion, smooth 0.01: residual rms %.3g of %.3g\n", st.rms_residual, st.rms_motion);
    CHECK(st.rms_residual < 0.02 * st.rms_motion, "smoothed residual %.3g of %.3g", st.rms_residual, st.rms_motion);
    free(B);
    free(truth);
    free(w);
}

/* Weights the motion drives past the box come out at its faces, and the
 * result is optimal: no bound weight's gradient points into the box. */
static void test_bounds(void) {
    size_t J = 20, D = 3 * 200, F = 50;
    float *B = make_basis(J, D), *win = malloc(F * J * sizeof *win), *w = malloc(F * J * sizeof *w);
    for (size_t i = 0; i < F * J; i++) win[i] = (float)(uniform() * 3 - 1); /* in [-1, 2] */
    fg_bsolve_problem p = {
        .shape_count = J, .dim = D, .shapes = B, .in_count = J, .in_shapes = B, .frames = F, .in_weights = win};
    fg_bsolve_stats st;
    char err[256];
    CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == 0, "solve: %s", err);
    size_t at_bound = 0, kkt_bad = 0;
    for (size_t f = 0; f < F; f++)
        for (size_t j = 0; j < J; j++) {
            double x = w[f * J + j];
            CHECK(x >= 0 && x <= 1, "frame %zu weight %zu is %g", f, j, x);
            /* gradient of |B^T w - y|^2 / 2 in w_j */
            double g = 0;
            for (size_t i = 0; i < D; i++) {
                double r = 0;
                for (size_t k = 0; k < J; k++) r += ((double)w[f * J + k] - win[f * J + k]) * B[k * D + i];
                g += r * B[j * D + i];
            }
            double scale = 0;
            for (size_t i = 0; i < D; i++) scale += (double)B[j * D + i] * B[j * D + i];
            double tol = 1e-4 * scale;
            if (x == 0 || x == 1) at_bound++;
            if ((x > 0 && x < 1 && fabs(g) > tol) || (x == 0 && g < -tol) || (x == 1 && g > tol)) kkt_bad++;
        }
    printf("bounds: %zu of %zu weights at 0 or 1, %zu violate optimality\n", at_bound, F * J, kkt_bad);
    CHECK(at_bound > F * J / 4, "only %zu weights at their bounds", at_bound);
    CHECK(kkt_bad == 0, "%zu weights are not optimal", kkt_bad);
    free(B);
    free(win);
    free(w);
}

/* A 10 s clip at 100 fps of a 30-shape vertex motion on a 52-shape basis
 * of 5,000 vertices. */
static void test_speed(double limit_ms) {
    size_t J = 52, K = 30, D = 3 * 5000, F = 1000;
    float *B = make_basis(J, D), *S = make_basis(K, D), *win = make_curves(F, K), *w = malloc(F * J * sizeof *w);
    fg_bsolve_problem p = {.shape_count = J,
                           .dim = D,
                           .shapes = B,
                           .in_count = K,
                           .in_shapes = S,
                           .frames = F,
                           .in_weights = win,
                           .smooth = 0.01};
    fg_bsolve_stats st;
    char err[256];
    double best = 1e30;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now_ms();
        CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == 0, "solve: %s", err);
        best = fmin(best, now_ms() - t0);
    }
    printf("speed: %zu frames, %zu -> %zu shapes, %zu numbers: %.1f ms (best of 3), %zu steps\n", F, K, J, D, best,
           st.iterations);
    if (limit_ms > 0) CHECK(best < limit_ms, "a 10 s clip took %.0f ms (limit %.0f)", best, limit_ms);
    free(B);
    free(S);
    free(win);
    free(w);
}

static void test_bad_input(void) {
    float B[6] = {1, 0, 0, 0, 1, 0}, win[2] = {NAN, 0}, w[4];
    fg_bsolve_problem p = {
        .shape_count = 2, .dim = 3, .shapes = B, .in_count = 2, .in_shapes = B, .frames = 1, .in_weights = win};
    fg_bsolve_stats st;
    char err[256] = "";
    CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == -1, "NaN weight accepted");
    CHECK(strstr(err, "non-finite weight (frame 0)") != NULL, "message: %s", err);
    p.shape_count = 0;
    CHECK(fg_bsolve(&p, w, &st, err, sizeof err) == -1 && strstr(err, "basis is empty"), "empty basis: %s", err);
}

static void test_arkit_names(void) {
    int half = -1;
    CHECK(fg_arkit_index("eyeBlink_L", &half) == 0 && half == 0, "eyeBlink_L");
    CHECK(fg_arkit_index("EyeBlinkRight", &half) == 7, "EyeBlinkRight");
    CHECK(fg_arkit_index("blendShape1.jawOpen", &half) == 17, "prefixed jawOpen");
    CHECK(fg_arkit_index("mouthLeft", &half) == 21 && half == 0, "mouthLeft is not a half");
    CHECK(fg_arkit_index("browInnerUp_R", &half) == 43 && half == 1, "browInnerUp_R is a half");
    CHECK(fg_arkit_index("cheekPuff_L", &half) == 46 && half == 1, "cheekPuff_L is a half");
    CHECK(fg_arkit_index("cheekRaiser_L", &half) == -1, "cheekRaiser_L is not ARKit");
    CHECK(fg_arkit_index("tongueOut", &half) == 51, "tongueOut");
    const char *names[] = {"browInnerUp_L", "browInnerUp_R", "jawOpen", "PupilDilate_L"};
    float rig[4] = {0.2f, 0.6f, 0.5f, 1.0f}, ark[FG_ARKIT_COUNT];
    unsigned char present[FG_ARKIT_COUNT];
    fg_arkit_from_rig(rig, 1, 4, names, ark, present);
    CHECK(fabsf(ark[43] - 0.4f) < 1e-6f && present[43], "browInnerUp is the mean of its halves: %g", ark[43]);
    CHECK(ark[17] == 0.5f && present[17] && !present[0], "jawOpen copied, eyeBlinkLeft absent");
}

/* argv[1]: the time limit of the 10 s clip in ms (0: report only, for
 * sanitizer builds). */
int main(int argc, char **argv) {
    double limit_ms = argc > 1 ? atof(argv[1]) : 200;
    test_reproduces_basis_motion();
    test_bounds();
    test_speed(limit_ms);
    test_bad_input();
    test_arkit_names();
    TEST_DONE();
}
