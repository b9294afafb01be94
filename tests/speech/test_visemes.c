/* Unit tests: IPA classes, the viseme model, knot placement (paper §IV,
 * every class and edge case), knot merging and the natural cubic spline. */
#include "fg_capture_layout.h"
#include "fg_speech.h"
#include "fg_check.h"

#include <math.h>
#include <stdlib.h>

static fg_viseme_model model;

/* ---- IPA ---------------------------------------------------------- */

static void check_ipa(const char *sym, int cls, int v0, int v1) {
    fg_ipa_info in;
    fg_ipa_classify(sym, &in);
    if (in.cls != cls || in.viseme[0] != v0 || in.viseme[1] != v1) {
        fprintf(stderr, "ipa \"%s\": got class %d visemes %s,%s; expected %d %s,%s\n", sym, in.cls,
                fg_viseme_name(in.viseme[0]), fg_viseme_name(in.viseme[1]), cls, fg_viseme_name(v0),
                fg_viseme_name(v1));
        fg_check_failures++;
    }
}

static void test_ipa(void) {
    check_ipa("", FG_PH_PAUSE, FG_VIS_SIL, -1);
    check_ipa("h", FG_PH_H, -1, -1);
    check_ipa("ɦ", FG_PH_H, -1, -1);
    check_ipa("p", FG_PH_CONSONANT, FG_VIS_PP, -1);
    check_ipa("m", FG_PH_CONSONANT, FG_VIS_PP, -1);
    check_ipa("f", FG_PH_CONSONANT, FG_VIS_FF, -1);
    check_ipa("ð", FG_PH_CONSONANT, FG_VIS_TH, -1);
    check_ipa("tʃ", FG_PH_CONSONANT, FG_VIS_CH, -1);
    check_ipa("ts", FG_PH_CONSONANT, FG_VIS_SS, -1);
    check_ipa("kʰ", FG_PH_CONSONANT, FG_VIS_KK, -1);
    check_ipa("ɹ", FG_PH_CONSONANT, FG_VIS_RR, -1);
    check_ipa("ɑː", FG_PH_VOWEL, FG_VIS_AA, -1);
    check_ipa("ˈiː", FG_PH_VOWEL, FG_VIS_I, -1);
    check_ipa("ə", FG_PH_VOWEL, FG_VIS_E, -1);
    check_ipa("ɚ", FG_PH_VOWEL, FG_VIS_RR, -1);
    check_ipa("øː", FG_PH_VOWEL, FG_VIS_O, -1);
    check_ipa("ɛ̃", FG_PH_VOWEL, FG_VIS_E, -1);
    check_ipa("aɪ", FG_PH_DIPHTHONG, FG_VIS_AA, FG_VIS_I);
    check_ipa("eɪ", FG_PH_DIPHTHONG, FG_VIS_E, FG_VIS_I);
    check_ipa("oʊ", FG_PH_DIPHTHONG, FG_VIS_O, FG_VIS_U);
    check_ipa("aʊ", FG_PH_DIPHTHONG, FG_VIS_AA, FG_VIS_U);
    check_ipa("ɔɪ", FG_PH_DIPHTHONG, FG_VIS_O, FG_VIS_I);
    check_ipa("ɑːɹ", FG_PH_DIPHTHONG, FG_VIS_AA, FG_VIS_RR);
    check_ipa("a\xe2\x80\x8d\xc9\xaa", FG_PH_DIPHTHONG, FG_VIS_AA, FG_VIS_I); /* a U+200D ɪ */
    check_ipa("oː", FG_PH_VOWEL, FG_VIS_O, -1);
    fg_ipa_info in;
    fg_ipa_classify("\xe2\x98\x83", &in); /* ☃ */
    CHECK(in.known == 0 && in.cls == FG_PH_CONSONANT && in.viseme[0] == FG_VIS_DD);
    char buf[16];
    CHECK(fg_ipa_clean("a\xe2\x80\x8d\xc9\xaa", buf, sizeof buf) == 3);
    CHECK_STR(buf, "aɪ");
    CHECK_STR(fg_ipa_from_arpabet("AH0", 0), "ə");
    CHECK_STR(fg_ipa_from_arpabet("AH1", 0), "ʌ");
    CHECK_STR(fg_ipa_from_arpabet("AY2", 0), "aɪ");
    CHECK_STR(fg_ipa_from_arpabet("ER0", 0), "ɚ");
    CHECK_STR(fg_ipa_from_arpabet("Y", 0), "j");
    CHECK(fg_ipa_from_arpabet("y", 0) == NULL); /* IPA y stays IPA */
    CHECK_STR(fg_ipa_from_arpabet("hh", 1), "h");
    CHECK(fg_ipa_from_arpabet("ʃ", 1) == NULL);
    CHECK(fg_ipa_from_arpabet("XYZ", 0) == NULL);
}

