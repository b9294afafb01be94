#define _POSIX_C_SOURCE 200809L /* strtok_r */
/* fg_export — the file outputs of a graph:
 *   fg.export.wav/1    audio → WAV (16-bit PCM or float)
 *   fg.export.video/1  mesh + vertex motion (+ audio) → MP4 through ffmpeg
 *   fg.export.gltf/1   mesh + vertex motion → glTF 2.0 with morph targets
 *   fg.export.cues/1   phonemes (+ α, region intensities) → Rhubarb-style
 *                      mouth cues (TSV, JSON) and a per-frame CSV
 * Every file is written through host->output_begin/commit, so a failure
 * never leaves a half-written file.  The logic lives in fg_export_core
 * (fg_wav, fg_video, fg_gltf_export, fg_cues) so tests can drive it
 * directly. */
#include <facegraph/plugin.h>

#include "fg_cues.h"
#include "fg_gltf_export.h"
#include "fg_resample.h"
#include "fg_video.h"
#include "fg_wav.h"
#include <fg_pose.h>
#include <fg_raster.h>
#include <fg_render_args.h>

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>


static int ends_with(const char *s, const char *suffix) {
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* Check a buffer's type (the host does too; this guards a buggy host). */
static int expect(const fg_host *h, const fg_buffer *b, int type, const char *port) {
    if (b && b->type == (uint32_t)type) return FG_OK;
    h->error(h, NULL, "input '%s': expected %s, got %s", port, fg_type_name(type),
             b ? (fg_type_name((int)b->type) ? fg_type_name((int)b->type) : "?") : "nothing");
    return FG_EINVAL;
}

/* Begin the output `path` and return its temporary file open for writing
 * (opened here when an older host only gives its path), or -1 with the
 * error reported. */
static int output_fd(const fg_host *h, const char *path) {
    if (FG_HOST_HAS(h, output_open)) return h->output_open(h, path);
    const char *tmp = h->output_begin(h, path);
    if (!tmp) return -1;
    int fd = open(tmp, O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) {
        h->error(h, NULL, "%s: cannot open its temporary file: %s", path, strerror(errno));
        h->output_abort(h, path);
    }
    return fd;
}

/* Close an output's descriptor; a failed close (a delayed write error) is
 * reported and the output aborted.  Returns FG_OK or FG_EIO. */
static int output_close(const fg_host *h, const char *path, int fd) {
    if (close(fd) == 0) return FG_OK;
    h->error(h, NULL, "%s: write error: %s", path, strerror(errno));
    h->output_abort(h, path);
    return FG_EIO;
}

/* The exporters keep no state between calls: a NULL instance. */
static int stateless_create(const fg_params *params, void **instance, const fg_host *h) {
    (void)params;
    (void)h;
    *instance = NULL;
    return FG_OK;
}
static void stateless_destroy(void *instance, const fg_host *h) {
    (void)instance;
    (void)h;
}

/* ====================================================================== */
/* fg.export.wav/1                                                         */

static const char *const wav_encodings[] = {"pcm16", "float", NULL};
static const fg_param_desc wav_params[] = {
    FG_PARAM_OUTPUT("out", "speech.wav", "The WAV file to write (under the run's output folder)."),
    FG_PARAM_ENUM("encoding", "pcm16", wav_encodings,
                  "pcm16: 16-bit integer samples (every player); float: 32-bit float, "
                  "a bit-exact copy of the audio."),
};
static const fg_port_desc wav_inputs[] = {
    FG_INPUT("audio", FG_TYPE_AUDIO, "The speech audio."),
};

static int wav_process(void *inst, const fg_params *params, const fg_buffer *const *in, fg_buffer **out,
                       const fg_host *h) {
    (void)inst;
    (void)out;
    if (expect(h, in[0], FG_TYPE_AUDIO, "audio")) return FG_EINVAL;
    const fg_audio *a = (const fg_audio *)in[0];
    const char *path = fg_param(params, "out")->s;
    if (a->count == 0) {
        h->error(h, NULL, "input 'audio' has no samples (zero-length clip); not writing %s", path);
        return FG_EINVAL;
    }
    const fg_wav_encoding enc = (fg_wav_encoding)fg_param(params, "encoding")->i;
    char err[512];
    if (FG_HOST_HAS(h, output_write)) { /* the host sees the bytes as they go */
        unsigned char *file;
        size_t size;
        if (fg_wav_encode(path, a->samples, a->count, a->sample_rate, enc, &file, &size, err, sizeof err) != 0) {
            h->error(h, NULL, "%s", err);
            return FG_EIO;
        }
        int rc = h->output_write(h, path, &(fg_file_part){file, size}, 1);
        free(file);
        return rc;
    }
    int fd = output_fd(h, path);
    if (fd < 0) return FG_EIO;
    if (fg_wav_write_fd(fd, path, a->samples, a->count, a->sample_rate, enc, err, sizeof err) != 0) {
        close(fd);
        h->error(h, NULL, "%s", err);
        h->output_abort(h, path);
        return FG_EIO;
    }
    if (output_close(h, path, fd)) return FG_EIO;
    return h->output_commit(h, path);
}

static const fg_node_desc wav_node =
    FG_NODE("fg.export.wav", 1, 0, "WAV export", "output", "Writes the speech audio as a mono WAV file.",
            FG_NODE_PARAMS(wav_params), FG_NODE_INPUTS(wav_inputs), .create = stateless_create, .process = wav_process,
            .destroy = stateless_destroy);

/* ====================================================================== */
/* fg.export.video/1                                                       */

static const char *const presets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                      "medium",    "slow",      "slower",   NULL};
static const fg_param_desc video_params[] = {
    FG_PARAM_OUTPUT("out", "video.mp4", "The MP4 file to write (H.264 yuv420p, AAC audio)."),
    FG_PARAM_INT("width", "1280", 2, 8192, "px", "Frame width; must be even (yuv420p)."),
    FG_PARAM_INT("height", "720", 2, 8192, "px", "Frame height; must be even (yuv420p)."),
    FG_CAMERA_PARAMS,
    FG_PARAM_INT("crf", "18", 0, 51, NULL, "x264 constant rate factor: lower is better quality and bigger files."),
    FG_PARAM_ENUM("preset", "medium", presets, "x264 speed/size trade-off."),
    FG_PARAM_FLOAT("fps", "30", 24, 100, "Hz",
                   "Frame rate of the video: 24, 25, 30, 50, 60 or 100. The motion is resampled "
                   "so that every closure and every peak of the mouth's opening still falls on a "
                   "frame."),
};
static const fg_port_desc video_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head mesh."),
    FG_INPUT("motion", FG_TYPE_MOTION, "Vertex-space motion (fg.face.deformer), resampled to `fps`."),
    FG_INPUT_OPTIONAL("audio", FG_TYPE_AUDIO, "Speech audio to mux in as AAC; unconnected: a silent video."),
    FG_INPUT_OPTIONAL(
        "pose", FG_TYPE_TRACK,
        "Rigid head pose per frame (fg.life.head's `pose`: qx qy qz qw tx ty tz), applied after the motion."),
};

