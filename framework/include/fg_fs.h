/*
 * fg_fs.h — writing files without following links planted by others.
 *
 * Output folders are walked one component at a time with O_NOFOLLOW, so a
 * symbolic link inside the output folder never redirects a write; temporary
 * files are made by fg_files_temp_create (an unpredictable name that says
 * whose they are, O_EXCL|O_NOFOLLOW).  Live temporary files are remembered
 * in a list a signal handler may walk, and those of dead processes are
 * swept away at the next start (fg_files_sweep_stale).
 */
#ifndef FG_FS_H
#define FG_FS_H

#include <stddef.h>
#include <sys/types.h>

#include "fg_files.h" /* the temporary names, their sweep and the atomic writer */

/* Open the directory `rel` (components separated by '/', may be "") below
 * the directory descriptor `base`, creating missing components when
 * `create`; a component that is a symbolic link fails with ELOOP, one that
 * is not a directory with ENOTDIR.  Returns a descriptor (O_CLOEXEC) or -1
 * with errno. */
int fg_fs_open_dir_below(int base, const char *rel, int create);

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
