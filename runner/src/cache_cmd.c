/* `facegraph cache info|clear`: the sizes of facegraph's own files in the
 * cache dir, and their removal.  Only names facegraph writes are counted or
 * removed; links are neither followed nor removed. */
#define _POSIX_C_SOURCE 200809L
#include "fg_cache_cmd.h"
#include "fg_cli.h"
#include "fg_error.h"
#include "fg_files.h"
#include "fg_host.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char cache_help[] = "usage: facegraph cache info [--cache-dir DIR]\n"
                                 "       facegraph cache clear [--nodes|--all] [--cache-dir DIR]\n"
                                 "Show the sizes of facegraph's files in the cache dir ($FACEGRAPH_CACHE_DIR, else\n"
                                 "$XDG_CACHE_HOME/facegraph, else ~/.cache/facegraph), or remove them.\n"
                                 "\n"
                                 "options:\n"
                                 "  --nodes                  clear the node cache only (the default)\n"
                                 "  --all                    clear the node cache, the plugin index, the default\n"
                                 "                           databases, the voice lists and the deformer's weights\n"
                                 "                           and shapes\n"
                                 "  --cache-dir DIR          another cache dir\n"
                                 "  --help, -h               this help\n";

/* One kind of file: in the cache dir itself or in a folder below it. */
typedef struct cache_kind {
    const char *label;
    const char *sub;    /* NULL: the cache dir itself */
    const char *prefix; /* the name starts so (after a temp file's dot) */
    const char *suffix; /* and ends so, when not NULL */
    const char *infix;  /* and holds this, when not NULL */
    int node_cache;
} cache_kind;

static const cache_kind kinds[] = {
    {"node cache", "nodes", "", ".fgn", NULL, 1},
    {"plugin index", NULL, "plugin-index-", NULL, ".json", 0},
    {"default databases", NULL, "default-", NULL, ".db", 0},
    {"voice lists", NULL, "espeak-voices-", NULL, ".txt", 0},
    {"deformer weights", "deform-weights", "", ".bin", NULL, 0},
    {"deformed shapes", "deform-shapes", "", ".bin", NULL, 0},
};
#define KIND_COUNT (sizeof kinds / sizeof *kinds)

static int ends_with(const char *s, const char *end) {
    size_t n = strlen(s), m = strlen(end);
    return n >= m && strcmp(s + n - m, end) == 0;
}

static int is_kind(const cache_kind *k, const char *name) {
    /* A temporary file (of a killed run, too) counts as the file it was to become. */
    char target[256];
    long pid;
    if (fg_files_temp_pid(name, &pid, target, sizeof target)) name = target;
    else if (name[0] == '.' && name[1]) name++; /* a database's temporary file and its journals */
    if (strncmp(name, k->prefix, strlen(k->prefix)) != 0) return 0;
    return (!k->suffix || ends_with(name, k->suffix)) && (!k->infix || strstr(name, k->infix));
}

typedef struct tally {
    unsigned long long bytes;
    size_t files, failed;
} tally;

/* Counts (and with remove, removes) the regular files of kind k. */
static void walk_kind(const char *root, const cache_kind *k, int remove, tally *t) {
    char *dir = k->sub ? fg_strfmt("%s/%s", root, k->sub) : fg_strdup(root);
    struct stat ds;
    /* The cache dir may be a link the user made; the folders below it are ours. */
    int found = dir && (k->sub ? lstat(dir, &ds) : stat(dir, &ds)) == 0;
    DIR *d = found && S_ISDIR(ds.st_mode) ? opendir(dir) : NULL;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        if (!is_kind(k, e->d_name)) continue;
        char *path = fg_strfmt("%s/%s", dir, e->d_name);
        struct stat st;
        if (path && lstat(path, &st) == 0 && S_ISREG(st.st_mode)) {
            if (!remove || unlink(path) == 0) {
                t->bytes += (unsigned long long)st.st_size;
                t->files++;
            } else {
                fprintf(stderr, "facegraph cache: %s: cannot remove: %s\n", path, strerror(errno));
                t->failed++;
            }
        }
        free(path);
    }
    if (d) closedir(d);
    free(dir);
}

static void human_size(unsigned long long b, char *buf, size_t len) {
    if (b < 1024) snprintf(buf, len, "%llu B", b);
    else if (b < 1024ull * 1024) snprintf(buf, len, "%.1f KiB", b / 1024.0);
    else if (b < 1024ull * 1024 * 1024) snprintf(buf, len, "%.1f MiB", b / (1024.0 * 1024));
    else snprintf(buf, len, "%.2f GiB", b / (1024.0 * 1024 * 1024));
}

static void print_tally(const char *label, const tally *t) {
    char size[32];
    human_size(t->bytes, size, sizeof size);
    printf("%-18s %11s  %zu file%s\n", label, size, t->files, t->files == 1 ? "" : "s");
}

/* The totals of consecutive kinds with the same label, printed or removed. */
static int run_kinds(const char *root, int remove, int nodes_only) {
    tally total = {0, 0, 0};
    for (size_t i = 0; i < KIND_COUNT;) {
        tally t = {0, 0, 0};
        size_t j = i;
        for (; j < KIND_COUNT && strcmp(kinds[j].label, kinds[i].label) == 0; j++)
            if (!nodes_only || kinds[j].node_cache) walk_kind(root, &kinds[j], remove, &t);
        if (!nodes_only || kinds[i].node_cache) print_tally(kinds[i].label, &t);
        total.bytes += t.bytes;
        total.files += t.files;
        total.failed += t.failed;
        i = j;
    }
    print_tally(remove ? "removed" : "total", &total);
    return total.failed ? FG_EXIT_RUNTIME : FG_EXIT_OK;
}

int fg_cache_cmd_main(int argc, char **argv) {
    const char *sub = NULL, *dir_arg = NULL;
    int all = 0, nodes = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(cache_help, stdout);
            return FG_EXIT_OK;
        }
        if (strcmp(a, "--all") == 0) all = 1;
        else if (strcmp(a, "--nodes") == 0) nodes = 1;
        else if (strncmp(a, "--cache-dir=", 12) == 0) dir_arg = a + 12;
        else if (strcmp(a, "--cache-dir") == 0 && i + 1 < argc) dir_arg = argv[++i];
        else if (!sub && a[0] != '-') sub = a;
        else {
            fprintf(stderr, "facegraph cache: unexpected argument %s (see facegraph cache --help)\n", a);
            return FG_EXIT_INVALID;
        }
    }
    int info = sub && strcmp(sub, "info") == 0, clear = sub && strcmp(sub, "clear") == 0;
    if (!info && !clear) {
        fprintf(stderr, "facegraph cache: %s%s%s (usage: facegraph cache info|clear [--nodes|--all])\n",
                sub ? "unknown subcommand \"" : "missing info or clear", sub ? sub : "", sub ? "\"" : "");
        return FG_EXIT_INVALID;
    }
    if ((all && nodes) || (info && (all || nodes))) {
        fprintf(stderr, "facegraph cache: %s\n",
                info ? "--nodes and --all are for clear" : "--nodes and --all exclude each other");
        return FG_EXIT_INVALID;
    }
    char *root = dir_arg ? fg_strdup(dir_arg) : fg_host_cache_dir_path();
    if (!root) return FG_EXIT_RUNTIME;
    printf("cache dir: %s\n", root);
    int code = run_kinds(root, clear, clear && !all);
    free(root);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "facegraph cache: writing the report: %s\n", strerror(errno));
        return FG_EXIT_RUNTIME;
    }
    return code;
}
