/* The recorded line's readers against hostile files: a 100k-interval
 * TextGrid in well under a second, WAVs with NaN / Inf / absurd samples or
 * rates refused naming the sample, FIFOs refused rather than waited on,
 * times before the audio refused naming the line.
 *
 * usage: test_speech_readers TEST WORK_DIR */
#define _POSIX_C_SOURCE 200809L
#include "fg_check.h"
#include "fg_recorded.h"

#include <dirent.h>
#include <math.h>
#include <sndfile.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char *work_dir;

static const char *path_in(const char *name) {
    static char buf[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", work_dir, name);
    return buf[k];
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* A mono 32-bit float WAV of `n` samples at `rate`, sample `at` = `bad`. */
static int write_float_wav(const char *path, int rate, size_t n, size_t at, float bad) {
    SF_INFO info = {0};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE *f = sf_open(path, SFM_WRITE, &info);
    if (!f) return -1;
    float *buf = calloc(n, sizeof *buf);
    for (size_t i = 0; i < n; i++) buf[i] = 0.1f * (float)sin(0.05 * (double)i);
    if (at < n) buf[at] = bad;
    sf_command(f, SFC_SET_CLIPPING, NULL, SF_FALSE);
    sf_count_t w = sf_write_float(f, buf, (sf_count_t)n);
    sf_close(f);
    free(buf);
    return w == (sf_count_t)n ? 0 : -1;
}

/* A 16-bit PCM WAV header claiming `rate` Hz, then `n` silent samples
 * (written by hand: libsndfile would not write such rates). */
static void write_pcm_wav(const char *path, uint32_t rate, uint32_t n) {
    FILE *f = fopen(path, "wb");
    uint32_t data = 2 * n, riff = 36 + data, fmt_len = 16, byte_rate = rate * 2u;
    uint16_t pcm = 1, ch = 1, align = 2, bits = 16;
    fwrite("RIFF", 1, 4, f);
    fwrite(&riff, 4, 1, f);
    fwrite("WAVEfmt ", 1, 8, f);
    fwrite(&fmt_len, 4, 1, f);
    fwrite(&pcm, 2, 1, f);
    fwrite(&ch, 2, 1, f);
    fwrite(&rate, 4, 1, f);
    fwrite(&byte_rate, 4, 1, f);
    fwrite(&align, 2, 1, f);
    fwrite(&bits, 2, 1, f);
    fwrite("data", 1, 4, f);
    fwrite(&data, 4, 1, f);
    for (uint32_t i = 0; i < n; i++) fwrite(&(int16_t){0}, 2, 1, f);
    fclose(f);
}

static int open_fds(void) {
    DIR *d = opendir("/proc/self/fd");
    int n = 0;
    while (d && readdir(d)) n++;
    if (d) closedir(d);
    return n;
}

static void expect_audio_error(const char *path, const char *msg) {
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char err[768] = "";
    int rc = fg_audio_read(path, &u, err, sizeof err);
    CHECK(rc == FG_EINVAL || rc == FG_EIO);
    CHECK(u.samples == NULL);
    CHECK_CONTAINS(err, msg);
    printf("  error: %s\n", err);
    fg_utterance_free(&u);
}

static void test_wav(void) {
    const char *p = path_in("bad.wav");
    CHECK(write_float_wav(p, 16000, 1000, 5, NAN) == 0);
    expect_audio_error(p, "bad.wav: sample 5 (channel 1) is nan: not a finite sample in [-100, 100]");
    CHECK(write_float_wav(p, 16000, 1000, 7, INFINITY) == 0);
    expect_audio_error(p, "bad.wav: sample 7 (channel 1) is inf");
    CHECK(write_float_wav(p, 16000, 1000, 999, 1e30f) == 0);
    expect_audio_error(p, "bad.wav: sample 999 (channel 1) is 1e+30");
    write_pcm_wav(p, 2147483647u, 100);
    expect_audio_error(p, "bad.wav: sample rate 2147483647 Hz is outside 8000..192000 Hz");
    write_pcm_wav(p, 4000, 100);
    expect_audio_error(p, "bad.wav: sample rate 4000 Hz is outside 8000..192000 Hz");
    write_pcm_wav(p, 16000, 0);
    expect_audio_error(p, "bad.wav: audio has no samples");
    /* A good float file with a little headroom over full scale reads. */
    CHECK(write_float_wav(p, 48000, 4800, 10, 1.5f) == 0);
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char err[768] = "";
    CHECK(fg_audio_read(p, &u, err, sizeof err) == FG_OK);
    CHECK(u.sample_count == 4800 && u.sample_rate == 48000);
    fg_utterance_free(&u);
    /* Refusals close the file. */
    int before = open_fds();
    write_pcm_wav(p, 4000, 100);
    for (int i = 0; i < 50; i++) fg_audio_read(p, &u, err, sizeof err);
    CHECK(open_fds() == before);
}

/* A FIFO as the audio or the alignment: an error, not a wait for a writer
 * (the alarm fails the test where it would hang). */
static void test_fifo(void) {
    const char *fifo = path_in("fifo"), *wav = path_in("ok.wav");
    unlink(fifo);
    CHECK(mkfifo(fifo, 0600) == 0);
    CHECK(write_float_wav(wav, 16000, 16000, 99999, 0) == 0);
    alarm(20);
    expect_audio_error(fifo, "fifo: cannot read audio: not a regular file");
    fg_utterance u;
    char err[768] = "";
    CHECK(fg_recorded_load(wav, fifo, FG_ALIGN_AUTO, NULL, &u, NULL, NULL, err, sizeof err) == FG_EIO);
    CHECK_CONTAINS(err, "fifo: cannot open: not a regular file");
    alarm(0);
    unlink(fifo);
}

/* A TextGrid with `n` phones and `n` words (one phone per word, every
 * other word a pause). */
static void write_textgrid(const char *path, size_t n) {
    FILE *f = fopen(path, "w");
    double d = 0.01, T = (double)n * d;
    fprintf(f, "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n%.6f\n<exists>\n2\n", T);
    const char *tiers[] = {"words", "phones"};
    for (int t = 0; t < 2; t++) {
        fprintf(f, "\"IntervalTier\"\n\"%s\"\n0\n%.6f\n%zu\n", tiers[t], T, n);
        for (size_t i = 0; i < n; i++)
            fprintf(f, "%.6f\n%.6f\n\"%s\"\n", (double)i * d, (double)(i + 1) * d,
                    t == 0 ? (i % 2 ? "" : "word") : (i % 2 ? "sil" : "AA1"));
    }
    fclose(f);
}

static void test_textgrid_big(void) {
    const char *p = path_in("big.TextGrid");
    write_textgrid(p, 100000);
    fg_utterance u;
    char err[768] = "";
    double t0 = now_s();
    int rc = fg_alignment_read(p, FG_ALIGN_AUTO, NULL, &u, NULL, NULL, err, sizeof err);
    double dt = now_s() - t0;
    printf("  100000 intervals: %.3f s\n", dt);
    CHECK(rc == FG_OK);
    CHECK(dt < 5);
    if (rc == FG_OK) {
        CHECK(u.count == 100000);
        CHECK(u.phonemes[0].word == 0 && u.phonemes[2].word == 1 && u.phonemes[99998].word == 49999);
        CHECK(u.phonemes[1].word == -1);
        fg_utterance_free(&u);
    }
}

/* Times before the audio starts, refused where they are read. */
static void test_negative_times(void) {
    struct {
        const char *name, *text, *msg;
    } cases[] = {
        {"neg.tsv", "0.0\tX\n-1.5\tA\n", "neg.tsv:2: cue at -1.5 s is before the audio starts"},
        {"neg.json", "{\"phonemes\":[{\"symbol\":\"a\",\"start\":-2,\"end\":0.5}]}",
         "neg.json: phonemes[0]: times -2..0.5 are not valid (negative or not finite)"},
        {"neg.TextGrid",
         "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n"
         "0\n1\n2\n-0.5\n0.5\n\"a\"\n0.5\n1\n\"\"\n",
         "neg.TextGrid:12: interval 1 of tier \"phones\" starts at -0.5, before the audio"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        FILE *f = fopen(path_in(cases[i].name), "w");
        fputs(cases[i].text, f);
        fclose(f);
        fg_utterance u;
        char err[768] = "";
        CHECK(fg_alignment_read(path_in(cases[i].name), FG_ALIGN_AUTO, NULL, &u, NULL, NULL, err, sizeof err) ==
              FG_EINVAL);
        CHECK_CONTAINS(err, cases[i].msg);
        printf("  error: %s\n", err);
    }
}

static void on_warn(void *ctx, const char *msg) { snprintf(ctx, 512, "%s", msg); }

/* An alignment ending past its audio is refused at the line (or entry)
 * holding the bad time, naming the gap; one ending well before it is
 * warned about, naming the gap. */
static void test_alignment_end(void) {
    char wav[1024], long_wav[1024];
    snprintf(wav, sizeof wav, "%s", path_in("end.wav"));
    snprintf(long_wav, sizeof long_wav, "%s", path_in("end3.wav"));
    CHECK(write_float_wav(wav, 16000, 16000, 0, 0.0f) == 0); /* 1 s */
    struct {
        const char *name, *text, *msg;
    } past[] = {
        {"past.tsv", "0.0\tX\n0.5\tA\n1.8\tX\n",
         "past.tsv:3: cue at 1.8 s is 0.800 s after the audio's end at 1.000 s"},
        {"past.json",
         "{\"phonemes\":[{\"symbol\":\"a\",\"start\":0,\"end\":0.5},{\"symbol\":\"m\",\"start\":0.5,\"end\":2.5}]}",
         "past.json: phonemes[1].end: 2.5 s is 1.500 s after the audio's end at 1.000 s"},
        {"past.TextGrid",
         "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n"
         "0\n1\n2\n0\n0.5\n\"a\"\n0.5\n3\n\"m\"\n",
         "past.TextGrid:15: interval 2 of tier \"phones\" (\"m\") ends at 3 s, 2.000 s after the audio's end at 1.000 "
         "s"},
        {"xmax.TextGrid",
         "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n4\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n"
         "0\n1\n1\n0\n0.5\n\"a\"\n",
         "xmax.TextGrid:4:1: the TextGrid ends (xmax) at 4 s, 3.000 s after the audio's end"},
    };
    for (size_t i = 0; i < sizeof past / sizeof *past; i++) {
        FILE *f = fopen(path_in(past[i].name), "w");
        fputs(past[i].text, f);
        fclose(f);
        fg_utterance u;
        char err[768] = "";
        CHECK(fg_recorded_load(wav, path_in(past[i].name), FG_ALIGN_AUTO, NULL, &u, NULL, NULL, err, sizeof err) ==
              FG_EINVAL);
        CHECK_CONTAINS(err, past[i].msg);
        printf("  error: %s\n", err);
    }
    /* 3 s of audio, 0.5 s of alignment: kept, with a warning. */
    CHECK(write_float_wav(long_wav, 16000, 48000, 0, 0.0f) == 0);
    FILE *f = fopen(path_in("short.json"), "w");
    fputs("{\"phonemes\":[{\"symbol\":\"a\",\"start\":0.1,\"end\":0.5}]}", f);
    fclose(f);
    fg_utterance u;
    char err[768] = "", warned[512] = "";
    CHECK(fg_recorded_load(long_wav, path_in("short.json"), FG_ALIGN_AUTO, NULL, &u, on_warn, warned, err,
                           sizeof err) == 0);
    CHECK_CONTAINS(warned, "short.json: the alignment ends at 0.500 s, 2.500 s before the audio's end at 3.000 s");
    printf("  warning: %s\n", warned);
    fg_utterance_free(&u);
}

/* A claimed interval count the file cannot hold: refused before any
 * allocation (it was calloc'ed first: 10M intervals from 100 bytes). */
static void test_textgrid_count(void) {
    const char *p = path_in("count.TextGrid");
    FILE *f = fopen(p, "w");
    fputs("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n\"IntervalTier\"\n"
          "\"phones\"\n0\n1\n9999999\n0\n1\n\"a\"\n",
          f);
    fclose(f);
    fg_utterance u;
    char err[768] = "";
    CHECK(fg_alignment_read(p, FG_ALIGN_AUTO, NULL, &u, NULL, NULL, err, sizeof err) == FG_EINVAL);
    CHECK_CONTAINS(err,
                   "count.TextGrid:11:1: malformed TextGrid: 9999999 intervals do not fit in the rest of the file");
    printf("  error: %s\n", err);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s TEST WORK_DIR\n", argv[0]);
        return 2;
    }
    work_dir = argv[2];
    const char *t = argv[1];
    if (!strcmp(t, "wav")) test_wav();
    else if (!strcmp(t, "fifo")) test_fifo();
    else if (!strcmp(t, "textgrid_big")) test_textgrid_big();
    else if (!strcmp(t, "negative_times")) test_negative_times();
    else if (!strcmp(t, "textgrid_count")) test_textgrid_count();
    else if (!strcmp(t, "alignment_end")) test_alignment_end();
    else {
        fprintf(stderr, "unknown test %s\n", t);
        return 2;
    }
    TEST_DONE();
}
