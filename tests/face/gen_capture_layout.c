/* fg_head_gen_layout: re-project the capture layout's sites onto the
 * default head and print the generated blocks of fg_capture_layout.c.
 *
 * Each site keeps its designed front-view position (x, y); its depth
 * becomes the first hit of a ray along -z on the head's skin, so markers lie
 * on the skin (lip sites on the lip rims, not in the mouth).  The feature
 * points are the head's feature vertices.  Use tests/face/regen_layout.sh. */
#include "fg_capture_layout.h"
#include "fg_head.h"

#include <math.h>
#include <stdio.h>

/* Ray (x, y, +inf) -> -z against triangle: depth of the hit or -INFINITY. */
static double hit_z(const float *a, const float *b, const float *c, double x, double y) {
    double d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
    if (fabs(d) < 1e-12) return -INFINITY;
    double l1 = ((b[1] - c[1]) * (x - c[0]) + (c[0] - b[0]) * (y - c[1])) / d;
    double l2 = ((c[1] - a[1]) * (x - c[0]) + (a[0] - c[0]) * (y - c[1])) / d;
    double l3 = 1 - l1 - l2;
    if (l1 < -1e-9 || l2 < -1e-9 || l3 < -1e-9) return -INFINITY;
    return l1 * a[2] + l2 * b[2] + l3 * c[2];
}

static const char *group_name[FG_MG_COUNT_] = {"FOREHEAD",  "BROW",      "EYELID",       "CHEEK", "NOSE",
                                               "UPPER_LIP", "LOWER_LIP", "MOUTH_CORNER", "CHIN",  "JAW"};
static const char *fp_name[FG_FP_COUNT] = {
    "right eye outer",   "right eye inner", "left eye inner",  "left eye outer", "nose tip", "right mouth corner",
    "left mouth corner", "upper lip inner", "lower lip inner", "chin",           "forehead"};

int main(void) {
    fg_head_mesh m;
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &m) != 0) {
        fprintf(stderr, "head build failed\n");
        return 1;
    }
    const fg_capture_marker *s = fg_capture_layout();
    printf("/* BEGIN GENERATED SITES */\nstatic const fg_capture_marker sites[FG_CAPTURE_MARKER_COUNT] = {\n");
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++) {
        /* Mirror pairs share one projection so the layout is exactly symmetric. */
        double x = fabs(s[k].pos[0]), y = s[k].pos[1], best = -INFINITY;
        for (size_t t = 0; t < m.skin_triangle_count; t++) {
            const uint32_t *f = &m.indices[3 * t];
            double z = hit_z(&m.positions[3 * f[0]], &m.positions[3 * f[1]], &m.positions[3 * f[2]], x, y);
            if (z > best) best = z;
        }
        if (!isfinite(best)) {
            fprintf(stderr, "%s: no skin at (%g, %g)\n", s[k].name, x, y);
            return 1;
        }
        double sx = s[k].pos[0] < 0 ? -x : x;
        if (fabs(sx) < 1e-9) sx = 0;
        printf("    {\"%s\", FG_MG_%s, %d, {%.2ff, %.2ff, %.3ff}},\n", s[k].name, group_name[s[k].group], s[k].lost, sx,
               y, best);
    }
    printf("};\n/* END GENERATED SITES */\n\n/* BEGIN GENERATED FEATURES */\nstatic const float "
           "features[FG_FP_COUNT][3] = {\n");
    for (int f = 0; f < FG_FP_COUNT; f++)
        printf("    {%.4ff, %.4ff, %.4ff}, /* %s */\n", m.feature_pos[f][0], m.feature_pos[f][1], m.feature_pos[f][2],
               fp_name[f]);
    printf("};\n/* END GENERATED FEATURES */\n");
    fg_head_free(&m);
    return 0;
}
