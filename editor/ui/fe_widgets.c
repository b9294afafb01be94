/* The editing widgets: text field, slider, number field, dropdown and the
 * tooltip. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_ui_internal.h"
#include "fe_utf8.h"

enum { DRAG_THRESHOLD_POINTS = 3 };

static fe_color item_color(const fe_ui *ui, fe_id id) {
    return ui->active == id ? ui->style.item_active : ui->hot == id ? ui->style.item_hot : ui->style.item;
}

/* Whether the keyboard input of this frame may reach a focused item (not
 * while a modal is up, unless the item is in it). */
static bool keys_allowed(const fe_ui *ui) { return !(ui->prev_modal_shown || ui->modal_shown) || ui->in_modal; }

static void text_input_rect(fe_ui *ui, fe_rect r) {
    float k = ui->pixel_ratio > 0 ? 1.0f / ui->pixel_ratio : 1;
    SDL_Rect rect = {(int)(r.x * k), (int)(r.y * k), (int)(r.w * k), (int)(r.h * k)};
    SDL_SetTextInputRect(&rect);
}

/* ---- The editing core shared by text fields and typed numbers ---- */

typedef struct edit_outcome {
    bool changed, submit, cancel, tab;
} edit_outcome;

/* Applies this frame's keys and text to the focused buffer, in order. */
static edit_outcome apply_input(fe_ui *ui, char *buf, size_t cap) {
    edit_outcome out = {false, false, false, false};
    for (int i = 0; i < ui->input_count && !out.submit && !out.cancel && !out.tab; i++) {
        const fe_input_item *in = &ui->input[i];
        if (in->is_text) {
            if (fe_text_insert(&ui->edit, buf, cap, in->text)) out.changed = true;
            continue;
        }
        switch (in->key) {
        case SDLK_RETURN:
        case SDLK_KP_ENTER: out.submit = true; break;
        case SDLK_ESCAPE: out.cancel = true; break;
        case SDLK_TAB: out.tab = true; break;
        default:
            if (fe_text_key(&ui->edit, buf, cap, in->key, in->mods) == FE_TEXT_KEY_EDITED) out.changed = true;
            break;
        }
        ui->caret_time = ui->time;
    }
    return out;
}

/* Mouse on a focused buffer: click places the caret, drag selects,
 * double click selects all. */
static void mouse_select(fe_ui *ui, fe_id id, unsigned f, fe_rect text_r, const char *buf) {
    int px = fe_ui_font_px(ui);
    float local = ui->mouse_x - text_r.x + ui->edit_scroll;
    if (f & FE_UI_PRESSED) {
        size_t at = fe_text_index_at(ui, px, buf, local);
        ui->edit.caret = at;
        if (!(ui->mods & KMOD_SHIFT)) ui->edit.anchor = at;
        if (ui->mouse_double[FE_MOUSE_LEFT]) fe_text_select_all(&ui->edit, buf);
        ui->caret_time = ui->time;
    } else if ((f & FE_UI_DRAGGING) && ui->active == id && !ui->mouse_double[FE_MOUSE_LEFT]) {
        ui->edit.caret = fe_text_index_at(ui, px, buf, local);
    }
}

/* Draws the buffer with selection, caret and IME composition, scrolled so
 * the caret shows. */
