#include "fg_wav.h"

#include <sndfile.h>
#include <stdio.h>

int fg_wav_write(const char *path, const float *samples, size_t count, int rate,
                 fg_wav_encoding enc, char *err, size_t errlen) {
    if (rate <= 0) {
        snprintf(err, errlen, "%s: invalid sample rate %d Hz", path, rate);
        return -1;
    }
    if (count == 0 || !samples) {
        snprintf(err, errlen, "%s: the audio has no samples (zero-length clip)", path);
        return -1;
    }
    SF_INFO info = {0};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | (enc == FG_WAV_FLOAT ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
    SNDFILE *f = sf_open(path, SFM_WRITE, &info);
    if (!f) {
        snprintf(err, errlen, "%s: cannot create WAV file: %s", path, sf_strerror(NULL));
        return -1;
    }
    /* Clip rather than wrap: libsndfile's float→int16 conversion would
     * overflow on samples just outside [-1, 1]. */
    sf_command(f, SFC_SET_CLIPPING, NULL, SF_TRUE);
    sf_count_t n = sf_write_float(f, samples, (sf_count_t)count);
    int rc = 0;
    if (n != (sf_count_t)count) {
        snprintf(err, errlen, "%s: short write (%lld of %zu samples): %s", path, (long long)n,
                 count, sf_strerror(f));
        rc = -1;
    }
    if (sf_close(f) != 0 && rc == 0) {
        snprintf(err, errlen, "%s: error closing WAV file", path);
        rc = -1;
    }
    return rc;
}
