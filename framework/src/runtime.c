#define _POSIX_C_SOURCE 200809L
#include "fg_runtime.h"
#include "fg_clock.h"
#include "fg_buffer.h"
#include "fg_crash_guard.h"
#include "fg_hash.h"
#include "fg_node_cache.h"
#include "fg_shared_file.h"

#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct cache_entry {
    char *id;
    uint64_t key;
    size_t count;
    fg_buffer **outputs;
    char **ports;     /* output port ids, copied */
    uint64_t *hashes; /* per output: hash(key, port index) */
    int fresh;        /* touched by the current evaluation */
    /* Computed from a file too fresh to be known by its stamps (or from
     * such a node's outputs): kept in memory, never written to disk. */
    int unsettled;
    /* Files (and "$NAME" environment variables) the node named with
     * depends_on_file (depends_on_env): the outputs are reused
     * only while these are unchanged, and their identities are part of
     * the hashes downstream nodes key on. */
    fg_file_deps deps;
} cache_entry;

/* A node whose start() (ABI 1.5) set its work going before the evaluation
 * reached it: the instance waits for process() under the key it was
 * started for. */
typedef struct started_node {
    char *id;
    const fg_node_type *type;
    uint64_t key;
    void *instance;
    fg_file_deps deps; /* what start() named with depends_on_file */
} started_node;

struct fg_runtime {
    cache_entry *cache;
    size_t cache_count, cache_cap;
    started_node *started;
    size_t started_count, started_cap;
    fg_run_report report;
    int log_level;
    fg_progress_fn progress;
    fg_log_fn log_fn;
    void *log_user;
    void (*node_done)(void *, const fg_node_report *);
    void *user;
    fg_node_cache *disk;        /* NULL: memory only */
    int disk_warned;            /* a failed write was reported (once is enough) */
    atomic_int cancel;          /* fg_runtime_cancel: stop the evaluation in progress */
    fg_shared_used shared_used; /* the last evaluation's shared files */
    fg_output_hook_fn output_hook;
    void *output_hook_user;
};

/* Bump when what the key covers changes meaning, or when a host service
 * a node's outputs may depend on changes its results (host->random's
 * stream, buffer_alloc's zeroing), so entries an older runner left on
 * disk are never mistaken for this one's. */
#define KEY_SCHEME "fg.node-key/2"

fg_runtime *fg_runtime_new(void) {
    fg_runtime *rt = calloc(1, sizeof *rt);
    if (rt) rt->log_level = FG_LOG_INFO;
    return rt;
}

