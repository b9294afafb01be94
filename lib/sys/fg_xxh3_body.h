/* The update loops of fg_xxh3, included by fg_xxh3.c (as built) and by
 * fg_xxh3_avx2.c (built with -mavx2) under the names they give
 * UPDATE_64 and UPDATE_128, with the linkage FG_XXH3_LINKAGE. */
#define XXH_INLINE_ALL
#include <xxhash.h>

_Static_assert(sizeof(XXH3_state_t) <= sizeof(fg_xxh3_state) && _Alignof(XXH3_state_t) <= 64,
               "fg_xxh3_state holds an XXH3_state_t");

FG_XXH3_LINKAGE void UPDATE_64(fg_xxh3_state *s, const void *data, size_t size) {
    (void)XXH3_64bits_update((XXH3_state_t *)(void *)s->opaque, data, size);
}

FG_XXH3_LINKAGE void UPDATE_128(fg_xxh3_state *s, const void *data, size_t size) {
    (void)XXH3_128bits_update((XXH3_state_t *)(void *)s->opaque, data, size);
}
