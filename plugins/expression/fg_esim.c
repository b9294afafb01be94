#define _POSIX_C_SOURCE 200809L /* strdup */
#include "fg_esim.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_au.h"
#include "fg_capture_layout.h"
#include "fg_edb.h"
#include "fg_speech.h"
#include "fg_visemes.h"
#include "fg_vocab.h"

const int fg_esim_rates[FG_EMOTION_COUNT] = {165, 175, 135, 195, 185, 190, 155};
static const char *const voice = "en-us";

void fg_esim_defaults(fg_esim_opts *o) {
    memset(o, 0, sizeof *o);
    o->sentences = 40;
    o->seed = 1;
    o->timing = FG_ESIM_TIMING_RATE;
    o->noise_mm = 0.1;
    o->fps = 100;
}

static double gauss(fg_rng *r) {
    double u = fg_rng_uniform(r), v = fg_rng_uniform(r);
    return sqrt(-2.0 * log(1.0 - u)) * cos(6.283185307179586 * v);
}

/* A smooth signal in [-1, 1]: three sinusoids with seeded frequencies. */
typedef struct smooth {
    double f[3], ph[3];
} smooth;
static void smooth_init(smooth *s, fg_rng *r, double fmin, double fmax) {
    for (int k = 0; k < 3; k++) {
        s->f[k] = fmin + (fmax - fmin) * fg_rng_uniform(r);
        s->ph[k] = 6.283185307179586 * fg_rng_uniform(r);
    }
}
static double smooth_at(const smooth *s, double t) {
    double v = 0;
    for (int k = 0; k < 3; k++) v += sin(6.283185307179586 * s->f[k] * t + s->ph[k]);
    return v / 3;
}

static void rot_xyz(double ax, double ay, double az, double R[9]) {
    double cx = cos(ax), sx = sin(ax), cy = cos(ay), sy = sin(ay), cz = cos(az), sz = sin(az);
    /* R = Rz · Ry · Rx */
    R[0] = cz * cy;
    R[1] = cz * sy * sx - sz * cx;
    R[2] = cz * sy * cx + sz * sx;
    R[3] = sz * cy;
    R[4] = sz * sy * sx + cz * cx;
    R[5] = sz * sy * cx - cz * sx;
    R[6] = -sy;
    R[7] = cy * sx;
    R[8] = cy * cx;
}

void fg_esim_head(uint64_t take_seed, double t, double R[9], double tr[3]) {
    fg_rng r;
    fg_rng_seed(&r, take_seed ^ 0x5bd1e995ull);
    smooth s[6];
    for (int k = 0; k < 6; k++) smooth_init(&s[k], &r, 0.1, 0.6);
    const double deg = 3.141592653589793 / 180;
    /* Nodding (pitch about x), turning (yaw about y), tilting (roll). */
    double ax = 2.5 * deg * smooth_at(&s[0], t), ay = 3.0 * deg * smooth_at(&s[1], t),
           az = 1.5 * deg * smooth_at(&s[2], t);
    double Rl[9];
    rot_xyz(ax, ay, az, Rl);
    /* Rotation about the neck pivot, plus a small drift. */
    static const double pivot[3] = {0, -90, -40};
    double drift[3] = {3 * smooth_at(&s[3], t), 2 * smooth_at(&s[4], t), 3 * smooth_at(&s[5], t)};
    for (int i = 0; i < 9; i++) R[i] = Rl[i];
    for (int i = 0; i < 3; i++)
        tr[i] = pivot[i] - (R[3 * i] * pivot[0] + R[3 * i + 1] * pivot[1] + R[3 * i + 2] * pivot[2]) + drift[i];
}

/* Phonemes of the vocabulary, found with one TTS call per batch of words
 * ("the, thought, beige, ...": each word is its own phrase, spoken in
 * citation form as when alone, and the TTS numbers them), so the sentence
 * selection does not start a synthesis per word. */
