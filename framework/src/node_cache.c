#define _DEFAULT_SOURCE /* MAP_POPULATE */
#define _POSIX_C_SOURCE 200809L
#include "fg_node_cache.h"
#include "fg_fs.h"
#include "fg_buffer.h"
#include "fg_buffer_io.h"
#include "fg_error.h"
#include "fg_host.h"

#include <ctype.h>
#include <facegraph/fg_file.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

struct fg_node_cache {
    char *dir;
    uint64_t max_bytes;
    uint64_t written;
    int dir_made;
};

fg_node_cache *fg_node_cache_new(const char *dir, uint64_t max_bytes) {
    fg_node_cache *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->dir = fg_strdup(dir);
    if (!c->dir) {
        free(c);
        return NULL;
    }
    c->max_bytes = max_bytes;
    return c;
}

void fg_node_cache_free(fg_node_cache *c) {
    if (!c) return;
    free(c->dir);
    free(c);
}

const char *fg_node_cache_dir(const fg_node_cache *c) { return c->dir; }

uint64_t fg_node_cache_written(const fg_node_cache *c) { return c->written; }

int fg_node_warnings_add(fg_node_warnings *w, const char *msg) {
    if (w->count == w->cap) {
        size_t cap = w->cap ? w->cap * 2 : 4;
        char **n = realloc(w->items, cap * sizeof *n);
        if (!n) return -1;
        w->items = n;
        w->cap = cap;
    }
    char *s = fg_strdup(msg);
    if (!s) return -1;
    w->items[w->count++] = s;
    return 0;
}

void fg_node_warnings_free(fg_node_warnings *w) {
    for (size_t i = 0; i < w->count; i++) free(w->items[i]);
    free(w->items);
    memset(w, 0, sizeof *w);
}

static char *entry_path(const fg_node_cache *c, uint64_t key) {
    return fg_strfmt("%s/%016llx.fgn", c->dir, (unsigned long long)key);
}

int fg_node_cache_has(const fg_node_cache *c, uint64_t key) {
    char *path = entry_path(c, key);
    int there = path && access(path, F_OK) == 0;
    free(path);
    return there;
}

/* The whole file mapped read-only, its pages populated in one call (free
 * with munmap): on a virtual machine, reading a megabyte into fresh memory
 * cost more than its checksum and decoding together, as every new page
 * faults.  Cache files are only ever replaced by a rename, never rewritten
 * in place, so the mapping stays whole while it is read. */
static unsigned char *map_all(const char *path, size_t *len, int *missing) {
    *missing = 0;
    int fd = fg_file_open_read(path, NULL, NULL);
    if (fd < 0) {
        *missing = errno == ENOENT;
        return NULL;
    }
    struct stat st;
    unsigned char *data = NULL;
    if (fstat(fd, &st) || !S_ISREG(st.st_mode) || st.st_size <= 0 || (uint64_t)st.st_size > FG_BUFFER_MAX_ALLOC)
        goto done;
    void *p = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) data = p, *len = (size_t)st.st_size;
done:
    close(fd);
    return data;
}

#define REFUSE(...)                           \
    do {                                      \
        snprintf(why, why_size, __VA_ARGS__); \
        goto miss;                            \
    } while (0)

