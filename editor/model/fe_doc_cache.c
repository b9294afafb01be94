/* The per-revision view of the document: each node's type, its current
 * ports, and the wires with their dangling state. */
#define _POSIX_C_SOURCE 200809L
#include "fe_doc_internal.h"

#include "fg_node_ports.h"

#include <stdlib.h>
#include <string.h>

int fe_split_source(const char *src, char **node, char **port) {
    *node = *port = NULL;
    const char *dot = src ? strchr(src, '.') : NULL;
    if (!dot || dot == src || !dot[1]) return -1;
    *node = fg_strfmt("%.*s", (int)(dot - src), src);
    *port = fg_strdup(dot + 1);
    if (!*node || !*port) {
        free(*node);
        free(*port);
        *node = *port = NULL;
        return -1;
    }
    return 0;
}

static const char *keep_string(fe_doc_cache_t *c, char *s) {
    if (!s) return NULL;
    if (c->string_count == c->string_cap) {
        size_t cap = c->string_cap ? c->string_cap * 2 : 32;
        char **n = realloc(c->strings, cap * sizeof *n);
        if (!n) {
            free(s);
            return NULL;
        }
        c->strings = n;
        c->string_cap = cap;
    }
    c->strings[c->string_count++] = s;
    return s;
}

static int push_port(fe_port **arr, size_t *n, size_t *cap, const fe_port *p) {
    if (*n == *cap) {
        size_t nc = *cap ? *cap * 2 : 8;
        fe_port *a = realloc(*arr, nc * sizeof *a);
        if (!a) return -1;
        *arr = a;
        *cap = nc;
    }
    (*arr)[(*n)++] = *p;
    return 0;
}

void fe_doc_cache_clear(fe_doc *doc) {
    fe_doc_cache_t *c = &doc->cache;
    for (size_t i = 0; i < c->node_count; i++) {
        fe_node_cache *n = &c->nodes[i];
        free(n->missing);
        free(n->ports_error);
        if (n->have_dp) fg_default_ports_free(&n->dp);
        free(n->in);
        free(n->out);
    }
    free(c->nodes);
    free(c->wires);
    for (size_t i = 0; i < c->string_count; i++) free(c->strings[i]);
    free(c->strings);
    memset(c, 0, sizeof *c);
    doc->cache_rev = 0;
}

/* Why a type is not loaded: the registry's reason, and the plugin file
 * the index remembers for it when the reason does not name one. */
static char *missing_reason(const fe_doc *doc, const char *type) {
    char *why = NULL;
    fg_registry_find(doc->reg, type, &why);
    const char *file = fg_registry_indexed_file(doc->reg, type);
    char *r;
    if (file && (!why || !strstr(why, file)))
        r = fg_strfmt("node type \"%s\" is not loaded: its plugin file %s is missing or does not load", type, file);
    else r = fg_strfmt("%s", why ? why : "not loaded");
    free(why);
    return r;
}

static void node_ports(fe_doc *doc, fe_node_cache *n, const cJSON *json) {
    const fg_node_desc *nd = n->type->desc;
    if (nd->ports) {
        const cJSON *params = cJSON_GetObjectItemCaseSensitive(json, "params");
        char *why = NULL;
        if (fg_node_ports_get(n->type, params, fg_graph_dir(doc->g), &n->dp, &why) == 0) {
            n->have_dp = 1;
        } else {
            n->ports_error = why ? why : fg_strdup("ports() failed");
            return;
        }
        for (size_t i = 0; i < n->dp.input_count; i++) {
            const fg_port_desc *p = fg_port_at(n->dp.inputs, i);
            fe_port fp = {p->id, p->type, p->optional, p->doc};
            push_port(&n->in, &n->n_in, &n->cap_in, &fp);
        }
        for (size_t i = 0; i < n->dp.output_count; i++) {
            const fg_port_desc *p = fg_port_at(n->dp.outputs, i);
            fe_port fp = {p->id, p->type, 0, p->doc};
            push_port(&n->out, &n->n_out, &n->cap_out, &fp);
        }
        return;
    }
    for (size_t i = 0; i < nd->input_count; i++) {
        const fg_port_desc *p = fg_desc_input(nd, i);
        fe_port fp = {p->id, p->type, p->optional, p->doc};
        push_port(&n->in, &n->n_in, &n->cap_in, &fp);
    }
    for (size_t i = 0; i < nd->output_count; i++) {
        const fg_port_desc *p = fg_desc_output(nd, i);
        fe_port fp = {p->id, p->type, 0, p->doc};
        push_port(&n->out, &n->n_out, &n->cap_out, &fp);
    }
}

