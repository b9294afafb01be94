/* fe_ui: the context, input, ids, layout cursor, panels and the simple
 * widgets (label, button, checkbox).  The editing widgets are in
 * fe_widgets.c, popups and the modal in fe_popup.c. */
#include "fe_ui.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <SDL_ttf.h>

#include "fe_ui_internal.h"

#define FE_FONT_SANS "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#define FE_FONT_MONO "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"
enum { FE_FONT_SIZES_KEPT = 24 }; /* per font; a zoom sweep touches many */

static fe_ui_style default_style(void) {
    fe_ui_style s = {
        .font_size = 13,
        .item_height = 22,
        .padding = 6,
        .spacing = 4,
        .rounding = 4,
        .scrollbar = 8,
        .tooltip_delay = 0.5f,
        .text = {225, 225, 225, 255},
        .text_dim = {150, 150, 150, 255},
        .panel = {40, 40, 43, 255},
        .panel_border = {22, 22, 24, 255},
        .item = {62, 62, 66, 255},
        .item_hot = {78, 78, 84, 255},
        .item_active = {50, 110, 180, 255},
        .accent = {72, 132, 210, 255},
        .selection = {60, 110, 175, 160},
        .caret = {240, 240, 240, 255},
        .popup = {32, 32, 35, 255},
        .overlay = {0, 0, 0, 120},
        .tooltip = {20, 20, 22, 255},
    };
    return s;
}

/* ---- Context ---- */

fe_ui *fe_ui_new(SDL_Renderer *renderer, float scale) {
    if (!renderer) {
        SDL_SetError("fe_ui_new: no renderer");
        return NULL;
    }
    fe_ui *ui = calloc(1, sizeof *ui);
    if (!ui) {
        SDL_OutOfMemory();
        return NULL;
    }
    ui->renderer = renderer;
    ui->font = fe_font_open(renderer, FE_FONT_SANS, FE_FONT_SIZES_KEPT);
    ui->mono = ui->font ? fe_font_open(renderer, FE_FONT_MONO, FE_FONT_SIZES_KEPT) : NULL;
    if (!ui->font || !ui->mono) {
        const char *path = ui->font ? FE_FONT_MONO : FE_FONT_SANS;
        SDL_SetError("fe_ui_new: cannot open the font %s (package fonts-dejavu-core): %s", path, TTF_GetError());
        fe_ui_free(ui);
        return NULL;
    }
    ui->style = default_style();
    SDL_RendererInfo info;
    ui->antialias = SDL_GetRendererInfo(renderer, &info) == 0 && !(info.flags & SDL_RENDERER_SOFTWARE);
    ui->start_ticks = SDL_GetTicks64();
    ui->pixel_ratio = 1;
    ui->scale = 1;
    fe_ui_update_scale(ui);
    if (scale > 0) fe_ui_set_scale(ui, scale);
    SDL_GetRendererOutputSize(renderer, &ui->width, &ui->height);
    fe_draw_reset(ui);
    return ui;
}

void fe_ui_free(fe_ui *ui) {
    if (!ui) return;
    fe_draw_free(ui);
    fe_font_close(ui->font);
    fe_font_close(ui->mono);
    free(ui);
    /* TTF stays initialised: other contexts or the app may use it. */
}

SDL_Renderer *fe_ui_renderer(fe_ui *ui) { return ui->renderer; }

void fe_ui_update_scale(fe_ui *ui) {
    int pw = 0, ph = 0, ww = 0, wh = 0;
    SDL_Window *win = SDL_RenderGetWindow(ui->renderer);
    if (SDL_GetRendererOutputSize(ui->renderer, &pw, &ph) != 0 || !win) return;
    SDL_GetWindowSize(win, &ww, &wh);
    if (ww > 0 && pw > 0) ui->pixel_ratio = (float)pw / (float)ww;
    if (!ui->scale_fixed) ui->scale = ui->pixel_ratio;
}

float fe_ui_scale(const fe_ui *ui) { return ui->scale; }