/* An exporter's `fps`: one of the rates players and editors expect (0,
 * where allowed: the motion's own rate). */
static int check_export_rate(const fg_params *p, const fg_host *h, int zero_ok) {
    double fps = fg_param(p, "fps")->f;
    if ((zero_ok && fps == 0) || fg_resample_rate_ok(fps)) return FG_OK;
    h->error(h, "params.fps", "must be 24, 25, 30, 50, 60 or 100%s, got %g",
             zero_ok ? " (or 0: the motion's rate)" : "", fps);
    return FG_EINVAL;
}

/* The motion at the exporter's `fps` (0: as it is): *use points at `in` or
 * at r's resampled copy. */
static int export_motion(const fg_host *h, const fg_mesh *mesh, const fg_motion *in, double fps, fg_resampled *r,
                         const fg_motion **use) {
    memset(r, 0, sizeof *r);
    *use = in;
    if (!in || fps == 0 || fps == in->fps) return FG_OK;
    float *opening = fg_resample_mouth_opening(mesh, in);
    int rc = fg_resample_motion(in, opening, fps, r);
    free(opening);
    if (rc != FG_OK) {
        h->error(h, NULL, "out of memory resampling %zu frames to %g fps", in->frames, fps);
        return rc;
    }
    h->log(h, FG_LOG_DEBUG,
           "%zu frames at %g fps -> %zu at %g fps; %zu mouth extrema kept on "
           "frames, %zu without a free frame",
           in->frames, in->fps, r->motion.frames, fps, r->kept, r->lost);
    *use = &r->motion;
    return FG_OK;
}

