/* fg_espeak — text → phonemes + audio with libespeak-ng.
 *
 * Why a child process per call: libespeak-ng 1.51 carries synthesis state
 * from one call to the next inside a process (the same text synthesized
 * twice gives audio a few samples apart), it cannot be re-initialised
 * after espeak_Terminate (it hangs), and some inputs make it speak
 * forever.  So every call forks; the child initialises espeak-ng from
 * scratch — exactly what the espeak-ng CLI does, whose output is the same
 * run to run — synthesizes, and sends the samples and phoneme events back
 * through a pipe.  The parent never initialises espeak-ng, waits with a
 * deadline and kills a child that overruns.  Calls are therefore
 * independent and may run in parallel.
 *
 * The library itself is loaded on first use (fg_espeak_lib.h), in the
 * parent, before the first fork, so every child starts with it mapped;
 * except for a synthesis started ahead (fg_espeak_begin) in a process
 * that has not loaded it: that one runs in a program of its own
 * (fg_espeak_child.h), which loads the library beside the caller's work
 * and shares none of its memory.
 * Once the library is loaded, the children come from a fork server the
 * process starts at that first call (fg_espeak_server.h): a fork from a
 * large process write-protects all of its memory, and it then pays a
 * copy-on-write fault for every page it writes next, at every call.  The
 * server initialises espeak-ng once, and never synthesizes: its children
 * start from the memory a child that initialises the library itself
 * makes (the same samples and events, byte for byte).  For each of the
 * first voices asked for, a voice server forked from it selects that
 * voice once, and its children go straight to the synthesis: the voice's
 * file and dictionary are not read again for every line.  (A child that
 * selects its voice again after the server did gives other samples;
 * one selection, in whichever process, gives the same.)  A line server
 * forked from the voice server answers line after line without a fork,
 * putting its memory back after each as it was when it was forked
 * (fg_rewind.h): each line starts from the state a fresh child would, so
 * gives the same samples, at about half a child's cost; a line that comes
 * while it is busy gets a child.  The server's children are the
 * process's own (it kills and reaps them here, as those it forks);
 * without a server it forks them itself.
 * The parent also looks up which voice file the voice loads in the voice
 * list it keeps (fg_espeak_voices.h), so that the child loads that file
 * rather than have espeak-ng read every voice file to find it.
 *
 * Timing: each phoneme event carries its start sample; the next event's
 * start is its end; the audio's end closes the last one.  Pauses arrive as
 * empty names; fg_utterance_finish merges and pads them. */
#define _GNU_SOURCE /* F_SETPIPE_SZ */
#include "fg_speech.h"
#include "fg_clock.h"

#include "fg_espeak_child.h"
#include "fg_espeak_lib.h"
#include "fg_espeak_server.h"
#include "fg_espeak_voices.h"
#include "fg_files.h"

#include <ctype.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define MAGIC 0x66477350u /* "PsGf" */
#define TRAILER 0x646e4521u
/* More audio than this (2 h at 22050 Hz) means espeak-ng is looping. */
#define MAX_SAMPLES ((size_t)22050 * 7200)
/* Silence put before a line that espeak-ng starts speaking at once. */
#define LEAD_IN_S 0.05

typedef struct ev {
    uint64_t sample;
    int32_t word;
    char name[36];
} ev;

typedef struct reply {
    uint32_t magic;
    int32_t rc;
    int32_t sample_rate;
    uint32_t pad_;
    uint64_t nsamples, nevents;
    char err[256];
} reply;

typedef struct collect {
    int audio_fd;        /* samples go here as they come (non-blocking) ... */
    unsigned char *held; /* ... and what the pipe could not take waits here */
    size_t nheld, cap;   /* bytes held, capacity */
    size_t n;            /* samples in all */
    ev *evs;
    size_t nev, evcap;
    int word;   /* current 0-based word index */
    int failed; /* 1 out of memory, 2 too long: stop synthesis */
} collect;

static collect *child_collect; /* the child's only state */

/* Samples gather here and go to the pipe 64 KiB at a time: espeak-ng hands
 * them over a few milliseconds' worth per callback, and on some machines a
 * write costs as much as the synthesis of those samples. */
static unsigned char staged[65536];
static size_t staged_n;

/* b[0 .. k) into the pipe, or held when the pipe cannot take it now.
 * 0, or -1 out of memory or no reader left. */
static int push_samples(collect *c, const unsigned char *b, size_t k) {
    if (c->nheld == 0) { /* nothing waiting: straight into the pipe */
        ssize_t w = write(c->audio_fd, b, k);
        if (w < 0 && errno == EPIPE) return -1; /* the caller gave up: stop */
        if (w > 0) {
            b += w;
            k -= (size_t)w;
        }
    }
    if (k) {
        if (c->nheld + k > c->cap) {
            size_t ncap = c->cap ? c->cap : 131072;
            while (ncap < c->nheld + k) ncap *= 2;
            unsigned char *p = realloc(c->held, ncap);
            if (!p) return -1;
            c->held = p;
            c->cap = ncap;
        }
        memcpy(c->held + c->nheld, b, k);
        c->nheld += k;
    }
    return 0;
}

static int flush_staged(collect *c) {
    int rc = staged_n ? push_samples(c, staged, staged_n) : 0;
    staged_n = 0;
    return rc;
}

static int on_synth(short *wav, int numsamples, espeak_EVENT *events) {
    collect *c = child_collect;
    if (c->failed) return 1;
    if (numsamples > 0 && wav) {
        if (c->n + (size_t)numsamples > MAX_SAMPLES) {
            c->failed = 2;
            return 1;
        }
        c->n += (size_t)numsamples;
        const unsigned char *b = (const unsigned char *)wav;
        size_t k = (size_t)numsamples * sizeof *wav;
        while (k) {
            size_t take = k < sizeof staged - staged_n ? k : sizeof staged - staged_n;
            memcpy(staged + staged_n, b, take);
            staged_n += take, b += take, k -= take;
            if (staged_n == sizeof staged && flush_staged(c)) {
                c->failed = 1;
                return 1;
            }
        }
    }
    for (espeak_EVENT *e = events; e && e->type != espeakEVENT_LIST_TERMINATED; e++) {
        if (e->type == espeakEVENT_WORD) {
            c->word = e->id.number - 1;
        } else if (e->type == espeakEVENT_PHONEME) {
            if (c->nev == c->evcap) {
                size_t ncap = c->evcap ? 2 * c->evcap : 256;
                ev *p = realloc(c->evs, ncap * sizeof *p);
                if (!p) {
                    c->failed = 1;
                    return 1;
                }
                c->evs = p;
                c->evcap = ncap;
            }
            ev *x = &c->evs[c->nev++];
            memset(x, 0, sizeof *x);
            x->sample = e->sample > 0 ? (uint64_t)e->sample : 0;
            x->word = c->word;
            /* Names are at most 8 bytes and not always terminated. */
            char raw[9];
            memcpy(raw, e->id.string, 8);
            raw[8] = 0;
            fg_ipa_clean(raw, x->name, sizeof x->name);
        }
    }
    return 0;
}

