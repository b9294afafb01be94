#define _GNU_SOURCE /* dladdr */
#include "fg_deform_cache.h"
#include "fg_files.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char magic[8] = {'F', 'G', 'D', 'W', 'T', 'S', '0', '1'};

typedef struct header {
    char magic[8];
    uint64_t key, V, K, nnz;
    double c, p, radius, fade;
    float lin[9];
    uint32_t pad;
} header;

static uint64_t mix(uint64_t x, uint64_t v) {
    x ^= v + 0x9e3779b97f4a7c15ull + (x << 6) + (x >> 2);
    return x * 0xff51afd7ed558ccdull;
}

uint64_t fg_deform_cache_key(uint64_t key) {
    Dl_info info;
    struct stat st;
    if (dladdr((void *)fg_deform_cache_key, &info) && info.dli_fname && stat(info.dli_fname, &st) == 0) {
        key = mix(key, (uint64_t)st.st_size);
        key = mix(key, (uint64_t)st.st_mtim.tv_sec * 1000000000ull + (uint64_t)st.st_mtim.tv_nsec);
        key = mix(key, (uint64_t)st.st_ino);
    }
    return key;
}

#define WEIGHTS_KIND "deform-weights"
#define SHAPES_KIND "deform-shapes"

/* <dir>/<kind>/<key>.bin */
static void entry_path(char *buf, size_t n, const char *dir, const char *kind, uint64_t key) {
    snprintf(buf, n, "%s/%s/%016llx.bin", dir, kind, (unsigned long long)key);
}

static const char shapes_magic[8] = {'F', 'G', 'D', 'S', 'H', 'P', '0', '1'};

typedef struct shapes_header {
    char magic[8];
    uint64_t key, V, J, n_coef, n_region;
} shapes_header;

/* Read exactly bytes into p (straight from the file: no stdio copy). */
static int read_exact(int fd, void *p, size_t bytes) {
    char *at = p;
    while (bytes) {
        ssize_t n = read(fd, at, bytes);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return -1;
        at += n, bytes -= (size_t)n;
    }
    return 0;
}

/* ---- the last entries of this process ---------------------------------
 *
 * A batch worker runs the same graph line after line: every line's
 * deformer reads the same two entries back (3.4 MB, every value checked
 * again).  The last of each kind read or written stays in memory, and a
 * load of the same key from the same folder copies it.  A key names what
 * an entry is made from, so the copy is what the file holds. */
typedef struct last_entry {
    char dir[4096];
    uint64_t key;
    size_t sizes[4]; /* weights: V, K; shapes: V, J, n_coef, n_region */
    void *data;      /* the arrays one after the other */
    size_t bytes;
} last_entry;

static pthread_mutex_t last_lock = PTHREAD_MUTEX_INITIALIZER;
static last_entry last_weights, last_shapes;

/* When the plugin is unloaded: its memory would otherwise stay, held by
 * nothing. */
__attribute__((destructor)) static void last_free(void) {
    free(last_weights.data);
    free(last_shapes.data);
    last_weights.data = last_shapes.data = NULL;
}

static int is_last(const last_entry *e, const char *dir, uint64_t key, const size_t sizes[4]) {
    return e->data && e->key == key && strcmp(e->dir, dir) == 0 && memcmp(e->sizes, sizes, sizeof e->sizes) == 0;
}

/* Make the arrays parts[0 .. n) (lens in bytes) the last entry of e. */
static void keep_last(last_entry *e, const char *dir, uint64_t key, const size_t sizes[4], const void *const *parts,
                      const size_t *lens, size_t n) {
    size_t bytes = 0;
    for (size_t i = 0; i < n; i++) bytes += lens[i];
    char *data = strlen(dir) < sizeof e->dir ? malloc(bytes ? bytes : 1) : NULL;
    if (!data) return;
    for (size_t i = 0, at = 0; i < n; at += lens[i], i++)
        if (lens[i]) memcpy(data + at, parts[i], lens[i]); /* an empty part may be NULL */
    pthread_mutex_lock(&last_lock);
    free(e->data);
    snprintf(e->dir, sizeof e->dir, "%s", dir);
    e->key = key;
    memcpy(e->sizes, sizes, sizeof e->sizes);
    e->data = data;
    e->bytes = bytes;
    pthread_mutex_unlock(&last_lock);
}

/* Copy the last entry of e, when it is dir's key with these sizes, into
 * parts[0 .. n): 0, or -1. */
