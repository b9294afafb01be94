#include "fg_deform.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, size_t n, int code, const char *fmt, ...) {
    if (err && n) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, n, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* Vertex graph as CSR, without cut edges; each undirected edge in both
 * directions, duplicates (shared by two triangles) removed.  Built in
 * linear time from the triangles: per-vertex lists are short (about 6), so
 * duplicates and cuts are found by scanning them. */
typedef struct graph {
    size_t *start;
    uint32_t *adj;
    float *len;
} graph;

/* Removes b from a's list (marks it UINT32_MAX). */
static void drop_neighbour(graph *g, uint32_t a, uint32_t b) {
    for (size_t s = g->start[a]; s < g->start[a + 1]; s++)
        if (g->adj[s] == b) g->adj[s] = UINT32_MAX;
}

static int build_graph(const fg_mesh *m, graph *g) {
    size_t V = m->vertex_count, T = m->triangle_count;
    g->start = calloc(V + 1, sizeof *g->start);
    g->adj = malloc((6 * T + 1) * sizeof *g->adj);
    g->len = malloc((6 * T + 1) * sizeof *g->len);
    size_t *fill = malloc((V + 1) * sizeof *fill);
    if (!g->start || !g->adj || !g->len || !fill) {
        free(fill);
        return FG_ENOMEM;
    }
    /* Count, then place every directed half of every triangle edge. */
    for (size_t t = 0; t < T; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = m->indices[3 * t + e], b = m->indices[3 * t + (e + 1) % 3];
            if (a == b || (m->lip_side && (m->lip_side[a] | m->lip_side[b]) == 3)) continue;
            g->start[a + 1]++;
            g->start[b + 1]++;
        }
    for (size_t v = 0; v < V; v++) g->start[v + 1] += g->start[v];
    memcpy(fill, g->start, (V + 1) * sizeof *fill);
    for (size_t t = 0; t < T; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = m->indices[3 * t + e], b = m->indices[3 * t + (e + 1) % 3];
            if (a == b || (m->lip_side && (m->lip_side[a] | m->lip_side[b]) == 3)) continue;
            g->adj[fill[a]++] = b;
            g->adj[fill[b]++] = a;
        }
    for (size_t i = 0; i < m->cut_edge_count; i++) {
        uint32_t a = m->cut_edges[2 * i], b = m->cut_edges[2 * i + 1];
        drop_neighbour(g, a, b);
        drop_neighbour(g, b, a);
    }
    /* Compact: drop removed entries and repeats, keep first occurrences. */
    size_t w = 0;
    for (size_t v = 0; v < V; v++) {
        size_t s0 = g->start[v], s1 = g->start[v + 1], row = w;
        for (size_t s = s0; s < s1; s++) {
            uint32_t u = g->adj[s];
            if (u == UINT32_MAX) continue;
            size_t q = row;
            while (q < w && g->adj[q] != u) q++;
            if (q < w) continue;
            const float *pa = m->positions + 3 * v, *pb = m->positions + 3 * u;
            double dx = (double)pa[0] - pb[0], dy = (double)pa[1] - pb[1], dz = (double)pa[2] - pb[2];
            g->adj[w] = u;
            g->len[w++] = (float)sqrt(dx * dx + dy * dy + dz * dz);
        }
        g->start[v] = row;
    }
    g->start[V] = w;
    free(fill);
    return FG_OK;
}

static void graph_free(graph *g) {
    free(g->start);
    free(g->adj);
    free(g->len);
}

/* Binary min-heap of (distance, vertex) with lazy deletion. */
typedef struct heap_item {
    double d;
    uint32_t v;
} heap_item;

typedef struct heap {
    heap_item *a;
    size_t n, cap;
} heap;

static int heap_push(heap *h, double d, uint32_t v) {
    if (h->n == h->cap) {
        size_t nc = h->cap ? 2 * h->cap : 1024;
        heap_item *na = realloc(h->a, nc * sizeof *na);
        if (!na) return -1;
        h->a = na;
        h->cap = nc;
    }
    size_t i = h->n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (h->a[p].d <= d) break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i].d = d;
    h->a[i].v = v;
    return 0;
}

