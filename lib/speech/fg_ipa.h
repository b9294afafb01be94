/* fg_ipa — IPA phoneme symbols → phoneme class (paper §IV) and visemes.
 *
 * Works on the symbol's base letters, so any language espeak-ng speaks (or
 * any IPA-labelled alignment) is classified the same way: diacritics,
 * length and stress marks and espeak-ng's U+200D joiners are ignored.
 *   - no letters at all ("")                 → pause (viseme sil)
 *   - only h / ɦ                             → /h/  (no viseme)
 *   - one distinct viseme, a vowel letter    → vowel
 *   - one distinct viseme, no vowel letter   → consonant (tʃ, ts: the last
 *     letter decides — the release is what shows)
 *   - several letters with at least one vowel and different first/last
 *     visemes (aɪ, oʊ, ɑːɹ, ju)              → diphthong (first, last)
 *   - no known letter                        → unknown: consonant with the
 *     DD viseme (a small, neutral opening); the caller warns. */
#ifndef FG_IPA_H
#define FG_IPA_H
#include <stddef.h>

/* The viseme set (15, close to the common MPEG-4 / Oculus set). */
typedef enum fg_viseme {
    FG_VIS_SIL = 0, /* neutral closed mouth (pause)                    */
    FG_VIS_PP,      /* p b m: lips pressed                             */
    FG_VIS_FF,      /* f v: lower lip tucked under the upper teeth     */
    FG_VIS_TH,      /* θ ð: tongue between the teeth, lips apart       */
    FG_VIS_DD,      /* t d ɾ: small opening                            */
    FG_VIS_KK,      /* k g ŋ x: small opening, lips relaxed            */
    FG_VIS_CH,      /* ʃ ʒ tʃ dʒ: lips forward, teeth close            */
    FG_VIS_SS,      /* s z: teeth close, lips spread                   */
    FG_VIS_NN,      /* n l: small opening                              */
    FG_VIS_RR,      /* ɹ r ɚ: slight rounding                          */
    FG_VIS_AA,      /* a ɑ æ ʌ: jaw open                               */
    FG_VIS_E,       /* e ɛ ə: mid open, spread                         */
    FG_VIS_I,       /* i ɪ j: spread, nearly closed                    */
    FG_VIS_O,       /* o ɔ ø: rounded, mid open                        */
    FG_VIS_U,       /* u ʊ y w: rounded and protruded, nearly closed   */
    FG_VIS_COUNT
} fg_viseme;

typedef struct fg_ipa_info {
    int cls;       /* fg_phoneme_class                                 */
    int viseme[2]; /* [0] for vowel/consonant, both for a diphthong,
                       FG_VIS_SIL for pauses, -1 where unused (/h/)     */
    int known;     /* 0: no letter was recognised (mapped to DD)       */
} fg_ipa_info;

/* Classify one phoneme symbol (UTF-8).  Never fails; see `known`. */
void fg_ipa_classify(const char *symbol, fg_ipa_info *out);

/* Copy `in` to `out` (cap bytes, NUL-terminated) without the U+200D/U+200C
 * joiners espeak-ng puts into its IPA names.  Returns the length. */
size_t fg_ipa_clean(const char *in, char *out, size_t cap);

/* ARPAbet label (CMUdict/MFA "AH0", Flite "ah") → IPA, or NULL if `label`
 * is not ARPAbet.  With any_case 0 only upper-case labels are taken as
 * ARPAbet (so IPA "y", "b" in a TextGrid stay IPA); stress digits are
 * dropped, except that unstressed AH0/ER0 become ə/ɚ. */
const char *fg_ipa_from_arpabet(const char *label, int any_case);

/* "sil", "PP", ... "U". */
const char *fg_viseme_name(int viseme);

#endif
