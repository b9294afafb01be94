/* fe_test_driver.c — scripted runs of the editor's window. */
#define _XOPEN_SOURCE 700
#include "fe_test_driver.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

#include "fe_doc.h"
#include "fe_node_draw.h"
#include "fe_recovery.h"
#include "fe_minimap.h"
#include "fe_selection.h"
#include <math.h>

static void die(const char *fmt, const char *arg) {
    fprintf(stderr, "fe_test: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n");
    exit(1);
}

void fe_test_env(const char *work_dir, const char *plugin_dir) {
    char buf[4096];
    mkdir(work_dir, 0755);
    if (!getenv("SDL_VIDEODRIVER")) setenv("SDL_VIDEODRIVER", "offscreen", 1);
    setenv("SDL_RENDER_DRIVER", "software", 0);
    setenv("SDL_FRAMEBUFFER_ACCELERATION", "0", 0); /* no GL behind the window surface */
    setenv("SDL_AUDIODRIVER", "dummy", 0);
    snprintf(buf, sizeof buf, "%s/config", work_dir);
    mkdir(buf, 0755);
    setenv("XDG_CONFIG_HOME", buf, 1);
    snprintf(buf, sizeof buf, "%s/config/facegraph/recent", work_dir);
    remove(buf);
    snprintf(buf, sizeof buf, "%s/state", work_dir);
    mkdir(buf, 0755);
    setenv("XDG_STATE_HOME", buf, 1);
    /* A run killed by a timeout leaves its autosave: start clean. */
    snprintf(buf, sizeof buf, "%s/state/facegraph/untitled.recovery", work_dir);
    remove(buf);
    snprintf(buf, sizeof buf, "%s/cache", work_dir);
    setenv("FACEGRAPH_CACHE_DIR", buf, 0);
    if (plugin_dir) setenv("FACEGRAPH_PLUGIN_PATH", plugin_dir, 1);
}

fe_app *fe_test_open(const char *graph, int width, int height, int eval, const char *const *extra) {
    const char *argv[32];
    char size[32], err[512];
    int argc = 0;
    snprintf(size, sizeof size, "%dx%d", width, height);
    argv[argc++] = "facegraph-editor";
    argv[argc++] = "--size";
    argv[argc++] = size;
    if (!eval) argv[argc++] = "--no-eval";
    for (size_t i = 0; extra && extra[i] && argc < 30; i++) argv[argc++] = extra[i];
    if (graph) argv[argc++] = graph;
    argv[argc] = NULL;
    fe_app *app = fe_app_new(argc, (char **)argv, err, sizeof err);
    if (!app) die("cannot open the editor: %s", err);
    fe_test_frames(app, 2);
    return app;
}

void fe_test_frames(fe_app *app, int n) {
    for (int i = 0; i < n; i++) fe_app_frame(app);
}

fe_vec2 fe_test_world_to_window(const fe_app *app, fe_vec2 world) {
    fe_vec2 p = fe_view_to_screen(&app->view, world);
    return (fe_vec2){p.x / app->scale, p.y / app->scale};
}

fe_vec2 fe_test_node_title(const fe_app *app, const char *id) {
    if (!fe_doc_has_node(app->doc, id)) die("no node \"%s\"", id);
    fe_box b = fe_node_box(app->doc, id);
    return fe_test_world_to_window(app, (fe_vec2){b.x + b.w / 2, b.y + (float)FE_NODE_HEADER / 2});
}

static fe_vec2 port(const fe_app *app, const char *id, const char *name, int output) {
    const fe_port *ports;
    size_t n = output ? fe_doc_outputs(app->doc, id, &ports) : fe_doc_inputs(app->doc, id, &ports);
    for (size_t i = 0; i < n; i++)
        if (!strcmp(ports[i].id, name))
            return fe_test_world_to_window(app, output ? fe_node_output_pos(app->doc, id, i)
                                                       : fe_node_input_pos(app->doc, id, i));
    fprintf(stderr, "fe_test: node %s has no %s port %s\n", id, output ? "output" : "input", name);
    exit(1);
}