typedef struct word_table {
    size_t n;
    const char **word;
    char (**syms)[24];
    size_t *count;
} word_table;

static void word_table_free(word_table *t) {
    for (size_t i = 0; i < t->n; i++) free(t->syms ? t->syms[i] : NULL);
    free(t->word);
    free(t->syms);
    free(t->count);
    memset(t, 0, sizeof *t);
}

static int word_table_fill(word_table *t) {
    memset(t, 0, sizeof *t);
    enum { MAXW = 2048 };
    t->word = calloc(MAXW, sizeof *t->word);
    t->syms = calloc(MAXW, sizeof *t->syms);
    t->count = calloc(MAXW, sizeof *t->count);
    if (!t->word || !t->syms || !t->count) return FG_ENOMEM;
    t->n = fg_vocab_words(t->word, MAXW);
    if (t->n > MAXW) t->n = 0; /* cannot happen with the built-in lists: phonemize per word */
    enum { BATCH = 64 };
    for (size_t b = 0; b < t->n; b += BATCH) {
        size_t m = t->n - b < BATCH ? t->n - b : BATCH;
        char text[BATCH * 24];
        text[0] = 0;
        for (size_t i = 0; i < m; i++) {
            if (i) strcat(text, ", ");
            strncat(text, t->word[b + i], 20);
        }
        fg_utterance u;
        char msg[256];
        memset(&u, 0, sizeof u);
        if (fg_espeak_synth(text, voice, fg_esim_rates[0], 50, &u, msg, sizeof msg)) continue; /* per word later */
        int max_word = -1;
        for (size_t p = 0; p < u.count; p++)
            if (u.phonemes[p].word > max_word) max_word = u.phonemes[p].word;
        if (max_word + 1 == (int)m) {
            for (size_t p = 0; p < u.count; p++) {
                int w = u.phonemes[p].word;
                if (u.phonemes[p].cls == FG_PH_PAUSE || w < 0) continue;
                size_t i = b + (size_t)w;
                char(*g)[24] = realloc(t->syms[i], (t->count[i] + 1) * sizeof *g);
                if (!g) {
                    fg_utterance_free(&u);
                    return FG_ENOMEM;
                }
                t->syms[i] = g;
                snprintf(g[t->count[i]++], 24, "%s", u.phonemes[p].symbol);
            }
        }
        fg_utterance_free(&u);
    }
    return FG_OK;
}

/* Phonemize one word: from the table, else through the TTS on its own. */
static int phonemize_word(void *ctx, const char *word, char (**syms)[24], size_t *n, char *err, size_t err_len) {
    const word_table *t = ctx;
    for (size_t i = 0; t && i < t->n; i++)
        if (t->count[i] && strcmp(t->word[i], word) == 0) {
            *syms = malloc((t->count[i] + 1) * sizeof **syms);
            if (!*syms) return FG_ENOMEM;
            memcpy(*syms, t->syms[i], t->count[i] * sizeof **syms);
            *n = t->count[i];
            return FG_OK;
        }
    fg_utterance u;
    char msg[256];
    memset(&u, 0, sizeof u);
    int rc = fg_espeak_synth(word, voice, fg_esim_rates[0], 50, &u, msg, sizeof msg);
    if (rc) {
        fg_eerr_set(err, err_len, "phonemizing '%s': %s", word, msg);
        return rc;
    }
    *syms = calloc(u.count + 1, sizeof **syms);
    *n = 0;
    if (!*syms) {
        fg_utterance_free(&u);
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < u.count; i++)
        if (u.phonemes[i].cls != FG_PH_PAUSE) snprintf((*syms)[(*n)++], 24, "%s", u.phonemes[i].symbol);
    fg_utterance_free(&u);
    return FG_OK;
}

