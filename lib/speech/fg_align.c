/* fg_align — alignment files of recorded lines (Praat TextGrid long/short
 * text format, a JSON phoneme list, Rhubarb Lip Sync TSV and JSON mouth
 * cues).  The audio side (libsndfile) is fg_recorded.c. */
#define _POSIX_C_SOURCE 200809L
#include "fg_intervals.h"
#include "fg_speech.h"

#include <cjson/cJSON.h>
#include <facegraph/fg_file.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_ALIGN_BYTES (64u << 20) /* an alignment file is text: 64 MB is absurd already */

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

/* Whole file into a NUL-terminated buffer; UTF-16 (what Praat writes for
 * non-ASCII labels) is converted to UTF-8, a UTF-8 BOM dropped. */
static char *slurp(const char *path, size_t *len_out, char *err, size_t errlen) {
    const char *why = NULL;
    FILE *f = fg_file_fopen_read(path, &why);
    if (!f) {
        fail(err, errlen, 0, "%s: cannot open: %s", path, why);
        return NULL;
    }
    size_t cap = 65536, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            if (cap > MAX_ALIGN_BYTES) {
                fail(err, errlen, 0, "%s: larger than 64 MB", path);
                goto bad;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) break;
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0) break;
    }
    if (!buf) {
        fail(err, errlen, 0, "%s: out of memory", path);
        fclose(f);
        return NULL;
    }
    if (ferror(f)) {
        fail(err, errlen, 0, "%s: read error", path);
        goto bad;
    }
    fclose(f);
    buf[n] = 0;
    unsigned char *u = (unsigned char *)buf;
    if (n >= 2 && ((u[0] == 0xFF && u[1] == 0xFE) || (u[0] == 0xFE && u[1] == 0xFF))) {
        int le = u[0] == 0xFF;
        char *o = malloc(n * 2 + 1);
        size_t w = 0;
        if (!o) {
            free(buf);
            fail(err, errlen, 0, "%s: out of memory", path);
            return NULL;
        }
        for (size_t i = 2; i + 1 < n; i += 2) {
            unsigned cp = le ? (unsigned)(u[i] | u[i + 1] << 8) : (unsigned)(u[i] << 8 | u[i + 1]);
            if (cp >= 0xD800 && cp < 0xDC00 && i + 3 < n) { /* surrogate pair */
                unsigned lo = le ? (unsigned)(u[i + 2] | u[i + 3] << 8) : (unsigned)(u[i + 2] << 8 | u[i + 3]);
                cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                i += 2;
            }
            if (cp < 0x80) o[w++] = (char)cp;
            else if (cp < 0x800) {
                o[w++] = (char)(0xC0 | cp >> 6);
                o[w++] = (char)(0x80 | (cp & 0x3F));
            } else if (cp < 0x10000) {
                o[w++] = (char)(0xE0 | cp >> 12);
                o[w++] = (char)(0x80 | ((cp >> 6) & 0x3F));
                o[w++] = (char)(0x80 | (cp & 0x3F));
            } else {
                o[w++] = (char)(0xF0 | cp >> 18);
                o[w++] = (char)(0x80 | ((cp >> 12) & 0x3F));
                o[w++] = (char)(0x80 | ((cp >> 6) & 0x3F));
                o[w++] = (char)(0x80 | (cp & 0x3F));
            }
        }
        o[w] = 0;
        free(buf);
        buf = o;
        n = w;
    } else if (n >= 3 && u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF) {
        memmove(buf, buf + 3, n - 2);
        n -= 3;
    }
    if (memchr(buf, 0, n)) {
        fail(err, errlen, 0, "%s: binary data (NUL bytes) in a text file", path);
        free(buf);
        return NULL;
    }
    *len_out = n;
    return buf;
bad:
    free(buf);
    fclose(f);
    return NULL;
}

/* How far an alignment may run past its audio's end: rounding of times
 * written with a few decimals, or a frame of another tool's analysis. */
#define PAST_AUDIO_TOLERANCE 0.02

/* 1 if a time `t` lies past the audio of length T (T < 0: unknown). */
static int past_audio(double t, double T) { return T >= 0 && t > T + PAST_AUDIO_TOLERANCE; }

