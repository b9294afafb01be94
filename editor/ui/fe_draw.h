/* fe_draw: drawing primitives in pixel coordinates, batched into one vertex
 * list per layer and sent to SDL_RenderGeometry at fe_ui_end().
 *
 * Every call between fe_ui_begin() and fe_ui_end() appends triangles; nothing
 * reaches the renderer until fe_ui_end(), which draws the layers in order
 * (base, popups, modal, tooltip).  Textures given to fe_draw_image must stay
 * alive until then. */
#ifndef FE_DRAW_H
#define FE_DRAW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct fe_ui fe_ui;

/* A rectangle in drawable pixels (floats: the canvas zooms). */
typedef struct fe_rect {
    float x, y, w, h;
} fe_rect;

typedef struct fe_color {
    uint8_t r, g, b, a;
} fe_color;

static inline fe_rect fe_rect_make(float x, float y, float w, float h) {
    fe_rect r = {x, y, w, h};
    return r;
}

static inline fe_color fe_rgba(uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
    fe_color c = {r, g, b, a};
    return c;
}

static inline bool fe_rect_contains(fe_rect r, float x, float y) {
    return x >= r.x && y >= r.y && x < r.x + r.w && y < r.y + r.h;
}

/* The overlap of two rectangles (w or h 0 when they do not overlap). */
fe_rect fe_rect_intersect(fe_rect a, fe_rect b);

/* ---- Shapes ---- */

/* Antialiased lines, polylines and Bézier wires (a one-pixel fringe).  On
 * by default with an accelerated renderer; off with SDL's software
 * renderer, which blends each fringe triangle slowly (it roughly doubles
 * the cost of a canvas frame there). */
void fe_draw_set_antialias(fe_ui *ui, bool on);
bool fe_draw_antialias(const fe_ui *ui);

void fe_draw_rect(fe_ui *ui, fe_rect r, fe_color c);
void fe_draw_rect_outline(fe_ui *ui, fe_rect r, float thickness, fe_color c);
void fe_draw_rounded_rect(fe_ui *ui, fe_rect r, float radius, fe_color c);
void fe_draw_rounded_rect_outline(fe_ui *ui, fe_rect r, float radius, float thickness, fe_color c);
void fe_draw_line(fe_ui *ui, float x0, float y0, float x1, float y1, float thickness, fe_color c);
/* A polyline through n points (x, y pairs), joined with no gaps. */
void fe_draw_polyline(fe_ui *ui, const float *xy, int n, float thickness, fe_color c);
/* A cubic Bézier from p0 to p3 with control points p1, p2 (a wire). */
void fe_draw_bezier(fe_ui *ui, float x0, float y0, float x1, float y1, float x2, float y2, float x3, float y3,
                    float thickness, fe_color c);
void fe_draw_circle(fe_ui *ui, float cx, float cy, float radius, fe_color c);
void fe_draw_circle_outline(fe_ui *ui, float cx, float cy, float radius, float thickness, fe_color c);
void fe_draw_triangle(fe_ui *ui, float x0, float y0, float x1, float y1, float x2, float y2, fe_color c);

/* The shadow of a (rounded) rect r cast by (dx, dy) >= 0 pixels: only the
 * part r does not cover is drawn, since large translucent fills are the
 * software renderer's slowest operation (draw r itself after this). */
void fe_draw_drop_shadow(fe_ui *ui, fe_rect r, float radius, float dx, float dy, fe_color c);

/* ---- Text (UTF-8; size in pixels, rasterised at that size and cached) ---- */

/* Draws text with its top-left at (x, y); returns the advance width. */
float fe_draw_text(fe_ui *ui, float x, float y, int px_size, const char *text, fe_color c);
/* The same for the first len bytes of text. */
float fe_draw_text_n(fe_ui *ui, float x, float y, int px_size, const char *text, size_t len, fe_color c);
/* Draws monospaced digits (DejaVu Sans Mono), e.g. for numbers that change. */
float fe_draw_text_mono(fe_ui *ui, float x, float y, int px_size, const char *text, fe_color c);
/* Width of text (or of its first len bytes) at px_size. */
float fe_text_width(fe_ui *ui, int px_size, const char *text);
float fe_text_width_n(fe_ui *ui, int px_size, const char *text, size_t len);
float fe_text_width_mono(fe_ui *ui, int px_size, const char *text);
/* The height of a line at px_size (ascent + descent). */
float fe_text_height(fe_ui *ui, int px_size);
/* The byte offset in text nearest to x pixels from its start (a caret
 * position on a code point boundary). */
size_t fe_text_index_at(fe_ui *ui, int px_size, const char *text, float x);

/* ---- Clipping (intersects with the current clip; a stack) ---- */
void fe_draw_push_clip(fe_ui *ui, fe_rect r);
void fe_draw_pop_clip(fe_ui *ui);
fe_rect fe_draw_clip(fe_ui *ui);

/* ---- Images: an RGBA picture kept in a streaming texture ---- */
typedef struct fe_image fe_image;

fe_image *fe_image_new(fe_ui *ui, int width, int height);
/* Copies rows of width*4 bytes (R, G, B, A), stride bytes apart. Returns
 * false (and leaves the image) on a size mismatch or an SDL failure. */
bool fe_image_update(fe_image *img, const uint8_t *rgba, int width, int height, int stride);
int fe_image_width(const fe_image *img);
int fe_image_height(const fe_image *img);
void fe_image_free(fe_image *img);
/* Draws the image stretched to r, tinted by tint (white = as is). */
void fe_draw_image(fe_ui *ui, fe_image *img, fe_rect r, fe_color tint);

#endif
