/* Scripted, with real mouse events: the layout panel turns a left/right
 * face into a three-way split by clicks (select a region, Split Y), picks
 * the new region's emotion from its dropdown, and all of it undoes and
 * redoes; the curve panel drags an intensity key, adds one by double-click
 * and removes it by right click.  Each asserts on the document; two
 * screenshots are written for a look. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fe_curve_edit.h"
#include "fe_curve_panel.h"
#include "fe_doc.h"
#include "fe_history.h"
#include "fe_layout_edit.h"
#include "fe_layout_panel.h"
#include "fe_params_panel.h"
#include "fe_selection.h"
#include "fe_test_driver.h"
#include "fe_ui_internal.h" /* the open dropdown list's rectangle */

static const char *const LR_GRAPH =
    "{\"facegraph\": 1, \"nodes\": {\n"
    "\"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hello there.\"}},\n"
    "\"head\": {\"type\": \"fg.head.default/1\"},\n"
    "\"left_happy\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},\n"
    "  \"params\": {\"emotion\": \"happy\", \"seed\": 1}},\n"
    "\"right_sad\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},\n"
    "  \"params\": {\"emotion\": \"sad\", \"seed\": 2}},\n"
    "\"left_curve\": {\"type\": \"fg.intensity.curve/1\", \"inputs\": {\"motion\": \"left_happy.motion\"},\n"
    "  \"params\": {\"curve\": {\"keys\": [[0, 0.5], [1, 1]], \"interp\": \"linear\"}}},\n"
    "\"right_curve\": {\"type\": \"fg.intensity.curve/1\", \"inputs\": {\"motion\": \"right_sad.motion\"}},\n"
    "\"mix\": {\"type\": \"fg.face.mixer/1\", \"inputs\": {\"mesh\": \"head.mesh\", \"left\": \"left_curve.motion\",\n"
    "  \"right\": \"right_curve.motion\"}, \"params\": {\"layout\": \"left_right\"}}}}\n";

static fe_vec2 control(fe_app *app, const char *what) {
    float x = 0, y = 0;
    if (fe_layout_panel_control(app, what, &x, &y)) {
        fprintf(stderr, "layout panel control %s not shown\n", what);
        fg_check_failures++;
    }
    return (fe_vec2){x, y};
}

static fe_vec2 face(fe_app *app, double fx, double fy) {
    float x = 0, y = 0;
    CHECK(fe_layout_panel_face_point(app, fx, fy, &x, &y) == 0);
    return (fe_vec2){x, y};
}

/* Open the dropdown at `at` and pick its item `index`. */
static void pick(fe_app *app, fe_vec2 at, int index) {
    fe_test_click(app, at, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 2);
    fe_ui_style *st = fe_ui_style_get(app->ui);
    fe_rect box = app->ui->prev_popup_rect;
    float ih = fe_ui_px(app->ui, st->item_height), sp = fe_ui_px(app->ui, st->spacing),
          pad = fe_ui_px(app->ui, st->padding);
    fe_vec2 item = {(box.x + box.w / 2) / app->scale,
                    (box.y + pad * 0.5f + (float)index * (ih + sp) + ih / 2) / app->scale};
    fe_test_click(app, item, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 1);
}

static void select_node(fe_app *app, const char *id) {
    fe_test_click(app, fe_test_node_title(app, id), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 2);
    CHECK(fe_selection_active(app->selection) && !strcmp(fe_selection_active(app->selection), id));
}