/* Trim and map one alignment label to a phoneme symbol: pauses → "",
 * upper-case ARPAbet → IPA, anything else kept as IPA. */
static const char *label_symbol(const char *label, char *buf, size_t cap) {
    while (isspace((unsigned char)*label)) label++;
    size_t n = strlen(label);
    while (n && isspace((unsigned char)label[n - 1])) n--;
    if (n >= cap) n = cap - 1;
    memcpy(buf, label, n);
    buf[n] = 0;
    static const char *const pauses[] = {"", "sil", "sp", "spn", "<sil>", "<sp>", "pau", "_", "#", NULL};
    for (int i = 0; pauses[i]; i++) {
        const char *a = pauses[i], *b = buf;
        while (*a && tolower((unsigned char)*b) == *a) {
            a++;
            b++;
        }
        if (!*a && !*b) return "";
    }
    const char *ipa = fg_ipa_from_arpabet(buf, 0);
    return ipa ? ipa : buf;
}

/* Remember symbols already warned about (at most 64; more just repeat). */
typedef struct warner {
    fg_speech_warn_fn fn;
    void *ctx;
    char seen[64][32];
    int nseen;
} warner;

static void check_symbol(warner *w, const char *sym, const char *path, int line) {
    fg_ipa_info info;
    fg_ipa_classify(sym, &info);
    if (info.known || !w->fn) return;
    for (int i = 0; i < w->nseen; i++)
        if (strcmp(w->seen[i], sym) == 0) return;
    if (w->nseen < 64) snprintf(w->seen[w->nseen++], 32, "%s", sym);
    char msg[256];
    if (line > 0)
        snprintf(msg, sizeof msg, "%s:%d: unknown phone \"%s\": treated as a consonant (viseme DD)", path, line, sym);
    else snprintf(msg, sizeof msg, "%s: unknown phone \"%s\": treated as a consonant (viseme DD)", path, sym);
    w->fn(w->ctx, msg);
}

/* ---------------------------------------------------------------- */
/* Praat TextGrid.  Both text formats are read by one tokenizer: it yields
 * numbers, "strings" and <flags> and skips labels (`xmin =`, `item [1]:`,
 * `intervals: size =`), which is all the long format adds. */

typedef struct tok {
    int kind;
    double num;
    char *str;
    int line, col;
} tok; /* kind: 'n' 's' 'f' 0=eof */

typedef struct lexer {
    const char *s;
    size_t i;
    int line, col;
    const char *path;
} lexer;

static void lx_adv(lexer *lx) {
    if (lx->s[lx->i] == '\n') {
        lx->line++;
        lx->col = 1;
    } else lx->col++;
    lx->i++;
}

