/* Expression benchmark (issue targets at the paper's scale, 7 emotions x
 * 539 sentences, on a 2-core machine):
 *   1. `db simulate` + `db build` of the session: under 2 minutes;
 *   2. the sampler opening the database and synthesizing 10 s of one
 *      emotion: under 20 ms (median of several runs);
 *   3. the sampler's candidate search: the indexed search against a plain
 *      exhaustive scan in the same run (medians, ratio; outputs identical).
 * Usage: bench_expression [--sentences N] [--runs R] [--work DIR] [--db FILE]
 * (--db reuses an existing built database and skips step 1). */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_sampler.h"
#include "../bench_stats.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/* CPU seconds of this process and its finished children (the TTS runs in
 * child processes): on a shared machine the wall time alone says little. */
static double cpu_s(void) {
    struct rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    getrusage(RUSAGE_CHILDREN, &b);
    return a.ru_utime.tv_sec + a.ru_stime.tv_sec + b.ru_utime.tv_sec + b.ru_stime.tv_sec +
           (a.ru_utime.tv_usec + a.ru_stime.tv_usec + b.ru_utime.tv_usec + b.ru_stime.tv_usec) / 1e6;
}

/* Phases of one sampler evaluation (ms). */
enum { PH_OPEN, PH_READ, PH_INDEX, PH_SEARCH, PH_OUTPUT, PH_COUNT };
static const char *const phase_names[PH_COUNT] = {"open (schema, meta, model)", "read (one sampler row)",
                                                  "index (stored order, checked)", "search + cross-fade",
                                                  "output (basis x coefficients)"};

/* The sampler node's work without the host: open read-only, read the
 * emotion's model and sampler row, index (from the stored order, or by
 * sorting when `sort`), synthesize `frames`, and expand the coefficients
 * into marker space as a consumer of the motion would. */
static int sample_once(const char *path, int emotion, int search, int sort, size_t frames, uint64_t seed,
                       float *out, size_t *candidates, double ph[PH_COUNT], fg_eerr *err) {
    double t0 = now_ms();
    fg_edb *db;
    int rc = fg_edb_open(path, 1, &db, err);
    if (rc) return rc;
    fg_edb_model mdl;
    fg_edb_sampler sx;
    fg_sampler_take *st = NULL;
    fg_sampler *s = NULL;
    fg_sampler_patch *pl = NULL;
    float *pos = NULL;
    size_t np;
    char fps[32];
    memset(&mdl, 0, sizeof mdl);
    memset(&sx, 0, sizeof sx);
    if ((rc = fg_edb_get_meta(db, "fps", fps, sizeof fps, err)) || (rc = fg_edb_get_model(db, emotion, &mdl, err)))
        goto done;
    double t1 = now_ms();
    if ((rc = fg_edb_get_sampler(db, emotion, &sx, err))) goto done;
    fg_edb_close(db);
    db = NULL;
    double t2 = now_ms();
    st = calloc(sx.take_count + 1, sizeof *st);
    if (!st) { rc = FG_ENOMEM; goto done; }
    for (size_t i = 0, off = 0; i < sx.take_count; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
        st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
    fg_sampler_opts o = {FG_SAMPLER_DEFAULT_PATCH, FG_SAMPLER_DEFAULT_BOUNDARY, 0.1, seed, search};
    rc = sort ? fg_sampler_create(st, sx.take_count, FG_EDB_PCA_DIMS, &o, &s, err)
              : fg_sampler_create_ordered(st, sx.take_count, FG_EDB_PCA_DIMS, &o, sx.order, sx.candidates, &s, err);
    if (rc) goto done;
    *candidates = fg_sampler_candidates(s);
    double t3 = now_ms();
    if ((rc = fg_sampler_run(s, frames, out, &pl, &np, err))) goto done;
    double t4 = now_ms();
    /* What the mixer downstream does with it: mean + coefficients x basis. */
    size_t D = mdl.dims;
    pos = malloc(frames * D * sizeof *pos);
    if (!pos) { rc = FG_ENOMEM; goto done; }
    for (size_t f = 0; f < frames; f++) {
        float *x = pos + f * D;
        memcpy(x, mdl.mean, D * sizeof *x);
        for (size_t k = 0; k < FG_EDB_PCA_DIMS; k++) {
            float c = out[f * FG_EDB_PCA_DIMS + k];
            const float *b = mdl.basis + k * D;
            for (size_t d = 0; d < D; d++) x[d] += c * b[d];
        }
    }
    double t5 = now_ms();
    double v[PH_COUNT] = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4};
    memcpy(ph, v, sizeof v);
done:
    free(pos);
    free(pl);
    fg_sampler_destroy(s);
    free(st);
    fg_edb_sampler_free(&sx);
    fg_edb_model_free(&mdl);
    fg_edb_close(db);
    return rc;
}

