/* fg_aligner — see fg_aligner.h.  The PocketSphinx path (English) is here
 * on top of fg_sphinx.c; the DTW path is fg_dtw.c. */
#define _POSIX_C_SOURCE 200809L
#include "fg_aligner.h"
#include "fg_dtw.h"
#include "fg_sphinx.h"

#include <ctype.h>
#include <dlfcn.h>
#include <math.h>
#include <soxr.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FRAME 0.01 /* PocketSphinx's frame step, seconds */
/* Frame f describes a 25.6 ms window starting at f * 10 ms: its sound is
 * centred 12.8 ms later.  (Without this shift the boundaries came out
 * 13.0 ms early on average against espeak-ng's and Flite's own times.) */
#define FRAME_OFFSET 0.0128

/* Frames are 10 ms, a phone's HMM needs at least 3: a word whose phones
 * all got (about) that little time was squeezed in, not found. */
#define MIN_PHONE_FRAMES 3

/* The confidence compares the aligned and the freely recognized audio per
 * window of this many frames (half a second: a word or two), so that one
 * wrong sentence in a long line is not averaged away. */
#define CONF_WINDOW 50

/* A window is confident when the alignment loses less than this many nats
 * per frame to free phone recognition (which may pick any phone).
 * Measured on Debian's LibriVox recordings against recognition with the
 * phone language model: their own transcripts lose 0.0-2.6 per window
 * (0.6-1.0 over the line), another line's transcript 1.8-6.9 (3.2-4.1
 * over the line).  The cheaper yardstick (fg_sphinx_phones) refuses and
 * accepts the same lines in the tests. */
#define CONF_NATS_PER_FRAME 2.5

/* CONF_SPAN_BAD windows that are not confident among CONF_SPAN in a row
 * (4 s) refuse an alignment whatever its confidence: one wrong sentence
 * in a long line.  Lines read with their own transcripts have at most
 * one such window in any 8 in the tests (espeak-ng and Flite voices,
 * 10 dB SNR copies, LibriVox recordings, a 27 s line); four wrong
 * sentences in the 27 s line have at least 4. */
#define CONF_SPAN 8
#define CONF_SPAN_BAD 4

/* PocketSphinx reports segment scores with its senone scores' 10-bit
 * shift taken out: this puts them back in nats. */
#define SENSCR_SCALE 1024.0

/* Words the CMU dictionary lacks that are pronounced by espeak-ng before
 * the transcript is taken for another language (when most of it is). */
#define MAX_OOV_WORDS 50

/* The second try: prior of leaving out a transcript phone, and its beam
 * (an espeak-ng line at 260 words/min found a path only below 1e-80). */
#define SKIP_PROB 1e-5
#define FALLBACK_BEAM 1e-150

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

/* soxr links libgomp, which cannot be unloaded: the state it builds when
 * loaded is lost with it (a leak each time a plugin holding this code is
 * loaded and unloaded), and a thread of its pool would run on in unmapped
 * code.  Once this code is loaded, libgomp stays loaded. */
