#define _GNU_SOURCE /* O_NOFOLLOW, O_DIRECTORY */
#include "fg_batch_record.h"
#include "fg_batch_manifest.h"
#include "fg_clock.h"
#include "fg_error.h"
#include "fg_files.h"
#include "fg_fs.h"
#include "fg_host.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <gcrypt.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

/* How deep an output folder (frames, cue files) is walked. */
#define OUTPUT_DEPTH 8
/* A record is a few KiB; more is not one of ours. */
#define RECORD_MAX_BYTES (4u << 20)

void fg_batch_record_free(fg_batch_record *rec) {
    for (size_t i = 0; i < rec->output_count; i++) free(rec->outputs[i].path);
    free(rec->outputs);
    for (size_t i = 0; i < rec->shared_count; i++) free(rec->shared[i].path);
    free(rec->shared);
    free(rec->id);
    free(rec->reason);
    free(rec->error);
    memset(rec, 0, sizeof *rec);
}

/* ---- hashing -------------------------------------------------------- */

/* libgcrypt's SHA-256 uses the CPU's SHA instructions where there are
 * some: 3x nettle's speed here, as fast as libcrypto's.  It is loaded by
 * the batches that hash, not linked, and is ready for its first digest in
 * about 1 ms where libcrypto took 3.5-4.5 (its load, then the first
 * digest's fetch of the algorithm), once per worker. */
typedef struct crypto_api {
    const char *(*check_version)(const char *req);
    gcry_error_t (*control)(enum gcry_ctl_cmds cmd, ...);
    gcry_error_t (*open)(gcry_md_hd_t *hd, int algo, unsigned int flags);
    void (*close)(gcry_md_hd_t hd);
    void (*write)(gcry_md_hd_t hd, const void *buffer, size_t length);
    unsigned char *(*read)(gcry_md_hd_t hd, int algo);
} crypto_api;

static crypto_api crypto;
static char crypto_error[400];
static pthread_once_t crypto_once = PTHREAD_ONCE_INIT;

static void crypto_load(void) {
    void *h = dlopen(FG_LIBGCRYPT_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *why = dlerror();
        snprintf(crypto_error, sizeof crypto_error, "cannot load %s (%s): it hashes the rows' outputs",
                 FG_LIBGCRYPT_SONAME, why ? why : "unknown error");
        return;
    }
    static const char *const names[] = {"gcry_check_version", "gcry_control",  "gcry_md_open",
                                        "gcry_md_close",      "gcry_md_write", "gcry_md_read"};
    crypto_api api;
    void *slots[] = {&api.check_version, &api.control, &api.open, &api.close, &api.write, &api.read};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        void *sym = dlsym(h, names[i]);
        if (!sym) {
            snprintf(crypto_error, sizeof crypto_error, "%s has no %s", FG_LIBGCRYPT_SONAME, names[i]);
            dlclose(h);
            return;
        }
        memcpy(slots[i], &sym, sizeof sym); /* ISO C has no object-to-function cast */
    }
    /* The library must be initialised before any other call; another user
     * in this process may have done it.  Hashing needs no secure memory. */
    if (!api.check_version(GCRYPT_VERSION)) {
        snprintf(crypto_error, sizeof crypto_error, "%s is older than %s, the version built against",
                 FG_LIBGCRYPT_SONAME, GCRYPT_VERSION);
        dlclose(h);
        return;
    }
    if (!api.control(GCRYCTL_INITIALIZATION_FINISHED_P)) {
        api.control(GCRYCTL_DISABLE_SECMEM, 0);
        api.control(GCRYCTL_INITIALIZATION_FINISHED, 0);
    }
    crypto = api;
}

const char *fg_batch_hash_load(void) {
    pthread_once(&crypto_once, crypto_load);
    return crypto.open ? NULL : crypto_error;
}

/* The block the outputs are read into.  A batch worker forks espeak-ng's
 * process for every text row, and a fork write-protects every page the
 * worker has: a buffer on the heap, the stack or in TLS then takes a page
 * fault per 4 KiB on its next use after each fork (measured: a 1 MiB heap
 * buffer doubled the hashing time).  Mapped apart and left out of forks,
 * its pages stay writable.  One per process, taken under a lock. */
#define HASH_BLOCK (256u << 10)
static unsigned char *hash_block;
static pid_t hash_block_pid;
static pthread_mutex_t hash_block_lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_once_t hash_block_once = PTHREAD_ONCE_INIT;

