/* bench_deform: the face stages on the default head, medians of repeated
 * runs, each against its target and, for evaluation, against a
 * baseline measured in the same run.
 *
 * (a) Building the vertex-space motion of a three-region clip: the mixer's
 *     fields and masked motion, the deformer's weights (surface distances)
 *     and the deformed shapes of 3 regions x (5 PCs + mean) and 6 viseme
 *     parameters, as fg.face.mixer/1 and fg.face.deformer/1 do it.  Inputs
 *     look like the sampler's and the viseme spline's: smooth shapes over
 *     the marker positions, smooth weights over time.  Reported with the
 *     weights built (first run of a graph) and with them cached (the
 *     deformer keeps them while the mesh and params are unchanged, e.g. in
 *     the editor).  Target: under 20 ms for 10 s at 100 fps.  Each
 *     phase's median CPU time and page faults are listed (on a virtual
 *     machine the first touch of a fresh page can cost ~10 us), and the
 *     process's first run apart: all its memory fresh, as in a one-shot
 *     `facegraph run`.
 * (b) Evaluating every frame's vertex positions from that motion, frame
 *     by frame as the renderer, player and exporters do it
 *     (fg_raster_eval_motion: base + weights x shapes), against one
 *     OpenBLAS sgemm of the same size (frames x shapes x 3*vertices).
 *     Target: at least 0.5x the sgemm's speed.
 *
 * One thread (OpenBLAS too).  Times are reported twice: wall clock and the
 * thread's CPU time; on a shared machine the CPU time is the figure that
 * means "one core", the wall time also counts waiting for it.
 *
 * usage: bench_deform [frames] [runs]      (default 1000 frames, 9 runs) */
#define _GNU_SOURCE /* clock_gettime, RUSAGE_THREAD */
#include "default_head_mesh.h"
#include "fg_deform.h"
#include "fg_layout.h"
#include "fg_mix.h"
#include "fg_raster.h"

#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include "../bench_stats.h"

#define REGIONS 3
#define PCS 6     /* 5 PCA components + the mean shape (weight 1) */
#define VISEMES 6 /* viseme parameters of the speech motion */

static double clock_s(clockid_t id) {
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Wall and CPU time of one timed section. */
typedef struct stopwatch {
    double wall, cpu;
} stopwatch;

static stopwatch sw_start(void) {
    stopwatch s = {clock_s(CLOCK_MONOTONIC), clock_s(CLOCK_THREAD_CPUTIME_ID)};
    return s;
}

static void sw_stop(stopwatch s, double *wall, double *cpu) {
    *wall = clock_s(CLOCK_MONOTONIC) - s.wall;
    *cpu = clock_s(CLOCK_THREAD_CPUTIME_ID) - s.cpu;
}

/* Deterministic xorshift in [-1, 1). */
static double rnd(unsigned long long *s) {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) / (double)(1ull << 52) - 1.0;
}

/* A marker-space motion of `n` smooth shapes (sums of a few waves over the
 * marker positions, a few mm) and weights drifting smoothly over `frames`. */
static fg_motion make_motion(const fg_mesh *m, size_t n, size_t frames, int with_mean, unsigned long long seed) {
    size_t K = m->marker_count;
    fg_motion q;
    memset(&q, 0, sizeof q);
    q.space = FG_SPACE_MARKERS;
    q.fps = 100;
    q.frames = frames;
    q.shape_count = n;
    q.dim = 3 * K;
    float *s = malloc(n * 3 * K * sizeof *s), *w = malloc((frames ? frames : 1) * n * sizeof *w);
    for (size_t j = 0; j < n; j++) {
        double a[6];
        for (int i = 0; i < 6; i++) a[i] = rnd(&seed);
        for (size_t k = 0; k < K; k++) {
            const float *p = m->marker_pos + 3 * k;
            for (int c = 0; c < 3; c++)
                s[j * 3 * K + 3 * k + c] =
                    (float)(2.0 * a[c] * sin(p[0] / (25.0 + 10 * a[3]) + p[1] / (30.0 + 10 * a[4]) + 2 * a[5] + c));
        }
    }
    double v[64] = {0};
    for (size_t f = 0; f < frames; f++)
        for (size_t j = 0; j < n; j++) {
            v[j] = 0.97 * v[j] + 0.05 * rnd(&seed);
            w[f * n + j] = (with_mean && j == n - 1) ? 1.0f : (float)(3.0 * v[j]);
        }
    q.shapes = s;
    q.weights = w;
    return q;
}

