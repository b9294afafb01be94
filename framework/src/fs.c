#define _GNU_SOURCE /* O_NOFOLLOW, O_DIRECTORY */
#include "fg_fs.h"
#include "fg_error.h"

#include <errno.h>
#include <fcntl.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- walking without links ------------------------------------------ */

/* The directory `part` below fd, not followed if a link; made first when
 * `create` and it is missing.  A descriptor, or -1 with errno. */
static int open_part(int fd, const char *part, int create) {
    const int flags = O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC;
    int next = openat(fd, part, flags);
    if (next < 0 && errno == ENOENT && create && (mkdirat(fd, part, 0777) == 0 || errno == EEXIST))
        next = openat(fd, part, flags);
    if (next < 0) {
        /* O_DIRECTORY|O_NOFOLLOW on a link gives ENOTDIR: say ELOOP. */
        int e = errno;
        struct stat st;
        errno = fstatat(fd, part, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode) ? ELOOP : e;
    }
    return next;
}

int fg_fs_open_dir_below(int base, const char *rel, int create) {
    char *copy = fg_strdup(rel ? rel : "");
    if (!copy) {
        errno = ENOMEM;
        return -1;
    }
    /* The walk starts at base itself (not a copy of it: a syscall less). */
    int fd = base;
    char *save = NULL;
    for (char *part = strtok_r(copy, "/", &save); part; part = strtok_r(NULL, "/", &save)) {
        if (strcmp(part, ".") == 0) continue;
        int next = strcmp(part, "..") == 0 ? (errno = EINVAL, -1) : open_part(fd, part, create);
        int e = errno;
        if (fd != base) close(fd);
        if (next < 0) {
            free(copy);
            errno = e;
            return -1;
        }
        fd = next;
    }
    free(copy);
    return fd != base ? fd : fcntl(base, F_DUPFD_CLOEXEC, 0);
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
