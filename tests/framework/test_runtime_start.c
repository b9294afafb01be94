/* Nodes started before the evaluation (a node type's start, ABI 1.5): the
 * plan builder offers each checked source to the runtime, the runtime
 * starts the ones whose outputs are not cached, process() gets the
 * instance start() made, and the evaluation collects such a node only
 * when a node first needs it.  A node that is not collected is destroyed
 * (LeakSanitizer sees an instance that is not), and a descriptor built
 * before ABI 1.5 is never asked to start. */
#define _DEFAULT_SOURCE /* mkdtemp, usleep */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h> /* usleep */

#include "fg_check.h"
#include "fg_graph.h"
#include "fg_registry.h"
#include "fg_runtime.h"

static const char *graph_text =
    "{\"facegraph\": 1, \"nodes\": {\n"
    "  \"early\": {\"type\": \"%s\", \"params\": {\"frames\": %d, \"refuse\": %s}},\n"
    "  \"src\": {\"type\": \"test.source\", \"params\": {\"frames\": 3, \"channels\": 1}},\n"
    "  \"scaled\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"early.out\"}, \"params\": {\"factor\": 2}},\n"
    "  \"other\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"src.out\"}}\n"
    "}}\n";

typedef struct starts {
    fg_runtime *rt;
    int offered, started;
    char order[256]; /* the ids of the nodes evaluated, in order */
} starts;

static void on_source(void *user, const fg_plan *p, const fg_plan_node *pn) {
    starts *s = user;
    s->offered++;
    s->started += fg_runtime_start(s->rt, p, pn);
}

static void on_done(void *user, const fg_node_report *r) {
    starts *s = user;
    size_t n = strlen(s->order);
    snprintf(s->order + n, sizeof s->order - n, "%s%s", n ? " " : "", r->id);
}

static fg_plan *build(fg_registry *r, const char *type, int frames, int refuse, starts *s) {
    char text[1024];
    snprintf(text, sizeof text, graph_text, type, frames, refuse ? "true" : "false");
    fg_diags d = {0};
    fg_graph *g = fg_graph_load_text("start.json", ".", text, strlen(text), &d);
    fg_plan_opts o = {.out_dir = "start-test-out", .source_ready = s ? on_source : NULL, .source_user = s};
    fg_plan *p = g ? fg_plan_build(g, r, &o, &d) : NULL;
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    fg_graph_free(g);
    return p;
}

/* early.out[0]: 1 when process() collected what start() made, else 0. */
static float early_first(const fg_runtime *rt) {
    const fg_buffer *b = fg_runtime_output(rt, "early", "out");
    return b && b->type == FG_TYPE_TRACK ? ((const fg_track *)b)->data[0] : -1.0f;
}

static int evaluate(fg_runtime *rt, const fg_plan *p, starts *s) {
    fg_diags d = {0};
    s->order[0] = 0;
    fg_runtime_set_progress(rt, NULL, on_done, s);
    int rc = fg_runtime_evaluate(rt, p, &d);
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return rc;
}

/* A plugin file changed within FG_FILE_SETTLE_SECONDS keeps what it
 * computes off the disk cache: wait until the test plugin (maybe just
 * built) is older than that. */
static void wait_plugin_settled(void) {
    struct stat st;
    if (stat(FG_TEST_PLUGIN_DIR "/fg_test_nodes.so", &st) != 0) return;
    while (time(NULL) <= st.st_mtime + 3) usleep(200 * 1000);
}

