/* Tests of the default head (fg_head) and the capture layout.
 * usage: fg_test_head MEDIAPIPE.obj */
#include "fg_capture_layout.h"
#include "fg_head.h"
#include "fg_head_shape.h"
#include "fg_linalg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"

typedef struct edge {
    uint32_t a, b;
    int dir;
} edge;
static int edge_cmp(const void *x, const void *y) {
    const edge *p = x, *q = y;
    if (p->a != q->a) return p->a < q->a ? -1 : 1;
    if (p->b != q->b) return p->b < q->b ? -1 : 1;
    return p->dir - q->dir;
}

/* Every undirected edge is used by exactly two triangles, once in each
 * direction: closed and consistently oriented. */
static void test_closed(const fg_head_mesh *m) {
    size_t n = m->triangle_count * 3, bad_count = 0, bad_dir = 0;
    edge *e = malloc(n * sizeof *e);
    for (size_t t = 0; t < m->triangle_count; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = m->indices[3 * t + k], b = m->indices[3 * t + (k + 1) % 3];
            edge *x = &e[3 * t + k];
            x->a = a < b ? a : b;
            x->b = a < b ? b : a;
            x->dir = a < b ? 0 : 1;
        }
    qsort(e, n, sizeof *e, edge_cmp);
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && e[j].a == e[i].a && e[j].b == e[i].b) j++;
        if (j - i != 2) bad_count++;
        else if (e[i].dir == e[i + 1].dir) bad_dir++;
        i = j;
    }
    CHECK(bad_count == 0, "%zu edges not shared by exactly two triangles", bad_count);
    CHECK(bad_dir == 0, "%zu edges used twice in the same direction", bad_dir);
    free(e);
}

