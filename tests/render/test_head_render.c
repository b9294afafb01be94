/* Renders of the generated default head: goldens (front, three-quarter,
 * mouth open by a synthetic jaw motion), determinism, and that an open
 * mouth shows a dark interior where the closed one shows lips.
 * usage: test_head_render GOLDEN_DIR   (FG_UPDATE_GOLDEN=1 rewrites goldens) */
#include "fg_head.h"
#include "fg_raster.h"
#include "fg_test_image.h"
#include "fg_test_mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"

enum { W = 480, H = 360 };

/* Pixels inside the rectangle that are mouth interior (dark: all channels
 * < 45) or teeth (light and unsaturated) — neither skin nor lips. */
static void mouth_pixels(const uint8_t *img, int x0, int y0, int x1, int y1, int *dark, int *teeth) {
    *dark = *teeth = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            const uint8_t *p = img + 3 * (y * W + x);
            int mx = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
            int mn = p[0] < p[1] ? (p[0] < p[2] ? p[0] : p[2]) : (p[1] < p[2] ? p[1] : p[2]);
            *dark += mx < 45;
            *teeth += mn > 140 && mx - mn < 30;
        }
}

/* FNV-1a over the mesh data the renderer reads: when the head
 * generator changes, the goldens must be looked at and remade, and the
 * failure should say so rather than look like a renderer bug. */
static uint64_t fnv(uint64_t h, const void *p, size_t n) {
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

static int check_fingerprint(const char *dir, const fg_head_mesh *hm) {
    uint64_t h = 1469598103934665603ull;
    h = fnv(h, hm->positions, hm->vertex_count * 3 * sizeof(float));
    h = fnv(h, hm->colors, hm->vertex_count * 3 * sizeof(float));
    h = fnv(h, hm->parts, hm->vertex_count);
    h = fnv(h, hm->indices, hm->triangle_count * 3 * sizeof(uint32_t));
    char path[1024], want[64] = "", got[64];
    snprintf(path, sizeof path, "%s/head_fingerprint.txt", dir);
    snprintf(got, sizeof got, "%016llx", (unsigned long long)h);
    const char *upd = getenv("FG_UPDATE_GOLDEN");
    if (upd && !strcmp(upd, "1")) {
        FILE *f = fopen(path, "w");
        if (!f) return 1;
        fprintf(f, "%s\n", got);
        return fclose(f) != 0;
    }
    FILE *f = fopen(path, "r");
    if (f) {
        if (!fgets(want, sizeof want, f)) want[0] = 0;
        fclose(f);
    }
    want[strcspn(want, "\n")] = 0;
    if (strcmp(want, got)) {
        fprintf(stderr,
                "the default head changed since the goldens were made (mesh fingerprint %s, goldens from %s):\n"
                "look at the new renders (*.actual.png here) and remake the goldens with FG_UPDATE_GOLDEN=1\n",
                got, want[0] ? want : "none");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: test_head_render GOLDEN_DIR\n");
        return 2;
    }
    fg_head_mesh hm;
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &hm)) {
        fprintf(stderr, "fg_head_build failed\n");
        return 1;
    }
    CHECK(check_fingerprint(argv[1], &hm) == 0, "head fingerprint");
    fg_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = hm.vertex_count;
    m.positions = hm.positions;
    m.normals = hm.normals;
    m.uvs = hm.uvs;
    m.colors = hm.colors;
    m.parts = hm.parts;
    m.lip_side = hm.lip_side;
    m.triangle_count = hm.triangle_count;
    m.indices = hm.indices;
    memcpy(m.feature_pos, hm.feature_pos, sizeof m.feature_pos);

    float *shape = malloc(m.vertex_count * 3 * sizeof(float)), *pos = malloc(m.vertex_count * 3 * sizeof(float));
    float weights[2] = {0.0f, 1.0f};
    fg_test_jaw_shape(&m, 12.0f, shape);
    fg_motion mo;
    memset(&mo, 0, sizeof mo);
    mo.space = FG_SPACE_VERTICES;
    mo.fps = 100;
    mo.frames = 2;
    mo.shape_count = 1;
    mo.dim = 3 * m.vertex_count;
    mo.shapes = shape;
    mo.weights = weights;

    char err[FG_RASTER_ERR_LEN], msg[400], path[1024];
    fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
    CHECK(r && fg_raster_set_mesh(r, &m) == FG_OK, "%s", r ? fg_raster_error(r) : err);
    uint8_t *img[3], *again = malloc((size_t)W * H * 3);
    const char *names[3] = {"head_front", "head_three_quarter", "head_mouth_open"};
    for (int v = 0; v < 3; v++) {
        img[v] = malloc((size_t)W * H * 3);
        fg_camera cam = fg_camera_default();
        if (v == 1) {
            cam.yaw_deg = 35;
            cam.pitch_deg = 8;
        }
        CHECK(fg_raster_eval_motion(&mo, m.positions, m.vertex_count, v == 2, pos, err, sizeof err) == FG_OK, "%s",
              err);
        CHECK(fg_raster_draw(r, pos, &cam, img[v]) == FG_OK, "%s: %s", names[v], fg_raster_error(r));
        CHECK(fg_raster_draw(r, pos, &cam, again) == FG_OK && memcmp(img[v], again, (size_t)W * H * 3) == 0,
              "%s: two renders differ", names[v]);
        snprintf(path, sizeof path, "%s/%s.png", argv[1], names[v]);
        CHECK(fg_test_image_golden(path, img[v], W, H, msg, sizeof msg) == 0, "%s", msg);
    }
    /* The mouth: project the inner lip midpoints' neighbourhood.  With the
     * default front camera the mouth lies near the image centre line, in
     * the lower half; search a generous box there. */
    int x0 = W / 2 - 50, x1 = W / 2 + 50, y0 = H / 2, y1 = H * 3 / 4 + 20;
    int dark_closed, teeth_closed, dark_open, teeth_open;
    mouth_pixels(img[0], x0, y0, x1, y1, &dark_closed, &teeth_closed);
    mouth_pixels(img[2], x0, y0, x1, y1, &dark_open, &teeth_open);
    CHECK(dark_closed + teeth_closed == 0, "closed mouth shows %d dark and %d teeth pixels", dark_closed, teeth_closed);
    CHECK(dark_open >= 30 && teeth_open >= 300,
          "open mouth shows only %d dark and %d teeth pixels (want >= 30, >= 300)", dark_open, teeth_open);
    /* The upper half (eyes, brows) does not change when only the jaw moves. */
    CHECK(memcmp(img[0], img[2], (size_t)W * (H / 3) * 3) == 0, "opening the jaw changed the top third of the image");
    printf("render.head: mouth box: closed %d dark / %d teeth pixels, open %d / %d\n", dark_closed, teeth_closed,
           dark_open, teeth_open);
    for (int v = 0; v < 3; v++) free(img[v]);
    free(again);
    free(shape);
    free(pos);
    fg_raster_destroy(r);
    fg_head_free(&hm);
    TEST_DONE();
}