__attribute__((constructor)) static void keep_openmp_loaded(void) {
    (void)dlopen("libgomp.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
}

/* soxr, high quality: its linear-phase filter's delay is taken out, so
 * sounds keep their times.  One thread: the alignment runs on one core.
 * (62 s line, 22050 -> 16000 Hz: 0.03 s of CPU; libsamplerate's fastest
 * sinc filter took 0.09 s.) */
static int resample(const float *x, size_t n, int rate, float *y, size_t m, size_t *done) {
    soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
    soxr_quality_spec_t q = soxr_quality_spec(SOXR_HQ, 0);
    soxr_runtime_spec_t rt = soxr_runtime_spec(1);
    return soxr_oneshot(rate, 16000, 1, x, n, NULL, y, m, done, &io, &q, &rt) ? FG_ENOMEM : 0;
}

int fg_align_resample16k(const float *x, size_t n, int rate, short **out, size_t *out_n) {
    float *y = NULL;
    size_t m = n;
    if (rate != 16000) {
        m = (size_t)ceil(n * (16000.0 / rate)) + 1;
        y = malloc(m * sizeof *y);
        if (!y || resample(x, n, rate, y, m, &m) != 0) {
            free(y);
            return FG_ENOMEM;
        }
        x = y;
    }
    short *s = malloc((m ? m : 1) * sizeof *s);
    if (!s) {
        free(y);
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < m; i++) {
        float v = x[i] * 32767.0f;
        s[i] = (short)(v > 32767.0f ? 32767 : v < -32768.0f ? -32768 : lrintf(v));
    }
    free(y);
    *out = s;
    *out_n = m;
    return 0;
}

/* Per-frame acoustic scores of a decoding: each segment's spread evenly. */
static void frame_scores(const fg_sphinx_seg *s, size_t n, double *ll, size_t frames) {
    for (size_t i = 0; i < n; i++)
        for (int f = s[i].sf; f <= s[i].ef; f++)
            if ((size_t)f < frames) ll[f] = s[i].ascr / (s[i].ef - s[i].sf + 1);
}

/* A run of frames [f0, f1) of the line. */
typedef struct frame_span {
    size_t f0, f1;
} frame_span;

/* Share of windows where the alignment scores close to free phone
 * recognition of the same audio: a likelihood ratio, per window so that
 * one wrong sentence in a long line is not averaged away.  Windows are
 * taken inside the spans given (where free recognition ran).  *bad: of
 * the CONF_SPAN windows in a row with the most that are not confident,
 * the frames from the first such window to the end of the last, and
 * *bad_windows how many they are. */
static double confidence(const fg_sphinx_seg *forced, size_t nf, const fg_sphinx_seg *free_, size_t nfree,
                         size_t frames, const frame_span *spans, size_t nspans, frame_span *bad, size_t *bad_windows) {
    *bad = (frame_span){0, 0};
    *bad_windows = 0;
    double *a = calloc(frames ? frames : 1, sizeof *a), *b = calloc(frames ? frames : 1, sizeof *b);
    if (!a || !b) {
        free(a);
        free(b);
        return 0;
    }
    frame_scores(forced, nf, a, frames);
    frame_scores(free_, nfree, b, frames);
    size_t windows = 0, good = 0;
    for (size_t k = 0; k < nspans; k++) {
        size_t end = spans[k].f1 < frames ? spans[k].f1 : frames, i = 0;
        frame_span last[CONF_SPAN]; /* the span's latest windows that are not confident, oldest first */
        size_t nlast = 0;
        for (size_t w = spans[k].f0; w < end; w += CONF_WINDOW, i++) {
            size_t e = w + CONF_WINDOW < end ? w + CONF_WINDOW : end;
            double d = 0;
            for (size_t f = w; f < e; f++) d += a[f] - b[f];
            windows++;
            int ok = SENSCR_SCALE * d / (double)(e - w) > -CONF_NATS_PER_FRAME;
            good += ok;
            /* Keep those of the last CONF_SPAN windows (window i's own included). */
            while (nlast && (last[0].f0 - spans[k].f0) / CONF_WINDOW + CONF_SPAN <= i)
                memmove(last, last + 1, --nlast * sizeof *last);
            if (ok) continue;
            last[nlast++] = (frame_span){w, e};
            if (nlast > *bad_windows) *bad_windows = nlast, *bad = (frame_span){last[0].f0, e};
        }
    }
    free(a);
    free(b);
    return windows ? (double)good / windows : 0;
}

/* Boundary refinement: PocketSphinx places boundaries on a 10 ms grid;
 * where the sound changes (a closure, a release, a vowel's onset) the
 * energy changes fastest.  Each boundary between two phones moves to the
 * steepest change of log energy within REFINE_REACH of it, on a 1 ms grid,
 * keeping every phone at least REFINE_MIN long.  Measured on espeak-ng and
 * Flite lines: median boundary error 10.4 -> 6.6 ms, p95 37 -> 40 ms. */
#define REFINE_REACH 0.015
#define REFINE_MIN 0.01
#define ENV_HOP 16  /* 1 ms at 16 kHz */
#define ENV_WIN 160 /* 10 ms */

/* Log energy every millisecond (window ENV_WIN centred there). */
static double *log_energy(const short *pcm, size_t n, size_t *count) {
    size_t m = n / ENV_HOP + 1;
    double *e = malloc(m * sizeof *e);
    if (!e) return NULL;
    for (size_t k = 0; k < m; k++) {
        long c = (long)(k * ENV_HOP), a = c - ENV_WIN / 2, b = c + ENV_WIN / 2;
        if (a < 0) a = 0;
        if (b > (long)n) b = (long)n;
        double acc = 1.0; /* floor: digital silence */
        for (long i = a; i < b; i++) acc += (double)pcm[i] * pcm[i];
        e[k] = log(acc / (double)(b - a + 1));
    }
    *count = m;
    return e;
}

/* A /p/ or /b/'s release: the burst (and a /p/'s aspiration) after the
 * closure belongs to the plosive, and the lips part only after it; the
 * steepest change, where the boundary was put, is the burst's onset.
 * The boundary after a /p b/ moves on to where the energy comes within
 * RELEASE_DB of the next phone's (its mean over the middle half), at most
 * RELEASE_REACH or a quarter of that phone on.  These bursts were most of
 * the p/b/m the mesh showed open with the transcript (closed 90 -> 96 %,
 * vowels open 92 -> 90 %; boundary median 6.6 -> 7.0 ms, p95 39.6 -> 41.1
 * ms).  Done for /t d k g/ as well it cost 1.3 ms of median. */
#define RELEASE_REACH 0.025
#define RELEASE_DB 3.0

static int is_bilabial_plosive(const char *sym) { return strcmp(sym, "p") == 0 || strcmp(sym, "b") == 0; }

static void hold_releases(fg_utterance *u, const double *e, size_t m) {
    const double drop = RELEASE_DB * log(10.0) / 10.0; /* dB of power, in ln units */
    for (size_t i = 0; i + 1 < u->count; i++) {
        fg_phoneme *a = &u->phonemes[i], *b = &u->phonemes[i + 1];
        if (a->cls == FG_PH_PAUSE || b->cls == FG_PH_PAUSE || !is_bilabial_plosive(a->symbol)) continue;
        double len = b->end - b->start;
        long q0 = lround((b->start + 0.25 * len) * 1000), q1 = lround((b->start + 0.75 * len) * 1000);
        if (q1 >= (long)m) q1 = (long)m - 1;
        if (q0 > q1) continue;
        double level = 0;
        for (long k = q0; k <= q1; k++) level += e[k];
        level /= (double)(q1 - q0 + 1);
        double hi = b->start + (RELEASE_REACH < 0.25 * len ? RELEASE_REACH : 0.25 * len);
        long k = lround(b->start * 1000), k1 = lround(hi * 1000);
        while (k < k1 && k < (long)m && e[k] < level - drop) k++;
        if (k / 1000.0 > b->start) a->end = b->start = k / 1000.0;
    }
}

static void refine_boundaries(fg_utterance *u, const short *pcm, size_t n) {
    size_t m;
    double *e = log_energy(pcm, n, &m);
    if (!e) return;     /* unrefined is still an alignment */
    const int span = 5; /* slope over ±5 ms */
    for (size_t i = 1; i < u->count; i++) {
        fg_phoneme *a = &u->phonemes[i - 1], *b = &u->phonemes[i];
        if (a->cls == FG_PH_PAUSE && b->cls == FG_PH_PAUSE) continue;
        double t = b->start, lo = t - REFINE_REACH, hi = t + REFINE_REACH;
        if (lo < a->start + REFINE_MIN) lo = a->start + REFINE_MIN;
        if (hi > b->end - REFINE_MIN) hi = b->end - REFINE_MIN;
        long k0 = lround(lo * 1000), k1 = lround(hi * 1000);
        if (k0 < span) k0 = span;
        if (k1 > (long)m - 1 - span) k1 = (long)m - 1 - span;
        double best = -1;
        long at = -1;
        for (long k = k0; k <= k1; k++) {
            double slope = fabs(e[k + span] - e[k - span]);
            if (slope > best) {
                best = slope;
                at = k;
            }
        }
        if (at >= 0) a->end = b->start = at / 1000.0;
    }
    hold_releases(u, e, m);
    free(e);
}

static int push_seg(fg_utterance *u, const fg_sphinx_seg *s, int word) {
    const char *sym = s->phone >= 0 ? fg_ipa_from_arpabet(fg_sphinx_phone_name(s->phone), 0) : "";
    return fg_utterance_push(u, sym ? sym : "", s->sf * FRAME + FRAME_OFFSET, (s->ef + 1) * FRAME + FRAME_OFFSET,
                             s->phone >= 0 ? word : -1);
}

/* The transcript's phone chain: CMU dictionary, espeak-ng for the rest. */
static int transcript_phones(const char *text, const fg_align_opts *o, int **chain, int **word_of, size_t *n,
                             size_t *nwords, fg_align_report *rep, fg_speech_warn_fn warn, void *wctx, char *err,
                             size_t errlen) {
    size_t cap = strlen(text) + 1, maxw = cap / 2 + 1;
    char *buf = malloc(cap), **words = malloc(maxw * sizeof *words);
    int **prons = calloc(maxw, sizeof *prons), *plen = calloc(maxw, sizeof *plen);
    int rc = FG_ENOMEM;
    *chain = *word_of = NULL;
    if (!buf || !words || !prons || !plen) {
        fail(err, errlen, rc, "%s: out of memory", o->where);
        goto done;
    }
    *nwords = fg_align_words(text, buf, cap, words, maxw);
    if (*nwords == 0) {
        rc = fail(err, errlen, FG_EINVAL, "%s: the transcript has no words", o->where);
        goto done;
    }
    if ((rc = fg_sphinx_lookup(words, *nwords, prons, plen, err, errlen)) != 0) goto done;
    size_t total = 0, missing = 0;
    for (size_t i = 0; i < *nwords; i++) missing += !prons[i];
    /* Each missing word costs an espeak-ng run (tens of ms): a transcript
     * mostly outside the dictionary is not English text. */
    if (missing > MAX_OOV_WORDS && missing * 2 > *nwords) {
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: %zu of the transcript's %zu words are not in the CMU dictionary: is it "
                  "English? (set params.voice to its language)",
                  o->where, missing, *nwords);
        goto done;
    }
    for (size_t i = 0; i < *nwords; i++) {
        if (!prons[i]) {
            if ((rc = fg_sphinx_espeak_pron(words[i], &prons[i], &plen[i], err, errlen)) != 0) goto done;
            rep->oov++;
            if (warn) {
                char msg[512];
                snprintf(msg, sizeof msg, "%s: \"%.64s\" is not in the CMU dictionary: pronounced as espeak-ng says it",
                         o->where, words[i]);
                warn(wctx, msg);
            }
        }
        total += (size_t)plen[i];
    }
    *chain = malloc((total ? total : 1) * sizeof **chain);
    *word_of = malloc((total ? total : 1) * sizeof **word_of);
    if (!*chain || !*word_of) {
        rc = fail(err, errlen, FG_ENOMEM, "%s: out of memory", o->where);
        goto done;
    }
    *n = 0;
    for (size_t i = 0; i < *nwords; i++)
        for (int k = 0; k < plen[i]; k++) {
            (*chain)[*n] = prons[i][k];
            (*word_of)[(*n)++] = (int)i;
        }
    if (*n == 0) rc = fail(err, errlen, FG_EINVAL, "%s: the transcript has no pronounceable words", o->where);
    else rc = 0;
done:
    for (size_t i = 0; prons && i < maxw; i++) free(prons[i]);
    free(prons);
    free(plen);
    free(words);
    free(buf);
    if (rc != 0) {
        free(*chain);
        free(*word_of);
        *chain = *word_of = NULL;
    }
    return rc;
}

