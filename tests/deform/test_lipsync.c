/* fg_lipsync on the default head: the guard over time, the protection at
 * intensity 1 and 2, the contact and closure weights. */
#include "fg_lipsync.h"
#include "test_util.h"

static fg_head_mesh hm;
static fg_mesh mesh;
static fg_deform_weights w;

static fg_phoneme ph(const char *sym, double a, double b, int cls) {
    fg_phoneme p = {sym, a, b, cls, 0};
    return p;
}

/* pause, b, a, t, long pause at 100 fps */
static void test_guard(void) {
    fg_phoneme p[] = {ph("", 0, 0.2, FG_PH_PAUSE), ph("b", 0.2, 0.28, FG_PH_CONSONANT),
                      ph("ɑ", 0.28, 0.45, FG_PH_VOWEL), ph("s", 0.45, 0.75, FG_PH_CONSONANT),
                      ph("", 0.75, 1.5, FG_PH_PAUSE)};
    fg_phoneme fv = ph("v", 0, 0.1, FG_PH_CONSONANT), t = ph("t", 0, 0.1, FG_PH_CONSONANT);
    CHECK(fg_lipsync_protects(&fv) && !fg_lipsync_protects(&t) && fg_lipsync_protects(&p[2]), "protected phonemes");
    float g[151], c[151];
    fg_lipsync_guard(p, 5, 100, 151, g);
    CHECK(g[24] == 1.0f && g[36] == 1.0f, "guard at b %g, at a %g", g[24], g[36]);
    CHECK(g[60] == 0.0f && g[5] == 0.0f && g[120] == 0.0f, "guard at s %g, in the pauses %g %g", g[60], g[5], g[120]);
    double steepest = 0;
    for (int f = 0; f < 150; f++) steepest = fmax(steepest, fabs(g[f + 1] - g[f]));
    CHECK(steepest <= 1.5 / (FG_LIPSYNC_RAMP_S * 100) + 1e-6, "guard jumps by %g in one frame", steepest);
    /* held across a short /k/ between vowels, not across a long /s/ */
    fg_phoneme q[] = {ph("ɑ", 0, 0.2, FG_PH_VOWEL), ph("k", 0.2, 0.35, FG_PH_CONSONANT),
                      ph("ɑ", 0.35, 0.55, FG_PH_VOWEL), ph("s", 0.55, 1.0, FG_PH_CONSONANT),
                      ph("ɑ", 1.0, 1.2, FG_PH_VOWEL)};
    float gq[121];
    fg_lipsync_guard(q, 5, 100, 121, gq);
    CHECK(gq[27] == 1.0f && gq[77] == 0.0f, "guard at the /k/ %g, at the /s/ %g", gq[27], gq[77]);
    fg_lipsync_closure(p, 5, 100, 151, c);
    CHECK(c[24] == 1.0f && c[19] == 0.0f && c[29] == 0.0f && c[36] == 0.0f, "closure %g %g %g %g", c[24], c[19], c[29],
          c[36]);
    /* At 30 fps a 33 ms /b/ may hold no frame of its middle half: the
     * frame nearest its midpoint shows it. */
    fg_phoneme r[] = {ph("ɑ", 0, 2.271, FG_PH_VOWEL), ph("p", 2.271, 2.304, FG_PH_CONSONANT)};
    float c30[70];
    fg_lipsync_closure(r, 2, 30, 70, c30);
    CHECK(c30[69] == 1.0f && c30[68] == 0.0f, "closure at 30 fps: %g %g", c30[68], c30[69]);
    /* Times no source should give (NaN, infinite, huge, reversed) touch no
     * frame outside the clip and never fault. */
    fg_phoneme bad[] = {ph("m", NAN, 0.1, FG_PH_CONSONANT),       ph("a", -INFINITY, INFINITY, FG_PH_VOWEL),
                        ph("b", 1e300, 2e300, FG_PH_CONSONANT),   ph("o", 0.5, 0.2, FG_PH_VOWEL),
                        ph("p", -1e300, -1e299, FG_PH_CONSONANT), ph(NULL, 0, 1, FG_PH_CONSONANT)};
    float gb[50], cb[50];
    fg_lipsync_guard(bad, 6, 100, 50, gb);
    fg_lipsync_closure(bad, 6, 100, 50, cb);
    int finite = 1;
    for (int f = 0; f < 50; f++) finite &= gb[f] >= 0 && gb[f] <= 1 && cb[f] >= 0 && cb[f] <= 1;
    CHECK(finite, "guard or closure out of [0, 1] for malformed times");
}

