/* fg_xxh3 — XXH3 with AVX2 where the CPU has it (fg_xxh3.h).  The state
 * is the same struct in both builds: only the updates, where the bytes
 * are, are dispatched. */
#include "fg_xxh3.h"

#define FG_XXH3_LINKAGE static
#define UPDATE_64 update_64_base
#define UPDATE_128 update_128_base
#include "fg_xxh3_body.h"

#define STATE(s) ((XXH3_state_t *)(void *)(s)->opaque)

#if defined(__x86_64__) && defined(FG_XXH3_AVX2)
void fg_xxh3_64_update_avx2(fg_xxh3_state *s, const void *data, size_t size);
void fg_xxh3_128_update_avx2(fg_xxh3_state *s, const void *data, size_t size);

static int has_avx2(void) {
    static _Atomic int known = -1;
    int yes = known;
    if (yes < 0) {
        __builtin_cpu_init(); /* a plugin may run before the program's constructors have */
        known = yes = __builtin_cpu_supports("avx2") != 0;
    }
    return yes;
}
#else
static int has_avx2(void) { return 0; }
#define fg_xxh3_64_update_avx2 update_64_base
#define fg_xxh3_128_update_avx2 update_128_base
#endif

void fg_xxh3_64_reset(fg_xxh3_state *s) { (void)XXH3_64bits_reset(STATE(s)); }

void fg_xxh3_64_update(fg_xxh3_state *s, const void *data, size_t size) {
    if (has_avx2()) fg_xxh3_64_update_avx2(s, data, size);
    else update_64_base(s, data, size);
}

uint64_t fg_xxh3_64_digest(const fg_xxh3_state *s) {
    return XXH3_64bits_digest((const XXH3_state_t *)(const void *)s->opaque);
}

void fg_xxh3_128_reset(fg_xxh3_state *s) { (void)XXH3_128bits_reset(STATE(s)); }

void fg_xxh3_128_update(fg_xxh3_state *s, const void *data, size_t size) {
    if (has_avx2()) fg_xxh3_128_update_avx2(s, data, size);
    else update_128_base(s, data, size);
}

void fg_xxh3_128_digest(const fg_xxh3_state *s, uint64_t *high, uint64_t *low) {
    const XXH128_hash_t h = XXH3_128bits_digest((const XXH3_state_t *)(const void *)s->opaque);
    *high = h.high64;
    *low = h.low64;
}
