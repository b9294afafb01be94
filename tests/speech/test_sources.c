/* Speech sources: espeak-ng (determinism, coverage, errors, a second
 * language), Flite, recorded lines (every alignment format round-trips;
 * fixtures; errors with file:line), and mouth opening on a probed line. */
#define _POSIX_C_SOURCE 200809L /* pipe, poll, pthreads, nanosleep */
#include "fg_capture_layout.h"
#include "fg_flite.h"
#include "fg_recorded.h"
#include "fg_speech.h"
#include "fg_check.h"

#include "fg_espeak_lib.h"
#include "fg_espeak_voices.h"
#include "fg_files.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <math.h>
#include <sndfile.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *data_dir, *work_dir;
static int words_known = 1; /* Rhubarb cues carry no words */

static char *path_in(const char *dir, const char *name) {
    static char buf[4][1536];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* Phonemes cover [0, T] exactly: no gaps, no overlaps, T = audio length. */
static void check_coverage(const fg_utterance *u, const char *what) {
    CHECK(u->count > 0);
    if (!u->count) return;
    CHECK(u->phonemes[0].start == 0.0);
    for (size_t i = 1; i < u->count; i++) {
        if (u->phonemes[i].start != u->phonemes[i - 1].end || u->phonemes[i].end < u->phonemes[i].start) {
            fprintf(stderr, "%s: phoneme %zu [%g, %g] after [%g, %g]\n", what, i, u->phonemes[i].start,
                    u->phonemes[i].end, u->phonemes[i - 1].start, u->phonemes[i - 1].end);
            fg_check_failures++;
        }
    }
    CHECK(u->phonemes[u->count - 1].end == u->duration);
    if (u->sample_rate > 0) CHECK_NEAR(u->duration, (double)u->sample_count / u->sample_rate, 1e-12);
    for (size_t i = 0; i < u->count; i++) {
        fg_ipa_info in;
        fg_ipa_classify(u->phonemes[i].symbol, &in);
        if (u->phonemes[i].cls == FG_PH_PAUSE) CHECK(u->phonemes[i].word == -1);
        else if (words_known) CHECK(u->phonemes[i].word >= 0);
    }
}

static void dump(const fg_utterance *u) {
    for (size_t i = 0; i < u->count; i++)
        printf("  %-6s %.4f-%.4f class %d word %d\n", u->phonemes[i].symbol, u->phonemes[i].start, u->phonemes[i].end,
               u->phonemes[i].cls, u->phonemes[i].word);
}

static const char *line = "Hello there, how are you? My boat is blue.";

static void test_espeak_determinism(void) {
    fg_utterance a, b;
    char err[512];
    CHECK(fg_espeak_synth(line, "en-us", 175, 50, &a, err, sizeof err) == 0);
    CHECK(fg_espeak_synth(line, "en-us", 175, 50, &b, err, sizeof err) == 0);
    CHECK(a.count == b.count && a.sample_count == b.sample_count && a.count > 10);
    if (a.count == b.count)
        for (size_t i = 0; i < a.count; i++) {
            CHECK_STR(a.phonemes[i].symbol, b.phonemes[i].symbol);
            CHECK(a.phonemes[i].start == b.phonemes[i].start && a.phonemes[i].end == b.phonemes[i].end);
            CHECK(a.phonemes[i].cls == b.phonemes[i].cls && a.phonemes[i].word == b.phonemes[i].word);
        }
    if (a.sample_count == b.sample_count) CHECK(memcmp(a.samples, b.samples, a.sample_count * sizeof(float)) == 0);
    /* A different line in between must not change the state of the next. */
    fg_utterance c;
    CHECK(fg_espeak_synth("Guten Tag.", "de", 300, 10, &c, err, sizeof err) == 0);
    fg_utterance_free(&c);
    CHECK(fg_espeak_synth(line, "en-us", 175, 50, &c, err, sizeof err) == 0);
    CHECK(c.sample_count == a.sample_count && memcmp(c.samples, a.samples, a.sample_count * sizeof(float)) == 0);
    fg_utterance_free(&a);
    fg_utterance_free(&b);
    fg_utterance_free(&c);
}

/* A synthesis started ahead (fg_espeak_begin, what fg.tts.espeak's start
 * does) in a process that has not loaded libespeak-ng: its child loads
 * the library, this process never does, and the result is
 * fg_espeak_synth's to the sample.  A job never collected is stopped
 * (its child reaped); the library missing is reported by the collect. */
static void test_espeak_begin(void) {
    char err[512];
    REQUIRE(fg_espeak_lib_loaded() == NULL, "this test must run before anything loads libespeak-ng");
    fg_espeak_job *job = fg_espeak_begin(line, "en-us", 175, 50, err, sizeof err);
    REQUIRE(job != NULL, "%s", err);
    fg_espeak_job *dropped = fg_espeak_begin("Nobody waits for this one.", "en-us", 175, 50, err, sizeof err);
    CHECK(dropped != NULL, "%s", err);
    fg_espeak_job_free(dropped);
    fg_utterance a, b;
    CHECK(fg_espeak_finish_into(job, NULL, NULL, &a, err, sizeof err) == 0, "%s", err);
    CHECK(fg_espeak_finish_into(job, NULL, NULL, &b, err, sizeof err) != 0); /* once per job */
    fg_espeak_job_free(job);
    CHECK(fg_espeak_lib_loaded() == NULL, "the parent loaded libespeak-ng for a synthesis started ahead");
    CHECK(waitpid(-1, NULL, WNOHANG) < 0 && errno == ECHILD, "a synthesis child was left unreaped");
    CHECK(fg_espeak_synth(line, "en-us", 175, 50, &b, err, sizeof err) == 0, "%s", err);
    CHECK(a.count == b.count && a.sample_count == b.sample_count && a.sample_rate == b.sample_rate && a.count > 10);
    for (size_t i = 0; a.count == b.count && i < a.count; i++) {
        CHECK_STR(a.phonemes[i].symbol, b.phonemes[i].symbol);
        CHECK(a.phonemes[i].start == b.phonemes[i].start && a.phonemes[i].end == b.phonemes[i].end);
        CHECK(a.phonemes[i].word == b.phonemes[i].word);
    }
    if (a.sample_count == b.sample_count) CHECK(memcmp(a.samples, b.samples, a.sample_count * sizeof(float)) == 0);
    CHECK_STR(a.language, b.language);
    fg_utterance_free(&a);
    fg_utterance_free(&b);
    /* Refused before any child starts, with fg_espeak_synth's messages. */
    CHECK(fg_espeak_begin("  ", "en-us", 175, 50, err, sizeof err) == NULL);
    CHECK_CONTAINS(err, "text is empty");
    CHECK(fg_espeak_begin(line, "../../etc/passwd", 175, 50, err, sizeof err) == NULL);
    CHECK(fg_espeak_begin(line, "en-us", 20, 50, err, sizeof err) == NULL);
    CHECK_CONTAINS(err, "out of range");
}

/* In a process of its own (the library must not be loaded yet): the
 * child that loads it reports a missing one with the loader's message. */
static void test_espeak_begin_no_library(void) {
    char err[512];
    setenv("FG_ESPEAK_LIBRARY", "libfg-no-such-espeak.so.1", 1);
    fg_espeak_job *job = fg_espeak_begin(line, "en-us", 175, 50, err, sizeof err);
    REQUIRE(job != NULL, "%s", err);
    fg_utterance u;
    CHECK(fg_espeak_finish_into(job, NULL, NULL, &u, err, sizeof err) == FG_EINTERNAL);
    CHECK_CONTAINS(err, "cannot load libfg-no-such-espeak.so.1");
    fg_espeak_job_free(job);
}

/* A line longer than the samples pipe holds (~23 s): the samples the
 * child keeps while the parent waits arrive too, in order, exactly what
 * `espeak-ng -w` writes. */
static void test_espeak_long_line(void) {
    char text[4096] = "";
    for (int i = 0; i < 12; i++)
        strcat(text, "We will meet at the big blue boat at nine, and then we can talk about the weather. ");
    fg_utterance u;
    char err[512], wav[1100], cmd[6000];
    CHECK(fg_espeak_synth(text, "en-us", 175, 50, &u, err, sizeof err) == 0);
    printf("long line: %.1f s, %zu samples, %zu phonemes\n", u.duration, u.sample_count, u.count);
    CHECK(u.duration > 30.0);
    check_coverage(&u, "espeak long line");
    snprintf(wav, sizeof wav, "%s/long_cli.wav", work_dir);
    snprintf(cmd, sizeof cmd, "espeak-ng -v en-us -s 175 -p 50 -w '%s' '%s'", wav, text);
    CHECK(system(cmd) == 0);
    SF_INFO info;
    memset(&info, 0, sizeof info);
    SNDFILE *f = sf_open(wav, SFM_READ, &info);
    CHECK(f != NULL);
    if (f) {
        size_t n = (size_t)info.frames;
        short *pcm = malloc((n ? n : 1) * sizeof *pcm);
        CHECK(pcm && sf_readf_short(f, pcm, info.frames) == info.frames);
        sf_close(f);
        /* espeak-ng starts "We" at sample 0: ours has 50 ms of silence first */
        size_t lead = (size_t)lround(0.05 * u.sample_rate);
        CHECK(n + lead == u.sample_count);
        size_t bad = 0;
        for (size_t i = 0; i < lead && i < u.sample_count; i++) bad += u.samples[i] != 0.0f;
        for (size_t i = 0; pcm && i < n && lead + i < u.sample_count; i++)
            bad += lroundf(u.samples[lead + i] * 32768.0f) != pcm[i];
        CHECK(bad == 0);
        free(pcm);
    }
    fg_utterance_free(&u);
}

/* A synthesis child must hold no descriptor but its own pipes: one it
 * inherited from another thread's pipe (db simulate synthesizes two lines
 * at once) would keep that pipe open after its own child died.  Here the
 * "other pipe" is the test's: its write end is closed while a long line is
 * being synthesized, and its reader must see EOF at once, not when the
 * synthesis child exits. */
typedef struct long_synth {
    const char *text;
    volatile int done;
    int rc;
} long_synth;

static void *long_synth_run(void *arg) {
    long_synth *q = arg;
    fg_utterance u;
    char err[512];
    q->rc = fg_espeak_synth(q->text, "en-us", 175, 50, &u, err, sizeof err);
    if (q->rc == 0) fg_utterance_free(&u);
    else fprintf(stderr, "long line: %s\n", err);
    q->done = 1;
    return NULL;
}

static void test_espeak_concurrent_forks(void) {
    fg_utterance u;
    char err[512];
    CHECK(fg_espeak_synth("Hi.", "en-us", 175, 50, &u, err, sizeof err) == 0); /* the library loaded */
    fg_utterance_free(&u);
    static char text[12000];
    text[0] = 0;
    for (int i = 0; i < 60; i++) strcat(text, "We will meet at the big blue boat at nine, and then we can talk. ");
    int inconclusive = 0;
    for (int round = 0; round < 3; round++) {
        int p[2];
        CHECK(pipe(p) == 0);
        long_synth q = {text, 0, -1};
        pthread_t th;
        CHECK(pthread_create(&th, NULL, long_synth_run, &q) == 0);
        struct timespec nap = {0, 150 * 1000000L}; /* the synthesis child has forked by then */
        nanosleep(&nap, NULL);
        close(p[1]);
        struct pollfd pfd = {p[0], POLLIN, 0};
        int pr = poll(&pfd, 1, 300);
        char c;
        int eof = pr == 1 && read(p[0], &c, 1) == 0;
        int busy = !q.done; /* the child was still running: EOF came from closing, not its exit */
        pthread_join(th, NULL);
        close(p[0]);
        CHECK(q.rc == 0);
        if (!busy) {
            inconclusive++;
            continue;
        }
        if (!eof) fprintf(stderr, "round %d: the synthesis child kept the test's pipe open\n", round);
        CHECK(eof);
    }
    printf("concurrent forks: %d of 3 rounds finished too soon to tell\n", inconclusive);
    CHECK(inconclusive < 3);
}

static void test_espeak_coverage(void) {
    fg_utterance u;
    char err[512];
    CHECK(fg_espeak_synth(line, "en-us", 175, 50, &u, err, sizeof err) == 0);
    dump(&u);
    check_coverage(&u, "espeak");
    CHECK(u.sample_rate == 22050);
    CHECK_STR(u.language, "en-us");
    /* Pauses at the start, the end and at the comma and question mark. */
    CHECK(u.phonemes[0].cls == FG_PH_PAUSE);
    CHECK(u.phonemes[u.count - 1].cls == FG_PH_PAUSE);
    int mid_pauses = 0, maxword = -1, diph = 0, h = 0;
    for (size_t i = 1; i + 1 < u.count; i++) {
        const fg_phoneme *p = &u.phonemes[i];
        if (p->cls == FG_PH_PAUSE && p->end - p->start > 0.05) mid_pauses++;
        CHECK(!(p->cls == FG_PH_PAUSE && u.phonemes[i - 1].cls == FG_PH_PAUSE)); /* merged */
        if (p->word > maxword) {
            CHECK(p->word == maxword + 1 || maxword == -1);
            maxword = p->word;
        }
        if (p->cls == FG_PH_DIPHTHONG) diph++;
        if (p->cls == FG_PH_H) h++;
        CHECK(strstr(p->symbol, "\xe2\x80\x8d") == NULL); /* U+200D stripped */
        fg_ipa_info in;
        fg_ipa_classify(p->symbol, &in);
        if (!in.known) {
            fprintf(stderr, "unknown espeak symbol \"%s\"\n", p->symbol);
            fg_check_failures++;
        }
    }
    CHECK(mid_pauses == 2);
    CHECK(maxword == 8); /* nine words */
    CHECK(diph >= 3);    /* oʊ, aʊ, aɪ, oʊ */
    CHECK(h == 2);       /* hello, how */
    /* A faster rate gives a shorter line. */
    fg_utterance f;
    CHECK(fg_espeak_synth(line, "en-us", 350, 50, &f, err, sizeof err) == 0);
    CHECK(f.duration < 0.7 * u.duration);
    check_coverage(&f, "espeak fast");
    fg_utterance_free(&f);
    fg_utterance_free(&u);
}

static void test_espeak_errors(void) {
    fg_utterance u;
    char err[512];
    CHECK(fg_espeak_synth("", "en-us", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "text is empty");
    CHECK(fg_espeak_synth(" \n\t ", "en-us", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "text is empty");
    CHECK(fg_espeak_synth(NULL, "en-us", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK(fg_espeak_synth("Hello.", "xx-notavoice", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "unknown voice \"xx-notavoice\"");
    CHECK(fg_espeak_check_voice("xx-notavoice", err, sizeof err) == FG_EINVAL);
    CHECK(fg_espeak_check_voice("de", err, sizeof err) == FG_OK);
    CHECK(fg_espeak_synth("Hello.", "en-us", 20, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "rate 20");
    /* 100,000 characters: a clear error, at once. */
    size_t n = 100000;
    char *big = malloc(n + 1);
    for (size_t i = 0; i < n; i++) big[i] = "hello world. "[i % 13];
    big[n] = 0;
    clock_t t0 = clock();
    CHECK(fg_espeak_synth(big, "en-us", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "text is 100000 bytes long; the limit is 16384");
    CHECK(fg_flite_synth(big, "slt", &u, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "limit is 16384");
    CHECK((double)(clock() - t0) / CLOCKS_PER_SEC < 0.5);
    free(big);
    /* After errors the engine still works. */
    CHECK(fg_espeak_synth("Hi.", "en-us", 175, 50, &u, err, sizeof err) == 0);
    fg_utterance_free(&u);
}

static char *dupstr(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* espeak-ng's own answer for each name: one child runs SetVoiceByName on
 * every name and writes '1' (accepted) or '0' per name. */
static char *strndup_(const char *s, size_t n) {
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = 0;
    }
    return d;
}

/* The n one-byte answers child pid writes into the pipe fds (its write
 * end closed here), as a string; *k of them came before it stopped, *st
 * is its wait status. */
static char *child_answers(pid_t pid, int fds[2], size_t n, size_t *k, int *st) {
    close(fds[1]);
    char *got = calloc(n + 1, 1);
    *k = 0;
    while (got && *k < n) {
        ssize_t r = read(fds[0], got + *k, n - *k);
        if (r <= 0) break;
        *k += (size_t)r;
    }
    close(fds[0]);
    waitpid(pid, st, 0);
    return got;
}

static char *espeak_accepts(const char *const *names, size_t n) {
    char err[512];
    const fg_espeak_api *es = fg_espeak_lib(err, sizeof err);
    CHECK(es != NULL);
    if (!es) {
        fprintf(stderr, "%s\n", err);
        return NULL;
    }
    int fds[2];
    if (pipe(fds) != 0) return NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        FILE *null = freopen("/dev/null", "w", stderr); /* espeak-ng's complaints */
        (void)null;
        es->Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL, espeakINITIALIZE_DONT_EXIT);
        for (size_t i = 0; i < n; i++) {
            char c = fg_espeak_select_voice(es, names[i]) == EE_OK ? '1' : '0'; /* as `espeak-ng -v` */
            if (write(fds[1], &c, 1) != 1) _exit(1);
        }
        _exit(0);
    }
    int st;
    size_t k;
    char *got = child_answers(pid, fds, n, &k, &st);
    if (k != n)
        fprintf(stderr, "espeak-ng stopped after %zu of %zu names (status %d), at \"%s\"\n", k, n, st,
                k < n ? names[k] : "");
    CHECK(k == n);
    return got;
}

/* The voice list cached in dir (espeak-voices-*.txt), or NULL. */
static char *cached_list(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return NULL;
    char *text = NULL;
    for (struct dirent *e; !text && (e = readdir(d));) {
        if (strncmp(e->d_name, "espeak-voices-", 14) != 0) continue;
        FILE *f = fopen(path_in(dir, e->d_name), "rb");
        if (!f) continue;
        text = calloc(1 << 20, 1);
        if (text && fread(text, 1, (1 << 20) - 1, f) == 0) {
            free(text);
            text = NULL;
        }
        fclose(f);
    }
    closedir(d);
    return text;
}

/* fg_espeak_voice_known (no espeak-ng: the cached list and the data
 * files) against espeak_SetVoiceByName itself, on tricky names and on the
 * name, identifier and last identifier part of every voice espeak-ng
 * lists, as written and in upper case, with and without a variant. */
static void test_espeak_voices(void) {
    char dir[1024], err[512];
    snprintf(dir, sizeof dir, "%s/voice_cache", work_dir);
    mkdir(dir, 0755);
    char *old = cached_list(dir);
    if (old) { /* start from nothing: the list is made, then read */
        DIR *d = opendir(dir);
        for (struct dirent *e; d && (e = readdir(d));)
            if (e->d_name[0] != '.') remove(path_in(dir, e->d_name));
        if (d) closedir(d);
        free(old);
    }
    static const char *const tricky[] = {
        "en-us", "EN-US", "en", "de", "es", "fr", "es-419", "en-gb-x-rp", "gmw/en-US", "gmw/en-us", "GMW/EN-US",
        "en-us+f3", "En-Us+F3", "en-us+nonexistent", "en-us+", "en-us+++", "gmw/en-us+f3", "en+klatt",
        "English (America)", "German", "english", "f3", "Alex", "!v/f3", "!v/Alex", "!v/alex", "!v", "mb", "mb/mb-en1",
        "mb-en1", "gmw", "gmw/", "aav", ".", "..", "../phontab", "voices", "lang", "lang/gmw/en-US",
        "../lang/gmw/en-US", "xx-nope", "xx-notavoice", "zz", "x", "nyc", "en-US-nyc", "en-us ", "  en", "+f3",
        "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", "en-us\xc3\xa9", "\xc3\x89N-US",
        /* languages, as `espeak-ng -v` takes them */
        "zh", "zh-cmn", "ZH-CMN", "zh-yue", "pt-br", "PT-BR", "pt-pt", "en-uk", "en-zz", "pt-zz", "zh-xx", "zh-cmn-xx",
        "xx-yy", "en-", "-en", "de-ch+f3"};
    size_t nt = sizeof tricky / sizeof tricky[0];
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);
    char *list = cached_list(dir);
    CHECK(list != NULL);
    CHECK(list && strncmp(list, "facegraph espeak-ng voices 3\n", 29) == 0);
    CHECK(list && strstr(list, "\nalias zh\t") && strstr(list, "\nalias pt-br\t"));
    /* The languages espeak-ng takes for a voice ("espeak-ng -v zh"). */
    CHECK(fg_espeak_voice_known("zh", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_voice_known("zh-cmn", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_voice_known("pt-BR", dir, err, sizeof err) == FG_OK);
    /* Names from the list. */
    size_t cap = nt + 4096, n = 0;
    char **names = calloc(cap, sizeof *names);
    for (size_t i = 0; i < nt; i++) names[n++] = dupstr(tricky[i]);
    size_t voices = 0;
    for (char *line = list; line && *line && n + 8 < cap; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
        if (strncmp(line, "alias ", 6) == 0) { /* every language, as listed */
            char *tab = strchr(line, '\t');
            if (tab) names[n++] = strndup_(line + 6, (size_t)(tab - line - 6));
            continue;
        }
        if (strncmp(line, "voice ", 6) != 0) continue;
        char *id = strchr(line, '\t'), *name = id ? strchr(id + 1, '\t') : NULL,
             *end = name ? strchr(name, '\n') : NULL;
        if (!end) continue;
        voices++;
        /* MBROLA voices: espeak-ng tries to start mbrola for each; a few */
        if (strncmp(id + 1, "mb/", 3) == 0 && voices % 10 != 0) continue;
        char a[256], b[256];
        snprintf(a, sizeof a, "%.*s", (int)(name - id - 1), id + 1);
        snprintf(b, sizeof b, "%.*s", (int)(end - name - 1), name + 1);
        const char *slash = strrchr(a, '/');
        const char *forms[] = {a, b, slash ? slash + 1 : a};
        for (int f = 0; f < 3; f++) {
            char up[300], var[300];
            snprintf(up, sizeof up, "%s", forms[f]);
            for (char *c = up; *c; c++)
                if (*c >= 'a' && *c <= 'z') *c = (char)(*c - 'a' + 'A');
            snprintf(var, sizeof var, "%s+m3", forms[f]);
            /* every form as written; every third voice also in upper case,
             * every eighth with a variant (espeak-ng is slow under ASan) */
            const char *add[3] = {forms[f], voices % 3 == 0 ? up : NULL, voices % 8 == 0 ? var : NULL};
            for (int j = 0; j < 3; j++) {
                int seen = !add[j];
                for (size_t i = 0; i < n && !seen; i++) seen = strcmp(names[i], add[j]) == 0;
                if (!seen) names[n++] = dupstr(add[j]);
            }
        }
    }
    printf("voices listed: %zu; names compared: %zu\n", voices, n);
    CHECK(voices > 100);
    char *want = espeak_accepts((const char *const *)names, n);
    size_t agree = 0, accepted = 0, strict = 0, refused_unspeakable = 0;
    for (size_t i = 0; want && i < n; i++) {
        int ours = fg_espeak_voice_known(names[i], dir, err, sizeof err);
        CHECK(ours == FG_OK || ours == FG_EINVAL);
        /* Names that could lead out of the voice folders ("..", "gmw/",
         * over-long) are refused whatever espeak-ng would do with them. */
        char why[512];
        int plain = fg_espeak_voice_name_ok(names[i], why, sizeof why) == FG_OK;
        /* A variant alone or a folder, which espeak-ng takes but cannot
         * speak, is refused as such (checked below by synthesis). */
        int unspeakable = ours == FG_EINVAL && plain && want[i] == '1' &&
                          (strstr(err, "is a voice variant, not a voice") || strstr(err, "is a folder of voices"));
        int theirs = want[i] == '1' && plain && !unspeakable;
        strict += want[i] == '1' && !plain;
        refused_unspeakable += unspeakable;
        accepted += theirs;
        if ((ours == FG_OK) == theirs) agree++;
        else
            fprintf(stderr, "voice \"%s\": espeak-ng %s it, we %s it\n", names[i], theirs ? "accepts" : "refuses",
                    ours == FG_OK ? "accept" : "refuse");
        if (ours == FG_EINVAL && plain && !unspeakable) CHECK_CONTAINS(err, "unknown voice");
        if (ours == FG_EINVAL && !plain) CHECK(strcmp(err, why) == 0);
    }
    printf("espeak-ng accepts %zu of them (and %zu we refuse by name, %zu as a variant or a folder); we agree on %zu "
           "of %zu\n",
           accepted, strict, refused_unspeakable, agree, n);
    CHECK(refused_unspeakable >= 6); /* "f3", "Alex", "!v/f3", "!v/Alex", "gmw", "mb" at least */
    CHECK(strict >= 4);              /* "..", "../phontab", "../lang/gmw/en-US", "gmw/" at least */
    CHECK(want && agree == n);
    CHECK(accepted > n / 3 && accepted < n);
    /* A few through fg_espeak_check_voice (a fresh espeak-ng per call). */
    for (size_t i = 0; i < nt; i += 7) {
        int a = fg_espeak_check_voice(tricky[i], err, sizeof err),
            b = fg_espeak_voice_known(tricky[i], dir, err, sizeof err);
        int unspeakable = b == FG_EINVAL && (strstr(err, "is a voice variant") || strstr(err, "is a folder of voices"));
        if ((a == FG_OK) != (b == FG_OK || unspeakable)) {
            fprintf(stderr, "check_voice disagrees on \"%s\"\n", tricky[i]);
            fg_check_failures++;
        }
    }
    /* What those refusals stand for: espeak-ng crashes on such a voice or
     * speaks it differently each time; with it after a voice, it speaks. */
    static const struct {
        const char *voice, *says;
    } unspeakable[] = {{"klatt", "is a voice variant, not a voice: put it after one (e.g. \"en-us+klatt\")"},
                       {"!v/Alex", "e.g. \"en-us+Alex\""},
                       {"gmw", "is a folder of voices, not a voice"}};
    for (size_t i = 0; i < sizeof unspeakable / sizeof unspeakable[0]; i++) {
        CHECK(fg_espeak_voice_known(unspeakable[i].voice, dir, err, sizeof err) == FG_EINVAL);
        CHECK_CONTAINS(err, unspeakable[i].says);
        fg_utterance a, b;
        int ra = fg_espeak_synth("Hello there.", unspeakable[i].voice, 175, 50, &a, err, sizeof err);
        int rb = fg_espeak_synth("Hello there.", unspeakable[i].voice, 175, 50, &b, err, sizeof err);
        int same = ra == FG_OK && rb == FG_OK && a.sample_count == b.sample_count &&
                   memcmp(a.samples, b.samples, a.sample_count * sizeof *a.samples) == 0;
        if (same) fprintf(stderr, "espeak-ng speaks \"%s\" the same twice\n", unspeakable[i].voice);
        CHECK(!same);
        if (ra == FG_OK) fg_utterance_free(&a);
        if (rb == FG_OK) fg_utterance_free(&b);
    }
    CHECK(fg_espeak_voice_known("en-us+klatt", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_voice_known("de+Alex", dir, err, sizeof err) == FG_OK);
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
    free(want);
    free(list);
}

/* Number of cached voice lists in dir. */
static int count_lists(const char *dir) {
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));) n += strncmp(e->d_name, "espeak-voices-", 14) == 0;
    if (d) closedir(d);
    return n;
}

static int write_script(const char *path, const char *body) {
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f, "#!/bin/sh\n%s\n", body);
    return fclose(f) || chmod(path, 0755);
}

typedef struct seen_files {
    char all[32768];
    int n;
} seen_files;
static void on_file(void *ctx, const char *path) {
    seen_files *s = ctx;
    size_t k = strlen(s->all);
    snprintf(s->all + k, sizeof s->all - k, "%s\n", path);
    s->n++;
}

/* Whether MBROLA voices load depends on a `mbrola` program on PATH: one
 * appearing (here a stand-in that fails, so the voices still do not load)
 * must make a new list; one changing must remake it, in a process that
 * keeps its list too, once a second has passed.  And the files synthesis
 * reads that no parameter names. */
static void test_espeak_voice_cache_key(void) {
    char dir[1024], bin[1024], prog[1100], err[512], path[9000];
    snprintf(dir, sizeof dir, "%s/voice_cache_key", work_dir);
    snprintf(bin, sizeof bin, "%s/fake_bin", work_dir);
    mkdir(dir, 0755);
    mkdir(bin, 0755);
    DIR *d = opendir(dir);
    for (struct dirent *e; d && (e = readdir(d));)
        if (e->d_name[0] != '.') remove(path_in(dir, e->d_name));
    if (d) closedir(d);
    snprintf(prog, sizeof prog, "%s/mbrola", bin);
    remove(prog);
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_voice_known("mb-en1", dir, err, sizeof err) == FG_EINVAL);
    CHECK(count_lists(dir) == 1);
    const char *old_path = getenv("PATH");
    snprintf(path, sizeof path, "%s:%s", bin, old_path ? old_path : "/usr/bin:/bin");
    CHECK(write_script(prog, "exit 1") == 0);
    setenv("PATH", path, 1);
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_voice_known("mb-en1", dir, err, sizeof err) == FG_EINVAL);
    CHECK(count_lists(dir) == 2); /* mbrola on PATH: another key */
    setenv("PATH", old_path ? old_path : "/usr/bin:/bin", 1);
    remove(prog);
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);

    /* A data directory of links to espeak-ng's own: DATA/mbrola appearing
     * changes what loads; the kept list is re-checked after a second. */
    seen_files s;
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("en-us", dir, on_file, &s) == FG_OK);
    char *ph = strstr(s.all, "/phontab\n"), real[1024] = "", data[1100], mb[1200];
    char *line = ph;
    while (line && line > s.all && line[-1] != '\n') line--;
    if (ph && line) snprintf(real, sizeof real, "%.*s", (int)(ph - line), line);
    CHECK(real[0] == '/');
    snprintf(data, sizeof data, "%s/espeak_data_links", work_dir);
    snprintf(mb, sizeof mb, "%s/mbrola", data);
    rmdir(mb);
    mkdir(data, 0755);
    d = opendir(real);
    for (struct dirent *e; d && (e = readdir(d));) {
        if (e->d_name[0] == '.') continue;
        char from[1400];
        snprintf(from, sizeof from, "%s/%s", real, e->d_name);
        (void)symlink(from, path_in(data, e->d_name));
    }
    if (d) closedir(d);
    const char *old_data = getenv("ESPEAK_DATA_PATH");
    setenv("ESPEAK_DATA_PATH", data, 1);
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);
    CHECK(count_lists(dir) == 3);
    CHECK(mkdir(mb, 0755) == 0);
    struct stat st;
    char want[1300];
    CHECK(stat(mb, &st) == 0);
    snprintf(want, sizeof want, "stat %llu %llu %lld %lld %ld %s\n", (unsigned long long)st.st_dev,
             (unsigned long long)st.st_ino, (long long)st.st_size, (long long)st.st_mtim.tv_sec,
             (long)st.st_mtim.tv_nsec, mb);
    struct timespec nap = {1, 100 * 1000000L};
    nanosleep(&nap, NULL);
    CHECK(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK);
    CHECK(count_lists(dir) == 3);
    int remade = 0;
    d = opendir(dir);
    for (struct dirent *e; d && (e = readdir(d));) {
        if (strncmp(e->d_name, "espeak-voices-", 14) != 0) continue;
        FILE *f = fopen(path_in(dir, e->d_name), "rb");
        static char buf[1 << 16];
        buf[0] = 0;
        if (f) {
            size_t k = fread(buf, 1, sizeof buf - 1, f);
            buf[k] = 0;
            fclose(f);
        }
        remade |= strstr(buf, want) != NULL;
    }
    if (d) closedir(d);
    if (!remade) fprintf(stderr, "no list has the new mbrola folder's identity: %s", want);
    CHECK(remade);
    if (old_data) setenv("ESPEAK_DATA_PATH", old_data, 1);
    else unsetenv("ESPEAK_DATA_PATH");


    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("en-us+f3", dir, on_file, &s) == FG_OK);
    printf("files of en-us+f3: %d\n", s.n);
    CHECK(strstr(s.all, "libespeak-ng.so") != NULL);
    CHECK(strstr(s.all, "/phontab\n") != NULL);
    CHECK(strstr(s.all, "/lang/gmw/en-US\n") != NULL);
    CHECK(strstr(s.all, "/voices/!v/f3\n") != NULL);
    CHECK(strstr(s.all, "/en_dict\n") != NULL && strstr(s.all, "/de_dict\n") != NULL);
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("en-us+13", dir, on_file, &s) == FG_OK); /* a number: espeak-ng's !v/f3 */
    CHECK(strstr(s.all, "/voices/!v/f3\n") != NULL);
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("mb-en1", dir, on_file, &s) == FG_OK); /* what it would read with MBROLA */
    CHECK(strstr(s.all, "/voices/mb/mb-en1\n") && strstr(s.all, "/mbrola/en1\n") &&
          strstr(s.all, "/usr/share/mbrola/en1\n") && strstr(s.all, "/usr/share/mbrola/en1/en1\n") &&
          strstr(s.all, "/mbrola_ph/en1_phtrans\n"));
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("de", dir, on_file, &s) == FG_OK);
    CHECK(strstr(s.all, "/lang/gmw/de\n") != NULL);
    memset(&s, 0, sizeof s);
    CHECK(fg_flite_voice_files("kal", on_file, &s) == FG_OK);
    printf("files of flite kal:\n%s", s.all);
    CHECK(s.n == 2 && strstr(s.all, "libflite_cmu_us_kal.so") && strstr(s.all, "libflite.so"));
    CHECK(fg_flite_voice_files("nobody", on_file, &s) == FG_EINVAL);
}

