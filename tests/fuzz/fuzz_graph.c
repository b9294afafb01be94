/*
 * fuzz_graph.c — libFuzzer target over the graph loader and validator.
 *
 * Input: graph text, optionally followed by a 0xFF byte and newline-separated
 * `--set node.param=value` assignments.  Each input is loaded with
 * fg_graph_load_text, the assignments applied, the whole graph validated
 * into a plan against a registry holding the fake node types of
 * fuzz_nodes.so (every param kind, optional inputs, param-dependent ports),
 * and every diagnostic formatted.  Any crash, leak or sanitizer report is a
 * failure.  Nothing runs: this is the code that must survive untrusted
 * graph files.
 */
#include "fg_error.h"
#include "fg_graph.h"
#include "fg_registry.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fg_registry *registry;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc;
    (void)argv;
    const char *plugin = getenv("FG_FUZZ_PLUGIN");
    if (!plugin) plugin = FG_FUZZ_PLUGIN_DEFAULT;
    registry = fg_registry_new();
    const char *why = NULL;
    if (!registry || fg_registry_load_file(registry, plugin, &why) != 0) {
        fprintf(stderr, "fuzz_graph: cannot load %s: %s\n", plugin, why ? why : "out of memory");
        exit(2);
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const uint8_t *sep = memchr(data, 0xff, size);
    size_t text_len = sep ? (size_t)(sep - data) : size;
    fg_diags d = {0};
    fg_graph *g = fg_graph_load_text("fuzz.json", "/nonexistent-fuzz-dir", (const char *)data, text_len, &d);
    if (g && sep) {
        /* The assignments, one per line, as NUL-terminated strings. */
        size_t rest = size - text_len - 1;
        char *sets = malloc(rest + 1);
        if (sets) {
            memcpy(sets, sep + 1, rest);
            sets[rest] = 0;
            for (char *line = sets, *next; line; line = next) {
                next = strchr(line, '\n');
                if (next) *next++ = 0;
                if (*line) fg_graph_apply_set(g, registry, line, &d);
            }
            free(sets);
        }
    }
    if (g) {
        fg_plan_opts o = {.out_dir = "/nonexistent-fuzz-out", .allow_outside_out = 0};
        fg_plan *p = fg_plan_build(g, registry, &o, &d);
        fg_plan_free(p);
        char *text = fg_graph_to_text(g);
        free(text);
    }
    for (size_t i = 0; i < d.count; i++) free(fg_diag_format(&d.items[i]));
    fg_graph_free(g);
    fg_diags_free(&d);
    return 0;
}
