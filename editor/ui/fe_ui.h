/* fe_ui: the editor's immediate-mode widget layer over SDL_Renderer and
 * SDL2_ttf.
 *
 * A frame:
 *     while (SDL_PollEvent(&e)) fe_ui_event(ui, &e);
 *     fe_ui_begin(ui, width_px, height_px);
 *     ... canvas drawing (fe_draw_*), panels and widgets ...
 *     fe_ui_end(ui);                        (renders everything)
 *     SDL_RenderPresent(renderer);
 *
 * Coordinates given to fe_draw_* and to panels are drawable pixels; sizes in
 * the layout (row heights, column widths) are points, multiplied by the
 * scale (drawable pixels per window point) so the UI keeps its size on a
 * HiDPI screen.
 *
 * Widgets are identified by hashing their label (text after "##" is hashed
 * but not shown: "Apply##3") under the id stack.  The hot item is the one
 * under the mouse, the active item the one being pressed, dragged or edited;
 * a text field holds the keyboard focus. */
#ifndef FE_UI_H
#define FE_UI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <SDL.h>

#include "fe_draw.h"

typedef uint32_t fe_id;

/* ---- Context ---- */

/* Opens DejaVu Sans (and Sans Mono for numbers).  scale is drawable pixels
 * per window point; pass 0 to measure it from the renderer's window.
 * Returns NULL, with SDL_GetError() set, when TTF or the font fails. */
fe_ui *fe_ui_new(SDL_Renderer *renderer, float scale);
void fe_ui_free(fe_ui *ui);
SDL_Renderer *fe_ui_renderer(fe_ui *ui);

/* Feeds one SDL event (mouse, wheel, keys, text input, IME editing, window
 * size or display changes, which re-measure the scale). */
void fe_ui_event(fe_ui *ui, const SDL_Event *e);
/* Starts a frame of width x height drawable pixels. */
void fe_ui_begin(fe_ui *ui, int width, int height);
/* Ends the frame: renders every layer to the renderer. */
void fe_ui_end(fe_ui *ui);

float fe_ui_scale(const fe_ui *ui);
/* Overrides the measured scale (e.g. a user zoom of the whole UI). */
void fe_ui_set_scale(fe_ui *ui, float scale);
/* Re-measures the scale from SDL_GetRendererOutputSize / SDL_GetWindowSize. */
void fe_ui_update_scale(fe_ui *ui);
/* Points to drawable pixels (rounded). */
float fe_ui_px(const fe_ui *ui, float points);
/* The text size of the widgets, in pixels (base size in points x scale). */
int fe_ui_font_px(const fe_ui *ui);
/* Seconds since fe_ui_new, as seen at fe_ui_begin (drives tooltips,
 * double clicks, the caret blink). */
double fe_ui_time(const fe_ui *ui);

/* Colours and sizes (points) of the widgets; change them between frames. */
typedef struct fe_ui_style {
    float font_size;     /* points */
    float item_height;   /* points: a row of widgets */
    float padding;       /* points: inside widgets and panels */
    float spacing;       /* points: between widgets */
    float rounding;      /* points: corner radius */
    float scrollbar;     /* points: scrollbar width */
    float tooltip_delay; /* seconds */
    fe_color text, text_dim, panel, panel_border, item, item_hot, item_active, accent, selection, caret, popup, overlay,
        tooltip;
} fe_ui_style;

fe_ui_style *fe_ui_style_get(fe_ui *ui);

/* The glyph cache: pixel sizes alive (bounded, least recently used ones
 * dropped at fe_ui_begin) and atlas textures made so far (both fonts). */
void fe_ui_text_cache_stats(const fe_ui *ui, int *sizes_alive, int *textures_made);

/* ---- Ids ---- */
fe_id fe_ui_id(fe_ui *ui, const char *str);
fe_id fe_ui_id_int(fe_ui *ui, int n);
void fe_ui_push_id(fe_ui *ui, const char *str);
void fe_ui_push_id_int(fe_ui *ui, int n);
void fe_ui_pop_id(fe_ui *ui);

