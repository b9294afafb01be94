/* fg_vocab — the simulated session's sentences: generated from a small
 * built-in vocabulary by templates (deterministic for a seed) and chosen
 * greedily for phoneme and diphone coverage, as phoneme-balanced corpora
 * are built. */
#ifndef FG_VOCAB_H
#define FG_VOCAB_H
#include <stddef.h>
#include <stdint.h>

#include "fg_eutil.h"

/* Phonemes of one word: symbols (each NUL-terminated) into *syms, count in
 * *n; return 0 or a negative code with err set. */
typedef int (*fg_vocab_phonemize_fn)(void *ctx, const char *word, char (**syms)[24], size_t *n, char *err,
                                     size_t err_len);

/* Candidate sentence `index` for `seed` into buf ("The old sailor ..."). */
void fg_vocab_sentence(uint64_t seed, size_t index, char *buf, size_t len);

/* Choose n sentences out of a pool of candidates: repeatedly the one whose
 * phonemes and diphones (across word boundaries too) add the most
 * not-yet-frequent units per phoneme.  *out (malloc'd array of malloc'd
 * strings) receives them in selection order; *coverage the number of
 * distinct phonemes and diphones covered.  Each vocabulary word used is
 * phonemized once. */
int fg_vocab_select(size_t n, uint64_t seed, fg_vocab_phonemize_fn ph, void *ctx, char ***out, size_t coverage[2],
                    char *err, size_t err_len);
void fg_vocab_free(char **s, size_t n);

/* Every distinct word the sentences can use (lower case, static strings)
 * into out (room for cap); returns how many, or cap + 1 if out is too
 * small. */
size_t fg_vocab_words(const char **out, size_t cap);

#endif
