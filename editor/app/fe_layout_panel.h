/* fe_layout_panel — the region layout editor of the active fg.face.mixer/1
 * node: the head front-on (the latest evaluation's mesh, else an outline)
 * with each region coloured by the layout's weights, the mixer's presets,
 * the split lines (drag one to move its `at`, drag an edge of its joint
 * band to widen or narrow it), a click selects a region, "Split X" /
 * "Split Y" split the selected region, "Merge" joins it with its sibling,
 * and an emotion dropdown per region adds or rewires the region's
 * sampler -> intensity curve chain.  Each gesture is one undo step. */
#ifndef FE_LAYOUT_PANEL_H
#define FE_LAYOUT_PANEL_H

#include "fe_app.h"

void fe_layout_panel(fe_app *app, fe_rect r);

/* For scripted tests, in window points, from the last frame drawn:
 * the face point (fx, fy) in face coordinates; and the centre of a
 * control: "split_x", "split_y", "merge", "preset:<name>",
 * "emotion:<region>".  0, or -1 when it is not shown. */
int fe_layout_panel_face_point(const fe_app *app, double fx, double fy, float *x, float *y);
int fe_layout_panel_control(const fe_app *app, const char *what, float *x, float *y);

#endif
