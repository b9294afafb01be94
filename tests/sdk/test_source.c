/*
 * test_source.c — a source node for the out-of-tree test graph: known
 * numbers in, so the example plugin's outputs can be checked exactly.
 *
 * test.source/1, param frames (default 40) → outputs
 *   track  (frames × 2, 100 fps): ch0 = f, ch1 = f mod 4
 *   motion (marker space, 3 markers, shapes "a", "b", "mean"): weights
 *          a = f / 10, b = 1 - f / 20, mean = 1 (a constant shape).
 */
#include <facegraph/plugin.h>

static const fg_param_desc params[] = {
    FG_PARAM_INT("frames", "40", 1, 100000, "frames", "Clip length."),
};
static const fg_port_desc outputs[] = {
    FG_OUTPUT("track", FG_TYPE_TRACK, "f and f mod 4."),
    FG_OUTPUT("motion", FG_TYPE_MOTION, "Two ramps and a mean."),
};

static int src_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    (void)h;
    *inst = NULL;
    return FG_OK;
}

static int src_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)in;
    size_t F = (size_t)fg_param(p, "frames")->i, J = 3, D = 9;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    fg_motion *m = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!t || !m) goto oom;
    out[0] = &t->header;
    out[1] = &m->header;
    t->fps = m->fps = 100.0;
    t->frames = m->frames = F;
    t->channels = 2;
    t->data = h->buffer_alloc(h, &t->header, F * 2 * sizeof(float));
    m->space = FG_SPACE_MARKERS;
    m->shape_count = J;
    m->dim = D;
    m->shapes = h->buffer_alloc(h, &m->header, J * D * sizeof(float));
    m->weights = h->buffer_alloc(h, &m->header, F * J * sizeof(float));
    const char **names = h->buffer_alloc(h, &m->header, J * sizeof *names);
    if (!t->data || !m->shapes || !m->weights || !names) goto oom;
    names[0] = "a"; /* static strings outlive the buffer: allowed */
    names[1] = "b";
    names[2] = "mean";
    m->shape_names = names;
    for (size_t k = 0; k < J * D; k++) m->shapes[k] = (float)(k % 7) - 3.0f;
    for (size_t f = 0; f < F; f++) {
        t->data[2 * f] = (float)f;
        t->data[2 * f + 1] = (float)(f % 4);
        m->weights[f * J + 0] = (float)f / 10.0f;
        m->weights[f * J + 1] = 1.0f - (float)f / 20.0f;
        m->weights[f * J + 2] = 1.0f;
    }
    return FG_OK;
oom:
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

static void src_destroy(void *inst, const fg_host *h) {
    (void)inst;
    (void)h;
}

static const fg_node_desc node =
    FG_NODE("test.source", 1, 0, "Test source", "test", "Known tracks and motions for tests.", FG_NODE_PARAMS(params),
            FG_NODE_OUTPUTS(outputs), .create = src_create, .process = src_process, .destroy = src_destroy);
static const fg_node_desc *const nodes[] = {&node};
FG_PLUGIN("test.source", "1.0.0", "Test source for the out-of-tree SDK test", nodes, 1, NULL, 0);
