/* fg.deform plugin: fg.face.mixer/1 (regions) and fg.face.deformer/1
 * (marker motion → vertex motion).  The numbers live in fg_mix.c and
 * fg_deform.c; this file is the node glue. */
#include <facegraph/plugin.h>

#include "fg_deform.h"
#include "fg_deform_cache.h"
#include "fg_layout.h"
#include "fg_lipsync.h"
#include "fg_mix.h"
#include "fg_xxh3.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* Motion layers a deformer can take (layer_1 ... layer_N). */
#define FG_DEFORM_MAX_LAYERS 16

typedef struct buf_alloc {
    const fg_host *h;
    fg_buffer *b;
} buf_alloc;

static void *alloc_in_buffer(void *ctx, size_t bytes) {
    buf_alloc *a = ctx;
    return a->h->buffer_alloc(a->h, a->b, bytes ? bytes : 1);
}

static int check_mesh(const fg_mesh *m, const fg_host *h) {
    if (!m->vertex_count || !m->positions || !m->triangle_count || !m->indices) {
        h->error(h, NULL, "input `mesh` has no triangles");
        return FG_EINVAL;
    }
    if (m->marker_count && (!m->marker_pos || !m->marker_vertex)) {
        h->error(h, NULL, "input `mesh` has %zu markers but no marker binding", m->marker_count);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* ====================================================================== */
/* fg.face.mixer/1                                                         */

static const fg_param_desc mixer_params[] = {
    FG_PARAM_LAYOUT("layout", "\"left_right\"",
                    "Region layout: a preset (left_right, upper_lower, left_middle_right, upper_middle_lower, "
                    "left_upperright_lowerright, quadrants) or a split tree {split: x|y, at, joint, a, b} in face "
                    "coordinates (x: subject's right 0 to left 1; y: chin 0 to forehead 1; a is the low side)."),
};

static const fg_port_desc mixer_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION,
              "Marker-space motion: every connected region's shapes, markers outside the region zeroed, "
              "shape_region = region index."),
    FG_OUTPUT("weights", FG_TYPE_FIELD, "Per-vertex region weights (vertices × regions)."),
    FG_OUTPUT("masks", FG_TYPE_FIELD,
              "Per-marker keep flags (markers × regions): 1 where a region's input keeps the marker."),
    FG_OUTPUT("layout", FG_TYPE_LAYOUT, "The parsed layout tree."),
};

