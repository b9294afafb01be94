#include "fg_probe_core.h"

#include <stdint.h>
#include <string.h>

static int little_endian(void) {
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

int fg_npy_write(FILE *f, const char *descr, size_t elem_size, int ndim, const size_t *shape, const void *data) {
    char d[8];
    /* The dtype letter says the byte order of the data as stored. */
    snprintf(d, sizeof d, "%c%s", elem_size == 1 ? '|' : (little_endian() ? '<' : '>'), descr + 1);
    char shp[64];
    size_t count = 1;
    for (int i = 0; i < ndim; i++) count *= shape[i];
    if (ndim == 1) snprintf(shp, sizeof shp, "%zu,", shape[0]); /* (5,) is a 1-tuple */
    else snprintf(shp, sizeof shp, "%zu, %zu", shape[0], shape[1]);
    char header[256];
    int len = snprintf(header, sizeof header, "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }", d, shp);
    if (len < 0 || (size_t)len >= sizeof header - 64) return -1;
    /* Pad with spaces so magic + length + header is a multiple of 64,
     * ending in a newline (NumPy's own layout). */
    size_t total = 10 + (size_t)len + 1;
    size_t pad = (64 - total % 64) % 64;
    memset(header + len, ' ', pad);
    header[len + pad] = '\n';
    size_t hlen = (size_t)len + pad + 1;
    unsigned char pre[10] = {
        0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, (unsigned char)(hlen & 0xff), (unsigned char)(hlen >> 8)};
    if (fwrite(pre, 1, 10, f) != 10 || fwrite(header, 1, hlen, f) != hlen) return -1;
    if (count && data && fwrite(data, elem_size, count, f) != count) return -1;
    return 0;
}

static void add(fg_probe_array *a, size_t *n, const char *name, const char *descr, size_t elem, size_t rows,
                size_t cols, const void *data, int force) {
    if (!data && !force) return;
    fg_probe_array *x = &a[(*n)++];
    x->name = name;
    x->descr = descr;
    x->elem_size = elem;
    x->ndim = cols ? 2 : 1;
    x->shape[0] = rows;
    x->shape[1] = cols;
    x->data = data;
}

size_t fg_probe_arrays(const fg_buffer *b, fg_probe_array *a) {
    size_t n = 0;
    switch (b->type) {
    case FG_TYPE_AUDIO: {
        const fg_audio *x = (const fg_audio *)b;
        add(a, &n, NULL, "<f4", 4, x->count, 0, x->samples, 1);
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *x = (const fg_track *)b;
        add(a, &n, NULL, "<f4", 4, x->frames, x->channels, x->data, 1);
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *x = (const fg_field *)b;
        add(a, &n, NULL, "<f4", 4, x->count, x->channels, x->data, 1);
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *x = (const fg_markers *)b;
        add(a, &n, NULL, "<f4", 4, x->count, 3, x->positions, 1);
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        size_t v = m->vertex_count, k = m->marker_count;
        add(a, &n, "positions", "<f4", 4, v, 3, m->positions, 1);
        add(a, &n, "normals", "<f4", 4, v, 3, m->normals, 0);
        add(a, &n, "uvs", "<f4", 4, v, 2, m->uvs, 0);
        add(a, &n, "colors", "<f4", 4, v, 3, m->colors, 0);
        add(a, &n, "parts", "|u1", 1, v, 0, m->parts, 0);
        add(a, &n, "indices", "<u4", 4, m->triangle_count, 3, m->indices, 1);
        add(a, &n, "face_xy", "<f4", 4, v, 2, m->face_xy, 0);
        add(a, &n, "marker_pos", "<f4", 4, k, 3, m->marker_pos, 0);
        add(a, &n, "marker_vertex", "<u4", 4, k, 0, m->marker_vertex, 0);
        add(a, &n, "marker_lost", "|u1", 1, k, 0, m->marker_lost, 0);
        add(a, &n, "marker_groups", "|u1", 1, k, 0, m->marker_groups, 0);
        add(a, &n, "cut_edges", "<u4", 4, m->cut_edge_count, 2, m->cut_edges, 0);
        add(a, &n, "lip_side", "|u1", 1, v, 0, m->lip_side, 0);
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        add(a, &n, "shapes", "<f4", 4, m->shape_count, m->dim, m->shapes, 1);
        add(a, &n, "weights", "<f4", 4, m->frames, m->shape_count, m->weights, 1);
        add(a, &n, "shape_region", "<i4", 4, m->shape_count, 0, m->shape_region, 0);
        break;
    }
    default: break;
    }
    /* A 2-D array with zero columns would print as 1-D: keep it 2-D. */
    for (size_t i = 0; i < n; i++)
        if (a[i].ndim == 1 && a[i].shape[1] == 0 && (b->type == FG_TYPE_TRACK || b->type == FG_TYPE_FIELD))
            a[i].ndim = 2;
    return n;
}

static cJSON *names_json(const char *const *names, size_t n) {
    if (!names) return cJSON_CreateNull();
    cJSON *arr = cJSON_CreateArray();
    for (size_t i = 0; arr && i < n; i++)
        cJSON_AddItemToArray(arr, names[i] ? cJSON_CreateString(names[i]) : cJSON_CreateNull());
    return arr;
}

static cJSON *u8_json(const uint8_t *v, size_t n) {
    if (!v) return cJSON_CreateNull();
    cJSON *arr = cJSON_CreateArray();
    for (size_t i = 0; arr && i < n; i++) cJSON_AddItemToArray(arr, cJSON_CreateNumber(v[i]));
    return arr;
}

static const char *const class_names[] = {"pause", "vowel", "diphthong", "consonant", "h"};

cJSON *fg_probe_json(const fg_buffer *b) {
    const char *tn = fg_type_name((int)b->type);
    if (!tn) return NULL;
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "type", tn);
    switch (b->type) {
    case FG_TYPE_TEXT: cJSON_AddStringToObject(o, "text", ((const fg_text *)b)->text); break;
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        cJSON_AddNumberToObject(o, "duration", p->duration);
        cJSON_AddItemToObject(o, "text", p->text ? cJSON_CreateString(p->text) : cJSON_CreateNull());
        cJSON_AddItemToObject(o, "language", p->language ? cJSON_CreateString(p->language) : cJSON_CreateNull());
        cJSON *arr = cJSON_AddArrayToObject(o, "phonemes");
        for (size_t i = 0; i < p->count; i++) {
            const fg_phoneme *ph = &p->items[i];
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "symbol", ph->symbol);
            cJSON_AddNumberToObject(e, "start", ph->start);
            cJSON_AddNumberToObject(e, "end", ph->end);
            cJSON_AddStringToObject(e, "class", ph->cls >= 0 && ph->cls <= FG_PH_H ? class_names[ph->cls] : "?");
            cJSON_AddNumberToObject(e, "word", ph->word);
            cJSON_AddItemToArray(arr, e);
        }
        break;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)b;
        cJSON_AddNumberToObject(o, "sample_rate", a->sample_rate);
        cJSON_AddNumberToObject(o, "count", (double)a->count);
        cJSON_AddNumberToObject(o, "duration", a->sample_rate > 0 ? (double)a->count / a->sample_rate : 0);
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)b;
        cJSON_AddNumberToObject(o, "fps", t->fps);
        cJSON_AddNumberToObject(o, "frames", (double)t->frames);
        cJSON_AddNumberToObject(o, "channels", (double)t->channels);
        cJSON_AddItemToObject(o, "names", names_json(t->names, t->channels));
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)b;
        cJSON_AddStringToObject(o, "domain", f->domain == FG_FIELD_MARKERS ? "markers" : "vertices");
        cJSON_AddNumberToObject(o, "count", (double)f->count);
        cJSON_AddNumberToObject(o, "channels", (double)f->channels);
        cJSON_AddItemToObject(o, "names", names_json(f->names, f->channels));
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)b;
        cJSON_AddNumberToObject(o, "count", (double)m->count);
        cJSON_AddItemToObject(o, "names", names_json(m->names, m->count));
        cJSON_AddItemToObject(o, "groups", u8_json(m->groups, m->count));
        cJSON_AddItemToObject(o, "lost", u8_json(m->lost, m->count));
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        cJSON_AddItemToObject(o, "name", m->name ? cJSON_CreateString(m->name) : cJSON_CreateNull());
        cJSON_AddNumberToObject(o, "vertex_count", (double)m->vertex_count);
        cJSON_AddNumberToObject(o, "triangle_count", (double)m->triangle_count);
        cJSON_AddNumberToObject(o, "marker_count", (double)m->marker_count);
        cJSON_AddNumberToObject(o, "cut_edge_count", (double)m->cut_edge_count);
        cJSON *fv = cJSON_AddArrayToObject(o, "feature_vertex");
        cJSON *fp = cJSON_AddArrayToObject(o, "feature_pos");
        for (int i = 0; i < FG_FP_COUNT; i++) {
            cJSON_AddItemToArray(fv, cJSON_CreateNumber(m->feature_vertex[i]));
            cJSON *p = cJSON_CreateArray();
            for (int c = 0; c < 3; c++) cJSON_AddItemToArray(p, cJSON_CreateNumber(m->feature_pos[i][c]));
            cJSON_AddItemToArray(fp, p);
        }
        cJSON_AddNumberToObject(o, "capture_scale", m->capture_scale);
        cJSON *rot = cJSON_AddArrayToObject(o, "capture_rotation");
        for (int i = 0; i < 9; i++) cJSON_AddItemToArray(rot, cJSON_CreateNumber(m->capture_rotation[i]));
        cJSON *tr = cJSON_AddArrayToObject(o, "capture_translation");
        for (int i = 0; i < 3; i++) cJSON_AddItemToArray(tr, cJSON_CreateNumber(m->capture_translation[i]));
        cJSON_AddNumberToObject(o, "mesh_scale", m->mesh_scale);
        cJSON_AddItemToObject(o, "marker_names", names_json(m->marker_names, m->marker_count));
        break;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)b;
        static const char *const kinds[] = {"leaf", "split_x", "split_y"};
        cJSON *arr = cJSON_AddArrayToObject(o, "nodes");
        for (size_t i = 0; i < l->node_count; i++) {
            const fg_layout_node *nd = &l->nodes[i];
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "kind", nd->kind >= 0 && nd->kind <= 2 ? kinds[nd->kind] : "?");
            cJSON_AddNumberToObject(e, "at", nd->at);
            cJSON_AddNumberToObject(e, "joint", nd->joint);
            cJSON_AddNumberToObject(e, "a", nd->a);
            cJSON_AddNumberToObject(e, "b", nd->b);
            cJSON_AddNumberToObject(e, "region", nd->region);
            cJSON_AddItemToArray(arr, e);
        }
        cJSON_AddItemToObject(o, "region_names", names_json(l->region_names, l->region_count));
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        cJSON_AddStringToObject(o, "space", m->space == FG_SPACE_VERTICES ? "vertices" : "markers");
        cJSON_AddNumberToObject(o, "fps", m->fps);
        cJSON_AddNumberToObject(o, "frames", (double)m->frames);
        cJSON_AddNumberToObject(o, "shape_count", (double)m->shape_count);
        cJSON_AddNumberToObject(o, "dim", (double)m->dim);
        cJSON_AddItemToObject(o, "shape_names", names_json(m->shape_names, m->shape_count));
        if (m->shape_region) {
            cJSON *arr = cJSON_AddArrayToObject(o, "shape_region");
            for (size_t i = 0; i < m->shape_count; i++)
                cJSON_AddItemToArray(arr, cJSON_CreateNumber(m->shape_region[i]));
        } else {
            cJSON_AddNullToObject(o, "shape_region");
        }
        break;
    }
    default: break;
    }
    return o;
}
