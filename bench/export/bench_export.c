/* bench_export — medians of repeated runs, ratios against a baseline
 * measured in the same run.
 *   bench_export gltf [RUNS]   glTF export of a 10 s clip (1000 frames at
 *                              100 fps, 25 morph targets — as many as the
 *                              demo's three regions and speech give — on the
 *                              default head) to .glb; baseline: writing the
 *                              same number of bytes with one fwrite.
 *                              Target < 50 ms.
 *   bench_export mp4 [RUNS] [FRAMES]   MP4 of 1280×720 frames of the default
 *                              head rendered by fg_raster while ffmpeg
 *                              encodes; baseline: the same frames
 *                              pre-rendered in memory piped to ffmpeg.
 *                              Target ratio <= 1.3.
 *   bench_export smoke         both, one run, 4 MP4 frames: checks only that
 *                              they run (ctest bench.export.smoke).
 * Exit status: 0 when the targets are met, 1 when not (or on an error).
 * Without the default head (fg_face not built) a head-sized sphere of
 * about as many vertices stands in. */
#define _POSIX_C_SOURCE 200809L
#include "../../tests/export/fg_test_scene.h"

#include "fg_gltf_export.h"
#include "fg_video.h"
#include <fg_raster.h>

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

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

static int bench_gltf(int runs) {
    test_scene s;
    scene_make(&s, 26, 1000); /* 26 shapes, the first zero: 25 targets */
    char path[] = "/tmp/fg_bench_export.glb", err[512];
    fg_gltf_export_opts o = {.binary = 1, .metres = 1};
    double *t = calloc((size_t)runs, sizeof *t), *b = calloc((size_t)runs, sizeof *b);
    long bytes = 0;
    for (int i = 0; i < runs; i++) {
        double t0 = now();
        if (fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) != FG_OK) {
            fprintf(stderr, "%s\n", err);
            return -1;
        }
        t[i] = now() - t0;
        FILE *f = fopen(path, "rb");
        fseek(f, 0, SEEK_END);
        bytes = ftell(f);
        fclose(f);
        char *buf = malloc((size_t)bytes);
        memset(buf, 1, (size_t)bytes);
        t0 = now();
        f = fopen(path, "wb");
        fwrite(buf, 1, (size_t)bytes, f);
        fclose(f);
        b[i] = now() - t0;
        free(buf);
    }
    double mt = bench_median(t, runs), mb = bench_median(b, runs);
    printf("gltf: %s, %zu vertices, %zu targets, %zu frames, %.1f MB .glb\n", s.mesh.name, s.mesh.vertex_count,
           fg_gltf_export_target_count(&s.motion), s.motion.frames, bytes / 1e6);
    printf("gltf: export median %.1f ms over %d runs (target < 50 ms: %s); raw fwrite of the "
           "same bytes %.1f ms; ratio %.2f\n",
           1e3 * mt, runs, mt < 0.050 ? "PASS" : "FAIL", 1e3 * mb, mt / mb);
    unlink(path);
    free(t);
    free(b);
    scene_free(&s);
    return mt < 0.050 ? 0 : 1;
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
        fprintf(stderr, "usage: %s gltf [RUNS] | mp4 [RUNS] [FRAMES] | smoke\n", argv[0]);
        return 2;
    }
    int runs = argc > 2 ? atoi(argv[2]) : 0;
    if (!strcmp(argv[1], "gltf")) return bench_gltf(runs > 0 ? runs : 15) != 0;
    if (!strcmp(argv[1], "smoke")) { /* targets ignored, errors are not */
        int g = bench_gltf(1), m = bench_mp4(1, 4);
        return (g < 0 || m < 0) ? 1 : 0;
    }
    if (!strcmp(argv[1], "mp4")) return bench_mp4(runs > 0 ? runs : 3, argc > 3 ? (size_t)atol(argv[3]) : 100) != 0;
    return 2;
}