static void draw_edit(fe_ui *ui, fe_rect box, const char *buf, bool focused) {
    int px = fe_ui_font_px(ui);
    float pad = fe_ui_px(ui, ui->style.padding);
    fe_rect text_r = {box.x + pad, box.y, box.w - 2 * pad, box.h};
    float line = fe_text_height(ui, px);
    float ty = box.y + (box.h - line) * 0.5f;
    if (focused) {
        float caret_x = fe_text_width_n(ui, px, buf, ui->edit.caret);
        if (caret_x - ui->edit_scroll > text_r.w - 1) ui->edit_scroll = caret_x - text_r.w + 1;
        if (caret_x - ui->edit_scroll < 0) ui->edit_scroll = caret_x;
        if (ui->edit_scroll < 0) ui->edit_scroll = 0;
    }
    float scroll = focused ? ui->edit_scroll : 0;
    fe_draw_push_clip(ui, text_r);
    if (focused && fe_text_has_selection(&ui->edit)) {
        size_t s0, s1;
        fe_text_selection(&ui->edit, &s0, &s1);
        float x0 = fe_text_width_n(ui, px, buf, s0), x1 = fe_text_width_n(ui, px, buf, s1);
        fe_draw_rect(ui, fe_rect_make(text_r.x + x0 - scroll, ty, x1 - x0, line), ui->style.selection);
    }
    float x = text_r.x - scroll;
    if (focused && ui->composition[0]) {
        /* The IME's text being composed, underlined at the caret. */
        size_t caret = ui->edit.caret;
        float before = fe_draw_text_n(ui, x, ty, px, buf, caret, ui->style.text);
        float comp = fe_draw_text(ui, x + before, ty, px, ui->composition, ui->style.accent);
        fe_draw_rect(ui, fe_rect_make(x + before, ty + line - 2, comp, fmaxf(1, fe_ui_px(ui, 1))), ui->style.accent);
        fe_draw_text(ui, x + before + comp, ty, px, buf + caret, ui->style.text);
    } else {
        fe_draw_text(ui, x, ty, px, buf, ui->style.text);
    }
    if (focused) {
        /* The caret blinks, and shows steadily right after a key. */
        bool on = fmod(ui->time - ui->caret_time, 1.0) < 0.6;
        float cx = text_r.x + fe_text_width_n(ui, px, buf, ui->edit.caret) - scroll;
        if (on) fe_draw_rect(ui, fe_rect_make(cx, ty, fmaxf(1, fe_ui_px(ui, 1)), line), ui->style.caret);
        text_input_rect(ui, fe_rect_make(cx, ty, 1, line));
    }
    fe_draw_pop_clip(ui);
}

/* Sets up the edit state the first frame a buffer has the focus. */
static void take_edit(fe_ui *ui, fe_id id, const char *buf, bool select_all) {
    if (ui->edit_id == id) return;
    ui->edit_id = id;
    ui->edit.caret = ui->edit.anchor = strlen(buf);
    if (select_all) ui->edit.anchor = 0;
    ui->edit_scroll = 0;
    ui->caret_time = ui->time;
}

unsigned fe_ui_text_field(fe_ui *ui, const char *label, char *buf, size_t cap) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    unsigned result = 0;
    bool tabbed_in = fe_ui_focus_order(ui, id);
    if (ui->blurred_id == id) {
        ui->blurred_id = 0;
        result |= FE_UI_ENDED;
    }
    unsigned f = fe_ui_widget_interact(ui, id, r);
    if (f & FE_UI_PRESSED) {
        if (ui->focus != id) {
            fe_ui_set_focus(ui, id);
            if (ui->blurred_id == id) ui->blurred_id = 0;
            result |= FE_UI_BEGAN;
        }
        take_edit(ui, id, buf, false);
    } else if (ui->focus == id && !(f & FE_UI_HOVERED) &&
               (ui->mouse_pressed[FE_MOUSE_LEFT] || ui->mouse_pressed[FE_MOUSE_RIGHT])) {
        fe_ui_set_focus(ui, 0); /* a click elsewhere */
    }
    bool focused = ui->focus == id;
    if (focused) {
        ui->focus_seen = true;
        bool fresh = ui->edit_id != id;
        take_edit(ui, id, buf, tabbed_in || !(f & FE_UI_PRESSED));
        if (fresh) result |= FE_UI_BEGAN;
        fe_text_clamp(&ui->edit, buf);
        float pad = fe_ui_px(ui, ui->style.padding);
        mouse_select(ui, id, f, fe_rect_make(r.x + pad, r.y, r.w - 2 * pad, r.h), buf);
        if (keys_allowed(ui) && !tabbed_in) {
            edit_outcome out = apply_input(ui, buf, cap);
            if (out.changed) result |= FE_UI_CHANGED;
            if (out.submit) result |= FE_UI_SUBMIT;
            if (out.submit || out.cancel) fe_ui_set_focus(ui, 0);
        }
    }
    if (ui->blurred_id == id) {
        ui->blurred_id = 0;
        result |= FE_UI_ENDED;
    }
    focused = ui->focus == id;
    fe_color bg = focused ? ui->style.panel_border : item_color(ui, id);
    fe_draw_rounded_rect(ui, r, fe_ui_px(ui, ui->style.rounding), bg);
    if (focused)
        fe_draw_rounded_rect_outline(ui, r, fe_ui_px(ui, ui->style.rounding), fmaxf(1, fe_ui_px(ui, 1)),
                                     ui->style.accent);
    size_t shown = fe_ui_label_length(label);
    if (!focused && !buf[0] && shown) {
        float pad = fe_ui_px(ui, ui->style.padding);
        fe_ui_text_in(ui, fe_rect_make(r.x + pad, r.y, r.w - 2 * pad, r.h), label, shown, ui->style.text_dim, false);
    } else {
        draw_edit(ui, r, buf, focused);
    }
    ui->last_id = id;
    ui->last_rect = r;
    return result;
}

