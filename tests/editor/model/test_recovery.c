/* Recovery files: written while modified, found, restored, removed on save
 * and on a clean quit; the untitled one under $XDG_STATE_HOME; and a child
 * editing a document, SIGKILLed mid-edit, leaves a file that restores all
 * but its last few seconds of work. */
#include "model_test.h"

#include <errno.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define WORK FE_TEST_WORK

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int exists(const char *p) {
    struct stat st;
    return stat(p, &st) == 0;
}

static const char *small =
    "{\"facegraph\": 1, \"nodes\": {\"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"one\"}}}}\n";

static void write_find_restore(fg_registry *r) {
    test_write(WORK "/g.json", small);
    unlink(WORK "/g.json.recovery");
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, WORK "/g.json", &d);
    CHECK(doc != NULL);
    if (!doc) return;
    char *p = fe_recovery_path(WORK "/g.json");
    CHECK_STR(p, WORK "/g.json.recovery");
    free(p);
    CHECK(fe_recovery_find(WORK "/g.json") == NULL);

    fe_recovery *rec = fe_recovery_new(2.0);
    CHECK(fe_recovery_tick(rec, doc, 100.0, &d) == 0); /* not modified: nothing */
    CHECK(!exists(WORK "/g.json.recovery"));
    fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("two"));
    CHECK(fe_recovery_tick(rec, doc, 100.5, &d) == 1);
    CHECK(exists(WORK "/g.json.recovery"));
    fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("three"));
    CHECK(fe_recovery_tick(rec, doc, 101.0, &d) == 0); /* within the interval */
    CHECK(fe_recovery_tick(rec, doc, 102.6, &d) == 1);
    CHECK(fe_recovery_tick(rec, doc, 105.0, &d) == 0); /* nothing new */

    char *found = fe_recovery_find(WORK "/g.json");
    CHECK_STR(found, WORK "/g.json.recovery");
    fe_doc *fresh = fe_doc_open(r, WORK "/g.json", &d);
    CHECK(fresh && fe_recovery_restore(fresh, found, &d) == 0);
    if (fresh) {
        CHECK_STR(cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(fresh, "speech"), "text")),
                  "three");
        CHECK(fe_doc_modified(fresh));
        CHECK_STR(fe_doc_path(fresh), WORK "/g.json");
        char *a = fe_doc_text(doc), *b = fe_doc_text(fresh);
        CHECK(strcmp(a, b) == 0);
        free(a);
        free(b);
    }
    free(found);
    fe_doc_free(fresh);

    /* Saving removes it, and an unmodified doc writes none. */
    CHECK(fe_doc_save(doc, NULL, &d) == 0);
    CHECK(!exists(WORK "/g.json.recovery"));
    CHECK(fe_recovery_tick(rec, doc, 110.0, &d) == 0);
    CHECK(!exists(WORK "/g.json.recovery"));
    /* Undoing back to the saved text removes the file again. */
    fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("four"));
    CHECK(fe_recovery_tick(rec, doc, 120.0, &d) == 1 && exists(WORK "/g.json.recovery"));
    fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("three"));
    CHECK(!fe_doc_modified(doc));
    CHECK(fe_recovery_tick(rec, doc, 121.0, &d) == 0 && !exists(WORK "/g.json.recovery"));
    /* A clean quit removes it. */
    fe_doc_set_param(doc, "speech", "text", cJSON_CreateString("five"));
    CHECK(fe_recovery_tick(rec, doc, 130.0, &d) == 1 && exists(WORK "/g.json.recovery"));
    fe_recovery_quit(rec, doc);
    CHECK(!exists(WORK "/g.json.recovery"));
    /* A bad recovery file: a located message naming it. */
    test_write(WORK "/bad.recovery", "{\"facegraph\": 1, \"nodes\": {\n  \"x\": ]}}\n");
    fg_diags_clear(&d);
    CHECK(fe_recovery_restore(doc, WORK "/bad.recovery", &d) == -1);
    char *msg = test_diags_text(&d);
    CHECK(strstr(msg, WORK "/bad.recovery:2:"));
    free(msg);
    fe_recovery_free(rec);
    fg_diags_free(&d);
    fe_doc_free(doc);
}

