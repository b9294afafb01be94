#define _POSIX_C_SOURCE 200809L
#include "fg_crash_guard.h"
#include "fg_clock.h"
#include "fg_default_ports.h"
#include "fg_graph.h"
#include "fg_suggest.h"
#include "fg_hash.h"
#include "fg_host.h"
#include "fg_validate_timer.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char *const top_keys[] = {"facegraph", "name", "description", "seed", "fps", "nodes", "ui", NULL};
static const char *const node_keys[] = {"type", "params", "inputs", NULL};

typedef struct link_text {
    char *node, *port; /* as written in the graph; NULL if unconnected */
    int bad;           /* given but malformed (already reported)       */
} link_text;

typedef struct vnode {
    const cJSON *json;
    int ports_ok;     /* ports known: links into/out of it can be checked */
    int inputs_bad;   /* "inputs" is not an object (already reported)     */
    link_text *links; /* per input port */
} vnode;

typedef struct vctx {
    const fg_graph *g;
    const fg_registry *r;
    fg_diags *d;
    fg_plan *p;
    vnode *v;
    int has_dups;
    double fps; /* the graph's rate (--fps or "fps"); 0: none   */
} vctx;

/* The frame rates a graph (and every exporter) may run at. */
static const double graph_rates[] = {24, 25, 30, 50, 60, 100};

static int is_graph_rate(double fps) {
    for (size_t i = 0; i < sizeof graph_rates / sizeof *graph_rates; i++)
        if (fps == graph_rates[i]) return 1;
    return 0;
}

static int in_list(const char *const *list, const char *s) {
    for (; *list; list++)
        if (strcmp(*list, s) == 0) return 1;
    return 0;
}

static char *join_list(const char *const *list) {
    size_t n = 1;
    for (const char *const *l = list; *l; l++) n += strlen(*l) + 2;
    char *s = malloc(n);
    if (!s) return NULL;
    s[0] = 0;
    for (const char *const *l = list; *l; l++) {
        if (l != list) strcat(s, ", ");
        strcat(s, *l);
    }
    return s;
}

/* Port ids of a plan port array as "a, b" (or "none"). */
static char *port_names(const fg_plan_port *ports, size_t n) {
    size_t len = 8;
    for (size_t i = 0; i < n; i++) len += strlen(ports[i].id) + 2;
    char *s = malloc(len);
    if (!s) return NULL;
    strcpy(s, n ? "" : "none");
    for (size_t i = 0; i < n; i++) {
        if (i) strcat(s, ", ");
        strcat(s, ports[i].id);
    }
    return s;
}

static char *param_names(const fg_node_desc *nd) {
    size_t len = 8;
    for (size_t i = 0; i < nd->param_count; i++) len += strlen(fg_desc_param(nd, i)->id) + 2;
    char *s = malloc(len);
    if (!s) return NULL;
    strcpy(s, nd->param_count ? "" : "none");
    for (size_t i = 0; i < nd->param_count; i++) {
        if (i) strcat(s, ", ");
        strcat(s, fg_desc_param(nd, i)->id);
    }
    return s;
}

static const char *param_type_name(int t) {
    static const char *const names[] = {"bool", "int",    "float", "enum",   "string",
                                        "path", "output", "curve", "layout", "list"};
    return t >= 0 && t <= FG_PARAM_LIST ? names[t] : "?";
}

static int valid_node_id(const char *s) {
    if (!s || !((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || *s == '_')) return 0;
    for (s++; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') || *s == '_' ||
              *s == '-'))
            return 0;
    return 1;
}

/* A later sibling with the same key as an earlier one: cJSON keeps both, the
 * position index already reported it. */
static int repeated_key(const struct vctx *c, const cJSON *item) {
    if (!c->has_dups) return 0; /* without duplicates in the text, skip the scan */
    for (const cJSON *p = item->prev; p && p->next; p = p->prev)
        if (p->string && strcmp(p->string, item->string) == 0) return 1;
    return 0;
}

static void diag_got(vctx *c, const char *path, const cJSON *item, const char *fmt) {
    char *got = fg_graph_got(c->g, path, item);
    fg_graph_diag(c->g, c->d, path, 0, fmt, got ? got : "?");
    free(got);
}

/* Report the first error a callback left in the host ctx. */
static void callback_error(vctx *c, fg_host_ctx *h, const char *node_path, const char *what) {
    char *path = h->error_path && *h->error_path ? fg_strfmt("%s.%s", node_path, h->error_path) : fg_strdup(node_path);
    if (h->error) fg_graph_diag(c->g, c->d, path ? path : node_path, 0, "%s", h->error);
    else fg_graph_diag(c->g, c->d, path ? path : node_path, 0, "%s failed without a message", what);
    free(path);
}