typedef struct arena {
    void **p;
    size_t n;
} arena;

static void *arena_alloc(void *ctx, size_t bytes) {
    arena *a = ctx;
    void **np = realloc(a->p, (a->n + 1) * sizeof *np);
    if (!np) return NULL;
    a->p = np;
    void *m = calloc(1, bytes ? bytes : 1);
    if (m) a->p[a->n++] = m;
    return m;
}

static void arena_free(arena *a) {
    for (size_t i = 0; i < a->n; i++) free(a->p[i]);
    free(a->p);
    a->p = NULL;
    a->n = 0;
}

/* CPU time and page faults per phase of one run of (a), to see where the
 * time goes. */
enum {
    PH_FIELDS,                              /* mixer: per-vertex region weights and marker masks          */
    PH_MIX,                                 /* mixer: the masked marker-space motion                      */
    PH_BUILD,                               /* deformer build: FG_DEFORM_PHASES sub-phases from here      */
    PH_ALLOC = PH_BUILD + FG_DEFORM_PHASES, /* the output motion's buffers   */
    PH_REGION,                              /* region shapes (renormalised per region, times w_r)         */
    PH_SPEECH,                              /* speech shapes                                              */
    PH_WCOPY,                               /* weights over time into the output                          */
    PH_FREE,                                /* freeing the previous run's buffers (and weights)           */
    PH_COUNT
};
static const char *const phase_name[PH_COUNT] = {
    "mixer fields",     "mixer motion",     "build: check", "build: graph", "build: distances",
    "build: W eq. (2)", "build: normalise", "build: frees", "output alloc", "region shapes",
    "speech shapes",    "weights copy",     "frees",
};

typedef struct phases {
    double cpu[PH_COUNT];
    long faults[PH_COUNT];
} phases;

typedef struct mark {
    double cpu;
    long faults;
} mark;

static mark mark_now(void) {
    struct rusage ru;
    mark k = {clock_s(CLOCK_THREAD_CPUTIME_ID), getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_minflt : 0};
    return k;
}

/* Books the time since *k to phase p and restarts *k. */
static void lap(phases *ph, int p, mark *k) {
    mark now = mark_now();
    ph->cpu[p] += now.cpu - k->cpu;
    ph->faults[p] += now.faults - k->faults;
    *k = now;
}

/* One run of (a).  build: 1 = build the deformer's weights too.  Fills
 * *out (vertex space) with shapes and weights from the arena, and *ph. */
