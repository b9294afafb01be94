#define _POSIX_C_SOURCE 200809L
#include "fg_runtime.h"
#include "fg_buffer.h"
#include "fg_hash.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct cache_entry {
    char *id;
    uint64_t key;
    size_t count;
    fg_buffer **outputs;
    char **ports;        /* output port ids, copied */
    uint64_t *hashes;    /* per output: hash(key, port index) */
    int fresh;           /* touched by the current evaluation */
} cache_entry;

struct fg_runtime {
    cache_entry *cache;
    size_t cache_count, cache_cap;
    fg_run_report report;
    int log_level;
    fg_progress_fn progress;
    fg_log_fn log_fn;
    void *log_user;
    void (*node_done)(void *, const fg_node_report *);
    void *user;
};

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

fg_runtime *fg_runtime_new(void) {
    fg_runtime *rt = calloc(1, sizeof *rt);
    if (rt) rt->log_level = FG_LOG_INFO;
    return rt;
}

static void entry_clear(cache_entry *e) {
    for (size_t i = 0; i < e->count; i++) {
        fg_buffer_free(e->outputs[i]);
        free(e->ports[i]);
    }
    free(e->outputs);
    free(e->ports);
    free(e->hashes);
    e->outputs = NULL;
    e->ports = NULL;
    e->hashes = NULL;
    e->count = 0;
}

void fg_runtime_clear_cache(fg_runtime *rt) {
    for (size_t i = 0; i < rt->cache_count; i++) {
        entry_clear(&rt->cache[i]);
        free(rt->cache[i].id);
    }
    rt->cache_count = 0;
}

void fg_runtime_free(fg_runtime *rt) {
    if (!rt) return;
    fg_runtime_clear_cache(rt);
    free(rt->cache);
    free(rt->report.nodes);
    free(rt);
}

void fg_runtime_set_log_level(fg_runtime *rt, int level) { rt->log_level = level; }

void fg_runtime_set_log(fg_runtime *rt, fg_log_fn fn, void *user) {
    rt->log_fn = fn;
    rt->log_user = user;
}

void fg_runtime_set_progress(fg_runtime *rt, fg_progress_fn fn, void (*node_done)(void *, const fg_node_report *),
                             void *user) {
    rt->progress = fn;
    rt->node_done = node_done;
    rt->user = user;
}

const fg_run_report *fg_runtime_report(const fg_runtime *rt) { return &rt->report; }

static cache_entry *find_entry(const fg_runtime *rt, const char *id) {
    for (size_t i = 0; i < rt->cache_count; i++)
        if (strcmp(rt->cache[i].id, id) == 0) return &rt->cache[i];
    return NULL;
}

/* Index of the entry for id, created if needed; -1 on OOM.  (An index,
 * not a pointer: the array moves when it grows.) */
static long get_entry(fg_runtime *rt, const char *id) {
    cache_entry *e = find_entry(rt, id);
    if (e) return (long)(e - rt->cache);
    if (rt->cache_count == rt->cache_cap) {
        size_t cap = rt->cache_cap ? rt->cache_cap * 2 : 16;
        cache_entry *n = realloc(rt->cache, cap * sizeof *n);
        if (!n) return -1;
        rt->cache = n;
        rt->cache_cap = cap;
    }
    e = &rt->cache[rt->cache_count];
    memset(e, 0, sizeof *e);
    e->id = fg_strdup(id);
    if (!e->id) return -1;
    return (long)rt->cache_count++;
}

const fg_buffer *fg_runtime_output(const fg_runtime *rt, const char *node, const char *port) {
    const cache_entry *e = find_entry(rt, node);
    for (size_t i = 0; e && i < e->count; i++)
        if (strcmp(e->ports[i], port) == 0) return e->outputs[i];
    return NULL;
}

/* Check what process() handed back before anyone downstream reads it. */
static char *check_outputs(const fg_host_ctx *h, const fg_plan_port *ports, fg_buffer **out, size_t n) {
    char why[256];
    for (size_t i = 0; i < n; i++) {
        if (!out[i]) return fg_strfmt("output \"%s\" was not set", ports[i].id);
        if (!fg_host_made(h, out[i]))
            return fg_strfmt("output \"%s\" is not a buffer made with buffer_new during this call", ports[i].id);
        for (size_t j = 0; j < i; j++)
            if (out[j] == out[i]) return fg_strfmt("outputs \"%s\" and \"%s\" are the same buffer", ports[j].id, ports[i].id);
        if ((int)out[i]->type != ports[i].type)
            return fg_strfmt("output \"%s\" is %s, the port declares %s", ports[i].id,
                             fg_type_name((int)out[i]->type) ? fg_type_name((int)out[i]->type) : "an unknown type",
                             fg_type_name(ports[i].type));
        if (fg_buffer_check(out[i], why, sizeof why))
            return fg_strfmt("output \"%s\" (%s) is inconsistent: %s", ports[i].id, fg_type_name(ports[i].type), why);
    }
    return NULL;
}