static void hash_block_map(void) {
    void *p = mmap(NULL, HASH_BLOCK, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return;
    (void)madvise(p, HASH_BLOCK, MADV_DONTFORK); /* best effort: without it, only slower */
    hash_block = p;
    hash_block_pid = getpid();
}

/* The shared block, locked (1), or 0: use your own.  A forked child has
 * no such block (it was left out of the fork), nor a usable lock. */
static int hash_block_take(void) {
    pthread_once(&hash_block_once, hash_block_map);
    if (!hash_block || hash_block_pid != getpid()) return 0;
    pthread_mutex_lock(&hash_block_lock);
    return 1;
}

/* A SHA-256 digest being computed, or NULL with errno. */
static gcry_md_hd_t sha256_begin(void) {
    if (fg_batch_hash_load()) {
        errno = ELIBACC;
        return NULL;
    }
    gcry_md_hd_t hd = NULL;
    if (crypto.open(&hd, GCRY_MD_SHA256, 0) || !hd) {
        errno = ENOMEM;
        return NULL;
    }
    return hd;
}

/* The digest in hex; the context closed.  0, or -1 with errno. */
static int sha256_end(gcry_md_hd_t hd, char hex[65]) {
    const unsigned char *digest = crypto.read(hd, GCRY_MD_SHA256);
    static const char digits[] = "0123456789abcdef"; /* not snprintf: 32 calls a file */
    for (int i = 0; digest && i < 32; i++) hex[2 * i] = digits[digest[i] >> 4], hex[2 * i + 1] = digits[digest[i] & 15];
    hex[64] = 0;
    crypto.close(hd);
    return digest ? 0 : (errno = EIO, -1);
}

/* SHA-256 of the open file, `size` bytes long when it was opened: a read
 * that fills up to that size ends it without another read for the end. */
static int sha256_fd(int fd, off_t size, char hex[65], uint64_t *bytes) {
    gcry_md_hd_t ctx = sha256_begin();
    if (!ctx) return -1;
    unsigned char own[16 << 10];
    int shared = hash_block_take();
    unsigned char *buf = shared ? hash_block : own;
    size_t cap = shared ? HASH_BLOCK : sizeof own;
    uint64_t total = 0;
    int rc = 0;
    for (;;) {
        ssize_t n = read(fd, buf, cap);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            rc = -1;
            break;
        }
        if (n == 0) break;
        crypto.write(ctx, buf, (size_t)n);
        total += (uint64_t)n;
        if ((size_t)n < cap && total == (uint64_t)size) break;
    }
    if (shared) pthread_mutex_unlock(&hash_block_lock);
    if (rc) {
        crypto.close(ctx);
        return -1;
    }
    *bytes = total;
    return sha256_end(ctx, hex);
}

/* SHA-256 of the bytes of parts[0 .. count), one after the other. */
static int sha256_parts(const fg_file_part *parts, size_t count, char hex[65], uint64_t *bytes) {
    gcry_md_hd_t ctx = sha256_begin();
    if (!ctx) return -1;
    uint64_t total = 0;
    for (size_t i = 0; i < count; i++) {
        crypto.write(ctx, parts[i].data, parts[i].size);
        total += parts[i].size;
    }
    *bytes = total;
    return sha256_end(ctx, hex);
}

static int64_t mtime_ns(const struct stat *st) {
    return (int64_t)st->st_mtim.tv_sec * 1000000000 + st->st_mtim.tv_nsec;
}

