#include "fg_hash.h"

#include <string.h>

void fg_hash_init(fg_hasher *s) { s->h = 1469598103934665603ull; }

void fg_hash_bytes(fg_hasher *s, const void *p, size_t n) {
    const unsigned char *b = p;
    uint64_t h = s->h;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    s->h = h;
}

void fg_hash_u64(fg_hasher *s, uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; i++) b[i] = (unsigned char)(v >> (8 * i)); /* same bytes on any endianness */
    fg_hash_bytes(s, b, 8);
}

void fg_hash_str(fg_hasher *s, const char *str) {
    if (!str) {
        fg_hash_u64(s, UINT64_MAX);
        return;
    }
    size_t n = strlen(str);
    fg_hash_u64(s, n);
    fg_hash_bytes(s, str, n);
}

void fg_hash_f64(fg_hasher *s, double v) {
    uint64_t u;
    if (v == 0) v = 0; /* -0 and +0 are the same value */
    memcpy(&u, &v, sizeof u);
    fg_hash_u64(s, u);
}

uint64_t fg_hash_final(const fg_hasher *s) {
    uint64_t z = s->h + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
