/* The demo graph through the editor's evaluation: a fresh evaluator reuses
 * what `facegraph run` left in the disk cache; changing one intensity key
 * re-runs only that curve node and what is downstream of it; and a graph
 * the editor saved gives, in `facegraph run`, the same files as
 * fe_eval_run_outputs, byte for byte. */
#define _XOPEN_SOURCE 700
#include <ftw.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>

#include "fe_doc.h"
#include "fe_eval.h"
#include "fg_check.h"

#define WORK FE_TEST_WORK

static int state_of(const fe_eval_result *r, const char *id) {
    const fe_node_result *n = fe_eval_result_node(r, id);
    return n ? n->state : -1;
}

static char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    fclose(f);
    if (s) s[n] = 0;
    *len = (size_t)n;
    return s;
}

/* Every file under the run's folder is in the editor's, with the same bytes. */
static const char *other_root;
static const char *this_root;
static int compared, differing;

static int compare_one(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st;
    (void)ftw;
    if (flag != FTW_F) return 0;
    char other[4096];
    snprintf(other, sizeof other, "%s%s", other_root, path + strlen(this_root));
    size_t a_len = 0, b_len = 0;
    char *a = read_file(path, &a_len), *b = read_file(other, &b_len);
    int same = a && b && a_len == b_len && memcmp(a, b, a_len) == 0;
    if (!same) {
        fprintf(stderr, "differs: %s (%zu bytes) vs %s (%zu bytes)%s\n", path, a_len, other, b_len,
                b ? "" : " (missing)");
        differing++;
    }
    compared++;
    free(a);
    free(b);
    return 0;
}

static void compare_dirs(const char *a, const char *b) {
    this_root = a;
    other_root = b;
    nftw(a, compare_one, 16, FTW_PHYS);
}

static int count_files(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)path, (void)st, (void)ftw;
    if (flag == FTW_F) compared++;
    return 0;
}

int main(void) {
    if (system("rm -rf " WORK " && mkdir -p " WORK)) return 1;
    fg_registry *reg = fg_registry_new();
    fg_registry_load_dir(reg, FG_PLUGIN_BUILD_DIR);
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(reg, FG_SOURCE_DIR "/graphs/demo.json", &d);
    CHECK(doc != NULL);
    if (!doc) return 1;
    CHECK(fe_doc_save(doc, WORK "/demo.json", &d) == 0);
    fg_diags_print(&d, stderr);

    /* What the runner computes goes to the disk cache the editor reads
     * (once the expression database it may build has settled: outputs
     * computed from files younger than FG_FILE_SETTLE_SECONDS stay off
     * the disk). */
    CHECK(system(FG_RUNNER " run --quiet " WORK "/demo.json --out " WORK "/warm-up --skip video --skip gltf"
                           " --skip regions --skip cues --skip wav && sleep 3") == 0);
    CHECK(system(FG_RUNNER " run --quiet " WORK "/demo.json --out " WORK "/first-run") == 0);
    fe_eval *ev = fe_eval_new(reg, NULL);
    CHECK(ev != NULL);
    if (!ev) return 1;
    char *text = fe_doc_text(doc);
    fe_eval_submit(ev, text, fe_doc_dir(doc), 1, 1.0);
    free(text);
    fe_eval_result *r = fe_eval_wait(ev, 1, 120000);
    CHECK(r && r->ok);
    if (!r) return 1;
    fg_diags_print(&r->diags, stderr);
    CHECK(state_of(r, "speech") == FE_NODE_CACHED_DISK);
    /* The deformer keeps its motion in memory only (recomputing it costs
     * less than storing it), so a new process runs it again. */
    CHECK(state_of(r, "deform") == FE_NODE_RAN);
    for (size_t i = 0; i < r->node_count; i++)
        if (r->nodes[i].state != FE_NODE_CACHED_DISK && r->nodes[i].state != FE_NODE_SKIPPED &&
            strcmp(r->nodes[i].id, "deform") != 0)
            fprintf(stderr, "not from the disk: %s (state %d)\n", r->nodes[i].id, r->nodes[i].state);
    CHECK(state_of(r, "video") == FE_NODE_SKIPPED && state_of(r, "wav") == FE_NODE_SKIPPED);
    /* The preview's data. */
    const fe_preview_data *pv = &r->preview;
    CHECK(pv->mesh && pv->motion && pv->audio && pv->phonemes && pv->pose && pv->weights);
    CHECK(pv->motion_node && strcmp(pv->motion_node, "deform") == 0);
    CHECK(pv->region_count == 3);
    for (size_t i = 0; i < pv->region_count; i++) CHECK(pv->regions[i].frames == (pv->motion ? pv->motion->frames : 0));
    CHECK(pv->duration > 2 && pv->fps == 100);
    fe_eval_result_release(r);

    /* One intensity key: that curve, the mixer and the deformer re-run. */
    /* A value of this run's own, so no earlier run left it on the disk. */
    char edited[160];
    snprintf(edited, sizeof edited,
             "{\"keys\": [[0, 0.4], [0.8, %.6f], [2.0, 1], [3.0, 0.6]], \"interp\": \"monotone\"}",
             0.5 + (double)(time(NULL) % 100000) / 1e6);
    cJSON *curve = cJSON_Parse(edited);
    CHECK(fe_doc_set_param(doc, "lower_left_curve", "curve", curve) == 0);
    text = fe_doc_text(doc);
    fe_eval_submit(ev, text, fe_doc_dir(doc), 2, 1.0);
    free(text);
    r = fe_eval_wait(ev, 2, 60000);
    CHECK(r && r->ok);
    if (!r) return 1;
    const char *rerun[] = {"lower_left_curve", "mix", "deform"};
    for (size_t i = 0; i < r->node_count; i++) {
        const fe_node_result *n = &r->nodes[i];
        int expect = FE_NODE_CACHED_MEMORY;
        for (size_t k = 0; k < 3; k++)
            if (strcmp(n->id, rerun[k]) == 0) expect = FE_NODE_RAN;
        if (n->state == FE_NODE_SKIPPED) continue;
        if (n->state != expect) fprintf(stderr, "%s: state %d, expected %d\n", n->id, n->state, expect);
        CHECK(n->state == expect);
    }
    fprintf(stderr, "after one key: %.1f ms to a result (deform %.1f ms)\n", r->ms,
            fe_eval_result_node(r, "deform") ? fe_eval_result_node(r, "deform")->ms : -1);
    fe_eval_result_release(r);

    /* Saved by the editor, run by the runner: the editor writes the same files. */
    CHECK(fe_doc_save(doc, WORK "/demo.json", &d) == 0);
    CHECK(system(FG_RUNNER " run --quiet " WORK "/demo.json --out " WORK "/runner-out") == 0);
    CHECK(fe_eval_run_outputs(ev, WORK "/editor-out", &d) == 0);
    fg_diags_print(&d, stderr);
    compare_dirs(WORK "/runner-out", WORK "/editor-out");
    int files = compared;
    compared = 0;
    nftw(WORK "/editor-out", count_files, 16, FTW_PHYS);
    fprintf(stderr, "compared %d files, %d differ; the editor wrote %d\n", files, differing, compared);
    CHECK(files >= 6 && differing == 0 && compared == files);

    fg_diags_free(&d);
    fe_eval_free(ev);
    fe_doc_free(doc);
    fg_registry_free(reg);
    TEST_DONE();
}
