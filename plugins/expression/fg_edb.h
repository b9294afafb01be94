/* fg_edb — the expression capture database (SQLite).
 *
 * One file holds a capture session and what `db build` derives from it:
 *   meta(key, value)              app id, fps, seed, source, build stats;
 *                                 build.takes: the takes the build read
 *                                 (fg_edb_takes_fingerprint)
 *   markers(idx, name, grp, lost, x, y, z)   the capture layout (mm)
 *   sentences(id, text, phonemes)            phonemes: space-separated IPA
 *   takes(id, emotion, sentence_id, fps, frames, markers, source)
 *   alignments(take_id, idx, symbol, t0, t1, cls)   phoneme timing per take
 *   raw_frames(take_id, data)     float32 frames × markers × 3, NaN = missing,
 *                                 exactly as captured (head motion included)
 *   sim_truth(take_id, time_map, au, head)   only in simulated sessions
 *   reference(id=1, take_id, frame, data)    neutral closed-mouth frame
 *   pure(take_id, frames, data)   aligned pure expression, float32 on the
 *                                 neutral take's timeline (lost rows zero)
 *   models(emotion, dims, components, mean, basis, variance, total, covered,
 *          samples)               PCA per emotion (float32 / float64 blobs)
 *   coeffs(take_id, frames, dims, data)      PCA coefficients per take
 *   sampler(emotion, patch, boundary, take_count, frames, candidates,
 *           bucket_items, takes, coeffs, candidate_order)  (schema 2; bucket_items
 *           since 3) what the sampler
 *                                 needs in one row per emotion (emotion is
 *                                 the fg_emotion_index, so the row is its
 *                                 rowid): the emotion's takes (int64 id,
 *                                 int64 frames pairs), their coefficients
 *                                 concatenated in take-id order, and the
 *                                 candidate order of fg_sampler's index for
 *                                 patch/boundary and its grid (bucket_items;
 *                                 empty if no take is long enough): reading
 *                                 it is three blob reads and an O(n) check
 *                                 instead of a sort.
 * The schema version is PRAGMA user_version (FG_EDB_SCHEMA_VERSION) and
 * meta.app = FG_EDB_APP.  Only regular files are opened; every connection's
 * work is bounded by the file's size (a damaged b-tree can loop); a hot
 * journal left by a killed writer is rolled back by the next reader.
 * Readers open with SQLITE_OPEN_READONLY; an
 * older file (version 1: no sampler table, 2: one without bucket_items, or
 * with it but unversioned) is refused by readers ("rebuild it with
 * 'facegraph db build FILE'") and upgraded in place when opened for
 * writing (the sampler table made anew, empty; build.* meta removed). */
#ifndef FG_EDB_H
#define FG_EDB_H
#include <stddef.h>
#include <stdint.h>

#include "fg_eutil.h"

#define FG_EDB_SCHEMA_VERSION 3
#define FG_EDB_APP "facegraph.expression"
#define FG_EDB_PCA_DIMS 5

typedef struct fg_edb fg_edb;

typedef struct fg_edb_markers {
    size_t count;
    float *pos;        /* count × 3 mm                                   */
    char (*names)[32]; /* count names                                    */
    uint8_t *groups;   /* fg_marker_group                                */
    uint8_t *lost;     /* 1 = lost to tracking                           */
} fg_edb_markers;

typedef struct fg_edb_phone {
    char symbol[24];
    double start, end; /* seconds in the take                            */
    int cls;           /* fg_phoneme_class                               */
} fg_edb_phone;

typedef struct fg_edb_take {
    int64_t id;
    int emotion; /* fg_emotion_index                               */
    int64_t sentence_id;
    double fps;
    size_t frames, markers;
    char source[256];
    size_t phone_count;
    fg_edb_phone *phones; /* owned                                          */
} fg_edb_take;

typedef struct fg_edb_model {
    int emotion;
    size_t dims;       /* D = 3 × markers                                */
    size_t components; /* FG_EDB_PCA_DIMS                                */
    float *mean;       /* D                                              */
    float *basis;      /* components × D, orthonormal rows              */
    double variance[FG_EDB_PCA_DIMS];
    double total;   /* total variance of the pure expression          */
    double covered; /* sum(variance) / total                          */
    size_t samples; /* frames the PCA saw                             */
} fg_edb_model;

