/* bench_node_cache — what the disk cache of node outputs saves a runner.
 *
 * One graph (default graphs/paper/fig6a.json: speech, head, two samplers,
 * mixer, deformer and a rendered frame) run as separate `facegraph run`
 * processes, alternately:
 *   cold: the node cache emptied first (baseline: every node computes);
 *   warm: the cache the cold run left (every buffer node loads from disk;
 *         sinks still run).
 * Prints the median wall and CPU time (of the process and its children)
 * of each, the ratio warm / cold, and the bytes the graph leaves in the
 * cache.  Both use the same FACEGRAPH_CACHE_DIR, so the default expression
 * database is built before the first timed run and never during one.
 *
 * usage: bench_node_cache [--runs N] [--graph FILE] [--runner PATH]
 */
#define _GNU_SOURCE /* mkdtemp, nftw */
#include <dirent.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../bench_stats.h"

extern char **environ;

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

/* Wall time of one runner process (-1 if it failed); *cpu gets its user +
 * system time, ffmpeg's and other children's included. */
static double time_run(char *const *argv, double *cpu) {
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
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? t : -1;
}

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
    (void)sb, (void)flag, (void)ftw;
    return remove(path);
}

static void remove_tree(const char *dir) { nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS); }

/* Bytes and files in dir (not recursive). */
static long long dir_bytes(const char *dir, int *files) {
    DIR *d = opendir(dir);
    long long total = 0;
    *files = 0;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        char p[PATH_MAX + 256];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (stat(p, &st) == 0 && S_ISREG(st.st_mode)) {
            total += st.st_size;
            (*files)++;
        }
    }
    if (d) closedir(d);
    return total;
}

int main(int argc, char **argv) {
    int runs = 5;
    const char *graph = FG_BENCH_GRAPH, *runner = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--graph") == 0 && i + 1 < argc) graph = argv[++i];
        else if (strcmp(argv[i], "--runner") == 0 && i + 1 < argc) runner = argv[++i];
        else {
            fprintf(stderr, "usage: bench_node_cache [--runs N] [--graph FILE] [--runner PATH]\n");
            return 2;
        }
    }
    if (runs < 1 || runs > 1000) {
        fprintf(stderr, "bench_node_cache: --runs must be in [1, 1000]\n");
        return 2;
    }
    char runner_buf[PATH_MAX + 16];
    if (!runner && !(runner = bench_runner_beside_self(runner_buf, sizeof runner_buf))) return 1;
    char tmp[] = "/tmp/fg_bench_node_cache.XXXXXX";
    if (!mkdtemp(tmp)) {
        perror("bench_node_cache: mkdtemp");
        return 1;
    }
    char out[PATH_MAX], nodes[PATH_MAX];
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(nodes, sizeof nodes, "%s/nodes", tmp);
    char *argv_run[] = {(char *)runner, "run", (char *)graph, "--out", out, "--quiet", "--cache-dir", nodes, NULL};
    double *w[2], *u[2];
    int rc = 1;
    for (int k = 0; k < 2; k++) {
        w[k] = calloc((size_t)runs, sizeof(double));
        u[k] = calloc((size_t)runs, sizeof(double));
    }
    if (!w[0] || !w[1] || !u[0] || !u[1]) goto done;
    double cpu;
    /* Untimed: the default database, the page cache, a graph that runs. */
    if (time_run(argv_run, &cpu) < 0) {
        fprintf(stderr, "bench_node_cache: %s run %s failed (run it by hand to see why)\n", runner, graph);
        goto done;
    }
    long long bytes = 0;
    int files = 0;
    for (int i = 0; i < runs; i++) {
        remove_tree(nodes);
        if ((w[0][i] = time_run(argv_run, &u[0][i])) < 0) goto failed;
        if (i == 0) bytes = dir_bytes(nodes, &files);
        if ((w[1][i] = time_run(argv_run, &u[1][i])) < 0) goto failed;
    }
    double mw[2], mu[2];
    static const char *const what[2] = {"cold (empty node cache, every node computes)",
                                        "warm (buffer nodes from disk, sinks run)"};
    for (int k = 0; k < 2; k++) {
        mw[k] = bench_median(w[k], (size_t)runs);
        mu[k] = bench_median(u[k], (size_t)runs);
        printf("node cache: %-48s median %9.1f ms wall, %9.1f ms cpu (%d runs)\n", what[k], mw[k], mu[k], runs);
    }
    printf("node cache: %s: warm / cold %.3f wall, %.3f cpu; the graph leaves %lld bytes in %d files\n", graph,
           mw[1] / mw[0], mu[1] / mu[0], bytes, files);
    rc = 0;
    goto done;
failed:
    fprintf(stderr, "bench_node_cache: a runner process failed\n");
done:
    for (int k = 0; k < 2; k++) {
        free(w[k]);
        free(u[k]);
    }
    remove_tree(tmp);
    return rc;
}
