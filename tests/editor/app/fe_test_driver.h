/*
 * fe_test_driver.h — scripted runs of the editor's real window.
 *
 * The window opens under SDL's offscreen video driver with the software
 * renderer (or whatever SDL_VIDEODRIVER says, e.g. x11 under Xvfb).  Input
 * is real SDL events pushed with SDL_PushEvent at window positions (SDL
 * points), then fe_app_frame runs; positions of nodes and ports come from
 * the canvas transform.  Screenshots are read back with
 * SDL_RenderReadPixels and written as PNG.
 */
#ifndef FE_TEST_DRIVER_H
#define FE_TEST_DRIVER_H

#include <SDL.h>
#include <stddef.h>

#include "fe_app.h"
#include "fe_canvas_view.h"
#include "fg_check.h"

/* Set up the process for a test: offscreen video and software rendering
 * unless SDL_VIDEODRIVER is set, dummy audio, $XDG_CONFIG_HOME and
 * $XDG_STATE_HOME under work_dir (made, emptied of recent files), the
 * plugin path (plugin_dir, may be NULL) and a cache dir under work_dir. */
void fe_test_env(const char *work_dir, const char *plugin_dir);

/* Open the editor on graph (NULL: empty) in a width x height window with
 * evaluation off unless eval is 1; extra is NULL or a NULL-terminated list
 * of more arguments.  Aborts the test on failure.  Runs two frames. */
fe_app *fe_test_open(const char *graph, int width, int height, int eval, const char *const *extra);

void fe_test_frames(fe_app *app, int n);

/* Window positions (SDL points) of canvas things. */
fe_vec2 fe_test_world_to_window(const fe_app *app, fe_vec2 world);
/* The middle of a node's title bar; aborts when the node is not there. */
fe_vec2 fe_test_node_title(const fe_app *app, const char *id);
fe_vec2 fe_test_input(const fe_app *app, const char *id, const char *port);
fe_vec2 fe_test_output(const fe_app *app, const char *id, const char *port);

/* A window point on empty canvas (no node, no port, not the minimap)
 * nearest to `near`; aborts when there is none. */
fe_vec2 fe_test_empty_spot(const fe_app *app, fe_vec2 near);

/* Input.  mods are held during the gesture (SDL_SetModState). */
void fe_test_move(fe_app *app, fe_vec2 at);
void fe_test_click(fe_app *app, fe_vec2 at, int button, SDL_Keymod mods);
void fe_test_double_click(fe_app *app, fe_vec2 at);
void fe_test_drag(fe_app *app, fe_vec2 from, fe_vec2 to, int button, SDL_Keymod mods);
void fe_test_wheel(fe_app *app, fe_vec2 at, int steps);
void fe_test_key(fe_app *app, SDL_Keycode key, SDL_Keymod mods);
void fe_test_type(fe_app *app, const char *text);

/* Add a node through the palette: Tab at `at`, type filter, Enter.
 * Returns the new node's id (the selection's active one), malloc'ed. */
char *fe_test_add_node(fe_app *app, fe_vec2 at, const char *filter);
/* Drag a wire from src.out_port to dst.in_port. */
void fe_test_connect(fe_app *app, const char *src, const char *out_port, const char *dst, const char *in_port);

/* Draw the window and write it to path as PNG; 0 or -1. */
int fe_test_screenshot(fe_app *app, const char *path);
/* The same for the canvas area only (goldens of the canvas do not change
 * with the side panels). */
int fe_test_screenshot_canvas(fe_app *app, const char *path);
/* Compare two PNGs: passes (0) when they have one size and at most
 * max_bad_fraction of the pixels differ by more than tolerance in a
 * channel; else 1 with a reason in msg (-1 when one cannot be read).
 * With FE_UPDATE_GOLDEN=1, actual is copied over golden instead. */
int fe_test_png_compare(const char *actual, const char *golden, int tolerance, double max_bad_fraction, char *msg,
                        size_t msg_size);

/* Write a graph file for a test and remove an autosave an earlier run
 * left beside it (which the editor would offer to restore). */
void fe_test_write_graph(const char *path, const char *text);
/* Copy a graph of the source tree into dir (an edited graph autosaves
 * beside itself: never in the source tree); returns the copy's path,
 * malloc'ed. */
char *fe_test_copy_graph(const char *graph, const char *dir);
/* Read a whole file (malloc'ed, NUL-terminated) or NULL. */
char *fe_test_read_file(const char *path);

#endif
