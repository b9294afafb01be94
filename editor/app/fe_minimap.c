/* fe_minimap.c — the canvas's overview in a corner. */
#include "fe_minimap.h"

#include <stdlib.h>

#include "fe_doc.h"
#include "fe_node_draw.h"
#include "fe_selection.h"
#include "fe_ui.h"

static int dragging; /* one minimap per process is all the editor has */

fe_rect fe_minimap_rect(const fe_app *app) {
    float s = app->scale, w = 200 * s, h = 130 * s;
    fe_box c = app->view.screen;
    return fe_rect_make(c.x + c.w - w - 10 * s, c.y + c.h - h - 10 * s, w, h);
}

/* The world box the minimap shows: every node and the visible area. */
static fe_box world_bounds(const fe_app *app) {
    fe_vec2 a = fe_view_to_world(&app->view, (fe_vec2){app->view.screen.x, app->view.screen.y});
    fe_vec2 b = fe_view_to_world(
        &app->view, (fe_vec2){app->view.screen.x + app->view.screen.w, app->view.screen.y + app->view.screen.h});
    fe_box all = fe_box_from_corners(a, b);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++)
        all = fe_box_union(all, fe_node_box(app->doc, fe_doc_node_id(app->doc, i)));
    return all;
}

/* Scale and offset mapping world units into the minimap (aspect kept). */
static void mapping(const fe_app *app, fe_rect r, fe_box w, float *k, float *ox, float *oy) {
    float kx = r.w / (w.w > 1 ? w.w : 1), ky = r.h / (w.h > 1 ? w.h : 1);
    *k = kx < ky ? kx : ky;
    *ox = r.x + (r.w - w.w * *k) / 2 - w.x * *k;
    *oy = r.y + (r.h - w.h * *k) / 2 - w.y * *k;
    (void)app;
}

void fe_minimap_draw(fe_app *app) {
    if (!app->show_minimap || !fe_doc_node_count(app->doc)) return;
    fe_rect r = fe_minimap_rect(app);
    fe_box w = world_bounds(app);
    float k, ox, oy;
    mapping(app, r, w, &k, &ox, &oy);
    fe_draw_rect(app->ui, r, fe_rgba(20, 21, 25, 220));
    fe_draw_rect_outline(app->ui, r, 1, fe_rgba(80, 84, 96, 255));
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++) {
        const char *id = fe_doc_node_id(app->doc, i);
        fe_box b = fe_node_box(app->doc, id);
        fe_color c = fe_selection_has(app->selection, id) ? fe_rgba(255, 200, 80, 255)
                     : fe_doc_node_missing(app->doc, id)  ? fe_rgba(110, 110, 110, 255)
                                                          : fe_rgba(90, 120, 180, 255);
        fe_draw_rect(app->ui,
                     fe_rect_make(ox + b.x * k, oy + b.y * k, b.w * k > 1 ? b.w * k : 1, b.h * k > 1 ? b.h * k : 1), c);
    }
    fe_vec2 a = fe_view_to_world(&app->view, (fe_vec2){app->view.screen.x, app->view.screen.y});
    float vw = app->view.screen.w / app->view.zoom, vh = app->view.screen.h / app->view.zoom;
    fe_draw_rect_outline(app->ui, fe_rect_make(ox + a.x * k, oy + a.y * k, vw * k, vh * k), 1,
                         fe_rgba(230, 230, 240, 255));
}

static void centre_at(fe_app *app, float x, float y) {
    fe_rect r = fe_minimap_rect(app);
    fe_box w = world_bounds(app);
    float k, ox, oy;
    mapping(app, r, w, &k, &ox, &oy);
    float wx = (x - ox) / k, wy = (y - oy) / k;
    app->view.origin.x = wx - app->view.screen.w / 2 / app->view.zoom;
    app->view.origin.y = wy - app->view.screen.h / 2 / app->view.zoom;
}

int fe_minimap_event(fe_app *app, const SDL_Event *e) {
    if (!app->show_minimap || !fe_doc_node_count(app->doc)) return dragging = 0;
    fe_rect r = fe_minimap_rect(app);
    switch (e->type) {
    case SDL_MOUSEBUTTONDOWN: {
        float x = (float)e->button.x * app->scale, y = (float)e->button.y * app->scale;
        if (e->button.button != SDL_BUTTON_LEFT || !fe_rect_contains(r, x, y)) return 0;
        dragging = 1;
        centre_at(app, x, y);
        return 1;
    }
    case SDL_MOUSEMOTION:
        if (!dragging) return 0;
        centre_at(app, (float)e->motion.x * app->scale, (float)e->motion.y * app->scale);
        return 1;
    case SDL_MOUSEBUTTONUP:
        if (!dragging) return 0;
        dragging = 0;
        return 1;
    default: return 0;
    }
}
