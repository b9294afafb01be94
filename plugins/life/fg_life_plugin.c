/* fg.life plugin: fg.life.blink/1, fg.life.gaze/1, fg.life.head/1.  The
 * numbers live in fg_eyes.c and fg_schedule.c; this file is the node glue. */
#include <facegraph/plugin.h>

#include "fg_life.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const fg_port_desc life_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head (feature points, parts, capture map)."),
    FG_INPUT("phonemes", FG_TYPE_PHONEMES, "The speech: its length, pauses and stress."),
};

/* Frames of a clip of the phonemes' duration: the SDK's timebase rule. */
static int clip_frames(const fg_phonemes *ph, double fps, size_t *F, const fg_host *h) {
    double T = ph->duration;
    if (!(T >= 0) || !isfinite(T) || T * fps > 1e8) {
        h->error(h, "inputs.phonemes", "speech duration %g s at %g fps is not a usable length", T, fps);
        return FG_EINVAL;
    }
    *F = fg_frame_count(T, fps);
    return FG_OK;
}

static int check_mesh(const fg_mesh *m, fg_eye eyes[2], const fg_host *h) {
    char err[256];
    if (!m->vertex_count || !m->positions) {
        h->error(h, NULL, "input `mesh` has no vertices");
        return FG_EINVAL;
    }
    if (fg_life_eyes(m, eyes, err, sizeof err)) {
        h->error(h, NULL, "%s", err);
        return FG_EINVAL;
    }
    return FG_OK;
}

static fg_rng seeded(const fg_params *p, uint64_t salt) {
    fg_rng r;
    fg_rng_seed(&r, (uint64_t)fg_param(p, "seed")->i * 0x9E3779B97F4A7C15ull ^ salt);
    return r;
}

/* A vertex-space motion of J shapes over F frames, its arrays allocated. */
static fg_motion *new_motion(size_t V, size_t J, size_t F, double fps, const char *const *names, const fg_host *h) {
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!mo) return NULL;
    mo->space = FG_SPACE_VERTICES;
    mo->fps = fps;
    mo->frames = F;
    mo->shape_count = J;
    mo->dim = 3 * V;
    mo->shapes = h->buffer_alloc(h, &mo->header, J * 3 * V * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, F * J * sizeof(float));
    mo->shape_names = names;
    return mo->shapes && mo->weights ? mo : NULL;
}

static fg_track *new_track(size_t C, size_t F, double fps, const char *const *names, const fg_host *h) {
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return NULL;
    t->fps = fps;
    t->frames = F;
    t->channels = C;
    t->names = names;
    t->data = h->buffer_alloc(h, &t->header, F * C * sizeof(float));
    return t->data ? t : NULL;
}

/* ====================================================================== */
/* fg.life.blink/1                                                         */

static const fg_param_desc blink_params[] = {
    FG_PARAM_INT("seed", "1", 0, 2147483647, NULL, "Random seed: the same seed gives the same motion, byte for byte."),
    FG_PARAM_FLOAT("rate", "17", 1, 60, "1/min", "Mean blinks per minute while speaking; more come in pauses."),
    FG_PARAM_FLOAT("duration", "0.25", 0.08, 1, "s",
                   "One blink, closing (a third) and opening; blinks in pauses are 20% shorter."),
    FG_PARAM_FLOAT("pause_chance", "0.7", 0, 1, NULL,
                   "Chance of a blink in each phrase-end pause (half that in the leading silence)."),
    FG_PARAM_FLOAT("upper_lid", "0.5", 0.05, 2, NULL,
                   "Height of the upper lid margin above the corner line, at the middle, in eye half-widths."),
    FG_PARAM_FLOAT("lower_lid", "0.38", 0.05, 2, NULL,
                   "Depth of the lower lid margin below the corner line, in eye half-widths."),
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz",
                   "Frame rate; match the speech motion's (the deformer refuses layers at another rate)."),
};

static const char *const blink_names[] = {"blink", "blink.arc"};
static const char *const closure_names[] = {"closure"};

static const fg_port_desc blink_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION,
              "Vertex-space motion layer: the lids close onto one line, in front of the eyeball."),
    FG_OUTPUT("closure", FG_TYPE_TRACK, "Lid closure per frame, 0 open to 1 closed."),
};

