#include "fg_buffer_io.h"
#include "fg_buffer.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

/* ---- bytes ------------------------------------------------------------ */

void fg_bytes_free(fg_bytes *b) {
    free(b->data);
    memset(b, 0, sizeof *b);
}

static int reserve(fg_bytes *b, size_t n) {
    if (b->failed) return -1;
    if (n <= b->cap - b->len) return 0;
    if (n > SIZE_MAX / 2 - b->len) goto fail;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap - b->len < n) cap *= 2;
    unsigned char *d = realloc(b->data, cap);
    if (!d) goto fail;
    b->data = d;
    b->cap = cap;
    return 0;
fail:
    b->failed = 1;
    return -1;
}

void fg_bytes_reserve(fg_bytes *b, size_t n) { (void)reserve(b, n); }

void fg_bytes_put(fg_bytes *b, const void *p, size_t n) {
    if (!n || reserve(b, n)) return;
    memcpy(b->data + b->len, p, n);
    b->len += n;
}

static void le_store(unsigned char *d, uint64_t v, int n) {
    for (int i = 0; i < n; i++) d[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t le_load(const unsigned char *s, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; i++) v |= (uint64_t)s[i] << (8 * i);
    return v;
}

void fg_bytes_u32(fg_bytes *b, uint32_t v) {
    unsigned char d[4];
    le_store(d, v, 4);
    fg_bytes_put(b, d, 4);
}

void fg_bytes_u64(fg_bytes *b, uint64_t v) {
    unsigned char d[8];
    le_store(d, v, 8);
    fg_bytes_put(b, d, 8);
}

void fg_bytes_str(fg_bytes *b, const char *s) {
    if (!s) {
        fg_bytes_u64(b, 0);
        return;
    }
    size_t n = strlen(s);
    fg_bytes_u64(b, (uint64_t)n + 1);
    fg_bytes_put(b, s, n);
}

static void put_u8(fg_bytes *b, uint8_t v) { fg_bytes_put(b, &v, 1); }
static void put_i32(fg_bytes *b, int32_t v) { fg_bytes_u32(b, (uint32_t)v); }
static void put_f32(fg_bytes *b, float v) {
    uint32_t u;
    memcpy(&u, &v, 4);
    fg_bytes_u32(b, u);
}
static void put_f64(fg_bytes *b, double v) {
    uint64_t u;
    memcpy(&u, &v, 8);
    fg_bytes_u64(b, u);
}

static int host_is_le(void) {
    const uint16_t one = 1;
    return *(const unsigned char *)&one == 1;
}

/* count elements of elem bytes (1 or 4: float, uint32, int32, uint8), as
 * a presence flag and the elements little-endian. */
static void put_array(fg_bytes *b, const void *p, size_t count, size_t elem) {
    put_u8(b, p != NULL);
    if (!p) return;
    if (count && elem > SIZE_MAX / count) {
        b->failed = 1;
        return;
    }
    if (elem == 1 || host_is_le()) {
        fg_bytes_put(b, p, count * elem);
        return;
    }
    const uint32_t *w = p;
    for (size_t i = 0; i < count; i++) fg_bytes_u32(b, w[i]);
}

static void put_strings(fg_bytes *b, const char *const *s, size_t count) {
    put_u8(b, s != NULL);
    for (size_t i = 0; s && i < count; i++) fg_bytes_str(b, s[i]);
}

/* ---- reader ----------------------------------------------------------- */

int fg_read_bytes(fg_reader *r, void *dst, size_t n) {
    if (r->failed || n > r->left) {
        r->failed = 1;
        return -1;
    }
    if (n) memcpy(dst, r->p, n);
    r->p += n;
    r->left -= n;
    return 0;
}

int fg_read_u32(fg_reader *r, uint32_t *v) {
    unsigned char d[4];
    if (fg_read_bytes(r, d, 4)) return -1;
    *v = (uint32_t)le_load(d, 4);
    return 0;
}

int fg_read_u64(fg_reader *r, uint64_t *v) {
    unsigned char d[8];
    if (fg_read_bytes(r, d, 8)) return -1;
    *v = le_load(d, 8);
    return 0;
}

int fg_read_str_alloc(fg_reader *r, char **s, size_t max_len) {
    uint64_t n;
    *s = NULL;
    if (fg_read_u64(r, &n)) return -1;
    if (n == 0) return 0;
    if (n - 1 > r->left || n - 1 > max_len) {
        r->failed = 1;
        return -1;
    }
    char *d = malloc((size_t)n);
    if (!d || fg_read_bytes(r, d, (size_t)n - 1)) {
        free(d);
        r->failed = 1;
        return -1;
    }
    d[n - 1] = 0;
    *s = d;
    return 0;
}

uint32_t fg_crc32(const void *p, size_t n) { return fg_crc32_update(0, p, n); }

uint32_t fg_crc32_update(uint32_t crc, const void *p, size_t n) {
    uLong c = crc;
    const unsigned char *b = p;
    while (n) { /* zlib takes a uInt length */
        uInt k = n > 0x40000000u ? 0x40000000u : (uInt)n;
        c = crc32(c, b, k);
        b += k;
        n -= k;
    }
    return (uint32_t)c;
}

/* Reading into a buffer: every allocation comes from the buffer, so a
 * failure half way frees everything with it. */
typedef struct in {
    fg_reader r;
    fg_buffer *b;
} in;

static int get_u8(in *x, uint8_t *v) { return fg_read_bytes(&x->r, v, 1); }
static int get_i32(in *x, int32_t *v) {
    uint32_t u;
    if (fg_read_u32(&x->r, &u)) return -1;
    *v = (int32_t)u;
    return 0;
}
static int get_size(in *x, size_t *v) {
    uint64_t u;
    if (fg_read_u64(&x->r, &u)) return -1;
    if (u > SIZE_MAX) return x->r.failed = 1, -1;
    *v = (size_t)u;
    return 0;
}
static int get_f32(in *x, float *v) {
    uint32_t u;
    if (fg_read_u32(&x->r, &u)) return -1;
    memcpy(v, &u, 4);
    return 0;
}
static int get_f64(in *x, double *v) {
    uint64_t u;
    if (fg_read_u64(&x->r, &u)) return -1;
    memcpy(v, &u, 8);
    return 0;
}

static int get_flag(in *x, int *present) {
    uint8_t f;
    if (get_u8(x, &f)) return -1;
    if (f > 1) return x->r.failed = 1, -1;
    *present = f;
    return 0;
}

/* A string owned by the buffer. */
static int get_str(in *x, const char **s) {
    uint64_t n;
    *s = NULL;
    if (fg_read_u64(&x->r, &n)) return -1;
    if (n == 0) return 0;
    if (n - 1 > x->r.left) return x->r.failed = 1, -1;
    char *d = fg_buffer_alloc(x->b, (size_t)n);
    if (!d || fg_read_bytes(&x->r, d, (size_t)n - 1)) return x->r.failed = 1, -1;
    d[n - 1] = 0;
    *s = d;
    return 0;
}

/* An array written by put_array; never allocates more than the bytes left. */
static int get_array(in *x, void **dst, size_t count, size_t elem) {
    int present;
    *dst = NULL;
    if (get_flag(x, &present)) return -1;
    if (!present) return 0;
    if (count && elem > SIZE_MAX / count) return x->r.failed = 1, -1;
    size_t n = count * elem;
    if (n > x->r.left) return x->r.failed = 1, -1;
    unsigned char *d = fg_buffer_alloc_uninit(x->b, n); /* every byte read below */
    if (!d) return x->r.failed = 1, -1;
    if (elem == 1 || host_is_le()) {
        if (fg_read_bytes(&x->r, d, n)) return -1;
    } else {
        uint32_t *w = (uint32_t *)d;
        for (size_t i = 0; i < count; i++)
            if (fg_read_u32(&x->r, &w[i])) return -1;
    }
    *dst = d;
    return 0;
}

#define GET_ARRAY(x, field, count, type) get_array((x), (void **)&(field), (count), sizeof(type))

static int get_strings(in *x, const char *const **dst, size_t count) {
    int present;
    *dst = NULL;
    if (get_flag(x, &present)) return -1;
    if (!present) return 0;
    if (count > x->r.left / 8) return x->r.failed = 1, -1; /* each string takes 8 bytes at least */
    const char **a = fg_buffer_alloc(x->b, count * sizeof *a);
    if (!a) return x->r.failed = 1, -1;
    for (size_t i = 0; i < count; i++)
        if (get_str(x, &a[i])) return -1;
    *dst = a;
    return 0;
}

/* n = a*b, or fail on overflow. */
static int mul(in *x, size_t a, size_t b, size_t *n) {
    if (a && b > SIZE_MAX / a) return x->r.failed = 1, -1;
    *n = a * b;
    return 0;
}

/* ---- the payload of each type ----------------------------------------- */
/* Writers and readers list the fields in the same order; keep them in step
 * (the round-trip test compares every field of every type). */

static void write_payload(const fg_buffer *buf, fg_bytes *o) {
    switch (buf->type) {
    case FG_TYPE_TEXT: fg_bytes_str(o, ((const fg_text *)buf)->text); break;
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)buf;
        put_f64(o, p->duration);
        fg_bytes_u64(o, p->count);
        put_u8(o, p->items != NULL);
        for (size_t i = 0; p->items && i < p->count; i++) {
            const fg_phoneme *ph = &p->items[i];
            fg_bytes_str(o, ph->symbol);
            put_f64(o, ph->start);
            put_f64(o, ph->end);
            put_i32(o, ph->cls);
            put_i32(o, ph->word);
        }
        fg_bytes_str(o, p->text);
        fg_bytes_str(o, p->language);
        break;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)buf;
        put_i32(o, a->sample_rate);
        fg_bytes_u64(o, a->count);
        put_array(o, a->samples, a->count, sizeof(float));
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)buf;
        put_f64(o, t->fps);
        fg_bytes_u64(o, t->frames);
        fg_bytes_u64(o, t->channels);
        put_array(o, t->data, t->frames * t->channels, sizeof(float));
        put_strings(o, t->names, t->channels);
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)buf;
        put_i32(o, f->domain);
        fg_bytes_u64(o, f->count);
        fg_bytes_u64(o, f->channels);
        put_array(o, f->data, f->count * f->channels, sizeof(float));
        put_strings(o, f->names, f->channels);
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)buf;
        fg_bytes_u64(o, m->count);
        put_array(o, m->positions, m->count * 3, sizeof(float));
        put_strings(o, m->names, m->count);
        put_array(o, m->groups, m->count, 1);
        put_array(o, m->lost, m->count, 1);
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)buf;
        size_t v = m->vertex_count;
        fg_bytes_u64(o, v);
        put_array(o, m->positions, v * 3, sizeof(float));
        put_array(o, m->normals, v * 3, sizeof(float));
        put_array(o, m->uvs, v * 2, sizeof(float));
        put_array(o, m->colors, v * 3, sizeof(float));
        put_array(o, m->parts, v, 1);
        fg_bytes_u64(o, m->triangle_count);
        put_array(o, m->indices, m->triangle_count * 3, sizeof(uint32_t));
        put_array(o, m->face_xy, v * 2, sizeof(float));
        for (int i = 0; i < FG_FP_COUNT; i++) fg_bytes_u32(o, m->feature_vertex[i]);
        for (int i = 0; i < FG_FP_COUNT; i++)
            for (int c = 0; c < 3; c++) put_f32(o, m->feature_pos[i][c]);
        put_f32(o, m->capture_scale);
        for (int i = 0; i < 9; i++) put_f32(o, m->capture_rotation[i]);
        for (int i = 0; i < 3; i++) put_f32(o, m->capture_translation[i]);
        put_f32(o, m->mesh_scale);
        size_t k = m->marker_count;
        fg_bytes_u64(o, k);
        put_array(o, m->marker_pos, k * 3, sizeof(float));
        put_array(o, m->marker_vertex, k, sizeof(uint32_t));
        put_array(o, m->marker_lost, k, 1);
        put_array(o, m->marker_groups, k, 1);
        put_strings(o, m->marker_names, k);
        fg_bytes_u64(o, m->cut_edge_count);
        put_array(o, m->cut_edges, m->cut_edge_count * 2, sizeof(uint32_t));
        put_array(o, m->lip_side, v, 1);
        fg_bytes_str(o, m->name);
        break;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)buf;
        fg_bytes_u64(o, l->node_count);
        put_u8(o, l->nodes != NULL);
        for (size_t i = 0; l->nodes && i < l->node_count; i++) {
            const fg_layout_node *n = &l->nodes[i];
            put_i32(o, n->kind);
            put_f32(o, n->at);
            put_f32(o, n->joint);
            put_i32(o, n->a);
            put_i32(o, n->b);
            put_i32(o, n->region);
        }
        fg_bytes_u64(o, l->region_count);
        put_strings(o, l->region_names, l->region_count);
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)buf;
        put_i32(o, m->space);
        put_f64(o, m->fps);
        fg_bytes_u64(o, m->frames);
        fg_bytes_u64(o, m->shape_count);
        fg_bytes_u64(o, m->dim);
        put_array(o, m->shapes, m->shape_count * m->dim, sizeof(float));
        put_array(o, m->weights, m->frames * m->shape_count, sizeof(float));
        put_strings(o, m->shape_names, m->shape_count);
        put_array(o, m->shape_region, m->shape_count, sizeof(int32_t));
        break;
    }
    default: o->failed = 1;
    }
}

