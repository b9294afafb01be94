/*
 * fg_host.h — the host services a plugin receives (fg_host in plugin.h),
 * implemented for one node at a time.
 *
 * A fg_host_ctx lives as long as a node instance; fg_host_begin_call /
 * fg_host_end_call bracket every callback into the plugin so the host knows
 * which buffers and open output files belong to that call and can clean up
 * after a failure.
 */
#ifndef FG_HOST_H
#define FG_HOST_H

#include <facegraph/plugin.h>
#include <signal.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "fg_registry.h"

struct stat;

/* An output file a node wrote, just before it is renamed into place. */
typedef struct fg_output_written {
    const char *path;     /* its final absolute path              */
    int dfd;              /* its folder, ...                      */
    const char *tmp_name; /* ... and the temporary file there     */
    /* Its bytes, when the node handed them over in memory (host
     * output_write, shared_file), with the file's stamps after the write;
     * else parts NULL: read the temporary file. */
    const fg_file_part *parts;
    size_t part_count;
    const struct stat *st;
} fg_output_written;

/* Progress sink: shown by the runner on a terminal, by the editor in its
 * status bar.  fraction in [0, 1]. */
typedef void (*fg_progress_fn)(void *user, const char *node_id, double fraction);
/* Log sink: a message a plugin logged (already formatted, no newline).
 * Without one, messages go to stderr as "node: message".  The runner uses
 * it to keep its progress bar intact around log lines. */
typedef void (*fg_log_fn)(void *user, const char *node_id, int level, const char *message);

typedef struct fg_host_open_output {
    char *path;     /* final path as named (absolute, normalised)          */
    char *tmp;      /* physical path of the temporary file                 */
    char *root;     /* physical folder the link-free walk starts from      */
    char *rel_dir;  /* the output's folder below root ("" for root)        */
    char *name;     /* final file name                                     */
    char *tmp_name; /* temporary file name, in the same folder             */
    void *tracked;  /* fg_fs_track_temp handle: removed on a signal        */
} fg_host_open_output;

/* Files a node's outputs depend on beyond its PATH params, as the node
 * named them through depends_on_file (ABI 1.1): each with its
 * fg_hash_file_identity when named.  A cached output is reused only while
 * every one of them still has that identity. */
typedef struct fg_file_dep {
    char *path; /* absolute, normalised; "$NAME": an environment variable */
    uint64_t identity;
} fg_file_dep;

typedef struct fg_file_deps {
    fg_file_dep *items;
    size_t count, cap;
    int unsettled; /* one had changed within FG_FILE_SETTLE_SECONDS */
    int lost;      /* out of memory: the list is incomplete */
} fg_file_deps;

/* Add path (normalised against the working dir) with its identity now
 * (fg_file_identity_recent); a path already there is kept once.  Returns
 * 0, or -1 on OOM (lost set). */
int fg_file_deps_add(fg_file_deps *d, const char *path);
/* Add the environment variable name (depends_on_env, ABI 1.2) with its
 * value now, as the dependency "$NAME"; kept once.  0, or -1 on OOM. */
int fg_file_deps_add_env(fg_file_deps *d, const char *name);
/* Add a (path, identity) pair as stored; 0 or -1 on OOM. */
int fg_file_deps_push(fg_file_deps *d, const char *path, uint64_t identity);
/* The first dependency whose file no longer has its recorded identity
 * (rewritten, touched, removed or created), or NULL. */
const char *fg_file_deps_changed(const fg_file_deps *d);
/* The same as recently seen (fg_file_identity_recent): whether outputs
 * just made are worth storing, not whether stored ones may be reused. */
const char *fg_file_deps_changed_recently(const fg_file_deps *d);
/* A hash of the list (paths and identities), 0 for none: part of what
 * downstream nodes key on. */
uint64_t fg_file_deps_hash(const fg_file_deps *d);
void fg_file_deps_free(fg_file_deps *d);

