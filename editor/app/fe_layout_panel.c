#define _POSIX_C_SOURCE 200809L /* strdup */
#include "fe_layout_panel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_history.h"
#include "fg_raster.h"
#include "fe_layout_edit.h"
#include "fe_params_panel.h"
#include "fe_selection.h"
#include "fe_ui.h"
#include "fe_eval.h"

/* The face square shows face coordinates [-MARGIN, 1 + MARGIN]: the head
 * reaches a little past the feature points that span [0, 1]. */
#define MARGIN 0.3

static const fe_color region_colors[] = {
    {230, 110, 90, 255},  {90, 160, 230, 255}, {120, 200, 110, 255}, {230, 190, 80, 255},
    {170, 120, 220, 255}, {80, 200, 200, 255}, {230, 130, 190, 255}, {160, 160, 160, 255},
};
#define NCOLORS (sizeof region_colors / sizeof region_colors[0])

static const char *const preset_labels[] = {"L | R", "Up / Low", "L | M | R", "Up / M / Low", "L | UR / LR", "Quads"};

static float face_x(const struct fe_panels *ps, double fx) {
    /* Front-on: the subject's right (x = 0) is on the viewer's left. */
    return ps->face.x + (float)((fx + MARGIN) / (1 + 2 * MARGIN)) * ps->face.w;
}
static float face_y(const struct fe_panels *ps, double fy) {
    return ps->face.y + ps->face.h - (float)((fy + MARGIN) / (1 + 2 * MARGIN)) * ps->face.h;
}
static double to_fx(const struct fe_panels *ps, float x) {
    return (x - ps->face.x) / ps->face.w * (1 + 2 * MARGIN) - MARGIN;
}
static double to_fy(const struct fe_panels *ps, float y) {
    return (ps->face.y + ps->face.h - y) / ps->face.h * (1 + 2 * MARGIN) - MARGIN;
}

int fe_layout_panel_face_point(const fe_app *app, double fx, double fy, float *x, float *y) {
    const struct fe_panels *ps = app->panels;
    if (!ps || ps->face.w <= 0) return -1;
    *x = face_x(ps, fx) / app->scale;
    *y = face_y(ps, fy) / app->scale;
    return 0;
}

static int centre(const fe_app *app, fe_rect r, float *x, float *y) {
    if (r.w <= 0) return -1;
    *x = (r.x + r.w / 2) / app->scale;
    *y = (r.y + r.h / 2) / app->scale;
    return 0;
}

int fe_layout_panel_control(const fe_app *app, const char *what, float *x, float *y) {
    const struct fe_panels *ps = app->panels;
    if (!ps || !what) return -1;
    if (strcmp(what, "split_x") == 0) return centre(app, ps->split_x_button, x, y);
    if (strcmp(what, "split_y") == 0) return centre(app, ps->split_y_button, x, y);
    if (strcmp(what, "merge") == 0) return centre(app, ps->merge_button, x, y);
    if (strncmp(what, "preset:", 7) == 0)
        for (int i = 0; fg_layout_presets[i] && i < 8; i++)
            if (strcmp(what + 7, fg_layout_presets[i]) == 0) return centre(app, ps->preset_buttons[i], x, y);
    if (strncmp(what, "emotion:", 8) == 0)
        for (size_t i = 0; i < ps->emotion_count; i++)
            if (strcmp(what + 8, ps->emotion_region[i]) == 0) return centre(app, ps->emotion_box[i], x, y);
    return -1;
}

static fe_color blend(const fg_layout_tree *t, double fx, double fy, float shade) {
    float w[FG_LAYOUT_MAX_REGIONS] = {0}, c[3] = {0, 0, 0};
    fg_layout_weights(t, fx < 0 ? 0 : fx > 1 ? 1 : fx, fy < 0 ? 0 : fy > 1 ? 1 : fy, w);
    for (size_t r = 0; r < t->region_count; r++) {
        fe_color rc = region_colors[r % NCOLORS];
        c[0] += w[r] * rc.r, c[1] += w[r] * rc.g, c[2] += w[r] * rc.b;
    }
    return fe_rgba((uint8_t)fminf(255, c[0] * shade), (uint8_t)fminf(255, c[1] * shade),
                   (uint8_t)fminf(255, c[2] * shade), 255);
}

static float to_linear(uint8_t c) { return powf(c / 255.0f, 2.2f); }

