#define _GNU_SOURCE /* on_exit, strsignal-free signal names, pipe2 */
#include "fg_plugin_probe.h"
#include "fg_clock.h"
#include "fg_crash_guard.h"
#include "fg_error.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define PROBE_DEFAULT_TIMEOUT_S 10.0
#define PROBE_MAX_REPORT (1 << 20) /* far above any real plugin's facts */

/* The report is a series of records: a tag, the length in decimal, ':'
 * and that many bytes.  Tags: p plugin id, t type, c command, r refusal,
 * u (not cacheable), x exit status (exit() called while loading), e end. */

static int probe_fd = -1;

static void send_record(char tag, const char *s) {
    char head[32];
    size_t n = s ? strlen(s) : 0;
    int h = snprintf(head, sizeof head, "%c%zu:", tag, n);
    if (write(probe_fd, head, (size_t)h) != h) return;
    if (n && write(probe_fd, s, n) != (ssize_t)n) return;
}

/* exit() from a constructor: tell the parent, skip every other handler. */
static void probe_exit_hook(int status, void *unused) {
    (void)unused;
    char num[16];
    snprintf(num, sizeof num, "%d", status);
    send_record('x', num);
    _exit(111);
}

static double probe_timeout_s(void) {
    const char *s = getenv("FACEGRAPH_PLUGIN_PROBE_TIMEOUT");
    char *end;
    double t = s && *s ? strtod(s, &end) : 0;
    return s && *s && *end == 0 && t > 0 && t <= 600 ? t : PROBE_DEFAULT_TIMEOUT_S;
}

__attribute__((noreturn)) static void run_child(const char *path, fg_probe_read_fn read_facts, int fd, double timeout) {
    probe_fd = fd;
    fg_crash_guard_quiet();
    signal(SIGINT, SIG_DFL); /* the parent decides about ^C and kills */
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    prctl(PR_SET_PDEATHSIG, SIGKILL); /* a hung probe never outlives its runner */
    alarm((unsigned)timeout + 2);     /* nor the time allowed, if the parent is stopped */
    on_exit(probe_exit_hook, NULL);   /* registered last: runs first */
    fg_index_entry f = {0};
    int cacheable = 1;
    read_facts(path, &f, &cacheable);
    if (f.plugin) send_record('p', f.plugin);
    for (size_t i = 0; i < f.type_count; i++) send_record('t', f.types[i]);
    for (size_t i = 0; i < f.command_count; i++) send_record('c', f.commands[i]);
    if (f.refused) send_record('r', f.refused);
    if (!cacheable) send_record('u', NULL);
    send_record('e', NULL);
    _exit(0);
}

static int has_end(const char *buf, size_t len);

/* Read the child's report until its end record, EOF or the deadline
 * (CLOCK_MONOTONIC seconds).
 * Returns 1 if the deadline passed first. */
static int read_report(int fd, char **buf, size_t *len, double deadline) {
    size_t cap = 0;
    for (;;) {
        /* What is already there counts even past the deadline: probes run
         * side by side, and one that ended in time is read after another
         * that hung. */
        double left = deadline - fg_clock_mono();
        struct pollfd p = {fd, POLLIN, 0};
        int r = poll(&p, 1, left > 0 ? (int)(left * 1000) + 1 : 0);
        if (r < 0 && errno == EINTR) continue;
        if (r == 0 && left <= 0) return 1;
        if (r <= 0) continue;
        if (*len + 4096 > cap) {
            size_t nc = cap ? 2 * cap : 8192;
            char *n = nc <= PROBE_MAX_REPORT ? realloc(*buf, nc) : NULL;
            if (!n) return 0; /* the report is then incomplete: a failure */
            *buf = n;
            cap = nc;
        }
        ssize_t got = read(fd, *buf + *len, cap - *len - 1);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) return 0;
        *len += (size_t)got;
        (*buf)[*len] = 0;
        if (has_end(*buf, *len)) return 0;
    }
}

/* Walk the records; call take(tag, text, n) for each.  Returns 1 when the
 * end record was reached, 0 if the report stops short, -1 if malformed. */
static int walk(const char *buf, size_t len, int (*take)(void *, char, const char *, size_t), void *arg) {
    size_t at = 0;
    while (at < len) {
        char tag = buf[at++];
        char *colon;
        errno = 0;
        unsigned long long n = strtoull(buf + at, &colon, 10);
        if (colon == buf + at || errno || (size_t)(colon - buf) >= len || *colon != ':') return 0;
        at = (size_t)(colon - buf) + 1;
        if (n > len - at) return 0;
        if (tag == 'e') return 1;
        if (take && take(arg, tag, buf + at, (size_t)n)) return -1;
        at += (size_t)n;
    }
    return 0;
}

