/*
 * facegraph/fg_file.h — open a file of outside data for reading, safely.
 *
 * A path a graph or a user names may be a FIFO (open() would wait for a
 * writer forever), a device or a directory.  fg_file_open_read() opens only
 * regular files: it checks the path first (a device is never opened), opens
 * with O_NONBLOCK (a FIFO swapped in between cannot block), checks the
 * descriptor again, then clears O_NONBLOCK.  POSIX only (define
 * _POSIX_C_SOURCE 200809L before any include in strict C11); header-only so
 * that plugins and the framework share it without linking anything.
 */
#ifndef FACEGRAPH_FG_FILE_H
#define FACEGRAPH_FG_FILE_H

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A descriptor open for reading (close-on-exec), or -1 with errno set and
 * *why (if not NULL) a short reason: strerror(errno), or "not a regular
 * file".  *size_out (if not NULL) gets the file's size. */
static inline int fg_file_open_read(const char *path, const char **why, off_t *size_out) {
    struct stat st;
    const char *not_regular = "not a regular file";
    if (stat(path, &st) != 0) {
        if (why) *why = strerror(errno);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        if (why) *why = not_regular;
        errno = EINVAL;
        return -1;
    }
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        if (why) *why = strerror(errno);
        return -1;
    }
    int flags;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || (flags = fcntl(fd, F_GETFL)) < 0 ||
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) {
        close(fd);
        if (why) *why = not_regular;
        errno = EINVAL;
        return -1;
    }
    if (size_out) *size_out = st.st_size;
    return fd;
}

/* The same as a stdio stream ("rb"), or NULL with errno and *why set. */
static inline FILE *fg_file_fopen_read(const char *path, const char **why) {
    int fd = fg_file_open_read(path, why, NULL);
    if (fd < 0) return NULL;
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        if (why) *why = strerror(errno);
        close(fd);
    }
    return f;
}

/* Whether a and b describe the same file, unchanged: the same device,
 * inode, size, modification and change time.  What was read from a file
 * can stand for it while this holds, unless it was rewritten in place
 * within one tick of the file system's clock. */
static inline int fg_file_same(const struct stat *a, const struct stat *b) {
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
           a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec &&
           a->st_ctim.tv_sec == b->st_ctim.tv_sec && a->st_ctim.tv_nsec == b->st_ctim.tv_nsec;
}

#endif
