#define _POSIX_C_SOURCE 200809L /* strdup, stat */
#include "fg_edb.h"
#include "fg_sampler.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <stdarg.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

static int all_finite_f(const void *blob, size_t count) {
    const unsigned char *p = blob;
    for (size_t i = 0; i < count; i++) {
        float v;
        memcpy(&v, p + i * sizeof v, sizeof v);
        if (!isfinite(v)) return 0;
    }
    return 1;
}

struct fg_edb {
    sqlite3 *sql;
    char *path;
    /* Work allowed on this connection, in thousands of SQLite VM steps: a
     * damaged b-tree can make a scan loop forever, so the work is bounded
     * by the file's size (budget_exceeded says why a query stopped). */
    uint64_t budget, spent;
    /* Rows read on this connection: a damaged file can also make a scan
     * start over and over, each time too short for the step budget, but
     * no reading of an intact file yields a row per 4 bytes of it (a row
     * takes more than that, and each table is read a few times at most). */
    uint64_t rows, row_cap;
};

/* Generous for any reading or building of an intact file (measured: a
 * check of the 40-sentence default database takes under 1 step per byte). */
#define WORK_STEPS_PER_BYTE 16
#define WORK_STEPS_FIXED 2000000ull

static int over_budget(void *ctx) {
    fg_edb *db = ctx;
    return ++db->spent > db->budget;
}

static void bound_work(fg_edb *db, uint64_t file_bytes) {
    db->budget = (file_bytes * WORK_STEPS_PER_BYTE + WORK_STEPS_FIXED) / 1000;
    db->row_cap = file_bytes / 4 + 10000;
    sqlite3_progress_handler(db->sql, 1000, over_budget, db);
}

static int budget_exceeded(const fg_edb *db) { return db->spent > db->budget; }

/* sqlite3_step within the bounds (SQLITE_INTERRUPT past them). */
static int step(fg_edb *db, sqlite3_stmt *st) {
    if (++db->rows > db->row_cap) {
        db->spent = db->budget + 1;
        return SQLITE_INTERRUPT;
    }
    return sqlite3_step(st);
}

/* Added in schema version 2, bucket_items in 3 (an older database gets it
 * anew, empty, on upgrade). */
#define SAMPLER_SQL                                                                     \
    "CREATE TABLE sampler(emotion INTEGER PRIMARY KEY, patch INTEGER NOT NULL,"         \
    " boundary INTEGER NOT NULL, take_count INTEGER NOT NULL, frames INTEGER NOT NULL," \
    " candidates INTEGER NOT NULL, bucket_items INTEGER NOT NULL, takes BLOB NOT NULL," \
    " coeffs BLOB NOT NULL, candidate_order BLOB NOT NULL);"

