/* fg_speech — speech as plain C (the fg_speech library): utterances,
 * espeak-ng synthesis, alignment files, the prebuilt viseme model, and
 * (through fg_visemes.h) the viseme model, knots and spline.  Flite and
 * recorded audio are the speech plugins' (fg_flite.h, fg_recorded.h).
 *
 * An utterance is the phonemes (IPA, start, end, class, word index) that
 * cover [0, T] without gaps or overlaps, T = the audio's length, and the
 * audio (mono float).  Errors are written to err (errlen bytes) as one line
 * naming where they happened ("file:line: ..."); warnings go to the
 * optional warn callback. */
#ifndef FG_SPEECH_H
#define FG_SPEECH_H
#include <facegraph/plugin.h>
#include <stddef.h>

#include "fg_ipa.h"
#include "fg_visemes.h"

/* Longest text accepted by the TTS sources (bytes).  ~2,000 words, about
 * 12 minutes of speech: beyond that a line should be split, and we would
 * rather say so than allocate gigabytes. */
#define FG_SPEECH_MAX_TEXT 16384

typedef struct fg_utterance {
    size_t count;
    fg_phoneme *phonemes; /* symbols malloc'd, owned by the utterance    */
    double duration;      /* T, seconds                                  */
    int sample_rate;      /* Hz                                          */
    size_t sample_count;
    float *samples;       /* mono, [-1, 1]                               */
    char language[32];    /* voice / language, "" if unknown             */
    int samples_borrowed; /* 1: samples belong to the caller's allocator
                           * (fg_espeak_synth_into): not freed here      */
} fg_utterance;

/* Memory for `count` samples, e.g. inside a host output buffer; NULL on
 * failure. */
typedef float *(*fg_sample_alloc_fn)(void *ctx, size_t count);

typedef void (*fg_speech_warn_fn)(void *ctx, const char *msg);

/* Synthesize `text` with espeak-ng (voice e.g. "en-us", "de"; rate in
 * words/min 80–450; pitch 0–99).  Each call runs espeak-ng in a fresh child
 * process (libespeak-ng keeps state between calls), so the same input gives
 * byte-identical output and calls may run in parallel.  The audio is what
 * `espeak-ng -w` writes for the line (a sentence pause at the end), with
 * 50 ms of silence put first when espeak-ng starts speaking at sample 0,
 * so that speech always starts and ends with a pause.
 * Returns 0, or a negative FG_E* code with a message in err. */
int fg_espeak_synth(const char *text, const char *voice, int rate_wpm, int pitch, fg_utterance *out, char *err,
                    size_t errlen);

/* The same, with the samples written straight into memory from
 * alloc(alloc_ctx, count) (out->samples_borrowed = 1): a node synthesizes
 * into its output buffer without a copy.  alloc NULL: malloc. */
int fg_espeak_synth_into(const char *text, const char *voice, int rate_wpm, int pitch, fg_sample_alloc_fn alloc,
                         void *alloc_ctx, fg_utterance *out, char *err, size_t errlen);

/* A synthesis set going ahead (fg_espeak_begin) and not yet collected. */
typedef struct fg_espeak_job fg_espeak_job;
/* Start fg_espeak_synth_into's work in its child and return at once, so
 * that the caller can do other work meanwhile.  A process that has not
 * loaded libespeak-ng yet forks first and the child loads it (the fork
 * copies less, and the loading runs beside the caller).  NULL with a
 * message if it cannot start (the text, voice, rate or pitch refused, no
 * process); fg_espeak_synth_into then says the same. */
fg_espeak_job *fg_espeak_begin(const char *text, const char *voice, int rate_wpm, int pitch, char *err, size_t errlen);
/* Wait for the job and make its utterance: the same result, errors and
 * samples as fg_espeak_synth_into with the job's arguments.  Once per
 * job; free it after with fg_espeak_job_free. */
int fg_espeak_finish_into(fg_espeak_job *job, fg_sample_alloc_fn alloc, void *alloc_ctx, fg_utterance *out, char *err,
                          size_t errlen);
/* Free a job, first stopping one not collected (its child killed and
 * reaped); NULL ok. */
void fg_espeak_job_free(fg_espeak_job *job);

/* 0 if espeak-ng knows `voice`, else FG_EINVAL with a message.  Asks
 * espeak-ng itself (loads the library, runs a child process). */
int fg_espeak_check_voice(const char *voice, char *err, size_t errlen);

