/* Graph edits: add, remove, connect, disconnect, set a param, duplicate,
 * copy and paste.  Every change goes through fg_graph_*; arguments are
 * copied first, since a caller may pass strings the edit frees (an id
 * from fe_doc_node_id, a port from fe_doc_wire). */
#define _POSIX_C_SOURCE 200809L
#include "fe_doc_internal.h"
#include "fe_selection.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FE_PASTE_MAX_BYTES (4u << 20)

static int is_id_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

/* A list of malloc'ed strings. */
typedef struct strlist {
    char **v;
    size_t n, cap;
} strlist;

static int strlist_push(strlist *l, const char *s) {
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 8;
        char **v = realloc(l->v, cap * sizeof *v);
        if (!v) return -1;
        l->v = v;
        l->cap = cap;
    }
    char *c = fg_strdup(s ? s : "");
    if (!c) return -1;
    l->v[l->n++] = c;
    return 0;
}

static int strlist_has(const strlist *l, const char *s) {
    for (size_t i = 0; i < l->n; i++)
        if (strcmp(l->v[i], s) == 0) return 1;
    return 0;
}

static void strlist_free(strlist *l) {
    for (size_t i = 0; i < l->n; i++) free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

/* A fresh node id from base: base itself, else base_2, base_3, ...;
 * taken also holds ids chosen but not yet added. */
static void fresh_id(const fe_doc *doc, const char *base, const strlist *taken, char out[FE_ID_MAX]) {
    char stem[FE_ID_MAX - 12];
    size_t n = 0;
    for (const char *s = base; *s && n + 1 < sizeof stem; s++) stem[n++] = is_id_char(*s) ? *s : '_';
    stem[n] = 0;
    if (n == 0 || (stem[0] >= '0' && stem[0] <= '9') || stem[0] == '-') {
        memmove(stem + 1, stem, n + 1 < sizeof stem - 1 ? n + 1 : sizeof stem - 2);
        stem[0] = 'n';
        stem[sizeof stem - 1] = 0;
    }
    /* "mixer_2" copied again gives "mixer_3", not "mixer_2_2". */
    char *us = strrchr(stem, '_');
    if (us && us[1]) {
        char *p = us + 1;
        while (*p >= '0' && *p <= '9') p++;
        if (!*p && us != stem) *us = 0;
    }
    snprintf(out, FE_ID_MAX, "%s", stem);
    for (unsigned k = 2; fe_doc_has_node(doc, out) || (taken && strlist_has(taken, out)); k++)
        snprintf(out, FE_ID_MAX, "%s_%u", stem, k);
}

static void say(char *why, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(char *why, size_t size, const char *fmt, ...) {
    if (!why || !size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, size, fmt, ap);
    va_end(ap);
}

static void remove_node_ui(fe_doc *doc, const char *id) {
    cJSON *ui = cJSON_GetObjectItemCaseSensitive(fg_graph_json(doc->g), "ui");
    cJSON *nodes = cJSON_IsObject(ui) ? cJSON_GetObjectItemCaseSensitive(ui, "nodes") : NULL;
    if (cJSON_IsObject(nodes)) cJSON_DeleteItemFromObjectCaseSensitive(nodes, id);
}

/* ---- add, remove -------------------------------------------------- */

int fe_doc_add_node(fe_doc *doc, const char *type, double x, double y, char id_out[FE_ID_MAX]) {
    const fg_node_type *t = type ? fg_registry_find(doc->reg, type, NULL) : NULL;
    if (!t) return -1;
    const char *dot = strrchr(t->desc->id, '.');
    char id[FE_ID_MAX];
    fresh_id(doc, dot ? dot + 1 : t->desc->id, NULL, id);
    if (fg_graph_add_node(doc->g, id, t->full_id, NULL)) return -1;
    fe_doc_touch(doc, 1);
    fe_doc_set_node_pos(doc, id, x, y);
    if (id_out) snprintf(id_out, FE_ID_MAX, "%s", id);
    return 0;
}

int fe_doc_remove_nodes(fe_doc *doc, const char *const *ids, size_t n) {
    strlist copy = {0};
    for (size_t i = 0; i < n; i++)
        if (ids[i] && strlist_push(&copy, ids[i])) {
            strlist_free(&copy);
            return -1;
        }
    size_t removed = 0;
    for (size_t i = 0; i < copy.n; i++) {
        if (fg_graph_remove_node(doc->g, copy.v[i]) == 0) {
            remove_node_ui(doc, copy.v[i]);
            removed++;
        }
    }
    if (removed) fe_doc_touch(doc, 1);
    strlist_free(&copy);
    return removed ? 0 : -1;
}

/* ---- wires ------------------------------------------------------- */

/* 1 when `from` is upstream of `to` (to depends on from), or the same. */
static int upstream(const fe_doc *doc, const char *from, const char *to, int depth) {
    if (strcmp(from, to) == 0) return 1;
    if (depth > 10000) return 1; /* a cycle already in the file: refuse */
    const cJSON *inputs = cJSON_GetObjectItemCaseSensitive(fe_doc_node_json(doc, to), "inputs");
    const cJSON *in;
    cJSON_ArrayForEach(in, inputs) {
        if (!cJSON_IsString(in)) continue;
        const char *dot = strchr(in->valuestring, '.');
        if (!dot) continue;
        char src[256];
        snprintf(src, sizeof src, "%.*s", (int)(dot - in->valuestring), in->valuestring);
        if (fe_doc_has_node(doc, src) && upstream(doc, from, src, depth + 1)) return 1;
    }
    return 0;
}

static int ports_known(const fe_doc *doc, const char *id) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    return n && n->type && !n->ports_error;
}

static int check_connect(const fe_doc *doc, const char *node, const char *port, const char *src_node,
                         const char *src_port, char *why, size_t ws) {
    if (!fe_doc_has_node(doc, node)) return say(why, ws, "no node \"%s\"", node), -1;
    if (!fe_doc_has_node(doc, src_node)) return say(why, ws, "no node \"%s\"", src_node), -1;
    if (!fg_is_ident(port) || !fg_is_ident(src_port)) return say(why, ws, "malformed port name"), -1;
    if (strcmp(node, src_node) == 0) return say(why, ws, "a node cannot feed itself"), -1;
    const fe_port *ins, *outs;
    size_t ni = fe_doc_inputs(doc, node, &ins), no = fe_doc_outputs(doc, src_node, &outs);
    const fe_port *in = fe_doc_find_port(ins, ni, port), *out = fe_doc_find_port(outs, no, src_port);
    if (!in && ports_known(doc, node)) return say(why, ws, "%s has no input \"%s\"", node, port), -1;
    if (!out && ports_known(doc, src_node)) return say(why, ws, "%s has no output \"%s\"", src_node, src_port), -1;
    int tin = in ? in->type : FG_TYPE_ANY, tout = out ? out->type : FG_TYPE_ANY;
    if (tin != FG_TYPE_ANY && tout != FG_TYPE_ANY && tin != tout)
        return say(why, ws, "%s.%s gives %s, but %s.%s takes %s", src_node, src_port, fg_type_name(tout), node, port,
                   fg_type_name(tin)),
               -1;
    if (upstream(doc, node, src_node, 0))
        return say(why, ws, "%s already depends on %s: the wire would make a cycle", src_node, node), -1;
    return 0;
}

int fe_doc_connect(fe_doc *doc, const char *node, const char *port, const char *src_node, const char *src_port,
                   char *why, size_t why_size) {
    if (why && why_size) why[0] = 0;
    if (!node || !port || !src_node || !src_port) return say(why, why_size, "incomplete wire"), -1;
    char *n = fg_strdup(node), *p = fg_strdup(port), *src = fg_strfmt("%s.%s", src_node, src_port);
    int rc = -1;
    if (!n || !p || !src) {
        say(why, why_size, "out of memory");
    } else if (check_connect(doc, n, p, src_node, src_port, why, why_size) == 0) {
        const char *old = fe_doc_input_source(doc, n, p);
        if (old && strcmp(old, src) == 0) {
            rc = 0;
        } else if (fg_graph_connect(doc->g, n, p, src, NULL) == 0) {
            fe_doc_touch(doc, 1);
            rc = 0;
        } else {
            say(why, why_size, "cannot change the inputs of %s", n);
        }
    }
    free(n);
    free(p);
    free(src);
    return rc;
}

int fe_doc_disconnect(fe_doc *doc, const char *node, const char *port) {
    if (!fe_doc_input_source(doc, node, port)) return -1;
    char *n = fg_strdup(node), *p = fg_strdup(port);
    int rc = n && p ? fg_graph_connect(doc->g, n, p, NULL, NULL) : -1;
    if (rc == 0) fe_doc_touch(doc, 1);
    free(n);
    free(p);
    return rc;
}

/* ---- params ------------------------------------------------------ */

int fe_doc_set_param(fe_doc *doc, const char *node, const char *param, cJSON *value) {
    if (!node || !param) {
        cJSON_Delete(value);
        return -1;
    }
    const fg_node_type *t = fe_doc_node_type(doc, node);
    int known = !t;
    for (size_t i = 0; t && i < t->desc->param_count; i++)
        if (strcmp(fg_desc_param(t->desc, i)->id, param) == 0) known = 1;
    if (!fe_doc_has_node(doc, node) || !known || !fg_is_ident(param)) {
        cJSON_Delete(value);
        return -1;
    }
    char *n = fg_strdup(node), *p = fg_strdup(param);
    int rc = -1;
    const cJSON *params = fe_doc_node_params(doc, node);
    const cJSON *old = params ? cJSON_GetObjectItemCaseSensitive(params, param) : NULL;
    if (!n || !p) {
        cJSON_Delete(value);
    } else if (!value) {
        rc = old ? fg_graph_unset_param(doc->g, n, p) : 0;
        if (old && rc == 0) fe_doc_touch(doc, 1);
    } else if (old && cJSON_Compare(old, value, 1)) {
        cJSON_Delete(value);
        rc = 0;
    } else {
        rc = fg_graph_set_param(doc->g, n, p, value, NULL, NULL);
        if (rc == 0) fe_doc_touch(doc, 1);
    }
    free(n);
    free(p);
    return rc;
}

/* ---- inserting nodes (duplicate, paste) ---------------------------- */

static const cJSON *ui_nodes_of(const cJSON *graph) {
    const cJSON *ui = cJSON_GetObjectItemCaseSensitive(graph, "ui");
    const cJSON *nodes = cJSON_IsObject(ui) ? cJSON_GetObjectItemCaseSensitive(ui, "nodes") : NULL;
    return cJSON_IsObject(nodes) ? nodes : NULL;
}

static int pos_of(const cJSON *ui_nodes, const char *id, double *x, double *y) {
    const cJSON *pos = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(ui_nodes, id), "pos");
    const cJSON *a = cJSON_GetArrayItem(pos, 0), *b = cJSON_GetArrayItem(pos, 1);
    if (cJSON_GetArraySize(pos) != 2 || !cJSON_IsNumber(a) || !cJSON_IsNumber(b)) return -1;
    *x = a->valuedouble;
    *y = b->valuedouble;
    return 0;
}

