/* Scripted: files that do not open as they should.  A malformed file and
 * a future format version: the editor starts on an empty graph with a
 * located message and stays usable.  Unknown node types: the graph opens,
 * those nodes are greyed placeholders naming what is missing, and saving
 * loses nothing of them (params and links kept). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "fe_doc.h"
#include "fe_errors_panel.h"
#include "fe_test_driver.h"

static int errors_mention(const fe_app *app, const char *what) {
    for (size_t i = 0; i < app->errors.count; i++) {
        char *line = fg_diag_format(&app->errors.items[i]);
        int hit = line && strstr(line, what);
        free(line);
        if (hit) return 1;
    }
    return 0;
}

/* Opens with an empty graph, says why (file:line:col), and still edits. */
static void check_refused(const char *path, const char *what, const char *where) {
    fe_app *app = fe_test_open(path, 1280, 720, 0, NULL);
    fprintf(stderr, "%s: status \"%s\"\n", path, app->status);
    CHECK(fe_doc_node_count(app->doc) == 0 && !fe_doc_path(app->doc));
    CHECK(strstr(app->status, "cannot open") && strstr(app->status, what));
    CHECK(errors_mention(app, where));
    char *id = fe_test_add_node(app, (fe_vec2){200, 200}, "fg.head.default/1");
    CHECK(fe_doc_node_count(app->doc) == 1);
    free(id);
    fe_app_free(app);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s WORK_DIR PLUGIN_DIR DOCS_SHOT\n", argv[0]);
        return 2;
    }
    const char *work = argv[1];
    char path[4096], where[4200];
    fe_test_env(work, argv[2]);

    snprintf(path, sizeof path, "%s/malformed.json", work);
    fe_test_write_graph(path, "{\"facegraph\": 1,\n \"nodes\": {\"a\": {\"type\": \"fg.head.default/1\",}}\n");
    snprintf(where, sizeof where, "malformed.json:2:");
    check_refused(path, "malformed.json", where);

    snprintf(path, sizeof path, "%s/future.json", work);
    fe_test_write_graph(path, "{\"facegraph\": 2, \"nodes\": {}}\n");
    check_refused(path, "future.json", "facegraph");

    /* Unknown types: a placeholder between two known nodes. */
    snprintf(path, sizeof path, "%s/unknown.json", work);
    const char *graph =
        "{\"facegraph\": 1, \"nodes\": {\n"
        " \"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hi\"}},\n"
        " \"magic\": {\"type\": \"fg.vendor.magic/3\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},\n"
        "            \"params\": {\"strength\": 0.7, \"style\": {\"mood\": \"wry\"}}},\n"
        " \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": \"magic.phonemes\"}}\n"
        "}, \"ui\": {\"kept\": [1, 2, 3]}}\n";
    fe_test_write_graph(path, graph);
    fe_app *app = fe_test_open(path, 1280, 720, 0, NULL);
    fprintf(stderr, "unknown.json: status \"%s\"\n", app->status);
    CHECK(fe_doc_node_count(app->doc) == 3);
    CHECK(strstr(app->status, "placeholder"));
    const char *missing = fe_doc_node_missing(app->doc, "magic");
    CHECK(missing && strstr(missing, "fg.vendor.magic"));
    CHECK(!fe_doc_node_missing(app->doc, "lips"));
    fe_node_status st;
    CHECK(!fe_errors_node_status(app, "magic", &st)); /* drawn as a placeholder, not as failed */
    CHECK(fe_test_screenshot(app, argv[3]) == 0);
    /* An edit elsewhere, then Ctrl+S: the placeholder is saved unchanged. */
    fe_test_drag(app, fe_test_node_title(app, "speech"), (fe_vec2){100, 500}, SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_s, KMOD_CTRL);
    CHECK(!fe_doc_modified(app->doc));
    fe_app_free(app);
    char *saved_text = fe_test_read_file(path);
    cJSON *orig = cJSON_Parse(graph), *saved = saved_text ? cJSON_Parse(saved_text) : NULL;
    CHECK(saved && cJSON_Compare(cJSON_GetObjectItem(orig, "nodes"), cJSON_GetObjectItem(saved, "nodes"), 1));
    cJSON *ui = cJSON_GetObjectItem(saved, "ui");
    CHECK(cJSON_Compare(cJSON_GetObjectItem(ui, "kept"), cJSON_GetObjectItem(cJSON_GetObjectItem(orig, "ui"), "kept"),
                        1));
    cJSON_Delete(orig);
    cJSON_Delete(saved);
    free(saved_text);
    TEST_DONE();
}
