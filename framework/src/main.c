#include "fg_cli.h"
#include "fg_crash_guard.h"

#include <malloc.h>

/* A run allocates and frees clip-sized arrays (meshes, motions, cache
 * records, export buffers) node after node.  Kept in the heap when freed,
 * instead of each block going back to the system, they are reused without
 * the page faults of touching fresh pages again (a fifth of a short run's
 * CPU time). */
static void keep_freed_memory(void) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

int main(int argc, char **argv) {
    keep_freed_memory();
    fg_crash_guard_install(); /* a crashing plugin is named, not silent */
    return fg_cli_main(argc, argv);
}
