/* Eye geometry, blink and gaze shapes, and the head pose (fg_life.h). */
#include "fg_life.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Capture ↔ model: m = s·R·c + t. */
static void to_capture(const fg_mesh *m, const float *p, double c[3]) {
    const float *R = m->capture_rotation;
    double d[3] = {p[0] - m->capture_translation[0], p[1] - m->capture_translation[1],
                   p[2] - m->capture_translation[2]};
    for (int i = 0; i < 3; i++) c[i] = (R[i] * d[0] + R[3 + i] * d[1] + R[6 + i] * d[2]) / m->capture_scale;
}

static void disp_to_model(const fg_mesh *m, const double y[3], float *out) {
    const float *R = m->capture_rotation;
    for (int i = 0; i < 3; i++)
        out[i] = (float)(m->capture_scale * (R[3 * i] * y[0] + R[3 * i + 1] * y[1] + R[3 * i + 2] * y[2]));
}

static double smoothstep(double a, double b, double x) {
    if (x <= a) return 0;
    if (x >= b) return 1;
    double t = (x - a) / (b - a);
    return t * t * (3 - 2 * t);
}

int fg_life_eyes(const fg_mesh *m, fg_eye eyes[2], char *err, size_t err_size) {
    if (!(m->capture_scale > 0) || !isfinite(m->capture_scale)) {
        snprintf(err, err_size, "input `mesh` has no capture → model map (capture_scale %g)", m->capture_scale);
        return FG_EINVAL;
    }
    static const int fp[2][2] = {{FG_FP_RIGHT_EYE_INNER, FG_FP_RIGHT_EYE_OUTER},
                                 {FG_FP_LEFT_EYE_INNER, FG_FP_LEFT_EYE_OUTER}};
    memset(eyes, 0, 2 * sizeof *eyes);
    for (int e = 0; e < 2; e++) {
        fg_eye *y = &eyes[e];
        for (int k = 0; k < 2; k++) to_capture(m, m->feature_pos[fp[e][k]], y->corner[k]);
        double d2 = 0;
        for (int i = 0; i < 3; i++) {
            y->centre[i] = 0.5 * (y->corner[0][i] + y->corner[1][i]);
            d2 += (y->corner[1][i] - y->corner[0][i]) * (y->corner[1][i] - y->corner[0][i]);
        }
        y->half_width = 0.5 * sqrt(d2);
        if (!(y->half_width > 1.0) || !isfinite(y->half_width)) {
            snprintf(err, err_size, "input `mesh`: the %s eye's corner feature points are %.3g mm apart",
                     e ? "left" : "right", 2 * y->half_width);
            return FG_EINVAL;
        }
    }
    /* Eyeballs: the eye-part vertices on each side; the sphere is their
     * bounding box's centre and half its largest side (a mean would lean
     * towards the densely meshed cornea). */
    double lo[2][3], hi[2][3];
    size_t n[2] = {0};
    for (size_t v = 0; m->parts && v < m->vertex_count; v++) {
        if (m->parts[v] != FG_PART_EYE) continue;
        double c[3];
        to_capture(m, &m->positions[3 * v], c);
        int e = c[0] > 0;
        for (int i = 0; i < 3; i++) {
            if (!n[e] || c[i] < lo[e][i]) lo[e][i] = c[i];
            if (!n[e] || c[i] > hi[e][i]) hi[e][i] = c[i];
        }
        n[e]++;
    }
    for (int e = 0; e < 2; e++) {
        if (n[e] < 8) continue;
        double side = 0;
        for (int i = 0; i < 3; i++) {
            eyes[e].ball_centre[i] = 0.5 * (lo[e][i] + hi[e][i]);
            if (hi[e][i] - lo[e][i] > side) side = hi[e][i] - lo[e][i];
        }
        eyes[e].has_ball = 1;
        eyes[e].ball_radius = 0.5 * side;
    }
    return FG_OK;
}

/* ---- blinks ------------------------------------------------------------ */

/* Lid skin moves; eyeballs, lips and the mouth do not. */
static int lid_movable(const fg_mesh *m, size_t v) {
    int part = m->parts ? m->parts[v] : FG_PART_SKIN;
    return part == FG_PART_SKIN || part == FG_PART_EYELID || part == FG_PART_BROW;
}

/* Displacement (capture mm) of a point p of eye y at closure a.  Around the
 * opening the lids close vertically onto the meeting line: everything
 * between the margins (and a little beyond, so a margin that sits slightly
 * off the model still meets) lands on it, the skin above and below
 * stretches smoothly back to rest. */