/* A data directory whose voices/!v folder is real (a copy of f3, and
 * "evil", a link to /etc/passwd), as are voices/ (with "evil" too) and
 * the rest links to espeak-ng's own data.  Returns its path. */
static const char *outside_data(const char *real) {
    static char data[1100];
    char vdir[1200], vvdir[1300], from[1400];
    snprintf(data, sizeof data, "%s/espeak_data_outside", work_dir);
    snprintf(vdir, sizeof vdir, "%s/voices", data);
    snprintf(vvdir, sizeof vvdir, "%s/!v", vdir);
    mkdir(data, 0755);
    mkdir(vdir, 0755);
    mkdir(vvdir, 0755);
    DIR *d = opendir(real);
    for (struct dirent *e; d && (e = readdir(d));) {
        if (e->d_name[0] == '.' || !strcmp(e->d_name, "voices")) continue;
        snprintf(from, sizeof from, "%s/%s", real, e->d_name);
        (void)symlink(from, path_in(data, e->d_name));
    }
    if (d) closedir(d);
    snprintf(from, sizeof from, "%s/voices/mb", real);
    (void)symlink(from, path_in(vdir, "mb"));
    (void)symlink("/etc/passwd", path_in(vvdir, "evil"));
    (void)symlink("/etc/passwd", path_in(vdir, "evil"));
    snprintf(from, sizeof from, "%s/voices/!v/f3", real);
    FILE *in = fopen(from, "rb"), *out = fopen(path_in(vvdir, "f3"), "wb");
    char buf[4096];
    for (size_t k; in && out && (k = fread(buf, 1, sizeof buf, in)) > 0;) CHECK(fwrite(buf, 1, k, out) == k);
    CHECK(in && out);
    if (in) fclose(in);
    if (out) CHECK(fclose(out) == 0);
    return data;
}

