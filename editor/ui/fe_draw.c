#include "fe_draw.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fe_ui_internal.h"
#include "fe_utf8.h"

enum { MAX_CURVE_POINTS = 128 };
static const float PI = 3.14159265358979f;

fe_rect fe_rect_intersect(fe_rect a, fe_rect b) {
    float x0 = fmaxf(a.x, b.x), y0 = fmaxf(a.y, b.y);
    float x1 = fminf(a.x + a.w, b.x + b.w), y1 = fminf(a.y + a.h, b.y + b.h);
    fe_rect r = {x0, y0, fmaxf(0, x1 - x0), fmaxf(0, y1 - y0)};
    return r;
}

/* ---- Draw lists ---- */

static bool grow(void **data, int *capacity, int need, size_t item) {
    if (need <= *capacity) return true;
    int capacity2 = *capacity ? *capacity : 1024;
    while (capacity2 < need) capacity2 *= 2;
    void *grown = realloc(*data, (size_t)capacity2 * item);
    if (!grown) return false;
    *data = grown;
    *capacity = capacity2;
    return true;
}

static SDL_Rect clip_pixels(const fe_ui *ui) {
    fe_rect c = ui->clips[ui->clip_depth - 1];
    SDL_Rect r = {(int)floorf(c.x), (int)floorf(c.y), (int)ceilf(c.x + c.w) - (int)floorf(c.x),
                  (int)ceilf(c.y + c.h) - (int)floorf(c.y)};
    return r;
}

static bool clip_is_empty(const fe_ui *ui) {
    fe_rect c = ui->clips[ui->clip_depth - 1];
    return c.w <= 0 || c.h <= 0;
}

/* Whether a shape with these bounds can show inside the clip. */
static bool visible(const fe_ui *ui, float x0, float y0, float x1, float y1) {
    fe_rect c = ui->clips[ui->clip_depth - 1];
    return !(x1 < c.x || y1 < c.y || x0 > c.x + c.w || y0 > c.y + c.h) && c.w > 0 && c.h > 0;
}

/* Reserves vertices and indices in the current batch (a new batch when the
 * texture or clip differs).  Returns the first vertex's number within the
 * batch, or -1 when out of memory; *v and *ix point at the reserved room. */
static int reserve(fe_ui *ui, SDL_Texture *texture, bool opaque, int nv, int ni, SDL_Vertex **v, int **ix) {
    fe_layer *L = &ui->layers[ui->layer];
    SDL_Rect clip = clip_pixels(ui);
    fe_batch *b = L->batch_count ? &L->batches[L->batch_count - 1] : NULL;
    opaque = opaque && !texture;
    if (!b || b->is_rects || b->texture != texture || b->opaque != opaque ||
        memcmp(&b->clip, &clip, sizeof clip) != 0) {
        if (!grow((void **)&L->batches, &L->batch_capacity, L->batch_count + 1, sizeof *b)) return -1;
        b = &L->batches[L->batch_count++];
        memset(b, 0, sizeof *b);
        b->texture = texture;
        b->opaque = opaque;
        b->clip = clip;
        b->first_vertex = L->vertex_count;
        b->vertex_count = 0;
        b->first_index = L->index_count;
        b->index_count = 0;
    }
    if (!grow((void **)&L->vertices, &L->vertex_capacity, L->vertex_count + nv, sizeof **v) ||
        !grow((void **)&L->indices, &L->index_capacity, L->index_count + ni, sizeof **ix))
        return -1;
    *v = &L->vertices[L->vertex_count];
    *ix = &L->indices[L->index_count];
    int base = b->vertex_count;
    L->vertex_count += nv;
    L->index_count += ni;
    b->vertex_count += nv;
    b->index_count += ni;
    return base;
}

static SDL_Vertex vertex(float x, float y, fe_color c, float u, float v) {
    SDL_Vertex out = {{x, y}, {c.r, c.g, c.b, c.a}, {u, v}};
    return out;
}

