/* One process, the database file replaced under the samplers' shared
 * connection (as an editor sees a rebuilt database): the next evaluation
 * reads the new file, byte for byte what a first reading of it gives.
 *
 * usage: test_expr_shared_db RUNNER WORKDIR */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"
#include "fg_graph.h"
#include "fg_registry.h"
#include "fg_runtime.h"

static int simulate(const char *runner, const char *out, int seed) {
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' db simulate --out '%s' --sentences 2 --seed %d >/dev/null", runner, out, seed);
    return system(cmd);
}

/* The sampler's weights for the graph on database `db`, in a runtime kept
 * across calls (NULL on failure; the caller frees). */
static float *weights(fg_registry *r, fg_runtime *rt, const char *db, size_t *count) {
    char text[1024];
    snprintf(text, sizeof text,
             "{\"facegraph\": 1, \"nodes\": {"
             "\"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Bob met Pam.\"}},"
             "\"expr\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},"
             " \"params\": {\"database\": \"%s\", \"emotion\": \"sad\", \"seed\": 3}}}}",
             db);
    fg_diags d = {0};
    fg_graph *g = fg_graph_load_text("shared.json", ".", text, strlen(text), &d);
    fg_plan_opts o = {.out_dir = "shared-db-out"};
    fg_plan *p = g ? fg_plan_build(g, r, &o, &d) : NULL;
    float *w = NULL;
    if (p && fg_runtime_evaluate(rt, p, &d) == 0) {
        const fg_motion *m = (const fg_motion *)fg_runtime_output(rt, "expr", "motion");
        if (m && m->header.type == FG_TYPE_MOTION) {
            *count = m->frames * m->shape_count;
            w = malloc(*count * sizeof *w);
            if (w) memcpy(w, m->weights, *count * sizeof *w);
        }
    }
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    fg_plan_free(p);
    fg_graph_free(g);
    return w;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s RUNNER WORKDIR\n", argv[0]);
        return 2;
    }
    char live[1024], other[1024], copy[1024], cmd[4096];
    snprintf(live, sizeof live, "%s/live.db", argv[2]);
    snprintf(other, sizeof other, "%s/other.db", argv[2]);
    snprintf(copy, sizeof copy, "%s/copy.db", argv[2]);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", argv[2], argv[2]);
    CHECK(system(cmd) == 0);
    CHECK(simulate(argv[1], live, 5) == 0);
    CHECK(simulate(argv[1], other, 6) == 0);
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", other, copy);
    CHECK(system(cmd) == 0);

    fg_registry *r = fg_registry_new();
    fg_registry_load_dir(r, FG_PLUGIN_BUILD_DIR);
    fg_runtime *rt = fg_runtime_new();
    size_t n0 = 0, n1 = 0, n2 = 0;
    float *before = weights(r, rt, live, &n0);
    /* Replaced the way a build replaces it: a new file renamed over it. */
    CHECK(rename(other, live) == 0);
    float *after = weights(r, rt, live, &n1);
    float *fresh = weights(r, rt, copy, &n2); /* the same bytes under a name never read */
    CHECK(before && after && fresh);
    if (before && after && fresh) {
        CHECK(n1 == n2 && memcmp(after, fresh, n1 * sizeof *after) == 0);
        CHECK(n0 != n1 || memcmp(before, after, n0 * sizeof *before) != 0); /* the two files differ */
    }
    free(before);
    free(after);
    free(fresh);
    fg_runtime_free(rt);
    fg_registry_free(r);
    TEST_DONE();
}
