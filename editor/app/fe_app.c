/* fe_app.c — the editor's window and its loop: layout, event routing,
 * evaluation, autosave, the status line. */
#include "fe_app.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_errors_panel.h"
#include "fe_files.h"
#include "fe_help.h"
#include "fe_history.h"
#include "fe_keys.h"
#include "fe_minimap.h"
#include "fe_palette.h"
#include "fe_recovery.h"
#include "fe_selection.h"
#include "fe_ui.h"
#include "fe_eval.h"
#include "fe_preview.h"
#include "fe_params_panel.h"
#include "fe_curve_panel.h"
#include "fe_layout_panel.h"

typedef struct options {
    int width, height, hidden, no_eval;
    float ui_scale;
    const char *graph;
} options;

static int parse_size(const char *s, int *w, int *h) {
    char tail;
    return sscanf(s, "%dx%d%c", w, h, &tail) == 2 && *w >= 320 && *h >= 240 && *w <= 16384 && *h <= 16384;
}

static const char usage[] = "usage: facegraph-editor [--size WxH] [--ui-scale S] [--no-eval] [--hidden] [GRAPH]";

static int parse_options(int argc, char **argv, options *o, char *err, size_t err_size) {
    *o = (options){1280, 720, 0, 0, 0, NULL};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--size") && i + 1 < argc) {
            if (!parse_size(argv[++i], &o->width, &o->height)) {
                snprintf(err, err_size, "--size: expected WxH (320x240 to 16384x16384), got \"%s\"", argv[i]);
                return -1;
            }
        } else if (!strcmp(a, "--ui-scale") && i + 1 < argc) {
            char *end;
            o->ui_scale = strtof(argv[++i], &end);
            if (*end || !(o->ui_scale >= 0.5f && o->ui_scale <= 4)) {
                snprintf(err, err_size, "--ui-scale: expected a number from 0.5 to 4, got \"%s\"", argv[i]);
                return -1;
            }
        } else if (!strcmp(a, "--hidden")) {
            o->hidden = 1;
        } else if (!strcmp(a, "--no-eval")) {
            o->no_eval = 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            snprintf(err, err_size, "%s", usage);
            return -1;
        } else if (a[0] == '-' && a[1]) {
            snprintf(err, err_size, "unknown option \"%s\" (%s)", a, usage);
            return -1;
        } else if (o->graph) {
            snprintf(err, err_size, "one graph file at a time (got \"%s\" and \"%s\")", o->graph, a);
            return -1;
        } else {
            o->graph = a;
        }
    }
    return 0;
}

/* ---- layout ---------------------------------------------------------- */

typedef struct layout {
    fe_rect canvas, errors, status, preview, params, lower;
} layout;

static int side_is_curve_or_layout(const fe_app *app, const char *prefix) {
    const char *id = fe_selection_active(app->selection);
    const char *type = id ? fe_doc_node_type_id(app->doc, id) : NULL;
    return type && !strncmp(type, prefix, strlen(prefix));
}

static layout compute_layout(const fe_app *app) {
    layout l;
    float s = app->scale, W = (float)app->width, H = (float)app->height;
    float status_h = 24 * s, side_w = 380 * s;
    if (side_w > W * 0.45f) side_w = W * 0.45f;
    float main_h = H - status_h, canvas_w = W - side_w;
    float errors_h = fe_errors_height(app);
    if (errors_h > main_h * 0.4f) errors_h = main_h * 0.4f;
    l.status = fe_rect_make(0, main_h, W, status_h);
    l.errors = fe_rect_make(0, main_h - errors_h, canvas_w, errors_h);
    l.canvas = fe_rect_make(0, 0, canvas_w, main_h - errors_h);
    float preview_h = side_w * 0.75f + 90 * s;
    if (preview_h > main_h * 0.5f) preview_h = main_h * 0.5f;
    l.preview = fe_rect_make(canvas_w, 0, side_w, preview_h);
    float rest = main_h - preview_h;
    int split = side_is_curve_or_layout(app, "fg.intensity.curve") || side_is_curve_or_layout(app, "fg.face.mixer");
    /* The curve and layout editors need room more than the param list. */
    float params_h = split ? rest * 0.35f : rest;
    l.params = fe_rect_make(canvas_w, preview_h, side_w, params_h);
    l.lower = fe_rect_make(canvas_w, preview_h + params_h, side_w, rest - params_h);
    return l;
}

