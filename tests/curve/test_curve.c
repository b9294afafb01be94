/* Intensity curves: every interpolation and generator stays in [0, 1] and
 * hits its keys; bad curves are rejected with a JSON path. */
#include <math.h>
#include <string.h>

#include "fg_curve.h"
#include "fg_check.h"

static void range_check(const char *json, double T, int *failures_out) {
    fg_curve c;
    char path[64];
    char err[512] = "";
    int rc = fg_curve_parse(json, &c, path, sizeof path, err, sizeof err);
    CHECK(rc == 0, "%s: %s at %s", json, err, path);
    if (rc) return;
    fg_curve_prepare(&c, T);
    double lo = 1, hi = 0;
    for (int i = -100; i <= 10000; i++) {
        double v = fg_curve_eval(&c, T * i / 10000.0);
        if (v < lo) lo = v;
        if (v > hi) hi = v;
        if (!(v >= 0 && v <= 1)) {
            (*failures_out)++;
            break;
        }
    }
    CHECK(lo >= 0 && hi <= 1, "%s: range [%g, %g]", json, lo, hi);
    fg_curve_free(&c);
}

int main(void) {
    /* Keys that would overshoot with an ordinary cubic: 0 → 1 → 1 → 0 → 1. */
    const double t[] = {0, 0.3, 0.6, 0.7, 2.0};
    const double v[] = {0, 1, 1, 0, 1};
    const char *modes[] = {"step", "linear", "monotone"};
    for (int mode = 0; mode < 3; mode++) {
        fg_curve c;
        REQUIRE(fg_curve_from_keys(&c, t, v, 5, mode) == 0, "alloc");
        for (int k = 0; k < 5; k++)
            CHECK(fabs(fg_curve_eval(&c, t[k]) - v[k]) < 1e-12, "%s misses key %d: %g", modes[mode], k,
                  fg_curve_eval(&c, t[k]));
        for (int i = 0; i <= 20000; i++) {
            double x = -0.5 + 3.0 * i / 20000.0, y = fg_curve_eval(&c, x);
            if (!(y >= 0 && y <= 1)) {
                CHECK(0, "%s leaves [0,1] at %g: %g", modes[mode], x, y);
                break;
            }
        }
        /* Monotone between keys: on [0.7, 2.0] rising, on [0.6, 0.7] falling. */
        if (mode == 2) {
            double prev = -1;
            int mono = 1;
            for (int i = 0; i <= 1000; i++) {
                double y = fg_curve_eval(&c, 0.7 + 1.3 * i / 1000.0);
                if (y < prev - 1e-12) mono = 0;
                prev = y;
            }
            CHECK(mono, "monotone interp is not monotone on a rising segment");
            /* A flat segment stays exactly flat (no overshoot above 1). */
            CHECK(fg_curve_eval(&c, 0.45) == 1.0, "flat segment: %g", fg_curve_eval(&c, 0.45));
        }
        if (mode == 0) CHECK(fg_curve_eval(&c, 0.65) == 1.0 && fg_curve_eval(&c, 0.69) == 1.0, "step holds");
        if (mode == 1) CHECK(fabs(fg_curve_eval(&c, 0.15) - 0.5) < 1e-12, "linear midpoint");
        fg_curve_free(&c);
    }
    /* Through JSON, generators too. */
    int range_fail = 0;
    range_check("{\"keys\": [[0, 0], [0.5, 1], [1, 0.2], [1.1, 1]], \"interp\": \"monotone\"}", 3, &range_fail);
    /* The widest span and the closest keys allowed stay finite. */
    range_check("{\"keys\": [[-1e6, 0], [-999999.99999, 1], [1e6, 0.5]], \"interp\": \"monotone\"}", 3, &range_fail);
    range_check("{\"keys\": [[0, 0], [1e-6, 1], [2e-6, 0], [1e6, 1]], \"interp\": \"monotone\"}", 3, &range_fail);
    /* A subnormal value: its tiny secant slopes overflowed the limiter. */
    range_check("{\"keys\": [[0, 0], [0.7, 11e-320], [1, 0.2], [1.1, 1]], \"interp\": \"monotone\"}", 3, &range_fail);
    range_check("{\"generator\": \"constant\", \"value\": 0.25}", 3, &range_fail);
    range_check("{\"generator\": \"ease_in_out\", \"from\": 1, \"to\": 0, \"start\": 0.5, \"duration\": 1}", 3,
                &range_fail);
    range_check(
        "{\"generator\": \"pulse\", \"low\": 0.1, \"high\": 0.9, \"period\": 0.7, \"duty\": 0.3, \"ramp\": 0.1}", 5,
        &range_fail);
    for (int seed = 0; seed < 20; seed++) {
        char j[160];
        snprintf(j, sizeof j, "{\"generator\": \"random_walk\", \"seed\": %d, \"sigma\": 1, \"step\": 0.1}", seed);
        range_check(j, 30, &range_fail);
    }
    CHECK(range_fail == 0, "%d curves left [0, 2]", range_fail);

    /* Generator values at known points. */
    fg_curve c;
    char path[64];
    char err[512] = "";
    /* Animators exaggerate: intensity goes up to 2 (keys and generators). */
    REQUIRE(fg_curve_parse("{\"keys\": [[0, 0], [1, 2]], \"interp\": \"monotone\"}", &c, path, sizeof path, err,
                           sizeof err) == 0,
            "keys up to 2: %s", err);
    CHECK(fg_curve_eval(&c, 1) == 2 && fg_curve_eval(&c, 5) == 2, "keys up to 2: %g", fg_curve_eval(&c, 1));
    fg_curve_free(&c);
    REQUIRE(fg_curve_parse("{\"generator\": \"constant\", \"value\": 2}", &c, path, sizeof path, err, sizeof err) == 0,
            "constant 2: %s", err);
    CHECK(fg_curve_eval(&c, 0.5) == 2, "constant 2: %g", fg_curve_eval(&c, 0.5));
    fg_curve_free(&c);
    REQUIRE(fg_curve_parse("{\"generator\": \"ease_in_out\", \"start\": 1, \"duration\": 2}", &c, path, sizeof path,
                           err, sizeof err) == 0,
            "%s", err);
    CHECK(fg_curve_eval(&c, 0.5) == 0 && fg_curve_eval(&c, 2.0) == 0.5 && fg_curve_eval(&c, 3.5) == 1, "ease: %g %g %g",
          fg_curve_eval(&c, 0.5), fg_curve_eval(&c, 2.0), fg_curve_eval(&c, 3.5));
    fg_curve_free(&c);
    REQUIRE(fg_curve_parse("{\"generator\": \"pulse\", \"period\": 2, \"duty\": 0.5, \"ramp\": 0.2}", &c, path,
                           sizeof path, err, sizeof err) == 0,
            "%s", err);
    CHECK(fg_curve_eval(&c, 0) == 0 && fg_curve_eval(&c, 0.5) == 1 && fg_curve_eval(&c, 1.5) == 0 &&
              fg_curve_eval(&c, 2.5) == 1,
          "pulse values");
    fg_curve_free(&c);
    /* Random walk: deterministic per seed, different across seeds, smooth. */
    fg_curve a, b;
    REQUIRE(fg_curve_parse("{\"generator\": \"random_walk\", \"seed\": 7}", &a, path, sizeof path, err, sizeof err) ==
                0,
            "rw");
    REQUIRE(fg_curve_parse("{\"generator\": \"random_walk\", \"seed\": 8}", &b, path, sizeof path, err, sizeof err) ==
                0,
            "rw");
    fg_curve_prepare(&a, 10);
    fg_curve_prepare(&b, 10);
    fg_curve a2;
    fg_curve_parse("{\"generator\": \"random_walk\", \"seed\": 7}", &a2, path, sizeof path, err, sizeof err);
    fg_curve_prepare(&a2, 10);
    int same = 1, differ = 0;
    double maxstep = 0;
    for (int i = 0; i < 1000; i++) {
        double x = fg_curve_eval(&a, i / 100.0);
        same &= x == fg_curve_eval(&a2, i / 100.0);
        differ |= x != fg_curve_eval(&b, i / 100.0);
        if (i) maxstep = fmax(maxstep, fabs(x - fg_curve_eval(&a, (i - 1) / 100.0)));
    }
    CHECK(same && differ, "random walk determinism (same %d differ %d)", same, differ);
    CHECK(maxstep < 0.05, "random walk jumps %g per frame", maxstep);
    fg_curve_free(&a);
    fg_curve_free(&b);
    fg_curve_free(&a2);

    /* Bad curves: message and JSON path. */
    struct {
        const char *json, *path, *msg;
    } bad[] = {
        {"{\"keys\": [[0, 0], [1, 2.5]]}", "keys[1][1]", "intensity must be in [0, 2], got 2.5"},
        {"{\"keys\": [[0, 0], [1, 1], [0.5, 0]]}", "keys[2][0]", "key times must increase strictly (0.5 after 1)"},
        {"{\"keys\": [[0, 0], [1, \"x\"]]}", "keys[1][1]", "expected a finite number"},
        {"{\"keys\": []}", "keys", "expected a non-empty array of [t, v] pairs"},
        {"{\"keys\": [[0, 1]], \"interp\": \"cubic\"}", "interp", "expected \"step\", \"linear\" or \"monotone\""},
        {"{\"generator\": \"pulse\", \"high\": 2.01}", "high", "expected a number in [0, 2], got 2.01"},
        {"{\"generator\": \"sine\"}", "generator",
         "unknown generator 'sine' (expected constant, ease_in_out, pulse, random_walk)"},
        {"{\"generator\": \"constant\", \"valu\": 1}", "valu", "unknown key 'valu'"},
        {"[1, 2", "", "not valid JSON"},
        /* Spans that overflowed the interpolation to NaN, and their kin. */
        {"{\"keys\": [[-1e308, 0], [1e308, 1]], \"interp\": \"monotone\"}", "keys[0][0]",
         "key time -1e+308 s is outside [-1e+06, 1e+06]"},
        {"{\"keys\": [[0, 0], [1e-320, 1]]}", "keys[1][0]",
         "key times must be at least 1e-06 s apart (9.99989e-321 after 0)"},
        {"{\"generator\": \"ease_in_out\", \"start\": 1e308}", "start", "expected a number in [0, 1e+06], got 1e+308"},
        {"{\"generator\": \"random_walk\", \"tau\": 1e300}", "tau", "expected a number in [0.01, 1e+06], got 1e+300"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char e[512] = "";
        int rc = fg_curve_parse(bad[i].json, &c, path, sizeof path, e, sizeof e);
        CHECK(rc != 0, "accepted %s", bad[i].json);
        CHECK(strcmp(path, bad[i].path) == 0, "%s: path '%s'", bad[i].json, path);
        CHECK(strcmp(e, bad[i].msg) == 0, "%s: message '%s'", bad[i].json, e);
        fg_curve_free(&c);
    }
    /* NaN can't be written in JSON; cJSON rejects it as not valid JSON. */
    char e[512] = "";
    CHECK(fg_curve_parse("{\"keys\": [[0, NaN]]}", &c, path, sizeof path, e, sizeof e) != 0, "NaN accepted");
    TEST_DONE();
}
