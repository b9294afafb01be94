#define _POSIX_C_SOURCE 200809L
/* fg_bind on the MediaPipe face: D, feature points, marker binding, lip
 * sides and cuts; the index binding (.glb) and the position binding
 * (.assimp.glb, other vertex order) give the same bound head; malformed
 * bindings fail with file, line:col or JSON path. */
#include "test_util.h"

#include "fg_capture_layout.h"

#include <cjson/cJSON.h>
#include <time.h>

static char g_glb[512], g_assimp[512], g_bind_index[512], g_bind_pos[512];

static void check_head(const fg_mesh *m, const char *what) {
    CHECK(m->vertex_count == 468 && m->triangle_count == 898, "%s: sizes", what);
    /* Capture space is the MediaPipe face ×10 in mm; the file is in cm. */
    CHECK(m->mesh_scale > 0.09f && m->mesh_scale < 0.11f, "%s: mesh_scale %g (cm per mm ≈ 0.1)", what, m->mesh_scale);
    CHECK(m->capture_rotation[0] > 0.99f && m->capture_rotation[4] > 0.99f && m->capture_rotation[8] > 0.99f,
          "%s: R ≈ identity (same axes)", what);
    CHECK_NEAR(m->feature_pos[FG_FP_NOSE_TIP][2], 7.58658, 1e-4, "nose tip z");
    CHECK_NEAR(m->feature_pos[FG_FP_CHIN][1], -9.403378, 1e-4, "chin y");
    /* Face coordinates: outer eye corners at 0.25 / 0.75, chin 0, forehead 1. */
    uint32_t ro = m->feature_vertex[FG_FP_RIGHT_EYE_OUTER], lo = m->feature_vertex[FG_FP_LEFT_EYE_OUTER];
    CHECK_NEAR(m->face_xy[2 * ro], 0.25, 1e-5, "right eye outer x");
    CHECK_NEAR(m->face_xy[2 * lo], 0.75, 1e-5, "left eye outer x");
    CHECK_NEAR(m->face_xy[2 * m->feature_vertex[FG_FP_CHIN] + 1], 0.0, 1e-5, "chin y");
    CHECK_NEAR(m->face_xy[2 * m->feature_vertex[FG_FP_FOREHEAD] + 1], 1.0, 1e-5, "forehead y");
    CHECK(m->marker_count == FG_CAPTURE_MARKER_COUNT, "%s: %zu markers", what, m->marker_count);
    int lost = 0;
    for (size_t k = 0; k < m->marker_count; k++) {
        lost += m->marker_lost[k];
        CHECK(m->marker_vertex[k] < 468, "marker %zu vertex", k);
        /* Bound points lie on the surface near their vertex (< 2 cm). */
        const float *p = m->marker_pos + 3 * k, *q = m->positions + 3 * m->marker_vertex[k];
        double d = sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
        CHECK(d < 2.0, "marker %s: %g cm from its vertex", m->marker_names[k], d);
        int side = m->lip_side[m->marker_vertex[k]];
        if (m->marker_groups[k] == FG_MG_UPPER_LIP)
            CHECK(side != 2, "upper-lip marker %s bound below the mouth", m->marker_names[k]);
        if (m->marker_groups[k] == FG_MG_LOWER_LIP)
            CHECK(side != 1, "lower-lip marker %s bound above the mouth", m->marker_names[k]);
    }
    CHECK(lost == FG_CAPTURE_LOST_COUNT, "%s: %d lost markers", what, lost);
    CHECK(m->lip_side != NULL && m->cut_edge_count > 0, "%s: %zu cut edges", what, m->cut_edge_count);
}

/* Contour membership from the index binding. */
static const int upper[] = {191, 80, 81, 82, 13, 312, 311, 310, 415};
static const int lower[] = {95, 88, 178, 87, 14, 317, 402, 318, 324};