int fg_node_cache_load(fg_node_cache *c, uint64_t key, const char *type, size_t n, const fg_plan_port *ports,
                       fg_buffer **out, fg_node_warnings *warnings, fg_file_deps *deps, char *why_arg,
                       size_t why_size_arg) {
    char why_local[8];
    char *why = why_arg ? why_arg : why_local;
    size_t why_size = why_arg ? why_size_arg : sizeof why_local;
    why[0] = 0;
    memset(out, 0, n * sizeof *out);
    char *path = entry_path(c, key);
    size_t len = 0;
    int missing = 0;
    unsigned char *data = path ? map_all(path, &len, &missing) : NULL;
    char *port = NULL, *stored_type = NULL;
    if (!data) {
        if (!missing) REFUSE("cannot read %s", path ? path : "the cache file");
        goto miss;
    }
    if (len < 4) REFUSE("truncated header");
    fg_reader r = {data, len - 4, 0};
    unsigned char magic[4];
    uint32_t format, count, nwarn;
    uint64_t k;
    if (fg_read_bytes(&r, magic, 4) || fg_read_u32(&r, &format)) REFUSE("truncated header");
    if (memcmp(magic, "FGNC", 4) != 0) REFUSE("not a node cache file");
    if (format != FG_NODE_CACHE_FORMAT) REFUSE("format %u, this build reads %d", format, FG_NODE_CACHE_FORMAT);
    if (fg_read_u64(&r, &k) || fg_read_str_alloc(&r, &stored_type, 256) || fg_read_u32(&r, &count) ||
        fg_read_u32(&r, &nwarn))
        REFUSE("truncated header");
    if (k != key) REFUSE("holds key %016llx", (unsigned long long)k);
    if (!stored_type || strcmp(stored_type, type) != 0)
        REFUSE("holds a %s node's outputs, not %s's", stored_type ? stored_type : "(no type)", type);
    if (count != n) REFUSE("%u outputs, the node has %zu", count, n);
    if (nwarn > r.left / 8) REFUSE("bad warning count %u", nwarn);
    for (uint32_t i = 0; i < nwarn; i++) {
        char *w;
        if (fg_read_str_alloc(&r, &w, 1 << 16)) REFUSE("truncated warnings");
        int bad = !w || fg_node_warnings_add(warnings, w);
        free(w);
        if (bad) REFUSE("bad warning %u", i);
    }
    uint32_t ndeps;
    if (fg_read_u32(&r, &ndeps) || ndeps > r.left / 12) REFUSE("truncated file list");
    for (uint32_t i = 0; i < ndeps; i++) {
        char *f;
        uint64_t id;
        if (fg_read_str_alloc(&r, &f, 1 << 16) || fg_read_u64(&r, &id)) REFUSE("truncated file list");
        int bad = !f || fg_file_deps_push(deps, f, id);
        free(f);
        if (bad) REFUSE("bad file %u", i);
    }
    uint32_t crc = fg_crc32(data, (size_t)(r.p - data));
    for (size_t o = 0; o < n; o++) {
        const unsigned char *at = r.p;
        if (fg_read_str_alloc(&r, &port, 256) || !port) REFUSE("truncated at output %zu", o);
        crc = fg_crc32_update(crc, at, (size_t)(r.p - at));
        if (strcmp(port, ports[o].id) != 0) REFUSE("output %zu is \"%s\", the node's is \"%s\"", o, port, ports[o].id);
        free(port);
        port = NULL;
        size_t used = 0;
        char bad[200];
        out[o] = fg_buffer_deserialize(r.p, r.left, &used, bad, sizeof bad);
        if (!out[o]) REFUSE("output \"%s\": %s", ports[o].id, bad);
        if ((int)out[o]->type != ports[o].type)
            REFUSE("output \"%s\" is %s, the port is %s", ports[o].id, fg_type_name((int)out[o]->type),
                   fg_type_name(ports[o].type));
        r.p += used;
        r.left -= used;
    }
    if (r.left) REFUSE("%zu bytes left over", r.left);
    if (crc != (uint32_t)(data[len - 4] | data[len - 3] << 8 | data[len - 2] << 16 | (uint32_t)data[len - 1] << 24))
        REFUSE("checksum mismatch");
    /* The outputs hold only while every file the node read is as it was. */
    const char *changed = fg_file_deps_changed(deps);
    if (changed) REFUSE("%s changed since", changed);
    if (data) munmap(data, len);
    free(stored_type);
    /* Recently used: what eviction goes by (atime is often not kept). */
    utimensat(AT_FDCWD, path, NULL, 0);
    free(path);
    return 0;
miss:
    free(port);
    free(stored_type);
    if (data) munmap(data, len);
    free(path);
    for (size_t o = 0; o < n; o++) {
        fg_buffer_free(out[o]);
        out[o] = NULL;
    }
    fg_node_warnings_free(warnings);
    fg_file_deps_free(deps);
    return -1;
}

#undef REFUSE
#define REFUSE(...)                           \
    do {                                      \
        snprintf(why, why_size, __VA_ARGS__); \
        goto done;                            \
    } while (0)

