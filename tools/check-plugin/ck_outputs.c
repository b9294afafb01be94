#define _GNU_SOURCE
#include "ck_outputs.h"

#include "fg_buffer.h"
#include "fg_graph.h"
#include "fg_registry.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* a*b*c bytes, SIZE_MAX when that overflows (then nothing can hold it). */
static size_t bytes_of(size_t a, size_t b, size_t c) {
    if (a && b > SIZE_MAX / a) return SIZE_MAX;
    size_t ab = a * b;
    if (ab && c > SIZE_MAX / ab) return SIZE_MAX;
    return ab * c;
}

typedef void (*array_fn)(void *user, const char *field, const char *counts, const void *p, size_t bytes);

/* Each array b points to, with the bytes its counts say it holds (strings
 * with 1: only where they point is checked). */
static void for_each_array(const fg_buffer *b, array_fn fn, void *u) {
    const size_t F = sizeof(float), P = sizeof(char *), U = sizeof(uint32_t);
    switch (b->type) {
    case FG_TYPE_TEXT: fn(u, "text", "", ((const fg_text *)b)->text, 1); break;
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        fn(u, "items", "count", p->items, bytes_of(p->count, sizeof *p->items, 1));
        fn(u, "text", "", p->text, 1);
        fn(u, "language", "", p->language, 1);
        break;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)b;
        fn(u, "samples", "count", a->samples, bytes_of(a->count, F, 1));
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)b;
        fn(u, "data", "frames × channels", t->data, bytes_of(t->frames, t->channels, F));
        fn(u, "names", "channels", t->names, bytes_of(t->channels, P, 1));
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)b;
        fn(u, "data", "count × channels", f->data, bytes_of(f->count, f->channels, F));
        fn(u, "names", "channels", f->names, bytes_of(f->channels, P, 1));
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)b;
        fn(u, "positions", "count × 3", m->positions, bytes_of(m->count, 3, F));
        fn(u, "names", "count", m->names, bytes_of(m->count, P, 1));
        fn(u, "groups", "count", m->groups, m->count);
        fn(u, "lost", "count", m->lost, m->count);
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        const size_t V = m->vertex_count, K = m->marker_count;
        fn(u, "positions", "vertex_count × 3", m->positions, bytes_of(V, 3, F));
        fn(u, "normals", "vertex_count × 3", m->normals, bytes_of(V, 3, F));
        fn(u, "uvs", "vertex_count × 2", m->uvs, bytes_of(V, 2, F));
        fn(u, "colors", "vertex_count × 3", m->colors, bytes_of(V, 3, F));
        fn(u, "face_xy", "vertex_count × 2", m->face_xy, bytes_of(V, 2, F));
        fn(u, "parts", "vertex_count", m->parts, V);
        fn(u, "lip_side", "vertex_count", m->lip_side, V);
        fn(u, "indices", "triangle_count × 3", m->indices, bytes_of(m->triangle_count, 3, U));
        fn(u, "marker_pos", "marker_count × 3", m->marker_pos, bytes_of(K, 3, F));
        fn(u, "marker_vertex", "marker_count", m->marker_vertex, bytes_of(K, U, 1));
        fn(u, "marker_lost", "marker_count", m->marker_lost, K);
        fn(u, "marker_groups", "marker_count", m->marker_groups, K);
        fn(u, "marker_names", "marker_count", m->marker_names, bytes_of(K, P, 1));
        fn(u, "cut_edges", "cut_edge_count × 2", m->cut_edges, bytes_of(m->cut_edge_count, 2, U));
        fn(u, "name", "", m->name, 1);
        break;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)b;
        fn(u, "nodes", "node_count", l->nodes, bytes_of(l->node_count, sizeof *l->nodes, 1));
        fn(u, "region_names", "region_count", l->region_names, bytes_of(l->region_count, P, 1));
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        fn(u, "shapes", "shape_count × dim", m->shapes, bytes_of(m->shape_count, m->dim, F));
        fn(u, "weights", "frames × shape_count", m->weights, bytes_of(m->frames, m->shape_count, F));
        fn(u, "shape_names", "shape_count", m->shape_names, bytes_of(m->shape_count, P, 1));
        fn(u, "shape_region", "shape_count", m->shape_region, bytes_of(m->shape_count, sizeof(int32_t), 1));
        break;
    }
    default: break;
    }
}

static const char *port_id(const ck_ports *ports, size_t o) { return fg_port_at(ports->out, o)->id; }

