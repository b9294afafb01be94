/* fg_espeak_server — the fork server for espeak-ng children (see
 * fg_espeak_server.h).
 *
 * Protocol.  The process and its server share a SOCK_SEQPACKET
 * socketpair.  A call is one message: the request (its text cut to its
 * length) with, by SCM_RIGHTS, the write ends of the call's pipes and one
 * end of a socketpair of its own (ctl).  The server clones the child as
 * a sibling (CLONE_PARENT: a child of the process) and closes its copies
 * of the descriptors, so that the caller sees EOF when the child dies;
 * the child says its pid on ctl before it closes it, or the server says
 * why it could not start one.  Nothing else: the process kills and reaps
 * its children itself, as it does those it forks, and a server that dies
 * takes no call with it.
 *
 * Voice servers.  With a select callback the server hands a request on to
 * the voice server of its voice (its message and descriptors as they
 * came), cloning one for each of the first FG_ESPEAK_VOICE_SERVERS voices;
 * a voice server selects its voice, says so on its socket, and then forks
 * the children of its voice.  It is a sibling too, so its children are
 * the process's; the server says its pid on the ctl of the call that
 * started it, and the process reaps it with the server.  One that failed
 * or died leaves its voice to children of the server itself, which
 * select it.
 *
 * Why fork the server from the process rather than start a helper
 * program: there is no program to install and find beside every binary
 * that links this library (the runner, the editor, tests, benchmarks),
 * and the server has the library and its state exactly as a child forked
 * from the process would, so outputs are the same by construction.  It
 * is forked at the first call after the library is loaded, before a
 * long-lived process has grown much; its pages stay shared with the
 * process until the process writes them (each then costs one page): in
 * a batch worker 1.8 MB resident, 0.8 MB proportional set.  Each plugin
 * file that links this library has its own copy of it, and so its own
 * server. */
#define _GNU_SOURCE /* close_range, MSG_CMSG_CLOEXEC, gettid, CLONE_PARENT */
#include "fg_espeak_server.h"

#include "fg_clock.h"
#include "fg_rewind.h"

#include <errno.h>
#include <malloc.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#define REQUEST_MAGIC 0x71537346u
/* How long a caller waits for its child's pid. */
#define ANSWER_S 10.0

/* Words on a call's ctl: the pid of the child or line server that
 * answers it, or why there is none; and before them the pid of a voice or
 * line server the call started, a child of the process too (it reaps it
 * with the server).  On a voice server's socket, once: whether it
 * selected its voice; on a line server's, each time it is free. */
enum {
    WORD_STARTED = 1,
    WORD_NOFORK,
    WORD_VOICE_SERVER,
    WORD_VOICE_READY,
    WORD_VOICE_FAILED,
    WORD_LINE_SERVER, /* on a call's ctl: a line server started (its pid) */
    WORD_SERVED,      /* on a call's ctl: a line server answers it (its pid) */
    WORD_LINE_READY,  /* on a line server's socket: free for a request */
};

typedef struct word {
    int32_t kind, value;
} word;

void fg_espeak_close_others(int a, int b) {
    int lo = a < b ? a : b, hi = a < b ? b : a;
    if (lo < 0) lo = hi, hi = -1;
    unsigned from = 3;
    if (lo >= 3) {
        if ((unsigned)lo > from) (void)close_range(from, (unsigned)lo - 1, 0);
        from = (unsigned)lo + 1;
    }
    if (hi >= 3) {
        if ((unsigned)hi > from) (void)close_range(from, (unsigned)hi - 1, 0);
        from = (unsigned)hi + 1;
    }
    (void)close_range(from, ~0U, 0);
}

static void say(int ctl, int kind, int value) {
    word w = {kind, value};
    (void)send(ctl, &w, sizeof w, MSG_NOSIGNAL | MSG_DONTWAIT);
}

/* ------------------------------------------------------------------ */
/* The server                                                          */

static fg_espeak_request req; /* the request being started */

