/* fg_head_shape — the analytic shape of the default head (used by fg_head).
 *
 * The skin is a function of direction: along every ray (origin below) the
 * skin lies at one distance, fg_head_shape_radius().  That distance
 * is a smooth union of three solids — the cranium (ellipsoidal, with a
 * superelliptic, broad top), the neck (an elliptic cylinder) and the face
 * (the region behind a height field z = h(x, y) of sums of smooth bumps,
 * ridges and dents placed on the MediaPipe canonical face x10 landmarks,
 * receding steeply below the mandible's lower border: the jaw line).  The centre lies at the height
 * of the closed lips, so the mouth line is the grid's equator.
 * Capture space: mm, +x the subject's left, +y up, +z out of the face. */
#ifndef FG_HEAD_SHAPE_H
#define FG_HEAD_SHAPE_H

#define FG_HEAD_CENTER_X 0.0
#define FG_HEAD_CENTER_Y (-42.6) /* the lips' contact line */
#define FG_HEAD_CENTER_Z (-30.0)

/* Eyes (left eye; the right one is its mirror image, x -> -x). */
#define FG_HEAD_EYE_X 31.75 /* centre of the eye opening              */
#define FG_HEAD_EYE_Y 26.3
#define FG_HEAD_EYE_HALF_W 12.95 /* corners at x = 18.8 and 44.7          */
#define FG_HEAD_EYEBALL_R 12.5
#define FG_HEAD_EYEBALL_Z 26.0 /* eyeball centre depth (front at 38.5)   */
/* The lid skin over the opening lies at least this far (mm, along z) in
 * front of the eyeball, so the lids can close over it. */
#define FG_HEAD_LID_CLEARANCE 1.2

/* Mouth corners: the direction of the corner from the centre, as an angle
 * about the vertical axis (radians); the mesh snaps it to a grid column. */
#define FG_HEAD_MOUTH_LON 0.3290

/* Rays start on a vertical axis: direction d starts at
 * FG_HEAD_CENTER + (0, FG_HEAD_ORIGIN_RISE * d.y + FG_HEAD_ORIGIN_LIFT *
 * smoothstep(FG_HEAD_ORIGIN_LIFT_FROM, FG_HEAD_ORIGIN_LIFT_TO, d.y), 0), so
 * rays toward the eyes start about level with them and meet the lids and
 * the hollow under the brow nearly head-on (from lower down they graze it
 * and skip several millimetres of skin between two rows, which showed as
 * streaks above the eyes), while the horizontal ray row still lies at the
 * lips' height.  The origin only rises with d.y, so rays of one longitude
 * never cross. */
#define FG_HEAD_ORIGIN_RISE 45.0
#define FG_HEAD_ORIGIN_LIFT 60.0
#define FG_HEAD_ORIGIN_LIFT_FROM 0.15
#define FG_HEAD_ORIGIN_LIFT_TO 0.47
void fg_head_shape_origin(const double d[3], double o[3]);
/* How fast the origin rises with d.y (mm per unit of d.y). */
double fg_head_shape_origin_rate(double dy);

/* Distance from the ray origin to the skin along unit direction d.  `mouth_lon`
 * is the corner angle actually used by the grid (lip bumps taper to 0
 * there). */
double fg_head_shape_radius(const double d[3], double mouth_lon);

/* Region tests on a skin point p (capture mm), for parts and colours. */
/* Vermilion weight 0..1 of a skin point; *side = 1 above the lips'
 * contact line, 2 below (0 away from the mouth). */
double fg_head_shape_lip(const double p[3], double mouth_lon, int *side);
double fg_head_shape_brow(const double p[3]);    /* 0..1 eyebrow hair     */
double fg_head_shape_eyelid(const double p[3]);  /* 0..1 eyelid skin      */
double fg_head_shape_nostril(const double p[3]); /* 0..1 nostril darkness */
/* Signed distance-like measure to the eye opening (mm, < 0 inside) of the
 * nearer eye. */
double fg_head_shape_eye_sd(const double p[3]);
/* A skin point q just outside an eye opening (between its corners) moved
 * straight up or down onto the nearer rim, over the lid's skin (rays that
 * graze the lid's edge where it dives behind the eyeball skip that strip).
 * Returns -1 (out untouched) if q is not outside the opening there. */
int fg_head_shape_onto_rim(const double q[3], double mouth_lon, double out[3]);

#endif
