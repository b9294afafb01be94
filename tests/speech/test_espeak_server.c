/* The espeak-ng fork server (fg_espeak_server.h): the same outputs as a
 * child forked from the process, no copy-on-write of the process's memory
 * per call, overrunning children killed, a crash reported, calls from
 * threads, nothing left behind when the process is killed, a forked
 * process starting its own server, a server killed mid-call or stuck,
 * no descriptor of the process kept; line servers that answer line after
 * line exactly as forked children would, give way to a child when busy or
 * killed, and carry on after a line given up. */
#define _GNU_SOURCE /* PR_SET_CHILD_SUBREAPER */
#include "fg_espeak_server.h"
#include "fg_speech.h"
#include "fg_check.h"

#include "fg_espeak_lib.h"
#include "fg_rewind.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *line = "Hello there, how are you? My boat is blue.";
/* A line that keeps its child busy for a while (about 40 s of speech),
 * so that a signal sent to the child right after it starts finds it
 * still at work even on a loaded machine. */
#define TEN_WORDS "The boat is blue and the sky above it is grey. "
static const char *busy_line = TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS TEN_WORDS
    TEN_WORDS TEN_WORDS TEN_WORDS;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

static int synth(const char *text, fg_utterance *u) {
    char err[512];
    int rc = fg_espeak_synth(text, "en-us", 175, 50, u, err, sizeof err);
    if (rc) fprintf(stderr, "synthesis of \"%.40s\": %s\n", text, err);
    return rc;
}

static int same_utterance(const fg_utterance *a, const fg_utterance *b) {
    if (a->count != b->count || a->sample_count != b->sample_count || a->sample_rate != b->sample_rate) return 0;
    for (size_t i = 0; i < a->count; i++)
        if (strcmp(a->phonemes[i].symbol, b->phonemes[i].symbol) || a->phonemes[i].start != b->phonemes[i].start ||
            a->phonemes[i].end != b->phonemes[i].end || a->phonemes[i].word != b->phonemes[i].word)
            return 0;
    return memcmp(a->samples, b->samples, a->sample_count * sizeof *a->samples) == 0;
}

/* The parent pid of pid from /proc (-1 if it is gone). */
static pid_t parent_of(pid_t pid) {
    char path[64], buf[512];
    snprintf(path, sizeof path, "/proc/%ld/stat", (long)pid);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    const char *close_paren = strrchr(buf, ')');
    char state;
    long ppid;
    if (!close_paren || sscanf(close_paren + 1, " %c %ld", &state, &ppid) != 2) return -1;
    return state == 'Z' ? -1 : (pid_t)ppid;
}

/* A job started ahead, with the library loaded: the server's child. */
static fg_espeak_job *begin(const char *text) {
    char err[512];
    fg_espeak_job *job = fg_espeak_begin(text, "en-us", 175, 50, err, sizeof err);
    if (!job) fprintf(stderr, "begin: %s\n", err);
    return job;
}

/* Byte for byte what a child forked from this process gives, and the
 * child of a server call is this process's own. */
