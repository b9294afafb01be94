#include "fg_curve.h"

#include <cjson/cJSON.h>
#include <facegraph/plugin.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* First error wins, like host->error. */
__attribute__((format(printf, 3, 4))) static void curve_err(char *err, size_t err_len, const char *fmt, ...) {
    if (!err || !err_len || err[0]) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, err_len, fmt, ap);
    va_end(ap);
}

/* Generator params in c->p:
 *   constant:    p0 value
 *   ease_in_out: p0 from, p1 to, p2 start, p3 duration
 *   pulse:       p0 low, p1 high, p2 period, p3 duty, p4 ramp
 *   random_walk: p0 mean, p1 sigma, p2 step, p3 min, p4 max, p5 tau */

/* Times (key times, starts, durations, periods, steps) stay within
 * FG_CURVE_MAX_SECONDS of zero and keys at least FG_CURVE_MIN_GAP apart:
 * wider spans overflow the Hermite terms (h * m) to infinity and NaN, and
 * closer keys their slopes. */
#define FG_CURVE_MAX_SECONDS 1e6
#define FG_CURVE_MIN_GAP 1e-6

static int set_path(char *buf, size_t len, const char *fmt, size_t a, size_t b) {
    snprintf(buf, len, fmt, a, b);
    return FG_EINVAL;
}

/* Fritsch–Carlson tangents: zero at extrema and flats, limited so each
 * Hermite segment is monotone (hence inside its two key values). */
static void monotone_tangents(const double *t, const double *v, double *m, size_t n) {
    if (n < 2) {
        if (n) m[0] = 0;
        return;
    }
    for (size_t i = 0; i < n; i++) {
        double dl = i > 0 ? (v[i] - v[i - 1]) / (t[i] - t[i - 1]) : 0;
        double dr = i + 1 < n ? (v[i + 1] - v[i]) / (t[i + 1] - t[i]) : 0;
        if (i == 0) m[i] = dr;
        else if (i + 1 == n) m[i] = dl;
        else m[i] = (dl * dr <= 0) ? 0 : (dl + dr) / 2;
    }
    /* The limit |(m_i, m_i+1)| <= 3 |d| is applied without dividing by d:
     * m / d overflows to infinity for a tiny (subnormal) secant slope d,
     * and the tangents then became NaN. */
    for (size_t i = 0; i + 1 < n; i++) {
        double d = (v[i + 1] - v[i]) / (t[i + 1] - t[i]);
        if (d == 0) {
            m[i] = m[i + 1] = 0;
            continue;
        }
        if (m[i] != 0 && (m[i] < 0) != (d < 0)) m[i] = 0;
        if (m[i + 1] != 0 && (m[i + 1] < 0) != (d < 0)) m[i + 1] = 0;
        double r = hypot(m[i], m[i + 1]), lim = 3 * fabs(d);
        if (r > lim) {
            m[i] *= lim / r;
            m[i + 1] *= lim / r;
        }
    }
}

int fg_curve_from_keys(fg_curve *c, const double *t, const double *v, size_t n, int interp) {
    memset(c, 0, sizeof *c);
    c->kind = FG_CURVE_KEYS;
    c->interp = interp;
    c->count = n;
    c->t = malloc((n + 1) * sizeof *c->t);
    c->v = malloc((n + 1) * sizeof *c->v);
    c->m = malloc((n + 1) * sizeof *c->m);
    if (!c->t || !c->v || !c->m) {
        fg_curve_free(c);
        return FG_ENOMEM;
    }
    memcpy(c->t, t, n * sizeof *t);
    memcpy(c->v, v, n * sizeof *v);
    monotone_tangents(c->t, c->v, c->m, n);
    return FG_OK;
}

void fg_curve_free(fg_curve *c) {
    free(c->t);
    free(c->v);
    free(c->m);
    c->t = c->v = c->m = NULL;
    c->count = 0;
}