/* A voice param names a file only inside espeak-ng's voice folders: ".."
 * (in the name or after "+") and links that lead elsewhere are refused by
 * validation (fg_espeak_voice_known), by fg_espeak_check_voice and by
 * synthesis itself, before espeak-ng opens them (it would echo the file's
 * lines to stderr). */
static void test_espeak_voice_outside(void) {
    char dir[1024], err[512];
    snprintf(dir, sizeof dir, "%s/voice_outside", work_dir);
    mkdir(dir, 0755);
    fg_utterance u;
    static const char *const climbing[] = {"en+../../../../../../../../etc/passwd",
                                           "../../../../../../../etc/passwd",
                                           "en-us+../phontab",
                                           "gmw/../../../../../../etc/passwd",
                                           "/etc/passwd",
                                           "en+.hidden",
                                           "en+!v/../../../../../etc/passwd"};
    for (size_t i = 0; i < sizeof climbing / sizeof climbing[0]; i++) {
        CHECK(fg_espeak_voice_known(climbing[i], dir, err, sizeof err) == FG_EINVAL);
        CHECK_CONTAINS(err, climbing[i]);
        CHECK(fg_espeak_check_voice(climbing[i], err, sizeof err) == FG_EINVAL);
        CHECK(fg_espeak_synth("Hi.", climbing[i], 175, 50, &u, err, sizeof err) == FG_EINVAL);
        CHECK_CONTAINS(err, "(give a voice or language, a voice file like gmw/en-US, and optionally +variant)");
    }
    CHECK(fg_espeak_synth("Hi.", "en+../../../../../../../../etc/passwd", 175, 50, &u, err, sizeof err) == FG_EINVAL);
    CHECK(strcmp(err, "espeak-ng: voice \"en+../../../../../../../../etc/passwd\" has a '/' in its variant (give a "
                      "voice or language, a voice file like gmw/en-US, and optionally +variant)") == 0);
    CHECK(fg_espeak_voice_known("en-us+aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", dir, err, sizeof err) ==
          FG_EINVAL);
    CHECK_CONTAINS(err, "has a variant longer than 36 bytes");
    CHECK(fg_espeak_voice_known("en-us\n", dir, err, sizeof err) == FG_EINVAL);
    CHECK(strcmp(err, "espeak-ng: the voice has a control character") == 0);

    /* Links in the voice folders that lead outside them. */
    seen_files s;
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("en-us", dir, on_file, &s) == FG_OK);
    char *ph = strstr(s.all, "/phontab\n"), real[1024] = "";
    char *line = ph;
    while (line && line > s.all && line[-1] != '\n') line--;
    if (ph && line) snprintf(real, sizeof real, "%.*s", (int)(ph - line), line);
    CHECK(real[0] == '/');
    const char *data = outside_data(real);
    const char *old_data = getenv("ESPEAK_DATA_PATH");
    setenv("ESPEAK_DATA_PATH", data, 1);
    CHECK(fg_espeak_voice_known("en-us+f3", dir, err, sizeof err) == FG_OK);
    CHECK(fg_espeak_synth("Hi.", "en-us+f3", 175, 50, &u, err, sizeof err) == FG_OK);
    fg_utterance_free(&u);
    static const char *const linked[] = {"en+evil", "evil", "EVIL+f3"};
    for (size_t i = 0; i < 3; i++) {
        char want[2600];
        snprintf(want, sizeof want, "espeak-ng: voice \"%s\" names %s/voices/%s, which leads outside %s/voices%s",
                 linked[i], data, i ? "evil" : "!v/evil", data, i ? "" : "/!v");
        CHECK(fg_espeak_voice_known(linked[i], dir, err, sizeof err) == FG_EINVAL);
        CHECK(strcmp(err, want) == 0);
        if (strcmp(err, want)) fprintf(stderr, "got  %s\nwant %s\n", err, want);
        CHECK(fg_espeak_check_voice(linked[i], err, sizeof err) == FG_EINVAL);
        CHECK(strcmp(err, want) == 0);
        CHECK(fg_espeak_synth("Hi.", linked[i], 175, 50, &u, err, sizeof err) == FG_EINVAL);
        CHECK(strcmp(err, want) == 0);
        CHECK(fg_espeak_voice_files(linked[i], dir, on_file, &s) == FG_EINVAL);
    }
    if (old_data) setenv("ESPEAK_DATA_PATH", old_data, 1);
    else unsetenv("ESPEAK_DATA_PATH");
}