static int copy_ports(fg_plan_port **out, const fg_port_desc *a, size_t n) {
    *out = calloc(n ? n : 1, sizeof **out);
    if (!*out) return -1;
    for (size_t i = 0; i < n; i++) {
        const fg_port_desc *pd = fg_port_at(a, i);
        (*out)[i].id = pd->id;
        (*out)[i].type = pd->type;
        (*out)[i].optional = pd->optional;
    }
    return 0;
}

/* ports() results come from plugin code at run time: check them as the
 * registry checks static ports. */
static const char *check_port_list(const fg_plan_port *p, size_t n, int input) {
    for (size_t i = 0; i < n; i++) {
        if (!fg_is_ident(p[i].id)) return "a malformed port id";
        int t = p[i].type;
        if (!((t > FG_TYPE_NONE && t < FG_TYPE_COUNT_) || (input && t == FG_TYPE_ANY))) return "an unknown port type";
        for (size_t j = 0; j < i; j++)
            if (strcmp(p[j].id, p[i].id) == 0) return "a duplicate port id";
    }
    return NULL;
}

static fg_validate_timer_fn validate_timer;
static void *validate_timer_user;

void fg_plan_set_validate_timer(fg_validate_timer_fn fn, void *user) {
    validate_timer = fn;
    validate_timer_user = user;
}

static void node_params(vctx *c, fg_plan_node *pn, vnode *vn, const char *npath) {
    const fg_node_desc *nd = pn->type->desc;
    const cJSON *params = cJSON_GetObjectItemCaseSensitive(vn->json, "params");
    char *ppath = fg_strfmt("%s.params", npath);
    size_t before = c->d->count;
    if (params && !cJSON_IsObject(params)) {
        diag_got(c, ppath, params, "expected an object of params, got %s");
        free(ppath);
        return;
    }
    const cJSON *it;
    cJSON_ArrayForEach(it, params) {
        if (repeated_key(c, it)) continue;
        int known = 0;
        fg_nearest near;
        fg_nearest_init(&near, it->string);
        for (size_t i = 0; i < nd->param_count; i++) {
            if (strcmp(fg_desc_param(nd, i)->id, it->string) == 0) known = 1;
            fg_nearest_offer(&near, fg_desc_param(nd, i)->id);
        }
        if (!known) {
            char *path = fg_strfmt("%s.%s", ppath, it->string);
            char *names = param_names(nd);
            if (fg_nearest_get(&near))
                fg_graph_diag(c->g, c->d, path, 1, "unknown param \"%s\" of %s (did you mean \"%s\"?)", it->string,
                              pn->type->full_id, fg_nearest_get(&near));
            else
                fg_graph_diag(c->g, c->d, path, 1, "unknown param \"%s\" of %s (params: %s)", it->string,
                              pn->type->full_id, names ? names : "?");
            free(names);
            free(path);
        }
    }
    pn->values = calloc(nd->param_count ? nd->param_count : 1, sizeof *pn->values);
    pn->strings = calloc(nd->param_count ? nd->param_count : 1, sizeof *pn->strings);
    pn->params.count = nd->param_count;
    pn->params.values = pn->values;
    pn->params.descs = nd->params;
    for (size_t i = 0; pn->values && pn->strings && i < nd->param_count; i++) {
        const fg_param_desc *pd = fg_desc_param(nd, i);
        const cJSON *item = params ? cJSON_GetObjectItemCaseSensitive(params, pd->id) : NULL;
        char *path = fg_strfmt("%s.%s", ppath, pd->id);
        cJSON *deflt = NULL;
        int from_graph = 0;
        if (!item && c->fps > 0 && strcmp(pd->id, "fps") == 0 &&
            (pd->type == FG_PARAM_FLOAT || pd->type == FG_PARAM_INT)) {
            /* A node's own `fps` left unset follows the graph's rate. */
            item = deflt = cJSON_CreateNumber(c->fps);
            from_graph = 1;
        }
        if (!item) {
            if (pd->required) {
                fg_graph_diag(c->g, c->d, params ? ppath : npath, 0, "missing required param \"%s\" (%s)", pd->id,
                              param_type_name(pd->type));
                free(path);
                continue;
            }
            deflt = cJSON_Parse(pd->default_json);
            item = deflt;
            if (!deflt) {
                fg_graph_diag(c->g, c->d, npath, 0, "%s: default of param \"%s\" is not valid JSON: %s (plugin bug)",
                              pn->type->full_id, pd->id, pd->default_json);
                free(path);
                continue;
            }
        }
        char *got = fg_graph_got(c->g, path, item);
        char *why = NULL;
        /* A default is the plugin's, not the user's: PATH defaults are
         * relative to the graph too, OUTPUT defaults under --out. */
        if (fg_param_parse(pd, item, got ? got : "?", fg_graph_base_dir(c->g, path), c->p->out_dir,
                           c->p->allow_outside_out, &pn->values[i], &pn->strings[i], &why)) {
            if (from_graph)
                fg_graph_diag(c->g, c->d, npath, 0, "param \"fps\" from the graph's rate %g: %s", c->fps,
                              why ? why : "out of memory");
            else if (deflt)
                fg_graph_diag(c->g, c->d, npath, 0, "%s: default of param \"%s\" is invalid: %s (plugin bug)",
                              pn->type->full_id, pd->id, why ? why : "out of memory");
            else {
                /* A list's bad element: point at it, "params.weights[2]". */
                long k = fg_param_list_bad_element(pd, item);
                char *at = k >= 0 ? fg_strfmt("%s[%ld]", path, k) : NULL;
                fg_graph_diag(c->g, c->d, at ? at : path, 0, "%s", why ? why : "out of memory");
                free(at);
            }
        }
        free(why);
        free(got);
        free(path);
        cJSON_Delete(deflt);
    }
    if (c->d->count != before) {
        free(ppath);
        return;
    }
    /* Params are good: ask the node for its ports and its own checks. */
    double t0 = validate_timer ? 1e3 * fg_clock_mono() : 0;
    fg_host_ctx h;
    fg_host_init(&h, pn->id, pn->type->full_id, pn->type->plugin, c->p->seed);
    h.log_level = FG_LOG_WARN;
    if (nd->ports) {
        fg_port_list list = {0};
        fg_host_begin_call(&h);
        h.tracking = 1;
        fg_plugin_call outer = fg_plugin_call_enter_host(&h, "node", "ports");
        int rc = nd->ports(&pn->params, &list, &h.host);
        fg_plugin_call_leave(outer);
        h.tracking = 0;
        pn->port_mem = h.tracked;
        pn->port_mem_count = h.tracked_count;
        h.tracked = NULL;
        h.tracked_count = h.tracked_cap = 0;
        const char *bad = NULL;
        if (rc == FG_OK) {
            if ((list.input_count && !list.inputs) || (list.output_count && !list.outputs))
                bad = "a port array that is NULL";
            else if ((list.input_count && list.inputs[0].struct_size < sizeof(fg_port_desc)) ||
                     (list.output_count && list.outputs[0].struct_size < sizeof(fg_port_desc)))
                bad = "ports with a too small struct_size";
        }
        if (rc != FG_OK) {
            callback_error(c, &h, npath, "ports()");
        } else if (bad || copy_ports(&pn->inputs, list.inputs, list.input_count) ||
                   copy_ports(&pn->outputs, list.outputs, list.output_count) ||
                   (bad = check_port_list(pn->inputs, list.input_count, 1)) ||
                   (bad = check_port_list(pn->outputs, list.output_count, 0))) {
            fg_graph_diag(c->g, c->d, npath, 0, "%s: ports() returned %s (plugin bug)", pn->type->full_id,
                          bad ? bad : "no memory");
        } else {
            pn->input_count = list.input_count;
            pn->output_count = list.output_count;
            vn->ports_ok = 1;
        }
    } else if (copy_ports(&pn->inputs, nd->inputs, nd->input_count) == 0 &&
               copy_ports(&pn->outputs, nd->outputs, nd->output_count) == 0) {
        pn->input_count = nd->input_count;
        pn->output_count = nd->output_count;
        vn->ports_ok = 1;
    }
    if (nd->validate) {
        fg_host_begin_call(&h);
        fg_plugin_call outer = fg_plugin_call_enter_host(&h, "node", "validate");
        int rc = nd->validate(&pn->params, &h.host);
        fg_plugin_call_leave(outer);
        if (rc != FG_OK) callback_error(c, &h, npath, "validate()");
    }
    fg_host_cleanup(&h);
    if (validate_timer) validate_timer(validate_timer_user, pn->id, pn->type->full_id, 1e3 * fg_clock_mono() - t0);
    free(ppath);
}

