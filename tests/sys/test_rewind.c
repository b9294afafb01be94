/* fg_rewind: after a rewind, static data, the heap (its contents, the
 * allocator's state and the break) and anonymous memory are as they were
 * at the mark, however much a "request" changed them (memory untouched
 * then reads as zeros again, and stays in memory; a private file mapping
 * untouched then reads as the file again), three hundred times
 * over; a change to the mappings is refused, not papered over; under
 * AddressSanitizer the mark says no.  The checks run outside each mark ..
 * rewind window: inside it, the failure count itself would be put back. */
#define _GNU_SOURCE /* MAP_ANONYMOUS */
#include "fg_rewind.h"
#include "fg_check.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

static int counter = 7;
static char table[3 * 4096 + 100]; /* .bss over several pages */
static char *block;                /* on the heap, set before the mark */
static char *anon;                 /* anonymous memory, mapped before the mark */
static char *untouched;            /* mapped before the mark, never written before it */
static char *filemap;              /* a file mapped private and writable, untouched before the mark */
#define BLOCK 5000
#define ANON (8 * 4096)
#define UNTOUCHED ((size_t)64 << 20)
#define FILEMAP (4 * 4096)

/* What a request changes: all of the above, and the heap grows. */
static void *scribble(unsigned seed) {
    counter += (int)seed;
    for (size_t i = 0; i < sizeof table; i += 97) table[i] = (char)(seed + i);
    for (size_t i = 0; i < BLOCK; i += 13) block[i] = (char)(seed * 3 + i);
    for (size_t i = 0; i < ANON; i += 4096) anon[i] = (char)seed;
    for (size_t i = seed % 7 * 4096; i < UNTOUCHED; i += 1 << 20) untouched[i] = (char)seed;
    filemap[seed % 4 * 4096 + seed % 100] = (char)seed;
    void *keep = NULL;
    for (int i = 0; i < 200; i++) { /* 2 MB in small blocks: the break moves */
        char *p = malloc(10000);
        if (p) memset(p, (int)seed, 10000);
        if (i == 0) keep = p; /* the rest leak: the rewind takes them back */
    }
    free(block); /* a block freed, one kept: the allocator's lists change */
    return keep;
}

/* A checksum of everything scribble touches. */
static uint64_t state(void) {
    uint64_t h = 1469598103934665603ull;
    const char *parts[3] = {table, block, anon};
    const size_t sizes[3] = {sizeof table, BLOCK, ANON};
    for (int k = 0; k < 3; k++)
        for (size_t i = 0; i < sizes[k]; i++) h = (h ^ (unsigned char)parts[k][i]) * 1099511628211ull;
    return h ^ (uint64_t)counter;
}

/* Whether the pages scribble writes in the untouched memory read as zeros. */
static int untouched_zero(void) {
    for (size_t i = 0; i < UNTOUCHED; i += 4096)
        if (i % (1 << 20) < 7 * 4096 && untouched[i]) return 0;
    return 1;
}

/* Whether the file's mapping reads as the file ('f' throughout). */
static int file_again(void) {
    for (size_t i = 0; i < FILEMAP; i++)
        if (filemap[i] != 'f') return 0;
    return 1;
}

/* Whether the untouched pages a request wrote are still in memory. */
static int untouched_kept(void) {
    unsigned char in[1];
    for (size_t i = 0; i < UNTOUCHED; i += 1 << 20)
        for (size_t k = 0; k < 7; k++)
            if (mincore(untouched + i + k * 4096, 4096, in) != 0 || !(in[0] & 1)) return 0;
    return 1;
}

/* Results kept across rewinds: a shared mapping is not put back. */
typedef struct results {
    int backs_failed, differed, break_moved, malloc_bad, file_differed, dropped;
    size_t pages_max;
    int refused_mmap, still_works;
} results;