static const char *mapped(const strlist *from, const strlist *to, const char *id) {
    for (size_t i = 0; i < from->n; i++)
        if (strcmp(from->v[i], id) == 0) return to->v[i];
    return NULL;
}

/* Add the nodes of `nodes` (a graph's "nodes" object) with fresh ids where
 * they clash, moved by (dx, dy).  Links among them follow the renames;
 * links to other nodes are kept when keep_outside (and the node exists
 * here), else dropped. */
static int insert_nodes(fe_doc *doc, const cJSON *nodes, const cJSON *ui_nodes, double dx, double dy, int keep_outside,
                        fe_selection *created) {
    strlist olds = {0}, news = {0};
    const cJSON *n;
    int rc = 0;
    cJSON_ArrayForEach(n, nodes) {
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(n, "type");
        if (!cJSON_IsString(type) || !n->string) continue;
        char id[FE_ID_MAX];
        if (strlen(n->string) < FE_ID_MAX && !fe_doc_has_node(doc, n->string) && !strlist_has(&news, n->string))
            snprintf(id, sizeof id, "%s", n->string);
        else fresh_id(doc, n->string, &news, id);
        if (strlist_push(&olds, n->string) || strlist_push(&news, id)) {
            rc = -1;
            goto done;
        }
    }
    for (size_t i = 0; i < olds.n; i++) {
        const cJSON *src = cJSON_GetObjectItemCaseSensitive(nodes, olds.v[i]);
        const char *id = news.v[i];
        if (fg_graph_add_node(doc->g, id, cJSON_GetObjectItemCaseSensitive(src, "type")->valuestring, NULL)) {
            rc = -1;
            continue;
        }
        const cJSON *it;
        cJSON_ArrayForEach(it, cJSON_GetObjectItemCaseSensitive(src, "params")) {
            cJSON *v = cJSON_Duplicate(it, 1);
            if (v) fg_graph_set_param(doc->g, id, it->string, v, NULL, NULL);
        }
        cJSON_ArrayForEach(it, cJSON_GetObjectItemCaseSensitive(src, "inputs")) {
            if (!cJSON_IsString(it)) continue;
            char *sn = NULL, *sp = NULL;
            if (fe_split_source(it->valuestring, &sn, &sp) == 0) {
                const char *to = mapped(&olds, &news, sn);
                char *link = to                                         ? fg_strfmt("%s.%s", to, sp)
                             : keep_outside && fe_doc_has_node(doc, sn) ? fg_strdup(it->valuestring)
                                                                        : NULL;
                if (link) fg_graph_connect(doc->g, id, it->string, link, NULL);
                free(link);
            }
            free(sn);
            free(sp);
        }
        fe_doc_touch(doc, 1);
        double x, y;
        if (pos_of(ui_nodes, olds.v[i], &x, &y) == 0) fe_doc_set_node_pos(doc, id, x + dx, y + dy);
        else fe_doc_set_node_pos(doc, id, dx + 40.0 * (double)i, dy + 40.0 * (double)i);
        const cJSON *c =
            cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(ui_nodes, olds.v[i]), "collapsed");
        if (cJSON_IsTrue(c)) fe_doc_set_collapsed(doc, id, 1);
        if (created) fe_selection_add(created, id);
    }
