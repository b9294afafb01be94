/* fg_flite — text → phonemes + audio with Flite's built-in voices.
 *
 * Phone timings come from the Segment relation (each item's "end"); the
 * phone names are Flite's US English phoneset (ARPAbet-like, "pau" for
 * silence), mapped to IPA.  Flite's voice registration and lexicon are
 * global, so calls are serialised.
 *
 * Flite's statistical voices place their phone boundaries ahead of their
 * own audio: the boundaries come from the duration model, the sound from
 * spectral frames trained on automatically aligned speech, and the two
 * disagree by a roughly constant amount per voice (measured over 18 lines:
 * slt 10-30 ms, rms 5-15 ms, awb and the diphone kal voices 0-10 ms).  The
 * audio is what the viewer hears, so the phones are moved onto it: every
 * inner boundary is shifted by the one lag (within ±50 ms, 1 ms steps)
 * that best lines the vowels up with the audio's loudness, before the
 * phones are finished into an utterance, no phone (nor the leading pause)
 * made shorter than 20 ms by the move. */
#define _GNU_SOURCE /* dladdr */
#include "fg_flite.h"

#include <flite/flite.h>
#include <ctype.h>
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

cst_voice *register_cmu_us_kal(const char *voxdir);
cst_voice *register_cmu_us_kal16(const char *voxdir);
cst_voice *register_cmu_us_slt(const char *voxdir);
cst_voice *register_cmu_us_rms(const char *voxdir);
cst_voice *register_cmu_us_awb(const char *voxdir);

static const char *const voice_names[] = {"slt", "kal", "kal16", "rms", "awb", NULL};
static cst_voice *(*const voice_reg[])(const char *) = {register_cmu_us_slt, register_cmu_us_kal, register_cmu_us_kal16,
                                                        register_cmu_us_rms, register_cmu_us_awb};
static cst_voice *voices[5];
static int flite_ready;
static pthread_mutex_t flite_mutex = PTHREAD_MUTEX_INITIALIZER;

const char *const *fg_flite_voices(void) { return voice_names; }

/* The shared library file holding function f (by the dynamic loader). */
static void report_library_of(void (*f)(void), void (*fn)(void *ctx, const char *path), void *ctx) {
    void *any;
    Dl_info info;
    memcpy(&any, &f, sizeof any); /* ISO C has no function-to-object pointer cast */
    if (dladdr(any, &info) && info.dli_fname && info.dli_fname[0] == '/') fn(ctx, info.dli_fname);
}

int fg_flite_voice_files(const char *voice, void (*fn)(void *ctx, const char *path), void *ctx) {
    if (!voice || !*voice) voice = "slt";
    for (int i = 0; voice_names[i]; i++) {
        if (strcmp(voice_names[i], voice) != 0) continue;
        report_library_of((void (*)(void))voice_reg[i], fn, ctx); /* libflite_cmu_us_VOICE */
        report_library_of((void (*)(void))flite_init, fn, ctx);   /* libflite */
        return FG_OK;
    }
    return FG_EINVAL;
}

/* The lag (seconds, positive: the audio comes later) between the vowels
 * and the audio's RMS envelope (±10 ms), by Pearson correlation at 1 ms
 * steps within ±RETIME_MAX_MS. */