int main(void) {
    wait_plugin_settled();
    fg_registry *r = fg_registry_new();
    fg_registry_load_dir(r, FG_TEST_PLUGIN_DIR);
    REQUIRE(fg_registry_find(r, "test.early", NULL) != NULL);

    /* Offered while the plan is built: the two sources, not the others;
     * only the one with start() starts.  It is collected when `scaled`
     * needs it, after `src` and `other`, which do not. */
    starts s = {.rt = fg_runtime_new()};
    fg_plan *p = build(r, "test.early", 3, 0, &s);
    REQUIRE(p != NULL);
    CHECK(s.offered == 2 && s.started == 1, "offered %d, started %d", s.offered, s.started);
    CHECK(evaluate(s.rt, p, &s) == 0);
    CHECK(early_first(s.rt) == 1.0f, "process() did not get the started instance");
    CHECK_STR(s.order, "src early scaled other");
    const fg_run_report *rep = fg_runtime_report(s.rt);
    CHECK(rep->ran == 4 && rep->count == 4);
    CHECK_STR(rep->nodes[0].id, "early"); /* the report keeps the plan's order */

    /* In memory now: offered again, nothing starts; the node is cached. */
    s.offered = s.started = 0;
    fg_plan *p2 = build(r, "test.early", 3, 0, &s);
    REQUIRE(p2 != NULL);
    CHECK(s.offered == 2 && s.started == 0, "offered %d, started %d", s.offered, s.started);
    CHECK(evaluate(s.rt, p2, &s) == 0 && fg_runtime_report(s.rt)->cached == 4);
    fg_plan_free(p2);

    /* Started for one key, evaluated with another (frames changed): the
     * started instance is destroyed, the node runs the usual way. */
    fg_runtime_clear_cache(s.rt);
    s.offered = s.started = 0;
    fg_plan *stale = build(r, "test.early", 3, 0, &s);
    fg_plan *p4 = build(r, "test.early", 4, 0, NULL);
    REQUIRE(stale && p4 && s.started == 1);
    CHECK(evaluate(s.rt, p4, &s) == 0);
    CHECK(early_first(s.rt) == 0.0f, "a node ran with an instance started for other params");
    fg_plan_free(stale);
    fg_plan_free(p4);

    /* start() fails: the node is created and runs as usual. */
    fg_runtime_clear_cache(s.rt);
    s.offered = s.started = 0;
    fg_plan *refused = build(r, "test.early", 3, 1, &s);
    REQUIRE(refused != NULL);
    CHECK(s.offered == 2 && s.started == 0);
    CHECK(evaluate(s.rt, refused, &s) == 0 && early_first(s.rt) == 0.0f);
    fg_plan_free(refused);

    /* A descriptor of ABI 1.4 (struct_size before start) loads and runs,
     * and its start is never called. */
    fg_runtime_clear_cache(s.rt);
    s.offered = s.started = 0;
    fg_plan *old = build(r, "test.early_old", 3, 0, &s);
    REQUIRE(old != NULL);
    CHECK(s.offered == 2 && s.started == 0);
    CHECK(evaluate(s.rt, old, &s) == 0 && early_first(s.rt) == 0.0f);
    CHECK_STR(s.order, "early src scaled other");
    fg_plan_free(old);

    /* Started, then never evaluated (the runtime freed first): destroyed. */
    fg_runtime_clear_cache(s.rt);
    s.started = 0;
    fg_plan *unused = build(r, "test.early", 5, 0, &s);
    CHECK(unused && s.started == 1);
    fg_runtime_free(s.rt);
    fg_plan_free(unused);

    /* With a disk cache holding the outputs, nothing starts; the outputs
     * come from disk. */
    char dir[] = "/tmp/fg-start-cache-XXXXXX";
    REQUIRE(mkdtemp(dir) != NULL);
    starts w = {.rt = fg_runtime_new()};
    CHECK(fg_runtime_set_disk_cache(w.rt, dir, 1 << 20) == 0);
    fg_plan *first = build(r, "test.early", 6, 0, &w);
    CHECK(first && w.started == 1 && evaluate(w.rt, first, &w) == 0);
    fg_runtime_free(w.rt);
    starts again = {.rt = fg_runtime_new()};
    CHECK(fg_runtime_set_disk_cache(again.rt, dir, 1 << 20) == 0);
    fg_plan *second = build(r, "test.early", 6, 0, &again);
    CHECK(second && again.offered == 2 && again.started == 0, "started %d with the outputs on disk", again.started);
    CHECK(second && evaluate(again.rt, second, &again) == 0 && early_first(again.rt) == 1.0f);
    CHECK(fg_runtime_report(again.rt)->cached_disk >= 1);
    fg_runtime_free(again.rt);
    fg_plan_free(first);
    fg_plan_free(second);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);

    fg_plan_free(p);
    fg_registry_free(r);
    TEST_DONE();
}