static const char *const schema_sql =
    "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "CREATE TABLE markers(idx INTEGER PRIMARY KEY, name TEXT NOT NULL, grp INTEGER NOT NULL,"
    " lost INTEGER NOT NULL, x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL);"
    "CREATE TABLE sentences(id INTEGER PRIMARY KEY, text TEXT NOT NULL, phonemes TEXT);"
    "CREATE TABLE takes(id INTEGER PRIMARY KEY, emotion TEXT NOT NULL,"
    " sentence_id INTEGER NOT NULL REFERENCES sentences(id), fps REAL NOT NULL,"
    " frames INTEGER NOT NULL, markers INTEGER NOT NULL, source TEXT);"
    "CREATE INDEX takes_emotion ON takes(emotion, sentence_id);"
    "CREATE TABLE alignments(take_id INTEGER NOT NULL REFERENCES takes(id), idx INTEGER NOT NULL,"
    " symbol TEXT NOT NULL, t0 REAL NOT NULL, t1 REAL NOT NULL, cls INTEGER NOT NULL,"
    " PRIMARY KEY(take_id, idx));"
    "CREATE TABLE raw_frames(take_id INTEGER PRIMARY KEY REFERENCES takes(id), data BLOB NOT NULL);"
    "CREATE TABLE sim_truth(take_id INTEGER PRIMARY KEY REFERENCES takes(id), time_map BLOB,"
    " au BLOB, au_count INTEGER, head BLOB);"
    "CREATE TABLE reference(id INTEGER PRIMARY KEY CHECK(id = 1), take_id INTEGER NOT NULL,"
    " frame INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE TABLE pure(take_id INTEGER PRIMARY KEY REFERENCES takes(id), frames INTEGER NOT NULL,"
    " data BLOB NOT NULL);"
    "CREATE TABLE models(emotion TEXT PRIMARY KEY, dims INTEGER NOT NULL,"
    " components INTEGER NOT NULL, mean BLOB NOT NULL, basis BLOB NOT NULL,"
    " variance BLOB NOT NULL, total REAL NOT NULL, covered REAL NOT NULL, samples INTEGER NOT NULL);"
    "CREATE TABLE coeffs(take_id INTEGER PRIMARY KEY REFERENCES takes(id), frames INTEGER NOT NULL,"
    " dims INTEGER NOT NULL, data BLOB NOT NULL);" SAMPLER_SQL;

/* Bounds of what a file may say, checked before anything is allocated
 * for it (as in fg_edb_list_takes). */
#define MAX_MARKERS 100000

static const char *const required_tables[] = {"meta",       "markers",   "sentences", "takes", "alignments",
                                              "raw_frames", "sim_truth", "reference", "pure",  "models",
                                              "coeffs",     "sampler",   NULL};

static int sql_fail(fg_edb *db, char *err, size_t err_len, const char *what) {
    if (budget_exceeded(db)) {
        fg_eerr_set(err, err_len, "%s: %s: damaged database (reading it does not end: a table loops)", db->path, what);
        return FG_EINVAL;
    }
    fg_eerr_set(err, err_len, "%s: %s: %s", db->path, what, sqlite3_errmsg(db->sql));
    return FG_EIO;
}

static int exec(fg_edb *db, const char *sql, char *err, size_t err_len) {
    char *msg = NULL;
    if (sqlite3_exec(db->sql, sql, NULL, NULL, &msg) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: %s", db->path, msg ? msg : sqlite3_errmsg(db->sql));
        sqlite3_free(msg);
        return FG_EIO;
    }
    return FG_OK;
}

static int prepare(fg_edb *db, const char *sql, sqlite3_stmt **st, char *err, size_t err_len) {
    if (sqlite3_prepare_v2(db->sql, sql, -1, st, NULL) != SQLITE_OK) return sql_fail(db, err, err_len, "query");
    return FG_OK;
}

/* Step a statement that returns no rows, then finalize it. */
static int step_done(fg_edb *db, sqlite3_stmt *st, char *err, size_t err_len, const char *what) {
    int rc = step(db, st) == SQLITE_DONE ? FG_OK : sql_fail(db, err, err_len, what);
    sqlite3_finalize(st);
    return rc;
}

/* Bind a blob, noting a failure (a value over SQLite's size limit) that
 * would otherwise store NULL or fail later with a misleading message. */
static void bind_blob(sqlite3_stmt *st, int col, const void *data, uint64_t bytes, int *bad) {
    if (sqlite3_bind_blob64(st, col, data, bytes, SQLITE_STATIC) != SQLITE_OK) *bad = 1;
}

/* step_done for a statement whose binds may have failed. */
static int step_bound(fg_edb *db, sqlite3_stmt *st, int bad, char *err, size_t err_len, const char *what) {
    if (bad) {
        fg_eerr_set(err, err_len, "%s: %s: a value is too large for the database", db->path, what);
        sqlite3_finalize(st);
        return FG_EIO;
    }
    return step_done(db, st, err, err_len, what);
}

const char *fg_edb_path(const fg_edb *db) { return db->path; }

/* SQLite's file layer refuses a path longer than its limit with only
 * "unable to open database file": say why before it is tried. */
static int path_too_long(const char *path, char *err, size_t err_len) {
    sqlite3_vfs *vfs = sqlite3_vfs_find(NULL);
    size_t len = strlen(path);
    char cwd[4096];
    if (path[0] != '/' && getcwd(cwd, sizeof cwd)) len += strlen(cwd) + 1; /* SQLite makes it absolute */
    if (!vfs || len < (size_t)vfs->mxPathname) return 0;
    fg_eerr_set(err, err_len, "the path is longer than SQLite opens (%d bytes at most, made absolute): %s",
                vfs->mxPathname - 1, path);
    return 1;
}

int fg_edb_create(const char *path, fg_edb **out, char *err, size_t err_len) {
    *out = NULL;
    if (path_too_long(path, err, err_len)) return FG_EINVAL;
    /* Created here, exclusively and not through a symlink, so nobody can
     * have planted the file (or a link elsewhere) at the name. */
    int fd = open(path, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
        fg_eerr_set(err, err_len, "%s: %s", path, errno == EEXIST ? "already exists" : strerror(errno));
        return errno == EEXIST ? FG_EINVAL : FG_EIO;
    }
    close(fd);
    fg_edb *db = calloc(1, sizeof *db);
    if (!db || !(db->path = strdup(path))) {
        free(db);
        remove(path);
        return FG_ENOMEM;
    }
    if (sqlite3_open_v2(path, &db->sql, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOFOLLOW, NULL) != SQLITE_OK) {
        int rc = sql_fail(db, err, err_len, "cannot create");
        fg_edb_close(db);
        remove(path);
        return rc;
    }
    /* A new file grows as it is written: the bound only guards reads. */
    bound_work(db, UINT64_MAX / (2 * WORK_STEPS_PER_BYTE));
    char pragma[64];
    snprintf(pragma, sizeof pragma, "PRAGMA user_version=%d;", FG_EDB_SCHEMA_VERSION);
    int rc = exec(db, "PRAGMA page_size=16384; PRAGMA synchronous=NORMAL; BEGIN;", err, err_len);
    if (!rc) rc = exec(db, schema_sql, err, err_len);
    if (!rc) rc = exec(db, pragma, err, err_len);
    if (!rc) rc = fg_edb_set_meta(db, "app", FG_EDB_APP, err, err_len);
    if (!rc) rc = exec(db, "COMMIT;", err, err_len);
    if (rc) {
        fg_edb_close(db);
        remove(path);
        return rc;
    }
    *out = db;
    return FG_OK;
}

/* A process killed while writing (kill -9, a crash, power loss) leaves a
 * hot journal that a read-only connection cannot roll back.  Rolling it
 * back is what SQLite does for the next writer: a read-write connection
 * reads once and closes.  FG_OK if the journal is gone. */
static int roll_back_hot_journal(const char *path, char *err, size_t err_len) {
    sqlite3 *rw = NULL;
    int rc = sqlite3_open_v2(path, &rw, SQLITE_OPEN_READWRITE, NULL);
    if (rc == SQLITE_OK) {
        sqlite3_busy_timeout(rw, 2000);
        rc = sqlite3_exec(rw, "PRAGMA user_version", NULL, NULL, NULL);
    }
    if (rc != SQLITE_OK)
        fg_eerr_set(err, err_len,
                    "%s: an interrupted write (a killed 'db build' or 'db import') left the journal %s-journal,"
                    " which cannot be rolled back here (%s); run 'facegraph db build %s' where the file is writable",
                    path, path, rw ? sqlite3_errmsg(rw) : "out of memory", path);
    sqlite3_close(rw);
    return rc == SQLITE_OK ? FG_OK : FG_EIO;
}

/* Open the connection and read the schema version (the first read: where
 * a non-database, a damaged header or a hot journal shows). */
static int open_and_read_version(fg_edb *db, int readonly, uint64_t file_bytes, int *version, char *err,
                                 size_t err_len) {
    int flags = readonly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
    for (int attempt = 0;; attempt++) {
        if (sqlite3_open_v2(db->path, &db->sql, flags, NULL) != SQLITE_OK) {
            sql_fail(db, err, err_len, "cannot open");
            return FG_EINVAL;
        }
        sqlite3_busy_timeout(db->sql, 2000);
        bound_work(db, file_bytes);
        sqlite3_stmt *st = NULL;
        int s = sqlite3_prepare_v2(db->sql, "PRAGMA user_version", -1, &st, NULL);
        if (s == SQLITE_OK && (s = step(db, st)) == SQLITE_ROW) {
            *version = sqlite3_column_int(st, 0);
            sqlite3_finalize(st);
            return FG_OK;
        }
        sqlite3_finalize(st);
        int ext = sqlite3_extended_errcode(db->sql);
        if (ext == SQLITE_READONLY_ROLLBACK && attempt == 0) {
            sqlite3_close(db->sql);
            db->sql = NULL;
            if (roll_back_hot_journal(db->path, err, err_len)) return FG_EIO;
            continue;
        }
        if ((ext & 0xff) == SQLITE_BUSY)
            fg_eerr_set(err, err_len, "%s: locked by another process for longer than 2 s (%s)", db->path,
                        sqlite3_errmsg(db->sql));
        else fg_eerr_set(err, err_len, "%s: not a readable SQLite database (%s)", db->path, sqlite3_errmsg(db->sql));
        return FG_EINVAL;
    }
}

int fg_edb_open(const char *path, int readonly, fg_edb **out, char *err, size_t err_len) {
    *out = NULL;
    if (path_too_long(path, err, err_len)) return FG_EINVAL;
    struct stat sb;
    if (stat(path, &sb) != 0) {
        fg_eerr_set(err, err_len, "%s: no such database file", path);
        return FG_EINVAL;
    }
    /* SQLite's open of a FIFO waits for a writer forever. */
    if (!S_ISREG(sb.st_mode)) {
        fg_eerr_set(err, err_len, "%s: not a regular file", path);
        return FG_EINVAL;
    }
    fg_edb *db = calloc(1, sizeof *db);
    if (!db || !(db->path = strdup(path))) {
        free(db);
        return FG_ENOMEM;
    }
    int version = 0, rc = open_and_read_version(db, readonly, (uint64_t)sb.st_size, &version, err, err_len);
    if (rc) goto fail;
    rc = FG_EINVAL;
    /* Readers touch few pages, most once (the sampler's blobs): a small
     * page cache is reused instead of faulting in 2 MB of fresh memory. */
    if (readonly) sqlite3_exec(db->sql, "PRAGMA cache_size=8", NULL, NULL, NULL);
    /* Writers keep the file in rollback-journal mode (a file another tool
     * switched to WAL is switched back, its -wal checkpointed): one file
     * plus a journal that only exists while a write is in progress. */
    if (!readonly && exec(db, "PRAGMA journal_mode=DELETE", err, err_len)) goto fail;
    sqlite3_stmt *st = NULL;
    /* One pass over the schema instead of a query per table. */
    unsigned have = 0;
    if (sqlite3_prepare_v2(db->sql, "SELECT name FROM sqlite_master WHERE type='table'", -1, &st, NULL) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: damaged database (%s)", path, sqlite3_errmsg(db->sql));
        goto fail;
    }
    int s;
    while ((s = step(db, st)) == SQLITE_ROW) {
        const char *name = (const char *)sqlite3_column_text(st, 0);
        for (int i = 0; name && required_tables[i]; i++)
            if (strcmp(name, required_tables[i]) == 0) have |= 1u << i;
    }
    sqlite3_finalize(st);
    if (s != SQLITE_DONE) {
        fg_eerr_set(err, err_len, "%s: damaged database (%s)", path, sqlite3_errmsg(db->sql));
        goto fail;
    }
    for (int i = 0; required_tables[i]; i++) {
        /* Version 1 had no sampler table: reported as its version below. */
        if (have & (1u << i) || (strcmp(required_tables[i], "sampler") == 0 && version == 1)) continue;
        fg_eerr_set(err, err_len, "%s: not a facegraph expression database (no table '%s')", path, required_tables[i]);
        goto fail;
    }
    char app[64];
    char tmp[FG_EMSG_LEN] = "";
    if (fg_edb_get_meta(db, "app", app, sizeof app, tmp, sizeof tmp) || strcmp(app, FG_EDB_APP) != 0) {
        fg_eerr_set(err, err_len, "%s: not a facegraph expression database (meta.app is not '%s')", path, FG_EDB_APP);
        goto fail;
    }
    if (version >= 1 && version < FG_EDB_SCHEMA_VERSION && !readonly) {
        /* Upgrade in place: only the sampler table changed (1: none; 2:
         * with or without bucket_items).  It starts empty, so the database
         * reads as not built for sampling until `db build` fills it. */
        char q[640];
        snprintf(q, sizeof q,
                 "BEGIN IMMEDIATE; DROP TABLE IF EXISTS sampler; %s"
                 " DELETE FROM meta WHERE key LIKE 'build.%%'; PRAGMA user_version=%d; COMMIT;",
                 SAMPLER_SQL, FG_EDB_SCHEMA_VERSION);
        if (exec(db, q, err, err_len)) {
            fg_edb_rollback(db);
            goto fail;
        }
        version = FG_EDB_SCHEMA_VERSION;
    }
    if (version >= 1 && version < FG_EDB_SCHEMA_VERSION) {
        fg_eerr_set(err, err_len,
                    "%s: schema version %d, made by an older facegraph (this one reads version %d):"
                    " rebuild it with 'facegraph db build %s'",
                    path, version, FG_EDB_SCHEMA_VERSION, path);
        goto fail;
    }
    if (version != FG_EDB_SCHEMA_VERSION) {
        fg_eerr_set(err, err_len, "%s: schema version %d, this facegraph reads version %d", path, version,
                    FG_EDB_SCHEMA_VERSION);
        goto fail;
    }
    *out = db;
    return FG_OK;
fail:
    fg_edb_close(db);
    return rc;
}

void fg_edb_close(fg_edb *db) {
    if (!db) return;
    sqlite3_close(db->sql); /* ends a snapshot's read transaction too */
    free(db->path);
    free(db);
}

/* Best effort: without it every query reads on its own. */
void fg_edb_snapshot(fg_edb *db) { sqlite3_exec(db->sql, "BEGIN", NULL, NULL, NULL); }

/* The work bounds count per reading: a connection kept for many readings
 * starts each with the whole budget. */
void fg_edb_snapshot_end(fg_edb *db) {
    sqlite3_exec(db->sql, "COMMIT", NULL, NULL, NULL);
    db->spent = db->rows = 0;
}

int fg_edb_begin(fg_edb *db, char *err, size_t err_len) {
    int s = sqlite3_exec(db->sql, "BEGIN IMMEDIATE;", NULL, NULL, NULL);
    if (s == SQLITE_OK) return FG_OK;
    if ((s & 0xff) == SQLITE_BUSY)
        fg_eerr_set(err, err_len,
                    "%s: another process is writing it (a 'db build' or 'db import'); try again when it is done",
                    db->path);
    return sql_fail(db, err, err_len, "cannot start a write");
}
int fg_edb_commit(fg_edb *db, char *err, size_t err_len) { return exec(db, "COMMIT;", err, err_len); }
void fg_edb_rollback(fg_edb *db) { sqlite3_exec(db->sql, "ROLLBACK;", NULL, NULL, NULL); }

int fg_edb_set_meta(fg_edb *db, const char *key, const char *value, char *err, size_t err_len) {
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_text(st, 1, key, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 2, value, -1, SQLITE_STATIC);
    return step_done(db, st, err, err_len, "writing meta");
}

int fg_edb_get_meta(fg_edb *db, const char *key, char *buf, size_t len, char *err, size_t err_len) {
    sqlite3_stmt *st;
    if (prepare(db, "SELECT value FROM meta WHERE key = ?", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_text(st, 1, key, -1, SQLITE_STATIC);
    int rc = FG_OK, s = step(db, st);
    if (s == SQLITE_ROW) {
        const unsigned char *v = sqlite3_column_text(st, 0);
        snprintf(buf, len, "%s", v ? (const char *)v : "");
    } else if (s != SQLITE_DONE) {
        rc = sql_fail(db, err, err_len, "reading meta");
    } else {
        fg_eerr_set(err, err_len, "%s: meta has no '%s'", db->path, key);
        rc = FG_EINVAL;
    }
    sqlite3_finalize(st);
    return rc;
}

int fg_edb_markers_alloc(fg_edb_markers *m, size_t count) {
    memset(m, 0, sizeof *m);
    m->count = count;
    m->pos = calloc(count * 3 + 1, sizeof *m->pos);
    m->names = calloc(count + 1, sizeof *m->names);
    m->groups = calloc(count + 1, 1);
    m->lost = calloc(count + 1, 1);
    if (!m->pos || !m->names || !m->groups || !m->lost) {
        fg_edb_markers_free(m);
        return FG_ENOMEM;
    }
    return FG_OK;
}

void fg_edb_markers_free(fg_edb_markers *m) {
    free(m->pos);
    free(m->names);
    free(m->groups);
    free(m->lost);
    memset(m, 0, sizeof *m);
}

int fg_edb_put_markers(fg_edb *db, const fg_edb_markers *m, char *err, size_t err_len) {
    sqlite3_stmt *st;
    if (exec(db, "DELETE FROM markers;", err, err_len)) return FG_EIO;
    if (prepare(db, "INSERT INTO markers VALUES(?,?,?,?,?,?,?)", &st, err, err_len)) return FG_EIO;
    for (size_t i = 0; i < m->count; i++) {
        sqlite3_bind_int64(st, 1, (sqlite3_int64)i);
        sqlite3_bind_text(st, 2, m->names[i], -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 3, m->groups[i]);
        sqlite3_bind_int(st, 4, m->lost[i]);
        for (int c = 0; c < 3; c++) sqlite3_bind_double(st, 5 + c, m->pos[3 * i + c]);
        if (step(db, st) != SQLITE_DONE) {
            sqlite3_finalize(st);
            return sql_fail(db, err, err_len, "writing markers");
        }
        sqlite3_reset(st);
    }
    sqlite3_finalize(st);
    char buf[32];
    snprintf(buf, sizeof buf, "%zu", m->count);
    return fg_edb_set_meta(db, "marker_count", buf, err, err_len);
}

int fg_edb_get_markers(fg_edb *db, fg_edb_markers *m, char *err, size_t err_len) {
    sqlite3_stmt *st;
    memset(m, 0, sizeof *m);
    if (prepare(db, "SELECT count(*), coalesce(max(idx), -1) FROM markers", &st, err, err_len)) return FG_EIO;
    if (step(db, st) != SQLITE_ROW) {
        int rc = sql_fail(db, err, err_len, "reading markers");
        sqlite3_finalize(st);
        return rc;
    }
    sqlite3_int64 n = sqlite3_column_int64(st, 0), mx = sqlite3_column_int64(st, 1);
    sqlite3_finalize(st);
    if (n > MAX_MARKERS) {
        fg_eerr_set(err, err_len, "%s: markers table has %lld rows (at most %d)", db->path, (long long)n, MAX_MARKERS);
        return FG_EINVAL;
    }
    if (n <= 0 || mx != n - 1) {
        fg_eerr_set(err, err_len, "%s: markers table is empty or has gaps (%lld rows)", db->path, (long long)n);
        return FG_EINVAL;
    }
    if (fg_edb_markers_alloc(m, (size_t)n)) return FG_ENOMEM;
    if (prepare(db, "SELECT idx, name, grp, lost, x, y, z FROM markers ORDER BY idx", &st, err, err_len)) {
        fg_edb_markers_free(m);
        return FG_EIO;
    }
    size_t i = 0;
    int s;
    while (i < m->count && (s = step(db, st)) == SQLITE_ROW) {
        const unsigned char *name = sqlite3_column_text(st, 1);
        snprintf(m->names[i], sizeof m->names[i], "%s", name ? (const char *)name : "");
        int g = sqlite3_column_int(st, 2);
        m->groups[i] = (uint8_t)(g >= 0 && g < FG_MG_COUNT_ ? g : 0);
        m->lost[i] = sqlite3_column_int(st, 3) != 0;
        for (int c = 0; c < 3; c++) m->pos[3 * i + c] = (float)sqlite3_column_double(st, 4 + c);
        i++;
    }
    /* All rows or none: a read error must not pass as a shorter layout. */
    int rc = i == m->count ? FG_OK : sql_fail(db, err, err_len, "reading markers");
    sqlite3_finalize(st);
    if (rc) fg_edb_markers_free(m);
    return rc;
}

int fg_edb_put_sentence(fg_edb *db, const char *text, const char *phonemes, int64_t *id, char *err, size_t err_len) {
    sqlite3_stmt *st;
    if (prepare(db, "INSERT INTO sentences(text, phonemes) VALUES(?, ?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_text(st, 1, text, -1, SQLITE_STATIC);
    sqlite3_bind_text(st, 2, phonemes, -1, SQLITE_STATIC);
    int rc = step_done(db, st, err, err_len, "writing sentence");
    if (!rc) *id = sqlite3_last_insert_rowid(db->sql);
    return rc;
}

int fg_edb_find_sentence(fg_edb *db, const char *text, int64_t *id, char *err, size_t err_len) {
    sqlite3_stmt *st;
    *id = -1;
    if (prepare(db, "SELECT id FROM sentences WHERE text = ? ORDER BY id LIMIT 1", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_text(st, 1, text, -1, SQLITE_STATIC);
    int s = step(db, st), rc = FG_OK;
    if (s == SQLITE_ROW) *id = sqlite3_column_int64(st, 0);
    else if (s != SQLITE_DONE) rc = sql_fail(db, err, err_len, "reading sentences");
    sqlite3_finalize(st);
    return rc;
}

int fg_edb_get_sentence(fg_edb *db, int64_t id, char **text, char *err, size_t err_len) {
    sqlite3_stmt *st;
    *text = NULL;
    if (prepare(db, "SELECT text FROM sentences WHERE id = ?", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, id);
    int rc = FG_OK;
    if (step(db, st) == SQLITE_ROW) {
        const char *t = (const char *)sqlite3_column_text(st, 0);
        *text = strdup(t ? t : "");
        if (!*text) rc = FG_ENOMEM;
    } else {
        fg_eerr_set(err, err_len, "%s: no sentence %lld", db->path, (long long)id);
        rc = FG_EINVAL;
    }
    sqlite3_finalize(st);
    return rc;
}

int fg_edb_put_take(fg_edb *db, fg_edb_take *t, const float *raw, char *err, size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (t->emotion < 0 || t->emotion >= FG_EMOTION_COUNT) {
        fg_eerr_set(err, err_len, "%s: take with unknown emotion %d", db->path, t->emotion);
        return FG_EINVAL;
    }
    if (prepare(db,
                "INSERT INTO takes(emotion, sentence_id, fps, frames, markers, source)"
                " VALUES(?,?,?,?,?,?)",
                &st, err, err_len))
        return FG_EIO;
    sqlite3_bind_text(st, 1, fg_emotion_names[t->emotion], -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, t->sentence_id);
    sqlite3_bind_double(st, 3, t->fps);
    sqlite3_bind_int64(st, 4, (sqlite3_int64)t->frames);
    sqlite3_bind_int64(st, 5, (sqlite3_int64)t->markers);
    sqlite3_bind_text(st, 6, t->source, -1, SQLITE_STATIC);
    if (step_done(db, st, err, err_len, "writing take")) return FG_EIO;
    t->id = sqlite3_last_insert_rowid(db->sql);
    if (prepare(db, "INSERT INTO alignments VALUES(?,?,?,?,?,?)", &st, err, err_len)) return FG_EIO;
    for (size_t i = 0; i < t->phone_count; i++) {
        sqlite3_bind_int64(st, 1, t->id);
        sqlite3_bind_int64(st, 2, (sqlite3_int64)i);
        sqlite3_bind_text(st, 3, t->phones[i].symbol, -1, SQLITE_STATIC);
        sqlite3_bind_double(st, 4, t->phones[i].start);
        sqlite3_bind_double(st, 5, t->phones[i].end);
        sqlite3_bind_int(st, 6, t->phones[i].cls);
        if (step(db, st) != SQLITE_DONE) {
            sqlite3_finalize(st);
            return sql_fail(db, err, err_len, "writing alignment");
        }
        sqlite3_reset(st);
    }
    sqlite3_finalize(st);
    if (prepare(db, "INSERT INTO raw_frames VALUES(?, ?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, t->id);
    bind_blob(st, 2, raw, (sqlite3_uint64)(t->frames * t->markers * 3 * sizeof(float)), &bad);
    return step_bound(db, st, bad, err, err_len, "writing raw frames");
}

void fg_edb_takes_free(fg_edb_take *takes, size_t n) {
    if (!takes) return;
    for (size_t i = 0; i < n; i++) free(takes[i].phones);
    free(takes);
}

int fg_edb_list_takes(fg_edb *db, int emotion, fg_edb_take **takes, size_t *n, char *err, size_t err_len) {
    sqlite3_stmt *st = NULL, *ph = NULL;
    *takes = NULL;
    *n = 0;
    const char *q = emotion >= 0 ? "SELECT id, emotion, sentence_id, fps, frames, markers, source FROM takes"
                                   " WHERE emotion = ? ORDER BY id"
                                 : "SELECT id, emotion, sentence_id, fps, frames, markers, source FROM takes"
                                   " ORDER BY id";
    if (prepare(db, q, &st, err, err_len)) return FG_EIO;
    if (emotion >= 0) sqlite3_bind_text(st, 1, fg_emotion_names[emotion], -1, SQLITE_STATIC);
    if (prepare(db, "SELECT symbol, t0, t1, cls FROM alignments WHERE take_id = ? ORDER BY idx", &ph, err, err_len)) {
        sqlite3_finalize(st);
        return FG_EIO;
    }
    size_t cap = 0, count = 0;
    fg_edb_take *arr = NULL;
    int rc = FG_OK, s;
    while ((s = step(db, st)) == SQLITE_ROW) {
        if (count == cap) {
            cap = cap ? 2 * cap : 64;
            fg_edb_take *grown = realloc(arr, cap * sizeof *arr);
            if (!grown) {
                rc = FG_ENOMEM;
                break;
            }
            arr = grown;
        }
        fg_edb_take *t = &arr[count];
        memset(t, 0, sizeof *t);
        count++;
        t->id = sqlite3_column_int64(st, 0);
        const char *emo = (const char *)sqlite3_column_text(st, 1);
        t->emotion = fg_emotion_index(emo);
        t->sentence_id = sqlite3_column_int64(st, 2);
        t->fps = sqlite3_column_double(st, 3);
        sqlite3_int64 frames = sqlite3_column_int64(st, 4), markers = sqlite3_column_int64(st, 5);
        const char *src = (const char *)sqlite3_column_text(st, 6);
        snprintf(t->source, sizeof t->source, "%s", src ? src : "");
        if (t->emotion < 0 || !(t->fps > 0 && t->fps < 10000) || frames < 0 || markers <= 0 || frames > 100000000 ||
            markers > 100000) {
            fg_eerr_set(err, err_len,
                        "%s: take %lld has bad metadata (emotion '%s', fps %g, %lld frames, %lld markers)", db->path,
                        (long long)t->id, emo ? emo : "", t->fps, (long long)frames, (long long)markers);
            rc = FG_EINVAL;
            break;
        }
        t->frames = (size_t)frames;
        t->markers = (size_t)markers;
        sqlite3_bind_int64(ph, 1, t->id);
        size_t pcap = 0;
        int ps;
        while ((ps = step(db, ph)) == SQLITE_ROW) {
            if (t->phone_count == pcap) {
                pcap = pcap ? 2 * pcap : 32;
                fg_edb_phone *g = realloc(t->phones, pcap * sizeof *g);
                if (!g) {
                    rc = FG_ENOMEM;
                    break;
                }
                t->phones = g;
            }
            fg_edb_phone *p = &t->phones[t->phone_count++];
            const char *sym = (const char *)sqlite3_column_text(ph, 0);
            snprintf(p->symbol, sizeof p->symbol, "%s", sym ? sym : "");
            p->start = sqlite3_column_double(ph, 1);
            p->end = sqlite3_column_double(ph, 2);
            p->cls = sqlite3_column_int(ph, 3);
        }
        if (!rc && ps != SQLITE_DONE) rc = sql_fail(db, err, err_len, "reading alignments");
        sqlite3_reset(ph);
        if (rc) break;
    }
    if (!rc && s != SQLITE_DONE && s != SQLITE_ROW) rc = sql_fail(db, err, err_len, "reading takes");
    sqlite3_finalize(st);
    sqlite3_finalize(ph);
    if (rc) {
        fg_edb_takes_free(arr, count);
        return rc;
    }
    *takes = arr;
    *n = count;
    return FG_OK;
}

/* Read one float32 blob and check its size. */
static int get_blob(fg_edb *db, const char *sql, int64_t id, size_t count, void **out, size_t elem, const char *what,
                    int allow_null, char *err, size_t err_len) {
    sqlite3_stmt *st;
    *out = NULL;
    if (prepare(db, sql, &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, id);
    int rc = FG_OK;
    int s = step(db, st);
    if (s == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL) {
        const void *b = sqlite3_column_blob(st, 0);
        size_t bytes = (size_t)sqlite3_column_bytes(st, 0);
        if (bytes != count * elem || (!b && count)) {
            fg_eerr_set(err, err_len, "%s: %s of take %lld has %zu bytes, expected %zu", db->path, what, (long long)id,
                        bytes, count * elem);
            rc = FG_EINVAL;
        } else if (!(*out = malloc(bytes + 1))) {
            rc = FG_ENOMEM;
        } else if (bytes) {
            memcpy(*out, b, bytes);
        }
    } else if (s == SQLITE_ROW || s == SQLITE_DONE) {
        if (!allow_null) {
            fg_eerr_set(err, err_len, "%s: take %lld has no %s", db->path, (long long)id, what);
            rc = FG_EINVAL;
        }
    } else {
        rc = sql_fail(db, err, err_len, what);
    }
    sqlite3_finalize(st);
    return rc;
}

int fg_edb_get_take_blob(fg_edb *db, const char *table, int64_t take_id, size_t count, float **out, char *err,
                         size_t err_len) {
    char q[128];
    if (strcmp(table, "raw_frames") && strcmp(table, "pure") && strcmp(table, "coeffs")) {
        fg_eerr_set(err, err_len, "internal: unknown blob table '%s'", table);
        return FG_EINTERNAL;
    }
    snprintf(q, sizeof q, "SELECT data FROM %s WHERE take_id = ?", table);
    return get_blob(db, q, take_id, count, (void **)out, sizeof(float), table, 0, err, err_len);
}

int fg_edb_read_take_blob(fg_edb *db, const char *table, int64_t take_id, size_t count, float *dst, char *err,
                          size_t err_len) {
    if (strcmp(table, "raw_frames") && strcmp(table, "pure")) {
        fg_eerr_set(err, err_len, "internal: unknown blob table '%s'", table);
        return FG_EINTERNAL;
    }
    sqlite3_blob *b = NULL;
    if (sqlite3_blob_open(db->sql, "main", table, "data", take_id, 0, &b) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: take %lld has no %s (%s)", db->path, (long long)take_id, table,
                    sqlite3_errmsg(db->sql));
        sqlite3_blob_close(b);
        return FG_EINVAL;
    }
    int rc = FG_OK;
    size_t bytes = count * sizeof(float);
    if ((size_t)sqlite3_blob_bytes(b) != bytes) {
        fg_eerr_set(err, err_len, "%s: %s of take %lld has %d bytes, expected %zu", db->path, table, (long long)take_id,
                    sqlite3_blob_bytes(b), bytes);
        rc = FG_EINVAL;
    } else if (bytes && sqlite3_blob_read(b, dst, (int)bytes, 0) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: reading %s of take %lld: %s", db->path, table, (long long)take_id,
                    sqlite3_errmsg(db->sql));
        rc = FG_EIO;
    }
    sqlite3_blob_close(b);
    return rc;
}

int fg_edb_get_emotion_coeffs(fg_edb *db, int emotion, fg_edb_coeffs **takes, size_t *n, float **block, char *err,
                              size_t err_len) {
    sqlite3_stmt *st;
    *takes = NULL;
    *n = 0;
    *block = NULL;
    if (prepare(db,
                "SELECT k.take_id, k.frames, k.dims, k.data FROM coeffs k JOIN takes t ON t.id = k.take_id"
                " WHERE t.emotion = ? ORDER BY k.take_id",
                &st, err, err_len))
        return FG_EIO;
    sqlite3_bind_text(st, 1, fg_emotion_names[emotion], -1, SQLITE_STATIC);
    size_t cap = 0, bcap = 0, bn = 0, cnt = 0;
    fg_edb_coeffs *arr = NULL;
    float *blk = NULL;
    size_t *offs = NULL;
    int rc = FG_OK, s;
    while ((s = step(db, st)) == SQLITE_ROW) {
        sqlite3_int64 id = sqlite3_column_int64(st, 0), fr = sqlite3_column_int64(st, 1),
                      dims = sqlite3_column_int64(st, 2);
        size_t bytes = (size_t)sqlite3_column_bytes(st, 3);
        const void *b = sqlite3_column_blob(st, 3);
        if (dims != FG_EDB_PCA_DIMS || fr < 0 || fr > 100000000 ||
            bytes != (size_t)fr * FG_EDB_PCA_DIMS * sizeof(float) || (fr && !b)) {
            fg_eerr_set(err, err_len, "%s: coefficients of take %lld have a bad size (%lld frames x %lld, %zu bytes)",
                        db->path, (long long)id, (long long)fr, (long long)dims, bytes);
            rc = FG_EINVAL;
            break;
        }
        if (!all_finite_f(b, (size_t)fr * FG_EDB_PCA_DIMS)) {
            fg_eerr_set(err, err_len, "%s: coefficients of take %lld hold non-finite values", db->path, (long long)id);
            rc = FG_EINVAL;
            break;
        }
        if (cnt == cap) {
            cap = cap ? 2 * cap : 64;
            void *g = realloc(arr, cap * sizeof *arr), *g2 = realloc(offs, cap * sizeof *offs);
            if (g) arr = g;
            if (g2) offs = g2;
            if (!g || !g2) {
                rc = FG_ENOMEM;
                break;
            }
        }
        size_t need = bn + (size_t)fr * FG_EDB_PCA_DIMS;
        if (need > bcap) {
            size_t nc = bcap ? bcap : 65536;
            while (nc < need) nc *= 2;
            float *g = realloc(blk, nc * sizeof *g);
            if (!g) {
                rc = FG_ENOMEM;
                break;
            }
            blk = g;
            bcap = nc;
        }
        if (bytes) memcpy(blk + bn, b, bytes);
        arr[cnt].take_id = id;
        arr[cnt].frames = (size_t)fr;
        offs[cnt] = bn;
        bn = need;
        cnt++;
    }
    if (!rc && s != SQLITE_DONE) rc = sql_fail(db, err, err_len, "reading coefficients");
    sqlite3_finalize(st);
    if (rc) {
        free(arr);
        free(blk);
        free(offs);
        return rc;
    }
    for (size_t i = 0; i < cnt; i++) arr[i].coeffs = blk + offs[i];
    free(offs);
    *takes = arr;
    *n = cnt;
    *block = blk;
    return FG_OK;
}

int fg_edb_put_pure(fg_edb *db, int64_t take_id, size_t frames, const float *data, size_t count, char *err,
                    size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO pure VALUES(?,?,?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, take_id);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)frames);
    bind_blob(st, 3, data, (sqlite3_uint64)(count * sizeof(float)), &bad);
    return step_bound(db, st, bad, err, err_len, "writing pure expression");
}

int fg_edb_put_coeffs(fg_edb *db, int64_t take_id, size_t frames, size_t dims, const float *data, char *err,
                      size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO coeffs VALUES(?,?,?,?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, take_id);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)frames);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)dims);
    bind_blob(st, 4, data, (sqlite3_uint64)(frames * dims * sizeof(float)), &bad);
    return step_bound(db, st, bad, err, err_len, "writing coefficients");
}

int fg_edb_put_truth(fg_edb *db, int64_t take_id, size_t frames, const double *time_map, const float *au,
                     size_t au_count, const float *head, char *err, size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO sim_truth VALUES(?,?,?,?,?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, take_id);
    bind_blob(st, 2, time_map, (sqlite3_uint64)(frames * sizeof(double)), &bad);
    bind_blob(st, 3, au, (sqlite3_uint64)(frames * au_count * sizeof(float)), &bad);
    sqlite3_bind_int64(st, 4, (sqlite3_int64)au_count);
    bind_blob(st, 5, head, (sqlite3_uint64)(frames * 12 * sizeof(float)), &bad);
    return step_bound(db, st, bad, err, err_len, "writing simulation truth");
}

int fg_edb_get_truth(fg_edb *db, int64_t take_id, size_t frames, size_t au_count, double **time_map, float **au,
                     float **head, char *err, size_t err_len) {
    int rc = get_blob(db, "SELECT time_map FROM sim_truth WHERE take_id = ?", take_id, frames, (void **)time_map,
                      sizeof(double), "truth time map", 0, err, err_len);
    if (!rc)
        rc = get_blob(db, "SELECT au FROM sim_truth WHERE take_id = ?", take_id, frames * au_count, (void **)au,
                      sizeof(float), "truth action units", 0, err, err_len);
    if (!rc)
        rc = get_blob(db, "SELECT head FROM sim_truth WHERE take_id = ?", take_id, frames * 12, (void **)head,
                      sizeof(float), "truth head motion", 0, err, err_len);
    return rc;
}

int fg_edb_put_reference(fg_edb *db, int64_t take_id, size_t frame, const float *pos, size_t markers, char *err,
                         size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO reference VALUES(1,?,?,?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_int64(st, 1, take_id);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)frame);
    bind_blob(st, 3, pos, (sqlite3_uint64)(markers * 3 * sizeof(float)), &bad);
    return step_bound(db, st, bad, err, err_len, "writing reference frame");
}

int fg_edb_get_reference(fg_edb *db, int64_t *take_id, size_t *frame, float *pos, size_t markers, char *err,
                         size_t err_len) {
    sqlite3_stmt *st;
    if (prepare(db, "SELECT take_id, frame, data FROM reference WHERE id = 1", &st, err, err_len)) return FG_EIO;
    int rc = FG_OK;
    if (step(db, st) == SQLITE_ROW) {
        *take_id = sqlite3_column_int64(st, 0);
        *frame = (size_t)sqlite3_column_int64(st, 1);
        const void *b = sqlite3_column_blob(st, 2);
        size_t bytes = (size_t)sqlite3_column_bytes(st, 2);
        if (!b || bytes != markers * 3 * sizeof(float)) {
            fg_eerr_set(err, err_len, "%s: reference frame has %zu bytes, expected %zu", db->path, bytes,
                        markers * 3 * sizeof(float));
            rc = FG_EINVAL;
        } else {
            memcpy(pos, b, bytes);
        }
    } else {
        fg_eerr_set(err, err_len, "%s: not built (no reference frame); run 'facegraph db build %s'", db->path,
                    db->path);
        rc = FG_EINVAL;
    }
    sqlite3_finalize(st);
    return rc;
}

int fg_edb_put_model(fg_edb *db, const fg_edb_model *m, char *err, size_t err_len) {
    int bad = 0;
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO models VALUES(?,?,?,?,?,?,?,?,?)", &st, err, err_len)) return FG_EIO;
    sqlite3_bind_text(st, 1, fg_emotion_names[m->emotion], -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)m->dims);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)m->components);
    bind_blob(st, 4, m->mean, (sqlite3_uint64)(m->dims * sizeof(float)), &bad);
    bind_blob(st, 5, m->basis, (sqlite3_uint64)(m->dims * m->components * sizeof(float)), &bad);
    bind_blob(st, 6, m->variance, (sqlite3_uint64)(m->components * sizeof(double)), &bad);
    sqlite3_bind_double(st, 7, m->total);
    sqlite3_bind_double(st, 8, m->covered);
    sqlite3_bind_int64(st, 9, (sqlite3_int64)m->samples);
    return step_bound(db, st, bad, err, err_len, "writing PCA model");
}

