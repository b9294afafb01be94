/* fg_speech plugin: the node types over fg_speech_core.
 *   fg.tts.espeak/1 → phonemes, audio
 *   fg.viseme.spline/1: phonemes → alpha (F × 6), motion (marker space)
 * Flite (fg_flite.so) and recorded lines (fg_recorded.so) are plugins of
 * their own, so this file loads no TTS or audio library: libespeak-ng is
 * loaded at the first synthesis (fg_espeak_lib.h), and the viseme model
 * is compiled in (no LAPACK).  Validating a graph that speaks costs
 * ~1 ms here. */
#include <facegraph/plugin.h>

#include "fg_capture_layout.h"
#include "fg_speech_nodes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ */
/* fg.tts.espeak/1                                                     */

static const fg_param_desc espeak_params[] = {
    FG_PARAM_STRING_REQUIRED("text", "The line to speak (UTF-8). Punctuation makes pauses."),
    FG_PARAM_STRING(
        "voice", "en-us",
        "espeak-ng voice or language, e.g. en-us, en, de, es, fr, a file like gmw/en-US, a variant like en-us+f3 "
        "(`espeak-ng --voices`)."),
    FG_PARAM_INT("rate", "175", 80, 450, "words/min", "Speaking rate."),
    FG_PARAM_INT("pitch", "50", 0, 99, NULL, "Base pitch, 0-99."),
};

/* Validation synthesizes nothing: the text's length and the voice are
 * checked here (the voice against espeak-ng's voice list, kept in the
 * cache dir: no espeak-ng loaded), the rest when process() synthesizes.
 * If the list cannot be made (espeak-ng missing), the voice is left to
 * process(), which then fails with the reason. */
static int espeak_validate(const fg_params *p, const fg_host *h) {
    if (fg_speech_check_text(p, h) != FG_OK) return FG_EINVAL;
    char err[512];
    int rc = fg_espeak_voice_known(fg_param(p, "voice")->s, h->cache_dir(h), err, sizeof err);
    if (rc == FG_EINVAL) {
        h->error(h, "params.voice", "%s", err);
        return FG_EINVAL;
    }
    if (rc != FG_OK) h->log(h, FG_LOG_DEBUG, "voice not checked: %s", err);
    return FG_OK;
}

/* A file the output depends on that no parameter names: the host then
 * re-runs the node when it changes (hosts before ABI 1.1 cannot). */
static void note_file(void *ctx, const char *path) {
    const fg_host *h = ctx;
    if (h->depends_on_file(h, path) != FG_OK) h->log(h, FG_LOG_DEBUG, "cannot track %s", path);
}

/* An environment variable the output depends on (hosts before ABI 1.2
 * cannot track them). */
static void note_env(void *ctx, const char *name) {
    const fg_host *h = ctx;
    if (h->depends_on_env(h, name) != FG_OK) h->log(h, FG_LOG_DEBUG, "cannot track $%s", name);
}

/* The samples go straight into the audio output buffer. */
typedef struct audio_sink {
    const fg_host *h;
    fg_audio *au;
} audio_sink;

static float *sink_alloc(void *ctx, size_t count) {
    audio_sink *s = ctx;
    return s->h->buffer_alloc(s->h, &s->au->header, (count ? count : 1) * sizeof(float));
}

/* The synthesis child starts from the params alone: it synthesizes while
 * the host checks the rest of the graph and runs the nodes that do not
 * need speech; process() collects it.  The instance is the job. */
static int espeak_start(const fg_params *p, void **inst, const fg_host *h) {
    char err[512];
    *inst = fg_espeak_begin(fg_param(p, "text")->s, fg_param(p, "voice")->s, (int)fg_param(p, "rate")->i,
                            (int)fg_param(p, "pitch")->i, err, sizeof err);
    if (*inst) return FG_OK;
    h->error(h, NULL, "%s", err);
    return FG_EINVAL;
}

static void espeak_destroy(void *inst, const fg_host *h) {
    (void)h;
    fg_espeak_job_free(inst); /* stops the child if process() did not collect it */
}