void fe_ui_set_scale(fe_ui *ui, float scale) {
    if (scale > 0) {
        ui->scale = scale;
        ui->scale_fixed = true;
    }
}

float fe_ui_px(const fe_ui *ui, float points) { return roundf(points * ui->scale); }

int fe_ui_font_px(const fe_ui *ui) {
    int px = (int)lroundf(ui->style.font_size * ui->scale);
    return px < 6 ? 6 : px;
}

double fe_ui_time(const fe_ui *ui) { return ui->time; }

fe_ui_style *fe_ui_style_get(fe_ui *ui) { return &ui->style; }

void fe_ui_text_cache_stats(const fe_ui *ui, int *sizes_alive, int *textures_made) {
    if (sizes_alive) *sizes_alive = fe_font_sizes_alive(ui->font) + fe_font_sizes_alive(ui->mono);
    if (textures_made) *textures_made = fe_font_textures_made(ui->font) + fe_font_textures_made(ui->mono);
}

/* ---- Input ---- */

static void push_input(fe_ui *ui, const fe_input_item *item) {
    if (ui->input_count < FE_MAX_INPUT) ui->input[ui->input_count++] = *item;
}

static int button_index(Uint8 b) {
    return b == SDL_BUTTON_LEFT     ? FE_MOUSE_LEFT
           : b == SDL_BUTTON_MIDDLE ? FE_MOUSE_MIDDLE
           : b == SDL_BUTTON_RIGHT  ? FE_MOUSE_RIGHT
                                    : 0;
}

void fe_ui_event(fe_ui *ui, const SDL_Event *e) {
    switch (e->type) {
    case SDL_MOUSEMOTION:
        ui->mouse_x = (float)e->motion.x * ui->pixel_ratio;
        ui->mouse_y = (float)e->motion.y * ui->pixel_ratio;
        break;
    case SDL_MOUSEBUTTONDOWN:
    case SDL_MOUSEBUTTONUP: {
        int b = button_index(e->button.button);
        ui->mouse_x = (float)e->button.x * ui->pixel_ratio;
        ui->mouse_y = (float)e->button.y * ui->pixel_ratio;
        if (!b) break;
        if (e->type == SDL_MOUSEBUTTONDOWN) {
            ui->mouse_down[b] = true;
            ui->mouse_pressed[b] = true;
            if (e->button.clicks >= 2) ui->mouse_double[b] = true;
        } else {
            ui->mouse_down[b] = false;
            ui->mouse_released[b] = true;
        }
        break;
    }
    case SDL_MOUSEWHEEL: ui->wheel += e->wheel.preciseY != 0 ? e->wheel.preciseY : (float)e->wheel.y; break;
    case SDL_KEYDOWN: {
        fe_input_item item = {.is_text = false, .key = e->key.keysym.sym, .mods = (SDL_Keymod)e->key.keysym.mod};
        ui->mods = item.mods;
        push_input(ui, &item);
        break;
    }
    case SDL_KEYUP: ui->mods = (SDL_Keymod)e->key.keysym.mod; break;
    case SDL_TEXTINPUT: {
        fe_input_item item = {.is_text = true};
        snprintf(item.text, sizeof item.text, "%s", e->text.text);
        push_input(ui, &item);
        ui->composition[0] = '\0';
        break;
    }
    case SDL_TEXTEDITING: snprintf(ui->composition, sizeof ui->composition, "%s", e->edit.text); break;
    case SDL_WINDOWEVENT:
        if (e->window.event == SDL_WINDOWEVENT_FOCUS_LOST) {
            /* Releases and key-ups that happen elsewhere never arrive. */
            for (int b = 0; b < 4; b++)
                if (ui->mouse_down[b]) {
                    ui->mouse_down[b] = false;
                    ui->mouse_released[b] = true;
                }
            ui->mods = KMOD_NONE;
        }
        if (e->window.event == SDL_WINDOWEVENT_SIZE_CHANGED || e->window.event == SDL_WINDOWEVENT_DISPLAY_CHANGED ||
            e->window.event == SDL_WINDOWEVENT_RESIZED)
            fe_ui_update_scale(ui);
        break;
    case SDL_DISPLAYEVENT: fe_ui_update_scale(ui); break;
    default: break;
    }
}

