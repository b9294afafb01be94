/* oot_life: docs/plugin-guide.md §7.2, built against the installed SDK.
 *   oot.blink/1     markers + phonemes -> a marker-space motion layer that
 *                   lowers the upper-lid markers once a second
 *   oot.loudness/1  audio -> a loudness track (RMS per frame, 0..1) for
 *                   fg.intensity.curve's `control` input, shaped by a
 *                   CURVE param that the host evaluates (h->curve_eval) */
#include <facegraph/plugin.h>

#include <math.h>
#include <string.h>

static const fg_param_desc fps_param[] = {
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz", "Frame rate of the output (match the speech motion's)."),
};

/* ---- oot.blink/1: one shape (upper-lid markers down 8 mm), a weight per frame. */
static const fg_port_desc blink_in[] = {
    FG_INPUT("markers", FG_TYPE_MARKERS, "The capture layout (fg.head.default's markers)."),
    FG_INPUT("phonemes", FG_TYPE_PHONEMES, "The speech, for its length."),
};
static const fg_port_desc blink_out[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION, "Marker-space layer for the deformer's layer_N."),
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

static const fg_node_desc blink_node =
    FG_NODE("oot.blink", 1, 0, "Blink layer", "life",
            "Lowers the upper-lid markers once a second: a marker-space motion layer.", FG_NODE_PARAMS(fps_param),
            FG_NODE_INPUTS(blink_in), FG_NODE_OUTPUTS(blink_out), .process = blink_process);

/* ---- oot.loudness/1: RMS of the audio per frame, scaled so the loudest
 * frame is 1, times the `shape` curve: the host evaluates the intensity-curve
 * format (ABI 1.3), so the plugin does not parse it. */
static const fg_param_desc loud_params[] = {
    FG_PARAM_FLOAT("fps", "100", 1, 1000, "Hz", "Frame rate of the output (match the speech motion's)."),
    FG_PARAM_CURVE("shape", "{\"generator\": \"constant\", \"value\": 1}",
                   "Multiplies the loudness over time, in fg.intensity.curve's format."),
};

static int host_has_curves(const fg_host *h) {
    if (FG_HOST_HAS(h, curve_eval)) return 1;
    h->error(h, NULL, "this host (ABI %u.%u) cannot evaluate curves: it needs ABI 1.3", h->abi_major, h->abi_minor);
    return 0;
}

/* A bad curve is an invalid graph (exit 2), reported at params.shape.<where>. */
static int loud_validate(const fg_params *p, const fg_host *h) {
    if (!host_has_curves(h)) return FG_EINVAL;
    return h->curve_eval(h, fg_param(p, "shape")->s, "params.shape", 0, 0, NULL);
}

static const fg_port_desc loud_in[] = {
    FG_INPUT("audio", FG_TYPE_AUDIO, "Speech audio."),
};
static const fg_port_desc loud_out[] = {
    FG_OUTPUT("loudness", FG_TYPE_TRACK, "0..1 per frame."),
};
static const char *const loud_names[] = {"loudness"};

static int loud_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    const fg_audio *a = (const fg_audio *)in[0];
    double fps = fg_param(p, "fps")->f;
    if (a->sample_rate <= 0) {
        h->error(h, "inputs.audio", "sample rate %d Hz", a->sample_rate);
        return FG_EINVAL;
    }
    size_t F = fg_frame_count((double)a->count / a->sample_rate, fps);
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    float *shape = h->alloc(h, F * sizeof(float));
    if (!t || !shape || !(t->data = h->buffer_alloc(h, &t->header, F * sizeof(float)))) {
        h->free(h, shape);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    int rc = host_has_curves(h) ? h->curve_eval(h, fg_param(p, "shape")->s, "params.shape", fps, F, shape) : FG_EINVAL;
    if (rc != FG_OK) {
        h->free(h, shape);
        return rc;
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
    for (size_t f = 0; f < F; f++) t->data[f] *= shape[f];
    h->free(h, shape);
    out[0] = &t->header;
    return FG_OK;
}

static const fg_node_desc loud_node =
    FG_NODE("oot.loudness", 1, 0, "Loudness", "speech",
            "RMS loudness of the audio per frame, the loudest frame scaled to 1.", FG_NODE_PARAMS(loud_params),
            FG_NODE_INPUTS(loud_in), FG_NODE_OUTPUTS(loud_out), .validate = loud_validate, .process = loud_process);

static const fg_node_desc *const nodes[] = {&blink_node, &loud_node};
FG_PLUGIN("oot.life", "0.1.0", "Guide example: a blink layer and a loudness track", nodes, 2, NULL, 0);
