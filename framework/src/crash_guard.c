#define _GNU_SOURCE /* on_exit: the exit hook needs the status */
#include "fg_crash_guard.h"
#include "fg_host.h"
#include "fg_registry.h"

#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The call in progress.  `active` is set last and cleared first, so the
 * handlers never see half a record. */
static fg_plugin_call current;
static volatile sig_atomic_t active;
static volatile sig_atomic_t quiet;
static pid_t guarded_pid; /* a plugin's own child processes may exit as they like */

fg_plugin_call fg_plugin_call_enter(const char *file, const char *subject, const char *name, const char *callback,
                                    struct fg_host_ctx *host) {
    fg_plugin_call previous = active ? current : (fg_plugin_call){0};
    active = 0;
    atomic_signal_fence(memory_order_seq_cst); /* the handlers see whole records only */
    current = (fg_plugin_call){file ? file : "(unknown file)", subject, name ? name : "", callback, host};
    atomic_signal_fence(memory_order_seq_cst);
    active = 1;
    return previous;
}

fg_plugin_call fg_plugin_call_enter_host(struct fg_host_ctx *host, const char *subject, const char *callback) {
    return fg_plugin_call_enter(host->plugin ? host->plugin->file : NULL, subject, host->node_id, callback, host);
}

fg_plugin_call fg_plugin_call_enter_load(const char *file) {
    return fg_plugin_call_enter(file, NULL, NULL, NULL, NULL);
}

void fg_plugin_call_leave(fg_plugin_call previous) {
    active = 0;
    if (!previous.file) return;
    atomic_signal_fence(memory_order_seq_cst);
    current = previous;
    atomic_signal_fence(memory_order_seq_cst);
    active = 1;
}

void fg_plugin_call_clear(void) { active = 0; }

/* ---- the message, built with async-signal-safe code only ------------- */

typedef struct line {
    char text[1024];
    size_t len;
} line;

static void put(line *l, const char *s) {
    while (s && *s && l->len < sizeof l->text - 1) l->text[l->len++] = *s++;
}

/* "during node dump process()" or "while loading" */
static void put_call(line *l, const fg_plugin_call *c) {
    if (!c->callback) {
        put(l, "while loading");
        return;
    }
    put(l, "during ");
    if (c->subject) {
        put(l, c->subject);
        put(l, " ");
        put(l, c->name);
        put(l, " ");
    }
    put(l, c->callback);
    put(l, "()");
}

const char *fg_signal_name(int sig) {
    switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    case SIGKILL: return "SIGKILL";
    case SIGALRM: return "SIGALRM";
    default: return NULL;
    }
}

static void write_all(const char *s, size_t n) {
    while (n) {
        ssize_t w = write(STDERR_FILENO, s, n);
        if (w <= 0) return;
        s += w;
        n -= (size_t)w;
    }
}

static const int guarded[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

static void on_crash(int sig) {
    if (active && !quiet) {
        line l = {.len = 0};
        put(&l, "facegraph: plugin ");
        put(&l, current.file);
        put(&l, " crashed with ");
        const char *name = fg_signal_name(sig);
        put(&l, name ? name : "a signal");
        put(&l, " ");
        put_call(&l, &current);
        put(&l, "\n");
        write_all(l.text, l.len);
    }
    /* SA_RESETHAND put the default action back; the signal is blocked
     * until this returns, then it ends the process as it would have. */
    raise(sig);
}

/* Runs inside exit(): a plugin ended the process in the middle of a call. */
static void on_exit_hook(int status, void *unused) {
    (void)unused;
    if (!active || quiet || getpid() != guarded_pid) return;
    active = 0;
    fflush(stdout);
    line l = {.len = 0};
    put_call(&l, &current);
    l.text[l.len] = 0;
    fprintf(stderr, "facegraph: plugin %s called exit(%d) %s\n", current.file, status, l.text);
    fflush(stderr);
    if (current.host) fg_host_end_call(current.host, 0, NULL, 0); /* its outputs in progress go */
    _exit(FG_EXIT_PLUGIN_EXIT);
}

void fg_crash_guard_install(void) {
    static char alt_stack[64 * 1024];
    stack_t ss = {.ss_sp = alt_stack, .ss_size = sizeof alt_stack, .ss_flags = 0};
    sigaltstack(&ss, NULL); /* without it a stack overflow dies unnamed */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_crash;
    sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < sizeof guarded / sizeof *guarded; i++) sigaction(guarded[i], &sa, NULL);
    guarded_pid = getpid();
    on_exit(on_exit_hook, NULL);
}

void fg_crash_guard_quiet(void) {
    quiet = 1;
    for (size_t i = 0; i < sizeof guarded / sizeof *guarded; i++) signal(guarded[i], SIG_DFL);
}