void fg_edb_model_free(fg_edb_model *m) {
    free(m->mean);
    free(m->basis);
    m->mean = m->basis = NULL;
}

int fg_edb_get_model(fg_edb *db, int emotion, fg_edb_model *m, char *err, size_t err_len) {
    sqlite3_stmt *st;
    memset(m, 0, sizeof *m);
    m->emotion = emotion;
    if (prepare(db,
                "SELECT dims, components, mean, basis, variance, total, covered, samples"
                " FROM models WHERE emotion = ?",
                &st, err, err_len))
        return FG_EIO;
    sqlite3_bind_text(st, 1, fg_emotion_names[emotion], -1, SQLITE_STATIC);
    int rc = FG_OK;
    if (step(db, st) != SQLITE_ROW) {
        fg_eerr_set(err, err_len, "%s: has no PCA model for emotion '%s' (no such takes, or not built)", db->path,
                    fg_emotion_names[emotion]);
        rc = FG_EINVAL;
        goto done;
    }
    sqlite3_int64 dims = sqlite3_column_int64(st, 0), comps = sqlite3_column_int64(st, 1);
    if (dims <= 0 || dims > 300000 || comps != FG_EDB_PCA_DIMS) {
        fg_eerr_set(err, err_len, "%s: model '%s' has bad sizes (dims %lld, components %lld)", db->path,
                    fg_emotion_names[emotion], (long long)dims, (long long)comps);
        rc = FG_EINVAL;
        goto done;
    }
    m->dims = (size_t)dims;
    m->components = (size_t)comps;
    size_t need[3] = {m->dims * sizeof(float), m->dims * m->components * sizeof(float), m->components * sizeof(double)};
    for (int c = 0; c < 3; c++) {
        if ((size_t)sqlite3_column_bytes(st, 2 + c) != need[c] || !sqlite3_column_blob(st, 2 + c)) {
            fg_eerr_set(err, err_len, "%s: model '%s' has a %s blob of %d bytes, expected %zu", db->path,
                        fg_emotion_names[emotion],
                        c == 0   ? "mean"
                        : c == 1 ? "basis"
                                 : "variance",
                        sqlite3_column_bytes(st, 2 + c), need[c]);
            rc = FG_EINVAL;
            goto done;
        }
    }
    m->mean = malloc(need[0]);
    m->basis = malloc(need[1]);
    if (!m->mean || !m->basis) {
        rc = FG_ENOMEM;
        goto done;
    }
    memcpy(m->mean, sqlite3_column_blob(st, 2), need[0]);
    memcpy(m->basis, sqlite3_column_blob(st, 3), need[1]);
    memcpy(m->variance, sqlite3_column_blob(st, 4), need[2]);
    m->total = sqlite3_column_double(st, 5);
    m->covered = sqlite3_column_double(st, 6);
    m->samples = (size_t)sqlite3_column_int64(st, 7);
    for (size_t i = 0; i < m->dims * (1 + m->components); i++) {
        float v = i < m->dims ? m->mean[i] : m->basis[i - m->dims];
        if (!isfinite(v)) {
            fg_eerr_set(err, err_len, "%s: model '%s' holds a non-finite value", db->path, fg_emotion_names[emotion]);
            rc = FG_EINVAL;
            goto done;
        }
    }
done:
    sqlite3_finalize(st);
    if (rc) fg_edb_model_free(m);
    return rc;
}

