/* fg_head_shape — analytic skin of the default head (see fg_head_shape.h).
 *
 * Numbers are millimetres in capture space.  Profiles are knots read off
 * the MediaPipe canonical face x10 (midline depths, face half-widths) and
 * interpolated with Catmull-Rom splines; features are compact smooth bumps
 * so every term is C1 and the surface is smooth away from the lips' slit. */
#include "fg_head_shape.h"

#include <math.h>

typedef struct knot {
    double t, v;
} knot;

/* Catmull-Rom through knots sorted by t; clamped outside. */
static double spline(const knot *k, int n, double t) {
    if (t <= k[0].t) return k[0].v;
    if (t >= k[n - 1].t) return k[n - 1].v;
    int i = 0;
    while (i + 2 < n && t > k[i + 1].t) i++;
    double t0 = k[i].t, t1 = k[i + 1].t, h = t1 - t0, s = (t - t0) / h;
    double p0 = k[i].v, p1 = k[i + 1].v;
    double m0 = i > 0 ? (p1 - k[i - 1].v) / (t1 - k[i - 1].t) * h : p1 - p0;
    double m1 = i + 2 < n ? (k[i + 2].v - p0) / (k[i + 2].t - t0) * h : p1 - p0;
    double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
}

/* Smooth compact bump: 1 at 0, 0 for q >= 1 (q = squared normalised radius). */
static double bump(double q) {
    if (q >= 1) return 0;
    double a = 1 - q;
    return a * a * a;
}

static double gauss2(double x, double y, double cx, double cy, double sx, double sy) {
    double dx = (x - cx) / sx, dy = (y - cy) / sy;
    return bump(dx * dx + dy * dy);
}

static double smoothstep(double a, double b, double x) {
    double t = (x - a) / (b - a);
    if (t <= 0) return 0;
    if (t >= 1) return 1;
    return t * t * (3 - 2 * t);
}

/* Midline depth of the face without nose and lips (y -> z). */
static const knot midline[] = {{-104, -30}, {-100.5, 12}, {-98, 28},   {-94.5, 40},  {-89, 47.5}, {-80, 51.5},
                               {-71, 51.0}, {-63, 49.0},  {-57, 50.0}, {-50, 52.5},  {-43, 54.0}, {-36, 57.0},
                               {-28, 59.0}, {-20, 59.5},  {-10, 57.5}, {5, 55.0},    {20, 53.0},  {32, 52.0},
                               {40, 52.8},  {49, 54.2},   {65, 50.3},  {82.6, 44.8}, {95, 37},    {108, 24},
                               {118, 6},    {126, -20}};
/* Half-width of the face (y -> x) and the depth it falls at that width. */
static const knot half_w[] = {{-104, 20}, {-97, 30}, {-88, 43}, {-78, 54}, {-66, 62}, {-55, 67}, {-40, 73}, {-20, 76},
                              {0, 78},    {20, 78},  {40, 77},  {60, 75},  {80, 72},  {100, 68}, {126, 58}};
static const knot fall[] = {{-104, 45}, {-97, 42}, {-88, 50}, {-78, 64}, {-66, 78}, {-55, 88}, {-40, 98}, {-20, 104},
                            {0, 106},   {20, 104}, {40, 96},  {60, 88},  {80, 82},  {100, 76}, {126, 70}};
#define NK(a) ((int)(sizeof(a) / sizeof(a[0])))

/* Nose: height above the base along the midline (y -> mm) and half-width. */
static const knot nose_h[] = {{-23, 0},    {-20.9, 1.5}, {-17.2, 7.5}, {-15, 12.5},  {-11.3, 17.5},
                              {-6, 20.0},  {-2, 19.6},   {3.7, 16.5},  {10.6, 12.0}, {17.3, 8.0},
                              {24.7, 4.0}, {30, 1.2},    {35, 0}};
static const knot nose_w[] = {{-23, 9}, {-18, 11}, {-13, 11.5}, {-6, 10.5}, {0, 9.5},
                              {8, 8.5}, {18, 7.5}, {28, 8},     {35, 9}};

/* Eye opening: upper / lower lid heights above / below the eye line at
 * normalised position u in [-1, 1] (u = -1 medial, +1 lateral). */
static double lid_upper(double u) { return 5.3 * pow(1 - u * u, 0.7) * (1 - 0.12 * u); }
static double lid_lower(double u) { return 3.9 * pow(1 - u * u, 0.8) * (1 + 0.08 * u); }

