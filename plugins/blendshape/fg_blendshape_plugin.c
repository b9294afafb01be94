/* fg_blendshape — named blendshape output:
 *   fg.blendshape.solve/1  a motion (markers or vertices) → weights in [0, 1]
 *                          on a rig's own morph targets (fg_bsolve)
 *   fg.export.blendshapes/1  those weights as a Live Link Face CSV (ARKit 52)
 *                          and as JSON
 *   fg.export.rig/1        the user's own .glb with the weights added as an
 *                          animation of its morph targets, nothing else changed
 * Every file is written through host->output_open/commit. */
#define _POSIX_C_SOURCE 200809L /* strtok_r */
#include <facegraph/fg_file.h>
#include <facegraph/plugin.h>

#include "fg_arkit.h"
#include "fg_clock.h"
#include "fg_bsolve.h"
#include "fg_gltf.h"
#include "fg_ipa.h"
#include "fg_rig_glb.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>


/* At least one element: a zero-length allocation is still a valid pointer. */
static size_t at_least_1(size_t n) { return n ? n : 1; }

/* ====================================================================== */
/* fg.blendshape.solve/1                                                   */

static const char *const fit_labels[] = {"moved", "all", NULL};
static const fg_param_desc solve_params[] = {
    FG_PARAM_FLOAT("smooth", "0.01", 0, 100, NULL,
                   "Temporal smoothness: the weight of |w(f) - w(f-1)|^2 relative to the basis' mean squared "
                   "shape size.  0 fits every frame on its own."),
    FG_PARAM_ENUM("fit", "moved", fit_labels,
                  "moved: fit only the vertices (markers) the motion moves at all, so parts it knows nothing of "
                  "(the inside of the mouth, teeth, hidden shells) do not hold the rig's shapes back; all: every one."),
};
static const fg_port_desc solve_inputs[] = {
    FG_INPUT("motion", FG_TYPE_MOTION,
             "The motion to fit: in marker space (e.g. fg.face.mixer's) or in the rig's vertex space."),
    FG_INPUT("basis", FG_TYPE_MOTION,
             "The blendshapes, in vertex space (fg.head.gltf's 'targets': the rig's own morph targets)."),
    FG_INPUT_OPTIONAL("mesh", FG_TYPE_MESH,
                      "The rig's head with its marker binding; needed when 'motion' is in marker space."),
};
static const fg_port_desc solve_outputs[] = {
    FG_OUTPUT("weights", FG_TYPE_TRACK,
              "One channel per basis shape, named as the shape, in [0, 1], at the motion's frame rate."),
    FG_OUTPUT("motion", FG_TYPE_MOTION, "The fitted motion: the basis shapes with the solved weights (vertex space)."),
};

/* The basis seen at the markers, in capture millimetres: a marker follows
 * its bound vertex, and a model displacement M maps back as R^T M / s.
 * Lost markers get no rows (zeros), here and in the motion. */
static float *basis_at_markers(const fg_motion *basis, const fg_mesh *mesh, const fg_host *h) {
    size_t J = basis->shape_count, K = mesh->marker_count, D = 3 * K;
    float *b = h->alloc(h, J * D * sizeof *b);
    if (!b) return NULL;
    const float *R = mesh->capture_rotation;
    double s = mesh->capture_scale;
    for (size_t j = 0; j < J; j++)
        for (size_t k = 0; k < K; k++) {
            if (mesh->marker_lost && mesh->marker_lost[k]) continue;
            const float *m = basis->shapes + j * basis->dim + 3 * (size_t)mesh->marker_vertex[k];
            for (int c = 0; c < 3; c++)
                b[j * D + 3 * k + c] = (float)((R[c] * m[0] + R[3 + c] * m[1] + R[6 + c] * m[2]) / s);
        }
    return b;
}

static float *motion_without_lost(const fg_motion *mo, const fg_mesh *mesh, const fg_host *h) {
    size_t K = mesh->marker_count, n = mo->shape_count * mo->dim;
    float *s = h->alloc(h, at_least_1(n) * sizeof *s);
    if (!s) return NULL;
    memcpy(s, mo->shapes, n * sizeof *s);
    for (size_t j = 0; j < mo->shape_count; j++)
        for (size_t k = 0; k < K; k++)
            if (mesh->marker_lost && mesh->marker_lost[k]) memset(s + j * mo->dim + 3 * k, 0, 3 * sizeof *s);
    return s;
}

