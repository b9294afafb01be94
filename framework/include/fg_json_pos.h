/*
 * fg_json_pos.h — a position index over JSON text.
 *
 * cJSON keeps neither source positions nor duplicate keys, yet every graph
 * error must say FILE:LINE:COL and duplicate node ids must be caught.  This
 * small strict parser walks the text once and records, for each value, its
 * JSON path ("nodes.lips.params.fps", array elements as "pos[1]"), the
 * line:col of the value and of its key, and its byte range.  It also acts as
 * the syntax checker: its messages are better than cJSON's bare offset.
 */
#ifndef FG_JSON_POS_H
#define FG_JSON_POS_H

#include <stddef.h>

typedef struct fg_jpos_entry {
    char *path;            /* "" for the root                                */
    int line, col;         /* start of the value, 1-based (col in characters) */
    int key_line, key_col; /* start of the member's key; 0 if not a member   */
    size_t start, end;     /* byte range [start, end) of the value text      */
} fg_jpos_entry;

typedef struct fg_jpos_dup {
    char *path;                /* path of the repeated member                    */
    int line, col;             /* the repeated key                               */
    int first_line, first_col; /* the first occurrence's key                */
} fg_jpos_dup;

typedef struct fg_jpos {
    fg_jpos_entry *entries;
    size_t count, cap;
    size_t *slots; /* open-addressing hash of paths: index + 1       */
    size_t slot_cap;
    fg_jpos_dup *dups; /* duplicate keys, in text order                  */
    size_t dup_count, dup_cap;
} fg_jpos;

/* Deepest nesting accepted (cJSON's own limit). */
#define FG_JPOS_MAX_DEPTH 1000

/* Index `text` (len bytes).  Returns 0, or -1 on a syntax error with its
 * 1-based position and a message in err (always NUL-terminated).  The index
 * is usable (possibly partial) in both cases; free it with fg_jpos_free. */
int fg_jpos_build(fg_jpos *jp, const char *text, size_t len, int *err_line, int *err_col, char *err, size_t err_size);
void fg_jpos_free(fg_jpos *jp);

/* Exact lookup; NULL if the path is not in the text.  A segment ".3" also
 * matches an array element "[3]" (plugins write json paths either way). */
const fg_jpos_entry *fg_jpos_find(const fg_jpos *jp, const char *path);
/* The entry of `path` or of its longest existing prefix (at least the
 * root, if the text had one); NULL only for an empty index. */
const fg_jpos_entry *fg_jpos_nearest(const fg_jpos *jp, const char *path);

#endif