/* Receive one request: 1 with its descriptors (afd -1 without audio),
 * 0 for a malformed one (dropped), -1 when the process has gone. */
static int receive(int sock, int *fd, int *afd, int *ctl) {
    struct iovec iov = {&req, sizeof req};
    union {
        struct cmsghdr h;
        char buf[CMSG_SPACE(3 * sizeof(int))];
    } cm;
    struct msghdr mh = {.msg_iov = &iov, .msg_iovlen = 1, .msg_control = cm.buf, .msg_controllen = sizeof cm.buf};
    ssize_t n = recvmsg(sock, &mh, MSG_CMSG_CLOEXEC);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return 0;
    if (n <= 0) return -1;
    int fds[3], nfd = 0;
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&mh); c; c = CMSG_NXTHDR(&mh, c)) {
        if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_RIGHTS) continue;
        size_t k = (c->cmsg_len - CMSG_LEN(0)) / sizeof(int);
        for (size_t i = 0; i < k; i++) {
            int x;
            memcpy(&x, CMSG_DATA(c) + i * sizeof(int), sizeof x);
            if (nfd < 3) fds[nfd++] = x;
            else close(x);
        }
    }
    size_t head = offsetof(fg_espeak_request, text);
    int ok = !(mh.msg_flags & (MSG_CTRUNC | MSG_TRUNC)) && (size_t)n > head && req.magic == REQUEST_MAGIC &&
             req.text_len <= FG_SPEECH_MAX_TEXT && (size_t)n >= head + req.text_len + 1 &&
             nfd == (req.has_audio ? 3 : 2);
    if (!ok) {
        for (int i = 0; i < nfd; i++) close(fds[i]);
        return 0;
    }
    req.text[req.text_len] = 0;
    req.voice[sizeof req.voice - 1] = 0;
    req.file_id[sizeof req.file_id - 1] = 0;
    *fd = fds[0];
    *afd = req.has_audio ? fds[1] : -1;
    *ctl = fds[nfd - 1];
    return 1;
}

/* In the child: die with the process (pdeath: the thread that started the
 * server is the main thread, which lives as long as the process), say
 * the pid, keep only the call's pipes and answer. */
static void run_child(fg_espeak_body_fn body, pid_t host, int pdeath, int fd, int afd, int ctl) {
    if (pdeath) prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != host) _exit(1); /* the process died before prctl */
    signal(SIGPIPE, SIG_DFL);        /* a caller gone: die in write */
    say(ctl, WORD_STARTED, (int)getpid());
    fg_espeak_close_others(fd, afd);
    body(fd, afd, &req);
    _exit(1);
}

/* CLONE_PARENT, which fork() cannot ask for, makes the new process the
 * host's own.  A raw clone runs no pthread_atfork handlers: none is
 * needed here.  The only other thread, the one espeak-ng's initialisation
 * starts for its (unused) queue, waits on a condition and holds no lock;
 * the new process has only the calling thread. */
static pid_t clone_sibling(void) {
    return (pid_t)syscall(SYS_clone, (unsigned long)(CLONE_PARENT | SIGCHLD), NULL, NULL, NULL, NULL);
}

static void close_call(int fd, int afd, int ctl) {
    close(fd);
    close(ctl);
    if (afd >= 0) close(afd);
}

/* Fork the child for the request received (req), from this server. */
static void start_child(fg_espeak_body_fn body, pid_t host, int pdeath, int fd, int afd, int ctl) {
    pid_t pid = clone_sibling();
    if (pid == 0) run_child(body, host, pdeath, fd, afd, ctl);
    if (pid < 0) say(ctl, WORD_NOFORK, errno);
    close_call(fd, afd, ctl);
}

/* Signals as a plain process has them: the host's handlers would run
 * here on its copies of its state.  Ctrl-C is the host's to handle. */
static void plain_signals(void) {
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, NULL);
    signal(SIGINT, SIG_IGN);
    signal(SIGPIPE, SIG_IGN);
    signal(SIGTERM, SIG_DFL);
    signal(SIGHUP, SIG_DFL);
}