void fe_ui_mouse(const fe_ui *ui, float *x, float *y) {
    if (x) *x = ui->mouse_x;
    if (y) *y = ui->mouse_y;
}

void fe_ui_mouse_delta(const fe_ui *ui, float *dx, float *dy) {
    if (dx) *dx = ui->mouse_x - ui->prev_mouse_x;
    if (dy) *dy = ui->mouse_y - ui->prev_mouse_y;
}

static bool valid_button(int b) { return b >= 1 && b <= 3; }

bool fe_ui_mouse_down(const fe_ui *ui, int b) { return valid_button(b) && ui->mouse_down[b]; }

bool fe_ui_mouse_pressed(const fe_ui *ui, int b) { return valid_button(b) && ui->mouse_pressed[b]; }

bool fe_ui_mouse_released(const fe_ui *ui, int b) { return valid_button(b) && ui->mouse_released[b]; }

bool fe_ui_mouse_double_clicked(const fe_ui *ui, int b) { return valid_button(b) && ui->mouse_double[b]; }

float fe_ui_wheel(const fe_ui *ui) { return ui->wheel; }

SDL_Keymod fe_ui_mods(const fe_ui *ui) { return ui->mods; }

bool fe_ui_key_pressed(const fe_ui *ui, SDL_Keycode key) {
    for (int i = 0; i < ui->input_count; i++)
        if (!ui->input[i].is_text && ui->input[i].key == key) return true;
    return false;
}

static bool in_any(const fe_rect *rects, int n, float x, float y) {
    for (int i = 0; i < n; i++)
        if (fe_rect_contains(rects[i], x, y)) return true;
    return false;
}

static bool popup_under_mouse(const fe_ui *ui) {
    return ui->popup_id && (fe_rect_contains(ui->prev_popup_rect, ui->mouse_x, ui->mouse_y) ||
                            fe_rect_contains(ui->popup_rect, ui->mouse_x, ui->mouse_y));
}

bool fe_ui_mouse_captured(const fe_ui *ui) {
    float x = ui->mouse_x, y = ui->mouse_y;
    return ui->prev_modal_shown || ui->modal_shown || (ui->active && ui->active_is_widget) || popup_under_mouse(ui) ||
           in_any(ui->prev_panel_rects, ui->prev_panel_rect_count, x, y) ||
           in_any(ui->panel_rects, ui->panel_rect_count, x, y);
}

bool fe_ui_keyboard_captured(const fe_ui *ui) {
    return ui->focus != 0 || ui->popup_id != 0 || ui->prev_modal_shown || ui->modal_shown;
}

bool fe_ui_hover_allowed(const fe_ui *ui, bool canvas_item) {
    if ((ui->prev_modal_shown || ui->modal_shown) && !ui->in_modal) return false;
    if (!ui->in_popup && popup_under_mouse(ui)) return false;
    if (canvas_item && in_any(ui->prev_panel_rects, ui->prev_panel_rect_count, ui->mouse_x, ui->mouse_y)) return false;
    return fe_rect_contains(fe_draw_clip((fe_ui *)ui), ui->mouse_x, ui->mouse_y);
}

/* ---- Frame ---- */

static void layout_init(fe_ui *ui, fe_layout *L, fe_rect body) {
    memset(L, 0, sizeof *L);
    L->body = body;
    L->y = body.y;
    L->content_bottom = body.y;
    fe_ui_width fill = fe_ui_fill();
    L->columns = 1;
    L->widths[0] = fill;
    L->column_x[0] = body.x;
    L->column_w[0] = body.w;
    L->row_height = fe_ui_px(ui, ui->style.item_height);
}

