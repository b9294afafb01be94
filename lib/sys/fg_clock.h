/* fg_clock — the clocks facegraph times its work with, in seconds. */
#ifndef FG_CLOCK_H
#define FG_CLOCK_H

#include <sys/types.h> /* clockid_t */

/* Monotonic: for durations and deadlines (never jumps with the date). */
double fg_clock_mono(void);
/* The date: seconds since 1970 (for what is written down, not durations). */
double fg_clock_wall(void);
/* CPU time of the calling thread, and of the whole process. */
double fg_clock_thread_cpu(void);
double fg_clock_process_cpu(void);
/* Any clock, such as another thread's (pthread_getcpuclockid); 0 if it
 * cannot be read. */
double fg_clock_seconds(clockid_t id);

#endif