/* ---- model -------------------------------------------------------- */

static void recon(const double *alpha, float *disp) {
    for (size_t j = 0; j < model.dim; j++) {
        double v = model.mean[j];
        for (int c = 0; c < FG_VISEME_PARAMS; c++) v += alpha[c] * model.basis[(size_t)c * model.dim + j];
        disp[j] = (float)v;
    }
}

static double lip_gap(const float *disp) {
    const fg_capture_marker *cm = fg_capture_layout();
    int u = fg_capture_find("upper_lip_c"), l = fg_capture_find("lower_lip_c");
    double d = 0;
    for (int c = 0; c < 3; c++) {
        double a = cm[u].pos[c] + disp[3 * u + c], b = cm[l].pos[c] + disp[3 * l + c];
        d += (a - b) * (a - b);
    }
    return sqrt(d);
}

/* Vertical opening between the mid-lip markers (upper y − lower y). */
static double lip_rise(const float *disp) {
    const fg_capture_marker *cm = fg_capture_layout();
    int u = fg_capture_find("upper_lip_c"), l = fg_capture_find("lower_lip_c");
    return (cm[u].pos[1] + disp[3 * u + 1]) - (cm[l].pos[1] + disp[3 * l + 1]);
}

static void test_model(void) {
    CHECK(model.marker_count == FG_CAPTURE_MARKER_COUNT);
    CHECK(model.dim == 3 * FG_CAPTURE_MARKER_COUNT);
    CHECK(model.samples == (size_t)FG_VIS_COUNT * FG_VISEME_DB_SAMPLES);
    printf("viseme model: %zu samples, variance covered by 6 parameters: %.4f %%\n", model.samples,
           100.0 * model.covered);
    CHECK(model.covered > 0.95 && model.covered <= 1.0);
    for (int i = 1; i < FG_VISEME_PARAMS; i++) CHECK(model.variance[i] <= model.variance[i - 1]);
    /* Lost markers never move. */
    const fg_capture_marker *cm = fg_capture_layout();
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++) {
        if (!cm[k].lost) continue;
        for (int c = 0; c < 3; c++) {
            CHECK(model.mean[3 * k + c] == 0.0f);
            for (int p = 0; p < FG_VISEME_PARAMS; p++) CHECK(model.basis[(size_t)p * model.dim + 3 * k + c] == 0.0f);
        }
    }
    float *d = malloc(model.dim * sizeof *d), *ref = malloc(model.dim * sizeof *ref);
    float pos[3 * FG_CAPTURE_MARKER_COUNT];
    uint8_t g[FG_CAPTURE_MARKER_COUNT], lost[FG_CAPTURE_MARKER_COUNT];
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++) {
        memcpy(&pos[3 * k], cm[k].pos, sizeof cm[k].pos);
        g[k] = (uint8_t)cm[k].group;
        lost[k] = (uint8_t)cm[k].lost;
    }
    /* Each canonical viseme is reproduced by its 6 α to within 1 mm. */
    for (int v = 0; v < FG_VIS_COUNT; v++) {
        fg_viseme_displace(fg_viseme_articulation(v), pos, g, lost, FG_CAPTURE_MARKER_COUNT, ref);
        recon(model.alpha[v], d);
        double worst = 0;
        for (size_t j = 0; j < model.dim; j++) worst = fmax(worst, fabs(d[j] - ref[j]));
        if (worst > 1.0) {
            fprintf(stderr, "viseme %s reconstructed with error %.3f mm\n", fg_viseme_name(v), worst);
            fg_check_failures++;
        }
    }
    /* Pause = neutral closed mouth: its α reproduces (almost) no motion. */
    recon(model.alpha[FG_VIS_SIL], d);
    for (size_t j = 0; j < model.dim; j++) CHECK(fabs(d[j]) < 0.5);
    double gap_rest = lip_gap(d);
    recon(model.alpha[FG_VIS_AA], d);
    double gap_aa = lip_gap(d);
    recon(model.alpha[FG_VIS_PP], d);
    double gap_pp = lip_gap(d), rise_pp = lip_rise(d);
    /* p b m close the lips as at rest, without pressing one past the
     * other (the deformed lips crossed by ~0.7 mm when the upper lip was
     * pressed down too). */
    double rise_rest = lip_rise((float[3 *FG_CAPTURE_MARKER_COUNT]){0});
    printf("PP vertical opening %.2f mm (rest %.2f)\n", rise_pp, rise_rest);
    CHECK(fabs(rise_pp - rise_rest) < 0.25);
    recon(model.alpha[FG_VIS_U], d);
    double gap_u = lip_gap(d);
    printf("lip marker gap (mm): rest %.2f, PP %.2f, aa %.2f, U %.2f\n", gap_rest, gap_pp, gap_aa, gap_u);
    CHECK(gap_aa > gap_rest + 12.0);
    CHECK(fabs(gap_pp - gap_rest) < 0.5);
    CHECK(gap_u > gap_pp && gap_u < gap_aa);
    /* Rounded U pulls the mouth corners in, I pushes them out. */
    int corner = fg_capture_find("mouth_corner_l");
    recon(model.alpha[FG_VIS_U], d);
    double xu = d[3 * corner];
    recon(model.alpha[FG_VIS_I], d);
    double xi = d[3 * corner];
    CHECK(xu < -3.0 && xi > 2.0);
    /* Determinism: the same model again, bit for bit. */
    fg_viseme_model m2;
    char err[256];
    CHECK(fg_viseme_model_default(&m2, err, sizeof err) == 0);
    CHECK(memcmp(m2.basis, model.basis, model.dim * FG_VISEME_PARAMS * sizeof(float)) == 0);
    CHECK(memcmp(m2.alpha, model.alpha, sizeof model.alpha) == 0);
    fg_viseme_model_free(&m2);
    /* The table the build generated is this model (the nodes use it). */
    fg_viseme_model pb;
    CHECK(fg_viseme_model_prebuilt(&pb, err, sizeof err) == 0);
    CHECK(pb.dim == model.dim && pb.marker_count == model.marker_count && pb.samples == model.samples);
    if (pb.dim == model.dim) {
        double worst = 0;
        for (size_t j = 0; j < model.dim; j++) worst = fmax(worst, fabs(pb.mean[j] - model.mean[j]));
        for (size_t j = 0; j < model.dim * FG_VISEME_PARAMS; j++)
            worst = fmax(worst, fabs(pb.basis[j] - model.basis[j]));
        for (int v = 0; v < FG_VIS_COUNT; v++)
            for (int c = 0; c < FG_VISEME_PARAMS; c++) worst = fmax(worst, fabs(pb.alpha[v][c] - model.alpha[v][c]));
        printf("prebuilt model vs built now: largest difference %.3g\n", worst);
        CHECK(worst < 1e-5);
        CHECK_NEAR(pb.covered, model.covered, 1e-9);
    }
    fg_viseme_model_free(&pb);
    free(d);
    free(ref);
}

