/* fe_curve_panel — the intensity-curve editor of the active
 * fg.intensity.curve/1 node: the curve plotted over the clip (its duration
 * from the latest evaluation, else the keys' span), keys dragged with the
 * mouse (one undo step per drag), double-click on the plot adds a key,
 * right-click or Delete removes the key under the mouse or the selected
 * one, a dropdown for keys / each generator (switching back to keys samples
 * the generator, so the curve does not jump), one for the interpolation,
 * and the generator's params. */
#ifndef FE_CURVE_PANEL_H
#define FE_CURVE_PANEL_H

#include "fe_app.h"

void fe_curve_panel(fe_app *app, fe_rect r);

/* For scripted tests: where (t, v) and key i of the last plot drawn are,
 * in window points.  0, or -1 when there is no plot or no such key. */
int fe_curve_panel_point(const fe_app *app, double t, double v, float *x, float *y);
int fe_curve_panel_key_point(const fe_app *app, size_t i, float *x, float *y);

#endif
