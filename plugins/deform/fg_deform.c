#define _POSIX_C_SOURCE 200809L /* getrusage for the phase page faults */
#include "fg_deform.h"
#include "fg_clock.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

/* Phase timing (only with a times record): CPU time of this thread and
 * minor page faults, from the previous mark to now. */
typedef struct mark {
    double cpu;
    long faults;
} mark;

static void mark_now(mark *k) {
    struct rusage ru;
    k->cpu = fg_clock_thread_cpu();
    k->faults = getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_minflt : 0;
}

static void lap(fg_deform_build_times *times, int phase, mark *k) {
    if (!times) return;
    mark now;
    mark_now(&now);
    times->cpu[phase] += now.cpu - k->cpu;
    times->faults[phase] += now.faults - k->faults;
    *k = now;
}

#define LAP(phase) lap(times, FG_DEFORM_PHASE_##phase, &t0)

static int fail(char *err, size_t n, int code, const char *fmt, ...) {
    if (err && n) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, n, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* The surface as a vertex graph (CSR): each vertex's distinct neighbours
 * and the straight-line length to each, without the edges that may not be
 * crossed (cut edges, and edges joining lip side 1 to side 2).  Built from
 * the vertex -> incident corner lists (corner = 3 t + c): a vertex's
 * neighbours are the other two corners of its triangles, gathered and
 * de-duplicated vertex by vertex.  (On a virtual machine the first touch
 * of a fresh page can cost 10 us, more than building the graph: keep the
 * arrays few and at their exact size.) */
typedef struct graph {
    uint32_t *start; /* V + 1 */
    uint32_t *adj;   /* start[V] */
    float *len;      /* start[V] */
} graph;

static int crosses_lips(const fg_mesh *m, uint32_t a, uint32_t b) {
    return m->lip_side && (m->lip_side[a] | m->lip_side[b]) == 3;
}

static int build_graph(const fg_mesh *m, graph *g) {
    size_t V = m->vertex_count, T = m->triangle_count;
    const uint32_t *ix = m->indices;
    int rc = FG_ENOMEM;
    uint32_t *cstart = calloc(V + 1, sizeof *cstart), *corner = malloc((3 * T + 1) * sizeof *corner), *cand = NULL;
    uint8_t *blocked = malloc(T + 1); /* per triangle, bit c: edge corner c -> c + 1 */
    g->start = malloc((V + 1) * sizeof *g->start);
    if (!cstart || !corner || !blocked || !g->start) goto done;
    for (size_t i = 0; i < 3 * T; i++) cstart[ix[i] + 1]++;
    uint32_t most = 0;
    for (size_t v = 0; v < V; v++) {
        if (cstart[v + 1] > most) most = cstart[v + 1];
        cstart[v + 1] += cstart[v];
    }
    /* cstart[v] is v's insertion cursor, then shifted back. */
    for (size_t i = 0; i < 3 * T; i++) corner[cstart[ix[i]]++] = (uint32_t)i;
    for (size_t v = V; v > 0; v--) cstart[v] = cstart[v - 1];
    cstart[0] = 0;
    for (size_t t = 0; t < T; t++) {
        uint8_t bits = 0;
        for (int c = 0; c < 3; c++)
            if (crosses_lips(m, ix[3 * t + c], ix[3 * t + (c + 1) % 3])) bits |= (uint8_t)(1u << c);
        blocked[t] = bits;
    }
    for (size_t e = 0; e < m->cut_edge_count; e++) { /* blocked in every triangle that has it */
        uint32_t a = m->cut_edges[2 * e], b = m->cut_edges[2 * e + 1];
        for (uint32_t s = cstart[a]; s < cstart[a + 1]; s++) {
            uint32_t t = corner[s] / 3, c = corner[s] % 3;
            if (ix[3 * t + (c + 1) % 3] == b) blocked[t] |= (uint8_t)(1u << c);
            if (ix[3 * t + (c + 2) % 3] == b) blocked[t] |= (uint8_t)(1u << ((c + 2) % 3));
        }
    }
    cand = malloc((2 * (size_t)most + 1) * sizeof *cand);
    if (!cand) goto done;
    /* Two passes over the vertices, counting then writing, so the edge
     * arrays are allocated at their exact size. */
    for (int pass = 0; pass < 2; pass++) {
        uint32_t w = 0;
        for (size_t v = 0; v < V; v++) {
            size_t n = 0;
            for (uint32_t s = cstart[v]; s < cstart[v + 1]; s++) {
                uint32_t t = corner[s] / 3, c = corner[s] % 3;
                uint32_t next = ix[3 * t + (c + 1) % 3], prev = ix[3 * t + (c + 2) % 3];
                if (next != v && !(blocked[t] >> c & 1)) cand[n++] = next;
                if (prev != v && !(blocked[t] >> ((c + 2) % 3) & 1)) cand[n++] = prev;
            }
            /* keep the first occurrence of each neighbour, in order */
            size_t u0 = 0;
            for (size_t i = 0; i < n; i++) {
                size_t q = 0;
                while (q < u0 && cand[q] != cand[i]) q++;
                if (q == u0) cand[u0++] = cand[i];
            }
            g->start[v] = w;
            if (pass) {
                const float *pv = m->positions + 3 * v;
                for (size_t i = 0; i < u0; i++) {
                    const float *pu = m->positions + 3 * (size_t)cand[i];
                    double dx = (double)pv[0] - pu[0], dy = (double)pv[1] - pu[1], dz = (double)pv[2] - pu[2];
                    g->adj[w + i] = cand[i];
                    g->len[w + i] = (float)sqrt(dx * dx + dy * dy + dz * dz);
                }
            }
            w += (uint32_t)u0;
        }
        g->start[V] = w;
        if (!pass) {
            g->adj = malloc(((size_t)w + 1) * sizeof *g->adj);
            g->len = malloc(((size_t)w + 1) * sizeof *g->len);
            if (!g->adj || !g->len) goto done;
        }
    }
    rc = FG_OK;
done:
    free(cstart);
    free(corner);
    free(blocked);
    free(cand);
    return rc;
}

static void graph_free(graph *g) {
    free(g->start);
    free(g->adj);
    free(g->len);
}

/* 4-ary min-heap of (distance, vertex) with lazy deletion: shallower than
 * a binary heap, and a node's children share a cache line. */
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
        size_t p = (i - 1) / 4;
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
    size_t i = 0, n = h->n;
    for (;;) {
        size_t c0 = 4 * i + 1, s = i;
        double sd = last.d;
        if (c0 >= n) break;
        size_t c1 = c0 + 4 < n ? c0 + 4 : n;
        for (size_t c = c0; c < c1; c++)
            if (h->a[c].d < sd) {
                s = c;
                sd = h->a[c].d;
            }
        if (s == i) break;
        h->a[i] = h->a[s];
        i = s;
    }
    if (n) h->a[i] = last;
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

/* φ: 1 inside radius - fade, smoothly 0 at the radius (header). */
static double fade_factor(double r, double radius, double fade) {
    if (!(fade > 0) || r <= radius - fade) return 1.0;
    double t = fmin(1.0, (r - (radius - fade)) / fade);
    return 1.0 - t * t * (3.0 - 2.0 * t);
}

/* One vertex a marker reaches, at surface distance r. */
typedef struct reach {
    uint32_t v;
    float r;
} reach;

/* Dijkstra from marker k's bound point over `g`, up to `radius`.  dist[]
 * is INFINITY everywhere on entry; the reached vertices are appended to
 * touched[*nt...] with their distance left in dist[] (the caller resets
 * them).  Returns FG_OK or FG_ENOMEM. */
static int reach_marker(const fg_mesh *m, const graph *g, size_t k, double radius, double *dist, uint32_t *touched,
                        size_t *nt, heap *h) {
    const float *mp = m->marker_pos + 3 * k;
    const uint8_t *ls = m->lip_side;
    uint32_t mv = m->marker_vertex[k];
    int side = ls ? marker_side(m, k) : 0;
    h->n = 0;
    /* Seeds: the bound vertex and its (unblocked) neighbours. */
    for (uint32_t s = g->start[mv], s1 = g->start[mv + 1]; s <= s1; s++) {
        uint32_t v = s == s1 ? mv : g->adj[s];
        if (side && ls[v] && ls[v] != side) continue;
        const float *q = m->positions + 3 * (size_t)v;
        double d =
            sqrt(((double)q[0] - mp[0]) * ((double)q[0] - mp[0]) + ((double)q[1] - mp[1]) * ((double)q[1] - mp[1]) +
                 ((double)q[2] - mp[2]) * ((double)q[2] - mp[2]));
        if (d > radius || d >= dist[v]) continue;
        if (dist[v] == INFINITY) touched[(*nt)++] = v;
        dist[v] = d;
        if (heap_push(h, d, v)) return FG_ENOMEM;
    }
    while (h->n) {
        heap_item it = heap_pop(h);
        if (it.d > dist[it.v]) continue; /* stale */
        if (!relays(m, it.v)) continue;
        for (uint32_t s = g->start[it.v], s1 = g->start[it.v + 1]; s < s1; s++) {
            uint32_t u = g->adj[s];
            double nd = it.d + g->len[s];
            if (nd > radius || nd >= dist[u]) continue;
            if (side && ls[u] && ls[u] != side) continue;
            if (dist[u] == INFINITY) touched[(*nt)++] = u;
            dist[u] = nd;
            if (heap_push(h, nd, u)) return FG_ENOMEM;
        }
    }
    return FG_OK;
}

int fg_deform_build(const fg_mesh *m, double c, double p, double radius, double fade, fg_deform_weights *out, char *err,
                    size_t err_size) {
    return fg_deform_build_timed(m, c, p, radius, fade, out, err, err_size, NULL);
}

int fg_deform_build_timed(const fg_mesh *m, double c, double p, double radius, double fade, fg_deform_weights *out,
                          char *err, size_t err_size, fg_deform_build_times *times) {
    mark t0;
    memset(&t0, 0, sizeof t0);
    if (times) mark_now(&t0);
    memset(out, 0, sizeof *out);
    size_t V = m->vertex_count, K = m->marker_count;
    if (!(c > 0) || !isfinite(c)) return fail(err, err_size, FG_EINVAL, "c must be a finite number > 0, got %g", c);
    if (!(p > 0) || !isfinite(p)) return fail(err, err_size, FG_EINVAL, "p must be a finite number > 0, got %g", p);
    if (!(radius > 0) || !isfinite(radius))
        return fail(err, err_size, FG_EINVAL, "radius must be a finite number > 0, got %g", radius);
    if (!(fade >= 0 && fade <= radius))
        return fail(err, err_size, FG_EINVAL, "fade must lie in [0, radius %g], got %g", radius, fade);
    if (!V || !m->positions || !m->indices) return fail(err, err_size, FG_EINVAL, "the mesh has no vertices");
    if (V >= UINT32_MAX || m->triangle_count >= UINT32_MAX / 3)
        return fail(err, err_size, FG_EINVAL, "the mesh is too large (%zu vertices, %zu triangles)", V,
                    m->triangle_count);
    if (K && (!m->marker_pos || !m->marker_vertex))
        return fail(err, err_size, FG_EINVAL, "the mesh has no marker binding");
    for (size_t k = 0; k < K; k++)
        if (m->marker_vertex[k] >= V)
            return fail(err, err_size, FG_EINVAL, "marker %zu is bound to vertex %u, out of range", k,
                        m->marker_vertex[k]);
    for (size_t t = 0; t < 3 * m->triangle_count; t++)
        if (m->indices[t] >= V) return fail(err, err_size, FG_EINVAL, "triangle index %u out of range", m->indices[t]);
    for (size_t i = 0; i < 2 * m->cut_edge_count; i++)
        if (m->cut_edges[i] >= V)
            return fail(err, err_size, FG_EINVAL, "cut edge %zu names vertex %u, out of range", i / 2, m->cut_edges[i]);

    graph g = {0};
    heap h = {0};
    double *dist = NULL;
    uint32_t *touched = NULL;
    size_t *seg = NULL; /* K + 1: marker k's reaches are ent[seg[k] .. seg[k+1]) */
    reach *ent = NULL;
    size_t nent = 0, cap = 0;
    LAP(CHECK);
    int rc = build_graph(m, &g);
    LAP(GRAPH);
    if (rc) goto done;
    rc = FG_ENOMEM;
    dist = malloc(V * sizeof *dist);
    touched = malloc(V * sizeof *touched);
    seg = calloc(K + 1, sizeof *seg);
    /* Room for 8 markers per vertex (the default head needs about 5);
     * grows by doubling. */
    cap = 8 * V;
    ent = malloc(cap * sizeof *ent);
    out->row = calloc(V + 1, sizeof *out->row);
    out->phi = calloc(V, sizeof *out->phi);
    if (!dist || !touched || !seg || !ent || !out->row || !out->phi) goto done;
    for (size_t v = 0; v < V; v++) dist[v] = INFINITY;

    for (size_t k = 0; k < K; k++) {
        seg[k] = nent;
        if (m->marker_lost && m->marker_lost[k]) continue;
        size_t nt = 0;
        if (reach_marker(m, &g, k, radius, dist, touched, &nt, &h)) goto done;
        if (nent + nt >= UINT32_MAX) { /* rows index entries with 32 bits */
            rc = fail(err, err_size, FG_EINVAL, "too many (vertex, marker) weights: lower the radius");
            goto done;
        }
        if (nent + nt > cap) {
            size_t nc = 2 * cap;
            while (nc < nent + nt) nc *= 2;
            reach *ne = realloc(ent, nc * sizeof *ne);
            if (!ne) goto done;
            ent = ne;
            cap = nc;
        }
        for (size_t i = 0; i < nt; i++) {
            uint32_t v = touched[i];
            ent[nent].v = v;
            ent[nent++].r = (float)dist[v];
            out->row[v + 1]++;
            /* φ falls with the nearest marker's distance, so φ(r_min) is
             * the largest φ(r) over the markers; kept from the exact r,
             * not the float one, so that a tiny φ keeps its digits. */
            float phi = (float)fade_factor(dist[v], radius, fade);
            if (phi > out->phi[v]) out->phi[v] = phi;
            dist[v] = INFINITY;
        }
    }
    seg[K] = nent;
    LAP(DISTANCES);

    /* Transpose the per-marker lists into per-vertex rows (markers stay in
     * ascending order within a row because they were visited in order);
     * row[v] serves as v's insertion cursor, then is shifted back. */
    out->col = malloc((nent + 1) * sizeof *out->col);
    out->rel = malloc((nent + 1) * sizeof *out->rel);
    out->dist = malloc((nent + 1) * sizeof *out->dist);
    out->w = malloc((nent + 1) * sizeof *out->w);
    if (!out->col || !out->rel || !out->dist || !out->w) goto done;
    for (size_t v = 0; v < V; v++) out->row[v + 1] += out->row[v];
    for (size_t k = 0; k < K; k++)
        for (size_t i = seg[k]; i < seg[k + 1]; i++) {
            uint32_t at = out->row[ent[i].v]++;
            out->col[at] = (uint32_t)k;
            out->dist[at] = ent[i].r;
        }
    for (size_t v = V; v > 0; v--) out->row[v] = out->row[v - 1];
    out->row[0] = 0;
    /* Eq. (2) divided by the row's largest W, C·exp(−r_min/p): both cancel
     * in eq. (3), and C·exp(−r/p) itself is 0 in float once r/p passes ~103
     * (~82 with C = 1e-9), subnormal with few digits from ~87, which left a
     * reached vertex with coarse weights or none at all.  Shifted, the
     * nearest marker weighs 1, and a weight loses digits only when it is
     * below 2^-126 of it (r − r_min > 87 p), where it is negligible. */
    for (size_t v = 0; v < V; v++) {
        uint32_t r0 = out->row[v], r1 = out->row[v + 1];
        float rmin = INFINITY;
        for (uint32_t i = r0; i < r1; i++) rmin = fminf(rmin, out->dist[i]);
        for (uint32_t i = r0; i < r1; i++) out->rel[i] = (float)exp(-((double)out->dist[i] - rmin) / p);
    }
    LAP(WEIGHTS);
    for (size_t v = 0; v < V; v++) {
        double sum = 0;
        for (uint32_t i = out->row[v]; i < out->row[v + 1]; i++) sum += out->rel[i];
        double f = sum > 0 ? out->phi[v] / sum : 0.0;
        for (uint32_t i = out->row[v]; i < out->row[v + 1]; i++) out->w[i] = (float)(f * out->rel[i]);
    }
    LAP(NORMALISE);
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
    free(touched);
    free(seg);
    free(ent);
    LAP(FREES);
    return rc;
}

void fg_deform_free(fg_deform_weights *w) {
    if (!w) return;
    free(w->row);
    free(w->col);
    free(w->w);
    free(w->rel);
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

/* What deform_vertex gives when every weight of the row is zero (its sums
 * stay +0): a signed zero per coordinate, from the signs of lin, times
 * scale; the same bytes without the walk over the row. */
static void deform_still(const fg_deform_weights *w, float scale, float *o) {
    const float *L = w->lin, ax = 0, ay = 0, az = 0;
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
    unsigned char *still = malloc(channels); /* no kept marker reaches the vertex */
    if (!wr || !still) {
        free(wr);
        free(still);
        return FG_ENOMEM;
    }
    for (size_t v = 0; v < V; v++) {
        size_t r0 = w->row[v], r1 = w->row[v + 1];
        for (size_t c = 0; c < channels; c++) {
            float *wc = wr + c * longest;
            double sum = 0;
            float top = -1; /* the nearest kept marker's rel; -1: none kept */
            for (size_t i = r0; i < r1; i++) {
                float keep = marker_keep[(size_t)w->col[i] * channels + c];
                wc[i - r0] = w->rel[i] * keep;
                sum += wc[i - r0];
                if (keep > 0 && w->rel[i] > top) top = w->rel[i];
            }
            if (top >= 0 && top < 0x1p-100f) {
                /* The kept markers are all much further than the row's
                 * nearest (> 69 p): their rel lost its digits or
                 * underflowed, so shift eq. (2) by their own nearest. */
                float rmin = INFINITY;
                for (size_t i = r0; i < r1; i++)
                    if (marker_keep[(size_t)w->col[i] * channels + c] > 0) rmin = fminf(rmin, w->dist[i]);
                sum = 0;
                for (size_t i = r0; i < r1; i++) {
                    float keep = marker_keep[(size_t)w->col[i] * channels + c];
                    wc[i - r0] = keep > 0 ? (float)(keep * exp(-((double)w->dist[i] - rmin) / w->p)) : 0.0f;
                    sum += wc[i - r0];
                }
            }
            double f = sum > 0 ? w->phi[v] / sum : 0.0;
            for (size_t i = r0; i < r1; i++) wc[i - r0] = (float)(f * wc[i - r0]);
            still[c] = f == 0.0;
        }
        for (size_t j = 0; j < n; j++) {
            const float *wt = w->w + r0;
            float scale = 1.0f, *o = vertex_shapes + j * 3 * V + 3 * v;
            if (region[j] >= 0 && (size_t)region[j] < channels) {
                wt = wr + (size_t)region[j] * longest;
                if (region_w) scale = region_w[v * channels + (size_t)region[j]];
                if (still[region[j]]) {
                    deform_still(w, scale, o); /* most vertices lie outside most regions */
                    continue;
                }
            }
            deform_vertex(w, r0, r1, wt, marker_shapes + j * 3 * K, scale, o);
        }
    }
    free(wr);
    free(still);
    return FG_OK;
}
