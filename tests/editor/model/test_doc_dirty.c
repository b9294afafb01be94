/* Dirty tracking as the editor drives it: one fg_runtime for the session,
 * a plan built from the document after each edit.  Changing one key of
 * the intensity curve through fe_doc_set_param re-runs that node and what
 * is downstream of it; everything else is cached (the runtime's report). */
#include "model_test.h"

#include "fg_runtime.h"

static int status_of(const fg_run_report *r, const char *id) {
    for (size_t i = 0; i < r->count; i++)
        if (strcmp(r->nodes[i].id, id) == 0) return r->nodes[i].status;
    return -1;
}

static int evaluate(fe_doc *doc, fg_runtime *rt, fg_plan **plan) {
    fg_diags d = {0};
    fg_plan_opts o = {.out_dir = FE_TEST_WORK "/out"};
    fg_plan_free(*plan);
    *plan = fg_plan_build(fe_doc_graph(doc), fe_doc_registry(doc), &o, &d);
    int rc = *plan ? fg_runtime_evaluate(rt, *plan, &d) : -1;
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return rc;
}

static void check_ran(const fg_run_report *rep, const char *const *ran, size_t n_ran, const char *const *cached,
                      size_t n_cached) {
    for (size_t i = 0; i < n_ran; i++) {
        if (status_of(rep, ran[i]) != FG_NODE_RAN) fprintf(stderr, "%s did not run\n", ran[i]);
        CHECK(status_of(rep, ran[i]) == FG_NODE_RAN);
    }
    for (size_t i = 0; i < n_cached; i++) {
        if (status_of(rep, cached[i]) != FG_NODE_CACHED) fprintf(stderr, "%s was not cached\n", cached[i]);
        CHECK(status_of(rep, cached[i]) == FG_NODE_CACHED);
    }
    CHECK(rep->ran == n_ran && rep->cached == n_cached && rep->failed == 0);
}

#include <time.h>

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

/* Fastest of five plan builds, in ms. */
static double plan_ms(const fe_doc *doc) {
    double best = 1e9;
    for (int k = 0; k < 5; k++) {
        fg_diags d = {0};
        fg_plan_opts o = {.out_dir = FE_TEST_WORK "/out"};
        double t0 = now_ms();
        fg_plan *p = fg_plan_build(fe_doc_graph(doc), fe_doc_registry(doc), &o, &d);
        double t = now_ms() - t0;
        CHECK(p != NULL);
        if (t < best) best = t;
        fg_plan_free(p);
        fg_diags_free(&d);
    }
    return best;
}

/* A long session of slider drags (each frame of a drag is an edit) must
 * not slow the plan build that follows every edit. */
static void long_session(fg_registry *r) {
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, FG_SOURCE_DIR "/graphs/demo.json", &d);
    fg_diags_free(&d);
    if (!doc) return;
    double fresh = plan_ms(doc);
    for (int i = 0; i < 20000; i++) {
        char buf[128];
        snprintf(buf, sizeof buf, "{\"keys\": [[0, 0.4], [0.8, %g], [2.0, 1]], \"interp\": \"monotone\"}",
                 0.5 + i * 1e-5);
        fe_doc_set_param(doc, "lower_left_curve", "curve", cJSON_Parse(buf));
    }
    double later = plan_ms(doc);
    fprintf(stderr, "plan build: %.2f ms fresh, %.2f ms after 20000 edits\n", fresh, later);
    CHECK(later < fresh * 5 + 3);
    fe_doc_free(doc);
}

int main(void) {
    fg_registry *r = test_registry();
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, FE_TEST_DATA "/dirty.json", &d);
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    CHECK(doc != NULL);
    if (!doc) return 1;
    fg_runtime *rt = fg_runtime_new();
    fg_plan *plan = NULL;
    CHECK(evaluate(doc, rt, &plan) == 0);
    const fg_run_report *rep = fg_runtime_report(rt);
    CHECK(rep->ran == 7 && rep->cached == 0);

    /* One key of the curve, as the curve editor sets it. */
    uint64_t grev = fe_doc_graph_revision(doc);
    cJSON *curve = cJSON_Parse("{\"keys\": [[0, 0.5], [0.6, 0.3], [1.2, 0.8]], \"interp\": \"monotone\"}");
    CHECK(fe_doc_set_param(doc, "curve", "curve", curve) == 0);
    CHECK(fe_doc_graph_revision(doc) > grev);
    CHECK(evaluate(doc, rt, &plan) == 0);
    const char *ran[] = {"curve", "mix", "deform"};
    const char *cached[] = {"speech", "lips", "head", "blink"};
    check_ran(fg_runtime_report(rt), ran, 3, cached, 4);

    /* Moving a node is no change for the runtime. */
    grev = fe_doc_graph_revision(doc);
    CHECK(fe_doc_set_node_pos(doc, "curve", 999, 999) == 0);
    CHECK(fe_doc_graph_revision(doc) == grev);
    CHECK(evaluate(doc, rt, &plan) == 0);
    const char *all[] = {"speech", "lips", "head", "curve", "mix", "blink", "deform"};
    check_ran(fg_runtime_report(rt), NULL, 0, all, 7);

    /* Undo of the key through a reload of the text: the first result,
     * still in memory, comes back without running anything. */
    fe_history *h = fe_history_new(0);
    fe_history_begin(h, doc, "key");
    curve = cJSON_Parse("{\"keys\": [[0, 0.5], [0.6, 1], [1.2, 0.8]], \"interp\": \"monotone\"}");
    CHECK(fe_doc_set_param(doc, "curve", "curve", curve) == 0);
    fe_history_end(h, doc);
    CHECK(evaluate(doc, rt, &plan) == 0);
    CHECK(fg_runtime_report(rt)->ran == 3);
    CHECK(fe_history_undo(h, doc) == 0);
    CHECK(evaluate(doc, rt, &plan) == 0);
    check_ran(fg_runtime_report(rt), ran, 3, cached, 4);

    long_session(r);
    fe_history_free(h);
    fg_plan_free(plan);
    fg_runtime_free(rt);
    fe_doc_free(doc);
    fg_registry_free(r);
    TEST_DONE();
}