static void test_same(void) {
    fg_utterance direct, served, again;
    fg_espeak_server_enable(0);
    REQUIRE(synth(line, &direct) == 0);
    CHECK(fg_espeak_server_pid() == 0, "a call with the server off started one");
    fg_espeak_server_enable(1);
    REQUIRE(synth(line, &served) == 0);
    pid_t server = fg_espeak_server_pid();
    CHECK(server > 0, "no server after a call with the library loaded");
    CHECK(parent_of(server) == getpid());
    CHECK(same_utterance(&direct, &served), "the server's child gave other output");
    fg_utterance c;
    REQUIRE(synth("Guten Tag, wie geht es?", &c) == 0); /* another line between: no state carried */
    fg_utterance_free(&c);
    REQUIRE(synth(line, &again) == 0);
    CHECK(same_utterance(&direct, &again));
    fg_espeak_job *job = begin(line);
    REQUIRE(job);
    pid_t kid = fg_espeak_job_pid(job);
    CHECK(kid > 0 && parent_of(kid) == getpid(), "the server's child is not this process's");
    char err[512];
    fg_utterance j;
    CHECK(fg_espeak_finish_into(job, NULL, NULL, &j, err, sizeof err) == 0, "%s", err);
    CHECK(same_utterance(&direct, &j));
    fg_utterance_free(&j);
    fg_espeak_job_free(job);
    CHECK(fg_espeak_server_pid() == server, "one server for every call");
    fg_utterance_free(&direct);
    /* The server initialises espeak-ng once: a child of it gives what a
     * child that initialises the library itself gives, in any voice, at
     * any rate and pitch, whatever went before. */
    static const struct {
        const char *text, *voice;
        int rate, pitch;
    } lines[] = {{"The old captain walked slowly down to the harbour.", "en-us", 175, 50},
                 {"Guten Tag, wie geht es Ihnen heute?", "de", 150, 40},
                 {"Bonjour, je suis très content de vous voir.", "fr", 200, 60},
                 {"Yes. No. Maybe, if the weather holds.", "en-gb", 120, 70},
                 /* more voices than the server keeps voice servers for */
                 {"¿Dónde está la biblioteca, por favor?", "es", 180, 50},
                 {"Buongiorno, come stai oggi?", "it", 160, 55}};
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
            fg_utterance mine, theirs;
            char e1[512], e2[512];
            fg_espeak_server_enable(0);
            int r1 =
                fg_espeak_synth(lines[i].text, lines[i].voice, lines[i].rate, lines[i].pitch, &mine, e1, sizeof e1);
            fg_espeak_server_enable(1);
            int r2 =
                fg_espeak_synth(lines[i].text, lines[i].voice, lines[i].rate, lines[i].pitch, &theirs, e2, sizeof e2);
            CHECK(r1 == 0 && r2 == 0, "%s: %s / %s", lines[i].voice, r1 ? e1 : "", r2 ? e2 : "");
            if (r1 == 0 && r2 == 0)
                CHECK(same_utterance(&mine, &theirs), "%s, pass %d: the server's child gave other output",
                      lines[i].voice, pass);
            if (r1 == 0) fg_utterance_free(&mine);
            if (r2 == 0) fg_utterance_free(&theirs);
        }
    CHECK(fg_espeak_server_pid() == server, "one server for every call");
    /* The first voices have a voice server each, the others none. */
    pid_t voices[FG_ESPEAK_VOICE_SERVERS];
    int nv = fg_espeak_server_voices(voices, FG_ESPEAK_VOICE_SERVERS);
    CHECK(nv == FG_ESPEAK_VOICE_SERVERS, "%d voice servers", nv);
    for (int i = 0; i < nv && i < FG_ESPEAK_VOICE_SERVERS; i++) CHECK(parent_of(voices[i]) == getpid());
    /* A voice server that dies: its voice's lines are as before. */
    if (nv > 0) {
        kill(voices[0], SIGKILL);
        for (int tries = 0; tries < 200 && parent_of(voices[0]) == getpid(); tries++) usleep(5000);
        fg_utterance after;
        REQUIRE(synth(line, &after) == 0);
        CHECK(same_utterance(&served, &after), "after its voice server died, the line changed");
        fg_utterance_free(&after);
    }
    fg_utterance_free(&served);
    fg_utterance_free(&again);
}

/* Minor faults while writing every page of buf once. */
static long faults_writing(char *buf, size_t bytes) {
    struct rusage a, b;
    getrusage(RUSAGE_SELF, &a);
    long pg = sysconf(_SC_PAGESIZE);
    for (size_t i = 0; i < bytes; i += (size_t)pg) buf[i]++;
    getrusage(RUSAGE_SELF, &b);
    return b.ru_minflt - a.ru_minflt;
}

/* The point of the server: a call no longer write-protects the process's
 * memory.  The process grows after its first call (as a batch worker
 * does); then every later call used to cost one copy-on-write fault per
 * page the process writes next. */