void fe_ui_begin(fe_ui *ui, int width, int height) {
    ui->width = width;
    ui->height = height;
    ui->frame++;
    ui->time = (double)(SDL_GetTicks64() - ui->start_ticks) / 1000.0;
    fe_font_frame(ui->font);
    fe_font_frame(ui->mono);
    fe_draw_reset(ui);

    ui->id_depth = 0;
    ui->hot = 0;
    ui->active_seen = false;
    ui->focus_seen = false;
    ui->last_id = 0;
    ui->last_rect = fe_rect_make(0, 0, 0, 0);

    memcpy(ui->prev_panel_rects, ui->panel_rects, sizeof ui->panel_rects);
    ui->prev_panel_rect_count = ui->panel_rect_count;
    ui->panel_rect_count = 0;
    ui->prev_popup_rect = ui->popup_rect;
    ui->popup_rect = fe_rect_make(0, 0, 0, 0);
    ui->prev_modal_shown = ui->modal_shown;
    ui->modal_shown = false;
    ui->in_popup = ui->in_modal = false;

    ui->focus_next = ui->focus_prev = false;
    ui->first_focusable = ui->prev_focusable = ui->last_focusable = 0;
    ui->focus_taken_this_frame = false;
    ui->tab_from = ui->focus;
    for (int i = 0; i < ui->input_count; i++)
        if (!ui->input[i].is_text && ui->input[i].key == SDLK_TAB && ui->focus) {
            if (ui->input[i].mods & KMOD_SHIFT) ui->focus_prev = true;
            else ui->focus_next = true;
        }

    float pad = fe_ui_px(ui, ui->style.padding);
    layout_init(ui, &ui->root, fe_rect_make(pad, pad, (float)width - 2 * pad, (float)height - 2 * pad));
    ui->panel_depth = 0;
}

static void clear_frame_input(fe_ui *ui) {
    for (int b = 0; b < 4; b++) {
        ui->mouse_pressed[b] = false;
        ui->mouse_released[b] = false;
        ui->mouse_double[b] = false;
    }
    ui->wheel = 0;
    ui->input_count = 0;
    ui->prev_mouse_x = ui->mouse_x;
    ui->prev_mouse_y = ui->mouse_y;
}

void fe_ui_end(fe_ui *ui) {
    /* An active item that was not drawn this frame is gone. */
    if (ui->active && !ui->active_seen) ui->active = 0;
    /* Tab past the last field wraps to the first, Shift+Tab before the
     * first to the last. */
    if (ui->focus_next && !ui->focus_taken_this_frame && ui->first_focusable && ui->focus == ui->tab_from)
        fe_ui_set_focus(ui, ui->first_focusable);
    if (ui->focus_prev && !ui->focus_taken_this_frame && ui->last_focusable && ui->focus == ui->tab_from)
        fe_ui_set_focus(ui, ui->last_focusable);
    /* A focused field that was not drawn this frame is gone. */
    if (ui->focus && !ui->focus_seen) fe_ui_set_focus(ui, 0);
    if (ui->hot != ui->hover_id) {
        ui->hover_id = ui->hot;
        ui->hover_since = ui->time;
    }
    if (!ui->modal_shown && ui->prev_modal_shown) ui->active = 0;
    fe_draw_flush(ui);
    clear_frame_input(ui);
    ui->popup_opening = false;
}

/* ---- Ids ---- */

static fe_id hash_bytes(fe_id seed, const void *data, size_t n) {
    const unsigned char *p = data;
    fe_id h = seed ? seed : 2166136261u;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 16777619u;
    }
    return h ? h : 1; /* 0 means "no item" */
}

static fe_id id_seed(const fe_ui *ui) { return ui->id_depth ? ui->id_stack[ui->id_depth - 1] : 0; }

fe_id fe_ui_id(fe_ui *ui, const char *str) { return hash_bytes(id_seed(ui), str, strlen(str)); }

fe_id fe_ui_id_int(fe_ui *ui, int n) { return hash_bytes(id_seed(ui), &n, sizeof n); }

