/* Files: save → load round-trips, unknown "ui" keys survive, unknown node
 * types open as placeholders and lose nothing on save, bad files give a
 * located error; ports follow params and a wire on a vanished port is
 * kept, dangling; the automatic layout has no overlaps. */
#include "model_test.h"

#include <sys/stat.h>
#include <unistd.h>

#define WORK FE_TEST_WORK

static fe_doc *open_file(fg_registry *r, const char *path) {
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, path, &d);
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return doc;
}

static fe_doc *open_text(fg_registry *r, const char *name, const char *text) {
    char *path = fg_strfmt("%s/%s", WORK, name);
    test_write(path, text);
    fe_doc *doc = open_file(r, path);
    free(path);
    return doc;
}

static void round_trip(fg_registry *r) {
    fe_doc *doc = open_file(r, FG_SOURCE_DIR "/graphs/demo.json");
    CHECK(doc != NULL);
    if (!doc) return;
    CHECK(!fe_doc_modified(doc));
    CHECK(fe_doc_has_positions(doc)); /* laid out on open */
    fg_diags d = {0};
    CHECK(fe_doc_save(doc, WORK "/demo.json", &d) == 0);
    fg_diags_print(&d, stderr);
    CHECK_STR(fe_doc_path(doc), WORK "/demo.json");
    char *text = fe_doc_text(doc);
    char *file = test_read(WORK "/demo.json");
    CHECK(file && strcmp(text, file) == 0);
    fe_doc *again = open_file(r, WORK "/demo.json");
    char *text2 = again ? fe_doc_text(again) : NULL;
    CHECK(text2 && strcmp(text, text2) == 0);
    /* The note the demo keeps in "ui" is still there, unchanged. */
    const cJSON *ui = cJSON_GetObjectItemCaseSensitive(fg_graph_json(fe_doc_graph(again)), "ui");
    const cJSON *note = cJSON_GetObjectItemCaseSensitive(ui, "note");
    CHECK(cJSON_IsString(note) && strstr(note->valuestring, "video is the last node"));
    /* What the runner reads is the same graph as the demo's. */
    char *orig = test_read(FG_SOURCE_DIR "/graphs/demo.json");
    cJSON *a = cJSON_Parse(orig), *b = cJSON_Parse(text);
    CHECK(cJSON_Compare(cJSON_GetObjectItemCaseSensitive(a, "nodes"), cJSON_GetObjectItemCaseSensitive(b, "nodes"), 1));
    cJSON_Delete(a);
    cJSON_Delete(b);
    free(orig);
    free(text);
    free(text2);
    free(file);
    fg_diags_free(&d);
    fe_doc_free(again);
    fe_doc_free(doc);
}

static const char *ui_text =
    "{\"facegraph\": 1, \"nodes\": {\n"
    "  \"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hi\"}},\n"
    "  \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"}}},\n"
    " \"ui\": {\"note\": \"keep me\", \"future\": {\"grid\": [8, 8], \"theme\": \"dark\"},\n"
    "        \"nodes\": {\"speech\": {\"pos\": [0, 0], \"color\": \"#ff0000\"}, \"lips\": {\"pos\": [300, 0]}},\n"
    "        \"frames\": [{\"text\": \"speech\", \"rect\": [-10, -10, 600, 200], \"color\": \"blue\"}]}}\n";

