/*
 * fe_canvas_view.h — the node canvas's geometry, plain C: the view
 * transform between world units (where nodes live, saved in the graph's
 * `ui` section) and screen pixels, zoom about a point, hit tests, box
 * selection, snapping to the grid, framing, and the wires' Bézier curves.
 *
 * screen = (world - origin) * zoom + canvas top-left.  `origin` is the
 * world point shown at the canvas's top-left corner.
 */
#ifndef FE_CANVAS_VIEW_H
#define FE_CANVAS_VIEW_H

#include <stddef.h>

#define FE_VIEW_ZOOM_MIN 0.1f
#define FE_VIEW_ZOOM_MAX 4.0f

typedef struct fe_vec2 {
    float x, y;
} fe_vec2;

/* An axis-aligned box: top-left corner and size (w, h >= 0). */
typedef struct fe_box {
    float x, y, w, h;
} fe_box;

typedef struct fe_canvas_view {
    fe_vec2 origin; /* world point at the canvas's top-left           */
    float zoom;     /* screen pixels per world unit                   */
    fe_box screen;  /* where the canvas is in the window, in pixels   */
} fe_canvas_view;

/* A view at zoom 1 whose origin is the world's (0, 0). */
void fe_view_init(fe_canvas_view *v, fe_box screen);

fe_vec2 fe_view_to_screen(const fe_canvas_view *v, fe_vec2 world);
fe_vec2 fe_view_to_world(const fe_canvas_view *v, fe_vec2 screen);
fe_box fe_view_box_to_screen(const fe_canvas_view *v, fe_box world);

/* Move the view by a screen-space drag of (dx, dy) pixels: the world
 * follows the pointer. */
void fe_view_pan(fe_canvas_view *v, float dx, float dy);
/* Multiply the zoom by `factor` (clamped to [ZOOM_MIN, ZOOM_MAX]) keeping
 * the world point under screen point `at` fixed. */
void fe_view_zoom_at(fe_canvas_view *v, fe_vec2 at, float factor);
/* Centre `world` (a non-empty box) in the canvas with `margin` pixels
 * around it, zoomed to fit but never above zoom 1.5. */
void fe_view_frame(fe_canvas_view *v, fe_box world, float margin);

int fe_box_contains(fe_box b, fe_vec2 p);
int fe_box_overlaps(fe_box a, fe_box b);
/* The box spanned by two corners in any order (a drag rectangle). */
fe_box fe_box_from_corners(fe_vec2 a, fe_vec2 b);
/* Smallest box holding both. */
fe_box fe_box_union(fe_box a, fe_box b);
/* Union of n boxes; 0 when n is 0 (out untouched), else 1. */
int fe_box_union_n(const fe_box *boxes, size_t n, fe_box *out);

/* Index of the topmost box (the last in the array) under p, or -1. */
int fe_hit_topmost(const fe_box *boxes, size_t n, fe_vec2 p);
/* Box select: sets hit[i] = 1 for each box overlapping `sel` (world
 * units), 0 otherwise; returns how many were hit. */
size_t fe_box_select(const fe_box *boxes, size_t n, fe_box sel, unsigned char *hit);

/* Nearest multiple of grid (grid <= 0: v unchanged). */
float fe_snap(float v, float grid);
fe_vec2 fe_snap2(fe_vec2 p, float grid);

/* A wire from an output port at `a` to an input port at `b`: a cubic
 * Bézier leaving a to the right and entering b from the left, with
 * control points whose pull grows with the distance (world units). */
typedef struct fe_wire_curve {
    fe_vec2 p0, p1, p2, p3;
} fe_wire_curve;
fe_wire_curve fe_wire_make(fe_vec2 a, fe_vec2 b);
fe_vec2 fe_wire_point(const fe_wire_curve *c, float t);
/* Fills out[0..n) with points at t = i / (n - 1); n >= 2. */
void fe_wire_sample(const fe_wire_curve *c, fe_vec2 *out, size_t n);
/* Distance from p to the curve (sampled polyline of 32 segments). */
float fe_wire_distance(const fe_wire_curve *c, fe_vec2 p);

#endif
