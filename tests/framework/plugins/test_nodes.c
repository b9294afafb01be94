/* fg.test: small node types for the framework's own tests.  Each exists to
 * exercise one runtime behaviour; none is useful outside the tests. */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include <facegraph/plugin.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- test.source: a track of frames × channels, data[f][c] = value + f */
static const char *const mode_labels[] = {"flat", "ramp", NULL};
static const fg_param_desc source_params[] = {
    {sizeof(fg_param_desc), "frames", FG_PARAM_INT, 0, "4", 0, 1000000, "frames", "Frames.", NULL},
    {sizeof(fg_param_desc), "channels", FG_PARAM_INT, 0, "2", 1, 64, NULL, "Channels.", NULL},
    {sizeof(fg_param_desc), "value", FG_PARAM_FLOAT, 0, "0.5", -1000, 1000, NULL, "Offset.", NULL},
    {sizeof(fg_param_desc), "label", FG_PARAM_STRING, 0, "\"x\"", 1, 0, NULL,
     "A label; \"warn:TEXT\" logs TEXT as a warning.", NULL},
    {sizeof(fg_param_desc), "noise", FG_PARAM_BOOL, 0, "false", 1, 0, NULL, "Add host->random noise.", NULL},
    {sizeof(fg_param_desc), "mode", FG_PARAM_ENUM, 0, "\"ramp\"", 1, 0, NULL, "Unused enum.", mode_labels},
    {sizeof(fg_param_desc), "file", FG_PARAM_PATH, 0, "\"\"", 1, 0, NULL, "Unused input file.", NULL},
};
static const fg_port_desc track_out[] = {{sizeof(fg_port_desc), "out", FG_TYPE_TRACK, 0, "The track."}};

static int source_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)in;
    size_t frames = (size_t)fg_param(p, "frames")->i, ch = (size_t)fg_param(p, "channels")->i;
    const char *label = fg_param(p, "label")->s;
    if (strncmp(label, "warn:", 5) == 0) h->log(h, FG_LOG_WARN, "%s", label + 5);
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    t->fps = 100;
    t->frames = frames;
    t->channels = ch;
    t->data = h->buffer_alloc(h, &t->header, frames * ch * sizeof(float));
    if (!t->data) return FG_ENOMEM;
    for (size_t f = 0; f < frames; f++)
        for (size_t c = 0; c < ch; c++) {
            float v = (float)(fg_param(p, "value")->f + (double)f);
            if (fg_param(p, "noise")->b) v += (float)(h->random(h) >> 40) / (float)(1 << 24);
            t->data[f * ch + c] = v;
        }
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc source_node = {sizeof(fg_node_desc),
                                         "test.source",
                                         1,
                                         0,
                                         "Source",
                                         "test",
                                         "A test track.",
                                         7,
                                         source_params,
                                         0,
                                         NULL,
                                         1,
                                         track_out,
                                         NULL,
                                         NULL,
                                         NULL,
                                         source_process,
                                         NULL,
                                         NULL};

/* ---- test.scale: out = in × factor; counts its runs in an env-visible file */
static const fg_param_desc scale_params[] = {
    {sizeof(fg_param_desc), "factor", FG_PARAM_FLOAT, 0, "2", -100, 100, NULL, "Factor.", NULL},
};
static const fg_port_desc track_in[] = {{sizeof(fg_port_desc), "in", FG_TYPE_TRACK, 0, "A track."}};

static int scale_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    const fg_track *a = (const fg_track *)in[0];
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    *t = (fg_track){t->header, a->fps, a->frames, a->channels, NULL, NULL};
    t->data = h->buffer_alloc(h, &t->header, a->frames * a->channels * sizeof(float));
    if (!t->data) return FG_ENOMEM;
    for (size_t i = 0; i < a->frames * a->channels; i++) t->data[i] = a->data[i] * (float)fg_param(p, "factor")->f;
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc scale_node = {sizeof(fg_node_desc),
                                        "test.scale",
                                        1,
                                        0,
                                        "Scale",
                                        "test",
                                        "Multiplies a track.",
                                        1,
                                        scale_params,
                                        1,
                                        track_in,
                                        1,
                                        track_out,
                                        NULL,
                                        NULL,
                                        NULL,
                                        scale_process,
                                        NULL,
                                        NULL};

