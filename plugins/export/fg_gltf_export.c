#include "fg_gltf_export.h"

#include <fg_gltf.h>
#include <fg_pose.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <pthread.h>
#include <string.h>

#include "fg_xxh3.h"

/* Bump when what a rig's targets are made of changes meaning. */
#define FG_GLTF_RIG_KEY 1

static int shape_is_zero(const float *s, size_t d) {
    for (size_t i = 0; i < d; i++)
        if (s[i] != 0.0f) return 0;
    return 1;
}

/* One glTF morph target: a scaled copy of one motion shape and the weight
 * column that goes with it, so that target weight ∈ [0, 1] at every frame. */
typedef struct split_part {
    size_t shape; /* motion shape index                                  */
    double scale; /* target = scale × shape; > 0 for "+", < 0 for "-"     */
    int sign;     /* +1: the positive part of the weight, -1: the negative,
                       0: the shape as it is (its weights already in [0, 1]) */
} split_part;

/* The weight range of shape j over the clip. */
static void weight_range(const fg_motion *m, size_t j, double *lo, double *hi) {
    *lo = 0, *hi = 0;
    for (size_t f = 0; f < m->frames; f++) {
        double w = m->weights[f * m->shape_count + j];
        if (w < *lo) *lo = w;
        if (w > *hi) *hi = w;
    }
}

/* The largest displacement of shape j at any vertex. */
static double shape_reach(const fg_motion *m, size_t j) {
    const float *s = m->shapes + j * m->dim;
    double most = 0;
    for (size_t i = 0; i + 2 < m->dim; i += 3) {
        const double l2 = (double)s[i] * s[i] + (double)s[i + 1] * s[i + 1] + (double)s[i + 2] * s[i + 2];
        if (l2 > most) most = l2;
    }
    return sqrt(most);
}

/* A rig's targets, the same for every line: every non-zero shape becomes
 * "<name>+" and "<name>-", scaled so that each moves its farthest vertex
 * by `reach`; weight 1 is that far. */
static size_t rig_parts(const fg_motion *m, double reach, split_part *parts) {
    size_t n = 0;
    for (size_t j = 0; m && j < m->shape_count; j++) {
        if (shape_is_zero(m->shapes + j * m->dim, m->dim)) continue;
        if (parts) {
            const double scale = reach / shape_reach(m, j);
            parts[n] = (split_part){j, scale, +1};
            parts[n + 1] = (split_part){j, -scale, -1};
        }
        n += 2;
    }
    return n;
}

/* Each non-zero shape whose weight ever leaves 0 becomes up to two targets:
 * max(w, 0) / hi on hi·shape and max(-w, 0) / |lo| on lo·shape.  Their sum
 * is w·shape at every key, and (both parts being linear in the keys) at
 * every time a LINEAR sampler interpolates too.  A shape whose weights all
 * lie in [0, 1] already (a rig's named blendshape, a blink) stays one target
 * with its own name.  Returns the count; parts NULL only counts. */
static size_t split_parts(const fg_motion *m, split_part *parts) {
    size_t n = 0;
    for (size_t j = 0; m && j < m->shape_count; j++) {
        if (shape_is_zero(m->shapes + j * m->dim, m->dim)) continue;
        double lo, hi;
        weight_range(m, j, &lo, &hi);
        if (lo >= 0 && hi > 0 && hi <= 1) {
            if (parts) parts[n] = (split_part){j, 1.0, 0};
            n++;
            continue;
        }
        if (hi > 0) {
            if (parts) parts[n] = (split_part){j, hi, +1};
            n++;
        }
        if (lo < 0) {
            if (parts) parts[n] = (split_part){j, lo, -1};
            n++;
        }
    }
    return n;
}

size_t fg_gltf_export_target_count(const fg_motion *m, int rig) {
    return rig ? rig_parts(m, 1, NULL) : split_parts(m, NULL);
}

/* The rest mesh's normals, kept to give each target its normal deltas
 * cheaply: only the triangles around the vertices a target moves change
 * their normals, found through each vertex's triangle list. */
typedef struct rest_normals {
    size_t V, T;
    const float *pos;
    const uint32_t *idx;
    float *face;               /* T × 3 unnormalised (area-weighted) face normals */
    double *sum;               /* V × 3 their sums per vertex                      */
    float *unit;               /* V × 3 the sums normalised (+z where they vanish)  */
    uint32_t *adj_start, *adj; /* triangles of vertex v, increasing:
                                  adj[adj_start[v] .. adj_start[v + 1]) */
    /* Scratch of support_make: */
    uint32_t stamp;       /* the support being built (1, 2, ...)             */
    uint32_t *tri_stamp;  /* T: stamp of the support that moved it           */
    uint32_t *vert_stamp; /* V: stamp of the support that touched it         */
    uint32_t *slot;       /* V: a touched vertex's place in its support      */
} rest_normals;

static void face_normal(const float *a, const float *b, const float *c, float n[3]) {
    float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    float v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

static void unit_of(const double s[3], float out[3]) {
    double l = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(l > 1e-20)) {
        out[0] = out[1] = 0, out[2] = 1;
        return;
    }
    const double inv = 1 / l;
    for (int c = 0; c < 3; c++) out[c] = (float)(s[c] * inv);
}

static void rest_normals_free(rest_normals *r) {
    free(r->face);
    free(r->sum);
    free(r->unit);
    free(r->adj_start);
    free(r->adj);
    free(r->tri_stamp);
    free(r->vert_stamp);
    free(r->slot);
}

/* Each vertex's triangles in increasing order (a triangle naming a vertex
 * twice is listed twice, as the per-triangle sums count it). */