/* Optional number field in [lo, hi] (hi < lo: no upper bound). */
static int num_field(const cJSON *o, const char *key, double def, double lo, double hi, double *out, char *path,
                     size_t plen, char *err, size_t err_len) {
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(o, key);
    *out = def;
    if (!it) return FG_OK;
    if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
        snprintf(path, plen, "%s", key);
        curve_err(err, err_len, "expected a number, got %s", cJSON_IsString(it) ? "a string" : "another type");
        return FG_EINVAL;
    }
    double v = it->valuedouble;
    if (v < lo || (hi >= lo && v > hi)) {
        snprintf(path, plen, "%s", key);
        if (hi >= lo) curve_err(err, err_len, "expected a number in [%g, %g], got %g", lo, hi, v);
        else curve_err(err, err_len, "expected a number >= %g, got %g", lo, v);
        return FG_EINVAL;
    }
    *out = v;
    return FG_OK;
}

static int check_keys_only(const cJSON *o, const char *const *allowed, char *path, size_t plen, char *err,
                           size_t err_len) {
    for (const cJSON *it = o->child; it; it = it->next) {
        int ok = 0;
        for (int i = 0; allowed[i]; i++) ok |= strcmp(it->string, allowed[i]) == 0;
        if (!ok) {
            snprintf(path, plen, "%s", it->string);
            curve_err(err, err_len, "unknown key '%s'", it->string);
            return FG_EINVAL;
        }
    }
    return FG_OK;
}

static int parse_keys(const cJSON *o, fg_curve *c, char *path, size_t plen, char *err, size_t err_len) {
    static const char *const allowed[] = {"keys", "interp", NULL};
    if (check_keys_only(o, allowed, path, plen, err, err_len)) return FG_EINVAL;
    const cJSON *keys = cJSON_GetObjectItemCaseSensitive(o, "keys");
    const cJSON *interp = cJSON_GetObjectItemCaseSensitive(o, "interp");
    int mode = FG_INTERP_LINEAR;
    if (interp) {
        const char *s = cJSON_IsString(interp) ? interp->valuestring : NULL;
        if (s && strcmp(s, "step") == 0) mode = FG_INTERP_STEP;
        else if (s && strcmp(s, "linear") == 0) mode = FG_INTERP_LINEAR;
        else if (s && strcmp(s, "monotone") == 0) mode = FG_INTERP_MONOTONE;
        else {
            snprintf(path, plen, "interp");
            curve_err(err, err_len, "expected \"step\", \"linear\" or \"monotone\"");
            return FG_EINVAL;
        }
    }
    if (!cJSON_IsArray(keys) || cJSON_GetArraySize(keys) < 1) {
        snprintf(path, plen, "keys");
        curve_err(err, err_len, "expected a non-empty array of [t, v] pairs");
        return FG_EINVAL;
    }
    size_t n = (size_t)cJSON_GetArraySize(keys);
    double *t = calloc(n, sizeof *t), *v = calloc(n, sizeof *v);
    int rc = FG_ENOMEM;
    if (!t || !v) goto done;
    rc = FG_EINVAL;
    size_t i = 0;
    for (const cJSON *k = keys->child; k; k = k->next, i++) {
        if (!cJSON_IsArray(k) || cJSON_GetArraySize(k) != 2) {
            set_path(path, plen, "keys[%zu]", i, 0);
            curve_err(err, err_len, "expected a [t, v] pair");
            goto done;
        }
        for (int j = 0; j < 2; j++) {
            const cJSON *x = cJSON_GetArrayItem(k, j);
            if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) {
                set_path(path, plen, "keys[%zu][%zu]", i, (size_t)j);
                curve_err(err, err_len, "expected a finite number");
                goto done;
            }
        }
        t[i] = cJSON_GetArrayItem(k, 0)->valuedouble;
        v[i] = cJSON_GetArrayItem(k, 1)->valuedouble;
        if (fabs(t[i]) > FG_CURVE_MAX_SECONDS) {
            set_path(path, plen, "keys[%zu][0]", i, 0);
            curve_err(err, err_len, "key time %g s is outside [%g, %g]", t[i], -FG_CURVE_MAX_SECONDS,
                      FG_CURVE_MAX_SECONDS);
            goto done;
        }
        if (v[i] < 0 || v[i] > FG_CURVE_MAX_INTENSITY) {
            set_path(path, plen, "keys[%zu][1]", i, 0);
            curve_err(err, err_len, "intensity must be in [0, %g], got %g", FG_CURVE_MAX_INTENSITY, v[i]);
            goto done;
        }
        if (i > 0 && !(t[i] > t[i - 1])) {
            set_path(path, plen, "keys[%zu][0]", i, 0);
            curve_err(err, err_len, "key times must increase strictly (%g after %g)", t[i], t[i - 1]);
            goto done;
        }
        if (i > 0 && t[i] - t[i - 1] < FG_CURVE_MIN_GAP) {
            set_path(path, plen, "keys[%zu][0]", i, 0);
            curve_err(err, err_len, "key times must be at least %g s apart (%g after %g)", FG_CURVE_MIN_GAP, t[i],
                      t[i - 1]);
            goto done;
        }
    }
    rc = fg_curve_from_keys(c, t, v, n, mode);
