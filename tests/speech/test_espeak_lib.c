/* libespeak-ng as fg_espeak_lib loads it: with the stand-in libpcaudio,
 * no audio library is mapped and the samples and events are the same,
 * bit for bit, as with the real one; a process that has the real one
 * already keeps it.  A synthesis started ahead in a process without the
 * library runs in its own program (fg_espeak_child.h): the same output as
 * in a fork, and the process's memory is not write-protected. */
#define _GNU_SOURCE
#include "fg_espeak_lib.h"
#include "fg_espeak_server.h"
#include "fg_speech.h"
#include "fg_check.h"

#include <dlfcn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *line = "Hello there, how are you? My boat is blue, and the bee buzzed.";

typedef struct outcome {
    uint64_t hash;          /* FNV-1a of every sample and event field kept */
    long samples, events;   /* counted in the callback */
    int audio_libs;         /* PulseAudio or ALSA mapped */
    int stand_in, real_one; /* which libpcaudio is mapped */
    char error[256];
} outcome;

static outcome got;

static void mix(uint64_t v) {
    for (int i = 0; i < 8; i++) got.hash = (got.hash ^ ((v >> (8 * i)) & 0xff)) * 1099511628211ull;
}

static int on_synth(short *wav, int n, espeak_EVENT *ev) {
    for (int i = 0; wav && i < n; i++) mix((uint16_t)wav[i]);
    got.samples += wav ? n : 0;
    for (; ev && ev->type != espeakEVENT_LIST_TERMINATED; ev++) {
        mix((uint64_t)ev->type), mix((uint64_t)ev->sample), mix((uint64_t)ev->text_position);
        mix((uint64_t)ev->length), mix((uint64_t)ev->audio_position);
        got.events++;
    }
    return 0;
}

static void scan_maps(void) {
    FILE *f = fopen("/proc/self/maps", "r");
    char buf[1024];
    while (f && fgets(buf, sizeof buf, f)) {
        if (strstr(buf, "libpulse") || strstr(buf, "libasound")) got.audio_libs = 1;
        if (strstr(buf, "/memfd:libpcaudio.so.0")) got.stand_in = 1;
        else if (strstr(buf, "/libpcaudio.so.0")) got.real_one = 1;
    }
    if (f) fclose(f);
}

/* In a child: load the library (after the real libpcaudio if preload),
 * speak the line, report through the pipe. */
static void speak_in_child(int fd, int preload) {
    got = (outcome){.hash = 14695981039346656037ull};
    if (preload && !dlopen("libpcaudio.so.0", RTLD_NOW | RTLD_LOCAL))
        snprintf(got.error, sizeof got.error, "cannot load the real libpcaudio: %s", dlerror());
    const fg_espeak_api *es = got.error[0] ? NULL : fg_espeak_lib(got.error, sizeof got.error);
    if (es && es->Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL, espeakINITIALIZE_PHONEME_EVENTS) <= 0)
        snprintf(got.error, sizeof got.error, "espeak_Initialize failed");
    if (es && !got.error[0]) {
        es->SetSynthCallback(on_synth);
        if (fg_espeak_select_voice(es, "en-us") != EE_OK) snprintf(got.error, sizeof got.error, "no voice en-us");
        else if (es->Synth(line, strlen(line) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, NULL, NULL) != EE_OK)
            snprintf(got.error, sizeof got.error, "espeak_Synth failed");
    }
    scan_maps();
    ssize_t n = write(fd, &got, sizeof got);
    _exit(n == (ssize_t)sizeof got ? 0 : 1);
}

static outcome run(const char *pcaudio_env, int preload) {
    outcome o = {0};
    int p[2];
    if (pipe(p)) {
        snprintf(o.error, sizeof o.error, "pipe failed");
        return o;
    }
    pid_t pid = fork();
    if (pid == 0) {
        close(p[0]);
        if (pcaudio_env) setenv("FG_ESPEAK_PCAUDIO", pcaudio_env, 1);
        else unsetenv("FG_ESPEAK_PCAUDIO");
        speak_in_child(p[1], preload);
    }
    close(p[1]);
    if (read(p[0], &o, sizeof o) != (ssize_t)sizeof o) snprintf(o.error, sizeof o.error, "the child said nothing");
    close(p[0]);
    int st;
    waitpid(pid, &st, 0);
    if (!o.error[0] && !(WIFEXITED(st) && WEXITSTATUS(st) == 0)) snprintf(o.error, sizeof o.error, "the child failed");
    return o;
}

static void test_stand_in(void) {
    outcome mine = run(NULL, 0), real = run("1", 0);
    CHECK(!mine.error[0], "with the stand-in: %s", mine.error);
    CHECK(!real.error[0], "with the real libpcaudio: %s", real.error);
    if (mine.error[0] || real.error[0]) return;
    CHECK(mine.stand_in && !mine.real_one && !mine.audio_libs,
          "stand-in mapped %d, real libpcaudio %d, audio libraries %d", mine.stand_in, mine.real_one, mine.audio_libs);
    CHECK(real.real_one && !real.stand_in, "FG_ESPEAK_PCAUDIO=1: real libpcaudio mapped %d, stand-in %d", real.real_one,
          real.stand_in);
    CHECK(mine.samples > 22050 && mine.events > 10, "%ld samples, %ld events", mine.samples, mine.events);
    CHECK(mine.samples == real.samples && mine.events == real.events && mine.hash == real.hash,
          "stand-in: %ld samples, %ld events, hash %016llx; real: %ld, %ld, %016llx", mine.samples, mine.events,
          (unsigned long long)mine.hash, real.samples, real.events, (unsigned long long)real.hash);
    printf("stand-in and real libpcaudio: %ld samples, %ld events, hash %016llx\n", mine.samples, mine.events,
           (unsigned long long)mine.hash);
}

