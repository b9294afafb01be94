/* The database against concurrent writers and killed writers:
 *   - a take added while `db build` is between reading the takes and
 *     writing what it derives from them is refused (the build holds the
 *     write lock), or, if it got in, `db check` says the build misses it;
 *   - a take added after a build (behind the importer's back) makes
 *     `db check` fail naming the mismatch, and the sampler's probe refuse;
 *   - a hot journal left by a writer killed mid-write (kill -9) is rolled
 *     back by the next reader: the data reads as before the write. */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_check.h"

typedef struct lines {
    char text[65536];
    int count;
} lines;
static void collect(void *ctx, const char *l) {
    lines *c = ctx;
    size_t n = strlen(c->text);
    snprintf(c->text + n, sizeof c->text - n, "%s\n", l);
    c->count++;
}

/* Copy the first happy take (row, alignment, raw frames) as a new take,
 * the way an import adds one, through a connection of its own.  Returns
 * the SQLite result of the transaction (SQLITE_BUSY if a writer holds the
 * lock); *id receives the new take's id. */
static int add_take(const char *path, int busy_ms, int64_t *id) {
    sqlite3 *c;
    *id = -1;
    if (sqlite3_open_v2(path, &c, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK) return SQLITE_CANTOPEN;
    sqlite3_busy_timeout(c, busy_ms);
    int rc = sqlite3_exec(c, "BEGIN IMMEDIATE", NULL, NULL, NULL);
    if (rc == SQLITE_OK)
        rc = sqlite3_exec(c,
                          "INSERT INTO takes(emotion, sentence_id, fps, frames, markers, source)"
                          " SELECT emotion, sentence_id, fps, frames, markers, 'added' FROM takes"
                          " WHERE emotion = 'happy' ORDER BY id LIMIT 1",
                          NULL, NULL, NULL);
    if (rc == SQLITE_OK) {
        *id = sqlite3_last_insert_rowid(c);
        char q[512];
        snprintf(q, sizeof q,
                 "INSERT INTO alignments SELECT %lld, idx, symbol, t0, t1, cls FROM alignments WHERE take_id ="
                 " (SELECT min(id) FROM takes WHERE emotion = 'happy');"
                 "INSERT INTO raw_frames SELECT %lld, data FROM raw_frames WHERE take_id ="
                 " (SELECT min(id) FROM takes WHERE emotion = 'happy'); COMMIT",
                 (long long)*id, (long long)*id);
        rc = sqlite3_exec(c, q, NULL, NULL, NULL);
    }
    if (rc != SQLITE_OK) sqlite3_exec(c, "ROLLBACK", NULL, NULL, NULL);
    sqlite3_close(c);
    return rc;
}

typedef struct race {
    int tried, rc;
    int64_t id;
} race;
static int add_during_build(void *ctx, const char *path, char *err, size_t err_len) {
    (void)err;
    (void)err_len;
    race *r = ctx;
    r->tried = 1;
    r->rc = add_take(path, 0, &r->id);
    return FG_OK;
}

static void make_db(const char *path) {
    remove(path);
    fg_esim_opts o;
    fg_esim_defaults(&o);
    o.sentences = 2;
    o.seed = 5;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_esim_run(path, &o, err, sizeof err) == 0, "simulate: %s", err);
}

static void test_take_added_during_build(const char *dir) {
    char path[512];
    snprintf(path, sizeof path, "%s/race.db", dir);
    make_db(path);
    race r = {0, 0, -1};
    fg_ebuild_opts bo = {NULL, &r, NULL, add_during_build};
    fg_ebuild_report rep;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_ebuild_run(path, &bo, &rep, err, sizeof err) == 0, "build: %s", err);
    CHECK(r.tried, "the hook ran");
    lines out = {{0}, 0};
    int problems = fg_edb_check(path, collect, &out, err, sizeof err);
    /* Either the take was kept out until the build committed, or check
     * must see that the build misses it: never a clean check of a build
     * that lacks a take. */
    CHECK(r.rc == SQLITE_BUSY, "a take added while the build reads was not refused (sqlite %d)", r.rc);
    if (r.rc == SQLITE_OK) CHECK(problems > 0, "check says ok though the build misses take %lld", (long long)r.id);
    else CHECK(problems == 0, "check after a clean build: %s", out.text);
}

