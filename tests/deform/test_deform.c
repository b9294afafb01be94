/* The deformer against eq. (1)-(3), computed independently here:
 *  1. a straight strip where surface distance equals Euclidean distance;
 *  2. the MediaPipe face with this file's own O(V^2) Dijkstra (same cut
 *     and seed rules as documented in fg_deform.h);
 *  3. the mouth: lower-lip, chin and jaw markers moving down open the
 *     closed MediaPipe mouth and leave the upper lip in place — and without
 *     the binding's cut the upper lip is dragged along; the same on the
 *     generated default head, whose mouth is a hole. */
#include "test_util.h"

#include "fg_capture_layout.h"
#include "fg_deform.h"

static char g_glb[512], g_bind[512];

/* The fade of fg_deform.h, written out: 1 up to radius - fade, then
 * 1 - smoothstep down to 0 at the radius. */
static double fade_factor(double rmin, double radius, double fade) {
    if (fade <= 0 || rmin <= radius - fade) return 1.0;
    double t = (rmin - (radius - fade)) / fade;
    if (t >= 1) return 0.0;
    return 1.0 - t * t * (3.0 - 2.0 * t);
}

/* ---- 1. strip: r is exactly |x_i - x_k| on the bottom row ------------ */

static void test_strip(void) {
    enum { N = 40 };
    const double h = 2.5;
    float pos[2 * N * 3];
    uint32_t idx[(N - 1) * 6];
    for (int i = 0; i < N; i++) {
        float *b = pos + 3 * i, *t = pos + 3 * (N + i);
        b[0] = (float)(i * h);
        b[1] = 0;
        b[2] = 0;
        t[0] = (float)(i * h);
        t[1] = (float)h;
        t[2] = 0;
    }
    for (int i = 0; i + 1 < N; i++) {
        uint32_t *q = idx + 6 * i;
        q[0] = (uint32_t)i;
        q[1] = (uint32_t)i + 1;
        q[2] = (uint32_t)(N + i + 1);
        q[3] = (uint32_t)i;
        q[4] = (uint32_t)(N + i + 1);
        q[5] = (uint32_t)(N + i);
    }
    enum { K = 4 };
    const int at[K] = {3, 10, 17, 30};
    float mpos[3 * K];
    uint32_t mvert[K];
    uint8_t lost[K] = {0, 0, 0, 1}, groups[K] = {FG_MG_CHEEK, FG_MG_CHEEK, FG_MG_CHEEK, FG_MG_CHEEK};
    for (int k = 0; k < K; k++) {
        mvert[k] = (uint32_t)at[k];
        memcpy(mpos + 3 * k, pos + 3 * at[k], 3 * sizeof(float));
    }
    fg_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = 2 * N;
    m.positions = pos;
    m.triangle_count = (N - 1) * 2;
    m.indices = idx;
    m.marker_count = K;
    m.marker_pos = mpos;
    m.marker_vertex = mvert;
    m.marker_lost = lost;
    m.marker_groups = groups;
    /* D's linear part: scale 2, 30 degrees about z. */
    const double s = 2.0, ang = 3.14159265358979323846 / 6;
    const double R[9] = {cos(ang), -sin(ang), 0, sin(ang), cos(ang), 0, 0, 0, 1};
    m.capture_scale = (float)s;
    for (int i = 0; i < 9; i++) m.capture_rotation[i] = (float)R[i];
    const double C = 1.7, p = 6.0, radius = 30.0, fade = 12.0;
    fg_deform_weights w;
    char err[300];
    int rc = fg_deform_build(&m, C, p, radius, fade, &w, err, sizeof err);
    CHECK(rc == 0, "strip build: %s", err);
    if (rc) return;
    const float y[3 * K] = {1, 0, 0, 0, 2, 0, 0.5f, 0.5f, 3, 100, 100, 100};
    float out[3 * 2 * N];
    fg_deform_shapes(&w, y, 1, NULL, 0, NULL, out);
    size_t faded = 0;
    for (int i = 0; i < N; i++) {
        double sw = 0, acc[3] = {0, 0, 0}, rmin = INFINITY;
        size_t found = 0;
        for (int k = 0; k < K; k++)
            if (!lost[k] && abs(i - at[k]) * h <= radius) rmin = fmin(rmin, abs(i - at[k]) * h);
        for (int k = 0; k < K; k++) {
            double r = abs(i - at[k]) * h;
            if (lost[k] || r > radius) continue;
            double W = C * exp(-r / p), Wmax = C * exp(-rmin / p); /* eq. (2) */
            sw += W;
            for (int c = 0; c < 3; c++) acc[c] += W * y[3 * k + c];
            /* the library's entry for (i, k) */
            for (size_t e = w.row[i]; e < w.row[i + 1]; e++)
                if (w.col[e] == (uint32_t)k) {
                    found++;
                    CHECK(rel_close(w.dist[e], r, 1e-6, 1e-9), "strip r(%d,%d) = %g, expected %g", i, k, w.dist[e], r);
                    CHECK(rel_close(w.rel[e], W / Wmax, 1e-6, 0), "strip W/Wmax(%d,%d) = %g, expected %g", i, k,
                          w.rel[e], W / Wmax);
                }
        }
        CHECK(found == w.row[i + 1] - w.row[i], "strip vertex %d: %zu of %zu entries expected", i, found,
              (size_t)(w.row[i + 1] - w.row[i]));
        double d[3] = {0, 0, 0}, phi = fade_factor(rmin, radius, fade);
        faded += phi > 0 && phi < 1;
        if (sw > 0)
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) d[r] += phi * s * R[3 * r + c] * acc[c] / sw; /* eq. (3), M = D y */
        for (int c = 0; c < 3; c++)
            CHECK(rel_close(out[3 * i + c], d[c], 1e-6, 1e-7), "strip delta[%d][%d] = %.9g, expected %.9g", i, c,
                  out[3 * i + c], d[c]);
    }
    /* Vertex 39 is 22 steps (55 > radius 30) from the nearest used marker:
     * no marker reaches it, it does not move. */
    CHECK(w.row[40] == w.row[39] && out[3 * 39] == 0 && out[3 * 39 + 1] == 0, "unreached vertex moves");
    CHECK(faded >= 4, "strip: only %zu vertices in the fade band", faded);
    /* The fade makes the end of the reach continuous: from vertex 24 (at
     * 17.5 mm from marker 17, inside the band) the motion falls step by step
     * to 0 at vertex 29 (30 mm, the radius) without a jump. */
    for (int i = 24; i < 30; i++)
        CHECK(fabs(out[3 * (i + 1) + 2]) <= fabs(out[3 * i + 2]) + 1e-7, "strip: the fade is not monotone at %d", i);
    CHECK(fabs(out[3 * 29 + 2]) < 1e-6 && fabs(out[3 * 23 + 2] - 6.0f) < 1e-5, "strip: fade ends %g, starts %g",
          out[3 * 29 + 2], out[3 * 23 + 2]);
    /* fade 0 is the paper's hard threshold: vertex 29 moves fully. */
    fg_deform_weights hard;
    if (fg_deform_build(&m, C, p, radius, 0.0, &hard, err, sizeof err) == 0) {
        fg_deform_shapes(&hard, y, 1, NULL, 0, NULL, out);
        CHECK(fabs(out[3 * 29 + 2] - 6.0f) < 1e-5, "strip, no fade: vertex 29 moves %g, expected 2 x 3",
              out[3 * 29 + 2]);
        fg_deform_free(&hard);
    }
    CHECK(fg_deform_build(&m, C, p, radius, radius + 1, &hard, err, sizeof err) == FG_EINVAL &&
              strcmp(err, "fade must lie in [0, radius 30], got 31") == 0,
          "fade > radius: \"%s\"", err);
    fg_deform_free(&w);
}

