/* old_minor: a plugin built against the SDK header of ABI 1.2 (kept beside
 * it in include/, as released), before the descriptor macros, LIST params
 * and curve_eval.  A host of a later minor must load, check and run it
 * unchanged.
 *   old.offset/1: track -> track + offset; a CURVE param it never reads, a
 *   1.2 host service (depends_on_env) used behind FG_HOST_HAS. */
#include <facegraph/plugin.h>

#if FG_ABI_MINOR != 2
#error "old_minor.c must be built against the ABI 1.2 header"
#endif

static const fg_param_desc params[] = {
    {sizeof(fg_param_desc), "offset", FG_PARAM_FLOAT, 0, "0.5", -10, 10, NULL, "Added to every sample.", NULL},
    {sizeof(fg_param_desc), "curve", FG_PARAM_CURVE, 0, "{\"generator\": \"constant\", \"value\": 1}", 1, 0, NULL,
     "Unused: a CURVE param as ABI 1.2 knew it.", NULL},
};
static const fg_port_desc inputs[] = {
    {sizeof(fg_port_desc), "in", FG_TYPE_TRACK, 0, "A track."},
};
static const fg_port_desc outputs[] = {
    {sizeof(fg_port_desc), "out", FG_TYPE_TRACK, 0, "in + offset."},
};

static int offset_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    const fg_track *src = (const fg_track *)in[0];
    if (FG_HOST_HAS(h, depends_on_env) && h->depends_on_env(h, "OLD_MINOR_UNUSED") != FG_OK) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    fg_track *dst = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    size_t n = src->frames * src->channels;
    if (!dst || !(dst->data = h->buffer_alloc(h, &dst->header, (n ? n : 1) * sizeof(float)))) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    dst->fps = src->fps;
    dst->frames = src->frames;
    dst->channels = src->channels;
    float d = (float)fg_param(p, "offset")->f;
    for (size_t i = 0; i < n; i++) dst->data[i] = src->data[i] + d;
    out[0] = &dst->header;
    return FG_OK;
}

static const fg_node_desc node = {sizeof(fg_node_desc),
                                  "old.offset",
                                  1,
                                  0,
                                  "Offset (ABI 1.2)",
                                  "test",
                                  "Adds a constant to a track.",
                                  2,
                                  params,
                                  1,
                                  inputs,
                                  1,
                                  outputs,
                                  NULL,
                                  NULL,
                                  NULL,
                                  offset_process,
                                  NULL};
static const fg_node_desc *const nodes[] = {&node};
FG_PLUGIN("old.minor", "1.0.0", "A plugin built with the ABI 1.2 header", nodes, 1, NULL, 0);
