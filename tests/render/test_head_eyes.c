/* The default head's eyes and the default camera:
 *  - each eyeball's vertices are centred on its sphere, so a gaze layer
 *    that turns FG_PART_EYE vertices 15° about their centre keeps the
 *    eyeball in its socket: the turned sphere stays the same sphere, and a
 *    render of the turned eyes differs from the rest one only inside the
 *    eye openings;
 *  - the default camera (fg_render_frame_face) frames the face in a 16:9
 *    frame: chin to forehead fills at least 65 % of the frame height, and
 *    the render shows the head over the frame's whole height;
 *  - no banding on the cheek in the ¾ view: on a head of one colour the
 *    cheek's shading has few ridges (a band is a luminance ridge a few
 *    pixels wide);
 *  - no streaks over the eyes in neutral renders, straight on and in ¾.
 * usage: test_head_eyes [OUT_DIR]   (writes the renders there to look at) */
#include "fg_head.h"
#include "fg_head_shape.h"
#include "fg_raster.h"
#include "fg_render_args.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"

static const char *out_dir;

/* Cheek banding limit: the head whose face carried the midline's relief
 * across the cheeks measured 0.90 (left) and 0.95 (right); now 0.66, 0.69. */
#define CHEEK_BANDING_MAX 0.8

static fg_mesh as_mesh(const fg_head_mesh *h) {
    fg_mesh m;
    memset(&m, 0, sizeof m);
    m.header.struct_size = sizeof m;
    m.header.type = FG_TYPE_MESH;
    m.header.version = 1;
    m.vertex_count = h->vertex_count;
    m.positions = h->positions;
    m.normals = h->normals;
    m.uvs = h->uvs;
    m.colors = h->colors;
    m.parts = h->parts;
    m.triangle_count = h->triangle_count;
    m.indices = h->indices;
    m.face_xy = h->face_xy;
    memcpy(m.feature_vertex, h->feature_vertex, sizeof m.feature_vertex);
    memcpy(m.feature_pos, h->feature_pos, sizeof m.feature_pos);
    return m;
}

static void save(const char *name, int w, int ht, const uint8_t *rgb) {
    if (!out_dir) return;
    char path[1024], err[FG_RASTER_ERR_LEN];
    snprintf(path, sizeof path, "%s/%s.png", out_dir, name);
    fg_raster_write_png(path, w, ht, rgb, err, sizeof err);
}

/* Each eye's vertex centroid against its sphere's centre, and the largest
 * distance of a turned vertex from the rest sphere. */
static void check_eyes_centred(const fg_head_mesh *h) {
    double c[2][3] = {{0}}, n[2] = {0};
    for (size_t v = 0; v < h->vertex_count; v++) {
        if (h->parts[v] != FG_PART_EYE) continue;
        int e = h->positions[3 * v] > 0;
        for (int k = 0; k < 3; k++) c[e][k] += h->positions[3 * v + k];
        n[e]++;
    }
    for (int e = 0; e < 2; e++) {
        const double want[3] = {e ? FG_HEAD_EYE_X : -FG_HEAD_EYE_X, FG_HEAD_EYE_Y, FG_HEAD_EYEBALL_Z};
        double off = 0;
        for (int k = 0; k < 3; k++) off += (c[e][k] / n[e] - want[k]) * (c[e][k] / n[e] - want[k]);
        off = sqrt(off);
        printf("%s eye: %.0f vertices, centroid %.4f mm from the sphere's centre\n", e ? "left" : "right", n[e], off);
        CHECK(n[e] > 100 && off < 0.01, "%s eyeball's vertices are centred %.3f mm off its sphere",
              e ? "left" : "right", off);
    }
}

/* Turn the eyes by deg about the x axis (up/down) or y axis (left/right)
 * about their vertices' centre, as a gaze layer does. */
