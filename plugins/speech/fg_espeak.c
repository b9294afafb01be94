/* fg_espeak — text → phonemes + audio with libespeak-ng.
 *
 * espeak-ng keeps global state (voice, rate, the callback), so every call
 * holds one process-wide mutex and the library is initialised once.
 * Timing: each phoneme event carries its start sample; the next event's
 * start is its end; the audio's end closes the last one.  Pauses arrive as
 * empty names; fg_utterance_finish merges and pads them. */
#include "fg_speech.h"

#include <espeak-ng/speak_lib.h>
#include <ctype.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static pthread_mutex_t espeak_mutex = PTHREAD_MUTEX_INITIALIZER;
static int espeak_rate = 0; /* sample rate after init, <= 0: not yet/failed */

typedef struct ev { size_t sample; int word; char name[32]; } ev;

typedef struct collect {
    int16_t *pcm;
    size_t n, cap;
    ev *evs;
    size_t nev, evcap;
    int word;   /* current 0-based word index */
    int failed; /* out of memory: stop synthesis */
} collect;

static int on_synth(short *wav, int numsamples, espeak_EVENT *events) {
    collect *c = events ? (collect *)events->user_data : NULL;
    if (!c) return 0;
    if (c->failed) return 1;
    if (numsamples > 0 && wav) {
        if (c->n + (size_t)numsamples > c->cap) {
            size_t ncap = c->cap ? c->cap : 65536;
            while (ncap < c->n + (size_t)numsamples) ncap *= 2;
            int16_t *p = realloc(c->pcm, ncap * sizeof *p);
            if (!p) { c->failed = 1; return 1; }
            c->pcm = p;
            c->cap = ncap;
        }
        memcpy(c->pcm + c->n, wav, (size_t)numsamples * sizeof *wav);
        c->n += (size_t)numsamples;
    }
    for (espeak_EVENT *e = events; e->type != espeakEVENT_LIST_TERMINATED; e++) {
        if (e->type == espeakEVENT_WORD) {
            c->word = e->id.number - 1;
        } else if (e->type == espeakEVENT_PHONEME) {
            if (c->nev == c->evcap) {
                size_t ncap = c->evcap ? 2 * c->evcap : 256;
                ev *p = realloc(c->evs, ncap * sizeof *p);
                if (!p) { c->failed = 1; return 1; }
                c->evs = p;
                c->evcap = ncap;
            }
            ev *x = &c->evs[c->nev++];
            x->sample = e->sample > 0 ? (size_t)e->sample : 0;
            x->word = c->word;
            /* Names are at most 8 bytes and not always terminated. */
            char raw[9];
            memcpy(raw, e->id.string, 8);
            raw[8] = 0;
            fg_ipa_clean(raw, x->name, sizeof x->name);
        }
    }
    return 0;
}

static int only_space(const char *s) {
    for (; *s; s++)
        if (!isspace((unsigned char)*s)) return 0;
    return 1;
}

/* With the mutex held: initialise once. */
static int ensure_init(void) {
    if (espeak_rate == 0) {
        espeak_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL,
                                        espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_PHONEME_IPA |
                                            espeakINITIALIZE_DONT_EXIT);
        if (espeak_rate <= 0) espeak_rate = -1;
    }
    return espeak_rate > 0;
}

static void voice_error(const char *voice, char *err, size_t errlen) {
    snprintf(err, errlen, "espeak-ng: unknown voice \"%s\" (try \"en-us\", \"en\", \"de\", \"es\"; "
             "`espeak-ng --voices` lists them)", voice);
}

int fg_espeak_check_voice(const char *voice, char *err, size_t errlen) {
    int rc = FG_OK;
    pthread_mutex_lock(&espeak_mutex);
    if (!ensure_init()) {
        snprintf(err, errlen, "espeak-ng: the library could not be initialised (is espeak-ng-data installed?)");
        rc = FG_EINTERNAL;
    } else if (!voice || !*voice || espeak_SetVoiceByName(voice) != EE_OK) {
        voice_error(voice ? voice : "", err, errlen);
        rc = FG_EINVAL;
    }
    pthread_mutex_unlock(&espeak_mutex);
    return rc;
}