double fg_head_shape_eye_sd(const double p[3]) {
    double ax = fabs(p[0]);
    double u = (ax - FG_HEAD_EYE_X) / FG_HEAD_EYE_HALF_W; /* medial < 0 */
    double v = p[1] - FG_HEAD_EYE_Y - 0.35 * u;           /* outer corner slightly higher */
    if (fabs(u) >= 1) {
        double du = (fabs(u) - 1) * FG_HEAD_EYE_HALF_W;
        return sqrt(du * du + v * v);
    }
    double up = v - lid_upper(u), lo = -lid_lower(u) - v;
    return up > lo ? up : lo;
}

/* The lid surface: a flattened shell in front of the eyeball, offset out
 * of the opening (lids) and behind the eyeball inside it. */
static double eyelid_z(double ax, double y) {
    double dx = ax - FG_HEAD_EYE_X, dy = y - FG_HEAD_EYE_Y;
    /* Paraboloid of curvature radius 16 mm across, 28 mm up: smooth over
     * the whole blend, and over the opening at least FG_HEAD_LID_CLEARANCE
     * in front of the eyeball (its apex is at FG_HEAD_EYEBALL_Z +
     * FG_HEAD_EYEBALL_R = 38.5; the shell's nearest approach is 0.35 mm
     * less), so lids closed down over the eye stay in front of it. */
    double shell = 38.85 + FG_HEAD_LID_CLEARANCE - (dx * dx) / 32.0 - (dy * dy) / 56.0 - 0.12 * dx;
    double p[3] = {ax, y, 0};
    double sd = fg_head_shape_eye_sd(p);
    double off = sd > 0 ? 1.6 * tanh(sd / 1.6) : 10.0 * tanh(sd / 1.2);
    return shell + off;
}

static double eye_weight(double ax, double y) {
    double dx = (ax - FG_HEAD_EYE_X) / 24.0, dy = (y - FG_HEAD_EYE_Y) / 16.0;
    double r = sqrt(dx * dx + dy * dy);
    return 1 - smoothstep(0.32, 1.0, r);
}

/* Mouth: t in [-1, 1] across (from the corner angle), side heights of the
 * vermilion and its fullness. */
static double lip_upper_h(double t) { /* Cupid's bow: peaks at t = +-0.27 */
    double bow = 1.2 * exp(-((fabs(t) - 0.27) * (fabs(t) - 0.27)) / 0.02) - 0.6 * exp(-t * t / 0.01);
    return (7.6 + bow) * pow(1 - t * t, 0.45);
}
static double lip_lower_h(double t) { return 10.0 * pow(1 - t * t, 0.55); }

static double mouth_t(double x, double z, double mouth_lon) {
    return atan2(x - FG_HEAD_CENTER_X, z - FG_HEAD_CENTER_Z) / mouth_lon;
}

double fg_head_shape_lip(const double p[3], double mouth_lon, int *side) {
    double t = mouth_t(p[0], p[2], mouth_lon);
    *side = 0;
    if (fabs(t) >= 1 || p[2] < 20) return 0;
    double v = p[1] - FG_HEAD_CENTER_Y;
    *side = v >= 0 ? 1 : 2;
    double rel = v >= 0 ? v / lip_upper_h(t) : -v / lip_lower_h(t);
    /* Soft vermilion border (about 1 mm) so the colour edge is not a
     * staircase of grid cells. */
    return (1 - smoothstep(0.88, 1.12, rel)) * (1 - smoothstep(0.90, 1.0, fabs(t)));
}

static double lips_z(double x, double y, double z, double mouth_lon) {
    double t = mouth_t(x, z, mouth_lon);
    double v = y - FG_HEAD_CENTER_Y, at = fabs(t);
    double out = 0;
    if (at < 1.15) {
        double taper = at < 1 ? pow(1 - t * t, 0.6) : 0;
        if (v >= 0) {
            /* Fullest a third of the way up, rolling back into the slit; a
             * slight ridge at the vermilion border. */
            double hu = lip_upper_h(at < 1 ? t : 0.999) + 0.4, s = v / hu;
            if (s < 1) out += 3.6 * taper * sin(3.14159265 * pow(s, 0.8)) * (s < 0.25 ? 0.55 + 1.8 * s : 1.0);
        } else {
            /* The lower lip's border fades out smoothly (zero slope). */
            double hl = lip_lower_h(at < 1 ? t : 0.999) + 1.5, s = -v / hl;
            if (s < 1)
                out += 4.6 * taper * sin(3.14159265 * pow(s, 0.7)) * (1 - s * s * s * s) *
                       (s < 0.25 ? 0.55 + 1.8 * s : 1.0);
        }
    }
    /* The corners sink into the cheek (modiolus). */
    double cx = sin(mouth_lon) * 72.0;
    out -= 4.0 * gauss2(fabs(x), y, cx, FG_HEAD_CENTER_Y, 7.0, 6.0);
    return out;
}

