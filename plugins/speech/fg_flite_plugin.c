/* fg_flite plugin: fg.tts.flite/1 → phonemes, audio.  Its own plugin file:
 * Flite and its five voices are ~30 MB of libraries that a graph speaking
 * with espeak-ng should not have to load. */
#include <facegraph/plugin.h>

#include "fg_speech_nodes.h"
#include "fg_flite.h"

#include <stdio.h>

/* ------------------------------------------------------------------ */
/* fg.tts.flite/1                                                      */

static const char *const flite_voice_labels[] = {"slt", "kal", "kal16", "rms", "awb", NULL};
static const fg_param_desc flite_params[] = {
    FG_PARAM_STRING_REQUIRED("text", "The line to speak (English)."),
    FG_PARAM_ENUM("voice", "slt", flite_voice_labels, "Flite voice: slt (female), kal, kal16, rms, awb (male)."),
};

/* The linked Flite libraries are files the output depends on that neither
 * a parameter nor this plugin's own file names. */
static void note_file(void *ctx, const char *path) {
    const fg_host *h = ctx;
    if (h->depends_on_file(h, path) != FG_OK) h->log(h, FG_LOG_DEBUG, "cannot track %s", path);
}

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
    if (FG_HOST_HAS(h, depends_on_file)) (void)fg_flite_voice_files(fg_param(p, "voice")->s, note_file, (void *)h);
    rc = fg_speech_emit_utterance(&u, text, out, h);
    fg_utterance_free(&u);
    return rc;
}

static const fg_node_desc flite_node =
    FG_NODE("fg.tts.flite", 1, 0, "Flite TTS", "speech",
            "Text to speech with Flite's US English voices: timed phonemes (mapped to IPA) and audio.",
            FG_NODE_PARAMS(flite_params), FG_NODE_OUTPUTS(fg_speech_source_outputs), .validate = fg_speech_check_text,
            .process = flite_process);

static const fg_node_desc *const nodes[] = {&flite_node};
FG_PLUGIN("fg.flite", "1.0.0", "Flite text to speech (US English voices)", nodes, 1, NULL, 0);
