/*
 * fg_graph.h — a graph document (the JSON file) and its validation into an
 * executable plan.
 *
 * The document is the source of truth: the runner loads it, applies --set,
 * and builds a plan; the editor edits the document through the functions
 * below and rebuilds the plan after each edit.  Building a plan validates
 * the WHOLE graph and reports every problem, one diagnostic each, with the
 * file:line:col of the value at fault (or the --set that changed it).
 *
 * Graph format 1 (top level): "facegraph": 1 (required), "name",
 * "description", "seed" (integer >= 0, default 0; feeds host->random),
 * "nodes" (required: {id: {"type", "params", "inputs"}}), "ui" (ignored).
 * Node ids match [A-Za-z_][A-Za-z0-9_-]*; an input names its source as
 * "node.port".
 */
#ifndef FG_GRAPH_H
#define FG_GRAPH_H

#include <cjson/cJSON.h>
#include <facegraph/plugin.h>
#include <stdint.h>

#include "fg_error.h"
#include "fg_registry.h"

#define FG_GRAPH_FORMAT 1

typedef struct fg_graph fg_graph;

/* Read and syntax-check a graph file.  NULL on failure (read error or
 * malformed JSON: diagnostics added, located).  Semantic checks happen in
 * fg_plan_build.  `path` is used as given in messages. */
fg_graph *fg_graph_load_file(const char *path, fg_diags *d);
/* Same from text; `name` is used in messages, `dir` is the folder PATH
 * params are relative to (NULL: the current directory). */
fg_graph *fg_graph_load_text(const char *name, const char *dir, const char *text, size_t len, fg_diags *d);
/* An empty graph {"facegraph": 1, "nodes": {}} (for the editor). */
fg_graph *fg_graph_new(void);
void fg_graph_free(fg_graph *g);

const char *fg_graph_name(const fg_graph *g); /* file name as given, or NULL */
const char *fg_graph_dir(const fg_graph *g);  /* absolute */
/* The document.  Reading it is fine; change it through the functions
 * below so locations of edited values are not misreported. */
const cJSON *fg_graph_json(const fg_graph *g);

/* Edits.  Each returns 0, or -1 with a diagnostic.  A value set here is
 * reported in errors with `origin` (e.g. "--set lips.fps=abc") instead of
 * a file position; origin may be NULL. */
int fg_graph_set_param(fg_graph *g, const char *node, const char *param, cJSON *value /* taken */, const char *origin,
                       fg_diags *d);
/* `facegraph run --set node.param=value`: the value is read according to
 * the param's type (text for strings/paths/enums, JSON otherwise), and a
 * relative PATH value is relative to the current directory. */
int fg_graph_apply_set(fg_graph *g, const fg_registry *r, const char *assignment, fg_diags *d);
/* Remove a param so its default applies; -1 when it was not set. */
int fg_graph_unset_param(fg_graph *g, const char *node, const char *param);
int fg_graph_add_node(fg_graph *g, const char *id, const char *type, fg_diags *d);
int fg_graph_remove_node(fg_graph *g, const char *id); /* and links to it */
/* Connect node.port to "src.port"; src NULL disconnects. */
int fg_graph_connect(fg_graph *g, const char *node, const char *port, const char *src, fg_diags *d);
/* The "ui" object, mutable: the editor's state, which the runner ignores
 * (made, empty, when the document has none; NULL when "ui" is not an
 * object or memory ran out). */
cJSON *fg_graph_ui(fg_graph *g);
/* The document as formatted JSON text (malloc'ed). */
char *fg_graph_to_text(const fg_graph *g);
/* Write the document atomically (temp file + rename). */
int fg_graph_save(const fg_graph *g, const char *path, fg_diags *d);

/* Where a JSON path is: file position, or the origin of an edit.  Adds
 * one diagnostic at that place. */