/* Flags for the numbers of the elements (groups of 3) that some shape of
 * the motion moves; NULL when out of memory. */
static unsigned char *moved_elements(const float *shapes, size_t K, size_t D, const fg_host *h) {
    unsigned char *use = h->alloc(h, at_least_1(D));
    if (!use) return NULL;
    for (size_t k = 0; k < K; k++)
        for (size_t e = 0; e + 2 < D; e += 3)
            if (shapes[k * D + e] != 0 || shapes[k * D + e + 1] != 0 || shapes[k * D + e + 2] != 0)
                use[e] = use[e + 1] = use[e + 2] = 1;
    return use;
}

/* The solved weights as a track and as a motion on the basis. */
static int solve_outputs_fill(const fg_host *h, const fg_motion *basis, const fg_motion *mo, const float *w,
                              fg_buffer **outs) {
    size_t J = basis->shape_count, F = mo->frames;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    fg_motion *m = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!t || !m) return FG_ENOMEM;
    outs[0] = &t->header;
    outs[1] = &m->header;
    t->fps = m->fps = mo->fps;
    t->frames = m->frames = F;
    t->channels = m->shape_count = J;
    m->space = FG_SPACE_VERTICES;
    m->dim = basis->dim;
    t->data = h->buffer_alloc(h, &t->header, at_least_1(F * J) * sizeof(float));
    m->weights = h->buffer_alloc(h, &m->header, at_least_1(F * J) * sizeof(float));
    m->shapes = h->buffer_alloc(h, &m->header, J * basis->dim * sizeof(float));
    const char **tn = h->buffer_alloc(h, &t->header, J * sizeof *tn);
    const char **mn = h->buffer_alloc(h, &m->header, J * sizeof *mn);
    if (!t->data || !m->weights || !m->shapes || !tn || !mn) return FG_ENOMEM;
    memcpy(t->data, w, F * J * sizeof(float));
    memcpy(m->weights, w, F * J * sizeof(float));
    memcpy(m->shapes, basis->shapes, J * basis->dim * sizeof(float));
    for (size_t j = 0; j < J; j++) {
        char fallback[32];
        snprintf(fallback, sizeof fallback, "shape%zu", j);
        const char *name = basis->shape_names && basis->shape_names[j] ? basis->shape_names[j] : fallback;
        tn[j] = h->buffer_strdup(h, &t->header, name);
        mn[j] = h->buffer_strdup(h, &m->header, name);
        if (!tn[j] || !mn[j]) return FG_ENOMEM;
    }
    t->names = tn;
    m->shape_names = mn;
    return FG_OK;
}

