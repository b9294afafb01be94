#define _POSIX_C_SOURCE 200809L
#include "fg_graph.h"
#include "fg_host.h"
#include "fg_suggest.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

/* Integers beyond 2^53 do not survive a trip through JSON doubles. */
#define FG_MAX_EXACT_INT 9007199254740992.0

static int has_range(const fg_param_desc *d) { return d->min <= d->max; }

static char *range_text(const fg_param_desc *d, int integer) {
    if (!has_range(d)) return fg_strdup("");
    if (integer) return fg_strfmt(" in [%lld, %lld]", (long long)d->min, (long long)d->max);
    return fg_strfmt(" in [%g, %g]", d->min, d->max);
}

static int number_value(const fg_param_desc *d, const cJSON *item, const char *got, int integer, double *out,
                        char **why) {
    const char *kind = integer ? "integer" : "number";
    char *range = range_text(d, integer);
    int ok = 0;
    if (!cJSON_IsNumber(item)) {
        *why = fg_strfmt("expected %s%s, got %s", kind, range ? range : "", got);
    } else if (!isfinite(item->valuedouble)) {
        *why = fg_strfmt("expected a finite %s%s, got %s", kind, range ? range : "", got);
    } else if (integer &&
               (item->valuedouble != floor(item->valuedouble) || fabs(item->valuedouble) > FG_MAX_EXACT_INT)) {
        *why = fg_strfmt("expected %s%s, got %s", kind, range ? range : "", got);
    } else if (has_range(d) && (item->valuedouble < d->min || item->valuedouble > d->max)) {
        *why = fg_strfmt("expected %s%s, got %s", kind, range ? range : "", got);
    } else {
        *out = item->valuedouble;
        ok = 1;
    }
    free(range);
    return ok ? 0 : -1;
}

/* The label a value names: itself, else the one label equal to it case
 * ignored, else the one label it is a prefix of (case ignored).  -1 when
 * none or more than one fit. */
static int64_t enum_match(const fg_param_desc *d, const char *s) {
    int64_t folded = -1, prefixed = -1;
    int folded_n = 0, prefixed_n = 0;
    size_t n = strlen(s);
    for (int64_t k = 0; d->enum_labels[k]; k++) {
        const char *l = d->enum_labels[k];
        if (strcmp(l, s) == 0) return k;
        if (strcasecmp(l, s) == 0) {
            folded = k;
            folded_n++;
        } else if (n && strncasecmp(l, s, n) == 0) {
            prefixed = k;
            prefixed_n++;
        }
    }
    if (folded_n) return folded_n == 1 ? folded : -1;
    return prefixed_n == 1 ? prefixed : -1;
}

/* LIST: every element a number in range.  The index of the first one that
 * is not, with why set; -1 when all are. */
static long list_bad_element(const fg_param_desc *d, const cJSON *item, char **why) {
    long k = 0;
    for (const cJSON *e = item->child; e; e = e->next, k++) {
        char *got = cJSON_PrintUnformatted(e);
        double x;
        int bad = number_value(d, e, got ? got : "?", 0, &x, why);
        cJSON_free(got);
        if (bad) return k;
    }
    return -1;
}

long fg_param_list_bad_element(const fg_param_desc *d, const cJSON *item) {
    char *why = NULL;
    long k = d->type == FG_PARAM_LIST && cJSON_IsArray(item) ? list_bad_element(d, item, &why) : -1;
    free(why);
    return k;
}

static int list_value(const fg_param_desc *d, const cJSON *item, const char *got, fg_param_value *v, char **owned,
                      char **why) {
    if (!cJSON_IsArray(item)) {
        char *range = range_text(d, 0);
        *why = fg_strfmt("expected a list of numbers%s, got %s", range ? range : "", got);
        free(range);
        return -1;
    }
    int n = cJSON_GetArraySize(item);
    if (n > FG_PARAM_LIST_MAX) {
        *why = fg_strfmt("expected at most %d numbers, got a list of %d", FG_PARAM_LIST_MAX, n);
        return -1;
    }
    if (list_bad_element(d, item, why) >= 0) return -1;
    char *p = cJSON_PrintUnformatted(item);
    *owned = p ? fg_strdup(p) : NULL;
    cJSON_free(p);
    v->s = *owned;
    v->i = n;
    return *owned ? 0 : -1;
}

