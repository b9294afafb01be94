#define _POSIX_C_SOURCE 200809L
#include "fe_doc.h"
#include "fe_doc_internal.h"
#include "fe_recovery.h"

#include "fg_node_ports.h"

#include <stdlib.h>
#include <string.h>

/* ---- life -------------------------------------------------------- */

static fe_doc *doc_alloc(const fg_registry *reg) {
    fe_doc *doc = calloc(1, sizeof *doc);
    if (!doc) return NULL;
    doc->reg = reg;
    doc->revision = doc->graph_revision = 1;
    doc->cache_rev = 0;
    return doc;
}

fe_doc *fe_doc_new(const fg_registry *reg) {
    fe_doc *doc = doc_alloc(reg);
    if (!doc) return NULL;
    doc->g = fg_graph_new();
    doc->saved_text = doc->g ? fg_graph_to_text(doc->g) : NULL;
    if (!doc->g || !doc->saved_text) {
        fe_doc_free(doc);
        return NULL;
    }
    return doc;
}

/* Check what fe_doc needs of a loaded graph: an object with the format
 * version this editor reads, "nodes" an object of objects, "ui" an object.
 * Each problem is one located diagnostic. */
int fe_doc_check_graph(const fg_graph *g, fg_diags *d) {
    const cJSON *doc = fg_graph_json(g);
    size_t before = d ? d->count : 0;
    fg_diags scratch = {0};
    if (!d) d = &scratch;
    if (!cJSON_IsObject(doc)) {
        fg_graph_diag(g, d, "", 0, "expected a graph object {\"facegraph\": %d, \"nodes\": {...}}", FG_GRAPH_FORMAT);
        fg_diags_free(&scratch);
        return -1;
    }
    const cJSON *ver = cJSON_GetObjectItemCaseSensitive(doc, "facegraph");
    if (!ver) {
        fg_graph_diag(g, d, "", 0, "missing \"facegraph\": %d (the graph format version)", FG_GRAPH_FORMAT);
    } else if (!cJSON_IsNumber(ver) || ver->valuedouble != FG_GRAPH_FORMAT) {
        char *got = fg_graph_got(g, "facegraph", ver);
        if (cJSON_IsNumber(ver) && ver->valuedouble > FG_GRAPH_FORMAT)
            fg_graph_diag(g, d, "facegraph", 0,
                          "graph format version %s is newer than this editor reads (%d): opening it would lose what "
                          "the newer format means",
                          got ? got : "?", FG_GRAPH_FORMAT);
        else
            fg_graph_diag(g, d, "facegraph", 0, "expected the format version %d, got %s", FG_GRAPH_FORMAT,
                          got ? got : "?");
        free(got);
    }
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(doc, "nodes");
    if (!nodes) {
        fg_graph_diag(g, d, "", 0, "missing \"nodes\": {...}");
    } else if (!cJSON_IsObject(nodes)) {
        char *got = fg_graph_got(g, "nodes", nodes);
        fg_graph_diag(g, d, "nodes", 0, "expected an object of nodes {\"id\": {\"type\": ...}}, got %s",
                      got ? got : "?");
        free(got);
    } else {
        const cJSON *n;
        cJSON_ArrayForEach(n, nodes) {
            char *path = fg_strfmt("nodes.%s", n->string);
            if (!cJSON_IsObject(n)) {
                char *got = fg_graph_got(g, path ? path : "nodes", n);
                fg_graph_diag(g, d, path ? path : "nodes", 0, "expected a node object {\"type\": ...}, got %s",
                              got ? got : "?");
                free(got);
            } else {
                const char *keys[] = {"params", "inputs"};
                for (int k = 0; k < 2; k++) {
                    const cJSON *o = cJSON_GetObjectItemCaseSensitive(n, keys[k]);
                    if (o && !cJSON_IsObject(o)) {
                        char *sub = fg_strfmt("%s.%s", path ? path : "nodes", keys[k]);
                        char *got = fg_graph_got(g, sub ? sub : "nodes", o);
                        fg_graph_diag(g, d, sub ? sub : "nodes", 0, "expected an object, got %s", got ? got : "?");
                        free(got);
                        free(sub);
                    }
                }
            }
            free(path);
        }
    }
    const cJSON *ui = cJSON_GetObjectItemCaseSensitive(doc, "ui");
    if (ui && !cJSON_IsObject(ui)) {
        char *got = fg_graph_got(g, "ui", ui);
        fg_graph_diag(g, d, "ui", 0, "expected an object (the editor's state), got %s", got ? got : "?");
        free(got);
    }
    int bad = d->count != before;
    fg_diags_free(&scratch);
    return bad ? -1 : 0;
}

