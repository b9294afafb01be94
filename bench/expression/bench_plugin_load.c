/* Load time of plugin files: dlopen (RTLD_NOW, as the registry loads
 * them) of each FILE in a fresh process, median of R runs, wall and CPU.
 * This program links only libc, so each file's own dependencies are what
 * gets loaded.  Usage: bench_plugin_load [--runs R] FILE...
 * The first FILE is the baseline the others are compared with. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../bench_stats.h"

static double clock_ms(clockid_t c) {
    struct timespec ts;
    clock_gettime(c, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

int main(int argc, char **argv) {
    if (argc == 4 && strcmp(argv[1], "--child") == 0) {
        double w0 = clock_ms(CLOCK_MONOTONIC), c0 = clock_ms(CLOCK_PROCESS_CPUTIME_ID);
        void *h = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
        double v[2] = {clock_ms(CLOCK_MONOTONIC) - w0, clock_ms(CLOCK_PROCESS_CPUTIME_ID) - c0};
        if (!h) {
            fprintf(stderr, "%s\n", dlerror());
            return 1;
        }
        return write(atoi(argv[3]), v, sizeof v) == (ssize_t)sizeof v ? 0 : 1;
    }
    size_t runs = 9;
    int first = 1;
    if (argc > 2 && strcmp(argv[1], "--runs") == 0) {
        runs = (size_t)atol(argv[2]);
        first = 3;
    }
    if (first >= argc || runs < 1) {
        fprintf(stderr, "usage: %s [--runs R] FILE...\n", argv[0]);
        return 2;
    }
    double *w = malloc(runs * sizeof *w), *c = malloc(runs * sizeof *c), base = 0;
    if (!w || !c) return 1;
    for (int f = first; f < argc; f++) {
        size_t n = 0;
        for (size_t r = 0; r < runs; r++) {
            int fd[2];
            if (pipe(fd)) return 1;
            pid_t pid = fork();
            if (pid < 0) return 1;
            if (pid == 0) {
                char s[32];
                close(fd[0]);
                snprintf(s, sizeof s, "%d", fd[1]);
                execl("/proc/self/exe", argv[0], "--child", argv[f], s, (char *)NULL);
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
        if (!n) {
            fprintf(stderr, "%s: does not load\n", argv[f]);
            return 1;
        }
        double mw = bench_median(w, n), mc = bench_median(c, n);
        if (f == first) base = mw;
        printf("dlopen %-40s %8.2f ms wall %8.2f ms CPU  (%.2fx the first)\n", argv[f], mw, mc,
               base > 0 ? mw / base : 0);
    }
    free(w);
    free(c);
    return 0;
}
