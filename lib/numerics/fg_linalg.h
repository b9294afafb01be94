/* fg_linalg — the few numerical routines the libraries and plugins share
 * (LAPACK- and BLAS-backed; OpenBLAS and LAPACKE are loaded on the first
 * call that needs them, see fg_lapack.h). */
#ifndef FG_LINALG_H
#define FG_LINALG_H
#include <facegraph/plugin.h> /* FG_OK, FG_E* */
#include <stddef.h>

/* Rows of centred data handed to BLAS at a time while the covariance is
 * accumulated: the data is read once and never copied whole. */
#define FG_PCA_BLOCK_ROWS 2048

/* PCA of `rows` samples of dimension `cols` (row-major floats): mean[cols],
 * the top k principal directions basis[k × cols] (orthonormal rows,
 * largest variance first, each signed so its largest-magnitude entry is
 * positive), their variances variance[k] (eigenvalues of the per-sample
 * covariance) and, if non-NULL, *total_variance (the covariance's trace).
 * Only the top k eigenpairs are computed (LAPACK dsyevr), as the viseme
 * model is built on every run of the spline node.  1 <= k <= cols.
 * Returns FG_OK, FG_EINVAL (bad sizes), FG_ENOMEM or FG_EINTERNAL (LAPACK
 * failed, or could not be loaded: fg_linalg_error() says why). */
int fg_pca(const float *data, size_t rows, size_t cols, size_t k, double *mean, double *basis, double *variance,
           double *total_variance);

/* Least-squares similarity (Umeyama 1991): dst_i ≈ s·R·src_i + t for n
 * 3-D points (n×3 row-major).  R is a proper rotation (det +1), row-major.
 * If allow_scale is 0, s is fixed to 1.  Returns 0, or -1 when the points
 * are degenerate (n < 3 or all collinear) or LAPACK could not be loaded
 * (fg_linalg_error()). */
int fg_similarity_fit(const double *src, const double *dst, size_t n, int allow_scale, double *s, double R[9],
                      double t[3]);

/* Apply x' = s·R·x + t to n points in place (n×3 floats). */
void fg_similarity_apply(float *pts, size_t n, double s, const double R[9], const double t[3]);

/* Sets how many threads BLAS runs; returns the count before, or -1 when
 * BLAS could not be loaded. */
int fg_linalg_set_threads(int threads);

/* Why OpenBLAS or LAPACKE could not be loaded, or NULL when they were. */
const char *fg_linalg_error(void);

#endif