static const char *status_name(int rc) {
    switch (rc) {
    case FG_EINVAL: return "FG_EINVAL";
    case FG_ENOMEM: return "FG_ENOMEM";
    case FG_EIO: return "FG_EIO";
    case FG_ECANCELED: return "FG_ECANCELED";
    case FG_EINTERNAL: return "FG_EINTERNAL";
    default: return "an unknown status";
    }
}

/* create → process → destroy with a fresh host ctx.  Returns 0, or -1 with
 * *msg set (malloc'ed). */
static int run_once(fg_host_ctx *h, const fg_node_type *t, const fg_params *params, const fg_buffer *const *inputs,
                    size_t nout, const fg_plan_port *ports, fg_buffer **out, char **msg, int *status) {
    const fg_node_desc *d = t->desc;
    void *inst = NULL;
    int rc = FG_OK;
    *msg = NULL;
    fg_host_begin_call(h);
    if (d->create) rc = d->create(params, &inst, &h->host);
    if (rc == FG_OK) {
        fg_host_end_call(h, 1, NULL, 0);
        fg_host_begin_call(h);
        rc = d->process(inst, params, inputs, out, &h->host);
        if (rc == FG_OK) {
            *msg = check_outputs(h, ports, out, nout);
            if (*msg) rc = FG_EINTERNAL;
            else if (h->error)
                h->host.log(&h->host, FG_LOG_WARN, "reported an error but returned FG_OK: %s", h->error);
        }
        fg_host_end_call(h, rc == FG_OK, rc == FG_OK ? out : NULL, rc == FG_OK ? nout : 0);
        if (d->destroy) {
            /* destroy's own errors are not the user's concern; keep process's */
            char *keep = h->error;
            h->error = NULL;
            d->destroy(inst, &h->host);
            free(h->error);
            h->error = keep;
        }
    } else {
        fg_host_end_call(h, 0, NULL, 0);
    }
    *status = rc;
    if (rc == FG_OK) return 0;
    if (!*msg) {
        if (rc == FG_ECANCELED) *msg = fg_strdup(h->error ? h->error : "cancelled");
        else if (h->error) *msg = fg_strdup(h->error);
        else *msg = fg_strfmt("%s failed with %s and no message", inst || !d->create ? "process" : "create",
                              status_name(rc));
    }
    if (rc != FG_OK) memset(out, 0, nout * sizeof *out); /* already freed by end_call */
    return -1;
}

int fg_runtime_run_node(const fg_node_type *type, const fg_params *params, const fg_buffer *const *inputs,
                        size_t output_count, const fg_plan_port *outputs, fg_buffer **out, const char *out_dir,
                        char **error, char **error_path) {
    fg_host_ctx h;
    fg_host_init(&h, type->desc->id, type->full_id, type->plugin, 0);
    h.out_dir = out_dir;
    h.log_level = FG_LOG_WARN;
    char *msg = NULL;
    int status = FG_OK;
    memset(out, 0, output_count * sizeof *out);
    run_once(&h, type, params, inputs, output_count, outputs, out, &msg, &status);
    if (error) *error = msg;
    else free(msg);
    if (error_path) *error_path = h.error_path ? fg_strdup(h.error_path) : NULL;
    fg_host_cleanup(&h);
    return status;
}

