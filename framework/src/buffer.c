#include "fg_buffer.h"

#include <math.h>
#include <stdalign.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct chunk {
    struct chunk *next;
    max_align_t data[];
} chunk;

/* Lives right before the fg_buffer it manages. */
typedef struct block {
    chunk *chunks;
    size_t bytes;
    alignas(max_align_t) unsigned char buffer[];
} block;

static block *block_of(const fg_buffer *b) { return (block *)((char *)b - offsetof(block, buffer)); }

size_t fg_buffer_struct_size(int type) {
    switch (type) {
    case FG_TYPE_TEXT: return sizeof(fg_text);
    case FG_TYPE_PHONEMES: return sizeof(fg_phonemes);
    case FG_TYPE_AUDIO: return sizeof(fg_audio);
    case FG_TYPE_TRACK: return sizeof(fg_track);
    case FG_TYPE_FIELD: return sizeof(fg_field);
    case FG_TYPE_MARKERS: return sizeof(fg_markers);
    case FG_TYPE_MESH: return sizeof(fg_mesh);
    case FG_TYPE_LAYOUT: return sizeof(fg_layout);
    case FG_TYPE_MOTION: return sizeof(fg_motion);
    default: return 0;
    }
}

fg_buffer *fg_buffer_new(int type) {
    size_t size = fg_buffer_struct_size(type);
    if (!size) return NULL;
    block *bl = calloc(1, sizeof(block) + size);
    if (!bl) return NULL;
    bl->bytes = size;
    fg_buffer *b = (fg_buffer *)bl->buffer;
    b->struct_size = (uint32_t)size;
    b->type = (uint32_t)type;
    b->version = 1;
    return b;
}

static void *buffer_alloc(fg_buffer *b, size_t bytes, int zeroed) {
    if (!b || bytes > FG_BUFFER_MAX_ALLOC) return NULL;
    block *bl = block_of(b);
    const size_t size = sizeof(chunk) + (bytes ? bytes : 1);
    chunk *c = zeroed ? calloc(1, size) : malloc(size);
    if (!c) return NULL;
    c->next = bl->chunks;
    bl->chunks = c;
    bl->bytes += bytes;
    return c->data;
}

void *fg_buffer_alloc(fg_buffer *b, size_t bytes) { return buffer_alloc(b, bytes, 1); }

void *fg_buffer_alloc_uninit(fg_buffer *b, size_t bytes) { return buffer_alloc(b, bytes, 0); }

char *fg_buffer_strdup(fg_buffer *b, const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = fg_buffer_alloc(b, n);
    if (d) memcpy(d, s, n);
    return d;
}

size_t fg_buffer_bytes(const fg_buffer *b) { return b ? block_of(b)->bytes : 0; }

void fg_buffer_free(fg_buffer *b) {
    if (!b) return;
    block *bl = block_of(b);
    for (chunk *c = bl->chunks, *n; c; c = n) {
        n = c->next;
        free(c);
    }
    free(bl);
}

/* n = a*b without overflow; 0 on overflow. */
static int mul_ok(size_t a, size_t b, size_t *n) {
    if (a && b > SIZE_MAX / a) return 0;
    *n = a * b;
    return 1;
}

#define FAIL(...)                             \
    do {                                      \
        snprintf(why, why_size, __VA_ARGS__); \
        return -1;                            \
    } while (0)
#define NEED(ptr, count, what)                                                                          \
    do {                                                                                                \
        if ((count) && !(ptr)) FAIL("%s is NULL but %zu elements are declared", what, (size_t)(count)); \
    } while (0)

static int check_sizes(size_t a, size_t b, size_t *n, char *why, size_t why_size, const char *what) {
    if (!mul_ok(a, b, n) || *n > FG_BUFFER_MAX_ALLOC) FAIL("%s: %zu × %zu is too large", what, a, b);
    return 0;
}

