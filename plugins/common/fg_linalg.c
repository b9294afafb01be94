#include "fg_linalg.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int fg_pca(const double *data, size_t rows, size_t cols, size_t k, double *mean, double *basis, double *variance,
           double *total_variance) {
    if (!data || rows < 1 || cols < 1 || k < 1 || k > cols) return -1;
    double *cov = calloc(cols * cols, sizeof *cov);
    double *w = calloc(cols, sizeof *w);
    double *row = calloc(cols, sizeof *row);
    int rc = -1;
    if (!cov || !w || !row) goto done;
    for (size_t c = 0; c < cols; c++) mean[c] = 0;
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < cols; c++) mean[c] += data[r * cols + c];
    for (size_t c = 0; c < cols; c++) mean[c] /= (double)rows;
    /* Covariance (upper triangle), accumulated row by row. */
    for (size_t r = 0; r < rows; r++) {
        for (size_t c = 0; c < cols; c++) row[c] = data[r * cols + c] - mean[c];
        for (size_t i = 0; i < cols; i++) {
            double ri = row[i];
            if (ri == 0) continue;
            double *ci = cov + i * cols;
            for (size_t j = i; j < cols; j++) ci[j] += ri * row[j];
        }
    }
    for (size_t i = 0; i < cols; i++)
        for (size_t j = i; j < cols; j++) cov[i * cols + j] /= (double)rows;
    /* Symmetric eigen-decomposition; eigenvalues ascending, vectors in columns. */
    if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'U', (lapack_int)cols, cov, (lapack_int)cols, w) != 0) goto done;
    double total = 0;
    for (size_t c = 0; c < cols; c++) total += w[c] > 0 ? w[c] : 0;
    for (size_t q = 0; q < k; q++) {
        size_t col = cols - 1 - q;
        double big = 0;
        for (size_t i = 0; i < cols; i++) {
            double v = cov[i * cols + col];
            if (fabs(v) > fabs(big)) big = v;
        }
        double sign = big < 0 ? -1.0 : 1.0;
        for (size_t i = 0; i < cols; i++) basis[q * cols + i] = sign * cov[i * cols + col];
        variance[q] = w[col] > 0 ? w[col] : 0;
    }
    if (total_variance) *total_variance = total;
    rc = 0;
done:
    free(cov);
    free(w);
    free(row);
    return rc;
}

int fg_similarity_fit(const double *src, const double *dst, size_t n, int allow_scale, double *s, double R[9],
                      double t[3]) {
    if (n < 3) return -1;
    double ms[3] = {0}, md[3] = {0};
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            ms[c] += src[3 * i + c];
            md[c] += dst[3 * i + c];
        }
    for (int c = 0; c < 3; c++) {
        ms[c] /= (double)n;
        md[c] /= (double)n;
    }
    double cov[9] = {0}, var_s = 0;
    for (size_t i = 0; i < n; i++) {
        double a[3], b[3];
        for (int c = 0; c < 3; c++) {
            a[c] = src[3 * i + c] - ms[c];
            b[c] = dst[3 * i + c] - md[c];
        }
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) cov[r * 3 + c] += b[r] * a[c] / (double)n;
        var_s += (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / (double)n;
    }
    if (var_s <= 0) return -1;
    double u[9], vt[9], sv[3], superb[2];
    double work[9];
    memcpy(work, cov, sizeof work);
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', 3, 3, work, 3, sv, u, 3, vt, 3, superb) != 0) return -1;
    if (sv[1] <= 1e-12 * (sv[0] > 0 ? sv[0] : 1)) return -1; /* collinear */
    double det_u =
        u[0] * (u[4] * u[8] - u[5] * u[7]) - u[1] * (u[3] * u[8] - u[5] * u[6]) + u[2] * (u[3] * u[7] - u[4] * u[6]);
    double det_v = vt[0] * (vt[4] * vt[8] - vt[5] * vt[7]) - vt[1] * (vt[3] * vt[8] - vt[5] * vt[6]) +
                   vt[2] * (vt[3] * vt[7] - vt[4] * vt[6]);
    double d[3] = {1, 1, det_u * det_v < 0 ? -1 : 1};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double acc = 0;
            for (int q = 0; q < 3; q++) acc += u[r * 3 + q] * d[q] * vt[q * 3 + c];
            R[r * 3 + c] = acc;
        }
    double scale = allow_scale ? (sv[0] * d[0] + sv[1] * d[1] + sv[2] * d[2]) / var_s : 1.0;
    *s = scale;
    for (int r = 0; r < 3; r++)
        t[r] = md[r] - scale * (R[r * 3 + 0] * ms[0] + R[r * 3 + 1] * ms[1] + R[r * 3 + 2] * ms[2]);
    return 0;
}

void fg_similarity_apply(float *pts, size_t n, double s, const double R[9], const double t[3]) {
    for (size_t i = 0; i < n; i++) {
        double x = pts[3 * i], y = pts[3 * i + 1], z = pts[3 * i + 2];
        for (int r = 0; r < 3; r++)
            pts[3 * i + r] = (float)(s * (R[r * 3] * x + R[r * 3 + 1] * y + R[r * 3 + 2] * z) + t[r]);
    }
}