static void unknown_ui_keys(fg_registry *r) {
    fe_doc *doc = open_text(r, "ui.json", ui_text);
    CHECK(doc != NULL);
    if (!doc) return;
    CHECK(fe_doc_set_node_pos(doc, "speech", 40, 80) == 0);
    CHECK(fe_doc_set_collapsed(doc, "speech", 1) == 0);
    fe_view v = {10, 20, 2};
    CHECK(fe_doc_set_view(doc, &v) == 0);
    fe_frame f = {"renamed", 0, 0, 100, 50};
    CHECK(fe_doc_set_frame(doc, 0, &f) == 0);
    CHECK(fe_doc_graph_revision(doc) == 1); /* the runner sees no change */
    fg_diags d = {0};
    CHECK(fe_doc_save(doc, NULL, &d) == 0);
    fe_doc *again = open_file(r, WORK "/ui.json");
    CHECK(again != NULL);
    if (again) {
        const cJSON *ui = cJSON_GetObjectItemCaseSensitive(fg_graph_json(fe_doc_graph(again)), "ui");
        cJSON *want = cJSON_Parse("{\"grid\": [8, 8], \"theme\": \"dark\"}");
        CHECK(cJSON_Compare(cJSON_GetObjectItemCaseSensitive(ui, "future"), want, 1));
        cJSON_Delete(want);
        const cJSON *sp = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(ui, "nodes"), "speech");
        CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(sp, "color")), "#ff0000");
        double x, y;
        CHECK(fe_doc_node_pos(again, "speech", &x, &y) == 0 && x == 40 && y == 80);
        CHECK(fe_doc_node_collapsed(again, "speech"));
        fe_view w;
        CHECK(fe_doc_view(again, &w) == 0 && w.x == 10 && w.y == 20 && w.zoom == 2);
        fe_frame g;
        CHECK(fe_doc_frame_count(again) == 1 && fe_doc_frame(again, 0, &g) == 0);
        CHECK_STR(g.text, "renamed");
        const cJSON *fr = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(ui, "frames"), 0);
        CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(fr, "color")), "blue");
        CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(ui, "note")), "keep me");
    }
    fg_diags_free(&d);
    fe_doc_free(again);
    fe_doc_free(doc);
}

static const char *mystery_text =
    "{\"facegraph\": 1, \"nodes\": {\n"
    "  \"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hi\"}},\n"
    "  \"mystery\": {\"type\": \"fg.mystery.filter/3\", \"inputs\": {\"in\": \"speech.phonemes\"},\n"
    "              \"params\": {\"strength\": 0.25, \"table\": {\"a\": [1, 2, 3]}}},\n"
    "  \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": \"mystery.phonemes\"}}}}\n";

static void unknown_type(fg_registry *r) {
    fe_doc *doc = open_text(r, "mystery.json", mystery_text);
    CHECK(doc != NULL);
    if (!doc) return;
    CHECK(fe_doc_node_type(doc, "mystery") == NULL);
    const char *why = fe_doc_node_missing(doc, "mystery");
    CHECK(why && strstr(why, "fg.mystery.filter/3"));
    CHECK(fe_doc_node_missing(doc, "lips") == NULL);
    const fe_port *p;
    CHECK(fe_doc_inputs(doc, "mystery", &p) == 1 && strcmp(p[0].id, "in") == 0);
    CHECK(fe_doc_outputs(doc, "mystery", &p) == 1 && strcmp(p[0].id, "phonemes") == 0);
    CHECK(!fe_doc_input_dangling(doc, "lips", "phonemes"));
    /* Edits elsewhere, then save: the placeholder is as it was. */
    CHECK(fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("Hello")) == 0);
    CHECK(fe_doc_set_node_pos(doc, "mystery", 5, 5) == 0);
    /* Its params can be edited too (whatever the plugin would say). */
    fg_diags d = {0};
    CHECK(fe_doc_save(doc, NULL, &d) == 0);
    char *saved = test_read(WORK "/mystery.json");
    cJSON *a = cJSON_Parse(mystery_text), *b = cJSON_Parse(saved);
    const cJSON *na = cJSON_GetObjectItemCaseSensitive(a, "nodes"), *nb = cJSON_GetObjectItemCaseSensitive(b, "nodes");
    CHECK(cJSON_Compare(cJSON_GetObjectItemCaseSensitive(na, "mystery"),
                        cJSON_GetObjectItemCaseSensitive(nb, "mystery"), 1));
    CHECK(cJSON_Compare(cJSON_GetObjectItemCaseSensitive(na, "lips"), cJSON_GetObjectItemCaseSensitive(nb, "lips"), 1));
    cJSON_Delete(a);
    cJSON_Delete(b);
    free(saved);
    fg_diags_free(&d);
    fe_doc_free(doc);
}

/* A type whose plugin file the index knows but which is gone: the reason
 * names the file. */
