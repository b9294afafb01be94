/* The runtime through its library API, as the editor uses it: load, build a
 * plan, evaluate, edit a param, evaluate again — only dirty nodes re-run,
 * and the numbers are the ones the stages compute. */
#include <stdlib.h>

#include "fg_graph.h"
#include "fg_registry.h"
#include "fg_runtime.h"
#include "fg_check.h"

static const char *graph_text =
    "{\"facegraph\": 1, \"seed\": 11, \"nodes\": {\n"
    "  \"src\": {\"type\": \"test.source\", \"params\": {\"frames\": 3, \"channels\": 2, \"value\": 1}},\n"
    "  \"a\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"src.out\"}, \"params\": {\"factor\": 2}},\n"
    "  \"b\": {\"type\": \"test.scale\", \"inputs\": {\"in\": \"src.out\"}, \"params\": {\"factor\": 3}},\n"
    "  \"sum\": {\"type\": \"test.mix\", \"inputs\": {\"r0\": \"a.out\", \"r1\": \"b.out\"}}\n"
    "}}\n";

static int status_of(const fg_run_report *r, const char *id) {
    for (size_t i = 0; i < r->count; i++)
        if (strcmp(r->nodes[i].id, id) == 0) return r->nodes[i].status;
    return -1;
}

static const fg_track *track(const fg_runtime *rt, const char *node) {
    const fg_buffer *b = fg_runtime_output(rt, node, "out");
    return b && b->type == FG_TYPE_TRACK ? (const fg_track *)b : NULL;
}

static fg_plan *build(fg_graph *g, fg_registry *r) {
    fg_diags d = {0};
    fg_plan_opts o = {.out_dir = "cache-test-out"};
    fg_plan *p = fg_plan_build(g, r, &o, &d);
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return p;
}

