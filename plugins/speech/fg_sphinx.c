/* fg_sphinx — English forced alignment and phone recognition with CMU
 * PocketSphinx (see fg_aligner.h).  Debian's PocketSphinx has no alignment
 * API, so the transcript becomes a finite-state grammar: a chain whose
 * "words" are the transcript's phones, each a one-phone dictionary entry;
 * the search puts silences and noises between them where the audio has
 * them.  The free recognition (all-phone search) of the same audio is the
 * yardstick of the alignment's confidence. */
#define _POSIX_C_SOURCE 200809L
#include "fg_aligner.h"
#include "fg_sphinx.h"

#include <facegraph/fg_file.h>
#include <pocketsphinx.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fsg_model.h>
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FG_SPHINX_MODEL_DIR
#define FG_SPHINX_MODEL_DIR "/usr/share/pocketsphinx/model"
#endif

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

/* The en-us model's phones (CMU dictionary, no stress). */
static const char *const arpabet[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D", "DH", "EH", "ER", "EY",
                                      "F",  "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M", "N",  "NG", "OW", "OY",
                                      "P",  "R",  "S",  "SH", "T",  "TH", "UH", "UW", "V", "W",  "Y",  "Z",  "ZH"};
#define N_PHONES (sizeof arpabet / sizeof *arpabet)

int fg_sphinx_phone_id(const char *name) {
    for (size_t i = 0; i < N_PHONES; i++) {
        const char *a = arpabet[i], *b = name;
        while (*a && toupper((unsigned char)*b) == *a) {
            a++;
            b++;
        }
        if (!*a && !*b) return (int)i;
    }
    return -1;
}

const char *fg_sphinx_phone_name(int id) { return id >= 0 && (size_t)id < N_PHONES ? arpabet[id] : NULL; }

/* The dictionary word standing for phone `id`: its name in lower case. */
static const char *phone_word(int id, char word[8]) {
    size_t k = 0;
    for (const char *a = arpabet[id]; *a && k < 7; a++) word[k++] = (char)tolower((unsigned char)*a);
    word[k] = 0;
    return word;
}

/* ------------------------------------------------------------------ */
/* Decoder                                                             */

/* The forced alignment's decoder, and free phone recognition's two
 * (made when first needed; see fg_sphinx_phones). */
struct fg_sphinx {
    ps_decoder_t *ps;
    cmd_ln_t *config;
    ps_decoder_t *free_ps[2];
    cmd_ln_t *free_config[2];
};

void fg_sphinx_free(fg_sphinx *s) {
    if (!s) return;
    if (s->ps) ps_free(s->ps);
    if (s->config) cmd_ln_free_r(s->config);
    for (int m = 0; m < 2; m++) {
        if (s->free_ps[m]) ps_free(s->free_ps[m]);
        if (s->free_config[m]) cmd_ln_free_r(s->free_config[m]);
    }
    free(s);
}

static void model_path(char *hmm, size_t cap) { snprintf(hmm, cap, "%s/en-us/en-us", FG_SPHINX_MODEL_DIR); }

/* The configuration of a decoder of the US English model scoring every
 * `ds`-th frame (the frames between reuse its scores); NULL if it fails.
 * vad: voice activity detection, which drops frames of long pauses from
 * the count: every time after them comes out early by them.  Alignments
 * go without (a line aligned in pieces, each starting in a pause: median
 * boundary error 24 ms with, 7 ms without); recognition of the audio alone
 * keeps it (without, it hears phones in digital silence). */
static cmd_ln_t *decoder_config(const char *ds, int vad) {
    char hmm[1024];
    model_path(hmm, sizeof hmm);
    return cmd_ln_init(NULL, ps_args(), TRUE, "-hmm", hmm, "-samprate", "16000", "-beam", "1e-80", "-wbeam", "1e-80",
                       "-pbeam", "1e-80", "-lw", "1.0", "-pip", "1.0", "-fillprob", "1e-2", "-silprob", "0.1",
                       "-allphone_ci", "yes", "-logfn", "/dev/null", "-bestpath", "no", "-ds", ds, "-remove_silence",
                       vad ? "yes" : "no", NULL);
}

/* Such a decoder; NULL if the model does not load. */
static ps_decoder_t *decoder_new(cmd_ln_t **config, const char *ds, int vad) {
    *config = decoder_config(ds, vad);
    return *config ? ps_init(*config) : NULL;
}

