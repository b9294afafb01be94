/*
 * fg_hash.h — the 64-bit hash behind the runtime cache keys (FNV-1a with a
 * splitmix finaliser): stable across runs and machines, not cryptographic.
 */
#ifndef FG_HASH_H
#define FG_HASH_H

#include <stddef.h>
#include <stdint.h>

typedef struct fg_hasher {
    uint64_t h;
} fg_hasher;

void fg_hash_init(fg_hasher *s);
void fg_hash_bytes(fg_hasher *s, const void *p, size_t n);
/* Strings are hashed with their length, so ("ab","c") != ("a","bc"). */
void fg_hash_str(fg_hasher *s, const char *str);
void fg_hash_u64(fg_hasher *s, uint64_t v);
void fg_hash_f64(fg_hasher *s, double v);
uint64_t fg_hash_final(const fg_hasher *s);

#endif