int fg_edb_clear_processed(fg_edb *db, char *err, size_t err_len) {
    return exec(db,
                "DELETE FROM reference; DELETE FROM pure; DELETE FROM models; DELETE FROM coeffs;"
                " DELETE FROM sampler; DELETE FROM meta WHERE key LIKE 'build.%';",
                err, err_len);
}

int fg_edb_is_built(fg_edb *db) {
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db->sql,
                           "SELECT (SELECT count(*) FROM reference),"
                           " (SELECT count(*) FROM models)",
                           -1, &st, NULL) != SQLITE_OK)
        return 0;
    int built = step(db, st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 1 && sqlite3_column_int(st, 1) > 0;
    sqlite3_finalize(st);
    return built;
}

/* ---- what a build was made from ---- */

static uint64_t fnv1a(uint64_t h, const void *data, size_t n) {
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

int fg_edb_takes_fingerprint(fg_edb *db, char *buf, size_t len, char *err, size_t err_len) {
    sqlite3_stmt *st;
    if (prepare(db, "SELECT id, emotion, sentence_id, fps, frames, markers FROM takes ORDER BY id", &st, err, err_len))
        return FG_EIO;
    uint64_t h = 14695981039346656037ull, count = 0, frames = 0;
    sqlite3_int64 max_id = 0;
    int s;
    while ((s = step(db, st)) == SQLITE_ROW) {
        char row[256];
        const unsigned char *emo = sqlite3_column_text(st, 1);
        int n =
            snprintf(row, sizeof row, "%lld %.32s %lld %.17g %lld %lld\n", (long long)sqlite3_column_int64(st, 0),
                     emo ? (const char *)emo : "", (long long)sqlite3_column_int64(st, 2), sqlite3_column_double(st, 3),
                     (long long)sqlite3_column_int64(st, 4), (long long)sqlite3_column_int64(st, 5));
        h = fnv1a(h, row, (size_t)n < sizeof row ? (size_t)n : sizeof row - 1);
        count++;
        frames += (uint64_t)sqlite3_column_int64(st, 4);
        max_id = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
    if (s != SQLITE_DONE) return sql_fail(db, err, err_len, "reading takes");
    snprintf(buf, len, "%llu takes, last id %lld, %llu frames, hash %016llx", (unsigned long long)count,
             (long long)max_id, (unsigned long long)frames, (unsigned long long)h);
    return FG_OK;
}

int fg_edb_check_built_takes(fg_edb *db, char *err, size_t err_len) {
    char built[160], now[160];
    char none[FG_EMSG_LEN] = "";
    if (fg_edb_get_meta(db, "build.takes", built, sizeof built, none, sizeof none)) return FG_OK;
    int rc = fg_edb_takes_fingerprint(db, now, sizeof now, err, err_len);
    if (rc || strcmp(built, now) == 0) return rc;
    fg_eerr_set(err, err_len,
                "%s: built from other takes than it holds (built from %s; holds %s): the takes changed"
                " after the build; rebuild it with 'facegraph db build %s'",
                db->path, built, now, db->path);
    return FG_EINVAL;
}

/* ---- the sampler's index (schema 3) ---- */

void fg_edb_sampler_free(fg_edb_sampler *x) {
    free(x->take_ids);
    free(x->take_frames);
    free(x->coeffs); /* and the order inside the same block */
    memset(x, 0, sizeof *x);
}

int fg_edb_put_sampler(fg_edb *db, const fg_edb_sampler *x, char *err, size_t err_len) {
    int bad = 0;
    int64_t *tk = malloc((2 * x->take_count + 1) * sizeof *tk);
    if (!tk) return FG_ENOMEM;
    for (size_t i = 0; i < x->take_count; i++) {
        tk[2 * i] = x->take_ids[i];
        tk[2 * i + 1] = (int64_t)x->take_frames[i];
    }
    sqlite3_stmt *st;
    if (prepare(db, "INSERT OR REPLACE INTO sampler VALUES(?,?,?,?,?,?,?,?,?,?)", &st, err, err_len)) {
        free(tk);
        return FG_EIO;
    }
    sqlite3_bind_int(st, 1, x->emotion);
    sqlite3_bind_int64(st, 2, (sqlite3_int64)x->patch);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)x->boundary);
    sqlite3_bind_int64(st, 4, (sqlite3_int64)x->take_count);
    sqlite3_bind_int64(st, 5, (sqlite3_int64)x->frames);
    sqlite3_bind_int64(st, 6, (sqlite3_int64)x->candidates);
    sqlite3_bind_int64(st, 7, (sqlite3_int64)x->bucket_items);
    /* A NULL pointer with 0 bytes would bind NULL, not an empty blob. */
    static const char none[1];
    bind_blob(st, 8, x->take_count ? (const void *)tk : none, x->take_count * 16, &bad);
    bind_blob(st, 9, x->frames ? (const void *)x->coeffs : none, x->frames * FG_EDB_PCA_DIMS * sizeof(float), &bad);
    bind_blob(st, 10, x->candidates ? (const void *)x->order : none, x->candidates * sizeof(uint32_t), &bad);
    int rc = step_bound(db, st, bad, err, err_len, "writing the sampler index");
    free(tk);
    return rc;
}

