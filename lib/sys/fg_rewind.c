/* fg_rewind — put a process's memory back as it was (fg_rewind.h).
 *
 * The mark lives in one anonymous mapping of its own, outside what it
 * copies: the mappings as /proc/self/maps listed them, the runs of pages
 * and the copy of those that had memory (/proc/self/pagemap says which:
 * a thread's stack or an allocator's arena is mostly untouched, and
 * copying it would touch it all).  Nothing here allocates or uses stdio,
 * so that a rewind touches no memory it is putting back but its own. */
#define _GNU_SOURCE /* MAP_ANONYMOUS, SYS_brk */
#include "fg_rewind.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#define MAPS_MAX ((size_t)256 << 10)
#define RUNS_MAX 32768
#define PAGEMAP_CHUNK 4096 /* entries read at a time */
/* The part of the stack just below the marking frame that is left alone:
 * fg_rewind_back's own frames are there while it writes. */
#define STACK_MARGIN ((uintptr_t)16 << 10)
/* /proc/self/pagemap: the page is in memory, or in swap. */
#define PAGE_PRESENT (1ull << 63)
#define PAGE_SWAPPED (1ull << 62)

/* A run of pages of one private writable mapping: copied (it had pages at
 * the mark), or empty then (untouched: it must read as zeros, or as the
 * file, again). */
typedef struct run {
    uintptr_t lo, hi;
    size_t at;     /* offset of its copy from the mark's start (planning: 1); 0: empty at the mark */
    int anonymous; /* no file under it: an empty page got since is zeroed, not dropped */
} run;

struct fg_rewind {
    size_t bytes; /* of this mapping */
    size_t page;
    uintptr_t brk;      /* the heap's break at the mark */
    uintptr_t stack_sp; /* in the marking frame */
    size_t pages_written;
    size_t span; /* bytes in all runs: what a rewind looks at */
    size_t maps_len, nruns;
    char maps[MAPS_MAX]; /* /proc/self/maps at the mark */
    char now[MAPS_MAX];  /* and at a rewind */
    uint64_t entries[PAGEMAP_CHUNK];
    run runs[RUNS_MAX];
};

static uintptr_t break_now(void) { return (uintptr_t)syscall(SYS_brk, 0); }

/* /proc/self/maps into buf: its length, or 0 when it cannot be read whole. */
static size_t read_maps(char *buf, size_t cap) {
    int fd = open("/proc/self/maps", O_RDONLY | O_CLOEXEC);
    if (fd < 0) return 0;
    size_t n = 0;
    for (;;) {
        if (n == cap) {
            n = 0; /* too many mappings */
            break;
        }
        ssize_t k = read(fd, buf + n, cap - n);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) n = 0;
        if (k <= 0) break;
        n += (size_t)k;
    }
    close(fd);
    return n;
}

/* The pagemap entries of the pages from a towards hi, at most
 * PAGEMAP_CHUNK of them, into r->entries: how many, or 0 when they
 * cannot be read. */