static heap_item heap_pop(heap *h) {
    heap_item top = h->a[0], last = h->a[--h->n];
    size_t i = 0;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, s = i;
        double sd = last.d;
        if (l < h->n && h->a[l].d < sd) { s = l; sd = h->a[l].d; }
        if (r < h->n && h->a[r].d < sd) s = r;
        if (s == i) break;
        h->a[i] = h->a[s];
        i = s;
    }
    if (h->n) h->a[i] = last;
    return top;
}

static int relays(const fg_mesh *m, uint32_t v) {
    if (!m->parts) return 1;
    int p = m->parts[v];
    return p != FG_PART_EYE && p != FG_PART_TEETH && p != FG_PART_MOUTH_INSIDE;
}

/* Side a marker may seed from: 0 = any. */
static int marker_side(const fg_mesh *m, size_t k) {
    int g = m->marker_groups ? m->marker_groups[k] : -1;
    if (g == FG_MG_UPPER_LIP) return 1;
    if (g == FG_MG_LOWER_LIP || g == FG_MG_CHIN || g == FG_MG_JAW) return 2;
    if (g == FG_MG_MOUTH_CORNER) return 0; /* the corners join both lips */
    return m->lip_side ? m->lip_side[m->marker_vertex[k]] : 0;
}

typedef struct entry {
    uint32_t v, k;
    float r;
} entry;