static void node_inputs(vctx *c, fg_plan_node *pn, vnode *vn, const char *npath) {
    const cJSON *inputs = cJSON_GetObjectItemCaseSensitive(vn->json, "inputs");
    char *ipath = fg_strfmt("%s.inputs", npath);
    vn->links = calloc(pn->input_count ? pn->input_count : 1, sizeof *vn->links);
    if (!ipath || !vn->links) goto done;
    if (inputs && !cJSON_IsObject(inputs)) {
        diag_got(c, ipath, inputs, "expected an object of inputs {\"port\": \"node.port\"}, got %s");
        vn->inputs_bad = 1;
        goto done;
    }
    const cJSON *it;
    cJSON_ArrayForEach(it, inputs) {
        if (repeated_key(c, it)) continue;
        char *path = fg_strfmt("%s.%s", ipath, it->string);
        long k = -1;
        fg_nearest near;
        fg_nearest_init(&near, it->string);
        for (size_t i = 0; i < pn->input_count; i++) {
            if (strcmp(pn->inputs[i].id, it->string) == 0) k = (long)i;
            fg_nearest_offer(&near, pn->inputs[i].id);
        }
        if (k < 0 && fg_nearest_get(&near)) {
            fg_graph_diag(c->g, c->d, path, 1, "unknown input \"%s\" of %s (did you mean \"%s\"?)", it->string,
                          pn->type->full_id, fg_nearest_get(&near));
        } else if (k < 0) {
            char *names = port_names(pn->inputs, pn->input_count);
            fg_graph_diag(c->g, c->d, path, 1, "unknown input \"%s\" of %s (inputs: %s)", it->string, pn->type->full_id,
                          names ? names : "?");
            free(names);
        } else {
            const char *s = cJSON_IsString(it) ? it->valuestring : NULL;
            const char *dot = s ? strchr(s, '.') : NULL;
            if (!dot || dot == s || !dot[1] || strchr(dot + 1, '.')) {
                diag_got(c, path, it, "expected a link \"node.port\", got %s");
                vn->links[k].bad = 1;
            } else {
                vn->links[k].node = fg_strfmt("%.*s", (int)(dot - s), s);
                vn->links[k].port = fg_strdup(dot + 1);
            }
        }
        free(path);
    }
done:
    free(ipath);
}

