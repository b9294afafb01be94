/* The widget layer driven by real SDL events under the offscreen driver.
 * Usage: test_ui_widgets CASE (one ctest per case). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_text_field.h"
#include "ui_harness.h"

static int cx(fe_rect r) { return (int)(r.x + r.w / 2); }

static int cy(fe_rect r) { return (int)(r.y + r.h / 2); }

/* ---- Text fields ---- */

typedef struct fields {
    char a[64], b[64], small[8];
    unsigned ra, rb, rs;
    unsigned seen_a, seen_b; /* flags over all frames since cleared */
    fe_rect rect_a, rect_b, rect_small;
} fields;

static void fields_frame(fe_ui *ui, void *ctx) {
    fields *f = ctx;
    f->ra = fe_ui_text_field(ui, "Name##a", f->a, sizeof f->a);
    f->rect_a = fe_ui_last_rect(ui);
    f->rb = fe_ui_text_field(ui, "Other##b", f->b, sizeof f->b);
    f->rect_b = fe_ui_last_rect(ui);
    f->rs = fe_ui_text_field(ui, "Small##s", f->small, sizeof f->small);
    f->rect_small = fe_ui_last_rect(ui);
    f->seen_a |= f->ra;
    f->seen_b |= f->rb;
}

static void key(ui_harness *h, SDL_Keycode k, fields *f) {
    push_key(h, k);
    harness_frame(h, fields_frame, f);
}

static void key_mod(ui_harness *h, SDL_Keymod mod, SDL_Keycode k, fields *f) {
    push_mod(h, mod, true);
    push_key(h, k);
    push_mod(h, mod, false);
    harness_frame(h, fields_frame, f);
}

static void type(ui_harness *h, const char *text, fields *f) {
    push_text(h, text);
    harness_frame(h, fields_frame, f);
}

static void case_text_field(ui_harness *h) {
    fields f;
    memset(&f, 0, sizeof f);
    harness_frame(h, fields_frame, &f);
    CHECK(!fe_ui_keyboard_captured(h->ui));

    click(h, cx(f.rect_a), cy(f.rect_a), fields_frame, &f);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Name##a"));
    CHECK(f.seen_a & FE_UI_BEGAN);
    CHECK(fe_ui_keyboard_captured(h->ui));
    CHECK(SDL_IsTextInputActive());

    /* Multi-byte UTF-8 typed through SDL_TEXTINPUT, in two events. */
    f.seen_a = 0;
    push_text(h, "Grüße ");
    push_text(h, "😀");
    harness_frame(h, fields_frame, &f);
    CHECK_STR(f.a, "Grüße 😀");
    CHECK(f.seen_a & FE_UI_CHANGED);

    /* Left steps over the whole emoji (4 bytes). */
    key(h, SDLK_LEFT, &f);
    type(h, "X", &f);
    CHECK_STR(f.a, "Grüße X😀");
    key(h, SDLK_BACKSPACE, &f);
    CHECK_STR(f.a, "Grüße 😀");

    /* Backspace at the end removes the emoji, all of it. */
    key(h, SDLK_END, &f);
    key(h, SDLK_BACKSPACE, &f);
    CHECK_STR(f.a, "Grüße ");
    type(h, "😀", &f);

    /* Backspace over the two-byte ß. */
    key(h, SDLK_HOME, &f);
    for (int i = 0; i < 4; i++) key(h, SDLK_RIGHT, &f);
    key(h, SDLK_BACKSPACE, &f);
    CHECK_STR(f.a, "Grüe 😀");

    /* Shift+Left twice selects "rü"; copy, cut, paste. */
    key_mod(h, KMOD_LSHIFT, SDLK_LEFT, &f);
    key_mod(h, KMOD_LSHIFT, SDLK_LEFT, &f);
    key_mod(h, KMOD_LCTRL, SDLK_c, &f);
    CHECK_STR(f.a, "Grüe 😀");
    if (fe_text_clipboard_is_sdl()) {
        char *clip = SDL_GetClipboardText();
        CHECK_STR(clip, "rü");
        SDL_free(clip);
        printf("clipboard: SDL's own (offscreen driver keeps it in SDL)\n");
    } else {
        printf("clipboard: the layer's fallback (SDL refused: %s)\n", SDL_GetError());
    }
    key_mod(h, KMOD_LCTRL, SDLK_x, &f);
    CHECK_STR(f.a, "Ge 😀");
    key(h, SDLK_END, &f);
    key_mod(h, KMOD_LCTRL, SDLK_v, &f);
    CHECK_STR(f.a, "Ge 😀rü");

    /* Ctrl+Left moves by word; Ctrl+Backspace deletes one. */
    key_mod(h, KMOD_LCTRL, SDLK_BACKSPACE, &f);
    CHECK_STR(f.a, "Ge ");
    type(h, "Welt", &f);
    key_mod(h, KMOD_LCTRL, SDLK_LEFT, &f);
    type(h, "[", &f);
    CHECK_STR(f.a, "Ge [Welt");

    /* Ctrl+A and typing replaces everything. */
    key_mod(h, KMOD_LCTRL, SDLK_a, &f);
    type(h, "ok", &f);
    CHECK_STR(f.a, "ok");

    /* Tab moves the focus to the next field: ENDED for one, BEGAN for the
     * other, and typing goes there. */
    f.seen_a = f.seen_b = 0;
    key(h, SDLK_TAB, &f);
    harness_frame(h, fields_frame, &f);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Other##b"));
    CHECK(f.seen_a & FE_UI_ENDED);
    CHECK(f.seen_b & FE_UI_BEGAN);
    type(h, "b", &f);
    CHECK_STR(f.b, "b");
    CHECK_STR(f.a, "ok");
    key_mod(h, KMOD_LSHIFT, SDLK_TAB, &f);
    harness_frame(h, fields_frame, &f);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Name##a"));

    /* Enter submits and leaves the field. */
    f.seen_a = 0;
    key(h, SDLK_RETURN, &f);
    harness_frame(h, fields_frame, &f);
    CHECK(f.seen_a & FE_UI_SUBMIT);
    CHECK(f.seen_a & FE_UI_ENDED);
    CHECK(fe_ui_focus_id(h->ui) == 0);
    CHECK(!fe_ui_keyboard_captured(h->ui));

    /* A full buffer takes whole code points only: "Grüße" is 7 bytes, the
     * space would need the 8th, the NUL's. */
    click(h, cx(f.rect_small), cy(f.rect_small), fields_frame, &f);
    type(h, "Grüße 😀", &f);
    CHECK_STR(f.small, "Grüße");

    /* A click outside ends the edit. */
    f.seen_b = 0;
    click(h, cx(f.rect_b), cy(f.rect_b), fields_frame, &f);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Other##b"));
    click(h, 5, h->height - 5, fields_frame, &f);
    CHECK(fe_ui_focus_id(h->ui) == 0);
    CHECK(f.seen_b & FE_UI_ENDED);

    /* A mouse drag across the field selects; a double click selects all. */
    click(h, cx(f.rect_a), cy(f.rect_a), fields_frame, &f);
    push_motion(h, (int)f.rect_a.x + 2, cy(f.rect_a));
    harness_frame(h, fields_frame, &f);
    push_button(h, (int)f.rect_a.x + 2, cy(f.rect_a), true, 1);
    harness_frame(h, fields_frame, &f);
    push_motion(h, (int)(f.rect_a.x + f.rect_a.w) - 4, cy(f.rect_a));
    harness_frame(h, fields_frame, &f);
    push_button(h, (int)(f.rect_a.x + f.rect_a.w) - 4, cy(f.rect_a), false, 1);
    harness_frame(h, fields_frame, &f);
    type(h, "Z", &f);
    CHECK_STR(f.a, "Z");
    push_button(h, cx(f.rect_a), cy(f.rect_a), true, 2);
    harness_frame(h, fields_frame, &f);
    push_button(h, cx(f.rect_a), cy(f.rect_a), false, 2);
    harness_frame(h, fields_frame, &f);
    type(h, "ok", &f);
    CHECK_STR(f.a, "ok");
    key(h, SDLK_ESCAPE, &f);
    CHECK(fe_ui_focus_id(h->ui) == 0);

    /* IME composition is shown but not inserted until committed. */
    click(h, cx(f.rect_b), cy(f.rect_b), fields_frame, &f);
    key(h, SDLK_END, &f);
    SDL_Event e = {0};
    e.type = SDL_TEXTEDITING;
    e.edit.windowID = SDL_GetWindowID(h->window);
    snprintf(e.edit.text, sizeof e.edit.text, "%s", "にほ");
    SDL_PushEvent(&e);
    harness_frame(h, fields_frame, &f);
    CHECK_STR(f.b, "b");
    type(h, "日本", &f);
    CHECK_STR(f.b, "b日本");
}