/* Draw the evaluated head with lib/raster, front-on and aligned with face
 * coordinates: each vertex is placed at its face (x, y), scaled to model
 * units, keeping its depth, and seen by a nearly orthographic camera, so
 * the split lines drawn over it in face coordinates fall where the
 * weights change.  Vertices are painted with their regions' colours.
 * Redrawn only when the mesh, the layout or the size changes.  0 when
 * drawn. */
static int draw_head(fe_app *app, const fg_layout_tree *t, const char *layout_text) {
    const fg_mesh *m = app->result ? app->result->preview.mesh : NULL;
    struct fe_panels *ps = app->panels;
    if (!m || !m->face_xy || !m->positions || m->vertex_count == 0) return -1;
    int side = (int)fminf(ps->face.w, 1024);
    if (side < 16) return -1;
    int fresh = ps->head_mesh != (const void *)m || ps->head_side != side || !ps->head_layout ||
                strcmp(ps->head_layout, layout_text) != 0;
    if (fresh) {
        size_t V = m->vertex_count;
        float *pos = malloc(V * 3 * sizeof *pos), *albedo = malloc(V * 3 * sizeof *albedo);
        uint8_t *rgb = malloc((size_t)side * side * 3), *rgba = malloc((size_t)side * side * 4);
        int ok = pos && albedo && rgb && rgba;
        /* Face units to model units: the head's height over its face height. */
        float ylo = INFINITY, yhi = -INFINITY, flo = INFINITY, fhi = -INFINITY, zsum = 0;
        for (size_t v = 0; ok && v < V; v++) {
            ylo = fminf(ylo, m->positions[3 * v + 1]), yhi = fmaxf(yhi, m->positions[3 * v + 1]);
            flo = fminf(flo, m->face_xy[2 * v + 1]), fhi = fmaxf(fhi, m->face_xy[2 * v + 1]);
            zsum += m->positions[3 * v + 2];
        }
        float S = fhi > flo ? (yhi - ylo) / (fhi - flo) : 1;
        for (size_t v = 0; ok && v < V; v++) {
            pos[3 * v] = m->face_xy[2 * v] * S;
            pos[3 * v + 1] = m->face_xy[2 * v + 1] * S;
            pos[3 * v + 2] = m->positions[3 * v + 2];
            float w[FG_LAYOUT_MAX_REGIONS] = {0};
            double fx = m->face_xy[2 * v], fy = m->face_xy[2 * v + 1];
            fg_layout_weights(t, fx < 0 ? 0 : fx > 1 ? 1 : fx, fy < 0 ? 0 : fy > 1 ? 1 : fy, w);
            float c[3] = {0, 0, 0};
            for (size_t r = 0; r < t->region_count; r++) {
                fe_color rc = region_colors[r % NCOLORS];
                c[0] += w[r] * to_linear(rc.r), c[1] += w[r] * to_linear(rc.g), c[2] += w[r] * to_linear(rc.b);
            }
            memcpy(&albedo[3 * v], c, sizeof c);
        }
        if (ok && (ps->head_mesh != (const void *)m || ps->head_side != side || !ps->raster)) {
            fg_raster_destroy(ps->raster);
            fe_image_free(ps->head_image);
            ps->head_image = NULL;
            fg_raster_opts o;
            fg_raster_opts_default(&o);
            for (int k = 0; k < 3; k++) o.background_top[k] = o.background_bottom[k] = (k == 2 ? 28 : 22) / 255.0f;
            ps->raster = fg_raster_create(side, side, &o, NULL, 0);
            ok = ps->raster && fg_raster_set_mesh(ps->raster, m) == FG_OK;
            ps->head_image = ok ? fe_image_new(app->ui, side, side) : NULL;
            ok = ok && ps->head_image;
        }
        fg_camera cam = fg_camera_default();
        cam.auto_frame = 0;
        cam.fov_deg = 2;
        cam.target[0] = cam.target[1] = 0.5f * S;
        cam.target[2] = zsum / (float)V;
        cam.distance = (float)((1 + 2 * MARGIN) * S / 2 / tan(1.0 * 3.14159265358979 / 180));
        ok = ok && fg_raster_set_albedo(ps->raster, albedo) == FG_OK &&
             fg_raster_draw(ps->raster, pos, &cam, rgb) == FG_OK;
        for (size_t i = 0; ok && i < (size_t)side * side; i++) {
            memcpy(&rgba[4 * i], &rgb[3 * i], 3);
            rgba[4 * i + 3] = 255;
        }
        ok = ok && fe_image_update(ps->head_image, rgba, side, side, side * 4);
        free(pos), free(albedo), free(rgb), free(rgba);
        free(ps->head_layout);
        ps->head_layout = ok ? strdup(layout_text) : NULL;
        ps->head_mesh = ok ? (const void *)m : NULL;
        ps->head_side = ok ? side : 0;
        if (!ok) return -1;
    }
    fe_draw_image(app->ui, ps->head_image, fe_rect_make(ps->face.x, ps->face.y, (float)side, (float)side),
                  fe_rgba(255, 255, 255, 255));
    return 0;
}

