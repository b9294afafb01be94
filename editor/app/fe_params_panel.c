#define _POSIX_C_SOURCE 200809L
#include "fe_params_panel.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fe_history.h"
#include "fg_graph.h"
#include "fg_raster.h"
#include "fe_selection.h"
#include "fe_ui.h"

struct fe_panels *fe_panels_get(fe_app *app) {
    if (!app->panels) {
        app->panels = calloc(1, sizeof *app->panels);
        if (app->panels) {
            app->panels->drag_key = app->panels->selected_key = -1;
            app->panels->drag_split = -1;
            app->panels->completion_param = -1;
        }
    }
    return app->panels;
}

void fe_panels_free(struct fe_panels *p) {
    if (!p) return;
    fg_raster_destroy(p->raster);
    fe_image_free(p->head_image);
    free(p->head_layout);
    free(p);
}

static int cmp_names(const void *a, const void *b) { return strcmp((const char *)a, (const char *)b); }

size_t fe_params_path_complete(const char *base_dir, const char *typed, char (*out)[256], size_t max) {
    const char *slash = strrchr(typed, '/');
    char folder[1024], dir_part[512];
    const char *prefix = slash ? slash + 1 : typed;
    snprintf(dir_part, sizeof dir_part, "%.*s", slash ? (int)(slash - typed + 1) : 0, typed);
    if (typed[0] == '/') snprintf(folder, sizeof folder, "%s", dir_part[0] ? dir_part : "/");
    else snprintf(folder, sizeof folder, "%s/%s", base_dir && base_dir[0] ? base_dir : ".", dir_part);
    DIR *d = opendir(folder);
    if (!d) return 0;
    size_t n = 0, plen = strlen(prefix);
    struct dirent *e;
    while (n < max && (e = readdir(d))) {
        if (e->d_name[0] == '.' && prefix[0] != '.') continue; /* hidden unless asked for */
        if (strncmp(e->d_name, prefix, plen) != 0) continue;
        char full[1400];
        struct stat st;
        snprintf(full, sizeof full, "%s/%s", folder, e->d_name);
        int is_dir = stat(full, &st) == 0 && S_ISDIR(st.st_mode);
        int w = snprintf(out[n], 256, "%s%s%s", dir_part, e->d_name, is_dir ? "/" : "");
        if (w > 0 && w < 256) n++;
    }
    closedir(d);
    qsort(out, n, sizeof out[0], cmp_names);
    return n;
}

int fe_params_panel_control(const fe_app *app, const char *id, float *x, float *y, float *x0, float *x1) {
    const struct fe_panels *ps = app->panels;
    const char *node = ps ? fe_selection_active(app->selection) : NULL;
    const fg_node_type *type = node ? fe_doc_node_type(app->doc, node) : NULL;
    for (size_t i = 0; type && i < type->desc->param_count && i < FE_PANEL_MAX_PARAMS; i++) {
        fe_rect r = ps->param_box[i];
        if (strcmp(fg_desc_param(type->desc, i)->id, id) || r.w <= 0) continue;
        *x = (r.x + r.w / 2) / app->scale;
        *y = (r.y + r.h / 2) / app->scale;
        if (x0) *x0 = r.x / app->scale;
        if (x1) *x1 = (r.x + r.w) / app->scale;
        return 0;
    }
    return -1;
}

/* The param's current value: the node's, or the descriptor's default. */
static cJSON *param_value(const fe_doc *doc, const char *node, const fg_param_desc *p) {
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, node), p->id);
    return v ? cJSON_Duplicate(v, 1) : cJSON_Parse(p->default_json ? p->default_json : "null");
}

/* One undo step around one change. */
static void set_param_step(fe_app *app, const char *node, const fg_param_desc *p, cJSON *value) {
    char label[128];
    snprintf(label, sizeof label, "Set %s.%s", node, p->id);
    fe_history_begin(app->history, app->doc, label);
    if (fe_doc_set_param(app->doc, node, p->id, value)) fe_app_status(app, 4, "%s: could not set %s", node, p->id);
    fe_history_end(app->history, app->doc);
}

