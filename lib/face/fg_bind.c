#include "fg_bind.h"

#include "fg_capture_layout.h"
#include "fg_facecoords.h"
#include "fg_intervals.h"
#include "fg_linalg.h"

#include <cjson/cJSON.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const fg_feature_names[FG_FP_COUNT] = {
    "right_eye_outer",   "right_eye_inner", "left_eye_inner",  "left_eye_outer", "nose_tip", "right_mouth_corner",
    "left_mouth_corner", "upper_lip_inner", "lower_lip_inner", "chin",           "forehead"};

#define MAX_EYELIDS 4
/* An inner lip or eyelid contour has tens of vertices; a longer one is not
 * a contour (and would only cost time). */
#define MAX_CONTOUR 4096
/* Contour membership flags of a vertex: two bits (any, interior) per
 * contour, upper lip, lower lip, then the eyelid pairs. */
#define C_UPPER_LIP 0
#define C_LOWER_LIP 1
#define C_LID_UPPER(l) (2 + 2 * (l))
#define C_LID_LOWER(l) (3 + 2 * (l))
#define IN_ANY(c) (1u << (2 * (c)))
#define IN_INTERIOR(c) (2u << (2 * (c)))

typedef struct contour {
    uint32_t *v;
    size_t n;
} contour;

typedef struct binding {
    uint32_t feature[FG_FP_COUNT];
    contour upper_lip, lower_lip;
    contour lid_upper[MAX_EYELIDS], lid_lower[MAX_EYELIDS];
    size_t lid_count;
} binding;

typedef struct by_x {
    float x;
    uint32_t v;
} by_x;

typedef struct ctx {
    const fg_bind_input *in;
    const char *file;
    const char *text;
    char *err;
    size_t err_size;
    double tolerance;
    by_x *sorted; /* the vertices by x, built for the first position given */
} ctx;

static int fail(ctx *c, const char *where, const char *fmt, ...) {
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (c->err && c->err_size) {
        if (where && *where) snprintf(c->err, c->err_size, "%s: %s: %s", c->file, where, msg);
        else snprintf(c->err, c->err_size, "%s: %s", c->file, msg);
    }
    return FG_EINVAL;
}

