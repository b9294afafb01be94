/* fe_errors_panel.c — the error list and what each node shows. */
#include "fe_errors_panel.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_selection.h"
#include "fe_ui.h"
#include "fg_graph.h"
#include "fe_eval.h"

#define ROWS_SHOWN 5

static void copy_diags(fg_diags *to, const fg_diags *from) {
    for (size_t i = 0; i < from->count; i++) {
        const fg_diag *d = &from->items[i];
        fg_diags_add(to, d->file, d->line, d->col, d->path, "%s", d->msg);
    }
}

/* The nodes the newest evaluation of this document failed on. */
static void add_failed_nodes(fe_app *app) {
    const fe_eval_result *r = app->result;
    if (!r || r->revision != fe_doc_graph_revision(app->doc)) return;
    for (size_t i = 0; i < r->node_count; i++) {
        const fe_node_result *n = &r->nodes[i];
        if (n->state != FE_NODE_FAILED) continue;
        char path[300];
        snprintf(path, sizeof path, "nodes.%s", n->id);
        fg_diags_add(&app->errors, fe_doc_path(app->doc), 0, 0, n->error_path ? n->error_path : path, "%s",
                     n->error ? n->error : "failed without a message");
    }
}

void fe_errors_update(fe_app *app) {
    uint64_t rev = fe_doc_graph_revision(app->doc);
    if (rev == app->validated_revision && app->result == app->listed_result) return;
    app->validated_revision = rev;
    app->listed_result = app->result;
    fg_diags_clear(&app->errors);
    copy_diags(&app->errors, &app->open_errors);
    fg_plan_opts opts = {0};
    fg_plan *plan = fg_plan_build(fe_doc_graph(app->doc), app->reg, &opts, &app->errors);
    fg_plan_free(plan);
    if (plan) add_failed_nodes(app);
}

int fe_errors_path_node(const char *path, char *buf, size_t size) {
    if (!path || strncmp(path, "nodes.", 6) != 0) return 0;
    size_t n = strcspn(path + 6, ".[");
    if (n == 0 || n >= size) return 0;
    memcpy(buf, path + 6, n);
    buf[n] = 0;
    return 1;
}

int fe_errors_node_status(const fe_app *app, const char *id, fe_node_status *out) {
    char node[256];
    for (size_t i = 0; i < app->errors.count; i++) {
        const fg_diag *d = &app->errors.items[i];
        if (!fe_errors_path_node(d->path, node, sizeof node) || strcmp(node, id) != 0) continue;
        if (fe_doc_node_missing(app->doc, id)) return 0; /* the placeholder already says why */
        *out = (fe_node_status){FE_SHOW_FAILED, 0, d->msg};
        return 1;
    }
    const fe_node_result *n = app->result ? fe_eval_result_node(app->result, id) : NULL;
    if (!n) return 0;
    switch (n->state) {
    case FE_NODE_RAN: *out = (fe_node_status){FE_SHOW_RAN, n->ms, NULL}; return 1;
    case FE_NODE_CACHED_MEMORY: *out = (fe_node_status){FE_SHOW_CACHED_MEMORY, n->ms, NULL}; return 1;
    case FE_NODE_CACHED_DISK: *out = (fe_node_status){FE_SHOW_CACHED_DISK, n->ms, NULL}; return 1;
    case FE_NODE_FAILED: *out = (fe_node_status){FE_SHOW_FAILED, n->ms, n->error}; return 1;
    default: return 0;
    }
}

static float row_h(const fe_app *app) { return 20 * app->scale; }

float fe_errors_height(const fe_app *app) {
    if (!app->errors.count) return 0;
    size_t rows = app->errors.count < ROWS_SHOWN ? app->errors.count : ROWS_SHOWN;
    return (float)(rows + 1) * row_h(app) + 4 * app->scale;
}

void fe_errors_draw(fe_app *app, fe_rect r) {
    if (!app->errors.count || r.h <= 0) return;
    float s = app->scale;
    int px = (int)(fe_ui_font_px(app->ui) * 0.9f);
    fe_draw_rect(app->ui, r, fe_rgba(36, 26, 28, 255));
    fe_draw_line(app->ui, r.x, r.y, r.x + r.w, r.y, 1, fe_rgba(120, 50, 50, 255));
    fe_draw_push_clip(app->ui, r);
    char head[64];
    snprintf(head, sizeof head, "%zu problem%s (click one to go to its node)", app->errors.count,
             app->errors.count == 1 ? "" : "s");
    fe_draw_text(app->ui, r.x + 8 * s, r.y + 3 * s, px, head, fe_rgba(230, 160, 150, 255));
    for (size_t i = 0; i < app->errors.count && i < ROWS_SHOWN; i++) {
        char *line = fg_diag_format(&app->errors.items[i]);
        float y = r.y + (float)(i + 1) * row_h(app) + 2 * s;
        fe_draw_text(app->ui, r.x + 16 * s, y, px, line ? line : app->errors.items[i].msg, fe_rgba(255, 200, 195, 255));
        free(line);
    }
    fe_draw_pop_clip(app->ui);
}

int fe_errors_event(fe_app *app, const SDL_Event *e, fe_rect r) {
    if (e->type != SDL_MOUSEBUTTONDOWN || e->button.button != SDL_BUTTON_LEFT || !app->errors.count) return 0;
    float x = (float)e->button.x * app->scale, y = (float)e->button.y * app->scale;
    if (!fe_rect_contains(r, x, y)) return 0;
    long row = (long)((y - r.y) / row_h(app)) - 1;
    char node[256];
    if (row >= 0 && (size_t)row < app->errors.count &&
        fe_errors_path_node(app->errors.items[row].path, node, sizeof node) && fe_doc_has_node(app->doc, node)) {
        fe_selection_clear(app->selection);
        fe_selection_add(app->selection, node);
        fe_canvas_frame_selected(app);
    }
    return 1;
}