static double tri_area(const fg_head_mesh *m, size_t t) {
    const float *p = &m->positions[3 * m->indices[3 * t]], *q = &m->positions[3 * m->indices[3 * t + 1]],
                *r = &m->positions[3 * m->indices[3 * t + 2]];
    double e1[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, e2[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    return 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

static uint32_t find_root(uint32_t *par, uint32_t x) {
    while (par[x] != x) x = par[x] = par[par[x]];
    return x;
}

/* Components (by shared vertices) and each one's signed volume. */
static void test_components(const fg_head_mesh *m) {
    uint32_t *par = malloc(m->vertex_count * sizeof *par);
    for (size_t v = 0; v < m->vertex_count; v++) par[v] = (uint32_t)v;
    for (size_t t = 0; t < m->triangle_count; t++) {
        uint32_t a = find_root(par, m->indices[3 * t]);
        for (int k = 1; k < 3; k++) {
            uint32_t b = find_root(par, m->indices[3 * t + k]);
            if (a != b) par[b] = a;
        }
    }
    double vol[16] = {0};
    uint32_t root[16];
    int nc = 0;
    for (size_t t = 0; t < m->triangle_count; t++) {
        uint32_t r = find_root(par, m->indices[3 * t]);
        int c = 0;
        while (c < nc && root[c] != r) c++;
        if (c == nc) {
            if (nc == 16) break;
            root[nc++] = r;
        }
        const float *p = &m->positions[3 * m->indices[3 * t]], *q = &m->positions[3 * m->indices[3 * t + 1]],
                    *s = &m->positions[3 * m->indices[3 * t + 2]];
        vol[c] += (p[0] * (q[1] * s[2] - q[2] * s[1]) - p[1] * (q[0] * s[2] - q[2] * s[0]) +
                   p[2] * (q[0] * s[1] - q[1] * s[0])) /
                  6.0;
    }
    /* skin + inner lips + mouth bag, two eyeballs, two rows of teeth, two ears */
    CHECK(nc == 7, "%d connected components, expected 7", nc);
    for (int c = 0; c < nc; c++) CHECK(vol[c] > 0, "component %d has signed volume %g (inward)", c, vol[c]);
    /* The skin's volume is a head's: 3-5 litres. */
    CHECK(vol[0] > 3.0e6 && vol[0] < 5.5e6, "skin volume %g mm^3", vol[0]);
    printf("skin volume %.2f l, eyeball %.2f ml (sphere %.2f ml)\n", vol[0] * 1e-6, vol[1] * 1e-3,
           4.0 / 3.0 * 3.14159265 * pow(12.5, 3) * 1e-3);
    free(par);
}

static void test_values(const fg_head_mesh *m) {
    size_t nonfinite = 0, badn = 0, degen = 0;
    for (size_t i = 0; i < m->vertex_count * 3; i++)
        if (!isfinite(m->positions[i]) || !isfinite(m->normals[i]) || !isfinite(m->colors[i])) nonfinite++;
    for (size_t i = 0; i < m->vertex_count * 2; i++)
        if (!isfinite(m->uvs[i]) || !isfinite(m->face_xy[i])) nonfinite++;
    for (size_t v = 0; v < m->vertex_count; v++) {
        const float *n = &m->normals[3 * v];
        if (fabs(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1) > 1e-5) badn++;
        for (int c = 0; c < 3; c++) CHECK(m->colors[3 * v + c] >= 0 && m->colors[3 * v + c] <= 1, "colour of %zu", v);
        CHECK(m->parts[v] < FG_PART_COUNT_, "part of %zu", v);
    }
    for (size_t t = 0; t < m->triangle_count; t++) {
        const uint32_t *f = &m->indices[3 * t];
        CHECK(f[0] < m->vertex_count && f[1] < m->vertex_count && f[2] < m->vertex_count, "index range at %zu", t);
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || tri_area(m, t) < 1e-4) degen++;
    }
    CHECK(nonfinite == 0, "%zu non-finite values", nonfinite);
    CHECK(badn == 0, "%zu normals not unit", badn);
    CHECK(degen == 0, "%zu degenerate triangles (area < 1e-4 mm^2)", degen);
    /* Skin normals point away from the head's centre axis on the front. */
    size_t inward = 0;
    for (size_t v = 0; v < m->skin_vertex_count; v++) {
        const float *p = &m->positions[3 * v], *n = &m->normals[3 * v];
        if (p[2] > 30 && fabsf(p[0]) < 20 && p[1] > 40 && n[2] < 0) inward++;
    }
    CHECK(inward == 0, "%zu forehead normals point inward", inward);
}

static void test_deterministic(const fg_head_mesh *m) {
    fg_head_mesh b;
    CHECK(fg_head_build(FG_HEAD_DETAIL_DEFAULT, &b) == 0, "second build");
    CHECK(b.vertex_count == m->vertex_count && b.triangle_count == m->triangle_count, "sizes differ");
    if (b.vertex_count == m->vertex_count && b.triangle_count == m->triangle_count) {
        size_t V = m->vertex_count;
        CHECK(!memcmp(b.positions, m->positions, V * 12) && !memcmp(b.normals, m->normals, V * 12) &&
                  !memcmp(b.colors, m->colors, V * 12) && !memcmp(b.uvs, m->uvs, V * 8) &&
                  !memcmp(b.face_xy, m->face_xy, V * 8) && !memcmp(b.parts, m->parts, V) &&
                  !memcmp(b.lip_side, m->lip_side, V) && !memcmp(b.indices, m->indices, m->triangle_count * 12) &&
                  !memcmp(b.marker_pos, m->marker_pos, m->marker_count * 12),
              "two builds differ");
    }
    fg_head_free(&b);
}

static void test_layout(void) {
    const fg_capture_marker *s = fg_capture_layout();
    int lost = 0, per_group[FG_MG_COUNT_] = {0}, idx[FG_CAPTURE_MARKER_COUNT];
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++) {
        lost += s[i].lost;
        CHECK(s[i].group >= 0 && s[i].group < FG_MG_COUNT_, "group of %s", s[i].name);
        if (s[i].group >= 0 && s[i].group < FG_MG_COUNT_) per_group[s[i].group]++;
        for (int j = 0; j < i; j++) CHECK(strcmp(s[i].name, s[j].name) != 0, "duplicate name %s", s[i].name);
        CHECK(fg_capture_find(s[i].name) == i, "find %s", s[i].name);
        int mi = fg_capture_mirror(i);
        CHECK(mi >= 0 && fg_capture_mirror(mi) == i, "mirror of %s", s[i].name);
        if (mi >= 0) {
            /* Mirror partners: same group, positions mirrored in x. */
            CHECK(s[mi].group == s[i].group, "mirror group %s", s[i].name);
            CHECK(fabsf(s[mi].pos[0] + s[i].pos[0]) < 0.05f && fabsf(s[mi].pos[1] - s[i].pos[1]) < 0.05f &&
                      fabsf(s[mi].pos[2] - s[i].pos[2]) < 0.05f,
                  "%s and %s not mirror images", s[i].name, s[mi].name);
            if (mi == i) CHECK(fabsf(s[i].pos[0]) < 1e-3f, "midline site %s off the midline", s[i].name);
        }
    }
    CHECK(lost == FG_CAPTURE_LOST_COUNT && lost == 11, "%d lost", lost);
    for (int g = 0; g < FG_MG_COUNT_; g++) CHECK(per_group[g] > 0, "group %d empty", g);
    CHECK(fg_capture_used(idx) == 92, "used count");
    CHECK(fg_capture_group(FG_MG_UPPER_LIP, 0, idx) == per_group[FG_MG_UPPER_LIP], "group list");
    CHECK(fg_capture_find("no_such_marker") == -1 && fg_capture_find(NULL) == -1, "find unknown");
    CHECK(fg_capture_mirror(-1) == -1 && fg_capture_mirror(FG_CAPTURE_MARKER_COUNT) == -1, "mirror range");
    /* Left sites (x > 0) are named _l. */
    for (int i = 0; i < FG_CAPTURE_MARKER_COUNT; i++) {
        int named_l =
            strstr(s[i].name, "_l_") || (strlen(s[i].name) > 2 && !strcmp(s[i].name + strlen(s[i].name) - 2, "_l"));
        int named_r =
            strstr(s[i].name, "_r_") || (strlen(s[i].name) > 2 && !strcmp(s[i].name + strlen(s[i].name) - 2, "_r"));
        if (named_l) CHECK(s[i].pos[0] > 0, "%s should be on the subject's left (+x)", s[i].name);
        if (named_r) CHECK(s[i].pos[0] < 0, "%s should be on the subject's right (-x)", s[i].name);
    }
}

static double dist3(const float *a, const float *b) {
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

static void test_markers(const fg_head_mesh *m) {
    const fg_capture_marker *s = fg_capture_layout();
    CHECK(m->marker_count == FG_CAPTURE_MARKER_COUNT, "marker count");
    double worst = 0;
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++) {
        float q[3];
        long t = fg_head_closest_skin_point(m, s[k].pos, q);
        double d = dist3(q, s[k].pos);
        if (d > worst) worst = d;
        CHECK(t >= 0 && d < 0.5, "%s is %.3f mm off the skin", s[k].name, d);
        CHECK(dist3(&m->marker_pos[3 * k], q) < 1e-4, "bound position of %s", s[k].name);
        uint32_t v = m->marker_vertex[k];
        CHECK(v < m->skin_vertex_count, "marker vertex of %s not on the skin", s[k].name);
        /* Grid cells are about 2.5 mm, stretched up to ~2x on the steep
         * upper-lid fold: the nearest vertex is within 5 mm. */
        CHECK(dist3(&m->positions[3 * v], q) < 5.0, "%s: nearest vertex %.2f mm away", s[k].name,
              dist3(&m->positions[3 * v], q));
        if (s[k].group == FG_MG_UPPER_LIP || s[k].group == FG_MG_LOWER_LIP) {
            int want = s[k].group == FG_MG_UPPER_LIP ? 1 : 2;
            for (int c = 0; c < 3 && t >= 0; c++) {
                uint32_t tv = m->indices[3 * t + c];
                CHECK(m->parts[tv] == FG_PART_LIP && m->lip_side[tv] == want,
                      "%s not on the %s lip (vertex %u part %d side %d)", s[k].name, want == 1 ? "upper" : "lower", tv,
                      m->parts[tv], m->lip_side[tv]);
            }
        }
        if (s[k].group == FG_MG_BROW && k != fg_capture_find("brow_c_1"))
            CHECK(m->parts[m->marker_vertex[k]] == FG_PART_BROW || m->parts[m->marker_vertex[k]] == FG_PART_SKIN,
                  "brow %s", s[k].name);
    }
    printf("markers: largest distance to the skin %.4f mm\n", worst);
}

/* Feature points against the MediaPipe canonical face x10 (same frame). */
static void test_features(const fg_head_mesh *m, const char *obj) {
    static const int lm[FG_FP_COUNT] = {33, 133, 362, 263, 4, 61, 291, 13, 14, 152, 10};
    FILE *f = fopen(obj, "r");
    CHECK(f != NULL, "cannot open %s", obj);
    if (!f) return;
    double mp[FG_FP_COUNT][3];
    char line[256];
    int vi = 0, got = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] != 'v' || line[1] != ' ') continue;
        double x, y, z;
        if (sscanf(line + 2, "%lf %lf %lf", &x, &y, &z) == 3)
            for (int k = 0; k < FG_FP_COUNT; k++)
                if (lm[k] == vi) {
                    mp[k][0] = 10 * x;
                    mp[k][1] = 10 * y;
                    mp[k][2] = 10 * z;
                    got++;
                }
        vi++;
    }
    fclose(f);
    CHECK(got == FG_FP_COUNT, "landmarks found %d", got);
    double src[FG_FP_COUNT * 3], s, R[9], t[3], direct = 0;
    for (int k = 0; k < FG_FP_COUNT; k++)
        for (int c = 0; c < 3; c++) {
            src[3 * k + c] = m->feature_pos[k][c];
            CHECK(dist3(m->feature_pos[k], &m->positions[3 * m->feature_vertex[k]]) == 0, "feature %d vertex", k);
        }
    for (int k = 0; k < FG_FP_COUNT; k++) {
        float a[3] = {(float)mp[k][0], (float)mp[k][1], (float)mp[k][2]};
        double d = dist3(m->feature_pos[k], a);
        direct += d * d;
        printf("feature %2d: head (%6.1f %6.1f %6.1f)  mediapipe x10 (%6.1f %6.1f %6.1f)  %.1f mm\n", k,
               m->feature_pos[k][0], m->feature_pos[k][1], m->feature_pos[k][2], a[0], a[1], a[2], d);
    }
    CHECK(fg_similarity_fit(src, &mp[0][0], FG_FP_COUNT, 1, &s, R, t) == 0, "similarity fit");
    double rms = 0;
    for (int k = 0; k < FG_FP_COUNT; k++) {
        double y[3];
        for (int r = 0; r < 3; r++)
            y[r] = s * (R[3 * r] * src[3 * k] + R[3 * r + 1] * src[3 * k + 1] + R[3 * r + 2] * src[3 * k + 2]) + t[r];
        for (int c = 0; c < 3; c++) rms += (y[c] - mp[k][c]) * (y[c] - mp[k][c]);
    }
    rms = sqrt(rms / FG_FP_COUNT);
    direct = sqrt(direct / FG_FP_COUNT);
    printf("feature points vs MediaPipe x10: RMS %.2f mm as placed, %.2f mm after a similarity fit (scale %.3f)\n",
           direct, rms, s);
    /* The face is 177 mm from chin to forehead point; MediaPipe's mouth is
     * 5.5 mm open where ours is closed, which alone gives 2.75 mm at each
     * inner lip point (1.2 mm RMS over 11).  3 mm RMS is < 2% of the face. */
    CHECK(rms < 3.0, "similarity-fit RMS %.2f mm", rms);
    CHECK(direct < 3.5, "as-placed RMS %.2f mm", direct);
    CHECK(fabs(s - 1) < 0.03, "scale %.3f: the head is not MediaPipe-sized", s);
}

