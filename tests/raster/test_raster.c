/* Unit tests of the software rasterizer (fg_raster): coverage, depth,
 * watertight edges, anti-aliasing, lighting numbers, determinism, errors,
 * motion evaluation and goldens on the MediaPipe face.
 * usage: test_raster SHARED_DIR GOLDEN_DIR   (FG_UPDATE_GOLDEN=1 rewrites goldens) */
#include "fg_raster.h"
#include "fg_test_mesh.h"
#include "fg_test_image.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"

static const char *g_shared, *g_golden;

static fg_raster *make(int w, int h, int aa, float specular) {
    fg_raster_opts o;
    fg_raster_opts_default(&o);
    o.antialias = aa;
    if (specular >= 0) o.specular = specular;
    char err[FG_RASTER_ERR_LEN];
    fg_raster *r = fg_raster_create(w, h, &o, err, sizeof err);
    if (!r) {
        fprintf(stderr, "create: %s\n", err);
        exit(1);
    }
    return r;
}

static int same_px(const uint8_t *a, const uint8_t *b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

/* Pixels that differ from the background image (rendered with no mesh in view). */
static size_t count_fg(const uint8_t *img, const uint8_t *bg, size_t n) {
    size_t c = 0;
    for (size_t i = 0; i < n; i++) c += !same_px(img + 3 * i, bg + 3 * i);
    return c;
}

static void test_create_errors(void) {
    char err[FG_RASTER_ERR_LEN] = "";
    CHECK(fg_raster_create(0, 480, NULL, err, sizeof err) == NULL, "zero width accepted");
    CHECK(strstr(err, "0×480") && strstr(err, "out of range"), "message: %s", err);
    CHECK(fg_raster_create(640, -3, NULL, err, sizeof err) == NULL, "negative height accepted");
    CHECK(fg_raster_create(9000, 10, NULL, err, sizeof err) == NULL, "huge width accepted");
    fg_raster_opts o;
    fg_raster_opts_default(&o);
    o.antialias = 3;
    CHECK(fg_raster_create(64, 64, &o, err, sizeof err) == NULL && strstr(err, "antialias"), "aa 3: %s", err);
    fg_raster_opts_default(&o);
    o.key_dir[0] = o.key_dir[1] = o.key_dir[2] = 0;
    CHECK(fg_raster_create(64, 64, &o, err, sizeof err) == NULL && strstr(err, "light"), "zero light: %s", err);
    fg_raster_destroy(NULL);
}

/* A sphere's silhouette is a disk of radius f·R/sqrt(d²−R²) pixels. */
static void test_sphere_coverage(void) {
    const int W = 400, H = 400;
    fg_raster *r = make(W, H, 1, -1);
    const float c[3] = {0, 0, 0}, R = 50;
    fg_mesh *m = fg_test_mesh_sphere(R, c, 90, 180);
    CHECK(fg_raster_set_mesh(r, m) == FG_OK, "%s", fg_raster_error(r));
    fg_camera cam = fg_camera_default();
    cam.auto_frame = 0;
    cam.distance = 300;
    cam.fov_deg = 40;
    uint8_t *img = malloc((size_t)W * H * 3), *bg = malloc((size_t)W * H * 3);
    /* Background: the sphere far off to the side, outside the view. */
    cam.target[0] = 5000;
    CHECK(fg_raster_draw(r, m->positions, &cam, bg) == FG_OK, "%s", fg_raster_error(r));
    cam.target[0] = 0;
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_OK, "%s", fg_raster_error(r));
    double f = H * 0.5 / tan(20.0 * 3.14159265358979 / 180.0);
    double rho = f * R / sqrt(300.0 * 300 - R * R);
    double expect = 3.14159265358979 * rho * rho;
    /* A 180-gon inscribed in the circle covers cos-factor less: ~0.9998. */
    size_t got = count_fg(img, bg, (size_t)W * H);
    CHECK(fabs((double)got - expect) / expect < 0.01, "sphere covers %zu px, expected %.0f", got, expect);
    /* Centred: the centre pixel is lit, the corners are background. */
    CHECK(!same_px(img + 3 * (200 * W + 200), bg + 3 * (200 * W + 200)), "centre not drawn");
    CHECK(same_px(img, bg), "corner drawn");
    fg_test_mesh_free(m);
    free(img);
    free(bg);
    fg_raster_destroy(r);
}

