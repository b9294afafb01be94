/* fg.crashy: a node type and a command that crash, abort or exit() in the
 * callback their params name, so the runner's crash guard can be seen to
 * name the plugin file, the node and the callback. */
#include <facegraph/plugin.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const how_labels[] = {"none", "segv", "abort", "exit", "fpe", "overflow", NULL};
static const char *const during_labels[] = {"process", "create", "destroy", "validate", "ports", NULL};

/* Under the sanitizers a null write is caught before it faults (UBSan) or
 * reported by ASan's own handler: raise the signal itself there. */
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define FG_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FG_TEST_SANITIZED 1
#endif

__attribute__((unused)) static void segfault(void) {
#ifdef FG_TEST_SANITIZED
    raise(SIGSEGV);
#else
    *(volatile int *)0 = 1;
#endif
}

/* Recursion without end: the stack overflows into its guard page, so the
 * crash handler must run on a stack of its own. */
static int overflow(volatile int depth) {
    volatile char pad[1024];
    pad[0] = (char)depth;
    if (depth < 0) return 0; /* never: keeps the compiler from calling it infinite */
    return overflow(depth + 1) + pad[0];
}

static void go_wrong(const char *how) {
    if (strcmp(how, "overflow") == 0) overflow(0);
    if (strcmp(how, "segv") == 0) segfault();
    if (strcmp(how, "abort") == 0) abort();
    if (strcmp(how, "exit") == 0) exit(0);
    if (strcmp(how, "fpe") == 0) raise(SIGFPE);
}

static void maybe(const fg_params *p, const char *when) {
    if (strcmp(fg_param(p, "during")->s, when) == 0) go_wrong(fg_param(p, "how")->s);
}

static const fg_param_desc crash_params[] = {
    {sizeof(fg_param_desc), "how", FG_PARAM_ENUM, 0, "\"segv\"", 1, 0, NULL, "What goes wrong.", how_labels},
    {sizeof(fg_param_desc), "during", FG_PARAM_ENUM, 0, "\"process\"", 1, 0, NULL, "In which callback.", during_labels},
    {sizeof(fg_param_desc), "path", FG_PARAM_OUTPUT, 0, "\"\"", 1, 0, NULL,
     "An output begun before process() goes wrong (none if empty).", NULL},
};
static const fg_port_desc crash_out[] = {{sizeof(fg_port_desc), "out", FG_TYPE_TRACK, 0, "Never made."}};

static int crash_ports(const fg_params *p, fg_port_list *out, const fg_host *h) {
    maybe(p, "ports");
    out->outputs = h->alloc(h, sizeof(fg_port_desc));
    if (!out->outputs) return FG_ENOMEM;
    out->outputs[0] = crash_out[0];
    out->output_count = 1;
    return FG_OK;
}

static int crash_validate(const fg_params *p, const fg_host *h) {
    (void)h;
    maybe(p, "validate");
    return FG_OK;
}

static int crash_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)h;
    maybe(p, "create");
    *inst = (void *)p;
    return FG_OK;
}

static void crash_destroy(void *inst, const fg_host *h) {
    (void)h;
    maybe(inst, "destroy");
}

static int crash_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    (void)in;
    const char *path = fg_param(p, "path")->s;
    if (*path) { /* half an output on disk when it goes wrong */
        const char *tmp = h->output_begin(h, path);
        FILE *f = tmp ? fopen(tmp, "wb") : NULL;
        if (!f) return FG_EIO;
        fputs("half", f);
        fclose(f);
    }
    maybe(p, "process");
    fg_track *t = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!t) return FG_ENOMEM;
    t->fps = 100;
    t->frames = 1;
    t->channels = 1;
    t->data = h->buffer_alloc(h, &t->header, sizeof(float));
    if (!t->data) return FG_ENOMEM;
    t->data[0] = 1;
    out[0] = &t->header;
    if (*path) return h->output_commit(h, path);
    return FG_OK;
}

static const fg_node_desc crash_node = {sizeof(fg_node_desc),
                                        "test.crash",
                                        1,
                                        0,
                                        "Crash",
                                        "test",
                                        "Goes wrong in the callback named.",
                                        3,
                                        crash_params,
                                        0,
                                        NULL,
                                        1,
                                        crash_out,
                                        crash_ports,
                                        crash_validate,
                                        crash_create,
                                        crash_process,
                                        crash_destroy,
                                        NULL};
/* A type id longer than any fixed buffer a host might keep (300 chars). */
static int long_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    h->error(h, NULL, "not meant to run");
    return FG_EINTERNAL;
}
static const fg_node_desc long_node = {
    sizeof(fg_node_desc),
    "test.long_"
    "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
    "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"
    "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx",
    1,
    0,
    "Long id",
    "test",
    "A node type with a 300-character id.",
    0,
    NULL,
    0,
    NULL,
    1,
    crash_out,
    NULL,
    NULL,
    NULL,
    long_process,
    NULL,
    NULL};
static const fg_node_desc *const nodes[] = {&crash_node, &long_node};

/* `facegraph crashcmd HOW` */
static int crashcmd_main(int argc, char **argv, const fg_host *h) {
    (void)h;
    go_wrong(argc > 1 ? argv[1] : "segv");
    return 0;
}
static const fg_command_desc crashcmd = {sizeof(fg_command_desc), "crashcmd", "Go wrong (framework test)",
                                         crashcmd_main};
static const fg_command_desc *const commands[] = {&crashcmd};

FG_PLUGIN("fg.crashy", "1.0.0", "Node types that crash, for the crash guard tests", nodes, 2, commands, 1);