typedef struct id_index {
    const char *id;
    int node;
} id_index;

static int cmp_id_index(const void *a, const void *b) {
    return strcmp(((const id_index *)a)->id, ((const id_index *)b)->id);
}

/* Node ids sorted, so each link finds its source in log n (ids are unique
 * in the plan: repeated keys never became nodes). */
static int find_sorted(const id_index *ix, size_t n, const fg_plan *p, const char *id) {
    if (!ix) return fg_plan_find(p, id);
    id_index key = {id, -1};
    const id_index *hit = bsearch(&key, ix, n, sizeof *ix, cmp_id_index);
    return hit ? hit->node : -1;
}

/* Second pass, once every node is known: resolve links, check types. */
static void resolve_links(vctx *c) {
    fg_plan *p = c->p;
    id_index *ix = malloc((p->node_count ? p->node_count : 1) * sizeof *ix);
    for (size_t n = 0; ix && n < p->node_count; n++) {
        ix[n] = (id_index){p->nodes[n].id, (int)n};
        if (!ix[n].id) { /* out of memory earlier: search the slow way */
            free(ix);
            ix = NULL;
        }
    }
    if (ix) qsort(ix, p->node_count, sizeof *ix, cmp_id_index);
    for (size_t n = 0; n < p->node_count; n++) {
        fg_plan_node *pn = &p->nodes[n];
        vnode *vn = &c->v[n];
        if (!vn->ports_ok || !vn->links) continue;
        pn->src_node = malloc((pn->input_count ? pn->input_count : 1) * sizeof(int));
        pn->src_port = malloc((pn->input_count ? pn->input_count : 1) * sizeof(int));
        if (!pn->src_node || !pn->src_port) continue;
        for (size_t i = 0; i < pn->input_count; i++) {
            pn->src_node[i] = pn->src_port[i] = -1;
            link_text *l = &vn->links[i];
            char *path = fg_strfmt("nodes.%s.inputs.%s", pn->id, pn->inputs[i].id);
            if (!path) continue;
            if (!l->node) {
                if (!pn->inputs[i].optional && !l->bad && !vn->inputs_bad) {
                    int has_inputs = cJSON_GetObjectItemCaseSensitive(vn->json, "inputs") != NULL;
                    char *where = has_inputs ? fg_strfmt("nodes.%s.inputs", pn->id) : fg_strfmt("nodes.%s", pn->id);
                    fg_graph_diag(c->g, c->d, where ? where : path, 0, "missing required input \"%s\" (%s)",
                                  pn->inputs[i].id, fg_type_name(pn->inputs[i].type));
                    free(where);
                }
                free(path);
                continue;
            }
            int src = find_sorted(ix, p->node_count, p, l->node);
            if (src < 0) {
                fg_nearest near;
                fg_nearest_init(&near, l->node);
                for (size_t n = 0; n < p->node_count; n++) fg_nearest_offer(&near, p->nodes[n].id);
                if (fg_nearest_get(&near))
                    fg_graph_diag(c->g, c->d, path, 0, "link to unknown node \"%s\" (did you mean \"%s\"?)", l->node,
                                  fg_nearest_get(&near));
                else fg_graph_diag(c->g, c->d, path, 0, "link to unknown node \"%s\"", l->node);
            } else if (c->v[src].ports_ok) {
                fg_plan_node *sn = &p->nodes[src];
                long k = -1;
                fg_nearest near;
                fg_nearest_init(&near, l->port);
                for (size_t o = 0; o < sn->output_count; o++) {
                    if (strcmp(sn->outputs[o].id, l->port) == 0) k = (long)o;
                    fg_nearest_offer(&near, sn->outputs[o].id);
                }
                if (k < 0 && fg_nearest_get(&near)) {
                    fg_graph_diag(c->g, c->d, path, 0, "node \"%s\" (%s) has no output \"%s\" (did you mean \"%s\"?)",
                                  sn->id, sn->type->full_id, l->port, fg_nearest_get(&near));
                } else if (k < 0) {
                    char *names = port_names(sn->outputs, sn->output_count);
                    fg_graph_diag(c->g, c->d, path, 0, "node \"%s\" (%s) has no output \"%s\" (outputs: %s)", sn->id,
                                  sn->type->full_id, l->port, names ? names : "?");
                    free(names);
                } else if (pn->inputs[i].type != FG_TYPE_ANY && pn->inputs[i].type != sn->outputs[k].type) {
                    fg_graph_diag(c->g, c->d, path, 0, "type mismatch: %s.%s is %s, input \"%s\" takes %s", sn->id,
                                  l->port, fg_type_name(sn->outputs[k].type), pn->inputs[i].id,
                                  fg_type_name(pn->inputs[i].type));
                } else {
                    pn->src_node[i] = src;
                    pn->src_port[i] = (int)k;
                }
            }
            free(path);
        }
    }
    free(ix);
}

