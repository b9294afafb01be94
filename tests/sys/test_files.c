/* lib/sys's atomic writer: a file appears whole or not at all, nothing
 * planted in the folder is written through, a failure leaves nothing
 * behind, and writers racing on one path each leave a whole file. */
#define _GNU_SOURCE
#include "fg_check.h"
#include "fg_files.h"

#include <dirent.h>
#include <facegraph/plugin.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static char work[256];

static char *at(const char *name) {
    static char buf[4][512];
    static int k;
    char *p = buf[k++ % 4];
    snprintf(p, 512, "%s/%s", work, name);
    return p;
}

static char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *b = malloc(1 << 20);
    *n = b ? fread(b, 1, 1 << 20, f) : 0;
    fclose(f);
    return b;
}

/* Entries of the work folder other than the ones named. */
static int others(const char *a, const char *b) {
    DIR *d = opendir(work);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));) {
        const char *s = e->d_name;
        if (strcmp(s, ".") && strcmp(s, "..") && (!a || strcmp(s, a)) && (!b || strcmp(s, b))) {
            printf("  left: %s\n", s);
            n++;
        }
    }
    if (d) closedir(d);
    return n;
}

static void write_whole(void) {
    char err[512] = "";
    CHECK(fg_files_write(at("a.txt"), "hello\n", 6, 0640, FG_FILES_SYNC, err, sizeof err) == FG_OK, "%s", err);
    size_t n = 0;
    char *b = slurp(at("a.txt"), &n);
    CHECK(b && n == 6 && memcmp(b, "hello\n", 6) == 0, "content");
    free(b);
    struct stat st;
    mode_t um = umask(0);
    umask(um);
    CHECK(stat(at("a.txt"), &st) == 0 && (st.st_mode & 0777) == (0640 & ~um), "mode %o", st.st_mode & 0777);
    CHECK(others("a.txt", NULL) == 0, "a temporary file was left");
}

/* A link planted at the destination is replaced, never written through. */
static void planted_link(void) {
    FILE *v = fopen(at("victim"), "w");
    fputs("precious", v);
    fclose(v);
    CHECK(symlink(at("victim"), at("b.txt")) == 0, "symlink");
    char err[512] = "";
    CHECK(fg_files_write(at("b.txt"), "new", 3, 0644, 0, err, sizeof err) == FG_OK, "%s", err);
    size_t n = 0;
    char *b = slurp(at("victim"), &n);
    CHECK(b && n == 8 && memcmp(b, "precious", 8) == 0, "the link's target was written");
    free(b);
    struct stat st;
    CHECK(lstat(at("b.txt"), &st) == 0 && S_ISREG(st.st_mode), "b.txt is not a plain file");
    unlink(at("victim"));
    unlink(at("b.txt"));
}

/* Temporary names are new each time, say whose they are and what they
 * stand for, and are created only where nothing is. */
static void temp_names(void) {
    int dfd = open(work, O_RDONLY | O_DIRECTORY);
    char *t1 = NULL, *t2 = NULL, target[64] = "";
    long pid = 0;
    int f1 = fg_files_temp_create(dfd, "c.png", 0600, &t1), f2 = fg_files_temp_create(dfd, "c.png", 0600, &t2);
    CHECK(f1 >= 0 && f2 >= 0 && t1 && t2 && strcmp(t1, t2) != 0, "two temporary names alike");
    CHECK(t1 && fg_files_temp_pid(t1, &pid, target, sizeof target) && pid == (long)getpid() &&
              strcmp(target, "c.png") == 0,
          "%s: pid %ld target %s", t1 ? t1 : "-", pid, target);
    CHECK(!fg_files_temp_pid("c.png", &pid, NULL, 0) && !fg_files_temp_pid(".c.png.tmp-12-1", &pid, NULL, 0),
          "a name that is no temporary one accepted");
    char path[512];
    CHECK(fg_files_temp_path(at("d.db"), path, sizeof path) == FG_OK && strncmp(path, at(".d.db.tmp-"), 10) == 0, "%s",
          path);
    /* A link at a temporary name (planted, or of another writer) is not opened. */
    unlinkat(dfd, t1, 0);
    CHECK(symlinkat("victim", dfd, t1) == 0, "symlink");
    CHECK(openat(dfd, t1, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0600) < 0, "O_EXCL opened a planted link");
    unlinkat(dfd, t1, 0);
    unlinkat(dfd, t2, 0);
    close(f1);
    close(f2);
    close(dfd);
    free(t1);
    free(t2);
}

