/* cxx_plugin: a plugin written in C++ against the installed SDK, using
 * every descriptor macro.  Built as C++11 (fields by position) and C++20
 * (designated; g++ -Wextra then wants every field named, in order): both
 * must describe the same node, and pass check-plugin.
 *   cxx.params/1: track -> track, its channels times `gains`; every param
 *   type declared. */
#include <facegraph/plugin.h>

#include <cstring>

static const char *const modes[] = {"fast", "exact", NULL};

static const fg_param_desc params[] = {
    FG_PARAM_FLOAT("gain", "0.5", 0, 10, "x", "A float."),
    FG_PARAM_INT("window", "5", 1, 99, "frames", "An int."),
    FG_PARAM_BOOL("loop", "false", "A bool."),
    FG_PARAM_ENUM("mode", "exact", modes, "An enum."),
    FG_PARAM_STRING("voice", "en-us", "A string."),
    FG_PARAM_PATH("data", "", "A path; empty: none."),
    FG_PARAM_OUTPUT("out", "", "An output; empty: none."),
    FG_PARAM_CURVE("curve", "{\"generator\": \"constant\", \"value\": 1}", "A curve."),
    FG_PARAM_LAYOUT("layout", "\"left_right\"", "A layout."),
    FG_PARAM_LIST("gains", "[1, 0.5]", 0, 2, NULL, "A list: gains of the track's channels, the last repeated."),
};
static const fg_port_desc inputs[] = {
    FG_INPUT("track", FG_TYPE_TRACK, "Any track."),
    FG_INPUT_OPTIONAL("extra", FG_TYPE_TRACK, "Unused."),
};
static const fg_port_desc outputs[] = {
    FG_OUTPUT("track", FG_TYPE_TRACK, "The same track."),
};

static int out_of_memory(const fg_host *h) {
    h->error(h, NULL, "out of memory");
    return FG_ENOMEM;
}

static int copy_process(void *, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    const fg_track *a = reinterpret_cast<const fg_track *>(in[0]);
    fg_track *t = reinterpret_cast<fg_track *>(h->buffer_new(h, FG_TYPE_TRACK));
    if (!t) return out_of_memory(h);
    t->fps = a->fps;
    t->frames = a->frames;
    t->channels = a->channels;
    size_t bytes = a->frames * a->channels * sizeof(float);
    t->data = static_cast<float *>(h->buffer_alloc(h, &t->header, bytes ? bytes : 1));
    if (!t->data) return out_of_memory(h);
    if (bytes) std::memcpy(t->data, a->data, bytes);
    const fg_param_value *gains = fg_param(p, "gains");
    double g[8];
    int64_t n = fg_param_list(gains, g, 8);
    if (n < 0 || n != gains->i) {
        h->error(h, "params.gains", "list of %lld numbers read as %lld", (long long)gains->i, (long long)n);
        return FG_EINTERNAL;
    }
    size_t used = n < 8 ? (size_t)n : 8;
    for (size_t f = 0; f < a->frames && used; f++)
        for (size_t c = 0; c < a->channels; c++) t->data[f * a->channels + c] *= (float)g[c < used ? c : used - 1];
    out[0] = &t->header;
    return FG_OK;
}

#if __cplusplus >= 202002L
static const fg_node_desc node = FG_NODE("cxx.params", 1, 0, "C++ params", "test", "Copies a track, channels scaled.",
                                         FG_NODE_PARAMS(params), FG_NODE_INPUTS(inputs), FG_NODE_OUTPUTS(outputs),
                                         .ports = NULL, .validate = NULL, .create = NULL,
                                         .process = copy_process, .destroy = NULL, .start = NULL);
#else
static const fg_node_desc node = {sizeof(fg_node_desc), "cxx.params", 1, 0, "C++ params", "test",
                                  "Copies a track, channels scaled.", FG_COUNT(params), params, FG_COUNT(inputs), inputs,
                                  FG_COUNT(outputs), outputs, NULL, NULL, NULL, copy_process, NULL, NULL};
#endif

static const fg_node_desc *const nodes[] = {&node};
FG_PLUGIN("cxx.plugin", "1.0.0", "A C++ plugin", nodes, 1, NULL, 0);
