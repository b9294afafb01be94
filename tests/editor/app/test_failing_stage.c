/* Scripted, with evaluation on: a stage that fails at run time is
 * outlined in red with its message, listed in the error list (a click
 * there selects it), and the editor stays usable: rewiring around it
 * evaluates cleanly and each node then shows that it ran. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_errors_panel.h"
#include "fe_eval.h"
#include "fe_selection.h"
#include "fe_test_driver.h"

/* Frames until the evaluation of the current graph is in (or 30 s). */
static int wait_result(fe_app *app) {
    for (int i = 0; i < 3000; i++) {
        fe_app_frame(app);
        if (app->result && app->result->revision == fe_doc_graph_revision(app->doc)) return 1;
        SDL_Delay(10);
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s WORK_DIR PLUGIN_PATH SHOT\n", argv[0]);
        return 2;
    }
    char path[4096];
    fe_test_env(argv[1], argv[2]);
    snprintf(path, sizeof path, "%s/failing.json", argv[1]);
    fe_test_write_graph(path, "{\"facegraph\": 1, \"nodes\": {\n"
                              " \"src\": {\"type\": \"test.source/1\"},\n"
                              " \"boom\": {\"type\": \"test.fail/1\", \"inputs\": {\"in\": \"src.out\"},"
                              " \"params\": {\"message\": \"the stage exploded\"}},\n"
                              " \"out\": {\"type\": \"test.scale/1\", \"inputs\": {\"in\": \"boom.out\"}}\n"
                              "}}\n");
    fe_app *app = fe_test_open(path, 1280, 720, 1, NULL);
    CHECK(wait_result(app));
    fe_test_frames(app, 2);
    fe_node_status st;
    CHECK(fe_errors_node_status(app, "boom", &st) && st.state == FE_SHOW_FAILED && st.message &&
          strstr(st.message, "the stage exploded"));
    int listed = -1;
    for (size_t i = 0; i < app->errors.count; i++)
        if (strstr(app->errors.items[i].msg, "the stage exploded")) listed = (int)i;
    CHECK(listed >= 0);
    CHECK(fe_test_screenshot(app, argv[3]) == 0);

    /* A click on the problem in the list selects the node. */
    fe_test_click(app, fe_test_empty_spot(app, (fe_vec2){300, 100}), SDL_BUTTON_LEFT, KMOD_NONE);
    float row = 20 * app->scale;
    float y = ((float)app->view.screen.y + app->view.screen.h + (float)(listed + 1) * row + row / 2) / app->scale;
    fe_test_click(app, (fe_vec2){100, y}, SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(fe_selection_count(app->selection) == 1 && fe_selection_has(app->selection, "boom"));

    /* Still usable: delete it, wire around it, and the graph evaluates. */
    fe_test_key(app, SDLK_x, KMOD_NONE);
    CHECK(!fe_doc_has_node(app->doc, "boom"));
    fe_test_connect(app, "src", "out", "out", "in");
    CHECK(fe_doc_input_source(app->doc, "out", "in") && !strcmp(fe_doc_input_source(app->doc, "out", "in"), "src.out"));
    CHECK(wait_result(app));
    fe_test_frames(app, 2);
    CHECK(app->result && app->result->ok);
    CHECK(fe_errors_node_status(app, "out", &st) && st.state != FE_SHOW_FAILED);
    CHECK(app->errors.count == 0);
    fe_app_free(app);
    TEST_DONE();
}
