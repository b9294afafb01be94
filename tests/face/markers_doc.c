/* fg_head_markers_doc: print the table of docs/markers.md from the capture
 * layout, so the documented contract is the code's.  Use
 * tests/face/regen_markers_doc.sh; the face.markers_doc test compares. */
#include "fg_capture_layout.h"

#include <stdio.h>

static const char *group_name[FG_MG_COUNT_] = {"forehead",  "brow",      "eyelid",       "cheek", "nose",
                                               "upper_lip", "lower_lip", "mouth_corner", "chin",  "jaw"};

int main(void) {
    const fg_capture_marker *s = fg_capture_layout();
    printf("<!-- BEGIN GENERATED MARKERS -->\n");
    printf("| id | name | group | lost | mirror | x | y | z |\n");
    printf("|---:|------|-------|:----:|-------:|--:|--:|--:|\n");
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++)
        printf("| %d | `%s` | %s | %s | %d | %.2f | %.2f | %.3f |\n", k, s[k].name, group_name[s[k].group],
               s[k].lost ? "lost" : "", fg_capture_mirror(k), s[k].pos[0], s[k].pos[1], s[k].pos[2]);
    printf("<!-- END GENERATED MARKERS -->\n");
    return 0;
}
