#define _POSIX_C_SOURCE 200809L
#include "fe_recovery.h"
#include "fe_doc_internal.h"
#include "fg_fs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A recovery file is a graph (a few KB); refuse to read a huge one. */
#define FE_RECOVERY_MAX_BYTES (4u << 20)

/* $XDG_STATE_HOME/facegraph, or ~/.local/state/facegraph; malloc'ed. */
static char *state_dir(void) {
    const char *xdg = getenv("XDG_STATE_HOME");
    if (xdg && xdg[0] == '/') return fg_strfmt("%s/facegraph", xdg);
    const char *home = getenv("HOME");
    if (home && *home) return fg_strfmt("%s/.local/state/facegraph", home);
    return fg_strdup("/tmp/facegraph-state");
}

char *fe_recovery_path(const char *graph_path) {
    if (graph_path) return fg_strfmt("%s.recovery", graph_path);
    char *dir = state_dir();
    char *p = dir ? fg_strfmt("%s/untitled.recovery", dir) : NULL;
    free(dir);
    return p;
}

/* mkdir -p for the folders leading to file (private: they hold work). */
static int make_parent_dirs(const char *file) {
    char *p = fg_strdup(file);
    if (!p) return -1;
    char *slash = strrchr(p, '/');
    if (!slash || slash == p) {
        free(p);
        return 0;
    }
    *slash = 0;
    for (char *s = p + 1; *s; s++) {
        if (*s != '/') continue;
        *s = 0;
        if (mkdir(p, 0700) != 0 && errno != EEXIST) {
            free(p);
            return -1;
        }
        *s = '/';
    }
    int rc = mkdir(p, 0700) != 0 && errno != EEXIST ? -1 : 0;
    free(p);
    return rc;
}

char *fe_recovery_find(const char *graph_path) {
    char *p = fe_recovery_path(graph_path);
    /* A session killed while writing left a temporary file: sweep it. */
    char *slash = p ? strrchr(p, '/') : NULL;
    char *dir = slash ? fg_strfmt("%.*s", (int)(slash - p + (slash == p)), p) : fg_strdup(".");
    if (dir) fg_files_sweep_stale(dir, 0);
    free(dir);
    struct stat st;
    if (p && stat(p, &st) == 0 && S_ISREG(st.st_mode)) return p;
    free(p);
    return NULL;
}

/* The whole file, malloc'ed and NUL-terminated; NULL with a diagnostic. */
static char *read_file(const char *path, fg_diags *d) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot open recovery file: %s", strerror(errno));
        return NULL;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int bad = 0;
    for (;;) {
        if (n + 1 >= cap) {
            cap = cap ? cap * 2 : 16384;
            char *nb = cap <= FE_RECOVERY_MAX_BYTES + 1 ? realloc(buf, cap) : NULL;
            if (!nb) {
                bad = 1;
                break;
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) break;
    }
    bad |= ferror(f);
    fclose(f);
    if (bad) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot read recovery file (larger than %u MiB or unreadable)",
                     FE_RECOVERY_MAX_BYTES >> 20);
        free(buf);
        return NULL;
    }
    buf[n] = 0;
    return buf;
}

int fe_recovery_restore(fe_doc *doc, const char *recovery_path, fg_diags *d) {
    char *text = read_file(recovery_path, d);
    if (!text) return -1;
    int rc = fe_doc_set_text_named(doc, recovery_path, text, d);
    free(text);
    return rc;
}

int fe_recovery_write(const fe_doc *doc, fg_diags *d) {
    char *path = fe_recovery_path(fe_doc_path(doc));
    int rc = -1;
    if (!path) fg_diags_add(d, "recovery", 0, 0, NULL, "out of memory");
    else if (make_parent_dirs(path))
        fg_diags_add(d, path, 0, 0, NULL, "cannot make the folder of the recovery file: %s", strerror(errno));
    else rc = fg_graph_save(fe_doc_graph(doc), path, d); /* atomic: temp file, fsync, rename */
    free(path);
    return rc;
}

void fe_recovery_remove(const char *graph_path) {
    char *path = fe_recovery_path(graph_path);
    if (path) unlink(path);
    free(path);
}

/* ---- the autosave timer -------------------------------------------- */

struct fe_recovery {
    double interval;
    double last_write;
    int wrote_once;
    uint64_t written_rev;
    int have_file;      /* we wrote a recovery file for written_path  */
    char *written_path; /* the graph path it belongs to (NULL: untitled) */
    int error_reported;
};

fe_recovery *fe_recovery_new(double interval) {
    fe_recovery *r = calloc(1, sizeof *r);
    if (r) r->interval = interval > 0 ? interval : FE_RECOVERY_INTERVAL;
    return r;
}

void fe_recovery_free(fe_recovery *r) {
    if (!r) return;
    free(r->written_path);
    free(r);
}

static int same_path(const char *a, const char *b) { return (!a && !b) || (a && b && strcmp(a, b) == 0); }

static void drop_file(fe_recovery *r) {
    if (r->have_file) fe_recovery_remove(r->written_path);
    r->have_file = 0;
    free(r->written_path);
    r->written_path = NULL;
}

int fe_recovery_tick(fe_recovery *r, const fe_doc *doc, double now, fg_diags *d) {
    const char *path = fe_doc_path(doc);
    if (r->have_file && !same_path(r->written_path, path)) drop_file(r);
    if (!fe_doc_modified(doc)) {
        drop_file(r);
        return 0;
    }
    if (r->have_file && r->written_rev == fe_doc_revision(doc)) return 0;
    if (r->wrote_once && now - r->last_write < r->interval) return 0;
    r->last_write = now;
    r->wrote_once = 1;
    fg_diags scratch = {0};
    if (fe_recovery_write(doc, r->error_reported ? &scratch : d)) {
        fg_diags_free(&scratch);
        r->error_reported = 1;
        return -1;
    }
    r->error_reported = 0;
    if (!r->have_file) {
        r->written_path = path ? fg_strdup(path) : NULL;
        r->have_file = 1;
    }
    r->written_rev = fe_doc_revision(doc);
    return 1;
}

void fe_recovery_quit(fe_recovery *r, const fe_doc *doc) {
    drop_file(r);
    fe_recovery_remove(fe_doc_path(doc));
}