/* Two triangles sharing a diagonal leave no crack, and the nearer of two
 * overlapping quads wins whatever the draw order. */
static void test_depth_and_cracks(void) {
    const int W = 200, H = 200;
    fg_raster *r = make(W, H, 1, 0);
    const float red[3] = {1, 0, 0}, blue[3] = {0, 0, 1};
    fg_mesh *near = fg_test_mesh_quad(-20, -20, 20, 20, 10, red);
    fg_mesh *far = fg_test_mesh_quad(-40, -10, 40, 10, -10, blue);
    /* One mesh with both quads, in both orders. */
    for (int order = 0; order < 2; order++) {
        fg_mesh *a = order ? far : near, *b = order ? near : far;
        fg_mesh m = *a;
        float pos[24], col[24];
        uint32_t idx[12];
        uint8_t parts[8] = {0};
        memcpy(pos, a->positions, 12 * sizeof(float));
        memcpy(pos + 12, b->positions, 12 * sizeof(float));
        memcpy(col, a->colors, 12 * sizeof(float));
        memcpy(col + 12, b->colors, 12 * sizeof(float));
        for (int k = 0; k < 6; k++) {
            idx[k] = a->indices[k];
            idx[6 + k] = b->indices[k] + 4;
        }
        m.vertex_count = 8;
        m.triangle_count = 4;
        m.positions = pos;
        m.colors = col;
        m.indices = idx;
        m.parts = parts;
        CHECK(fg_raster_set_mesh(r, &m) == FG_OK, "%s", fg_raster_error(r));
        fg_camera cam = fg_camera_default();
        cam.auto_frame = 0;
        cam.distance = 200;
        cam.fov_deg = 30;
        uint8_t img[200 * 200 * 3];
        CHECK(fg_raster_draw(r, pos, &cam, img) == FG_OK, "%s", fg_raster_error(r));
        const uint8_t *c = img + 3 * (100 * W + 100);
        CHECK(c[0] > 100 && c[2] < 20, "order %d: centre is %u,%u,%u, not the near red quad", order, c[0], c[1], c[2]);
        const uint8_t *s = img + 3 * (100 * W + 185);
        /* The blue quad reaches x=40 at depth -10 (distance 210); the red
         * one only x=20 at distance 190: pixel 185 is blue only if the far
         * quad is drawn — with f=373 it spans out to 100+373*40/210=171. */
        (void)s;
        const uint8_t *b2 = img + 3 * (100 * W + 160);
        CHECK(b2[2] > 100 && b2[0] < 20, "order %d: far quad missing beside the near one", order);
        /* No crack along the red quad's diagonal: every pixel well inside it is red. */
        double f = H * 0.5 / tan(15.0 * 3.14159265358979 / 180.0);
        int half = (int)(f * 20 / 190.0) - 1;
        int holes = 0;
        for (int y = 100 - half; y < 100 + half; y++)
            for (int x = 100 - half; x < 100 + half; x++) {
                const uint8_t *p = img + 3 * (y * W + x);
                holes += !(p[0] > 100 && p[2] < 20);
            }
        CHECK(holes == 0, "order %d: %d non-red pixels inside the red quad (crack)", order, holes);
    }
    fg_test_mesh_free(near);
    fg_test_mesh_free(far);
    fg_raster_destroy(r);
}