int fg_runtime_evaluate(fg_runtime *rt, const fg_plan *plan, fg_diags *d) {
    fg_run_report *rep = &rt->report;
    free(rep->nodes);
    memset(rep, 0, sizeof *rep);
    rep->nodes = calloc(plan->node_count ? plan->node_count : 1, sizeof *rep->nodes);
    if (!rep->nodes) {
        fg_diags_add(d, NULL, 0, 0, NULL, "out of memory");
        return -1;
    }
    rep->count = plan->node_count;
    for (size_t i = 0; i < rt->cache_count; i++) rt->cache[i].fresh = 0;
    double t_start = now_ms();
    int result = 0;
    /* Per node in plan order: the cache entry its outputs live in. */
    long *entries = calloc(plan->node_count ? plan->node_count : 1, sizeof *entries);
    if (!entries) {
        fg_diags_add(d, NULL, 0, 0, NULL, "out of memory");
        return -1;
    }
    for (size_t k = 0; k < plan->node_count; k++) {
        size_t n = plan->order[k];
        const fg_plan_node *pn = &plan->nodes[n];
        fg_node_report *r = &rep->nodes[k];
        r->id = pn->id;
        r->type = pn->type->full_id;
        if (result) continue;
        if (fg_cancel_requested) {
            fg_diags_add(d, NULL, 0, 0, NULL, "cancelled before node '%s' (%s)", pn->id, pn->type->full_id);
            result = -1;
            continue;
        }
        double t0 = now_ms();
        /* Key: params hash plus every input's output hash. */
        fg_hasher hs;
        fg_hash_init(&hs);
        fg_hash_u64(&hs, pn->param_hash);
        const fg_buffer **inputs = calloc(pn->input_count ? pn->input_count : 1, sizeof *inputs);
        fg_buffer **out = calloc(pn->output_count ? pn->output_count : 1, sizeof *out);
        long ei = get_entry(rt, pn->id);
        cache_entry *e = ei >= 0 ? &rt->cache[ei] : NULL;
        if (!inputs || !out || !e) {
            free(inputs);
            free(out);
            fg_diags_add(d, NULL, 0, 0, NULL, "node '%s' (%s): out of memory", pn->id, pn->type->full_id);
            result = -1;
            continue;
        }
        for (size_t i = 0; i < pn->input_count; i++) {
            int s = pn->src_node[i];
            if (s < 0) {
                fg_hash_u64(&hs, 0);
                continue;
            }
            const cache_entry *se = &rt->cache[entries[s]];
            inputs[i] = se->outputs[pn->src_port[i]];
            fg_hash_u64(&hs, se->hashes[pn->src_port[i]]);
        }
        uint64_t key = fg_hash_final(&hs);
        int reuse = e->outputs && e->key == key && e->count == pn->output_count;
        for (size_t o = 0; reuse && o < e->count; o++)
            if (strcmp(e->ports[o], pn->outputs[o].id) != 0) reuse = 0;
        if (reuse) {
            r->status = FG_NODE_CACHED;
            rep->cached++;
        } else {
            entry_clear(e);
            fg_host_ctx h;
            fg_host_init(&h, pn->id, pn->type->full_id, pn->type->plugin, plan->seed);
            h.out_dir = plan->out_dir;
            h.allow_outside = plan->allow_outside_out;
            h.log_level = rt->log_level;
            h.progress_fn = rt->progress;
            h.progress_user = rt->user;
            h.log_fn = rt->log_fn;
            h.log_user = rt->log_user;
            char *msg = NULL;
            int status;
            if (run_once(&h, pn->type, &pn->params, inputs, pn->output_count, pn->outputs, out, &msg, &status)) {
                fg_diags_add(d, NULL, 0, 0, NULL, "node '%s' (%s): %s", pn->id, pn->type->full_id, msg ? msg : "failed");
                r->status = FG_NODE_FAILED;
                rep->failed++;
                result = -1;
            } else {
                e->outputs = out;
                out = NULL;
                e->count = pn->output_count;
                e->ports = calloc(e->count ? e->count : 1, sizeof *e->ports);
                e->hashes = calloc(e->count ? e->count : 1, sizeof *e->hashes);
                for (size_t o = 0; e->ports && e->hashes && o < e->count; o++) {
                    e->ports[o] = fg_strdup(pn->outputs[o].id);
                    fg_hasher ho;
                    fg_hash_init(&ho);
                    fg_hash_u64(&ho, key);
                    fg_hash_u64(&ho, o);
                    e->hashes[o] = fg_hash_final(&ho);
                }
                if (!e->ports || !e->hashes) {
                    /* Cannot cache it: drop it rather than half-keep it. */
                    for (size_t o = 0; o < e->count; o++) fg_buffer_free(e->outputs[o]);
                    if (e->ports)
                        for (size_t o = 0; o < e->count; o++) free(e->ports[o]);
                    free(e->outputs);
                    free(e->ports);
                    free(e->hashes);
                    e->outputs = NULL;
                    e->ports = NULL;
                    e->hashes = NULL;
                    e->count = 0;
                    fg_diags_add(d, NULL, 0, 0, NULL, "node '%s' (%s): out of memory", pn->id, pn->type->full_id);
                    r->status = FG_NODE_FAILED;
                    result = -1;
                } else {
                    e->key = key;
                    r->status = FG_NODE_RAN;
                    rep->ran++;
                }
            }
            free(msg);
            fg_host_cleanup(&h);
        }
        e->fresh = 1;
        entries[n] = ei;
        for (size_t o = 0; o < e->count; o++) r->bytes += fg_buffer_bytes(e->outputs[o]);
        free(out);
        free(inputs);
        r->ms = now_ms() - t0;
        if (rt->node_done) rt->node_done(rt->user, r);
    }
    rep->total_ms = now_ms() - t_start;
    /* Nodes gone from the graph: free their outputs. */
    for (size_t i = 0; i < rt->cache_count;) {
        if (fg_plan_find(plan, rt->cache[i].id) < 0) {
            entry_clear(&rt->cache[i]);
            free(rt->cache[i].id);
            rt->cache[i] = rt->cache[--rt->cache_count];
        } else {
            i++;
        }
    }
    free(entries);
    return result;
}
