#include "fe_curve_edit.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fg_registry.h"

const char *const fe_curve_generators[] = {"constant", "ease_in_out", "pulse", "random_walk", NULL};

/* The ranges lib/curve accepts (fg_curve.c's num_field calls). */
static const fe_curve_gen_param constant_params[] = {{"value", 1, 0, FG_CURVE_MAX_INTENSITY, NULL}};
static const fe_curve_gen_param ease_params[] = {
    {"from", 0, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"to", 1, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"start", 0, 0, 1e6, "s"},
    {"duration", 1, 0, 1e6, "s"},
};
static const fe_curve_gen_param pulse_params[] = {
    {"low", 0, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"high", 1, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"period", 2, 1e-3, 1e6, "s"},
    {"duty", 0.5, 0, 1, NULL},
    {"ramp", 0.2, 0, 1e6, "s"},
};
static const fe_curve_gen_param walk_params[] = {
    {"seed", 1, 0, 2147483647.0, NULL},
    {"mean", 0.6, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"sigma", 0.25, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"step", 0.5, 0.01, 1e6, "s"},
    {"min", 0, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"max", 1, 0, FG_CURVE_MAX_INTENSITY, NULL},
    {"tau", 1.5, 0.01, 1e6, "s"},
};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

const fe_curve_gen_param *fe_curve_generator_params(const char *gen, size_t *n) {
    static const struct {
        const char *name;
        const fe_curve_gen_param *p;
        size_t n;
    } table[] = {{"constant", constant_params, COUNT(constant_params)},
                 {"ease_in_out", ease_params, COUNT(ease_params)},
                 {"pulse", pulse_params, COUNT(pulse_params)},
                 {"random_walk", walk_params, COUNT(walk_params)}};
    for (size_t i = 0; gen && i < COUNT(table); i++)
        if (strcmp(gen, table[i].name) == 0) {
            if (n) *n = table[i].n;
            return table[i].p;
        }
    if (n) *n = 0;
    return NULL;
}

__attribute__((format(printf, 3, 4))) static void say(char *why, size_t size, const char *fmt, ...) {
    if (!why || !size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, size, fmt, ap);
    va_end(ap);
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }
/* Six decimals: what a drag gives reads cleanly in the file. */
static double round6(double x) { return round(x * 1e6) / 1e6; }

/* Parse a curve value as the node would.  0, or -1 with the reason. */
static int parse_curve(const cJSON *curve, fg_curve *c, char *why, size_t why_size) {
    memset(c, 0, sizeof *c);
    if (!curve) {
        say(why, why_size, "no curve given");
        return -1;
    }
    char *text = cJSON_PrintUnformatted(curve);
    if (!text) {
        say(why, why_size, "out of memory");
        return -1;
    }
    char path[64];
    char err[512] = "";
    int rc = fg_curve_parse(text, c, path, sizeof path, err, sizeof err);
    free(text);
    if (rc) {
        fg_curve_free(c);
        if (path[0]) say(why, why_size, "curve.%s: %s", path, err);
        else say(why, why_size, "curve: %s", err);
        return -1;
    }
    return 0;
}

/* The value a pure function returns must be one the node accepts. */
static cJSON *checked(cJSON *out, char *why, size_t why_size) {
    if (!out) {
        say(why, why_size, "out of memory");
        return NULL;
    }
    fg_curve c;
    if (parse_curve(out, &c, why, why_size)) {
        cJSON_Delete(out);
        return NULL;
    }
    fg_curve_free(&c);
    return out;
}

int fe_curve_kind(const cJSON *curve, char *why, size_t why_size) {
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return -1;
    int kind = c.kind;
    fg_curve_free(&c);
    return kind;
}

static const cJSON *keys_of(const cJSON *curve) {
    if (!cJSON_IsObject(curve) || cJSON_GetObjectItemCaseSensitive(curve, "generator")) return NULL;
    const cJSON *keys = cJSON_GetObjectItemCaseSensitive(curve, "keys");
    return cJSON_IsArray(keys) ? keys : NULL;
}

size_t fe_curve_key_count(const cJSON *curve) {
    const cJSON *keys = keys_of(curve);
    return keys ? (size_t)cJSON_GetArraySize(keys) : 0;
}