/* α of an utterance at `fps` from t = 0 for `frames` frames. */
static int speech_alpha(const fg_utterance *u, const fg_viseme_model *vm, double fps, size_t frames, float *alpha) {
    fg_viseme_knot *k = malloc(FG_VISEME_KNOTS_MAX(u->count) * sizeof *k);
    if (!k) return FG_ENOMEM;
    size_t nk = fg_viseme_knots(u->phonemes, u->count, u->duration, vm, k);
    int rc = fg_viseme_spline_eval(k, nk, vm, fps, frames, alpha) ? FG_EINTERNAL : FG_OK;
    free(k);
    return rc;
}

/* g(u) = u + a·sin(2πku)/(2πk): monotone for |a| < 1, g(0) = 0, g(1) = 1. */
static double warp_g(double u, double a, int k) {
    double w = 6.283185307179586 * k;
    return u + a * sin(w * u) / w;
}
static double warp_g_inv(double v, double a, int k) {
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; i++) {
        double mid = (lo + hi) / 2;
        if (warp_g(mid, a, k) < v) lo = mid;
        else hi = mid;
    }
    return (lo + hi) / 2;
}

typedef struct sim_ctx {
    const fg_esim_opts *o;
    fg_edb *db;
    fg_edb_markers m;
    fg_viseme_model vm;
    float *fields; /* FG_AU_CHANNELS × K × 3 */
    size_t K;
} sim_ctx;

