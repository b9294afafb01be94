/* fg_xxh3's AVX2 build: this file alone is compiled with -mavx2, and runs
 * only where fg_xxh3.c found AVX2. */
#include "fg_xxh3.h"

void fg_xxh3_64_update_avx2(fg_xxh3_state *s, const void *data, size_t size);
void fg_xxh3_128_update_avx2(fg_xxh3_state *s, const void *data, size_t size);

#define FG_XXH3_LINKAGE
#define UPDATE_64 fg_xxh3_64_update_avx2
#define UPDATE_128 fg_xxh3_128_update_avx2
#include "fg_xxh3_body.h"