static int has_end(const char *buf, size_t len) { return walk(buf, len, NULL, NULL) == 1; }

typedef struct report {
    fg_index_entry *f;
    int cacheable;
    int exit_status; /* -1: none */
} report;

static int take(void *arg, char tag, const char *s, size_t n) {
    report *r = arg;
    char *v = fg_strfmt("%.*s", (int)n, s);
    if (!v) return -1;
    int bad = 0;
    switch (tag) {
    case 'p':
        free(r->f->plugin);
        r->f->plugin = v;
        v = NULL;
        break;
    case 'r':
        free(r->f->refused);
        r->f->refused = v;
        v = NULL;
        break;
    case 't': bad = fg_index_list_add(&r->f->types, &r->f->type_count, v); break;
    case 'c': bad = fg_index_list_add(&r->f->commands, &r->f->command_count, v); break;
    case 'u': r->cacheable = 0; break;
    case 'x': r->exit_status = atoi(v); break;
    default: bad = 1;
    }
    free(v);
    return bad;
}

/* Forget what a failed child managed to say: only its failure counts. */
static void drop_facts(fg_index_entry *f) {
    fg_index_entry keep = {.file = f->file, .id = f->id};
    f->file = NULL;
    fg_index_entry_clear(f);
    *f = keep;
}

static char *failure(int status, int timed_out, int exit_status, double timeout) {
    if (timed_out || (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM))
        return fg_strfmt("did not finish loading within %g s (killed)", timeout);
    if (exit_status >= 0) return fg_strfmt("called exit(%d) while loading", exit_status);
    if (WIFSIGNALED(status)) {
        const char *name = fg_signal_name(WTERMSIG(status));
        return name ? fg_strfmt("crashed with %s while loading", name)
                    : fg_strfmt("killed by signal %d while loading", WTERMSIG(status));
    }
    if (WIFEXITED(status)) return fg_strfmt("exited with status %d while loading", WEXITSTATUS(status));
    return fg_strdup("stopped while loading");
}

struct fg_probe {
    pid_t pid;
    int fd;          /* the read end of the child's report */
    double deadline; /* CLOCK_MONOTONIC seconds */
    double timeout;
    char *failed; /* could not start: why */
};

fg_probe *fg_plugin_probe_start(const char *path, fg_probe_read_fn read_facts) {
    fg_probe *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->pid = -1;
    p->fd = -1;
    p->timeout = probe_timeout_s();
    int fds[2];
    if (pipe2(fds, O_CLOEXEC)) {
        p->failed = fg_strfmt("cannot probe: pipe: %s", strerror(errno));
        return p;
    }
    fflush(stdout); /* what is buffered must not be written twice */
    fflush(stderr);
    p->deadline = fg_clock_mono() + p->timeout;
    p->pid = fork();
    if (p->pid < 0) {
        p->failed = fg_strfmt("cannot probe: fork: %s", strerror(errno));
        close(fds[0]);
        close(fds[1]);
        return p;
    }
    if (p->pid == 0) {
        close(fds[0]);
        run_child(path, read_facts, fds[1], p->timeout);
    }
    close(fds[1]);
    p->fd = fds[0];
    return p;
}

int fg_plugin_probe_finish(fg_probe *p, fg_index_entry *f, int *cacheable) {
    *cacheable = 0;
    if (!p || p->failed) {
        f->refused = p ? p->failed : fg_strdup("cannot probe: out of memory");
        free(p);
        return -1;
    }
    char *buf = NULL;
    size_t len = 0;
    int timed_out = read_report(p->fd, &buf, &len, p->deadline);
    close(p->fd);
    int status = 0;
    /* A child that ended while something it started holds the pipe open
     * did not hang: its own status counts. */
    if (timed_out && waitpid(p->pid, &status, WNOHANG) == p->pid) {
        timed_out = 0;
    } else {
        if (timed_out) kill(p->pid, SIGKILL);
        while (waitpid(p->pid, &status, 0) < 0 && errno == EINTR) {}
    }
    report r = {f, 1, -1};
    int whole = buf ? walk(buf, len, take, &r) : 0;
    free(buf);
    double timeout = p->timeout;
    free(p);
    if (!timed_out && whole == 1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        *cacheable = r.cacheable;
        return 0;
    }
    drop_facts(f);
    f->refused = failure(status, timed_out, r.exit_status, timeout);
    *cacheable = 1; /* the file's own doing: not tried again until it changes */
    return -1;
}

int fg_plugin_probe(const char *path, fg_probe_read_fn read_facts, fg_index_entry *f, int *cacheable) {
    return fg_plugin_probe_finish(fg_plugin_probe_start(path, read_facts), f, cacheable);
}
