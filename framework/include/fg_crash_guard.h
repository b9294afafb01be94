/*
 * fg_crash_guard.h — naming the plugin at fault when its code crashes or
 * calls exit().
 *
 * Every call into plugin code (dlopen, which runs its constructors, and
 * the ports/validate/create/process/destroy/main callbacks) is bracketed
 * by fg_plugin_call_enter / fg_plugin_call_leave, which only store a few
 * borrowed string pointers in one static record.  Once
 * fg_crash_guard_install has run:
 *   - a SIGSEGV, SIGBUS, SIGFPE, SIGILL or SIGABRT during such a call
 *     prints one line naming the plugin file, the node (or command) and
 *     the callback, e.g.
 *       facegraph: plugin /p/fg_x.so crashed with SIGSEGV during node dump process()
 *     then the signal is raised again with its default action, so the
 *     exit status stays 128+N and core dumps still happen;
 *   - exit() during such a call prints
 *       facegraph: plugin /p/fg_x.so called exit(0) during node dump process()
 *     and the process ends with FG_EXIT_PLUGIN_EXIT instead of the
 *     plugin's status (an exit(0) must not look like a success).
 * Nothing is printed for a crash outside plugin code.
 */
#ifndef FG_CRASH_GUARD_H
#define FG_CRASH_GUARD_H

struct fg_host_ctx;

/* The exit status of a process whose plugin called exit() (EX_SOFTWARE). */
#define FG_EXIT_PLUGIN_EXIT 70

/* What plugin code runs now.  The strings are borrowed: they must live
 * until the matching fg_plugin_call_leave. */
typedef struct fg_plugin_call {
    const char *file;         /* the plugin file, as found                     */
    const char *subject;      /* "node" or "command"; NULL while loading       */
    const char *name;         /* the node id or command name                   */
    const char *callback;     /* "process", "main", ...                        */
    struct fg_host_ctx *host; /* its outputs are removed on exit(); or NULL */
} fg_plugin_call;

/* Record a call about to start; returns the one it interrupts (usually
 * none), to hand back to fg_plugin_call_leave. */
fg_plugin_call fg_plugin_call_enter(const char *file, const char *subject, const char *name, const char *callback,
                                    struct fg_host_ctx *host);
/* The same for a callback of the node (or command) a host ctx serves:
 * its plugin file and node id. */
fg_plugin_call fg_plugin_call_enter_host(struct fg_host_ctx *host, const char *subject, const char *callback);
/* The same for a dlopen of file (its constructors run). */
fg_plugin_call fg_plugin_call_enter_load(const char *file);
void fg_plugin_call_leave(fg_plugin_call previous);
/* Forget the call in progress: for code that ends the process for a
 * reason of its own while plugin code runs (a SIGTERM handler calling
 * exit()), which must not be reported as the plugin's exit(). */
void fg_plugin_call_clear(void);

/* "SIGSEGV" and the like for the signals a plugin dies of, NULL for
 * others; async-signal-safe. */
const char *fg_signal_name(int sig);

/* Install the signal handlers (on an alternate stack) and the exit hook.
 * Once per process, early in main. */
void fg_crash_guard_install(void);

/* In a child process that is about to run plugin code for its parent
 * (the plugin probe): crashes take the default action without a message,
 * the parent reports them. */
void fg_crash_guard_quiet(void);

#endif