static int video_validate(const fg_params *p, const fg_host *h) {
    if (fg_param(p, "width")->i % 2) {
        h->error(h, "params.width", "must be even for yuv420p video, got %lld", (long long)fg_param(p, "width")->i);
        return FG_EINVAL;
    }
    if (fg_param(p, "height")->i % 2) {
        h->error(h, "params.height", "must be even for yuv420p video, got %lld", (long long)fg_param(p, "height")->i);
        return FG_EINVAL;
    }
    if (!ends_with(fg_param(p, "out")->s, ".mp4")) {
        h->error(h, "params.out", "must end in .mp4, got \"%s\"", fg_param(p, "out")->s);
        return FG_EINVAL;
    }
    return check_export_rate(p, h, 0);
}

typedef struct video_ctx {
    fg_raster *r;
    const fg_mesh *mesh;
    const fg_motion *motion;
    fg_camera cam;
    float *pos;
    const fg_host *h;
    const fg_track *pose; /* or NULL */
    fg_pose_channels pose_ch;
} video_ctx;

static int video_frame(void *c, size_t f, uint8_t *rgb, char *err, size_t n) {
    video_ctx *v = c;
    if (fg_raster_eval_motion(v->motion, v->mesh->positions, v->mesh->vertex_count, f, v->pos, err, n) != FG_OK)
        return -1;
    if (v->pose) fg_pose_apply_at(v->pose, &v->pose_ch, (double)f / v->motion->fps, v->pos, v->mesh->vertex_count);
    if (fg_raster_draw(v->r, v->pos, &v->cam, rgb) != FG_OK) {
        snprintf(err, n, "frame %zu: %s", f, fg_raster_error(v->r));
        return -1;
    }
    return 0;
}

static int video_progress(void *c, double x) {
    const fg_host *h = c;
    return h->progress(h, x);
}

