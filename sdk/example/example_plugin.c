/*
 * example_plugin.c — a teaching template for facegraph plugins.
 *
 * Copy this file, rename the ids, and replace the two stages with yours.
 * It is a complete, working plugin with two node types:
 *
 *   example.gain/1    fg.motion in → fg.motion out, every shape's weight
 *                     multiplied by `gain` (constant shapes such as a PCA
 *                     mean may be kept as they are).
 *   example.smooth/1  fg.track in → fg.track out, a centred moving average
 *                     over `window` frames (shrunk at the clip's ends).
 *
 * What the host guarantees, and what you must guarantee, is written next to
 * each callback below.  The rules in one paragraph:
 *
 *  - The plugin is a shared object exporting ONE symbol, made by FG_PLUGIN
 *    at the bottom of this file.  Everything reachable from it (the entry,
 *    node descriptors, port and param tables, enum label arrays) is static
 *    const data: the host reads it without creating anything, e.g. for
 *    `facegraph plugins` and `facegraph inspect example.gain`.
 *  - A node lives as create → process (once per evaluation of the graph,
 *    on the whole clip; possibly several times) → destroy.  One thread at a
 *    time calls one instance, so instance state needs no locks; different
 *    instances may run at once, so keep NO mutable global state.
 *  - The `fg_host *h` handed to a callback is valid during that call only.
 *  - Input buffers are read-only and borrowed for the duration of process().
 *    Output buffers come from h->buffer_new and every array inside them
 *    from h->buffer_alloc; the host owns them once process() returns (never
 *    free them, never keep pointers to them).
 *  - Errors: call h->error(h, json_path_or_NULL, "...") with a message for
 *    the user, then return a negative FG_E* code.  Never print, never exit,
 *    never abort on bad input.
 *  - Same inputs and params → byte-identical outputs (no clocks, no
 *    unseeded randomness; use h->random or fg_rng_* with a seed param).
 *
 * This file includes only <facegraph/plugin.h> and the C library, as every
 * plugin must (built-in plugins too).
 */
#include <facegraph/plugin.h>

#include <stdint.h>
#include <string.h>

/* ====================================================================== */
/* Small helpers                                                           */

/* a*b without overflow; returns 0 (and leaves *out alone) on overflow.
 * Sizes come from input buffers, which come from other plugins: never
 * trust a product of two of them. */
static int mul_size(size_t a, size_t b, size_t *out) {
    if (a != 0 && b > SIZE_MAX / a) return 0;
    *out = a * b;
    return 1;
}

/* Every failure is reported before its code is returned, out of memory
 * included, so the user learns which node failed and why. */
static int oom(const fg_host *h) {
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

/* Copy an optional array of n strings into buffer b (NULL stays NULL). */
static int copy_names(const fg_host *h, fg_buffer *b, const char *const *src, size_t n, const char *const **dst) {
    size_t bytes;
    *dst = NULL;
    if (!src) return FG_OK;
    if (!mul_size(n, sizeof(char *), &bytes)) return oom(h);
    const char **names = h->buffer_alloc(h, b, bytes ? bytes : 1);
    if (!names) return oom(h);
    for (size_t i = 0; i < n; i++) {
        names[i] = h->buffer_strdup(h, b, src[i] ? src[i] : "");
        if (!names[i]) return oom(h);
    }
    *dst = names;
    return FG_OK;
}

/* ====================================================================== */
/* example.gain/1                                                          */

/* Params.  Ids are [a-z][a-z0-9_]*.  Defaults are JSON text and must lie in
 * [min, max]; the host checks every value a graph gives against this table
 * (type, range, enum labels) before anything runs, so create() and process()
 * can rely on them.  Order matters: values arrive in this order. */
static const fg_param_desc gain_params[] = {
    /* id, default (JSON text), min, max, unit, doc */
    FG_PARAM_FLOAT("gain", "0.5", 0.0, 10.0, NULL, "Factor applied to every shape's weight in every frame."),
    FG_PARAM_BOOL("keep_constant", "true",
                  "Leave shapes whose weight is exactly 1 in every frame (a constant "
                  "offset such as a PCA mean) unscaled."),
};

/* Ports.  Static tables are enough when the ports do not depend on params;
 * otherwise set the descriptor's `ports` callback (see plugin.h). */
static const fg_port_desc gain_inputs[] = {
    FG_INPUT("motion", FG_TYPE_MOTION, "Any motion (marker or vertex space)."),
};
static const fg_port_desc gain_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION, "The same shapes with scaled weights."),
};