done:
    free(t);
    free(v);
    return rc;
}

int fg_curve_parse(const char *json, fg_curve *c, char *path, size_t plen, char *err, size_t err_len) {
    memset(c, 0, sizeof *c);
    path[0] = 0;
    if (err && err_len) err[0] = 0;
    cJSON *root = cJSON_Parse(json ? json : "");
    int rc = FG_EINVAL;
    if (!root) {
        curve_err(err, err_len, "not valid JSON");
        return FG_EINVAL;
    }
    if (cJSON_IsNumber(root)) { /* a bare number is a constant */
        if (!isfinite(root->valuedouble) || root->valuedouble < 0 || root->valuedouble > FG_CURVE_MAX_INTENSITY) {
            curve_err(err, err_len, "intensity must be in [0, %g], got %g", FG_CURVE_MAX_INTENSITY, root->valuedouble);
            goto done;
        }
        c->kind = FG_CURVE_CONSTANT;
        c->p[0] = root->valuedouble;
        rc = FG_OK;
        goto done;
    }
    if (!cJSON_IsObject(root)) {
        curve_err(err, err_len, "expected an object with \"keys\" or \"generator\"");
        goto done;
    }
    const cJSON *gen = cJSON_GetObjectItemCaseSensitive(root, "generator");
    if (!gen) {
        rc = parse_keys(root, c, path, plen, err, err_len);
        goto done;
    }
    const char *g = cJSON_IsString(gen) ? gen->valuestring : "";
    double *p = c->p;
    if (strcmp(g, "constant") == 0) {
        static const char *const allowed[] = {"generator", "value", NULL};
        c->kind = FG_CURVE_CONSTANT;
        if (check_keys_only(root, allowed, path, plen, err, err_len) ||
            num_field(root, "value", 1, 0, FG_CURVE_MAX_INTENSITY, &p[0], path, plen, err, err_len))
            goto done;
    } else if (strcmp(g, "ease_in_out") == 0) {
        static const char *const allowed[] = {"generator", "from", "to", "start", "duration", NULL};
        c->kind = FG_CURVE_EASE;
        if (check_keys_only(root, allowed, path, plen, err, err_len) ||
            num_field(root, "from", 0, 0, FG_CURVE_MAX_INTENSITY, &p[0], path, plen, err, err_len) ||
            num_field(root, "to", 1, 0, FG_CURVE_MAX_INTENSITY, &p[1], path, plen, err, err_len) ||
            num_field(root, "start", 0, 0, FG_CURVE_MAX_SECONDS, &p[2], path, plen, err, err_len) ||
            num_field(root, "duration", 1, 0, FG_CURVE_MAX_SECONDS, &p[3], path, plen, err, err_len))
            goto done;
    } else if (strcmp(g, "pulse") == 0) {
        static const char *const allowed[] = {"generator", "low", "high", "period", "duty", "ramp", NULL};
        c->kind = FG_CURVE_PULSE;
        if (check_keys_only(root, allowed, path, plen, err, err_len) ||
            num_field(root, "low", 0, 0, FG_CURVE_MAX_INTENSITY, &p[0], path, plen, err, err_len) ||
            num_field(root, "high", 1, 0, FG_CURVE_MAX_INTENSITY, &p[1], path, plen, err, err_len) ||
            num_field(root, "period", 2, 1e-3, FG_CURVE_MAX_SECONDS, &p[2], path, plen, err, err_len) ||
            num_field(root, "duty", 0.5, 0, 1, &p[3], path, plen, err, err_len) ||
            num_field(root, "ramp", 0.2, 0, FG_CURVE_MAX_SECONDS, &p[4], path, plen, err, err_len))
            goto done;
    } else if (strcmp(g, "random_walk") == 0) {
        static const char *const allowed[] = {"generator", "seed", "mean", "sigma", "step", "min", "max", "tau", NULL};
        double seed;
        c->kind = FG_CURVE_RANDOM_WALK;
        if (check_keys_only(root, allowed, path, plen, err, err_len) ||
            num_field(root, "seed", 1, 0, 9007199254740992.0, &seed, path, plen, err, err_len) ||
            num_field(root, "mean", 0.6, 0, FG_CURVE_MAX_INTENSITY, &p[0], path, plen, err, err_len) ||
            num_field(root, "sigma", 0.25, 0, FG_CURVE_MAX_INTENSITY, &p[1], path, plen, err, err_len) ||
            num_field(root, "step", 0.5, 0.01, FG_CURVE_MAX_SECONDS, &p[2], path, plen, err, err_len) ||
            num_field(root, "min", 0, 0, FG_CURVE_MAX_INTENSITY, &p[3], path, plen, err, err_len) ||
            num_field(root, "max", 1, 0, FG_CURVE_MAX_INTENSITY, &p[4], path, plen, err, err_len) ||
            num_field(root, "tau", 1.5, 0.01, FG_CURVE_MAX_SECONDS, &p[5], path, plen, err, err_len))
            goto done;
        if (p[3] > p[4]) {
            snprintf(path, plen, "min");
            curve_err(err, err_len, "min (%g) is above max (%g)", p[3], p[4]);
            goto done;
        }
        if (p[0] < p[3] || p[0] > p[4]) {
            snprintf(path, plen, "mean");
            curve_err(err, err_len, "mean (%g) must lie in [min, max] = [%g, %g]", p[0], p[3], p[4]);
            goto done;
        }
        c->seed = (uint64_t)seed;
    } else {
        snprintf(path, plen, "generator");
        curve_err(err, err_len, "unknown generator '%s' (expected constant, ease_in_out, pulse, random_walk)", g);
        goto done;
    }
    rc = FG_OK;
done:
    cJSON_Delete(root);
    return rc;
}