static int solve_process(void *inst, const fg_params *prm, const fg_buffer *const *in, fg_buffer **outs,
                         const fg_host *h) {
    (void)inst;
    const fg_motion *mo = (const fg_motion *)in[0], *basis = (const fg_motion *)in[1];
    const fg_mesh *mesh = (const fg_mesh *)in[2];
    if (basis->space != FG_SPACE_VERTICES || basis->shape_count == 0) {
        h->error(h, NULL, "input 'basis': expected vertex-space shapes (a rig's morph targets), got %zu %s shapes",
                 basis->shape_count, basis->space == FG_SPACE_VERTICES ? "vertex" : "marker");
        return FG_EINVAL;
    }
    fg_bsolve_problem p = {.shape_count = basis->shape_count,
                           .dim = basis->dim,
                           .shapes = basis->shapes,
                           .in_count = mo->shape_count,
                           .in_shapes = mo->shapes,
                           .frames = mo->frames,
                           .in_weights = mo->weights,
                           .smooth = fg_param(prm, "smooth")->f};
    float *own_basis = NULL, *own_motion = NULL, *w = NULL;
    unsigned char *use = NULL;
    int rc = FG_EINVAL;
    if (mo->space == FG_SPACE_MARKERS) {
        if (!mesh) {
            h->error(h, NULL,
                     "input 'motion' is in marker space: connect 'mesh' (the rig's head, whose marker "
                     "binding places the markers on the basis' vertices)");
            return FG_EINVAL;
        }
        if (mesh->vertex_count * 3 != basis->dim || mo->dim != 3 * mesh->marker_count) {
            h->error(h, NULL,
                     "input 'mesh' has %zu vertices and %zu markers; 'basis' has %zu vertices and "
                     "'motion' %zu markers: they must be the same head",
                     mesh->vertex_count, mesh->marker_count, basis->dim / 3, mo->dim / 3);
            return FG_EINVAL;
        }
        own_basis = basis_at_markers(basis, mesh, h);
        own_motion = motion_without_lost(mo, mesh, h);
        if (!own_basis || !own_motion) {
            rc = FG_ENOMEM;
            goto done;
        }
        p.shapes = own_basis;
        p.in_shapes = own_motion;
        p.dim = mo->dim;
    } else if (mo->dim != basis->dim) {
        h->error(h, NULL, "input 'motion' moves %zu vertices, 'basis' %zu: they must be the same mesh", mo->dim / 3,
                 basis->dim / 3);
        return FG_EINVAL;
    }
    if (fg_param(prm, "fit")->i == 0) {
        if (!(use = moved_elements(p.in_shapes, p.in_count, p.dim, h))) {
            rc = FG_ENOMEM;
            goto done;
        }
        p.use = use;
    }
    w = h->alloc(h, at_least_1(mo->frames * p.shape_count) * sizeof *w);
    if (!w) {
        rc = FG_ENOMEM;
        goto done;
    }
    char err[256];
    fg_bsolve_stats st;
    double t0 = 1e3 * fg_clock_mono();
    if (fg_bsolve(&p, w, &st, err, sizeof err)) {
        h->error(h, NULL, "%s", err);
        goto done;
    }
    const char *unit = mo->space == FG_SPACE_MARKERS ? "mm" : "model units";
    h->log(h, FG_LOG_INFO,
           "%zu frames onto %zu shapes in %.1f ms: residual rms %.4g %s of motion rms %.4g (%.1f%%), worst frame "
           "%zu (%.4g)%s",
           mo->frames, p.shape_count, 1e3 * fg_clock_mono() - t0, st.rms_residual, unit, st.rms_motion,
           st.rms_motion > 0 ? 100 * st.rms_residual / st.rms_motion : 0.0, st.max_residual_frame, st.max_residual,
           st.unconverged ? " (some frames hit the step limit)" : "");
    rc = solve_outputs_fill(h, basis, mo, w, outs);
done:
    h->free(h, own_basis);
    h->free(h, own_motion);
    h->free(h, use);
    h->free(h, w);
    return rc;
}

static const fg_node_desc solve_node =
    FG_NODE("fg.blendshape.solve", 1, 0, "Blendshape solve", "face",
            "Fits a motion with a rig's own blendshapes, frame by frame: bounded least squares (weights in "
            "[0, 1]) with a small temporal smoothness term.",
            FG_NODE_PARAMS(solve_params), FG_NODE_INPUTS(solve_inputs), FG_NODE_OUTPUTS(solve_outputs),
            .process = solve_process);

/* ====================================================================== */
/* Output files                                                            */

/* Write `size` bytes to the output `path` and commit it; FG_OK or an error
 * already reported (the output aborted). */
static int write_output(const fg_host *h, const char *path, const void *data, size_t size) {
    int fd = FG_HOST_HAS(h, output_open) ? h->output_open(h, path) : -1;
    if (fd < 0) {
        if (!FG_HOST_HAS(h, output_open)) h->error(h, NULL, "%s: the host cannot open outputs (ABI < 1.2)", path);
        return FG_EIO;
    }
    const unsigned char *p = data;
    size_t done = 0;
    while (done < size) {
        ssize_t k = write(fd, p + done, size - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) {
            h->error(h, NULL, "%s: write error: %s", path, k < 0 ? strerror(errno) : "nothing written");
            close(fd);
            h->output_abort(h, path);
            return FG_EIO;
        }
        done += (size_t)k;
    }
    if (close(fd) != 0) {
        h->error(h, NULL, "%s: write error: %s", path, strerror(errno));
        h->output_abort(h, path);
        return FG_EIO;
    }
    return h->output_commit(h, path);
}