static double dist2(const float *q, const double p[3]) {
    return (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
}

static int cmp_by_x(const void *pa, const void *pb) {
    const by_x *a = pa, *b = pb;
    return a->x < b->x ? -1 : a->x > b->x ? 1 : (a->v > b->v) - (a->v < b->v);
}

static int sort_by_x(ctx *c) {
    size_t V = c->in->vertex_count;
    c->sorted = malloc((V ? V : 1) * sizeof *c->sorted);
    if (!c->sorted) return -1;
    for (size_t v = 0; v < V; v++) c->sorted[v] = (by_x){c->in->positions[3 * v], (uint32_t)v};
    qsort(c->sorted, V, sizeof *c->sorted, cmp_by_x);
    return 0;
}

/* The nearest vertex to p (lowest index on ties) among those within the
 * tolerance: only the slab |x - p.x| <= tolerance can hold one, so a
 * binary search and a scan of the slab replace a pass over every vertex. */
static int nearest_in_slab(const ctx *c, const double p[3], double *best, size_t *bi) {
    size_t V = c->in->vertex_count, a = 0, b = V;
    double tol = c->tolerance, x0 = p[0] - tol * (1 + 1e-9);
    while (a < b) {
        size_t mid = a + (b - a) / 2;
        if (c->sorted[mid].x < x0) a = mid + 1;
        else b = mid;
    }
    *best = DBL_MAX;
    for (size_t i = a; i < V && c->sorted[i].x <= p[0] + tol * (1 + 1e-9); i++) {
        uint32_t v = c->sorted[i].v;
        double d = dist2(c->in->positions + 3 * (size_t)v, p);
        if (d < *best || (d == *best && v < *bi)) {
            *best = d;
            *bi = v;
        }
    }
    return *best <= DBL_MAX / 2 && sqrt(*best) <= tol;
}

/* A vertex given by index or by position (nearest vertex within tolerance). */
static int parse_vertex(ctx *c, const cJSON *j, const char *where, uint32_t *out) {
    size_t V = c->in->vertex_count;
    if (cJSON_IsNumber(j)) {
        double d = j->valuedouble;
        if (!isfinite(d) || d != floor(d)) return fail(c, where, "vertex index must be an integer, got %g", d);
        if (d < 0 || d >= (double)V)
            return fail(c, where, "vertex index %.0f out of range (the mesh has %zu vertices)", d, V);
        *out = (uint32_t)d;
        return FG_OK;
    }
    if (cJSON_IsArray(j) && cJSON_GetArraySize(j) == 3) {
        double p[3];
        for (int i = 0; i < 3; i++) {
            const cJSON *e = cJSON_GetArrayItem(j, i);
            if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
                return fail(c, where, "position must be three finite numbers [x, y, z]");
            p[i] = e->valuedouble;
        }
        if (!c->sorted && sort_by_x(c)) return fail(c, where, "out of memory");
        double best = DBL_MAX;
        size_t bi = 0;
        if (nearest_in_slab(c, p, &best, &bi)) {
            *out = (uint32_t)bi;
            return FG_OK;
        }
        best = DBL_MAX;
        for (size_t v = 0; v < V; v++) { /* only to name the nearest in the message */
            double d = dist2(c->in->positions + 3 * v, p);
            if (d < best) {
                best = d;
                bi = v;
            }
        }
        return fail(c, where, "no vertex within %g of [%g, %g, %g] (nearest is vertex %zu at distance %g)",
                    c->tolerance, p[0], p[1], p[2], bi, sqrt(best));
    }
    return fail(c, where, "expected a vertex index or a position [x, y, z]");
}

static int parse_contour(ctx *c, const cJSON *j, const char *where, contour *out) {
    if (!cJSON_IsArray(j)) return fail(c, where, "expected an array of vertices, corner to corner");
    int n = cJSON_GetArraySize(j);
    if (n < 3) return fail(c, where, "a contour needs at least 3 vertices (corner, middle, corner), got %d", n);
    if (n > MAX_CONTOUR) return fail(c, where, "%d vertices: a contour has at most %d", n, MAX_CONTOUR);
    out->v = calloc((size_t)n, sizeof *out->v);
    if (!out->v) return fail(c, where, "out of memory");
    out->n = (size_t)n;
    char sub[160];
    int i = 0;
    for (const cJSON *e = j->child; e; e = e->next, i++) { /* not GetArrayItem: a walk from the head each time */
        snprintf(sub, sizeof sub, "%s[%d]", where, i);
        int rc = parse_vertex(c, e, sub, &out->v[i]);
        if (rc) return rc;
    }
    return FG_OK;
}

static void binding_free(binding *b) {
    free(b->upper_lip.v);
    free(b->lower_lip.v);
    for (size_t i = 0; i < MAX_EYELIDS; i++) {
        free(b->lid_upper[i].v);
        free(b->lid_lower[i].v);
    }
}

static void line_col(const char *text, const char *at, int *line, int *col) {
    *line = 1;
    *col = 1;
    for (const char *p = text; p < at && *p; p++) {
        if (*p == '\n') {
            (*line)++;
            *col = 1;
        } else (*col)++;
    }
}

static int parse_binding(ctx *c, binding *b) {
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithOpts(c->text, &end, 1);
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        int line = 1, col = 1;
        if (at) line_col(c->text, at, &line, &col);
        if (c->err && c->err_size) snprintf(c->err, c->err_size, "%s:%d:%d: malformed JSON", c->file, line, col);
        return FG_EINVAL;
    }
    int rc = FG_OK;
    char sub[160];
    if (!cJSON_IsObject(root)) {
        rc = fail(c, "", "a binding file is a JSON object");
        goto done;
    }
    for (const cJSON *k = root->child; k; k = k->next) {
        static const char *const known[] = {"fg_binding",      "mesh",    "features",        "upper_inner_lip",
                                            "lower_inner_lip", "eyelids", "match_tolerance", NULL};
        int ok = 0;
        for (int i = 0; known[i]; i++) ok |= strcmp(k->string, known[i]) == 0;
        if (!ok) {
            rc = fail(c, k->string,
                      "unknown key (expected fg_binding, mesh, features, upper_inner_lip, lower_inner_lip, eyelids, "
                      "match_tolerance)");
            goto done;
        }
    }
    const cJSON *ver = cJSON_GetObjectItemCaseSensitive(root, "fg_binding");
    if (!ver) {
        rc = fail(c, "fg_binding", "missing format version (\"fg_binding\": 1)");
        goto done;
    }
    if (!cJSON_IsNumber(ver) || ver->valuedouble != 1) {
        rc = fail(c, "fg_binding", "unsupported version (expected 1)");
        goto done;
    }
    const cJSON *tol = cJSON_GetObjectItemCaseSensitive(root, "match_tolerance");
    if (tol) {
        if (!cJSON_IsNumber(tol) || !isfinite(tol->valuedouble) || !(tol->valuedouble > 0)) {
            rc = fail(c, "match_tolerance", "must be a finite number > 0");
            goto done;
        }
        c->tolerance = tol->valuedouble;
    }
    const cJSON *mesh = cJSON_GetObjectItemCaseSensitive(root, "mesh");
    if (mesh && !cJSON_IsString(mesh)) {
        rc = fail(c, "mesh", "must be a string");
        goto done;
    }
    const cJSON *feat = cJSON_GetObjectItemCaseSensitive(root, "features");
    if (!feat) {
        rc = fail(c, "features", "missing (an object naming the %d feature points)", FG_FP_COUNT);
        goto done;
    }
    if (!cJSON_IsObject(feat)) {
        rc = fail(c, "features", "must be an object");
        goto done;
    }
    for (const cJSON *k = feat->child; k; k = k->next) {
        int ok = 0;
        for (int i = 0; i < FG_FP_COUNT; i++) ok |= strcmp(k->string, fg_feature_names[i]) == 0;
        snprintf(sub, sizeof sub, "features.%s", k->string);
        if (!ok) {
            rc = fail(c, sub, "unknown feature point");
            goto done;
        }
    }
    for (int i = 0; i < FG_FP_COUNT; i++) {
        snprintf(sub, sizeof sub, "features.%s", fg_feature_names[i]);
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(feat, fg_feature_names[i]);
        if (!v) {
            rc = fail(c, sub, "missing feature point");
            goto done;
        }
        if ((rc = parse_vertex(c, v, sub, &b->feature[i]))) goto done;
    }
    const cJSON *ul = cJSON_GetObjectItemCaseSensitive(root, "upper_inner_lip");
    const cJSON *ll = cJSON_GetObjectItemCaseSensitive(root, "lower_inner_lip");
    if (!ul != !ll) {
        rc = fail(c, ul ? "lower_inner_lip" : "upper_inner_lip", "missing: give both inner lip contours or neither");
        goto done;
    }
    if (ul) {
        if ((rc = parse_contour(c, ul, "upper_inner_lip", &b->upper_lip))) goto done;
        if ((rc = parse_contour(c, ll, "lower_inner_lip", &b->lower_lip))) goto done;
    }
    const cJSON *lids = cJSON_GetObjectItemCaseSensitive(root, "eyelids");
    if (lids) {
        if (!cJSON_IsArray(lids)) {
            rc = fail(c, "eyelids", "must be an array of {\"upper\": [...], \"lower\": [...]}");
            goto done;
        }
        int n = cJSON_GetArraySize(lids);
        if (n > MAX_EYELIDS) {
            rc = fail(c, "eyelids", "at most %d eyelid pairs", MAX_EYELIDS);
            goto done;
        }
        for (int i = 0; i < n; i++) {
            const cJSON *e = cJSON_GetArrayItem(lids, i);
            snprintf(sub, sizeof sub, "eyelids[%d]", i);
            if (!cJSON_IsObject(e)) {
                rc = fail(c, sub, "expected {\"upper\": [...], \"lower\": [...]}");
                goto done;
            }
            const cJSON *u = cJSON_GetObjectItemCaseSensitive(e, "upper"),
                        *l = cJSON_GetObjectItemCaseSensitive(e, "lower");
            snprintf(sub, sizeof sub, "eyelids[%d].%s", i, u ? "lower" : "upper");
            if (!u || !l) {
                rc = fail(c, sub, "missing");
                goto done;
            }
            snprintf(sub, sizeof sub, "eyelids[%d].upper", i);
            if ((rc = parse_contour(c, u, sub, &b->lid_upper[i]))) goto done;
            snprintf(sub, sizeof sub, "eyelids[%d].lower", i);
            if ((rc = parse_contour(c, l, sub, &b->lid_lower[i]))) goto done;
            b->lid_count++;
        }
    }
done:
    cJSON_Delete(root);
    return rc;
}

