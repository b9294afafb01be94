/* fg_espeak_server — a small process that forks each espeak-ng child.
 *
 * A synthesis child forked from a large, long-lived process (a batch
 * worker, the editor) write-protects all of that process's memory: the
 * process then takes a copy-on-write fault for every page it writes next,
 * at every call.  So once the library is loaded, the process forks a
 * server at its first call, while it is still small, and the server forks
 * the children: the caller sends a request (the text and voice, and its
 * result pipes by SCM_RIGHTS, so that the child writes straight to the
 * caller) and gets back the pid of a child that is its own (CLONE_PARENT):
 * it kills it at its deadline and reaps it as a child it forked itself,
 * and its CPU time counts as the caller's children's.
 *
 * Voice and line servers (see fg_espeak_server_fns): children of the
 * process too, started by the server for the first voices asked for.
 *
 * Lifetime: the server exits when its socket closes (its process died,
 * however, or the library was unloaded; a process exiting also reaps
 * it); children die with their process (PR_SET_PDEATHSIG, and EPIPE on
 * their pipes).  A process forked from the one that started a server
 * starts its own: the socket is dropped in the fork (pthread_atfork), and
 * is checked to be this process's (pid) anyway.  Without a server (it
 * could not start, or died between a request and its child) the caller
 * forks the child itself, as a process that has not loaded the library
 * does. */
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
    uint8_t has_text;    /* 0: only check the voice */
    uint8_t has_audio;   /* the samples have a pipe of their own */
    uint8_t voice_ready; /* set by the server: the voice is selected already */
    uint8_t pad_;
    char voice[64], file_id[64];
    uint32_t text_len;
    char text[FG_SPEECH_MAX_TEXT + 1];
} fg_espeak_request;

/* What a child runs: write the answer to fd (and the samples to audio_fd,
 * -1 if none), then _exit.  Only fd and audio_fd are open from 3 up. */
typedef void (*fg_espeak_body_fn)(int fd, int audio_fd, const fg_espeak_request *q);
/* What every child would do first, done once in the server before its
 * first child (espeak-ng's initialisation): each child then starts from
 * the memory it would have made itself. */
typedef void (*fg_espeak_prepare_fn)(void);
/* Select q's voice in this process as a child would: 0, or -1 when it
 * cannot (the child then tries, and says why). */
typedef int (*fg_espeak_select_fn)(const fg_espeak_request *q);
/* What body does, in a line server: the same answer, but it returns
 * (the descriptors are closed after it, and the memory rewound). */
typedef void (*fg_espeak_serve_fn)(int fd, int audio_fd, const fg_espeak_request *q);

/* The callbacks of a server. */
typedef struct fg_espeak_server_fns {
    fg_espeak_body_fn body;       /* in each child                         */
    fg_espeak_prepare_fn prepare; /* once, before the first child (or NULL) */
    /* NULL, or: the server keeps a voice server for each of the first
     * FG_ESPEAK_VOICE_SERVERS voices asked for, forked from it once it is
     * prepared, which selects that voice and then forks the children
     * asking for it (q->voice_ready set): a child starts from the memory
     * it would make itself (the same samples, byte for byte) without
     * loading its voice and dictionary again. */
    fg_espeak_select_fn select;
    /* NULL, or: a voice server also starts a line server, forked from it
     * once its voice is selected, which marks its memory (fg_rewind.h) and
     * answers one request after another itself, rewinding its memory to
     * the mark after each: every line starts from the memory a child
     * forked for it would have (the same samples, byte for byte), without
     * a fork and a fresh address space per line.  A request that finds the
     * line server busy waits FG_ESPEAK_LINE_SERVER_WAIT_MS for it (it is
     * most often writing its last answer), or FG_ESPEAK_LINE_SERVER_START_WAIT_MS
     * for one it started (marking takes a few ms), then gets a child; a
     * line server that cannot rewind, or is killed, exits, and its voice
     * server starts another, up to FG_ESPEAK_LINE_SERVER_STARTS.
     * FG_ESPEAK_LINE_SERVER=0 turns them off. */
    fg_espeak_serve_fn serve;
} fg_espeak_server_fns;

#define FG_ESPEAK_VOICE_SERVERS 4
#define FG_ESPEAK_LINE_SERVER_STARTS 2
#define FG_ESPEAK_LINE_SERVER_WAIT_MS 2
#define FG_ESPEAK_LINE_SERVER_START_WAIT_MS 25

/* Have this process's server (started on first use) start request q (its
 * magic is set here), the child writing to fd and audio_fd (-1: no
 * samples pipe); the descriptors stay the caller's to close.  The pid of
 * the child, a child of this process to reap (*server: the server that
 * started it); -1 when there is no server here: the caller forks the
 * child itself.  *served 1: the pid is a line server's, which answers
 * and lives on: not to reap, but to kill (and then reap) if its answer
 * does not come in time or breaks off. */
pid_t fg_espeak_server_call(const fg_espeak_server_fns *fns, fg_espeak_request *q, int fd, int audio_fd, pid_t *server,
                            int *served);

/* Stop this process's server if it is still `server` (the next call
 * starts another): one of its children overran, and a server that went
 * bad (a lock another thread held when it was forked, say) would spoil
 * every later child. */
void fg_espeak_server_drop(pid_t server);

/* In a fresh child: close every descriptor from 3 up except a and b
 * (b may be -1). */
void fg_espeak_close_others(int a, int b);

/* For tests: this process's server (0: none running) and whether calls
 * may use one (on by default, off with FG_ESPEAK_SERVER=0; off: every
 * call forks from this process). */
pid_t fg_espeak_server_pid(void);
/* For tests: how many voice servers it has named (each a child of this
 * process), their pids in pids[0 .. max); and the same for line servers. */
int fg_espeak_server_voices(pid_t *pids, int max);
int fg_espeak_server_line_servers(pid_t *pids, int max);
void fg_espeak_server_enable(int on);

/* For tests (fg_espeak.c): the pid of a job's child (-1: none). */
pid_t fg_espeak_job_pid(const fg_espeak_job *job);

#endif
