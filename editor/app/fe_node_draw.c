/* fe_node_draw.c — node boxes, ports and their drawing. */
#include "fe_node_draw.h"

#include <stdio.h>
#include <string.h>

#include "fe_ui.h"

fe_box fe_node_box(const fe_doc *doc, const char *id) {
    double x = 0, y = 0, w = FE_NODE_WIDTH, h = FE_NODE_HEADER;
    fe_doc_node_pos(doc, id, &x, &y);
    fe_doc_node_size(doc, id, &w, &h);
    if (fe_doc_node_collapsed(doc, id)) h = FE_NODE_HEADER;
    return (fe_box){(float)x, (float)y, (float)w, (float)h};
}

static fe_vec2 port_pos(const fe_doc *doc, const char *id, size_t i, int output) {
    fe_box b = fe_node_box(doc, id);
    float x = output ? b.x + b.w : b.x;
    if (fe_doc_node_collapsed(doc, id)) return (fe_vec2){x, b.y + (float)FE_NODE_HEADER / 2};
    return (fe_vec2){x, b.y + (float)FE_NODE_HEADER + ((float)i + 0.5f) * (float)FE_NODE_ROW};
}

fe_vec2 fe_node_input_pos(const fe_doc *doc, const char *id, size_t i) { return port_pos(doc, id, i, 0); }
fe_vec2 fe_node_output_pos(const fe_doc *doc, const char *id, size_t i) { return port_pos(doc, id, i, 1); }

int fe_node_port_at(const fe_doc *doc, const char *id, fe_vec2 p, float radius, int *is_output, size_t *index) {
    const fe_port *ports;
    float best = radius * radius;
    int found = 0;
    for (int output = 0; output < 2; output++) {
        size_t n = output ? fe_doc_outputs(doc, id, &ports) : fe_doc_inputs(doc, id, &ports);
        for (size_t i = 0; i < n; i++) {
            fe_vec2 c = port_pos(doc, id, i, output);
            float d2 = (c.x - p.x) * (c.x - p.x) + (c.y - p.y) * (c.y - p.y);
            if (d2 <= best) {
                best = d2;
                *is_output = output;
                *index = i;
                found = 1;
            }
        }
    }
    return found;
}

fe_color fe_port_color(int type) {
    switch (type) {
    case FG_TYPE_TEXT: return fe_rgba(200, 200, 200, 255);
    case FG_TYPE_PHONEMES: return fe_rgba(240, 200, 60, 255);
    case FG_TYPE_AUDIO: return fe_rgba(90, 200, 120, 255);
    case FG_TYPE_TRACK: return fe_rgba(100, 170, 240, 255);
    case FG_TYPE_FIELD: return fe_rgba(150, 120, 230, 255);
    case FG_TYPE_MARKERS: return fe_rgba(230, 130, 200, 255);
    case FG_TYPE_MESH: return fe_rgba(0, 200, 200, 255);
    case FG_TYPE_LAYOUT: return fe_rgba(240, 140, 70, 255);
    case FG_TYPE_MOTION: return fe_rgba(230, 90, 110, 255);
    default: return fe_rgba(160, 160, 160, 255);
    }
}

/* Text of `px` pixels if it is big enough to read; 0 below that (a far
 * zoom draws boxes only, which also keeps big graphs fast). */
static int text_px(const fe_app *app, float world_size) {
    int px = (int)(world_size * app->view.zoom + 0.5f);
    return px >= 6 ? px : 0;
}

static void status_text(const fe_node_status *s, char *buf, size_t size) {
    switch (s->state) {
    case FE_SHOW_RAN: snprintf(buf, size, "ran %.0f ms", s->ms); break;
    case FE_SHOW_CACHED_MEMORY: snprintf(buf, size, "cached (memory) %.0f ms", s->ms); break;
    case FE_SHOW_CACHED_DISK: snprintf(buf, size, "cached (disk) %.0f ms", s->ms); break;
    case FE_SHOW_FAILED: snprintf(buf, size, "failed"); break;
    default: buf[0] = 0;
    }
}