/* Create a new, empty database at path (which must not exist). */
int fg_edb_create(const char *path, fg_edb **out, char *err, size_t err_len);
/* Open an existing database and verify app id and schema version. */
int fg_edb_open(const char *path, int readonly, fg_edb **out, char *err, size_t err_len);
void fg_edb_close(fg_edb *db);
/* Reads until close come from one snapshot of the file: SQLite locks it
 * and checks for a journal once instead of at every query.  Writers wait
 * while it is held, so keep it short (close soon after). */
void fg_edb_snapshot(fg_edb *db);
/* Ends the snapshot (writers may go on) and gives the next reading on this
 * connection its own work bounds. */
void fg_edb_snapshot_end(fg_edb *db);
const char *fg_edb_path(const fg_edb *db);

int fg_edb_begin(fg_edb *db, char *err, size_t err_len);
int fg_edb_commit(fg_edb *db, char *err, size_t err_len);
void fg_edb_rollback(fg_edb *db);

int fg_edb_set_meta(fg_edb *db, const char *key, const char *value, char *err, size_t err_len);
/* Copies the value into buf; FG_EINVAL if the key is absent. */
int fg_edb_get_meta(fg_edb *db, const char *key, char *buf, size_t len, char *err, size_t err_len);

int fg_edb_put_markers(fg_edb *db, const fg_edb_markers *m, char *err, size_t err_len);
int fg_edb_get_markers(fg_edb *db, fg_edb_markers *m, char *err, size_t err_len);
int fg_edb_markers_alloc(fg_edb_markers *m, size_t count);
void fg_edb_markers_free(fg_edb_markers *m);

int fg_edb_put_sentence(fg_edb *db, const char *text, const char *phonemes, int64_t *id, char *err, size_t err_len);
/* Id of the sentence with exactly this text, or -1 (*id) if none. */
int fg_edb_find_sentence(fg_edb *db, const char *text, int64_t *id, char *err, size_t err_len);
/* *text is malloc'd. */
int fg_edb_get_sentence(fg_edb *db, int64_t id, char **text, char *err, size_t err_len);

/* Store a take (row, alignment, raw frames) and set t->id. */
int fg_edb_put_take(fg_edb *db, fg_edb_take *t, const float *raw, char *err, size_t err_len);
/* All takes in id order, or only one emotion's (emotion >= 0). */
int fg_edb_list_takes(fg_edb *db, int emotion, fg_edb_take **takes, size_t *n, char *err, size_t err_len);
void fg_edb_takes_free(fg_edb_take *takes, size_t n);

/* float32 blobs keyed by take id.  `table` is one of raw_frames, pure,
 * coeffs; `count` the number of floats expected (size is checked). */
int fg_edb_get_take_blob(fg_edb *db, const char *table, int64_t take_id, size_t count, float **out, char *err,
                         size_t err_len);
/* The same into dst (count floats), one incremental blob read: no copy,
 * no allocation (raw_frames or pure). */
int fg_edb_read_take_blob(fg_edb *db, const char *table, int64_t take_id, size_t count, float *dst, char *err,
                          size_t err_len);
/* Coefficient sequences of every take of an emotion (ordered by take id):
 * one malloc'd block; takes[i].coeffs points into *block. */
typedef struct fg_edb_coeffs {
    int64_t take_id;
    size_t frames;
    const float *coeffs; /* frames × FG_EDB_PCA_DIMS                     */
} fg_edb_coeffs;
int fg_edb_get_emotion_coeffs(fg_edb *db, int emotion, fg_edb_coeffs **takes, size_t *n, float **block, char *err,
                              size_t err_len);

int fg_edb_put_pure(fg_edb *db, int64_t take_id, size_t frames, const float *data, size_t count, char *err,
                    size_t err_len);
int fg_edb_put_coeffs(fg_edb *db, int64_t take_id, size_t frames, size_t dims, const float *data, char *err,
                      size_t err_len);