/* Closest point on triangle abc to p (Ericson, Real-Time Collision
 * Detection §5.1.5). */
static void closest_on_triangle(const double p[3], const double a[3], const double b[3], const double c[3],
                                double out[3]) {
#define SUB(r, x, y) r[0] = x[0] - y[0], r[1] = x[1] - y[1], r[2] = x[2] - y[2]
#define DOT(x, y) (x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    SUB(ab, b, a);
    SUB(ac, c, a);
    SUB(ap, p, a);
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(out, a, 3 * sizeof(double));
        return;
    }
    SUB(bp, p, b);
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp);
    if (d3 >= 0 && d4 <= d3) {
        memcpy(out, b, 3 * sizeof(double));
        return;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        for (int i = 0; i < 3; i++) out[i] = a[i] + v * ab[i];
        return;
    }
    SUB(cp, p, c);
    double d5 = DOT(ab, cp), d6 = DOT(ac, cp);
    if (d6 >= 0 && d5 <= d6) {
        memcpy(out, c, 3 * sizeof(double));
        return;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        for (int i = 0; i < 3; i++) out[i] = a[i] + w * ac[i];
        return;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int i = 0; i < 3; i++) out[i] = b[i] + w * (c[i] - b[i]);
        return;
    }
    double denom = 1.0 / (va + vb + vc), v = vb * denom, w = vc * denom;
    for (int i = 0; i < 3; i++) out[i] = a[i] + ab[i] * v + ac[i] * w;
