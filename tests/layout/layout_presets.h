/* The layout presets written out by hand (eq. 4-5: ramps multiplied along
 * the documented trees), for the layout's own tests and the mixer's. */
#ifndef FG_TEST_LAYOUT_PRESETS_H
#define FG_TEST_LAYOUT_PRESETS_H
#include "fg_check.h"
#include "fg_layout.h"

/* a side's weight of a split at `at` with joint J, written from eq. (5). */
static inline double ramp(double v, double at_in, double joint) {
    /* The layout stores at and joint as floats: the same boundaries. */
    double at = (float)at_in, J = (float)joint, s = at - J / 2, e = at + J / 2;
    if (v <= s) return 1;
    if (v >= e) return 0;
    return (e - v) / (e - s);
}

typedef struct preset_case {
    const char *name;
    size_t regions;
    const char *names[4];
} preset_case;

static const preset_case presets[] = {
    {"left_right", 2, {"right", "left"}},
    {"upper_lower", 2, {"lower", "upper"}},
    {"left_middle_right", 3, {"right", "middle", "left"}},
    {"upper_middle_lower", 3, {"lower", "middle", "upper"}},
    {"left_upperright_lowerright", 3, {"lower_right", "upper_right", "left"}},
    {"quadrants", 4, {"lower_right", "upper_right", "lower_left", "upper_left"}},
};

/* The documented preset trees, region by region. */
static inline void expected(int preset, double x, double y, double *w) {
    double rx = ramp(x, 0.5, 0.1), ry = ramp(y, 0.55, 0.1);
    switch (preset) {
    case 0:
        w[0] = rx;
        w[1] = 1 - rx;
        break;
    case 1:
        w[0] = ry;
        w[1] = 1 - ry;
        break;
    case 2: {
        double a = ramp(x, 0.38, 0.08), b = ramp(x, 0.62, 0.08);
        w[0] = a;
        w[1] = (1 - a) * b;
        w[2] = (1 - a) * (1 - b);
        break;
    }
    case 3: {
        double a = ramp(y, 0.42, 0.08), b = ramp(y, 0.6, 0.08);
        w[0] = a;
        w[1] = (1 - a) * b;
        w[2] = (1 - a) * (1 - b);
        break;
    }
    case 4:
        w[0] = rx * ry;
        w[1] = rx * (1 - ry);
        w[2] = 1 - rx;
        break;
    default:
        w[0] = rx * ry;
        w[1] = rx * (1 - ry);
        w[2] = (1 - rx) * ry;
        w[3] = (1 - rx) * (1 - ry);
        break;
    }
}

static inline int parse(const char *json, fg_layout_tree *t) {
    char path[256], msg[400];
    int rc = fg_layout_parse(json, "params.layout", t, path, sizeof path, msg, sizeof msg);
    CHECK(rc == FG_OK, "%s: %s: %s", json, path, msg);
    return rc;
}

#endif