/* Height field of the face solid: z of its front surface at (x, y), or a
 * very negative number outside the face outline.  z is the current depth
 * on the ray, used only for the mouth's angular parameter. */
#define JAW_CHIN_Y (-103.0)
#define JAW_CHIN_Z 33.0
#define JAW_SLOPE 0.55

/* The midline profile's depth at (x, y): its relief (chin, lips, the fold
 * between them; knots a few mm apart, so its curvature jumps from knot to
 * knot) belongs to the middle of the face; beyond the mouth corners (|x|
 * 28 to 48 mm) it fades into the profile averaged over +-12 mm, else every
 * knot drew a horizontal band across the cheek in side light. */
static double midline_depth(double ax, double y) {
    static const double wt[9] = {1, 8, 28, 56, 70, 56, 28, 8, 1}; /* binomial, sums to 256 */
    double raw = spline(midline, NK(midline), y), smooth = 0;
    for (int k = 0; k < 9; k++) smooth += wt[k] * spline(midline, NK(midline), y + 3.0 * (k - 4));
    smooth /= 256;
    return smooth + (raw - smooth) * (1 - smoothstep(28.0, 48.0, ax));
}

static double face_h(double x, double y, double z, double mouth_lon) {
    double ax = fabs(x);
    double w = spline(half_w, NK(half_w), y);
    if (ax >= w) return -1e3;
    double u = ax / w;
    double base = midline_depth(ax, y) - spline(fall, NK(fall), y) * (1 - sqrt(1 - u * u));
    /* Brow ridge, eye sockets, cheekbones, temples, chin, jaw. */
    base += 3.0 * gauss2(ax, y, 30, 47, 30, 9);
    base += 2.0 * gauss2(ax, y, 0, 50, 14, 10);
    base -= 7.0 * gauss2(ax, y, 31, 25, 17, 13);
    base += 6.0 * gauss2(ax, y, 50, 8, 17, 13);
    base += 3.5 * gauss2(ax, y, 62, 6, 15, 13); /* zygomatic arch: wider cheekbones */
    base += 2.5 * gauss2(ax, y, 38, 0, 14, 10);
    base += 3.0 * gauss2(ax, y, 54, -5, 30, 13); /* fills the trough below the cheekbones */
    base -= 3.0 * gauss2(ax, y, 64, 46, 12, 20);
    base += 2.5 * gauss2(ax, y, 0, -80, 15, 10);
    base -= 2.0 * gauss2(ax, y, 0, -62, 18, 5);
    /* Nasolabial groove and philtrum. */
    base -= 1.6 * gauss2(ax, y, 27, -28, 6, 14);
    base -= 0.8 * gauss2(ax, y, 0, -30, 3.0, 7);
    /* Nose ridge, tip and alae. */
    double nh = spline(nose_h, NK(nose_h), y);
    if (nh > 0) {
        double nw = spline(nose_w, NK(nose_w), y), q = ax / nw;
        if (q < 1) base += nh * (1 - q * q) * (1 - q * q);
    }
    base += 4.5 * gauss2(ax, y, 13.5, -15.5, 6.5, 6.5);
    base -= 2.6 * gauss2(ax, y, 6.0, -17.0, 3.2, 2.4);
    base += lips_z(x, y, z, mouth_lon);
    /* Eyelids replace the socket around the eyes. */
    double we = eye_weight(ax, y);
    if (we > 0) base = base * (1 - we) + eyelid_z(ax, y) * we;
    return base;
}