static int build_motion(const fg_mesh *m, const fg_layout_tree *t, const fg_motion *const *regions,
                        const fg_motion *speech, fg_deform_weights *dw, int build, arena *a, fg_motion *out,
                        phases *ph) {
    size_t V = m->vertex_count, K = m->marker_count, R = t->region_count;
    char err[300];
    mark k = mark_now();
    float *vw = arena_alloc(a, V * R * sizeof(float)), *keep = arena_alloc(a, K * R * sizeof(float));
    if (!vw || !keep || fg_mix_fields(t, m, vw, keep, err, sizeof err)) return -1;
    lap(ph, PH_FIELDS, &k);
    fg_motion mixed;
    memset(&mixed, 0, sizeof mixed);
    if (fg_mix_motion(t, m, keep, regions, &mixed, arena_alloc, a, err, sizeof err)) return -1;
    lap(ph, PH_MIX, &k);
    if (build) {
        fg_deform_build_times bt;
        memset(&bt, 0, sizeof bt);
        if (fg_deform_build_timed(m, 1.0, FG_DEFORM_DEFAULT_P_MM * m->mesh_scale,
                                  FG_DEFORM_DEFAULT_RADIUS_MM * m->mesh_scale,
                                  FG_DEFORM_DEFAULT_FADE_MM * m->mesh_scale, dw, err, sizeof err, &bt)) {
            fprintf(stderr, "bench_deform: %s\n", err);
            return -1;
        }
        for (int i = 0; i < FG_DEFORM_PHASES; i++) {
            ph->cpu[PH_BUILD + i] = bt.cpu[i];
            ph->faults[PH_BUILD + i] = bt.faults[i];
        }
        k = mark_now();
    }
    size_t Je = mixed.shape_count, Js = speech->shape_count, J = Je + Js, F = mixed.frames;
    memset(out, 0, sizeof *out);
    out->space = FG_SPACE_VERTICES;
    out->fps = 100;
    out->frames = F;
    out->shape_count = J;
    out->dim = 3 * V;
    float *shapes = arena_alloc(a, J * 3 * V * sizeof(float)), *weights = arena_alloc(a, F * J * sizeof(float));
    if (!shapes || !weights) return -1;
    float *vkeep = arena_alloc(a, K * R * sizeof(float));
    if (!vkeep) return -1;
    lap(ph, PH_ALLOC, &k);
    fg_mix_keep_from_weights(m, vw, R, vkeep);
    if (fg_deform_region_shapes(dw, mixed.shapes, Je, vw, R, mixed.shape_region, vkeep, shapes)) return -1;
    lap(ph, PH_REGION, &k);
    fg_deform_shapes(dw, speech->shapes, Js, NULL, 0, NULL, shapes + Je * 3 * V);
    lap(ph, PH_SPEECH, &k);
    for (size_t f = 0; f < F; f++) {
        memcpy(weights + f * J, mixed.weights + f * Je, Je * sizeof(float));
        memcpy(weights + f * J + Je, speech->weights + f * Js, Js * sizeof(float));
    }
    lap(ph, PH_WCOPY, &k);
    out->shapes = shapes;
    out->weights = weights;
    return 0;
}

/* Median CPU milliseconds and page faults of each phase over `runs`. */
/* Every frame's positions into out (F rows of 3V), one call per frame as
 * the renderer, player and exporters make them. */
static int eval_frames(const fg_motion *vm, const float *base, size_t V, size_t F, float *out) {
    char err[256];
    for (size_t f = 0; f < F; f++)
        if (fg_raster_eval_motion(vm, base, V, f, out + f * 3 * V, err, sizeof err)) {
            fprintf(stderr, "bench_deform: frame %zu: %s\n", f, err);
            return 1;
        }
    return 0;
}

static void print_phases(const char *title, const phases *ph, long runs, int build) {
    double *col = malloc((size_t)runs * sizeof *col), total = 0;
    printf("    %s, median per phase:      CPU ms   page faults\n", title);
    for (int p = 0; p < PH_COUNT; p++) {
        if (!build && p >= PH_BUILD && p < PH_BUILD + FG_DEFORM_PHASES) continue;
        for (long i = 0; i < runs; i++) col[i] = ph[i].cpu[p];
        double md = bench_median(col, (size_t)runs) * 1e3;
        for (long i = 0; i < runs; i++) col[i] = (double)ph[i].faults[p];
        double mf = bench_median(col, (size_t)runs);
        total += md;
        printf("      %-18s %15.2f %10.0f\n", phase_name[p], md, mf);
    }
    printf("      %-18s %15.2f\n", "(sum of medians)", total);
    free(col);
}