typedef struct hitem {
    double d;
    uint32_t v;
} hitem;

/* Dijkstra along skin edges (vertices of the skin grid only; the mouth bag,
 * eyeballs, teeth and ears are not skin), optionally without the mesh's cut
 * edges.  Returns the distance from a to b (1e30 if unreachable). */
static double surface_distance(const fg_head_mesh *m, uint32_t a, uint32_t b, int use_cuts) {
    size_t V = m->vertex_count, E = 0;
    size_t *off = calloc(V + 1, sizeof *off);
    uint32_t *adj = malloc(m->triangle_count * 6 * sizeof *adj);
    for (size_t t = 0; t < m->triangle_count; t++)
        for (int k = 0; k < 3; k++) off[m->indices[3 * t + k] + 1] += 2;
    for (size_t v = 0; v < V; v++) off[v + 1] += off[v];
    size_t *fill = malloc(V * sizeof *fill);
    memcpy(fill, off, V * sizeof *fill);
    for (size_t t = 0; t < m->triangle_count; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t x = m->indices[3 * t + k];
            adj[fill[x]++] = m->indices[3 * t + (k + 1) % 3];
            adj[fill[x]++] = m->indices[3 * t + (k + 2) % 3];
            E += 2;
        }
    double *dist = malloc(V * sizeof *dist);
    for (size_t v = 0; v < V; v++) dist[v] = 1e30;
    hitem *h = malloc((E + 1) * sizeof *h);
    size_t hn = 0;
    dist[a] = 0;
    h[hn++] = (hitem){0, a};
    while (hn) {
        hitem top = h[0], last = h[--hn];
        size_t i = 0;
        for (;;) { /* sift down */
            size_t l = 2 * i + 1, r = l + 1, sm = i;
            double sd = last.d;
            if (l < hn && h[l].d < sd) {
                sm = l;
                sd = h[l].d;
            }
            if (r < hn && h[r].d < sd) sm = r;
            if (sm == i) break;
            h[i] = h[sm];
            i = sm;
        }
        if (hn) h[i] = last;
        if (top.d > dist[top.v]) continue;
        if (top.v == b) break;
        for (size_t e = off[top.v]; e < off[top.v + 1]; e++) {
            uint32_t w = adj[e];
            if (w >= m->skin_vertex_count || m->parts[w] == FG_PART_MOUTH_INSIDE) continue;
            if (use_cuts) {
                int cut = 0;
                for (size_t c = 0; c < m->cut_edge_count && !cut; c++) {
                    uint32_t p = m->cut_edges[2 * c], q = m->cut_edges[2 * c + 1];
                    cut = (p == top.v && q == w) || (p == w && q == top.v);
                }
                if (cut) continue;
            }
            double nd = top.d + dist3(&m->positions[3 * top.v], &m->positions[3 * w]);
            if (nd >= dist[w]) continue;
            dist[w] = nd;
            size_t j = hn++; /* sift up */
            while (j > 0 && h[(j - 1) / 2].d > nd) {
                h[j] = h[(j - 1) / 2];
                j = (j - 1) / 2;
            }
            h[j] = (hitem){nd, w};
        }
    }
    double r = dist[b];
    free(off);
    free(adj);
    free(fill);
    free(dist);
    free(h);
    return r;
}

