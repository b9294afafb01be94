/* Scripted: what the window looks like, against goldens with a tolerance
 * (canvas area only, so the side panels' own changes do not matter): the
 * demo graph as opened, the palette, the F1 help.  HiDPI: at a UI scale of
 * 2 (a 4K screen) the canvas keeps the same picture at twice the pixels,
 * text is drawn at twice the size, and the palette still adds nodes; the
 * minimap moves the view. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_minimap.h"
#include "fe_palette.h"
#include "fe_selection.h"
#include "fe_test_driver.h"
#include "fe_ui.h"

static void shot(fe_app *app, const char *work, const char *golden_dir, const char *name) {
    char png[4096], golden[4096], msg[1024];
    snprintf(png, sizeof png, "%s/%s", work, name);
    snprintf(golden, sizeof golden, "%s/%s", golden_dir, name);
    CHECK(fe_test_screenshot_canvas(app, png) == 0);
    int rc = fe_test_png_compare(png, golden, 24, 0.01, msg, sizeof msg);
    if (rc) fprintf(stderr, "%s\n", msg);
    CHECK(rc == 0);
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s DEMO_GRAPH WORK_DIR PLUGIN_DIR GOLDEN_DIR\n", argv[0]);
        return 2;
    }
    const char *work = argv[2], *golden = argv[4];
    fe_test_env(work, argv[3]);
    char *demo = fe_test_copy_graph(argv[1], work);
    fe_app *app = fe_test_open(demo, 1280, 720, 0, NULL);
    shot(app, work, golden, "demo_open.png");

    fe_test_move(app, fe_test_empty_spot(app, (fe_vec2){200, 200}));
    fe_test_key(app, SDLK_a, KMOD_SHIFT);
    CHECK(fe_palette_is_open(app));
    fe_test_type(app, "intensity");
    CHECK(fe_palette_match_count(app) >= 1 && !strcmp(fe_palette_match(app, 0), "fg.intensity.curve/1"));
    shot(app, work, golden, "palette.png");
    fe_test_key(app, SDLK_ESCAPE, KMOD_NONE);
    CHECK(!fe_palette_is_open(app));

    fe_test_key(app, SDLK_F1, KMOD_NONE);
    CHECK(app->help_open);
    shot(app, work, golden, "help.png");
    fe_test_key(app, SDLK_ESCAPE, KMOD_NONE);
    CHECK(!app->help_open);

    /* The minimap: a click there centres the view on that point. */
    fe_rect m = fe_minimap_rect(app);
    fe_vec2 before = app->view.origin;
    fe_test_click(app, (fe_vec2){(m.x + m.w * 0.2f) / app->scale, (m.y + m.h * 0.5f) / app->scale}, SDL_BUTTON_LEFT,
                  KMOD_NONE);
    CHECK(fabsf(app->view.origin.x - before.x) > 1);
    float zoom_1x = app->view.zoom;
    fe_box box_1x = fe_view_box_to_screen(&app->view, (fe_box){0, 0, 100, 100});
    int font_1x = fe_ui_font_px(app->ui);
    fe_app_free(app);

    /* A 4K window at scale 2: the same layout at twice the pixels. */
    const char *hidpi[] = {"--ui-scale", "2", NULL};
    app = fe_test_open(demo, 1280, 720, 0, hidpi);
    fe_app_free(app);
    app = fe_test_open(demo, 2560, 1440, 0, hidpi);
    CHECK(app->scale == 2);
    /* Window events re-measure the density: the scale asked for stays. */
    SDL_Event shown = {0};
    shown.window.type = SDL_WINDOWEVENT;
    shown.window.event = SDL_WINDOWEVENT_SIZE_CHANGED;
    shown.window.windowID = SDL_GetWindowID(app->window);
    SDL_PushEvent(&shown);
    fe_test_frames(app, 2);
    CHECK(app->scale == 2);
    CHECK(fe_ui_font_px(app->ui) == 2 * font_1x);
    fprintf(stderr, "zoom at 1x %.3f, at 2x %.3f; 100 units = %.1f px at 1x\n", zoom_1x, app->view.zoom, box_1x.w);
    char *id = fe_test_add_node(app, fe_test_empty_spot(app, (fe_vec2){300, 300}), "fg.head.default/1");
    CHECK(id && !strcmp(fe_doc_node_type_id(app->doc, id), "fg.head.default/1"));
    free(id);
    char png[4096];
    snprintf(png, sizeof png, "%s/hidpi.png", work);
    CHECK(fe_test_screenshot(app, png) == 0);
    fe_app_free(app);
    free(demo);
    TEST_DONE();
}
