/* bench_speech — text → phonemes + audio + α track, against the espeak-ng
 * CLI alone writing the same line's WAV (the TTS engine is the floor).
 *
 *   bench_speech [--runs N] [--short] [--text TEXT] [--runner PATH]
 *
 * 1. In process, "ours" is what a graph fg.tts.espeak/1 → fg.viseme.spline/1
 *    does, through the functions the nodes call: process() synthesizes the
 *    line (espeak-ng in a fresh child process) straight into its audio
 *    buffer (zeroed fresh memory, as the host's buffer_alloc gives) and
 *    copies the phonemes out, the spline node loads the viseme model
 *    (computed at build time) when created, places the knots and
 *    evaluates the spline at 100 fps.  Validation synthesizes nothing (it
 *    checks the voice against a cached list: well under 1 ms).  The
 *    baseline runs `espeak-ng -v VOICE -s RATE -p PITCH -w FILE TEXT` as a
 *    new process.  Both sides must produce the same samples.
 * 2. With --runner: the `facegraph run` process on that two-node graph
 *    against the same CLI process (start-up and plugin loading included).
 *
 * Runs alternate (baseline, ours) so both see the same machine load.  Wall
 * time and CPU time (user + system, children included) are reported as
 * medians with their ratios; on a busy shared machine the CPU time is the
 * steadier figure. */
#define _DEFAULT_SOURCE /* wait4, mkdtemp */
#define _POSIX_C_SOURCE 200809L
#include "fg_speech.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "../bench_stats.h"

extern char **environ;

/* 10.0 s at 175 words/min with espeak-ng's en-us voice (+ a 50 ms lead-in). */
static const char *line_10s =
    "My mother made a map of Maine, but Bob lost it by the pier. Where are you going? "
    "We will meet at the big blue boat at nine, and then we can talk about the weather for a little while.";
static const char *line_short = "Papa bought a mop.";

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU seconds of this process (all threads) and of its waited-for children. */
static double cpu_s(void) {
    struct timespec ts;
    struct rusage b;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    getrusage(RUSAGE_CHILDREN, &b);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec + (double)(b.ru_utime.tv_sec + b.ru_stime.tv_sec) +
           1e-6 * (double)(b.ru_utime.tv_usec + b.ru_stime.tv_usec);
}

/* Run argv (stdout to /dev/null) to its exit; wall seconds, CPU seconds in
 * *cpu (from wait4), or -1 if it could not run or did not exit 0. */
static double run_process(char *const *argv, double *cpu) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    double t0 = now_s();
    pid_t pid;
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        fprintf(stderr, "bench_speech: cannot run %s: %s\n", argv[0], strerror(rc));
        return -1;
    }
    int st = 0;
    struct rusage ru;
    while (wait4(pid, &st, 0, &ru) < 0 && errno == EINTR) {}
    double t = now_s() - t0;
    *cpu =
        (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        fprintf(stderr, "bench_speech: %s failed (status %d)\n", argv[0], st);
        return -1;
    }
    return t;
}

/* The baseline: the espeak-ng CLI writing the WAV. */
static double run_cli(const char *text, const char *voice, int rate, int pitch, const char *wav, double *cpu) {
    char rs[16], ps[16];
    snprintf(rs, sizeof rs, "%d", rate);
    snprintf(ps, sizeof ps, "%d", pitch);
    char *argv[] = {"espeak-ng", "-v", (char *)voice, "-s", rs, "-p", ps, "-w", (char *)wav, (char *)text, NULL};
    return run_process(argv, cpu);
}

typedef struct ours_times {
    double total, cpu, synth, copy, model, spline, csynth, ccopy, cmodel;
} ours_times;

/* The host's buffer_alloc: zeroed memory of its own. */
static float *fresh_alloc(void *ctx, size_t n) {
    (void)ctx;
    return calloc(n ? n : 1, sizeof(float));
}

/* The phonemes into memory of their own, as the node copies them into its
 * phonemes buffer. */
static int copy_phonemes(const fg_utterance *u) {
    fg_phoneme *p = calloc(u->count ? u->count : 1, sizeof *p);
    if (!p) return -1;
    int rc = 0;
    for (size_t i = 0; i < u->count; i++) {
        size_t n = strlen(u->phonemes[i].symbol) + 1;
        char *s = malloc(n);
        if (!s) {
            rc = -1;
            break;
        }
        memcpy(s, u->phonemes[i].symbol, n);
        p[i] = u->phonemes[i];
        p[i].symbol = s;
    }
    for (size_t i = 0; i < u->count; i++)
        if (p[i].symbol != u->phonemes[i].symbol) free((char *)p[i].symbol);
    free(p);
    return rc;
}