static void quad(fe_ui *ui, SDL_Texture *t, const float p[8], fe_color c, float u0, float v0, float u1, float v1) {
    SDL_Vertex *v;
    int *ix;
    int base = reserve(ui, t, c.a == 255, 4, 6, &v, &ix);
    if (base < 0) return;
    v[0] = vertex(p[0], p[1], c, u0, v0);
    v[1] = vertex(p[2], p[3], c, u1, v0);
    v[2] = vertex(p[4], p[5], c, u1, v1);
    v[3] = vertex(p[6], p[7], c, u0, v1);
    const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++) ix[i] = base + order[i];
}

/* A solid axis-aligned rect, snapped to whole pixels.  These go to
 * SDL_RenderFillRects (a row fill in the software renderer, many times
 * faster than the same rect as two triangles), batched by colour. */
static void solid_rect(fe_ui *ui, float x0, float y0, float x1, float y1, fe_color c) {
    x0 = roundf(x0);
    y0 = roundf(y0);
    x1 = roundf(x1);
    y1 = roundf(y1);
    if (x1 <= x0 || y1 <= y0) return;
    fe_layer *L = &ui->layers[ui->layer];
    SDL_Rect clip = clip_pixels(ui);
    fe_batch *b = L->batch_count ? &L->batches[L->batch_count - 1] : NULL;
    if (!b || !b->is_rects || memcmp(&b->color, &c, sizeof c) != 0 || memcmp(&b->clip, &clip, sizeof clip) != 0) {
        if (!grow((void **)&L->batches, &L->batch_capacity, L->batch_count + 1, sizeof *b)) return;
        b = &L->batches[L->batch_count++];
        memset(b, 0, sizeof *b);
        b->is_rects = true;
        b->color = c;
        b->opaque = c.a == 255;
        b->clip = clip;
        b->first_rect = L->rect_count;
    }
    if (!grow((void **)&L->rects, &L->rect_capacity, L->rect_count + 1, sizeof *L->rects)) return;
    SDL_FRect r = {x0, y0, x1 - x0, y1 - y0};
    L->rects[L->rect_count++] = r;
    b->rect_count++;
}

static void axis_quad(fe_ui *ui, SDL_Texture *t, float x0, float y0, float x1, float y1, fe_color c, float u0, float v0,
                      float u1, float v1) {
    if (!t) {
        solid_rect(ui, x0, y0, x1, y1, c);
        return;
    }
    const float p[8] = {x0, y0, x1, y0, x1, y1, x0, y1};
    quad(ui, t, p, c, u0, v0, u1, v1);
}

void fe_draw_set_antialias(fe_ui *ui, bool on) { ui->antialias = on; }

bool fe_draw_antialias(const fe_ui *ui) { return ui->antialias; }

void fe_draw_reset(fe_ui *ui) {
    for (int i = 0; i < FE_LAYER_COUNT; i++) {
        ui->layers[i].vertex_count = 0;
        ui->layers[i].index_count = 0;
        ui->layers[i].batch_count = 0;
        ui->layers[i].rect_count = 0;
    }
    ui->layer = FE_LAYER_BASE;
    ui->clip_depth = 1;
    ui->clips[0] = fe_rect_make(0, 0, (float)ui->width, (float)ui->height);
}

void fe_draw_flush(fe_ui *ui) {
    SDL_Renderer *r = ui->renderer;
    for (int l = 0; l < FE_LAYER_COUNT; l++) {
        fe_layer *L = &ui->layers[l];
        for (int i = 0; i < L->batch_count; i++) {
            fe_batch *b = &L->batches[i];
            SDL_RenderSetClipRect(r, &b->clip);
            /* Opaque shapes skip blending: the software renderer fills
             * them much faster. */
            SDL_SetRenderDrawBlendMode(r, b->opaque ? SDL_BLENDMODE_NONE : SDL_BLENDMODE_BLEND);
            if (b->is_rects) {
                SDL_SetRenderDrawColor(r, b->color.r, b->color.g, b->color.b, b->color.a);
                SDL_RenderFillRectsF(r, L->rects + b->first_rect, b->rect_count);
                continue;
            }
            SDL_RenderGeometry(r, b->texture, L->vertices + b->first_vertex, b->vertex_count,
                               L->indices + b->first_index, b->index_count);
        }
    }
    SDL_RenderSetClipRect(r, NULL);
    SDL_SetRenderDrawBlendMode(r, SDL_BLENDMODE_BLEND);
}