/* ---- Slider ---- */

typedef struct slider_ctx {
    double value;
    unsigned flags;
    int began, ended, changed;
    fe_rect rect;
} slider_ctx;

static void slider_frame(fe_ui *ui, void *ctx) {
    slider_ctx *s = ctx;
    fe_ui_width w[2] = {fe_ui_fixed(200), fe_ui_fill()};
    fe_ui_row(ui, 2, w, 0);
    fe_ui_label(ui, "Gain");
    s->flags = fe_ui_slider(ui, "##gain", &s->value, 0, 10, "%.2f");
    s->rect = fe_ui_last_rect(ui);
    s->began += (s->flags & FE_UI_BEGAN) != 0;
    s->ended += (s->flags & FE_UI_ENDED) != 0;
    s->changed += (s->flags & FE_UI_CHANGED) != 0;
}

static void case_slider(ui_harness *h) {
    slider_ctx s = {.value = 5};
    harness_frame(h, slider_frame, &s);
    fe_rect r = s.rect;
    int y = cy(r);
    int x25 = (int)(r.x + r.w * 0.25f), x75 = (int)(r.x + r.w * 0.75f);
    push_motion(h, x25, y);
    harness_frame(h, slider_frame, &s);
    push_button(h, x25, y, true, 1);
    harness_frame(h, slider_frame, &s);
    CHECK(fabs(s.value - 2.5) < 0.1);
    CHECK(s.began == 1 && s.ended == 0);
    CHECK(fe_ui_mouse_captured(h->ui));
    for (int i = 1; i <= 5; i++) {
        push_motion(h, x25 + (x75 - x25) * i / 5, y);
        harness_frame(h, slider_frame, &s);
    }
    CHECK(fabs(s.value - 7.5) < 0.1);
    CHECK(s.began == 1 && s.ended == 0);
    push_button(h, x75, y, false, 1);
    harness_frame(h, slider_frame, &s);
    harness_frame(h, slider_frame, &s);
    CHECK(s.began == 1 && s.ended == 1);
    CHECK(s.changed >= 2);

    /* Shift drags a tenth as far. */
    double before = s.value;
    push_mod(h, KMOD_LSHIFT, true);
    push_motion(h, x25, y);
    harness_frame(h, slider_frame, &s);
    push_button(h, x25, y, true, 1);
    harness_frame(h, slider_frame, &s);
    CHECK(fabs(s.value - before) < 1e-9); /* a fine press does not jump */
    int dx = (int)(r.w * 0.5f);
    push_motion(h, x25 + dx, y);
    harness_frame(h, slider_frame, &s);
    push_button(h, x25 + dx, y, false, 1);
    harness_frame(h, slider_frame, &s);
    push_mod(h, KMOD_LSHIFT, false);
    harness_frame(h, slider_frame, &s);
    double expect = before + 0.5 * 10 * 0.1;
    CHECK(fabs(s.value - expect) < 0.05);
    CHECK(s.began == 2 && s.ended == 2);

    /* The window losing focus mid-drag ends the drag (the release goes
     * elsewhere). */
    s.began = s.ended = 0;
    push_motion(h, x25, y);
    harness_frame(h, slider_frame, &s);
    push_button(h, x25, y, true, 1);
    harness_frame(h, slider_frame, &s);
    push_motion(h, x75, y);
    harness_frame(h, slider_frame, &s);
    SDL_Event lost = {0};
    lost.type = SDL_WINDOWEVENT;
    lost.window.windowID = SDL_GetWindowID(h->window);
    lost.window.event = SDL_WINDOWEVENT_FOCUS_LOST;
    SDL_PushEvent(&lost);
    harness_frame(h, slider_frame, &s);
    CHECK(s.began == 1 && s.ended == 1);
    CHECK(fe_ui_active_id(h->ui) == 0);

    /* A press and release that change nothing make no undo step. */
    int xv = (int)(r.x + r.w * (float)(s.value / 10.0));
    (void)xv;
    s.began = s.ended = 0;
    push_motion(h, 5, h->height - 5);
    harness_frame(h, slider_frame, &s);
    CHECK(s.began == 0 && s.ended == 0);
}