static int blink_disp(const fg_eye *y, const fg_lid_opts *o, const double p[3], double a, double d[3]) {
    const double *c0 = y->corner[0], *c1 = y->corner[1];
    double hw = y->half_width;
    double u = (p[0] - y->centre[0]) / hw;
    if (c1[0] < c0[0]) u = -u; /* +u towards the lateral corner */
    if (fabs(u) >= 1.4 || p[2] < y->centre[2] - 1.2 * hw) return 0;
    double t = 0.5 * (u + 1), line = c0[1] + (c1[1] - c0[1]) * (t < 0 ? 0 : t > 1 ? 1 : t);
    double q = 1 - u * u > 0 ? 1 - u * u : 0;
    double up = o->upper * hw * pow(q, 0.7), lo = o->lower * hw * pow(q, 0.8), open = up + lo;
    double meet = line - lo + o->lower_share * open;
    double h = p[1] - meet;
    double core = (h >= 0 ? (1 - o->lower_share) : o->lower_share) * open * 1.25 + 0.3;
    double fall = (h >= 0 ? 0.6 : 0.4) * hw;
    double g = 1 - smoothstep(core, core + fall, fabs(h));
    g *= 1 - smoothstep(1.0, 1.4, fabs(u));
    if (g <= 0) return 0;
    d[0] = 0;
    d[1] = -a * g * h;
    d[2] = 0;
    if (!y->has_ball) return 1;
    /* Keep the moved lid outside the eyeball, by a lid's thickness: push it
     * straight forward (never up or down, so the margins still meet). */
    double r = y->ball_radius + 0.6, wx = p[0] + d[0] - y->ball_centre[0], wy = p[1] + d[1] - y->ball_centre[1];
    double wz = p[2] + d[2] - y->ball_centre[2], rr = r * r - wx * wx - wy * wy;
    if (wz > -0.5 * r && rr > 0 && wz < sqrt(rr)) d[2] += (sqrt(rr) - wz) * g;
    return 1;
}

size_t fg_life_blink_shapes(const fg_mesh *m, const fg_eye eyes[2], const fg_lid_opts *o, float *shapes) {
    size_t V = m->vertex_count, moved = 0;
    float *s1 = shapes, *s2 = shapes + 3 * V;
    memset(shapes, 0, 2 * 3 * V * sizeof *shapes);
    for (size_t v = 0; v < V; v++) {
        if (!lid_movable(m, v)) continue;
        double p[3];
        to_capture(m, &m->positions[3 * v], p);
        const fg_eye *y = &eyes[p[0] > 0];
        double full[3], half[3];
        if (!blink_disp(y, o, p, 1.0, full)) continue;
        blink_disp(y, o, p, 0.5, half);
        double mid[3] = {half[0] - 0.5 * full[0], half[1] - 0.5 * full[1], half[2] - 0.5 * full[2]};
        disp_to_model(m, full, s1 + 3 * v);
        disp_to_model(m, mid, s2 + 3 * v);
        moved++;
    }
    return moved;
}

/* ---- gaze -------------------------------------------------------------- */

/* Rodrigues with the axis n = (cos φ, sin φ, 0):
 *   R x − x = sin θ (n × x) + (1 − cos θ)(n nᵀ − I) x,
 *   n × x = cos φ (e_x × x) + sin φ (e_y × x),
 *   n nᵀ − I = cos²φ (E_xx − I) + sin²φ (E_yy − I) + sin φ cos φ (E_xy + E_yx),
 * five fixed shapes of x (relative to the eye's centre). */
size_t fg_life_gaze_shapes(const fg_mesh *m, const fg_eye eyes[2], float *shapes) {
    size_t V = m->vertex_count, n = 0;
    memset(shapes, 0, 5 * 3 * V * sizeof *shapes);
    for (size_t v = 0; m->parts && v < V; v++) {
        if (m->parts[v] != FG_PART_EYE) continue;
        double p[3];
        to_capture(m, &m->positions[3 * v], p);
        const fg_eye *y = &eyes[p[0] > 0];
        if (!y->has_ball) continue;
        double x = p[0] - y->ball_centre[0], yy = p[1] - y->ball_centre[1], z = p[2] - y->ball_centre[2];
        const double s[5][3] = {{0, -z, yy}, {z, 0, -x}, {0, -yy, -z}, {-x, 0, -z}, {yy, x, 0}};
        for (int k = 0; k < 5; k++) disp_to_model(m, s[k], shapes + (size_t)k * 3 * V + 3 * v);
        n++;
    }
    return n;
}