fe_doc *fe_doc_open(const fg_registry *reg, const char *path, fg_diags *d) {
    fg_graph *g = fg_graph_load_file(path, d);
    if (!g) return NULL;
    if (fe_doc_check_graph(g, d)) {
        fg_graph_free(g);
        return NULL;
    }
    fe_doc *doc = doc_alloc(reg);
    if (!doc) {
        fg_graph_free(g);
        fg_diags_add(d, path, 0, 0, NULL, "out of memory");
        return NULL;
    }
    doc->g = g;
    doc->path = fg_strdup(path);
    fe_doc_place_unpositioned(doc);
    /* A layout made for a file without positions is not a change. */
    doc->saved_text = fg_graph_to_text(doc->g);
    if (!doc->path || !doc->saved_text) {
        fg_diags_add(d, path, 0, 0, NULL, "out of memory");
        fe_doc_free(doc);
        return NULL;
    }
    return doc;
}

void fe_doc_free(fe_doc *doc) {
    if (!doc) return;
    fe_doc_cache_clear(doc);
    fg_graph_free(doc->g);
    free(doc->path);
    free(doc->saved_text);
    free(doc->mod_text);
    free(doc);
}

char *fe_doc_text(const fe_doc *doc) { return fg_graph_to_text(doc->g); }

/* 1 when the parts of two graph documents the runner reads differ. */
static int graph_part_differs(const cJSON *a, const cJSON *b) {
    const cJSON *it;
    size_t na = 0, nb = 0;
    cJSON_ArrayForEach(it, a) {
        if (it->string && strcmp(it->string, "ui") == 0) continue;
        na++;
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(b, it->string);
        if (!o || !cJSON_Compare(it, o, 1)) return 1;
    }
    cJSON_ArrayForEach(it, b) if (!(it->string && strcmp(it->string, "ui") == 0)) nb++;
    return na != nb;
}

int fe_doc_set_text(fe_doc *doc, const char *text, fg_diags *d) {
    return fe_doc_set_text_named(doc, doc->path ? doc->path : "untitled", text, d);
}

int fe_doc_set_text_named(fe_doc *doc, const char *name, const char *text, fg_diags *d) {
    fg_graph *g = fg_graph_load_text(name, fg_graph_dir(doc->g), text, strlen(text), d);
    if (!g) return -1;
    if (fe_doc_check_graph(g, d)) {
        fg_graph_free(g);
        return -1;
    }
    int graph_changed = graph_part_differs(fg_graph_json(doc->g), fg_graph_json(g));
    fe_doc_cache_clear(doc); /* it points into the old tree */
    fg_graph_free(doc->g);
    doc->g = g;
    fe_doc_touch(doc, graph_changed);
    return 0;
}

int fe_doc_save(fe_doc *doc, const char *path, fg_diags *d) {
    if (!path) path = doc->path;
    if (!path) {
        fg_diags_add(d, "untitled", 0, 0, NULL, "the document has no file yet: save it as a file");
        return -1;
    }
    char *new_path = fg_strdup(path); /* path may be doc->path itself */
    char *text = fg_graph_to_text(doc->g);
    if (!new_path || !text) {
        fg_diags_add(d, path, 0, 0, NULL, "out of memory");
        free(new_path);
        free(text);
        return -1;
    }
    if (fg_graph_save(doc->g, new_path, d)) {
        free(new_path);
        free(text);
        return -1;
    }
    char *old_path = doc->path;
    if (!old_path || strcmp(old_path, new_path) != 0) {
        /* Saved elsewhere: reload under the new name and folder, so
         * messages name the new file and relative PATH params resolve
         * beside it. */
        const char *slash = strrchr(new_path, '/');
        char *dir = slash ? fg_strfmt("%.*s", (int)(slash - new_path + (slash == new_path)), new_path) : fg_strdup(".");
        fg_graph *g = dir ? fg_graph_load_text(new_path, dir, text, strlen(text), NULL) : NULL;
        free(dir);
        if (g) {
            fe_doc_cache_clear(doc);
            fg_graph_free(doc->g);
            doc->g = g;
        }
        fe_recovery_remove(old_path); /* NULL: the untitled one */
        doc->path = new_path;
        free(old_path);
        fe_doc_touch(doc, 0);
    } else {
        free(new_path);
    }
    fe_recovery_remove(doc->path);
    free(doc->saved_text);
    doc->saved_text = text;
    doc->mod_rev = 0;
    return 0;
}

const char *fe_doc_path(const fe_doc *doc) { return doc->path; }
const char *fe_doc_dir(const fe_doc *doc) { return fg_graph_dir(doc->g); }

