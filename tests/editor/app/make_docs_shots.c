/* make_docs_shots: the pictures of docs/editor.md, taken from the real
 * editor window (run it under Xvfb with SDL_VIDEODRIVER=x11, or with the
 * offscreen driver), evaluation on so the preview shows the face.
 *
 * usage: make_docs_shots DEMO_GRAPH WORK_DIR PLUGIN_DIR OUT_DIR */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_eval.h"
#include "fe_palette.h"
#include "fe_selection.h"
#include "fe_test_driver.h"

/* Frames until the current graph's evaluation is in (at most 240 s: the
 * first run builds the expression database). */
static void settle(fe_app *app) {
    for (int i = 0; i < 24000; i++) {
        fe_app_frame(app);
        if (app->result && app->result->revision == fe_doc_graph_revision(app->doc)) break;
        SDL_Delay(10);
    }
    fe_test_frames(app, 20);
}

static void save(fe_app *app, const char *dir, const char *name) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (fe_test_screenshot(app, path) != 0) fprintf(stderr, "cannot write %s\n", path);
    else fprintf(stderr, "wrote %s\n", path);
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s DEMO_GRAPH WORK_DIR PLUGIN_DIR OUT_DIR\n", argv[0]);
        return 2;
    }
    fe_test_env(argv[2], argv[3]);
    char *demo = fe_test_copy_graph(argv[1], argv[2]);
    fe_app *app = fe_test_open(demo, 1600, 900, 1, NULL);
    settle(app);
    fe_test_click(app, fe_test_node_title(app, "mix"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 5);
    save(app, argv[4], "editor.png");
    fe_test_click(app, fe_test_node_title(app, "lower_left_curve"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 5);
    save(app, argv[4], "editor_curve.png");
    fe_test_drag(app, fe_test_output(app, "speech", "phonemes"), fe_test_empty_spot(app, (fe_vec2){500, 650}),
                 SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_frames(app, 3);
    save(app, argv[4], "editor_palette.png");
    fe_app_free(app);
    free(demo);
    return 0;
}