/* The voice list is written to the cache dir through a temporary file
 * that nothing planted there can stand in for: a link at the name the
 * list's temporary file used to have (LIST.PID.tmp) is left alone, and
 * the file it points to is not written.  Temporary lists left by a killed
 * writer (its process gone) are removed. */
static void test_espeak_voice_store(void) {
    char a[1024], b[1024], victim[1100], err[512];
    snprintf(a, sizeof a, "%s/voice_store_a", work_dir);
    snprintf(b, sizeof b, "%s/voice_store_b", work_dir);
    snprintf(victim, sizeof victim, "%s/voice_store_victim", work_dir);
    const char *dirs[] = {a, b};
    for (int i = 0; i < 2; i++) {
        mkdir(dirs[i], 0755);
        DIR *d = opendir(dirs[i]);
        for (struct dirent *e; d && (e = readdir(d));)
            if (e->d_name[0] != '.') remove(path_in(dirs[i], e->d_name));
        if (d) closedir(d);
    }
    FILE *f = fopen(victim, "w");
    CHECK(f && fputs("precious\n", f) >= 0 && fclose(f) == 0);
    /* A private data dir (links to espeak-ng's own) that can be touched. */
    seen_files s;
    memset(&s, 0, sizeof s);
    CHECK(fg_espeak_voice_files("en-us", a, on_file, &s) == FG_OK);
    char *ph = strstr(s.all, "/phontab\n"), real[1024] = "";
    char *line = ph;
    while (line && line > s.all && line[-1] != '\n') line--;
    if (ph && line) snprintf(real, sizeof real, "%.*s", (int)(ph - line), line);
    const char *data = outside_data(real);
    const char *old_data = getenv("ESPEAK_DATA_PATH");
    setenv("ESPEAK_DATA_PATH", data, 1);
    DIR *d = opendir(a);
    for (struct dirent *e; d && (e = readdir(d));)
        if (e->d_name[0] != '.') remove(path_in(a, e->d_name));
    if (d) closedir(d);
    CHECK(fg_espeak_voice_known("en-us", a, err, sizeof err) == FG_OK); /* the only list in a */
    char name[512] = "", planted[1700];
    d = opendir(a);
    for (struct dirent *e; d && (e = readdir(d));)
        if (!strncmp(e->d_name, "espeak-voices-", 14)) snprintf(name, sizeof name, "%s", e->d_name);
    if (d) closedir(d);
    CHECK(name[0] != 0);
    snprintf(planted, sizeof planted, "%s/%s.%ld.tmp", b, name, (long)getpid());
    CHECK(symlink(victim, planted) == 0);
    /* Temporary lists a killed writer left: those of a process that is
     * gone go when a list is made, a live writer's stays. */
    int bfd = open(b, O_RDONLY | O_DIRECTORY);
    char *fresh_name = NULL, stale[1700] = "", fresh[1700];
    int ffd = fg_files_temp_create(bfd, name, 0600, &fresh_name);
    CHECK(ffd >= 0);
    close(ffd);
    snprintf(fresh, sizeof fresh, "%s/%s", b, fresh_name ? fresh_name : "?");
    pid_t kid = fork();
    if (kid == 0) {
        char *t = NULL;
        _exit(fg_files_temp_create(bfd, name, 0600, &t) < 0);
    }
    int status = 0;
    CHECK(waitpid(kid, &status, 0) == kid && WIFEXITED(status) && WEXITSTATUS(status) == 0);
    d = opendir(b);
    for (struct dirent *e; d && (e = readdir(d));) {
        long pid = 0;
        if (fg_files_temp_pid(e->d_name, &pid, NULL, 0) && pid == (long)kid)
            snprintf(stale, sizeof stale, "%s/%s", b, e->d_name);
    }
    if (d) closedir(d);
    CHECK(stale[0] != 0);
    close(bfd);
    free(fresh_name);
    /* The data dir changes: after a second the list is made again, into b. */
    struct timespec nap = {1, 100 * 1000000L};
    nanosleep(&nap, NULL);
    char touched[1200];
    snprintf(touched, sizeof touched, "%s/new-file", data);
    fclose(fopen(touched, "w"));
    CHECK(fg_espeak_voice_known("en-us", b, err, sizeof err) == FG_OK);
    char buf[64] = "";
    f = fopen(victim, "r");
    CHECK(f && fgets(buf, sizeof buf, f));
    if (f) fclose(f);
    CHECK(strcmp(buf, "precious\n") == 0);
    struct stat st;
    CHECK(lstat(path_in(b, name), &st) == 0 && S_ISREG(st.st_mode));
    CHECK(lstat(planted, &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(lstat(stale, &st) != 0 && lstat(fresh, &st) == 0);
    remove(touched);
    if (old_data) setenv("ESPEAK_DATA_PATH", old_data, 1);
    else unsetenv("ESPEAK_DATA_PATH");
}

/* ---- Selecting a voice from its file ------------------------------ */

/* 1 if two syntheses of a line are the same: sample rate, every sample,
 * every phoneme (symbol, start, end, class, word); else 0, the first
 * difference printed (unless quiet). */
static int same_synthesis(const fg_utterance *a, const fg_utterance *b, const char *what, int quiet) {
    const char *why = NULL;
    size_t at = 0;
    if (a->sample_rate != b->sample_rate) why = "sample rate";
    else if (a->sample_count != b->sample_count) why = "sample count";
    else if (memcmp(a->samples, b->samples, a->sample_count * sizeof *a->samples) != 0) why = "audio";
    else if (a->count != b->count) why = "phoneme count";
    for (size_t i = 0; !why && i < a->count; i++) {
        const fg_phoneme *p = &a->phonemes[i], *q = &b->phonemes[i];
        at = i;
        if (strcmp(p->symbol, q->symbol) || p->start != q->start || p->end != q->end || p->cls != q->cls ||
            p->word != q->word)
            why = "phoneme";
    }
    if (why && !quiet && !strcmp(why, "phoneme")) fprintf(stderr, "%s: phoneme %zu differs\n", what, at);
    else if (why && !quiet) fprintf(stderr, "%s: the %s differs\n", what, why);
    return why == NULL;
}

/* Synthesize text with voice by name, and as fg_espeak_synth does (from
 * the voice file the kept list names), or from file_id if not NULL. 1 if
 * the two are the same (or fail with the same message); else 0, or -1 if
 * only one failed. */
static int by_file_as_by_name(const char *text, const char *voice, const char *file_id, int quiet) {
    fg_utterance a, b;
    char err[512], err2[512], what[256];
    snprintf(what, sizeof what, "voice \"%s\" (file %s)", voice, file_id ? file_id : "from the list");
    int rc = fg_espeak_synth_via(text, voice, "", 175, 50, &a, err, sizeof err);
    int rc2 = fg_espeak_synth_via(text, voice, file_id, 175, 50, &b, err2, sizeof err2);
    if (rc != FG_OK || rc2 != FG_OK) {
        int same = rc == rc2 && !strcmp(err, err2);
        if (!same) fprintf(stderr, "%s: by name: %s; by file: %s\n", what, rc ? err : "ok", rc2 ? err2 : "ok");
        if (rc == FG_OK) fg_utterance_free(&a);
        if (rc2 == FG_OK) fg_utterance_free(&b);
        return same ? 1 : -1;
    }
    int same = same_synthesis(&a, &b, what, quiet);
    fg_utterance_free(&a);
    fg_utterance_free(&b);
    return same;
}

/* In one child, for each name with a voice file: '1' if
 * fg_espeak_select_voice_file loads it by that file (espeak-ng then names
 * the current voice by its /proc/self/fd path), else '0'. */
static char *selected_by_file(char *const *names, char *const *ids, size_t n) {
    char err[512];
    const fg_espeak_api *es = fg_espeak_lib(err, sizeof err);
    int fds[2];
    if (!es || pipe(fds) != 0) return NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        FILE *null = freopen("/dev/null", "w", stderr);
        (void)null;
        es->Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL, espeakINITIALIZE_DONT_EXIT);
        for (size_t i = 0; i < n; i++) {
            const espeak_VOICE *v = NULL;
            int ok = ids[i][0] && fg_espeak_select_voice_file(es, ids[i], names[i]) == EE_OK &&
                     (v = es->GetCurrentVoice()) && v->identifier && !strncmp(v->identifier, "/proc/self/fd/", 14);
            char c = ok ? '1' : '0';
            if (write(fds[1], &c, 1) != 1) _exit(1);
        }
        _exit(0);
    }
    int st;
    size_t k;
    char *got = child_answers(pid, fds, n, &k, &st);
    CHECK(k == n, "the selecting child stopped after %zu of %zu names", k, n);
    return got;
}

