/* What the benchmarks under bench/ share: the statistic they report, the
 * median of their runs (robust to the outliers a shared machine produces),
 * and where the runner they time is found. */
#ifndef FG_BENCH_STATS_H
#define FG_BENCH_STATS_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int bench_cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Median of v[0..n), n >= 1; sorts v in place. */
static inline double bench_median(double *v, size_t n) {
    qsort(v, n, sizeof *v, bench_cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The `facegraph` runner beside this program (both are in build/bin) into
 * buf; NULL if this program's own path cannot be read. */
static inline const char *bench_runner_beside_self(char *buf, size_t size) {
    ssize_t n = readlink("/proc/self/exe", buf, size - 1);
    if (n <= 0) return NULL;
    buf[n] = 0;
    char *slash = strrchr(buf, '/');
    if (slash) *slash = 0;
    size_t len = strlen(buf);
    if (len + sizeof "/facegraph" > size) return NULL;
    memcpy(buf + len, "/facegraph", sizeof "/facegraph");
    return buf;
}

#endif