static void push_id_value(fe_ui *ui, fe_id id) {
    if (ui->id_depth < FE_MAX_IDS) ui->id_stack[ui->id_depth++] = id;
}

void fe_ui_push_id(fe_ui *ui, const char *str) { push_id_value(ui, fe_ui_id(ui, str)); }

void fe_ui_push_id_int(fe_ui *ui, int n) { push_id_value(ui, fe_ui_id_int(ui, n)); }

void fe_ui_pop_id(fe_ui *ui) {
    if (ui->id_depth > 0) ui->id_depth--;
}

fe_id fe_ui_hot_id(const fe_ui *ui) { return ui->hot; }

fe_id fe_ui_active_id(const fe_ui *ui) { return ui->active; }

fe_id fe_ui_focus_id(const fe_ui *ui) { return ui->focus; }

bool fe_ui_is_hot(const fe_ui *ui, fe_id id) { return id && ui->hot == id; }

bool fe_ui_is_active(const fe_ui *ui, fe_id id) { return id && ui->active == id; }

void fe_ui_set_active(fe_ui *ui, fe_id id) {
    ui->active = id;
    ui->active_is_widget = false;
    ui->active_seen = id != 0;
}

void fe_ui_set_focus(fe_ui *ui, fe_id id) {
    if (ui->focus == id) return;
    if (ui->focus) ui->blurred_id = ui->focus;
    ui->focus = id;
    ui->focus_seen = true; /* given this frame: alive until next frame's draw */
    ui->edit_id = 0;       /* the new field sets up its caret when next drawn */
    ui->entry_id = 0;
    ui->composition[0] = '\0';
    if (id) SDL_StartTextInput();
}

bool fe_ui_focus_order(fe_ui *ui, fe_id id) {
    bool taken = false;
    if (!ui->first_focusable) ui->first_focusable = id;
    if (!ui->focus_taken_this_frame && ui->tab_from) {
        if (ui->focus_next && ui->prev_focusable == ui->tab_from && id != ui->tab_from) taken = true;
        if (ui->focus_prev && id == ui->tab_from && ui->prev_focusable) {
            fe_ui_set_focus(ui, ui->prev_focusable);
            ui->focus_taken_this_frame = true;
        }
    }
    if (taken) {
        fe_ui_set_focus(ui, id);
        ui->focus_taken_this_frame = true;
    }
    ui->prev_focusable = id;
    ui->last_focusable = id;
    return taken;
}

/* The interaction of an item with the left mouse button. */
static unsigned interact(fe_ui *ui, fe_id id, fe_rect r, bool canvas_item) {
    unsigned flags = 0;
    bool over = fe_rect_contains(r, ui->mouse_x, ui->mouse_y) && fe_ui_hover_allowed(ui, canvas_item) &&
                (ui->active == 0 || ui->active == id);
    if (over) {
        ui->hot = id;
        flags |= FE_UI_HOVERED;
        if (ui->mouse_pressed[FE_MOUSE_LEFT] && ui->active == 0) {
            ui->active = id;
            ui->active_is_widget = !canvas_item;
            flags |= FE_UI_PRESSED;
        }
    }
    if (ui->active == id) {
        ui->active_seen = true;
        if (ui->mouse_down[FE_MOUSE_LEFT]) flags |= FE_UI_DRAGGING;
        if (ui->mouse_released[FE_MOUSE_LEFT]) {
            flags |= FE_UI_RELEASED;
            if (fe_rect_contains(r, ui->mouse_x, ui->mouse_y)) flags |= FE_UI_CLICKED;
            ui->active = 0;
        } else if (!ui->mouse_down[FE_MOUSE_LEFT] && !(flags & FE_UI_PRESSED)) {
            ui->active = 0; /* the release was missed (window lost focus) */
            flags |= FE_UI_RELEASED;
        }
    }
    ui->last_id = id;
    ui->last_rect = r;
    return flags;
}

unsigned fe_ui_item(fe_ui *ui, fe_id id, fe_rect r) { return interact(ui, id, r, true); }

