/*
 * fuzz_csv.c — libFuzzer target over the CSV marker-track reader
 * (fg_tracks_read_csv): the input is a whole CSV file.  Any crash, leak or
 * sanitizer report is a failure, and so is an accepted file that breaks the
 * reader's promises (fg_tracks.h: enough frames, a rate and duration in
 * bounds, every sample NaN or a coordinate within the bounds, labels
 * without control bytes).
 */
#define _POSIX_C_SOURCE 200809L /* fmemopen */
#include "fg_tracks.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size == 0) return 0; /* fmemopen needs a buffer */
    FILE *f = fmemopen((void *)data, size, "r");
    if (!f) return 0;
    fg_tracks t;
    char err[FG_EMSG_LEN] = "";
    if (fg_tracks_read_csv(f, "fuzz.csv", &t, err, sizeof err) == 0) {
        if (t.points == 0 || t.frames < FG_TRACKS_MIN_FRAMES || t.frames > FG_TRACKS_MAX_FRAMES ||
            !(t.rate >= FG_TRACKS_MIN_RATE && t.rate <= FG_TRACKS_MAX_RATE))
            abort();
        for (size_t i = 0; i < t.points * t.frames * 3; i++)
            if (!isnan(t.xyz[i]) && !(fabsf(t.xyz[i]) <= FG_TRACKS_MAX_MM)) abort();
        for (size_t k = 0; k < t.points; k++) /* labels reach one-line messages */
            for (const char *q = t.labels[k]; *q; q++)
                if ((unsigned char)*q < 0x20 || *q == 0x7f) abort();
    }
    fclose(f);
    fg_tracks_free(&t);
    return 0;
}
