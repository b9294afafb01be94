/* bench_render: frames per second of fg_raster at 1280×720 (one core),
 * medians of repeated runs, against the 100 fps target of issue 6 and a
 * memcpy of the same frames (the memory floor) measured in the same run.
 * usage: bench_render SHARED_DIR [frames] [runs] */
#define _POSIX_C_SOURCE 200809L
#include "fg_raster.h"
#include "fg_test_mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef FG_BENCH_HAVE_HEAD
#include "fg_head.h"
#endif

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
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

static void bench(const char *name, const fg_mesh *m, int aa, size_t frames, int runs) {
    const int W = 1280, H = 720;
    fg_raster_opts o;
    fg_raster_opts_default(&o);
    o.antialias = aa;
    char err[FG_RASTER_ERR_LEN];
    fg_raster *r = fg_raster_create(W, H, &o, err);
    if (!r || fg_raster_set_mesh(r, m)) { fprintf(stderr, "%s: %s\n", name, r ? fg_raster_error(r) : err); exit(1); }
    fg_motion mo = make_motion(m, frames);
    float *pos = malloc(mo.dim * sizeof(float));
    uint8_t *rgb = malloc((size_t)W * H * 3), *copy = malloc((size_t)W * H * 3);
    double *t = malloc((size_t)runs * sizeof *t), *tc = malloc((size_t)runs * sizeof *tc);
    fg_camera cam = fg_camera_default();
    unsigned check = 0;
    for (int run = 0; run < runs; run++) {
        double t0 = now();
        for (size_t f = 0; f < frames; f++) {
            if (fg_raster_eval_motion(&mo, m->positions, m->vertex_count, f, pos, err, sizeof err) ||
                fg_raster_draw(r, pos, &cam, rgb)) {
                fprintf(stderr, "%s: %s\n", name, err[0] ? err : fg_raster_error(r));
                exit(1);
            }
            check += rgb[(size_t)(H / 2) * W * 3 + (size_t)W * 3 / 2];
        }
        t[run] = (now() - t0) / (double)frames;
        t0 = now();
        for (size_t f = 0; f < frames; f++) {
            rgb[f % 7] ^= 1; /* keep the copy from being hoisted */
            memcpy(copy, rgb, (size_t)W * H * 3);
            check += copy[f % 7];
        }
        tc[run] = (now() - t0) / (double)frames;
    }
    qsort(t, (size_t)runs, sizeof *t, cmp_d);
    qsort(tc, (size_t)runs, sizeof *tc, cmp_d);
    double med = t[runs / 2], medc = tc[runs / 2];
    printf("%-28s V=%6zu T=%6zu aa=%d: median %.3f ms/frame = %7.1f fps  (%.2f× the 100 fps target; "
           "%.1f× a frame memcpy of %.3f ms) [check %u]\n",
           name, m->vertex_count, m->triangle_count, aa, 1e3 * med, 1.0 / med, (1.0 / med) / 100.0,
           med / medc, 1e3 * medc, check & 0xff);
    free(mo.shapes); free(mo.weights); free(pos); free(rgb); free(copy); free(t); free(tc);
    fg_raster_destroy(r);
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: bench_render SHARED_DIR [frames] [runs]\n"); return 2; }
    size_t frames = argc > 2 ? (size_t)atoi(argv[2]) : 200;
    int runs = argc > 3 ? atoi(argv[3]) : 7;
    if (frames < 1 || runs < 1) return 2;
    char path[1024];
    snprintf(path, sizeof path, "%s/assets/mediapipe-canonical-face/canonical_face_model.obj", argv[1]);
    fg_mesh *mp = fg_test_mesh_obj(path, 10.0f);
    if (!mp) return 1;
    const float c[3] = {0, 0, 0};
    fg_mesh *sp = fg_test_mesh_sphere(100, c, 100, 200);
    printf("bench_render: 1280×720, %zu frames × %d runs, one thread\n", frames, runs);
#ifdef FG_BENCH_HAVE_HEAD
    fg_head_mesh hm;
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &hm)) { fprintf(stderr, "fg_head_build failed\n"); return 1; }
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
#endif
    for (int aa = 2; aa >= 1; aa--) {
        bench("MediaPipe face", mp, aa, frames, runs);
        bench("sphere 100×200", sp, aa, frames, runs);
    }
    fg_test_mesh_free(mp);
    fg_test_mesh_free(sp);
    return 0;
}
