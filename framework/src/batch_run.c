#define _GNU_SOURCE /* sched_getaffinity, pipe2, prctl */
#include "fg_batch_run.h"
#include "fg_clock.h"
#include "fg_batch_manifest.h"
#include "fg_batch_record.h"
#include "fg_batch_row.h"
#include "fg_exit.h"
#include "fg_crash_guard.h"
#include "fg_fs.h"
#include "fg_host.h"
#include "fg_node_cache.h"
#include "fg_registry.h"
#include "fg_runtime.h"
#include "fg_shared_file.h"
#include "fg_suggest.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* How deep below --out stale temporary files are looked for: OUT/<id>/
 * and the folders outputs make there. */
#define STALE_SWEEP_DEPTH 8
/* The worker's end of the result pipe. */
#define RESULT_FD 3

static const char batch_help[] =
    "usage: facegraph batch MANIFEST --graph TEMPLATE [options]\n"
    "Run one graph template over every row of a manifest: CSV with a header row or\n"
    "JSON Lines, or a folder of NAME.wav files with NAME.TextGrid (.json, .tsv) beside them.\n"
    "Columns: id (names OUT/<id>/), text, or audio + alignment (relative to the\n"
    "manifest), seed, and NODE.PARAM overrides read like --set NODE.PARAM=VALUE.\n"
    "\n"
    "options:\n"
    "  --graph FILE             the graph template (required)\n"
    "  --out DIR                row outputs go to DIR/<id>/ (default out/)\n"
    "  --jobs N                 rows in parallel, one worker process each (default: the cores)\n"
    "  --shard K/N              only the rows whose index is K modulo N; else from\n"
    "                           SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT, or from\n"
    "                           JOB_COMPLETION_INDEX with --shards N\n"
    "  --shards N               the shard count that goes with JOB_COMPLETION_INDEX\n"
    "  --report                 per-row status and times (stderr, and in the JSON)\n"
    "  --quiet, -q              no progress bar or summary line (the JSON still prints)\n"
    "  --no-cache               keep node outputs in memory only\n"
    "  --cache-dir DIR          the node cache's directory (default ~/.cache/facegraph/nodes)\n"
    "  --no-bind                leave the workers' CPUs to the system (default: with two or\n"
    "                           more workers and a CPU each at least, each worker and its\n"
    "                           espeak-ng processes run on an equal share of the batch's CPUs)\n"
    "  --help, -h               this help\n"
    "\n"
    "A finished row leaves DIR/.records/<id>.json; a re-run skips rows whose record and\n"
    "files are intact.  Prints a JSON summary on stdout.  Exit codes: 0 every row done or\n"
    "skipped, 1 a row failed, 2 invalid input (or no row valid).\n";

typedef struct batch_opts {
    const char *manifest, *graph, *out, *cache_dir;
    long jobs;
    long shard_k, shard_n; /* -1: not given */
    long shards;           /* --shards, -1: not given */
    int report, quiet, no_cache, no_bind, worker;
} batch_opts;

/* CPU seconds of this process and its waited-for children (espeak-ng's
 * children, forked for a line each).  A line server's synthesis is not
 * in it: it answers line after line, and is reaped when the worker ends
 * (the batch's own CPU, workers_cpu, has it). */
static double cpu_s(void) {
    struct rusage self, kids;
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &kids);
    return self.ru_utime.tv_sec + self.ru_stime.tv_sec + kids.ru_utime.tv_sec + kids.ru_stime.tv_sec +
           (self.ru_utime.tv_usec + self.ru_stime.tv_usec + kids.ru_utime.tv_usec + kids.ru_stime.tv_usec) / 1e6;
}

/* ---- options -------------------------------------------------------- */

static int parse_long(const char *s, long lo, long hi, long *out) {
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

static int parse_shard(const char *s, long *k, long *n) {
    const char *slash = strchr(s, '/');
    if (!slash) return -1;
    char kb[32];
    if ((size_t)(slash - s) >= sizeof kb) return -1;
    memcpy(kb, s, (size_t)(slash - s));
    kb[slash - s] = 0;
    if (parse_long(kb, 0, 1000000, k) || parse_long(slash + 1, 1, 1000000, n) || *k >= *n) return -1;
    return 0;
}

static int unknown_option(const char *a) {
    static const char *const known[] = {"--graph", "--out",      "--jobs",    "--shard", "--shards",    "--report",
                                        "--quiet", "--no-cache", "--no-bind", "--help",  "--cache-dir", NULL};
    fg_nearest near;
    fg_nearest_init(&near, a);
    for (const char *const *k = known; *k; k++) fg_nearest_offer(&near, *k);
    if (fg_nearest_get(&near))
        fprintf(stderr, "facegraph batch: unknown option %s (did you mean %s?)\n", a, fg_nearest_get(&near));
    else fprintf(stderr, "facegraph batch: unknown option %s (see facegraph batch --help)\n", a);
    return -1;
}

/* 0 ok, 1 --help shown, -1 bad usage (said). */
static int parse_args(int argc, char **argv, batch_opts *o) {
    memset(o, 0, sizeof *o);
    o->out = "out";
    o->jobs = -1;
    o->shard_k = o->shard_n = o->shards = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(batch_help, stdout);
            return 1;
        }
        static const char *const valued[] = {"--graph", "--out", "--jobs", "--shard", "--shards", "--cache-dir", NULL};
        const char *val = NULL, *name = a;
        char namebuf[32];
        for (const char *const *k = valued; *k; k++) {
            size_t n = strlen(*k);
            if (strncmp(a, *k, n) == 0 && a[n] == '=') {
                val = a + n + 1;
                snprintf(namebuf, sizeof namebuf, "%s", *k);
                name = namebuf;
            } else if (strcmp(a, *k) == 0) {
                if (i + 1 >= argc) {
                    fprintf(stderr, "facegraph batch: %s needs a value\n", a);
                    return -1;
                }
                val = argv[++i];
            }
        }
        if (val) {
            if (strcmp(name, "--graph") == 0) o->graph = val;
            else if (strcmp(name, "--out") == 0) o->out = val;
            else if (strcmp(name, "--cache-dir") == 0) o->cache_dir = val;
            else if (strcmp(name, "--jobs") == 0 && parse_long(val, 1, 1024, &o->jobs)) {
                fprintf(stderr, "facegraph batch: --jobs: expected a number of workers in [1, 1024], got \"%s\"\n",
                        val);
                return -1;
            } else if (strcmp(name, "--shard") == 0 && parse_shard(val, &o->shard_k, &o->shard_n)) {
                fprintf(stderr, "facegraph batch: --shard: expected K/N with 0 <= K < N, got \"%s\"\n", val);
                return -1;
            } else if (strcmp(name, "--shards") == 0 && parse_long(val, 1, 1000000, &o->shards)) {
                fprintf(stderr, "facegraph batch: --shards: expected a count >= 1, got \"%s\"\n", val);
                return -1;
            }
        } else if (strcmp(a, "--report") == 0) o->report = 1;
        else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) o->quiet = 1;
        else if (strcmp(a, "--no-cache") == 0) o->no_cache = 1;
        else if (strcmp(a, "--no-bind") == 0) o->no_bind = 1;
        else if (strcmp(a, "--worker") == 0) o->worker = 1;
        else if (a[0] == '-' && a[1]) return unknown_option(a);
        else if (!o->manifest) o->manifest = a;
        else {
            fprintf(stderr, "facegraph batch: unexpected argument %s (one manifest at a time)\n", a);
            return -1;
        }
    }
    if (!o->manifest || !o->graph) {
        fprintf(stderr, "facegraph batch: missing %s (usage: facegraph batch MANIFEST --graph TEMPLATE [options])\n",
                o->manifest ? "--graph TEMPLATE" : "MANIFEST");
        return -1;
    }
    return 0;
}

