/* fg_capture_layout — the 103-site facial capture marker layout.
 *
 * The simulated capture session, the viseme model and the default head all
 * place markers at these sites.  Capture space: millimetres, +x the
 * subject's LEFT, +y up, +z out of the face; the same frame as the default
 * head's model space (fg_head.h) and as the MediaPipe canonical face x10.
 *
 * Names: <area>_<side>_<n> with side l (subject's left, x > 0), r (right,
 * the mirror image, same n) or c (midline, x = 0).  11 sites are flagged
 * lost (markers the paper's tracker lost: outer eyelids, hairline, far jaw
 * edge and one cheek), leaving 92 used. */
#ifndef FG_CAPTURE_LAYOUT_H
#define FG_CAPTURE_LAYOUT_H
#include <facegraph/plugin.h>

#define FG_CAPTURE_MARKER_COUNT 103
#define FG_CAPTURE_LOST_COUNT 11
#define FG_CAPTURE_USED_COUNT (FG_CAPTURE_MARKER_COUNT - FG_CAPTURE_LOST_COUNT)

typedef struct fg_capture_marker {
    const char *name;
    int group;    /* fg_marker_group                                     */
    int lost;     /* 1 = lost to tracking (dropped from the database)    */
    float pos[3]; /* capture mm, on the default head's skin at rest      */
} fg_capture_marker;

/* The 103 sites, in a fixed order (index = marker id everywhere). */
const fg_capture_marker *fg_capture_layout(void);

/* Capture-space feature points in fg_feature order: the default head's
 * feature points (eye corners, nose tip, mouth corners, inner lip
 * midpoints touching at rest, chin, forehead). */
void fg_capture_feature_points(float fp[FG_FP_COUNT][3]);

/* Index of the site called `name`, or -1. */
int fg_capture_find(const char *name);

/* Indices of the sites in `group` (fg_marker_group), in layout order, into
 * idx (room for FG_CAPTURE_MARKER_COUNT); returns how many.  With
 * used_only, lost sites are skipped. */
int fg_capture_group(int group, int used_only, int *idx);

/* Indices of the 92 used (not lost) sites, in layout order; returns 92. */
int fg_capture_used(int *idx);

/* Index of the left/right mirror partner of site i (itself for midline
 * sites), or -1 if i is out of range. */
int fg_capture_mirror(int i);

/* Fill an fg.markers buffer's arrays from the layout (allocates from b
 * through the host).  Returns FG_OK or FG_ENOMEM. */
int fg_capture_fill_markers(fg_markers *m, const fg_host *h);

#endif