int main(void) {
    fg_registry *r = fg_registry_new();
    fg_registry_load_dir(r, FG_TEST_PLUGIN_DIR);
    CHECK(fg_registry_find(r, "test.source", NULL) != NULL);
    fg_diags d = {0};
    fg_graph *g = fg_graph_load_text("cache.json", ".", graph_text, strlen(graph_text), &d);
    CHECK(g != NULL);
    fg_plan *p1 = build(g, r);
    CHECK(p1 != NULL);
    if (!p1) return 1;
    /* Topological: src first, sum last. */
    CHECK_STR(p1->nodes[p1->order[0]].id, "src");
    CHECK_STR(p1->nodes[p1->order[3]].id, "sum");

    fg_runtime *rt = fg_runtime_new();
    CHECK(fg_runtime_evaluate(rt, p1, &d) == 0);
    const fg_run_report *rep = fg_runtime_report(rt);
    CHECK(rep->ran == 4 && rep->cached == 0);
    /* src[f] = 1 + f; sum = 2·src + 3·src = 5·src */
    const fg_track *s = track(rt, "sum");
    CHECK(s && s->frames == 3 && s->channels == 2);
    if (s) {
        CHECK(s->data[0] == 5.0f && s->data[1] == 5.0f);
        CHECK(s->data[4] == 15.0f && s->data[5] == 15.0f);
    }

    /* Same plan again: nothing runs. */
    CHECK(fg_runtime_evaluate(rt, p1, &d) == 0);
    CHECK(rep->ran == 0 && rep->cached == 4);

    /* Change b's factor: b and sum re-run, src and a are cached. */
    CHECK(fg_graph_set_param(g, "b", "factor", cJSON_CreateNumber(4), NULL, &d) == 0);
    fg_plan *p2 = build(g, r);
    CHECK(p2 != NULL);
    if (!p2) return 1;
    CHECK(fg_runtime_evaluate(rt, p2, &d) == 0);
    rep = fg_runtime_report(rt);
    CHECK(status_of(rep, "src") == FG_NODE_CACHED);
    CHECK(status_of(rep, "a") == FG_NODE_CACHED);
    CHECK(status_of(rep, "b") == FG_NODE_RAN);
    CHECK(status_of(rep, "sum") == FG_NODE_RAN);
    s = track(rt, "sum");
    CHECK(s && s->data[0] == 6.0f && s->data[5] == 18.0f);
    fg_plan_free(p1);

    /* Change the source: everything downstream re-runs. */
    CHECK(fg_graph_set_param(g, "src", "value", cJSON_CreateNumber(0), NULL, &d) == 0);
    fg_plan *p3 = build(g, r);
    CHECK(p3 && fg_runtime_evaluate(rt, p3, &d) == 0);
    CHECK(fg_runtime_report(rt)->ran == 4);
    s = track(rt, "sum");
    CHECK(s && s->data[0] == 0.0f && s->data[2] == 6.0f);

    /* A failing edit: an invalid value gives a diagnostic naming the path,
     * without a file position (the value no longer comes from the file). */
    CHECK(fg_graph_set_param(g, "a", "factor", cJSON_CreateString("x"), NULL, &d) == 0);
    fg_diags e = {0};
    fg_plan_opts o = {0};
    CHECK(fg_plan_build(g, r, &o, &e) == NULL);
    CHECK(e.count == 1);
    if (e.count) {
        char *line = fg_diag_format(&e.items[0]);
        CHECK_STR(line, "cache.json: nodes.a.params.factor: expected number in [-100, 100], got \"x\"");
        free(line);
    }
    fg_diags_free(&e);

    /* Removing a node drops its cached outputs. */
    CHECK(fg_graph_set_param(g, "a", "factor", cJSON_CreateNumber(2), NULL, &d) == 0);
    CHECK(fg_graph_remove_node(g, "b") == 0);
    fg_plan *p4 = build(g, r);
    CHECK(p4 && fg_runtime_evaluate(rt, p4, &d) == 0);
    CHECK(fg_runtime_output(rt, "b", "out") == NULL);
    CHECK(status_of(fg_runtime_report(rt), "src") == FG_NODE_CACHED);
    CHECK(status_of(fg_runtime_report(rt), "a") == FG_NODE_CACHED);
    s = track(rt, "sum"); /* r1 is optional: sum = a = 2·src */
    CHECK(s && s->data[2] == 2.0f);
    fg_diags_print(&d, stderr);
    CHECK(d.count == 0);

    /* Determinism of host->random: same seed and node id, same numbers; a
     * different graph seed, different numbers. */
    const char *noisy = "{\"facegraph\": 1, \"seed\": 5, \"nodes\": {\"n\": {\"type\": \"test.source\", "
                        "\"params\": {\"noise\": true}}}}";
    float first[8] = {0};
    for (int round = 0; round < 3; round++) {
        char text[256];
        snprintf(text, sizeof text, "%s", noisy);
        if (round == 2) text[strlen("{\"facegraph\": 1, \"seed\": ")] = '6';
        fg_graph *gn = fg_graph_load_text("noise.json", ".", text, strlen(text), &d);
        fg_plan *pn = gn ? build(gn, r) : NULL;
        fg_runtime *rn = fg_runtime_new();
        CHECK(pn && fg_runtime_evaluate(rn, pn, &d) == 0);
        const fg_track *t = track(rn, "n");
        CHECK(t && t->frames * t->channels == 8);
        if (t && round == 0) memcpy(first, t->data, sizeof first);
        if (t && round == 1) CHECK(memcmp(first, t->data, sizeof first) == 0);
        if (t && round == 2) CHECK(memcmp(first, t->data, sizeof first) != 0);
        if (t) CHECK(t->data[0] != 0.0f && t->data[0] != t->data[1]);
        fg_runtime_free(rn);
        fg_plan_free(pn);
        fg_graph_free(gn);
    }

    fg_runtime_free(rt);
    fg_plan_free(p2);
    fg_plan_free(p3);
    fg_plan_free(p4);
    fg_graph_free(g);
    fg_diags_free(&d);
    fg_registry_free(r);
    TEST_DONE();
}
