#include "fg_ebuild.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_au.h"
#include "fg_linalg.h"
#include "fg_sampler.h"

static void logf_(const fg_ebuild_opts *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
#include <stdarg.h>
static void logf_(const fg_ebuild_opts *o, const char *fmt, ...) {
    if (!o || !o->log) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    o->log(o->progress_ctx, buf);
}

int fg_ebuild_align(const float *raw, size_t F, size_t K, const float *ref, const uint8_t *stable, const uint8_t *lost,
                    float *aligned, const char *where, char *err, size_t err_len) {
    size_t ns = 0;
    for (size_t k = 0; k < K; k++) ns += stable[k];
    if (ns < 3) {
        fg_eerr_set(err, err_len, "%s: only %zu stable markers to align on (need 3)", where, ns);
        return FG_EINVAL;
    }
    double *src = malloc(ns * 3 * sizeof *src), *dst = malloc(ns * 3 * sizeof *dst);
    if (!src || !dst) {
        free(src);
        free(dst);
        return FG_ENOMEM;
    }
    size_t j = 0;
    for (size_t k = 0; k < K; k++)
        if (stable[k]) {
            for (int c = 0; c < 3; c++) dst[3 * j + c] = ref[3 * k + c];
            j++;
        }
    int rc = FG_OK;
    for (size_t f = 0; f < F && !rc; f++) {
        const float *fr = raw + f * K * 3;
        float *out = aligned + f * K * 3;
        for (size_t k = 0; k < K; k++) {
            if (lost[k]) continue;
            if (!isfinite(fr[3 * k]) || !isfinite(fr[3 * k + 1]) || !isfinite(fr[3 * k + 2])) {
                fg_eerr_set(err, err_len, "%s: frame %zu: marker %zu has no sample (missing or NaN)", where, f, k);
                rc = FG_EINVAL;
                break;
            }
        }
        if (rc) break;
        j = 0;
        for (size_t k = 0; k < K; k++)
            if (stable[k]) {
                for (int c = 0; c < 3; c++) src[3 * j + c] = fr[3 * k + c];
                j++;
            }
        double s, R[9], t[3];
        if (fg_similarity_fit(src, dst, ns, 1, &s, R, t)) {
            if (fg_linalg_error()) fg_eerr_set(err, err_len, "%s: %s", where, fg_linalg_error());
            else fg_eerr_set(err, err_len, "%s: frame %zu: stable markers are degenerate", where, f);
            rc = FG_EINVAL;
            break;
        }
        for (size_t k = 0; k < K; k++) {
            if (lost[k]) {
                out[3 * k] = out[3 * k + 1] = out[3 * k + 2] = 0;
                continue;
            }
            const float *p = fr + 3 * k;
            for (int r = 0; r < 3; r++)
                out[3 * k + r] = (float)(s * (R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2]) + t[r]);
        }
    }
    free(src);
    free(dst);
    return rc;
}

size_t fg_ebuild_time_knots(const fg_edb_phone *neu, size_t nn, double Tn, const fg_edb_phone *take, size_t nt,
                            double Tt, double *kn, double *kt) {
    /* LCS of the symbol sequences (ties: prefer matching early). */
    size_t W = nt + 1;
    unsigned short *L = calloc((nn + 1) * W, sizeof *L);
    size_t n = 0;
    kn[n] = 0;
    kt[n] = 0;
    n++;
    if (L) {
        for (size_t i = nn; i-- > 0;)
            for (size_t j = nt; j-- > 0;)
                L[i * W + j] = strcmp(neu[i].symbol, take[j].symbol) == 0
                                   ? (unsigned short)(L[(i + 1) * W + j + 1] + 1)
                                   : (L[(i + 1) * W + j] > L[i * W + j + 1] ? L[(i + 1) * W + j] : L[i * W + j + 1]);
        size_t i = 0, j = 0;
        while (i < nn && j < nt) {
            if (strcmp(neu[i].symbol, take[j].symbol) == 0) {
                double a[2] = {neu[i].start, neu[i].end}, b[2] = {take[j].start, take[j].end};
                for (int q = 0; q < 2; q++)
                    if (a[q] > kn[n - 1] + 1e-9 && b[q] > kt[n - 1] + 1e-9 && a[q] < Tn && b[q] < Tt) {
                        kn[n] = a[q];
                        kt[n] = b[q];
                        n++;
                    }
                i++;
                j++;
            } else if (L[(i + 1) * W + j] >= L[i * W + j + 1]) {
                i++;
            } else {
                j++;
            }
        }
        free(L);
    }
    kn[n] = Tn;
    kt[n] = Tt;
    n++;
    return n;
}