static int take_last(const last_entry *e, const char *dir, uint64_t key, const size_t sizes[4], void *const *parts,
                     const size_t *lens, size_t n) {
    int rc = -1;
    pthread_mutex_lock(&last_lock);
    if (is_last(e, dir, key, sizes)) {
        for (size_t i = 0, at = 0; i < n; at += lens[i], i++)
            if (lens[i]) memcpy(parts[i], (const char *)e->data + at, lens[i]);
        rc = 0;
    }
    pthread_mutex_unlock(&last_lock);
    return rc;
}

static int all_finite(const float *x, size_t n) {
    int ok = 1;
    for (size_t i = 0; i < n; i++) ok &= isfinite(x[i]) != 0; /* no branch per value */
    return ok;
}

int fg_deform_shapes_load(const char *dir, uint64_t key, size_t V, size_t J, float *shapes, size_t n_coef, float *coef,
                          size_t n_region, int32_t *region) {
    if (!dir || !*dir) return -1;
    const size_t sizes[4] = {V, J, n_coef, n_region};
    void *const parts[3] = {shapes, coef, region};
    const size_t lens[3] = {J * 3 * V * sizeof *shapes, n_coef * sizeof *coef, n_region * sizeof *region};
    if (take_last(&last_shapes, dir, key, sizes, parts, lens, 3) == 0) return 0;
    char path[4200];
    entry_path(path, sizeof path, dir, SHAPES_KIND, key);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return -1;
    shapes_header h;
    struct stat st;
    size_t floats = J * 3 * V;
    uint64_t bytes = sizeof h + (uint64_t)floats * sizeof *shapes + n_coef * sizeof *coef + n_region * sizeof *region;
    int ok = fstat(fd, &st) == 0 && (uint64_t)st.st_size == bytes && read_exact(fd, &h, sizeof h) == 0 &&
             memcmp(h.magic, shapes_magic, sizeof shapes_magic) == 0 && h.key == key && h.V == V && h.J == J &&
             h.n_coef == n_coef && h.n_region == n_region && read_exact(fd, shapes, floats * sizeof *shapes) == 0 &&
             read_exact(fd, coef, n_coef * sizeof *coef) == 0 && read_exact(fd, region, n_region * sizeof *region) == 0;
    close(fd);
    if (!ok || !all_finite(shapes, floats) || !all_finite(coef, n_coef)) return -1;
    utimensat(AT_FDCWD, path, NULL, 0); /* recently used: kept by the pruning */
    keep_last(&last_shapes, dir, key, sizes, (const void *const *)parts, lens, 3);
    return 0;
}

static int read_all(FILE *f, void *p, size_t bytes) { return fread(p, 1, bytes, f) == bytes ? 0 : -1; }

/* Room for x's arrays, V vertices and nnz weights: 0, or -1 with what
 * was allocated left for fg_deform_free. */
static int weights_alloc(fg_deform_weights *x, size_t V, size_t nnz) {
    x->row = malloc((V + 1) * sizeof *x->row);
    x->col = malloc((nnz ? nnz : 1) * sizeof *x->col);
    x->w = malloc((nnz ? nnz : 1) * sizeof *x->w);
    x->rel = malloc((nnz ? nnz : 1) * sizeof *x->rel);
    x->dist = malloc((nnz ? nnz : 1) * sizeof *x->dist);
    x->phi = malloc((V ? V : 1) * sizeof *x->phi);
    return x->row && x->col && x->w && x->rel && x->dist && x->phi ? 0 : -1;
}

/* The weights' arrays and sizes, for the last entry (nnz: w->row[V]). */
static void weights_parts(const fg_deform_weights *w, size_t nnz, void **parts, size_t *lens) {
    size_t V = w->vertex_count;
    void *const p[7] = {(void *)w, w->row, w->col, w->w, w->rel, w->dist, w->phi};
    const size_t l[7] = {sizeof *w,          (V + 1) * sizeof *w->row, nnz * sizeof *w->col,
                         nnz * sizeof *w->w, nnz * sizeof *w->rel,     nnz * sizeof *w->dist,
                         V * sizeof *w->phi};
    memcpy(parts, p, sizeof p);
    memcpy(lens, l, sizeof l);
}

