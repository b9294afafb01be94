#define _POSIX_C_SOURCE 200809L /* stat, getpid */
#include "fg_dbcmd.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fg_ebuild.h"
#include "fg_edb.h"
#include "fg_eimport.h"
#include "fg_esim.h"
#include "fg_etmp.h"

static int exit_code(int rc) { return rc == FG_OK ? 0 : rc == FG_EINVAL ? 2 : 1; }

typedef struct prog {
    const fg_host *h;
    double lo, span;
} prog;
static int prog_fn(void *ctx, double f) {
    prog *p = ctx;
    if (fg_etmp_signal_caught()) return 1;
    return p->h && p->h->progress ? p->h->progress(p->h, p->lo + p->span * f) : 0;
}

/* The directory and base name of a path (into dir). */
static const char *split_path(const char *path, char *dir, size_t len) {
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(dir, len, ".");
    else snprintf(dir, len, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    return slash ? slash + 1 : path;
}

/* Work cancelled by SIGINT/SIGTERM: the message, and the exit code the
 * shell reports for that signal. */
static int interrupted(int rc, char *err, size_t err_len) {
    int sig = fg_etmp_signal_caught();
    if (rc != FG_ECANCELED || !sig) return 0;
    memset(err, 0, err_len);
    fg_eerr_set(err, err_len, "interrupted by %s: stopped and removed what it had written",
                sig == SIGINT ? "SIGINT" : "SIGTERM");
    return 128 + sig;
}
static void log_fn(void *ctx, const char *msg) {
    prog *p = ctx;
    if (p->h && p->h->log) p->h->log(p->h, FG_LOG_INFO, "%s", msg);
}

int fg_dbcmd_simulate_build(const char *path, size_t sentences, uint64_t seed, int timing, int build, const fg_host *h,
                            char *err, size_t err_len) {
    char tmp[1200], dir[1200], journal[1300];
    int rc = fg_etmp_name(path, tmp, sizeof tmp, err, err_len);
    if (rc) return rc;
    snprintf(journal, sizeof journal, "%s-journal", tmp);
    /* What a killed run of this command left beside the same file. */
    fg_etmp_sweep(dir, split_path(path, dir, sizeof dir));
    fg_esim_opts o;
    fg_esim_defaults(&o);
    o.sentences = sentences;
    o.seed = seed;
    o.timing = timing;
    prog p = {h, 0, build ? 0.8 : 1.0};
    o.progress = prog_fn;
    o.progress_ctx = &p;
    o.log = log_fn;
    fg_etmp_signals_begin();
    rc = fg_esim_run(tmp, &o, err, err_len);
    if (!rc && build) {
        fg_ebuild_opts bo = {prog_fn, &p, log_fn, NULL};
        fg_ebuild_report rep;
        prog p2 = {h, 0.8, 0.2};
        bo.progress_ctx = &p2;
        rc = fg_ebuild_run(tmp, &bo, &rep, err, err_len);
    }
    if (!rc && rename(tmp, path) != 0) {
        fg_eerr_set(err, err_len, "%s: cannot rename into place: %s", path, strerror(errno));
        rc = FG_EIO;
    }
    if (rc) {
        remove(tmp);
        remove(journal);
    }
    fg_etmp_signals_end();
    return rc;
}

int fg_dbcmd_make_default(const fg_host *h, const char *path, char *err, size_t err_len) {
    if (h && h->log)
        h->log(h, FG_LOG_INFO, "creating the default expression database %s (once: %d sentences x 7 emotions)", path,
               FG_DEFAULT_DB_SENTENCES);
    char dir[1200];
    split_path(path, dir, sizeof dir);
    fg_etmp_sweep(dir, "default-");
    int rc = fg_dbcmd_simulate_build(path, FG_DEFAULT_DB_SENTENCES, FG_DEFAULT_DB_SEED, FG_ESIM_TIMING_RATE, 1, h, err,
                                     err_len);
    /* Its file removed, a signal nobody else handles does what it would
     * have done; otherwise the host's handler has seen it: the node fails. */
    int sig = fg_etmp_signal_caught();
    if (rc == FG_ECANCELED && sig && fg_etmp_signal_was_default(sig)) raise(sig);
    /* Older recipes' databases are stale: nothing reads them any more. */
    const char *slash = strrchr(path, '/');
    for (int v = 1; rc == FG_OK && v < FG_DEFAULT_DB_VERSION; v++) {
        char old[1200];
        snprintf(old, sizeof old, "%.*sdefault-%d.db", slash ? (int)(slash - path + 1) : 0, path, v);
        if (remove(old) == 0 && h && h->log) h->log(h, FG_LOG_INFO, "removed the stale default database %s", old);
    }
    return rc;
}

static void usage(FILE *f) {
    fprintf(f, "usage: facegraph db simulate --out FILE [--sentences N] [--seed S] [--timing rate|warp] [--no-build]\n"
               "       facegraph db import --db FILE [--fps F] [--lost NAME,...] TAKE...\n"
               "           TAKE = EMOTION:SENTENCE:MARKERS.c3d|.csv[:ALIGNMENT.TextGrid|.json]\n"
               "       facegraph db build FILE\n"
               "       facegraph db info FILE\n"
               "       facegraph db check FILE\n"
               "facegraph db SUBCOMMAND --help says what each does.\n");
}

static int parse_size(const char *s, size_t lo, size_t hi, size_t *out) {
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end || end == s || s[0] == '-' || v < lo || v > hi) return -1;
    *out = (size_t)v;
    return 0;
}