/* Check the motion fits the mesh before anything is started. */
static int check_vertex_motion(const fg_host *h, const fg_mesh *mesh, const fg_motion *m) {
    if (m->space != FG_SPACE_VERTICES) {
        h->error(h, NULL,
                 "input 'motion' is in marker space; connect a vertex-space motion "
                 "(fg.face.deformer's 'motion')");
        return FG_EINVAL;
    }
    if (m->dim != 3 * mesh->vertex_count) {
        h->error(h, NULL,
                 "input 'motion' has dimension %zu, but the mesh has %zu vertices "
                 "(expected %zu)",
                 m->dim, mesh->vertex_count, 3 * mesh->vertex_count);
        return FG_EINVAL;
    }
    if (m->frames == 0) {
        h->error(h, NULL, "input 'motion' has no frames (zero-length clip)");
        return FG_EINVAL;
    }
    if (!(m->fps > 0)) {
        h->error(h, NULL, "input 'motion' has a bad frame rate %g", m->fps);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int video_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    (void)out;
    if (expect(h, in[0], FG_TYPE_MESH, "mesh") || expect(h, in[1], FG_TYPE_MOTION, "motion")) return FG_EINVAL;
    if (in[2] && expect(h, in[2], FG_TYPE_AUDIO, "audio")) return FG_EINVAL;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_motion *motion = (const fg_motion *)in[1];
    const fg_audio *audio = (const fg_audio *)in[2];
    const char *path = fg_param(p, "out")->s;
    int rc = check_vertex_motion(h, mesh, motion);
    if (rc) return rc;
    char err[FG_RASTER_ERR_LEN + 256];
    const fg_track *pose = (const fg_track *)in[3];
    fg_pose_channels pose_ch = {{0}};
    if (pose && fg_pose_check(pose, motion->fps, &pose_ch, err, sizeof err)) { /* the rates before resampling */
        h->error(h, NULL, "%s", err);
        return FG_EINVAL;
    }
    fg_resampled rs;
    if ((rc = export_motion(h, mesh, motion, fg_param(p, "fps")->f, &rs, &motion))) return rc;

    int w = (int)fg_param(p, "width")->i, ht = (int)fg_param(p, "height")->i;
    video_ctx v = {.mesh = mesh, .motion = motion, .h = h, .pose = pose, .pose_ch = pose_ch};
    uint8_t *probe = NULL;
    v.r = fg_raster_create(w, ht, NULL, err, sizeof err);
    if (!v.r) {
        h->error(h, NULL, "%s", err);
        return FG_EINVAL;
    }
    v.pos = malloc(mesh->vertex_count * 3 * sizeof *v.pos);
    probe = malloc((size_t)w * (size_t)ht * 3);
    if (!v.pos || !probe) {
        h->error(h, NULL, "out of memory");
        rc = FG_ENOMEM;
        goto done;
    }
    if (fg_raster_set_mesh(v.r, mesh) != FG_OK) {
        h->error(h, NULL, "input 'mesh': %s", fg_raster_error(v.r));
        rc = FG_EINVAL;
        goto done;
    }
    fg_render_read_camera(p, &v.cam);
    float dist = v.cam.distance;
    fg_raster_frame_camera(v.r, &v.cam); /* target at the head's centre */
    if (dist > 0) v.cam.distance = dist;
    else fg_render_frame_face(mesh, w, ht, &v.cam); /* by default the face fills the frame */
    /* Frame 0 first: a camera inside the head or a broken motion fails
     * here, before ffmpeg is started or any file is opened. */
    if (video_frame(&v, 0, probe, err, sizeof err) != 0) {
        h->error(h, "params", "%s (camera yaw %g, pitch %g, distance %g)", err, v.cam.yaw_deg, v.cam.pitch_deg,
                 v.cam.distance);
        rc = FG_EINVAL;
        goto done;
    }
    fg_video_opts o = {.width = w,
                       .height = ht,
                       .fps = motion->fps,
                       .frames = motion->frames,
                       .crf = (int)fg_param(p, "crf")->i,
                       .preset = fg_param(p, "preset")->s};
    if (audio && audio->count > 0) {
        o.audio = audio->samples;
        o.audio_count = audio->count;
        o.audio_rate = audio->sample_rate;
    }
    int fd = output_fd(h, path);
    if (fd < 0) {
        rc = FG_EIO;
        goto done;
    }
    int vr = fg_video_encode_fd(fd, path, &o, video_frame, &v, video_progress, (void *)h, err, sizeof err);
    if (vr != FG_VIDEO_OK) {
        close(fd);
        h->error(h, NULL, "%s", err);
        h->output_abort(h, path);
        rc = vr == FG_VIDEO_ECANCELED ? FG_ECANCELED : vr == FG_VIDEO_EFRAME ? FG_EINVAL : FG_EIO;
        goto done;
    }
    rc = output_close(h, path, fd);
    if (rc == FG_OK) rc = h->output_commit(h, path);
done:
    fg_raster_destroy(v.r);
    free(v.pos);
    free(probe);
    fg_resampled_free(&rs);
    return rc;
}

static const fg_node_desc video_node =
    FG_NODE("fg.export.video", 1, 0, "MP4 export", "output",
            "Renders every frame of the motion with the software renderer and encodes an "
            "MP4 (H.264 + AAC) with the ffmpeg program, which must be on PATH; without it "
            "the node fails with an error naming ffmpeg (the graph's other outputs are "
            "unaffected).",
            FG_NODE_PARAMS(video_params), FG_NODE_INPUTS(video_inputs), .validate = video_validate,
            .create = stateless_create, .process = video_process, .destroy = stateless_destroy);

/* ====================================================================== */
/* fg.export.gltf/1                                                        */

static const char *const gltf_units[] = {"metres", "model", NULL};
static const char *const gltf_rigs[] = {"embedded", "shared", NULL};
static const fg_param_desc gltf_params[] = {
    FG_PARAM_OUTPUT("out", "face.glb", "The file to write: .glb (binary) or .gltf (JSON with the data embedded)."),
    FG_PARAM_ENUM("units", "metres", gltf_units,
                  "metres: the node is scaled so the head has its real size in viewers (glTF's "
                  "unit is the metre); model: no scale. Vertex data is in model units either way."),
    FG_PARAM_FLOAT("fps", "0", 0, 100, "Hz",
                   "Keyframe rate of the animation: 24, 25, 30, 50, 60 or 100, the motion resampled "
                   "so that every closure and every peak of the mouth's opening still falls on a "
                   "key; 0: the motion's own rate."),
    FG_PARAM_ENUM("rig", "embedded", gltf_rigs,
                  "embedded: one self-contained file. shared: `out` (a .gltf) holds the animation "
                  "and reads the mesh and its morph targets from rig-<hash>.bin in the run's shared "
                  "folder (a batch's OUT/shared, else the output folder), which every line "
                  "animating the same head and shapes shares; each shape is then <name>+ and "
                  "<name>-, scaled alike for every line (weight 1 moves its farthest vertex by a "
                  "tenth of the head's size)."),
};
static const fg_port_desc gltf_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head mesh."),
    FG_INPUT_OPTIONAL("motion", FG_TYPE_MOTION,
                      "Vertex-space motion; each shape becomes up to two morph targets, <name>+ and "
                      "<name>- (its positive and negative part, scaled so every weight is in [0, 1]) - "
                      "or one, <name>, when its weights already lie in [0, 1] - with normal deltas; "
                      "the weights are the animation. Unconnected: a still mesh."),
    FG_INPUT_OPTIONAL("pose", FG_TYPE_TRACK,
                      "Rigid head pose per frame (qx qy qz qw tx ty tz): the node's rotation and "
                      "translation animation, the same transform the renderer applies."),
};