static void build_adjacency(rest_normals *r) {
    for (size_t i = 0; i < 3 * r->T; i++) r->adj_start[r->idx[i] + 1]++;
    for (size_t v = 0; v < r->V; v++) r->adj_start[v + 1] += r->adj_start[v];
    memset(r->vert_stamp, 0, r->V * sizeof *r->vert_stamp); /* as fill positions */
    for (size_t i = 0; i < 3 * r->T; i++) {
        uint32_t v = r->idx[i];
        r->adj[r->adj_start[v] + r->vert_stamp[v]++] = (uint32_t)(i / 3);
    }
    memset(r->vert_stamp, 0, r->V * sizeof *r->vert_stamp);
}

static int rest_normals_make(const fg_mesh *m, rest_normals *r) {
    const size_t V = m->vertex_count, T = m->triangle_count;
    *r = (rest_normals){.V = V, .T = T, .pos = m->positions, .idx = m->indices};
    r->face = malloc((T ? 3 * T : 1) * sizeof *r->face);
    r->sum = calloc(3 * V, sizeof *r->sum);
    r->unit = malloc(3 * V * sizeof *r->unit);
    r->adj_start = calloc(V + 1, sizeof *r->adj_start);
    r->adj = malloc((T ? 3 * T : 1) * sizeof *r->adj);
    r->tri_stamp = calloc(T ? T : 1, sizeof *r->tri_stamp);
    r->vert_stamp = calloc(V, sizeof *r->vert_stamp);
    r->slot = malloc(V * sizeof *r->slot);
    if (!r->face || !r->sum || !r->unit || !r->adj_start || !r->adj || !r->tri_stamp || !r->vert_stamp || !r->slot) {
        rest_normals_free(r);
        return FG_ENOMEM;
    }
    for (size_t t = 0; t < T; t++) {
        const uint32_t *tri = r->idx + 3 * t;
        face_normal(r->pos + 3 * tri[0], r->pos + 3 * tri[1], r->pos + 3 * tri[2], r->face + 3 * t);
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++) r->sum[3 * tri[k] + c] += r->face[3 * t + c];
    }
    for (size_t v = 0; v < V; v++) unit_of(r->sum + 3 * v, r->unit + 3 * v);
    build_adjacency(r);
    return FG_OK;
}

static int nonzero(const float x[3]) { return x[0] != 0 || x[1] != 0 || x[2] != 0; }

/* What every target of shapes that move the same vertices shares (a
 * region's shapes do): those vertices, the triangles around them, the
 * vertices of those triangles (whose normals change) and the corners of
 * the moved triangles among these.  The file shares the vertex lists too.
 * Vertices that move too little to show are dropped first: moved lists
 * those kept, and the triangles are those around them. */
typedef struct support {
    uint32_t *moved, *tris, *touched; /* increasing vertex / triangle numbers */
    size_t n_moved, n_tris, n_touched;
    uint32_t *corner;  /* n_tris × 3: each moved triangle's vertices, as places
                         in touched */
    uint32_t *dropped; /* the shapes' other non-zero vertices, left out */
    size_t n_dropped;
    /* The triangles at touched place j, as places in tris, increasing:
     * around[around_start[j] .. around_start[j + 1]). */
    uint32_t *around_start, *around;
    /* The touched vertices whose normal deltas the file lists: places in
     * touched, and their vertex numbers. */
    uint32_t *kept_nrm, *nrm_indices;
    /* n_touched: the lengths of its targets' normal deltas at each touched
     * vertex, summed in target order as they are filled. */
    double *nrm_cost;
    size_t n_kept_nrm;
} support;

static void support_free(support *s) {
    free(s->moved);
    free(s->tris);
    free(s->touched);
    free(s->corner);
    free(s->around_start);
    free(s->around);
    free(s->dropped);
    free(s->kept_nrm);
    free(s->nrm_indices);
    free(s->nrm_cost);
}

/* Each touched place's triangles in increasing order (a triangle naming a
 * vertex twice is listed twice, as its corners count it). */
static int around_make(support *s) {
    s->around_start = calloc(s->n_touched + 1, sizeof *s->around_start);
    s->around = malloc((s->n_tris ? 3 * s->n_tris : 1) * sizeof *s->around);
    if (!s->around_start || !s->around) return FG_ENOMEM;
    for (size_t i = 0; i < 3 * s->n_tris; i++) s->around_start[s->corner[i] + 1]++;
    for (size_t j = 0; j < s->n_touched; j++) s->around_start[j + 1] += s->around_start[j];
    for (size_t i = 0; i < 3 * s->n_tris; i++) s->around[s->around_start[s->corner[i]]++] = (uint32_t)(i / 3);
    for (size_t j = s->n_touched; j > 0; j--) s->around_start[j] = s->around_start[j - 1]; /* back to starts */
    s->around_start[0] = 0;
    return FG_OK;
}

/* The support of a shape that moves the n vertices of moved (taken). */
static int support_make(rest_normals *r, uint32_t *moved, size_t n, support *s) {
    const uint32_t stamp = ++r->stamp;
    *s = (support){.moved = moved, .n_moved = n};
    size_t nt = 0, nv = 0;
    for (size_t i = 0; i < n; i++)
        for (uint32_t a = r->adj_start[moved[i]]; a < r->adj_start[moved[i] + 1]; a++) {
            const uint32_t t = r->adj[a];
            if (r->tri_stamp[t] == stamp) continue;
            r->tri_stamp[t] = stamp;
            nt++;
            for (int k = 0; k < 3; k++) {
                const uint32_t v = r->idx[3 * t + k];
                if (r->vert_stamp[v] != stamp) r->vert_stamp[v] = stamp, nv++;
            }
        }
    s->tris = malloc((nt ? nt : 1) * sizeof *s->tris);
    s->touched = malloc((nv ? nv : 1) * sizeof *s->touched);
    s->corner = malloc((nt ? 3 * nt : 1) * sizeof *s->corner);
    if (!s->tris || !s->touched || !s->corner) return FG_ENOMEM;
    /* In increasing order: one pass over the stamps costs less than sorting. */
    for (size_t t = 0; s->n_tris < nt; t++)
        if (r->tri_stamp[t] == stamp) s->tris[s->n_tris++] = (uint32_t)t;
    for (size_t v = 0; s->n_touched < nv; v++)
        if (r->vert_stamp[v] == stamp) r->slot[v] = (uint32_t)s->n_touched, s->touched[s->n_touched++] = (uint32_t)v;
    for (size_t i = 0; i < 3 * nt; i++) s->corner[i] = r->slot[r->idx[3 * s->tris[i / 3] + i % 3]];
    return around_make(s);
}

