/* bench_batch: what `facegraph batch` costs and gains on this machine.
 *
 * Setup: ROWS/2 text lines of 3-5 s, and ROWS/2 recorded lines (WAV +
 * Rhubarb cues, made from espeak-ng output by a first batch).  Then, per
 * run: the whole set with --jobs 1 and with --jobs 2 into fresh folders
 * (rows/s, and the ratio), the batch's own overhead (the validation pass,
 * resume check, hashing, records: from its JSON summary) against the
 * summed per-row time (plan + evaluation), and a re-run with every row
 * done.
 * Medians over --runs. */
#define _GNU_SOURCE
#include "bench_stats.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <gcrypt.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec / 1e9;
}

/* CPU seconds of every waited-for descendant so far: the batch, its
 * workers, their espeak-ng children. */
static double children_cpu(void) {
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

/* Minor page faults of every waited-for descendant so far. */
static long children_minflt(void) {
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return ru.ru_minflt;
}

typedef struct run_result {
    double wall, eval_ms, overhead_ms, cpu_ms, eval_only_ms, tree_cpu, hash_ms, hash_cpu_ms, tree_minflt;
    double critical_cpu; /* the parent's CPU and its busiest worker's: the wall time on free cores */
    int done, skipped, failed;
} run_result;

/* facegraph batch MANIFEST --graph T --out OUT --jobs J --no-cache -q; the
 * JSON summary read back.  -1 when it failed. */
static const char *cache_dir; /* NULL: --no-cache */
static const char *off_flag;  /* an option added to the command line (switch_ab), or NULL */

static int run_batch(const char *runner, const char *manifest, const char *tmpl, const char *out, int jobs,
                     run_result *r) {
    char jobs_s[16];
    snprintf(jobs_s, sizeof jobs_s, "%d", jobs);
    char *argv[] = {(char *)runner,
                    "batch",
                    (char *)manifest,
                    "--graph",
                    (char *)tmpl,
                    "--out",
                    (char *)out,
                    "--jobs",
                    jobs_s,
                    "-q",
                    cache_dir ? "--cache-dir" : "--no-cache",
                    (char *)cache_dir,
                    NULL,
                    NULL};
    if (off_flag) argv[cache_dir ? 12 : 11] = (char *)off_flag;
    int pfd[2];
    if (pipe(pfd)) return -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, pfd[1], 1);
    posix_spawn_file_actions_addclose(&fa, pfd[0]);
    pid_t pid;
    double t0 = now_s(), c0 = children_cpu();
    long f0 = children_minflt();
    int rc = posix_spawn(&pid, runner, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(pfd[1]);
    if (rc) {
        close(pfd[0]);
        return -1;
    }
    size_t n = 0, cap = 1 << 16;
    char *buf = malloc(cap);
    for (ssize_t k; buf && (k = read(pfd[0], buf + n, cap - n - 1)) > 0;) {
        n += (size_t)k;
        if (n + 1 == cap) buf = realloc(buf, cap *= 2);
    }
    close(pfd[0]);
    int status;
    waitpid(pid, &status, 0);
    r->wall = now_s() - t0;
    r->tree_cpu = children_cpu() - c0;
    r->tree_minflt = (double)(children_minflt() - f0);
    if (!buf) return -1;
    buf[n] = 0;
    cJSON *s = cJSON_Parse(buf);
    free(buf);
    const cJSON *ms = cJSON_GetObjectItem(s, "ms");
    if (!s || !ms) {
        cJSON_Delete(s);
        return -1;
    }
    r->done = cJSON_GetObjectItem(s, "done")->valueint;
    r->skipped = cJSON_GetObjectItem(s, "skipped")->valueint;
    r->failed = cJSON_GetObjectItem(s, "failed")->valueint;
    /* A row's own time: its plan (which any run of it builds) and its
     * evaluation; the batch's: the validation pass before anything runs,
     * the resume check, hashing and records. */
    r->eval_ms = cJSON_GetObjectItem(ms, "rows_eval")->valuedouble + cJSON_GetObjectItem(ms, "rows_build")->valuedouble;
    r->cpu_ms = cJSON_GetObjectItem(ms, "rows_eval_cpu")->valuedouble;
    r->eval_only_ms = cJSON_GetObjectItem(ms, "rows_eval")->valuedouble;
    r->overhead_ms = cJSON_GetObjectItem(ms, "rows_overhead")->valuedouble +
                     cJSON_GetObjectItem(ms, "validate")->valuedouble +
                     cJSON_GetObjectItem(ms, "resume_check")->valuedouble;
    /* Hashing the outputs and writing the records: by each worker after its
     * row, part of the batch's overhead. */
    const cJSON *h = cJSON_GetObjectItem(ms, "rows_hash"), *hc = cJSON_GetObjectItem(ms, "rows_hash_cpu");
    r->hash_ms = h ? h->valuedouble : 0;
    r->hash_cpu_ms = hc ? hc->valuedouble : 0;
    const cJSON *wc = cJSON_GetObjectItem(ms, "workers_cpu"), *bc = cJSON_GetObjectItem(ms, "busiest_worker_cpu");
    r->critical_cpu = r->tree_cpu - (wc && bc ? (wc->valuedouble - bc->valuedouble) / 1000 : 0);
    cJSON_Delete(s);
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

typedef struct row_span {
    double worker, started, finished;
} row_span;

static int cmp_span(const void *a, const void *b) {
    const row_span *x = a, *y = b;
    return x->worker != y->worker ? (x->worker > y->worker) - (x->worker < y->worker)
                                  : (x->started > y->started) - (x->started < y->started);
}

/* From the records in OUT: the bytes of a row's outputs on average, and
 * the median ms a worker was idle between one row's end (its outputs
 * hashed) and the start of its next row. */
static void read_records(const char *out, double *row_bytes, double *idle_ms) {
    char dir[4300];
    snprintf(dir, sizeof dir, "%s/.records", out);
    DIR *d = opendir(dir);
    double bytes = 0;
    size_t rows = 0, cap = 0;
    row_span *spans = NULL;
    for (struct dirent *e; d && (e = readdir(d));) {
        char path[4600];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *f = e->d_name[0] == '.' ? NULL : fopen(path, "r");
        if (!f) continue;
        char text[1 << 14];
        size_t n = fread(text, 1, sizeof text - 1, f);
        fclose(f);
        text[n] = 0;
        cJSON *rec = cJSON_Parse(text), *o;
        if (rec && rows == cap) {
            row_span *more = realloc(spans, (cap = cap ? 2 * cap : 256) * sizeof *more);
            if (!more) break;
            spans = more;
        }
        if (rec) {
            spans[rows++] = (row_span){cJSON_GetObjectItem(rec, "worker")->valuedouble,
                                       cJSON_GetObjectItem(rec, "started")->valuedouble,
                                       cJSON_GetObjectItem(rec, "finished")->valuedouble};
            cJSON_ArrayForEach(o, cJSON_GetObjectItem(rec, "outputs")) bytes +=
                cJSON_GetObjectItem(o, "bytes")->valuedouble;
        }
        cJSON_Delete(rec);
    }
    if (d) closedir(d);
    *row_bytes = rows ? bytes / (double)rows : 0;
    *idle_ms = 0;
    qsort(spans, rows, sizeof *spans, cmp_span);
    double *gaps = calloc(rows ? rows : 1, sizeof *gaps);
    size_t ngaps = 0;
    for (size_t i = 1; gaps && i < rows; i++)
        if (spans[i].worker == spans[i - 1].worker) gaps[ngaps++] = (spans[i].started - spans[i - 1].finished) * 1e3;
    if (ngaps) *idle_ms = bench_median(gaps, ngaps);
    free(gaps);
    free(spans);
}

/* SHA-256 alone: the CPU ms libgcrypt (the batch's) takes for `bytes` in
 * memory (the floor of hashing a row's outputs, whatever reads them). */
static double sha256_ms(size_t bytes) {
    unsigned char *buf = malloc(bytes ? bytes : 1), md[32];
    if (!buf || !gcry_check_version(GCRYPT_VERSION)) {
        free(buf);
        return 0;
    }
    for (size_t i = 0; i < bytes; i++) buf[i] = (unsigned char)(i * 2654435761u >> 24);
    double t[7];
    for (int k = 0; k < 7; k++) {
        struct timespec a, b;
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
        gcry_md_hash_buffer(GCRY_MD_SHA256, md, buf, bytes);
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
        t[k] = (b.tv_sec - a.tv_sec) * 1e3 + (b.tv_nsec - a.tv_nsec) / 1e6;
    }
    free(buf);
    return bench_median(t, 7);
}

static const char *const subjects[] = {"The old captain",   "My sister",         "That quiet engineer",
                                       "Our new neighbour", "The tired courier", "A curious child",
                                       "The village baker"};
static const char *const middles[] = {"walked slowly down to the harbour", "painted the fence behind the barn",
                                      "carried three heavy boxes upstairs", "forgot the keys inside the car",
                                      "listened to the rain on the roof"};
/* Line i of a set: "Take 12. My sister painted the fence behind the barn."
 * is 3-5 s of audio from the espeak-ng node (its pauses included) for
 * i < 100; the durations the bench made are printed with its figures.
 * Each line is its own (a repeated line would come from the node cache):
 * the recorded lines are another set, by their first word. */
static void line_text(const char *set, size_t i, size_t pick, char *buf, size_t n) {
    snprintf(buf, n, "%s %zu. %s %s.", set, i, subjects[pick % 7], middles[(pick / 7) % 5]);
}

/* Seconds of audio in a WAV this bench made (a 44-byte header), or -1. */
static double wav_seconds(const char *path) {
    unsigned char h[44];
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(h, 1, sizeof h, f) : 0;
    if (f) fclose(f);
    if (n != sizeof h || memcmp(h, "RIFF", 4) || memcmp(h + 8, "WAVE", 4) || memcmp(h + 36, "data", 4)) return -1;
    unsigned rate = h[28] | h[29] << 8 | h[30] << 16 | (unsigned)h[31] << 24;
    unsigned data = h[40] | h[41] << 8 | h[42] << 16 | (unsigned)h[43] << 24;
    return rate ? (double)data / rate : -1;
}

/* The shortest, median and longest line among OUT/<prefix>NNN/line.wav,
 * printed, and whether any is outside the target's 3-5 s. */
static void print_durations(const char *what, const char *out, char prefix, size_t rows) {
    double *d = calloc(rows ? rows : 1, sizeof *d);
    size_t n = 0;
    for (size_t i = 0; d && i < rows; i++) {
        char path[4300];
        snprintf(path, sizeof path, "%s/%c%03zu/line.wav", out, prefix, i);
        double s = wav_seconds(path);
        if (s >= 0) d[n++] = s;
    }
    int off = n != rows;
    double lo = 0, hi = 0;
    for (size_t i = 0; i < n; i++) {
        lo = i == 0 || d[i] < lo ? d[i] : lo;
        hi = i == 0 || d[i] > hi ? d[i] : hi;
    }
    off |= lo < 3 || hi > 5;
    printf("lines: %s %.2f-%.2f s, median %.2f s (%zu of %zu read)%s\n", what, lo, hi, n ? bench_median(d, n) : 0, n,
           rows, off ? ": NOT the 3-5 s of the target" : "");
    free(d);
}

static int run_tool(char **argv) {
    pid_t pid;
    int st;
    if (posix_spawnp(&pid, argv[0], NULL, NULL, argv, environ)) return -1;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

static int rm_rf(const char *dir) {
    char *argv[] = {"rm", "-rf", (char *)dir, NULL};
    return run_tool(argv);
}

/* --warm-head: each timed run gets a fresh node cache holding only what
 * one earlier line left (the head: what a studio's cache always has), so
 * workers load the head instead of building it (~1.5 s each). */
static char seed_cache[4200], run_cache[4200];
static int fresh_cache(void) {
    if (!seed_cache[0]) return 0;
    rm_rf(run_cache);
    char *argv[] = {"cp", "-a", seed_cache, run_cache, NULL};
    return run_tool(argv);
}

/* An A/B of one switch over the text rows: env set to "0" (names[0])
 * against "1" (names[1], the default), alternating, runs times, with
 * --jobs jobs: rows/s, CPU and minor page faults a row of the whole
 * process tree.  An env starting with "--" is an option of the batch's
 * instead, given for names[0].
 * --espeak-server: espeak-ng's children forked by its fork server against
 * by the worker itself (FG_ESPEAK_SERVER=0), --jobs 1.
 * --line-server: the lines answered by a line server, which rewinds its
 * memory after each, against by a child forked for each
 * (FG_ESPEAK_LINE_SERVER=0), --jobs 1 and 2.
 * --bind: --jobs 2 with each worker bound to a CPU (the default) against
 * --no-bind. */
static int switch_ab(const char *env, const char *const names[2], int jobs, const char *runner, const char *manifest,
                     const char *tmpl, const char *work, size_t rows, int runs) {
    double *tp[2], *cpu[2], *flt[2];
    for (int m = 0; m < 2; m++) {
        tp[m] = calloc((size_t)runs, sizeof *tp[m]);
        cpu[m] = calloc((size_t)runs, sizeof *cpu[m]);
        flt[m] = calloc((size_t)runs, sizeof *flt[m]);
        if (!tp[m] || !cpu[m] || !flt[m]) return 1;
    }
    char out[4200];
    snprintf(out, sizeof out, "%s/out_switch_ab", work);
    for (int k = 0; k < runs; k++)
        for (int i = 0; i < 2; i++) {
            int m = (k + i) % 2;
            if (strncmp(env, "--", 2) == 0) off_flag = m ? NULL : env;
            else setenv(env, m ? "1" : "0", 1);
            rm_rf(out);
            run_result r;
            if (fresh_cache() || run_batch(runner, manifest, tmpl, out, jobs, &r) || r.done != (int)rows) {
                fprintf(stderr, "bench_batch: the text rows failed (%s=%d)\n", env, m);
                return 1;
            }
            tp[m][k] = (double)rows / r.wall;
            cpu[m][k] = 1000 * r.tree_cpu / (double)rows;
            flt[m][k] = r.tree_minflt / (double)rows;
            printf("  run %d, --jobs %d, %s: %.2f rows/s, %.1f ms CPU and %.0f page faults a row\n", k + 1, jobs,
                   names[m], tp[m][k], cpu[m][k], flt[m][k]);
        }
    if (strncmp(env, "--", 2) == 0) off_flag = NULL;
    else unsetenv(env);
    double t0 = bench_median(tp[0], (size_t)runs), t1 = bench_median(tp[1], (size_t)runs);
    double c0 = bench_median(cpu[0], (size_t)runs), c1 = bench_median(cpu[1], (size_t)runs);
    printf("median: %zu text rows, --jobs %d: %s %.2f rows/s, %.1f ms CPU and %.0f page faults a row; "
           "%s %.2f rows/s, %.1f ms CPU and %.0f page faults a row: %.2fx the throughput, %.2fx the CPU\n",
           rows, jobs, names[0], t0, c0, bench_median(flt[0], (size_t)runs), names[1], t1, c1,
           bench_median(flt[1], (size_t)runs), t1 / t0, c1 / c0);
    for (int m = 0; m < 2; m++) free(tp[m]), free(cpu[m]), free(flt[m]);
    return 0;
}

int main(int argc, char **argv) {
    size_t rows = 200;
    int runs = 3, warm_head = 0, server_ab = 0, line_ab = 0, bind_ab = 0;
    char runner_buf[4096];
    const char *runner = bench_runner_beside_self(runner_buf, sizeof runner_buf), *work = "/tmp/bench_batch";
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--rows") == 0 && i + 1 < argc) rows = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--runner") == 0 && i + 1 < argc) runner = argv[++i];
        else if (strcmp(argv[i], "--work") == 0 && i + 1 < argc) work = argv[++i];
        else if (strcmp(argv[i], "--warm-head") == 0) warm_head = 1;
        else if (strcmp(argv[i], "--espeak-server") == 0) server_ab = 1;
        else if (strcmp(argv[i], "--line-server") == 0) line_ab = 1;
        else if (strcmp(argv[i], "--bind") == 0) bind_ab = 1;
        else {
            fprintf(stderr, "usage: bench_batch [--rows N] [--runs N] [--runner FACEGRAPH] [--work DIR] [--warm-head] "
                            "[--espeak-server | --line-server | --bind]\n");
            return 2;
        }
    }
    if (rows < 2 || runs < 1 || !runner) return 2;
    size_t half = rows / 2;
    char text_m[4200], rec_m[4200], seed_out[4200], text_t[4200], rec_t[4200];
    snprintf(text_t, sizeof text_t, "%s/text.json", FG_BENCH_TEMPLATE_DIR);
    snprintf(rec_t, sizeof rec_t, "%s/recorded.json", FG_BENCH_TEMPLATE_DIR);
    mkdir(work, 0777);
    snprintf(text_m, sizeof text_m, "%s/text.csv", work);
    snprintf(rec_m, sizeof rec_m, "%s/recorded.csv", work);
    snprintf(seed_out, sizeof seed_out, "%s/recordings", work);
    FILE *f = fopen(text_m, "w"), *g = fopen(rec_m, "w");
    if (!f || !g) return 1;
    fprintf(f, "id,text\n");
    fprintf(g, "id,audio,alignment\n");
    for (size_t i = 0; i < half; i++) {
        char t[256];
        line_text("Take", i, i, t, sizeof t);
        fprintf(f, "t%03zu,%s\n", i, t);
        /* The recorded lines: other sentences, spoken once by the setup. */
        fprintf(g, "r%03zu,recordings/t%03zu/line.wav,recordings/t%03zu/line_cues.tsv\n", i, i + half, i + half);
    }
    fclose(f);
    fclose(g);
    /* Setup: the recordings (WAV + Rhubarb TSV), rows half..rows-1 of a
     * longer text manifest, made once. */
    char setup_m[4200];
    snprintf(setup_m, sizeof setup_m, "%s/setup.csv", work);
    f = fopen(setup_m, "w");
    if (!f) return 1;
    fprintf(f, "id,text\n");
    for (size_t i = half; i < 2 * half; i++) {
        char t[256];
        line_text("Scene", i - half, i - half + 17, t, sizeof t);
        fprintf(f, "t%03zu,%s\n", i, t);
    }
    fclose(f);
    run_result r;
    if (run_batch(runner, setup_m, text_t, seed_out, 2, &r)) {
        fprintf(stderr, "bench_batch: making the recordings failed\n");
        return 1;
    }
    if (warm_head) {
        char one_m[4200], one_out[4200];
        snprintf(seed_cache, sizeof seed_cache, "%s/seed-cache", work);
        snprintf(run_cache, sizeof run_cache, "%s/run-cache", work);
        snprintf(one_m, sizeof one_m, "%s/one.csv", work);
        snprintf(one_out, sizeof one_out, "%s/one-out", work);
        rm_rf(seed_cache);
        rm_rf(one_out); /* else its row, done by an earlier bench, is skipped and warms nothing */
        f = fopen(one_m, "w");
        if (!f) return 1;
        fprintf(f, "id,text\nwarm,Hello.\n");
        fclose(f);
        cache_dir = seed_cache;
        if (run_batch(runner, one_m, text_t, one_out, 1, &r)) {
            fprintf(stderr, "bench_batch: warming the node cache failed\n");
            return 1;
        }
        cache_dir = run_cache;
    }
    double load[1] = {0};
    getloadavg(load, 1);
    printf("bench_batch: %zu rows (%zu text, %zu recorded, 3-5 s each) -> glTF + WAV + cues; %d run(s); %s; load %.1f "
           "on %ld cores\n",
           2 * half, half, half, runs, warm_head ? "node cache holding the head" : "no node cache", load[0],
           sysconf(_SC_NPROCESSORS_ONLN));
    if (server_ab) {
        static const char *const names[2] = {"forked by the worker", "by the fork server"};
        return switch_ab("FG_ESPEAK_SERVER", names, 1, runner, text_m, text_t, work, half, runs);
    }
    if (bind_ab) {
        static const char *const names[2] = {"left to the system (--no-bind)", "bound to a CPU each"};
        return switch_ab("--no-bind", names, 2, runner, text_m, text_t, work, half, runs);
    }
    if (line_ab) {
        static const char *const names[2] = {"a child per line", "the line server"};
        return switch_ab("FG_ESPEAK_LINE_SERVER", names, 1, runner, text_m, text_t, work, half, runs) ||
               switch_ab("FG_ESPEAK_LINE_SERVER", names, 2, runner, text_m, text_t, work, half, runs);
    }
    double *tp1 = calloc((size_t)runs, sizeof *tp1), *tp2 = calloc((size_t)runs, sizeof *tp2),
           *ratio = calloc((size_t)runs, sizeof *ratio), *ovh = calloc((size_t)runs, sizeof *ovh),
           *rerun = calloc((size_t)runs, sizeof *rerun), *cpu_ratio = calloc((size_t)runs, sizeof *cpu_ratio),
           *hash_pct = calloc((size_t)runs, sizeof *hash_pct), *cores1 = calloc((size_t)runs, sizeof *cores1),
           *cores2 = calloc((size_t)runs, sizeof *cores2), *projected = calloc((size_t)runs, sizeof *projected),
           *sha_pct = calloc((size_t)runs, sizeof *sha_pct), *rest_pct = calloc((size_t)runs, sizeof *rest_pct),
           *idle1 = calloc((size_t)runs, sizeof *idle1), *idle2 = calloc((size_t)runs, sizeof *idle2);
    double row_bytes = 0, sha_row_ms = 0;
    for (int k = 0; k < runs; k++) {
        double wall[3] = {0}, cpu[3] = {0}, ev[3] = {0}, tree[3] = {0}, crit[3] = {0};
        double eval = 0, over = 0, hash_cpu = 0, rows_cpu = 0, hash_wall = 0;
        for (int j = 1; j <= 2; j++) {
            char out[4200];
            snprintf(out, sizeof out, "%s/out_jobs%d", work, j);
            rm_rf(out);
            if (fresh_cache()) return 1;
            run_result a, b;
            if (run_batch(runner, text_m, text_t, out, j, &a) || run_batch(runner, rec_m, rec_t, out, j, &b) ||
                a.done + b.done != (int)(2 * half)) {
                fprintf(stderr, "bench_batch: --jobs %d failed\n", j);
                return 1;
            }
            wall[j] = a.wall + b.wall;
            tree[j] = a.tree_cpu + b.tree_cpu;
            crit[j] = a.critical_cpu + b.critical_cpu;
            cpu[j] = a.cpu_ms + b.cpu_ms;
            ev[j] = a.eval_only_ms + b.eval_only_ms;
            eval += a.eval_ms + b.eval_ms;
            over += a.overhead_ms + b.overhead_ms;
            hash_cpu += a.hash_cpu_ms + b.hash_cpu_ms;
            hash_wall += a.hash_ms + b.hash_ms;
            rows_cpu += a.cpu_ms + b.cpu_ms;
            if (j == 2) {
                /* Everything done: the re-run only checks. */
                run_result c, d;
                double t0 = now_s();
                if (run_batch(runner, text_m, text_t, out, 2, &c) || run_batch(runner, rec_m, rec_t, out, 2, &d) ||
                    c.skipped + d.skipped != (int)(2 * half)) {
                    fprintf(stderr, "bench_batch: the re-run did not skip every row\n");
                    return 1;
                }
                rerun[k] = now_s() - t0;
            }
        }
        char out1[4200], out2[4200];
        snprintf(out1, sizeof out1, "%s/out_jobs1", work);
        snprintf(out2, sizeof out2, "%s/out_jobs2", work);
        read_records(out1, &row_bytes, &idle1[k]);
        read_records(out2, &row_bytes, &idle2[k]);
        if (k == 0) {
            sha_row_ms = sha256_ms((size_t)row_bytes);
            print_durations("text", out1, 't', half);
            print_durations("recorded", out1, 'r', half);
        }
        /* CPU against CPU: a loaded machine stretches the rows' wall time,
         * not what SHA-256 costs.  The rows' CPU is the workers' and the
         * children they reaped after each row: a line server's synthesis
         * is not in it (the whole batch's CPU, tree[], has it). */
        sha_pct[k] = 100.0 * sha_row_ms / (rows_cpu / (4.0 * half));
        tp1[k] = (double)(2 * half) / wall[1];
        tp2[k] = (double)(2 * half) / wall[2];
        ratio[k] = tp2[k] / tp1[k];
        /* The batch's own time, hashing and records included, against the
         * rows' evaluation. */
        ovh[k] = 100.0 * (over + hash_wall) / eval;
        hash_pct[k] = 100.0 * hash_cpu / rows_cpu;
        rest_pct[k] = hash_pct[k] - sha_pct[k];
        cpu_ratio[k] = tree[2] / tree[1];
        cores1[k] = tree[1] / wall[1];
        cores2[k] = tree[2] / wall[2];
        projected[k] = crit[1] / crit[2];
        printf("  run %d: --jobs 1 %.1f s (%.2f rows/s), --jobs 2 %.1f s (%.2f rows/s), speed-up %.2fx with %.2fx the "
               "CPU time, overhead %.2f%%, re-run %.2f s\n",
               k + 1, wall[1], tp1[k], wall[2], tp2[k], ratio[k], cpu_ratio[k], ovh[k], rerun[k]);
        printf("         of which hashing and records (in the worker, after its row): %.2f ms CPU a row, %.2f%% of the "
               "rows' CPU, %.2f ms wall a row; the rest %.2f%%\n",
               hash_cpu / (4.0 * half), hash_pct[k], hash_wall / (4.0 * half), 100.0 * over / eval);
        /* A row that gets less than a core of CPU was waiting for one (or
         * for its line server, whose CPU is not the row's): on a machine
         * other work keeps busy, --jobs 2 cannot double anything. */
        printf("         CPU a row had while it ran: --jobs 1 %.0f%% of a core, --jobs 2 %.0f%% (per worker); "
               "CPU of the whole batch: --jobs 1 %.1f s, --jobs 2 %.1f s (%.2fx), cores it got: %.2f, %.2f\n",
               100 * cpu[1] / ev[1], 100 * cpu[2] / ev[2], tree[1], tree[2], tree[2] / tree[1], tree[1] / wall[1],
               tree[2] / wall[2]);
        printf("         the parent's and the busiest worker's CPU: --jobs 1 %.1f s, --jobs 2 %.1f s: on 2 free cores "
               "a speed-up of %.2fx\n",
               crit[1], crit[2], projected[k]);
    }
    /* Read together: a speed-up below 2 with a CPU-time ratio near 1 and
     * fewer than 2 cores got is the machine's limit, not the batch's. */
    printf("median: --jobs 1 %.2f rows/s, --jobs 2 %.2f rows/s, speed-up %.2fx (target >= 1.8x) with %.2fx the CPU "
           "time of --jobs 1 and %.2f vs %.2f cores got (where 2 cores are free, the speed-up is near 2 / %.2f)\n",
           bench_median(tp1, (size_t)runs), bench_median(tp2, (size_t)runs), bench_median(ratio, (size_t)runs),
           bench_median(cpu_ratio, (size_t)runs), bench_median(cores2, (size_t)runs),
           bench_median(cores1, (size_t)runs), bench_median(cpu_ratio, (size_t)runs));
    printf("median: --jobs 2 speed-up on 2 free cores, from the busiest worker's CPU time: %.2fx\n",
           bench_median(projected, (size_t)runs));
    printf("median: batch overhead (planning, hashing, records) %.2f%% of the summed per-row time (target < 5%%); "
           "hashing and records alone: %.2f%% of the rows' CPU\n",
           bench_median(ovh, (size_t)runs), bench_median(hash_pct, (size_t)runs));
    printf("median: of hashing and records, SHA-256 itself (%.2f MB of outputs a row, %.2f ms in memory) %.2f%% of "
           "the rows' CPU; reading, listing and the record %.2f%%\n",
           row_bytes / 1e6, sha_row_ms, bench_median(sha_pct, (size_t)runs), bench_median(rest_pct, (size_t)runs));
    printf("median: a worker idle between its rows (one row hashed and recorded, the next started): --jobs 1 "
           "%.2f ms, --jobs 2 %.2f ms\n",
           bench_median(idle1, (size_t)runs), bench_median(idle2, (size_t)runs));
    printf("median: re-run of %zu done rows %.2f s (target < 2 s)\n", 2 * half, bench_median(rerun, (size_t)runs));
    /* Linux gives each session (autogroup) one share of a busy machine,
     * however many processes it runs: more workers then get no more CPU. */
    FILE *ag = fopen("/proc/sys/kernel/sched_autogroup_enabled", "r");
    int autogroup = ag && fgetc(ag) == '1';
    if (ag) fclose(ag);
    if (autogroup && load[0] > (double)sysconf(_SC_NPROCESSORS_ONLN))
        printf("note: load %.1f on %ld cores with sched_autogroup on: this session gets one share of the machine "
               "whatever --jobs is, so the wall-clock ratio here says little\n",
               load[0], sysconf(_SC_NPROCESSORS_ONLN));
    free(tp1), free(tp2), free(ratio), free(ovh), free(rerun), free(cpu_ratio), free(hash_pct), free(cores1),
        free(cores2), free(projected), free(sha_pct), free(rest_pct), free(idle1), free(idle2);
    return 0;
}