/* The shard from the options or the scheduler's environment. */
static int resolve_shard(const batch_opts *o, long *k, long *n) {
    *k = 0;
    *n = 1;
    if (o->shard_n > 0) {
        if (o->shards > 0) {
            fprintf(stderr, "facegraph batch: give --shard K/N or --shards N, not both\n");
            return -1;
        }
        *k = o->shard_k;
        *n = o->shard_n;
        return 0;
    }
    const char *slurm = getenv("SLURM_ARRAY_TASK_ID"), *k8s = getenv("JOB_COMPLETION_INDEX");
    if (slurm && *slurm && o->shards < 0) {
        const char *cnt = getenv("SLURM_ARRAY_TASK_COUNT"), *min = getenv("SLURM_ARRAY_TASK_MIN");
        long id, count, lo = 0;
        if (parse_long(slurm, 0, 100000000, &id) || !cnt || parse_long(cnt, 1, 1000000, &count) ||
            (min && *min && parse_long(min, 0, 100000000, &lo)) || id - lo < 0 || id - lo >= count) {
            fprintf(stderr,
                    "facegraph batch: SLURM_ARRAY_TASK_ID=%s with SLURM_ARRAY_TASK_COUNT=%s, SLURM_ARRAY_TASK_MIN=%s "
                    "is not a shard (use a contiguous --array such as 0-3, or --shard K/N)\n",
                    slurm, cnt ? cnt : "(unset)", min ? min : "(unset)");
            return -1;
        }
        *k = id - lo;
        *n = count;
        return 0;
    }
    if (k8s && *k8s) {
        long idx;
        if (o->shards < 0) {
            fprintf(stderr, "facegraph batch: JOB_COMPLETION_INDEX is set: give --shards N (the Job's completions)\n");
            return -1;
        }
        if (parse_long(k8s, 0, 100000000, &idx) || idx >= o->shards) {
            fprintf(stderr, "facegraph batch: JOB_COMPLETION_INDEX=%s is not below --shards %ld\n", k8s, o->shards);
            return -1;
        }
        *k = idx;
        *n = o->shards;
        return 0;
    }
    if (o->shards > 0) {
        fprintf(stderr, "facegraph batch: --shards needs JOB_COMPLETION_INDEX (or use --shard K/N)\n");
        return -1;
    }
    return 0;
}

static long default_jobs(void) {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? n : 1;
}

/* ---- what both the parent and the workers load ---------------------- */

typedef struct batch_ctx {
    batch_opts o;
    fg_batch_manifest m;
    fg_batch_template t;
    fg_registry *r;
    char *out_root; /* absolute */
} batch_ctx;

static void ctx_free(batch_ctx *c) {
    fg_batch_template_free(&c->t);
    fg_batch_manifest_free(&c->m);
    fg_registry_free(c->r);
    free(c->out_root);
}

/* 0, or FG_EXIT_INVALID with the problem printed. */
static int ctx_load(batch_ctx *c) {
    fg_diags d = {0};
    int code = FG_EXIT_INVALID;
    if (fg_batch_manifest_load(c->o.manifest, &c->m, &d)) goto done;
    c->r = fg_registry_new();
    if (!c->r) goto done;
    fg_registry_keep_loaded(c->r); /* the process exits right after */
    fg_registry_scan_default(c->r);
    for (size_t i = 0; !c->o.quiet && !c->o.worker && i < fg_registry_refusal_count(c->r); i++) {
        const fg_refusal *x = fg_registry_refusal(c->r, i);
        fprintf(stderr, "facegraph: warning: plugin %s refused: %s\n", x->file, x->reason);
    }
    if (fg_batch_template_load(c->o.graph, c->r, &c->t, &d)) goto done;
    /* A CSV header names its columns once for every row: a bad one is
     * the manifest's problem, reported before any row. */
    for (size_t i = 0; i < c->m.column_count; i++) {
        char *why = fg_batch_column_problem(&c->t, c->r, c->m.columns[i]);
        if (why) fg_diags_add(&d, c->m.path, 1, 0, NULL, "column %zu (%s): %s", i + 1, c->m.columns[i], why);
        free(why);
    }
    if (d.count) goto done;
    char cwd[4096];
    if (!getcwd(cwd, sizeof cwd)) goto done;
    c->out_root = fg_path_join_normalize(cwd, c->o.out);
    if (!c->out_root) goto done;
    code = 0;
done:
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return code;
}

/* ---- the worker --------------------------------------------------- */

typedef struct worker_log {
    const char *id;
    int quiet;
} worker_log;

static void worker_on_log(void *user, const char *node, int level, const char *msg) {
    const worker_log *w = user;
    if (w->quiet && level < FG_LOG_WARN) return;
    fprintf(stderr, "%s: %s: %s%s\n", w->id, node, level >= FG_LOG_WARN ? "warning: " : "", msg);
}

static int open_runtime(const batch_ctx *c, fg_runtime **out) {
    fg_runtime *rt = fg_runtime_new();
    *out = rt;
    if (!rt) return -1;
    if (c->o.no_cache) return 0;
    uint64_t max;
    if (fg_node_cache_env_max(&max)) {
        fprintf(stderr, "facegraph batch: FACEGRAPH_CACHE_MAX: expected a size such as 2G, 500M or 0, got \"%s\"\n",
                getenv("FACEGRAPH_CACHE_MAX"));
        return -1;
    }
    char *dir = c->o.cache_dir ? fg_strdup(c->o.cache_dir) : fg_node_cache_default_dir();
    int bad = !dir || fg_runtime_set_disk_cache(rt, dir, max);
    free(dir);
    return bad ? -1 : 0;
}

/* The cell that set something of `node` (the one that failed), if any:
 * the column a run-time failure most likely comes from. */