#define RETIME_MAX_MS 50
static double vowel_audio_lag(const fg_utterance *u) {
    const double step = 0.001;
    size_t n = (size_t)floor(u->duration / step);
    if (n < 4 * RETIME_MAX_MS || u->sample_rate <= 0) return 0;
    double *ind = calloc(n, sizeof *ind), *env = malloc(n * sizeof *env),
           *sq = malloc((u->sample_count + 1) * sizeof *sq);
    double lag = 0;
    if (!ind || !env || !sq) goto done;
    sq[0] = 0;
    for (size_t i = 0; i < u->sample_count; i++) sq[i + 1] = sq[i] + (double)u->samples[i] * u->samples[i];
    long half = lround(0.010 * u->sample_rate);
    for (size_t f = 0; f < n; f++) {
        long c = lround((double)f * step * u->sample_rate), lo = c - half, hi = c + half;
        if (lo < 0) lo = 0;
        if (hi > (long)u->sample_count) hi = (long)u->sample_count;
        env[f] = hi > lo ? sqrt((sq[hi] - sq[lo]) / (double)(hi - lo)) : 0;
    }
    for (size_t i = 0; i < u->count; i++) {
        const fg_phoneme *p = &u->phonemes[i];
        if (p->cls != FG_PH_VOWEL && p->cls != FG_PH_DIPHTHONG) continue;
        for (size_t f = (size_t)ceil(p->start / step); f < n && (double)f * step < p->end; f++) ind[f] = 1;
    }
    double best = -2;
    for (int k = -RETIME_MAX_MS; k <= RETIME_MAX_MS; k++) {
        /* correlation of ind[f] with env[f + k] over the frames both have */
        double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
        size_t m = 0;
        for (size_t f = k < 0 ? (size_t)-k : 0; f < n && (long)f + k < (long)n; f++) {
            double a = ind[f], b = env[f + k];
            sx += a;
            sy += b;
            sxx += a * a;
            syy += b * b;
            sxy += a * b;
            m++;
        }
        double vx = sxx - sx * sx / (double)m, vy = syy - sy * sy / (double)m;
        if (vx <= 0 || vy <= 0) continue;
        double r = (sxy - sx * sy / (double)m) / sqrt(vx * vy);
        if (r > best) {
            best = r;
            lag = k * step;
        }
    }
done:
    free(ind);
    free(env);
    free(sq);
    return lag;
}

/* Shortest a phone is made by the move (or its own length if shorter):
 * moving every boundary by one lag must not squeeze a phone, the leading
 * pause (the mouth is neutral at t = 0, paper §IV) or the last one out. */
#define RETIME_KEEP_S 0.020

void fg_flite_retime(fg_utterance *u, double d) {
    size_t n = u->count;
    if (n < 2) return;
    double *b = malloc((n + 1) * sizeof *b), *keep = malloc(n * sizeof *keep);
    if (!b || !keep) goto done;
    for (size_t i = 0; i < n; i++) {
        double len = u->phonemes[i].end - u->phonemes[i].start;
        keep[i] = len < RETIME_KEEP_S ? (len > 0 ? len : 0) : RETIME_KEEP_S;
    }
    b[0] = u->phonemes[0].start;
    b[n] = u->phonemes[n - 1].end;
    /* Forward: shifted, and each phone at least its keep after the one
     * before; backward: each at least its keep before the end.  Both hold
     * after the two passes (the keeps sum to no more than the span). */
    for (size_t i = 1; i < n; i++) {
        double x = u->phonemes[i].start + d, lo = b[i - 1] + keep[i - 1];
        b[i] = x < lo ? lo : x;
    }
    for (size_t i = n - 1; i >= 1; i--) {
        double hi = b[i + 1] - keep[i];
        if (b[i] > hi) b[i] = hi;
    }
    for (size_t i = 0; i < n; i++) {
        u->phonemes[i].start = b[i];
        u->phonemes[i].end = b[i + 1];
    }
done:
    free(b);
    free(keep);
}

