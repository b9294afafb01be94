/* fg_recorded plugin: fg.speech.recorded/1 → phonemes, audio.  Its own
 * plugin file: libsndfile brings FLAC, Vorbis, Opus, MPEG and LAME with it. */
#include <facegraph/plugin.h>

#include "fg_speech_nodes.h"

#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------ */
/* fg.speech.recorded/1                                                */

static const char *const format_labels[] = {"auto", "textgrid", "json", "rhubarb_tsv", "rhubarb_json", NULL};
static const fg_param_desc recorded_params[] = {
    FG_PARAM_PATH_REQUIRED(
        "audio", "The recorded line: WAV, FLAC or anything libsndfile reads (mixed to mono), 8-192 kHz, at most "
                 "an hour; NaN, infinite or absurd samples (beyond 100) are refused."),
    FG_PARAM_PATH_REQUIRED("alignment",
                           "Its phoneme alignment: Praat TextGrid (Montreal Forced Aligner), JSON "
                           "{\"phonemes\":[{\"symbol\",\"start\",\"end\"}]}, or Rhubarb Lip Sync TSV/JSON cues."),
    FG_PARAM_ENUM("format", "auto", format_labels, "Alignment format; auto tells them apart by content."),
    FG_PARAM_STRING("tier", "", "TextGrid tier with the phones; empty: the tier named \"phones\" (or ending in it)."),
    FG_PARAM_STRING("text", "", "The words spoken, passed on with the phonemes (optional)."),
};

/* Load the line once before anything runs, so that a bad file is invalid
 * input (exit 2) naming the param, not a failure half-way through a run.
 * The audio is decoded once, for both checks. */
static int recorded_validate(const fg_params *p, const fg_host *h) {
    char err[768];
    fg_utterance u;
    memset(&u, 0, sizeof u); /* fg_audio_read fills only the audio */
    if (fg_audio_read(fg_param(p, "audio")->s, &u, err, sizeof err) != FG_OK) {
        h->error(h, "params.audio", "%s", err);
        return FG_EINVAL;
    }
    if (fg_recorded_align(fg_param(p, "audio")->s, fg_param(p, "alignment")->s, (int)fg_param(p, "format")->i,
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
    /* The recording is on disk already, and reading it again costs less
     * than a disk cache entry of it (as floats: twice a 16-bit file) takes
     * to write and read back. */
    if (FG_HOST_HAS(h, keep_in_memory)) h->keep_in_memory(h);
    char err[768];
    fg_utterance u;
    int rc = fg_recorded_load(fg_param(p, "audio")->s, fg_param(p, "alignment")->s, (int)fg_param(p, "format")->i,
                              fg_param(p, "tier")->s, &u, fg_speech_warn_to_host, (void *)h, err, sizeof err);
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        return rc;
    }
    rc = fg_speech_emit_utterance(&u, fg_param(p, "text")->s, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc recorded_node =
    FG_NODE("fg.speech.recorded", 1, 0, "Recorded line", "speech",
            "A voice actor's recording plus its phoneme alignment, as the same outputs as a TTS source.",
            FG_NODE_PARAMS(recorded_params), FG_NODE_OUTPUTS(fg_speech_source_outputs), .validate = recorded_validate,
            .process = recorded_process);

static const fg_node_desc *const nodes[] = {&recorded_node};
FG_PLUGIN("fg.recorded", "1.0.0", "Recorded lines: audio plus its phoneme alignment", nodes, 1, NULL, 0);