static const fg_batch_cell *cell_of_node(const batch_ctx *c, const fg_batch_row *row, const char *node) {
    for (size_t i = 0; node && i < row->cell_count; i++) {
        const char *k = row->cells[i].key, *dot = strchr(k, '.');
        const char *target = dot                                                          ? NULL
                             : strcmp(k, "text") == 0 && !fg_batch_row_cell(row, "audio") ? c->t.tts_node
                             : strcmp(k, "seed") == 0                                     ? NULL
                                                                                          : c->t.recorded_node;
        if (dot ? strncmp(k, node, (size_t)(dot - k)) == 0 && node[dot - k] == 0 : target && strcmp(target, node) == 0)
            return &row->cells[i];
    }
    return NULL;
}

static const char *failed_node(const fg_runtime *rt) {
    const fg_run_report *rep = fg_runtime_report(rt);
    for (size_t i = 0; rep && i < rep->count; i++)
        if (rep->nodes[i].status == FG_NODE_FAILED) return rep->nodes[i].id;
    return NULL;
}

/* ---- finishing a row ---------------------------------------------------- */

/* A row whose graph has run, its outputs to be hashed and its record
 * written.  The worker does that itself, before it takes its next row:
 * `--jobs N` then keeps N cores busy, no more, which is what a cluster
 * allocation of N cores gives (a second thread would hash on a core the
 * allocation may not have). */
typedef struct finish_job {
    long idx;
    fg_batch_record rec;
    char *out_dir;            /* the outputs to hash; NULL when the row failed */
    fg_shared_used shared;    /* the files in OUT/shared it used */
    fg_batch_written written; /* the files its nodes wrote, hashed then */
} finish_job;

/* One reply line in one write(), shorter than PIPE_BUF so that the pipe
 * takes it whole. */
static void send_reply(const char *fmt, ...) {
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (n <= 0 || (size_t)n >= sizeof line) return;
    for (int off = 0; off < n;) {
        ssize_t k = write(RESULT_FD, line + off, (size_t)(n - off));
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return; /* the parent is gone */
        off += (int)k;
    }
}

/* FACEGRAPH_BATCH_TEST_HOLD=ID:MS holds row ID for MS ms between its
 * evaluation and its hashing, so the tests can kill or crash a worker
 * with a row in that state. */
static void test_hold(const char *id) {
    const char *hold = getenv("FACEGRAPH_BATCH_TEST_HOLD"), *colon = hold ? strrchr(hold, ':') : NULL;
    long ms;
    if (!colon || !id || strlen(id) != (size_t)(colon - hold) || strncmp(hold, id, (size_t)(colon - hold)) ||
        parse_long(colon + 1, 0, 600000, &ms) || ms <= 0)
        return;
    nanosleep(&(struct timespec){ms / 1000, (ms % 1000) * 1000000}, NULL);
}

/* Hash the row's outputs, write its record, send the final reply. */
static void finish_row(batch_ctx *c, finish_job *job) {
    fg_batch_record *rec = &job->rec;
    fg_batch_row *row = &c->m.rows[job->idx];
    test_hold(row->id);
    double t0 = fg_clock_mono();
    char *why = NULL;
    const fg_batch_written *w = &job->written;
    if (job->out_dir && (fg_batch_collect_outputs(job->out_dir, w, rec, &why) ||
                         fg_batch_collect_shared(c->out_root, (const char *const *)job->shared.paths, job->shared.count,
                                                 w, rec, &why))) {
        free(rec->reason);
        rec->reason = fg_strdup("runtime");
        fg_batch_row_fail(&c->m, row, NULL, "%s", why);
    } else if (job->out_dir) {
        rec->done = 1;
    }
    free(why);
    why = NULL;
    if (!rec->done && !rec->error) rec->error = fg_strdup(row->error);
    rec->finished = fg_clock_wall();
    /* The record holds the times before its own write; the reply after.
     * Hashing while the nodes wrote counts here, not in the evaluation.
     * Its CPU time is its wall time (one thread, which seldom waits):
     * reading the thread's CPU clock is a syscall, three a row. */
    rec->hash_ms = rec->hash_cpu_ms = (fg_clock_mono() - t0) * 1000 + w->ms;
    const char *status = rec->done ? "done" : "failed";
    if (fg_batch_record_write(c->out_root, rec, &why)) {
        fprintf(stderr, "facegraph batch: %s\n", why);
        free(why);
        status = "failed";
    }
    rec->hash_ms = rec->hash_cpu_ms = (fg_clock_mono() - t0) * 1000 + w->ms;
    send_reply("%ld %s %.3f %.3f %.3f %.3f %.3f %s\n", job->idx, status, rec->build_ms, rec->eval_ms, rec->cpu_ms,
               rec->hash_ms, rec->hash_cpu_ms, rec->reason ? rec->reason : "-");
}

/* ---- the worker's rows ------------------------------------------------- */

/* Build, evaluate and finish one row.  0, or -1 when interrupted (no
 * record: the row is redone). */
static int worker_row(batch_ctx *c, fg_runtime *rt, long idx) {
    fg_batch_row *row = &c->m.rows[idx];
    double t0 = fg_clock_mono();
    finish_job job = {.idx = idx};
    fg_batch_record *rec = &job.rec;
    rec->id = fg_strdup(row->id);
    rec->row = row->index + 1;
    rec->started = fg_clock_wall();
    rec->worker = (long)getpid();
    fg_batch_row_plan rp;
    int built = fg_batch_row_build(&c->t, c->r, &c->m, row, c->out_root, &rp);
    rec->build_ms = (fg_clock_mono() - t0) * 1000;
    if (built) {
        rec->key = fg_batch_row_key(&c->t, &c->m, row);
        rec->reason = fg_strdup("invalid");
    } else {
        rec->key = rp.key;
        rec->seed = rp.seed;
        worker_log wl = {row->id, c->o.quiet};
        fg_runtime_set_log(rt, worker_on_log, &wl);
        fg_runtime_set_log_level(rt, FG_LOG_WARN);
        fg_diags d = {0};
        fg_runtime_set_output_hook(rt, fg_batch_hash_written, &job.written);
        double e0 = fg_clock_mono(), c0 = cpu_s();
        int rc = fg_runtime_evaluate(rt, rp.plan, &d);
        rec->eval_ms = (fg_clock_mono() - e0) * 1000 - job.written.ms;
        rec->cpu_ms = (cpu_s() - c0) * 1000 - job.written.ms;
        fg_runtime_set_output_hook(rt, NULL, NULL);
        if (fg_cancel_requested) {
            fg_diags_free(&d);
            fg_batch_row_plan_free(&rp);
            fg_batch_record_free(rec);
            fg_batch_written_clear(&job.written);
            return -1;
        }
        if (rc) {
            rec->reason = fg_strdup("runtime");
            fg_batch_row_fail(&c->m, row, cell_of_node(c, row, failed_node(rt)), "%s",
                              d.count ? d.items[0].msg : "the graph failed");
        } else {
            /* Every output is in place: the runtime renamed each one as
             * its node finished. */
            job.out_dir = rp.out_dir;
            rp.out_dir = NULL;
            size_t n;
            const char *const *used = fg_runtime_shared_files(rt, &n);
            for (size_t i = 0; i < n && job.out_dir; i++)
                if (fg_shared_used_add(&job.shared, used[i])) {
                    free(job.out_dir); /* cannot say what it used: failed, not done */
                    job.out_dir = NULL;
                    rec->reason = fg_strdup("runtime");
                    fg_batch_row_fail(&c->m, row, NULL, "out of memory");
                }
        }
        fg_diags_free(&d);
        fg_batch_row_plan_free(&rp);
    }
    if (!job.out_dir) rec->error = fg_strdup(row->error);
    rec->overhead_ms = (fg_clock_mono() - t0) * 1000 - rec->build_ms - rec->eval_ms - job.written.ms;
    /* Outputs in place, no record yet: a worker lost from here on leaves a
     * row to run again, not a crashed one.  The second reply says how it
     * ended. */
    send_reply("%ld evaluated %.3f\n", idx, rec->overhead_ms);
    finish_row(c, &job);
    fg_batch_record_free(&job.rec);
    free(job.out_dir);
    fg_shared_used_clear(&job.shared);
    fg_batch_written_clear(&job.written);
    return 0;
}

