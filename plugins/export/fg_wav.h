/* fg_wav — write mono samples to a WAV file: RIFF/WAVE, one fmt and one
 * data chunk (and the fact chunk float needs).  Written here rather than
 * through libsndfile (which reads the users' recordings): it loads seven
 * codec libraries a PCM file never uses, 1.6-2.5 ms of a short line's run. */
#ifndef FG_WAV_H
#define FG_WAV_H
#include <stddef.h>

typedef enum fg_wav_encoding {
    FG_WAV_PCM16 = 0, /* 16-bit integer PCM: what every player reads */
    FG_WAV_FLOAT = 1  /* 32-bit float: bit-exact copy of the samples  */
} fg_wav_encoding;

/* Write `count` samples at `rate` Hz to `path` (the file is created or
 * truncated; atomic placement is the caller's business).  Returns 0, or -1
 * with a message naming `path` in err[errlen]. */
int fg_wav_write(const char *path, const float *samples, size_t count, int rate, fg_wav_encoding enc, char *err,
                 size_t errlen);

/* The same into the open descriptor fd (not closed; written in order, so
 * a pipe will do).  `name` is for messages. */
int fg_wav_write_fd(int fd, const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc,
                    char *err, size_t errlen);

/* The whole file in memory: *file (malloc'd, the caller frees it) of
 * *size bytes, the same bytes fg_wav_write_fd writes.  Returns 0, or -1
 * with a message naming `name` in err[errlen]. */
int fg_wav_encode(const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc,
                  unsigned char **file, size_t *size, char *err, size_t errlen);

#endif