/* ---- knots -------------------------------------------------------- */

typedef struct exp_knot {
    double t;
    int vis;
} exp_knot;

static void check_knots(const char *name, const fg_phoneme *ph, size_t n, double T, const exp_knot *e, size_t ne) {
    fg_viseme_knot k[64];
    size_t nk = fg_viseme_knots(ph, n, T, &model, k);
    int bad = nk != ne;
    for (size_t i = 0; !bad && i < nk; i++) {
        if (fabs(k[i].t - e[i].t) > 1e-12 || k[i].viseme != e[i].vis) bad = 1;
        if (!bad && e[i].vis >= 0)
            for (int c = 0; c < FG_VISEME_PARAMS; c++)
                if (fabs(k[i].alpha[c] - model.alpha[e[i].vis][c]) > 1e-9) bad = 1;
    }
    if (bad) {
        fprintf(stderr, "knots %s: got %zu:", name, nk);
        for (size_t i = 0; i < nk; i++) fprintf(stderr, " %.4f/%s", k[i].t, fg_viseme_name(k[i].viseme));
        fprintf(stderr, "\n  expected %zu:", ne);
        for (size_t i = 0; i < ne; i++) fprintf(stderr, " %.4f/%s", e[i].t, fg_viseme_name(e[i].vis));
        fprintf(stderr, "\n");
        fg_check_failures++;
    }
}