/* ---- 1b. far reach: r/p far beyond float's exp range ----------------- */

/* A strip 200 long, p = 1, radius 200, no fade: C·exp(-r/p) is below
 * float's smallest value beyond r ≈ 103 (≈ 82 with C = 1e-9), yet every
 * vertex within the radius must follow eq. (3) — with full precision,
 * since only the ratios of the W matter.  Markers at x = 0 and 2.5
 * (region 0) and x = 105 (region 1): region 0's markers are the only
 * ones its shape may use, though they lie 105 further than the row's
 * nearest marker at the far end. */
static void test_far_reach(void) {
    enum { N = 81, K = 3 };
    const double h = 2.5, p = 1.0, radius = 200.0;
    float pos[2 * N * 3];
    uint32_t idx[(N - 1) * 6];
    for (int i = 0; i < N; i++) {
        float *b = pos + 3 * i, *t = pos + 3 * (N + i);
        b[0] = (float)(i * h);
        b[1] = 0;
        b[2] = 0;
        t[0] = (float)(i * h);
        t[1] = (float)h;
        t[2] = 0;
    }
    for (int i = 0; i + 1 < N; i++) {
        uint32_t *q = idx + 6 * i;
        q[0] = (uint32_t)i;
        q[1] = (uint32_t)i + 1;
        q[2] = (uint32_t)(N + i + 1);
        q[3] = (uint32_t)i;
        q[4] = (uint32_t)(N + i + 1);
        q[5] = (uint32_t)(N + i);
    }
    const int at[K] = {0, 1, 42};
    float mpos[3 * K];
    uint32_t mvert[K];
    uint8_t lost[K] = {0, 0, 0};
    for (int k = 0; k < K; k++) {
        mvert[k] = (uint32_t)at[k];
        memcpy(mpos + 3 * k, pos + 3 * at[k], 3 * sizeof(float));
    }
    fg_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = 2 * N;
    m.positions = pos;
    m.triangle_count = (N - 1) * 2;
    m.indices = idx;
    m.marker_count = K;
    m.marker_pos = mpos;
    m.marker_vertex = mvert;
    m.marker_lost = lost;
    m.capture_scale = 1;
    m.capture_rotation[0] = m.capture_rotation[4] = m.capture_rotation[8] = 1;
    const float y[3 * K] = {1, -2, 0.5f, 3, 1, -1, -4, 2, 7};
    const float keep[K * 2] = {1, 0, 1, 0, 0, 1}; /* K x 2 regions */
    const int32_t region[3] = {0, 1, -1};
    const double cs[2] = {1.0, 1e-9};
    for (int ci = 0; ci < 2; ci++)
        for (int with_far = 0; with_far < 2; with_far++) {
            const double C = cs[ci];
            lost[2] = (uint8_t)!with_far; /* first x = 0 and 2.5 alone: every W of a far vertex underflows */
            fg_deform_weights w;
            char err[300];
            int rc = fg_deform_build(&m, C, p, radius, 0.0, &w, err, sizeof err);
            CHECK(rc == 0, "far reach build: %s", err);
            if (rc) continue;
            float out[3 * 3 * 2 * N];
            fg_deform_shapes(&w, y, 1, NULL, 0, NULL, out);
            float rout[3 * 3 * 2 * N];
            float y3[3 * 3 * K]; /* the same marker shape for each of the 3 region shapes */
            for (int j = 0; j < 3; j++) memcpy(y3 + j * 3 * K, y, sizeof y);
            CHECK(fg_deform_region_shapes(&w, y3, 3, NULL, 2, region, keep, rout) == FG_OK, "far reach: region shapes");
            for (int i = 0; i < N; i++) {
                double r[K], sw = 0, acc[3] = {0, 0, 0}, rsw[2] = {0, 0}, racc[2][3] = {{0}};
                size_t n = 0;
                for (int k = 0; k < K; k++) {
                    r[k] = abs(i - at[k]) * h;
                    if (lost[k] || r[k] > radius) continue;
                    double W = C * exp(-r[k] / p); /* eq. (2): in double, far from underflow here */
                    int g = keep[2 * k] > 0 ? 0 : 1;
                    sw += W;
                    rsw[g] += W;
                    for (int c = 0; c < 3; c++) acc[c] += W * y[3 * k + c], racc[g][c] += W * y[3 * k + c];
                    n++;
                }
                CHECK(n == w.row[i + 1] - w.row[i], "far reach: vertex %d has %u entries, expected %zu", i,
                      w.row[i + 1] - w.row[i], n);
                CHECK(w.phi[i] == (n ? 1.0f : 0.0f), "far reach: phi(%d) = %g", i, w.phi[i]);
                double wsum = 0;
                for (uint32_t e = w.row[i]; e < w.row[i + 1]; e++) {
                    int k = (int)w.col[e];
                    double expect = C * exp(-r[k] / p) / sw;
                    wsum += w.w[e];
                    /* w is a float in [0, 1]: a weight below 1e-30 of the row's sum is 0 or subnormal */
                    CHECK(rel_close(w.w[e], expect, 1e-6, 1e-30),
                          "far reach (C %g, %d markers): w(%d,%d) = %g, expected %g", C, 2 + with_far, i, k, w.w[e],
                          expect);
                }
                if (n)
                    CHECK(fabs(wsum - 1) < 1e-6, "far reach: weights of vertex %d (x = %g) sum to %g", i, i * h, wsum);
                for (int c = 0; c < 3; c++) {
                    double d = sw > 0 ? acc[c] / sw : 0;
                    CHECK(rel_close(out[3 * i + c], d, 1e-6, 1e-7),
                          "far reach (C %g): delta[%d][%d] = %.9g, expected %.9g", C, i, c, out[3 * i + c], d);
                    for (int j = 0; j < 3; j++) {
                        double dj = region[j] < 0 ? d : rsw[region[j]] > 0 ? racc[region[j]][c] / rsw[region[j]] : 0;
                        float got = rout[j * 3 * 2 * N + 3 * i + c];
                        CHECK(rel_close(got, dj, 1e-6, 1e-7),
                              "far reach (C %g, %d markers): region %d delta[%d][%d] = %.9g, expected %.9g", C,
                              2 + with_far, region[j], i, c, got, dj);
                    }
                }
            }
            fg_deform_free(&w);
        }
}

