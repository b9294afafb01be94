/* The "ui" section: node positions and collapsed state, the canvas view,
 * comment frames, and the automatic layout.  Keys the editor does not know
 * are left where they are. */
#define _POSIX_C_SOURCE 200809L
#include "fe_doc_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static cJSON *ui_json(const fe_doc *doc) {
    cJSON *ui = cJSON_GetObjectItemCaseSensitive(fg_graph_json(doc->g), "ui");
    return cJSON_IsObject(ui) ? ui : NULL;
}

/* parent[key] as an object, made when missing; NULL when it holds
 * something else (not ours to overwrite). */
static cJSON *object_in(cJSON *parent, const char *key) {
    if (!parent) return NULL;
    cJSON *o = cJSON_GetObjectItemCaseSensitive(parent, key);
    if (!o) o = cJSON_AddObjectToObject(parent, key);
    return cJSON_IsObject(o) ? o : NULL;
}

static const cJSON *node_ui(const fe_doc *doc, const char *id) {
    cJSON *nodes = cJSON_GetObjectItemCaseSensitive(ui_json(doc), "nodes");
    return cJSON_IsObject(nodes) && id ? cJSON_GetObjectItemCaseSensitive(nodes, id) : NULL;
}

static cJSON *node_ui_make(fe_doc *doc, const char *id) {
    return object_in(object_in(fg_graph_ui(doc->g), "nodes"), id);
}

/* Set obj[key] = value (taken). */
static int put(cJSON *obj, const char *key, cJSON *value) {
    if (!obj || !value) {
        cJSON_Delete(value);
        return -1;
    }
    if (cJSON_GetObjectItemCaseSensitive(obj, key))
        return cJSON_ReplaceItemInObjectCaseSensitive(obj, key, value) ? 0 : -1;
    return cJSON_AddItemToObject(obj, key, value) ? 0 : -1;
}

static cJSON *numbers(const double *v, int n) {
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++) {
        cJSON *x = cJSON_CreateNumber(v[i]);
        if (!x || !cJSON_AddItemToArray(a, x)) {
            cJSON_Delete(x);
            cJSON_Delete(a);
            return NULL;
        }
    }
    return a;
}

/* n numbers from a JSON array; -1 unless it holds exactly that. */
static int read_numbers(const cJSON *a, double *v, int n) {
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != n) return -1;
    int i = 0;
    const cJSON *x;
    cJSON_ArrayForEach(x, a) {
        if (!cJSON_IsNumber(x)) return -1;
        v[i++] = x->valuedouble;
    }
    return 0;
}

/* ---- nodes ------------------------------------------------------- */

int fe_doc_node_pos(const fe_doc *doc, const char *id, double *x, double *y) {
    double v[2];
    if (read_numbers(cJSON_GetObjectItemCaseSensitive(node_ui(doc, id), "pos"), v, 2)) return -1;
    *x = v[0];
    *y = v[1];
    return 0;
}

int fe_doc_set_node_pos(fe_doc *doc, const char *id, double x, double y) {
    if (!fe_doc_has_node(doc, id) || !isfinite(x) || !isfinite(y)) return -1;
    double ox, oy;
    if (fe_doc_node_pos(doc, id, &ox, &oy) == 0 && ox == x && oy == y) return 0;
    double v[2] = {x, y};
    if (put(node_ui_make(doc, id), "pos", numbers(v, 2))) return -1;
    fe_doc_touch(doc, 0);
    return 0;
}

int fe_doc_node_collapsed(const fe_doc *doc, const char *id) {
    return cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(node_ui(doc, id), "collapsed"));
}

int fe_doc_set_collapsed(fe_doc *doc, const char *id, int collapsed) {
    if (!fe_doc_has_node(doc, id)) return -1;
    if (!!collapsed == fe_doc_node_collapsed(doc, id)) return 0;
    cJSON *n = node_ui_make(doc, id);
    if (!n) return -1;
    /* Expanded is the default: the key goes rather than being false. */
    if (collapsed) {
        if (put(n, "collapsed", cJSON_CreateTrue())) return -1;
    } else {
        cJSON_DeleteItemFromObjectCaseSensitive(n, "collapsed");
    }
    fe_doc_touch(doc, 0);
    return 0;
}

void fe_doc_node_size(const fe_doc *doc, const char *id, double *w, double *h) {
    const fe_port *p;
    size_t ni = fe_doc_inputs(doc, id, &p), no = fe_doc_outputs(doc, id, &p);
    size_t rows = ni > no ? ni : no;
    *w = FE_NODE_WIDTH;
    *h = fe_doc_node_collapsed(doc, id) ? FE_NODE_HEADER : FE_NODE_HEADER + FE_NODE_ROW * (double)(rows ? rows : 1);
}

/* ---- view -------------------------------------------------------- */

