/* Popups (context menus, dropdown lists) and the modal dialog.  One popup
 * is open at a time; it draws on its own layers above the panels. */
#include <math.h>
#include <string.h>

#include "fe_ui_internal.h"

void fe_ui_open_popup_id(fe_ui *ui, fe_id id, float x, float y, float w) {
    ui->popup_id = id;
    ui->popup_x = x;
    ui->popup_y = y;
    ui->popup_w = w;
    ui->popup_opening = true;
    ui->prev_popup_rect = fe_rect_make(0, 0, 0, 0);
}

void fe_ui_open_popup(fe_ui *ui, const char *id) {
    fe_ui_open_popup_id(ui, fe_ui_id(ui, id), ui->mouse_x, ui->mouse_y, 0);
}

void fe_ui_open_popup_at(fe_ui *ui, const char *id, float x, float y) {
    fe_ui_open_popup_id(ui, fe_ui_id(ui, id), x, y, 0);
}

bool fe_ui_popup_is_open(fe_ui *ui, const char *id) { return ui->popup_id && ui->popup_id == fe_ui_id(ui, id); }

void fe_ui_close_popup(fe_ui *ui) {
    ui->popup_id = 0;
    ui->popup_rect = fe_rect_make(0, 0, 0, 0);
}

/* A click outside the popup (not the one that opened it) or Escape. */
static bool popup_dismissed(fe_ui *ui) {
    if (ui->popup_opening) return false;
    bool pressed =
        ui->mouse_pressed[FE_MOUSE_LEFT] || ui->mouse_pressed[FE_MOUSE_RIGHT] || ui->mouse_pressed[FE_MOUSE_MIDDLE];
    if (pressed && !fe_rect_contains(ui->prev_popup_rect, ui->mouse_x, ui->mouse_y)) return true;
    return fe_ui_key_pressed(ui, SDLK_ESCAPE);
}

bool fe_ui_popup_begin_id(fe_ui *ui, fe_id id, float width_px) {
    if (!ui->popup_id || ui->popup_id != id || ui->in_popup) return false;
    if (popup_dismissed(ui)) {
        fe_ui_close_popup(ui);
        return false;
    }
    float pad = fe_ui_px(ui, ui->style.padding);
    float w = ui->popup_w > 0 ? ui->popup_w : width_px;
    if (w <= 0) w = fe_ui_px(ui, 200);
    /* Keep it on screen, using last frame's height for the bottom edge. */
    float x = fminf(ui->popup_x, (float)ui->width - w);
    float h = ui->prev_popup_rect.h;
    float y = ui->popup_y;
    if (h > 0 && y + h > (float)ui->height) y = fmaxf(0, (float)ui->height - h);
    x = fmaxf(0, x);

    ui->in_popup = true;
    ui->saved_layer = ui->layer;
    ui->layer = FE_LAYER_POPUP;
    ui->saved_clip_depth = ui->clip_depth;
    fe_rect area = {x, y, w, (float)ui->height - y};
    fe_draw_push_clip_absolute(ui, area);
    fe_layout *L = &ui->popup_layout;
    memset(L, 0, sizeof *L);
    L->body = fe_rect_make(x + pad * 0.5f, y + pad * 0.5f, w - pad, area.h - pad);
    L->y = L->body.y;
    L->content_bottom = L->body.y;
    L->columns = 1;
    L->widths[0] = fe_ui_fill();
    L->column_x[0] = L->body.x;
    L->column_w[0] = L->body.w;
    L->row_height = fe_ui_px(ui, ui->style.item_height);
    ui->popup_rect = fe_rect_make(x, y, w, 0);
    fe_ui_push_id_int(ui, (int)id);
    return true;
}

bool fe_ui_popup_begin(fe_ui *ui, const char *id, float width_points) {
    return fe_ui_popup_begin_id(ui, fe_ui_id(ui, id), fe_ui_px(ui, width_points));
}

void fe_ui_popup_end(fe_ui *ui) {
    if (!ui->in_popup) return;
    fe_ui_pop_id(ui);
    float pad = fe_ui_px(ui, ui->style.padding);
    fe_layout *L = &ui->popup_layout;
    fe_rect box = ui->popup_rect;
    box.h = L->content_bottom - box.y + pad * 0.5f;
    ui->popup_rect = box;
    /* The background goes on the layer below the items just drawn. */
    ui->layer = FE_LAYER_POPUP_BG;
    fe_draw_push_clip_absolute(ui, fe_rect_make(0, 0, (float)ui->width, (float)ui->height));
    fe_color shadow = {0, 0, 0, 70};
    float off = fe_ui_px(ui, 3);
    fe_draw_rounded_rect(ui, fe_rect_make(box.x + off, box.y + off, box.w, box.h), fe_ui_px(ui, ui->style.rounding),
                         shadow);
    fe_draw_rounded_rect(ui, box, fe_ui_px(ui, ui->style.rounding), ui->style.popup);
    fe_draw_rounded_rect_outline(ui, box, fe_ui_px(ui, ui->style.rounding), fmaxf(1, fe_ui_px(ui, 1)),
                                 ui->style.panel_border);
    ui->clip_depth = ui->saved_clip_depth;
    ui->layer = ui->saved_layer;
    ui->in_popup = false;
    /* Closed by an item this frame: forget its area so nothing stays blocked. */
    if (!ui->popup_id) ui->popup_rect = fe_rect_make(0, 0, 0, 0);
}

