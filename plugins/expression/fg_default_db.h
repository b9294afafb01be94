/* fg_default_db — where the default expression database lives, and
 * making it on first use (simulated and built by fg_dbcmd_make_default, in
 * the same plugin file as the sampler). */
#ifndef FG_DEFAULT_DB_H
#define FG_DEFAULT_DB_H
#include <facegraph/plugin.h>
#include <stddef.h>

#include "fg_eutil.h"

/* Version of the default database's recipe (simulation + processing +
 * schema): the cache file is default-<FG_DEFAULT_DB_VERSION>.db.  Bump it
 * whenever fg_esim, fg_au, fg_ebuild, the schema or the defaults change
 * what the database holds, so no user keeps sampling a stale cache; older
 * versions' files are removed when the new one is made.
 *   2: clearly performed emotions (intensity 60-100 % of a near-apex take),
 *      realistic AU amplitudes, 0.1 mm marker noise, 9 Hz noise filter,
 *      monotone cubic time warp.
 *   3: schema 2 (the sampler's stored index), grid of 8 per bucket;
 *   4: the same with 256 per bucket (a version-3 order no longer checks);
 *   5: schema 3 (version 4's file is schema 2, which readers now refuse);
 *   6: the build record (meta build.takes) that db check and the sampler
 *      compare with the takes in the file;
 *   7: readable emotions: larger brow, cheek, nose and lip-corner AUs,
 *      sad and fear no longer cancel their inner-brow raise with AU4, and
 *      takes at 85-100 % of the apex as the recipe of version 2 says. */
#define FG_DEFAULT_DB_VERSION 7
/* The size of the path buffers fg_default_db_path and fg_default_db_ensure
 * fill (at most). */
#define FG_DEFAULT_DB_PATH_MAX 1200
#define FG_DEFAULT_DB_SENTENCES 40
#define FG_DEFAULT_DB_SEED 1

/* Path of the default database in the host's cache dir (it may not exist
 * yet). */
int fg_default_db_path(const fg_host *h, char *path, size_t len, char *err, size_t err_len);

/* The default database's path, made first if it does not exist (one
 * maker at a time per cache directory; the others wait for its file). */
int fg_default_db_ensure(const fg_host *h, char *path, size_t len, char *err, size_t err_len);

#endif