#undef SUB
#undef DOT
}

/* y[v] = the polyline k (in face xy) at each vertex's x: piecewise linear
 * on the first segment (in contour order) whose x range holds it, clamped
 * at its ends.  The segments are matched to all vertices at once
 * (fg_first_covering), not searched per vertex.  0, or -1 out of memory. */
static int poly_y_all(const float *xy, size_t V, const contour *k, double *y) {
    size_t ns = k->n - 1;
    double *lo = malloc(ns * sizeof *lo), *hi = malloc(ns * sizeof *hi), *x = malloc(V * sizeof *x);
    size_t *seg = malloc(V * sizeof *seg);
    int rc = -1;
    if (!lo || !hi || !x || !seg) goto done;
    for (size_t i = 0; i < ns; i++) {
        double x0 = xy[2 * k->v[i]], x1 = xy[2 * k->v[i + 1]];
        lo[i] = x0 < x1 ? x0 : x1;
        hi[i] = x0 < x1 ? x1 : x0;
    }
    for (size_t v = 0; v < V; v++) x[v] = xy[2 * v];
    if (fg_first_covering(lo, hi, ns, 1, x, V, seg)) goto done;
    double xa = xy[2 * k->v[0]], xb = xy[2 * k->v[k->n - 1]];
    for (size_t v = 0; v < V; v++) {
        size_t i = seg[v];
        if (i == FG_NO_INTERVAL) {
            y[v] = fabs(x[v] - xa) < fabs(x[v] - xb) ? xy[2 * k->v[0] + 1] : xy[2 * k->v[k->n - 1] + 1];
            continue;
        }
        double x0 = xy[2 * k->v[i]], x1 = xy[2 * k->v[i + 1]];
        double y0 = xy[2 * k->v[i] + 1], y1 = xy[2 * k->v[i + 1] + 1];
        y[v] = hi[i] > lo[i] ? y0 + (y1 - y0) * (x[v] - x0) / (x1 - x0) : 0.5 * (y0 + y1);
    }
    rc = 0;
done:
    free(lo);
    free(hi);
    free(x);
    free(seg);
    return rc;
}

