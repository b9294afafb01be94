/* fg_espeak_server — a small process that forks each espeak-ng child.
 *
 * A synthesis child forked from a large, long-lived process (a batch
 * worker, the editor) write-protects all of that process's memory: the
 * process then takes a copy-on-write fault for every page it writes next,
 * at every call.  So once the library is loaded, the process forks a
 * server while it is still small, and the server forks the children: the
 * caller only sends a request (the text and voice, and its result pipes
 * by SCM_RIGHTS, so that the child writes straight to the caller) and
 * hears back the child's wait status.
 *
 * Lifetime: the server exits when the socket to its process closes (that
 * process died, however), killing its children first; the children die
 * with the server (PR_SET_PDEATHSIG).  A process forked from the one that
 * started a server starts its own: the socket is dropped in the fork
 * (pthread_atfork) and is checked to be this process's (pid) anyway.
 * When there is no server (it could not start, or it died and could not
 * be restarted) fg_espeak_server_call says so and the caller forks the
 * child itself, as it does for a process that has not loaded the library. */
#ifndef FG_ESPEAK_SERVER_H
#define FG_ESPEAK_SERVER_H
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "fg_speech.h"

/* One call's arguments, as the server receives them. */
typedef struct fg_espeak_request {
    uint32_t magic;
    int32_t rate, pitch;
    uint8_t has_text;  /* 0: only check the voice */
    uint8_t has_audio; /* the samples have a pipe of their own */
    uint8_t pad_[2];
    char voice[64], file_id[64];
    uint32_t text_len;
    char text[FG_SPEECH_MAX_TEXT + 1];
} fg_espeak_request;

/* What a child runs: write the answer to fd (and the samples to audio_fd,
 * -1 if none), then _exit.  Only fd and audio_fd are open from 3 up. */
typedef void (*fg_espeak_body_fn)(int fd, int audio_fd, const fg_espeak_request *q);

/* A child the server runs for one call. */
typedef struct fg_espeak_remote {
    int ctl;   /* the server's word about the child; -1: none */
    pid_t pid; /* the child's pid once the server has said it, else 0 */
} fg_espeak_remote;

/* Have this process's server (started on first use, running body in its
 * children) run request q (its magic set here), the child writing to fd and audio_fd (-1: no
 * samples pipe); the descriptors stay the caller's to close.  0: the
 * server took it (*r is live until fg_espeak_remote_end); -1: no server
 * here, the caller forks the child itself. */
int fg_espeak_server_call(fg_espeak_body_fn body, fg_espeak_request *q, int fd, int audio_fd, fg_espeak_remote *r);

/* Kill the child first if stop, and wait until the server has reaped it.
 * 0 with *status its wait status; -1 with a one-line message in err when
 * the server could not start it, went away or did not answer.  Ends r. */
int fg_espeak_remote_end(fg_espeak_remote *r, int stop, int *status, char *err, size_t errlen);

/* The child's pid, waiting up to 5 s for the server's word; -1 if it
 * has none (the child could not start). */
pid_t fg_espeak_remote_pid(fg_espeak_remote *r);

/* In a fresh child: close every descriptor from 3 up except a and b
 * (b may be -1). */
void fg_espeak_close_others(int a, int b);

/* For tests: this process's server (0: none started) and whether calls
 * may use one (on by default; off: every call forks from this process). */
pid_t fg_espeak_server_pid(void);
void fg_espeak_server_enable(int on);

/* For tests (fg_espeak.c): the pid of a job's child (-1: none). */
pid_t fg_espeak_job_pid(fg_espeak_job *job);

#endif