static int gltf_validate(const fg_params *p, const fg_host *h) {
    const char *out = fg_param(p, "out")->s;
    if (!ends_with(out, ".glb") && !ends_with(out, ".gltf")) {
        h->error(h, "params.out", "must end in .glb or .gltf, got \"%s\"", out);
        return FG_EINVAL;
    }
    if (fg_param(p, "rig")->i == 1 && !ends_with(out, ".gltf")) {
        h->error(h, "params.out", "a shared rig is read by a .gltf (a .glb cannot refer to it), got \"%s\"", out);
        return FG_EINVAL;
    }
    if (fg_param(p, "rig")->i == 1 && !FG_HOST_HAS(h, shared_file)) {
        h->error(h, "params.rig", "a shared rig needs a facegraph host of ABI 1.6");
        return FG_EINVAL;
    }
    return check_export_rate(p, h, 1);
}

/* The rig's bytes as the run's shared file; uri: where the .gltf at
 * `beside` finds it. */
typedef struct shared_rig {
    const fg_host *h;
    const char *beside;
} shared_rig;

static int put_shared_rig(void *user, const fg_gltf_piece *pieces, size_t count, char *uri, size_t uri_size, char *err,
                          size_t err_size) {
    const shared_rig *r = user;
    fg_file_part *parts = malloc((count ? count : 1) * sizeof *parts);
    for (size_t i = 0; parts && i < count; i++) parts[i] = (fg_file_part){pieces[i].data, pieces[i].size};
    const int rc = parts ? r->h->shared_file(r->h, "rig.bin", parts, count, r->beside, uri, uri_size) : FG_ENOMEM;
    free(parts);
    if (rc == FG_OK) return 0;
    snprintf(err, err_size, "the shared rig could not be written%s", rc == FG_ENOMEM ? ": out of memory" : "");
    return -1;
}

/* A glTF writer's sink: the file to the host, written as an output. */
typedef struct host_output {
    const fg_host *h;
    const char *path;
    int refused; /* output_write failed, and has set the node's error */
} host_output;

static int put_output(void *user, const fg_gltf_piece *pieces, size_t count, char *err, size_t err_size) {
    host_output *t = user;
    fg_file_part *parts = malloc((count ? count : 1) * sizeof *parts);
    if (!parts) return snprintf(err, err_size, "out of memory"), -1;
    for (size_t i = 0; i < count; i++) parts[i] = (fg_file_part){pieces[i].data, pieces[i].size};
    const int rc = t->h->output_write(t->h, t->path, parts, count);
    free(parts);
    t->refused = rc != FG_OK;
    if (rc != FG_OK) snprintf(err, err_size, "the host could not write it");
    return rc == FG_OK ? 0 : -1;
}

