/* fg_intervals — which interval of a list covers each of many points, in
 * O((n + m) log m) rather than n × m. */
#ifndef FG_INTERVALS_H
#define FG_INTERVALS_H
#include <stddef.h>
#include <stdint.h>

#define FG_NO_INTERVAL SIZE_MAX

/* For each of the m points x[j], first[j] = the lowest index i of the n
 * intervals that contains it, or FG_NO_INTERVAL.  Interval i is
 * [lo[i], hi[i]] if `closed`, else [lo[i], hi[i]); NaN bounds or points
 * match nothing.  Returns 0, or -1 out of memory. */
int fg_first_covering(const double *lo, const double *hi, size_t n, int closed, const double *x, size_t m,
                      size_t *first);

#endif
