/* The registry with a plugin index, through its C API: what a scan opens,
 * what a lookup opens, and that types found earlier stay valid while later
 * lookups load more plugins; the file identity each plugin was loaded
 * from; files too fresh to index; identities above 2^53; and a type
 * freed when the indexed file that claimed it no longer loads. */
#define _DEFAULT_SOURCE
#include "fg_hash.h"
#include "fg_plugin_index.h"
#include "fg_registry.h"
#include "fg_check.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static uint64_t identity_of(const char *path, int *unsettled) {
    fg_hasher h;
    fg_hash_init(&h);
    int u = fg_hash_file_identity(&h, path);
    if (unsettled) *unsettled = u;
    return fg_hash_final(&h);
}

/* Every plugin loaded now carries the identity of its file as it is. */
static int identities_match(const fg_registry *r) {
    int ok = fg_registry_plugin_count(r) > 0;
    for (size_t i = 0; i < fg_registry_plugin_count(r); i++) {
        const fg_plugin *p = fg_registry_plugin(r, i);
        int unsettled;
        uint64_t now = identity_of(p->file, &unsettled);
        if (p->load_identity != now || p->load_unsettled != unsettled) {
            fprintf(stderr, "%s: load identity %016llx/%d, now %016llx/%d\n", p->file,
                    (unsigned long long)p->load_identity, p->load_unsettled, (unsigned long long)now, unsettled);
            ok = 0;
        }
    }
    return ok;
}

/* Wait until no .so in dir changed within FG_FILE_SETTLE_SECONDS (a build
 * just before the test would otherwise keep them out of the index). */
static void wait_settled(const char *dir) {
    for (int tries = 0; tries < 50; tries++) {
        int fresh = 0;
        DIR *d = opendir(dir);
        struct dirent *de;
        while (d && (de = readdir(d))) {
            size_t n = strlen(de->d_name);
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", dir, de->d_name);
            int u = 0;
            if (n > 3 && strcmp(de->d_name + n - 3, ".so") == 0) identity_of(path, &u);
            fresh |= u;
        }
        if (d) closedir(d);
        if (!fresh) return;
        usleep(200 * 1000);
    }
}

static int copy_file(const char *from, const char *to) {
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    char buf[65536];
    size_t n;
    int ok = in && out;
    while (ok && (n = fread(buf, 1, sizeof buf, in)) > 0) ok = fwrite(buf, 1, n, out) == n;
    if (in) fclose(in);
    if (out && fclose(out)) ok = 0;
    return ok ? 0 : -1;
}

static fg_registry_stats scan_one(fg_registry **out, const char *dir, const char *index) {
    char *dirs[] = {(char *)dir};
    fg_registry *r = fg_registry_new();
    fg_registry_scan_dirs(r, dirs, 1, index);
    fg_registry_stats st;
    fg_registry_get_stats(r, &st);
    *out = r;
    return st;
}

/* Identities above 2^53 (overlayfs xino inodes) survive the index file. */
static void big_identities(void) {
    const char *path = "registry-index-big.json";
    fg_index_entry e = {0};
    e.file = "/nowhere/big.so";
    e.id.size = 12345;
    e.id.ino = (UINT64_C(1) << 60) + 1;
    e.id.dev = UINT64_MAX;
    e.id.mtime_s = 1700000000;
    e.id.mtime_ns = 999999999;
    e.id.ctime_s = 1700000001;
    e.id.ctime_ns = 1;
    fg_plugin_index ix = {0}, back = {0};
    CHECK(fg_plugin_index_add(&ix, &e) == 0);
    CHECK(fg_plugin_index_write(&ix, path, "test host") == 0);
    CHECK(fg_plugin_index_read(&back, path, "test host") == 0);
    const fg_index_entry *got = fg_plugin_index_find(&back, e.file);
    CHECK(got && fg_file_id_equal(&got->id, &e.id));
    fg_plugin_index_free(&ix);
    fg_plugin_index_free(&back);
    unlink(path);
}