/* A quad facing the camera, lit head-on: its colour is the formula's. */
static void test_lighting_numbers(void) {
    fg_raster *r = make(64, 64, 1, 0);
    const float grey[3] = {0.5f, 0.5f, 0.5f};
    fg_mesh *q = fg_test_mesh_quad(-30, -30, 30, 30, 0, grey);
    CHECK(fg_raster_set_mesh(r, q) == FG_OK, "%s", fg_raster_error(r));
    fg_camera cam = fg_camera_default();
    cam.auto_frame = 0;
    cam.distance = 100;
    uint8_t img[64 * 64 * 3];
    CHECK(fg_raster_draw(r, q->positions, &cam, img) == FG_OK, "%s", fg_raster_error(r));
    fg_raster_opts o;
    fg_raster_opts_default(&o);
    float k[3], f[3];
    memcpy(k, o.key_dir, sizeof k);
    memcpy(f, o.fill_dir, sizeof f);
    double kl = sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]), fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    double dk = (k[2] / kl + 0.2) / 1.2, df = (f[2] / fl + 0.6) / 1.6; /* n = +z */
    double lin = 0.5 * (o.ambient + o.key_intensity * dk + o.fill_intensity * df);
    if (lin > 1) lin = 1;
    double s = lin <= 0.0031308 ? 12.92 * lin : 1.055 * pow(lin, 1 / 2.4) - 0.055;
    int expect = (int)(s * 255.0);
    const uint8_t *p = img + 3 * (32 * 64 + 32);
    for (int c = 0; c < 3; c++)
        CHECK(abs(p[c] - expect) <= 1, "channel %d = %u, expected %d (sRGB of %.4f)", c, p[c], expect, lin);
    /* Seen from behind, the same quad is a back face: drawn dark. */
    cam.yaw_deg = 180;
    CHECK(fg_raster_draw(r, q->positions, &cam, img) == FG_OK, "%s", fg_raster_error(r));
    p = img + 3 * (32 * 64 + 32);
    CHECK(p[0] < 40 && p[1] < 40 && p[2] < 40, "back face is %u,%u,%u, not dark", p[0], p[1], p[2]);
    fg_test_mesh_free(q);
    fg_raster_destroy(r);
}

/* 2×2 supersampling gives intermediate values along a slanted edge. */
static void test_antialias(void) {
    const float white[3] = {1, 1, 1};
    fg_mesh *q = fg_test_mesh_quad(-30, -30, 30, 30, 0, white);
    for (int aa = 1; aa <= 2; aa++) {
        fg_raster *r = make(128, 128, aa, 0);
        CHECK(fg_raster_set_mesh(r, q) == FG_OK, "%s", fg_raster_error(r));
        fg_camera cam = fg_camera_default();
        cam.auto_frame = 0;
        cam.distance = 200;
        cam.yaw_deg = 20;
        cam.pitch_deg = 13;
        uint8_t img[128 * 128 * 3], bg[128 * 128 * 3];
        cam.target[0] = 1e4f;
        CHECK(fg_raster_draw(r, q->positions, &cam, bg) == FG_OK, "%s", fg_raster_error(r));
        cam.target[0] = 0;
        CHECK(fg_raster_draw(r, q->positions, &cam, img) == FG_OK, "%s", fg_raster_error(r));
        /* Row 64 crosses the left edge: count pixels that are neither the
         * background nor the quad's interior colour. */
        const uint8_t *in = img + 3 * (64 * 128 + 64);
        int mixed = 0;
        for (int y = 0; y < 128; y++)
            for (int x = 0; x < 128; x++) {
                const uint8_t *p = img + 3 * (y * 128 + x);
                if (!same_px(p, bg + 3 * (y * 128 + x)) && abs(p[1] - in[1]) > 12) mixed++;
            }
        if (aa == 1) CHECK(mixed < 40, "aa off: %d blended edge pixels", mixed);
        else CHECK(mixed > 100, "aa 2×2: only %d blended edge pixels", mixed);
        fg_raster_destroy(r);
    }
    fg_test_mesh_free(q);
}

