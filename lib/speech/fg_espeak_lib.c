/* fg_espeak_lib — dlopen libespeak-ng on first use (see fg_espeak_lib.h). */
#define _GNU_SOURCE /* dladdr */
#include "fg_espeak_lib.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_LIBRARY "libespeak-ng.so.1"

static fg_espeak_api api;
static char load_error[512];
static pthread_once_t load_once = PTHREAD_ONCE_INIT;

static void load(void) {
    const char *file = getenv("FG_ESPEAK_LIBRARY");
    if (!file || !*file) file = DEFAULT_LIBRARY;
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
        "espeak_Initialize",      "espeak_SetVoiceByName",      "espeak_SetSynthCallback", "espeak_SetParameter",
        "espeak_Synth",           "espeak_Synchronize",         "espeak_ListVoices",       "espeak_Info",
        "espeak_GetCurrentVoice", "espeak_SetVoiceByProperties"};
    void *slots[] = {&api.Initialize,      &api.SetVoiceByName,      &api.SetSynthCallback, &api.SetParameter,
                     &api.Synth,           &api.Synchronize,         &api.ListVoices,       &api.Info,
                     &api.GetCurrentVoice, &api.SetVoiceByProperties};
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

const fg_espeak_api *fg_espeak_lib(char *err, size_t errlen) {
    pthread_once(&load_once, load);
    if (api.Initialize) return &api;
    snprintf(err, errlen, "%s", load_error);
    return NULL;
}

espeak_ERROR fg_espeak_select_voice(const fg_espeak_api *es, const char *name) {
    if (es->SetVoiceByName(name) == EE_OK) return EE_OK;
    /* What the espeak-ng program does next with a name no voice has. */
    espeak_VOICE spec;
    memset(&spec, 0, sizeof spec);
    spec.languages = name;
    return es->SetVoiceByProperties(&spec);
}
