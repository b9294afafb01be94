/* Scripted: a crash.  A child process edits a graph in the editor for a
 * while (autosave writes every few seconds while modified) and is killed
 * with SIGKILL.  The next start offers the recovery file; restoring it
 * brings back all but the last few seconds of edits, and saving removes
 * it. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fe_doc.h"
#include "fe_files.h"
#include "fe_recovery.h"
#include "fe_test_driver.h"

static void frames_for(fe_app *app, double seconds) {
    Uint64 end = SDL_GetTicks64() + (Uint64)(seconds * 1000);
    while (SDL_GetTicks64() < end) {
        fe_app_frame(app);
        SDL_Delay(20);
    }
}

/* The child: two edits a few seconds apart, tell the parent, a last
 * edit, then keep running until killed. */
static void child(const char *graph, int ready_fd) {
    fe_app *app = fe_test_open(graph, 1280, 720, 0, NULL);
    char *a = fe_test_add_node(app, (fe_vec2){200, 450}, "fg.life.blink/1");
    frames_for(app, FE_RECOVERY_INTERVAL + 1);
    char *b = fe_test_add_node(app, (fe_vec2){500, 450}, "fg.life.gaze/1");
    frames_for(app, FE_RECOVERY_INTERVAL + 1);
    if (write(ready_fd, "r", 1) != 1) _exit(3);
    char *c = fe_test_add_node(app, (fe_vec2){800, 450}, "fg.life.head/1");
    (void)a, (void)b, (void)c;
    for (;;) fe_app_frame(app);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s WORK_DIR PLUGIN_DIR\n", argv[0]);
        return 2;
    }
    char graph[4096];
    fe_test_env(argv[1], argv[2]);
    snprintf(graph, sizeof graph, "%s/crash.json", argv[1]);
    fe_test_write_graph(graph, "{\"facegraph\": 1, \"nodes\": {\n"
                               " \"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": {\"text\": \"Hi\"}},\n"
                               " \"head\": {\"type\": \"fg.head.default/1\"}\n}}\n");
    char *original = fe_test_read_file(graph);
    int fds[2];
    if (pipe(fds) != 0) return 1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        child(graph, fds[1]);
    }
    close(fds[1]);
    char byte;
    CHECK(read(fds[0], &byte, 1) == 1);
    nanosleep(&(struct timespec){0, 300 * 1000 * 1000}, NULL); /* the child makes its last edit */
    kill(pid, SIGKILL);
    int status;
    waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    char *recovery = fe_recovery_find(graph);
    CHECK(recovery != NULL);
    char *kept = fe_test_read_file(graph);
    CHECK(kept && !strcmp(kept, original)); /* the graph file itself untouched */

    /* Restart: the editor offers the recovery file; Enter restores it. */
    fe_app *app = fe_test_open(graph, 1280, 720, 0, NULL);
    CHECK(fe_files_modal_open(app));
    fe_test_key(app, SDLK_RETURN, KMOD_NONE);
    CHECK(!fe_files_modal_open(app));
    fprintf(stderr, "restored: %s (%zu nodes)\n", app->status, fe_doc_node_count(app->doc));
    CHECK(fe_doc_has_node(app->doc, "blink") && fe_doc_has_node(app->doc, "gaze"));
    CHECK(fe_doc_has_node(app->doc, "speech") && fe_doc_has_node(app->doc, "head"));
    CHECK(fe_doc_modified(app->doc));
    /* Saving writes the restored graph and removes the recovery file. */
    fe_test_key(app, SDLK_s, KMOD_CTRL);
    CHECK(!fe_doc_modified(app->doc));
    struct stat st;
    CHECK(recovery && stat(recovery, &st) != 0);
    fe_app_free(app);
    app = fe_test_open(graph, 1280, 720, 0, NULL);
    CHECK(!fe_files_modal_open(app) && fe_doc_has_node(app->doc, "gaze"));
    fe_app_free(app);
    free(recovery);
    free(original);
    free(kept);
    TEST_DONE();
}