fe_vec2 fe_test_input(const fe_app *app, const char *id, const char *name) { return port(app, id, name, 0); }
fe_vec2 fe_test_output(const fe_app *app, const char *id, const char *name) { return port(app, id, name, 1); }

static int empty_at(const fe_app *app, fe_vec2 w) {
    fe_vec2 px = {w.x * app->scale, w.y * app->scale};
    fe_rect m = fe_minimap_rect(app);
    if (!fe_box_contains(app->view.screen, px) || fe_rect_contains(m, px.x, px.y)) return 0;
    fe_vec2 world = fe_view_to_world(&app->view, px);
    for (size_t i = 0; i < fe_doc_node_count(app->doc); i++) {
        fe_box b = fe_node_box(app->doc, fe_doc_node_id(app->doc, i));
        float pad = 24 / app->view.zoom; /* clear of ports and status lines */
        if (fe_box_contains((fe_box){b.x - pad, b.y - pad, b.w + 2 * pad, b.h + 3 * pad}, world)) return 0;
    }
    return 1;
}

fe_vec2 fe_test_empty_spot(const fe_app *app, fe_vec2 near) {
    for (float r = 0; r < 2000; r += 8)
        for (int k = 0; k < 16; k++) {
            float a = (float)k * 0.3927f;
            fe_vec2 p = {near.x + r * cosf(a), near.y + r * sinf(a)};
            if (empty_at(app, p)) return p;
        }
    die("no empty canvas near %s", "the point");
    return near;
}

static Uint32 window_id(const fe_app *app) { return SDL_GetWindowID(app->window); }

static void push(SDL_Event *e) {
    if (SDL_PushEvent(e) < 0) die("SDL_PushEvent: %s", SDL_GetError());
}

static Uint32 buttons_held;

void fe_test_move(fe_app *app, fe_vec2 at) {
    static fe_vec2 last;
    SDL_Event e = {0};
    e.motion.type = SDL_MOUSEMOTION;
    e.motion.windowID = window_id(app);
    e.motion.state = buttons_held;
    e.motion.x = (int)(at.x + 0.5f);
    e.motion.y = (int)(at.y + 0.5f);
    e.motion.xrel = e.motion.x - (int)last.x;
    e.motion.yrel = e.motion.y - (int)last.y;
    last = at;
    push(&e);
    fe_app_frame(app);
}

static void button(fe_app *app, fe_vec2 at, int b, int down, int clicks) {
    SDL_Event e = {0};
    e.button.type = down ? SDL_MOUSEBUTTONDOWN : SDL_MOUSEBUTTONUP;
    e.button.windowID = window_id(app);
    e.button.button = (Uint8)b;
    e.button.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.button.clicks = (Uint8)clicks;
    e.button.x = (int)(at.x + 0.5f);
    e.button.y = (int)(at.y + 0.5f);
    if (down) buttons_held |= SDL_BUTTON(b);
    else buttons_held &= ~SDL_BUTTON(b);
    push(&e);
    fe_app_frame(app);
}

void fe_test_click(fe_app *app, fe_vec2 at, int b, SDL_Keymod mods) {
    SDL_SetModState(mods);
    fe_test_move(app, at);
    button(app, at, b, 1, 1);
    button(app, at, b, 0, 1);
    SDL_SetModState(KMOD_NONE);
}

void fe_test_double_click(fe_app *app, fe_vec2 at) {
    fe_test_move(app, at);
    button(app, at, SDL_BUTTON_LEFT, 1, 1);
    button(app, at, SDL_BUTTON_LEFT, 0, 1);
    button(app, at, SDL_BUTTON_LEFT, 1, 2);
    button(app, at, SDL_BUTTON_LEFT, 0, 2);
}

