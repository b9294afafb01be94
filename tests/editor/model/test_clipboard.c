/* Copy/paste between documents, as graph JSON: ids kept when free and
 * renamed on a clash, links among the pasted nodes kept (following the
 * renames), links to nodes left behind dropped, positions moved to the
 * paste point; and the selection set the commands fill. */
#include "model_test.h"

static const char *param_text(const fe_doc *doc, const char *node, const char *param) {
    return cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, node), param));
}

static void between_documents(fg_registry *r) {
    fg_diags d = {0};
    fe_doc *demo = fe_doc_open(r, FG_SOURCE_DIR "/graphs/demo.json", &d);
    fe_doc *other = fe_doc_new(r);
    CHECK(demo && other);
    if (!demo || !other) return;
    const char *ids[] = {"upper_angry", "upper_curve", "mix"};
    char *clip = fe_doc_copy(demo, ids, 3);
    CHECK(clip != NULL);
    /* The clipboard is a graph file of its own. */
    cJSON *j = cJSON_Parse(clip);
    CHECK(cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(j, "facegraph")) == 1);
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "nodes")) == 3);
    cJSON_Delete(j);

    fe_selection *s = fe_selection_new();
    CHECK(fe_doc_paste(other, clip, 1000, 500, s, &d) == 0);
    CHECK(fe_selection_count(s) == 3);
    CHECK(fe_doc_has_node(other, "upper_angry") && fe_doc_has_node(other, "mix"));
    CHECK_STR(fe_doc_input_source(other, "upper_curve", "motion"), "upper_angry.motion");
    CHECK_STR(fe_doc_input_source(other, "mix", "upper"), "upper_curve.motion");
    /* Left behind: speech, head, the other curves. */
    CHECK(fe_doc_input_source(other, "upper_angry", "phonemes") == NULL);
    CHECK(fe_doc_input_source(other, "mix", "mesh") == NULL);
    CHECK(fe_doc_input_source(other, "mix", "lower_left") == NULL);
    CHECK_STR(param_text(other, "upper_angry", "emotion"), "angry");
    /* The group keeps its shape, its top-left at the paste point. */
    double ax, ay, bx, by, cx, cy, dx, dy;
    fe_doc_node_pos(demo, "upper_angry", &ax, &ay);
    fe_doc_node_pos(demo, "mix", &bx, &by);
    fe_doc_node_pos(other, "upper_angry", &cx, &cy);
    fe_doc_node_pos(other, "mix", &dx, &dy);
    CHECK(dx - cx == bx - ax && dy - cy == by - ay);
    double minx = 1e9, miny = 1e9;
    for (size_t i = 0; i < fe_doc_node_count(other); i++) {
        double x, y;
        fe_doc_node_pos(other, fe_doc_node_id(other, i), &x, &y);
        if (x < minx) minx = x;
        if (y < miny) miny = y;
    }
    CHECK(minx == 1000 && miny == 500);

    /* Again: every id clashes now. */
    fe_selection_clear(s);
    CHECK(fe_doc_paste(other, clip, 0, 0, s, &d) == 0);
    CHECK_STR(fe_selection_at(s, 0), "upper_angry_2");
    CHECK_STR(fe_doc_input_source(other, "upper_curve_2", "motion"), "upper_angry_2.motion");
    CHECK_STR(fe_doc_input_source(other, "mix_2", "upper"), "upper_curve_2.motion");
    CHECK(fe_doc_node_count(other) == 6);
    fg_diags_print(&d, stderr);
    free(clip);
    fe_selection_free(s);
    fg_diags_free(&d);
    fe_doc_free(demo);
    fe_doc_free(other);
}

/* A whole graph file's text pasted (from a text editor, another file). */
static void paste_a_file(fg_registry *r) {
    char *text = test_read(FG_SOURCE_DIR "/graphs/play.json");
    CHECK(text != NULL);
    fe_doc *doc = fe_doc_new(r);
    fg_diags d = {0};
    CHECK(fe_doc_paste(doc, text, 0, 0, NULL, &d) == 0);
    cJSON *j = cJSON_Parse(text);
    CHECK((int)fe_doc_node_count(doc) == cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "nodes")));
    size_t dangling = 0;
    for (size_t i = 0; i < fe_doc_wire_count(doc); i++) {
        fe_wire w;
        fe_doc_wire(doc, i, &w);
        dangling += w.dangling;
    }
    CHECK(fe_doc_wire_count(doc) > 0 && dangling == 0);
    cJSON_Delete(j);
    free(text);
    fg_diags_free(&d);
    fe_doc_free(doc);
}