/* fg_batch_sha256_file of `name` in the folder dfd (AT_FDCWD: the path). */
static int sha256_at(int dfd, const char *name, fg_batch_output *o) {
    int fd = openat(dfd, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return -1;
    struct stat st;
    int rc =
        fstat(fd, &st) || !S_ISREG(st.st_mode) ? (errno = EISDIR, -1) : sha256_fd(fd, st.st_size, o->sha256, &o->bytes);
    o->mtime_ns = mtime_ns(&st);
    o->inode = (uint64_t)st.st_ino;
    int e = errno;
    close(fd);
    errno = e;
    return rc;
}

int fg_batch_sha256_file(const char *path, fg_batch_output *o) { return sha256_at(AT_FDCWD, path, o); }

/* ---- hashed as written ---------------------------------------------- */

/* The written file's hash and stamps: from its bytes in memory when the
 * host wrote them, else read from its temporary file. */
static int hash_written(const fg_output_written *ow, fg_batch_output *o) {
    if (!ow->parts) return sha256_at(ow->dfd, ow->tmp_name, o);
    o->mtime_ns = mtime_ns(ow->st);
    o->inode = (uint64_t)ow->st->st_ino;
    return sha256_parts(ow->parts, ow->part_count, o->sha256, &o->bytes);
}

void fg_batch_hash_written(void *written, const fg_output_written *ow) {
    fg_batch_written *w = written;
    double t0 = fg_clock_mono();
    fg_batch_output o = {0};
    size_t i = 0;
    while (i < w->count && strcmp(w->files[i].path, ow->path) != 0) i++;
    fg_batch_output *n = i < w->count ? w->files : realloc(w->files, (w->count + 1) * sizeof *n);
    if (n && hash_written(ow, &o) == 0 && (i < w->count || (o.path = fg_strdup(ow->path)))) {
        w->files = n;
        if (i < w->count) o.path = n[i].path; /* written again: the last bytes count */
        else w->count++;
        n[i] = o;
    } else if (n) {
        w->files = n;
    }
    w->ms += (fg_clock_mono() - t0) * 1000;
}

void fg_batch_written_clear(fg_batch_written *w) {
    for (size_t i = 0; i < w->count; i++) free(w->files[i].path);
    free(w->files);
    memset(w, 0, sizeof *w);
}

/* Whether o was hashed from the regular file st describes. */
static int same_stamps(const fg_batch_output *o, const struct stat *st) {
    return S_ISREG(st->st_mode) && o->bytes == (uint64_t)st->st_size && o->inode == (uint64_t)st->st_ino &&
           o->mtime_ns == mtime_ns(st);
}

/* from's hash, size and stamps into o (its path left alone). */
static void take_hash(fg_batch_output *o, const fg_batch_output *from) {
    memcpy(o->sha256, from->sha256, sizeof o->sha256);
    o->bytes = from->bytes, o->inode = from->inode, o->mtime_ns = from->mtime_ns;
}

/* w's entry for the file abs, or NULL. */
static const fg_batch_output *written_entry(const fg_batch_written *w, const char *abs) {
    for (size_t i = 0; w && i < w->count; i++)
        if (strcmp(w->files[i].path, abs) == 0) return &w->files[i];
    return NULL;
}

/* The entry of w for the file abs whose stamps st are those it was
 * hashed with, or NULL. */
static const fg_batch_output *written_as(const fg_batch_written *w, const char *abs, const struct stat *st) {
    const fg_batch_output *o = written_entry(w, abs);
    return o && same_stamps(o, st) ? o : NULL;
}

/* ---- the row's outputs ---------------------------------------------- */

/* The entry of w for abs when the listing shows the very file it hashed
 * there (the inode the host renamed into place), or NULL. */
static const fg_batch_output *written_here(const fg_batch_written *w, const char *abs, uint64_t ino) {
    const fg_batch_output *o = written_entry(w, abs);
    return o && o->inode == ino ? o : NULL;
}

/* The regular file `name` (inode ino, from the listing) in the folder
 * dfd, whose path is abs, hashed into rec: from w if it is the file the
 * row's nodes wrote there (their bytes went through the host and were
 * hashed as they went; a node that wrote it again in place would have
 * gone around the host), else read now. */
static int add_output(fg_batch_record *rec, const char *row_dir, const fg_batch_written *w, int dfd, const char *name,
                      uint64_t ino, const char *abs, char **why) {
    fg_batch_output *n = realloc(rec->outputs, (rec->output_count + 1) * sizeof *n);
    if (!n) return *why = fg_strdup("out of memory"), -1;
    rec->outputs = n;
    fg_batch_output *o = &n[rec->output_count];
    memset(o, 0, sizeof *o);
    const fg_batch_output *known = written_here(w, abs, ino);
    if (known) {
        take_hash(o, known);
    } else if (sha256_at(dfd, name, o)) {
        *why = fg_strfmt("cannot read the output %s: %s", abs, strerror(errno));
        return -1;
    }
    o->path = fg_strdup(abs + strlen(row_dir) + 1);
    if (!o->path) return *why = fg_strdup("out of memory"), -1;
    rec->output_count++;
    return 0;
}

typedef struct listed_file {
    char *name;
    unsigned char type; /* readdir's d_type */
    uint64_t ino;       /* and d_ino */
} listed_file;

static int cmp_name(const void *a, const void *b) {
    return strcmp(((const listed_file *)a)->name, ((const listed_file *)b)->name);
}

/* The files below a folder, in name order, leaving temporary files out;
 * each opened from the folder (no path walk), its type from the listing. */
static int add_folder(fg_batch_record *rec, const char *row_dir, const fg_batch_written *w, const char *abs, int depth,
                      char **why) {
    DIR *d = opendir(abs);
    if (!d) return *why = fg_strfmt("cannot list the output folder %s: %s", abs, strerror(errno)), -1;
    listed_file *names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d))) {
        long pid;
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0 || fg_files_temp_pid(e->d_name, &pid, NULL, 0))
            continue;
        if (n == cap) {
            listed_file *nn = realloc(names, (cap = cap ? cap * 2 : 32) * sizeof *nn);
            if (!nn) {
                rc = -1;
                break;
            }
            names = nn;
        }
        if (!(names[n].name = fg_strdup(e->d_name))) {
            rc = -1;
            break;
        }
        names[n].ino = (uint64_t)e->d_ino;
        names[n++].type = e->d_type;
    }
    if (rc) *why = fg_strdup("out of memory");
    qsort(names, n, sizeof *names, cmp_name);
    const int dfd = dirfd(d);
    for (size_t i = 0; i < n; i++) {
        char *p = rc ? NULL : fg_strfmt("%s/%s", abs, names[i].name);
        unsigned char type = names[i].type;
        struct stat st;
        if (p && type == DT_UNKNOWN && fstatat(dfd, names[i].name, &st, AT_SYMLINK_NOFOLLOW) == 0)
            type = S_ISDIR(st.st_mode) ? DT_DIR : S_ISREG(st.st_mode) ? DT_REG : DT_UNKNOWN;
        if (p && type == DT_DIR && depth > 0) rc = add_folder(rec, row_dir, w, p, depth - 1, why);
        else if (p && type == DT_REG) rc = add_output(rec, row_dir, w, dfd, names[i].name, names[i].ino, p, why);
        free(p);
        free(names[i].name);
    }
    closedir(d);
    free(names);
    return rc;
}

