/* Processing recovers what the simulation put in (a small warp-timed
 * session): the phoneme-by-phoneme time warp within one frame of the known
 * warp, head motion removed to within marker noise, pure expression
 * correlated > 0.9 with the injected action-unit motion; then `db check`. */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>

#include "fg_au.h"
#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_check.h"

/* Take time τ whose neutral time is t, from the sampled truth map. */
static double invert_map(const double *tm, size_t F, double fps, double t) {
    if (t <= tm[0]) return 0;
    for (size_t f = 1; f < F; f++)
        if (tm[f] >= t) return ((double)(f - 1) + (t - tm[f - 1]) / (tm[f] - tm[f - 1])) / fps;
    return (double)(F - 1) / fps;
}

static void line(void *ctx, const char *l) {
    (void)ctx;
    fprintf(stderr, "check: %s\n", l);
}

static void run(int timing, const char *dir) {
    char path[512];
    snprintf(path, sizeof path, "%s/sim-%d.db", dir, timing);
    remove(path);
    fg_esim_opts o;
    fg_esim_defaults(&o);
    o.sentences = 4;
    o.seed = 3;
    o.timing = timing;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_esim_run(path, &o, err, sizeof err) == 0, "simulate: %s", err);
    fg_ebuild_report rep;
    REQUIRE(fg_ebuild_run(path, NULL, &rep, err, sizeof err) == 0, "build: %s", err);
    for (int e = 1; e < FG_EMOTION_COUNT; e++)
        printf("timing %d %-9s covered %.1f %% (%zu takes)\n", timing, fg_emotion_names[e], 100 * rep.covered[e],
               rep.takes_used[e]);
    fg_edb *db;
    REQUIRE(fg_edb_open(path, 1, &db, err, sizeof err) == 0, "%s", err);
    fg_edb_markers m;
    REQUIRE(fg_edb_get_markers(db, &m, err, sizeof err) == 0, "%s", err);
    size_t K = m.count, D = 3 * K;
    CHECK(K == 103, "markers %zu", K);
    float *ref = malloc(D * sizeof *ref), *fields = malloc((size_t)FG_AU_CHANNELS * D * sizeof *fields);
    int64_t rt;
    size_t rf;
    REQUIRE(fg_edb_get_reference(db, &rt, &rf, ref, K, err, sizeof err) == 0, "%s", err);
    fg_au_fields(m.pos, m.groups, m.lost, K, fields);
    uint8_t *stable = calloc(K, 1);
    fg_au_stable_markers(m.pos, m.groups, m.lost, K, stable);
    fg_edb_take *takes;
    size_t n;
    REQUIRE(fg_edb_list_takes(db, -1, &takes, &n, err, sizeof err) == 0, "%s", err);
    CHECK(n == 4 * 7, "takes %zu", n);
    double worst_warp = 0, worst_inner = 0, worst_corr = 1, worst_corr5 = 1, head_se = 0, noise_se = 0;
    size_t head_n = 0;
    double kn[4096], kt[4096];
    for (size_t i = 0; i < n; i++) {
        fg_edb_take *t = &takes[i];
        float *raw, *au, *head;
        double *tm;
        REQUIRE(fg_edb_get_take_blob(db, "raw_frames", t->id, t->frames * D, &raw, err, sizeof err) == 0, "%s", err);
        REQUIRE(fg_edb_get_truth(db, t->id, t->frames, FG_AU_CHANNELS, &tm, &au, &head, err, sizeof err) == 0, "%s",
                err);
        /* Head motion: aligned frames against the truth's inverse head pose. */
        float *al = malloc(t->frames * D * sizeof *al);
        REQUIRE(fg_ebuild_align(raw, t->frames, K, ref, stable, m.lost, al, "test", err, sizeof err) == 0, "%s", err);
        for (size_t f = 0; f < t->frames; f++) {
            const float *R = head + f * 12, *tr = R + 9;
            for (size_t k = 0; k < K; k++) {
                if (m.lost[k]) {
                    CHECK(raw[f * D + 3 * k] != raw[f * D + 3 * k], "lost marker not NaN");
                    continue;
                }
                const float *p = raw + f * D + 3 * k;
                double q[3], d[3] = {p[0] - tr[0], p[1] - tr[1], p[2] - tr[2]};
                for (int r = 0; r < 3; r++) q[r] = R[r] * d[0] + R[3 + r] * d[1] + R[6 + r] * d[2];
                for (int r = 0; r < 3; r++) {
                    double e = al[f * D + 3 * k + r] - q[r];
                    head_se += e * e;
                }
                head_n++;
            }
        }
        free(al);
        if (t->emotion != 0) {
            const fg_edb_take *nt = NULL;
            for (size_t j = 0; j < n; j++)
                if (takes[j].emotion == 0 && takes[j].sentence_id == t->sentence_id) nt = &takes[j];
            REQUIRE(nt, "no neutral take");
            double Tn = nt->phones[nt->phone_count - 1].end, Tt = t->phones[t->phone_count - 1].end;
            size_t nk = fg_ebuild_time_knots(nt->phones, nt->phone_count, Tn, t->phones, t->phone_count, Tt, kn, kt);
            float *pure, *coef;
            REQUIRE(fg_edb_get_take_blob(db, "pure", t->id, nt->frames * D, &pure, err, sizeof err) == 0, "%s", err);
            REQUIRE(fg_edb_get_take_blob(db, "coeffs", t->id, nt->frames * FG_EDB_PCA_DIMS, &coef, err, sizeof err) ==
                        0,
                    "%s", err);
            fg_edb_model mdl;
            REQUIRE(fg_edb_get_model(db, t->emotion, &mdl, err, sizeof err) == 0, "%s", err);
            double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, cnt = 0, sz = 0, szz = 0, sxz = 0;
            for (size_t f = 0; f < nt->frames; f++) {
                double tn = (double)f / nt->fps;
                double est = fg_ebuild_time_eval(kn, kt, nk, tn);
                double tru = timing == FG_ESIM_TIMING_WARP ? invert_map(tm, t->frames, t->fps, tn) : est;
                double ef = fabs(est - tru) * t->fps;
                /* Inside the speech (between the first and the last phoneme
                 * boundary) the map is pinned by boundaries on both sides;
                 * in the leading/trailing pause only by one. */
                if (nk > 3 && tn >= kn[1] && tn <= kn[nk - 2] && ef > worst_inner) worst_inner = ef;
                if (ef > worst_warp) {
                    worst_warp = ef;
                    if (getenv("FG_TEST_VERBOSE")) {
                        size_t q = 0;
                        while (q + 1 < nk && kn[q + 1] < tn) q++;
                        printf(
                            "warp error %.3f frames: take %lld t %.3f s between knots %.3f and %.3f (of %zu; T %.3f)\n",
                            ef, (long long)t->id, tn, kn[q], q + 1 < nk ? kn[q + 1] : -1.0, nk, Tn);
                    }
                }
                /* Injected expression at the true take time. */
                double x = tru * t->fps;
                size_t f0 = (size_t)x;
                if (f0 + 1 >= t->frames) f0 = t->frames - 2;
                double a = x - (double)f0;
                for (size_t d = 0; d < D; d++) {
                    if (m.lost[d / 3]) continue;
                    double v = 0;
                    for (int c = 0; c < FG_AU_CHANNELS; c++)
                        v += ((1 - a) * au[f0 * FG_AU_CHANNELS + c] + a * au[(f0 + 1) * FG_AU_CHANNELS + c]) *
                             fields[(size_t)c * D + d];
                    double y = pure[f * D + d], z = mdl.mean[d];
                    for (int q = 0; q < FG_EDB_PCA_DIMS; q++)
                        z += coef[f * FG_EDB_PCA_DIMS + q] * mdl.basis[(size_t)q * D + d];
                    sx += v;
                    sy += y;
                    sxx += v * v;
                    syy += y * y;
                    sxy += v * y;
                    cnt++;
                    sz += z;
                    szz += z * z;
                    sxz += v * z;
                }
            }
            double cov = sxy / cnt - sx / cnt * sy / cnt, vx = sxx / cnt - sx / cnt * sx / cnt,
                   vy = syy / cnt - sy / cnt * sy / cnt;
            double corr = cov / sqrt(vx * vy);
            double corr5 = (sxz / cnt - sx / cnt * sz / cnt) / sqrt(vx * (szz / cnt - sz / cnt * sz / cnt));
            if (corr < worst_corr) worst_corr = corr;
            if (corr5 < worst_corr5) worst_corr5 = corr5;
            if (getenv("FG_TEST_VERBOSE"))
                printf("take %lld %s corr %.3f (5 PCs %.3f) truth sd %.3f pure sd %.3f\n", (long long)t->id,
                       fg_emotion_names[t->emotion], corr, corr5, sqrt(vx), sqrt(vy));
            free(pure);
            free(coef);
            fg_edb_model_free(&mdl);
        }
        free(raw);
        free(au);
        free(head);
        free(tm);
    }
    noise_se = 3 * o.noise_mm * o.noise_mm;
    double head_rms = sqrt(head_se / (double)head_n);
    printf("timing %d: worst warp error %.3f frames (%.3f inside the speech), worst correlation %.3f (5-PC "
           "reconstruction %.3f), head residual %.3f mm (noise %.3f mm)\n",
           timing, worst_warp, worst_inner, worst_corr, worst_corr5, head_rms, sqrt(noise_se));
    if (timing == FG_ESIM_TIMING_WARP) {
        CHECK(worst_warp < 1.0, "time warp error %.3f frames", worst_warp);
        CHECK(worst_inner < 0.5, "time warp error inside the speech %.3f frames", worst_inner);
    }
    CHECK(worst_corr > 0.9, "pure expression correlation %.3f", worst_corr);
    CHECK(worst_corr5 > 0.9, "5-PC reconstruction correlation %.3f", worst_corr5);
    CHECK(head_rms < sqrt(noise_se), "head residual %.3f mm above the marker noise %.3f mm", head_rms, sqrt(noise_se));
    /* The emotions read clearly and plausibly: the average displacement
     * (the PCA mean) at the key markers, in mm on the subject's left,
     * against real facial motion (a broad smile moves the lip corners
     * 5-10 mm up and out, AU4 lowers the brows 4-8 mm, surprise lifts them
     * up to about a centimetre...). */
    if (timing == FG_ESIM_TIMING_RATE) {
        static const struct {
            int e;
            const char *marker;
            int axis;
            double lo, hi;
        } want[] = {
            {1, "mouth_corner_l", 0, 3, 8},     {1, "mouth_corner_l", 1, 3, 8},   /* happy: AU12 up and out */
            {1, "cheek_l_3", 1, -1, 3},                                           /* AU6 cheek raise      */
            {2, "brow_l_1", 1, 1.5, 6},         {2, "mouth_corner_l", 1, -8, -3}, /* sad: AU1, AU15       */
            {3, "brow_l_1", 1, -8, -3},         {3, "brow_l_1", 0, -5, -1.5},     /* angry: AU4 down, in  */
            {4, "eyelid_upper_l_1", 1, 1.5, 5}, {4, "mouth_corner_l", 0, 2, 8},   /* fear: AU5, AU20      */
            {5, "brow_l_1", 1, 3, 11},          {5, "chin_c_2", 1, -10, -3},      /* surprised: AU1+2, 26 */
            {6, "nose_l_2", 1, 1.5, 6},         {6, "upper_lip_l_1", 1, 1.5, 6},  /* disgusted: AU9       */
        };
        for (size_t w = 0; w < sizeof want / sizeof want[0]; w++) {
            fg_edb_model mdl;
            REQUIRE(fg_edb_get_model(db, want[w].e, &mdl, err, sizeof err) == 0, "%s", err);
            int k = -1;
            for (size_t q = 0; q < K; q++)
                if (strcmp(m.names[q], want[w].marker) == 0) k = (int)q;
            REQUIRE(k >= 0, "no marker %s", want[w].marker);
            double v = mdl.mean[3 * k + want[w].axis];
            printf("%-9s %-16s %c %+6.2f mm (expected %g..%g)\n", fg_emotion_names[want[w].e], want[w].marker,
                   "xyz"[want[w].axis], v, want[w].lo, want[w].hi);
            CHECK(v >= want[w].lo && v <= want[w].hi, "%s: %s %c moves %.2f mm on average, expected %g..%g",
                  fg_emotion_names[want[w].e], want[w].marker, "xyz"[want[w].axis], v, want[w].lo, want[w].hi);
            CHECK(mdl.covered > 0.75, "%s: 5 PCs cover %.1f %%", fg_emotion_names[want[w].e], 100 * mdl.covered);
            fg_edb_model_free(&mdl);
        }
    }
    fg_edb_takes_free(takes, n);
    fg_edb_markers_free(&m);
    free(ref);
    free(fields);
    free(stable);
    fg_edb_close(db);
    char cerr[FG_EMSG_LEN] = "";
    int problems = fg_edb_check(path, line, NULL, cerr, sizeof cerr);
    CHECK(problems == 0, "db check: %d problems %s", problems, cerr);
    remove(path);
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : ".";
    setvbuf(stdout, NULL, _IONBF, 0);
    printf("pipeline test in %s\n", dir);
    run(FG_ESIM_TIMING_WARP, dir);
    run(FG_ESIM_TIMING_RATE, dir);
    TEST_DONE();
}
