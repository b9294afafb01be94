#include "ui_harness.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

bool harness_open(ui_harness *h, int width, int height) {
    memset(h, 0, sizeof *h);
    SDL_setenv("SDL_VIDEODRIVER", "offscreen", 0);
    /* The software renderer draws into the window's own surface: no GL
     * texture behind it, so Mesa's EGL is never loaded (it leaks at exit). */
    SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        fprintf(stderr, "SDL_Init: %s\n", SDL_GetError());
        return false;
    }
    h->window = SDL_CreateWindow("fe_ui test", 0, 0, width, height, 0);
    if (!h->window) {
        fprintf(stderr, "SDL_CreateWindow: %s\n", SDL_GetError());
        return false;
    }
    h->renderer = SDL_CreateRenderer(h->window, -1, SDL_RENDERER_SOFTWARE);
    if (!h->renderer) {
        fprintf(stderr, "SDL_CreateRenderer: %s\n", SDL_GetError());
        return false;
    }
    h->ui = fe_ui_new(h->renderer, 0);
    if (!h->ui) {
        fprintf(stderr, "fe_ui_new: %s\n", SDL_GetError());
        return false;
    }
    h->width = width;
    h->height = height;
    return true;
}

void harness_close(ui_harness *h) {
    fe_ui_free(h->ui);
    if (h->renderer) SDL_DestroyRenderer(h->renderer);
    if (h->window) SDL_DestroyWindow(h->window);
    SDL_Quit();
}

void harness_frame(ui_harness *h, ui_frame_fn fn, void *ctx) {
    SDL_Event e;
    while (SDL_PollEvent(&e)) fe_ui_event(h->ui, &e);
    int w, hh;
    SDL_GetRendererOutputSize(h->renderer, &w, &hh);
    SDL_SetRenderDrawColor(h->renderer, 10, 20, 30, 255);
    SDL_RenderClear(h->renderer);
    fe_ui_begin(h->ui, w, hh);
    if (fn) fn(h->ui, ctx);
    fe_ui_end(h->ui);
}

void harness_present(ui_harness *h) { SDL_RenderPresent(h->renderer); }

static Uint32 window_id(ui_harness *h) { return SDL_GetWindowID(h->window); }

void push_motion(ui_harness *h, int x, int y) {
    SDL_Event e = {0};
    e.type = SDL_MOUSEMOTION;
    e.motion.windowID = window_id(h);
    e.motion.x = x;
    e.motion.y = y;
    if (SDL_PushEvent(&e) != 1) fprintf(stderr, "SDL_PushEvent(motion) refused: %s\n", SDL_GetError());
}

static void push_button_of(ui_harness *h, Uint8 button, int x, int y, bool down, int clicks) {
    SDL_Event e = {0};
    e.type = down ? SDL_MOUSEBUTTONDOWN : SDL_MOUSEBUTTONUP;
    e.button.windowID = window_id(h);
    e.button.button = button;
    e.button.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.button.clicks = (Uint8)clicks;
    e.button.x = x;
    e.button.y = y;
    SDL_PushEvent(&e);
}

void push_button(ui_harness *h, int x, int y, bool down, int clicks) {
    push_button_of(h, SDL_BUTTON_LEFT, x, y, down, clicks);
}

void push_right_button(ui_harness *h, int x, int y, bool down) { push_button_of(h, SDL_BUTTON_RIGHT, x, y, down, 1); }

void push_wheel(ui_harness *h, int x, int y, int dy) {
    SDL_Event e = {0};
    e.type = SDL_MOUSEWHEEL;
    e.wheel.windowID = window_id(h);
    e.wheel.y = dy;
    e.wheel.preciseY = (float)dy;
    e.wheel.mouseX = x;
    e.wheel.mouseY = y;
    SDL_PushEvent(&e);
}

static void push_key_event(ui_harness *h, SDL_Keycode key, bool down) {
    SDL_Event e = {0};
    e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
    e.key.windowID = window_id(h);
    e.key.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.key.keysym.sym = key;
    e.key.keysym.scancode = SDL_GetScancodeFromKey(key);
    e.key.keysym.mod = (Uint16)h->mods;
    SDL_PushEvent(&e);
}

void push_key(ui_harness *h, SDL_Keycode key) {
    push_key_event(h, key, true);
    push_key_event(h, key, false);
}

void push_mod(ui_harness *h, SDL_Keymod mod, bool down) {
    SDL_Keycode key = (mod & KMOD_SHIFT) ? SDLK_LSHIFT : (mod & KMOD_CTRL) ? SDLK_LCTRL : SDLK_LALT;
    if (down) h->mods = (SDL_Keymod)(h->mods | mod);
    else h->mods = (SDL_Keymod)(h->mods & ~mod);
    push_key_event(h, key, down);
}

void push_text(ui_harness *h, const char *utf8) {
    SDL_Event e = {0};
    e.type = SDL_TEXTINPUT;
    e.text.windowID = window_id(h);
    snprintf(e.text.text, sizeof e.text.text, "%s", utf8);
    SDL_PushEvent(&e);
}

void click(ui_harness *h, int x, int y, ui_frame_fn fn, void *ctx) {
    push_motion(h, x, y);
    harness_frame(h, fn, ctx);
    push_button(h, x, y, true, 1);
    harness_frame(h, fn, ctx);
    push_button(h, x, y, false, 1);
    harness_frame(h, fn, ctx);
}

void read_pixel(ui_harness *h, int x, int y, uint8_t rgb[3]) {
    SDL_Rect r = {x, y, 1, 1};
    uint32_t px = 0;
    if (SDL_RenderReadPixels(h->renderer, &r, SDL_PIXELFORMAT_ARGB8888, &px, 4) != 0) {
        fprintf(stderr, "SDL_RenderReadPixels: %s\n", SDL_GetError());
        fg_check_failures++;
    }
    rgb[0] = (uint8_t)(px >> 16);
    rgb[1] = (uint8_t)(px >> 8);
    rgb[2] = (uint8_t)px;
}

bool harness_screenshot(ui_harness *h, const char *path) {
    SDL_Surface *s = SDL_CreateRGBSurfaceWithFormat(0, h->width, h->height, 32, SDL_PIXELFORMAT_ARGB8888);
    if (!s) return false;
    bool ok = SDL_RenderReadPixels(h->renderer, NULL, SDL_PIXELFORMAT_ARGB8888, s->pixels, s->pitch) == 0 &&
              SDL_SaveBMP(s, path) == 0;
    SDL_FreeSurface(s);
    return ok;
}