/* Failures: a rename that cannot happen, a write past the size limit, an
 * abort, a folder that is not there.  Each leaves nothing. */
static void failures(void) {
    char err[512] = "";
    mkdir(at("dir.txt"), 0755);
    FILE *x = fopen(at("dir.txt/inside"), "w");
    fclose(x);
    CHECK(fg_files_write(at("dir.txt"), "x", 1, 0644, 0, err, sizeof err) == FG_EIO && strstr(err, "dir.txt"),
          "rename over a folder: '%s'", err);
    CHECK(others("dir.txt", NULL) == 0, "a failed rename left its temporary file");
    unlink(at("dir.txt/inside"));
    rmdir(at("dir.txt"));

    struct rlimit old;
    getrlimit(RLIMIT_FSIZE, &old);
    struct rlimit small = {4096, old.rlim_max}; /* the soft limit only: it can be raised again */
    signal(SIGXFSZ, SIG_IGN);
    static char big[65536];
    err[0] = 0;
    setrlimit(RLIMIT_FSIZE, &small);
    int rc = fg_files_write(at("big.bin"), big, sizeof big, 0644, 0, err, sizeof err);
    setrlimit(RLIMIT_FSIZE, &old);
    CHECK(rc == FG_EIO && strstr(err, "big.bin") && strstr(err, "cannot write"), "a file too large: %d '%s'", rc, err);
    CHECK(others(NULL, NULL) == 0, "a failed write left a file");

    fg_files_out o;
    CHECK(fg_files_begin(&o, at("e.txt"), 0644, err, sizeof err) == FG_OK, "%s", err);
    fputs("half", o.f);
    fg_files_abort(&o);
    CHECK(others(NULL, NULL) == 0, "an aborted write left a file");

    err[0] = 0;
    CHECK(fg_files_write(at("nowhere/f.txt"), "x", 1, 0644, 0, err, sizeof err) == FG_EIO &&
              strstr(err, "nowhere/f.txt"),
          "a missing folder: '%s'", err);
}

/* Writers racing on one path: every read sees one writer's whole file. */
static void concurrent(void) {
    enum { WRITERS = 4, ROUNDS = 200, SIZE = 20000 };
    pid_t kids[WRITERS];
    for (int w = 0; w < WRITERS; w++) {
        if ((kids[w] = fork()) == 0) {
            static char buf[SIZE];
            memset(buf, 'a' + w, sizeof buf);
            char err[512] = "";
            for (int r = 0; r < ROUNDS; r++)
                if (fg_files_write(at("race.bin"), buf, sizeof buf, 0644, 0, err, sizeof err)) {
                    fprintf(stderr, "writer %d: %s\n", w, err);
                    _exit(1);
                }
            _exit(0);
        }
    }
    int torn = 0, reads = 0;
    for (int i = 0; i < 2000; i++) {
        size_t n = 0;
        char *b = slurp(at("race.bin"), &n);
        if (!b) continue; /* not written yet */
        reads++;
        torn |= n != SIZE; /* an empty or short file is torn too */
        for (size_t k = 0; k < n; k++) torn |= b[k] != b[0];
        free(b);
    }
    int failed = 0;
    for (int w = 0; w < WRITERS; w++) {
        int st = 0;
        waitpid(kids[w], &st, 0);
        if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) fprintf(stderr, "writer %d: status %#x\n", w, st), failed = 1;
    }
    CHECK(!failed, "a writer failed");
    CHECK(!torn, "a reader saw a torn file (%d reads)", reads);
    CHECK(others("race.bin", NULL) == 0, "racing writers left temporary files");
    unlink(at("race.bin"));
}

int main(void) {
    snprintf(work, sizeof work, "/tmp/fg_test_files.XXXXXX");
    REQUIRE(mkdtemp(work), "mkdtemp");
    write_whole();
    unlink(at("a.txt"));
    planted_link();
    temp_names();
    failures();
    concurrent();
    rmdir(work);
    TEST_DONE();
}
