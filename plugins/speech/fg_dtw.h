/* fg_dtw — alignment by dynamic time warping (any espeak-ng language):
 * the audio against espeak-ng's synthesis of the transcript, on MFCCs;
 * espeak-ng's phoneme times are carried over the warp. */
#ifndef FG_DTW_H
#define FG_DTW_H
#include "fg_aligner.h"

/* pcm: the audio at 16 kHz.  Pushes the phonemes into u (not finished);
 * sets rep->confidence and the word counts.  0 or a negative FG_E*. */
int fg_dtw_align(fg_utterance *u, const short *pcm, size_t n, const fg_align_opts *o, fg_align_report *rep, char *err,
                 size_t errlen);

#endif
