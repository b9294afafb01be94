/* Intensity curve edits: each op's JSON, the clamps, the refusals with
 * their reasons, sampling; then on graphs/demo.json through the document:
 * the plan still builds and undo gives the text back byte for byte. */
#include <math.h>

#include "edits_test.h"
#include "fe_curve_edit.h"

#define KEYS "{\"keys\":[[0,0.4],[0.8,1],[2,1],[3,0.6]],\"interp\":\"monotone\"}"

static void test_keys(void) {
    char why[256] = "";
    cJSON *c = J(KEYS);
    size_t at = 99;
    CHECK_JSON(fe_curve_add_key(c, 0.4, 3.5, &at, why, sizeof why),
               "{\"keys\":[[0,0.4],[0.4,2],[0.8,1],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    CHECK(at == 1);
    CHECK_JSON(fe_curve_add_key(c, 4, -1, &at, why, sizeof why),
               "{\"keys\":[[0,0.4],[0.8,1],[2,1],[3,0.6],[4,0]],\"interp\":\"monotone\"}");
    CHECK(at == 4);
    CHECK_REFUSED(fe_curve_add_key(c, 0.8, 0.5, NULL, why, sizeof why), why, "already lies at 0.8");
    CHECK_REFUSED(fe_curve_add_key(c, 0.8000005, 0.5, NULL, why, sizeof why), why, "already");
    CHECK_REFUSED(fe_curve_add_key(c, NAN, 0.5, NULL, why, sizeof why), why, "finite");

    /* Moves stay between the neighbours, 2 us away, values in [0, 2]. */
    CHECK_JSON(fe_curve_move_key(c, 1, 5, -1, why, sizeof why),
               "{\"keys\":[[0,0.4],[1.999998,0],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    CHECK_JSON(fe_curve_move_key(c, 1, 0.1234567, 1.5, why, sizeof why),
               "{\"keys\":[[0,0.4],[0.123457,1.5],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    CHECK_JSON(fe_curve_move_key(c, 0, -2, 9, why, sizeof why),
               "{\"keys\":[[-2,2],[0.8,1],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    CHECK_JSON(fe_curve_move_key(c, 3, 1e9, 1, why, sizeof why),
               "{\"keys\":[[0,0.4],[0.8,1],[2,1],[1000000,1]],\"interp\":\"monotone\"}");
    CHECK_REFUSED(fe_curve_move_key(c, 4, 1, 1, why, sizeof why), why, "no key 4");

    CHECK_JSON(fe_curve_remove_key(c, 0, why, sizeof why),
               "{\"keys\":[[0.8,1],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    cJSON *one = J("{\"keys\":[[1,0.5]]}");
    CHECK_REFUSED(fe_curve_remove_key(one, 0, why, sizeof why), why, "at least one key");
    CHECK_JSON(fe_curve_add_key(one, 0, 1, NULL, why, sizeof why), "{\"keys\":[[0,1],[1,0.5]]}");
    cJSON_Delete(one);

    CHECK_JSON(fe_curve_set_interp(c, "step", why, sizeof why),
               "{\"keys\":[[0,0.4],[0.8,1],[2,1],[3,0.6]],\"interp\":\"step\"}");
    CHECK_REFUSED(fe_curve_set_interp(c, "cubic", why, sizeof why), why, "unknown interpolation \"cubic\"");
    cJSON *gen = J("{\"generator\":\"constant\",\"value\":1}");
    CHECK_REFUSED(fe_curve_set_interp(gen, "step", why, sizeof why), why, "switch it to keys first");
    CHECK_REFUSED(fe_curve_add_key(gen, 1, 1, NULL, why, sizeof why), why, "not keys");
    cJSON_Delete(gen);
    cJSON *bad = J("{\"keys\":[[1,0.5],[0.5,1]]}");
    CHECK_REFUSED(fe_curve_add_key(bad, 2, 1, NULL, why, sizeof why), why, "curve.keys[1][0]");
    cJSON_Delete(bad);

    CHECK(fe_curve_key_count(c) == 4);
    double t, v;
    CHECK(fe_curve_key(c, 1, &t, &v) == 0 && t == 0.8 && v == 1);
    CHECK(fe_curve_key(c, 4, &t, &v) == -1);
    CHECK(fe_curve_kind(c, why, sizeof why) == FG_CURVE_KEYS);
    cJSON_Delete(c);
}

/* max |a - b| over n samples of [0, duration]. */
static double curve_distance(const cJSON *a, const cJSON *b, double duration) {
    enum { N = 601 };
    float sa[N], sb[N];
    char why[256];
    if (fe_curve_sample(a, duration, N, sa, why, sizeof why) || fe_curve_sample(b, duration, N, sb, why, sizeof why))
        return INFINITY;
    double worst = 0;
    for (int i = 0; i < N; i++) worst = fmax(worst, fabs((double)sa[i] - sb[i]));
    return worst;
}

static void test_generators(void) {
    char why[256] = "";
    cJSON *c = J(KEYS);
    CHECK_JSON(fe_curve_to_generator(c, "ease_in_out", why, sizeof why),
               "{\"generator\":\"ease_in_out\",\"from\":0.4,\"to\":0.6,\"start\":0,\"duration\":3}");
    CHECK_JSON(fe_curve_to_generator(c, "constant", why, sizeof why), "{\"generator\":\"constant\",\"value\":0.75}");
    CHECK_JSON(fe_curve_to_generator(c, "pulse", why, sizeof why),
               "{\"generator\":\"pulse\",\"low\":0.4,\"high\":1,\"period\":2,\"duty\":0.5,\"ramp\":0.2}");
    CHECK_JSON(
        fe_curve_to_generator(c, "random_walk", why, sizeof why),
        "{\"generator\":\"random_walk\",\"seed\":1,\"mean\":0.75,\"sigma\":0.15,\"step\":0.5,\"min\":0.4,\"max\":1}");
    CHECK_REFUSED(fe_curve_to_generator(c, "sine", why, sizeof why), why, "unknown generator \"sine\"");
    cJSON_Delete(c);

    /* Back to keys: few keys, and the curve does not jump. */
    const char *gens[] = {
        "{\"generator\":\"ease_in_out\",\"from\":0.2,\"to\":1,\"start\":0.2,\"duration\":1.2}",
        "{\"generator\":\"pulse\",\"low\":0,\"high\":1,\"period\":2,\"duty\":0.5,\"ramp\":0.2}",
        "{\"generator\":\"random_walk\",\"seed\":4,\"mean\":0.8,\"sigma\":0.2,\"step\":0.5,\"min\":0.4,\"max\":1}",
    };
    for (size_t i = 0; i < sizeof gens / sizeof gens[0]; i++) {
        cJSON *g = J(gens[i]);
        cJSON *k = fe_curve_to_keys(g, 3.0, why, sizeof why);
        CHECK(k != NULL);
        size_t n = fe_curve_key_count(k);
        CHECK(n >= 3 && n <= FE_CURVE_MAX_SAMPLED_KEYS);
        double d = curve_distance(g, k, 3.0);
        if (d > 0.0101) fprintf(stderr, "generator %zu: keys are %g away\n", i, d);
        CHECK(d <= 0.0101);
        cJSON_Delete(k), cJSON_Delete(g);
    }
    /* A long random walk needs more than 64 keys at 0.01: the tolerance widens. */
    cJSON *walk = J(gens[2]);
    cJSON *k = fe_curve_to_keys(walk, 120.0, why, sizeof why);
    CHECK(k && fe_curve_key_count(k) <= FE_CURVE_MAX_SAMPLED_KEYS);
    cJSON_Delete(k), cJSON_Delete(walk);
    cJSON *flat = J("0.7");
    CHECK_JSON(fe_curve_to_keys(flat, 3, why, sizeof why), "{\"keys\":[[0,0.7]],\"interp\":\"linear\"}");
    CHECK_JSON(fe_curve_set_generator_param(flat, "value", 1.25, why, sizeof why),
               "{\"generator\":\"constant\",\"value\":1.25}");
    cJSON_Delete(flat);

    /* Params: clamped to their range; the walk keeps min <= mean <= max. */
    cJSON *w = J(gens[2]);
    CHECK_JSON(
        fe_curve_set_generator_param(w, "min", 0.9, why, sizeof why),
        "{\"generator\":\"random_walk\",\"seed\":4,\"mean\":0.9,\"sigma\":0.2,\"step\":0.5,\"min\":0.9,\"max\":1}");
    CHECK_JSON(
        fe_curve_set_generator_param(w, "mean", 1.5, why, sizeof why),
        "{\"generator\":\"random_walk\",\"seed\":4,\"mean\":1.5,\"sigma\":0.2,\"step\":0.5,\"min\":0.4,\"max\":1.5}");
    CHECK_JSON(
        fe_curve_set_generator_param(w, "max", 0.1, why, sizeof why),
        "{\"generator\":\"random_walk\",\"seed\":4,\"mean\":0.1,\"sigma\":0.2,\"step\":0.5,\"min\":0.1,\"max\":0.1}");
    CHECK_JSON(
        fe_curve_set_generator_param(w, "seed", 7.8, why, sizeof why),
        "{\"generator\":\"random_walk\",\"seed\":7,\"mean\":0.8,\"sigma\":0.2,\"step\":0.5,\"min\":0.4,\"max\":1}");
    CHECK_REFUSED(fe_curve_set_generator_param(w, "period", 1, why, sizeof why), why, "has no param \"period\"");
    cJSON_Delete(w);
    cJSON *p = J(gens[1]);
    CHECK_JSON(fe_curve_set_generator_param(p, "duty", 3, why, sizeof why),
               "{\"generator\":\"pulse\",\"low\":0,\"high\":1,\"period\":2,\"duty\":1,\"ramp\":0.2}");
    CHECK_JSON(fe_curve_set_generator_param(p, "period", 0, why, sizeof why),
               "{\"generator\":\"pulse\",\"low\":0,\"high\":1,\"period\":0.001,\"duty\":0.5,\"ramp\":0.2}");
    cJSON_Delete(p);
    cJSON *keys = J(KEYS);
    CHECK_REFUSED(fe_curve_set_generator_param(keys, "value", 1, why, sizeof why), why, "not a generator");
    cJSON_Delete(keys);

    size_t n = 0;
    CHECK(fe_curve_generator_params("pulse", &n) && n == 5);
    CHECK(fe_curve_generator_params("nope", &n) == NULL && n == 0);
}

static void test_sample(void) {
    char why[256] = "";
    float s[5];
    cJSON *c = J("{\"keys\":[[1,0],[3,2]]}");
    CHECK(fe_curve_sample(c, 4, 5, s, why, sizeof why) == 0);
    CHECK(s[0] == 0 && s[1] == 0 && s[2] == 1 && s[3] == 2 && s[4] == 2);
    CHECK(fe_curve_sample(c, 0, 5, s, why, sizeof why) == -1 && strstr(why, "duration > 0"));
    cJSON_Delete(c);
    cJSON *bad = J("{\"generator\":\"constant\",\"value\":3}");
    CHECK(fe_curve_sample(bad, 4, 5, s, why, sizeof why) == -1 && strstr(why, "curve.value"));
    CHECK(fe_curve_kind(bad, why, sizeof why) == -1);
    cJSON_Delete(bad);
}

/* Each op on the demo's curves through the document: the plan builds, one
 * undo step gives the text back byte for byte, redo the edited text. */
static void test_doc(const fg_registry *reg) {
    fe_doc *doc = test_open(reg, FG_SOURCE_DIR "/graphs/demo.json");
    CHECK(doc != NULL);
    if (!doc) return;
    fe_history *h = fe_history_new(0);
    char why[256] = "";
    for (int op = 0; op < 7; op++) {
        char *before = fe_doc_text(doc);
        fe_history_begin(h, doc, "curve edit");
        int rc = -1;
        switch (op) {
        case 0: rc = fe_curve_doc_add_key(doc, "lower_left_curve", 1.4, 0.3, NULL, why, sizeof why); break;
        case 1:
            /* A drag: many moves, one step. */
            for (int i = 0; i < 10; i++)
                rc = fe_curve_doc_move_key(doc, "lower_left_curve", 1, 0.8 + i * 0.05, 1 - i * 0.05, why, sizeof why);
            break;
        case 2: rc = fe_curve_doc_remove_key(doc, "lower_left_curve", 3, why, sizeof why); break;
        case 3: rc = fe_curve_doc_set_interp(doc, "lower_left_curve", "step", why, sizeof why); break;
        case 4: rc = fe_curve_doc_to_keys(doc, "upper_curve", 3.0, why, sizeof why); break;
        case 5: rc = fe_curve_doc_to_generator(doc, "lower_left_curve", "pulse", why, sizeof why); break;
        case 6: rc = fe_curve_doc_set_generator_param(doc, "lower_right_curve", "sigma", 0.3, why, sizeof why); break;
        }
        fe_history_end(h, doc);
        if (rc) fprintf(stderr, "op %d: %s\n", op, why);
        CHECK(rc == 0);
        fg_plan *p = test_plan(doc, reg);
        CHECK(p != NULL);
        fg_plan_free(p);
        char *after = fe_doc_text(doc);
        CHECK(strcmp(before, after) != 0);
        CHECK(fe_history_undo(h, doc) == 0);
        char *undone = fe_doc_text(doc);
        CHECK_STR(undone, before);
        CHECK(fe_history_redo(h, doc) == 0);
        char *redone = fe_doc_text(doc);
        CHECK_STR(redone, after);
        CHECK(fe_history_undo(h, doc) == 0);
        free(before), free(after), free(undone), free(redone);
    }
    CHECK(fe_history_undo_count(h) == 0);

    cJSON *c = fe_curve_doc_get(doc, "lower_left_curve", why, sizeof why);
    CHECK_JSON(c, "{\"keys\":[[0,0.4],[0.8,1],[2,1],[3,0.6]],\"interp\":\"monotone\"}");
    /* Refusals name the node and leave the document as it was. */
    char *before = fe_doc_text(doc);
    CHECK(fe_curve_doc_remove_key(doc, "upper_curve", 0, why, sizeof why) == -1 && strstr(why, "not keys"));
    CHECK(fe_curve_doc_add_key(doc, "mix", 0, 1, NULL, why, sizeof why) == -1 && strstr(why, "node \"mix\""));
    CHECK(fe_curve_doc_add_key(doc, "nobody", 0, 1, NULL, why, sizeof why) == -1 && strstr(why, "no node \"nobody\""));
    char *after = fe_doc_text(doc);
    CHECK_STR(after, before);
    free(before), free(after);
    /* A node without the param gets the descriptor's default. */
    CHECK(fe_doc_set_param(doc, "upper_curve", "curve", NULL) == 0);
    CHECK_JSON(fe_curve_doc_get(doc, "upper_curve", why, sizeof why), "{\"generator\":\"constant\",\"value\":1}");
    fe_history_free(h);
    fe_doc_free(doc);
}

int main(void) {
    test_keys();
    test_generators();
    test_sample();
    fg_registry *reg = test_registry();
    test_doc(reg);
    fg_registry_free(reg);
    TEST_DONE();
}