/* Words whose phones all got the minimum time were squeezed in. */
static size_t words_found(const fg_sphinx_seg *s, size_t n, const int *chain, const int *word_of, size_t nchain,
                          size_t nwords) {
    int *frames = calloc(nwords ? nwords : 1, sizeof *frames), *phones = calloc(nwords ? nwords : 1, sizeof *phones);
    size_t found = 0, k = 0;
    if (!frames || !phones) {
        free(frames);
        free(phones);
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        if (s[i].phone < 0) continue;
        while (k + 1 < nchain && chain[k] != s[i].phone) k++;
        int w = word_of[k < nchain ? k : nchain - 1];
        k++;
        frames[w] += s[i].ef - s[i].sf + 1;
        phones[w]++;
    }
    for (size_t w = 0; w < nwords; w++) found += frames[w] > phones[w] * MIN_PHONE_FRAMES;
    free(frames);
    free(phones);
    return found;
}

/* The share of the transcript's phones the alignment placed.  Skipped ones
 * were not found: a wrong transcript fits the audio by skipping, and then
 * scores close to free recognition.  (So speech too fast for the HMMs is
 * refused too: an espeak-ng line at 260 words/min skipped a third of its
 * phones, 0.66.) */
static double share_placed(const fg_sphinx_seg *s, size_t n, size_t nchain) {
    size_t placed = 0;
    for (size_t i = 0; i < n; i++) placed += s[i].phone >= 0;
    return (double)(placed < nchain ? placed : nchain) / (double)nchain;
}

