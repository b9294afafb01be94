/*
 * fe_eval.h — evaluating the edited graph on a worker thread (no SDL).
 *
 * One worker thread holds one fg_runtime (memory cache, and the disk cache
 * the runner uses by default) for the editor's life, so after an edit only
 * the dirty nodes re-run.  The UI thread submits the document's text; a
 * newer submission cancels the evaluation in progress and only the newest
 * pending one runs.  Results come back through fe_eval_poll, owned and
 * refcounted: the UI thread never touches the runtime.
 *
 *   fe_eval *ev = fe_eval_new(reg, NULL);
 *   fe_eval_submit(ev, fe_doc_text(doc), dir, fe_doc_revision(doc), t);
 *   ... every frame:
 *   fe_eval_result *r = fe_eval_poll(ev);   // NULL: nothing new
 *   if (r) { fe_eval_result_release(shown); shown = r; }
 *   ...
 *   fe_eval_free(ev);
 *
 * Interactive evaluation leaves out nodes that only write files or open
 * windows (a node with an OUTPUT param, fg.playback/1) and what only they
 * feed; fe_eval_run_outputs evaluates the whole graph (playback windows
 * left out) and writes exactly the files `facegraph run GRAPH --out DIR`
 * writes.
 */
#ifndef FE_EVAL_H
#define FE_EVAL_H

#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

#include "fg_error.h"
#include "fg_registry.h"

typedef struct fe_eval fe_eval;

/* Per node, as the last evaluation left it. */
typedef enum fe_node_state {
    FE_NODE_PENDING = 0, /* not reached (cancelled, or after a failure) */
    FE_NODE_RAN = 1,
    FE_NODE_CACHED_MEMORY = 2, /* reused from an earlier evaluation          */
    FE_NODE_CACHED_DISK = 3,   /* loaded from the disk cache                 */
    FE_NODE_FAILED = 4,
    FE_NODE_SKIPPED = 5 /* left out of interactive evaluation         */
} fe_node_state;

typedef struct fe_node_result {
    char *id;
    char *type; /* "fg.viseme.spline/1"                              */
    int state;  /* fe_node_state                                     */
    double ms;
    char *error;      /* a failed node's message (or a plan diagnostic), or NULL */
    char *error_path; /* its JSON path ("nodes.lips.params.x"), or NULL   */
} fe_node_result;

/* One region's intensity over time: the `curve` output of an
 * intensity-curve node feeding the mixer's input of that name. */
typedef struct fe_region_track {
    char *region; /* the mixer input / region name                     */
    char *node;   /* the intensity-curve node                          */
    double fps;
    size_t frames;
    float *values; /* frames values                                     */
} fe_region_track;

/* What the preview draws, copied out of the runtime and owned by the
 * result (results in a row share a copy while its node was not re-run:
 * read-only).  Any pointer may be NULL when the graph does not have it
 * (or it failed). */
typedef struct fe_preview_data {
    fg_mesh *mesh;     /* the head (fg_buffer_free'd with the result)   */
    fg_motion *motion; /* the deformed motion (vertex space)            */
    char *motion_node; /* the deformer it came from                     */
    fg_audio *audio;
    fg_track *pose;        /* head pose track (fg.life.head/1 pose), or NULL */
    fg_phonemes *phonemes; /* phonemes with word indices                    */
    fe_region_track *regions;
    size_t region_count;
    fg_field *weights; /* the mixer's per-vertex region weights         */
    double duration;   /* seconds (phonemes, else audio, else motion)   */
    double fps;        /* of the motion, 0 without one                  */
} fe_preview_data;

typedef struct fe_eval_result {
    uint64_t revision; /* the submission's revision                     */
    double playhead;   /* the playhead it was submitted with            */
    int ok;            /* 1: every node ran or came from a cache        */
    int cancelled;     /* 1: a newer submission stopped it (not returned by poll) */
    /* 1: the first look — the preview's data at 25 fps, handed out before
     * the whole clip at the graph's rate (which follows with the same
     * revision); node states and diagnostics come with that one. */
    int partial;
    fe_node_result *nodes; /* in document order                             */
    size_t node_count;
    fg_diags diags; /* everything said: load, plan (located), runtime */
    fe_preview_data preview;
    double ms;             /* submit → result ready                         */
    double first_frame_ms; /* submit → the playhead frame was drawable (the
                                first look's result, else this one)          */
    int refs_;             /* private                                       */
} fe_eval_result;

typedef struct fe_eval_opts {
    /* Disk cache folder; NULL: the runner's default (fg_host_cache_dir_path
     * + "/nodes").  no_disk_cache: memory only. */
    const char *cache_dir;
    int no_disk_cache;
    uint64_t disk_cache_max_bytes; /* 0: the runner's default */
} fe_eval_opts;

/* Start the worker.  reg must outlive ev.  opts NULL: defaults.  NULL on
 * failure (OOM, thread creation). */
fe_eval *fe_eval_new(const fg_registry *reg, const fe_eval_opts *opts);
/* Cancel what runs, join the worker, free everything.  NULL ok.  Results
 * the caller still holds stay valid. */
void fe_eval_free(fe_eval *ev);

/* Queue doc_text (a graph file's text; base_dir: where relative paths in
 * it are resolved, NULL: the working dir) for interactive evaluation.
 * Cancels the evaluation in progress; a still pending submission is
 * replaced.  Returns 0, or -1 on OOM. */
int fe_eval_submit(fe_eval *ev, const char *doc_text, const char *base_dir, uint64_t revision, double playhead_seconds);

/* The newest finished result not yet returned, or NULL (never blocks).
 * The caller owns one reference: fe_eval_result_release it. */
fe_eval_result *fe_eval_poll(fe_eval *ev);
/* Wait up to timeout_ms for a finished, complete (not partial) result
 * with revision >= revision (for tests and the benchmark); returns it as
 * fe_eval_poll does, or NULL. */
fe_eval_result *fe_eval_wait(fe_eval *ev, uint64_t revision, int timeout_ms);
void fe_eval_result_retain(fe_eval_result *r);
void fe_eval_result_release(fe_eval_result *r); /* NULL ok */

/* The result's entry for node id, or NULL. */
const fe_node_result *fe_eval_result_node(const fe_eval_result *r, const char *id);

/* Evaluate the last submitted document completely (file writers included,
 * fg.playback/1 nodes left out) into out_dir, on the worker with its
 * runtime (so clean nodes are reused), and wait.  Returns 0, or -1 with
 * the diagnostics in d (d may be NULL). */
int fe_eval_run_outputs(fe_eval *ev, const char *out_dir, fg_diags *d);

/* Counters, for tests: evaluations started and run to the end. */
typedef struct fe_eval_stats {
    uint64_t started, finished, cancelled;
    /* Nodes of the last finished evaluation that ran (not cached). */
    size_t last_ran;
} fe_eval_stats;
void fe_eval_get_stats(fe_eval *ev, fe_eval_stats *s);

#endif
