/* fe_canvas.c — drawing the graph and mapping mouse input to commands. */
#include "fe_canvas.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_errors_panel.h"
#include "fe_history.h"
#include "fe_keys.h"
#include "fe_node_draw.h"
#include "fe_palette.h"
#include "fe_selection.h"
#include "fe_ui.h"

enum drag_mode { DRAG_NONE, DRAG_PAN, DRAG_BOX, DRAG_MOVE, DRAG_WIRE };

struct fe_canvas {
    enum drag_mode mode;
    fe_vec2 mouse; /* window pixels                                */
    fe_vec2 press; /* where the drag started, window pixels        */
    int space_down;
    int space_panned; /* Space was held for a pan: no play on release */
    int moved;        /* the drag went further than a click           */
    /* DRAG_MOVE: the nodes moved and where each started. */
    char **move_ids;
    fe_vec2 *move_from;
    size_t move_count;
    /* DRAG_WIRE: the fixed end of the wire being dragged. */
    char *wire_node, *wire_port;
    int wire_from_output; /* 1: from an output, looking for an input      */
    int wire_type;
    int wire_in_gesture; /* an undo step is open (a wire picked up)       */
    char message[256];
    fe_vec2 message_at;
    uint32_t message_until;
};

struct fe_canvas *fe_canvas_new(void) {
    return calloc(1, sizeof(struct fe_canvas));
}

static void clear_move(struct fe_canvas *c) {
    for (size_t i = 0; i < c->move_count; i++) free(c->move_ids[i]);
    free(c->move_ids);
    free(c->move_from);
    c->move_ids = NULL;
    c->move_from = NULL;
    c->move_count = 0;
}

static void clear_wire(struct fe_canvas *c) {
    free(c->wire_node);
    free(c->wire_port);
    c->wire_node = c->wire_port = NULL;
}

void fe_canvas_free(struct fe_canvas *c) {
    if (!c) return;
    clear_move(c);
    clear_wire(c);
    free(c);
}

void fe_canvas_reset(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    if (fe_history_in_gesture(app->history)) fe_history_end(app->history, app->doc);
    clear_move(c);
    clear_wire(c);
    c->mode = DRAG_NONE;
}

int fe_canvas_dragging(const fe_app *app) { return app->canvas->mode != DRAG_NONE; }

void fe_canvas_say(fe_app *app, const char *msg) {
    struct fe_canvas *c = app->canvas;
    snprintf(c->message, sizeof c->message, "%s", msg);
    c->message_at = c->mouse;
    c->message_until = SDL_GetTicks() + 4000;
    fe_app_status(app, 4, "%s", msg);
}

fe_vec2 fe_canvas_mouse_world(const fe_app *app) { return fe_view_to_world(&app->view, app->canvas->mouse); }

const char *fe_canvas_node_at(const fe_app *app, float px, float py) {
    fe_vec2 w = fe_view_to_world(&app->view, (fe_vec2){px, py});
    for (size_t i = fe_doc_node_count(app->doc); i-- > 0;) {
        const char *id = fe_doc_node_id(app->doc, i);
        if (fe_box_contains(fe_node_box(app->doc, id), w)) return id;
    }
    return NULL;
}

/* The port under window pixel p on any node (topmost first). */
static int port_at(const fe_app *app, fe_vec2 p, const char **node, int *is_output, size_t *index) {
    fe_vec2 w = fe_view_to_world(&app->view, p);
    float radius = FE_PORT_RADIUS * 1.6f;
    if (radius * app->view.zoom < 8) radius = 8 / app->view.zoom; /* stay grabbable zoomed out */
    for (size_t i = fe_doc_node_count(app->doc); i-- > 0;) {
        const char *id = fe_doc_node_id(app->doc, i);
        if (fe_node_port_at(app->doc, id, w, radius, is_output, index)) {
            *node = id;
            return 1;
        }
    }
    return 0;
}