/* Vertical component of vertex v's displacement in shapes·weights. */
static double disp_y(const float *S, const float *wt, size_t J, size_t v) {
    double y = 0;
    for (size_t j = 0; j < J; j++) y += wt[j] * S[j * 3 * mesh.vertex_count + 3 * v + 1];
    return y;
}

/* Deform one marker-space shape (3K) into vs (3V). */
static void deform1(const float *ms, float *vs) { fg_deform_shapes(&w, ms, 1, NULL, 0, NULL, vs); }

/* An expression in marker space: a 6 degree jaw drop, the upper lip up
 * 3 mm, the lower lip down 2 mm, the corners 4 mm out, the brows up. */
static void expression_markers(const float *bases, float *ms) {
    size_t K = mesh.marker_count;
    for (size_t e = 0; e < 3 * K; e++)
        ms[e] = 6.0f * bases[FG_LIPSYNC_JAW * 3 * K + e] + 3.0f * bases[FG_LIPSYNC_UPPER_UP * 3 * K + e] +
                2.0f * bases[FG_LIPSYNC_LOWER_DOWN * 3 * K + e];
    for (size_t k = 0; k < K; k++) {
        if (mesh.marker_groups[k] == FG_MG_MOUTH_CORNER) ms[3 * k] += mesh.marker_pos[3 * k] > 0 ? 4.0f : -4.0f;
        if (mesh.marker_groups[k] == FG_MG_BROW) ms[3 * k + 1] += 5.0f;
    }
}

