/* fg_bind_propose — fit the default head's face to a mesh (fg_bind_propose.h). */
#include "fg_bind_propose.h"

#include "fg_head.h"
#include "fg_linalg.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID 48 /* cells along the longest side of the mesh's box */
#define ITERATIONS 30

static int fail(char *err, size_t n, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    if (err && n) vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}

/* Nearest-vertex queries through a uniform grid (counting-sorted cells). */
typedef struct grid {
    const float *p;
    size_t n;
    float lo[3], cell;
    int dim[3];
    size_t *start; /* cells + 1 */
    uint32_t *item;
} grid;

static int cell_of(const grid *g, const float *x, int c) {
    int i = (int)floorf((x[c] - g->lo[c]) / g->cell);
    return i < 0 ? 0 : i >= g->dim[c] ? g->dim[c] - 1 : i;
}

static int grid_build(grid *g, const float *p, size_t n) {
    memset(g, 0, sizeof *g);
    g->p = p;
    g->n = n;
    float hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (int c = 0; c < 3; c++) g->lo[c] = FLT_MAX;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            g->lo[c] = fminf(g->lo[c], p[3 * i + c]);
            hi[c] = fmaxf(hi[c], p[3 * i + c]);
        }
    float longest = fmaxf(hi[0] - g->lo[0], fmaxf(hi[1] - g->lo[1], hi[2] - g->lo[2]));
    g->cell = longest > 0 ? longest / GRID : 1;
    for (int c = 0; c < 3; c++) g->dim[c] = (int)((hi[c] - g->lo[c]) / g->cell) + 1;
    size_t cells = (size_t)g->dim[0] * g->dim[1] * g->dim[2];
    g->start = calloc(cells + 1, sizeof *g->start);
    g->item = malloc(n * sizeof *g->item);
    if (!g->start || !g->item) return -1;
    for (size_t i = 0; i < n; i++) {
        const float *x = p + 3 * i;
        size_t k = ((size_t)cell_of(g, x, 2) * g->dim[1] + cell_of(g, x, 1)) * g->dim[0] + cell_of(g, x, 0);
        g->start[k + 1]++;
    }
    for (size_t k = 0; k < cells; k++) g->start[k + 1] += g->start[k];
    size_t *fill = malloc(cells * sizeof *fill);
    if (!fill) return -1;
    memcpy(fill, g->start, cells * sizeof *fill);
    for (size_t i = 0; i < n; i++) {
        const float *x = p + 3 * i;
        size_t k = ((size_t)cell_of(g, x, 2) * g->dim[1] + cell_of(g, x, 1)) * g->dim[0] + cell_of(g, x, 0);
        g->item[fill[k]++] = (uint32_t)i;
    }
    free(fill);
    return 0;
}

static void grid_free(grid *g) {
    free(g->start);
    free(g->item);
}

/* The nearest vertex to q, searching shells of cells outward until no
 * closer vertex can remain; its squared distance in *d2. */
static uint32_t grid_nearest(const grid *g, const float *q, float *d2) {
    int c0[3] = {cell_of(g, q, 0), cell_of(g, q, 1), cell_of(g, q, 2)};
    float best = FLT_MAX;
    uint32_t arg = 0;
    int maxr = g->dim[0] + g->dim[1] + g->dim[2];
    for (int r = 0; r <= maxr; r++) {
        for (int z = c0[2] - r; z <= c0[2] + r; z++) {
            if (z < 0 || z >= g->dim[2]) continue;
            for (int y = c0[1] - r; y <= c0[1] + r; y++) {
                if (y < 0 || y >= g->dim[1]) continue;
                for (int x = c0[0] - r; x <= c0[0] + r; x++) {
                    if (x < 0 || x >= g->dim[0]) continue;
                    if (abs(x - c0[0]) != r && abs(y - c0[1]) != r && abs(z - c0[2]) != r) continue;
                    size_t k = ((size_t)z * g->dim[1] + y) * g->dim[0] + x;
                    for (size_t s = g->start[k]; s < g->start[k + 1]; s++) {
                        const float *p = g->p + 3 * g->item[s];
                        float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2], d = dx * dx + dy * dy + dz * dz;
                        if (d < best) {
                            best = d;
                            arg = g->item[s];
                        }
                    }
                }
            }
        }
        /* Every cell within r of q's cell is searched: a vertex farther
         * out lies at least r cells away. */
        float reach = (float)r * g->cell;
        if (best < FLT_MAX && best <= reach * reach) break;
    }
    *d2 = best;
    return arg;
}

