/* fg_visemes_model — the synthetic viseme database and its PCA (LAPACK):
 * building the viseme model.  Apart from the rest of fg_visemes so that
 * code which only places knots and evaluates the spline with a prebuilt
 * model (the viseme spline node) does not pull in OpenBLAS/LAPACK. */
#include "fg_visemes.h"

#include "fg_capture_layout.h"
#include <cblas.h>
#include <lapacke.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* splitmix64 in [0, 1) — the database must not depend on any host seed. */
static double db_uniform(uint64_t *st) {
    uint64_t z = (*st += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static void artic_mix(const fg_articulation *a, const fg_articulation *b, double wb, double gain,
                      const double jitter[7], fg_articulation *out) {
    const float *pa = &a->jaw_deg, *pb = &b->jaw_deg;
    float *po = &out->jaw_deg;
    for (int i = 0; i < 7; i++) po[i] = (float)(gain * jitter[i] * ((1 - wb) * pa[i] + wb * pb[i]));
}

/* PCA of data (rows × cols, centred in place): the mean, the top
 * FG_VISEME_PARAMS principal directions (rows of basis, each signed so its
 * largest entry is positive), their variances and the total variance (the
 * covariance's trace).  Only the top eigenpairs are computed (dsyevr): the
 * spline node builds this model every run, next to a TTS engine that takes
 * tens of milliseconds, so the full eigen-decomposition would show. */
static int pca_top(double *data, size_t rows, size_t cols, double *mean, double *basis, double *variance,
                   double *total) {
    enum { K = FG_VISEME_PARAMS };
    double *cov = malloc(cols * cols * sizeof *cov), *w = malloc(cols * sizeof *w);
    double *z = malloc(cols * K * sizeof *z);
    lapack_int *support = malloc(2 * (size_t)K * sizeof *support), found = 0;
    int rc = -1;
    if (!cov || !w || !z || !support || cols < K || rows < 1) goto done;
    for (size_t c = 0; c < cols; c++) mean[c] = 0;
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < cols; c++) mean[c] += data[r * cols + c];
    for (size_t c = 0; c < cols; c++) mean[c] /= (double)rows;
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < cols; c++) data[r * cols + c] -= mean[c];
    /* Upper triangle of Xᵀ·X / rows. */
    cblas_dsyrk(CblasRowMajor, CblasUpper, CblasTrans, (blasint)cols, (blasint)rows, 1.0 / (double)rows, data,
                (blasint)cols, 0.0, cov, (blasint)cols);
    double trace = 0;
    for (size_t c = 0; c < cols; c++) trace += cov[c * cols + c];
    lapack_int n = (lapack_int)cols;
    if (LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', n, cov, n, 0, 0, n - K + 1, n, 0, &found, w, z, K, support) !=
            0 ||
        found != K)
        goto done;
    for (int q = 0; q < K; q++) { /* eigenvalues ascend: the largest is the last */
        int col = K - 1 - q;
        double big = 0;
        for (size_t i = 0; i < cols; i++)
            if (fabs(z[i * K + (size_t)col]) > fabs(big)) big = z[i * K + (size_t)col];
        double sign = big < 0 ? -1.0 : 1.0;
        for (size_t i = 0; i < cols; i++) basis[(size_t)q * cols + i] = sign * z[i * K + (size_t)col];
        variance[q] = w[col] > 0 ? w[col] : 0;
    }
    *total = trace;
    rc = 0;
done:
    free(cov);
    free(w);
    free(z);
    free(support);
    return rc;
}