/* Record one take of sentence `s` in emotion `e`. */
static int record_take(sim_ctx *c, int64_t sentence_id, size_t s, int e, fg_utterance *spoken,
                       const fg_utterance *neutral, const float *neutral_alpha_fine, size_t fine_n, char *err,
                       size_t err_len) {
    const fg_esim_opts *o = c->o;
    size_t K = c->K, D = 3 * K;
    uint64_t take_seed = o->seed * 0x9E3779B97F4A7C15ull ^ ((uint64_t)s * 7 + (uint64_t)e + 1) * 0xBF58476D1CE4E5B9ull;
    fg_rng r;
    fg_rng_seed(&r, take_seed);
    fg_utterance u;
    memset(&u, 0, sizeof u);
    int rc = FG_OK;
    float *alpha = NULL, *raw = NULL, *au = NULL, *head = NULL;
    double *tmap = NULL;
    fg_edb_take take;
    memset(&take, 0, sizeof take);
    double T0 = neutral->duration, T;
    double wa = 0;
    int wk = 1;
    if (o->timing == FG_ESIM_TIMING_WARP && e != 0) {
        T = T0 * fg_esim_rates[0] / fg_esim_rates[e];
        wa = 0.6 * (fg_rng_uniform(&r) - 0.5);
        wk = 1 + (int)fg_rng_below(&r, 3);
    } else if (e != 0) {
        u = *spoken; /* the take's own synthesis: owned from here */
        memset(spoken, 0, sizeof *spoken);
        T = u.duration;
    } else {
        T = T0;
    }
    size_t F = (size_t)floor(T * o->fps) + 1;
    alpha = malloc(F * FG_VISEME_PARAMS * sizeof *alpha);
    raw = malloc(F * D * sizeof *raw);
    au = calloc(F * FG_AU_CHANNELS, sizeof *au);
    head = malloc(F * 12 * sizeof *head);
    tmap = malloc(F * sizeof *tmap);
    take.phones = calloc((u.count ? u.count : neutral->count) + 1, sizeof *take.phones);
    if (!alpha || !raw || !au || !head || !tmap || !take.phones) {
        rc = FG_ENOMEM;
        goto done;
    }
    /* Speech timing and motion. */
    if (o->timing == FG_ESIM_TIMING_WARP && e != 0) {
        /* Neutral time of take time τ: m(τ) = T0·g(τ/T). */
        for (size_t f = 0; f < F; f++) {
            double tau = f / o->fps, tn = T0 * warp_g(tau / T < 1 ? tau / T : 1, wa, wk);
            tmap[f] = tn;
            double x = tn * 1000.0;
            size_t i0 = (size_t)x;
            if (i0 >= fine_n - 1) i0 = fine_n - 2;
            double fr = x - (double)i0;
            for (int j = 0; j < FG_VISEME_PARAMS; j++)
                alpha[f * FG_VISEME_PARAMS + j] = (float)((1 - fr) * neutral_alpha_fine[i0 * FG_VISEME_PARAMS + j] +
                                                          fr * neutral_alpha_fine[(i0 + 1) * FG_VISEME_PARAMS + j]);
        }
        take.phone_count = neutral->count;
        for (size_t p = 0; p < neutral->count; p++) {
            const fg_phoneme *ph = &neutral->phonemes[p];
            snprintf(take.phones[p].symbol, sizeof take.phones[p].symbol, "%s", ph->symbol);
            take.phones[p].start = p == 0 ? 0 : T * warp_g_inv(ph->start / T0, wa, wk);
            take.phones[p].end = p + 1 == neutral->count ? T : T * warp_g_inv(ph->end / T0, wa, wk);
            take.phones[p].cls = ph->cls;
        }
        for (size_t p = 1; p < take.phone_count; p++) take.phones[p].start = take.phones[p - 1].end;
    } else {
        const fg_utterance *src = e == 0 ? neutral : &u;
        rc = speech_alpha(src, &c->vm, o->fps, F, alpha);
        if (rc) {
            fg_eerr_set(err, err_len, "sentence %zu: viseme spline failed", s + 1);
            goto done;
        }
        take.phone_count = src->count;
        for (size_t p = 0; p < src->count; p++) {
            snprintf(take.phones[p].symbol, sizeof take.phones[p].symbol, "%s", src->phonemes[p].symbol);
            take.phones[p].start = src->phonemes[p].start;
            take.phones[p].end = src->phonemes[p].end;
            take.phones[p].cls = src->phonemes[p].cls;
        }
        /* Truth for rate timing: proportional (the build's phoneme map is finer). */
        for (size_t f = 0; f < F; f++) tmap[f] = (f / o->fps) * T0 / T;
    }
    /* Emotion intensity: smooth, slightly asymmetric; each AU also drifts
     * on its own a little (a face is not one slider). */
    float proto[FG_AU_COUNT];
    fg_au_prototype(e, proto);
    smooth s1, s2, sj[FG_AU_COUNT];
    smooth_init(&s1, &r, 0.1, 0.5);
    smooth_init(&s2, &r, 0.1, 0.4);
    for (int j = 0; j < FG_AU_COUNT; j++) smooth_init(&sj[j], &r, 0.15, 0.7);
    /* A capture actress performs each emotion clearly: every take near
     * its apex (85-100 %), swelling and easing with the phrasing between
     * about 60 % and 100 % of that; the AUs drift a little on their own. */
    double base = 0.85 + 0.15 * fg_rng_uniform(&r), asym = 0.24 * (fg_rng_uniform(&r) - 0.5);
    for (size_t f = 0; f < F; f++) {
        double t = f / o->fps, I = base * (0.8 + 0.2 * smooth_at(&s1, t)), a = asym + 0.04 * smooth_at(&s2, t);
        for (int j = 0; j < FG_AU_COUNT; j++) {
            double Ij = I * (1 + 0.15 * smooth_at(&sj[j], t));
            au[f * FG_AU_CHANNELS + 2 * j] = (float)(proto[j] * Ij * (1 + a));
            au[f * FG_AU_CHANNELS + 2 * j + 1] = (float)(proto[j] * Ij * (1 - a));
        }
    }
    /* Compose: rest + speech + expression, moved by the head, plus noise. */
    float *face = malloc(D * sizeof *face);
    if (!face) {
        rc = FG_ENOMEM;
        goto done;
    }
    for (size_t f = 0; f < F; f++) {
        for (size_t d = 0; d < D; d++) {
            double v = c->m.pos[d] + c->vm.mean[d];
            for (int j = 0; j < FG_VISEME_PARAMS; j++) v += alpha[f * FG_VISEME_PARAMS + j] * c->vm.basis[j * D + d];
            face[d] = (float)v;
        }
        const float *a = au + f * FG_AU_CHANNELS;
        for (int ch = 0; ch < FG_AU_CHANNELS; ch++) {
            if (a[ch] == 0) continue;
            const float *fl = c->fields + (size_t)ch * D;
            for (size_t d = 0; d < D; d++) face[d] += a[ch] * fl[d];
        }
        double R[9], tr[3];
        fg_esim_head(take_seed, f / o->fps, R, tr);
        for (int i = 0; i < 9; i++) head[f * 12 + i] = (float)R[i];
        for (int i = 0; i < 3; i++) head[f * 12 + 9 + i] = (float)tr[i];
        for (size_t k = 0; k < K; k++) {
            float *out = raw + f * D + 3 * k;
            if (c->m.lost[k]) {
                out[0] = out[1] = out[2] = NAN;
                continue;
            }
            const float *p = face + 3 * k;
            for (int i = 0; i < 3; i++)
                out[i] = (float)(R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2] + tr[i] +
                                 o->noise_mm * gauss(&r));
        }
    }
    free(face);
    take.emotion = e;
    take.sentence_id = sentence_id;
    take.fps = o->fps;
    take.frames = F;
    take.markers = K;
    snprintf(take.source, sizeof take.source, "simulated:%s:%zu", fg_emotion_names[e], s + 1);
    rc = fg_edb_put_take(c->db, &take, raw, err, err_len);
    if (!rc) rc = fg_edb_put_truth(c->db, take.id, F, tmap, au, FG_AU_CHANNELS, head, err, err_len);