/* A growing text. */
typedef struct text {
    char *s;
    size_t len, cap;
    int failed;
} text;

static void addf(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void addf(text *t, const char *fmt, ...) {
    if (t->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->failed = 1;
            return;
        }
        if (t->s && t->len + (size_t)n < t->cap) {
            t->len += (size_t)n;
            return;
        }
        size_t cap = t->cap ? t->cap * 2 : 4096;
        while (cap < t->len + (size_t)n + 1) cap *= 2;
        char *s = realloc(t->s, cap);
        if (!s) {
            t->failed = 1;
            return;
        }
        t->s = s;
        t->cap = cap;
    }
}

/* A JSON string literal of `s` (names are plain, but escape anyway). */
static void add_json_string(text *t, const char *s) {
    addf(t, "\"");
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') addf(t, "\\%c", c);
        else if (c < 0x20) addf(t, "\\u%04x", c);
        else addf(t, "%c", c);
    }
    addf(t, "\"");
}

/* The ARKit names in Live Link Face's CSV header ("EyeBlinkLeft"). */
static void add_capitalised(text *t, const char *s) {
    addf(t, "%c%s", s[0] >= 'a' && s[0] <= 'z' ? s[0] - 'a' + 'A' : s[0], s + 1);
}

/* Live Link Face CSV: Timecode (HH:MM:SS:FF.mmm), BlendShapeCount (61),
 * the 52 ARKit weights, then head and eye rotations (0: not tracked). */