static void turn_eyes(const fg_head_mesh *h, float *pos, int axis, double deg) {
    double c[2][3] = {{0}}, n[2] = {0};
    for (size_t v = 0; v < h->vertex_count; v++) {
        if (h->parts[v] != FG_PART_EYE) continue;
        int e = h->positions[3 * v] > 0;
        for (int k = 0; k < 3; k++) c[e][k] += h->positions[3 * v + k];
        n[e]++;
    }
    double a = deg * 3.14159265358979 / 180, cs = cos(a), sn = sin(a);
    for (size_t v = 0; v < h->vertex_count; v++) {
        if (h->parts[v] != FG_PART_EYE) continue;
        int e = h->positions[3 * v] > 0, i = axis == 0 ? 1 : 0;
        double q[3];
        for (int k = 0; k < 3; k++) q[k] = h->positions[3 * v + k] - c[e][k] / n[e];
        double qi = cs * q[i] - sn * q[2], qz = sn * q[i] + cs * q[2];
        q[i] = qi;
        q[2] = qz;
        for (int k = 0; k < 3; k++) pos[3 * v + k] = (float)(q[k] + c[e][k] / n[e]);
    }
}

/* Turned 15° every way, the eyes change the render only inside the eye
 * openings: where the eyeballs show at rest. */
static void check_gaze_stays_in_socket(const fg_head_mesh *h) {
    enum { W = 640, H = 480 };
    char err[FG_RASTER_ERR_LEN];
    fg_mesh m = as_mesh(h);
    fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
    if (!CHECK(r && fg_raster_set_mesh(r, &m) == FG_OK, "the raster: %s", err)) {
        fg_raster_destroy(r);
        return;
    }
    fg_camera cam = fg_camera_default();
    fg_raster_frame_camera(r, &cam);
    cam.fov_deg = 6; /* both eyes across the frame */
    cam.target[0] = 0;
    cam.target[1] = FG_HEAD_EYE_Y;
    cam.target[2] = 30;
    uint8_t *rest = malloc((size_t)W * H * 3), *turned = malloc((size_t)W * H * 3);
    float *pos = malloc(h->vertex_count * 3 * sizeof *pos);
    memcpy(pos, h->positions, h->vertex_count * 3 * sizeof *pos);
    CHECK(fg_raster_draw(r, pos, &cam, rest) == FG_OK);
    save("gaze_ahead", W, H, rest);
    /* The eye openings in the image: where the eyeball shows at rest
     * (rendered once more with the eyes painted green), widened by 2
     * pixels for the anti-aliased rim. */
    float *green = malloc(h->vertex_count * 3 * sizeof *green);
    uint8_t *open = calloc((size_t)W * H, 1), *gimg = malloc((size_t)W * H * 3);
    memcpy(green, h->colors, h->vertex_count * 3 * sizeof *green);
    for (size_t v = 0; v < h->vertex_count; v++)
        if (h->parts[v] == FG_PART_EYE) green[3 * v] = 0, green[3 * v + 1] = 1, green[3 * v + 2] = 0;
    m.colors = green;
    CHECK(fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, pos, &cam, gimg) == FG_OK);
    m.colors = h->colors;
    CHECK(fg_raster_set_mesh(r, &m) == FG_OK);
    int opening = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *p = gimg + 3 * (y * W + x);
            if (!(p[1] > p[0] + 40 && p[1] > p[2] + 40)) continue;
            opening++;
            for (int dy = -2; dy <= 2; dy++)
                for (int dx = -2; dx <= 2; dx++)
                    if (y + dy >= 0 && y + dy < H && x + dx >= 0 && x + dx < W) open[(y + dy) * W + x + dx] = 1;
        }
    CHECK(opening > 1000, "the eyes show only %d pixels at rest", opening);
    const struct {
        const char *name;
        int axis;
        double deg;
    } gazes[] = {{"up", 0, -15}, {"down", 0, 15}, {"left", 1, 15}, {"right", 1, -15}};
    for (size_t g = 0; g < sizeof gazes / sizeof gazes[0]; g++) {
        turn_eyes(h, pos, gazes[g].axis, gazes[g].deg);
        if (!CHECK(fg_raster_draw(r, pos, &cam, turned) == FG_OK, "gaze %s", gazes[g].name)) continue;
        char name[32];
        snprintf(name, sizeof name, "gaze_%s", gazes[g].name);
        save(name, W, H, turned);
        int outside = 0, changed = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                const uint8_t *a = rest + 3 * (y * W + x), *b = turned + 3 * (y * W + x);
                int d = abs(a[0] - b[0]) + abs(a[1] - b[1]) + abs(a[2] - b[2]);
                if (d <= 24) continue;
                changed++;
                outside += !open[y * W + x];
            }
        printf("gaze %s: %d pixels change, %d outside the eye openings\n", gazes[g].name, changed, outside);
        CHECK(changed > 200, "gaze %s: the eyes did not turn (%d pixels change)", gazes[g].name, changed);
        CHECK(outside == 0, "gaze %s: %d pixels outside the eye openings change (the eyeball leaves its socket)",
              gazes[g].name, outside);
    }
    free(rest);
    free(turned);
    free(pos);
    free(green);
    free(open);
    free(gimg);
    fg_raster_destroy(r);
}

