#include "fg_error.h"

#include <stdlib.h>
#include <string.h>

#define FG_DIAG_MAX_PATH 200
#define FG_DIAG_MAX_MSG 600

char *fg_vstrfmt(const char *fmt, va_list ap) {
    va_list cp;
    va_copy(cp, ap);
    int n = vsnprintf(NULL, 0, fmt, cp);
    va_end(cp);
    if (n < 0) return NULL;
    char *s = malloc((size_t)n + 1);
    if (s) vsnprintf(s, (size_t)n + 1, fmt, ap);
    return s;
}

char *fg_strfmt(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    char *s = fg_vstrfmt(fmt, ap);
    va_end(ap);
    return s;
}

char *fg_strdup(const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *r = malloc(n);
    if (r) memcpy(r, s, n);
    return r;
}

/* One line of bounded length: a message quoting a huge value (a plugin's
 * "unknown voice <1 MB>") or a long JSON path must not flood the terminal.
 * Cuts at a character boundary; newlines become spaces. */
static char *one_line(char *s, size_t max) {
    if (!s) return NULL;
    for (char *c = s; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    size_t n = strlen(s);
    if (n <= max) return s;
    /* Room for "..." and the NUL inside the n + 1 bytes we have. */
    size_t cut = max > 3 ? max - 3 : 0;
    while (cut > 0 && ((unsigned char)s[cut] & 0xC0) == 0x80) cut--;
    memcpy(s + cut, "...", 4);
    return s;
}

void fg_diags_vadd(fg_diags *d, const char *file, int line, int col, const char *path, const char *fmt, va_list ap) {
    if (d->count == d->cap) {
        size_t cap = d->cap ? d->cap * 2 : 8;
        fg_diag *items = realloc(d->items, cap * sizeof *items);
        if (!items) return;
        d->items = items;
        d->cap = cap;
    }
    fg_diag *e = &d->items[d->count];
    e->file = fg_strdup(file);
    e->line = line;
    e->col = col;
    e->path = (path && *path) ? one_line(fg_strdup(path), FG_DIAG_MAX_PATH) : NULL;
    e->msg = one_line(fg_vstrfmt(fmt, ap), FG_DIAG_MAX_MSG);
    if (!e->msg) e->msg = fg_strdup("(out of memory)");
    d->count++;
}

void fg_diags_add(fg_diags *d, const char *file, int line, int col, const char *path, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fg_diags_vadd(d, file, line, col, path, fmt, ap);
    va_end(ap);
}

char *fg_diag_format(const fg_diag *e) {
    char loc[64] = "";
    if (e->line > 0) snprintf(loc, sizeof loc, ":%d:%d", e->line, e->col);
    return fg_strfmt("%s%s%s%s%s%s", e->file ? e->file : "", loc, e->file ? ": " : "", e->path ? e->path : "",
                     e->path ? ": " : "", e->msg ? e->msg : "");
}

void fg_diags_print(const fg_diags *d, FILE *f) {
    for (size_t i = 0; i < d->count; i++) {
        char *s = fg_diag_format(&d->items[i]);
        if (s) fprintf(f, "%s\n", s);
        free(s);
    }
}

void fg_diags_clear(fg_diags *d) {
    for (size_t i = 0; i < d->count; i++) {
        free(d->items[i].file);
        free(d->items[i].path);
        free(d->items[i].msg);
    }
    d->count = 0;
}

void fg_diags_free(fg_diags *d) {
    fg_diags_clear(d);
    free(d->items);
    d->items = NULL;
    d->cap = 0;
}