/* Direction d = (sin ψ cos β, sin β, cos ψ cos β); axis ∝ e_z × d, sin θ =
 * |d_xy|, and (1 − cos θ)/sin²θ = 1/(1 + d_z). */
void fg_life_gaze_weights(double yaw, double pitch, float w[5]) {
    double dx = sin(yaw) * cos(pitch), dy = sin(pitch), dz = cos(yaw) * cos(pitch), k = 1 / (1 + dz);
    w[0] = (float)-dy;
    w[1] = (float)dx;
    w[2] = (float)(dy * dy * k);
    w[3] = (float)(dx * dx * k);
    w[4] = (float)(-dx * dy * k);
}

/* ---- head pose --------------------------------------------------------- */

const char *const fg_life_pose_names[FG_LIFE_POSE_CHANNELS] = {"qx", "qy", "qz", "qw", "tx", "ty", "tz"};

/* The head turns about the top of the neck: behind the jaw, below the
 * ears (capture mm). */
static const double neck_pivot[3] = {0, -40, -50};

static void matmul3(const double a[9], const double b[9], double out[9]) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void quat_from_matrix(const double r[9], double q[4]) {
    double tr = r[0] + r[4] + r[8];
    if (tr > 0) {
        double s = 2 * sqrt(tr + 1);
        q[3] = s / 4, q[0] = (r[7] - r[5]) / s, q[1] = (r[2] - r[6]) / s, q[2] = (r[3] - r[1]) / s;
    } else if (r[0] > r[4] && r[0] > r[8]) {
        double s = 2 * sqrt(1 + r[0] - r[4] - r[8]);
        q[3] = (r[7] - r[5]) / s, q[0] = s / 4, q[1] = (r[1] + r[3]) / s, q[2] = (r[2] + r[6]) / s;
    } else if (r[4] > r[8]) {
        double s = 2 * sqrt(1 + r[4] - r[0] - r[8]);
        q[3] = (r[2] - r[6]) / s, q[0] = (r[1] + r[3]) / s, q[1] = s / 4, q[2] = (r[5] + r[7]) / s;
    } else {
        double s = 2 * sqrt(1 + r[8] - r[0] - r[4]);
        q[3] = (r[3] - r[1]) / s, q[0] = (r[2] + r[6]) / s, q[1] = (r[5] + r[7]) / s, q[2] = s / 4;
    }
}

/* Pitch positive raises the face (about +x), yaw positive turns it to the
 * subject's left (about +y), roll about +z; R = Ry·Rx·Rz in capture space,
 * conjugated by the capture rotation into model space. */
void fg_life_pose(const fg_mesh *m, double pitch, double yaw, double roll, float out[FG_LIFE_POSE_CHANNELS]) {
    double cp = cos(pitch), sp = sin(pitch), cy = cos(yaw), sy = sin(yaw), cr = cos(roll), sr = sin(roll);
    double rx[9] = {1, 0, 0, 0, cp, -sp, 0, sp, cp};
    double ry[9] = {cy, 0, sy, 0, 1, 0, -sy, 0, cy};
    double rz[9] = {cr, -sr, 0, sr, cr, 0, 0, 0, 1};
    double a[9], cap[9], c[9], ct[9], tmp[9], model[9];
    matmul3(ry, rx, a);
    matmul3(a, rz, cap);
    for (int i = 0; i < 9; i++) c[i] = m->capture_rotation[i];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) ct[3 * i + j] = c[3 * j + i];
    matmul3(c, cap, tmp);
    matmul3(tmp, ct, model);
    double q[4];
    quat_from_matrix(model, q);
    double nq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++) out[i] = (float)(q[i] / nq);
    /* Pivot in model space, and t = p − R p so the pivot stays put. */
    double p[3];
    for (int i = 0; i < 3; i++)
        p[i] = m->capture_scale *
                   (c[3 * i] * neck_pivot[0] + c[3 * i + 1] * neck_pivot[1] + c[3 * i + 2] * neck_pivot[2]) +
               m->capture_translation[i];
    for (int i = 0; i < 3; i++)
        out[4 + i] = (float)(p[i] - (model[3 * i] * p[0] + model[3 * i + 1] * p[1] + model[3 * i + 2] * p[2]));
}
