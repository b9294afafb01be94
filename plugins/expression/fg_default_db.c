#define _GNU_SOURCE /* flock */
#include "fg_default_db.h"

#include <fcntl.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fg_dbcmd.h"
#include "fg_etmp.h"

int fg_default_db_path(const fg_host *h, char *path, size_t len, char *err, size_t err_len) {
    const char *dir = h && h->cache_dir ? h->cache_dir(h) : NULL;
    if (!dir || !dir[0]) {
        fg_eerr_set(err, err_len, "no cache directory for the default expression database; set the 'database' param");
        return FG_EIO;
    }
    /* Room for the lock file's name beside it, too. */
    int n = snprintf(path, len, "%s/default-%d.db", dir, FG_DEFAULT_DB_VERSION);
    if (n < 0 || (size_t)n + sizeof ".lock" > len) {
        fg_eerr_set(err, err_len, "the cache directory's path is too long (%zu bytes at most): %s",
                    len - sizeof "/default-00.db.lock", dir);
        return FG_EINVAL;
    }
    return FG_OK;
}

int fg_default_db_ensure(const fg_host *h, char *path, size_t len, char *err, size_t err_len) {
    int rc = fg_default_db_path(h, path, len, err, err_len);
    /* Once per process: the temporary files of makers that were killed. */
    static atomic_int swept;
    if (!rc && !atomic_exchange(&swept, 1)) fg_etmp_sweep(h->cache_dir(h), "default-");
    struct stat sb;
    if (rc || stat(path, &sb) == 0) return rc;
    /* One maker at a time per cache: processes that start together (a
     * batch, parallel tests) wait for the first one's database instead of
     * each making one and replacing the file under the others, which would
     * change its identity and so every cache key computed from it. */
    char lock_path[FG_DEFAULT_DB_PATH_MAX];
    snprintf(lock_path, sizeof lock_path, "%s.lock", path); /* fits: fg_default_db_path */
    int lock = open(lock_path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (lock >= 0 && flock(lock, LOCK_EX) != 0) {
        close(lock);
        lock = -1;
    }
    rc = stat(path, &sb) == 0 ? FG_OK : fg_dbcmd_make_default(h, path, err, err_len);
    if (lock >= 0) close(lock); /* releases the lock */
    return rc;
}