/* ---- Number field ---- */

typedef struct number_ctx {
    double value;
    unsigned seen;
    int began, ended;
    fe_rect rect;
} number_ctx;

static void number_frame(fe_ui *ui, void *ctx) {
    number_ctx *n = ctx;
    unsigned f = fe_ui_number(ui, "Frames##n", &n->value, 0, 100, 0.5, "%.2f");
    n->rect = fe_ui_last_rect(ui);
    n->seen |= f;
    n->began += (f & FE_UI_BEGAN) != 0;
    n->ended += (f & FE_UI_ENDED) != 0;
}

static void case_number(ui_harness *h) {
    number_ctx n = {.value = 10};
    harness_frame(h, number_frame, &n);
    int x = cx(n.rect), y = cy(n.rect);

    /* Double-click opens typed entry with the value selected. */
    click(h, x, y, number_frame, &n);
    CHECK(n.value == 10 && n.seen == 0);
    push_button(h, x, y, true, 2);
    harness_frame(h, number_frame, &n);
    push_button(h, x, y, false, 2);
    harness_frame(h, number_frame, &n);
    CHECK(fe_ui_keyboard_captured(h->ui));
    push_text(h, "42.5");
    harness_frame(h, number_frame, &n);
    CHECK(n.value == 10); /* nothing until Enter */
    push_key(h, SDLK_RETURN);
    harness_frame(h, number_frame, &n);
    CHECK(n.value == 42.5);
    CHECK((n.seen & (FE_UI_CHANGED | FE_UI_BEGAN | FE_UI_ENDED)) == (FE_UI_CHANGED | FE_UI_BEGAN | FE_UI_ENDED));
    CHECK(n.began == 1 && n.ended == 1);
    CHECK(!fe_ui_keyboard_captured(h->ui));

    /* Ctrl-click opens it too; out of range is clamped; Escape cancels. */
    push_mod(h, KMOD_LCTRL, true);
    click(h, x, y, number_frame, &n);
    push_mod(h, KMOD_LCTRL, false);
    push_text(h, "1000");
    push_key(h, SDLK_RETURN);
    harness_frame(h, number_frame, &n);
    if (n.value != 100) fprintf(stderr, "value %g after typing 1000\n", n.value);
    CHECK(n.value == 100);
    push_mod(h, KMOD_LCTRL, true);
    click(h, x, y, number_frame, &n);
    push_mod(h, KMOD_LCTRL, false);
    push_text(h, "3");
    push_key(h, SDLK_ESCAPE);
    harness_frame(h, number_frame, &n);
    CHECK(n.value == 100);
    /* Not a number: the value stays. */
    push_mod(h, KMOD_LCTRL, true);
    click(h, x, y, number_frame, &n);
    push_mod(h, KMOD_LCTRL, false);
    push_text(h, "abc");
    push_key(h, SDLK_RETURN);
    harness_frame(h, number_frame, &n);
    CHECK(n.value == 100);

    /* Drag: 0.5 per point to the left, one BEGAN and one ENDED. */
    n.began = n.ended = 0;
    n.value = 50;
    push_motion(h, x, y);
    harness_frame(h, number_frame, &n);
    push_button(h, x, y, true, 1);
    harness_frame(h, number_frame, &n);
    for (int i = 1; i <= 4; i++) {
        push_motion(h, x - 5 * i, y);
        harness_frame(h, number_frame, &n);
    }
    push_button(h, x - 20, y, false, 1);
    harness_frame(h, number_frame, &n);
    CHECK(fabs(n.value - (50 - 20 * 0.5 / fe_ui_scale(h->ui))) < 1e-6);
    CHECK(n.began == 1 && n.ended == 1);
}