int main(void) {
    results *res = mmap(NULL, sizeof *res, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    REQUIRE(res != MAP_FAILED);
    memset(res, 0, sizeof *res);
    block = malloc(BLOCK);
    anon = mmap(NULL, ANON, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    untouched = mmap(NULL, UNTOUCHED, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    char path[] = "/tmp/fg_rewind_XXXXXX";
    int fd = mkstemp(path);
    REQUIRE(fd >= 0);
    unlink(path);
    char fill[FILEMAP];
    memset(fill, 'f', sizeof fill);
    REQUIRE(write(fd, fill, sizeof fill) == (ssize_t)sizeof fill);
    filemap = mmap(NULL, FILEMAP, PROT_READ | PROT_WRITE, MAP_PRIVATE, fd, 0);
    close(fd);
    REQUIRE(block && anon != MAP_FAILED && untouched != MAP_FAILED && filemap != MAP_FAILED);
    memset(block, 'b', BLOCK);
    memset(anon, 'a', ANON);
    const uint64_t before = state();
    const uintptr_t brk_before = (uintptr_t)syscall(SYS_brk, 0);

    fg_rewind *r = fg_rewind_mark((size_t)256 << 20);
#if defined(__SANITIZE_ADDRESS__)
    CHECK(r == NULL, "marked under AddressSanitizer");
    TEST_DONE();
#endif
    REQUIRE(r != NULL, "no mark");
    for (int i = 0; i < 300; i++) {
        scribble((unsigned)i + 1);
        if (state() == before) res->differed = -1; /* the request changed nothing: the test would prove nothing */
        if (fg_rewind_back(r) != 0) res->backs_failed++;
        /* Before they are read: a read maps a dropped page to the zero page. */
        if (i >= 7 && !untouched_kept()) res->dropped++; /* by then each of the 7 pages was written */
        if (state() != before || !untouched_zero()) res->differed++;
        if (!file_again()) res->file_differed++;
        if ((uintptr_t)syscall(SYS_brk, 0) != brk_before) res->break_moved++;
        if (fg_rewind_pages_written(r) > res->pages_max) res->pages_max = fg_rewind_pages_written(r);
        /* The allocator is whole: a block comes and goes. */
        char *p = malloc(100000);
        if (!p) res->malloc_bad++;
        else {
            memset(p, 1, 100000);
            free(p);
        }
    }
    /* A new mapping is a change it cannot undo: refused, and said so. */
    void *extra = mmap(NULL, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    REQUIRE(extra != MAP_FAILED);
    res->refused_mmap = fg_rewind_back(r) == -1;
    munmap(extra, 4096);
    res->still_works = fg_rewind_back(r) == 0 && state() == before;
    fg_rewind_free(r);

    /* Checked once no rewind to that mark can put their failures back. */
    CHECK(res->backs_failed == 0, "%d rewinds failed", res->backs_failed);
    CHECK(res->differed == 0, "the memory differed after %d of 300 rewinds (-1: a request changed nothing)",
          res->differed);
    CHECK(res->file_differed == 0, "the file's private mapping did not read as the file after %d rewinds",
          res->file_differed);
    CHECK(res->dropped == 0, "untouched anonymous pages were dropped, not zeroed, in %d rewinds", res->dropped);
    CHECK(res->break_moved == 0, "the break was not put back %d times", res->break_moved);
    CHECK(res->malloc_bad == 0);
    /* At least the pages of table, block and anon; the grown heap is cut off, not written. */
    CHECK(res->pages_max >= 14 && res->pages_max < 1000, "%zu pages written back", res->pages_max);
    CHECK(res->refused_mmap, "a rewind over a new mapping succeeded");
    CHECK(res->still_works, "the mapping gone, the rewind failed or left the memory changed");

    /* More to copy, or far more to look over, than the caller allows:
     * refused. */
    CHECK(fg_rewind_mark(64 << 10) == NULL, "a mark over its limit");
    CHECK(fg_rewind_mark(UNTOUCHED / (2 * FG_REWIND_SPAN_PER_COPY)) == NULL,
          "a mark of %zu MB of mappings with a copy limit of %zu MB", UNTOUCHED >> 20,
          UNTOUCHED / (2 * FG_REWIND_SPAN_PER_COPY) >> 20);

    /* A fresh mark after all that works as the first did. */
    fg_rewind *again = fg_rewind_mark((size_t)256 << 20);
    REQUIRE(again != NULL);
    scribble(99);
    CHECK(fg_rewind_back(again) == 0 && state() == before);
    fg_rewind_free(again);
    free(block);
    munmap(anon, ANON);
    munmap(untouched, UNTOUCHED);
    munmap(filemap, FILEMAP);
    munmap(res, sizeof *res);
    TEST_DONE();
}
