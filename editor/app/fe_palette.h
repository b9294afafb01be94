/*
 * fe_palette.h — the search palette (Tab, Shift+A): every loaded node
 * type with its doc line, filtered as the user types; Up/Down pick,
 * Enter or a click adds the node where the palette was opened.  Opened by
 * a wire dropped on empty canvas it lists only the types with a port that
 * can take the wire, and connects the new node.
 */
#ifndef FE_PALETTE_H
#define FE_PALETTE_H

#include <SDL.h>

#include "fe_app.h"

struct fe_palette *fe_palette_new(const fg_registry *reg);
void fe_palette_free(struct fe_palette *p);

void fe_palette_open(fe_app *app, fe_vec2 world);
/* The wire's fixed end is node.port; from_output says which side. */
void fe_palette_open_for_wire(fe_app *app, fe_vec2 world, const char *node, const char *port, int from_output,
                              int type);
int fe_palette_is_open(const fe_app *app);
void fe_palette_close(fe_app *app);
/* While open the palette takes keys, text input and clicks; 1 when used. */
int fe_palette_event(fe_app *app, const SDL_Event *e);
void fe_palette_draw(fe_app *app);

/* The types listed for the current filter (for tests): count and the
 * full id ("fg.face.mixer/1") of entry i. */
size_t fe_palette_match_count(const fe_app *app);
const char *fe_palette_match(const fe_app *app, size_t i);

#endif