int main(int argc, char **argv) {
    size_t sentences = 539, runs = 7;
    const char *work = "/tmp", *dbarg = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--sentences") == 0 && i + 1 < argc) sentences = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--work") == 0 && i + 1 < argc) work = argv[++i];
        else if (strcmp(argv[i], "--db") == 0 && i + 1 < argc) dbarg = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--sentences N] [--runs R] [--work DIR] [--db FILE]\n", argv[0]);
            return 2;
        }
    }
    if (sentences < 1 || runs < 1) { fprintf(stderr, "bench_expression: N and R must be positive\n"); return 2; }
    char path[1024];
    fg_eerr err = {{0}};
    if (dbarg) {
        snprintf(path, sizeof path, "%s", dbarg);
    } else {
        snprintf(path, sizeof path, "%s/bench-expression-%ld.db", work, (long)getpid());
        remove(path);
        fg_esim_opts o;
        fg_esim_defaults(&o);
        o.sentences = sentences;
        double t0 = now_ms(), c0 = cpu_s();
        if (fg_esim_run(path, &o, &err)) { fprintf(stderr, "simulate: %s\n", err.msg); return 1; }
        double t1 = now_ms(), c1 = cpu_s();
        fg_ebuild_report rep;
        if (fg_ebuild_run(path, NULL, &rep, &err)) { fprintf(stderr, "build: %s\n", err.msg); remove(path); return 1; }
        double t2 = now_ms(), c2 = cpu_s();
        printf("session: 7 emotions x %zu sentences (%zu frames of happy)\n", sentences, rep.frames[1]);
        printf("db simulate          %9.1f s wall %9.1f s CPU\n", (t1 - t0) / 1e3, c1 - c0);
        printf("db build             %9.1f s wall %9.1f s CPU\n", (t2 - t1) / 1e3, c2 - c1);
        printf("simulate + build     %9.1f s wall %9.1f s CPU   (target at 539 sentences: < 120 s wall)\n",
               (t2 - t0) / 1e3, c2 - c0);
        printf("PCA variance (5 PCs):");
        for (int e = 1; e < FG_EMOTION_COUNT; e++) printf(" %s %.1f %%", fg_emotion_names[e], 100 * rep.covered[e]);
        printf("\n");
    }
    /* 10 s of happy at the database's 100 fps. */
    const size_t frames = 1001;
    float *a = malloc(frames * FG_EDB_PCA_DIMS * sizeof *a), *b = malloc(frames * FG_EDB_PCA_DIMS * sizeof *b);
    double *ti = malloc(runs * sizeof *ti), *te = malloc(runs * sizeof *te), *ts = malloc(runs * sizeof *ts);
    double *phr = malloc(runs * PH_COUNT * sizeof *phr), *col = malloc(runs * sizeof *col);
    if (!a || !b || !ti || !te || !ts || !phr || !col) return 1;
    size_t cand = 0;
    int identical = 1;
    double ph[PH_COUNT], pe[PH_COUNT], ps[PH_COUNT];
    /* One warm-up each (page cache), then alternate so load drifts hit all. */
    if (sample_once(path, 1, FG_SEARCH_INDEXED, 0, frames, 1, a, &cand, ph, &err) ||
        sample_once(path, 1, FG_SEARCH_EXHAUSTIVE, 0, frames, 1, b, &cand, pe, &err)) {
        fprintf(stderr, "sampler: %s\n", err.msg);
        return 1;
    }
    double c0 = cpu_s();
    for (size_t r = 0; r < runs; r++) {
        double t0 = now_ms();
        sample_once(path, 1, FG_SEARCH_INDEXED, 0, frames, 100 + r, a, &cand, ph, &err);
        double t1 = now_ms();
        sample_once(path, 1, FG_SEARCH_EXHAUSTIVE, 0, frames, 100 + r, b, &cand, pe, &err);
        double t2 = now_ms();
        identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        sample_once(path, 1, FG_SEARCH_INDEXED, 1, frames, 100 + r, b, &cand, ps, &err);
        double t3 = now_ms();
        identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        ti[r] = t1 - t0;
        te[r] = t2 - t1;
        ts[r] = t3 - t2;
        memcpy(phr + r * PH_COUNT, ph, sizeof ph);
    }
    double cpu_run = (cpu_s() - c0) / (double)runs * 1e3;
    double mi = bench_median(ti, runs), me = bench_median(te, runs), ms = bench_median(ts, runs);
    printf("sampler: open + 10 s of happy, %zu candidate patches, median of %zu runs\n", cand, runs);
    for (int k = 0; k < PH_COUNT; k++) {
        for (size_t r = 0; r < runs; r++) col[r] = phr[r * PH_COUNT + k];
        printf("  %-30s %8.2f ms\n", phase_names[k], bench_median(col, runs));
    }
    printf("  indexed search, total          %8.2f ms   (target: < 20 ms)\n", mi);
    printf("  same, index sorted at open     %8.2f ms   (no stored order)\n", ms);
    printf("  exhaustive search, total       %8.2f ms\n", me);
    printf("  ratio exhaustive/indexed %.1fx, outputs %s; CPU %.1f ms per round of the three\n", me / mi,
           identical ? "identical" : "DIFFER", cpu_run);
    /* The candidate search alone: both samplers built once from the same
     * sequences, then only fg_sampler_run timed. */
    {
        fg_edb *db;
        fg_edb_sampler sx;
        if (fg_edb_open(path, 1, &db, &err) || fg_edb_get_sampler(db, 1, &sx, &err)) {
            fprintf(stderr, "sampler: %s\n", err.msg);
            return 1;
        }
        fg_edb_close(db);
        size_t nct = sx.take_count;
        fg_sampler_take *st = calloc(nct + 1, sizeof *st);
        for (size_t i = 0, off = 0; st && i < nct; off += sx.take_frames[i++] * FG_EDB_PCA_DIMS)
            st[i] = (fg_sampler_take){sx.take_ids[i], sx.take_frames[i], sx.coeffs + off};
        fg_sampler *si, *se;
        fg_sampler_opts oi = {FG_SAMPLER_DEFAULT_PATCH, FG_SAMPLER_DEFAULT_BOUNDARY, 0.1, 1, FG_SEARCH_INDEXED},
                        oe = oi;
        oe.search = FG_SEARCH_EXHAUSTIVE;
        if (!st || fg_sampler_create(st, nct, FG_EDB_PCA_DIMS, &oi, &si, &err) ||
            fg_sampler_create(st, nct, FG_EDB_PCA_DIMS, &oe, &se, &err)) {
            fprintf(stderr, "sampler: %s\n", err.msg);
            return 1;
        }
        size_t np, fallbacks = 0, patches = 0;
        for (size_t r = 0; r < runs; r++) {
            fg_sampler_patch *pl;
            double t0 = now_ms();
            fg_sampler_run(si, frames, a, &pl, &np, &err);
            double t1 = now_ms();
            for (size_t q = 1; q < np; q++) fallbacks += (size_t)pl[q].fallback;
            patches += np - 1;
            free(pl);
            fg_sampler_run(se, frames, b, &pl, &np, &err);
            double t2 = now_ms();
            free(pl);
            ti[r] = t1 - t0;
            te[r] = t2 - t1;
            identical &= memcmp(a, b, frames * FG_EDB_PCA_DIMS * sizeof *a) == 0;
        }
        double si_ms = bench_median(ti, runs), se_ms = bench_median(te, runs);
        printf("candidate search only (10 s, %zu patches per run, %.0f %% fallbacks):\n", np,
               patches ? 100.0 * (double)fallbacks / (double)patches : 0.0);
        printf("  indexed            %9.2f ms\n  exhaustive         %9.2f ms\n  ratio %.1fx, outputs %s\n", si_ms,
               se_ms, se_ms / si_ms, identical ? "identical" : "DIFFER");
        fg_sampler_destroy(si);
        fg_sampler_destroy(se);
        free(st);
        fg_edb_sampler_free(&sx);
    }
    free(ts); free(phr); free(col);
    free(a); free(b); free(ti); free(te);
    if (!dbarg) remove(path);
    return identical ? 0 : 1;
}