/* One target's values as the writer takes them: the vertices of a support
 * (moved or touched, borrowed) and a value at each. */
typedef struct target_field {
    const uint32_t *indices;
    float *values; /* count × 3 */
    size_t count;
} target_field;

/* Three doubles as values, not arrays: kept in registers, where arrays
 * went through the stack and stalled the loads that read them back. */
typedef struct dvec3 {
    double x, y, z;
} dvec3;

static dvec3 edge(const float *from, const float *to) {
    return (dvec3){(double)to[0] - from[0], (double)to[1] - from[1], (double)to[2] - from[2]};
}

static dvec3 dcross(dvec3 u, dvec3 v) {
    return (dvec3){u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}

/* The face normal of rest + s·shape is quadratic in s: with edges e1, e2
 * and their displacements f1, f2, (e1 + s·f1) × (e2 + s·f2) = n0 + s·a + s²·b,
 * a = e1 × f2 + f1 × e2, b = f1 × f2.  Summed around each touched vertex of
 * support s (lin, quad: n_touched × 3), they give the normal sums of every
 * scale of the shape, so a shape's "+" and "-" parts walk its triangles once.
 * The shape is taken as the file has it: zero at the vertices the support
 * drops (drop_stamp[v] == stamp), so the normal deltas are those of the
 * targets written.  Each triangle's a and b go to terms (n_tris × 6) first;
 * then every vertex sums its triangles' terms in increasing triangle order,
 * from 0, with no stores to a sum another triangle is adding to. */
static void shape_normal_terms(const rest_normals *r, const float *shape, const support *s, const uint32_t *drop_stamp,
                               uint32_t stamp, double *terms, double *lin, double *quad) {
    static const float still[3] = {0, 0, 0};
    for (size_t i = 0; i < s->n_tris; i++) {
        const uint32_t *tri = r->idx + 3 * s->tris[i];
        const float *p0 = r->pos + 3 * tri[0], *p1 = r->pos + 3 * tri[1], *p2 = r->pos + 3 * tri[2];
        const float *d0 = drop_stamp[tri[0]] == stamp ? still : shape + 3 * tri[0];
        const float *d1 = drop_stamp[tri[1]] == stamp ? still : shape + 3 * tri[1];
        const float *d2 = drop_stamp[tri[2]] == stamp ? still : shape + 3 * tri[2];
        const dvec3 e1 = edge(p0, p1), e2 = edge(p0, p2), f1 = edge(d0, d1), f2 = edge(d0, d2);
        const dvec3 x = dcross(e1, f2), y = dcross(f1, e2), b = dcross(f1, f2);
        double *t = terms + 6 * i;
        t[0] = x.x + y.x, t[1] = x.y + y.y, t[2] = x.z + y.z;
        t[3] = b.x, t[4] = b.y, t[5] = b.z;
    }
    for (size_t j = 0; j < s->n_touched; j++) {
        double l[3] = {0, 0, 0}, q[3] = {0, 0, 0};
        for (uint32_t k = s->around_start[j]; k < s->around_start[j + 1]; k++) {
            const double *t = terms + 6 * (size_t)s->around[k];
            l[0] += t[0], l[1] += t[1], l[2] += t[2];
            q[0] += t[3], q[1] += t[4], q[2] += t[5];
        }
        for (int c = 0; c < 3; c++) lin[3 * j + c] = l[c], quad[3 * j + c] = q[c];
    }
}

static double length3(const float *x) { return sqrt((double)x[0] * x[0] + (double)x[1] * x[1] + (double)x[2] * x[2]); }

/* The target scale × shape on support s: its displacements at the vertices
 * the support keeps (moved) and its normal deltas at every touched vertex (pruned
 * later), the normals of rest + target minus the rest normals, from the
 * shape's lin and quad terms; their lengths added to nrm_cost (n_touched).
 * sum (n_touched × 3) is scratch. */
static int target_fill(const rest_normals *r, const float *shape, double scale, const support *s, const double *lin,
                       const double *quad, double *sum, double *nrm_cost, target_field *pos, target_field *nrm) {
    pos->values = malloc((s->n_moved ? 3 * s->n_moved : 1) * sizeof *pos->values);
    nrm->values = malloc((s->n_touched ? 3 * s->n_touched : 1) * sizeof *nrm->values);
    if (!pos->values || !nrm->values) return FG_ENOMEM;
    *pos = (target_field){s->moved, pos->values, s->n_moved};
    *nrm = (target_field){s->touched, nrm->values, s->n_touched};
    for (size_t i = 0; i < s->n_moved; i++) {
        const size_t v = s->moved[i];
        for (int c = 0; c < 3; c++) pos->values[3 * i + c] = (float)(scale * shape[3 * v + c]);
    }
    /* The new sums first, then their units in a tight loop of their own. */
    const double s2 = scale * scale;
    for (size_t i = 0; i < s->n_touched; i++) {
        const double *rest = r->sum + 3 * s->touched[i];
        double *d = sum + 3 * i, size = 0;
        for (int c = 0; c < 3; c++) {
            const double t1 = scale * lin[3 * i + c], t2 = s2 * quad[3 * i + c];
            d[c] = rest[c] + t1 + t2;
            size += fabs(rest[c]) + fabs(t1) + fabs(t2);
        }
        /* Terms that cancel to rounding noise (a part collapsed to a line or
         * a point) have no direction: such a sum vanishes, as it does when
         * the moved mesh is evaluated in floats. */
        const double tiny = 1e-6 * size;
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= tiny * tiny) d[0] = d[1] = d[2] = 0;
    }
    for (size_t i = 0; i < s->n_touched; i++) {
        const double *d = sum + 3 * i;
        const double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double inv = l > 1e-20 ? 1 / l : 0; /* a vanishing sum's unit is +z */
        const float *rest_unit = r->unit + 3 * s->touched[i];
        float *out = nrm->values + 3 * i;
        out[0] = (float)(d[0] * inv) - rest_unit[0];
        out[1] = (float)(d[1] * inv) - rest_unit[1];
        out[2] = (l > 1e-20 ? (float)(d[2] * inv) : 1.0f) - rest_unit[2];
        nrm_cost[i] += length3(out);
    }
    return FG_OK;
}