static void test_no_copy_on_write(void) {
    fg_utterance u;
    REQUIRE(synth("Hi.", &u) == 0); /* the library loaded, the server started */
    fg_utterance_free(&u);
    size_t bytes = (size_t)64 << 20;
    long pages = (long)(bytes / (size_t)sysconf(_SC_PAGESIZE));
    char *heap = malloc(bytes);
    REQUIRE(heap);
    memset(heap, 1, bytes);
    long worst = 0;
    for (int i = 0; i < 3; i++) {
        REQUIRE(synth(line, &u) == 0);
        fg_utterance_free(&u);
        long f = faults_writing(heap, bytes);
        if (f > worst) worst = f;
    }
    printf("no copy-on-write: at most %ld faults writing %ld pages after a call\n", worst, pages);
    CHECK(worst < pages / 10, "%ld faults writing %ld pages: the call forked this process", worst, pages);
    free(heap);
}

/* Through the server (started first): begin busy_line, send its child
 * sig, and collect it.  The call's result; *kid its child, err its
 * message, *took how long collecting took. */
static int call_signalled(int sig, pid_t *kid, char *err, size_t errlen, double *took) {
    fg_utterance u;
    REQUIRE(synth("Hi.", &u) == 0);
    fg_utterance_free(&u);
    REQUIRE(fg_espeak_server_pid() > 0);
    fg_espeak_job *job = begin(busy_line);
    REQUIRE(job);
    *kid = fg_espeak_job_pid(job);
    REQUIRE(*kid > 0);
    CHECK(kill(*kid, sig) == 0);
    double t0 = now_s();
    int rc = fg_espeak_finish_into(job, NULL, NULL, &u, err, errlen);
    *took = now_s() - t0;
    fg_espeak_job_free(job);
    return rc;
}

/* A child that overruns its deadline (stopped here, so that it cannot
 * finish) is killed and reaped: the call fails with the deadline's
 * message, and the server that started it is replaced. */
static void test_overrun(void) {
    fg_utterance u;
    REQUIRE(synth("Hi.", &u) == 0);
    fg_utterance_free(&u);
    pid_t server = fg_espeak_server_pid(), kid;
    char err[512];
    double took;
    CHECK(call_signalled(SIGSTOP, &kid, err, sizeof err, &took) == FG_EINVAL);
    CHECK_CONTAINS(err, "did not finish in time");
    CHECK(took > 5 && took < 20, "the deadline came after %.1f s", took);
    CHECK(kill(kid, 0) != 0 && errno == ESRCH, "the stopped child %ld is still there", (long)kid);
    CHECK(fg_espeak_server_pid() == 0, "the server of an overrunning child was kept");
    CHECK(waitpid(server, NULL, WNOHANG) < 0 && errno == ECHILD, "the dropped server was not reaped");
    CHECK(synth("Hi.", &u) == 0);
    fg_utterance_free(&u);
    CHECK(fg_espeak_server_pid() > 0 && fg_espeak_server_pid() != server);
}

/* A child that dies of a signal is reported with it at once: the server
 * kept no copy of the call's pipes (their reader sees EOF when the child
 * dies, not at the deadline).  SIGTERM, not SIGSEGV: under ASan the
 * child would catch a SIGSEGV and exit 1. */
static void test_crash(void) {
    pid_t kid;
    char err[512];
    double took;
    CHECK(call_signalled(SIGTERM, &kid, err, sizeof err, &took) == FG_EINTERNAL);
    CHECK_CONTAINS(err, "the synthesis process failed (signal 15)");
    CHECK(took < 5, "the crash was reported after %.1f s", took);
}

/* Calls from several threads at once, each giving what one call alone
 * gives, through one server that they race to start. */
enum { THREADS = 4, CALLS = 3 };
static const char *thread_lines[THREADS] = {"The first thread speaks this line.", "A second line, from another thread.",
                                            "Number three says something else.", "And the fourth one ends it here."};
static fg_utterance expected[THREADS];
typedef struct thread_arg {
    int i, bad;
} thread_arg;

