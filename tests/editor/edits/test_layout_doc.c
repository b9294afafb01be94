/* Layout edits through the document.  A left/right face becomes a
 * three-way split in two calls (split, set_emotion), the plan has three
 * region inputs wired, and undo/redo give the text back byte for byte;
 * every op on graphs/demo.json keeps the mixer valid; refusals leave the
 * document as it was. */
#include <sys/stat.h>

#include "edits_test.h"
#include "fe_layout_edit.h"

static const char *const LR_GRAPH =
    "{\"facegraph\": 1, \"nodes\": {"
    "\"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hello there.\"}},"
    "\"head\": {\"type\": \"fg.head.default/1\"},"
    "\"left_happy\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},"
    "  \"params\": {\"emotion\": \"happy\", \"seed\": 1}},"
    "\"right_sad\": {\"type\": \"fg.expression.sampler/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"},"
    "  \"params\": {\"emotion\": \"sad\", \"seed\": 2}},"
    "\"left_curve\": {\"type\": \"fg.intensity.curve/1\", \"inputs\": {\"motion\": \"left_happy.motion\"},"
    "  \"params\": {\"curve\": {\"keys\": [[0, 0.5], [1, 1]]}}},"
    "\"right_curve\": {\"type\": \"fg.intensity.curve/1\", \"inputs\": {\"motion\": \"right_sad.motion\"}},"
    "\"mix\": {\"type\": \"fg.face.mixer/1\", \"inputs\": {\"mesh\": \"head.mesh\", \"left\": \"left_curve.motion\","
    "  \"right\": \"right_curve.motion\"}, \"params\": {\"layout\": \"left_right\"}}}}";

static fe_doc *lr_doc(const fg_registry *reg) {
    fe_doc *doc = fe_doc_new(reg);
    fg_diags d = {0};
    if (fe_doc_set_text(doc, LR_GRAPH, &d)) fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return doc;
}

/* Every region input of the mixer in the plan is wired; their count. */
static size_t wired_regions(const fe_doc *doc, const fg_registry *reg) {
    fg_plan *p = test_plan(doc, reg);
    if (!p) return 0;
    int m = fg_plan_find(p, "mix");
    size_t n = 0;
    for (size_t i = 1; m >= 0 && i < p->nodes[m].input_count; i++) n += p->nodes[m].src_node[i] >= 0;
    if (m < 0 || n + 1 != p->nodes[m].input_count) n = 0;
    fg_plan_free(p);
    return n;
}

static char *layout_text(const fe_doc *doc) { return test_json(fe_layout_doc_get(doc, "mix", NULL, 0)); }