/* The aligned segments as phonemes with their words: segments follow the
 * chain, less the phones the search skipped.  0 or FG_ENOMEM. */
static int push_aligned(fg_utterance *u, const fg_sphinx_seg *s, size_t n, const int *chain, const int *word_of,
                        size_t nchain) {
    for (size_t i = 0, k = 0; i < n; i++) {
        int w = -1;
        if (s[i].phone >= 0) {
            while (k + 1 < nchain && chain[k] != s[i].phone) k++;
            w = word_of[k < nchain ? k : nchain - 1];
            k++;
        }
        if (push_seg(u, &s[i], w)) return FG_ENOMEM;
    }
    return 0;
}

/* The transcript aligned to the whole line at once: every phone first.
 * When no path survives (fast speech: an HMM needs 3 frames, 30 ms, and
 * its phones are shorter), once more with a wider beam and phones that may
 * be skipped.  Not from the start: skips that cheap dropped the P of
 * "disposed" in a LibriVox recording that aligns whole without them, and
 * the wider beam costs time.  may_end as in fg_sphinx_align. */
static int align_span(fg_sphinx *s, const short *pcm, size_t n, const int *chain, size_t nchain,
                      const unsigned char *may_end, fg_sphinx_seg **segs, size_t *nsegs, char *why, size_t whylen) {
    double ascr;
    int rc = fg_sphinx_align(s, pcm, n, chain, nchain, may_end, 0, 0, segs, nsegs, &ascr, why, whylen);
    if (rc == FG_EINVAL)
        rc = fg_sphinx_align(s, pcm, n, chain, nchain, may_end, SKIP_PROB, FALLBACK_BEAM, segs, nsegs, &ascr, why,
                             whylen);
    return rc;
}

/* ------------------------------------------------------------------ */
/* A long line in pieces                                               */

/* The grammar search costs (frames) x (grammar states): a line aligned
 * whole costs the square of its length.  Cut at its pauses into pieces of
 * at least PIECE_MIN_FRAMES, each aligned to its part of the transcript,
 * it costs the length times a piece's.  Cuts go in the middle of quiet
 * runs of at least CUT_SILENCE_FRAMES; a line shorter than two pieces is
 * aligned whole. */
#define PIECE_MIN_FRAMES 300  /* 3 s */
#define CUT_SILENCE_FRAMES 15 /* 150 ms */

/* A piece's words are not known before it is aligned: its grammar holds
 * the phones the share of the line's speech it has would take, times
 * PIECE_SLACK plus PIECE_EXTRA_PHONES, and may end after any word: the
 * search ends where the piece's audio does, and the next piece starts
 * with the word after.  A word of it beyond the cut is left out of the
 * piece (its audio is silence there, which the silence model explains far
 * better than the word's phones), and one before the cut cannot be (its
 * audio would be unexplained). */
#define PIECE_SLACK 1.5
#define PIECE_EXTRA_PHONES 20

/* A piece that does not align is joined to the next, at most this many
 * times: then the line is aligned whole (cheaper than joining on). */
#define PIECE_MAX_JOINS 2

/* A frame is quiet when its log energy is less than QUIET_SHARE of the
 * way from the line's floor (its 5th percentile) up to its speech level
 * (95th percentile), whatever the noise floor.  (Free recognition's
 * silences are no guide: it heard 170 ms of silence inside "more" in an
 * espeak-ng line.) */
#define QUIET_SHARE 0.25

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* A frame is loud when its log energy is at least LOUD_SHARE of the way
 * from the floor to the speech level: a vowel's, not a weak consonant's.
 * (Under white noise at 10 dB SNR the aligner says a fricative with
 * silence, whole line or piece alike: the SH of "selfish" in the joined
 * LibriVox recordings, 13.35 to 13.76 s, has 20 frames of speech, 2 loud.) */
#define LOUD_SHARE 0.5

/* Quiet frames: speech[f] is the count of speech frames before frame f,
 * loud[f] that of loud ones (frames + 1 entries each); cuts (malloc'd) the
 * middles of quiet runs of at least CUT_SILENCE_FRAMES. */
static int find_pauses(const short *pcm, size_t n, size_t frames, size_t *speech, size_t *loud, size_t **cuts,
                       size_t *ncuts) {
    double *e = malloc(frames * sizeof *e), *sorted = malloc(frames * sizeof *sorted);
    *cuts = malloc(frames * sizeof **cuts);
    *ncuts = 0;
    if (!e || !sorted || !*cuts) {
        free(e);
        free(sorted);
        free(*cuts);
        *cuts = NULL;
        return FG_ENOMEM;
    }
    /* A frame's sound is centred FRAME_OFFSET after its start. */
    for (size_t f = 0; f < frames; f++) {
        size_t a = f * 160 + 125, b = a + 160;
        if (b > n) b = n;
        double acc = 1.0;
        for (size_t i = a; i < b; i++) acc += (double)pcm[i] * pcm[i];
        e[f] = log(acc / (double)(b > a ? b - a : 1));
    }
    memcpy(sorted, e, frames * sizeof *e);
    qsort(sorted, frames, sizeof *sorted, cmp_double);
    double floor_ = sorted[frames / 20], level = sorted[frames - 1 - frames / 20];
    double quiet = floor_ + QUIET_SHARE * (level - floor_), loud_level = floor_ + LOUD_SHARE * (level - floor_);
    speech[0] = loud[0] = 0;
    for (size_t f = 0; f < frames; f++) {
        speech[f + 1] = speech[f] + (e[f] >= quiet);
        loud[f + 1] = loud[f] + (e[f] >= loud_level);
    }
    for (size_t f = 0; f < frames;) {
        size_t end = f;
        while (end < frames && e[end] < quiet) end++;
        if (end - f >= CUT_SILENCE_FRAMES) (*cuts)[(*ncuts)++] = (f + end) / 2;
        f = end > f ? end : f + 1;
    }
    free(e);
    free(sorted);
    return 0;
}