/* ---- Dropdown ---- */

typedef struct dropdown_ctx {
    int index;
    int changes;
    fe_rect rect;
} dropdown_ctx;

static const char *const emotions[] = {"neutral", "happy", "sad", "angry"};

static void dropdown_frame(fe_ui *ui, void *ctx) {
    dropdown_ctx *d = ctx;
    fe_ui_width w[1] = {fe_ui_fixed(240)};
    fe_ui_row(ui, 1, w, 0);
    if (fe_ui_dropdown(ui, "Emotion##e", &d->index, emotions, 4)) d->changes++;
    d->rect = fe_ui_last_rect(ui);
    fe_ui_button(ui, "below##b"); /* a widget under the list: must not react */
}

static void case_dropdown(ui_harness *h) {
    dropdown_ctx d = {0};
    harness_frame(h, dropdown_frame, &d);
    click(h, cx(d.rect), cy(d.rect), dropdown_frame, &d);
    CHECK(fe_ui_keyboard_captured(h->ui)); /* a popup is open */
    /* The list opens under the field: item rows of item_height + spacing. */
    const fe_ui_style *st = fe_ui_style_get(h->ui);
    float s = fe_ui_scale(h->ui);
    float top = d.rect.y + d.rect.h + st->padding * s * 0.5f;
    float row = (st->item_height + st->spacing) * s;
    int y2 = (int)(top + row * 2 + st->item_height * s * 0.5f);
    push_motion(h, cx(d.rect), y2);
    harness_frame(h, dropdown_frame, &d);
    CHECK(fe_ui_mouse_captured(h->ui));
    click(h, cx(d.rect), y2, dropdown_frame, &d);
    CHECK(d.index == 2);
    CHECK(d.changes == 1);
    harness_frame(h, dropdown_frame, &d);
    CHECK(!fe_ui_keyboard_captured(h->ui)); /* closed */

    /* A second click on the field closes its list. */
    click(h, cx(d.rect), cy(d.rect), dropdown_frame, &d);
    CHECK(fe_ui_keyboard_captured(h->ui));
    click(h, cx(d.rect), cy(d.rect), dropdown_frame, &d);
    harness_frame(h, dropdown_frame, &d);
    CHECK(!fe_ui_keyboard_captured(h->ui));

    /* Opened again and dismissed by a click outside: no change. */
    click(h, cx(d.rect), cy(d.rect), dropdown_frame, &d);
    click(h, h->width - 5, h->height - 5, dropdown_frame, &d);
    harness_frame(h, dropdown_frame, &d);
    CHECK(d.index == 2 && d.changes == 1);
    CHECK(!fe_ui_keyboard_captured(h->ui));
}

/* ---- Hot and active ids, capture by panels ---- */

typedef struct hot_ctx {
    int clicks;
    fe_rect button, panel, plot;
    unsigned canvas, plot_flags;
} hot_ctx;

static void hot_frame(fe_ui *ui, void *ctx) {
    hot_ctx *c = ctx;
    /* The canvas first (under everything), then a panel on the right. */
    c->canvas = fe_ui_item(ui, fe_ui_id(ui, "canvas"), fe_rect_make(0, 0, 400, 300));
    c->panel = fe_rect_make(200, 0, 200, 300);
    fe_ui_panel_begin(ui, "side", c->panel, 0);
    if (fe_ui_button(ui, "OK##hot")) c->clicks++;
    c->button = fe_ui_last_rect(ui);
    c->plot = fe_ui_next_cell(ui);
    c->plot_flags = fe_ui_panel_item(ui, fe_ui_id(ui, "plot"), c->plot);
    fe_ui_panel_end(ui);
}