static double gauss(fg_rng *r) {
    double u = fg_rng_uniform(r), v = fg_rng_uniform(r);
    return sqrt(-2.0 * log(1.0 - u)) * cos(6.283185307179586 * v);
}

int fg_curve_prepare(fg_curve *c, double duration) {
    if (c->kind != FG_CURVE_RANDOM_WALK) return FG_OK;
    double mean = c->p[0], sigma = c->p[1], step = c->p[2], lo = c->p[3], hi = c->p[4];
    double a = exp(-step / c->p[5]);
    size_t n = (size_t)ceil((duration > 0 ? duration : 0) / step) + 2;
    free(c->t);
    free(c->v);
    free(c->m);
    c->t = malloc(n * sizeof *c->t);
    c->v = malloc(n * sizeof *c->v);
    c->m = malloc(n * sizeof *c->m);
    if (!c->t || !c->v || !c->m) {
        fg_curve_free(c);
        return FG_ENOMEM;
    }
    fg_rng r;
    fg_rng_seed(&r, c->seed);
    double x = mean + sigma * gauss(&r);
    for (size_t i = 0; i < n; i++) {
        if (i) x = mean + a * (x - mean) + sigma * sqrt(1 - a * a) * gauss(&r);
        /* Reflect into [lo, hi] so the walk neither sticks nor leaves. */
        for (int k = 0; k < 8 && (x < lo || x > hi); k++) x = x < lo ? 2 * lo - x : 2 * hi - x;
        if (x < lo) x = lo;
        if (x > hi) x = hi;
        c->t[i] = (double)i * step;
        c->v[i] = x;
    }
    c->count = n;
    monotone_tangents(c->t, c->v, c->m, n);
    return FG_OK;
}