int fg_node_cache_store(fg_node_cache *c, uint64_t key, const char *type, size_t n, const fg_plan_port *ports,
                        fg_buffer *const *out, const fg_node_warnings *warnings, const fg_file_deps *deps, char *why,
                        size_t why_size) {
    fg_bytes b = {0};
    char *path = NULL;
    fg_files_out file = {0};
    void *tracked = NULL; /* removed by the runner's SIGTERM handler while it exists */
    int rc = -1;
    /* The outputs' own sizes and a little for the headers: a clip-sized
     * record is built in place instead of being copied as it grows. */
    size_t estimate = 4096;
    for (size_t o = 0; o < n; o++) estimate += fg_buffer_bytes(out[o]) + 256;
    fg_bytes_reserve(&b, estimate);
    fg_bytes_put(&b, "FGNC", 4);
    fg_bytes_u32(&b, FG_NODE_CACHE_FORMAT);
    fg_bytes_u64(&b, key);
    fg_bytes_str(&b, type);
    fg_bytes_u32(&b, (uint32_t)n);
    fg_bytes_u32(&b, (uint32_t)warnings->count);
    for (size_t i = 0; i < warnings->count; i++) fg_bytes_str(&b, warnings->items[i]);
    fg_bytes_u32(&b, (uint32_t)deps->count);
    for (size_t i = 0; i < deps->count; i++) {
        fg_bytes_str(&b, deps->items[i].path);
        fg_bytes_u64(&b, deps->items[i].identity);
    }
    uint32_t crc = b.failed ? 0 : fg_crc32(b.data, b.len);
    for (size_t o = 0; o < n && !b.failed; o++) {
        size_t at = b.len;
        fg_bytes_str(&b, ports[o].id);
        if (!b.failed) crc = fg_crc32_update(crc, b.data + at, b.len - at);
        if (fg_buffer_serialize(out[o], &b)) REFUSE("cannot serialize output \"%s\"", ports[o].id);
    }
    fg_bytes_u32(&b, crc);
    if (b.failed) REFUSE("out of memory");
    if (b.len > c->max_bytes) REFUSE("%zu bytes is more than the cache's budget", b.len);
    if (!c->dir_made) {
        if (fg_mkdirs(c->dir)) REFUSE("cannot create %s: %s", c->dir, strerror(errno));
        c->dir_made = 1;
    }
    path = entry_path(c, key);
    if (!path) REFUSE("out of memory");
    if (fg_files_begin(&file, path, 0644, why, why_size)) goto done;
    tracked = fg_fs_track_temp(file.tmp_path);
    if (fwrite(b.data, 1, b.len, file.f) != b.len) REFUSE("cannot write %s: %s", file.tmp_path, strerror(errno));
    if (fg_files_commit(&file, 0, why, why_size)) goto done;
    c->written += b.len;
    rc = 0;
done:
    fg_files_abort(&file);
    fg_fs_forget_temp(tracked);
    free(path);
    fg_bytes_free(&b);
    return rc;
}

typedef struct file_info {
    char *name;
    uint64_t size;
    struct timespec used;
} file_info;

static int older_first(const void *a, const void *b) {
    const file_info *x = a, *y = b;
    if (x->used.tv_sec != y->used.tv_sec) return x->used.tv_sec < y->used.tv_sec ? -1 : 1;
    if (x->used.tv_nsec != y->used.tv_nsec) return x->used.tv_nsec < y->used.tv_nsec ? -1 : 1;
    return strcmp(x->name, y->name);
}

static int is_entry_name(const char *s) {
    for (int i = 0; i < 16; i++)
        if (!isxdigit((unsigned char)s[i])) return 0;
    return strcmp(s + 16, ".fgn") == 0;
}

/* A temporary file of an entry, as fg_files_begin names them. */
static int is_tmp_name(const char *s) {
    long pid;
    char target[32];
    return fg_files_temp_pid(s, &pid, target, sizeof target) && is_entry_name(target);
}

/* The directory's total as the last evict left it, and when the last full
 * scan was, kept in a note beside the entries: a run that adds less than
 * the budget has left then skips the scan (a stat of every entry, which
 * grows with the cache).  The note is an estimate (concurrent runners may
 * each add to the same old total, an overwritten entry counts twice), so
 * the directory is scanned again, and the note corrected, when it is
 * missing or damaged, when the estimate reaches the budget, and an hour
 * after the last scan (which also clears abandoned temporary files). */
#define USAGE_NOTE ".usage"
#define USAGE_NOTE_BYTES 42 /* "%020llu %020llu\n" */
#define RESCAN_SECONDS 3600

static int read_usage(const fg_node_cache *c, uint64_t *total, uint64_t *scanned) {
    char *path = fg_strfmt("%s/" USAGE_NOTE, c->dir), buf[USAGE_NOTE_BYTES + 1];
    int fd = path ? open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC) : -1;
    free(path);
    if (fd < 0) return -1;
    ssize_t n = read(fd, buf, sizeof buf);
    close(fd);
    if (n != USAGE_NOTE_BYTES || buf[20] != ' ' || buf[41] != '\n') return -1;
    for (int i = 0; i < 41; i++)
        if (i != 20 && !isdigit((unsigned char)buf[i])) return -1;
    buf[20] = buf[41] = 0;
    *total = strtoull(buf, NULL, 10);
    *scanned = strtoull(buf + 21, NULL, 10);
    return 0;
}

