/* fg_recorded — a recorded line (fg_speech_recorded): its audio through
 * libsndfile, its phonemes from an alignment file. */
#ifndef FG_RECORDED_H
#define FG_RECORDED_H
#include "fg_speech.h"

/* Read a WAV/FLAC (anything libsndfile reads), mixed down to mono float.
 * Fills only the audio fields of `out`: zero it first. */
int fg_audio_read(const char *path, fg_utterance *out, char *err, size_t errlen);

/* A recorded line: the audio plus its alignment.  T = the audio's length;
 * an alignment ending more than 20 ms past it is an error naming the line
 * and the gap, a shorter one is padded with a pause to T (with a warning
 * when more than FG_ALIGN_END_GAP is left). */
int fg_recorded_load(const char *audio_path, const char *align_path, int format, const char *tier, fg_utterance *out,
                     fg_speech_warn_fn warn, void *warn_ctx, char *err, size_t errlen);

/* fg_recorded_load's second half: `out` holds the audio fg_audio_read
 * gave; its alignment is added.  On an error `out` is freed whole. */
int fg_recorded_align(const char *audio_path, const char *align_path, int format, const char *tier, fg_utterance *out,
                      fg_speech_warn_fn warn, void *warn_ctx, char *err, size_t errlen);

#endif
