#include "fg_cues.h"

#include "fg_decimal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Decode one UTF-8 code point; advances *s.  Invalid bytes decode as
 * U+FFFD and advance one byte, so any input terminates. */
static uint32_t utf8_next(const char **s) {
    const unsigned char *p = (const unsigned char *)*s;
    uint32_t c = p[0];
    int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0) {
        *s += 1;
        return 0xFFFD;
    }
    if (len > 1) c &= 0xFF >> (len + 1);
    for (int i = 1; i < len; i++) {
        if ((p[i] & 0xC0) != 0x80) {
            *s += 1;
            return 0xFFFD;
        }
        c = (c << 6) | (p[i] & 0x3F);
    }
    *s += len;
    return c;
}

/* Marks that change no mouth shape: stress, length, joiners, tie bars and
 * combining diacritics. */
static int is_modifier(uint32_t c) {
    return c == 0x2C8 || c == 0x2CC || c == 0x2D0 || c == 0x2D1 || c == 0x200D || c == 0x200C ||
           (c >= 0x300 && c <= 0x36F) || c == '\'' || c == ',' || c == ':' || c == '-' || c == '_' || c == '^' ||
           c == 0x2B0 || c == 0x2B2 || c == 0x2E0;
}

/* Shape of a vowel code point, or 0 if c is not a vowel. */
static char vowel_shape(uint32_t c) {
    switch (c) {
    case 0x251:
    case 'a':
    case 0x252:
    case 0x276: return 'D'; /* ɑ a ɒ ɶ */
    case 0xE6:
    case 0x25B:
    case 'e':
    case 0x28C:
    case 0x259:
    case 0x250: /* æ ɛ e ʌ ə ɐ */ return 'C';
    case 'i':
    case 0x26A:
    case 'y':
    case 0x268:
    case 0x28F: return 'B'; /* i ɪ y ɨ ʏ */
    case 0x254:
    case 'o':
    case 0x25C:
    case 0x25A:
    case 0x25D:
    case 0xF8: /* ɔ o ɜ ɚ ɝ ø */
    case 0x153:
    case 0x275:
    case 0x264:
    case 0x25E: return 'E'; /* œ ɵ ɤ ɞ */
    case 'u':
    case 0x28A:
    case 0x26F:
    case 0x289: return 'F'; /* u ʊ ɯ ʉ */
    default: return 0;
    }
}

static char consonant_shape(uint32_t c) {
    switch (c) {
    case 'p':
    case 'b':
    case 'm': return 'A';
    case 'f':
    case 'v':
    case 0x28B:
    case 0x271: return 'G'; /* ʋ ɱ */
    case 'l':
    case 0x26B:
    case 0x26D:
    case 0x28E:
    case 0x26C:
    case 0x26E: /* ɫ ɭ ʎ ɬ ɮ */ return 'H';
    case 'w':
    case 0x28D: return 'F'; /* ʍ */
    default: return 'B';
    }
}

int fg_cues_phoneme_shapes(const char *ipa, int cls, char out[2]) {
    if (cls == FG_PH_PAUSE || !ipa || !*ipa) {
        out[0] = 'X';
        return 1;
    }
    if (cls == FG_PH_H) return 0;
    uint32_t first = 0, last_vowel = 0;
    for (const char *s = ipa; *s;) {
        uint32_t c = utf8_next(&s);
        if (is_modifier(c)) continue;
        if (!first) first = c;
        if (vowel_shape(c)) last_vowel = c;
    }
    if (!first) {
        out[0] = 'X';
        return 1;
    }
    char a = vowel_shape(first);
    if (!a) {
        out[0] = consonant_shape(first);
        return 1;
    }
    out[0] = a;
    if (cls == FG_PH_DIPHTHONG && last_vowel && vowel_shape(last_vowel) != a) {
        out[1] = vowel_shape(last_vowel);
        return 2;
    }
    return 1;
}

static double quantize(double t, double q) { return q > 0 ? floor(t / q + 0.5) * q : t; }