/* Fills the buffer x->b (of the blob's type) from the payload.  Sizes are
 * checked before use (fg_buffer_check has the last word). */
static int read_payload(in *x) {
    fg_buffer *buf = x->b;
    size_t n;
    switch (buf->type) {
    case FG_TYPE_TEXT: return get_str(x, &((fg_text *)buf)->text);
    case FG_TYPE_PHONEMES: {
        fg_phonemes *p = (fg_phonemes *)buf;
        int present;
        if (get_f64(x, &p->duration) || get_size(x, &p->count) || get_flag(x, &present)) return -1;
        if (present) {
            if (p->count > x->r.left / 32) return x->r.failed = 1, -1; /* 32 bytes per phoneme at least */
            p->items = fg_buffer_alloc(buf, p->count * sizeof *p->items);
            if (!p->items) return x->r.failed = 1, -1;
            for (size_t i = 0; i < p->count; i++) {
                fg_phoneme *ph = &p->items[i];
                if (get_str(x, &ph->symbol) || get_f64(x, &ph->start) || get_f64(x, &ph->end) || get_i32(x, &ph->cls) ||
                    get_i32(x, &ph->word))
                    return -1;
            }
        }
        return get_str(x, &p->text) || get_str(x, &p->language) ? -1 : 0;
    }
    case FG_TYPE_AUDIO: {
        fg_audio *a = (fg_audio *)buf;
        if (get_i32(x, &a->sample_rate) || get_size(x, &a->count)) return -1;
        return GET_ARRAY(x, a->samples, a->count, float);
    }
    case FG_TYPE_TRACK: {
        fg_track *t = (fg_track *)buf;
        if (get_f64(x, &t->fps) || get_size(x, &t->frames) || get_size(x, &t->channels) ||
            mul(x, t->frames, t->channels, &n))
            return -1;
        return GET_ARRAY(x, t->data, n, float) || get_strings(x, &t->names, t->channels) ? -1 : 0;
    }
    case FG_TYPE_FIELD: {
        fg_field *f = (fg_field *)buf;
        if (get_i32(x, &f->domain) || get_size(x, &f->count) || get_size(x, &f->channels) ||
            mul(x, f->count, f->channels, &n))
            return -1;
        return GET_ARRAY(x, f->data, n, float) || get_strings(x, &f->names, f->channels) ? -1 : 0;
    }
    case FG_TYPE_MARKERS: {
        fg_markers *m = (fg_markers *)buf;
        if (get_size(x, &m->count) || mul(x, m->count, 3, &n)) return -1;
        return GET_ARRAY(x, m->positions, n, float) || get_strings(x, &m->names, m->count) ||
                       GET_ARRAY(x, m->groups, m->count, uint8_t) || GET_ARRAY(x, m->lost, m->count, uint8_t)
                   ? -1
                   : 0;
    }
    case FG_TYPE_MESH: {
        fg_mesh *m = (fg_mesh *)buf;
        size_t v, v3, v2, t3, k3, c2;
        if (get_size(x, &v) || mul(x, v, 3, &v3) || mul(x, v, 2, &v2)) return -1;
        m->vertex_count = v;
        if (GET_ARRAY(x, m->positions, v3, float) || GET_ARRAY(x, m->normals, v3, float) ||
            GET_ARRAY(x, m->uvs, v2, float) || GET_ARRAY(x, m->colors, v3, float) ||
            GET_ARRAY(x, m->parts, v, uint8_t) || get_size(x, &m->triangle_count) ||
            mul(x, m->triangle_count, 3, &t3) || GET_ARRAY(x, m->indices, t3, uint32_t) ||
            GET_ARRAY(x, m->face_xy, v2, float))
            return -1;
        for (int i = 0; i < FG_FP_COUNT; i++)
            if (fg_read_u32(&x->r, &m->feature_vertex[i])) return -1;
        for (int i = 0; i < FG_FP_COUNT; i++)
            for (int c = 0; c < 3; c++)
                if (get_f32(x, &m->feature_pos[i][c])) return -1;
        if (get_f32(x, &m->capture_scale)) return -1;
        for (int i = 0; i < 9; i++)
            if (get_f32(x, &m->capture_rotation[i])) return -1;
        for (int i = 0; i < 3; i++)
            if (get_f32(x, &m->capture_translation[i])) return -1;
        if (get_f32(x, &m->mesh_scale) || get_size(x, &m->marker_count) || mul(x, m->marker_count, 3, &k3)) return -1;
        size_t k = m->marker_count;
        if (GET_ARRAY(x, m->marker_pos, k3, float) || GET_ARRAY(x, m->marker_vertex, k, uint32_t) ||
            GET_ARRAY(x, m->marker_lost, k, uint8_t) || GET_ARRAY(x, m->marker_groups, k, uint8_t) ||
            get_strings(x, &m->marker_names, k) || get_size(x, &m->cut_edge_count) ||
            mul(x, m->cut_edge_count, 2, &c2) || GET_ARRAY(x, m->cut_edges, c2, uint32_t) ||
            GET_ARRAY(x, m->lip_side, v, uint8_t))
            return -1;
        return get_str(x, &m->name);
    }
    case FG_TYPE_LAYOUT: {
        fg_layout *l = (fg_layout *)buf;
        int present;
        if (get_size(x, &l->node_count) || get_flag(x, &present)) return -1;
        if (present) {
            if (l->node_count > x->r.left / 24) return x->r.failed = 1, -1; /* 24 bytes per node */
            l->nodes = fg_buffer_alloc(buf, l->node_count * sizeof *l->nodes);
            if (!l->nodes) return x->r.failed = 1, -1;
            for (size_t i = 0; i < l->node_count; i++) {
                fg_layout_node *nd = &l->nodes[i];
                if (get_i32(x, &nd->kind) || get_f32(x, &nd->at) || get_f32(x, &nd->joint) || get_i32(x, &nd->a) ||
                    get_i32(x, &nd->b) || get_i32(x, &nd->region))
                    return -1;
            }
        }
        return get_size(x, &l->region_count) || get_strings(x, &l->region_names, l->region_count) ? -1 : 0;
    }
    case FG_TYPE_MOTION: {
        fg_motion *m = (fg_motion *)buf;
        size_t nw;
        if (get_i32(x, &m->space) || get_f64(x, &m->fps) || get_size(x, &m->frames) || get_size(x, &m->shape_count) ||
            get_size(x, &m->dim) || mul(x, m->shape_count, m->dim, &n) || mul(x, m->frames, m->shape_count, &nw))
            return -1;
        return GET_ARRAY(x, m->shapes, n, float) || GET_ARRAY(x, m->weights, nw, float) ||
                       get_strings(x, &m->shape_names, m->shape_count) ||
                       GET_ARRAY(x, m->shape_region, m->shape_count, int32_t)
                   ? -1
                   : 0;
    }
    default: return x->r.failed = 1, -1;
    }
}