static int blink_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_phonemes *ph = (const fg_phonemes *)in[1];
    double fps = fg_param(p, "fps")->f;
    fg_eye eyes[2];
    size_t F, V = mesh->vertex_count;
    if (check_mesh(mesh, eyes, h) || clip_frames(ph, fps, &F, h)) return FG_EINVAL;
    fg_motion *mo = new_motion(V, 2, F, fps, blink_names, h);
    fg_track *tr = new_track(1, F, fps, closure_names, h);
    if (!mo || !tr) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &mo->header;
    out[1] = &tr->header;
    fg_lid_opts lo = {fg_param(p, "upper_lid")->f, fg_param(p, "lower_lid")->f, 0.2};
    size_t moved = fg_life_blink_shapes(mesh, eyes, &lo, mo->shapes);
    fg_blink_opts bo = {fg_param(p, "rate")->f, fg_param(p, "duration")->f, fg_param(p, "pause_chance")->f};
    fg_rng rng = seeded(p, 0xb1);
    size_t mids[1];
    size_t n = fg_life_blink_curve(ph, fps, F, &bo, &rng, tr->data, mids, 0);
    for (size_t f = 0; f < F; f++) {
        double a = tr->data[f];
        mo->weights[2 * f] = (float)a;
        mo->weights[2 * f + 1] = (float)(4 * a * (1 - a));
    }
    h->log(h, FG_LOG_INFO, "%zu blinks in %.2f s; %zu lid vertices move", n, (double)(F - 1) / fps, moved);
    return FG_OK;
}

static const fg_node_desc blink_node =
    FG_NODE("fg.life.blink", 1, 0, "Eye blinks", "life",
            "Blinks at random intervals (log-normal around `rate`), shorter and more frequent in speech pauses and "
            "at phrase ends; both lids close fully, meeting on one line in front of the eyeball.  A vertex-space "
            "motion layer for the deformer's layer_N inputs.",
            FG_NODE_PARAMS(blink_params), FG_NODE_INPUTS(life_inputs), FG_NODE_OUTPUTS(blink_outputs),
            .process = blink_process);

/* ====================================================================== */
/* fg.life.gaze/1                                                          */

static const fg_param_desc gaze_params[] = {
    FG_PARAM_INT("seed", "1", 0, 2147483647, NULL, "Random seed: the same seed gives the same motion, byte for byte."),
    FG_PARAM_FLOAT("range", "12", 0, 40, "deg", "Largest look away from the listener."),
    FG_PARAM_FLOAT("fixation", "0.9", 0.1, 10, "s", "Median time the eyes rest on one point between saccades."),
    FG_PARAM_FLOAT("aversion", "0.35", 0, 1, NULL,
                   "Share of fixations away from the listener (the rest come back to them)."),
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz",
                   "Frame rate; match the speech motion's (the deformer refuses layers at another rate)."),
};

static const char *const gaze_shape_names[] = {"gaze.sin_x", "gaze.sin_y", "gaze.cos_xx", "gaze.cos_yy", "gaze.cos_xy"};
static const char *const gaze_track_names[] = {"yaw_deg", "pitch_deg"};

static const fg_port_desc gaze_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION,
              "Vertex-space motion layer: the eyeballs rotate in their sockets (exact rotations, five shapes)."),
    FG_OUTPUT("gaze", FG_TYPE_TRACK,
              "Gaze direction per frame: yaw_deg (to the subject's left), "
              "pitch_deg (up)."),
};

static int gaze_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_phonemes *ph = (const fg_phonemes *)in[1];
    double fps = fg_param(p, "fps")->f;
    fg_eye eyes[2];
    size_t F, V = mesh->vertex_count;
    if (check_mesh(mesh, eyes, h) || clip_frames(ph, fps, &F, h)) return FG_EINVAL;
    fg_motion *mo = new_motion(V, 5, F, fps, gaze_shape_names, h);
    fg_track *tr = new_track(2, F, fps, gaze_track_names, h);
    float *yaw = h->alloc(h, 2 * F * sizeof *yaw);
    if (!mo || !tr || !yaw) {
        h->free(h, yaw);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &mo->header;
    out[1] = &tr->header;
    size_t n = fg_life_gaze_shapes(mesh, eyes, mo->shapes);
    fg_gaze_opts go = {fg_param(p, "range")->f, fg_param(p, "fixation")->f, fg_param(p, "aversion")->f};
    fg_rng rng = seeded(p, 0x9a);
    size_t saccades = fg_life_gaze_curve(ph, fps, F, &go, &rng, yaw, yaw + F);
    for (size_t f = 0; f < F; f++) {
        fg_life_gaze_weights(yaw[f], yaw[F + f], mo->weights + 5 * f);
        tr->data[2 * f] = (float)(yaw[f] * 180 / 3.14159265358979323846);
        tr->data[2 * f + 1] = (float)(yaw[F + f] * 180 / 3.14159265358979323846);
    }
    h->free(h, yaw);
    if (n == 0) h->log(h, FG_LOG_WARN, "the mesh has no eyeball vertices: the gaze moves nothing");
    else h->log(h, FG_LOG_INFO, "%zu saccades; %zu eyeball vertices", saccades, n);
    return FG_OK;
}

