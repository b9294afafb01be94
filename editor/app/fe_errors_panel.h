/*
 * fe_errors_panel.h — the error list under the canvas: what opening the
 * file said, the graph's validation problems (fg_plan_build on every
 * graph change) and failed nodes.  A click on a problem that names a node
 * selects and frames it.  Also says, per node, what to draw on it.
 */
#ifndef FE_ERRORS_PANEL_H
#define FE_ERRORS_PANEL_H

#include <SDL.h>

#include "fe_app.h"
#include "fe_node_draw.h"

/* Rebuild app->errors when the graph changed since the last call. */
void fe_errors_update(fe_app *app);
/* The node a diagnostic's JSON path is in ("nodes.mix.params.at" → mix),
 * copied into buf; 0 when the path names no node. */
int fe_errors_path_node(const char *path, char *buf, size_t size);
/* What the node shows: 1 and *out filled when there is something. */
int fe_errors_node_status(const fe_app *app, const char *id, fe_node_status *out);

float fe_errors_height(const fe_app *app); /* pixels; 0 when empty */
void fe_errors_draw(fe_app *app, fe_rect r);
/* A click in r on a problem: select and frame its node.  1 when used. */
int fe_errors_event(fe_app *app, const SDL_Event *e, fe_rect r);

#endif
