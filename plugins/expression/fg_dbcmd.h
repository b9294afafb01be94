/* fg_dbcmd — `facegraph db simulate|import|build|info|check` and the
 * default database the sampler uses when its `database` param is empty. */
#ifndef FG_DBCMD_H
#define FG_DBCMD_H
#include <facegraph/plugin.h>
#include <stddef.h>

#include "fg_eutil.h"

/* Version of the default database's recipe (simulation + processing): the
 * cache file is default-<FG_DEFAULT_DB_VERSION>.db.  Bump it whenever
 * fg_esim, fg_au, fg_ebuild or the defaults here change what the database
 * holds, so no user keeps sampling a stale cache; older versions' files are
 * removed when the new one is made.
 *   2: clearly performed emotions (intensity 60-100 % of a near-apex take),
 *      realistic AU amplitudes, 0.1 mm marker noise, 9 Hz noise filter,
 *      monotone cubic time warp. */
#define FG_DEFAULT_DB_VERSION 2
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
