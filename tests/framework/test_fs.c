/* The framework's file helpers and the graph save: links are never
 * followed, temporary names are unpredictable and say whose they are,
 * stale ones of dead processes are swept, a full disk is an error. */
#define _GNU_SOURCE
#include "fg_error.h"
#include "fg_fs.h"
#include "fg_graph.h"
#include "fg_check.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char work[512];

static char *at(const char *name) { return fg_strfmt("%s/%s", work, name); }

static int exists(const char *name) {
    char *p = at(name);
    struct stat st;
    int r = lstat(p, &st) == 0;
    free(p);
    return r;
}

static void put(const char *name, const char *text) {
    char *p = at(name);
    FILE *f = fopen(p, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    free(p);
}

static char *get(const char *name) {
    char *p = at(name);
    FILE *f = fopen(p, "r");
    free(p);
    if (!f) return NULL;
    char *buf = calloc(1, 1 << 16);
    if (buf) fread(buf, 1, (1 << 16) - 1, f);
    fclose(f);
    return buf;
}

/* Make a temporary file for `name` in `dir` from a process that then
 * exits: what a killed run leaves.  Returns its name (malloc'ed). */
static char *temp_of_dead_process(const char *dir, const char *name) {
    int pfd[2];
    if (pipe(pfd)) return NULL;
    pid_t pid = fork();
    if (pid == 0) {
        int dfd = open(dir, O_RDONLY | O_DIRECTORY);
        char *t = NULL;
        if (dfd >= 0 && fg_files_temp_create(dfd, name, 0666, &t) >= 0) {
            ssize_t w = write(pfd[1], t, strlen(t));
            (void)w;
        }
        _exit(0);
    }
    close(pfd[1]);
    char buf[512] = "";
    ssize_t n = read(pfd[0], buf, sizeof buf - 1);
    close(pfd[0]);
    waitpid(pid, NULL, 0);
    return n > 0 ? fg_strdup(buf) : NULL;
}

static fg_graph *small_graph(void) {
    fg_diags d = {0};
    const char *text = "{\"facegraph\": 1, \"nodes\": {}}";
    fg_graph *g = fg_graph_load_text("g.json", work, text, strlen(text), &d);
    fg_diags_free(&d);
    return g;
}

static void test_graph_save_ignores_planted_links(void) {
    fg_graph *g = small_graph();
    CHECK(g != NULL);
    put("victim", "precious\n");
    /* The names the old scheme used: "<path>.tmp-<pid>". */
    char *graph = at("saved.json"), *victim = at("victim");
    char *planted = fg_strfmt("%s.tmp-%ld", graph, (long)getpid());
    CHECK(symlink(victim, planted) == 0);
    fg_diags d = {0};
    CHECK(fg_graph_save(g, graph, &d) == 0);
    char *saved = get("saved.json"), *kept = get("victim");
    CHECK(saved && strstr(saved, "\"facegraph\""));
    CHECK_STR(kept, "precious\n");
    unlink(planted);
    free(saved);
    free(kept);
    free(planted);
    free(graph);
    free(victim);
    fg_diags_free(&d);
    fg_graph_free(g);
}

static void test_graph_save_full_disk(void) {
    char *dir = at("full");
    mkdir(dir, 0755);
    if (mount("tmpfs", dir, "tmpfs", 0, "size=16k") != 0) {
        fprintf(stderr, "skipped: a full tmpfs needs root (%s)\n", strerror(errno));
        free(dir);
        return;
    }
    fg_graph *g = small_graph();
    char *path = fg_strfmt("%s/g.json", dir), *filler = fg_strfmt("%s/filler", dir);
    fg_diags d = {0};
    CHECK(fg_graph_save(g, path, &d) == 0);
    int fd = open(filler, O_WRONLY | O_CREAT, 0644);
    char block[512] = {0};
    while (write(fd, block, sizeof block) > 0) {}
    close(fd);
    CHECK(fg_graph_save(g, path, &d) == -1);
    CHECK(d.count == 1 && strstr(d.items[0].msg, "No space left on device"));
    struct stat st;
    CHECK(stat(path, &st) == 0 && st.st_size > 10); /* the old one stays */
    fg_diags_free(&d);
    fg_graph_free(g);
    umount(dir);
    free(path);
    free(filler);
    free(dir);
}

static void test_temp_names(void) {
    char *dir = at("temps");
    mkdir(dir, 0755);
    int dfd = open(dir, O_RDONLY | O_DIRECTORY);
    char *a = NULL, *b = NULL;
    int fa = fg_files_temp_create(dfd, "x.png", 0666, &a), fb = fg_files_temp_create(dfd, "x.png", 0666, &b);
    CHECK(fa >= 0 && fb >= 0 && a && b && strcmp(a, b) != 0);
    long pid = 0;
    CHECK(a && fg_files_temp_pid(a, &pid, NULL, 0) && pid == (long)getpid());
    CHECK(!fg_files_temp_pid("x.png", &pid, NULL, 0) && !fg_files_temp_pid(".x.png.tmp-12-1", &pid, NULL, 0));
    close(fa);
    close(fb);
    free(a);
    free(b);
    close(dfd);
    free(dir);
}

static void test_sweep(void) {
    char *dir = at("sweep"), *deep = at("sweep/deep"), *other = at("elsewhere"), *link = at("sweep/link");
    mkdir(dir, 0755);
    mkdir(deep, 0755);
    mkdir(other, 0755);
    char *stale = temp_of_dead_process(dir, "a.txt"), *stale_deep = temp_of_dead_process(deep, "a.txt");
    char *behind_link = temp_of_dead_process(other, "a.txt");
    CHECK(stale && stale_deep && behind_link);
    CHECK(symlink(other, link) == 0); /* a linked folder is not entered */
    int dfd = open(dir, O_RDONLY | O_DIRECTORY);
    char *live = NULL;
    int fd = fg_files_temp_create(dfd, "b.txt", 0666, &live);
    CHECK(fd >= 0);
    /* The same dead pid, made on another host: its tag differs. */
    char *foreign = fg_strdup(stale ? stale : "x");
    char *tag = foreign + strlen(foreign) - 16;
    tag[0] = tag[0] == 'f' ? '0' : 'f';
    char *pf = fg_strfmt("sweep/%s", foreign);
    put(pf, "x");
    put("sweep/.c.txt.tmp-1-xyz", "not a temporary name");
    CHECK(fg_files_sweep_stale(dir, 4) == 2);
    char *p1 = fg_strfmt("sweep/%s", stale ? stale : "?"),
         *p2 = fg_strfmt("sweep/deep/%s", stale_deep ? stale_deep : "?");
    char *p3 = fg_strfmt("elsewhere/%s", behind_link ? behind_link : "?"),
         *p4 = fg_strfmt("sweep/%s", live ? live : "?");
    CHECK(!exists(p1) && !exists(p2));
    CHECK(exists(p3) && exists(p4) && exists(pf) && exists("sweep/.c.txt.tmp-1-xyz"));
    if (fd >= 0) close(fd);
    close(dfd);
    free(stale);
    free(stale_deep);
    free(behind_link);
    free(live);
    free(foreign);
    free(p1);
    free(p2);
    free(p3);
    free(p4);
    free(pf);
    free(dir);
    free(deep);
    free(other);
    free(link);
}

static void test_open_dir_below_refuses_links(void) {
    char *real = at("tree/real"), *link = at("tree/link");
    char *tree = at("tree");
    mkdir(tree, 0755);
    mkdir(real, 0755);
    CHECK(symlink(real, link) == 0);
    int base = open(tree, O_RDONLY | O_DIRECTORY);
    int fd = fg_fs_open_dir_below(base, "real/made/deeper", 1);
    CHECK(fd >= 0);
    if (fd >= 0) close(fd);
    errno = 0;
    CHECK(fg_fs_open_dir_below(base, "link/x", 1) == -1 && errno == ELOOP);
    CHECK(!exists("tree/real/x"));
    CHECK(fg_fs_open_dir_below(base, "../x", 1) == -1);
    close(base);
    free(real);
    free(link);
    free(tree);
}

int main(void) {
    char *cwd = getcwd(NULL, 0);
    snprintf(work, sizeof work, "%s/fs-work", cwd ? cwd : ".");
    free(cwd);
    if (system("rm -rf fs-work") != 0) return 1;
    mkdir(work, 0755);
    test_graph_save_ignores_planted_links();
    test_graph_save_full_disk();
    test_temp_names();
    test_sweep();
    test_open_dir_below_refuses_links();
    TEST_DONE();
}
