/* fe_palette.c — the add-node search palette. */
#include "fe_palette.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_history.h"
#include "fe_selection.h"
#include "fe_ui.h"

#define ROWS_SHOWN 12

typedef struct entry {
    const fg_node_type *type;
} entry;

struct fe_palette {
    entry *all;
    size_t all_count;
    size_t *match; /* indices into all                          */
    size_t match_count;
    int open;
    char filter[128];
    size_t chosen; /* index into match                          */
    size_t scroll;
    fe_vec2 world; /* where the new node goes                   */
    fe_vec2 at;    /* the palette's top-left, window pixels     */
    /* A wire waiting for the new node (node NULL: none). */
    char *wire_node, *wire_port;
    int wire_from_output, wire_type;
    /* Shift+A also sends the text "A": the text of the opening frame's
     * key is not part of the filter. */
    int swallow_text;
};

static int by_id(const void *a, const void *b) {
    return strcmp(((const entry *)a)->type->full_id, ((const entry *)b)->type->full_id);
}

struct fe_palette *fe_palette_new(const fg_registry *reg) {
    struct fe_palette *p = calloc(1, sizeof *p);
    size_t n = fg_registry_type_count(reg);
    if (!p) return NULL;
    p->all = calloc(n ? n : 1, sizeof *p->all);
    p->match = calloc(n ? n : 1, sizeof *p->match);
    if (!p->all || !p->match) {
        fe_palette_free(p);
        return NULL;
    }
    for (size_t i = 0; i < n; i++) p->all[p->all_count++].type = fg_registry_type(reg, i);
    qsort(p->all, p->all_count, sizeof *p->all, by_id);
    return p;
}

void fe_palette_free(struct fe_palette *p) {
    if (!p) return;
    free(p->all);
    free(p->match);
    free(p->wire_node);
    free(p->wire_port);
    free(p);
}

/* Case-insensitive substring. */
static int contains(const char *hay, const char *needle, size_t n) {
    if (!hay) return 0;
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < n && hay[i] && tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i])) i++;
        if (i == n) return 1;
    }
    return 0;
}

/* Every word of the filter is in the id or name (names_only), or also in
 * the category or doc. */
static int matches_filter(const fg_node_type *t, const char *filter, int names_only) {
    const char *s = filter;
    while (*s) {
        while (*s == ' ') s++;
        size_t n = strcspn(s, " ");
        if (!n) break;
        int in_name = contains(t->full_id, s, n) || contains(t->desc->name, s, n);
        if (!in_name && (names_only || (!contains(t->desc->category, s, n) && !contains(t->desc->doc, s, n)))) return 0;
        s += n;
    }
    return 1;
}

static int port_takes(int port_type, int wire_type) {
    return port_type == wire_type || port_type == FG_TYPE_ANY || wire_type == FG_TYPE_ANY;
}

/* Could a node of type t take the wire?  Types whose ports follow their
 * params (a ports() callback) may, so they are listed. */
static int matches_wire(const struct fe_palette *p, const fg_node_type *t) {
    if (!p->wire_node) return 1;
    if (t->desc->ports) return 1;
    size_t n = p->wire_from_output ? t->desc->input_count : t->desc->output_count;
    for (size_t i = 0; i < n; i++) {
        const fg_port_desc *d = p->wire_from_output ? fg_desc_input(t->desc, i) : fg_desc_output(t->desc, i);
        if (p->wire_from_output ? port_takes(d->type, p->wire_type) : port_takes(p->wire_type, d->type)) return 1;
    }
    return 0;
}

/* Types whose id or name matches come first, then those whose doc does. */
static void refilter(struct fe_palette *p) {
    p->match_count = 0;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < p->all_count; i++) {
            const fg_node_type *t = p->all[i].type;
            int by_name = matches_filter(t, p->filter, 1);
            if (matches_wire(p, t) && (pass == 0 ? by_name : !by_name && matches_filter(t, p->filter, 0)))
                p->match[p->match_count++] = i;
        }
    p->chosen = 0;
    p->scroll = 0;
}

static void open_at(fe_app *app, fe_vec2 world) {
    struct fe_palette *p = app->palette;
    p->open = 1;
    p->swallow_text = 1;
    p->filter[0] = 0;
    p->world = world;
    p->at = fe_view_to_screen(&app->view, world);
    refilter(p);
}

void fe_palette_open(fe_app *app, fe_vec2 world) {
    struct fe_palette *p = app->palette;
    free(p->wire_node);
    free(p->wire_port);
    p->wire_node = p->wire_port = NULL;
    open_at(app, world);
}