/* ---- Numbers: slider and number field ---- */

static double clamp_value(double v, double lo, double hi) {
    if (lo > hi) return v;
    return v < lo ? lo : v > hi ? hi : v;
}

/* The typed entry of a number: returns the flags of a committed value. */
static unsigned typed_entry(fe_ui *ui, fe_id id, fe_rect r, double *value, double lo, double hi, unsigned f,
                            bool keys) {
    unsigned result = 0;
    ui->focus_seen = true;
    float pad = fe_ui_px(ui, ui->style.padding);
    fe_text_clamp(&ui->edit, ui->entry);
    mouse_select(ui, id, f, fe_rect_make(r.x + pad, r.y, r.w - 2 * pad, r.h), ui->entry);
    bool commit = false, leave = false, tab = false;
    if (keys && keys_allowed(ui)) {
        edit_outcome out = apply_input(ui, ui->entry, sizeof ui->entry);
        tab = out.tab;
        commit = out.submit || out.tab;
        leave = commit || out.cancel;
    }
    if (!(f & FE_UI_HOVERED) && (ui->mouse_pressed[FE_MOUSE_LEFT] || ui->mouse_pressed[FE_MOUSE_RIGHT]))
        commit = leave = true; /* a click elsewhere keeps what was typed */
    if (commit) {
        char *end = NULL;
        double v = strtod(ui->entry, &end);
        while (end && (*end == ' ')) end++;
        if (end && end != ui->entry && *end == '\0' && isfinite(v)) {
            v = clamp_value(v, lo, hi);
            if (v != *value) {
                *value = v;
                result |= FE_UI_CHANGED | FE_UI_BEGAN | FE_UI_ENDED;
            }
        }
    }
    if (leave) {
        ui->entry_id = 0;
        ui->edit_id = 0;
        /* On Tab the focus stays until the next item takes it. */
        if (!tab) fe_ui_set_focus(ui, 0);
        ui->blurred_id = 0;
    }
    return result;
}

/* A number in typed entry: edits, then draws it like a focused field. */
static unsigned entry_field(fe_ui *ui, fe_id id, fe_rect r, double *value, double lo, double hi, unsigned f,
                            bool keys) {
    unsigned result = typed_entry(ui, id, r, value, lo, hi, f, keys);
    float radius = fe_ui_px(ui, ui->style.rounding);
    fe_draw_rounded_rect(ui, r, radius, ui->style.panel_border);
    fe_draw_rounded_rect_outline(ui, r, radius, fmaxf(1, fe_ui_px(ui, 1)), ui->style.accent);
    if (ui->entry_id == id) draw_edit(ui, r, ui->entry, true);
    ui->last_id = id;
    ui->last_rect = r;
    return result;
}

static void start_entry(fe_ui *ui, fe_id id, double value) {
    fe_ui_set_focus(ui, id);
    ui->blurred_id = 0;
    ui->entry_id = id;
    snprintf(ui->entry, sizeof ui->entry, "%.10g", value);
    take_edit(ui, id, ui->entry, true);
}

/* Whether this press asks for typed entry (double click or Ctrl-click). */
static bool wants_entry(const fe_ui *ui, unsigned f) {
    return (f & FE_UI_PRESSED) && (ui->mouse_double[FE_MOUSE_LEFT] || (ui->mods & (KMOD_CTRL | KMOD_GUI)));
}

