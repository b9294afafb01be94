/* fg_files — files written whole or not at all, and the temporary names
 * that make it so.
 *
 * A file is written to a new temporary file beside its destination and
 * renamed into place, so a reader never sees half of it and a failure
 * leaves nothing behind.  The temporary name is ".NAME.tmp-PID-RANDOM"
 * (RANDOM: 16 hex digits, the first 4 a tag of the host), unguessable, and
 * the file is created with O_CREAT|O_EXCL|O_NOFOLLOW: a file or link that
 * someone planted in the folder is never written through.  The same name
 * says whose a leftover is, so fg_files_sweep_stale removes those of
 * processes that are gone and cache cleaners recognise them.
 *
 * Errors: FG_OK or a negative FG_E* code with one line in err (err_len
 * bytes), naming the destination; -1 with errno for the descriptor-level
 * helpers. */
#ifndef FG_FILES_H
#define FG_FILES_H

#include <stddef.h>
#include <stdio.h>

/* A file being written: write to f, then fg_files_commit or _abort. */
typedef struct fg_files_out {
    FILE *f;
    char *path;     /* the destination, as given */
    char *tmp_path; /* the temporary file (for messages, and trackers that remove it on a signal) */
    int dirfd;      /* the destination's folder */
    char *name, *tmp_name;
} fg_files_out;

/* Flags of fg_files_commit and fg_files_write. */
enum { FG_FILES_SYNC = 1 /* fsync the file before the rename */ };

/* Create the temporary file for `path` (mode as given, less the umask). */
int fg_files_begin(fg_files_out *o, const char *path, int mode, char *err, size_t err_len);
/* Flush, close and rename into place; on any failure the temporary file is
 * removed.  Frees what begin allocated either way. */
int fg_files_commit(fg_files_out *o, int flags, char *err, size_t err_len);
/* Remove the temporary file and free.  A zeroed or committed o is fine. */
void fg_files_abort(fg_files_out *o);
/* All n bytes of p to fd, resuming after short writes and EINTR: 0, or
 * -1 with errno (EIO when write gives 0). */
int fg_files_write_all(int fd, const void *p, size_t n);

/* The whole of data[len] as path. */
int fg_files_write(const char *path, const void *data, size_t len, int mode, int flags, char *err, size_t err_len);

/* Create a new temporary file for `name` in the folder `dirfd` (flags
 * O_WRONLY|O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC).  *tmp_name receives its
 * name (malloc'ed).  Returns the descriptor, or -1 with errno. */
int fg_files_temp_create(int dirfd, const char *name, int mode, char **tmp_name);
/* 1 if `name` is a temporary name of this library; *pid is then the
 * process that made it, and target (if not NULL) receives the name it
 * stands for ("x.png" for ".x.png.tmp-12-…"; cut to target_len). */
int fg_files_temp_pid(const char *name, long *pid, char *target, size_t target_len);
/* The name only (for writers that must create the file themselves, such
 * as SQLite): "DIR/.BASE.tmp-PID-RANDOM" for path "DIR/BASE", into
 * buf[len].  Returns FG_OK or FG_EINVAL (too long). */
int fg_files_temp_path(const char *path, char *buf, size_t len);

/* Remove the temporary files of processes that no longer run from `dir`
 * and (up to `depth` levels of) its subfolders, never following a link.
 * Only regular files of this user whose name fg_files_temp_pid accepts,
 * made on this host by a process that is gone, are removed.  Returns how
 * many. */
size_t fg_files_sweep_stale(const char *dir, int depth);

#endif