/* Append a cue, merging with an equal predecessor and dropping empty ones. */
static void push(fg_cue *cues, size_t *n, double s, double e, char shape, double q) {
    s = quantize(s, q);
    e = quantize(e, q);
    if (*n > 0) s = cues[*n - 1].end; /* contiguous after rounding */
    if (e <= s) return;
    if (*n > 0 && cues[*n - 1].shape == shape) {
        cues[*n - 1].end = e;
        return;
    }
    cues[*n] = (fg_cue){s, e, shape};
    (*n)++;
}

int fg_cues_build(const fg_phonemes *ph, double q, fg_cue **out, size_t *count, char *err, size_t errlen) {
    *out = NULL;
    *count = 0;
    if (!ph || ph->count == 0 || !(ph->duration > 0)) {
        snprintf(err, errlen, "no phonemes to make mouth cues from (zero-length clip)");
        return -1;
    }
    /* At most two cues per phoneme plus leading and trailing rest. */
    fg_cue *cues = malloc((2 * ph->count + 2) * sizeof *cues);
    if (!cues) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    size_t n = 0;
    double prev_end = 0;
    for (size_t i = 0; i < ph->count; i++) {
        const fg_phoneme *p = &ph->items[i];
        if (p->start > prev_end) push(cues, &n, prev_end, p->start, 'X', q); /* a gap is rest */
        char sh[2];
        int k = fg_cues_phoneme_shapes(p->symbol, p->cls, sh);
        for (size_t j = i + 1; k == 0 && j < ph->count; j++) /* /h/: the next shape */
            k = fg_cues_phoneme_shapes(ph->items[j].symbol, ph->items[j].cls, sh) ? 1 : 0;
        if (k == 0) {
            sh[0] = n ? cues[n - 1].shape : 'X';
            k = 1;
        }
        if (k == 2) {
            double mid = 0.5 * (p->start + p->end);
            push(cues, &n, p->start, mid, sh[0], q);
            push(cues, &n, mid, p->end, sh[1], q);
        } else {
            push(cues, &n, p->start, p->end, sh[0], q);
        }
        if (p->end > prev_end) prev_end = p->end;
    }
    if (ph->duration > prev_end) push(cues, &n, prev_end, ph->duration, 'X', q);
    if (n == 0) {
        free(cues);
        snprintf(err, errlen, "the phonemes span less than 0.01 s (zero-length clip)");
        return -1;
    }
    *out = cues;
    *count = n;
    return 0;
}

char fg_cues_shape_at(const fg_cue *cues, size_t n, double t) {
    size_t lo = 0, hi = n;
    while (lo < hi) { /* first cue with end > t */
        size_t mid = (lo + hi) / 2;
        if (cues[mid].end > t) hi = mid;
        else lo = mid + 1;
    }
    return lo < n && cues[lo].start <= t ? cues[lo].shape : 'X';
}

int fg_cues_write_tsv(FILE *f, const fg_cue *cues, size_t n) {
    for (size_t i = 0; i < n; i++) fprintf(f, "%.2f\t%c\n", cues[i].start, cues[i].shape);
    if (n && cues[n - 1].shape != 'X') fprintf(f, "%.2f\tX\n", cues[n - 1].end);
    return ferror(f) ? -1 : 0;
}