/* ---- 2. MediaPipe: an independent Dijkstra --------------------------- */

static int blocked(const fg_mesh *m, uint32_t a, uint32_t b) {
    if (m->lip_side && (m->lip_side[a] | m->lip_side[b]) == 3) return 1;
    for (size_t e = 0; e < m->cut_edge_count; e++) {
        uint32_t x = m->cut_edges[2 * e], y = m->cut_edges[2 * e + 1];
        if ((x == a && y == b) || (x == b && y == a)) return 1;
    }
    return 0;
}

static double dist3(const float *a, const float *b) {
    double dx = (double)a[0] - b[0], dy = (double)a[1] - b[1], dz = (double)a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* r[k*V + v] by the rule in fg_deform.h, plain O(V^2) Dijkstra per marker. */
static double *reference_distances(const fg_mesh *m, double radius) {
    size_t V = m->vertex_count, K = m->marker_count;
    double *len = malloc(V * V * sizeof(double));
    for (size_t i = 0; i < V * V; i++) len[i] = INFINITY;
    for (size_t t = 0; t < m->triangle_count; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = m->indices[3 * t + e], b = m->indices[3 * t + (e + 1) % 3];
            if (blocked(m, a, b)) continue;
            len[a * V + b] = len[b * V + a] = dist3(m->positions + 3 * a, m->positions + 3 * b);
        }
    double *r = malloc(K * V * sizeof(double));
    char *done = malloc(V);
    for (size_t k = 0; k < K; k++) {
        double *d = r + k * V;
        for (size_t v = 0; v < V; v++) d[v] = INFINITY;
        if (m->marker_lost[k]) continue;
        int g = m->marker_groups[k];
        uint32_t mv = m->marker_vertex[k];
        int side = g == FG_MG_UPPER_LIP                                          ? 1
                   : (g == FG_MG_LOWER_LIP || g == FG_MG_CHIN || g == FG_MG_JAW) ? 2
                   : g == FG_MG_MOUTH_CORNER                                     ? 0
                                                                                 : m->lip_side[mv];
        for (size_t v = 0; v < V; v++) {
            if (v != mv && len[mv * V + v] == INFINITY) continue;
            if (side && m->lip_side[v] && m->lip_side[v] != side) continue;
            d[v] = dist3(m->positions + 3 * v, m->marker_pos + 3 * k);
        }
        memset(done, 0, V);
        for (;;) {
            size_t u = V;
            for (size_t v = 0; v < V; v++)
                if (!done[v] && d[v] <= radius && (u == V || d[v] < d[u])) u = v;
            if (u == V) break;
            done[u] = 1;
            for (size_t v = 0; v < V; v++) {
                if (side && m->lip_side[v] && m->lip_side[v] != side) continue; /* exclusive sides */
                if (len[u * V + v] < INFINITY && d[u] + len[u * V + v] < d[v]) d[v] = d[u] + len[u * V + v];
            }
        }
        for (size_t v = 0; v < V; v++)
            if (d[v] > radius) d[v] = INFINITY;
    }
    free(done);
    free(len);
    return r;
}

static void test_mediapipe_weights(const fg_mesh *m) {
    size_t V = m->vertex_count, K = m->marker_count;
    const double s = m->mesh_scale, C = 1.0, p = FG_DEFORM_DEFAULT_P_MM * s, radius = FG_DEFORM_DEFAULT_RADIUS_MM * s,
                 fade = FG_DEFORM_DEFAULT_FADE_MM * s;
    fg_deform_weights w;
    char err[300];
    int rc = fg_deform_build(m, C, p, radius, fade, &w, err, sizeof err);
    CHECK(rc == 0, "mediapipe build: %s", err);
    if (rc) return;
    double *r = reference_distances(m, radius);
    /* A smooth-ish arbitrary shape, capture mm. */
    float *y = malloc(3 * K * sizeof(float)), *out = malloc(3 * V * sizeof(float));
    for (size_t k = 0; k < K; k++)
        for (int c = 0; c < 3; c++) y[3 * k + c] = m->marker_lost[k] ? 0.0f : (float)(3 * sin(0.37 * k + 1.3 * c) + c);
    fg_deform_shapes(&w, y, 1, NULL, 0, NULL, out);
    size_t entries = 0, mismatched = 0, reached = 0;
    double worst_w = 0, worst_d = 0;
    for (size_t v = 0; v < V; v++) {
        double sw = 0, acc[3] = {0, 0, 0}, rmin = INFINITY;
        size_t n = 0;
        for (size_t k = 0; k < K; k++) rmin = fmin(rmin, r[k * V + v]);
        for (size_t k = 0; k < K; k++) {
            if (r[k * V + v] == INFINITY) continue;
            double W = C * exp(-r[k * V + v] / p), Wmax = C * exp(-rmin / p);
            sw += W;
            for (int c = 0; c < 3; c++) acc[c] += W * y[3 * k + c];
            n++;
            int hit = 0;
            for (size_t e = w.row[v]; e < w.row[v + 1]; e++)
                if (w.col[e] == k) {
                    hit = 1;
                    worst_w = fmax(worst_w, fabs(w.rel[e] - W / Wmax) / (W / Wmax));
                }
            mismatched += !hit;
        }
        entries += n;
        mismatched += (w.row[v + 1] - w.row[v]) != n;
        reached += n > 0;
        double d[3] = {0, 0, 0};
        if (sw > 0)
            for (int i = 0; i < 3; i++)
                for (int c = 0; c < 3; c++)
                    d[i] += fade_factor(rmin, radius, fade) * s * m->capture_rotation[3 * i + c] * acc[c] / sw;
        double norm = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int c = 0; c < 3; c++) worst_d = fmax(worst_d, fabs(out[3 * v + c] - d[c]) / fmax(norm, 1e-12));
        if (sw == 0)
            CHECK(out[3 * v] == 0 && out[3 * v + 1] == 0 && out[3 * v + 2] == 0, "unreached vertex %zu moves", v);
    }
    CHECK(mismatched == 0, "%zu (vertex, marker) pairs differ from the reference Dijkstra", mismatched);
    CHECK(worst_w <= 1e-6, "W / max W differs from exp(-(r - r_min)/p) by %g relative", worst_w);
    CHECK(worst_d <= 1e-6, "delta differs from eq. (3) by %g relative", worst_d);
    /* Only the far rim of the face lies beyond 48 mm of every marker. */
    CHECK(reached * 100 >= V * 98, "%zu of %zu vertices reached by a marker", reached, V);
    printf("mediapipe: %zu weights (%.1f markers per vertex), worst W error %.2g, worst delta error %.2g\n", entries,
           (double)entries / V, worst_w, worst_d);
    free(y);
    free(out);
    free(r);
    fg_deform_free(&w);
}

