/* fg_audio_clock — see fg_audio_clock.h. */
#include "fg_audio_clock.h"

#include <SDL.h>
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Shared with the audio thread; touched by the other thread only under
 * SDL_LockAudioDevice. */
typedef struct audio_feed {
    const float *samples;
    int64_t count;     /* audio samples                                  */
    int64_t clip;      /* clip length in samples (>= count: silence pads) */
    int64_t pos;       /* next sample handed to the device               */
    int64_t seek_base; /* position of the last seek                      */
    uint64_t fed_at;   /* performance counter when the device last took data */
    int loop;
} audio_feed;

struct fg_audio_clock {
    SDL_AudioDeviceID dev;
    int audio_init; /* SDL_INIT_AUDIO is ours to quit */
    int latency;    /* device buffer in samples: queued, not yet heard */
    int64_t given;  /* samples the device had taken when the clock was last read */
    int32_t rate;
    audio_feed feed;
    double duration;
    double wall_clock; /* the clock without audio */
    uint64_t t_last;   /* performance counter of the last clock update */
    int playing;
};

static void SDLCALL feed_audio(void *user, Uint8 *stream, int len) {
    audio_feed *a = user;
    float *out = (float *)(void *)stream;
    const int n = len / (int)sizeof(float);
    for (int i = 0; i < n; i++) {
        if (a->pos >= a->clip) {
            if (a->loop) a->pos = a->seek_base = 0;
            else {
                out[i] = 0.0f;
                continue;
            } /* hold at the end */
        }
        out[i] = a->pos < a->count ? a->samples[a->pos] : 0.0f;
        a->pos++;
    }
    a->fed_at = SDL_GetPerformanceCounter();
}

static double perf_seconds(uint64_t a, uint64_t b) { return (double)(b - a) / (double)SDL_GetPerformanceFrequency(); }

/* alsa-lib prints every failure of a missing sound card on stderr (eight
 * lines) through its error handler; SDL loads it at run time, so its
 * handler is set the same way: the caller's one-line notice says it all. */
typedef void (*alsa_error_handler)(const char *file, int line, const char *fn, int err, const char *fmt, ...);
static void alsa_quiet(const char *file, int line, const char *fn, int err, const char *fmt, ...) {
    (void)file, (void)line, (void)fn, (void)err, (void)fmt;
}
/* Sets alsa-lib's error handler (NULL: its default).  The library stays
 * loaded once opened: SDL unloads it when no device opens, and alsa-lib's
 * cached configuration must stay reachable (not a leak) until exit. */
static void alsa_set_handler(alsa_error_handler h) {
    static void *lib;
    if (!lib) lib = dlopen("libasound.so.2", RTLD_NOW | RTLD_LOCAL);
    if (!lib) return; /* no ALSA: nothing to silence */
    int (*set)(alsa_error_handler) = (int (*)(alsa_error_handler))dlsym(lib, "snd_lib_error_set_handler");
    if (set) set(h);
}

static void open_device(fg_audio_clock *c, const fg_audio *au, char *why, size_t why_size) {
    alsa_set_handler(alsa_quiet);
    if (SDL_InitSubSystem(SDL_INIT_AUDIO) == 0) {
        c->audio_init = 1;
        SDL_AudioSpec want, have;
        SDL_zero(want);
        want.freq = au->sample_rate;
        want.format = AUDIO_F32SYS;
        want.channels = 1;
        want.samples = 1024;
        want.callback = feed_audio;
        want.userdata = &c->feed;
        c->feed.samples = au->samples;
        c->feed.count = (int64_t)au->count;
        c->feed.clip = (int64_t)llround(c->duration * au->sample_rate);
        if (c->feed.clip < c->feed.count) c->feed.clip = c->feed.count;
        c->dev = SDL_OpenAudioDevice(NULL, 0, &want, &have, 0); /* SDL converts to the device's format */
        if (c->dev) {
            c->latency = have.samples;
            c->rate = au->sample_rate;
        }
    }
    if (!c->dev && why) snprintf(why, why_size, "%s", SDL_GetError());
    alsa_set_handler(NULL); /* the handler goes with the code that set it */
}

