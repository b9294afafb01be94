/* bench_export — medians of repeated runs, ratios against a baseline
 * measured in the same run.
 *   bench_export gltf [RUNS] [CACHE_DIR]   glTF export to .glb of (a) the
 *                              demo graph's motion and head pose for a 10 s
 *                              line on the default head, made first by
 *                              `facegraph run bench/export/clip.json` (node
 *                              cache in CACHE_DIR, default a fresh folder),
 *                              and (b) 25 dense synthetic shapes over 1000
 *                              frames (50 targets: a user's character with ARKit
 *                              shapes); baseline for each: one fwrite of the
 *                              file's own bytes.  Target < 50 ms each.
 *   bench_export mp4 [RUNS] [FRAMES]   MP4 of 1280×720 frames of the default
 *                              head rendered by fg_raster while ffmpeg
 *                              encodes; baseline: the same frames
 *                              pre-rendered in memory piped to ffmpeg.
 *                              Target ratio <= 1.3.
 *   bench_export smoke         both, one run, 4 MP4 frames: checks only that
 *                              they run (ctest bench.export.smoke).
 * Exit status: 0 when the targets are met, 1 when not (or on an error). */
#define _XOPEN_SOURCE 700 /* nftw */
#include "../../tests/export/fg_test_scene.h"

#include "fg_gltf_export.h"
#include "fg_video.h"
#include <fg_raster.h>

#include <ftw.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#ifndef FG_BENCH_EXPORT_CLIP_GRAPH
#define FG_BENCH_EXPORT_CLIP_GRAPH "clip.json"
#endif

#include "fg_head.h"
#include "../bench_stats.h"
static fg_head_mesh head;

/* The default head with synthetic shapes (J, the first all zero). */
static void scene_make(test_scene *s, size_t J, size_t F) {
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &head) != 0) {
        fprintf(stderr, "bench_export: fg_head_build failed\n");
        exit(1);
    }
    memset(s, 0, sizeof *s);
    fg_mesh *m = &s->mesh;
    m->header = (fg_buffer){sizeof(fg_mesh), FG_TYPE_MESH, 1, 0};
    m->vertex_count = head.vertex_count;
    m->positions = head.positions;
    m->normals = head.normals;
    m->uvs = head.uvs;
    m->colors = head.colors;
    m->parts = head.parts;
    m->triangle_count = head.triangle_count;
    m->indices = head.indices;
    m->mesh_scale = 1;
    m->name = "default head";
    test_scene_motion(s, J, F, 100.0, 100.0);
}

