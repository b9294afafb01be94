/* The host's progress sink and the expression core's cancellable progress
 * have their own names, so code that links both (a tool driving a database
 * build inside a graph run) can include both headers: this file only
 * compiles if neither declares the other's type. */
#include "fg_eutil.h"
#include "fg_host.h"
#include "fg_check.h"

static double shown = -1;

static void host_progress(void *user, const char *node_id, double fraction) {
    (void)user;
    (void)node_id;
    shown = fraction;
}

/* Cancels once half the work is done. */
static int core_progress(void *ctx, double fraction) {
    fg_progress_fn forward = *(fg_progress_fn *)ctx;
    forward(NULL, "db", fraction);
    return fraction >= 0.5;
}

int main(void) {
    fg_progress_fn sink = host_progress;
    fg_core_progress_fn core = core_progress;
    int ok = core(&sink, 0.25) == 0 && shown == 0.25 && core(&sink, 0.5) != 0 && shown == 0.5;
    CHECK(ok, "progress callbacks: forwarded %g, cancel not seen", shown);
    TEST_DONE();
}