/* Read a whole blob column of one sampler row into `dst` (or, when dst is
 * NULL, a new malloc'd *out): incremental blob I/O, no intermediate copy
 * of a multi-megabyte value. */
static int read_sampler_blob(fg_edb *db, int emotion, const char *col, size_t bytes, void *dst, void **out, char *err,
                             size_t err_len) {
    sqlite3_blob *b = NULL;
    if (out) *out = NULL;
    if (sqlite3_blob_open(db->sql, "main", "sampler", col, emotion, 0, &b) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: sampler index of '%s': cannot read %s: %s", db->path, fg_emotion_names[emotion],
                    col, sqlite3_errmsg(db->sql));
        sqlite3_blob_close(b);
        return FG_EINVAL;
    }
    int rc = FG_OK;
    if ((size_t)sqlite3_blob_bytes(b) != bytes) {
        fg_eerr_set(err, err_len, "%s: sampler index of '%s': %s has %d bytes, expected %zu", db->path,
                    fg_emotion_names[emotion], col, sqlite3_blob_bytes(b), bytes);
        rc = FG_EINVAL;
    } else if (!dst && !(dst = *out = malloc(bytes + 1))) {
        rc = FG_ENOMEM;
    } else if (bytes && sqlite3_blob_read(b, dst, (int)bytes, 0) != SQLITE_OK) {
        fg_eerr_set(err, err_len, "%s: sampler index of '%s': reading %s: %s", db->path, fg_emotion_names[emotion], col,
                    sqlite3_errmsg(db->sql));
        rc = FG_EIO;
    }
    sqlite3_blob_close(b);
    if (rc && out) {
        free(*out);
        *out = NULL;
    }
    return rc;
}

