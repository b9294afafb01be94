#define _DEFAULT_SOURCE /* sbrk, madvise */
#include "fg_cli.h"
#include "fg_crash_guard.h"

#include <malloc.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

/* A run allocates and frees clip-sized arrays (meshes, motions, cache
 * records, export buffers) node after node, and faulting their pages in
 * costs more than most nodes compute.  So freed blocks stay in the heap
 * for reuse instead of going back to the system, and the heap grows in
 * one large step that is backed by transparent huge pages where the
 * system offers them on request (one fault per 2 MB instead of per 4 kB). */
static void tune_heap(void) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_TOP_PAD, 64 << 20);
#ifdef MADV_HUGEPAGE
    char *block = malloc(1 << 20); /* grows the heap by the pad */
    char *end = sbrk(0);
    uintptr_t page = (uintptr_t)sysconf(_SC_PAGESIZE);
    uintptr_t lo = ((uintptr_t)block + page - 1) & ~(page - 1), hi = (uintptr_t)end & ~(page - 1);
    /* Only a block inside the program's own heap (not a sanitizer's). */
    if (block && block < end && hi > lo) madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
    free(block);
#endif
}

int main(int argc, char **argv) {
    tune_heap();
    fg_crash_guard_install(); /* a crashing plugin is named, not silent */
    return fg_cli_main(argc, argv);
}
