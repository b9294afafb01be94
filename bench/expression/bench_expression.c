/* Expression benchmark (issue targets at the paper's scale, 7 emotions x
 * 539 sentences, on a 2-core machine):
 *   1. `db simulate` + `db build` of the session: under 2 minutes;
 *   2. the sampler opening the database and synthesizing 10 s of one
 *      emotion: under 20 ms (median of several runs), by phase: open,
 *      read, index, search, output;
 *   3. the sampler's candidate search: the indexed search against a plain
 *      exhaustive scan in the same run (medians, ratio; outputs identical);
 *   4. the validate() probe (bench_plugin_load times the plugin files'
 *      dlopen: this program links the simulation's libraries).
 * Each evaluation in 2 and 4 runs in a fresh process (this program
 * re-executed), as the node does in `facegraph run`: a warm process would
 * reuse memory it has already faulted in, and on this kind of machine
 * first-touch page faults are a large part of the cost.  Wall and CPU time
 * are both printed.
 * Usage: bench_expression [--sentences N] [--runs R] [--work DIR] [--db FILE]
 * (--db reuses an existing built database and skips step 1). */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_sampler.h"
#include "../bench_stats.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/* CPU seconds of this process and its finished children (the TTS runs in
 * child processes): on a shared machine the wall time alone says little. */
static double cpu_s(void) {
    struct rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    getrusage(RUSAGE_CHILDREN, &b);
    return a.ru_utime.tv_sec + a.ru_stime.tv_sec + b.ru_utime.tv_sec + b.ru_stime.tv_sec +
           (a.ru_utime.tv_usec + a.ru_stime.tv_usec + b.ru_utime.tv_usec + b.ru_stime.tv_usec) / 1e6;
}

/* Phases of one sampler evaluation (ms). */
enum { PH_OPEN, PH_READ, PH_INDEX, PH_SEARCH, PH_OUTPUT, PH_COUNT };
static double cpu_ms(void) {
    struct timespec ts;
    /* This thread only: the BLAS the program links may keep threads. */
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}
static const char *const phase_names[PH_COUNT] = {"open (schema, meta, model)", "read (one sampler row)",
                                                  "index (stored order, checked)", "search + cross-fade",
                                                  "output (shapes, weights)"};

/* The sampler node's work without the host: open read-only, read the
 * emotion's model and sampler row, index (from the stored order, or by
 * sorting when `sort`), synthesize `frames`, and expand the coefficients
 * into marker space as a consumer of the motion would. */