bool fe_ui_menu_item(fe_ui *ui, const char *label, const char *shortcut) {
    fe_id id = fe_ui_id(ui, label);
    fe_rect r = fe_ui_next_cell(ui);
    unsigned f = fe_ui_widget_interact(ui, id, r);
    if (ui->hot == id || ui->active == id)
        fe_draw_rounded_rect(ui, r, fe_ui_px(ui, ui->style.rounding), ui->style.item_active);
    float pad = fe_ui_px(ui, ui->style.padding);
    fe_rect inner = {r.x + pad, r.y, r.w - 2 * pad, r.h};
    fe_ui_text_in(ui, inner, label, fe_ui_label_length(label), ui->style.text, false);
    if (shortcut && shortcut[0]) {
        float w = fe_text_width(ui, fe_ui_font_px(ui), shortcut);
        fe_ui_text_in(ui, fe_rect_make(inner.x + inner.w - w, r.y, w, r.h), shortcut, strlen(shortcut),
                      ui->style.text_dim, false);
    }
    bool chosen = (f & FE_UI_CLICKED) != 0;
    if (chosen && ui->in_popup) fe_ui_close_popup(ui);
    return chosen;
}

/* ---- The modal dialog ---- */

int fe_ui_modal(fe_ui *ui, const char *title, const char *message, const char *const *buttons, int n) {
    ui->modal_shown = true;
    ui->in_modal = true;
    int saved_layer = ui->layer;
    ui->layer = FE_LAYER_MODAL;
    int saved_clip = ui->clip_depth;
    fe_rect screen = {0, 0, (float)ui->width, (float)ui->height};
    fe_draw_push_clip_absolute(ui, screen);
    fe_draw_rect(ui, screen, ui->style.overlay);

    int px = fe_ui_font_px(ui);
    float pad = fe_ui_px(ui, ui->style.padding) * 2;
    float line = fe_text_height(ui, px);
    float w = fminf(fe_ui_px(ui, 420), (float)ui->width - 2 * pad);
    size_t starts[24], lengths[24];
    int lines = fe_ui_wrap(ui, px, message ? message : "", w - 2 * pad, starts, lengths, 24);
    float button_h = fe_ui_px(ui, ui->style.item_height);
    float h = pad + line * 1.4f + line * (float)lines + pad + button_h + pad;
    fe_rect box = {roundf((screen.w - w) * 0.5f), roundf((screen.h - h) * 0.5f), w, h};
    float radius = fe_ui_px(ui, ui->style.rounding) * 1.5f;
    fe_draw_rounded_rect(ui, box, radius, ui->style.panel);
    fe_draw_rounded_rect_outline(ui, box, radius, fmaxf(1, fe_ui_px(ui, 1)), ui->style.accent);
    fe_draw_text(ui, box.x + pad, box.y + pad, px, title ? title : "", ui->style.accent);
    for (int i = 0; i < lines; i++)
        fe_draw_text_n(ui, box.x + pad, box.y + pad + line * 1.4f + line * (float)i, px, message + starts[i],
                       lengths[i], ui->style.text);

    /* Buttons right-aligned, the first (the default) rightmost-first. */
    int answer = -1;
    float spacing = fe_ui_px(ui, ui->style.spacing) * 2;
    float bx = box.x + box.w - pad, by = box.y + box.h - pad - button_h;
    fe_ui_push_id(ui, "#modal");
    for (int i = n - 1; i >= 0; i--) {
        float bw = fmaxf(fe_ui_px(ui, 80), fe_text_width(ui, px, buttons[i]) + 2 * pad);
        bx -= bw;
        fe_rect b = {bx, by, bw, button_h};
        bx -= spacing;
        fe_id id = fe_ui_id(ui, buttons[i]);
        unsigned f = fe_ui_widget_interact(ui, id, b);
        fe_color c = ui->active == id ? ui->style.item_active
                     : ui->hot == id  ? ui->style.item_hot
                     : i == 0         ? ui->style.accent
                                      : ui->style.item;
        fe_draw_rounded_rect(ui, b, fe_ui_px(ui, ui->style.rounding), c);
        fe_ui_text_in(ui, b, buttons[i], fe_ui_label_length(buttons[i]), ui->style.text, true);
        if (f & FE_UI_CLICKED) answer = i;
    }
    fe_ui_pop_id(ui);
    if (answer < 0 && n > 0) {
        for (int i = 0; i < ui->input_count; i++) {
            const fe_input_item *in = &ui->input[i];
            if (in->is_text) continue;
            if (in->key == SDLK_RETURN || in->key == SDLK_KP_ENTER) {
                answer = 0;
                break;
            }
            if (in->key == SDLK_ESCAPE) {
                answer = n - 1;
                break;
            }
        }
    }
    ui->clip_depth = saved_clip;
    ui->layer = saved_layer;
    ui->in_modal = false;
    return answer;
}