static size_t read_entries(fg_rewind *r, int pagemap, uintptr_t a, uintptr_t hi) {
    const size_t count = (hi - a) / r->page < PAGEMAP_CHUNK ? (hi - a) / r->page : PAGEMAP_CHUNK;
    size_t want = count * sizeof *r->entries, got = 0;
    off_t at = (off_t)(a / r->page * sizeof *r->entries);
    while (got < want) {
        ssize_t k = pread(pagemap, (char *)r->entries + got, want - got, at + (off_t)got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return 0;
        got += (size_t)k;
    }
    return count;
}

static uintptr_t hex(const char **p) {
    uintptr_t v = 0;
    for (;; (*p)++) {
        char c = **p;
        unsigned d = c >= '0' && c <= '9' ? (unsigned)(c - '0') : c >= 'a' && c <= 'f' ? (unsigned)(c - 'a' + 10) : 16;
        if (d == 16) return v;
        v = v * 16 + d;
    }
}

/* One line of the maps: "lo-hi perms offset dev inode name". */
typedef struct mapping {
    uintptr_t lo, hi;
    int private_writable, anonymous; /* anonymous: inode 0 */
    const char *line, *end;          /* the line, without its newline */
} mapping;

/* The mapping at *p (advanced past its line): 0, or -1 at the end. */
static int next_mapping(const char **p, const char *end, mapping *m) {
    if (*p >= end) return -1;
    const char *s = *p, *nl = memchr(s, '\n', (size_t)(end - s));
    if (!nl) nl = end;
    m->line = s;
    m->end = nl;
    m->lo = hex(&s);
    if (*s == '-') s++;
    m->hi = hex(&s);
    if (*s == ' ') s++;
    m->private_writable = nl - s >= 4 && s[0] == 'r' && s[1] == 'w' && s[3] == 'p';
    /* Past the perms, the offset and the device: the inode. */
    for (int field = 0; field < 3 && s < nl; field++) {
        while (s < nl && *s != ' ') s++;
        while (s < nl && *s == ' ') s++;
    }
    m->anonymous = s < nl && *s == '0' && (s + 1 == nl || s[1] == ' ');
    *p = nl < end ? nl + 1 : end;
    return 0;
}

/* The lines of a and b are the same, but for the one holding the stack
 * (which may grow). */
static int same_mappings(const char *a, size_t na, const char *b, size_t nb, uintptr_t sp) {
    const char *pa = a, *pb = b, *ea = a + na, *eb = b + nb;
    mapping ma, mb;
    for (;;) {
        int ga, gb;
        while ((ga = next_mapping(&pa, ea, &ma)) == 0 && ma.lo <= sp && sp < ma.hi) {}
        while ((gb = next_mapping(&pb, eb, &mb)) == 0 && mb.lo <= sp && sp < mb.hi) {}
        if (ga || gb) return ga && gb;
        if (ma.end - ma.line != mb.end - mb.line || memcmp(ma.line, mb.line, (size_t)(ma.end - ma.line)) != 0) return 0;
    }
}

#if FG_REWIND_AVAILABLE /* what only a mark uses */
/* Add the runs of [lo, hi): pages with memory then are copied (at is set
 * later), the others noted empty.  The bytes to copy, or (size_t)-1. */
static size_t add_runs(fg_rewind *r, int pagemap, uintptr_t lo, uintptr_t hi, int anonymous) {
    size_t copied = 0;
    for (uintptr_t a = lo; a < hi;) {
        const size_t count = read_entries(r, pagemap, a, hi);
        if (!count) return (size_t)-1;
        for (size_t i = 0; i < count; i++, a += r->page) {
            const int full = (r->entries[i] & (PAGE_PRESENT | PAGE_SWAPPED)) != 0;
            run *last = r->nruns ? &r->runs[r->nruns - 1] : NULL;
            if (last && last->hi == a && (last->at != 0) == full && last->anonymous == anonymous) {
                last->hi += r->page;
            } else {
                if (r->nruns == RUNS_MAX) return (size_t)-1;
                r->runs[r->nruns++] = (run){a, a + r->page, full, anonymous};
            }
            if (full) copied += r->page;
        }
    }
    return copied;
}

/* The runs to keep, from r->maps: every private writable mapping less
 * [skip_lo, skip_hi) (the mark itself), and of the stack only what lies
 * below the marking frame.  The bytes to copy, or (size_t)-1. */
static size_t plan(fg_rewind *r, uintptr_t skip_lo, uintptr_t skip_hi) {
    int pagemap = open("/proc/self/pagemap", O_RDONLY | O_CLOEXEC);
    if (pagemap < 0) return (size_t)-1;
    const char *p = r->maps;
    mapping m;
    size_t total = 0;
    uintptr_t below = (r->stack_sp - STACK_MARGIN) & ~(uintptr_t)(r->page - 1);
    r->nruns = 0;
    r->span = 0;
    while (total != (size_t)-1 && next_mapping(&p, r->maps + r->maps_len, &m) == 0) {
        if (!m.private_writable) continue;
        uintptr_t lo = m.lo, hi = m.hi;
        if (lo <= r->stack_sp && r->stack_sp < hi) hi = below > lo ? below : lo;
        uintptr_t parts[2][2] = {{lo, hi < skip_lo ? hi : skip_lo}, {lo > skip_hi ? lo : skip_hi, hi}};
        for (int i = 0; i < 2 && total != (size_t)-1; i++) {
            if (parts[i][0] >= parts[i][1]) continue;
            size_t k = add_runs(r, pagemap, parts[i][0], parts[i][1], m.anonymous);
            total = k == (size_t)-1 ? k : total + k;
            r->span += parts[i][1] - parts[i][0];
        }
    }
    close(pagemap);
    return total;
}

static void *map_anon(size_t bytes) {
    void *p = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    return p == MAP_FAILED ? NULL : p;
}

/* Read the maps and plan the runs into r, which spans [r, r + bytes). */
static size_t look(fg_rewind *r, size_t bytes, uintptr_t sp, size_t page) {
    r->bytes = bytes;
    r->page = page;
    r->stack_sp = sp;
    r->brk = break_now();
    r->maps_len = read_maps(r->maps, MAPS_MAX);
    return r->maps_len ? plan(r, (uintptr_t)r, (uintptr_t)r + bytes) : (size_t)-1;
}
#endif

fg_rewind *fg_rewind_mark(size_t max_copy) {
#if !FG_REWIND_AVAILABLE
    (void)max_copy;
    return NULL;
#else
    volatile char here = 0;
    const uintptr_t sp = (uintptr_t)&here;
    const long pg = sysconf(_SC_PAGESIZE);
    if (pg <= 0) return NULL;
    const size_t page = (size_t)pg, head = (sizeof(fg_rewind) + page - 1) & ~(page - 1);
    /* Sized from a first look; the mark's own mapping may join a
     * neighbour's, and pages come and go, so look again once it exists. */
    fg_rewind *probe = map_anon(head);
    if (!probe) return NULL;
    size_t want = look(probe, head, sp, page);
    const size_t span = probe->span;
    munmap(probe, head);
    if (span / FG_REWIND_SPAN_PER_COPY > max_copy) return NULL;
    for (int attempt = 0; attempt < 3 && want != (size_t)-1 && want <= max_copy; attempt++) {
        const size_t bytes = head + want + 64 * page;
        fg_rewind *r = map_anon(bytes);
        if (!r) return NULL;
        size_t total = look(r, bytes, sp, page);
        if (total != (size_t)-1 && total <= bytes - head) {
            /* The copy's pages in one call rather than a fault each: a
             * fresh process pays dearly for every page it touches first. */
#ifdef MADV_POPULATE_WRITE
            if (total) (void)madvise((char *)r + head, total, MADV_POPULATE_WRITE);
#endif
            size_t at = head;
            for (size_t i = 0; i < r->nruns; i++) {
                if (!r->runs[i].at) continue;
                r->runs[i].at = at;
                memcpy((char *)r + at, (const void *)r->runs[i].lo, r->runs[i].hi - r->runs[i].lo);
                at += r->runs[i].hi - r->runs[i].lo;
            }
            return r;
        }
        munmap(r, bytes);
        want = total;
    }
    return NULL;
#endif
}

/* Put back the pages an empty run has got since the mark: 0, or -1.
 * Anonymous ones are zeroed, which is what they would read as dropped,
 * and they stay: the next request that writes them takes no fault (a
 * fault costs a hundred times the zeroing).  A file's are dropped: they
 * read as the file again. */
static int empty_again(fg_rewind *r, int pagemap, const run *e) {
    for (uintptr_t a = e->lo; a < e->hi;) {
        const size_t count = read_entries(r, pagemap, a, e->hi);
        if (!count) return -1;
        for (size_t i = 0; i < count;) {
            if (!(r->entries[i] & (PAGE_PRESENT | PAGE_SWAPPED))) {
                i++;
                continue;
            }
            size_t j = i;
            while (j < count && (r->entries[j] & (PAGE_PRESENT | PAGE_SWAPPED))) j++;
            void *at = (void *)(a + i * r->page);
            if (e->anonymous) memset(at, 0, (j - i) * r->page);
            else if (madvise(at, (j - i) * r->page, MADV_DONTNEED) != 0) return -1;
            r->pages_written += j - i;
            i = j;
        }
        a += count * r->page;
    }
    return 0;
}

int fg_rewind_back(fg_rewind *r) {
    r->pages_written = 0;
    /* The break first: the heap's pages then match the mark's, and the
     * C library's own note of the break is put back with its data. */
    if (break_now() != r->brk && (uintptr_t)syscall(SYS_brk, r->brk) != r->brk) return -1;
    size_t n = read_maps(r->now, MAPS_MAX);
    if (!n || !same_mappings(r->maps, r->maps_len, r->now, n, r->stack_sp)) return -1;
    int pagemap = open("/proc/self/pagemap", O_RDONLY | O_CLOEXEC);
    if (pagemap < 0) return -1;
    int rc = 0;
    for (size_t i = 0; i < r->nruns && rc == 0; i++) {
        const run *u = &r->runs[i];
        if (!u->at) {
            rc = empty_again(r, pagemap, u);
            continue;
        }
        char *p = (char *)u->lo;
        const char *copy = (const char *)r + u->at;
        for (size_t off = 0, len = u->hi - u->lo; off < len; off += r->page) {
            if (memcmp(p + off, copy + off, r->page) == 0) continue;
            memcpy(p + off, copy + off, r->page);
            r->pages_written++;
        }
    }
    close(pagemap);
    return rc;
}

size_t fg_rewind_pages_written(const fg_rewind *r) { return r->pages_written; }

void fg_rewind_free(fg_rewind *r) {
    if (r) munmap(r, r->bytes);
}
