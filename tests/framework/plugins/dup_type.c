/* Declares fg.probe/1 again: the first loaded wins, this one is refused. */
#include <facegraph/plugin.h>

static int dup_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    h->error(h, NULL, "the duplicate must never run");
    return FG_EINTERNAL;
}

static const fg_port_desc in_any[] = {{sizeof(fg_port_desc), "in", FG_TYPE_ANY, 0, NULL}};
static const fg_node_desc dup_node = {sizeof(fg_node_desc),
                                      "fg.probe",
                                      1,
                                      0,
                                      "Duplicate probe",
                                      "test",
                                      NULL,
                                      0,
                                      NULL,
                                      1,
                                      in_any,
                                      0,
                                      NULL,
                                      NULL,
                                      NULL,
                                      NULL,
                                      dup_process,
                                      NULL,
                                      NULL};
static const fg_node_desc *const nodes[] = {&dup_node};

FG_PLUGIN("fg.dup", "1.0.0", "declares an existing type", nodes, 1, NULL, 0);
