/*
 * oot_motion.c — two motion stages written from docs/plugin-guide.md and
 * <facegraph/plugin.h> alone, as a third-party author would:
 *
 *   oot.motion.stack/1  `count` motion inputs motion0..motion<count-1>
 *                       (ports that depend on a param; motion0 required,
 *                       the others optional) → one motion holding all the
 *                       connected inputs' shapes side by side, every
 *                       weight times `gain`.  Inputs must agree in space,
 *                       dim, frames and fps, or the node fails (exit 1).
 *   oot.motion.ease/1   motion → motion, each weight low-passed over time:
 *                       y[0] = w[0], y[f] = y[f-1] + a (w[f] - y[f-1]),
 *                       a = 1 - exp(-1 / (tau · fps)); tau = 0 copies.
 *   oot.motion.csv/1    a sink: the weights as CSV (one row per frame),
 *                       written atomically under --out.
 * and a runner command, `facegraph oot_csv_rows FILE`, that counts a CSV
 * file's rows.
 */
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int mul_size(size_t a, size_t b, size_t *out) {
    if (a && b > SIZE_MAX / a) return -1;
    *out = a * b;
    return 0;
}

/* ---------------- oot.motion.stack ---------------- */
static const fg_param_desc stack_params[] = {
    FG_PARAM_INT("count", "2", 1, 8, "inputs", "How many motion inputs the node has."),
    FG_PARAM_FLOAT("gain", "1", 0, 4, NULL, "Scales every weight."),
};
/* The ports for the default params, for `facegraph inspect` only: the host
 * asks stack_ports for a graph's real ports. */
static const fg_port_desc stack_default_in[] = {
    FG_INPUT("motion0", FG_TYPE_MOTION, "A motion to stack."),
    FG_INPUT_OPTIONAL("motion1", FG_TYPE_MOTION, "A motion to stack."),
};
static const fg_port_desc stack_out[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION, "All inputs' shapes."),
};

static int stack_ports(const fg_params *p, fg_port_list *out, const fg_host *h) {
    size_t n = (size_t)fg_param(p, "count")->i;
    out->inputs = h->alloc(h, n * sizeof *out->inputs);
    out->outputs = h->alloc(h, sizeof *out->outputs);
    if (!out->inputs || !out->outputs) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < n; i++) {
        char id[32];
        snprintf(id, sizeof id, "motion%zu", i);
        char *sid = h->strdup(h, id);
        if (!sid) {
            h->error(h, NULL, "out of memory");
            return FG_ENOMEM;
        }
        out->inputs[i] = stack_default_in[i > 0]; /* motion0 required, the rest optional */
        out->inputs[i].id = sid;
    }
    out->outputs[0] = stack_out[0];
    out->input_count = n;
    out->output_count = 1;
    return FG_OK;
}

static int stack_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    size_t n = (size_t)fg_param(p, "count")->i;
    float gain = (float)fg_param(p, "gain")->f;
    const fg_motion *first = (const fg_motion *)in[0];
    size_t J = 0;
    for (size_t i = 0; i < n; i++) {
        const fg_motion *m = (const fg_motion *)in[i];
        if (!m) continue;
        if (m->space != first->space || m->dim != first->dim || m->frames != first->frames || m->fps != first->fps) {
            h->error(h, NULL,
                     "input motion%zu: %zu frames, dim %zu, space %d; motion0 has %zu frames, dim %zu, space %d", i,
                     m->frames, m->dim, m->space, first->frames, first->dim, first->space);
            return FG_EINVAL;
        }
        J += m->shape_count;
    }
    fg_motion *o = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!o) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &o->header;
    o->space = first->space;
    o->fps = first->fps;
    o->frames = first->frames;
    o->dim = first->dim;
    o->shape_count = J;
    size_t ns, nw;
    if (mul_size(J, o->dim, &ns) || mul_size(J, o->frames, &nw) || ns > SIZE_MAX / sizeof(float) ||
        nw > SIZE_MAX / sizeof(float)) {
        h->error(h, NULL, "motion too large");
        return FG_EINVAL;
    }
    o->shapes = h->buffer_alloc(h, &o->header, (ns ? ns : 1) * sizeof(float));
    o->weights = h->buffer_alloc(h, &o->header, (nw ? nw : 1) * sizeof(float));
    const char **names = h->buffer_alloc(h, &o->header, (J ? J : 1) * sizeof *names);
    if (!o->shapes || !o->weights || !names) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    size_t j0 = 0;
    for (size_t i = 0; i < n; i++) {
        const fg_motion *m = (const fg_motion *)in[i];
        if (!m) continue;
        if (m->shape_count) memcpy(o->shapes + j0 * o->dim, m->shapes, m->shape_count * o->dim * sizeof(float));
        for (size_t f = 0; f < o->frames; f++)
            for (size_t j = 0; j < m->shape_count; j++)
                o->weights[f * J + j0 + j] = gain * m->weights[f * m->shape_count + j];
        for (size_t j = 0; j < m->shape_count; j++) {
            char nm[64];
            snprintf(nm, sizeof nm, "in%zu.%s", i, m->shape_names && m->shape_names[j] ? m->shape_names[j] : "shape");
            names[j0 + j] = h->buffer_strdup(h, &o->header, nm);
            if (!names[j0 + j]) {
                h->error(h, NULL, "out of memory");
                return FG_ENOMEM;
            }
        }
        j0 += m->shape_count;
    }
    o->shape_names = names;
    return FG_OK;
}

static const fg_node_desc stack_node =
    FG_NODE("oot.motion.stack", 1, 0, "Stack motions", "motion",
            "Puts the shapes of several motions side by side; motion0 is required, the others optional.",
            FG_NODE_PARAMS(stack_params), FG_NODE_INPUTS(stack_default_in), FG_NODE_OUTPUTS(stack_out),
            .ports = stack_ports, .process = stack_process);

