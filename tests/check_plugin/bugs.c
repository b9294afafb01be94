/*
 * bugs.c — plugins with one memory or numeric bug each, for testing that
 * `facegraph check-plugin` names it.  Built once per variant
 * (CMakeLists.txt defines exactly one CB_* macro); CB_NONE has no bug.
 *
 * The node bug.gain/1 (static ports, no ports()): output "out" is input
 * "in" (a track) times param "gain"; output "copy" is a second copy.
 */
#include <facegraph/plugin.h>

#include <math.h>
#include <string.h>

static const fg_param_desc params[] = {
    FG_PARAM_FLOAT("gain", "1", 0, 2, NULL, "Factor on the input."),
};
static const fg_port_desc inputs[] = {
    FG_INPUT("in", FG_TYPE_TRACK, "A track."),
};
static const fg_port_desc outputs[] = {
    FG_OUTPUT("out", FG_TYPE_TRACK, "in × gain."),
    FG_OUTPUT("copy", FG_TYPE_TRACK, "in × gain again."),
};

/* What an instance keeps between calls. */
typedef struct state {
    const float *last_input; /* CB_KEEPS_INPUT: the bug under test */
    float last_value;
    float *scratch; /* CB_SCRATCH_ARRAY: the bug under test */
} state;

static int cb_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    state *s = h->alloc(h, sizeof *s);
    if (!s) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    *inst = s;
    return FG_OK;
}

static void cb_destroy(void *inst, const fg_host *h) {
    state *s = inst;
    if (s) h->free(h, s->scratch);
    h->free(h, s);
}

/* out = in × gain, in a new buffer. */
static fg_track *scaled(const fg_track *in, float gain, const fg_host *h) {
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return NULL;
    t->fps = in->fps;
    t->frames = in->frames;
    t->channels = in->channels;
    size_t n = in->frames * in->channels;
    t->data = h->buffer_alloc(h, &t->header, (n ? n : 1) * sizeof(float));
    if (!t->data) return NULL;
    for (size_t k = 0; k < n; k++) t->data[k] = in->data[k] * gain;
#if defined(CB_NAN_AT_PARAM)
    if (gain > 1.5f)
        for (size_t k = 0; k < n; k++) t->data[k] = NAN; /* the bug under test: only near the top of the range */
#endif
#if defined(CB_UNDERLINKED)
    for (size_t k = 0; k < n; k++) t->data[k] = (float)sin(t->data[k]); /* the bug under test: built without -lm */
#endif
    return t;
}

static int cb_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    state *s = inst;
    const fg_track *src = (const fg_track *)in[0];
    const float gain = (float)fg_param(p, "gain")->f;
#if defined(CB_KEEPS_INPUT)
    /* The bug under test: "smoothing" against the previous call's input. */
    if (s->last_input) s->last_value = s->last_input[0];
    s->last_input = src->data;
#elif !defined(CB_SCRATCH_ARRAY)
    (void)s;
#endif
#if defined(CB_WRITES_INPUT)
    if (src->frames) ((fg_track *)src)->data[0] = 0; /* the bug under test: inputs are const */
#endif
    fg_track *a = scaled(src, gain, h);
    if (!a) goto oom;
    out[0] = &a->header;
#if defined(CB_OVERRUN)
    a->data[src->frames * src->channels] = 1.0f; /* the bug under test: one float past the array */
#endif
#if defined(CB_CLAIMS_FRAMES)
    a->frames *= 2; /* the bug under test: more frames than were allocated */
#endif
#if defined(CB_ALIAS_INPUT)
    a->data = src->data; /* the bug under test: the output borrows the input's array */
#endif
#if defined(CB_SCRATCH_ARRAY)
    /* The bug under test: the output's array is the instance's scratch
     * memory, which the next call or destroy() frees. */
    h->free(h, s->scratch);
    s->scratch = h->alloc(h, (src->frames * src->channels + 1) * sizeof(float));
    if (!s->scratch) goto oom;
    a->data = s->scratch;
#endif
#if defined(CB_ALIAS_NAMES)
    if (src->names) {
        const char **names = h->buffer_alloc(h, &a->header, src->channels * sizeof *names);
        if (!names) goto oom;
        for (size_t c = 0; c < src->channels; c++) names[c] = src->names[c]; /* the bug under test: borrowed strings */
        a->names = names;
    }
#endif
#if defined(CB_SCRATCH_OVERRUN) || defined(CB_DOUBLE_FREE) || defined(CB_BAD_FREE)
    float *tmp = h->alloc(h, 4 * sizeof *tmp);
    if (!tmp) goto oom;
#if defined(CB_SCRATCH_OVERRUN)
    tmp[4] = 1.0f; /* the bug under test: one float past a scratch block */
#endif
#if defined(CB_BAD_FREE)
    h->free(h, tmp + 1); /* the bug under test: not the pointer alloc returned */
#endif
    h->free(h, tmp);
#if defined(CB_DOUBLE_FREE)
    h->free(h, tmp); /* the bug under test */
#endif
#endif
#if defined(CB_SHARED_OUTPUT)
    out[1] = &a->header; /* the bug under test: two ports, one buffer */
#else
    fg_track *b = scaled(src, gain, h);
    if (!b) goto oom;
    out[1] = &b->header;
#endif
    return FG_OK;
oom:
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

static const fg_node_desc node =
    FG_NODE("bug.gain", 1, 0, "Gain with a bug", "test", "Scales a track (check-plugin test).", FG_NODE_PARAMS(params),
            FG_NODE_INPUTS(inputs), FG_NODE_OUTPUTS(outputs), .create = cb_create, .process = cb_process,
            .destroy = cb_destroy);

static const fg_node_desc *const nodes[] = {&node};
FG_PLUGIN("bug.plugin", "1.0.0", "check-plugin test plugin with one bug", nodes, 1, NULL, 0);
