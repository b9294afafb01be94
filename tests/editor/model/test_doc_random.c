/* Random edits with undo and redo mixed in (a fixed seed, so a failure
 * repeats): after every undo and redo the text is exactly the one the
 * history says, and nothing reads freed memory (run under ASan). */
#include "model_test.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ull;
static unsigned pick(unsigned n) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return n ? (unsigned)(rng % n) : 0;
}

static const char *random_node(const fe_doc *doc) {
    size_t n = fe_doc_node_count(doc);
    return n ? fe_doc_node_id(doc, pick((unsigned)n)) : NULL;
}

static void random_edit(fe_doc *doc, const fg_registry *r) {
    char id[FE_ID_MAX], why[200];
    const char *a = random_node(doc), *b = random_node(doc);
    const fe_port *ins, *outs;
    switch (pick(11)) {
    case 0: {
        const fg_node_type *t = fg_registry_type(r, pick((unsigned)fg_registry_type_count(r)));
        fe_doc_add_node(doc, t->full_id, pick(2000), pick(2000), id);
        break;
    }
    case 1:
    case 9:
    case 10:
        if (a) fe_doc_remove_nodes(doc, &a, 1);
        break;
    case 2:
    case 3: {
        if (!a || !b) break;
        size_t ni = fe_doc_inputs(doc, a, &ins), no = fe_doc_outputs(doc, b, &outs);
        if (ni && no)
            fe_doc_connect(doc, a, ins[pick((unsigned)ni)].id, b, outs[pick((unsigned)no)].id, why, sizeof why);
        break;
    }
    case 4: {
        if (!a) break;
        size_t ni = fe_doc_inputs(doc, a, &ins);
        if (ni) fe_doc_disconnect(doc, a, ins[pick((unsigned)ni)].id);
        break;
    }
    case 5:
        if (a) fe_doc_set_node_pos(doc, a, pick(3000), pick(3000));
        break;
    case 6: {
        const char *ids[2] = {a, b};
        if (a && b) fe_doc_duplicate(doc, ids, 2, NULL);
        break;
    }
    case 7: {
        const char *ids[2] = {a, b};
        char *clip = a && b ? fe_doc_copy(doc, ids, 2) : NULL;
        fg_diags d = {0};
        if (clip) fe_doc_paste(doc, clip, pick(500), pick(500), NULL, &d);
        fg_diags_free(&d);
        free(clip);
        break;
    }
    case 8: {
        const fg_node_type *t = a ? fe_doc_node_type(doc, a) : NULL;
        if (t && t->desc->param_count) {
            const fg_param_desc *p = fg_desc_param(t->desc, pick((unsigned)t->desc->param_count));
            fe_doc_set_param(doc, a, p->id, pick(3) ? cJSON_Parse(p->default_json) : NULL);
        }
        break;
    }
    }
}

int main(void) {
    fg_registry *r = test_registry();
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, FG_SOURCE_DIR "/graphs/demo.json", &d);
    fe_history *h = fe_history_new(50);
    CHECK(doc && h);
    if (!doc || !h) return 1;
    /* texts[k]: the document after k steps of the current history line. */
    enum { MAX = 4000 };
    char **texts = calloc(MAX, sizeof *texts);
    size_t at = 0, top = 0, undos = 0, redos = 0, edits = 0;
    texts[0] = fe_doc_text(doc);
    for (int i = 0; i < 800 && at + 1 < MAX; i++) {
        unsigned op = pick(10);
        if (op < 2 && fe_history_can_undo(h)) {
            CHECK(fe_history_undo(h, doc) == 0);
            at--;
            undos++;
        } else if (op < 4 && fe_history_can_redo(h)) {
            CHECK(fe_history_redo(h, doc) == 0);
            at++;
            redos++;
        } else {
            fe_history_begin(h, doc, "edit");
            int n = 1 + (int)pick(3);
            for (int k = 0; k < n; k++) random_edit(doc, r);
            if (!fe_history_end(h, doc)) continue;
            for (size_t k = at + 1; k <= top; k++) {
                free(texts[k]);
                texts[k] = NULL;
            }
            texts[++at] = fe_doc_text(doc);
            top = at;
            edits++;
            continue;
        }
        char *t = fe_doc_text(doc);
        if (strcmp(t, texts[at]) != 0) fprintf(stderr, "step %d: text differs from the history's\n", i);
        CHECK(strcmp(t, texts[at]) == 0);
        free(t);
        /* Touch every node, port and wire of the restored document. */
        for (size_t k = 0; k < fe_doc_wire_count(doc); k++) {
            fe_wire w;
            fe_doc_wire(doc, k, &w);
            CHECK(fe_doc_has_node(doc, w.node));
        }
    }
    fprintf(stderr, "%zu gestures, %zu undos, %zu redos; %zu nodes at the end; history %zu bytes\n", edits, undos,
            redos, fe_doc_node_count(doc), fe_history_bytes(h));
    CHECK(edits > 250 && undos > 60 && redos > 10);
    CHECK(fe_history_undo_count(h) <= 50);
    for (size_t k = 0; k <= top; k++) free(texts[k]);
    free(texts);
    fg_diags_free(&d);
    fe_history_free(h);
    fe_doc_free(doc);
    fg_registry_free(r);
    TEST_DONE();
}