/* Returns 0 ok, -1 error (err filled). */
static int lx_next(lexer *lx, tok *t, char *err, size_t errlen) {
    t->str = NULL;
    for (;;) {
        char c = lx->s[lx->i];
        if (!c) {
            t->kind = 0;
            t->line = lx->line;
            t->col = lx->col;
            return 0;
        }
        if (isspace((unsigned char)c)) {
            lx_adv(lx);
            continue;
        }
        if (c == '!') {
            while (lx->s[lx->i] && lx->s[lx->i] != '\n') lx_adv(lx);
            continue;
        }
        t->line = lx->line;
        t->col = lx->col;
        if (c == '"') {
            size_t cap = 64, n = 0;
            char *b = malloc(cap);
            if (!b) return fail(err, errlen, -1, "%s: out of memory", lx->path);
            lx_adv(lx);
            for (;;) {
                char d = lx->s[lx->i];
                if (!d) {
                    free(b);
                    return fail(err, errlen, -1, "%s:%d:%d: unterminated string", lx->path, t->line, t->col);
                }
                if (d == '"') {
                    if (lx->s[lx->i + 1] == '"') {
                        lx_adv(lx);
                    } /* "" is a quote */
                    else {
                        lx_adv(lx);
                        break;
                    }
                }
                if (n + 2 > cap) {
                    char *nb = realloc(b, cap *= 2);
                    if (!nb) {
                        free(b);
                        return fail(err, errlen, -1, "%s: out of memory", lx->path);
                    }
                    b = nb;
                }
                b[n++] = d;
                lx_adv(lx);
            }
            b[n] = 0;
            t->kind = 's';
            t->str = b;
            return 0;
        }
        if (c == '<') {
            size_t j = lx->i;
            while (lx->s[j] && lx->s[j] != '>' && lx->s[j] != '\n') j++;
            if (lx->s[j] != '>')
                return fail(err, errlen, -1, "%s:%d:%d: unterminated <flag>", lx->path, t->line, t->col);
            while (lx->i <= j) lx_adv(lx);
            t->kind = 'f';
            return 0;
        }
        if (c == '[') { /* index in the long format: item [1]: */
            while (lx->s[lx->i] && lx->s[lx->i] != ']' && lx->s[lx->i] != '\n') lx_adv(lx);
            if (lx->s[lx->i] == ']') lx_adv(lx);
            continue;
        }
        if (isdigit((unsigned char)c) || c == '-' || c == '+' || c == '.') {
            char *end;
            double v = strtod(lx->s + lx->i, &end);
            if (end == lx->s + lx->i) {
                lx_adv(lx);
                continue;
            }
            while (lx->s + lx->i < end) lx_adv(lx);
            t->kind = 'n';
            t->num = v;
            return 0;
        }
        /* a label word, '=', ':' — skip */
        while (lx->s[lx->i] && !isspace((unsigned char)lx->s[lx->i]) && lx->s[lx->i] != '"' && lx->s[lx->i] != '[')
            lx_adv(lx);
    }
}

static int expect(lexer *lx, int kind, const char *what, tok *t, char *err, size_t errlen) {
    if (lx_next(lx, t, err, errlen) != 0) return -1;
    if (t->kind == kind) {
        if (kind == 'n' && !isfinite(t->num))
            return fail(err, errlen, -1, "%s:%d:%d: %s is not a finite number", lx->path, t->line, t->col, what);
        return 0;
    }
    const char *found = t->kind == 0     ? "the end of the file"
                        : t->kind == 'n' ? "a number"
                        : t->kind == 's' ? "a string"
                                         : "a <flag>";
    free(t->str);
    t->str = NULL;
    return fail(err, errlen, -1, "%s:%d:%d: malformed TextGrid: expected %s (%s), found %s", lx->path, t->line, t->col,
                kind == 'n' ? "a number" : "a string", what, found);
}

typedef struct interval {
    double a, b;
    char *label;
    int line;
} interval;
typedef struct tier {
    char *name;
    int is_interval;
    size_t n;
    interval *iv;
    int line;
} tier;

static void tiers_free(tier *t, size_t n) {
    for (size_t i = 0; i < n; i++) {
        for (size_t j = 0; j < t[i].n; j++) free(t[i].iv[j].label);
        free(t[i].iv);
        free(t[i].name);
    }
    free(t);
}

static int name_ends(const char *name, const char *suffix) {
    size_t a = strlen(name), b = strlen(suffix);
    if (a < b) return 0;
    for (size_t i = 0; i < b; i++)
        if (tolower((unsigned char)name[a - b + i]) != suffix[i]) return 0;
    return 1;
}

/* For each phone, the index among the non-pause words of the first word
 * interval (in file order) holding the phone's midpoint; -1 for none or a
 * pause.  One sorted sweep (fg_first_covering), not a search per phone.
 * 0, or -1 out of memory. */
