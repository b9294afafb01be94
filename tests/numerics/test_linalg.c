/* lib/numerics' own tests: the PCA against an independent reference (power
 * iteration on the covariance summed here in double), over more rows than
 * one BLAS block; the similarity fit; interval cover queries. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"
#include "fg_intervals.h"
#include "fg_linalg.h"

enum { COLS = 4 };

/* Rows x_r = a_r·u + b_r·v + c (u, v orthonormal, var(a) ≫ var(b)), not
 * a whole number of blocks. */
static float *make_data(size_t rows, const double u[COLS], const double v[COLS]) {
    float *x = malloc(rows * COLS * sizeof *x);
    for (size_t r = 0; x && r < rows; r++) {
        double a = 3.0 * sin(0.37 * (double)r) + 0.5, b = 0.4 * cos(1.91 * (double)r + 0.2);
        for (int c = 0; c < COLS; c++) x[r * COLS + c] = (float)(a * u[c] + b * v[c] + 0.25 * c);
    }
    return x;
}

/* The covariance's top eigenvector by power iteration, signed as fg_pca
 * signs it, and its eigenvalue; the trace. */
static void reference(const float *x, size_t rows, double top[COLS], double *lambda, double *trace) {
    double mean[COLS] = {0}, cov[COLS][COLS] = {{0}};
    for (size_t r = 0; r < rows; r++)
        for (int c = 0; c < COLS; c++) mean[c] += x[r * COLS + c] / (double)rows;
    for (size_t r = 0; r < rows; r++)
        for (int i = 0; i < COLS; i++)
            for (int j = 0; j < COLS; j++)
                cov[i][j] += (x[r * COLS + i] - mean[i]) * (x[r * COLS + j] - mean[j]) / (double)rows;
    double q[COLS] = {1, 1, 1, 1}, n = 0;
    for (int it = 0; it < 500; it++) {
        double y[COLS] = {0};
        for (int i = 0; i < COLS; i++)
            for (int j = 0; j < COLS; j++) y[i] += cov[i][j] * q[j];
        n = sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]);
        for (int i = 0; i < COLS; i++) q[i] = y[i] / n;
    }
    int big = 0;
    for (int i = 1; i < COLS; i++)
        if (fabs(q[i]) > fabs(q[big])) big = i;
    for (int i = 0; i < COLS; i++) top[i] = q[big] < 0 ? -q[i] : q[i];
    *lambda = n;
    *trace = cov[0][0] + cov[1][1] + cov[2][2] + cov[3][3];
}

static void test_pca(void) {
    const double u[COLS] = {0.5, 0.5, 0.5, 0.5}, v[COLS] = {0.5, -0.5, 0.5, -0.5};
    const size_t sizes[] = {7, FG_PCA_BLOCK_ROWS, 2 * FG_PCA_BLOCK_ROWS + 123};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        size_t rows = sizes[s];
        float *x = make_data(rows, u, v);
        REQUIRE(x != NULL, "out of memory");
        double mean[COLS], basis[2 * COLS], var[2], total = 0, top[COLS], lambda, trace;
        CHECK(fg_pca(x, rows, COLS, 2, mean, basis, var, &total) == FG_OK, "%zu rows: PCA failed", rows);
        reference(x, rows, top, &lambda, &trace);
        for (int c = 0; c < COLS; c++) {
            double m = 0;
            for (size_t r = 0; r < rows; r++) m += x[r * COLS + c];
            CHECK(fabs(mean[c] - m / (double)rows) < 1e-9, "%zu rows: mean[%d] %g vs %g", rows, c, mean[c],
                  m / (double)rows);
            CHECK(fabs(basis[c] - top[c]) < 1e-6, "%zu rows: basis[0][%d] %g vs %g", rows, c, basis[c], top[c]);
        }
        CHECK(fabs(var[0] - lambda) < 1e-9 * (1 + lambda), "%zu rows: variance %.12g vs %.12g", rows, var[0], lambda);
        CHECK(var[1] <= var[0] && var[1] > 0, "%zu rows: second variance %g", rows, var[1]);
        /* Rank two: the two components hold all of the variance. */
        CHECK(fabs(total - trace) < 1e-9 * (1 + trace), "%zu rows: total %.12g vs trace %.12g", rows, total, trace);
        CHECK(fabs(var[0] + var[1] - total) < 1e-6 * total, "%zu rows: %g + %g vs %g", rows, var[0], var[1], total);
        double dot = 0, norm = 0;
        for (int c = 0; c < COLS; c++) {
            dot += basis[c] * basis[COLS + c];
            norm += basis[COLS + c] * basis[COLS + c];
        }
        CHECK(fabs(dot) < 1e-9 && fabs(norm - 1) < 1e-9, "%zu rows: basis not orthonormal (%g, %g)", rows, dot, norm);
        free(x);
    }
    float one[COLS] = {1, 2, 3, 4};
    double mean[COLS], basis[COLS * COLS], var[COLS];
    CHECK(fg_pca(one, 1, COLS, COLS + 1, mean, basis, var, NULL) == FG_EINVAL, "k > cols accepted");
    CHECK(fg_pca(one, 0, COLS, 1, mean, basis, var, NULL) == FG_EINVAL, "no rows accepted");
    CHECK(fg_pca(NULL, 1, COLS, 1, mean, basis, var, NULL) == FG_EINVAL, "no data accepted");
}