/* Slope of the monotone cubic (Fritsch–Carlson, as PCHIP) at knot i: a
 * weighted harmonic mean of the neighbouring secants, so the map stays
 * monotone; at the ends the shape-preserving three-point formula, so a
 * rate that was changing keeps changing into the leading/trailing pause. */
static double pchip_end(double h0, double h1, double d0, double d1) {
    double d = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (d <= 0) return 0;
    if (d > 3 * d0) return 3 * d0;
    return d;
}
static double pchip_slope(const double *x, const double *y, size_t n, size_t i) {
    if (n < 2) return 1;
    if (n == 2) return (y[1] - y[0]) / (x[1] - x[0]);
    if (i == 0)
        return pchip_end(x[1] - x[0], x[2] - x[1], (y[1] - y[0]) / (x[1] - x[0]), (y[2] - y[1]) / (x[2] - x[1]));
    if (i == n - 1)
        return pchip_end(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]),
                         (y[n - 2] - y[n - 3]) / (x[n - 2] - x[n - 3]));
    double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
    double d0 = (y[i] - y[i - 1]) / h0, d1 = (y[i + 1] - y[i]) / h1;
    if (d0 <= 0 || d1 <= 0) return 0;
    double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
    return (w1 + w2) / (w1 / d0 + w2 / d1);
}

double fg_ebuild_time_eval(const double *kn, const double *kt, size_t n, double t) {
    if (t <= kn[0]) return kt[0];
    if (t >= kn[n - 1]) return kt[n - 1];
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (kn[mid] <= t) lo = mid;
        else hi = mid;
    }
    /* Speaking rate changes smoothly: a monotone cubic Hermite segment
     * through the phoneme boundaries, not a piecewise-linear map whose
     * rate jumps at every boundary. */
    double h = kn[hi] - kn[lo], s = (t - kn[lo]) / h;
    double m0 = pchip_slope(kn, kt, n, lo), m1 = pchip_slope(kn, kt, n, hi);
    double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * kt[lo] + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * kt[hi] +
           (s3 - s2) * h * m1;
}

/* Marker-noise cleaning, as capture pipelines do: a 9-tap binomial
 * low-pass (C(8,k)/256) along time, ends clamped.  Its response is
 * cos^8(pi f / fps): -3 dB at 9.3 Hz at 100 fps, so it passes expression
 * (below 1 Hz) and articulation (a few Hz), and cuts per-frame marker
 * jitter to 0.44 of its RMS. */
static int smooth_take(float *x, size_t F, size_t D, double fps) {
    if (F < 3) return FG_OK;
    float *tmp = malloc(F * sizeof *tmp);
    if (!tmp) return FG_ENOMEM;
    static const float w[9] = {1 / 256.f,  8 / 256.f,  28 / 256.f, 56 / 256.f, 70 / 256.f,
                               56 / 256.f, 28 / 256.f, 8 / 256.f,  1 / 256.f};
    /* The taps are in frames of a 100 fps capture: stretch them for other
     * rates so the cut-off stays near 9 Hz (step in frames, >= 1). */
    long step = fps > 150 ? (long)(fps / 100.0 + 0.5) : 1;
    for (size_t d = 0; d < D; d++) {
        for (size_t f = 0; f < F; f++) {
            float acc = 0;
            for (int k = -4; k <= 4; k++) {
                long g = (long)f + k * step;
                if (g < 0) g = 0;
                if (g >= (long)F) g = (long)F - 1;
                acc += w[k + 4] * x[(size_t)g * D + d];
            }
            tmp[f] = acc;
        }
        for (size_t f = 0; f < F; f++) x[f * D + d] = tmp[f];
    }
    free(tmp);
    return FG_OK;
}

/* Mouth opening of a frame: distance of the upper-lip and lower-lip
 * centroids (rigid-motion invariant).  -1 if a lip sample is missing. */
static double mouth_opening(const float *fr, const fg_edb_markers *m) {
    double u[3] = {0}, l[3] = {0};
    size_t nu = 0, nl = 0;
    for (size_t k = 0; k < m->count; k++) {
        if (m->lost[k]) continue;
        int g = m->groups[k];
        if (g != FG_MG_UPPER_LIP && g != FG_MG_LOWER_LIP) continue;
        const float *p = fr + 3 * k;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) return -1;
        double *acc = g == FG_MG_UPPER_LIP ? u : l;
        for (int c = 0; c < 3; c++) acc[c] += p[c];
        if (g == FG_MG_UPPER_LIP) nu++;
        else nl++;
    }
    if (!nu || !nl) return -1;
    double d = 0;
    for (int c = 0; c < 3; c++) {
        double e = u[c] / nu - l[c] / nl;
        d += e * e;
    }
    return sqrt(d);
}