/* Without a mesh: the regions on a grid and an outline of a face. */
static void draw_regions_outline(fe_app *app, const fg_layout_tree *t) {
    struct fe_panels *ps = app->panels;
    enum { CELLS = 40 };
    for (int j = 0; j < CELLS; j++)
        for (int i = 0; i < CELLS; i++) {
            double fx = (i + 0.5) / CELLS, fy = (j + 0.5) / CELLS;
            float x0 = face_x(ps, (double)i / CELLS), x1 = face_x(ps, (double)(i + 1) / CELLS);
            float y0 = face_y(ps, (double)(j + 1) / CELLS), y1 = face_y(ps, (double)j / CELLS);
            fe_draw_rect(app->ui, fe_rect_make(x0, y0, x1 - x0 + 0.5f, y1 - y0 + 0.5f), blend(t, fx, fy, 0.55f));
        }
    float xy[2 * 65];
    for (int k = 0; k <= 64; k++) {
        double a = 6.283185307179586 * k / 64;
        xy[2 * k] = face_x(ps, 0.5 + 0.62 * cos(a));
        xy[2 * k + 1] = face_y(ps, 0.55 + 0.72 * sin(a));
    }
    fe_draw_polyline(app->ui, xy, 65, 2 * app->scale, fe_rgba(220, 220, 225, 255));
}

/* Split lines and their joint bands. */
static void draw_splits(fe_app *app, const fg_layout_tree *t, const fe_layout_geom *g) {
    struct fe_panels *ps = app->panels;
    float s = app->scale;
    for (size_t n = 0; n < t->node_count; n++) {
        const fg_layout_node *nd = &t->nodes[n];
        if (nd->kind == FG_LAYOUT_LEAF) continue;
        int y = nd->kind == FG_LAYOUT_SPLIT_Y, hot = (int)n == ps->drag_split;
        fe_color line = hot ? fe_rgba(255, 255, 255, 255) : fe_rgba(240, 240, 240, 220);
        fe_color edge = fe_rgba(240, 240, 240, 130);
        double lo = g[n].rect[!y][0], hi = g[n].rect[!y][1];
        double vals[3] = {nd->at, nd->at - nd->joint / 2.0, nd->at + nd->joint / 2.0};
        for (int k = 0; k < 3; k++) {
            float th = (k ? 1 : 2) * s;
            if (y)
                fe_draw_line(app->ui, face_x(ps, lo), face_y(ps, vals[k]), face_x(ps, hi), face_y(ps, vals[k]), th,
                             k ? edge : line);
            else
                fe_draw_line(app->ui, face_x(ps, vals[k]), face_y(ps, lo), face_x(ps, vals[k]), face_y(ps, hi), th,
                             k ? edge : line);
        }
    }
    int px = fe_ui_font_px(app->ui);
    for (size_t n = 0; n < t->node_count; n++) {
        const fg_layout_node *nd = &t->nodes[n];
        if (nd->kind != FG_LAYOUT_LEAF) continue;
        const char *name = t->region_names[nd->region];
        double cx = (g[n].core[0][0] + g[n].core[0][1]) / 2, cy = (g[n].core[1][0] + g[n].core[1][1]) / 2;
        float w = fe_text_width(app->ui, px, name);
        int sel = strcmp(name, ps->region) == 0;
        fe_rect box = fe_rect_make(face_x(ps, cx) - w / 2 - 4 * s, face_y(ps, cy) - px * 0.7f, w + 8 * s, px * 1.4f);
        fe_draw_rounded_rect(app->ui, box, 3 * s, sel ? fe_rgba(255, 255, 255, 230) : fe_rgba(20, 20, 24, 170));
        fe_draw_text(app->ui, box.x + 4 * s, box.y + px * 0.2f, px, name,
                     sel ? fe_rgba(20, 20, 24, 255) : fe_rgba(240, 240, 240, 255));
    }
}