static void apply_layout(fe_app *app, const layout *l) {
    app->view.screen = (fe_box){l->canvas.x, l->canvas.y, l->canvas.w, l->canvas.h};
}

static void measure(fe_app *app) {
    int ww, wh;
    SDL_GetWindowSize(app->window, &ww, &wh);
    SDL_GetRendererOutputSize(app->renderer, &app->width, &app->height);
    if (app->ui) fe_ui_update_scale(app->ui); /* keeps a --ui-scale */
    app->scale = app->ui ? fe_ui_scale(app->ui) : (ww > 0 ? (float)app->width / (float)ww : 1);
}

/* ---- life ------------------------------------------------------------ */

void fe_app_free(fe_app *app);

static int make_parts(fe_app *app, const options *o, char *err, size_t err_size) {
    Uint32 flags = SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI | (o->hidden ? SDL_WINDOW_HIDDEN : 0);
    app->window = SDL_CreateWindow("facegraph-editor", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, o->width,
                                   o->height, flags);
    if (app->window) app->renderer = SDL_CreateRenderer(app->window, -1, SDL_RENDERER_PRESENTVSYNC);
    if (app->window && !app->renderer) app->renderer = SDL_CreateRenderer(app->window, -1, 0);
    if (!app->renderer) {
        snprintf(err, err_size, "cannot open a window: %s", SDL_GetError());
        return -1;
    }
    app->ui = fe_ui_new(app->renderer, 0);
    if (!app->ui) {
        snprintf(err, err_size, "cannot start the widget layer: %s", SDL_GetError());
        return -1;
    }
    if (o->ui_scale > 0) fe_ui_set_scale(app->ui, o->ui_scale);
    else fe_ui_update_scale(app->ui);
    SDL_GetRendererOutputSize(app->renderer, &app->width, &app->height);
    app->scale = fe_ui_scale(app->ui);
    app->reg = fg_registry_new();
    app->history = fe_history_new(0);
    app->selection = fe_selection_new();
    app->canvas = fe_canvas_new();
    app->files = fe_files_new();
    app->recovery = fe_recovery_new(0);
    if (!app->reg || !app->history || !app->selection || !app->canvas || !app->files || !app->recovery) {
        snprintf(err, err_size, "out of memory");
        return -1;
    }
    /* The palette lists every type, so every plugin is loaded up front. */
    fg_registry_load_default(app->reg);
    app->palette = fe_palette_new(app->reg);
    app->doc = fe_doc_new(app->reg);
    if (!app->palette || !app->doc) {
        snprintf(err, err_size, "out of memory");
        return -1;
    }
    if (!o->no_eval) app->eval = fe_eval_new(app->reg, NULL);
    app->preview = fe_preview_new(0, 0);
    return 0;
}

fe_app *fe_app_new(int argc, char **argv, char *err, size_t err_size) {
    options o;
    if (parse_options(argc, argv, &o, err, err_size) != 0) return NULL;
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_EVENTS) != 0) {
        snprintf(err, err_size, "cannot start SDL video: %s", SDL_GetError());
        return NULL;
    }
    fe_app *app = calloc(1, sizeof *app);
    if (!app) {
        snprintf(err, err_size, "out of memory");
        SDL_Quit();
        return NULL;
    }
    app->show_minimap = 1;
    app->validated_revision = UINT64_MAX;
    app->submitted_revision = UINT64_MAX;
    if (make_parts(app, &o, err, err_size) != 0) {
        fe_app_free(app);
        return NULL;
    }
    layout l = compute_layout(app);
    apply_layout(app, &l);
    fe_view_init(&app->view, app->view.screen);
    app->view.zoom = app->scale;
    if (o.graph) {
        fe_files_open(app, o.graph, 1);
    } else {
        fe_files_update_title(app);
        fe_files_offer_recovery(app);
    }
    return app;
}