/* In the child, once espeak-ng knows its data directory: 1 (message in
 * err) if the voice's files lead outside its voice folders. */
static int voice_outside(const fg_espeak_api *es, const char *voice, char *err, size_t errlen) {
    const char *data = NULL;
    es->Info(&data);
    return fg_espeak_voice_inside(data, voice, err, errlen) != FG_OK;
}

/* In the child: the voice, from its file when the voice list names the
 * file it loads (file_id, see fg_espeak_voice_file_of), else by name. */
static espeak_ERROR select_voice(const fg_espeak_api *es, const char *voice, const char *file_id) {
    if (file_id[0] && fg_espeak_select_voice_file(es, file_id, voice) == EE_OK) return EE_OK;
    return fg_espeak_select_voice(es, voice);
}

/* In the child: the library (*es NULL: loaded here) initialised for
 * phoneme events; its sample rate, or 0 with the reason in r. */
static int child_init(const fg_espeak_api **es, reply *r) {
    memset(r, 0, sizeof *r);
    r->magic = MAGIC;
    int sr = 0;
    if (!*es && !(*es = fg_espeak_lib(r->err, sizeof r->err))) {
        r->rc = FG_EINTERNAL;
    } else if ((sr = (*es)->Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL,
                                       espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_PHONEME_IPA |
                                           espeakINITIALIZE_DONT_EXIT)) <= 0) {
        r->rc = FG_EINTERNAL;
        snprintf(r->err, sizeof r->err,
                 "espeak-ng: the library could not be initialised (is espeak-ng-data installed?)");
        sr = 0;
    }
    return sr;
}

/* In the child, after child_init (sr, r): synthesize (text NULL: only
 * check the voice) and reply.
 * The samples stream into audio_fd while espeak-ng makes them (its pipe
 * holds ~1 MB: most lines never wait in this process's memory); the reply
 * and the events go to fd once synthesis is done, then what is left of the
 * samples and the trailer to audio_fd.  The parent reads the reply and the
 * events first, sizes the audio, then reads the samples. */
static int answer_request(int fd, int audio_fd, const fg_espeak_api *es, int sr, reply r, const char *text,
                          const char *voice, const char *file_id, int voice_ready, int rate, int pitch) {
    collect c;
    memset(&c, 0, sizeof c);
    c.audio_fd = audio_fd;
    if (audio_fd >= 0) (void)fcntl(audio_fd, F_SETFL, fcntl(audio_fd, F_GETFL) | O_NONBLOCK);
    child_collect = &c;
    if (r.rc != 0) {
        /* the library or its data failed: r says so */
    } else if (!voice_ready && voice_outside(es, voice, r.err, sizeof r.err)) {
        r.rc = FG_EINVAL;
    } else if (!voice_ready && select_voice(es, voice, file_id) != EE_OK) {
        r.rc = FG_EINVAL;
        snprintf(r.err, sizeof r.err,
                 "espeak-ng: unknown voice \"%s\" (try \"en-us\", \"en\", \"de\", \"es\"; "
                 "`espeak-ng --voices` lists them)",
                 voice);
    } else if (text) {
        es->SetSynthCallback(on_synth);
        es->SetParameter(espeakRATE, rate, 0);
        es->SetParameter(espeakPITCH, pitch, 0);
        if (es->Synth(text, strlen(text) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8 | espeakENDPAUSE, NULL, NULL) !=
                EE_OK ||
            es->Synchronize() != EE_OK) {
            if (!c.failed) {
                r.rc = FG_EINTERNAL;
                snprintf(r.err, sizeof r.err, "espeak-ng: synthesis failed");
            }
        }
        if (!c.failed && flush_staged(&c)) c.failed = 1;
        if (c.failed == 1) {
            r.rc = FG_ENOMEM;
            snprintf(r.err, sizeof r.err, "espeak-ng: out of memory");
        }
        if (c.failed == 2) {
            r.rc = FG_EINVAL;
            snprintf(r.err, sizeof r.err, "espeak-ng: the text gives more than 2 hours of audio; split it");
        }
        r.sample_rate = sr;
    }
    if (r.rc == 0) {
        r.nsamples = c.n;
        r.nevents = c.nev;
    }
    uint32_t trailer = TRAILER;
    int bad =
        fg_files_write_all(fd, &r, sizeof r) || (r.nevents && fg_files_write_all(fd, c.evs, c.nev * sizeof *c.evs));
    if (!bad && audio_fd >= 0) {
        (void)fcntl(audio_fd, F_SETFL, fcntl(audio_fd, F_GETFL) & ~O_NONBLOCK);
        bad = (r.nsamples && c.nheld && fg_files_write_all(audio_fd, c.held, c.nheld)) ||
              fg_files_write_all(audio_fd, &trailer, sizeof trailer);
    } else if (!bad) {
        bad = fg_files_write_all(fd, &trailer, sizeof trailer);
    }
    return bad;
}

/* answer_request, in a child: then it exits (0: all sent). */
static _Noreturn void child_request(int fd, int audio_fd, const fg_espeak_api *es, int sr, reply r, const char *text,
                                    const char *voice, const char *file_id, int voice_ready, int rate, int pitch) {
    _exit(answer_request(fd, audio_fd, es, sr, r, text, voice, file_id, voice_ready, rate, pitch) ? 1 : 0);
}

/* In the child: the whole request (es NULL: load the library here). */
static _Noreturn void child_main(int fd, int audio_fd, const fg_espeak_api *es, const char *text, const char *voice,
                                 const char *file_id, int rate, int pitch) {
    reply r;
    int sr = child_init(&es, &r);
    child_request(fd, audio_fd, es, sr, r, text, voice, file_id, 0, rate, pitch);
}

/* Read exactly n bytes before the deadline.  0 ok, -1 EOF/error, -2 timeout. */
static int read_all(int fd, void *buf, size_t n, double deadline) {
    char *p = buf;
    while (n) {
        double left = deadline - fg_clock_mono();
        if (left <= 0) return -2;
        struct pollfd pfd = {fd, POLLIN, 0};
        int pr = poll(&pfd, 1, (int)(left * 1000) + 1);
        if (pr < 0 && errno == EINTR) continue;
        if (pr < 0) return -1;
        if (pr == 0) return -2;
        ssize_t got = read(fd, p, n);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) return -1;
        p += got;
        n -= (size_t)got;
    }
    return 0;
}

/* The pipes of one call: fds for the reply and, if afds, one for the
 * samples.  0, or -1 with a message. */
