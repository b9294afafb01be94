/*
 * fuzz_wav.c — libFuzzer target over the recorded line's audio reader
 * (fg_audio_read, libsndfile underneath): the input is a whole audio file.
 * Any crash, leak or sanitizer report is a failure, and so is an accepted
 * file that breaks the reader's promises: samples, a rate in 8-192 kHz,
 * every sample finite and within +-100.
 */
#define _POSIX_C_SOURCE 200809L
#include "fg_recorded.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_input.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fg_fuzz_input_file("input.wav", data, size);
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char err[768];
    if (fg_audio_read(path, &u, err, sizeof err) == FG_OK) {
        if (u.sample_count == 0 || !u.samples || u.sample_rate < 8000 || u.sample_rate > 192000) abort();
        for (size_t i = 0; i < u.sample_count; i++)
            if (!(fabsf(u.samples[i]) <= 100.0f)) abort();
    } else if (!err[0]) {
        abort(); /* a refusal always says why */
    }
    fg_utterance_free(&u);
    return 0;
}