/* ---- voice servers --------------------------------------------------- */

typedef struct voice_server {
    char voice[64], file_id[64];
    pid_t pid;
    int sock; /* -1: its voice could not be selected; children select it */
} voice_server;

static voice_server voices[FG_ESPEAK_VOICE_SERVERS];
static int voice_count;

/* Send the request received (req) and its descriptors on sock.  0 sent. */
static int send_with_fds(int sock, const fg_espeak_request *q, int fd, int afd, int ctl) {
    int fds[3] = {fd, afd, ctl}, nfd = 3;
    if (afd < 0) fds[1] = ctl, nfd = 2;
    struct iovec iov = {(void *)q, offsetof(fg_espeak_request, text) + q->text_len + 1};
    union {
        struct cmsghdr h;
        char buf[CMSG_SPACE(3 * sizeof(int))];
    } cm;
    memset(&cm, 0, sizeof cm);
    struct msghdr mh = {
        .msg_iov = &iov, .msg_iovlen = 1, .msg_control = cm.buf, .msg_controllen = CMSG_SPACE(nfd * sizeof(int))};
    struct cmsghdr *c = CMSG_FIRSTHDR(&mh);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(nfd * sizeof(int));
    memcpy(CMSG_DATA(c), fds, nfd * sizeof(int));
    ssize_t n;
    while ((n = sendmsg(sock, &mh, MSG_NOSIGNAL)) < 0 && errno == EINTR) {}
    if (n >= 0 && n != (ssize_t)iov.iov_len) errno = EIO;
    return n == (ssize_t)iov.iov_len ? 0 : -1;
}

/* ---- line servers ---------------------------------------------------- */

/* A line server compares about this much memory after each line: 32 MB
 * take ~2 ms, and a child forked per line costs ~3 ms more than a line
 * answered in place.  A process that was large when it first spoke (its
 * server and voice servers have its memory) forks a child per line. */
#define LINE_SERVER_MAX_COPY ((size_t)32 << 20)

/* A line server's life: mark the memory it was forked with, then answer
 * each request its voice server hands on and rewind.  It says it is
 * ready once marked, and again as soon as an answer is written: a
 * request sent then waits only for the rewind.  It exits when it cannot
 * mark or rewind (a request waiting for it is then lost: its caller drops
 * the server and forks its own child), or at EOF.  The mark, the
 * descriptors and the loop's state are in this frame, which a rewind
 * leaves alone. */
static _Noreturn void line_main(int sock, const fg_espeak_server_fns *fns, pid_t host, int pdeath) {
    if (pdeath) prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != host) _exit(0);
    fg_espeak_close_others(sock, -1);
    /* Large blocks from the heap, not from mappings of their own: a
     * rewind undoes a moved break, not a new mapping. */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    /* A server forked from a thread other than the main one allocates
     * from that thread's arena, which grows by making memory it reserved
     * writable: a change to the mappings a rewind refuses.  Grown once
     * now, it stays writable after the free (its pages are only dropped);
     * the main arena grows by the break instead, which a rewind resets.
     * volatile: a malloc freed at once may otherwise be left out. */
    void *volatile grow = malloc(16 << 20);
    free(grow);
    /* What the heap holds free (the process's top, kept for its next
     * blocks: often whole huge pages) is no line's memory: given back, it
     * is neither copied nor compared after each line. */
    malloc_trim(0);
    fg_rewind *mark = fg_rewind_mark(LINE_SERVER_MAX_COPY);
    if (!mark) _exit(0);
    say(sock, WORD_LINE_READY, 0);
    for (;;) {
        int fd, afd, ctl, got = receive(sock, &fd, &afd, &ctl);
        if (got < 0) _exit(0);
        if (got == 0) {
            say(sock, WORD_LINE_READY, 0);
            continue;
        }
        say(ctl, WORD_SERVED, (int)getpid());
        close(ctl);
        fns->serve(fd, afd, &req);
        say(sock, WORD_LINE_READY, 0);
        close(fd);
        if (afd >= 0) close(afd);
        if (fg_rewind_back(mark) != 0) _exit(0);
    }
}

