/* Every command of the document, one undo step each on graphs/demo.json:
 * after undo the text is the text before, byte for byte; after redo the
 * text after.  Then all of them in a row, undone and redone as a whole. */
#include "model_test.h"

static int cmd_add(fe_doc *doc) {
    char id[FE_ID_MAX];
    int rc = fe_doc_add_node(doc, "fg.intensity.curve/1", 120, 640, id);
    CHECK_STR(id, "curve");
    return rc;
}

static int cmd_remove(fe_doc *doc) {
    const char *ids[] = {"blink", "gaze"};
    return fe_doc_remove_nodes(doc, ids, 2);
}

static int cmd_connect(fe_doc *doc) {
    char why[200];
    return fe_doc_connect(doc, "cues", "intensity_4", "upper_curve", "curve", why, sizeof why);
}

static int cmd_disconnect(fe_doc *doc) { return fe_doc_disconnect(doc, "deform", "layer_2"); }

static int cmd_replace_wire(fe_doc *doc) {
    char why[200];
    CHECK_STR(fe_doc_input_source(doc, "deform", "layer_2"), "gaze.motion");
    int rc = fe_doc_connect(doc, "deform", "layer_2", "blink", "motion", why, sizeof why);
    CHECK_STR(fe_doc_input_source(doc, "deform", "layer_2"), "blink.motion");
    return rc;
}

static int cmd_set_param(fe_doc *doc) {
    return fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("Hello there, how are you?"));
}

static int cmd_set_key(fe_doc *doc) {
    cJSON *curve = cJSON_Parse("{\"keys\": [[0, 0.4], [0.8, 0.7], [2.0, 1], [3.0, 0.6]], \"interp\": \"monotone\"}");
    return fe_doc_set_param(doc, "lower_left_curve", "curve", curve);
}

static int cmd_unset_param(fe_doc *doc) { return fe_doc_set_param(doc, "blink", "seed", NULL); }

static int cmd_move(fe_doc *doc) {
    /* A drag: many moves, one step. */
    int rc = 0;
    for (int i = 1; i <= 20; i++) rc |= fe_doc_set_node_pos(doc, "mix", 300 + i * 7.5, 40 - i * 2.25);
    return rc;
}

static int cmd_collapse(fe_doc *doc) { return fe_doc_set_collapsed(doc, "mix", 1); }

static int cmd_duplicate(fe_doc *doc) {
    const char *ids[] = {"upper_angry", "upper_curve"};
    fe_selection *s = fe_selection_new();
    int rc = fe_doc_duplicate(doc, ids, 2, s);
    CHECK(fe_selection_count(s) == 2);
    CHECK_STR(fe_selection_at(s, 1), "upper_curve_2");
    /* The copy of the curve reads the copy of the sampler. */
    CHECK_STR(fe_doc_input_source(doc, "upper_curve_2", "motion"), "upper_angry_2.motion");
    CHECK_STR(fe_doc_input_source(doc, "upper_angry_2", "phonemes"), "speech.phonemes");
    fe_selection_free(s);
    return rc;
}

static int cmd_paste(fe_doc *doc) {
    const char *ids[] = {"lips", "speech"};
    char *clip = fe_doc_copy(doc, ids, 2);
    fg_diags d = {0};
    fe_selection *s = fe_selection_new();
    int rc = fe_doc_paste(doc, clip, 900, 900, s, &d);
    CHECK(fe_selection_count(s) == 2);
    CHECK_STR(fe_doc_input_source(doc, "lips_2", "phonemes"), "speech_2.phonemes");
    double x, y;
    CHECK(fe_doc_node_pos(doc, "speech_2", &x, &y) == 0 && x == 900 && y == 900);
    fe_selection_free(s);
    fg_diags_free(&d);
    free(clip);
    return rc;
}

static int cmd_frame_add(fe_doc *doc) {
    fe_frame f = {"speech and lips", -20, -40, 520, 300};
    return fe_doc_add_frame(doc, &f) >= 0 ? 0 : -1;
}

static int cmd_frame_edit(fe_doc *doc) {
    fe_frame f = {"first", 0, 0, 100, 100};
    int i = fe_doc_add_frame(doc, &f);
    fe_frame g = {"renamed", 10, 10, 200, 150};
    return i >= 0 ? fe_doc_set_frame(doc, (size_t)i, &g) : -1;
}

