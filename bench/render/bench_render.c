/* bench_render: frames per second of fg_raster at 1280×720 on one core,
 * medians of repeated runs, against the 100 fps target and a
 * baseline measured in the same run: clearing a supersampled colour + depth
 * buffer of the same size and writing the 1280×720 RGB frame (the memory
 * traffic every frame needs even with nothing to draw).
 *
 * The process pins itself to one CPU and keeps OpenBLAS (if any library
 * pulls it in) to one thread.  Times are reported twice: wall clock and the
 * thread's CPU time; on a shared machine the CPU time is the figure that
 * means "one core", the wall time also counts time spent waiting for it.
 *
 * usage: bench_render SHARED_DIR [frames] [runs] [cpu] */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */
#include "fg_raster.h"
#include "fg_test_mesh.h"

#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "fg_head.h"
#include "../bench_stats.h"

static double clock_s(clockid_t id) {
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A two-shape vertex motion that opens the lower part of the face: jaw
 * drop below the mesh's centre line plus a sideways sway, changing every
 * frame like speech. */
static fg_motion make_motion(const fg_mesh *m, size_t frames) {
    fg_motion mo;
    memset(&mo, 0, sizeof mo);
    mo.space = FG_SPACE_VERTICES;
    mo.fps = 100;
    mo.frames = frames;
    mo.shape_count = 2;
    mo.dim = 3 * m->vertex_count;
    mo.shapes = calloc(2 * mo.dim, sizeof(float));
    mo.weights = calloc(2 * frames, sizeof(float));
    float ymin = 1e30f, ymax = -1e30f;
    for (size_t i = 0; i < m->vertex_count; i++) {
        float y = m->positions[3 * i + 1];
        ymin = y < ymin ? y : ymin;
        ymax = y > ymax ? y : ymax;
    }
    float mid = ymin + 0.35f * (ymax - ymin), h = ymax - ymin;
    for (size_t i = 0; i < m->vertex_count; i++) {
        float y = m->positions[3 * i + 1];
        if (y < mid) mo.shapes[3 * i + 1] = -0.06f * h * (mid - y) / (mid - ymin);
        mo.shapes[mo.dim + 3 * i] = 0.01f * h * (y - ymin) / h;
    }
    for (size_t f = 0; f < frames; f++) {
        mo.weights[2 * f] = 0.5f + 0.5f * sinf(0.37f * (float)f);
        mo.weights[2 * f + 1] = sinf(0.11f * (float)f);
    }
    return mo;
}

enum { W = 1280, H = 720, PHASES = 7 };
static const char *const phase_names[PHASES] = {"motion", "transform", "normals", "shade", "bin", "raster", "resolve"};

/* The floor: clear colour + depth samples and write the RGB frame. */
static double baseline_frame(uint32_t *color, float *depth, size_t samples, uint8_t *rgb, const uint8_t *src,
                             unsigned *check) {
    const double t0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    const uint32_t bg = 0x00202020u + (*check & 1);
    for (size_t i = 0; i < samples; i++) color[i] = bg;
    memset(depth, 0, samples * sizeof *depth);
    memcpy(rgb, src, (size_t)W * H * 3);
    *check += color[samples / 2] + rgb[(size_t)W * H * 3 / 2] + (unsigned)depth[samples / 3];
    return clock_s(CLOCK_THREAD_CPUTIME_ID) - t0;
}

static void bench(const char *name, const fg_mesh *m, int aa, size_t frames, int runs) {
    fg_raster_opts o;
    fg_raster_opts_default(&o);
    o.antialias = aa;
    char err[FG_RASTER_ERR_LEN];
    fg_raster *r = fg_raster_create(W, H, &o, err, sizeof err);
    if (!r || fg_raster_set_mesh(r, m)) {
        fprintf(stderr, "%s: %s\n", name, r ? fg_raster_error(r) : err);
        exit(1);
    }
    fg_motion mo = make_motion(m, frames);
    float *pos = malloc(mo.dim * sizeof(float));
    const size_t samples = (size_t)W * H * (size_t)(aa * aa);
    uint8_t *rgb = malloc((size_t)W * H * 3), *copy = malloc((size_t)W * H * 3);
    uint32_t *bcol = malloc(samples * sizeof *bcol);
    float *bdep = malloc(samples * sizeof *bdep);
    double *wall = malloc((size_t)runs * sizeof *wall), *cpu = malloc((size_t)runs * sizeof *cpu);
    double *base = malloc((size_t)runs * sizeof *base);
    double *ph = calloc((size_t)runs * PHASES, sizeof *ph), *frame_ph = malloc(frames * sizeof *frame_ph);
    if (!pos || !rgb || !copy || !bcol || !bdep || !wall || !cpu || !base || !ph || !frame_ph) exit(1);
    fg_camera cam = fg_camera_default();
    unsigned check = 0;
    for (int run = 0; run < runs; run++) {
        double phase_sum[PHASES] = {0};
        const double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
        for (size_t f = 0; f < frames; f++) {
            const double m0 = clock_s(CLOCK_MONOTONIC);
            if (fg_raster_eval_motion(&mo, m->positions, m->vertex_count, f, pos, err, sizeof err)) {
                fprintf(stderr, "%s: %s\n", name, err);
                exit(1);
            }
            phase_sum[0] += clock_s(CLOCK_MONOTONIC) - m0;
            if (fg_raster_draw(r, pos, &cam, rgb)) {
                fprintf(stderr, "%s: %s\n", name, fg_raster_error(r));
                exit(1);
            }
            fg_raster_timing t;
            fg_raster_last_timing(r, &t);
            phase_sum[1] += t.transform;
            phase_sum[2] += t.normals;
            phase_sum[3] += t.shade;
            phase_sum[4] += t.bin;
            phase_sum[5] += t.raster;
            phase_sum[6] += t.resolve;
            check += rgb[(size_t)(H / 2) * W * 3 + (size_t)W * 3 / 2];
        }
        cpu[run] = (clock_s(CLOCK_THREAD_CPUTIME_ID) - c0) / (double)frames;
        wall[run] = (clock_s(CLOCK_MONOTONIC) - w0) / (double)frames;
        for (int k = 0; k < PHASES; k++) ph[(size_t)k * runs + run] = phase_sum[k] / (double)frames;
        for (size_t f = 0; f < frames; f++) frame_ph[f] = baseline_frame(bcol, bdep, samples, copy, rgb, &check);
        base[run] = bench_median(frame_ph, (int)frames);
    }
    const double mc = bench_median(cpu, runs), mw = bench_median(wall, runs), mb = bench_median(base, runs);
    const double best = cpu[0]; /* sorted by bench_median(): the least disturbed run */
    printf("%-24s V=%6zu T=%6zu aa=%d: CPU %6.3f ms/frame = %6.1f fps (%.2f× the 100 fps target; best run %.1f fps) | "
           "wall %6.3f ms = %6.1f fps | baseline clear+write %.3f ms, render = %.1f× baseline [check %u]\n",
           name, m->vertex_count, m->triangle_count, aa, 1e3 * mc, 1.0 / mc, (1.0 / mc) / 100.0, 1.0 / best, 1e3 * mw,
           1.0 / mw, 1e3 * mb, mc / mb, check & 0xff);
    printf("%-24s   phases (median wall ms):", "");
    for (int k = 0; k < PHASES; k++)
        printf(" %s %.3f", phase_names[k], 1e3 * bench_median(ph + (size_t)k * runs, runs));
    printf("\n");
    fflush(stdout);
    free(mo.shapes);
    free(mo.weights);
    free(pos);
    free(rgb);
    free(copy);
    free(bcol);
    free(bdep);
    free(wall);
    free(cpu);
    free(base);
    free(ph);
    free(frame_ph);
    fg_raster_destroy(r);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: bench_render SHARED_DIR [frames] [runs] [cpu]\n");
        return 2;
    }
    size_t frames = argc > 2 ? (size_t)atoi(argv[2]) : 100;
    int runs = argc > 3 ? atoi(argv[3]) : 5;
    if (frames < 1 || runs < 1) return 2;
    /* One core: pin to the CPU we start on (or the one asked for), and keep
     * any BLAS to one thread. */
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    int cpu_id = argc > 4 ? atoi(argv[4]) : sched_getcpu();
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu_id < 0 ? 0 : cpu_id, &set);
    int pinned = sched_setaffinity(0, sizeof set, &set) == 0;

    char path[1024];
    snprintf(path, sizeof path, "%s/assets/mediapipe-canonical-face/canonical_face_model.obj", argv[1]);
    fg_mesh *mp = fg_test_mesh_obj(path, 10.0f);
    if (!mp) return 1;
    const float c[3] = {0, 0, 0};
    fg_mesh *sp = fg_test_mesh_sphere(100, c, 100, 200);
    printf("bench_render: %d×%d, %zu frames × %d runs, one thread%s%d\n", W, H, frames, runs,
           pinned ? ", pinned to CPU " : ", NOT pinned (sched_setaffinity failed), CPU ", cpu_id);
    fg_head_mesh hm;
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &hm)) {
        fprintf(stderr, "fg_head_build failed\n");
        return 1;
    }
    fg_mesh head;
    memset(&head, 0, sizeof head);
    head.vertex_count = hm.vertex_count;
    head.positions = hm.positions;
    head.colors = hm.colors;
    head.parts = hm.parts;
    head.triangle_count = hm.triangle_count;
    head.indices = hm.indices;
    for (int aa = 2; aa >= 1; aa--) bench("default head (detail 3)", &head, aa, frames, runs);
    fg_head_free(&hm);
    bench("MediaPipe face", mp, 2, frames, runs);
    bench("sphere 100×200", sp, 2, frames, runs);
    fg_test_mesh_free(mp);
    fg_test_mesh_free(sp);
    return 0;
}