typedef struct line_server {
    int sock;   /* -1: none */
    int busy;   /* at a line, or not yet marked */
    int starts; /* line servers started */
} line_server;

/* What the line server said since the last look: ready, or gone (it
 * exited, or was killed: the process reaps it); waiting up to wait_ms
 * for it while it is busy. */
static void hear_line_server(line_server *l, int wait_ms) {
    const double until = fg_clock_mono() + wait_ms / 1000.0;
    while (l->sock >= 0) {
        word w;
        ssize_t n = recv(l->sock, &w, sizeof w, MSG_DONTWAIT);
        if (n > 0) {
            if (n == (ssize_t)sizeof w && w.kind == WORD_LINE_READY) l->busy = 0;
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
            close(l->sock);
            l->sock = -1;
            return;
        }
        struct pollfd pfd = {l->sock, POLLIN, 0};
        const double left = until - fg_clock_mono();
        if (!l->busy || left <= 0 || poll(&pfd, 1, (int)(left * 1000) + 1) <= 0) return;
    }
}

static void start_line_server(line_server *l, const fg_espeak_server_fns *fns, pid_t host, int pdeath, int ctl) {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) return;
    l->starts++;
    pid_t pid = clone_sibling();
    if (pid == 0) {
        close(sv[0]);
        line_main(sv[1], fns, host, pdeath);
    }
    close(sv[1]);
    if (pid < 0) {
        close(sv[0]);
        return;
    }
    say(ctl, WORD_LINE_SERVER, (int)pid);
    l->sock = sv[0];
    l->busy = 1; /* until it has marked its memory */
}

/* Hand the request received (req) to the line server: 1 when it took it. */
static int to_line_server(line_server *l, const fg_espeak_server_fns *fns, pid_t host, int pdeath, int fd, int afd,
                          int ctl) {
    hear_line_server(l, FG_ESPEAK_LINE_SERVER_WAIT_MS);
    if (l->sock < 0 && l->starts < FG_ESPEAK_LINE_SERVER_STARTS) {
        /* Marking takes about as long as a child forked for this line
         * would take to answer, and costs no second address space. */
        start_line_server(l, fns, host, pdeath, ctl);
        hear_line_server(l, FG_ESPEAK_LINE_SERVER_START_WAIT_MS);
    }
    if (l->sock < 0 || l->busy) return 0;
    if (send_with_fds(l->sock, &req, fd, afd, ctl) != 0) {
        close(l->sock);
        l->sock = -1;
        return 0;
    }
    l->busy = 1;
    return 1;
}

/* A voice server's life: select the voice, say so, then have its line
 * server answer every request its server hands on, with the voice ready,
 * or fork a child for it when there is none free. */
static _Noreturn void voice_main(int sock, const fg_espeak_server_fns *fns, pid_t host, int pdeath) {
    if (pdeath) prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != host) _exit(0);
    fg_espeak_close_others(sock, -1);
    const int ok = fns->select(&req) == 0;
    say(sock, ok ? WORD_VOICE_READY : WORD_VOICE_FAILED, 0);
    if (!ok) _exit(0);
    const char *off = getenv("FG_ESPEAK_LINE_SERVER");
    const int lines = FG_REWIND_AVAILABLE && fns->serve && !(off && strcmp(off, "0") == 0);
    line_server line = {-1, 0, lines ? 0 : FG_ESPEAK_LINE_SERVER_STARTS}; /* none to start: children only */
    for (;;) {
        int fd, afd, ctl, got = receive(sock, &fd, &afd, &ctl);
        if (got < 0) _exit(0);
        if (got == 0) continue;
        req.voice_ready = 1;
        if (to_line_server(&line, fns, host, pdeath, fd, afd, ctl)) close_call(fd, afd, ctl);
        else start_child(fns->body, host, pdeath, fd, afd, ctl);
    }
}