static void test_mouth(const fg_head_mesh *m) {
    size_t bridging = 0;
    for (size_t t = 0; t < m->triangle_count; t++) {
        int up = 0, lo = 0;
        for (int k = 0; k < 3; k++) {
            uint8_t sd = m->lip_side[m->indices[3 * t + k]];
            up |= sd == 1;
            lo |= sd == 2;
        }
        if (up && lo) bridging++;
    }
    CHECK(bridging == 0, "%zu triangles join the upper and the lower lip", bridging);
    CHECK(m->mouth_rim_count >= 5, "rim count");
    for (size_t i = 1; i + 1 < m->mouth_rim_count; i++) {
        uint32_t u = m->mouth_upper_rim[i], l = m->mouth_lower_rim[i];
        CHECK(u != l, "rim %zu shared", i);
        /* At rest the lips touch. */
        CHECK(dist3(&m->positions[3 * u], &m->positions[3 * l]) < 1e-6, "rim %zu apart at rest", i);
        CHECK(m->lip_side[u] == 1 && m->lip_side[l] == 2, "rim sides");
    }
    CHECK(m->mouth_upper_rim[0] == m->mouth_lower_rim[0], "corner");
    /* Distance along the outer skin (no mouth inside) from the lower lip's
     * midpoint to the upper lip's goes around a corner. */
    uint32_t src = m->feature_vertex[FG_FP_LOWER_LIP_INNER], dst = m->feature_vertex[FG_FP_UPPER_LIP_INNER];
    double d = surface_distance(m, src, dst, 1);
    float *cr = &m->positions[3 * m->feature_vertex[FG_FP_RIGHT_MOUTH_CORNER]];
    float *cl = &m->positions[3 * m->feature_vertex[FG_FP_LEFT_MOUTH_CORNER]];
    double half = dist3(cr, cl) / 2;
    printf("mouth: width %.1f mm, skin path lower->upper lip midpoint %.1f mm (straight line 0)\n", 2 * half, d);
    CHECK(d > 1.8 * half, "lower to upper lip midpoint along the skin: %.1f mm (mouth half width %.1f)", d, half);
}