/* ---- 3. the mouth opens --------------------------------------------- */

typedef struct mouth_result {
    double lower_mid, upper_mid, upper_worst_central, gap_before, gap_after;
} mouth_result;

static mouth_result open_mouth(const fg_mesh *m) {
    size_t V = m->vertex_count, K = m->marker_count;
    const double s = m->mesh_scale;
    fg_deform_weights w;
    char err[300];
    mouth_result res = {0, 0, 0, 0, 0};
    if (fg_deform_build(m, 1.0, FG_DEFORM_DEFAULT_P_MM * s, FG_DEFORM_DEFAULT_RADIUS_MM * s,
                        FG_DEFORM_DEFAULT_FADE_MM * s, &w, err, sizeof err)) {
        CHECK(0, "mouth build: %s", err);
        return res;
    }
    float *y = calloc(3 * K, sizeof(float)), *out = malloc(3 * V * sizeof(float));
    for (size_t k = 0; k < K; k++) {
        int g = m->marker_groups[k];
        if (g == FG_MG_LOWER_LIP || g == FG_MG_CHIN || g == FG_MG_JAW) y[3 * k + 1] = -5.0f; /* 5 mm down */
    }
    fg_deform_shapes(&w, y, 1, NULL, 0, NULL, out);
    uint32_t up = m->feature_vertex[FG_FP_UPPER_LIP_INNER], lo = m->feature_vertex[FG_FP_LOWER_LIP_INNER];
    res.upper_mid =
        sqrt(out[3 * up] * out[3 * up] + out[3 * up + 1] * out[3 * up + 1] + out[3 * up + 2] * out[3 * up + 2]) / s;
    res.lower_mid = -out[3 * lo + 1] / s;
    res.gap_before = (m->positions[3 * up + 1] - m->positions[3 * lo + 1]) / s;
    res.gap_after = ((m->positions[3 * up + 1] + out[3 * up + 1]) - (m->positions[3 * lo + 1] + out[3 * lo + 1])) / s;
    /* Upper-lip vertices between the corners' inner thirds. */
    float xl = m->face_xy[2 * m->feature_vertex[FG_FP_RIGHT_MOUTH_CORNER]],
          xr = m->face_xy[2 * m->feature_vertex[FG_FP_LEFT_MOUTH_CORNER]];
    for (size_t v = 0; v < V; v++) {
        if (!m->lip_side || m->lip_side[v] != 1 || m->parts[v] != FG_PART_LIP) continue;
        double fx = (m->face_xy[2 * v] - xl) / (xr - xl);
        if (fx < 1.0 / 3 || fx > 2.0 / 3) continue;
        double d =
            sqrt(out[3 * v] * out[3 * v] + out[3 * v + 1] * out[3 * v + 1] + out[3 * v + 2] * out[3 * v + 2]) / s;
        res.upper_worst_central = fmax(res.upper_worst_central, d);
    }
    free(y);
    free(out);
    fg_deform_free(&w);
    return res;
}

