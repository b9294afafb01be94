/* Host services as a plugin sees them: paths, atomic outputs, buffer
 * ownership, cancellation, per-node random streams. */
#define _POSIX_C_SOURCE 200809L /* fstatat */
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fg_buffer.h"
#include "fg_error.h"
#include "fg_file_identity.h"
#include "fg_host.h"
#include "fg_check.h"

static int exists(const char *p) {
    struct stat st;
    return stat(p, &st) == 0;
}

static size_t count_files(const char *dir) {
    char cmd[512];
    snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", dir);
    FILE *f = popen(cmd, "r");
    size_t n = 0;
    if (f && fscanf(f, "%zu", &n) != 1) n = 999;
    if (f) pclose(f);
    return n;
}

/* What the output hook saw of the last file. */
typedef struct seen {
    int calls;
    char path[512];
    size_t parts, bytes;
    int had_stamps, tmp_there;
    ino_t ino;
} seen;

static void on_output(void *user, const fg_output_written *w) {
    seen *s = user;
    s->calls++;
    snprintf(s->path, sizeof s->path, "%s", w->path);
    s->parts = w->part_count;
    s->bytes = 0;
    for (size_t i = 0; w->parts && i < w->part_count; i++) s->bytes += w->parts[i].size;
    s->had_stamps = w->st != NULL;
    s->ino = w->st ? w->st->st_ino : 0;
    struct stat st;
    s->tmp_there = fstatat(w->dfd, w->tmp_name, &st, 0) == 0 && (!w->st || st.st_ino == w->st->st_ino);
}

static char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *b = calloc(1, 1 << 16);
    *n = fread(b, 1, (1 << 16) - 1, f);
    fclose(f);
    return b;
}