void fe_draw_free(fe_ui *ui) {
    for (int i = 0; i < FE_LAYER_COUNT; i++) {
        free(ui->layers[i].vertices);
        free(ui->layers[i].indices);
        free(ui->layers[i].batches);
        free(ui->layers[i].rects);
        memset(&ui->layers[i], 0, sizeof ui->layers[i]);
    }
}

/* ---- Shapes ---- */

void fe_draw_rect(fe_ui *ui, fe_rect r, fe_color c) {
    if (r.w <= 0 || r.h <= 0 || c.a == 0 || !visible(ui, r.x, r.y, r.x + r.w, r.y + r.h)) return;
    axis_quad(ui, NULL, r.x, r.y, r.x + r.w, r.y + r.h, c, 0, 0, 0, 0);
}

void fe_draw_rect_outline(fe_ui *ui, fe_rect r, float t, fe_color c) {
    if (t <= 0) return;
    if (2 * t >= r.w || 2 * t >= r.h) {
        fe_draw_rect(ui, r, c);
        return;
    }
    fe_draw_rect(ui, fe_rect_make(r.x, r.y, r.w, t), c);
    fe_draw_rect(ui, fe_rect_make(r.x, r.y + r.h - t, r.w, t), c);
    fe_draw_rect(ui, fe_rect_make(r.x, r.y + t, t, r.h - 2 * t), c);
    fe_draw_rect(ui, fe_rect_make(r.x + r.w - t, r.y + t, t, r.h - 2 * t), c);
}

/* Segments for a quarter circle of this radius: smooth, not wasteful. */
static int arc_segments(float radius) {
    int n = (int)(radius * 0.5f) + 2;
    return n < 2 ? 2 : n > 16 ? 16 : n;
}

/* A filled convex polygon (a fan from its first point). */
static void convex_fill(fe_ui *ui, const float *xy, int n, fe_color c) {
    if (n < 3) return;
    SDL_Vertex *v;
    int *ix;
    int base = reserve(ui, NULL, c.a == 255, n, (n - 2) * 3, &v, &ix);
    if (base < 0) return;
    for (int i = 0; i < n; i++) v[i] = vertex(xy[2 * i], xy[2 * i + 1], c, 0, 0);
    for (int i = 0; i < n - 2; i++) {
        ix[3 * i] = base;
        ix[3 * i + 1] = base + i + 1;
        ix[3 * i + 2] = base + i + 2;
    }
}

/* A quarter disc: a fan from the corner's centre over the arc starting at
 * angle a0 (radians), a quarter turn. */
static void corner_fan(fe_ui *ui, float cx, float cy, float radius, float a0, fe_color c) {
    int seg = arc_segments(radius);
    float xy[2 * 18];
    xy[0] = cx;
    xy[1] = cy;
    for (int i = 0; i <= seg; i++) {
        float a = a0 + (PI / 2) * (float)i / (float)seg;
        xy[2 * (i + 1)] = cx + cosf(a) * radius;
        xy[2 * (i + 1) + 1] = cy + sinf(a) * radius;
    }
    convex_fill(ui, xy, seg + 2, c);
}

/* Rounded rectangles are drawn as three axis-aligned bands and four corner
 * fans: SDL's software renderer draws an axis-aligned quad as a fast rect
 * fill, while a triangle is filled pixel by pixel, so only the corners pay
 * for it.  Edges are snapped to whole pixels so bands neither overlap nor
 * leave gaps (which would show on translucent colours). */
