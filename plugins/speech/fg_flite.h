/* fg_flite — speech synthesis with Flite (fg_speech_flite), an utterance
 * as fg_espeak_synth gives one. */
#ifndef FG_FLITE_H
#define FG_FLITE_H
#include "fg_speech.h"

/* Synthesize `text` with Flite, as fg_espeak_synth does with espeak-ng; voice one of fg_flite_voices(). */
int fg_flite_synth(const char *text, const char *voice, fg_utterance *out, char *err, size_t errlen);
/* Call fn(ctx, path) for the library files (linked, found by the dynamic
 * loader) that synthesis with the Flite `voice` runs: the voice's and
 * libflite's.  0, or FG_EINVAL for an unknown voice. */
int fg_flite_voice_files(const char *voice, void (*fn)(void *ctx, const char *path), void *ctx);
/* Move every inner boundary of Flite's phones (contiguous, as pushed) by
 * lag seconds, keeping the ends and each phone at least 20 ms long (or its
 * own length, if shorter).  Part of fg_flite_synth; exposed for tests. */
void fg_flite_retime(fg_utterance *u, double lag);
/* NULL-terminated list of the Flite voice names built in. */
const char *const *fg_flite_voices(void);

#endif
