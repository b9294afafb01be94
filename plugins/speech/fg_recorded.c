/* fg_recorded — a recorded line's audio (libsndfile: WAV, FLAC, anything
 * it reads, mixed to mono) and the line as audio plus alignment. */
#define _POSIX_C_SOURCE 200809L
#include "fg_recorded.h"

#include <facegraph/fg_file.h>
#include <math.h>
#include <pthread.h>
#include <sndfile.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

/* What a recorded line can be: speech sample rates, up to an hour, and
 * samples no louder than 40 dB over full scale (a float file may exceed
 * 1.0 a little; 1e30 is a broken file, not a recording). */
#define MIN_RATE 8000
#define MAX_RATE 192000
#define MAX_SECONDS 3600
#define MAX_SAMPLE 100.0f

/* The audio this process decoded last, for the next read of the same
 * file: a node's validation decodes its line before the run, and the run
 * reads it again (in a batch, the largest cost of a recorded row after
 * its export).  Taken only while the path names the very file decoded,
 * unchanged (fg_file_same).
 * Lines up to LAST_MAX samples (3 min at 44.1 kHz) are kept. */
#define LAST_MAX ((size_t)8 << 20)
static struct {
    pthread_mutex_t lock;
    char *path;
    struct stat st;
    float *samples;
    size_t count;
    int rate;
} last = {PTHREAD_MUTEX_INITIALIZER, NULL, {0}, NULL, 0, 0};

/* When the plugin is unloaded: its memory would otherwise stay, held by
 * nothing. */
__attribute__((destructor)) static void last_free(void) {
    free(last.path);
    free(last.samples);
    last.path = NULL;
    last.samples = NULL;
}

/* 1 when out has the last audio, a copy of its own. */
static int take_last(const char *path, fg_utterance *out) {
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return 0;
    int hit = 0;
    pthread_mutex_lock(&last.lock);
    if (last.path && strcmp(last.path, path) == 0 && fg_file_same(&last.st, &st) &&
        (out->samples = malloc(last.count * sizeof *out->samples))) {
        memcpy(out->samples, last.samples, last.count * sizeof *out->samples);
        out->sample_count = last.count;
        out->sample_rate = last.rate;
        hit = 1;
    }
    pthread_mutex_unlock(&last.lock);
    return hit;
}

/* Keep a copy of u's audio, decoded from the file st (as it was opened).
 * Not a file changed in the last SETTLE_S: file times tick coarsely (2 s
 * on FAT), and a rewrite in place within one tick would keep all five
 * stamps.  The framework's FG_FILE_SETTLE_SECONDS, for the same reason. */
#define SETTLE_S 2.0
static void keep_last(const char *path, const struct stat *st, const fg_utterance *u) {
    struct timespec now;
    if (!S_ISREG(st->st_mode) || u->sample_count > LAST_MAX || clock_gettime(CLOCK_REALTIME, &now) != 0 ||
        (double)(now.tv_sec - st->st_ctim.tv_sec) + (now.tv_nsec - st->st_ctim.tv_nsec) / 1e9 < SETTLE_S)
        return;
    float *copy = malloc(u->sample_count * sizeof *copy);
    char *name = copy ? strdup(path) : NULL;
    if (!name) {
        free(copy);
        return;
    }
    memcpy(copy, u->samples, u->sample_count * sizeof *copy);
    pthread_mutex_lock(&last.lock);
    free(last.path);
    free(last.samples);
    last.path = name, last.st = *st, last.samples = copy, last.count = u->sample_count, last.rate = u->sample_rate;
    pthread_mutex_unlock(&last.lock);
}