static void missing_plugin_file(void) {
    mkdir(WORK "/plugins", 0755);
    char *so = test_read(FG_PLUGIN_BUILD_DIR "/fg_life.so");
    CHECK(so != NULL);
    FILE *f = fopen(WORK "/plugins/fg_life.so", "wb");
    struct stat st;
    stat(FG_PLUGIN_BUILD_DIR "/fg_life.so", &st);
    if (f && so) fwrite(so, 1, (size_t)st.st_size, f);
    if (f) fclose(f);
    free(so);
    sleep(3); /* the index leaves out files changed in the last 2 s */
    char *dirs[] = {WORK "/plugins"};
    unlink(WORK "/index.json");
    fg_registry *r1 = fg_registry_new();
    fg_registry_scan_dirs(r1, dirs, 1, WORK "/index.json");
    fg_registry_free(r1);
    unlink(WORK "/plugins/fg_life.so");
    fg_registry *r2 = fg_registry_new();
    fg_registry_scan_dirs(r2, dirs, 1, WORK "/index.json");
    fe_doc *doc = open_text(r2, "blink.json",
                            "{\"facegraph\": 1, \"nodes\": {\"blink\": {\"type\": \"fg.life.blink/1\", "
                            "\"params\": {\"seed\": 5}}}}\n");
    CHECK(doc != NULL);
    const char *why = doc ? fe_doc_node_missing(doc, "blink") : NULL;
    if (why) fprintf(stderr, "missing: %s\n", why);
    CHECK(why && strstr(why, "fg.life.blink/1") && strstr(why, "fg_life.so"));
    fe_doc_free(doc);
    fg_registry_free(r2);
}

/* The diagnostic of a file that does not open, as one line. */
static char *open_error(fg_registry *r, const char *name, const char *text) {
    char *path = fg_strfmt("%s/%s", WORK, name);
    if (text) test_write(path, text);
    else unlink(path);
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, path, &d);
    CHECK(doc == NULL);
    fe_doc_free(doc);
    char *msg = test_diags_text(&d);
    fprintf(stderr, "%s", msg);
    fg_diags_free(&d);
    free(path);
    return msg;
}

static void bad_files(fg_registry *r) {
    char *m = open_error(r, "malformed.json", "{\"facegraph\": 1,\n \"nodes\": {\"a\": }\n}\n");
    CHECK(strstr(m, WORK "/malformed.json:2:") && strstr(m, "malformed JSON"));
    free(m);
    m = open_error(r, "future.json", "{\"facegraph\": 2, \"nodes\": {}}\n");
    CHECK(strstr(m, WORK "/future.json:1:15: facegraph: ") && strstr(m, "newer"));
    free(m);
    m = open_error(r, "noversion.json", "{\"nodes\": {}}\n");
    CHECK(strstr(m, WORK "/noversion.json:1:1") && strstr(m, "missing \"facegraph\""));
    free(m);
    m = open_error(r, "badnode.json", "{\"facegraph\": 1, \"nodes\": {\n  \"a\": [1, 2]}}\n");
    CHECK(strstr(m, WORK "/badnode.json:2:8: nodes.a: expected a node object"));
    free(m);
    m = open_error(r, "badui.json", "{\"facegraph\": 1, \"nodes\": {}, \"ui\": 3}\n");
    CHECK(strstr(m, WORK "/badui.json:1:37: ui: "));
    free(m);
    m = open_error(r, "missing.json", NULL);
    CHECK(strstr(m, WORK "/missing.json") && strstr(m, "cannot open"));
    free(m);

    /* Bad text into an open document: refused, the document unchanged. */
    fe_doc *doc = fe_doc_new(r);
    char *before = fe_doc_text(doc);
    fg_diags d = {0};
    CHECK(fe_doc_set_text(doc, "{\"facegraph\": 7, \"nodes\": {}}", &d) == -1);
    CHECK(d.count == 1);
    char *after = fe_doc_text(doc);
    CHECK(strcmp(before, after) == 0);
    /* Nor does a bad clipboard change anything. */
    fg_diags_clear(&d);
    CHECK(fe_doc_paste(doc, "{\"nodes\": [", 0, 0, NULL, &d) == -1);
    char *m2 = test_diags_text(&d);
    CHECK(strstr(m2, "clipboard:1:"));
    free(m2);
    CHECK(fe_doc_save(doc, NULL, &d) == -1); /* untitled: needs a name */
    fg_diags_free(&d);
    free(before);
    free(after);
    fe_doc_free(doc);
}