int fg_batch_collect_outputs(const char *row_dir, const fg_batch_written *w, fg_batch_record *rec, char **why) {
    *why = NULL;
    /* The folder is made by the row's first output: a graph that writes
     * no file leaves none, and the row is done with no outputs. */
    struct stat st;
    if (lstat(row_dir, &st) != 0 && errno == ENOENT) return 0;
    return add_folder(rec, row_dir, w, row_dir, OUTPUT_DEPTH, why);
}

/* ---- the shared files it used ------------------------------------- */

/* What this process hashed of the shared files: every row of a batch
 * reads the same rig, so it is hashed once per worker, not once per row. */
static fg_batch_output *hashed;
static size_t hashed_count;
static pthread_mutex_t hashed_lock = PTHREAD_MUTEX_INITIALIZER;

/* What workers hashed of the shared files, written down for the next
 * worker and the next batch over the same folder (a worker is a process
 * of its own, and a rig takes 1.7 ms to hash): OUT/.records/SUMS, a line
 * "<sha256> <bytes> <mtime_ns> <inode> <name>" per file of OUT/shared,
 * trusted as a record is, while the file's size and stamps are the same. */
#define SUMS ".shared-sha256"
#define SUMS_MAX (64u << 10)

/* OUT/.records/SUMS for abs = OUT/shared/<name>, and *name; NULL if abs
 * is not one. */
static char *sums_path(const char *abs, const char **name) {
    const char *slash = strrchr(abs, '/');
    size_t k = strlen(FG_BATCH_SHARED_DIR);
    if (!slash || (size_t)(slash - abs) < k + 1 || strncmp(slash - k, FG_BATCH_SHARED_DIR, k) != 0 ||
        slash[-(long)k - 1] != '/')
        return NULL;
    *name = slash + 1;
    return fg_strfmt("%.*s" FG_BATCH_RECORDS_DIR "/" SUMS, (int)(slash - abs - (long)k), abs);
}