static int word_of_phones(const tier *ph, const tier *wd, int **out) {
    size_t P = ph->n, W = wd->n;
    double *mid = malloc((P ? P : 1) * sizeof *mid), *lo = malloc((W ? W : 1) * sizeof *lo),
           *hi = malloc((W ? W : 1) * sizeof *hi);
    size_t *first = malloc((P ? P : 1) * sizeof *first);
    int *index = malloc((W ? W : 1) * sizeof *index); /* word number, -1: a pause */
    *out = malloc((P ? P : 1) * sizeof **out);
    int rc = -1;
    if (!mid || !lo || !hi || !first || !index || !*out) goto done;
    int wi = 0;
    for (size_t q = 0; q < W; q++) {
        char wb[64];
        lo[q] = wd->iv[q].a;
        hi[q] = wd->iv[q].b;
        index[q] = *label_symbol(wd->iv[q].label, wb, sizeof wb) ? wi++ : -1;
    }
    for (size_t j = 0; j < P; j++) mid[j] = 0.5 * (ph->iv[j].a + ph->iv[j].b);
    if (fg_first_covering(lo, hi, W, 0, mid, P, first)) goto done;
    for (size_t j = 0; j < P; j++) (*out)[j] = first[j] == FG_NO_INTERVAL ? -1 : index[first[j]];
    rc = 0;
done:
    free(mid);
    free(lo);
    free(hi);
    free(first);
    free(index);
    return rc;
}

