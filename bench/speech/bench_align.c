/* bench_align — a recorded line into timed phonemes, against PocketSphinx's
 * own recognizer (pocketsphinx_continuous with its US English language
 * model and dictionary: the path Rhubarb Lip Sync takes) on the same audio.
 *
 *   bench_align [--runs N] [--short] [--runner PATH]
 *
 * The line: espeak-ng reading a text of about 60 s (--short: 3 s), written
 * to a 22050 Hz WAV; what fg.speech.align/1 does in process():
 *   1. audio + transcript → phonemes (read the WAV, resample, align; the
 *      line is aligned in pieces cut at its pauses);
 *   2. audio alone → phonemes (phone recognition);
 *   3. with --runner: `facegraph run` of the whole recorded line (align,
 *      viseme spline, default head, deformer) → glTF + WAV + cues, caches
 *      off, start-up included.
 * The baseline reads a 16 kHz copy (it cannot resample).  Runs alternate
 * so both sides see the same load; medians of wall and CPU time, real-time
 * factors and ratios.  Everything runs on one core (no threads). */
#define _DEFAULT_SOURCE
#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700 /* nftw */
#include "fg_aligner.h"
#include "fg_recorded.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <sndfile.h>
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

static const char *text_60s =
    "The north wind and the sun were disputing which was the stronger, when a traveler came along wrapped in a "
    "warm cloak. They agreed that the one who first succeeded in making the traveler take his cloak off should be "
    "considered stronger than the other. Then the north wind blew as hard as he could, but the more he blew the "
    "more closely did the traveler fold his cloak around him; and at last the north wind gave up the attempt. "
    "Then the sun shone out warmly, and immediately the traveler took off his cloak. And so the north wind was "
    "obliged to confess that the sun was the stronger of the two. My mother made a map of Maine, but Bob lost it "
    "by the pier. Where are you going? We will meet at the big blue boat at nine, and then we can talk about the "
    "weather for a little while. Please call Stella. Ask her to bring these things with her from the store: six "
    "spoons of fresh snow peas, five thick slabs of blue cheese, and maybe a snack for her brother Bob. We also "
    "need a small plastic snake and a big toy frog for the kids. She can scoop these things into three red bags, "
    "and we will go meet her Wednesday at the train station.";
static const char *text_short = "Papa bought a mop, and the boy is home.";

/* The run's folder (WAVs, graph, outputs): removed at exit. */
static char work_dir[] = "/tmp/bench_align_XXXXXX";

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static void remove_work_dir(void) { nftw(work_dir, remove_entry, 8, FTW_DEPTH | FTW_PHYS); }

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* argv to its exit (stdout, stderr to /dev/null): wall seconds, CPU in *cpu;
 * -1 if it failed. */
static double run_process(char *const *argv, double *cpu) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    double t0 = now_s();
    pid_t pid;
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        fprintf(stderr, "bench_align: cannot run %s: %s\n", argv[0], strerror(rc));
        return -1;
    }
    int st = 0;
    struct rusage ru;
    while (wait4(pid, &st, 0, &ru) < 0 && errno == EINTR) {}
    double t = now_s() - t0;
    *cpu =
        (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        fprintf(stderr, "bench_align: %s failed (status %d)\n", argv[0], st);
        return -1;
    }
    return t;
}

static int write_wav(const char *path, const float *x, size_t n, int rate) {
    SF_INFO info = {0};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE *f = sf_open(path, SFM_WRITE, &info);
    if (!f) return -1;
    sf_count_t w = sf_writef_float(f, x, (sf_count_t)n);
    sf_close(f);
    return w == (sf_count_t)n ? 0 : -1;
}

/* One alignment as the node runs it: read, resample, align. */
static size_t pieces; /* of the last alignment with the transcript */

static double run_ours(const char *wav, const char *text, double *cpu, size_t *phonemes) {
    double t0 = now_s(), c0 = cpu_s();
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char err[1024];
    fg_align_report rep;
    fg_align_opts o = {text, "en-us", FG_ALIGN_METHOD_AUTO, FG_ALIGN_MIN_CONFIDENCE, wav};
    if (fg_audio_read(wav, &u, err, sizeof err) != 0 ||
        fg_align_audio(&u, &o, &rep, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "bench_align: %s\n", err);
        fg_utterance_free(&u);
        return -1;
    }
    *phonemes = u.count;
    if (text) pieces = rep.pieces;
    fg_utterance_free(&u);
    *cpu = cpu_s() - c0;
    return now_s() - t0;
}

static double run_baseline(const char *wav16k, double *cpu) {
    char *argv[] = {"pocketsphinx_continuous",
                    "-infile",
                    (char *)wav16k,
                    "-hmm",
                    FG_SPHINX_MODEL_DIR "/en-us/en-us",
                    "-lm",
                    FG_SPHINX_MODEL_DIR "/en-us/en-us.lm.bin",
                    "-dict",
                    FG_SPHINX_MODEL_DIR "/en-us/cmudict-en-us.dict",
                    "-logfn",
                    "/dev/null",
                    NULL};
    return run_process(argv, cpu);
}