static const fg_node_desc gaze_node = FG_NODE(
    "fg.life.gaze", 1, 0, "Gaze", "life",
    "Fixations (log-normal, median `fixation`) on the listener or away from them (more often as a phrase "
    "starts, back to the listener in the pause after it), joined by saccades of the "
    "main-sequence duration (21 ms + 2.2 ms per degree, minimum-jerk profile); the eyeballs rotate about "
    "their centres by the shortest arc from straight ahead (Listing's law), which five linear shapes "
    "carry exactly.  A vertex-space motion layer.",
    FG_NODE_PARAMS(gaze_params), FG_NODE_INPUTS(life_inputs), FG_NODE_OUTPUTS(gaze_outputs), .process = gaze_process);

/* ====================================================================== */
/* fg.life.head/1                                                          */

static const fg_param_desc head_params[] = {
    FG_PARAM_INT("seed", "1", 0, 2147483647, NULL, "Random seed: the same seed gives the same motion, byte for byte."),
    FG_PARAM_FLOAT("nod", "2.5", 0, 20, "deg",
                   "Size of the nod on a stressed syllable (60-100% of it, drawn per nod)."),
    FG_PARAM_FLOAT("turn", "3", 0, 45, "deg",
                   "Largest slow turn (and a third of it as tilt), redrawn at each phrase start."),
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz",
                   "Frame rate; match the speech motion's (the deformer refuses layers at another rate)."),
};

static const fg_port_desc head_outputs[] = {
    FG_OUTPUT("pose", FG_TYPE_TRACK,
              "Rigid head pose per frame in model space, channels qx qy qz qw tx ty tz: x' = R(q) x + t (for "
              "fg.render.frames, fg.export.video, fg.export.gltf, fg.playback)."),
};

static int head_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_phonemes *ph = (const fg_phonemes *)in[1];
    double fps = fg_param(p, "fps")->f;
    fg_eye eyes[2];
    size_t F;
    if (check_mesh(mesh, eyes, h) || clip_frames(ph, fps, &F, h)) return FG_EINVAL;
    fg_track *tr = new_track(FG_LIFE_POSE_CHANNELS, F, fps, fg_life_pose_names, h);
    float *ang = h->alloc(h, 3 * F * sizeof *ang);
    if (!tr || !ang) {
        h->free(h, ang);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &tr->header;
    fg_head_opts ho = {fg_param(p, "nod")->f, fg_param(p, "turn")->f};
    fg_rng rng = seeded(p, 0x4e);
    fg_life_head_curve(ph, fps, F, &ho, &rng, ang, ang + F, ang + 2 * F);
    for (size_t f = 0; f < F; f++)
        fg_life_pose(mesh, ang[f], ang[F + f], ang[2 * F + f], tr->data + f * FG_LIFE_POSE_CHANNELS);
    h->free(h, ang);
    return FG_OK;
}

static const fg_node_desc head_node = FG_NODE(
    "fg.life.head", 1, 0, "Head motion", "life",
    "Small rigid head motion about the top of the neck: a nod (down and back, 0.18 s) on each stressed "
    "vowel (longer than 1.3 x the median, or a phrase's first), slow turns and tilts redrawn at phrase "
    "starts, a slight settle in pauses.  A pose track for the renderer and the exporters.",
    FG_NODE_PARAMS(head_params), FG_NODE_INPUTS(life_inputs), FG_NODE_OUTPUTS(head_outputs), .process = head_process);

static const fg_node_desc *const nodes[] = {&blink_node, &gaze_node, &head_node};
FG_PLUGIN("fg.life", "0.1.0", "Eye blinks, gaze and head motion", nodes, 3, NULL, 0);