int fg_audio_read(const char *path, fg_utterance *out, char *err, size_t errlen) {
    if (take_last(path, out)) return FG_OK;
    SF_INFO info;
    memset(&info, 0, sizeof info);
    const char *why = NULL;
    int fd = fg_file_open_read(path, &why, NULL);
    if (fd < 0) return fail(err, errlen, FG_EIO, "%s: cannot read audio: %s", path, why);
    struct stat st;
    memset(&st, 0, sizeof st); /* not a regular file unless fstat says so */
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size == 0) {
        close(fd);
        return fail(err, errlen, FG_EINVAL, "%s: the audio file is empty (0 bytes)", path);
    }
    SNDFILE *sf = sf_open_fd(fd, SFM_READ, &info, 1);
    if (!sf) return fail(err, errlen, FG_EIO, "%s: cannot read audio: %s", path, sf_strerror(NULL));
    int rc = FG_OK;
    float *buf = NULL;
    if (info.channels < 1 || info.frames <= 0) {
        rc = fail(err, errlen, FG_EINVAL, "%s: audio has no samples", path);
        goto done;
    }
    if (info.samplerate < MIN_RATE || info.samplerate > MAX_RATE) {
        rc = fail(err, errlen, FG_EINVAL, "%s: sample rate %d Hz is outside %d..%d Hz", path, info.samplerate, MIN_RATE,
                  MAX_RATE);
        goto done;
    }
    if (info.frames > (sf_count_t)MAX_SECONDS * info.samplerate ||
        (uint64_t)info.frames * (uint64_t)info.channels > (1ull << 31)) {
        rc = fail(err, errlen, FG_EINVAL, "%s: audio too long (%lld frames at %d Hz; a line is at most %d s)", path,
                  (long long)info.frames, info.samplerate, MAX_SECONDS);
        goto done;
    }
    /* Read in blocks, growing the output with what is really there: a
     * header may claim more frames than the file holds (FLAC, a
     * truncated WAV), and that claim must not size an allocation. */
    size_t want = (size_t)info.frames, ch = (size_t)info.channels, frames = 0, cap = 0;
    enum { BLOCK = 65536 };
    buf = malloc(BLOCK * ch * sizeof *buf);
    if (!buf) {
        rc = fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
        goto done;
    }
    while (frames < want) {
        sf_count_t got = sf_readf_float(sf, buf, (sf_count_t)(want - frames < BLOCK ? want - frames : BLOCK));
        if (got <= 0) break;
        if (frames + (size_t)got > cap) {
            size_t ncap = cap ? 2 * cap : BLOCK;
            while (ncap < frames + (size_t)got) ncap *= 2;
            if (ncap > want) ncap = want;
            float *ns = realloc(out->samples, ncap * sizeof *ns);
            if (!ns) {
                rc = fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
                goto done;
            }
            out->samples = ns;
            cap = ncap;
        }
        for (size_t i = 0; i < (size_t)got; i++) {
            float acc = 0;
            for (size_t c = 0; c < ch; c++) {
                float x = buf[i * ch + c];
                if (!(fabsf(x) <= MAX_SAMPLE)) { /* NaN too */
                    rc = fail(err, errlen, FG_EINVAL,
                              "%s: sample %zu (channel %zu) is %g: not a finite sample in [-%g, %g]", path, frames + i,
                              c + 1, (double)x, (double)MAX_SAMPLE, (double)MAX_SAMPLE);
                    goto done;
                }
                acc += x;
            }
            out->samples[frames + i] = acc / (float)ch;
        }
        frames += (size_t)got;
    }
    /* A truncated file: what is really there, if anything. */
    if (frames == 0) {
        rc = fail(err, errlen, FG_EIO, "%s: audio data could not be read (truncated?)", path);
        goto done;
    }
    out->sample_count = frames;
    out->sample_rate = info.samplerate;
    keep_last(path, &st, out);
done:
    free(buf);
    sf_close(sf);
    if (rc != FG_OK) {
        free(out->samples);
        out->samples = NULL;
        out->sample_count = 0;
    }
    return rc;
}

int fg_recorded_load(const char *audio_path, const char *align_path, int format, const char *tier, fg_utterance *out,
                     fg_speech_warn_fn warn, void *warn_ctx, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    int rc = fg_audio_read(audio_path, out, err, errlen);
    if (rc != 0) return rc;
    return fg_recorded_align(audio_path, align_path, format, tier, out, warn, warn_ctx, err, errlen);
}

int fg_recorded_align(const char *audio_path, const char *align_path, int format, const char *tier, fg_utterance *out,
                      fg_speech_warn_fn warn, void *warn_ctx, char *err, size_t errlen) {
    double T = (double)out->sample_count / out->sample_rate;
    int rc = fg_alignment_parse(align_path, format, tier, T, out, warn, warn_ctx, err, errlen);
    if (rc != 0) goto done;
    double end = out->count ? out->phonemes[out->count - 1].end : 0;
    for (size_t i = 0; i < out->count; i++)
        if (out->phonemes[i].end > end) end = out->phonemes[i].end;
    if (out->duration > end) end = out->duration; /* a TextGrid's xmax, a JSON duration */
    if (end > T + 0.02) {
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: the audio is %.3f s long but its alignment %s ends at %.3f s, "
                  "%.3f s later (wrong file, or a truncated recording?)",
                  audio_path, T, align_path, end, end - T);
        goto done;
    }
    fg_alignment_check_end(align_path, end, T, warn, warn_ctx);
    /* Rounding in the alignment (up to 20 ms past the audio): clip to T. */
    for (size_t i = 0; i < out->count; i++) {
        if (out->phonemes[i].start > T) out->phonemes[i].start = T;
        if (out->phonemes[i].end > T) out->phonemes[i].end = T;
    }
    rc = fg_utterance_finish(out, T, align_path, err, errlen);
done:
    if (rc != 0) fg_utterance_free(out);
    return rc;
}