/* Rows by index on stdin.  Two replies a row on RESULT_FD: "INDEX
 * evaluated OVERHEAD_MS" once its graph has run, then "INDEX STATUS
 * BUILD_MS EVAL_MS CPU_MS HASH_MS HASH_CPU_MS REASON" once its record is
 * written.  The next row may already be waiting on stdin: it is read
 * only then. */
static int worker_main(batch_ctx *c) {
    fg_host_install_sigint();
    fg_runtime *rt = NULL;
    if (open_runtime(c, &rt)) {
        fg_runtime_free(rt);
        return FG_EXIT_RUNTIME;
    }
    char line[64];
    while (fgets(line, sizeof line, stdin)) {
        long idx;
        line[strcspn(line, "\n")] = 0;
        if (parse_long(line, 0, (long)c->m.count - 1, &idx) || worker_row(c, rt, idx)) break;
    }
    fg_runtime_free(rt);
    return fg_cancel_requested ? 128 + SIGINT : FG_EXIT_OK;
}

/* ---- the parent: workers ----------------------------------------------- */

typedef struct worker {
    pid_t pid;
    int to_fd;     /* its stdin                          */
    int from_fd;   /* its replies, or -1                 */
    char got[512]; /* what it said past the last whole line */
    size_t got_len;
    long row;       /* the row it evaluates, or -1        */
    long finishing; /* the row it hashes and records, or -1 */
    long ahead;     /* the row it takes next (sent, not started), or -1 */
    double cpu_s;   /* CPU of the processes this slot has run, children too */
} worker;

static volatile sig_atomic_t stop_signal;
static void on_stop(int sig) { stop_signal = sig; }

/* The same command line with --worker: the worker loads what the parent
 * loaded, in a fresh process (no threads inherited from plugins), on the
 * CPUs cpus (NULL: wherever the system puts it). */
static int spawn_worker(int argc, char **argv, const cpu_set_t *cpus, worker *w) {
    int to[2], from[2];
    if (pipe2(to, O_CLOEXEC)) return -1;
    if (pipe2(from, O_CLOEXEC)) {
        close(to[0]);
        close(to[1]);
        return -1;
    }
    pid_t pid = fork();
    if (pid < 0) {
        close(to[0]), close(to[1]), close(from[0]), close(from[1]);
        return -1;
    }
    if (pid == 0) {
        /* Dies with the parent, removing its temporary files. */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() == 1) _exit(1);
        if (cpus) (void)sched_setaffinity(0, sizeof *cpus, cpus); /* best effort: else only slower */
        dup2(to[0], 0);
        dup2(from[1], RESULT_FD);
        dup2(2, 1); /* stdout is the parent's summary */
        /* One thread per worker: the pool is the parallelism, and the
         * bytes do not depend on a thread count. */
        setenv("OPENBLAS_NUM_THREADS", "1", 0);
        setenv("OMP_NUM_THREADS", "1", 0);
        char **args = calloc((size_t)argc + 3, sizeof *args);
        if (!args) _exit(127);
        args[0] = "facegraph";
        args[1] = "batch";
        args[2] = "--worker";
        for (int i = 1; i < argc; i++) args[i + 2] = argv[i];
        execv("/proc/self/exe", args);
        fprintf(stderr, "facegraph batch: cannot start a worker: %s\n", strerror(errno));
        _exit(127);
    }
    close(to[0]);
    close(from[1]);
    w->pid = pid;
    w->to_fd = to[1];
    w->from_fd = from[0];
    w->got_len = 0;
    w->row = w->finishing = w->ahead = -1;
    return 0;
}

static void close_worker(worker *w, int *status) {
    if (w->to_fd >= 0) close(w->to_fd);
    if (w->from_fd >= 0) close(w->from_fd);
    w->to_fd = w->from_fd = -1;
    struct rusage ru;
    pid_t got;
    while ((got = wait4(w->pid, status, 0, &ru)) < 0 && errno == EINTR) {}
    if (got == w->pid)
        w->cpu_s += ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
    w->pid = 0;
}

/* 0 when the worker has the row; -1 when it is gone (its reply pipe then
 * says so, and the row goes to the next worker).  A busy worker gets it
 * as the row it takes next, waiting in its pipe. */
static int give_row(worker *w, long row) {
    char line[32];
    int n = snprintf(line, sizeof line, "%ld\n", row);
    if (write(w->to_fd, line, (size_t)n) != n) return -1;
    if (w->row < 0 && w->finishing < 0) w->row = row;
    else w->ahead = row;
    return 0;
}

/* ---- the parent: bookkeeping ------------------------------------------ */

enum { ROW_OTHER_SHARD, ROW_QUEUED, ROW_SKIPPED, ROW_DONE, ROW_FAILED };

typedef struct batch_tally {
    size_t selected, done, skipped, failed;
    size_t invalid, runtime, crashed;
    double build_ms, eval_ms, overhead_ms, cpu_ms, hash_ms, hash_cpu_ms, validate_ms, resume_ms;
    double workers_cpu_s, busiest_worker_cpu_s; /* what the pool's processes used */
    char worker_cpus[8][64];                    /* the first workers' CPUs ("0-3,8"); "" unbound */
    int *state;                                 /* per row */
    char **reason;                              /* per row: failed */
    double *row_ms;                             /* per row: eval   */
} batch_tally;

typedef struct progress {
    int tty, shown;
    double start, last;
    size_t total, finished;
} progress;

static void progress_erase(progress *p) {
    if (!p->shown) return;
    fputs("\r\033[K", stderr);
    p->shown = 0;
}