/* Best effort: without the note the next evict scans. */
static void write_usage(const fg_node_cache *c, uint64_t total, uint64_t scanned) {
    char *path = fg_strfmt("%s/" USAGE_NOTE, c->dir), buf[USAGE_NOTE_BYTES + 1];
    int fd = path ? open(path, O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644) : -1;
    free(path);
    if (fd < 0) return;
    snprintf(buf, sizeof buf, "%020llu %020llu\n", (unsigned long long)total, (unsigned long long)scanned);
    if (pwrite(fd, buf, USAGE_NOTE_BYTES, 0) != USAGE_NOTE_BYTES) { /* a torn note reads as damaged */
    }
    close(fd);
}

int fg_node_cache_dir_used(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return 0;
    struct dirent *e;
    int used = 0;
    while (!used && (e = readdir(d))) used = is_entry_name(e->d_name);
    closedir(d);
    return used;
}

uint64_t fg_node_cache_evict(fg_node_cache *c) {
    uint64_t written = c->written, noted, scanned;
    c->written = 0;
    time_t now = time(NULL);
    if (read_usage(c, &noted, &scanned) == 0 && scanned <= (uint64_t)now && (uint64_t)now - scanned < RESCAN_SECONDS &&
        noted <= c->max_bytes && written <= c->max_bytes - noted) {
        write_usage(c, noted + written, scanned);
        return noted + written;
    }
    DIR *d = opendir(c->dir);
    if (!d) return 0;
    file_info *files = NULL;
    size_t count = 0, cap = 0;
    uint64_t total = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        int entry = is_entry_name(e->d_name), tmp = !entry && is_tmp_name(e->d_name);
        if (!entry && !tmp) continue;
        char *path = fg_strfmt("%s/%s", c->dir, e->d_name);
        struct stat st;
        if (!path || lstat(path, &st) || !S_ISREG(st.st_mode)) {
            free(path);
            continue;
        }
        if (tmp) {
            /* A writer that died between create and rename. */
            if (st.st_mtim.tv_sec + 3600 < now) unlink(path);
            free(path);
            continue;
        }
        if (count == cap) {
            size_t nc = cap ? cap * 2 : 64;
            file_info *nf = realloc(files, nc * sizeof *nf);
            if (!nf) {
                free(path);
                break;
            }
            files = nf;
            cap = nc;
        }
        files[count].name = path;
        files[count].size = (uint64_t)st.st_size;
        files[count].used = st.st_mtim;
        count++;
        total += (uint64_t)st.st_size;
    }
    closedir(d);
    if (total > c->max_bytes) {
        qsort(files, count, sizeof *files, older_first);
        for (size_t i = 0; i < count && total > c->max_bytes; i++)
            if (unlink(files[i].name) == 0 || errno == ENOENT) total -= files[i].size;
    }
    for (size_t i = 0; i < count; i++) free(files[i].name);
    free(files);
    write_usage(c, total, (uint64_t)now);
    return total;
}

int fg_node_cache_parse_size(const char *s, uint64_t *bytes) {
    if (!s || !isdigit((unsigned char)s[0])) return -1;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno) return -1;
    int shift = 0;
    switch (tolower((unsigned char)*end)) {
    case 'k': shift = 10; break;
    case 'm': shift = 20; break;
    case 'g': shift = 30; break;
    case 't': shift = 40; break;
    default: break;
    }
    if (shift) {
        end++;
        if (*end == 'i') end++;
        if (*end == 'B' || *end == 'b') end++;
    } else if (*end == 'B' || *end == 'b') {
        end++;
    }
    if (*end) return -1;
    if (shift && v > (UINT64_MAX >> shift)) return -1;
    *bytes = (uint64_t)v << shift;
    return 0;
}

char *fg_node_cache_default_dir(void) {
    char *base = fg_host_cache_dir_path();
    char *dir = base ? fg_strfmt("%s/nodes", base) : NULL;
    free(base);
    return dir;
}

int fg_node_cache_env_max(uint64_t *bytes) {
    const char *e = getenv("FACEGRAPH_CACHE_MAX");
    if (!e || !*e) {
        *bytes = FG_NODE_CACHE_DEFAULT_MAX;
        return 0;
    }
    return fg_node_cache_parse_size(e, bytes);
}