/* The cycle found by walking sources: cyc[j+1] feeds cyc[j].  Report it in
 * dataflow order starting at its earliest node, at the input of that node
 * that closes the loop. */
static void report_cycle(vctx *c, const size_t *cyc, size_t len) {
    fg_plan *p = c->p;
    size_t b = 0;
    for (size_t k = 1; k < len; k++)
        if (cyc[k] < cyc[b]) b = k;
    char *msg = fg_strdup("cycle:");
    for (size_t s = 0; s <= len && msg; s++) {
        size_t k = (b + len - s % len) % len;
        char *m = fg_strfmt("%s%s%s", msg, s ? " -> " : " ", p->nodes[cyc[k]].id);
        free(msg);
        msg = m;
    }
    const fg_plan_node *a = &p->nodes[cyc[b]];
    size_t from = cyc[(b + 1) % len];
    char *path = NULL;
    for (size_t k = 0; k < a->input_count && !path; k++)
        if (a->src_node[k] == (int)from) path = fg_strfmt("nodes.%s.inputs.%s", a->id, a->inputs[k].id);
    fg_graph_diag(c->g, c->d, path ? path : "nodes", 0, "%s", msg ? msg : "cycle");
    free(path);
    free(msg);
}

/* Kahn's algorithm in document order; what is left lies on or downstream
 * of a cycle, and walking sources from it must close a loop. */
static void order_nodes(vctx *c) {
    fg_plan *p = c->p;
    size_t n = p->node_count;
    int *indeg = calloc(n ? n : 1, sizeof *indeg);
    int *state = calloc(n ? n : 1, sizeof *state); /* 0 pending, 1 ordered, 2 seen on a walk */
    long *pos = malloc((n ? n : 1) * sizeof *pos);
    size_t *walk = malloc((n ? n : 1) * sizeof *walk);
    /* Each node's consumers, one entry per link, in document order (of the
     * consumer, then of its inputs): the order a scan of all nodes would
     * meet them in, without the scan. */
    size_t *first = calloc(n + 1, sizeof *first);
    size_t links = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; p->nodes[i].src_node && k < p->nodes[i].input_count; k++)
            if (p->nodes[i].src_node[k] >= 0) links++;
    size_t *consumer = malloc((links ? links : 1) * sizeof *consumer);
    p->order = malloc((n ? n : 1) * sizeof *p->order);
    if (!indeg || !state || !pos || !walk || !first || !consumer || !p->order) goto done;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; p->nodes[i].src_node && k < p->nodes[i].input_count; k++)
            if (p->nodes[i].src_node[k] >= 0) {
                indeg[i]++;
                first[p->nodes[i].src_node[k] + 1]++;
            }
    for (size_t u = 0; u < n; u++) first[u + 1] += first[u];
    for (size_t i = 0; i < n; i++) /* pos as a fill cursor per source, for now */
        pos[i] = (long)first[i];
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; p->nodes[i].src_node && k < p->nodes[i].input_count; k++)
            if (p->nodes[i].src_node[k] >= 0) consumer[pos[p->nodes[i].src_node[k]]++] = i;
    size_t head = 0, tail = 0;
    for (size_t i = 0; i < n; i++)
        if (!indeg[i]) p->order[tail++] = i, state[i] = 1;
    while (head < tail) {
        size_t u = p->order[head++];
        for (size_t e = first[u]; e < first[u + 1]; e++)
            if (--indeg[consumer[e]] == 0) p->order[tail++] = consumer[e], state[consumer[e]] = 1;
    }
    for (size_t i = 0; i < n; i++) pos[i] = -1;
    for (size_t start = 0; start < n; start++) {
        if (state[start]) continue;
        size_t len = 0;
        size_t u = start;
        for (;;) {
            pos[u] = (long)len;
            walk[len++] = u;
            state[u] = 2;
            long next = -1;
            const fg_plan_node *pn = &p->nodes[u];
            for (size_t k = 0; k < pn->input_count && next < 0; k++)
                if (pn->src_node[k] >= 0 && state[pn->src_node[k]] != 1) next = pn->src_node[k];
            if (next < 0) break;  /* cannot happen: a pending node has a pending source */
            if (pos[next] >= 0) { /* closed a loop on this walk */
                report_cycle(c, walk + pos[next], len - (size_t)pos[next]);
                break;
            }
            if (state[next] == 2) break; /* joins an earlier walk: already reported */
            u = (size_t)next;
        }
        for (size_t k = 0; k < len; k++) pos[walk[k]] = -1;
    }
