/* fg_cues — mouth cues and per-frame CSV from phonemes and tracks.
 *
 * Mouth cues use Rhubarb Lip Sync's nine shapes (A–H, X) and its two file
 * formats, so tools that read Rhubarb's output (and our own recorded-speech
 * importer) read ours:
 *   TSV:  one line per cue, "<start>\t<shape>", times in seconds with two
 *         decimals; the mouth ends at rest: a last "<end>\tX" line unless the
 *         last cue already is X.
 *   JSON: {"metadata": {"soundFile": ..., "duration": T},
 *          "mouthCues": [{"start": s, "end": e, "value": "A"}, ...]}
 * Shapes: A closed (p b m), B slightly open, teeth together (most
 * consonants, i ɪ), C open (ɛ æ ə ʌ), D wide open (ɑ a), E slightly rounded
 * (ɔ o ɜ ɚ), F puckered (u ʊ w), G teeth on lower lip (f v), H tongue up
 * (l), X idle (pauses). */
#ifndef FG_CUES_H
#define FG_CUES_H
#include <facegraph/plugin.h>
#include <stdio.h>

typedef struct fg_cue {
    double start, end; /* seconds */
    char shape;        /* 'A'..'H' or 'X' */
} fg_cue;

/* The Rhubarb shape(s) for one phoneme: returns 1 or 2 (diphthongs) shapes
 * in out[], or 0 for /h/ (its shape follows its neighbours). */
int fg_cues_phoneme_shapes(const char *ipa, int cls, char out[2]);

/* Cues covering [0, duration]: phoneme shapes (diphthongs split at their
 * midpoint, /h/ takes the next phoneme's shape), times rounded to a
 * multiple of `quantum` seconds (0.01 for Rhubarb's files; 0: exact), equal
 * neighbours merged, empty cues dropped.  *out is malloc'd (free it).
 * Returns 0, or -1 (no phonemes, or out of memory) with err set. */
int fg_cues_build(const fg_phonemes *ph, double quantum, fg_cue **out, size_t *count, char *err, size_t errlen);

/* The shape of the cue list at time t (X outside). */
char fg_cues_shape_at(const fg_cue *cues, size_t n, double t);

int fg_cues_write_tsv(FILE *f, const fg_cue *cues, size_t n);
int fg_cues_write_json(FILE *f, const fg_cue *cues, size_t n, double duration, const char *sound_file);

/* A labelled track column group for the CSV: values sampled by time. */
typedef struct fg_cues_column {
    const fg_track *track; /* F×C; only channel 0 is used for intensities */
    const char *region;    /* e.g. "upper" */
    const char *emotion;   /* e.g. "angry", or NULL */
} fg_cues_column;

/* Per-frame CSV: frame,time,phoneme,mouth,<alpha channels>,<region>.emotion,
 * <region>.intensity...  Frames come from `alpha` when given (its fps and
 * frame count), else from fps × duration.  Returns 0 or -1 on a write error. */
int fg_cues_write_csv(FILE *f, const fg_phonemes *ph, const fg_cue *cues, size_t n, const fg_track *alpha, double fps,
                      const fg_cues_column *cols, size_t ncols);

#endif