int fe_curve_key(const cJSON *curve, size_t i, double *t, double *v) {
    const cJSON *keys = keys_of(curve);
    const cJSON *k = keys ? cJSON_GetArrayItem(keys, (int)i) : NULL;
    const cJSON *kt = cJSON_GetArrayItem(k, 0), *kv = cJSON_GetArrayItem(k, 1);
    if (!cJSON_IsNumber(kt) || !cJSON_IsNumber(kv)) return -1;
    if (t) *t = kt->valuedouble;
    if (v) *v = kv->valuedouble;
    return 0;
}

/* A keyed curve's keys as arrays (room for one more), after checking it. */
typedef struct key_list {
    size_t n;
    double *t, *v;
    const char *interp; /* borrowed from the value, NULL when absent */
} key_list;

static void keys_free(key_list *k) {
    free(k->t);
    free(k->v);
}

static int keys_read(const cJSON *curve, key_list *k, char *why, size_t why_size) {
    memset(k, 0, sizeof *k);
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return -1;
    int kind = c.kind;
    fg_curve_free(&c);
    if (kind != FG_CURVE_KEYS) {
        say(why, why_size, "the curve is a generator, not keys: switch it to keys first");
        return -1;
    }
    k->n = fe_curve_key_count(curve);
    k->t = malloc((k->n + 1) * sizeof *k->t);
    k->v = malloc((k->n + 1) * sizeof *k->v);
    if (!k->t || !k->v) {
        keys_free(k);
        say(why, why_size, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < k->n; i++) fe_curve_key(curve, i, &k->t[i], &k->v[i]);
    const cJSON *interp = cJSON_GetObjectItemCaseSensitive(curve, "interp");
    k->interp = cJSON_IsString(interp) ? interp->valuestring : NULL;
    return 0;
}

static cJSON *keys_json(const key_list *k, const char *interp) {
    cJSON *o = cJSON_CreateObject(), *arr = cJSON_AddArrayToObject(o, "keys");
    if (!arr) {
        cJSON_Delete(o);
        return NULL;
    }
    for (size_t i = 0; i < k->n; i++) {
        double pair[2] = {k->t[i], k->v[i]};
        cJSON *p = cJSON_CreateDoubleArray(pair, 2);
        if (!p || !cJSON_AddItemToArray(arr, p)) {
            cJSON_Delete(p);
            cJSON_Delete(o);
            return NULL;
        }
    }
    if (interp && !cJSON_AddStringToObject(o, "interp", interp)) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

/* Key i's time kept FE_CURVE_MIN_GAP from its neighbours, on the 1e-6 grid. */
static double fit_time(const key_list *k, size_t i, double t) {
    double lo = i > 0 ? k->t[i - 1] + FE_CURVE_MIN_GAP : -1e6;
    double hi = i + 1 < k->n ? k->t[i + 1] - FE_CURVE_MIN_GAP : 1e6;
    if (lo > hi) return k->t[i]; /* neighbours closer than the grid allows: stay */
    double r = round6(clampd(t, lo, hi));
    return r < lo ? r + 1e-6 : r > hi ? r - 1e-6 : r;
}

static double fit_value(double v) { return round6(clampd(isfinite(v) ? v : 0, 0, FG_CURVE_MAX_INTENSITY)); }

cJSON *fe_curve_add_key(const cJSON *curve, double t, double v, size_t *index_out, char *why, size_t why_size) {
    if (!isfinite(t)) {
        say(why, why_size, "key time is not a finite number");
        return NULL;
    }
    key_list k;
    if (keys_read(curve, &k, why, why_size)) return NULL;
    t = round6(clampd(t, -1e6, 1e6));
    size_t at = 0;
    while (at < k.n && k.t[at] < t) at++;
    if ((at < k.n && k.t[at] - t < FE_CURVE_MIN_GAP) || (at > 0 && t - k.t[at - 1] < FE_CURVE_MIN_GAP)) {
        say(why, why_size, "a key already lies at %g s", t);
        keys_free(&k);
        return NULL;
    }
    memmove(k.t + at + 1, k.t + at, (k.n - at) * sizeof *k.t);
    memmove(k.v + at + 1, k.v + at, (k.n - at) * sizeof *k.v);
    k.t[at] = t;
    k.v[at] = fit_value(v);
    k.n++;
    cJSON *out = checked(keys_json(&k, k.interp), why, why_size);
    keys_free(&k);
    if (out && index_out) *index_out = at;
    return out;
}

cJSON *fe_curve_move_key(const cJSON *curve, size_t i, double t, double v, char *why, size_t why_size) {
    key_list k;
    if (keys_read(curve, &k, why, why_size)) return NULL;
    if (i >= k.n) {
        say(why, why_size, "no key %zu (the curve has %zu)", i, k.n);
        keys_free(&k);
        return NULL;
    }
    k.t[i] = fit_time(&k, i, isfinite(t) ? t : k.t[i]);
    k.v[i] = fit_value(isfinite(v) ? v : k.v[i]);
    cJSON *out = checked(keys_json(&k, k.interp), why, why_size);
    keys_free(&k);
    return out;
}

cJSON *fe_curve_remove_key(const cJSON *curve, size_t i, char *why, size_t why_size) {
    key_list k;
    if (keys_read(curve, &k, why, why_size)) return NULL;
    cJSON *out = NULL;
    if (i >= k.n) say(why, why_size, "no key %zu (the curve has %zu)", i, k.n);
    else if (k.n == 1) say(why, why_size, "a keyed curve keeps at least one key");
    else {
        memmove(k.t + i, k.t + i + 1, (k.n - i - 1) * sizeof *k.t);
        memmove(k.v + i, k.v + i + 1, (k.n - i - 1) * sizeof *k.v);
        k.n--;
        out = checked(keys_json(&k, k.interp), why, why_size);
    }
    keys_free(&k);
    return out;
}

cJSON *fe_curve_set_interp(const cJSON *curve, const char *interp, char *why, size_t why_size) {
    if (!interp || (strcmp(interp, "step") && strcmp(interp, "linear") && strcmp(interp, "monotone"))) {
        say(why, why_size, "unknown interpolation \"%s\" (expected step, linear or monotone)", interp ? interp : "");
        return NULL;
    }
    key_list k;
    if (keys_read(curve, &k, why, why_size)) return NULL;
    cJSON *out = checked(keys_json(&k, interp), why, why_size);
    keys_free(&k);
    return out;
}

/* What any curve looks like, to fit another form to it. */
typedef struct curve_summary {
    double mean, lo, hi;
    double t0, v0, t1, v1; /* first and last key (or the ramp's ends) */
} curve_summary;

static void summarize(const fg_curve *c, curve_summary *s) {
    const double *p = c->p;
    memset(s, 0, sizeof *s);
    switch (c->kind) {
    case FG_CURVE_KEYS: {
        s->lo = s->hi = c->v[0];
        for (size_t i = 0; i < c->count; i++) {
            s->mean += c->v[i] / (double)c->count;
            if (c->v[i] < s->lo) s->lo = c->v[i];
            if (c->v[i] > s->hi) s->hi = c->v[i];
        }
        s->t0 = c->t[0], s->v0 = c->v[0];
        s->t1 = c->t[c->count - 1], s->v1 = c->v[c->count - 1];
        break;
    }
    case FG_CURVE_CONSTANT:
        s->mean = s->lo = s->hi = s->v0 = s->v1 = p[0];
        s->t1 = 1;
        break;
    case FG_CURVE_EASE:
        s->v0 = p[0], s->v1 = p[1], s->t0 = p[2], s->t1 = p[2] + p[3];
        s->mean = (p[0] + p[1]) / 2, s->lo = fmin(p[0], p[1]), s->hi = fmax(p[0], p[1]);
        break;
    case FG_CURVE_PULSE:
        s->lo = s->v0 = fmin(p[0], p[1]), s->hi = s->v1 = fmax(p[0], p[1]);
        s->mean = p[0] + (p[1] - p[0]) * p[3], s->t1 = p[2];
        break;
    case FG_CURVE_RANDOM_WALK: s->mean = s->v0 = s->v1 = p[0], s->lo = p[3], s->hi = p[4], s->t1 = p[2]; break;
    }
}

static int add_num(cJSON *o, const char *key, double v) { return cJSON_AddNumberToObject(o, key, round6(v)) != NULL; }

/* Set in place, so the keys keep their order in the file. */
static void set_num(cJSON *o, const char *key, double v) {
    cJSON *it = cJSON_GetObjectItemCaseSensitive(o, key);
    if (cJSON_IsNumber(it)) cJSON_SetNumberValue(it, round6(v));
    else if (!it) add_num(o, key, v);
    else cJSON_ReplaceItemInObjectCaseSensitive(o, key, cJSON_CreateNumber(round6(v)));
}

static cJSON *generator_json(const char *gen, const curve_summary *s) {
    cJSON *o = cJSON_CreateObject();
    if (!o || !cJSON_AddStringToObject(o, "generator", gen)) goto fail;
    if (strcmp(gen, "constant") == 0) {
        if (!add_num(o, "value", s->mean)) goto fail;
    } else if (strcmp(gen, "ease_in_out") == 0) {
        double start = fmax(s->t0, 0), dur = s->t1 - start;
        if (!(dur > 0)) dur = 1;
        if (!add_num(o, "from", s->v0) || !add_num(o, "to", s->v1) || !add_num(o, "start", start) ||
            !add_num(o, "duration", dur))
            goto fail;
    } else if (strcmp(gen, "pulse") == 0) {
        if (!add_num(o, "low", s->lo) || !add_num(o, "high", s->hi) || !add_num(o, "period", 2) ||
            !add_num(o, "duty", 0.5) || !add_num(o, "ramp", 0.2))
            goto fail;
    } else {
        double spread = s->hi > s->lo ? (s->hi - s->lo) / 4 : 0.25;
        if (!add_num(o, "seed", 1) || !add_num(o, "mean", clampd(s->mean, s->lo, s->hi)) ||
            !add_num(o, "sigma", spread) || !add_num(o, "step", 0.5) || !add_num(o, "min", s->lo) ||
            !add_num(o, "max", s->hi))
            goto fail;
    }
    return o;
fail:
    cJSON_Delete(o);
    return NULL;
}

cJSON *fe_curve_to_generator(const cJSON *curve, const char *gen, char *why, size_t why_size) {
    if (!fe_curve_generator_params(gen, NULL)) {
        say(why, why_size, "unknown generator \"%s\" (expected constant, ease_in_out, pulse, random_walk)",
            gen ? gen : "");
        return NULL;
    }
    const cJSON *cur = cJSON_GetObjectItemCaseSensitive(curve, "generator");
    if (cJSON_IsString(cur) && strcmp(cur->valuestring, gen) == 0)
        return checked(cJSON_Duplicate(curve, 1), why, why_size);
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return NULL;
    curve_summary s;
    summarize(&c, &s);
    fg_curve_free(&c);
    return checked(generator_json(gen, &s), why, why_size);
}

/* Fewest of the samples (t[i], v[i]) whose polyline stays within tol of
 * all of them (Douglas–Peucker); keep[] marks them. */
static void simplify(const double *t, const double *v, size_t a, size_t b, double tol, unsigned char *keep) {
    if (b <= a + 1) return;
    double worst = 0;
    size_t at = a;
    for (size_t i = a + 1; i < b; i++) {
        double s = (t[i] - t[a]) / (t[b] - t[a]);
        double d = fabs(v[i] - (v[a] + s * (v[b] - v[a])));
        if (d > worst) worst = d, at = i;
    }
    if (worst <= tol) return;
    keep[at] = 1;
    simplify(t, v, a, at, tol, keep);
    simplify(t, v, at, b, tol, keep);
}

cJSON *fe_curve_to_keys(const cJSON *curve, double duration, char *why, size_t why_size) {
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return NULL;
    if (c.kind == FG_CURVE_KEYS) {
        fg_curve_free(&c);
        return checked(cJSON_Duplicate(curve, 1), why, why_size);
    }
    if (!(duration > 0) || !isfinite(duration)) duration = 1;
    enum { SAMPLES_PER_SECOND = 50, MAX_SAMPLES = 20001 };
    size_t n = (size_t)fmin(MAX_SAMPLES, ceil(duration * SAMPLES_PER_SECOND) + 1);
    if (n < 2) n = 2;
    key_list k = {0};
    unsigned char *keep = calloc(n, 1);
    k.t = malloc(n * sizeof *k.t);
    k.v = malloc(n * sizeof *k.v);
    cJSON *out = NULL;
    if (!keep || !k.t || !k.v || fg_curve_prepare(&c, duration)) {
        say(why, why_size, "out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        k.t[i] = round6(duration * (double)i / (double)(n - 1));
        k.v[i] = fit_value(fg_curve_eval(&c, k.t[i]));
    }
    /* Widen the tolerance until the keys are few enough to drag. */
    size_t kept = 0;
    for (double tol = 0.01;; tol *= 2) {
        memset(keep, 0, n);
        keep[0] = keep[n - 1] = 1;
        simplify(k.t, k.v, 0, n - 1, tol, keep);
        kept = 0;
        for (size_t i = 0; i < n; i++) kept += keep[i];
        if (kept <= FE_CURVE_MAX_SAMPLED_KEYS) break;
    }
    size_t w = 0;
    for (size_t i = 0; i < n; i++)
        if (keep[i]) k.t[w] = k.t[i], k.v[w] = k.v[i], w++;
    k.n = w;
    /* A flat curve needs one key. */
    if (k.n == 2 && k.v[0] == k.v[1]) k.n = 1;
    out = checked(keys_json(&k, "linear"), why, why_size);
done:
    free(keep);
    keys_free(&k);
    fg_curve_free(&c);
    return out;
}

cJSON *fe_curve_set_generator_param(const cJSON *curve, const char *param, double value, char *why, size_t why_size) {
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return NULL;
    fg_curve_free(&c);
    if (c.kind == FG_CURVE_KEYS) {
        say(why, why_size, "the curve is keys, not a generator");
        return NULL;
    }
    cJSON *out;
    if (cJSON_IsNumber(curve)) { /* a bare number is a constant */
        out = cJSON_CreateObject();
        if (out &&
            (!cJSON_AddStringToObject(out, "generator", "constant") || !add_num(out, "value", curve->valuedouble))) {
            cJSON_Delete(out);
            out = NULL;
        }
    } else {
        out = cJSON_Duplicate(curve, 1);
    }
    if (!out) {
        say(why, why_size, "out of memory");
        return NULL;
    }
    const char *gen = cJSON_GetObjectItemCaseSensitive(out, "generator")->valuestring;
    size_t n;
    const fe_curve_gen_param *ps = fe_curve_generator_params(gen, &n), *pd = NULL;
    for (size_t i = 0; i < n; i++)
        if (param && strcmp(ps[i].name, param) == 0) pd = &ps[i];
    if (!pd) {
        say(why, why_size, "generator %s has no param \"%s\"", gen, param ? param : "");
        cJSON_Delete(out);
        return NULL;
    }
    if (!isfinite(value)) value = pd->def;
    value = clampd(value, pd->min, pd->max);
    if (strcmp(param, "seed") == 0) value = floor(value);
    set_num(out, param, value);
    if (strcmp(gen, "random_walk") == 0) {
        /* Keep min <= mean <= max by moving the others, never the one set. */
        double lo = cJSON_IsNumber(cJSON_GetObjectItem(out, "min")) ? cJSON_GetObjectItem(out, "min")->valuedouble : 0;
        double hi = cJSON_IsNumber(cJSON_GetObjectItem(out, "max")) ? cJSON_GetObjectItem(out, "max")->valuedouble : 1;
        double mean =
            cJSON_IsNumber(cJSON_GetObjectItem(out, "mean")) ? cJSON_GetObjectItem(out, "mean")->valuedouble : 0.6;
        if (strcmp(param, "min") == 0 && hi < lo) hi = lo;
        if (strcmp(param, "max") == 0 && lo > hi) lo = hi;
        if (strcmp(param, "mean") == 0) {
            if (mean < lo) lo = mean;
            if (mean > hi) hi = mean;
        } else {
            mean = clampd(mean, lo, hi);
        }
        const char *names[3] = {"min", "max", "mean"};
        double vals[3] = {lo, hi, mean};
        for (int i = 0; i < 3; i++) { set_num(out, names[i], vals[i]); }
    }
    return checked(out, why, why_size);
}

int fe_curve_sample(const cJSON *curve, double duration, size_t n, float *out, char *why, size_t why_size) {
    if (n < 2 || !out || !(duration > 0) || !isfinite(duration)) {
        say(why, why_size, "sampling needs n >= 2 and a duration > 0");
        return -1;
    }
    fg_curve c;
    if (parse_curve(curve, &c, why, why_size)) return -1;
    if (fg_curve_prepare(&c, duration)) {
        say(why, why_size, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < n; i++) out[i] = (float)fg_curve_eval(&c, duration * (double)i / (double)(n - 1));
    fg_curve_free(&c);
    return 0;
}

/* ---- on the document ------------------------------------------------ */

/* The node's curve param descriptor, or NULL with the reason. */
static const fg_param_desc *curve_desc(const fe_doc *doc, const char *node, char *why, size_t why_size) {
    if (!fe_doc_has_node(doc, node)) {
        say(why, why_size, "no node \"%s\"", node ? node : "");
        return NULL;
    }
    const fg_node_type *type = fe_doc_node_type(doc, node);
    if (!type) {
        say(why, why_size, "node \"%s\": %s", node, fe_doc_node_missing(doc, node));
        return NULL;
    }
    for (size_t i = 0; i < type->desc->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(type->desc, i);
        if (p->type == FG_PARAM_CURVE) return p;
    }
    say(why, why_size, "node \"%s\" (%s) has no curve param", node, type->full_id);
    return NULL;
}

cJSON *fe_curve_doc_get(const fe_doc *doc, const char *node, char *why, size_t why_size) {
    const fg_param_desc *p = curve_desc(doc, node, why, why_size);
    if (!p) return NULL;
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, node), p->id);
    cJSON *out = v ? cJSON_Duplicate(v, 1) : cJSON_Parse(p->default_json ? p->default_json : "1");
    if (!out) say(why, why_size, "out of memory");
    return out;
}

int fe_curve_doc_set(fe_doc *doc, const char *node, cJSON *new_value, char *why, size_t why_size) {
    if (!new_value) return -1;
    const fg_param_desc *p = curve_desc(doc, node, why, why_size);
    if (!p) {
        cJSON_Delete(new_value);
        return -1;
    }
    if (fe_doc_set_param(doc, node, p->id, new_value)) {
        say(why, why_size, "node \"%s\": could not set %s", node, p->id);
        return -1;
    }
    return 0;
}

/* Read the node's curve, apply an edit, write it back. */
#define DOC_EDIT(call)                                           \
    do {                                                         \
        cJSON *cur = fe_curve_doc_get(doc, node, why, why_size); \
        if (!cur) return -1;                                     \
        const cJSON *curve = cur;                                \
        cJSON *next = (call);                                    \
        cJSON_Delete(cur);                                       \
        return fe_curve_doc_set(doc, node, next, why, why_size); \
    } while (0)

int fe_curve_doc_add_key(fe_doc *doc, const char *node, double t, double v, size_t *index_out, char *why,
                         size_t why_size) {
    DOC_EDIT(fe_curve_add_key(curve, t, v, index_out, why, why_size));
}
int fe_curve_doc_move_key(fe_doc *doc, const char *node, size_t i, double t, double v, char *why, size_t why_size) {
    DOC_EDIT(fe_curve_move_key(curve, i, t, v, why, why_size));
}
int fe_curve_doc_remove_key(fe_doc *doc, const char *node, size_t i, char *why, size_t why_size) {
    DOC_EDIT(fe_curve_remove_key(curve, i, why, why_size));
}
int fe_curve_doc_set_interp(fe_doc *doc, const char *node, const char *interp, char *why, size_t why_size) {
    DOC_EDIT(fe_curve_set_interp(curve, interp, why, why_size));
}
int fe_curve_doc_to_generator(fe_doc *doc, const char *node, const char *gen, char *why, size_t why_size) {
    DOC_EDIT(fe_curve_to_generator(curve, gen, why, why_size));
}
int fe_curve_doc_to_keys(fe_doc *doc, const char *node, double duration, char *why, size_t why_size) {
    DOC_EDIT(fe_curve_to_keys(curve, duration, why, why_size));
}
int fe_curve_doc_set_generator_param(fe_doc *doc, const char *node, const char *param, double value, char *why,
                                     size_t why_size) {
    DOC_EDIT(fe_curve_set_generator_param(curve, param, value, why, why_size));
}