static void test_mediapipe(void) {
    char err[600];
    arena a1 = {0}, a2 = {0};
    fg_mesh m1, m2;
    int r1 = bind_files(g_glb, g_bind_index, &m1, &a1, err, sizeof err);
    CHECK(r1 == 0, "index binding: %s", err);
    int r2 = bind_files(g_assimp, g_bind_pos, &m2, &a2, err, sizeof err);
    CHECK(r2 == 0, "position binding: %s", err);
    if (r1 || r2) goto done;
    check_head(&m1, "glb");
    check_head(&m2, "assimp");
    for (size_t i = 0; i < sizeof upper / sizeof *upper; i++) {
        CHECK(m1.lip_side[upper[i]] == 1, "upper inner lip vertex %d side %d", upper[i], m1.lip_side[upper[i]]);
        CHECK(m1.lip_side[lower[i]] == 2, "lower inner lip vertex %d side %d", lower[i], m1.lip_side[lower[i]]);
    }
    CHECK(m1.lip_side[78] == 0 && m1.lip_side[308] == 0, "mouth corners carry no side");
    CHECK(m1.lip_side[0] == 1 && m1.lip_side[17] == 2, "outer lip midpoints: 0 above (%d), 17 below (%d)",
          m1.lip_side[0], m1.lip_side[17]);
    CHECK(m1.lip_side[10] == 0 && m1.lip_side[152] == 0, "forehead and chin are away from the mouth");
    /* The edge joining the inner lip midpoints 13-14 is cut. */
    int cut_13_14 = 0;
    for (size_t e = 0; e < m1.cut_edge_count; e++) {
        uint32_t x = m1.cut_edges[2 * e], y = m1.cut_edges[2 * e + 1];
        cut_13_14 |= (x == 13 && y == 14) || (x == 14 && y == 13);
    }
    CHECK(cut_13_14, "edge 13-14 across the closed mouth is cut");
    CHECK(m1.parts[13] == FG_PART_LIP && m1.parts[14] == FG_PART_LIP && m1.parts[10] == FG_PART_SKIN, "parts");
    /* Same head from both files: D and every bound marker agree. */
    CHECK_NEAR(m1.mesh_scale, m2.mesh_scale, 1e-6, "same scale");
    double worst = 0;
    for (size_t k = 0; k < m1.marker_count; k++)
        for (int c = 0; c < 3; c++) worst = fmax(worst, fabs(m1.marker_pos[3 * k + c] - m2.marker_pos[3 * k + c]));
    CHECK(worst < 1e-4, "bound markers differ by %g cm between the two files", worst);
    for (size_t k = 0; k < m1.marker_count; k++) {
        double d = 0;
        for (int c = 0; c < 3; c++) d = fmax(d, fabs(m1.marker_pos[3 * k + c] - m2.marker_pos[3 * k + c]));
        if (d > 1e-4)
            printf("  %s group %d: %g (%g %g %g) vs (%g %g %g)\n", m1.marker_names[k], m1.marker_groups[k], d,
                   m1.marker_pos[3 * k], m1.marker_pos[3 * k + 1], m1.marker_pos[3 * k + 2], m2.marker_pos[3 * k],
                   m2.marker_pos[3 * k + 1], m2.marker_pos[3 * k + 2]);
    }
    size_t s1 = 0, s2 = 0;
    for (size_t v = 0; v < 468; v++) {
        s1 += m1.lip_side[v] != 0;
        s2 += m2.lip_side[v] != 0;
    }
    CHECK(s1 == s2 && m1.cut_edge_count == m2.cut_edge_count, "same cuts: %zu/%zu labelled, %zu/%zu cut edges", s1, s2,
          m1.cut_edge_count, m2.cut_edge_count);
    printf("mediapipe: scale %.5f, %zu lip-side vertices, %zu cut edges\n", m1.mesh_scale, s1, m1.cut_edge_count);
done:
    arena_free(&a1);
    arena_free(&a2);
}

/* Run fg_bind on the index binding modified by `edit` and compare the
 * error with `expected` exactly. */