int fg_espeak_synth(const char *text, const char *voice, int rate_wpm, int pitch,
                    fg_utterance *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    if (!text || only_space(text)) {
        snprintf(err, errlen, "espeak-ng: text is empty: give the line to speak");
        return FG_EINVAL;
    }
    size_t len = strlen(text);
    if (len > FG_SPEECH_MAX_TEXT) {
        snprintf(err, errlen, "espeak-ng: text is %zu bytes long; the limit is %d (about 12 minutes of "
                 "speech): split it into several lines", len, FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    if (!voice || !*voice) voice = "en-us";
    if (rate_wpm < 80 || rate_wpm > 450 || pitch < 0 || pitch > 99) {
        snprintf(err, errlen, "espeak-ng: rate %d (80..450 words/min) or pitch %d (0..99) out of range",
                 rate_wpm, pitch);
        return FG_EINVAL;
    }
    collect c;
    memset(&c, 0, sizeof c);
    int rc = FG_OK;
    pthread_mutex_lock(&espeak_mutex);
    if (!ensure_init()) {
        snprintf(err, errlen, "espeak-ng: the library could not be initialised (is espeak-ng-data installed?)");
        rc = FG_EINTERNAL;
        goto unlock;
    }
    espeak_SetSynthCallback(on_synth);
    if (espeak_SetVoiceByName(voice) != EE_OK) {
        voice_error(voice, err, errlen);
        rc = FG_EINVAL;
        goto unlock;
    }
    espeak_SetParameter(espeakRATE, rate_wpm, 0);
    espeak_SetParameter(espeakPITCH, pitch, 0);
    if (espeak_Synth(text, len + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, NULL, &c) != EE_OK ||
        espeak_Synchronize() != EE_OK) {
        snprintf(err, errlen, "espeak-ng: synthesis failed");
        rc = FG_EINTERNAL;
        goto unlock;
    }
    out->sample_rate = espeak_rate;
unlock:
    pthread_mutex_unlock(&espeak_mutex);
    if (rc == FG_OK && c.failed) {
        snprintf(err, errlen, "espeak-ng: out of memory");
        rc = FG_ENOMEM;
    }
    if (rc != FG_OK) goto done;
    snprintf(out->language, sizeof out->language, "%s", voice);
    out->sample_count = c.n;
    out->samples = malloc((c.n ? c.n : 1) * sizeof *out->samples);
    if (!out->samples) { snprintf(err, errlen, "espeak-ng: out of memory"); rc = FG_ENOMEM; goto done; }
    for (size_t i = 0; i < c.n; i++) out->samples[i] = (float)c.pcm[i] * (1.0f / 32768.0f);
    double sr = out->sample_rate, T = (double)c.n / sr;
    int spoken = 0;
    for (size_t i = 0; i < c.nev; i++) {
        size_t a = c.evs[i].sample, b = i + 1 < c.nev ? c.evs[i + 1].sample : c.n;
        if (a > c.n) a = c.n;
        if (b > c.n) b = c.n;
        if (b < a) b = a;
        if (fg_utterance_push(out, c.evs[i].name, a / sr, b / sr, c.evs[i].word) != 0) {
            snprintf(err, errlen, "espeak-ng: out of memory");
            rc = FG_ENOMEM;
            goto done;
        }
        if (out->phonemes[out->count - 1].cls != FG_PH_PAUSE) spoken = 1;
    }
    if (!spoken) {
        snprintf(err, errlen, "espeak-ng: the text has nothing to speak (no phonemes)");
        rc = FG_EINVAL;
        goto done;
    }
    rc = fg_utterance_finish(out, T, "espeak-ng", err, errlen);
done:
    free(c.pcm);
    free(c.evs);
    if (rc != FG_OK) fg_utterance_free(out);
    return rc;
}
