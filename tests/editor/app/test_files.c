/* Scripted: files.  Save as through the prompt (Tab completes the path),
 * reopen it, the recent files list, Ctrl+S, revert, the question before
 * quitting with unsaved changes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fe_doc.h"
#include "fe_files.h"
#include "fe_selection.h"
#include "fe_test_driver.h"

static void prompt_path(fe_app *app, const char *path) {
    fe_test_key(app, SDLK_u, KMOD_CTRL); /* clears the suggested path */
    fe_test_type(app, path);
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s WORK_DIR PLUGIN_DIR\n", argv[0]);
        return 2;
    }
    const char *work = argv[1];
    char path[4096], typed[4096];
    fe_test_env(work, argv[2]);
    snprintf(path, sizeof path, "%s/saved_graph.json", work);
    remove(path);

    /* Two nodes and a wire, then Ctrl+S on an untitled graph asks for a path. */
    fe_app *app = fe_test_open(NULL, 1280, 720, 0, NULL);
    char *speech = fe_test_add_node(app, (fe_vec2){60, 80}, "fg.tts.espeak/1");
    char *lips = fe_test_add_node(app, (fe_vec2){420, 80}, "fg.viseme.spline/1");
    fe_test_connect(app, speech, "phonemes", lips, "phonemes");
    CHECK(fe_doc_input_source(app->doc, lips, "phonemes") != NULL);
    fe_test_key(app, SDLK_s, KMOD_CTRL);
    CHECK(fe_files_prompt_is_open(app));
    fe_test_key(app, SDLK_a, KMOD_CTRL); /* the prompt has the keys: no select-all behind it */
    CHECK(fe_selection_count(app->selection) == 1);
    /* Tab completion: "<work>/saved_gr" does not exist yet; "<work>/con" completes to the folder. */
    snprintf(typed, sizeof typed, "%s/con", work);
    fe_test_key(app, SDLK_u, KMOD_CTRL);
    fe_test_type(app, typed);
    fe_test_key(app, SDLK_TAB, KMOD_NONE);
    char *completed = fe_path_complete(typed);
    snprintf(typed, sizeof typed, "%s/config/", work);
    CHECK(completed && !strcmp(completed, typed));
    free(completed);
    prompt_path(app, path);
    fprintf(stderr, "status: %s\n", app->status);
    struct stat st;
    CHECK(stat(path, &st) == 0);
    CHECK(!fe_doc_modified(app->doc));
    CHECK(fe_doc_path(app->doc) && !strcmp(fe_doc_path(app->doc), path));
    CHECK(fe_files_recent_count(app) >= 1);
    char *saved = fe_test_read_file(path);

    /* An edit, Ctrl+S saves in place; another edit, Ctrl+R reverts it. */
    fe_test_drag(app, fe_test_node_title(app, lips), (fe_vec2){700, 300}, SDL_BUTTON_LEFT, KMOD_NONE);
    CHECK(fe_doc_modified(app->doc));
    fe_test_key(app, SDLK_s, KMOD_CTRL);
    CHECK(!fe_doc_modified(app->doc));
    char *moved = fe_test_read_file(path);
    CHECK(saved && moved && strcmp(saved, moved) != 0);
    fe_test_click(app, fe_test_node_title(app, lips), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_x, KMOD_NONE);
    CHECK(!fe_doc_has_node(app->doc, lips));
    fe_test_key(app, SDLK_r, KMOD_CTRL); /* asks first: Enter = Save, Escape = Cancel */
    CHECK(fe_files_modal_open(app));
    fe_test_key(app, SDLK_ESCAPE, KMOD_NONE);
    CHECK(!fe_files_modal_open(app) && !fe_doc_has_node(app->doc, lips));
    fe_test_key(app, SDLK_r, KMOD_CTRL);
    fe_test_key(app, SDLK_d, KMOD_NONE); /* Discard */
    fprintf(stderr, "status: %s\n", app->status);
    CHECK(fe_doc_has_node(app->doc, lips) && !fe_doc_modified(app->doc));

    /* Quitting with unsaved changes asks; Cancel keeps the editor. */
    fe_test_click(app, fe_test_node_title(app, lips), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_DELETE, KMOD_NONE);
    SDL_Event quit = {.type = SDL_QUIT};
    SDL_PushEvent(&quit);
    CHECK(fe_app_frame(app) == 1);
    CHECK(fe_files_modal_open(app));
    fe_test_key(app, SDLK_ESCAPE, KMOD_NONE);
    CHECK(fe_app_frame(app) == 1 && fe_doc_node_count(app->doc) == 1);
    fe_app_free(app);

    /* Reopen: the file as saved, listed first in the recent files. */
    app = fe_test_open(path, 1280, 720, 0, NULL);
    char *text = fe_doc_text(app->doc);
    CHECK(moved && text && !strcmp(text, moved));
    CHECK(fe_files_recent_count(app) >= 1 && strstr(fe_files_recent(app, 0), "saved_graph.json"));
    free(text);
    fe_app_free(app);

    free(saved);
    free(moved);
    free(speech);
    free(lips);
    TEST_DONE();
}
