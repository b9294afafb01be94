/* fg_etmp — temporary files of the database commands, and what happens to
 * them when a command is killed.
 *
 * A database is written beside its destination under the temporary name
 * of fg_files_temp_path, ".DEST.tmp-PID-RANDOM" (unguessable, so no other
 * user can plant a file or a symlink at the name in advance; SQLite makes
 * the file, fg_edb_create with O_EXCL | O_NOFOLLOW) and renamed into place.
 *
 * SIGINT and SIGTERM during the write only raise a flag: the progress
 * callback then cancels the work, the file is removed and the command
 * exits 130 / 143.  A handler they replaced (the runner's) is called after
 * that, when fg_etmp_signals_end restores it.  A file left
 * by SIGKILL or a crash is removed by fg_etmp_sweep at the next start,
 * once its process is known to be dead.
 *
 * The runner's outputs get the same names and sweep (fg_files); what is
 * the database's own here is the SQLite journals beside the file and the
 * signal handling. */
#ifndef FG_ETMP_H
#define FG_ETMP_H
#include <stddef.h>

#include "fg_eutil.h"

/* The name of a new temporary file for `dest` (not created). */
int fg_etmp_name(const char *dest, char *tmp, size_t len, char *err, size_t err_len);

/* Remove the temporary files in `dir` whose destination's name starts with
 * `prefix` (and the SQLite journals beside them: "DEST" for one
 * destination, "default-" for any default database) and whose process no
 * longer exists.  Returns how many were removed. */
size_t fg_etmp_sweep(const char *dir, const char *prefix);

/* Catch SIGINT and SIGTERM until fg_etmp_signals_end (calls nest). */
void fg_etmp_signals_begin(void);
/* The signal caught since the outermost begin, or 0. */
int fg_etmp_signal_caught(void);
/* Restore the handlers (those not changed meanwhile by the handler they
 * replaced), then raise a caught signal again if its replaced handler is a
 * function, so that handler runs once our files are removed.  Returns the
 * signal caught, or 0. */
int fg_etmp_signals_end(void);
/* 1 if `sig` was left to its default action when we caught it (so the
 * process should die of it once its files are removed). */
int fg_etmp_signal_was_default(int sig);

#endif