/* Segments of a piece starting at frame f0, appended to the line's. */
static int append_segs(fg_sphinx_seg **all, size_t *n, size_t *cap, const fg_sphinx_seg *s, size_t ns, int f0) {
    if (*n + ns > *cap) {
        size_t c = 2 * (*n + ns);
        fg_sphinx_seg *v = realloc(*all, c * sizeof *v);
        if (!v) return FG_ENOMEM;
        *all = v;
        *cap = c;
    }
    for (size_t i = 0; i < ns; i++) {
        (*all)[*n] = s[i];
        (*all)[*n].sf += f0;
        (*all)[*n].ef += f0;
        (*n)++;
    }
    return 0;
}

/* The chain phones a piece's segments took (skipped ones included). */
static size_t phones_taken(const fg_sphinx_seg *s, size_t n, const int *chain, size_t nchain) {
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i].phone < 0) continue;
        while (k + 1 < nchain && chain[k] != s[i].phone) k++;
        k++;
    }
    return k < nchain ? k : nchain;
}

/* A piece whose silences cover LOUD_SILENCE_FRAMES loud frames said some
 * of its words with silence: its grammar began or ended at the wrong word,
 * or its cut lies inside a word.  (Clean pieces stay under 200 ms; 100 ms
 * joined clean pieces too.) */
#define LOUD_SILENCE_FRAMES 20

static int says_speech_with_silence(const fg_sphinx_seg *seg, size_t n, const size_t *loud, size_t f0, size_t frames) {
    for (size_t i = 0; i < n; i++) {
        if (seg[i].phone >= 0) continue;
        size_t a = f0 + (size_t)seg[i].sf, b = f0 + (size_t)seg[i].ef + 1;
        if (b > frames) b = frames;
        if (a < b && loud[b] - loud[a] >= LOUD_SILENCE_FRAMES) return 1;
    }
    return 0;
}

/* One piece, frames [f0, f1) of the line, aligned from chain phone p
 * (last: to the chain's end): *segs malloc'd, *taken the phones it took,
 * *share the phones its share of the speech left would take. */
static int align_piece(fg_sphinx *s, const short *pcm, size_t n, size_t f0, size_t f1, int last, const size_t *speech,
                       const size_t *loud, size_t frames, const int *chain, const int *word_of, size_t nchain, size_t p,
                       unsigned char *may_end, fg_sphinx_seg **segs, size_t *nsegs, size_t *taken, size_t *share,
                       char *why, size_t whylen) {
    size_t left = nchain - p, m = left;
    if (left == 0) {
        snprintf(why, whylen, "the transcript ends before the audio's speech does");
        return FG_EINVAL;
    }
    double part = (double)(speech[f1] - speech[f0]) / (double)(speech[frames] - speech[f0] + 1);
    *share = (size_t)(part * (double)left);
    unsigned char *ends = NULL;
    if (!last) {
        size_t want = (size_t)(part * (double)left * PIECE_SLACK) + PIECE_EXTRA_PHONES;
        if (want < m) m = want;
        while (p + m < nchain && word_of[p + m] == word_of[p + m - 1]) m++;
        for (size_t i = 0; i < m; i++) may_end[i] = p + i + 1 < nchain && word_of[p + i] != word_of[p + i + 1];
        ends = may_end;
    }
    size_t s0 = f0 * 160, s1 = last ? n : f1 * 160;
    int rc = align_span(s, pcm + s0, s1 - s0, chain + p, m, ends, segs, nsegs, why, whylen);
    *taken = rc == 0 ? phones_taken(*segs, *nsegs, chain + p, m) : 0;
    if (rc == 0 && says_speech_with_silence(*segs, *nsegs, loud, f0, frames)) {
        free(*segs);
        *segs = NULL;
        snprintf(why, whylen, "a piece says speech with silence");
        rc = FG_EINVAL;
    }
    return rc;
}

/* The line aligned piece by piece (see PIECE_MIN_FRAMES).  0 with the
 * segments and the pieces' frames (*spans malloc'd, *pieces of them), 1
 * when the line has no pieces (too short, no pauses: align it whole),
 * FG_EINVAL when a piece has no alignment, FG_ENOMEM. */