done:
    strlist_free(&olds);
    strlist_free(&news);
    return rc;
}

/* {"facegraph": 1, "nodes": {...}, "ui": {"nodes": {...}}} of the given
 * nodes; links to nodes outside the set are left out unless keep_outside. */
static cJSON *subgraph(const fe_doc *doc, const char *const *ids, size_t n, int keep_outside) {
    cJSON *root = cJSON_CreateObject();
    cJSON *nodes = cJSON_CreateObject(), *ui = cJSON_CreateObject(), *ui_nodes = cJSON_CreateObject();
    if (!root || !nodes || !ui || !ui_nodes) {
        cJSON_Delete(root);
        cJSON_Delete(nodes);
        cJSON_Delete(ui);
        cJSON_Delete(ui_nodes);
        return NULL;
    }
    cJSON_AddNumberToObject(root, "facegraph", FG_GRAPH_FORMAT);
    cJSON_AddItemToObject(root, "nodes", nodes);
    cJSON_AddItemToObject(ui, "nodes", ui_nodes);
    cJSON_AddItemToObject(root, "ui", ui);
    const cJSON *doc_ui = ui_nodes_of(fg_graph_json(doc->g));
    for (size_t i = 0; i < n; i++) {
        const cJSON *src = fe_doc_node_json(doc, ids[i]);
        if (!src || cJSON_GetObjectItemCaseSensitive(nodes, ids[i])) continue;
        cJSON *copy = cJSON_Duplicate(src, 1);
        if (!copy) continue;
        cJSON *inputs = cJSON_GetObjectItemCaseSensitive(copy, "inputs");
        for (cJSON *in = inputs ? inputs->child : NULL, *next; in; in = next) {
            next = in->next;
            int inside = 0;
            char *sn = NULL, *sp = NULL;
            if (cJSON_IsString(in) && fe_split_source(in->valuestring, &sn, &sp) == 0)
                for (size_t k = 0; k < n; k++) inside |= strcmp(ids[k], sn) == 0;
            free(sn);
            free(sp);
            if (!inside && !keep_outside) cJSON_Delete(cJSON_DetachItemViaPointer(inputs, in));
        }
        cJSON_AddItemToObject(nodes, ids[i], copy);
        const cJSON *nu = doc_ui ? cJSON_GetObjectItemCaseSensitive(doc_ui, ids[i]) : NULL;
        cJSON *nucopy = nu ? cJSON_Duplicate(nu, 1) : NULL;
        if (nucopy) cJSON_AddItemToObject(ui_nodes, ids[i], nucopy);
    }
    return root;
}

