/* fg_espeak_voices — which voice names espeak-ng accepts, without loading
 * it (fg_espeak_voice_known in fg_speech.h).  Internal to fg_speech_core. */
#ifndef FG_ESPEAK_VOICES_H
#define FG_ESPEAK_VOICES_H
#include <stddef.h>

/* Run espeak-ng (in a child) to list its voices, as text: "version V\n",
 * "data PATH\n", then per voice "voice LOADABLE\tIDENTIFIER\tNAME\n" in
 * the order SetVoiceByName searches them, then "end\n".  *lib_path: the
 * library file loaded.  Returns malloc'd text, or NULL with err set. */
char *fg_espeak_list_voices(const char **lib_path, char *err, size_t errlen);

/* 1 if an executable `prog` is on PATH (as execvp would find it), its
 * path in out (n bytes; "" if not found; out may be NULL). */
int fg_espeak_find_program(const char *prog, char *out, size_t n);

#endif