static int has_input(fe_doc *doc, const char *node, const char *port) {
    const fe_port *p;
    size_t n = fe_doc_inputs(doc, node, &p);
    for (size_t i = 0; i < n; i++)
        if (strcmp(p[i].id, port) == 0) return 1;
    return 0;
}

static void ports_follow_params(fg_registry *r) {
    fe_doc *doc = open_file(r, FG_SOURCE_DIR "/graphs/demo.json");
    fe_history *h = fe_history_new(0);
    if (!doc) return;
    CHECK(has_input(doc, "mix", "upper") && has_input(doc, "mix", "lower_left") &&
          has_input(doc, "mix", "lower_right"));
    CHECK(!has_input(doc, "mix", "left"));
    CHECK(!fe_doc_input_dangling(doc, "mix", "upper"));
    fe_history_begin(h, doc, "layout");
    cJSON *layout = cJSON_Parse("{\"split\": \"x\", \"at\": 0.5, \"joint\": 0.1, \"a\": \"left\", \"b\": \"right\"}");
    CHECK(fe_doc_set_param(doc, "mix", "layout", layout) == 0);
    fe_history_end(h, doc);
    CHECK(has_input(doc, "mix", "left") && has_input(doc, "mix", "right") && !has_input(doc, "mix", "upper"));
    CHECK(fe_doc_input_dangling(doc, "mix", "upper"));
    CHECK(fe_doc_input_dangling(doc, "mix", "lower_left"));
    CHECK(!fe_doc_input_dangling(doc, "mix", "mesh"));
    size_t dangling = 0;
    for (size_t i = 0; i < fe_doc_wire_count(doc); i++) {
        fe_wire w;
        fe_doc_wire(doc, i, &w);
        dangling += w.dangling;
    }
    CHECK(dangling == 3);
    /* The deformer's layer inputs follow its "layers". */
    CHECK(fe_doc_set_param(doc, "deform", "layers", cJSON_CreateNumber(1)) == 0);
    CHECK(!has_input(doc, "deform", "layer_2") && fe_doc_input_dangling(doc, "deform", "layer_2"));
    /* The dangling wires are saved as they are. */
    fg_diags d = {0};
    CHECK(fe_doc_save(doc, WORK "/dangling.json", &d) == 0);
    char *saved = test_read(WORK "/dangling.json");
    cJSON *j = cJSON_Parse(saved);
    const cJSON *mix = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "nodes"), "mix");
    const cJSON *in = cJSON_GetObjectItemCaseSensitive(mix, "inputs");
    CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(in, "upper")), "upper_curve.motion");
    CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(in, "lower_left")), "lower_left_curve.motion");
    cJSON_Delete(j);
    free(saved);
    /* Fixing it: wire the new region, drop the stale wire. */
    char why[200];
    CHECK(fe_doc_connect(doc, "mix", "left", "upper_curve", "motion", why, sizeof why) == 0);
    CHECK(fe_doc_disconnect(doc, "mix", "upper") == 0);
    CHECK(!fe_doc_input_dangling(doc, "mix", "left"));
    /* A layout ports() refuses: the node keeps the ports its links name. */
    CHECK(fe_doc_set_param(doc, "mix", "layout", cJSON_Parse("{\"split\": \"q\"}")) == 0);
    CHECK(fe_doc_ports_error(doc, "mix") != NULL);
    if (fe_doc_ports_error(doc, "mix")) fprintf(stderr, "ports error: %s\n", fe_doc_ports_error(doc, "mix"));
    CHECK(has_input(doc, "mix", "left"));
    fg_diags_free(&d);
    fe_history_free(h);
    fe_doc_free(doc);
}

static int overlap(double ax, double ay, double aw, double ah, double bx, double by, double bw, double bh) {
    return ax < bx + bw && bx < ax + aw && ay < by + bh && by < ay + ah;
}

