/*
 * fuzz_nodes.c — fake node types for the graph fuzzer: every param kind,
 * ranges, enums, optional inputs and param-dependent ports, so validation
 * walks all its paths.  Nothing here runs (the fuzzer only validates).
 */
#include <facegraph/plugin.h>

static int noop_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    h->error(h, NULL, "fuzz nodes do not run");
    return FG_EINVAL;
}

static const char *const modes[] = {"neutral", "happy", "sad", NULL};

static const fg_param_desc src_params[] = {
    {sizeof(fg_param_desc), "frames", FG_PARAM_INT, 0, "40", 1, 1000, "frames", "Clip length.", NULL},
    {sizeof(fg_param_desc), "text", FG_PARAM_STRING, 1, NULL, 1, 0, NULL, "Required text.", NULL},
};
static const fg_port_desc src_out[] = {
    {sizeof(fg_port_desc), "track", FG_TYPE_TRACK, 0, "A track."},
    {sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 0, "A motion."},
    {sizeof(fg_port_desc), "mesh", FG_TYPE_MESH, 0, "A mesh."},
};
static const fg_node_desc src = {
    .struct_size = sizeof(fg_node_desc),
    .id = "fuzz.source",
    .version_major = 1,
    .name = "Source",
    .category = "fuzz",
    .doc = "Outputs of three types.",
    .param_count = 2,
    .params = src_params,
    .output_count = 3,
    .outputs = src_out,
    .process = noop_process,
};

static const fg_param_desc filt_params[] = {
    {sizeof(fg_param_desc), "on", FG_PARAM_BOOL, 0, "true", 1, 0, NULL, "Bool.", NULL},
    {sizeof(fg_param_desc), "gain", FG_PARAM_FLOAT, 0, "0.5", 0, 1, NULL, "Float in [0, 1].", NULL},
    {sizeof(fg_param_desc), "mode", FG_PARAM_ENUM, 0, "\"happy\"", 1, 0, NULL, "Enum.", modes},
    {sizeof(fg_param_desc), "db", FG_PARAM_PATH, 0, "\"\"", 1, 0, NULL, "Input file.", NULL},
    {sizeof(fg_param_desc), "out", FG_PARAM_OUTPUT, 0, "\"x.bin\"", 1, 0, NULL, "Output file.", NULL},
    {sizeof(fg_param_desc), "curve", FG_PARAM_CURVE, 0, "[[0, 0], [1, 1]]", 1, 0, NULL, "Curve.", NULL},
    {sizeof(fg_param_desc), "layout", FG_PARAM_LAYOUT, 0, "\"left_right\"", 1, 0, NULL, "Layout.", NULL},
};
static const fg_port_desc filt_in[] = {
    {sizeof(fg_port_desc), "in", FG_TYPE_TRACK, 0, "Required track."},
    {sizeof(fg_port_desc), "m", FG_TYPE_MOTION, 1, "Optional motion."},
    {sizeof(fg_port_desc), "any", FG_TYPE_ANY, 1, "Anything."},
};
static const fg_port_desc filt_out[] = {{sizeof(fg_port_desc), "out", FG_TYPE_TRACK, 0, "A track."}};
static const fg_node_desc filt = {
    .struct_size = sizeof(fg_node_desc),
    .id = "fuzz.filter",
    .version_major = 1,
    .name = "Filter",
    .category = "fuzz",
    .doc = "Every param kind.",
    .param_count = 7,
    .params = filt_params,
    .input_count = 3,
    .inputs = filt_in,
    .output_count = 1,
    .outputs = filt_out,
    .process = noop_process,
};
/* A second major version of the same id. */
static const fg_node_desc filt2 = {
    .struct_size = sizeof(fg_node_desc),
    .id = "fuzz.filter",
    .version_major = 2,
    .name = "Filter 2",
    .category = "fuzz",
    .doc = "Version 2.",
    .input_count = 1,
    .inputs = filt_in,
    .output_count = 1,
    .outputs = filt_out,
    .process = noop_process,
};

static const char *const dyn_ids[] = {"in0", "in1", "in2", "in3"};
static int dyn_ports(const fg_params *p, fg_port_list *out, const fg_host *h) {
    size_t n = (size_t)fg_param(p, "n")->i;
    out->inputs = h->alloc(h, n * sizeof *out->inputs);
    out->outputs = h->alloc(h, sizeof *out->outputs);
    if (!out->inputs || !out->outputs) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < n; i++)
        out->inputs[i] = (fg_port_desc){sizeof(fg_port_desc), dyn_ids[i], FG_TYPE_MOTION, i > 0, "Motion."};
    out->outputs[0] = (fg_port_desc){sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 0, "Motion."};
    out->input_count = n;
    out->output_count = 1;
    return FG_OK;
}
static int dyn_validate(const fg_params *p, const fg_host *h) {
    if (fg_param(p, "n")->i == 3) {
        h->error(h, "params.n", "three is not allowed");
        return FG_EINVAL;
    }
    return FG_OK;
}
static const fg_param_desc dyn_params[] = {
    {sizeof(fg_param_desc), "n", FG_PARAM_INT, 0, "2", 1, 4, NULL, "Inputs.", NULL},
};
static const fg_node_desc dyn = {
    .struct_size = sizeof(fg_node_desc),
    .id = "fuzz.dyn",
    .version_major = 1,
    .name = "Dynamic",
    .category = "fuzz",
    .doc = "Ports from a param.",
    .param_count = 1,
    .params = dyn_params,
    .ports = dyn_ports,
    .validate = dyn_validate,
    .process = noop_process,
};

static const fg_node_desc *const nodes[] = {&src, &filt, &filt2, &dyn};
FG_PLUGIN("fuzz", "1.0.0", "Fake node types for the graph fuzzer", nodes, 4, NULL, 0);
