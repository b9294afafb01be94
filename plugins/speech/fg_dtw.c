/* fg_dtw — see fg_dtw.h. */
#define _POSIX_C_SOURCE 200809L
#include "fg_dtw.h"

#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FRAME 0.01 /* MFCC frame step, seconds */
#define NCEP 13    /* c0 (energy) is dropped: loudness differs between voices */

/* The warp may leave the diagonal by this much (frames), or by a quarter of
 * the line: pauses of a recording differ from espeak-ng's by seconds. */
#define BAND_MIN 300

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

/* MFCCs (c1..c12, mean removed) of 16 kHz audio: malloc'd frames × 12. */
static float *mfcc(const short *pcm, size_t n, size_t *frames) {
    err_set_logfp(NULL);
    cmd_ln_t *cfg = cmd_ln_init(NULL, fe_get_args(), TRUE, "-samprate", "16000", "-lowerf", "130", "-upperf", "6800",
                                "-nfilt", "25", "-transform", "dct", "-lifter", "22", "-ncep", "13", NULL);
    if (!cfg) return NULL;
    fe_t *fe = fe_init_auto_r(cfg);
    float *out = NULL;
    mfcc_t **cep = NULL;
    int32 nf = 0;
    if (fe && fe_process_utt(fe, pcm, n, &cep, &nf) >= 0 && nf > 0) {
        fe_mfcc_to_float(fe, cep, (float32 **)cep, nf);
        out = malloc((size_t)nf * (NCEP - 1) * sizeof *out);
        if (out) {
            double mean[NCEP] = {0};
            for (int32 f = 0; f < nf; f++)
                for (int c = 1; c < NCEP; c++) mean[c] += ((float32 *)cep[f])[c];
            for (int32 f = 0; f < nf; f++)
                for (int c = 1; c < NCEP; c++)
                    out[(size_t)f * (NCEP - 1) + c - 1] = (float)(((float32 *)cep[f])[c] - mean[c] / nf);
            *frames = (size_t)nf;
        }
    }
    if (cep) fe_free_2d(cep);
    if (fe) fe_free(fe);
    cmd_ln_free_r(cfg);
    return out;
}

static float dist(const float *a, const float *b) {
    float d = 0;
    for (int c = 0; c < NCEP - 1; c++) d += (a[c] - b[c]) * (a[c] - b[c]);
    return sqrtf(d);
}

/* The warp: for each synthesized frame j, the real frame it maps to
 * (mean of the path's real frames at j).  Confidence: how much closer the
 * frames the path pairs are than unrelated pairs of frames. */