int fg_head_shape_onto_rim(const double q[3], double mouth_lon, double out[3]) {
    double ax = fabs(q[0]), u = (ax - FG_HEAD_EYE_X) / FG_HEAD_EYE_HALF_W;
    if (fabs(u) >= 1) return -1;
    double v = q[1] - FG_HEAD_EYE_Y - 0.35 * u, up = v - lid_upper(u), lo = -lid_lower(u) - v;
    if ((up > lo ? up : lo) <= 0) return -1;
    double y = up > lo ? q[1] - up : q[1] + lo;
    /* The skin's offset from the face height field (the smooth union with
     * the cranium) is carried along: it changes little over a few mm. */
    out[0] = q[0];
    out[1] = y;
    out[2] = q[2] + face_h(q[0], y, q[2], mouth_lon) - face_h(q[0], q[1], q[2], mouth_lon);
    return 0;
}

/* Lower border of the mandible seen from the side: the height below which
 * the face solid ends, as a function of depth.  Flat under the chin, then
 * rising back to the jaw angle (gonion, about y -73 at z -22); softplus
 * joins the two so the border is smooth. */
static double jaw_border_y(double z) {
    double s = (JAW_CHIN_Z - z) / 6.0;
    double sp = s > 30 ? s : log1p(exp(s));
    return JAW_CHIN_Y + JAW_SLOPE * 6.0 * sp;
}

static int inside_face(const double p[3], double mouth_lon) {
    /* Bounding ellipsoid keeps the face solid in front of the ears and
     * above the throat. */
    double bx = p[0] / 80.0, by = (p[1] + 5.0) / 128.0, bz = (p[2] + 8.0) / 82.0;
    if (bx * bx + by * by + bz * bz >= 1) return 0;
    /* Below the mandible's border the face recedes steeply (about 8 mm
     * back per mm down), rounded over ~2.5 mm: an implicit, smooth jaw
     * line rather than a cut (a cut leaves a crease the grid steps over). */
    double e = (jaw_border_y(p[2]) - p[1]) / 2.5;
    double under = e > 30 ? e : log1p(exp(e));
    return p[2] < face_h(p[0], p[1], p[2], mouth_lon) - 20.0 * under;
}

void fg_head_shape_origin(const double d[3], double o[3]) {
    o[0] = FG_HEAD_CENTER_X;
    o[1] = FG_HEAD_CENTER_Y + FG_HEAD_ORIGIN_RISE * d[1] +
           FG_HEAD_ORIGIN_LIFT * smoothstep(FG_HEAD_ORIGIN_LIFT_FROM, FG_HEAD_ORIGIN_LIFT_TO, d[1]);
    o[2] = FG_HEAD_CENTER_Z;
}

double fg_head_shape_origin_rate(double dy) {
    double w = FG_HEAD_ORIGIN_LIFT_TO - FG_HEAD_ORIGIN_LIFT_FROM, t = (dy - FG_HEAD_ORIGIN_LIFT_FROM) / w;
    double lift = t > 0 && t < 1 ? 6 * t * (1 - t) / w : 0; /* smoothstep's slope */
    return FG_HEAD_ORIGIN_RISE + FG_HEAD_ORIGIN_LIFT * lift;
}

/* Exit distance of a ray out of the face solid: the first exit after the
 * ray is inside (a ray from low on the axis starts below the jaw border
 * and enters the face solid on its way to the chin). */
static double face_radius(const double d[3], double mouth_lon) {
    double c[3];
    fg_head_shape_origin(d, c);
    double lo = -1, hi = -1;
    for (double r = 0; r < 260; r += 2) {
        double p[3] = {c[0] + r * d[0], c[1] + r * d[1], c[2] + r * d[2]};
        int in = inside_face(p, mouth_lon);
        if (in) lo = r;
        else if (lo >= 0) {
            hi = r;
            break;
        }
    }
    if (lo < 0) return 0;
    if (hi < 0) return 260;
    for (int it = 0; it < 30; it++) {
        double m = 0.5 * (lo + hi);
        double p[3] = {c[0] + m * d[0], c[1] + m * d[1], c[2] + m * d[2]};
        if (inside_face(p, mouth_lon)) lo = m;
        else hi = m;
    }
    return 0.5 * (lo + hi);
}

/* The cranium: horizontal sections are ellipses; above its centre the
 * vertical profile is a superellipse (exponent CRANIUM_N > 2), so the skull
 * top is broad and flat rather than an egg's point.  Widest at the
 * parietal height, as a head is, not at the cheeks. */
