/* A plugin whose constructor goes wrong as soon as it is loaded, before
 * the runner can read its descriptors.  Built three times:
 * CTOR_FAULT_SEGV (a null write), CTOR_FAULT_EXIT (exit(0)) and
 * CTOR_FAULT_HANG (sleeps for ever).  Each first appends its name to the
 * file named by $FG_TEST_LOAD_LOG, so a test can count its loads. */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/plugin.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#if defined(CTOR_FAULT_SEGV)
#define FAULT_NAME "fg_ctor_segv"
#define FAULT_TYPE "test.ctor_segv"
#elif defined(CTOR_FAULT_EXIT)
#define FAULT_NAME "fg_ctor_exit"
#define FAULT_TYPE "test.ctor_exit"
#elif defined(CTOR_FAULT_HANG)
#define FAULT_NAME "fg_ctor_hang"
#define FAULT_TYPE "test.ctor_hang"
#else
#error "define CTOR_FAULT_SEGV, CTOR_FAULT_EXIT or CTOR_FAULT_HANG"
#endif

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

__attribute__((constructor)) static void go_wrong(void) {
    const char *log = getenv("FG_TEST_LOAD_LOG");
    FILE *f = log && *log ? fopen(log, "a") : NULL;
    if (f) {
        fprintf(f, "%s\n", FAULT_NAME);
        fclose(f);
    }
#if defined(CTOR_FAULT_SEGV)
    segfault();
#elif defined(CTOR_FAULT_EXIT)
    exit(0);
#else
    for (;;) pause();
#endif
}

static int never_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    (void)p;
    (void)in;
    (void)out;
    h->error(h, NULL, "a plugin whose constructor fails must never run");
    return FG_EINTERNAL;
}

static const fg_node_desc fault_node = {sizeof(fg_node_desc),
                                        FAULT_TYPE,
                                        1,
                                        0,
                                        "Constructor fault",
                                        "test",
                                        "Its file never loads.",
                                        0,
                                        NULL,
                                        0,
                                        NULL,
                                        0,
                                        NULL,
                                        NULL,
                                        NULL,
                                        NULL,
                                        never_process,
                                        NULL,
                                        NULL};
static const fg_node_desc *const nodes[] = {&fault_node};

FG_PLUGIN(FAULT_TYPE, "1.0.0", "a constructor that goes wrong", nodes, 1, NULL, 0);