static void keep_weights(const char *dir, uint64_t key, const fg_deform_weights *w) {
    size_t V = w->vertex_count, nnz = w->row[V];
    const size_t sizes[4] = {V, w->marker_count, 0, 0};
    void *parts[7];
    size_t lens[7];
    weights_parts(w, nnz, parts, lens);
    keep_last(&last_weights, dir, key, sizes, (const void *const *)parts, lens, 7);
}

/* The last weights, when they are dir's key for V and K: 0 and *w a copy
 * of its own, or -1. */
static int take_weights(const char *dir, uint64_t key, size_t V, size_t K, fg_deform_weights *w) {
    const size_t sizes[4] = {V, K, 0, 0};
    int rc = -1;
    pthread_mutex_lock(&last_lock);
    if (is_last(&last_weights, dir, key, sizes)) {
        /* The struct first, then its arrays: nnz is what the rest holds. */
        const fg_deform_weights *kept = last_weights.data;
        size_t nnz = (last_weights.bytes - sizeof *kept - (V + 1) * sizeof *kept->row - V * sizeof *kept->phi) /
                     (sizeof *kept->col + sizeof *kept->w + sizeof *kept->rel + sizeof *kept->dist);
        fg_deform_weights x = *kept; /* its sizes and scalars; the arrays are made anew */
        void *parts[7];
        size_t lens[7];
        if (weights_alloc(&x, V, nnz) == 0) {
            weights_parts(&x, nnz, parts, lens);
            for (size_t i = 1, at = lens[0]; i < 7; at += lens[i], i++)
                if (lens[i]) memcpy(parts[i], (const char *)last_weights.data + at, lens[i]);
            *w = x;
            rc = 0;
        } else {
            fg_deform_free(&x);
        }
    }
    pthread_mutex_unlock(&last_lock);
    return rc;
}

int fg_deform_cache_load(const char *dir, uint64_t key, size_t V, size_t K, fg_deform_weights *w) {
    if (!dir || !*dir) return -1;
    if (take_weights(dir, key, V, K, w) == 0) return 0;
    char path[4200];
    entry_path(path, sizeof path, dir, WEIGHTS_KIND, key);
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    header h;
    fg_deform_weights x = {0};
    int ok = read_all(f, &h, sizeof h) == 0 && memcmp(h.magic, magic, sizeof magic) == 0 && h.key == key && h.V == V &&
             h.K == K && h.nnz <= (uint64_t)V * K;
    if (ok) {
        size_t nnz = (size_t)h.nnz;
        x.vertex_count = V, x.marker_count = K;
        ok = weights_alloc(&x, V, nnz) == 0 && !read_all(f, x.row, (V + 1) * sizeof *x.row) &&
             !read_all(f, x.col, nnz * sizeof *x.col) && !read_all(f, x.w, nnz * sizeof *x.w) &&
             !read_all(f, x.rel, nnz * sizeof *x.rel) && !read_all(f, x.dist, nnz * sizeof *x.dist) &&
             !read_all(f, x.phi, V * sizeof *x.phi) && fgetc(f) == EOF && x.row[0] == 0 && x.row[V] == nnz;
        for (size_t v = 0; ok && v < V; v++) ok = x.row[v] <= x.row[v + 1];
        for (size_t i = 0; ok && i < nnz; i++) ok = x.col[i] < K;
    }
    fclose(f);
    if (!ok) {
        fg_deform_free(&x);
        return -1;
    }
    memcpy(x.lin, h.lin, sizeof x.lin);
    x.c = h.c, x.p = h.p, x.radius = h.radius, x.fade = h.fade;
    *w = x;
    utimensat(AT_FDCWD, path, NULL, 0); /* recently used: kept by the pruning */
    keep_weights(dir, key, w);
    return 0;
}

/* Keep the newest FG_DEFORM_CACHE_KEEP files of sub. */
static void prune(const char *sub) {
    DIR *d = opendir(sub);
    if (!d) return;
    struct {
        char name[64];
        double t;
    } keep[FG_DEFORM_CACHE_KEEP + 1];
    size_t n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (e->d_name[0] == '.' || len < 5 || len >= sizeof keep[0].name || strcmp(e->d_name + len - 4, ".bin"))
            continue; /* another process's temporary file, or not ours */
        char p[4600];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", sub, e->d_name);
        if (stat(p, &st) != 0) continue;
        double t = (double)st.st_mtim.tv_sec + st.st_mtim.tv_nsec / 1e9;
        size_t at = n;
        while (at > 0 && keep[at - 1].t < t) at--;
        if (at >= FG_DEFORM_CACHE_KEEP) {
            unlink(p);
            continue;
        }
        if (n == FG_DEFORM_CACHE_KEEP) { /* the oldest kept goes */
            char q[4600];
            snprintf(q, sizeof q, "%s/%s", sub, keep[n - 1].name);
            unlink(q);
            n--;
        }
        memmove(keep + at + 1, keep + at, (n - at) * sizeof *keep);
        snprintf(keep[at].name, sizeof keep[at].name, "%s", e->d_name);
        keep[at].t = t;
        n++;
    }
    closedir(d);
}