int main(int argc, char **argv) {
    long frames = argc > 1 ? atol(argv[1]) : 1000, runs = argc > 2 ? atol(argv[2]) : 9;
    if (frames < 1 || frames > 100000 || runs < 1 || runs > 1000) {
        fprintf(stderr, "usage: bench_deform [frames 1..100000] [runs 1..1000]\n");
        return 2;
    }
    fg_head_mesh hm;
    fg_mesh m;
    if (default_head(&hm, &m)) {
        fprintf(stderr, "bench_deform: cannot build the default head\n");
        return 1;
    }
    fg_layout_tree t;
    char path[128], msg[300];
    if (fg_layout_parse("\"left_upperright_lowerright\"", "layout", &t, path, sizeof path, msg, sizeof msg)) {
        fprintf(stderr, "bench_deform: %s: %s\n", path, msg);
        return 1;
    }
    size_t F = (size_t)frames, V = m.vertex_count;
    fg_motion reg[REGIONS], speech = make_motion(&m, VISEMES, F, 0, 99);
    const fg_motion *in[REGIONS];
    for (int r = 0; r < REGIONS; r++) {
        reg[r] = make_motion(&m, PCS, F, 1, 1234567ull + 1000ull * (unsigned long long)r);
        in[r] = &reg[r];
    }
    printf("bench_deform: default head %zu vertices, %zu markers; %d regions x %d shapes + %d visemes, %zu frames "
           "at 100 fps, %ld runs\n",
           V, m.marker_count, REGIONS, PCS, VISEMES, F, runs);

    openblas_set_num_threads(1);

    /* (a) */
    double *ta = malloc((size_t)runs * sizeof(double)), *tc = malloc((size_t)runs * sizeof(double));
    double *ca = malloc((size_t)runs * sizeof(double)), *cc = malloc((size_t)runs * sizeof(double));
    fg_deform_weights dw;
    memset(&dw, 0, sizeof dw);
    arena a = {0};
    fg_motion vm;
    int rc = 0;
    phases *pa = calloc((size_t)runs, sizeof *pa), *pc = calloc((size_t)runs, sizeof *pc);
    for (long i = 0; i < runs && !rc; i++) {
        /* The frees are timed apart: the plugin's previous output is freed
         * by the host, its old weights when the mesh changes. */
        mark k = mark_now();
        fg_deform_free(&dw);
        arena_free(&a);
        lap(&pa[i], PH_FREE, &k);
        stopwatch w = sw_start();
        rc = build_motion(&m, &t, in, &speech, &dw, 1, &a, &vm, &pa[i]);
        sw_stop(w, &ta[i], &ca[i]);
    }
    for (long i = 0; i < runs && !rc; i++) {
        mark k = mark_now();
        arena_free(&a);
        lap(&pc[i], PH_FREE, &k);
        stopwatch w = sw_start();
        rc = build_motion(&m, &t, in, &speech, &dw, 0, &a, &vm, &pc[i]);
        sw_stop(w, &tc[i], &cc[i]);
    }
    if (rc) {
        fprintf(stderr, "bench_deform: building the motion failed\n");
        return 1;
    }
    size_t entries = dw.row[V];
    double ta0 = ta[0] * 1e3, ca0 = ca[0] * 1e3; /* before the medians sort them */
    double ma = bench_median(ta, (int)runs) * 1e3, mc = bench_median(tc, (int)runs) * 1e3;
    double mac = bench_median(ca, (int)runs) * 1e3, mcc = bench_median(cc, (int)runs) * 1e3;
    printf("(a) build the vertex motion (%zu shapes, %.1f markers per vertex), median wall / CPU:\n", vm.shape_count,
           (double)entries / V);
    printf("    deformer weights built:  %8.2f / %8.2f ms   target < 20 ms (CPU): %s, %.2fx the target\n", ma, mac,
           mac < 20 ? "met" : "NOT met", mac / 20);
    printf("    deformer weights cached: %8.2f / %8.2f ms   target < 20 ms (CPU): %s, %.2fx the target\n", mc, mcc,
           mcc < 20 ? "met" : "NOT met", mcc / 20);
    /* Run 0 is the process's first: all its memory fresh from the kernel,
     * as in a one-shot `facegraph run`.  Each first touch of a page costs a
     * fault, and on a virtual machine a fault can cost 10 us. */
    long faults0 = 0;
    for (int p = 0; p < PH_COUNT; p++) faults0 += pa[0].faults[p];
    printf("    first run (fresh process memory): %8.2f / %8.2f ms, %ld page faults (%.0f of them the output shapes)\n",
           ta0, ca0, faults0, (double)(pa[0].faults[PH_REGION] + pa[0].faults[PH_SPEECH]));
    print_phases("weights built", pa, runs, 1);
    print_phases("weights cached", pc, runs, 0);
    free(pa);
    free(pc);

    /* (b) */
    size_t J = vm.shape_count, D = vm.dim;
    float *out = malloc(F * D * sizeof(float));
    double *te = malloc((size_t)runs * sizeof(double)), *tg = malloc((size_t)runs * sizeof(double));
    double *ce = malloc((size_t)runs * sizeof(double)), *cg = malloc((size_t)runs * sizeof(double));
    if (!out || !te || !tg || !ce || !cg) {
        fprintf(stderr, "bench_deform: out of memory for %zu x %zu floats\n", F, D);
        return 1;
    }
    /* Touch the pages before timing (a zero fill after malloc may be
     * turned into calloc by the compiler, which touches nothing). */
    memset(out, 1, F * D * sizeof(float));
    for (long i = 0; i < runs; i++) {
        /* interleaved, so both sides see the same machine */
        stopwatch w = sw_start();
        if (eval_frames(&vm, m.positions, V, F, out)) return 1;
        sw_stop(w, &te[i], &ce[i]);
        w = sw_start();
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)F, (int)D, (int)J, 1.0f, vm.weights, (int)J,
                    vm.shapes, (int)D, 0.0f, out, (int)D);
        sw_stop(w, &tg[i], &cg[i]);
    }
    /* A spot check that the evaluation is the motion: frame F/2, vertex 0. */
    if (eval_frames(&vm, m.positions, V, F, out)) return 1;
    const float *mid = out + (F / 2) * D;
    double ref = m.positions[0];
    for (size_t j = 0; j < J; j++) ref += (double)vm.weights[(F / 2) * J + j] * vm.shapes[j * D];
    if (fabs(ref - mid[0]) > 1e-3 * (1 + fabs(ref))) {
        fprintf(stderr, "bench_deform: evaluation differs from the motion (%g vs %g)\n", mid[0], ref);
        return 1;
    }
    double me = bench_median(te, (int)runs) * 1e3, mg = bench_median(tg, (int)runs) * 1e3;
    double mec = bench_median(ce, (int)runs) * 1e3, mgc = bench_median(cg, (int)runs) * 1e3;
    double gflop = 2.0 * (double)F * (double)J * (double)D * 1e-9;
    printf("(b) evaluate %zu frames x %zu shapes x %zu values (%.2f GFLOP), median wall / CPU:\n", F, J, D, gflop);
    printf("    fg_raster_eval_motion, frame by frame:    %8.2f / %8.2f ms (%.1f GFLOP/s CPU)\n", me, mec,
           gflop / (mec * 1e-3));
    printf("    one OpenBLAS sgemm of the same size:      %8.2f / %8.2f ms (%.1f GFLOP/s CPU)\n", mg, mgc,
           gflop / (mgc * 1e-3));
    printf("    speed eval / sgemm: %.2f (CPU), %.2f (wall)   target >= 0.5: %s\n", mgc / mec, mg / me,
           mgc / mec >= 0.5 ? "met" : "NOT met");

    free(out);
    free(ta);
    free(tc);
    free(ca);
    free(cc);
    free(te);
    free(tg);
    free(ce);
    free(cg);
    arena_free(&a);
    fg_deform_free(&dw);
    for (int r = 0; r < REGIONS; r++) {
        free((void *)reg[r].shapes);
        free((void *)reg[r].weights);
    }
    free((void *)speech.shapes);
    free((void *)speech.weights);
    default_head_free(&hm, &m);
    return 0;
}