static int open_pipes(int fds[2], int afds[2], int flags, char *err, size_t errlen) {
    if (pipe2(fds, flags) != 0) {
        snprintf(err, errlen, "espeak-ng: cannot create a pipe: %s", strerror(errno));
        return -1;
    }
    if (afds && pipe2(afds, flags) != 0) {
        snprintf(err, errlen, "espeak-ng: cannot create a pipe: %s", strerror(errno));
        close(fds[0]);
        close(fds[1]);
        return -1;
    }
    /* A samples pipe that holds a whole line (~440 KB for 10 s), so the
     * child never keeps them itself.  Best effort: the system may cap pipe
     * sizes lower; the child then holds the rest. */
    if (afds) (void)fcntl(afds[1], F_SETPIPE_SZ, 1 << 20);
    return 0;
}

/* Start a child running body(fd, audio_fd, arg) with a pipe back (*rfd
 * reads it) and, if rafd, a second one for the samples (*rafd). */
static pid_t start_child(void (*body)(int fd, int audio_fd, void *arg), void *arg, int *rfd, int *rafd, char *err,
                         size_t errlen) {
    int fds[2], afds[2] = {-1, -1};
    if (open_pipes(fds, rafd ? afds : NULL, 0, err, errlen) != 0) return -1;
    fflush(NULL); /* the child must not inherit half-written stdio buffers */
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        if (rafd) {
            close(afds[0]);
            close(afds[1]);
        }
        snprintf(err, errlen, "espeak-ng: cannot start the synthesis process: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        /* Keep only stdio and this child's write ends: a descriptor of
         * another call's pipe, inherited because that call runs in another
         * thread, would keep its pipe open after its own child dies (no EOF
         * for its reader) and could leave that child blocked in write. */
        fg_espeak_close_others(fds[1], afds[1]);
        body(fds[1], afds[1], arg);
        _exit(1);
    }
    close(fds[1]);
    if (rafd) {
        close(afds[1]);
        *rafd = afds[0];
    }
    *rfd = fds[0];
    return pid;
}

/* Close the pipe, stop the child unless it sent everything (stop: it
 * overran, failed, or the parent gave up reading: a child left running
 * could block in write forever) and reap it; *status gets its wait status. */
static void end_child(pid_t pid, int fd, int stop, int *status) {
    if (stop) kill(pid, SIGKILL);
    close(fd);
    *status = 0;
    while (waitpid(pid, status, 0) < 0 && errno == EINTR) {}
}

typedef struct synth_req {
    const fg_espeak_api *es;
    const char *text, *voice, *file_id;
    int rate, pitch;
} synth_req;

_Noreturn void fg_espeak_child_main(int fd, int audio_fd, const char *text, const char *voice, const char *file_id,
                                    int rate, int pitch) {
    child_main(fd, audio_fd, NULL, text, voice, file_id, rate, pitch);
    _exit(1); /* child_main exits */
}

/* A request sent to a child started ahead (fg_espeak_child.h). */
#define READY_MAGIC 0x79645266u /* "fRdy" */

_Noreturn void fg_espeak_child_ready_main(int fd, int audio_fd, int request_fd) {
    const fg_espeak_api *es = NULL;
    reply r;
    int sr = child_init(&es, &r);
    static fg_espeak_request q; /* too large for a small stack */
    ssize_t n;
    do n = recv(request_fd, &q, sizeof q, 0);
    while (n < 0 && errno == EINTR);
    const size_t head = offsetof(fg_espeak_request, text);
    if (n <= (ssize_t)head || q.magic != READY_MAGIC || !q.has_text || !q.has_audio ||
        q.text_len > FG_SPEECH_MAX_TEXT || (size_t)n < head + q.text_len + 1)
        _exit(1); /* no request (not needed after all) or a malformed one */
    close(request_fd);
    q.text[q.text_len] = 0;
    q.voice[sizeof q.voice - 1] = 0;
    q.file_id[sizeof q.file_id - 1] = 0;
    child_request(fd, audio_fd, es, sr, r, q.text, q.voice, q.file_id, 0, q.rate, q.pitch);
}

/* The program fg_espeak_child.h describes: 0 and its path, or -1 (fork). */
static int child_program(char *path, size_t n) {
    const int set = fg_espeak_child_from_env(path, n);
    if (set != -2) return set;
    Dl_info info;
    void *self;
    int (*fn)(char *, size_t) = child_program;
    memcpy(&self, &fn, sizeof self); /* ISO C has no function-to-object cast */
    const char *slash = dladdr(self, &info) && info.dli_fname ? strrchr(info.dli_fname, '/') : NULL;
    if (!slash) return -1;
    int k = snprintf(path, n, "%.*s/%s", (int)(slash - info.dli_fname), info.dli_fname, FG_ESPEAK_CHILD_PROGRAM);
    return k > 0 && (size_t)k < n ? access(path, X_OK) : -1;
}

/* Whether fd is open and of the kind `mode` (S_IFIFO, S_IFSOCK). */
static int fd_is(int fd, mode_t mode) {
    struct stat st;
    return fd > 2 && fstat(fd, &st) == 0 && (st.st_mode & S_IFMT) == mode;
}

/* The child `facegraph run` started ahead for this process, given this
 * request: its pid, with its reply and samples pipes, or -1 (there is none,
 * it is another program's than this code's, or it is gone).  Taken once:
 * the variable that names it goes. */
static pid_t take_ready_child(const char *text, const char *voice, const char *file_id, int rate, int pitch, int *rfd,
                              int *rafd) {
    const char *env = getenv(FG_ESPEAK_READY_ENV);
    long owner;
    int pid, req, rep, aud, at = 0;
    if (!env || sscanf(env, "%ld %d %d %d %d %n", &owner, &pid, &req, &rep, &aud, &at) != 5 || owner != getpid())
        return -1;
    char mine[4096];
    if (at <= 0 || child_program(mine, sizeof mine) != 0 || strcmp(env + at, mine) != 0 || pid <= 0 ||
        !fd_is(req, S_IFSOCK) || !fd_is(rep, S_IFIFO) || !fd_is(aud, S_IFIFO))
        return -1;                 /* left to the runner, which stops it */
    unsetenv(FG_ESPEAK_READY_ENV); /* in the runner's main thread, while it checks the graph: nothing else reads it */
    fg_espeak_request *q = malloc(sizeof *q);
    ssize_t sent = -1;
    size_t size = offsetof(fg_espeak_request, text) + strlen(text) + 1;
    if (q && strlen(text) <= FG_SPEECH_MAX_TEXT) {
        *q = (fg_espeak_request){.magic = READY_MAGIC,
                                 .rate = rate,
                                 .pitch = pitch,
                                 .has_text = 1,
                                 .has_audio = 1,
                                 .text_len = (uint32_t)strlen(text)};
        snprintf(q->voice, sizeof q->voice, "%s", voice);
        snprintf(q->file_id, sizeof q->file_id, "%s", file_id);
        memcpy(q->text, text, q->text_len + 1);
        sent = send(req, q, size, MSG_NOSIGNAL);
    }
    free(q);
    close(req);
    if (sent != (ssize_t)size) { /* it died, or no memory here: start another */
        int status;
        end_child(pid, rep, 1, &status);
        close(aud);
        return -1;
    }
    *rfd = rep;
    *rafd = aud;
    return pid;
}