/* The end of a drag: ENDED once when it had BEGAN. */
static unsigned drag_release(fe_ui *ui, unsigned f) {
    if ((f & FE_UI_RELEASED) && ui->drag_began) {
        ui->drag_began = false;
        return FE_UI_ENDED;
    }
    return 0;
}

static unsigned drag_change(fe_ui *ui, double *value, double v) {
    if (v == *value) return 0;
    *value = v;
    unsigned result = FE_UI_CHANGED;
    if (!ui->drag_began) {
        ui->drag_began = true;
        result |= FE_UI_BEGAN;
    }
    return result;
}

/* Label on the left, value on the right (the value centred without one). */
static void draw_number_text(fe_ui *ui, fe_rect r, const char *label, const char *text) {
    float pad = fe_ui_px(ui, ui->style.padding);
    fe_rect inner = {r.x + pad, r.y, r.w - 2 * pad, r.h};
    size_t shown = fe_ui_label_length(label);
    if (!shown) {
        fe_ui_text_in(ui, inner, text, strlen(text), ui->style.text, true);
        return;
    }
    int px = fe_ui_font_px(ui);
    float w = fe_text_width(ui, px, text);
    fe_ui_text_in(ui, fe_rect_make(inner.x, inner.y, inner.w - w - pad, inner.h), label, shown, ui->style.text_dim,
                  false);
    fe_ui_text_in(ui, fe_rect_make(inner.x + inner.w - w, inner.y, w, inner.h), text, strlen(text), ui->style.text,
                  false);
}

static void format_value(char *buf, size_t n, const char *fmt, double v) {
    snprintf(buf, n, fmt && fmt[0] ? fmt : "%.3g", v);
}

unsigned fe_ui_slider(fe_ui *ui, const char *label, double *value, double lo, double hi, const char *fmt) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    bool tabbed_in = fe_ui_focus_order(ui, id);
    unsigned result = 0;
    if (ui->blurred_id == id) ui->blurred_id = 0;
    unsigned f = fe_ui_widget_interact(ui, id, r);
    if (tabbed_in || (ui->focus == id && ui->entry_id != id && ui->edit_id != id)) {
        start_entry(ui, id, *value); /* Tab into a number types it */
    } else if (wants_entry(ui, f)) {
        ui->active = 0;
        start_entry(ui, id, *value);
        f &= ~(unsigned)FE_UI_PRESSED; /* keep the value selected */
    }
    float radius = fe_ui_px(ui, ui->style.rounding);
    if (ui->entry_id == id && ui->focus == id) return result | entry_field(ui, id, r, value, lo, hi, f, !tabbed_in);
    if (f & FE_UI_PRESSED) ui->drag_began = false; /* a new gesture */
    if (ui->active == id && hi > lo && r.w > 0) {
        double v;
        if (ui->mods & KMOD_SHIFT) {
            /* Fine: a tenth of the mouse's movement, relative. */
            float dx = ui->mouse_x - ui->prev_mouse_x;
            v = *value + (double)dx / (double)r.w * (hi - lo) * 0.1;
        } else {
            v = lo + (double)(ui->mouse_x - r.x) / (double)r.w * (hi - lo);
        }
        result |= drag_change(ui, value, clamp_value(v, lo, hi));
    }
    result |= drag_release(ui, f);

    fe_draw_rounded_rect(ui, r, radius, item_color(ui, id));
    double t = hi > lo ? (clamp_value(*value, lo, hi) - lo) / (hi - lo) : 0;
    if (t > 0) {
        fe_color fill = ui->style.accent;
        fill.a = 150;
        fe_draw_rounded_rect(ui, fe_rect_make(r.x, r.y, (float)(r.w * t), r.h), radius, fill);
    }
    char text[64];
    format_value(text, sizeof text, fmt, *value);
    draw_number_text(ui, r, label, text);
    ui->last_id = id;
    ui->last_rect = r;
    return result;
}

