/* bench_runtime — what the framework itself costs, against baselines
 * measured in the same run (medians of several runs).
 *
 *   1. Runner start + load + validate of seven_stages.json (the seven
 *      pipeline stages — TTS, viseme spline, sampler, intensity curve, mixer,
 *      deformer, renderer — plus the default head that feeds them a mesh):
 *      the wall time of the `facegraph validate` process, exec to exit.
 *      Baseline: `facegraph --version` (exec and dynamic linking only).
 *      Target: < 20 ms.  Also with the plugin index removed before each
 *      run (a cold start: every plugin file is opened and indexed), and a
 *      breakdown of one start in this process: registry scan, reading the
 *      graph, each plugin's dlopen, each node's ports()/validate().
 *   2. The runtime's cost per node: the same plan evaluated by the runtime
 *      with caching off (cache cleared before each evaluation) and by a
 *      direct-call chain that dlopens each plugin itself and calls the
 *      stages' create / process / destroy in topological order with the
 *      same params, inputs and host services.  The difference is what the
 *      runtime adds: scheduling, cache keys, output checks, the report.
 *      Target: overhead < 2 % of the direct chain.
 *
 *   3. The same comparison on a long chain of cheap real stages (speech,
 *      sampler, then --chain N intensity curves): the runtime's absolute
 *      cost per node, in microseconds.
 *
 * usage: bench_runtime [--runs N] [--tiny] [--chain N] [--graph FILE] [--runner PATH]
 *   --tiny  a one-word sentence, the coarsest head, one rendered frame, a
 *           chain of 20 (checks that it works; the figures mean little).
 *   --chain N  length of the cheap chain (default 200; 0 skips it). */
#define _XOPEN_SOURCE 700 /* nftw */
#define _DEFAULT_SOURCE   /* wait4 */
#include "fg_buffer.h"
#include "fg_error.h"
#include "fg_graph.h"
#include "fg_host.h"
#include "fg_registry.h"
#include "fg_runtime.h"
#include "fg_validate_timer.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "../bench_stats.h"

extern char **environ;

#ifndef FG_BENCH_GRAPH
#define FG_BENCH_GRAPH "seven_stages.json"
#endif

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

/* CPU time of this thread: what the runtime itself spends shows here,
 * while other processes on a busy machine do not. */
static double cpu_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

static double minimum(const double *v, int n) {
    double m = v[0];
    for (int i = 1; i < n; i++) m = v[i] < m ? v[i] : m;
    return m;
}

/* ---- 1. process time of the runner --------------------------------- */

/* Run argv with stdout/stderr to /dev/null.  Wall ms, and the child's CPU
 * ms (user + sys) in *cpu; -1 if it did not exit with `want`. */
static double time_process(char *const *argv, int want, double *cpu) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    double t0 = now_ms();
    pid_t pid;
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc) return -1;
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0) return -1;
    double t = now_ms() - t0;
    *cpu = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3;
    return WIFEXITED(st) && WEXITSTATUS(st) == want ? t : -1;
}

typedef struct timed_cmd {
    const char *what;
    char *const *argv;
    double *wall, *cpu;
    int cold; /* remove the plugin index before each run */
} timed_cmd;

#define NCMD 4

