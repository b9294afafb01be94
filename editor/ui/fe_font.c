#include "fe_font.h"

#include <SDL_ttf.h>
#include <stdlib.h>
#include <string.h>

enum { MIN_PX = 4, MAX_PX = 512, PAGE_PADDING = 1 };

typedef struct glyph_slot {
    uint32_t cp;
    bool used;
    bool rastered;
    fe_glyph glyph;
} glyph_slot;

typedef struct atlas_page {
    SDL_Texture *texture;
    int side;
    int shelf_x, shelf_y, shelf_h; /* the shelf being filled */
} atlas_page;

typedef struct font_size {
    int px;
    TTF_Font *ttf;
    glyph_slot *slots; /* open addressing, capacity a power of two */
    size_t capacity, count;
    atlas_page *pages;
    int page_count;
    uint64_t last_used;
} font_size;

struct fe_font {
    SDL_Renderer *renderer;
    char *path;
    int max_sizes;
    font_size *sizes;
    int size_count, size_capacity;
    uint64_t frame;
    int textures_made;
};

fe_font *fe_font_open(SDL_Renderer *renderer, const char *path, int max_sizes) {
    if (!TTF_WasInit() && TTF_Init() != 0) return NULL;
    /* Open once now so a missing or broken file fails here, not mid-frame. */
    TTF_Font *probe = TTF_OpenFont(path, 12);
    if (!probe) return NULL;
    TTF_CloseFont(probe);
    fe_font *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    f->renderer = renderer;
    size_t path_len = strlen(path) + 1;
    f->path = malloc(path_len);
    if (f->path) memcpy(f->path, path, path_len);
    f->max_sizes = max_sizes > 1 ? max_sizes : 1;
    if (!f->path) {
        free(f);
        return NULL;
    }
    return f;
}

static void size_release(font_size *s) {
    for (int i = 0; i < s->page_count; i++) SDL_DestroyTexture(s->pages[i].texture);
    free(s->pages);
    free(s->slots);
    if (s->ttf) TTF_CloseFont(s->ttf);
    memset(s, 0, sizeof *s);
}

void fe_font_close(fe_font *f) {
    if (!f) return;
    for (int i = 0; i < f->size_count; i++) size_release(&f->sizes[i]);
    free(f->sizes);
    free(f->path);
    free(f);
}

static void drop_size(fe_font *f, int index) {
    size_release(&f->sizes[index]);
    f->sizes[index] = f->sizes[f->size_count - 1];
    f->size_count--;
}

void fe_font_frame(fe_font *f) {
    f->frame++;
    while (f->size_count > f->max_sizes) {
        int oldest = 0;
        for (int i = 1; i < f->size_count; i++)
            if (f->sizes[i].last_used < f->sizes[oldest].last_used) oldest = i;
        drop_size(f, oldest);
    }
}

static int clamp_px(int px) { return px < MIN_PX ? MIN_PX : px > MAX_PX ? MAX_PX : px; }

static font_size *find_size(fe_font *f, int px) {
    px = clamp_px(px);
    for (int i = 0; i < f->size_count; i++)
        if (f->sizes[i].px == px) {
            f->sizes[i].last_used = f->frame;
            return &f->sizes[i];
        }
    if (f->size_count == f->size_capacity) {
        int capacity = f->size_capacity ? f->size_capacity * 2 : 8;
        font_size *grown = realloc(f->sizes, (size_t)capacity * sizeof *grown);
        if (!grown) return NULL;
        f->sizes = grown;
        f->size_capacity = capacity;
    }
    TTF_Font *ttf = TTF_OpenFont(f->path, px);
    if (!ttf) return NULL;
    TTF_SetFontHinting(ttf, TTF_HINTING_LIGHT);
    font_size *s = &f->sizes[f->size_count++];
    memset(s, 0, sizeof *s);
    s->px = px;
    s->ttf = ttf;
    s->last_used = f->frame;
    return s;
}

static size_t slot_index(uint32_t cp, size_t capacity) { return (size_t)((cp * 2654435761u) & (capacity - 1)); }

static bool grow_slots(font_size *s) {
    size_t capacity = s->capacity ? s->capacity * 2 : 256;
    glyph_slot *slots = calloc(capacity, sizeof *slots);
    if (!slots) return false;
    for (size_t i = 0; i < s->capacity; i++) {
        if (!s->slots[i].used) continue;
        size_t j = slot_index(s->slots[i].cp, capacity);
        while (slots[j].used) j = (j + 1) & (capacity - 1);
        slots[j] = s->slots[i];
    }
    free(s->slots);
    s->slots = slots;
    s->capacity = capacity;
    return true;
}

static glyph_slot *find_slot(font_size *s, uint32_t cp) {
    if ((s->count + 1) * 10 > s->capacity * 7 && !grow_slots(s)) return NULL;
    size_t i = slot_index(cp, s->capacity);
    while (s->slots[i].used && s->slots[i].cp != cp) i = (i + 1) & (s->capacity - 1);
    glyph_slot *slot = &s->slots[i];
    if (!slot->used) {
        int minx = 0, maxx = 0, miny = 0, maxy = 0, advance = 0;
        if (TTF_GlyphMetrics32(s->ttf, cp, &minx, &maxx, &miny, &maxy, &advance) != 0) advance = 0;
        memset(slot, 0, sizeof *slot);
        slot->used = true;
        slot->cp = cp;
        slot->glyph.advance = advance;
        s->count++;
    }
    return slot;
}

/* A page side that holds a few hundred glyphs of this size. */
static int page_side_for(int px) { return px <= 16 ? 256 : px <= 40 ? 512 : px <= 100 ? 1024 : 2048; }