void fe_draw_rounded_rect(fe_ui *ui, fe_rect r, float radius, fe_color c) {
    if (r.w <= 0 || r.h <= 0 || c.a == 0 || !visible(ui, r.x, r.y, r.x + r.w, r.y + r.h)) return;
    float x0 = roundf(r.x), y0 = roundf(r.y), x1 = roundf(r.x + r.w), y1 = roundf(r.y + r.h);
    float rad = roundf(fminf(radius, fminf(x1 - x0, y1 - y0) * 0.5f));
    if (rad < 1) {
        fe_draw_rect(ui, r, c);
        return;
    }
    axis_quad(ui, NULL, x0 + rad, y0, x1 - rad, y1, c, 0, 0, 0, 0);
    if (y1 - y0 > 2 * rad) {
        axis_quad(ui, NULL, x0, y0 + rad, x0 + rad, y1 - rad, c, 0, 0, 0, 0);
        axis_quad(ui, NULL, x1 - rad, y0 + rad, x1, y1 - rad, c, 0, 0, 0, 0);
    }
    corner_fan(ui, x1 - rad, y0 + rad, rad, -PI / 2, c);
    corner_fan(ui, x1 - rad, y1 - rad, rad, 0, c);
    corner_fan(ui, x0 + rad, y1 - rad, rad, PI / 2, c);
    corner_fan(ui, x0 + rad, y0 + rad, rad, PI, c);
}

void fe_draw_drop_shadow(fe_ui *ui, fe_rect r, float radius, float dx, float dy, fe_color c) {
    dx = roundf(fmaxf(0, dx));
    dy = roundf(fmaxf(0, dy));
    if ((dx < 1 && dy < 1) || c.a == 0) return;
    float x0 = roundf(r.x), y0 = roundf(r.y), x1 = roundf(r.x + r.w), y1 = roundf(r.y + r.h);
    float rad = roundf(fminf(fmaxf(radius, 0), fminf(x1 - x0, y1 - y0) * 0.5f));
    if (!visible(ui, x0, y0, x1 + dx, y1 + dy)) return;
    /* The right strip, from below r's corner down to above the shadow's
     * own rounded corner, and the bottom strip left of that corner. */
    if (dx >= 1) solid_rect(ui, x1, y0 + dy + rad, x1 + dx, y1 + dy - rad, c);
    if (dy >= 1) solid_rect(ui, x0 + dx + rad, y1, x1 + dx - rad, y1 + dy, c);
    if (rad >= 1) {
        corner_fan(ui, x1 + dx - rad, y1 + dy - rad, rad, 0, c);
        if (dx >= 1) corner_fan(ui, x1 + dx - rad, y0 + dy + rad, rad, -PI / 2, c);
        if (dy >= 1) corner_fan(ui, x0 + dx + rad, y1 + dy - rad, rad, PI / 2, c);
    } else {
        solid_rect(ui, x1, y1, x1 + dx, y1 + dy, c);
    }
}

/* Unit normals at each point, averaged over the segments either side and
 * lengthened so a band keeps its width at a join (within limits). */
static void polyline_normals(const float *xy, int n, bool closed, float *out) {
    for (int i = 0; i < n; i++) {
        int prev = i > 0 ? i - 1 : closed ? n - 1 : i;
        int next = i < n - 1 ? i + 1 : closed ? 0 : i;
        float nx = 0, ny = 0;
        for (int side = 0; side < 2; side++) {
            int a = side == 0 ? prev : i, b = side == 0 ? i : next;
            float dx = xy[2 * b] - xy[2 * a], dy = xy[2 * b + 1] - xy[2 * a + 1];
            float len = sqrtf(dx * dx + dy * dy);
            if (len > 1e-6f) {
                nx += -dy / len;
                ny += dx / len;
            }
        }
        float len = sqrtf(nx * nx + ny * ny);
        if (len < 1e-6f) {
            nx = 0;
            ny = 1;
            len = 1;
        }
        nx /= len;
        ny /= len;
        float dx = xy[2 * next] - xy[2 * i], dy = xy[2 * next + 1] - xy[2 * i + 1];
        if (next == i) {
            dx = xy[2 * i] - xy[2 * prev];
            dy = xy[2 * i + 1] - xy[2 * prev + 1];
        }
        float dl = sqrtf(dx * dx + dy * dy);
        float miter = 1;
        if (dl > 1e-6f) {
            float cosang = fabsf(nx * (-dy / dl) + ny * (dx / dl));
            miter = cosang > 0.25f ? 1.0f / cosang : 4.0f;
        }
        out[2 * i] = nx * miter;
        out[2 * i + 1] = ny * miter;
    }
}

