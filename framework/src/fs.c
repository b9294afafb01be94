#define _GNU_SOURCE /* O_NOFOLLOW, O_DIRECTORY, getrandom */
#include "fg_fs.h"
#include "fg_error.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- walking without links ------------------------------------------ */

int fg_fs_open_dir_below(int base, const char *rel, int create) {
    int fd = openat(base, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return -1;
    char *copy = fg_strdup(rel ? rel : "");
    if (!copy) {
        close(fd);
        errno = ENOMEM;
        return -1;
    }
    char *save = NULL;
    for (char *part = strtok_r(copy, "/", &save); part; part = strtok_r(NULL, "/", &save)) {
        if (strcmp(part, ".") == 0) continue;
        if (strcmp(part, "..") == 0) {
            errno = EINVAL;
            goto fail;
        }
        if (create && mkdirat(fd, part, 0777) && errno != EEXIST) goto fail;
        int next = openat(fd, part, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (next < 0) {
            /* O_DIRECTORY|O_NOFOLLOW on a link gives ENOTDIR: say ELOOP. */
            struct stat st;
            if (fstatat(fd, part, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode)) errno = ELOOP;
            goto fail;
        }
        close(fd);
        fd = next;
    }
    free(copy);
    return fd;
fail:;
    int e = errno;
    free(copy);
    close(fd);
    errno = e;
    return -1;
}

/* ---- temporary names ------------------------------------------------ */

#define TEMP_TAG ".tmp-"
#define RANDOM_HEX 16
/* Keeps ".NAME.tmp-PID-RANDOM" within NAME_MAX (255). */
#define NAME_KEEP 200

static uint64_t random_u64(void) {
    uint64_t r;
    if (getrandom(&r, sizeof r, GRND_NONBLOCK) == (ssize_t)sizeof r) return r;
    /* No entropy source: time and address still differ from run to run. */
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    static _Atomic uint64_t counter;
    return ((uint64_t)ts.tv_nsec << 20) ^ (uint64_t)ts.tv_sec ^ ((uint64_t)getpid() << 40) ^ (uint64_t)(uintptr_t)&ts ^
           (atomic_fetch_add(&counter, 1) * 0x9e3779b97f4a7c15ull);
}

/* The machine a pid belongs to, in the first 4 of the random digits: a
 * folder shared with another host (or a container with pids of its own)
 * never has that host's live files taken for a dead local process's. */
static unsigned host_tag(void) {
    char host[256] = "";
    gethostname(host, sizeof host - 1);
    uint32_t h = 2166136261u;
    for (const char *c = host; *c; c++) h = (h ^ (unsigned char)*c) * 16777619u;
    return (h ^ (h >> 16)) & 0xffffu;
}

int fg_fs_create_temp(int dirfd, const char *name, char **tmp_name) {
    *tmp_name = NULL;
    for (int attempt = 0; attempt < 16; attempt++) {
        char *t = fg_strfmt(".%.*s" TEMP_TAG "%ld-%04x%012llx", NAME_KEEP, name, (long)getpid(), host_tag(),
                            (unsigned long long)(random_u64() & 0xffffffffffffull));
        if (!t) {
            errno = ENOMEM;
            return -1;
        }
        int fd = openat(dirfd, t, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd >= 0) {
            *tmp_name = t;
            return fd;
        }
        int e = errno;
        free(t);
        errno = e;
        if (e != EEXIST) return -1;
    }
    return -1;
}

/* The host tag of a name fg_fs_temp_name_pid accepted. */
static unsigned name_host_tag(const char *name) {
    const char *hex = name + strlen(name) - RANDOM_HEX;
    unsigned tag = 0;
    for (int i = 0; i < 4; i++) tag = tag * 16 + (unsigned)(hex[i] <= '9' ? hex[i] - '0' : hex[i] - 'a' + 10);
    return tag;
}

int fg_fs_temp_name_pid(const char *name, long *pid) {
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
    return 1;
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
        if (!(maybe_dir && depth > 0) && !fg_fs_temp_name_pid(e->d_name, &pid)) continue;
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW)) continue;
        if (S_ISDIR(st.st_mode) && depth > 0) {
            int sub = openat(dirfd(d), e->d_name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (sub >= 0) removed += sweep_fd(sub, depth - 1);
        } else if (S_ISREG(st.st_mode) && st.st_uid == geteuid() && fg_fs_temp_name_pid(e->d_name, &pid) &&
                   name_host_tag(e->d_name) == host_tag() && process_gone(pid) &&
                   unlinkat(dirfd(d), e->d_name, 0) == 0) {
            removed++;
        }
    }
    closedir(d);
    return removed;
}

size_t fg_fs_sweep_stale_temps(const char *dir, int depth) {
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    return fd < 0 ? 0 : sweep_fd(fd, depth);
}

/* ---- live temporary files, for a signal handler --------------------- */

/* A list that only grows: a slot, once linked, stays; its path is claimed
 * with an atomic exchange, so the handler and the thread that forgets a
 * file never both own it. */
typedef struct temp_slot {
    _Atomic(char *) path;
    struct temp_slot *next;
} temp_slot;

static _Atomic(temp_slot *) temp_slots;

void *fg_fs_track_temp(const char *path) {
    char *copy = fg_strdup(path);
    if (!copy) return NULL;
    for (temp_slot *s = atomic_load(&temp_slots); s; s = s->next) {
        char *expected = NULL;
        if (atomic_compare_exchange_strong(&s->path, &expected, copy)) return s;
    }
    temp_slot *s = malloc(sizeof *s);
    if (!s) {
        free(copy);
        return NULL;
    }
    atomic_init(&s->path, copy);
    s->next = atomic_load(&temp_slots);
    while (!atomic_compare_exchange_weak(&temp_slots, &s->next, s)) {}
    return s;
}

void fg_fs_forget_temp(void *handle) {
    if (!handle) return;
    free(atomic_exchange(&((temp_slot *)handle)->path, NULL));
}

void fg_fs_remove_live_temps(void) {
    for (temp_slot *s = atomic_load(&temp_slots); s; s = s->next) {
        char *p = atomic_exchange(&s->path, NULL);
        if (p) unlink(p); /* not freed: free() is not async-signal-safe */
    }
}