unsigned fe_ui_widget_interact(fe_ui *ui, fe_id id, fe_rect r) { return interact(ui, id, r, false); }

unsigned fe_ui_panel_item(fe_ui *ui, fe_id id, fe_rect r) { return interact(ui, id, r, false); }

/* ---- Layout ---- */

fe_layout *fe_ui_layout(fe_ui *ui) {
    if (ui->in_popup) return &ui->popup_layout;
    if (ui->panel_depth > 0) return &ui->panels[ui->panel_depth - 1].layout;
    return &ui->root;
}

static void finish_row(fe_ui *ui, fe_layout *L) {
    if (L->column > 0) {
        L->y += L->row_height + fe_ui_px(ui, ui->style.spacing);
        L->column = 0;
    }
}

static void compute_columns(fe_ui *ui, fe_layout *L) {
    float spacing = fe_ui_px(ui, ui->style.spacing);
    float avail = L->body.w - spacing * (float)(L->columns - 1);
    float used = 0;
    int fills = 0;
    for (int i = 0; i < L->columns; i++) {
        fe_ui_width w = L->widths[i];
        if (w.kind == FE_UI_FIXED) L->column_w[i] = fe_ui_px(ui, w.value);
        else if (w.kind == FE_UI_FRACTION) L->column_w[i] = floorf(avail * w.value);
        else {
            L->column_w[i] = 0;
            fills++;
        }
        used += L->column_w[i];
    }
    float share = fills ? fmaxf(0, floorf((avail - used) / (float)fills)) : 0;
    float x = L->body.x;
    for (int i = 0; i < L->columns; i++) {
        if (L->widths[i].kind == FE_UI_FILL) L->column_w[i] = share;
        L->column_x[i] = x;
        x += L->column_w[i] + spacing;
    }
}

void fe_ui_row(fe_ui *ui, int n, const fe_ui_width *widths, float height) {
    fe_layout *L = fe_ui_layout(ui);
    finish_row(ui, L);
    if (n < 1) n = 1;
    if (n > FE_MAX_COLUMNS) n = FE_MAX_COLUMNS;
    L->columns = n;
    for (int i = 0; i < n; i++) L->widths[i] = widths ? widths[i] : fe_ui_fill();
    L->row_height = fe_ui_px(ui, height > 0 ? height : ui->style.item_height);
    compute_columns(ui, L);
}

fe_rect fe_ui_next_cell(fe_ui *ui) {
    fe_layout *L = fe_ui_layout(ui);
    if (L->column >= L->columns) finish_row(ui, L);
    int c = L->column++;
    fe_rect r = {L->column_x[c], L->y, L->column_w[c], L->row_height};
    if (r.y + r.h > L->content_bottom) L->content_bottom = r.y + r.h;
    return r;
}

void fe_ui_space(fe_ui *ui, float points) {
    fe_layout *L = fe_ui_layout(ui);
    finish_row(ui, L);
    L->y += fe_ui_px(ui, points);
    if (L->y > L->content_bottom) L->content_bottom = L->y;
}

fe_rect fe_ui_last_rect(const fe_ui *ui) { return ui->last_rect; }

bool fe_ui_last_hovered(const fe_ui *ui) { return ui->last_id && ui->hot == ui->last_id; }

/* ---- Panels ---- */

static fe_panel_state *panel_state(fe_ui *ui, fe_id id) {
    for (int i = 0; i < ui->panel_state_count; i++)
        if (ui->panel_states[i].id == id) return &ui->panel_states[i];
    if (ui->panel_state_count == FE_MAX_PANEL_STATES)
        ui->panel_state_count = 0; /* forget the oldest: only scroll offsets */
    fe_panel_state *s = &ui->panel_states[ui->panel_state_count++];
    memset(s, 0, sizeof *s);
    s->id = id;
    return s;
}