static int bench_validate(const char *runner, const char *graph, const char *out, int runs) {
    char empty[PATH_MAX];
    snprintf(empty, sizeof empty, "%s/empty.json", out);
    FILE *f = fopen(empty, "w");
    if (!f || fputs("{\"facegraph\": 1, \"nodes\": {}}\n", f) < 0 || fclose(f)) return 1;
    char *vargv[] = {(char *)runner, "validate", (char *)graph, "--out", (char *)out, "--quiet", NULL};
    char *eargv[] = {(char *)runner, "validate", empty, "--out", (char *)out, "--quiet", NULL};
    char *bargv[] = {(char *)runner, "--version", NULL};
    timed_cmd c[NCMD] = {{"facegraph --version (exec, dynamic linking)", bargv, NULL, NULL, 0},
                         {"validate of an empty graph (+ scanning the plugins)", eargv, NULL, NULL, 0},
                         {"validate of the seven-stage graph", vargv, NULL, NULL, 0},
                         {"the same, plugin index removed first (cold)", vargv, NULL, NULL, 1}};
    char *index = fg_registry_index_path();
    if (!index) return 1;
    double cpu;
    for (int k = 0; k < NCMD; k++) {
        c[k].wall = calloc((size_t)runs, sizeof(double));
        c[k].cpu = calloc((size_t)runs, sizeof(double));
        if (!c[k].wall || !c[k].cpu) {
            free(index);
            return 1;
        }
        if (time_process(c[k].argv, 0, &cpu) < 0) { /* warm the page cache; checks the graph is valid */
            fprintf(stderr, "bench_runtime: %s %s %s failed (run it by hand to see why)\n", runner, c[k].argv[1],
                    c[k].argv[2] ? c[k].argv[2] : "");
            free(index);
            return 1;
        }
    }
    for (int i = 0; i < runs; i++)
        for (int k = 0; k < NCMD; k++) {
            if (c[k].cold) remove(index);
            if ((c[k].wall[i] = time_process(c[k].argv, 0, &c[k].cpu[i])) < 0) {
                fprintf(stderr, "bench_runtime: a runner process failed\n");
                free(index);
                return 1;
            }
        }
    double w[NCMD], u[NCMD];
    for (int k = 0; k < NCMD; k++) {
        w[k] = bench_median(c[k].wall, runs);
        u[k] = bench_median(c[k].cpu, runs);
        printf("validate: %-52s median %7.2f ms wall, %7.2f ms cpu (%d runs)\n", c[k].what, w[k], u[k], runs);
        free(c[k].wall);
        free(c[k].cpu);
    }
    printf("validate: start + load + validate of %s: %.2f ms wall (target < 20 ms: %s), %.2f ms cpu; "
           "ratio to --version %.2f; scanning the plugins %.2f ms cpu, the graph itself (its plugins, validation) %.2f "
           "ms cpu\n",
           graph, w[2], w[2] < 20 ? "PASS" : "FAIL", u[2], w[2] / w[0], u[1] - u[0], u[2] - u[1]);
    printf("validate: cold plugin index (%s removed): %.2f ms wall, %.2f ms cpu; warm %.2f ms wall\n", index, w[3],
           u[3], w[2]);
    free(index);
    remove(empty);
    return 0;
}

/* ---- 1b. where a start's time goes (in this process) ---------------- */

typedef struct node_time {
    char id[32], type[40];
    double ms;
} node_time;

typedef struct node_times {
    node_time t[64];
    int n;
} node_times;

static void on_validate(void *user, const char *id, const char *type, double ms) {
    node_times *nt = user;
    if (nt->n >= 64) return;
    node_time *t = &nt->t[nt->n++];
    snprintf(t->id, sizeof t->id, "%s", id);
    snprintf(t->type, sizeof t->type, "%s", type);
    t->ms = ms;
}

/* The same steps as `facegraph validate`, timed one by one: the registry's
 * scan with the index the runs above left, reading the graph, then its
 * validation split into the dlopen of each plugin it uses, each node's own
 * ports()/validate() (first call) and what remains, the framework's part.
 * Must run before anything else in this process loads a plugin. */