done:
    free(indeg);
    free(state);
    free(pos);
    free(walk);
    free(first);
    free(consumer);
}

int fg_plan_find(const fg_plan *p, const char *id) {
    for (size_t i = 0; i < p->node_count; i++)
        if (strcmp(p->nodes[i].id, id) == 0) return (int)i;
    return -1;
}

static void hash_params(const fg_plan *p, fg_plan_node *pn) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, pn->type->full_id);
    fg_hash_u64(&h, pn->type->desc->version_minor);
    fg_hash_str(&h, pn->id); /* host->random depends on the node id */
    fg_hash_u64(&h, p->seed);
    for (size_t i = 0; i < pn->params.count; i++) {
        const fg_param_value *v = &pn->values[i];
        fg_hash_str(&h, fg_desc_param(pn->type->desc, i)->id);
        fg_hash_u64(&h, (uint64_t)v->type);
        fg_hash_u64(&h, (uint64_t)v->b);
        fg_hash_u64(&h, (uint64_t)v->i);
        fg_hash_f64(&h, v->f);
        fg_hash_str(&h, v->s);
        struct stat st;
        /* An input file edited in place must make its readers dirty. */
        if (v->type == FG_PARAM_PATH && v->s && *v->s && stat(v->s, &st) == 0) {
            fg_hash_u64(&h, (uint64_t)st.st_size);
            fg_hash_u64(&h, (uint64_t)st.st_mtim.tv_sec);
            fg_hash_u64(&h, (uint64_t)st.st_mtim.tv_nsec);
        }
    }
    pn->param_hash = fg_hash_final(&h);
}

static int cmp_diag(const void *a, const void *b) {
    const fg_diag *x = a, *y = b;
    long lx = x->line ? x->line : 1L << 30, ly = y->line ? y->line : 1L << 30;
    if (lx != ly) return lx < ly ? -1 : 1;
    if (x->col != y->col) return x->col < y->col ? -1 : 1;
    return 0;
}

/* Stable sort of d->items[from..] by position (insertion: lists are short,
 * and qsort is not stable). */
static void sort_diags(fg_diags *d, size_t from) {
    for (size_t i = from + 1; i < d->count; i++) {
        fg_diag t = d->items[i];
        size_t j = i;
        while (j > from && cmp_diag(&d->items[j - 1], &t) > 0) {
            d->items[j] = d->items[j - 1];
            j--;
        }
        d->items[j] = t;
    }
}

static void top_level(vctx *c, const cJSON *doc) {
    const cJSON *it;
    cJSON_ArrayForEach(it, doc) {
        if (repeated_key(c, it) || in_list(top_keys, it->string)) continue;
        char *list = join_list(top_keys);
        fg_graph_diag(c->g, c->d, it->string, 1, "unknown top-level key \"%s\" (expected %s)", it->string,
                      list ? list : "");
        free(list);
    }
    const cJSON *ver = cJSON_GetObjectItemCaseSensitive(doc, "facegraph");
    if (!ver) fg_graph_diag(c->g, c->d, "", 0, "missing \"facegraph\": %d (the graph format version)", FG_GRAPH_FORMAT);
    else if (!cJSON_IsNumber(ver) || ver->valuedouble != FG_GRAPH_FORMAT)
        diag_got(c, "facegraph", ver,
                 cJSON_IsNumber(ver) ? "unsupported graph format version %s (this runner reads 1)"
                                     : "expected the format version 1, got %s");
    const char *strs[] = {"name", "description"};
    for (int k = 0; k < 2; k++) {
        const cJSON *s = cJSON_GetObjectItemCaseSensitive(doc, strs[k]);
        if (s && !cJSON_IsString(s)) diag_got(c, strs[k], s, "expected string, got %s");
    }
    const cJSON *seed = cJSON_GetObjectItemCaseSensitive(doc, "seed");
    if (seed) {
        if (!cJSON_IsNumber(seed) || seed->valuedouble < 0 || seed->valuedouble > 9007199254740992.0 ||
            seed->valuedouble != (double)(uint64_t)seed->valuedouble)
            diag_got(c, "seed", seed, "expected integer in [0, 9007199254740992], got %s");
        else c->p->seed = (uint64_t)seed->valuedouble;
    }
    const cJSON *ui = cJSON_GetObjectItemCaseSensitive(doc, "ui");
    if (ui && !cJSON_IsObject(ui)) diag_got(c, "ui", ui, "expected an object, got %s");
    const cJSON *fps = cJSON_GetObjectItemCaseSensitive(doc, "fps");
    if (fps && !(cJSON_IsNumber(fps) && is_graph_rate(fps->valuedouble)))
        diag_got(c, "fps", fps, "expected a frame rate of 24, 25, 30, 50, 60 or 100, got %s");
    else if (fps && !(c->fps > 0)) c->fps = fps->valuedouble;
}