/* The file's text (at most SUMS_MAX bytes), or NULL. */
static char *sums_read(const char *path) {
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return NULL;
    char *text = malloc(SUMS_MAX + 1);
    ssize_t n = text ? read(fd, text, SUMS_MAX) : -1;
    close(fd);
    if (n < 0) {
        free(text);
        return NULL;
    }
    text[n] = 0;
    return text;
}

/* The line at l (its length len, newline included) parsed into o (path
 * left alone): 1 when it is one and names `name`. */
static int sums_line(const char *l, size_t len, const char *name, fg_batch_output *o) {
    char sha[65];
    unsigned long long bytes, ino;
    long long mtime;
    int at = 0;
    if (sscanf(l, "%64s %llu %lld %llu %n", sha, &bytes, &mtime, &ino, &at) != 4 || strlen(sha) != 64 ||
        (size_t)at > len)
        return 0;
    size_t n = len - (size_t)at - (l[len - 1] == '\n');
    if (n != strlen(name) || strncmp(l + at, name, n) != 0) return 0;
    memcpy(o->sha256, sha, 65);
    o->bytes = bytes, o->mtime_ns = mtime, o->inode = ino;
    return 1;
}

/* The length of the line at l, its newline included. */
static size_t line_length(const char *l) {
    const char *end = strchr(l, '\n');
    return end ? (size_t)(end - l) + 1 : strlen(l);
}

/* The line of text for `name`, parsed into o; 1 found. */
static int sums_find(const char *text, const char *name, fg_batch_output *o) {
    for (const char *l = text; *l; l += line_length(l))
        if (sums_line(l, line_length(l), name, o)) return 1;
    return 0;
}

/* Whether the folder's sums hold abs as it is now (st), into o. */
static int sums_lookup(const char *abs, const struct stat *st, fg_batch_output *o) {
    const char *name;
    char *path = sums_path(abs, &name), *text = path ? sums_read(path) : NULL;
    fg_batch_output got = {0};
    int ok = text && sums_find(text, name, &got) && same_stamps(&got, st);
    if (ok) take_hash(o, &got);
    free(text);
    free(path);
    return ok;
}

/* Write o down for abs, in place of the line for its name (atomically; a
 * worker racing another may lose its line, which is only hashed again). */
static void sums_note(const char *abs, const fg_batch_output *o) {
    const char *name;
    char *path = sums_path(abs, &name);
    if (!path || strchr(name, '\n')) {
        free(path);
        return;
    }
    char *old = sums_read(path);
    size_t cap = (old ? strlen(old) : 0) + strlen(name) + 128, n = 0;
    char *text = malloc(cap);
    for (const char *l = old; text && l && *l;) {
        size_t len = line_length(l);
        fg_batch_output other;
        if (!sums_line(l, len, name, &other)) memcpy(text + n, l, len), n += len;
        l += len;
    }
    if (text)
        n += (size_t)snprintf(text + n, cap - n, "%s %llu %lld %llu %s\n", o->sha256, (unsigned long long)o->bytes,
                              (long long)o->mtime_ns, (unsigned long long)o->inode, name);
    char *slash = strrchr(path, '/');
    *slash = 0;
    const int flags = O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;
    int dfd = text && n <= SUMS_MAX ? open(path, flags) : -1;
    if (dfd < 0 && errno == ENOENT && text && fg_mkdirs(path) == 0)
        dfd = open(path, flags); /* before the first record */
    char *tmp = NULL;
    int fd = dfd >= 0 ? fg_files_temp_create(dfd, SUMS, 0666, &tmp) : -1;
    if (fd >= 0) {
        int bad = fg_files_write_all(fd, text, n) != 0;
        if (close(fd) || bad || renameat(dfd, tmp, dfd, SUMS)) unlinkat(dfd, tmp, 0);
    }
    if (dfd >= 0) close(dfd);
    free(tmp);
    free(text);
    free(old);
    free(path);
}

/* o (path set) from the memo when the file's stamps are those it was
 * hashed with, else from what the row wrote or the folder's sums, else
 * hashed now; remembered, and written down unless read from there.  0,
 * or -1 with errno. */
