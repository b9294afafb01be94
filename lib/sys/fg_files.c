#define _GNU_SOURCE /* O_NOFOLLOW, getrandom */
#include "fg_err.h"
#include "fg_files.h"

#include <dirent.h>
#include <errno.h>
#include <facegraph/plugin.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define TEMP_TAG ".tmp-"
#define RANDOM_HEX 16
/* Keeps ".NAME.tmp-PID-RANDOM" within NAME_MAX (255). */
#define NAME_KEEP 200

/* ---- temporary names ------------------------------------------------ */

/* Random digits for a name, drawn 32 at a time: a batch writes several
 * files a row, and on some machines each syscall costs microseconds.  The
 * pool belongs to the process that drew it: a forked child draws its own,
 * so no name of its can be told from its parent's. */
static uint64_t random_u64(pid_t pid) {
    static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
    static uint64_t pool[32];
    static size_t left;
    static pid_t owner;
    pthread_mutex_lock(&lock);
    if (owner != pid) left = 0;
    if (!left && getrandom(pool, sizeof pool, GRND_NONBLOCK) == (ssize_t)sizeof pool) left = 32, owner = pid;
    uint64_t r;
    if (left) {
        r = pool[--left];
    } else { /* no entropy source: time and address still differ from run to run */
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        static uint64_t counter;
        r = ((uint64_t)ts.tv_nsec << 20) ^ (uint64_t)ts.tv_sec ^ ((uint64_t)pid << 40) ^ (uint64_t)(uintptr_t)&ts ^
            (++counter * 0x9e3779b97f4a7c15ull);
    }
    pthread_mutex_unlock(&lock);
    return r;
}

/* The machine a pid belongs to, in the first 4 of the random digits: a
 * folder shared with another host (or a container with pids of its own)
 * never has that host's live files taken for a dead local process's.
 * Worked out once per process. */
static unsigned host_tag(void) {
    static _Atomic unsigned tag; /* the tag + 1; 0: not yet */
    unsigned t = atomic_load(&tag);
    if (t) return t - 1;
    char host[256] = "";
    gethostname(host, sizeof host - 1);
    uint32_t h = 2166136261u;
    for (const char *c = host; *c; c++) h = (h ^ (unsigned char)*c) * 16777619u;
    t = (h ^ (h >> 16)) & 0xffffu;
    atomic_store(&tag, t + 1);
    return t;
}

static int temp_name(const char *name, char *buf, size_t len) {
    const pid_t pid = getpid();
    int n = snprintf(buf, len, ".%.*s" TEMP_TAG "%ld-%04x%012llx", NAME_KEEP, name, (long)pid, host_tag(),
                     (unsigned long long)(random_u64(pid) & 0xffffffffffffull));
    return n > 0 && (size_t)n < len ? 0 : -1;
}

int fg_files_temp_create(int dirfd, const char *name, int mode, char **tmp_name) {
    *tmp_name = NULL;
    for (int attempt = 0; attempt < 16; attempt++) {
        char t[NAME_KEEP + 64];
        if (temp_name(name, t, sizeof t)) {
            errno = ENAMETOOLONG;
            return -1;
        }
        int fd = openat(dirfd, t, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, (mode_t)mode);
        if (fd >= 0) {
            *tmp_name = strdup(t);
            if (*tmp_name) return fd;
            unlinkat(dirfd, t, 0);
            close(fd);
            errno = ENOMEM;
            return -1;
        }
        if (errno != EEXIST) return -1;
    }
    return -1;
}

int fg_files_temp_pid(const char *name, long *pid, char *target, size_t target_len) {
    if (name[0] != '.') return 0;
    /* The last TEMP_TAG: NAME itself may contain one. */
    const char *tag = NULL;
    for (const char *s = strstr(name, TEMP_TAG); s; s = strstr(s + 1, TEMP_TAG)) tag = s;
    if (!tag || tag == name + 1) return 0;
    const char *p = tag + strlen(TEMP_TAG);
    char *end;
    errno = 0;
    long v = strtol(p, &end, 10);
    if (end == p || *end != '-' || v <= 0 || errno) return 0;
    const char *hex = end + 1;
    for (int i = 0; i < RANDOM_HEX; i++)
        if (!((hex[i] >= '0' && hex[i] <= '9') || (hex[i] >= 'a' && hex[i] <= 'f'))) return 0;
    if (hex[RANDOM_HEX]) return 0;
    *pid = v;
    if (target && target_len) snprintf(target, target_len, "%.*s", (int)(tag - name - 1), name + 1);
    return 1;
}

/* The folder part of path ("." when none) and the last component. */
static int split_path(const char *path, char **dir, const char **base) {
    const char *slash = strrchr(path, '/');
    *base = slash ? slash + 1 : path;
    *dir = slash ? strndup(path, slash == path ? 1 : (size_t)(slash - path)) : strdup(".");
    return *dir && **base ? 0 : -1;
}

int fg_files_temp_path(const char *path, char *buf, size_t len) {
    char *dir;
    const char *base;
    char t[NAME_KEEP + 64];
    int bad = split_path(path, &dir, &base) || temp_name(base, t, sizeof t);
    int n = bad ? -1 : snprintf(buf, len, "%s/%s", dir, t);
    free(dir);
    return n > 0 && (size_t)n < len ? FG_OK : FG_EINVAL;
}

/* ---- writing whole files -------------------------------------------- */

static void out_free(fg_files_out *o) {
    if (o->dirfd > 0) close(o->dirfd);
    free(o->path);
    free(o->tmp_path);
    free(o->name);
    free(o->tmp_name);
    memset(o, 0, sizeof *o);
    o->dirfd = -1;
}