/* Finite floats, branch-free so the loop vectorizes (exponent all ones =
 * inf or NaN). */
static int floats_finite(const float *v, size_t n) {
    uint32_t bad = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, v + i, sizeof u);
        bad |= (uint32_t)((u & 0x7f800000u) == 0x7f800000u);
    }
    return !bad;
}

int fg_edb_get_sampler(fg_edb *db, int emotion, fg_edb_sampler *x, char *err, size_t err_len) {
    memset(x, 0, sizeof *x);
    x->emotion = emotion;
    sqlite3_stmt *st;
    /* The blobs' lengths come with the sizes: nothing is allocated for
     * the row's counts until the blobs are known to hold exactly that
     * much (a damaged row could otherwise ask for gigabytes). */
    if (prepare(db,
                "SELECT patch, boundary, take_count, frames, candidates, bucket_items, length(takes),"
                " length(coeffs), length(candidate_order) FROM sampler WHERE emotion = ?",
                &st, err, err_len))
        return FG_EIO;
    sqlite3_bind_int(st, 1, emotion);
    int s = step(db, st);
    sqlite3_int64 v[9] = {0};
    for (int c = 0; c < 9 && s == SQLITE_ROW; c++) v[c] = sqlite3_column_int64(st, c);
    sqlite3_finalize(st);
    if (s != SQLITE_ROW) {
        if (s != SQLITE_DONE) return sql_fail(db, err, err_len, "reading the sampler index");
        fg_eerr_set(err, err_len, "%s: has no sampler index for emotion '%s'; rebuild it with 'facegraph db build %s'",
                    db->path, fg_emotion_names[emotion], db->path);
        return FG_EINVAL;
    }
    if (v[0] < 2 || v[0] > 100000 || v[1] < 1 || v[1] >= v[0] || v[2] < 0 || v[2] > 10000000 || v[3] < 0 ||
        v[3] > 100000000 || v[4] < 0 || v[4] > v[3] || v[5] < 1 || v[5] > 1000000) {
        fg_eerr_set(err, err_len,
                    "%s: sampler index of '%s' has bad sizes (patch %lld, boundary %lld, %lld takes, %lld frames,"
                    " %lld candidates)",
                    db->path, fg_emotion_names[emotion], (long long)v[0], (long long)v[1], (long long)v[2],
                    (long long)v[3], (long long)v[4]);
        return FG_EINVAL;
    }
    x->patch = (size_t)v[0];
    x->boundary = (size_t)v[1];
    x->take_count = (size_t)v[2];
    x->frames = (size_t)v[3];
    x->candidates = (size_t)v[4];
    x->bucket_items = (size_t)v[5];
    int64_t *tk = NULL;
    size_t tbytes = x->take_count * 16, cbytes = x->frames * FG_EDB_PCA_DIMS * sizeof(float),
           obytes = x->candidates * sizeof(uint32_t);
    static const char *const col[3] = {"takes", "coeffs", "candidate_order"};
    const size_t want[3] = {tbytes, cbytes, obytes};
    for (int c = 0; c < 3; c++)
        if ((size_t)v[6 + c] != want[c] || v[6 + c] < 0) {
            fg_eerr_set(err, err_len, "%s: sampler index of '%s': %s has %lld bytes, expected %zu", db->path,
                        fg_emotion_names[emotion], col[c], (long long)v[6 + c], want[c]);
            fg_edb_sampler_free(x);
            return FG_EINVAL;
        }
    int rc = read_sampler_blob(db, emotion, "takes", tbytes, NULL, (void **)&tk, err, err_len);
    /* Coefficients and order share one block (x->coeffs owns it). */
    if (!rc && !(x->coeffs = fg_big_alloc(cbytes + obytes + 1))) rc = FG_ENOMEM;
    if (!rc) {
        x->order = (uint32_t *)(void *)((char *)x->coeffs + cbytes);
        rc = read_sampler_blob(db, emotion, "coeffs", cbytes, x->coeffs, NULL, err, err_len);
    }
    if (!rc) rc = read_sampler_blob(db, emotion, "candidate_order", obytes, x->order, NULL, err, err_len);
    if (!rc) {
        x->take_ids = malloc((x->take_count + 1) * sizeof *x->take_ids);
        x->take_frames = malloc((x->take_count + 1) * sizeof *x->take_frames);
        if (!x->take_ids || !x->take_frames) rc = FG_ENOMEM;
    }
    size_t sum = 0;
    for (size_t i = 0; !rc && i < x->take_count; i++) {
        x->take_ids[i] = tk[2 * i];
        int64_t f = tk[2 * i + 1];
        if (f < 0 || (size_t)f > x->frames - sum || (i && tk[2 * i] <= tk[2 * i - 2])) {
            fg_eerr_set(err, err_len, "%s: sampler index of '%s': take %zu has bad id or frames", db->path,
                        fg_emotion_names[emotion], i);
            rc = FG_EINVAL;
            break;
        }
        x->take_frames[i] = (size_t)f;
        sum += (size_t)f;
    }
    if (!rc && sum != x->frames) {
        fg_eerr_set(err, err_len, "%s: sampler index of '%s': takes hold %zu frames, the row says %zu", db->path,
                    fg_emotion_names[emotion], sum, x->frames);
        rc = FG_EINVAL;
    }
    if (!rc && !floats_finite(x->coeffs, x->frames * FG_EDB_PCA_DIMS)) {
        fg_eerr_set(err, err_len, "%s: sampler index of '%s' holds non-finite coefficients", db->path,
                    fg_emotion_names[emotion]);
        rc = FG_EINVAL;
    }
    free(tk);
    if (rc) fg_edb_sampler_free(x);
    return rc;
}