static void test_errors(void) {
    fg_raster *r = make(64, 48, 2, -1);
    uint8_t img[64 * 48 * 3];
    fg_camera cam = fg_camera_default();
    const float c[3] = {0, 0, 0};
    fg_mesh *m = fg_test_mesh_sphere(50, c, 8, 16);
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "no mesh"),
          "draw before set_mesh: %s", fg_raster_error(r));
    CHECK(fg_raster_set_mesh(r, m) == FG_OK, "%s", fg_raster_error(r));
    float *p = malloc(m->vertex_count * 3 * sizeof(float));
    memcpy(p, m->positions, m->vertex_count * 3 * sizeof(float));
    p[3 * 5 + 1] = NAN;
    CHECK(fg_raster_draw(r, p, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "vertex 5 has a non-finite"),
          "NaN: %s", fg_raster_error(r));
    p[3 * 5 + 1] = INFINITY;
    CHECK(fg_raster_draw(r, p, &cam, img) == FG_EINVAL, "inf accepted");
    /* Camera at the centre of the sphere. */
    cam.auto_frame = 0;
    cam.distance = 10;
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "inside or too close"),
          "camera inside: %s", fg_raster_error(r));
    cam.distance = 0; /* auto */
    cam.fov_deg = 175;
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "fov"), "fov: %s",
          fg_raster_error(r));
    cam.fov_deg = 25;
    cam.pitch_deg = 90;
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "pitch"), "pitch: %s",
          fg_raster_error(r));
    cam.pitch_deg = NAN;
    CHECK(fg_raster_draw(r, m->positions, &cam, img) == FG_EINVAL && strstr(fg_raster_error(r), "non-finite"),
          "NaN camera: %s", fg_raster_error(r));
    /* Mesh errors. */
    m->indices[7] = 100000;
    CHECK(fg_raster_set_mesh(r, m) == FG_EINVAL && strstr(fg_raster_error(r), "triangle 2 has vertex index 100000"),
          "bad index: %s", fg_raster_error(r));
    m->indices[7] = 0;
    fg_mesh empty = *m;
    empty.triangle_count = 0;
    CHECK(fg_raster_set_mesh(r, &empty) == FG_EINVAL && strstr(fg_raster_error(r), "no triangles"), "empty: %s",
          fg_raster_error(r));
    free(p);
    fg_test_mesh_free(m);
    fg_raster_destroy(r);
}

static void test_eval_motion(void) {
    const float base[6] = {1, 2, 3, 4, 5, 6};
    float shapes[12] = {1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 0, 0};
    float weights[4] = {0.5f, 0, 0.25f, -1};
    fg_motion m;
    memset(&m, 0, sizeof m);
    m.space = FG_SPACE_VERTICES;
    m.fps = 100;
    m.frames = 2;
    m.shape_count = 2;
    m.dim = 6;
    m.shapes = shapes;
    m.weights = weights;
    float out[6];
    char err[200] = "";
    CHECK(fg_raster_eval_motion(&m, base, 2, 1, out, err, sizeof err) == FG_OK, "%s", err);
    const float want[6] = {1.25f, 0, 3, 4, 5, 6.25f};
    for (int k = 0; k < 6; k++) CHECK(out[k] == want[k], "out[%d]=%g want %g", k, (double)out[k], (double)want[k]);
    CHECK(fg_raster_eval_motion(&m, base, 2, 2, out, err, sizeof err) == FG_EINVAL && strstr(err, "frame 2 is past"),
          "%s", err);
    CHECK(fg_raster_eval_motion(&m, base, 3, 0, out, err, sizeof err) == FG_EINVAL && strstr(err, "dimension 6"), "%s",
          err);
    m.space = FG_SPACE_MARKERS;
    CHECK(fg_raster_eval_motion(&m, base, 2, 0, out, err, sizeof err) == FG_EINVAL && strstr(err, "marker space"), "%s",
          err);
    CHECK(fg_raster_eval_motion(NULL, base, 2, 0, out, err, sizeof err) == FG_OK && out[5] == 6, "NULL motion");
}

/* Many shapes, some idle: each value is base + w_0 s_0 + w_1 s_1 + ...
 * summed in shape order, exactly as one pass per shape would. */