static void auto_layout(fg_registry *r) {
    fe_doc *doc = open_file(r, FG_SOURCE_DIR "/graphs/demo.json");
    if (!doc) return;
    size_t n = fe_doc_node_count(doc);
    CHECK(n == 19);
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            const char *a = fe_doc_node_id(doc, i), *b = fe_doc_node_id(doc, j);
            double ax, ay, aw, ah, bx, by, bw, bh;
            CHECK(fe_doc_node_pos(doc, a, &ax, &ay) == 0 && fe_doc_node_pos(doc, b, &bx, &by) == 0);
            fe_doc_node_size(doc, a, &aw, &ah);
            fe_doc_node_size(doc, b, &bw, &bh);
            if (overlap(ax, ay, aw, ah, bx, by, bw, bh)) fprintf(stderr, "%s overlaps %s\n", a, b);
            CHECK(!overlap(ax, ay, aw, ah, bx, by, bw, bh));
        }
    /* Sources to the left of what they feed. */
    for (size_t i = 0; i < fe_doc_wire_count(doc); i++) {
        fe_wire w;
        fe_doc_wire(doc, i, &w);
        double sx, sy, dx, dy;
        fe_doc_node_pos(doc, w.src_node, &sx, &sy);
        fe_doc_node_pos(doc, w.node, &dx, &dy);
        CHECK(sx + FE_NODE_WIDTH < dx);
    }
    fe_doc_free(doc);
}

/* A file where one node has no position: the others stay put. */
static void partly_positioned(fg_registry *r) {
    fe_doc *doc =
        open_text(r, "partly.json",
                  "{\"facegraph\": 1, \"nodes\": {\n"
                  "  \"speech\": {\"type\": \"fg.tts.espeak/1\"},\n"
                  "  \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"}},\n"
                  "  \"head\": {\"type\": \"fg.head.default/1\"}},\n"
                  " \"ui\": {\"nodes\": {\"speech\": {\"pos\": [500, 100]}, \"lips\": {\"pos\": [100, 400]}}}}\n");
    CHECK(doc != NULL);
    if (!doc) return;
    double x, y;
    CHECK(fe_doc_node_pos(doc, "speech", &x, &y) == 0 && x == 500 && y == 100);
    CHECK(fe_doc_node_pos(doc, "lips", &x, &y) == 0 && x == 100 && y == 400);
    CHECK(fe_doc_node_pos(doc, "head", &x, &y) == 0 && x >= 500 + FE_NODE_WIDTH);
    CHECK(!fe_doc_modified(doc));
    fe_doc_free(doc);
}

/* Every graph of tests/framework/errors: it opens (and a save round-trips), or it
 * is refused with diagnostics that name the file. */
static void error_graphs(fg_registry *r) {
    FILE *ls = popen("ls " FG_SOURCE_DIR "/tests/framework/errors/*.json", "r");
    char line[4096];
    int opened = 0, refused = 0;
    while (ls && fgets(line, sizeof line, ls)) {
        line[strcspn(line, "\n")] = 0;
        fg_diags d = {0};
        fe_doc *doc = fe_doc_open(r, line, &d);
        if (doc) {
            opened++;
            char *a = fe_doc_text(doc);
            CHECK(fe_doc_save(doc, WORK "/errors-copy.json", &d) == 0);
            fe_doc *b = fe_doc_open(r, WORK "/errors-copy.json", &d);
            char *t = b ? fe_doc_text(b) : NULL;
            CHECK(t && strcmp(a, t) == 0);
            free(a);
            free(t);
            fe_doc_free(b);
        } else {
            refused++;
            CHECK(d.count > 0);
            for (size_t i = 0; i < d.count; i++) CHECK(d.items[i].file && strcmp(d.items[i].file, line) == 0);
        }
        fe_doc_free(doc);
        fg_diags_free(&d);
    }
    if (ls) pclose(ls);
    fprintf(stderr, "tests/framework/errors: %d open, %d refused\n", opened, refused);
    CHECK(opened > 10 && refused > 10);
}

int main(void) {
    mkdir(WORK, 0755);
    fg_registry *r = test_registry();
    round_trip(r);
    unknown_ui_keys(r);
    unknown_type(r);
    bad_files(r);
    ports_follow_params(r);
    auto_layout(r);
    partly_positioned(r);
    error_graphs(r);
    fg_registry_free(r);
    missing_plugin_file();
    TEST_DONE();
}