static int read_textgrid(const char *path, const char *text, const char *want_tier, double T, fg_utterance *out,
                         warner *wn, char *err, size_t errlen) {
    lexer lx = {text, 0, 1, 1, path};
    size_t text_len = strlen(text);
    tok t;
    tier *tiers = NULL;
    size_t ntiers = 0;
    int *word_of = NULL;
    int rc = -1;
    if (expect(&lx, 's', "file type \"ooTextFile\"", &t, err, errlen)) return FG_EINVAL;
    int ok = strcmp(t.str, "ooTextFile") == 0;
    free(t.str);
    if (!ok)
        return fail(err, errlen, FG_EINVAL, "%s:%d:%d: not a Praat text file (File type must be \"ooTextFile\")", path,
                    t.line, t.col);
    if (expect(&lx, 's', "object class \"TextGrid\"", &t, err, errlen)) return FG_EINVAL;
    ok = strcmp(t.str, "TextGrid") == 0;
    free(t.str);
    if (!ok)
        return fail(err, errlen, FG_EINVAL, "%s:%d:%d: not a TextGrid (Object class must be \"TextGrid\")", path,
                    t.line, t.col);
    if (expect(&lx, 'n', "xmin", &t, err, errlen) || expect(&lx, 'n', "xmax", &t, err, errlen)) return FG_EINVAL;
    double grid_xmax = t.num;
    if (past_audio(grid_xmax, T))
        return fail(err, errlen, FG_EINVAL,
                    "%s:%d:%d: the TextGrid ends (xmax) at %g s, %.3f s after the audio's end at "
                    "%.3f s (wrong audio, or a truncated recording?)",
                    path, t.line, t.col, grid_xmax, grid_xmax - T, T);
    if (lx_next(&lx, &t, err, errlen)) return FG_EINVAL;
    if (t.kind == 'f') {
        if (lx_next(&lx, &t, err, errlen)) return FG_EINVAL;
    }
    if (t.kind != 'n' || t.num < 0 || t.num > 1000 || t.num != floor(t.num)) {
        free(t.str);
        return fail(err, errlen, FG_EINVAL, "%s:%d:%d: malformed TextGrid: expected the tier count", path, t.line,
                    t.col);
    }
    ntiers = (size_t)t.num;
    tiers = calloc(ntiers ? ntiers : 1, sizeof *tiers);
    if (!tiers) return fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
    for (size_t k = 0; k < ntiers; k++) {
        tier *tr = &tiers[k];
        if (expect(&lx, 's', "tier class", &t, err, errlen)) goto done;
        tr->line = t.line;
        tr->is_interval = strcmp(t.str, "IntervalTier") == 0;
        if (!tr->is_interval && strcmp(t.str, "TextTier") != 0) {
            fail(err, errlen, 0, "%s:%d:%d: unknown tier class \"%s\"", path, t.line, t.col, t.str);
            free(t.str);
            goto done;
        }
        free(t.str);
        if (expect(&lx, 's', "tier name", &t, err, errlen)) goto done;
        tr->name = t.str;
        if (expect(&lx, 'n', "tier xmin", &t, err, errlen) || expect(&lx, 'n', "tier xmax", &t, err, errlen) ||
            expect(&lx, 'n', "interval count", &t, err, errlen))
            goto done;
        if (t.num < 0 || t.num > 1e7 || t.num != floor(t.num)) {
            fail(err, errlen, 0, "%s:%d:%d: malformed TextGrid: bad interval count %g", path, t.line, t.col, t.num);
            goto done;
        }
        /* Each interval takes at least 4 bytes ("0 \"\"" and a separator):
         * a count the rest of the file cannot hold allocates nothing. */
        if (t.num > (double)(text_len - lx.i) / 4) {
            fail(err, errlen, 0, "%s:%d:%d: malformed TextGrid: %.0f intervals do not fit in the rest of the file",
                 path, t.line, t.col, t.num);
            goto done;
        }
        size_t n = (size_t)t.num;
        tr->iv = calloc(n ? n : 1, sizeof *tr->iv);
        if (!tr->iv) {
            fail(err, errlen, 0, "%s: out of memory", path);
            goto done;
        }
        for (size_t j = 0; j < n; j++) {
            interval *iv = &tr->iv[j];
            if (expect(&lx, 'n', tr->is_interval ? "interval xmin" : "point time", &t, err, errlen)) goto done;
            iv->a = iv->b = t.num;
            iv->line = t.line;
            if (tr->is_interval) {
                if (expect(&lx, 'n', "interval xmax", &t, err, errlen)) goto done;
                iv->b = t.num;
            }
            if (expect(&lx, 's', tr->is_interval ? "interval text" : "point mark", &t, err, errlen)) goto done;
            iv->label = t.str;
            tr->n = j + 1;
            if (tr->is_interval && iv->b < iv->a) {
                fail(err, errlen, 0,
                     "%s:%d: malformed TextGrid: interval %zu of tier \"%s\" ends (%g) before it starts (%g)", path,
                     iv->line, j + 1, tr->name, iv->b, iv->a);
                goto done;
            }
        }
    }
    /* Pick the phones tier (and a words tier for word indices). */
    tier *ph = NULL, *wd = NULL;
    for (size_t k = 0; k < ntiers && !ph; k++) {
        if (!tiers[k].is_interval) continue;
        if (want_tier && *want_tier ? strcmp(tiers[k].name, want_tier) == 0
                                    : name_ends(tiers[k].name, "phones") || name_ends(tiers[k].name, "phone"))
            ph = &tiers[k];
    }
    size_t nint = 0;
    for (size_t k = 0; k < ntiers; k++) nint += tiers[k].is_interval;
    if (!ph && !(want_tier && *want_tier) && nint == 1)
        for (size_t k = 0; k < ntiers; k++)
            if (tiers[k].is_interval) ph = &tiers[k];
    if (!ph) {
        char names[256] = "";
        for (size_t k = 0; k < ntiers; k++) {
            size_t l = strlen(names);
            snprintf(names + l, sizeof names - l, "%s\"%s\"", k ? ", " : "", tiers[k].name);
        }
        fail(err, errlen, 0, "%s: no interval tier named \"%s\" (tiers: %s); set the tier param", path,
             want_tier && *want_tier ? want_tier : "phones", ntiers ? names : "none");
        goto done;
    }
    for (size_t k = 0; k < ntiers && !wd; k++)
        if (tiers[k].is_interval && &tiers[k] != ph &&
            (name_ends(tiers[k].name, "words") || name_ends(tiers[k].name, "word")))
            wd = &tiers[k];
    if (wd && word_of_phones(ph, wd, &word_of)) {
        fail(err, errlen, 0, "%s: out of memory", path);
        goto done;
    }
    for (size_t j = 0; j < ph->n; j++) {
        interval *iv = &ph->iv[j];
        char buf[64];
        const char *sym = label_symbol(iv->label, buf, sizeof buf);
        int word = wd && *sym ? word_of[j] : -1;
        if (*sym) check_symbol(wn, sym, path, iv->line);
        if (iv->a < -5e-4) {
            fail(err, errlen, 0, "%s:%d: interval %zu of tier \"%s\" starts at %g, before the audio", path, iv->line,
                 j + 1, ph->name, iv->a);
            goto done;
        }
        if (j > 0 && iv->a < ph->iv[j - 1].b - 5e-4) {
            fail(err, errlen, 0,
                 "%s:%d: interval %zu of tier \"%s\" starts at %g before the previous one ends at %g "
                 "(overlapping or unsorted)",
                 path, iv->line, j + 1, ph->name, iv->a, ph->iv[j - 1].b);
            goto done;
        }
        if (past_audio(iv->b, T)) {
            fail(err, errlen, 0,
                 "%s:%d: interval %zu of tier \"%s\" (\"%s\") ends at %g s, %.3f s after the audio's "
                 "end at %.3f s (wrong audio, or a truncated recording?)",
                 path, iv->line, j + 1, ph->name, sym, iv->b, iv->b - T, T);
            goto done;
        }
        if (fg_utterance_push(out, sym, iv->a, iv->b, word) != 0) {
            fail(err, errlen, 0, "%s: out of memory", path);
            goto done;
        }
    }
    out->duration = ph->n ? ph->iv[ph->n - 1].b : grid_xmax;
    if (grid_xmax > out->duration) out->duration = grid_xmax;
    rc = 0;
done:
    free(word_of);
    tiers_free(tiers, ntiers);
    return rc == 0 ? 0 : FG_EINVAL;
}

