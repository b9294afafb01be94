/* The database fuzzer's seed: the smallest complete, built expression
 * database (6 markers, one sentence, a neutral, a happy and a sad take of
 * 40 frames), made through the library's own writers and `db build`, then
 * compacted to 512-byte pages so a mutation touches one page of a ~20 KB
 * file.  Usage: make_db_seed OUT.db (remakes tests/fuzz/seeds/db/tiny.db). */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <string.h>

#include "fg_ebuild.h"
#include "fg_edb.h"

enum { K = 6, FRAMES = 40 };

static const float rest[K][3] = {{-30, 60, 10}, {30, 60, 10}, {0, 75, 5}, {0, -30, 30}, {0, -40, 29}, {0, -70, 20}};
static const uint8_t groups[K] = {FG_MG_FOREHEAD,  FG_MG_FOREHEAD,  FG_MG_FOREHEAD,
                                  FG_MG_UPPER_LIP, FG_MG_LOWER_LIP, FG_MG_CHIN};

static int put_take(fg_edb *db, int emotion, int64_t sentence, float amount, char *err, size_t err_len) {
    static fg_edb_phone phones[3] = {
        {"", 0.0, 0.1, FG_PH_PAUSE}, {"a", 0.1, 0.25, FG_PH_VOWEL}, {"b", 0.25, 0.39, FG_PH_CONSONANT}};
    float raw[FRAMES * K * 3];
    for (int f = 0; f < FRAMES; f++)
        for (int k = 0; k < K; k++)
            for (int c = 0; c < 3; c++) {
                float move = groups[k] == FG_MG_FOREHEAD ? 0.0f : amount * sinf(0.3f * (float)f + (float)(k + c));
                raw[(f * K + k) * 3 + c] = rest[k][c] + move + 0.01f * (float)f * (c == 0);
            }
    fg_edb_take t;
    memset(&t, 0, sizeof t);
    t.emotion = emotion;
    t.sentence_id = sentence;
    t.fps = 100;
    t.frames = FRAMES;
    t.markers = K;
    snprintf(t.source, sizeof t.source, "seed:%s", fg_emotion_names[emotion]);
    t.phone_count = 3;
    t.phones = phones;
    return fg_edb_put_take(db, &t, raw, err, err_len);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: make_db_seed OUT.db\n");
        return 2;
    }
    const char *path = argv[1];
    remove(path);
    char err[FG_EMSG_LEN] = "";
    fg_edb *db;
    fg_edb_markers m;
    int64_t sentence;
    int rc = fg_edb_create(path, &db, err, sizeof err);
    if (!rc) rc = fg_edb_markers_alloc(&m, K);
    if (rc) goto fail;
    for (int k = 0; k < K; k++) {
        snprintf(m.names[k], sizeof m.names[k], "m%d", k);
        memcpy(m.pos + 3 * k, rest[k], sizeof rest[k]);
        m.groups[k] = groups[k];
    }
    if (!(rc = fg_edb_begin(db, err, sizeof err)) && !(rc = fg_edb_set_meta(db, "fps", "100", err, sizeof err)) &&
        !(rc = fg_edb_set_meta(db, "source", "imported", err, sizeof err)) &&
        !(rc = fg_edb_put_markers(db, &m, err, sizeof err)) &&
        !(rc = fg_edb_put_sentence(db, "a b", "a b", &sentence, err, sizeof err)) &&
        !(rc = put_take(db, 0, sentence, 0.5f, err, sizeof err)) &&
        !(rc = put_take(db, 1, sentence, 2.0f, err, sizeof err)) &&
        !(rc = put_take(db, 2, sentence, 1.2f, err, sizeof err)))
        rc = fg_edb_commit(db, err, sizeof err);
    fg_edb_markers_free(&m);
    fg_edb_close(db);
    if (rc) goto fail;
    fg_ebuild_report rep;
    if ((rc = fg_ebuild_run(path, NULL, &rep, err, sizeof err))) goto fail;
    sqlite3 *c;
    if (sqlite3_open_v2(path, &c, SQLITE_OPEN_READWRITE, NULL) != SQLITE_OK ||
        sqlite3_exec(c, "PRAGMA page_size=512; VACUUM;", NULL, NULL, NULL) != SQLITE_OK) {
        fprintf(stderr, "%s: compacting: %s\n", path, sqlite3_errmsg(c));
        sqlite3_close(c);
        return 1;
    }
    sqlite3_close(c);
    return 0;
fail:
    fprintf(stderr, "make_db_seed: %s\n", err);
    return 1;
}
