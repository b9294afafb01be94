#include "fg_intervals.h"

#include <math.h>
#include <stdlib.h>

typedef struct point {
    double x;
    size_t j;
} point;

/* NaN sorts last, so that no interval reaches it. */
static int by_x(const void *pa, const void *pb) {
    double a = ((const point *)pa)->x, b = ((const point *)pb)->x;
    if (isnan(a) || isnan(b)) return isnan(a) - isnan(b);
    return a < b ? -1 : a > b;
}

/* The first not-yet-assigned sorted position >= k (union-find with path
 * halving: each point is assigned once, then skipped). */
static size_t next_free(size_t *next, size_t k) {
    while (next[k] != k) {
        next[k] = next[next[k]];
        k = next[k];
    }
    return k;
}

int fg_first_covering(const double *lo, const double *hi, size_t n, int closed, const double *x, size_t m,
                      size_t *first) {
    for (size_t j = 0; j < m; j++) first[j] = FG_NO_INTERVAL;
    if (m == 0) return 0;
    point *p = malloc(m * sizeof *p);
    size_t *next = malloc((m + 1) * sizeof *next);
    if (!p || !next) {
        free(p);
        free(next);
        return -1;
    }
    size_t finite = 0;
    for (size_t j = 0; j < m; j++) {
        p[j] = (point){x[j], j};
        finite += !isnan(x[j]);
    }
    qsort(p, m, sizeof *p, by_x);
    for (size_t k = 0; k <= m; k++) next[k] = k;
    for (size_t i = 0; i < n; i++) {
        if (!(lo[i] <= hi[i])) continue;
        size_t a = 0, b = finite; /* first sorted point >= lo[i] */
        while (a < b) {
            size_t mid = a + (b - a) / 2;
            if (p[mid].x < lo[i]) a = mid + 1;
            else b = mid;
        }
        for (size_t k = next_free(next, a); k < finite && (closed ? p[k].x <= hi[i] : p[k].x < hi[i]);
             k = next_free(next, k + 1)) {
            first[p[k].j] = i;
            next[k] = k + 1;
        }
    }
    free(p);
    free(next);
    return 0;
}