static int write_graph(const char *path, const char *wav, const char *text) {
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fprintf(f,
            "{\"facegraph\": 1, \"nodes\": {\n"
            " \"speech\": {\"type\": \"fg.speech.align/1\", \"params\": {\"audio\": \"%s\", \"transcript\": \"%s\"}},\n"
            " \"lips\": {\"type\": \"fg.viseme.spline/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\"}},\n"
            " \"head\": {\"type\": \"fg.head.default/1\"},\n"
            " \"deform\": {\"type\": \"fg.face.deformer/1\", \"inputs\": {\"mesh\": \"head.mesh\", \"speech\": "
            "\"lips.motion\"}},\n"
            " \"wav\": {\"type\": \"fg.export.wav/1\", \"inputs\": {\"audio\": \"speech.audio\"}, \"params\": "
            "{\"out\": \"line.wav\"}},\n"
            " \"gltf\": {\"type\": \"fg.export.gltf/1\", \"inputs\": {\"mesh\": \"head.mesh\", \"motion\": "
            "\"deform.motion\"}, "
            "\"params\": {\"out\": \"line.glb\"}},\n"
            " \"cues\": {\"type\": \"fg.export.cues/1\", \"inputs\": {\"phonemes\": \"speech.phonemes\", \"alpha\": "
            "\"lips.alpha\"}, "
            "\"params\": {\"out\": \"line_cues\"}}}}\n",
            wav, text);
    return fclose(f);
}

static void report(const char *what, double T, double *w, double *c, double *bw, double *bc, int runs) {
    double mw = bench_median(w, (size_t)runs), mc = bench_median(c, (size_t)runs);
    printf("%-34s wall %7.3f s (%6.1fx real time)  CPU %7.3f s (%6.1fx real time)", what, mw, T / mw, mc, T / mc);
    if (bw) {
        double bmw = bench_median(bw, (size_t)runs), bmc = bench_median(bc, (size_t)runs);
        printf("  | baseline wall %.3f s, CPU %.3f s: ours %.2fx wall, %.2fx CPU", bmw, bmc, mw / bmw, mc / bmc);
    }
    printf("\n");
}

int main(int argc, char **argv) {
    int runs = 5, shortline = 0;
    const char *runner = NULL;
    char runner_buf[4096];
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--runs") && i + 1 < argc) runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--short")) shortline = 1;
        else if (!strcmp(argv[i], "--runner") && i + 1 < argc) runner = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--runs N] [--short] [--runner PATH]\n", argv[0]);
            return 2;
        }
    }
    if (runs < 1 || runs > 100) runs = 5;
    if (runner && !*runner) runner = bench_runner_beside_self(runner_buf, sizeof runner_buf);
    const char *text = shortline ? text_short : text_60s;
    if (!mkdtemp(work_dir)) {
        perror("mkdtemp");
        return 1;
    }
    atexit(remove_work_dir);
    const char *dir = work_dir;
    char wav[256], wav16[256], graph[256], out[256];
    snprintf(wav, sizeof wav, "%s/line.wav", dir);
    snprintf(wav16, sizeof wav16, "%s/line16k.wav", dir);
    snprintf(graph, sizeof graph, "%s/line.json", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    fg_utterance u;
    char err[512];
    if (fg_espeak_synth(text, "en-us", 175, 50, &u, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    short *pcm;
    size_t n16;
    if (write_wav(wav, u.samples, u.sample_count, u.sample_rate) != 0 ||
        fg_align_resample16k(u.samples, u.sample_count, u.sample_rate, &pcm, &n16) != 0) {
        fprintf(stderr, "bench_align: cannot write %s\n", wav);
        return 1;
    }
    float *f16 = malloc(n16 * sizeof *f16);
    for (size_t i = 0; i < n16; i++) f16[i] = pcm[i] / 32768.0f;
    if (write_wav(wav16, f16, n16, 16000) != 0) return 1;
    free(f16);
    free(pcm);
    double T = u.duration;
    fg_utterance_free(&u);
    printf("bench_align: a %.1f s line (espeak-ng en-us, 22050 Hz WAV), %d runs, medians\n", T, runs);

    double *w = calloc(8 * (size_t)runs, sizeof *w), *c = w + runs, *bw = w + 2 * runs, *bc = w + 3 * runs,
           *aw = w + 4 * runs, *ac = w + 5 * runs, *gw = w + 6 * runs, *gc = w + 7 * runs;
    size_t count = 0;
    for (int r = 0; r < runs; r++) {
        if ((bw[r] = run_baseline(wav16, &bc[r])) < 0) return 1;
        if ((w[r] = run_ours(wav, text, &c[r], &count)) < 0) return 1;
        if ((aw[r] = run_ours(wav, NULL, &ac[r], &count)) < 0) return 1;
    }
    report("audio + transcript -> phonemes", T, w, c, bw, bc, runs);
    printf("  (aligned in %zu pieces cut at its pauses)\n", pieces);
    report("audio alone -> phonemes", T, aw, ac, bw, bc, runs);
    if (runner) {
        if (write_graph(graph, wav, text) != 0) return 1;
        for (int r = 0; r < runs; r++) {
            char *args[] = {(char *)runner, "run", graph, "--out", out, "--quiet", "--no-cache", NULL};
            if ((gw[r] = run_process(args, &gc[r])) < 0) return 1;
        }
        report("recorded line -> glTF + WAV + cues", T, gw, gc, NULL, NULL, runs);
    }
    free(w);
    return 0;
}
