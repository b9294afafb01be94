#define _POSIX_C_SOURCE 200809L /* O_CLOEXEC */
#include "fg_wav.h"

#include <errno.h>
#include <fcntl.h>
#include <sndfile.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int fg_wav_write_fd(int fd, const char *name, const float *samples, size_t count, int rate, fg_wav_encoding enc,
                    char *err, size_t errlen) {
    if (rate <= 0) {
        snprintf(err, errlen, "%s: invalid sample rate %d Hz", name, rate);
        return -1;
    }
    if (count == 0 || !samples) {
        snprintf(err, errlen, "%s: the audio has no samples (zero-length clip)", name);
        return -1;
    }
    SF_INFO info = {0};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | (enc == FG_WAV_FLOAT ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
    SNDFILE *f = sf_open_fd(fd, SFM_WRITE, &info, 0);
    if (!f) {
        snprintf(err, errlen, "%s: cannot create WAV file: %s", name, sf_strerror(NULL));
        return -1;
    }
    /* Clip rather than wrap: libsndfile's float→int16 conversion would
     * overflow on samples just outside [-1, 1]. */
    sf_command(f, SFC_SET_CLIPPING, NULL, SF_TRUE);
    sf_count_t n = sf_write_float(f, samples, (sf_count_t)count);
    int rc = 0;
    if (n != (sf_count_t)count || sf_error(f) != SF_ERR_NO_ERROR) {
        snprintf(err, errlen, "%s: short write (%lld of %zu samples): %s", name, (long long)n, count, sf_strerror(f));
        rc = -1;
    }
    /* The header is rewritten at close: its failure is a write error too. */
    if (sf_close(f) != 0 && rc == 0) {
        snprintf(err, errlen, "%s: error closing WAV file", name);
        rc = -1;
    }
    return rc;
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