/* Image row (0 at the top) of a point seen by cam, as fg_raster projects. */
static double image_row(const fg_camera *cam, const float p[3], int H) {
    const double yaw = cam->yaw_deg * 3.14159265358979 / 180, pitch = cam->pitch_deg * 3.14159265358979 / 180;
    const double back[3] = {sin(yaw) * cos(pitch), sin(pitch), cos(yaw) * cos(pitch)};
    const double right[3] = {cos(yaw), 0, -sin(yaw)};
    const double up[3] = {back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
                          back[0] * right[1] - back[1] * right[0]};
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = p[k] - (cam->target[k] + cam->distance * back[k]);
    double py = d[0] * up[0] + d[1] * up[1] + d[2] * up[2], pz = -(d[0] * back[0] + d[1] * back[1] + d[2] * back[2]);
    double focal = H * 0.5 / tan(0.5 * cam->fov_deg * 3.14159265358979 / 180);
    return H * 0.5 - focal * py / pz;
}

static void check_face_framing(const fg_head_mesh *h) {
    enum { W = 1280, H = 720 };
    fg_mesh m = as_mesh(h);
    fg_camera cam = fg_camera_default();
    CHECK(fg_render_frame_face(&m, W, H, &cam) == 0, "the default head's face cannot be framed");
    double top = image_row(&cam, h->feature_pos[FG_FP_FOREHEAD], H),
           bottom = image_row(&cam, h->feature_pos[FG_FP_CHIN], H);
    double fill = (bottom - top) / H;
    printf("16:9 default camera: chin to forehead fills %.1f %% of the height (rows %.0f to %.0f of %d)\n", 100 * fill,
           top, bottom, H);
    CHECK(fill >= 0.65 && top > 0 && bottom < H, "chin to forehead fills %.1f %% of the frame (rows %.0f..%.0f)",
          100 * fill, top, bottom);
    /* The render: the head spans the frame's height at its centre column. */
    char err[FG_RASTER_ERR_LEN];
    fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
    uint8_t *rgb = malloc((size_t)W * H * 3);
    if (CHECK(r && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, h->positions, &cam, rgb) == FG_OK,
              "the 16:9 render: %s", err)) {
        save("framing_16x9", W, H, rgb);
        int skin_rows = 0;
        for (int y = 0; y < H; y++) {
            const uint8_t *p = rgb + 3 * (y * W + W / 2);
            skin_rows += p[0] > p[2] + 30; /* warm skin, not the blue-grey background */
        }
        printf("16:9 default camera: the head covers %d of %d rows at the centre column\n", skin_rows, H);
        CHECK(skin_rows > 0.9 * H, "the head covers only %d of %d rows", skin_rows, H);
    }
    /* Without feature points there is no face to frame: cam unchanged. */
    fg_mesh none = m;
    memset(none.feature_pos, 0, sizeof none.feature_pos);
    fg_camera c2 = fg_camera_default();
    CHECK(fg_render_frame_face(&none, W, H, &c2) == -1 && c2.auto_frame == 1, "a mesh without features was framed");
    free(rgb);
    fg_raster_destroy(r);
}

static double lum(const uint8_t *rgb, int i) {
    return 0.299 * rgb[3 * i] + 0.587 * rgb[3 * i + 1] + 0.114 * rgb[3 * i + 2];
}

/* Mean over the masked pixels of |L - (L above + L below) / 2| with the
 * neighbours k rows away: horizontal bands about 2k pixels wide count, a
 * smooth gradient does not. */