/* The band between offsets a and b along the normals, coloured ca at a
 * and cb at b. */
static void polyline_strip(fe_ui *ui, const float *xy, const float *normals, int n, bool closed, float a, float b,
                           fe_color ca, fe_color cb) {
    int segments = closed ? n : n - 1;
    SDL_Vertex *v;
    int *ix;
    int base = reserve(ui, NULL, ca.a == 255 && cb.a == 255, 2 * n, 6 * segments, &v, &ix);
    if (base < 0) return;
    for (int i = 0; i < n; i++) {
        float nx = normals[2 * i], ny = normals[2 * i + 1];
        v[2 * i] = vertex(xy[2 * i] + nx * a, xy[2 * i + 1] + ny * a, ca, 0, 0);
        v[2 * i + 1] = vertex(xy[2 * i] + nx * b, xy[2 * i + 1] + ny * b, cb, 0, 0);
    }
    for (int s = 0; s < segments; s++) {
        int p = s, q = (s + 1) % n;
        int *t = ix + 6 * s;
        t[0] = base + 2 * p;
        t[1] = base + 2 * q;
        t[2] = base + 2 * q + 1;
        t[3] = base + 2 * p;
        t[4] = base + 2 * q + 1;
        t[5] = base + 2 * p + 1;
    }
}

/* A thick polyline with mitred joins (closed: the last point joins the
 * first).  Antialiased: an opaque core one pixel narrower than the line
 * and a one-pixel fringe either side fading to transparent. */
static void polyline_band(fe_ui *ui, const float *xy, int n, float thickness, fe_color c, bool closed, bool antialias) {
    if (n < 2 || c.a == 0 || clip_is_empty(ui)) return;
    float stack_normals[2 * (MAX_CURVE_POINTS + 1)];
    float *normals = n <= MAX_CURVE_POINTS + 1 ? stack_normals : malloc(sizeof(float) * 2 * (size_t)n);
    if (!normals) return;
    polyline_normals(xy, n, closed, normals);
    float h = thickness * 0.5f;
    if (!antialias) {
        polyline_strip(ui, xy, normals, n, closed, h, -h, c, c);
    } else {
        float core = fmaxf(h - 0.5f, 0);
        fe_color edge = c;
        edge.a = 0;
        fe_color inner = c;
        if (thickness < 1) inner.a = (uint8_t)((float)c.a * thickness);
        if (core > 0) polyline_strip(ui, xy, normals, n, closed, core, -core, c, c);
        polyline_strip(ui, xy, normals, n, closed, core + 1, core, edge, inner);
        polyline_strip(ui, xy, normals, n, closed, -core, -core - 1, inner, edge);
    }
    if (normals != stack_normals) free(normals);
}

static void thick_polyline(fe_ui *ui, const float *xy, int n, float thickness, fe_color c, bool closed) {
    polyline_band(ui, xy, n, thickness, c, closed, false);
}

/* A quarter ring for an outline corner. */
static void corner_arc(fe_ui *ui, float cx, float cy, float radius, float a0, float thickness, fe_color c) {
    int seg = arc_segments(radius);
    float xy[2 * 17];
    for (int i = 0; i <= seg; i++) {
        float a = a0 + (PI / 2) * (float)i / (float)seg;
        xy[2 * i] = cx + cosf(a) * radius;
        xy[2 * i + 1] = cy + sinf(a) * radius;
    }
    thick_polyline(ui, xy, seg + 1, thickness, c, false);
}

