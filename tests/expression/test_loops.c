/* The sampler's output never cycles: for each emotion of a simulated
 * database, 10 seeds × 60 s sampled as the node does (stored order, the
 * node's exclusion window), and no stretch of 100 frames or more in which
 * every frame equals the frame p earlier (p = 1..100) within 1e-6 of the
 * signal's RMS.  Playing a stretch of the database once is no cycle.
 *
 * Usage: test_expr_loops WORK_DIR SOURCE_DIR [DB]: simulates a small
 * session into WORK_DIR, or samples DB (e.g. the default database). */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_check.h"
#include "fg_sampler.h"

enum { MAX_PERIOD = 100, MIN_STRETCH = 100, SEEDS = 10, SECONDS = 60 };

/* The longest stretch of frames each equal to the frame `p` earlier, over
 * p = 1..MAX_PERIOD (its period in *period). */
static size_t longest_cycle(const float *x, size_t frames, size_t dims, size_t *period) {
    double ss = 0;
    for (size_t i = 0; i < frames * dims; i++) ss += (double)x[i] * x[i];
    double tol = 1e-6 * sqrt(ss / (double)(frames * dims));
    size_t longest = 0;
    *period = 0;
    for (size_t p = 1; p <= MAX_PERIOD && p < frames; p++) {
        size_t run = 0;
        for (size_t f = p; f < frames; f++) {
            size_t j = 0;
            while (j < dims && fabs((double)x[f * dims + j] - x[(f - p) * dims + j]) <= tol) j++;
            run = j == dims ? run + 1 : 0;
            if (run > longest) {
                longest = run;
                *period = p;
            }
        }
    }
    return longest;
}

/* The detector itself: a smooth signal with one 80-frame cycle repeated
 * for 150 frames is found; the same signal without it is not. */
static void check_detector(void) {
    enum { F = 1000, DIMS = 3 };
    static float x[F * DIMS];
    for (size_t f = 0; f < F; f++)
        for (size_t j = 0; j < DIMS; j++)
            x[f * DIMS + j] = (float)sin(0.0123 * (double)f * (double)(j + 1) + 0.1 * (double)f * 1e-3 * (double)f);
    size_t p, n = longest_cycle(x, F, DIMS, &p);
    CHECK(n < MIN_STRETCH, "detector: a cycle of %zu frames (period %zu) in a signal without one", n, p);
    for (size_t f = 500; f < 650; f++) memcpy(x + f * DIMS, x + (f - 80) * DIMS, DIMS * sizeof *x);
    n = longest_cycle(x, F, DIMS, &p);
    CHECK(n >= 150 && p == 80, "detector: %zu frames, period %zu (want >= 150, 80)", n, p);
}

static void simulate(const char *path) {
    remove(path);
    fg_esim_opts o;
    fg_esim_defaults(&o);
    o.sentences = 8;
    o.seed = 1;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_esim_run(path, &o, err, sizeof err) == 0, "simulate: %s", err);
    fg_ebuild_report rep;
    REQUIRE(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "build: %s", err);
}

int main(int argc, char **argv) {
    REQUIRE(argc >= 2, "usage: test_expr_loops WORK_DIR SOURCE_DIR [DB]");
    check_detector();
    char path[1024];
    if (argc >= 4) snprintf(path, sizeof path, "%s", argv[3]);
    else {
        snprintf(path, sizeof path, "%s/loops.db", argv[1]);
        simulate(path);
    }
    fg_edb *db;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_edb_open(path, 1, &db, err, sizeof err) == 0, "%s", err);
    char fbuf[32];
    REQUIRE(fg_edb_get_meta(db, "fps", fbuf, sizeof fbuf, err, sizeof err) == 0, "%s", err);
    double fps = atof(fbuf);
    size_t frames = (size_t)(SECONDS * fps) + 1, cycling = 0, runs = 0, fallbacks = 0, patches = 0, seams = 0;
    double seam = 0; /* boundary RMS distance / RMS of the query, summed */
    float *out = malloc(frames * FG_EDB_PCA_DIMS * sizeof *out);
    for (int e = 1; e < FG_EMOTION_COUNT; e++) {
        fg_edb_sampler sx;
        REQUIRE(fg_edb_get_sampler(db, e, &sx, err, sizeof err) == 0, "%s", err);
        fg_sampler_take *st = calloc(sx.take_count, sizeof *st);
        for (size_t i = 0, off = 0; i < sx.take_count; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
            st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
        size_t emotion_cycling = 0;
        for (uint64_t seed = 1; seed <= SEEDS; seed++) {
            fg_sampler_opts o = {FG_SAMPLER_DEFAULT_PATCH,
                                 FG_SAMPLER_DEFAULT_BOUNDARY,
                                 0.1,
                                 seed,
                                 FG_SEARCH_INDEXED,
                                 (size_t)lround(FG_SAMPLER_RECENT_SECONDS * fps)};
            fg_sampler *s;
            REQUIRE(fg_sampler_create_ordered(st, sx.take_count, FG_EDB_PCA_DIMS, &o, sx.order, sx.candidates, &s, err,
                                              sizeof err) == 0,
                    "%s", err);
            fg_sampler_patch *pl;
            size_t np;
            REQUIRE(fg_sampler_run(s, frames, out, &pl, &np, err, sizeof err) == 0, "%s", err);
            for (size_t i = 1; i < np; i++) {
                fallbacks += (size_t)pl[i].fallback;
                if (pl[i].distance >= 0) {
                    seam += pl[i].distance;
                    seams++;
                }
            }
            patches += np - 1;
            size_t p, n = longest_cycle(out, frames, FG_EDB_PCA_DIMS, &p);
            if (n >= MIN_STRETCH) {
                printf("%s seed %d: cycles for %zu frames with period %zu\n", fg_emotion_names[e], (int)seed, n, p);
                emotion_cycling++;
            }
            runs++;
            free(pl);
            fg_sampler_destroy(s);
        }
        cycling += emotion_cycling;
        free(st);
        fg_edb_sampler_free(&sx);
    }
    fg_edb_close(db);
    free(out);
    printf("%zu of %zu runs of %d s cycle; fallback used %zu of %zu patches; mean boundary distance %.4f\n", cycling,
           runs, SECONDS, fallbacks, patches, seams ? seam / (double)seams : 0);
    CHECK(cycling == 0, "%zu of %zu runs cycle", cycling, runs);
    TEST_DONE();
}