/* Begin <dir>/<kind>/<key>.bin (sub gets <dir>/<kind>).  0, or -1 (the
 * write is skipped: a failure only costs the next run a rebuild). */
static int begin_entry(const char *dir, const char *kind, uint64_t key, char *sub, size_t n, fg_files_out *o) {
    if (!dir || !*dir) return -1;
    snprintf(sub, n, "%s/%s", dir, kind);
    if (mkdir(sub, 0755) != 0 && errno != EEXIST) return -1;
    char path[4300];
    entry_path(path, sizeof path, dir, kind, key);
    /* The temporary name is never read as an entry; `cache clear` knows it. */
    return fg_files_begin(o, path, 0644, NULL, 0) ? -1 : 0;
}

/* Commit what was written (ok) or drop it, then keep the newest of sub. */
static void finish_entry(fg_files_out *o, int ok, const char *sub) {
    if (!ok) {
        fg_files_abort(o);
        return;
    }
    if (fg_files_commit(o, 0, NULL, 0) == 0) prune(sub);
}

void fg_deform_cache_store(const char *dir, uint64_t key, const fg_deform_weights *w) {
    if (dir && *dir) keep_weights(dir, key, w); /* kept in memory even when the folder cannot take it */
    char sub[4200];
    fg_files_out o;
    if (begin_entry(dir, WEIGHTS_KIND, key, sub, sizeof sub, &o)) return;
    FILE *f = o.f;
    size_t V = w->vertex_count, nnz = w->row[V];
    header h = {.key = key,
                .V = V,
                .K = w->marker_count,
                .nnz = nnz,
                .c = w->c,
                .p = w->p,
                .radius = w->radius,
                .fade = w->fade};
    memcpy(h.magic, magic, sizeof magic);
    memcpy(h.lin, w->lin, sizeof h.lin);
    int ok = fwrite(&h, sizeof h, 1, f) == 1 && fwrite(w->row, sizeof *w->row, V + 1, f) == V + 1 &&
             fwrite(w->col, sizeof *w->col, nnz, f) == nnz && fwrite(w->w, sizeof *w->w, nnz, f) == nnz &&
             fwrite(w->rel, sizeof *w->rel, nnz, f) == nnz && fwrite(w->dist, sizeof *w->dist, nnz, f) == nnz &&
             fwrite(w->phi, sizeof *w->phi, V, f) == V;
    finish_entry(&o, ok, sub);
}

void fg_deform_shapes_store(const char *dir, uint64_t key, size_t V, size_t J, const float *shapes, size_t n_coef,
                            const float *coef, size_t n_region, const int32_t *region) {
    /* Kept in memory even when the folder cannot take it. */
    const size_t sizes[4] = {V, J, n_coef, n_region};
    const void *const parts[3] = {shapes, coef, region};
    const size_t lens[3] = {J * 3 * V * sizeof *shapes, n_coef * sizeof *coef, n_region * sizeof *region};
    if (dir && *dir) keep_last(&last_shapes, dir, key, sizes, parts, lens, 3);
    char sub[4200];
    fg_files_out o;
    if (begin_entry(dir, SHAPES_KIND, key, sub, sizeof sub, &o)) return;
    shapes_header h = {.key = key, .V = V, .J = J, .n_coef = n_coef, .n_region = n_region};
    memcpy(h.magic, shapes_magic, sizeof shapes_magic);
    size_t floats = J * 3 * V;
    int ok = fwrite(&h, sizeof h, 1, o.f) == 1 && fwrite(shapes, sizeof *shapes, floats, o.f) == floats &&
             (!n_coef || fwrite(coef, sizeof *coef, n_coef, o.f) == n_coef) &&
             (!n_region || fwrite(region, sizeof *region, n_region, o.f) == n_region);
    finish_entry(&o, ok, sub);
}
