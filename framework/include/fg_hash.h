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

/* What a file's contents are known by in cache keys, cheaply: device,
 * inode, mode, size, mtime and ctime to the nanosecond.  A rewrite, a
 * touch, a rename over it, even `cp -p` or `touch -r` change one of them
 * (users cannot set ctime back).  A missing file hashes as such.
 *
 * Returns 1 when the file changed in the last FG_FILE_SETTLE_SECONDS: the
 * stamps come from a coarse clock (a kernel tick; seconds on some file
 * systems), so another write within the same tick could leave all of them
 * as they are.  What was computed from such a file must not be kept on
 * disk; once the file is older than that, any later change moves a stamp. */
#define FG_FILE_SETTLE_SECONDS 2
int fg_hash_file_identity(fg_hasher *s, const char *path);

#endif