#define PH(sym, a, b, cls) \
    { sym, a, b, cls, 0 }
#define N(x) (sizeof(x) / sizeof((x)[0]))
enum { S = FG_VIS_SIL };

static void test_knots(void) {
    { /* pauses at both ends, a vowel between */
        fg_phoneme p[] = {PH("", 0, 0.2, 0), PH("ɑ", 0.2, 0.4, 1), PH("", 0.4, 0.6, 0)};
        exp_knot e[] = {{0, S}, {0.05, S}, {0.1, S}, {0.3, FG_VIS_AA}, {0.5, S}, {0.55, S}, {0.6, S}};
        check_knots("start/end pause", p, N(p), 0.6, e, N(e));
    }
    { /* no pause at the start or the end; a diphthong at Q1 and Q3 */
        fg_phoneme p[] = {PH("p", 0, 0.1, 3), PH("aɪ", 0.1, 0.5, 2)};
        exp_knot e[] = {{0.05, FG_VIS_PP}, {0.2, FG_VIS_AA}, {0.4, FG_VIS_I}};
        check_knots("no pauses", p, N(p), 0.5, e, N(e));
    }
    { /* two pauses in a row: the second is a middle pause */
        fg_phoneme p[] = {PH("", 0, 0.2, 0), PH("", 0.2, 0.4, 0), PH("i", 0.4, 0.6, 1), PH("", 0.6, 0.8, 0)};
        exp_knot e[] = {{0, S},    {0.05, S},       {0.1, S}, {0.25, S}, {0.3, S},
                        {0.35, S}, {0.5, FG_VIS_I}, {0.7, S}, {0.75, S}, {0.8, S}};
        check_knots("two pauses", p, N(p), 0.8, e, N(e));
    }
    { /* middle pause: Q1, Q2, Q3 */
        fg_phoneme p[] = {PH("m", 0, 0.2, 3), PH("", 0.2, 0.6, 0), PH("u", 0.6, 0.8, 1)};
        exp_knot e[] = {{0.1, FG_VIS_PP}, {0.3, S}, {0.4, S}, {0.5, S}, {0.7, FG_VIS_U}};
        check_knots("middle pause", p, N(p), 0.8, e, N(e));
    }
    { /* zero-length phoneme: its knot sits on the boundary */
        fg_phoneme p[] = {PH("ɑ", 0, 0.2, 1), PH("t", 0.2, 0.2, 3), PH("i", 0.2, 0.4, 1)};
        exp_knot e[] = {{0.1, FG_VIS_AA}, {0.2, FG_VIS_DD}, {0.3, FG_VIS_I}};
        check_knots("zero-length phoneme", p, N(p), 0.4, e, N(e));
    }
    { /* zero-length end pause: Q2 = Q3 = T merge into one knot */
        fg_phoneme p[] = {PH("i", 0, 0.4, 1), PH("", 0.4, 0.4, 0)};
        exp_knot e[] = {{0.2, FG_VIS_I}, {0.4, S}};
        check_knots("zero-length end pause", p, N(p), 0.4, e, N(e));
    }
    { /* /h/ first and /h/ last: no knots */
        fg_phoneme p[] = {PH("h", 0, 0.1, 4), PH("ɛ", 0.1, 0.3, 1)};
        exp_knot e[] = {{0.2, FG_VIS_E}};
        check_knots("h first", p, N(p), 0.3, e, N(e));
        fg_phoneme q[] = {PH("ɛ", 0, 0.2, 1), PH("h", 0.2, 0.3, 4)};
        exp_knot f[] = {{0.1, FG_VIS_E}};
        check_knots("h last", q, N(q), 0.3, f, N(f));
        fg_phoneme r[] = {PH("", 0, 0.2, 0), PH("h", 0.2, 0.3, 4), PH("ɛ", 0.3, 0.5, 1)};
        exp_knot g[] = {{0, S}, {0.05, S}, {0.1, S}, {0.4, FG_VIS_E}};
        check_knots("pause then h", r, N(r), 0.5, g, N(g));
    }
    { /* one-phoneme utterances */
        fg_phoneme p[] = {PH("o", 0, 0.5, 1)};
        exp_knot e[] = {{0.25, FG_VIS_O}};
        check_knots("one vowel", p, N(p), 0.5, e, N(e));
        fg_phoneme q[] = {PH("", 0, 0.4, 0)};
        exp_knot f[] = {{0, S}, {0.1, S}, {0.2, S}, {0.3, S}, {0.4, S}};
        check_knots("one pause", q, N(q), 0.4, f, N(f));
        fg_phoneme r[] = {PH("h", 0, 0.4, 4)};
        check_knots("one h", r, N(r), 0.4, NULL, 0);
    }
    { /* a diphthong next to pauses */
        fg_phoneme p[] = {PH("", 0, 0.2, 0), PH("oʊ", 0.2, 0.6, 2), PH("", 0.6, 0.8, 0)};
        exp_knot e[] = {{0, S}, {0.05, S}, {0.1, S}, {0.3, FG_VIS_O}, {0.5, FG_VIS_U}, {0.7, S}, {0.75, S}, {0.8, S}};
        check_knots("diphthong between pauses", p, N(p), 0.8, e, N(e));
    }
    { /* coincident knots of different visemes merge: mean time, mean α */
        fg_phoneme p[] = {PH("ɑ", 0, 0.2, 1), PH("m", 0.2, 0.2, 3), PH("u", 0.2, 0.2005, 1), PH("i", 0.2005, 0.4, 1)};
        fg_viseme_knot k[16];
        size_t nk = fg_viseme_knots(p, N(p), 0.4, &model, k);
        CHECK(nk == 3);
        if (nk == 3) {
            CHECK_NEAR(k[1].t, (0.2 + 0.20025) / 2, 1e-12); /* m at 0.2, u at 0.20025: 0.25 ms apart */
            CHECK(k[1].viseme == -1);
            for (int c = 0; c < FG_VISEME_PARAMS; c++)
                CHECK_NEAR(k[1].alpha[c], 0.5 * (model.alpha[FG_VIS_PP][c] + model.alpha[FG_VIS_U][c]), 1e-12);
        }
        /* knots 2 ms apart stay separate */
        fg_viseme_knot q[3] = {
            {0.1, 1, {1, 0, 0, 0, 0, 0}}, {0.102, 2, {3, 0, 0, 0, 0, 0}}, {0.1025, 2, {5, 0, 0, 0, 0, 0}}};
        CHECK(fg_viseme_knots_merge(q, 3, FG_VISEME_KNOT_EPS) == 2);
        CHECK_NEAR(q[1].alpha[0], 4.0, 1e-12);
        CHECK(q[1].viseme == 2);
    }
    { /* espeak's class wins over the symbol: a "vowel" aɪ gets one knot */
        fg_phoneme p[] = {PH("aɪ", 0, 0.4, 1)};
        exp_knot e[] = {{0.2, FG_VIS_AA}};
        check_knots("class from the phoneme", p, N(p), 0.4, e, N(e));
    }
}

