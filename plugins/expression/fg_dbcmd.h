/* fg_dbcmd — `facegraph db simulate|import|build|info|check` and making
 * the default database the sampler uses when its `database` param is
 * empty. */
#ifndef FG_DBCMD_H
#define FG_DBCMD_H
#include <facegraph/plugin.h>
#include <stddef.h>

#include "fg_default_db.h"
#include "fg_eutil.h"

/* The command's main: exit 0 ok, 1 run-time failure, 2 bad input. */
int fg_dbcmd_main(int argc, char **argv, const fg_host *h);

/* Make the default database at `path` (fg_default_db.h: the sampler
 * calls this through fg_default_db_ensure on first use),
 * with progress through the host, and remove older versions beside it. */
int fg_dbcmd_make_default(const fg_host *h, const char *path, char *err, size_t err_len);

/* Write a new database atomically: simulate into a temporary file beside
 * `path`, build it, then rename it into place. */
int fg_dbcmd_simulate_build(const char *path, size_t sentences, uint64_t seed, int timing, int build, const fg_host *h,
                            char *err, size_t err_len);

#endif