static void print_line(void *ctx, const char *line) {
    (void)ctx;
    fprintf(stderr, "%s\n", line);
}

static int cmd_info(const char *path, const fg_host *h) {
    fg_edb *db;
    char err[FG_EMSG_LEN] = "";
    int rc = fg_edb_open(path, 1, &db, err, sizeof err);
    if (rc) {
        h->error(h, NULL, "%s", err);
        return exit_code(rc);
    }
    fg_edb_markers m;
    fg_edb_take *takes = NULL;
    size_t n = 0;
    if ((rc = fg_edb_get_markers(db, &m, err, sizeof err)) ||
        (rc = fg_edb_list_takes(db, -1, &takes, &n, err, sizeof err))) {
        h->error(h, NULL, "%s", err);
        fg_edb_close(db);
        return exit_code(rc);
    }
    size_t lost = 0;
    for (size_t k = 0; k < m.count; k++) lost += m.lost[k];
    char src[64] = "?", fps[32] = "?";
    char ig[FG_EMSG_LEN] = "";
    fg_edb_get_meta(db, "source", src, sizeof src, ig, sizeof ig);
    fg_edb_get_meta(db, "fps", fps, sizeof fps, ig, sizeof ig);
    printf("database: %s\nschema:   %d\nsource:   %s\nfps:      %s\nmarkers:  %zu (%zu lost, %zu used)\n", path,
           FG_EDB_SCHEMA_VERSION, src, fps, m.count, lost, m.count - lost);
    printf("built:    %s\n", fg_edb_is_built(db) ? "yes" : "no (run 'facegraph db build')");
    printf("%-10s %6s %8s %8s  %s\n", "emotion", "takes", "frames", "seconds", "PCA (5 components)");
    for (int e = 0; e < FG_EMOTION_COUNT; e++) {
        size_t nt = 0, fr = 0;
        double sec = 0;
        for (size_t i = 0; i < n; i++)
            if (takes[i].emotion == e) {
                nt++;
                fr += takes[i].frames;
                sec += takes[i].frames / takes[i].fps;
            }
        fg_edb_model mdl;
        char me[FG_EMSG_LEN] = "";
        char pca[160] = "-";
        if (e == 0) snprintf(pca, sizeof pca, "- (reference; pure expression is zero)");
        else if (fg_edb_get_model(db, e, &mdl, me, sizeof me) == 0) {
            snprintf(pca, sizeof pca, "%.1f %% of the variance (%zu frames; %.3g %.3g %.3g %.3g %.3g mm^2)",
                     100 * mdl.covered, mdl.samples, mdl.variance[0], mdl.variance[1], mdl.variance[2], mdl.variance[3],
                     mdl.variance[4]);
            fg_edb_model_free(&mdl);
        }
        printf("%-10s %6zu %8zu %8.1f  %s\n", fg_emotion_names[e], nt, fr, sec, pca);
    }
    fg_edb_takes_free(takes, n);
    fg_edb_markers_free(&m);
    fg_edb_close(db);
    /* A report that could not be written (a full disk under stdout) is a
     * failure, not a success. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        h->error(h, NULL, "%s: writing the report: %s", path, strerror(errno));
        return 1;
    }
    return 0;
}

/* Each subcommand's help: its arguments and what it does. */
static const struct {
    const char *name, *text;
} sub_help[] = {
    {"simulate",
     "usage: facegraph db simulate --out FILE [--sentences N] [--seed S] [--timing rate|warp] [--no-build]\n"
     "Make a synthetic capture database: TTS-timed sentences in 7 emotions, then build it.\n"
     "\n"
     "options:\n"
     "  --out FILE               the new database (must not exist)\n"
     "  --sentences N            sentences per emotion, 1..100000 (default 40)\n"
     "  --seed S                 random seed (default 1)\n"
     "  --timing rate|warp       how takes differ in timing (default rate)\n"
     "  --no-build               import only; run 'facegraph db build' later\n"},
    {"import", "usage: facegraph db import --db FILE [--fps F] [--lost NAME,...] TAKE...\n"
               "Add recorded takes to a database (created if missing).\n"
               "  TAKE = EMOTION:SENTENCE:MARKERS.c3d|.csv[:ALIGNMENT.TextGrid|.json]\n"
               "  EMOTION is one of neutral, happy, sad, angry, fear, surprised, disgusted\n"
               "\n"
               "options:\n"
               "  --db FILE                the database\n"
               "  --fps F                  the database's frame rate, 10..1000, when it is created\n"
               "  --lost NAME,...          markers lost in the whole session, when it is created\n"},
    {"build", "usage: facegraph db build FILE\n"
              "Align the takes of a database and fit its expression models, in place.\n"},
    {"info", "usage: facegraph db info FILE\n"
             "Print a database's markers, takes per emotion and models.\n"},
    {"check", "usage: facegraph db check FILE\n"
              "Check a database's integrity and contents; exit 2 on any problem.\n"},
};

/* `db SUB --help` anywhere after SUB: that subcommand's help on stdout. */
static int sub_help_asked(int argc, char **argv) {
    for (size_t k = 0; k < sizeof sub_help / sizeof *sub_help; k++) {
        if (strcmp(argv[1], sub_help[k].name) != 0) continue;
        for (int i = 2; i < argc; i++)
            if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
                fputs(sub_help[k].text, stdout);
                return 1;
            }
    }
    return 0;
}