/* The export's targets, weights, names and normal deltas, all owned. */
typedef struct split_targets {
    size_t count, frames;
    target_field *pos; /* K: the displacements                         */
    target_field *nrm; /* K: normal of (rest + target) − rest normal   */
    float *weights;    /* F × K, each in [0, 1] (a rig's: >= 0)        */
    int rig;           /* the targets are a rig's (rig_parts)          */
    double peak;       /* the largest weight                           */
    char **names;      /* K: "<shape name>+" / "<shape name>-" */
    support *supports; /* n_supports (at most K) */
    size_t n_supports;
    size_t *support_of_target; /* K: index into supports */
    /* What the scene points at: K each, into the fields above. */
    fg_gltf_sparse *sparse_targets, *sparse_normals;
    struct kept_rig *kept; /* a rig: all but the weights are kept_rig's */
} split_targets;

static void rig_give(struct kept_rig *k);

static void split_targets_free(split_targets *s) {
    if (s->kept) {
        free(s->weights);
        rig_give(s->kept);
        memset(s, 0, sizeof *s);
        return;
    }
    for (size_t k = 0; s->names && k < s->count; k++) free(s->names[k]);
    for (size_t k = 0; s->pos && k < s->count; k++) free(s->pos[k].values);
    for (size_t k = 0; s->nrm && k < s->count; k++) free(s->nrm[k].values);
    for (size_t k = 0; k < s->n_supports; k++) support_free(&s->supports[k]);
    free(s->names);
    free(s->pos);
    free(s->nrm);
    free(s->weights);
    free(s->supports);
    free(s->support_of_target);
    free(s->sparse_targets);
    free(s->sparse_normals);
    memset(s, 0, sizeof *s);
}

static char *copy_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *c = malloc(n);
    return c ? memcpy(c, s, n) : NULL;
}

static void part_name(const fg_motion *m, const split_part *p, char *buf, size_t size) {
    const char *base = m->shape_names && m->shape_names[p->shape] ? m->shape_names[p->shape] : NULL;
    const char *suffix = p->sign > 0 ? "+" : p->sign < 0 ? "-" : "";
    if (base) snprintf(buf, size, "%s%s", base, suffix);
    else snprintf(buf, size, "shape%zu%s", p->shape, suffix);
}

/* The support of `shape`: one begun before for the same vertices, or a new
 * one with only its moved vertices (support_make follows the dropping).
 * moved (V) is scratch.  Its index; -1: out of memory. */
static long support_of(const float *shape, size_t V, uint32_t *moved, split_targets *s) {
    size_t n = 0;
    for (size_t v = 0; v < V; v++)
        if (nonzero(shape + 3 * v)) moved[n++] = (uint32_t)v;
    for (size_t k = s->n_supports; k-- > 0;)
        if (s->supports[k].n_moved == n && memcmp(s->supports[k].moved, moved, n * sizeof *moved) == 0) return (long)k;
    uint32_t *own = malloc((n ? n : 1) * sizeof *own);
    if (!own) return -1;
    memcpy(own, moved, n * sizeof *own);
    s->supports[s->n_supports++] = (support){.moved = own, .n_moved = n};
    return (long)(s->n_supports - 1);
}

/* ---- dropping what moves too little ------------------------------------
 * Every target weight lies in [0, 1], so a vertex's error at any time is at
 * most the sum, over all targets, of the lengths of the displacements the
 * file leaves out at it.  That sum is kept under FG_GLTF_DROP_POSITION of
 * the mesh's size at every vertex, and the sum of the normal deltas left
 * out under FG_GLTF_DROP_NORMAL: a support drops a vertex for all its
 * targets at once (they keep sharing one index list) while the vertex's
 * budget lasts, cheapest first in vertex order. */