static void *thread_calls(void *p) {
    thread_arg *a = p;
    for (int k = 0; k < CALLS; k++) {
        fg_utterance u;
        if (synth(thread_lines[a->i], &u) != 0) {
            a->bad++;
            continue;
        }
        if (!same_utterance(&u, &expected[a->i])) a->bad++;
        fg_utterance_free(&u);
    }
    return NULL;
}

/* This process's live children (the server, once every call is done). */
static int count_children(void) {
    char path[64], buf[4096];
    snprintf(path, sizeof path, "/proc/self/task/%ld/children", (long)getpid());
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    int k = 0;
    for (char *t = strtok(buf, " \n"); t; t = strtok(NULL, " \n")) k++;
    return k;
}

static void test_threads(void) {
    fg_espeak_server_enable(0); /* the expected bytes from children forked here */
    for (int i = 0; i < THREADS; i++) REQUIRE(synth(thread_lines[i], &expected[i]) == 0);
    fg_espeak_server_enable(1); /* the threads race to start the server */
#ifdef __SANITIZE_ADDRESS__
    /* Not under ASan: this libasan does not lock its allocator around
     * fork, so a server forked while other threads allocate can keep a
     * lock held, and its children hang (they would be killed at their
     * deadline, the server replaced). */
    fg_utterance first;
    REQUIRE(synth("Hi.", &first) == 0);
    fg_utterance_free(&first);
#else
    REQUIRE(fg_espeak_server_pid() == 0);
#endif
    pthread_t th[THREADS];
    thread_arg args[THREADS];
    for (int i = 0; i < THREADS; i++) {
        args[i] = (thread_arg){i, 0};
        REQUIRE(pthread_create(&th[i], NULL, thread_calls, &args[i]) == 0);
    }
    for (int i = 0; i < THREADS; i++) {
        pthread_join(th[i], NULL);
        CHECK(args[i].bad == 0, "thread %d: %d of %d calls failed or differed", i, args[i].bad, CALLS);
    }
    pid_t server = fg_espeak_server_pid();
    CHECK(server > 0);
    int kids = count_children(), voices = fg_espeak_server_voices(NULL, 0),
        lines = fg_espeak_server_line_servers(NULL, 0);
    CHECK(voices >= 1 && kids == 1 + voices + lines,
          "%d processes left, not just the server, its %d voice server(s) and %d line server(s)", kids, voices, lines);
    for (int i = 0; i < THREADS; i++) fg_utterance_free(&expected[i]);
}

/* Reap what reaches this (sub)reaper until pids a and b have ended or
 * the time is up.  1 if both ended. */
static int reap_both(pid_t a, pid_t b, double seconds) {
    int left = 2;
    double until = now_s() + seconds;
    while (left && now_s() < until) {
        pid_t p = waitpid(-1, NULL, WNOHANG);
        if (p == a || p == b) left--;
        if (p <= 0) {
            struct timespec nap = {0, 20 * 1000000L};
            nanosleep(&nap, NULL);
        }
    }
    return left == 0;
}

/* A process killed with SIGKILL mid-call leaves neither its server nor
 * its child behind.  This process is their reaper once the process dies,
 * so that it sees them end. */