static fg_registry_stats scan(fg_registry **out, const char *index) {
    char *dirs[] = {FG_PLUGIN_BUILD_DIR, FG_TEST_PLUGIN_DIR};
    fg_registry *r = fg_registry_new();
    fg_registry_scan_dirs(r, dirs, 2, index);
    fg_registry_stats st;
    fg_registry_get_stats(r, &st);
    *out = r;
    return st;
}

int main(void) {
    char index[] = "registry-index-test.json";
    unlink(index);
    wait_settled(FG_PLUGIN_BUILD_DIR);
    wait_settled(FG_TEST_PLUGIN_DIR);
    big_identities();

    /* Cold: every file read in a probe child, none opened here, the index
     * written once; then everything opens on demand. */
    fg_registry *r;
    fg_registry_stats st = scan(&r, index);
    CHECK(st.files >= 3 && st.probed == st.files && st.opened == 0 && st.from_index == 0 && st.index_writes == 1);
    CHECK(fg_registry_plugin_count(r) == 0);
    CHECK(access(index, R_OK) == 0);
    fg_registry_load_all(r);
    fg_registry_get_stats(r, &st);
    CHECK(st.opened == st.files && fg_registry_plugin_count(r) == st.files && st.index_writes == 1);
    CHECK(identities_match(r)); /* loads after a probe */
    fg_registry_free(r);

    /* Warm: nothing opened until asked for. */
    st = scan(&r, index);
    CHECK(st.opened == 0 && st.probed == 0 && st.from_index == st.files && st.index_writes == 0);
    CHECK(fg_registry_plugin_count(r) == 0 && fg_registry_type_count(r) == 0);
    const fg_node_type *src = fg_registry_find(r, "test.source", NULL);
    CHECK(src && strcmp(src->full_id, "test.source/1") == 0);
    fg_registry_get_stats(r, &st);
    CHECK(st.opened == 1 && fg_registry_plugin_count(r) == 1);
    /* Loading another plugin does not move the types found before. */
    const fg_node_type *probe = fg_registry_find(r, "fg.probe/1", NULL);
    CHECK(probe && strcmp(probe->desc->id, "fg.probe") == 0);
    CHECK(strcmp(src->full_id, "test.source/1") == 0 && strcmp(src->desc->id, "test.source") == 0);
    CHECK(fg_registry_find(r, "test.source/1", NULL) == src);
    fg_registry_get_stats(r, &st);
    CHECK(st.opened == 2);
    /* An unknown type opens nothing; a command opens its file. */
    char *why = NULL;
    CHECK(fg_registry_find(r, "test.nothing", &why) == NULL);
    CHECK_STR(why, "unknown node type \"test.nothing\" (see `facegraph plugins`)");
    free(why);
    fg_registry_get_stats(r, &st);
    CHECK(st.opened == 2);
    const fg_plugin *owner = NULL;
    CHECK(fg_registry_command(r, "testcmd", &owner) != NULL && owner && strcmp(owner->entry->id, "fg.test") == 0);
    fg_registry_get_stats(r, &st);
    CHECK(st.opened == 2); /* testcmd is in the plugin of test.source */
    /* Load all: every file, in search order. */
    fg_registry_load_all(r);
    fg_registry_get_stats(r, &st);
    CHECK(fg_registry_plugin_count(r) == st.files);
    for (size_t i = 1; i < fg_registry_plugin_count(r); i++)
        if (strcmp(fg_registry_plugin(r, i - 1)->file, fg_registry_plugin(r, i)->file) > 0 &&
            strncmp(fg_registry_plugin(r, i)->file, FG_TEST_PLUGIN_DIR, strlen(FG_TEST_PLUGIN_DIR)) != 0)
            CHECK(!"plugins listed in search order");
    CHECK(strcmp(src->full_id, "test.source/1") == 0);
    CHECK(identities_match(r)); /* loads on first use and load_all */
    fg_registry_free(r);

    /* Asked for by name, a file the scan left unloaded is loaded. */
    st = scan(&r, index);
    char path[4096];
    snprintf(path, sizeof path, "%s/fg_test_nodes.so", FG_TEST_PLUGIN_DIR);
    const char *reason = NULL;
    CHECK(fg_registry_load_file(r, path, &reason) == 0 && reason == NULL);
    CHECK(fg_registry_plugin_count(r) == 1);
    CHECK(identities_match(r)); /* load_file */
    fg_registry_free(r);

    /* No index: the scan reads everything in a child, then opens it. */
    st = scan(&r, NULL);
    CHECK(st.probed == st.files && st.opened == st.files && fg_registry_plugin_count(r) == st.files);
    fg_registry_free(r);
    unlink(index);

    /* Two copies of one plugin: the second is refused as a duplicate. */
    const char *dup = "registry-index-dup";
    char a[4096], b[4096], from[4096], dupindex[] = "registry-index-dup.json";
    mkdir(dup, 0755);
    snprintf(a, sizeof a, "%s/a.so", dup);
    snprintf(b, sizeof b, "%s/b.so", dup);
    snprintf(from, sizeof from, "%s/fg_test_nodes.so", FG_TEST_PLUGIN_DIR);
    unlink(dupindex);
    CHECK(copy_file(from, a) == 0 && copy_file(from, b) == 0);
    /* Just written: probed, loaded when used, marked unsettled, and kept
     * out of the index. */
    st = scan_one(&r, dup, dupindex);
    CHECK(st.files == 2 && st.probed == 2 && st.opened == 0 && fg_registry_refusal_count(r) == 1);
    fg_registry_load_all(r);
    CHECK(fg_registry_plugin_count(r) == 1 && fg_registry_plugin(r, 0)->load_unsettled == 1);
    CHECK(identities_match(r));
    fg_registry_free(r);
    st = scan_one(&r, dup, dupindex);
    CHECK(st.from_index == 0 && st.probed == 2);
    fg_registry_free(r);
    /* Settled: indexed once, then described by the index. */
    wait_settled(dup);
    st = scan_one(&r, dup, dupindex);
    CHECK(st.from_index == 0 && st.probed == 2 && st.index_writes == 1);
    fg_registry_load_all(r);
    CHECK(fg_registry_plugin_count(r) == 1 && fg_registry_plugin(r, 0)->load_unsettled == 0);
    fg_registry_free(r);
    st = scan_one(&r, dup, dupindex);
    CHECK(st.from_index == 2 && st.opened == 0 && fg_registry_refusal_count(r) == 1);
    /* a.so no longer loads: on first use its type goes to b.so, whose
     * duplicate refusal is withdrawn, as if both had been opened. */
    FILE *f = fopen(a, "wb");
    CHECK(f && fputs("not a library\n", f) >= 0 && fclose(f) == 0);
    why = NULL;
    src = fg_registry_find(r, "test.source", &why);
    CHECK(src && strcmp(src->plugin->file, b) == 0);
    if (!src) fprintf(stderr, "find: %s\n", why ? why : "(no reason)");
    free(why);
    CHECK(fg_registry_refusal_count(r) == 1 && strcmp(fg_registry_refusal(r, 0)->file, a) == 0 &&
          strncmp(fg_registry_refusal(r, 0)->reason, "cannot load:", 12) == 0);
    CHECK(identities_match(r));
    const fg_plugin *cmd_owner = NULL;
    CHECK(fg_registry_command(r, "testcmd", &cmd_owner) && cmd_owner && strcmp(cmd_owner->file, b) == 0);
    fg_registry_free(r);
    unlink(a);
    unlink(b);
    rmdir(dup);
    unlink(dupindex);
    TEST_DONE();
}
