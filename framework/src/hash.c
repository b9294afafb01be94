#define _POSIX_C_SOURCE 200809L
#include "fg_hash.h"
#include "fg_clock.h"

#include <string.h>
#include <sys/stat.h>
#include <time.h>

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

int fg_hash_file_identity(fg_hasher *s, const char *path) {
    struct stat st;
    fg_hash_str(s, path);
    if (!path || stat(path, &st) != 0) {
        fg_hash_u64(s, UINT64_MAX);
        return 0;
    }
    fg_hash_u64(s, (uint64_t)st.st_dev);
    fg_hash_u64(s, (uint64_t)st.st_ino);
    fg_hash_u64(s, (uint64_t)st.st_mode);
    fg_hash_u64(s, (uint64_t)st.st_size);
    fg_hash_u64(s, (uint64_t)st.st_mtim.tv_sec);
    fg_hash_u64(s, (uint64_t)st.st_mtim.tv_nsec);
    fg_hash_u64(s, (uint64_t)st.st_ctim.tv_sec);
    fg_hash_u64(s, (uint64_t)st.st_ctim.tv_nsec);
    double m = (double)st.st_mtim.tv_sec + st.st_mtim.tv_nsec * 1e-9;
    double c = (double)st.st_ctim.tv_sec + st.st_ctim.tv_nsec * 1e-9;
    return (m > c ? m : c) + FG_FILE_SETTLE_SECONDS >= fg_clock_wall();
}