int fg_flite_synth(const char *text, const char *voice, fg_utterance *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    const char *p = text;
    while (p && *p && isspace((unsigned char)*p)) p++;
    if (!p || !*p) {
        snprintf(err, errlen, "flite: text is empty: give the line to speak");
        return FG_EINVAL;
    }
    if (strlen(text) > FG_SPEECH_MAX_TEXT) {
        snprintf(err, errlen, "flite: text is %zu bytes long; the limit is %d: split it into several lines",
                 strlen(text), FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    if (!voice || !*voice) voice = "slt";
    int vi = -1;
    for (int i = 0; voice_names[i]; i++)
        if (strcmp(voice_names[i], voice) == 0) vi = i;
    if (vi < 0) {
        snprintf(err, errlen, "flite: unknown voice \"%s\" (voices: slt, kal, kal16, rms, awb)", voice);
        return FG_EINVAL;
    }
    int rc = FG_OK;
    pthread_mutex_lock(&flite_mutex);
    if (!flite_ready) {
        flite_init();
        flite_ready = 1;
    }
    if (!voices[vi]) voices[vi] = voice_reg[vi](NULL);
    /* Flite's voices draw excitation noise from rand(): reseed so the same
     * text gives the same samples (plugins must not rely on rand()). */
    srand(1);
    cst_utterance *u = voices[vi] ? flite_synth_text(text, voices[vi]) : NULL;
    cst_wave *w = u ? utt_wave(u) : NULL;
    if (!w) {
        snprintf(err, errlen, "flite: synthesis failed with voice \"%s\"", voice);
        rc = FG_EINTERNAL;
        goto unlock;
    }
    int sr = cst_wave_sample_rate(w), n = cst_wave_num_samples(w), ch = cst_wave_num_channels(w);
    if (sr <= 0 || n < 0 || ch < 1) {
        snprintf(err, errlen, "flite: synthesis gave no audio");
        rc = FG_EINTERNAL;
        goto unlock;
    }
    out->sample_rate = sr;
    out->sample_count = (size_t)n;
    out->samples = malloc(((size_t)n + 1) * sizeof *out->samples);
    if (!out->samples) {
        rc = FG_ENOMEM;
        snprintf(err, errlen, "flite: out of memory");
        goto unlock;
    }
    for (int i = 0; i < n; i++) {
        float acc = 0;
        for (int c = 0; c < ch; c++) acc += w->samples[(size_t)i * (size_t)ch + (size_t)c];
        out->samples[i] = acc / (32768.0f * (float)ch);
    }
    double t = 0;
    int word = -1, spoken = 0;
    const cst_item *last_word = NULL;
    for (cst_item *s = relation_head(utt_relation(u, "Segment")); s; s = item_next(s)) {
        const char *name = item_feat_string(s, "name");
        double end = item_feat_float(s, "end");
        const char *ipa = strcmp(name, "pau") == 0 ? "" : fg_ipa_from_arpabet(name, 1);
        const cst_item *wi = path_to_item(s, "R:SylStructure.parent.parent");
        if (wi && wi != last_word) {
            word++;
            last_word = wi;
        }
        if (!ipa) ipa = name; /* unknown: kept, drawn as DD by fg_ipa */
        if (end < t) end = t;
        if (fg_utterance_push(out, ipa, t, end, word < 0 ? 0 : word) != 0) {
            rc = FG_ENOMEM;
            snprintf(err, errlen, "flite: out of memory");
            goto unlock;
        }
        if (*ipa) spoken = 1;
        t = end;
    }
    if (!spoken) {
        snprintf(err, errlen, "flite: the text has nothing to speak (no phonemes)");
        rc = FG_EINVAL;
    }
unlock:
    if (u) delete_utterance(u);
    pthread_mutex_unlock(&flite_mutex);
    if (rc == FG_OK) {
        double T = (double)out->sample_count / out->sample_rate;
        /* Flite's last "end" can pass the wave by a few samples. */
        for (size_t i = 0; i < out->count; i++) {
            if (out->phonemes[i].start > T) out->phonemes[i].start = T;
            if (out->phonemes[i].end > T) out->phonemes[i].end = T;
        }
        snprintf(out->language, sizeof out->language, "en-us");
        /* Flite's own phones are moved, then made an utterance: pauses the
         * move leaves side by side are merged, the ends padded. */
        out->duration = T;
        fg_flite_retime(out, vowel_audio_lag(out));
        rc = fg_utterance_finish(out, T, "flite", err, errlen);
    }
    if (rc != FG_OK) fg_utterance_free(out);
    return rc;
}
