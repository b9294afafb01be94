#define _GNU_SOURCE
#include "ck_params.h"

#include "fg_error.h"
#include "fg_graph.h"
#include "fg_registry.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ck_params_free(ck_params *cp) {
    for (size_t i = 0; i < cp->string_count; i++) free(cp->strings[i]);
    free(cp->strings);
    free(cp->values);
    memset(cp, 0, sizeof *cp);
}

static const char *keep(ck_params *cp, char *s) {
    if (s) cp->strings[cp->string_count++] = s;
    return s;
}

/* Builds the values a graph that gives no params would get, with the
 * runner's own parser (fg_param_parse): PATH defaults resolve against the
 * plugin's dir, OUTPUT defaults under out_dir.  Returns 0, or -1 with a
 * message in why (e.g. a required param: there is nothing to run). */
int ck_params_with(const fg_node_desc *d, const char *plugin_dir, const char *out_dir, size_t ov_index,
                   const char *ov_text, ck_params *cp, char *why, size_t n) {
    memset(cp, 0, sizeof *cp);
    size_t count = d->param_count;
    cp->values = calloc(count ? count : 1, sizeof *cp->values);
    cp->strings = calloc(count + 1, sizeof *cp->strings);
    /* The host hands params in descriptor order; copy the descs to a plain
     * array in case the plugin's element size differs from ours. */
    fg_param_desc *descs = calloc(count ? count : 1, sizeof *descs);
    if (!cp->values || !cp->strings || !descs) {
        free(descs);
        snprintf(why, n, "out of memory");
        return -1;
    }
    keep(cp, (char *)descs);
    cp->p.count = count;
    cp->p.values = cp->values;
    cp->p.descs = descs;
    for (size_t i = 0; i < count; i++) {
        const fg_param_desc *p = fg_desc_param(d, i);
        descs[i] = *p;
        const char *text = i == ov_index ? ov_text : p->default_json;
        char made[128];
        if (!text) {
            /* A required param: make up a plausible value where one exists. */
            switch (p->type) {
            case FG_PARAM_BOOL: text = "false"; break;
            case FG_PARAM_INT:
            case FG_PARAM_FLOAT:
                snprintf(made, sizeof made, "%.17g", p->min <= p->max ? p->min : 1.0);
                text = made;
                break;
            case FG_PARAM_ENUM:
                snprintf(made, sizeof made, "\"%s\"", p->enum_labels && p->enum_labels[0] ? p->enum_labels[0] : "");
                text = made;
                break;
            case FG_PARAM_STRING: text = "\"Hello there.\""; break;
            case FG_PARAM_OUTPUT: text = "\"check-plugin-output\""; break;
            case FG_PARAM_LIST:
                snprintf(made, sizeof made, "[%.17g]", p->min <= p->max ? p->min : 1.0);
                text = made;
                break;
            default:
                snprintf(why, n, "param %s is required and of a type check-plugin cannot invent (%s): not run", p->id,
                         p->type == FG_PARAM_PATH ? "an input file" : "a JSON value");
                return -1;
            }
            size_t used = strlen(cp->generated);
            snprintf(cp->generated + used, sizeof cp->generated - used, "%s%s=%s", used ? ", " : " (required: ", p->id,
                     text);
        }
        cJSON *j = cJSON_Parse(text);
        char *owned = NULL, *msg = NULL;
        int rc = j ? fg_param_parse(p, j, text, plugin_dir, out_dir, 0, &cp->values[i], &owned, &msg) : -1;
        cJSON_Delete(j);
        keep(cp, owned);
        if (rc != 0) {
            snprintf(why, n, "param %s: the runner cannot use the %s %s: %s", p->id,
                     i == ov_index     ? "value"
                     : p->default_json ? "default"
                                       : "made-up value",
                     text, msg ? msg : "does not parse");
            free(msg);
            return -1;
        }
    }
    if (cp->generated[0]) {
        size_t used = strlen(cp->generated);
        snprintf(cp->generated + used, sizeof cp->generated - used, ")");
    }
    return 0;
}

/* The values a graph that gives no params would get. */
int ck_params_from_defaults(const fg_node_desc *d, const char *plugin_dir, const char *out_dir, ck_params *cp,
                            char *why, size_t n) {
    return ck_params_with(d, plugin_dir, out_dir, SIZE_MAX, NULL, cp, why, n);
}


/* Formats a number for param p (an INT rounded toward the range). */
static void number_text(const fg_param_desc *p, double v, char *out) {
    if (p->type == FG_PARAM_INT) snprintf(out, CK_PARAM_VALUE_MAX, "%.0f", v);
    else snprintf(out, CK_PARAM_VALUE_MAX, "%.17g", v);
}

/* Adds text unless it is the default or already listed. */
static size_t add_value(const fg_param_desc *p, char vals[][CK_PARAM_VALUE_MAX], size_t n, size_t max,
                        const char *text) {
    if (n >= max) return n;
    if (p->default_json) {
        cJSON *a = cJSON_Parse(p->default_json), *b = cJSON_Parse(text);
        int same = a && b && cJSON_Compare(a, b, 1);
        cJSON_Delete(a);
        cJSON_Delete(b);
        if (same) return n;
    }
    for (size_t i = 0; i < n; i++)
        if (strcmp(vals[i], text) == 0) return n;
    snprintf(vals[n], CK_PARAM_VALUE_MAX, "%s", text);
    return n + 1;
}

size_t ck_param_variations(const fg_param_desc *p, char vals[][CK_PARAM_VALUE_MAX], size_t max) {
    size_t n = 0;
    char t[CK_PARAM_VALUE_MAX];
    int ranged = p->min <= p->max && isfinite(p->min) && isfinite(p->max);
    switch (p->type) {
    case FG_PARAM_BOOL:
        n = add_value(p, vals, n, max, "true");
        n = add_value(p, vals, n, max, "false");
        break;
    case FG_PARAM_INT:
    case FG_PARAM_FLOAT: {
        if (!ranged) break;
        const int is_int = p->type == FG_PARAM_INT;
        const double lo = is_int ? ceil(p->min) : p->min, hi = is_int ? floor(p->max) : p->max;
        if (lo > hi) break;
        number_text(p, lo, t);
        n = add_value(p, vals, n, max, t);
        number_text(p, hi, t);
        n = add_value(p, vals, n, max, t);
        number_text(p, is_int ? floor(lo / 2 + hi / 2) : lo / 2 + hi / 2, t);
        n = add_value(p, vals, n, max, t);
        break;
    }
    case FG_PARAM_ENUM:
        for (const char *const *l = p->enum_labels; l && *l; l++) {
            snprintf(t, sizeof t, "\"%s\"", *l);
            n = add_value(p, vals, n, max, t);
        }
        break;
    case FG_PARAM_LIST: {
        /* Empty, one element at each end of the range, and several. */
        double lo = ranged ? p->min : -1, hi = ranged ? p->max : 1;
        n = add_value(p, vals, n, max, "[]");
        snprintf(t, sizeof t, "[%.17g]", lo);
        n = add_value(p, vals, n, max, t);
        snprintf(t, sizeof t, "[%.17g]", hi);
        n = add_value(p, vals, n, max, t);
        snprintf(t, sizeof t, "[%.17g, %.17g, %.17g, %.17g]", hi, lo, lo / 2 + hi / 2, hi);
        n = add_value(p, vals, n, max, t);
        break;
    }
    default: break; /* strings, paths, curves, layouts: no generic other value */
    }
    return n;
}
