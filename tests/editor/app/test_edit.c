/* Scripted: editing graphs/demo.json with real input.  Selection (click,
 * Shift/Ctrl, box), delete, duplicate, copy/paste through the clipboard
 * (also text from elsewhere), moves snapped to the grid as one undo step,
 * wires (refused with a reason, replacing a used input, Alt-click and
 * drag-off disconnect, a drop on empty canvas opening the filtered
 * palette), dangling wires, pan, zoom about the cursor, framing,
 * collapse; then everything undone and redone byte for byte. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_history.h"
#include "fe_node_draw.h"
#include "fe_palette.h"
#include "fe_selection.h"
#include "fe_test_driver.h"

static int selected_only(const fe_app *app, const char *id) {
    return fe_selection_count(app->selection) == 1 && fe_selection_has(app->selection, id);
}

static const char *source(const fe_app *app, const char *node, const char *port) {
    const char *s = fe_doc_input_source(app->doc, node, port);
    return s ? s : "";
}

static void test_selection(fe_app *app) {
    fe_test_click(app, fe_test_node_title(app, "lips"), SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(selected_only(app, "lips"));
    fe_test_click(app, fe_test_node_title(app, "head"), SDL_BUTTON_LEFT, KMOD_SHIFT);
    CHECK(fe_selection_count(app->selection) == 2 && fe_selection_has(app->selection, "head"));
    fe_test_click(app, fe_test_node_title(app, "head"), SDL_BUTTON_LEFT, KMOD_CTRL);
    CHECK(selected_only(app, "lips"));
    /* Box select: from empty canvas above-left of a node to past its centre. */
    fe_box a = fe_node_box(app->doc, "blink");
    fe_vec2 centre = fe_test_world_to_window(app, (fe_vec2){a.x + a.w / 2, a.y + a.h / 2});
    fe_vec2 from = fe_test_empty_spot(app, fe_test_world_to_window(app, (fe_vec2){a.x - 30, a.y - 30}));
    fe_vec2 end = {centre.x + (centre.x - from.x) * 0.2f, centre.y + (centre.y - from.y) * 0.2f};
    fe_test_drag(app, from, end, SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(fe_selection_has(app->selection, "blink"));
    fprintf(stderr, "box select: %zu nodes\n", fe_selection_count(app->selection));
    /* Shift adds a box to the selection. */
    fe_test_click(app, fe_test_node_title(app, "lips"), SDL_BUTTON_LEFT, KMOD_SHIFT);
    CHECK(fe_selection_has(app->selection, "blink") && fe_selection_has(app->selection, "lips"));
    fe_test_key(app, SDLK_a, KMOD_CTRL);
    CHECK(fe_selection_count(app->selection) == fe_doc_node_count(app->doc));
    fe_test_click(app, fe_test_empty_spot(app, (fe_vec2){300, 300}), SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(fe_selection_count(app->selection) == 0);
}

static void test_delete_duplicate(fe_app *app) {
    char *before = fe_doc_text(app->doc);
    fe_test_click(app, fe_test_node_title(app, "lips"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_x, KMOD_NONE);
    CHECK(!fe_doc_has_node(app->doc, "lips") && !fe_doc_input_source(app->doc, "deform", "speech"));
    fe_test_key(app, SDLK_z, KMOD_CTRL);
    char *back = fe_doc_text(app->doc);
    CHECK(!strcmp(before, back));
    size_t n = fe_doc_node_count(app->doc);
    fe_test_click(app, fe_test_node_title(app, "upper_angry"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_d, KMOD_CTRL);
    CHECK(fe_doc_node_count(app->doc) == n + 1);
    const char *copy = fe_selection_active(app->selection);
    CHECK(copy && strcmp(copy, "upper_angry") != 0 &&
          !strcmp(fe_doc_node_type_id(app->doc, copy), "fg.expression.sampler/1"));
    CHECK(copy && !strcmp(source(app, copy, "phonemes"), "speech.phonemes")); /* inputs from outside kept */
    fe_test_key(app, SDLK_DELETE, KMOD_NONE);
    CHECK(fe_doc_node_count(app->doc) == n);
    free(before);
    free(back);
}

static void test_copy_paste(fe_app *app) {
    size_t n = fe_doc_node_count(app->doc);
    fe_test_click(app, fe_test_node_title(app, "upper_angry"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_click(app, fe_test_node_title(app, "upper_curve"), SDL_BUTTON_LEFT, KMOD_SHIFT);
    fe_test_key(app, SDLK_c, KMOD_CTRL);
    char *clip = SDL_GetClipboardText();
    CHECK(clip && strstr(clip, "\"fg.expression.sampler/1\"") && strstr(clip, "\"facegraph\""));
    SDL_free(clip);
    fe_test_move(app, fe_test_empty_spot(app, (fe_vec2){200, 400}));
    fe_test_key(app, SDLK_v, KMOD_CTRL);
    CHECK(fe_doc_node_count(app->doc) == n + 2 && fe_selection_count(app->selection) == 2);
    /* The link between the pasted nodes follows their new ids. */
    const char *curve = NULL, *sampler = NULL;
    for (size_t i = 0; i < fe_selection_count(app->selection); i++) {
        const char *id = fe_selection_at(app->selection, i);
        if (!strcmp(fe_doc_node_type_id(app->doc, id), "fg.intensity.curve/1")) curve = id;
        else sampler = id;
    }
    char want[200];
    snprintf(want, sizeof want, "%s.motion", sampler ? sampler : "?");
    CHECK(curve && sampler && !strcmp(source(app, curve, "motion"), want));
    /* Text from a text editor (or another editor window) pastes too. */
    SDL_SetClipboardText("{\"facegraph\": 1, \"nodes\": {\"greeting\": {\"type\": \"fg.tts.espeak/1\","
                         " \"params\": {\"text\": \"Hello there\"}}}}");
    fe_test_key(app, SDLK_v, KMOD_CTRL);
    CHECK(fe_doc_node_count(app->doc) == n + 3 && fe_doc_has_node(app->doc, "greeting"));
    /* Not a graph: nothing changes, the status line says why. */
    SDL_SetClipboardText("just some words");
    fe_test_key(app, SDLK_v, KMOD_CTRL);
    CHECK(fe_doc_node_count(app->doc) == n + 3 && strstr(app->status, "cannot paste"));
}

static void test_move_snaps(fe_app *app) {
    size_t steps = fe_history_undo_count(app->history);
    fe_vec2 from = fe_test_node_title(app, "nod");
    /* Pasted nodes may lie on top of it: the topmost node is the one moved. */
    char *id = fg_strdup(fe_canvas_node_at(app, from.x * app->scale, from.y * app->scale));
    fe_test_drag(app, from, (fe_vec2){from.x + 37, from.y + 23}, SDL_BUTTON_LEFT, KMOD_NONE);
    double x, y;
    CHECK(selected_only(app, id));
    CHECK(fe_doc_node_pos(app->doc, id, &x, &y) == 0);
    CHECK(fmod(x, FE_GRID) == 0 && fmod(y, FE_GRID) == 0);
    CHECK(fe_history_undo_count(app->history) == steps + 1); /* the whole drag is one step */
    free(id);
}

static void test_wires(fe_app *app) {
    /* Incompatible: a mesh output cannot feed a phonemes input. */
    char *before = fe_doc_text(app->doc);
    fe_test_drag(app, fe_test_output(app, "head", "mesh"), fe_test_input(app, "lips", "phonemes"), SDL_BUTTON_LEFT,
                 KMOD_NONE);
    char *after = fe_doc_text(app->doc);
    CHECK(!strcmp(before, after) && strstr(app->status, "cannot connect"));
    fprintf(stderr, "refused: %s\n", app->status);
    free(before);
    free(after);
    /* A drop on a used input replaces its wire. */
    fe_test_connect(app, "lower_left_happy", "motion", "upper_curve", "motion");
    CHECK(!strcmp(source(app, "upper_curve", "motion"), "lower_left_happy.motion"));
    /* Alt-click on an input disconnects it. */
    fe_test_click(app, fe_test_input(app, "upper_curve", "motion"), SDL_BUTTON_LEFT, KMOD_ALT);
    CHECK(!fe_doc_input_source(app->doc, "upper_curve", "motion"));
    /* Dragging a wire off an input disconnects it too. */
    fe_test_drag(app, fe_test_input(app, "lower_left_curve", "motion"), fe_test_empty_spot(app, (fe_vec2){400, 500}),
                 SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(!fe_doc_input_source(app->doc, "lower_left_curve", "motion"));
    CHECK(!fe_palette_is_open(app));
    /* A wire from an output dropped on empty canvas: the palette lists
     * only types that take phonemes, and connects the node it adds. */
    size_t n = fe_doc_node_count(app->doc);
    fe_test_drag(app, fe_test_output(app, "speech", "phonemes"), fe_test_empty_spot(app, (fe_vec2){500, 150}),
                 SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(fe_palette_is_open(app));
    int lists_viseme = 0, lists_head = 0;
    for (size_t i = 0; i < fe_palette_match_count(app); i++) {
        lists_viseme |= !strcmp(fe_palette_match(app, i), "fg.viseme.spline/1");
        lists_head |= !strcmp(fe_palette_match(app, i), "fg.head.default/1");
    }
    CHECK(lists_viseme && !lists_head);
    fe_test_type(app, "viseme");
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    const char *added = fe_selection_active(app->selection);
    CHECK(fe_doc_node_count(app->doc) == n + 1 && added && !strcmp(source(app, added, "phonemes"), "speech.phonemes"));
    /* A port that vanishes keeps its wire, dangling: one region left in the mixer. */
    fe_history_begin(app->history, app->doc, "Set layout");
    fe_doc_set_param(app->doc, "mix", "layout",
                     cJSON_Parse("{\"split\": \"x\", \"at\": 0.5, \"a\": \"left\", \"b\": \"right\"}"));
    fe_history_end(app->history, app->doc);
    fe_test_frames(app, 1);
    CHECK(fe_doc_input_dangling(app->doc, "mix", "lower_left") && fe_doc_input_source(app->doc, "mix", "lower_left"));
}

static void test_view(fe_app *app) {
    fe_vec2 at = fe_test_node_title(app, "mix");
    fe_vec2 px = {at.x * app->scale, at.y * app->scale};
    fe_vec2 world = fe_view_to_world(&app->view, px);
    float zoom = app->view.zoom;
    fe_test_wheel(app, at, 2);
    CHECK(app->view.zoom > zoom * 1.2f);
    fe_vec2 still = fe_view_to_world(&app->view, px);
    CHECK(fabsf(still.x - world.x) < 1 && fabsf(still.y - world.y) < 1); /* zoomed about the cursor */
    fe_vec2 origin = app->view.origin;
    fe_vec2 spot = fe_test_empty_spot(app, (fe_vec2){300, 300});
    fe_test_drag(app, spot, (fe_vec2){spot.x + 50, spot.y + 20}, SDL_BUTTON_MIDDLE, KMOD_NONE);
    CHECK(fabsf(app->view.origin.x - (origin.x - 50 * app->scale / app->view.zoom)) < 1);
    origin = app->view.origin;
    /* Space + left drag pans too. */
    SDL_Event e = {0};
    e.key.type = SDL_KEYDOWN;
    e.key.keysym.sym = SDLK_SPACE;
    SDL_PushEvent(&e);
    spot = fe_test_empty_spot(app, (fe_vec2){300, 300});
    fe_test_drag(app, spot, (fe_vec2){spot.x - 30, spot.y}, SDL_BUTTON_LEFT, KMOD_NONE);
    e.key.type = SDL_KEYUP;
    SDL_PushEvent(&e);
    fe_test_frames(app, 1);
    CHECK(fabsf(app->view.origin.x - (origin.x + 30 * app->scale / app->view.zoom)) < 1);
    /* F frames the selection: the node's centre is the canvas's. */
    fe_test_click(app, fe_test_node_title(app, "mix"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_f, KMOD_NONE);
    fe_box b = fe_view_box_to_screen(&app->view, fe_node_box(app->doc, "mix"));
    fe_box c = app->view.screen;
    CHECK(fabsf(b.x + b.w / 2 - (c.x + c.w / 2)) < 2 && fabsf(b.y + b.h / 2 - (c.y + c.h / 2)) < 2);
    /* Home frames everything: every node on screen. */
    fe_test_key(app, SDLK_HOME, KMOD_NONE);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++) {
        fe_box nb = fe_view_box_to_screen(&app->view, fe_node_box(app->doc, fe_doc_node_id(app->doc, i)));
        CHECK(nb.x >= c.x && nb.y >= c.y && nb.x + nb.w <= c.x + c.w + 1 && nb.y + nb.h <= c.y + c.h + 1);
    }
    /* H collapses the selected node to its title bar. */
    fe_test_click(app, fe_test_node_title(app, "mix"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_h, KMOD_NONE);
    CHECK(fe_doc_node_collapsed(app->doc, "mix") && fe_node_box(app->doc, "mix").h == (float)FE_NODE_HEADER);
    /* Ctrl+G puts a comment frame around the selection. */
    size_t frames = fe_doc_frame_count(app->doc);
    fe_test_click(app, fe_test_node_title(app, "blink"), SDL_BUTTON_LEFT, KMOD_SHIFT);
    fe_test_key(app, SDLK_g, KMOD_CTRL);
    fe_frame f;
    CHECK(fe_doc_frame_count(app->doc) == frames + 1 && fe_doc_frame(app->doc, frames, &f) == 0);
    fe_box blink = fe_node_box(app->doc, "blink");
    CHECK(f.x <= blink.x && f.y <= blink.y && f.x + f.w >= blink.x + blink.w && f.y + f.h >= blink.y + blink.h);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s DEMO_GRAPH WORK_DIR PLUGIN_DIR\n", argv[0]);
        return 2;
    }
    fe_test_env(argv[2], argv[3]);
    char *demo = fe_test_copy_graph(argv[1], argv[2]);
    fe_app *app = fe_test_open(demo, 1280, 720, 0, NULL);
    fe_test_key(app, SDLK_m, KMOD_NONE); /* the minimap off: it covers a corner of the graph */
    CHECK(!app->show_minimap);
    char *start = fe_doc_text(app->doc);
    test_selection(app);
    test_delete_duplicate(app);
    test_copy_paste(app);
    test_move_snaps(app);
    test_wires(app);
    test_view(app);
    char *end = fe_doc_text(app->doc);

    size_t steps = 0;
    while (fe_history_can_undo(app->history) && steps < 500) {
        fe_test_key(app, SDLK_z, KMOD_CTRL);
        steps++;
    }
    char *undone = fe_doc_text(app->doc);
    CHECK(!strcmp(undone, start));
    for (size_t i = 0; i < steps; i++) fe_test_key(app, SDLK_z, KMOD_CTRL | KMOD_SHIFT);
    char *redone = fe_doc_text(app->doc);
    CHECK(!strcmp(redone, end));
    fprintf(stderr, "%zu steps undone and redone\n", steps);
    fe_app_free(app);
    free(demo);
    free(start);
    free(end);
    free(undone);
    free(redone);
    TEST_DONE();
}