static double band_ridges(const uint8_t *rgb, const uint8_t *mask, int w, int ht, int k, int *count) {
    double sum = 0;
    int n = 0;
    for (int y = k; y < ht - k; y++)
        for (int x = 0; x < w; x++) {
            int i = y * w + x, u = i - k * w, d = i + k * w;
            if (!mask[i] || !mask[u] || !mask[d]) continue;
            sum += fabs(lum(rgb, i) - 0.5 * (lum(rgb, u) + lum(rgb, d)));
            n++;
        }
    *count = n;
    return n ? sum / n : 0;
}

/* The ¾ views of a head of one skin colour: banding on the cheek (below the
 * eye socket, beside the nasolabial fold, above the jaw). */
static void check_cheek_banding(const fg_head_mesh *h) {
    enum { W = 480, H = 360 };
    size_t V = h->vertex_count;
    float *flat = malloc(V * 3 * sizeof *flat), *code = malloc(V * 3 * sizeof *code);
    uint8_t *rgb = malloc((size_t)W * H * 3), *cimg = malloc((size_t)W * H * 3), *mask = malloc((size_t)W * H);
    for (size_t i = 0; i < V; i++) {
        const float *p = &h->positions[3 * i];
        int cheek =
            i < h->skin_vertex_count && p[2] > 0 && p[1] > -45 && p[1] < -2 && fabsf(p[0]) > 38 && fabsf(p[0]) < 64;
        const float skin[3] = {0.62f, 0.40f, 0.30f};
        for (int k = 0; k < 3; k++) flat[3 * i + k] = h->parts[i] == FG_PART_EYE ? h->colors[3 * i + k] : skin[k];
        code[3 * i] = cheek ? 0 : 1;
        code[3 * i + 1] = 0;
        code[3 * i + 2] = cheek ? 1 : 0;
    }
    fg_mesh m = as_mesh(h);
    char err[FG_RASTER_ERR_LEN];
    for (int side = 0; side < 2; side++) {
        fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
        fg_camera cam = fg_camera_default();
        cam.yaw_deg = side ? -35 : 35;
        cam.pitch_deg = 8;
        int ok = r && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_frame_camera(r, &cam) == FG_OK;
        cam.fov_deg = 12;
        cam.target[0] = side ? -40 : 40;
        cam.target[1] = -20;
        cam.target[2] = 30;
        m.colors = code;
        ok = ok && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, h->positions, &cam, cimg) == FG_OK;
        m.colors = flat;
        ok = ok && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, h->positions, &cam, rgb) == FG_OK;
        m.colors = h->colors;
        fg_raster_destroy(r);
        if (!CHECK(ok, "the %s cheek render", side ? "right" : "left")) continue;
        save(side ? "cheek_right" : "cheek_left", W, H, rgb);
        for (int i = 0; i < W * H; i++) mask[i] = cimg[3 * i + 2] > cimg[3 * i] + 30;
        int n = 0;
        double e = band_ridges(rgb, mask, W, H, 6, &n);
        printf("%s 3/4 view: cheek banding %.3f over %d pixels\n", side ? "right" : "left", e, n);
        CHECK(n > 5000, "only %d cheek pixels", n);
        CHECK(e < CHEEK_BANDING_MAX, "%s 3/4 view: cheek banding %.3f (limit %.2f)", side ? "right" : "left", e,
              CHEEK_BANDING_MAX);
    }
    free(flat);
    free(code);
    free(rgb);
    free(cimg);
    free(mask);
}

/* Mean over the masked pixels of |L - (L left + L right) / 2| with the
 * neighbours k pixels away: streaks running up and down the lid, about
 * 2k pixels wide, count; shading that changes smoothly across does not. */
static double across_ridges(const uint8_t *rgb, const uint8_t *mask, int w, int ht, int k, int *count) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < ht; y++)
        for (int x = k; x < w - k; x++) {
            int i = y * w + x;
            if (!mask[i] || !mask[i - k] || !mask[i + k]) continue;
            sum += fabs(lum(rgb, i) - 0.5 * (lum(rgb, i - k) + lum(rgb, i + k)));
            n++;
        }
    *count = n;
    return n ? sum / n : 0;
}

/* The skin over the eyes: the upper lids and the hollow under the brow,
 * from 2.5 mm above the rims (the lash line is meant to be darker) up to
 * the brows. */
