/* fe_app.c — the editor's window and its loop. */
#include "fe_app.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_size(const char *s, int *w, int *h) {
    char tail;
    return sscanf(s, "%dx%d%c", w, h, &tail) == 2 && *w >= 320 && *h >= 240 && *w <= 16384 && *h <= 16384;
}

fe_app *fe_app_new(int argc, char **argv, char *err, size_t err_size) {
    int w = 1280, h = 720, hidden = 0;
    const char *graph = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc) {
            if (!parse_size(argv[++i], &w, &h)) {
                snprintf(err, err_size, "--size: expected WxH (at least 320x240), got \"%s\"", argv[i]);
                return NULL;
            }
        } else if (!strcmp(argv[i], "--hidden")) {
            hidden = 1;
        } else if (!strcmp(argv[i], "--no-eval")) {
        } else if (argv[i][0] == '-' && argv[i][1]) {
            snprintf(err, err_size, "unknown option \"%s\" (usage: facegraph-editor [--size WxH] [GRAPH])", argv[i]);
            return NULL;
        } else if (graph) {
            snprintf(err, err_size, "one graph file at a time (got \"%s\" and \"%s\")", graph, argv[i]);
            return NULL;
        } else {
            graph = argv[i];
        }
    }
    if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_EVENTS) != 0) {
        snprintf(err, err_size, "cannot start SDL video: %s", SDL_GetError());
        return NULL;
    }
    fe_app *app = calloc(1, sizeof *app);
    if (!app) {
        snprintf(err, err_size, "out of memory");
        SDL_Quit();
        return NULL;
    }
    Uint32 flags = SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI | (hidden ? SDL_WINDOW_HIDDEN : 0);
    app->window = SDL_CreateWindow("facegraph-editor", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, w, h, flags);
    if (app->window) app->renderer = SDL_CreateRenderer(app->window, -1, SDL_RENDERER_SOFTWARE);
    if (!app->renderer) {
        snprintf(err, err_size, "cannot open a window: %s", SDL_GetError());
        fe_app_free(app);
        return NULL;
    }
    SDL_GetRendererOutputSize(app->renderer, &app->width, &app->height);
    app->scale = (float)app->width / (float)w;
    fe_view_init(&app->view, (fe_box){0, 0, (float)app->width, (float)app->height});
    (void)graph;
    return app;
}

void fe_app_status(fe_app *app, double seconds, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(app->status, sizeof app->status, fmt, ap);
    va_end(ap);
    app->status_until = SDL_GetTicks() + (uint32_t)(seconds * 1000);
}

int fe_app_frame(fe_app *app) {
    SDL_Event e;
    while (SDL_PollEvent(&e))
        if (e.type == SDL_QUIT) app->done = 1;
    SDL_SetRenderDrawColor(app->renderer, 30, 32, 36, 255);
    SDL_RenderClear(app->renderer);
    SDL_RenderPresent(app->renderer);
    return !app->done;
}

void fe_app_free(fe_app *app) {
    if (!app) return;
    free(app->active_node);
    if (app->renderer) SDL_DestroyRenderer(app->renderer);
    if (app->window) SDL_DestroyWindow(app->window);
    free(app);
    SDL_Quit();
}
