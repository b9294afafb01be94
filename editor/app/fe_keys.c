/* fe_keys.c — shortcuts and the commands they run. */
#include "fe_keys.h"

#include <stdlib.h>
#include <string.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_files.h"
#include "fe_history.h"
#include "fe_node_draw.h"
#include "fe_palette.h"
#include "fe_selection.h"
#include "fe_preview.h"

static const fe_shortcut shortcuts[] = {
    {"Tab, Shift+A", "Add a node (search palette)"},
    {"X, Delete", "Delete the selected nodes"},
    {"Ctrl+D", "Duplicate the selected nodes"},
    {"Ctrl+C, Ctrl+V", "Copy, paste (graph JSON on the clipboard)"},
    {"Ctrl+Z", "Undo"},
    {"Ctrl+Shift+Z, Ctrl+Y", "Redo"},
    {"Ctrl+A", "Select every node"},
    {"H, double-click", "Collapse or expand the selected nodes"},
    {"Ctrl+G", "Frame the selected nodes with a comment"},
    {"Home", "Frame all nodes"},
    {"F", "Frame the selected nodes"},
    {"M", "Show or hide the minimap"},
    {"Space", "Play or pause the preview"},
    {"Left, Right", "Step the preview a frame"},
    {"Ctrl+N", "New graph"},
    {"Ctrl+O", "Open a graph (path prompt, Tab completes)"},
    {"Ctrl+S", "Save"},
    {"Ctrl+Shift+S", "Save as"},
    {"Ctrl+R", "Revert to the saved file"},
    {"Ctrl+Q", "Quit (asks about unsaved changes)"},
    {"F1", "Show or hide this help"},
    {"Wheel", "Zoom about the cursor"},
    {"Middle drag, Space+drag", "Pan"},
    {"Drag on empty canvas", "Box select (Shift adds, Ctrl toggles)"},
    {"Shift/Ctrl+click", "Add to / toggle in the selection"},
    {"Drag a node", "Move (snaps to the grid; Esc cancels)"},
    {"Drag port to port", "Connect (incompatible types say why)"},
    {"Drag off an input, Alt+click", "Disconnect it"},
    {"Drop a wire on empty canvas", "Add a node that takes it"},
};

size_t fe_shortcut_count(void) { return sizeof shortcuts / sizeof shortcuts[0]; }
const fe_shortcut *fe_shortcut_at(size_t i) { return i < fe_shortcut_count() ? &shortcuts[i] : NULL; }

/* A copy of the selection's ids (the selection changes while they are
 * used); free with free_ids. */
static char **selected_ids(const fe_app *app, size_t *n) {
    *n = fe_selection_count(app->selection);
    char **ids = calloc(*n ? *n : 1, sizeof *ids);
    for (size_t i = 0; ids && i < *n; i++) ids[i] = fg_strdup(fe_selection_at(app->selection, i));
    return ids;
}

static void free_ids(char **ids, size_t n) {
    for (size_t i = 0; ids && i < n; i++) free(ids[i]);
    free(ids);
}

void fe_cmd_delete(fe_app *app) {
    size_t n;
    char **ids = selected_ids(app, &n);
    if (!ids || !n) {
        free_ids(ids, n);
        return;
    }
    fe_history_begin(app->history, app->doc, n == 1 ? "Delete node" : "Delete nodes");
    fe_doc_remove_nodes(app->doc, (const char *const *)ids, n);
    fe_history_end(app->history, app->doc);
    fe_selection_prune(app->selection, app->doc);
    free_ids(ids, n);
}

void fe_cmd_duplicate(fe_app *app) {
    size_t n;
    char **ids = selected_ids(app, &n);
    if (ids && n) {
        fe_selection *created = fe_selection_new();
        fe_history_begin(app->history, app->doc, "Duplicate");
        if (fe_doc_duplicate(app->doc, (const char *const *)ids, n, created) == 0) {
            fe_selection_clear(app->selection);
            for (size_t i = 0; i < fe_selection_count(created); i++)
                fe_selection_add(app->selection, fe_selection_at(created, i));
        }
        fe_history_end(app->history, app->doc);
        fe_selection_free(created);
    }
    free_ids(ids, n);
}

void fe_cmd_copy(fe_app *app) {
    size_t n;
    char **ids = selected_ids(app, &n);
    char *text = ids && n ? fe_doc_copy(app->doc, (const char *const *)ids, n) : NULL;
    if (text && SDL_SetClipboardText(text) == 0) fe_app_status(app, 3, "copied %zu node%s", n, n == 1 ? "" : "s");
    else if (n) fe_app_status(app, 5, "cannot copy: %s", text ? SDL_GetError() : "out of memory");
    free(text);
    free_ids(ids, n);
}

void fe_cmd_paste(fe_app *app) {
    char *text = SDL_GetClipboardText();
    if (!text || !text[0]) {
        SDL_free(text);
        fe_app_status(app, 3, "the clipboard is empty");
        return;
    }
    fe_vec2 at = fe_snap2(fe_canvas_mouse_world(app), FE_GRID);
    fe_selection *created = fe_selection_new();
    fg_diags d = {0};
    fe_history_begin(app->history, app->doc, "Paste");
    if (fe_doc_paste(app->doc, text, at.x, at.y, created, &d) == 0) {
        fe_selection_clear(app->selection);
        for (size_t i = 0; i < fe_selection_count(created); i++)
            fe_selection_add(app->selection, fe_selection_at(created, i));
    } else {
        char *why = d.count ? fg_diag_format(&d.items[0]) : NULL;
        fe_app_status(app, 6, "cannot paste: the clipboard holds no graph (%s)", why ? why : "not JSON");
        free(why);
    }
    fe_history_end(app->history, app->doc);
    fg_diags_free(&d);
    fe_selection_free(created);
    SDL_free(text);
}