int fe_doc_view(const fe_doc *doc, fe_view *v) {
    const cJSON *view = cJSON_GetObjectItemCaseSensitive(ui_json(doc), "view");
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(view, "x");
    const cJSON *y = cJSON_GetObjectItemCaseSensitive(view, "y");
    const cJSON *z = cJSON_GetObjectItemCaseSensitive(view, "zoom");
    v->x = v->y = 0;
    v->zoom = 1;
    if (!cJSON_IsNumber(x) || !cJSON_IsNumber(y) || !cJSON_IsNumber(z) || !(z->valuedouble > 0)) return -1;
    v->x = x->valuedouble;
    v->y = y->valuedouble;
    v->zoom = z->valuedouble;
    return 0;
}

int fe_doc_set_view(fe_doc *doc, const fe_view *v) {
    if (!isfinite(v->x) || !isfinite(v->y) || !(v->zoom > 0) || !isfinite(v->zoom)) return -1;
    fe_view old;
    if (fe_doc_view(doc, &old) == 0 && old.x == v->x && old.y == v->y && old.zoom == v->zoom) return 0;
    cJSON *view = object_in(fg_graph_ui(doc->g), "view");
    if (!view || put(view, "x", cJSON_CreateNumber(v->x)) || put(view, "y", cJSON_CreateNumber(v->y)) ||
        put(view, "zoom", cJSON_CreateNumber(v->zoom)))
        return -1;
    fe_doc_touch(doc, 0);
    return 0;
}

/* ---- frames ------------------------------------------------------ */

static cJSON *frames_json(const fe_doc *doc) {
    cJSON *f = cJSON_GetObjectItemCaseSensitive(ui_json(doc), "frames");
    return cJSON_IsArray(f) ? f : NULL;
}

size_t fe_doc_frame_count(const fe_doc *doc) { return (size_t)cJSON_GetArraySize(frames_json(doc)); }

int fe_doc_frame(const fe_doc *doc, size_t i, fe_frame *f) {
    const cJSON *fr = cJSON_GetArrayItem(frames_json(doc), (int)i);
    double r[4] = {0, 0, 0, 0};
    if (!cJSON_IsObject(fr)) return -1;
    read_numbers(cJSON_GetObjectItemCaseSensitive(fr, "rect"), r, 4);
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(fr, "text");
    f->text = cJSON_IsString(t) ? t->valuestring : "";
    f->x = r[0];
    f->y = r[1];
    f->w = r[2];
    f->h = r[3];
    return 0;
}