#define CRANIUM_N 2.6
static double cranium_f(const double p[3]) {
    const double cy = 36, cz = -44;
    /* The front is flatter (the face covers it), and set back at the inner
     * eye corners: otherwise the cranium fills the medial end of each eye
     * opening in front of the eyeball. */
    double az =
        p[2] > cz ? 86.0 - 8.0 * gauss2(fabs(p[0]), p[1], FG_HEAD_EYE_X - 9.0, FG_HEAD_EYE_Y - 1.0, 8, 5) : 96.0;
    double dx = p[0] / 76.5, dz = (p[2] - cz) / az;
    double dy = (p[1] - cy) / (p[1] > cy ? 98.0 : 122.0);
    double h = dx * dx + dz * dz;
    if (p[1] > cy) return pow(h, 0.5 * CRANIUM_N) + pow(fabs(dy), CRANIUM_N) - 1;
    return h + dy * dy - 1;
}

static double cranium_radius(const double d[3]) {
    double o[3];
    fg_head_shape_origin(d, o);
    /* Bisect the single exit of the convex solid; a steep downward ray
     * starting below it gives 0, and the neck takes over. */
    double lo = 0, hi = 400;
    for (int it = 0; it < 60; it++) {
        double m = 0.5 * (lo + hi), p[3] = {o[0] + m * d[0], o[1] + m * d[1], o[2] + m * d[2]};
        if (cranium_f(p) < 0) lo = m;
        else hi = m;
    }
    return 0.5 * (lo + hi);
}

/* Smooth maximum (log-sum-exp) with blending width k mm. */
static double smax(double a, double b, double k) {
    double m = a > b ? a : b;
    return m + k * log(exp((a - m) / k) + exp((b - m) / k));
}

static double neck_radius(const double d[3]) {
    double o[3];
    fg_head_shape_origin(d, o);
    const double cz = -46, rx = 48, rz = 43, ybot = -150, ytop = 0;
    double A = (d[0] / rx) * (d[0] / rx) + (d[2] / rz) * (d[2] / rz);
    double ox = o[0] / rx, oz = (o[2] - cz) / rz;
    double B = 2 * (ox * d[0] / rx + oz * d[2] / rz), C = ox * ox + oz * oz - 1;
    double r = 1e9;
    if (A > 1e-12) r = (-B + sqrt(B * B - 4 * A * C)) / (2 * A);
    /* Rounded bottom edge: smooth minimum with the bottom plane. */
    if (d[1] < -1e-12) {
        double rb = (ybot - o[1]) / d[1];
        r = -smax(-r, -rb, 4.0);
    }
    if (d[1] > 1e-12) {
        double rt = (ytop - o[1]) / d[1];
        if (rt < r) r = rt;
    }
    return r;
}

double fg_head_shape_radius(const double d[3], double mouth_lon) {
    double r = smax(cranium_radius(d), neck_radius(d), 5.0);
    /* Under the jaw the face solid's border meets the neck at an angle
     * that crosses grid rows: a wider blend there rounds the crease into a
     * jaw line instead of a sawtooth. */
    double k = 2.5 + 7.5 * smoothstep(-0.25, -0.6, d[1]);
    return smax(r, face_radius(d, mouth_lon), k);
}

double fg_head_shape_brow(const double p[3]) {
    if (p[2] < 0) return 0;
    double ax = fabs(p[0]);
    /* An arch from the inner end (x 13) over the eye to the tail (x 55). */
    double u = (ax - 34.0) / 21.0;
    if (fabs(u) >= 1) return 0;
    double yc = 50.5 + 3.0 * (1 - u * u) - 2.0 * u;
    double th = 3.4 * (1 - 0.55 * u) * sqrt(1 - u * u) + 0.6;
    double dv = fabs(p[1] - yc) / th;
    /* Hairs thin out toward the tail and the inner end. */
    return (1 - smoothstep(0.6, 1.0, dv)) * (1 - smoothstep(0.75, 1.0, fabs(u))) * (u > 0 ? 1 - 0.35 * u : 1);
}

double fg_head_shape_eyelid(const double p[3]) {
    if (p[2] < 0) return 0;
    double sd = fg_head_shape_eye_sd(p);
    return 1 - smoothstep(3.0, 7.0, sd);
}

double fg_head_shape_nostril(const double p[3]) { return gauss2(fabs(p[0]), p[1], 6.2, -17.2, 3.6, 2.2) * (p[2] > 40); }
