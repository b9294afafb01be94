/*
 * test_plugin.c — plugins for testing `facegraph check-plugin`.  Built once
 * per variant (tests/sdk/CMakeLists.txt defines exactly one TP_* macro):
 * TP_GOOD is a correct plugin with param-dependent ports; TP_START adds a
 * correct node with start(); every other variant breaks one rule, and the
 * test expects check-plugin to name it.
 *
 * The node: inputs in0..in<N-1> (fg.track, N = param "inputs", from ports()),
 * outputs "sum" (per-sample sum of the inputs times "scale") and "frames"
 * (a 1×1 track holding the frame count).
 */
#include <facegraph/plugin.h>

#include <stdio.h>
#include <string.h>

#if defined(TP_BAD_ID)
#define TP_NODE_ID "Test.Bad-Id"
#else
#define TP_NODE_ID "test.sum"
#endif

#if defined(TP_BAD_VERSION)
#define TP_PLUGIN_VERSION "v1.0"
#else
#define TP_PLUGIN_VERSION "1.0.0"
#endif

#if defined(TP_DEFAULT_OUT_OF_RANGE)
#define TP_SCALE_DEFAULT "5"
#else
#define TP_SCALE_DEFAULT "0.5"
#endif

#if defined(TP_UNKNOWN_PORT_TYPE)
#define TP_FRAMES_TYPE 42
#else
#define TP_FRAMES_TYPE FG_TYPE_TRACK
#endif

static const fg_param_desc params[] = {
    FG_PARAM_FLOAT("scale", TP_SCALE_DEFAULT, 0, 1, NULL, "Factor on the sum."),
    FG_PARAM_INT("inputs", "2", 1, 4, NULL, "Number of track inputs."),
};

static const fg_port_desc outputs[] = {
    FG_OUTPUT("sum", FG_TYPE_TRACK, "Scaled sum."),
    FG_OUTPUT("frames", TP_FRAMES_TYPE, "Frame count."),
};

static const char *const input_ids[] = {"in0", "in1", "in2", "in3"};

static int tp_ports(const fg_params *p, fg_port_list *out, const fg_host *h) {
    size_t n = (size_t)fg_param(p, "inputs")->i;
    out->inputs = h->alloc(h, n * sizeof *out->inputs);
    out->outputs = h->alloc(h, 2 * sizeof *out->outputs);
    if (!out->inputs || !out->outputs) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < n; i++) {
#if defined(TP_PORTS_AT_MAX)
        size_t id = i % 3; /* the bug under test: only the defaults (2 inputs) were ever tried */
#else
        size_t id = i;
#endif
        out->inputs[i] = (fg_port_desc)FG_INPUT_OPTIONAL(input_ids[id], FG_TYPE_TRACK, "A track.");
        out->inputs[i].optional = i > 0;
    }
    memcpy(out->outputs, outputs, sizeof outputs);
    out->input_count = n;
    out->output_count = 2;
    return FG_OK;
}

typedef struct tp_state {
    float scale;
} tp_state;

static int tp_create(const fg_params *p, void **inst, const fg_host *h) {
    tp_state *s = h->alloc(h, sizeof *s);
    if (!s) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    s->scale = (float)fg_param(p, "scale")->f;
    *inst = s;
    return FG_OK;
}

#if defined(TP_NONDETERMINISTIC)
static int calls; /* mutable global state: the bug under test */
#endif

static int tp_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    const tp_state *s = inst;
    size_t n = (size_t)fg_param(p, "inputs")->i;
    const fg_track *first = (const fg_track *)in[0];
#if defined(TP_CRASH)
    if (first->frames > 0) first = NULL; /* the bug under test */
#endif
#if defined(TP_PROCESS_AT_MAX)
    if (n == 4 && first->frames > 0) first = NULL; /* the bug under test: breaks only at the top of the range */
#endif
#if defined(TP_UNREPORTED_ERROR)
    return FG_EINVAL; /* the bug under test: no h->error */
#endif
#if defined(TP_PRINTS)
    fprintf(stderr, "test.sum: summing %zu tracks\n", n);