static int parse_layout(const fg_params *params, fg_layout_tree *t, const fg_host *h) {
    char path[256], msg[400];
    const fg_param_value *v = fg_param(params, "layout");
    if (fg_layout_parse(v ? v->s : "\"left_right\"", "params.layout", t, path, sizeof path, msg, sizeof msg)) {
        h->error(h, path, "%s", msg);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int mixer_ports(const fg_params *params, fg_port_list *out, const fg_host *h) {
    fg_layout_tree t;
    if (parse_layout(params, &t, h)) return FG_EINVAL;
    size_t R = t.region_count;
    out->inputs = h->alloc(h, (R + 1) * sizeof *out->inputs);
    out->outputs = h->alloc(h, sizeof mixer_outputs);
    if (!out->inputs || !out->outputs) return FG_ENOMEM;
    out->inputs[0] = (fg_port_desc)FG_INPUT("mesh", FG_TYPE_MESH, "The head (face coordinates and marker binding).");
    for (size_t r = 0; r < R; r++) {
        char *id = h->strdup(h, t.region_names[r]);
        if (!id) return FG_ENOMEM;
        out->inputs[r + 1] = (fg_port_desc)FG_INPUT_OPTIONAL(
            id, FG_TYPE_MOTION, "Marker-space expression for this region; unconnected = neutral.");
    }
    out->input_count = R + 1;
    memcpy(out->outputs, mixer_outputs, sizeof mixer_outputs);
    out->output_count = sizeof mixer_outputs / sizeof mixer_outputs[0];
    return FG_OK;
}

static int mixer_create(const fg_params *params, void **instance, const fg_host *h) {
    fg_layout_tree *t = h->alloc(h, sizeof *t);
    if (!t) return FG_ENOMEM;
    if (parse_layout(params, t, h)) {
        h->free(h, t);
        return FG_EINVAL;
    }
    *instance = t;
    return FG_OK;
}

static void mixer_destroy(void *instance, const fg_host *h) { h->free(h, instance); }

static const char *const *region_names(const fg_layout_tree *t, fg_buffer *b, const fg_host *h) {
    const char **names = h->buffer_alloc(h, b, t->region_count * sizeof *names);
    if (!names) return NULL;
    for (size_t r = 0; r < t->region_count; r++)
        if (!(names[r] = h->buffer_strdup(h, b, t->region_names[r]))) return NULL;
    return names;
}

static int mixer_run(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                     const fg_host *h) {
    (void)params;
    const fg_layout_tree *t = instance;
    const fg_mesh *mesh = (const fg_mesh *)inputs[0];
    if (check_mesh(mesh, h)) return FG_EINVAL;
    size_t V = mesh->vertex_count, K = mesh->marker_count, R = t->region_count;
    char err[400];

    fg_field *wf = (fg_field *)h->buffer_new(h, FG_TYPE_FIELD);
    fg_field *mf = (fg_field *)h->buffer_new(h, FG_TYPE_FIELD);
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    fg_layout *lo = (fg_layout *)h->buffer_new(h, FG_TYPE_LAYOUT);
    if (!wf || !mf || !mo || !lo) return FG_ENOMEM;
    outputs[0] = &mo->header;
    outputs[1] = &wf->header;
    outputs[2] = &mf->header;
    outputs[3] = &lo->header;

    wf->domain = FG_FIELD_VERTICES;
    wf->count = V;
    wf->channels = R;
    wf->data = h->buffer_alloc(h, &wf->header, V * R * sizeof(float));
    wf->names = region_names(t, &wf->header, h);
    mf->domain = FG_FIELD_MARKERS;
    mf->count = K;
    mf->channels = R;
    mf->data = h->buffer_alloc(h, &mf->header, (K ? K : 1) * R * sizeof(float));
    mf->names = region_names(t, &mf->header, h);
    if (!wf->data || !wf->names || !mf->data || !mf->names) return FG_ENOMEM;
    if (fg_mix_fields(t, mesh, wf->data, mf->data, err, sizeof err)) {
        h->error(h, NULL, "%s", err);
        return FG_EINVAL;
    }

    const fg_motion *in[FG_LAYOUT_MAX_REGIONS];
    for (size_t r = 0; r < R; r++) in[r] = (const fg_motion *)inputs[r + 1];
    buf_alloc ba = {h, &mo->header};
    int rc = fg_mix_motion(t, mesh, mf->data, in, mo, alloc_in_buffer, &ba, err, sizeof err);
    if (rc) {
        if (rc != FG_ENOMEM) h->error(h, NULL, "%s", err); /* mixer_process names ENOMEM */
        return rc;
    }

    lo->node_count = t->node_count;
    lo->nodes = h->buffer_alloc(h, &lo->header, t->node_count * sizeof *lo->nodes);
    lo->region_count = R;
    lo->region_names = region_names(t, &lo->header, h);
    if (!lo->nodes || !lo->region_names) return FG_ENOMEM;
    memcpy(lo->nodes, t->nodes, t->node_count * sizeof *lo->nodes);
    return FG_OK;
}

/* Every allocation failure above returns FG_ENOMEM without a message: say it
 * once here. */
static int mixer_process(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                         const fg_host *h) {
    int rc = mixer_run(instance, params, inputs, outputs, h);
    if (rc == FG_ENOMEM) h->error(h, NULL, "out of memory");
    return rc;
}

/* ports() parses and checks the layout: no validate(), or its errors would show twice. */
static const fg_node_desc mixer_node =
    FG_NODE("fg.face.mixer", 1, 0, "Region mixer", "face",
            "Splits the face into regions (a layout of splits in face coordinates) and gives each region its "
            "own expression: markers outside a region (weight 0, joints included in the region) get zero "
            "motion in that region's input; per-vertex weights ramp linearly across each joint (paper eq. 4-5).",
            FG_NODE_PARAMS(mixer_params), FG_NODE_OUTPUTS(mixer_outputs), .ports = mixer_ports, .create = mixer_create,
            .process = mixer_process, .destroy = mixer_destroy);

/* ====================================================================== */
/* fg.face.deformer/1                                                      */

static const fg_param_desc deformer_params[] = {
    FG_PARAM_FLOAT("radius", FG_DEFORM_DEFAULT_RADIUS_JSON, 0.1, 10000, "mm",
                   "A marker moves the vertices within this surface distance (capture millimetres, scaled to the "
                   "mesh by its mesh_scale)."),
    FG_PARAM_FLOAT("p", FG_DEFORM_DEFAULT_P_JSON, 0.01, 10000, "mm",
                   "Fall-off of eq. (2), W = C exp(-r/p) (capture millimetres, scaled by mesh_scale; the paper's "
                   "p = 64 is in its own model units)."),
    FG_PARAM_FLOAT("fade", FG_DEFORM_DEFAULT_FADE_JSON, 0, 10000, "mm",
                   "Width of the band inside the radius where the motion fades smoothly to zero (capture millimetres, "
                   "scaled by mesh_scale): a vertex whose nearest marker is within radius - fade follows eq. (3) "
                   "exactly; 0 = the paper's hard threshold, which tears the skin where the markers' reach ends."),
    FG_PARAM_FLOAT("c", "1", 1e-9, 1e9, NULL, "C of eq. (2).  It cancels in eq. (3); kept for the paper's formula."),
    FG_PARAM_BOOL("lipsync", "true",
                  "Lip-sync protection (needs `phonemes`): around p b m, f v and vowels (first to third quartile, "
                  "held across gaps up to 0.25 s, 80 ms ramps) the expression's lip opening - its jaw, upper-lip and "
                  "lower-lip motion - is taken out, "
                  "and a p b m closes the lips, so the visemes show under any expression and intensity; false = the "
                  "paper's plain sum."),
    FG_PARAM_BOOL("lip_contact", "true",
                  "At frames where the lower lip passes the upper one (inner lips, at the midline and along the "
                  "mouth) both are pushed back to touching, each by the share it moved; other frames are unchanged.  "
                  "false = no contact handling."),
    FG_PARAM_INT("layers", "0", 0, FG_DEFORM_MAX_LAYERS, NULL,
                 "Number of optional motion-layer inputs layer_1 ... layer_N (blinks, gaze, a third-party layer): "
                 "each adds onto the face.  A marker-space layer is deformed like `speech`; a vertex-space layer "
                 "(dimension 3 x the mesh's vertices) is added as it is."),
};

static const fg_port_desc deformer_inputs[] = {
    FG_INPUT("mesh", FG_TYPE_MESH, "The head."),
    FG_INPUT_OPTIONAL("expression", FG_TYPE_MOTION,
                      "Marker-space expression motion (from the mixer: shapes with regions)."),
    FG_INPUT_OPTIONAL("speech", FG_TYPE_MOTION, "Marker-space speech motion (from the viseme spline)."),
    FG_INPUT_OPTIONAL("weights", FG_TYPE_FIELD,
                      "Per-vertex region weights (from the mixer); needed when expression shapes carry regions."),
    FG_INPUT_OPTIONAL("phonemes", FG_TYPE_PHONEMES,
                      "The timed phonemes the speech was made from: where the lip-sync protection applies."),
};

#define FG_DEFORM_STATIC_INPUTS (sizeof deformer_inputs / sizeof deformer_inputs[0])

/* The static inputs, then layer_1 ... layer_N. */
static int deformer_ports(const fg_params *params, fg_port_list *out, const fg_host *h);

static const fg_port_desc deformer_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION,
              "Vertex-space motion: every input shape deformed (eq. 1-3), region shapes times their "
              "per-vertex weight; same weights over time."),
};

