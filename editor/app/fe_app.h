/*
 * fe_app.h — the editor's window: one SDL window and renderer, the widget
 * layer, the plugin registry, the document with its history and selection,
 * the evaluator, and the panels the window lays out.
 *
 * One call of fe_app_frame is one iteration of the editor's loop: pending
 * SDL events are read and mapped to commands on the model, then the window
 * is drawn.  Tests push real SDL events and step the loop with it.
 *
 * The panels owned by other modules are called by the app each frame as
 *   fe_params_panel(app, rect), fe_curve_panel(app, rect),
 *   fe_layout_panel(app, rect), fe_preview_panel(app, rect)
 * with the rectangle (an fe_rect of fe_draw.h, drawable pixels) they may
 * draw in; they read and edit
 * app->doc (through app->history for undo) and app->selection.
 */
#ifndef FE_APP_H
#define FE_APP_H

#include <SDL.h>
#include <stddef.h>
#include <stdint.h>

#include "fe_canvas_view.h"
#include "fe_draw.h"
#include "fg_error.h"
#include "fg_registry.h"

struct fe_ui;
struct fe_doc;
struct fe_history;
struct fe_selection;
struct fe_recovery;
struct fe_eval;
struct fe_eval_result;
struct fe_preview; /* owned by the preview module       */
struct fe_panels;  /* state the side panels keep, theirs */
struct fe_canvas;  /* the canvas's interaction state     */
struct fe_palette; /* the add-node search palette         */
struct fe_files;   /* open/save prompts, recent files     */

typedef struct fe_app {
    SDL_Window *window;
    SDL_Renderer *renderer;
    struct fe_ui *ui;
    float scale;       /* drawable pixels per window point     */
    int width, height; /* drawable size in pixels              */

    fg_registry *reg;
    struct fe_doc *doc;
    struct fe_history *history;
    struct fe_selection *selection;
    struct fe_recovery *recovery;
    struct fe_eval *eval;
    /* The newest finished evaluation (owned by the evaluator; NULL until
     * the first one) and the document revision last submitted. */
    struct fe_eval_result *result;
    uint64_t submitted_revision;

    /* The node the side panels show: the last one clicked or added
     * (malloc'ed id, or NULL). */
    char *active_node;

    struct fe_preview *preview;
    struct fe_panels *panels;
    struct fe_canvas *canvas;
    struct fe_palette *palette;
    struct fe_files *files;
    int help_open; /* the F1 overlay                       */
    int show_minimap;
    fe_canvas_view view;

    /* Problems shown in the error list (open errors, validation, failed
     * nodes); a click on one with a node in its path frames that node. */
    fg_diags errors;
    fg_diags open_errors;                 /* what opening the file said           */
    uint64_t validated_revision;          /* graph revision errors were made for  */
    struct fe_eval_result *listed_result; /* the result errors list      */

    /* One line under the canvas: the last message (open errors, a refused
     * wire, "saved"), until status_until (SDL_GetTicks ms). */
    char status[512];
    uint32_t status_until;

    int quit_requested; /* the window was asked to close        */
    int done;           /* fe_app_frame returns 0 from now on   */
} fe_app;

/* Open the editor.  argv as main gets it: [--size WxH] [--no-eval]
 * [--hidden] [GRAPH].  GRAPH missing: an empty graph.  A graph that does
 * not open leaves an empty document and says why in the status line and
 * the error list (the editor still starts).  NULL when the window cannot
 * be made or an argument is wrong; then err holds a one-line reason. */
fe_app *fe_app_new(int argc, char **argv, char *err, size_t err_size);
/* One iteration: events → model commands → draw → present.  Returns 1
 * while the editor runs, 0 once it is to exit (quit confirmed). */
int fe_app_frame(fe_app *app);
void fe_app_free(fe_app *app);
/* Draw the window into the renderer without presenting it (screenshots
 * read it back with SDL_RenderReadPixels). */
void fe_app_draw(fe_app *app);

/* Show msg in the status line for `seconds` (printf-style). */
void fe_app_status(fe_app *app, double seconds, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