/* Clipboard text that is not a graph: refused, nothing changed. */
static void not_a_graph(fg_registry *r) {
    fe_doc *doc = fe_doc_new(r);
    char *before = fe_doc_text(doc);
    fg_diags d = {0};
    CHECK(fe_doc_paste(doc, "just some words", 0, 0, NULL, &d) == -1);
    CHECK(fe_doc_paste(doc, "{\"facegraph\": 1, \"nodes\": {}}", 0, 0, NULL, &d) == -1);
    size_t big = (5u << 20);
    char *huge = malloc(big + 1);
    memset(huge, ' ', big);
    huge[big] = 0;
    CHECK(fe_doc_paste(doc, huge, 0, 0, NULL, &d) == -1);
    char *msg = test_diags_text(&d);
    CHECK(strstr(msg, "clipboard:1:1: malformed JSON") && strstr(msg, "no nodes to paste") &&
          strstr(msg, "more than a graph"));
    char *after = fe_doc_text(doc);
    CHECK(strcmp(before, after) == 0);
    free(msg);
    free(huge);
    free(before);
    free(after);
    fg_diags_free(&d);
    fe_doc_free(doc);
}

static void selection(fg_registry *r) {
    fe_selection *s = fe_selection_new();
    CHECK(fe_selection_count(s) == 0 && fe_selection_active(s) == NULL);
    fe_selection_add(s, "a");
    fe_selection_add(s, "b");
    fe_selection_add(s, "c");
    CHECK_STR(fe_selection_active(s), "c");
    fe_selection_add(s, "a"); /* again: now the active one, still once */
    CHECK(fe_selection_count(s) == 3);
    CHECK_STR(fe_selection_active(s), "a");
    CHECK_STR(fe_selection_ids(s)[0], "b");
    fe_selection_toggle(s, "b");
    CHECK(!fe_selection_has(s, "b") && fe_selection_count(s) == 2);
    fe_selection_toggle(s, "b");
    CHECK(fe_selection_has(s, "b"));
    fe_selection_remove(s, "zzz");
    CHECK(fe_selection_count(s) == 3);

    /* After a removal and its undo, prune keeps what exists. */
    fe_doc *doc = fe_doc_new(r);
    char id1[FE_ID_MAX], id2[FE_ID_MAX];
    fe_doc_add_node(doc, "fg.tts.espeak/1", 0, 0, id1);
    fe_doc_add_node(doc, "fg.viseme.spline/1", 300, 0, id2);
    fe_selection_clear(s);
    fe_selection_add(s, id1);
    fe_selection_add(s, id2);
    CHECK(fe_doc_remove_nodes(doc, fe_selection_ids(s), 1) == 0);
    fe_selection_prune(s, doc);
    CHECK(fe_selection_count(s) == 1);
    CHECK_STR(fe_selection_at(s, 0), "spline");
    /* Removing a node removes its wires and its ui entry. */
    char why[200];
    fe_doc_add_node(doc, "fg.tts.espeak/1", 0, 0, id1);
    CHECK_STR(id1, "espeak");
    CHECK(fe_doc_connect(doc, id2, "phonemes", id1, "phonemes", why, sizeof why) == 0);
    CHECK(fe_doc_wire_count(doc) == 1);
    const char *gone[] = {"espeak"};
    CHECK(fe_doc_remove_nodes(doc, gone, 1) == 0);
    CHECK(fe_doc_wire_count(doc) == 0);
    char *text = fe_doc_text(doc);
    CHECK(!strstr(text, "espeak\":"));
    free(text);
    fe_selection_free(s);
    fe_doc_free(doc);
}

int main(void) {
    fg_registry *r = test_registry();
    between_documents(r);
    paste_a_file(r);
    not_a_graph(r);
    selection(r);
    fg_registry_free(r);
    TEST_DONE();
}
