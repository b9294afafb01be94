/*
 * fuzz_curve.c — libFuzzer target over the intensity-curve parser
 * (fg_curve_parse, the FG_PARAM_CURVE text of a graph file).  The input is
 * the curve's JSON; an accepted curve is prepared for a few seconds and
 * evaluated across and beyond them.  Any crash, leak or sanitizer report is
 * a failure, and so is a value outside [0, FG_CURVE_MAX_INTENSITY] (NaN
 * included).
 */
#include "fg_curve.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    char *json = malloc(size + 1);
    if (!json) return 0;
    memcpy(json, data, size);
    json[size] = 0;
    fg_curve c;
    char path[128];
    char err[512] = "";
    if (fg_curve_parse(json, &c, path, sizeof path, err, sizeof err) == 0 && fg_curve_prepare(&c, 4.0) == 0) {
        for (int i = -20; i <= 120; i++) {
            double v = fg_curve_eval(&c, i / 20.0);
            if (!(v >= 0 && v <= FG_CURVE_MAX_INTENSITY)) abort();
        }
        static const double far[] = {-1e6, 1e6, -1e300, 1e300};
        for (size_t i = 0; i < sizeof far / sizeof far[0]; i++) {
            double v = fg_curve_eval(&c, far[i]);
            if (!(v >= 0 && v <= FG_CURVE_MAX_INTENSITY)) abort();
        }
    }
    fg_curve_free(&c);
    free(json);
    return 0;
}
