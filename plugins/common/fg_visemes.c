/* fg_visemes — viseme model and viseme spline (see fg_visemes.h). */
#include "fg_visemes.h"

#include "fg_capture_layout.h"
#include <cblas.h>
#include <lapacke.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* jaw°, spread, round, protrude, raise, tuck, press.  Magnitudes follow
 * measured speech ranges: ~20 mm lip opening for /a/, ~6 mm protrusion for
 * /u/, corners ~5 mm out for /i/. */
static const fg_articulation artic[FG_VIS_COUNT] = {
    [FG_VIS_SIL] = {0, 0, 0, 0, 0, 0, 0},
    [FG_VIS_PP] = {0.5f, 0, 0, 0, 0, 0, 1.5f},
    [FG_VIS_FF] = {3.0f, 0.5f, 0, 0, 1.0f, 3.5f, 0},
    [FG_VIS_TH] = {4.5f, 0.5f, 0, 0, 0.5f, 0, 0},
    [FG_VIS_DD] = {4.0f, 1.0f, 0, 0, 0.5f, 0, 0},
    [FG_VIS_KK] = {5.0f, 0.5f, 0, 0, 0, 0, 0},
    [FG_VIS_CH] = {3.0f, 0, 3.0f, 4.0f, 1.5f, 0, 0},
    [FG_VIS_SS] = {2.0f, 2.5f, 0, 0, 0.8f, 0, 0},
    [FG_VIS_NN] = {3.5f, 1.0f, 0, 0, 0.3f, 0, 0},
    [FG_VIS_RR] = {3.5f, 0, 3.0f, 2.5f, 0.5f, 0, 0},
    [FG_VIS_AA] = {13.0f, 1.5f, 0, 0, 1.0f, 0, 0},
    [FG_VIS_E] = {8.0f, 3.0f, 0, 0, 0.8f, 0, 0},
    [FG_VIS_I] = {4.0f, 5.0f, 0, 0, 0.8f, 0, 0},
    [FG_VIS_O] = {9.0f, 0, 6.0f, 4.0f, 0.5f, 0, 0},
    [FG_VIS_U] = {4.0f, 0, 8.0f, 6.0f, 0.3f, 0, 0},
};

