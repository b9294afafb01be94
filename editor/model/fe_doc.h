/*
 * fe_doc.h — the editor's document: one graph (fg_graph, the file the
 * runner runs) plus its "ui" section (node positions, collapsed nodes, the
 * canvas view, comment frames).  Plain C, no SDL.
 *
 * Every graph edit goes through the framework (fg_graph_add_node,
 * fg_graph_remove_node, fg_graph_connect, fg_graph_set_param).  Keys of
 * "ui" the editor does not know are kept verbatim.  A node whose type is
 * not loaded is a placeholder: its params and links are kept as they are
 * and saved unchanged.
 *
 * Strings and arrays returned by the getters are owned by the document and
 * valid until its next change (any edit, fe_doc_set_text, undo, redo).
 * Every change bumps fe_doc_revision.
 */
#ifndef FE_DOC_H
#define FE_DOC_H

#include <cjson/cJSON.h>
#include <stddef.h>
#include <stdint.h>

#include "fg_error.h"
#include "fg_graph.h"
#include "fg_registry.h"

typedef struct fe_doc fe_doc;
struct fe_selection;

/* Longest node id the editor makes (ids in files may be longer). */
#define FE_ID_MAX 64

/* Node box metrics in canvas units, used by the auto layout and by
 * whoever draws the nodes so both agree on sizes. */
#define FE_NODE_WIDTH 200.0
#define FE_NODE_HEADER 28.0
#define FE_NODE_ROW 22.0
#define FE_NODE_GAP_X 80.0 /* between layers of the auto layout        */
#define FE_NODE_GAP_Y 30.0 /* between nodes of one layer               */

/* ---- life -------------------------------------------------------- */

/* An empty, untitled document.  reg is borrowed for the doc's life. */
fe_doc *fe_doc_new(const fg_registry *reg);
/* Open a graph file.  NULL with a located diagnostic (file:line:col and
 * JSON path) for a file that cannot be read, malformed JSON, a missing or
 * future "facegraph" version, or "nodes" that is not an object of nodes.
 * Unknown node types open as placeholders.  A file without positions gets
 * an automatic layout; in a file where only some nodes have one, the
 * others go in a column to the right (the doc is not marked modified). */
fe_doc *fe_doc_open(const fg_registry *reg, const char *path, fg_diags *d);
void fe_doc_free(fe_doc *doc);

/* The exact text a save writes (graph and "ui"), malloc'ed. */
char *fe_doc_text(const fe_doc *doc);
/* Replace the whole document from such text (undo, redo, recovery); the
 * path stays.  -1 with a diagnostic (document unchanged) when the text is
 * not a graph that fe_doc_open would accept. */
int fe_doc_set_text(fe_doc *doc, const char *text, fg_diags *d);
/* Save atomically through fg_graph_save.  path NULL: the doc's path (an
 * untitled doc then fails).  On success the doc takes that path, is no
 * longer modified, and its recovery file is removed. */
int fe_doc_save(fe_doc *doc, const char *path, fg_diags *d);
const char *fe_doc_path(const fe_doc *doc); /* NULL when untitled     */
/* Folder relative PATH params resolve against (absolute). */
const char *fe_doc_dir(const fe_doc *doc);
/* 1 when the text differs from the one last opened or saved (so undoing
 * back to the saved state clears it). */
int fe_doc_modified(const fe_doc *doc);
/* Bumps on every change, "ui" changes included. */
uint64_t fe_doc_revision(const fe_doc *doc);
/* Bumps only when what the runner sees changes (nodes, params, links,
 * name, seed): evaluation keys on it, so panning does not re-run. */
uint64_t fe_doc_graph_revision(const fe_doc *doc);
const fg_graph *fe_doc_graph(const fe_doc *doc);
const fg_registry *fe_doc_registry(const fe_doc *doc);

/* ---- nodes ------------------------------------------------------- */

size_t fe_doc_node_count(const fe_doc *doc);
const char *fe_doc_node_id(const fe_doc *doc, size_t i); /* document order */
int fe_doc_has_node(const fe_doc *doc, const char *id);
/* The type as written in the file ("fg.face.mixer/1"), or NULL. */
const char *fe_doc_node_type_id(const fe_doc *doc, const char *id);
/* The loaded type, or NULL for a placeholder. */
const fg_node_type *fe_doc_node_type(const fe_doc *doc, const char *id);
/* The node's "params" object (NULL when it has none). */
const cJSON *fe_doc_node_params(const fe_doc *doc, const char *id);
/* NULL for a node whose type is loaded; else why not, one line naming the
 * type and, when the plugin index knows it, the plugin file. */
const char *fe_doc_node_missing(const fe_doc *doc, const char *id);

/* ---- ports and wires --------------------------------------------- */

typedef struct fe_port {
    const char *id;
    int type;        /* fg_type; FG_TYPE_ANY on a placeholder       */
    int optional;    /* inputs only                                 */
    const char *doc; /* may be NULL                                 */
} fe_port;

/* The node's current ports: from the descriptor, or from the type's
 * ports() on the node's current params (a mixer's region inputs follow
 * its layout).  A placeholder has the ports its links name.  When ports()
 * refuses the params, the node has the ports its links name and
 * fe_doc_ports_error says why.  *out points into the doc. */
