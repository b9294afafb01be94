/* fg_xxh3 — XXH3 (Debian's xxhash header, compiled in), fed in pieces,
 * with AVX2 where the CPU has it.
 *
 * The header picks its vector unit when it is compiled, so a program
 * built for any x86-64 gets SSE2: on a 3 MB rig that is 0.11 ms, AVX2
 * 0.06 ms.  This compiles it twice and asks the CPU once.  The hashes are
 * XXH3_64bits' and XXH3_128bits' of the pieces one after the other,
 * whichever build runs. */
#ifndef FG_XXH3_H
#define FG_XXH3_H
#include <stddef.h>
#include <stdint.h>

/* An XXH3_state_t, kept opaque (on the stack: no allocation). */
typedef struct fg_xxh3_state {
    _Alignas(64) unsigned char opaque[640];
} fg_xxh3_state;

void fg_xxh3_64_reset(fg_xxh3_state *s);
void fg_xxh3_64_update(fg_xxh3_state *s, const void *data, size_t size);
uint64_t fg_xxh3_64_digest(const fg_xxh3_state *s);

void fg_xxh3_128_reset(fg_xxh3_state *s);
void fg_xxh3_128_update(fg_xxh3_state *s, const void *data, size_t size);
/* The 128-bit hash as its high and low halves. */
void fg_xxh3_128_digest(const fg_xxh3_state *s, uint64_t *high, uint64_t *low);

#endif