static int cmd_view(fe_doc *doc) {
    fe_view v = {-150, 75.5, 1.75};
    return fe_doc_set_view(doc, &v);
}

/* Collapsing a node makes it shorter: the layout packs its layer tighter. */
static int cmd_auto_layout(fe_doc *doc) {
    fe_doc_set_collapsed(doc, "upper_angry", 1);
    return fe_doc_auto_layout(doc);
}

typedef struct command {
    const char *name;
    int (*run)(fe_doc *doc);
} command;

static const command commands[] = {
    {"add", cmd_add},
    {"connect", cmd_connect},
    {"replace wire", cmd_replace_wire},
    {"disconnect", cmd_disconnect},
    {"set param", cmd_set_param},
    {"set intensity key", cmd_set_key},
    {"unset param", cmd_unset_param},
    {"move", cmd_move},
    {"collapse", cmd_collapse},
    {"duplicate", cmd_duplicate},
    {"paste", cmd_paste},
    {"frame add", cmd_frame_add},
    {"frame edit", cmd_frame_edit},
    {"view", cmd_view},
    {"auto layout", cmd_auto_layout},
    {"remove", cmd_remove},
};
/* In this order each command also applies after all those before it. */
#define N_COMMANDS (sizeof commands / sizeof commands[0])

/* Read every node, port and wire (under ASan: nothing points into a
 * replaced document). */
static size_t walk(const fe_doc *doc) {
    size_t sum = 0;
    for (size_t i = 0; i < fe_doc_node_count(doc); i++) {
        const char *id = fe_doc_node_id(doc, i);
        const fe_port *p;
        size_t n = fe_doc_inputs(doc, id, &p);
        for (size_t k = 0; k < n; k++) sum += strlen(p[k].id);
        sum += strlen(id) + fe_doc_outputs(doc, id, &p);
    }
    for (size_t i = 0; i < fe_doc_wire_count(doc); i++) {
        fe_wire w;
        fe_doc_wire(doc, i, &w);
        sum += strlen(w.node) + strlen(w.port) + strlen(w.src_node) + strlen(w.src_port);
    }
    return sum;
}

static fe_doc *open_demo(fg_registry *r) {
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, FG_SOURCE_DIR "/graphs/demo.json", &d);
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return doc;
}

static void one_by_one(fg_registry *r) {
    for (size_t i = 0; i < N_COMMANDS; i++) {
        fe_doc *doc = open_demo(r);
        fe_history *h = fe_history_new(0);
        CHECK(doc && h);
        if (!doc || !h) return;
        char *before = fe_doc_text(doc);
        size_t walked = walk(doc);
        uint64_t rev = fe_doc_revision(doc);
        fe_history_begin(h, doc, commands[i].name);
        int rc = commands[i].run(doc);
        int recorded = fe_history_end(h, doc);
        char *after = fe_doc_text(doc);
        if (rc || !recorded || strcmp(before, after) == 0)
            fprintf(stderr, "command \"%s\": rc %d, recorded %d, changed %d\n", commands[i].name, rc, recorded,
                    strcmp(before, after) != 0);
        CHECK(rc == 0 && recorded && strcmp(before, after) != 0);
        CHECK(fe_doc_revision(doc) > rev);
        CHECK(fe_doc_modified(doc));
        CHECK_STR(fe_history_undo_label(h), commands[i].name);

        CHECK(fe_history_undo(h, doc) == 0);
        char *undone = fe_doc_text(doc);
        if (strcmp(undone, before) != 0) fprintf(stderr, "undo of \"%s\" differs\n", commands[i].name);
        CHECK(strcmp(undone, before) == 0);
        CHECK(walk(doc) == walked);
        CHECK(!fe_doc_modified(doc));
        CHECK(fe_history_can_redo(h) && !fe_history_can_undo(h));

        CHECK(fe_history_redo(h, doc) == 0);
        char *redone = fe_doc_text(doc);
        if (strcmp(redone, after) != 0) fprintf(stderr, "redo of \"%s\" differs\n", commands[i].name);
        CHECK(strcmp(redone, after) == 0);
        free(before);
        free(after);
        free(undone);
        free(redone);
        fe_history_free(h);
        fe_doc_free(doc);
    }
}