/* The split a press at (mx, my) grabs: its line (*joint 0) or a band edge
 * (*joint 1); -1 for none. */
static int split_at(const fe_app *app, const fg_layout_tree *t, const fe_layout_geom *g, float mx, float my,
                    int *joint) {
    const struct fe_panels *ps = app->panels;
    float reach = 5 * app->scale, best = reach;
    int found = -1;
    double fx = to_fx(ps, mx), fy = to_fy(ps, my);
    for (size_t n = 0; n < t->node_count; n++) {
        const fg_layout_node *nd = &t->nodes[n];
        if (nd->kind == FG_LAYOUT_LEAF) continue;
        int y = nd->kind == FG_LAYOUT_SPLIT_Y;
        double along = y ? fx : fy;
        if (along < g[n].rect[!y][0] || along > g[n].rect[!y][1]) continue;
        double vals[3] = {nd->at, nd->at - nd->joint / 2.0, nd->at + nd->joint / 2.0};
        for (int k = 0; k < 3; k++) {
            float d = y ? fabsf(face_y(ps, vals[k]) - my) : fabsf(face_x(ps, vals[k]) - mx);
            /* The line wins over an edge as near as it. */
            if (d < best || (k == 0 && d <= best)) best = d, found = (int)n, *joint = k != 0;
        }
    }
    return found;
}

static void report(fe_app *app, int rc, const char *why) {
    if (rc) fe_app_status(app, 4, "%s", why);
}

static void face_input(fe_app *app, const char *mixer, const fg_layout_tree *t, const fe_layout_geom *g) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    char why[256] = "";
    unsigned f = fe_ui_panel_item(ui, fe_ui_id(ui, "layout_face"), ps->face);
    float mx, my;
    fe_ui_mouse(ui, &mx, &my);
    if ((f & FE_UI_PRESSED) && fe_ui_mouse_pressed(ui, FE_MOUSE_LEFT)) {
        int joint = 0, n = split_at(app, t, g, mx, my, &joint);
        if (n >= 0) {
            ps->drag_split = n, ps->drag_joint = joint;
            snprintf(ps->layout_node, sizeof ps->layout_node, "%s", mixer);
            fe_history_begin(app->history, app->doc, joint ? "Change joint" : "Move split");
        } else {
            float w[FG_LAYOUT_MAX_REGIONS] = {0};
            double fx = to_fx(ps, mx), fy = to_fy(ps, my);
            fg_layout_weights(t, fx < 0 ? 0 : fx > 1 ? 1 : fx, fy < 0 ? 0 : fy > 1 ? 1 : fy, w);
            size_t best = 0;
            for (size_t r = 1; r < t->region_count; r++)
                if (w[r] > w[best]) best = r;
            snprintf(ps->region, sizeof ps->region, "%s", t->region_names[best]);
        }
    }
    if (ps->drag_split >= 0) {
        if (fe_ui_mouse_down(ui, FE_MOUSE_LEFT) && (size_t)ps->drag_split < t->node_count) {
            const fg_layout_node *nd = &t->nodes[ps->drag_split];
            double c = nd->kind == FG_LAYOUT_SPLIT_Y ? to_fy(ps, my) : to_fx(ps, mx);
            int rc = ps->drag_joint ? fe_layout_doc_set_joint(app->doc, mixer, ps->drag_split, 2 * fabs(c - nd->at),
                                                              why, sizeof why)
                                    : fe_layout_doc_set_at(app->doc, mixer, ps->drag_split, c, why, sizeof why);
            report(app, rc, why);
        } else {
            fe_history_end(app->history, app->doc);
            ps->drag_split = -1;
        }
    }
}

/* The leaf beside `region` under one split, or NULL. */
static const char *sibling_leaf(const fg_layout_tree *t, const char *region) {
    for (size_t n = 0; n < t->node_count; n++) {
        const fg_layout_node *nd = &t->nodes[n];
        if (nd->kind == FG_LAYOUT_LEAF) continue;
        const fg_layout_node *a = &t->nodes[nd->a], *b = &t->nodes[nd->b];
        if (a->kind != FG_LAYOUT_LEAF || b->kind != FG_LAYOUT_LEAF) continue;
        if (strcmp(t->region_names[a->region], region) == 0) return t->region_names[b->region];
        if (strcmp(t->region_names[b->region], region) == 0) return t->region_names[a->region];
    }
    return NULL;
}

