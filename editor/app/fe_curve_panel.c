#include "fe_curve_panel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_curve_edit.h"
#include "fe_history.h"
#include "fe_params_panel.h"
#include "fe_selection.h"
#include "fe_ui.h"
#include "fe_eval.h"

static const char *const kinds[] = {"keys", "constant", "ease_in_out", "pulse", "random_walk"};
static const char *const interps[] = {"step", "linear", "monotone"};

/* Seconds the plot spans: the evaluated clip, else past the last key. */
static double plot_duration(const fe_app *app, const cJSON *curve) {
    if (app->result && app->result->preview.duration > 0) return app->result->preview.duration;
    double t1 = 3;
    size_t n = fe_curve_key_count(curve);
    double t, v;
    if (n && fe_curve_key(curve, n - 1, &t, &v) == 0 && t + 0.5 > t1) t1 = t + 0.5;
    return t1;
}

static float to_x(const struct fe_panels *ps, double t) { return ps->plot.x + (float)(t / ps->plot_t1) * ps->plot.w; }
static float to_y(const struct fe_panels *ps, double v) {
    return ps->plot.y + ps->plot.h - (float)(v / ps->plot_v1) * ps->plot.h;
}
static double from_x(const struct fe_panels *ps, float x) { return (x - ps->plot.x) / ps->plot.w * ps->plot_t1; }
static double from_y(const struct fe_panels *ps, float y) {
    return (ps->plot.y + ps->plot.h - y) / ps->plot.h * ps->plot_v1;
}

int fe_curve_panel_point(const fe_app *app, double t, double v, float *x, float *y) {
    const struct fe_panels *ps = app->panels;
    if (!ps || ps->plot.w <= 0) return -1;
    *x = to_x(ps, t) / app->scale;
    *y = to_y(ps, v) / app->scale;
    return 0;
}

int fe_curve_panel_key_point(const fe_app *app, size_t i, float *x, float *y) {
    const char *node = fe_selection_active(app->selection);
    cJSON *c = node ? fe_curve_doc_get(app->doc, node, NULL, 0) : NULL;
    double t, v;
    int rc = c && fe_curve_key(c, i, &t, &v) == 0 ? fe_curve_panel_point(app, t, v, x, y) : -1;
    cJSON_Delete(c);
    return rc;
}

static void report(fe_app *app, int rc, const char *why) {
    if (rc) fe_app_status(app, 4, "%s", why);
}

/* The key under the mouse (within a few points), or -1. */
static int key_at(const fe_app *app, const cJSON *curve, float mx, float my) {
    const struct fe_panels *ps = app->panels;
    float reach = 7 * app->scale;
    int best = -1;
    float best_d = reach * reach;
    for (size_t i = 0; i < fe_curve_key_count(curve); i++) {
        double t, v;
        fe_curve_key(curve, i, &t, &v);
        float dx = to_x(ps, t) - mx, dy = to_y(ps, v) - my;
        if (dx * dx + dy * dy <= best_d) best = (int)i, best_d = dx * dx + dy * dy;
    }
    return best;
}

static void header(fe_app *app, const char *node, const cJSON *curve, double duration) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    char why[256] = "";
    int kind = fe_curve_kind(curve, why, sizeof why);
    fe_ui_width w2[2] = {fe_ui_frac(0.5f), fe_ui_fill()};
    fe_ui_row(ui, 2, w2, 0);
    int k = kind < 0 ? 0 : kind;
    if (fe_ui_dropdown(ui, "form", &k, kinds, 5)) {
        fe_history_begin(app->history, app->doc, k ? "Curve generator" : "Curve to keys");
        report(app,
               k ? fe_curve_doc_to_generator(app->doc, node, kinds[k], why, sizeof why)
                 : fe_curve_doc_to_keys(app->doc, node, duration, why, sizeof why),
               why);
        fe_history_end(app->history, app->doc);
    }
    ps->kind_box = fe_ui_last_rect(ui);
    fe_ui_tooltip(ui, "Keys you place, or a generator; back to keys samples the generator.");
    ps->interp_box = fe_rect_make(0, 0, 0, 0);
    if (kind == FG_CURVE_KEYS) {
        const cJSON *it = cJSON_GetObjectItemCaseSensitive(curve, "interp");
        int ii = 1;
        for (int i = 0; i < 3; i++)
            if (cJSON_IsString(it) && strcmp(it->valuestring, interps[i]) == 0) ii = i;
        if (fe_ui_dropdown(ui, "interp", &ii, interps, 3)) {
            fe_history_begin(app->history, app->doc, "Curve interpolation");
            report(app, fe_curve_doc_set_interp(app->doc, node, interps[ii], why, sizeof why), why);
            fe_history_end(app->history, app->doc);
        }
        ps->interp_box = fe_ui_last_rect(ui);
        fe_ui_tooltip(ui, "step holds each key; linear ramps; monotone is smooth and never overshoots.");
    } else {
        fe_ui_label_dim(ui, "double-click: keys");
    }
    if (kind <= FG_CURVE_KEYS) return;
    /* The generator's params. */
    size_t n;
    const fe_curve_gen_param *gp = fe_curve_generator_params(kinds[kind], &n);
    fe_ui_width w1 = fe_ui_fill();
    for (size_t i = 0; i < n; i++) {
        fe_ui_row(ui, 1, &w1, 0);
        const cJSON *item = cJSON_GetObjectItemCaseSensitive(curve, gp[i].name);
        double value = cJSON_IsNumber(item) ? item->valuedouble : gp[i].def;
        char label[64];
        snprintf(label, sizeof label, gp[i].unit ? "%s (%s)" : "%s", gp[i].name, gp[i].unit);
        int seconds = gp[i].unit != NULL, seed = strcmp(gp[i].name, "seed") == 0;
        double hi = seconds ? fmax(duration, value) : gp[i].max;
        unsigned f = seed ? fe_ui_number(ui, label, &value, gp[i].min, gp[i].max, 1, "%.0f")
                          : fe_ui_slider(ui, label, &value, gp[i].min, hi, "%.3g");
        if (f & FE_UI_BEGAN) fe_history_begin(app->history, app->doc, "Curve generator param");
        if (f & FE_UI_CHANGED)
            report(app, fe_curve_doc_set_generator_param(app->doc, node, gp[i].name, value, why, sizeof why), why);
        if (f & FE_UI_ENDED) fe_history_end(app->history, app->doc);
    }
}