/* Ours: what the two nodes do.  Keeps the utterance in *u (caller frees
 * it and u->samples). */
static int run_ours(const char *text, const char *voice, int rate, int pitch, double fps, ours_times *t,
                    fg_utterance *u, size_t *frames_out) {
    char err[512];
    fg_viseme_model m;
    double c0 = cpu_s(), t0 = now_s();
    /* fg.tts.espeak/1: process() synthesizes into its audio buffer ... */
    if (fg_espeak_synth_into(text, voice, rate, pitch, fresh_alloc, NULL, u, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    double t1 = now_s(), c1 = cpu_s();
    /* ... and copies the phonemes into its phonemes buffer. */
    int rc = copy_phonemes(u);
    if (rc != 0) return -1;
    double t2 = now_s(), c2 = cpu_s();
    /* fg.viseme.spline/1: create() loads the model, process() the track. */
    if (fg_viseme_model_prebuilt(&m, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    double t3 = now_s(), c3 = cpu_s();
    size_t frames = (size_t)floor(u->duration * fps + 1e-9) + 1;
    fg_viseme_knot *k = malloc(FG_VISEME_KNOTS_MAX(u->count) * sizeof *k);
    float *a = malloc(frames * FG_VISEME_PARAMS * sizeof *a);
    rc = -1;
    if (k && a) {
        size_t nk = fg_viseme_knots(u->phonemes, u->count, u->duration, &m, k);
        rc = fg_viseme_spline_eval(k, nk, &m, fps, frames, a);
    }
    double t4 = now_s();
    free(k);
    free(a);
    fg_viseme_model_free(&m);
    t->cpu = cpu_s() - c0;
    t->csynth = c1 - c0;
    t->ccopy = c2 - c1;
    t->cmodel = c3 - c2;
    t->synth = t1 - t0;
    t->copy = t2 - t1;
    t->model = t3 - t2;
    t->spline = t4 - t3;
    t->total = t4 - t0;
    *frames_out = frames;
    return rc;
}

/* The CLI's WAV (16-bit mono PCM, 44-byte header from espeak-ng) must hold
 * our samples: the two sides did the same synthesis. */
static int same_audio(const char *wav, const fg_utterance *u) {
    FILE *f = fopen(wav, "rb");
    if (!f) return 0;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 44, SEEK_SET);
    size_t n = size > 44 ? (size_t)(size - 44) / 2 : 0;
    int16_t *pcm = malloc((n ? n : 1) * sizeof *pcm);
    size_t got = pcm ? fread(pcm, sizeof *pcm, n, f) : 0;
    fclose(f);
    /* A line espeak-ng starts at sample 0 gets a silent lead-in from us. */
    size_t lead = u->sample_count >= n ? u->sample_count - n : 0;
    int ok = pcm && got == n && n + lead == u->sample_count && lead <= (size_t)u->sample_rate / 10;
    for (size_t i = 0; ok && i < lead; i++) ok = u->samples[i] == 0.0f;
    for (size_t i = 0; ok && i < n; i++) ok = lroundf(u->samples[lead + i] * 32768.0f) == pcm[i];
    free(pcm);
    if (!ok)
        fprintf(stderr, "bench_speech: our audio (%zu samples) is not the CLI's (%zu samples)\n", u->sample_count, n);
    return ok;
}

/* The two-node graph the runner runs. */
static int write_graph(const char *path, const char *text, const char *voice) {
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f,
            "{\"facegraph\": 1, \"nodes\": {\n \"speech\": {\"type\": \"fg.tts.espeak/1\", \"params\": "
            "{\"voice\": \"%s\", \"rate\": 175, \"pitch\": 50, \"text\": \"",
            voice);
    for (const char *c = text; *c; c++) {
        if (*c == '"' || *c == '\\') fputc('\\', f);
        fputc(*c, f);
    }
    fprintf(f, "\"}},\n \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": "
               "\"speech.phonemes\"}}}}\n");
    return fclose(f);
}

/* 1 if the runner has --no-cache (node outputs kept between runs would
 * make every run after the first a cache hit, not a synthesis). */
static int runner_has_no_cache(const char *runner) {
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "'%s' --help 2>&1", runner);
    FILE *p = popen(cmd, "r");
    if (!p) return 0;
    char line[512];
    int found = 0;
    while (fgets(line, sizeof line, p))
        if (strstr(line, "--no-cache")) found = 1;
    pclose(p);
    return found;
}

static void report(const char *what, double *wall, double *cpu, int runs) {
    printf("%-44s wall %8.1f ms   cpu %8.1f ms\n", what, 1e3 * bench_median(wall, runs), 1e3 * bench_median(cpu, runs));
}

int main(int argc, char **argv) {
    int runs = 7;
    const char *text = line_10s, *voice = "en-us", *runner = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--runs") && i + 1 < argc) runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--short")) text = line_short;
        else if (!strcmp(argv[i], "--text") && i + 1 < argc) text = argv[++i];
        else if (!strcmp(argv[i], "--runner") && i + 1 < argc) runner = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--runs N] [--short] [--text TEXT] [--runner PATH]\n", argv[0]);
            return 2;
        }
    }
    if (runs < 1 || runs > 1000) {
        fprintf(stderr, "bench_speech: --runs must be 1..1000\n");
        return 2;
    }
    char dir[] = "/tmp/bench_speech_XXXXXX";
    if (!mkdtemp(dir)) {
        perror("bench_speech: mkdtemp");
        return 1;
    }
    char wav[64], graph[64], out[64];
    snprintf(wav, sizeof wav, "%s/cli.wav", dir);
    snprintf(graph, sizeof graph, "%s/line.json", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    int no_cache = runner && runner_has_no_cache(runner);
    if (runner && write_graph(graph, text, voice) != 0) {
        fprintf(stderr, "bench_speech: cannot write %s\n", graph);
        return 1;
    }
    enum { BW, BC, OW, OC, SY, CP, MO, SP, RW, RC, CSY, CCP, CMO, NS };
    double *v[NS];
    for (int i = 0; i < NS; i++)
        if (!(v[i] = calloc((size_t)runs, sizeof(double)))) return 1;
    double T = 0;
    size_t frames = 0, phonemes = 0;
    int rc = 0;
    /* One untimed round first warms the page cache and checks the output. */
    for (int r = -1; r < runs && rc == 0; r++) {
        double bc, b = run_cli(text, voice, 175, 50, wav, &bc);
        ours_times t;
        fg_utterance u;
        if (b < 0 || run_ours(text, voice, 175, 50, 100.0, &t, &u, &frames) != 0) {
            rc = 1;
            break;
        }
        if (r < 0 && !same_audio(wav, &u)) rc = 1;
        T = u.duration;
        phonemes = u.count;
        float *samples = u.samples;
        fg_utterance_free(&u);
        free(samples);
        double rcpu = 0, rw = 0;
        if (runner) {
            char *rargv[] = {
                (char *)runner, "run", graph, "--out", out, "--quiet", no_cache ? "--no-cache" : NULL, NULL};
            if ((rw = run_process(rargv, &rcpu)) < 0) {
                rc = 1;
                break;
            }
        }
        if (r < 0) continue;
        v[BW][r] = b;
        v[BC][r] = bc;
        v[OW][r] = t.total;
        v[OC][r] = t.cpu;
        v[SY][r] = t.synth;
        v[CP][r] = t.copy;
        v[MO][r] = t.model;
        v[SP][r] = t.spline;
        v[RW][r] = rw;
        v[RC][r] = rcpu;
        v[CSY][r] = t.csynth;
        v[CCP][r] = t.ccopy;
        v[CMO][r] = t.cmodel;
    }
    remove(wav);
    remove(graph);
    if (rc == 0) {
        printf("line: %.2f s of speech, %zu phonemes, α %zu frames × %d at 100 fps; %d runs each, alternating\n", T,
               phonemes, frames, FG_VISEME_PARAMS, runs);
        double bw = bench_median(v[BW], runs), bcpu = bench_median(v[BC], runs);
        double ow = bench_median(v[OW], runs), ocpu = bench_median(v[OC], runs);
        report("espeak-ng -w (CLI alone)", v[BW], v[BC], runs);
        report("text -> phonemes + audio + α (the nodes)", v[OW], v[OC], runs);
        report("  synthesis into the audio buffer (process)", v[SY], v[CSY], runs);
        report("  phonemes into their buffer (process)", v[CP], v[CCP], runs);
        report("  viseme model (create, prebuilt)", v[MO], v[CMO], runs);
        printf("  knots + spline (process)                   wall %8.2f ms\n", 1e3 * bench_median(v[SP], runs));
        printf("ratio nodes / CLI: wall %.3f, cpu %.3f (target <= 1.2)\n", ow / bw, ocpu / bcpu);
        if (runner) {
            report("facegraph run (the two-node graph)", v[RW], v[RC], runs);
            printf("ratio runner / CLI: wall %.3f, cpu %.3f (start-up and plugin loading included)\n",
                   bench_median(v[RW], runs) / bw, bench_median(v[RC], runs) / bcpu);
        }
    }
    for (int i = 0; i < NS; i++) free(v[i]);
    if (runner) {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", out);
        if (system(cmd) != 0) rc = rc ? rc : 0;
    }
    rmdir(dir);
    return rc;
}