void fe_test_drag(fe_app *app, fe_vec2 from, fe_vec2 to, int b, SDL_Keymod mods) {
    enum { STEPS = 6 };
    SDL_SetModState(mods);
    fe_test_move(app, from);
    button(app, from, b, 1, 1);
    for (int i = 1; i <= STEPS; i++) {
        float t = (float)i / STEPS;
        fe_test_move(app, (fe_vec2){from.x + (to.x - from.x) * t, from.y + (to.y - from.y) * t});
    }
    button(app, to, b, 0, 1);
    SDL_SetModState(KMOD_NONE);
}

void fe_test_wheel(fe_app *app, fe_vec2 at, int steps) {
    fe_test_move(app, at);
    SDL_Event e = {0};
    e.wheel.type = SDL_MOUSEWHEEL;
    e.wheel.windowID = window_id(app);
    e.wheel.y = steps;
    e.wheel.preciseY = (float)steps;
    e.wheel.mouseX = (int)at.x;
    e.wheel.mouseY = (int)at.y;
    push(&e);
    fe_app_frame(app);
}

static void push_key(fe_app *app, int down, SDL_Keycode key, SDL_Keymod mods) {
    SDL_Event e = {0};
    e.key.type = down ? SDL_KEYDOWN : SDL_KEYUP;
    e.key.windowID = window_id(app);
    e.key.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.key.keysym.sym = key;
    e.key.keysym.scancode = SDL_GetScancodeFromKey(key);
    e.key.keysym.mod = (Uint16)mods;
    push(&e);
}

/* The key with mods held, then the modifier keys let go (so whoever
 * tracks modifiers from key events sees them released). */
void fe_test_key(fe_app *app, SDL_Keycode key, SDL_Keymod mods) {
    SDL_SetModState(mods);
    push_key(app, 1, key, mods);
    fe_app_frame(app);
    push_key(app, 0, key, mods);
    if (mods & KMOD_CTRL) push_key(app, 0, SDLK_LCTRL, KMOD_NONE);
    if (mods & KMOD_SHIFT) push_key(app, 0, SDLK_LSHIFT, KMOD_NONE);
    if (mods & KMOD_ALT) push_key(app, 0, SDLK_LALT, KMOD_NONE);
    SDL_SetModState(KMOD_NONE);
    fe_app_frame(app);
}

/* An SDL_TEXTINPUT event holds at most 31 bytes: longer text comes as
 * several events, split on UTF-8 character boundaries, as SDL does. */
void fe_test_type(fe_app *app, const char *text) {
    size_t len = strlen(text), at = 0;
    while (at < len) {
        SDL_Event e = {0};
        size_t n = len - at < sizeof e.text.text - 1 ? len - at : sizeof e.text.text - 1;
        while (n > 0 && at + n < len && ((unsigned char)text[at + n] & 0xC0) == 0x80) n--;
        e.text.type = SDL_TEXTINPUT;
        e.text.windowID = window_id(app);
        memcpy(e.text.text, text + at, n);
        push(&e);
        at += n;
    }
    fe_app_frame(app);
}

char *fe_test_add_node(fe_app *app, fe_vec2 at, const char *filter) {
    fe_test_move(app, at);
    fe_test_key(app, SDLK_TAB, KMOD_NONE);
    fe_test_type(app, filter);
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    const char *id = fe_selection_active(app->selection);
    if (!id) die("the palette added no node for \"%s\"", filter);
    return fg_strdup(id);
}

void fe_test_connect(fe_app *app, const char *src, const char *out_port, const char *dst, const char *in_port) {
    fe_test_drag(app, fe_test_output(app, src, out_port), fe_test_input(app, dst, in_port), SDL_BUTTON_LEFT, KMOD_NONE);
}