static int gltf_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)out;
    if (expect(h, in[0], FG_TYPE_MESH, "mesh")) return FG_EINVAL;
    if (in[1] && expect(h, in[1], FG_TYPE_MOTION, "motion")) return FG_EINVAL;
    const fg_mesh *mesh = (const fg_mesh *)in[0];
    const fg_motion *motion = (const fg_motion *)in[1];
    if (motion && check_vertex_motion(h, mesh, motion)) return FG_EINVAL;
    const fg_track *pose = (const fg_track *)in[2];
    if (pose && motion) { /* the rates before resampling; the export samples the pose at its own frames */
        char perr[256];
        fg_pose_channels ch;
        if (fg_pose_check(pose, motion->fps, &ch, perr, sizeof perr)) {
            h->error(h, NULL, "%s", perr);
            return FG_EINVAL;
        }
    }
    fg_resampled rs;
    int rc = export_motion(h, mesh, motion, fg_param(p, "fps")->f, &rs, &motion);
    if (rc != FG_OK) return rc;
    const char *path = fg_param(p, "out")->s;
    const int rig = fg_param(p, "rig")->i == 1;
    shared_rig shared = {h, path};
    double peak = 0;
    fg_gltf_export_opts o = {.binary = ends_with(path, ".glb"),
                             .metres = fg_param(p, "units")->i == 0,
                             .pose = pose,
                             .rig = rig ? put_shared_rig : NULL,
                             .rig_user = &shared,
                             .peak = &peak};
    /* Handed to the host whole when it takes the bytes (it sees them as
     * they go), else written to the output's temporary file. */
    const int in_memory = FG_HOST_HAS(h, output_write);
    const int fd = in_memory ? -1 : output_fd(h, path);
    if (!in_memory && fd < 0) {
        fg_resampled_free(&rs);
        return FG_EIO;
    }
    char err[768];
    host_output target = {h, path, 0};
    rc = in_memory ? fg_gltf_export_to(mesh, motion, put_output, &target, path, &o, err, sizeof err)
                   : fg_gltf_export_fd(mesh, motion, fd, path, &o, err, sizeof err);
    if (rc != FG_OK) {
        const char *msg = strncmp(err, path, strlen(path)) == 0 ? err + strlen(path) + 2 : err;
        if (!target.refused) h->error(h, NULL, "%s: %s", path, msg); /* else the host said why */
        if (!in_memory) {
            close(fd);
            h->output_abort(h, path);
        }
    } else if (in_memory || (rc = output_close(h, path, fd)) == FG_OK) {
        h->log(h, FG_LOG_INFO, "%s: %zu vertices, %zu morph targets, %zu frames at %g fps", path, mesh->vertex_count,
               fg_gltf_export_target_count(motion, rig), motion ? motion->frames : 0, motion ? motion->fps : 0);
        if (rig && peak > 1)
            h->log(h, FG_LOG_WARN,
                   "%s: a target's weight reaches %.3g, beyond the rig's reach: the file is exact to %.2g of the "
                   "head's size, not 1e-4",
                   path, peak, 1e-4 * peak);
        if (!in_memory) rc = h->output_commit(h, path);
    }
    fg_resampled_free(&rs);
    return rc;
}

static const fg_node_desc gltf_node =
    FG_NODE("fg.export.gltf", 1, 0, "glTF export", "output",
            "Writes the head as glTF 2.0 with one morph target per motion shape and an "
            "animation of the target weights (LINEAR, one key per frame) that reproduces "
            "facegraph's frames exactly in any viewer.",
            FG_NODE_PARAMS(gltf_params), FG_NODE_INPUTS(gltf_inputs), .validate = gltf_validate,
            .create = stateless_create, .process = gltf_process, .destroy = stateless_destroy);

/* ====================================================================== */
/* fg.export.cues/1                                                        */

#define CUES_REGIONS 4
static const fg_param_desc cues_params[] = {
    FG_PARAM_OUTPUT("out", "cues",
                    "Path prefix: writes <out>.tsv, <out>.json (Rhubarb Lip Sync mouth cues) and "
                    "<out>.csv (per frame)."),
    FG_PARAM_STRING("formats", "tsv,json,csv", "Comma-separated subset of tsv, json, csv."),
    FG_PARAM_STRING("regions", "",
                    "Labels of the intensity_1..4 inputs, comma-separated region:emotion pairs in "
                    "input order, e.g. \"upper:angry,lower_left:happy\"; they name the CSV columns "
                    "<region>.emotion and <region>.intensity (an unlabelled input: intensity_N)."),
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz",
                   "CSV frame rate when no alpha track is connected (otherwise the "
                   "track's own rate and frames are used)."),
    FG_PARAM_STRING("sound_file", "", "Written as metadata.soundFile in the JSON cues."),
};
static const fg_port_desc cues_inputs[] = {
    FG_INPUT("phonemes", FG_TYPE_PHONEMES, "Timed phonemes."),
    FG_INPUT_OPTIONAL("alpha", FG_TYPE_TRACK,
                      "The viseme parameter track (fg.viseme.spline's 'alpha'), one CSV column per "
                      "channel."),
    FG_INPUT_OPTIONAL("intensity_1", FG_TYPE_TRACK,
                      "Intensity of the first region in 'regions' (e.g. fg.intensity.curve's 'curve')."),
    FG_INPUT_OPTIONAL("intensity_2", FG_TYPE_TRACK, "Second region."),
    FG_INPUT_OPTIONAL("intensity_3", FG_TYPE_TRACK, "Third region."),
    FG_INPUT_OPTIONAL("intensity_4", FG_TYPE_TRACK, "Fourth region."),
};

