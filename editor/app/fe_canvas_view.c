/* fe_canvas_view.c — the canvas's view transform and geometry. */
#include "fe_canvas_view.h"

#include <math.h>

void fe_view_init(fe_canvas_view *v, fe_box screen) {
    v->origin = (fe_vec2){0, 0};
    v->zoom = 1.0f;
    v->screen = screen;
}

fe_vec2 fe_view_to_screen(const fe_canvas_view *v, fe_vec2 w) {
    return (fe_vec2){(w.x - v->origin.x) * v->zoom + v->screen.x, (w.y - v->origin.y) * v->zoom + v->screen.y};
}

fe_vec2 fe_view_to_world(const fe_canvas_view *v, fe_vec2 s) {
    return (fe_vec2){(s.x - v->screen.x) / v->zoom + v->origin.x, (s.y - v->screen.y) / v->zoom + v->origin.y};
}

fe_box fe_view_box_to_screen(const fe_canvas_view *v, fe_box w) {
    fe_vec2 p = fe_view_to_screen(v, (fe_vec2){w.x, w.y});
    return (fe_box){p.x, p.y, w.w * v->zoom, w.h * v->zoom};
}

void fe_view_pan(fe_canvas_view *v, float dx, float dy) {
    v->origin.x -= dx / v->zoom;
    v->origin.y -= dy / v->zoom;
}

static float clamp_zoom(float z) {
    if (!(z >= FE_VIEW_ZOOM_MIN)) return FE_VIEW_ZOOM_MIN; /* also NaN */
    return z > FE_VIEW_ZOOM_MAX ? FE_VIEW_ZOOM_MAX : z;
}

void fe_view_zoom_at(fe_canvas_view *v, fe_vec2 at, float factor) {
    fe_vec2 before = fe_view_to_world(v, at);
    v->zoom = clamp_zoom(v->zoom * factor);
    /* Solve for the origin that puts `before` back under `at`. */
    v->origin.x = before.x - (at.x - v->screen.x) / v->zoom;
    v->origin.y = before.y - (at.y - v->screen.y) / v->zoom;
}

void fe_view_frame(fe_canvas_view *v, fe_box w, float margin) {
    float sw = v->screen.w - 2 * margin, sh = v->screen.h - 2 * margin;
    if (sw < 1) sw = 1;
    if (sh < 1) sh = 1;
    float zx = w.w > 0 ? sw / w.w : 1.5f, zy = w.h > 0 ? sh / w.h : 1.5f;
    float z = zx < zy ? zx : zy;
    if (z > 1.5f) z = 1.5f;
    v->zoom = clamp_zoom(z);
    v->origin.x = w.x + w.w / 2 - v->screen.w / 2 / v->zoom;
    v->origin.y = w.y + w.h / 2 - v->screen.h / 2 / v->zoom;
}

int fe_box_contains(fe_box b, fe_vec2 p) { return p.x >= b.x && p.x < b.x + b.w && p.y >= b.y && p.y < b.y + b.h; }

int fe_box_overlaps(fe_box a, fe_box b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

fe_box fe_box_from_corners(fe_vec2 a, fe_vec2 b) {
    float x0 = fminf(a.x, b.x), y0 = fminf(a.y, b.y);
    return (fe_box){x0, y0, fmaxf(a.x, b.x) - x0, fmaxf(a.y, b.y) - y0};
}

fe_box fe_box_union(fe_box a, fe_box b) {
    float x0 = fminf(a.x, b.x), y0 = fminf(a.y, b.y);
    float x1 = fmaxf(a.x + a.w, b.x + b.w), y1 = fmaxf(a.y + a.h, b.y + b.h);
    return (fe_box){x0, y0, x1 - x0, y1 - y0};
}

int fe_box_union_n(const fe_box *boxes, size_t n, fe_box *out) {
    if (n == 0) return 0;
    fe_box u = boxes[0];
    for (size_t i = 1; i < n; i++) u = fe_box_union(u, boxes[i]);
    *out = u;
    return 1;
}

int fe_hit_topmost(const fe_box *boxes, size_t n, fe_vec2 p) {
    for (size_t i = n; i-- > 0;)
        if (fe_box_contains(boxes[i], p)) return (int)i;
    return -1;
}

size_t fe_box_select(const fe_box *boxes, size_t n, fe_box sel, unsigned char *hit) {
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        hit[i] = (unsigned char)fe_box_overlaps(boxes[i], sel);
        count += hit[i];
    }
    return count;
}

float fe_snap(float v, float grid) { return grid > 0 ? roundf(v / grid) * grid : v; }

fe_vec2 fe_snap2(fe_vec2 p, float grid) { return (fe_vec2){fe_snap(p.x, grid), fe_snap(p.y, grid)}; }

fe_wire_curve fe_wire_make(fe_vec2 a, fe_vec2 b) {
    /* Pull half the horizontal distance, at least 30 units, so a wire that
     * runs backwards still loops out of its port instead of kinking; a
     * backward pull is capped so long ones do not swing far off. */
    float pull = fabsf(b.x - a.x) * 0.5f;
    if (b.x < a.x && pull > 120) pull = 120;
    if (pull < 30) pull = 30;
    return (fe_wire_curve){a, {a.x + pull, a.y}, {b.x - pull, b.y}, b};
}

fe_vec2 fe_wire_point(const fe_wire_curve *c, float t) {
    float u = 1 - t;
    float k0 = u * u * u, k1 = 3 * u * u * t, k2 = 3 * u * t * t, k3 = t * t * t;
    return (fe_vec2){k0 * c->p0.x + k1 * c->p1.x + k2 * c->p2.x + k3 * c->p3.x,
                     k0 * c->p0.y + k1 * c->p1.y + k2 * c->p2.y + k3 * c->p3.y};
}

void fe_wire_sample(const fe_wire_curve *c, fe_vec2 *out, size_t n) {
    for (size_t i = 0; i < n; i++) out[i] = fe_wire_point(c, (float)i / (float)(n - 1));
}

static float segment_distance(fe_vec2 a, fe_vec2 b, fe_vec2 p) {
    float dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    float t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return hypotf(a.x + t * dx - p.x, a.y + t * dy - p.y);
}

float fe_wire_distance(const fe_wire_curve *c, fe_vec2 p) {
    enum { SEGMENTS = 32 };
    fe_vec2 pts[SEGMENTS + 1];
    fe_wire_sample(c, pts, SEGMENTS + 1);
    float best = INFINITY;
    for (int i = 0; i < SEGMENTS; i++) best = fminf(best, segment_distance(pts[i], pts[i + 1], p));
    return best;
}