/* The voice server for req's voice: found, or started for one of the
 * first voices asked for (its pid said on the call's ctl, for the process
 * to reap it); NULL when there is none to use. */
static voice_server *voice_server_for(const fg_espeak_server_fns *fns, pid_t host, int pdeath, int ctl) {
    for (int i = 0; i < voice_count; i++)
        if (strcmp(voices[i].voice, req.voice) == 0 && strcmp(voices[i].file_id, req.file_id) == 0)
            return voices[i].sock >= 0 ? &voices[i] : NULL;
    if (voice_count == FG_ESPEAK_VOICE_SERVERS) return NULL;
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) return NULL;
    pid_t pid = clone_sibling();
    if (pid == 0) {
        close(sv[0]);
        voice_main(sv[1], fns, host, pdeath);
    }
    close(sv[1]);
    if (pid > 0) say(ctl, WORD_VOICE_SERVER, (int)pid);
    voice_server *v = &voices[voice_count++];
    snprintf(v->voice, sizeof v->voice, "%s", req.voice);
    snprintf(v->file_id, sizeof v->file_id, "%s", req.file_id);
    v->pid = pid;
    v->sock = -1;
    word w = {0, 0};
    struct pollfd pfd = {sv[0], POLLIN, 0};
    if (pid > 0 && poll(&pfd, 1, (int)(ANSWER_S * 1000)) == 1 && recv(sv[0], &w, sizeof w, 0) == (ssize_t)sizeof w &&
        w.kind == WORD_VOICE_READY)
        v->sock = sv[0];
    else close(sv[0]); /* a voice server that failed has exited (or dies at EOF) */
    return v->sock >= 0 ? v : NULL;
}

static void server_main(int sock, const fg_espeak_server_fns *fns, pid_t host, int pdeath) {
    plain_signals();
    /* Only the socket: a copy of another descriptor would keep, say, a
     * pipe the host closes open for as long as the server lives. */
    fg_espeak_close_others(sock, -1);
    if (fns->prepare) fns->prepare();
    for (;;) {
        int fd, afd, ctl, got = receive(sock, &fd, &afd, &ctl);
        if (got < 0) _exit(0);
        if (got == 0) continue;
        voice_server *v = fns->select ? voice_server_for(fns, host, pdeath, ctl) : NULL;
        if (v && send_with_fds(v->sock, &req, fd, afd, ctl) == 0) {
            close_call(fd, afd, ctl);
            continue;
        }
        if (v) { /* it died: its voice's children select it again */
            close(v->sock);
            v->sock = -1;
        }
        start_child(fns->body, host, pdeath, fd, afd, ctl);
    }
}

/* ------------------------------------------------------------------ */
/* The process's side                                                  */

/* A voice or line server the server named: WORD_VOICE_SERVER or
 * WORD_LINE_SERVER, and its pid. */
typedef struct helper {
    int kind;
    pid_t pid;
} helper;
#define MAX_HELPERS (FG_ESPEAK_VOICE_SERVERS * (1 + FG_ESPEAK_LINE_SERVER_STARTS))

static pthread_mutex_t srv_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_once_t init_once_flag = PTHREAD_ONCE_INIT;
static atomic_int srv_off;
static struct {
    pid_t owner; /* the process that started it */
    pid_t pid;
    int sock;                    /* -1: none */
    int failed;                  /* could not start: this process forks its own children */
    helper helpers[MAX_HELPERS]; /* its voice and line servers, our children too */
    int helper_count;
} srv = {0, 0, -1, 0, {{0, 0}}, 0};

/* In a forked process: the server is the parent's; drop this copy of its
 * socket (it would keep the server alive past the parent) and start
 * afresh.  The child has one thread: the lock is re-made, not taken. */
static void forget_server(void) {
    if (srv.sock >= 0) close(srv.sock);
    srv.sock = -1;
    srv.pid = srv.owner = 0;
    srv.failed = 0;
    srv.helper_count = 0;
    pthread_mutex_t fresh = PTHREAD_MUTEX_INITIALIZER;
    srv_mu = fresh;
}

