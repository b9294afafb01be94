/* fg_lipsync — lip-sync protection and lip contact (see fg_lipsync.h). */
#include "fg_lipsync.h"

#include "fg_capture_layout.h"
#include "fg_ipa.h"
#include "fg_visemes.h"

#include <math.h>
#include <string.h>

static double smoothstep01(double t) {
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3.0 - 2.0 * t);
}

int fg_lipsync_protects(const fg_phoneme *ph) {
    if (ph->cls == FG_PH_VOWEL || ph->cls == FG_PH_DIPHTHONG) return 1;
    if (ph->cls != FG_PH_CONSONANT || !ph->symbol) return 0;
    fg_ipa_info info;
    fg_ipa_classify(ph->symbol, &info);
    return info.viseme[0] == FG_VIS_PP || info.viseme[0] == FG_VIS_FF;
}

/* g at the frames of [lo − ramp, hi + ramp]: 1 on [lo, hi], smoothstep
 * ramps outside; the larger of it and what g holds. */
static void raise_guard(double lo, double hi, double fps, size_t frames, float *g) {
    double r = FG_LIPSYNC_RAMP_S, f0 = floor((lo - r) * fps), f1 = ceil((hi + r) * fps);
    if (!(f1 >= 0) || !(f0 < (double)frames)) return;
    size_t a = f0 > 0 ? (size_t)f0 : 0, b = f1 < (double)frames ? (size_t)f1 + 1 : frames;
    for (size_t f = a; f < b; f++) {
        double t = (double)f / fps;
        double v = t < lo ? smoothstep01(1.0 - (lo - t) / r) : t > hi ? smoothstep01(1.0 - (t - hi) / r) : 1.0;
        if ((float)v > g[f]) g[f] = (float)v;
    }
}

void fg_lipsync_guard(const fg_phoneme *ph, size_t n, double fps, size_t frames, float *g) {
    for (size_t f = 0; f < frames; f++) g[f] = 0.0f;
    int open = 0; /* a run of protected middle halves [lo, hi] */
    double lo = 0, hi = 0;
    for (size_t i = 0; i < n; i++) {
        if (!fg_lipsync_protects(&ph[i])) continue;
        double len = ph[i].end - ph[i].start;
        double q1 = ph[i].start + 0.25 * len, q3 = ph[i].start + 0.75 * len;
        if (open && q1 - hi <= FG_LIPSYNC_BRIDGE_S) { /* held across a short gap */
            if (q3 > hi) hi = q3;
            continue;
        }
        if (open) raise_guard(lo, hi, fps, frames, g);
        open = 1;
        lo = q1;
        hi = q3;
    }
    if (open) raise_guard(lo, hi, fps, frames, g);
}

/* The motions are in the capture layout's marker space (the viseme model
 * and the sampler place them there): its sites and groups define the
 * articulations and the fit, whatever groups a mesh gives its markers. */
static int site_group(size_t k) { return fg_capture_layout()[k].group; }

int fg_lipsync_bases(const fg_mesh *m, float *bases) {
    size_t K = m->marker_count;
    if (K != FG_CAPTURE_MARKER_COUNT) return -1;
    const fg_capture_marker *site = fg_capture_layout();
    float pos[3 * FG_CAPTURE_MARKER_COUNT];
    uint8_t lost[FG_CAPTURE_MARKER_COUNT], groups[FG_CAPTURE_MARKER_COUNT];
    int have_up = 0, have_lo = 0;
    for (size_t k = 0; k < K; k++) {
        memcpy(&pos[3 * k], site[k].pos, sizeof site[k].pos);
        groups[k] = (uint8_t)site[k].group;
        lost[k] = (uint8_t)((m->marker_lost && m->marker_lost[k]) || site[k].lost);
        have_up |= !lost[k] && groups[k] == FG_MG_UPPER_LIP;
        have_lo |= !lost[k] && groups[k] == FG_MG_LOWER_LIP;
    }
    if (!have_up || !have_lo) return -1;
    fg_articulation jaw = {.jaw_deg = 1}, raise = {.raise_mm = 1};
    if (fg_viseme_displace(&jaw, pos, groups, lost, K, bases + FG_LIPSYNC_JAW * 3 * K) ||
        fg_viseme_displace(&raise, pos, groups, lost, K, bases + FG_LIPSYNC_UPPER_UP * 3 * K))
        return -1;
    float *down = bases + FG_LIPSYNC_LOWER_DOWN * 3 * K;
    for (size_t k = 0; k < K; k++) {
        down[3 * k] = down[3 * k + 2] = 0;
        down[3 * k + 1] = !lost[k] && groups[k] == FG_MG_LOWER_LIP ? -1.0f : 0.0f;
    }
    for (size_t e = 0; e < FG_LIPSYNC_BASES * 3 * K; e++)
        if (!isfinite(bases[e])) return -1;
    return 0;
}