static void test_take_added_after_build(const char *dir) {
    char path[512];
    snprintf(path, sizeof path, "%s/after.db", dir);
    make_db(path);
    fg_ebuild_report rep;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "build: %s", err);
    lines out = {{0}, 0};
    CHECK(fg_edb_check(path, collect, &out, err, sizeof err) == 0, "fresh build: %s", out.text);
    int64_t id;
    REQUIRE(add_take(path, 2000, &id) == SQLITE_OK, "adding a take");
    memset(&out, 0, sizeof out);
    int problems = fg_edb_check(path, collect, &out, err, sizeof err);
    CHECK(problems > 0, "check says ok after a take was added behind the build");
    CHECK(strstr(out.text, "built from other takes") != NULL, "check names the fingerprint mismatch: %s", out.text);
    char want[64];
    snprintf(want, sizeof want, "take %lld (happy) is not in the build", (long long)id);
    CHECK(strstr(out.text, want) != NULL, "check names the missing take: %s", out.text);
    unsigned models, samplers;
    memset(err, 0, sizeof err);
    CHECK(fg_edb_probe(path, &models, &samplers, err, sizeof err) == FG_EINVAL && strstr(err, "facegraph db build"),
          "the sampler's probe refuses a stale build: '%s'", err);
    /* A rebuild includes it. */
    REQUIRE(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "rebuild: %s", err);
    memset(&out, 0, sizeof out);
    CHECK(fg_edb_check(path, collect, &out, err, sizeof err) == 0, "after the rebuild: %s", out.text);
}

/* A writer killed mid-transaction, after its changes spilled to the file. */
static void test_hot_journal(const char *dir) {
    char path[512], journal[600];
    snprintf(path, sizeof path, "%s/hot.db", dir);
    snprintf(journal, sizeof journal, "%s-journal", path);
    make_db(path);
    fg_ebuild_report rep;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "build: %s", err);
    pid_t pid = fork();
    REQUIRE(pid >= 0, "fork");
    if (pid == 0) {
        sqlite3 *c;
        if (sqlite3_open_v2(path, &c, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK) _exit(3);
        sqlite3_exec(c,
                     "PRAGMA cache_size=2; BEGIN; DELETE FROM models;"
                     " UPDATE raw_frames SET data = zeroblob(length(data));",
                     NULL, NULL, NULL);
        kill(getpid(), SIGKILL);
        _exit(4);
    }
    int status;
    waitpid(pid, &status, 0);
    REQUIRE(WIFSIGNALED(status), "the writer was killed");
    struct stat sb;
    REQUIRE(stat(journal, &sb) == 0 && sb.st_size > 0, "the killed writer left a journal");
    fg_edb *db = NULL;
    memset(err, 0, sizeof err);
    CHECK(fg_edb_open(path, 1, &db, err, sizeof err) == 0, "a reader opens it: %s", err);
    if (db) {
        CHECK(fg_edb_is_built(db), "the data reads as before the killed write");
        fg_edb_close(db);
    }
    CHECK(stat(journal, &sb) != 0, "the journal was rolled back");
    lines out = {{0}, 0};
    CHECK(fg_edb_check(path, collect, &out, err, sizeof err) == 0, "check after recovery: %s %s", out.text, err);
}

/* Files the fuzzer found (tests/fuzz/regressions/db): each reads to an
 * end, as problems and errors. */
static void test_fuzz_regressions(const char *src) {
    /* Damaged b-trees on which a scan of the models starts over forever
     * (hung, then took seconds): stopped, and said so. */
    static const char *const files[] = {"scan_restarts_forever.db", "models_scan_restarts.db"};
    for (int i = 0; i < 2; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/tests/fuzz/regressions/db/%s", src, files[i]);
        struct stat sb;
        REQUIRE(stat(path, &sb) == 0, "%s is missing", path);
        lines out = {{0}, 0};
        char err[FG_EMSG_LEN] = "";
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        int problems = fg_edb_check(path, collect, &out, err, sizeof err);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ms = (double)(t1.tv_sec - t0.tv_sec) * 1e3 + (double)(t1.tv_nsec - t0.tv_nsec) / 1e6;
        CHECK(problems > 0 && strstr(out.text, "more rows than emotions") != NULL, "check of %s: %d, %s", files[i],
              problems, out.text);
        CHECK(out.count <= 102, "%s prints %d lines", files[i], out.count);
        CHECK(ms < 2000, "%s: check took %.0f ms", files[i], ms);
    }
}

/* Sizes stored in the file multiply to a count of floats: one whose byte
 * count wraps around onto the blob's real size (2^62 + 200 floats of 4
 * bytes "are" 800 bytes) must not be read as that many floats. */