/* Straight edges as rects, corners as quarter rings, all inside r. */
void fe_draw_rounded_rect_outline(fe_ui *ui, fe_rect r, float radius, float thickness, fe_color c) {
    if (r.w <= 0 || r.h <= 0 || !visible(ui, r.x, r.y, r.x + r.w, r.y + r.h)) return;
    float x0 = roundf(r.x), y0 = roundf(r.y), x1 = roundf(r.x + r.w), y1 = roundf(r.y + r.h);
    float rad = roundf(fminf(radius, fminf(x1 - x0, y1 - y0) * 0.5f));
    if (rad < 1 || thickness >= rad) {
        fe_draw_rect_outline(ui, fe_rect_make(x0, y0, x1 - x0, y1 - y0), thickness, c);
        return;
    }
    float t = thickness;
    axis_quad(ui, NULL, x0 + rad, y0, x1 - rad, y0 + t, c, 0, 0, 0, 0);
    axis_quad(ui, NULL, x0 + rad, y1 - t, x1 - rad, y1, c, 0, 0, 0, 0);
    axis_quad(ui, NULL, x0, y0 + rad, x0 + t, y1 - rad, c, 0, 0, 0, 0);
    axis_quad(ui, NULL, x1 - t, y0 + rad, x1, y1 - rad, c, 0, 0, 0, 0);
    float mid = rad - t * 0.5f;
    corner_arc(ui, x1 - rad, y0 + rad, mid, -PI / 2, t, c);
    corner_arc(ui, x1 - rad, y1 - rad, mid, 0, t, c);
    corner_arc(ui, x0 + rad, y1 - rad, mid, PI / 2, t, c);
    corner_arc(ui, x0 + rad, y0 + rad, mid, PI, t, c);
}

void fe_draw_line(fe_ui *ui, float x0, float y0, float x1, float y1, float thickness, fe_color c) {
    float h = thickness;
    if (!visible(ui, fminf(x0, x1) - h, fminf(y0, y1) - h, fmaxf(x0, x1) + h, fmaxf(y0, y1) + h)) return;
    const float xy[4] = {x0, y0, x1, y1};
    /* Axis-aligned lines are exact rects; others are antialiased. */
    if (x0 == x1 || y0 == y1) {
        float h = thickness * 0.5f;
        if (x0 == x1) solid_rect(ui, x0 - h, fminf(y0, y1), x0 + h, fmaxf(y0, y1), c);
        else solid_rect(ui, fminf(x0, x1), y0 - h, fmaxf(x0, x1), y0 + h, c);
        return;
    }
    polyline_band(ui, xy, 2, thickness, c, false, ui->antialias);
}

void fe_draw_polyline(fe_ui *ui, const float *xy, int n, float thickness, fe_color c) {
    polyline_band(ui, xy, n, thickness, c, false, ui->antialias);
}

void fe_draw_bezier(fe_ui *ui, float x0, float y0, float x1, float y1, float x2, float y2, float x3, float y3,
                    float thickness, fe_color c) {
    float minx = fminf(fminf(x0, x1), fminf(x2, x3)) - thickness;
    float maxx = fmaxf(fmaxf(x0, x1), fmaxf(x2, x3)) + thickness;
    float miny = fminf(fminf(y0, y1), fminf(y2, y3)) - thickness;
    float maxy = fmaxf(fmaxf(y0, y1), fmaxf(y2, y3)) + thickness;
    if (!visible(ui, minx, miny, maxx, maxy)) return;
    /* Enough segments that the chords stay within about a third of a
     * pixel of the curve: the count grows with the square root of the
     * control polygon's bend (its second differences). */
    float ddx = fmaxf(fabsf(x0 - 2 * x1 + x2), fabsf(x1 - 2 * x2 + x3));
    float ddy = fmaxf(fabsf(y0 - 2 * y1 + y2), fabsf(y1 - 2 * y2 + y3));
    int n = (int)ceilf(sqrtf(sqrtf(ddx * ddx + ddy * ddy) * 0.75f / 0.35f)) + 1;
    if (n < 4) n = 4;
    if (n > MAX_CURVE_POINTS) n = MAX_CURVE_POINTS;
    float xy[2 * MAX_CURVE_POINTS];
    for (int i = 0; i < n; i++) {
        float t = (float)i / (float)(n - 1), u = 1 - t;
        float b0 = u * u * u, b1 = 3 * u * u * t, b2 = 3 * u * t * t, b3 = t * t * t;
        xy[2 * i] = b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3;
        xy[2 * i + 1] = b0 * y0 + b1 * y1 + b2 * y2 + b3 * y3;
    }
    polyline_band(ui, xy, n, thickness, c, false, ui->antialias);
}

