/* Scripted: build graphs/demo.json from an empty canvas through the
 * palette and wire drags, undo it all and redo it all, save it through
 * the save-as prompt and reopen it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_history.h"
#include "fe_selection.h"
#include "fe_test_demo.h"

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s DEMO_GRAPH WORK_DIR PLUGIN_DIR GOLDEN_DIR\n", argv[0]);
        return 2;
    }
    const char *demo = argv[1], *work = argv[2], *golden = argv[3 + 1];
    char path[4096], png[4096], msg[1024];
    fe_test_env(work, argv[3]);
    fe_app *app = fe_test_open(NULL, 1920, 1080, 0, NULL);
    char *empty = fe_doc_text(app->doc);
    fe_test_key(app, SDLK_m, KMOD_NONE); /* the minimap off: nodes go in its corner */

    fe_demo_map map;
    fe_demo_build(app, demo, &map);
    CHECK(fe_demo_equal(app, demo, &map));
    char *built = fe_doc_text(app->doc);

    snprintf(png, sizeof png, "%s/demo_built.png", work);
    snprintf(path, sizeof path, "%s/demo_built.png", golden);
    CHECK(fe_test_screenshot_canvas(app, png) == 0);
    int cmp = fe_test_png_compare(png, path, 24, 0.01, msg, sizeof msg);
    if (cmp) fprintf(stderr, "%s\n", msg);
    CHECK(cmp == 0);

    /* Undo it all (each node, param set and wire was one step), redo it all. */
    size_t steps = 0;
    while (fe_history_can_undo(app->history) && steps < 1000) {
        fe_test_key(app, SDLK_z, KMOD_CTRL);
        steps++;
    }
    char *undone = fe_doc_text(app->doc);
    CHECK(fe_doc_node_count(app->doc) == 0);
    CHECK(!strcmp(undone, empty));
    for (size_t i = 0; i < steps; i++)
        fe_test_key(app, i % 2 ? SDLK_y : SDLK_z, i % 2 ? KMOD_CTRL : KMOD_CTRL | KMOD_SHIFT);
    char *redone = fe_doc_text(app->doc);
    CHECK(!strcmp(redone, built));
    fprintf(stderr, "%zu undo steps, undone and redone\n", steps);

    /* Save as through the prompt, then reopen the file. */
    snprintf(path, sizeof path, "%s/built.json", work);
    remove(path);
    fe_test_click(app, (fe_vec2){5, 5}, SDL_BUTTON_LEFT, KMOD_NONE); /* empty canvas: selects nothing */
    CHECK(fe_selection_count(app->selection) == 0);
    fe_test_key(app, SDLK_s, KMOD_CTRL | KMOD_SHIFT);
    fe_test_key(app, SDLK_a, KMOD_CTRL); /* the prompt takes keys: no select-all behind it */
    CHECK(fe_selection_count(app->selection) == 0);
    fe_test_key(app, SDLK_u, KMOD_CTRL); /* clears the suggested path */
    fe_test_type(app, path);
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    fprintf(stderr, "status: %s\n", app->status);
    CHECK(!fe_doc_modified(app->doc));
    CHECK(fe_doc_path(app->doc) && !strcmp(fe_doc_path(app->doc), path));
    fe_app_free(app);

    app = fe_test_open(path, 1280, 720, 0, NULL);
    CHECK(fe_doc_node_count(app->doc) == map.count);
    CHECK(fe_demo_equal(app, demo, &map));
    fe_app_free(app);

    fe_demo_map_free(&map);
    free(empty);
    free(built);
    free(undone);
    free(redone);
    TEST_DONE();
}