static int espeak_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)in;
    const char *text = fg_param(p, "text")->s;
    audio_sink sink = {h, (fg_audio *)h->buffer_new(h, FG_TYPE_AUDIO)};
    if (!sink.au) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[1] = &sink.au->header;
    char err[512];
    fg_utterance u;
    int rc;
    /* The files espeak-ng reads, named while a synthesis started ahead is
     * still at work (a few hundred stat calls). */
    if (FG_HOST_HAS(h, depends_on_file) &&
        fg_espeak_voice_files(fg_param(p, "voice")->s, h->cache_dir(h), note_file, (void *)h) != FG_OK)
        h->log(h, FG_LOG_DEBUG, "the voice's files are not known: not tracked");
    if (FG_HOST_HAS(h, depends_on_env)) fg_espeak_voice_env(fg_param(p, "voice")->s, note_env, (void *)h);
    if (inst) { /* started by espeak_start: collected here, freed by destroy */
        rc = fg_espeak_finish_into(inst, sink_alloc, &sink, &u, err, sizeof err);
    } else {
        rc = fg_espeak_synth_into(text, fg_param(p, "voice")->s, (int)fg_param(p, "rate")->i,
                                  (int)fg_param(p, "pitch")->i, sink_alloc, &sink, &u, err, sizeof err);
    }
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        return rc;
    }
    sink.au->sample_rate = u.sample_rate;
    sink.au->count = u.sample_count;
    sink.au->samples = u.samples;
    rc = fg_speech_emit_phonemes(&u, text, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc espeak_node =
    FG_NODE("fg.tts.espeak", 1, 0, "espeak-ng TTS", "speech",
            "Text to speech with espeak-ng: timed IPA phonemes and 22050 Hz audio; 100+ languages. Validation checks "
            "the text's length and the voice (exit 2); what only synthesis finds - text with nothing to speak, a line "
            "that does not finish in time or gives over 2 hours of audio, espeak-ng missing - fails the run (exit 1).",
            FG_NODE_PARAMS(espeak_params), FG_NODE_OUTPUTS(fg_speech_source_outputs), .validate = espeak_validate,
            .process = espeak_process, .destroy = espeak_destroy, .start = espeak_start);

/* ------------------------------------------------------------------ */
/* fg.viseme.spline/1                                                  */

static const fg_param_desc spline_params[] = {
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz", "Frame rate of the α track and the motion."),
};
static const fg_port_desc spline_inputs[] = {
    FG_INPUT("phonemes", FG_TYPE_PHONEMES, "Timed phonemes from a speech source."),
};
static const fg_port_desc spline_outputs[] = {
    FG_OUTPUT("alpha", FG_TYPE_TRACK, "Viseme parameters α (frames × 6)."),
    FG_OUTPUT("motion", FG_TYPE_MOTION, "Mouth motion in marker space: 6 viseme basis shapes + the mean (weight 1)."),
};

static int spline_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    char err[256];
    fg_viseme_model *m = h->alloc(h, sizeof *m);
    if (!m) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    if (fg_viseme_model_prebuilt(m, err, sizeof err) != 0) {
        h->free(h, m);
        h->error(h, NULL, "%s", err);
        return FG_EINTERNAL;
    }
    h->log(h, FG_LOG_DEBUG, "viseme model: %zu samples, 6 parameters cover %.2f %% of the variance", m->samples,
           100.0 * m->covered);
    *inst = m;
    return FG_OK;
}

static void spline_destroy(void *inst, const fg_host *h) {
    if (!inst) return;
    fg_viseme_model_free(inst);
    h->free(h, inst);
}

/* Below the capture rate a frame is longer than a short /p b m/: sampled
 * plainly, the spline's lip closure or a vowel's widest opening can fall
 * between two frames and never show.  So the closures' knots (the spline
 * passes through their α) go whole onto their nearest frames first; then,
 * channel by channel, each turning point of the spline sampled 4× finer
 * (standing out by 2 % of the channel's range) goes onto its nearest frame
 * not yet taken for that channel (or the other neighbour).  fine holds
 * 4·(frames − 1) + 1 rows; taken frames × P bytes, zeroed. */
enum { SNAP_FINE = 4 };

