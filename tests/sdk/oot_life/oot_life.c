/* oot_life: docs/plugin-guide.md §7.2, built against the installed SDK.
 *   oot.blink/1     markers + phonemes -> a marker-space motion layer that
 *                   lowers the upper-lid markers once a second
 *   oot.loudness/1  audio -> a loudness track (RMS per frame, 0..1) for
 *                   fg.intensity.curve's `control` input */
#include <facegraph/plugin.h>

#include <math.h>
#include <string.h>

#define PORT(...) \
    { .struct_size = sizeof(fg_port_desc), __VA_ARGS__ }
#define PD(...) \
    { .struct_size = sizeof(fg_param_desc), __VA_ARGS__ }

static const fg_param_desc fps_param[] = {
    PD(.id = "fps", .type = FG_PARAM_FLOAT, .default_json = "100", .min = 1, .max = 1000, .unit = "Hz",
       .doc = "Frame rate of the output (match the speech motion's)."),
};

/* ---- oot.blink/1: one shape (upper-lid markers down 8 mm), a weight per frame. */
static const fg_port_desc blink_in[] = {
    PORT(.id = "markers", .type = FG_TYPE_MARKERS, .doc = "The capture layout (fg.head.default's markers)."),
    PORT(.id = "phonemes", .type = FG_TYPE_PHONEMES, .doc = "The speech, for its length."),
};
static const fg_port_desc blink_out[] = {
    PORT(.id = "motion", .type = FG_TYPE_MOTION, .doc = "Marker-space layer for the deformer's layer_N."),
};

static int blink_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    const fg_markers *mk = (const fg_markers *)in[0];
    const fg_phonemes *ph = (const fg_phonemes *)in[1];
    double fps = fg_param(p, "fps")->f;
    size_t F = (size_t)floor(ph->duration * fps + 1e-9) + 1, K = mk->count;
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!mo) return FG_ENOMEM;
    mo->space = FG_SPACE_MARKERS;
    mo->fps = fps;
    mo->frames = F;
    mo->shape_count = 1;
    mo->dim = 3 * K;
    mo->shapes = h->buffer_alloc(h, &mo->header, 3 * K * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, F * sizeof(float));
    if (!mo->shapes || !mo->weights) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t k = 0; k < K; k++)
        if (mk->groups[k] == FG_MG_EYELID && strstr(mk->names[k], "upper")) mo->shapes[3 * k + 1] = -8.0f;
    for (size_t f = 0; f < F; f++) {
        double t = fmod((double)f / fps, 1.0) - 0.5; /* a blink in the middle of every second */
        mo->weights[f] = (float)(fabs(t) < 0.1 ? 0.5 + 0.5 * cos(t * 3.14159265 / 0.1) : 0.0);
    }
    out[0] = &mo->header;
    return FG_OK;
}

static const fg_node_desc blink_node = {
    .struct_size = sizeof(fg_node_desc),
    .id = "oot.blink",
    .version_major = 1,
    .name = "Blink layer",
    .category = "life",
    .doc = "Lowers the upper-lid markers once a second: a marker-space motion layer.",
    .param_count = 1,
    .params = fps_param,
    .input_count = 2,
    .inputs = blink_in,
    .output_count = 1,
    .outputs = blink_out,
    .process = blink_process,
};

/* ---- oot.loudness/1: RMS of the audio per frame, scaled so the loudest frame is 1. */
static const fg_port_desc loud_in[] = {PORT(.id = "audio", .type = FG_TYPE_AUDIO, .doc = "Speech audio.")};
static const fg_port_desc loud_out[] = {PORT(.id = "loudness", .type = FG_TYPE_TRACK, .doc = "0..1 per frame.")};
static const char *const loud_names[] = {"loudness"};

static int loud_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    const fg_audio *a = (const fg_audio *)in[0];
    double fps = fg_param(p, "fps")->f;
    if (a->sample_rate <= 0) {
        h->error(h, "inputs.audio", "sample rate %d Hz", a->sample_rate);
        return FG_EINVAL;
    }
    size_t F = (size_t)floor((double)a->count / a->sample_rate * fps + 1e-9) + 1;
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t || !(t->data = h->buffer_alloc(h, &t->header, F * sizeof(float)))) {
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    t->fps = fps;
    t->frames = F;
    t->channels = 1;
    t->names = loud_names;
    double peak = 0;
    for (size_t f = 0; f < F; f++) {
        size_t s0 = (size_t)((double)f / fps * a->sample_rate), s1 = (size_t)((double)(f + 1) / fps * a->sample_rate);
        if (s1 > a->count) s1 = a->count;
        double e = 0;
        for (size_t s = s0; s < s1; s++) e += (double)a->samples[s] * a->samples[s];
        t->data[f] = (float)(s1 > s0 ? sqrt(e / (double)(s1 - s0)) : 0);
        if (t->data[f] > peak) peak = t->data[f];
    }
    for (size_t f = 0; f < F && peak > 0; f++) t->data[f] = (float)(t->data[f] / peak);
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc loud_node = {
    .struct_size = sizeof(fg_node_desc),
    .id = "oot.loudness",
    .version_major = 1,
    .name = "Loudness",
    .category = "speech",
    .doc = "RMS loudness of the audio per frame, the loudest frame scaled to 1.",
    .param_count = 1,
    .params = fps_param,
    .input_count = 1,
    .inputs = loud_in,
    .output_count = 1,
    .outputs = loud_out,
    .process = loud_process,
};

static const fg_node_desc *const nodes[] = {&blink_node, &loud_node};
FG_PLUGIN("oot.life", "0.1.0", "Guide example: a blink layer and a loudness track", nodes, 2, NULL, 0);