/* ---------------------------------------------------------------- */
/* JSON phoneme list and Rhubarb JSON. */

static void json_error_pos(const char *text, const char *at, int *line, int *col) {
    *line = 1;
    *col = 1;
    for (const char *p = text; at && p < at && *p; p++) {
        if (*p == '\n') {
            (*line)++;
            *col = 1;
        } else (*col)++;
    }
}

/* Rhubarb's mouth shapes → a representative phoneme of each. */
static const char *rhubarb_symbol(const char *shape) {
    static const char *const map[][2] = {
        {"A", "m"}, /* closed: P B M          */
        {"B", "s"}, /* teeth together: K S T EE */
        {"C", "ɛ"}, /* open: EH AE            */
        {"D", "ɑ"}, /* wide open: AA          */
        {"E", "ɔ"}, /* slightly rounded: AO ER */
        {"F", "u"}, /* puckered: UW OW W      */
        {"G", "f"}, /* F V                    */
        {"H", "l"}, /* long L                 */
        {"X", ""},  /* idle: pause            */
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (strcmp(shape, map[i][0]) == 0) return map[i][1];
    return NULL;
}

static int read_json(const char *path, const char *text, int rhubarb, double T, fg_utterance *out, warner *wn,
                     char *err, size_t errlen) {
    cJSON *root = cJSON_Parse(text);
    if (!root) {
        int line, col;
        json_error_pos(text, cJSON_GetErrorPtr(), &line, &col);
        return fail(err, errlen, FG_EINVAL, "%s:%d:%d: malformed JSON", path, line, col);
    }
    int rc = FG_EINVAL;
    const char *key = rhubarb ? "mouthCues" : "phonemes";
    const cJSON *list = cJSON_IsArray(root) && !rhubarb ? root : cJSON_GetObjectItemCaseSensitive(root, key);
    if (!cJSON_IsArray(list)) {
        fail(err, errlen, 0, "%s: %s: expected an array of %s", path, key, rhubarb ? "mouth cues" : "phonemes");
        goto done;
    }
    int i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, list) {
        const cJSON *sym = cJSON_GetObjectItemCaseSensitive(e, rhubarb ? "value" : "symbol");
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(e, "start");
        const cJSON *en = cJSON_GetObjectItemCaseSensitive(e, "end");
        const cJSON *wd = cJSON_GetObjectItemCaseSensitive(e, "word");
        if (!cJSON_IsObject(e)) {
            fail(err, errlen, 0, "%s: %s[%d]: expected an object", path, key, i);
            goto done;
        }
        if (!cJSON_IsString(sym)) {
            fail(err, errlen, 0, "%s: %s[%d].%s: expected a string", path, key, i, rhubarb ? "value" : "symbol");
            goto done;
        }
        if (!cJSON_IsNumber(st) || !cJSON_IsNumber(en)) {
            fail(err, errlen, 0, "%s: %s[%d].%s: expected a number (seconds)", path, key, i,
                 cJSON_IsNumber(st) ? "end" : "start");
            goto done;
        }
        char buf[64];
        const char *s;
        if (rhubarb) {
            s = rhubarb_symbol(sym->valuestring);
            if (!s) {
                fail(err, errlen, 0, "%s: %s[%d].value: unknown Rhubarb mouth shape \"%s\" (A-H or X)", path, key, i,
                     sym->valuestring);
                goto done;
            }
        } else {
            s = label_symbol(sym->valuestring, buf, sizeof buf);
            if (*s) check_symbol(wn, s, path, 0);
        }
        if (i > 0 && st->valuedouble < out->phonemes[out->count - 1].end - 5e-4) {
            fail(err, errlen, 0,
                 "%s: %s[%d].start: %g is before the previous entry ends at %g (overlapping or unsorted)", path, key, i,
                 st->valuedouble, out->phonemes[out->count - 1].end);
            goto done;
        }
        if (!(st->valuedouble >= -5e-4) || !isfinite(en->valuedouble)) {
            fail(err, errlen, 0, "%s: %s[%d]: times %g..%g are not valid (negative or not finite)", path, key, i,
                 st->valuedouble, en->valuedouble);
            goto done;
        }
        if (en->valuedouble < st->valuedouble) {
            fail(err, errlen, 0, "%s: %s[%d].end: %g is before its start %g", path, key, i, en->valuedouble,
                 st->valuedouble);
            goto done;
        }
        if (past_audio(en->valuedouble, T)) {
            fail(err, errlen, 0,
                 "%s: %s[%d].end: %g s is %.3f s after the audio's end at %.3f s (wrong audio, or a "
                 "truncated recording?)",
                 path, key, i, en->valuedouble, en->valuedouble - T, T);
            goto done;
        }
        int word = cJSON_IsNumber(wd) ? wd->valueint : (rhubarb ? -1 : 0);
        if (fg_utterance_push(out, s, st->valuedouble, en->valuedouble, word) != 0) {
            fail(err, errlen, 0, "%s: out of memory", path);
            rc = FG_ENOMEM;
            goto done;
        }
        i++;
    }
    out->duration = out->count ? out->phonemes[out->count - 1].end : 0;
    const cJSON *meta = rhubarb ? cJSON_GetObjectItemCaseSensitive(root, "metadata") : root;
    const cJSON *dur = cJSON_GetObjectItemCaseSensitive(meta, "duration");
    if (cJSON_IsNumber(dur) && past_audio(dur->valuedouble, T)) {
        fail(err, errlen, 0,
             "%s: %sduration: %g s is %.3f s after the audio's end at %.3f s (wrong audio, or a "
             "truncated recording?)",
             path, rhubarb ? "metadata." : "", dur->valuedouble, dur->valuedouble - T, T);
        goto done;
    }
    if (cJSON_IsNumber(dur) && dur->valuedouble > out->duration) out->duration = dur->valuedouble;
    rc = 0;
done:
    cJSON_Delete(root);
    return rc;
}