size_t fe_doc_inputs(const fe_doc *doc, const char *id, const fe_port **out);
size_t fe_doc_outputs(const fe_doc *doc, const char *id, const fe_port **out);
const char *fe_doc_ports_error(const fe_doc *doc, const char *id); /* or NULL */

/* The source of an input as written ("node.port"), or NULL. */
const char *fe_doc_input_source(const fe_doc *doc, const char *id, const char *port);

/* One wire: node.port <- src_node.src_port.  Dangling when the input port
 * is not among the node's current inputs, or the source node or output
 * port does not exist: kept in the file, drawn red until fixed. */
typedef struct fe_wire {
    const char *node, *port;
    const char *src_node, *src_port;
    int dangling;
} fe_wire;
size_t fe_doc_wire_count(const fe_doc *doc);
/* Wires in document order (node, then its inputs); 0 or -1 when i is out
 * of range. */
int fe_doc_wire(const fe_doc *doc, size_t i, fe_wire *w);
/* 1 when the wire into id.port is dangling. */
int fe_doc_input_dangling(const fe_doc *doc, const char *id, const char *port);

/* ---- graph edits (0, or -1 and nothing changed) ------------------ */

/* Add a node of type (a registered "id/major" or "id") at canvas (x, y);
 * its id, fresh, is made from the type name ("mixer", "mixer_2", ...). */
int fe_doc_add_node(fe_doc *doc, const char *type, double x, double y, char id_out[FE_ID_MAX]);
/* Remove nodes, their links, and their "ui" entries.  Ids not in the doc
 * are ignored; -1 only when none was removed. */
int fe_doc_remove_nodes(fe_doc *doc, const char *const *ids, size_t n);
/* node.port <- src_node.src_port.  Refuses (why says why, e.g. "mesh
 * output cannot feed a motion input") unknown nodes or ports, incompatible
 * types, a node feeding itself or a cycle.  A used input is replaced. */
int fe_doc_connect(fe_doc *doc, const char *node, const char *port, const char *src_node, const char *src_port,
                   char *why, size_t why_size);
/* -1 when the input has no wire. */
int fe_doc_disconnect(fe_doc *doc, const char *node, const char *port);
/* Set a param (value taken, also on failure).  value NULL removes the
 * param so its default applies. */
int fe_doc_set_param(fe_doc *doc, const char *node, const char *param, cJSON *value);
/* Copies of the nodes with fresh ids, links among them kept, inputs from
 * outside kept, offset by (30, 30).  created (may be NULL) receives the
 * new ids. */
int fe_doc_duplicate(fe_doc *doc, const char *const *ids, size_t n, struct fe_selection *created);

/* ---- clipboard ---------------------------------------------------- */

/* Graph JSON of those nodes for the clipboard: a complete graph file with
 * links among them kept and their "ui" positions. */
char *fe_doc_copy(const fe_doc *doc, const char *const *ids, size_t n);
/* Paste such text with its top-left node at (x, y): ids that clash are
 * renamed (and links among the pasted nodes follow), links to nodes not
 * pasted are dropped.  -1 with a diagnostic for text that is not a graph. */
int fe_doc_paste(fe_doc *doc, const char *text, double x, double y, struct fe_selection *created, fg_diags *d);

/* ---- "ui": positions, collapsed, view, frames --------------------- */

/* 0 and the position, or -1 when the node has none. */
int fe_doc_node_pos(const fe_doc *doc, const char *id, double *x, double *y);
int fe_doc_set_node_pos(fe_doc *doc, const char *id, double x, double y);
int fe_doc_node_collapsed(const fe_doc *doc, const char *id);
int fe_doc_set_collapsed(fe_doc *doc, const char *id, int collapsed);
/* The size the auto layout gives a node (from its port counts). */
void fe_doc_node_size(const fe_doc *doc, const char *id, double *w, double *h);

typedef struct fe_view {
    double x, y; /* canvas point at the window's top-left              */
    double zoom; /* 1 = one canvas unit per point                     */
} fe_view;
/* 0 and the saved view, or -1 (and {0, 0, 1}) when the file has none. */
int fe_doc_view(const fe_doc *doc, fe_view *v);
int fe_doc_set_view(fe_doc *doc, const fe_view *v);

typedef struct fe_frame {
    const char *text;
    double x, y, w, h;
} fe_frame;
size_t fe_doc_frame_count(const fe_doc *doc);
int fe_doc_frame(const fe_doc *doc, size_t i, fe_frame *f);
/* Appends; returns the new frame's index or -1. */
int fe_doc_add_frame(fe_doc *doc, const fe_frame *f);
int fe_doc_set_frame(fe_doc *doc, size_t i, const fe_frame *f);
int fe_doc_remove_frame(fe_doc *doc, size_t i);

/* Lay out every node: layers by topological order (sources left), no two
 * boxes overlapping. */
int fe_doc_auto_layout(fe_doc *doc);
/* 1 when every node has a position. */
int fe_doc_has_positions(const fe_doc *doc);

#endif