/* The models and sampler tables hold one row per emotion: a scan that
 * yields many more is going round a damaged b-tree. */
#define MAX_EMOTION_ROWS (4 * FG_EMOTION_COUNT)
static int step_per_emotion(fg_edb *db, sqlite3_stmt *st, int *rows) {
    return ++*rows > MAX_EMOTION_ROWS ? SQLITE_CORRUPT : step(db, st);
}

int fg_edb_probe(const char *path, unsigned *models, unsigned *samplers, char *err, size_t err_len) {
    fg_edb *db;
    *models = *samplers = 0;
    int rc = fg_edb_open(path, 1, &db, err, err_len);
    if (rc) return rc;
    rc = fg_edb_probe_open(db, models, samplers, err, err_len);
    fg_edb_close(db);
    return rc;
}

int fg_edb_probe_open(fg_edb *db, unsigned *models, unsigned *samplers, char *err, size_t err_len) {
    const char *path = db->path;
    *models = *samplers = 0;
    int rc;
    sqlite3_stmt *bt;
    if (prepare(db, "SELECT (SELECT count(*) FROM reference), (SELECT count(*) FROM models)", &bt, err, err_len))
        return FG_EINVAL;
    int s0 = step(db, bt), built = s0 == SQLITE_ROW && sqlite3_column_int(bt, 0) == 1 && sqlite3_column_int(bt, 1) > 0;
    sqlite3_finalize(bt);
    if (s0 != SQLITE_ROW) {
        fg_eerr_set(err, err_len, "%s: damaged database (%s)", path, sqlite3_errmsg(db->sql));
        return FG_EINVAL;
    }
    if (!built) {
        fg_eerr_set(err, err_len, "%s: not built (no PCA models); run 'facegraph db build %s'", path, path);
        return FG_EINVAL;
    }
    if ((rc = fg_edb_check_built_takes(db, err, err_len))) return rc;
    static const char *const q[2] = {"SELECT emotion FROM models", "SELECT emotion FROM sampler"};
    for (int k = 0; k < 2 && !rc; k++) {
        sqlite3_stmt *st;
        if (prepare(db, q[k], &st, err, err_len)) {
            rc = FG_EINVAL;
            break;
        }
        int s, n = 0;
        while ((s = step_per_emotion(db, st, &n)) == SQLITE_ROW) {
            int e = k == 0 ? fg_emotion_index((const char *)sqlite3_column_text(st, 0)) : sqlite3_column_int(st, 0);
            if (e > 0 && e < FG_EMOTION_COUNT) *(k == 0 ? models : samplers) |= 1u << e;
        }
        sqlite3_finalize(st);
        if (s != SQLITE_DONE) {
            fg_eerr_set(err, err_len, "%s: damaged database (%s)", path, sqlite3_errmsg(db->sql));
            rc = FG_EINVAL;
        }
    }
    return rc;
}

/* ---- check ---- */

#define MAX_PROBLEMS_SHOWN 100

typedef struct check_ctx {
    void (*out)(void *, const char *);
    void *ctx;
    const char *path;
    int problems;
} check_ctx;

static void problem(check_ctx *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void problem(check_ctx *c, const char *fmt, ...) {
    char line[640], msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(line, sizeof line, "%s: %s", c->path, msg);
    /* A damaged file can repeat one problem without end: the first ones
     * say what is wrong. */
    if (++c->problems <= MAX_PROBLEMS_SHOWN && c->out) c->out(c->ctx, line);
}

static int all_finite(const void *blob, size_t count) {
    const float *f = blob;
    for (size_t i = 0; i < count; i++) {
        float v;
        memcpy(&v, f + i, sizeof v);
        if (!isfinite(v)) return 0;
    }
    return 1;
}

/* Check every row of a take-keyed blob table against the take's sizes. */
static void check_blobs(fg_edb *db, check_ctx *c, const char *table, const char *sql, int must_be_finite) {
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db->sql, sql, -1, &st, NULL) != SQLITE_OK) {
        problem(c, "%s: cannot query: %s", table, sqlite3_errmsg(db->sql));
        return;
    }
    int s;
    while ((s = step(db, st)) == SQLITE_ROW) {
        sqlite3_int64 id = sqlite3_column_int64(st, 0);
        if (sqlite3_column_type(st, 1) == SQLITE_NULL) {
            problem(c, "%s: take %lld does not exist", table, (long long)id);
            continue;
        }
        /* The expected count is the file's own product of sizes: compared
         * by division, so a huge one cannot wrap onto the blob's size. */
        sqlite3_int64 expect = sqlite3_column_int64(st, 1);
        size_t bytes = (size_t)sqlite3_column_bytes(st, 2);
        if (expect < 0 || bytes % sizeof(float) || bytes / sizeof(float) != (uint64_t)expect) {
            problem(c, "%s: take %lld has %zu bytes, expected %lld floats of 4 bytes", table, (long long)id, bytes,
                    (long long)expect);
            continue;
        }
        if (must_be_finite && !all_finite(sqlite3_column_blob(st, 2), (size_t)expect))
            problem(c, "%s: take %lld holds non-finite values", table, (long long)id);
    }
    if (s != SQLITE_DONE && !budget_exceeded(db)) problem(c, "%s: reading stopped: %s", table, sqlite3_errmsg(db->sql));
    sqlite3_finalize(st);
}

/* Every sampler row agrees with the coefficient table and holds exactly
 * the order a fresh index would have; every model has its row. */
