/* The context's fields, shared by the modules of editor/ui only. */
#ifndef FE_UI_INTERNAL_H
#define FE_UI_INTERNAL_H

#include "fe_font.h"
#include "fe_text_field.h"
#include "fe_ui.h"

/* Drawn in this order; a popup's background goes below its items because
 * its size is known only after them. */
enum { FE_LAYER_BASE, FE_LAYER_POPUP_BG, FE_LAYER_POPUP, FE_LAYER_MODAL, FE_LAYER_TOOLTIP, FE_LAYER_COUNT };

enum {
    FE_MAX_IDS = 32,
    FE_MAX_CLIPS = 32,
    FE_MAX_COLUMNS = 16,
    FE_MAX_PANELS = 8,
    FE_MAX_INPUT = 64,
    FE_MAX_PANEL_STATES = 64,
    FE_MAX_PANEL_RECTS = 32,
    FE_ENTRY_CAP = 128,
};

/* One draw call: triangles with one texture (or none), or solid rects of
 * one colour, under one clip rect. */
typedef struct fe_batch {
    bool is_rects;  /* solid rects of one colour (SDL_RenderFillRects) */
    fe_color color; /* of the rects */
    int first_rect, rect_count;
    SDL_Texture *texture;
    bool opaque; /* no texture and every colour opaque: drawn without blending */
    SDL_Rect clip;
    int first_vertex, vertex_count;
    int first_index, index_count;
} fe_batch;

typedef struct fe_layer {
    SDL_Vertex *vertices;
    int vertex_count, vertex_capacity;
    int *indices;
    int index_count, index_capacity;
    fe_batch *batches;
    int batch_count, batch_capacity;
    SDL_FRect *rects;
    int rect_count, rect_capacity;
} fe_layer;

/* A key or a piece of typed text, in the order they came. */
typedef struct fe_input_item {
    bool is_text;
    SDL_Keycode key;
    SDL_Keymod mods;
    char text[SDL_TEXTINPUTEVENT_TEXT_SIZE];
} fe_input_item;

/* The layout cursor of the root or of a panel. */
typedef struct fe_layout {
    fe_rect body;     /* where widgets go (pixels) */
    float y;          /* top of the next row */
    float row_height; /* pixels */
    int columns, column;
    fe_ui_width widths[FE_MAX_COLUMNS];
    float column_x[FE_MAX_COLUMNS], column_w[FE_MAX_COLUMNS];
    float content_bottom;
} fe_layout;

typedef struct fe_panel_state {
    fe_id id;
    float scroll;
    float content_height;
} fe_panel_state;

typedef struct fe_panel {
    fe_id id;
    fe_rect rect;
    unsigned flags;
    fe_layout layout;
    fe_panel_state *state;
    int layer;
} fe_panel;

struct fe_ui {
    SDL_Renderer *renderer;
    fe_font *font, *mono;
    float scale;       /* sizes: pixels per point */
    bool scale_fixed;  /* set by fe_ui_set_scale, not re-measured */
    float pixel_ratio; /* drawable pixels per window point (mouse events) */
    fe_ui_style style;
    int width, height;
    uint64_t start_ticks;
    double time;
    uint64_t frame;

    /* drawing */
    bool antialias; /* lines and wires */
    fe_layer layers[FE_LAYER_COUNT];
    int layer;
    fe_rect clips[FE_MAX_CLIPS];
    int clip_depth;

    /* ids */
    fe_id id_stack[FE_MAX_IDS];
    int id_depth;
    fe_id hot, hot_next, active, focus;
    bool active_is_widget, active_seen, focus_seen;
    fe_id last_id;
    fe_rect last_rect;
    fe_id hover_id;
    double hover_since;

    /* input gathered by fe_ui_event for the next frame */
    float mouse_x, mouse_y, prev_mouse_x, prev_mouse_y;
    bool mouse_down[4], mouse_pressed[4], mouse_released[4], mouse_double[4];
    float wheel;
    SDL_Keymod mods;
    fe_input_item input[FE_MAX_INPUT];
    int input_count;
    char composition[SDL_TEXTEDITINGEVENT_TEXT_SIZE]; /* IME text being composed */