/* The fade stays out of the area the markers cover: every reached vertex
 * with a used marker within 12 mm (straight line) follows eq. (3) exactly
 * (phi = 1); the band lies beyond, on the skull, the neck and the sides. */
static void test_fade_outside_markers(const fg_mesh *m, const char *what) {
    const double s = m->mesh_scale;
    fg_deform_weights w;
    char err[300];
    if (fg_deform_build(m, 1.0, FG_DEFORM_DEFAULT_P_MM * s, FG_DEFORM_DEFAULT_RADIUS_MM * s,
                        FG_DEFORM_DEFAULT_FADE_MM * s, &w, err, sizeof err)) {
        CHECK(0, "%s fade build: %s", what, err);
        return;
    }
    size_t near = 0, faded = 0, band = 0, unreached = 0;
    for (size_t v = 0; v < m->vertex_count; v++) {
        band += w.phi[v] > 0 && w.phi[v] < 1;
        unreached += w.row[v + 1] == w.row[v];
        double dmin = INFINITY;
        for (size_t k = 0; k < m->marker_count; k++)
            if (!m->marker_lost[k]) dmin = fmin(dmin, dist3(m->positions + 3 * v, m->marker_pos + 3 * k));
        /* separate components (eyeballs, teeth, ears) are never reached */
        if (dmin > 12.0 * s || w.row[v + 1] == w.row[v]) continue;
        near++;
        faded += w.phi[v] < 1;
    }
    printf("%s: %zu of %zu vertices within 12 mm of a marker faded; %zu in the fade band, %zu unreached (of %zu)\n",
           what, faded, near, band, unreached, m->vertex_count);
    CHECK(near > 100 && faded == 0, "%s: %zu vertices near markers are faded", what, faded);
    fg_deform_free(&w);
}

