/* fg_espeak_child — one synthesis as a program of its own.
 *
 * A synthesis started ahead in a process that has not loaded libespeak-ng
 * (fg_espeak_begin in a fresh `facegraph run`) runs in this program,
 * started with posix_spawn, instead of in a fork of the process: a fork
 * write-protects every page the process has written, and the process then
 * takes a fault, and a copy while the child lives, for each such page it
 * writes next (the head read from the node cache while espeak-ng speaks
 * took ~350 faults and 4-6 ms instead of 1 fault and 0.2 ms).  The program
 * sits beside the file holding this code (the speech plugin, in the plugin
 * folder); FG_ESPEAK_CHILD names another, or "fork" forks as before, which
 * is also what happens where the program is missing.
 *
 * usage (for fg_espeak.c only): fg_espeak_child RATE PITCH VOICE FILE_ID TEXT
 * with the reply pipe on descriptor 3 and the samples pipe on 4.
 *
 * Started ahead: `facegraph run` of a graph that names an espeak-ng node
 * starts `fg_espeak_child --ready` before it loads the plugins, with the
 * pipes on 3 and 4 and a socket on 5, so that loading and initialising the
 * library (about 7 ms with the program's own start) is done while the
 * plugins and the graph are read and checked.  The program then reads the one request from the socket.  The
 * runner names the child to the speech plugin in FG_ESPEAK_READY_ENV:
 * "RUNNER_PID CHILD_PID SOCKET REPLY SAMPLES PROGRAM" (the runner's
 * descriptors); the plugin takes it for its first synthesis if PROGRAM is
 * the one it would start, and unsets the variable.  A child still named
 * when the run ends was not needed, and the runner stops it. */
#ifndef FG_ESPEAK_CHILD_H
#define FG_ESPEAK_CHILD_H

#define FG_ESPEAK_CHILD_PROGRAM "fg_espeak_child"
#define FG_ESPEAK_CHILD_REPLY_FD 3
#define FG_ESPEAK_CHILD_AUDIO_FD 4
#define FG_ESPEAK_CHILD_REQUEST_FD 5
#define FG_ESPEAK_CHILD_READY_ARG "--ready"
#define FG_ESPEAK_READY_ENV "FG_ESPEAK_READY"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* What FG_ESPEAK_CHILD says, the same for the runner that starts a child
 * ahead and the plugin that takes it: -2 not set (the program beside the
 * plugins); -1 fork ("" or "fork"), or the program it names cannot run;
 * 0 that program, its path in path[n]. */
static inline int fg_espeak_child_from_env(char *path, size_t n) {
    const char *env = getenv("FG_ESPEAK_CHILD");
    if (!env) return -2;
    if (!*env || strcmp(env, "fork") == 0) return -1;
    snprintf(path, n, "%s", env);
    return access(path, X_OK) == 0 ? 0 : -1;
}

/* fd moved above descriptor `top` (close-on-exec), so that it survives
 * the dup2 of the program's descriptors onto 3..top. */
static inline int fg_espeak_child_fd_above(int fd, int top) {
    if (fd < 0 || fd > top) return fd;
    int moved = fcntl(fd, F_DUPFD_CLOEXEC, top + 1);
    close(fd);
    return moved;
}

/* The synthesis of one line, its reply on fd and samples on audio_fd, as a
 * forked child runs it; exits the process. */
_Noreturn void fg_espeak_child_main(int fd, int audio_fd, const char *text, const char *voice, const char *file_id,
                                    int rate, int pitch);

/* The same for a child started ahead: the library first, then the request
 * from request_fd (none: exit). */
_Noreturn void fg_espeak_child_ready_main(int fd, int audio_fd, int request_fd);

#endif