/* ---- test.fail: always fails with a message naming its param */
static const fg_param_desc fail_params[] = {
    {sizeof(fg_param_desc), "message", FG_PARAM_STRING, 0, "\"deliberate failure\"", 1, 0, NULL, "Message.", NULL},
    {sizeof(fg_param_desc), "silent", FG_PARAM_BOOL, 0, "false", 1, 0, NULL, "Fail without a message.", NULL},
};
static const fg_port_desc track_in_opt[] = {{sizeof(fg_port_desc), "in", FG_TYPE_TRACK, 1, "A track."}};

static int fail_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)in;
    /* Make a buffer first: the host must free it after the failure. */
    out[0] = h->buffer_new(h, FG_TYPE_TRACK);
    if (!fg_param(p, "silent")->b) h->error(h, NULL, "%s", fg_param(p, "message")->s);
    return FG_EIO;
}

static const fg_node_desc fail_node = {
    sizeof(fg_node_desc), "test.fail", 1,         0,    "Fail", "test", "Always fails.", 2,    fail_params, 1,
    track_in_opt,         1,           track_out, NULL, NULL,   NULL,   fail_process,    NULL, NULL};

/* ---- test.cancel: asks for cancellation (as ^C would) and honours it */
static int cancel_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    for (int i = 0; i <= 100; i++) {
        if (i == 50) raise(SIGINT); /* the user presses ^C half way */
        if (h->progress(h, i / 100.0)) {
            h->error(h, NULL, "cancelled at %d%%", i);
            return FG_ECANCELED;
        }
    }
    h->error(h, NULL, "progress() never reported the cancellation");
    return FG_EINTERNAL;
}

static const fg_node_desc cancel_node = {sizeof(fg_node_desc),
                                         "test.cancel",
                                         1,
                                         0,
                                         "Cancel",
                                         "test",
                                         "Cancels itself.",
                                         0,
                                         NULL,
                                         1,
                                         track_in_opt,
                                         1,
                                         track_out,
                                         NULL,
                                         NULL,
                                         NULL,
                                         cancel_process,
                                         NULL,
                                         NULL};

/* ---- test.writer: writes PATH; with fail=true fails half way */
static const fg_param_desc writer_params[] = {
    {sizeof(fg_param_desc), "path", FG_PARAM_OUTPUT, 1, NULL, 1, 0, NULL, "Output file.", NULL},
    {sizeof(fg_param_desc), "fail", FG_PARAM_BOOL, 0, "false", 1, 0, NULL, "Fail after writing half.", NULL},
    {sizeof(fg_param_desc), "hold_ms", FG_PARAM_INT, 0, "0", 0, 60000, "ms",
     "Keep the output open this long before committing it (a run to interrupt).", NULL},
};

static int writer_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)out;
    const char *path = fg_param(p, "path")->s;
    const char *tmp = h->output_begin(h, path);
    if (!tmp) return FG_EIO;
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        h->error(h, NULL, "cannot open %s", tmp);
        return FG_EIO;
    }
    const fg_track *t = (const fg_track *)in[0];
    fprintf(f, "frames %zu\n", t ? t->frames : 0);
    fclose(f);
    if (fg_param(p, "fail")->b) {
        h->error(h, NULL, "failed after writing half of %s", path);
        return FG_EIO; /* leaves the output open: the host must remove it */
    }
    for (int64_t left = fg_param(p, "hold_ms")->i; left > 0; left -= 10) {
        struct timespec ts = {0, 10 * 1000000L};
        nanosleep(&ts, NULL);
        if (h->progress(h, 0.5)) {
            h->error(h, NULL, "cancelled while holding %s", path);
            return FG_ECANCELED;
        }
    }
    return h->output_commit(h, path);
}

static const fg_node_desc writer_node = {sizeof(fg_node_desc),
                                         "test.writer",
                                         1,
                                         0,
                                         "Writer",
                                         "test",
                                         "Writes a file.",
                                         3,
                                         writer_params,
                                         1,
                                         track_in_opt,
                                         0,
                                         NULL,
                                         NULL,
                                         NULL,
                                         NULL,
                                         writer_process,
                                         NULL,
                                         NULL};

/* ---- test.mix: ports from a param, and its own validate() */
static const fg_param_desc mix_params[] = {
    {sizeof(fg_param_desc), "regions", FG_PARAM_INT, 0, "2", 1, 8, NULL, "Number of inputs.", NULL},
    {sizeof(fg_param_desc), "layout", FG_PARAM_LAYOUT, 0, "{\"split\": \"x\", \"joint\": 0.1}", 1, 0, NULL,
     "A layout: {\"split\": \"x\"|\"y\", \"joint\": number in [0, 0.5]}.", NULL},
};
static const char *const region_ids[] = {"r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7"};