static void frame_boxes(fe_app *app, int selected_only) {
    size_t n = fe_doc_node_count(app->doc), k = 0;
    fe_box *boxes = malloc((n ? n : 1) * sizeof *boxes);
    if (!boxes) return;
    for (size_t i = 0; i < n; i++) {
        const char *id = fe_doc_node_id(app->doc, i);
        if (!selected_only || fe_selection_has(app->selection, id)) boxes[k++] = fe_node_box(app->doc, id);
    }
    fe_box all;
    if (fe_box_union_n(boxes, k, &all)) fe_view_frame(&app->view, all, 40 * app->scale);
    free(boxes);
}

void fe_canvas_frame_all(fe_app *app) { frame_boxes(app, 0); }

void fe_canvas_frame_selected(fe_app *app) { frame_boxes(app, fe_selection_count(app->selection) > 0); }

/* ---- gestures ------------------------------------------------------ */

static void begin_move(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    size_t n = fe_selection_count(app->selection);
    clear_move(c);
    c->move_ids = calloc(n ? n : 1, sizeof *c->move_ids);
    c->move_from = calloc(n ? n : 1, sizeof *c->move_from);
    if (!c->move_ids || !c->move_from) return;
    for (size_t i = 0; i < n; i++) {
        const char *id = fe_selection_at(app->selection, i);
        double x = 0, y = 0;
        fe_doc_node_pos(app->doc, id, &x, &y);
        c->move_ids[c->move_count] = fg_strdup(id);
        c->move_from[c->move_count++] = (fe_vec2){(float)x, (float)y};
    }
    fe_history_begin(app->history, app->doc, n == 1 ? "Move node" : "Move nodes");
    c->mode = DRAG_MOVE;
}

static void drag_move(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    float dx = (c->mouse.x - c->press.x) / app->view.zoom, dy = (c->mouse.y - c->press.y) / app->view.zoom;
    for (size_t i = 0; i < c->move_count; i++) {
        fe_vec2 to = fe_snap2((fe_vec2){c->move_from[i].x + dx, c->move_from[i].y + dy}, FE_GRID);
        double x, y;
        if (fe_doc_node_pos(app->doc, c->move_ids[i], &x, &y) == 0 && x == to.x && y == to.y) continue;
        fe_doc_set_node_pos(app->doc, c->move_ids[i], to.x, to.y);
    }
}

static void press_on_node(fe_app *app, const char *id, SDL_Keymod mods) {
    if (mods & (KMOD_SHIFT | KMOD_CTRL)) {
        fe_selection_toggle(app->selection, id);
        if (!fe_selection_has(app->selection, id)) return;
    } else if (!fe_selection_has(app->selection, id)) {
        fe_selection_clear(app->selection);
        fe_selection_add(app->selection, id);
    } else {
        fe_selection_add(app->selection, id); /* make it the active one */
    }
    begin_move(app);
}

static void start_wire(fe_app *app, const char *node, const char *port, int from_output, int type) {
    struct fe_canvas *c = app->canvas;
    clear_wire(c);
    c->wire_node = fg_strdup(node);
    c->wire_port = fg_strdup(port);
    c->wire_from_output = from_output;
    c->wire_type = type;
    c->mode = DRAG_WIRE;
}

/* A press on a port: from an output, a new wire; from a connected input,
 * the wire is picked up (disconnected, carried from its source) — Alt
 * disconnects it at once; from a free input, a wire looking for an output. */
static void press_on_port(fe_app *app, const char *node, int is_output, size_t index, SDL_Keymod mods) {
    struct fe_canvas *c = app->canvas;
    const fe_port *ports;
    if (is_output) {
        fe_doc_outputs(app->doc, node, &ports);
        start_wire(app, node, ports[index].id, 1, ports[index].type);
        return;
    }
    fe_doc_inputs(app->doc, node, &ports);
    char *port = fg_strdup(ports[index].id);
    int type = ports[index].type;
    const char *src = fe_doc_input_source(app->doc, node, port);
    if (!src) {
        start_wire(app, node, port, 0, type);
        free(port);
        return;
    }
    char *source = fg_strdup(src), *dot = strrchr(source, '.');
    char *node_copy = fg_strdup(node);
    fe_history_begin(app->history, app->doc, "Disconnect");
    fe_doc_disconnect(app->doc, node_copy, port);
    if (mods & KMOD_ALT || !dot) {
        fe_history_end(app->history, app->doc);
    } else {
        *dot = 0;
        start_wire(app, source, dot + 1, 1, type);
        c->wire_in_gesture = 1;
    }
    free(node_copy);
    free(source);
    free(port);
}