/* Vertices seen from the front (+z), by a z-buffer of the triangles over
 * the x-y box: what is behind the face's surface (teeth, the inside of the
 * mouth, eyeballs under the lids) cannot be a feature point.  Returns the
 * visible vertices' positions (and their indices in *index), or 0. */
#define ZRES 512
static size_t front_vertices(const float *p, size_t V, const uint32_t *tri, size_t T, float **pos_out,
                             uint32_t **index_out) {
    float lo[2] = {FLT_MAX, FLT_MAX}, hi[2] = {-FLT_MAX, -FLT_MAX}, zlo = FLT_MAX, zhi = -FLT_MAX;
    for (size_t v = 0; v < V; v++) {
        for (int c = 0; c < 2; c++) {
            lo[c] = fminf(lo[c], p[3 * v + c]);
            hi[c] = fmaxf(hi[c], p[3 * v + c]);
        }
        zlo = fminf(zlo, p[3 * v + 2]);
        zhi = fmaxf(zhi, p[3 * v + 2]);
    }
    float size = fmaxf(hi[0] - lo[0], hi[1] - lo[1]);
    if (!(size > 0)) return 0;
    float px = size / (ZRES - 1);
    float *zb = malloc((size_t)ZRES * ZRES * sizeof *zb);
    float *pos = malloc(V * 3 * sizeof *pos);
    uint32_t *index = malloc(V * sizeof *index);
    if (!zb || !pos || !index) {
        free(zb);
        free(pos);
        free(index);
        return 0;
    }
    for (size_t i = 0; i < (size_t)ZRES * ZRES; i++) zb[i] = -FLT_MAX;
    for (size_t t = 0; t < T; t++) {
        const float *a = p + 3 * (size_t)tri[3 * t], *b = p + 3 * (size_t)tri[3 * t + 1],
                    *c = p + 3 * (size_t)tri[3 * t + 2];
        float ax = (a[0] - lo[0]) / px, ay = (a[1] - lo[1]) / px, bx = (b[0] - lo[0]) / px, by = (b[1] - lo[1]) / px;
        float cx = (c[0] - lo[0]) / px, cy = (c[1] - lo[1]) / px;
        float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        if (fabsf(area) < 1e-12f) continue;
        int x0 = (int)fmaxf(0, floorf(fminf(ax, fminf(bx, cx)))),
            x1 = (int)fminf(ZRES - 1, ceilf(fmaxf(ax, fmaxf(bx, cx))));
        int y0 = (int)fmaxf(0, floorf(fminf(ay, fminf(by, cy)))),
            y1 = (int)fminf(ZRES - 1, ceilf(fmaxf(ay, fmaxf(by, cy))));
        for (int y = y0; y <= y1; y++)
            for (int x = x0; x <= x1; x++) {
                float wa = ((bx - x) * (cy - y) - (by - y) * (cx - x)) / area;
                float wb = ((cx - x) * (ay - y) - (cy - y) * (ax - x)) / area;
                float wc = 1 - wa - wb;
                if (wa < 0 || wb < 0 || wc < 0) continue;
                float z = wa * a[2] + wb * b[2] + wc * c[2];
                if (z > zb[(size_t)y * ZRES + x]) zb[(size_t)y * ZRES + x] = z;
            }
    }
    /* A vertex is seen when it is near the front-most surface at its
     * pixel or a neighbour (edges of silhouettes). */
    float tol = 0.004f * fmaxf(size, zhi - zlo);
    size_t n = 0;
    for (size_t v = 0; v < V; v++) {
        int x = (int)lroundf((p[3 * v] - lo[0]) / px), y = (int)lroundf((p[3 * v + 1] - lo[1]) / px);
        float front = -FLT_MAX;
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                int xx = x + dx, yy = y + dy;
                if (xx >= 0 && yy >= 0 && xx < ZRES && yy < ZRES) front = fmaxf(front, zb[(size_t)yy * ZRES + xx]);
            }
        if (p[3 * v + 2] >= front - tol) {
            memcpy(pos + 3 * n, p + 3 * v, 3 * sizeof *pos);
            index[n++] = (uint32_t)v;
        }
    }
    free(zb);
    *pos_out = pos;
    *index_out = index;
    return n;
}

static void apply(double s, const double R[9], const double t[3], const float *x, float *y) {
    for (int r = 0; r < 3; r++)
        y[r] = (float)(s * (R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2]) + t[r]);
}

