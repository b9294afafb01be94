/* fg_aligner — timed phonemes from a recording (the fg_speech_align
 * library): forced alignment of a transcript, or phone recognition of the
 * audio alone.
 *   - English (a voice starting "en"): CMU PocketSphinx with its US English
 *     model.  With a transcript, a grammar of the transcript's phones (one
 *     dictionary "word" per phone, pronunciations from the CMU dictionary,
 *     espeak-ng for words it lacks); without, its all-phone search.
 *   - Any other espeak-ng language: dynamic time warping on MFCCs between the
 *     audio and espeak-ng's synthesis of the transcript, carrying espeak-ng's
 *     phoneme times over the warp (the method of aeneas).  Needs the
 *     transcript.
 * Errors and warnings as in fg_speech.h. */
#ifndef FG_ALIGNER_H
#define FG_ALIGNER_H
#include "fg_speech.h"

typedef enum fg_align_method { FG_ALIGN_METHOD_AUTO = 0, FG_ALIGN_METHOD_SPHINX, FG_ALIGN_METHOD_DTW } fg_align_method;

/* Alignments scoring below this are refused (see fg_align_audio): matching
 * transcripts scored 0.81-1 in the tests (10 dB SNR noise included, the
 * lowest an espeak-ng line at 230 words/min), another recording's 0.21,
 * one with four of nine words wrong 0.67; most wrong ones find no path. */
#define FG_ALIGN_MIN_CONFIDENCE 0.7

/* A DTW alignment scoring below this is warned about (see fg_align_audio). */
#define FG_DTW_WARN_CONFIDENCE 0.2

typedef struct fg_align_opts {
    const char *transcript; /* the words spoken; NULL or "": audio alone */
    const char *voice;      /* espeak-ng voice naming the language ("en-us", "de") */
    int method;             /* fg_align_method; AUTO: PocketSphinx for English, else DTW */
    double min_confidence;  /* refuse below this (0..1) */
    const char *where;      /* names the input in messages (node id, file) */
} fg_align_opts;

typedef struct fg_align_report {
    int method;                        /* the method that ran */
    double confidence;                 /* 0..1, see fg_align_audio */
    size_t words;                      /* words in the transcript */
    size_t words_found;                /* of them, placed on speech (not squeezed into a frame or two) */
    size_t oov;                        /* words pronounced by espeak-ng (not in the CMU dictionary) */
    size_t pieces;                     /* PocketSphinx with a transcript: pieces the line was aligned in */
    double mismatch_from, mismatch_to; /* seconds: where 4 of 8 half-second windows in a row score
                                          far below free recognition (a wrong sentence), else 0 */
} fg_align_report;

/* Align u's audio (u->samples, any rate; phonemes empty) and fill its
 * phonemes, covering [0, T].  The confidence (PocketSphinx) is the share
 * of half-second windows whose acoustic score under the alignment is close
 * to free phone recognition's (a likelihood ratio; of a line aligned in
 * pieces, the windows of the third of them that score lowest), or (DTW) how much
 * closer the frames the warp pairs are than unrelated frames; below
 * opts->min_confidence a PocketSphinx alignment is refused with FG_EINVAL
 * (the transcript does not match the audio), and so is one with a
 * mismatch (see fg_align_report) unless min_confidence is 0; a DTW one below
 * FG_DTW_WARN_CONFIDENCE is warned about.
 * Returns 0 or a negative FG_E* code with a message in err. */
int fg_align_audio(fg_utterance *u, const fg_align_opts *opts, fg_align_report *rep, fg_speech_warn_fn warn,
                   void *warn_ctx, char *err, size_t errlen);

/* The audio as 16 kHz 16-bit samples, what the acoustic models take
 * (resampled with soxr).  Returns 0 or FG_ENOMEM. */
int fg_align_resample16k(const float *x, size_t n, int rate, short **out, size_t *out_n);

/* The words of a transcript, lower case, punctuation dropped (apostrophes
 * inside a word kept), in `buf`; returns the count and sets words[i]. */
size_t fg_align_words(const char *text, char *buf, size_t cap, char **words, size_t max_words);

/* A transcript file: UTF-8 text of at most FG_SPEECH_MAX_TEXT bytes, no NUL
 * bytes; *text malloc'd.  0 or a negative FG_E* code naming the file. */
int fg_align_read_transcript(const char *path, char **text, char *err, size_t errlen);

#endif
