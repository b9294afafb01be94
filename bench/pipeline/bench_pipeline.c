/* bench_pipeline — what a user waits for, against espeak-ng in the same run.
 *
 *   1. Text → glTF + WAV (pipeline.json: espeak-ng, viseme spline, three
 *      sampled regions with intensity curves, mixer, default head,
 *      deformer, glTF and WAV exports) for a new line in a fresh
 *      `facegraph run` process whose node cache is warm from earlier lines,
 *      against `espeak-ng -w` on the same line.  The two are interleaved
 *      line by line; medians over the lines.  Target: ratio ≤ 1.5.
 *   2. The video of a 10 s line at 30 fps (1280×720, the exporter's
 *      defaults), wall time against the clip's length.  Target ≤ 2×.
 *
 * usage: bench_pipeline [--runs N (default 20, at most 24)] [--no-video] [--cache-dir DIR]
 * The cache dir (default a fresh one under /tmp) is warmed by two lines
 * first (the default expression database is built there once); each
 * measured line ends in "Take N.", N from the process id, so that it is
 * new to a cache dir kept from an earlier run. */
#define _DEFAULT_SOURCE
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "../bench_stats.h"

extern char **environ;

#ifndef FG_BENCH_PIPELINE_GRAPH
#define FG_BENCH_PIPELINE_GRAPH "pipeline.json"
#endif

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

/* CPU ms (user + system) of the last timed_run's process and its children:
 * on a machine shared with other work, steadier than wall time. */
static double last_cpu_ms;

/* Run argv to completion with stdout/stderr to /dev/null; wall ms, or -1. */
static double timed_run(char *const argv[]) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", 1, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/tmp/bench_pipeline.err", 01101, 0644);
    pid_t pid;
    double t0 = now_ms();
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) return -1;
    double wall = now_ms() - t0;
    last_cpu_ms = (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3;
    return wall;
}

static const char *const lines[] = {
    "The quick brown fox jumps over the lazy dog.",
    "Please call Stella and ask her to bring these things with her.",
    "We also need a small plastic snake and a big toy frog for the kids.",
    "She can scoop these things into three red bags.",
    "Six spoons of fresh snow peas, five thick slabs of blue cheese.",
    "Maybe a snack for her brother Bob.",
    "When the sunlight strikes raindrops in the air, they act as a prism.",
    "The rainbow is a division of white light into many beautiful colors.",
    "These take the shape of a long round arch, with its path high above.",
    "There is, according to legend, a boiling pot of gold at one end.",
    "People look, but no one ever finds it.",
    "When a man looks for something beyond his reach, his friends say so.",
    "Throughout the centuries people have explained the rainbow in various ways.",
    "Some have accepted it as a miracle without physical explanation.",
    "To the Hebrews it was a token that there would be no more universal floods.",
    "The Greeks used to imagine that it was a sign from the gods.",
    "The Norsemen considered the rainbow as a bridge over which the gods passed.",
    "Others have tried to explain the phenomenon physically.",
    "Aristotle thought that the rainbow was caused by reflection of the sun's rays.",
    "Since then physicists have found that it is not reflection, but refraction.",
    "Many complicated ideas about the rainbow have been formed.",
    "The difference in the rainbow depends considerably upon the size of the drops.",
    "The width of the colored band increases as the size of the drops increases.",
    "The actual primary rainbow observed is said to be the effect of superimposition.",
    "If the red of the second bow falls upon the green of the first, the result is white.",
    "A brown dog ran across the wet field toward the old stone barn.",
};
#define LINE_COUNT (sizeof lines / sizeof *lines)

static int run_pipeline(const char *runner, const char *graph, const char *cache, const char *out, const char *text,
                        double *ms, double *cpu) {
    char set[512];
    snprintf(set, sizeof set, "speech.text=%s", text);
    char *argv[] = {(char *)runner, "run",   (char *)graph, "--quiet", "--out", (char *)out, "--cache-dir",
                    (char *)cache,  "--set", set,           "--skip",  "video", NULL};
    *ms = timed_run(argv);
    if (cpu) *cpu = last_cpu_ms;
    return *ms < 0 ? -1 : 0;
}

static int run_espeak(const char *text, const char *wav, double *ms, double *cpu) {
    char *argv[] = {"espeak-ng", "-w", (char *)wav, (char *)text, NULL};
    *ms = timed_run(argv);
    *cpu = last_cpu_ms;
    return *ms < 0 ? -1 : 0;
}

/* The run's folder (outputs, and the node cache unless --cache-dir gave
 * one): some 150 MB of cache entries, removed when the program ends. */
static char work_dir[] = "/tmp/bench_pipeline-XXXXXX";

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path) != 0;
}

static void remove_work_dir(void) { nftw(work_dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS); }