void fe_app_free(fe_app *app) {
    if (!app) return;
    fe_preview_free(app->preview);
    fe_eval_free(app->eval);
    fe_eval_result_release(app->result);
    free(app->active_node);
    fe_panels_free(app->panels); /* holds a texture: before the renderer goes */
    fe_palette_free(app->palette);
    fe_files_free(app->files);
    fe_canvas_free(app->canvas);
    fe_recovery_free(app->recovery);
    fe_selection_free(app->selection);
    fe_history_free(app->history);
    fe_doc_free(app->doc);
    fg_registry_free(app->reg);
    fg_diags_free(&app->errors);
    fg_diags_free(&app->open_errors);
    if (app->ui) fe_ui_free(app->ui);
    if (app->renderer) SDL_DestroyRenderer(app->renderer);
    if (app->window) SDL_DestroyWindow(app->window);
    free(app);
    SDL_Quit();
}

void fe_app_status(fe_app *app, double seconds, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(app->status, sizeof app->status, fmt, ap);
    va_end(ap);
    app->status_until = SDL_GetTicks() + (uint32_t)(seconds * 1000);
}

/* ---- events ---------------------------------------------------------- */

static int is_mouse(const SDL_Event *e) {
    return e->type == SDL_MOUSEMOTION || e->type == SDL_MOUSEBUTTONDOWN || e->type == SDL_MOUSEBUTTONUP ||
           e->type == SDL_MOUSEWHEEL;
}

static void mouse_event(fe_app *app, const SDL_Event *e, const layout *l) {
    if (fe_canvas_dragging(app)) {
        fe_canvas_event(app, e);
        return;
    }
    if (fe_minimap_event(app, e)) return;
    if (fe_errors_event(app, e, l->errors)) return;
    fe_canvas_event(app, e); /* checks itself that the mouse is on the canvas */
}

static void handle_event(fe_app *app, const SDL_Event *e, const layout *l) {
    fe_ui_event(app->ui, e);
    if (e->type == SDL_QUIT || (e->type == SDL_WINDOWEVENT && e->window.event == SDL_WINDOWEVENT_CLOSE)) {
        app->quit_requested = 1;
        fe_files_request(app, FE_ACT_QUIT, NULL);
        return;
    }
    if (e->type == SDL_WINDOWEVENT) {
        measure(app);
        return;
    }
    if (fe_files_modal_open(app)) {
        fe_files_modal_key(app, e);
        return;
    }
    if (fe_palette_event(app, e) || fe_files_event(app, e)) return;
    if (app->help_open && e->type == SDL_KEYDOWN) {
        if (e->key.keysym.sym == SDLK_ESCAPE || e->key.keysym.sym == SDLK_F1) app->help_open = 0;
        return;
    }
    if (is_mouse(e)) {
        mouse_event(app, e, l);
        return;
    }
    if (e->type == SDL_KEYDOWN || e->type == SDL_KEYUP) {
        /* A focused text field of a panel has the keys.  (Not the ui's
         * whole keyboard capture: it counts the question the app itself
         * just closed, which would eat the next shortcut.) */
        if (fe_ui_focus_id(app->ui) != 0 && !fe_canvas_dragging(app)) return;
        if (fe_canvas_event(app, e)) return;
        fe_keys_event(app, e);
    }
}

/* ---- evaluation and autosave ----------------------------------------- */