static void test_similarity(void) {
    /* 90° about z, scale 2, translation (1, -2, 3). */
    const double R0[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, t0[3] = {1, -2, 3}, s0 = 2;
    double src[5 * 3] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1}, dst[5 * 3];
    for (int i = 0; i < 5; i++)
        for (int r = 0; r < 3; r++)
            dst[3 * i + r] =
                s0 * (R0[3 * r] * src[3 * i] + R0[3 * r + 1] * src[3 * i + 1] + R0[3 * r + 2] * src[3 * i + 2]) + t0[r];
    double s, R[9], t[3];
    CHECK(fg_similarity_fit(src, dst, 5, 1, &s, R, t) == 0, "similarity fit failed");
    CHECK(fabs(s - s0) < 1e-9, "scale %g", s);
    for (int i = 0; i < 9; i++) CHECK(fabs(R[i] - R0[i]) < 1e-9, "R[%d] %g vs %g", i, R[i], R0[i]);
    for (int i = 0; i < 3; i++) CHECK(fabs(t[i] - t0[i]) < 1e-9, "t[%d] %g vs %g", i, t[i], t0[i]);
    double line[3 * 3] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    CHECK(fg_similarity_fit(line, line, 3, 1, &s, R, t) != 0, "collinear points accepted");
}

static void test_intervals(void) {
    /* [0, 1), [0.5, 2), [3, 4); NaN bounds match nothing. */
    const double lo[] = {0, 0.5, 3, NAN}, hi[] = {1, 2, 4, 10};
    const double x[] = {-1, 0, 0.75, 1, 2, 2.5, 3, 4, 5, NAN};
    const size_t open_first[] = {
        FG_NO_INTERVAL, 0, 0, 1, FG_NO_INTERVAL, FG_NO_INTERVAL, 2, FG_NO_INTERVAL, FG_NO_INTERVAL, FG_NO_INTERVAL};
    const size_t closed_first[] = {FG_NO_INTERVAL, 0, 0, 0, 1, FG_NO_INTERVAL, 2, 2, FG_NO_INTERVAL, FG_NO_INTERVAL};
    size_t first[10];
    for (int closed = 0; closed < 2; closed++) {
        CHECK(fg_first_covering(lo, hi, 4, closed, x, 10, first) == 0, "fg_first_covering failed");
        const size_t *want = closed ? closed_first : open_first;
        for (int j = 0; j < 10; j++)
            CHECK(first[j] == want[j], "%s: x = %g: interval %zu, expected %zu", closed ? "closed" : "half-open", x[j],
                  first[j], want[j]);
    }
}

int main(int argc, char **argv) {
    const char *which = argc > 1 ? argv[1] : "";
    if (!strcmp(which, "pca")) test_pca();
    else if (!strcmp(which, "similarity")) test_similarity();
    else if (!strcmp(which, "intervals")) test_intervals();
    else {
        fprintf(stderr, "usage: test_linalg pca|similarity|intervals\n");
        return 2;
    }
    TEST_DONE();
}