static int bad_model(char *err, size_t errlen) {
    char hmm[1024];
    model_path(hmm, sizeof hmm);
    return fail(err, errlen, FG_EIO,
                "cannot load the PocketSphinx US English model from %s (package pocketsphinx-en-us)", hmm);
}

fg_sphinx *fg_sphinx_new(char *err, size_t errlen) {
    err_set_logfp(NULL); /* PocketSphinx logs a page per decoder otherwise */
    fg_sphinx *s = calloc(1, sizeof *s);
    if (!s) {
        fail(err, errlen, FG_ENOMEM, "out of memory");
        return NULL;
    }
    s->ps = decoder_new(&s->config, "1", 0);
    if (!s->ps) goto bad;
    /* The dictionary: each phone a one-phone word of its own name. */
    for (size_t i = 0; i < N_PHONES; i++) {
        char word[8];
        if (ps_add_word(s->ps, phone_word((int)i, word), arpabet[i], i + 1 == N_PHONES) < 0) goto bad;
    }
    return s;
bad:
    bad_model(err, errlen);
    fg_sphinx_free(s);
    return NULL;
}

/* The yardstick takes 20 ms frames and the 2 best Gaussians of each
 * phone: a free phone loop computes every phone's Gaussians on each frame
 * it scores and searches every frame, so fewer frames cost less where
 * scoring fewer of them (-ds) hardly does (62 s line: 10 ms frames, every
 * other scored, 4 Gaussians, 0.92 s; 20 ms frames, all scored, 0.77 s;
 * and 2 Gaussians, 0.62 s).  It refuses and accepts the same lines in the
 * tests as before.  Scoring every other 20 ms frame (0.42 s), every third
 * 10 ms one, or 1 Gaussian let a transcript with four of nine words wrong
 * through; 25 ms frames refused a matching fast line. */
#define YARDSTICK_FRATE 50
#define YARDSTICK_TOPN 2
#define YARDSTICK_FRAME_SPAN 2 /* 10 ms frames in one of its frames */

static ps_decoder_t *yardstick_decoder_new(cmd_ln_t **config) {
    *config = decoder_config("1", 0);
    if (!*config) return NULL;
    cmd_ln_set_int_r(*config, "-frate", YARDSTICK_FRATE);
    cmd_ln_set_int_r(*config, "-topn", YARDSTICK_TOPN);
    return ps_init(*config);
}

/* The yardstick's segments in 10 ms frames, and its scores as the sum of
 * 10 ms frames' (one of its frames stands for YARDSTICK_FRAME_SPAN), so
 * that they compare frame by frame with the forced alignment's. */
static void yardstick_to_frames(fg_sphinx_seg *segs, size_t n, double *ascr) {
    for (size_t i = 0; i < n; i++) {
        segs[i].sf *= YARDSTICK_FRAME_SPAN;
        segs[i].ef = segs[i].ef * YARDSTICK_FRAME_SPAN + YARDSTICK_FRAME_SPAN - 1;
        segs[i].ascr *= YARDSTICK_FRAME_SPAN;
    }
    *ascr *= YARDSTICK_FRAME_SPAN;
}

/* Beams of the forced alignment: a forced alignment has few paths, and
 * losing the right one means no alignment at all (1e-60 lost one on a
 * line of 15 words). */
#define FORCED_BEAM 1e-80

/* A search takes its beams from the configuration when it is made. */
static void set_beams(cmd_ln_t *c, double beam, double pbeam, double wbeam) {
    cmd_ln_set_float_r(c, "-beam", beam);
    cmd_ln_set_float_r(c, "-pbeam", pbeam);
    cmd_ln_set_float_r(c, "-wbeam", wbeam);
}

