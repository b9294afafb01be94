/*
 * fg_batch_row.h — one manifest row as a graph: the template with the
 * row's cells applied through the same rules as `run --set`, its seeds
 * derived from the row id, and its outputs under OUT/<id>/.
 *
 *   id          names the row's output folder
 *   text        the `text` param of the template's TTS node (the node
 *               whose type has `text` but no `audio`); with `audio`, the
 *               recorded node's transcript
 *   audio,      the `audio` and `alignment` params of the template's
 *   alignment   recorded node; relative to the manifest
 *   seed        the graph seed (default: the template's) and the seed the
 *               node seeds are derived from (default: the id's)
 *   NODE.PARAM  any param, as `--set NODE.PARAM=VALUE`; a relative PATH
 *               value is relative to the manifest
 *
 * Every integer `seed` param of the template's nodes is replaced by one
 * derived from the row's seed and the node id, unless the row sets it,
 * so a row's bytes depend only on the row.  The graph seed (what
 * host->random streams start from) stays the template's unless the row
 * has a `seed`: it is part of every node's cache key, and nodes that do
 * not depend on the row are then shared between rows.
 */
#ifndef FG_BATCH_ROW_H
#define FG_BATCH_ROW_H

#include <stddef.h>
#include <stdint.h>

#include "fg_batch_manifest.h"
#include "fg_graph.h"
#include "fg_registry.h"

typedef struct fg_batch_template {
    char *path; /* as the user named it                       */
    char *dir;  /* the folder its PATH params are relative to */
    char *text; /* the file's bytes                           */
    size_t len;
    fg_graph *graph; /* the template as loaded                     */
    char *tts_node;  /* node ids, or NULL                          */
    char *recorded_node;
    uint64_t hash; /* of the bytes                               */
} fg_batch_template;

/* Read and parse the template, find its speech nodes.  0, or -1 with
 * diagnostics (located in the template). */
int fg_batch_template_load(const char *path, const fg_registry *r, fg_batch_template *t, fg_diags *d);
void fg_batch_template_free(fg_batch_template *t);

/* NULL if `key` is a column a row may have, else why not (malloc'ed),
 * with the nearest node or param when it looks like a slip. */
char *fg_batch_column_problem(const fg_batch_template *t, const fg_registry *r, const char *key);

typedef struct fg_batch_row_plan {
    fg_graph *graph;
    fg_plan *plan;
    uint64_t seed;  /* what the node seeds are derived from       */
    uint64_t key;   /* what the row's result depends on           */
    char *out_dir;  /* OUT/<id>, absolute                         */
    char **origins; /* while building: each cell's --set, for messages */
} fg_batch_row_plan;

/* What can be checked without building the plan, cheaply, before any
 * row runs: the id, the columns, each override value against its param's
 * descriptor, the recording's file.  0, or -1 with row->error set. */
int fg_batch_row_check(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m, fg_batch_row *row,
                       const char *out_root);

/* Build and validate the row's plan, the plugins' own checks too.  0,
 * or -1 with row->error set (naming the row and the column at fault). */
int fg_batch_row_build(const fg_batch_template *t, const fg_registry *r, const fg_batch_manifest *m, fg_batch_row *row,
                       const char *out_root, fg_batch_row_plan *rp);
void fg_batch_row_plan_free(fg_batch_row_plan *rp);

/* The key alone (what a result record must match to be reused), without
 * building anything: the template's bytes, the row's cells and the size
 * and mtime of its audio and alignment files. */
uint64_t fg_batch_row_key(const fg_batch_template *t, const fg_batch_manifest *m, const fg_batch_row *row);

#endif
