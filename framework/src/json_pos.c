#include "fg_json_pos.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct parser {
    fg_jpos *jp;
    const char *s;
    size_t len, i;
    int line, col;
    char *path; /* current path, grown on demand */
    size_t path_len, path_cap;
    int failed;
    int err_line, err_col;
    char *err;
    size_t err_size;
} parser;

static uint64_t hash_str(const char *s) {
    uint64_t h = 1469598103934665603ull;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211ull;
    /* FNV's low bits (the table index) mix poorly for paths that differ
     * only in array digits ("keys[123][1]"): clusters made linear probing
     * quadratic on big arrays.  Finish with a 64-bit avalanche. */
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return h;
}

static const fg_jpos_entry *lookup(const fg_jpos *jp, const char *path) {
    if (!jp->slot_cap) return NULL;
    size_t mask = jp->slot_cap - 1;
    for (size_t k = hash_str(path) & mask;; k = (k + 1) & mask) {
        size_t v = jp->slots[k];
        if (!v) return NULL;
        if (strcmp(jp->entries[v - 1].path, path) == 0) return &jp->entries[v - 1];
    }
}

static int rehash(fg_jpos *jp, size_t cap) {
    size_t *slots = calloc(cap, sizeof *slots);
    if (!slots) return -1;
    for (size_t e = 0; e < jp->count; e++) {
        size_t k = hash_str(jp->entries[e].path) & (cap - 1);
        while (slots[k]) k = (k + 1) & (cap - 1);
        slots[k] = e + 1;
    }
    free(jp->slots);
    jp->slots = slots;
    jp->slot_cap = cap;
    return 0;
}

static void fail(parser *p, const char *fmt, const char *arg) {
    if (p->failed) return;
    p->failed = 1;
    p->err_line = p->line;
    p->err_col = p->col;
    snprintf(p->err, p->err_size, fmt, arg);
}

static void advance(parser *p) {
    unsigned char c = (unsigned char)p->s[p->i++];
    if (c == '\n') {
        p->line++;
        p->col = 1;
    } else if ((c & 0xC0) != 0x80) {
        p->col++; /* count characters, not UTF-8 continuation bytes */
    }
}

static void skip_ws(parser *p) {
    while (p->i < p->len) {
        char c = p->s[p->i];
        if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
        advance(p);
    }
}

static int path_push(parser *p, const char *seg, size_t n, int index) {
    char buf[32];
    if (index >= 0) {
        n = (size_t)snprintf(buf, sizeof buf, "[%d]", index);
        seg = buf;
    }
    size_t need = p->path_len + n + 2;
    if (need > p->path_cap) {
        size_t cap = p->path_cap ? p->path_cap : 64;
        while (cap < need) cap *= 2;
        char *np = realloc(p->path, cap);
        if (!np) return -1;
        p->path = np;
        p->path_cap = cap;
    }
    if (index < 0 && p->path_len) p->path[p->path_len++] = '.';
    memcpy(p->path + p->path_len, seg, n);
    p->path_len += n;
    p->path[p->path_len] = 0;
    return 0;
}

/* Record an entry for the current path; returns its index, -1 when the path
 * is a duplicate (then *first is its first occurrence) or on OOM. */
static long record(parser *p, int line, int col, int kline, int kcol, const fg_jpos_entry **first) {
    fg_jpos *jp = p->jp;
    /* An array element ([i], kline 0) is new by construction. */
    const fg_jpos_entry *old = kline ? lookup(jp, p->path) : NULL;
    if (old) {
        *first = old;
        return -1;
    }
    if (jp->count == jp->cap) {
        size_t cap = jp->cap ? jp->cap * 2 : 64;
        fg_jpos_entry *e = realloc(jp->entries, cap * sizeof *e);
        if (!e) return -1;
        jp->entries = e;
        jp->cap = cap;
    }
    if ((jp->count + 1) * 2 > jp->slot_cap && rehash(jp, jp->slot_cap ? jp->slot_cap * 2 : 128)) return -1;
    fg_jpos_entry *e = &jp->entries[jp->count];
    e->path = malloc(p->path_len + 1);
    if (!e->path) return -1;
    memcpy(e->path, p->path, p->path_len + 1);
    e->line = line;
    e->col = col;
    e->key_line = kline;
    e->key_col = kcol;
    e->start = p->i;
    e->end = p->i;
    size_t k = hash_str(e->path) & (jp->slot_cap - 1);
    while (jp->slots[k]) k = (k + 1) & (jp->slot_cap - 1);
    jp->slots[k] = jp->count + 1;
    return (long)jp->count++;
}

