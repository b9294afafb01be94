/*
 * fe_canvas.h — the node canvas: drawing the graph (frames, wires, nodes,
 * the box-select rectangle, a wire being dragged, refusals near the
 * cursor) and mapping mouse input to commands: pan (middle drag,
 * Space+drag), zoom about the cursor (wheel), click and box select
 * (Shift/Ctrl add and toggle), move with snap (one undo step per drag),
 * wires dragged from port to port, Alt-click or drag-off an input to
 * disconnect it, a wire dropped on empty canvas opening the palette.
 */
#ifndef FE_CANVAS_H
#define FE_CANVAS_H

#include <SDL.h>

#include "fe_app.h"

struct fe_canvas *fe_canvas_new(void);
void fe_canvas_free(struct fe_canvas *c);
/* Forget drags in progress (the document was replaced). */
void fe_canvas_reset(fe_app *app);

/* Handle one mouse or key event aimed at the canvas; 1 when used.
 * Mouse events outside the canvas area (app->view.screen) are left alone
 * unless a canvas drag is in progress. */
int fe_canvas_event(fe_app *app, const SDL_Event *e);
/* 1 while a canvas drag (pan, move, box, wire) is in progress. */
int fe_canvas_dragging(const fe_app *app);
void fe_canvas_draw(fe_app *app);

/* Home / F: frame every node, or the selected ones (all when none). */
void fe_canvas_frame_all(fe_app *app);
void fe_canvas_frame_selected(fe_app *app);
/* The node under a window pixel (topmost), or NULL. */
const char *fe_canvas_node_at(const fe_app *app, float px, float py);
/* The world point under the mouse (for pastes and new nodes). */
fe_vec2 fe_canvas_mouse_world(const fe_app *app);
/* A message drawn near the cursor for a few seconds (a refused wire). */
void fe_canvas_say(fe_app *app, const char *msg);

#endif