void fe_palette_open_for_wire(fe_app *app, fe_vec2 world, const char *node, const char *port, int from_output,
                              int type) {
    struct fe_palette *p = app->palette;
    free(p->wire_node);
    free(p->wire_port);
    p->wire_node = fg_strdup(node);
    p->wire_port = fg_strdup(port);
    p->wire_from_output = from_output;
    p->wire_type = type;
    open_at(app, world);
}

int fe_palette_is_open(const fe_app *app) { return app->palette && app->palette->open; }
void fe_palette_close(fe_app *app) { app->palette->open = 0; }
size_t fe_palette_match_count(const fe_app *app) { return app->palette->match_count; }
const char *fe_palette_match(const fe_app *app, size_t i) {
    return i < app->palette->match_count ? app->palette->all[app->palette->match[i]].type->full_id : NULL;
}

/* Connect the new node to the waiting wire: the first free port of a
 * fitting type (or the first fitting one). */
static void connect_waiting_wire(fe_app *app, const char *id) {
    struct fe_palette *p = app->palette;
    const fe_port *ports;
    size_t n = p->wire_from_output ? fe_doc_inputs(app->doc, id, &ports) : fe_doc_outputs(app->doc, id, &ports);
    int best = -1;
    for (size_t i = 0; i < n; i++) {
        int ok =
            p->wire_from_output ? port_takes(ports[i].type, p->wire_type) : port_takes(p->wire_type, ports[i].type);
        if (!ok) continue;
        if (best < 0) best = (int)i;
        if (!p->wire_from_output || !fe_doc_input_source(app->doc, id, ports[i].id)) {
            best = (int)i;
            break;
        }
    }
    if (best < 0) {
        fe_canvas_say(app, "the new node has no port of the wire's type");
        return;
    }
    char why[256] = "", *port = fg_strdup(ports[best].id);
    int rc = p->wire_from_output ? fe_doc_connect(app->doc, id, port, p->wire_node, p->wire_port, why, sizeof why)
                                 : fe_doc_connect(app->doc, p->wire_node, p->wire_port, id, port, why, sizeof why);
    if (rc != 0) fe_canvas_say(app, why);
    free(port);
}

static void add_chosen(fe_app *app) {
    struct fe_palette *p = app->palette;
    if (p->chosen >= p->match_count) return;
    const fg_node_type *t = p->all[p->match[p->chosen]].type;
    char id[FE_ID_MAX];
    fe_vec2 at = fe_snap2(p->world, 20);
    if (p->wire_node && !p->wire_from_output) at.x -= (float)FE_NODE_WIDTH; /* left of the input it feeds */
    fe_history_begin(app->history, app->doc, "Add node");
    if (fe_doc_add_node(app->doc, t->full_id, at.x, at.y, id) == 0) {
        if (p->wire_node && fe_doc_has_node(app->doc, p->wire_node)) connect_waiting_wire(app, id);
        fe_selection_clear(app->selection);
        fe_selection_add(app->selection, id);
    } else {
        fe_app_status(app, 5, "cannot add a node of type %s", t->full_id);
    }
    fe_history_end(app->history, app->doc);
    p->open = 0;
}

static float row_height(const fe_app *app) { return 36 * app->scale; }

static fe_rect palette_rect(const fe_app *app) {
    const struct fe_palette *p = app->palette;
    float w = 440 * app->scale, head = 34 * app->scale;
    size_t rows = p->match_count < ROWS_SHOWN ? p->match_count : ROWS_SHOWN;
    float h = head + (float)(rows ? rows : 1) * row_height(app) + 6 * app->scale;
    float x = p->at.x, y = p->at.y;
    if (x + w > (float)app->width) x = (float)app->width - w;
    if (y + h > (float)app->height) y = (float)app->height - h;
    return fe_rect_make(x < 0 ? 0 : x, y < 0 ? 0 : y, w, h);
}

static void move_choice(struct fe_palette *p, int delta) {
    if (!p->match_count) return;
    long c = (long)p->chosen + delta;
    if (c < 0) c = 0;
    if (c >= (long)p->match_count) c = (long)p->match_count - 1;
    p->chosen = (size_t)c;
    if (p->chosen < p->scroll) p->scroll = p->chosen;
    if (p->chosen >= p->scroll + ROWS_SHOWN) p->scroll = p->chosen - ROWS_SHOWN + 1;
}

static void backspace(char *s) {
    size_t n = strlen(s);
    while (n > 0 && ((unsigned char)s[n - 1] & 0xC0) == 0x80) n--; /* continuation bytes */
    if (n > 0) n--;
    s[n] = 0;
}

