/* fg_visemes_model — the synthetic viseme database and its PCA (LAPACK):
 * building the viseme model.  Apart from the rest of fg_visemes so that
 * code which only places knots and evaluates the spline with a prebuilt
 * model (the viseme spline node) does not pull in OpenBLAS/LAPACK. */
#include "fg_visemes.h"

#include "fg_capture_layout.h"
#include "fg_linalg.h"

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

int fg_viseme_model_build(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count,
                          fg_viseme_model *m, char *err, size_t errlen) {
    memset(m, 0, sizeof *m);
    size_t dim = 3 * count, rows = (size_t)FG_VIS_COUNT * FG_VISEME_DB_SAMPLES;
    float *data = malloc(rows * dim * sizeof *data); /* the displacements are floats */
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
            float *row = &data[((size_t)v * FG_VISEME_DB_SAMPLES + (size_t)k) * dim];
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
    if (fg_pca(data, rows, na, FG_VISEME_PARAMS, cmean, cbasis, m->variance, &m->total_variance) != FG_OK) {
        snprintf(err, errlen, "viseme model: PCA of the %zu×%zu database failed%s%s", rows, na,
                 fg_linalg_error() ? ": " : "", fg_linalg_error() ? fg_linalg_error() : "");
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
