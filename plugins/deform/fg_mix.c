#include "fg_mix.h"

#include "fg_facecoords.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fg_mix_fields(const fg_layout_tree *t, const fg_mesh *m, float *vertex_w, float *marker_keep, char *err,
                  size_t err_size) {
    size_t V = m->vertex_count, K = m->marker_count, R = t->region_count;
    fg_face_frame frame;
    if (fg_face_frame_from_features(m->feature_pos, &frame) != 0) {
        snprintf(err, err_size, "mesh \"%s\": degenerate feature points, no face coordinates", m->name ? m->name : "");
        return FG_EINVAL;
    }
    float xy[2];
    for (size_t v = 0; v < V; v++) {
        if (m->face_xy) memcpy(xy, m->face_xy + 2 * v, sizeof xy);
        else fg_face_coords(&frame, m->positions + 3 * v, 1, xy);
        fg_layout_weights(t, xy[0], xy[1], vertex_w + v * R);
    }
    for (size_t k = 0; k < K; k++)
        if (m->marker_vertex[k] >= V) {
            snprintf(err, err_size, "mesh \"%s\": marker %zu is bound to vertex %u, out of range (%zu vertices)",
                     m->name ? m->name : "", k, m->marker_vertex[k], V);
            return FG_EINVAL;
        }
    fg_mix_keep_from_weights(m, vertex_w, R, marker_keep);
    return FG_OK;
}

void fg_mix_keep_from_weights(const fg_mesh *m, const float *vertex_w, size_t R, float *keep) {
    for (size_t k = 0; k < m->marker_count; k++)
        for (size_t r = 0; r < R; r++)
            keep[k * R + r] = vertex_w[(size_t)m->marker_vertex[k] * R + r] > 0 ? 1.0f : 0.0f;
}

int fg_mix_motion(const fg_layout_tree *t, const fg_mesh *m, const float *marker_keep, const fg_motion *const *in,
                  fg_motion *out, fg_mix_alloc_fn alloc, void *ctx, char *err, size_t err_size) {
    size_t R = t->region_count, K = m->marker_count, D = 3 * K;
    size_t J = 0, F = 0;
    double fps = 0;
    int first = -1;
    for (size_t r = 0; r < R; r++) {
        const fg_motion *q = in[r];
        if (!q) continue;
        const char *port = t->region_names[r];
        if (q->space != FG_SPACE_MARKERS) {
            snprintf(err, err_size, "input `%s`: expected a marker-space motion, got a vertex-space one", port);
            return FG_EINVAL;
        }
        if (q->dim != D) {
            snprintf(err, err_size, "input `%s`: motion has dimension %zu, the mesh's %zu markers need %zu", port,
                     q->dim, K, D);
            return FG_EINVAL;
        }
        if (!(q->fps > 0) || !isfinite(q->fps)) {
            snprintf(err, err_size, "input `%s`: fps %g is not a positive number", port, q->fps);
            return FG_EINVAL;
        }
        if (first >= 0 && fabs(q->fps - fps) > 1e-9 * fps) {
            snprintf(err, err_size, "input `%s` runs at %g fps but `%s` at %g fps: resample one of them", port, q->fps,
                     t->region_names[first], fps);
            return FG_EINVAL;
        }
        if (q->shape_count && q->frames && (!q->shapes || !q->weights)) {
            snprintf(err, err_size, "input `%s`: motion without shape or weight data", port);
            return FG_EINVAL;
        }
        if (first < 0) {
            first = (int)r;
            fps = q->fps;
        }
        J += q->shape_count;
        if (q->frames > F) F = q->frames;
    }
    out->space = FG_SPACE_MARKERS;
    out->fps = first >= 0 ? fps : 100.0; /* nothing connected: an empty motion */
    out->frames = F;
    out->shape_count = J;
    out->dim = D;
    if (J == 0) return FG_OK;
    float *shapes = alloc(ctx, J * D * sizeof *shapes);
    float *weights = alloc(ctx, (F ? F : 1) * J * sizeof *weights);
    const char **names = alloc(ctx, J * sizeof *names);
    int32_t *region = alloc(ctx, J * sizeof *region);
    if (!shapes || !weights || !names || !region) {
        snprintf(err, err_size, "out of memory");
        return FG_ENOMEM;
    }
    size_t j0 = 0;
    for (size_t r = 0; r < R; r++) {
        const fg_motion *q = in[r];
        if (!q) continue;
        for (size_t j = 0; j < q->shape_count; j++) {
            const float *src = q->shapes + j * D;
            float *dst = shapes + (j0 + j) * D;
            for (size_t k = 0; k < K; k++) {
                float keep = marker_keep[k * R + r];
                for (int c = 0; c < 3; c++) dst[3 * k + c] = keep * src[3 * k + c];
            }
            char buf[160];
            if (q->shape_names && q->shape_names[j])
                snprintf(buf, sizeof buf, "%s.%s", t->region_names[r], q->shape_names[j]);
            else snprintf(buf, sizeof buf, "%s.%zu", t->region_names[r], j);
            size_t n = strlen(buf) + 1;
            char *s = alloc(ctx, n);
            if (!s) {
                snprintf(err, err_size, "out of memory");
                return FG_ENOMEM;
            }
            memcpy(s, buf, n);
            names[j0 + j] = s;
            region[j0 + j] = (int32_t)r;
        }
        for (size_t f = 0; f < F; f++) {
            if (q->frames == 0) continue;                  /* no frames: weights stay 0 */
            size_t sf = f < q->frames ? f : q->frames - 1; /* hold the last frame */
            memcpy(weights + f * J + j0, q->weights + sf * q->shape_count, q->shape_count * sizeof(float));
        }
        j0 += q->shape_count;
    }
    out->shapes = shapes;
    out->weights = weights;
    out->shape_names = names;
    out->shape_region = region;
    return FG_OK;
}