static int screenshot(fe_app *app, const char *path, int canvas_only) {
    fe_app_draw(app);
    SDL_Rect r = {0, 0, app->width, app->height};
    if (canvas_only)
        r = (SDL_Rect){(int)app->view.screen.x, (int)app->view.screen.y, (int)app->view.screen.w,
                       (int)app->view.screen.h};
    unsigned char *rgba = malloc((size_t)r.w * (size_t)r.h * 4);
    if (!rgba) return -1;
    int rc = SDL_RenderReadPixels(app->renderer, &r, SDL_PIXELFORMAT_ABGR8888, rgba, r.w * 4);
    if (rc == 0) rc = stbi_write_png(path, r.w, r.h, 4, rgba, r.w * 4) ? 0 : -1;
    else fprintf(stderr, "fe_test: SDL_RenderReadPixels: %s\n", SDL_GetError());
    free(rgba);
    SDL_RenderPresent(app->renderer);
    return rc;
}

int fe_test_screenshot(fe_app *app, const char *path) { return screenshot(app, path, 0); }
int fe_test_screenshot_canvas(fe_app *app, const char *path) { return screenshot(app, path, 1); }

static int copy_file(const char *from, const char *to) {
    char *text = NULL;
    FILE *in = fopen(from, "rb"), *out = NULL;
    int rc = -1;
    if (!in) return -1;
    fseek(in, 0, SEEK_END);
    long n = ftell(in);
    fseek(in, 0, SEEK_SET);
    text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, in) == (size_t)n && (out = fopen(to, "wb")) &&
        fwrite(text, 1, (size_t)n, out) == (size_t)n)
        rc = 0;
    if (out && fclose(out) != 0) rc = -1;
    fclose(in);
    free(text);
    return rc;
}

int fe_test_png_compare(const char *actual, const char *golden, int tolerance, double max_bad_fraction, char *msg,
                        size_t msg_size) {
    const char *update = getenv("FE_UPDATE_GOLDEN");
    if (update && !strcmp(update, "1")) {
        snprintf(msg, msg_size, "golden %s rewritten", golden);
        return copy_file(actual, golden);
    }
    int aw, ah, ac, gw, gh, gc;
    unsigned char *a = stbi_load(actual, &aw, &ah, &ac, 4), *g = stbi_load(golden, &gw, &gh, &gc, 4);
    int rc = 0;
    if (!a || !g) {
        snprintf(msg, msg_size, "cannot read %s", !a ? actual : golden);
        rc = -1;
    } else if (aw != gw || ah != gh) {
        snprintf(msg, msg_size, "%s is %dx%d, the golden %s is %dx%d", actual, aw, ah, golden, gw, gh);
        rc = 1;
    } else {
        size_t bad = 0, n = (size_t)aw * (size_t)ah;
        for (size_t i = 0; i < n; i++)
            for (int c = 0; c < 3; c++)
                if (abs(a[i * 4 + c] - g[i * 4 + c]) > tolerance) {
                    bad++;
                    break;
                }
        double fraction = (double)bad / (double)n;
        snprintf(msg, msg_size, "%s: %.3f%% of the pixels differ from %s by more than %d", actual, 100 * fraction,
                 golden, tolerance);
        rc = fraction > max_bad_fraction;
    }
    stbi_image_free(a);
    stbi_image_free(g);
    return rc;
}

void fe_test_write_graph(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    if (!f || fputs(text, f) < 0 || fclose(f) != 0) die("cannot write %s", path);
    char *recovery = fe_recovery_path(path);
    if (recovery) remove(recovery);
    free(recovery);
}

char *fe_test_copy_graph(const char *graph, const char *dir) {
    char *text = fe_test_read_file(graph);
    const char *slash = strrchr(graph, '/');
    char *copy = fg_strfmt("%s/%s", dir, slash ? slash + 1 : graph);
    if (!text || !copy) die("cannot read %s", graph);
    fe_test_write_graph(copy, text);
    free(text);
    return copy;
}

char *fe_test_read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}