int ck_outputs_distinct(ck_ctx *c, const ck_ports *ports, fg_buffer **outputs) {
    int bad = 0;
    for (size_t o = 0; o < ports->nout; o++) {
        if (!outputs[o]) continue;
        const char *in = ck_input_holding(outputs[o]);
        if (in) {
            ck_finding(c, "output %s is input %s itself (an output must be a new buffer from buffer_new)",
                       port_id(ports, o), in);
            outputs[o] = NULL;
            bad = 1;
            continue;
        }
        for (size_t q = 0; q < o; q++)
            if (outputs[q] == outputs[o]) {
                ck_finding(c, "outputs %s and %s are the same buffer (each port needs its own buffer_new)",
                           port_id(ports, q), port_id(ports, o));
                outputs[o] = NULL;
                bad = 1;
                break;
            }
    }
    return bad;
}

typedef struct fit {
    ck_ctx *c;
    const ck_ports *ports;
    fg_buffer *const *outputs;
    size_t o;
    int bad;
} fit;

static void check_array(void *user, const char *field, const char *counts, const void *p, size_t bytes) {
    fit *f = user;
    if (!p || f->bad) return;
    ck_ctx *c = f->c;
    const fg_buffer *b = f->outputs[f->o];
    const char *out = port_id(f->ports, f->o), *type = fg_type_name((int)b->type);
    const char *in = ck_input_holding(p);
    if (in) {
        ck_finding(c,
                   "output %s (%s): %s points into input %s (an output must own its arrays: copy them with "
                   "buffer_alloc)",
                   out, type, field, in);
        f->bad = 1;
        return;
    }
    const ck_block *blk = ck_block_holding(c, p);
    if (!blk && ck_scratch_holding(c, p)) {
        ck_finding(c,
                   "output %s (%s): %s points into a block from host->alloc (freed apart from the buffer: use "
                   "buffer_alloc)",
                   out, type, field);
        f->bad = 1;
        return;
    }
    if (!blk) return; /* static const data (string literals), allowed */
    if (blk->owner != b) {
        for (size_t q = 0; q < f->ports->nout; q++)
            if (f->outputs[q] == blk->owner) {
                ck_finding(c, "output %s (%s): %s lies in memory of output %s (two ports share one array)", out, type,
                           field, port_id(f->ports, q));
                f->bad = 1;
                return;
            }
        ck_finding(c, "output %s (%s): %s lies in a buffer that is not this output's", out, type, field);
        f->bad = 1;
        return;
    }
    const size_t room = blk->bytes - (size_t)((const unsigned char *)p - blk->p);
    if (bytes > room) {
        if (bytes == SIZE_MAX)
            ck_finding(c, "output %s (%s): %s: its counts (%s) overflow a size", out, type, field, counts);
        else
            ck_finding(c,
                       "output %s (%s): %s needs %zu bytes for its counts (%s) but its buffer_alloc block holds %zu "
                       "from there: the counts claim more than was allocated",
                       out, type, field, bytes, counts, room);
        f->bad = 1;
    }
}

/* The strings a buffer's arrays point to (names, phoneme symbols); only
 * once those arrays are known to fit. */
static void for_each_string(const fg_buffer *b, array_fn fn, void *u) {
    const char *const *names = NULL;
    size_t n = 0;
    switch (b->type) {
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        for (size_t i = 0; p->items && i < p->count; i++) fn(u, "items[].symbol", "", p->items[i].symbol, 1);
        return;
    }
    case FG_TYPE_TRACK: names = ((const fg_track *)b)->names, n = ((const fg_track *)b)->channels; break;
    case FG_TYPE_FIELD: names = ((const fg_field *)b)->names, n = ((const fg_field *)b)->channels; break;
    case FG_TYPE_MARKERS: names = ((const fg_markers *)b)->names, n = ((const fg_markers *)b)->count; break;
    case FG_TYPE_MESH: names = ((const fg_mesh *)b)->marker_names, n = ((const fg_mesh *)b)->marker_count; break;
    case FG_TYPE_LAYOUT: names = ((const fg_layout *)b)->region_names, n = ((const fg_layout *)b)->region_count; break;
    case FG_TYPE_MOTION: names = ((const fg_motion *)b)->shape_names, n = ((const fg_motion *)b)->shape_count; break;
    default: return;
    }
    for (size_t i = 0; names && i < n; i++) fn(u, "names[]", "", names[i], 1);
}

int ck_output_memory_bad(ck_ctx *c, const ck_ports *ports, fg_buffer *const *outputs, size_t o) {
    fit f = {c, ports, outputs, o, 0};
    for_each_array(outputs[o], check_array, &f);
    if (!f.bad) for_each_string(outputs[o], check_array, &f);
    return f.bad;
}


