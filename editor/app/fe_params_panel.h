/* fe_params_panel — the active node's params, a widget per param from its
 * descriptor: slider or number field (drag, or double-click to type) for
 * INT/FLOAT, dropdown for ENUM, checkbox for BOOL, text field for STRING,
 * text field with completion from the typed folder for PATH/OUTPUT; the
 * descriptor's doc (and unit, range) as a tooltip.  CURVE and LAYOUT params
 * are edited in the curve and layout panels the app shows below.  Every
 * change is one undo step: a whole drag, one typed entry, one pick.
 *
 * The three side panels of this module (params, curve, layout) keep their
 * state in app->panels, made on first use; the app frees it with
 * fe_panels_free. */
#ifndef FE_PARAMS_PANEL_H
#define FE_PARAMS_PANEL_H

#include <stddef.h>
#include <stdint.h>

#include "fe_app.h"
#include "fe_doc.h"
#include "fe_layout_edit.h"

#define FE_PANEL_MAX_PARAMS 32
#define FE_PANEL_TEXT_MAX 1024
#define FE_PANEL_COMPLETIONS 8

/* What the panels remember between frames (drawable pixels). */
struct fe_panels {
    /* params */
    char node[FE_ID_MAX];   /* the node the text buffers show   */
    uint64_t text_revision; /* doc revision they were filled at */
    char text[FE_PANEL_MAX_PARAMS][FE_PANEL_TEXT_MAX];
    int slider_gesture; /* a drag's undo step is open       */
    char completions[FE_PANEL_COMPLETIONS][256];
    size_t completion_count;
    int completion_param;                   /* the path field they are for, -1  */
    fe_rect param_box[FE_PANEL_MAX_PARAMS]; /* each param's widget        */

    /* curve */
    char curve_node[FE_ID_MAX];   /* the node the key selection is of */
    fe_rect plot;                 /* the last plot drawn              */
    double plot_t1, plot_v1;      /* its axes: [0, t1] x [0, v1]      */
    int drag_key, selected_key;   /* -1: none                         */
    fe_rect kind_box, interp_box; /* the dropdowns                    */

    /* layout */
    char layout_node[FE_ID_MAX];     /* the mixer the drag is on         */
    fe_rect face;                    /* the face square drawn            */
    int drag_split, drag_joint;      /* split dragged (-1), its band edge */
    char region[FG_LAYOUT_NAME_MAX]; /* the selected region              */
    fe_rect preset_buttons[8];
    fe_rect split_x_button, split_y_button, merge_button;
    size_t emotion_count;
    char emotion_region[FG_LAYOUT_MAX_REGIONS][FG_LAYOUT_NAME_MAX];
    fe_rect emotion_box[FG_LAYOUT_MAX_REGIONS];
    /* The head as lib/raster drew it, redrawn when the mesh, the layout
     * or the size changes. */
    struct fg_raster *raster;
    struct fe_image *head_image;
    const void *head_mesh; /* the mesh it was drawn from       */
    char *head_layout;     /* the layout text it was drawn for */
    int head_side;         /* its size in pixels               */
};

void fe_params_panel(fe_app *app, fe_rect r);
/* For scripted tests: the centre of param `id`'s widget in the last frame
 * drawn, in window points, and its left and right ends (*x0, *x1 may be
 * NULL).  0, or -1 when it is not shown. */
int fe_params_panel_control(const fe_app *app, const char *id, float *x, float *y, float *x0, float *x1);
/* app->panels, made on first use (NULL on OOM). */
struct fe_panels *fe_panels_get(fe_app *app);
void fe_panels_free(struct fe_panels *p); /* NULL ok */

/* File names in the folder of `typed` (relative to base_dir unless
 * absolute) that start with its last part, sorted, at most max; each is
 * the whole path as it would be typed (folders end in '/').  Returns the
 * count. */
size_t fe_params_path_complete(const char *base_dir, const char *typed, char (*out)[256], size_t max);

#endif