/* Start the request in the program: its pid, or -1 when there is no
 * program or it cannot be started (the caller forks instead). */
static pid_t spawn_child(const char *text, const char *voice, const char *file_id, int rate, int pitch, int *rfd,
                         int *rafd) {
    char prog[4096], err[256];
    int fds[2], afds[2];
    if (child_program(prog, sizeof prog) != 0 || open_pipes(fds, afds, O_CLOEXEC, err, sizeof err) != 0) return -1;
    fds[1] = fg_espeak_child_fd_above(fds[1], FG_ESPEAK_CHILD_AUDIO_FD);
    afds[1] = fg_espeak_child_fd_above(afds[1], FG_ESPEAK_CHILD_AUDIO_FD);
    char rate_s[16], pitch_s[16];
    snprintf(rate_s, sizeof rate_s, "%d", rate);
    snprintf(pitch_s, sizeof pitch_s, "%d", pitch);
    char *argv[] = {prog, rate_s, pitch_s, (char *)voice, (char *)file_id, (char *)text, NULL};
    posix_spawn_file_actions_t fa;
    pid_t pid = -1;
    int rc = fds[1] < 0 || afds[1] < 0 ? EMFILE : posix_spawn_file_actions_init(&fa);
    if (rc == 0) {
        rc = posix_spawn_file_actions_adddup2(&fa, fds[1], FG_ESPEAK_CHILD_REPLY_FD);
        if (!rc) rc = posix_spawn_file_actions_adddup2(&fa, afds[1], FG_ESPEAK_CHILD_AUDIO_FD);
        if (!rc) rc = posix_spawn_file_actions_addclosefrom_np(&fa, FG_ESPEAK_CHILD_AUDIO_FD + 1);
        if (!rc) rc = posix_spawn(&pid, prog, &fa, NULL, argv, environ);
        posix_spawn_file_actions_destroy(&fa);
    }
    if (fds[1] >= 0) close(fds[1]);
    if (afds[1] >= 0) close(afds[1]);
    if (rc != 0) {
        close(fds[0]);
        close(afds[0]);
        return -1;
    }
    *rfd = fds[0];
    *rafd = afds[0];
    return pid;
}

static void synth_body(int fd, int audio_fd, void *arg) {
    synth_req *q = arg;
    child_main(fd, audio_fd, q->es, q->text, q->voice, q->file_id, q->rate, q->pitch);
}

/* Silence put first (samples) when espeak-ng starts speaking at sample 0. */
static size_t lead_in(const ev *evs, size_t nev, int sample_rate) {
    if (nev == 0 || evs[0].sample != 0) return 0;
    char name[sizeof evs[0].name];
    memcpy(name, evs[0].name, sizeof name);
    name[sizeof name - 1] = 0;
    fg_ipa_info in;
    fg_ipa_classify(name, &in);
    return in.cls == FG_PH_PAUSE ? 0 : (size_t)lround(LEAD_IN_S * sample_rate);
}

typedef struct audio_out {
    fg_sample_alloc_fn alloc; /* NULL: malloc */
    void *ctx;
    float *samples; /* lead + n samples */
    size_t lead, n;
} audio_out;

/* Map the pages of [p, p + bytes) in one call rather than one fault per
 * page (a fresh output buffer: on a virtual machine each fault is costly;
 * for 10 s of audio this halves the cost of filling it).  Best effort. */
static void prefault(void *p, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
    long pg = sysconf(_SC_PAGESIZE);
    if (pg <= 0) return;
    uintptr_t a = ((uintptr_t)p + (uintptr_t)pg - 1) & ~((uintptr_t)pg - 1);
    uintptr_t b = ((uintptr_t)p + bytes) & ~((uintptr_t)pg - 1);
    if (b > a) (void)madvise((void *)a, b - a, MADV_POPULATE_WRITE);
#else
    (void)p;
    (void)bytes;
#endif
}

/* Read the 16-bit samples straight into floats at a->samples + a->lead. */
static int read_samples(int fd, audio_out *a, double deadline) {
    int16_t chunk[8192];
    prefault(a->samples + a->lead, a->n * sizeof *a->samples);
    for (size_t done = 0; done < a->n;) {
        size_t k = a->n - done < 8192 ? a->n - done : 8192;
        int st = read_all(fd, chunk, k * sizeof *chunk, deadline);
        if (st) return st;
        float *o = a->samples + a->lead + done;
        for (size_t i = 0; i < k; i++) o[i] = (float)chunk[i] * (1.0f / 32768.0f);
        done += k;
    }
    return 0;
}

/* One request at work in a child (child_begin), until child_reply or
 * child_stop. */
typedef struct child_job {
    pid_t pid;       /* -1 once reaped */
    pid_t server;    /* the fork server that started it, or 0 */
    int served;      /* pid is a line server's: it lives on after the reply */
    int fd, afd;     /* the reply pipe; the samples pipe (-1: none) */
    double deadline; /* when the child is stopped */
} child_job;

/* The server's espeak-ng, initialised once before its first child (a
 * child forked from it gives the samples and events a child that
 * initialises the library itself gives, byte for byte: that spares each
 * line 3 ms and half its page faults): its sample rate, or 0 with the
 * reason in server_init. */
static int server_rate;
static reply server_init;

static void server_prepare(void) {
    const fg_espeak_api *es = fg_espeak_lib_loaded();
    server_rate = child_init(&es, &server_init);
}

/* In a child of the server: the request, with the library the server
 * has loaded and initialised. */
static void server_body(int fd, int audio_fd, const fg_espeak_request *q) {
    child_request(fd, audio_fd, fg_espeak_lib_loaded(), server_rate, server_init, q->has_text ? q->text : NULL,
                  q->voice, q->file_id, q->voice_ready, q->rate, q->pitch);
}

/* In a line server: the same answer, and back to the next request. */
static void server_serve(int fd, int audio_fd, const fg_espeak_request *q) {
    (void)answer_request(fd, audio_fd, fg_espeak_lib_loaded(), server_rate, server_init, q->has_text ? q->text : NULL,
                         q->voice, q->file_id, q->voice_ready, q->rate, q->pitch);
}

/* In a voice server: q's voice selected as its children would select it
 * (a voice outside the data, or one that does not load, is left to them:
 * they say why). */