static void test_host_killed(void) {
    REQUIRE(prctl(PR_SET_CHILD_SUBREAPER, 1) == 0);
    int p[2];
    REQUIRE(pipe(p) == 0);
    pid_t host = fork();
    REQUIRE(host >= 0);
    if (host == 0) {
        close(p[0]);
        fg_utterance u;
        if (synth("Hi.", &u) != 0) _exit(2);
        fg_espeak_job *job = begin(line);
        pid_t ids[2] = {fg_espeak_server_pid(), fg_espeak_job_pid(job)};
        if (ids[1] > 0) kill(ids[1], SIGSTOP); /* mid-call for as long as it takes */
        if (write(p[1], ids, sizeof ids) != sizeof ids) _exit(3);
        for (;;) pause();
    }
    close(p[1]);
    pid_t ids[2] = {0, 0};
    CHECK(read(p[0], ids, sizeof ids) == sizeof ids);
    close(p[0]);
    REQUIRE(ids[0] > 0 && ids[1] > 0, "the host has no server (%ld) or no child (%ld)", (long)ids[0], (long)ids[1]);
    CHECK(parent_of(ids[0]) == host && parent_of(ids[1]) == host);
    CHECK(kill(host, SIGKILL) == 0);
    CHECK(waitpid(host, NULL, 0) == host);
    int ended = reap_both(ids[0], ids[1], 5.0);
    CHECK(ended, "server %ld (parent %ld) or child %ld (parent %ld) outlived its process", (long)ids[0],
          (long)parent_of(ids[0]), (long)ids[1], (long)parent_of(ids[1]));
    if (!ended) {
        kill(ids[0], SIGKILL);
        kill(ids[1], SIGKILL);
    }
}

/* A process forked from one with a server starts its own (its children
 * are its own), and the parent keeps using its server. */
static void test_forked_host(void) {
    fg_utterance mine;
    REQUIRE(synth(line, &mine) == 0);
    pid_t server = fg_espeak_server_pid();
    REQUIRE(server > 0);
    fflush(NULL);
    pid_t kid = fork();
    REQUIRE(kid >= 0);
    if (kid == 0) {
        int bad = 0;
        if (fg_espeak_server_pid() != 0) bad |= 1; /* the parent's is not this process's */
        fg_utterance u;
        if (synth(line, &u) != 0) bad |= 2;
        else if (!same_utterance(&u, &mine)) bad |= 4;
        pid_t own = fg_espeak_server_pid();
        if (own <= 0 || own == server || parent_of(own) != getpid()) bad |= 8;
        if (bad)
            fprintf(stderr, "forked host: failures %#x (server %ld, parent's %ld)\n", bad, (long)own, (long)server);
        _exit(bad);
    }
    int st = -1;
    CHECK(waitpid(kid, &st, 0) == kid);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0, "the forked process used its parent's server (status %#x)", st);
    fg_utterance u;
    CHECK(synth(line, &u) == 0);
    CHECK(same_utterance(&u, &mine));
    CHECK(fg_espeak_server_pid() == server, "the parent's server changed");
    fg_utterance_free(&u);
    fg_utterance_free(&mine);
}

/* The server killed while its child synthesizes: the call still gives
 * its result (the child is this process's), the dead server is reaped,
 * and the next call starts another. */
static void test_server_dies(void) {
    fg_utterance want;
    REQUIRE(synth(line, &want) == 0);
    pid_t server = fg_espeak_server_pid();
    REQUIRE(server > 0);
    fg_espeak_job *job = begin(line);
    REQUIRE(job);
    pid_t kid = fg_espeak_job_pid(job);
    REQUIRE(kid > 0);
    kill(kid, SIGSTOP); /* still mid-call when the server dies */
    CHECK(kill(server, SIGKILL) == 0);
    struct timespec nap = {0, 100 * 1000000L};
    nanosleep(&nap, NULL);
    kill(kid, SIGCONT);
    char err[512];
    fg_utterance got;
    double t0 = now_s();
    CHECK(fg_espeak_finish_into(job, NULL, NULL, &got, err, sizeof err) == 0, "%s", err);
    CHECK(now_s() - t0 < 5);
    CHECK(same_utterance(&want, &got));
    fg_utterance_free(&got);
    fg_espeak_job_free(job);
    fg_utterance next;
    CHECK(synth(line, &next) == 0);
    CHECK(same_utterance(&want, &next));
    fg_utterance_free(&next);
    pid_t again = fg_espeak_server_pid();
    CHECK(again > 0 && again != server, "no new server (%ld, was %ld)", (long)again, (long)server);
    CHECK(waitpid(server, NULL, WNOHANG) < 0 && errno == ECHILD, "the dead server was not reaped");
    fg_utterance_free(&want);
}