static double smoothstep(double x) {
    if (x <= 0) return 0;
    if (x >= 1) return 1;
    return x * x * (3 - 2 * x);
}

static double clamp_intensity(double x) { return x < 0 ? 0 : x > FG_CURVE_MAX_INTENSITY ? FG_CURVE_MAX_INTENSITY : x; }

static double eval_keys(const fg_curve *c, int interp, double t) {
    size_t n = c->count;
    if (n == 0) return 0;
    if (t <= c->t[0]) return c->v[0];
    if (t >= c->t[n - 1]) return c->v[n - 1];
    size_t lo = 0, hi = n - 1; /* c->t[lo] <= t < c->t[hi] */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (c->t[mid] <= t) lo = mid;
        else hi = mid;
    }
    double h = c->t[hi] - c->t[lo], s = (t - c->t[lo]) / h;
    if (interp == FG_INTERP_STEP) return c->v[lo];
    if (interp == FG_INTERP_LINEAR) return c->v[lo] + s * (c->v[hi] - c->v[lo]);
    double s2 = s * s, s3 = s2 * s;
    double v = (2 * s3 - 3 * s2 + 1) * c->v[lo] + (s3 - 2 * s2 + s) * h * c->m[lo] + (-2 * s3 + 3 * s2) * c->v[hi] +
               (s3 - s2) * h * c->m[hi];
    /* Monotone segments cannot overshoot; the clamp only absorbs rounding. */
    double a = c->v[lo] < c->v[hi] ? c->v[lo] : c->v[hi], b = c->v[lo] < c->v[hi] ? c->v[hi] : c->v[lo];
    return v < a ? a : v > b ? b : v;
}

double fg_curve_eval(const fg_curve *c, double t) {
    const double *p = c->p;
    switch (c->kind) {
    case FG_CURVE_KEYS: return clamp_intensity(eval_keys(c, c->interp, t));
    case FG_CURVE_CONSTANT: return p[0];
    case FG_CURVE_EASE:
        if (p[3] <= 0) return t < p[2] ? p[0] : p[1];
        return p[0] + (p[1] - p[0]) * smoothstep((t - p[2]) / p[3]);
    case FG_CURVE_PULSE: {
        if (p[3] >= 1) return p[1];
        if (p[3] <= 0) return p[0];
        double period = p[2], up = p[3] * period, ph = fmod(t, period);
        if (ph < 0) ph += period;
        double rise = p[4] < up ? p[4] : up, fall = p[4] < period - up ? p[4] : period - up;
        double x;
        if (ph < up) x = rise > 0 ? smoothstep(ph / rise) : 1;
        else x = fall > 0 ? 1 - smoothstep((ph - up) / fall) : 0;
        return p[0] + (p[1] - p[0]) * x;
    }
    case FG_CURVE_RANDOM_WALK: return clamp_intensity(eval_keys(c, FG_INTERP_MONOTONE, t));
    default: return 0;
    }
}
