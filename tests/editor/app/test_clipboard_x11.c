/* Scripted, under Xvfb (started here): copy in one editor process,
 * paste in another — the graph JSON goes through the X clipboard as
 * between two editor windows. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fe_doc.h"
#include "fe_selection.h"
#include "fe_test_driver.h"

static void sleep_ms(long ms) { nanosleep(&(struct timespec){ms / 1000, (ms % 1000) * 1000000L}, NULL); }

/* Copies the "lips" node and keeps serving the clipboard until killed. */
static void copier(const char *graph, int ready_fd) {
    fe_app *app = fe_test_open(graph, 1280, 720, 0, NULL);
    fe_test_click(app, fe_test_node_title(app, "lips"), SDL_BUTTON_LEFT, KMOD_NONE);
    fe_test_key(app, SDLK_c, KMOD_CTRL);
    if (write(ready_fd, "c", 1) != 1) _exit(3);
    for (;;) {
        fe_app_frame(app);
        sleep_ms(5);
    }
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s DEMO_GRAPH WORK_DIR PLUGIN_DIR\n", argv[0]);
        return 2;
    }
    /* Xvfb picks a free display and writes its number on a pipe. */
    int xfd[2];
    if (pipe(xfd) != 0) return 1;
    pid_t xvfb = fork();
    if (xvfb == 0) {
        close(xfd[0]);
        char fd[16];
        snprintf(fd, sizeof fd, "%d", xfd[1]);
        execlp("Xvfb", "Xvfb", "-displayfd", fd, "-screen", "0", "1600x900x24", "-nolisten", "tcp", (char *)NULL);
        _exit(127);
    }
    close(xfd[1]);
    char number[16] = "", display[20];
    ssize_t got = read(xfd[0], number, sizeof number - 1);
    if (got <= 0) {
        fprintf(stderr, "Xvfb did not start\n");
        return 1;
    }
    number[strcspn(number, "\n")] = 0;
    snprintf(display, sizeof display, ":%s", number);
    setenv("DISPLAY", display, 1);
    setenv("SDL_VIDEODRIVER", "x11", 1);
    fe_test_env(argv[2], argv[3]);
    char *demo = fe_test_copy_graph(argv[1], argv[2]);
    int fds[2];
    if (pipe(fds) != 0) return 1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        copier(demo, fds[1]);
    }
    close(fds[1]);
    char byte;
    CHECK(read(fds[0], &byte, 1) == 1);

    fe_app *app = fe_test_open(NULL, 1280, 720, 0, NULL);
    fe_test_move(app, (fe_vec2){400, 300});
    fe_test_key(app, SDLK_v, KMOD_CTRL);
    fprintf(stderr, "pasted: %s (%zu nodes)\n", app->status, fe_doc_node_count(app->doc));
    CHECK(fe_doc_node_count(app->doc) == 1 && fe_doc_has_node(app->doc, "lips"));
    const char *type = fe_doc_node_type_id(app->doc, "lips");
    CHECK(type && !strcmp(type, "fg.viseme.spline/1"));
    fe_app_free(app);
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    kill(xvfb, SIGTERM);
    waitpid(xvfb, NULL, 0);
    free(demo);
    TEST_DONE();
}
