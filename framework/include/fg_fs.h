/*
 * fg_fs.h — writing files without following links planted by others.
 *
 * Output folders are walked one component at a time with O_NOFOLLOW, so a
 * symbolic link inside the output folder never redirects a write; temporary
 * files get an unpredictable name that says whose they are
 * (".NAME.tmp-PID-RANDOM") and are created with O_EXCL|O_NOFOLLOW.  Live
 * temporary files are remembered in a list a signal handler may walk, and
 * those of dead processes are swept away at the next start.
 */
#ifndef FG_FS_H
#define FG_FS_H

#include <stddef.h>
#include <sys/types.h>

/* Open the directory `rel` (components separated by '/', may be "") below
 * the directory descriptor `base`, creating missing components when
 * `create`; a component that is a symbolic link fails with ELOOP, one that
 * is not a directory with ENOTDIR.  Returns a descriptor (O_CLOEXEC) or -1
 * with errno. */
int fg_fs_open_dir_below(int base, const char *rel, int create);

/* Create a new temporary file for `name` in the directory `dirfd`
 * (O_WRONLY|O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC, mode 0666 less the umask).
 * *tmp_name receives its name (malloc'ed).  Returns the descriptor or -1
 * with errno. */
int fg_fs_create_temp(int dirfd, const char *name, char **tmp_name);

/* 1 if `name` is a temporary name made by fg_fs_create_temp; *pid is then
 * the process that made it. */
int fg_fs_temp_name_pid(const char *name, long *pid);

/* Remove the temporary files of processes that no longer run from `dir`
 * and (up to `depth` levels of) its subdirectories, never following a
 * link.  Only regular files of this user whose name fg_fs_temp_name_pid
 * accepts, made on this host (a tag in the random part) by a process that
 * is gone, are removed.  Returns how many. */
size_t fg_fs_sweep_stale_temps(const char *dir, int depth);

/* Remember `path` (absolute) as a live temporary file that
 * fg_fs_remove_live_temps must delete; returns a handle for
 * fg_fs_forget_temp, or NULL when out of memory. */
void *fg_fs_track_temp(const char *path);
/* The file was renamed into place or removed: stop tracking it. */
void fg_fs_forget_temp(void *handle);
/* Delete every tracked temporary file.  Async-signal-safe: only unlink(2)
 * and atomic operations. */
void fg_fs_remove_live_temps(void);

#endif