static void expect(const char *text, const char *expected) {
    char err[600] = "";
    arena a = {0};
    fg_mesh m;
    int rc = bind_text(g_glb, "b.json", text, &m, &a, err, sizeof err);
    CHECK(rc == FG_EINVAL, "rc %d for expected error \"%s\"", rc, expected);
    CHECK(strcmp(err, expected) == 0, "\n  got      \"%s\"\n  expected \"%s\"", err, expected);
    arena_free(&a);
}

static char *edited(void (*edit)(cJSON *)) {
    char *text = slurp(g_bind_index);
    cJSON *j = cJSON_Parse(text);
    free(text);
    edit(j);
    char *out = cJSON_Print(j);
    cJSON_Delete(j);
    return out;
}

static void e_range(cJSON *j) {
    cJSON_ReplaceItemInObject(cJSON_GetObjectItem(j, "features"), "chin", cJSON_CreateNumber(9999));
}
static void e_missing(cJSON *j) { cJSON_DeleteItemFromObject(cJSON_GetObjectItem(j, "features"), "forehead"); }
static void e_lower(cJSON *j) { cJSON_DeleteItemFromObject(j, "lower_inner_lip"); }
static void e_contour(cJSON *j) {
    cJSON_ReplaceItemInArray(cJSON_GetObjectItem(j, "upper_inner_lip"), 2, cJSON_CreateNumber(468));
}
static void e_key(cJSON *j) { cJSON_AddStringToObject(j, "colour", "pink"); }
static void e_frac(cJSON *j) {
    cJSON_ReplaceItemInObject(cJSON_GetObjectItem(j, "features"), "nose_tip", cJSON_CreateNumber(4.5));
}
static void e_pos(cJSON *j) {
    double far[3] = {100, 100, 100};
    cJSON_ReplaceItemInObject(cJSON_GetObjectItem(j, "features"), "nose_tip", cJSON_CreateDoubleArray(far, 3));
}
static void e_swap(cJSON *j) {
    cJSON *f = cJSON_GetObjectItem(j, "features");
    cJSON_ReplaceItemInObject(f, "right_eye_outer", cJSON_CreateNumber(263));
    cJSON_ReplaceItemInObject(f, "left_eye_outer", cJSON_CreateNumber(33));
    cJSON_ReplaceItemInObject(f, "right_eye_inner", cJSON_CreateNumber(362));
    cJSON_ReplaceItemInObject(f, "left_eye_inner", cJSON_CreateNumber(133));
    cJSON_ReplaceItemInObject(f, "right_mouth_corner", cJSON_CreateNumber(291));
    cJSON_ReplaceItemInObject(f, "left_mouth_corner", cJSON_CreateNumber(61));
}
static void e_version(cJSON *j) { cJSON_ReplaceItemInObject(j, "fg_binding", cJSON_CreateNumber(2)); }
static void e_lid(cJSON *j) {
    cJSON_DeleteItemFromObject(cJSON_GetArrayItem(cJSON_GetObjectItem(j, "eyelids"), 1), "lower");
}