int fe_doc_modified(const fe_doc *doc) {
    fe_doc *m = (fe_doc *)doc; /* the answer is cached per revision */
    if (m->mod_rev != doc->revision) {
        char *text = fg_graph_to_text(doc->g);
        m->modified = !text || !doc->saved_text || strcmp(text, doc->saved_text) != 0;
        free(text);
        m->mod_rev = doc->revision;
    }
    return m->modified;
}

uint64_t fe_doc_revision(const fe_doc *doc) { return doc->revision; }
uint64_t fe_doc_graph_revision(const fe_doc *doc) { return doc->graph_revision; }
const fg_graph *fe_doc_graph(const fe_doc *doc) { return doc->g; }
const fg_registry *fe_doc_registry(const fe_doc *doc) { return doc->reg; }

void fe_doc_touch(fe_doc *doc, int graph_changed) {
    doc->revision++;
    if (graph_changed) doc->graph_revision++;
}

/* ---- JSON access --------------------------------------------------- */

cJSON *fe_doc_nodes_json(const fe_doc *doc) { return cJSON_GetObjectItemCaseSensitive(fg_graph_json(doc->g), "nodes"); }

cJSON *fe_doc_node_json(const fe_doc *doc, const char *id) {
    cJSON *nodes = fe_doc_nodes_json(doc);
    return id && cJSON_IsObject(nodes) ? cJSON_GetObjectItemCaseSensitive(nodes, id) : NULL;
}

/* ---- nodes ------------------------------------------------------- */

size_t fe_doc_node_count(const fe_doc *doc) { return fe_doc_cache(doc)->node_count; }

const char *fe_doc_node_id(const fe_doc *doc, size_t i) {
    const fe_doc_cache_t *c = fe_doc_cache(doc);
    return i < c->node_count ? c->nodes[i].id : NULL;
}

int fe_doc_has_node(const fe_doc *doc, const char *id) { return fe_doc_node_json(doc, id) != NULL; }

const char *fe_doc_node_type_id(const fe_doc *doc, const char *id) {
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(fe_doc_node_json(doc, id), "type");
    return cJSON_IsString(t) ? t->valuestring : NULL;
}

const fg_node_type *fe_doc_node_type(const fe_doc *doc, const char *id) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    return n ? n->type : NULL;
}

const cJSON *fe_doc_node_params(const fe_doc *doc, const char *id) {
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(fe_doc_node_json(doc, id), "params");
    return cJSON_IsObject(p) ? p : NULL;
}

const char *fe_doc_node_missing(const fe_doc *doc, const char *id) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    return n ? n->missing : NULL;
}

/* ---- ports and wires --------------------------------------------- */

size_t fe_doc_inputs(const fe_doc *doc, const char *id, const fe_port **out) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    *out = n ? n->in : NULL;
    return n ? n->n_in : 0;
}

size_t fe_doc_outputs(const fe_doc *doc, const char *id, const fe_port **out) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    *out = n ? n->out : NULL;
    return n ? n->n_out : 0;
}

const char *fe_doc_ports_error(const fe_doc *doc, const char *id) {
    const fe_node_cache *n = fe_doc_cached_node(doc, id);
    return n ? n->ports_error : NULL;
}

const char *fe_doc_input_source(const fe_doc *doc, const char *id, const char *port) {
    const cJSON *inputs = cJSON_GetObjectItemCaseSensitive(fe_doc_node_json(doc, id), "inputs");
    const cJSON *s = cJSON_IsObject(inputs) && port ? cJSON_GetObjectItemCaseSensitive(inputs, port) : NULL;
    return cJSON_IsString(s) ? s->valuestring : NULL;
}

size_t fe_doc_wire_count(const fe_doc *doc) { return fe_doc_cache(doc)->wire_count; }

int fe_doc_wire(const fe_doc *doc, size_t i, fe_wire *w) {
    const fe_doc_cache_t *c = fe_doc_cache(doc);
    if (i >= c->wire_count) return -1;
    *w = c->wires[i];
    return 0;
}

int fe_doc_input_dangling(const fe_doc *doc, const char *id, const char *port) {
    const fe_doc_cache_t *c = fe_doc_cache(doc);
    for (size_t i = 0; i < c->wire_count; i++)
        if (strcmp(c->wires[i].node, id) == 0 && strcmp(c->wires[i].port, port) == 0) return c->wires[i].dangling;
    return 0;
}

const fe_port *fe_doc_find_port(const fe_port *ports, size_t n, const char *id) {
    for (size_t i = 0; i < n; i++)
        if (strcmp(ports[i].id, id) == 0) return &ports[i];
    return NULL;
}