/* A server that does not answer (stopped here) holds a call up for
 * ANSWER_S (10 s) at most: then it is killed and reaped, the call forks
 * its child itself, and the next call starts another server. */
static void test_server_stuck(void) {
    fg_utterance want, got;
    REQUIRE(synth(line, &want) == 0);
    pid_t server = fg_espeak_server_pid();
    REQUIRE(server > 0);
    CHECK(kill(server, SIGSTOP) == 0);
    double t0 = now_s();
    CHECK(synth(line, &got) == 0);
    double took = now_s() - t0;
    CHECK(took > 5 && took < 20, "the call waited %.1f s for a stopped server", took);
    CHECK(same_utterance(&want, &got));
    fg_utterance_free(&got);
    CHECK(waitpid(server, NULL, WNOHANG) < 0 && errno == ECHILD, "the stopped server was not reaped");
    CHECK(synth(line, &got) == 0);
    pid_t again = fg_espeak_server_pid();
    CHECK(again > 0 && again != server, "no new server (%ld, was %ld)", (long)again, (long)server);
    fg_utterance_free(&got);
    fg_utterance_free(&want);
}

/* The server keeps no descriptor of the process: a pipe open when it
 * started gives EOF as soon as the process closes its write end. */
static void test_no_descriptors(void) {
    int p[2];
    REQUIRE(pipe(p) == 0);
    fg_utterance u;
    REQUIRE(synth("Hi.", &u) == 0); /* the server starts with the pipe open */
    fg_utterance_free(&u);
    REQUIRE(fg_espeak_server_pid() > 0);
    close(p[1]);
    struct pollfd pfd = {p[0], POLLIN, 0};
    char c;
    int eof = poll(&pfd, 1, 1000) == 1 && read(p[0], &c, 1) == 0;
    CHECK(eof, "the server holds the process's pipe open");
    close(p[0]);
}

/* ---- line servers ---------------------------------------------------- */

static const char *const varied[] = {
    "The old captain walked slowly down to the harbour before the sun went down.",
    "Hi.",
    "Yes? No! Maybe, if the weather holds; we shall see on Tuesday, the 3rd of May.",
    "My sister, who lives in Edinburgh, sent me 42 letters and a parcel.",
    "Quietly now.",
    "Unbelievable, said the engineer, as the bridge swayed in the wind over the river.",
};
#define VARIED (sizeof varied / sizeof *varied)

/* What a child forked from this process gives for each varied line. */
static void forked_answers(fg_utterance *want) {
    fg_espeak_server_enable(0);
    for (size_t i = 0; i < VARIED; i++) REQUIRE(synth(varied[i], &want[i]) == 0);
    fg_espeak_server_enable(1);
}

static int is_line_server(pid_t pid) {
    pid_t pids[FG_ESPEAK_VOICE_SERVERS * (1 + FG_ESPEAK_LINE_SERVER_STARTS)];
    int n = fg_espeak_server_line_servers(pids, (int)(sizeof pids / sizeof *pids));
    for (int i = 0; i < n; i++)
        if (pids[i] == pid) return 1;
    return 0;
}

/* One job begun and collected: its utterance, and the pid that answered. */
static int served_by(const char *text, fg_utterance *u, pid_t *pid) {
    char err[512];
    fg_espeak_job *job = begin(text);
    if (!job) return -1;
    *pid = fg_espeak_job_pid(job);
    int rc = fg_espeak_finish_into(job, NULL, NULL, u, err, sizeof err);
    if (rc) fprintf(stderr, "finish: %s\n", err);
    fg_espeak_job_free(job);
    return rc;
}

/* The line server answers line after line, in any order, each exactly as
 * a child forked for it would: it rewinds what a line leaves behind. */