static void json_string(FILE *f, const char *s) {
    fputc('"', f);
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

int fg_cues_write_json(FILE *f, const fg_cue *cues, size_t n, double duration, const char *sound_file) {
    fprintf(f, "{\n  \"metadata\": {\n    \"soundFile\": ");
    json_string(f, sound_file ? sound_file : "");
    fprintf(f, ",\n    \"duration\": %.2f\n  },\n  \"mouthCues\": [\n", duration);
    for (size_t i = 0; i < n; i++)
        fprintf(f, "    { \"start\": %.2f, \"end\": %.2f, \"value\": \"%c\" }%s\n", cues[i].start, cues[i].end,
                cues[i].shape, i + 1 < n ? "," : "");
    fprintf(f, "  ]\n}\n");
    return ferror(f) ? -1 : 0;
}

/* RFC 4180 field: quoted (quotes doubled) when it holds a separator, a
 * quote, a line break or nothing at all. */
static void csv_string(FILE *f, const char *s) {
    if (s && *s && !strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; s && *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* Track value at time t, channel c: linear between frames, held outside. */
static double track_at(const fg_track *tr, size_t c, double t) {
    if (!tr || tr->frames == 0 || c >= tr->channels) return 0;
    double x = t * tr->fps;
    if (x <= 0) return tr->data[c];
    size_t i = (size_t)x;
    if (i + 1 >= tr->frames) return tr->data[(tr->frames - 1) * tr->channels + c];
    double u = x - (double)i;
    return (1 - u) * tr->data[i * tr->channels + c] + u * tr->data[(i + 1) * tr->channels + c];
}

static const char *phoneme_at(const fg_phonemes *ph, double t) {
    for (size_t i = 0; i < ph->count; i++)
        if (t >= ph->items[i].start && t < ph->items[i].end) return ph->items[i].symbol;
    return "";
}

/* A line's text gathered before it goes to the stream. */
typedef struct line_buf {
    FILE *f;
    size_t n;
    char text[1024];
} line_buf;

static void line_flush(line_buf *l) {
    fwrite(l->text, 1, l->n, l->f);
    l->n = 0;
}

static void line_put(line_buf *l, const char *s, size_t k) {
    if (l->n + k > sizeof l->text) line_flush(l);
    if (k > sizeof l->text) fwrite(s, 1, k, l->f);
    else {
        memcpy(l->text + l->n, s, k);
        l->n += k;
    }
}

int fg_cues_write_csv(FILE *f, const fg_phonemes *ph, const fg_cue *cues, size_t n, const fg_track *alpha, double fps,
                      const fg_cues_column *cols, size_t ncols) {
    size_t frames;
    if (alpha) {
        fps = alpha->fps;
        frames = alpha->frames;
    } else {
        frames = (size_t)floor(ph->duration * fps + 0.5);
        if (frames == 0) frames = 1;
    }
    fprintf(f, "frame,time,phoneme,mouth");
    for (size_t c = 0; alpha && c < alpha->channels; c++) {
        if (alpha->names && alpha->names[c]) {
            fputc(',', f);
            csv_string(f, alpha->names[c]);
        } else fprintf(f, ",alpha%zu", c + 1);
    }
    for (size_t k = 0; k < ncols; k++) {
        if (cols[k].emotion) fprintf(f, ",%s.emotion", cols[k].region);
        fprintf(f, ",%s.intensity", cols[k].region);
    }
    fputc('\n', f);
    /* The numbers as printf writes them, without printf, and each line
     * written at once: a line of dialogue has thousands of numbers, and
     * formatting them was most of this writer's time. */
    line_buf l = {.f = f};
    char num[FG_DECIMAL_MAX];
    for (size_t fr = 0; fr < frames; fr++) {
        double t = (double)fr / fps;
        line_put(&l, num, fg_decimal_g(num, (double)fr, 17)); /* an integer: written whole */
        size_t k6 = fg_decimal_f(num, t, 6);
        line_put(&l, ",", 1);
        if (k6) line_put(&l, num, k6);
        line_flush(&l);
        if (!k6) fprintf(f, "%.6f", t); /* too long for num */
        fputc(',', f);
        csv_string(f, phoneme_at(ph, t));
        num[0] = ',';
        num[1] = (char)fg_cues_shape_at(cues, n, t);
        line_put(&l, num, 2);
        for (size_t c = 0; alpha && c < alpha->channels; c++) {
            line_put(&l, ",", 1);
            line_put(&l, num, fg_decimal_g(num, (double)alpha->data[fr * alpha->channels + c], 9));
        }
        for (size_t k = 0; k < ncols; k++) {
            if (cols[k].emotion) {
                line_put(&l, ",", 1);
                line_put(&l, cols[k].emotion, strlen(cols[k].emotion));
            }
            line_put(&l, ",", 1);
            line_put(&l, num, fg_decimal_g(num, track_at(cols[k].track, 0, t), 6));
        }
        line_put(&l, "\n", 1);
    }
    line_flush(&l);
    return ferror(f) ? -1 : 0;
}