static atlas_page *new_page(fe_font *f, font_size *s, int min_side) {
    int side = page_side_for(s->px);
    while (side < min_side) side *= 2;
    atlas_page *pages = realloc(s->pages, (size_t)(s->page_count + 1) * sizeof *pages);
    if (!pages) return NULL;
    s->pages = pages;
    SDL_Texture *t = SDL_CreateTexture(f->renderer, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STATIC, side, side);
    if (!t) return NULL;
    void *clear = calloc((size_t)side * side, 4);
    if (!clear) {
        SDL_DestroyTexture(t);
        return NULL;
    }
    SDL_UpdateTexture(t, NULL, clear, side * 4);
    free(clear);
    SDL_SetTextureBlendMode(t, SDL_BLENDMODE_BLEND);
    atlas_page *p = &s->pages[s->page_count++];
    memset(p, 0, sizeof *p);
    p->texture = t;
    p->side = side;
    f->textures_made++;
    return p;
}

/* Finds room for a w x h bitmap on the last page (a new shelf or a new page
 * when it is full). */
static atlas_page *place(fe_font *f, font_size *s, int w, int h, int *x, int *y) {
    int need_w = w + PAGE_PADDING, need_h = h + PAGE_PADDING;
    atlas_page *p = s->page_count ? &s->pages[s->page_count - 1] : NULL;
    if (p && p->shelf_x + need_w > p->side) {
        p->shelf_y += p->shelf_h;
        p->shelf_x = 0;
        p->shelf_h = 0;
    }
    if (!p || p->shelf_y + need_h > p->side || need_w > p->side) {
        int longest = need_w > need_h ? need_w : need_h;
        p = new_page(f, s, longest);
        if (!p) return NULL;
    }
    *x = p->shelf_x;
    *y = p->shelf_y;
    p->shelf_x += need_w;
    if (need_h > p->shelf_h) p->shelf_h = need_h;
    return p;
}

/* The rows and columns of the surface with any coverage. */
static bool alpha_bounds(const SDL_Surface *surf, int *x0, int *y0, int *x1, int *y1) {
    *x0 = surf->w;
    *y0 = surf->h;
    *x1 = -1;
    *y1 = -1;
    for (int y = 0; y < surf->h; y++) {
        const uint32_t *row = (const uint32_t *)((const uint8_t *)surf->pixels + y * surf->pitch);
        for (int x = 0; x < surf->w; x++) {
            if ((row[x] >> 24) == 0) continue;
            if (x < *x0) *x0 = x;
            if (x > *x1) *x1 = x;
            if (y < *y0) *y0 = y;
            if (y > *y1) *y1 = y;
        }
    }
    return *x1 >= 0;
}

static void rasterise(fe_font *f, font_size *s, glyph_slot *slot) {
    slot->rastered = true;
    SDL_Color white = {255, 255, 255, 255};
    SDL_Surface *rendered = TTF_RenderGlyph32_Blended(s->ttf, slot->cp, white);
    if (!rendered) return;
    SDL_Surface *surf = SDL_ConvertSurfaceFormat(rendered, SDL_PIXELFORMAT_ARGB8888, 0);
    SDL_FreeSurface(rendered);
    if (!surf) return;
    int x0, y0, x1, y1;
    if (alpha_bounds(surf, &x0, &y0, &x1, &y1)) {
        int w = x1 - x0 + 1, h = y1 - y0 + 1, ax, ay;
        atlas_page *p = place(f, s, w, h, &ax, &ay);
        if (p) {
            SDL_Rect dst = {ax, ay, w, h};
            const uint8_t *src = (const uint8_t *)surf->pixels + y0 * surf->pitch + x0 * 4;
            SDL_UpdateTexture(p->texture, &dst, src, surf->pitch);
            /* The glyph's pen origin sits -minx into the rendered surface
             * when the glyph reaches left of it. */
            int minx = 0, maxx, miny, maxy, advance;
            TTF_GlyphMetrics32(s->ttf, slot->cp, &minx, &maxx, &miny, &maxy, &advance);
            int xstart = minx < 0 ? -minx : 0;
            fe_glyph *g = &slot->glyph;
            g->texture = p->texture;
            g->x = x0 - xstart;
            g->y = y0;
            g->w = w;
            g->h = h;
            g->u0 = (float)ax / (float)p->side;
            g->v0 = (float)ay / (float)p->side;
            g->u1 = (float)(ax + w) / (float)p->side;
            g->v1 = (float)(ay + h) / (float)p->side;
        }
    }
    SDL_FreeSurface(surf);
}

const fe_glyph *fe_font_glyph(fe_font *f, int px, uint32_t cp, bool with_bitmap) {
    font_size *s = find_size(f, px);
    if (!s) return NULL;
    glyph_slot *slot = find_slot(s, cp);
    if (!slot) return NULL;
    if (with_bitmap && !slot->rastered) rasterise(f, s, slot);
    return &slot->glyph;
}

int fe_font_kerning(fe_font *f, int px, uint32_t prev, uint32_t cp) {
    font_size *s = find_size(f, px);
    return s ? TTF_GetFontKerningSizeGlyphs32(s->ttf, prev, cp) : 0;
}

int fe_font_height(fe_font *f, int px) {
    font_size *s = find_size(f, px);
    return s ? TTF_FontHeight(s->ttf) : clamp_px(px);
}

int fe_font_sizes_alive(const fe_font *f) { return f->size_count; }

int fe_font_textures_made(const fe_font *f) { return f->textures_made; }
