/* fe_minimap.h — the whole graph small in a corner of the canvas, with
 * the visible part outlined; a click or drag there moves the view. */
#ifndef FE_MINIMAP_H
#define FE_MINIMAP_H

#include <SDL.h>

#include "fe_app.h"

/* Where the minimap is (bottom-right of the canvas), window pixels. */
fe_rect fe_minimap_rect(const fe_app *app);
void fe_minimap_draw(fe_app *app);
/* Clicks and drags on the minimap centre the view there; 1 when used. */
int fe_minimap_event(fe_app *app, const SDL_Event *e);

#endif