static void connect_or_say(fe_app *app, const char *node, const char *port, const char *src, const char *src_port) {
    char why[256] = "";
    fe_history_begin(app->history, app->doc, "Connect");
    if (fe_doc_connect(app->doc, node, port, src, src_port, why, sizeof why) != 0) {
        char msg[400];
        snprintf(msg, sizeof msg, "cannot connect %s.%s to %s.%s: %s", src, src_port, node, port,
                 why[0] ? why : "refused");
        fe_canvas_say(app, msg);
    }
    fe_history_end(app->history, app->doc);
}

static void release_wire(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    const char *node;
    int is_output;
    size_t index;
    if (port_at(app, c->mouse, &node, &is_output, &index)) {
        const fe_port *ports;
        if (is_output == c->wire_from_output) {
            fe_canvas_say(app, is_output ? "an output connects to an input, not to another output"
                                         : "an input connects to an output, not to another input");
        } else if (is_output) {
            fe_doc_outputs(app->doc, node, &ports);
            char *src = fg_strdup(node), *src_port = fg_strdup(ports[index].id);
            connect_or_say(app, c->wire_node, c->wire_port, src, src_port);
            free(src);
            free(src_port);
        } else {
            fe_doc_inputs(app->doc, node, &ports);
            char *dst = fg_strdup(node), *dst_port = fg_strdup(ports[index].id);
            connect_or_say(app, dst, dst_port, c->wire_node, c->wire_port);
            free(dst);
            free(dst_port);
        }
    } else if (!fe_canvas_node_at(app, c->mouse.x, c->mouse.y) && !c->wire_in_gesture) {
        /* Dropped on empty canvas: add a node that can take the wire. */
        fe_palette_open_for_wire(app, fe_view_to_world(&app->view, c->mouse), c->wire_node, c->wire_port,
                                 c->wire_from_output, c->wire_type);
    }
    if (c->wire_in_gesture) fe_history_end(app->history, app->doc);
    c->wire_in_gesture = 0;
    clear_wire(c);
}

static void release_box(fe_app *app, SDL_Keymod mods) {
    struct fe_canvas *c = app->canvas;
    fe_box sel = fe_box_from_corners(fe_view_to_world(&app->view, c->press), fe_view_to_world(&app->view, c->mouse));
    if (!(mods & (KMOD_SHIFT | KMOD_CTRL))) fe_selection_clear(app->selection);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++) {
        const char *id = fe_doc_node_id(app->doc, i);
        if (!fe_box_overlaps(fe_node_box(app->doc, id), sel)) continue;
        if (mods & KMOD_CTRL) fe_selection_toggle(app->selection, id);
        else fe_selection_add(app->selection, id);
    }
}

static void mouse_down(fe_app *app, const SDL_MouseButtonEvent *b) {
    struct fe_canvas *c = app->canvas;
    SDL_Keymod mods = SDL_GetModState();
    c->press = c->mouse;
    c->moved = 0;
    if (b->button == SDL_BUTTON_MIDDLE || (b->button == SDL_BUTTON_LEFT && c->space_down)) {
        c->space_panned = c->space_down;
        c->mode = DRAG_PAN;
        return;
    }
    if (b->button != SDL_BUTTON_LEFT) return;
    const char *node;
    int is_output;
    size_t index;
    if (port_at(app, c->mouse, &node, &is_output, &index)) {
        press_on_port(app, node, is_output, index, mods);
        return;
    }
    node = fe_canvas_node_at(app, c->mouse.x, c->mouse.y);
    if (node) {
        if (b->clicks == 2 && !(mods & (KMOD_SHIFT | KMOD_CTRL))) {
            char *id = fg_strdup(node);
            fe_history_begin(app->history, app->doc, "Collapse");
            fe_doc_set_collapsed(app->doc, id, !fe_doc_node_collapsed(app->doc, id));
            fe_history_end(app->history, app->doc);
            free(id);
            return;
        }
        char *id = fg_strdup(node);
        press_on_node(app, id, mods);
        free(id);
        return;
    }
    c->mode = DRAG_BOX;
}

