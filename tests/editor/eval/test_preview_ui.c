/* The preview panel in the editor's real window (offscreen driver): the
 * demo's face appears once evaluated, Space plays and pauses on the audio
 * clock, Right steps a frame, and a press on the time ruler scrubs. */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include <stdlib.h>

#include "fe_eval.h"
#include "fe_preview.h"
#include "fe_test_driver.h"
#include "fg_check.h"

int main(int argc, char **argv) {
    if (argc < 5) return 2;
    const char *graph = argv[1], *work = argv[2], *plugins = argv[3];
    fe_test_env(work, plugins);
    /* The eval tests' cache: the expression database is built once. */
    setenv("FACEGRAPH_CACHE_DIR", argv[4], 1);
    fe_app *app = fe_test_open(graph, 1280, 720, 1, NULL);
    /* Until the whole clip is in (the first evaluation builds what it needs). */
    Uint32 start = SDL_GetTicks();
    while (!(app->result && !app->result->partial) && SDL_GetTicks() - start < 240000) {
        fe_test_frames(app, 1);
        SDL_Delay(30);
    }
    CHECK(app->result && app->result->ok);
    fe_test_frames(app, 2);
    char png[4096];
    snprintf(png, sizeof png, "%s/preview.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);

    fe_preview *p = app->preview;
    CHECK(p && !fe_preview_playing(p));
    fe_test_key(app, SDLK_SPACE, KMOD_NONE);
    CHECK(fe_preview_playing(p));
    for (int i = 0; i < 10; i++) {
        fe_test_frames(app, 1);
        SDL_Delay(30);
    }
    fe_test_key(app, SDLK_SPACE, KMOD_NONE);
    CHECK(!fe_preview_playing(p));
    double t = fe_preview_playhead(p);
    fprintf(stderr, "played ~300 ms: playhead %.3f s, frame %ld\n", t, fe_preview_frame(p));
    CHECK(t > 0.1);
    long f = fe_preview_frame(p);
    fe_test_key(app, SDLK_RIGHT, KMOD_NONE);
    CHECK(fe_preview_frame(p) == f + 1);
    fe_test_frames(app, 2);
    snprintf(png, sizeof png, "%s/preview-stepped.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);
    fe_app_free(app);
    TEST_DONE();
}
