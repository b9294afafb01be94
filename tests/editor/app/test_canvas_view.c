/* The canvas's geometry: view transform, zoom about a point, framing, hit
 * tests, box select, snapping and wire curves. */
#include <math.h>
#include <stdio.h>

#include "fe_canvas_view.h"

#include "fg_check.h"
#define NEAR(a, b) (fabsf((a) - (b)) < 1e-3f)

static void test_transform_round_trip(void) {
    fe_canvas_view v;
    fe_view_init(&v, (fe_box){100, 50, 800, 600});
    fe_vec2 s = fe_view_to_screen(&v, (fe_vec2){0, 0});
    CHECK(NEAR(s.x, 100) && NEAR(s.y, 50));
    v.zoom = 2;
    v.origin = (fe_vec2){10, 20};
    s = fe_view_to_screen(&v, (fe_vec2){15, 30});
    CHECK(NEAR(s.x, 110) && NEAR(s.y, 70));
    fe_vec2 w = fe_view_to_world(&v, s);
    CHECK(NEAR(w.x, 15) && NEAR(w.y, 30));
    fe_box b = fe_view_box_to_screen(&v, (fe_box){10, 20, 5, 6});
    CHECK(NEAR(b.x, 100) && NEAR(b.y, 50) && NEAR(b.w, 10) && NEAR(b.h, 12));
}

static void test_pan_follows_pointer(void) {
    fe_canvas_view v;
    fe_view_init(&v, (fe_box){0, 0, 800, 600});
    v.zoom = 0.5f;
    fe_vec2 grabbed = fe_view_to_world(&v, (fe_vec2){200, 200});
    fe_view_pan(&v, 40, -10);
    fe_vec2 now = fe_view_to_screen(&v, grabbed);
    CHECK(NEAR(now.x, 240) && NEAR(now.y, 190));
}

static void test_zoom_keeps_point_under_cursor(void) {
    fe_canvas_view v;
    fe_view_init(&v, (fe_box){30, 40, 800, 600});
    fe_vec2 at = {333, 222};
    fe_vec2 before = fe_view_to_world(&v, at);
    fe_view_zoom_at(&v, at, 1.25f);
    CHECK(NEAR(v.zoom, 1.25f));
    fe_vec2 after = fe_view_to_world(&v, at);
    CHECK(NEAR(before.x, after.x) && NEAR(before.y, after.y));
    for (int i = 0; i < 50; i++) fe_view_zoom_at(&v, at, 2);
    CHECK(NEAR(v.zoom, FE_VIEW_ZOOM_MAX));
    after = fe_view_to_world(&v, at);
    CHECK(NEAR(before.x, after.x) && NEAR(before.y, after.y));
    for (int i = 0; i < 50; i++) fe_view_zoom_at(&v, at, 0.5f);
    CHECK(NEAR(v.zoom, FE_VIEW_ZOOM_MIN));
    fe_view_zoom_at(&v, at, NAN);
    CHECK(NEAR(v.zoom, FE_VIEW_ZOOM_MIN));
}

static void test_frame_centres_and_fits(void) {
    fe_canvas_view v;
    fe_view_init(&v, (fe_box){0, 0, 1000, 500});
    fe_view_frame(&v, (fe_box){1000, 1000, 2000, 400}, 50);
    CHECK(NEAR(v.zoom, 0.45f)); /* (1000 - 100) / 2000 */
    fe_vec2 c = fe_view_to_screen(&v, (fe_vec2){2000, 1200});
    CHECK(NEAR(c.x, 500) && NEAR(c.y, 250));
    fe_view_frame(&v, (fe_box){0, 0, 10, 10}, 50); /* small: not above 1.5 */
    CHECK(NEAR(v.zoom, 1.5f));
    fe_view_frame(&v, (fe_box){5, 5, 0, 0}, 50); /* a point */
    c = fe_view_to_screen(&v, (fe_vec2){5, 5});
    CHECK(NEAR(c.x, 500) && NEAR(c.y, 250));
}

static void test_hits_and_box_select(void) {
    fe_box boxes[3] = {{0, 0, 100, 50}, {50, 25, 100, 50}, {300, 300, 10, 10}};
    CHECK(fe_hit_topmost(boxes, 3, (fe_vec2){60, 30}) == 1);
    CHECK(fe_hit_topmost(boxes, 3, (fe_vec2){10, 10}) == 0);
    CHECK(fe_hit_topmost(boxes, 3, (fe_vec2){200, 200}) == -1);
    CHECK(fe_hit_topmost(boxes, 3, (fe_vec2){100, 10}) == -1); /* right edge is outside */
    unsigned char hit[3];
    fe_box sel = fe_box_from_corners((fe_vec2){140, 70}, (fe_vec2){320, 305});
    CHECK(NEAR(sel.x, 140) && NEAR(sel.w, 180) && NEAR(sel.h, 235));
    CHECK(fe_box_select(boxes, 3, sel, hit) == 2);
    CHECK(!hit[0] && hit[1] && hit[2]);
    fe_box u;
    CHECK(!fe_box_union_n(boxes, 0, &u));
    CHECK(fe_box_union_n(boxes, 3, &u) && NEAR(u.x, 0) && NEAR(u.w, 310) && NEAR(u.h, 310));
}

static void test_snap(void) {
    CHECK(NEAR(fe_snap(14, 10), 10) && NEAR(fe_snap(15.5f, 10), 20) && NEAR(fe_snap(-14, 10), -10));
    CHECK(NEAR(fe_snap(13.3f, 0), 13.3f));
    fe_vec2 p = fe_snap2((fe_vec2){29, -31}, 20);
    CHECK(NEAR(p.x, 20) && NEAR(p.y, -40));
}

static void test_wire(void) {
    fe_wire_curve c = fe_wire_make((fe_vec2){0, 0}, (fe_vec2){200, 100});
    fe_vec2 a = fe_wire_point(&c, 0), b = fe_wire_point(&c, 1), m = fe_wire_point(&c, 0.5f);
    CHECK(NEAR(a.x, 0) && NEAR(a.y, 0) && NEAR(b.x, 200) && NEAR(b.y, 100));
    CHECK(NEAR(m.x, 100) && NEAR(m.y, 50));               /* symmetric curve */
    CHECK(c.p1.x > 0 && NEAR(c.p1.y, 0) && c.p2.x < 200); /* leaves right, enters from the left */
    CHECK(fe_wire_distance(&c, m) < 0.5f);
    CHECK(fe_wire_distance(&c, (fe_vec2){200, 0}) > 40);
    fe_wire_curve back = fe_wire_make((fe_vec2){100, 0}, (fe_vec2){100, 50});
    CHECK(back.p1.x >= 130 && back.p2.x <= 70); /* loops out even when vertical */
    fe_wire_curve far_back = fe_wire_make((fe_vec2){1000, 0}, (fe_vec2){0, 0});
    CHECK(NEAR(far_back.p1.x, 1120) && NEAR(far_back.p2.x, -120)); /* capped backwards */
    fe_vec2 pts[5];
    fe_wire_sample(&c, pts, 5);
    CHECK(NEAR(pts[0].x, 0) && NEAR(pts[4].x, 200) && NEAR(pts[2].x, 100));
}

int main(void) {
    test_transform_round_trip();
    test_pan_follows_pointer();
    test_zoom_keeps_point_under_cursor();
    test_frame_centres_and_fits();
    test_hits_and_box_select();
    test_snap();
    test_wire();
    TEST_DONE();
}
