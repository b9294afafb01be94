/* fe_font: one TrueType face at many pixel sizes, each size with its own
 * TTF_Font and glyph atlas textures (shelf-packed), so text is rasterised at
 * the size it is drawn (crisp at any zoom) and drawn from a few textures.
 * Sizes not used for a while are dropped (least recently used first) when
 * more than a bound are alive; that happens only in fe_font_frame, so the
 * textures a frame refers to live until it is rendered. */
#ifndef FE_FONT_H
#define FE_FONT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <SDL.h>

typedef struct fe_font fe_font;

typedef struct fe_glyph {
    SDL_Texture *texture; /* NULL: nothing to draw (a space) */
    float u0, v0, u1, v1; /* in the texture, 0..1 */
    int x, y, w, h;       /* bitmap offset from (pen x, line top) and size */
    int advance;
} fe_glyph;

/* Opens the font file; max_sizes bounds the sizes kept between frames.
 * NULL (SDL_GetError set) when the file cannot be opened. */
fe_font *fe_font_open(SDL_Renderer *renderer, const char *path, int max_sizes);
void fe_font_close(fe_font *f);

/* Marks a new frame: drops the least recently used sizes beyond the bound. */
void fe_font_frame(fe_font *f);

/* The glyph of code point cp at px pixels, rasterised into the atlas on the
 * first use when with_bitmap (measurement only needs the advance).  NULL
 * only when the size cannot be opened. */
const fe_glyph *fe_font_glyph(fe_font *f, int px, uint32_t cp, bool with_bitmap);
/* Kerning between two code points at px, in pixels. */
int fe_font_kerning(fe_font *f, int px, uint32_t prev, uint32_t cp);
/* Ascent + descent at px (the line height). */
int fe_font_height(fe_font *f, int px);

/* Sizes alive and atlas textures made, for tests and benchmarks. */
int fe_font_sizes_alive(const fe_font *f);
int fe_font_textures_made(const fe_font *f);

#endif