static void entry_clear(cache_entry *e) {
    for (size_t i = 0; i < e->count; i++) {
        if (e->outputs) fg_buffer_free(e->outputs[i]);
        if (e->ports) free(e->ports[i]);
    }
    free(e->outputs);
    free(e->ports);
    free(e->hashes);
    fg_file_deps_free(&e->deps);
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

static void discard_started(fg_runtime *rt);

void fg_runtime_free(fg_runtime *rt) {
    if (!rt) return;
    discard_started(rt);
    free(rt->started);
    fg_runtime_clear_cache(rt);
    fg_node_cache_free(rt->disk);
    free(rt->cache);
    free(rt->report.nodes);
    fg_shared_used_clear(&rt->shared_used);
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

void fg_runtime_set_output_hook(fg_runtime *rt, fg_output_hook_fn fn, void *user) {
    rt->output_hook = fn;
    rt->output_hook_user = user;
}

const fg_run_report *fg_runtime_report(const fg_runtime *rt) { return &rt->report; }

const char *const *fg_runtime_shared_files(const fg_runtime *rt, size_t *count) {
    *count = rt->shared_used.count;
    return (const char *const *)rt->shared_used.paths;
}

void fg_runtime_cancel(fg_runtime *rt) { atomic_store(&rt->cancel, 1); }

static int cancelled(fg_runtime *rt) { return fg_cancel_requested || atomic_load(&rt->cancel); }

int fg_runtime_set_disk_cache(fg_runtime *rt, const char *dir, uint64_t max_bytes) {
    fg_node_cache_free(rt->disk);
    rt->disk = NULL;
    if (!dir || !*dir || !max_bytes) return 0;
    rt->disk = fg_node_cache_new(dir, max_bytes);
    return rt->disk ? 0 : -1;
}

/* A plugin log line to where the runtime's logs go. */
static void emit(const fg_runtime *rt, const char *node, int level, const char *msg) {
    if (level < rt->log_level) return;
    if (rt->log_fn) rt->log_fn(rt->log_user, node, level, msg);
    else fprintf(stderr, "%s: %s%s\n", node, level >= FG_LOG_WARN ? "warning: " : "", msg);
}

/* While a disk-cached node runs, its warnings are kept to be stored with
 * its outputs (and shown as usual). */
typedef struct log_capture {
    const fg_runtime *rt;
    fg_node_warnings warnings;
    int lost; /* out of memory: do not store a partial record */
} log_capture;

static void capture_log(void *user, const char *node, int level, const char *msg) {
    log_capture *c = user;
    if (level >= FG_LOG_WARN && fg_node_warnings_add(&c->warnings, msg)) c->lost = 1;
    emit(c->rt, node, level, msg);
}

/* Outputs that are the node's whole effect may come from disk; a node with
 * an OUTPUT param or no outputs exists for what it writes, so it runs. */
static int disk_cacheable(const fg_plan_node *pn) {
    if (!pn->output_count) return 0;
    for (size_t i = 0; i < pn->params.count; i++)
        if (pn->values[i].type == FG_PARAM_OUTPUT) return 0;
    return 1;
}

/* What the params only name, for the key: the plugin that computes the
 * node (the identity its file had when it was loaded: the code in memory,
 * whatever the file is now) and the input files of its PATH params.  One
 * stat per PATH param. */
typedef struct plugin_memo {
    const fg_plugin *plugin;
    uint64_t hash;
    int unsettled;
} plugin_memo;

static uint64_t plugin_identity(const fg_plugin *p, int *unsettled) {
    fg_hasher h;
    fg_hash_init(&h);
    *unsettled = 0;
    if (p) {
        fg_hash_str(&h, p->file);
        fg_hash_u64(&h, p->load_identity);
        *unsettled = p->load_unsettled;
        fg_hash_str(&h, p->entry->id);
        fg_hash_str(&h, p->entry->version);
        fg_hash_u64(&h, p->entry->abi_major);
        fg_hash_u64(&h, p->entry->abi_minor);
    }
    return fg_hash_final(&h);
}

/* 1 if the plugin's file is still the one its code was loaded from (a
 * plugin rebuilt while we ran must not have its outputs stored under the
 * old code's key). */
static int plugin_unchanged(const fg_plugin *p) {
    if (!p) return 1;
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_file_identity(&h, p->file);
    return fg_hash_final(&h) == p->load_identity;
}

/* *unsettled: a file was changed too recently for its stamps to be
 * trusted (fg_hash_file_identity), so the outputs stay off the disk. */
static uint64_t node_identity(const fg_plan_node *pn, plugin_memo *memo, size_t *memo_count, int *unsettled) {
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, KEY_SCHEME);
    size_t m = 0;
    while (m < *memo_count && memo[m].plugin != pn->type->plugin) m++;
    if (m == *memo_count) {
        memo[m].plugin = pn->type->plugin;
        memo[m].hash = plugin_identity(pn->type->plugin, &memo[m].unsettled);
        (*memo_count)++;
    }
    fg_hash_u64(&h, memo[m].hash);
    *unsettled = memo[m].unsettled;
    for (size_t i = 0; i < pn->params.count; i++) {
        const fg_param_value *v = &pn->values[i];
        if (v->type == FG_PARAM_PATH && v->s && *v->s && fg_hash_file_identity(&h, v->s)) *unsettled = 1;
    }
    return fg_hash_final(&h);
}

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
            if (out[j] == out[i])
                return fg_strfmt("outputs \"%s\" and \"%s\" are the same buffer", ports[j].id, ports[i].id);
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
                    size_t nout, const fg_plan_port *ports, fg_buffer **out, void *const *started, char **msg,
                    int *status) {
    const fg_node_desc *d = t->desc;
    void *inst = started ? *started : NULL;
    int rc = FG_OK;
    *msg = NULL;
    fg_host_begin_call(h);
    if (d->create && !started) {
        fg_plugin_call outer = fg_plugin_call_enter_host(h, "node", "create");
        rc = d->create(params, &inst, &h->host);
        fg_plugin_call_leave(outer);
    }
    if (rc == FG_OK) {
        fg_host_end_call(h, 1, NULL, 0);
        fg_host_begin_call(h);
        fg_plugin_call outer = fg_plugin_call_enter_host(h, "node", "process");
        rc = d->process(inst, params, inputs, out, &h->host);
        fg_plugin_call_leave(outer);
        if (rc == FG_OK) {
            *msg = check_outputs(h, ports, out, nout);
            if (*msg) rc = FG_EINTERNAL;
            else if (h->error) h->host.log(&h->host, FG_LOG_WARN, "reported an error but returned FG_OK: %s", h->error);
        }
        fg_host_end_call(h, rc == FG_OK, rc == FG_OK ? out : NULL, rc == FG_OK ? nout : 0);
        if (d->destroy) {
            /* destroy's own errors are not the user's concern; keep process's */
            char *keep = h->error;
            h->error = NULL;
            outer = fg_plugin_call_enter_host(h, "node", "destroy");
            d->destroy(inst, &h->host);
            fg_plugin_call_leave(outer);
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
        else
            *msg = fg_strfmt("%s failed with %s and no message", inst || started || !d->create ? "process" : "create",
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
    run_once(&h, type, params, inputs, output_count, outputs, out, NULL, &msg, &status);
    if (error) *error = msg;
    else free(msg);
    if (error_path) *error_path = h.error_path ? fg_strdup(h.error_path) : NULL;
    fg_host_cleanup(&h);
    return status;
}

/* Make out[] (pn->output_count buffers) the entry's outputs under key,
 * computed from the files in *deps (moved into the entry).  Returns 0; or
 * -1 on OOM, with the outputs freed and the entry empty. */
static int entry_take(cache_entry *e, uint64_t key, const fg_plan_node *pn, fg_buffer **out, fg_file_deps *deps) {
    e->deps = *deps;
    memset(deps, 0, sizeof *deps);
    uint64_t deps_hash = fg_file_deps_hash(&e->deps);
    e->outputs = out;
    e->count = pn->output_count;
    e->ports = calloc(e->count ? e->count : 1, sizeof *e->ports);
    e->hashes = calloc(e->count ? e->count : 1, sizeof *e->hashes);
    int ok = e->ports && e->hashes;
    for (size_t o = 0; ok && o < e->count; o++) {
        e->ports[o] = fg_strdup(pn->outputs[o].id);
        if (!e->ports[o]) ok = 0;
        fg_hasher ho;
        fg_hash_init(&ho);
        fg_hash_u64(&ho, key);
        fg_hash_u64(&ho, deps_hash);
        fg_hash_u64(&ho, o);
        e->hashes[o] = fg_hash_final(&ho);
    }
    if (!ok) {
        entry_clear(e); /* cannot cache it: drop it rather than half-keep it */
        return -1;
    }
    e->key = key;
    return 0;
}

/* What the steps of one node's evaluation share. */
typedef struct node_eval {
    const fg_plan_node *pn;
    fg_node_report *r;
    long ei; /* its cache entry's index, e = &rt->cache[ei] */
    cache_entry *e;
    const fg_buffer **inputs;
    fg_buffer **out; /* NULL once the entry owns the outputs */
    uint64_t key;
    int unsettled;           /* computed from something too fresh for the disk */
    int reuse;               /* the entry in memory still holds this key's outputs */
    int on_disk;             /* the node may be loaded from and stored to disk */
    fg_node_warnings stored; /* warnings of an entry loaded from disk */
    fg_file_deps deps;
    char why[256];         /* why the disk refused an entry */
    started_node *started; /* its work started early (fg_runtime_start), or NULL */
} node_eval;

/* Empty the report and size it for the plan.  Returns 0, or -1 (OOM). */
static int report_begin(fg_run_report *rep, const fg_plan *plan, fg_diags *d) {
    free(rep->nodes);
    memset(rep, 0, sizeof *rep);
    rep->nodes = calloc(plan->node_count ? plan->node_count : 1, sizeof *rep->nodes);
    if (!rep->nodes) {
        fg_diags_add(d, NULL, 0, 0, NULL, "out of memory");
        return -1;
    }
    rep->count = plan->node_count;
    return 0;
}

/* The part of a node's cache key that its inputs do not give: the params
 * hash, the plugin and the input files. */
static void key_begin(fg_hasher *hs, const fg_plan_node *pn, plugin_memo *memo, size_t *memo_count, int *unsettled) {
    fg_hash_init(hs);
    fg_hash_u64(hs, pn->param_hash);
    fg_hash_u64(hs, node_identity(pn, memo, memo_count, unsettled));
}

/* The node's cache key — key_begin's, and every input's output hash —
 * with its inputs gathered from the entries of the nodes before it.
 * Returns 0, or -1 (OOM) with nothing held. */
static int node_prepare(fg_runtime *rt, const long *entries, plugin_memo *memo, size_t *memo_count, node_eval *ne) {
    const fg_plan_node *pn = ne->pn;
    fg_hasher hs;
    key_begin(&hs, pn, memo, memo_count, &ne->unsettled);
    ne->inputs = calloc(pn->input_count ? pn->input_count : 1, sizeof *ne->inputs);
    ne->out = calloc(pn->output_count ? pn->output_count : 1, sizeof *ne->out);
    ne->ei = get_entry(rt, pn->id);
    ne->e = ne->ei >= 0 ? &rt->cache[ne->ei] : NULL;
    if (!ne->inputs || !ne->out || !ne->e) {
        free(ne->inputs);
        free(ne->out);
        return -1;
    }
    for (size_t i = 0; i < pn->input_count; i++) {
        int s = pn->src_node[i];
        if (s < 0) {
            fg_hash_u64(&hs, 0);
            continue;
        }
        const cache_entry *se = &rt->cache[entries[s]];
        if (se->unsettled) ne->unsettled = 1;
        ne->inputs[i] = se->outputs[pn->src_port[i]];
        fg_hash_u64(&hs, se->hashes[pn->src_port[i]]);
    }
    ne->key = fg_hash_final(&hs);
    return 0;
}

/* The entry in memory holds outputs of this key and ports, and no file
 * it read has changed since. */
static int entry_reusable(const cache_entry *e, const fg_plan_node *pn, uint64_t key) {
    int reuse = e->outputs && e->key == key && e->count == pn->output_count;
    for (size_t o = 0; reuse && o < e->count; o++)
        if (strcmp(e->ports[o], pn->outputs[o].id) != 0) reuse = 0;
    return reuse && !fg_file_deps_changed(&e->deps);
}

static void node_failed(fg_run_report *rep, node_eval *ne, fg_diags *d, const char *what) {
    fg_diags_add(d, NULL, 0, 0, NULL, "node '%s' (%s): %s", ne->pn->id, ne->pn->type->full_id, what);
    ne->r->status = FG_NODE_FAILED;
    rep->failed++;
}

/* Outputs loaded from disk become the entry's.  Returns 0 or -1. */
static int take_loaded(fg_runtime *rt, fg_run_report *rep, node_eval *ne, fg_diags *d) {
    int taken = entry_take(ne->e, ne->key, ne->pn, ne->out, &ne->deps);
    ne->out = NULL;
    if (taken) {
        node_failed(rep, ne, d, "out of memory");
        return -1;
    }
    for (size_t w = 0; w < ne->stored.count; w++) emit(rt, ne->pn->id, FG_LOG_WARN, ne->stored.items[w]);
    ne->r->status = FG_NODE_CACHED;
    ne->r->cached_from = FG_CACHED_DISK;
    rep->cached++;
    rep->cached_disk++;
    return 0;
}

/* The host a node runs with, as far as its start() or an early destroy()
 * needs (plan NULL: no output folder). */
static void early_host(const fg_runtime *rt, const char *id, const fg_node_type *type, const fg_plan *plan,
                       fg_host_ctx *h) {
    fg_host_init(h, id, type->full_id, type->plugin, plan ? plan->seed : 0);
    if (plan) {
        h->out_dir = plan->out_dir;
        h->shared_dir = plan->shared_dir;
        h->allow_outside = plan->allow_outside_out;
    }
    h->log_level = rt->log_level;
    h->log_fn = rt->log_fn;
    h->log_user = rt->log_user;
    h->cancel = &rt->cancel;
}

/* The host a node runs with; its warnings also go to *cap when it may be
 * stored on disk (they are kept whatever the user sees now). */
static void node_host(fg_runtime *rt, const fg_plan *plan, const node_eval *ne, fg_host_ctx *h, log_capture *cap) {
    const fg_plan_node *pn = ne->pn;
    early_host(rt, pn->id, pn->type, plan, h);
    h->progress_fn = rt->progress;
    h->progress_user = rt->user;
    h->shared_used = &rt->shared_used;
    h->output_hook = rt->output_hook;
    h->output_hook_user = rt->output_hook_user;
    *cap = (log_capture){rt, {0}, 0};
    if (ne->on_disk) {
        h->log_fn = capture_log;
        h->log_user = cap;
        if (h->log_level > FG_LOG_WARN) h->log_level = FG_LOG_WARN;
    }
}

/* Outputs just computed go to disk too, unless something they came from
 * cannot be known again: a file named with depends_on_file was too fresh,
 * the list is incomplete (OOM), one changed while the node ran, or the
 * plugin's file is no longer the code that ran.  What follows such a node
 * stays off the disk too. */
static void store_on_disk(fg_runtime *rt, node_eval *ne, const log_capture *cap) {
    const fg_plan_node *pn = ne->pn;
    cache_entry *e = ne->e;
    if (rt->disk && (e->deps.unsettled || e->deps.lost || fg_file_deps_changed_recently(&e->deps) ||
                     !plugin_unchanged(pn->type->plugin)))
        ne->unsettled = 1;
    if (ne->on_disk && !cap->lost && !ne->unsettled &&
        fg_node_cache_store(rt->disk, ne->key, pn->type->full_id, pn->output_count, pn->outputs, e->outputs,
                            &cap->warnings, &e->deps, ne->why, sizeof ne->why) &&
        !rt->disk_warned) {
        /* The run goes on without it; once is enough to know. */
        char *m = fg_strfmt("not kept in the node cache: %s", ne->why);
        emit(rt, pn->id, FG_LOG_WARN, m ? m : ne->why);
        free(m);
        rt->disk_warned = 1;
    }
}

/* Run the node and keep its outputs.  Returns 0 or -1. */
static int run_node(fg_runtime *rt, const fg_plan *plan, fg_run_report *rep, node_eval *ne, fg_diags *d) {
    const fg_plan_node *pn = ne->pn;
    if (ne->on_disk && ne->why[0]) {
        /* A refused file is replaced below; say why only when asked. */
        char *m = fg_strfmt("node cache entry %016llx refused: %s", (unsigned long long)ne->key, ne->why);
        emit(rt, pn->id, FG_LOG_DEBUG, m ? m : ne->why);
        free(m);
    }
    fg_host_ctx h;
    log_capture cap;
    node_host(rt, plan, ne, &h, &cap);
    if (ne->started) { /* what start() named counts as named by this run */
        h.deps = ne->started->deps;
        memset(&ne->started->deps, 0, sizeof ne->started->deps);
    }
    char *msg = NULL;
    int status;
    int failed = run_once(&h, pn->type, &pn->params, ne->inputs, pn->output_count, pn->outputs, ne->out,
                          ne->started ? &ne->started->instance : NULL, &msg, &status);
    ne->deps = h.deps; /* what it named while it ran: the entry's now */
    memset(&h.deps, 0, sizeof h.deps);
    if (h.memory_only) ne->on_disk = 0; /* cheaper to compute again than to store */
    if (!failed && h.cancel_seen) {
        /* Told to stop, it returned FG_OK anyway: its outputs may be
         * partial, so they are neither kept nor passed on. */
        for (size_t i = 0; i < pn->output_count; i++) fg_buffer_free(ne->out[i]);
        memset(ne->out, 0, pn->output_count * sizeof *ne->out);
        free(msg);
        msg = fg_strdup("cancelled");
        failed = -1;
        status = FG_ECANCELED;
    }
    int result = -1;
    if (failed && status == FG_ECANCELED && atomic_load(&rt->cancel)) {
        fg_diags_add(d, NULL, 0, 0, NULL, "node '%s' (%s): cancelled", pn->id, pn->type->full_id);
        ne->r->status = FG_NODE_PENDING;
    } else if (failed) {
        node_failed(rep, ne, d, msg ? msg : "failed");
    } else if (entry_take(ne->e, ne->key, pn, ne->out, &ne->deps)) {
        ne->out = NULL;
        node_failed(rep, ne, d, "out of memory");
    } else {
        ne->out = NULL;
        ne->r->status = FG_NODE_RAN;
        rep->ran++;
        store_on_disk(rt, ne, &cap);
        result = 0;
    }
    fg_node_warnings_free(&cap.warnings);
    free(msg);
    fg_host_cleanup(&h);
    return result;
}

/* ---- nodes started before the evaluation (ABI 1.5 start) ------------ */

/* destroy() a started instance that process() will not collect (its work
 * stops there), and forget it. */
static void stop_started(const fg_runtime *rt, started_node *s) {
    const fg_node_desc *d = s->type->desc;
    if (d->destroy) {
        fg_host_ctx h;
        early_host(rt, s->id, s->type, NULL, &h);
        fg_host_begin_call(&h);
        fg_plugin_call outer = fg_plugin_call_enter_host(&h, "node", "destroy");
        d->destroy(s->instance, &h.host);
        fg_plugin_call_leave(outer);
        fg_host_end_call(&h, 1, NULL, 0);
        fg_host_cleanup(&h);
    }
    free(s->id);
    fg_file_deps_free(&s->deps);
    memset(s, 0, sizeof *s);
}

static void discard_started(fg_runtime *rt) {
    for (size_t i = 0; i < rt->started_count; i++) stop_started(rt, &rt->started[i]);
    rt->started_count = 0;
}

static long find_started(const fg_runtime *rt, const char *id) {
    for (size_t i = 0; i < rt->started_count; i++)
        if (strcmp(rt->started[i].id, id) == 0) return (long)i;
    return -1;
}

/* Move the node's started instance out of the list into *s: 1 if it was
 * started for this type and key; 0 if there is none or it was started for
 * something else (then it is stopped). */
static int take_started(fg_runtime *rt, const fg_plan_node *pn, uint64_t key, started_node *s) {
    long i = find_started(rt, pn->id);
    if (i < 0) return 0;
    *s = rt->started[i];
    rt->started[i] = rt->started[--rt->started_count];
    if (s->type == pn->type && s->key == key) return 1;
    stop_started(rt, s);
    return 0;
}

int fg_runtime_start(fg_runtime *rt, const fg_plan *plan, const fg_plan_node *pn) {
    const fg_node_desc *d = pn->type->desc;
    if (!FG_NODE_HAS(d, start) || pn->input_count || find_started(rt, pn->id) >= 0) return 0;
    plugin_memo memo[1];
    size_t memo_count = 0;
    int unsettled;
    fg_hasher hs;
    key_begin(&hs, pn, memo, &memo_count, &unsettled);
    uint64_t key = fg_hash_final(&hs); /* node_prepare's, for a node without inputs */
    const cache_entry *e = find_entry(rt, pn->id);
    if ((e && entry_reusable(e, pn, key)) || (rt->disk && disk_cacheable(pn) && fg_node_cache_has(rt->disk, key)))
        return 0; /* its outputs are likely to be there: nothing to start */
    if (rt->started_count == rt->started_cap) {
        size_t cap = rt->started_cap ? rt->started_cap * 2 : 4;
        started_node *n = realloc(rt->started, cap * sizeof *n);
        if (!n) return 0;
        rt->started = n;
        rt->started_cap = cap;
    }
    started_node s = {.id = fg_strdup(pn->id), .type = pn->type, .key = key};
    if (!s.id) return 0;
    fg_host_ctx h;
    early_host(rt, pn->id, pn->type, plan, &h);
    fg_host_begin_call(&h);
    fg_plugin_call outer = fg_plugin_call_enter_host(&h, "node", "start");
    int rc = d->start(&pn->params, &s.instance, &h.host);
    fg_plugin_call_leave(outer);
    fg_host_end_call(&h, rc == FG_OK, NULL, 0);
    if (rc != FG_OK) { /* it runs the usual way, which reports what is wrong */
        emit(rt, pn->id, FG_LOG_DEBUG, h.error ? h.error : "start() failed");
        fg_host_cleanup(&h);
        free(s.id);
        return 0;
    }
    s.deps = h.deps;
    memset(&h.deps, 0, sizeof h.deps);
    fg_host_cleanup(&h);
    rt->started[rt->started_count++] = s;
    return 1;
}

/* One node: from memory, from disk or run (collecting the work it
 * started early, if any).  Returns 0 or -1. */
static int evaluate_node(fg_runtime *rt, const fg_plan *plan, fg_run_report *rep, node_eval *ne, fg_diags *d) {
    const fg_plan_node *pn = ne->pn;
    started_node early;
    int have_early = take_started(rt, pn, ne->key, &early);
    ne->reuse = entry_reusable(ne->e, pn, ne->key);
    ne->on_disk = rt->disk && disk_cacheable(pn);
    if (!ne->reuse) entry_clear(ne->e);
    if (ne->reuse) {
        if (have_early) stop_started(rt, &early);
        ne->r->status = FG_NODE_CACHED;
        ne->r->cached_from = FG_CACHED_MEMORY;
        rep->cached++;
        return 0;
    }
    if (ne->on_disk && fg_node_cache_load(rt->disk, ne->key, pn->type->full_id, pn->output_count, pn->outputs, ne->out,
                                          &ne->stored, &ne->deps, ne->why, sizeof ne->why) == 0) {
        if (have_early) stop_started(rt, &early);
        return take_loaded(rt, rep, ne, d);
    }
    ne->started = have_early ? &early : NULL;
    int rc = run_node(rt, plan, rep, ne, d); /* destroys the started instance */
    ne->started = NULL;
    if (have_early) {
        free(early.id);
        fg_file_deps_free(&early.deps);
    }
    return rc;
}

/* Nodes gone from the graph: free their outputs. */
static void forget_removed_nodes(fg_runtime *rt, const fg_plan *plan) {
    for (size_t i = 0; i < rt->cache_count;) {
        if (fg_plan_find(plan, rt->cache[i].id) < 0) {
            entry_clear(&rt->cache[i]);
            free(rt->cache[i].id);
            rt->cache[i] = rt->cache[--rt->cache_count];
        } else {
            i++;
        }
    }
}

/* What the nodes of one evaluation share. */
typedef struct eval_state {
    const fg_plan *plan;
    fg_diags *d;
    long *entries; /* per node: the cache entry its outputs live in */
    plugin_memo *memo;
    size_t memo_count;
    size_t *at;          /* per node: its position in plan order */
    unsigned char *done; /* per position: evaluated, or passed over after a failure */
    int result;
} eval_state;

/* Evaluate the node at plan position k (report entry k). */
static void evaluate_at(fg_runtime *rt, eval_state *es, size_t k) {
    const fg_plan *plan = es->plan;
    size_t n = plan->order[k];
    const fg_plan_node *pn = &plan->nodes[n];
    fg_node_report *r = &rt->report.nodes[k];
    es->done[k] = 1;
    if (es->result) return;
    if (cancelled(rt)) {
        fg_diags_add(es->d, NULL, 0, 0, NULL, "cancelled before node '%s' (%s)", pn->id, pn->type->full_id);
        es->result = -1;
        return;
    }
    double t0 = 1e3 * fg_clock_mono();
    node_eval ne = {.pn = pn, .r = r};
    if (node_prepare(rt, es->entries, es->memo, &es->memo_count, &ne)) {
        fg_diags_add(es->d, NULL, 0, 0, NULL, "node '%s' (%s): out of memory", pn->id, pn->type->full_id);
        es->result = -1;
        return;
    }
    if (evaluate_node(rt, plan, &rt->report, &ne, es->d)) es->result = -1;
    fg_node_warnings_free(&ne.stored);
    fg_file_deps_free(&ne.deps);
    cache_entry *e = ne.e;
    e->fresh = 1;
    e->unsettled = ne.reuse ? e->unsettled || ne.unsettled : ne.unsettled; /* sticky until recomputed */
    es->entries[n] = ne.ei;
    for (size_t o = 0; o < e->count; o++) r->bytes += fg_buffer_bytes(e->outputs[o]);
    free(ne.out);
    free(ne.inputs);
    r->ms = 1e3 * fg_clock_mono() - t0;
    if (rt->node_done) rt->node_done(rt->user, r);
}

int fg_runtime_evaluate(fg_runtime *rt, const fg_plan *plan, fg_diags *d) {
    fg_run_report *rep = &rt->report;
    if (report_begin(rep, plan, d)) return -1;
    fg_shared_used_clear(&rt->shared_used);
    atomic_store(&rt->cancel, 0); /* a cancel stops one evaluation, not the next */
    for (size_t i = 0; i < rt->cache_count; i++) rt->cache[i].fresh = 0;
    double t_start = 1e3 * fg_clock_mono();
    size_t count = plan->node_count ? plan->node_count : 1;
    eval_state es = {.plan = plan,
                     .d = d,
                     .entries = calloc(count, sizeof *es.entries),
                     .memo = calloc(count, sizeof *es.memo),
                     .at = calloc(count, sizeof *es.at),
                     .done = calloc(count, 1)};
    if (!es.entries || !es.memo || !es.at || !es.done) {
        free(es.entries);
        free(es.memo);
        free(es.at);
        free(es.done);
        discard_started(rt);
        fg_diags_add(d, NULL, 0, 0, NULL, "out of memory");
        return -1;
    }
    for (size_t k = 0; k < plan->node_count; k++) {
        const fg_plan_node *pn = &plan->nodes[plan->order[k]];
        rep->nodes[k].id = pn->id;
        rep->nodes[k].type = pn->type->full_id;
        es.at[plan->order[k]] = k;
    }
    /* A node whose work was started early is collected when a node first
     * needs its outputs, so that the nodes before that run meanwhile. */
    for (size_t k = 0; k < plan->node_count; k++) {
        const fg_plan_node *pn = &plan->nodes[plan->order[k]];
        if (find_started(rt, pn->id) >= 0) continue;
        for (size_t i = 0; i < pn->input_count; i++) {
            int src = pn->src_node[i];
            if (src >= 0 && !es.done[es.at[src]]) evaluate_at(rt, &es, es.at[src]);
        }
        evaluate_at(rt, &es, k);
    }
    for (size_t k = 0; k < plan->node_count; k++)
        if (!es.done[k]) evaluate_at(rt, &es, k);
    discard_started(rt); /* started for nodes the evaluation did not reach */
    free(es.memo);
    free(es.at);
    free(es.done);
    /* Keep the directory inside its budget, once per evaluation that
     * added to it. */
    if (rt->disk && fg_node_cache_written(rt->disk)) fg_node_cache_evict(rt->disk);
    rep->total_ms = 1e3 * fg_clock_mono() - t_start;
    forget_removed_nodes(rt, plan);
    free(es.entries);
    return es.result;
}
