/* Alignment of recordings (fg_aligner): espeak-ng and Flite lines written to
 * WAV, aligned from their audio and transcript (and from the audio alone),
 * against the engines' own phoneme times; German and Spanish through DTW;
 * the Debian PocketSphinx test recordings, clean and with noise at 10 dB
 * SNR; errors.
 *
 * usage: test_speech_align TEST WORK_DIR [args] */
#define _POSIX_C_SOURCE 200809L
#include "fg_aligner.h"
#include "fg_check.h"
#include "fg_flite.h"
#include "fg_recorded.h"
#include "fg_sphinx.h"

#include <math.h>
#include <sndfile.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>

static const char *work_dir;

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static const char *path_in(const char *name) {
    static char buf[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", work_dir, name);
    return buf[k];
}

static int write_wav(const char *path, const float *x, size_t n, int rate) {
    SF_INFO info = {0};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE *f = sf_open(path, SFM_WRITE, &info);
    if (!f) return -1;
    sf_count_t w = sf_writef_float(f, x, (sf_count_t)n);
    sf_close(f);
    return w == (sf_count_t)n ? 0 : -1;
}

/* The recording as a node reads it: written to WAV, read back. */
static int load_as_recording(const fg_utterance *truth, const char *name, fg_utterance *u) {
    memset(u, 0, sizeof *u);
    if (write_wav(path_in(name), truth->samples, truth->sample_count, truth->sample_rate) != 0) return -1;
    char err[512];
    if (fg_audio_read(path_in(name), u, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    return 0;
}

/* Phone identity for matching truth and alignment: the viseme (a truth
 * from espeak-ng says ɐ where the CMU dictionary says AH: both E/AA). */
static int key_of(const char *sym) {
    fg_ipa_info info;
    fg_ipa_classify(sym, &info);
    if (info.cls == FG_PH_PAUSE) return -1;
    if (info.cls == FG_PH_H) return 100;
    return info.viseme[0];
}

/* Boundary errors: the two phone sequences (pauses left out) matched by
 * edit distance on keys; for each matched pair whose predecessors also
 * matched, |start - start|.  Returns the count written to e. */
static double signed_sum; /* aligned - truth, over all boundaries measured */
static size_t signed_n;

static size_t boundary_errors(const fg_utterance *t, const fg_utterance *a, double *e, size_t cap) {
    size_t n = 0, m = 0;
    const fg_phoneme **T = malloc(t->count * sizeof *T), **A = malloc(a->count * sizeof *A);
    for (size_t i = 0; i < t->count; i++)
        if (t->phonemes[i].cls != FG_PH_PAUSE) T[n++] = &t->phonemes[i];
    for (size_t i = 0; i < a->count; i++)
        if (a->phonemes[i].cls != FG_PH_PAUSE) A[m++] = &a->phonemes[i];
    int *D = malloc((n + 1) * (m + 1) * sizeof *D);
#define AT(i, j) D[(i) * (m + 1) + (j)]
    for (size_t i = 0; i <= n; i++) AT(i, 0) = (int)i;
    for (size_t j = 0; j <= m; j++) AT(0, j) = (int)j;
    for (size_t i = 1; i <= n; i++)
        for (size_t j = 1; j <= m; j++) {
            int sub = AT(i - 1, j - 1) + (key_of(T[i - 1]->symbol) != key_of(A[j - 1]->symbol));
            int del = AT(i - 1, j) + 1, ins = AT(i, j - 1) + 1;
            AT(i, j) = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
        }
    size_t k = 0, i = n, j = m;
    int next_matched = 0;
    while (i > 0 && j > 0) {
        int same = key_of(T[i - 1]->symbol) == key_of(A[j - 1]->symbol);
        if (AT(i, j) == AT(i - 1, j - 1) + !same) {
            /* The boundary at a phone's start, when the phone before it in
             * both sequences matched too (or it is the line's first). */
            if (same && k < cap) {
                int prev_same = i > 1 && j > 1 && key_of(T[i - 2]->symbol) == key_of(A[j - 2]->symbol);
                if (prev_same || (i == 1 && j == 1)) {
                    e[k++] = fabs(T[i - 1]->start - A[j - 1]->start);
                    signed_sum += A[j - 1]->start - T[i - 1]->start;
                    signed_n++;
                }
            }
            i--;
            j--;
        } else if (AT(i, j) == AT(i - 1, j) + 1) i--;
        else j--;
        (void)next_matched;
    }
#undef AT
    free(D);
    free(T);
    free(A);
    return k;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double quantile(double *v, size_t n, double q) {
    if (n == 0) return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return v[i];
}

static void dump(const fg_utterance *u) {
    for (size_t i = 0; i < u->count; i++)
        printf("  %-5s %.3f %.3f w%d\n", u->phonemes[i].symbol, u->phonemes[i].start, u->phonemes[i].end,
               u->phonemes[i].word);
}

/* Deterministic white noise at `snr_db` below the signal's power. */
static void add_noise(fg_utterance *u, double snr_db) {
    double p = 0;
    for (size_t i = 0; i < u->sample_count; i++) p += (double)u->samples[i] * u->samples[i];
    p /= (double)u->sample_count;
    double sigma = sqrt(p / pow(10, snr_db / 10));
    uint64_t x = 88172645463325252ull;
    for (size_t i = 0; i < u->sample_count; i++) {
        double g = 0; /* sum of 12 uniforms - 6: close to a unit normal */
        for (int k = 0; k < 12; k++) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            g += (double)(x >> 11) / 9007199254740992.0;
        }
        u->samples[i] += (float)(sigma * (g - 6));
    }
}

typedef struct line {
    int flite;
    const char *voice;
    int rate;
    const char *text;
} line;

static const line english[] = {
    {0, "en-us", 175, "Papa bought a mop, and the boy is home."},
    {0, "en-us", 130, "The north wind and the sun were disputing which was the stronger."},
    {0, "en-us", 230, "When a traveler came along wrapped in a warm cloak, they agreed on a test."},
    {0, "en", 175, "Bring me six apples and a big basket of bread from the market."},
    {0, "en-us+f3", 160, "My mother made a map of the blue mountains by the bay."},
    {1, "slt", 0, "Papa bought a mop, and the boy is home."},
    {1, "kal", 0, "The north wind and the sun were disputing which was the stronger."},
    {1, "awb", 0, "Bring me six apples and a big basket of bread from the market."},
    {1, "rms", 0, "My mother made a map of the blue mountains by the bay."},
};

static int synth(const line *l, fg_utterance *truth) {
    char err[512];
    int rc = l->flite ? fg_flite_synth(l->text, l->voice, truth, err, sizeof err)
                      : fg_espeak_synth(l->text, l->voice, l->rate, 50, truth, err, sizeof err);
    if (rc) fprintf(stderr, "synthesis: %s\n", err);
    return rc;
}

/* Align one line; its boundary errors appended to e (n updated). */
static int align_line(const fg_utterance *truth, const char *text, const char *voice, int method, double snr, double *e,
                      size_t *n, size_t cap, double *conf) {
    fg_utterance u;
    if (load_as_recording(truth, "line.wav", &u) != 0) return -1;
    if (snr > 0) add_noise(&u, snr);
    char err[1024];
    fg_align_opts o = {text, voice, method, FG_ALIGN_MIN_CONFIDENCE, "line.wav"};
    fg_align_report rep;
    int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
    if (rc) printf("  error: %s\n", err);
    else *n += boundary_errors(truth, &u, e + *n, cap - *n);
    if (conf) *conf = rep.confidence;
    fg_utterance_free(&u);
    return rc;
}

enum { CAP = 20000 };

static void report(const char *what, double *e, size_t n, double *med, double *p95) {
    *med = quantile(e, n, 0.5);
    *p95 = quantile(e, n, 0.95);
    printf("%s: %zu boundaries, median %.1f ms, p95 %.1f ms\n", what, n, 1e3 * *med, 1e3 * *p95);
}

/* espeak-ng and Flite lines, with and without the transcript, clean and
 * with noise at 10 dB SNR. */
static void test_english(void) {
    double *with = malloc(CAP * sizeof *with), *alone = malloc(CAP * sizeof *alone),
           *noisy = malloc(CAP * sizeof *noisy);
    size_t nw = 0, na = 0, nn = 0;
    for (size_t i = 0; i < sizeof english / sizeof *english; i++) {
        fg_utterance truth;
        if (synth(&english[i], &truth) != 0) {
            CHECK(0);
            continue;
        }
        double conf, conf_noisy;
        size_t before = nw;
        CHECK(align_line(&truth, english[i].text, "en-us", 0, 0, with, &nw, CAP, &conf) == 0);
        double m = quantile(with + before, nw - before, 0.5);
        CHECK(align_line(&truth, NULL, "en-us", 0, 0, alone, &na, CAP, NULL) == 0);
        CHECK(align_line(&truth, english[i].text, "en-us", 0, 10, noisy, &nn, CAP, &conf_noisy) == 0);
        printf("  %s %-8s %3d: median %.1f ms, confidence %.2f (10 dB SNR: %.2f)\n",
               english[i].flite ? "flite " : "espeak", english[i].voice, english[i].rate, 1e3 * m, conf, conf_noisy);
        fg_utterance_free(&truth);
    }
    double med, p95;
    printf("mean signed error (aligned - truth): %+.1f ms\n", 1e3 * signed_sum / (double)(signed_n ? signed_n : 1));
    report("with transcript", with, nw, &med, &p95);
    CHECK(med <= 0.020);
    CHECK(p95 <= 0.050);
    report("audio alone (matched phones only)", alone, na, &med, &p95);
    report("with transcript, 10 dB SNR", noisy, nn, &med, &p95);
    CHECK(med <= 0.030);
    free(with);
    free(alone);
    free(noisy);
}

/* Lip sync from the audio alone on lines the mesh test does not use
 * (other texts, voices and rates), told by the phone the aligner gives at
 * each truth phone's midpoint: the p/b/m heard as p/b/m, the vowels heard
 * as vowels, and the other phones heard as p/b/m (a false closure), on
 * lines with p/b/m and on lines without any.  A prior that makes every
 * doubtful stop a bilabial trades false closures for p/b/m: the floors
 * keep what is reached today (p/b/m 64 %, vowels 83 %, 91 % on the lines
 * without p/b/m, false p/b/m 4.3 %). */
static const line held_out[] = {
    {0, "en-us+m3", 165, "Remember to buy some bread, plums and maple syrup from the market."},
    {0, "en-gb", 180, "The baby happily grabbed a blue ribbon from my basket."},
    {0, "en-us+f2", 140, "Maybe Bill will bring his lamb to the farm by the pond."},
    {0, "en-us", 210, "Please pass me the pepper, the lemons and a bowl of plums."},
    {1, "awb", 0, "Remember to buy some bread, plums and maple syrup from the market."},
    {1, "rms", 0, "The baby happily grabbed a blue ribbon from my basket."},
    {1, "kal16", 0, "Maybe Bill will bring his lamb to the farm by the pond."},
    {1, "slt", 0, "Please pass me the pepper, the lemons and a bowl of plums."},
    /* No p/b/m. */
    {0, "en-us", 170, "The cat sat on the old red rug near the door."},
    {0, "en-us+f3", 190, "She said that it is too late to call the other girls tonight."},
    {0, "en-gb", 160, "Do you know where the tall green tree is growing?"},
    {1, "slt", 0, "The cat sat on the old red rug near the door."},
    {1, "awb", 0, "She said that it is too late to call the other girls tonight."},
    {1, "kal16", 0, "Do you know where the tall green tree is growing?"},
};

static int is_bilabial(const char *sym) { return !strcmp(sym, "p") || !strcmp(sym, "b") || !strcmp(sym, "m"); }

static int is_vocalic(const fg_phoneme *p) { return p->cls == FG_PH_VOWEL || p->cls == FG_PH_DIPHTHONG; }

static const fg_phoneme *phoneme_at(const fg_utterance *u, double t) {
    for (size_t i = 0; i < u->count; i++)
        if (u->phonemes[i].start <= t && t < u->phonemes[i].end) return &u->phonemes[i];
    return NULL;
}

static void test_alone_held_out(void) {
    /* p/b/m heard as p/b/m, p/b/m; vowels heard as vowels, vowels (on
     * lines with p/b/m, and without); other phones heard as p/b/m, others. */
    int bc = 0, b = 0, vo[2] = {0, 0}, v[2] = {0, 0}, of = 0, o = 0;
    for (size_t i = 0; i < sizeof held_out / sizeof *held_out; i++) {
        fg_utterance truth, u;
        if (synth(&held_out[i], &truth) != 0) {
            CHECK(0);
            continue;
        }
        CHECK(load_as_recording(&truth, "held_out.wav", &u) == 0);
        char err[1024];
        fg_align_opts alone = {NULL, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "held_out.wav"};
        fg_align_report rep;
        int rc = fg_align_audio(&u, &alone, &rep, NULL, NULL, err, sizeof err);
        if (rc) printf("  error: %s\n", err);
        CHECK(rc == 0);
        int lb = 0, lbc = 0, lv = 0, lvo = 0, lo = 0, lof = 0;
        for (size_t k = 0; rc == 0 && k < truth.count; k++) {
            const fg_phoneme *t = &truth.phonemes[k], *a = phoneme_at(&u, 0.5 * (t->start + t->end));
            if (t->cls == FG_PH_PAUSE) continue;
            int heard_bilabial = a && is_bilabial(a->symbol);
            if (is_bilabial(t->symbol)) lb++, lbc += heard_bilabial;
            else lo++, lof += heard_bilabial;
            if (is_vocalic(t)) lv++, lvo += a && is_vocalic(a);
        }
        printf("  %s %-8s %3d: p/b/m %d/%d, vowels %d/%d, false p/b/m %d/%d\n", held_out[i].flite ? "flite " : "espeak",
               held_out[i].voice, held_out[i].rate, lbc, lb, lvo, lv, lof, lo);
        b += lb, bc += lbc, o += lo, of += lof;
        v[lb == 0] += lv, vo[lb == 0] += lvo;
        fg_utterance_free(&u);
        fg_utterance_free(&truth);
    }
    printf("audio alone, held-out lines: p/b/m %d/%d, vowels %d/%d (without p/b/m: %d/%d), false p/b/m %d/%d\n", bc, b,
           vo[0], v[0], vo[1], v[1], of, o);
    CHECK(b > 60 && bc >= 0.64 * b);
    CHECK(v[0] > 100 && vo[0] >= 0.83 * v[0]);
    CHECK(v[1] > 60 && vo[1] >= 0.90 * v[1]);
    CHECK(o > 300 && of <= 0.045 * o);
}

/* German and Spanish through DTW: espeak-ng's line at another rate and
 * pitch than the aligner's own reading. */
static void test_dtw(void) {
    static const line lines[] = {
        {0, "de", 140, "Guten Tag! Wie geht es dir? Mir geht es sehr gut, danke."},
        {0, "de", 210, "Der Nordwind und die Sonne stritten sich, wer von ihnen der Stärkere wäre."},
        {0, "es", 140, "Buenos días. ¿Cómo estás? Muy bien, gracias."},
        {0, "es", 210, "El viento del norte y el sol discutían quién era el más fuerte."},
    };
    double *e = malloc(CAP * sizeof *e);
    size_t n = 0;
    for (size_t i = 0; i < sizeof lines / sizeof *lines; i++) {
        fg_utterance truth;
        char err[512];
        if (fg_espeak_synth(lines[i].text, lines[i].voice, lines[i].rate, 35, &truth, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            CHECK(0);
            continue;
        }
        size_t before = n;
        double conf;
        CHECK(align_line(&truth, lines[i].text, lines[i].voice, 0, 0, e, &n, CAP, &conf) == 0);
        printf("  %s %d: median %.1f ms, confidence %.2f\n", lines[i].voice, lines[i].rate,
               1e3 * quantile(e + before, n - before, 0.5), conf);
        fg_utterance_free(&truth);
    }
    double med, p95;
    report("DTW, German and Spanish", e, n, &med, &p95);
    CHECK(med <= 0.030);
    free(e);
}

/* Debian's PocketSphinx test recordings (LibriVox, 16 kHz) and their
 * transcripts; the first LIBRIVOX_FIRST are the ones tried alone. */
#define LIBRIVOX_DIR "/usr/share/pocketsphinx/test/data/librivox/"
static const struct librivox {
    const char *file, *text;
} librivox[] = {
    {"sense_and_sensibility_01_austen_64kb-0870.wav",
     "and mister john dashwood had then leisure to consider how much there might be prudently in his power to do for "
     "them"},
    {"sense_and_sensibility_01_austen_64kb-0880.wav", "he was not an ill disposed young man"},
    {"sense_and_sensibility_01_austen_64kb-0890.wav",
     "unless to be rather cold hearted and rather selfish is to be ill disposed"},
    {"sense_and_sensibility_01_austen_64kb-0920.wav",
     "had he married a more a amiable woman he might have been made still more respectable than he was"},
    {"sense_and_sensibility_01_austen_64kb-0930.wav", "he might even have been made amiable himself"},
};
enum { LIBRIVOX_COUNT = sizeof librivox / sizeof *librivox, LIBRIVOX_FIRST = 3 };

/* Debian's PocketSphinx test recordings (LibriVox, 16 kHz): every word
 * placed on speech, in order, inside the audio; clean and at 10 dB SNR. */
static void test_recordings(void) {
    const struct librivox *recs = librivox;
    for (size_t i = 0; i < LIBRIVOX_FIRST; i++)
        for (int noisy = 0; noisy < 2; noisy++) {
            char path[1024], err[1024];
            snprintf(path, sizeof path, LIBRIVOX_DIR "%s", recs[i].file);
            fg_utterance u;
            memset(&u, 0, sizeof u);
            CHECK(fg_audio_read(path, &u, err, sizeof err) == 0);
            if (noisy) add_noise(&u, 10);
            double T = (double)u.sample_count / u.sample_rate;
            fg_align_opts o = {recs[i].text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, recs[i].file};
            fg_align_report rep;
            int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
            if (rc) printf("  error: %s\n", err);
            CHECK(rc == 0);
            /* Words in order: each word's first phone after the last one's. */
            int last = -1, ordered = 1;
            double first_start = -1, last_end = 0;
            for (size_t k = 0; k < u.count; k++) {
                const fg_phoneme *p = &u.phonemes[k];
                if (p->word < 0) continue;
                if (p->word < last) ordered = 0;
                if (first_start < 0) first_start = p->start;
                last_end = p->end;
                last = p->word;
            }
            printf("  %s%s: %zu of %zu words on speech, speech %.2f..%.2f s of %.2f s, confidence %.2f\n", recs[i].file,
                   noisy ? " (10 dB SNR)" : "", rep.words_found, rep.words, first_start, last_end, T, rep.confidence);
            CHECK(ordered);
            CHECK(rep.words_found * 100 >= rep.words * (noisy ? 75 : 90));
            CHECK(first_start > 0.05 && last_end < T - 0.05);
            fg_utterance_free(&u);
        }
}

/* The Debian recordings joined into one 25 s line, aligned in pieces cut at
 * its pauses (where a reader breathes): every phone starts where the
 * recording, cut back out of the line, aligned on its own puts it.  With
 * noise at snr dB (0: none) too: noise lifts the pauses' energy, and the
 * line must still be aligned in pieces. */
static void test_recordings_joined(double snr) {
    const struct librivox *recs = librivox;
    enum { NRECS = LIBRIVOX_COUNT };
    char text[2048] = "", err[1024];
    size_t from[NRECS + 1] = {0}; /* each recording's first sample in the line */
    fg_utterance joined;
    memset(&joined, 0, sizeof joined);
    joined.sample_rate = 16000;
    for (size_t i = 0; i < NRECS; i++) {
        char path[1024];
        snprintf(path, sizeof path, LIBRIVOX_DIR "%s", recs[i].file);
        fg_utterance u;
        memset(&u, 0, sizeof u);
        CHECK(fg_audio_read(path, &u, err, sizeof err) == 0 && u.sample_rate == 16000);
        float *v = realloc(joined.samples, (joined.sample_count + u.sample_count) * sizeof *v);
        CHECK(v != NULL);
        memcpy(v + joined.sample_count, u.samples, u.sample_count * sizeof *v);
        joined.samples = v;
        joined.sample_count += u.sample_count;
        from[i + 1] = joined.sample_count;
        snprintf(text + strlen(text), sizeof text - strlen(text), "%s%s", i ? " " : "", recs[i].text);
        fg_utterance_free(&u);
    }
    fg_utterance u;
    CHECK(load_as_recording(&joined, "joined.wav", &u) == 0);
    if (snr > 0) add_noise(&u, snr);
    /* Each recording on its own, its noise included: the reference. */
    double ref[1024];
    size_t nref = 0;
    for (size_t i = 0; i < NRECS; i++) {
        fg_utterance part = {.samples = u.samples + from[i],
                             .sample_count = from[i + 1] - from[i],
                             .sample_rate = 16000},
                     alone;
        CHECK(load_as_recording(&part, "part.wav", &alone) == 0);
        fg_align_opts o = {recs[i].text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, recs[i].file};
        fg_align_report rep;
        CHECK(fg_align_audio(&alone, &o, &rep, NULL, NULL, err, sizeof err) == 0);
        for (size_t k = 0; k < alone.count && nref < 1024; k++)
            if (alone.phonemes[k].word >= 0) ref[nref++] = (double)from[i] / 16000 + alone.phonemes[k].start;
        fg_utterance_free(&alone);
    }
    fg_align_opts o = {text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "joined.wav"};
    fg_align_report rep;
    int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
    if (rc) printf("  error: %s\n", err);
    CHECK(rc == 0);
    double d[1024];
    size_t n = 0;
    for (size_t k = 0; k < u.count && n < nref; k++)
        if (u.phonemes[k].word >= 0) d[n] = fabs(u.phonemes[k].start - ref[n]), n++;
    printf("  %.1f s line (SNR %s) in %zu pieces, confidence %.2f: %zu of %zu phones, starts against each recording "
           "aligned alone: median %.1f ms, p95 %.1f ms\n",
           u.duration, snr > 0 ? "10 dB" : "clean", rep.pieces, rep.confidence, n, nref, 1e3 * quantile(d, n, 0.5),
           1e3 * quantile(d, n, 0.95));
    CHECK(rep.pieces >= 3 && n == nref);
    /* Under noise a recording aligned alone and the line aligned whole
     * differ too (10 dB: p95 68 ms). */
    CHECK(quantile(d, n, 0.5) <= 0.005 && quantile(d, n, 0.95) <= (snr > 0 ? 0.075 : 0.030));
    fg_utterance_free(&u);
    fg_utterance_free(&joined);
}

/* DTW on a human voice (the LibriVox recordings, English: DTW works for
 * any language): its phone boundaries against PocketSphinx's alignment of
 * the same recording (matched as the tests against a truth are; word
 * numbers differ, espeak-ng reads "to be" as one word). */
static void test_dtw_recordings(void) {
    const struct librivox *recs = librivox;
    double *e = malloc(CAP * sizeof *e);
    size_t n = 0;
    for (size_t i = 0; i < LIBRIVOX_FIRST; i++) {
        char path[1024], err[1024];
        snprintf(path, sizeof path, LIBRIVOX_DIR "%s", recs[i].file);
        fg_utterance by[2];
        fg_align_report rep[2];
        for (int m = 0; m < 2; m++) {
            memset(&by[m], 0, sizeof by[m]);
            CHECK(fg_audio_read(path, &by[m], err, sizeof err) == 0);
            fg_align_opts o = {recs[i].text, "en-us", m ? FG_ALIGN_METHOD_DTW : FG_ALIGN_METHOD_SPHINX,
                               FG_ALIGN_MIN_CONFIDENCE, recs[i].file};
            int rc = fg_align_audio(&by[m], &o, &rep[m], NULL, NULL, err, sizeof err);
            if (rc) printf("  error: %s\n", err);
            CHECK(rc == 0);
        }
        size_t before = n;
        n += boundary_errors(&by[0], &by[1], e + n, CAP - n);
        printf("  %s: %zu boundaries, DTW %.1f ms from PocketSphinx (median), confidence %.2f\n", recs[i].file,
               n - before, 1e3 * quantile(e + before, n - before, 0.5), rep[1].confidence);
        fg_utterance_free(&by[0]);
        fg_utterance_free(&by[1]);
    }
    double med, p95;
    report("DTW vs PocketSphinx on LibriVox", e, n, &med, &p95);
    CHECK(n >= 60);
    CHECK(med <= 0.040);
    free(e);
}

/* A line of half a minute (the first half of the benchmark's text):
 * aligned in pieces cut at its pauses, as accurate as the line aligned
 * whole; another text of about the same length is refused. */
static const char *long_text =
    "The north wind and the sun were disputing which was the stronger, when a traveler came along wrapped in a "
    "warm cloak. They agreed that the one who first succeeded in making the traveler take his cloak off should be "
    "considered stronger than the other. Then the north wind blew as hard as he could, but the more he blew the "
    "more closely did the traveler fold his cloak around him; and at last the north wind gave up the attempt. "
    "Then the sun shone out warmly, and immediately the traveler took off his cloak.";

static void test_long_line(void) {
    const line l = {0, "en-us", 175, long_text};
    fg_utterance truth, u;
    CHECK(synth(&l, &truth) == 0);
    CHECK(load_as_recording(&truth, "long.wav", &u) == 0);
    char err[1024];
    fg_align_opts o = {long_text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "long.wav"};
    fg_align_report rep;
    double t0 = now_s();
    int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
    double t = now_s() - t0;
    if (rc) printf("  error: %s\n", err);
    CHECK(rc == 0);
    double *e = malloc(CAP * sizeof *e), med, p95;
    size_t n = boundary_errors(&truth, &u, e, CAP);
    printf("  %.1f s line in %zu pieces, %.2f s (%.1fx real time), confidence %.2f, %zu of %zu words on speech\n",
           truth.duration, rep.pieces, t, truth.duration / t, rep.confidence, rep.words_found, rep.words);
    report("long line, with transcript", e, n, &med, &p95);
    CHECK(rep.pieces >= 4);
    CHECK(n >= 250);
    CHECK(med <= 0.010);
    CHECK(p95 <= 0.060);
    CHECK(rep.words_found * 100 >= rep.words * 95);
    fg_utterance_free(&u);
    /* The same audio with the short lines' texts for a transcript. */
    char other[2048] = "";
    for (size_t i = 0; i < sizeof english / sizeof *english; i++) {
        strcat(other, english[i].text);
        strcat(other, " ");
    }
    CHECK(load_as_recording(&truth, "long.wav", &u) == 0);
    fg_align_opts wrong = {other, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "long.wav"};
    CHECK(fg_align_audio(&u, &wrong, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "long.wav: the transcript does not match the audio");
    printf("  error: %s\n", err);
    CHECK(u.count == 0);
    fg_utterance_free(&u);
    fg_utterance_free(&truth);
    free(e);
}

/* The long line with one sentence of four wrong (the second, another of
 * about the same length): a piece of it cannot be aligned, so the line is
 * aligned whole and checked against free recognition of the whole line.
 * The windows of one sentence are a quarter of the line's: these score
 * 0.72, 0.70, 0.73 and 0.67 (the right transcript 0.96), most of them at
 * or above the threshold, so each is refused for the 4 of 8 windows in a
 * row that score far below free recognition, which the message places. */
static void test_long_line_one_wrong(void) {
    static const char *wrong[] = {
        "The rainbow is a division of white light into many beautiful colors that take the shape of a long round arch.",
        "My grandmother kept a small garden behind the house where she grew tomatoes, beans and yellow squash each "
        "year.",
        "We will meet at the big blue boat at nine, and then we can talk about the weather for a little while with "
        "the others.",
        "Please call Stella and ask her to bring these things with her from the store, six spoons of fresh snow peas.",
    };
#ifdef __SANITIZE_ADDRESS__
    const size_t tried = 1; /* the line aligned whole takes 45 s under ASan */
#else
    const size_t tried = sizeof wrong / sizeof *wrong;
#endif
    const line l = {0, "en-us", 175, long_text};
    fg_utterance truth;
    CHECK(synth(&l, &truth) == 0);
    /* The long text's sentences: the second replaced. */
    const char *s2 = strstr(long_text, "They agreed"), *s3 = strstr(long_text, "Then the north wind");
    CHECK(s2 && s3);
    for (size_t k = 0; k < tried; k++) {
        char text[2048];
        snprintf(text, sizeof text, "%.*s%s %s", (int)(s2 - long_text), long_text, wrong[k], s3);
        fg_utterance u;
        CHECK(load_as_recording(&truth, "one_wrong.wav", &u) == 0);
        char err[1024];
        fg_align_opts o = {text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "one_wrong.wav"};
        fg_align_report rep;
        int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
        printf("  second sentence \"%.30s...\": %s, confidence %.2f, %zu piece(s), mismatch %.2f-%.2f s\n", wrong[k],
               rc ? "refused" : "accepted", rep.confidence, rep.pieces, rep.mismatch_from, rep.mismatch_to);
        CHECK(rc == FG_EINVAL);
        CHECK_CONTAINS(err, "one_wrong.wav: the transcript does not match the audio from ");
        CHECK(rep.pieces == 1);
        CHECK(rep.confidence <= 0.75);
        /* The second of the line's four sentences. */
        CHECK(rep.mismatch_from > 2 && rep.mismatch_to < truth.duration / 2 + 2 &&
              rep.mismatch_to - rep.mismatch_from >= 1.5);
        fg_utterance_free(&u);
    }
    fg_utterance_free(&truth);
}

static void test_long_line_split(void) {
    const line l = {0, "en-us", 175, long_text};
    fg_utterance truth, u;
    CHECK(synth(&l, &truth) == 0);
    char err[1024];
    fg_align_opts o = {long_text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "long_split.wav"};
    fg_align_report rep;
    double *e = malloc(CAP * sizeof *e), med, p95;
    /* A pause of 300 ms put inside a word (the first long phone after
     * 4.5 s): a cut there ends a piece in the middle of a word.  No word
     * may be lost there: a piece that says speech with silence or takes
     * too few words is aligned again joined to the next, and the line
     * whole when that does not help. */
    size_t at = 0;
    for (size_t i = 0; i < truth.count && !at; i++)
        if (truth.phonemes[i].start > 4.5 && truth.phonemes[i].cls != FG_PH_PAUSE &&
            truth.phonemes[i].end - truth.phonemes[i].start > 0.06)
            at = i;
    double cut = 0.5 * (truth.phonemes[at].start + truth.phonemes[at].end), gap = 0.3;
    size_t k = (size_t)(cut * truth.sample_rate), extra = (size_t)(gap * truth.sample_rate);
    float *x = calloc(truth.sample_count + extra, sizeof *x);
    memcpy(x, truth.samples, k * sizeof *x);
    memcpy(x + k + extra, truth.samples + k, (truth.sample_count - k) * sizeof *x);
    free(truth.samples);
    truth.samples = x;
    truth.sample_count += extra;
    truth.duration += gap;
    for (size_t i = 0; i < truth.count; i++) {
        if (truth.phonemes[i].start > cut) truth.phonemes[i].start += gap;
        if (truth.phonemes[i].end > cut) truth.phonemes[i].end += gap;
    }
    CHECK(load_as_recording(&truth, "long_split.wav", &u) == 0);
    int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
    if (rc) printf("  error: %s\n", err);
    CHECK(rc == 0);
    size_t n = boundary_errors(&truth, &u, e, CAP);
    printf("  a pause inside \"%s\" at %.2f s: %zu pieces, %zu of %zu words on speech\n", truth.phonemes[at].symbol,
           cut, rep.pieces, rep.words_found, rep.words);
    report("long line with a pause inside a word", e, n, &med, &p95);
    CHECK(rep.words_found * 100 >= rep.words * 95);
    CHECK(med <= 0.010);
    CHECK(p95 <= 0.060);
    fg_utterance_free(&u);
    fg_utterance_free(&truth);
    free(e);
}

/* What must be refused, naming the input. */
static void test_errors(void) {
    fg_utterance truth, u;
    char err[1024];
    const line l = {0, "en-us", 175, "Papa bought a mop, and the boy is home."};
    CHECK(synth(&l, &truth) == 0);
    fg_align_report rep;
    /* A transcript of other words. */
    CHECK(load_as_recording(&truth, "wrong.wav", &u) == 0);
    fg_align_opts o = {"The rain in Spain stays mainly in the plain.", "en-us", 0, FG_ALIGN_MIN_CONFIDENCE,
                       "wrong.wav"};
    CHECK(fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "wrong.wav: the transcript does not match the audio");
    printf("  error: %s\n", err);
    CHECK(u.count == 0);
    /* Another recording's transcript, and one with four of nine words wrong. */
    const char *lv = LIBRIVOX_DIR "sense_and_sensibility_01_austen_64kb-0880.wav";
    const char *other[] = {"unless to be rather cold hearted and rather selfish is to be ill disposed",
                           "she was not a nice and happy old lady"};
    for (int k = 0; k < 2; k++) {
        fg_utterance r;
        memset(&r, 0, sizeof r);
        CHECK(fg_audio_read(lv, &r, err, sizeof err) == 0);
        fg_align_opts ot = {other[k], "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "0880.wav"};
        CHECK(fg_align_audio(&r, &ot, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
        CHECK_CONTAINS(err, "0880.wav: the transcript does not match the audio");
        printf("  error: %s\n", err);
        fg_utterance_free(&r);
    }
    /* A long German transcript given as English. */
    char de_text[4096] = "";
    for (int k = 0; k < 60; k++) strcat(de_text, "Schmetterlingsflügel Nordwind Straßenbahn ");
    fg_utterance g;
    memset(&g, 0, sizeof g);
    CHECK(load_as_recording(&truth, "de_as_en.wav", &g) == 0);
    fg_align_opts deen = {de_text, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "de_as_en.wav"};
    CHECK(fg_align_audio(&g, &deen, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "de_as_en.wav: 180 of the transcript's 180 words are not in the CMU dictionary");
    printf("  error: %s\n", err);
    fg_utterance_free(&g);
    /* Audio alone in German. */
    fg_align_opts de = {NULL, "de", 0, FG_ALIGN_MIN_CONFIDENCE, "wrong.wav"};
    CHECK(fg_align_audio(&u, &de, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "wrong.wav: a transcript is needed to align \"de\" speech");
    printf("  error: %s\n", err);
    /* PocketSphinx asked for Spanish. */
    fg_align_opts es = {"hola", "es", FG_ALIGN_METHOD_SPHINX, FG_ALIGN_MIN_CONFIDENCE, "wrong.wav"};
    CHECK(fg_align_audio(&u, &es, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "only an English model");
    fg_utterance_free(&u);
    /* Silence alone: no speech. */
    memset(&u, 0, sizeof u);
    u.sample_rate = 16000;
    u.sample_count = 16000;
    u.samples = calloc(u.sample_count, sizeof *u.samples);
    fg_align_opts alone = {NULL, "en-us", 0, FG_ALIGN_MIN_CONFIDENCE, "silence.wav"};
    CHECK(fg_align_audio(&u, &alone, &rep, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "silence.wav: no speech found in the audio");
    printf("  error: %s\n", err);
    fg_utterance_free(&u);
    /* A transcript file with NUL bytes, and one too long. */
    FILE *f = fopen(path_in("nul.txt"), "wb");
    CHECK(f != NULL);
    if (f) {
        fwrite("ab\0cd", 1, 5, f);
        fclose(f);
    }
    char *text;
    CHECK(fg_align_read_transcript(path_in("nul.txt"), &text, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "nul.txt: binary data");
    f = fopen(path_in("long.txt"), "wb");
    CHECK(f != NULL);
    if (f) {
        for (int i = 0; i < FG_SPEECH_MAX_TEXT / 4 + 1; i++) fputs("abc ", f);
        fclose(f);
    }
    CHECK(fg_align_read_transcript(path_in("long.txt"), &text, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "long.txt: the transcript is longer than");
    fg_utterance_free(&truth);
}

/* The confidence's yardstick (free phone recognition on 20 ms frames)
 * gives its segments in 10 ms frames, as the forced alignment does: they
 * follow one another from the first frame to the line's last, each
 * scoring at most 0 (scores are relative to each frame's best). */
static void test_yardstick(void) {
    const line l = {0, "en-us", 175, "Papa bought a mop, and the boy is home."};
    fg_utterance truth;
    CHECK(synth(&l, &truth) == 0);
    short *pcm;
    size_t n;
    CHECK(fg_align_resample16k(truth.samples, truth.sample_count, truth.sample_rate, &pcm, &n) == 0);
    char err[512];
    fg_sphinx *s = fg_sphinx_new(err, sizeof err);
    CHECK(s != NULL);
    fg_sphinx_seg *seg = NULL;
    size_t ns = 0, phones = 0;
    double ascr;
    CHECK(fg_sphinx_phones(s, FG_SPHINX_YARDSTICK, pcm, n, &seg, &ns, &ascr, err, sizeof err) == 0);
    CHECK(ns > 0 && seg[0].sf == 0);
    for (size_t i = 0; i < ns; i++) {
        if (i > 0) CHECK(seg[i].sf == seg[i - 1].ef + 1);
        CHECK(seg[i].ascr <= 0);
        phones += seg[i].phone >= 0;
    }
    long frames = (long)(n / 160), end = ns ? seg[ns - 1].ef + 1 : 0;
    printf("  %zu segments (%zu phones), frames 0..%ld of the line's %ld\n", ns, phones, end, frames);
    CHECK(labs(end - frames) <= 2);
    CHECK(phones >= 5);
    free(seg);
    fg_sphinx_free(s);
    free(pcm);
    fg_utterance_free(&truth);
}

/* Resampling to 16 kHz keeps every sound where it was (no filter delay)
 * and the line's length: a 2 ms tone burst at 0.5 s, at the rates
 * recordings come in, comes out centred at 0.5 s. */
static void test_resample(void) {
    const int rates[] = {8000, 11025, 16000, 22050, 44100, 48000};
    for (size_t r = 0; r < sizeof rates / sizeof *rates; r++) {
        int rate = rates[r];
        size_t n = (size_t)rate;
        float *x = malloc(n * sizeof *x);
        CHECK(x != NULL);
        for (size_t i = 0; i < n; i++) {
            double t = (double)i / rate - 0.5;
            x[i] = (float)(0.5 * exp(-t * t / (2 * 0.002 * 0.002)) * cos(2 * 3.14159265358979 * 500 * t));
        }
        short *pcm = NULL;
        size_t m = 0;
        CHECK(fg_align_resample16k(x, n, rate, &pcm, &m) == 0);
        double moment = 0, energy = 0;
        for (size_t i = 0; i < m; i++) {
            double e = (double)pcm[i] * pcm[i];
            moment += e * (double)i;
            energy += e;
        }
        double centre_ms = energy > 0 ? moment / energy / 16.0 : -1;
        printf("  %5d Hz: %zu samples at 16 kHz, burst centred at %.3f ms\n", rate, m, centre_ms);
        CHECK(m + 1 >= 16000 && m <= 16001);
        CHECK(fabs(centre_ms - 500.0) < 0.1);
        free(pcm);
        free(x);
    }
}

/* try WAV [TEXT] [VOICE] [dtw]: align and print. */
static void test_try(int argc, char **argv) {
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char err[1024];
    CHECK(fg_audio_read(argv[0], &u, err, sizeof err) == 0);
    int method = argc > 3 && !strcmp(argv[3], "dtw") ? FG_ALIGN_METHOD_DTW : FG_ALIGN_METHOD_AUTO;
    fg_align_opts o = {argc > 1 && *argv[1] ? argv[1] : NULL, argc > 2 ? argv[2] : "en-us", method, 0.0, argv[0]};
    fg_align_report rep;
    double t0 = now_s();
    int rc = fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err);
    double t1 = now_s();
    if (rc) printf("error: %s\n", err);
    else dump(&u);
    printf("%.3f s for %.3f s (%.1fx real time), confidence %.2f, words %zu/%zu, %zu pieces\n", t1 - t0, u.duration,
           u.duration / (t1 - t0), rep.confidence, rep.words_found, rep.words, rep.pieces);
    fg_utterance_free(&u);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s TEST WORK_DIR [args]\n", argv[0]);
        return 2;
    }
    const char *t = argv[1];
    work_dir = argv[2];
    /* Every test writes its WAVs there. */
    struct stat st;
    if (stat(work_dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "%s: not a folder (WORK_DIR must exist)\n", work_dir);
        return 2;
    }
    if (!strcmp(t, "try")) test_try(argc - 3, argv + 3);
    else if (!strcmp(t, "english")) test_english();
    else if (!strcmp(t, "dtw")) test_dtw();
    else if (!strcmp(t, "recordings")) test_recordings();
    else if (!strcmp(t, "recordings_joined")) test_recordings_joined(0);
    else if (!strcmp(t, "recordings_joined_noisy")) test_recordings_joined(10); /* dB SNR */
    else if (!strcmp(t, "dtw_recordings")) test_dtw_recordings();
    else if (!strcmp(t, "errors")) test_errors();
    else if (!strcmp(t, "long_line")) test_long_line();
    else if (!strcmp(t, "long_line_split")) test_long_line_split();
    else if (!strcmp(t, "long_line_one_wrong")) test_long_line_one_wrong();
    else if (!strcmp(t, "yardstick")) test_yardstick();
    else if (!strcmp(t, "resample")) test_resample();
    else if (!strcmp(t, "alone_held_out")) test_alone_held_out();
    else {
        fprintf(stderr, "unknown test %s\n", t);
        return 2;
    }
    TEST_DONE();
}