typedef struct cues_labels {
    size_t n;
    char region[CUES_REGIONS][64], emotion[CUES_REGIONS][64];
    int tsv, json, csv;
} cues_labels;

static int ident_ok(const char *s) {
    if (!*s) return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || *s == '_')) return 0;
    return 1;
}

/* Parse "formats" and "regions"; reports errors with their json path. */
static int cues_parse(const fg_params *p, cues_labels *L, const fg_host *h) {
    memset(L, 0, sizeof *L);
    char buf[256];
    snprintf(buf, sizeof buf, "%s", fg_param(p, "formats")->s);
    for (char *save = NULL, *t = strtok_r(buf, ", ", &save); t; t = strtok_r(NULL, ", ", &save)) {
        if (!strcmp(t, "tsv")) L->tsv = 1;
        else if (!strcmp(t, "json")) L->json = 1;
        else if (!strcmp(t, "csv")) L->csv = 1;
        else {
            h->error(h, "params.formats", "unknown format \"%s\" (expected tsv, json or csv)", t);
            return FG_EINVAL;
        }
    }
    if (!L->tsv && !L->json && !L->csv) {
        h->error(h, "params.formats", "names no format (expected e.g. \"tsv,json,csv\")");
        return FG_EINVAL;
    }
    const char *r = fg_param(p, "regions")->s;
    if (strlen(r) >= sizeof buf) {
        h->error(h, "params.regions", "is too long");
        return FG_EINVAL;
    }
    snprintf(buf, sizeof buf, "%s", r);
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        while (*t == ' ') t++;
        if (L->n == CUES_REGIONS) {
            h->error(h, "params.regions", "names more than %d regions", CUES_REGIONS);
            return FG_EINVAL;
        }
        char *colon = strchr(t, ':');
        if (colon) *colon = 0;
        const char *emo = colon ? colon + 1 : "";
        if (!ident_ok(t) || strlen(t) >= 64 || (colon && (!ident_ok(emo) || strlen(emo) >= 64))) {
            h->error(h, "params.regions",
                     "entry %zu: expected region or region:emotion in "
                     "[a-z0-9_], got \"%s%s%s\"",
                     L->n + 1, t, colon ? ":" : "", emo);
            return FG_EINVAL;
        }
        snprintf(L->region[L->n], 64, "%s", t);
        snprintf(L->emotion[L->n], 64, "%s", emo);
        L->n++;
    }
    return FG_OK;
}

static int cues_validate(const fg_params *p, const fg_host *h) {
    cues_labels L;
    return cues_parse(p, &L, h);
}

typedef enum { CUE_TSV, CUE_JSON, CUE_CSV } cue_kind;

static int cues_write(const fg_host *h, const char *prefix, cue_kind kind, const fg_phonemes *ph, const fg_cue *cues,
                      size_t n, const fg_params *p, const fg_track *alpha, const fg_cues_column *cols, size_t ncols) {
    static const char *ext[] = {".tsv", ".json", ".csv"};
    char path[4096];
    if ((size_t)snprintf(path, sizeof path, "%s%s", prefix, ext[kind]) >= sizeof path) {
        h->error(h, "params.out", "path too long");
        return FG_EINVAL;
    }
    /* In memory when the host takes the bytes (it sees them as they go),
     * else straight into the output's temporary file. */
    const int in_memory = FG_HOST_HAS(h, output_write);
    char *text = NULL;
    size_t size = 0;
    int fd = in_memory ? -1 : output_fd(h, path);
    if (!in_memory && fd < 0) return FG_EIO;
    FILE *f = in_memory ? open_memstream(&text, &size) : fdopen(fd, "w");
    if (!f) {
        if (fd >= 0) close(fd);
        h->error(h, NULL, "%s: cannot create the file: %s", path, strerror(errno));
        if (!in_memory) h->output_abort(h, path);
        return FG_EIO;
    }
    errno = 0; /* a failed write leaves its errno for the message */
    int rc = kind == CUE_TSV    ? fg_cues_write_tsv(f, cues, n)
             : kind == CUE_JSON ? fg_cues_write_json(f, cues, n, ph->duration, fg_param(p, "sound_file")->s)
                                : fg_cues_write_csv(f, ph, cues, n, alpha, fg_param(p, "fps")->f, cols, ncols);
    if (fclose(f) != 0) rc = -1;
    if (rc != 0) {
        h->error(h, NULL, "%s: write error%s%s", path, errno ? ": " : "", errno ? strerror(errno) : "");
        if (!in_memory) h->output_abort(h, path);
        free(text);
        return FG_EIO;
    }
    if (!in_memory) return h->output_commit(h, path);
    rc = h->output_write(h, path, &(fg_file_part){text, size}, 1);
    free(text);
    return rc;
}