/* ---- blobs ------------------------------------------------------------ */

#define HEADER_BYTES (4 + 4 * 4 + 8)

int fg_buffer_serialize(const fg_buffer *b, fg_bytes *out) {
    size_t ssize = b ? fg_buffer_struct_size((int)b->type) : 0;
    if (!ssize || out->failed) return -1;
    size_t start = out->len;
    fg_bytes_put(out, "FGBF", 4);
    fg_bytes_u32(out, FG_BUFFER_IO_FORMAT);
    fg_bytes_u32(out, b->type);
    fg_bytes_u32(out, b->version);
    fg_bytes_u32(out, (uint32_t)ssize);
    fg_bytes_u64(out, 0); /* payload length, set below */
    size_t payload = out->len;
    write_payload(b, out);
    if (out->failed) return -1;
    le_store(out->data + payload - 8, (uint64_t)(out->len - payload), 8);
    fg_bytes_u32(out, fg_crc32(out->data + start, out->len - start));
    return out->failed ? -1 : 0;
}

#define MISS(...)                             \
    do {                                      \
        snprintf(why, why_size, __VA_ARGS__); \
        goto fail;                            \
    } while (0)

fg_buffer *fg_buffer_deserialize(const unsigned char *data, size_t len, size_t *used, char *why, size_t why_size) {
    fg_reader r = {data, len, 0};
    unsigned char magic[4];
    uint32_t format, type, version, ssize, crc;
    uint64_t plen;
    in x = {{0}, NULL};
    if (fg_read_bytes(&r, magic, 4) || fg_read_u32(&r, &format) || fg_read_u32(&r, &type) ||
        fg_read_u32(&r, &version) || fg_read_u32(&r, &ssize) || fg_read_u64(&r, &plen))
        MISS("truncated buffer header");
    if (memcmp(magic, "FGBF", 4) != 0) MISS("not a serialized buffer (bad magic)");
    if (format != FG_BUFFER_IO_FORMAT) MISS("buffer format %u, this build reads %d", format, FG_BUFFER_IO_FORMAT);
    x.b = fg_buffer_new((int)type);
    if (!x.b) MISS("unknown buffer type %u", type);
    if (version != x.b->version)
        MISS("%s version %u, this build has %u", fg_type_name((int)type), version, x.b->version);
    if (ssize != fg_buffer_struct_size((int)type))
        MISS("%s struct size %u, this build has %zu", fg_type_name((int)type), ssize, fg_buffer_struct_size((int)type));
    if (plen > r.left || r.left - plen < 4)
        MISS("truncated: %llu payload and 4 checksum bytes declared, %zu left", (unsigned long long)plen, r.left);
    const unsigned char *crc_at = data + HEADER_BYTES + plen;
    crc = (uint32_t)le_load(crc_at, 4);
    if (crc != fg_crc32(data, HEADER_BYTES + (size_t)plen)) MISS("checksum mismatch");
    x.r.p = r.p;
    x.r.left = (size_t)plen;
    if (read_payload(&x)) MISS("malformed %s payload", fg_type_name((int)type));
    if (x.r.left) MISS("%zu bytes left over after the %s payload", x.r.left, fg_type_name((int)type));
    char bad[200];
    if (fg_buffer_check(x.b, bad, sizeof bad)) MISS("inconsistent %s: %s", fg_type_name((int)type), bad);
    *used = HEADER_BYTES + (size_t)plen + 4;
    return x.b;
fail:
    fg_buffer_free(x.b);
    return NULL;
}
