/* fe_help.c — the shortcut overlay. */
#include "fe_help.h"

#include "fe_keys.h"
#include "fe_ui.h"

void fe_help_draw(fe_app *app) {
    if (!app->help_open) return;
    float s = app->scale;
    int px = fe_ui_font_px(app->ui);
    float line = fe_text_height(app->ui, px) + 4 * s, col = 260 * s;
    size_t n = fe_shortcut_count();
    float w = col + 380 * s, h = (float)(n + 2) * line + 20 * s;
    if (w > (float)app->width) w = (float)app->width;
    fe_rect r = fe_rect_make(((float)app->width - w) / 2, ((float)app->height - h) / 2, w, h);
    if (r.y < 0) r.y = 0;
    fe_draw_rect(app->ui, fe_rect_make(0, 0, (float)app->width, (float)app->height), fe_rgba(0, 0, 0, 120));
    fe_draw_rounded_rect(app->ui, r, 8 * s, fe_rgba(28, 30, 36, 250));
    fe_draw_rounded_rect_outline(app->ui, r, 8 * s, 1, fe_rgba(90, 110, 160, 255));
    fe_draw_push_clip(app->ui, r);
    fe_draw_text(app->ui, r.x + 16 * s, r.y + 10 * s, px, "Shortcuts (F1 or Esc closes)", fe_rgba(255, 210, 120, 255));
    for (size_t i = 0; i < n; i++) {
        const fe_shortcut *k = fe_shortcut_at(i);
        float y = r.y + 10 * s + (float)(i + 1.5) * line;
        fe_draw_text(app->ui, r.x + 16 * s, y, px, k->keys, fe_rgba(150, 200, 255, 255));
        fe_draw_text(app->ui, r.x + 16 * s + col, y, px, k->what, fe_rgba(225, 227, 232, 255));
    }
    fe_draw_pop_clip(app->ui);
}