fg_audio_clock *fg_audio_clock_new(const fg_audio *audio, double duration, int loop, char *why_silent,
                                   size_t why_size) {
    fg_audio_clock *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    if (why_silent && why_size) why_silent[0] = 0;
    double audio_len = audio && audio->sample_rate > 0 ? (double)audio->count / audio->sample_rate : 0.0;
    c->duration = duration > audio_len ? duration : audio_len;
    c->feed.loop = loop;
    if (audio && audio->count && audio->samples && audio->sample_rate > 0) open_device(c, audio, why_silent, why_size);
    else if (why_silent && why_size) snprintf(why_silent, why_size, "no audio");
    c->t_last = SDL_GetPerformanceCounter();
    return c;
}

void fg_audio_clock_free(fg_audio_clock *c) {
    if (!c) return;
    if (c->dev) SDL_CloseAudioDevice(c->dev);
    if (c->audio_init) SDL_QuitSubSystem(SDL_INIT_AUDIO);
    free(c);
}

double fg_audio_clock_now(fg_audio_clock *c, int64_t *heard_samples) {
    if (c->dev) {
        SDL_LockAudioDevice(c->dev);
        int64_t heard = c->feed.pos;
        if (c->playing) {
            double since = perf_seconds(c->feed.fed_at, SDL_GetPerformanceCounter());
            int64_t ahead = (int64_t)(since * c->rate);
            heard -= c->latency - (ahead < c->latency ? ahead : c->latency);
        }
        if (heard < c->feed.seek_base) heard = c->feed.seek_base;
        if (heard > c->feed.clip) heard = c->feed.clip;
        c->given = c->feed.pos;
        SDL_UnlockAudioDevice(c->dev);
        if (heard_samples) *heard_samples = heard;
        return (double)heard / (double)c->rate;
    }
    uint64_t now = SDL_GetPerformanceCounter();
    if (c->playing) c->wall_clock += perf_seconds(c->t_last, now);
    c->t_last = now;
    if (c->wall_clock > c->duration) c->wall_clock = c->duration;
    if (heard_samples) *heard_samples = -1;
    return c->wall_clock;
}

void fg_audio_clock_seek(fg_audio_clock *c, double t) {
    if (t < 0) t = 0;
    if (t > c->duration) t = c->duration;
    if (c->dev) {
        SDL_LockAudioDevice(c->dev);
        c->feed.pos = c->feed.seek_base = (int64_t)llround(t * c->rate);
        c->feed.fed_at = SDL_GetPerformanceCounter();
        SDL_UnlockAudioDevice(c->dev);
    } else {
        c->wall_clock = t;
        c->t_last = SDL_GetPerformanceCounter();
    }
}

void fg_audio_clock_play(fg_audio_clock *c, int on) {
    if (!on) {
        /* Freeze where we are: what has been heard stays the position. */
        double t = fg_audio_clock_now(c, NULL);
        c->playing = 0;
        if (c->dev) SDL_PauseAudioDevice(c->dev, 1);
        fg_audio_clock_seek(c, t);
        return;
    }
    if (!c->playing && c->dev) {
        SDL_LockAudioDevice(c->dev);
        c->feed.fed_at = SDL_GetPerformanceCounter();
        SDL_UnlockAudioDevice(c->dev);
    }
    c->t_last = SDL_GetPerformanceCounter();
    c->playing = 1;
    if (c->dev) SDL_PauseAudioDevice(c->dev, 0);
}

int fg_audio_clock_playing(const fg_audio_clock *c) { return c->playing; }

void fg_audio_clock_set_loop(fg_audio_clock *c, int loop) {
    if (c->dev) SDL_LockAudioDevice(c->dev);
    c->feed.loop = loop;
    if (c->dev) SDL_UnlockAudioDevice(c->dev);
}

double fg_audio_clock_duration(const fg_audio_clock *c) { return c->duration; }
int fg_audio_clock_has_device(const fg_audio_clock *c) { return c->dev != 0; }
int fg_audio_clock_latency(const fg_audio_clock *c) { return c->latency; }
int32_t fg_audio_clock_rate(const fg_audio_clock *c) { return c->rate; }
int64_t fg_audio_clock_given(const fg_audio_clock *c) { return c->given; }