static void add_name(char ***names, size_t *n, size_t *cap, const char *name, size_t len) {
    char buf[128], err[256];
    snprintf(buf, sizeof buf, "%.*s", (int)(len < 127 ? len : 127), name);
    if (fg_espeak_voice_name_ok(buf, err, sizeof err) != FG_OK) return;
    for (size_t i = 0; i < *n; i++)
        if (!strcmp((*names)[i], buf)) return;
    if (*n == *cap) {
        *cap = *cap ? 2 * *cap : 256;
        *names = realloc(*names, *cap * sizeof **names);
        REQUIRE(*names != NULL);
    }
    (*names)[(*n)++] = dupstr(buf);
}

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif

/* A voice that the kept list resolves to its voice file is loaded from
 * that file (no scan of every voice file), and the result is exactly what
 * selecting it by name gives: the same samples, sample rate and phoneme
 * events.  For every voice espeak-ng lists (identifier, last part of it,
 * name), every language it takes as a voice, and variants; under ASan
 * the languages and the variants only.  Lines that switch language
 * (English words in German and French) and that look like SSML too.  A
 * wrong voice file must show as a difference. */
static void test_espeak_voice_file(void) {
    char dir[1024], err[512];
    snprintf(dir, sizeof dir, "%s/voice_file_cache", work_dir);
    mkdir(dir, 0755);
    REQUIRE(fg_espeak_voice_known("en-us", dir, err, sizeof err) == FG_OK, "%s", err);
    char *list = cached_list(dir);
    REQUIRE(list != NULL);
    char **names = NULL;
    size_t n = 0, cap = 0;
    static const char *const fixed[] = {"en-us",       "EN-US",      "de",         "zh",       "pt-br",        "es-419",
                                        "en-us+f3",    "en-us+Alex", "de+m3",      "pt-br+13", "es-419+klatt", "zh+f2",
                                        "gmw/en-US+4", "en-us+",     "fr+whisper", "gmw",      "en",           "en-gb",
                                        "ja",          "ar",         "klatt",      "!v/Alex"};
    for (size_t i = 0; i < sizeof fixed / sizeof *fixed; i++) add_name(&names, &n, &cap, fixed[i], strlen(fixed[i]));
    int full = 1;
#ifdef UNDER_ASAN
    full = 0;
#endif
    for (char *line = list; *line;) {
        size_t len = strcspn(line, "\n");
        char *tab = memchr(line, '\t', len), *tab2 = tab ? memchr(tab + 1, '\t', len - (size_t)(tab + 1 - line)) : NULL;
        if (!strncmp(line, "alias ", 6) && tab) add_name(&names, &n, &cap, line + 6, (size_t)(tab - line - 6));
        if (full && !strncmp(line, "voice 1\t", 8) && tab2 && strncmp(tab + 1, "mb/", 3) != 0) {
            const char *id = tab + 1, *slash = id;
            for (const char *c = id; c < tab2; c++)
                if (*c == '/') slash = c + 1;
            add_name(&names, &n, &cap, id, (size_t)(tab2 - id));
            add_name(&names, &n, &cap, slash, (size_t)(tab2 - slash));
            add_name(&names, &n, &cap, tab2 + 1, len - (size_t)(tab2 + 1 - line));
        }
        line += len + (line[len] == '\n');
    }
    free(list);

    /* Which names go by file, and that the child really loads them so. */
    char **ids = calloc(n, sizeof *ids);
    REQUIRE(ids != NULL);
    size_t by_file = 0;
    for (size_t i = 0; i < n; i++) {
        ids[i] = calloc(64, 1);
        REQUIRE(ids[i] != NULL);
        by_file += fg_espeak_voice_file_of(names[i], ids[i], 64);
    }
    static const char *const expect[][2] = {{"en-us", "gmw/en-US"},
                                            {"EN-US", "gmw/en-US"},
                                            {"de", "gmw/de"},
                                            {"zh", "sit/cmn"},
                                            {"pt-br", "roa/pt-BR"},
                                            {"es-419", "roa/es-419"},
                                            {"en-us+f3", "gmw/en-US"},
                                            {"gmw", ""},
                                            {"zh+f2", ""},
                                            {"klatt", ""},
                                            {"!v/Alex", ""}};
    for (size_t e = 0; e < sizeof expect / sizeof *expect; e++)
        for (size_t i = 0; i < n; i++)
            if (!strcmp(names[i], expect[e][0])) CHECK_STR(ids[i], expect[e][1]);
    char *loaded = selected_by_file(names, ids, n);
    REQUIRE(loaded != NULL);
    for (size_t i = 0; i < n; i++)
        CHECK((loaded[i] == '1') == (ids[i][0] != 0), "\"%s\" (file \"%s\") not selected by its file", names[i],
              ids[i]);
    free(loaded);
    printf("%zu voice names, %zu of them from their voice file\n", n, by_file);
    CHECK(by_file >= (full ? 200u : 100u));

    /* The others go by name both ways; "zh+f2" is refused both ways. */
    int failed = 0;
    for (size_t i = 0; i < n; i++) {
        if (!ids[i][0] && strcmp(names[i], "zh+f2") != 0) continue;
        int same = by_file_as_by_name("Hello world, 42 boats. Bonjour!", names[i], NULL, 0);
        if (same != 1) failed++;
        CHECK(same == 1, "voice \"%s\"", names[i]);
    }
    printf("%zu voices compared, %d differ\n", by_file + 1, failed);
    static const char *const switching[][2] = {
        {"de", "Ich benutze den Laptop und das Smartphone beim Meeting mit dem Team."},
        {"de+f2", "Hello, this is English text in a German line."},
        {"fr", "Le weekend, je regarde le football et je mange un sandwich."},
        {"en-us", "<voice name=\"de\">Guten Tag</voice> and <s xml:lang=\"fr\">bonjour</s> &amp; more."},
        {"de", "<speak><voice gender=\"female\">Hallo</voice> <audio src=\"x.wav\"/></speak>"},
    };
    for (size_t i = 0; i < sizeof switching / sizeof *switching; i++)
        CHECK(by_file_as_by_name(switching[i][1], switching[i][0], NULL, 0) == 1, "\"%s\" in %s", switching[i][1],
              switching[i][0]);

    /* The comparison sees a wrong voice file; a file that does not load
     * falls back to the name. */
    CHECK(by_file_as_by_name(line, "en-us", "gmw/en", 1) == 0);
    CHECK(by_file_as_by_name(line, "en-us+f3", "gmw/en-US-nyc", 1) == 0);
    CHECK(by_file_as_by_name(line, "en-us", "no/such-voice", 0) == 1);
    for (size_t i = 0; i < n; i++) {
        free(names[i]);
        free(ids[i]);
    }
    free(names);
    free(ids);
}

static void test_second_language(void) {
    struct {
        const char *voice, *text;
        const char *must[3];
    } langs[] = {
        {"de", "Guten Tag, wie geht es dir? Schön.", {"ʃ", "øː", "eː"}},
        {"es", "Hola, ¿cómo estás? Muy bien.", {"o", "β", "j"}},
    };
    for (size_t L = 0; L < 2; L++) {
        fg_utterance u;
        char err[512];
        int rc = fg_espeak_synth(langs[L].text, langs[L].voice, 175, 50, &u, err, sizeof err);
        CHECK(rc == 0);
        if (rc) {
            fprintf(stderr, "%s\n", err);
            continue;
        }
        printf("%s:\n", langs[L].voice);
        dump(&u);
        check_coverage(&u, langs[L].voice);
        CHECK_STR(u.language, langs[L].voice);
        int vowels = 0;
        for (size_t i = 0; i < u.count; i++) {
            fg_ipa_info in;
            fg_ipa_classify(u.phonemes[i].symbol, &in);
            if (!in.known) {
                fprintf(stderr, "%s: unknown symbol \"%s\"\n", langs[L].voice, u.phonemes[i].symbol);
                fg_check_failures++;
            }
            vowels += u.phonemes[i].cls == FG_PH_VOWEL || u.phonemes[i].cls == FG_PH_DIPHTHONG;
        }
        CHECK(vowels >= 8);
        for (int m = 0; m < 3; m++) {
            int found = 0;
            for (size_t i = 0; i < u.count; i++) found |= strcmp(u.phonemes[i].symbol, langs[L].must[m]) == 0;
            if (!found) {
                fprintf(stderr, "%s: no \"%s\" phoneme\n", langs[L].voice, langs[L].must[m]);
                fg_check_failures++;
            }
        }
        fg_utterance_free(&u);
    }
}

