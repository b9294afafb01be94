/*
 * fg_error.h — diagnostics collected while loading, validating or running a
 * graph, printed like a compiler:  FILE:LINE:COL: PATH: MESSAGE
 *
 * A diagnostic list only grows; callers print it once at the end, so the
 * user sees every problem of a graph in one go rather than one per run.
 */
#ifndef FG_ERROR_H
#define FG_ERROR_H

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

typedef struct fg_diag {
    char *file; /* graph file as the user named it, or NULL              */
    int line;   /* 1-based; 0 when unknown                               */
    int col;    /* 1-based; 0 when unknown                               */
    char *path; /* JSON path ("nodes.mix.params.joint") or NULL          */
    char *msg;
} fg_diag;

typedef struct fg_diags {
    fg_diag *items;
    size_t count, cap;
} fg_diags;

/* Append one diagnostic (strings are copied).  Allocation failure drops it
 * silently: there is nothing better to do when out of memory. */
void fg_diags_add(fg_diags *d, const char *file, int line, int col, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
void fg_diags_vadd(fg_diags *d, const char *file, int line, int col, const char *path, const char *fmt, va_list ap);

/* One diagnostic formatted as a single line (no newline); caller frees. */
char *fg_diag_format(const fg_diag *d);
/* Print every diagnostic, one per line. */
void fg_diags_print(const fg_diags *d, FILE *f);
void fg_diags_clear(fg_diags *d);
void fg_diags_free(fg_diags *d);

/* printf into a fresh heap string (NULL on failure). */
char *fg_strfmt(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
char *fg_vstrfmt(const char *fmt, va_list ap);
char *fg_strdup(const char *s);

#endif
