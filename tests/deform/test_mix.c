/* The mixer (fg_mix_fields, fg_mix_keep_from_weights, fg_mix_motion) on
 * the default head, with every layout preset:
 *  1. the mixer's fields: unity at every vertex, marker masks = "weight > 0"
 *     at the bound vertex (the paper's rule), masked markers get zero
 *     motion, a neutral (unconnected) region contributes nothing;
 *  2. a smooth motion in every region, masked, deformed and blended: the
 *     largest change between neighbouring vertices across a joint is no
 *     larger than inside the regions (or than the motion itself has there). */
#include "test_util.h"

#include "fg_deform.h"
#include "fg_facecoords.h"
#include "fg_layout.h"
#include "fg_mix.h"
#include "layout_presets.h"

/* ---- 1. mixer fields and masks on the default head ------------------- */

typedef struct head {
    fg_head_mesh hm;
    fg_mesh m;
    fg_face_frame frame;
} head;

static void *plain_alloc(void *ctx, size_t n) { return arena_alloc(ctx, n); }

/* Region j's shape at every vertex: phi(r_min) x sum over kept markers of
 * W y / sum of their W, D's linear part applied (capture = model here, so
 * the identity); without regions, over all markers.  W (as the library's
 * rel, W over the row's largest W: the factor cancels) and r are the
 * library's (checked against an independent Dijkstra in test_deform.c). */
static void reference_region_deform(const fg_mesh *m, const fg_deform_weights *dw, const float *shapes, size_t J,
                                    const int32_t *region, const float *keep, size_t R, float *out) {
    size_t V = m->vertex_count, K = m->marker_count;
    for (size_t v = 0; v < V; v++) {
        double rmin = INFINITY;
        for (size_t i = dw->row[v]; i < dw->row[v + 1]; i++) rmin = fmin(rmin, dw->dist[i]);
        double phi = 1, r0 = FG_DEFORM_DEFAULT_RADIUS_MM - FG_DEFORM_DEFAULT_FADE_MM;
        if (rmin > r0) {
            double t = fmin(1, (rmin - r0) / FG_DEFORM_DEFAULT_FADE_MM);
            phi = 1 - t * t * (3 - 2 * t);
        }
        for (size_t j = 0; j < J; j++) {
            double acc[3] = {0, 0, 0}, sw = 0;
            for (size_t i = dw->row[v]; i < dw->row[v + 1]; i++) {
                uint32_t k = dw->col[i];
                if (region[j] >= 0 && !keep[k * R + (size_t)region[j]]) continue;
                sw += dw->rel[i];
                for (int c = 0; c < 3; c++) acc[c] += dw->rel[i] * shapes[j * 3 * K + 3 * k + c];
            }
            for (int c = 0; c < 3; c++) out[j * 3 * V + 3 * v + c] = sw > 0 ? (float)(phi * acc[c] / sw) : 0.0f;
        }
    }
}