static int server_select(const fg_espeak_request *q) {
    const fg_espeak_api *es = fg_espeak_lib_loaded();
    char err[256];
    if (server_init.rc != 0 || voice_outside(es, q->voice, err, sizeof err)) return -1;
    return select_voice(es, q->voice, q->file_id) == EE_OK ? 0 : -1;
}

static const fg_espeak_server_fns server_fns = {server_body, server_prepare, server_select, server_serve};

/* Have the server start the request (this process has the library
 * loaded): its child is this process's, as one start_child forks.  0, or
 * -1 when there is no server (nothing left open). */
static int server_begin(const char *text, const char *voice, const char *file_id, int rate, int pitch, int audio,
                        child_job *j) {
    fg_espeak_request *q = malloc(sizeof *q);
    if (!q) return -1;
    memset(q, 0, offsetof(fg_espeak_request, text));
    q->rate = rate;
    q->pitch = pitch;
    q->has_text = text != NULL;
    q->has_audio = audio != 0;
    snprintf(q->voice, sizeof q->voice, "%s", voice);
    snprintf(q->file_id, sizeof q->file_id, "%s", file_id);
    q->text_len = text ? (uint32_t)strlen(text) : 0;
    memcpy(q->text, text ? text : "", q->text_len + 1);
    char err[256];
    int fds[2], afds[2] = {-1, -1};
    pid_t pid = -1;
    if (open_pipes(fds, audio ? afds : NULL, O_CLOEXEC, err, sizeof err) == 0) {
        pid = fg_espeak_server_call(&server_fns, q, fds[1], afds[1], &j->server, &j->served);
        close(fds[1]);
        if (audio) close(afds[1]);
        if (pid > 0) {
            j->pid = pid;
            j->fd = fds[0];
            j->afd = afds[0];
        } else {
            close(fds[0]);
            if (audio) close(afds[0]);
        }
    }
    free(q);
    return pid > 0 ? 0 : -1;
}

/* Start one request in a child.  es NULL: the child loads the library
 * (forked from here: the process is still small); else the server forks
 * it, or this process when there is no server.  file_id: the voice file
 * to load ("" none: by name).  audio: the samples come through a pipe of
 * their own. */
static int child_begin(const fg_espeak_api *es, const char *text, const char *voice, const char *file_id, int rate,
                       int pitch, int audio, child_job *j, char *err, size_t errlen) {
    j->pid = -1;
    j->server = 0;
    j->served = 0;
    j->fd = j->afd = -1;
    if (fg_espeak_voice_name_ok(voice, err, errlen) != FG_OK) return FG_EINVAL;
    if (!es && text && audio) j->pid = take_ready_child(text, voice, file_id, rate, pitch, &j->fd, &j->afd);
    if (!es && text && audio && j->pid < 0) j->pid = spawn_child(text, voice, file_id, rate, pitch, &j->fd, &j->afd);
    if (j->pid < 0 && (!es || server_begin(text, voice, file_id, rate, pitch, audio, j) != 0)) {
        synth_req q = {es, text, voice, file_id, rate, pitch};
        j->pid = start_child(synth_body, &q, &j->fd, audio ? &j->afd : NULL, err, errlen);
        if (j->pid < 0) return FG_EINTERNAL;
    }
    /* espeak-ng runs far faster than real time: allow 10 s plus 5 ms per
     * byte of text (a full 16 KB line: ~90 s). */
    j->deadline = fg_clock_mono() + 10.0 + 0.005 * (double)(text ? strlen(text) : 0);
    return FG_OK;
}

/* end_child for a job.  A line server lives on: only the pipe is closed
 * (a line given up makes it fail to write, and stop).  It is killed and
 * reaped only when its answer broke off or did not come in time (broken):
 * it is then still at this job's line, for it says it is free only once
 * an answer is written, so no other line is lost with it; its voice
 * server starts another. */
static void end_job(const child_job *j, int fd, int stop, int broken, int *status) {
    if (j->served && !broken) {
        close(fd);
        *status = 0;
    } else {
        end_child(j->pid, fd, stop, status);
    }
}

/* Kill and reap a child whose reply is not wanted. */
static void child_stop(child_job *j) {
    if (j->pid < 0) return;
    if (j->afd >= 0) close(j->afd);
    int status;
    end_job(j, j->fd, 1, 0, &status);
    j->pid = -1;
}

/* Read the child's reply and reap it.  With a (synthesis): *evs
 * malloc'd, the audio in a->samples (from a->alloc, or malloc'd). */
