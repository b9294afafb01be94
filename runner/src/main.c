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
 * system offers them on request (one fault per 2 MB instead of per 4 kB).
 *
 * A 2 MB range that has a page in use before the advice keeps small pages
 * for good, and where the heap starts within its 2 MB range is random.
 * So the block that grows the heap touches only its first bytes and a
 * word 30 MB on (where the next chunk's header goes), and a filler, never
 * touched and never freed, takes what is left of the heap's first 2 MB
 * range: the arrays that follow start on huge pages.  Copying the head's
 * 1.4 MB out of the node cache took 150-350 faults and 2-5 ms in most
 * runs before (the arrays fell in a range with small pages), 1 fault and
 * 0.2 ms now. */
#define HUGE_PAGE ((uintptr_t)2 << 20)
#define GROW_BLOCK ((size_t)30 << 20) /* under M_MMAP_THRESHOLD: from the heap */

static void *heap_filler; /* kept: the range it holds stays unused */

static void tune_heap(void) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_TOP_PAD, 64 << 20);
#ifdef MADV_HUGEPAGE
    char *block = malloc(GROW_BLOCK); /* grows the heap past it, by the pad */
    char *end = sbrk(0);
    uintptr_t page = (uintptr_t)sysconf(_SC_PAGESIZE);
    uintptr_t lo = ((uintptr_t)block + page - 1) & ~(page - 1), hi = (uintptr_t)end & ~(page - 1);
    /* Only a block inside the program's own heap (not a sanitizer's). */
    int ours = block && block < end && hi > lo;
    if (ours) madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
    free(block); /* back into the heap's top, which starts where block did */
    uintptr_t first_huge = ((uintptr_t)block + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
    /* Its chunk starts 16 bytes before block and ends 16 bytes before
     * first_huge, where the top's header then goes. */
    if (ours && first_huge - (uintptr_t)block > 4 * page) heap_filler = malloc(first_huge - (uintptr_t)block - 32);
#endif
}

int main(int argc, char **argv) {
    tune_heap();
    fg_crash_guard_install(); /* a crashing plugin is named, not silent */
    return fg_cli_main(argc, argv);
}
