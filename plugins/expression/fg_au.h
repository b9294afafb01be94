/* fg_au — FACS action units as smooth displacement fields over the capture
 * markers, and the emotion prototypes built from them (paper §II; docs/architecture.md §6).
 *
 * Each AU has a left and a right half (channel 2·au + side, side 0 = the
 * subject's left, x > 0), so an expression can be slightly asymmetric.  A
 * half is a sum of Gaussian-weighted displacements around anatomical
 * centres on the default face (capture mm, +x left, +y up, +z forward),
 * restricted to the marker groups the muscle moves; AU26 is a rotation of
 * the jaw about its hinge, AU23 a contraction toward the mouth centre.
 * Stable markers (forehead, upper nose) move at most 5 % so the
 * processing can align on them, as on a real face. */
#ifndef FG_AU_H
#define FG_AU_H
#include <stddef.h>
#include <stdint.h>

enum { FG_AU_COUNT = 13, FG_AU_CHANNELS = 2 * FG_AU_COUNT };

/* FACS numbers of the AUs, in channel order. */
extern const int fg_au_numbers[FG_AU_COUNT];

/* Fields: FG_AU_CHANNELS × count × 3 floats (mm at intensity 1); lost
 * markers get zero. */
int fg_au_fields(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, float *fields);

/* The prototype of an emotion (fg_emotion_index): weight per AU (0 for the
 * AUs it does not use).  Neutral is all zero. */
void fg_au_prototype(int emotion, float weights[FG_AU_COUNT]);

/* 1 for the markers the processing aligns on: the forehead and the upper
 * (bony) nose, not lost. */
void fg_au_stable_markers(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, uint8_t *stable);

#endif