/* The rest mesh's size: its bounding box's longest side. */
static double mesh_size(const fg_mesh *m) {
    double size = 0;
    for (int c = 0; c < 3; c++) {
        float lo = m->positions[c], hi = lo;
        for (size_t v = 1; v < m->vertex_count; v++) {
            const float x = m->positions[3 * v + c];
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
        if ((double)hi - lo > size) size = (double)hi - lo;
    }
    return size;
}

/* Of the n places with costs cost[i] at vertices vert[i], those that do not
 * fit in what is left of their vertex's budget (used[v] of `budget`) into
 * keep, in order; the others' costs are charged.  Returns how many kept. */
static size_t keep_or_drop(const double *cost, const uint32_t *vert, size_t n, double *used, double budget,
                           uint32_t *keep) {
    size_t kept = 0;
    for (size_t i = 0; i < n; i++) {
        const uint32_t v = vert[i];
        if (used[v] + cost[i] <= budget) used[v] += cost[i];
        else keep[kept++] = (uint32_t)i;
    }
    return kept;
}

/* Support `si` keeps the moved vertices that do not fit in their budget
 * and drops the others: the cost of dropping one is the sum of its
 * displacements' lengths over the support's parts (|scale| × the shape's).
 * Then its triangles, around the kept vertices.  keep and len (n_moved
 * each) are scratch: a shape's two parts are neighbours and share its
 * lengths. */
static int prune_positions(const fg_motion *m, const split_part *parts, size_t K, split_targets *s, size_t si,
                           rest_normals *r, double *used, double budget, double *cost, double *len, uint32_t *keep) {
    support *sup = &s->supports[si];
    memset(cost, 0, sup->n_moved * sizeof *cost);
    size_t measured = (size_t)-1; /* the shape len holds */
    for (size_t k = 0; k < K; k++) {
        if (s->support_of_target[k] != si) continue;
        if (parts[k].shape != measured) {
            const float *shape = m->shapes + parts[k].shape * m->dim;
            for (size_t i = 0; i < sup->n_moved; i++) len[i] = length3(shape + 3 * (size_t)sup->moved[i]);
            measured = parts[k].shape;
        }
        const double scale = fabs(parts[k].scale);
        for (size_t i = 0; i < sup->n_moved; i++) cost[i] += scale * len[i];
    }
    const size_t n = sup->n_moved, kept = keep_or_drop(cost, sup->moved, n, used, budget, keep);
    uint32_t *moved = sup->moved, *kept_v = malloc((kept ? kept : 1) * sizeof *kept_v);
    sup->dropped = malloc((n - kept ? n - kept : 1) * sizeof *sup->dropped);
    if (!kept_v || !sup->dropped) {
        free(kept_v);
        return FG_ENOMEM;
    }
    sup->n_dropped = 0;
    for (size_t i = 0, k = 0; i < n; i++) {
        if (k < kept && keep[k] == i) kept_v[k++] = moved[i];
        else sup->dropped[sup->n_dropped++] = moved[i];
    }
    uint32_t *dropped = sup->dropped;
    const size_t n_dropped = sup->n_dropped;
    free(moved);
    int rc = support_make(r, kept_v, kept, sup); /* takes kept_v */
    sup->dropped = dropped, sup->n_dropped = n_dropped;
    return rc;
}

/* The same for the normal deltas of support `si`'s targets, already
 * filled at every touched vertex with their costs: they shrink to the kept
 * ones. */
static int prune_normals(size_t K, split_targets *s, size_t si, double *used, double budget) {
    support *sup = &s->supports[si];
    const double *cost = sup->nrm_cost;
    sup->kept_nrm = malloc((sup->n_touched ? sup->n_touched : 1) * sizeof *sup->kept_nrm);
    sup->nrm_indices = malloc((sup->n_touched ? sup->n_touched : 1) * sizeof *sup->nrm_indices);
    if (!sup->kept_nrm || !sup->nrm_indices || !cost) return FG_ENOMEM; /* every support has a target */
    const size_t n = sup->n_kept_nrm = keep_or_drop(cost, sup->touched, sup->n_touched, used, budget, sup->kept_nrm);
    for (size_t i = 0; i < n; i++) sup->nrm_indices[i] = sup->touched[sup->kept_nrm[i]];
    for (size_t k = 0; k < K; k++) {
        if (s->support_of_target[k] != si) continue;
        float *val = s->nrm[k].values; /* compacted in place: kept places increase */
        for (size_t i = 0; i < n; i++) memmove(val + 3 * i, val + 3 * (size_t)sup->kept_nrm[i], 3 * sizeof *val);
        s->nrm[k] = (target_field){sup->nrm_indices, val, n};
    }
    return FG_OK;
}

/* Scratch for filling parts. */
typedef struct part_scratch {
    uint32_t *moved;          /* V */
    uint32_t *drop_stamp;     /* V: the stamp of the last shape whose support dropped it */
    uint32_t stamp;           /* the last shape's                                        */
    double *lin, *quad, *sum; /* room × 3 each, in one block: the last shape's
                                 normal terms and one target's sums, by
                                 touched vertex */
    size_t room;
    double *terms; /* tri_room × 6: the last shape's terms by triangle */
    size_t tri_room;
    size_t shape;           /* the shape of the last part */
    const support *support; /* its support, or NULL       */
} part_scratch;

/* Room in x for the n touched vertices and nt triangles of a support:
 * sized to the largest support so far, not to the mesh, the terms stay few
 * pages. */
static int scratch_fit(part_scratch *x, size_t n, size_t nt) {
    if (!x->terms || nt > x->tri_room) {
        free(x->terms);
        x->tri_room = nt ? nt : 1;
        if (!(x->terms = malloc(6 * x->tri_room * sizeof *x->terms))) return FG_ENOMEM;
    }
    if (x->lin && n <= x->room) return FG_OK;
    free(x->lin);
    x->room = n ? n : 1;
    if (!(x->lin = malloc(9 * x->room * sizeof *x->lin))) return FG_ENOMEM;
    x->quad = x->lin + 3 * x->room, x->sum = x->quad + 3 * x->room;
    return FG_OK;
}

static void scratch_free(part_scratch *x) {
    free(x->moved);
    free(x->drop_stamp);
    free(x->lin); /* quad and sum with it */
    free(x->terms);
}

/* Mark the vertices that support s drops with a new stamp. */
static void mark_dropped(part_scratch *x, const support *s) {
    const uint32_t stamp = ++x->stamp;
    for (size_t i = 0; i < s->n_dropped; i++) x->drop_stamp[s->dropped[i]] = stamp;
}

/* The weight column of part p, target k. */
static void fill_weights(const fg_motion *m, const split_part *p, size_t k, split_targets *s) {
    const size_t J = m->shape_count, K = s->count;
    for (size_t f = 0; f < m->frames; f++) {
        double w = m->weights[f * J + p->shape] * (p->sign ? p->sign : 1);
        double part = w > 0 ? w / fabs(p->scale) : 0;
        if (part > 1 && !s->rig) part = 1; /* rounding: the scale is the clip's peak */
        if (part > s->peak) s->peak = part;
        s->weights[f * K + k] = (float)part;
    }
}

/* Fill the target of part p: displacement, weight column, normal delta. */
static int fill_part(const fg_motion *m, const split_part *p, size_t k, rest_normals *rest, part_scratch *x,
                     split_targets *s) {
    const size_t D = m->dim;
    const float *shape = m->shapes + p->shape * D;
    fill_weights(m, p, k, s);
    if (!x->support || x->shape != p->shape) { /* a shape's two parts are neighbours */
        x->support = &s->supports[s->support_of_target[k]];
        if (scratch_fit(x, x->support->n_touched, x->support->n_tris)) return FG_ENOMEM;
        x->shape = p->shape;
        mark_dropped(x, x->support);
        shape_normal_terms(rest, shape, x->support, x->drop_stamp, x->stamp, x->terms, x->lin, x->quad);
    }
    support *sup = &s->supports[s->support_of_target[k]];
    if (!sup->nrm_cost && !(sup->nrm_cost = calloc(sup->n_touched ? sup->n_touched : 1, sizeof *sup->nrm_cost)))
        return FG_ENOMEM;
    return target_fill(rest, shape, p->scale, x->support, x->lin, x->quad, x->sum, sup->nrm_cost, &s->pos[k],
                       &s->nrm[k]);
}

/* What the scene reads of target k: as given, the zeros kept for sharing. */
static void point_scene_at(split_targets *s, size_t k) {
    const target_field *pf = &s->pos[k], *nf = &s->nrm[k];
    s->sparse_targets[k] = (fg_gltf_sparse){pf->count, pf->indices, pf->values, 1};
    s->sparse_normals[k] = (fg_gltf_sparse){nf->count, nf->indices, nf->values, 1};
}

/* Each part's support, then what each support drops of the positions, the
 * targets, and what each drops of the normal deltas. */
static int fill_targets(const fg_mesh *mesh, const fg_motion *m, const split_part *parts, rest_normals *rest,
                        part_scratch *x, split_targets *s) {
    const size_t K = s->count, V = m->dim / 3;
    for (size_t k = 0; k < K; k++) {
        if (k && parts[k].shape == parts[k - 1].shape) {
            s->support_of_target[k] = s->support_of_target[k - 1];
            continue;
        }
        const long si = support_of(m->shapes + parts[k].shape * m->dim, V, x->moved, s);
        if (si < 0) return FG_ENOMEM;
        s->support_of_target[k] = (size_t)si;
    }
    /* The costs of a support's moved or touched vertices, and the lengths of
     * its shapes' displacements: at most V each. */
    double *used = calloc(V, sizeof *used), *cost = malloc(2 * V * sizeof *cost), *len = cost ? cost + V : NULL;
    int rc = used && cost ? FG_OK : FG_ENOMEM;
    const double size = mesh_size(mesh);
    for (size_t i = 0; rc == FG_OK && i < s->n_supports; i++)
        rc = prune_positions(m, parts, K, s, i, rest, used, FG_GLTF_DROP_POSITION * size, cost, len, x->moved);
    for (size_t k = 0; rc == FG_OK && k < K; k++) {
        char name[160];
        part_name(m, &parts[k], name, sizeof name);
        if (!(s->names[k] = copy_string(name))) rc = FG_ENOMEM;
        else rc = fill_part(m, &parts[k], k, rest, x, s);
    }
    if (rc == FG_OK) memset(used, 0, V * sizeof *used);
    for (size_t i = 0; rc == FG_OK && i < s->n_supports; i++) rc = prune_normals(K, s, i, used, FG_GLTF_DROP_NORMAL);
    for (size_t k = 0; rc == FG_OK && k < K; k++) point_scene_at(s, k);
    free(used);
    free(cost);
    return rc;
}

/* ---- a rig kept for the next line -------------------------------------
 * A rig's targets are made from the mesh and the shapes alone, so the lines
 * of a batch that animate the same head make them once per process: the
 * last rig is kept, known by a hash of all it was made from, and lent to
 * each line (users counts the borrowers; the one replaced is freed by its
 * last). */
typedef struct kept_rig {
    uint64_t key;
    split_part *parts; /* t.count */
    split_targets t;   /* its weights NULL */
    int users;
    fg_gltf_rig_memo *memo; /* the rig's part of the .gltf, or NULL */
} kept_rig;

static kept_rig *kept;
static pthread_mutex_t kept_lock = PTHREAD_MUTEX_INITIALIZER;

static void kept_rig_free(kept_rig *k) {
    fg_gltf_rig_memo_free(k->memo);
    split_targets_free(&k->t);
    free(k->parts);
    free(k);
}

static void rig_give(kept_rig *k) {
    pthread_mutex_lock(&kept_lock);
    const int last = --k->users == 0 && k != kept;
    pthread_mutex_unlock(&kept_lock);
    if (last) kept_rig_free(k);
}

/* Everything a rig's targets depend on: the rest mesh's positions and
 * triangles, the shapes and their names, and the reach. */
static uint64_t rig_key(const fg_mesh *mesh, const fg_motion *m) {
    fg_xxh3_state st;
    fg_xxh3_64_reset(&st);
    const uint64_t dims[5] = {mesh->vertex_count, mesh->triangle_count, m->shape_count, m->dim, FG_GLTF_RIG_KEY};
    fg_xxh3_64_update(&st, dims, sizeof dims);
    fg_xxh3_64_update(&st, mesh->positions, 3 * mesh->vertex_count * sizeof *mesh->positions);
    fg_xxh3_64_update(&st, mesh->indices, 3 * mesh->triangle_count * sizeof *mesh->indices);
    fg_xxh3_64_update(&st, m->shapes, m->shape_count * m->dim * sizeof *m->shapes);
    for (size_t j = 0; m->shape_names && j < m->shape_count; j++) {
        const char *n = m->shape_names[j] ? m->shape_names[j] : "";
        fg_xxh3_64_update(&st, n, strlen(n) + 1);
    }
    const double reach = FG_GLTF_RIG_REACH;
    fg_xxh3_64_update(&st, &reach, sizeof reach);
    return fg_xxh3_64_digest(&st);
}

/* s as the kept rig k's targets with the line's own weights (k lent). */
static int lend_rig(kept_rig *k, const fg_motion *m, split_targets *s) {
    *s = k->t;
    s->kept = k;
    s->frames = m->frames;
    s->peak = 0;
    const size_t n = m->frames * s->count;
    s->weights = malloc((n ? n : 1) * sizeof *s->weights);
    if (!s->weights) {
        split_targets_free(s);
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < s->count; i++) fill_weights(m, &k->parts[i], i, s);
    return FG_OK;
}

/* The kept rig of this key, lent to s: 1; or 0 when there is none. */
static int take_kept_rig(uint64_t key, const fg_motion *m, split_targets *s, int *rc) {
    pthread_mutex_lock(&kept_lock);
    kept_rig *k = kept && kept->key == key ? kept : NULL;
    if (k) k->users++;
    pthread_mutex_unlock(&kept_lock);
    if (k) *rc = lend_rig(k, m, s);
    return k != NULL;
}

/* Keep the rig just made (s, its parts) for the next lines, s now lent
 * it.  Out of memory, nothing is kept and s stays as it is. */
static void keep_rig(uint64_t key, split_part *parts, split_targets *s) {
    kept_rig *k = malloc(sizeof *k);
    if (!k) return;
    *k = (kept_rig){key, parts, *s, 1, fg_gltf_rig_memo_new()};
    k->t.weights = NULL;
    pthread_mutex_lock(&kept_lock);
    kept_rig *old = kept && kept->users == 0 ? kept : NULL;
    kept = k;
    pthread_mutex_unlock(&kept_lock);
    if (old) kept_rig_free(old);
    float *weights = s->weights;
    const double peak = s->peak;
    *s = k->t;
    s->weights = weights;
    s->peak = peak;
    s->kept = k;
}

void fg_gltf_export_forget_rig(void) {
    pthread_mutex_lock(&kept_lock);
    kept_rig *old = kept && kept->users == 0 ? kept : NULL;
    kept = NULL;
    pthread_mutex_unlock(&kept_lock);
    if (old) kept_rig_free(old);
}

static int split_targets_make(const fg_mesh *mesh, const fg_motion *m, int rig, split_targets *s) {
    memset(s, 0, sizeof *s);
    s->rig = rig;
    const uint64_t key = rig ? rig_key(mesh, m) : 0;
    int rc = FG_OK;
    if (rig && take_kept_rig(key, m, s, &rc)) return rc;
    split_part *parts = malloc((2 * m->shape_count + 1) * sizeof *parts); /* at most two per shape */
    if (!parts) return FG_ENOMEM;
    const size_t K = rig ? rig_parts(m, FG_GLTF_RIG_REACH * mesh_size(mesh), parts) : split_parts(m, parts),
                 F = m->frames, V = m->dim / 3;
    if (K == 0) {
        free(parts);
        return FG_OK;
    }
    rest_normals rest;
    int have_rest = rest_normals_make(mesh, &rest) == FG_OK;
    part_scratch x = {.moved = malloc(V * sizeof *x.moved), .drop_stamp = calloc(V, sizeof *x.drop_stamp)};
    s->count = K;
    s->frames = F;
    s->pos = calloc(K, sizeof *s->pos);
    s->nrm = calloc(K, sizeof *s->nrm);
    s->weights = malloc(F * K * sizeof *s->weights);
    s->names = calloc(K, sizeof *s->names);
    s->supports = calloc(K, sizeof *s->supports);
    s->support_of_target = malloc(K * sizeof *s->support_of_target);
    s->sparse_targets = malloc(K * sizeof *s->sparse_targets);
    s->sparse_normals = malloc(K * sizeof *s->sparse_normals);
    rc = FG_ENOMEM;
    if (have_rest && x.moved && x.drop_stamp && s->pos && s->nrm && s->weights && s->names && s->supports &&
        s->support_of_target && s->sparse_targets && s->sparse_normals)
        rc = fill_targets(mesh, m, parts, &rest, &x, s);
    if (rc == FG_OK && rig) keep_rig(key, parts, s);
    if (!s->kept) free(parts);
    scratch_free(&x);
    if (have_rest) rest_normals_free(&rest);
    if (rc != FG_OK) split_targets_free(s);
    return rc;
}

static int check_motion(const fg_motion *motion, size_t V, char *err, size_t err_size) {
    if (motion->space != FG_SPACE_VERTICES) {
        snprintf(err, err_size,
                 "input 'motion' is in marker space; connect a vertex-space "
                 "motion (the output of fg.face.deformer)");
        return FG_EINVAL;
    }
    if (motion->dim != 3 * V) {
        snprintf(err, err_size,
                 "input 'motion' has dimension %zu but the mesh has %zu vertices "
                 "(expected %zu)",
                 motion->dim, V, 3 * V);
        return FG_EINVAL;
    }
    if (motion->frames == 0) {
        snprintf(err, err_size, "input 'motion' has no frames (zero-length clip)");
        return FG_EINVAL;
    }
    for (size_t i = 0; i < motion->frames * motion->shape_count; i++)
        if (!isfinite(motion->weights[i])) {
            snprintf(err, err_size, "input 'motion': weights[%zu] is not finite", i);
            return FG_EINVAL;
        }
    return FG_OK;
}

/* The pose track as node keys at the scene's frames (the motion's, or the
 * pose's own without a motion), sampled at each frame's time so a motion
 * resampled to another rate keeps its pose: x' = R x + t on model units
 * becomes, under the node's uniform scale s, rotation R and translation s·t.
 * The pose's rate was checked against the motion's before resampling. */
static int pose_keys(fg_gltf_scene *s, const fg_track *pose, const fg_motion *motion, float **rot, float **tr,
                     char *err, size_t err_size) {
    fg_pose_channels ch;
    if (fg_pose_check(pose, 0, &ch, err, err_size)) return FG_EINVAL;
    size_t F = motion ? motion->frames : pose->frames;
    double fps = motion ? motion->fps : pose->fps;
    *rot = malloc(F * 4 * sizeof **rot);
    *tr = malloc(F * 3 * sizeof **tr);
    if (!*rot || !*tr) {
        snprintf(err, err_size, "out of memory");
        return FG_ENOMEM;
    }
    for (size_t f = 0; f < F; f++) {
        float t[3];
        fg_pose_sample(pose, &ch, (double)f / fps, *rot + 4 * f, t);
        for (int k = 0; k < 3; k++) (*tr)[3 * f + k] = (float)(t[k] * s->node_scale);
    }
    if (!s->frames) { /* no targets: the pose alone is the animation */
        s->frames = F;
        s->fps = fps;
    }
    s->pose_rotation = *rot;
    s->pose_translation = *tr;
    return FG_OK;
}

/* Write the export to sink (when not NULL), fd (when >= 0) or else to
 * path; messages name path. */
static int export_to(const fg_mesh *mesh, const fg_motion *motion, fg_gltf_sink_fn sink, void *sink_user, int fd,
                     const char *path, const fg_gltf_export_opts *o, char *err, size_t err_size) {
    const size_t V = mesh->vertex_count;
    int rc = motion ? check_motion(motion, V, err, err_size) : FG_OK;
    if (rc != FG_OK) return rc;
    fg_gltf_scene s = {0};
    s.name = mesh->name;
    s.vertex_count = V;
    s.positions = mesh->positions;
    s.normals = mesh->normals;
    s.uvs = mesh->uvs;
    s.colors = mesh->colors;
    s.triangle_count = mesh->triangle_count;
    s.indices = mesh->indices;
    s.node_scale = o->metres && mesh->mesh_scale > 0 ? 0.001 / mesh->mesh_scale : 1.0;

    split_targets t = {0};
    float *pose_rot = NULL, *pose_tr = NULL;
    if (motion && mesh->indices && mesh->positions) {
        for (size_t i = 0; i < 3 * mesh->triangle_count; i++)
            if (mesh->indices[i] >= V) {
                snprintf(err, err_size, "%s: triangle %zu uses vertex %u of %zu", path, i / 3, mesh->indices[i], V);
                return FG_EINVAL;
            }
        if ((rc = split_targets_make(mesh, motion, o->rig != NULL, &t)) != FG_OK) {
            snprintf(err, err_size, "%s: out of memory", path);
            return rc;
        }
    }
    /* A kept rig's lines share its part of the file: made once, for the
     * first of them. */
    if (o->rig && t.kept) s.rig_memo = t.kept->memo;
    if (t.count > 0) {
        s.target_count = t.count;
        s.sparse_targets = t.sparse_targets;
        s.sparse_normals = t.sparse_normals;
        s.weights = t.weights;
        s.target_names = (const char *const *)t.names;
        s.frames = motion->frames;
        s.fps = motion->fps;
    }
    if (o->pose && (rc = pose_keys(&s, o->pose, motion, &pose_rot, &pose_tr, err, err_size))) goto done;
    if (sink) rc = fg_gltf_write_to(&s, o->binary, o->rig, o->rig_user, sink, sink_user, path, err, err_size);
    else if (o->rig && fd < 0)
        snprintf(err, err_size, "%s: a rig is written through a descriptor", path), rc = FG_EINVAL;
    else if (o->rig) rc = fg_gltf_write_rigged_fd(&s, fd, o->rig, o->rig_user, path, err, err_size);
    else
        rc = fd >= 0 ? fg_gltf_write_fd(&s, fd, o->binary, path, err, err_size)
                     : fg_gltf_write(&s, path, o->binary, err, err_size);
    if (o->peak) *o->peak = t.peak;
done:
    free(pose_rot);
    free(pose_tr);
    split_targets_free(&t);
    return rc;
}

int fg_gltf_export(const fg_mesh *mesh, const fg_motion *motion, const char *path, const fg_gltf_export_opts *o,
                   char *err, size_t err_size) {
    return export_to(mesh, motion, NULL, NULL, -1, path, o, err, err_size);
}

int fg_gltf_export_fd(const fg_mesh *mesh, const fg_motion *motion, int fd, const char *path,
                      const fg_gltf_export_opts *o, char *err, size_t err_size) {
    return export_to(mesh, motion, NULL, NULL, fd, path, o, err, err_size);
}

int fg_gltf_export_to(const fg_mesh *mesh, const fg_motion *motion, fg_gltf_sink_fn sink, void *sink_user,
                      const char *path, const fg_gltf_export_opts *o, char *err, size_t err_size) {
    return export_to(mesh, motion, sink, sink_user, -1, path, o, err, err_size);
}