static void livelink_csv(text *t, const float *arkit, size_t frames, double fps) {
    static const char *const extra[] = {"HeadYaw",     "HeadPitch",   "HeadRoll",      "LeftEyeYaw",  "LeftEyePitch",
                                        "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};
    addf(t, "Timecode,BlendShapeCount");
    for (int i = 0; i < FG_ARKIT_COUNT; i++) {
        addf(t, ",");
        add_capitalised(t, fg_arkit_names[i]);
    }
    for (size_t i = 0; i < sizeof extra / sizeof extra[0]; i++) addf(t, ",%s", extra[i]);
    addf(t, "\n");
    for (size_t f = 0; f < frames; f++) {
        double sec = (double)f / fps;
        long whole = (long)floor(sec);
        double frac_frames = (sec - (double)whole) * fps;
        long fr = (long)floor(frac_frames + 1e-9);
        double sub = frac_frames - (double)fr;
        if (sub < 0) sub = 0;
        addf(t, "%02ld:%02ld:%02ld:%02ld.%03ld,%d", whole / 3600, whole / 60 % 60, whole % 60, fr,
             (long)floor(sub * 1000), FG_ARKIT_COUNT + 9);
        for (int i = 0; i < FG_ARKIT_COUNT; i++) addf(t, ",%.6g", (double)arkit[f * FG_ARKIT_COUNT + i]);
        for (size_t i = 0; i < sizeof extra / sizeof extra[0]; i++) addf(t, ",0");
        addf(t, "\n");
    }
}

/* One viseme over [start, end). */
typedef struct vis_seg {
    double start, end;
    int viseme;
} vis_seg;

/* The phonemes as viseme segments: a diphthong's two visemes share it, an
 * /h/ takes the viseme of what follows (the mouth already shapes it), a
 * pause is sil.  Returns the count (at most 2 per phoneme). */
static size_t viseme_segments(const fg_phonemes *ph, vis_seg *seg) {
    size_t n = 0;
    for (size_t i = 0; i < ph->count; i++) {
        const fg_phoneme *p = &ph->items[i];
        fg_ipa_info info;
        fg_ipa_classify(p->symbol ? p->symbol : "", &info);
        if (info.cls == FG_PH_DIPHTHONG) {
            double mid = 0.5 * (p->start + p->end);
            seg[n++] = (vis_seg){p->start, mid, info.viseme[0]};
            seg[n++] = (vis_seg){mid, p->end, info.viseme[1]};
        } else {
            seg[n++] = (vis_seg){p->start, p->end, info.viseme[0]};
        }
    }
    for (size_t k = n; k-- > 0;)
        if (seg[k].viseme < 0) seg[k].viseme = k + 1 < n ? seg[k + 1].viseme : FG_VIS_SIL;
    return n;
}

/* Oculus 15 weights at time t: the segment's viseme, cross-faded with its
 * neighbour over 30 ms (at most half the segment) on each side of a
 * boundary, so the weights sum to 1 and change smoothly. */
static void visemes_at(const vis_seg *seg, size_t n, double t, float *w) {
    memset(w, 0, FG_VIS_COUNT * sizeof *w);
    if (!n) {
        w[FG_VIS_SIL] = 1;
        return;
    }
    size_t k = 0;
    while (k + 1 < n && t >= seg[k].end) k++;
    double r = fmin(0.03, 0.5 * (seg[k].end - seg[k].start));
    double own = 1;
    int other = -1;
    if (r > 0 && k > 0 && t < seg[k].start + r) {
        own = 0.5 + 0.5 * fmax(0, t - seg[k].start) / r;
        other = seg[k - 1].viseme;
    } else if (r > 0 && k + 1 < n && t > seg[k].end - r) {
        own = 0.5 + 0.5 * fmax(0, seg[k].end - t) / r;
        other = seg[k + 1].viseme;
    }
    w[seg[k].viseme] += (float)own;
    if (other >= 0) w[other] += (float)(1 - own);
}

static void oculus_csv(text *t, const vis_seg *seg, size_t n, size_t frames, double fps) {
    addf(t, "Time");
    for (int v = 0; v < FG_VIS_COUNT; v++) addf(t, ",%s", fg_viseme_name(v));
    addf(t, "\n");
    for (size_t f = 0; f < frames; f++) {
        float w[FG_VIS_COUNT];
        visemes_at(seg, n, (double)f / fps, w);
        addf(t, "%.6f", (double)f / fps);
        for (int v = 0; v < FG_VIS_COUNT; v++) addf(t, ",%.6g", (double)w[v]);
        addf(t, "\n");
    }
}

static void oculus_json(text *t, const vis_seg *seg, size_t n, size_t frames, double fps) {
    addf(t, ",\n \"oculus15\": {\"shapes\": [");
    for (int v = 0; v < FG_VIS_COUNT; v++) addf(t, "%s\"%s\"", v ? ", " : "", fg_viseme_name(v));
    addf(t, "],\n  \"weights\": [");
    for (size_t f = 0; f < frames; f++) {
        float w[FG_VIS_COUNT];
        visemes_at(seg, n, (double)f / fps, w);
        addf(t, "%s\n   [", f ? "," : "");
        for (int v = 0; v < FG_VIS_COUNT; v++) addf(t, "%s%.6g", v ? ", " : "", (double)w[v]);
        addf(t, "]");
    }
    addf(t, "]}");
}

/* JSON: the rig's own curves and the ARKit 52 ones, one array per frame. */
static void weights_json(text *t, const fg_track *w, const float *arkit, const unsigned char *present,
                         const vis_seg *seg, size_t nseg, int with_visemes) {
    addf(t, "{\"fps\": %.17g, \"frames\": %zu,\n \"shapes\": [", w->fps, w->frames);
    for (size_t j = 0; j < w->channels; j++) {
        if (j) addf(t, ", ");
        add_json_string(t, w->names && w->names[j] ? w->names[j] : "");
    }
    addf(t, "],\n \"weights\": [");
    for (size_t f = 0; f < w->frames; f++) {
        addf(t, "%s\n  [", f ? "," : "");
        for (size_t j = 0; j < w->channels; j++) addf(t, "%s%.6g", j ? ", " : "", (double)w->data[f * w->channels + j]);
        addf(t, "]");
    }
    addf(t, "],\n \"arkit52\": {\"shapes\": [");
    for (int i = 0; i < FG_ARKIT_COUNT; i++) {
        if (i) addf(t, ", ");
        add_json_string(t, fg_arkit_names[i]);
    }
    addf(t, "],\n  \"present\": [");
    for (int i = 0; i < FG_ARKIT_COUNT; i++) addf(t, "%s%s", i ? ", " : "", present[i] ? "true" : "false");
    addf(t, "],\n  \"weights\": [");
    for (size_t f = 0; f < w->frames; f++) {
        addf(t, "%s\n   [", f ? "," : "");
        for (int i = 0; i < FG_ARKIT_COUNT; i++)
            addf(t, "%s%.6g", i ? ", " : "", (double)arkit[f * FG_ARKIT_COUNT + i]);
        addf(t, "]");
    }
    addf(t, "]}");
    if (with_visemes) oculus_json(t, seg, nseg, w->frames, w->fps);
    addf(t, "}\n");
}

/* ====================================================================== */
/* fg.export.blendshapes/1                                                 */

static const fg_param_desc bs_params[] = {
    FG_PARAM_OUTPUT("out", "blendshapes",
                    "Path prefix: writes <out>.csv (Live Link Face layout: ARKit 52) and <out>.json (the rig's curves "
                    "and the ARKit 52 ones; with 'phonemes', <out>_oculus.csv and the Oculus 15 visemes too)."),
    FG_PARAM_STRING("formats", "csv,json", "Comma-separated subset of csv, json."),
};
static const fg_port_desc bs_inputs[] = {
    FG_INPUT("weights", FG_TYPE_TRACK, "Blendshape weights named by shape (fg.blendshape.solve's 'weights')."),
    FG_INPUT_OPTIONAL(
        "phonemes", FG_TYPE_PHONEMES,
        "Timed phonemes: adds the Oculus 15 viseme curves (<out>_oculus.csv and \"oculus15\" in the JSON)."),
};

static int parse_formats(const fg_params *p, int *csv, int *json, const fg_host *h) {
    char buf[64];
    *csv = *json = 0;
    const char *s = fg_param(p, "formats")->s;
    if (strlen(s) >= sizeof buf) {
        h->error(h, "params.formats", "is too long (expected e.g. \"csv,json\")");
        return FG_EINVAL;
    }
    snprintf(buf, sizeof buf, "%s", s);
    for (char *save = NULL, *t = strtok_r(buf, ", ", &save); t; t = strtok_r(NULL, ", ", &save)) {
        if (!strcmp(t, "csv")) *csv = 1;
        else if (!strcmp(t, "json")) *json = 1;
        else {
            h->error(h, "params.formats", "unknown format \"%s\" (expected csv or json)", t);
            return FG_EINVAL;
        }
    }
    if (!*csv && !*json) {
        h->error(h, "params.formats", "names no format (expected e.g. \"csv,json\")");
        return FG_EINVAL;
    }
    return FG_OK;
}

static int bs_validate(const fg_params *p, const fg_host *h) {
    int csv, json;
    return parse_formats(p, &csv, &json, h);
}

static int write_text(const fg_host *h, const char *prefix, const char *ext, text *t) {
    char path[4096];
    if (t->failed) {
        free(t->s);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    if ((size_t)snprintf(path, sizeof path, "%s%s", prefix, ext) >= sizeof path) {
        free(t->s);
        h->error(h, "params.out", "path too long");
        return FG_EINVAL;
    }
    int rc = write_output(h, path, t->s, t->len);
    free(t->s);
    return rc;
}

static int bs_process(void *inst, const fg_params *prm, const fg_buffer *const *in, fg_buffer **outs,
                      const fg_host *h) {
    (void)inst;
    (void)outs;
    const fg_track *w = (const fg_track *)in[0];
    int csv, json;
    if (parse_formats(prm, &csv, &json, h)) return FG_EINVAL;
    if (!w->frames || !w->channels) {
        h->error(h, NULL, "input 'weights' is empty (%zu frames, %zu channels)", w->frames, w->channels);
        return FG_EINVAL;
    }
    float *arkit = h->alloc(h, w->frames * FG_ARKIT_COUNT * sizeof *arkit);
    if (!arkit) return FG_ENOMEM;
    unsigned char present[FG_ARKIT_COUNT];
    fg_arkit_from_rig(w->data, w->frames, w->channels, w->names, arkit, present);
    int found = 0;
    for (int i = 0; i < FG_ARKIT_COUNT; i++) found += present[i];
    if (!found) h->log(h, FG_LOG_WARN, "no channel of 'weights' has an ARKit name: the ARKit curves are all 0");
    const char *prefix = fg_param(prm, "out")->s;
    int rc = FG_OK;
    const fg_phonemes *ph = (const fg_phonemes *)in[1];
    vis_seg *seg = ph ? h->alloc(h, at_least_1(2 * ph->count) * sizeof *seg) : NULL;
    if (ph && !seg) {
        h->free(h, arkit);
        return FG_ENOMEM;
    }
    size_t nseg = ph ? viseme_segments(ph, seg) : 0;
    if (csv) {
        text t = {0};
        livelink_csv(&t, arkit, w->frames, w->fps);
        rc = write_text(h, prefix, ".csv", &t);
    }
    if (rc == FG_OK && csv && ph) {
        text t = {0};
        oculus_csv(&t, seg, nseg, w->frames, w->fps);
        rc = write_text(h, prefix, "_oculus.csv", &t);
    }
    if (rc == FG_OK && json) {
        text t = {0};
        weights_json(&t, w, arkit, present, seg, nseg, ph != NULL);
        rc = write_text(h, prefix, ".json", &t);
    }
    h->free(h, seg);
    h->free(h, arkit);
    return rc;
}

static const fg_node_desc bs_node =
    FG_NODE("fg.export.blendshapes", 1, 0, "Blendshape curves export", "output",
            "Writes blendshape weight curves: ARKit 52 in the Live Link Face CSV layout, the Oculus 15 lip "
            "visemes from the phonemes, and JSON.",
            FG_NODE_PARAMS(bs_params), FG_NODE_INPUTS(bs_inputs), .validate = bs_validate, .process = bs_process);

/* ====================================================================== */
/* fg.export.rig/1                                                         */

static const fg_param_desc rig_params[] = {
    FG_PARAM_PATH_REQUIRED("file",
                           "The character: a binary glTF (.glb) whose face mesh has morph targets (the same file as "
                           "fg.head.gltf's)."),
    FG_PARAM_STRING("mesh", "",
                    "The face mesh's node or mesh name, as in fg.head.gltf; empty: the first mesh of the scene."),
    FG_PARAM_OUTPUT(
        "out", "character.glb",
        "The .glb to write: the character unchanged, with one animation of its face's morph weights added."),
    FG_PARAM_STRING("animation", "facegraph", "Name of the added animation."),
};
static const fg_port_desc rig_inputs[] = {
    FG_INPUT("weights", FG_TYPE_TRACK,
             "Weights named by the rig's targets (fg.blendshape.solve's 'weights'), or by ARKit names."),
};

static int rig_validate(const fg_params *p, const fg_host *h) {
    const char *f = fg_param(p, "file")->s;
    size_t n = strlen(f);
    if (n < 4 || (strcmp(f + n - 4, ".glb") && strcmp(f + n - 4, ".GLB"))) {
        h->error(h, "params.file",
                 "%s: not a .glb (a .gltf's external files would not travel with the output; "
                 "convert it to .glb first)",
                 f);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* The whole file (regular files only, at most 512 MB), malloc'd. */
static unsigned char *read_bytes(const char *path, size_t *size, char *err, size_t en) {
    const char *why = NULL;
    off_t sz = 0;
    int fd = fg_file_open_read(path, &why, &sz);
    if (fd < 0) {
        snprintf(err, en, "%s: cannot open: %s", path, why);
        return NULL;
    }
    if (sz > (off_t)512 << 20) {
        close(fd);
        snprintf(err, en, "%s: larger than 512 MB", path);
        return NULL;
    }
    unsigned char *b = malloc(sz ? (size_t)sz : 1);
    size_t got = 0;
    while (b && got < (size_t)sz) {
        ssize_t k = read(fd, b + got, (size_t)sz - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
    }
    close(fd);
    if (!b || got != (size_t)sz) {
        free(b);
        snprintf(err, en, "%s: %s", path, b ? "read error (the file changed while read?)" : "out of memory");
        return NULL;
    }
    *size = got;
    return b;
}

/* Rig weights F × J in the rig's target order: each target takes the
 * channel of the same name, else the channel with its ARKit meaning (an
 * unsided ARKit shape drives both halves).  Returns how many targets are
 * driven. */
static size_t map_to_rig(const fg_track *w, const fg_gltf_mesh *gm, float *rig) {
    size_t J = gm->target_count, driven = 0;
    memset(rig, 0, w->frames * J * sizeof *rig);
    for (size_t j = 0; j < J; j++) {
        long src = -1;
        for (size_t c = 0; c < w->channels && src < 0; c++)
            if (w->names && w->names[c] && strcmp(w->names[c], gm->target_names[j]) == 0) src = (long)c;
        int half_t, half_c;
        int a = fg_arkit_index(gm->target_names[j], &half_t);
        for (size_t c = 0; c < w->channels && src < 0 && a >= 0; c++)
            if (w->names && w->names[c] && fg_arkit_index(w->names[c], &half_c) == a && !half_c) src = (long)c;
        if (src < 0) continue;
        driven++;
        for (size_t f = 0; f < w->frames; f++) rig[f * J + j] = w->data[f * w->channels + (size_t)src];
    }
    return driven;
}

static int rig_process(void *inst, const fg_params *prm, const fg_buffer *const *in, fg_buffer **outs,
                       const fg_host *h) {
    (void)inst;
    (void)outs;
    const fg_track *w = (const fg_track *)in[0];
    const char *file = fg_param(prm, "file")->s, *path = fg_param(prm, "out")->s;
    char err[600];
    if (!w->frames) {
        h->error(h, NULL, "input 'weights' has no frames; not writing %s", path);
        return FG_EINVAL;
    }
    fg_gltf_mesh gm;
    int rc = fg_gltf_read_named(file, fg_param(prm, "mesh")->s, &gm, err, sizeof err);
    if (rc) {
        h->error(h, "params.file", "%s", err);
        return rc;
    }
    unsigned char *src = NULL, *glb = NULL;
    float *rig = NULL;
    size_t src_size = 0, glb_size = 0;
    rc = FG_EINVAL;
    if (!gm.target_count || gm.node_index < 0) {
        h->error(h, "params.file", "%s: the face mesh %s", file,
                 gm.node_index < 0 ? "is not placed at any node of the scene" : "has no morph targets");
        goto done;
    }
    if (!(rig = h->alloc(h, w->frames * gm.target_count * sizeof *rig))) {
        rc = FG_ENOMEM;
        goto done;
    }
    size_t driven = map_to_rig(w, &gm, rig);
    if (!driven) {
        h->error(h, NULL, "no channel of 'weights' names one of the %zu morph targets of %s (first: \"%s\")",
                 gm.target_count, file, gm.target_names[0]);
        goto done;
    }
    if (!(src = read_bytes(file, &src_size, err, sizeof err))) {
        h->error(h, "params.file", "%s", err);
        rc = FG_EIO;
        goto done;
    }
    fg_rig_animation an = {gm.node_index, gm.target_count, w->frames, w->fps, rig, fg_param(prm, "animation")->s};
    if (fg_rig_glb_add_animation(src, src_size, &an, &glb, &glb_size, err, sizeof err)) {
        h->error(h, "params.file", "%s: %s", file, err);
        goto done;
    }
    h->log(h, FG_LOG_INFO, "%zu of %zu morph targets of nodes[%d] animated over %zu frames", driven, gm.target_count,
           gm.node_index, w->frames);
    rc = write_output(h, path, glb, glb_size);
done:
    free(src);
    free(glb);
    h->free(h, rig);
    fg_gltf_mesh_free(&gm);
    return rc;
}

static const fg_node_desc rig_node =
    FG_NODE("fg.export.rig", 1, 0, "Character animation export", "output",
            "Writes the user's own character (.glb) back with an animation of its face's morph targets added; "
            "every node, mesh, material, image and skin stays as it was.",
            FG_NODE_PARAMS(rig_params), FG_NODE_INPUTS(rig_inputs), .validate = rig_validate, .process = rig_process);

static const fg_node_desc *const nodes[] = {&solve_node, &bs_node, &rig_node};
FG_PLUGIN("fg.blendshape", "0.1.0", "Blendshape solve onto a rig's own targets; ARKit curves; character export", nodes,
          3, NULL, 0);