static void test_mouth(const fg_mesh *m, const char *what) {
    mouth_result r = open_mouth(m);
    printf("%s mouth: lower lip mid %.3f mm down, upper lip mid %.4f mm, worst central upper-lip vertex %.4f mm, "
           "gap %.3f -> %.3f mm\n",
           what, r.lower_mid, r.upper_mid, r.upper_worst_central, r.gap_before, r.gap_after);
    CHECK(r.lower_mid > 4.0, "%s: the lower lip follows its markers (%.3f of 5 mm)", what, r.lower_mid);
    CHECK(r.upper_mid < 0.01, "%s: the upper inner lip midpoint moved %.4f mm", what, r.upper_mid);
    CHECK(r.upper_worst_central < 0.05, "%s: a central upper-lip vertex moved %.4f mm", what, r.upper_worst_central);
    CHECK(r.gap_after - r.gap_before > 4.0, "%s: the mouth opens by %.3f mm", what, r.gap_after - r.gap_before);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s MEDIAPIPE_ASSET_DIR BINDING_DIR\n", argv[0]);
        return 2;
    }
    snprintf(g_glb, sizeof g_glb, "%s/canonical_face_model.glb", argv[1]);
    snprintf(g_bind, sizeof g_bind, "%s/canonical_face_model.binding.json", argv[2]);
    test_strip();
    test_far_reach();
    arena a = {0};
    fg_mesh m;
    char err[600];
    if (bind_files(g_glb, g_bind, &m, &a, err, sizeof err) == 0) {
        test_mediapipe_weights(&m);
        test_mouth(&m, "mediapipe");
        test_fade_outside_markers(&m, "mediapipe");
        /* Without the cut (topology alone, the mouth is closed) the upper
         * lip is dragged down: the binding's contour is what opens it. */
        fg_mesh uncut = m;
        uncut.lip_side = calloc(m.vertex_count, 1);
        uncut.cut_edge_count = 0;
        mouth_result r = open_mouth(&uncut);
        printf("mediapipe without cuts: upper lip mid %.3f mm, gap grows %.3f mm\n", r.upper_mid,
               r.gap_after - r.gap_before);
        CHECK(r.upper_mid > 1.0, "control: without cuts the upper lip should be dragged (%.3f mm)", r.upper_mid);
        free((void *)uncut.lip_side);
    } else {
        CHECK(0, "bind: %s", err);
    }
    arena_free(&a);
    fg_head_mesh hm;
    fg_mesh dh;
    if (default_head(&hm, &dh) == 0) {
        test_mouth(&dh, "default head");
        test_fade_outside_markers(&dh, "default head");
        default_head_free(&hm, &dh);
    } else {
        CHECK(0, "could not build the default head");
    }
    TEST_DONE();
}