fe_id fe_ui_hot_id(const fe_ui *ui);
fe_id fe_ui_active_id(const fe_ui *ui);
fe_id fe_ui_focus_id(const fe_ui *ui);
bool fe_ui_is_hot(const fe_ui *ui, fe_id id);
bool fe_ui_is_active(const fe_ui *ui, fe_id id);
void fe_ui_set_active(fe_ui *ui, fe_id id); /* 0 clears */
void fe_ui_set_focus(fe_ui *ui, fe_id id);  /* 0 clears */

/* A custom item (e.g. a node on the canvas): makes id hot when the mouse is
 * over r and nothing else holds the mouse, and active while pressed on it.
 * Returns FE_UI_* flags (HOVERED, PRESSED, CLICKED, DRAGGING, RELEASED). */
unsigned fe_ui_item(fe_ui *ui, fe_id id, fe_rect r);
/* The same for a custom widget inside a panel (a curve plot, a layout
 * face): the panel does not block it, popups and modals do, and while it
 * is active the mouse counts as captured. */
unsigned fe_ui_panel_item(fe_ui *ui, fe_id id, fe_rect r);

/* ---- Input as the frame sees it ---- */
enum {
    FE_MOUSE_LEFT = 1,
    FE_MOUSE_MIDDLE = 2,
    FE_MOUSE_RIGHT = 3,
};
void fe_ui_mouse(const fe_ui *ui, float *x, float *y); /* drawable pixels */
void fe_ui_mouse_delta(const fe_ui *ui, float *dx, float *dy);
bool fe_ui_mouse_down(const fe_ui *ui, int button);
bool fe_ui_mouse_pressed(const fe_ui *ui, int button);  /* this frame */
bool fe_ui_mouse_released(const fe_ui *ui, int button); /* this frame */
bool fe_ui_mouse_double_clicked(const fe_ui *ui, int button);
float fe_ui_wheel(const fe_ui *ui); /* y steps this frame */
SDL_Keymod fe_ui_mods(const fe_ui *ui);
/* A key pressed this frame (repeats count), by keycode. */
bool fe_ui_key_pressed(const fe_ui *ui, SDL_Keycode key);

/* True when the widgets hold the mouse (it is over a panel, a popup or a
 * modal, or an item is active) or the keyboard (a text field has focus, a
 * popup or a modal is open): the canvas then leaves that input alone.  They
 * include the previous frame's panels, so the canvas drawn first in a frame
 * sees them. */
bool fe_ui_mouse_captured(const fe_ui *ui);
bool fe_ui_keyboard_captured(const fe_ui *ui);

/* ---- Layout ---- */

/* A column width: fixed points, a fraction of the row, or an equal share of
 * what is left. */
typedef struct fe_ui_width {
    enum { FE_UI_FIXED, FE_UI_FRACTION, FE_UI_FILL } kind;
    float value;
} fe_ui_width;

static inline fe_ui_width fe_ui_fixed(float points) {
    fe_ui_width w = {FE_UI_FIXED, points};
    return w;
}
static inline fe_ui_width fe_ui_frac(float fraction) {
    fe_ui_width w = {FE_UI_FRACTION, fraction};
    return w;
}
static inline fe_ui_width fe_ui_fill(void) {
    fe_ui_width w = {FE_UI_FILL, 1};
    return w;
}

enum {
    FE_PANEL_NO_BACKGROUND = 1u << 0, /* draw no background or border */
    FE_PANEL_NO_SCROLL = 1u << 1,     /* no scrollbar, the wheel is not used */
};

/* A panel: a rectangle in drawable pixels with its own layout cursor, clip
 * and vertical scroll (the wheel over it, a scrollbar when its content is
 * taller).  The mouse over a panel is captured. */
void fe_ui_panel_begin(fe_ui *ui, const char *id, fe_rect r, unsigned flags);
void fe_ui_panel_end(fe_ui *ui);

/* The following widgets go into rows of n columns (widths copied); a new
 * row of the same shape starts when one is full.  height 0 = the style's
 * item height.  Outside a panel the layout covers the whole frame. */
void fe_ui_row(fe_ui *ui, int n, const fe_ui_width *widths, float height);
/* Takes the next cell (for custom drawing inside the layout). */
fe_rect fe_ui_next_cell(fe_ui *ui);
/* Vertical space in points. */
void fe_ui_space(fe_ui *ui, float points);
/* The rectangle of the last widget, and whether the mouse is over it. */
fe_rect fe_ui_last_rect(const fe_ui *ui);
bool fe_ui_last_hovered(const fe_ui *ui);

