/*
 * fg_runtime.h — evaluating a plan: topological, whole-clip, with a cache.
 *
 * A runtime keeps every node's outputs in memory between evaluations, keyed
 * by a hash of (type id, version, node id, graph seed, canonical params,
 * the hashes of its inputs).  Evaluating an edited plan re-runs only the
 * nodes whose key changed (and, through the input hashes, everything
 * downstream of them); the rest are reported as cached.
 *
 *   fg_runtime *rt = fg_runtime_new();
 *   fg_runtime_evaluate(rt, plan, &diags);    // all nodes run
 *   ... edit the graph, rebuild the plan ...
 *   fg_runtime_evaluate(rt, plan2, &diags);   // only dirty nodes run
 *   fg_runtime_free(rt);
 *
 * The key also covers what the params only name: the plugin file that
 * computes the node (path, and the inode, size and stamps it had when its
 * code was loaded; plugin version) and each input file of a PATH param
 * (fg_hash_file_identity), so a rebuilt plugin or an edited WAV makes its
 * node and everything downstream dirty.  Files a node reads that no param
 * names (a library's data, a glTF's .bin) it declares with
 * host->depends_on_file: its outputs are reused only while those files
 * keep the identity they had when it ran, and that identity is part of
 * what downstream nodes key on, so they rerun too.  Environment variables
 * it reads (where a library finds its data) it declares with
 * host->depends_on_env, and they count the same way.
 *
 * With a disk cache (fg_runtime_set_disk_cache; the runner's default) a
 * node missing from memory is looked up on disk before it runs, and what
 * it computed is written there, so a new process reuses what an earlier
 * one computed.  Only nodes whose effect is their outputs go to disk:
 * nodes with an OUTPUT param or without outputs (exporters, probes,
 * renderers, playback) always run.  A node loaded from disk shows again
 * the warnings it logged when it ran.  Nothing goes to disk that was
 * computed from a file changed within FG_FILE_SETTLE_SECONDS (a PATH
 * input, a depends_on_file file, the plugin), from a plugin whose file
 * changed after it was loaded, from a file list cut short by OOM, or from
 * the outputs of such a node: those stay in memory only.
 */
#ifndef FG_RUNTIME_H
#define FG_RUNTIME_H

#include <facegraph/plugin.h>

#include "fg_error.h"
#include "fg_graph.h"
#include "fg_host.h"

typedef enum fg_node_status {
    FG_NODE_PENDING = 0, /* not reached (an earlier node failed)          */
    FG_NODE_RAN = 1,
    FG_NODE_CACHED = 2,
    FG_NODE_FAILED = 3
} fg_node_status;

/* Where a cached node's outputs came from. */
typedef enum fg_cache_source {
    FG_CACHED_NONE = 0,
    FG_CACHED_MEMORY = 1, /* an earlier evaluation of this runtime      */
    FG_CACHED_DISK = 2    /* the disk cache (an earlier process)        */
} fg_cache_source;

typedef struct fg_node_report {
    const char *id;   /* borrowed from the plan                        */
    const char *type; /* "fg.viseme.spline/1"                          */
    int status;       /* fg_node_status                                */
    double ms;        /* wall time of create+process+destroy (and of
                             writing the outputs to the disk cache), or of
                             loading them from there; for a node started
                             early, of process+destroy: what its work did
                             not overlap                                   */
    size_t bytes;     /* size of its outputs                           */
    int cached_from;  /* fg_cache_source when status is FG_NODE_CACHED */
} fg_node_report;

typedef struct fg_run_report {
    fg_node_report *nodes; /* in plan (topological) order                  */
    size_t count;
    size_t ran, cached, failed;
    double total_ms;
    size_t cached_disk; /* of `cached`, how many came from disk         */
} fg_run_report;

typedef struct fg_runtime fg_runtime;

fg_runtime *fg_runtime_new(void);
void fg_runtime_free(fg_runtime *rt); /* NULL ok */

