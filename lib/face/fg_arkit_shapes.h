/* fg_arkit_shapes — the ARKit 52 blendshapes as displacements of the
 * capture markers (capture mm, +x the subject's left, +y up, +z out), for
 * the default head.
 *
 * Each shape is built like the action units the expression simulation
 * models: smooth Gaussian displacement fields around anatomical centres,
 * restricted to the marker groups the muscle moves (browDown = AU4,
 * browInnerUp = AU1, browOuterUp = AU2, eyeWide = AU5, eyeSquint = AU7,
 * cheekSquint = AU6, noseSneer = AU9, mouthSmile = AU12, mouthFrown =
 * AU15, mouthLowerDown = AU16, mouthStretch = AU20, mouthUpperUp = AU10,
 * mouthPress = AU24, mouthShrugLower = AU17, mouthPucker = AU18,
 * mouthFunnel = AU22, mouthRoll = AU28, cheekPuff = AU34), and the jaw
 * shapes as rigid motions of the jaw about its hinge (jawOpen = AU26/27 at
 * full opening) that the lips and corners follow partly.  Weight 1 is the
 * shape's full extent, as in ARKit.  A "Left" shape moves the subject's
 * left side (x > 0) and the midline.  Gaze (eyeLook*) moves the eyeballs,
 * which carry no markers: here only the lids follow the gaze a little.
 * tongueOut moves no marker (a zero shape). */
#ifndef FG_ARKIT_SHAPES_H
#define FG_ARKIT_SHAPES_H
#include <stddef.h>
#include <stdint.h>

#include "fg_arkit.h"

/* shapes: FG_ARKIT_COUNT × count × 3 floats, in fg_arkit_names order, for
 * markers at pos (count × 3) with their groups (fg_marker_group); lost
 * markers get zero. */
void fg_arkit_marker_shapes(const float *pos, const uint8_t *groups, const uint8_t *lost, size_t count, float *shapes);

#endif