static void tooltip_for(fe_ui *ui, const fg_param_desc *p) {
    char tip[1024];
    int n = snprintf(tip, sizeof tip, "%s", p->doc ? p->doc : p->id);
    if ((p->type == FG_PARAM_INT || p->type == FG_PARAM_FLOAT) && p->min <= p->max && n > 0 && (size_t)n < sizeof tip)
        snprintf(tip + n, sizeof tip - (size_t)n, "\nRange %g to %g%s%s.", p->min, p->max, p->unit ? " " : "",
                 p->unit ? p->unit : "");
    fe_ui_tooltip(ui, tip);
}

/* Slider when the range is a sensible width, else a number field. */
static void number_widget(fe_app *app, const char *node, const fg_param_desc *p, const char *label) {
    struct fe_panels *ps = app->panels;
    cJSON *v = param_value(app->doc, node, p);
    double value = cJSON_IsNumber(v) ? v->valuedouble : 0;
    cJSON_Delete(v);
    int is_int = p->type == FG_PARAM_INT;
    int ranged = p->min <= p->max && p->max - p->min <= 1e4;
    unsigned f =
        ranged ? fe_ui_slider(app->ui, label, &value, p->min, p->max, is_int ? "%.0f" : "%.3g")
               : fe_ui_number(app->ui, label, &value, p->min, p->max, is_int ? 1 : 0.01, is_int ? "%.0f" : "%.4g");
    tooltip_for(app->ui, p);
    if (f & FE_UI_BEGAN) {
        char step[128];
        snprintf(step, sizeof step, "Set %s.%s", node, p->id);
        fe_history_begin(app->history, app->doc, step);
        ps->slider_gesture++;
    }
    if (f & FE_UI_CHANGED) {
        if (is_int) value = round(value);
        if (fe_doc_set_param(app->doc, node, p->id, cJSON_CreateNumber(value)))
            fe_app_status(app, 4, "%s: could not set %s", node, p->id);
    }
    if ((f & FE_UI_ENDED) && ps->slider_gesture > 0) {
        fe_history_end(app->history, app->doc);
        ps->slider_gesture--;
    }
}

static void enum_widget(fe_app *app, const char *node, const fg_param_desc *p, const char *label) {
    int n = 0;
    while (p->enum_labels && p->enum_labels[n]) n++;
    cJSON *v = param_value(app->doc, node, p);
    int index = -1;
    for (int i = 0; i < n; i++)
        if (cJSON_IsString(v) && strcmp(v->valuestring, p->enum_labels[i]) == 0) index = i;
    cJSON_Delete(v);
    if (fe_ui_dropdown(app->ui, label, &index, p->enum_labels, n))
        set_param_step(app, node, p, cJSON_CreateString(p->enum_labels[index]));
    tooltip_for(app->ui, p);
}

static void bool_widget(fe_app *app, const char *node, const fg_param_desc *p, const char *label) {
    cJSON *v = param_value(app->doc, node, p);
    bool on = cJSON_IsTrue(v);
    cJSON_Delete(v);
    if (fe_ui_checkbox(app->ui, label, &on)) set_param_step(app, node, p, cJSON_CreateBool(on));
    tooltip_for(app->ui, p);
}

/* Text and paths: typed into a buffer, set on Enter or when the field
 * loses the focus (one step); paths list the typed folder's files. */