static void evaluate(fe_app *app) {
    if (!app->eval) return;
    uint64_t rev = fe_doc_graph_revision(app->doc);
    if (rev != app->submitted_revision) {
        char *text = fe_doc_text(app->doc);
        double playhead = 0;
        if (app->preview) playhead = fe_preview_playhead(app->preview);
        if (text && fe_eval_submit(app->eval, text, fe_doc_dir(app->doc), rev, playhead) == 0)
            app->submitted_revision = rev;
        free(text);
    }
    fe_eval_result *r = fe_eval_poll(app->eval);
    if (r) {
        fe_eval_result_release(app->result);
        app->result = r;
        if (app->preview) fe_preview_set_result(app->preview, r);
    }
}

static void autosave(fe_app *app) {
    fg_diags d = {0};
    if (fe_recovery_tick(app->recovery, app->doc, SDL_GetTicks64() / 1000.0, &d) < 0 && d.count)
        fe_app_status(app, 8, "autosave failed: %s", d.items[0].msg);
    fg_diags_free(&d);
}

/* ---- drawing --------------------------------------------------------- */

static void draw_status(fe_app *app, fe_rect r) {
    float s = app->scale;
    int px = (int)(fe_ui_font_px(app->ui) * 0.92f);
    fe_draw_rect(app->ui, r, fe_rgba(22, 23, 27, 255));
    fe_draw_line(app->ui, r.x, r.y, r.x + r.w, r.y, 1, fe_rgba(60, 62, 70, 255));
    float ty = r.y + (r.h - fe_text_height(app->ui, px)) / 2;
    const char *msg = app->status[0] && !SDL_TICKS_PASSED(SDL_GetTicks(), app->status_until)
                          ? app->status
                          : "F1: shortcuts   Tab: add a node   drag port to port: connect";
    char right[160];
    const char *eval = "";
    if (app->eval)
        eval = !app->result || app->result->revision != app->submitted_revision ? "   evaluating…"
               : app->result->ok                                                ? "   evaluated"
                                                                                : "   evaluation failed";
    snprintf(right, sizeof right, "%zu nodes   zoom %.0f%%%s%s", fe_doc_node_count(app->doc),
             100.0 * app->view.zoom / app->scale, fe_doc_modified(app->doc) ? "   modified" : "", eval);
    float rw = fe_text_width(app->ui, px, right);
    fe_draw_push_clip(app->ui, fe_rect_make(r.x, r.y, r.w - rw - 16 * s, r.h));
    fe_draw_text(app->ui, r.x + 8 * s, ty, px, msg, fe_rgba(210, 212, 218, 255));
    fe_draw_pop_clip(app->ui);
    fe_draw_text(app->ui, r.x + r.w - rw - 8 * s, ty, px, right, fe_rgba(150, 154, 162, 255));
}

static void draw_side(fe_app *app, const layout *l) {
    fe_preview_panel(app, l->preview);
    fe_params_panel(app, l->params);
    if (l->lower.h <= 0) return;
    if (side_is_curve_or_layout(app, "fg.intensity.curve")) {
        fe_curve_panel(app, l->lower);
    } else {
        fe_layout_panel(app, l->lower);
    }
}

static void draw(fe_app *app, const layout *l) {
    fe_ui_begin(app->ui, app->width, app->height);
    fe_canvas_draw(app);
    fe_minimap_draw(app);
    fe_errors_draw(app, l->errors);
    draw_side(app, l);
    draw_status(app, l->status);
    fe_palette_draw(app);
    fe_files_draw(app);
    fe_help_draw(app);
    fe_files_modal(app);
    fe_ui_end(app->ui);
}

void fe_app_draw(fe_app *app) {
    layout l = compute_layout(app);
    apply_layout(app, &l);
    draw(app, &l);
}

int fe_app_frame(fe_app *app) {
    if (app->done) return 0;
    layout l = compute_layout(app);
    apply_layout(app, &l);
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
        handle_event(app, &e, &l);
        if (app->done) return 0;
    }
    fe_errors_update(app);
    evaluate(app);
    autosave(app);
    fe_files_update_title(app);
    l = compute_layout(app);
    apply_layout(app, &l);
    draw(app, &l);
    SDL_RenderPresent(app->renderer);
    return !app->done;
}