static int cmp_float(const void *a, const void *b) {
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* The default head's face: skin vertices inside the face square, at most
 * one per cell of a TEMPLATE_CELLS x TEMPLATE_CELLS grid over it, so every
 * part of the face weighs in the fit by its area, not by how densely the
 * head's grid rows happen to lie there (they crowd over the eyelids). */
#define TEMPLATE_CELLS 50
static size_t template_face(const fg_head_mesh *hm, float **out) {
    float *p = malloc(hm->skin_vertex_count * 3 * sizeof *p);
    unsigned char taken[TEMPLATE_CELLS][TEMPLATE_CELLS] = {{0}};
    size_t n = 0;
    if (!p) return 0;
    for (size_t v = 0; v < hm->skin_vertex_count; v++) {
        const float *f = hm->face_xy + 2 * v;
        if (f[0] < 0.05f || f[0] > 0.95f || f[1] < 0.0f || f[1] > 1.0f) continue;
        if (hm->normals[3 * v + 2] < 0.2f) continue; /* the front of the face only */
        int cx = (int)((f[0] - 0.05f) / 0.9f * TEMPLATE_CELLS), cy = (int)(f[1] * TEMPLATE_CELLS);
        if (cx >= TEMPLATE_CELLS) cx = TEMPLATE_CELLS - 1;
        if (cy >= TEMPLATE_CELLS) cy = TEMPLATE_CELLS - 1;
        if (taken[cy][cx]) continue;
        taken[cy][cx] = 1;
        memcpy(p + 3 * n++, hm->positions + 3 * v, 3 * sizeof *p);
    }
    *out = p;
    return n;
}

/* Start: the template's nose tip on the mesh's most forward vertex, its
 * width (x extent) on the mesh's. */
static void initial_pose(const float *mp, size_t V, const fg_head_mesh *hm, const float *tp, size_t n, double *s,
                         double R[9], double t[3]) {
    float mlo = FLT_MAX, mhi = -FLT_MAX, tlo = FLT_MAX, thi = -FLT_MAX;
    size_t front = 0;
    for (size_t v = 0; v < V; v++) {
        mlo = fminf(mlo, mp[3 * v]);
        mhi = fmaxf(mhi, mp[3 * v]);
        if (mp[3 * v + 2] > mp[3 * front + 2]) front = v;
    }
    for (size_t i = 0; i < n; i++) {
        tlo = fminf(tlo, tp[3 * i]);
        thi = fmaxf(thi, tp[3 * i]);
    }
    *s = thi > tlo ? (mhi - mlo) / (thi - tlo) : 1.0;
    memset(R, 0, 9 * sizeof *R);
    R[0] = R[4] = R[8] = 1;
    const float *nose = hm->feature_pos[FG_FP_NOSE_TIP];
    for (int c = 0; c < 3; c++) t[c] = mp[3 * front + c] - *s * nose[c];
}

int fg_bind_propose(const float *all, size_t all_count, const uint32_t *tri, size_t T, fg_bind_proposal *out, char *err,
                    size_t err_size) {
    memset(out, 0, sizeof *out);
    float *mp = NULL;
    uint32_t *seen = NULL;
    size_t V = front_vertices(all, all_count, tri, T, &mp, &seen);
    if (V < 16) {
        free(mp);
        free(seen);
        return fail(err, err_size, "%zu vertices seen from the front (+z): too few for a face", V);
    }
    fg_head_mesh hm;
    if (fg_head_build(1, &hm) != 0) {
        free(mp);
        free(seen);
        return fail(err, err_size, "out of memory");
    }
    float *tp = NULL, *moved = NULL, *dist = NULL, *sorted = NULL;
    double *src = NULL, *dst = NULL;
    grid g;
    int rc = -1;
    size_t n = template_face(&hm, &tp);
    moved = malloc(n * 3 * sizeof *moved);
    dist = malloc(n * sizeof *dist);
    sorted = malloc(n * sizeof *sorted);
    src = malloc(n * 3 * sizeof *src);
    dst = malloc(n * 3 * sizeof *dst);
    if (grid_build(&g, mp, V) || !n || !moved || !dist || !sorted || !src || !dst) {
        fail(err, err_size, "out of memory");
        goto done;
    }
    double s, R[9], t[3];
    initial_pose(mp, V, &hm, tp, n, &s, R, t);
    uint32_t *match = malloc(n * sizeof *match);
    if (!match) {
        fail(err, err_size, "out of memory");
        goto done;
    }
    for (int it = 0; it < ITERATIONS; it++) {
        for (size_t i = 0; i < n; i++) {
            float d2;
            apply(s, R, t, tp + 3 * i, moved + 3 * i);
            match[i] = grid_nearest(&g, moved + 3 * i, &d2);
            dist[i] = sqrtf(d2);
        }
        memcpy(sorted, dist, n * sizeof *sorted);
        qsort(sorted, n, sizeof *sorted, cmp_float);
        float keep = 2.5f * sorted[n / 2];
        size_t m = 0;
        double sum2 = 0;
        for (size_t i = 0; i < n; i++) {
            if (dist[i] > keep) continue;
            for (int c = 0; c < 3; c++) {
                src[3 * m + c] = tp[3 * i + c];
                dst[3 * m + c] = mp[3 * (size_t)match[i] + c];
            }
            sum2 += (double)dist[i] * dist[i];
            m++;
        }
        out->rms = m ? sqrt(sum2 / (double)m) : 0;
        out->iterations = it + 1;
        if (m < 16 || fg_similarity_fit(src, dst, m, 1, &s, R, t) != 0 || !isfinite(s) || !(s > 0)) {
            free(match);
            fail(err, err_size, "the fit of the default face degenerated (is the face looking toward +z, +y up?)");
            goto done;
        }
    }
    free(match);
    out->scale = s;
    for (int f = 0; f < FG_FP_COUNT; f++) {
        float q[3], d2;
        apply(s, R, t, hm.feature_pos[f], q);
        out->vertex[f] = grid_nearest(&g, q, &d2);
        out->distance[f] = sqrtf(d2);
    }
    /* The nose tip: the most forward vertex within a few millimetres. */
    float q[3], radius = (float)(6.0 * s);
    apply(s, R, t, hm.feature_pos[FG_FP_NOSE_TIP], q);
    for (size_t v = 0; v < V; v++) {
        const float *p = mp + 3 * v;
        float dx = p[0] - q[0], dy = p[1] - q[1];
        if (dx * dx + dy * dy <= radius * radius && p[2] > mp[3 * (size_t)out->vertex[FG_FP_NOSE_TIP] + 2])
            out->vertex[FG_FP_NOSE_TIP] = (uint32_t)v;
    }
    /* The chin: the gnathion, the midline vertex near the fitted chin
     * (the nose tip's x) that is furthest forward-and-down (largest z - y). */
    apply(s, R, t, hm.feature_pos[FG_FP_CHIN], q);
    radius = (float)(25.0 * s);
    float best_chin = -FLT_MAX, mid_x = mp[3 * (size_t)out->vertex[FG_FP_NOSE_TIP]];
    for (size_t v = 0; v < V; v++) {
        const float *p = mp + 3 * v;
        float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        if (fabsf(p[0] - mid_x) > (float)(2.0 * s) || dx * dx + dy * dy + dz * dz > radius * radius) continue;
        if (p[2] - p[1] > best_chin) {
            best_chin = p[2] - p[1];
            out->vertex[FG_FP_CHIN] = (uint32_t)v;
        }
    }
    /* Closed lips: the inner lip points may land on one vertex; the lower
     * one is then the nearest seen vertex below the upper one. */
    if (out->vertex[FG_FP_UPPER_LIP_INNER] == out->vertex[FG_FP_LOWER_LIP_INNER]) {
        const float *u = mp + 3 * (size_t)out->vertex[FG_FP_UPPER_LIP_INNER];
        float best = FLT_MAX;
        for (size_t v = 0; v < V; v++) {
            const float *x = mp + 3 * v;
            /* sideways steps count thrice: stay on the lips' midline */
            float d = 9 * (x[0] - u[0]) * (x[0] - u[0]) + (x[1] - u[1]) * (x[1] - u[1]) + (x[2] - u[2]) * (x[2] - u[2]);
            if (x[1] < u[1] && d < best) {
                best = d;
                out->vertex[FG_FP_LOWER_LIP_INNER] = (uint32_t)v;
            }
        }
    }
    for (int f = 0; f < FG_FP_COUNT; f++) {
        const float *x = mp + 3 * (size_t)out->vertex[f];
        apply(s, R, t, hm.feature_pos[f], q);
        out->distance[f] =
            sqrtf((x[0] - q[0]) * (x[0] - q[0]) + (x[1] - q[1]) * (x[1] - q[1]) + (x[2] - q[2]) * (x[2] - q[2]));
        out->vertex[f] = seen[out->vertex[f]];
    }
    rc = 0;
done:
    free(mp);
    free(seen);
    grid_free(&g);
    free(tp);
    free(moved);
    free(dist);
    free(sorted);
    free(src);
    free(dst);
    fg_head_free(&hm);
    return rc;
}