static void mouse_up(fe_app *app, const SDL_MouseButtonEvent *b) {
    struct fe_canvas *c = app->canvas;
    SDL_Keymod mods = SDL_GetModState();
    switch (c->mode) {
    case DRAG_PAN:
        if (b->button == SDL_BUTTON_MIDDLE || b->button == SDL_BUTTON_LEFT) c->mode = DRAG_NONE;
        return;
    case DRAG_MOVE:
        if (b->button != SDL_BUTTON_LEFT) return;
        fe_history_end(app->history, app->doc);
        if (!c->moved && !(mods & (KMOD_SHIFT | KMOD_CTRL)) && c->move_count > 1) {
            /* A click on one of several selected nodes selects it alone. */
            const char *active = fe_selection_active(app->selection);
            char *id = active ? fg_strdup(active) : NULL;
            fe_selection_clear(app->selection);
            if (id) fe_selection_add(app->selection, id);
            free(id);
        }
        clear_move(c);
        break;
    case DRAG_BOX:
        if (b->button != SDL_BUTTON_LEFT) return;
        if (c->moved) release_box(app, mods);
        else if (!(mods & (KMOD_SHIFT | KMOD_CTRL))) fe_selection_clear(app->selection);
        break;
    case DRAG_WIRE:
        if (b->button != SDL_BUTTON_LEFT) return;
        release_wire(app);
        break;
    default: return;
    }
    c->mode = DRAG_NONE;
}

static void mouse_motion(fe_app *app, fe_vec2 before) {
    struct fe_canvas *c = app->canvas;
    if (fabsf(c->mouse.x - c->press.x) + fabsf(c->mouse.y - c->press.y) > 3 * app->scale) c->moved = 1;
    if (c->mode == DRAG_PAN) fe_view_pan(&app->view, c->mouse.x - before.x, c->mouse.y - before.y);
    else if (c->mode == DRAG_MOVE) drag_move(app);
}

static int over_canvas(const fe_app *app, fe_vec2 p) { return fe_box_contains(app->view.screen, p); }

int fe_canvas_event(fe_app *app, const SDL_Event *e) {
    struct fe_canvas *c = app->canvas;
    switch (e->type) {
    case SDL_MOUSEMOTION: {
        fe_vec2 before = c->mouse;
        c->mouse = (fe_vec2){(float)e->motion.x * app->scale, (float)e->motion.y * app->scale};
        mouse_motion(app, before);
        return c->mode != DRAG_NONE;
    }
    case SDL_MOUSEBUTTONDOWN:
        c->mouse = (fe_vec2){(float)e->button.x * app->scale, (float)e->button.y * app->scale};
        if (c->mode != DRAG_NONE || !over_canvas(app, c->mouse)) return 0;
        mouse_down(app, &e->button);
        return 1;
    case SDL_MOUSEBUTTONUP:
        c->mouse = (fe_vec2){(float)e->button.x * app->scale, (float)e->button.y * app->scale};
        if (c->mode == DRAG_NONE) return 0;
        mouse_up(app, &e->button);
        return 1;
    case SDL_MOUSEWHEEL: {
        if (!over_canvas(app, c->mouse) || e->wheel.y == 0) return 0;
        fe_view_zoom_at(&app->view, c->mouse, powf(1.15f, (float)e->wheel.y));
        return 1;
    }
    case SDL_KEYDOWN:
        if (e->key.keysym.sym == SDLK_SPACE && !e->key.repeat) {
            c->space_down = 1;
            c->space_panned = 0;
            return 1;
        }
        if (e->key.keysym.sym == SDLK_ESCAPE && c->mode == DRAG_MOVE) {
            fe_history_cancel(app->history, app->doc);
            clear_move(c);
            c->mode = DRAG_NONE;
            return 1;
        }
        return 0;
    case SDL_KEYUP:
        if (e->key.keysym.sym != SDLK_SPACE) return 0;
        if (c->space_down && !c->space_panned) fe_cmd_play(app);
        c->space_down = 0;
        return 1;
    default: return 0;
    }
}