int fg_deform_build(const fg_mesh *m, double c, double p, double radius, double fade, fg_deform_weights *out,
                    char *err, size_t err_size) {
    memset(out, 0, sizeof *out);
    size_t V = m->vertex_count, K = m->marker_count;
    if (!(c > 0) || !isfinite(c)) return fail(err, err_size, FG_EINVAL, "c must be a finite number > 0, got %g", c);
    if (!(p > 0) || !isfinite(p)) return fail(err, err_size, FG_EINVAL, "p must be a finite number > 0, got %g", p);
    if (!(radius > 0) || !isfinite(radius))
        return fail(err, err_size, FG_EINVAL, "radius must be a finite number > 0, got %g", radius);
    if (!(fade >= 0 && fade <= radius))
        return fail(err, err_size, FG_EINVAL, "fade must lie in [0, radius %g], got %g", radius, fade);
    if (!V || !m->positions || !m->indices) return fail(err, err_size, FG_EINVAL, "the mesh has no vertices");
    if (K && (!m->marker_pos || !m->marker_vertex))
        return fail(err, err_size, FG_EINVAL, "the mesh has no marker binding");
    for (size_t k = 0; k < K; k++)
        if (m->marker_vertex[k] >= V)
            return fail(err, err_size, FG_EINVAL, "marker %zu is bound to vertex %u, out of range", k, m->marker_vertex[k]);
    for (size_t t = 0; t < 3 * m->triangle_count; t++)
        if (m->indices[t] >= V) return fail(err, err_size, FG_EINVAL, "triangle index %u out of range", m->indices[t]);
    for (size_t i = 0; i < 2 * m->cut_edge_count; i++)
        if (m->cut_edges[i] >= V)
            return fail(err, err_size, FG_EINVAL, "cut edge %zu names vertex %u, out of range", i / 2, m->cut_edges[i]);

    graph g = {0};
    heap h = {0};
    double *dist = NULL, *rmin = NULL; /* rmin: distance to the nearest marker, for φ */
    uint32_t *touched = NULL;
    entry *ent = NULL;
    size_t nent = 0, cap = 0;
    int rc = build_graph(m, &g);
    if (rc) goto done;
    rc = FG_ENOMEM;
    dist = malloc(V * sizeof *dist);
    rmin = malloc(V * sizeof *rmin);
    touched = malloc(V * sizeof *touched);
    if (!dist || !rmin || !touched) goto done;
    for (size_t v = 0; v < V; v++) dist[v] = rmin[v] = INFINITY;

    for (size_t k = 0; k < K; k++) {
        if (m->marker_lost && m->marker_lost[k]) continue;
        size_t nt = 0;
        const float *mp = m->marker_pos + 3 * k;
        uint32_t mv = m->marker_vertex[k];
        int side = marker_side(m, k);
        h.n = 0;
        /* Seeds: the bound vertex and its (unblocked) neighbours. */
        for (size_t s = g.start[mv], s1 = g.start[mv + 1]; s <= s1; s++) {
            uint32_t v = s == s1 ? mv : g.adj[s];
            if (side && m->lip_side && m->lip_side[v] && m->lip_side[v] != side) continue;
            const float *q = m->positions + 3 * v;
            double d = sqrt(((double)q[0] - mp[0]) * ((double)q[0] - mp[0]) + ((double)q[1] - mp[1]) * ((double)q[1] - mp[1]) +
                            ((double)q[2] - mp[2]) * ((double)q[2] - mp[2]));
            if (d > radius || d >= dist[v]) continue;
            if (dist[v] == INFINITY) touched[nt++] = v;
            dist[v] = d;
            if (heap_push(&h, d, v)) goto done;
        }
        while (h.n) {
            heap_item it = heap_pop(&h);
            if (it.d > dist[it.v]) continue; /* stale */
            if (!relays(m, it.v)) continue;
            for (size_t s = g.start[it.v]; s < g.start[it.v + 1]; s++) {
                uint32_t u = g.adj[s];
                double nd = it.d + g.len[s];
                if (nd > radius || nd >= dist[u]) continue;
                if (side && m->lip_side && m->lip_side[u] && m->lip_side[u] != side) continue;
                if (dist[u] == INFINITY) touched[nt++] = u;
                dist[u] = nd;
                if (heap_push(&h, nd, u)) goto done;
            }
        }
        if (nent + nt > cap) {
            size_t nc = cap ? 2 * cap : 4096;
            while (nc < nent + nt) nc *= 2;
            entry *ne = realloc(ent, nc * sizeof *ne);
            if (!ne) goto done;
            ent = ne;
            cap = nc;
        }
        for (size_t i = 0; i < nt; i++) {
            uint32_t v = touched[i];
            if (dist[v] < rmin[v]) rmin[v] = dist[v];
            ent[nent].v = v;
            ent[nent].k = (uint32_t)k;
            ent[nent].r = (float)dist[v];
            nent++;
            dist[v] = INFINITY;
        }
    }

    /* Transpose the per-marker lists into per-vertex rows (markers stay in
     * ascending order within a row because they were visited in order). */
    out->row = calloc(V + 1, sizeof *out->row);
    out->col = malloc((nent + 1) * sizeof *out->col);
    out->w = malloc((nent + 1) * sizeof *out->w);
    out->raw = malloc((nent + 1) * sizeof *out->raw);
    out->dist = malloc((nent + 1) * sizeof *out->dist);
    out->phi = malloc(V * sizeof *out->phi);
    if (!out->row || !out->col || !out->w || !out->raw || !out->dist || !out->phi) goto done;
    for (size_t i = 0; i < nent; i++) out->row[ent[i].v + 1]++;
    for (size_t v = 0; v < V; v++) out->row[v + 1] += out->row[v];
    size_t *fill = malloc((V + 1) * sizeof *fill);
    if (!fill) goto done;
    memcpy(fill, out->row, (V + 1) * sizeof *fill);
    for (size_t i = 0; i < nent; i++) {
        size_t at = fill[ent[i].v]++;
        out->col[at] = ent[i].k;
        out->dist[at] = ent[i].r;
        out->raw[at] = c * exp(-(double)ent[i].r / p); /* eq. (2) */
    }
    free(fill);
    for (size_t v = 0; v < V; v++) {
        double sum = 0;
        for (size_t i = out->row[v]; i < out->row[v + 1]; i++) sum += out->raw[i];
        /* φ: 1 inside radius - fade, smoothly 0 at the radius (header). */
        double phi = 1.0;
        if (fade > 0 && rmin[v] > radius - fade) {
            double t = fmin(1.0, (rmin[v] - (radius - fade)) / fade);
            phi = 1.0 - t * t * (3.0 - 2.0 * t);
        }
        out->phi[v] = (float)phi;
        for (size_t i = out->row[v]; i < out->row[v + 1]; i++) out->w[i] = (float)(phi * out->raw[i] / sum);
    }
    double s = m->capture_scale;
    for (int i = 0; i < 9; i++) out->lin[i] = (float)(s * m->capture_rotation[i]);
    out->vertex_count = V;
    out->marker_count = K;
    out->c = c;
    out->p = p;
    out->radius = radius;
    out->fade = fade;
    rc = FG_OK;
done:
    if (rc == FG_ENOMEM) fail(err, err_size, rc, "out of memory");
    if (rc) fg_deform_free(out);
    graph_free(&g);
    free(h.a);
    free(dist);
    free(rmin);
    free(touched);
    free(ent);
    return rc;
}