/* Rhubarb TSV: "start<TAB>shape" per line; a cue lasts until the next one,
 * the last one until `T` (or zero length when T is unknown, < 0). */
static int read_rhubarb_tsv(const char *path, char *text, double T, fg_utterance *out, char *err, size_t errlen) {
    int line = 0;
    double prev = -1;
    for (char *l = text, *next; l && *l; l = next) {
        next = strchr(l, '\n');
        if (next) *next++ = 0;
        line++;
        size_t n = strlen(l);
        while (n && (l[n - 1] == '\r' || isspace((unsigned char)l[n - 1]))) l[--n] = 0;
        if (n == 0) continue;
        char *end;
        double t = strtod(l, &end);
        if (end == l || !isfinite(t) || (*end != '\t' && *end != ' ')) {
            return fail(err, errlen, FG_EINVAL, "%s:%d: expected \"<seconds>\\t<shape>\", found \"%.40s\"", path, line,
                        l);
        }
        while (*end == '\t' || *end == ' ') end++;
        const char *s = rhubarb_symbol(end);
        if (!s)
            return fail(err, errlen, FG_EINVAL, "%s:%d: unknown Rhubarb mouth shape \"%.20s\" (A-H or X)", path, line,
                        end);
        if (t < 0) return fail(err, errlen, FG_EINVAL, "%s:%d: cue at %g s is before the audio starts", path, line, t);
        if (t < prev)
            return fail(err, errlen, FG_EINVAL, "%s:%d: cue at %g s comes before the previous one at %g s (unsorted)",
                        path, line, t, prev);
        if (past_audio(t, T))
            return fail(err, errlen, FG_EINVAL,
                        "%s:%d: cue at %g s is %.3f s after the audio's end at %.3f s (wrong "
                        "audio, or a truncated recording?)",
                        path, line, t, t - T, T);
        if (out->count) out->phonemes[out->count - 1].end = t;
        if (fg_utterance_push(out, s, t, t, -1) != 0) return fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
        prev = t;
    }
    if (out->count == 0) return fail(err, errlen, FG_EINVAL, "%s: no mouth cues", path);
    if (T >= 0 && T > prev) out->phonemes[out->count - 1].end = T;
    out->duration = out->phonemes[out->count - 1].end;
    return 0;
}