static void scene_free(test_scene *s) {
    free(s->motion.shapes);
    free(s->motion.weights);
    fg_head_free(&head);
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds of this process (all threads) and of its waited-for children
 * (ffmpeg): on a shared machine the CPU time is what the work costs, the
 * wall time also counts waiting for a core. */
static double cpu(void) {
    struct rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    getrusage(RUSAGE_CHILDREN, &b);
    return (double)(a.ru_utime.tv_sec + a.ru_stime.tv_sec + b.ru_utime.tv_sec + b.ru_stime.tv_sec) +
           1e-6 * (double)(a.ru_utime.tv_usec + a.ru_stime.tv_usec + b.ru_utime.tv_usec + b.ru_stime.tv_usec);
}

/* One export case timed: the export, then the raw write of the file's own
 * bytes (one fwrite of them into the same path) as the same-run baseline,
 * alternating so that load changes hit both alike. */
typedef struct gltf_timing {
    double export_ms, raw_ms;
    long bytes;
} gltf_timing;

static int time_gltf(const fg_mesh *mesh, const fg_motion *motion, const fg_track *pose, int runs, gltf_timing *out) {
    char path[] = "/tmp/fg_bench_export.glb", err[512];
    fg_gltf_export_opts o = {.binary = 1, .metres = 1, .pose = pose};
    double *t = calloc((size_t)runs, sizeof *t), *b = calloc((size_t)runs, sizeof *b);
    char *buf = NULL;
    int rc = -1;
    for (int i = 0; t && b && i < runs; i++) {
        double t0 = now();
        if (fg_gltf_export(mesh, motion, path, &o, err, sizeof err) != FG_OK) {
            fprintf(stderr, "bench_export: %s\n", err);
            goto done;
        }
        t[i] = now() - t0;
        FILE *f = fopen(path, "rb");
        if (!f) goto done;
        fseek(f, 0, SEEK_END);
        out->bytes = ftell(f);
        rewind(f);
        free(buf);
        buf = malloc((size_t)out->bytes);
        size_t got = buf ? fread(buf, 1, (size_t)out->bytes, f) : 0;
        fclose(f);
        if (got != (size_t)out->bytes) goto done;
        t0 = now();
        f = fopen(path, "wb");
        if (!f) goto done;
        fwrite(buf, 1, (size_t)out->bytes, f);
        fclose(f);
        b[i] = now() - t0;
    }
    out->export_ms = 1e3 * bench_median(t, runs);
    out->raw_ms = 1e3 * bench_median(b, runs);
    rc = 0;
done:
    unlink(path);
    free(buf);
    free(t);
    free(b);
    return rc;
}

/* A float32 .npy of 1 or 2 dimensions (what fg.probe/1 writes): its data
 * (malloc'ed) and shape; NULL if the file is not one. */
static float *npy_read(const char *path, size_t *rows, size_t *cols) {
    FILE *f = fopen(path, "rb");
    unsigned char head[10];
    float *data = NULL;
    char dict[1024];
    if (!f || fread(head, 1, 10, f) != 10 || memcmp(head, "\x93NUMPY\x01", 7)) goto done;
    size_t hl = (size_t)head[8] | (size_t)head[9] << 8;
    if (hl >= sizeof dict || fread(dict, 1, hl, f) != hl) goto done;
    dict[hl] = 0;
    const char *sh = strstr(dict, "'shape': (");
    if (!strstr(dict, "'descr': '<f4'") || !sh) goto done;
    *cols = 1;
    if (sscanf(sh + 10, "%zu, %zu", rows, cols) < 1) goto done;
    size_t n = *rows * *cols;
    data = malloc(n ? n * sizeof(float) : 1);
    if (data && fread(data, sizeof(float), n, f) != n) {
        free(data);
        data = NULL;
    }
done:
    if (f) fclose(f);
    if (!data) fprintf(stderr, "bench_export: %s is not a float32 .npy\n", path);
    return data;
}

/* The demo graph's deformer motion and head pose for a 10 s line, as
 * bench/export/clip.json's probes wrote them into dir. */
typedef struct demo_clip {
    fg_motion motion;
    fg_track pose;
} demo_clip;

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path) != 0;
}

static const char *const pose_names[7] = {"qx", "qy", "qz", "qw", "tx", "ty", "tz"};

static int clip_run(const char *cache, demo_clip *c) {
    static char dir[] = "/tmp/fg_bench_export-XXXXXX";
    char runner[4096], cache_dir[4200], path[4200];
    if (!bench_runner_beside_self(runner, sizeof runner) || !mkdtemp(dir)) return -1;
    if (!cache) snprintf(cache_dir, sizeof cache_dir, "%s/cache", dir), cache = cache_dir;
    char *argv[] = {runner,        "run", FG_BENCH_EXPORT_CLIP_GRAPH, "--quiet", "--out", dir, "--cache-dir",
                    (char *)cache, NULL};
    pid_t pid;
    int st = -1;
    if (posix_spawn(&pid, runner, NULL, NULL, argv, environ) != 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) ||
        WEXITSTATUS(st) != 0) {
        fprintf(stderr, "bench_export: %s run %s failed\n", runner, FG_BENCH_EXPORT_CLIP_GRAPH);
        return -1;
    }
    memset(c, 0, sizeof *c);
    size_t frames = 0, J = 0, dim = 0, pf = 0, pc = 0;
    snprintf(path, sizeof path, "%s/motion.shapes.npy", dir);
    float *shapes = npy_read(path, &J, &dim);
    snprintf(path, sizeof path, "%s/motion.weights.npy", dir);
    float *weights = npy_read(path, &frames, &J);
    snprintf(path, sizeof path, "%s/pose.npy", dir);
    float *pose = npy_read(path, &pf, &pc);
    if (nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0)
        fprintf(stderr, "bench_export: could not remove %s\n", dir);
    if (!shapes || !weights || !pose || dim != 3 * head.vertex_count || pc != 7) {
        fprintf(stderr, "bench_export: the clip's motion does not fit the default head\n");
        return -1;
    }
    c->motion = (fg_motion){.header = {sizeof(fg_motion), FG_TYPE_MOTION, 1, 0},
                            .space = FG_SPACE_VERTICES,
                            .fps = 100,
                            .frames = frames,
                            .shape_count = J,
                            .dim = dim,
                            .shapes = shapes,
                            .weights = weights};
    c->pose = (fg_track){.header = {sizeof(fg_track), FG_TYPE_TRACK, 1, 0},
                         .fps = 100,
                         .frames = pf,
                         .channels = 7,
                         .names = pose_names,
                         .data = pose};
    return 0;
}

