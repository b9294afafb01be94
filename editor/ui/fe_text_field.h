/* fe_text_field: the editing state of a single-line UTF-8 text field (caret,
 * selection, insert and delete by code point, word moves, clipboard) over a
 * caller's fixed-size buffer.  No drawing: fe_ui draws it. */
#ifndef FE_TEXT_FIELD_H
#define FE_TEXT_FIELD_H

#include <stdbool.h>
#include <stddef.h>

#include <SDL.h>

/* Caret and anchor are byte offsets on code point boundaries; the selection
 * is the range between them. */
typedef struct fe_text_edit {
    size_t caret, anchor;
} fe_text_edit;

/* Keeps caret and anchor inside buf and on boundaries (after the caller
 * changed buf). */
void fe_text_clamp(fe_text_edit *st, const char *buf);
bool fe_text_has_selection(const fe_text_edit *st);
void fe_text_selection(const fe_text_edit *st, size_t *start, size_t *end);
void fe_text_select_all(fe_text_edit *st, const char *buf);

/* Replaces the selection with s (as many whole code points as fit in cap,
 * NUL included; newlines and tabs become spaces).  True when buf changed. */
bool fe_text_insert(fe_text_edit *st, char *buf, size_t cap, const char *s);
bool fe_text_delete_selection(fe_text_edit *st, char *buf);
/* Deletes the selection, or the code point (word with ctrl) before / after
 * the caret. */
bool fe_text_backspace(fe_text_edit *st, char *buf, bool word);
bool fe_text_delete(fe_text_edit *st, char *buf, bool word);

/* Caret moves; extend keeps the anchor (Shift). */
void fe_text_left(fe_text_edit *st, const char *buf, bool word, bool extend);
void fe_text_right(fe_text_edit *st, const char *buf, bool word, bool extend);
void fe_text_home(fe_text_edit *st, bool extend);
void fe_text_end(fe_text_edit *st, const char *buf, bool extend);

/* Clipboard through SDL_SetClipboardText/SDL_GetClipboardText; when SDL
 * refuses (no clipboard in the video driver), a process-local copy. */
bool fe_text_copy(const fe_text_edit *st, const char *buf);
bool fe_text_cut(fe_text_edit *st, char *buf);
bool fe_text_paste(fe_text_edit *st, char *buf, size_t cap);
/* Where the last copy went: true = SDL's clipboard, false = the fallback. */
bool fe_text_clipboard_is_sdl(void);

/* What a key did to the field. */
typedef enum fe_text_key_result {
    FE_TEXT_KEY_IGNORED, /* not an editing key */
    FE_TEXT_KEY_MOVED,   /* caret or selection moved, text unchanged */
    FE_TEXT_KEY_EDITED,  /* text changed */
} fe_text_key_result;

/* Applies an editing key (arrows, Home/End, Backspace/Delete, Ctrl+A/C/X/V,
 * Ctrl+arrows by word).  Enter, Escape and Tab are left to the caller. */
fe_text_key_result fe_text_key(fe_text_edit *st, char *buf, size_t cap, SDL_Keycode key, SDL_Keymod mods);

#endif