static int sample_once(const char *path, int emotion, int search, int sort, size_t frames, uint64_t seed, float *out,
                       size_t *candidates, double ph[PH_COUNT], char *err, size_t err_len) {
    double t0 = now_ms();
    fg_edb *db;
    int rc = fg_edb_open(path, 1, &db, err, err_len);
    if (rc) return rc;
    fg_edb_model mdl;
    fg_edb_sampler sx;
    fg_sampler_take *st = NULL;
    fg_sampler *s = NULL;
    fg_sampler_patch *pl = NULL;
    float *pos = NULL;
    size_t np;
    char fps[32];
    memset(&mdl, 0, sizeof mdl);
    memset(&sx, 0, sizeof sx);
    if ((rc = fg_edb_get_meta(db, "fps", fps, sizeof fps, err, err_len)) ||
        (rc = fg_edb_get_model(db, emotion, &mdl, err, err_len)))
        goto done;
    double t1 = now_ms();
    if ((rc = fg_edb_get_sampler(db, emotion, &sx, err, err_len))) goto done;
    fg_edb_close(db);
    db = NULL;
    double t2 = now_ms();
    st = calloc(sx.take_count + 1, sizeof *st);
    if (!st) {
        rc = FG_ENOMEM;
        goto done;
    }
    for (size_t i = 0, off = 0; i < sx.take_count; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
        st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
    fg_sampler_opts o = {FG_SAMPLER_DEFAULT_PATCH,
                         FG_SAMPLER_DEFAULT_BOUNDARY,
                         0.1,
                         seed,
                         search,
                         (size_t)lround(FG_SAMPLER_RECENT_SECONDS * atof(fps))};
    rc = sort ? fg_sampler_create(st, sx.take_count, FG_EDB_PCA_DIMS, &o, &s, err, err_len)
              : fg_sampler_create_ordered(st, sx.take_count, FG_EDB_PCA_DIMS, &o, sx.order, sx.candidates, &s, err,
                                          err_len);
    if (rc) goto done;
    *candidates = fg_sampler_candidates(s);
    double t3 = now_ms();
    if ((rc = fg_sampler_run(s, frames, out, &pl, &np, err, err_len))) goto done;
    double t4 = now_ms();
    /* What the node hands on: the basis and mean as shapes, the
     * coefficients (and the mean's weight 1) as weights. */
    size_t D = mdl.dims, J = FG_EDB_PCA_DIMS + 1;
    pos = malloc((J * D + frames * J) * sizeof *pos);
    if (!pos) {
        rc = FG_ENOMEM;
        goto done;
    }
    memcpy(pos, mdl.basis, FG_EDB_PCA_DIMS * D * sizeof *pos);
    memcpy(pos + FG_EDB_PCA_DIMS * D, mdl.mean, D * sizeof *pos);
    float *wts = pos + J * D;
    for (size_t f = 0; f < frames; f++) {
        memcpy(wts + f * J, out + f * FG_EDB_PCA_DIMS, FG_EDB_PCA_DIMS * sizeof *wts);
        wts[f * J + FG_EDB_PCA_DIMS] = 1.0f;
    }
    double t5 = now_ms();
    double v[PH_COUNT] = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4};
    memcpy(ph, v, sizeof v);
done:
    free(pos);
    free(pl);
    fg_sampler_destroy(s);
    free(st);
    fg_edb_sampler_free(&sx);
    fg_edb_model_free(&mdl);
    fg_edb_close(db);
    return rc;
}

/* One evaluation in a fresh child; the child sends its phases, CPU time,
 * candidate count and output back through a pipe. */
