/*
 * fe_node_draw.h — where a node's box and ports are on the canvas, and
 * drawing a node: title, typed port colours, the evaluation status, the
 * red outline and message of a failing node, a greyed placeholder naming
 * its missing plugin, collapsed nodes.
 */
#ifndef FE_NODE_DRAW_H
#define FE_NODE_DRAW_H

#include "fe_app.h"
#include "fe_canvas_view.h"
#include "fe_doc.h"

#define FE_PORT_RADIUS 6.0f /* world units                             */
#define FE_GRID 20.0f       /* snap grid, world units                  */

/* The node's box in world units (from fe_doc_node_pos/size; a collapsed
 * node is its header only).  A node without a position sits at (0, 0). */
fe_box fe_node_box(const fe_doc *doc, const char *id);
/* Centre of input / output port i in world units. */
fe_vec2 fe_node_input_pos(const fe_doc *doc, const char *id, size_t i);
fe_vec2 fe_node_output_pos(const fe_doc *doc, const char *id, size_t i);
/* The port of node id within `radius` world units of p: 1 and *is_output,
 * *index set; 0 when none. */
int fe_node_port_at(const fe_doc *doc, const char *id, fe_vec2 p, float radius, int *is_output, size_t *index);

/* The colour of a wire type (fg_type). */
fe_color fe_port_color(int type);

/* What the evaluator last said about a node (drawn under its title). */
typedef struct fe_node_status {
    enum { FE_SHOW_NONE, FE_SHOW_RAN, FE_SHOW_CACHED_MEMORY, FE_SHOW_CACHED_DISK, FE_SHOW_FAILED } state;
    double ms;
    const char *message; /* for FAILED (or a validation problem)        */
} fe_node_status;

/* Draw node id with the app's view; selected draws a highlight. */
void fe_node_draw(fe_app *app, const char *id, int selected, const fe_node_status *status);

#endif
