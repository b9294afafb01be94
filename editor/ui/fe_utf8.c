#include "fe_utf8.h"

static int is_continuation(unsigned char c) { return (c & 0xC0) == 0x80; }

/* The length of the sequence starting with lead byte c, 0 if c cannot
 * start one. */
static size_t sequence_length(unsigned char c) {
    if (c < 0x80) return 1;
    if (c >= 0xC2 && c <= 0xDF) return 2;
    if (c >= 0xE0 && c <= 0xEF) return 3;
    if (c >= 0xF0 && c <= 0xF4) return 4;
    return 0;
}

/* Length of the valid sequence at s[i], or 0 when it is malformed. */
static size_t valid_length(const char *s, size_t len, size_t i) {
    const unsigned char *u = (const unsigned char *)s;
    size_t n = sequence_length(u[i]);
    if (n == 0 || i + n > len) return 0;
    for (size_t k = 1; k < n; k++)
        if (!is_continuation(u[i + k])) return 0;
    return n;
}

uint32_t fe_utf8_next(const char *s, size_t len, size_t *i) {
    const unsigned char *u = (const unsigned char *)s;
    size_t n = valid_length(s, len, *i);
    if (n == 0) {
        *i += 1;
        return 0xFFFD;
    }
    uint32_t cp;
    if (n == 1) cp = u[*i];
    else if (n == 2) cp = (uint32_t)(u[*i] & 0x1F) << 6 | (u[*i + 1] & 0x3F);
    else if (n == 3) cp = (uint32_t)(u[*i] & 0x0F) << 12 | (uint32_t)(u[*i + 1] & 0x3F) << 6 | (u[*i + 2] & 0x3F);
    else
        cp = (uint32_t)(u[*i] & 0x07) << 18 | (uint32_t)(u[*i + 1] & 0x3F) << 12 | (uint32_t)(u[*i + 2] & 0x3F) << 6 |
             (u[*i + 3] & 0x3F);
    *i += n;
    return cp;
}

size_t fe_utf8_next_boundary(const char *s, size_t len, size_t i) {
    if (i >= len) return len;
    size_t n = valid_length(s, len, i);
    return i + (n ? n : 1);
}

size_t fe_utf8_prev_boundary(const char *s, size_t i) {
    if (i == 0) return 0;
    /* Step back over up to three continuation bytes to a lead byte whose
     * sequence ends exactly at i; otherwise the last byte stands alone. */
    for (size_t back = 2; back <= 4 && back <= i; back++) {
        size_t start = i - back;
        if (!is_continuation((unsigned char)s[start]) && valid_length(s, i, start) == back) return start;
        if (!is_continuation((unsigned char)s[start])) break;
    }
    return i - 1;
}

size_t fe_utf8_fit(const char *s, size_t len, size_t max) {
    size_t i = 0;
    while (i < len) {
        size_t next = fe_utf8_next_boundary(s, len, i);
        if (next > max) break;
        i = next;
    }
    return i;
}
