#define _POSIX_C_SOURCE 200809L /* O_CLOEXEC */
#include "fg_wav.h"

#include <fg_files.h>

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Samples converted per write: a few pages on the stack. */
#define BLOCK 8192

static void le16(unsigned char *p, uint32_t v) {
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
}

static void le32(unsigned char *p, uint32_t v) {
    le16(p, v);
    le16(p + 2, v >> 16);
}

/* The header of a mono file of `count` samples: RIFF/WAVE with a 16-byte
 * fmt chunk for integer PCM; for float the 18-byte fmt chunk and the fact
 * chunk (its sample count) that the format's definition asks of every
 * non-PCM WAV.  Returns its length. */
static size_t header(unsigned char *h, size_t count, int rate, fg_wav_encoding enc) {
    const int is_float = enc == FG_WAV_FLOAT;
    const uint32_t bytes = is_float ? 4 : 2, data = (uint32_t)(count * bytes);
    const uint32_t fmt_size = is_float ? 18 : 16;
    size_t n = 0;
    memcpy(h, "RIFF", 4), n += 8; /* its size is known once the rest is */
    memcpy(h + n, "WAVEfmt ", 8), n += 8;
    le32(h + n, fmt_size), n += 4;
    le16(h + n, is_float ? 3 : 1);           /* WAVE_FORMAT_IEEE_FLOAT or _PCM */
    le16(h + n + 2, 1);                      /* channels */
    le32(h + n + 4, (uint32_t)rate);         /* samples per second */
    le32(h + n + 8, (uint32_t)rate * bytes); /* bytes per second */
    le16(h + n + 12, bytes);                 /* block align */
    le16(h + n + 14, bytes * 8);             /* bits per sample */
    n += 16;
    if (is_float) {
        le16(h + n, 0), n += 2; /* no extension */
        memcpy(h + n, "fact", 4);
        le32(h + n + 4, 4);
        le32(h + n + 8, (uint32_t)count);
        n += 12;
    }
    memcpy(h + n, "data", 4);
    le32(h + n + 4, data);
    n += 8;
    le32(h + 4, (uint32_t)(n - 8 + data));
    return n;
}

/* A sample as 16-bit PCM: scaled by 32768, rounded down and clipped to
 * the type's range rather than wrapped, as libsndfile converts with
 * clipping on: the files stay byte for byte what it wrote.  Rounded down
 * by hand: floorf is a call per sample without SSE4.1. */
static int16_t pcm16(float x) {
    const float y = x * 32768.0f;
    if (!(y < 32767.0f)) return y == y ? INT16_MAX : 0; /* NaN: silence */
    if (!(y > -32768.0f)) return INT16_MIN;
    const int i = (int)y; /* toward zero */
    return (int16_t)((float)i > y ? i - 1 : i);
}

/* What a WAV file can hold; 0, or -1 with a message naming `name`. */
static int check(const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc, char *err,
                 size_t errlen) {
    if (rate <= 0) {
        snprintf(err, errlen, "%s: invalid sample rate %d Hz", name, rate);
        return -1;
    }
    if (count == 0 || !samples) {
        snprintf(err, errlen, "%s: the audio has no samples (zero-length clip)", name);
        return -1;
    }
    const size_t bytes = enc == FG_WAV_FLOAT ? 4 : 2;
    if (count > (UINT32_MAX - 64) / bytes || (uint64_t)rate * bytes > UINT32_MAX) {
        snprintf(err, errlen, "%s: %zu samples at %d Hz do not fit a WAV file's 4 GB", name, count, rate);
        return -1;
    }
    return 0;
}

/* Samples [0, k) in the file's encoding at out. */
static void encode(unsigned char *out, const float *samples, size_t k, fg_wav_encoding enc) {
    for (size_t i = 0; i < k; i++) {
        if (enc == FG_WAV_FLOAT) {
            uint32_t u;
            memcpy(&u, &samples[i], 4); /* the bits, bit-exact */
            le32(out + 4 * i, u);
        } else {
            le16(out + 2 * i, (uint16_t)pcm16(samples[i]));
        }
    }
}

int fg_wav_encode(const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc,
                  unsigned char **file, size_t *size, char *err, size_t errlen) {
    *file = NULL;
    *size = 0;
    if (check(name, samples, count, rate, enc, err, errlen)) return -1;
    const size_t bytes = enc == FG_WAV_FLOAT ? 4 : 2;
    unsigned char *p = malloc(64 + count * bytes);
    if (!p) {
        snprintf(err, errlen, "%s: out of memory", name);
        return -1;
    }
    size_t n = header(p, count, rate, enc);
    encode(p + n, samples, count, enc);
    *file = p;
    *size = n + count * bytes;
    return 0;
}

int fg_wav_write_fd(int fd, const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc,
                    char *err, size_t errlen) {
    if (check(name, samples, count, rate, enc, err, errlen)) return -1;
    const size_t bytes = enc == FG_WAV_FLOAT ? 4 : 2;
    unsigned char buf[64 + BLOCK * 4];
    size_t n = header(buf, count, rate, enc);
    for (size_t done = 0; done < count;) {
        const size_t k = count - done < BLOCK ? count - done : BLOCK;
        encode(buf + n, samples + done, k, enc);
        if (fg_files_write_all(fd, buf, n + k * bytes) != 0) {
            snprintf(err, errlen, "%s: cannot write WAV file: %s", name, strerror(errno));
            return -1;
        }
        done += k;
        n = 0;
    }
    return 0;
}

int fg_wav_write(const char *path, const float *samples, size_t count, int rate, fg_wav_encoding enc, char *err,
                 size_t errlen) {
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create WAV file: %s", path, strerror(errno));
        return -1;
    }
    int rc = fg_wav_write_fd(fd, path, samples, count, rate, enc, err, errlen);
    if (close(fd) != 0 && rc == 0) {
        snprintf(err, errlen, "%s: cannot write WAV file: %s", path, strerror(errno));
        rc = -1;
    }
    return rc;
}