const fg_articulation *fg_viseme_articulation(int v) {
    return v >= 0 && v < FG_VIS_COUNT ? &artic[v] : NULL;
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* Mouth geometry measured from the layout. */
typedef struct mouth { double y_mid, z_front, half_width, hinge_y, hinge_z, corner[2][2]; } mouth;

static int measure_mouth(const float *pos, const uint8_t *groups, size_t count, mouth *mo) {
    double ysum = 0, zmax = -1e30, wmin = 1e30, wlip = 0;
    size_t nlip = 0;
    for (size_t i = 0; i < count; i++) {
        const float *p = &pos[3 * i];
        if (groups[i] == FG_MG_UPPER_LIP || groups[i] == FG_MG_LOWER_LIP) {
            ysum += p[1];
            nlip++;
            if (p[2] > zmax) zmax = p[2];
            if (fabs(p[0]) > wlip) wlip = fabs(p[0]);
        } else if (groups[i] == FG_MG_MOUTH_CORNER && fabs(p[0]) < wmin) {
            wmin = fabs(p[0]);
            mo->corner[0][0] = fabs(p[0]);
            mo->corner[0][1] = p[1];
        }
    }
    if (nlip == 0) return -1;
    mo->y_mid = ysum / (double)nlip;
    mo->z_front = zmax;
    mo->half_width = wmin < 1e29 ? wmin : wlip + 4.0;
    if (wmin >= 1e29) { mo->corner[0][0] = mo->half_width; mo->corner[0][1] = mo->y_mid; }
    mo->corner[1][0] = -mo->corner[0][0];
    mo->corner[1][1] = mo->corner[0][1];
    /* The jaw hinge (condyle) sits about 30 mm above the lips and 80 mm
     * behind the lip front on a human head. */
    mo->hinge_y = mo->y_mid + 30.0;
    mo->hinge_z = mo->z_front - 80.0;
    return 0;
}

int fg_viseme_displace(const fg_articulation *a, const float *pos, const uint8_t *groups,
                       const uint8_t *lost, size_t count, float *disp) {
    mouth mo;
    memset(&mo, 0, sizeof mo);
    if (measure_mouth(pos, groups, count, &mo) != 0) return -1;
    double th = a->jaw_deg * (3.14159265358979323846 / 180.0), c = cos(th), s = sin(th);
    for (size_t i = 0; i < count; i++) {
        const float *p = &pos[3 * i];
        float *d = &disp[3 * i];
        d[0] = d[1] = d[2] = 0;
        if (lost && lost[i]) continue;
        int g = groups[i];
        double x = p[0], y = p[1], z = p[2];
        double ax = fabs(x), sx = x < 0 ? -1.0 : 1.0;
        double u = clampd(ax / mo.half_width, 0, 1); /* 0 mid-lip .. 1 corner */
        int upper = g == FG_MG_UPPER_LIP, lower = g == FG_MG_LOWER_LIP, corner = g == FG_MG_MOUTH_CORNER;
        double dx = 0, dy = 0, dz = 0;

        /* Jaw: the mandible carries the lower lip and chin rigidly; the
         * corners follow halfway; skin over the jaw angle fades upward. */
        double wj = 0;
        if (lower || g == FG_MG_CHIN) wj = 1;
        else if (corner) wj = 0.5;
        else if (g == FG_MG_JAW || g == FG_MG_CHEEK) wj = clampd((mo.y_mid + 10.0 - y) / 25.0, 0, 1);
        if (wj > 0) {
            double ry = y - mo.hinge_y, rz = z - mo.hinge_z;
            dy += wj * (ry * c - rz * s - ry);
            dz += wj * (ry * s + rz * c - rz);
        }

        /* Lip shaping: full on the lips, fading over the skin around the
         * corners (distance to the nearer corner, 18 mm scale). */
        double wl;
        if (upper || lower || corner) wl = 1;
        else {
            double ex = ax - mo.corner[0][0], ey = y - mo.corner[0][1];
            double dd = sqrt(ex * ex + ey * ey) / 18.0;
            wl = g == FG_MG_CHEEK || g == FG_MG_CHIN || g == FG_MG_JAW || g == FG_MG_NOSE ? exp(-dd * dd) : 0;
        }
        double mid = 1.0 - 0.5 * u * u; /* lip middle moves most */
        dx += wl * sx * u * (a->spread_mm - a->round_mm);
        dz += wl * (-0.3 * u * a->spread_mm);
        dz += wl * a->protrude_mm * (corner ? 0.5 : mid);
        if (upper) dy += a->raise_mm * mid + 0.15 * a->round_mm * mid - 0.5 * a->press_mm;
        if (lower) {
            dy += -0.15 * a->round_mm * mid + 0.5 * a->press_mm + 0.6 * a->tuck_mm * mid;
            dz += -a->tuck_mm * mid;
        }
        if (upper || lower) dz += -0.3 * a->press_mm;
        if (corner) dy += 0.3 * a->raise_mm;
        d[0] = (float)dx;
        d[1] = (float)dy;
        d[2] = (float)dz;
    }
    return 0;
}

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
    if (LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', n, cov, n, 0, 0, n - K + 1, n, 0, &found, w, z, K,
                       support) != 0 || found != K)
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