/* The markers whose vertical motion is the lips' opening. */
static int fits(size_t k) {
    int g = site_group(k);
    return g == FG_MG_UPPER_LIP || g == FG_MG_LOWER_LIP || g == FG_MG_CHIN;
}

/* Least squares: c minimising Σ_k (y_k − Σ_i c_i B_i,k)² over the fitted
 * markers (weights kw: 1 kept, 0 not).  Normal equations, 3 × 3, solved
 * by Cramer's rule; a singular system (no kept lip marker) gives 0. */
static void fit_opening(const fg_mesh *m, const float *bases, const float *y, const float *kw, size_t stride,
                        double c[FG_LIPSYNC_BASES]) {
    enum { N = FG_LIPSYNC_BASES };
    size_t K = m->marker_count;
    double A[N][N] = {{0}}, r[N] = {0};
    for (size_t k = 0; k < K; k++) {
        double w = kw ? kw[k * stride] : 1.0;
        if (!(w > 0) || !fits(k)) continue;
        for (int i = 0; i < N; i++) {
            double bi = bases[(size_t)i * 3 * K + 3 * k + 1];
            r[i] += w * bi * y[3 * k + 1];
            for (int j = 0; j < N; j++) A[i][j] += w * bi * bases[(size_t)j * 3 * K + 3 * k + 1];
        }
    }
    double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                 A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    double scale = A[0][0] * A[1][1] * A[2][2];
    for (int i = 0; i < N; i++) c[i] = 0;
    if (!(fabs(det) > 1e-9 * fabs(scale)) || !(scale > 0)) return;
    for (int i = 0; i < N; i++) {
        double M[N][N];
        memcpy(M, A, sizeof M);
        for (int q = 0; q < N; q++) M[q][i] = r[q];
        c[i] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) /
               det;
    }
}

static const float *region_keep(const int32_t *region, size_t j, const float *keep, size_t channels) {
    return keep && region && region[j] >= 0 && (size_t)region[j] < channels ? keep + region[j] : NULL;
}

void fg_lipsync_fit(const fg_mesh *m, const float *bases, const float *shapes, size_t n, const int32_t *region,
                    const float *keep, size_t channels, float *coef) {
    size_t K = m->marker_count;
    for (size_t j = 0; j < n; j++) {
        double c[FG_LIPSYNC_BASES];
        fit_opening(m, bases, shapes + j * 3 * K, region_keep(region, j, keep, channels), channels, c);
        for (int i = 0; i < FG_LIPSYNC_BASES; i++) coef[j * FG_LIPSYNC_BASES + (size_t)i] = (float)c[i];
    }
}

void fg_lipsync_region_bases(const fg_mesh *m, const float *bases, int32_t region, const float *keep, size_t channels,
                             float *out) {
    size_t K = m->marker_count;
    const float *kw = region_keep(&region, 0, keep, channels);
    for (size_t e = 0; e < FG_LIPSYNC_BASES * 3 * K; e++)
        out[e] = kw && !(kw[(e % (3 * K)) / 3 * channels] > 0) ? 0.0f : -bases[e];
}

void fg_lipsync_up(const fg_mesh *m, float up[3]) {
    const float *R = m->capture_rotation;
    double x = R[1], y = R[4], z = R[7], n = sqrt(x * x + y * y + z * z);
    if (!(n > 0)) {
        x = 0;
        y = 1;
        z = 0;
        n = 1;
    }
    up[0] = (float)(x / n);
    up[1] = (float)(y / n);
    up[2] = (float)(z / n);
}