/* The frame rate of a node's timed outputs as far as validation knows it:
 * its own `fps` param when > 0, else the rate its timed inputs share; 0
 * when unknown (e.g. a sampler at its database's rate). */
static double own_rate(const fg_plan_node *pn) {
    const fg_node_desc *nd = pn->type->desc;
    for (size_t i = 0; i < nd->param_count; i++) {
        const fg_param_desc *pd = fg_desc_param(nd, i);
        if (strcmp(pd->id, "fps") != 0) continue;
        if (pd->type == FG_PARAM_FLOAT && pn->values[i].f > 0) return pn->values[i].f;
        if (pd->type == FG_PARAM_INT && pn->values[i].i > 0) return (double)pn->values[i].i;
    }
    return 0;
}

static int is_timed(int type) { return type == FG_TYPE_MOTION || type == FG_TYPE_TRACK; }

/* Timed inputs of one node must share one rate (the runtime refuses them
 * otherwise): refuse a mismatch here, naming the node, both ports and
 * where each rate comes from. */
static void check_rates(vctx *c) {
    fg_plan *p = c->p;
    double *rate = calloc(p->node_count ? p->node_count : 1, sizeof *rate);
    if (!rate || !p->order) goto done;
    for (size_t o = 0; o < p->node_count; o++) {
        size_t n = p->order[o];
        const fg_plan_node *pn = &p->nodes[n];
        if (!pn->type || !pn->values || !pn->src_node) continue;
        double shared = 0;
        size_t first = 0;
        for (size_t k = 0; k < pn->input_count; k++) {
            int src = pn->src_node[k];
            if (src < 0 || !is_timed(p->nodes[src].outputs[pn->src_port[k]].type) || !(rate[src] > 0)) continue;
            if (!(shared > 0)) {
                shared = rate[src], first = k;
                continue;
            }
            if (rate[src] == shared) continue;
            const fg_plan_node *a = &p->nodes[pn->src_node[first]], *b = &p->nodes[src];
            char *path = fg_strfmt("nodes.%s.inputs.%s", pn->id, pn->inputs[k].id);
            fg_graph_diag(c->g, c->d, path ? path : "nodes", 0,
                          "input \"%s\" runs at %g fps (from %s.%s) but input \"%s\" at %g fps (from %s.%s): "
                          "give them one rate (the graph's \"fps\" or --fps)",
                          pn->inputs[k].id, rate[src], b->id, b->outputs[pn->src_port[k]].id, pn->inputs[first].id,
                          shared, a->id, a->outputs[pn->src_port[first]].id);
            free(path);
        }
        double own = own_rate(pn);
        rate[n] = own > 0 ? own : shared;
    }
done:
    free(rate);
}

