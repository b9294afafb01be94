#define _GNU_SOURCE /* O_DIRECTORY, realpath */
#include "fg_host.h"
#include "fg_buffer.h"
#include "fg_error.h"
#include "fg_file_identity.h"
#include "fg_fs.h"
#include "fg_hash.h"
#include "fg_shared_file.h"
#include "fg_curve.h"
#include "fg_clock.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

volatile sig_atomic_t fg_cancel_requested = 0;

/* The first ^C asks the nodes to stop (progress() returns 1) and lets the
 * runner clean up; SIGTERM or a second ^C stops at once, removing the
 * temporary files of the outputs still open.  Children (ffmpeg) die with
 * the runner through their parent-death signal. */
static void on_stop_signal(int sig) {
    if (sig == SIGINT && !fg_cancel_requested) {
        fg_cancel_requested = 1;
        return;
    }
    fg_fs_remove_live_temps();
    _exit(128 + sig);
}

void fg_host_install_sigint(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static fg_host_ctx *ctx_of(const fg_host *h) { return (fg_host_ctx *)h; }

static int grow(void **arr, size_t *cap, size_t count, size_t elem) {
    if (count < *cap) return 0;
    size_t nc = *cap ? *cap * 2 : 8;
    void *n = realloc(*arr, nc * elem);
    if (!n) return -1;
    *arr = n;
    *cap = nc;
    return 0;
}

/* ---- paths ---------------------------------------------------------- */

char *fg_path_join_normalize(const char *base, const char *path) {
    char *joined = path[0] == '/' ? fg_strdup(path) : fg_strfmt("%s/%s", base ? base : "", path);
    if (!joined) return NULL;
    size_t n = strlen(joined);
    char *out = malloc(n + 2);
    if (!out) {
        free(joined);
        return NULL;
    }
    size_t k = 0;
    for (char *s = joined; *s;) {
        while (*s == '/') s++;
        char *e = s;
        while (*e && *e != '/') e++;
        size_t len = (size_t)(e - s);
        if (len == 0) break;
        if (len == 1 && s[0] == '.') {
        } else if (len == 2 && s[0] == '.' && s[1] == '.') {
            while (k > 0 && out[k - 1] != '/') k--;
            if (k > 0) k--; /* drop the slash too; ".." at the root stays at the root */
        } else {
            out[k++] = '/';
            memcpy(out + k, s, len);
            k += len;
        }
        s = e;
    }
    if (k == 0) out[k++] = '/';
    out[k] = 0;
    free(joined);
    return out;
}

int fg_path_is_under(const char *path, const char *dir) {
    size_t n = strlen(dir);
    if (n == 1 && dir[0] == '/') return 1;
    return strncmp(path, dir, n) == 0 && (path[n] == 0 || path[n] == '/');
}

int fg_mkdirs(const char *dir) {
    struct stat st;
    if (stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) return 0; /* the usual case: one syscall, not one a level */
    char *p = fg_strdup(dir);
    if (!p) return -1;
    for (char *s = p + 1;; s++) {
        if (*s == '/' || *s == 0) {
            char c = *s;
            *s = 0;
            if (mkdir(p, 0777) && errno != EEXIST) {
                free(p);
                return -1;
            }
            *s = c;
            if (!c) break;
        }
    }
    int ok = stat(p, &st) == 0 && S_ISDIR(st.st_mode);
    free(p);
    if (!ok) errno = ENOTDIR;
    return ok ? 0 : -1;
}

char *fg_host_cache_dir_path(void) {
    const char *e = getenv("FACEGRAPH_CACHE_DIR");
    if (e && *e) return fg_strdup(e);
    e = getenv("XDG_CACHE_HOME");
    if (e && *e == '/') return fg_strfmt("%s/facegraph", e);
    e = getenv("HOME");
    return fg_strfmt("%s/.cache/facegraph", e && *e ? e : "/tmp");
}

/* ---- services ------------------------------------------------------- */

static void h_log(const fg_host *h, int level, const char *fmt, ...) {
    fg_host_ctx *c = ctx_of(h);
    if (level < c->log_level) return;
    va_list ap;
    va_start(ap, fmt);
    char *msg = fg_vstrfmt(fmt, ap);
    va_end(ap);
    if (c->log_fn) c->log_fn(c->log_user, c->node_id, level, msg ? msg : fmt);
    else fprintf(stderr, "%s: %s%s\n", c->node_id, level >= FG_LOG_WARN ? "warning: " : "", msg ? msg : fmt);
    free(msg);
}

static void set_error_v(fg_host_ctx *c, const char *json_path, const char *fmt, va_list ap) {
    if (c->error) return; /* the first error of a call is the one kept */
    c->error = fg_vstrfmt(fmt, ap);
    if (!c->error) c->error = fg_strdup("(out of memory formatting an error)");
    c->error_path = json_path ? fg_strdup(json_path) : NULL;
}

void fg_host_set_error(fg_host_ctx *c, const char *json_path, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    set_error_v(c, json_path, fmt, ap);
    va_end(ap);
}

static void h_error(const fg_host *h, const char *json_path, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    set_error_v(ctx_of(h), json_path, fmt, ap);
    va_end(ap);
}

static void *track(fg_host_ctx *c, void *p) {
    if (!p || !c->tracking) return p;
    if (grow((void **)&c->tracked, &c->tracked_cap, c->tracked_count, sizeof *c->tracked)) {
        free(p);
        return NULL;
    }
    c->tracked[c->tracked_count++] = p;
    return p;
}

static void *h_alloc(const fg_host *h, size_t bytes) {
    if (bytes > FG_BUFFER_MAX_ALLOC) return NULL;
    return track(ctx_of(h), calloc(1, bytes ? bytes : 1));
}

static void h_free(const fg_host *h, void *p) {
    fg_host_ctx *c = ctx_of(h);
    for (size_t i = 0; p && i < c->tracked_count; i++)
        if (c->tracked[i] == p) {
            c->tracked[i] = c->tracked[--c->tracked_count];
            break;
        }
    free(p);
}

static char *h_strdup(const fg_host *h, const char *s) { return s ? track(ctx_of(h), fg_strdup(s)) : NULL; }

void fg_host_free_tracked(void **tracked, size_t count) {
    for (size_t i = 0; i < count; i++) free(tracked[i]);
    free(tracked);
}

int fg_host_made(const fg_host_ctx *c, const fg_buffer *b) {
    for (size_t i = 0; i < c->made_count; i++)
        if (c->made[i] == b) return 1;
    return 0;
}

static fg_buffer *h_buffer_new(const fg_host *h, int type) {
    fg_host_ctx *c = ctx_of(h);
    if (grow((void **)&c->made, &c->made_cap, c->made_count, sizeof *c->made)) return NULL;
    fg_buffer *b = fg_buffer_new(type);
    if (!b) {
        if (!fg_buffer_struct_size(type)) fg_host_set_error(c, NULL, "buffer_new: unknown buffer type %d", type);
        return NULL;
    }
    c->made[c->made_count++] = b;
    return b;
}

static void *h_buffer_alloc(const fg_host *h, fg_buffer *b, size_t bytes) {
    fg_host_ctx *c = ctx_of(h);
    /* Only buffers of this call are ours to grow: anything else is a bug
     * that would otherwise corrupt memory. */
    if (!fg_host_made(c, b)) {
        fg_host_set_error(c, NULL, "buffer_alloc on a buffer not made by buffer_new in this call");
        return NULL;
    }
    return fg_buffer_alloc(b, bytes);
}

static char *h_buffer_strdup(const fg_host *h, fg_buffer *b, const char *s) {
    fg_host_ctx *c = ctx_of(h);
    if (!fg_host_made(c, b)) {
        fg_host_set_error(c, NULL, "buffer_strdup on a buffer not made by buffer_new in this call");
        return NULL;
    }
    return fg_buffer_strdup(b, s);
}

static int h_progress(const fg_host *h, double fraction) {
    fg_host_ctx *c = ctx_of(h);
    if (c->progress_fn) c->progress_fn(c->progress_user, c->node_id, fraction < 0 ? 0 : fraction > 1 ? 1 : fraction);
    if (fg_cancel_requested || (c->cancel && atomic_load(c->cancel))) c->cancel_seen = 1;
    return c->cancel_seen;
}

static uint64_t h_random(const fg_host *h) { return fg_rng_next(&ctx_of(h)->rng); }

static const char *h_resource_dir(const fg_host *h) {
    fg_host_ctx *c = ctx_of(h);
    return c->plugin && c->plugin->dir ? c->plugin->dir : "";
}

static const char *h_cache_dir(const fg_host *h) {
    fg_host_ctx *c = ctx_of(h);
    /* What a node reads from the cache dir depends on where it is, so the
     * variables fg_host_cache_dir_path reads go into the node's key. */
    static const char *const where[] = {"FACEGRAPH_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
    for (size_t i = 0; i < sizeof where / sizeof *where; i++) fg_file_deps_add_env(&c->deps, where[i]);
    if (!c->cache_dir) c->cache_dir = fg_host_cache_dir_path();
    if (!c->cache_dir) return "";
    if (fg_mkdirs(c->cache_dir)) h_log(h, FG_LOG_WARN, "cannot create cache dir %s: %s", c->cache_dir, strerror(errno));
    return c->cache_dir;
}

/* realpath of an output's root, as resolved in the last second: a batch
 * row writes several files under one root, and resolving it costs a
 * readlink a level.  Links below the root are never followed, whatever
 * this says (open_output_dir). */
#define ROOTS_KEPT 8
static struct {
    char *path, *real;
    double at;
} roots[ROOTS_KEPT];
static size_t roots_next;
static pthread_mutex_t roots_lock = PTHREAD_MUTEX_INITIALIZER;

static char *resolve_root(const char *path) {
    char *real = NULL;
    const double now = fg_clock_mono();
    pthread_mutex_lock(&roots_lock);
    for (size_t i = 0; i < ROOTS_KEPT && !real; i++)
        if (roots[i].path && strcmp(roots[i].path, path) == 0 && now - roots[i].at < FG_FILE_IDENTITY_RECENT_SECONDS)
            real = fg_strdup(roots[i].real);
    pthread_mutex_unlock(&roots_lock);
    if (real || !(real = realpath(path, NULL))) return real;
    char *p = fg_strdup(path), *r = fg_strdup(real);
    pthread_mutex_lock(&roots_lock);
    size_t i = 0;
    while (i < ROOTS_KEPT && roots[i].path && strcmp(roots[i].path, path) != 0) i++;
    if (i == ROOTS_KEPT) i = roots_next++ % ROOTS_KEPT;
    free(roots[i].path);
    free(roots[i].real);
    roots[i].path = p && r ? p : NULL;
    roots[i].real = p && r ? r : NULL;
    roots[i].at = now;
    if (!roots[i].path) free(p), free(r);
    pthread_mutex_unlock(&roots_lock);
    return real;
}

/* Where an output's folder is walked from: the output folder or the cache
 * dir it lies under (the user's own, so links leading to it count), or its
 * parent when outputs may go anywhere.  Sets the open entry's root (made
 * and resolved physically), rel_dir and name. */
static int locate_output(fg_host_ctx *c, fg_host_open_output *o) {
    const char *base = NULL;
    if (c->out_dir && fg_path_is_under(o->path, c->out_dir)) base = c->out_dir;
    else if (c->shared_dir && fg_path_is_under(o->path, c->shared_dir)) base = c->shared_dir;
    else if (c->cache_dir && fg_path_is_under(o->path, c->cache_dir)) base = c->cache_dir;
    const char *slash = strrchr(o->path, '/');
    char *base_copy = base ? fg_strdup(base) : fg_strfmt("%.*s", (int)(slash - o->path), o->path);
    if (!base_copy) return -1;
    size_t skip = strlen(base_copy);
    while (o->path[skip] == '/') skip++;
    const char *rel = o->path + skip;
    const char *last = strrchr(rel, '/');
    o->rel_dir = last ? fg_strfmt("%.*s", (int)(last - rel), rel) : fg_strdup("");
    o->name = fg_strdup(last ? last + 1 : rel);
    int rc = -1;
    if (o->rel_dir && o->name) {
        if (*base_copy && fg_mkdirs(base_copy)) {
            fg_host_set_error(c, NULL, "cannot create folder %s: %s", base_copy, strerror(errno));
        } else if (!(o->root = resolve_root(*base_copy ? base_copy : "/"))) {
            fg_host_set_error(c, NULL, "cannot resolve folder %s: %s", base_copy, strerror(errno));
        } else {
            rc = 0;
        }
    }
    free(base_copy);
    return rc;
}

/* The output's folder, walked from its root without following a link;
 * made on the way when `create`.  A descriptor, or -1 with the error set. */
static int open_output_dir(fg_host_ctx *c, const fg_host_open_output *o, int create) {
    int root = open(o->root, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (root >= 0 && !*o->rel_dir) return root; /* the root itself */
    int fd = root < 0 ? -1 : fg_fs_open_dir_below(root, o->rel_dir, create);
    int e = errno;
    if (root >= 0) close(root);
    if (fd < 0) {
        if (e == ELOOP)
            fg_host_set_error(c, NULL,
                              "output %s: a folder on its way (%s/%s) is a symbolic link; outputs do not "
                              "follow links",
                              o->path, o->root, o->rel_dir);
        else fg_host_set_error(c, NULL, "cannot create folder %s/%s: %s", o->root, o->rel_dir, strerror(e));
    }
    return fd;
}

static void open_output_free(fg_host_open_output *o) {
    fg_fs_forget_temp(o->tracked);
    free(o->path);
    free(o->tmp);
    free(o->root);
    free(o->rel_dir);
    free(o->name);
    free(o->tmp_name);
    memset(o, 0, sizeof *o);
}

/* path made absolute against the working folder (asked only for a
 * relative path) and normalised; NULL on OOM. */
static char *absolute(const char *path) {
    char *cwd = path[0] == '/' ? NULL : getcwd(NULL, 0);
    char *norm = fg_path_join_normalize(cwd ? cwd : "/", path);
    free(cwd);
    return norm;
}

/* Begin an output: check where it goes, create its temporary file (a new
 * file of our own, never a link) and remember it.  Returns the descriptor
 * of the temporary file, or -1 with the error set. */
static int begin_output(fg_host_ctx *c, const char *path) {
    if (!path || !*path) {
        fg_host_set_error(c, NULL, "output_begin: empty output path");
        return -1;
    }
    char *norm = absolute(path);
    if (!norm) return -1;
    if (!c->cache_dir) c->cache_dir = fg_host_cache_dir_path();
    int allowed = c->allow_outside || (c->out_dir && fg_path_is_under(norm, c->out_dir)) ||
                  (c->shared_dir && fg_path_is_under(norm, c->shared_dir)) ||
                  (c->cache_dir && fg_path_is_under(norm, c->cache_dir));
    if (!allowed) {
        fg_host_set_error(c, NULL, "output %s is outside the output folder %s (use --allow-outside-out)", norm,
                          c->out_dir ? c->out_dir : "(none)");
        free(norm);
        return -1;
    }
    for (size_t i = 0; i < c->open_count; i++)
        if (strcmp(c->open[i].path, norm) == 0) {
            fg_host_set_error(c, NULL, "output %s is already open", norm);
            free(norm);
            return -1;
        }
    if (grow((void **)&c->open, &c->open_cap, c->open_count, sizeof *c->open)) {
        free(norm);
        return -1;
    }
    fg_host_open_output o = {.path = norm};
    int dfd = -1, fd = -1;
    if (locate_output(c, &o) || (dfd = open_output_dir(c, &o, 1)) < 0) goto fail;
    fd = fg_files_temp_create(dfd, o.name, 0666, &o.tmp_name);
    if (fd < 0) {
        fg_host_set_error(c, NULL, "cannot create a temporary file for %s: %s", o.path, strerror(errno));
        goto fail;
    }
    o.tmp = *o.rel_dir ? fg_strfmt("%s/%s/%s", strcmp(o.root, "/") ? o.root : "", o.rel_dir, o.tmp_name)
                       : fg_strfmt("%s/%s", strcmp(o.root, "/") ? o.root : "", o.tmp_name);
    if (!o.tmp || !(o.tracked = fg_fs_track_temp(o.tmp))) {
        unlinkat(dfd, o.tmp_name, 0);
        goto fail;
    }
    close(dfd);
    c->open[c->open_count++] = o;
    return fd;
fail:
    if (fd >= 0) close(fd);
    if (dfd >= 0) close(dfd);
    open_output_free(&o);
    return -1;
}

static const char *h_output_begin(const fg_host *h, const char *path) {
    fg_host_ctx *c = ctx_of(h);
    int fd = begin_output(c, path);
    if (fd < 0) return NULL;
    close(fd); /* the plugin opens the path itself: it is our new file */
    return c->open[c->open_count - 1].tmp;
}

static int h_output_open(const fg_host *h, const char *path) { return begin_output(ctx_of(h), path); }

static long find_open(fg_host_ctx *c, const char *path) {
    char *norm = path ? absolute(path) : NULL;
    long found = -1;
    for (size_t i = 0; norm && i < c->open_count; i++)
        if (strcmp(c->open[i].path, norm) == 0) found = (long)i;
    free(norm);
    return found;
}

/* Remove an open output's temporary file and forget the output. */
static void discard_open(fg_host_ctx *c, size_t i) {
    fg_host_open_output *o = &c->open[i];
    int dfd = open_output_dir(c, o, 0);
    if (dfd >= 0) {
        unlinkat(dfd, o->tmp_name, 0);
        close(dfd);
    }
    open_output_free(o);
    c->open[i] = c->open[--c->open_count];
}

/* Rename the open output i into place; parts and st are its bytes and
 * stamps when the host wrote them (NULL: the node did), for the hook. */
static int commit_open(fg_host_ctx *c, size_t i, const fg_file_part *parts, size_t count, const struct stat *st) {
    fg_host_open_output *o = &c->open[i];
    /* Walk to the folder again: a link put in its way since begin must not
     * redirect the rename. */
    int dfd = open_output_dir(c, o, 0);
    if (dfd < 0) {
        discard_open(c, i);
        return FG_EIO;
    }
    if (c->output_hook) {
        fg_output_written w = {o->path, dfd, o->tmp_name, st ? parts : NULL, st ? count : 0, st};
        c->output_hook(c->output_hook_user, &w);
    }
    int rc = renameat(dfd, o->tmp_name, dfd, o->name);
    int e = errno;
    if (rc) unlinkat(dfd, o->tmp_name, 0);
    close(dfd);
    if (rc) {
        fg_host_set_error(c, NULL, "cannot write %s: %s", o->path, strerror(e));
        discard_open(c, i);
        return FG_EIO;
    }
    open_output_free(o);
    c->open[i] = c->open[--c->open_count];
    return FG_OK;
}

static int h_output_commit(const fg_host *h, const char *path) {
    fg_host_ctx *c = ctx_of(h);
    long i = find_open(c, path);
    if (i < 0) {
        fg_host_set_error(c, NULL, "output_commit: %s was not begun", path ? path : "(null)");
        return FG_EINVAL;
    }
    return commit_open(c, (size_t)i, NULL, 0, NULL);
}

/* Write parts[0 .. count) to the descriptor, 64 pieces a call, resuming
 * after short writes.  0, or -1 with errno. */
static int write_parts(int fd, const fg_file_part *parts, size_t count) {
    struct iovec v[64];
    size_t i = 0, skip = 0; /* the next part, and the bytes of it written */
    while (i < count) {
        int n = 0;
        for (size_t k = i; k < count && n < 64; k++, n++) {
            v[n].iov_base = (char *)parts[k].data + (k == i ? skip : 0);
            v[n].iov_len = parts[k].size - (k == i ? skip : 0);
        }
        ssize_t w = writev(fd, v, n);
        if (w < 0 && errno == EINTR) continue;
        if (w < 0) return -1;
        size_t done = (size_t)w;
        if (done == 0 && v[0].iov_len) return errno = EIO, -1;
        while (i < count && done >= parts[i].size - skip) done -= parts[i].size - skip, i++, skip = 0;
        skip += done;
    }
    return 0;
}

/* Write an output whole from memory (the hook sees its bytes and its
 * stamps).  FG_OK, or the error set and nothing left behind. */
static int write_output(fg_host_ctx *c, const char *path, const fg_file_part *parts, size_t count) {
    int fd = begin_output(c, path);
    if (fd < 0) return FG_EIO;
    struct stat st;
    int bad = write_parts(fd, parts, count) || fstat(fd, &st);
    int e = errno;
    if (close(fd) && !bad) bad = 1, e = errno;
    size_t i = c->open_count - 1; /* begin_output put it last */
    if (bad) {
        fg_host_set_error(c, NULL, "%s: write error: %s", c->open[i].path, strerror(e));
        discard_open(c, i);
        return FG_EIO;
    }
    return commit_open(c, i, parts, count, &st);
}

/* Parts a node gives: an array unless empty, each with data unless empty. */
static int parts_ok(const fg_file_part *parts, size_t count) {
    if (count && !parts) return 0;
    for (size_t i = 0; i < count; i++)
        if (parts[i].size && !parts[i].data) return 0;
    return 1;
}

static int h_output_write(const fg_host *h, const char *path, const fg_file_part *parts, size_t count) {
    fg_host_ctx *c = ctx_of(h);
    if (!parts_ok(parts, count)) {
        fg_host_set_error(c, NULL, "output_write: %s: a part without its bytes", path ? path : "(null)");
        return FG_EINVAL;
    }
    return write_output(c, path, parts, count);
}

static void h_output_abort(const fg_host *h, const char *path) {
    fg_host_ctx *c = ctx_of(h);
    long i = find_open(c, path);
    if (i >= 0) discard_open(c, (size_t)i);
}

/* ---- files many runs share ------------------------------------------- */

static int h_shared_file(const fg_host *h, const char *name, const fg_file_part *parts, size_t count,
                         const char *beside, char *rel, size_t rel_size) {
    fg_host_ctx *c = ctx_of(h);
    if (!c->shared_dir || !beside || !rel || !rel_size || !parts_ok(parts, count)) {
        fg_host_set_error(c, NULL, "shared_file: %s",
                          c->shared_dir ? "bad arguments" : "this run has no shared folder");
        return FG_EINVAL;
    }
    if (!name || !*name || name[0] == '.' || strchr(name, '/')) {
        fg_host_set_error(c, NULL, "shared_file: \"%s\" is not a file name", name ? name : "");
        return FG_EINVAL;
    }
    char *file = fg_shared_file_name(name, parts, count);
    char *path = file ? fg_strfmt("%s/%s", c->shared_dir, file) : NULL;
    char *from = absolute(beside);
    char *slash = from ? strrchr(from, '/') : NULL;
    if (slash) *(slash == from ? slash + 1 : slash) = 0;
    char *relative = path && slash ? fg_path_relative(from, path) : NULL;
    int rc = FG_OK;
    if (!relative) rc = FG_ENOMEM;
    else if (strlen(relative) >= rel_size)
        rc = FG_EINVAL, fg_host_set_error(c, NULL, "shared_file: %s is too long", relative);
    /* Written as any output (a temporary file renamed into place, no link
     * followed): rows racing to write it rename the same bytes. */
    if (rc == FG_OK && !fg_shared_file_holds(path, parts, count) && (rc = write_output(c, path, parts, count)) == FG_OK)
        fg_shared_file_vouch(path);
    if (rc == FG_OK) {
        strcpy(rel, relative);
        if (c->shared_used && fg_shared_used_add(c->shared_used, path)) rc = FG_ENOMEM;
    }
    if (rc == FG_ENOMEM && !c->error) fg_host_set_error(c, NULL, "out of memory");
    free(file);
    free(path);
    free(from);
    free(relative);
    return rc;
}

/* ---- file dependencies ---------------------------------------------- */

int fg_file_deps_push(fg_file_deps *d, const char *path, uint64_t identity) {
    if (grow((void **)&d->items, &d->cap, d->count, sizeof *d->items)) return -1;
    char *copy = fg_strdup(path);
    if (!copy) return -1;
    d->items[d->count++] = (fg_file_dep){copy, identity};
    return 0;
}

int fg_file_deps_add(fg_file_deps *d, const char *path) {
    char *norm = absolute(path);
    int rc = -1;
    if (norm) {
        rc = 0;
        size_t i = 0;
        while (i < d->count && strcmp(d->items[i].path, norm) != 0) i++;
        if (i == d->count) {
            int unsettled;
            uint64_t id = fg_file_identity_recent(norm, &unsettled);
            rc = fg_file_deps_push(d, norm, id);
            if (!rc && unsettled) d->unsettled = 1;
        }
    }
    free(norm);
    if (rc) d->lost = 1;
    return rc;
}

/* An environment variable's identity: whether it is set, and its value. */
static uint64_t env_identity(const char *name) {
    const char *v = getenv(name);
    fg_hasher h;
    fg_hash_init(&h);
    fg_hash_str(&h, "env");
    fg_hash_u64(&h, v != NULL);
    fg_hash_str(&h, v ? v : "");
    return fg_hash_final(&h);
}

/* A dependency's identity now (or, when `recent`, as recently seen): "$NAME"
 * is a variable, anything else a file. */
static uint64_t dep_identity(const char *dep, int recent) {
    if (dep[0] == '$') return env_identity(dep + 1);
    return recent ? fg_file_identity_recent(dep, NULL) : fg_file_identity(dep, NULL);
}

int fg_file_deps_add_env(fg_file_deps *d, const char *name) {
    char *dep = fg_strfmt("$%s", name);
    int rc = dep ? 0 : -1;
    size_t i = 0;
    while (dep && i < d->count && strcmp(d->items[i].path, dep) != 0) i++;
    if (dep && i == d->count) rc = fg_file_deps_push(d, dep, env_identity(name));
    free(dep);
    if (rc) d->lost = 1;
    return rc;
}

static const char *deps_changed(const fg_file_deps *d, int recent) {
    for (size_t i = 0; i < d->count; i++)
        if (dep_identity(d->items[i].path, recent) != d->items[i].identity) return d->items[i].path;
    return NULL;
}

const char *fg_file_deps_changed(const fg_file_deps *d) { return deps_changed(d, 0); }

const char *fg_file_deps_changed_recently(const fg_file_deps *d) { return deps_changed(d, 1); }

uint64_t fg_file_deps_hash(const fg_file_deps *d) {
    if (!d->count) return 0;
    fg_hasher h;
    fg_hash_init(&h);
    for (size_t i = 0; i < d->count; i++) {
        fg_hash_str(&h, d->items[i].path);
        fg_hash_u64(&h, d->items[i].identity);
    }
    return fg_hash_final(&h);
}

void fg_file_deps_free(fg_file_deps *d) {
    for (size_t i = 0; i < d->count; i++) free(d->items[i].path);
    free(d->items);
    memset(d, 0, sizeof *d);
}

static int h_depends_on_file(const fg_host *h, const char *path) {
    /* An empty name is no file: nothing to watch. */
    if (!path || !*path) return FG_OK;
    return fg_file_deps_add(&ctx_of(h)->deps, path) ? FG_ENOMEM : FG_OK;
}

static void h_keep_in_memory(const fg_host *h) { ctx_of(h)->memory_only = 1; }

static int h_depends_on_env(const fg_host *h, const char *name) {
    if (!name || !*name || strchr(name, '=')) {
        ctx_of(h)->deps.lost = 1; /* not a variable: what it stands for cannot be watched */
        return FG_EINVAL;
    }
    return fg_file_deps_add_env(&ctx_of(h)->deps, name) ? FG_ENOMEM : FG_OK;
}

/* ---- the intensity curve -------------------------------------------- */

static int h_curve_eval(const fg_host *h, const char *json, const char *json_path, double fps, size_t frames,
                        float *out) {
    const char *at = json_path ? json_path : "";
    if (!json) {
        h_error(h, at[0] ? at : NULL, "no curve given");
        return FG_EINVAL;
    }
    if (frames && (!out || !(fps > 0) || !isfinite(fps))) {
        h_error(h, NULL, "curve_eval: %zu frames at %g fps into %s", frames, fps, out ? "out" : "no array");
        return FG_EINVAL;
    }
    fg_curve c;
    char path[64] = "", full[256];
    char err[256] = "";
    if (fg_curve_parse(json, &c, path, sizeof path, err, sizeof err)) {
        fg_curve_free(&c);
        snprintf(full, sizeof full, "%s%s%s", at, at[0] && path[0] ? "." : "", path);
        h_error(h, full[0] ? full : NULL, "%s", err);
        return FG_EINVAL;
    }
    if (frames && fg_curve_prepare(&c, (double)frames / fps)) {
        fg_curve_free(&c);
        h_error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t f = 0; f < frames; f++) out[f] = (float)fg_curve_eval(&c, (double)f / fps);
    fg_curve_free(&c);
    return FG_OK;
}

/* ---- lifecycle ------------------------------------------------------ */

uint64_t fg_host_node_seed(uint64_t graph_seed, const char *node_id) {
    uint64_t h = 1469598103934665603ull;
    for (const char *s = node_id; s && *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ull;
    fg_rng r;
    fg_rng_seed(&r, graph_seed ^ h);
    return fg_rng_next(&r);
}

void fg_host_init(fg_host_ctx *c, const char *node_id, const char *type_id, const fg_plugin *plugin,
                  uint64_t graph_seed) {
    memset(c, 0, sizeof *c);
    c->host.struct_size = sizeof(fg_host);
    c->host.abi_major = FG_ABI_MAJOR;
    c->host.abi_minor = FG_ABI_MINOR;
    c->host.log = h_log;
    c->host.error = h_error;
    c->host.alloc = h_alloc;
    c->host.free = h_free;
    c->host.strdup = h_strdup;
    c->host.buffer_new = h_buffer_new;
    c->host.buffer_alloc = h_buffer_alloc;
    c->host.buffer_strdup = h_buffer_strdup;
    c->host.progress = h_progress;
    c->host.random = h_random;
    c->host.resource_dir = h_resource_dir;
    c->host.cache_dir = h_cache_dir;
    c->host.output_begin = h_output_begin;
    c->host.output_commit = h_output_commit;
    c->host.output_abort = h_output_abort;
    c->host.output_open = h_output_open;
    c->host.depends_on_file = h_depends_on_file;
    c->host.depends_on_env = h_depends_on_env;
    c->host.curve_eval = h_curve_eval;
    c->host.keep_in_memory = h_keep_in_memory;
    c->host.shared_file = h_shared_file;
    c->host.output_write = h_output_write;
    c->node_id = node_id ? node_id : "";
    c->type_id = type_id ? type_id : "";
    c->plugin = plugin;
    c->log_level = FG_LOG_INFO;
    c->seed = fg_host_node_seed(graph_seed, node_id);
    fg_rng_seed(&c->rng, c->seed);
}

void fg_host_begin_call(fg_host_ctx *c) {
    free(c->error);
    free(c->error_path);
    c->error = c->error_path = NULL;
    fg_rng_seed(&c->rng, c->seed); /* same stream on every evaluation */
}

void fg_host_end_call(fg_host_ctx *c, int ok, fg_buffer *const *keep, size_t keep_count) {
    if (ok && c->open_count)
        h_log(&c->host, FG_LOG_WARN, "%zu output(s) left open were discarded (call output_commit)", c->open_count);
    while (c->open_count) discard_open(c, c->open_count - 1);
    for (size_t i = 0; i < c->made_count; i++) {
        int kept = 0;
        for (size_t k = 0; k < keep_count; k++)
            if (keep[k] == c->made[i]) kept = 1;
        if (!kept) fg_buffer_free(c->made[i]);
    }
    c->made_count = 0;
}

void fg_host_cleanup(fg_host_ctx *c) {
    fg_host_end_call(c, 0, NULL, 0);
    free(c->made);
    free(c->open);
    free(c->error);
    free(c->error_path);
    free(c->cache_dir);
    fg_host_free_tracked(c->tracked, c->tracked_count);
    fg_file_deps_free(&c->deps);
    c->tracked = NULL;
    c->tracked_count = c->tracked_cap = 0;
    c->made = NULL;
    c->open = NULL;
    c->error = c->error_path = c->cache_dir = NULL;
}
