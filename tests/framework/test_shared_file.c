/* The host's shared_file: files named by their contents in the run's
 * shared folder, written once, checked against the bytes, never written
 * through a link in its place or a name that leaves the folder; and
 * relative paths for URIs. */
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fg_check.h"
#include "fg_error.h"
#include "fg_host.h"
#include "fg_shared_file.h"

/* "abc" in one piece, "a" + "" + "bc" in three: the same bytes. */
static const fg_file_part ABC[1] = {{"abc", 3}}, ABD[1] = {{"abd", 3}}, A_BC[3] = {{"a", 1}, {NULL, 0}, {"bc", 2}};

static void check_relative(const char *dir, const char *path, const char *want) {
    char *r = fg_path_relative(dir, path);
    CHECK_STR(r, want);
    free(r);
}

static ino_t inode_of(const char *p) {
    struct stat st;
    return lstat(p, &st) == 0 ? st.st_ino : 0;
}

static void write_file(const char *path, const void *bytes, size_t n) {
    FILE *f = fopen(path, "wb");
    CHECK(f && fwrite(bytes, 1, n, f) == n);
    if (f) fclose(f);
}

int main(void) {
    check_relative("/out/row1", "/out/shared/rig-1.bin", "../shared/rig-1.bin");
    check_relative("/out", "/out/rig-1.bin", "rig-1.bin");
    check_relative("/out/a/b", "/out/rig.bin", "../../rig.bin");
    check_relative("/out/ab", "/out/a/rig.bin", "../a/rig.bin");
    check_relative("/", "/x/y.bin", "x/y.bin");
    check_relative("/a", "/b/c.bin", "../b/c.bin");

    /* Named by the bytes: the same bytes, the same name; others, another. */
    char *n1 = fg_shared_file_name("rig.bin", ABC, 1), *n2 = fg_shared_file_name("rig.bin", ABC, 1),
         *n3 = fg_shared_file_name("rig.bin", ABD, 1), *n4 = fg_shared_file_name("rig", ABC, 1);
    CHECK(n1 && n2 && n3 && n4);
    CHECK_STR(n1, n2);
    CHECK(strcmp(n1, n3) != 0);
    CHECK(strlen(n1) == strlen("rig-") + 32 + strlen(".bin") && strncmp(n1, "rig-", 4) == 0);
    CHECK(strlen(n4) == strlen("rig-") + 32 && strncmp(n1, n4, strlen(n4)) == 0);
    char *n5 = fg_shared_file_name("rig.bin", A_BC, 3);
    CHECK_STR(n5, n1);
    free(n5);
    CHECK(fg_shared_file_name("a/b.bin", ABC, 1) == NULL);
    CHECK(fg_shared_file_name(".bin", ABC, 1) == NULL);
    CHECK(fg_shared_file_name("", ABC, 1) == NULL);
    free(n2), free(n3), free(n4);

    char *cwd = getcwd(NULL, 0);
    if (system("rm -rf shared-test && mkdir -p shared-test/out/row") != 0) return 1;
    char *out = fg_strfmt("%s/shared-test/out/row", cwd), *shared = fg_strfmt("%s/shared-test/out/shared", cwd);
    char *beside = fg_strfmt("%s/line.gltf", out), *path = fg_strfmt("%s/%s", shared, n1);
    fg_shared_used used = {0};
    fg_host_ctx c;
    fg_host_init(&c, "gltf", "fg.export.gltf/1", NULL, 1);
    c.out_dir = out;
    c.shared_dir = shared;
    c.shared_used = &used;
    const fg_host *h = &c.host;
    CHECK(FG_HOST_HAS(h, shared_file));
    fg_host_begin_call(&c);

    /* Written, then found: the second call writes nothing. */
    char rel[256];
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_OK);
    char *want = fg_strfmt("../shared/%s", n1);
    CHECK_STR(rel, want);
    const ino_t first = inode_of(path);
    CHECK(first != 0);
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_OK);
    CHECK(inode_of(path) == first);
    CHECK(used.count == 1 && strcmp(used.paths[0], path) == 0);
    CHECK(fg_shared_file_holds(path, ABC, 1));
    CHECK(h->shared_file(h, "rig.bin", A_BC, 3, beside, rel, sizeof rel) == FG_OK && inode_of(path) == first);

    /* Changed behind our back (same size): checked again, written again. */
    write_file(path, "xyz", 3);
    CHECK(!fg_shared_file_holds(path, ABC, 1));
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_OK);
    FILE *f = fopen(path, "rb");
    char back[4] = {0};
    CHECK(f && fread(back, 1, 3, f) == 3);
    if (f) fclose(f);
    CHECK_STR(back, "abc");
    /* Rewritten from outside with the same bytes: compared piece by piece. */
    write_file(path, "abc", 3);
    CHECK(fg_shared_file_holds(path, A_BC, 3));

    /* A link in its place is replaced, not followed. */
    char *victim = fg_strfmt("%s/shared-test/victim", cwd);
    write_file(victim, "abc", 3);
    CHECK(unlink(path) == 0 && symlink(victim, path) == 0);
    CHECK(!fg_shared_file_holds(path, ABC, 1));
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_OK);
    struct stat st;
    CHECK(lstat(path, &st) == 0 && S_ISREG(st.st_mode));
    CHECK(lstat(victim, &st) == 0 && st.st_size == 3);

    /* Bad names and a URI that does not fit are refused with a message. */
    CHECK(h->shared_file(h, "../rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_EINVAL);
    CHECK(c.error && strstr(c.error, "not a file name"));
    fg_host_begin_call(&c);
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, 8) == FG_EINVAL);
    CHECK(c.error && strstr(c.error, "too long"));
    fg_host_begin_call(&c);
    /* No shared folder: nothing to write into. */
    c.shared_dir = NULL;
    CHECK(h->shared_file(h, "rig.bin", ABC, 1, beside, rel, sizeof rel) == FG_EINVAL);
    CHECK(c.error && strstr(c.error, "no shared folder"));
    c.shared_dir = shared;
    fg_host_begin_call(&c);
    fg_host_cleanup(&c);
    fg_shared_used_clear(&used);
    free(n1), free(want), free(out), free(shared), free(beside), free(path), free(victim), free(cwd);
    TEST_DONE();
}
