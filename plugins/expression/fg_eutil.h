/* fg_eutil — small helpers shared by the expression modules: the error
 * setter (core functions report where things went wrong without a host,
 * one line into the caller's char *err, size_t err_len) and the emotion
 * names. */
#ifndef FG_EUTIL_H
#define FG_EUTIL_H
#include <stddef.h>

/* A buffer this long holds any message of the expression core. */
enum { FG_EMSG_LEN = 1024 };

/* Set the message (first error wins, like host->error: the caller starts
 * with an empty buffer). */
void fg_eerr_set(char *err, size_t err_len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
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
