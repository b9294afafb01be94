/*
 * fuzz_c3d.c — libFuzzer target over the C3D marker reader (fg_c3d_parse):
 * the input is a whole C3D file.  Any crash, leak or sanitizer report is a
 * failure, and so is an accepted file that breaks the reader's promises
 * (fg_tracks.h: enough frames, a rate and duration in bounds, every sample
 * NaN or a coordinate within the bounds, labels without control bytes).
 */
#include "fg_c3d.h"
#include "fg_tracks.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    fg_c3d c;
    char err[FG_EMSG_LEN] = "";
    if (fg_c3d_parse(data, size, "fuzz.c3d", &c, err, sizeof err) == 0) {
        if (c.points == 0 || c.frames < FG_TRACKS_MIN_FRAMES || c.frames > FG_TRACKS_MAX_FRAMES ||
            !(c.rate >= FG_TRACKS_MIN_RATE && c.rate <= FG_TRACKS_MAX_RATE))
            abort();
        for (size_t i = 0; i < c.points * c.frames * 3; i++)
            if (!isnan(c.xyz[i]) && !(fabsf(c.xyz[i]) <= FG_TRACKS_MAX_MM)) abort();
        for (size_t k = 0; k < c.points; k++) /* labels reach one-line messages */
            for (const char *q = c.labels[k]; *q; q++)
                if ((unsigned char)*q < 0x20 || *q == 0x7f) abort();
    }
    fg_c3d_free(&c);
    return 0;
}
