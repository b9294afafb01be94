/* fg_life — what makes a face live besides speech and expression: eye
 * blinks, gaze and head motion, each from the phonemes and a seed.
 *
 * Blinks and gaze are linear vertex-space motions (motion layers for the
 * deformer); head motion is a rigid pose track for the renderer and the
 * exporters.  All geometry is worked out in capture space (millimetres,
 * +x the subject's left, +y up, +z out of the face) through the mesh's
 * capture → model map, so any head with feature points works. */
#ifndef FG_LIFE_H
#define FG_LIFE_H
#include <facegraph/plugin.h>

/* ---- eyes ------------------------------------------------------------ */

/* One eye: its opening between the corner feature points and, when the
 * mesh has eyeball vertices (FG_PART_EYE) on that side, its sphere. */
typedef struct fg_eye {
    double corner[2][3]; /* medial, lateral corner (capture mm)            */
    double centre[3];    /* mid-point of the corners                       */
    double half_width;   /* half the corner distance                       */
    int has_ball;
    double ball_centre[3]; /* eyeball sphere (capture mm)                    */
    double ball_radius;
} fg_eye;

/* The two eyes (0: subject's right, 1: left).  Returns FG_OK or FG_EINVAL
 * with a message in err (no capture map, degenerate corners). */
int fg_life_eyes(const fg_mesh *m, fg_eye eyes[2], char *err, size_t err_size);

/* Lid opening heights as fractions of an eye's half-width: the upper lid
 * margin above the corner line and the lower one below it, at the middle. */
typedef struct fg_lid_opts {
    double upper, lower;
    double lower_share; /* part of the closure the lower lid makes (0.2)  */
} fg_lid_opts;

/* Blink shapes: two vertex-space shapes (2 × 3V, model units).  With the
 * closure a in [0, 1], weights (a, 4a(1-a)) give the lids' positions
 * exactly at a = 0, 0.5 and 1: at 1 the upper and lower margins meet on
 * one line, kept in front of the eyeball.  Returns the number of vertices
 * that move (0: no eye found). */
size_t fg_life_blink_shapes(const fg_mesh *m, const fg_eye eyes[2], const fg_lid_opts *o, float *shapes);

/* Gaze shapes: five vertex-space shapes (5 × 3V) that rotate each eyeball
 * about its centre.  A rotation taking the forward axis to the unit
 * direction d by the shortest arc (axis in the face plane: Listing's law)
 * is exactly  x + sum_k w_k S_k(x)  with fg_life_gaze_weights(d).  Returns
 * the number of eyeball vertices (0: the mesh has none). */
size_t fg_life_gaze_shapes(const fg_mesh *m, const fg_eye eyes[2], float *shapes);
void fg_life_gaze_weights(double yaw_rad, double pitch_rad, float w[5]);

/* ---- timing ---------------------------------------------------------- */

/* Pauses of the phonemes: a pause of at least min_pause seconds; phrase_end
 * is 1 when words come before it (not the leading silence). */
typedef struct fg_pause {
    double start, end;
    int phrase_end;
} fg_pause;

typedef struct fg_blink_opts {
    double rate_per_min; /* mean blinks per minute while speaking          */
    double duration;     /* seconds, closing + opening                     */
    double pause_chance; /* chance of a blink in each pause / phrase end   */
} fg_blink_opts;

/* Closure of the lids over F frames (out[f] in [0, 1]; exactly 1 at each
 * blink's middle, which falls on a frame).  Returns the number of blinks;
 * writes up to max_mid middle frames into mids. */
size_t fg_life_blink_curve(const fg_phonemes *ph, double fps, size_t F, const fg_blink_opts *o, fg_rng *rng, float *out,
                           size_t *mids, size_t max_mid);

typedef struct fg_gaze_opts {
    double range_deg; /* largest aversion from the listener             */
    double fixation;  /* median fixation, seconds                       */
    double aversion;  /* share of fixations away from the listener      */
} fg_gaze_opts;

/* Gaze yaw and pitch (radians) per frame: fixations joined by saccades of
 * the main-sequence duration.  Returns the number of saccades. */
size_t fg_life_gaze_curve(const fg_phonemes *ph, double fps, size_t F, const fg_gaze_opts *o, fg_rng *rng, float *yaw,
                          float *pitch);

typedef struct fg_head_opts {
    double nod_deg;  /* a stressed syllable's nod                      */
    double turn_deg; /* spread of the slow turns                       */
} fg_head_opts;

/* Head pitch, yaw, roll (radians) per frame: nods on stressed vowels, turns
 * that change at phrase starts, settling in pauses. */
void fg_life_head_curve(const fg_phonemes *ph, double fps, size_t F, const fg_head_opts *o, fg_rng *rng, float *pitch,
                        float *yaw, float *roll);

/* The pose track's channels: the head's rigid transform in model space,
 * x' = R(q) x + t, q a unit quaternion. */
#define FG_LIFE_POSE_CHANNELS 7
extern const char *const fg_life_pose_names[FG_LIFE_POSE_CHANNELS];

/* Pose of one frame from pitch, yaw, roll about the neck pivot (in capture
 * space), turned into the mesh's model space. */
void fg_life_pose(const fg_mesh *m, double pitch, double yaw, double roll, float out[FG_LIFE_POSE_CHANNELS]);

/* Pauses of at least min_pause seconds (count returned, up to max). */
size_t fg_life_pauses(const fg_phonemes *ph, double min_pause, fg_pause *out, size_t max);

#endif