/* Mark the vertices of contour k (index c) in the per-vertex flags. */
static void mark_contour(uint32_t *flags, const contour *k, int c) {
    for (size_t i = 0; i < k->n; i++) {
        flags[k->v[i]] |= IN_ANY(c);
        if (i > 0 && i + 1 < k->n) flags[k->v[i]] |= IN_INTERIOR(c);
    }
}

int fg_bind_head(const fg_bind_input *in, const char *binding_path, const char *binding_text, fg_mesh *out,
                 fg_bind_alloc_fn alloc, void *actx, char *err, size_t err_size) {
    size_t V = in->vertex_count, T = in->triangle_count;
    double bb_lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, bb_hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (size_t v = 0; v < V; v++)
        for (int i = 0; i < 3; i++) {
            double x = in->positions[3 * v + i];
            if (x < bb_lo[i]) bb_lo[i] = x;
            if (x > bb_hi[i]) bb_hi[i] = x;
        }
    double diag =
        V ? sqrt((bb_hi[0] - bb_lo[0]) * (bb_hi[0] - bb_lo[0]) + (bb_hi[1] - bb_lo[1]) * (bb_hi[1] - bb_lo[1]) +
                 (bb_hi[2] - bb_lo[2]) * (bb_hi[2] - bb_lo[2]))
          : 0;
    ctx c = {in, binding_path ? binding_path : "binding", binding_text, err, err_size, 1e-3 * diag, NULL};
    if (!binding_text) return fail(&c, "", "no binding text");
    if (V == 0 || T == 0) return fail(&c, "", "the mesh has no triangles");
    binding b;
    memset(&b, 0, sizeof b);
    uint32_t *flags = NULL;
    double *y_upper = NULL, *y_lower = NULL;
    int rc = parse_binding(&c, &b);
    if (rc) goto done;

    rc = FG_ENOMEM;
    size_t K = FG_CAPTURE_MARKER_COUNT;
#define ALLOC(p, n)                                    \
    do {                                               \
        if (!((p) = alloc(actx, (n) * sizeof *(p)))) { \
            fail(&c, "", "out of memory");             \
            goto done;                                 \
        }                                              \
    } while (0)
    float *pos, *nrm, *xy, *col;
    uint8_t *parts, *side;
    ALLOC(pos, 3 * V);
    ALLOC(nrm, 3 * V);
    ALLOC(xy, 2 * V);
    ALLOC(col, 3 * V);
    ALLOC(parts, V);
    ALLOC(side, V);
    memcpy(pos, in->positions, 3 * V * sizeof(float));
    if (in->uvs) {
        float *uv;
        ALLOC(uv, 2 * V);
        memcpy(uv, in->uvs, 2 * V * sizeof(float));
        out->uvs = uv;
    }
    /* Normals: the file's, or area-weighted face normals. */
    if (in->normals) {
        memcpy(nrm, in->normals, 3 * V * sizeof(float));
    } else {
        double *acc = calloc(3 * V, sizeof(double));
        if (!acc) {
            fail(&c, "", "out of memory");
            goto done;
        }
        for (size_t t = 0; t < T; t++) {
            const uint32_t *ix = in->indices + 3 * t;
            const float *a = pos + 3 * ix[0], *bq = pos + 3 * ix[1], *cq = pos + 3 * ix[2];
            double e1[3] = {bq[0] - a[0], bq[1] - a[1], bq[2] - a[2]},
                   e2[3] = {cq[0] - a[0], cq[1] - a[1], cq[2] - a[2]};
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < 3; i++) acc[3 * ix[k] + i] += n[i];
        }
        for (size_t v = 0; v < V; v++) {
            double *n = acc + 3 * v, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int i = 0; i < 3; i++) nrm[3 * v + i] = len > 0 ? (float)(n[i] / len) : (i == 2 ? 1.0f : 0.0f);
        }
        free(acc);
    }

    /* Feature points and D (eq. 1): least-squares similarity from the
     * capture layout's feature points to the mesh's. */
    float cap_fp[FG_FP_COUNT][3];
    fg_capture_feature_points(cap_fp);
    double src[3 * FG_FP_COUNT], dst[3 * FG_FP_COUNT];
    for (int i = 0; i < FG_FP_COUNT; i++) {
        out->feature_vertex[i] = b.feature[i];
        for (int k = 0; k < 3; k++) {
            out->feature_pos[i][k] = pos[3 * b.feature[i] + k];
            src[3 * i + k] = cap_fp[i][k];
            dst[3 * i + k] = out->feature_pos[i][k];
        }
    }
    double s, R[9], tr[3];
    if (fg_similarity_fit(src, dst, FG_FP_COUNT, 1, &s, R, tr) != 0 || !(s > 0) || !isfinite(s)) {
        rc = fg_linalg_error()
                 ? fail(&c, "features", "%s", fg_linalg_error())
                 : fail(&c, "features",
                        "the feature points are degenerate (coincident or collinear): no capture-to-model transform");
        goto done;
    }
    fg_face_frame frame;
    if (fg_face_frame_from_features(out->feature_pos, &frame) != 0) {
        rc = fail(&c, "features", "the feature points are degenerate (eye corners coincide or chin at forehead)");
        goto done;
    }
    /* A mirrored binding (left and right swapped) would silently flip every
     * region: refuse it. */
    double fwd[3] = {frame.ex[1] * frame.ey[2] - frame.ex[2] * frame.ey[1],
                     frame.ex[2] * frame.ey[0] - frame.ex[0] * frame.ey[2],
                     frame.ex[0] * frame.ey[1] - frame.ex[1] * frame.ey[0]};
    double nose_out = 0; /* the nose must stick out of the face (right-handed frame) */
    for (int i = 0; i < 3; i++)
        nose_out += fwd[i] * (out->feature_pos[FG_FP_NOSE_TIP][i] - out->feature_pos[FG_FP_CHIN][i]);
    if (!(nose_out > 0)) {
        rc = fail(&c, "features",
                  "left and right feature points are swapped (the subject's left is +x in capture space)");
        goto done;
    }
    out->capture_scale = (float)s;
    for (int i = 0; i < 9; i++) out->capture_rotation[i] = (float)R[i];
    for (int i = 0; i < 3; i++) out->capture_translation[i] = (float)tr[i];
    out->mesh_scale = (float)s;
    fg_face_coords(&frame, pos, V, xy);

    /* Which contours each vertex lies on, and the lip contours' y at each
     * vertex's x: computed once, each in about linear time. */
    flags = calloc(V, sizeof *flags);
    if (!flags) {
        fail(&c, "", "out of memory");
        goto done;
    }
    mark_contour(flags, &b.upper_lip, C_UPPER_LIP);
    mark_contour(flags, &b.lower_lip, C_LOWER_LIP);
    for (size_t l = 0; l < b.lid_count; l++) {
        mark_contour(flags, &b.lid_upper[l], C_LID_UPPER(l));
        mark_contour(flags, &b.lid_lower[l], C_LID_LOWER(l));
    }
    uint32_t any_lid = 0;
    for (size_t l = 0; l < b.lid_count; l++) any_lid |= IN_ANY(C_LID_UPPER(l)) | IN_ANY(C_LID_LOWER(l));
    int have_lips = b.upper_lip.n > 0;
    if (have_lips) {
        y_upper = malloc(V * sizeof *y_upper);
        y_lower = malloc(V * sizeof *y_lower);
        if (!y_upper || !y_lower || poly_y_all(xy, V, &b.upper_lip, y_upper) ||
            poly_y_all(xy, V, &b.lower_lip, y_lower)) {
            fail(&c, "", "out of memory");
            goto done;
        }
    }

    /* Lip sides and cut edges from the contours. */
    double mx_lo = 0, mx_hi = 0;
    if (have_lips) {
        mx_lo = DBL_MAX;
        mx_hi = -DBL_MAX;
        for (int s2 = 0; s2 < 2; s2++) {
            const contour *k = s2 ? &b.lower_lip : &b.upper_lip;
            for (size_t i = 0; i < k->n; i++) {
                double x = xy[2 * k->v[i]];
                if (x < mx_lo) mx_lo = x;
                if (x > mx_hi) mx_hi = x;
            }
        }
        double band = 0.5 * (mx_hi - mx_lo);
        for (size_t v = 0; v < V; v++) {
            double x = xy[2 * v], y = xy[2 * v + 1];
            if (flags[v] & IN_INTERIOR(C_UPPER_LIP)) {
                side[v] = 1;
                continue;
            }
            if (flags[v] & IN_INTERIOR(C_LOWER_LIP)) {
                side[v] = 2;
                continue;
            }
            if (flags[v] & (IN_ANY(C_UPPER_LIP) | IN_ANY(C_LOWER_LIP))) continue;
            if (!(x > mx_lo && x < mx_hi)) continue;
            double ymid = 0.5 * (y_upper[v] + y_lower[v]);
            if (fabs(y - ymid) > band) continue;
            side[v] = y > ymid ? 1 : 2;
        }
    }
    /* Count, then store, the cut edges (each triangle edge once per side). */
    size_t ncut = 0, cap = 0;
    uint32_t *cuts = NULL;
    for (int pass = 0; pass < 2; pass++) {
        ncut = 0;
        for (size_t t = 0; t < T; t++)
            for (int e = 0; e < 3; e++) {
                uint32_t a = in->indices[3 * t + e], bb = in->indices[3 * t + (e + 1) % 3];
                if (a > bb) continue; /* count an edge from its lower end only... */
                int cut = (side[a] | side[bb]) == 3;
                for (size_t l = 0; !cut && l < b.lid_count; l++) {
                    uint32_t up = IN_INTERIOR(C_LID_UPPER(l)), lo = IN_INTERIOR(C_LID_LOWER(l));
                    cut = ((flags[a] & up) && (flags[bb] & lo)) || ((flags[bb] & up) && (flags[a] & lo));
                }
                if (!cut) continue;
                if (pass) {
                    cuts[2 * ncut] = a;
                    cuts[2 * ncut + 1] = bb;
                }
                ncut++;
            }
        /* ...edges shared by two triangles appear in one of them as (a<b):
         * duplicates are harmless to the deformer, which removes both. */
        if (pass == 0) {
            cap = ncut;
            if (cap) ALLOC(cuts, 2 * cap);
        }
    }
    out->cut_edge_count = ncut;
    out->cut_edges = cuts;
    out->lip_side = have_lips ? side : NULL;

    /* Parts and colours: lips within ~9 mm of the inner contour between the
     * corners, eyelid contours, skin elsewhere. */
    double lip_band = 9.0 * frame.y_scale * s;
    for (size_t v = 0; v < V; v++) {
        parts[v] = FG_PART_SKIN;
        double x = xy[2 * v], y = xy[2 * v + 1];
        if (have_lips && x >= mx_lo && x <= mx_hi) {
            double ymid = 0.5 * (y_upper[v] + y_lower[v]);
            double half = fabs(y_upper[v] - y_lower[v]) * 0.5;
            if (fabs(y - ymid) <= half + lip_band && nrm[3 * v + 2] > 0) parts[v] = FG_PART_LIP;
        }
        if (flags[v] & any_lid) parts[v] = FG_PART_EYELID;
        static const float skin[3] = {0.80f, 0.53f, 0.42f}, lip[3] = {0.55f, 0.22f, 0.20f};
        if (in->colors) memcpy(col + 3 * v, in->colors + 3 * v, sizeof skin); /* the character's own */
        else memcpy(col + 3 * v, parts[v] == FG_PART_LIP ? lip : skin, sizeof skin);
    }

    /* Markers: D(c), then the nearest surface point (respecting lip sides). */
    const fg_capture_marker *cm = fg_capture_layout();
    float *mpos;
    uint32_t *mvert;
    uint8_t *mlost, *mgroups;
    const char **mnames;
    ALLOC(mpos, 3 * K);
    ALLOC(mvert, K);
    ALLOC(mlost, K);
    ALLOC(mgroups, K);
    ALLOC(mnames, K);
    for (size_t k = 0; k < K; k++) {
        double p[3];
        for (int i = 0; i < 3; i++)
            p[i] = s * (R[3 * i] * cm[k].pos[0] + R[3 * i + 1] * cm[k].pos[1] + R[3 * i + 2] * cm[k].pos[2]) + tr[i];
        int avoid = cm[k].group == FG_MG_UPPER_LIP ? 2 : cm[k].group == FG_MG_LOWER_LIP ? 1 : 0;
        double best = DBL_MAX, bp[3] = {0, 0, 0}, tie = 1e-9 * diag * diag;
        size_t bt = 0;
        for (size_t t = 0; t < T; t++) {
            const uint32_t *ix = in->indices + 3 * t;
            if (avoid && (side[ix[0]] == avoid || side[ix[1]] == avoid || side[ix[2]] == avoid)) continue;
            double a[3], bq[3], cq[3], q[3];
            for (int i = 0; i < 3; i++) {
                a[i] = pos[3 * ix[0] + i];
                bq[i] = pos[3 * ix[1] + i];
                cq[i] = pos[3 * ix[2] + i];
            }
            closest_on_triangle(p, a, bq, cq, q);
            double d = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
            /* Ties (a marker over a symmetric crease) go to the
             * lexicographically smaller point, whatever the vertex order. */
            int better = d < best - tie;
            if (!better && d <= best + tie)
                better = q[0] < bp[0] || (q[0] == bp[0] && (q[1] < bp[1] || (q[1] == bp[1] && q[2] < bp[2])));
            if (better) {
                best = d < best ? d : best;
                bt = t;
                memcpy(bp, q, sizeof bp);
            }
        }
        const uint32_t *ix = in->indices + 3 * bt;
        double bd = DBL_MAX;
        for (int j = 0; j < 3; j++) {
            const float *q = pos + 3 * ix[j];
            double d =
                (q[0] - bp[0]) * (q[0] - bp[0]) + (q[1] - bp[1]) * (q[1] - bp[1]) + (q[2] - bp[2]) * (q[2] - bp[2]);
            if (d < bd) {
                bd = d;
                mvert[k] = ix[j];
            }
        }
        for (int i = 0; i < 3; i++) mpos[3 * k + i] = (float)bp[i];
        mlost[k] = (uint8_t)cm[k].lost;
        mgroups[k] = (uint8_t)cm[k].group;
        size_t nl = strlen(cm[k].name) + 1;
        char *nm = alloc(actx, nl);
        if (!nm) {
            fail(&c, "", "out of memory");
            goto done;
        }
        memcpy(nm, cm[k].name, nl);
        mnames[k] = nm;
    }

    uint32_t *idx;
    ALLOC(idx, 3 * T);
    memcpy(idx, in->indices, 3 * T * sizeof(uint32_t));
    size_t nl = strlen(in->name ? in->name : "mesh") + 1;
    char *name = alloc(actx, nl);
    if (!name) {
        fail(&c, "", "out of memory");
        goto done;
    }
    memcpy(name, in->name ? in->name : "mesh", nl);

    out->vertex_count = V;
    out->positions = pos;
    out->normals = nrm;
    out->colors = col;
    out->parts = parts;
    out->triangle_count = T;
    out->indices = idx;
    out->face_xy = xy;
    out->marker_count = K;
    out->marker_pos = mpos;
    out->marker_vertex = mvert;
    out->marker_lost = mlost;
    out->marker_groups = mgroups;
    out->marker_names = mnames;
    out->name = name;
    rc = FG_OK;
#undef ALLOC
done:
    binding_free(&b);
    free(c.sorted);
    free(flags);
    free(y_upper);
    free(y_lower);
    return rc;
}