int fg_viseme_model_build(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count,
                          fg_viseme_model *m, char *err, size_t errlen) {
    memset(m, 0, sizeof *m);
    size_t dim = 3 * count, rows = (size_t)FG_VIS_COUNT * FG_VISEME_DB_SAMPLES;
    double *data = malloc(rows * dim * sizeof *data);
    double *mean = malloc(dim * sizeof *mean), *basis = malloc(FG_VISEME_PARAMS * dim * sizeof *basis);
    float *disp = malloc(dim * sizeof *disp);
    size_t *active = NULL;
    double *cmean = NULL, *cbasis = NULL;
    int rc = -1;
    if (!data || !mean || !basis || !disp || count == 0) {
        snprintf(err, errlen, "viseme model: %s", count ? "out of memory" : "empty marker layout");
        goto done;
    }
    uint64_t st = 0x5EED5EED2011ull;
    for (int v = 0; v < FG_VIS_COUNT; v++) {
        for (int k = 0; k < FG_VISEME_DB_SAMPLES; k++) {
            fg_articulation a;
            double jit[7] = {1, 1, 1, 1, 1, 1, 1}, gain = 1, wb = 0;
            int other = v;
            if (k > 0) {
                /* Intensity 0.6–1.2, each articulator ±15 %, and every
                 * other sample blended up to 35 % toward a neighbour
                 * viseme (co-articulation). */
                gain = 0.6 + 0.6 * db_uniform(&st);
                for (int i = 0; i < 7; i++) jit[i] = 0.85 + 0.3 * db_uniform(&st);
                if (k % 2 == 0) {
                    other = 1 + (int)(db_uniform(&st) * (FG_VIS_COUNT - 1));
                    wb = 0.35 * db_uniform(&st);
                }
            }
            artic_mix(fg_viseme_articulation(v), fg_viseme_articulation(other), wb, gain, jit, &a);
            if (fg_viseme_displace(&a, pos, groups, lost, count, disp) != 0) {
                snprintf(err, errlen, "viseme model: the marker layout has no lip markers");
                goto done;
            }
            double *row = &data[((size_t)v * FG_VISEME_DB_SAMPLES + (size_t)k) * dim];
            for (size_t j = 0; j < dim; j++) row[j] = disp[j];
        }
    }
    /* Visemes move only the markers around the mouth: the other columns
     * are zero in every row, add nothing to the covariance and get zero in
     * the mean and the basis.  PCA on the moving columns alone gives the
     * same model at a fraction of the eigen-decomposition's cost. */
    active = malloc(dim * sizeof *active);
    cmean = malloc(dim * sizeof *cmean);
    cbasis = malloc(FG_VISEME_PARAMS * dim * sizeof *cbasis);
    if (!active || !cmean || !cbasis) {
        snprintf(err, errlen, "viseme model: out of memory");
        goto done;
    }
    size_t na = 0;
    for (size_t j = 0; j < dim; j++) {
        int moves = 0;
        for (size_t r = 0; r < rows && !moves; r++) moves = data[r * dim + j] != 0;
        if (moves) active[na++] = j;
    }
    if (na < FG_VISEME_PARAMS) {
        snprintf(err, errlen, "viseme model: the visemes move only %zu coordinates", na);
        goto done;
    }
    for (size_t r = 0; r < rows; r++) /* in place: row r's compact copy never passes its source */
        for (size_t q = 0; q < na; q++) data[r * na + q] = data[r * dim + active[q]];
    if (pca_top(data, rows, na, cmean, cbasis, m->variance, &m->total_variance) != 0) {
        snprintf(err, errlen, "viseme model: PCA of the %zu×%zu database failed", rows, na);
        goto done;
    }
    memset(mean, 0, dim * sizeof *mean);
    memset(basis, 0, FG_VISEME_PARAMS * dim * sizeof *basis);
    for (size_t q = 0; q < na; q++) {
        mean[active[q]] = cmean[q];
        for (size_t i = 0; i < FG_VISEME_PARAMS; i++) basis[i * dim + active[q]] = cbasis[i * na + q];
    }
    m->mean = malloc(dim * sizeof *m->mean);
    m->basis = malloc(FG_VISEME_PARAMS * dim * sizeof *m->basis);
    if (!m->mean || !m->basis) {
        snprintf(err, errlen, "viseme model: out of memory");
        goto done;
    }
    for (size_t j = 0; j < dim; j++) m->mean[j] = (float)mean[j];
    for (size_t j = 0; j < FG_VISEME_PARAMS * dim; j++) m->basis[j] = (float)basis[j];
    m->marker_count = count;
    m->dim = dim;
    m->samples = rows;
    double cov = 0;
    for (int i = 0; i < FG_VISEME_PARAMS; i++) cov += m->variance[i];
    m->covered = m->total_variance > 0 ? cov / m->total_variance : 0;
    for (int v = 0; v < FG_VIS_COUNT; v++) {
        if (fg_viseme_displace(fg_viseme_articulation(v), pos, groups, lost, count, disp) != 0) goto done;
        fg_viseme_project(m, disp, m->alpha[v]);
    }
    rc = 0;
done:
    if (rc != 0) fg_viseme_model_free(m);
    free(data);
    free(mean);
    free(basis);
    free(disp);
    free(active);
    free(cmean);
    free(cbasis);
    return rc;
}

int fg_viseme_model_default(fg_viseme_model *m, char *err, size_t errlen) {
    const fg_capture_marker *cm = fg_capture_layout();
    float pos[FG_CAPTURE_MARKER_COUNT * 3];
    uint8_t groups[FG_CAPTURE_MARKER_COUNT], lost[FG_CAPTURE_MARKER_COUNT];
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++) {
        memcpy(&pos[3 * i], cm[i].pos, sizeof cm[i].pos);
        groups[i] = (uint8_t)cm[i].group;
        lost[i] = (uint8_t)cm[i].lost;
    }
    return fg_viseme_model_build(pos, groups, lost, FG_CAPTURE_MARKER_COUNT, m, err, errlen);
}