static void test_errors(void) {
    expect("{\n  \"fg_binding\": 1,\n  \"features\": {\"chin\": 152,, }\n}\n", "b.json:3:29: malformed JSON");
    expect("", "b.json:1:1: malformed JSON");
    expect("[1, 2]", "b.json: a binding file is a JSON object");
    expect("{\"features\": {}}", "b.json: fg_binding: missing format version (\"fg_binding\": 1)");
    struct {
        void (*edit)(cJSON *);
        const char *msg;
    } cases[] = {
        {e_range, "b.json: features.chin: vertex index 9999 out of range (the mesh has 468 vertices)"},
        {e_missing, "b.json: features.forehead: missing feature point"},
        {e_lower, "b.json: lower_inner_lip: missing: give both inner lip contours or neither"},
        {e_contour, "b.json: upper_inner_lip[2]: vertex index 468 out of range (the mesh has 468 vertices)"},
        {e_key, "b.json: colour: unknown key (expected fg_binding, mesh, features, upper_inner_lip, lower_inner_lip, "
                "eyelids, match_tolerance)"},
        {e_frac, "b.json: features.nose_tip: vertex index must be an integer, got 4.5"},
        {e_pos, "b.json: features.nose_tip: no vertex within 0.0255407 of [100, 100, 100] (nearest is vertex 332 at "
                "distance 164.419)"},
        {e_swap, "b.json: features: left and right feature points are swapped (the subject's left is +x in capture "
                 "space)"},
        {e_version, "b.json: fg_binding: unsupported version (expected 1)"},
        {e_lid, "b.json: eyelids[1].lower: missing"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *t = edited(cases[i].edit);
        expect(t, cases[i].msg);
        free(t);
    }
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* The index binding with every contour `len` entries long (its own
 * vertices repeated). */
static char *long_contours(int len) {
    char *text = slurp(g_bind_index);
    cJSON *j = cJSON_Parse(text);
    free(text);
    cJSON *lids = cJSON_GetObjectItem(j, "eyelids");
    cJSON *k[6] = {cJSON_GetObjectItem(j, "upper_inner_lip"),
                   cJSON_GetObjectItem(j, "lower_inner_lip"),
                   cJSON_GetObjectItem(cJSON_GetArrayItem(lids, 0), "upper"),
                   cJSON_GetObjectItem(cJSON_GetArrayItem(lids, 0), "lower"),
                   cJSON_GetObjectItem(cJSON_GetArrayItem(lids, 1), "upper"),
                   cJSON_GetObjectItem(cJSON_GetArrayItem(lids, 1), "lower")};
    for (int c = 0; c < 6; c++) {
        int n = cJSON_GetArraySize(k[c]);
        for (int i = n; i < len; i++)
            cJSON_AddItemToArray(k[c], cJSON_CreateNumber(cJSON_GetArrayItem(k[c], i % n)->valuedouble));
    }
    char *out = cJSON_PrintUnformatted(j);
    cJSON_Delete(j);
    return out;
}

/* A 600 KB binding of 100k-vertex contours once took ~25 s (every vertex
 * and edge searched every contour): it is refused at once; contours at the
 * limit bind in well under a second. */
static void test_big_binding(void) {
    char err[600] = "";
    arena a = {0};
    fg_mesh m;
    char *text = long_contours(100000);
    double t0 = now_s();
    int rc = bind_text(g_glb, "big.json", text, &m, &a, err, sizeof err);
    double dt = now_s() - t0;
    CHECK(rc == FG_EINVAL && strstr(err, "big.json: upper_inner_lip: 100000 vertices: a contour has at most 4096"),
          "rc %d: %s", rc, err);
    CHECK(dt < 5, "a binding of %zu bytes took %.1f s", strlen(text), dt);
    free(text);
    arena_free(&a);
    text = long_contours(4096);
    t0 = now_s();
    rc = bind_text(g_glb, "big.json", text, &m, &a, err, sizeof err);
    dt = now_s() - t0;
    CHECK(rc == FG_OK, "rc %d: %s", rc, err);
    CHECK(dt < 5, "contours of 4096 vertices took %.1f s", dt);
    free(text);
    arena_free(&a);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s MEDIAPIPE_ASSET_DIR BINDING_DIR\n", argv[0]);
        return 2;
    }
    snprintf(g_glb, sizeof g_glb, "%s/canonical_face_model.glb", argv[1]);
    snprintf(g_assimp, sizeof g_assimp, "%s/canonical_face_model.assimp.glb", argv[1]);
    snprintf(g_bind_index, sizeof g_bind_index, "%s/canonical_face_model.binding.json", argv[2]);
    snprintf(g_bind_pos, sizeof g_bind_pos, "%s/canonical_face_model.assimp.binding.json", argv[2]);
    test_mediapipe();
    test_errors();
    test_big_binding();
    TEST_DONE();
}