done:
    fg_utterance_free(&u);
    free(take.phones);
    free(alpha);
    free(raw);
    free(au);
    free(head);
    free(tmap);
    return rc;
}

/* The utterances of one sentence in every emotion's speaking rate,
 * synthesized by two threads (each TTS call is its own process, so they
 * run side by side and results do not depend on the split). */
typedef struct synth_job {
    const char *text;
    int want[FG_EMOTION_COUNT];
    fg_utterance u[FG_EMOTION_COUNT];
    int rc[FG_EMOTION_COUNT];
    char msg[FG_EMOTION_COUNT][256];
    int first;
} synth_job;

static void *synth_worker(void *arg) {
    synth_job *j = arg;
    for (int e = j->first; e < FG_EMOTION_COUNT; e += 2)
        if (j->want[e]) j->rc[e] = fg_espeak_synth(j->text, voice, fg_esim_rates[e], 50, &j->u[e], j->msg[e], 256);
    return NULL;
}

/* Each TTS call forks.  glibc's malloc is fork-safe while another thread
 * allocates; AddressSanitizer's allocator is not (a child forked while the
 * other thread holds its lock hangs), so sanitizer builds use one thread. */
#if defined(__SANITIZE_ADDRESS__)
#define SYNTH_THREADS 1
#else
#define SYNTH_THREADS 2
#endif

static void synth_sentence(synth_job *j) {
    memset(j->u, 0, sizeof j->u);
    memset(j->rc, 0, sizeof j->rc);
    pthread_t th;
    j->first = 1; /* the second thread takes the odd emotions */
    int threaded = SYNTH_THREADS > 1 && pthread_create(&th, NULL, synth_worker, j) == 0;
    for (int e = 0; e < FG_EMOTION_COUNT; e += threaded ? 2 : 1)
        if (j->want[e]) j->rc[e] = fg_espeak_synth(j->text, voice, fg_esim_rates[e], 50, &j->u[e], j->msg[e], 256);
    if (threaded) pthread_join(th, NULL);
}