static void draw_plot(fe_app *app, const cJSON *curve) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    fe_rect r = ps->plot;
    float s = app->scale;
    fe_draw_rect(ui, r, fe_rgba(24, 25, 30, 255));
    fe_draw_push_clip(ui, r);
    int px = (int)(fe_ui_font_px(ui) * 0.8f);
    for (int v = 0; v <= 2; v++) {
        float y = to_y(ps, v);
        fe_draw_line(ui, r.x, y, r.x + r.w, y, v == 1 ? 1.5f * s : s, fe_rgba(60, 62, 72, 255));
        char t[8];
        snprintf(t, sizeof t, "%d", v);
        fe_draw_text(ui, r.x + 3 * s, y - (v == 2 ? 0 : fe_text_height(ui, px)), px, t, fe_rgba(120, 124, 134, 255));
    }
    double step = ps->plot_t1 > 20 ? 5 : ps->plot_t1 > 6 ? 2 : ps->plot_t1 > 2 ? 1 : 0.25;
    for (double t = step; t < ps->plot_t1; t += step) {
        float x = to_x(ps, t);
        fe_draw_line(ui, x, r.y, x, r.y + r.h, s, fe_rgba(44, 46, 54, 255));
        char label[16];
        snprintf(label, sizeof label, "%gs", t);
        fe_draw_text(ui, x + 2 * s, r.y + r.h - fe_text_height(ui, px), px, label, fe_rgba(120, 124, 134, 255));
    }
    /* The curve as the node evaluates it, a sample every two pixels. */
    size_t n = (size_t)fmaxf(2, r.w / (2 * s));
    float *v = malloc(n * sizeof *v), *xy = malloc(2 * n * sizeof *xy);
    if (v && xy && fe_curve_sample(curve, ps->plot_t1, n, v, NULL, 0) == 0) {
        for (size_t i = 0; i < n; i++) {
            xy[2 * i] = r.x + r.w * (float)i / (float)(n - 1);
            xy[2 * i + 1] = to_y(ps, v[i]);
        }
        fe_draw_polyline(ui, xy, (int)n, 2 * s, fe_rgba(240, 180, 80, 255));
    }
    free(v), free(xy);
    for (size_t i = 0; i < fe_curve_key_count(curve); i++) {
        double t, kv;
        fe_curve_key(curve, i, &t, &kv);
        int sel = (int)i == ps->selected_key;
        fe_draw_circle(ui, to_x(ps, t), to_y(ps, kv), (sel ? 6 : 5) * s,
                       sel ? fe_rgba(255, 255, 255, 255) : fe_rgba(240, 200, 120, 255));
        fe_draw_circle_outline(ui, to_x(ps, t), to_y(ps, kv), (sel ? 6 : 5) * s, s, fe_rgba(20, 20, 24, 255));
    }
    fe_draw_pop_clip(ui);
    fe_draw_rect_outline(ui, r, s, fe_rgba(60, 62, 72, 255));
}

