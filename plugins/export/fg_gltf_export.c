#include "fg_gltf_export.h"

#include <fg_gltf.h>
#include <fg_pose.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

size_t fg_gltf_export_target_count(const fg_motion *m) { return split_parts(m, NULL); }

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
    /* Scratch for one target: */
    uint32_t stamp;       /* the target's number (1, 2, ...)       */
    uint32_t *tri_stamp;  /* T: stamp of the target that moved it  */
    uint32_t *vert_stamp; /* V: stamp of the target that touched it */
    float *moved_face;    /* T × 3: face normal of the moved triangle */
    uint32_t *touched;    /* V: vertices of moved triangles         */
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
    for (int c = 0; c < 3; c++) out[c] = (float)(s[c] / l);
}

static void rest_normals_free(rest_normals *r) {
    free(r->face);
    free(r->sum);
    free(r->unit);
    free(r->adj_start);
    free(r->adj);
    free(r->tri_stamp);
    free(r->vert_stamp);
    free(r->moved_face);
    free(r->touched);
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
    r->moved_face = malloc((T ? 3 * T : 1) * sizeof *r->moved_face);
    r->touched = malloc(V * sizeof *r->touched);
    if (!r->face || !r->sum || !r->unit || !r->adj_start || !r->adj || !r->tri_stamp || !r->vert_stamp ||
        !r->moved_face || !r->touched) {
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

/* The normals of rest + disp minus the rest normals, at the vertices of the
 * triangles that the `moved` vertices (disp non-zero there) belong to:
 * out (V × 3, zero elsewhere and left so) gets them, and *touched lists
 * those vertices in increasing order (their count returned).  The sums run
 * over each vertex's triangles in increasing order, as a pass over all
 * triangles would add them. */
static size_t normal_deltas(rest_normals *r, const float *disp, const uint32_t *moved, size_t n_moved, float *out) {
    const uint32_t stamp = ++r->stamp;
    size_t n = 0;
    for (size_t i = 0; i < n_moved; i++)
        for (uint32_t a = r->adj_start[moved[i]]; a < r->adj_start[moved[i] + 1]; a++) {
            const uint32_t t = r->adj[a], *tri = r->idx + 3 * t;
            if (r->tri_stamp[t] == stamp) continue;
            r->tri_stamp[t] = stamp;
            float p[3][3];
            for (int k = 0; k < 3; k++)
                for (int c = 0; c < 3; c++) p[k][c] = r->pos[3 * tri[k] + c] + disp[3 * tri[k] + c];
            face_normal(p[0], p[1], p[2], r->moved_face + 3 * t);
            for (int k = 0; k < 3; k++)
                if (r->vert_stamp[tri[k]] != stamp) {
                    r->vert_stamp[tri[k]] = stamp;
                    n++;
                }
        }
    /* In increasing order: one pass over the stamps costs less than
     * sorting the thousands of vertices a target touches. */
    for (size_t v = 0, k = 0; k < n; v++)
        if (r->vert_stamp[v] == stamp) r->touched[k++] = (uint32_t)v;
    for (size_t i = 0; i < n; i++) {
        const uint32_t v = r->touched[i];
        double diff[3] = {0, 0, 0}, s[3];
        for (uint32_t a = r->adj_start[v]; a < r->adj_start[v + 1]; a++) {
            const uint32_t t = r->adj[a];
            if (r->tri_stamp[t] != stamp) continue;
            for (int c = 0; c < 3; c++) diff[c] += (double)r->moved_face[3 * t + c] - r->face[3 * t + c];
        }
        float u[3];
        for (int c = 0; c < 3; c++) s[c] = r->sum[3 * v + c] + diff[c];
        unit_of(s, u);
        for (int c = 0; c < 3; c++) out[3 * v + c] = u[c] - r->unit[3 * v + c];
    }
    return n;
}

/* One target's V × 3 values as the writer takes them: dense where a sparse
 * accessor would not pay, else the vertices that are non-zero. */
typedef struct target_field {
    float *dense;      /* V × 3, or NULL                */
    uint32_t *indices; /* count, increasing             */
    float *values;     /* count × 3                     */
    size_t count;
} target_field;

static void target_field_free(target_field *f) {
    free(f->dense);
    free(f->indices);
    free(f->values);
}

static int nonzero_at(const float *x, uint32_t v) { return x[3 * v] != 0 || x[3 * v + 1] != 0 || x[3 * v + 2] != 0; }

/* Keep `all` (V × 3): the candidates (increasing; NULL: every vertex) where
 * it is non-zero, or the whole array.  nz (V) is scratch, filled with the
 * non-zero vertices; their count is returned in *n_nonzero.  0 or FG_ENOMEM. */
static int target_field_take(const float *all, size_t V, const uint32_t *cand, size_t n_cand, uint32_t *nz,
                             size_t *n_nonzero, target_field *f) {
    size_t n = 0;
    for (size_t i = 0; i < (cand ? n_cand : V); i++) {
        uint32_t v = cand ? cand[i] : (uint32_t)i;
        if (nonzero_at(all, v)) nz[n++] = v;
    }
    *n_nonzero = n;
    if (!fg_gltf_sparse_pays(n, V)) {
        if (!(f->dense = malloc(3 * V * sizeof *f->dense))) return FG_ENOMEM;
        memcpy(f->dense, all, 3 * V * sizeof *f->dense);
        return FG_OK;
    }
    f->indices = malloc(n * sizeof *f->indices);
    f->values = malloc(3 * n * sizeof *f->values);
    if (!f->indices || !f->values) return FG_ENOMEM;
    f->count = n;
    memcpy(f->indices, nz, n * sizeof *nz);
    for (size_t k = 0; k < n; k++)
        for (int c = 0; c < 3; c++) f->values[3 * k + c] = all[3 * nz[k] + c];
    return FG_OK;
}

/* The export's targets, weights, names and normal deltas, all owned. */
typedef struct split_targets {
    size_t count, frames;
    target_field *pos; /* K: the displacements                         */
    target_field *nrm; /* K: normal of (rest + target) − rest normal   */
    float *weights;    /* F × K, each in [0, 1] */
    char **names;      /* K: "<shape name>+" / "<shape name>-" */
    /* What the scene points at: K each, into the fields above. */
    const float **targets, **normals;
    fg_gltf_sparse *sparse_targets, *sparse_normals;
} split_targets;

static void split_targets_free(split_targets *s) {
    for (size_t k = 0; s->names && k < s->count; k++) free(s->names[k]);
    for (size_t k = 0; s->pos && k < s->count; k++) target_field_free(&s->pos[k]);
    for (size_t k = 0; s->nrm && k < s->count; k++) target_field_free(&s->nrm[k]);
    free(s->names);
    free(s->pos);
    free(s->nrm);
    free(s->weights);
    free(s->targets);
    free(s->normals);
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

/* Scratch for filling parts: one target's dense displacement and normal
 * deltas (kept zero between targets), and vertex lists. */
typedef struct part_scratch {
    float *disp, *nrm;    /* V × 3 each */
    uint32_t *moved, *nz; /* V each   */
} part_scratch;

/* Fill the target of part p: displacement, weight column, normal delta. */
static int fill_part(const fg_motion *m, const split_part *p, size_t k, rest_normals *rest, part_scratch *x,
                     split_targets *s) {
    const size_t D = m->dim, J = m->shape_count, K = s->count, V = D / 3;
    const float *shape = m->shapes + p->shape * D;
    for (size_t d = 0; d < D; d++) x->disp[d] = (float)(p->scale * shape[d]);
    for (size_t f = 0; f < m->frames; f++) {
        double w = m->weights[f * J + p->shape] * (p->sign ? p->sign : 1);
        double part = w > 0 ? w / fabs(p->scale) : 0;
        s->weights[f * K + k] = (float)(part > 1 ? 1 : part);
    }
    size_t n_moved, n_nrm;
    if (target_field_take(x->disp, V, NULL, 0, x->moved, &n_moved, &s->pos[k])) return FG_ENOMEM;
    size_t n_touched = normal_deltas(rest, x->disp, x->moved, n_moved, x->nrm);
    int rc = target_field_take(x->nrm, V, rest->touched, n_touched, x->nz, &n_nrm, &s->nrm[k]);
    for (size_t i = 0; i < n_touched; i++)
        for (int c = 0; c < 3; c++) x->nrm[3 * rest->touched[i] + c] = 0;
    return rc;
}

/* What the scene reads of target k. */
static void point_scene_at(split_targets *s, size_t k) {
    const target_field *pf = &s->pos[k], *nf = &s->nrm[k];
    s->targets[k] = pf->dense;
    s->normals[k] = nf->dense;
    s->sparse_targets[k] = (fg_gltf_sparse){pf->count, pf->indices, pf->values};
    s->sparse_normals[k] = (fg_gltf_sparse){nf->count, nf->indices, nf->values};
}

static int split_targets_make(const fg_mesh *mesh, const fg_motion *m, split_targets *s) {
    memset(s, 0, sizeof *s);
    const size_t K = split_parts(m, NULL), D = m->dim, F = m->frames;
    if (K == 0) return FG_OK;
    split_part *parts = malloc(K * sizeof *parts);
    rest_normals rest;
    int have_rest = rest_normals_make(mesh, &rest) == FG_OK;
    part_scratch x = {malloc(D * sizeof *x.disp), calloc(D, sizeof *x.nrm), malloc(D / 3 * sizeof *x.moved),
                      malloc(D / 3 * sizeof *x.nz)};
    s->count = K;
    s->frames = F;
    s->pos = calloc(K, sizeof *s->pos);
    s->nrm = calloc(K, sizeof *s->nrm);
    s->weights = malloc(F * K * sizeof *s->weights);
    s->names = calloc(K, sizeof *s->names);
    s->targets = malloc(K * sizeof *s->targets);
    s->normals = malloc(K * sizeof *s->normals);
    s->sparse_targets = malloc(K * sizeof *s->sparse_targets);
    s->sparse_normals = malloc(K * sizeof *s->sparse_normals);
    int rc = FG_OK;
    if (!parts || !have_rest || !x.disp || !x.nrm || !x.moved || !x.nz || !s->pos || !s->nrm || !s->weights ||
        !s->names || !s->targets || !s->normals || !s->sparse_targets || !s->sparse_normals) {
        rc = FG_ENOMEM;
        goto done;
    }
    split_parts(m, parts);
    for (size_t k = 0; k < K; k++) {
        char name[160];
        part_name(m, &parts[k], name, sizeof name);
        if (!(s->names[k] = copy_string(name)) || fill_part(m, &parts[k], k, &rest, &x, s)) {
            rc = FG_ENOMEM;
            goto done;
        }
        point_scene_at(s, k);
    }
done:
    free(parts);
    free(x.disp);
    free(x.nrm);
    free(x.moved);
    free(x.nz);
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

int fg_gltf_export(const fg_mesh *mesh, const fg_motion *motion, const char *path, const fg_gltf_export_opts *o,
                   char *err, size_t err_size) {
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
        if ((rc = split_targets_make(mesh, motion, &t)) != FG_OK) {
            snprintf(err, err_size, "%s: out of memory", path);
            return rc;
        }
    }
    if (t.count > 0) {
        s.target_count = t.count;
        s.targets = t.targets;
        s.target_normals = t.normals;
        s.sparse_targets = t.sparse_targets;
        s.sparse_normals = t.sparse_normals;
        s.weights = t.weights;
        s.target_names = (const char *const *)t.names;
        s.frames = motion->frames;
        s.fps = motion->fps;
    }
    if (o->pose && (rc = pose_keys(&s, o->pose, motion, &pose_rot, &pose_tr, err, err_size))) goto done;
    rc = fg_gltf_write(&s, path, o->binary, err, err_size);
done:
    free(pose_rot);
    free(pose_tr);
    split_targets_free(&t);
    return rc;
}