static void text_widget(fe_app *app, const char *node, size_t index, const fg_param_desc *p, const char *label) {
    struct fe_panels *ps = app->panels;
    char *buf = ps->text[index];
    fe_id id = fe_ui_id(app->ui, label);
    int focused = fe_ui_focus_id(app->ui) == id;
    if (!focused) {
        cJSON *v = param_value(app->doc, node, p);
        snprintf(buf, FE_PANEL_TEXT_MAX, "%s", cJSON_IsString(v) ? v->valuestring : "");
        cJSON_Delete(v);
    }
    unsigned f = fe_ui_text_field(app->ui, label, buf, FE_PANEL_TEXT_MAX);
    tooltip_for(app->ui, p);
    int is_path = p->type == FG_PARAM_PATH || p->type == FG_PARAM_OUTPUT;
    if (is_path && (f & (FE_UI_CHANGED | FE_UI_BEGAN))) {
        ps->completion_count =
            fe_params_path_complete(fe_doc_dir(app->doc), buf, ps->completions, FE_PANEL_COMPLETIONS);
        ps->completion_param = (int)index;
    }
    if (f & (FE_UI_SUBMIT | FE_UI_ENDED)) {
        cJSON *v = param_value(app->doc, node, p);
        int same = cJSON_IsString(v) && strcmp(v->valuestring, buf) == 0;
        cJSON_Delete(v);
        if (!same) set_param_step(app, node, p, cJSON_CreateString(buf));
    }
    if (is_path && ps->completion_param == (int)index && (focused || (f & FE_UI_BEGAN))) {
        for (size_t i = 0; i < ps->completion_count; i++) {
            char item[300];
            snprintf(item, sizeof item, "%s##complete%zu", ps->completions[i], i);
            if (fe_ui_button(app->ui, item)) {
                snprintf(buf, FE_PANEL_TEXT_MAX, "%s", ps->completions[i]);
                set_param_step(app, node, p, cJSON_CreateString(buf));
                ps->completion_count =
                    fe_params_path_complete(fe_doc_dir(app->doc), buf, ps->completions, FE_PANEL_COMPLETIONS);
            }
        }
    }
}

/* A list of numbers, typed as JSON ("[1, 2.5]"): set on Enter or when the
 * field loses the focus, if the framework's own check takes it; otherwise
 * the status line says why and the value stays. */
static void list_widget(fe_app *app, const char *node, size_t index, const fg_param_desc *p, const char *label) {
    char *buf = app->panels->text[index];
    int focused = fe_ui_focus_id(app->ui) == fe_ui_id(app->ui, label);
    cJSON *v = param_value(app->doc, node, p);
    char *now = v ? cJSON_PrintUnformatted(v) : NULL;
    cJSON_Delete(v);
    if (!focused) snprintf(buf, FE_PANEL_TEXT_MAX, "%s", now ? now : "[]");
    unsigned f = fe_ui_text_field(app->ui, label, buf, FE_PANEL_TEXT_MAX);
    tooltip_for(app->ui, p);
    if ((f & (FE_UI_SUBMIT | FE_UI_ENDED)) && (!now || strcmp(now, buf) != 0)) {
        cJSON *typed = cJSON_Parse(buf);
        fg_param_value parsed;
        char *owned = NULL, *why = NULL;
        if (typed && fg_param_parse(p, typed, buf, "", "", 1, &parsed, &owned, &why) == 0) {
            set_param_step(app, node, p, typed);
            typed = NULL;
        } else {
            fe_app_status(app, 4, "%s.%s: %s", node, p->id, why ? why : "expected a JSON list such as [1, 2.5]");
        }
        cJSON_Delete(typed);
        free(owned);
        free(why);
    }
    cJSON_free(now);
}

static void json_summary(fe_app *app, const char *node, const fg_param_desc *p, const char *label) {
    cJSON *v = param_value(app->doc, node, p);
    char *text = v ? cJSON_PrintUnformatted(v) : NULL;
    cJSON_Delete(v);
    char line[160];
    snprintf(line, sizeof line, "%s: %.100s%s", label, text ? text : "", text && strlen(text) > 100 ? "…" : "");
    free(text);
    fe_ui_label(app->ui, line);
    tooltip_for(app->ui, p);
    fe_ui_label_dim(app->ui, p->type == FG_PARAM_CURVE ? "Edit it in the intensity curve panel below."
                                                       : "Edit it in the region layout panel below.");
}