static void test_layout(fe_app *app, const char *work) {
    char *start = fe_doc_text(app->doc);
    size_t nodes = fe_doc_node_count(app->doc), steps0 = fe_history_undo_count(app->history);
    select_node(app, "mix");
    CHECK(fe_history_undo_count(app->history) == steps0);

    /* Click the left half (the subject's left: x near 1), then Split Y. */
    fe_test_click(app, face(app, 0.8, 0.5), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 1);
    CHECK(!strcmp(app->panels->region, "left"));
    fe_test_click(app, control(app, "split_y"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 2);
    cJSON *lay = fe_layout_doc_get(app->doc, "mix", NULL, 0);
    fg_layout_tree t;
    CHECK(lay && fe_layout_read(lay, &t, NULL, 0) == 0 && t.region_count == 3);
    cJSON_Delete(lay);
    CHECK(fg_layout_region(&t, "left_upper") >= 0);
    CHECK(!strcmp(app->panels->region, "left_upper"));
    CHECK(fe_doc_node_count(app->doc) == nodes + 2);
    CHECK(fe_doc_input_source(app->doc, "mix", "left_upper") &&
          !strcmp(fe_doc_input_source(app->doc, "mix", "left_upper"), "left_upper_curve.motion"));

    char png[4096];
    snprintf(png, sizeof png, "%s/layout_panel.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);

    /* The new region's emotion: "(none)", neutral, happy, sad, angry, ... */
    pick(app, control(app, "emotion:left_upper"), 4);
    const char *e = fe_layout_region_emotion(app->doc, "mix", "left_upper");
    CHECK(e && !strcmp(e, "angry"));
    e = fe_layout_region_emotion(app->doc, "mix", "left");
    CHECK(e && !strcmp(e, "happy"));
    CHECK(fe_history_undo_count(app->history) == steps0 + 2);

    /* Drag the root split line from x = 0.5 to 0.4: one more step. */
    fe_test_drag(app, face(app, 0.5, 0.3), face(app, 0.4, 0.3), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 1);
    lay = fe_layout_doc_get(app->doc, "mix", NULL, 0);
    const cJSON *at = cJSON_GetObjectItemCaseSensitive(lay, "at");
    CHECK(cJSON_IsNumber(at) && fabs(at->valuedouble - 0.4) < 0.01);
    cJSON_Delete(lay);
    CHECK(fe_history_undo_count(app->history) == steps0 + 3);
    char *end = fe_doc_text(app->doc);

    /* Undo all (Ctrl+Z over the canvas), redo all. */
    fe_test_move(app, (fe_vec2){20, 300});
    for (int i = 0; i < 3; i++) fe_test_key(app, SDLK_z, KMOD_CTRL);
    char *undone = fe_doc_text(app->doc);
    CHECK(!strcmp(undone, start));
    for (int i = 0; i < 3; i++) fe_test_key(app, SDLK_z, KMOD_CTRL | KMOD_SHIFT);
    /* The widgets read the modifiers from key events: let go of Ctrl+Shift,
     * or the next slider press would start a typed entry. */
    fe_test_key(app, SDLK_LCTRL, KMOD_NONE);
    CHECK(app->ui->mods == KMOD_NONE);
    char *redone = fe_doc_text(app->doc);
    CHECK(!strcmp(redone, end));
    free(start), free(end), free(undone), free(redone);
}

static void keys_of(fe_app *app, double *t, double *v, size_t *n) {
    cJSON *c = fe_curve_doc_get(app->doc, "left_curve", NULL, 0);
    *n = fe_curve_key_count(c);
    for (size_t i = 0; i < *n && i < 8; i++) fe_curve_key(c, i, &t[i], &v[i]);
    cJSON_Delete(c);
}

static void press(fe_app *app, fe_vec2 at, int down) {
    SDL_Event e = {0};
    e.button.type = down ? SDL_MOUSEBUTTONDOWN : SDL_MOUSEBUTTONUP;
    e.button.windowID = SDL_GetWindowID(app->window);
    e.button.button = SDL_BUTTON_LEFT;
    e.button.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.button.clicks = 1;
    e.button.x = (int)(at.x + 0.5f);
    e.button.y = (int)(at.y + 0.5f);
    SDL_PushEvent(&e);
    fe_app_frame(app);
}

/* The node goes away in the middle of a key drag: the drag's undo step
 * closes, and undoing it brings the node back. */
static void test_curve_vanishes(fe_app *app) {
    float kx, ky;
    fe_test_frames(app, 2); /* the list just closed lets go of the mouse */
    CHECK(fe_curve_panel_key_point(app, 1, &kx, &ky) == 0);
    fe_test_move(app, (fe_vec2){kx, ky});
    press(app, (fe_vec2){kx, ky}, 1);
    fe_test_move(app, (fe_vec2){kx + 10, ky - 10});
    CHECK(fe_history_in_gesture(app->history));
    const char *gone[] = {"left_curve"};
    CHECK(fe_doc_remove_nodes(app->doc, gone, 1) == 0);
    fe_test_move(app, (fe_vec2){kx + 20, ky - 20});
    CHECK(!fe_history_in_gesture(app->history));
    press(app, (fe_vec2){kx + 20, ky - 20}, 0);
    fe_test_frames(app, 1);
    CHECK(fe_history_undo(app->history, app->doc) == 0);
    CHECK(fe_doc_has_node(app->doc, "left_curve"));
}

static void test_curve(fe_app *app, const char *work) {
    select_node(app, "left_curve");
    size_t steps0 = fe_history_undo_count(app->history), n = 0;
    double t[8], v[8];
    float kx, ky, tx, ty;
    CHECK(fe_curve_panel_key_point(app, 1, &kx, &ky) == 0);
    CHECK(fe_curve_panel_point(app, 1.5, 0.5, &tx, &ty) == 0);
    fe_test_drag(app, (fe_vec2){kx, ky}, (fe_vec2){tx, ty}, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 1);
    keys_of(app, t, v, &n);
    CHECK(n == 2 && fabs(t[1] - 1.5) < 0.03 && fabs(v[1] - 0.5) < 0.03);
    CHECK(t[0] == 0 && v[0] == 0.5);
    CHECK(fe_history_undo_count(app->history) == steps0 + 1);

    /* Double-click adds a key, right click removes it. */
    CHECK(fe_curve_panel_point(app, 2.2, 1.5, &tx, &ty) == 0);
    fe_test_double_click(app, (fe_vec2){tx, ty});
    fe_test_frames(app, 1);
    keys_of(app, t, v, &n);
    CHECK(n == 3 && fabs(t[2] - 2.2) < 0.03 && fabs(v[2] - 1.5) < 0.03);
    char png[4096];
    snprintf(png, sizeof png, "%s/curve_panel.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);
    CHECK(fe_curve_panel_key_point(app, 2, &kx, &ky) == 0);
    fe_test_click(app, (fe_vec2){kx, ky}, SDL_BUTTON_RIGHT, KMOD_NONE);
    fe_test_frames(app, 1);
    keys_of(app, t, v, &n);
    CHECK(n == 2);
    CHECK(fe_history_undo_count(app->history) == steps0 + 3);

    /* keys -> pulse -> keys through the "form" dropdown, then the interp. */
    fe_rect kb = app->panels->kind_box;
    fe_vec2 form = {(kb.x + kb.w / 2) / app->scale, (kb.y + kb.h / 2) / app->scale};
    pick(app, form, 3);
    cJSON *c = fe_curve_doc_get(app->doc, "left_curve", NULL, 0);
    CHECK(fe_curve_kind(c, NULL, 0) == FG_CURVE_PULSE);
    cJSON_Delete(c);
    pick(app, form, 0);
    c = fe_curve_doc_get(app->doc, "left_curve", NULL, 0);
    CHECK(fe_curve_kind(c, NULL, 0) == FG_CURVE_KEYS && fe_curve_key_count(c) >= 2);
    cJSON_Delete(c);
    fe_rect ib = app->panels->interp_box;
    pick(app, (fe_vec2){(ib.x + ib.w / 2) / app->scale, (ib.y + ib.h / 2) / app->scale}, 2);
    c = fe_curve_doc_get(app->doc, "left_curve", NULL, 0);
    const cJSON *interp = cJSON_GetObjectItemCaseSensitive(c, "interp");
    CHECK(cJSON_IsString(interp) && !strcmp(interp->valuestring, "monotone"));
    cJSON_Delete(c);
    CHECK(fe_history_undo_count(app->history) == steps0 + 6);
    for (int i = 0; i < 3; i++) CHECK(fe_history_undo(app->history, app->doc) == 0);
    test_curve_vanishes(app);
}

/* A slider drag is one undo step; so is a dropdown pick. */
static void test_params(fe_app *app, const char *work) {
    select_node(app, "right_sad");
    char png[4096];
    snprintf(png, sizeof png, "%s/params_panel.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);
    size_t steps0 = fe_history_undo_count(app->history);
    float x, y, x0, x1;
    CHECK(fe_params_panel_control(app, "tolerance", &x, &y, &x0, &x1) == 0);
    fe_test_drag(app, (fe_vec2){x0 + 2, y}, (fe_vec2){x0 + (x1 - x0) * 0.25f, y}, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 1);
    const cJSON *tol = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(app->doc, "right_sad"), "tolerance");
    if (!cJSON_IsNumber(tol) || tol->valuedouble <= 15 || tol->valuedouble >= 35)
        fprintf(stderr, "tolerance %g after a drag over [%g, %g] at y %g\n",
                cJSON_IsNumber(tol) ? tol->valuedouble : -1.0, x0, x1, y);
    CHECK(cJSON_IsNumber(tol) && tol->valuedouble > 15 && tol->valuedouble < 35);
    CHECK(fe_history_undo_count(app->history) == steps0 + 1);
    /* emotion: neutral, happy, sad, angry, fear, ... */
    CHECK(fe_params_panel_control(app, "emotion", &x, &y, NULL, NULL) == 0);
    pick(app, (fe_vec2){x, y}, 4);
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(app->doc, "right_sad"), "emotion");
    CHECK(cJSON_IsString(e) && !strcmp(e->valuestring, "fear"));
    CHECK(fe_history_undo_count(app->history) == steps0 + 2);
}

/* Typed text is set on Enter, one step; a path field lists the typed folder. */
static void test_text(fe_app *app, const char *work) {
    select_node(app, "speech");
    size_t steps0 = fe_history_undo_count(app->history);
    float x, y;
    CHECK(fe_params_panel_control(app, "text", &x, &y, NULL, NULL) == 0);
    fe_test_click(app, (fe_vec2){x, y}, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_END, KMOD_NONE);
    fe_test_type(app, " Bye.");
    CHECK(fe_history_undo_count(app->history) == steps0); /* not while typing */
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    fe_test_frames(app, 1);
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(app->doc, "speech"), "text");
    CHECK(cJSON_IsString(t) && !strcmp(t->valuestring, "Hello there. Bye."));
    CHECK(fe_history_undo_count(app->history) == steps0 + 1);

    char dir[4200], file[4300];
    snprintf(dir, sizeof dir, "%s/takes", work);
    mkdir(dir, 0755);
    const char *names[] = {"line_b.wav", "line_a.wav", "other.wav"};
    for (int i = 0; i < 3; i++) {
        snprintf(file, sizeof file, "%s/%s", dir, names[i]);
        FILE *f = fopen(file, "w");
        if (f) fclose(f);
    }
    snprintf(file, sizeof file, "%s/takes/more", work);
    mkdir(file, 0755);
    char out[8][256];
    size_t n = fe_params_path_complete(work, "takes/li", out, 8);
    CHECK(n == 2 && !strcmp(out[0], "takes/line_a.wav") && !strcmp(out[1], "takes/line_b.wav"));
    n = fe_params_path_complete(work, "tak", out, 8);
    CHECK(n == 1 && !strcmp(out[0], "takes/"));
    n = fe_params_path_complete("/nowhere", "takes/mo", out, 8);
    CHECK(n == 0);
    snprintf(file, sizeof file, "%s/takes/mo", work);
    n = fe_params_path_complete(NULL, file, out, 8);
    snprintf(file, sizeof file, "%s/takes/more/", work);
    CHECK(n == 1 && !strcmp(out[0], file));
}

/* A LIST param is a text field: a list the framework takes is set on
 * Enter (one step), one it refuses leaves the value and the history. */
static void test_list(const char *work) {
    char path[4200];
    snprintf(path, sizeof path, "%s/list.json", work);
    fe_test_write_graph(path, "{\"facegraph\": 1, \"nodes\": {\"l\": {\"type\": \"test.list/1\", "
                              "\"params\": {\"values\": [1, 2]}}}}\n");
    fe_app *app = fe_test_open(path, 1600, 1200, 0, NULL);
    select_node(app, "l");
    size_t steps0 = fe_history_undo_count(app->history);
    float x, y;
    CHECK(fe_params_panel_control(app, "values", &x, &y, NULL, NULL) == 0);
    fe_test_click(app, (fe_vec2){x, y}, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_END, KMOD_NONE);
    fe_test_key(app, SDLK_BACKSPACE, KMOD_NONE);
    fe_test_type(app, ",3.5]");
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    fe_test_frames(app, 1);
    char *now = cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(app->doc, "l"), "values"));
    CHECK(now && !strcmp(now, "[1,2,3.5]"));
    CHECK(fe_history_undo_count(app->history) == steps0 + 1);
    cJSON_free(now);
    fe_test_key(app, SDLK_END, KMOD_NONE);
    fe_test_key(app, SDLK_BACKSPACE, KMOD_NONE);
    fe_test_type(app, ",20]"); /* outside [-10, 10] */
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    fe_test_frames(app, 1);
    now = cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(app->doc, "l"), "values"));
    CHECK(now && !strcmp(now, "[1,2,3.5]"));
    CHECK(fe_history_undo_count(app->history) == steps0 + 1);
    cJSON_free(now);
    fe_panels_free(app->panels);
    app->panels = NULL;
    fe_app_free(app);
    snprintf(path, sizeof path, "%s/list.json.recovery", work);
    remove(path);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s WORK_DIR PLUGIN_DIR\n", argv[0]);
        return 2;
    }
    const char *work = argv[1];
    char path[4096];
    /* The work folder and its parents (the build dir may be fresh). */
    snprintf(path, sizeof path, "%s", work);
    for (char *c = path + 1; *c; c++)
        if (*c == '/') *c = 0, mkdir(path, 0755), *c = '/';
    fe_test_env(work, argv[2]);
    snprintf(path, sizeof path, "%s/left_right.json", work);
    FILE *f = fopen(path, "w");
    if (!f || fputs(LR_GRAPH, f) < 0 || fclose(f)) {
        fprintf(stderr, "cannot write %s\n", path);
        return 1;
    }
    /* An earlier run ends with unsaved changes: no recovery prompt now. */
    char recovery[4200];
    snprintf(recovery, sizeof recovery, "%s.recovery", path);
    remove(recovery);
    fe_app *app = fe_test_open(path, 1600, 1200, 0, NULL);
    test_layout(app, work);
    test_curve(app, work);
    test_params(app, work);
    test_text(app, work);
    /* The panels' state is this module's to free (NULL is fine for fe_app_free). */
    fe_panels_free(app->panels);
    app->panels = NULL;
    fe_app_free(app);
    remove(recovery);
    test_list(work);
    TEST_DONE();
}
