/*
 * check_plugin.c — `facegraph check-plugin FILE.so`: the driver.
 *
 * Checks one plugin file against the ABI, as a plugin author would want
 * before shipping it:
 *   1. the file loads (RTLD_NOW, first in a child so a crashing constructor
 *      is a finding), exports facegraph_plugin_v1, speaks ABI 1, and the
 *      framework's registry accepts it;
 *   2. every descriptor, by the registry's own rules (fg_desc_check.h) and
 *      the ones a plugin author should follow (ck_descriptors.h);
 *   3. the file names every library it uses (ck_linkage.h);
 *   4. every node, each in a child process (so a crash or a hang becomes a
 *      FAIL line instead of killing the checker), run on generated inputs
 *      with the instrumented host (ck_run.h, ck_host.h, ck_inputs.h).
 * One line per check: PASS / FAIL / WARN; exit 0 only if nothing FAILed.
 *
 * Uses the framework's own loader (fg_registry), host (fg_host_ctx) and
 * buffer checks (fg_buffer_check), so a plugin that passes here behaves the
 * same under `facegraph run`.
 */
#define _GNU_SOURCE
#include "check_plugin.h"

#include "ck_descriptors.h"
#include "ck_host.h"
#include "ck_inputs.h"
#include "ck_linkage.h"
#include "ck_report.h"
#include "ck_run.h"

#include "fg_host.h"
#include "fg_registry.h"

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* ====================================================================== */
/* Driver: each node in a child process                                    */

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static void print_tail(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return;
    char line[512];
    int n = 0;
    while (fgets(line, sizeof line, f) && n++ < 12) printf("     | %s", line);
    fclose(f);
}

static void check_node_isolated(ck_report *r, const fg_node_type *t, const char *tmp) {
    int pfd[2];
    char out_dir[4096], cap_path[4096];
    snprintf(out_dir, sizeof out_dir, "%s/out", tmp);
    snprintf(cap_path, sizeof cap_path, "%s/printed.txt", tmp);
    fflush(stdout);
    if (pipe(pfd) != 0) {
        FAIL(r, t->full_id, "pipe: %s", strerror(errno));
        return;
    }
    pid_t pid = fork();
    if (pid < 0) {
        FAIL(r, t->full_id, "fork: %s", strerror(errno));
        close(pfd[0]);
        close(pfd[1]);
        return;
    }
    if (pid == 0) {
        close(pfd[0]);
        ck_report cr = {0, 0, 0, pfd[1]};
        alarm(CK_NODE_TIMEOUT_S);
        fg_mkdirs(out_dir);
        ck_capture_to(open(cap_path, O_RDWR | O_CREAT | O_TRUNC, 0600));
        ck_install_input_guard(pfd[1]);
        ck_check_node(&cr, t, out_dir);
        char line[64];
        int n = snprintf(line, sizeof line, "=%d %d %d\n", cr.pass, cr.fail, cr.warn);
        ssize_t w = write(pfd[1], line, (size_t)n);
        (void)w;
        fflush(stdout);
        _exit(0);
    }
    close(pfd[1]);
    /* Read everything the child says, then reap it. */
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 512 > cap) {
            char *nb = realloc(buf, cap = cap ? 2 * cap : 4096);
            if (!nb) break;
            buf = nb;
        }
        ssize_t got = read(pfd[0], buf + len, cap - len - 1);
        if (got <= 0) break;
        len += (size_t)got;
    }
    close(pfd[0]);
    if (buf) buf[len] = 0;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    const char *last_phase = "starting", *counts = NULL;
    int findings = 0;
    for (char *line = buf ? strtok(buf, "\n") : NULL; line; line = strtok(NULL, "\n"))
        if (line[0] == '=') counts = line;
        else if (line[0] == '!') { /* a finding that ended the child */
            FAIL(r, t->full_id, "%s (during: %s)", line + 1, last_phase);
            findings++;
        } else last_phase = line;
    int p = 0, f = 0, w = 0;
    if (counts && sscanf(counts, "=%d %d %d", &p, &f, &w) == 3 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        r->pass += p;
        r->fail += f;
        r->warn += w;
    } else if (findings) {
        print_tail(cap_path);
    } else if (WIFSIGNALED(status)) {
        if (WTERMSIG(status) == SIGALRM)
            FAIL(r, t->full_id, "did not finish within %d s (during: %s)", CK_NODE_TIMEOUT_S, last_phase);
        else
            FAIL(r, t->full_id, "crashed with signal %d (%s) during: %s", WTERMSIG(status), strsignal(WTERMSIG(status)),
                 last_phase);
        print_tail(cap_path);
    } else {
        FAIL(r, t->full_id, "exited with status %d during: %s", WIFEXITED(status) ? WEXITSTATUS(status) : -1,
             last_phase);
        print_tail(cap_path);
    }
    free(buf);
    nftw(out_dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    remove(cap_path);
}