static int align_pieces(fg_sphinx *s, const short *pcm, size_t n, const int *chain, const int *word_of, size_t nchain,
                        fg_sphinx_seg **out, size_t *nout, frame_span **spans, size_t *pieces, char *why,
                        size_t whylen) {
    size_t frames = n / 160 + 1, ncuts = 0, *cuts = NULL;
    size_t *speech = malloc(2 * (frames + 1) * sizeof *speech), *loud = speech ? speech + frames + 1 : NULL;
    unsigned char *may_end = malloc(nchain ? nchain : 1);
    fg_sphinx_seg *all = NULL;
    size_t nall = 0, cap = 0;
    int rc = speech && may_end ? find_pauses(pcm, n, frames, speech, loud, &cuts, &ncuts) : FG_ENOMEM;
    /* The cuts kept: pieces of at least PIECE_MIN_FRAMES, the last too. */
    size_t kept = 0;
    for (size_t i = 0, from = 0; rc == 0 && i < ncuts; i++)
        if (cuts[i] >= from + PIECE_MIN_FRAMES && cuts[i] + PIECE_MIN_FRAMES <= frames) from = cuts[kept++] = cuts[i];
    if (rc == 0 && kept == 0) rc = 1;
    frame_span *span = rc == 0 ? malloc((kept + 1) * sizeof *span) : NULL;
    if (rc == 0 && !span) rc = FG_ENOMEM;
    size_t p = 0; /* the chain's first phone not yet aligned */
    *pieces = 0;
    /* The piece from cut a (0: the line's start) to cut b (kept: its end). */
    for (size_t a = 0, b = 0; rc == 0 && a <= kept; a = ++b) {
        size_t f0 = a ? cuts[a - 1] : 0;
        for (;;) {
            fg_sphinx_seg *segs = NULL;
            size_t nsegs = 0, taken = 0, share = 0;
            rc = align_piece(s, pcm, n, f0, b < kept ? cuts[b] : frames, b == kept, speech, loud, frames, chain,
                             word_of, nchain, p, may_end, &segs, &nsegs, &taken, &share, why, whylen);
            /* A piece with no alignment, or one that took less than half
             * its share of the phones (it said some of its words with
             * silence), is aligned again joined to the next one. */
            if (rc == 0 && 2 * taken >= share) {
                p += taken;
                span[*pieces] = (frame_span){f0, b < kept ? cuts[b] : frames};
                rc = append_segs(&all, &nall, &cap, segs, nsegs, (int)f0);
                free(segs);
                break;
            }
            free(segs);
            if (rc == FG_ENOMEM) break;
            if (b == kept || b - a >= PIECE_MAX_JOINS) {
                snprintf(why, whylen, "the line's pieces do not align");
                rc = FG_EINVAL;
                break;
            }
            rc = 0;
            b++;
        }
        (*pieces)++;
    }
    free(speech);
    free(may_end);
    free(cuts);
    if (rc != 0) {
        free(all);
        free(span);
        return rc;
    }
    *out = all;
    *nout = nall;
    *spans = span;
    return 0;
}

/* Free recognition (the yardstick, fg_sphinx_phones) of the spans given,
 * its segments in the line's frames (*segs malloc'd).  0 or FG_E*.  It
 * runs in a decoder of its own: its search computes only the
 * context-independent phones' senones, and an alignment after it in the
 * same decoder came out wrong (Flite lines, 100+ ms off). */
static int yardstick(fg_sphinx *s, const short *pcm, size_t n, const frame_span *spans, size_t nspans,
                     fg_sphinx_seg **segs, size_t *nsegs, char *why, size_t whylen) {
    size_t cap = 0;
    *segs = NULL;
    *nsegs = 0;
    for (size_t k = 0; k < nspans; k++) {
        size_t s0 = spans[k].f0 * 160, s1 = spans[k].f1 * 160 < n ? spans[k].f1 * 160 : n;
        fg_sphinx_seg *v = NULL;
        size_t nv = 0;
        double ascr;
        int rc = s1 > s0 ? fg_sphinx_phones(s, FG_SPHINX_YARDSTICK, pcm + s0, s1 - s0, &v, &nv, &ascr, why, whylen) : 0;
        if (rc == 0 && append_segs(segs, nsegs, &cap, v, nv, (int)spans[k].f0) != 0)
            rc = fail(why, whylen, FG_ENOMEM, "out of memory");
        free(v);
        if (rc != 0) {
            free(*segs);
            *segs = NULL;
            return rc;
        }
    }
    return 0;
}

/* The pieces free recognition checks.  It costs two thirds of what the
 * alignment does (62 s line: 0.67 s), so only 1 in CHECK_EVERY of them
 * (rounded up) is checked: those whose alignment scores lowest per frame,
 * where a wrong word would be (the search must say its audio with the
 * wrong phones: the 3 s around a wrong sentence scored -4.2 nats a frame,
 * the rest -2.8 to -4.0).  A wrong transcript seldom gets this far: a
 * piece of it does not align, and the line aligned whole is checked
 * whole.  (62 s line: the yardstick 0.67 -> 0.25 s, confidence 0.98 ->
 * 0.96; the test lines with a wrong transcript score as before.)  spans
 * (npieces) are reordered, the checked ones first; returns their count. */
#define CHECK_EVERY 3

static int cmp_span_score(const void *a, const void *b) {
    double x = ((const double *)a)[0], y = ((const double *)b)[0];
    return x < y ? -1 : x > y;
}

static size_t checked_pieces(const fg_sphinx_seg *forced, size_t nforced, frame_span *spans, size_t npieces) {
    double(*score)[3] = calloc(npieces ? npieces : 1, sizeof *score); /* per frame, f0, f1 */
    if (!score) return npieces;                                       /* all checked: still right */
    for (size_t i = 0, k = 0; i < nforced; i++) {
        while (k + 1 < npieces && (size_t)forced[i].sf >= spans[k].f1) k++;
        score[k][0] += forced[i].ascr;
    }
    for (size_t k = 0; k < npieces; k++) {
        score[k][0] /= (double)(spans[k].f1 > spans[k].f0 ? spans[k].f1 - spans[k].f0 : 1);
        score[k][1] = (double)spans[k].f0;
        score[k][2] = (double)spans[k].f1;
    }
    qsort(score, npieces, sizeof *score, cmp_span_score);
    for (size_t k = 0; k < npieces; k++) spans[k] = (frame_span){(size_t)score[k][1], (size_t)score[k][2]};
    free(score);
    return (npieces + CHECK_EVERY - 1) / CHECK_EVERY;
}

/* ------------------------------------------------------------------ */
/* Bilabials heard in the audio alone                                  */

static int phone_is(int phone, const char *const *names) {
    const char *name = fg_sphinx_phone_name(phone);
    for (; name && *names; names++)
        if (strcmp(name, *names) == 0) return 1;
    return 0;
}

static const char *const BILABIALS[] = {"P", "B", "M", NULL};
static const char *const PLOSIVE_BILABIALS[] = {"P", "B", NULL};
static const char *const OTHER_NASALS[] = {"N", "NG", NULL};

