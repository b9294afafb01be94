/* fg_espeak_lib — libespeak-ng, loaded on first use.
 *
 * Linking libespeak-ng pulls in libpcaudio and through it PulseAudio, ALSA,
 * D-Bus and X11 client libraries: ~8 ms of dynamic loading at every start
 * of every program that links the speech plugin, even to validate a graph
 * or to list node types.  So the plugin does not link it; the first
 * synthesis (or voice listing) dlopen()s it and looks up the few functions
 * used (SDL loads its audio backends the same way).
 *
 * libpcaudio is espeak-ng's player, and espeak-ng only ever hands its
 * samples to us, yet loading it and its ~30 libraries takes 5-8 ms of
 * every synthesis child, and espeak-ng 1.51 opens an audio device with
 * it at espeak_Initialize even for synchronous output (a PulseAudio
 * connection attempt).  So a stand-in libpcaudio.so.0 with no device is
 * loaded first: the dynamic loader takes a loaded library whose soname
 * matches for libespeak-ng's dependency.  The samples and events are the
 * same bit for bit (tests/speech/test_espeak_lib.c).  FG_ESPEAK_PCAUDIO=1
 * loads the real one.
 *
 * FG_ESPEAK_LIBRARY names another file to load (tests use it to check the
 * error when the library is missing). */
#ifndef FG_ESPEAK_LIB_H
#define FG_ESPEAK_LIB_H
#include <espeak-ng/speak_lib.h>
#include <stddef.h>

typedef struct fg_espeak_api {
    int (*Initialize)(espeak_AUDIO_OUTPUT output, int buflength, const char *path, int options);
    espeak_ERROR (*SetVoiceByName)(const char *name);
    void (*SetSynthCallback)(t_espeak_callback *cb);
    espeak_ERROR (*SetParameter)(espeak_PARAMETER parameter, int value, int relative);
    espeak_ERROR (*Synth)(const void *text, size_t size, unsigned int position, espeak_POSITION_TYPE position_type,
                          unsigned int end_position, unsigned int flags, unsigned int *unique_identifier,
                          void *user_data);
    espeak_ERROR (*Synchronize)(void);
    const espeak_VOICE **(*ListVoices)(espeak_VOICE *voice_spec);
    const char *(*Info)(const char **path_data);
    espeak_VOICE *(*GetCurrentVoice)(void);
    espeak_ERROR (*SetVoiceByProperties)(espeak_VOICE *voice_spec);
    espeak_ERROR (*SetVoiceByFile)(const char *filename);
    char path[512]; /* the file loaded (resolved by the dynamic loader) */
} fg_espeak_api;

/* Select a voice the way `espeak-ng -v NAME` does: by name or file, else
 * as a language ("zh", "pt-br", "en-uk"). */
espeak_ERROR fg_espeak_select_voice(const fg_espeak_api *es, const char *name);

/* Load the voice file `id` (an identifier espeak-ng lists: "gmw/en-US")
 * with the variant of `voice` (what follows its '+', if any), as
 * fg_espeak_select_voice(voice) does once espeak-ng has found id in its
 * list of every voice, without making that list: espeak-ng reads some
 * 370 voice files to make it.  The same voice, variant, tables and
 * parameters; only what espeak-ng reports as the current voice's
 * identifier and keeps for SSML <voice> changes names the file
 * differently.  EE_OK, or an error (then select by name, which loads a
 * voice afresh).  The file goes by its /proc/self/fd name (Linux):
 * espeak-ng lowercases the file name it is given, and voice files have
 * capitals ("en-US"). */
espeak_ERROR fg_espeak_select_voice_file(const fg_espeak_api *es, const char *id, const char *voice);

/* The library's functions, loading it on the first call (thread-safe; the
 * library stays loaded).  NULL with a one-line message in err (naming the
 * file and how to install it) if it cannot be loaded. */
const fg_espeak_api *fg_espeak_lib(char *err, size_t errlen);

/* The functions if this process has loaded the library already, else
 * NULL (and nothing is loaded). */
const fg_espeak_api *fg_espeak_lib_loaded(void);

#endif