static int mix_ports(const fg_params *p, fg_port_list *out, const fg_host *h) {
    size_t n = (size_t)fg_param(p, "regions")->i;
    out->inputs = h->alloc(h, n * sizeof(fg_port_desc));
    out->outputs = h->alloc(h, sizeof(fg_port_desc));
    if (!out->inputs || !out->outputs) return FG_ENOMEM;
    for (size_t i = 0; i < n; i++)
        out->inputs[i] = (fg_port_desc){sizeof(fg_port_desc), h->strdup(h, region_ids[i]), FG_TYPE_TRACK, i > 0, NULL};
    out->outputs[0] = (fg_port_desc){sizeof(fg_port_desc), "out", FG_TYPE_TRACK, 0, NULL};
    out->input_count = n;
    out->output_count = 1;
    return FG_OK;
}

/* A tiny reader of the layout JSON text, enough for the test. */
static int mix_validate(const fg_params *p, const fg_host *h) {
    const char *s = fg_param(p, "layout")->s;
    const char *j = strstr(s, "\"joint\":");
    if (!j) {
        h->error(h, "params.layout", "layout needs a \"joint\"");
        return FG_EINVAL;
    }
    char *end;
    double v = strtod(j + 8, &end);
    if (end == j + 8 || v < 0 || v > 0.5) {
        h->error(h, "params.layout.joint", "expected number in [0, 0.5], got %.*s", (int)(strcspn(j + 8, ",}")), j + 8);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int mix_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    size_t n = (size_t)fg_param(p, "regions")->i;
    const fg_track *a = (const fg_track *)in[0];
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    *t = (fg_track){t->header, a->fps, a->frames, a->channels, NULL, NULL};
    t->data = h->buffer_alloc(h, &t->header, a->frames * a->channels * sizeof(float));
    if (!t->data) return FG_ENOMEM;
    for (size_t r = 0; r < n; r++) {
        const fg_track *b = (const fg_track *)in[r];
        if (!b) continue;
        for (size_t i = 0; i < a->frames * a->channels && i < b->frames * b->channels; i++) t->data[i] += b->data[i];
    }
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc mix_node = {sizeof(fg_node_desc),
                                      "test.mix",
                                      1,
                                      0,
                                      "Mix",
                                      "test",
                                      "Sums its region inputs.",
                                      2,
                                      mix_params,
                                      0,
                                      NULL,
                                      1,
                                      track_out,
                                      mix_ports,
                                      mix_validate,
                                      NULL,
                                      mix_process,
                                      NULL,
                                      NULL};

/* ---- test.badout: claims 3 frames but gives no data */
static int badout_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    t->fps = 100;
    t->frames = 3;
    t->channels = 2;
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc badout_node = {sizeof(fg_node_desc),
                                         "test.badout",
                                         1,
                                         0,
                                         "Bad output",
                                         "test",
                                         "Returns an inconsistent track.",
                                         0,
                                         NULL,
                                         0,
                                         NULL,
                                         1,
                                         track_out,
                                         NULL,
                                         NULL,
                                         NULL,
                                         badout_process,
                                         NULL,
                                         NULL};

/* ---- test.phones / test.text: structured buffers for the probe */
static const fg_port_desc ph_out[] = {{sizeof(fg_port_desc), "phonemes", FG_TYPE_PHONEMES, 0, NULL},
                                      {sizeof(fg_port_desc), "motion", FG_TYPE_MOTION, 0, NULL}};

static int phones_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    fg_phonemes *ph = (fg_phonemes *)h->buffer_new(h, FG_TYPE_PHONEMES);
    fg_motion *m = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!ph || !m) return FG_ENOMEM;
    static const char *const sym[] = {"", "h", "aɪ", ""};
    static const int cls[] = {FG_PH_PAUSE, FG_PH_H, FG_PH_DIPHTHONG, FG_PH_PAUSE};
    ph->count = 4;
    ph->duration = 0.4;
    ph->items = h->buffer_alloc(h, &ph->header, 4 * sizeof *ph->items);
    if (!ph->items) return FG_ENOMEM;
    for (int i = 0; i < 4; i++)
        ph->items[i] = (fg_phoneme){h->buffer_strdup(h, &ph->header, sym[i]), i * 0.1, (i + 1) * 0.1, cls[i],
                                    cls[i] == FG_PH_PAUSE ? -1 : 0};
    ph->text = h->buffer_strdup(h, &ph->header, "Hi");
    m->space = FG_SPACE_MARKERS;
    m->fps = 100;
    m->frames = 3;
    m->shape_count = 2;
    m->dim = 6;
    m->shapes = h->buffer_alloc(h, &m->header, 12 * sizeof(float));
    m->weights = h->buffer_alloc(h, &m->header, 6 * sizeof(float));
    if (!m->shapes || !m->weights) return FG_ENOMEM;
    for (int i = 0; i < 12; i++) m->shapes[i] = (float)i;
    for (int i = 0; i < 6; i++) m->weights[i] = 0.25f * (float)i;
    out[0] = &ph->header;
    out[1] = &m->header;
    return FG_OK;
}