static double take_duration(const fg_edb_take *t) {
    double T = (double)(t->frames - 1) / t->fps;
    if (t->phone_count && t->phones[t->phone_count - 1].end > 0) T = t->phones[t->phone_count - 1].end;
    return T;
}

/* The sampler's row for emotion e: the coefficient sequences just written
 * (takes with a neutral take of their sentence, in id order, `coef` holds
 * them concatenated) and the candidate order of the sampler's index for
 * the default patch and boundary, so opening the sampler needs no sort. */
static int put_sampler_index(fg_edb *db, int e, const fg_edb_take *takes, size_t n, float *coef, size_t rows, char *err,
                             size_t err_len) {
    fg_edb_sampler x;
    memset(&x, 0, sizeof x);
    x.emotion = e;
    x.patch = FG_SAMPLER_DEFAULT_PATCH;
    x.boundary = FG_SAMPLER_DEFAULT_BOUNDARY;
    x.bucket_items = FG_SAMPLER_BUCKET_ITEMS;
    x.take_ids = malloc((n + 1) * sizeof *x.take_ids);
    x.take_frames = malloc((n + 1) * sizeof *x.take_frames);
    fg_sampler_take *st = malloc((n + 1) * sizeof *st);
    int rc = FG_OK;
    if (!x.take_ids || !x.take_frames || !st) rc = FG_ENOMEM;
    size_t r = 0;
    for (size_t i = 0; !rc && i < n; i++) {
        if (takes[i].emotion != e) continue;
        size_t ni = n;
        for (size_t j = 0; j < n; j++)
            if (takes[j].emotion == 0 && takes[j].sentence_id == takes[i].sentence_id) {
                ni = j;
                break;
            }
        if (ni == n) continue;
        x.take_ids[x.take_count] = takes[i].id;
        x.take_frames[x.take_count] = takes[ni].frames;
        st[x.take_count] = (fg_sampler_take){takes[i].id, takes[ni].frames, coef + r * FG_EDB_PCA_DIMS};
        x.take_count++;
        r += takes[ni].frames;
    }
    x.frames = rows;
    x.coeffs = coef;
    fg_sampler *s = NULL;
    if (!rc) {
        fg_sampler_opts so = {x.patch, x.boundary, 0.1, 0, FG_SEARCH_INDEXED, 0};
        char ig[FG_EMSG_LEN] = "";
        int src = fg_sampler_create(st, x.take_count, FG_EDB_PCA_DIMS, &so, &s, ig, sizeof ig);
        if (src == FG_ENOMEM) rc = src;
        /* No take as long as a patch: an empty order; the sampler reports it. */
        if (!src) {
            x.candidates = fg_sampler_candidates(s);
            x.order = (uint32_t *)fg_sampler_order(s);
        }
    }
    if (!rc) rc = fg_edb_put_sampler(db, &x, err, err_len);
    fg_sampler_destroy(s);
    free(x.take_ids);
    free(x.take_frames);
    free(st);
    return rc;
}

static int build_run(const char *path, const fg_ebuild_opts *o, fg_ebuild_report *rep, char *err, size_t err_len);

int fg_ebuild_run(const char *path, const fg_ebuild_opts *o, fg_ebuild_report *rep, char *err, size_t err_len) {
    /* The LAPACK work is on small matrices (D x D, D = 3 x markers): BLAS
     * threads only spin (sched_yield) against this one for the cores. */
    int threads = fg_linalg_set_threads(1);
    int rc = build_run(path, o, rep, err, err_len);
    if (threads > 0) fg_linalg_set_threads(threads);
    return rc;
}