static void test_line_server(void) {
    fg_utterance want[VARIED], got;
    forked_answers(want);
    pid_t first = 0;
    int by_line_server = 0, missed = 0;
    for (int pass = 0; pass < 3; pass++) {
        for (size_t k = 0; k < VARIED; k++) {
            size_t i = pass == 1 ? VARIED - 1 - k : pass == 2 ? (k * 5) % VARIED : k;
            pid_t pid;
            REQUIRE(served_by(varied[i], &got, &pid) == 0);
            CHECK(same_utterance(&want[i], &got), "pass %d, line %zu: not what a forked child gives", pass, i);
            fg_utterance_free(&got);
            if (is_line_server(pid)) {
                if (!first) first = pid;
                CHECK(pid == first, "another line server (%ld, was %ld)", (long)pid, (long)first);
                CHECK(parent_of(pid) == getpid(), "the line server is not this process's child");
                by_line_server++;
            } else if (first) {
                missed++;
            }
        }
    }
    if (FG_REWIND_AVAILABLE) {
        CHECK(by_line_server >= (int)(2 * VARIED), "%d of %d lines answered by the line server", by_line_server,
              (int)(3 * VARIED));
        /* Lines go to children until the line server has marked its
         * memory; after that only when it is late to say it is free (a
         * loaded machine can keep it off a core for a while). */
        CHECK(missed <= 3, "%d lines went to a child after the line server had answered", missed);
    } else {
        CHECK(by_line_server == 0 && fg_espeak_server_line_servers(NULL, 0) == 0, "a line server without rewinds");
    }
    for (size_t i = 0; i < VARIED; i++) fg_utterance_free(&want[i]);
}

/* Wait until the line server has answered a line (it marks first). */
static pid_t line_server_ready(void) {
    for (int tries = 0; tries < 50; tries++) {
        fg_utterance u;
        pid_t pid;
        REQUIRE(served_by("Ready?", &u, &pid) == 0);
        fg_utterance_free(&u);
        if (is_line_server(pid)) return pid;
    }
    return 0;
}

/* A job of text begun on the line server ls: begun again until ls takes
 * it (on a loaded machine it may be late to say it is free, and the
 * line then goes to a child); NULL if it never does. */
static fg_espeak_job *begin_on(pid_t ls, const char *text) {
    for (int tries = 0; tries < 50; tries++) {
        fg_espeak_job *job = begin(text);
        if (!job || fg_espeak_job_pid(job) == ls) return job;
        fg_espeak_job_free(job);
        usleep(20000);
    }
    return NULL;
}

/* Two lines at once: the line server takes one, a child the other; a
 * line abandoned half-way does not spoil the next ones; a line server
 * killed between lines costs nothing but its replacement. */
static void test_line_server_busy(void) {
    if (!FG_REWIND_AVAILABLE) return;
    fg_utterance want[VARIED], got;
    forked_answers(want);
    pid_t ls = line_server_ready();
    REQUIRE(ls > 0, "no line server answered");
    char err[512];
    fg_utterance want_busy;
    fg_espeak_server_enable(0);
    REQUIRE(synth(busy_line, &want_busy) == 0);
    fg_espeak_server_enable(1);
    /* A long line first, so that the second surely comes while it is said. */
    fg_espeak_job *a = begin_on(ls, busy_line);
    REQUIRE(a, "the line server never took a line");
    fg_espeak_job *b = begin(varied[3]);
    REQUIRE(b);
    pid_t pb = fg_espeak_job_pid(b);
    CHECK(pb != ls && !is_line_server(pb), "a line begun while the line server was busy went to %ld, line server %ld",
          (long)pb, (long)ls);
    fg_utterance ua, ub;
    CHECK(fg_espeak_finish_into(b, NULL, NULL, &ub, err, sizeof err) == 0, "%s", err);
    CHECK(fg_espeak_finish_into(a, NULL, NULL, &ua, err, sizeof err) == 0, "%s", err);
    CHECK(same_utterance(&want_busy, &ua) && same_utterance(&want[3], &ub));
    fg_utterance_free(&want_busy);
    fg_utterance_free(&ua);
    fg_utterance_free(&ub);
    fg_espeak_job_free(a);
    fg_espeak_job_free(b);

    /* Abandoned: freed before it is collected.  The line server finds
     * nobody reading, stops, rewinds and answers the next lines. */
    fg_espeak_job *gone = begin_on(ls, busy_line);
    REQUIRE(gone, "the line server never took a line");
    fg_espeak_job_free(gone);
    pid_t again = line_server_ready();
    CHECK(again == ls, "another line server after a line was given up (%ld, was %ld)", (long)again, (long)ls);
    for (size_t i = 0; i < VARIED; i++) {
        pid_t pid;
        REQUIRE(served_by(varied[i], &got, &pid) == 0);
        CHECK(same_utterance(&want[i], &got), "line %zu after a line was given up", i);
        fg_utterance_free(&got);
    }

    /* Killed between lines, from outside: the next line still comes. */
    if (again > 0) {
        CHECK(kill(again, SIGKILL) == 0);
        for (int tries = 0; tries < 200 && parent_of(again) == getpid(); tries++) usleep(5000);
        pid_t pid;
        REQUIRE(served_by(varied[2], &got, &pid) == 0);
        CHECK(same_utterance(&want[2], &got), "the line after its line server was killed");
        fg_utterance_free(&got);
    }
    for (size_t i = 0; i < VARIED; i++) fg_utterance_free(&want[i]);
}