static int warp(const float *R, size_t N, const float *S, size_t M, double *map, double *conf) {
    size_t B = BAND_MIN > (N > M ? N : M) / 4 ? BAND_MIN : (N > M ? N : M) / 4, W = 2 * B + 1;
    uint8_t *dir = malloc(N * W);
    float *prev = malloc(W * sizeof *prev), *cur = malloc(W * sizeof *cur);
    double *cnt = calloc(M, sizeof *cnt);
    if (!dir || !prev || !cur || !cnt) {
        free(dir);
        free(prev);
        free(cur);
        free(cnt);
        return FG_ENOMEM;
    }
    /* Row i holds j in [c(i) - B, c(i) + B], c(i) = i (M-1)/(N-1). */
    double slope = N > 1 ? (double)(M - 1) / (double)(N - 1) : 0;
    long c_prev = 0;
    double diag = 0;
    for (size_t i = 0; i < N; i++) {
        long c = lround(i * slope);
        /* Unrelated frames: i against a frame far from where it belongs. */
        diag += dist(R + i * (NCEP - 1), S + (size_t)((i * 7919 + M / 2) % M) * (NCEP - 1));
        for (size_t k = 0; k < W; k++) {
            long j = c - (long)B + (long)k;
            cur[k] = INFINITY;
            dir[i * W + k] = 0;
            if (j < 0 || j >= (long)M) continue;
            float d = dist(R + i * (NCEP - 1), S + (size_t)j * (NCEP - 1));
            if (i == 0 && j == 0) {
                cur[k] = d;
                continue;
            }
            float best = INFINITY;
            uint8_t how = 0;
            if (k > 0 && cur[k - 1] < best) {
                best = cur[k - 1];
                how = 1;
            } /* (i, j-1) */
            if (i > 0) {
                long kp = j - (c_prev - (long)B); /* (i-1, j) in the previous row */
                if (kp >= 0 && kp < (long)W && prev[kp] < best) {
                    best = prev[kp];
                    how = 2;
                }
                if (kp - 1 >= 0 && kp - 1 < (long)W && prev[kp - 1] <= best) {
                    best = prev[kp - 1];
                    how = 3;
                }
            }
            if (how) {
                cur[k] = best + d;
                dir[i * W + k] = how;
            }
        }
        float *t = prev;
        prev = cur;
        cur = t;
        c_prev = c;
    }
    /* Back from (N-1, M-1). */
    long i = (long)N - 1, j = (long)M - 1;
    double path = 0;
    size_t steps = 0;
    memset(map, 0, M * sizeof *map);
    while (i >= 0 && j >= 0) {
        long c = lround(i * slope), k = j - (c - (long)B);
        map[j] += (double)i;
        cnt[j] += 1;
        path += dist(R + (size_t)i * (NCEP - 1), S + (size_t)j * (NCEP - 1));
        steps++;
        uint8_t how = k >= 0 && k < (long)W ? dir[(size_t)i * W + (size_t)k] : 0;
        if (how == 1) j--;
        else if (how == 2) i--;
        else if (how == 3) {
            i--;
            j--;
        } else break;
    }
    for (size_t q = 0; q < M; q++) map[q] = cnt[q] ? map[q] / cnt[q] : (q ? map[q - 1] : 0);
    double mean_path = steps ? path / steps : 0, mean_diag = N ? diag / N : 1;
    *conf = mean_diag > 0 ? 1.0 - mean_path / mean_diag : 0;
    free(dir);
    free(prev);
    free(cur);
    free(cnt);
    return 0;
}

static double carry(const double *map, size_t M, double t) {
    double x = t / FRAME;
    if (x <= 0) return map[0] * FRAME;
    size_t j = (size_t)x;
    if (j + 1 >= M) return map[M - 1] * FRAME;
    double f = x - (double)j;
    return (map[j] + f * (map[j + 1] - map[j])) * FRAME;
}

int fg_dtw_align(fg_utterance *u, const short *pcm, size_t n, const fg_align_opts *o, fg_align_report *rep, char *err,
                 size_t errlen) {
    fg_utterance syn;
    char why[512];
    int rc = fg_espeak_synth(o->transcript, o->voice, 175, 50, &syn, why, sizeof why);
    if (rc != 0) return fail(err, errlen, rc, "%s: %s", o->where, why);
    short *spcm = NULL;
    size_t sn = 0, N = 0, M = 0;
    float *R = NULL, *S = NULL;
    double *map = NULL;
    if (fg_align_resample16k(syn.samples, syn.sample_count, syn.sample_rate, &spcm, &sn) != 0) goto nomem;
    R = mfcc(pcm, n, &N);
    S = mfcc(spcm, sn, &M);
    if (!R || !S) {
        rc = fail(err, errlen, FG_EINVAL, "%s: no spectral features from the audio", o->where);
        goto done;
    }
    map = malloc(M * sizeof *map);
    if (!map || warp(R, N, S, M, map, &rep->confidence) != 0) goto nomem;
    int last_word = -1;
    for (size_t i = 0; i < syn.count; i++) {
        const fg_phoneme *p = &syn.phonemes[i];
        if (p->word > last_word) last_word = p->word;
        if (fg_utterance_push(u, p->symbol, carry(map, M, p->start), carry(map, M, p->end), p->word) != 0) goto nomem;
    }
    rep->words = rep->words_found = (size_t)(last_word + 1);
    goto done;
nomem:
    rc = fail(err, errlen, FG_ENOMEM, "%s: out of memory", o->where);
done:
    free(map);
    free(R);
    free(S);
    free(spcm);
    fg_utterance_free(&syn);
    return rc;
}
