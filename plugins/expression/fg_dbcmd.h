/* fg_dbcmd — `facegraph db simulate|import|build|info|check` and the
 * default database the sampler uses when its `database` param is empty. */
#ifndef FG_DBCMD_H
#define FG_DBCMD_H
#include <facegraph/plugin.h>
#include <stddef.h>

#include "fg_eutil.h"

/* Version of the default database's recipe (simulation + processing): the
 * cache file is default-<FG_DEFAULT_DB_VERSION>.db. */
#define FG_DEFAULT_DB_VERSION 1
#define FG_DEFAULT_DB_SENTENCES 40
#define FG_DEFAULT_DB_SEED 1

/* The command's main: exit 0 ok, 1 run-time failure, 2 bad input. */
int fg_dbcmd_main(int argc, char **argv, const fg_host *h);

/* Path of the default database, simulated and built on first use (with
 * progress through the host) and reused after. */
int fg_dbcmd_default_db(const fg_host *h, char *path, size_t len, fg_eerr *err);

/* Write a new database atomically: simulate into a temporary file beside
 * `path`, build it, then rename it into place. */
int fg_dbcmd_simulate_build(const char *path, size_t sentences, uint64_t seed, int timing, int build,
                            const fg_host *h, fg_eerr *err);

#endif
