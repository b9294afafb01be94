#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "fg_clock.h"

#include <time.h>

double fg_clock_seconds(clockid_t id) {
    struct timespec t;
    if (clock_gettime(id, &t) != 0) return 0;
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double fg_clock_mono(void) { return fg_clock_seconds(CLOCK_MONOTONIC); }
double fg_clock_wall(void) { return fg_clock_seconds(CLOCK_REALTIME); }
double fg_clock_thread_cpu(void) { return fg_clock_seconds(CLOCK_THREAD_CPUTIME_ID); }
double fg_clock_process_cpu(void) { return fg_clock_seconds(CLOCK_PROCESS_CPUTIME_ID); }
