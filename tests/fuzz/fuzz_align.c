/*
 * fuzz_align.c — libFuzzer target over the alignment readers of recorded
 * lines (fg_alignment_read): the input is a whole alignment file, read as
 * the format FG_FUZZ_FORMAT names (TextGrid, JSON phonemes and Rhubarb
 * JSON, or Rhubarb TSV).  Any crash, leak or sanitizer report is a
 * failure, and so is an accepted file whose phonemes are not finite,
 * sorted, non-overlapping times from 0 to the duration.
 */
#define _POSIX_C_SOURCE 200809L
#include "fg_speech.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_input.h"

static void check(const fg_utterance *u) {
    double t = 0;
    if (!(u->duration >= 0) || !isfinite(u->duration) || u->count == 0) abort();
    for (size_t i = 0; i < u->count; i++) {
        const fg_phoneme *p = &u->phonemes[i];
        if (!p->symbol || !isfinite(p->start) || !isfinite(p->end)) abort();
        if (p->start < t - 1e-6 || p->end < p->start || p->end > u->duration + 1e-6) abort();
        t = p->end;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const int formats[] = {FG_FUZZ_FORMAT, FG_FUZZ_FORMAT2};
    const char *path = fg_fuzz_input_file("input.txt", data, size);
    for (int k = 0; k < 2; k++) {
        if (k && formats[1] == formats[0]) break;
        fg_utterance u;
        char err[768] = "";
        if (fg_alignment_read(path, formats[k], NULL, &u, NULL, NULL, err, sizeof err) == FG_OK) {
            check(&u);
            fg_utterance_free(&u);
        } else if (!err[0]) {
            abort();
        }
    }
    return 0;
}