static int child_reply(child_job *j, reply *r, ev **evs, audio_out *a, char *err, size_t errlen) {
    *evs = NULL;
    int fd = j->fd, afd = j->afd;
    double deadline = j->deadline;
    int rc = FG_OK, st = read_all(fd, r, sizeof *r, deadline);
    uint32_t trailer = 0;
    if (st == 0 && r->magic != MAGIC) st = -1;
    if (st == 0 && r->rc == 0) {
        if (r->nsamples > MAX_SAMPLES || r->nevents > MAX_SAMPLES) st = -1;
        else if (!(*evs = malloc((size_t)(r->nevents ? r->nevents : 1) * sizeof **evs))) {
            snprintf(err, errlen, "espeak-ng: out of memory");
            rc = FG_ENOMEM;
        } else if ((st = read_all(fd, *evs, (size_t)r->nevents * sizeof **evs, deadline)) == 0 && a) {
            a->n = (size_t)r->nsamples;
            a->lead = lead_in(*evs, (size_t)r->nevents, r->sample_rate);
            size_t total = a->lead + a->n;
            a->samples = a->alloc ? a->alloc(a->ctx, total) : malloc((total ? total : 1) * sizeof *a->samples);
            if (!a->samples) {
                snprintf(err, errlen, "espeak-ng: out of memory");
                rc = FG_ENOMEM;
            } else {
                for (size_t i = 0; i < a->lead; i++) a->samples[i] = 0.0f;
                st = read_samples(afd, a, deadline);
            }
        }
    }
    int refused = st == 0 && r->rc != 0; /* the child's own message; nothing more to read */
    if (rc == FG_OK && st == 0 && !refused) st = read_all(a ? afd : fd, &trailer, sizeof trailer, deadline);
    if (afd >= 0) close(afd);
    int status;
    end_job(j, fd, st != 0 || rc != FG_OK, st != 0, &status);
    j->pid = -1;
    if (rc == FG_OK) {
        if (st == -2) {
            snprintf(err, errlen, "espeak-ng: synthesis did not finish in time (stopped); check the text");
            rc = FG_EINVAL;
            if (j->server) fg_espeak_server_drop(j->server);
        } else if (refused) {
            snprintf(err, errlen, "%s", r->err);
            rc = r->rc;
        } else if (st != 0 || trailer != TRAILER) {
            snprintf(err, errlen, "espeak-ng: the synthesis process failed (%s %d)",
                     WIFSIGNALED(status) ? "signal" : "exit",
                     WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
            rc = FG_EINTERNAL;
        } else if (r->rc != 0) {
            snprintf(err, errlen, "%s", r->err);
            rc = r->rc;
        }
    }
    if (rc != FG_OK) {
        free(*evs);
        *evs = NULL;
        if (a && !a->alloc) free(a->samples);
        if (a) a->samples = NULL;
    }
    return rc;
}

/* Run one request in a child, with the library loaded here first (every
 * later child starts with it mapped); as child_begin + child_reply. */
static int run_child(const char *text, const char *voice, const char *file_id, int rate, int pitch, reply *r, ev **evs,
                     audio_out *a, char *err, size_t errlen) {
    *evs = NULL;
    if (fg_espeak_voice_name_ok(voice, err, errlen) != FG_OK) return FG_EINVAL;
    const fg_espeak_api *es = fg_espeak_lib(err, errlen);
    if (!es) return FG_EINTERNAL;
    child_job j;
    int rc = child_begin(es, text, voice, file_id, rate, pitch, a != NULL, &j, err, errlen);
    return rc != FG_OK ? rc : child_reply(&j, r, evs, a, err, errlen);
}

int fg_espeak_check_voice(const char *voice, char *err, size_t errlen) {
    reply r;
    ev *evs;
    if (!voice || !*voice) {
        snprintf(err, errlen, "espeak-ng: the voice is empty (e.g. \"en-us\")");
        return FG_EINVAL;
    }
    int rc = run_child(NULL, voice, "", 0, 0, &r, &evs, NULL, err, errlen); /* espeak-ng's own answer */
    free(evs);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Listing the voices (for fg_espeak_voices.c)                         */

/* langs: the first language; all: every language of the voice, as
 * espeak-ng lists them (priority byte, name, NUL; an empty name ends). */
typedef struct listed {
    char *id, *name, *langs, *all;
    int priority, regular;
} listed;

/* espeak-ng's own order for its internal list: primary language, its
 * priority, then the name. */
static int listed_cmp(const void *pa, const void *pb) {
    const listed *a = pa, *b = pb;
    int c = strcmp(a->langs, b->langs);
    if (c) return c;
    if (a->priority != b->priority) return a->priority - b->priority;
    return strcmp(a->name, b->name);
}

static char *copy_languages(const char *l) {
    size_t n = 0;
    while (l && l[n]) n += 1 + strlen(l + n + 1) + 1; /* priority byte, name, NUL */
    char *c = malloc(n + 1);
    if (c) {
        if (n) memcpy(c, l, n);
        c[n] = 0;
    }
    return c;
}

static int add_listed(listed **v, size_t *n, size_t *cap, const espeak_VOICE *const *vs, int regular) {
    for (; vs && *vs; vs++) {
        const espeak_VOICE *x = *vs;
        int dup = 0;
        for (size_t i = 0; i < *n && !dup; i++) dup = strcmp((*v)[i].id, x->identifier) == 0;
        if (dup) continue;
        if (*n == *cap) {
            size_t nc = *cap ? 2 * *cap : 256;
            listed *p = realloc(*v, nc * sizeof *p);
            if (!p) return -1;
            *v = p;
            *cap = nc;
        }
        listed *e = &(*v)[(*n)++];
        e->id = strdup(x->identifier);
        e->name = strdup(x->name ? x->name : x->identifier);
        e->langs = strdup(x->languages ? x->languages + 1 : "");
        e->priority = x->languages ? x->languages[0] : 0;
        e->all = copy_languages(x->languages);
        e->regular = regular;
        if (!e->id || !e->name || !e->langs || !e->all) return -1;
    }
    return 0;
}

/* Where `prog` was found on PATH in the last second: the voice files of
 * every line ask for the mbrola program, an access() per PATH entry. */
static struct {
    char prog[32], path[4096], found[4200];
    int ok;
    double at;
} found_memo;
static pthread_mutex_t found_lock = PTHREAD_MUTEX_INITIALIZER;

static int find_on_path(const char *prog, const char *path, char *out, size_t n);

int fg_espeak_find_program(const char *prog, char *out, size_t n) {
    const char *path = getenv("PATH");
    if (!path) path = "/bin:/usr/bin";
    const double now = fg_clock_mono();
    pthread_mutex_lock(&found_lock);
    int known = strcmp(found_memo.prog, prog) == 0 && strcmp(found_memo.path, path) == 0 && now - found_memo.at < 1.0;
    int ok = found_memo.ok;
    if (known && out && n) snprintf(out, n, "%s", found_memo.found);
    pthread_mutex_unlock(&found_lock);
    if (known) return ok;
    char found[sizeof found_memo.found];
    ok = find_on_path(prog, path, found, sizeof found);
    if (out && n) snprintf(out, n, "%s", found);
    pthread_mutex_lock(&found_lock);
    if (strlen(prog) < sizeof found_memo.prog && strlen(path) < sizeof found_memo.path) {
        strcpy(found_memo.prog, prog);
        strcpy(found_memo.path, path);
        strcpy(found_memo.found, found);
        found_memo.ok = ok;
        found_memo.at = now;
    }
    pthread_mutex_unlock(&found_lock);
    return ok;
}

static int find_on_path(const char *prog, const char *path, char *out, size_t n) {
    while (*path) {
        size_t k = strcspn(path, ":");
        char full[4200];
        snprintf(full, sizeof full, "%.*s/%s", (int)(k ? k : 1), k ? path : ".", prog);
        if (access(full, X_OK) == 0) {
            if (out && n) snprintf(out, n, "%s", full);
            return 1;
        }
        path += k;
        if (*path == ':') path++;
    }
    if (out && n) out[0] = 0;
    return 0;
}

/* In the child: each language the voices name ("zh", "zh-cmn", "pt-br")
 * that espeak-ng accepts as a voice, with the voice it picks, as lines
 * "alias LANGUAGE\tIDENTIFIER": `espeak-ng -v zh` speaks, so "zh" is a
 * voice. */
static void list_aliases(FILE *out, const fg_espeak_api *es, const listed *v, size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (!v[i].regular) continue;
        for (const char *l = v[i].all; *l; l += 1 + strlen(l + 1) + 1) {
            const char *lang = l + 1;
            int seen = strpbrk(lang, "\t\n/") != NULL;
            for (size_t j = 0; j < i && !seen; j++)
                for (const char *m = v[j].all; *m && !seen && v[j].regular; m += 1 + strlen(m + 1) + 1)
                    seen = strcmp(m + 1, lang) == 0;
            for (const char *m = v[i].all; m < l && !seen; m += 1 + strlen(m + 1) + 1) seen = strcmp(m + 1, lang) == 0;
            if (seen || fg_espeak_select_voice(es, lang) != EE_OK) continue;
            const espeak_VOICE *cur = es->GetCurrentVoice();
            if (cur && cur->identifier && !strpbrk(cur->identifier, "\t\n"))
                fprintf(out, "alias %s\t%s\n", lang, cur->identifier);
        }
    }
}

/* In the child: every voice file espeak-ng knows (its list of languages,
 * its variants, its MBROLA voices: the list SetVoiceByName searches), in
 * its order, each with whether SetVoiceByName loads it; as text lines
 * "version V", "data PATH", then "voice LOADABLE\tIDENTIFIER\tNAME", then
 * the aliases (list_aliases). */
static void list_body(int fd, int audio_fd, void *arg) {
    (void)audio_fd;
    const fg_espeak_api *es = arg;
    int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, 2); /* espeak-ng complains about MBROLA voices it cannot load */
    FILE *out = fdopen(fd, "w");
    if (!out) _exit(1);
    if (es->Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL, espeakINITIALIZE_DONT_EXIT) <= 0) _exit(3);
    const char *data = NULL, *version = es->Info(&data);
    listed *v = NULL;
    size_t n = 0, cap = 0;
    espeak_VOICE variants, mbrola;
    memset(&variants, 0, sizeof variants);
    memset(&mbrola, 0, sizeof mbrola);
    variants.languages = "variant";
    mbrola.languages = "mb";
    /* Each call frees the previous list: copy out before the next. */
    if (add_listed(&v, &n, &cap, es->ListVoices(NULL), 1) || add_listed(&v, &n, &cap, es->ListVoices(&variants), 0) ||
        add_listed(&v, &n, &cap, es->ListVoices(&mbrola), 0))
        _exit(1);
    qsort(v, n, sizeof *v, listed_cmp);
    fprintf(out, "version %s\ndata %s\n", version ? version : "", data ? data : "");
    /* An MBROLA voice loads only if espeak-ng can run the mbrola program
     * (it looks for it on PATH): without one, asking espeak-ng would start
     * it twice per voice in vain (~3 s for the 35 voices). */
    /* Not through the memo: its lock may have been held by another thread
     * when this child was forked. */
    const char *path = getenv("PATH");
    int have_mbrola = find_on_path("mbrola", path ? path : "/bin:/usr/bin", NULL, 0);
    for (size_t i = 0; i < n; i++) {
        if (strpbrk(v[i].id, "\t\n") || strpbrk(v[i].name, "\t\n")) continue;
        int mb = strncmp(v[i].id, "mb/", 3) == 0;
        int loads = mb && !have_mbrola ? 0 : es->SetVoiceByName(v[i].id) == EE_OK;
        fprintf(out, "voice %d\t%s\t%s\n", loads, v[i].id, v[i].name);
    }
    list_aliases(out, es, v, n);
    fprintf(out, "end\n");
    _exit(fclose(out) == 0 ? 0 : 1);
}