/* Frames a recognized bilabial's closure takes from its neighbours: the
 * recognizer labels a /p b/ by its burst, the lips closing one frame
 * before, and an /m/ by its murmur, about a frame short at each end.
 * A neighbour keeps at least MIN_PHONE_FRAMES. */
#define CLOSURE_LEAD 1
#define CLOSURE_TRAIL_M 1

static void take_frames(fg_sphinx_seg *from, int *edge, int dir, int frames) {
    int spare = from->ef - from->sf + 1 - MIN_PHONE_FRAMES;
    if (frames > spare) frames = spare;
    if (frames <= 0) return;
    if (dir < 0) from->ef -= frames, *edge -= frames;
    else from->sf += frames, *edge += frames;
}

/* The recognizer's bilabials as the lips make them (segments in place;
 * returns their new count).  An n or ng heard right before a bilabial is
 * its closure heard early (and an English n before a bilabial is said
 * with the lips closed): the bilabial starts there.  Then each closure
 * takes CLOSURE_LEAD frames before it and an /m/ CLOSURE_TRAIL_M after.
 * Without the language model (fg_sphinx_phones) and with these, the
 * lip-sync test's p/b/m closed from the audio alone went 61 -> 71 %; on
 * its held-out lines p/b/m heard 45 -> 50 of 78, but other phones heard
 * as p/b/m 11 -> 18 of 419 and vowels on the lines without p/b/m 71 -> 67
 * of 74 (with them 95 -> 98 of 118).  Either part alone gained less: the
 * language model kept, 67 %; these left out, 57 %. */
static size_t bilabial_closures(fg_sphinx_seg *segs, size_t n) {
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (k > 0 && phone_is(segs[i].phone, BILABIALS) && phone_is(segs[k - 1].phone, OTHER_NASALS)) {
            segs[k - 1].phone = segs[i].phone;
            segs[k - 1].ef = segs[i].ef;
            segs[k - 1].ascr += segs[i].ascr;
        } else {
            segs[k++] = segs[i];
        }
    }
    for (size_t i = 0; i < k; i++) {
        if (!phone_is(segs[i].phone, BILABIALS)) continue;
        if (i > 0 && !phone_is(segs[i - 1].phone, BILABIALS)) take_frames(&segs[i - 1], &segs[i].sf, -1, CLOSURE_LEAD);
        if (i + 1 < k && !phone_is(segs[i].phone, PLOSIVE_BILABIALS) && !phone_is(segs[i + 1].phone, BILABIALS))
            take_frames(&segs[i + 1], &segs[i].ef, +1, CLOSURE_TRAIL_M);
    }
    return k;
}

static int align_sphinx(fg_utterance *u, const short *pcm, size_t n, const fg_align_opts *o, fg_align_report *rep,
                        fg_speech_warn_fn warn, void *wctx, char *err, size_t errlen) {
    int *chain = NULL, *word_of = NULL;
    size_t nchain = 0, nforced = 0, nfree = 0;
    fg_sphinx_seg *forced = NULL, *freeseg = NULL;
    frame_span *spans = NULL;
    double a_free;
    char why[512];
    int rc = 0;
    int with_text = o->transcript && *o->transcript;
    if (with_text && (rc = transcript_phones(o->transcript, o, &chain, &word_of, &nchain, &rep->words, rep, warn, wctx,
                                             err, errlen)) != 0)
        return rc;
    fg_sphinx *s = fg_sphinx_new(why, sizeof why);
    if (!s) {
        rc = fail(err, errlen, FG_EIO, "%s: %s", o->where, why);
        goto done;
    }
    size_t frames = n / 160 + 1, bad_windows = 0;
    const frame_span whole = {0, frames};
    frame_span bad = {0, 0};
    if (!with_text) {
        if ((rc = fg_sphinx_phones(s, FG_SPHINX_RECOGNIZE, pcm, n, &freeseg, &nfree, &a_free, why, sizeof why)) != 0) {
            fail(err, errlen, rc, "%s: %s", o->where, why);
            goto done;
        }
        nfree = bilabial_closures(freeseg, nfree);
        for (size_t i = 0; i < nfree && rc == 0; i++) rc = push_seg(u, &freeseg[i], -1) ? FG_ENOMEM : 0;
        rep->confidence = 1; /* nothing to compare with */
        goto finish;
    }
    /* In pieces where the line has them, checked against free recognition
     * of the pieces most likely wrong (see checked_pieces); whole when it
     * has none, when a piece finds no alignment, or when the pieces'
     * confidence is below the threshold (a word misplaced at a cut; and a
     * transcript that does not match is refused on the whole line's
     * alignment, checked over the whole line). */
    rc = align_pieces(s, pcm, n, chain, word_of, nchain, &forced, &nforced, &spans, &rep->pieces, why, sizeof why);
    if (rc == 0) {
        size_t checked = checked_pieces(forced, nforced, spans, rep->pieces);
        if ((rc = yardstick(s, pcm, n, spans, checked, &freeseg, &nfree, why, sizeof why)) != 0) {
            fail(err, errlen, rc, "%s: %s", o->where, why);
            goto done;
        }
        rep->confidence = confidence(forced, nforced, freeseg, nfree, frames, spans, checked, &bad, &bad_windows) *
                          share_placed(forced, nforced, nchain);
        if (rep->confidence < o->min_confidence || (o->min_confidence > 0 && bad_windows >= CONF_SPAN_BAD)) rc = 1;
    }
    if (rc == FG_ENOMEM) goto finish;
    if (rc != 0) {
        free(forced);
        free(freeseg);
        forced = freeseg = NULL;
        rep->pieces = 1;
        rc = align_span(s, pcm, n, chain, nchain, NULL, &forced, &nforced, why, sizeof why);
        if (rc != 0) {
            fail(err, errlen, rc, "%s: the transcript does not match the audio: %s", o->where, why);
            goto done;
        }
        if ((rc = yardstick(s, pcm, n, &whole, 1, &freeseg, &nfree, why, sizeof why)) != 0) {
            fail(err, errlen, rc, "%s: %s", o->where, why);
            goto done;
        }
        rep->confidence = confidence(forced, nforced, freeseg, nfree, frames, &whole, 1, &bad, &bad_windows) *
                          share_placed(forced, nforced, nchain);
    }
    if (bad_windows >= CONF_SPAN_BAD) {
        rep->mismatch_from = bad.f0 * 0.01;
        rep->mismatch_to = (bad.f1 < frames ? bad.f1 : frames) * 0.01;
    }
    rep->words_found = words_found(forced, nforced, chain, word_of, nchain, rep->words);
    rc = push_aligned(u, forced, nforced, chain, word_of, nchain);
finish:
    if (rc != 0) fail(err, errlen, rc, "%s: out of memory", o->where);
done:
    fg_sphinx_free(s);
    free(forced);
    free(freeseg);
    free(spans);
    free(chain);
    free(word_of);
    return rc;
}