static char *enum_list(const fg_param_desc *d) {
    size_t n = 1;
    for (const char *const *l = d->enum_labels; *l; l++) n += strlen(*l) + 4;
    char *s = malloc(n);
    if (!s) return NULL;
    s[0] = 0;
    for (const char *const *l = d->enum_labels; *l; l++) {
        if (l != d->enum_labels) strcat(s, ", ");
        strcat(s, "\"");
        strcat(s, *l);
        strcat(s, "\"");
    }
    return s;
}

int fg_param_parse(const fg_param_desc *d, const cJSON *item, const char *got, const char *base_dir,
                   const char *out_dir, int allow_outside, fg_param_value *v, char **owned, char **why) {
    memset(v, 0, sizeof *v);
    v->type = d->type;
    *owned = NULL;
    *why = NULL;
    double x;
    switch (d->type) {
    case FG_PARAM_BOOL:
        if (!cJSON_IsBool(item)) {
            *why = fg_strfmt("expected true or false, got %s", got);
            return -1;
        }
        v->b = cJSON_IsTrue(item);
        return 0;
    case FG_PARAM_INT:
        if (number_value(d, item, got, 1, &x, why)) return -1;
        v->i = (int64_t)x;
        return 0;
    case FG_PARAM_FLOAT:
        if (number_value(d, item, got, 0, &x, why)) return -1;
        v->f = x;
        return 0;
    case FG_PARAM_ENUM: {
        int64_t k = cJSON_IsString(item) ? enum_match(d, item->valuestring) : -1;
        if (k >= 0) {
            v->i = k;
            v->s = d->enum_labels[k];
            return 0;
        }
        fg_nearest near;
        fg_nearest_init(&near, cJSON_IsString(item) ? item->valuestring : "");
        for (const char *const *l = d->enum_labels; *l; l++) fg_nearest_offer(&near, *l);
        char *list = enum_list(d);
        if (fg_nearest_get(&near))
            *why = fg_strfmt("expected one of %s, got %s (did you mean \"%s\"?)", list ? list : "?", got,
                             fg_nearest_get(&near));
        else *why = fg_strfmt("expected one of %s, got %s", list ? list : "?", got);
        free(list);
        return -1;
    }
    case FG_PARAM_STRING:
        if (!cJSON_IsString(item)) {
            *why = fg_strfmt("expected string, got %s", got);
            return -1;
        }
        *owned = fg_strdup(item->valuestring);
        v->s = *owned;
        return *owned ? 0 : -1;
    case FG_PARAM_PATH:
        if (!cJSON_IsString(item)) {
            *why = fg_strfmt("expected a file path (string), got %s", got);
            return -1;
        }
        if (!*item->valuestring) {
            *owned = fg_strdup(""); /* empty: the node's own default, e.g. a built-in database */
        } else {
            *owned = fg_path_join_normalize(base_dir, item->valuestring);
            if (*owned && access(*owned, R_OK) != 0) {
                *why = fg_strfmt("cannot read %s (from %s)", *owned, got);
                free(*owned);
                *owned = NULL;
                return -1;
            }
        }
        v->s = *owned;
        return *owned ? 0 : -1;
    case FG_PARAM_OUTPUT: {
        if (!cJSON_IsString(item)) {
            *why = fg_strfmt("expected an output path (string), got %s", got);
            return -1;
        }
        const char *s = item->valuestring;
        if (!*s) {
            *owned = fg_strdup("");
            v->s = *owned;
            return *owned ? 0 : -1;
        }
        char *res = fg_path_join_normalize(out_dir, s);
        if (!res) return -1;
        if (!allow_outside && (s[0] == '/' || !fg_path_is_under(res, out_dir))) {
            *why = s[0] == '/'
                       ? fg_strfmt("output path %s is absolute; outputs go under the output folder %s (use "
                                   "--allow-outside-out to permit)",
                                   got, out_dir)
                       : fg_strfmt("output path %s leaves the output folder %s (use --allow-outside-out to permit)",
                                   got, out_dir);
            free(res);
            return -1;
        }
        if (strcmp(res, out_dir) == 0) {
            *why = fg_strfmt("output path %s names the output folder itself, not a file in it", got);
            free(res);
            return -1;
        }
        *owned = res;
        v->s = res;
        return 0;
    }
    case FG_PARAM_LIST: return list_value(d, item, got, v, owned, why);
    case FG_PARAM_CURVE:
    case FG_PARAM_LAYOUT: {
        char *p = cJSON_PrintUnformatted(item);
        *owned = fg_strdup(p);
        cJSON_free(p);
        v->s = *owned;
        return *owned ? 0 : -1;
    }
    default: *why = fg_strfmt("unknown param type %d", d->type); return -1;
    }
}
