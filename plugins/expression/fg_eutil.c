#define _DEFAULT_SOURCE /* madvise */
#include "fg_eutil.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>

void fg_eerr_set(char *err, size_t err_len, const char *fmt, ...) {
    if (!err || !err_len || err[0]) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, err_len, fmt, ap);
    va_end(ap);
}

const char *const fg_emotion_names[FG_EMOTION_COUNT + 1] = {"neutral", "happy",     "sad",       "angry",
                                                            "fear",    "surprised", "disgusted", NULL};

int fg_emotion_index(const char *name) {
    if (!name) return -1;
    for (int i = 0; i < FG_EMOTION_COUNT; i++)
        if (strcmp(name, fg_emotion_names[i]) == 0) return i;
    return -1;
}

int fg_emotion_lookup(const char *name) {
    if (!name || !name[0]) return -1;
    int exact = fg_emotion_index(name);
    if (exact >= 0) return exact;
    int found = -1, count = 0;
    for (int i = 0; i < FG_EMOTION_COUNT; i++)
        if (strcasecmp(name, fg_emotion_names[i]) == 0) return i;
    for (int i = 0; i < FG_EMOTION_COUNT; i++)
        if (strncasecmp(name, fg_emotion_names[i], strlen(name)) == 0) {
            found = i;
            count++;
        }
    return count == 1 ? found : -1;
}

void *fg_big_alloc(size_t bytes) {
    const size_t huge = (size_t)2 << 20;
    if (bytes < huge / 2) return malloc(bytes ? bytes : 1);
    /* Whole, aligned 2 MiB pages: a partial one would fall back to 4 KiB
     * pages and their faults. */
    size_t rounded = (bytes + huge - 1) & ~(huge - 1);
    void *p = NULL;
    if (rounded < bytes || posix_memalign(&p, huge, rounded) != 0) return NULL;
#ifdef MADV_HUGEPAGE
    madvise(p, rounded, MADV_HUGEPAGE); /* advice only: failure is harmless */
#endif
    return p;
}
