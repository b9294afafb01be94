/* fg_lipsync — the lips follow the speech where it matters (after eq. 3).
 *
 * The paper adds the expression to the visual speech.  An expression that
 * opens the jaw (surprised, fear), raises the upper lip (disgusted) or
 * presses the lips (angry) then keeps the lips apart on p, b, m or shut on
 * a vowel.  Two corrections, made of the viseme model's own articulations
 * (fg_viseme_displace) so that they move the face as smoothly as speech:
 * the jaw (1 degree about the hinge: lower lip, chin, corners halfway, the
 * skin over the jaw fading), the upper lip up (1 mm) and the lower lip down
 * (1 mm).
 *
 * Protection.  Around a phoneme that closes the lips (p b m), puts the
 * lower lip on the teeth (f v) or opens the jaw (every vowel), a guard
 * g(t) rises to 1: 1 from the phoneme's first to its third quartile,
 * and across gaps of up to FG_LIPSYNC_BRIDGE_S between such stretches,
 * falling to 0 over FG_LIPSYNC_RAMP_S on either side (smoothstep).  Each expression shape's lip opening — its
 * least-squares fit by the three articulations on the vertical motion of
 * the lip and chin markers it keeps — is taken out in proportion to g:
 * three extra shapes per region (minus each articulation, deformed like
 * the region's shapes) weighted by g(t) times the fitted amounts.  What
 * the fit leaves (a smile's corners, everything above the mouth) keeps the
 * full expression.
 *
 * Contact.  At every frame the inner-lip gaps along the mouth (pairs of
 * upper and lower inner-lip vertices, the midline's first; along the
 * face's vertical axis, rest gap included) are measured on the combined
 * motion.  Over a p b m's middle half, and at the frame nearest its
 * midpoint (the frame a low rate shows it at), the midline gap is closed
 * to touching (min(rest gap, 0)), fading to nothing at the phoneme's ends;
 * then wherever a pair's lower lip is past its upper one the lips are
 * pushed back to touching, the worst pair first (at the midline only
 * while a p b m closes it: there the lips press together along the mouth,
 * and pushing the sides apart would open the midline again).  Each lip moves by the share of the error its own
 * motion made: the upper lip by the upper-lip articulation, the lower by
 * the jaw.  Two extra shapes with per-frame weights; frames where nothing
 * applies get weight 0 and do not move. */
#ifndef FG_LIPSYNC_H
#define FG_LIPSYNC_H
#include <facegraph/plugin.h>

#include "fg_deform.h"

/* Seconds over which the guard rises before and falls after a phoneme's
 * protected middle half; and the longest gap between two such halves that
 * it holds across (a /k/ or /s/ between vowels, a short pause), so that
 * the expression's jaw does not flap open and shut within a phrase. */
#define FG_LIPSYNC_RAMP_S 0.08
#define FG_LIPSYNC_BRIDGE_S 0.25

/* The articulations, each K × 3 in capture mm (marker space). */
enum { FG_LIPSYNC_JAW, FG_LIPSYNC_UPPER_UP, FG_LIPSYNC_LOWER_DOWN, FG_LIPSYNC_BASES };

/* The articulations on the mesh's markers (the capture layout's sites, the
 * mesh's groups and lost flags) into bases (FG_LIPSYNC_BASES × 3K).
 * Returns 0, or -1 if the mesh's markers are not the capture layout or it
 * has no upper and lower lip markers. */
int fg_lipsync_bases(const fg_mesh *m, float *bases);

/* 1 if phoneme `ph` is one the lips must show: p b m, f v, or a vowel. */
int fg_lipsync_protects(const fg_phoneme *ph);

/* The guard g at frames f = 0..frames−1 (t = f / fps) into g. */
void fg_lipsync_guard(const fg_phoneme *ph, size_t n, double fps, size_t frames, float *g);

/* Bilabial closure c at frames 0..frames−1: 1 over a p b m's middle half
 * and at the frame nearest its midpoint, falling smoothly to 0 at the
 * phoneme's start and end; 0 elsewhere. */
void fg_lipsync_closure(const fg_phoneme *ph, size_t n, double fps, size_t frames, float *c);

/* Each of the n shapes' (n × 3K) lip opening: its least-squares fit by
 * the bases on the vertical motion of the lip and chin markers, into coef
 * (n × FG_LIPSYNC_BASES).  With keep (K × channels) and region[j] >= 0 the
 * fit uses only the markers region[j] keeps. */
void fg_lipsync_fit(const fg_mesh *m, const float *bases, const float *shapes, size_t n, const int32_t *region,
                    const float *keep, size_t channels, float *coef);

/* The protection shapes of one region: minus each basis, keeping only the
 * markers the region keeps (region < 0 or no keep: all).  Shape j of that
 * region then contributes −Σ_i coef[j][i]·B_i, so a region needs these
 * FG_LIPSYNC_BASES shapes, weighted g(t)·Σ_j coef[j][i]·w_j(t), whatever
 * its number of shapes.  out: FG_LIPSYNC_BASES × 3K. */
void fg_lipsync_region_bases(const fg_mesh *m, const float *bases, int32_t region, const float *keep, size_t channels,
                             float *out);

/* The face's vertical axis in model space (capture +y through R), unit. */
void fg_lipsync_up(const fg_mesh *m, float up[3]);

typedef struct fg_lipsync_contact_stats {
    size_t crossed, closed; /* frames pushed apart, frames pulled together */
    double deepest;         /* deepest crossing, model units               */
} fg_lipsync_contact_stats;

/* Where contact is measured: pairs of (upper, lower) inner-lip vertices,
 * at most FG_LIPSYNC_PAIRS_MAX.  The first is the midline (feature points
 * upper and lower lip inner); then, with lip sides, one per stretch of the
 * mouth's inner 80 % between the corners: its lowest upper-lip and highest
 * lower-lip vertex within 8 mm of the lip line. */
#define FG_LIPSYNC_PAIRS_MAX 17
size_t fg_lipsync_pairs(const fg_mesh *m, const float up[3], uint32_t *pairs, size_t cap);

/* Contact weights.  shapes (J × 3V) and weights (F × J) are the combined
 * motion; cu opens the lips by moving the upper lip, cl by moving the
 * lower one (each 3V, vertex space); pairs (np × 2) from fg_lipsync_pairs.
 * With closure (F, or NULL) the midline gap above its touching gap
 * min(rest, 0) is lowered by the fraction closure[f] of the difference;
 * then, with resolve_crossing, every pair below its touching gap is
 * raised to it, the worst first (only the midline where closure[f] > 0).  Writes F × 2 weights into cw and returns
 * the number of frames changed. */
size_t fg_lipsync_contact(const fg_mesh *m, const uint32_t *pairs, size_t np, const float *shapes, size_t J,
                          const float *weights, size_t F, const float *cu, const float *cl, const float up[3],
                          const float *closure, int resolve_crossing, float *cw, fg_lipsync_contact_stats *st);

#endif