static void add_dup(parser *p, int line, int col, const fg_jpos_entry *first) {
    fg_jpos *jp = p->jp;
    if (jp->dup_count == jp->dup_cap) {
        size_t cap = jp->dup_cap ? jp->dup_cap * 2 : 8;
        fg_jpos_dup *d = realloc(jp->dups, cap * sizeof *d);
        if (!d) return;
        jp->dups = d;
        jp->dup_cap = cap;
    }
    fg_jpos_dup *d = &jp->dups[jp->dup_count];
    d->path = malloc(p->path_len + 1);
    if (!d->path) return;
    memcpy(d->path, p->path, p->path_len + 1);
    d->line = line;
    d->col = col;
    d->first_line = first->key_line;
    d->first_col = first->key_col;
    jp->dup_count++;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

static int read_hex4(parser *p, unsigned *out) {
    unsigned v = 0;
    for (int k = 0; k < 4; k++) {
        if (p->i >= p->len) return -1;
        int h = hexval(p->s[p->i]);
        if (h < 0) return -1;
        v = v * 16 + (unsigned)h;
        advance(p);
    }
    *out = v;
    return 0;
}

static size_t utf8_put(char *o, unsigned cp) {
    if (cp < 0x80) {
        o[0] = (char)cp;
        return 1;
    }
    if (cp < 0x800) {
        o[0] = (char)(0xC0 | (cp >> 6));
        o[1] = (char)(0x80 | (cp & 63));
        return 2;
    }
    if (cp < 0x10000) {
        o[0] = (char)(0xE0 | (cp >> 12));
        o[1] = (char)(0x80 | ((cp >> 6) & 63));
        o[2] = (char)(0x80 | (cp & 63));
        return 3;
    }
    o[0] = (char)(0xF0 | (cp >> 18));
    o[1] = (char)(0x80 | ((cp >> 12) & 63));
    o[2] = (char)(0x80 | ((cp >> 6) & 63));
    o[3] = (char)(0x80 | (cp & 63));
    return 4;
}

/* Length of the well-formed UTF-8 sequence at s[0..n) (2-4 bytes; no
 * overlong forms, no surrogates, nothing past U+10FFFF), or 0. */
static size_t utf8_seq(const unsigned char *s, size_t n) {
    unsigned c = s[0];
    size_t len;
    unsigned cp, min;
    if (c >= 0xC2 && c <= 0xDF) {
        len = 2;
        cp = c & 0x1F;
        min = 0x80;
    } else if (c >= 0xE0 && c <= 0xEF) {
        len = 3;
        cp = c & 0x0F;
        min = 0x800;
    } else if (c >= 0xF0 && c <= 0xF4) {
        len = 4;
        cp = c & 0x07;
        min = 0x10000;
    } else return 0;
    if (n < len) return 0;
    for (size_t k = 1; k < len; k++) {
        if ((s[k] & 0xC0) != 0x80) return 0;
        cp = (cp << 6) | (s[k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
    return len;
}

/* Parse a string at p->i (which is '"').  If out is non-NULL the decoded
 * text is returned there (malloc'ed, NUL-terminated, *out_len bytes). */
static int parse_string(parser *p, char **out, size_t *out_len) {
    advance(p); /* opening quote */
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (p->i >= p->len) {
            fail(p, "unterminated string%s", "");
            goto bad;
        }
        unsigned char c = (unsigned char)p->s[p->i];
        if (c == '"') {
            advance(p);
            break;
        }
        if (c == '\n') {
            fail(p, "unterminated string (a line ends inside it)%s", "");
            goto bad;
        }
        if (c < 0x20) {
            fail(p, "control character in string (write it as an escape like \\t)%s", "");
            goto bad;
        }
        if (out && n + 8 > cap) {
            cap = cap ? cap * 2 : 32;
            char *nb = realloc(buf, cap);
            if (!nb) {
                fail(p, "out of memory%s", "");
                goto bad;
            }
            buf = nb;
        }
        if (c >= 0x80) {
            size_t len = utf8_seq((const unsigned char *)p->s + p->i, p->len - p->i);
            if (!len) {
                char what[48];
                snprintf(what, sizeof what, "invalid UTF-8 in string (byte 0x%02x)", c);
                fail(p, "%s (graph files are UTF-8)", what);
                goto bad;
            }
            for (size_t k = 0; k < len; k++) {
                if (out) buf[n++] = p->s[p->i];
                advance(p);
            }
            continue;
        }
        if (c != '\\') {
            if (out) buf[n++] = (char)c;
            advance(p);
            continue;
        }
        advance(p);
        if (p->i >= p->len) {
            fail(p, "unterminated string%s", "");
            goto bad;
        }
        char e = p->s[p->i];
        const char *simple = strchr("\"\\/bfnrt", e);
        if (e && simple) {
            static const char map[] = "\"\\/\b\f\n\r\t";
            if (out) buf[n++] = map[simple - "\"\\/bfnrt"];
            advance(p);
            continue;
        }
        if (e != 'u') {
            fail(p, "invalid escape in string%s", "");
            goto bad;
        }
        advance(p);
        unsigned cp;
        if (read_hex4(p, &cp)) {
            fail(p, "invalid \\u escape in string%s", "");
            goto bad;
        }
        /* cJSON stops a string at NUL: a value would silently lose its tail. */
        if (cp == 0) {
            fail(p, "\\u0000 (NUL) is not allowed in strings%s", "");
            goto bad;
        }
        if (cp >= 0xDC00 && cp <= 0xDFFF) {
            fail(p, "lone low surrogate (\\uDC00-\\uDFFF) in string%s", "");
            goto bad;
        }
        if (cp >= 0xD800 && cp < 0xDC00) {
            if (!(p->i + 1 < p->len && p->s[p->i] == '\\' && p->s[p->i + 1] == 'u')) {
                fail(p, "high surrogate not followed by a low surrogate \\uDC00-\\uDFFF%s", "");
                goto bad;
            }
            advance(p);
            advance(p);
            unsigned lo;
            if (read_hex4(p, &lo) || lo < 0xDC00 || lo > 0xDFFF) {
                fail(p, "invalid surrogate pair in string%s", "");
                goto bad;
            }
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        }
        if (out) n += utf8_put(buf + n, cp);
    }
    if (out) {
        if (!buf) buf = malloc(1);
        if (!buf) {
            fail(p, "out of memory%s", "");
            return -1;
        }
        buf[n] = 0;
        *out = buf;
        if (out_len) *out_len = n;
    }
    return 0;
bad:
    free(buf);
    return -1;
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int parse_number(parser *p) {
    size_t j = p->i;
    const char *s = p->s;
    if (j < p->len && s[j] == '-') j++;
    if (j >= p->len || !is_digit(s[j])) goto bad;
    if (s[j] == '0') j++;
    else
        while (j < p->len && is_digit(s[j])) j++;
    if (j < p->len && s[j] == '.') {
        j++;
        if (j >= p->len || !is_digit(s[j])) goto bad;
        while (j < p->len && is_digit(s[j])) j++;
    }
    if (j < p->len && (s[j] == 'e' || s[j] == 'E')) {
        j++;
        if (j < p->len && (s[j] == '+' || s[j] == '-')) j++;
        if (j >= p->len || !is_digit(s[j])) goto bad;
        while (j < p->len && is_digit(s[j])) j++;
    }
    while (p->i < j) advance(p);
    return 0;
bad:
    fail(p, "invalid number%s", "");
    return -1;
}

static int parse_value(parser *p, int depth, int recording, int kline, int kcol);

static int parse_object(parser *p, int depth, int recording) {
    advance(p); /* { */
    skip_ws(p);
    if (p->i < p->len && p->s[p->i] == '}') {
        advance(p);
        return 0;
    }
    for (;;) {
        skip_ws(p);
        if (p->i >= p->len) {
            fail(p, "unexpected end of file in object%s", "");
            return -1;
        }
        if (p->s[p->i] == '}') {
            fail(p, "trailing comma before '}' (JSON allows none)%s", "");
            return -1;
        }
        if (p->s[p->i] != '"') {
            fail(p, "expected a string key in object%s", "");
            return -1;
        }
        int kline = p->line, kcol = p->col;
        char *key = NULL;
        size_t klen = 0;
        if (parse_string(p, recording ? &key : NULL, &klen)) return -1;
        size_t saved = p->path_len;
        int rec = recording;
        if (recording) {
            int r = path_push(p, key, klen, -1);
            /* The editor's "ui" section: its position is enough (the runner
             * ignores what is inside, which may be large). */
            if (depth == 0 && strcmp(key, "ui") == 0) rec = 2;
            free(key);
            if (r) {
                fail(p, "out of memory%s", "");
                return -1;
            }
        }
        skip_ws(p);
        if (p->i >= p->len || p->s[p->i] != ':') {
            fail(p, "expected ':' after object key%s", "");
            return -1;
        }
        advance(p);
        skip_ws(p);
        if (rec == 1) {
            const fg_jpos_entry *first = lookup(p->jp, p->path);
            if (first) {
                add_dup(p, kline, kcol, first);
                rec = 0; /* a repeated member's children would collide with the first's */
            }
        }
        if (parse_value(p, depth + 1, rec, kline, kcol)) return -1;
        if (recording) {
            p->path_len = saved;
            p->path[saved] = 0;
        }
        skip_ws(p);
        if (p->i >= p->len) {
            fail(p, "unexpected end of file in object (missing '}')%s", "");
            return -1;
        }
        if (p->s[p->i] == ',') {
            advance(p);
            continue;
        }
        if (p->s[p->i] == '}') {
            advance(p);
            return 0;
        }
        fail(p, "expected ',' or '}' after object member%s", "");
        return -1;
    }
}

static int parse_array(parser *p, int depth, int recording) {
    advance(p); /* [ */
    skip_ws(p);
    if (p->i < p->len && p->s[p->i] == ']') {
        advance(p);
        return 0;
    }
    for (int idx = 0;; idx++) {
        skip_ws(p);
        if (idx > 0 && p->i < p->len && p->s[p->i] == ']') {
            fail(p, "trailing comma before ']' (JSON allows none)%s", "");
            return -1;
        }
        size_t saved = p->path_len;
        if (recording && path_push(p, NULL, 0, idx)) {
            fail(p, "out of memory%s", "");
            return -1;
        }
        if (parse_value(p, depth + 1, recording, 0, 0)) return -1;
        if (recording) {
            p->path_len = saved;
            p->path[saved] = 0;
        }
        skip_ws(p);
        if (p->i >= p->len) {
            fail(p, "unexpected end of file in array (missing ']')%s", "");
            return -1;
        }
        if (p->s[p->i] == ',') {
            advance(p);
            continue;
        }
        if (p->s[p->i] == ']') {
            advance(p);
            return 0;
        }
        fail(p, "expected ',' or ']' after array element%s", "");
        return -1;
    }
}

static int parse_value(parser *p, int depth, int recording, int kline, int kcol) {
    if (depth > FG_JPOS_MAX_DEPTH) {
        fail(p, "nesting deeper than 1000 levels%s", "");
        return -1;
    }
    if (p->i >= p->len) {
        fail(p, "unexpected end of file (expected a value)%s", "");
        return -1;
    }
    long idx = -1;
    if (recording) {
        const fg_jpos_entry *first = NULL;
        idx = record(p, p->line, p->col, kline, kcol, &first);
    }
    int r, children = recording == 1; /* 2: this value only */
    char c = p->s[p->i];
    if (c == '{') r = parse_object(p, depth, children);
    else if (c == '[') r = parse_array(p, depth, children);
    else if (c == '"') r = parse_string(p, NULL, NULL);
    else if (c == '-' || is_digit(c)) r = parse_number(p);
    else if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) {
        size_t j = p->i;
        while (j < p->len && j - p->i < 40 &&
               ((p->s[j] >= 'a' && p->s[j] <= 'z') || (p->s[j] >= 'A' && p->s[j] <= 'Z')))
            j++;
        char word[48];
        memcpy(word, p->s + p->i, j - p->i);
        word[j - p->i] = 0;
        if (strcmp(word, "true") && strcmp(word, "false") && strcmp(word, "null")) {
            fail(p, "invalid value '%s' (JSON literals are true, false and null; quote strings)", word);
            return -1;
        }
        while (p->i < j) advance(p);
        r = 0;
    } else {
        char what[16];
        if ((unsigned char)c < 0x20 || (unsigned char)c >= 0x7f)
            snprintf(what, sizeof what, "byte 0x%02x", (unsigned char)c);
        else snprintf(what, sizeof what, "'%c'", c);
        fail(p, "unexpected %s (expected a value)", what);
        return -1;
    }
    if (idx >= 0) p->jp->entries[idx].end = p->i;
    return r;
}

int fg_jpos_build(fg_jpos *jp, const char *text, size_t len, int *err_line, int *err_col, char *err, size_t err_size) {
    char dummy[8];
    if (!err || !err_size) {
        err = dummy;
        err_size = sizeof dummy;
    }
    memset(jp, 0, sizeof *jp);
    parser p = {.jp = jp, .s = text, .len = len, .line = 1, .col = 1, .err = err, .err_size = err_size};
    err[0] = 0;
    /* Strict RFC 8259 text, as the schema tools read it: no byte order mark,
     * no UTF-16/32. */
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) {
        fail(&p, "the file starts with a byte order mark (save it as UTF-8 without BOM)%s", "");
        goto done;
    }
    if (len >= 2 &&
        ((unsigned char)text[0] == 0xFF || (unsigned char)text[0] == 0xFE || (len >= 4 && (!text[0] || !text[1])))) {
        fail(&p, "the file looks like UTF-16 or UTF-32 (graph files are UTF-8)%s", "");
        goto done;
    }
    if (path_push(&p, "", 0, -1)) {
        fail(&p, "out of memory%s", "");
        goto done;
    }
    skip_ws(&p);
    if (p.i >= len) {
        fail(&p, "empty file (expected a JSON object)%s", "");
        goto done;
    }
    if (parse_value(&p, 0, 1, 0, 0)) goto done;
    skip_ws(&p);
    if (p.i < len) fail(&p, "unexpected text after the JSON value%s", "");
done:
    free(p.path);
    if (p.failed) {
        if (err_line) *err_line = p.err_line;
        if (err_col) *err_col = p.err_col;
        return -1;
    }
    return 0;
}

void fg_jpos_free(fg_jpos *jp) {
    for (size_t i = 0; i < jp->count; i++) free(jp->entries[i].path);
    for (size_t i = 0; i < jp->dup_count; i++) free(jp->dups[i].path);
    free(jp->entries);
    free(jp->slots);
    free(jp->dups);
    memset(jp, 0, sizeof *jp);
}

/* Rewrite ".<digits>" segments as "[digits]" (plugins may use either). */
static char *bracket_indices(const char *path) {
    size_t n = strlen(path);
    char *o = malloc(n * 2 + 1);
    if (!o) return NULL;
    size_t k = 0;
    for (size_t i = 0; i < n;) {
        if (path[i] == '.' && is_digit(path[i + 1])) {
            size_t j = i + 1;
            while (is_digit(path[j])) j++;
            if (path[j] == 0 || path[j] == '.' || path[j] == '[') {
                o[k++] = '[';
                memcpy(o + k, path + i + 1, j - i - 1);
                k += j - i - 1;
                o[k++] = ']';
                i = j;
                continue;
            }
        }
        o[k++] = path[i++];
    }
    o[k] = 0;
    return o;
}

const fg_jpos_entry *fg_jpos_find(const fg_jpos *jp, const char *path) {
    const fg_jpos_entry *e = lookup(jp, path);
    if (e || !strchr(path, '.')) return e;
    char *alt = bracket_indices(path);
    if (!alt) return NULL;
    e = lookup(jp, alt);
    free(alt);
    return e;
}

const fg_jpos_entry *fg_jpos_nearest(const fg_jpos *jp, const char *path) {
    char *buf = bracket_indices(path);
    if (!buf) return lookup(jp, "");
    for (;;) {
        const fg_jpos_entry *e = lookup(jp, buf);
        if (e || !*buf) {
            free(buf);
            return e;
        }
        char *cut = strrchr(buf, '.');
        char *br = strrchr(buf, '[');
        if (br > cut) cut = br;
        if (cut) *cut = 0;
        else buf[0] = 0;
    }
}
