/*
 * fe_doc_internal.h — what the fe_doc_*.c files share: the document
 * struct and its per-revision cache of nodes, ports and wires.  Not for
 * users of fe_doc.h.
 */
#ifndef FE_DOC_INTERNAL_H
#define FE_DOC_INTERNAL_H

#include "fe_doc.h"
#include "fg_default_ports.h"

typedef struct fe_node_cache {
    const char *id;           /* the key in "nodes" (owned by the JSON) */
    const fg_node_type *type; /* NULL: placeholder                      */
    char *missing;            /* why the type is not loaded, or NULL    */
    char *ports_error;        /* why ports() refused the params, or NULL */
    fg_default_ports dp;      /* ports() result (type with ports())     */
    int have_dp;
    fe_port *in, *out;
    size_t n_in, n_out, cap_in, cap_out;
} fe_node_cache;

typedef struct fe_doc_cache_t {
    fe_node_cache *nodes;
    size_t node_count;
    fe_wire *wires;
    size_t wire_count;
    char **strings; /* split "node.port" halves and the like  */
    size_t string_count, string_cap;
} fe_doc_cache_t;

struct fe_doc {
    const fg_registry *reg;
    fg_graph *g;
    char *path;       /* NULL: untitled                         */
    char *saved_text; /* text at the last open or save          */
    uint64_t revision, graph_revision;
    uint64_t mod_rev; /* revision `modified` was computed at    */
    int modified;
    char *mod_text;
    uint64_t cache_rev; /* graph revision `cache` was built at    */
    fe_doc_cache_t cache;
};

/* A change was made: bump the revision (and the graph revision when what
 * the runner reads changed). */
void fe_doc_touch(fe_doc *doc, int graph_changed);

/* The cache for the current revision (rebuilt when stale). */
const fe_doc_cache_t *fe_doc_cache(const fe_doc *doc);
const fe_node_cache *fe_doc_cached_node(const fe_doc *doc, const char *id);
void fe_doc_cache_clear(fe_doc *doc);

cJSON *fe_doc_nodes_json(const fe_doc *doc);
cJSON *fe_doc_node_json(const fe_doc *doc, const char *id);
const fe_port *fe_doc_find_port(const fe_port *ports, size_t n, const char *id);

/* Split "node.port" at its first dot into malloc'ed halves; -1 when the
 * text has no dot or an empty half. */
int fe_split_source(const char *src, char **node, char **port);

/* Positions for nodes that have none: the automatic layout when no node
 * has one, else a column right of the nodes that have. */
void fe_doc_place_unpositioned(fe_doc *doc);
/* What fe_doc needs of a loaded graph (object, format version, "nodes",
 * "ui"); -1 with located diagnostics. */
int fe_doc_check_graph(const fg_graph *g, fg_diags *d);
/* fe_doc_set_text with `name` in the messages (a recovery file). */
int fe_doc_set_text_named(fe_doc *doc, const char *name, const char *text, fg_diags *d);

#endif
