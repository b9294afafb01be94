#define _POSIX_C_SOURCE 200809L
#include "fe_history.h"

#include <stdlib.h>
#include <string.h>

#define FE_HISTORY_DEFAULT_STEPS 200
#define FE_HISTORY_MAX_BYTES ((size_t)64 << 20)

/* One gesture: the document text before and after it. */
typedef struct step {
    char *label;
    char *before, *after;
} step;

typedef struct stack {
    step *v;
    size_t n, cap;
} stack;

struct fe_history {
    size_t max_steps;
    stack undo, redo; /* the top is the end of each array */
    size_t bytes;
    int depth;        /* nesting of begin/end                       */
    char *begin_text; /* the document at the outermost begin        */
    char *begin_label;
};

static size_t step_bytes(const step *s) {
    return strlen(s->before) + strlen(s->after) + (s->label ? strlen(s->label) : 0) + 3;
}

static void step_free(step *s) {
    free(s->label);
    free(s->before);
    free(s->after);
}

static void stack_clear(fe_history *h, stack *s) {
    for (size_t i = 0; i < s->n; i++) {
        h->bytes -= step_bytes(&s->v[i]);
        step_free(&s->v[i]);
    }
    s->n = 0;
}

static int stack_push(fe_history *h, stack *s, step st) {
    if (s->n == s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 16;
        step *v = realloc(s->v, cap * sizeof *v);
        if (!v) return -1;
        s->v = v;
        s->cap = cap;
    }
    s->v[s->n++] = st;
    h->bytes += step_bytes(&st);
    return 0;
}

static step stack_pop(fe_history *h, stack *s) {
    step st = s->v[--s->n];
    h->bytes -= step_bytes(&st);
    return st;
}

/* Drop the oldest undo steps beyond the caps (the newest always stays). */
static void trim(fe_history *h) {
    size_t drop = 0;
    size_t bytes = h->bytes;
    while (h->undo.n - drop > 1 && (h->undo.n - drop > h->max_steps || bytes > FE_HISTORY_MAX_BYTES)) {
        bytes -= step_bytes(&h->undo.v[drop]);
        drop++;
    }
    if (!drop) return;
    for (size_t i = 0; i < drop; i++) step_free(&h->undo.v[i]);
    memmove(h->undo.v, h->undo.v + drop, (h->undo.n - drop) * sizeof *h->undo.v);
    h->undo.n -= drop;
    h->bytes = bytes;
}

fe_history *fe_history_new(size_t max_steps) {
    fe_history *h = calloc(1, sizeof *h);
    if (h) h->max_steps = max_steps ? max_steps : FE_HISTORY_DEFAULT_STEPS;
    return h;
}

void fe_history_clear(fe_history *h) {
    stack_clear(h, &h->undo);
    stack_clear(h, &h->redo);
    free(h->begin_text);
    free(h->begin_label);
    h->begin_text = h->begin_label = NULL;
    h->depth = 0;
}

void fe_history_free(fe_history *h) {
    if (!h) return;
    fe_history_clear(h);
    free(h->undo.v);
    free(h->redo.v);
    free(h);
}

void fe_history_begin(fe_history *h, const fe_doc *doc, const char *label) {
    if (h->depth++ > 0) return;
    h->begin_text = fe_doc_text(doc);
    h->begin_label = strdup(label ? label : "edit");
}

static void end_gesture(fe_history *h) {
    free(h->begin_text);
    free(h->begin_label);
    h->begin_text = h->begin_label = NULL;
    h->depth = 0;
}

int fe_history_end(fe_history *h, const fe_doc *doc) {
    if (h->depth == 0) return 0;
    if (--h->depth > 0) return 0;
    char *now = fe_doc_text(doc);
    int recorded = 0;
    if (h->begin_text && now && strcmp(now, h->begin_text) != 0) {
        step st = {h->begin_label, h->begin_text, now};
        if (stack_push(h, &h->undo, st) == 0) {
            h->begin_label = h->begin_text = now = NULL;
            stack_clear(h, &h->redo);
            trim(h);
            recorded = 1;
        }
    }
    free(now);
    end_gesture(h);
    return recorded;
}

void fe_history_cancel(fe_history *h, fe_doc *doc) {
    if (h->depth == 0) return;
    if (h->begin_text) {
        char *now = fe_doc_text(doc);
        if (!now || strcmp(now, h->begin_text) != 0) fe_doc_set_text(doc, h->begin_text, NULL);
        free(now);
    }
    end_gesture(h);
}

int fe_history_in_gesture(const fe_history *h) { return h->depth > 0; }

/* Move the top step of from onto to, setting the doc to its before or
 * after text. */
static int apply(fe_history *h, fe_doc *doc, stack *from, stack *to, int use_after) {
    if (h->depth > 0 || from->n == 0) return -1;
    step *top = &from->v[from->n - 1];
    fg_diags d = {0};
    int rc = fe_doc_set_text(doc, use_after ? top->after : top->before, &d);
    fg_diags_free(&d);
    if (rc) return -1;
    step st = stack_pop(h, from);
    if (stack_push(h, to, st)) {
        step_free(&st);
        return -1;
    }
    return 0;
}

int fe_history_undo(fe_history *h, fe_doc *doc) { return apply(h, doc, &h->undo, &h->redo, 0); }
int fe_history_redo(fe_history *h, fe_doc *doc) { return apply(h, doc, &h->redo, &h->undo, 1); }
int fe_history_can_undo(const fe_history *h) { return h->depth == 0 && h->undo.n > 0; }
int fe_history_can_redo(const fe_history *h) { return h->depth == 0 && h->redo.n > 0; }
const char *fe_history_undo_label(const fe_history *h) { return h->undo.n ? h->undo.v[h->undo.n - 1].label : NULL; }
const char *fe_history_redo_label(const fe_history *h) { return h->redo.n ? h->redo.v[h->redo.n - 1].label : NULL; }
size_t fe_history_undo_count(const fe_history *h) { return h->undo.n; }
size_t fe_history_bytes(const fe_history *h) { return h->bytes; }