static void untitled(fg_registry *r) {
    char *p = fe_recovery_path(NULL);
    const char *xdg = getenv("XDG_STATE_HOME");
    char *want = fg_strfmt("%s/facegraph/untitled.recovery", xdg ? xdg : "?");
    CHECK_STR(p, want);
    unlink(p);
    fe_doc *doc = fe_doc_new(r);
    char id[FE_ID_MAX];
    CHECK(fe_doc_add_node(doc, "fg.tts.espeak/1", 0, 0, id) == 0);
    fg_diags d = {0};
    CHECK(fe_recovery_write(doc, &d) == 0);
    char *found = fe_recovery_find(NULL);
    CHECK_STR(found, p);
    /* Saving the untitled doc under a name removes the untitled file. */
    CHECK(fe_doc_save(doc, WORK "/named.json", &d) == 0);
    CHECK(!exists(p));
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    free(found);
    free(p);
    free(want);
    fe_doc_free(doc);

    /* Unset: ~/.local/state/facegraph. */
    char *saved = xdg ? fg_strdup(xdg) : NULL;
    unsetenv("XDG_STATE_HOME");
    const char *home = getenv("HOME");
    p = fe_recovery_path(NULL);
    want = fg_strfmt("%s/.local/state/facegraph/untitled.recovery", home ? home : "");
    CHECK_STR(p, want);
    free(p);
    free(want);
    if (saved) setenv("XDG_STATE_HOME", saved, 1);
    free(saved);
}

/* The child: opens the graph, makes an edit every 50 ms (the text param
 * counts up), ticks the autosave with a 0.5 s interval and tells the parent
 * each edit it made.  It never saves and never returns. */
static void child_edits(const char *path, int fd) {
    fg_registry *r = test_registry();
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, path, &d);
    fe_recovery *rec = fe_recovery_new(0.5);
    if (!doc || !rec) _exit(3);
    for (unsigned i = 1;; i++) {
        char text[32];
        snprintf(text, sizeof text, "edit %u", i);
        fe_doc_set_param(doc, "speech", "text", cJSON_CreateString(text));
        fe_recovery_tick(rec, doc, now_s(), &d);
        if (write(fd, &i, sizeof i) != (ssize_t)sizeof i) _exit(4);
        struct timespec pause = {0, 50 * 1000 * 1000};
        nanosleep(&pause, NULL);
    }
}

static void killed_mid_edit(fg_registry *r) {
    test_write(WORK "/killed.json", small);
    unlink(WORK "/killed.json.recovery");
    int fds[2];
    CHECK(pipe(fds) == 0);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        child_edits(WORK "/killed.json", fds[1]);
    }
    close(fds[1]);
    unsigned last = 0, got;
    double start = now_s();
    while (now_s() - start < 2.2 && read(fds[0], &got, sizeof got) == (ssize_t)sizeof got) last = got;
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    close(fds[0]);
    CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    CHECK(last >= 10);

    char *found = fe_recovery_find(WORK "/killed.json");
    CHECK(found != NULL);
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(r, WORK "/killed.json", &d);
    CHECK(doc && found && fe_recovery_restore(doc, found, &d) == 0);
    fg_diags_print(&d, stderr);
    if (doc) {
        const char *text =
            cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, "speech"), "text"));
        unsigned restored = 0;
        CHECK(text && sscanf(text, "edit %u", &restored) == 1);
        fprintf(stderr, "child made %u edits, the recovery file has %u\n", last, restored);
        /* Lost: at most the edits of one interval (0.5 s = 10 edits) and
         * the one in flight. */
        CHECK(restored <= last + 1 && restored + 12 >= last);
        CHECK(fe_doc_modified(doc));
    }
    /* The folder holds no temporary file of the atomic writes. */
    int count = 0;
    FILE *ls = popen("ls -a " WORK " | grep -c 'tmp-' || true", "r");
    if (ls && fscanf(ls, "%d", &count) != 1) count = -1;
    if (ls) pclose(ls);
    CHECK(count == 0);
    free(found);
    fg_diags_free(&d);
    fe_doc_free(doc);
}

int main(void) {
    mkdir(WORK, 0755);
    fg_registry *r = test_registry();
    write_find_restore(r);
    untitled(r);
    killed_mid_edit(r);
    fg_registry_free(r);
    TEST_DONE();
}