static int build_run(const char *path, const fg_ebuild_opts *o, fg_ebuild_report *rep, char *err, size_t err_len) {
    fg_edb *db = NULL;
    fg_edb_markers m;
    memset(&m, 0, sizeof m);
    memset(rep, 0, sizeof *rep);
    fg_edb_take *takes = NULL;
    size_t n = 0;
    float **aligned = NULL, *pure = NULL, *ref = NULL, *frames_block = NULL;
    size_t *frames_at = NULL;
    uint8_t *stable = NULL;
    double *kn = NULL, *kt = NULL;
    int rc = fg_edb_open(path, 0, &db, err, err_len), in_tx = 0;
    if (rc) return rc;
    /* One write transaction from the listing of the takes to the commit:
     * an import cannot add a take the build would not see, and the file
     * is marked built from exactly what was read. */
    if ((rc = fg_edb_begin(db, err, err_len))) goto done;
    in_tx = 1;
    if ((rc = fg_edb_get_markers(db, &m, err, err_len)) || (rc = fg_edb_list_takes(db, -1, &takes, &n, err, err_len)))
        goto done;
    size_t K = m.count, D = 3 * K;
    stable = calloc(K, 1);
    ref = malloc(D * sizeof *ref);
    aligned = calloc(n + 1, sizeof *aligned);
    frames_at = calloc(n + 1, sizeof *frames_at);
    if (!stable || !ref || !aligned || !frames_at) {
        rc = FG_ENOMEM;
        goto done;
    }
    /* Every take's frames in one block (all are aligned before any is
     * warped): huge pages instead of a page fault per 4 KiB of capture. */
    for (size_t i = 0; i < n; i++) frames_at[i + 1] = frames_at[i] + takes[i].frames * D;
    if (!(frames_block = fg_big_alloc((frames_at[n] + 1) * sizeof *frames_block))) {
        rc = FG_ENOMEM;
        goto done;
    }
    fg_au_stable_markers(m.pos, m.groups, m.lost, K, stable);
    for (size_t i = 0; i < n; i++)
        if (takes[i].markers != K) {
            fg_eerr_set(err, err_len, "%s: take %lld has %zu markers, the layout %zu", path, (long long)takes[i].id,
                        takes[i].markers, K);
            rc = FG_EINVAL;
            goto done;
        }
    /* 1. Reference: the neutral frame with the least mouth opening, looked
     * for in the pauses first (the mouth at rest, not a pressed /m/). */
    double best = INFINITY;
    int64_t best_take = -1;
    size_t best_frame = 0, best_i = 0;
    for (int pass = 0; pass < 2 && best_take < 0; pass++) {
        for (size_t i = 0; i < n; i++) {
            if (takes[i].emotion != 0) continue;
            if (!aligned[i]) {
                if ((rc = fg_edb_read_take_blob(db, "raw_frames", takes[i].id, takes[i].frames * D,
                                                frames_block + frames_at[i], err, err_len)))
                    goto done;
                aligned[i] = frames_block + frames_at[i];
            }
            for (size_t f = 0; f < takes[i].frames; f++) {
                if (pass == 0) {
                    double t = (double)f / takes[i].fps;
                    int in_pause = 0;
                    for (size_t q = 0; q < takes[i].phone_count && !in_pause; q++)
                        in_pause = takes[i].phones[q].cls == FG_PH_PAUSE && t >= takes[i].phones[q].start &&
                                   t <= takes[i].phones[q].end;
                    if (!in_pause) continue;
                }
                double op = mouth_opening(aligned[i] + f * D, &m);
                if (op >= 0 && op < best) {
                    best = op;
                    best_take = takes[i].id;
                    best_frame = f;
                    best_i = i;
                }
            }
        }
    }
    if (best_take < 0) {
        fg_eerr_set(err, err_len, "%s: no neutral take with lip markers to choose the reference frame from", path);
        rc = FG_EINVAL;
        goto done;
    }
    /* Bring the reference onto the layout's rest pose (stable markers). */
    {
        float *r0 = aligned[best_i] + best_frame * D;
        char where[64];
        snprintf(where, sizeof where, "%s: reference frame", path);
        if ((rc = fg_ebuild_align(r0, 1, K, m.pos, stable, m.lost, ref, where, err, err_len))) goto done;
    }
    rep->reference_take = best_take;
    rep->reference_frame = best_frame;
    rep->reference_opening_mm = best;
    logf_(o, "reference: take %lld frame %zu (lip gap %.2f mm)", (long long)best_take, best_frame, best);
    /* 2. Align every take. */
    for (size_t i = 0; i < n; i++) {
        float *raw = frames_block + frames_at[i];
        if (!aligned[i] &&
            (rc = fg_edb_read_take_blob(db, "raw_frames", takes[i].id, takes[i].frames * D, raw, err, err_len)))
            goto done;
        char where[1400];
        snprintf(where, sizeof where, "%.1000s: take %lld (%s)", path, (long long)takes[i].id, takes[i].source);
        rc = fg_ebuild_align(raw, takes[i].frames, K, ref, stable, m.lost, raw, where, err, err_len);
        aligned[i] = raw;
        if (rc) goto done;
        if ((rc = smooth_take(raw, takes[i].frames, D, takes[i].fps))) goto done;
        if (o && o->progress && o->progress(o->progress_ctx, 0.5 * (double)(i + 1) / (double)n)) {
            rc = FG_ECANCELED;
            fg_eerr_set(err, err_len, "build: cancelled");
            goto done;
        }
    }
    if (o && o->before_write && (rc = o->before_write(o->progress_ctx, path, err, err_len))) goto done;
    if ((rc = fg_edb_clear_processed(db, err, err_len)) ||
        (rc = fg_edb_put_reference(db, best_take, best_frame, ref, K, err, err_len)))
        goto done;
    size_t maxph = 0;
    for (size_t i = 0; i < n; i++)
        if (takes[i].phone_count > maxph) maxph = takes[i].phone_count;
    kn = malloc((4 * maxph + 4) * sizeof *kn);
    kt = malloc((4 * maxph + 4) * sizeof *kt);
    if (!kn || !kt) {
        rc = FG_ENOMEM;
        goto done;
    }
    /* 3–5 per emotion. */
    for (int e = 1; e < FG_EMOTION_COUNT; e++) {
        size_t rows = 0;
        for (size_t i = 0; i < n; i++) {
            if (takes[i].emotion != e) continue;
            size_t ni = n;
            for (size_t j = 0; j < n; j++)
                if (takes[j].emotion == 0 && takes[j].sentence_id == takes[i].sentence_id) {
                    ni = j;
                    break;
                }
            if (ni == n) {
                rep->skipped++;
                continue;
            }
            rows += takes[ni].frames;
        }
        if (rows == 0) continue;
        free(pure);
        pure = malloc(rows * D * sizeof *pure);
        size_t *take_of_row = NULL;
        if (!pure) {
            rc = FG_ENOMEM;
            goto done;
        }
        size_t r = 0;
        for (size_t i = 0; i < n; i++) {
            if (takes[i].emotion != e) continue;
            size_t ni = n;
            for (size_t j = 0; j < n; j++)
                if (takes[j].emotion == 0 && takes[j].sentence_id == takes[i].sentence_id) {
                    ni = j;
                    break;
                }
            if (ni == n) continue;
            const fg_edb_take *nt = &takes[ni], *et = &takes[i];
            size_t nk = fg_ebuild_time_knots(nt->phones, nt->phone_count, take_duration(nt), et->phones,
                                             et->phone_count, take_duration(et), kn, kt);
            float *P = pure + r * D;
            for (size_t f = 0; f < nt->frames; f++) {
                double tau = fg_ebuild_time_eval(kn, kt, nk, (double)f / nt->fps) * et->fps;
                if (tau < 0) tau = 0;
                if (tau > (double)(et->frames - 1)) tau = (double)(et->frames - 1);
                size_t f0 = (size_t)tau;
                if (f0 + 1 >= et->frames) f0 = et->frames >= 2 ? et->frames - 2 : 0;
                double a = et->frames >= 2 ? tau - (double)f0 : 0;
                const float *x0 = aligned[i] + f0 * D, *x1 = aligned[i] + (et->frames >= 2 ? f0 + 1 : f0) * D;
                const float *nf = aligned[ni] + f * D;
                for (size_t d = 0; d < D; d++)
                    P[f * D + d] = m.lost[d / 3] ? 0.0f : (float)((1 - a) * x0[d] + a * x1[d] - nf[d]);
            }
            if ((rc = fg_edb_put_pure(db, et->id, nt->frames, P, nt->frames * D, err, err_len))) goto done;
            r += nt->frames;
            rep->takes_used[e]++;
        }
        (void)take_of_row;
        fg_edb_model mdl;
        memset(&mdl, 0, sizeof mdl);
        double *mean = malloc(D * sizeof *mean), *basis = malloc(FG_EDB_PCA_DIMS * D * sizeof *basis), total = 0;
        mdl.mean = malloc(D * sizeof *mdl.mean);
        mdl.basis = malloc(FG_EDB_PCA_DIMS * D * sizeof *mdl.basis);
        float *coef = malloc(rows * FG_EDB_PCA_DIMS * sizeof *coef);
        if (!mean || !basis || !mdl.mean || !mdl.basis || !coef) rc = FG_ENOMEM;
        else rc = fg_pca(pure, rows, D, FG_EDB_PCA_DIMS, mean, basis, mdl.variance, &total);
        if (!rc) {
            mdl.emotion = e;
            mdl.dims = D;
            mdl.components = FG_EDB_PCA_DIMS;
            mdl.total = total;
            double sum = 0;
            for (int q = 0; q < FG_EDB_PCA_DIMS; q++) sum += mdl.variance[q];
            mdl.covered = total > 0 ? sum / total : 0;
            mdl.samples = rows;
            for (size_t d = 0; d < D; d++) mdl.mean[d] = (float)mean[d];
            /* Lost markers carry no motion: exact zeros, not LAPACK's
             * round-off, so no consumer moves them. */
            for (size_t d = 0; d < FG_EDB_PCA_DIMS * D; d++) {
                if (m.lost[(d % D) / 3]) basis[d] = 0;
                mdl.basis[d] = (float)basis[d];
            }
            for (size_t d = 0; d < D; d++)
                if (m.lost[d / 3]) mdl.mean[d] = 0;
            rc = fg_edb_put_model(db, &mdl, err, err_len);
            /* Coefficients per take: c = basis · (x − mean). */
            for (size_t row = 0; !rc && row < rows; row++)
                for (int q = 0; q < FG_EDB_PCA_DIMS; q++) {
                    double acc = 0;
                    const double *b = basis + (size_t)q * D;
                    const float *x = pure + row * D;
                    for (size_t d = 0; d < D; d++) acc += b[d] * ((double)x[d] - mean[d]);
                    coef[row * FG_EDB_PCA_DIMS + q] = (float)acc;
                }
            r = 0;
            for (size_t i = 0; !rc && i < n; i++) {
                if (takes[i].emotion != e) continue;
                size_t ni = n;
                for (size_t j = 0; j < n; j++)
                    if (takes[j].emotion == 0 && takes[j].sentence_id == takes[i].sentence_id) {
                        ni = j;
                        break;
                    }
                if (ni == n) continue;
                rc = fg_edb_put_coeffs(db, takes[i].id, takes[ni].frames, FG_EDB_PCA_DIMS, coef + r * FG_EDB_PCA_DIMS,
                                       err, err_len);
                r += takes[ni].frames;
            }
            if (!rc) rc = put_sampler_index(db, e, takes, n, coef, rows, err, err_len);
            rep->frames[e] = rows;
            rep->covered[e] = mdl.covered;
            char key[64], val[64];
            snprintf(key, sizeof key, "build.covered.%s", fg_emotion_names[e]);
            snprintf(val, sizeof val, "%.6f", mdl.covered);
            if (!rc) rc = fg_edb_set_meta(db, key, val, err, err_len);
            logf_(o, "%s: %zu takes, %zu frames, 5 PCs cover %.1f %% of the variance", fg_emotion_names[e],
                  rep->takes_used[e], rows, 100 * mdl.covered);
        } else if (rc == FG_EINTERNAL) {
            fg_eerr_set(err, err_len, "%s: PCA of '%s' failed (LAPACK)", path, fg_emotion_names[e]);
        }
        free(mean);
        free(basis);
        free(coef);
        fg_edb_model_free(&mdl);
        if (rc) goto done;
        if (o && o->progress && o->progress(o->progress_ctx, 0.5 + 0.5 * e / (FG_EMOTION_COUNT - 1.0))) {
            rc = FG_ECANCELED;
            fg_eerr_set(err, err_len, "build: cancelled");
            goto done;
        }
    }
    if (rep->skipped) logf_(o, "%zu expressive takes have no neutral take of their sentence: skipped", rep->skipped);
    {
        char val[64];
        snprintf(val, sizeof val, "%lld %zu", (long long)best_take, best_frame);
        rc = fg_edb_set_meta(db, "build.reference", val, err, err_len);
        char fp[160];
        if (!rc) rc = fg_edb_takes_fingerprint(db, fp, sizeof fp, err, err_len);
        if (!rc) rc = fg_edb_set_meta(db, "build.takes", fp, err, err_len);
    }
    /* A failed commit (a full disk) is rolled back: nothing half-built. */
    if (!rc && !(rc = fg_edb_commit(db, err, err_len))) in_tx = 0;
done:
    if (in_tx) fg_edb_rollback(db);
    free(frames_block);
    free(frames_at);
    free(aligned);
    free(pure);
    free(ref);
    free(stable);
    free(kn);
    free(kt);
    fg_edb_takes_free(takes, n);
    fg_edb_markers_free(&m);
    fg_edb_close(db);
    return rc;
}