typedef struct deformer_state {
    fg_deform_weights w;
    uint64_t key;      /* hash of the mesh data the weights were built from */
    uint64_t file_key; /* key mixed with this plugin file's identity */
    int have;
} deformer_state;

static int finite_param(const fg_params *params, const char *id, const fg_host *h) {
    const fg_param_value *v = fg_param(params, id);
    if (v && (!isfinite(v->f) || !(v->f > 0))) {
        char path[64];
        snprintf(path, sizeof path, "params.%s", id);
        h->error(h, path, "%s must be a finite number > 0, got %g", id, v->f);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int deformer_validate(const fg_params *params, const fg_host *h) {
    if (finite_param(params, "radius", h) || finite_param(params, "p", h) || finite_param(params, "c", h))
        return FG_EINVAL;
    const fg_param_value *f = fg_param(params, "fade"), *r = fg_param(params, "radius");
    if (f && (!isfinite(f->f) || f->f < 0)) {
        h->error(h, "params.fade", "fade must be a finite number >= 0, got %g", f->f);
        return FG_EINVAL;
    }
    if (f && r && f->f > r->f) {
        h->error(h, "params.fade", "fade %g mm is wider than the radius %g mm", f->f, r->f);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int deformer_create(const fg_params *params, void **instance, const fg_host *h) {
    if (deformer_validate(params, h)) return FG_EINVAL;
    deformer_state *s = h->alloc(h, sizeof *s);
    if (!s) return FG_ENOMEM;
    *instance = s;
    return FG_OK;
}

static void deformer_destroy(void *instance, const fg_host *h) {
    deformer_state *s = instance;
    if (!s) return;
    fg_deform_free(&s->w);
    h->free(h, s);
}

static uint64_t fnv(uint64_t x, const void *data, size_t n) {
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) x = (x ^ p[i]) * 0x100000001b3ull;
    return x;
}

/* x mixed with n bytes, 8 at a time in four independent lanes: a line's
 * shapes are too many bytes for byte-wise FNV.
 * Each step is a bijection of its lane, so arrays that differ in one word
 * always give different lanes. */
static uint64_t hash_words(uint64_t x, const void *data, size_t n) {
    const unsigned char *p = data;
    x = fnv(x, &n, sizeof n);
    uint64_t lane[4] = {x, x ^ 0x9e3779b97f4a7c15ull, x ^ 0xc2b2ae3d27d4eb4full, x ^ 0x165667b19e3779f9ull};
    for (; n >= 32; p += 32, n -= 32)
        for (int k = 0; k < 4; k++) {
            uint64_t w;
            memcpy(&w, p + 8 * k, 8);
            lane[k] = (lane[k] ^ w) * 0xff51afd7ed558ccdull;
            lane[k] ^= lane[k] >> 29;
        }
    for (int k = 0; k < 4; k++) x = (x ^ lane[k]) * 0x100000001b3ull;
    return fnv(x, p, n);
}

/* Feed n bytes at data, after their length: arrays that run into each
 * other cannot stand for one another. */
static void feed(fg_xxh3_state *st, const void *data, size_t n) {
    const uint64_t len = n;
    fg_xxh3_64_update(st, &len, sizeof len);
    fg_xxh3_64_update(st, data, n);
}

/* Everything the weights depend on: geometry, binding, cuts, params.  Its
 * megabytes of mesh are hashed at every line: XXH3 (fg_xxh3.h). */
static uint64_t mesh_key(const fg_mesh *m, double c, double p, double r, double fade) {
    fg_xxh3_state st;
    fg_xxh3_64_reset(&st);
    const uint64_t present[] = {m->vertex_count,     m->triangle_count,      m->marker_count,
                                m->cut_edge_count,   m->marker_lost != NULL, m->marker_groups != NULL,
                                m->lip_side != NULL, m->parts != NULL};
    feed(&st, present, sizeof present);
    feed(&st, m->positions, 3 * m->vertex_count * sizeof(float));
    feed(&st, m->indices, 3 * m->triangle_count * sizeof(uint32_t));
    if (m->marker_count) {
        feed(&st, m->marker_pos, 3 * m->marker_count * sizeof(float));
        feed(&st, m->marker_vertex, m->marker_count * sizeof(uint32_t));
        if (m->marker_lost) feed(&st, m->marker_lost, m->marker_count);
        if (m->marker_groups) feed(&st, m->marker_groups, m->marker_count);
    }
    if (m->cut_edge_count) feed(&st, m->cut_edges, 2 * m->cut_edge_count * sizeof(uint32_t));
    if (m->lip_side) feed(&st, m->lip_side, m->vertex_count);
    if (m->parts) feed(&st, m->parts, m->vertex_count);
    feed(&st, &m->capture_scale, sizeof m->capture_scale);
    feed(&st, m->capture_rotation, sizeof m->capture_rotation);
    const double prm[4] = {c, p, r, fade};
    feed(&st, prm, sizeof prm);
    return fg_xxh3_64_digest(&st);
}

static int check_motion(const fg_motion *q, const char *port, size_t D, const fg_host *h) {
    if (q->space != FG_SPACE_MARKERS) {
        h->error(h, NULL, "input `%s`: expected a marker-space motion, got a vertex-space one", port);
        return FG_EINVAL;
    }
    if (q->dim != D) {
        h->error(h, NULL, "input `%s`: motion has dimension %zu but the mesh's markers need %zu", port, q->dim, D);
        return FG_EINVAL;
    }
    if (!(q->fps > 0) || !isfinite(q->fps)) {
        h->error(h, NULL, "input `%s`: fps %g is not a positive number", port, q->fps);
        return FG_EINVAL;
    }
    if (q->shape_count && (!q->shapes || (q->frames && !q->weights))) {
        h->error(h, NULL, "input `%s`: motion without shape or weight data", port);
        return FG_EINVAL;
    }
    return FG_OK;
}

static size_t layer_count(const fg_params *params) {
    const fg_param_value *v = fg_param(params, "layers");
    return v && v->i > 0 ? (size_t)v->i : 0;
}

static int deformer_ports(const fg_params *params, fg_port_list *out, const fg_host *h) {
    size_t L = layer_count(params), n = FG_DEFORM_STATIC_INPUTS + L;
    out->inputs = h->alloc(h, n * sizeof *out->inputs);
    out->outputs = h->alloc(h, sizeof deformer_outputs);
    if (!out->inputs || !out->outputs) return FG_ENOMEM;
    memcpy(out->inputs, deformer_inputs, sizeof deformer_inputs);
    for (size_t l = 0; l < L; l++) {
        char id[32];
        snprintf(id, sizeof id, "layer_%zu", l + 1);
        char *sid = h->strdup(h, id);
        if (!sid) return FG_ENOMEM;
        out->inputs[FG_DEFORM_STATIC_INPUTS + l] = (fg_port_desc)FG_INPUT_OPTIONAL(
            sid, FG_TYPE_MOTION,
            "A motion layer added onto the face: marker space (deformed) or vertex space (added as is).");
    }
    out->input_count = n;
    memcpy(out->outputs, deformer_outputs, sizeof deformer_outputs);
    out->output_count = sizeof deformer_outputs / sizeof deformer_outputs[0];
    return FG_OK;
}

/* A layer must fit the mesh in one of the two spaces and run at the clip's
 * rate and frame count (F; 0 = not known yet). */
static int check_layer(const fg_motion *q, const char *port, size_t V, size_t K, double fps, size_t F,
                       const fg_host *h) {
    size_t want = q->space == FG_SPACE_VERTICES ? 3 * V : 3 * K;
    if (q->space != FG_SPACE_VERTICES && q->space != FG_SPACE_MARKERS) {
        h->error(h, NULL, "input `%s`: unknown motion space %d", port, q->space);
        return FG_EINVAL;
    }
    if (q->dim != want) {
        h->error(h, NULL, "input `%s`: %s-space motion has dimension %zu but the mesh needs %zu", port,
                 q->space == FG_SPACE_VERTICES ? "vertex" : "marker", q->dim, want);
        return FG_EINVAL;
    }
    if (!(q->fps > 0) || !isfinite(q->fps) || fabs(q->fps - fps) > 1e-9 * fps) {
        h->error(h, NULL, "input `%s` runs at %g fps but the face at %g fps", port, q->fps, fps);
        return FG_EINVAL;
    }
    if (F && q->frames != F) {
        h->error(h, NULL, "input `%s` has %zu frames but the face %zu (at %g fps): give every layer the same clip",
                 port, q->frames, F, fps);
        return FG_EINVAL;
    }
    if (q->shape_count && (!q->shapes || (q->frames && !q->weights))) {
        h->error(h, NULL, "input `%s`: motion without shape or weight data", port);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* The clip's rate when neither expression nor speech is connected. */
static double first_layer_fps(const fg_params *params, const fg_buffer *const *inputs) {
    for (size_t l = 0; l < layer_count(params); l++) {
        const fg_motion *q = (const fg_motion *)inputs[FG_DEFORM_STATIC_INPUTS + l];
        if (q && q->fps > 0 && isfinite(q->fps)) return q->fps;
    }
    return 100.0;
}

/* Append every connected layer's shapes and weights after the ones already
 * in `out` (whose first J0 shapes are set, over F0 frames).  Layers are
 * linear motions, so they add exactly: the result is the face plus each
 * layer's displacement; every layer has the clip's frame count. */
static int append_layers(const deformer_state *s, const fg_mesh *mesh, const fg_buffer *const *layers, size_t L,
                         fg_motion *out, const fg_host *h) {
    size_t V = mesh->vertex_count, D = 3 * V, J0 = out->shape_count, F = out->frames, J = J0;
    for (size_t l = 0; l < L; l++) {
        const fg_motion *q = (const fg_motion *)layers[l];
        if (!q) continue;
        char port[32];
        snprintf(port, sizeof port, "layer_%zu", l + 1);
        if (check_layer(q, port, V, mesh->marker_count, out->fps, F, h)) return FG_EINVAL;
        J += q->shape_count;
        if (!F) F = q->frames; /* no expression or speech: the first layer sets the clip */
    }
    if (J == J0 && F == out->frames) return FG_OK;
    if (J > SIZE_MAX / (D * sizeof(float)) || (F && J > SIZE_MAX / (F * sizeof(float)))) {
        h->error(h, NULL, "motion too large (%zu shapes × %zu vertices × %zu frames)", J, V, F);
        return FG_EINVAL;
    }
    float *shapes = h->buffer_alloc(h, &out->header, (J ? J : 1) * D * sizeof(float));
    float *weights = h->buffer_alloc(h, &out->header, (F ? F : 1) * (J ? J : 1) * sizeof(float));
    const char **names = h->buffer_alloc(h, &out->header, (J ? J : 1) * sizeof *names);
    int32_t *reg = h->buffer_alloc(h, &out->header, (J ? J : 1) * sizeof *reg);
    if (!shapes || !weights || !names || !reg) return FG_ENOMEM;
    if (J0) {
        memcpy(shapes, out->shapes, J0 * D * sizeof(float));
        memcpy(names, out->shape_names, J0 * sizeof *names);
        memcpy(reg, out->shape_region, J0 * sizeof *reg);
        for (size_t f = 0; f < F && out->frames; f++)
            memcpy(weights + f * J, out->weights + (f < out->frames ? f : out->frames - 1) * J0, J0 * sizeof(float));
    }
    size_t j = J0;
    for (size_t l = 0; l < L; l++) {
        const fg_motion *q = (const fg_motion *)layers[l];
        if (!q || !q->shape_count) continue;
        size_t n = q->shape_count;
        if (q->space == FG_SPACE_VERTICES) memcpy(shapes + j * D, q->shapes, n * D * sizeof(float));
        else fg_deform_shapes(&s->w, q->shapes, n, NULL, 0, NULL, shapes + j * D);
        for (size_t f = 0; f < F && q->frames; f++)
            memcpy(weights + f * J + j, q->weights + (f < q->frames ? f : q->frames - 1) * n, n * sizeof(float));
        for (size_t k = 0; k < n; k++) {
            char buf[160];
            if (q->shape_names && q->shape_names[k])
                snprintf(buf, sizeof buf, "layer_%zu.%s", l + 1, q->shape_names[k]);
            else snprintf(buf, sizeof buf, "layer_%zu.%zu", l + 1, k);
            if (!(names[j + k] = h->buffer_strdup(h, &out->header, buf))) return FG_ENOMEM;
            reg[j + k] = -1;
        }
        j += n;
    }
    out->shapes = shapes;
    out->weights = weights;
    out->shape_names = names;
    out->shape_region = reg;
    out->shape_count = J;
    out->frames = F;
    return FG_OK;
}

/* The lip corrections of one run (fg_lipsync.h): which apply, the
 * articulations they are made of, the face's vertical axis and, with the
 * phonemes, the guard and the bilabial closure over time. */
typedef struct lips {
    int protect, contact;
    float *bases;   /* FG_LIPSYNC_BASES × 3K, marker space */
    float *guard;   /* F */
    float *closure; /* F */
    float up[3];
    uint32_t pairs[2 * FG_LIPSYNC_PAIRS_MAX]; /* where contact is measured */
    size_t pair_count;
} lips;

static void lips_free(lips *lp, const fg_host *h) {
    h->free(h, lp->bases);
    h->free(h, lp->guard);
    h->free(h, lp->closure);
}

static int lips_plan(lips *lp, const fg_mesh *mesh, const fg_params *params, const fg_phonemes *ph, size_t F,
                     double fps, const fg_host *h) {
    int protect = fg_param(params, "lipsync")->b, contact = fg_param(params, "lip_contact")->b;
    if (protect && !ph) {
        h->log(h, FG_LOG_DEBUG, "lipsync: `phonemes` not connected, the expression is added unchanged");
        protect = 0;
    }
    if (!protect && !contact) return FG_OK;
    lp->bases = h->alloc(h, FG_LIPSYNC_BASES * 3 * mesh->marker_count * sizeof(float) + 1);
    if (!lp->bases) return FG_ENOMEM;
    if (fg_lipsync_bases(mesh, lp->bases)) {
        h->log(h, FG_LOG_DEBUG, "the mesh's markers are not the capture layout's or have no lips: no lip rules");
        return FG_OK;
    }
    fg_lipsync_up(mesh, lp->up);
    lp->pair_count = fg_lipsync_pairs(mesh, lp->up, lp->pairs, FG_LIPSYNC_PAIRS_MAX);
    if (protect) {
        lp->guard = h->alloc(h, (F ? F : 1) * sizeof(float));
        lp->closure = h->alloc(h, (F ? F : 1) * sizeof(float));
        if (!lp->guard || !lp->closure) return FG_ENOMEM;
        fg_lipsync_guard(ph->items, ph->count, fps, F, lp->guard);
        fg_lipsync_closure(ph->items, ph->count, fps, F, lp->closure);
    }
    lp->protect = protect;
    lp->contact = contact;
    return FG_OK;
}

/* A shape's name: the input's, with a suffix for a protection shape. */
static const char *shape_name(const fg_motion *q, size_t j, const char *port, const char *suffix, fg_motion *out,
                              const fg_host *h) {
    char buf[200];
    if (q->shape_names && q->shape_names[j]) snprintf(buf, sizeof buf, "%s%s", q->shape_names[j], suffix);
    else snprintf(buf, sizeof buf, "%s.%zu%s", port, j, suffix);
    return h->buffer_strdup(h, &out->header, buf);
}

/* n marker-space shapes into vertex space: with keep, shape j of region
 * region[j] >= 0 from that region's markers (fg_deform_region_shapes)
 * times its per-vertex weight; otherwise from all markers. */
static int deform_expression(const deformer_state *s, const float *shapes, size_t n, const int32_t *region,
                             const fg_field *wf, const float *keep, float *out) {
    if (keep) return fg_deform_region_shapes(&s->w, shapes, n, wf->data, wf->channels, region, keep, out);
    fg_deform_shapes(&s->w, shapes, n, NULL, 0, NULL, out);
    return FG_OK;
}

/* The expression's regions in order of first appearance (-1: shapes that
 * have none); returns how many. */
static size_t expression_regions(const fg_motion *ex, int32_t *out) {
    size_t n = 0;
    for (size_t j = 0; j < ex->shape_count; j++) {
        int32_t r = ex->shape_region ? ex->shape_region[j] : -1;
        size_t q = 0;
        while (q < n && out[q] != r) q++;
        if (q == n) out[n++] = r;
    }
    return n;
}

static const char *const basis_names[FG_LIPSYNC_BASES] = {"jaw", "upper_lip", "lower_lip"};

/* The protection (fg_lipsync.h): FG_LIPSYNC_BASES shapes per expression
 * region at shapes (vertex space), their region in preg, and the fit of
 * every expression shape in coef (Je × FG_LIPSYNC_BASES). */
static int protection_shapes(const fg_mesh *mesh, const deformer_state *s, const fg_motion *ex, const fg_field *wf,
                             const float *keep, const lips *lp, const int32_t *reg, size_t nreg, int32_t *preg,
                             float *coef, float *shapes, const fg_host *h) {
    enum { B = FG_LIPSYNC_BASES };
    size_t K = mesh->marker_count, channels = keep ? wf->channels : 0;
    float *rb = h->alloc(h, nreg * B * 3 * K * sizeof *rb + 1);
    if (!rb) return FG_ENOMEM;
    fg_lipsync_fit(mesh, lp->bases, ex->shapes, ex->shape_count, ex->shape_region, keep, channels, coef);
    for (size_t q = 0; q < nreg; q++) {
        fg_lipsync_region_bases(mesh, lp->bases, reg[q], keep, channels, rb + q * B * 3 * K);
        for (int i = 0; i < B; i++) preg[q * B + (size_t)i] = reg[q];
    }
    int rc = deform_expression(s, rb, nreg * B, preg, wf, keep, shapes);
    h->free(h, rb);
    return rc;
}

/* Everything the deformed shapes are made from besides the weights
 * (file_key): the input shapes, their regions, the region weights, the
 * lip rules that add shapes. */
static uint64_t shapes_key(uint64_t file_key, const fg_motion *ex, const fg_motion *sp, const fg_field *wf, int regions,
                           const lips *lp, size_t K, size_t Jp, size_t Jmax) {
    size_t Je = ex ? ex->shape_count : 0, Js = sp ? sp->shape_count : 0;
    uint64_t sizes[] = {Je, Js, Jp, Jmax, K, (uint64_t)regions, (uint64_t)lp->protect, (uint64_t)lp->contact};
    uint64_t x = fnv(file_key, sizes, sizeof sizes);
    if (Je) x = hash_words(x, ex->shapes, Je * 3 * K * sizeof(float));
    if (Je && ex->shape_region) x = hash_words(x, ex->shape_region, Je * sizeof(int32_t));
    if (Js) x = hash_words(x, sp->shapes, Js * 3 * K * sizeof(float));
    if (regions) {
        x = fnv(x, &wf->channels, sizeof wf->channels);
        x = hash_words(x, wf->data, wf->count * wf->channels * sizeof(float));
    }
    return x;
}

/* Every input shape deformed, then the lip corrections: shapes in the
 * order expression, speech, protection (FG_LIPSYNC_BASES per expression
 * region), contact (upper lip, jaw; only if some frame uses them). */
static int deform_all(fg_motion *out, const fg_mesh *mesh, deformer_state *s, const fg_motion *ex, const fg_motion *sp,
                      const fg_field *wf, int regions, const lips *lp, size_t F, const fg_host *h) {
    enum { B = FG_LIPSYNC_BASES };
    size_t V = mesh->vertex_count, D = 3 * V, K = mesh->marker_count;
    size_t Je = ex ? ex->shape_count : 0, Js = sp ? sp->shape_count : 0;
    size_t Fe = ex ? ex->frames : 0, Fs = sp ? sp->frames : 0;
    int32_t *reg = Je ? h->alloc(h, Je * sizeof *reg) : NULL;
    size_t nreg = lp->protect && reg ? expression_regions(ex, reg) : 0, Jp = B * nreg, J0 = Je + Js + Jp;
    size_t Jmax = J0 + (lp->contact || lp->protect ? 2 : 0), FF = F ? F : 1;
    out->shapes = h->buffer_alloc(h, &out->header, Jmax * D * sizeof(float));
    float *w0 = h->alloc(h, FF * J0 * sizeof(float)), *cw = h->alloc(h, FF * 2 * sizeof(float));
    float *keep = Je && regions ? h->alloc(h, K * wf->channels * sizeof *keep + 1) : NULL;
    float *coef = Jp ? h->alloc(h, Je * B * sizeof *coef) : NULL;
    int32_t *preg = Jp ? h->alloc(h, Jp * sizeof *preg) : NULL;
    int rc = FG_ENOMEM;
    if (!out->shapes || !w0 || !cw || (Je && !reg) || (Je && regions && !keep) || (Jp && (!coef || !preg))) goto done;
    /* The shapes are the same for every line of a graph: kept on disk. */
    const char *dir = h->cache_dir(h);
    uint64_t key = shapes_key(s->file_key, ex, sp, wf, regions, lp, K, Jp, Jmax);
    /* The upper lip up and the jaw open, whole face, when there is room. */
    float *cu = Jmax > J0 ? out->shapes + J0 * D : NULL, *cl = cu ? cu + D : NULL;
    if (fg_deform_shapes_load(dir, key, V, Jmax, out->shapes, Jp ? Je * B : 0, coef, Jp, preg) != 0) {
        if (keep) fg_mix_keep_from_weights(mesh, wf->data, wf->channels, keep);
        if (Je && (rc = deform_expression(s, ex->shapes, Je, ex->shape_region, wf, keep, out->shapes))) goto done;
        if (Js) fg_deform_shapes(&s->w, sp->shapes, Js, NULL, 0, NULL, out->shapes + Je * D);
        if (Jp &&
            (rc = protection_shapes(mesh, s, ex, wf, keep, lp, reg, nreg, preg, coef, out->shapes + (Je + Js) * D, h)))
            goto done;
        if (Jmax > J0) {
            fg_deform_shapes(&s->w, lp->bases + FG_LIPSYNC_UPPER_UP * 3 * K, 1, NULL, 0, NULL, cu);
            fg_deform_shapes(&s->w, lp->bases + FG_LIPSYNC_JAW * 3 * K, 1, NULL, 0, NULL, cl);
        }
        fg_deform_shapes_store(dir, key, V, Jmax, out->shapes, Jp ? Je * B : 0, coef, Jp, preg);
    }
    rc = FG_ENOMEM;
    /* Weights over time (expression and speech have one length: checked above). */
    for (size_t f = 0; f < F; f++) {
        float *row = w0 + f * J0;
        if (Fe) memcpy(row, ex->weights + (f < Fe ? f : Fe - 1) * Je, Je * sizeof(float));
        if (Fs) memcpy(row + Je, sp->weights + (f < Fs ? f : Fs - 1) * Js, Js * sizeof(float));
        for (size_t p = 0; p < Jp; p++) {
            double acc = 0; /* the region's fitted opening at this frame */
            for (size_t j = 0; j < Je; j++)
                if (preg[p] == (ex->shape_region ? ex->shape_region[j] : -1))
                    acc += (double)coef[j * B + p % B] * row[j];
            row[Je + Js + p] = (float)(lp->guard[f] * acc);
        }
    }
    size_t changed = 0;
    if (Jmax > J0) {
        fg_lipsync_contact_stats st;
        changed = fg_lipsync_contact(mesh, lp->pairs, lp->pair_count, out->shapes, J0, w0, F, cu, cl, lp->up,
                                     lp->closure, lp->contact, cw, &st);
        double mm = st.deepest / (mesh->mesh_scale > 0 ? mesh->mesh_scale : mesh->capture_scale);
        if (st.crossed)
            h->log(h, FG_LOG_INFO,
                   "lip contact: the lower lip passed the upper one at %zu of %zu frames (up to %.2f mm), "
                   "pushed back to touching",
                   st.crossed, F, mm);
        if (st.closed) h->log(h, FG_LOG_DEBUG, "lipsync: lips closed at %zu p/b/m frames", st.closed);
    }
    size_t J = J0 + (changed ? 2 : 0); /* the contact shapes only if some frame uses them */
    out->shape_count = J;
    out->weights = h->buffer_alloc(h, &out->header, FF * J * sizeof(float));
    const char **names = h->buffer_alloc(h, &out->header, J * sizeof *names);
    int32_t *oreg = h->buffer_alloc(h, &out->header, J * sizeof *oreg);
    if (!out->weights || !names || !oreg) goto done;
    for (size_t f = 0; f < F; f++) {
        memcpy(out->weights + f * J, w0 + f * J0, J0 * sizeof(float));
        if (changed) memcpy(out->weights + f * J + J0, cw + 2 * f, 2 * sizeof(float));
    }
    for (size_t j = 0; j < J; j++) {
        char buf[200];
        oreg[j] = -1;
        if (j < Je) {
            names[j] = shape_name(ex, j, "expression", "", out, h);
            oreg[j] = ex->shape_region ? ex->shape_region[j] : -1;
        } else if (j < Je + Js) {
            names[j] = shape_name(sp, j - Je, "speech", "", out, h);
        } else if (j < J0) {
            int32_t r = preg[j - Je - Js];
            const char *rn =
                r >= 0 && wf && wf->names && (size_t)r < wf->channels && wf->names[r] ? wf->names[r] : "expression";
            snprintf(buf, sizeof buf, "%s.lipsync.%s", rn, basis_names[(j - Je - Js) % B]);
            names[j] = h->buffer_strdup(h, &out->header, buf);
            oreg[j] = r;
        } else {
            names[j] = h->buffer_strdup(h, &out->header, j == J0 ? "lips.contact_upper" : "lips.contact_jaw");
        }
        if (!names[j]) goto done;
    }
    out->shape_names = names;
    out->shape_region = oreg;
    rc = FG_OK;
done:
    h->free(h, w0);
    h->free(h, cw);
    h->free(h, keep);
    h->free(h, coef);
    h->free(h, preg);
    h->free(h, reg);
    return rc;
}

static int deformer_run(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                        const fg_host *h) {
    deformer_state *s = instance;
    /* Its weights are cached apart, so the motion is a sparse product of
     * cached inputs: computing it again takes less than writing its
     * megabytes to the disk cache and reading them back. */
    if (FG_HOST_HAS(h, keep_in_memory)) h->keep_in_memory(h);
    const fg_mesh *mesh = (const fg_mesh *)inputs[0];
    const fg_motion *ex = (const fg_motion *)inputs[1], *sp = (const fg_motion *)inputs[2];
    const fg_field *wf = (const fg_field *)inputs[3];
    if (check_mesh(mesh, h)) return FG_EINVAL;
    size_t V = mesh->vertex_count, D = 3 * mesh->marker_count;
    if (ex && check_motion(ex, "expression", D, h)) return FG_EINVAL;
    if (sp && check_motion(sp, "speech", D, h)) return FG_EINVAL;
    if (ex && sp && fabs(ex->fps - sp->fps) > 1e-9 * sp->fps) {
        h->error(h, NULL, "`expression` runs at %g fps but `speech` at %g fps", ex->fps, sp->fps);
        return FG_EINVAL;
    }
    if (ex && sp && ex->frames != sp->frames) {
        h->error(h, NULL,
                 "`expression` has %zu frames but `speech` %zu (at %g fps): give both "
                 "the same clip",
                 ex->frames, sp->frames, sp->fps);
        return FG_EINVAL;
    }
    int regions = 0;
    if (ex && ex->shape_region)
        for (size_t j = 0; j < ex->shape_count; j++) {
            if (ex->shape_region[j] < 0) continue;
            regions = 1;
            if (!wf) {
                h->error(h, NULL,
                         "input `expression` has region shapes (from a mixer) but `weights` is not connected: "
                         "connect the mixer's `weights`");
                return FG_EINVAL;
            }
            if ((size_t)ex->shape_region[j] >= wf->channels) {
                h->error(h, NULL, "expression shape %zu is in region %d but `weights` has %zu channels", j,
                         ex->shape_region[j], wf->channels);
                return FG_EINVAL;
            }
        }
    if (regions && (wf->domain != FG_FIELD_VERTICES || wf->count != V || !wf->data)) {
        h->error(h, NULL, "input `weights` must be a per-vertex field of the same mesh (%zu vertices), got %zu %s", V,
                 wf->count, wf->domain == FG_FIELD_VERTICES ? "vertices" : "markers");
        return FG_EINVAL;
    }

    double scale = mesh->mesh_scale > 0 ? mesh->mesh_scale : mesh->capture_scale;
    if (!(scale > 0) || !isfinite(scale)) {
        h->error(h, NULL, "input `mesh` has no mesh_scale (capture → model transform missing)");
        return FG_EINVAL;
    }
    double c = fg_param(params, "c")->f, p = fg_param(params, "p")->f * scale,
           radius = fg_param(params, "radius")->f * scale, fade = fg_param(params, "fade")->f * scale;
    if (fade > radius) fade = radius; /* equal in mm; guard the rounding */
    uint64_t key = mesh_key(mesh, c, p, radius, fade);
    if (!s->have || s->key != key) {
        char err[300];
        fg_deform_free(&s->w);
        s->have = 0;
        /* Built once per mesh and params, then read back by later runs. */
        const char *dir = h->cache_dir(h);
        uint64_t file_key = fg_deform_cache_key(key);
        if (fg_deform_cache_load(dir, file_key, V, mesh->marker_count, &s->w) != 0) {
            int rc = fg_deform_build(mesh, c, p, radius, fade, &s->w, err, sizeof err);
            if (rc) {
                if (rc != FG_ENOMEM) h->error(h, NULL, "%s", err); /* deformer_process names ENOMEM */
                return rc;
            }
            fg_deform_cache_store(dir, file_key, &s->w);
        }
        s->have = 1;
        s->key = key;
        s->file_key = file_key;
    }

    fg_motion *out = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!out) return FG_ENOMEM;
    outputs[0] = &out->header;
    const fg_phonemes *ph = (const fg_phonemes *)inputs[4];
    size_t Je = ex ? ex->shape_count : 0, Js = sp ? sp->shape_count : 0;
    size_t Fe = ex ? ex->frames : 0, Fs = sp ? sp->frames : 0, F = Fe > Fs ? Fe : Fs;
    out->space = FG_SPACE_VERTICES;
    out->fps = ex ? ex->fps : sp ? sp->fps : first_layer_fps(params, inputs);
    out->frames = F;
    out->dim = 3 * V;
    const fg_buffer *const *layers = inputs + FG_DEFORM_STATIC_INPUTS;
    size_t L = layer_count(params);
    if (Je + Js == 0) return append_layers(s, mesh, layers, L, out, h);

    lips lp = {0};
    int rc = lips_plan(&lp, mesh, params, ph, F, out->fps, h);
    size_t Jp = lp.protect ? FG_LIPSYNC_BASES * Je : 0, Jc = lp.contact || lp.protect ? 2 : 0, J0 = Je + Js + Jp,
           Jmax = J0 + Jc; /* at most: Jp counts a region per shape */
    if (!rc && (Jmax > SIZE_MAX / (3 * V * sizeof(float)) || (F && Jmax > SIZE_MAX / (F * sizeof(float))))) {
        h->error(h, NULL, "motion too large (%zu shapes × %zu vertices × %zu frames)", Jmax, V, F);
        rc = FG_EINVAL;
    }
    if (!rc) rc = deform_all(out, mesh, s, ex, sp, wf, regions, &lp, F, h);
    lips_free(&lp, h);
    return rc ? rc : append_layers(s, mesh, layers, L, out, h);
}

static int deformer_process(void *instance, const fg_params *params, const fg_buffer *const *inputs,
                            fg_buffer **outputs, const fg_host *h) {
    int rc = deformer_run(instance, params, inputs, outputs, h);
    if (rc == FG_ENOMEM) h->error(h, NULL, "out of memory");
    return rc;
}

static const fg_node_desc deformer_node =
    FG_NODE("fg.face.deformer", 1, 0, "Face deformer", "face",
            "Maps marker motion onto the mesh (paper eq. 1-3): W = C exp(-r/p) for markers within `radius` "
            "measured along the surface (never across the mouth or eyelids), displacement = weighted mean of "
            "the markers' motions, fading to zero over `fade` where the markers' reach ends.  A region's shapes "
            "are deformed from the markers of that region and its joints only and blended per vertex with the "
            "mixer's weights (eq. 4-5).  Motion layers (param `layers`, inputs layer_1 ... layer_N: blinks, gaze, "
            "a plugin's) add onto the face: marker-space ones deformed the same way, vertex-space ones as they are.  "
            "Two lip rules follow (each a param; both off = the paper's plain sum): "
            "`lipsync` - with `phonemes` connected, over the middle half of every p b m, f v and vowel (held "
            "across gaps up to 0.25 s, 80 ms smoothstep ramps) each expression shape's lip opening, its least-squares "
            "fit by the viseme model's jaw, "
            "upper-lip and lower-lip articulations on the lip and chin markers, is taken out, and a p b m's lips "
            "are closed to touching; the rest of the expression (a smile's corners, the face above the mouth) "
            "stays whole.  `lip_contact` - at frames where the lower inner lip passes the upper one (at the midline "
            "and along the mouth; at the midline only while a p b m closes it), both are pushed back to touching, "
            "each by the share it moved (upper lip, jaw); other frames are unchanged.  The corrections are extra "
            "shapes: `<region>.lipsync.jaw|upper_lip|lower_lip`, "
            "`lips.contact_upper`, `lips.contact_jaw`.",
            FG_NODE_PARAMS(deformer_params), FG_NODE_INPUTS(deformer_inputs), FG_NODE_OUTPUTS(deformer_outputs),
            .ports = deformer_ports, .validate = deformer_validate, .create = deformer_create,
            .process = deformer_process, .destroy = deformer_destroy);

static const fg_node_desc *const nodes[] = {&mixer_node, &deformer_node};
FG_PLUGIN("fg.deform", "0.1.0", "Region mixer and face deformer (paper §V.B-C)", nodes, 2, NULL, 0);