static int cues_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)out;
    if (expect(h, in[0], FG_TYPE_PHONEMES, "phonemes")) return FG_EINVAL;
    const fg_phonemes *ph = (const fg_phonemes *)in[0];
    const fg_track *alpha = (const fg_track *)in[1];
    if (alpha) {
        if (expect(h, in[1], FG_TYPE_TRACK, "alpha")) return FG_EINVAL;
        if (!(alpha->fps > 0) || alpha->frames == 0) {
            h->error(h, NULL, "input 'alpha' is empty (frames %zu, fps %g)", alpha->frames, alpha->fps);
            return FG_EINVAL;
        }
    }
    cues_labels L;
    if (cues_parse(p, &L, h)) return FG_EINVAL;
    fg_cues_column cols[CUES_REGIONS];
    size_t ncols = 0;
    for (size_t i = 0; i < CUES_REGIONS; i++) {
        const fg_track *t = (const fg_track *)in[2 + i];
        char port[16];
        snprintf(port, sizeof port, "intensity_%zu", i + 1);
        if (!t) continue;
        if (expect(h, in[2 + i], FG_TYPE_TRACK, port)) return FG_EINVAL;
        if (i >= L.n) { /* unlabelled: the column is named after the port */
            snprintf(L.region[i], sizeof L.region[i], "%s", port);
            L.emotion[i][0] = 0;
        }
        if (t->frames == 0 || t->channels == 0 || !(t->fps > 0)) {
            h->error(h, NULL, "input '%s' is empty (frames %zu, channels %zu, fps %g)", port, t->frames, t->channels,
                     t->fps);
            return FG_EINVAL;
        }
        cols[ncols++] = (fg_cues_column){t, L.region[i], L.emotion[i][0] ? L.emotion[i] : NULL};
    }
    /* Rhubarb's files use centiseconds; the CSV samples exact cues, so its
     * mouth column agrees with its phoneme column at every frame. */
    fg_cue *cues = NULL, *exact = NULL;
    size_t n = 0, ne = 0;
    char err[256];
    if (fg_cues_build(ph, 0.01, &cues, &n, err, sizeof err) != 0 ||
        fg_cues_build(ph, 0, &exact, &ne, err, sizeof err) != 0) {
        free(cues);
        h->error(h, NULL, "input 'phonemes': %s", err);
        return FG_EINVAL;
    }
    const char *prefix = fg_param(p, "out")->s;
    int rc = FG_OK;
    if (L.tsv) rc = cues_write(h, prefix, CUE_TSV, ph, cues, n, p, alpha, cols, ncols);
    if (!rc && L.json) rc = cues_write(h, prefix, CUE_JSON, ph, cues, n, p, alpha, cols, ncols);
    if (!rc && L.csv) rc = cues_write(h, prefix, CUE_CSV, ph, exact, ne, p, alpha, cols, ncols);
    free(cues);
    free(exact);
    return rc;
}

static const fg_node_desc cues_node =
    FG_NODE("fg.export.cues", 1, 0, "Cue files", "output",
            "Mouth cues in Rhubarb Lip Sync's TSV and JSON formats (shapes A-H and X) from "
            "the phonemes, and a per-frame CSV with the phoneme, mouth shape, viseme "
            "parameters and region intensities.",
            FG_NODE_PARAMS(cues_params), FG_NODE_INPUTS(cues_inputs), .validate = cues_validate,
            .create = stateless_create, .process = cues_process, .destroy = stateless_destroy);

/* ====================================================================== */

static const fg_node_desc *const nodes[] = {&video_node, &wav_node, &gltf_node, &cues_node};
FG_PLUGIN("fg.export", "0.1.0", "File outputs: MP4, WAV, glTF 2.0, mouth cues", nodes, 4, NULL, 0);
