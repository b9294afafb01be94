/* The registry with a plugin index, through its C API: what a scan opens,
 * what a lookup opens, and that types found earlier stay valid while later
 * lookups load more plugins. */
#include "fg_registry.h"
#include "test_check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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

    /* Cold: every file opened and kept loaded, the index written once. */
    fg_registry *r;
    fg_registry_stats st = scan(&r, index);
    CHECK(st.files >= 3 && st.opened == st.files && st.from_index == 0 && st.index_writes == 1);
    CHECK(fg_registry_plugin_count(r) == st.files);
    CHECK(access(index, R_OK) == 0);
    fg_registry_free(r);

    /* Warm: nothing opened until asked for. */
    st = scan(&r, index);
    CHECK(st.opened == 0 && st.from_index == st.files && st.index_writes == 0);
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
    fg_registry_free(r);

    /* Asked for by name, a file the scan left unloaded is loaded. */
    st = scan(&r, index);
    char path[4096];
    snprintf(path, sizeof path, "%s/fg_test_nodes.so", FG_TEST_PLUGIN_DIR);
    const char *reason = NULL;
    CHECK(fg_registry_load_file(r, path, &reason) == 0 && reason == NULL);
    CHECK(fg_registry_plugin_count(r) == 1);
    fg_registry_free(r);

    /* No index: the scan opens everything. */
    st = scan(&r, NULL);
    CHECK(st.opened == st.files && fg_registry_plugin_count(r) == st.files);
    fg_registry_free(r);
    unlink(index);
    TEST_DONE();
}