/* The eyelid cuts separate the lids: along the skin (no eyeball), from the
 * upper lid marker to the lower one the path goes around a corner; without
 * the cuts it would take the short way under the eyeball. */
static void test_eyelid_cut(const fg_head_mesh *m) {
    const char *pairs[2][2] = {{"eyelid_upper_l_1", "eyelid_lower_l_1"}, {"eyelid_upper_r_1", "eyelid_lower_r_1"}};
    for (int e = 0; e < 2; e++) {
        int ku = fg_capture_find(pairs[e][0]), kl = fg_capture_find(pairs[e][1]);
        uint32_t vu = m->marker_vertex[ku], vl = m->marker_vertex[kl];
        double cut = surface_distance(m, vu, vl, 1), open = surface_distance(m, vu, vl, 0);
        double straight = dist3(&m->positions[3 * vu], &m->positions[3 * vl]);
        printf("eyelid %s -> %s: straight %.1f mm, skin %.1f mm without the cut, %.1f mm with it\n", pairs[e][0],
               pairs[e][1], straight, open, cut);
        CHECK(cut > 2.0 * FG_HEAD_EYE_HALF_W, "%s to %s along the skin with the cut: %.1f mm", pairs[e][0], pairs[e][1],
              cut);
        CHECK(open < 0.7 * cut, "the cut should matter: %.1f without, %.1f with", open, cut);
    }
}