void fg_graph_diag(const fg_graph *g, fg_diags *d, const char *path, int at_key, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* Raw source text of the value at path for "got ..." (truncated), or the
 * printed JSON of item; malloc'ed. */
char *fg_graph_got(const fg_graph *g, const char *path, const cJSON *item);
/* The directory a PATH value at `path` is relative to (graph dir, or the
 * current directory for a value set by --set). */
const char *fg_graph_base_dir(const fg_graph *g, const char *path);
/* Duplicate keys found in the text (they make the graph invalid). */
size_t fg_graph_dup_count(const fg_graph *g);
void fg_graph_dup(const fg_graph *g, size_t i, const char **path, int *line, int *col, int *first_line, int *first_col);

/* ---- plans -------------------------------------------------------- */

typedef struct fg_plan_port {
    const char *id;
    int type;
    int optional;
} fg_plan_port;

typedef struct fg_plan_node {
    char *id;
    const fg_node_type *type;
    fg_params params; /* values in descriptor order            */
    fg_param_value *values;
    char **strings; /* owned string of each value (or NULL)  */
    size_t input_count;
    fg_plan_port *inputs;
    int *src_node; /* per input: index of the source or -1  */
    int *src_port; /* per input: output index in the source */
    size_t output_count;
    fg_plan_port *outputs;
    void **port_mem; /* memory of a ports() result            */
    size_t port_mem_count;
    uint64_t param_hash; /* canonical params + type + id + seed   */
} fg_plan_node;

typedef struct fg_plan {
    fg_plan_node *nodes; /* in document order                     */
    size_t node_count;
    size_t *order; /* topological order (indices)           */
    uint64_t seed;
    char *out_dir;    /* absolute, normalised                  */
    char *shared_dir; /* absolute, normalised: the host's shared_file's */
    int allow_outside_out;
} fg_plan;

/* Refuse outputs that would overwrite the graph file, a file a PATH param
 * reads, or another node's output: one diagnostic per clash, naming both
 * nodes and params and the path. */
void fg_plan_check_output_clashes(const fg_graph *g, const fg_plan *p, fg_diags *d);

typedef struct fg_plan_opts {
    const char *out_dir; /* default "out", relative to the cwd    */
    /* Where files many runs share go (a batch's OUT/shared): default the
     * output folder. */
    const char *shared_dir;
    int allow_outside_out;
    double fps; /* --fps: the graph's rate (overrides its
                                    "fps"); 0: as the graph says          */
    /* Called for each node without inputs as soon as it is checked (its
     * params final and valid) and nothing before it was wrong, while the
     * rest of the graph is still being checked: the runner starts such a
     * node's work there (fg_runtime_start).  NULL: none. */
    void (*source_ready)(void *user, const fg_plan *plan, const fg_plan_node *node);
    void *source_user;
} fg_plan_opts;

/* Validate g against the loaded types and build a plan.  NULL if anything
 * is wrong; every problem is added to d (sorted by position). */
fg_plan *fg_plan_build(const fg_graph *g, const fg_registry *r, const fg_plan_opts *o, fg_diags *d);
void fg_plan_free(fg_plan *p);
/* Index of a node by id, or -1. */
int fg_plan_find(const fg_plan *p, const char *id);

/* Parse a param value from JSON against its descriptor.  On success fills
 * v (v->s points into *owned, malloc'ed, or is NULL) and returns 0; else
 * returns -1 with the reason in *why (malloc'ed), phrased
 * "expected ..., got <got>".  base_dir resolves PATH values; out_dir and
 * allow_outside check OUTPUT values. */
/* A LIST value's first element that fg_param_parse refuses (its index, for
 * the error's JSON path), or -1. */
long fg_param_list_bad_element(const fg_param_desc *desc, const cJSON *item);
int fg_param_parse(const fg_param_desc *desc, const cJSON *item, const char *got, const char *base_dir,
                   const char *out_dir, int allow_outside, fg_param_value *v, char **owned, char **why);

#endif