/* ---- spline ------------------------------------------------------- */

static void test_spline(void) {
    /* A sentence-like sequence on a 10 ms grid: every knot lands on a frame. */
    fg_phoneme p[] = {PH("", 0, 0.2, 0),     PH("p", 0.2, 0.28, 3),  PH("ɑ", 0.28, 0.44, 1),
                      PH("h", 0.44, 0.5, 4), PH("aɪ", 0.5, 0.74, 2), PH("s", 0.74, 0.86, 3),
                      PH("", 0.86, 1.06, 0), PH("u", 1.06, 1.26, 1), PH("", 1.26, 1.5, 0)};
    fg_viseme_knot k[64];
    size_t nk = fg_viseme_knots(p, N(p), 1.5, &model, k);
    size_t frames = 151;
    float *a = malloc(frames * FG_VISEME_PARAMS * sizeof *a);
    CHECK(fg_viseme_spline_eval(k, nk, &model, 100.0, frames, a) == 0);
    for (size_t i = 0; i < nk; i++) {
        long f = lround(k[i].t * 100.0);
        CHECK_NEAR(f / 100.0, k[i].t, 1e-9);
        for (int c = 0; c < FG_VISEME_PARAMS; c++)
            CHECK_NEAR(a[f * FG_VISEME_PARAMS + c], k[i].alpha[c], 1e-3 * (1 + fabs(k[i].alpha[c])));
    }
    /* Smooth (C1) at an interior knot: left and right slopes agree. */
    long f = lround(k[4].t * 100.0);
    double sl = a[f * FG_VISEME_PARAMS] - a[(f - 1) * FG_VISEME_PARAMS];
    double sr = a[(f + 1) * FG_VISEME_PARAMS] - a[f * FG_VISEME_PARAMS];
    CHECK_NEAR(sl, sr, 0.05 * (fabs(sl) + fabs(sr)) + 0.5);
    free(a);

    /* Collinear knots: the natural spline is the line itself. */
    fg_viseme_knot lin[5];
    for (int i = 0; i < 5; i++) {
        lin[i].t = 0.1 * i + (i == 2 ? 0.03 : 0);
        lin[i].viseme = 0;
        for (int c = 0; c < FG_VISEME_PARAMS; c++) lin[i].alpha[c] = 2.0 + (c + 1) * lin[i].t;
    }
    float b[41 * FG_VISEME_PARAMS];
    CHECK(fg_viseme_spline_eval(lin, 5, &model, 100.0, 41, b) == 0);
    for (int fr = 0; fr <= 40; fr++)
        for (int c = 0; c < FG_VISEME_PARAMS; c++)
            CHECK_NEAR(b[fr * FG_VISEME_PARAMS + c], 2.0 + (c + 1) * fr / 100.0, 1e-5);

    /* Known values: natural spline through (0,0) (1,1) (2,0): M1 = -3,
     * S(0.5) = 0.6875.  Held outside: before 0 → 0, after 2 → 0. */
    fg_viseme_knot three[3] = {{0.5, 0, {0}}, {1.5, 0, {1}}, {2.5, 0, {0}}};
    float c3[301 * FG_VISEME_PARAMS];
    CHECK(fg_viseme_spline_eval(three, 3, &model, 100.0, 301, c3) == 0);
    CHECK_NEAR(c3[100 * FG_VISEME_PARAMS], 0.6875, 1e-6);
    CHECK_NEAR(c3[200 * FG_VISEME_PARAMS], 0.6875, 1e-6);
    CHECK_NEAR(c3[150 * FG_VISEME_PARAMS], 1.0, 1e-6);
    CHECK(c3[0] == 0.0f && c3[10 * FG_VISEME_PARAMS] == 0.0f && c3[300 * FG_VISEME_PARAMS] == 0.0f);

    /* One knot: constant; none: the pause α. */
    float d[10 * FG_VISEME_PARAMS];
    CHECK(fg_viseme_spline_eval(three + 1, 1, &model, 100.0, 10, d) == 0);
    for (int i = 0; i < 10; i++) CHECK(d[i * FG_VISEME_PARAMS] == 1.0f);
    CHECK(fg_viseme_spline_eval(NULL, 0, &model, 100.0, 10, d) == 0);
    for (int i = 0; i < 10; i++)
        for (int c = 0; c < FG_VISEME_PARAMS; c++)
            CHECK(d[i * FG_VISEME_PARAMS + c] == (float)model.alpha[FG_VIS_SIL][c]);
    CHECK(fg_viseme_spline_eval(NULL, 0, &model, 0.0, 10, d) == -1);
}

int main(int argc, char **argv) {
    char err[256];
    const char *what = argc > 1 ? argv[1] : "all";
    if (fg_viseme_model_default(&model, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    if (!strcmp(what, "ipa") || !strcmp(what, "all")) test_ipa();
    if (!strcmp(what, "model") || !strcmp(what, "all")) test_model();
    if (!strcmp(what, "knots") || !strcmp(what, "all")) test_knots();
    if (!strcmp(what, "spline") || !strcmp(what, "all")) test_spline();
    fg_viseme_model_free(&model);
    TEST_DONE();
}