/* Instance state: whatever create() can work out once from the params. */
typedef struct gain_state {
    float gain;
    int keep_constant;
} gain_state;

/* create(): called once per node, after the whole graph validated.
 * `params` stays valid until destroy(), so it is fine to keep the pointer
 * (we copy the two values instead).  Memory: h->alloc (zeroed), freed in
 * destroy() with h->free.  Set *instance; NULL is allowed for a stateless
 * node. */
static int gain_create(const fg_params *params, void **instance, const fg_host *h) {
    gain_state *s = h->alloc(h, sizeof *s);
    if (!s) return oom(h);
    s->gain = (float)fg_param(params, "gain")->f;
    s->keep_constant = fg_param(params, "keep_constant")->b;
    *instance = s;
    return FG_OK;
}

/* A shape whose weight is exactly 1 in every frame is a constant offset. */
static int shape_is_constant(const fg_motion *m, size_t j) {
    if (m->frames == 0) return 0;
    for (size_t f = 0; f < m->frames; f++)
        if (m->weights[f * m->shape_count + j] != 1.0f) return 0;
    return 1;
}

/* process(): the whole clip at once.  inputs[i] follows the input port
 * order (NULL only for an optional input left unconnected); outputs[o]
 * must be set for EVERY output port, to a buffer of the port's type, before
 * returning FG_OK.  On error, report and return: the host frees whatever
 * buffers you already made. */
static int gain_process(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                        const fg_host *h) {
    (void)params; /* everything we need is in the instance */
    const gain_state *s = instance;
    const fg_motion *in = (const fg_motion *)inputs[0];
    size_t shape_floats, weight_floats;
    if (!mul_size(in->shape_count, in->dim, &shape_floats) || !mul_size(in->frames, in->shape_count, &weight_floats) ||
        !mul_size(shape_floats, sizeof(float), &shape_floats) ||
        !mul_size(weight_floats, sizeof(float), &weight_floats)) {
        h->error(h, NULL, "input motion is too large (%zu frames, %zu shapes, dim %zu)", in->frames, in->shape_count,
                 in->dim);
        return FG_EINVAL;
    }
    if ((shape_floats && !in->shapes) || (weight_floats && !in->weights)) {
        h->error(h, NULL, "input motion has %zu shapes over %zu frames but no data", in->shape_count, in->frames);
        return FG_EINVAL;
    }

    fg_motion *out = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!out) return oom(h);
    outputs[0] = &out->header; /* set early: the host frees it on failure */
    out->space = in->space;
    out->fps = in->fps;
    out->frames = in->frames;
    out->shape_count = in->shape_count;
    out->dim = in->dim;
    /* buffer_alloc(0) may return NULL; ask for at least one byte. */
    out->shapes = h->buffer_alloc(h, &out->header, shape_floats ? shape_floats : 1);
    out->weights = h->buffer_alloc(h, &out->header, weight_floats ? weight_floats : 1);
    if (!out->shapes || !out->weights) return oom(h);
    if (shape_floats) memcpy(out->shapes, in->shapes, shape_floats);
    if (copy_names(h, &out->header, in->shape_names, in->shape_count, &out->shape_names))
        return FG_ENOMEM; /* already reported */
    if (in->shape_region) {
        int32_t *region = h->buffer_alloc(h, &out->header, in->shape_count * sizeof(int32_t) + 1);
        if (!region) return oom(h);
        memcpy(region, in->shape_region, in->shape_count * sizeof(int32_t));
        out->shape_region = region;
    }

    for (size_t j = 0; j < in->shape_count; j++) {
        float g = (s->keep_constant && shape_is_constant(in, j)) ? 1.0f : s->gain;
        for (size_t f = 0; f < in->frames; f++) {
            size_t k = f * in->shape_count + j;
            out->weights[k] = in->weights[k] * g;
        }
        /* Long work should report progress and honour cancellation. */
        if (h->progress(h, (double)(j + 1) / (double)in->shape_count)) return FG_ECANCELED;
    }
    return FG_OK;
}

/* destroy(): free the instance.  Called with NULL too (e.g. when create()
 * failed): must then do nothing.  h->free(NULL) is a no-op already. */
static void gain_destroy(void *instance, const fg_host *h) { h->free(h, instance); }

/* Type id (lowercase dotted; graphs say "example.gain/1"), major (bump when
 * the output changes for the same input), minor, name, category, doc; then
 * the tables and callbacks.  No `ports` (static ports), no `validate` (the
 * host's range check is enough). */