static int hash_shared(const char *abs, const fg_batch_written *w, fg_batch_output *o) {
    struct stat st;
    if (lstat(abs, &st)) return -1;
    pthread_mutex_lock(&hashed_lock);
    int found = 0;
    for (size_t i = 0; i < hashed_count && !found; i++) {
        const fg_batch_output *h = &hashed[i];
        if (strcmp(h->path, abs) == 0 && same_stamps(h, &st)) {
            take_hash(o, h);
            found = 1;
        }
    }
    pthread_mutex_unlock(&hashed_lock);
    if (found) return 0;
    const fg_batch_output *known = written_as(w, abs, &st);
    int noted = 0;
    if (known) {
        take_hash(o, known);
    } else if (sums_lookup(abs, &st, o)) {
        noted = 1;
    } else if (fg_batch_sha256_file(abs, o)) {
        return -1;
    }
    if (!noted) sums_note(abs, o);
    fg_batch_output keep = *o;
    keep.path = fg_strdup(abs);
    pthread_mutex_lock(&hashed_lock);
    fg_batch_output *n = keep.path ? realloc(hashed, (hashed_count + 1) * sizeof *n) : NULL;
    if (n) hashed = n, hashed[hashed_count++] = keep;
    else free(keep.path); /* only hashed again next time */
    pthread_mutex_unlock(&hashed_lock);
    return 0;
}

int fg_batch_collect_shared(const char *out_root, const char *const *paths, size_t count, const fg_batch_written *w,
                            fg_batch_record *rec, char **why) {
    *why = NULL;
    char *dir = fg_strfmt("%s/" FG_BATCH_SHARED_DIR, out_root);
    rec->shared = calloc(count ? count : 1, sizeof *rec->shared);
    if (!dir || !rec->shared) {
        free(dir);
        return *why = fg_strdup("out of memory"), -1;
    }
    int rc = 0;
    for (size_t i = 0; i < count && rc == 0; i++) {
        const size_t n = strlen(dir);
        if (strncmp(paths[i], dir, n) != 0 || paths[i][n] != '/') {
            *why = fg_strfmt("the shared file %s is not in %s", paths[i], dir);
            rc = -1;
        } else if (hash_shared(paths[i], w, &rec->shared[rec->shared_count])) {
            *why = fg_strfmt("cannot read the shared file %s: %s", paths[i], strerror(errno));
            rc = -1;
        } else if (!(rec->shared[rec->shared_count++].path = fg_strdup(paths[i] + n + 1))) {
            *why = fg_strdup("out of memory");
            rc = -1;
        }
    }
    free(dir);
    return rc;
}

/* ---- the record file ------------------------------------------------ */

static char *record_path(const char *out_root, const char *id) {
    return fg_strfmt("%s/" FG_BATCH_RECORDS_DIR "/%s.json", out_root, id);
}

/* Numbers go in as text formatted here: cJSON prints a double by trying
 * 15 digits, reading them back and retrying with 17, which took over a
 * third of the time a record spent in cJSON.  Counts are exact integers;
 * times keep microseconds, which is what they measure. */
static void add_count(cJSON *o, const char *key, unsigned long long v) {
    char text[24];
    snprintf(text, sizeof text, "%llu", v);
    cJSON_AddRawToObject(o, key, text);
}

static void add_time(cJSON *o, const char *key, double v, int decimals) {
    char text[48];
    if (!isfinite(v) || fabs(v) > 1e15) v = 0; /* JSON has no NaN; no time is that large */
    snprintf(text, sizeof text, "%.*f", decimals, v);
    cJSON_AddRawToObject(o, key, text);
}

static void add_files(cJSON *list, const fg_batch_output *files, size_t count) {
    for (size_t i = 0; i < count; i++) {
        cJSON *f = cJSON_CreateObject();
        cJSON_AddStringToObject(f, "path", files[i].path);
        add_count(f, "bytes", (unsigned long long)files[i].bytes);
        cJSON_AddStringToObject(f, "sha256", files[i].sha256);
        char stamp[48];
        snprintf(stamp, sizeof stamp, "%lld:%llu", (long long)files[i].mtime_ns, (unsigned long long)files[i].inode);
        cJSON_AddStringToObject(f, "stamp", stamp);
        cJSON_AddItemToArray(list, f);
    }
}

