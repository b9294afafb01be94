/* A window under SDL's offscreen driver with a software renderer, real
 * SDL events pushed into SDL's queue and read back through fe_ui_event,
 * and frames run through the widget layer. */
#ifndef UI_HARNESS_H
#define UI_HARNESS_H

#include <stdbool.h>

#include <SDL.h>

#include "fe_ui.h"
#include "fg_check.h"

typedef struct ui_harness {
    SDL_Window *window;
    SDL_Renderer *renderer;
    fe_ui *ui;
    int width, height;
    SDL_Keymod mods;
} ui_harness;

typedef void (*ui_frame_fn)(fe_ui *ui, void *ctx);

bool harness_open(ui_harness *h, int width, int height);
void harness_close(ui_harness *h);
/* Polls the queue into the layer and runs one frame of fn (clear, begin,
 * fn, end; no present, so pixels can be read back). */
void harness_frame(ui_harness *h, ui_frame_fn fn, void *ctx);
void harness_present(ui_harness *h);

void push_motion(ui_harness *h, int x, int y);
void push_button(ui_harness *h, int x, int y, bool down, int clicks);
void push_right_button(ui_harness *h, int x, int y, bool down);
void push_wheel(ui_harness *h, int x, int y, int dy);
/* A key press and release with the modifiers held in h->mods. */
void push_key(ui_harness *h, SDL_Keycode key);
/* Holds or lets go a modifier (a key event of its own, as SDL sends). */
void push_mod(ui_harness *h, SDL_Keymod mod, bool down);
void push_text(ui_harness *h, const char *utf8);

/* A full click at (x, y) with a frame after the press and the release. */
void click(ui_harness *h, int x, int y, ui_frame_fn fn, void *ctx);

/* The pixel at (x, y) of the last frame as R, G, B. */
void read_pixel(ui_harness *h, int x, int y, uint8_t rgb[3]);

/* Saves the last frame as a BMP (for looking at it). */
bool harness_screenshot(ui_harness *h, const char *path);

#endif
