/*
 * fg_batch_manifest.h — the rows of a `facegraph batch` manifest.
 *
 * A manifest is CSV with a header row, JSON Lines (one object a line; the
 * file name ends in .jsonl or .ndjson, or its first character is '{'), or
 * a folder of recorded lines: each NAME.wav with NAME.TextGrid (or .json,
 * .tsv) beside it.  Every row has an `id` and cells: `text`, `audio`,
 * `alignment`, `seed` or `node.param` overrides.  Values are kept as text
 * (JSON values other than strings as compact JSON), with where they were.
 *
 * Problems of the whole manifest (unreadable, no id column, a CSV header
 * that names no known column) fail the load; problems of one row are kept
 * on the row (fg_batch_row.error) so that the row fails alone.
 */
#ifndef FG_BATCH_MANIFEST_H
#define FG_BATCH_MANIFEST_H

#include <stddef.h>

#include "fg_error.h"

/* Longest row id: it names a folder and a file. */
#define FG_BATCH_ID_MAX 128
/* OUT/shared: the files rows share (a rig every row's glTF reads); no
 * row may have it as its id. */
#define FG_BATCH_SHARED_DIR "shared"

typedef struct fg_batch_cell {
    char *key;   /* column name or JSON key                          */
    char *value; /* text; never NULL                                 */
    int line;    /* where the value starts (1-based; 0: unknown)     */
    int col;
} fg_batch_cell;

typedef struct fg_batch_row {
    size_t index;         /* 0-based among the rows, in manifest order */
    int line;             /* line it starts on (0 for a folder)        */
    char *id;             /* NULL when the row has none                */
    fg_batch_cell *cells; /* every cell but the id, in column order    */
    size_t cell_count;
    char *error;  /* the row's first problem, or NULL          */
    int id_taken; /* the id is safe and this is its first row:
                             the row may leave a record under it        */
} fg_batch_row;

typedef struct fg_batch_manifest {
    char *path; /* as the user named it                      */
    char *dir;  /* absolute: relative paths are from here    */
    int is_folder;
    char **columns; /* CSV: the header's names, but "id"         */
    size_t column_count;
    fg_batch_row *rows;
    size_t count;
} fg_batch_manifest;

/* Read `path` (file or folder).  0, or -1 with diagnostics in d. */
int fg_batch_manifest_load(const char *path, fg_batch_manifest *m, fg_diags *d);
void fg_batch_manifest_free(fg_batch_manifest *m);

/* The cell `key` of a row, or NULL. */
const fg_batch_cell *fg_batch_row_cell(const fg_batch_row *row, const char *key);

/* Give the row its first error (later ones are dropped): printf-style,
 * prefixed "PATH:LINE:COL: row N (id ID)" and ", column KEY" when cell is
 * given. */
void fg_batch_row_fail(const fg_batch_manifest *m, fg_batch_row *row, const fg_batch_cell *cell, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* NULL when `id` is a safe file name (1..FG_BATCH_ID_MAX of [A-Za-z0-9._-],
 * not starting with '.' or '-'); else why not (static text). */
const char *fg_batch_id_problem(const char *id);

#endif