static int detect_format(const char *path, const char *text) {
    const char *p = text;
    while (isspace((unsigned char)*p)) p++;
    if (strncmp(p, "File type", 9) == 0 || strstr(path, ".TextGrid") || strstr(path, ".textgrid"))
        return FG_ALIGN_TEXTGRID;
    if (*p == '{' || *p == '[') return strstr(text, "\"mouthCues\"") ? FG_ALIGN_RHUBARB_JSON : FG_ALIGN_JSON;
    if (isdigit((unsigned char)*p)) return FG_ALIGN_RHUBARB_TSV;
    return -1;
}

int fg_alignment_parse(const char *path, int format, const char *tier, double T, fg_utterance *out,
                       fg_speech_warn_fn warn, void *ctx, char *err, size_t errlen) {
    size_t len;
    char *text = slurp(path, &len, err, errlen);
    if (!text) return FG_EIO;
    warner *wn = calloc(1, sizeof *wn);
    if (!wn) {
        free(text);
        return fail(err, errlen, FG_ENOMEM, "%s: out of memory", path);
    }
    wn->fn = warn;
    wn->ctx = ctx;
    if (format == FG_ALIGN_AUTO) format = detect_format(path, text);
    int rc;
    switch (format) {
    case FG_ALIGN_TEXTGRID: rc = read_textgrid(path, text, tier, T, out, wn, err, errlen); break;
    case FG_ALIGN_JSON: rc = read_json(path, text, 0, T, out, wn, err, errlen); break;
    case FG_ALIGN_RHUBARB_JSON: rc = read_json(path, text, 1, T, out, wn, err, errlen); break;
    case FG_ALIGN_RHUBARB_TSV: rc = read_rhubarb_tsv(path, text, T, out, err, errlen); break;
    default:
        rc = fail(err, errlen, FG_EINVAL,
                  "%s: cannot tell the alignment format (TextGrid, JSON phonemes, Rhubarb "
                  "TSV/JSON); set the format param",
                  path);
    }
    free(wn);
    free(text);
    if (rc == 0 && out->count == 0) rc = fail(err, errlen, FG_EINVAL, "%s: the alignment has no phonemes", path);
    return rc;
}

int fg_alignment_read(const char *path, int format, const char *tier, fg_utterance *out, fg_speech_warn_fn warn,
                      void *warn_ctx, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    int rc = fg_alignment_parse(path, format, tier, -1, out, warn, warn_ctx, err, errlen);
    if (rc == 0) rc = fg_utterance_finish(out, out->duration, path, err, errlen);
    if (rc != 0) fg_utterance_free(out);
    return rc;
}


void fg_alignment_check_end(const char *where, double end, double T, fg_speech_warn_fn warn, void *warn_ctx) {
    if (!warn || !(T - end > FG_ALIGN_END_GAP)) return;
    char msg[1024];
    snprintf(msg, sizeof msg,
             "%s: the alignment ends at %.3f s, %.3f s before the audio's end at %.3f s: the rest is "
             "drawn as a pause (is it the alignment of this recording?)",
             where, end, T - end, T);
    warn(warn_ctx, msg);
}
