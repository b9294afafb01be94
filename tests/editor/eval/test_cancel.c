/* Cancelling an evaluation: fg_runtime_cancel from another thread stops
 * the runtime at once and keeps only the nodes that completed; fe_eval
 * cancels the run in progress when a newer submission arrives, runs only
 * the newest pending one, and reports a failing node by id and message. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdlib.h>
#include <time.h>

#include "fe_eval.h"
#include "fg_graph.h"
#include "fg_runtime.h"
#include "fg_check.h"

/* src → a; slow (long, reporting progress); src → b after it. */
static const char *slow_graph =
    "{\"facegraph\": 1, \"nodes\": {\n"
    "  \"src\": {\"type\": \"test.source\", \"params\": {\"frames\": 3, \"channels\": 1, \"value\": %d}},\n"
    "  \"a\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"src.out\"}},\n"
    "  \"slow\": {\"type\": \"test.slow\", \"params\": {\"steps\": %d, \"ms\": 20}},\n"
    "  \"b\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"a.out\"}}\n"
    "}}\n";

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static void sleep_ms(int ms) {
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static int status_of(const fg_run_report *r, const char *id) {
    for (size_t i = 0; i < r->count; i++)
        if (strcmp(r->nodes[i].id, id) == 0) return r->nodes[i].status;
    return -1;
}

static void *cancel_later(void *rt) {
    sleep_ms(150);
    fg_runtime_cancel(rt);
    return NULL;
}

static char *graph_text(int value, int steps) {
    char *s = malloc(strlen(slow_graph) + 64);
    sprintf(s, slow_graph, value, steps);
    return s;
}

static void *submit_later(void *ev) {
    sleep_ms(100);
    char *text = graph_text(3, 5);
    fe_eval_submit(ev, text, NULL, 3, 0);
    free(text);
    return NULL;
}

/* The runtime alone: cancelled in the middle of `slow`. */
static void runtime_cancel(const fg_registry *reg) {
    char *text = graph_text(1, 100); /* 2 s unless cancelled */
    fg_diags d = {0};
    fg_graph *g = fg_graph_load_text("cancel.json", ".", text, strlen(text), &d);
    fg_plan *p = g ? fg_plan_build(g, reg, &(fg_plan_opts){0}, &d) : NULL;
    fg_diags_print(&d, stderr);
    CHECK(p != NULL);
    if (!p) return;
    fg_runtime *rt = fg_runtime_new();
    pthread_t t;
    pthread_create(&t, NULL, cancel_later, rt);
    double t0 = now_ms();
    int rc = fg_runtime_evaluate(rt, p, &d);
    double took = now_ms() - t0;
    pthread_join(t, NULL);
    CHECK(rc == -1);
    CHECK(took < 1000); /* stopped, not run to the end */
    CHECK(d.count == 1);
    if (d.count) CHECK_STR(d.items[0].msg, "node 'slow' (test.slow/1): cancelled");
    const fg_run_report *rep = fg_runtime_report(rt);
    CHECK(status_of(rep, "slow") == FG_NODE_PENDING && status_of(rep, "b") == FG_NODE_PENDING);
    CHECK(rep->failed == 0);
    CHECK(fg_runtime_output(rt, "b", "out") == NULL);
    const char *ids[] = {"src", "a", "slow", "b"};
    int before[4];
    for (int i = 0; i < 4; i++) before[i] = status_of(rep, ids[i]);
    /* The next evaluation starts uncancelled; only what completed is cached. */
    fg_diags_clear(&d);
    CHECK(fg_runtime_evaluate(rt, p, &d) == 0);
    fg_diags_print(&d, stderr);
    for (int i = 0; i < 4; i++)
        CHECK(status_of(rep, ids[i]) == (before[i] == FG_NODE_RAN ? FG_NODE_CACHED : FG_NODE_RAN));
    CHECK(status_of(rep, "slow") == FG_NODE_RAN && status_of(rep, "b") == FG_NODE_RAN);
    /* Cancelled before it starts: nothing runs. */
    fg_diags_clear(&d);
    fg_runtime_clear_cache(rt);
    fg_runtime_cancel(rt);
    CHECK(fg_runtime_evaluate(rt, p, &d) == 0); /* a cancel before evaluate is forgotten */
    fg_diags_free(&d);
    fg_runtime_free(rt);
    fg_plan_free(p);
    fg_graph_free(g);
    free(text);
}

/* fe_eval: a newer submission cancels the running one; ten quick
 * submissions run at most two evaluations to the end, the newest last. */
static void coalescing(const fg_registry *reg) {
    fe_eval *ev = fe_eval_new(reg, &(fe_eval_opts){.no_disk_cache = 1});
    CHECK(ev != NULL);
    if (!ev) return;
    for (int i = 1; i <= 10; i++) {
        char *text = graph_text(i, 10); /* 200 ms each */
        CHECK(fe_eval_submit(ev, text, NULL, (uint64_t)i, 0) == 0);
        free(text);
        sleep_ms(5);
    }
    fe_eval_result *r = fe_eval_wait(ev, 10, 20000);
    CHECK(r != NULL);
    if (r) {
        CHECK(r->revision == 10);
        CHECK(r->ok);
        const fe_node_result *b = fe_eval_result_node(r, "b");
        CHECK(b && (b->state == FE_NODE_RAN));
    }
    fe_eval_stats st;
    fe_eval_get_stats(ev, &st);
    fprintf(stderr, "coalescing: %llu started, %llu finished, %llu cancelled\n", (unsigned long long)st.started,
            (unsigned long long)st.finished, (unsigned long long)st.cancelled);
    CHECK(st.finished <= 2);
    CHECK(st.started <= st.finished + st.cancelled);
    CHECK(fe_eval_poll(ev) == NULL); /* nothing newer */
    fe_eval_result_release(r);
    fe_eval_free(ev);
}

/* A node that fails: its id and message come back; the next good edit
 * recovers.  A graph whose plan does not build: located, per node. */
static void failures(const fg_registry *reg) {
    fe_eval *ev = fe_eval_new(reg, &(fe_eval_opts){.no_disk_cache = 1});
    if (!ev) return;
    const char *bad = "{\"facegraph\": 1, \"nodes\": {\n"
                      "  \"src\": {\"type\": \"test.source\"},\n"
                      "  \"boom\": {\"type\": \"test.fail\"}\n"
                      "}}\n";
    fe_eval_submit(ev, bad, NULL, 1, 0);
    fe_eval_result *r = fe_eval_wait(ev, 1, 10000);
    CHECK(r && !r->ok);
    const fe_node_result *n = fe_eval_result_node(r, "boom");
    CHECK(n && n->state == FE_NODE_FAILED && n->error && strstr(n->error, "boom"));
    if (n && n->error) fprintf(stderr, "failed node says: %s\n", n->error);
    CHECK(n && n->error_path && strncmp(n->error_path, "nodes.boom", 10) == 0);
    n = fe_eval_result_node(r, "src");
    CHECK(n && n->state == FE_NODE_RAN && !n->error);
    fe_eval_result_release(r);

    const char *unplannable = "{\"facegraph\": 1, \"nodes\": {\n"
                              "  \"src\": {\"type\": \"test.source\"},\n"
                              "  \"a\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"nowhere.out\"}}\n"
                              "}}\n";
    fe_eval_submit(ev, unplannable, NULL, 2, 0);
    r = fe_eval_wait(ev, 2, 10000);
    CHECK(r && !r->ok && r->diags.count >= 1);
    n = fe_eval_result_node(r, "a");
    CHECK(n && n->state == FE_NODE_FAILED && n->error && strstr(n->error, "graph:"));
    if (n && n->error) fprintf(stderr, "plan says: %s\n", n->error);
    fe_eval_result_release(r);

    const char *good = "{\"facegraph\": 1, \"nodes\": {\n"
                       "  \"src\": {\"type\": \"test.source\"},\n"
                       "  \"boom\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"src.out\"}}\n"
                       "}}\n";
    fe_eval_submit(ev, good, NULL, 3, 0);
    r = fe_eval_wait(ev, 3, 10000);
    CHECK(r && r->ok && r->diags.count == 0);
    n = fe_eval_result_node(r, "boom");
    CHECK(n && n->state == FE_NODE_RAN && !n->error);
    n = fe_eval_result_node(r, "src");
    CHECK(n && n->state == FE_NODE_CACHED_MEMORY);
    fe_eval_result_release(r);
    fe_eval_free(ev);
}

/* Writing the files is not cancelled by an edit made meanwhile; the edit
 * is evaluated after it. */
static void outputs_not_cancelled(const fg_registry *reg) {
    fe_eval *ev = fe_eval_new(reg, &(fe_eval_opts){.no_disk_cache = 1});
    if (!ev) return;
    const char *text =
        "{\"facegraph\": 1, \"nodes\": {\n"
        "  \"src\": {\"type\": \"test.source\"},\n"
        "  \"w\": {\"type\": \"test.writer\", \"inputs\": {\"in\": \"src.out\"},"
        " \"params\": {\"path\": \"w.txt\", \"hold_ms\": 400}},\n"
        "  \"w2\": {\"type\": \"test.writer\", \"inputs\": {\"in\": \"src.out\"}, \"params\": {\"path\": \"w2.txt\"}}\n"
        "}}\n";
    fe_eval_submit(ev, text, NULL, 2, 0);
    fe_eval_result *r = fe_eval_wait(ev, 2, 10000);
    CHECK(r && r->ok && fe_eval_result_node(r, "w") && fe_eval_result_node(r, "w")->state == FE_NODE_SKIPPED);
    fe_eval_result_release(r);
    pthread_t t;
    fg_diags d = {0};
    if (system("rm -rf " FE_TEST_WORK)) return;
    pthread_create(&t, NULL, submit_later, ev);
    CHECK(fe_eval_run_outputs(ev, FE_TEST_WORK "/outputs", &d) == 0);
    fg_diags_print(&d, stderr);
    pthread_join(t, NULL);
    FILE *f = fopen(FE_TEST_WORK "/outputs/w.txt", "r");
    CHECK(f != NULL);
    if (f) fclose(f);
    f = fopen(FE_TEST_WORK "/outputs/w2.txt", "r");
    CHECK(f != NULL);
    if (f) fclose(f);
    r = fe_eval_wait(ev, 3, 10000);
    CHECK(r && r->ok && r->revision == 3);
    fe_eval_result_release(r);
    fg_diags_free(&d);
    fe_eval_free(ev);
}

int main(void) {
    fg_registry *reg = fg_registry_new();
    fg_registry_load_dir(reg, FG_TEST_PLUGIN_DIR);
    CHECK(fg_registry_find(reg, "test.slow", NULL) != NULL);
    runtime_cancel(reg);
    coalescing(reg);
    failures(reg);
    outputs_not_cancelled(reg);
    fg_registry_free(reg);
    TEST_DONE();
}