static double dot3(const float *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

size_t fg_lipsync_pairs(const fg_mesh *m, const float up[3], uint32_t *pairs, size_t cap) {
    size_t V = m->vertex_count, np = 0;
    uint32_t iu = m->feature_vertex[FG_FP_UPPER_LIP_INNER], il = m->feature_vertex[FG_FP_LOWER_LIP_INNER];
    uint32_t cr = m->feature_vertex[FG_FP_RIGHT_MOUTH_CORNER], cl = m->feature_vertex[FG_FP_LEFT_MOUTH_CORNER];
    if (cap < 1 || iu >= V || il >= V || iu == il) return 0;
    pairs[0] = iu;
    pairs[1] = il;
    np = 1;
    if (!m->lip_side || cr >= V || cl >= V || cap < FG_LIPSYNC_PAIRS_MAX) return np;
    /* the mouth's frame: across (right corner to left), up, and its middle */
    const float *P = m->positions;
    double mid[3], across[3], u[3] = {up[0], up[1], up[2]}, half = 0, mm = m->mesh_scale > 0 ? m->mesh_scale : 1.0;
    for (int c = 0; c < 3; c++) {
        mid[c] = 0.5 * ((double)P[3 * iu + c] + P[3 * il + c]);
        across[c] = (double)P[3 * cl + c] - P[3 * cr + c];
    }
    double along = across[0] * u[0] + across[1] * u[1] + across[2] * u[2];
    for (int c = 0; c < 3; c++) across[c] -= along * u[c];
    half = 0.5 * sqrt(across[0] * across[0] + across[1] * across[1] + across[2] * across[2]);
    if (!(half > 0)) return np;
    for (int c = 0; c < 3; c++) across[c] /= 2 * half;
    /* Bins along the mouth: in each, the lowest upper-lip vertex and the
     * highest lower-lip vertex near the lip line, inside the corners. */
    enum { BINS = FG_LIPSYNC_PAIRS_MAX - 1 };
    int64_t best[BINS][2];
    double h[BINS][2];
    for (int q = 0; q < BINS; q++) best[q][0] = best[q][1] = -1;
    for (size_t v = 0; v < V; v++) {
        int side = m->lip_side[v];
        if (side != 1 && side != 2) continue;
        if (m->parts && m->parts[v] != FG_PART_LIP && m->parts[v] != FG_PART_SKIN) continue;
        double d[3] = {(double)P[3 * v] - mid[0], (double)P[3 * v + 1] - mid[1], (double)P[3 * v + 2] - mid[2]};
        double x = d[0] * across[0] + d[1] * across[1] + d[2] * across[2], y = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
        if (!(fabs(x) < 0.8 * half) || !(fabs(y) < 8.0 * mm)) continue;
        int q = (int)floor((x / (0.8 * half) + 1.0) * 0.5 * BINS);
        if (q < 0 || q >= BINS) continue;
        int k = side - 1; /* 0: upper, keep the lowest; 1: lower, keep the highest */
        if (best[q][k] < 0 || (k == 0 ? y < h[q][k] : y > h[q][k])) {
            best[q][k] = (int64_t)v;
            h[q][k] = y;
        }
    }
    for (int q = 0; q < BINS; q++)
        if (best[q][0] >= 0 && best[q][1] >= 0 && (uint32_t)best[q][0] != iu) {
            pairs[2 * np] = (uint32_t)best[q][0];
            pairs[2 * np + 1] = (uint32_t)best[q][1];
            np++;
        }
    return np;
}

/* One frame's contact: the lips' vertical displacement at every pair
 * (du, dl, with the contact weights so far), the pair that crosses most
 * and by how much (below its touching gap). */
typedef struct pair_state {
    size_t worst;
    double cross;
} pair_state;

static pair_state worst_pair(size_t np, const double *rest, const double *du, const double *dl) {
    pair_state w = {0, 0};
    for (size_t p = 0; p < np; p++) {
        double target = rest[p] < 0 ? rest[p] : 0.0, c = target - (rest[p] + du[p] - dl[p]);
        if (c > w.cross) {
            w.cross = c;
            w.worst = p;
        }
    }
    return w;
}

size_t fg_lipsync_contact(const fg_mesh *m, const uint32_t *pairs, size_t np, const float *shapes, size_t J,
                          const float *weights, size_t F, const float *cu, const float *cl, const float up[3],
                          const float *closure, int resolve_crossing, float *cw, fg_lipsync_contact_stats *st) {
    size_t V = m->vertex_count, D = 3 * V, changed = 0;
    double u[3] = {up[0], up[1], up[2]};
    memset(st, 0, sizeof *st);
    memset(cw, 0, F * 2 * sizeof *cw);
    if (!np || np > FG_LIPSYNC_PAIRS_MAX) return 0;
    double rest[FG_LIPSYNC_PAIRS_MAX], a[FG_LIPSYNC_PAIRS_MAX], b[FG_LIPSYNC_PAIRS_MAX];
    double ua[FG_LIPSYNC_PAIRS_MAX], ub[FG_LIPSYNC_PAIRS_MAX], la[FG_LIPSYNC_PAIRS_MAX], lb[FG_LIPSYNC_PAIRS_MAX];
    for (size_t p = 0; p < np; p++) {
        const float *pu = m->positions + 3 * (size_t)pairs[2 * p], *pl = m->positions + 3 * (size_t)pairs[2 * p + 1];
        rest[p] = dot3(pu, u) - dot3(pl, u);
        /* each contact shape's motion at the pair's upper and lower vertex */
        ua[p] = dot3(cu + 3 * (size_t)pairs[2 * p], u), la[p] = dot3(cu + 3 * (size_t)pairs[2 * p + 1], u);
        ub[p] = dot3(cl + 3 * (size_t)pairs[2 * p], u), lb[p] = dot3(cl + 3 * (size_t)pairs[2 * p + 1], u);
        a[p] = ua[p] - la[p];
        b[p] = ub[p] - lb[p];
    }
    for (size_t f = 0; f < F; f++) {
        double du[FG_LIPSYNC_PAIRS_MAX] = {0}, dl[FG_LIPSYNC_PAIRS_MAX] = {0};
        for (size_t j = 0; j < J; j++) {
            float wj = weights[f * J + j];
            if (wj == 0.0f) continue;
            for (size_t p = 0; p < np; p++) {
                du[p] += wj * dot3(shapes + j * D + 3 * (size_t)pairs[2 * p], u);
                dl[p] += wj * dot3(shapes + j * D + 3 * (size_t)pairs[2 * p + 1], u);
            }
        }
        double wu = 0, wl = 0; /* this frame's contact weights */
        /* Closure at the midline (pair 0), then crossings, the worst
         * first, until none is left (a push opens every pair).  While a
         * p b m closes the midline, the lips press together along the
         * mouth and only the midline is kept from crossing: pushing the
         * sides apart would open the midline again. */
        size_t nc = closure && closure[f] > 0 ? 1 : np;
        pair_state ws = worst_pair(nc, rest, du, dl);
        if (resolve_crossing && ws.cross > 0) {
            st->crossed++;
            if (ws.cross > st->deepest) st->deepest = ws.cross;
        }
        for (int pass = 0; pass < 2 * (int)FG_LIPSYNC_PAIRS_MAX + 1; pass++) {
            size_t p = 0;
            double change = 0;
            if (pass == 0) {
                double target = rest[0] < 0 ? rest[0] : 0.0, gap = rest[0] + du[0] - dl[0];
                if (!closure || !(closure[f] > 0) || !(gap > target)) continue;
                change = -closure[f] * (gap - target);
                st->closed++;
            } else {
                if (!resolve_crossing) break;
                ws = worst_pair(nc, rest, du, dl);
                if (!(ws.cross > 1e-6 * (m->mesh_scale > 0 ? m->mesh_scale : 1.0))) break;
                p = ws.worst;
                change = ws.cross;
            }
            /* each lip moves by the share of the error its own motion made */
            double tu = change > 0 ? fmax(0, -du[p]) : fmax(0, du[p]),
                   tl = change > 0 ? fmax(0, dl[p]) : fmax(0, -dl[p]);
            double su = tu + tl > 0 ? tu / (tu + tl) : 0.5;
            if (!(a[p] > 1e-6)) su = 0;
            if (!(b[p] > 1e-6)) su = 1;
            if (!(a[p] > 1e-6) && !(b[p] > 1e-6)) break;
            double xu = su > 0 ? su * change / a[p] : 0, xl = su < 1 ? (1 - su) * change / b[p] : 0;
            wu += xu;
            wl += xl;
            for (size_t q = 0; q < np; q++) {
                du[q] += xu * ua[q] + xl * ub[q];
                dl[q] += xu * la[q] + xl * lb[q];
            }
        }
        if (wu == 0 && wl == 0) continue;
        changed++;
        cw[2 * f] = (float)wu;
        cw[2 * f + 1] = (float)wl;
    }
    return changed;
}

void fg_lipsync_closure(const fg_phoneme *ph, size_t n, double fps, size_t frames, float *c) {
    for (size_t f = 0; f < frames; f++) c[f] = 0.0f;
    for (size_t i = 0; i < n; i++) {
        fg_ipa_info info;
        if (ph[i].cls != FG_PH_CONSONANT || !ph[i].symbol) continue;
        fg_ipa_classify(ph[i].symbol, &info);
        if (info.viseme[0] != FG_VIS_PP) continue;
        double s = ph[i].start, e = ph[i].end, len = e - s, q1 = s + 0.25 * len, q3 = s + 0.75 * len;
        double nearest = floor(0.5 * (s + e) * fps + 0.5);
        if (!(nearest >= 0) || !(s * fps < (double)frames)) continue;
        if (nearest < (double)frames) c[(size_t)nearest] = 1.0f; /* the frame that shows it */
        double f0 = ceil(s * fps), f1 = floor(e * fps);
        for (double fd = f0 > 0 ? f0 : 0; fd <= f1 && fd < (double)frames; fd++) {
            double t = fd / fps;
            double v = t < q1 ? smoothstep01((t - s) / (q1 - s)) : t > q3 ? smoothstep01((e - t) / (e - q3)) : 1.0;
            if ((float)v > c[(size_t)fd]) c[(size_t)fd] = (float)v;
        }
    }
}