void ck_hash_bytes(ck_hash *s, const void *p, size_t n) {
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) s->h = (s->h ^ c[i]) * 0x100000001b3ull;
}
static void hstr(ck_hash *s, const char *str) {
    if (str) ck_hash_bytes(s, str, strlen(str) + 1);
    else ck_hash_bytes(s, "\xff", 1);
}
static void hfloats(ck_hash *s, const float *f, size_t n) {
    if (!f) return;
    for (size_t i = 0; i < n; i++) s->nonfinite += !isfinite(f[i]);
    ck_hash_bytes(s, f, n * sizeof *f);
}
static void hnames(ck_hash *s, const char *const *names, size_t n) {
    for (size_t i = 0; names && i < n; i++) hstr(s, names[i]);
}
#define HV(s, v) ck_hash_bytes(s, &(v), sizeof(v))

/* Only called after fg_buffer_check passed, so declared arrays exist. */
ck_hash ck_hash_buffer(const fg_buffer *b) {
    ck_hash s = {0xcbf29ce484222325ull, 0};
    HV(&s, b->type);
    switch (b->type) {
    case FG_TYPE_TEXT: hstr(&s, ((const fg_text *)b)->text); break;
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        HV(&s, p->duration);
        HV(&s, p->count);
        for (size_t i = 0; i < p->count; i++) {
            hstr(&s, p->items[i].symbol);
            HV(&s, p->items[i].start);
            HV(&s, p->items[i].end);
            HV(&s, p->items[i].cls);
            HV(&s, p->items[i].word);
        }
        hstr(&s, p->text);
        hstr(&s, p->language);
        break;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)b;
        HV(&s, a->sample_rate);
        HV(&s, a->count);
        hfloats(&s, a->samples, a->count);
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)b;
        HV(&s, t->fps);
        HV(&s, t->frames);
        HV(&s, t->channels);
        hfloats(&s, t->data, t->frames * t->channels);
        hnames(&s, t->names, t->channels);
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)b;
        HV(&s, f->domain);
        HV(&s, f->count);
        HV(&s, f->channels);
        hfloats(&s, f->data, f->count * f->channels);
        hnames(&s, f->names, f->channels);
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)b;
        HV(&s, m->count);
        hfloats(&s, m->positions, 3 * m->count);
        hnames(&s, m->names, m->count);
        if (m->groups) ck_hash_bytes(&s, m->groups, m->count);
        if (m->lost) ck_hash_bytes(&s, m->lost, m->count);
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        size_t V = m->vertex_count;
        HV(&s, V);
        HV(&s, m->triangle_count);
        hfloats(&s, m->positions, 3 * V);
        hfloats(&s, m->normals, 3 * V);
        hfloats(&s, m->uvs, 2 * V);
        hfloats(&s, m->colors, 3 * V);
        hfloats(&s, m->face_xy, 2 * V);
        if (m->parts) ck_hash_bytes(&s, m->parts, V);
        ck_hash_bytes(&s, m->indices, 3 * m->triangle_count * sizeof(uint32_t));
        ck_hash_bytes(&s, m->feature_vertex, sizeof m->feature_vertex);
        hfloats(&s, &m->feature_pos[0][0], 3 * FG_FP_COUNT);
        hfloats(&s, &m->capture_scale, 1);
        hfloats(&s, m->capture_rotation, 9);
        hfloats(&s, m->capture_translation, 3);
        hfloats(&s, &m->mesh_scale, 1);
        HV(&s, m->marker_count);
        hfloats(&s, m->marker_pos, 3 * m->marker_count);
        if (m->marker_vertex) ck_hash_bytes(&s, m->marker_vertex, m->marker_count * sizeof(uint32_t));
        if (m->marker_lost) ck_hash_bytes(&s, m->marker_lost, m->marker_count);
        hnames(&s, m->marker_names, m->marker_count);
        HV(&s, m->cut_edge_count);
        if (m->cut_edges) ck_hash_bytes(&s, m->cut_edges, 2 * m->cut_edge_count * sizeof(uint32_t));
        hstr(&s, m->name);
        break;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)b;
        HV(&s, l->node_count);
        for (size_t i = 0; i < l->node_count; i++) {
            const fg_layout_node *n = &l->nodes[i];
            HV(&s, n->kind);
            hfloats(&s, &n->at, 1);
            hfloats(&s, &n->joint, 1);
            HV(&s, n->a);
            HV(&s, n->b);
            HV(&s, n->region);
        }
        hnames(&s, l->region_names, l->region_count);
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        HV(&s, m->space);
        HV(&s, m->fps);
        HV(&s, m->frames);
        HV(&s, m->shape_count);
        HV(&s, m->dim);
        hfloats(&s, m->shapes, m->shape_count * m->dim);
        hfloats(&s, m->weights, m->frames * m->shape_count);
        hnames(&s, m->shape_names, m->shape_count);
        if (m->shape_region) ck_hash_bytes(&s, m->shape_region, m->shape_count * sizeof(int32_t));
        break;
    }
    default: break;
    }
    return s;
}