static void test_protection(void) {
    size_t V = mesh.vertex_count, D = 3 * V, K = mesh.marker_count;
    float *bases = malloc(FG_LIPSYNC_BASES * 3 * K * sizeof *bases), up[3];
    float *ms = malloc(2 * 3 * K * sizeof *ms), *S = malloc(2 * D * sizeof *S);
    CHECK(fg_lipsync_bases(&mesh, bases) == 0, "no articulations on the default head");
    fg_lipsync_up(&mesh, up);
    CHECK(up[1] == 1.0f, "up = (%g %g %g)", up[0], up[1], up[2]);
    uint32_t iu = mesh.feature_vertex[FG_FP_UPPER_LIP_INNER], il = mesh.feature_vertex[FG_FP_LOWER_LIP_INNER];
    uint32_t brow = mesh.feature_vertex[FG_FP_FOREHEAD], corner = mesh.feature_vertex[FG_FP_LEFT_MOUTH_CORNER];
    expression_markers(bases, ms);
    float coef[FG_LIPSYNC_BASES], *rb = malloc(FG_LIPSYNC_BASES * 3 * K * sizeof *rb);
    fg_lipsync_fit(&mesh, bases, ms, 1, NULL, NULL, 0, coef);
    CHECK(fabs(coef[0] - 6) < 1e-3 && fabs(coef[1] - 3) < 1e-3 && fabs(coef[2] - 2) < 1e-3, "fit %g %g %g", coef[0],
          coef[1], coef[2]);
    fg_lipsync_region_bases(&mesh, bases, -1, NULL, 0, rb);
    for (size_t e = 0; e < 3 * K; e++) { /* the protection shape: −Σ c_i B_i */
        double v = 0;
        for (int i = 0; i < FG_LIPSYNC_BASES; i++) v += coef[i] * rb[(size_t)i * 3 * K + e];
        ms[3 * K + e] = (float)v;
    }
    deform1(ms, S);
    deform1(ms + 3 * K, S + D);
    for (int k = 1; k <= 2; k++) { /* intensity */
        float plain[2] = {(float)k, 0}, guarded[2] = {(float)k, (float)k};
        double gap0 = disp_y(S, plain, 2, iu) - disp_y(S, plain, 2, il);
        double gap1 = disp_y(S, guarded, 2, iu) - disp_y(S, guarded, 2, il);
        printf("intensity %d: the expression opens the lips %.2f mm, %.4f mm under the guard\n", k, gap0, gap1);
        CHECK(gap0 > 8.0 * k, "the test expression opens only %.2f mm", gap0);
        CHECK(fabs(gap1) < 1e-3, "intensity %d: guarded opening %.4f mm", k, gap1);
        /* the rest of the face and the corners' sideways motion keep it all */
        CHECK(disp_y(S, guarded, 2, brow) == disp_y(S, plain, 2, brow), "the forehead moved");
        double x0 = k * S[3 * corner], x1 = k * S[3 * corner] + k * S[D + 3 * corner];
        CHECK(x0 > 2.0 && fabs(x1 - x0) < 1e-5, "corner sideways %g -> %g", x0, x1);
    }
    /* A region's bases keep only the region's markers, and its fit uses
     * only them: the subject's left half of the same expression fits the
     * same amounts. */
    float *keep = malloc(K * 2 * sizeof *keep);
    for (size_t k = 0; k < K; k++) {
        keep[2 * k] = fg_capture_layout()[k].pos[0] >= 0; /* region 0: the subject's left and the midline */
        keep[2 * k + 1] = 1;
    }
    int32_t region[1] = {0};
    fg_lipsync_region_bases(&mesh, bases, 0, keep, 2, rb);
    int outside = 0;
    for (size_t k = 0; k < K; k++)
        for (int i = 0; i < FG_LIPSYNC_BASES; i++)
            if (!keep[2 * k]) outside |= rb[(size_t)i * 3 * K + 3 * k + 1] != 0;
    CHECK(!outside, "a region's protection moves markers it does not keep");
    for (size_t k = 0; k < K; k++)
        if (!keep[2 * k]) ms[3 * k] = ms[3 * k + 1] = ms[3 * k + 2] = 0; /* as the mixer zeroes them */
    fg_lipsync_fit(&mesh, bases, ms, 1, region, keep, 2, coef);
    CHECK(fabs(coef[0] - 6) < 1e-3 && fabs(coef[1] - 3) < 1e-3 && fabs(coef[2] - 2) < 1e-3, "region fit %g %g %g",
          coef[0], coef[1], coef[2]);
    free(rb);
    free(keep);
    free(bases);
    free(ms);
    free(S);
}