/* Under srv_mu: kill the child pid unless it has ended (then it is
 * reaped now).  1 when it is still to be reaped.  Only a child not yet
 * reaped is killed: its pid cannot have gone to another process. */
static int kill_unreaped(pid_t pid) {
    if (waitpid(pid, NULL, WNOHANG) != 0) return 0;
    kill(pid, SIGKILL);
    return 1;
}

static void reap(pid_t pid) {
    while (waitpid(pid, NULL, 0) < 0 && errno == EINTR) {}
}

/* Under srv_mu: close the socket (the server exits at EOF) and reap the
 * server and its helpers, each killed first so that this never waits on
 * one; all killed before any is waited for, so that they end at once. */
static void drop_server(void) {
    close(srv.sock);
    srv.sock = -1;
    int wait_server = kill_unreaped(srv.pid), wait_helper[MAX_HELPERS];
    for (int i = 0; i < srv.helper_count; i++) wait_helper[i] = kill_unreaped(srv.helpers[i].pid);
    if (wait_server) reap(srv.pid);
    for (int i = 0; i < srv.helper_count; i++)
        if (wait_helper[i]) reap(srv.helpers[i].pid);
    srv.helper_count = 0;
    srv.pid = 0;
}

/* Under srv_mu: a voice or line server the server named, to reap with it. */
static void note_helper(int kind, pid_t pid) {
    for (int i = 0; i < srv.helper_count; i++)
        if (srv.helpers[i].pid == pid) return;
    if (srv.helper_count < MAX_HELPERS) srv.helpers[srv.helper_count++] = (helper){kind, pid};
}

/* At exit (or when the library is unloaded): reap the server, so that
 * its CPU time counts as this process's children's. */
static void stop_server(void) {
    if (pthread_mutex_trylock(&srv_mu) != 0) return;
    if (srv.sock >= 0 && srv.owner == getpid()) drop_server();
    pthread_mutex_unlock(&srv_mu);
}

/* FG_ESPEAK_SERVER=0 turns the server off: every call forks from the
 * process, as before there was one. */
static void init_once(void) {
    const char *e = getenv("FG_ESPEAK_SERVER");
    if (e && strcmp(e, "0") == 0) atomic_store(&srv_off, 1);
    (void)pthread_atfork(NULL, NULL, forget_server);
    atexit(stop_server);
}

/* Under srv_mu: fork the server.  0, or -1 (no server: forks stay here). */
static int start_server(const fg_espeak_server_fns *fns) {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) return -1;
    pid_t host = getpid();
    /* The parent-death signal follows the thread that forks, and the
     * children's parent is that thread too: only the main thread lives as
     * long as the process.  The socket's EOF ends the server in any case;
     * a child whose process is gone dies writing to its pipes. */
    int pdeath = gettid() == host;
    fflush(NULL); /* the server must not inherit half-written stdio buffers */
    pid_t pid = fork();
    if (pid == 0) {
        if (pdeath) prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != host) _exit(0);
        close(sv[0]);
        server_main(sv[1], fns, host, pdeath);
        _exit(0);
    }
    close(sv[1]);
    if (pid < 0) {
        close(sv[0]);
        return -1;
    }
    srv.owner = host;
    srv.pid = pid;
    srv.sock = sv[0];
    return 0;
}

/* Send q with its descriptors.  0 sent (*ctl the caller's end), -1 the
 * server is gone, -2 another failure (this call forks here). */
static int send_request(const fg_espeak_request *q, int fd, int afd, int *ctl) {
    int cp[2];
    if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, cp) != 0) return -2;
    int sent = send_with_fds(srv.sock, q, fd, afd, cp[1]);
    int why = errno;
    close(cp[1]);
    if (sent != 0) {
        close(cp[0]);
        return why == EPIPE || why == ECONNRESET || why == ENOTCONN ? -1 : -2;
    }
    *ctl = cp[0];
    return 0;
}

/* The word on ctl before the deadline: 0, -1 ctl closed without one, -2
 * none in time. */