#endif
    for (size_t i = 1; i < n; i++) {
        const fg_track *t = (const fg_track *)in[i];
        if (t && (t->frames != first->frames || t->channels != first->channels)) {
            h->error(h, NULL, "input in%zu has %zu×%zu samples, in0 has %zu×%zu", i, t->frames, t->channels,
                     first->frames, first->channels);
            return FG_EINVAL;
        }
    }
    fg_track *sum = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!sum) goto oom;
    out[0] = &sum->header;
    sum->fps = first->fps;
    sum->frames = first->frames;
    sum->channels = first->channels;
    size_t count = first->frames * first->channels;
    sum->data = h->buffer_alloc(h, &sum->header, (count ? count : 1) * sizeof(float));
    if (!sum->data) goto oom;
    for (size_t k = 0; k < count; k++) {
        float v = 0;
        for (size_t i = 0; i < n; i++)
            if (in[i]) v += ((const fg_track *)in[i])->data[k];
        sum->data[k] = v * s->scale;
    }
#if defined(TP_NONDETERMINISTIC)
    if (count) sum->data[0] += (float)calls++;
#endif
#if !defined(TP_FORGETS_OUTPUT)
    fg_track *frames = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!frames) goto oom;
    out[1] = &frames->header;
    frames->fps = first->fps;
    frames->frames = frames->channels = 1;
    frames->data = h->buffer_alloc(h, &frames->header, sizeof(float));
    if (!frames->data) goto oom;
    frames->data[0] = (float)first->frames;
#endif
    return FG_OK;
oom:
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

static void tp_destroy(void *inst, const fg_host *h) {
#if defined(TP_LEAK)
    (void)inst;
    (void)h; /* the bug under test: the state is never freed */
#else
    h->free(h, inst);
#endif
}

static const fg_node_desc node =
    FG_NODE(TP_NODE_ID, 1, 0, "Test sum", "test", "Sums its track inputs (check-plugin test).", FG_NODE_PARAMS(params),
            .ports = tp_ports, .create = tp_create, .process = tp_process, .destroy = tp_destroy);

#if defined(TP_START) || defined(TP_START_LEAKS)
/* test.early/1 (the TP_START variants): a source whose start() (ABI 1.5)
 * makes the state process() reads; TP_START_LEAKS never frees it. */
static const fg_param_desc early_params[] = {FG_PARAM_INT("frames", "4", 1, 100, "frames", "Frames.")};
static const fg_port_desc early_outputs[] = {FG_OUTPUT("ramp", FG_TYPE_TRACK, "0, 1, 2, ...")};

static int early_start(const fg_params *p, void **inst, const fg_host *h) {
    int *frames = h->alloc(h, sizeof *frames);
    if (!frames) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    *frames = (int)fg_param(p, "frames")->i;
    *inst = frames;
    return FG_OK;
}

static int early_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)in;
    size_t n = inst ? (size_t) * (const int *)inst : (size_t)fg_param(p, "frames")->i;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t || !(t->data = h->buffer_alloc(h, &t->header, n * sizeof(float)))) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &t->header;
    t->fps = 100;
    t->frames = n;
    t->channels = 1;
    for (size_t f = 0; f < n; f++) t->data[f] = (float)f;
    return FG_OK;
}

static void early_destroy(void *inst, const fg_host *h) {
#if defined(TP_START_LEAKS)
    (void)inst;
    (void)h; /* the bug under test: what start() made is never freed */
#else
    h->free(h, inst);
#endif
}

static const fg_node_desc early_node =
    FG_NODE("test.early", 1, 0, "Test early", "test", "A ramp whose start() prepares it (check-plugin test).",
            FG_NODE_PARAMS(early_params), FG_NODE_OUTPUTS(early_outputs), .process = early_process,
            .destroy = early_destroy, .start = early_start);
static const fg_node_desc *const nodes[] = {&node, &early_node};
#else
static const fg_node_desc *const nodes[] = {&node};
#endif
FG_PLUGIN("test.plugin", TP_PLUGIN_VERSION, "check-plugin test plugin", nodes, sizeof nodes / sizeof *nodes, NULL, 0);