static void clip_free(demo_clip *c) {
    free(c->motion.shapes);
    free(c->motion.weights);
    free(c->pose.data);
}

static int gltf_report(const char *what, const fg_motion *m, const gltf_timing *g, int runs) {
    int pass = g->export_ms < 50;
    printf("gltf: %s: %zu targets, %zu frames, %.1f MB .glb; export median %.1f ms over %d runs "
           "(target < 50 ms: %s); raw write of the same bytes %.1f ms; ratio %.2f\n",
           what, fg_gltf_export_target_count(m, 0), m->frames, g->bytes / 1e6, g->export_ms, runs,
           pass ? "PASS" : "FAIL", g->raw_ms, g->export_ms / g->raw_ms);
    return pass;
}

/* Both cases: the demo's own 10 s clip, then a user's character with dense
 * shapes (every target moves every vertex) over as many frames. */
static int bench_gltf(int runs, const char *cache) {
    test_scene s;
    scene_make(&s, 26, 1000); /* 26 shapes, the first zero: 50 dense targets (+ and -) */
    demo_clip c;
    if (clip_run(cache, &c)) return -1;
    double load = -1;
    FILE *la = fopen("/proc/loadavg", "r");
    if (la && fscanf(la, "%lf", &load) != 1) load = -1;
    if (la) fclose(la);
    printf("gltf: %s, %zu vertices, load average %.1f\n", s.mesh.name, s.mesh.vertex_count, load);
    gltf_timing tc, td;
    if (time_gltf(&s.mesh, &c.motion, &c.pose, runs, &tc) || time_gltf(&s.mesh, &s.motion, NULL, runs, &td)) return -1;
    int pass = gltf_report("demo graph's 10 s clip (bench/export/clip.json) with its head pose", &c.motion, &tc, runs);
    pass &= gltf_report("dense synthetic targets (a user's character with ARKit shapes)", &s.motion, &td, runs);
    clip_free(&c);
    scene_free(&s);
    return pass ? 0 : 1;
}

typedef struct mp4_ctx {
    fg_raster *r;
    test_scene *s;
    fg_camera cam;
    float *pos;
    uint8_t *pre; /* pre-rendered frames, or NULL to render */
    size_t frame_bytes;
} mp4_ctx;

static int render(void *c_, size_t f, uint8_t *rgb, char *err, size_t n) {
    mp4_ctx *c = c_;
    if (c->pre) {
        memcpy(rgb, c->pre + f * c->frame_bytes, c->frame_bytes);
        return 0;
    }
    if (fg_raster_eval_motion(&c->s->motion, c->s->mesh.positions, c->s->mesh.vertex_count, f, c->pos, err, n) !=
            FG_OK ||
        fg_raster_draw(c->r, c->pos, &c->cam, rgb) != FG_OK) {
        snprintf(err, n, "%s", fg_raster_error(c->r));
        return -1;
    }
    return 0;
}

