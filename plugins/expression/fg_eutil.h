/* fg_eutil — small helpers shared by the expression modules: an error
 * message buffer (so plain-C core functions can report where things went
 * wrong without a host) and the emotion names. */
#ifndef FG_EUTIL_H
#define FG_EUTIL_H
#include <stddef.h>

typedef struct fg_eerr {
    char msg[1024];
} fg_eerr;

/* Set the message (first error wins, like host->error). */
void fg_eerr_set(fg_eerr *e, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

enum { FG_EMOTION_COUNT = 7 };
/* neutral, happy, sad, angry, fear, surprised, disgusted (NULL-terminated). */
extern const char *const fg_emotion_names[FG_EMOTION_COUNT + 1];
/* Index of an emotion name, or -1. */
int fg_emotion_index(const char *name);
/* An emotion a person typed: its name, case ignored, or a unique prefix
 * ("Disgust" is disgusted).  -1 when none or several fit. */
int fg_emotion_lookup(const char *name);

/* Memory for a large array that is filled once and read at once (the
 * sampler's coefficients and index): from about 1 MiB up it is whole 2 MiB
 * pages advised as transparent huge pages, because first-touch page faults
 * of 4 KiB pages were most of the sampler's open time (a fault per 4 KiB
 * costs more than reading the data).  Release with free(). */
void *fg_big_alloc(size_t bytes);

/* Progress of long core work (database build, simulation), which the
 * callback may cancel by returning non-zero; the host's progress is
 * fg_progress_fn (fg_host.h), which cannot. */
typedef int (*fg_core_progress_fn)(void *ctx, double fraction);

#endif