static void test_flite(void) {
    fg_utterance u, v;
    char err[512];
    CHECK(fg_flite_synth("Hello there, my boat.", "slt", &u, err, sizeof err) == 0);
    dump(&u);
    check_coverage(&u, "flite");
    CHECK(u.sample_rate == 16000);
    const char *expect[] = {"", "h", "ə", "l", "oʊ", "ð", "ɛ", "ɹ", "", "m", "aɪ", "b", "oʊ", "t", ""};
    CHECK(u.count == 15);
    for (size_t i = 0; i < u.count && i < 15; i++) CHECK_STR(u.phonemes[i].symbol, expect[i]);
    CHECK(u.phonemes[1].cls == FG_PH_H && u.phonemes[4].cls == FG_PH_DIPHTHONG);
    CHECK(u.phonemes[1].word == 0 && u.phonemes[5].word == 1 && u.phonemes[9].word == 2 && u.phonemes[12].word == 3);
    CHECK(fg_flite_synth("Hello there, my boat.", "slt", &v, err, sizeof err) == 0);
    CHECK(v.sample_count == u.sample_count && memcmp(v.samples, u.samples, u.sample_count * sizeof(float)) == 0);
    fg_utterance_free(&v);
    CHECK(fg_flite_synth("Hi.", "kal", &v, err, sizeof err) == 0);
    CHECK(v.sample_rate == 8000);
    check_coverage(&v, "flite kal");
    fg_utterance_free(&v);
    CHECK(fg_flite_synth("Hi.", "nobody", &v, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "unknown voice \"nobody\"");
    CHECK(fg_flite_synth("  ", "slt", &v, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "text is empty");
    fg_utterance_free(&u);
}

/* Flite's phones moved onto its audio (fg_flite.c) must still be a proper
 * utterance: speech starts after a pause at t = 0 and no phone shrinks to
 * nothing.  Short lines and lines that start or end at once are the ones
 * where moving every boundary by one lag can squeeze a phone out. */
static void test_flite_retime(void) {
    static const char *const texts[] = {"Hi.",
                                        "Oh!",
                                        "A.",
                                        "Papa bought a mop, and the boy is home.",
                                        "Absolutely amazing. I am amazed.",
                                        "Eat it.",
                                        "Mm, I see.",
                                        "Bring me the big black bag from the bedroom."};
    const char *const *voices = fg_flite_voices();
    char err[512];
    int lines = 0;
    for (size_t v = 0; voices[v]; v++) {
        for (size_t t = 0; t < sizeof texts / sizeof texts[0]; t++) {
            fg_utterance u;
            if (fg_flite_synth(texts[t], voices[v], &u, err, sizeof err) != 0) {
                fprintf(stderr, "flite %s \"%s\": %s\n", voices[v], texts[t], err);
                fg_check_failures++;
                continue;
            }
            lines++;
            check_coverage(&u, "flite retime");
            int bad = u.count < 3 || u.phonemes[0].cls != FG_PH_PAUSE || u.phonemes[0].end < 0.005 ||
                      u.phonemes[u.count - 1].cls != FG_PH_PAUSE;
            for (size_t i = 0; i < u.count; i++) bad |= !(u.phonemes[i].end - u.phonemes[i].start >= 0.001);
            if (bad) {
                fprintf(stderr, "flite %s \"%s\": a phone of no length or no leading pause:\n", voices[v], texts[t]);
                dump(&u);
                fg_check_failures++;
            }
            fg_utterance_free(&u);
        }
    }
    CHECK(lines == 5 * (int)(sizeof texts / sizeof texts[0]));

    /* The move itself at the largest lags, on phones with a short leading
     * and a short last pause: shifting every boundary by ±50 ms and
     * clamping would leave the leading pause (lag < 0) or the last phones
     * (lag > 0) with no length. */
    for (int sign = -1; sign <= 1; sign += 2) {
        fg_utterance u;
        memset(&u, 0, sizeof u);
        static const struct {
            const char *s;
            double a, b;
        } ph[] = {{"", 0, 0.03}, {"m", 0.03, 0.10}, {"a", 0.10, 0.30}, {"p", 0.30, 0.315}, {"", 0.315, 0.35}};
        for (size_t i = 0; i < 5; i++) CHECK(fg_utterance_push(&u, ph[i].s, ph[i].a, ph[i].b, 0) == 0);
        u.duration = 0.35;
        fg_flite_retime(&u, sign * 0.050);
        CHECK(fg_utterance_finish(&u, 0.35, "retime", err, sizeof err) == 0);
        check_coverage(&u, "retime");
        CHECK(u.count == 5);
        CHECK(u.phonemes[0].cls == FG_PH_PAUSE && u.phonemes[0].end >= 0.020 - 1e-12);
        for (size_t i = 0; i < u.count; i++) {
            double keep = ph[i].b - ph[i].a < 0.020 ? ph[i].b - ph[i].a : 0.020;
            if (!(u.phonemes[i].end - u.phonemes[i].start >= keep - 1e-12)) {
                fprintf(stderr, "retime %+d: phone %zu is %.4f s long, below %.4f s\n", sign, i,
                        u.phonemes[i].end - u.phonemes[i].start, keep);
                fg_check_failures++;
            }
        }
        /* away from the ends, the lag itself */
        if (sign < 0) CHECK_NEAR(u.phonemes[2].start, 0.05, 1e-9);
        else CHECK_NEAR(u.phonemes[2].start, 0.15, 1e-9);
        fg_utterance_free(&u);
    }
}

/* ---- recorded lines ------------------------------------------------ */

static int write_wav(const char *path, double seconds, int sr) {
    SF_INFO info = {0};
    info.samplerate = sr;
    info.channels = 2; /* stereo on purpose: must be mixed to mono */
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE *f = sf_open(path, SFM_WRITE, &info);
    if (!f) return -1;
    size_t n = (size_t)(seconds * sr);
    float *buf = malloc(2 * n * sizeof *buf);
    for (size_t i = 0; i < n; i++) {
        buf[2 * i] = 0.5f * (float)sin(2 * 3.14159265 * 220.0 * (double)i / sr);
        buf[2 * i + 1] = 0.25f;
    }
    sf_writef_float(f, buf, (sf_count_t)n);
    sf_close(f);
    free(buf);
    return 0;
}

typedef struct ref {
    const char *sym;
    double a, b;
    int word;
} ref;
/* Symbols are each Rhubarb shape's representative, so all formats carry them. */
static const ref refs[] = {{"", 0, 0.12, -1},    {"m", 0.12, 0.2, 0}, {"ɑ", 0.2, 0.37, 0}, {"s", 0.37, 0.45, 0},
                           {"", 0.45, 0.61, -1}, {"f", 0.61, 0.7, 1}, {"u", 0.7, 0.93, 1}, {"l", 0.93, 1.01, 1},
                           {"ɛ", 1.01, 1.2, 2},  {"ɔ", 1.2, 1.33, 2}, {"", 1.33, 1.5, -1}};
#define NREF (sizeof refs / sizeof refs[0])
static const char *rhubarb_of(const char *s) {
    const char *m[][2] = {{"", "X"},  {"m", "A"}, {"s", "B"}, {"ɛ", "C"}, {"ɑ", "D"},
                          {"ɔ", "E"}, {"u", "F"}, {"f", "G"}, {"l", "H"}};
    for (int i = 0; i < 9; i++)
        if (!strcmp(m[i][0], s)) return m[i][1];
    return "?";
}

static void write_alignments(void) {
    FILE *f = fopen(path_in(work_dir, "rt.TextGrid"), "w");
    fprintf(f, "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1.5\ntiers? <exists>\nsize "
               "= 2\nitem []:\n");
    fprintf(f, "    item [1]:\n        class = \"IntervalTier\"\n        name = \"words\"\n        xmin = 0\n        "
               "xmax = 1.5\n        intervals: size = 7\n");
    double w[][2] = {{0, 0.12}, {0.12, 0.45}, {0.45, 0.61}, {0.61, 1.01}, {1.01, 1.33}, {1.33, 1.5}};
    const char *wl[] = {"", "mass", "", "fool", "echo", ""};
    /* (plus one empty interval to test that words count only non-empty ones) */
    fprintf(f, "        intervals [1]:\n            xmin = 0\n            xmax = 0.05\n            text = \"\"\n");
    fprintf(f, "        intervals [2]:\n            xmin = 0.05\n            xmax = 0.12\n            text = \"\"\n");
    for (int i = 1; i < 6; i++)
        fprintf(
            f,
            "        intervals [%d]:\n            xmin = %.17g\n            xmax = %.17g\n            text = \"%s\"\n",
            i + 2, w[i][0], w[i][1], wl[i]);
    fprintf(f,
            "    item [2]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        "
            "xmax = 1.5\n        intervals: size = %zu\n",
            NREF);
    for (size_t i = 0; i < NREF; i++)
        fprintf(
            f,
            "        intervals [%zu]:\n            xmin = %.17g\n            xmax = %.17g\n            text = \"%s\"\n",
            i + 1, refs[i].a, refs[i].b, *refs[i].sym ? refs[i].sym : "sil");
    fclose(f);
    f = fopen(path_in(work_dir, "rt.json"), "w");
    fprintf(f, "{\"phonemes\": [\n");
    for (size_t i = 0; i < NREF; i++)
        fprintf(f, "  {\"symbol\": \"%s\", \"start\": %.17g, \"end\": %.17g, \"word\": %d}%s\n", refs[i].sym, refs[i].a,
                refs[i].b, refs[i].word, i + 1 < NREF ? "," : "");
    fprintf(f, "]}\n");
    fclose(f);
    f = fopen(path_in(work_dir, "rt.tsv"), "w");
    for (size_t i = 0; i < NREF; i++) fprintf(f, "%.17g\t%s\n", refs[i].a, rhubarb_of(refs[i].sym));
    fclose(f);
    f = fopen(path_in(work_dir, "rt_rhubarb.json"), "w");
    fprintf(f, "{\"metadata\": {\"soundFile\": \"rt.wav\", \"duration\": 1.5},\n \"mouthCues\": [\n");
    for (size_t i = 0; i < NREF; i++)
        fprintf(f, "  {\"start\": %.17g, \"end\": %.17g, \"value\": \"%s\"}%s\n", refs[i].a, refs[i].b,
                rhubarb_of(refs[i].sym), i + 1 < NREF ? "," : "");
    fprintf(f, "]}\n");
    fclose(f);
    /* The TextGrid again in UTF-16LE with a BOM (what Praat writes for IPA). */
    FILE *in = fopen(path_in(work_dir, "rt.TextGrid"), "rb");
    FILE *o = fopen(path_in(work_dir, "rt16.TextGrid"), "wb");
    fputc(0xFF, o);
    fputc(0xFE, o);
    int c;
    while ((c = fgetc(in)) != EOF) {
        unsigned cp = (unsigned)c;
        if (c >= 0xC0) { /* 2-byte sequences only: the IPA used here is all in U+0080..U+07FF */
            int c2 = fgetc(in);
            cp = ((unsigned)(c & 0x1F) << 6) | (unsigned)(c2 & 0x3F);
        }
        fputc((int)(cp & 0xFF), o);
        fputc((int)(cp >> 8), o);
    }
    fclose(in);
    fclose(o);
}

static void compare_refs(const fg_utterance *u, const char *what, int words) {
    CHECK(u->count == NREF);
    if (u->count != NREF) {
        dump(u);
        return;
    }
    for (size_t i = 0; i < NREF; i++) {
        if (strcmp(u->phonemes[i].symbol, refs[i].sym) || fabs(u->phonemes[i].start - refs[i].a) > 1e-12 ||
            fabs(u->phonemes[i].end - refs[i].b) > 1e-12 || (words && u->phonemes[i].word != refs[i].word)) {
            fprintf(stderr, "%s: phoneme %zu = \"%s\" %.17g-%.17g word %d; expected \"%s\" %.17g-%.17g word %d\n", what,
                    i, u->phonemes[i].symbol, u->phonemes[i].start, u->phonemes[i].end, u->phonemes[i].word,
                    refs[i].sym, refs[i].a, refs[i].b, refs[i].word);
            fg_check_failures++;
        }
    }
    check_coverage(u, what);
}

static void test_recorded_roundtrip(void) {
    char err[768];
    CHECK(write_wav(path_in(work_dir, "rt.wav"), 1.5, 16000) == 0);
    write_alignments();
    struct {
        const char *file;
        int fmt, words;
    } cases[] = {
        {"rt.TextGrid", FG_ALIGN_TEXTGRID, 1},
        {"rt16.TextGrid", FG_ALIGN_AUTO, 1},
        {"rt.json", FG_ALIGN_JSON, 1},
        {"rt.tsv", FG_ALIGN_RHUBARB_TSV, 0},
        {"rt_rhubarb.json", FG_ALIGN_RHUBARB_JSON, 0},
        {"rt.TextGrid", FG_ALIGN_AUTO, 1},
        {"rt.json", FG_ALIGN_AUTO, 1},
        {"rt.tsv", FG_ALIGN_AUTO, 0},
        {"rt_rhubarb.json", FG_ALIGN_AUTO, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fg_utterance u;
        int rc = fg_recorded_load(path_in(work_dir, "rt.wav"), path_in(work_dir, cases[i].file), cases[i].fmt, NULL, &u,
                                  NULL, NULL, err, sizeof err);
        CHECK(rc == 0);
        if (rc) {
            fprintf(stderr, "%s: %s\n", cases[i].file, err);
            continue;
        }
        words_known = cases[i].words;
        compare_refs(&u, cases[i].file, cases[i].words);
        words_known = 1;
        CHECK(u.sample_rate == 16000 && u.sample_count == 24000);
        /* stereo mixed to mono: (sine + 0.25) / 2 */
        CHECK_NEAR(u.samples[0], 0.125, 1e-3);
        fg_utterance_free(&u);
    }
}

/* A second read of the same recording gives the same samples; a file
 * changed in place since (same path, inode and size) gives its new ones,
 * however soon after the change it is read. */
static void change_sample(const char *path, off_t at, unsigned char byte) {
    int fd = open(path, O_WRONLY);
    CHECK(fd >= 0 && pwrite(fd, &byte, 1, at) == 1);
    if (fd >= 0) close(fd);
}

static void test_recorded_reread(void) {
    char err[768];
    char *wav = path_in(work_dir, "reread.wav");
    CHECK(write_wav(wav, 1.0, 16000) == 0);
    nanosleep(&(struct timespec){2, 100 * 1000 * 1000}, NULL); /* an old file (2 s): kept after its first read */
    fg_utterance a = {0}, b = {0}, c = {0}, d = {0};
    REQUIRE(fg_audio_read(wav, &a, err, sizeof err) == 0, "%s", err);
    REQUIRE(fg_audio_read(wav, &b, err, sizeof err) == 0, "%s", err);
    CHECK(a.sample_count == 16000 && b.sample_count == a.sample_count && b.sample_rate == a.sample_rate);
    CHECK(b.samples != a.samples && memcmp(a.samples, b.samples, a.sample_count * sizeof *a.samples) == 0);
    /* Frame 100's left sample (header 44 bytes, 4 bytes a frame), then
     * frame 200's straight after: each read sees the latest bytes. */
    change_sample(wav, 44 + 4 * 100 + 1, 0x40);
    REQUIRE(fg_audio_read(wav, &c, err, sizeof err) == 0, "%s", err);
    CHECK(c.sample_count == a.sample_count && c.samples[100] != a.samples[100] && c.samples[99] == a.samples[99]);
    change_sample(wav, 44 + 4 * 200 + 1, 0x40);
    REQUIRE(fg_audio_read(wav, &d, err, sizeof err) == 0, "%s", err);
    CHECK(d.samples[100] == c.samples[100] && d.samples[200] != a.samples[200]);
    fg_utterance_free(&a), fg_utterance_free(&b), fg_utterance_free(&c), fg_utterance_free(&d);
}

static void test_recorded_fixtures(void) {
    char err[768];
    CHECK(write_wav(path_in(work_dir, "hello.wav"), 1.2, 22050) == 0);
    const char *expect[] = {"", "h", "ə", "l", "oʊ", "w", "ɝ", "l", "d", ""};
    const int words[] = {-1, 0, 0, 0, 0, 1, 1, 1, 1, -1};
    const char *files[] = {"mfa_hello.TextGrid", "mfa_hello_short.TextGrid", "hello.json"};
    for (int f = 0; f < 3; f++) {
        fg_utterance u;
        int rc = fg_recorded_load(path_in(work_dir, "hello.wav"), path_in(data_dir, files[f]), FG_ALIGN_AUTO, NULL, &u,
                                  NULL, NULL, err, sizeof err);
        CHECK(rc == 0);
        if (rc) {
            fprintf(stderr, "%s\n", err);
            continue;
        }
        CHECK(u.count == 10);
        for (size_t i = 0; i < u.count && i < 10; i++) {
            CHECK_STR(u.phonemes[i].symbol, expect[i]);
            CHECK(u.phonemes[i].word == words[i]);
        }
        CHECK(u.phonemes[1].cls == FG_PH_H && u.phonemes[4].cls == FG_PH_DIPHTHONG && u.phonemes[6].cls == FG_PH_VOWEL);
        CHECK_NEAR(u.phonemes[3].start, 0.25, 1e-12);
        check_coverage(&u, files[f]);
        fg_utterance_free(&u);
    }
    /* Rhubarb fixtures: shapes → representative phonemes. */
    const char *rh[] = {"", "s", "l", "u", "ɔ", "l", "s", ""};
    const char *rfiles[] = {"hello_rhubarb.tsv", "hello_rhubarb.json"};
    for (int f = 0; f < 2; f++) {
        fg_utterance u;
        int rc = fg_recorded_load(path_in(work_dir, "hello.wav"), path_in(data_dir, rfiles[f]), FG_ALIGN_AUTO, NULL, &u,
                                  NULL, NULL, err, sizeof err);
        CHECK(rc == 0 && u.count == 8);
        for (size_t i = 0; rc == 0 && i < u.count && i < 8; i++) CHECK_STR(u.phonemes[i].symbol, rh[i]);
        words_known = 0;
        if (rc == 0) check_coverage(&u, rfiles[f]);
        words_known = 1;
        fg_utterance_free(&u);
    }
    /* IPA labels in a speaker-prefixed tier (MFA multi-speaker output);
     * alignment ends before the audio: padded with a pause. */
    fg_utterance u;
    CHECK(fg_recorded_load(path_in(work_dir, "hello.wav"), path_in(data_dir, "ipa_speaker.TextGrid"), FG_ALIGN_AUTO,
                           NULL, &u, NULL, NULL, err, sizeof err) == 0);
    CHECK(u.count == 4);
    if (u.count == 4) {
        CHECK_STR(u.phonemes[1].symbol, "øː");
        CHECK(u.phonemes[1].cls == FG_PH_VOWEL && u.phonemes[1].word == 0);
        CHECK(u.phonemes[3].cls == FG_PH_PAUSE && u.phonemes[3].start == 0.6 && u.phonemes[3].end == u.duration);
    }
    fg_utterance_free(&u);
    /* An alignment alone. */
    CHECK(fg_alignment_read(path_in(data_dir, "mfa_hello.TextGrid"), FG_ALIGN_AUTO, "phones", &u, NULL, NULL, err,
                            sizeof err) == 0);
    CHECK(u.count == 10 && u.duration == 1.2 && u.sample_count == 0);
    fg_utterance_free(&u);
}

static int nwarn;
static char lastwarn[512];
static void on_warn(void *ctx, const char *msg) {
    (void)ctx;
    nwarn++;
    snprintf(lastwarn, sizeof lastwarn, "%s", msg);
}

static void expect_error(const char *align, const char *wav, int fmt, const char *tier, const char *msg1,
                         const char *msg2) {
    fg_utterance u;
    char err[768] = "";
    int rc = fg_recorded_load(wav, align, fmt, tier, &u, NULL, NULL, err, sizeof err);
    CHECK(rc == FG_EINVAL || rc == FG_EIO);
    CHECK_CONTAINS(err, msg1);
    if (msg2) CHECK_CONTAINS(err, msg2);
    printf("  error: %s\n", err);
}

static void test_recorded_errors(void) {
    char wav[1024], short_wav[1024];
    snprintf(wav, sizeof wav, "%s/err.wav", work_dir);
    snprintf(short_wav, sizeof short_wav, "%s/short.wav", work_dir);
    CHECK(write_wav(wav, 1.2, 16000) == 0);
    expect_error(path_in(data_dir, "malformed.TextGrid"), wav, FG_ALIGN_AUTO, NULL,
                 "malformed.TextGrid:21:", "expected a number (interval xmax), found a string");
    expect_error(path_in(data_dir, "truncated.TextGrid"), wav, FG_ALIGN_AUTO, NULL,
                 "truncated.TextGrid:18:20: unterminated string", NULL);
    expect_error(path_in(data_dir, "unsorted.TextGrid"), wav, FG_ALIGN_AUTO, NULL,
                 "unsorted.TextGrid:19: interval 3 of tier \"phones\" starts at 0.4 before the previous one ends at 1",
                 NULL);
    expect_error(path_in(data_dir, "overlap.json"), wav, FG_ALIGN_AUTO, NULL,
                 "overlap.json: phonemes[1].start: 0.2 is before the previous entry ends at 0.3", NULL);
    expect_error(path_in(data_dir, "mfa_hello.TextGrid"), wav, FG_ALIGN_AUTO, "nosuchtier",
                 "no interval tier named \"nosuchtier\" (tiers: \"words\", \"phones\")", NULL);
    expect_error(path_in(data_dir, "no_such_file.TextGrid"), wav, FG_ALIGN_AUTO, NULL,
                 "no_such_file.TextGrid: cannot open", NULL);
    expect_error(path_in(data_dir, "hello.json"), path_in(data_dir, "hello.json"), FG_ALIGN_AUTO, NULL,
                 "hello.json: cannot read audio", NULL);
    expect_error(path_in(data_dir, "mfa_hello.TextGrid"), wav, FG_ALIGN_JSON, NULL,
                 "mfa_hello.TextGrid:1:1: malformed JSON", NULL);
    /* WAV shorter than its alignment. */
    CHECK(write_wav(short_wav, 0.5, 16000) == 0);
    expect_error(path_in(data_dir, "mfa_hello.TextGrid"), short_wav, FG_ALIGN_AUTO, NULL,
                 "mfa_hello.TextGrid:5:8: the TextGrid ends (xmax) at 1.2 s, 0.700 s after the audio's end at 0.500 s",
                 NULL);
    /* Unknown symbols: a warning naming the file, drawn as DD. */
    fg_utterance u;
    char err[512];
    nwarn = 0;
    CHECK(fg_recorded_load(wav, path_in(data_dir, "unknown.json"), FG_ALIGN_AUTO, NULL, &u, on_warn, NULL, err,
                           sizeof err) == 0);
    CHECK(nwarn == 1);
    CHECK_CONTAINS(lastwarn, "unknown.json: unknown phone \"☃\": treated as a consonant (viseme DD)");
    CHECK(u.count == 4 && u.phonemes[1].cls == FG_PH_CONSONANT);
    fg_utterance_free(&u);
    /* Overlaps / unsorted straight into the finisher. */
    fg_utterance v;
    memset(&v, 0, sizeof v);
    fg_utterance_push(&v, "a", 0.5, 0.8, 0);
    fg_utterance_push(&v, "b", 0.1, 0.4, 0);
    CHECK(fg_utterance_finish(&v, 1.0, "list", err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err, "list: phoneme 2 (\"b\") starts at 0.1000 s, before the previous one ends at 0.8000 s");
    fg_utterance_free(&v);
}

/* ---- mouth opening ---------------------------------------------------- */

static void test_mouth_opening(void) {
    fg_utterance u;
    fg_viseme_model m;
    char err[512];
    CHECK(fg_viseme_model_default(&m, err, sizeof err) == 0);
    CHECK(fg_espeak_synth("Papa bought a mop.", "en-us", 175, 50, &u, err, sizeof err) == 0);
    double fps = 100;
    size_t frames = (size_t)floor(u.duration * fps) + 1;
    fg_viseme_knot *k = malloc(FG_VISEME_KNOTS_MAX(u.count) * sizeof *k);
    float *a = malloc(frames * FG_VISEME_PARAMS * sizeof *a);
    size_t nk = fg_viseme_knots(u.phonemes, u.count, u.duration, &m, k);
    CHECK(fg_viseme_spline_eval(k, nk, &m, fps, frames, a) == 0);
    const fg_capture_marker *cm = fg_capture_layout();
    int up = fg_capture_find("upper_lip_c"), lo = fg_capture_find("lower_lip_c");
    double open_min = 1e9, closed_max = -1e9;
    for (size_t i = 0; i < u.count; i++) {
        const fg_phoneme *p = &u.phonemes[i];
        int open = !strcmp(p->symbol, "ɑː") || !strcmp(p->symbol, "ɔː");
        int closed = !strcmp(p->symbol, "p") || !strcmp(p->symbol, "b") || !strcmp(p->symbol, "m");
        if (!open && !closed) continue;
        size_t f = (size_t)lround(0.5 * (p->start + p->end) * fps);
        double pu[3], pl[3], gap = 0;
        for (int c = 0; c < 3; c++) {
            pu[c] = cm[up].pos[c] + m.mean[3 * up + c];
            pl[c] = cm[lo].pos[c] + m.mean[3 * lo + c];
            for (int j = 0; j < FG_VISEME_PARAMS; j++) {
                pu[c] += a[f * FG_VISEME_PARAMS + j] * m.basis[(size_t)j * m.dim + 3 * up + c];
                pl[c] += a[f * FG_VISEME_PARAMS + j] * m.basis[(size_t)j * m.dim + 3 * lo + c];
            }
            gap += (pu[c] - pl[c]) * (pu[c] - pl[c]);
        }
        gap = sqrt(gap);
        printf("  %-4s at %.3f s: lip gap %.2f mm\n", p->symbol, f / fps, gap);
        if (open && gap < open_min) open_min = gap;
        if (closed && gap > closed_max) closed_max = gap;
    }
    printf("open vowels >= %.2f mm, p/b/m <= %.2f mm\n", open_min, closed_max);
    CHECK(open_min < 1e9 && closed_max > -1e9);
    CHECK(open_min > closed_max + 8.0);
    free(k);
    free(a);
    fg_utterance_free(&u);
    fg_viseme_model_free(&m);
}

/* ---- lip sync against the audio --------------------------------------- */

/* Lip gap (upper to lower lip centre, mm) at every frame of an α track. */
static void lip_gaps(const fg_viseme_model *m, const float *a, size_t frames, double *gap) {
    const fg_capture_marker *cm = fg_capture_layout();
    int up = fg_capture_find("upper_lip_c"), lo = fg_capture_find("lower_lip_c");
    for (size_t f = 0; f < frames; f++) {
        double g = 0;
        for (int c = 0; c < 3; c++) {
            double d = (double)cm[up].pos[c] + m->mean[3 * up + c] - cm[lo].pos[c] - m->mean[3 * lo + c];
            for (int j = 0; j < FG_VISEME_PARAMS; j++)
                d += a[f * FG_VISEME_PARAMS + j] *
                     ((double)m->basis[(size_t)j * m->dim + 3 * up + c] - m->basis[(size_t)j * m->dim + 3 * lo + c]);
            g += d * d;
        }
        gap[f] = sqrt(g);
    }
}

/* Pearson correlation of x[f] with y[f + lag] over the frames both have. */
static double corr_at(const double *x, const double *y, size_t n, int lag) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    size_t k = 0;
    for (size_t f = 0; f < n; f++) {
        long g = (long)f + lag;
        if (g < 0 || g >= (long)n) continue;
        double a = x[f], b = y[g];
        sx += a;
        sy += b;
        sxx += a * a;
        syy += b * b;
        sxy += a * b;
        k++;
    }
    if (k < 10) return -2;
    double cov = sxy - sx * sy / (double)k, vx = sxx - sx * sx / (double)k, vy = syy - sy * sy / (double)k;
    return vx > 0 && vy > 0 ? cov / sqrt(vx * vy) : -2;
}

/* One line: the mouth opening of the α track against the audio's energy
 * envelope (RMS over ±10 ms at each frame).  Mouth closed (near the pause
 * gap) at the middle of /p b m/ and of pauses, open at vowels; the lag of
 * best correlation is the lip-sync offset (positive: the audio comes after
 * the mouth).  Also: the phoneme times are on the audio's clock — the
 * pauses reported are the quiet stretches of the audio.  Flite's phones are
 * re-timed onto its audio (fg_flite.c); its bound is |lag| <= 40 ms. */
static void lipsync_line(int flite, const char *text, const char *voice, const fg_viseme_model *m, double *lag_out) {
    fg_utterance u;
    char err[512];
    *lag_out = NAN;
    int rc = flite ? fg_flite_synth(text, voice, &u, err, sizeof err)
                   : fg_espeak_synth(text, voice, 175, 50, &u, err, sizeof err);
    CHECK(rc == 0);
    if (rc) {
        fprintf(stderr, "%s\n", err);
        return;
    }
    const double fps = 100;
    size_t frames = (size_t)floor(u.duration * fps + 1e-9) + 1;
    fg_viseme_knot *k = malloc(FG_VISEME_KNOTS_MAX(u.count) * sizeof *k);
    float *a = malloc(frames * FG_VISEME_PARAMS * sizeof *a), rest_a[FG_VISEME_PARAMS];
    double *gap = malloc(frames * sizeof *gap), *env = malloc(frames * sizeof *env), rest;
    size_t nk = fg_viseme_knots(u.phonemes, u.count, u.duration, m, k);
    CHECK(fg_viseme_spline_eval(k, nk, m, fps, frames, a) == 0);
    for (int j = 0; j < FG_VISEME_PARAMS; j++) rest_a[j] = (float)m->alpha[FG_VIS_SIL][j];
    lip_gaps(m, a, frames, gap);
    lip_gaps(m, rest_a, 1, &rest);
    long half = lround(0.010 * u.sample_rate);
    for (size_t f = 0; f < frames; f++) {
        long c = lround((double)f / fps * u.sample_rate), lo = c - half, hi = c + half;
        if (lo < 0) lo = 0;
        if (hi > (long)u.sample_count) hi = (long)u.sample_count;
        double e = 0;
        for (long i = lo; i < hi; i++) e += (double)u.samples[i] * u.samples[i];
        env[f] = hi > lo ? sqrt(e / (double)(hi - lo)) : 0;
    }
    /* Closed and open at the phonemes' middles. */
    double closed_max = 0, open_min = 1e9, pause_max = 0;
    for (size_t i = 0; i < u.count; i++) {
        const fg_phoneme *p = &u.phonemes[i];
        size_t f = (size_t)lround(0.5 * (p->start + p->end) * fps);
        if (f >= frames) f = frames - 1;
        double open = gap[f] - rest;
        fg_ipa_info in;
        fg_ipa_classify(p->symbol, &in);
        if (p->cls == FG_PH_PAUSE && p->end - p->start >= 0.08 && open > pause_max) pause_max = open;
        if (p->cls == FG_PH_CONSONANT && in.viseme[0] == FG_VIS_PP) {
            /* closed at the frame nearest its median, or the frame on either side */
            double lo = open;
            for (size_t g = f ? f - 1 : 0; g <= f + 1 && g < frames; g++)
                if (gap[g] - rest < lo) lo = gap[g] - rest;
            if (getenv("LIPSYNC_VERBOSE"))
                printf("  %s %.3f-%.3f median frame %zu open %.2f min near %.2f\n", p->symbol, p->start, p->end, f,
                       open, lo);
            if (lo > closed_max) closed_max = lo;
        }
        if (p->cls == FG_PH_VOWEL && (in.viseme[0] == FG_VIS_AA || in.viseme[0] == FG_VIS_E) && open < open_min)
            open_min = open;
    }
    /* espeak-ng's pauses are silent in its audio (their inner part: the
     * edges may hold the end of a release or the start of a vowel). */
    double pause_rms = 0;
    for (size_t i = 0; i < u.count; i++) {
        const fg_phoneme *p = &u.phonemes[i];
        if (p->cls != FG_PH_PAUSE || p->end - p->start < 0.03) continue;
        size_t s0 = (size_t)((p->start + 0.005) * u.sample_rate), s1 = (size_t)((p->end - 0.005) * u.sample_rate);
        double e = 0;
        for (size_t s = s0; s < s1 && s < u.sample_count; s++) e += (double)u.samples[s] * u.samples[s];
        e = s1 > s0 ? sqrt(e / (double)(s1 - s0)) : 0;
        if (e > pause_rms) pause_rms = e;
    }
    int best = 0;
    double rbest = -2;
    for (int lag = -30; lag <= 30; lag++) {
        double r = corr_at(gap, env, frames, lag);
        if (r > rbest) {
            rbest = r;
            best = lag;
        }
    }
    /* Sub-frame peak by a parabola through the best lag and its neighbours. */
    double lag = best, rm = corr_at(gap, env, frames, best - 1), rp = corr_at(gap, env, frames, best + 1);
    double den = rm - 2 * rbest + rp;
    if (den < 0) lag += 0.5 * (rm - rp) / den;
    *lag_out = 1000.0 * lag / fps;
    printf("%-5s %5.2f s  lag %+6.1f ms  r(0) %.3f  r(best) %.3f  p/b/m <= %.2f mm  pauses <= %.2f mm  "
           "open vowels >= %.2f mm  pause audio rms <= %.5f  \"%s\"\n",
           voice, u.duration, *lag_out, corr_at(gap, env, frames, 0), rbest, closed_max, pause_max, open_min, pause_rms,
           text);
    CHECK(fabs(*lag_out) <= (flite ? 40.0 : 30.0));
    CHECK(corr_at(gap, env, frames, 0) > 0.3);
    CHECK(closed_max < 1.0);
    CHECK(pause_max < 1.0);
    CHECK(open_min > 6.0);
    /* espeak-ng's pauses are digital silence; Flite's carry its noise floor
     * and the edges of its re-timed phones (vowels: RMS 0.1-0.3). */
    CHECK(pause_rms < (flite ? 0.02 : 0.003));
    free(k);
    free(a);
    free(gap);
    free(env);
    fg_utterance_free(&u);
}

static void test_lipsync(void) {
    static const struct {
        int flite;
        const char *voice, *text;
    } lines[] = {
        {0, "en-us", "Papa bought a mop, and the boy is home."},
        {0, "en-us", "My mother made a map of Maine, but Bob lost it by the pier."},
        {0, "en-us", "Where are you going? We will meet at the big blue boat at nine."},
        {0, "en", "Please pass the butter; I am famished."},
        /* vowel to vowel across words: espeak-ng's voiced "pause" */
        {0, "en-us", "The rain in Spain stays mainly in the plain."},
        {0, "en-us", "Absolutely amazing. I am amazed."},
        {0, "en-us", "Bring me the big black bag from the bedroom."},
        {0, "de", "Guten Tag! Wie geht es dir? Mir geht es sehr gut."},
        /* Flite: every voice, the same kind of lines */
        {1, "slt", "Papa bought a mop, and the boy is home."},
        {1, "slt", "My mother made a map of Maine, but Bob lost it by the pier."},
        {1, "slt", "Where are you going? We will meet at the big blue boat at nine."},
        {1, "rms", "Bring me the big black bag from the bedroom."},
        {1, "awb", "Please pass the butter; I am famished."},
        {1, "kal16", "Absolutely amazing. I am amazed."},
        {1, "kal", "My mother made a map of Maine, but Bob lost it by the pier."},
    };
    fg_viseme_model m;
    char err[256];
    CHECK(fg_viseme_model_default(&m, err, sizeof err) == 0);
    double sum[2] = {0, 0};
    int n[2] = {0, 0};
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        double lag;
        lipsync_line(lines[i].flite, lines[i].text, lines[i].voice, &m, &lag);
        if (isfinite(lag)) {
            sum[lines[i].flite] += lag;
            n[lines[i].flite]++;
        }
    }
    for (int e = 0; e < 2; e++) {
        printf("%s: mean lag %+.1f ms over %d lines\n", e ? "flite" : "espeak-ng", n[e] ? sum[e] / n[e] : NAN, n[e]);
        CHECK(n[e] > 0 && fabs(sum[e] / n[e]) <= 20.0);
    }
    fg_viseme_model_free(&m);
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s TEST DATA_DIR WORK_DIR\n", argv[0]);
        return 2;
    }
    data_dir = argv[2];
    work_dir = argv[3];
    const char *t = argv[1];
    if (!strcmp(t, "espeak_determinism")) test_espeak_determinism();
    else if (!strcmp(t, "espeak_begin")) test_espeak_begin();
    else if (!strcmp(t, "espeak_begin_no_library")) test_espeak_begin_no_library();
    else if (!strcmp(t, "espeak_coverage")) test_espeak_coverage();
    else if (!strcmp(t, "espeak_errors")) test_espeak_errors();
    else if (!strcmp(t, "espeak_second_language")) test_second_language();
    else if (!strcmp(t, "espeak_voice_file")) test_espeak_voice_file();
    else if (!strcmp(t, "espeak_voices")) test_espeak_voices();
    else if (!strcmp(t, "espeak_voice_cache_key")) test_espeak_voice_cache_key();
    else if (!strcmp(t, "espeak_voice_outside")) test_espeak_voice_outside();
    else if (!strcmp(t, "espeak_voice_store")) test_espeak_voice_store();
    else if (!strcmp(t, "espeak_long_line")) test_espeak_long_line();
    else if (!strcmp(t, "espeak_concurrent_forks")) test_espeak_concurrent_forks();
    else if (!strcmp(t, "flite")) test_flite();
    else if (!strcmp(t, "flite_retime")) test_flite_retime();
    else if (!strcmp(t, "recorded_roundtrip")) test_recorded_roundtrip();
    else if (!strcmp(t, "recorded_fixtures")) test_recorded_fixtures();
    else if (!strcmp(t, "recorded_reread")) test_recorded_reread();
    else if (!strcmp(t, "recorded_errors")) test_recorded_errors();
    else if (!strcmp(t, "mouth_opening")) test_mouth_opening();
    else if (!strcmp(t, "lipsync")) test_lipsync();
    else {
        fprintf(stderr, "unknown test %s\n", t);
        return 2;
    }
    TEST_DONE();
}
