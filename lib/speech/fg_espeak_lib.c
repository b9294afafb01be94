/* fg_espeak_lib — dlopen libespeak-ng on first use (see fg_espeak_lib.h). */
#define _GNU_SOURCE /* dladdr */
#include "fg_espeak_lib.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#define DEFAULT_LIBRARY "libespeak-ng.so.1"
#define PCAUDIO_SONAME "libpcaudio.so.0"

/* The stand-in libpcaudio, built with this library (fg_no_audio_device.c). */
extern const unsigned char fg_no_audio_device_elf[];
extern const size_t fg_no_audio_device_elf_size;

static fg_espeak_api api;
static char load_error[512];
static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static atomic_int load_done; /* load() has run (api is set if it loaded) */

/* Load the stand-in libpcaudio from memory, unless this process has
 * libespeak-ng or a libpcaudio already, or FG_ESPEAK_PCAUDIO=1 asks for
 * the real one.  Best effort: where a file in memory cannot be mapped
 * executable (vm.memfd_noexec), libespeak-ng loads the real one. */
static void load_no_audio_device(const char *espeak_file) {
    const char *real = getenv("FG_ESPEAK_PCAUDIO");
    if (real && strcmp(real, "1") == 0) return;
    void *have = dlopen(espeak_file, RTLD_NOW | RTLD_NOLOAD);
    if (!have) have = dlopen(PCAUDIO_SONAME, RTLD_NOW | RTLD_NOLOAD);
    if (have) {
        dlclose(have); /* drops the reference RTLD_NOLOAD took */
        return;
    }
    int fd = memfd_create(PCAUDIO_SONAME, MFD_CLOEXEC);
    if (fd < 0) return;
    const unsigned char *p = fg_no_audio_device_elf;
    size_t left = fg_no_audio_device_elf_size;
    while (left) {
        ssize_t n = write(fd, p, left);
        if (n <= 0) break;
        p += n, left -= (size_t)n;
    }
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    if (!left) (void)dlopen(path, RTLD_NOW | RTLD_LOCAL); /* stays loaded, as libespeak-ng does */
    close(fd);
}

static void load(void) {
    const char *file = getenv("FG_ESPEAK_LIBRARY");
    if (!file || !*file) file = DEFAULT_LIBRARY;
    load_no_audio_device(file);
    void *h = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *why = dlerror();
        snprintf(load_error, sizeof load_error,
                 "espeak-ng: cannot load %s (%s); install espeak-ng (scripts/install-deps.sh, Debian package "
                 "libespeak-ng1)",
                 file, why ? why : "unknown error");
        return;
    }
    /* Object pointers to function pointers through memcpy: ISO C has no cast. */
    static const char *const names[] = {
        "espeak_Initialize",      "espeak_SetVoiceByName",       "espeak_SetSynthCallback", "espeak_SetParameter",
        "espeak_Synth",           "espeak_Synchronize",          "espeak_ListVoices",       "espeak_Info",
        "espeak_GetCurrentVoice", "espeak_SetVoiceByProperties", "espeak_SetVoiceByFile"};
    void *slots[] = {&api.Initialize,      &api.SetVoiceByName,       &api.SetSynthCallback, &api.SetParameter,
                     &api.Synth,           &api.Synchronize,          &api.ListVoices,       &api.Info,
                     &api.GetCurrentVoice, &api.SetVoiceByProperties, &api.SetVoiceByFile};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        void *sym = dlsym(h, names[i]);
        if (!sym) {
            snprintf(load_error, sizeof load_error, "espeak-ng: %s has no function %s (not libespeak-ng 1.x?)", file,
                     names[i]);
            memset(&api, 0, sizeof api);
            dlclose(h);
            return;
        }
        memcpy(slots[i], &sym, sizeof sym);
    }
    Dl_info info;
    void *any;
    memcpy(&any, &api.Info, sizeof any);
    if (dladdr(any, &info) && info.dli_fname) snprintf(api.path, sizeof api.path, "%s", info.dli_fname);
    else snprintf(api.path, sizeof api.path, "%s", file);
}

static void load_once_body(void) {
    load();
    atomic_store(&load_done, 1);
}

const fg_espeak_api *fg_espeak_lib(char *err, size_t errlen) {
    pthread_once(&load_once, load_once_body);
    if (api.Initialize) return &api;
    snprintf(err, errlen, "%s", load_error);
    return NULL;
}

const fg_espeak_api *fg_espeak_lib_loaded(void) { return atomic_load(&load_done) && api.Initialize ? &api : NULL; }

espeak_ERROR fg_espeak_select_voice(const fg_espeak_api *es, const char *name) {
    if (es->SetVoiceByName(name) == EE_OK) return EE_OK;
    /* What the espeak-ng program does next with a name no voice has. */
    espeak_VOICE spec;
    memset(&spec, 0, sizeof spec);
    spec.languages = name;
    return es->SetVoiceByProperties(&spec);
}

/* The file espeak-ng's LoadVoice opens for id: DATA/voices/ID if that is
 * a non-empty file, else DATA/lang/ID (ID cut at 39 bytes, as it does). */
static void voice_path(const char *data, const char *id, char *path, size_t n) {
    struct stat st;
    snprintf(path, n, "%s/voices/%.39s", data, id);
    if (stat(path, &st) != 0 || S_ISDIR(st.st_mode) || st.st_size <= 0) snprintf(path, n, "%s/lang/%.39s", data, id);
}

espeak_ERROR fg_espeak_select_voice_file(const fg_espeak_api *es, const char *id, const char *voice) {
    const char *data = NULL;
    es->Info(&data);
    const char *variant = strchr(voice, '+');
    if (!data || data[0] != '/' || !id[0]) return EE_NOT_FOUND;
    char path[1200];
    voice_path(data, id, path, sizeof path);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return EE_NOT_FOUND;
    /* espeak-ng goes on with defaults if a file it stat()s does not then
     * open: only a regular, non-empty file, open here, is handed over. */
    struct stat st;
    char name[128];
    espeak_ERROR rc = EE_NOT_FOUND;
    /* It keeps 59 bytes of the name, as of a name given to SetVoiceByName. */
    int k = snprintf(name, sizeof name, "/proc/self/fd/%d%s", fd, variant ? variant : "");
    if (k > 0 && k < 60 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) rc = es->SetVoiceByFile(name);
    close(fd);
    return rc;
}