/* A node whose ports are not known (placeholder, or ports() refused its
 * params) has the ports its links name, of any type. */
static int ports_unknown(const fe_node_cache *n) { return !n->type || n->ports_error; }

static fe_node_cache *find_node(fe_doc_cache_t *c, const char *id) {
    for (size_t i = 0; i < c->node_count; i++)
        if (strcmp(c->nodes[i].id, id) == 0) return &c->nodes[i];
    return NULL;
}

static void build(fe_doc *doc) {
    fe_doc_cache_t *c = &doc->cache;
    cJSON *nodes = fe_doc_nodes_json(doc);
    size_t count = (size_t)cJSON_GetArraySize(nodes);
    c->nodes = calloc(count ? count : 1, sizeof *c->nodes);
    if (!c->nodes) return;
    size_t links = 0;
    const cJSON *json;
    cJSON_ArrayForEach(json, nodes) {
        if (!cJSON_IsObject(json) || !json->string) continue;
        fe_node_cache *n = &c->nodes[c->node_count++];
        n->id = json->string;
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(json, "type");
        if (!cJSON_IsString(type)) {
            n->missing = fg_strdup("the node has no \"type\"");
        } else if (!(n->type = fg_registry_find(doc->reg, type->valuestring, NULL))) {
            n->missing = missing_reason(doc, type->valuestring);
        } else {
            node_ports(doc, n, json);
        }
        const cJSON *inputs = cJSON_GetObjectItemCaseSensitive(json, "inputs");
        const cJSON *in;
        cJSON_ArrayForEach(in, inputs) {
            if (!cJSON_IsString(in)) continue;
            links++;
            if (ports_unknown(n) && !fe_doc_find_port(n->in, n->n_in, in->string)) {
                fe_port fp = {in->string, FG_TYPE_ANY, 1, NULL};
                push_port(&n->in, &n->n_in, &n->cap_in, &fp);
            }
        }
    }
    c->wires = calloc(links ? links : 1, sizeof *c->wires);
    if (!c->wires) return;
    for (size_t i = 0; i < c->node_count; i++) {
        fe_node_cache *n = &c->nodes[i];
        const cJSON *inputs = cJSON_GetObjectItemCaseSensitive(fe_doc_node_json(doc, n->id), "inputs");
        const cJSON *in;
        cJSON_ArrayForEach(in, inputs) {
            if (!cJSON_IsString(in)) continue;
            char *sn = NULL, *sp = NULL;
            fe_split_source(in->valuestring, &sn, &sp);
            fe_wire *w = &c->wires[c->wire_count++];
            w->node = n->id;
            w->port = in->string;
            w->src_node = sn ? keep_string(c, sn) : "";
            w->src_port = sp ? keep_string(c, sp) : "";
            if (!w->src_node) w->src_node = "";
            if (!w->src_port) w->src_port = "";
            fe_node_cache *src = find_node(c, w->src_node);
            if (src && ports_unknown(src) && *w->src_port && !fe_doc_find_port(src->out, src->n_out, w->src_port)) {
                fe_port fp = {w->src_port, FG_TYPE_ANY, 0, NULL};
                push_port(&src->out, &src->n_out, &src->cap_out, &fp);
            }
        }
    }
    for (size_t i = 0; i < c->wire_count; i++) {
        fe_wire *w = &c->wires[i];
        fe_node_cache *dst = find_node(c, w->node);
        fe_node_cache *src = find_node(c, w->src_node);
        w->dangling = !src || !fe_doc_find_port(src->out, src->n_out, w->src_port) ||
                      !fe_doc_find_port(dst->in, dst->n_in, w->port);
    }
}

const fe_doc_cache_t *fe_doc_cache(const fe_doc *cdoc) {
    fe_doc *doc = (fe_doc *)cdoc; /* a cache: rebuilt behind the const */
    /* Positions and the rest of "ui" change no port or wire: a drag does
     * not rebuild it.  Replacing the JSON tree clears it (fe_doc_cache_clear). */
    if (doc->cache_rev != doc->graph_revision) {
        fe_doc_cache_clear(doc);
        build(doc);
        doc->cache_rev = doc->graph_revision;
    }
    return &doc->cache;
}

const fe_node_cache *fe_doc_cached_node(const fe_doc *doc, const char *id) {
    if (!id) return NULL;
    return find_node((fe_doc_cache_t *)fe_doc_cache(doc), id);
}