/* Lowest log level shown to the user (FG_LOG_WARN for --quiet). */
void fg_runtime_set_log_level(fg_runtime *rt, int level);
/* Where plugins' log messages go (default: stderr, "node: message"). */
void fg_runtime_set_log(fg_runtime *rt, fg_log_fn fn, void *user);
/* Progress of long nodes, and a call after each node finishes. */
void fg_runtime_set_progress(fg_runtime *rt, fg_progress_fn fn, void (*node_done)(void *user, const fg_node_report *r),
                             void *user);

/* Called for every output file a node writes (host output_write,
 * output_begin/open and commit, shared_file): a batch hashes its bytes
 * there, rather than read the file back after the evaluation.
 * NULL: none. */
typedef void (*fg_output_hook_fn)(void *user, const fg_output_written *w);
void fg_runtime_set_output_hook(fg_runtime *rt, fg_output_hook_fn fn, void *user);

/* Keep node outputs in dir too (see above), at most max_bytes of files
 * after each evaluation that wrote some (least recently used go first).
 * dir NULL or max_bytes 0: memory only (the default).  Returns 0, or -1
 * on OOM. */
int fg_runtime_set_disk_cache(fg_runtime *rt, const char *dir, uint64_t max_bytes);

/* Set a node's work going before the evaluation (its type's start, ABI
 * 1.5): for a node without inputs whose outputs are neither in memory nor
 * in the disk cache; `plan` may still be being built (fg_plan_opts
 * source_ready), with pn's params final.  The next fg_runtime_evaluate
 * passes the instance to process() if the node's key is still the same
 * (else it is destroyed); the evaluation collects it when a node first
 * needs its outputs, and fg_runtime_free destroys one never collected.
 * Returns 1 if started; 0 if not (no start, cached, already started, or
 * start failed: the evaluation then runs the node as usual). */
int fg_runtime_start(fg_runtime *rt, const fg_plan *plan, const fg_plan_node *pn);

/* Evaluate every node of plan in topological order.  Returns 0; or -1 when
 * a node failed or was cancelled, with one diagnostic:
 *   node 'lips' (fg.viseme.spline/1): <the plugin's message>
 * The plan must stay alive until the next evaluate or free. */
int fg_runtime_evaluate(fg_runtime *rt, const fg_plan *plan, fg_diags *d);
/* Ask the evaluation in progress on rt to stop (thread-safe: any thread,
 * any time).  No further node starts, progress() returns 1 to the one
 * running, and fg_runtime_evaluate returns -1 with the diagnostic
 *   node 'lips' (fg.viseme.spline/1): cancelled
 * (or "cancelled before node ..."), keeping only the nodes that completed.
 * Each fg_runtime_evaluate starts uncancelled. */
void fg_runtime_cancel(fg_runtime *rt);
/* The report of the last evaluation. */
const fg_run_report *fg_runtime_report(const fg_runtime *rt);
/* The files in the plan's shared folder that the last evaluation's nodes
 * used (host shared_file): *count absolute paths, valid until the next
 * evaluate or free. */
const char *const *fg_runtime_shared_files(const fg_runtime *rt, size_t *count);
/* An output of the last evaluation (NULL if the node did not run). */
const fg_buffer *fg_runtime_output(const fg_runtime *rt, const char *node, const char *port);
/* Forget every cached output. */
void fg_runtime_clear_cache(fg_runtime *rt);

/* Run one node once, outside any graph: create, process on `inputs`,
 * destroy (what check-plugin needs).  outputs[] receives output_count
 * buffers owned by the caller (free with fg_buffer_free).  Errors reported
 * through host->error end up in *error (malloc'ed) and, if given, the
 * json_path in *error_path.  Returns the plugin's status. */
int fg_runtime_run_node(const fg_node_type *type, const fg_params *params, const fg_buffer *const *inputs,
                        size_t output_count, const fg_plan_port *outputs, fg_buffer **out, const char *out_dir,
                        char **error, char **error_path);

#endif