/* ---- drawing -------------------------------------------------------- */

static void draw_grid(fe_app *app) {
    fe_box s = app->view.screen;
    float step = FE_GRID * 5 * app->view.zoom;
    if (step < 12) return;
    fe_vec2 o = fe_view_to_screen(&app->view, (fe_vec2){0, 0});
    fe_color col = fe_rgba(44, 46, 52, 255);
    for (float x = s.x + fmodf(o.x - s.x, step) + (o.x < s.x ? step : 0); x < s.x + s.w; x += step)
        fe_draw_line(app->ui, x, s.y, x, s.y + s.h, 1, col);
    for (float y = s.y + fmodf(o.y - s.y, step) + (o.y < s.y ? step : 0); y < s.y + s.h; y += step)
        fe_draw_line(app->ui, s.x, y, s.x + s.w, y, 1, col);
}

static void draw_frames(fe_app *app) {
    fe_frame f;
    for (size_t i = 0; i < fe_doc_frame_count(app->doc); i++) {
        if (fe_doc_frame(app->doc, i, &f) != 0) continue;
        fe_box b = fe_view_box_to_screen(&app->view, (fe_box){(float)f.x, (float)f.y, (float)f.w, (float)f.h});
        fe_rect r = fe_rect_make(b.x, b.y, b.w, b.h);
        fe_draw_rounded_rect(app->ui, r, 6 * app->view.zoom, fe_rgba(70, 90, 70, 90));
        fe_draw_rounded_rect_outline(app->ui, r, 6 * app->view.zoom, 1, fe_rgba(110, 140, 110, 200));
        int px = (int)(16 * app->view.zoom);
        if (px >= 6 && f.text)
            fe_draw_text(app->ui, b.x + 8 * app->view.zoom, b.y + 4 * app->view.zoom, px, f.text,
                         fe_rgba(200, 220, 200, 255));
    }
}

/* A wire between two world points, shaped in world units so it looks the
 * same at every zoom. */
static void draw_curve(fe_app *app, fe_vec2 a, fe_vec2 b, fe_color col, float thickness) {
    fe_wire_curve w = fe_wire_make(a, b);
    w.p0 = fe_view_to_screen(&app->view, w.p0);
    w.p1 = fe_view_to_screen(&app->view, w.p1);
    w.p2 = fe_view_to_screen(&app->view, w.p2);
    w.p3 = fe_view_to_screen(&app->view, w.p3);
    fe_draw_bezier(app->ui, w.p0.x, w.p0.y, w.p1.x, w.p1.y, w.p2.x, w.p2.y, w.p3.x, w.p3.y, thickness, col);
}

/* Where an input's wire ends: its port, or (the port vanished) the
 * node's left edge at the header. */
static fe_vec2 input_end(const fe_doc *doc, const char *node, const char *port) {
    const fe_port *ports;
    size_t n = fe_doc_inputs(doc, node, &ports);
    for (size_t i = 0; i < n; i++)
        if (!strcmp(ports[i].id, port)) return fe_node_input_pos(doc, node, i);
    fe_box b = fe_node_box(doc, node);
    return (fe_vec2){b.x, b.y + (float)FE_NODE_HEADER / 2};
}

static int output_index(const fe_doc *doc, const char *node, const char *port, int *type) {
    const fe_port *ports;
    size_t n = fe_doc_outputs(doc, node, &ports);
    for (size_t i = 0; i < n; i++)
        if (!strcmp(ports[i].id, port)) {
            *type = ports[i].type;
            return (int)i;
        }
    return -1;
}