int main(void) {
    char *p = fg_path_join_normalize("/a/b", "c/./d/../e");
    CHECK_STR(p, "/a/b/c/e");
    free(p);
    p = fg_path_join_normalize("/a/b", "../../../x");
    CHECK_STR(p, "/x");
    free(p);
    p = fg_path_join_normalize("/a", "/abs//y/");
    CHECK_STR(p, "/abs/y");
    free(p);
    CHECK(fg_path_is_under("/out/x", "/out"));
    CHECK(fg_path_is_under("/out", "/out"));
    CHECK(!fg_path_is_under("/outside/x", "/out"));

    char *cwd = getcwd(NULL, 0);
    char *out = fg_strfmt("%s/host-test-out", cwd);
    if (system("rm -rf host-test-out") != 0) return 1;
    fg_host_ctx c;
    fg_host_init(&c, "node1", "test.x/1", NULL, 42);
    c.out_dir = out;
    const fg_host *h = &c.host;
    fg_host_begin_call(&c);

    /* Atomic outputs: the temp file sits beside the target until commit. */
    char *target = fg_strfmt("%s/sub/file.txt", out);
    const char *tmp = h->output_begin(h, target);
    CHECK(tmp != NULL);
    if (tmp) {
        FILE *f = fopen(tmp, "w");
        fputs("data", f);
        fclose(f);
        CHECK(!exists(target));
        CHECK(h->output_commit(h, target) == FG_OK);
        CHECK(exists(target));
    }
    char *sub = fg_strfmt("%s/sub", out);
    CHECK(count_files(sub) == 1);
    /* Aborted, and left open at a failed end of call: both leave nothing. */
    char *t2 = fg_strfmt("%s/sub/two.txt", out), *t3 = fg_strfmt("%s/sub/three.txt", out);
    tmp = h->output_begin(h, t2);
    if (tmp) {
        FILE *f = fopen(tmp, "w");
        fputs("x", f);
        fclose(f);
    }
    h->output_abort(h, t2);
    tmp = h->output_begin(h, t3);
    if (tmp) {
        FILE *f = fopen(tmp, "w");
        fputs("x", f);
        fclose(f);
    }
    CHECK(count_files(sub) == 2);
    fg_host_end_call(&c, 0, NULL, 0);
    CHECK(count_files(sub) == 1 && !exists(t2) && !exists(t3));

    /* Outside the output folder: refused with a message. */
    fg_host_begin_call(&c);
    CHECK(h->output_begin(h, "/tmp/fg-host-test-outside.txt") == NULL);
    CHECK(c.error && strstr(c.error, "is outside the output folder"));
    fg_host_begin_call(&c);
    CHECK(c.error == NULL);                          /* each call starts clean */
    CHECK(h->output_commit(h, target) == FG_EINVAL); /* not begun */

    /* output_write: the parts one after the other, renamed into place;
     * the hook sees the bytes and the file's stamps before the rename, and
     * only the temporary file of an output a node wrote itself. */
    seen sn = {0};
    c.output_hook = on_output;
    c.output_hook_user = &sn;
    fg_host_begin_call(&c);
    char *t4 = fg_strfmt("%s/sub/four.txt", out);
    fg_file_part three[] = {{"ab", 2}, {NULL, 0}, {"cde", 3}};
    CHECK(FG_HOST_HAS(h, output_write) && h->output_write(h, t4, three, 3) == FG_OK);
    size_t n = 0;
    char *got = slurp(t4, &n);
    CHECK(got && n == 5 && memcmp(got, "abcde", 5) == 0);
    free(got);
    struct stat st4;
    CHECK(stat(t4, &st4) == 0 && sn.calls == 1 && strcmp(sn.path, t4) == 0 && sn.parts == 3 && sn.bytes == 5 &&
          sn.had_stamps && sn.ino == st4.st_ino && sn.tmp_there);
    /* More parts than one writev takes, and a part written again whole. */
    char many[300];
    fg_file_part lots[300];
    for (int i = 0; i < 300; i++) many[i] = (char)('a' + i % 26), lots[i] = (fg_file_part){&many[i], 1};
    CHECK(h->output_write(h, t4, lots, 300) == FG_OK);
    got = slurp(t4, &n);
    CHECK(got && n == 300 && memcmp(got, many, 300) == 0);
    free(got);
    CHECK(sn.calls == 2 && sn.bytes == 300);
    /* Bad parts and a path outside: refused, nothing left behind. */
    fg_file_part bad[] = {{NULL, 4}};
    char *t5 = fg_strfmt("%s/sub/five.txt", out);
    CHECK(h->output_write(h, t5, bad, 1) == FG_EINVAL && c.error && strstr(c.error, "a part without its bytes"));
    CHECK(h->output_write(h, t5, NULL, 2) == FG_EINVAL);
    CHECK(h->output_write(h, "/tmp/fg-host-test-outside.txt", three, 3) == FG_EIO && !exists(t5) &&
          !exists("/tmp/fg-host-test-outside.txt") && count_files(sub) == 2 && sn.calls == 2);
    /* An output the node wrote itself: the hook reads its temporary file. */
    tmp = h->output_begin(h, t5);
    if (tmp) {
        FILE *f = fopen(tmp, "w");
        fputs("five", f);
        fclose(f);
    }
    CHECK(h->output_commit(h, t5) == FG_OK && sn.calls == 3 && sn.parts == 0 && !sn.had_stamps && sn.tmp_there);
    c.output_hook = NULL;
    free(t4);
    free(t5);

    /* Buffers: only buffers of this call can grow; the rest is freed at
     * the end of the call unless kept. */
    fg_buffer *mine = h->buffer_new(h, FG_TYPE_TRACK);
    CHECK(mine && mine->type == FG_TYPE_TRACK && mine->version == 1 && mine->struct_size == sizeof(fg_track));
    CHECK(h->buffer_alloc(h, mine, 16) != NULL);
    fg_buffer *foreign = fg_buffer_new(FG_TYPE_TRACK);
    CHECK(h->buffer_alloc(h, foreign, 16) == NULL);
    CHECK(h->buffer_new(h, 999) == NULL);
    CHECK(h->buffer_alloc(h, mine, FG_BUFFER_MAX_ALLOC + 1) == NULL);
    fg_buffer *keep[] = {mine};
    fg_host_end_call(&c, 1, keep, 1);
    CHECK(fg_buffer_bytes(mine) == sizeof(fg_track) + 16);
    fg_buffer_free(mine);
    fg_buffer_free(foreign);

    /* Random: the same (seed, node) gives the same stream at every call. */
    fg_host_begin_call(&c);
    uint64_t a1 = h->random(h), a2 = h->random(h);
    fg_host_begin_call(&c);
    CHECK(h->random(h) == a1 && h->random(h) == a2 && a1 != a2);
    fg_host_ctx other;
    fg_host_init(&other, "node2", "test.x/1", NULL, 42);
    CHECK(other.host.random(&other.host) != a1);
    fg_host_cleanup(&other);
    CHECK(fg_host_node_seed(42, "node1") == fg_host_node_seed(42, "node1"));
    CHECK(fg_host_node_seed(42, "node1") != fg_host_node_seed(43, "node1"));

    /* Progress reports cancellation once requested. */
    CHECK(h->progress(h, 0.5) == 0);
    fg_cancel_requested = 1;
    CHECK(h->progress(h, 0.6) == 1);
    fg_cancel_requested = 0;

    /* Cache dir: from the environment, created on demand. */
    setenv("FACEGRAPH_CACHE_DIR", "host-test-out/cache/deep", 1);
    free(c.cache_dir);
    c.cache_dir = NULL;
    CHECK_STR(h->cache_dir(h), "host-test-out/cache/deep");
    CHECK(exists("host-test-out/cache/deep"));
    CHECK_STR(h->resource_dir(h), "");

    /* Buffer checks catch what would crash a downstream stage. */
    char why[200];
    fg_buffer *m = fg_buffer_new(FG_TYPE_MESH);
    fg_mesh *mesh = (fg_mesh *)m;
    mesh->vertex_count = 3;
    mesh->positions = fg_buffer_alloc(m, 9 * sizeof(float));
    mesh->normals = fg_buffer_alloc(m, 9 * sizeof(float));
    mesh->triangle_count = 1;
    mesh->indices = fg_buffer_alloc(m, 3 * sizeof(uint32_t));
    mesh->indices[2] = 3;
    CHECK(fg_buffer_check(m, why, sizeof why) == -1);
    CHECK_STR(why, "indices[2] = 3 is out of range (3 vertices)");
    mesh->indices[2] = 2;
    CHECK(fg_buffer_check(m, why, sizeof why) == 0);
    fg_buffer_free(m);
    fg_buffer *mo = fg_buffer_new(FG_TYPE_MOTION);
    ((fg_motion *)mo)->fps = 100;
    ((fg_motion *)mo)->dim = 4;
    CHECK(fg_buffer_check(mo, why, sizeof why) == -1);
    CHECK_STR(why, "dim 4 is not a multiple of 3");
    fg_buffer_free(mo);

    /* File identities: a fresh one always asks the file, and what it
     * learns is what the memo gives next; a file changed in the last
     * seconds is unsettled and never taken from the memo. */
    const char *idf = "host-test-out/identity.txt";
    FILE *fi = fopen(idf, "w");
    fputs("one", fi);
    fclose(fi);
    int unsettled = 0;
    uint64_t id1 = fg_file_identity(idf, &unsettled);
    CHECK(unsettled == 1);
    CHECK(fg_file_identity_recent(idf, &unsettled) == id1 && unsettled == 1);
    struct timespec old_times[2] = {{1000000000, 0}, {1000000000, 0}};
    CHECK(utimensat(AT_FDCWD, idf, old_times, 0) == 0); /* mtime long ago; ctime is now, so still unsettled */
    uint64_t id2 = fg_file_identity(idf, &unsettled);
    CHECK(id2 != id1);
    CHECK(fg_file_identity_recent(idf, NULL) == id2);
    fi = fopen(idf, "w");
    fputs("two, longer", fi);
    fclose(fi);
    uint64_t id3 = fg_file_identity(idf, NULL);
    CHECK(id3 != id2 && fg_file_identity_recent(idf, NULL) == id3);
    CHECK(fg_file_identity_recent("host-test-out/no-such-file", NULL) ==
          fg_file_identity("host-test-out/no-such-file", NULL));

    fg_host_cleanup(&c);
    free(target);
    free(t2);
    free(t3);
    free(sub);
    free(out);
    free(cwd);
    TEST_DONE();
}