static void test_mixer(head *h) {
    const fg_mesh *m = &h->m;
    size_t V = m->vertex_count, K = m->marker_count;
    for (int p = 0; p < 6; p++) {
        char json[64], err[300];
        snprintf(json, sizeof json, "\"%s\"", presets[p].name);
        fg_layout_tree t;
        if (parse(json, &t)) continue;
        size_t R = t.region_count;
        float *vw = malloc(V * R * sizeof(float)), *keep = malloc(K * R * sizeof(float));
        int rc = fg_mix_fields(&t, m, vw, keep, err, sizeof err);
        CHECK(rc == 0, "%s: %s", presets[p].name, err);
        size_t bad_sum = 0, bad_w = 0, bad_keep = 0, inside[4] = {0};
        for (size_t v = 0; v < V; v++) {
            double s = 0, e[4];
            expected(p, m->face_xy[2 * v], m->face_xy[2 * v + 1], e);
            for (size_t r = 0; r < R; r++) {
                s += vw[v * R + r];
                bad_w += fabs(vw[v * R + r] - e[r]) > 1e-6;
                inside[r] += vw[v * R + r] == 1.0f;
            }
            bad_sum += fabs(s - 1) > 1e-6;
        }
        for (size_t k = 0; k < K; k++) {
            double e[4];
            const float *xy = m->face_xy + 2 * (size_t)m->marker_vertex[k]; /* the marker's bound vertex */
            expected(p, xy[0], xy[1], e);
            for (size_t r = 0; r < R; r++) bad_keep += keep[k * R + r] != (e[r] > 0 ? 1.0f : 0.0f);
        }
        CHECK(bad_sum == 0, "%s: region weights do not sum to 1 at %zu of %zu vertices", presets[p].name, bad_sum, V);
        CHECK(bad_w == 0, "%s: %zu vertex weights differ from eq. (4)-(5)", presets[p].name, bad_w);
        CHECK(bad_keep == 0, "%s: %zu marker masks differ from \"weight > 0\"", presets[p].name, bad_keep);
        /* The deformer reads the same rule off the weights at the markers'
         * bound vertices: it agrees with the mixer's masks. */
        {
            float *vk = malloc(K * R * sizeof(float));
            fg_mix_keep_from_weights(m, vw, R, vk);
            size_t differ = 0;
            for (size_t i = 0; i < K * R; i++) differ += vk[i] != keep[i];
            CHECK(differ == 0, "%s: %zu marker flags from the bound vertices differ from the mixer's masks",
                  presets[p].name, differ);
            free(vk);
        }
        /* Every region holds a fair share of the head (the narrowest, the
         * middle band of upper_middle_lower, about 4 % of all vertices). */
        for (size_t r = 0; r < R; r++)
            CHECK(inside[r] > V / 30, "%s: region %s has only %zu vertices of weight 1", presets[p].name,
                  t.region_names[r], inside[r]);

        /* Region r's input is a motion of one shape that moves every marker
         * by (r+1, 2, 3) mm; the last region is left unconnected (neutral). */
        arena a = {0};
        fg_motion in_m[FG_LAYOUT_MAX_REGIONS];
        const fg_motion *in[FG_LAYOUT_MAX_REGIONS] = {0};
        float *shp = malloc(R * 3 * K * sizeof(float)), wts[2] = {1, 0.5f};
        for (size_t r = 0; r + 1 < R; r++) {
            for (size_t k = 0; k < K; k++) {
                shp[r * 3 * K + 3 * k] = (float)(r + 1);
                shp[r * 3 * K + 3 * k + 1] = 2;
                shp[r * 3 * K + 3 * k + 2] = 3;
            }
            memset(&in_m[r], 0, sizeof in_m[r]);
            in_m[r].space = FG_SPACE_MARKERS;
            in_m[r].fps = 100;
            in_m[r].frames = 2;
            in_m[r].shape_count = 1;
            in_m[r].dim = 3 * K;
            in_m[r].shapes = shp + r * 3 * K;
            in_m[r].weights = wts;
            in[r] = &in_m[r];
        }
        fg_motion out;
        memset(&out, 0, sizeof out);
        rc = fg_mix_motion(&t, m, keep, in, &out, plain_alloc, &a, err, sizeof err);
        CHECK(rc == 0, "%s mix: %s", presets[p].name, err);
        if (rc == 0) {
            CHECK(out.shape_count == R - 1 && out.frames == 2, "%s: %zu shapes, %zu frames", presets[p].name,
                  out.shape_count, out.frames);
            size_t wrong = 0;
            for (size_t j = 0; j < out.shape_count; j++) {
                int r = out.shape_region[j];
                for (size_t k = 0; k < K; k++)
                    for (int c = 0; c < 3; c++) {
                        float want = keep[k * R + (size_t)r] ? shp[(size_t)r * 3 * K + 3 * k + c] : 0.0f;
                        wrong += out.shapes[j * 3 * K + 3 * k + c] != want;
                    }
            }
            CHECK(wrong == 0, "%s: %zu masked marker values wrong", presets[p].name, wrong);
            for (size_t j = 0; j < out.shape_count; j++)
                CHECK((size_t)out.shape_region[j] != R - 1, "%s: the neutral region has a shape", presets[p].name);

            /* Deformed and blended as the deformer node does it: vertices
             * where the neutral region has weight 1 do not move at all;
             * elsewhere each region's part is its weight times eq. (3) over
             * the markers that region keeps (computed here from W and r). */
            fg_deform_weights dw;
            if (fg_deform_build(m, 1, FG_DEFORM_DEFAULT_P_MM, FG_DEFORM_DEFAULT_RADIUS_MM, FG_DEFORM_DEFAULT_FADE_MM,
                                &dw, err, sizeof err) == 0) {
                size_t J = out.shape_count;
                float *vs = malloc(J * 3 * V * sizeof(float)), *plain = malloc(J * 3 * V * sizeof(float));
                float *vkeep = malloc(K * R * sizeof(float));
                fg_mix_keep_from_weights(m, vw, R, vkeep);
                CHECK(fg_deform_region_shapes(&dw, out.shapes, J, vw, R, out.shape_region, vkeep, vs) == 0,
                      "region shapes");
                reference_region_deform(m, &dw, out.shapes, J, out.shape_region, vkeep, R, plain);
                size_t moved = 0, off = 0, neutral = 0;
                int moved_any = 0;
                for (size_t v = 0; v < V; v++) {
                    double d = 0;
                    for (size_t j = 0; j < J; j++) {
                        float wr = vw[v * R + (size_t)out.shape_region[j]];
                        for (int c = 0; c < 3; c++) {
                            d += fabs(vs[j * 3 * V + 3 * v + c]);
                            off += fabs(vs[j * 3 * V + 3 * v + c] - wr * plain[j * 3 * V + 3 * v + c]) > 1e-5;
                            if (fabs(vs[j * 3 * V + 3 * v + c]) > 1e-6) moved_any = 1;
                        }
                    }
                    if (vw[v * R + R - 1] == 1.0f) {
                        neutral++;
                        moved += d != 0;
                    }
                }
                CHECK(neutral > 0 && moved == 0, "%s: %zu of %zu vertices of the neutral region move", presets[p].name,
                      moved, neutral);
                CHECK(off == 0, "%s: %zu blended values differ from w_r x eq. (3) over the region's markers",
                      presets[p].name, off);
                CHECK(moved_any, "%s: nothing moves", presets[p].name);
                free(vs);
                free(plain);
                free(vkeep);
                fg_deform_free(&dw);
            } else {
                CHECK(0, "deform build: %s", err);
            }
        }
        arena_free(&a);
        free(shp);
        free(vw);
        free(keep);
    }
}

