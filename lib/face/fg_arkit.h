/* fg_arkit — the ARKit 52 blendshape names, in the order of the Live Link
 * Face CSV (ARKit's ARFaceAnchor order as Unreal's EARFaceBlendShape keeps
 * it), and matching of a rig's own target names onto them. */
#ifndef FG_ARKIT_H
#define FG_ARKIT_H
#include <stddef.h>

#define FG_ARKIT_COUNT 52
/* Canonical names, lower camel case ("eyeBlinkLeft"). */
extern const char *const fg_arkit_names[FG_ARKIT_COUNT];

/* The ARKit index a rig target name means, or -1.  Spellings accepted:
 * "eyeBlinkLeft", "EyeBlinkLeft", "eyeBlink_L", "eyeblink.l", with an
 * optional prefix ending in '.' or ':' ("blendShape1.jawOpen").  A half of
 * an unsided ARKit shape ("browInnerUp_L", "cheekPuff_R") returns that
 * shape's index and sets *half (1); otherwise *half is 0. */
int fg_arkit_index(const char *name, int *half);

/* ARKit weights[F × 52] from rig weights[F × J] named `names`: each ARKit
 * shape is its matching target's weight, or the mean of its halves; 0 when
 * the rig has none.  present[52] (may be NULL) gets 1 where a target was
 * found. */
void fg_arkit_from_rig(const float *rig, size_t frames, size_t J, const char *const *names, float *arkit,
                       unsigned char *present);

#endif