typedef struct child_result {
    double ph[PH_COUNT], wall, cpu;
    size_t candidates;
    int rc;
} child_result;
static int sample_fresh(const char *path, int search, int sort, size_t frames, uint64_t seed, float *out,
                        child_result *res) {
    int fd[2];
    if (pipe(fd)) return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        /* A new program image: nothing inherited from this process's heap. */
        close(fd[0]);
        char a[6][32];
        snprintf(a[0], sizeof a[0], "%d", search);
        snprintf(a[1], sizeof a[1], "%d", sort);
        snprintf(a[2], sizeof a[2], "%zu", frames);
        snprintf(a[3], sizeof a[3], "%llu", (unsigned long long)seed);
        snprintf(a[4], sizeof a[4], "%d", fd[1]);
        execl("/proc/self/exe", "bench_expression", "--child-sample", path, a[0], a[1], a[2], a[3], a[4], (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    size_t want = sizeof *res, got = 0;
    char *dst = (char *)res;
    int rc = 0;
    for (int part = 0; part < 2 && !rc; part++) {
        got = 0;
        while (got < want) {
            ssize_t k = read(fd[0], dst + got, want - got);
            if (k <= 0) {
                rc = -1;
                break;
            }
            got += (size_t)k;
        }
        dst = (char *)out;
        want = frames * FG_EDB_PCA_DIMS * sizeof *out;
    }
    close(fd[0]);
    int st;
    waitpid(pid, &st, 0);
    return rc ? rc : res->rc;
}

/* The child's side of sample_fresh (argv after --child-sample). */
static int child_sample(char **a) {
    const char *path = a[0];
    int search = atoi(a[1]), sort = atoi(a[2]), fd = atoi(a[5]);
    size_t frames = (size_t)atol(a[3]);
    uint64_t seed = (uint64_t)strtoull(a[4], NULL, 10);
    float *out = malloc(frames * FG_EDB_PCA_DIMS * sizeof *out);
    child_result r;
    memset(&r, 0, sizeof r);
    char err[FG_EMSG_LEN] = "";
    double w0 = now_ms(), c0 = cpu_ms();
    r.rc =
        out ? sample_once(path, 1, search, sort, frames, seed, out, &r.candidates, r.ph, err, sizeof err) : FG_ENOMEM;
    r.wall = now_ms() - w0;
    r.cpu = cpu_ms() - c0;
    if (r.rc) fprintf(stderr, "sampler: %s\n", err);
    int ok =
        write(fd, &r, sizeof r) == (ssize_t)sizeof r && out &&
        write(fd, out, frames * FG_EDB_PCA_DIMS * sizeof *out) == (ssize_t)(frames * FG_EDB_PCA_DIMS * sizeof *out);
    return ok ? 0 : 1;
}

/* What the validate probe and the loader cost (timed in fresh processes). */
typedef struct probe_arg {
    const char *path;
} probe_arg;
static int do_probe(const probe_arg *a) {
    unsigned m, s;
    char err[FG_EMSG_LEN] = "";
    return fg_edb_probe(a->path, &m, &s, err, sizeof err);
}

/* Median wall and CPU time of the validate probe in fresh processes. */
static void time_fresh(size_t runs, const probe_arg *a, double *wall, double *cpu) {
    double *w = malloc(runs * sizeof *w), *c = malloc(runs * sizeof *c);
    size_t n = 0;
    for (size_t r = 0; w && c && r < runs; r++) {
        int fd[2];
        if (pipe(fd)) break;
        fflush(stdout);
        pid_t pid = fork();
        if (pid < 0) {
            close(fd[0]);
            close(fd[1]);
            break;
        }
        if (pid == 0) {
            close(fd[0]);
            char f[32];
            snprintf(f, sizeof f, "%d", fd[1]);
            execl("/proc/self/exe", "bench_expression", "--child-time", "probe", a->path, f, (char *)NULL);
            _exit(127);
        }
        close(fd[1]);
        double v[2];
        if (read(fd[0], v, sizeof v) == (ssize_t)sizeof v) {
            w[n] = v[0];
            c[n] = v[1];
            n++;
        }
        close(fd[0]);
        waitpid(pid, NULL, 0);
    }
    *wall = n ? bench_median(w, n) : -1;
    *cpu = n ? bench_median(c, n) : -1;
    free(w);
    free(c);
}
/* The child's side of time_fresh (argv after --child-time). */
static int child_time(char **a) {
    probe_arg pa = {a[1]};
    int fd = atoi(a[2]);
    double v[2], w0 = now_ms(), c0 = cpu_ms();
    int rc = strcmp(a[0], "probe") == 0 ? do_probe(&pa) : -1;
    v[0] = now_ms() - w0;
    v[1] = cpu_ms() - c0;
    return !rc && write(fd, v, sizeof v) == (ssize_t)sizeof v ? 0 : 1;
}

int main(int argc, char **argv) {
    /* Children inherit it: no idle BLAS threads beside the one timed. */
    setenv("OPENBLAS_NUM_THREADS", "1", 0);
    if (argc == 8 && strcmp(argv[1], "--child-sample") == 0) return child_sample(argv + 2);
    if (argc == 5 && strcmp(argv[1], "--child-time") == 0) return child_time(argv + 2);
    size_t sentences = 539, runs = 7;
    const char *work = "/tmp", *dbarg = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--sentences") == 0 && i + 1 < argc) sentences = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--work") == 0 && i + 1 < argc) work = argv[++i];
        else if (strcmp(argv[i], "--db") == 0 && i + 1 < argc) dbarg = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--sentences N] [--runs R] [--work DIR] [--db FILE]\n", argv[0]);
            return 2;
        }
    }
    if (sentences < 1 || runs < 1) {
        fprintf(stderr, "bench_expression: N and R must be positive\n");
        return 2;
    }
    char path[1024];
    char err[FG_EMSG_LEN] = "";
    if (dbarg) {
        snprintf(path, sizeof path, "%s", dbarg);
    } else {
        snprintf(path, sizeof path, "%s/bench-expression-%ld.db", work, (long)getpid());
        remove(path);
        fg_esim_opts o;
        fg_esim_defaults(&o);
        o.sentences = sentences;
        double t0 = now_ms(), c0 = cpu_s();
        if (fg_esim_run(path, &o, err, sizeof err)) {
            fprintf(stderr, "simulate: %s\n", err);
            return 1;
        }
        double t1 = now_ms(), c1 = cpu_s();
        fg_ebuild_report rep;
        if (fg_ebuild_run(path, NULL, &rep, err, sizeof err)) {
            fprintf(stderr, "build: %s\n", err);
            remove(path);
            return 1;
        }
        double t2 = now_ms(), c2 = cpu_s();
        printf("session: 7 emotions x %zu sentences (%zu frames of happy)\n", sentences, rep.frames[1]);
        printf("db simulate          %9.1f s wall %9.1f s CPU\n", (t1 - t0) / 1e3, c1 - c0);
        printf("db build             %9.1f s wall %9.1f s CPU\n", (t2 - t1) / 1e3, c2 - c1);
        printf("simulate + build     %9.1f s wall %9.1f s CPU   (target at 539 sentences: < 120 s wall)\n",
               (t2 - t0) / 1e3, c2 - c0);
        printf("PCA variance (5 PCs):");
        for (int e = 1; e < FG_EMOTION_COUNT; e++) printf(" %s %.1f %%", fg_emotion_names[e], 100 * rep.covered[e]);
        printf("\n");
    }
    /* 10 s of happy at the database's 100 fps. */
    const size_t frames = 1001;
    float *a = malloc(frames * FG_EDB_PCA_DIMS * sizeof *a), *b = malloc(frames * FG_EDB_PCA_DIMS * sizeof *b);
    double *ti = malloc(runs * sizeof *ti), *te = malloc(runs * sizeof *te), *ts = malloc(runs * sizeof *ts);
    double *phr = malloc(runs * PH_COUNT * sizeof *phr), *col = malloc(runs * sizeof *col);
    double *ci = malloc(runs * sizeof *ci), *ce = malloc(runs * sizeof *ce), *cs = malloc(runs * sizeof *cs);
    if (!a || !b || !ti || !te || !ts || !phr || !col || !ci || !ce || !cs) return 1;
    size_t cand = 0;
    int identical = 1;
    child_result ri, re, rs;
    /* One warm-up (page cache), then alternate so load drifts hit all three. */
    if (sample_fresh(path, FG_SEARCH_INDEXED, 0, frames, 1, a, &ri)) {
        fprintf(stderr, "sampler: the evaluation failed\n");
        return 1;
    }
    for (size_t r = 0; r < runs; r++) {
        if (sample_fresh(path, FG_SEARCH_INDEXED, 0, frames, 100 + r, a, &ri) ||
            sample_fresh(path, FG_SEARCH_EXHAUSTIVE, 0, frames, 100 + r, b, &re))
            return 1;
        identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        if (sample_fresh(path, FG_SEARCH_INDEXED, 1, frames, 100 + r, b, &rs)) return 1;
        identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        ti[r] = ri.wall;
        ci[r] = ri.cpu;
        te[r] = re.wall;
        ce[r] = re.cpu;
        ts[r] = rs.wall;
        cs[r] = rs.cpu;
        memcpy(phr + r * PH_COUNT, ri.ph, sizeof ri.ph);
        cand = ri.candidates;
    }
    double mi = bench_median(ti, runs), me = bench_median(te, runs), ms = bench_median(ts, runs);
    double mci = bench_median(ci, runs), mce = bench_median(ce, runs), mcs = bench_median(cs, runs);
    printf("sampler: open + 10 s of happy, %zu candidate patches, median of %zu fresh processes\n", cand, runs);
    for (int k = 0; k < PH_COUNT; k++) {
        for (size_t r = 0; r < runs; r++) col[r] = phr[r * PH_COUNT + k];
        printf("  %-30s %8.2f ms\n", phase_names[k], bench_median(col, runs));
    }
    printf("  indexed search, total          %8.2f ms wall %8.2f ms CPU   (target: < 20 ms)\n", mi, mci);
    printf("  same, index sorted at open     %8.2f ms wall %8.2f ms CPU   (no stored order)\n", ms, mcs);
    printf("  exhaustive search, total       %8.2f ms wall %8.2f ms CPU\n", me, mce);
    printf("  ratio exhaustive/indexed %.1fx wall, %.1fx CPU, outputs %s\n", me / mi, mce / mci,
           identical ? "identical" : "DIFFER");
    {
        probe_arg pa = {path};
        double w, c;
        time_fresh(runs, &pa, &w, &c);
        printf("validate probe (open read-only, schema, built, emotions): %.2f ms wall %.2f ms CPU\n", w, c);
    }
    /* The candidate search alone: both samplers built once from the same
     * sequences, then only fg_sampler_run timed. */
    {
        fg_edb *db;
        fg_edb_sampler sx;
        char fps[32];
        if (fg_edb_open(path, 1, &db, err, sizeof err) ||
            fg_edb_get_meta(db, "fps", fps, sizeof fps, err, sizeof err) ||
            fg_edb_get_sampler(db, 1, &sx, err, sizeof err)) {
            fprintf(stderr, "sampler: %s\n", err);
            return 1;
        }
        fg_edb_close(db);
        size_t nct = sx.take_count;
        fg_sampler_take *st = calloc(nct + 1, sizeof *st);
        for (size_t i = 0, off = 0; st && i < nct; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
            st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
        fg_sampler *si, *se;
        fg_sampler_opts oi = {FG_SAMPLER_DEFAULT_PATCH,
                              FG_SAMPLER_DEFAULT_BOUNDARY,
                              0.1,
                              1,
                              FG_SEARCH_INDEXED,
                              (size_t)lround(FG_SAMPLER_RECENT_SECONDS * atof(fps))},
                        oe = oi;
        oe.search = FG_SEARCH_EXHAUSTIVE;
        if (!st || fg_sampler_create(st, nct, FG_EDB_PCA_DIMS, &oi, &si, err, sizeof err) ||
            fg_sampler_create(st, nct, FG_EDB_PCA_DIMS, &oe, &se, err, sizeof err)) {
            fprintf(stderr, "sampler: %s\n", err);
            return 1;
        }
        size_t np, fallbacks = 0, patches = 0;
        for (size_t r = 0; r < runs; r++) {
            fg_sampler_patch *pl;
            double t0 = now_ms();
            fg_sampler_run(si, frames, a, &pl, &np, err, sizeof err);
            double t1 = now_ms();
            for (size_t q = 1; q < np; q++) fallbacks += (size_t)pl[q].fallback;
            patches += np - 1;
            free(pl);
            fg_sampler_run(se, frames, b, &pl, &np, err, sizeof err);
            double t2 = now_ms();
            free(pl);
            ti[r] = t1 - t0;
            te[r] = t2 - t1;
            identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        }
        double si_ms = bench_median(ti, runs), se_ms = bench_median(te, runs);
        printf("candidate search only (10 s, %zu patches per run, %.0f %% fallbacks):\n", np,
               patches ? 100.0 * (double)fallbacks / (double)patches : 0.0);
        printf("  indexed            %9.2f ms\n  exhaustive         %9.2f ms\n  ratio %.1fx, outputs %s\n", si_ms,
               se_ms, se_ms / si_ms, identical ? "identical" : "DIFFER");
        fg_sampler_destroy(si);
        fg_sampler_destroy(se);
        free(st);
        fg_edb_sampler_free(&sx);
    }
    free(ts);
    free(phr);
    free(col);
    free(ci);
    free(ce);
    free(cs);
    free(a);
    free(b);
    free(ti);
    free(te);
    if (!dbarg) remove(path);
    return identical ? 0 : 1;
}