static void buttons(fe_app *app, const char *mixer, const fg_layout_tree *t) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    char why[256] = "", name[FG_LAYOUT_NAME_MAX];
    fe_ui_width w3[3] = {fe_ui_fill(), fe_ui_fill(), fe_ui_fill()};
    fe_ui_row(ui, 3, w3, 0);
    int have = fg_layout_region(t, ps->region) >= 0;
    for (int axis = 0; axis < 2; axis++) {
        if (fe_ui_button(ui, axis ? "Split Y" : "Split X")) {
            if (!have) {
                fe_app_status(app, 4, "Click a region on the face first, then split it.");
            } else {
                fe_history_begin(app->history, app->doc, "Split region");
                int rc = fe_layout_doc_split(app->doc, mixer, ps->region, axis, name, why, sizeof why);
                fe_history_end(app->history, app->doc);
                report(app, rc, why);
                if (rc == 0) snprintf(ps->region, sizeof ps->region, "%s", name);
            }
        }
        if (axis) ps->split_y_button = fe_ui_last_rect(ui);
        else ps->split_x_button = fe_ui_last_rect(ui);
        fe_ui_tooltip(ui, axis ? "Split the selected region into a lower and an upper part."
                               : "Split the selected region into a right and a left part.");
    }
    if (fe_ui_button(ui, "Merge")) {
        const char *other = have ? sibling_leaf(t, ps->region) : NULL;
        if (!other) {
            fe_app_status(app, 4,
                          have ? "Region %s has no single region beside it to merge with."
                               : "Click a region on the face first, then merge it.",
                          ps->region);
        } else {
            char drop[FG_LAYOUT_NAME_MAX];
            snprintf(drop, sizeof drop, "%s", other);
            fe_history_begin(app->history, app->doc, "Merge regions");
            report(app, fe_layout_doc_merge(app->doc, mixer, ps->region, drop, why, sizeof why), why);
            fe_history_end(app->history, app->doc);
        }
    }
    ps->merge_button = fe_ui_last_rect(ui);
    fe_ui_tooltip(ui, "Merge the selected region with the region beside it (the two sides of one split).");
}

static void emotions(fe_app *app, const char *mixer, const fg_layout_tree *t) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    const fg_node_type *st = fg_registry_find(app->reg, "fg.expression.sampler/1", NULL);
    const char *labels[17] = {"(none)"};
    int n = 1;
    for (size_t i = 0; st && i < st->desc->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(st->desc, i);
        if (strcmp(p->id, "emotion") == 0 && p->enum_labels)
            for (size_t k = 0; p->enum_labels[k] && n < 17; k++) labels[n++] = p->enum_labels[k];
    }
    ps->emotion_count = 0;
    fe_ui_width w2[2] = {fe_ui_frac(0.4f), fe_ui_fill()};
    for (size_t r = 0; r < t->region_count; r++) {
        const char *region = t->region_names[r];
        fe_ui_row(ui, 2, w2, 0);
        fe_rect cell = fe_ui_next_cell(ui);
        fe_draw_rect(ui, fe_rect_make(cell.x, cell.y + cell.h * 0.25f, cell.h * 0.5f, cell.h * 0.5f),
                     region_colors[r % NCOLORS]);
        fe_draw_text(ui, cell.x + cell.h * 0.7f, cell.y + (cell.h - fe_text_height(ui, fe_ui_font_px(ui))) / 2,
                     fe_ui_font_px(ui), region, fe_rgba(220, 222, 228, 255));
        const char *current = fe_layout_region_emotion(app->doc, mixer, region);
        int index = 0;
        for (int k = 1; k < n; k++)
            if (current && strcmp(current, labels[k]) == 0) index = k;
        char id[64];
        snprintf(id, sizeof id, "##emotion_%s", region);
        if (fe_ui_dropdown(ui, id, &index, labels, n) && index > 0) {
            char why[256] = "";
            fe_history_begin(app->history, app->doc, "Region emotion");
            report(app, fe_layout_set_emotion(app->doc, mixer, region, labels[index], why, sizeof why), why);
            fe_history_end(app->history, app->doc);
        }
        fe_ui_tooltip(ui, "The emotion of this region: sets its sampler, or adds a sampler -> intensity curve chain.");
        snprintf(ps->emotion_region[ps->emotion_count], FG_LAYOUT_NAME_MAX, "%s", region);
        ps->emotion_box[ps->emotion_count++] = fe_ui_last_rect(ui);
    }
}

