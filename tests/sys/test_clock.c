/* lib/sys's clocks: seconds, not milliseconds or nanoseconds; the
 * monotonic clock never goes back; CPU time moves only with work; the
 * wall clock is the date. */
#define _DEFAULT_SOURCE /* CLOCK_MONOTONIC, usleep */
#include "fg_clock.h"
#include "fg_check.h"

#include <time.h>
#include <unistd.h>

int main(void) {
    double m0 = fg_clock_mono(), c0 = fg_clock_thread_cpu(), p0 = fg_clock_process_cpu();
    usleep(50 * 1000);
    double m1 = fg_clock_mono(), c1 = fg_clock_thread_cpu();
    CHECK(m1 - m0 >= 0.045 && m1 - m0 < 5, "a 50 ms sleep measured %g s", m1 - m0);
    CHECK(c1 - c0 < 0.03, "sleeping used %g s of CPU", c1 - c0);
    volatile double x = 0;
    double until = fg_clock_thread_cpu() + 0.05;
    while (fg_clock_thread_cpu() < until) x += 1;
    CHECK(fg_clock_thread_cpu() - c1 >= 0.05 && fg_clock_process_cpu() - p0 >= 0.05, "busy CPU not counted");
    double last = fg_clock_mono();
    for (int i = 0; i < 100000; i++) {
        double t = fg_clock_mono();
        CHECK(t >= last, "monotonic clock went back %g -> %g", last, t);
        last = t;
    }
    double w = fg_clock_wall();
    CHECK(w > (double)time(NULL) - 2 && w < (double)time(NULL) + 2, "wall clock %f vs time() %ld", w, (long)time(NULL));
    CHECK(fg_clock_seconds(CLOCK_MONOTONIC) >= last, "fg_clock_seconds");
    TEST_DONE();
}
