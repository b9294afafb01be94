/* fg_speech plugin: the node types over fg_speech_core.
 *   fg.tts.espeak/1, fg.tts.flite/1, fg.speech.recorded/1 → phonemes, audio
 *   fg.viseme.spline/1: phonemes → alpha (F × 6), motion (marker space) */
#include <facegraph/plugin.h>

#include "fg_capture_layout.h"
#include "fg_speech.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ */
/* Shared: utterance → buffers                                         */

static int emit_utterance(const fg_utterance *u, const char *text, fg_buffer **outputs, const fg_host *h) {
    fg_phonemes *ph = (fg_phonemes *)h->buffer_new(h, FG_TYPE_PHONEMES);
    fg_audio *au = (fg_audio *)h->buffer_new(h, FG_TYPE_AUDIO);
    if (!ph || !au) goto nomem;
    outputs[0] = &ph->header;
    outputs[1] = &au->header;
    ph->duration = u->duration;
    ph->count = u->count;
    ph->items = h->buffer_alloc(h, &ph->header, (u->count ? u->count : 1) * sizeof *ph->items);
    if (!ph->items) goto nomem;
    for (size_t i = 0; i < u->count; i++) {
        ph->items[i] = u->phonemes[i];
        ph->items[i].symbol = h->buffer_strdup(h, &ph->header, u->phonemes[i].symbol);
        if (!ph->items[i].symbol) goto nomem;
    }
    if (text && *text && !(ph->text = h->buffer_strdup(h, &ph->header, text))) goto nomem;
    if (u->language[0] && !(ph->language = h->buffer_strdup(h, &ph->header, u->language))) goto nomem;
    au->sample_rate = u->sample_rate;
    au->count = u->sample_count;
    au->samples = h->buffer_alloc(h, &au->header, (u->sample_count ? u->sample_count : 1) * sizeof(float));
    if (!au->samples) goto nomem;
    if (u->sample_count) memcpy(au->samples, u->samples, u->sample_count * sizeof(float));
    return FG_OK;
nomem:
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

static void warn_to_host(void *ctx, const char *msg) {
    const fg_host *h = ctx;
    h->log(h, FG_LOG_WARN, "%s", msg);
}

static const fg_port_desc speech_outputs[] = {
    {sizeof(fg_port_desc), "phonemes", FG_TYPE_PHONEMES, 0,
     "Timed phonemes (IPA, class, word) covering [0, T]; T = the audio's length."},
    {sizeof(fg_port_desc), "audio", FG_TYPE_AUDIO, 0, "The speech audio, mono."},
};

static int check_text(const fg_params *p, const fg_host *h) {
    const fg_param_value *t = fg_param(p, "text");
    const char *s = t && t->s ? t->s : "";
    const char *q = s;
    while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r') q++;
    if (!*q) {
        h->error(h, "params.text", "text is empty: give the line to speak");
        return FG_EINVAL;
    }
    if (strlen(s) > FG_SPEECH_MAX_TEXT) {
        h->error(h, "params.text", "text is %zu bytes long; the limit is %d (about 12 minutes of speech): "
                 "split it into several lines", strlen(s), FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* ------------------------------------------------------------------ */
/* fg.tts.espeak/1                                                     */

static const fg_param_desc espeak_params[] = {
    {sizeof(fg_param_desc), "text", FG_PARAM_STRING, 1, NULL, 1, 0, NULL,
     "The line to speak (UTF-8). Punctuation makes pauses.", NULL},
    {sizeof(fg_param_desc), "voice", FG_PARAM_STRING, 0, "\"en-us\"", 1, 0, NULL,
     "espeak-ng voice or language, e.g. en-us, en, de, es, fr (`espeak-ng --voices`).", NULL},
    {sizeof(fg_param_desc), "rate", FG_PARAM_INT, 0, "175", 80, 450, "words/min", "Speaking rate.", NULL},
    {sizeof(fg_param_desc), "pitch", FG_PARAM_INT, 0, "50", 0, 99, NULL, "Base pitch, 0-99.", NULL},
};

/* Validation synthesizes the line: an unknown voice or a text espeak-ng
 * cannot speak is invalid input (exit 2) found before anything runs, and
 * process() takes the result from here, so a run starts espeak-ng once —
 * the engine's own cost, not twice it.  A few recent lines are kept (the
 * editor validates on every change); long ones are not kept. */
#define TTS_CACHE_SLOTS 4
#define TTS_CACHE_MAX_SAMPLES ((size_t)22050 * 120)

typedef struct tts_cached {
    char *key;
    fg_utterance u;
    unsigned long used;
} tts_cached;

static pthread_mutex_t tts_cache_lock = PTHREAD_MUTEX_INITIALIZER;
static tts_cached tts_cache[TTS_CACHE_SLOTS];
static unsigned long tts_cache_clock;

__attribute__((destructor)) static void tts_cache_clear(void) {
    for (int i = 0; i < TTS_CACHE_SLOTS; i++) {
        free(tts_cache[i].key);
        fg_utterance_free(&tts_cache[i].u);
        tts_cache[i].key = NULL;
    }
}

/* "rate pitch voice\x1ftext": everything the synthesis depends on. */
static char *tts_key(const fg_params *p) {
    const char *text = fg_param(p, "text")->s, *voice = fg_param(p, "voice")->s;
    size_t n = strlen(text) + strlen(voice) + 64;
    char *k = malloc(n);
    if (k) snprintf(k, n, "%lld %lld %s\x1f%s", (long long)fg_param(p, "rate")->i, (long long)fg_param(p, "pitch")->i,
                    voice, text);
    return k;
}

/* 1 if the line for key is kept (and mark it used), else 0. */
static int tts_cache_has(const char *key) {
    int found = 0;
    pthread_mutex_lock(&tts_cache_lock);
    for (int i = 0; i < TTS_CACHE_SLOTS && !found; i++)
        if (tts_cache[i].key && strcmp(tts_cache[i].key, key) == 0) {
            found = 1;
            tts_cache[i].used = ++tts_cache_clock;
        }
    pthread_mutex_unlock(&tts_cache_lock);
    return found;
}

/* Keep *u (taken over: *u is left empty) in the least recently used slot;
 * a line too long to keep, or no memory for the key: freed. */
static void tts_cache_put(const char *key, fg_utterance *u) {
    fg_utterance c = *u;
    memset(u, 0, sizeof *u);
    char *k = c.sample_count <= TTS_CACHE_MAX_SAMPLES ? malloc(strlen(key) + 1) : NULL;
    if (!k) { fg_utterance_free(&c); return; }
    strcpy(k, key);
    pthread_mutex_lock(&tts_cache_lock);
    int slot = -1;
    for (int i = 0; i < TTS_CACHE_SLOTS && slot < 0; i++) /* the same line (two threads raced) */
        if (tts_cache[i].key && strcmp(tts_cache[i].key, key) == 0) slot = i;
    for (int i = 0; i < TTS_CACHE_SLOTS && slot < 0; i++) /* a free slot */
        if (!tts_cache[i].key) slot = i;
    if (slot < 0) { /* the least recently used */
        slot = 0;
        for (int i = 1; i < TTS_CACHE_SLOTS; i++)
            if (tts_cache[i].used < tts_cache[slot].used) slot = i;
    }
    free(tts_cache[slot].key);
    fg_utterance_free(&tts_cache[slot].u);
    tts_cache[slot].key = k;
    tts_cache[slot].u = c;
    tts_cache[slot].used = ++tts_cache_clock;
    pthread_mutex_unlock(&tts_cache_lock);
}

/* Synthesize the line into *u; errors name the param they come from. */
static int espeak_line(const fg_params *p, fg_utterance *u, const fg_host *h) {
    char err[512];
    int rc = fg_espeak_synth(fg_param(p, "text")->s, fg_param(p, "voice")->s, (int)fg_param(p, "rate")->i,
                             (int)fg_param(p, "pitch")->i, u, err, sizeof err);
    if (rc != FG_OK) h->error(h, strstr(err, "voice") ? "params.voice" : "params.text", "%s", err);
    return rc;
}

static int espeak_validate(const fg_params *p, const fg_host *h) {
    if (check_text(p, h) != FG_OK) return FG_EINVAL;
    char *key = tts_key(p);
    if (!key) { h->error(h, NULL, "out of memory"); return FG_ENOMEM; }
    int rc = FG_OK;
    if (!tts_cache_has(key)) {
        fg_utterance u;
        rc = espeak_line(p, &u, h);
        if (rc == FG_OK) tts_cache_put(key, &u);
    }
    free(key);
    return rc;
}

static int espeak_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)in;
    const char *text = fg_param(p, "text")->s;
    char *key = tts_key(p);
    if (!key) { h->error(h, NULL, "out of memory"); return FG_ENOMEM; }
    /* Usually validate() just synthesized this line: emit it straight from
     * the cache (one copy, into the output buffers). */
    int rc = FG_EINVAL, found = 0;
    pthread_mutex_lock(&tts_cache_lock);
    for (int i = 0; i < TTS_CACHE_SLOTS && !found; i++)
        if (tts_cache[i].key && strcmp(tts_cache[i].key, key) == 0) {
            found = 1;
            tts_cache[i].used = ++tts_cache_clock;
            rc = emit_utterance(&tts_cache[i].u, text, out, h);
        }
    pthread_mutex_unlock(&tts_cache_lock);
    free(key);
    if (found) return rc;
    fg_utterance u;
    rc = espeak_line(p, &u, h);
    if (rc != FG_OK) return rc;
    rc = emit_utterance(&u, text, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc espeak_node = {
    sizeof(fg_node_desc), "fg.tts.espeak", 1, 0, "espeak-ng TTS", "speech",
    "Text to speech with espeak-ng: timed IPA phonemes and 22050 Hz audio; 100+ languages.",
    4, espeak_params, 0, NULL, 2, speech_outputs, NULL, espeak_validate, NULL, espeak_process, NULL};

/* ------------------------------------------------------------------ */
/* fg.tts.flite/1                                                      */

static const char *const flite_voice_labels[] = {"slt", "kal", "kal16", "rms", "awb", NULL};
static const fg_param_desc flite_params[] = {
    {sizeof(fg_param_desc), "text", FG_PARAM_STRING, 1, NULL, 1, 0, NULL, "The line to speak (English).", NULL},
    {sizeof(fg_param_desc), "voice", FG_PARAM_ENUM, 0, "\"slt\"", 1, 0, NULL,
     "Flite voice: slt (female), kal, kal16, rms, awb (male).", flite_voice_labels},
};

static int flite_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    (void)in;
    char err[512];
    fg_utterance u;
    const char *text = fg_param(p, "text")->s;
    int rc = fg_flite_synth(text, fg_param(p, "voice")->s, &u, err, sizeof err);
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        return rc;
    }
    rc = emit_utterance(&u, text, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc flite_node = {
    sizeof(fg_node_desc), "fg.tts.flite", 1, 0, "Flite TTS", "speech",
    "Text to speech with Flite's US English voices: timed phonemes (mapped to IPA) and audio.",
    2, flite_params, 0, NULL, 2, speech_outputs, NULL, check_text, NULL, flite_process, NULL};

/* ------------------------------------------------------------------ */
/* fg.speech.recorded/1                                                */

static const char *const format_labels[] = {"auto", "textgrid", "json", "rhubarb_tsv", "rhubarb_json", NULL};
static const fg_param_desc recorded_params[] = {
    {sizeof(fg_param_desc), "audio", FG_PARAM_PATH, 1, NULL, 1, 0, NULL,
     "The recorded line: WAV, FLAC or anything libsndfile reads (mixed to mono).", NULL},
    {sizeof(fg_param_desc), "alignment", FG_PARAM_PATH, 1, NULL, 1, 0, NULL,
     "Its phoneme alignment: Praat TextGrid (Montreal Forced Aligner), JSON "
     "{\"phonemes\":[{\"symbol\",\"start\",\"end\"}]}, or Rhubarb Lip Sync TSV/JSON cues.", NULL},
    {sizeof(fg_param_desc), "format", FG_PARAM_ENUM, 0, "\"auto\"", 1, 0, NULL,
     "Alignment format; auto tells them apart by content.", format_labels},
    {sizeof(fg_param_desc), "tier", FG_PARAM_STRING, 0, "\"\"", 1, 0, NULL,
     "TextGrid tier with the phones; empty: the tier named \"phones\" (or ending in it).", NULL},
    {sizeof(fg_param_desc), "text", FG_PARAM_STRING, 0, "\"\"", 1, 0, NULL,
     "The words spoken, passed on with the phonemes (optional).", NULL},
};

/* Load the line once before anything runs, so that a bad file is invalid
 * input (exit 2) naming the param, not a failure half-way through a run. */
static int recorded_validate(const fg_params *p, const fg_host *h) {
    char err[768];
    fg_utterance u;
    memset(&u, 0, sizeof u); /* fg_audio_read fills only the audio */
    if (fg_audio_read(fg_param(p, "audio")->s, &u, err, sizeof err) != FG_OK) {
        h->error(h, "params.audio", "%s", err);
        return FG_EINVAL;
    }
    fg_utterance_free(&u);
    if (fg_recorded_load(fg_param(p, "audio")->s, fg_param(p, "alignment")->s, (int)fg_param(p, "format")->i,
                         fg_param(p, "tier")->s, &u, NULL, NULL, err, sizeof err) != FG_OK) {
        h->error(h, "params.alignment", "%s", err);
        return FG_EINVAL;
    }
    fg_utterance_free(&u);
    return FG_OK;
}

static int recorded_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                            const fg_host *h) {
    (void)inst;
    (void)in;
    char err[768];
    fg_utterance u;
    int rc = fg_recorded_load(fg_param(p, "audio")->s, fg_param(p, "alignment")->s,
                              (int)fg_param(p, "format")->i, fg_param(p, "tier")->s, &u, warn_to_host,
                              (void *)h, err, sizeof err);
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        return rc;
    }
    rc = emit_utterance(&u, fg_param(p, "text")->s, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc recorded_node = {
    sizeof(fg_node_desc), "fg.speech.recorded", 1, 0, "Recorded line", "speech",
    "A voice actor's recording plus its phoneme alignment, as the same outputs as a TTS source.",
    5, recorded_params, 0, NULL, 2, speech_outputs, NULL, recorded_validate, NULL, recorded_process, NULL};

/* ------------------------------------------------------------------ */
/* fg.viseme.spline/1                                                  */

static const fg_param_desc spline_params[] = {
    {sizeof(fg_param_desc), "fps", FG_PARAM_FLOAT, 0, "100", 1, 1000, "Hz",
     "Frame rate of the α track and the motion.", NULL},
};
static const fg_port_desc spline_inputs[] = {
    {sizeof(fg_port_desc), "phonemes", FG_TYPE_PHONEMES, 0, "Timed phonemes from a speech source."},
};
static const fg_port_desc spline_outputs[] = {
    {sizeof(fg_port_desc), "alpha", FG_TYPE_TRACK, 0, "Viseme parameters α (frames × 6)."},
    {sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 0,
     "Mouth motion in marker space: 6 viseme basis shapes + the mean (weight 1)."},
};

static int spline_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    char err[256];
    fg_viseme_model *m = h->alloc(h, sizeof *m);
    if (!m) { h->error(h, NULL, "out of memory"); return FG_ENOMEM; }
    if (fg_viseme_model_prebuilt(m, err, sizeof err) != 0) {
        h->free(h, m);
        h->error(h, NULL, "%s", err);
        return FG_EINTERNAL;
    }
    h->log(h, FG_LOG_DEBUG, "viseme model: %zu samples, 6 parameters cover %.2f %% of the variance",
           m->samples, 100.0 * m->covered);
    *inst = m;
    return FG_OK;
}

static void spline_destroy(void *inst, const fg_host *h) {
    if (!inst) return;
    fg_viseme_model_free(inst);
    h->free(h, inst);
}

static int spline_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    const fg_viseme_model *m = inst;
    const fg_phonemes *ph = (const fg_phonemes *)in[0];
    double fps = fg_param(p, "fps")->f, T = ph->duration;
    enum { P = FG_VISEME_PARAMS, J = FG_VISEME_PARAMS + 1 };
    if (!(T >= 0) || !isfinite(T) || T * fps > 1e8) {
        h->error(h, "inputs.phonemes", "speech duration %g s at %g fps is not a usable length", T, fps);
        return FG_EINVAL;
    }
    size_t frames = (size_t)floor(T * fps + 1e-9) + 1;
    fg_viseme_knot *knots = h->alloc(h, FG_VISEME_KNOTS_MAX(ph->count) * sizeof *knots);
    fg_track *tr = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    int rc = FG_ENOMEM;
    if (!knots || !tr || !mo) goto fail;
    out[0] = &tr->header;
    out[1] = &mo->header;
    size_t nk = fg_viseme_knots(ph->items, ph->count, T, m, knots);
    tr->fps = fps;
    tr->frames = frames;
    tr->channels = P;
    tr->data = h->buffer_alloc(h, &tr->header, frames * P * sizeof(float));
    const char **names = h->buffer_alloc(h, &tr->header, P * sizeof(char *));
    if (!tr->data || !names) goto fail;
    for (int c = 0; c < P; c++) {
        char nm[16];
        snprintf(nm, sizeof nm, "alpha%d", c + 1);
        if (!(names[c] = h->buffer_strdup(h, &tr->header, nm))) goto fail;
    }
    tr->names = names;
    if (fg_viseme_spline_eval(knots, nk, m, fps, frames, tr->data) != 0) goto fail;

    mo->space = FG_SPACE_MARKERS;
    mo->fps = fps;
    mo->frames = frames;
    mo->shape_count = J;
    mo->dim = m->dim;
    mo->shapes = h->buffer_alloc(h, &mo->header, J * m->dim * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, frames * J * sizeof(float));
    const char **snames = h->buffer_alloc(h, &mo->header, J * sizeof(char *));
    mo->shape_region = h->buffer_alloc(h, &mo->header, J * sizeof(int32_t));
    if (!mo->shapes || !mo->weights || !snames || !mo->shape_region) goto fail;
    memcpy(mo->shapes, m->basis, P * m->dim * sizeof(float));
    memcpy(mo->shapes + P * m->dim, m->mean, m->dim * sizeof(float));
    for (int j = 0; j < J; j++) {
        char nm[24];
        if (j < P) snprintf(nm, sizeof nm, "viseme.pc%d", j + 1);
        else snprintf(nm, sizeof nm, "viseme.mean");
        if (!(snames[j] = h->buffer_strdup(h, &mo->header, nm))) goto fail;
        mo->shape_region[j] = -1;
    }
    mo->shape_names = snames;
    for (size_t f = 0; f < frames; f++) {
        memcpy(&mo->weights[f * J], &tr->data[f * P], P * sizeof(float));
        mo->weights[f * J + P] = 1.0f;
    }
    h->free(h, knots);
    return FG_OK;
fail:
    h->free(h, knots);
    h->error(h, NULL, "out of memory");
    return rc;
}

static const fg_node_desc spline_node = {
    sizeof(fg_node_desc), "fg.viseme.spline", 1, 0, "Viseme spline", "speech",
    "Visual speech (paper §IV): viseme α knots per phoneme, natural cubic spline, as a marker motion.",
    1, spline_params, 1, spline_inputs, 2, spline_outputs, NULL, NULL, spline_create, spline_process,
    spline_destroy};

static const fg_node_desc *const nodes[] = {&espeak_node, &flite_node, &recorded_node, &spline_node};
FG_PLUGIN("fg.speech", "1.0.0", "Speech sources (espeak-ng, Flite, recorded lines) and the viseme spline",
          nodes, 4, NULL, 0);