static void test_face_xy(const fg_head_mesh *m) {
    const float *xy = m->face_xy;
    CHECK(fabs(xy[2 * m->feature_vertex[FG_FP_NOSE_TIP]] - 0.5) < 1e-4, "nose tip x %g",
          xy[2 * m->feature_vertex[FG_FP_NOSE_TIP]]);
    CHECK(fabs(xy[2 * m->feature_vertex[FG_FP_CHIN] + 1]) < 1e-4, "chin y %g",
          xy[2 * m->feature_vertex[FG_FP_CHIN] + 1]);
    CHECK(fabs(xy[2 * m->feature_vertex[FG_FP_FOREHEAD] + 1] - 1) < 1e-4, "forehead y");
    CHECK(fabs(xy[2 * m->feature_vertex[FG_FP_LEFT_EYE_OUTER]] - 0.75) < 0.01, "left eye outer x");
    CHECK(fabs(xy[2 * m->feature_vertex[FG_FP_RIGHT_EYE_OUTER]] - 0.25) < 0.01, "right eye outer x");
    size_t wrong = 0;
    for (size_t v = 0; v < m->vertex_count; v++) {
        float x = m->positions[3 * v];
        if ((x > 0.5f && xy[2 * v] <= 0.5f) || (x < -0.5f && xy[2 * v] >= 0.5f)) wrong++;
    }
    CHECK(wrong == 0, "%zu vertices on the wrong side in face x", wrong);
}

