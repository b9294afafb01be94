/*
 * fe_keys.h — the keyboard shortcuts (Blender/ComfyUI habits where they
 * exist) and the commands they run; the same table feeds the F1 help.
 */
#ifndef FE_KEYS_H
#define FE_KEYS_H

#include <SDL.h>

#include "fe_app.h"

typedef struct fe_shortcut {
    const char *keys; /* as shown: "Ctrl+Shift+Z"                 */
    const char *what; /* "Redo"                                   */
} fe_shortcut;

/* The table shown by the help overlay (mouse gestures included). */
size_t fe_shortcut_count(void);
const fe_shortcut *fe_shortcut_at(size_t i);

/* A key press for the window (palette and prompts closed): runs its
 * command; 1 when the key is a shortcut. */
int fe_keys_event(fe_app *app, const SDL_Event *e);

/* The commands, also for menus and tests. */
void fe_cmd_delete(fe_app *app);
void fe_cmd_duplicate(fe_app *app);
void fe_cmd_copy(fe_app *app);
void fe_cmd_paste(fe_app *app);
void fe_cmd_undo(fe_app *app);
void fe_cmd_redo(fe_app *app);
void fe_cmd_select_all(fe_app *app);
void fe_cmd_toggle_collapse(fe_app *app);
void fe_cmd_add_frame(fe_app *app);
/* Space released without panning: play or pause the preview. */
void fe_cmd_play(fe_app *app);

#endif
