#include "fg_eutil.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void fg_eerr_set(fg_eerr *e, const char *fmt, ...) {
    if (!e || e->msg[0]) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
}

const char *const fg_emotion_names[FG_EMOTION_COUNT + 1] = {
    "neutral", "happy", "sad", "angry", "fear", "surprised", "disgusted", NULL};

int fg_emotion_index(const char *name) {
    if (!name) return -1;
    for (int i = 0; i < FG_EMOTION_COUNT; i++)
        if (strcmp(name, fg_emotion_names[i]) == 0) return i;
    return -1;
}
