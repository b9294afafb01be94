/* fg_sphinx — the PocketSphinx side of fg_aligner (English): a decoder
 * with the US English model, forced alignment of a phone chain, free phone
 * recognition, and pronunciations.  Frames are 10 ms. */
#ifndef FG_SPHINX_H
#define FG_SPHINX_H
#include <stddef.h>

typedef struct fg_sphinx fg_sphinx;

/* One decoded segment: phone id (fg_sphinx_phone_name; -1 for silence or
 * noise), first and last frame, acoustic log-likelihood (natural log). */
typedef struct fg_sphinx_seg {
    int phone, sf, ef;
    double ascr;
} fg_sphinx_seg;

fg_sphinx *fg_sphinx_new(char *err, size_t errlen);
void fg_sphinx_free(fg_sphinx *s);

/* Forced alignment of 16 kHz audio to the phone chain; segments malloc'd.
 * skip_prob > 0: each phone may be left out with that prior; beam > 0:
 * this beam instead of the usual one; may_end (NULL: the chain's end
 * only): may_end[i] nonzero, the alignment may also end after phone i
 * (a piece of a line: its last words may lie beyond the audio given).
 * ascr: the total acoustic log-likelihood.  0 or a negative FG_E* code. */
int fg_sphinx_align(fg_sphinx *s, const short *pcm, size_t n, const int *phones, size_t nphones,
                    const unsigned char *may_end, double skip_prob, double beam, fg_sphinx_seg **segs, size_t *nsegs,
                    double *ascr, char *err, size_t errlen);

/* Free phone recognition (all-phone search, no language model), in one
 * of two decoders: RECOGNIZE, the phones of audio alone (every frame
 * scored); YARDSTICK, the best acoustic score any phones reach, which an
 * alignment's confidence is measured against (20 ms frames, 2 Gaussians
 * a phone: 25 % of the cost; its segments come back in 10 ms frames like
 * the others'). */
typedef enum fg_sphinx_free_mode { FG_SPHINX_RECOGNIZE, FG_SPHINX_YARDSTICK } fg_sphinx_free_mode;
int fg_sphinx_phones(fg_sphinx *s, fg_sphinx_free_mode mode, const short *pcm, size_t n, fg_sphinx_seg **segs,
                     size_t *nsegs, double *ascr, char *err, size_t errlen);

/* ARPAbet name (any case, no stress digit) ↔ phone id. */
int fg_sphinx_phone_id(const char *name);
const char *fg_sphinx_phone_name(int id);

/* CMU dictionary pronunciations of `words` (lower case): prons[i]
 * malloc'd (NULL, pron_len 0: not in the dictionary).  0 or FG_E*. */
int fg_sphinx_lookup(char **words, size_t nwords, int **prons, int *pron_len, char *err, size_t errlen);

/* espeak-ng's en-us pronunciation of one word, as phone ids (malloc'd;
 * NULL if it has no phones). */
int fg_sphinx_espeak_pron(const char *word, int **pron, int *len, char *err, size_t errlen);

#endif