int fg_files_begin(fg_files_out *o, const char *path, int mode, char *err, size_t err_len) {
    memset(o, 0, sizeof *o);
    o->dirfd = -1;
    char *dir = NULL;
    const char *base = NULL;
    if (split_path(path, &dir, &base)) {
        fg_err_set(err, err_len, "%s: %s", path, dir ? "not a file name" : "out of memory");
        free(dir);
        return dir ? FG_EINVAL : FG_ENOMEM;
    }
    o->path = strdup(path);
    o->name = strdup(base);
    o->dirfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    int e = errno;
    if (o->dirfd < 0) {
        fg_err_set(err, err_len, "%s: cannot open the folder %s: %s", path, dir, strerror(e));
        free(dir);
        out_free(o);
        return FG_EIO;
    }
    int fd = o->path && o->name ? fg_files_temp_create(o->dirfd, base, mode, &o->tmp_name) : -1;
    e = o->path && o->name ? errno : ENOMEM;
    o->tmp_path = fd >= 0 ? malloc(strlen(dir) + strlen(o->tmp_name) + 2) : NULL;
    if (o->tmp_path) sprintf(o->tmp_path, "%s/%s", dir, o->tmp_name);
    o->f = o->tmp_path ? fdopen(fd, "wb") : NULL;
    free(dir);
    if (!o->f) {
        if (fd >= 0) {
            e = ENOMEM;
            close(fd);
            unlinkat(o->dirfd, o->tmp_name, 0);
        }
        fg_err_set(err, err_len, "%s: cannot create a temporary file beside it: %s", path, strerror(e));
        out_free(o);
        return e == ENOMEM ? FG_ENOMEM : FG_EIO;
    }
    return FG_OK;
}

int fg_files_commit(fg_files_out *o, int flags, char *err, size_t err_len) {
    if (!o->f) {
        fg_err_set(err, err_len, "%s: nothing to commit", o->path ? o->path : "?");
        fg_files_abort(o);
        return FG_EINVAL;
    }
    int bad = fflush(o->f) != 0 || ferror(o->f);
    int e = errno;
    if (!bad && (flags & FG_FILES_SYNC) && fsync(fileno(o->f)) != 0) bad = 1, e = errno;
    if (fclose(o->f) != 0 && !bad) bad = 1, e = errno;
    o->f = NULL;
    if (bad) {
        fg_err_set(err, err_len, "%s: cannot write: %s", o->path, strerror(e));
        fg_files_abort(o);
        return FG_EIO;
    }
    if (renameat(o->dirfd, o->tmp_name, o->dirfd, o->name) != 0) {
        fg_err_set(err, err_len, "%s: cannot rename %s into place: %s", o->path, o->tmp_path, strerror(errno));
        fg_files_abort(o);
        return FG_EIO;
    }
    out_free(o);
    return FG_OK;
}

void fg_files_abort(fg_files_out *o) {
    if (o->f) fclose(o->f);
    o->f = NULL;
    if (o->dirfd >= 0 && o->tmp_name) unlinkat(o->dirfd, o->tmp_name, 0);
    out_free(o);
}

int fg_files_write_all(int fd, const void *p, size_t n) {
    const unsigned char *b = p;
    while (n) {
        ssize_t k = write(fd, b, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) {
            if (k == 0) errno = EIO;
            return -1;
        }
        b += k;
        n -= (size_t)k;
    }
    return 0;
}

int fg_files_write(const char *path, const void *data, size_t len, int mode, int flags, char *err, size_t err_len) {
    fg_files_out o;
    int rc = fg_files_begin(&o, path, mode, err, err_len);
    if (rc) return rc;
    if (len && fwrite(data, 1, len, o.f) != len) {
        fg_err_set(err, err_len, "%s: cannot write: %s", path, strerror(errno));
        fg_files_abort(&o);
        return FG_EIO;
    }
    return fg_files_commit(&o, flags, err, err_len);
}

/* ---- leftovers ------------------------------------------------------ */

/* The host tag of a name fg_files_temp_pid accepted. */
static unsigned name_host_tag(const char *name) {
    const char *hex = name + strlen(name) - RANDOM_HEX;
    unsigned tag = 0;
    for (int i = 0; i < 4; i++) tag = tag * 16 + (unsigned)(hex[i] <= '9' ? hex[i] - '0' : hex[i] - 'a' + 10);
    return tag;
}

static int process_gone(long pid) { return kill((pid_t)pid, 0) != 0 && errno == ESRCH; }

static size_t sweep_fd(int dfd, int depth) {
    DIR *d = fdopendir(dfd);
    if (!d) {
        close(dfd);
        return 0;
    }
    size_t removed = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        long pid;
        /* Only folders and temporary names need a stat: an output folder
         * may hold thousands of frames. */
        int maybe_dir = e->d_type == DT_DIR || e->d_type == DT_UNKNOWN;
        int temp = fg_files_temp_pid(e->d_name, &pid, NULL, 0);
        if (!(maybe_dir && depth > 0) && !temp) continue;
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW)) continue;
        if (S_ISDIR(st.st_mode) && depth > 0) {
            int sub = openat(dirfd(d), e->d_name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (sub >= 0) removed += sweep_fd(sub, depth - 1);
        } else if (S_ISREG(st.st_mode) && st.st_uid == geteuid() && temp && name_host_tag(e->d_name) == host_tag() &&
                   process_gone(pid) && unlinkat(dirfd(d), e->d_name, 0) == 0) {
            removed++;
        }
    }
    closedir(d);
    return removed;
}

size_t fg_files_sweep_stale(const char *dir, int depth) {
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    return fd < 0 ? 0 : sweep_fd(fd, depth);
}