char *fg_espeak_list_voices(const char **lib_path, char *err, size_t errlen) {
    const fg_espeak_api *es = fg_espeak_lib(err, errlen);
    if (!es) return NULL;
    *lib_path = es->path;
    int fd;
    pid_t pid = start_child(list_body, (void *)es, &fd, NULL, err, errlen);
    if (pid < 0) return NULL;
    double deadline = fg_clock_mono() + 30.0;
    size_t n = 0, cap = 1 << 16;
    char *text = malloc(cap);
    int st = text ? 0 : -1;
    while (st == 0) {
        if (n + 1 == cap) {
            char *p = cap < ((size_t)1 << 24) ? realloc(text, cap * 2) : NULL;
            if (!p) {
                st = -1;
                break;
            }
            text = p;
            cap *= 2;
        }
        struct pollfd pfd = {fd, POLLIN, 0};
        double left = deadline - fg_clock_mono();
        int pr = left > 0 ? poll(&pfd, 1, (int)(left * 1000) + 1) : 0;
        if (pr < 0 && errno == EINTR) continue;
        if (pr <= 0) {
            st = pr == 0 ? -2 : -1;
            break;
        }
        ssize_t got = read(fd, text + n, cap - 1 - n);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) st = -1;
        else if (got == 0) break;
        else n += (size_t)got;
    }
    int status;
    end_child(pid, fd, st != 0, &status);
    if (text) text[n] = 0;
    if (st != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || n < 4 || strcmp(text + n - 4, "end\n") != 0) {
        snprintf(err, errlen, "espeak-ng: listing its voices failed (%s)",
                 st == -2 ? "timed out"
                 : WIFEXITED(status) && WEXITSTATUS(status) == 3
                     ? "the library could not be initialised: is espeak-ng-data installed?"
                     : "the listing process failed");
        free(text);
        return NULL;
    }
    return text;
}

static int only_space(const char *s) {
    for (; *s; s++)
        if (!isspace((unsigned char)*s)) return 0;
    return 1;
}

/* espeak-ng reports an empty-named (pause) phoneme at some word
 * boundaries between two vowels ("mainly in", "absolutely amazing") while
 * its audio goes on voicing from one to the other.  Drawn as a pause, the
 * mouth would shut for a few frames in mid-speech.  A pause between two
 * spoken phonemes whose audio is not silent is therefore split between its
 * neighbours.  espeak-ng's real pauses are digital silence. */
#define VOICED_PAUSE_RMS 0.01
static void drop_voiced_pauses(fg_utterance *u) {
    size_t w = 0;
    for (size_t i = 0; i < u->count; i++) {
        fg_phoneme *p = &u->phonemes[i];
        if (p->cls == FG_PH_PAUSE && w > 0 && i + 1 < u->count && u->phonemes[w - 1].cls != FG_PH_PAUSE &&
            u->phonemes[i + 1].cls != FG_PH_PAUSE) {
            size_t a = (size_t)lround(p->start * u->sample_rate), b = (size_t)lround(p->end * u->sample_rate);
            if (b > u->sample_count) b = u->sample_count;
            double e = 0;
            for (size_t k = a; k < b; k++) e += (double)u->samples[k] * u->samples[k];
            if (b > a && sqrt(e / (double)(b - a)) > VOICED_PAUSE_RMS) {
                double mid = 0.5 * (p->start + p->end);
                u->phonemes[w - 1].end = mid;
                u->phonemes[i + 1].start = mid;
                free((char *)p->symbol);
                continue;
            }
        }
        u->phonemes[w++] = *p;
    }
    u->count = w;
}

/* What synthesis accepts, before any child starts; *voice defaults to
 * "en-us". */