static int read_word(int ctl, word *w, double deadline) {
    for (;;) {
        double left = deadline - fg_clock_mono();
        if (left <= 0) return -2;
        struct pollfd pfd = {ctl, POLLIN, 0};
        int pr = poll(&pfd, 1, (int)(left * 1000) + 1);
        if (pr < 0 && errno == EINTR) continue;
        if (pr < 0) return -1;
        if (pr == 0) return -2;
        ssize_t n = recv(ctl, w, sizeof *w, 0);
        if (n < 0 && errno == EINTR) continue;
        return n == (ssize_t)sizeof *w ? 0 : -1;
    }
}

void fg_espeak_server_drop(pid_t server) {
    pthread_mutex_lock(&srv_mu);
    if (srv.sock >= 0 && srv.owner == getpid() && srv.pid == server) drop_server();
    pthread_mutex_unlock(&srv_mu);
}

pid_t fg_espeak_server_call(const fg_espeak_server_fns *fns, fg_espeak_request *q, int fd, int audio_fd, pid_t *from,
                            int *served) {
    *served = 0;
    pthread_once(&init_once_flag, init_once);
    if (atomic_load(&srv_off)) return -1;
    q->magic = REQUEST_MAGIC;
    pthread_mutex_lock(&srv_mu);
    if (srv.sock >= 0 && srv.owner != getpid()) { /* a parent's, copied by a fork pthread_atfork missed */
        close(srv.sock);
        srv.sock = -1;
        srv.pid = 0;
    }
    int sent = -2, ctl = -1;
    for (int attempt = 0; attempt < 2; attempt++) { /* a dead server is restarted once */
        if (srv.sock < 0 && !srv.failed && start_server(fns) != 0) srv.failed = 1;
        if (srv.sock < 0) break;
        sent = send_request(q, fd, audio_fd, &ctl);
        if (sent != -1) break;
        drop_server();
    }
    pid_t server = srv.pid;
    pthread_mutex_unlock(&srv_mu);
    if (sent != 0) return -1;
    *from = server;
    word w;
    const double deadline = fg_clock_mono() + ANSWER_S;
    int got = read_word(ctl, &w, deadline);
    while (got == 0 && (w.kind == WORD_VOICE_SERVER || w.kind == WORD_LINE_SERVER)) {
        pthread_mutex_lock(&srv_mu);
        if (srv.pid == server && w.value > 0) note_helper(w.kind, (pid_t)w.value);
        pthread_mutex_unlock(&srv_mu);
        got = read_word(ctl, &w, deadline);
    }
    close(ctl);
    if (got == 0 && (w.kind == WORD_STARTED || w.kind == WORD_SERVED) && w.value > 0) {
        *served = w.kind == WORD_SERVED;
        return (pid_t)w.value;
    }
    if (got != 0) fg_espeak_server_drop(server); /* it died, or hangs */
    return -1;
}

pid_t fg_espeak_server_pid(void) {
    pthread_mutex_lock(&srv_mu);
    pid_t pid = srv.sock >= 0 && srv.owner == getpid() ? srv.pid : 0;
    pthread_mutex_unlock(&srv_mu);
    return pid;
}

static int helpers_of(int kind, pid_t *pids, int max) {
    pthread_mutex_lock(&srv_mu);
    int n = 0;
    for (int i = 0; srv.sock >= 0 && srv.owner == getpid() && i < srv.helper_count; i++) {
        if (srv.helpers[i].kind != kind) continue;
        if (n < max) pids[n] = srv.helpers[i].pid;
        n++;
    }
    pthread_mutex_unlock(&srv_mu);
    return n;
}

int fg_espeak_server_voices(pid_t *pids, int max) { return helpers_of(WORD_VOICE_SERVER, pids, max); }

int fg_espeak_server_line_servers(pid_t *pids, int max) { return helpers_of(WORD_LINE_SERVER, pids, max); }

void fg_espeak_server_enable(int on) {
    pthread_once(&init_once_flag, init_once);
    atomic_store(&srv_off, !on);
}
