/* Unit tests of fg_cues (Rhubarb mouth cues, CSV) and fg_wav. */
/* Each step uses what the one before made: the first failed CHECK ends the
 * test. */
#define FG_CHECK_STOP
#include "fg_check.h"
#include "fg_test_scene.h"

#include "fg_cues.h"
#include "fg_wav.h"

#include <sndfile.h>
#include <unistd.h>

static char shape1(const char *ipa, int cls) {
    char s[2] = {0, 0};
    int n = fg_cues_phoneme_shapes(ipa, cls, s);
    return n == 1 ? s[0] : n == 0 ? '0' : '2';
}

static void test_shapes(void) {
    /* Rhubarb's documented shape per sound class. */
    CHECK(shape1("p", FG_PH_CONSONANT) == 'A');
    CHECK(shape1("b", FG_PH_CONSONANT) == 'A');
    CHECK(shape1("m", FG_PH_CONSONANT) == 'A');
    CHECK(shape1("f", FG_PH_CONSONANT) == 'G');
    CHECK(shape1("v", FG_PH_CONSONANT) == 'G');
    CHECK(shape1("l", FG_PH_CONSONANT) == 'H');
    CHECK(shape1("t", FG_PH_CONSONANT) == 'B');
    CHECK(shape1("s", FG_PH_CONSONANT) == 'B');
    CHECK(shape1("k", FG_PH_CONSONANT) == 'B');
    CHECK(shape1("t\xca\x83", FG_PH_CONSONANT) == 'B'); /* tʃ */
    CHECK(shape1("w", FG_PH_CONSONANT) == 'F');
    CHECK(shape1("i\xcb\x90", FG_PH_VOWEL) == 'B');        /* iː */
    CHECK(shape1("\xc9\x9b", FG_PH_VOWEL) == 'C');         /* ɛ */
    CHECK(shape1("\xc3\xa6", FG_PH_VOWEL) == 'C');         /* æ */
    CHECK(shape1("\xc9\x99", FG_PH_VOWEL) == 'C');         /* ə */
    CHECK(shape1("\xc9\x91\xcb\x90", FG_PH_VOWEL) == 'D'); /* ɑː */
    CHECK(shape1("\xc9\x94\xcb\x90", FG_PH_VOWEL) == 'E'); /* ɔː */
    CHECK(shape1("\xc9\x9a", FG_PH_VOWEL) == 'E');         /* ɚ */
    CHECK(shape1("u\xcb\x90", FG_PH_VOWEL) == 'F');        /* uː */
    CHECK(shape1("\xca\x8a", FG_PH_VOWEL) == 'F');         /* ʊ */
    /* stress marks and U+200D joiners (espeak en-us) change nothing */
    CHECK(shape1("\xcb\x88\xe2\x80\x8d"
                 "\xc9\x91",
                 FG_PH_VOWEL) == 'D');
    CHECK(shape1("", FG_PH_PAUSE) == 'X');
    CHECK(shape1("h", FG_PH_H) == '0');
    char s[2];
    CHECK(fg_cues_phoneme_shapes("a\xc9\xaa", FG_PH_DIPHTHONG, s) == 2); /* aɪ */
    CHECK(s[0] == 'D' && s[1] == 'B');
    CHECK(fg_cues_phoneme_shapes("o\xca\x8a", FG_PH_DIPHTHONG, s) == 2); /* oʊ */
    CHECK(s[0] == 'E' && s[1] == 'F');
    CHECK(fg_cues_phoneme_shapes("e\xc9\xaa", FG_PH_DIPHTHONG, s) == 2); /* eɪ */
    CHECK(s[0] == 'C' && s[1] == 'B');
    /* garbage bytes never crash */
    CHECK(fg_cues_phoneme_shapes("\xff\xfe\x80", FG_PH_CONSONANT, s) == 1);
}