/* ---- Widgets ---- */

/* Flags returned by widgets that can be dragged or edited. */
enum {
    FE_UI_CHANGED = 1u << 0,  /* the value changed this frame */
    FE_UI_BEGAN = 1u << 1,    /* first change of a drag or typed entry: begin an undo step */
    FE_UI_ENDED = 1u << 2,    /* the drag or entry that BEGAN is over: end the undo step */
    FE_UI_SUBMIT = 1u << 3,   /* Enter in a text field */
    FE_UI_HOVERED = 1u << 4,  /* fe_ui_item: the mouse is over it */
    FE_UI_PRESSED = 1u << 5,  /* fe_ui_item: pressed this frame */
    FE_UI_CLICKED = 1u << 6,  /* fe_ui_item: released over it */
    FE_UI_DRAGGING = 1u << 7, /* fe_ui_item: held */
    FE_UI_RELEASED = 1u << 8, /* fe_ui_item: released this frame */
};

void fe_ui_label(fe_ui *ui, const char *text);
void fe_ui_labelf(fe_ui *ui, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A dimmed label (a caption or a unit). */
void fe_ui_label_dim(fe_ui *ui, const char *text);
/* A bold-ish section heading with a line under it. */
void fe_ui_heading(fe_ui *ui, const char *text);
bool fe_ui_button(fe_ui *ui, const char *label);
bool fe_ui_checkbox(fe_ui *ui, const char *label, bool *value);

/* A horizontal slider over [lo, hi]: click or drag sets the value, Shift
 * drags finely, double-click or Ctrl-click types a value.  fmt formats the
 * number ("%.2f").  BEGAN comes with the first change, ENDED on release
 * (or Enter/Escape/leaving a typed entry). */
unsigned fe_ui_slider(fe_ui *ui, const char *label, double *value, double lo, double hi, const char *fmt);
/* A number field: drag left/right changes by step per point (Shift: a tenth),
 * double-click or Ctrl-click types a value; clamped to [lo, hi] (lo > hi: no
 * limits). */
unsigned fe_ui_number(fe_ui *ui, const char *label, double *value, double lo, double hi, double step, const char *fmt);
/* A dropdown of n items; *index is the chosen one.  Returns true when the
 * user picked another item. */
bool fe_ui_dropdown(fe_ui *ui, const char *label, int *index, const char *const *items, int n);
/* A single-line text field editing buf (NUL-terminated UTF-8, cap bytes).
 * CHANGED on every edit, SUBMIT on Enter, BEGAN when it takes the focus and
 * ENDED when it loses it. */
unsigned fe_ui_text_field(fe_ui *ui, const char *label, char *buf, size_t cap);

/* A tooltip for the last widget, shown after the mouse rests on it. */
void fe_ui_tooltip(fe_ui *ui, const char *text);

/* ---- Popups, menus, modal dialogs ---- */

/* Opens the popup id at the mouse (a context menu) or at (x, y) pixels. */
void fe_ui_open_popup(fe_ui *ui, const char *id);
void fe_ui_open_popup_at(fe_ui *ui, const char *id, float x, float y);
bool fe_ui_popup_is_open(fe_ui *ui, const char *id);
void fe_ui_close_popup(fe_ui *ui);
/* If popup id is open, begins it (true) and the widgets that follow go in
 * it until fe_ui_popup_end; a click outside or Escape closes it. */
bool fe_ui_popup_begin(fe_ui *ui, const char *id, float width_points);
void fe_ui_popup_end(fe_ui *ui);
/* A menu entry (shortcut text on the right, may be NULL); true when
 * chosen, which closes the popup. */
bool fe_ui_menu_item(fe_ui *ui, const char *label, const char *shortcut);

/* A modal dialog: called every frame while the question stands.  Blocks
 * the input of everything else.  Returns the index of the button chosen
 * (Enter = 0, Escape = n - 1), or -1 while the user has not answered. */
int fe_ui_modal(fe_ui *ui, const char *title, const char *message, const char *const *buttons, int n);

#endif