void fg_deform_free(fg_deform_weights *w) {
    if (!w) return;
    free(w->row);
    free(w->col);
    free(w->w);
    free(w->raw);
    free(w->dist);
    free(w->phi);
    memset(w, 0, sizeof *w);
}

/* One vertex, one shape: Σ_i wt[i] · y[col[i]], then D's linear part and
 * the region weight.  eq. (1) after eq. (3): the mean commutes with it. */
static void deform_vertex(const fg_deform_weights *w, size_t r0, size_t r1, const float *wt, const float *y,
                          float scale, float *o) {
    const float *L = w->lin;
    float ax = 0, ay = 0, az = 0;
    for (size_t i = r0; i < r1; i++) {
        const float *yk = y + 3 * (size_t)w->col[i];
        float wi = wt[i - r0];
        ax += wi * yk[0];
        ay += wi * yk[1];
        az += wi * yk[2];
    }
    o[0] = scale * (L[0] * ax + L[1] * ay + L[2] * az);
    o[1] = scale * (L[3] * ax + L[4] * ay + L[5] * az);
    o[2] = scale * (L[6] * ax + L[7] * ay + L[8] * az);
}

void fg_deform_shapes(const fg_deform_weights *w, const float *marker_shapes, size_t n, const float *region_w,
                      size_t channels, const int32_t *region, float *vertex_shapes) {
    size_t V = w->vertex_count, K = w->marker_count;
    /* Row by row: each vertex's few markers stay in cache across shapes. */
    for (size_t v = 0; v < V; v++) {
        size_t r0 = w->row[v], r1 = w->row[v + 1];
        for (size_t j = 0; j < n; j++) {
            float scale = 1.0f;
            if (region_w && region && region[j] >= 0) scale = region_w[v * channels + (size_t)region[j]];
            deform_vertex(w, r0, r1, w->w + r0, marker_shapes + j * 3 * K, scale, vertex_shapes + j * 3 * V + 3 * v);
        }
    }
}

int fg_deform_region_shapes(const fg_deform_weights *w, const float *marker_shapes, size_t n, const float *region_w,
                            size_t channels, const int32_t *region, const float *marker_keep, float *vertex_shapes) {
    if (!marker_keep || !region || !channels) {
        fg_deform_shapes(w, marker_shapes, n, region_w, channels, region, vertex_shapes);
        return FG_OK;
    }
    size_t V = w->vertex_count, K = w->marker_count, longest = 1;
    for (size_t v = 0; v < V; v++)
        if (w->row[v + 1] - w->row[v] > longest) longest = w->row[v + 1] - w->row[v];
    /* Per vertex, the row's weights renormalised over each region's kept
     * markers: channels × row length. */
    float *wr = malloc(channels * longest * sizeof *wr);
    if (!wr) return FG_ENOMEM;
    for (size_t v = 0; v < V; v++) {
        size_t r0 = w->row[v], r1 = w->row[v + 1];
        for (size_t c = 0; c < channels; c++) {
            double sum = 0;
            for (size_t i = r0; i < r1; i++) sum += w->raw[i] * marker_keep[(size_t)w->col[i] * channels + c];
            double f = sum > 0 ? w->phi[v] / sum : 0.0;
            for (size_t i = r0; i < r1; i++)
                wr[c * longest + (i - r0)] = (float)(f * w->raw[i] * marker_keep[(size_t)w->col[i] * channels + c]);
        }
        for (size_t j = 0; j < n; j++) {
            const float *wt = w->w + r0;
            float scale = 1.0f;
            if (region[j] >= 0 && (size_t)region[j] < channels) {
                wt = wr + (size_t)region[j] * longest;
                if (region_w) scale = region_w[v * channels + (size_t)region[j]];
            }
            deform_vertex(w, r0, r1, wt, marker_shapes + j * 3 * K, scale, vertex_shapes + j * 3 * V + 3 * v);
        }
    }
    free(wr);
    return FG_OK;
}
