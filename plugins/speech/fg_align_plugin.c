/* fg_align plugin: fg.speech.align/1 → phonemes, audio.  A node of its own
 * (not a mode of fg.speech.recorded/1): it takes a transcript instead of an
 * alignment file, and its plugin file alone loads PocketSphinx and its
 * model. */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>

#include "fg_aligner.h"
#include "fg_speech_nodes.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const method_labels[] = {"auto", "pocketsphinx", "dtw", NULL};
static const fg_param_desc align_params[] = {
    FG_PARAM_PATH_REQUIRED(
        "audio",
        "The recorded line: WAV, FLAC, OGG or anything libsndfile reads, any rate (resampled to 16 kHz for the "
        "alignment) and channel count (mixed to mono)."),
    FG_PARAM_STRING(
        "transcript", "",
        "The words spoken. Empty: read from transcript_file, else from a .txt file beside the audio (same name), "
        "else recognize the phones from the audio alone (English only)."),
    FG_PARAM_PATH("transcript_file", "", "A UTF-8 text file with the words spoken (used when transcript is empty)."),
    FG_PARAM_STRING(
        "voice", "en-us",
        "The language, as an espeak-ng voice (\"en-us\", \"de\", \"es\"): English aligns with PocketSphinx, any "
        "other language by time warping against espeak-ng's reading of the transcript."),
    FG_PARAM_ENUM("method", "auto", method_labels,
                  "auto: pocketsphinx for English, dtw otherwise; dtw works for English too."),
    FG_PARAM_FLOAT("min_confidence", "0.7", 0, 1, NULL,
                   "Refuse an alignment whose confidence (the share of half-second windows that score close to free "
                   "phone recognition of the audio; of a long line aligned in pieces, the windows of the third of "
                   "them that score lowest) is lower: a transcript that does not match the audio. Four of eight "
                   "windows in a row that do not (a wrong sentence) are refused too; 0 turns both checks off."),
};

/* The transcript: the param, the transcript_file, or NAME.txt beside the
 * audio NAME.wav; *text malloc'd, NULL for none.  *from names the source. */
static int find_transcript(const fg_params *p, char **text, char *from, size_t fromlen, char *err, size_t errlen) {
    *text = NULL;
    const char *t = fg_param(p, "transcript")->s, *file = fg_param(p, "transcript_file")->s;
    if (t && *t) {
        snprintf(from, fromlen, "params.transcript");
        *text = strdup(t);
        return *text ? FG_OK : FG_ENOMEM;
    }
    char beside[4096];
    if (!file || !*file) {
        const char *audio = fg_param(p, "audio")->s, *dot = strrchr(audio, '.'), *slash = strrchr(audio, '/');
        size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - audio) : strlen(audio);
        if (stem + 5 > sizeof beside ||
            (snprintf(beside, sizeof beside, "%.*s.txt", (int)stem, audio), access(beside, F_OK)))
            return FG_OK;
        file = beside;
    }
    snprintf(from, fromlen, "%s", file);
    return fg_align_read_transcript(file, text, err, errlen);
}

static int align_validate(const fg_params *p, const fg_host *h) {
    char err[768], from[4096];
    fg_utterance u;
    memset(&u, 0, sizeof u);
    if (fg_audio_read(fg_param(p, "audio")->s, &u, err, sizeof err) != FG_OK) {
        h->error(h, "params.audio", "%s", err);
        return FG_EINVAL;
    }
    fg_utterance_free(&u);
    char *text;
    if (find_transcript(p, &text, from, sizeof from, err, sizeof err) != FG_OK) {
        h->error(h, "params.transcript_file", "%s", err);
        return FG_EINVAL;
    }
    free(text);
    return FG_OK;
}

static int align_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    (void)in;
    char err[1024], from[4096];
    const char *audio = fg_param(p, "audio")->s;
    char *text = NULL;
    int rc = find_transcript(p, &text, from, sizeof from, err, sizeof err);
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
        return rc;
    }
    if (text && strcmp(from, "params.transcript") != 0 && FG_HOST_HAS(h, depends_on_file)) h->depends_on_file(h, from);
    fg_utterance u;
    memset(&u, 0, sizeof u);
    if ((rc = fg_audio_read(audio, &u, err, sizeof err)) != FG_OK) {
        h->error(h, NULL, "%s", err);
        free(text);
        return rc;
    }
    fg_align_opts o = {text, fg_param(p, "voice")->s, (int)fg_param(p, "method")->i, fg_param(p, "min_confidence")->f,
                       audio};
    fg_align_report rep;
    rc = fg_align_audio(&u, &o, &rep, fg_speech_warn_to_host, (void *)h, err, sizeof err);
    if (rc != FG_OK) {
        h->error(h, NULL, "%s", err);
    } else if (text) {
        h->log(h, FG_LOG_INFO, "%s aligned with %s: confidence %.2f, %zu of %zu words on speech%s", audio,
               rep.method == FG_ALIGN_METHOD_DTW ? "DTW against espeak-ng" : "PocketSphinx", rep.confidence,
               rep.words_found, rep.words, rep.oov ? " (some pronounced by espeak-ng)" : "");
    } else {
        h->log(h, FG_LOG_INFO, "%s: no transcript, phones recognized from the audio alone", audio);
    }
    if (rc == FG_OK) rc = fg_speech_emit_utterance(&u, text ? text : "", out, h);
    fg_utterance_free(&u);
    free(text);
    return rc;
}

static const fg_node_desc align_node =
    FG_NODE("fg.speech.align", 1, 0, "Recorded line, aligned", "speech",
            "A recording and its transcript (or the recording alone, English) aligned into timed phonemes, as the same "
            "outputs as a TTS source.",
            FG_NODE_PARAMS(align_params), FG_NODE_OUTPUTS(fg_speech_source_outputs), .validate = align_validate,
            .process = align_process);

static const fg_node_desc *const nodes[] = {&align_node};
FG_PLUGIN("fg.align", "1.0.0", "Recorded lines aligned to their transcript (PocketSphinx, DTW)", nodes, 1, NULL, 0);