int fg_dbcmd_main(int argc, char **argv, const fg_host *h) {
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (sub_help_asked(argc, argv)) return 0;
    const char *sub = argv[1];
    char err[FG_EMSG_LEN] = "";
    int rc;
    if (strcmp(sub, "simulate") == 0) {
        const char *out = NULL;
        size_t n = 40, seed = 1;
        int timing = FG_ESIM_TIMING_RATE, build = 1;
        for (int i = 2; i < argc; i++) {
            const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
            if (strcmp(a, "--out") == 0 && v) {
                out = v;
                i++;
            } else if (strcmp(a, "--sentences") == 0 && v) {
                if (parse_size(v, 1, 100000, &n)) {
                    h->error(h, NULL, "db simulate: --sentences: expected 1..100000, got '%s'", v);
                    return 2;
                }
                i++;
            } else if (strcmp(a, "--seed") == 0 && v) {
                if (parse_size(v, 0, (size_t)-1, &seed)) {
                    h->error(h, NULL, "db simulate: --seed: expected a non-negative integer, got '%s'", v);
                    return 2;
                }
                i++;
            } else if (strcmp(a, "--timing") == 0 && v) {
                if (strcmp(v, "rate") == 0) timing = FG_ESIM_TIMING_RATE;
                else if (strcmp(v, "warp") == 0) timing = FG_ESIM_TIMING_WARP;
                else {
                    h->error(h, NULL, "db simulate: --timing: expected rate or warp, got '%s'", v);
                    return 2;
                }
                i++;
            } else if (strcmp(a, "--no-build") == 0) build = 0;
            else {
                h->error(h, NULL, "db simulate: unknown or incomplete option '%s'", a);
                usage(stderr);
                return 2;
            }
        }
        if (!out) {
            h->error(h, NULL, "db simulate: --out FILE is required");
            return 2;
        }
        struct stat sb;
        if (stat(out, &sb) == 0) {
            h->error(h, NULL, "%s: already exists (remove it first)", out);
            return 2;
        }
        rc = fg_dbcmd_simulate_build(out, n, seed, timing, build, h, err, sizeof err);
        int code = interrupted(rc, err, sizeof err);
        if (rc) {
            h->error(h, NULL, "db simulate: %s", err);
            return code ? code : exit_code(rc);
        }
        return cmd_info(out, h);
    }
    if (strcmp(sub, "build") == 0 || strcmp(sub, "info") == 0 || strcmp(sub, "check") == 0) {
        if (argc != 3) {
            h->error(h, NULL, "db %s: expected one FILE", sub);
            usage(stderr);
            return 2;
        }
        const char *path = argv[2];
        if (strcmp(sub, "info") == 0) return cmd_info(path, h);
        if (strcmp(sub, "check") == 0) {
            rc = fg_edb_check(path, print_line, NULL, err, sizeof err);
            if (rc < 0) {
                h->error(h, NULL, "%s", err);
                return 2;
            }
            if (rc > 0) {
                h->error(h, NULL, "%s: %d problem(s) found", path, rc);
                return 2;
            }
            printf("%s: ok\n", path);
            if (fflush(stdout) != 0 || ferror(stdout)) {
                h->error(h, NULL, "%s: writing the report: %s", path, strerror(errno));
                return 1;
            }
            return 0;
        }
        prog p = {h, 0, 1};
        fg_ebuild_opts bo = {prog_fn, &p, log_fn, NULL};
        fg_ebuild_report rep;
        fg_etmp_signals_begin();
        rc = fg_ebuild_run(path, &bo, &rep, err, sizeof err);
        fg_etmp_signals_end();
        int code = interrupted(rc, err, sizeof err);
        if (rc) {
            h->error(h, NULL, "%s%s", code ? "db build: " : "", err);
            return code ? code : exit_code(rc);
        }
        return cmd_info(path, h);
    }
    if (strcmp(sub, "import") == 0) {
        rc = fg_eimport_main(argc - 1, argv + 1, h, err, sizeof err);
        if (rc) {
            h->error(h, NULL, "%s", err);
            return exit_code(rc);
        }
        return 0;
    }
    h->error(h, NULL, "db: unknown subcommand '%s' (simulate, import, build, info, check)", sub);
    usage(stderr);
    return 2;
}