/* The same answer without loading espeak-ng (fg_espeak_voices.c): from a
 * list of espeak-ng's voices kept in cache_dir ("" or NULL: in memory
 * only), made once through espeak-ng and remade when its data or library
 * change.  0, FG_EINVAL (unknown voice), or another negative code when
 * the list could not be made (espeak-ng missing). */
int fg_espeak_voice_known(const char *voice, const char *cache_dir, char *err, size_t errlen);

/* Call fn(ctx, path) for each file that synthesis with `voice` reads and
 * no parameter names: the libespeak-ng file (the one the voice list was
 * made with; loaded to know it only if the list does not say),
 * espeak-ng-data's phoneme tables and dictionaries, the voice file and
 * its variant's file, for an MBROLA voice the mbrola program and its
 * voice data ($HOME/espeak-ng-data too, and paths that may not exist
 * whose appearing would change what is read).
 * Uses the voice list (cache_dir as for fg_espeak_voice_known).  0, or a
 * negative code (nothing called; FG_EINVAL for a voice name that would
 * lead outside the data's voice folders). */
int fg_espeak_voice_files(const char *voice, const char *cache_dir, void (*fn)(void *ctx, const char *path), void *ctx);

/* Call fn(ctx, name) for each environment variable synthesis with
 * `voice` depends on (where espeak-ng's data and library are; PATH for
 * MBROLA voices). */
void fg_espeak_voice_env(const char *voice, void (*fn)(void *ctx, const char *name), void *ctx);

/* Alignment formats of a recorded line. */
typedef enum fg_align_format {
    FG_ALIGN_AUTO = 0,
    FG_ALIGN_TEXTGRID,
    FG_ALIGN_JSON,
    FG_ALIGN_RHUBARB_TSV,
    FG_ALIGN_RHUBARB_JSON
} fg_align_format;

/* Read an alignment file into phonemes (sorted, checked: no overlaps, no
 * unsorted entries; gaps become pauses).  `tier` names the TextGrid tier
 * holding phones (NULL: "phones", or the only/first interval tier whose name
 * ends in "phones"/"phone"); a "words" tier, if any, gives word indices.
 * Labels: IPA or (upper-case) ARPAbet; "", "sil", "sp", "spn" = pause;
 * unknown symbols are kept, warned about and drawn as the DD viseme.
 * Only phonemes are filled (no audio); duration = the alignment's end. */
int fg_alignment_read(const char *path, int format, const char *tier, fg_utterance *out, fg_speech_warn_fn warn,
                      void *warn_ctx, char *err, size_t errlen);

/* The parsing behind both: T is the audio's length (Rhubarb TSV cues need
 * it; a time more than 20 ms past it is refused at its own line), or -1
 * without audio.  Phonemes as read, not yet finished. */
int fg_alignment_parse(const char *path, int format, const char *tier, double T, fg_utterance *out,
                       fg_speech_warn_fn warn, void *warn_ctx, char *err, size_t errlen);

/* An alignment ending more than this before its audio (seconds) is warned
 * about: longer than a sentence pause, so speech may have no phonemes. */
#define FG_ALIGN_END_GAP 1.0

/* Warn (naming `where` and the gap) when an alignment ending at `end`
 * leaves more than FG_ALIGN_END_GAP of the audio (length T) uncovered. */
void fg_alignment_check_end(const char *where, double end, double T, fg_speech_warn_fn warn, void *warn_ctx);

/* Append a phoneme (symbol copied, class from fg_ipa).  Returns 0/-1. */
int fg_utterance_push(fg_utterance *u, const char *symbol, double start, double end, int word);

/* Make the phonemes cover [0, T]: check sorted and non-overlapping (errors
 * name `where` and the 1-based entry), fill gaps and the ends with pauses,
 * merge neighbouring pauses.  Tolerance for float noise: 0.5 ms. */
int fg_utterance_finish(fg_utterance *u, double T, const char *where, char *err, size_t errlen);

/* The default viseme model (fg_viseme_model_default) as the build computed
 * it: the same numbers, without the database and PCA at run time.  Free
 * with fg_viseme_model_free.  Returns 0, or -1 (out of memory). */
int fg_viseme_model_prebuilt(fg_viseme_model *m, char *err, size_t errlen);

/* Deep copy (phonemes, symbols, samples).  Returns 0/-1 (dst left empty). */
int fg_utterance_copy(const fg_utterance *src, fg_utterance *dst);

void fg_utterance_free(fg_utterance *u);

#endif