int fg_buffer_check(const fg_buffer *b, char *why, size_t why_size) {
    size_t n;
    if (!b) FAIL("no buffer");
    if (b->version != 1) FAIL("unknown buffer version %u", b->version);
    switch (b->type) {
    case FG_TYPE_TEXT: {
        const fg_text *t = (const fg_text *)b;
        if (!t->text) FAIL("text is NULL");
        return 0;
    }
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        if (!isfinite(p->duration) || p->duration < 0) FAIL("duration %g is not a finite time >= 0", p->duration);
        NEED(p->items, p->count, "items");
        for (size_t i = 0; i < p->count; i++) {
            const fg_phoneme *ph = &p->items[i];
            if (!ph->symbol) FAIL("phoneme %zu: symbol is NULL", i);
            if (!isfinite(ph->start) || !isfinite(ph->end) || ph->end < ph->start)
                FAIL("phoneme %zu: bad times [%g, %g]", i, ph->start, ph->end);
            if (ph->cls < FG_PH_PAUSE || ph->cls > FG_PH_H) FAIL("phoneme %zu: unknown class %d", i, ph->cls);
            if (i && ph->start < p->items[i - 1].start) FAIL("phoneme %zu starts before phoneme %zu", i, i - 1);
        }
        return 0;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)b;
        if (a->sample_rate <= 0) FAIL("sample_rate %d is not positive", a->sample_rate);
        NEED(a->samples, a->count, "samples");
        return 0;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)b;
        if (!isfinite(t->fps) || t->fps <= 0) FAIL("fps %g is not positive", t->fps);
        if (check_sizes(t->frames, t->channels, &n, why, why_size, "frames × channels")) return -1;
        NEED(t->data, n, "data");
        return 0;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)b;
        if (f->domain != FG_FIELD_VERTICES && f->domain != FG_FIELD_MARKERS) FAIL("unknown domain %d", f->domain);
        if (check_sizes(f->count, f->channels, &n, why, why_size, "count × channels")) return -1;
        NEED(f->data, n, "data");
        return 0;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)b;
        if (check_sizes(m->count, 3, &n, why, why_size, "count × 3")) return -1;
        NEED(m->positions, m->count, "positions");
        return 0;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        if (check_sizes(m->vertex_count, 3, &n, why, why_size, "vertices × 3")) return -1;
        if (check_sizes(m->triangle_count, 3, &n, why, why_size, "triangles × 3")) return -1;
        NEED(m->positions, m->vertex_count, "positions");
        NEED(m->normals, m->vertex_count, "normals");
        NEED(m->indices, m->triangle_count, "indices");
        for (size_t i = 0; i < n; i++)
            if (m->indices[i] >= m->vertex_count)
                FAIL("indices[%zu] = %u is out of range (%zu vertices)", i, m->indices[i], m->vertex_count);
        NEED(m->marker_pos, m->marker_count, "marker_pos");
        if (m->marker_vertex)
            for (size_t i = 0; i < m->marker_count; i++)
                if (m->marker_vertex[i] >= m->vertex_count)
                    FAIL("marker_vertex[%zu] = %u is out of range", i, m->marker_vertex[i]);
        NEED(m->cut_edges, m->cut_edge_count, "cut_edges");
        for (size_t i = 0; i < m->cut_edge_count * 2; i++)
            if (m->cut_edges[i] >= m->vertex_count) FAIL("cut_edges[%zu] = %u is out of range", i, m->cut_edges[i]);
        for (int f = 0; f < FG_FP_COUNT; f++)
            if (m->vertex_count && m->feature_vertex[f] >= m->vertex_count)
                FAIL("feature_vertex[%d] is out of range", f);
        return 0;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)b;
        NEED(l->nodes, l->node_count, "nodes");
        NEED(l->region_names, l->region_count, "region_names");
        for (size_t i = 0; i < l->node_count; i++) {
            const fg_layout_node *nd = &l->nodes[i];
            if (nd->kind == FG_LAYOUT_LEAF) {
                if (nd->region < 0 || (size_t)nd->region >= l->region_count)
                    FAIL("layout node %zu: region %d out of range", i, nd->region);
            } else if (nd->kind == FG_LAYOUT_SPLIT_X || nd->kind == FG_LAYOUT_SPLIT_Y) {
                if (nd->a < 0 || nd->b < 0 || (size_t)nd->a >= l->node_count || (size_t)nd->b >= l->node_count ||
                    (size_t)nd->a == i || (size_t)nd->b == i)
                    FAIL("layout node %zu: children %d, %d out of range", i, nd->a, nd->b);
            } else {
                FAIL("layout node %zu: unknown kind %d", i, nd->kind);
            }
        }
        for (size_t i = 0; i < l->region_count; i++)
            if (!l->region_names[i]) FAIL("region_names[%zu] is NULL", i);
        return 0;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        if (m->space != FG_SPACE_MARKERS && m->space != FG_SPACE_VERTICES) FAIL("unknown space %d", m->space);
        if (!isfinite(m->fps) || m->fps <= 0) FAIL("fps %g is not positive", m->fps);
        if (m->dim % 3) FAIL("dim %zu is not a multiple of 3", m->dim);
        if (check_sizes(m->shape_count, m->dim, &n, why, why_size, "shapes × dim")) return -1;
        NEED(m->shapes, n, "shapes");
        if (check_sizes(m->frames, m->shape_count, &n, why, why_size, "frames × shapes")) return -1;
        NEED(m->weights, n, "weights");
        return 0;
    }
    default: FAIL("unknown buffer type %u", b->type);
    }
}