static void after_history(fe_app *app) {
    fe_selection_prune(app->selection, app->doc);
    fe_canvas_reset(app);
}

void fe_cmd_undo(fe_app *app) {
    const char *label = fe_history_undo_label(app->history);
    char *copy = label ? fg_strdup(label) : NULL;
    if (fe_history_undo(app->history, app->doc) == 0) fe_app_status(app, 2, "undo %s", copy ? copy : "");
    free(copy);
    after_history(app);
}

void fe_cmd_redo(fe_app *app) {
    const char *label = fe_history_redo_label(app->history);
    char *copy = label ? fg_strdup(label) : NULL;
    if (fe_history_redo(app->history, app->doc) == 0) fe_app_status(app, 2, "redo %s", copy ? copy : "");
    free(copy);
    after_history(app);
}

void fe_cmd_select_all(fe_app *app) {
    fe_selection_clear(app->selection);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++)
        fe_selection_add(app->selection, fe_doc_node_id(app->doc, i));
}

void fe_cmd_toggle_collapse(fe_app *app) {
    size_t n;
    char **ids = selected_ids(app, &n);
    if (ids && n) {
        int collapse = !fe_doc_node_collapsed(app->doc, ids[n - 1]);
        fe_history_begin(app->history, app->doc, collapse ? "Collapse" : "Expand");
        for (size_t i = 0; i < n; i++) fe_doc_set_collapsed(app->doc, ids[i], collapse);
        fe_history_end(app->history, app->doc);
    }
    free_ids(ids, n);
}

void fe_cmd_add_frame(fe_app *app) {
    size_t n = fe_selection_count(app->selection);
    if (!n) return;
    fe_box all = fe_node_box(app->doc, fe_selection_at(app->selection, 0));
    for (size_t i = 1; i < n; i++) all = fe_box_union(all, fe_node_box(app->doc, fe_selection_at(app->selection, i)));
    fe_frame f = {"Comment", all.x - 20, all.y - 40, all.w + 40, all.h + 80};
    fe_history_begin(app->history, app->doc, "Add frame");
    fe_doc_add_frame(app->doc, &f);
    fe_history_end(app->history, app->doc);
}

static void preview_key(fe_app *app, SDL_Keycode key) {
    if (!app->preview) return;
    if (key == SDLK_SPACE) fe_preview_toggle_play(app->preview);
    else fe_preview_step(app->preview, key == SDLK_LEFT ? -1 : 1);
}

void fe_cmd_play(fe_app *app) { preview_key(app, SDLK_SPACE); }

int fe_keys_event(fe_app *app, const SDL_Event *e) {
    if (e->type != SDL_KEYDOWN) return 0;
    SDL_Keycode k = e->key.keysym.sym;
    SDL_Keymod m = (SDL_Keymod)e->key.keysym.mod;
    int ctrl = (m & KMOD_CTRL) != 0, shift = (m & KMOD_SHIFT) != 0;
    if (ctrl) {
        switch (k) {
        case SDLK_z: shift ? fe_cmd_redo(app) : fe_cmd_undo(app); return 1;
        case SDLK_y: fe_cmd_redo(app); return 1;
        case SDLK_d: fe_cmd_duplicate(app); return 1;
        case SDLK_c: fe_cmd_copy(app); return 1;
        case SDLK_v: fe_cmd_paste(app); return 1;
        case SDLK_a: fe_cmd_select_all(app); return 1;
        case SDLK_g: fe_cmd_add_frame(app); return 1;
        case SDLK_n: fe_files_request(app, FE_ACT_NEW, NULL); return 1;
        case SDLK_o: fe_files_prompt_open(app); return 1;
        case SDLK_s: shift ? fe_files_prompt_save_as(app) : (void)fe_files_save(app); return 1;
        case SDLK_r: fe_files_request(app, FE_ACT_REVERT, NULL); return 1;
        case SDLK_q: fe_files_request(app, FE_ACT_QUIT, NULL); return 1;
        default: return 0;
        }
    }
    switch (k) {
    case SDLK_TAB: fe_palette_open(app, fe_canvas_mouse_world(app)); return 1;
    case SDLK_a:
        if (!shift) return 0;
        fe_palette_open(app, fe_canvas_mouse_world(app));
        return 1;
    case SDLK_x:
    case SDLK_DELETE: fe_cmd_delete(app); return 1;
    case SDLK_HOME: fe_canvas_frame_all(app); return 1;
    case SDLK_f: fe_canvas_frame_selected(app); return 1;
    case SDLK_h: fe_cmd_toggle_collapse(app); return 1;
    case SDLK_m: app->show_minimap = !app->show_minimap; return 1;
    case SDLK_F1: app->help_open = !app->help_open; return 1;
    case SDLK_ESCAPE:
        if (!app->help_open) return 0;
        app->help_open = 0;
        return 1;
    case SDLK_SPACE: return 1; /* on release, unless it panned (fe_canvas) */
    case SDLK_LEFT:
    case SDLK_RIGHT: preview_key(app, k); return 1;
    default: return 0;
    }
}