static void check_sampler(fg_edb *db, check_ctx *c) {
    sqlite3_stmt *st;
    unsigned rows = 0;
    if (sqlite3_prepare_v2(db->sql, "SELECT emotion FROM sampler ORDER BY emotion", -1, &st, NULL) != SQLITE_OK) {
        problem(c, "sampler: cannot query: %s", sqlite3_errmsg(db->sql));
        return;
    }
    int n = 0;
    while (step_per_emotion(db, st, &n) == SQLITE_ROW) {
        sqlite3_int64 e = sqlite3_column_int64(st, 0);
        if (e < 1 || e >= FG_EMOTION_COUNT) problem(c, "sampler: row for unknown emotion %lld", (long long)e);
        else rows |= 1u << e;
    }
    sqlite3_finalize(st);
    if (n > MAX_EMOTION_ROWS) problem(c, "sampler: more rows than emotions (a damaged table)");
    for (int e = 1; e < FG_EMOTION_COUNT; e++) {
        if (!(rows & (1u << e))) continue;
        fg_edb_sampler x;
        char e2[FG_EMSG_LEN] = "";
        if (fg_edb_get_sampler(db, e, &x, e2, sizeof e2)) {
            problem(c, "sampler: %s", e2);
            continue;
        }
        fg_edb_coeffs *ct = NULL;
        size_t nct = 0;
        float *block = NULL;
        fg_sampler_take *tk = calloc(x.take_count + 1, sizeof *tk);
        if (!tk || fg_edb_get_emotion_coeffs(db, e, &ct, &nct, &block, e2, sizeof e2)) {
            problem(c, "sampler '%s': cannot compare with the coefficients: %s", fg_emotion_names[e],
                    e2[0] ? e2 : "out of memory");
        } else {
            int same = nct == x.take_count;
            size_t off = 0;
            for (size_t i = 0; same && i < nct; i++) {
                same = ct[i].take_id == x.take_ids[i] && ct[i].frames == x.take_frames[i] &&
                       memcmp(ct[i].coeffs, x.coeffs + off, ct[i].frames * FG_EDB_PCA_DIMS * sizeof(float)) == 0;
                tk[i] = (fg_sampler_take){x.take_ids[i], x.take_frames[i], x.coeffs + off};
                off += x.take_frames[i] * FG_EDB_PCA_DIMS;
            }
            if (!same) {
                problem(c, "sampler '%s': takes or coefficients differ from the coeffs table", fg_emotion_names[e]);
            } else if (x.bucket_items != FG_SAMPLER_BUCKET_ITEMS) {
                problem(c,
                        "sampler '%s': order made for %zu candidates per bucket, this facegraph uses %d"
                        " (it samples correctly but sorts at every open; rebuild with 'facegraph db build')",
                        fg_emotion_names[e], x.bucket_items, FG_SAMPLER_BUCKET_ITEMS);
            } else {
                fg_sampler_opts so = {x.patch, x.boundary, 0.1, 0, FG_SEARCH_INDEXED, 0};
                fg_sampler *s = NULL;
                int rc = x.candidates ? fg_sampler_create_ordered(tk, nct, FG_EDB_PCA_DIMS, &so, x.order, x.candidates,
                                                                  &s, e2, sizeof e2)
                                      : fg_sampler_create(tk, nct, FG_EDB_PCA_DIMS, &so, &s, e2, sizeof e2);
                if (x.candidates && rc) problem(c, "sampler '%s': %s", fg_emotion_names[e], e2);
                else if (!x.candidates && !rc)
                    problem(c, "sampler '%s': no stored candidate order for %zu candidates", fg_emotion_names[e],
                            fg_sampler_candidates(s));
                fg_sampler_destroy(s);
            }
        }
        free(tk);
        free(ct);
        free(block);
        fg_edb_sampler_free(&x);
    }
    if (sqlite3_prepare_v2(db->sql, "SELECT emotion FROM models", -1, &st, NULL) == SQLITE_OK) {
        n = 0;
        while (step_per_emotion(db, st, &n) == SQLITE_ROW) {
            int e = fg_emotion_index((const char *)sqlite3_column_text(st, 0));
            if (e > 0 && !(rows & (1u << e)))
                problem(c, "model '%s' has no sampler index; rebuild with 'facegraph db build'", fg_emotion_names[e]);
        }
        sqlite3_finalize(st);
    }
}

/* A built file holds derived data for exactly its takes: the record of
 * what the build read matches, and every expressive take with a neutral
 * take of its sentence has its coefficients. */
static void check_built_from(fg_edb *db, check_ctx *c) {
    if (!fg_edb_is_built(db)) return;
    char fp[160];
    char e[FG_EMSG_LEN] = "";
    if (fg_edb_get_meta(db, "build.takes", fp, sizeof fp, e, sizeof e))
        problem(c, "built without a record of its takes (by an older facegraph); rebuild with 'facegraph db build'");
    else if (fg_edb_check_built_takes(db, e, sizeof e))
        problem(c, "%s", e + (strncmp(e, c->path, strlen(c->path)) ? 0 : strlen(c->path) + 2));
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db->sql,
                           "SELECT t.id, t.emotion FROM takes t WHERE t.emotion <> 'neutral'"
                           " AND EXISTS (SELECT 1 FROM takes n WHERE n.emotion = 'neutral'"
                           " AND n.sentence_id = t.sentence_id)"
                           " AND NOT EXISTS (SELECT 1 FROM coeffs k WHERE k.take_id = t.id) ORDER BY t.id",
                           -1, &st, NULL) != SQLITE_OK) {
        problem(c, "takes: cannot query: %s", sqlite3_errmsg(db->sql));
        return;
    }
    while (step(db, st) == SQLITE_ROW)
        problem(c, "take %lld (%s) is not in the build (no coefficients): it was added after 'db build'; rebuild",
                (long long)sqlite3_column_int64(st, 0), (const char *)sqlite3_column_text(st, 1));
    sqlite3_finalize(st);
}

int fg_edb_check(const char *path, void (*out)(void *ctx, const char *line), void *ctx, char *err, size_t err_len) {
    fg_edb *db;
    int rc = fg_edb_open(path, 1, &db, err, err_len);
    if (rc) return rc;
    check_ctx c = {out, ctx, path, 0};
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db->sql, "PRAGMA integrity_check", -1, &st, NULL) == SQLITE_OK) {
        while (step(db, st) == SQLITE_ROW) {
            const char *r = (const char *)sqlite3_column_text(st, 0);
            if (r && strcmp(r, "ok") != 0) problem(&c, "integrity: %s", r);
        }
        sqlite3_finalize(st);
    } else {
        problem(&c, "integrity_check failed: %s", sqlite3_errmsg(db->sql));
    }
    fg_edb_markers m;
    char merr[FG_EMSG_LEN] = "";
    if (fg_edb_get_markers(db, &m, merr, sizeof merr)) {
        problem(&c, "%s", merr + strlen(path) + (strncmp(merr, path, strlen(path)) ? 0 : 2));
        m.count = 0;
    }
    size_t K = m.count;
    if (K) {
        if (!all_finite(m.pos, m.count * 3)) problem(&c, "markers: non-finite position");
        fg_edb_markers_free(&m);
    }
    fg_edb_take *takes = NULL;
    size_t n = 0;
    char terr[FG_EMSG_LEN] = "";
    if (fg_edb_list_takes(db, -1, &takes, &n, terr, sizeof terr)) problem(&c, "takes: %s", terr);
    for (size_t i = 0; i < n; i++) {
        if (K && takes[i].markers != K)
            problem(&c, "take %lld has %zu markers, the layout %zu", (long long)takes[i].id, takes[i].markers, K);
        double prev = 0;
        for (size_t p = 0; p < takes[i].phone_count; p++) {
            const fg_edb_phone *ph = &takes[i].phones[p];
            if (!(ph->start >= prev - 1e-9 && ph->end >= ph->start && isfinite(ph->end)))
                problem(&c, "take %lld: phoneme %zu '%s' has bad times [%g, %g]", (long long)takes[i].id, p, ph->symbol,
                        ph->start, ph->end);
            prev = ph->end;
        }
    }
    fg_edb_takes_free(takes, n);
    check_blobs(db, &c, "raw_frames",
                "SELECT r.take_id, t.frames * t.markers * 3, r.data FROM raw_frames r"
                " LEFT JOIN takes t ON t.id = r.take_id",
                0);
    check_blobs(db, &c, "pure",
                "SELECT p.take_id, p.frames * t.markers * 3, p.data FROM pure p"
                " LEFT JOIN takes t ON t.id = p.take_id",
                1);
    check_blobs(db, &c, "coeffs",
                "SELECT k.take_id, k.frames * k.dims, k.data FROM coeffs k"
                " LEFT JOIN takes t ON t.id = k.take_id",
                1);
    if (sqlite3_prepare_v2(db->sql,
                           "SELECT t.id FROM takes t LEFT JOIN raw_frames r"
                           " ON r.take_id = t.id WHERE r.take_id IS NULL",
                           -1, &st, NULL) == SQLITE_OK) {
        while (step(db, st) == SQLITE_ROW)
            problem(&c, "take %lld has no raw frames", (long long)sqlite3_column_int64(st, 0));
        sqlite3_finalize(st);
    }
    if (sqlite3_prepare_v2(db->sql, "SELECT emotion FROM models", -1, &st, NULL) == SQLITE_OK) {
        int n = 0;
        while (step_per_emotion(db, st, &n) == SQLITE_ROW) {
            int e = fg_emotion_index((const char *)sqlite3_column_text(st, 0));
            fg_edb_model mdl;
            char e2[FG_EMSG_LEN] = "";
            if (e < 0) problem(&c, "models: unknown emotion '%s'", sqlite3_column_text(st, 0));
            else if (fg_edb_get_model(db, e, &mdl, e2, sizeof e2)) problem(&c, "models: %s", e2);
            else {
                if (K && mdl.dims != 3 * K)
                    problem(&c, "model '%s' has %zu dims, expected %zu", fg_emotion_names[e], mdl.dims, 3 * K);
                fg_edb_model_free(&mdl);
            }
        }
        sqlite3_finalize(st);
        if (n > MAX_EMOTION_ROWS) problem(&c, "models: more rows than emotions (a damaged table)");
    }
    check_sampler(db, &c);
    check_built_from(db, &c);
    char line[1200];
    if (c.problems > MAX_PROBLEMS_SHOWN && out) {
        snprintf(line, sizeof line, "%s: (%d more problems not shown)", path, c.problems - MAX_PROBLEMS_SHOWN);
        out(ctx, line);
    }
    if (budget_exceeded(db)) {
        c.problems++;
        snprintf(line, sizeof line, "%s: damaged database: reading it does not end (a table loops); checking stopped",
                 path);
        if (out) out(ctx, line);
    }
    if (sqlite3_prepare_v2(db->sql, "SELECT length(data) FROM reference", -1, &st, NULL) == SQLITE_OK) {
        if (step(db, st) == SQLITE_ROW && (size_t)sqlite3_column_int64(st, 0) != K * 12)
            problem(&c, "reference frame has %lld bytes, expected %zu", (long long)sqlite3_column_int64(st, 0), K * 12);
        sqlite3_finalize(st);
    }
    fg_edb_close(db);
    return c.problems;
}