int fe_doc_duplicate(fe_doc *doc, const char *const *ids, size_t n, fe_selection *created) {
    cJSON *sub = subgraph(doc, ids, n, 1);
    if (!sub) return -1;
    int rc = -1;
    if (cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(sub, "nodes")) > 0)
        rc = insert_nodes(doc, cJSON_GetObjectItemCaseSensitive(sub, "nodes"), ui_nodes_of(sub), 30, 30, 1, created);
    cJSON_Delete(sub);
    return rc;
}

char *fe_doc_copy(const fe_doc *doc, const char *const *ids, size_t n) {
    cJSON *sub = subgraph(doc, ids, n, 0);
    char *s = sub ? cJSON_Print(sub) : NULL;
    cJSON_Delete(sub);
    char *t = s ? fg_strfmt("%s\n", s) : NULL;
    cJSON_free(s);
    return t;
}

int fe_doc_paste(fe_doc *doc, const char *text, double x, double y, fe_selection *created, fg_diags *d) {
    if (!text) return -1;
    /* Whatever was copied last, maybe not a graph: bound the work. */
    size_t len = strlen(text);
    if (len > FE_PASTE_MAX_BYTES) {
        fg_diags_add(d, "clipboard", 0, 0, NULL, "the clipboard holds %zu bytes, more than a graph (%u MiB at most)",
                     len, FE_PASTE_MAX_BYTES >> 20);
        return -1;
    }
    fg_graph *g = fg_graph_load_text("clipboard", fg_graph_dir(doc->g), text, len, d);
    if (!g) return -1;
    int rc = -1;
    if (fe_doc_check_graph(g, d) == 0) {
        const cJSON *root = fg_graph_json(g);
        const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(root, "nodes");
        const cJSON *ui_nodes = ui_nodes_of(root);
        double minx = INFINITY, miny = INFINITY;
        const cJSON *n;
        cJSON_ArrayForEach(n, nodes) {
            double px, py;
            if (pos_of(ui_nodes, n->string, &px, &py) == 0) {
                if (px < minx) minx = px;
                if (py < miny) miny = py;
            }
        }
        if (!isfinite(minx)) minx = miny = 0;
        if (cJSON_GetArraySize(nodes) == 0) fg_diags_add(d, "clipboard", 0, 0, NULL, "no nodes to paste");
        else rc = insert_nodes(doc, nodes, ui_nodes, x - minx, y - miny, 0, created);
    }
    fg_graph_free(g);
    return rc;
}