static const fg_node_desc phones_node = {sizeof(fg_node_desc),
                                         "test.phones",
                                         1,
                                         0,
                                         "Phonemes",
                                         "test",
                                         "Fixed phonemes and a motion.",
                                         0,
                                         NULL,
                                         0,
                                         NULL,
                                         2,
                                         ph_out,
                                         NULL,
                                         NULL,
                                         NULL,
                                         phones_process,
                                         NULL,
                                         NULL};

/* ---- test.slow: long work — progress over `steps` steps of `ms` each,
 * one log line half way (the runner's progress bar must survive it) */
static const fg_param_desc slow_params[] = {
    {sizeof(fg_param_desc), "steps", FG_PARAM_INT, 0, "20", 1, 1000, NULL, "Progress steps.", NULL},
    {sizeof(fg_param_desc), "ms", FG_PARAM_INT, 0, "20", 0, 1000, "ms", "Time per step.", NULL},
};

static int slow_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)in;
    (void)out;
    int steps = (int)fg_param(p, "steps")->i, ms = (int)fg_param(p, "ms")->i;
    for (int i = 1; i <= steps; i++) {
        struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
        if (i == steps / 2) h->log(h, FG_LOG_INFO, "half way");
        if (h->progress(h, (double)i / steps)) return FG_ECANCELED;
    }
    return FG_OK;
}

static const fg_node_desc slow_node = {sizeof(fg_node_desc),
                                       "test.slow",
                                       1,
                                       0,
                                       "Slow",
                                       "test",
                                       "Takes its time, reporting progress.",
                                       2,
                                       slow_params,
                                       0,
                                       NULL,
                                       0,
                                       NULL,
                                       NULL,
                                       NULL,
                                       NULL,
                                       slow_process,
                                       NULL,
                                       NULL};

/* ---- test.reader: a track of the bytes of a file its STRING param names
 * (as a plugin's data file would be: no PATH param, so the host learns of
 * it through depends_on_file).  A missing file gives an empty track. */
static const fg_param_desc reader_params[] = {
    {sizeof(fg_param_desc), "data", FG_PARAM_STRING, 0, "\"\"", 1, 0, NULL, "The file read.", NULL},
};

static int reader_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                          const fg_host *h) {
    (void)inst;
    (void)in;
    const char *path = fg_param(p, "data")->s;
    if (FG_HOST_HAS(h, depends_on_file)) h->depends_on_file(h, path);
    unsigned char bytes[256];
    size_t n = 0;
    FILE *f = fopen(path, "rb");
    if (f) {
        n = fread(bytes, 1, sizeof bytes, f);
        fclose(f);
    }
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    t->fps = 100;
    t->frames = n;
    t->channels = 1;
    t->data = h->buffer_alloc(h, &t->header, (n ? n : 1) * sizeof(float));
    if (!t->data) return FG_ENOMEM;
    for (size_t i = 0; i < n; i++) t->data[i] = bytes[i];
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc reader_node = {sizeof(fg_node_desc),
                                         "test.reader",
                                         1,
                                         0,
                                         "Reader",
                                         "test",
                                         "Reads a file no PATH param names.",
                                         1,
                                         reader_params,
                                         0,
                                         NULL,
                                         1,
                                         track_out,
                                         NULL,
                                         NULL,
                                         NULL,
                                         reader_process,
                                         NULL,
                                         NULL};

/* ---- test.list: its LIST param as a one-channel track, an element a frame */
static const fg_param_desc list_params[] = {
    FG_PARAM_LIST("values", "[0.5, -1, 2]", -10, 10, NULL, "The numbers to output."),
};
static const fg_port_desc list_out[] = {
    FG_OUTPUT("out", FG_TYPE_TRACK, "values, one per frame."),
};
static int list_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)in;
    const fg_param_value *v = fg_param(p, "values");
    int64_t n = fg_param_list(v, NULL, 0);
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (n != v->i || !t) {
        h->error(h, NULL, "list of %lld numbers read as %lld", (long long)v->i, (long long)n);
        return FG_EINTERNAL;
    }
    double *x = h->alloc(h, (size_t)(n ? n : 1) * sizeof *x);
    t->data = h->buffer_alloc(h, &t->header, (size_t)(n ? n : 1) * sizeof(float));
    if (!x || !t->data) {
        h->free(h, x);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    fg_param_list(v, x, (size_t)n);
    for (int64_t k = 0; k < n; k++) t->data[k] = (float)x[k];
    h->free(h, x);
    t->fps = 100;
    t->frames = (size_t)n;
    t->channels = 1;
    out[0] = &t->header;
    return FG_OK;
}
static const fg_node_desc list_node =
    FG_NODE("test.list", 1, 0, "List", "test", "A LIST param as a track.", FG_NODE_PARAMS(list_params),
            FG_NODE_OUTPUTS(list_out), .process = list_process);

