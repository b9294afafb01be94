/* The framework's file helpers and the graph save: links are never
 * followed, temporary names are unpredictable and say whose they are,
 * stale ones of dead processes are swept, a full disk is an error. */
#define _GNU_SOURCE
#include "fg_error.h"
#include "fg_fs.h"
#include "fg_graph.h"
#include "test_check.h"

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
    if (f) { fputs(text, f); fclose(f); }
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

static long dead_pid(void) {
    pid_t pid = fork();
    if (pid == 0) _exit(0);
    waitpid(pid, NULL, 0);
    return (long)pid;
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
    int fa = fg_fs_create_temp(dfd, "x.png", &a), fb = fg_fs_create_temp(dfd, "x.png", &b);
    CHECK(fa >= 0 && fb >= 0 && a && b && strcmp(a, b) != 0);
    long pid = 0;
    CHECK(a && fg_fs_temp_name_pid(a, &pid) && pid == (long)getpid());
    CHECK(!fg_fs_temp_name_pid("x.png", &pid) && !fg_fs_temp_name_pid(".x.png.tmp-12-1", &pid));
    close(fa);
    close(fb);
    free(a);
    free(b);
    close(dfd);
    free(dir);
}

static void test_sweep(void) {
    char *dir = at("sweep");
    mkdir(dir, 0755);
    long gone = dead_pid();
    char *stale = fg_strfmt(".a.txt.tmp-%ld-0123456789abcdef", gone);
    char *live = fg_strfmt(".b.txt.tmp-%ld-0123456789abcdef", (long)getpid());
    char *p1 = fg_strfmt("sweep/%s", stale), *p2 = fg_strfmt("sweep/%s", live);
    char *p3 = fg_strfmt("sweep/deep/%s", stale);
    char *sub = at("sweep/deep");
    mkdir(sub, 0755);
    put(p1, "x");
    put(p2, "x");
    put(p3, "x");
    put("sweep/.c.txt.tmp-1-xyz", "not ours");
    /* A linked folder is not entered. */
    char *other = at("elsewhere"), *link = at("sweep/link");
    mkdir(other, 0755);
    char *p4 = fg_strfmt("elsewhere/%s", stale);
    put(p4, "x");
    CHECK(symlink(other, link) == 0);
    CHECK(fg_fs_sweep_stale_temps(dir, 4) == 2);
    CHECK(!exists(p1) && !exists(p3));
    CHECK(exists(p2) && exists("sweep/.c.txt.tmp-1-xyz") && exists(p4));
    free(stale); free(live); free(p1); free(p2); free(p3); free(p4);
    free(sub); free(other); free(link); free(dir);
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
    free(real); free(link); free(tree);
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