/* "hello, mama" roughly: pause h ə l oʊ pause m ɑ m ɑ pause */
static fg_phoneme items[] = {
    {"", 0.000, 0.100, FG_PH_PAUSE, -1},
    {"h", 0.100, 0.160, FG_PH_H, 0},
    {"\xc9\x99", 0.160, 0.230, FG_PH_VOWEL, 0},
    {"l", 0.230, 0.300, FG_PH_CONSONANT, 0},
    {"o\xca\x8a", 0.300, 0.500, FG_PH_DIPHTHONG, 0},
    {"", 0.500, 0.600, FG_PH_PAUSE, -1},
    {"m", 0.600, 0.680, FG_PH_CONSONANT, 1},
    {"\xc9\x91", 0.680, 0.800, FG_PH_VOWEL, 1},
    {"m", 0.800, 0.874, FG_PH_CONSONANT, 1},
    {"\xc9\x91", 0.874, 1.000, FG_PH_VOWEL, 1},
    {"", 1.000, 1.204, FG_PH_PAUSE, -1},
};

static fg_phonemes make_phonemes(void) {
    fg_phonemes ph = {0};
    ph.header = (fg_buffer){sizeof ph, FG_TYPE_PHONEMES, 1, 0};
    ph.duration = 1.204;
    ph.count = sizeof items / sizeof *items;
    ph.items = items;
    return ph;
}

static char *slurp(FILE *f) {
    long n = ftell(f);
    rewind(f);
    char *s = calloc((size_t)n + 1, 1);
    CHECK(fread(s, 1, (size_t)n, f) == (size_t)n);
    return s;
}

static void test_cues(void) {
    fg_phonemes ph = make_phonemes();
    fg_cue *c;
    size_t n;
    char err[256];
    CHECK(fg_cues_build(&ph, 0.01, &c, &n, err, sizeof err) == 0);
    /* X | h→ə's C, ə C (merged) | l H | oʊ E then F | X | m A | ɑ D | m A | ɑ D | X */
    const fg_cue want[] = {{0.00, 0.10, 'X'}, {0.10, 0.23, 'C'}, {0.23, 0.30, 'H'}, {0.30, 0.40, 'E'},
                           {0.40, 0.50, 'F'}, {0.50, 0.60, 'X'}, {0.60, 0.68, 'A'}, {0.68, 0.80, 'D'},
                           {0.80, 0.87, 'A'}, {0.87, 1.00, 'D'}, {1.00, 1.20, 'X'}};
    CHECK(n == sizeof want / sizeof *want);
    for (size_t i = 0; i < n; i++) {
        CHECK(c[i].shape == want[i].shape);
        CHECK(fabs(c[i].start - want[i].start) < 1e-9 && fabs(c[i].end - want[i].end) < 1e-9);
        if (i) CHECK(c[i].start == c[i - 1].end); /* contiguous */
    }
    CHECK(fg_cues_shape_at(c, n, 0.65) == 'A');
    CHECK(fg_cues_shape_at(c, n, 0.05) == 'X');
    CHECK(fg_cues_shape_at(c, n, 5.0) == 'X');

    FILE *f = tmpfile();
    CHECK(fg_cues_write_tsv(f, c, 3) == 0);
    char *s = slurp(f);
    CHECK(strcmp(s, "0.00\tX\n0.10\tC\n0.23\tH\n0.30\tX\n") == 0);
    free(s);
    fclose(f);

    f = tmpfile(); /* the last cue is already X: no extra rest line */
    CHECK(fg_cues_write_tsv(f, c, n) == 0);
    s = slurp(f);
    size_t len = strlen(s);
    CHECK(len > 14 && strcmp(s + len - 14, "0.87\tD\n1.00\tX\n") == 0);
    free(s);
    fclose(f);

    f = tmpfile();
    CHECK(fg_cues_write_json(f, c, 2, 1.204, "say \"hi\".wav") == 0);
    s = slurp(f);
    CHECK(strcmp(s, "{\n  \"metadata\": {\n    \"soundFile\": \"say \\\"hi\\\".wav\",\n"
                    "    \"duration\": 1.20\n  },\n  \"mouthCues\": [\n"
                    "    { \"start\": 0.00, \"end\": 0.10, \"value\": \"X\" },\n"
                    "    { \"start\": 0.10, \"end\": 0.23, \"value\": \"C\" }\n  ]\n}\n") == 0);
    free(s);
    fclose(f);

    /* CSV: alpha at 100 fps, one region intensity at 50 fps (sampled by time). */
    float ad[121 * 2], idata[61];
    for (int i = 0; i < 121; i++) {
        ad[2 * i] = (float)i;
        ad[2 * i + 1] = -(float)i;
    }
    for (int i = 0; i < 61; i++) idata[i] = (float)i / 60.0f;
    fg_track alpha = {
        .header = {sizeof alpha, FG_TYPE_TRACK, 1, 0}, .fps = 100, .frames = 121, .channels = 2, .data = ad};
    fg_track inten = {
        .header = {sizeof inten, FG_TYPE_TRACK, 1, 0}, .fps = 50, .frames = 61, .channels = 1, .data = idata};
    fg_cues_column col = {&inten, "upper", "angry"};
    f = tmpfile();
    CHECK(fg_cues_write_csv(f, &ph, c, n, &alpha, 0, &col, 1) == 0);
    s = slurp(f);
    CHECK(strncmp(s,
                  "frame,time,phoneme,mouth,alpha1,alpha2,upper.emotion,upper.intensity\n"
                  "0,0.000000,\"\",X,0,-0,angry,0\n",
                  90) == 0);
    CHECK(strstr(s, "\n65,0.650000,m,A,65,-65,angry,0.541667\n") != NULL); /* 32.5/60 */
    CHECK(strstr(s, "\n120,1.200000,\"\",X,120,-120,angry,1\n") != NULL);
    int lines = 0;
    for (char *p = s; *p; p++) lines += *p == '\n';
    CHECK(lines == 122); /* header + 121 frames */
    free(s);
    fclose(f);
    free(c);

    /* exact cues (quantum 0) keep the phoneme boundaries */
    fg_cue *e;
    size_t ne;
    CHECK(fg_cues_build(&ph, 0, &e, &ne, err, sizeof err) == 0);
    CHECK(ne == n && e[8].shape == 'A' && e[8].start == 0.800 && e[8].end == 0.874);
    CHECK(e[1].start == 0.100 && e[ne - 1].end == 1.204);
    free(e);

    /* zero-length clip */
    ph.count = 0;
    CHECK(fg_cues_build(&ph, 0.01, &c, &n, err, sizeof err) == -1);
    CHECK(strstr(err, "zero-length") != NULL);
}