/* A decoded segment: phone id (-1: silence or noise), frames [sf, ef]. */
static int decode(ps_decoder_t *ps, const char *search, const short *pcm, size_t n, fg_sphinx_seg **segs, size_t *nsegs,
                  double *ascr_total, char *err, size_t errlen) {
    *segs = NULL;
    *nsegs = 0;
    *ascr_total = 0;
    if (ps_set_search(ps, search) < 0) return fail(err, errlen, FG_EINVAL, "PocketSphinx: no search %s", search);
    if (ps_start_utt(ps) < 0 || ps_process_raw(ps, pcm, n, FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
        return fail(err, errlen, FG_EINVAL, "PocketSphinx could not decode the audio");
    size_t cap = 64;
    fg_sphinx_seg *v = malloc(cap * sizeof *v);
    if (!v) return fail(err, errlen, FG_ENOMEM, "out of memory");
    for (ps_seg_t *it = ps_seg_iter(ps); it; it = ps_seg_next(it)) {
        const char *w = ps_seg_word(it);
        int sf, ef;
        ps_seg_frames(it, &sf, &ef);
        int32 ascr, lscr, lback;
        ps_seg_prob(it, &ascr, &lscr, &lback);
        if (ef < sf || strcmp(w, "(NULL)") == 0) continue;
        if (*nsegs == cap) {
            fg_sphinx_seg *nv = realloc(v, (cap *= 2) * sizeof *nv);
            if (!nv) {
                free(v);
                ps_seg_free(it);
                return fail(err, errlen, FG_ENOMEM, "out of memory");
            }
            v = nv;
        }
        v[*nsegs].phone = fg_sphinx_phone_id(w);
        v[*nsegs].sf = sf;
        v[*nsegs].ef = ef;
        v[*nsegs].ascr = logmath_log_to_ln(ps_get_logmath(ps), ascr);
        *ascr_total += v[*nsegs].ascr;
        (*nsegs)++;
    }
    *segs = v;
    return 0;
}

int fg_sphinx_align(fg_sphinx *s, const short *pcm, size_t n, const int *phones, size_t nphones,
                    const unsigned char *may_end, double skip_prob, double beam, fg_sphinx_seg **segs, size_t *nsegs,
                    double *ascr, char *err, size_t errlen) {
    logmath_t *lmath = ps_get_logmath(s->ps);
    fsg_model_t *fsg = fsg_model_init("fg_align", lmath, 1.0f, (int32)nphones + 1);
    if (!fsg) return fail(err, errlen, FG_ENOMEM, "out of memory");
    fsg->start_state = 0;
    fsg->final_state = (int32)nphones;
    int *wid = malloc((nphones ? nphones : 1) * sizeof *wid);
    if (!wid) {
        fsg_model_free(fsg);
        return fail(err, errlen, FG_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < nphones; i++) {
        char word[8];
        wid[i] = fsg_model_word_add(fsg, phone_word(phones[i], word));
        fsg_model_trans_add(fsg, (int32)i, (int32)i + 1, 0, wid[i]);
    }
    /* Skipping phone i: an arc from state i that says phone i+1 (one phone
     * at a time, so the grammar stays linear in size; a null arc would
     * need its closure, quadratic). */
    if (skip_prob > 0) {
        int32 lp = logmath_log(lmath, skip_prob);
        for (size_t i = 0; i + 1 < nphones; i++) fsg_model_trans_add(fsg, (int32)i, (int32)i + 2, lp, wid[i + 1]);
    }
    free(wid);
    /* An early end: a null arc to the final state (none leaves it, so the
     * null arcs need no closure).  Then the only filler is silence: the
     * search would end the grammar early and say the rest of the speech
     * with the spoken-noise model ([SPEECH]) otherwise.  (A silence given,
     * the search adds no fillers of its own.)  Noise ([NOISE]) is left out
     * too: its model is scored on every frame it is in the grammar (3 % of
     * a 62 s line's alignment), and silence took the frames it took in
     * LibriVox recordings, clean and at 10 dB SNR: the same phonemes. */
    if (may_end) {
        for (size_t i = 0; i + 1 < nphones; i++)
            if (may_end[i]) fsg_model_null_trans_add(fsg, (int32)i + 1, (int32)nphones, 0);
        fsg_model_add_silence(fsg, "<sil>", -1, (float32)cmd_ln_float_r(s->config, "-silprob"));
    }
    /* The search keeps its own reference to the grammar (and drops the one
     * set before under that name). */
    double b = beam > 0 ? beam : FORCED_BEAM;
    set_beams(s->config, b, b, b);
    int set = ps_set_fsg(s->ps, "fg_align", fsg);
    fsg_model_free(fsg);
    if (set < 0) return fail(err, errlen, FG_EINVAL, "PocketSphinx refused the transcript's grammar");
    int rc = decode(s->ps, "fg_align", pcm, n, segs, nsegs, ascr, err, errlen);
    if (rc == 0 && !ps_get_hyp(s->ps, NULL)) {
        free(*segs);
        *segs = NULL;
        return fail(err, errlen, FG_EINVAL, "no alignment of the transcript reaches the end of the audio");
    }
    return rc;
}

/* Neither free recognition takes the phone language model: it favours
 * the common alveolars, and heard a fast /p b m/ as /t d n/ or /k g ŋ/.
 * Without it the recognizer hears more of them as bilabials, if often
 * late or after a spurious n (see fg_aligner.c's bilabial_closures). */
int fg_sphinx_phones(fg_sphinx *s, fg_sphinx_free_mode mode, const short *pcm, size_t n, fg_sphinx_seg **segs,
                     size_t *nsegs, double *ascr, char *err, size_t errlen) {
    int m = mode == FG_SPHINX_YARDSTICK;
    if (!s->free_ps[m]) {
        s->free_ps[m] = m ? yardstick_decoder_new(&s->free_config[m]) : decoder_new(&s->free_config[m], "1", 1);
        if (!s->free_ps[m]) return bad_model(err, errlen);
        /* Free recognition may prune as PocketSphinx does by default (it
         * has no one path to keep), at a fraction of the cost. */
        set_beams(s->free_config[m], 1e-48, 1e-48, 7e-29);
        if (ps_set_allphone(s->free_ps[m], "fg_phones", NULL) < 0)
            return fail(err, errlen, FG_EIO, "PocketSphinx refused the free phone recognition");
    }
    int rc = decode(s->free_ps[m], "fg_phones", pcm, n, segs, nsegs, ascr, err, errlen);
    if (rc == 0 && m) yardstick_to_frames(*segs, *nsegs, ascr);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Pronunciations                                                      */

static unsigned long hash_str(const char *s) {
    unsigned long h = 5381;
    while (*s) h = h * 33 + (unsigned char)*s++;
    return h;
}

int fg_sphinx_lookup(char **words, size_t nwords, int **prons, int *pron_len, char *err, size_t errlen) {
    for (size_t i = 0; i < nwords; i++) {
        prons[i] = NULL;
        pron_len[i] = 0;
    }
    if (nwords == 0) return 0;
    size_t cap = 1;
    while (cap < 2 * nwords) cap *= 2;
    long *slot = malloc(cap * sizeof *slot);
    if (!slot) return fail(err, errlen, FG_ENOMEM, "out of memory");
    for (size_t i = 0; i < cap; i++) slot[i] = -1;
    for (size_t i = 0; i < nwords; i++) {
        size_t h = hash_str(words[i]) & (cap - 1);
        while (slot[h] >= 0 && strcmp(words[slot[h]], words[i]) != 0) h = (h + 1) & (cap - 1);
        if (slot[h] < 0) slot[h] = (long)i;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/en-us/cmudict-en-us.dict", FG_SPHINX_MODEL_DIR);
    const char *why = NULL;
    FILE *f = fg_file_fopen_read(path, &why);
    if (!f) {
        free(slot);
        return fail(err, errlen, FG_EIO, "%s: cannot read the CMU dictionary: %s (package pocketsphinx-en-us)", path,
                    why);
    }
    char line[512];
    int rc = 0;
    while (rc == 0 && fgets(line, sizeof line, f)) {
        char *sp = strchr(line, ' ');
        if (!sp) continue;
        *sp = 0;
        if (strchr(line, '(')) continue; /* alternative pronunciations: the first is kept */
        size_t h = hash_str(line) & (cap - 1);
        while (slot[h] >= 0 && strcmp(words[slot[h]], line) != 0) h = (h + 1) & (cap - 1);
        if (slot[h] < 0 || prons[slot[h]]) continue;
        int buf[64], k = 0;
        for (char *tok = strtok(sp + 1, " \t\r\n"); tok && k < 64; tok = strtok(NULL, " \t\r\n")) {
            int id = fg_sphinx_phone_id(tok);
            if (id >= 0) buf[k++] = id;
        }
        if (k == 0) continue;
        int *p = malloc((size_t)k * sizeof *p);
        if (!p) {
            rc = fail(err, errlen, FG_ENOMEM, "out of memory");
            break;
        }
        memcpy(p, buf, (size_t)k * sizeof *p);
        prons[slot[h]] = p;
        pron_len[slot[h]] = k;
    }
    fclose(f);
    free(slot);
    /* Repeated words share the first one's entry: copy it to the others. */
    for (size_t i = 0; rc == 0 && i < nwords; i++) {
        if (prons[i]) continue;
        for (size_t j = 0; j < i; j++)
            if (prons[j] && strcmp(words[j], words[i]) == 0) {
                prons[i] = malloc((size_t)pron_len[j] * sizeof(int));
                if (!prons[i]) {
                    rc = fail(err, errlen, FG_ENOMEM, "out of memory");
                    break;
                }
                memcpy(prons[i], prons[j], (size_t)pron_len[j] * sizeof(int));
                pron_len[i] = pron_len[j];
                break;
            }
    }
    return rc;
}

/* espeak-ng's en-us IPA phoneme → ARPAbet (up to 2 phones).  Most come
 * back through fg_ipa_from_arpabet; these are espeak-ng's own. */
static int ipa_to_arpabet(const char *ipa, int out[2]) {
    char clean[64], *w = clean;
    fg_ipa_clean(ipa, clean, sizeof clean);
    /* Stress and length marks carry no phone identity here. */
    for (const char *r = clean; *r;) {
        if (!strncmp(r, "ˈ", 2) || !strncmp(r, "ˌ", 2) || !strncmp(r, "ː", 2)) {
            r += 2;
            continue;
        }
        *w++ = *r++;
    }
    *w = 0;
    static const char *const extra[][3] = {
        {"ɐ", "AH", NULL},   {"ɾ", "T", NULL},  {"ᵻ", "IH", NULL}, {"ɜ", "ER", NULL},   {"a", "AA", NULL},
        {"aɪə", "AY", "ER"}, {"əl", "AH", "L"}, {"o", "OW", NULL}, {"e", "EH", NULL},   {"ɑ", "AA", NULL},
        {"x", "HH", NULL},   {"r", "R", NULL},  {"ɹ", "R", NULL},  {"i", "IY", NULL},   {"ɪ", "IH", NULL},
        {"ɚ", "ER", NULL},   {"n̩", "AH", "N"},  {"ɬ", "L", NULL},  {"ɔ", "AO", NULL},   {"ʊ", "UH", NULL},
        {"iə", "IY", "AH"},  {"eə", "EH", "R"}, {"ʊə", "UH", "R"}, {"ɑɹ", "AA", "R"},   {"ɔɹ", "AO", "R"},
        {"ɪɹ", "IH", "R"},   {"ɛɹ", "EH", "R"}, {"ʊɹ", "UH", "R"}, {"aɪɚ", "AY", "ER"}, {"aʊ", "AW", NULL},
    };
    for (size_t i = 0; i < sizeof extra / sizeof *extra; i++)
        if (strcmp(clean, extra[i][0]) == 0) {
            out[0] = fg_sphinx_phone_id(extra[i][1]);
            out[1] = extra[i][2] ? fg_sphinx_phone_id(extra[i][2]) : -1;
            return 0;
        }
    for (size_t i = 0; i < N_PHONES; i++) {
        const char *p = fg_ipa_from_arpabet(arpabet[i], 0);
        if (p && strcmp(p, clean) == 0) {
            out[0] = (int)i;
            out[1] = -1;
            return 0;
        }
    }
    return -1;
}

int fg_sphinx_espeak_pron(const char *word, int **pron, int *len, char *err, size_t errlen) {
    fg_utterance u;
    *pron = NULL;
    *len = 0;
    int rc = fg_espeak_synth(word, "en-us", 175, 50, &u, err, errlen);
    if (rc != 0) return rc;
    int *p = malloc((2 * u.count + 1) * sizeof *p), k = 0;
    if (!p) {
        fg_utterance_free(&u);
        return fail(err, errlen, FG_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < u.count; i++) {
        int ph[2];
        if (u.phonemes[i].cls == FG_PH_PAUSE || ipa_to_arpabet(u.phonemes[i].symbol, ph) != 0) continue;
        p[k++] = ph[0];
        if (ph[1] >= 0) p[k++] = ph[1];
    }
    fg_utterance_free(&u);
    if (k == 0) {
        free(p);
        return 0;
    }
    *pron = p;
    *len = k;
    return 0;
}