static void progress_draw(progress *p, const batch_tally *t, int force) {
    if (!p->tty) return;
    double now = fg_clock_mono();
    if (!force && now - p->last < 0.1) return;
    p->last = now;
    int w = 30, fill = p->total ? (int)(30.0 * (double)p->finished / (double)p->total + 0.5) : 30;
    double el = now - p->start, rate = el > 0 ? (double)p->finished / el : 0;
    char eta[32] = "--";
    if (rate > 0) {
        long s = (long)((double)(p->total - p->finished) / rate + 0.5);
        snprintf(eta, sizeof eta, "%ldm%02lds", s / 60, s % 60);
    }
    fprintf(stderr, "\r\033[Kbatch [%.*s%*s] %zu/%zu rows  %.2f rows/s  ETA %s", fill, "##############################",
            w - fill, "", p->finished, p->total, rate, eta);
    if (t->failed) fprintf(stderr, "  %zu failed", t->failed);
    fflush(stderr);
    p->shown = 1;
}

static void count_failure(batch_tally *t, size_t row, const char *reason) {
    t->failed++;
    if (strcmp(reason, "invalid") == 0) t->invalid++;
    else if (strcmp(reason, "crashed") == 0) t->crashed++;
    else t->runtime++;
    t->state[row] = ROW_FAILED;
    free(t->reason[row]);
    t->reason[row] = fg_strdup(reason);
}

/* A row failed: say so above the bar. */
static void print_failure(progress *p, const char *msg) {
    progress_erase(p);
    fprintf(stderr, "%s\n", msg);
}

/* The record of a row whose worker died with it (running it, or a second
 * time while finishing it). */
static void record_crash(batch_ctx *c, batch_tally *t, progress *p, size_t row, int status, const char *doing) {
    fg_batch_row *r = &c->m.rows[row];
    char sig[64];
    if (WIFSIGNALED(status)) snprintf(sig, sizeof sig, "crashed with %s", fg_signal_name(WTERMSIG(status)));
    else snprintf(sig, sizeof sig, "exited with status %d", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    fg_batch_row_fail(&c->m, r, NULL, "the worker %s the row %s (the other rows go on)", doing, sig);
    fg_batch_record rec = {.id = r->id,
                           .row = row + 1,
                           .reason = "crashed",
                           .error = r->error,
                           .key = fg_batch_row_key(&c->t, &c->m, r),
                           .started = fg_clock_wall(),
                           .finished = fg_clock_wall()};
    char *why = NULL;
    if (fg_batch_record_write(c->out_root, &rec, &why)) print_failure(p, why);
    free(why);
    /* Its temporary files: their process is gone now. */
    char *dir = fg_strfmt("%s/%s", c->out_root, r->id);
    if (dir) fg_files_sweep_stale(dir, STALE_SWEEP_DEPTH);
    free(dir);
    count_failure(t, row, "crashed");
    print_failure(p, r->error);
}

enum { REPLY_BAD, REPLY_EVALUATED, REPLY_FINAL };

/* A worker's reply: tally it, print a failure.  *idx gets its row. */
static int take_reply(batch_ctx *c, batch_tally *t, progress *p, const char *line, long *idx) {
    char status[16], reason[32];
    double build_ms, eval_ms, cpu_ms, hash_ms, hash_cpu_ms, overhead_ms;
    if (sscanf(line, "%ld %15s", idx, status) != 2 || *idx < 0 || (size_t)*idx >= c->m.count) return REPLY_BAD;
    if (strcmp(status, "evaluated") == 0) {
        if (sscanf(line, "%*d %*s %lf", &overhead_ms) != 1) return REPLY_BAD;
        t->overhead_ms += overhead_ms;
        return REPLY_EVALUATED;
    }
    if (sscanf(line, "%*d %*s %lf %lf %lf %lf %lf %31s", &build_ms, &eval_ms, &cpu_ms, &hash_ms, &hash_cpu_ms,
               reason) != 6)
        return REPLY_BAD;
    t->build_ms += build_ms;
    t->eval_ms += eval_ms;
    t->cpu_ms += cpu_ms;
    t->hash_ms += hash_ms;
    t->hash_cpu_ms += hash_cpu_ms;
    t->row_ms[*idx] = eval_ms;
    p->finished++;
    if (strcmp(status, "done") == 0) {
        t->done++;
        t->state[*idx] = ROW_DONE;
        return REPLY_FINAL;
    }
    count_failure(t, (size_t)*idx, reason);
    /* The worker's message is in its record: keep it for the summary. */
    fg_batch_row *row = &c->m.rows[*idx];
    fg_batch_record rec;
    if (!row->error && fg_batch_record_read(c->out_root, row->id, &rec) == 0) {
        row->error = rec.error;
        rec.error = NULL;
        fg_batch_record_free(&rec);
    }
    if (!row->error)
        fg_batch_row_fail(&c->m, row, NULL, "failed (its record %s/%s.json is unreadable)", FG_BATCH_RECORDS_DIR,
                          row->id);
    print_failure(p, row->error);
    return REPLY_FINAL;
}

/* The workers and the rows still to give them. */
typedef struct pool {
    batch_ctx *c;
    batch_tally *t;
    progress *p;
    int argc;
    char **argv;
    const long *queue;
    size_t queued, next;
    long *again; /* rows lost with a worker while being finished: run again */
    size_t again_count;
    unsigned char *lost; /* per row: how often that happened */
    worker *ws;
    size_t nw;
    cpu_set_t *cpus; /* per worker slot, or NULL: not bound (worker_cpus) */
    size_t busy;     /* rows given whose final reply is still to come */
    int released;    /* the first row has run: every worker takes rows */
} pool;

static int pool_has_rows(const pool *pl) { return pl->again_count > 0 || pl->next < pl->queued; }

static size_t pool_rows_left(const pool *pl) { return pl->again_count + (pl->queued - pl->next); }

/* Give worker w a row: an idle one the row to run, a busy one (ahead) the
 * row to take next.  Until the first row has run on a node cache never
 * used, only one worker has one: what that row makes once for every row
 * (the default database, the head in the node cache) is then there for
 * the others, instead of each making its own at the same time. */
static void feed(pool *pl, worker *w, int ahead) {
    if (!w->pid || !pool_has_rows(pl) || (!pl->released && pl->busy > 0)) return;
    int idle = w->row < 0 && w->finishing < 0 && w->ahead < 0;
    /* The next row waits in a busy worker's pipe, so it starts as soon as
     * the worker has sent its record, not a round trip through this
     * process later.  Not near the end, where it could wait behind a row
     * while another worker has none.  It runs after the worker's row, so
     * a worker that dies is still blamed for one row only. */
    if (!idle && (!ahead || w->ahead >= 0 || pool_rows_left(pl) < pl->nw)) return;
    long row = pl->again_count ? pl->again[pl->again_count - 1] : pl->queue[pl->next];
    if (give_row(w, row)) return; /* gone: its reply pipe says so */
    if (pl->again_count) pl->again_count--;
    else pl->next++;
    pl->busy++;
}

/* The idle workers first, then a row ahead for the busy ones. */
static void feed_all(pool *pl) {
    for (size_t i = 0; i < pl->nw; i++) feed(pl, &pl->ws[i], 0);
    for (size_t i = 0; pl->released && i < pl->nw; i++) feed(pl, &pl->ws[i], 1);
}

/* 0, or -1 (said). */
static int pool_spawn(pool *pl, worker *w) {
    if (spawn_worker(pl->argc, pl->argv, pl->cpus ? &pl->cpus[w - pl->ws] : NULL, w) == 0) return 0;
    fprintf(stderr, "facegraph batch: cannot start a worker: %s\n", strerror(errno));
    return -1;
}

/* A worker is gone.  The row it ran is recorded as crashed; a row it was
 * finishing (evaluated, outputs in place, no record yet) runs again, on
 * another worker; only if that one dies finishing it too is it recorded
 * as crashed.  The row it had ahead never started: it goes back. */
static void worker_died(pool *pl, worker *w) {
    int status = 0;
    long row = w->row, finishing = w->finishing, ahead = w->ahead;
    close_worker(w, &status);
    pl->released = 1;
    if (stop_signal) return;
    if (row >= 0) {
        record_crash(pl->c, pl->t, pl->p, (size_t)row, status, "running");
        pl->p->finished++;
        pl->busy--;
    }
    if (finishing >= 0) {
        pl->busy--;
        if (pl->lost[finishing]++ == 0) pl->again[pl->again_count++] = finishing;
        else {
            record_crash(pl->c, pl->t, pl->p, (size_t)finishing, status, "finishing");
            pl->p->finished++;
        }
    }
    if (ahead >= 0) {
        pl->busy--;
        pl->again[pl->again_count++] = ahead;
    }
}

static void take_line(pool *pl, worker *w, const char *line) {
    long idx;
    switch (take_reply(pl->c, pl->t, pl->p, line, &idx)) {
    case REPLY_EVALUATED:
        if (w->row == idx) w->finishing = idx, w->row = -1;
        pl->released = 1;
        break;
    case REPLY_FINAL:
        if (w->finishing == idx) w->finishing = -1;
        else if (w->row == idx) w->row = -1; /* cannot happen: evaluated comes first */
        pl->busy--;
        /* The worker now reads the row it had ahead. */
        if (w->row < 0 && w->finishing < 0) w->row = w->ahead, w->ahead = -1;
        break;
    default: break;
    }
}

/* What worker w said (every whole line: a row's two replies can come in
 * one read), or its end. */
static void worker_said(pool *pl, worker *w) {
    ssize_t n = read(w->from_fd, w->got + w->got_len, sizeof w->got - 1 - w->got_len);
    if (n < 0 && errno == EINTR) return;
    if (n <= 0) {
        worker_died(pl, w);
        return;
    }
    w->got_len += (size_t)n;
    w->got[w->got_len] = 0;
    char *line = w->got, *nl;
    while ((nl = strchr(line, '\n'))) {
        *nl = 0;
        take_line(pl, w, line);
        line = nl + 1;
    }
    w->got_len -= (size_t)(line - w->got);
    memmove(w->got, line, w->got_len);
    if (w->got_len == sizeof w->got - 1) w->got_len = 0; /* no line is that long: not one of ours */
}

/* The CPUs of each of nw worker slots, an equal share of those the batch
 * may use (malloc'ed); NULL when there is one worker, or fewer CPUs than
 * workers.  A worker and the espeak-ng process answering its line wake
 * each other; left to the system, a woken worker was often queued behind
 * the other worker's synthesis while a CPU idled (--jobs 2 on 2 cores:
 * 50-180 ms idle in a 0.6 s batch, 30-40 ms bound; the idle time was
 * what made the batch's time vary). */
static cpu_set_t *worker_cpus(size_t nw) {
    cpu_set_t all;
    if (nw < 2 || sched_getaffinity(0, sizeof all, &all) != 0) return NULL;
    size_t n = (size_t)CPU_COUNT(&all);
    cpu_set_t *sets = n >= nw ? calloc(nw, sizeof *sets) : NULL;
    for (size_t cpu = 0, k = 0; sets && cpu < CPU_SETSIZE && k < n; cpu++)
        if (CPU_ISSET(cpu, &all)) CPU_SET(cpu, &sets[k++ * nw / n]);
    return sets;
}

/* The CPUs of set as a list: "0-3,8". */
static void cpu_list(const cpu_set_t *set, char *buf, size_t size) {
    size_t at = 0;
    buf[0] = 0;
    for (int cpu = 0; cpu < CPU_SETSIZE && at < size; cpu++) {
        if (!CPU_ISSET(cpu, set)) continue;
        int last = cpu;
        while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, set)) last++;
        int n = last > cpu ? snprintf(buf + at, size - at, "%s%d-%d", at ? "," : "", cpu, last)
                           : snprintf(buf + at, size - at, "%s%d", at ? "," : "", cpu);
        if (n < 0) break;
        at += (size_t)n;
        cpu = last;
    }
}