int main(int argc, char **argv) {
    int runs = 20, video = 1;
    const char *cache = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--runs") && i + 1 < argc) runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--no-video")) video = 0;
        else if (!strcmp(argv[i], "--cache-dir") && i + 1 < argc) cache = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--runs N] [--no-video] [--cache-dir DIR]\n", argv[0]);
            return 2;
        }
    }
    if (runs < 1 || (size_t)runs + 2 > LINE_COUNT) runs = (int)LINE_COUNT - 2;
    char runner[4096], *dir = work_dir;
    if (!bench_runner_beside_self(runner, sizeof runner) || !mkdtemp(dir)) return 1;
    atexit(remove_work_dir);
    char cache_buf[4200], out[4200], wav[4200];
    if (!cache) snprintf(cache_buf, sizeof cache_buf, "%s/cache", dir), cache = cache_buf;
    snprintf(out, sizeof out, "%s/out", dir);
    snprintf(wav, sizeof wav, "%s/espeak.wav", dir);
    const char *graph = FG_BENCH_PIPELINE_GRAPH;

    double ms;
    for (size_t i = 0; i < 2; i++) /* warm: the database, the head, earlier lines */
        if (run_pipeline(runner, graph, cache, out, lines[i], &ms, NULL)) {
            fprintf(stderr, "bench_pipeline: %s run %s failed (see /tmp/bench_pipeline.err)\n", runner, graph);
            return 1;
        }
    double *fg = malloc(runs * sizeof *fg), *es = malloc(runs * sizeof *es);
    double *fg_cpu = malloc(runs * sizeof *fg_cpu), *es_cpu = malloc(runs * sizeof *es_cpu);
    /* A kept --cache-dir holds the lines of earlier bench runs: a word
     * of this run's own makes every measured line new to it. */
    unsigned take = (unsigned)getpid() % 900 + 100;
    for (int r = 0; r < runs; r++) {
        char text[256];
        snprintf(text, sizeof text, "%s Take %u.", lines[2 + r], take);
        if (run_espeak(text, wav, &es[r], &es_cpu[r]) ||
            run_pipeline(runner, graph, cache, out, text, &fg[r], &fg_cpu[r])) {
            fprintf(stderr, "bench_pipeline: run %d failed (see /tmp/bench_pipeline.err)\n", r);
            return 1;
        }
    }
    double mf = bench_median(fg, runs), me = bench_median(es, runs);
    printf("pipeline: text -> glTF + WAV, new line, warm cache: median %.1f ms; espeak-ng -w: "
           "median %.1f ms; ratio %.2f (target <= 1.5) over %d lines\n",
           mf, me, mf / me, runs);
    double cf = bench_median(fg_cpu, runs), ce = bench_median(es_cpu, runs);
    printf("pipeline: CPU time (user + system, with child processes): median %.1f ms; espeak-ng -w: "
           "median %.1f ms; ratio %.2f\n",
           cf, ce, cf / ce);
    free(fg);
    free(es);
    free(fg_cpu);
    free(es_cpu);

    if (video) {
        /* About 10 s of speech; the video at its default 30 fps. */
        const char *text = "When the sunlight strikes raindrops in the air, they act as a prism and "
                           "form a rainbow. The rainbow is a division of white light into many "
                           "beautiful colors, a long round arch with its path high above.";
        char set[1024];
        snprintf(set, sizeof set, "speech.text=%s", text);
        char *va[] = {runner,        "run",         (char *)graph, "--quiet", "--out", out,
                      "--cache-dir", (char *)cache, "--set",       set,       NULL};
        if (run_pipeline(runner, graph, cache, out, text, &ms, NULL)) return 1; /* all but the video */
        double t = timed_run(va);
        if (t < 0) {
            fprintf(stderr, "bench_pipeline: the video run failed (see /tmp/bench_pipeline.err)\n");
            return 1;
        }
        char wavpath[4400];
        snprintf(wavpath, sizeof wavpath, "%s/clip.wav", out);
        FILE *f = fopen(wavpath, "rb");
        double seconds = 0;
        if (f) { /* 16-bit mono PCM at 22050 Hz (espeak-ng's rate) after a 44-byte header */
            fseek(f, 0, SEEK_END);
            seconds = (double)(ftell(f) - 44) / 2 / 22050.0;
            fclose(f);
        }
        printf("video: %.1f s line at 30 fps, 1280x720: %.1f ms = %.2f x real time (target <= 2; "
               "the run also re-exports glTF and WAV); CPU time %.1f ms = %.2f x real time\n",
               seconds, t, seconds > 0 ? t / 1e3 / seconds : 0, last_cpu_ms,
               seconds > 0 ? last_cpu_ms / 1e3 / seconds : 0);
    }
    return 0;
}