/* Simulation ground truth: time_map (frames doubles: neutral-take time of
 * each frame), au (frames × au_count floats), head (frames × 12 floats:
 * row-major R then t).  Any may be NULL on read if absent. */
int fg_edb_put_truth(fg_edb *db, int64_t take_id, size_t frames, const double *time_map, const float *au,
                     size_t au_count, const float *head, char *err, size_t err_len);
int fg_edb_get_truth(fg_edb *db, int64_t take_id, size_t frames, size_t au_count, double **time_map, float **au,
                     float **head, char *err, size_t err_len);

int fg_edb_put_reference(fg_edb *db, int64_t take_id, size_t frame, const float *pos, size_t markers, char *err,
                         size_t err_len);
int fg_edb_get_reference(fg_edb *db, int64_t *take_id, size_t *frame, float *pos, size_t markers, char *err,
                         size_t err_len);

int fg_edb_put_model(fg_edb *db, const fg_edb_model *m, char *err, size_t err_len);
/* FG_EINVAL with a message naming the emotion if it has no model. */
int fg_edb_get_model(fg_edb *db, int emotion, fg_edb_model *m, char *err, size_t err_len);
void fg_edb_model_free(fg_edb_model *m);

/* The sampler's row for an emotion (see the schema above). */
typedef struct fg_edb_sampler {
    int emotion;
    size_t patch, boundary; /* the options candidate_order was made for   */
    size_t bucket_items;    /* and its grid (FG_SAMPLER_BUCKET_ITEMS)      */
    size_t take_count;
    int64_t *take_ids; /* ascending                                   */
    size_t *take_frames;
    size_t frames;     /* sum of take_frames                          */
    float *coeffs;     /* frames × FG_EDB_PCA_DIMS, all finite        */
    size_t candidates; /* 0: no stored order                          */
    uint32_t *order;   /* in the same block as coeffs (freed with it) */
} fg_edb_sampler;
int fg_edb_put_sampler(fg_edb *db, const fg_edb_sampler *x, char *err, size_t err_len);
/* Sizes, take list and finiteness checked; the order is checked by
 * fg_sampler_create_ordered.  FG_EINVAL naming the emotion if absent. */
int fg_edb_get_sampler(fg_edb *db, int emotion, fg_edb_sampler *x, char *err, size_t err_len);
void fg_edb_sampler_free(fg_edb_sampler *x);

/* Cheap check for a node's validate(): opens read-only, verifies what
 * fg_edb_open does and that the file is built; bit e of *models is set
 * for every emotion with a PCA model, of *samplers with a sampler index. */
int fg_edb_probe(const char *path, unsigned *models, unsigned *samplers, char *err, size_t err_len);
/* The same checks on a database already open. */
int fg_edb_probe_open(fg_edb *db, unsigned *models, unsigned *samplers, char *err, size_t err_len);

/* What a build is made from, as one line: the takes' count, largest id,
 * frame total and a hash of every take row (id, emotion, sentence, fps,
 * frames, markers).  `db build` stores it as meta build.takes. */
int fg_edb_takes_fingerprint(fg_edb *db, char *buf, size_t len, char *err, size_t err_len);
/* FG_OK if the file's derived tables were built from exactly the takes it
 * holds now (a file built before the record existed passes); FG_EINVAL
 * naming both fingerprints and how to rebuild otherwise. */
int fg_edb_check_built_takes(fg_edb *db, char *err, size_t err_len);

/* Remove everything `db build` derives (so build can run again). */
int fg_edb_clear_processed(fg_edb *db, char *err, size_t err_len);
/* 1 if the database has been built (has a reference frame and models). */
int fg_edb_is_built(fg_edb *db);

/* Integrity check: PRAGMA integrity_check, schema version, every blob the
 * right size and finite where it must be.  Problems are written to `out`
 * one per line (prefixed with the path); returns their number, or a
 * negative code if the file could not be checked at all (err set). */
int fg_edb_check(const char *path, void (*out)(void *ctx, const char *line), void *ctx, char *err, size_t err_len);

#endif