static int check_request(const char *text, const char **voice, int rate_wpm, int pitch, char *err, size_t errlen) {
    if (!text || only_space(text)) {
        snprintf(err, errlen, "espeak-ng: text is empty: give the line to speak");
        return FG_EINVAL;
    }
    size_t len = strlen(text);
    if (len > FG_SPEECH_MAX_TEXT) {
        snprintf(err, errlen,
                 "espeak-ng: text is %zu bytes long; the limit is %d (about 12 minutes of "
                 "speech): split it into several lines",
                 len, FG_SPEECH_MAX_TEXT);
        return FG_EINVAL;
    }
    if (!*voice || !**voice) *voice = "en-us";
    if (rate_wpm < 80 || rate_wpm > 450 || pitch < 0 || pitch > 99) {
        snprintf(err, errlen, "espeak-ng: rate %d (80..450 words/min) or pitch %d (0..99) out of range", rate_wpm,
                 pitch);
        return FG_EINVAL;
    }
    return FG_OK;
}

/* The utterance of a child's reply: the events timed by their samples
 * (the audio, in a, is the utterance's from here on). */
static int make_utterance(const char *voice, const reply *r, ev *evs, const audio_out *a, fg_utterance *out, char *err,
                          size_t errlen) {
    int rc = FG_OK;
    size_t n = a->n, lead = a->lead, nev = (size_t)r->nevents;
    snprintf(out->language, sizeof out->language, "%s", voice);
    out->sample_rate = r->sample_rate;
    out->sample_count = n + lead;
    out->samples = a->samples;
    out->samples_borrowed = a->alloc != NULL;
    double sr = out->sample_rate, T = (double)(n + lead) / sr;
    int spoken = 0;
    if (lead && fg_utterance_push(out, "", 0.0, lead / sr, -1) != 0) {
        snprintf(err, errlen, "espeak-ng: out of memory");
        rc = FG_ENOMEM;
        goto done;
    }
    for (size_t i = 0; i < nev; i++) {
        evs[i].name[sizeof evs[i].name - 1] = 0;
        size_t s0 = (size_t)evs[i].sample, s1 = i + 1 < nev ? (size_t)evs[i + 1].sample : n;
        if (s0 > n) s0 = n;
        if (s1 > n) s1 = n;
        if (s1 < s0) s1 = s0;
        if (fg_utterance_push(out, evs[i].name, (double)(s0 + lead) / sr, (double)(s1 + lead) / sr, evs[i].word) != 0) {
            snprintf(err, errlen, "espeak-ng: out of memory");
            rc = FG_ENOMEM;
            goto done;
        }
        if (out->phonemes[out->count - 1].cls != FG_PH_PAUSE) spoken = 1;
    }
    if (!spoken) {
        snprintf(err, errlen, "espeak-ng: the text has nothing to speak (no phonemes)");
        rc = FG_EINVAL;
        goto done;
    }
    drop_voiced_pauses(out);
    rc = fg_utterance_finish(out, T, "espeak-ng", err, errlen);
done:
    if (rc != FG_OK) fg_utterance_free(out);
    return rc;
}

/* fg_espeak_synth_into; file_id as for fg_espeak_synth_via. */
static int synth_via(const char *text, const char *voice, const char *file_id, int rate_wpm, int pitch,
                     fg_sample_alloc_fn alloc, void *alloc_ctx, fg_utterance *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    if (check_request(text, &voice, rate_wpm, pitch, err, errlen) != FG_OK) return FG_EINVAL;
    reply r;
    ev *evs;
    /* Speech starts from a pause (paper §IV: the mouth is neutral at t = 0
     * and opens ahead of the sound).  espeak-ng begins a line that starts
     * with a vowel or a nasal at sample 0, so such a line gets a lead-in
     * silence of LEAD_IN_S; otherwise the audio is espeak-ng's own, sample
     * for sample what `espeak-ng -w` writes. */
    audio_out a = {alloc, alloc_ctx, NULL, 0, 0};
    /* Found in the parent: the child would otherwise make the list again. */
    char id[64] = "";
    if (!file_id) fg_espeak_voice_file_of(voice, id, sizeof id);
    int rc = run_child(text, voice, file_id ? file_id : id, rate_wpm, pitch, &r, &evs, &a, err, errlen);
    if (rc != FG_OK) return rc;
    rc = make_utterance(voice, &r, evs, &a, out, err, errlen);
    free(evs);
    return rc;
}

struct fg_espeak_job {
    child_job child;
    char voice[64];
};

fg_espeak_job *fg_espeak_begin(const char *text, const char *voice, int rate_wpm, int pitch, char *err, size_t errlen) {
    if (check_request(text, &voice, rate_wpm, pitch, err, errlen) != FG_OK) return NULL;
    fg_espeak_job *job = calloc(1, sizeof *job);
    if (!job) {
        snprintf(err, errlen, "espeak-ng: out of memory");
        return NULL;
    }
    snprintf(job->voice, sizeof job->voice, "%s", voice);
    char id[64] = "";
    fg_espeak_voice_file_of(voice, id, sizeof id);
    if (child_begin(fg_espeak_lib_loaded(), text, voice, id, rate_wpm, pitch, 1, &job->child, err, errlen) != FG_OK) {
        free(job);
        return NULL;
    }
    return job;
}

int fg_espeak_finish_into(fg_espeak_job *job, fg_sample_alloc_fn alloc, void *alloc_ctx, fg_utterance *out, char *err,
                          size_t errlen) {
    memset(out, 0, sizeof *out);
    if (job->child.pid < 0) {
        snprintf(err, errlen, "espeak-ng: this synthesis was collected already");
        return FG_EINTERNAL;
    }
    reply r;
    ev *evs;
    audio_out a = {alloc, alloc_ctx, NULL, 0, 0};
    int rc = child_reply(&job->child, &r, &evs, &a, err, errlen);
    if (rc == FG_OK) rc = make_utterance(job->voice, &r, evs, &a, out, err, errlen);
    free(evs);
    return rc;
}

void fg_espeak_job_free(fg_espeak_job *job) {
    if (!job) return;
    child_stop(&job->child);
    free(job);
}

int fg_espeak_synth(const char *text, const char *voice, int rate_wpm, int pitch, fg_utterance *out, char *err,
                    size_t errlen) {
    return fg_espeak_synth_into(text, voice, rate_wpm, pitch, NULL, NULL, out, err, errlen);
}

int fg_espeak_synth_into(const char *text, const char *voice, int rate_wpm, int pitch, fg_sample_alloc_fn alloc,
                         void *alloc_ctx, fg_utterance *out, char *err, size_t errlen) {
    return synth_via(text, voice, NULL, rate_wpm, pitch, alloc, alloc_ctx, out, err, errlen);
}

int fg_espeak_synth_via(const char *text, const char *voice, const char *file_id, int rate_wpm, int pitch,
                        fg_utterance *out, char *err, size_t errlen) {
    return synth_via(text, voice, file_id, rate_wpm, pitch, NULL, NULL, out, err, errlen);
}

pid_t fg_espeak_job_pid(const fg_espeak_job *job) { return job && job->child.pid > 0 ? job->child.pid : -1; }