static int bench_breakdown(const char *graph, const char *out) {
    fg_diags d = {0};
    node_times nt = {.n = 0};
    fg_registry *r = fg_registry_new();
    if (!r) return 1;
    fg_registry_keep_loaded(r); /* the overhead part loads them all again */
    double t0 = now_ms();
    fg_registry_scan_default(r);
    double t1 = now_ms();
    fg_registry_stats st;
    fg_registry_get_stats(r, &st);
    fg_graph *g = fg_graph_load_file(graph, &d);
    double t2 = now_ms();
    fg_plan_opts po = {.out_dir = out};
    fg_plan_set_validate_timer(on_validate, &nt);
    fg_plan *p = g ? fg_plan_build(g, r, &po, &d) : NULL;
    fg_plan_set_validate_timer(NULL, NULL);
    double t3 = now_ms();
    int code = p ? 0 : 1;
    if (p) {
        printf("breakdown: registry scan %.2f ms (%zu plugin files: %zu described by the index, %zu opened)\n", t1 - t0,
               st.files, st.from_index, st.opened);
        printf("breakdown: reading the graph (JSON, positions) %.2f ms\n", t2 - t1);
        double dl = 0, nodes = 0;
        for (size_t i = 0; i < fg_registry_plugin_count(r); i++) {
            const fg_plugin *pl = fg_registry_plugin(r, i);
            const char *base = strrchr(pl->file, '/');
            printf("breakdown:   dlopen %-24s %7.2f ms\n", base ? base + 1 : pl->file, pl->open_ms);
            dl += pl->open_ms;
        }
        for (int i = 0; i < nt.n; i++) {
            printf("breakdown:   node %-10s %-26s ports() + validate() %7.2f ms\n", nt.t[i].id, nt.t[i].type,
                   nt.t[i].ms);
            nodes += nt.t[i].ms;
        }
        printf("breakdown: validating the graph %.2f ms = dlopen of %zu plugins %.2f + the nodes' own checks %.2f + "
               "the framework %.2f\n",
               t3 - t2, fg_registry_plugin_count(r), dl, nodes, t3 - t2 - dl - nodes);
        printf("breakdown: in this process %.2f ms in all (a runner adds exec, its own linking and exit: "
               "see --version above)\n",
               t3 - t0);
    }
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    fg_plan_free(p);
    fg_graph_free(g);
    fg_registry_free(r);
    return code;
}

/* ---- 2. runtime vs direct calls ------------------------------------ */

typedef struct direct_node {
    void *handle;             /* our own dlopen of the plugin file */
    const fg_node_desc *desc; /* found in its entry by id and major */
    fg_buffer **out;          /* outputs of the current run */
    double ms;                /* create + process + destroy, last run */
} direct_node;

static const fg_node_desc *find_desc(const fg_plugin_entry *e, const fg_node_desc *want) {
    for (size_t i = 0; i < e->node_count; i++)
        if (strcmp(e->nodes[i]->id, want->id) == 0 && e->nodes[i]->version_major == want->version_major)
            return e->nodes[i];
    return NULL;
}

static int direct_setup(const fg_plan *p, direct_node *dn) {
    for (size_t n = 0; n < p->node_count; n++) {
        const fg_node_type *t = p->nodes[n].type;
        dn[n].handle = dlopen(t->plugin->file, RTLD_NOW | RTLD_LOCAL);
        const fg_plugin_entry *e = dn[n].handle ? dlsym(dn[n].handle, FG_PLUGIN_ENTRY_SYMBOL) : NULL;
        dn[n].desc = e ? find_desc(e, t->desc) : NULL;
        dn[n].out = calloc(p->nodes[n].output_count + 1, sizeof *dn[n].out);
        if (!dn[n].desc || !dn[n].out) {
            fprintf(stderr, "bench_runtime: cannot find %s in %s\n", t->full_id, t->plugin->file);
            return -1;
        }
    }
    return 0;
}

static void direct_free_outputs(const fg_plan *p, direct_node *dn) {
    for (size_t n = 0; n < p->node_count; n++)
        for (size_t o = 0; o < p->nodes[n].output_count; o++) {
            fg_buffer_free(dn[n].out[o]);
            dn[n].out[o] = NULL;
        }
}

/* The chain a program would write by hand: each stage's create, process
 * and destroy in order, outputs handed straight to the next stage. */
static int direct_run(const fg_plan *p, direct_node *dn) {
    const fg_buffer *inputs[64];
    for (size_t k = 0; k < p->node_count; k++) {
        size_t n = p->order[k];
        const fg_plan_node *pn = &p->nodes[n];
        const fg_node_desc *d = dn[n].desc;
        if (pn->input_count > 64) return -1;
        for (size_t i = 0; i < pn->input_count; i++)
            inputs[i] = pn->src_node[i] < 0 ? NULL : dn[pn->src_node[i]].out[pn->src_port[i]];
        double t0 = now_ms();
        fg_host_ctx h;
        fg_host_init(&h, pn->id, pn->type->full_id, pn->type->plugin, p->seed);
        h.out_dir = p->out_dir;
        h.log_level = FG_LOG_WARN;
        void *inst = NULL;
        fg_host_begin_call(&h);
        int rc = d->create ? d->create(&pn->params, &inst, &h.host) : FG_OK;
        fg_host_end_call(&h, rc == FG_OK, NULL, 0);
        if (rc == FG_OK) {
            fg_host_begin_call(&h);
            rc = d->process(inst, &pn->params, inputs, dn[n].out, &h.host);
            fg_host_end_call(&h, rc == FG_OK, dn[n].out, rc == FG_OK ? pn->output_count : 0);
            if (d->destroy) d->destroy(inst, &h.host);
        }
        if (rc != FG_OK) {
            fprintf(stderr, "bench_runtime: direct call of %s failed: %s\n", pn->id, h.error ? h.error : "?");
            memset(dn[n].out, 0, pn->output_count * sizeof *dn[n].out); /* freed by end_call */
            fg_host_cleanup(&h);
            return -1;
        }
        fg_host_cleanup(&h);
        dn[n].ms = now_ms() - t0;
    }
    return 0;
}