static void test_parts(const fg_head_mesh *m) {
    size_t count[FG_PART_COUNT_] = {0};
    for (size_t v = 0; v < m->vertex_count; v++) count[m->parts[v]]++;
    for (int p = 0; p < FG_PART_COUNT_; p++) CHECK(count[p] > 0, "no vertex of part %d", p);
    printf("parts: skin %zu lip %zu brow %zu eye %zu eyelid %zu teeth %zu mouth %zu; cut edges %zu\n", count[0],
           count[1], count[2], count[3], count[4], count[5], count[6], m->cut_edge_count);
    CHECK(m->cut_edge_count >= 8, "eyelid cut edges %zu", m->cut_edge_count);
    for (size_t e = 0; e < m->cut_edge_count; e++) {
        const float *p = &m->positions[3 * m->cut_edges[2 * e]];
        CHECK(m->cut_edges[2 * e] < m->skin_vertex_count && m->cut_edges[2 * e + 1] < m->skin_vertex_count,
              "cut on skin");
        CHECK(fabsf(fabsf(p[0]) - 31.75f) < 14 && fabsf(p[1] - 26.3f) < 5, "cut edge %zu not at an eye", e);
    }
}

/* The inner lips and the mouth bag do not fold: two mouth triangles that
 * share an edge face no more than 90 degrees apart (a fold shows as a fin
 * or a dark crease when the mouth opens).  Exempt are the pairs where the
 * upper and the lower inner lip meet at a corner: in the closed pose they
 * touch, face to face. */
static int lip_sides(const fg_head_mesh *m, size_t t) {
    int s = 0;
    for (int k = 0; k < 3; k++) s |= m->lip_side[m->indices[3 * t + k]];
    return s;
}

static size_t mouth_folds(const fg_head_mesh *m) {
    size_t n = 0, folds = 0;
    edge *e = malloc(m->triangle_count * 3 * sizeof *e);
    for (size_t t = m->skin_triangle_count; t < m->triangle_count; t++) {
        int mouth = 1;
        for (int k = 0; k < 3; k++) {
            int p = m->parts[m->indices[3 * t + k]];
            mouth &= p == FG_PART_LIP || p == FG_PART_MOUTH_INSIDE;
        }
        if (!mouth) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t a = m->indices[3 * t + k], b = m->indices[3 * t + (k + 1) % 3];
            e[n].a = a < b ? a : b;
            e[n].b = a < b ? b : a;
            e[n].dir = (int)t; /* sorts the two uses of an edge next to each other */
            n++;
        }
    }
    qsort(e, n, sizeof *e, edge_cmp);
    for (size_t i = 0; i + 1 < n; i++) {
        if (e[i].a != e[i + 1].a || e[i].b != e[i + 1].b) continue;
        size_t t[2] = {(size_t)e[i].dir, (size_t)e[i + 1].dir};
        int s0 = lip_sides(m, t[0]), s1 = lip_sides(m, t[1]);
        if ((s0 == 1 && s1 == 2) || (s0 == 2 && s1 == 1)) continue;
        double nr[2][3];
        for (int j = 0; j < 2; j++) {
            const float *p = &m->positions[3 * m->indices[3 * t[j]]], *q = &m->positions[3 * m->indices[3 * t[j] + 1]],
                        *r = &m->positions[3 * m->indices[3 * t[j] + 2]];
            double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, v[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
            nr[j][0] = u[1] * v[2] - u[2] * v[1];
            nr[j][1] = u[2] * v[0] - u[0] * v[2];
            nr[j][2] = u[0] * v[1] - u[1] * v[0];
        }
        folds += nr[0][0] * nr[1][0] + nr[0][1] * nr[1][1] + nr[0][2] * nr[1][2] < 0;
    }
    free(e);
    return folds;
}

