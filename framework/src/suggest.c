#include "fg_suggest.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* Longer words than this are not compared: nobody misspells a paragraph. */
#define SUGGEST_MAX_LEN 256

static size_t min3(size_t a, size_t b, size_t c) { return a < b ? (a < c ? a : c) : (b < c ? b : c); }

static size_t swap_cost(char x, char y) { return tolower((unsigned char)x) == tolower((unsigned char)y) ? 0 : 1; }

/* Names that differ only in their numbers (r0 and r1, motion0 and motion2)
 * are other things of a series, not slips. */
static int only_numbers_differ(const char *a, const char *b) {
    if (strcasecmp(a, b) == 0) return 0;
    for (;;) {
        while (isdigit((unsigned char)*a)) a++;
        while (isdigit((unsigned char)*b)) b++;
        if (!*a || !*b) return !*a && !*b;
        if (tolower((unsigned char)*a++) != tolower((unsigned char)*b++)) return 0;
    }
}

size_t fg_edit_distance(const char *a, const char *b, size_t limit) {
    size_t la = strlen(a), lb = strlen(b);
    if (la > SUGGEST_MAX_LEN || lb > SUGGEST_MAX_LEN) return limit + 1;
    if ((la > lb ? la - lb : lb - la) > limit) return limit + 1;
    size_t row[SUGGEST_MAX_LEN + 1];
    for (size_t j = 0; j <= lb; j++) row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0], low = i;
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            row[j] = min3(up + 1, row[j - 1] + 1, diag + swap_cost(a[i - 1], b[j - 1]));
            diag = up;
            if (row[j] < low) low = row[j];
        }
        if (low > limit) return limit + 1;
    }
    return row[lb];
}

/* A slip: at most a third of the word wrong, and never more than 3 edits;
 * words of one or two characters are too short to guess from. */
#define SUGGEST_MIN_LEN 3
static size_t slip_limit(const char *word) {
    size_t n = strlen(word) / 3;
    return n < 1 ? 1 : n > 3 ? 3 : n;
}

void fg_nearest_init(fg_nearest *n, const char *word) {
    n->word = word ? word : "";
    n->best = NULL;
    n->best_distance = (size_t)-1;
}

void fg_nearest_offer(fg_nearest *n, const char *candidate) {
    if (!candidate || strlen(n->word) < SUGGEST_MIN_LEN || only_numbers_differ(n->word, candidate)) return;
    size_t d = fg_edit_distance(n->word, candidate, slip_limit(n->word));
    if (d <= slip_limit(n->word) && d < n->best_distance) {
        n->best = candidate;
        n->best_distance = d;
    }
}

const char *fg_nearest_get(const fg_nearest *n) { return n->best; }