static void draw_ports(fe_app *app, const char *id, fe_box sb, int collapsed, int px, int placeholder) {
    const fe_port *ports;
    float r = FE_PORT_RADIUS * app->view.zoom * 0.75f;
    for (int output = 0; output < 2; output++) {
        size_t n = output ? fe_doc_outputs(app->doc, id, &ports) : fe_doc_inputs(app->doc, id, &ports);
        for (size_t i = 0; i < n; i++) {
            fe_vec2 c = fe_view_to_screen(&app->view, port_pos(app->doc, id, i, output));
            int dangling = !output && fe_doc_input_dangling(app->doc, id, ports[i].id);
            fe_color col = placeholder ? fe_rgba(120, 120, 120, 255) : fe_port_color(ports[i].type);
            if (dangling) col = fe_rgba(230, 40, 40, 255);
            fe_draw_circle(app->ui, c.x, c.y, r, col);
            if (ports[i].optional) fe_draw_circle(app->ui, c.x, c.y, r * 0.45f, fe_rgba(40, 42, 48, 255));
            if (collapsed || !px) continue;
            float tw = fe_text_width(app->ui, px, ports[i].id);
            float tx = output ? sb.x + sb.w - r * 2 - tw : sb.x + r * 2;
            fe_draw_text(app->ui, tx, c.y - fe_text_height(app->ui, px) / 2, px, ports[i].id,
                         dangling ? fe_rgba(255, 110, 110, 255) : fe_rgba(210, 212, 218, 255));
        }
    }
}

void fe_node_draw(fe_app *app, const char *id, int selected, const fe_node_status *status) {
    fe_box wb = fe_node_box(app->doc, id);
    fe_box sb = fe_view_box_to_screen(&app->view, wb);
    fe_rect r = fe_rect_make(sb.x, sb.y, sb.w, sb.h);
    float z = app->view.zoom, radius = 5 * z;
    const char *missing = fe_doc_node_missing(app->doc, id);
    int collapsed = fe_doc_node_collapsed(app->doc, id);
    int failed = status && status->state == FE_SHOW_FAILED;
    fe_color body = missing ? fe_rgba(58, 58, 58, 230) : fe_rgba(48, 50, 58, 240);
    fe_color header = missing ? fe_rgba(80, 80, 80, 255) : fe_rgba(62, 82, 120, 255);
    float hh = (float)FE_NODE_HEADER * z;

    fe_draw_rounded_rect(app->ui, r, radius, body);
    fe_draw_rounded_rect(app->ui, fe_rect_make(r.x, r.y, r.w, hh), radius, header);
    if (failed) fe_draw_rounded_rect_outline(app->ui, r, radius, 3 * z > 2 ? 3 * z : 2, fe_rgba(230, 40, 40, 255));
    else if (selected)
        fe_draw_rounded_rect_outline(app->ui, r, radius, 2 * z > 1.5f ? 2 * z : 1.5f, fe_rgba(255, 200, 80, 255));
    else fe_draw_rounded_rect_outline(app->ui, r, radius, 1, fe_rgba(20, 20, 24, 255));

    int title_px = text_px(app, 14), small_px = text_px(app, 11);
    if (title_px) {
        fe_draw_push_clip(app->ui, fe_rect_make(r.x, r.y, r.w, hh));
        fe_draw_text(app->ui, r.x + 8 * z, r.y + (hh - fe_text_height(app->ui, title_px)) / 2, title_px, id,
                     missing ? fe_rgba(170, 170, 170, 255) : fe_rgba(240, 240, 245, 255));
        fe_draw_pop_clip(app->ui);
    }
    draw_ports(app, id, sb, collapsed, collapsed ? 0 : small_px, missing != NULL);
    if (!small_px) return;

    /* Below the box: the type (or what is missing), the status, a failure. */
    char line[256];
    float y = r.y + r.h + 3 * z;
    /* Kept to the node's width (the error list has the whole message). */
    fe_draw_push_clip(app->ui, fe_rect_make(r.x, y, r.w, 3 * fe_text_height(app->ui, small_px) + 4 * z));
    const char *type = fe_doc_node_type_id(app->doc, id);
    fe_draw_text(app->ui, r.x, y, small_px,
                 missing ? missing
                 : type  ? type
                         : "?",
                 missing ? fe_rgba(230, 170, 80, 255) : fe_rgba(140, 144, 152, 255));
    y += fe_text_height(app->ui, small_px);
    if (status) {
        status_text(status, line, sizeof line);
        if (line[0]) {
            fe_draw_text(app->ui, r.x, y, small_px, line,
                         failed ? fe_rgba(255, 90, 90, 255) : fe_rgba(120, 200, 140, 255));
            y += fe_text_height(app->ui, small_px);
        }
        if (status->message) fe_draw_text(app->ui, r.x, y, small_px, status->message, fe_rgba(255, 110, 110, 255));
    }
    fe_draw_pop_clip(app->ui);
}
