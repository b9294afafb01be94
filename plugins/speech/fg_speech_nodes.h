/* fg_speech_nodes — what the speech source nodes share: their output
 * ports, the text check, and utterance → output buffers.  The sources live
 * in separate plugin files (fg_speech.so: espeak-ng and the viseme spline;
 * fg_flite.so; fg_recorded.so) so a graph loads only the libraries it
 * uses. */
#ifndef FG_SPEECH_NODES_H
#define FG_SPEECH_NODES_H
#include "fg_recorded.h" /* the recorded and aligned sources read audio */

/* phonemes (fg.phonemes/1), audio (fg.audio/1) */
extern const fg_port_desc fg_speech_source_outputs[2];

/* params.text: not empty, at most FG_SPEECH_MAX_TEXT bytes. */
int fg_speech_check_text(const fg_params *p, const fg_host *h);

/* The phonemes (with text and language) into a new phonemes buffer set
 * as outputs[0]. */
int fg_speech_emit_phonemes(const fg_utterance *u, const char *text, fg_buffer **outputs, const fg_host *h);

/* The phonemes, and a copy of the audio into a new audio buffer set as
 * outputs[1]. */
int fg_speech_emit_utterance(const fg_utterance *u, const char *text, fg_buffer **outputs, const fg_host *h);

/* A fg_speech_warn_fn logging a warning through the host (ctx: the host). */
void fg_speech_warn_to_host(void *ctx, const char *msg);

#endif
