#define _POSIX_C_SOURCE 200809L
#include "fe_selection.h"

#include <stdlib.h>
#include <string.h>

struct fe_selection {
    char **ids; /* in the order added; the last is the active one */
    size_t count, cap;
};

fe_selection *fe_selection_new(void) { return calloc(1, sizeof(fe_selection)); }

void fe_selection_clear(fe_selection *s) {
    for (size_t i = 0; i < s->count; i++) free(s->ids[i]);
    s->count = 0;
}

void fe_selection_free(fe_selection *s) {
    if (!s) return;
    fe_selection_clear(s);
    free(s->ids);
    free(s);
}

static long find(const fe_selection *s, const char *id) {
    for (size_t i = 0; id && i < s->count; i++)
        if (strcmp(s->ids[i], id) == 0) return (long)i;
    return -1;
}

static void remove_at(fe_selection *s, size_t i) {
    free(s->ids[i]);
    memmove(&s->ids[i], &s->ids[i + 1], (s->count - i - 1) * sizeof *s->ids);
    s->count--;
}

int fe_selection_add(fe_selection *s, const char *id) {
    if (!id) return -1;
    long at = find(s, id);
    char *copy = at >= 0 ? s->ids[at] : strdup(id);
    if (!copy) return -1;
    if (at >= 0) {
        /* Already there: move it to the end, making it active. */
        memmove(&s->ids[at], &s->ids[at + 1], (s->count - (size_t)at - 1) * sizeof *s->ids);
        s->ids[s->count - 1] = copy;
        return 0;
    }
    if (s->count == s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 8;
        char **n = realloc(s->ids, cap * sizeof *n);
        if (!n) {
            free(copy);
            return -1;
        }
        s->ids = n;
        s->cap = cap;
    }
    s->ids[s->count++] = copy;
    return 0;
}

void fe_selection_remove(fe_selection *s, const char *id) {
    long at = find(s, id);
    if (at >= 0) remove_at(s, (size_t)at);
}

void fe_selection_toggle(fe_selection *s, const char *id) {
    if (find(s, id) >= 0) fe_selection_remove(s, id);
    else fe_selection_add(s, id);
}

int fe_selection_has(const fe_selection *s, const char *id) { return find(s, id) >= 0; }
size_t fe_selection_count(const fe_selection *s) { return s->count; }
const char *fe_selection_at(const fe_selection *s, size_t i) { return i < s->count ? s->ids[i] : NULL; }
const char *const *fe_selection_ids(const fe_selection *s) { return (const char *const *)s->ids; }
const char *fe_selection_active(const fe_selection *s) { return s->count ? s->ids[s->count - 1] : NULL; }

void fe_selection_prune(fe_selection *s, const fe_doc *doc) {
    for (size_t i = s->count; i-- > 0;)
        if (!fe_doc_has_node(doc, s->ids[i])) remove_at(s, i);
}
