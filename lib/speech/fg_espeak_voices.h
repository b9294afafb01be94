/* fg_espeak_voices — which voice names espeak-ng accepts, without loading
 * it (fg_espeak_voice_known in fg_speech.h).  Internal to fg_speech_core. */
#ifndef FG_ESPEAK_VOICES_H
#define FG_ESPEAK_VOICES_H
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

#endif