/* A server started from a thread other than the main one, whose line
 * server allocates from that thread's malloc arena rather than the main
 * one: it answers line after line, the same process throughout, each
 * line as a child gives.  (Whether the arena has to grow while a line is
 * said depends on its state; bench_editor_eval's did.) */
static void *thread_lines_fn(void *arg) {
    int *bad = arg;
    fg_utterance want[VARIED], got;
    forked_answers(want);
    pid_t first = 0;
    int answered = 0;
    for (int pass = 0; pass < 3; pass++)
        for (size_t i = 0; i < VARIED; i++) {
            pid_t pid;
            if (served_by(varied[i], &got, &pid) != 0) {
                *bad = 1;
                continue;
            }
            if (!same_utterance(&want[i], &got)) *bad = 2;
            fg_utterance_free(&got);
            if (!is_line_server(pid)) continue;
            if (!first) first = pid;
            if (pid != first) *bad = 3; /* it exited: a rewind it could not do */
            answered++;
        }
    if (FG_REWIND_AVAILABLE && answered < (int)(2 * VARIED)) *bad = 4;
    for (size_t i = 0; i < VARIED; i++) fg_utterance_free(&want[i]);
    return NULL;
}

static void test_line_server_thread(void) {
    pthread_t th;
    int bad = 0;
    REQUIRE(pthread_create(&th, NULL, thread_lines_fn, &bad) == 0);
    pthread_join(th, NULL);
    CHECK(bad == 0, "from a thread: %s",
          bad == 1   ? "a line failed"
          : bad == 2 ? "a line differed from a forked child's"
          : bad == 3 ? "another line server answered: the first exited"
                     : "too few lines answered by the line server");
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s TEST\n", argv[0]);
        return 2;
    }
    const char *t = argv[1];
    if (!strcmp(t, "same")) test_same();
    else if (!strcmp(t, "no_copy_on_write")) test_no_copy_on_write();
    else if (!strcmp(t, "overrun")) test_overrun();
    else if (!strcmp(t, "crash")) test_crash();
    else if (!strcmp(t, "threads")) test_threads();
    else if (!strcmp(t, "host_killed")) test_host_killed();
    else if (!strcmp(t, "forked_host")) test_forked_host();
    else if (!strcmp(t, "server_dies")) test_server_dies();
    else if (!strcmp(t, "server_stuck")) test_server_stuck();
    else if (!strcmp(t, "no_descriptors")) test_no_descriptors();
    else if (!strcmp(t, "line_server")) test_line_server();
    else if (!strcmp(t, "line_server_busy")) test_line_server_busy();
    else if (!strcmp(t, "line_server_thread")) test_line_server_thread();
    else {
        fprintf(stderr, "unknown test %s\n", t);
        return 2;
    }
    TEST_DONE();
}
