/* fg_linalg — the few numerical routines the plugins share (LAPACK-backed). */
#ifndef FG_LINALG_H
#define FG_LINALG_H
#include <stddef.h>

/* PCA of `rows` samples of dimension `cols` (row-major data).
 * Writes mean[cols], basis[k × cols] (orthonormal rows, largest variance
 * first, sign fixed so each row's largest-magnitude entry is positive),
 * variance[k] (eigenvalues, per-sample variance) and, if non-NULL,
 * *total_variance (sum of all eigenvalues).  k <= cols.
 * Returns 0, or -1 on bad sizes / LAPACK failure. */
int fg_pca(const double *data, size_t rows, size_t cols, size_t k, double *mean, double *basis, double *variance,
           double *total_variance);

/* Least-squares similarity (Umeyama 1991): dst_i ≈ s·R·src_i + t for n
 * 3-D points (n×3 row-major).  R is a proper rotation (det +1), row-major.
 * If allow_scale is 0, s is fixed to 1.  Returns 0, or -1 when the points
 * are degenerate (n < 3 or all collinear). */
int fg_similarity_fit(const double *src, const double *dst, size_t n, int allow_scale, double *s, double R[9],
                      double t[3]);

/* Apply x' = s·R·x + t to n points in place (n×3 floats). */
void fg_similarity_apply(float *pts, size_t n, double s, const double R[9], const double t[3]);

#endif