unsigned fe_ui_number(fe_ui *ui, const char *label, double *value, double lo, double hi, double step, const char *fmt) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    bool tabbed_in = fe_ui_focus_order(ui, id);
    unsigned result = 0;
    if (ui->blurred_id == id) ui->blurred_id = 0;
    unsigned f = fe_ui_widget_interact(ui, id, r);
    if (tabbed_in || (ui->focus == id && ui->entry_id != id && ui->edit_id != id)) {
        start_entry(ui, id, *value); /* Tab into a number types it */
    } else if (wants_entry(ui, f)) {
        ui->active = 0;
        start_entry(ui, id, *value);
        f &= ~(unsigned)FE_UI_PRESSED; /* keep the value selected */
    }
    float radius = fe_ui_px(ui, ui->style.rounding);
    if (ui->entry_id == id && ui->focus == id) return result | entry_field(ui, id, r, value, lo, hi, f, !tabbed_in);
    if (step <= 0) step = 0.01;
    if (f & FE_UI_PRESSED) {
        ui->drag_began = false; /* a new gesture */
        ui->drag_start_x = ui->mouse_x;
        ui->drag_start_value = *value;
        ui->drag_moved = false;
    }
    if (ui->active == id && !(f & FE_UI_PRESSED)) {
        float dx = ui->mouse_x - ui->prev_mouse_x;
        if (!ui->drag_moved && fabsf(ui->mouse_x - ui->drag_start_x) >= fe_ui_px(ui, DRAG_THRESHOLD_POINTS)) {
            ui->drag_moved = true;
            dx = ui->mouse_x - ui->drag_start_x;
        }
        if (ui->drag_moved && dx != 0) {
            double points = (double)dx / (double)(ui->scale > 0 ? ui->scale : 1);
            double k = (ui->mods & KMOD_SHIFT) ? 0.1 : 1.0;
            /* Accumulate unclamped, so dragging back past a limit is exact. */
            ui->drag_start_value += points * step * k;
            double v = ui->drag_start_value;
            if (step >= 1 && floor(step) == step && !(ui->mods & KMOD_SHIFT)) v = round(v / step) * step;
            result |= drag_change(ui, value, clamp_value(v, lo, hi));
        }
    }
    result |= drag_release(ui, f);

    fe_draw_rounded_rect(ui, r, radius, item_color(ui, id));
    /* Arrows at both ends say "drag me". */
    float a = r.h * 0.18f, pad = fe_ui_px(ui, 4);
    fe_color arrow = ui->style.text_dim;
    if (ui->hot == id || ui->active == id) {
        float cy = r.y + r.h * 0.5f;
        fe_draw_triangle(ui, r.x + pad, cy, r.x + pad + a, cy - a, r.x + pad + a, cy + a, arrow);
        fe_draw_triangle(ui, r.x + r.w - pad, cy, r.x + r.w - pad - a, cy + a, r.x + r.w - pad - a, cy - a, arrow);
    }
    char text[64];
    format_value(text, sizeof text, fmt, *value);
    /* The text keeps clear of the arrows, shown or not, so it never jumps. */
    float inset = a + pad;
    draw_number_text(ui, fe_rect_make(r.x + inset, r.y, fmaxf(0, r.w - 2 * inset), r.h), label, text);
    ui->last_id = id;
    ui->last_rect = r;
    return result;
}

/* ---- Dropdown ---- */