static int circle_points(float cx, float cy, float radius, float *xy) {
    int n = 4 * arc_segments(radius);
    for (int i = 0; i < n; i++) {
        float a = 2 * PI * (float)i / (float)n;
        xy[2 * i] = cx + cosf(a) * radius;
        xy[2 * i + 1] = cy + sinf(a) * radius;
    }
    return n;
}

void fe_draw_circle(fe_ui *ui, float cx, float cy, float radius, fe_color c) {
    if (radius <= 0 || !visible(ui, cx - radius, cy - radius, cx + radius, cy + radius)) return;
    float xy[2 * 64];
    int n = circle_points(cx, cy, radius, xy);
    convex_fill(ui, xy, n, c);
}

void fe_draw_circle_outline(fe_ui *ui, float cx, float cy, float radius, float thickness, fe_color c) {
    if (radius <= 0 || !visible(ui, cx - radius, cy - radius, cx + radius, cy + radius)) return;
    float xy[2 * 64];
    int n = circle_points(cx, cy, radius - thickness * 0.5f, xy);
    thick_polyline(ui, xy, n, thickness, c, true);
}

void fe_draw_triangle(fe_ui *ui, float x0, float y0, float x1, float y1, float x2, float y2, fe_color c) {
    if (clip_is_empty(ui)) return;
    const float xy[6] = {x0, y0, x1, y1, x2, y2};
    convex_fill(ui, xy, 3, c);
}

/* ---- Text ---- */

static float text_run(fe_ui *ui, fe_font *font, float x, float y, int px, const char *text, size_t len, fe_color c,
                      bool draw) {
    if (draw) {
        x = roundf(x);
        y = roundf(y);
        int line = fe_font_height(font, px);
        if (clip_is_empty(ui) || !visible(ui, x, y, 1e9f, y + (float)line)) draw = false;
    }
    float pen = 0;
    uint32_t prev = 0;
    fe_rect clip = ui->clips[ui->clip_depth - 1];
    for (size_t i = 0; i < len && text[i];) {
        uint32_t cp = fe_utf8_next(text, len, &i);
        if (prev) pen += (float)fe_font_kerning(font, px, prev, cp);
        const fe_glyph *g = fe_font_glyph(font, px, cp, draw);
        if (!g) break;
        if (draw && g->texture) {
            float gx = x + pen + (float)g->x, gy = y + (float)g->y;
            if (gx > clip.x + clip.w) draw = false; /* the rest is clipped away; keep measuring */
            else if (gx + (float)g->w >= clip.x)
                axis_quad(ui, g->texture, gx, gy, gx + (float)g->w, gy + (float)g->h, c, g->u0, g->v0, g->u1, g->v1);
        }
        pen += (float)g->advance;
        prev = cp;
    }
    return pen;
}

float fe_draw_text_n(fe_ui *ui, float x, float y, int px, const char *text, size_t len, fe_color c) {
    return text_run(ui, ui->font, x, y, px, text, len, c, c.a != 0);
}

float fe_draw_text(fe_ui *ui, float x, float y, int px, const char *text, fe_color c) {
    return fe_draw_text_n(ui, x, y, px, text, strlen(text), c);
}