/* A drag in the curve or layout panel whose node stopped being shown
 * (deleted, undone away, another node made active) never sees its
 * release there: close its undo step here, where a panel is always drawn. */
static void end_orphan_drags(fe_app *app, struct fe_panels *ps, const char *active) {
    if (ps->drag_key >= 0 && (!active || strcmp(active, ps->curve_node) || !fe_doc_has_node(app->doc, active))) {
        fe_history_end(app->history, app->doc);
        ps->drag_key = -1;
    }
    if (ps->drag_split >= 0 && (!active || strcmp(active, ps->layout_node) || !fe_doc_has_node(app->doc, active))) {
        fe_history_end(app->history, app->doc);
        ps->drag_split = -1;
    }
    if (ps->slider_gesture > 0 && (!active || strcmp(active, ps->node) || !fe_doc_has_node(app->doc, active))) {
        while (ps->slider_gesture > 0) {
            fe_history_end(app->history, app->doc);
            ps->slider_gesture--;
        }
    }
}

void fe_params_panel(fe_app *app, fe_rect r) {
    fe_ui *ui = app->ui;
    struct fe_panels *ps = fe_panels_get(app);
    if (ps) end_orphan_drags(app, ps, app->selection ? fe_selection_active(app->selection) : NULL);
    fe_ui_panel_begin(ui, "params_panel", r, 0);
    if (ps) memset(ps->param_box, 0, sizeof ps->param_box);
    const char *node = app->selection ? fe_selection_active(app->selection) : NULL;
    if (!ps || !node || !fe_doc_has_node(app->doc, node)) {
        fe_ui_heading(ui, "Params");
        fe_ui_label_dim(ui, "Select a node to edit its params.");
        fe_ui_panel_end(ui);
        return;
    }
    if (strcmp(ps->node, node) != 0) {
        snprintf(ps->node, sizeof ps->node, "%s", node);
        ps->completion_count = 0;
        ps->completion_param = -1;
    }
    const fg_node_type *type = fe_doc_node_type(app->doc, node);
    char heading[200];
    snprintf(heading, sizeof heading, "%s  (%s)", node, fe_doc_node_type_id(app->doc, node));
    fe_ui_heading(ui, heading);
    if (!type) {
        fe_ui_label(ui, fe_doc_node_missing(app->doc, node));
        fe_ui_label_dim(ui, "Its params are kept as they are.");
        fe_ui_panel_end(ui);
        return;
    }
    if (type->desc->doc) {
        fe_ui_label_dim(ui, type->desc->name ? type->desc->name : type->full_id);
        fe_ui_tooltip(ui, type->desc->doc);
    }
    fe_ui_push_id(ui, node);
    size_t count = type->desc->param_count < FE_PANEL_MAX_PARAMS ? type->desc->param_count : FE_PANEL_MAX_PARAMS;
    for (size_t i = 0; i < count; i++) {
        const fg_param_desc *p = fg_desc_param(type->desc, i);
        char label[96];
        snprintf(label, sizeof label, p->unit ? "%s (%s)" : "%s", p->id, p->unit);
        fe_ui_width w = fe_ui_fill();
        fe_ui_row(ui, 1, &w, 0);
        switch (p->type) {
        case FG_PARAM_INT:
        case FG_PARAM_FLOAT: number_widget(app, node, p, label); break;
        case FG_PARAM_ENUM: enum_widget(app, node, p, label); break;
        case FG_PARAM_BOOL: bool_widget(app, node, p, label); break;
        case FG_PARAM_STRING:
        case FG_PARAM_PATH:
        case FG_PARAM_OUTPUT: text_widget(app, node, i, p, label); break;
        case FG_PARAM_LIST: list_widget(app, node, i, p, label); break;
        default: json_summary(app, node, p, label); break;
        }
        ps->param_box[i] = fe_ui_last_rect(ui);
    }
    fe_ui_pop_id(ui);
    fe_ui_panel_end(ui);
}