static void presets(fe_app *app, const char *mixer) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = app->panels;
    fe_ui_width w3[3] = {fe_ui_fill(), fe_ui_fill(), fe_ui_fill()};
    fe_ui_row(ui, 3, w3, 0);
    for (int i = 0; fg_layout_presets[i] && i < 6; i++) {
        char label[64];
        snprintf(label, sizeof label, "%s##preset%d", preset_labels[i], i);
        if (fe_ui_button(ui, label)) {
            char why[256] = "";
            fe_history_begin(app->history, app->doc, "Layout preset");
            report(app, fe_layout_doc_apply_preset(app->doc, mixer, fg_layout_presets[i], why, sizeof why), why);
            fe_history_end(app->history, app->doc);
        }
        ps->preset_buttons[i] = fe_ui_last_rect(ui);
        fe_ui_tooltip(ui, fg_layout_presets[i]);
    }
}

void fe_layout_panel(fe_app *app, fe_rect r) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = fe_panels_get(app);
    const char *mixer = app->selection ? fe_selection_active(app->selection) : NULL;
    fe_ui_panel_begin(ui, "layout_panel", r, 0);
    fe_ui_heading(ui, "Region layout");
    char why[256] = "";
    cJSON *lay = ps && mixer ? fe_layout_doc_get(app->doc, mixer, why, sizeof why) : NULL;
    fg_layout_tree t;
    if (!lay || fe_layout_read(lay, &t, why, sizeof why)) {
        fe_ui_label_dim(ui, why[0] ? why : "Select a region mixer node.");
        cJSON_Delete(lay);
        if (ps && ps->drag_split >= 0) { /* the node went away mid-drag */
            fe_history_end(app->history, app->doc);
            ps->drag_split = -1;
        }
        if (ps) ps->face = fe_rect_make(0, 0, 0, 0);
        fe_ui_panel_end(ui);
        return;
    }
    cJSON_Delete(lay);
    fe_ui_push_id(ui, mixer);
    presets(app, mixer);
    fe_ui_width w = fe_ui_fill();
    /* The face takes what the buttons and one emotion row per region leave. */
    fe_ui_style *st = fe_ui_style_get(ui);
    fe_rect last = fe_ui_last_rect(ui);
    float row = st->item_height + st->spacing;
    float room = (r.y + r.h - last.y - last.h) / app->scale - row * (float)(t.region_count + 1) - 3 * st->padding;
    float side = fmaxf(80, fminf(fminf(r.w / app->scale - 24, 300), room));
    fe_ui_row(ui, 1, &w, side);
    fe_rect cell = fe_ui_next_cell(ui);
    float px_side = fminf(cell.w, cell.h);
    ps->face = fe_rect_make(cell.x + (cell.w - px_side) / 2, cell.y, px_side, px_side);
    fe_layout_geom g[FG_LAYOUT_MAX_NODES];
    fe_layout_geometry(&t, g);
    face_input(app, mixer, &t, g);
    /* Draw what the input left in the document. */
    lay = fe_layout_doc_get(app->doc, mixer, why, sizeof why);
    if (lay && fe_layout_read(lay, &t, why, sizeof why) == 0) fe_layout_geometry(&t, g);
    char *lay_text = lay ? cJSON_PrintUnformatted(lay) : NULL;
    cJSON_Delete(lay);
    fe_draw_rect(ui, ps->face, fe_rgba(22, 23, 28, 255));
    fe_draw_push_clip(ui, ps->face);
    if (!lay_text || draw_head(app, &t, lay_text)) draw_regions_outline(app, &t);
    free(lay_text);
    draw_splits(app, &t, g);
    fe_draw_pop_clip(ui);
    fe_ui_tooltip(ui, "Click a region to select it; drag a split line to move it, a band edge to change its joint.");
    buttons(app, mixer, &t);
    emotions(app, mixer, &t);
    fe_ui_pop_id(ui);
    fe_ui_panel_end(ui);
}
