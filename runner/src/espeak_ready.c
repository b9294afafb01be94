#define _GNU_SOURCE /* pipe2, F_SETPIPE_SZ, memmem, posix_spawn_file_actions_addclosefrom_np */
#include "fg_espeak_ready.h"

#include "fg_espeak_child.h"
#include "fg_registry.h"

#include <fcntl.h>
#include <errno.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

/* A graph this large is not read twice just to look. */
#define GRAPH_PEEK_MAX (4 << 20)

static struct {
    pid_t pid;
    int request, reply, samples; /* this process's ends */
} ready = {-1, -1, -1, -1};

/* Whether the file names an espeak-ng node type.  A mention elsewhere (in
 * a text) only starts a program that is stopped again. */
static int names_espeak(const char *path) {
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return 0;
    struct stat st;
    char *text = NULL;
    ssize_t n = -1;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size < GRAPH_PEEK_MAX &&
        (text = malloc((size_t)st.st_size + 1)))
        n = read(fd, text, (size_t)st.st_size);
    close(fd);
    static const char type[] = "fg.tts.espeak/";
    int found = n > 0 && memmem(text, (size_t)n, type, sizeof type - 1) != NULL;
    free(text);
    return found;
}

/* The program the speech plugin would start (beside it, in the first
 * plugin folder that has it): 0, or -1 (none, or forking asked for). */
static int program_path(char *path, size_t size) {
    const int set = fg_espeak_child_from_env(path, size);
    if (set != -2) return set;
    size_t count;
    char **dirs = fg_registry_search_dirs(&count);
    int rc = -1;
    for (size_t i = 0; dirs && i < count && rc != 0; i++) {
        int k = snprintf(path, size, "%s/%s", dirs[i], FG_ESPEAK_CHILD_PROGRAM);
        rc = k > 0 && (size_t)k < size ? access(path, X_OK) : -1;
    }
    fg_registry_search_dirs_free(dirs, count);
    return rc;
}

static void close_all(int *fds, int n) {
    for (int i = 0; i < n; i++)
        if (fds[i] >= 0) close(fds[i]);
}

void fg_espeak_ready_start(const char *graph_path) {
    char prog[4096];
    if (ready.pid > 0) return;
    unsetenv(FG_ESPEAK_READY_ENV); /* only this process's own child is named in it */
    if (!names_espeak(graph_path) || program_path(prog, sizeof prog) != 0) return;
    /* Ours, then the program's: request socket, reply pipe, samples pipe. */
    int sv[2] = {-1, -1}, rp[2] = {-1, -1}, sp[2] = {-1, -1};
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0 || pipe2(rp, O_CLOEXEC) != 0 ||
        pipe2(sp, O_CLOEXEC) != 0) {
        int all[] = {sv[0], sv[1], rp[0], rp[1], sp[0], sp[1]};
        close_all(all, 6);
        return;
    }
    (void)fcntl(sp[1], F_SETPIPE_SZ, 1 << 20); /* most lines' samples, without waiting for the reader */
    int theirs[3] = {fg_espeak_child_fd_above(rp[1], FG_ESPEAK_CHILD_REQUEST_FD),
                     fg_espeak_child_fd_above(sp[1], FG_ESPEAK_CHILD_REQUEST_FD),
                     fg_espeak_child_fd_above(sv[1], FG_ESPEAK_CHILD_REQUEST_FD)};
    posix_spawn_file_actions_t fa;
    pid_t pid = -1;
    int rc = theirs[0] < 0 || theirs[1] < 0 || theirs[2] < 0 ? -1 : posix_spawn_file_actions_init(&fa);
    if (rc == 0) {
        rc = posix_spawn_file_actions_adddup2(&fa, theirs[0], FG_ESPEAK_CHILD_REPLY_FD);
        if (!rc) rc = posix_spawn_file_actions_adddup2(&fa, theirs[1], FG_ESPEAK_CHILD_AUDIO_FD);
        if (!rc) rc = posix_spawn_file_actions_adddup2(&fa, theirs[2], FG_ESPEAK_CHILD_REQUEST_FD);
        if (!rc) rc = posix_spawn_file_actions_addclosefrom_np(&fa, FG_ESPEAK_CHILD_REQUEST_FD + 1);
        char *argv[] = {prog, FG_ESPEAK_CHILD_READY_ARG, NULL};
        if (!rc) rc = posix_spawn(&pid, prog, &fa, NULL, argv, environ);
        posix_spawn_file_actions_destroy(&fa);
    }
    close_all(theirs, 3);
    char name[4200];
    int k = rc == 0
                ? snprintf(name, sizeof name, "%ld %d %d %d %d %s", (long)getpid(), (int)pid, sv[0], rp[0], sp[0], prog)
                : -1;
    if (k > 0 && (size_t)k < sizeof name && setenv(FG_ESPEAK_READY_ENV, name, 1) == 0) {
        ready.pid = pid, ready.request = sv[0], ready.reply = rp[0], ready.samples = sp[0];
        return;
    }
    int ours[] = {sv[0], rp[0], sp[0]};
    close_all(ours, 3);
    if (pid > 0) {
        kill(pid, SIGKILL);
        while (waitpid(pid, NULL, 0) < 0 && errno == EINTR) {}
    }
}

void fg_espeak_ready_stop(void) {
    if (ready.pid <= 0) return;
    if (getenv(FG_ESPEAK_READY_ENV)) { /* not taken: still ours */
        unsetenv(FG_ESPEAK_READY_ENV);
        kill(ready.pid, SIGKILL);
        int fds[] = {ready.request, ready.reply, ready.samples};
        close_all(fds, 3);
        while (waitpid(ready.pid, NULL, 0) < 0 && errno == EINTR) {}
    }
    ready.pid = -1;
}