static void test_wav(const char *dir) {
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/t.wav", dir);
    float x[2205];
    for (int i = 0; i < 2205; i++) x[i] = (float)(0.5 * sin(i * 0.05));
    x[7] = 1.5f; /* clipped, not wrapped */
    CHECK(fg_wav_write(path, x, 2205, 22050, FG_WAV_PCM16, err, sizeof err) == 0);
    SF_INFO info = {0};
    SNDFILE *f = sf_open(path, SFM_READ, &info);
    CHECK(f && info.samplerate == 22050 && info.channels == 1 && info.frames == 2205);
    CHECK((info.format & SF_FORMAT_TYPEMASK) == SF_FORMAT_WAV);
    CHECK((info.format & SF_FORMAT_SUBMASK) == SF_FORMAT_PCM_16);
    float y[2205];
    CHECK(sf_read_float(f, y, 2205) == 2205);
    sf_close(f);
    for (int i = 0; i < 2205; i++) CHECK(fabsf(y[i] - (i == 7 ? 1.0f : x[i])) <= 1.0f / 32767.0f);

    CHECK(fg_wav_write(path, x, 2205, 48000, FG_WAV_FLOAT, err, sizeof err) == 0);
    f = sf_open(path, SFM_READ, &info);
    CHECK(f && info.samplerate == 48000 && (info.format & SF_FORMAT_SUBMASK) == SF_FORMAT_FLOAT);
    CHECK(sf_read_float(f, y, 2205) == 2205);
    sf_close(f);
    CHECK(memcmp(x, y, sizeof x) == 0); /* bit-exact */

    CHECK(fg_wav_write(path, x, 0, 22050, FG_WAV_PCM16, err, sizeof err) == -1);
    CHECK(strstr(err, "zero-length") != NULL);
    snprintf(path, sizeof path, "%s/no/such/dir/t.wav", dir);
    CHECK(fg_wav_write(path, x, 10, 22050, FG_WAV_PCM16, err, sizeof err) == -1);
    CHECK(strstr(err, path) != NULL && strstr(err, "cannot create") != NULL);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s cues|wav DIR\n", argv[0]);
        return 2;
    }
    if (!strcmp(argv[1], "cues")) test_shapes(), test_cues();
    else if (!strcmp(argv[1], "wav")) test_wav(argv[2]);
    else return 2;
    printf("ok %s\n", argv[1]);
    return 0;
}
