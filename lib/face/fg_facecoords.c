#include "fg_facecoords.h"

#include <math.h>

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

int fg_face_frame_from_features(const float fp[FG_FP_COUNT][3], fg_face_frame *out) {
    double ro[3], lo[3], chin[3], fh[3], nose[3];
    for (int c = 0; c < 3; c++) {
        ro[c] = fp[FG_FP_RIGHT_EYE_OUTER][c];
        lo[c] = fp[FG_FP_LEFT_EYE_OUTER][c];
        chin[c] = fp[FG_FP_CHIN][c];
        fh[c] = fp[FG_FP_FOREHEAD][c];
        nose[c] = fp[FG_FP_NOSE_TIP][c];
    }
    double ex[3] = {lo[0] - ro[0], lo[1] - ro[1], lo[2] - ro[2]};
    double eye_span = sqrt(dot3(ex, ex));
    if (!(eye_span > 0)) return -1;
    for (int c = 0; c < 3; c++) ex[c] /= eye_span;
    double up[3] = {fh[0] - chin[0], fh[1] - chin[1], fh[2] - chin[2]};
    double along = dot3(up, ex);
    double ey[3] = {up[0] - along * ex[0], up[1] - along * ex[1], up[2] - along * ex[2]};
    double height = sqrt(dot3(ey, ey));
    if (!(height > 0)) return -1;
    for (int c = 0; c < 3; c++) ey[c] /= height;
    /* Midline through the nose tip, x measured along ex; y = 0 at the chin. */
    double nose_x = dot3(nose, ex), chin_y = dot3(chin, ey);
    for (int c = 0; c < 3; c++) {
        out->ex[c] = ex[c];
        out->ey[c] = ey[c];
        out->origin[c] = nose_x * ex[c] + chin_y * ey[c];
    }
    out->x_scale = 0.5 / eye_span; /* outer corners at 0.5 ± 0.25 */
    out->y_scale = 1.0 / height;
    return 0;
}

void fg_face_coords(const fg_face_frame *f, const float *pts, size_t n, float *xy) {
    for (size_t i = 0; i < n; i++) {
        double p[3] = {pts[3 * i] - f->origin[0], pts[3 * i + 1] - f->origin[1], pts[3 * i + 2] - f->origin[2]};
        xy[2 * i] = (float)(0.5 + dot3(p, f->ex) * f->x_scale);
        xy[2 * i + 1] = (float)(dot3(p, f->ey) * f->y_scale);
    }
}