static int bench_mp4(int runs, size_t frames) {
    test_scene s;
    scene_make(&s, 26, frames);
    char err[1024];
    mp4_ctx c = {.s = &s, .frame_bytes = 1280 * 720 * 3};
    c.r = fg_raster_create(1280, 720, NULL, err, sizeof err);
    fg_raster_set_mesh(c.r, &s.mesh);
    c.cam = fg_camera_default();
    c.pos = malloc(s.motion.dim * sizeof(float));
    uint8_t *pre = malloc(frames * c.frame_bytes);
    if (!c.r || !c.pos || !pre) {
        fprintf(stderr, "setup failed\n");
        return -1;
    }
    double t0 = now();
    for (size_t f = 0; f < frames; f++) render(&c, f, pre + f * c.frame_bytes, err, sizeof err);
    double render_only = (now() - t0) / (double)frames;
    fg_video_opts o = {.width = 1280, .height = 720, .fps = 100, .frames = frames, .crf = 18, .preset = "medium"};
    const char *path = "/tmp/fg_bench_export.mp4";
    double *full = calloc((size_t)runs, sizeof *full), *base = calloc((size_t)runs, sizeof *base);
    double *full_cpu = calloc((size_t)runs, sizeof *full), *base_cpu = calloc((size_t)runs, sizeof *base);
    for (int i = 0; i < runs; i++) { /* interleaved, so load changes hit both alike */
        c.pre = pre;
        double c0 = cpu();
        t0 = now();
        if (fg_video_encode(path, &o, render, &c, NULL, NULL, err, sizeof err)) goto fail;
        base[i] = now() - t0;
        base_cpu[i] = cpu() - c0;
        c.pre = NULL;
        c0 = cpu();
        t0 = now();
        if (fg_video_encode(path, &o, render, &c, NULL, NULL, err, sizeof err)) goto fail;
        full[i] = now() - t0;
        full_cpu[i] = cpu() - c0;
    }
    double mf = bench_median(full, runs), mb = bench_median(base, runs), ratio = mf / mb;
    double mfc = bench_median(full_cpu, runs), mbc = bench_median(base_cpu, runs);
    printf("mp4: %s, %zu frames 1280x720, preset medium crf 18; render alone %.2f ms/frame "
           "(%.0f fps)\n",
           s.mesh.name, frames, 1e3 * render_only, 1.0 / render_only);
    printf("mp4: render+encode median %.2f s, ffmpeg alone on pre-rendered frames %.2f s "
           "(%d runs); ratio %.3f (target <= 1.3: %s)\n",
           mf, mb, runs, ratio, ratio <= 1.3 ? "PASS" : "FAIL");
    printf("mp4: CPU time (this process + ffmpeg) median %.2f s vs %.2f s; ratio %.3f\n", mfc, mbc, mfc / mbc);
    unlink(path);
    free(full);
    free(base);
    free(full_cpu);
    free(base_cpu);
    free(pre);
    free(c.pos);
    fg_raster_destroy(c.r);
    scene_free(&s);
    return ratio <= 1.3 ? 0 : 1;
fail:
    fprintf(stderr, "%s\n", err);
    return -1;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s gltf [RUNS] [CACHE_DIR] | mp4 [RUNS] [FRAMES] | smoke\n", argv[0]);
        return 2;
    }
    int runs = argc > 2 ? atoi(argv[2]) : 0;
    if (!strcmp(argv[1], "gltf")) return bench_gltf(runs > 0 ? runs : 15, argc > 3 ? argv[3] : NULL) != 0;
    if (!strcmp(argv[1], "smoke")) { /* targets ignored, errors are not */
        int g = bench_gltf(1, NULL), m = bench_mp4(1, 4);
        return (g < 0 || m < 0) ? 1 : 0;
    }
    if (!strcmp(argv[1], "mp4")) return bench_mp4(runs > 0 ? runs : 3, argc > 3 ? (size_t)atol(argv[3]) : 100) != 0;
    return 2;
}