/* ---------------- oot.motion.ease ---------------- */
static const fg_param_desc ease_params[] = {
    FG_PARAM_FLOAT("tau", "0.05", 0, 2, "s", "Time constant of the low-pass; 0 copies the motion."),
};
static const fg_port_desc ease_in[] = {
    FG_INPUT("motion", FG_TYPE_MOTION, "Motion to ease."),
};
static const fg_port_desc ease_out[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION, "Eased motion."),
};

static int ease_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    const fg_motion *m = (const fg_motion *)in[0];
    double tau = fg_param(p, "tau")->f;
    fg_motion *o = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!o) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    out[0] = &o->header;
    o->space = m->space;
    o->fps = m->fps;
    o->frames = m->frames;
    o->shape_count = m->shape_count;
    o->dim = m->dim;
    size_t J = m->shape_count, ns, nw;
    if (mul_size(J, m->dim, &ns) || mul_size(J, m->frames, &nw)) {
        h->error(h, NULL, "motion too large");
        return FG_EINVAL;
    }
    o->shapes = h->buffer_alloc(h, &o->header, (ns ? ns : 1) * sizeof(float));
    o->weights = h->buffer_alloc(h, &o->header, (nw ? nw : 1) * sizeof(float));
    if (!o->shapes || !o->weights) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    if (ns) memcpy(o->shapes, m->shapes, ns * sizeof(float));
    if (m->shape_names) {
        const char **names = h->buffer_alloc(h, &o->header, (J ? J : 1) * sizeof *names);
        if (!names) {
            h->error(h, NULL, "out of memory");
            return FG_ENOMEM;
        }
        for (size_t j = 0; j < J; j++)
            if (m->shape_names[j] && !(names[j] = h->buffer_strdup(h, &o->header, m->shape_names[j]))) {
                h->error(h, NULL, "out of memory");
                return FG_ENOMEM;
            }
        o->shape_names = names;
    }
    double a = tau > 0 ? 1.0 - exp(-1.0 / (tau * m->fps)) : 1.0;
    for (size_t j = 0; j < J; j++) {
        double y = J && m->frames ? m->weights[j] : 0;
        for (size_t f = 0; f < m->frames; f++) {
            y += a * (m->weights[f * J + j] - y);
            o->weights[f * J + j] = (float)y;
        }
        if (h->progress(h, (double)(j + 1) / (double)J)) {
            h->error(h, NULL, "cancelled");
            return FG_ECANCELED;
        }
    }
    return FG_OK;
}

static const fg_node_desc ease_node =
    FG_NODE("oot.motion.ease", 1, 0, "Ease motion", "motion", "Low-passes a motion's weights over time.",
            FG_NODE_PARAMS(ease_params), FG_NODE_INPUTS(ease_in), FG_NODE_OUTPUTS(ease_out), .process = ease_process);

/* ---------------- oot.motion.csv ---------------- */
static const fg_param_desc csv_params[] = {
    FG_PARAM_OUTPUT("out", "weights.csv", "CSV file to write, under the run's output folder; empty: write nothing."),
};
static const fg_port_desc csv_in[] = {
    FG_INPUT("motion", FG_TYPE_MOTION, "Motion whose weights to write."),
};

static int csv_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)out;
    const fg_motion *m = (const fg_motion *)in[0];
    const char *path = fg_param(p, "out")->s;
    if (!*path) return FG_OK;
    const char *tmp = h->output_begin(h, path);
    if (!tmp) return FG_EIO;
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        h->error(h, NULL, "cannot write %s", path);
        h->output_abort(h, path);
        return FG_EIO;
    }
    size_t J = m->shape_count;
    for (size_t fr = 0; fr < m->frames; fr++) {
        for (size_t j = 0; j < J; j++) fprintf(f, "%s%.9g", j ? "," : "", (double)m->weights[fr * J + j]);
        fputc('\n', f);
    }
    if (fclose(f) != 0) {
        h->error(h, NULL, "cannot write %s", path);
        h->output_abort(h, path);
        return FG_EIO;
    }
    h->log(h, FG_LOG_INFO, "wrote %zu rows of %zu weights", m->frames, J);
    return h->output_commit(h, path);
}

static const fg_node_desc csv_node =
    FG_NODE("oot.motion.csv", 1, 0, "Motion weights as CSV", "output", "Writes a motion's weights, one row per frame.",
            FG_NODE_PARAMS(csv_params), FG_NODE_INPUTS(csv_in), .process = csv_process);

/* ---------------- facegraph oot_csv_rows FILE ---------------- */
static int rows_main(int argc, char **argv, const fg_host *h) {
    if (argc != 2) {
        h->error(h, NULL, "usage: facegraph %s FILE.csv", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        h->error(h, NULL, "cannot read %s", argv[1]);
        return 2;
    }
    size_t rows = 0;
    int c;
    while ((c = fgetc(f)) != EOF) rows += c == '\n';
    fclose(f);
    h->log(h, FG_LOG_INFO, "%s: %zu rows", argv[1], rows);
    return 0;
}
static const fg_command_desc rows_cmd = {sizeof(fg_command_desc), "oot_csv_rows", "Count the rows of a CSV file",
                                         rows_main};
static const fg_command_desc *const commands[] = {&rows_cmd};

static const fg_node_desc *const nodes[] = {&stack_node, &ease_node, &csv_node};
FG_PLUGIN("oot.motion", "1.0.0", "Motion stacking, easing and CSV output", nodes, 3, commands, 1);
