/* The descriptor rules (fg_desc_check.h) that the registry and
 * check-plugin share: which findings refuse a file, which only fail the
 * checker, and that a sink can stop the walk at the first refusal. */
#include "fg_desc_check.h"

#include "fg_check.h"

#include <stdio.h>
#include <string.h>

typedef struct tally {
    int count[FG_DESC_REFUSE + 1];
    char first_refusal[512];
    char first_fail[512];
    int stop_at_refusal;
} tally;

static int count_finding(void *user, fg_desc_level level, const char *subject, const char *message) {
    tally *t = user;
    t->count[level]++;
    char *slot = level == FG_DESC_REFUSE ? t->first_refusal : level == FG_DESC_FAIL ? t->first_fail : NULL;
    if (slot && !slot[0]) snprintf(slot, sizeof t->first_refusal, "%s: %s", subject ? subject : "(file)", message);
    return level == FG_DESC_REFUSE && t->stop_at_refusal;
}

static int process_ok(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst, (void)p, (void)in, (void)out, (void)h;
    return FG_OK;
}

static fg_param_desc params[] = {
    {.struct_size = sizeof(fg_param_desc),
     .id = "gain",
     .type = FG_PARAM_FLOAT,
     .default_json = "1",
     .min = 0,
     .max = 2,
     .doc = "A factor."},
};
static fg_port_desc ports[] = {
    {.struct_size = sizeof(fg_port_desc), .id = "a", .type = FG_TYPE_TRACK, .doc = "A track."},
    {.struct_size = sizeof(fg_port_desc), .id = "b", .type = FG_TYPE_TRACK, .doc = "Another."},
};

static fg_node_desc good_node(void) {
    return (fg_node_desc){.struct_size = sizeof(fg_node_desc),
                          .id = "test.node",
                          .version_major = 1,
                          .name = "Node",
                          .category = "test",
                          .doc = "A node.",
                          .param_count = 1,
                          .params = params,
                          .input_count = 2,
                          .inputs = ports,
                          .output_count = 1,
                          .outputs = ports,
                          .process = process_ok};
}

/* Walks node d as the only node of a plugin. */
static tally check_node(const fg_node_desc *d, int stop) {
    const fg_node_desc *nodes[] = {d};
    fg_plugin_entry e = {.struct_size = sizeof e,
                         .abi_major = FG_ABI_MAJOR,
                         .abi_minor = FG_ABI_MINOR,
                         .id = "test",
                         .version = "1.0.0",
                         .description = "d",
                         .node_count = 1,
                         .nodes = nodes};
    tally t = {.stop_at_refusal = stop};
    fg_desc_sink sink = {count_finding, &t};
    CHECK(fg_desc_check_entry(&e, &sink) == 0);
    int rc = fg_desc_check_node(&e, 0, &sink);
    CHECK((rc != 0) == (t.count[FG_DESC_REFUSE] > 0));
    return t;
}

int main(void) {
    fg_node_desc d = good_node();
    tally t = check_node(&d, 0);
    CHECK(t.count[FG_DESC_REFUSE] == 0 && t.count[FG_DESC_FAIL] == 0 && t.count[FG_DESC_WARN] == 0);
    CHECK(t.count[FG_DESC_PASS] >= 3);

    /* An author's mistake the runner tolerates: a FAIL, not a refusal. */
    d = good_node();
    d.doc = NULL;
    t = check_node(&d, 0);
    CHECK(t.count[FG_DESC_REFUSE] == 0 && t.count[FG_DESC_FAIL] == 1);
    CHECK_STR(t.first_fail, "test.node/1: no doc");

    fg_param_desc out_of_range = params[0];
    out_of_range.default_json = "5";
    d = good_node();
    d.params = &out_of_range;
    t = check_node(&d, 0);
    CHECK(t.count[FG_DESC_REFUSE] == 0);
    CHECK_STR(t.first_fail, "test.node/1: param gain: default 5 lies outside [0, 2]");

    /* A LIST default: an array of numbers, each in the range. */
    fg_param_desc list = FG_PARAM_LIST("weights", "[0, 1.5, 2]", 0, 2, NULL, "Weights.");
    d = good_node();
    d.params = &list;
    t = check_node(&d, 0);
    CHECK(t.count[FG_DESC_REFUSE] == 0 && t.count[FG_DESC_FAIL] == 0);
    list.default_json = "[0, 3]";
    t = check_node(&d, 0);
    CHECK_STR(t.first_fail, "test.node/1: param weights: default element [1] = 3 lies outside [0, 2]");
    list.default_json = "[0, \"a\"]";
    t = check_node(&d, 0);
    CHECK_STR(t.first_fail, "test.node/1: param weights: default element [1] is not a number");
    list.default_json = "1";
    t = check_node(&d, 0);
    CHECK_STR(t.first_fail, "test.node/1: param weights: default 1 is not a JSON array");

    /* What the runner refuses; a stopping sink sees only the first. */
    d = good_node();
    d.process = NULL;
    d.id = "Bad";
    t = check_node(&d, 1);
    CHECK(t.count[FG_DESC_REFUSE] == 1);
    CHECK(strstr(t.first_refusal, "nodes[0]: malformed node type id \"Bad\"") == t.first_refusal);
    t = check_node(&d, 0);
    CHECK(t.count[FG_DESC_REFUSE] == 2); /* the id and the missing process */

    fg_port_desc twice[] = {ports[0], ports[0]};
    d = good_node();
    d.inputs = twice;
    t = check_node(&d, 1);
    CHECK_STR(t.first_refusal, "test.node/1: input port a is declared twice");

    fg_plugin_entry e = {.struct_size = sizeof e, .abi_major = 2, .id = "test"};
    tally te = {0};
    fg_desc_sink sink = {count_finding, &te};
    CHECK(fg_desc_check_entry(&e, &sink) != 0);
    CHECK_STR(te.first_refusal, "(file): built for ABI 2 (this host speaks ABI 1)");
    TEST_DONE();
}