static void test_real_one_loaded(void) {
    outcome o = run(NULL, 1);
    CHECK(!o.error[0], "%s", o.error);
    CHECK(o.real_one && !o.stand_in, "real libpcaudio mapped %d, stand-in %d", o.real_one, o.stand_in);
    CHECK(o.samples > 22050, "%ld samples", o.samples);
}

/* What a synthesis started ahead gave, in a child of this test that has
 * not loaded the library, with FG_ESPEAK_CHILD set to `child`: the job's
 * program, the faults of writing 16 MB written before the job began, the
 * output's hash. */
typedef struct ahead {
    char exe[512];
    long faults, pages;
    uint64_t hash;
    size_t samples, phonemes;
    char error[256];
} ahead;

static void begin_in_child(int fd, const char *child) {
    ahead a = {.hash = 14695981039346656037ull};
    setenv("FG_ESPEAK_CHILD", child, 1);
    size_t bytes = (size_t)16 << 20;
    long pg = sysconf(_SC_PAGESIZE);
    char *buf = malloc(bytes);
    if (buf) memset(buf, 1, bytes);
    a.pages = (long)(bytes / (size_t)pg);
    fg_espeak_job *job = buf ? fg_espeak_begin(line, "en-us", 175, 50, a.error, sizeof a.error) : NULL;
    if (job) {
        char proc[64];
        snprintf(proc, sizeof proc, "/proc/%ld/exe", (long)fg_espeak_job_pid(job));
        ssize_t n = readlink(proc, a.exe, sizeof a.exe - 1);
        a.exe[n > 0 ? n : 0] = 0;
        struct rusage r0, r1;
        getrusage(RUSAGE_SELF, &r0);
        for (size_t i = 0; i < bytes; i += (size_t)pg) buf[i]++; /* while the job runs */
        getrusage(RUSAGE_SELF, &r1);
        a.faults = r1.ru_minflt - r0.ru_minflt;
        fg_utterance u;
        if (fg_espeak_finish_into(job, NULL, NULL, &u, a.error, sizeof a.error) == 0) {
            got.hash = a.hash;
            for (size_t i = 0; i < u.sample_count; i++) {
                uint32_t v;
                memcpy(&v, &u.samples[i], sizeof v);
                mix(v);
            }
            for (size_t i = 0; i < u.count; i++) {
                for (const char *c = u.phonemes[i].symbol; *c; c++) mix((uint64_t)(unsigned char)*c);
                mix((uint64_t)(u.phonemes[i].start * 1e6)), mix((uint64_t)(u.phonemes[i].end * 1e6));
            }
            a.hash = got.hash, a.samples = u.sample_count, a.phonemes = u.count;
            fg_utterance_free(&u);
        }
        fg_espeak_job_free(job);
    } else if (!a.error[0]) {
        snprintf(a.error, sizeof a.error, "out of memory");
    }
    free(buf);
    ssize_t n = write(fd, &a, sizeof a);
    _exit(n == (ssize_t)sizeof a ? 0 : 1);
}

static ahead run_ahead(const char *child) {
    ahead a = {0};
    int p[2];
    if (pipe(p)) return a;
    pid_t pid = fork();
    if (pid == 0) {
        close(p[0]);
        begin_in_child(p[1], child);
    }
    close(p[1]);
    if (read(p[0], &a, sizeof a) != (ssize_t)sizeof a) snprintf(a.error, sizeof a.error, "the child said nothing");
    close(p[0]);
    waitpid(pid, NULL, 0);
    return a;
}

static void test_own_program(const char *program) {
    char self[512];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    self[n > 0 ? n : 0] = 0;
    ahead spawned = run_ahead(program), forked = run_ahead("fork");
    CHECK(!spawned.error[0], "with the program: %s", spawned.error);
    CHECK(!forked.error[0], "forked: %s", forked.error);
    if (spawned.error[0] || forked.error[0]) return;
    CHECK_STR(spawned.exe, program);
    CHECK_STR(forked.exe, self);
    CHECK(spawned.samples > 22050 && spawned.phonemes > 10, "%zu samples, %zu phonemes", spawned.samples,
          spawned.phonemes);
    CHECK(spawned.samples == forked.samples && spawned.phonemes == forked.phonemes && spawned.hash == forked.hash,
          "program: %zu samples, %zu phonemes, hash %016llx; fork: %zu, %zu, %016llx", spawned.samples,
          spawned.phonemes, (unsigned long long)spawned.hash, forked.samples, forked.phonemes,
          (unsigned long long)forked.hash);
    /* A fork write-protects the 16 MB: every page faults (a copy while the
     * child lives); beside the program none does. */
    CHECK(spawned.faults < spawned.pages / 10, "%ld faults writing %ld pages beside the program", spawned.faults,
          spawned.pages);
    CHECK(forked.faults > forked.pages / 2, "%ld faults writing %ld pages beside a fork: the measure is blind",
          forked.faults, forked.pages);
    printf("writing %ld pages while the synthesis runs: %ld faults beside the program, %ld beside a fork\n",
           spawned.pages, spawned.faults, forked.faults);
}

int main(int argc, char **argv) {
    const char *t = argc > 1 ? argv[1] : "";
    if (!strcmp(t, "stand_in")) test_stand_in();
    else if (!strcmp(t, "real_one_loaded")) test_real_one_loaded();
    else if (!strcmp(t, "own_program") && argc > 2) test_own_program(argv[2]);
    else {
        fprintf(stderr, "usage: test_espeak_lib stand_in|real_one_loaded|own_program PROGRAM\n");
        return 2;
    }
    TEST_DONE();
}