/* ---- test.early: a source with start (ABI 1.5); out[f] = 1 + f when
 * process() got the instance start() made, f otherwise */
static const fg_param_desc early_params[] = {
    FG_PARAM_INT("frames", "3", 1, 1000, "frames", "Frames."),
    FG_PARAM_BOOL("refuse", "false", "start() fails: the node runs the usual way."),
};

typedef struct early_job {
    unsigned magic;
    int frames;
} early_job;
#define EARLY_MAGIC 0xea51u

static int early_start(const fg_params *p, void **inst, const fg_host *h) {
    if (fg_param(p, "refuse")->b) {
        h->error(h, NULL, "refused to start early");
        return FG_EINVAL;
    }
    early_job *j = h->alloc(h, sizeof *j); /* freed by destroy, collected or not */
    if (!j) return FG_ENOMEM;
    *j = (early_job){EARLY_MAGIC, (int)fg_param(p, "frames")->i};
    *inst = j;
    return FG_OK;
}

static void early_destroy(void *inst, const fg_host *h) { h->free(h, inst); }

static int early_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)in;
    const early_job *j = inst;
    int started = j && j->magic == EARLY_MAGIC && j->frames == (int)fg_param(p, "frames")->i;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    size_t frames = (size_t)fg_param(p, "frames")->i;
    if (!t || !(t->data = h->buffer_alloc(h, &t->header, frames * sizeof(float)))) return FG_ENOMEM;
    t->fps = 100;
    t->frames = frames;
    t->channels = 1;
    for (size_t f = 0; f < frames; f++) t->data[f] = (float)f + (started ? 1.0f : 0.0f);
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc early_node =
    FG_NODE("test.early", 1, 0, "Early", "test", "A source whose start() prepares what process() reads.",
            FG_NODE_PARAMS(early_params), FG_NODE_OUTPUTS(track_out), .process = early_process,
            .destroy = early_destroy, .start = early_start);

/* test.early_old: the same, described as a plugin built before ABI 1.5
 * does it (its struct_size ends before start): the host never calls the
 * start it cannot know of. */
static const fg_node_desc early_old_node = {
    .struct_size = offsetof(fg_node_desc, start),
    .id = "test.early_old",
    .version_major = 1,
    .name = "Early (ABI 1.4)",
    .category = "test",
    .doc = "test.early with a descriptor of ABI 1.4.",
    FG_NODE_PARAMS(early_params),
    FG_NODE_OUTPUTS(track_out),
    .process = early_process,
    .destroy = early_destroy,
    .start = early_start,
};

static const fg_node_desc *const nodes[] = {&source_node, &scale_node,  &fail_node,     &cancel_node, &writer_node,
                                            &mix_node,    &badout_node, &phones_node,   &slow_node,   &reader_node,
                                            &list_node,   &early_node,  &early_old_node};

/* ---- `facegraph testcmd ARGS...`: echoes its args; exit 2 without any */
static int testcmd_main(int argc, char **argv, const fg_host *h) {
    if (argc < 2) {
        h->error(h, NULL, "usage: facegraph testcmd WORD...");
        return 2;
    }
    for (int i = 1; i < argc; i++) printf("%s%s", argv[i], i + 1 < argc ? " " : "\n");
    h->log(h, FG_LOG_INFO, "echoed %d word(s), cache at %s", argc - 1, h->cache_dir(h));
    return 0;
}

static const fg_command_desc testcmd = {sizeof(fg_command_desc), "testcmd", "Echo words (framework test)",
                                        testcmd_main};
static const fg_command_desc *const commands[] = {&testcmd};

FG_PLUGIN("fg.test", "1.0.0", "Node types for the framework tests", nodes, sizeof nodes / sizeof *nodes, commands, 1);