static void test_contact(void) {
    size_t V = mesh.vertex_count, D = 3 * V, K = mesh.marker_count;
    float *bases = malloc(FG_LIPSYNC_BASES * 3 * K * sizeof *bases), *lift = malloc(3 * K * sizeof *lift), up[3];
    float *S = calloc(3 * D, sizeof *S);
    fg_lipsync_bases(&mesh, bases);
    fg_lipsync_up(&mesh, up);
    uint32_t pairs[2 * FG_LIPSYNC_PAIRS_MAX];
    size_t np = fg_lipsync_pairs(&mesh, up, pairs, FG_LIPSYNC_PAIRS_MAX);
    CHECK(np >= 10 && pairs[0] == mesh.feature_vertex[FG_FP_UPPER_LIP_INNER], "%zu contact pairs", np);
    uint32_t iu = mesh.feature_vertex[FG_FP_UPPER_LIP_INNER], il = mesh.feature_vertex[FG_FP_LOWER_LIP_INNER];
    /* one shape: the lower lip up (weight ~ mm), the upper lip still */
    for (size_t e = 0; e < 3 * K; e++) lift[e] = -bases[FG_LIPSYNC_LOWER_DOWN * 3 * K + e];
    deform1(lift, S);
    double unit = disp_y(S, (float[1]){1}, 1, il) - disp_y(S, (float[1]){1}, 1, iu);
    CHECK(unit > 0.5, "the lower lip rises %g per unit", unit);
    deform1(bases + FG_LIPSYNC_UPPER_UP * 3 * K, S + D);
    deform1(bases + FG_LIPSYNC_JAW * 3 * K, S + 2 * D);
    /* frames: open 2 mm, crossing 3 mm, crossing 8 mm, touching */
    float wt[4] = {(float)(-2 / unit), (float)(3 / unit), (float)(8 / unit), 0}, cw[8], closure[4] = {0, 0, 0, 0};
    fg_lipsync_contact_stats st;
    size_t n = fg_lipsync_contact(&mesh, pairs, 1, S, 1, wt, 4, S + D, S + 2 * D, up, closure, 1, cw, &st);
    CHECK(n == 2 && st.crossed == 2 && fabs(st.deepest - 8.0) < 1e-3, "%zu frames changed, deepest %g", n, st.deepest);
    CHECK(cw[0] == 0 && cw[1] == 0 && cw[6] == 0 && cw[7] == 0, "frames that do not cross moved");
    for (int f = 0; f < 4; f++) {
        float all[3] = {wt[f], cw[2 * f], cw[2 * f + 1]};
        double gap = disp_y(S, all, 3, iu) - disp_y(S, all, 3, il);
        CHECK(f == 0 ? fabs(gap - 2.0) < 1e-3 : fabs(gap) < 1e-3, "frame %d: gap %g", f, gap);
        CHECK(cw[2 * f] == 0, "frame %d: the upper lip, which did not move, moved by %g", f, cw[2 * f]);
    }
    /* without resolve_crossing the crossing stays */
    n = fg_lipsync_contact(&mesh, pairs, 1, S, 1, wt, 4, S + D, S + 2 * D, up, NULL, 0, cw, &st);
    CHECK(n == 0 && st.crossed == 0, "%zu frames changed with contact off", n);
    /* closure: the 2 mm opening closed where closure is 1, halved at 0.5 */
    float wt2[2] = {wt[0], wt[0]}, cl2[2] = {1, 0.5f}, cw2[4];
    n = fg_lipsync_contact(&mesh, pairs, 1, S, 1, wt2, 2, S + D, S + 2 * D, up, cl2, 1, cw2, &st);
    for (int f = 0; f < 2; f++) {
        float all[3] = {wt2[f], cw2[2 * f], cw2[2 * f + 1]};
        double gap = disp_y(S, all, 3, iu) - disp_y(S, all, 3, il);
        CHECK(fabs(gap - (f ? 1.0 : 0.0)) < 1e-3, "closure frame %d: gap %g", f, gap);
    }
    CHECK(n == 2 && st.closed == 2, "%zu frames closed", st.closed);
    free(bases);
    free(lift);
    free(S);
}

int main(void) {
    if (default_head(&hm, &mesh)) {
        fprintf(stderr, "cannot build the default head\n");
        return 1;
    }
    char err[256];
    if (fg_deform_build(&mesh, 1.0, FG_DEFORM_DEFAULT_P_MM, FG_DEFORM_DEFAULT_RADIUS_MM, FG_DEFORM_DEFAULT_FADE_MM, &w,
                        err, sizeof err)) {
        fprintf(stderr, "deform build: %s\n", err);
        return 1;
    }
    test_guard();
    test_protection();
    test_contact();
    fg_deform_free(&w);
    default_head_free(&hm, &mesh);
    TEST_DONE();
}