/* Run the queued rows on up to `jobs` workers.  0, or -1 when no worker
 * could be started. */
static int run_pool(batch_ctx *c, int argc, char **argv, const long *queue, size_t queued, batch_tally *t,
                    progress *p) {
    pool pl = {.c = c, .t = t, .p = p, .argc = argc, .argv = argv, .queue = queue, .queued = queued};
    pl.nw = (size_t)c->o.jobs < queued ? (size_t)c->o.jobs : queued;
    pl.ws = calloc(pl.nw ? pl.nw : 1, sizeof *pl.ws);
    pl.again = calloc(queued ? queued : 1, sizeof *pl.again);
    pl.lost = calloc(c->m.count ? c->m.count : 1, 1);
    struct pollfd *pf = calloc(pl.nw ? pl.nw : 1, sizeof *pf);
    int rc = !pl.ws || !pl.again || !pl.lost || !pf ? -1 : 0;
    pl.cpus = c->o.no_bind ? NULL : worker_cpus(pl.nw);
    for (size_t i = 0; pl.cpus && i < pl.nw && i < sizeof t->worker_cpus / sizeof t->worker_cpus[0]; i++)
        cpu_list(&pl.cpus[i], t->worker_cpus[i], sizeof t->worker_cpus[i]);
    /* A used cache most likely holds what the first row would make: then
     * holding the others back would only serialise their warming up. */
    char *cache = c->o.no_cache ? NULL : c->o.cache_dir ? fg_strdup(c->o.cache_dir) : fg_node_cache_default_dir();
    pl.released = cache && fg_node_cache_dir_used(cache);
    free(cache);
    /* Every worker starts at once: loading the plugins and the template
     * overlaps the first row even while the others wait for it. */
    for (size_t i = 0; !rc && i < pl.nw; i++) rc = pool_spawn(&pl, &pl.ws[i]);
    if (!rc) feed_all(&pl);
    while (!rc && (pl.busy > 0 || pool_has_rows(&pl)) && !stop_signal) {
        for (size_t i = 0; i < pl.nw; i++) pf[i] = (struct pollfd){pl.ws[i].pid ? pl.ws[i].from_fd : -1, POLLIN, 0};
        int n = poll(pf, pl.nw, p->tty ? 100 : -1);
        progress_draw(p, t, 0);
        if (n < 0 && errno == EINTR) continue;
        for (size_t i = 0; n > 0 && i < pl.nw; i++) {
            if (!(pf[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            worker_said(&pl, &pl.ws[i]);
            progress_draw(p, t, 1);
        }
        /* A dead worker is replaced while rows are left that it can take
         * now (every death then costs a row: a worker that cannot start
         * does not start again and again). */
        for (size_t i = 0; !rc && pl.released && i < pl.nw; i++)
            if (!pl.ws[i].pid && pool_has_rows(&pl) && !stop_signal) rc = pool_spawn(&pl, &pl.ws[i]);
        if (!rc) feed_all(&pl);
    }
    /* Every worker told to end before any is waited for: they tear down
     * at once, not one after another while the batch waits. */
    for (size_t i = 0; pl.ws && i < pl.nw; i++) {
        if (pl.ws[i].pid && stop_signal) kill(pl.ws[i].pid, SIGTERM);
        if (pl.ws[i].pid && pl.ws[i].to_fd >= 0) close(pl.ws[i].to_fd);
        if (pl.ws[i].pid) pl.ws[i].to_fd = -1;
    }
    for (size_t i = 0; pl.ws && i < pl.nw; i++) {
        if (pl.ws[i].pid) {
            int status;
            close_worker(&pl.ws[i], &status);
        }
        /* On free cores the pool takes about as long as its busiest
         * worker's CPU: how a loaded machine's figures can be read. */
        t->workers_cpu_s += pl.ws[i].cpu_s;
        if (pl.ws[i].cpu_s > t->busiest_worker_cpu_s) t->busiest_worker_cpu_s = pl.ws[i].cpu_s;
    }
    free(pl.ws);
    free(pl.cpus);
    free(pl.again);
    free(pl.lost);
    free(pf);
    return rc;
}

/* ---- the parent: summary ------------------------------------------------ */

static cJSON *summary_json(const batch_ctx *c, const batch_tally *t, long k, long n, double wall) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "manifest", c->m.path);
    cJSON_AddStringToObject(o, "template", c->t.path);
    cJSON_AddStringToObject(o, "out", c->out_root);
    cJSON *sh = cJSON_AddObjectToObject(o, "shard");
    cJSON_AddNumberToObject(sh, "index", (double)k);
    cJSON_AddNumberToObject(sh, "count", (double)n);
    cJSON_AddNumberToObject(o, "rows", (double)c->m.count);
    cJSON_AddNumberToObject(o, "selected", (double)t->selected);
    cJSON_AddNumberToObject(o, "done", (double)t->done);
    cJSON_AddNumberToObject(o, "skipped", (double)t->skipped);
    cJSON_AddNumberToObject(o, "failed", (double)t->failed);
    cJSON *rs = cJSON_AddObjectToObject(o, "failed_by_reason");
    cJSON_AddNumberToObject(rs, "invalid", (double)t->invalid);
    cJSON_AddNumberToObject(rs, "runtime", (double)t->runtime);
    cJSON_AddNumberToObject(rs, "crashed", (double)t->crashed);
    cJSON_AddBoolToObject(o, "interrupted", stop_signal != 0);
    cJSON_AddNumberToObject(o, "jobs", (double)c->o.jobs);
    cJSON *wc = cJSON_AddArrayToObject(o, "worker_cpus"); /* empty: not bound */
    for (size_t i = 0; i < sizeof t->worker_cpus / sizeof t->worker_cpus[0] && t->worker_cpus[i][0]; i++)
        cJSON_AddItemToArray(wc, cJSON_CreateString(t->worker_cpus[i]));
    cJSON_AddNumberToObject(o, "seconds", wall);
    cJSON_AddNumberToObject(o, "rows_per_second", wall > 0 ? (double)t->done / wall : 0);
    cJSON *ms = cJSON_AddObjectToObject(o, "ms");
    cJSON_AddNumberToObject(ms, "validate", t->validate_ms);
    cJSON_AddNumberToObject(ms, "resume_check", t->resume_ms);
    cJSON_AddNumberToObject(ms, "rows_build", t->build_ms);
    cJSON_AddNumberToObject(ms, "rows_eval", t->eval_ms);
    cJSON_AddNumberToObject(ms, "rows_overhead", t->overhead_ms);
    cJSON_AddNumberToObject(ms, "rows_eval_cpu", t->cpu_ms);
    cJSON_AddNumberToObject(ms, "rows_hash", t->hash_ms);
    cJSON_AddNumberToObject(ms, "rows_hash_cpu", t->hash_cpu_ms);
    cJSON_AddNumberToObject(ms, "workers_cpu", t->workers_cpu_s * 1000);
    cJSON_AddNumberToObject(ms, "busiest_worker_cpu", t->busiest_worker_cpu_s * 1000);
    cJSON *fails = cJSON_AddArrayToObject(o, "failures");
    for (size_t i = 0; i < c->m.count; i++) {
        if (t->state[i] != ROW_FAILED) continue;
        cJSON *f = cJSON_CreateObject();
        if (c->m.rows[i].id) cJSON_AddStringToObject(f, "id", c->m.rows[i].id);
        cJSON_AddNumberToObject(f, "row", (double)i + 1);
        cJSON_AddStringToObject(f, "reason", t->reason[i] ? t->reason[i] : "runtime");
        if (c->m.rows[i].error) cJSON_AddStringToObject(f, "error", c->m.rows[i].error);
        cJSON_AddItemToArray(fails, f);
    }
    if (c->o.report) {
        static const char *const names[] = {"other shard", "not run", "skipped", "done", "failed"};
        cJSON *rows = cJSON_AddArrayToObject(o, "row_report");
        for (size_t i = 0; i < c->m.count; i++) {
            if (t->state[i] == ROW_OTHER_SHARD) continue;
            cJSON *f = cJSON_CreateObject();
            cJSON_AddStringToObject(f, "id", c->m.rows[i].id ? c->m.rows[i].id : "");
            cJSON_AddNumberToObject(f, "row", (double)i + 1);
            cJSON_AddStringToObject(f, "status", names[t->state[i]]);
            cJSON_AddNumberToObject(f, "eval_ms", t->row_ms[i]);
            cJSON_AddItemToArray(rows, f);
        }
    }
    return o;
}

static void print_report(const batch_ctx *c, const batch_tally *t) {
    static const char *const names[] = {"-", "not run", "skipped", "done", "FAILED"};
    fprintf(stderr, "%-6s %-32s %-8s %10s  %s\n", "row", "id", "status", "ms", "reason");
    for (size_t i = 0; i < c->m.count; i++) {
        if (t->state[i] == ROW_OTHER_SHARD) continue;
        fprintf(stderr, "%-6zu %-32.32s %-8s %10.1f  %s\n", i + 1, c->m.rows[i].id ? c->m.rows[i].id : "?",
                names[t->state[i]], t->row_ms[i], t->reason[i] ? t->reason[i] : "");
    }
}

/* ---- the parent ------------------------------------------------------ */

/* A finished row whose record and files are intact: not run again (and
 * not validated again: its key covers what it was validated with). */
static int row_intact(const batch_ctx *c, const fg_batch_row *row, double *eval_ms) {
    if (row->error) return 0; /* an unsafe or duplicate id: the record is not its own */
    fg_batch_record rec;
    int intact = fg_batch_record_read(c->out_root, row->id, &rec) == 0 &&
                 fg_batch_record_intact(&rec, c->out_root, fg_batch_row_key(&c->t, &c->m, row));
    if (intact) *eval_ms = rec.eval_ms;
    fg_batch_record_free(&rec);
    return intact;
}

/* An invalid row: said, counted, and recorded under its id if it owns it. */
static void fail_invalid(batch_ctx *c, batch_tally *t, progress *p, size_t i) {
    fg_batch_row *row = &c->m.rows[i];
    count_failure(t, i, "invalid");
    print_failure(p, row->error);
    if (!row->id_taken) return; /* no record under an unsafe or another row's id */
    fg_batch_record rec = {.id = row->id,
                           .row = i + 1,
                           .reason = "invalid",
                           .error = row->error,
                           .key = fg_batch_row_key(&c->t, &c->m, row),
                           .started = fg_clock_wall(),
                           .finished = fg_clock_wall()};
    char *why = NULL;
    if (fg_batch_record_write(c->out_root, &rec, &why)) print_failure(p, why);
    free(why);
}

/* Skip the shard's intact rows, check every other one before any runs,
 * queue the ones that pass. */
static size_t plan_rows(batch_ctx *c, batch_tally *t, long k, long n, long *queue, progress *p) {
    size_t queued = 0;
    double v0 = fg_clock_mono();
    for (size_t i = 0; i < c->m.count; i++) {
        if ((long)(i % (size_t)n) != k) continue;
        t->selected++;
        if (row_intact(c, &c->m.rows[i], &t->row_ms[i])) {
            t->state[i] = ROW_SKIPPED;
            t->skipped++;
        } else {
            t->state[i] = ROW_QUEUED;
        }
    }
    double v1 = fg_clock_mono();
    t->resume_ms = (v1 - v0) * 1000;
    /* The cheap checks only: the plan (the plugins' checks, such as a
     * recording's decoding) is built once, by the worker running the row,
     * which records a row failing there as invalid too. */
    for (size_t i = 0; i < c->m.count; i++) {
        if (t->state[i] != ROW_QUEUED) continue;
        if (fg_batch_row_check(&c->t, c->r, &c->m, &c->m.rows[i], c->out_root) == 0) queue[queued++] = (long)i;
        else fail_invalid(c, t, p, i);
    }
    t->validate_ms = (fg_clock_mono() - v1) * 1000;
    return queued;
}

static int parent_main(batch_ctx *c, int argc, char **argv) {
    long k, n;
    if (resolve_shard(&c->o, &k, &n)) return FG_EXIT_INVALID;
    if (c->o.jobs < 0) c->o.jobs = default_jobs();
    if (fg_mkdirs(c->out_root)) {
        fprintf(stderr, "facegraph batch: cannot create %s: %s\n", c->out_root, strerror(errno));
        return FG_EXIT_INVALID;
    }
    double t0 = fg_clock_mono();
    /* What killed batches left half-written: their processes are gone. */
    fg_files_sweep_stale(c->out_root, STALE_SWEEP_DEPTH);
    batch_tally t = {0};
    t.state = calloc(c->m.count, sizeof *t.state);
    t.reason = calloc(c->m.count, sizeof *t.reason);
    t.row_ms = calloc(c->m.count, sizeof *t.row_ms);
    long *queue = calloc(c->m.count, sizeof *queue);
    if (!t.state || !t.reason || !t.row_ms || !queue) {
        free(t.state), free(t.reason), free(t.row_ms), free(queue);
        return FG_EXIT_RUNTIME;
    }
    progress p = {.tty = !c->o.quiet && isatty(2), .start = fg_clock_mono()};
    size_t queued = plan_rows(c, &t, k, n, queue, &p);
    p.total = queued;
    p.start = fg_clock_mono();
    struct sigaction sa = {.sa_handler = on_stop};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL); /* the terminal closed */
    signal(SIGPIPE, SIG_IGN);     /* a dead worker's pipe is noticed on its reply */
    int pool = queued ? run_pool(c, argc, argv, queue, queued, &t, &p) : 0;
    progress_erase(&p);
    double wall = fg_clock_mono() - t0;
    if (c->o.report) print_report(c, &t);
    if (!c->o.quiet) {
        fprintf(stderr, "facegraph batch: %zu rows (shard %ld/%ld): %zu done, %zu skipped, %zu failed", t.selected, k,
                n, t.done, t.skipped, t.failed);
        if (t.failed) fprintf(stderr, " (%zu invalid, %zu at run time, %zu crashed)", t.invalid, t.runtime, t.crashed);
        fprintf(stderr, ", %.1f s%s\n", wall, stop_signal ? ", interrupted" : "");
    }
    cJSON *sum = summary_json(c, &t, k, n, wall);
    char *text = sum ? cJSON_Print(sum) : NULL;
    if (text) puts(text);
    cJSON_free(text);
    cJSON_Delete(sum);
    int code = stop_signal                             ? 128 + stop_signal
               : pool                                  ? FG_EXIT_RUNTIME
               : t.selected && t.invalid == t.selected ? FG_EXIT_INVALID
               : t.failed                              ? FG_EXIT_RUNTIME
                                                       : FG_EXIT_OK;
    for (size_t i = 0; i < c->m.count; i++) free(t.reason[i]);
    free(t.state), free(t.reason), free(t.row_ms), free(queue);
    return code;
}

int fg_batch_main(int argc, char **argv) {
    batch_ctx c;
    memset(&c, 0, sizeof c);
    int parsed = parse_args(argc, argv, &c.o);
    if (parsed) return parsed > 0 ? FG_EXIT_OK : FG_EXIT_INVALID;
    /* A worker hashes every row: libgcrypt is loaded before any thread or
     * child starts.  The parent hashes only the files of a resumed batch
     * whose stamps changed since their record, and loads it then: loading
     * costs about 1 ms, with one core idle until the workers start. */
    const char *no_hash = c.o.worker ? fg_batch_hash_load() : NULL;
    if (no_hash) {
        fprintf(stderr, "facegraph batch: %s\n", no_hash);
        return FG_EXIT_RUNTIME;
    }
    int code = ctx_load(&c);
    if (code == 0) code = c.o.worker ? worker_main(&c) : parent_main(&c, argc, argv);
    ctx_free(&c);
    return code;
}