static void usage(FILE *f) {
    fprintf(f, "usage: facegraph check-plugin FILE.so\n"
               "Loads one plugin file and checks it against the plugin ABI: descriptors,\n"
               "param defaults, ports, the libraries it links, and each node created and\n"
               "run on generated inputs (guarded memory, read-only inputs, allocation-failure\n"
               "injection, other param values).  One line per check: PASS, FAIL or WARN.\n"
               "Exit status: 0 no FAIL, 1 a check failed, 2 bad usage.\n");
}

int fg_check_plugin_main(int argc, char **argv) {
    if (argc == 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc != 2 || argv[1][0] == '-') {
        usage(stderr);
        return 2;
    }
    const char *file = argv[1];
    ck_report r = {0, 0, 0, -1};
    struct stat st;
    if (stat(file, &st) != 0) {
        fprintf(stderr, "facegraph check-plugin: %s: %s\n", file, strerror(errno));
        return 2;
    }
    printf("check-plugin %s\n", file);

    /* 0. Loaded in a child first: a constructor that crashes, hangs or
     *    exits is reported, not fatal. */
    char *probe_why = fg_registry_probe_file(file);
    if (probe_why) {
        FAIL(&r, file, "cannot load: %s", probe_why);
        free(probe_why);
        goto summary;
    }

    /* 1. Our own look at the entry, so every descriptor problem is listed
     *    even when the registry refuses the file at the first one. */
    dlerror();
    void *h = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        FAIL(&r, file, "cannot load: %s", e ? e : "unknown dlopen error");
        goto summary;
    }
    const fg_plugin_entry *e = dlsym(h, FG_PLUGIN_ENTRY_SYMBOL);
    if (!e) {
        FAIL(&r, file, "no %s symbol: not a facegraph plugin of ABI %d (built without FG_PLUGIN, or symbols hidden?)",
             FG_PLUGIN_ENTRY_SYMBOL, FG_ABI_MAJOR);
        dlclose(h);
        goto summary;
    }
    ck_check_descriptors(&r, e, file);
    ck_check_linkage(&r, file, h);

    /* 2. The framework's verdict: what `facegraph run` would do with it. */
    fg_registry *reg = fg_registry_new();
    const char *reason = NULL;
    if (!reg) {
        FAIL(&r, file, "out of memory");
        dlclose(h);
        goto summary;
    }
    if (fg_registry_load_file(reg, file, &reason) != 0) {
        FAIL(&r, file, "the runner refuses it: %s", ck_str_or(reason, "(no reason)"));
    } else {
        PASS(&r, file, "the runner's loader accepts it (%zu node types)", fg_registry_type_count(reg));
        /* 3. Run every node, each in its own process. */
        char tmp[] = "/tmp/fg-check-plugin-XXXXXX";
        if (!mkdtemp(tmp)) {
            FAIL(&r, file, "cannot make a temporary directory: %s", strerror(errno));
        } else {
            for (size_t i = 0; i < fg_registry_type_count(reg); i++)
                check_node_isolated(&r, fg_registry_type(reg, i), tmp);
            nftw(tmp, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
        }
    }
    fg_registry_free(reg);
    dlclose(h);
summary:
    printf("check-plugin: %d passed, %d failed, %d warnings: %s\n", r.pass, r.fail, r.warn, r.fail ? "FAIL" : "OK");
    return r.fail ? 1 : 0;
}
