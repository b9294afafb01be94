/* A plugin that notes each time it is loaded: every dlopen that maps it
 * appends one line to the file named by $FG_TEST_LOAD_LOG.  The plugin
 * index tests count these lines to see which starts opened it.  Built
 * twice: as fg_counted.so (type test.counted/1, command `counted`) and,
 * with FG_COUNTED_BAD_ABI, as fg_counted_bad.so, which a host refuses. */
#include <facegraph/plugin.h>

#include <stdio.h>
#include <stdlib.h>

#ifdef FG_COUNTED_BAD_ABI
#define COUNTED_NAME "fg_counted_bad"
#else
#define COUNTED_NAME "fg_counted"
#endif

__attribute__((constructor)) static void note_load(void) {
    const char *log = getenv("FG_TEST_LOAD_LOG");
    FILE *f = log && *log ? fopen(log, "a") : NULL;
    if (!f) return;
    fprintf(f, "%s\n", COUNTED_NAME);
    fclose(f);
}

static int counted_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                           const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    (void)h;
    return FG_OK;
}

static const fg_port_desc in_any[] = {{sizeof(fg_port_desc), "in", FG_TYPE_ANY, 1, "Anything (ignored)."}};
static const fg_node_desc counted_node = {sizeof(fg_node_desc),
                                          "test.counted",
                                          1,
                                          0,
                                          "Counted",
                                          "test",
                                          "Does nothing; its plugin counts its loads.",
                                          0,
                                          NULL,
                                          1,
                                          in_any,
                                          0,
                                          NULL,
                                          NULL,
                                          NULL,
                                          NULL,
                                          counted_process,
                                          NULL,
                                          NULL};
static const fg_node_desc *const nodes[] = {&counted_node};

static int counted_main(int argc, char **argv, const fg_host *h) {
    (void)argc;
    (void)argv;
    (void)h;
    printf("counted: hello\n");
    return 0;
}
static const fg_command_desc counted_cmd = {sizeof(fg_command_desc), "counted", "Say hello (plugin index test)",
                                            counted_main};
static const fg_command_desc *const commands[] = {&counted_cmd};

#ifdef FG_COUNTED_BAD_ABI
FG_EXPORT const fg_plugin_entry facegraph_plugin_v1 = {
    sizeof(fg_plugin_entry), 2, 0, "test.counted_bad", "1.0.0", "wrong ABI major", 1, nodes, 1, commands};
#else
FG_PLUGIN("test.counted", "1.0.0", "counts its loads", nodes, 1, commands, 1);
#endif