static void test_eval_motion_many_shapes(void) {
    enum { V = 5, D = 3 * V, J = 11 };
    float base[D], shapes[J * D], weights[J], out[D];
    for (int k = 0; k < D; k++) base[k] = 0.1f * (float)k - 0.7f;
    for (int i = 0; i < J * D; i++) shapes[i] = (float)((i * 37) % 23) / 7.0f - 1.5f;
    for (int j = 0; j < J; j++) weights[j] = j % 3 == 1 ? 0.0f : 0.3f * (float)j - 1.1f;
    fg_motion m;
    memset(&m, 0, sizeof m);
    m.space = FG_SPACE_VERTICES;
    m.fps = 100;
    m.frames = 1;
    m.shape_count = J;
    m.dim = D;
    m.shapes = shapes;
    m.weights = weights;
    char err[200] = "";
    CHECK(fg_raster_eval_motion(&m, base, V, 0, out, err, sizeof err) == FG_OK, "%s", err);
    for (int k = 0; k < D; k++) {
        volatile float want = base[k]; /* volatile: one rounding per step */
        for (int j = 0; j < J; j++)
            if (weights[j] != 0.0f) want = want + weights[j] * shapes[j * D + k];
        CHECK(out[k] == want, "out[%d]=%.9g want %.9g", k, (double)out[k], (double)want);
    }
}

/* The MediaPipe face: determinism across instances, and goldens. */
static void test_mediapipe(void) {
    char path[1024];
    snprintf(path, sizeof path, "%s/assets/mediapipe-canonical-face/canonical_face_model.obj", g_shared);
    fg_mesh *m = fg_test_mesh_obj(path, 10.0f);
    CHECK(m != NULL, "cannot read %s", path);
    if (!m) return;
    const int W = 320, H = 240;
    uint8_t *a = malloc((size_t)W * H * 3), *b = malloc((size_t)W * H * 3);
    const float yaws[2] = {0, 35};
    const char *names[2] = {"mediapipe_front", "mediapipe_three_quarter"};
    for (int v = 0; v < 2; v++) {
        fg_raster *r1 = make(W, H, 2, -1), *r2 = make(W, H, 2, -1);
        CHECK(fg_raster_set_mesh(r1, m) == FG_OK && fg_raster_set_mesh(r2, m) == FG_OK, "set_mesh");
        fg_camera cam = fg_camera_default();
        cam.yaw_deg = yaws[v];
        CHECK(fg_raster_draw(r1, m->positions, &cam, a) == FG_OK, "%s", fg_raster_error(r1));
        /* r2 draws something else first, so stale buffers would show. */
        cam.yaw_deg += 50;
        CHECK(fg_raster_draw(r2, m->positions, &cam, b) == FG_OK, "%s", fg_raster_error(r2));
        cam.yaw_deg -= 50;
        CHECK(fg_raster_draw(r2, m->positions, &cam, b) == FG_OK, "%s", fg_raster_error(r2));
        CHECK(memcmp(a, b, (size_t)W * H * 3) == 0, "%s: two renders differ", names[v]);
        snprintf(path, sizeof path, "%s/%s.png", g_golden, names[v]);
        char msg[300];
        CHECK(fg_test_image_golden(path, a, W, H, msg, sizeof msg) == 0, "%s", msg);
        fg_raster_destroy(r1);
        fg_raster_destroy(r2);
    }
    free(a);
    free(b);
    fg_test_mesh_free(m);
}

/* stb's PNG writer drops write errors: a full disk must still fail. */
static void test_png_full_disk(void) {
    uint8_t rgb[16 * 16 * 3] = {0};
    char err[256] = "";
    CHECK(fg_raster_write_png("/dev/full", 16, 16, rgb, err, sizeof err) == FG_EIO, "a full disk passed");
    CHECK(strstr(err, "/dev/full") && strstr(err, "No space left on device"), "message: %s", err);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: test_raster SHARED_DIR GOLDEN_DIR\n");
        return 2;
    }
    g_shared = argv[1];
    g_golden = argv[2];
    test_create_errors();
    test_sphere_coverage();
    test_depth_and_cracks();
    test_lighting_numbers();
    test_antialias();
    test_errors();
    test_eval_motion();
    test_eval_motion_many_shapes();
    test_mediapipe();
    test_png_full_disk();
    TEST_DONE();
}
