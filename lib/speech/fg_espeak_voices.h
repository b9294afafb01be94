/* fg_espeak_voices — which voice names espeak-ng accepts, without loading
 * it (fg_espeak_voice_known in fg_speech.h).  Internal to fg_speech_core. */
#ifndef FG_ESPEAK_VOICES_H
#define FG_ESPEAK_VOICES_H
#include "fg_speech.h"

#include <stddef.h>

/* Run espeak-ng (in a child) to list its voices, as text: "version V\n",
 * "data PATH\n", then per voice "voice LOADABLE\tIDENTIFIER\tNAME\n" in
 * the order SetVoiceByName searches them, then per language the voices
 * name that SetVoiceByName accepts "alias LANGUAGE\tIDENTIFIER\n" (the
 * voice it picks), then "end\n".  *lib_path: the
 * library file loaded.  Returns malloc'd text, or NULL with err set. */
char *fg_espeak_list_voices(const char **lib_path, char *err, size_t errlen);

/* 1 if an executable `prog` is on PATH (as execvp would find it), its
 * path in out (n bytes; "" if not found; out may be NULL). */
int fg_espeak_find_program(const char *prog, char *out, size_t n);

/* FG_OK if voice is a voice name that cannot name a file outside where
 * voices live: at most 59 bytes, a name of at most 39 whose '/'-separated
 * parts are not empty and do not start with '.', and an optional
 * "+variant" of at most 36 bytes without '/' or a leading '.'.  Else
 * FG_EINVAL with a one-line message. */
int fg_espeak_voice_name_ok(const char *voice, char *err, size_t errlen);

/* The same, and the files espeak-ng would open for the voice and its
 * variant in the data directory `data` resolve (symlinks followed) below
 * DATA/voices or DATA/lang (DATA/voices/!v or DATA/lang/!v for the
 * variant).  FG_OK or FG_EINVAL with a message. */
int fg_espeak_voice_inside(const char *data, const char *voice, char *err, size_t errlen);

/* The identifier of the voice file ("gmw/en-US") that selecting voice
 * loads once espeak-ng has searched its list of every voice (step 3 of
 * fg_espeak_voices.c, or step 4 for a language given exactly as the list
 * has it and without a variant), from this process's kept list: 1 and
 * the identifier in id (n bytes), or 0 if no fresh list is kept, the
 * name opens as a voice file itself, is unknown, or is an MBROLA voice
 * or a variant file ("!v/klatt") taken for a voice. */
int fg_espeak_voice_file_of(const char *voice, char *id, size_t n);

/* fg_espeak_synth with the voice file chosen: file_id NULL as
 * fg_espeak_synth does (fg_espeak_voice_file_of, else by name), "" by
 * name only, else that voice file with voice's variant. */
int fg_espeak_synth_via(const char *text, const char *voice, const char *file_id, int rate_wpm, int pitch,
                        fg_utterance *out, char *err, size_t errlen);

#endif