static int runtime_run(fg_runtime *rt, const fg_plan *p) {
    fg_diags d = {0};
    int rc = fg_runtime_evaluate(rt, p, &d);
    if (rc || fg_runtime_report(rt)->ran != p->node_count) {
        fprintf(stderr, "bench_runtime: runtime evaluation failed\n");
        fg_diags_print(&d, stderr);
        rc = -1;
    }
    fg_diags_free(&d);
    return rc;
}

/* The outputs of both ways are the same size, node by node. */
static int same_outputs(const fg_plan *p, const fg_runtime *rt, const direct_node *dn) {
    for (size_t n = 0; n < p->node_count; n++)
        for (size_t o = 0; o < p->nodes[n].output_count; o++) {
            const fg_buffer *a = fg_runtime_output(rt, p->nodes[n].id, p->nodes[n].outputs[o].id);
            if (!a || !dn[n].out[o] || fg_buffer_bytes(a) != fg_buffer_bytes(dn[n].out[o])) {
                fprintf(stderr, "bench_runtime: %s.%s differs between the runtime and the direct chain\n",
                        p->nodes[n].id, p->nodes[n].outputs[o].id);
                return 0;
            }
        }
    return 1;
}

/* A long chain of cheap real stages: speech -> sampler -> N intensity
 * curves, each scaling the previous one's motion.  Each curve does a few
 * tens of microseconds of work, so the runtime's own cost per node shows
 * up clearly against it. */
static char *chain_graph(int n, int tiny) {
    size_t cap = 512 + (size_t)n * 160;
    char *t = malloc(cap);
    if (!t) return NULL;
    int k = snprintf(t, cap,
                     "{\"facegraph\": 1, \"nodes\": {"
                     "\"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"%s\"}},"
                     "\"c0\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"}}",
                     tiny ? "Hi." : "Well, I really did not expect to see you here.");
    for (int i = 1; i <= n; i++)
        k += snprintf(t + k, cap - (size_t)k,
                      ", \"c%d\": {\"type\": \"fg.intensity.curve/1\", \"inputs\": {\"motion\": \"c%d.motion\"}, "
                      "\"params\": {\"curve\": {\"generator\": \"ease_in_out\", \"from\": 0.5, \"to\": 1}}}",
                      i, i - 1);
    snprintf(t + k, cap - (size_t)k, "}}");
    return t;
}