static cJSON *record_json(const fg_batch_record *rec) {
    cJSON *o = cJSON_CreateObject();
    char key[17];
    snprintf(key, sizeof key, "%016llx", (unsigned long long)rec->key);
    cJSON_AddStringToObject(o, "id", rec->id);
    add_count(o, "row", (unsigned long long)rec->row);
    cJSON_AddStringToObject(o, "status", rec->done ? "done" : "failed");
    if (rec->reason) cJSON_AddStringToObject(o, "reason", rec->reason);
    if (rec->error) cJSON_AddStringToObject(o, "error", rec->error);
    cJSON_AddStringToObject(o, "key", key);
    add_count(o, "seed", (unsigned long long)rec->seed);
    add_files(cJSON_AddArrayToObject(o, "outputs"), rec->outputs, rec->output_count);
    if (rec->shared_count) add_files(cJSON_AddArrayToObject(o, FG_BATCH_SHARED_DIR), rec->shared, rec->shared_count);
    add_time(o, "started", rec->started, 6);
    add_time(o, "finished", rec->finished, 6);
    add_time(o, "build_ms", rec->build_ms, 3);
    add_time(o, "eval_ms", rec->eval_ms, 3);
    add_time(o, "cpu_ms", rec->cpu_ms, 3);
    add_time(o, "overhead_ms", rec->overhead_ms, 3);
    add_time(o, "hash_ms", rec->hash_ms, 3);
    add_time(o, "hash_cpu_ms", rec->hash_cpu_ms, 3);
    add_count(o, "worker", (unsigned long long)rec->worker);
    return o;
}

int fg_batch_record_write(const char *out_root, const fg_batch_record *rec, char **why) {
    *why = NULL;
    cJSON *o = record_json(rec);
    char *text = o ? cJSON_PrintBuffered(o, 4096, 1) : NULL; /* a record's size: one allocation */
    cJSON_Delete(o);
    char *dir = fg_strfmt("%s/" FG_BATCH_RECORDS_DIR, out_root);
    char *name = fg_strfmt("%s.json", rec->id);
    char *tmp = NULL, *tmp_abs = NULL;
    void *tracked = NULL;
    int dfd = -1, fd = -1, rc = -1;
    if (!text || !dir || !name) {
        *why = fg_strdup("out of memory");
        goto done;
    }
    /* The folder is made by the first record only. */
    const int flags = O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;
    if (((dfd = open(dir, flags)) < 0 && (errno != ENOENT || fg_mkdirs(dir) || (dfd = open(dir, flags)) < 0)) ||
        (fd = fg_files_temp_create(dfd, name, 0666, &tmp)) < 0) {
        *why = fg_strfmt("cannot write a record in %s: %s", dir, strerror(errno));
        goto done;
    }
    tmp_abs = fg_strfmt("%s/%s", dir, tmp);
    tracked = tmp_abs ? fg_fs_track_temp(tmp_abs) : NULL;
    size_t len = strlen(text), off = 0;
    while (off < len) {
        ssize_t n = write(fd, text + off, len - off);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        off += (size_t)n;
    }
    /* Renamed into place once whole: a killed worker leaves no half
     * record.  (No fsync: the outputs it vouches for are not synced
     * either, and a batch of thousands of rows would pay for it.) */
    if (off != len || close(fd) || (fd = -1, renameat(dfd, tmp, dfd, name))) {
        *why = fg_strfmt("cannot write the record %s/%s: %s", dir, name, strerror(errno));
        unlinkat(dfd, tmp, 0);
        goto done;
    }
    rc = 0;
done:
    fg_fs_forget_temp(tracked);
    if (fd >= 0) {
        close(fd);
        if (rc) unlinkat(dfd, tmp, 0);
    }
    if (dfd >= 0) close(dfd);
    free(tmp);
    free(tmp_abs);
    free(text);
    free(dir);
    free(name);
    return rc;
}

static char *slurp(const char *path) {
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return NULL;
    struct stat st;
    char *buf = NULL;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < RECORD_MAX_BYTES &&
        (buf = malloc((size_t)st.st_size + 1))) {
        ssize_t n = read(fd, buf, (size_t)st.st_size);
        if (n != st.st_size) {
            free(buf);
            buf = NULL;
        } else {
            buf[n] = 0;
        }
    }
    close(fd);
    return buf;
}