float fe_draw_text_mono(fe_ui *ui, float x, float y, int px, const char *text, fe_color c) {
    return text_run(ui, ui->mono, x, y, px, text, strlen(text), c, c.a != 0);
}

float fe_text_width_n(fe_ui *ui, int px, const char *text, size_t len) {
    fe_color none = {0, 0, 0, 0};
    return text_run(ui, ui->font, 0, 0, px, text, len, none, false);
}

float fe_text_width(fe_ui *ui, int px, const char *text) { return fe_text_width_n(ui, px, text, strlen(text)); }

float fe_text_width_mono(fe_ui *ui, int px, const char *text) {
    fe_color none = {0, 0, 0, 0};
    return text_run(ui, ui->mono, 0, 0, px, text, strlen(text), none, false);
}

float fe_text_height(fe_ui *ui, int px) { return (float)fe_font_height(ui->font, px); }

size_t fe_text_index_at(fe_ui *ui, int px, const char *text, float x) {
    size_t len = strlen(text), i = 0;
    float pen = 0;
    uint32_t prev = 0;
    while (i < len) {
        size_t start = i;
        uint32_t cp = fe_utf8_next(text, len, &i);
        if (prev) pen += (float)fe_font_kerning(ui->font, px, prev, cp);
        const fe_glyph *g = fe_font_glyph(ui->font, px, cp, false);
        float advance = g ? (float)g->advance : 0;
        if (x < pen + advance * 0.5f) return start;
        pen += advance;
        prev = cp;
    }
    return len;
}

/* ---- Clipping ---- */

void fe_draw_push_clip(fe_ui *ui, fe_rect r) {
    fe_rect top = ui->clips[ui->clip_depth - 1];
    if (ui->clip_depth < FE_MAX_CLIPS) ui->clip_depth++;
    ui->clips[ui->clip_depth - 1] = fe_rect_intersect(top, r);
}

void fe_draw_push_clip_absolute(fe_ui *ui, fe_rect r) {
    if (ui->clip_depth < FE_MAX_CLIPS) ui->clip_depth++;
    ui->clips[ui->clip_depth - 1] = r;
}

void fe_draw_pop_clip(fe_ui *ui) {
    if (ui->clip_depth > 1) ui->clip_depth--;
}

fe_rect fe_draw_clip(fe_ui *ui) { return ui->clips[ui->clip_depth - 1]; }

/* ---- Images ---- */

struct fe_image {
    SDL_Texture *texture;
    int width, height;
};

fe_image *fe_image_new(fe_ui *ui, int width, int height) {
    if (width <= 0 || height <= 0) return NULL;
    fe_image *img = calloc(1, sizeof *img);
    if (!img) return NULL;
    img->texture = SDL_CreateTexture(ui->renderer, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING, width, height);
    if (!img->texture) {
        free(img);
        return NULL;
    }
    SDL_SetTextureBlendMode(img->texture, SDL_BLENDMODE_BLEND);
    img->width = width;
    img->height = height;
    return img;
}

bool fe_image_update(fe_image *img, const uint8_t *rgba, int width, int height, int stride) {
    if (!img || width != img->width || height != img->height || stride < width * 4) return false;
    return SDL_UpdateTexture(img->texture, NULL, rgba, stride) == 0;
}

int fe_image_width(const fe_image *img) { return img ? img->width : 0; }

int fe_image_height(const fe_image *img) { return img ? img->height : 0; }

void fe_image_free(fe_image *img) {
    if (!img) return;
    SDL_DestroyTexture(img->texture);
    free(img);
}

void fe_draw_image(fe_ui *ui, fe_image *img, fe_rect r, fe_color tint) {
    if (!img || r.w <= 0 || r.h <= 0 || !visible(ui, r.x, r.y, r.x + r.w, r.y + r.h)) return;
    axis_quad(ui, img->texture, r.x, r.y, r.x + r.w, r.y + r.h, tint, 0, 0, 1, 1);
}
