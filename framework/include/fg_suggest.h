#ifndef FG_SUGGEST_H
#define FG_SUGGEST_H
/* "Did you mean": the candidate closest to a misspelled word, by edit
 * distance (case ignored), offered one at a time. */
#include <stddef.h>

typedef struct fg_nearest {
    const char *word;
    const char *best; /* NULL: nothing close enough yet */
    size_t best_distance;
} fg_nearest;

void fg_nearest_init(fg_nearest *n, const char *word);
void fg_nearest_offer(fg_nearest *n, const char *candidate);
/* The closest candidate if it is near enough to be a slip, else NULL. */
const char *fg_nearest_get(const fg_nearest *n);

/* Levenshtein distance, case ignored; stops counting at limit + 1. */
size_t fg_edit_distance(const char *a, const char *b, size_t limit);

#endif