int fg_viseme_model_build(const float *pos, const uint8_t *groups, const uint8_t *lost,
                          size_t count, fg_viseme_model *m, char *err, size_t errlen) {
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
            artic_mix(&artic[v], &artic[other], wb, gain, jit, &a);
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
    if (!active || !cmean || !cbasis) { snprintf(err, errlen, "viseme model: out of memory"); goto done; }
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
    if (!m->mean || !m->basis) { snprintf(err, errlen, "viseme model: out of memory"); goto done; }
    for (size_t j = 0; j < dim; j++) m->mean[j] = (float)mean[j];
    for (size_t j = 0; j < FG_VISEME_PARAMS * dim; j++) m->basis[j] = (float)basis[j];
    m->marker_count = count;
    m->dim = dim;
    m->samples = rows;
    double cov = 0;
    for (int i = 0; i < FG_VISEME_PARAMS; i++) cov += m->variance[i];
    m->covered = m->total_variance > 0 ? cov / m->total_variance : 0;
    for (int v = 0; v < FG_VIS_COUNT; v++) {
        if (fg_viseme_displace(&artic[v], pos, groups, lost, count, disp) != 0) goto done;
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

void fg_viseme_model_free(fg_viseme_model *m) {
    if (!m) return;
    free(m->mean);
    free(m->basis);
    m->mean = m->basis = NULL;
}

void fg_viseme_project(const fg_viseme_model *m, const float *disp, double alpha[FG_VISEME_PARAMS]) {
    for (int i = 0; i < FG_VISEME_PARAMS; i++) {
        const float *b = &m->basis[(size_t)i * m->dim];
        double acc = 0;
        for (size_t j = 0; j < m->dim; j++) acc += (double)b[j] * ((double)disp[j] - m->mean[j]);
        alpha[i] = acc;
    }
}

static void put_knot(fg_viseme_knot *out, size_t *n, double t, int vis, const fg_viseme_model *m) {
    fg_viseme_knot *k = &out[(*n)++];
    k->t = t;
    k->viseme = vis;
    for (int i = 0; i < FG_VISEME_PARAMS; i++) k->alpha[i] = m->alpha[vis][i];
}

static int vis_ok(int v) { return v >= 0 && v < FG_VIS_COUNT; }

size_t fg_viseme_knots(const fg_phoneme *ph, size_t n, double T, const fg_viseme_model *m,
                       fg_viseme_knot *out) {
    size_t nk = 0;
    for (size_t i = 0; i < n; i++) {
        double a = ph[i].start, b = ph[i].end, len = b - a;
        double q1 = a + 0.25 * len, q2 = a + 0.5 * len, q3 = a + 0.75 * len;
        fg_ipa_info info;
        fg_ipa_classify(ph[i].symbol, &info);
        int v0 = vis_ok(info.viseme[0]) ? info.viseme[0] : FG_VIS_DD;
        int v1 = vis_ok(info.viseme[1]) ? info.viseme[1] : v0;
        switch (ph[i].cls) {
        case FG_PH_H:
            break; /* follows its neighbours */
        case FG_PH_DIPHTHONG:
            put_knot(out, &nk, q1, v0, m);
            put_knot(out, &nk, q3, v1, m);
            break;
        case FG_PH_PAUSE: {
            /* Start of speech: 0, Q1, Q2; end: Q2, Q3, T; middle: Q1, Q2,
             * Q3; a pause that is the whole utterance is both. */
            int first = i == 0, last = i + 1 == n;
            if (first) put_knot(out, &nk, 0.0, FG_VIS_SIL, m);
            if (first || !last) put_knot(out, &nk, q1, FG_VIS_SIL, m);
            put_knot(out, &nk, q2, FG_VIS_SIL, m);
            if (last || !first) put_knot(out, &nk, q3, FG_VIS_SIL, m);
            if (last) put_knot(out, &nk, T, FG_VIS_SIL, m);
            break;
        }
        default: /* vowel, consonant: the median */
            put_knot(out, &nk, q2, v0, m);
            break;
        }
    }
    /* Stable insertion sort: phonemes are sorted, so this only reorders
     * knots of malformed input (and T-knots past a long last phoneme). */
    for (size_t i = 1; i < nk; i++) {
        fg_viseme_knot k = out[i];
        size_t j = i;
        while (j > 0 && out[j - 1].t > k.t) { out[j] = out[j - 1]; j--; }
        out[j] = k;
    }
    return fg_viseme_knots_merge(out, nk, FG_VISEME_KNOT_EPS);
}

size_t fg_viseme_knots_merge(fg_viseme_knot *k, size_t n, double eps) {
    size_t w = 0, i = 0;
    while (i < n) {
        size_t j = i + 1;
        while (j < n && k[j].t - k[i].t <= eps) j++;
        fg_viseme_knot acc = k[i];
        for (size_t q = i + 1; q < j; q++) {
            acc.t += k[q].t;
            for (int c = 0; c < FG_VISEME_PARAMS; c++) acc.alpha[c] += k[q].alpha[c];
            if (k[q].viseme != acc.viseme) acc.viseme = -1;
        }
        double cnt = (double)(j - i);
        acc.t /= cnt;
        for (int c = 0; c < FG_VISEME_PARAMS; c++) acc.alpha[c] /= cnt;
        k[w++] = acc;
        i = j;
    }
    return w;
}

int fg_viseme_spline_eval(const fg_viseme_knot *k, size_t n, const fg_viseme_model *m,
                          double fps, size_t frames, float *out) {
    enum { P = FG_VISEME_PARAMS };
    if (!(fps > 0) || (n == 0 && !m)) return -1;
    if (n <= 1) {
        const double *a = n ? k[0].alpha : m->alpha[FG_VIS_SIL];
        for (size_t f = 0; f < frames; f++)
            for (int c = 0; c < P; c++) out[f * P + (size_t)c] = (float)a[c];
        return 0;
    }
    /* Natural spline: second derivatives M with M0 = Mn-1 = 0, from the
     * tridiagonal system (Thomas algorithm), all P components at once. */
    double *M = calloc(n * P, sizeof *M), *cp = calloc(n, sizeof *cp), *dp = calloc(n * P, sizeof *dp);
    if (!M || !cp || !dp) { free(M); free(cp); free(dp); return -1; }
    for (size_t i = 1; i + 1 < n; i++) {
        double h0 = k[i].t - k[i - 1].t, h1 = k[i + 1].t - k[i].t;
        double diag = 2.0 * (h0 + h1), sub = h0, sup = h1;
        double denom = diag - sub * cp[i - 1];
        cp[i] = sup / denom;
        for (int c = 0; c < P; c++) {
            double r = 6.0 * ((k[i + 1].alpha[c] - k[i].alpha[c]) / h1 - (k[i].alpha[c] - k[i - 1].alpha[c]) / h0);
            dp[i * P + (size_t)c] = (r - sub * dp[(i - 1) * P + (size_t)c]) / denom;
        }
    }
    for (size_t i = n - 2; i >= 1; i--) {
        for (int c = 0; c < P; c++) M[i * P + (size_t)c] = dp[i * P + (size_t)c] - cp[i] * M[(i + 1) * P + (size_t)c];
        if (i == 1) break;
    }
    size_t seg = 0;
    for (size_t f = 0; f < frames; f++) {
        double t = (double)f / fps;
        float *o = &out[f * P];
        if (t <= k[0].t || t >= k[n - 1].t) {
            const double *a = t <= k[0].t ? k[0].alpha : k[n - 1].alpha;
            for (int c = 0; c < P; c++) o[c] = (float)a[c];
            continue;
        }
        while (seg + 2 < n && t > k[seg + 1].t) seg++;
        double h = k[seg + 1].t - k[seg].t, A = (k[seg + 1].t - t) / h, B = 1.0 - A;
        for (int c = 0; c < P; c++) {
            double y0 = k[seg].alpha[c], y1 = k[seg + 1].alpha[c];
            double m0 = M[seg * P + (size_t)c], m1 = M[(seg + 1) * P + (size_t)c];
            o[c] = (float)(A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6.0);
        }
    }
    free(M);
    free(cp);
    free(dp);
    return 0;
}