void fe_ui_panel_begin(fe_ui *ui, const char *id_str, fe_rect r, unsigned flags) {
    if (ui->panel_depth == FE_MAX_PANELS) {
        ui->panel_depth++; /* counted so panel_end stays balanced; draws nothing new */
        return;
    }
    fe_id id = fe_ui_id(ui, id_str);
    fe_panel *p = &ui->panels[ui->panel_depth++];
    memset(p, 0, sizeof *p);
    p->id = id;
    p->rect = r;
    p->flags = flags;
    p->state = panel_state(ui, id);
    p->layer = ui->layer;
    if (ui->panel_rect_count < FE_MAX_PANEL_RECTS && !ui->in_popup) ui->panel_rects[ui->panel_rect_count++] = r;

    /* The wheel scrolls the innermost panel under the mouse. */
    bool over = fe_rect_contains(r, ui->mouse_x, ui->mouse_y) && fe_ui_hover_allowed(ui, false);
    float max_scroll = fmaxf(0, p->state->content_height - r.h);
    if (!(flags & FE_PANEL_NO_SCROLL) && over && ui->wheel != 0) {
        p->state->scroll -= ui->wheel * fe_ui_px(ui, ui->style.item_height) * 2;
        ui->wheel = 0;
    }
    p->state->scroll = fminf(fmaxf(p->state->scroll, 0), max_scroll);

    if (!(flags & FE_PANEL_NO_BACKGROUND)) {
        fe_draw_rect(ui, r, ui->style.panel);
        fe_draw_rect_outline(ui, r, fmaxf(1, fe_ui_px(ui, 1)), ui->style.panel_border);
    }
    fe_draw_push_clip(ui, r);
    fe_ui_push_id_int(ui, (int)id);
    float pad = fe_ui_px(ui, ui->style.padding);
    float bar = (flags & FE_PANEL_NO_SCROLL) ? 0 : fe_ui_px(ui, ui->style.scrollbar);
    layout_init(ui, &p->layout,
                fe_rect_make(r.x + pad, r.y + pad - p->state->scroll, r.w - 2 * pad - bar, r.h - 2 * pad));
}

void fe_ui_panel_end(fe_ui *ui) {
    if (ui->panel_depth == 0) return;
    if (ui->panel_depth > FE_MAX_PANELS) {
        ui->panel_depth--;
        return;
    }
    fe_panel *p = &ui->panels[ui->panel_depth - 1];
    fe_layout *L = &p->layout;
    float pad = fe_ui_px(ui, ui->style.padding);
    float content = L->content_bottom - (L->body.y) + 2 * pad;
    p->state->content_height = content;
    if (!(p->flags & FE_PANEL_NO_SCROLL) && content > p->rect.h) {
        /* A scrollbar thumb: drag it to scroll. */
        float bar = fe_ui_px(ui, ui->style.scrollbar);
        fe_rect track = {p->rect.x + p->rect.w - bar, p->rect.y, bar, p->rect.h};
        float thumb_h = fmaxf(bar * 2, p->rect.h * p->rect.h / content);
        float max_scroll = content - p->rect.h;
        float t = max_scroll > 0 ? p->state->scroll / max_scroll : 0;
        fe_rect thumb = {track.x + 1, track.y + t * (track.h - thumb_h), bar - 2, thumb_h};
        fe_id bar_id = fe_ui_id(ui, "#scrollbar");
        unsigned f = interact(ui, bar_id, track, false);
        if ((f & FE_UI_DRAGGING) && !(f & FE_UI_PRESSED)) {
            float dy = ui->mouse_y - ui->prev_mouse_y;
            p->state->scroll += dy * max_scroll / fmaxf(1, track.h - thumb_h);
            p->state->scroll = fminf(fmaxf(p->state->scroll, 0), max_scroll);
        }
        fe_color c = ui->active == bar_id ? ui->style.accent : ui->hot == bar_id ? ui->style.item_hot : ui->style.item;
        fe_draw_rounded_rect(ui, thumb, (bar - 2) * 0.5f, c);
    }
    fe_ui_pop_id(ui);
    fe_draw_pop_clip(ui);
    ui->panel_depth--;
}