/* ---- 2. no jump across a joint --------------------------------------- */

/* Smooth motion of region r at marker position q (mm). */
static void smooth_motion(size_t r, const float *q, float *d) {
    double a = 1.0 + 0.7 * (double)r;
    d[0] = (float)(a * sin(q[0] / 40.0 + (double)r));
    d[1] = (float)(a * cos(q[1] / 35.0 - 0.5 * (double)r));
    d[2] = (float)(0.5 * a * sin((q[0] + q[1]) / 50.0));
}

static void test_joints(head *h) {
    const fg_mesh *m = &h->m;
    size_t V = m->vertex_count, K = m->marker_count, T = m->triangle_count;
    char err[300];
    fg_deform_weights dw;
    if (fg_deform_build(m, 1, FG_DEFORM_DEFAULT_P_MM, FG_DEFORM_DEFAULT_RADIUS_MM, FG_DEFORM_DEFAULT_FADE_MM, &dw, err,
                        sizeof err)) {
        CHECK(0, "deform build: %s", err);
        return;
    }
    for (int p = 0; p < 6; p++) {
        char json[64];
        snprintf(json, sizeof json, "\"%s\"", presets[p].name);
        fg_layout_tree t;
        if (parse(json, &t)) continue;
        size_t R = t.region_count;
        float *vw = malloc(V * R * sizeof(float)), *keep = malloc(K * R * sizeof(float));
        float *ms = malloc(R * 3 * K * sizeof(float)), *vs = malloc(R * 3 * V * sizeof(float));
        float *disp = calloc(3 * V, sizeof(float));
        int32_t reg[FG_LAYOUT_MAX_REGIONS];
        fg_mix_fields(&t, m, vw, keep, err, sizeof err);
        for (size_t r = 0; r < R; r++) {
            reg[r] = (int32_t)r;
            for (size_t k = 0; k < K; k++) {
                smooth_motion(0, m->marker_pos + 3 * k, ms + r * 3 * K + 3 * k);
                for (int c = 0; c < 3; c++) ms[r * 3 * K + 3 * k + c] *= keep[k * R + r]; /* the mixer's mask */
            }
        }
        float *vkeep = malloc(K * R * sizeof(float));
        fg_mix_keep_from_weights(m, vw, R, vkeep);
        fg_deform_region_shapes(&dw, ms, R, vw, R, reg, vkeep, vs);
        free(vkeep);
        float *ys = malloc(3 * K * sizeof(float)), *plain = malloc(3 * V * sizeof(float));
        for (size_t k = 0; k < K; k++) smooth_motion(0, m->marker_pos + 3 * k, ys + 3 * k);
        fg_deform_shapes(&dw, ys, 1, NULL, 0, NULL, plain);
        for (size_t r = 0; r < R; r++)
            for (size_t i = 0; i < 3 * V; i++) disp[i] += vs[r * 3 * V + i];
        /* Skin edges only: the lips and lids are cut apart on purpose. */
        double across = 0, inside = 0, plain_across = 0, dev = 0;
        size_t n_across = 0, n_inside = 0;
        for (size_t f = 0; f < T; f++)
            for (int e = 0; e < 3; e++) {
                uint32_t a = m->indices[3 * f + e], b = m->indices[3 * f + (e + 1) % 3];
                if (m->parts[a] != FG_PART_SKIN || m->parts[b] != FG_PART_SKIN) continue;
                double len = 0, dd = 0;
                for (int c = 0; c < 3; c++) {
                    double x = (double)m->positions[3 * a + c] - m->positions[3 * b + c];
                    double y = (double)disp[3 * a + c] - disp[3 * b + c];
                    len += x * x;
                    dd += y * y;
                }
                if (len <= 0) continue;
                double g = sqrt(dd / len);
                int in_core = 0, in_joint = 0;
                for (size_t r = 0; r < R; r++) {
                    float wa = vw[a * R + r], wb = vw[b * R + r];
                    in_core |= wa == 1.0f && wb == 1.0f;
                    in_joint |= (wa > 0 && wa < 1) || (wb > 0 && wb < 1);
                }
                if (in_joint) {
                    across = fmax(across, g);
                    n_across++;
                }
                if (in_joint) {
                    double pd = 0, dv = 0;
                    for (int c = 0; c < 3; c++) {
                        double y = (double)plain[3 * a + c] - plain[3 * b + c];
                        pd += y * y;
                        double z = (double)disp[3 * a + c] - plain[3 * a + c];
                        dv += z * z;
                    }
                    plain_across = fmax(plain_across, sqrt(pd / len));
                    dev = fmax(dev, sqrt(dv));
                } else if (in_core) {
                    inside = fmax(inside, g);
                    n_inside++;
                }
            }
        printf("joints %-27s largest change per mm: across joints %.4f (%zu edges), inside regions %.4f (%zu edges); "
               "the motion without a layout %.4f across the same edges; layout - none at joint vertices <= %.3f mm\n",
               presets[p].name, across, n_across, inside, n_inside, plain_across, dev);
        CHECK(n_across > 100 && n_inside > 1000, "%s: too few edges", presets[p].name);
        /* No jump: no steeper across a joint than inside the regions, or
         * than the input motion itself is there (where the smooth input
         * happens to be steepest inside a joint band), within 5 % (float
         * sums and the one-sided marker sets; a seam would be several
         * times steeper: 0.6 mm dips with zeroed markers averaged in). */
        CHECK(across <= 1.05 * fmax(inside, plain_across),
              "%s: a jump across a joint (%.4f per mm > %.4f inside, %.4f unmixed)", presets[p].name, across, inside,
              plain_across);
        free(vw);
        free(keep);
        free(ms);
        free(vs);
        free(disp);
        free(ys);
        free(plain);
    }
    fg_deform_free(&dw);
}

int main(void) {
    head h;
    if (default_head(&h.hm, &h.m) || fg_face_frame_from_features(h.m.feature_pos, &h.frame)) {
        CHECK(0, "could not build the default head");
    } else {
        test_mixer(&h);
        test_joints(&h);
        default_head_free(&h.hm, &h.m);
    }
    TEST_DONE();
}
