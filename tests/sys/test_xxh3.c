/* fg_xxh3 gives XXH3_64bits and XXH3_128bits of the pieces it is fed one
 * after the other, whatever way they are cut and whichever build answers
 * (the AVX2 one is checked too where the CPU has it): shared files are
 * named by it, and a name must not change with the machine. */
#include "fg_xxh3.h"
#include "fg_check.h"

#include <stdlib.h>
#include <string.h>

#define XXH_INLINE_ALL
#include <xxhash.h>

void fg_xxh3_64_update_avx2(fg_xxh3_state *s, const void *data, size_t size);
void fg_xxh3_128_update_avx2(fg_xxh3_state *s, const void *data, size_t size);

typedef struct range {
    const unsigned char *data;
    size_t size;
} range;

/* The hashes of r[0 .. count) through the dispatching updates, or the AVX2
 * build's own. */
static void hash(const range *r, size_t count, int avx2_only, uint64_t *h64, uint64_t *high, uint64_t *low) {
    fg_xxh3_state a, b;
    fg_xxh3_64_reset(&a);
    fg_xxh3_128_reset(&b);
    for (size_t i = 0; i < count; i++) {
#if defined(__x86_64__)
        if (avx2_only) {
            fg_xxh3_64_update_avx2(&a, r[i].data, r[i].size);
            fg_xxh3_128_update_avx2(&b, r[i].data, r[i].size);
            continue;
        }
#else
        (void)avx2_only;
#endif
        fg_xxh3_64_update(&a, r[i].data, r[i].size);
        fg_xxh3_128_update(&b, r[i].data, r[i].size);
    }
    *h64 = fg_xxh3_64_digest(&a);
    fg_xxh3_128_digest(&b, high, low);
}

int main(void) {
    const size_t n = (3u << 20) + 77;
    unsigned char *bytes = malloc(n);
    REQUIRE(bytes != NULL);
    uint32_t x = 12345;
    for (size_t i = 0; i < n; i++) bytes[i] = (unsigned char)((x = x * 1103515245u + 12345u) >> 16);
    const size_t lengths[] = {0, 1, 3, 16, 17, 128, 129, 240, 241, 1024, 4096, 65536, 1u << 20, n};
    int avx2 = 0;
#if defined(__x86_64__)
    __builtin_cpu_init();
    avx2 = __builtin_cpu_supports("avx2");
#endif
    for (size_t k = 0; k < sizeof lengths / sizeof lengths[0]; k++) {
        const size_t len = lengths[k];
        const uint64_t want64 = XXH3_64bits(bytes, len);
        const XXH128_hash_t want128 = XXH3_128bits(bytes, len);
        /* Whole, and cut at random places into up to 40 ranges. */
        for (int cuts = 0; cuts < 40; cuts += 13) {
            range r[41];
            size_t count = 0, at = 0;
            for (int c = 0; c < cuts && at < len; c++) {
                size_t take = (x = x * 1103515245u + 12345u) % (len / 8 + 2);
                if (take > len - at) take = len - at;
                r[count++] = (range){bytes + at, take};
                at += take;
            }
            r[count++] = (range){bytes + at, len - at};
            for (int build = 0; build <= avx2; build++) {
                uint64_t h64, hi, lo;
                hash(r, count, build, &h64, &hi, &lo);
                CHECK(h64 == want64, "%s: 64-bit hash of %zu bytes in %zu pieces", build ? "AVX2" : "dispatched", len,
                      count);
                CHECK(hi == want128.high64 && lo == want128.low64, "%s: 128-bit hash of %zu bytes in %zu pieces",
                      build ? "AVX2" : "dispatched", len, count);
            }
        }
    }
    free(bytes);
    TEST_DONE();
}