/* ---- Simple widgets ---- */

/* The label text shown: up to "##". */
size_t fe_ui_label_length(const char *label) {
    const char *hidden = strstr(label, "##");
    return hidden ? (size_t)(hidden - label) : strlen(label);
}

/* Text vertically centred in r at the widgets' size. */
void fe_ui_text_in(fe_ui *ui, fe_rect r, const char *text, size_t len, fe_color c, bool centre) {
    int px = fe_ui_font_px(ui);
    float h = fe_text_height(ui, px);
    float w = fe_text_width_n(ui, px, text, len);
    float x = centre ? r.x + (r.w - w) * 0.5f : r.x;
    float y = r.y + (r.h - h) * 0.5f;
    /* Clip only text that overflows: a clip change starts a new draw call. */
    if (w <= r.w && h <= r.h + 2) {
        fe_draw_text_n(ui, x, y, px, text, len, c);
        return;
    }
    fe_draw_push_clip(ui, r);
    fe_draw_text_n(ui, x, y, px, text, len, c);
    fe_draw_pop_clip(ui);
}

void fe_ui_label(fe_ui *ui, const char *text) {
    fe_rect r = fe_ui_next_cell(ui);
    ui->last_id = 0;
    ui->last_rect = r;
    fe_ui_text_in(ui, r, text, strlen(text), ui->style.text, false);
}

void fe_ui_label_dim(fe_ui *ui, const char *text) {
    fe_rect r = fe_ui_next_cell(ui);
    ui->last_id = 0;
    ui->last_rect = r;
    fe_ui_text_in(ui, r, text, strlen(text), ui->style.text_dim, false);
}

void fe_ui_labelf(fe_ui *ui, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    fe_ui_label(ui, buf);
}

void fe_ui_heading(fe_ui *ui, const char *text) {
    fe_rect r = fe_ui_next_cell(ui);
    ui->last_id = 0;
    ui->last_rect = r;
    fe_ui_text_in(ui, r, text, strlen(text), ui->style.accent, false);
    float t = fmaxf(1, fe_ui_px(ui, 1));
    fe_draw_rect(ui, fe_rect_make(r.x, r.y + r.h - t, r.w, t), ui->style.panel_border);
}

static fe_color item_color(const fe_ui *ui, fe_id id) {
    return ui->active == id ? ui->style.item_active : ui->hot == id ? ui->style.item_hot : ui->style.item;
}

bool fe_ui_button(fe_ui *ui, const char *label) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    unsigned f = interact(ui, id, r, false);
    fe_draw_rounded_rect(ui, r, fe_ui_px(ui, ui->style.rounding), item_color(ui, id));
    fe_ui_text_in(ui, r, label, fe_ui_label_length(label), ui->style.text, true);
    return (f & FE_UI_CLICKED) != 0;
}

bool fe_ui_checkbox(fe_ui *ui, const char *label, bool *value) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    unsigned f = interact(ui, id, r, false);
    float box = fminf(r.h, fe_ui_px(ui, 16));
    fe_rect b = {r.x, r.y + (r.h - box) * 0.5f, box, box};
    fe_draw_rounded_rect(ui, b, fe_ui_px(ui, 3), item_color(ui, id));
    bool changed = (f & FE_UI_CLICKED) != 0;
    if (changed) *value = !*value;
    if (*value) {
        /* A tick mark. */
        float t = fmaxf(1.5f, box * 0.14f);
        const float xy[6] = {b.x + box * 0.22f, b.y + box * 0.52f, b.x + box * 0.42f,
                             b.y + box * 0.72f, b.x + box * 0.78f, b.y + box * 0.3f};
        fe_draw_polyline(ui, xy, 3, t, ui->style.text);
    }
    float gap = fe_ui_px(ui, 6);
    fe_ui_text_in(ui, fe_rect_make(b.x + box + gap, r.y, r.w - box - gap, r.h), label, fe_ui_label_length(label),
                  ui->style.text, false);
    return changed;
}
