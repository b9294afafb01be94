/* libFuzzer target over the expression database reader: the input is a
 * whole SQLite file (seed: tests/fuzz/seeds/db/tiny.db, 512-byte pages,
 * so most mutations damage one page of one table), written to a private
 * temporary file and read as every reader does: `db check`, the sampler's
 * probe (a node's validate), and its open: meta, markers, takes, the
 * reference frame, each emotion's model and sampler index, the sampler made
 * from the stored order (or sorted), and one short synthesis.  Anything the
 * file says is untrusted: it must come out as an error, never a crash, a
 * sanitizer report, a leak or a runaway allocation. */
#define _GNU_SOURCE
#include <facegraph/plugin.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fg_edb.h"
#include "fg_sampler.h"

static char path[64];
static int fd = -1;

static void remove_all(void) {
    static const char *const suffix[] = {"", "-journal", "-wal", "-shm"};
    char p[96];
    for (int i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s%s", path, suffix[i]);
        unlink(p);
    }
}

static int write_input(const uint8_t *data, size_t size) {
    if (fd < 0) {
        const char *dir = getenv("TMPDIR");
        snprintf(path, sizeof path, "%.40s/fgfuzzdbXXXXXX", dir && dir[0] ? dir : "/tmp");
        if ((fd = mkstemp(path)) < 0) abort();
        atexit(remove_all);
    }
    /* A journal or WAL left by the previous input must not leak into
     * this one. */
    char p[96];
    snprintf(p, sizeof p, "%s-journal", path);
    unlink(p);
    snprintf(p, sizeof p, "%s-wal", path);
    unlink(p);
    snprintf(p, sizeof p, "%s-shm", path);
    unlink(p);
    if (ftruncate(fd, 0) != 0) abort();
    size_t off = 0;
    while (off < size) {
        ssize_t n = pwrite(fd, data + off, size - off, (off_t)off);
        if (n <= 0) abort();
        off += (size_t)n;
    }
    return 0;
}

static void ignore_line(void *ctx, const char *line) {
    (void)ctx;
    (void)line;
}

/* What the sampler node's open does with one emotion. */
static void sample_emotion(fg_edb *db, int emotion) {
    char err[FG_EMSG_LEN] = "";
    fg_edb_model mdl;
    if (fg_edb_get_model(db, emotion, &mdl, err, sizeof err) == 0) fg_edb_model_free(&mdl);
    fg_edb_sampler sx;
    if (fg_edb_get_sampler(db, emotion, &sx, err, sizeof err)) return;
    fg_sampler_take *st = calloc(sx.take_count + 1, sizeof *st);
    if (st) {
        for (size_t i = 0, off = 0; i < sx.take_count; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
            st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
        fg_sampler_opts so = {FG_SAMPLER_DEFAULT_PATCH, FG_SAMPLER_DEFAULT_BOUNDARY, 0.1, 7, FG_SEARCH_INDEXED, 0};
        fg_sampler *s = NULL;
        int rc = sx.candidates && sx.patch == so.patch && sx.boundary == so.boundary &&
                         sx.bucket_items == FG_SAMPLER_BUCKET_ITEMS
                     ? fg_sampler_create_ordered(st, sx.take_count, FG_EDB_PCA_DIMS, &so, sx.order, sx.candidates, &s,
                                                 err, sizeof err)
                     : fg_sampler_create(st, sx.take_count, FG_EDB_PCA_DIMS, &so, &s, err, sizeof err);
        if (!rc) {
            float out[80 * FG_EDB_PCA_DIMS];
            fg_sampler_patch *pl = NULL;
            size_t np = 0;
            if (fg_sampler_run(s, 80, out, &pl, &np, err, sizeof err) == 0) free(pl);
            fg_sampler_destroy(s);
        }
        free(st);
    }
    fg_edb_sampler_free(&sx);
    fg_edb_coeffs *ct = NULL;
    float *block = NULL;
    size_t n = 0;
    if (fg_edb_get_emotion_coeffs(db, emotion, &ct, &n, &block, err, sizeof err) == 0) {
        free(ct);
        free(block);
    }
}

static void read_like_the_sampler(void) {
    char err[FG_EMSG_LEN] = "";
    fg_edb *db;
    if (fg_edb_open(path, 1, &db, err, sizeof err)) return;
    char buf[64];
    fg_edb_get_meta(db, "fps", buf, sizeof buf, err, sizeof err);
    fg_edb_markers m;
    memset(err, 0, sizeof err);
    if (fg_edb_get_markers(db, &m, err, sizeof err) == 0) {
        float *ref = malloc(m.count * 3 * sizeof *ref + 1);
        int64_t take;
        size_t frame;
        if (ref) fg_edb_get_reference(db, &take, &frame, ref, m.count, err, sizeof err);
        free(ref);
        fg_edb_markers_free(&m);
    }
    fg_edb_take *takes = NULL;
    size_t n = 0;
    if (fg_edb_list_takes(db, -1, &takes, &n, err, sizeof err) == 0) fg_edb_takes_free(takes, n);
    if (fg_edb_is_built(db) && fg_edb_check_built_takes(db, err, sizeof err) == 0)
        for (int e = 1; e < FG_EMOTION_COUNT; e++) sample_emotion(db, e);
    fg_edb_close(db);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    write_input(data, size);
    char err[FG_EMSG_LEN] = "";
    fg_edb_check(path, ignore_line, NULL, err, sizeof err);
    unsigned models, samplers;
    memset(err, 0, sizeof err);
    fg_edb_probe(path, &models, &samplers, err, sizeof err);
    read_like_the_sampler();
    return 0;
}