typedef struct fg_host_ctx {
    fg_host host;            /* first member: plugins get &ctx->host      */
    const char *node_id;     /* borrowed: prefix of every message         */
    const char *type_id;     /* "fg.viseme.spline/1", borrowed            */
    const fg_plugin *plugin; /* for resource_dir; may be NULL             */
    int log_level;           /* lowest level printed (FG_LOG_*); 99: none */
    /* First error of the current call. */
    char *error;
    char *error_path; /* json_path given with it, or NULL          */
    /* Random stream: reseeded at each call from (graph seed, node id). */
    uint64_t seed;
    fg_rng rng;
    /* Buffers made in the current call (freed unless handed out). */
    fg_buffer **made;
    size_t made_count, made_cap;
    /* Outputs begun and not yet committed or aborted. */
    fg_host_open_output *open;
    size_t open_count, open_cap;
    /* Where outputs may go: under out_dir (absolute, normalised) or the
     * cache dir; anywhere if allow_outside. */
    const char *out_dir;
    int allow_outside;
    /* Where shared_file puts files many runs share (absolute, normalised;
     * outputs may go there too), or NULL; and the list of those the run
     * used, or NULL. */
    const char *shared_dir;
    struct fg_shared_used *shared_used;
    /* Told of each output before its rename (fg_runtime_set_output_hook). */
    void (*output_hook)(void *user, const fg_output_written *w);
    void *output_hook_user;
    char *cache_dir;
    fg_progress_fn progress_fn;
    void *progress_user;
    /* The runtime's own stop request (fg_runtime_cancel), or NULL; and
     * whether progress() told this node to stop (set by progress()). */
    const atomic_int *cancel;
    int cancel_seen;
    fg_log_fn log_fn; /* NULL: stderr                              */
    void *log_user;
    /* While `tracking`, memory from alloc/strdup is remembered so that a
     * port list (ports() callback) can be freed with everything in it. */
    int tracking;
    void **tracked;
    size_t tracked_count, tracked_cap;
    /* What the node named with depends_on_file (kept across its calls;
     * the runtime takes it after process()). */
    fg_file_deps deps;
    /* keep_in_memory was called: the outputs stay off the disk cache. */
    int memory_only;
} fg_host_ctx;

/* Set cancel (e.g. from SIGINT); every progress() call then returns 1
 * (as it does while the node's runtime is cancelled: ctx->cancel). */
extern volatile sig_atomic_t fg_cancel_requested;
/* Install SIGINT and SIGTERM handlers: a first SIGINT sets
 * fg_cancel_requested; SIGTERM or a second SIGINT removes the temporary
 * files of open outputs and exits 128 + the signal (130, 143). */
void fg_host_install_sigint(void);

/* Initialise ctx for a node (strings are borrowed and must outlive ctx). */
void fg_host_init(fg_host_ctx *ctx, const char *node_id, const char *type_id, const fg_plugin *plugin,
                  uint64_t graph_seed);
/* Start a callback: forget the previous error, reseed the random stream. */
void fg_host_begin_call(fg_host_ctx *ctx);
/* End a callback.  Aborts every output left open (a success that leaves
 * outputs open is reported as a warning), and frees every buffer made in
 * the call except those in keep[0..keep_count). */
void fg_host_end_call(fg_host_ctx *ctx, int ok, fg_buffer *const *keep, size_t keep_count);
/* 1 if b was made by buffer_new during the current call. */
int fg_host_made(const fg_host_ctx *ctx, const fg_buffer *b);
/* Free the memory tracked while ctx->tracking was set. */
void fg_host_free_tracked(void **tracked, size_t count);
/* Free everything ctx owns (not the ctx itself). */
void fg_host_cleanup(fg_host_ctx *ctx);

/* Record an error as if the plugin had reported it (first one wins). */
void fg_host_set_error(fg_host_ctx *ctx, const char *json_path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The per-node seed derived from the graph seed and the node id. */
uint64_t fg_host_node_seed(uint64_t graph_seed, const char *node_id);

/* The cache directory ($FACEGRAPH_CACHE_DIR, else $XDG_CACHE_HOME/facegraph,
 * else ~/.cache/facegraph), malloc'ed; not created. */
char *fg_host_cache_dir_path(void);

/* Lexically normalise an absolute path ("/a/./b/../c" -> "/a/c"); a
 * relative path is first joined to base (absolute).  malloc'ed. */
char *fg_path_join_normalize(const char *base, const char *path);
/* 1 if path equals dir or lies below it (both normalised, absolute). */
int fg_path_is_under(const char *path, const char *dir);
/* mkdir -p; 0 or -1 with errno. */
int fg_mkdirs(const char *dir);

#endif