static int over_eye(const fg_head_mesh *h, size_t v) {
    const float *p = &h->positions[3 * v];
    double q[3] = {p[0], p[1], p[2]}, ax = fabs(p[0]);
    return v < h->skin_vertex_count && p[2] > 10 && ax > 14 && ax < 50 && p[1] > FG_HEAD_EYE_Y && p[1] < 44 &&
           fg_head_shape_eye_sd(q) > 2.5;
}

/* Neutral renders of a head of one skin colour, straight on and in ¾ from
 * either side: the skin over the eyes shades smoothly, without the streaks
 * up and down the lids that a band of long thin triangles drew there (rays
 * grazing the hollow under the brow skipped several mm of skin between two
 * rows).  Limits per view: the head with those triangles measured 1.88
 * straight on and 0.68 / 0.71 in ¾. */
static void check_eye_streaks(const fg_head_mesh *h) {
    enum { W = 480, H = 360 };
    size_t V = h->vertex_count;
    float *flat = malloc(V * 3 * sizeof *flat), *code = malloc(V * 3 * sizeof *code);
    uint8_t *rgb = malloc((size_t)W * H * 3), *cimg = malloc((size_t)W * H * 3), *mask = malloc((size_t)W * H);
    for (size_t i = 0; i < V; i++) {
        const float skin[3] = {0.62f, 0.40f, 0.30f};
        int in = over_eye(h, i);
        for (int k = 0; k < 3; k++) flat[3 * i + k] = h->parts[i] == FG_PART_EYE ? h->colors[3 * i + k] : skin[k];
        code[3 * i] = in ? 0 : 1;
        code[3 * i + 1] = 0;
        code[3 * i + 2] = in ? 1 : 0;
    }
    const struct {
        const char *name;
        double yaw, x, fov, limit;
    } views[] = {{"eyes_front", 0, 0, 5.5, 1.3}, {"eyes_left", 35, 30, 3.5, 0.6}, {"eyes_right", -35, -30, 3.5, 0.6}};
    fg_mesh m = as_mesh(h);
    char err[FG_RASTER_ERR_LEN];
    for (size_t s = 0; s < sizeof views / sizeof views[0]; s++) {
        fg_raster *r = fg_raster_create(W, H, NULL, err, sizeof err);
        fg_camera cam = fg_camera_default();
        cam.yaw_deg = views[s].yaw;
        cam.pitch_deg = 5;
        int ok = r && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_frame_camera(r, &cam) == FG_OK;
        cam.fov_deg = views[s].fov;
        cam.target[0] = views[s].x;
        cam.target[1] = 28;
        cam.target[2] = 30;
        m.colors = code;
        ok = ok && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, h->positions, &cam, cimg) == FG_OK;
        m.colors = flat;
        ok = ok && fg_raster_set_mesh(r, &m) == FG_OK && fg_raster_draw(r, h->positions, &cam, rgb) == FG_OK;
        m.colors = h->colors;
        fg_raster_destroy(r);
        if (!CHECK(ok, "the %s render", views[s].name)) continue;
        save(views[s].name, W, H, rgb);
        for (int i = 0; i < W * H; i++) mask[i] = cimg[3 * i + 2] > cimg[3 * i] + 30;
        int n = 0;
        double e = across_ridges(rgb, mask, W, H, 6, &n);
        printf("%s: streaks over the eyes %.3f over %d pixels (limit %.2f)\n", views[s].name, e, n, views[s].limit);
        CHECK(n > 5000, "%s: only %d pixels over the eyes", views[s].name, n);
        CHECK(e < views[s].limit, "%s: streaks over the eyes %.3f (limit %.2f)", views[s].name, e, views[s].limit);
    }
    free(flat);
    free(code);
    free(rgb);
    free(cimg);
    free(mask);
}

int main(int argc, char **argv) {
    out_dir = argc > 1 ? argv[1] : NULL;
    fg_head_mesh h;
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, &h) != 0) {
        fprintf(stderr, "head build failed\n");
        return 1;
    }
    check_eyes_centred(&h);
    check_gaze_stays_in_socket(&h);
    check_face_framing(&h);
    check_cheek_banding(&h);
    check_eye_streaks(&h);
    fg_head_free(&h);
    TEST_DONE();
}