static int snap_frame(double x, size_t frames, const unsigned char *taken, size_t stride) {
    size_t near = (size_t)llround(x), other = x < (double)near ? near - 1 : near + 1;
    if (near < frames && !taken[near * stride]) return (int)near;
    if (other < frames && !taken[other * stride]) return (int)other;
    return -1;
}

static void snap_extrema(const fg_viseme_knot *k, size_t nk, double fps, size_t frames, const float *fine,
                         unsigned char *taken, float *alpha) {
    enum { P = FG_VISEME_PARAMS };
    for (size_t i = 0; i < nk; i++) {
        if (k[i].viseme != FG_VIS_PP || !(k[i].t >= 0)) continue;
        int at = snap_frame(k[i].t * fps, frames, taken, P);
        if (at < 0) continue;
        for (int c = 0; c < P; c++) {
            alpha[(size_t)at * P + (size_t)c] = (float)k[i].alpha[c];
            taken[(size_t)at * P + (size_t)c] = 1;
        }
    }
    size_t n = SNAP_FINE * (frames - 1) + 1;
    for (int c = 0; c < P; c++) {
        float lo = fine[c], hi = fine[c];
        for (size_t f = 1; f < n; f++) lo = fminf(lo, fine[f * P + (size_t)c]), hi = fmaxf(hi, fine[f * P + (size_t)c]);
        double floor_ = 0.02 * (double)(hi - lo);
        for (size_t f = 1; f + 1 < n; f++) {
            float v = fine[f * P + (size_t)c], a = fine[(f - 1) * P + (size_t)c], b = fine[(f + 1) * P + (size_t)c];
            int turn = (v > a && v >= b) || (v < a && v <= b);
            if (!turn) continue;
            /* Prominence against the range of the neighbouring output frames. */
            size_t f0 = f >= SNAP_FINE * 2 ? f - SNAP_FINE * 2 : 0,
                   f1 = f + SNAP_FINE * 2 < n ? f + SNAP_FINE * 2 : n - 1;
            float around = v > a ? fminf(fine[f0 * P + (size_t)c], fine[f1 * P + (size_t)c])
                                 : fmaxf(fine[f0 * P + (size_t)c], fine[f1 * P + (size_t)c]);
            if (fabs(v - around) < floor_) continue;
            int at = snap_frame((double)f / SNAP_FINE, frames, taken + c, P);
            if (at < 0) continue;
            alpha[(size_t)at * P + (size_t)c] = v;
            taken[(size_t)at * P + (size_t)c] = 1;
        }
    }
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
    /* A few curves from a line's phonemes: computed again in less time
     * than a disk cache entry takes to write and read back. */
    if (FG_HOST_HAS(h, keep_in_memory)) h->keep_in_memory(h);
    size_t frames = fg_frame_count(T, fps);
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
    if (fps < 100 && frames > 1) {
        size_t n = SNAP_FINE * (frames - 1) + 1;
        unsigned char *taken = h->alloc(h, frames * P);
        float *fine = h->alloc(h, n * P * sizeof *fine);
        int bad = !taken || !fine || fg_viseme_spline_eval(knots, nk, m, fps * SNAP_FINE, n, fine) != 0;
        if (!bad) {
            memset(taken, 0, frames * P);
            snap_extrema(knots, nk, fps, frames, fine, taken, tr->data);
        }
        h->free(h, taken);
        h->free(h, fine);
        if (bad) goto fail;
    }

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

static const fg_node_desc spline_node =
    FG_NODE("fg.viseme.spline", 1, 0, "Viseme spline", "speech",
            "Visual speech (paper §IV): viseme α knots per phoneme, natural cubic spline, as a marker motion.",
            FG_NODE_PARAMS(spline_params), FG_NODE_INPUTS(spline_inputs), FG_NODE_OUTPUTS(spline_outputs),
            .create = spline_create, .process = spline_process, .destroy = spline_destroy);

static const fg_node_desc *const nodes[] = {&espeak_node, &spline_node};
FG_PLUGIN("fg.speech", "1.0.0", "espeak-ng text to speech and the viseme spline", nodes, 2, NULL, 0);