    /* what the previous frame covered (for capture and blocking) */
    fe_rect panel_rects[FE_MAX_PANEL_RECTS], prev_panel_rects[FE_MAX_PANEL_RECTS];
    int panel_rect_count, prev_panel_rect_count;
    fe_rect popup_rect, prev_popup_rect;
    bool modal_shown, prev_modal_shown;

    /* layout */
    fe_layout root;
    fe_panel panels[FE_MAX_PANELS];
    int panel_depth;
    fe_panel_state panel_states[FE_MAX_PANEL_STATES];
    int panel_state_count;

    /* text editing: the field (or typed number) whose state is held */
    fe_id edit_id;
    fe_text_edit edit;
    float edit_scroll;           /* pixels the text is shifted left to show the caret */
    fe_id blurred_id;            /* lost the focus; reports ENDED when next drawn */
    fe_id entry_id;              /* a number or slider in typed entry */
    fe_id tab_from;              /* the focus when the frame began */
    bool focus_next, focus_prev; /* Tab / Shift+Tab seen this frame */
    fe_id first_focusable, prev_focusable, last_focusable;
    bool focus_taken_this_frame;
    double caret_time;
    char entry[FE_ENTRY_CAP]; /* typed entry of a number or slider */
    bool drag_began;          /* the active drag reported BEGAN */
    bool drag_moved;          /* a number drag passed the threshold */
    double drag_start_value;
    float drag_start_x;

    /* popups and the modal */
    fe_id popup_id;
    bool popup_opening; /* opened this frame: ignore this frame's click */
    float popup_x, popup_y, popup_w;
    int saved_layer, saved_clip_depth;
    bool in_popup;
    fe_layout popup_layout;
    fe_layout saved_layout; /* the layout a popup interrupted */
    bool in_modal;
    fe_id dropdown_closing; /* pressed while its list was open */
};

/* The layout in use (the popup's, the innermost panel's or the root). */
fe_layout *fe_ui_layout(fe_ui *ui);
/* Whether the mouse may hover an item in the current context (not under a
 * popup, a modal, or, for canvas items, a panel). */
bool fe_ui_hover_allowed(const fe_ui *ui, bool canvas_item);
/* A widget's interaction with the left button (FE_UI_HOVERED ... flags). */
unsigned fe_ui_widget_interact(fe_ui *ui, fe_id id, fe_rect r);
/* The shown part of a label (up to "##"). */
size_t fe_ui_label_length(const char *label);
/* Draws len bytes of text vertically centred in r (and centred across it). */
void fe_ui_text_in(fe_ui *ui, fe_rect r, const char *text, size_t len, fe_color c, bool centre);
/* Replaces the clip (not intersected) until fe_draw_pop_clip: popups and
 * the modal are not clipped by the panel they were opened from. */
void fe_draw_push_clip_absolute(fe_ui *ui, fe_rect r);
/* Lines of text wrapped to max_w pixels: fills starts/lengths (at most
 * max_lines) and returns the count. */
int fe_ui_wrap(fe_ui *ui, int px, const char *text, float max_w, size_t *starts, size_t *lengths, int max_lines);
/* Opens the popup id at (x, y) with a width in pixels (0: its own). */
void fe_ui_open_popup_id(fe_ui *ui, fe_id id, float x, float y, float w);
bool fe_ui_popup_begin_id(fe_ui *ui, fe_id id, float width_px);
/* Registers a keyboard-focusable item in Tab order; true when Tab moved
 * the focus to it this frame. */
bool fe_ui_focus_order(fe_ui *ui, fe_id id);
/* Resets the draw lists for a new frame / sends them to the renderer. */
void fe_draw_reset(fe_ui *ui);
void fe_draw_flush(fe_ui *ui);
void fe_draw_free(fe_ui *ui);

#endif
