/* fg_speech_nodes — see fg_speech_nodes.h. */
#include "fg_speech_nodes.h"

#include <stdio.h>
#include <string.h>

const fg_port_desc fg_speech_source_outputs[2] = {
    FG_OUTPUT("phonemes", FG_TYPE_PHONEMES,
              "Timed phonemes (IPA, class, word) covering [0, T]; T = the audio's length."),
    FG_OUTPUT("audio", FG_TYPE_AUDIO, "The speech audio, mono."),
};

int fg_speech_check_text(const fg_params *p, const fg_host *h) {
    const fg_param_value *t = fg_param(p, "text");
    const char *s = t && t->s ? t->s : "";
    const char *q = s;
    while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r') q++;
    if (!*q) {
        h->error(h, "params.text", "text is empty: give the line to speak");
        return FG_EINVAL;
    }
    if (strlen(s) > FG_SPEECH_MAX_TEXT) {
        h->error(h, "params.text",
                 "text is %zu bytes long; the limit is %d (about 12 minutes of speech): "
                 "split it into several lines",
                 strlen(s), FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    return FG_OK;
}

int fg_speech_emit_phonemes(const fg_utterance *u, const char *text, fg_buffer **outputs, const fg_host *h) {
    fg_phonemes *ph = (fg_phonemes *)h->buffer_new(h, FG_TYPE_PHONEMES);
    if (!ph) goto nomem;
    outputs[0] = &ph->header;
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
    return FG_OK;
nomem:
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

int fg_speech_emit_utterance(const fg_utterance *u, const char *text, fg_buffer **outputs, const fg_host *h) {
    if (fg_speech_emit_phonemes(u, text, outputs, h) != FG_OK) return FG_ENOMEM;
    fg_audio *au = (fg_audio *)h->buffer_new(h, FG_TYPE_AUDIO);
    if (!au) goto nomem;
    outputs[1] = &au->header;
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

void fg_speech_warn_to_host(void *ctx, const char *msg) {
    const fg_host *h = ctx;
    h->log(h, FG_LOG_WARN, "%s", msg);
}
