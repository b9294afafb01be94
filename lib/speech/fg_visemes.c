/* fg_visemes — viseme model and viseme spline (see fg_visemes.h). */
#include "fg_visemes.h"

#include "fg_capture_layout.h"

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

const fg_articulation *fg_viseme_articulation(int v) { return v >= 0 && v < FG_VIS_COUNT ? &artic[v] : NULL; }

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* Mouth geometry measured from the layout. */
typedef struct mouth {
    double y_mid, z_front, half_width, hinge_y, hinge_z, corner[2][2];
} mouth;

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
    if (wmin >= 1e29) {
        mo->corner[0][0] = mo->half_width;
        mo->corner[0][1] = mo->y_mid;
    }
    mo->corner[1][0] = -mo->corner[0][0];
    mo->corner[1][1] = mo->corner[0][1];
    /* The jaw hinge (condyle) sits about 30 mm above the lips and 80 mm
     * behind the lip front on a human head. */
    mo->hinge_y = mo->y_mid + 30.0;
    mo->hinge_z = mo->z_front - 80.0;
    return 0;
}

int fg_viseme_displace(const fg_articulation *a, const float *pos, const uint8_t *groups, const uint8_t *lost,
                       size_t count, float *disp) {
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
        /* Pressing lifts the lower lip against the upper one, taking back
         * the jaw's small opening; the upper lip stays, since pressing it
         * down as well pushed it ~0.7 mm past the lower lip. */
        if (upper) dy += a->raise_mm * mid + 0.15 * a->round_mm * mid;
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

size_t fg_viseme_knots(const fg_phoneme *ph, size_t n, double T, const fg_viseme_model *m, fg_viseme_knot *out) {
    size_t nk = 0;
    for (size_t i = 0; i < n; i++) {
        double a = ph[i].start, b = ph[i].end, len = b - a;
        double q1 = a + 0.25 * len, q2 = a + 0.5 * len, q3 = a + 0.75 * len;
        fg_ipa_info info;
        fg_ipa_classify(ph[i].symbol, &info);
        int v0 = vis_ok(info.viseme[0]) ? info.viseme[0] : FG_VIS_DD;
        int v1 = vis_ok(info.viseme[1]) ? info.viseme[1] : v0;
        switch (ph[i].cls) {
        case FG_PH_H: break; /* follows its neighbours */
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
        default: /* vowel, consonant: the median */ put_knot(out, &nk, q2, v0, m); break;
        }
    }
    /* Stable insertion sort: phonemes are sorted, so this only reorders
     * knots of malformed input (and T-knots past a long last phoneme). */
    for (size_t i = 1; i < nk; i++) {
        fg_viseme_knot k = out[i];
        size_t j = i;
        while (j > 0 && out[j - 1].t > k.t) {
            out[j] = out[j - 1];
            j--;
        }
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

int fg_viseme_spline_eval(const fg_viseme_knot *k, size_t n, const fg_viseme_model *m, double fps, size_t frames,
                          float *out) {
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
    if (!M || !cp || !dp) {
        free(M);
        free(cp);
        free(dp);
        return -1;
    }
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