static int bench_overhead(const char *graph, const char *out, int runs, int tiny, int chain) {
    int code = 1;
    fg_diags d = {0};
    fg_registry *r = fg_registry_new();
    fg_graph *g = NULL;
    fg_plan *p = NULL;
    fg_runtime *rt = fg_runtime_new();
    direct_node *dn = NULL;
    double *td = calloc((size_t)runs, sizeof *td), *tr = calloc((size_t)runs, sizeof *tr);
    double *diff = calloc((size_t)runs, sizeof *diff);
    double *cd = calloc((size_t)runs, sizeof *cd), *cr = calloc((size_t)runs, sizeof *cr);
    double *cdiff = calloc((size_t)runs, sizeof *cdiff);
    double *nd = NULL, *nr = NULL; /* per node and run: direct, runtime */
    if (!r || !rt || !td || !tr || !diff || !cd || !cr || !cdiff) goto done;
    double t0 = now_ms();
    fg_registry_load_default(r);
    double t1 = now_ms();
    char *text = chain ? chain_graph(chain, tiny) : NULL;
    if (chain && !text) goto done;
    g = chain ? fg_graph_load_text("chain", NULL, text, strlen(text), &d) : fg_graph_load_file(graph, &d);
    free(text);
    if (!g) goto done;
    double t2 = now_ms();
    if (tiny && !chain) {
        static const char *const sets[] = {"speech.text=Hi.", "head.detail=1", "frames.frames=0"};
        for (size_t i = 0; i < sizeof sets / sizeof *sets; i++) fg_graph_apply_set(g, r, sets[i], &d);
        if (d.count) goto done;
    }
    fg_plan_opts po = {.out_dir = out};
    p = fg_plan_build(g, r, &po, &d);
    if (!p) goto done;
    double t3 = now_ms();
    printf("in-process (once): loading the plugins %.2f ms, reading the graph %.2f ms, validating it %.2f ms\n",
           t1 - t0, t2 - t1, t3 - t2);
    /* Which validate callbacks cost: build the plan again, per node type. */
    for (size_t n = 0; n < p->node_count && n < 10; n++) {
        const fg_node_desc *nd0 = p->nodes[n].type->desc;
        if (!nd0->validate) continue;
        fg_host_ctx h;
        fg_host_init(&h, p->nodes[n].id, p->nodes[n].type->full_id, p->nodes[n].type->plugin, p->seed);
        h.log_level = FG_LOG_WARN;
        double v0 = now_ms();
        fg_host_begin_call(&h);
        nd0->validate(&p->nodes[n].params, &h.host);
        fg_host_end_call(&h, 1, NULL, 0);
        printf("in-process: %-10s %-26s validate() %.2f ms\n", p->nodes[n].id, p->nodes[n].type->full_id,
               now_ms() - v0);
        fg_host_cleanup(&h);
    }
    fg_runtime_set_log_level(rt, FG_LOG_WARN);
    dn = calloc(p->node_count, sizeof *dn);
    if (!dn || direct_setup(p, dn)) goto done;
    nd = calloc(p->node_count * (size_t)runs, sizeof *nd);
    nr = calloc(p->node_count * (size_t)runs, sizeof *nr);
    if (!nd || !nr) goto done;

    /* Warm-up (page cache, the expression database, the head) and a check
     * that both ways do the same work. */
    if (runtime_run(rt, p) || direct_run(p, dn)) goto done;
    if (!same_outputs(p, rt, dn)) goto done;
    direct_free_outputs(p, dn);
    fg_runtime_clear_cache(rt);

    for (int i = 0; i < runs; i++) {
        /* Alternate which goes first so drift on a shared machine hits both. */
        for (int half = 0; half < 2; half++) {
            double t0 = now_ms(), c0 = cpu_ms();
            if ((half ^ (i & 1)) == 0) {
                if (direct_run(p, dn)) goto done;
                td[i] = now_ms() - t0;
                cd[i] = cpu_ms() - c0;
                for (size_t n = 0; n < p->node_count; n++) nd[n * (size_t)runs + (size_t)i] = dn[n].ms;
                direct_free_outputs(p, dn);
            } else {
                if (runtime_run(rt, p)) goto done;
                tr[i] = now_ms() - t0;
                cr[i] = cpu_ms() - c0;
                const fg_run_report *rep = fg_runtime_report(rt);
                for (size_t k = 0; k < rep->count; k++)
                    nr[(size_t)fg_plan_find(p, rep->nodes[k].id) * (size_t)runs + (size_t)i] = rep->nodes[k].ms;
                fg_runtime_clear_cache(rt); /* caching off (and freed untimed, as the chain's outputs) */
            }
        }
        diff[i] = tr[i] - td[i];
        cdiff[i] = cr[i] - cd[i];
    }
    size_t nodes = p->node_count;
    /* Noise on a shared machine only adds time: the fastest runs are a
     * second, steadier estimate. */
    double nd_min = minimum(td, runs), nr_min = minimum(tr, runs), cd_min = minimum(cd, runs),
           cr_min = minimum(cr, runs);
    double md = bench_median(td, runs), mr = bench_median(tr, runs), mdiff = bench_median(diff, runs);
    double mcd = bench_median(cd, runs), mcr = bench_median(cr, runs), mcdiff = bench_median(cdiff, runs);
    printf("overhead: %s%zu nodes (%s), caching off, %d runs\n", chain ? "chain: " : "", nodes,
           chain  ? "speech, sampler, then intensity curves"
           : tiny ? "tiny sizes"
                  : "full sizes",
           runs);
    printf("overhead: %-10s %-26s %12s %12s\n", "node", "type", "direct ms", "runtime ms");
    for (size_t n = 0; n < nodes && n < 10; n++)
        printf("overhead: %-10s %-26s %12.3f %12.3f\n", p->nodes[n].id, p->nodes[n].type->full_id,
               bench_median(nd + n * (size_t)runs, runs), bench_median(nr + n * (size_t)runs, runs));
    printf("overhead: wall: direct-call chain median %.2f ms; runtime median %.2f ms; ratio %.4f; "
           "runtime - direct (median of paired runs) %.3f ms = %.2f %%, %.1f us per node\n",
           md, mr, mr / md, mdiff, 100 * mdiff / md, 1e3 * mdiff / (double)nodes);
    printf("overhead: cpu (this thread): direct-call chain median %.2f ms; runtime median %.2f ms; ratio %.4f; "
           "runtime - direct (median of paired runs) %.3f ms = %.2f %%, %.1f us per node\n",
           mcd, mcr, mcr / mcd, mcdiff, 100 * mcdiff / mcd, 1e3 * mcdiff / (double)nodes);
    printf("overhead: fastest runs: wall direct %.2f ms, runtime %.2f ms (%+.2f %%); cpu direct %.2f ms, runtime "
           "%.2f ms (%+.2f %%)\n",
           nd_min, nr_min, 100 * (nr_min - nd_min) / nd_min, cd_min, cr_min, 100 * (cr_min - cd_min) / cd_min);
    if (!chain)
        printf("overhead: target < 2 %%: wall %s, cpu %s\n", 100 * mdiff / md < 2 ? "PASS" : "FAIL",
               100 * mcdiff / mcd < 2 ? "PASS" : "FAIL");
    code = 0;
done:
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    if (dn && p) {
        direct_free_outputs(p, dn);
        for (size_t n = 0; n < p->node_count; n++) {
            free(dn[n].out);
            if (dn[n].handle) dlclose(dn[n].handle);
        }
    }
    free(dn);
    fg_runtime_free(rt);
    fg_plan_free(p);
    fg_graph_free(g);
    fg_registry_free(r);
    free(td);
    free(tr);
    free(diff);
    free(cd);
    free(cr);
    free(cdiff);
    free(nd);
    free(nr);
    return code;
}

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