static void draw_wires(fe_app *app) {
    fe_wire w;
    float thick = 2.5f * app->view.zoom;
    if (thick < 1.5f) thick = 1.5f;
    for (size_t i = 0; fe_doc_wire(app->doc, i, &w) == 0; i++) {
        fe_vec2 b = input_end(app->doc, w.node, w.port);
        int type = 0,
            k = fe_doc_has_node(app->doc, w.src_node) ? output_index(app->doc, w.src_node, w.src_port, &type) : -1;
        fe_vec2 a = k >= 0 ? fe_node_output_pos(app->doc, w.src_node, (size_t)k) : (fe_vec2){b.x - 60, b.y};
        fe_color col = w.dangling || k < 0 ? fe_rgba(230, 40, 40, 255) : fe_port_color(type);
        draw_curve(app, a, b, col, thick);
    }
}

static fe_vec2 wire_fixed_end(const fe_app *app) {
    struct fe_canvas *c = app->canvas;
    int type;
    if (c->wire_from_output) {
        int k = output_index(app->doc, c->wire_node, c->wire_port, &type);
        return fe_node_output_pos(app->doc, c->wire_node, k < 0 ? 0 : (size_t)k);
    }
    return input_end(app->doc, c->wire_node, c->wire_port);
}

static void draw_drag(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    if (c->mode == DRAG_BOX && c->moved) {
        fe_box b = fe_box_from_corners(c->press, c->mouse);
        fe_draw_rect(app->ui, fe_rect_make(b.x, b.y, b.w, b.h), fe_rgba(120, 160, 255, 40));
        fe_draw_rect_outline(app->ui, fe_rect_make(b.x, b.y, b.w, b.h), 1, fe_rgba(120, 160, 255, 200));
    } else if (c->mode == DRAG_WIRE && fe_doc_has_node(app->doc, c->wire_node)) {
        fe_vec2 fixed = wire_fixed_end(app), mouse = fe_view_to_world(&app->view, c->mouse);
        fe_color col = fe_port_color(c->wire_type);
        if (c->wire_from_output) draw_curve(app, fixed, mouse, col, 2.5f * app->scale);
        else draw_curve(app, mouse, fixed, col, 2.5f * app->scale);
    }
}

static void draw_message(fe_app *app) {
    struct fe_canvas *c = app->canvas;
    if (!c->message[0] || SDL_TICKS_PASSED(SDL_GetTicks(), c->message_until)) return;
    int px = fe_ui_font_px(app->ui);
    float w = fe_text_width(app->ui, px, c->message) + 12 * app->scale,
          h = fe_text_height(app->ui, px) + 8 * app->scale;
    float x = c->message_at.x + 14 * app->scale, y = c->message_at.y + 14 * app->scale;
    if (x + w > app->view.screen.x + app->view.screen.w) x = app->view.screen.x + app->view.screen.w - w;
    if (x < app->view.screen.x) x = app->view.screen.x;
    fe_draw_rounded_rect(app->ui, fe_rect_make(x, y, w, h), 4 * app->scale, fe_rgba(120, 30, 30, 235));
    fe_draw_text(app->ui, x + 6 * app->scale, y + 4 * app->scale, px, c->message, fe_rgba(255, 235, 235, 255));
}

void fe_canvas_draw(fe_app *app) {
    fe_box s = app->view.screen;
    fe_draw_push_clip(app->ui, fe_rect_make(s.x, s.y, s.w, s.h));
    fe_draw_rect(app->ui, fe_rect_make(s.x, s.y, s.w, s.h), fe_rgba(34, 36, 41, 255));
    draw_grid(app);
    draw_frames(app);
    draw_wires(app);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++) {
        const char *id = fe_doc_node_id(app->doc, i);
        fe_box b = fe_view_box_to_screen(&app->view, fe_node_box(app->doc, id));
        b.h += 40 * app->view.zoom; /* the status lines under the box */
        if (!fe_box_overlaps(b, s)) continue;
        fe_node_status st;
        int have = fe_errors_node_status(app, id, &st);
        fe_node_draw(app, id, fe_selection_has(app->selection, id), have ? &st : NULL);
    }
    draw_drag(app);
    draw_message(app);
    fe_draw_pop_clip(app->ui);
}