static void all_in_a_row(fg_registry *r) {
    fe_doc *doc = open_demo(r);
    fe_history *h = fe_history_new(0);
    if (!doc || !h) return;
    char *texts[N_COMMANDS + 1];
    texts[0] = fe_doc_text(doc);
    for (size_t i = 0; i < N_COMMANDS; i++) {
        fe_history_begin(h, doc, commands[i].name);
        commands[i].run(doc);
        fe_history_end(h, doc);
        texts[i + 1] = fe_doc_text(doc);
    }
    CHECK(fe_history_undo_count(h) == N_COMMANDS);
    for (size_t i = N_COMMANDS; i-- > 0;) {
        CHECK(fe_history_undo(h, doc) == 0);
        char *t = fe_doc_text(doc);
        CHECK(strcmp(t, texts[i]) == 0);
        free(t);
    }
    CHECK(fe_history_undo(h, doc) == -1);
    for (size_t i = 1; i <= N_COMMANDS; i++) {
        CHECK(fe_history_redo(h, doc) == 0);
        char *t = fe_doc_text(doc);
        CHECK(strcmp(t, texts[i]) == 0);
        free(t);
    }
    CHECK(!fe_history_can_redo(h));
    for (size_t i = 0; i <= N_COMMANDS; i++) free(texts[i]);
    fe_history_free(h);
    fe_doc_free(doc);
}

/* A refused wire, a gesture that changes nothing: no step. */
static void no_step_without_change(fg_registry *r) {
    fe_doc *doc = open_demo(r);
    fe_history *h = fe_history_new(0);
    if (!doc || !h) return;
    char why[200] = "";
    fe_history_begin(h, doc, "connect");
    CHECK(fe_doc_connect(doc, "cues", "intensity_4", "head", "mesh", why, sizeof why) == -1);
    CHECK(fe_history_end(h, doc) == 0);
    CHECK(strstr(why, "fg.mesh/1") && strstr(why, "fg.track/1"));
    CHECK(fe_doc_connect(doc, "speech", "text", "lips", "motion", why, sizeof why) == -1);
    CHECK(fe_doc_connect(doc, "speech", "text", "speech", "phonemes", why, sizeof why) == -1);
    CHECK(strstr(why, "itself"));
    /* lips reads speech: speech reading lips would be a cycle. */
    CHECK(fe_doc_connect(doc, "upper_angry", "phonemes", "upper_curve", "motion", why, sizeof why) == -1);
    fe_history_begin(h, doc, "drag back");
    fe_doc_set_node_pos(doc, "mix", 1, 2);
    double x, y;
    fe_doc_node_pos(doc, "lips", &x, &y);
    fe_doc_set_node_pos(doc, "lips", x, y);
    fe_history_cancel(h, doc);
    CHECK(!fe_history_can_undo(h));
    CHECK(!fe_doc_modified(doc));
    /* Nested begin/end: one step. */
    fe_history_begin(h, doc, "outer");
    fe_history_begin(h, doc, "inner");
    fe_doc_set_collapsed(doc, "mix", 1);
    CHECK(fe_history_end(h, doc) == 0);
    fe_doc_set_collapsed(doc, "lips", 1);
    CHECK(fe_history_end(h, doc) == 1);
    CHECK(fe_history_undo_count(h) == 1);
    CHECK_STR(fe_history_undo_label(h), "outer");
    fe_history_free(h);
    fe_doc_free(doc);
}

/* The cap: the oldest steps go. */
static void capped(fg_registry *r) {
    fe_doc *doc = open_demo(r);
    fe_history *h = fe_history_new(5);
    if (!doc || !h) return;
    for (int i = 0; i < 12; i++) {
        fe_history_begin(h, doc, "move");
        fe_doc_set_node_pos(doc, "mix", i, i);
        fe_history_end(h, doc);
    }
    CHECK(fe_history_undo_count(h) == 5);
    CHECK(fe_history_bytes(h) > 0);
    int undone = 0;
    while (fe_history_undo(h, doc) == 0) undone++;
    CHECK(undone == 5);
    double x, y;
    CHECK(fe_doc_node_pos(doc, "mix", &x, &y) == 0 && x == 6);
    fe_history_free(h);
    fe_doc_free(doc);
}

int main(void) {
    fg_registry *r = test_registry();
    one_by_one(r);
    all_in_a_row(r);
    no_step_without_change(r);
    capped(r);
    fg_registry_free(r);
    TEST_DONE();
}