static cJSON *frame_json(const fe_frame *f) {
    double r[4] = {f->x, f->y, f->w, f->h};
    for (int i = 0; i < 4; i++)
        if (!isfinite(r[i])) return NULL;
    cJSON *o = cJSON_CreateObject();
    if (!o || !cJSON_AddStringToObject(o, "text", f->text ? f->text : "") || put(o, "rect", numbers(r, 4))) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

int fe_doc_add_frame(fe_doc *doc, const fe_frame *f) {
    cJSON *ui = fg_graph_ui(doc->g);
    cJSON *frames = cJSON_GetObjectItemCaseSensitive(ui, "frames");
    if (ui && !frames) frames = cJSON_AddArrayToObject(ui, "frames");
    cJSON *o = cJSON_IsArray(frames) ? frame_json(f) : NULL;
    if (!o || !cJSON_AddItemToArray(frames, o)) {
        cJSON_Delete(o);
        return -1;
    }
    fe_doc_touch(doc, 0);
    return cJSON_GetArraySize(frames) - 1;
}

int fe_doc_set_frame(fe_doc *doc, size_t i, const fe_frame *f) {
    cJSON *frames = frames_json(doc);
    cJSON *old = cJSON_GetArrayItem(frames, (int)i);
    cJSON *o = cJSON_IsObject(old) ? frame_json(f) : NULL;
    if (!o) return -1;
    if (cJSON_Compare(old, o, 1)) {
        cJSON_Delete(o);
        return 0;
    }
    /* Keep keys of the frame the editor does not know. */
    cJSON *it;
    cJSON_ArrayForEach(it, old) {
        if (strcmp(it->string, "text") == 0 || strcmp(it->string, "rect") == 0) continue;
        cJSON *copy = cJSON_Duplicate(it, 1);
        if (copy) cJSON_AddItemToObject(o, it->string, copy);
    }
    cJSON_ReplaceItemInArray(frames, (int)i, o);
    fe_doc_touch(doc, 0);
    return 0;
}

int fe_doc_remove_frame(fe_doc *doc, size_t i) {
    cJSON *frames = frames_json(doc);
    if (i >= (size_t)cJSON_GetArraySize(frames)) return -1;
    cJSON_DeleteItemFromArray(frames, (int)i);
    fe_doc_touch(doc, 0);
    return 0;
}

/* ---- automatic layout ---------------------------------------------- */

int fe_doc_has_positions(const fe_doc *doc) {
    size_t n = fe_doc_node_count(doc);
    for (size_t i = 0; i < n; i++) {
        double x, y;
        if (fe_doc_node_pos(doc, fe_doc_node_id(doc, i), &x, &y)) return 0;
    }
    return 1;
}

void fe_doc_place_unpositioned(fe_doc *doc) {
    size_t n = fe_doc_node_count(doc), placed = 0;
    double right = -INFINITY, top = INFINITY;
    for (size_t i = 0; i < n; i++) {
        double x, y, w, h;
        const char *id = fe_doc_node_id(doc, i);
        if (fe_doc_node_pos(doc, id, &x, &y)) continue;
        fe_doc_node_size(doc, id, &w, &h);
        if (x + w > right) right = x + w;
        if (y < top) top = y;
        placed++;
    }
    if (placed == n) return;
    if (placed == 0) {
        fe_doc_auto_layout(doc);
        return;
    }
    /* Keep the layout the file has: the others go in a column to its
     * right, clear of every box. */
    char **missing = calloc(n - placed, sizeof *missing);
    size_t m = 0;
    for (size_t i = 0; missing && i < n; i++) {
        double x, y;
        const char *id = fe_doc_node_id(doc, i);
        if (fe_doc_node_pos(doc, id, &x, &y)) missing[m++] = fg_strdup(id);
    }
    double y = top;
    for (size_t k = 0; k < m; k++) {
        if (!missing[k]) continue;
        double w, h;
        fe_doc_node_size(doc, missing[k], &w, &h);
        fe_doc_set_node_pos(doc, missing[k], right + FE_NODE_GAP_X, y);
        y += h + FE_NODE_GAP_Y;
        free(missing[k]);
    }
    free(missing);
}

static size_t index_of(const fe_doc *doc, const char *id, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (strcmp(fe_doc_node_id(doc, i), id) == 0) return i;
    return n;
}

typedef struct layer_item {
    size_t node;
    double key; /* mean row of its sources: fewer crossings */
} layer_item;

static int by_key(const void *a, const void *b) {
    const layer_item *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return x->node < y->node ? -1 : x->node > y->node;
}

int fe_doc_auto_layout(fe_doc *doc) {
    size_t n = fe_doc_node_count(doc);
    if (n == 0) return 0;
    size_t nw = fe_doc_wire_count(doc);
    size_t *layer = calloc(n, sizeof *layer), *src = calloc(nw ? nw : 1, sizeof *src),
           *dst = calloc(nw ? nw : 1, sizeof *dst);
    double *row = calloc(n, sizeof *row), *w = calloc(n, sizeof *w), *h = calloc(n, sizeof *h);
    layer_item *items = calloc(n, sizeof *items);
    char **ids = calloc(n, sizeof *ids);
    int rc = -1;
    if (!layer || !src || !dst || !row || !w || !h || !items || !ids) goto done;
    for (size_t i = 0; i < n; i++) {
        ids[i] = fg_strdup(fe_doc_node_id(doc, i));
        if (!ids[i]) goto done;
        fe_doc_node_size(doc, ids[i], &w[i], &h[i]);
    }
    /* Longest path from a source: relax every wire; n rounds bound it
     * even when a (broken) file has a cycle. */
    size_t links = 0;
    for (size_t k = 0; k < nw; k++) {
        fe_wire wi;
        fe_doc_wire(doc, k, &wi);
        size_t s = index_of(doc, wi.src_node, n), d = index_of(doc, wi.node, n);
        if (s < n && d < n && s != d) {
            src[links] = s;
            dst[links++] = d;
        }
    }
    for (size_t round = 0; round < n; round++) {
        int changed = 0;
        for (size_t k = 0; k < links; k++)
            if (layer[dst[k]] < layer[src[k]] + 1 && layer[src[k]] + 1 < n) {
                layer[dst[k]] = layer[src[k]] + 1;
                changed = 1;
            }
        if (!changed) break;
    }
    size_t layers = 0;
    for (size_t i = 0; i < n; i++)
        if (layer[i] + 1 > layers) layers = layer[i] + 1;
    /* Nodes that feed nothing (exporters, players) go in the last column,
     * where the graph's results are read. */
    for (size_t i = 0; i < n; i++) {
        const fe_port *p;
        int feeds = 0;
        for (size_t k = 0; k < links && !feeds; k++) feeds = src[k] == i;
        if (!feeds && fe_doc_outputs(doc, ids[i], &p) == 0 && layer[i] > 0) layer[i] = layers - 1;
    }
    double x = 0;
    for (size_t l = 0; l < layers; l++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            if (layer[i] != l) continue;
            double sum = 0;
            size_t cnt = 0;
            for (size_t k = 0; k < links; k++)
                if (dst[k] == i && layer[src[k]] < l) {
                    sum += row[src[k]];
                    cnt++;
                }
            items[m].node = i;
            items[m++].key = cnt ? sum / (double)cnt : (double)i;
        }
        qsort(items, m, sizeof *items, by_key);
        double y = 0, widest = 0;
        for (size_t j = 0; j < m; j++) {
            size_t i = items[j].node;
            row[i] = (double)j;
            fe_doc_set_node_pos(doc, ids[i], x, y);
            y += h[i] + FE_NODE_GAP_Y;
            if (w[i] > widest) widest = w[i];
        }
        x += widest + FE_NODE_GAP_X;
    }
    rc = 0;
done:
    for (size_t i = 0; ids && i < n; i++) free(ids[i]);
    free(ids);
    free(layer);
    free(src);
    free(dst);
    free(row);
    free(w);
    free(h);
    free(items);
    return rc;
}