static void test_three_way(const fg_registry *reg) {
    fe_doc *doc = lr_doc(reg);
    fe_history *h = fe_history_new(0);
    char why[256] = "", name[FG_LAYOUT_NAME_MAX] = "";
    char *start = fe_doc_text(doc);
    CHECK(wired_regions(doc, reg) == 2);
    size_t nodes = fe_doc_node_count(doc);

    fe_history_begin(h, doc, "Split region");
    CHECK(fe_layout_doc_split(doc, "mix", "left", 1, name, why, sizeof why) == 0);
    fe_history_end(h, doc);
    CHECK_STR(name, "left_upper");
    char *lay = layout_text(doc);
    CHECK_STR(lay, "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":{\"split\":\"y\",\"at\":0.5,"
                   "\"joint\":0.1,\"a\":\"left\",\"b\":\"left_upper\"}}");
    free(lay);
    /* The new half has a copy of the left chain, so the face looks the same. */
    CHECK(fe_doc_node_count(doc) == nodes + 2);
    CHECK_STR(fe_doc_input_source(doc, "mix", "left_upper"), "left_upper_curve.motion");
    CHECK_STR(fe_doc_input_source(doc, "left_upper_curve", "motion"), "left_upper_happy.motion");
    CHECK_STR(fe_doc_input_source(doc, "left_upper_happy", "phonemes"), "speech.phonemes");
    CHECK_JSON(cJSON_Duplicate(fe_doc_node_params(doc, "left_upper_curve"), 1),
               "{\"curve\":{\"keys\":[[0,0.5],[1,1]]}}");
    CHECK_STR(fe_layout_region_emotion(doc, "mix", "left_upper"), "happy");
    char *after_split = fe_doc_text(doc);

    fe_history_begin(h, doc, "Region emotion");
    CHECK(fe_layout_set_emotion(doc, "mix", "left_upper", "angry", why, sizeof why) == 0);
    fe_history_end(h, doc);
    CHECK(fe_doc_node_count(doc) == nodes + 2); /* the chain was reused */
    CHECK_STR(fe_layout_region_emotion(doc, "mix", "left_upper"), "angry");
    CHECK_STR(fe_layout_region_emotion(doc, "mix", "left"), "happy");
    CHECK(wired_regions(doc, reg) == 3);
    char *end = fe_doc_text(doc);

    CHECK(fe_history_undo(h, doc) == 0);
    char *t = fe_doc_text(doc);
    CHECK_STR(t, after_split);
    free(t);
    CHECK(fe_history_undo(h, doc) == 0);
    t = fe_doc_text(doc);
    CHECK_STR(t, start);
    free(t);
    CHECK(fe_history_redo(h, doc) == 0 && fe_history_redo(h, doc) == 0);
    t = fe_doc_text(doc);
    CHECK_STR(t, end);
    free(t);
    free(start), free(after_split), free(end);
    fe_history_free(h);
    fe_doc_free(doc);
}

static void test_new_chains(const fg_registry *reg) {
    fe_doc *doc = lr_doc(reg);
    char why[256] = "";
    /* A preset with a region nobody feeds yet: set_emotion adds its chain. */
    CHECK(fe_layout_doc_apply_preset(doc, "mix", "left_middle_right", why, sizeof why) == 0);
    CHECK(fe_doc_input_source(doc, "mix", "middle") == NULL);
    CHECK(fe_layout_region_emotion(doc, "mix", "middle") == NULL);
    CHECK(fe_layout_set_emotion(doc, "mix", "middle", "surprised", why, sizeof why) == 0);
    CHECK_STR(fe_doc_input_source(doc, "mix", "middle"), "middle_curve.motion");
    CHECK_STR(fe_doc_input_source(doc, "middle_curve", "motion"), "middle_surprised.motion");
    CHECK_STR(fe_doc_input_source(doc, "middle_surprised", "phonemes"), "speech.phonemes");
    CHECK_JSON(cJSON_Duplicate(fe_doc_node_params(doc, "middle_surprised"), 1),
               "{\"emotion\":\"surprised\",\"seed\":3}");
    double sx, sy, cx, cy, mx, my;
    if (fe_doc_node_pos(doc, "mix", &mx, &my) == 0) {
        CHECK(fe_doc_node_pos(doc, "middle_surprised", &sx, &sy) == 0 &&
              fe_doc_node_pos(doc, "middle_curve", &cx, &cy) == 0);
        CHECK(sx < cx && cx < mx);
    }
    CHECK(wired_regions(doc, reg) == 3);

    /* A sampler that feeds two regions is not changed for one of them. */
    CHECK(fe_doc_connect(doc, "right_curve", "motion", "left_happy", "motion", why, sizeof why) == 0);
    CHECK(fe_layout_set_emotion(doc, "mix", "right", "fear", why, sizeof why) == 0);
    CHECK_STR(fe_layout_region_emotion(doc, "mix", "left"), "happy");
    CHECK_STR(fe_layout_region_emotion(doc, "mix", "right"), "fear");
    CHECK_STR(fe_doc_input_source(doc, "mix", "right"), "right_curve_2.motion");
    CHECK(wired_regions(doc, reg) == 3);

    /* Rename moves the wire; merge drops the merged region's wire. */
    CHECK(fe_layout_doc_rename(doc, "mix", "left", "cheek", why, sizeof why) == 0);
    CHECK_STR(fe_doc_input_source(doc, "mix", "cheek"), "left_curve.motion");
    CHECK(fe_doc_input_source(doc, "mix", "left") == NULL);
    CHECK(wired_regions(doc, reg) == 3);
    CHECK(fe_layout_doc_merge(doc, "mix", "middle", "cheek", why, sizeof why) == 0);
    CHECK(fe_doc_input_source(doc, "mix", "cheek") == NULL);
    CHECK(wired_regions(doc, reg) == 2);
    fe_doc_free(doc);
}

static void test_refusals(const fg_registry *reg) {
    fe_doc *doc = lr_doc(reg);
    char why[256] = "";
    char *before = fe_doc_text(doc);
    CHECK(fe_layout_set_emotion(doc, "mix", "left", "bored", why, sizeof why) == -1);
    CHECK(strstr(why, "unknown emotion \"bored\" (expected neutral, happy, sad") != NULL);
    CHECK(fe_layout_set_emotion(doc, "mix", "nose", "sad", why, sizeof why) == -1);
    CHECK(strstr(why, "mixer \"mix\" has no region \"nose\"") != NULL);
    CHECK(fe_layout_doc_split(doc, "speech", "left", 0, NULL, why, sizeof why) == -1);
    CHECK(strstr(why, "node \"speech\" (fg.tts.espeak/1) has no layout param") != NULL);
    CHECK(fe_layout_doc_split(doc, "ghost", "left", 0, NULL, why, sizeof why) == -1 &&
          strstr(why, "no node \"ghost\""));
    CHECK(fe_layout_doc_merge(doc, "mix", "left", "right", why, sizeof why) == -1 && strstr(why, "would leave one"));
    CHECK(fe_layout_doc_rename(doc, "mix", "left", "right", why, sizeof why) == -1 && strstr(why, "already exists"));
    CHECK(fe_layout_doc_apply_preset(doc, "mix", "thirds", why, sizeof why) == -1 &&
          strstr(why, "unknown layout preset"));
    char *after = fe_doc_text(doc);
    CHECK_STR(after, before);
    free(before), free(after);
    fe_doc_free(doc);
}

/* Each op on the demo: the mixer still validates, one undo step each. */
static void test_demo(const fg_registry *reg) {
    fe_doc *doc = test_open(reg, FG_SOURCE_DIR "/graphs/demo.json");
    CHECK(doc != NULL);
    if (!doc) return;
    fe_history *h = fe_history_new(0);
    char why[256] = "";
    for (int op = 0; op < 8; op++) {
        char *before = fe_doc_text(doc);
        fe_history_begin(h, doc, "layout edit");
        int rc = -1;
        switch (op) {
        case 0:
            /* A drag of the split line: many moves, one step. */
            for (int i = 0; i < 10; i++) rc = fe_layout_doc_set_at(doc, "mix", 0, 0.5 + i * 0.03, why, sizeof why);
            break;
        case 1: rc = fe_layout_doc_set_joint(doc, "mix", 1, 0.3, why, sizeof why); break;
        case 2: rc = fe_layout_doc_split(doc, "mix", "upper", 0, NULL, why, sizeof why); break;
        case 3: rc = fe_layout_doc_merge(doc, "mix", "lower_left", "lower_right", why, sizeof why); break;
        case 4: rc = fe_layout_doc_rename(doc, "mix", "upper", "brow", why, sizeof why); break;
        case 5: rc = fe_layout_set_emotion(doc, "mix", "upper", "disgusted", why, sizeof why); break;
        case 6: rc = fe_layout_doc_apply_preset(doc, "mix", "quadrants", why, sizeof why); break;
        case 7: rc = fe_layout_doc_split(doc, "mix", "lower_right", 1, NULL, why, sizeof why); break;
        }
        fe_history_end(h, doc);
        if (rc) fprintf(stderr, "op %d: %s\n", op, why);
        CHECK(rc == 0);
        /* The preset leaves "upper" dangling for the user to fix: skip it. */
        if (op != 6) {
            fg_plan *p = test_plan(doc, reg);
            CHECK(p != NULL);
            fg_plan_free(p);
        }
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
    fe_history_free(h);
    fe_doc_free(doc);
}

/* How many pairs of nodes overlap on the canvas. */
static int overlapping_pairs(const fe_doc *doc) {
    int pairs = 0;
    size_t n = fe_doc_node_count(doc);
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            const char *a = fe_doc_node_id(doc, i), *b = fe_doc_node_id(doc, j);
            double ax = 0, ay = 0, aw = 0, ah = 0, bx = 0, by = 0, bw = 0, bh = 0;
            fe_doc_node_pos(doc, a, &ax, &ay);
            fe_doc_node_size(doc, a, &aw, &ah);
            fe_doc_node_pos(doc, b, &bx, &by);
            fe_doc_node_size(doc, b, &bw, &bh);
            if (ax < bx + bw && bx < ax + aw && ay < by + bh && by < ay + ah) pairs++;
        }
    return pairs;
}

/* A split on the demo adds its chain where no node is: the demo's column
 * left of the mixer is full, so the chain goes below it. */
static void test_chain_placement(const fg_registry *reg) {
    fe_doc *doc = test_open(reg, FG_SOURCE_DIR "/graphs/demo.json");
    CHECK(doc != NULL);
    if (!doc) return;
    char why[256] = "";
    int before = overlapping_pairs(doc);
    CHECK(fe_layout_doc_split(doc, "mix", "upper", 0, NULL, why, sizeof why) == 0);
    CHECK(fe_layout_doc_split(doc, "mix", "lower_left", 1, NULL, why, sizeof why) == 0);
    int after = overlapping_pairs(doc);
    if (after != before) fprintf(stderr, "overlapping node pairs: %d before the splits, %d after\n", before, after);
    CHECK(after == before);
    fe_doc_free(doc);
}

int main(void) {
    mkdir(FE_TEST_WORK, 0755);
    fg_registry *reg = test_registry();
    test_three_way(reg);
    test_new_chains(reg);
    test_refusals(reg);
    test_demo(reg);
    test_chain_placement(reg);
    fg_registry_free(reg);
    TEST_DONE();
}