static const char *str_of(const cJSON *o, const char *k) {
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

static double num_of(const cJSON *o, const char *k) {
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(v) ? v->valuedouble : 0;
}

/* The files of a record's list (absent: none).  0, or -1 when malformed
 * (what was read stays in *files for the caller to free). */
static int read_files(const cJSON *list, fg_batch_output **files, size_t *count) {
    size_t n = cJSON_IsArray(list) ? (size_t)cJSON_GetArraySize(list) : 0;
    if (list && !cJSON_IsArray(list)) return -1;
    if (!(*files = calloc(n ? n : 1, sizeof **files))) return -1;
    const cJSON *f;
    cJSON_ArrayForEach(f, list) {
        const char *path = str_of(f, "path"), *sha = str_of(f, "sha256");
        if (!path || !sha || strlen(sha) != 64) return -1;
        fg_batch_output *out = &(*files)[(*count)++];
        out->path = fg_strdup(path);
        out->bytes = (uint64_t)num_of(f, "bytes");
        memcpy(out->sha256, sha, 65);
        const char *stamp = str_of(f, "stamp");
        long long mt = 0;
        unsigned long long ino = 0;
        if (stamp && sscanf(stamp, "%lld:%llu", &mt, &ino) == 2) out->mtime_ns = mt, out->inode = ino;
        if (!out->path) return -1;
    }
    return 0;
}

int fg_batch_record_read(const char *out_root, const char *id, fg_batch_record *rec) {
    memset(rec, 0, sizeof *rec);
    char *p = record_path(out_root, id);
    char *text = p ? slurp(p) : NULL;
    free(p);
    cJSON *o = text ? cJSON_Parse(text) : NULL;
    free(text);
    const char *status = str_of(o, "status"), *key = str_of(o, "key");
    if (!status || !key || !str_of(o, "id")) {
        cJSON_Delete(o);
        return -1;
    }
    rec->id = fg_strdup(str_of(o, "id"));
    rec->done = strcmp(status, "done") == 0;
    rec->reason = fg_strdup(str_of(o, "reason"));
    rec->error = fg_strdup(str_of(o, "error"));
    rec->key = strtoull(key, NULL, 16);
    rec->row = (size_t)num_of(o, "row");
    rec->seed = (uint64_t)num_of(o, "seed");
    rec->started = num_of(o, "started");
    rec->finished = num_of(o, "finished");
    rec->build_ms = num_of(o, "build_ms");
    rec->eval_ms = num_of(o, "eval_ms");
    rec->cpu_ms = num_of(o, "cpu_ms");
    rec->overhead_ms = num_of(o, "overhead_ms");
    rec->hash_ms = num_of(o, "hash_ms");
    rec->hash_cpu_ms = num_of(o, "hash_cpu_ms");
    rec->worker = (long)num_of(o, "worker");
    int bad = !rec->id ||
              read_files(cJSON_GetObjectItemCaseSensitive(o, "outputs"), &rec->outputs, &rec->output_count) ||
              read_files(cJSON_GetObjectItemCaseSensitive(o, FG_BATCH_SHARED_DIR), &rec->shared, &rec->shared_count);
    cJSON_Delete(o);
    if (bad) {
        fg_batch_record_free(rec);
        return -1;
    }
    return 0;
}

/* Every file of the list is in `dir` as recorded; shared ones are hashed
 * once per process (hash_shared) when their stamps changed. */
static int files_intact(const fg_batch_output *files, size_t count, const char *out_root, const char *dir, int shared) {
    for (size_t i = 0; i < count; i++) {
        const fg_batch_output *o = &files[i];
        if (strstr(o->path, "..")) return 0;
        char *p = fg_strfmt("%s/%s/%s", out_root, dir, o->path);
        struct stat st;
        fg_batch_output now = {0};
        /* The size first: a file cut short is found without reading it. */
        int ok = p && lstat(p, &st) == 0 && S_ISREG(st.st_mode) && (uint64_t)st.st_size == o->bytes;
        if (ok && !(o->inode && (uint64_t)st.st_ino == o->inode && mtime_ns(&st) == o->mtime_ns))
            ok = (shared ? hash_shared(p, NULL, &now) : fg_batch_sha256_file(p, &now)) == 0 && now.bytes == o->bytes &&
                 strcmp(now.sha256, o->sha256) == 0;
        free(p);
        if (!ok) return 0;
    }
    return 1;
}

int fg_batch_record_intact(const fg_batch_record *rec, const char *out_root, uint64_t key) {
    return rec->done && rec->key == key && files_intact(rec->outputs, rec->output_count, out_root, rec->id, 0) &&
           files_intact(rec->shared, rec->shared_count, out_root, FG_BATCH_SHARED_DIR, 1);
}