int main(int argc, char **argv) {
    int runs = 11, tiny = 0, chain = 200;
    const char *graph = FG_BENCH_GRAPH, *runner = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--tiny") == 0) tiny = 1;
        else if (strcmp(argv[i], "--chain") == 0 && i + 1 < argc) chain = atoi(argv[++i]);
        else if (strcmp(argv[i], "--graph") == 0 && i + 1 < argc) graph = argv[++i];
        else if (strcmp(argv[i], "--runner") == 0 && i + 1 < argc) runner = argv[++i];
        else {
            fprintf(stderr, "usage: bench_runtime [--runs N] [--tiny] [--chain N] [--graph FILE] [--runner PATH]\n");
            return 2;
        }
    }
    if (runs < 1 || runs > 10000) {
        fprintf(stderr, "bench_runtime: --runs must be in [1, 10000]\n");
        return 2;
    }
    char runner_buf[PATH_MAX + 16];
    if (!runner && !(runner = bench_runner_beside_self(runner_buf, sizeof runner_buf))) return 1;
    char out[] = "/tmp/fg_bench_runtime.XXXXXX";
    if (!mkdtemp(out)) {
        perror("bench_runtime: mkdtemp");
        return 1;
    }
    int rc = bench_validate(runner, graph, out, runs);
    if (!rc) rc = bench_breakdown(graph, out);
    if (!rc) rc = bench_overhead(graph, out, runs, tiny, 0);
    if (!rc && chain > 0) rc = bench_overhead(graph, out, runs, tiny, tiny ? 20 : chain);
    if (nftw(out, remove_entry, 16, FTW_DEPTH | FTW_PHYS)) /* what the renderer wrote */
        fprintf(stderr, "bench_runtime: could not remove %s\n", out);
    return rc;
}