static const fg_node_desc gain_node =
    FG_NODE("example.gain", 1, 0, "Motion gain", "example", "Scales a motion's weights by a constant factor.",
            FG_NODE_PARAMS(gain_params), FG_NODE_INPUTS(gain_inputs), FG_NODE_OUTPUTS(gain_outputs),
            .create = gain_create, .process = gain_process, .destroy = gain_destroy);

/* ====================================================================== */
/* example.smooth/1                                                        */

static const fg_param_desc smooth_params[] = {
    FG_PARAM_INT("window", "5", 1, 999, "frames", "Width of the centred moving average; odd, so it has a centre."),
};
static const fg_port_desc smooth_inputs[] = {
    FG_INPUT("track", FG_TYPE_TRACK, "Any track, e.g. viseme parameters or an intensity curve."),
};
static const fg_port_desc smooth_outputs[] = {
    FG_OUTPUT("track", FG_TYPE_TRACK, "The smoothed track: same fps, frames, channels and names."),
};

/* validate(): checks the host cannot express in the param table.  Runs
 * before anything in the graph runs, possibly without any instance.  Point
 * at the param with a json_path relative to the node, so the user gets
 * "graph.json:12:30: nodes.s.params.window: ...". */
static int smooth_validate(const fg_params *params, const fg_host *h) {
    int64_t w = fg_param(params, "window")->i;
    if (w % 2 == 0) {
        h->error(h, "params.window", "expected an odd number of frames, got %lld", (long long)w);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* A stateless node: create() leaves *instance NULL, process() reads the
 * params it is handed (the same values create() saw). */
static int smooth_create(const fg_params *params, void **instance, const fg_host *h) {
    (void)params;
    (void)h;
    *instance = NULL;
    return FG_OK;
}

static int smooth_process(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                          const fg_host *h) {
    (void)instance;
    const fg_track *in = (const fg_track *)inputs[0];
    size_t half = (size_t)(fg_param(params, "window")->i / 2), n, bytes;
    if (!mul_size(in->frames, in->channels, &n) || !mul_size(n, sizeof(float), &bytes)) {
        h->error(h, NULL, "input track is too large (%zu frames × %zu channels)", in->frames, in->channels);
        return FG_EINVAL;
    }
    if (n && !in->data) {
        h->error(h, NULL, "input track has %zu frames × %zu channels but no data", in->frames, in->channels);
        return FG_EINVAL;
    }
    fg_track *out = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!out) return oom(h);
    outputs[0] = &out->header;
    out->fps = in->fps;
    out->frames = in->frames;
    out->channels = in->channels;
    out->data = h->buffer_alloc(h, &out->header, bytes ? bytes : 1);
    if (!out->data) return oom(h);
    if (copy_names(h, &out->header, in->names, in->channels, &out->names)) return FG_ENOMEM; /* already reported */

    for (size_t f = 0; f < in->frames; f++) {
        /* The window [f-half, f+half], clipped to the clip. */
        size_t lo = f > half ? f - half : 0;
        size_t hi = f + half < in->frames ? f + half : in->frames - 1;
        for (size_t c = 0; c < in->channels; c++) {
            double sum = 0.0; /* double: the order of summation is fixed,
                                 so the result is the same on every run */
            for (size_t g = lo; g <= hi; g++) sum += in->data[g * in->channels + c];
            out->data[f * in->channels + c] = (float)(sum / (double)(hi - lo + 1));
        }
    }
    return FG_OK;
}

static void smooth_destroy(void *instance, const fg_host *h) {
    (void)instance;
    (void)h; /* nothing was allocated */
}

static const fg_node_desc smooth_node =
    FG_NODE("example.smooth", 1, 0, "Track smoothing", "example", "Centred moving average of every channel of a track.",
            FG_NODE_PARAMS(smooth_params), FG_NODE_INPUTS(smooth_inputs), FG_NODE_OUTPUTS(smooth_outputs),
            .validate = smooth_validate, .create = smooth_create, .process = smooth_process, .destroy = smooth_destroy);

/* ====================================================================== */
/* The entry                                                               */

static const fg_node_desc *const example_nodes[] = {&gain_node, &smooth_node};

/* Expands to the one exported symbol, `facegraph_plugin_v1`, carrying the
 * ABI version this file was compiled against.  Plugin id: lowercase dotted;
 * version: your release string.  No commands (see fg_command_desc). */
FG_PLUGIN("example", "1.0.0", "Example stages: motion gain and track smoothing", example_nodes, 2, NULL, 0);