/* Mouse on the plot: drag keys, add, remove. */
static void plot_input(fe_app *app, const char *node, const cJSON *curve) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    char why[256] = "";
    unsigned f = fe_ui_panel_item(ui, fe_ui_id(ui, "curve_plot"), ps->plot);
    float mx, my;
    fe_ui_mouse(ui, &mx, &my);
    int keyed = fe_curve_kind(curve, NULL, 0) == FG_CURVE_KEYS;
    int under = keyed ? key_at(app, curve, mx, my) : -1;
    if ((f & FE_UI_PRESSED) && fe_ui_mouse_pressed(ui, FE_MOUSE_LEFT) && under >= 0) {
        ps->drag_key = ps->selected_key = under;
        fe_history_begin(app->history, app->doc, "Move curve key");
    } else if ((f & FE_UI_HOVERED) && fe_ui_mouse_double_clicked(ui, FE_MOUSE_LEFT) && under < 0) {
        fe_history_begin(app->history, app->doc, keyed ? "Add curve key" : "Curve to keys");
        size_t at = 0;
        int rc = keyed ? fe_curve_doc_add_key(app->doc, node, from_x(ps, mx), from_y(ps, my), &at, why, sizeof why)
                       : fe_curve_doc_to_keys(app->doc, node, ps->plot_t1, why, sizeof why);
        report(app, rc, why);
        fe_history_end(app->history, app->doc);
        if (rc == 0 && keyed) ps->selected_key = (int)at;
    } else if ((f & FE_UI_HOVERED) && fe_ui_mouse_pressed(ui, FE_MOUSE_RIGHT) && under >= 0) {
        fe_history_begin(app->history, app->doc, "Remove curve key");
        report(app, fe_curve_doc_remove_key(app->doc, node, (size_t)under, why, sizeof why), why);
        fe_history_end(app->history, app->doc);
        ps->selected_key = -1;
    }
    if (ps->drag_key >= 0) {
        if (fe_ui_mouse_down(ui, FE_MOUSE_LEFT)) {
            double t = from_x(ps, mx), v = from_y(ps, my);
            if (fe_curve_doc_move_key(app->doc, node, (size_t)ps->drag_key, t, v, why, sizeof why))
                report(app, -1, why);
        } else {
            fe_history_end(app->history, app->doc);
            ps->drag_key = -1;
        }
    }
    if (ps->selected_key >= 0 && !fe_ui_keyboard_captured(ui) &&
        (fe_ui_key_pressed(ui, SDLK_DELETE) || fe_ui_key_pressed(ui, SDLK_BACKSPACE)) && (f & FE_UI_HOVERED)) {
        fe_history_begin(app->history, app->doc, "Remove curve key");
        report(app, fe_curve_doc_remove_key(app->doc, node, (size_t)ps->selected_key, why, sizeof why), why);
        fe_history_end(app->history, app->doc);
        ps->selected_key = -1;
    }
}

void fe_curve_panel(fe_app *app, fe_rect r) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = fe_panels_get(app);
    const char *node = app->selection ? fe_selection_active(app->selection) : NULL;
    fe_ui_panel_begin(ui, "curve_panel", r, FE_PANEL_NO_SCROLL);
    char why[256] = "";
    cJSON *curve = ps && node ? fe_curve_doc_get(app->doc, node, why, sizeof why) : NULL;
    fe_ui_heading(ui, "Intensity curve");
    if (!curve) {
        fe_ui_label_dim(ui, why[0] ? why : "Select an intensity curve node.");
        if (ps && ps->drag_key >= 0) { /* the node went away mid-drag */
            fe_history_end(app->history, app->doc);
            ps->drag_key = -1;
        }
        if (ps) ps->plot = fe_rect_make(0, 0, 0, 0);
        fe_ui_panel_end(ui);
        return;
    }
    if (strcmp(ps->curve_node, node) != 0) {
        snprintf(ps->curve_node, sizeof ps->curve_node, "%s", node);
        ps->selected_key = -1;
    }
    fe_ui_push_id(ui, node);
    double duration = plot_duration(app, curve);
    header(app, node, curve, duration);
    /* The header may have changed it: plot what the document holds now. */
    cJSON_Delete(curve);
    curve = fe_curve_doc_get(app->doc, node, why, sizeof why);
    fe_ui_width w = fe_ui_fill();
    float left = r.y + r.h - fe_ui_last_rect(ui).y - fe_ui_last_rect(ui).h;
    fe_ui_row(ui, 1, &w, fmaxf(60, left / app->scale - 16));
    ps->plot = fe_ui_next_cell(ui);
    ps->plot_t1 = duration;
    ps->plot_v1 = FG_CURVE_MAX_INTENSITY;
    if (curve) {
        plot_input(app, node, curve);
        cJSON_Delete(curve);
        curve = fe_curve_doc_get(app->doc, node, why, sizeof why);
    }
    if (curve) draw_plot(app, curve);
    fe_ui_tooltip(ui, "Drag a key; double-click adds one; right-click or Delete removes it.");
    cJSON_Delete(curve);
    fe_ui_pop_id(ui);
    fe_ui_panel_end(ui);
}