fg_plan *fg_plan_build(const fg_graph *g, const fg_registry *r, const fg_plan_opts *o, fg_diags *d) {
    size_t before = d->count;
    fg_plan *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    char *cwd = getcwd(NULL, 0);
    p->out_dir = fg_path_join_normalize(cwd ? cwd : "/", o && o->out_dir ? o->out_dir : "out");
    p->shared_dir = o && o->shared_dir ? fg_path_join_normalize(cwd ? cwd : "/", o->shared_dir)
                    : p->out_dir       ? fg_strdup(p->out_dir)
                                       : NULL;
    free(cwd);
    p->allow_outside_out = o ? o->allow_outside_out : 0;
    vctx c = {.g = g, .r = r, .d = d, .p = p, .has_dups = fg_graph_dup_count(g) > 0};
    const cJSON *doc = fg_graph_json(g);
    if (o && o->fps != 0) {
        if (is_graph_rate(o->fps)) c.fps = o->fps;
        else fg_diags_add(d, "--fps", 0, 0, NULL, "expected a frame rate of 24, 25, 30, 50, 60 or 100, got %g", o->fps);
    }

    for (size_t i = 0; i < fg_graph_dup_count(g); i++) {
        const char *path;
        int line, col, fl, fc;
        fg_graph_dup(g, i, &path, &line, &col, &fl, &fc);
        const char *key = strrchr(path, '.');
        key = key ? key + 1 : path;
        int is_node = strncmp(path, "nodes.", 6) == 0 && !strchr(path + 6, '.');
        fg_diags_add(d, fg_graph_name(g), line, col, path, "duplicate %s \"%s\" (first at %d:%d)",
                     is_node ? "node id" : "key", key, fl, fc);
    }
    if (!cJSON_IsObject(doc)) {
        diag_got(&c, "", doc, "expected a graph object {\"facegraph\": 1, \"nodes\": {...}}, got %s");
        goto finish;
    }
    top_level(&c, doc);
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(doc, "nodes");
    if (!nodes) {
        fg_graph_diag(g, d, "", 0, "missing \"nodes\"");
        goto finish;
    }
    if (!cJSON_IsObject(nodes)) {
        diag_got(&c, "nodes", nodes, "expected an object of nodes, got %s");
        goto finish;
    }
    size_t n = (size_t)cJSON_GetArraySize(nodes);
    p->nodes = calloc(n ? n : 1, sizeof *p->nodes);
    c.v = calloc(n ? n : 1, sizeof *c.v);
    if (!p->nodes || !c.v) goto finish;
    const cJSON *it;
    cJSON_ArrayForEach(it, nodes) {
        if (repeated_key(&c, it)) continue;
        char *npath = fg_strfmt("nodes.%s", it->string);
        if (!npath) continue;
        if (!valid_node_id(it->string)) {
            fg_graph_diag(g, d, npath, 1,
                          "malformed node id \"%s\" (expected letters, digits, '_' or '-', not starting with a digit)",
                          it->string);
            free(npath);
            continue;
        }
        fg_plan_node *pn = &p->nodes[p->node_count];
        vnode *vn = &c.v[p->node_count];
        pn->id = fg_strdup(it->string);
        vn->json = it;
        p->node_count++;
        if (!cJSON_IsObject(it)) {
            diag_got(&c, npath, it, "expected a node object {\"type\": ...}, got %s");
            free(npath);
            continue;
        }
        const cJSON *k;
        cJSON_ArrayForEach(k, it) {
            if (repeated_key(&c, k) || in_list(node_keys, k->string)) continue;
            char *kp = fg_strfmt("%s.%s", npath, k->string);
            fg_graph_diag(g, d, kp, 1, "unknown key \"%s\" in node (expected type, params, inputs)", k->string);
            free(kp);
        }
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(it, "type");
        char *tpath = fg_strfmt("%s.type", npath);
        if (!type) {
            fg_graph_diag(g, d, npath, 0, "missing \"type\"");
        } else if (!cJSON_IsString(type)) {
            diag_got(&c, tpath, type, "expected a node type string, got %s");
        } else {
            char *why = NULL;
            pn->type = fg_registry_find(r, type->valuestring, &why);
            if (!pn->type) fg_graph_diag(g, d, tpath, 0, "%s", why ? why : "unknown node type");
            free(why);
        }
        free(tpath);
        if (pn->type) node_params(&c, pn, vn, npath);
        if (pn->type && pn->values) hash_params(p, pn); /* the params are final */
        if (pn->type && vn->ports_ok) {
            node_inputs(&c, pn, vn, npath);
            if (o && o->source_ready && pn->input_count == 0 && d->count == before)
                o->source_ready(o->source_user, p, pn);
        } else {
            /* Ports unknown (bad params or type): the shape of "inputs" can
             * still be checked. */
            const cJSON *in = cJSON_GetObjectItemCaseSensitive(vn->json, "inputs");
            char *ipath = in && !cJSON_IsObject(in) ? fg_strfmt("%s.inputs", npath) : NULL;
            if (ipath) diag_got(&c, ipath, in, "expected an object of inputs {\"port\": \"node.port\"}, got %s");
            free(ipath);
        }
        free(npath);
    }
    fg_plan_check_output_clashes(g, p, d);
    resolve_links(&c);
    order_nodes(&c);
    if (d->count == before) check_rates(&c);
finish:
    if (c.v) {
        for (size_t i = 0; i < p->node_count; i++) {
            for (size_t k = 0; c.v[i].links && k < p->nodes[i].input_count; k++) {
                free(c.v[i].links[k].node);
                free(c.v[i].links[k].port);
            }
            free(c.v[i].links);
        }
        free(c.v);
    }
    sort_diags(d, before);
    if (d->count != before) {
        fg_plan_free(p);
        return NULL;
    }
    return p;
}

void fg_plan_free(fg_plan *p) {
    if (!p) return;
    for (size_t i = 0; i < p->node_count; i++) {
        fg_plan_node *pn = &p->nodes[i];
        for (size_t k = 0; pn->strings && k < pn->params.count; k++) free(pn->strings[k]);
        free(pn->strings);
        free(pn->values);
        free(pn->inputs);
        free(pn->outputs);
        free(pn->src_node);
        free(pn->src_port);
        fg_host_free_tracked(pn->port_mem, pn->port_mem_count);
        free(pn->id);
    }
    free(p->nodes);
    free(p->order);
    free(p->out_dir);
    free(p->shared_dir);
    free(p);
}
