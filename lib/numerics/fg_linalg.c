#include "fg_linalg.h"
#include "fg_lapack.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int fg_pca(const float *data, size_t rows, size_t cols, size_t k, double *mean, double *basis, double *variance,
           double *total_variance) {
    if (!data || rows < 1 || cols < 1 || k < 1 || k > cols) return FG_EINVAL;
    const fg_lapack *la = fg_lapack_get();
    if (!la) return FG_EINTERNAL;
    const size_t block = rows < FG_PCA_BLOCK_ROWS ? rows : FG_PCA_BLOCK_ROWS;
    double *cov = calloc(cols * cols, sizeof *cov), *centred = malloc(block * cols * sizeof *centred);
    double *w = malloc(cols * sizeof *w), *z = malloc(cols * k * sizeof *z); /* w: dsyevr wants n */
    lapack_int *support = malloc(2 * k * sizeof *support), found = 0;
    int rc = FG_ENOMEM;
    if (!cov || !centred || !w || !z || !support) goto done;
    for (size_t c = 0; c < cols; c++) mean[c] = 0;
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < cols; c++) mean[c] += data[r * cols + c];
    for (size_t c = 0; c < cols; c++) mean[c] /= (double)rows;
    /* Upper triangle of Xᵀ·X / rows, X centred, one block of rows at a time. */
    for (size_t r0 = 0; r0 < rows; r0 += block) {
        size_t n = rows - r0 < block ? rows - r0 : block;
        for (size_t r = 0; r < n; r++)
            for (size_t c = 0; c < cols; c++) centred[r * cols + c] = data[(r0 + r) * cols + c] - mean[c];
        la->dsyrk(CblasRowMajor, CblasUpper, CblasTrans, (blasint)cols, (blasint)n, 1.0 / (double)rows, centred,
                  (blasint)cols, 1.0, cov, (blasint)cols);
    }
    double trace = 0;
    for (size_t c = 0; c < cols; c++) trace += cov[c * cols + c];
    lapack_int n = (lapack_int)cols, top = (lapack_int)k;
    rc = FG_EINTERNAL;
    if (la->dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', n, cov, n, 0, 0, n - top + 1, n, 0, &found, w, z, top, support) !=
            0 ||
        found != top)
        goto done;
    for (size_t q = 0; q < k; q++) {
        size_t col = k - 1 - q; /* eigenvalues ascend: the largest is the last */
        double big = 0;
        for (size_t i = 0; i < cols; i++)
            if (fabs(z[i * k + col]) > fabs(big)) big = z[i * k + col];
        double sign = big < 0 ? -1.0 : 1.0;
        for (size_t i = 0; i < cols; i++) basis[q * cols + i] = sign * z[i * k + col];
        variance[q] = w[col] > 0 ? w[col] : 0;
    }
    if (total_variance) *total_variance = trace;
    rc = FG_OK;
done:
    free(cov);
    free(centred);
    free(w);
    free(z);
    free(support);
    return rc;
}

int fg_similarity_fit(const double *src, const double *dst, size_t n, int allow_scale, double *s, double R[9],
                      double t[3]) {
    const fg_lapack *la = fg_lapack_get();
    if (n < 3 || !la) return -1;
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
    if (la->dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', 3, 3, work, 3, sv, u, 3, vt, 3, superb) != 0) return -1;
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

int fg_linalg_set_threads(int threads) {
    const fg_lapack *la = fg_lapack_get();
    if (!la) return -1;
    int before = la->get_num_threads();
    la->set_num_threads(threads);
    return before;
}

const char *fg_linalg_error(void) { return fg_lapack_error(); }