bool fe_ui_dropdown(fe_ui *ui, const char *label, int *index, const char *const *items, int n) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    unsigned f = fe_ui_widget_interact(ui, id, r);
    fe_id popup = id ^ 0x5bd1e995u;
    /* A press on the field while its list is open closes the list (as a
     * click outside it); the release must not open it again. */
    if ((f & FE_UI_PRESSED) && ui->popup_id == popup) ui->dropdown_closing = id;
    if (f & FE_UI_CLICKED) {
        if (ui->dropdown_closing == id) fe_ui_close_popup(ui);
        else fe_ui_open_popup_id(ui, popup, r.x, r.y + r.h, r.w);
    }
    if (f & FE_UI_RELEASED) ui->dropdown_closing = 0;
    float radius = fe_ui_px(ui, ui->style.rounding);
    fe_draw_rounded_rect(ui, r, radius, item_color(ui, id));
    const char *current = (*index >= 0 && *index < n) ? items[*index] : "";
    float pad = fe_ui_px(ui, ui->style.padding);
    float a = r.h * 0.16f;
    float ax = r.x + r.w - pad - a, cy = r.y + r.h * 0.5f;
    fe_draw_triangle(ui, ax - a, cy - a * 0.5f, ax + a, cy - a * 0.5f, ax, cy + a * 0.7f, ui->style.text_dim);
    draw_number_text(ui, fe_rect_make(r.x, r.y, r.w - 2 * a - pad, r.h), label, current);
    ui->last_id = id;
    ui->last_rect = r;

    bool changed = false;
    if (fe_ui_popup_begin_id(ui, popup, r.w)) {
        for (int i = 0; i < n; i++) {
            fe_ui_push_id_int(ui, i);
            if (fe_ui_menu_item(ui, items[i], i == *index ? "\xE2\x9C\x93" : NULL) && i != *index) {
                *index = i;
                changed = true;
            }
            fe_ui_pop_id(ui);
        }
        fe_ui_popup_end(ui);
    }
    ui->last_id = id;
    ui->last_rect = r;
    return changed;
}

/* ---- Tooltip ---- */

int fe_ui_wrap(fe_ui *ui, int px, const char *text, float max_w, size_t *starts, size_t *lengths, int max_lines) {
    int lines = 0;
    size_t len = strlen(text), i = 0;
    while (i < len && lines < max_lines) {
        size_t line_start = i, last_break = 0, j = i;
        bool broke = false;
        while (j < len && text[j] != '\n') {
            size_t next = fe_utf8_next_boundary(text, len, j);
            if (fe_text_width_n(ui, px, text + line_start, next - line_start) > max_w && j > line_start) {
                broke = true;
                break;
            }
            if (text[j] == ' ') last_break = j;
            j = next;
        }
        size_t end = j;
        if (broke && last_break > line_start) end = last_break;
        starts[lines] = line_start;
        lengths[lines] = end - line_start;
        lines++;
        i = end;
        if (i < len && (text[i] == ' ' || text[i] == '\n')) i++;
    }
    return lines;
}

void fe_ui_tooltip(fe_ui *ui, const char *text) {
    if (!ui->last_id || ui->hot != ui->last_id || ui->hover_id != ui->last_id ||
        ui->time - ui->hover_since < ui->style.tooltip_delay || ui->active || !text || !text[0])
        return;
    int px = fe_ui_font_px(ui);
    float pad = fe_ui_px(ui, ui->style.padding);
    float max_w = fe_ui_px(ui, 320);
    size_t starts[16], lengths[16];
    int n = fe_ui_wrap(ui, px, text, max_w, starts, lengths, 16);
    float w = 0, line = fe_text_height(ui, px);
    for (int i = 0; i < n; i++) w = fmaxf(w, fe_text_width_n(ui, px, text + starts[i], lengths[i]));
    fe_rect box = {ui->mouse_x + fe_ui_px(ui, 12), ui->mouse_y + fe_ui_px(ui, 18), w + 2 * pad,
                   line * (float)n + 2 * pad};
    if (box.x + box.w > (float)ui->width) box.x = (float)ui->width - box.w;
    if (box.y + box.h > (float)ui->height) box.y = ui->mouse_y - box.h - fe_ui_px(ui, 4);
    int layer = ui->layer;
    ui->layer = FE_LAYER_TOOLTIP;
    fe_draw_push_clip_absolute(ui, fe_rect_make(0, 0, (float)ui->width, (float)ui->height));
    fe_draw_rounded_rect(ui, box, fe_ui_px(ui, ui->style.rounding), ui->style.tooltip);
    fe_draw_rounded_rect_outline(ui, box, fe_ui_px(ui, ui->style.rounding), fmaxf(1, fe_ui_px(ui, 1)),
                                 ui->style.panel_border);
    for (int i = 0; i < n; i++)
        fe_draw_text_n(ui, box.x + pad, box.y + pad + line * (float)i, px, text + starts[i], lengths[i],
                       ui->style.text);
    fe_draw_pop_clip(ui);
    ui->layer = layer;
}