static int voice_is_english(const char *voice) {
    return voice && (voice[0] == 'e' || voice[0] == 'E') && (voice[1] == 'n' || voice[1] == 'N') &&
           (voice[2] == 0 || voice[2] == '-' || voice[2] == '_');
}

int fg_align_audio(fg_utterance *u, const fg_align_opts *o, fg_align_report *rep, fg_speech_warn_fn warn, void *wctx,
                   char *err, size_t errlen) {
    memset(rep, 0, sizeof *rep);
    const char *voice = o->voice && *o->voice ? o->voice : "en-us";
    int english = voice_is_english(voice), with_text = o->transcript && *o->transcript;
    int method = o->method != FG_ALIGN_METHOD_AUTO ? o->method : english ? FG_ALIGN_METHOD_SPHINX : FG_ALIGN_METHOD_DTW;
    rep->method = method;
    if (method == FG_ALIGN_METHOD_SPHINX && !english)
        return fail(err, errlen, FG_EINVAL,
                    "%s: the PocketSphinx method has only an English model, not \"%s\": use "
                    "method \"dtw\" or \"auto\"",
                    o->where, voice);
    if (!with_text && method != FG_ALIGN_METHOD_SPHINX)
        return fail(err, errlen, FG_EINVAL,
                    "%s: a transcript is needed to align \"%s\" speech (recognition from "
                    "the audio alone is English only): set params.transcript or put a .txt beside the audio",
                    o->where, voice);
    if (u->sample_count == 0) return fail(err, errlen, FG_EINVAL, "%s: the audio has no samples", o->where);
    double T = (double)u->sample_count / u->sample_rate;
    short *pcm;
    size_t n;
    if (fg_align_resample16k(u->samples, u->sample_count, u->sample_rate, &pcm, &n) != 0)
        return fail(err, errlen, FG_ENOMEM, "%s: out of memory", o->where);
    int rc = method == FG_ALIGN_METHOD_SPHINX ? align_sphinx(u, pcm, n, o, rep, warn, wctx, err, errlen)
                                              : fg_dtw_align(u, pcm, n, o, rep, err, errlen);
    if (rc == 0 && method == FG_ALIGN_METHOD_SPHINX) refine_boundaries(u, pcm, n);
    free(pcm);
    if (rc == 0) {
        /* The last frame may run a few ms past the audio. */
        for (size_t i = 0; i < u->count; i++) {
            if (u->phonemes[i].start > T) u->phonemes[i].start = T;
            if (u->phonemes[i].end > T) u->phonemes[i].end = T;
        }
        rc = fg_utterance_finish(u, T, o->where, err, errlen);
        snprintf(u->language, sizeof u->language, "%s", voice);
    }
    /* DTW's score is only warned about: espeak-ng's voice is never the
     * speaker's, and how close a match gets varies with both (LibriVox
     * lines score 0.22-0.30 with their own transcripts, 0.14-0.15 with
     * another's; espeak-ng's own lines 0.8-1). */
    if (rc == 0 && method == FG_ALIGN_METHOD_DTW && rep->confidence < FG_DTW_WARN_CONFIDENCE && warn) {
        char msg[512];
        snprintf(msg, sizeof msg,
                 "%s: low alignment confidence %.2f (time warping against espeak-ng): check that "
                 "the transcript is the text of this recording",
                 o->where, rep->confidence);
        warn(wctx, msg);
    }
    if (rc == 0 && with_text && method == FG_ALIGN_METHOD_SPHINX && o->min_confidence > 0 &&
        rep->mismatch_to > rep->mismatch_from)
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: the transcript does not match the audio from %.2f s to %.2f s (scored far below free "
                  "recognition of the audio there; alignment confidence %.2f): is it the text of this recording?",
                  o->where, rep->mismatch_from, rep->mismatch_to, rep->confidence);
    if (rc == 0 && with_text && method == FG_ALIGN_METHOD_SPHINX && rep->confidence < o->min_confidence)
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: the transcript does not match the audio (alignment confidence %.2f, "
                  "below %.2f): is it the text of this recording?",
                  o->where, rep->confidence, o->min_confidence);
    if (rc == 0 && !with_text) {
        size_t speech = 0;
        for (size_t i = 0; i < u->count; i++) speech += u->phonemes[i].cls != FG_PH_PAUSE;
        if (speech == 0) rc = fail(err, errlen, FG_EINVAL, "%s: no speech found in the audio", o->where);
    }
    if (rc != 0) {
        for (size_t i = 0; i < u->count; i++) free((char *)u->phonemes[i].symbol);
        free(u->phonemes);
        u->phonemes = NULL;
        u->count = 0;
    }
    return rc;
}