int fg_esim_run(const char *path, const fg_esim_opts *o, char *err, size_t err_len) {
    sim_ctx c;
    memset(&c, 0, sizeof c);
    c.o = o;
    char **sentences = NULL;
    float *fine = NULL;
    int rc;
    char msg[256];
    if (o->sentences < 1 || o->sentences > 100000 || !(o->fps >= 10 && o->fps <= 1000) ||
        !(o->noise_mm >= 0 && o->noise_mm <= 10)) {
        fg_eerr_set(err, err_len, "simulate: --sentences must be 1..100000, fps 10..1000, noise 0..10 mm");
        return FG_EINVAL;
    }
    /* Keeps espeak-ng's voice list in this process, so that each of the
     * many syntheses below loads the voice from its file instead of
     * reading every voice file to find it. */
    if ((rc = fg_espeak_voice_known(voice, NULL, msg, sizeof msg))) {
        fg_eerr_set(err, err_len, "simulate: %s", msg);
        return rc;
    }
    c.K = FG_CAPTURE_MARKER_COUNT;
    if ((rc = fg_edb_markers_alloc(&c.m, c.K))) return rc;
    const fg_capture_marker *lay = fg_capture_layout();
    for (size_t k = 0; k < c.K; k++) {
        snprintf(c.m.names[k], sizeof c.m.names[k], "%s", lay[k].name);
        c.m.groups[k] = (uint8_t)lay[k].group;
        c.m.lost[k] = (uint8_t)lay[k].lost;
        memcpy(c.m.pos + 3 * k, lay[k].pos, 3 * sizeof(float));
    }
    if (fg_viseme_model_default(&c.vm, msg, sizeof msg)) {
        fg_eerr_set(err, err_len, "viseme model: %s", msg);
        fg_edb_markers_free(&c.m);
        return FG_EINTERNAL;
    }
    c.fields = malloc((size_t)FG_AU_CHANNELS * c.K * 3 * sizeof *c.fields);
    if (!c.fields) {
        rc = FG_ENOMEM;
        goto done;
    }
    fg_au_fields(c.m.pos, c.m.groups, c.m.lost, c.K, c.fields);
    size_t cov[2];
    word_table words;
    if ((rc = word_table_fill(&words))) {
        word_table_free(&words);
        goto done;
    }
    rc = fg_vocab_select(o->sentences, o->seed, phonemize_word, &words, &sentences, cov, err, err_len);
    word_table_free(&words);
    if (rc) goto done;
    if (o->log) {
        snprintf(msg, sizeof msg, "%zu sentences cover %zu phonemes and %zu diphones", o->sentences, cov[0], cov[1]);
        o->log(o->progress_ctx, msg);
    }
    if ((rc = fg_edb_create(path, &c.db, err, err_len))) goto done;
    char buf[64];
    if ((rc = fg_edb_begin(c.db, err, err_len))) goto done;
    snprintf(buf, sizeof buf, "%g", o->fps);
    rc = fg_edb_set_meta(c.db, "fps", buf, err, err_len);
    snprintf(buf, sizeof buf, "%llu", (unsigned long long)o->seed);
    if (!rc) rc = fg_edb_set_meta(c.db, "sim.seed", buf, err, err_len);
    if (!rc) rc = fg_edb_set_meta(c.db, "source", "simulated", err, err_len);
    if (!rc) rc = fg_edb_set_meta(c.db, "sim.timing", o->timing == FG_ESIM_TIMING_WARP ? "warp" : "rate", err, err_len);
    snprintf(buf, sizeof buf, "%g", o->noise_mm);
    if (!rc) rc = fg_edb_set_meta(c.db, "sim.noise_mm", buf, err, err_len);
    snprintf(buf, sizeof buf, "%zu %zu", cov[0], cov[1]);
    if (!rc) rc = fg_edb_set_meta(c.db, "sim.coverage", buf, err, err_len);
    if (!rc) rc = fg_edb_put_markers(c.db, &c.m, err, err_len);
    if (rc) goto done;
    for (size_t s = 0; s < o->sentences; s++) {
        synth_job job;
        memset(&job, 0, sizeof job);
        job.text = sentences[s];
        for (int e = 0; e < FG_EMOTION_COUNT; e++)
            job.want[e] = e == 0 || (o->timing == FG_ESIM_TIMING_RATE && (!o->emotions || (o->emotions & (1u << e))));
        synth_sentence(&job);
        for (int e = 0; e < FG_EMOTION_COUNT && !rc; e++)
            if (job.want[e] && job.rc[e]) {
                rc = job.rc[e];
                fg_eerr_set(err, err_len, "sentence %zu (%s): %s", s + 1, fg_emotion_names[e], job.msg[e]);
            }
        fg_utterance u0 = job.u[0];
        memset(&job.u[0], 0, sizeof job.u[0]);
        if (rc) {
            for (int e = 0; e < FG_EMOTION_COUNT; e++) fg_utterance_free(&job.u[e]);
            fg_utterance_free(&u0);
            goto done;
        }
        /* The neutral α on a fine grid, for warped takes. */
        size_t fine_n = (size_t)ceil(u0.duration * 1000.0) + 2;
        free(fine);
        fine = malloc(fine_n * FG_VISEME_PARAMS * sizeof *fine);
        if (!fine || speech_alpha(&u0, &c.vm, 1000.0, fine_n, fine)) {
            for (int e = 0; e < FG_EMOTION_COUNT; e++) fg_utterance_free(&job.u[e]);
            fg_utterance_free(&u0);
            rc = fine ? FG_EINTERNAL : FG_ENOMEM;
            goto done;
        }
        char *phs = malloc(u0.count * 25 + 1);
        if (!phs) {
            for (int e = 0; e < FG_EMOTION_COUNT; e++) fg_utterance_free(&job.u[e]);
            fg_utterance_free(&u0);
            rc = FG_ENOMEM;
            goto done;
        }
        phs[0] = 0;
        for (size_t p = 0; p < u0.count; p++) {
            if (u0.phonemes[p].cls == FG_PH_PAUSE) continue;
            if (phs[0]) strcat(phs, " ");
            strncat(phs, u0.phonemes[p].symbol, 24);
        }
        int64_t sid;
        rc = fg_edb_put_sentence(c.db, sentences[s], phs, &sid, err, err_len);
        free(phs);
        for (int e = 0; !rc && e < FG_EMOTION_COUNT; e++) {
            if (o->emotions && !(o->emotions & (1u << e)) && e != 0) continue;
            rc = record_take(&c, sid, s, e, &job.u[e], &u0, fine, fine_n, err, err_len);
        }
        for (int e = 0; e < FG_EMOTION_COUNT; e++) fg_utterance_free(&job.u[e]);
        fg_utterance_free(&u0);
        if (rc) goto done;
        if ((s + 1) % 25 == 0 && s + 1 < o->sentences) {
            if ((rc = fg_edb_commit(c.db, err, err_len)) || (rc = fg_edb_begin(c.db, err, err_len))) goto done;
        }
        if (o->progress && o->progress(o->progress_ctx, (double)(s + 1) / (double)o->sentences)) {
            rc = FG_ECANCELED;
            fg_eerr_set(err, err_len, "simulate: cancelled");
            goto done;
        }
    }
    rc = fg_edb_commit(c.db, err, err_len);
done:
    if (rc && c.db) fg_edb_rollback(c.db);
    fg_edb_close(c.db);
    if (rc && c.db) remove(path);
    fg_vocab_free(sentences, o->sentences);
    free(fine);
    free(c.fields);
    fg_viseme_model_free(&c.vm);
    fg_edb_markers_free(&c.m);
    return rc;
}