int fe_palette_event(fe_app *app, const SDL_Event *e) {
    struct fe_palette *p = app->palette;
    if (!p->open) return 0;
    switch (e->type) {
    case SDL_TEXTINPUT:
        if (p->swallow_text && (!strcmp(e->text.text, "A") || !strcmp(e->text.text, "a"))) {
            p->swallow_text = 0;
            return 1;
        }
        if (strlen(p->filter) + strlen(e->text.text) < sizeof p->filter) strcat(p->filter, e->text.text);
        refilter(p);
        return 1;
    case SDL_KEYDOWN:
        switch (e->key.keysym.sym) {
        case SDLK_ESCAPE: p->open = 0; break;
        case SDLK_RETURN:
        case SDLK_KP_ENTER: add_chosen(app); break;
        case SDLK_UP: move_choice(p, -1); break;
        case SDLK_DOWN: move_choice(p, 1); break;
        case SDLK_PAGEUP: move_choice(p, -ROWS_SHOWN); break;
        case SDLK_PAGEDOWN: move_choice(p, ROWS_SHOWN); break;
        case SDLK_BACKSPACE:
            backspace(p->filter);
            refilter(p);
            break;
        default: break;
        }
        return 1; /* no shortcut fires while typing a filter */
    case SDL_MOUSEWHEEL: move_choice(p, e->wheel.y > 0 ? -3 : 3); return 1;
    case SDL_MOUSEBUTTONDOWN: {
        fe_rect r = palette_rect(app);
        float x = (float)e->button.x * app->scale, y = (float)e->button.y * app->scale;
        if (!fe_rect_contains(r, x, y)) {
            p->open = 0;
            return 1;
        }
        float head = 34 * app->scale;
        if (y >= r.y + head) {
            size_t row = (size_t)((y - r.y - head) / row_height(app)) + p->scroll;
            if (row < p->match_count) {
                p->chosen = row;
                add_chosen(app);
            }
        }
        return 1;
    }
    case SDL_MOUSEBUTTONUP:
    case SDL_MOUSEMOTION: return 1;
    default: return 0;
    }
}

void fe_palette_draw(fe_app *app) {
    struct fe_palette *p = app->palette;
    p->swallow_text = 0;
    if (!p->open) return;
    fe_rect r = palette_rect(app);
    float s = app->scale, head = 34 * s;
    int px = fe_ui_font_px(app->ui), small = (int)(px * 0.85f);
    fe_draw_rounded_rect(app->ui, r, 6 * s, fe_rgba(28, 30, 36, 250));
    fe_draw_rounded_rect_outline(app->ui, r, 6 * s, 1, fe_rgba(90, 110, 160, 255));
    fe_rect field = fe_rect_make(r.x + 6 * s, r.y + 6 * s, r.w - 12 * s, head - 10 * s);
    fe_draw_rounded_rect(app->ui, field, 3 * s, fe_rgba(18, 19, 23, 255));
    const char *hint = p->wire_node ? "Add a node for the wire: type to search" : "Add a node: type to search";
    float tx = field.x + 6 * s, ty = field.y + (field.h - fe_text_height(app->ui, px)) / 2;
    if (p->filter[0]) {
        float w = fe_draw_text(app->ui, tx, ty, px, p->filter, fe_rgba(240, 240, 245, 255));
        fe_draw_rect(app->ui, fe_rect_make(tx + w + 1, ty, 2 * s, fe_text_height(app->ui, px)),
                     fe_rgba(240, 240, 245, 255));
    } else {
        fe_draw_text(app->ui, tx, ty, px, hint, fe_rgba(120, 124, 132, 255));
    }
    fe_draw_push_clip(app->ui, r);
    if (!p->match_count)
        fe_draw_text(app->ui, r.x + 12 * s, r.y + head + 8 * s, px, "no node type matches",
                     fe_rgba(200, 140, 120, 255));
    for (size_t k = 0; k < ROWS_SHOWN && p->scroll + k < p->match_count; k++) {
        size_t i = p->scroll + k;
        const fg_node_type *t = p->all[p->match[i]].type;
        float y = r.y + head + (float)k * row_height(app);
        if (i == p->chosen)
            fe_draw_rect(app->ui, fe_rect_make(r.x + 2 * s, y, r.w - 4 * s, row_height(app)),
                         fe_rgba(60, 80, 130, 255));
        fe_draw_text(app->ui, r.x + 12 * s, y + 2 * s, px, t->full_id, fe_rgba(240, 240, 245, 255));
        const char *doc = t->desc->doc ? t->desc->doc : t->desc->name;
        if (doc) {
            size_t n = strcspn(doc, ".\n");
            fe_draw_text_n(app->ui, r.x + 12 * s, y + 3 * s + fe_text_height(app->ui, px), small, doc, n,
                           fe_rgba(150, 154, 162, 255));
        }
    }
    fe_draw_pop_clip(app->ui);
}