static void test_wrapping_sizes(const char *dir, const char *src) {
    char seed[1024], path[512];
    snprintf(seed, sizeof seed, "%s/tests/fuzz/seeds/db/tiny.db", src);
    snprintf(path, sizeof path, "%s/wrap.db", dir);
    FILE *in = fopen(seed, "rb"), *out = fopen(path, "wb");
    REQUIRE(in && out, "copy %s", seed);
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0) REQUIRE(fwrite(buf, 1, n, out) == n, "write %s", path);
    fclose(in);
    REQUIRE(fclose(out) == 0, "close %s", path);
    sqlite3 *c;
    REQUIRE(sqlite3_open_v2(path, &c, SQLITE_OPEN_READWRITE, NULL) == SQLITE_OK, "open %s", path);
    REQUIRE(sqlite3_exec(c,
                         "UPDATE coeffs SET frames = 4611686018427387904 + length(data) / 4, dims = 1"
                         " WHERE take_id = (SELECT min(take_id) FROM coeffs)",
                         NULL, NULL, NULL) == SQLITE_OK,
            "%s", sqlite3_errmsg(c));
    sqlite3_close(c);
    lines l = {{0}, 0};
    char err[FG_EMSG_LEN] = "";
    int problems = fg_edb_check(path, collect, &l, err, sizeof err);
    CHECK(problems > 0 && strstr(l.text, "coeffs: take") && strstr(l.text, "bytes, expected"),
          "check names the bad coefficient size: %d %s", problems, l.text);
}

/* A file another tool switched to WAL mode: readers read it, and a
 * writer (db build) switches it back to a rollback journal. */
static void test_wal_file(const char *dir, const char *src) {
    char seed[1024], path[512];
    snprintf(seed, sizeof seed, "%s/tests/fuzz/seeds/db/tiny.db", src);
    snprintf(path, sizeof path, "%s/wal.db", dir);
    remove(path);
    sqlite3 *c;
    REQUIRE(sqlite3_open_v2(seed, &c, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK, "open %s", seed);
    char q[700];
    snprintf(q, sizeof q, "VACUUM INTO '%s'", path);
    REQUIRE(sqlite3_exec(c, q, NULL, NULL, NULL) == SQLITE_OK, "%s", sqlite3_errmsg(c));
    sqlite3_close(c);
    REQUIRE(sqlite3_open_v2(path, &c, SQLITE_OPEN_READWRITE, NULL) == SQLITE_OK, "open %s", path);
    REQUIRE(sqlite3_exec(c, "PRAGMA journal_mode=WAL", NULL, NULL, NULL) == SQLITE_OK, "%s", sqlite3_errmsg(c));
    sqlite3_close(c);
    lines l = {{0}, 0};
    char err[FG_EMSG_LEN] = "";
    CHECK(fg_edb_check(path, collect, &l, err, sizeof err) == 0, "a WAL-mode file reads: %s %s", l.text, err);
    fg_ebuild_report rep;
    memset(err, 0, sizeof err);
    CHECK(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "build of a WAL-mode file: %s", err);
    FILE *f = fopen(path, "rb");
    unsigned char hdr[20] = {0};
    REQUIRE(f && fread(hdr, 1, sizeof hdr, f) == sizeof hdr, "read the header");
    fclose(f);
    CHECK(hdr[18] == 1 && hdr[19] == 1, "the build left the file in rollback-journal mode (%d %d)", hdr[18], hdr[19]);
}

/* A FIFO (or a directory) where the database should be: refused at once. */
static void test_not_regular(const char *dir) {
    char path[512];
    snprintf(path, sizeof path, "%s/fifo.db", dir);
    remove(path);
    REQUIRE(mkfifo(path, 0600) == 0, "mkfifo %s", path);
    fg_edb *db = NULL;
    char err[FG_EMSG_LEN] = "";
    CHECK(fg_edb_open(path, 1, &db, err, sizeof err) == FG_EINVAL && strstr(err, "not a regular file"),
          "a FIFO as the database: '%s'", err);
    fg_edb_close(db);
    memset(err, 0, sizeof err);
    CHECK(fg_edb_open(dir, 1, &db, err, sizeof err) == FG_EINVAL && strstr(err, "not a regular file"),
          "a directory as the database: '%s'", err);
    fg_edb_close(db);
    remove(path);
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : ".";
    const char *src = argc > 2 ? argv[2] : "../..";
    test_take_added_during_build(dir);
    test_take_added_after_build(dir);
    test_hot_journal(dir);
    test_fuzz_regressions(src);
    test_wrapping_sizes(dir, src);
    test_wal_file(dir, src);
    test_not_regular(dir);
    TEST_DONE();
}