/* The lid edge follows the eye opening's curve: along every grid column,
 * of two neighbouring skin vertices on either side of a rim one lies on
 * the rim (a stair-step edge, where the eyeball cut the cells wherever they
 * straddled it, is what this prevents).  Skin grid vertex (row j, column
 * i) is 1 + (j - 1) * grid_lon + i. */
static void test_eye_rims(const fg_head_mesh *m) {
    size_t crossings = 0, off_rim = 0;
    for (int i = 0; i < m->grid_lon; i++)
        for (int j = 1; j + 1 < m->grid_lat; j++) {
            const float *a = &m->positions[3 * (1 + (size_t)(j - 1) * m->grid_lon + i)];
            const float *b = &m->positions[3 * (1 + (size_t)j * m->grid_lon + i)];
            double pa[3] = {a[0], a[1], a[2]}, pb[3] = {b[0], b[1], b[2]};
            if (pa[2] < 10 || pb[2] < 10) continue;
            double sa = fg_head_shape_eye_sd(pa), sb = fg_head_shape_eye_sd(pb);
            if ((sa < 0) == (sb < 0)) continue;
            crossings++;
            off_rim += fmin(fabs(sa), fabs(sb)) > 0.01;
        }
    printf("eye rims: %zu column crossings, %zu without a vertex on the rim\n", crossings, off_rim);
    /* Two columns, one at each lateral corner, are let off (two crossings
     * each): they pass just beyond the corner's point, where the opening
     * has no rim to move a vertex onto. */
    CHECK(crossings > 40 && off_rim <= 4, "%zu of %zu rim crossings have no vertex on the rim", off_rim, crossings);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s MEDIAPIPE.obj\n", argv[0]);
        return 2;
    }
    fg_head_mesh m;
    CHECK(fg_head_build(0, &m) == -1 && m.vertex_count == 0, "detail 0 refused");
    CHECK(fg_head_build(FG_HEAD_DETAIL_MAX + 1, &m) == -1, "detail too high refused");
    fg_head_free(&m);
    int rc = fg_head_build(FG_HEAD_DETAIL_DEFAULT, &m);
    CHECK(rc == 0, "build rc %d", rc);
    if (rc) return 1;
    printf("default head: %zu vertices (%zu skin), %zu triangles, grid %d x %d\n", m.vertex_count, m.skin_vertex_count,
           m.triangle_count, m.grid_lon, m.grid_lat);
    CHECK(m.vertex_count >= 5000 && m.vertex_count <= 19000, "vertex count %zu", m.vertex_count);
    test_closed(&m);
    test_values(&m);
    test_components(&m);
    test_deterministic(&m);
    test_layout();
    test_markers(&m);
    test_features(&m, argv[1]);
    test_mouth(&m);
    CHECK(mouth_folds(&m) == 0, "%zu folds in the inner lips and mouth bag", mouth_folds(&m));
    test_eyelid_cut(&m);
    test_eye_rims(&m);
    test_face_xy(&m);
    test_parts(&m);
    fg_head_free(&m);
    /* Every detail level builds a closed mesh. */
    for (int d = FG_HEAD_DETAIL_MIN; d <= 2; d++) {
        fg_head_mesh h;
        CHECK(fg_head_build(d, &h) == 0, "detail %d", d);
        test_closed(&h);
        CHECK(mouth_folds(&h) == 0, "detail %d: %zu folds in the inner lips and mouth bag", d, mouth_folds(&h));
        printf("detail %d: %zu vertices\n", d, h.vertex_count);
        fg_head_free(&h);
    }
    TEST_DONE();
}