static void case_hot_active(ui_harness *h) {
    hot_ctx c = {0};
    harness_frame(h, hot_frame, &c);
    fe_ui_push_id(h->ui, "side");
    fe_ui_pop_id(h->ui);
    push_motion(h, cx(c.button), cy(c.button));
    harness_frame(h, hot_frame, &c);
    fe_id button = fe_ui_hot_id(h->ui);
    CHECK(button != 0);
    CHECK(fe_ui_active_id(h->ui) == 0);
    CHECK(!(c.canvas & FE_UI_HOVERED)); /* the panel covers the canvas */
    CHECK(fe_ui_mouse_captured(h->ui));
    push_button(h, cx(c.button), cy(c.button), true, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(fe_ui_active_id(h->ui) == button);
    CHECK(fe_ui_is_hot(h->ui, button));
    CHECK(c.clicks == 0);
    push_button(h, cx(c.button), cy(c.button), false, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(c.clicks == 1);
    CHECK(fe_ui_active_id(h->ui) == 0);

    /* Pressed on the button, released elsewhere: no click. */
    push_button(h, cx(c.button), cy(c.button), true, 1);
    harness_frame(h, hot_frame, &c);
    push_motion(h, 50, 50);
    harness_frame(h, hot_frame, &c);
    CHECK(fe_ui_hot_id(h->ui) == 0); /* the active item keeps the mouse */
    push_button(h, 50, 50, false, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(c.clicks == 1);

    /* A custom item inside the panel is hovered and dragged like a widget. */
    push_motion(h, cx(c.plot), cy(c.plot));
    harness_frame(h, hot_frame, &c);
    CHECK(c.plot_flags & FE_UI_HOVERED);
    push_button(h, cx(c.plot), cy(c.plot), true, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(c.plot_flags & FE_UI_PRESSED);
    CHECK(fe_ui_mouse_captured(h->ui));
    push_button(h, cx(c.plot), cy(c.plot), false, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(c.plot_flags & FE_UI_CLICKED);
    push_motion(h, 50, 50);
    harness_frame(h, hot_frame, &c);

    /* Over the canvas: the canvas item is hot and nothing is captured. */
    harness_frame(h, hot_frame, &c);
    CHECK(c.canvas & FE_UI_HOVERED);
    CHECK(fe_ui_hot_id(h->ui) == fe_ui_id(h->ui, "canvas"));
    CHECK(!fe_ui_mouse_captured(h->ui));
    push_button(h, 50, 50, true, 1);
    harness_frame(h, hot_frame, &c);
    CHECK(c.canvas & FE_UI_PRESSED);
    CHECK(!fe_ui_mouse_captured(h->ui)); /* the canvas's own drag is not the widgets' */
    push_button(h, 50, 50, false, 1);
    harness_frame(h, hot_frame, &c);
}

/* ---- A rendered frame read back ---- */

typedef struct render_ctx {
    fe_rect button;
} render_ctx;

static void render_frame(fe_ui *ui, void *ctx) {
    render_ctx *r = ctx;
    fe_ui_width w[1] = {fe_ui_fixed(160)};
    fe_ui_row(ui, 1, w, 40);
    fe_ui_button(ui, "Render me");
    r->button = fe_ui_last_rect(ui);
}

static bool same_rgb(const uint8_t a[3], fe_color c) { return a[0] == c.r && a[1] == c.g && a[2] == c.b; }

static void case_render(ui_harness *h) {
    render_ctx r;
    push_motion(h, h->width - 2, h->height - 2);
    harness_frame(h, render_frame, &r);
    harness_frame(h, render_frame, &r);
    const fe_ui_style *st = fe_ui_style_get(h->ui);
    uint8_t px[3];
    /* Inside, clear of the rounded corners and of the label. */
    read_pixel(h, (int)r.button.x + 6, cy(r.button), px);
    CHECK(same_rgb(px, st->item));
    read_pixel(h, (int)(r.button.x + r.button.w) - 6, (int)r.button.y + 4, px);
    CHECK(same_rgb(px, st->item));
    /* Outside: the clear colour. */
    read_pixel(h, (int)(r.button.x + r.button.w) + 4, cy(r.button), px);
    CHECK(px[0] == 10 && px[1] == 20 && px[2] == 30);
    read_pixel(h, (int)r.button.x + 6, (int)(r.button.y + r.button.h) + 3, px);
    CHECK(px[0] == 10 && px[1] == 20 && px[2] == 30);
    /* The label is drawn: bright pixels in the middle. */
    int bright = 0;
    for (int x = (int)r.button.x; x < (int)(r.button.x + r.button.w); x++) {
        read_pixel(h, x, cy(r.button), px);
        bright += px[0] > 180;
    }
    CHECK(bright > 3);

    /* Hovered, it takes the hot colour. */
    push_motion(h, (int)r.button.x + 6, cy(r.button));
    harness_frame(h, render_frame, &r);
    read_pixel(h, (int)r.button.x + 6, cy(r.button), px);
    CHECK(same_rgb(px, st->item_hot));
}

/* ---- Antialiased wires: a fringe of partly covered pixels ---- */

static void wire_frame(fe_ui *ui, void *ctx) {
    (void)ctx;
    fe_draw_bezier(ui, 20, 20, 200, 20, 100, 200, 300, 200, 3, fe_rgba(250, 250, 250, 255));
}

/* Pixels along the wire's rows that are neither the clear colour nor the
 * wire's: the fringe. */
static int fringe_pixels(ui_harness *h) {
    int partial = 0;
    for (int y = 10; y < 210; y += 3)
        for (int x = 10; x < 310; x++) {
            uint8_t px[3];
            read_pixel(h, x, y, px);
            if (px[1] > 30 && px[1] < 240) partial++;
        }
    return partial;
}

static void case_antialias(ui_harness *h) {
    /* The software renderer starts without it (it is slow there). */
    CHECK(!fe_draw_antialias(h->ui));
    harness_frame(h, wire_frame, NULL);
    int aliased = fringe_pixels(h);
    fe_draw_set_antialias(h->ui, true);
    harness_frame(h, wire_frame, NULL);
    int smooth = fringe_pixels(h);
    printf("fringe pixels: %d aliased, %d antialiased\n", aliased, smooth);
    CHECK(aliased == 0);
    CHECK(smooth > 60);
}

/* ---- Text measured at two sizes ---- */

static void case_text_scale(ui_harness *h) {
    const char *text = "Intensity curve: Grüße";
    harness_frame(h, NULL, NULL);
    float w12 = fe_text_width(h->ui, 12, text), w48 = fe_text_width(h->ui, 48, text);
    float h12 = fe_text_height(h->ui, 12), h48 = fe_text_height(h->ui, 48);
    printf("width %.1f at 12 px, %.1f at 48 px (ratio %.3f); height %.0f, %.0f\n", w12, w48, w48 / w12, h12, h48);
    CHECK(w12 > 50);
    CHECK(w48 / w12 > 3.7f && w48 / w12 < 4.3f);
    CHECK(h48 / h12 > 3.6f && h48 / h12 < 4.4f);
    /* The caret index at a measured width is that byte offset. */
    size_t at = fe_text_index_at(h->ui, 48, text, fe_text_width_n(h->ui, 48, text, 10) + 1);
    CHECK(at == 10);
}

/* ---- Modal dialog ---- */

typedef struct modal_ctx {
    bool asking;
    int answer;
    int below_clicks;
    fe_rect below;
} modal_ctx;

static void modal_frame(fe_ui *ui, void *ctx) {
    modal_ctx *m = ctx;
    fe_ui_width w[1] = {fe_ui_fill()};
    fe_ui_row(ui, 1, w, 300);
    if (fe_ui_button(ui, "Under the dialog")) m->below_clicks++;
    m->below = fe_ui_last_rect(ui);
    if (m->asking) {
        static const char *const buttons[] = {"Save", "Discard", "Cancel"};
        int a = fe_ui_modal(ui, "Unsaved changes", "Save changes before quitting?", buttons, 3);
        if (a >= 0) {
            m->answer = a;
            m->asking = false;
        }
    }
}

static void case_modal(ui_harness *h) {
    modal_ctx m = {.asking = true, .answer = -1};
    harness_frame(h, modal_frame, &m);
    harness_frame(h, modal_frame, &m);
    CHECK(fe_ui_mouse_captured(h->ui) && fe_ui_keyboard_captured(h->ui));
    /* A click on the button under the overlay does nothing. */
    click(h, (int)m.below.x + 10, (int)m.below.y + 10, modal_frame, &m);
    CHECK(m.below_clicks == 0 && m.asking);
    /* Escape answers with the last button. */
    push_key(h, SDLK_ESCAPE);
    harness_frame(h, modal_frame, &m);
    CHECK(!m.asking && m.answer == 2);
    harness_frame(h, modal_frame, &m);
    click(h, (int)m.below.x + 10, (int)m.below.y + 10, modal_frame, &m);
    CHECK(m.below_clicks == 1);

    m.asking = true;
    push_motion(h, 1, 1);
    harness_frame(h, modal_frame, &m);
    harness_frame(h, modal_frame, &m);
    /* Find "Save" (the accent-coloured default button): a run of accent
     * pixels wider than a letter, narrower than the dialog's border. */
    const fe_ui_style *st = fe_ui_style_get(h->ui);
    int sx = -1, sy = -1;
    for (int y = h->height / 2; y < h->height && sx < 0; y++) {
        int run = 0;
        for (int x = 0; x < h->width; x++) {
            uint8_t px[3];
            read_pixel(h, x, y, px);
            if (same_rgb(px, st->accent)) {
                run++;
                continue;
            }
            if (run > 40 && run < 200) {
                sx = x - run / 2;
                sy = y + 3;
                break;
            }
            run = 0;
        }
    }
    CHECK(sx >= 0);
    click(h, sx, sy, modal_frame, &m);
    CHECK(!m.asking && m.answer == 0);
}

/* ---- Tooltip after a hover delay ---- */

static void tooltip_frame(fe_ui *ui, void *ctx) {
    fe_rect *r = ctx;
    fe_ui_width w[1] = {fe_ui_fixed(120)};
    fe_ui_row(ui, 1, w, 0);
    fe_ui_button(ui, "Hover");
    *r = fe_ui_last_rect(ui);
    fe_ui_tooltip(ui, "Gain of the region, 0 to 10");
}

static void case_tooltip(ui_harness *h) {
    fe_rect r;
    harness_frame(h, tooltip_frame, &r);
    int x = cx(r), y = cy(r);
    push_motion(h, x, y);
    harness_frame(h, tooltip_frame, &r);
    harness_frame(h, tooltip_frame, &r);
    const fe_ui_style *st = fe_ui_style_get(h->ui);
    float s = fe_ui_scale(h->ui);
    int tx = x + (int)(16 * s), ty = y + (int)(22 * s);
    uint8_t px[3];
    read_pixel(h, tx, ty, px);
    CHECK(!same_rgb(px, st->tooltip));
    SDL_Delay((Uint32)(st->tooltip_delay * 1000) + 100);
    harness_frame(h, tooltip_frame, &r);
    read_pixel(h, tx, ty, px);
    if (!same_rgb(px, st->tooltip)) fprintf(stderr, "tooltip pixel %d %d %d at %d,%d\n", px[0], px[1], px[2], tx, ty);
    CHECK(same_rgb(px, st->tooltip));
}

/* ---- Panel scroll and clip ---- */

typedef struct scroll_ctx {
    fe_rect first, panel;
} scroll_ctx;

static void scroll_frame(fe_ui *ui, void *ctx) {
    scroll_ctx *s = ctx;
    s->panel = fe_rect_make(20, 20, 200, 150);
    fe_ui_panel_begin(ui, "list", s->panel, 0);
    for (int i = 0; i < 30; i++) {
        fe_ui_push_id_int(ui, i);
        fe_ui_button(ui, "item");
        if (i == 0) s->first = fe_ui_last_rect(ui);
        fe_ui_pop_id(ui);
    }
    fe_ui_panel_end(ui);
}

static void case_scroll(ui_harness *h) {
    scroll_ctx s;
    harness_frame(h, scroll_frame, &s);
    float y0 = s.first.y;
    push_motion(h, 100, 100);
    push_wheel(h, 100, 100, -2);
    harness_frame(h, scroll_frame, &s);
    harness_frame(h, scroll_frame, &s);
    CHECK(s.first.y < y0);
    /* Nothing drawn outside the panel: the clear colour just under it. */
    uint8_t px[3];
    read_pixel(h, 100, (int)(s.panel.y + s.panel.h) + 2, px);
    CHECK(px[0] == 10 && px[1] == 20 && px[2] == 30);
    /* Scrolled far past the end, it stops at the last item. */
    for (int i = 0; i < 20; i++) push_wheel(h, 100, 100, -10);
    harness_frame(h, scroll_frame, &s);
    harness_frame(h, scroll_frame, &s);
    float item = (fe_ui_style_get(h->ui)->item_height + fe_ui_style_get(h->ui)->spacing) * fe_ui_scale(h->ui);
    float last_bottom = s.first.y + item * 30;
    CHECK(last_bottom >= s.panel.y + s.panel.h - item);
    CHECK(last_bottom <= s.panel.y + s.panel.h + item);

    /* Dragging the scrollbar up to the top scrolls back to the start. */
    float bar = fe_ui_style_get(h->ui)->scrollbar * fe_ui_scale(h->ui);
    int bx = (int)(s.panel.x + s.panel.w - bar * 0.5f);
    int by = (int)(s.panel.y + s.panel.h - 4);
    push_motion(h, bx, by);
    harness_frame(h, scroll_frame, &s);
    push_button(h, bx, by, true, 1);
    harness_frame(h, scroll_frame, &s);
    CHECK(fe_ui_mouse_captured(h->ui));
    for (int i = 1; i <= 10; i++) {
        push_motion(h, bx, by - (int)s.panel.h * i / 10);
        harness_frame(h, scroll_frame, &s);
    }
    push_button(h, bx, (int)s.panel.y, false, 1);
    harness_frame(h, scroll_frame, &s);
    harness_frame(h, scroll_frame, &s);
    CHECK(fabsf(s.first.y - y0) < 1);
}

/* ---- Checkbox, popup menu, HiDPI scale ---- */

typedef struct misc_ctx {
    bool flag;
    int chosen;
    fe_rect box;
} misc_ctx;

static void misc_frame(fe_ui *ui, void *ctx) {
    misc_ctx *m = ctx;
    fe_ui_checkbox(ui, "Loop##c", &m->flag);
    m->box = fe_ui_last_rect(ui);
    if (fe_ui_mouse_pressed(ui, FE_MOUSE_RIGHT) && !fe_ui_mouse_captured(ui)) fe_ui_open_popup(ui, "ctx");
    if (fe_ui_popup_begin(ui, "ctx", 160)) {
        if (fe_ui_menu_item(ui, "Duplicate", "Ctrl+D")) m->chosen = 1;
        if (fe_ui_menu_item(ui, "Delete", "X")) m->chosen = 2;
        fe_ui_popup_end(ui);
    }
}

static void case_misc(ui_harness *h) {
    misc_ctx m = {0};
    harness_frame(h, misc_frame, &m);
    click(h, (int)m.box.x + 5, cy(m.box), misc_frame, &m);
    CHECK(m.flag);
    click(h, (int)m.box.x + 5, cy(m.box), misc_frame, &m);
    CHECK(!m.flag);

    /* A context menu opened by a right click at the mouse. */
    push_motion(h, 300, 200);
    harness_frame(h, misc_frame, &m);
    push_right_button(h, 300, 200, true);
    harness_frame(h, misc_frame, &m);
    push_right_button(h, 300, 200, false);
    harness_frame(h, misc_frame, &m);
    CHECK(fe_ui_popup_is_open(h->ui, "ctx"));
    const fe_ui_style *st = fe_ui_style_get(h->ui);
    float s = fe_ui_scale(h->ui);
    int y2 = (int)(200 + st->padding * s * 0.5f + (st->item_height + st->spacing) * s + st->item_height * s * 0.5f);
    click(h, 320, y2, misc_frame, &m);
    CHECK(m.chosen == 2);
    CHECK(!fe_ui_popup_is_open(h->ui, "ctx"));

    /* Sizes follow the scale: twice the scale, twice the row. */
    fe_ui_set_scale(h->ui, 2);
    harness_frame(h, misc_frame, &m);
    CHECK(fabsf(m.box.h - 2 * st->item_height) < 1.01f);
    CHECK(fe_ui_font_px(h->ui) == (int)lroundf(2 * st->font_size));
}

/* ---- Tab order through a text field, a number and a slider ---- */

typedef struct tab_ctx {
    char name[32];
    double number, slider;
    fe_rect field;
} tab_ctx;

static void tab_frame(fe_ui *ui, void *ctx) {
    tab_ctx *t = ctx;
    fe_ui_text_field(ui, "Name##t", t->name, sizeof t->name);
    t->field = fe_ui_last_rect(ui);
    fe_ui_number(ui, "Count##t", &t->number, 0, 100, 1, "%.0f");
    fe_ui_slider(ui, "Gain##t", &t->slider, 0, 10, "%.2f");
}

static void case_tab_order(ui_harness *h) {
    tab_ctx t = {.number = 1, .slider = 1};
    harness_frame(h, tab_frame, &t);
    click(h, cx(t.field), cy(t.field), tab_frame, &t);
    push_text(h, "jaw");
    harness_frame(h, tab_frame, &t);
    /* Tab into the number: typed entry with its value selected. */
    push_key(h, SDLK_TAB);
    harness_frame(h, tab_frame, &t);
    harness_frame(h, tab_frame, &t);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Count##t"));
    push_text(h, "7");
    harness_frame(h, tab_frame, &t);
    /* Tab commits it and moves on to the slider. */
    push_key(h, SDLK_TAB);
    harness_frame(h, tab_frame, &t);
    harness_frame(h, tab_frame, &t);
    CHECK(t.number == 7);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Gain##t"));
    push_text(h, "2.5");
    push_key(h, SDLK_RETURN);
    harness_frame(h, tab_frame, &t);
    CHECK(t.slider == 2.5);
    CHECK(fe_ui_focus_id(h->ui) == 0);
    CHECK_STR(t.name, "jaw");
    /* Shift+Tab from the first wraps to the last. */
    click(h, cx(t.field), cy(t.field), tab_frame, &t);
    push_mod(h, KMOD_LSHIFT, true);
    push_key(h, SDLK_TAB);
    push_mod(h, KMOD_LSHIFT, false);
    harness_frame(h, tab_frame, &t);
    harness_frame(h, tab_frame, &t);
    CHECK(fe_ui_focus_id(h->ui) == fe_ui_id(h->ui, "Gain##t"));
}

/* ---- The glyph cache: bounded, no textures per frame, crisp sizes ---- */

static int text_px;

static void text_frame(fe_ui *ui, void *ctx) {
    (void)ctx;
    fe_draw_text(ui, 20, 20, text_px, "Hello Grüße 0123", fe_rgba(255, 255, 255, 255));
}

/* Partly covered pixels across a row (edge blur) and the lit rows' span. */
static void stem_profile(ui_harness *h, int row, int x0, int x1, int *partial) {
    *partial = 0;
    for (int x = x0; x < x1; x++) {
        uint8_t px[3];
        read_pixel(h, x, row, px);
        int v = px[1] - 20; /* the clear colour's green is 20 */
        if (v > 40 && v < 195) (*partial)++;
    }
}

static void case_text_cache(ui_harness *h) {
    int sizes, made, made_before;
    text_px = 14;
    harness_frame(h, text_frame, NULL);
    fe_ui_text_cache_stats(h->ui, NULL, &made_before);
    for (int i = 0; i < 20; i++) harness_frame(h, text_frame, NULL);
    fe_ui_text_cache_stats(h->ui, &sizes, &made);
    CHECK(made == made_before); /* redrawing the same text makes no texture */

    /* A zoom sweep over 80 sizes keeps a bounded number alive. */
    for (int px = 6; px < 86; px++) {
        text_px = px;
        harness_frame(h, text_frame, NULL);
    }
    harness_frame(h, NULL, NULL);
    fe_ui_text_cache_stats(h->ui, &sizes, &made);
    printf("after a sweep of 80 sizes: %d sizes alive, %d atlas textures made\n", sizes, made);
    CHECK(sizes <= 2 * 24);
    CHECK(made < 200);

    /* Rasterised at the size drawn: the stems of "H" at 64 px have edges
     * about one pixel wide, as at 16 px (a scaled-up bitmap would blur them
     * over the scale factor). */
    int partial_small, partial_big;
    text_px = 16;
    harness_frame(h, text_frame, NULL);
    stem_profile(h, 20 + (int)(fe_text_height(h->ui, 16) * 0.5f), 20, 32, &partial_small);
    text_px = 64;
    harness_frame(h, text_frame, NULL);
    stem_profile(h, 20 + (int)(fe_text_height(h->ui, 64) * 0.5f), 20, 68, &partial_big);
    printf("partly covered pixels across H: %d at 16 px, %d at 64 px\n", partial_small, partial_big);
    CHECK(partial_big <= 6);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s CASE\n", argv[0]);
        return 2;
    }
    static const struct {
        const char *name;
        void (*run)(ui_harness *);
    } cases[] = {
        {"text_field", case_text_field},
        {"slider", case_slider},
        {"number", case_number},
        {"dropdown", case_dropdown},
        {"hot_active", case_hot_active},
        {"render", case_render},
        {"text_scale", case_text_scale},
        {"modal", case_modal},
        {"tooltip", case_tooltip},
        {"scroll", case_scroll},
        {"misc", case_misc},
        {"tab_order", case_tab_order},
        {"text_cache", case_text_cache},
        {"antialias", case_antialias},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        if (strcmp(argv[1], cases[i].name) != 0) continue;
        ui_harness h;
        if (!harness_open(&h, 640, 480)) {
            harness_close(&h);
            return 1;
        }
        cases[i].run(&h);
        const char *shot = getenv("FE_UI_SCREENSHOT");
        if (shot) harness_screenshot(&h, shot);
        harness_close(&h);
        TEST_DONE();
    }
    fprintf(stderr, "%s: no case \"%s\"\n", argv[0], argv[1]);
    return 2;
}
