/* fg_ipa — IPA symbol classification (see fg_ipa.h). */
#include "fg_ipa.h"

#include <facegraph/plugin.h>
#include <ctype.h>
#include <string.h>

/* A base letter: code point, viseme, vowel flag. */
typedef struct letter {
    unsigned cp;
    signed char vis;
    char vowel;
} letter;

#define V(cp, vis) \
    { cp, vis, 1 }
#define C(cp, vis) \
    { cp, vis, 0 }
#define H_ -2 /* marks /h/ letters */

static const letter letters[] = {
    /* open vowels */
    V('a', FG_VIS_AA),
    V(0x251, FG_VIS_AA) /* ɑ */,
    V(0x252, FG_VIS_AA) /* ɒ */,
    V(0xE6, FG_VIS_AA) /* æ */,
    V(0x250, FG_VIS_AA) /* ɐ */,
    V(0x276, FG_VIS_AA) /* ɶ */,
    V(0x28C, FG_VIS_AA) /* ʌ */,
    V(0xE4, FG_VIS_AA) /* ä */,
    /* mid, unrounded */
    V('e', FG_VIS_E),
    V(0x25B, FG_VIS_E) /* ɛ */,
    V(0x259, FG_VIS_E) /* ə */,
    V(0x25C, FG_VIS_E) /* ɜ */,
    V(0x258, FG_VIS_E) /* ɘ */,
    V(0x264, FG_VIS_E) /* ɤ */,
    V(0x25E, FG_VIS_O) /* ɞ */,
    V(0x1D4A, FG_VIS_E) /* ᵊ */,
    V(0xE9, FG_VIS_E) /* é */,
    /* close, unrounded */
    V('i', FG_VIS_I),
    V(0x26A, FG_VIS_I) /* ɪ */,
    V(0x268, FG_VIS_I) /* ɨ */,
    V(0x26F, FG_VIS_I) /* ɯ */,
    V(0x1D7B, FG_VIS_I) /* ᵻ */,
    /* rounded mid */
    V('o', FG_VIS_O),
    V(0x254, FG_VIS_O) /* ɔ */,
    V(0xF8, FG_VIS_O) /* ø */,
    V(0x153, FG_VIS_O) /* œ */,
    V(0x275, FG_VIS_O) /* ɵ */,
    V(0xF6, FG_VIS_O) /* ö */,
    /* rounded close */
    V('u', FG_VIS_U),
    V(0x28A, FG_VIS_U) /* ʊ */,
    V(0x289, FG_VIS_U) /* ʉ */,
    V('y', FG_VIS_U),
    V(0x28F, FG_VIS_U) /* ʏ */,
    V(0x1D7F, FG_VIS_U) /* ᵿ */,
    V(0xFC, FG_VIS_U) /* ü */,
    /* r-coloured vowels */
    V(0x25A, FG_VIS_RR) /* ɚ */,
    V(0x25D, FG_VIS_RR) /* ɝ */,
    /* bilabial */
    C('p', FG_VIS_PP),
    C('b', FG_VIS_PP),
    C('m', FG_VIS_PP),
    C(0x253, FG_VIS_PP) /* ɓ */,
    C(0x299, FG_VIS_PP) /* ʙ */,
    /* labiodental */
    C('f', FG_VIS_FF),
    C('v', FG_VIS_FF),
    C(0x271, FG_VIS_FF) /* ɱ */,
    C(0x28B, FG_VIS_FF) /* ʋ */,
    C(0x278, FG_VIS_FF) /* ɸ */,
    C(0x3B2, FG_VIS_FF) /* β */,
    /* dental */
    C(0x3B8, FG_VIS_TH) /* θ */,
    C(0xF0, FG_VIS_TH) /* ð */,
    /* alveolar stops and taps */
    C('t', FG_VIS_DD),
    C('d', FG_VIS_DD),
    C(0x257, FG_VIS_DD) /* ɗ */,
    C(0x288, FG_VIS_DD) /* ʈ */,
    C(0x256, FG_VIS_DD) /* ɖ */,
    C(0x27E, FG_VIS_DD) /* ɾ */,
    C(0x27D, FG_VIS_DD) /* ɽ */,
    /* nasals and laterals */
    C('n', FG_VIS_NN),
    C(0x272, FG_VIS_NN) /* ɲ */,
    C(0x273, FG_VIS_NN) /* ɳ */,
    C('l', FG_VIS_NN),
    C(0x26B, FG_VIS_NN) /* ɫ */,
    C(0x26D, FG_VIS_NN) /* ɭ */,
    C(0x28E, FG_VIS_NN) /* ʎ */,
    C(0x29F, FG_VIS_NN) /* ʟ */,
    C(0x26C, FG_VIS_NN) /* ɬ */,
    C(0x26E, FG_VIS_NN) /* ɮ */,
    C(0x27A, FG_VIS_NN) /* ɺ */,
    /* velar, palatal, uvular, pharyngeal, glottal stop */
    C('k', FG_VIS_KK),
    C('g', FG_VIS_KK),
    C(0x261, FG_VIS_KK) /* ɡ */,
    C(0x14B, FG_VIS_KK) /* ŋ */,
    C('q', FG_VIS_KK),
    C(0x262, FG_VIS_KK) /* ɢ */,
    C('x', FG_VIS_KK),
    C(0x263, FG_VIS_KK) /* ɣ */,
    C(0x3C7, FG_VIS_KK) /* χ */,
    C(0x281, FG_VIS_KK) /* ʁ */,
    C(0x280, FG_VIS_KK) /* ʀ */,
    C('c', FG_VIS_KK),
    C(0x25F, FG_VIS_KK) /* ɟ */,
    C(0xE7, FG_VIS_KK) /* ç */,
    C(0x29D, FG_VIS_KK) /* ʝ */,
    C(0x127, FG_VIS_KK) /* ħ */,
    C(0x295, FG_VIS_KK) /* ʕ */,
    C(0x294, FG_VIS_KK) /* ʔ */,
    C(0x270, FG_VIS_KK) /* ɰ */,
    C(0x260, FG_VIS_KK) /* ɠ */,
    /* postalveolar and retroflex fricatives */
    C(0x283, FG_VIS_CH) /* ʃ */,
    C(0x292, FG_VIS_CH) /* ʒ */,
    C(0x255, FG_VIS_CH) /* ɕ */,
    C(0x291, FG_VIS_CH) /* ʑ */,
    C(0x282, FG_VIS_CH) /* ʂ */,
    C(0x290, FG_VIS_CH) /* ʐ */,
    C(0x267, FG_VIS_CH) /* ɧ */,
    C('s', FG_VIS_SS),
    C('z', FG_VIS_SS),
    /* rhotics */
    C('r', FG_VIS_RR),
    C(0x279, FG_VIS_RR) /* ɹ */,
    C(0x27B, FG_VIS_RR) /* ɻ */,
    /* glides */
    C('j', FG_VIS_I),
    C('w', FG_VIS_U),
    C(0x265, FG_VIS_U) /* ɥ */,
    C(0x28D, FG_VIS_U) /* ʍ */,
    /* /h/ */
    C('h', H_),
    C(0x266, H_) /* ɦ */,
};

/* Decode one UTF-8 code point; advances *s.  Invalid bytes give 0xFFFD. */
static unsigned utf8_next(const unsigned char **s) {
    const unsigned char *p = *s;
    unsigned cp;
    int extra;
    if (p[0] < 0x80) {
        cp = p[0];
        extra = 0;
    } else if ((p[0] & 0xE0) == 0xC0) {
        cp = p[0] & 0x1F;
        extra = 1;
    } else if ((p[0] & 0xF0) == 0xE0) {
        cp = p[0] & 0x0F;
        extra = 2;
    } else if ((p[0] & 0xF8) == 0xF0) {
        cp = p[0] & 0x07;
        extra = 3;
    } else {
        *s = p + 1;
        return 0xFFFD;
    }
    for (int i = 1; i <= extra; i++) {
        if ((p[i] & 0xC0) != 0x80) {
            *s = p + i;
            return 0xFFFD;
        }
        cp = (cp << 6) | (p[i] & 0x3F);
    }
    *s = p + 1 + extra;
    return cp;
}

static const letter *find_letter(unsigned cp) {
    for (size_t i = 0; i < sizeof letters / sizeof letters[0]; i++)
        if (letters[i].cp == cp) return &letters[i];
    return NULL;
}

/* Marks that never change the viseme: combining diacritics, spacing
 * modifiers (ː ˈ ˌ ʰ ʲ ʷ …), tie bars, joiners, ASCII punctuation/digits. */
static int is_mark(unsigned cp) {
    return (cp >= 0x300 && cp <= 0x36F) || (cp >= 0x2B0 && cp <= 0x2FF) || cp == 0x200D || cp == 0x200C ||
           cp == 0x203F || cp == 0x361 || cp == 0x1DC4 || (cp < 0x80 && !isalpha((int)cp));
}

void fg_ipa_classify(const char *symbol, fg_ipa_info *out) {
    const unsigned char *s = (const unsigned char *)(symbol ? symbol : "");
    int first = -1, last = -1, any_vowel = 0, letters_seen = 0, h_seen = 0, unknown = 0;
    int first_vowel = 0;
    while (*s) {
        unsigned cp = utf8_next(&s);
        if (is_mark(cp)) continue;
        const letter *l = find_letter(cp);
        if (!l) {
            unknown++;
            continue;
        }
        if (l->vis == H_) {
            h_seen = 1;
            continue;
        }
        if (first < 0) {
            first = l->vis;
            first_vowel = l->vowel;
        }
        last = l->vis;
        any_vowel |= l->vowel;
        letters_seen++;
    }
    out->known = 1;
    out->viseme[0] = out->viseme[1] = -1;
    if (letters_seen == 0) {
        if (h_seen) {
            out->cls = FG_PH_H;
            return;
        }
        if (unknown) {
            out->known = 0;
            out->cls = FG_PH_CONSONANT;
            out->viseme[0] = FG_VIS_DD;
            return;
        }
        out->cls = FG_PH_PAUSE;
        out->viseme[0] = FG_VIS_SIL;
        return;
    }
    if (letters_seen >= 2 && any_vowel && first != last) {
        out->cls = FG_PH_DIPHTHONG;
        out->viseme[0] = first;
        out->viseme[1] = last;
        return;
    }
    /* One viseme: a vowel if it starts with one (ɚ, aː), else a consonant
     * named by its last letter (the release of tʃ, ts shows). */
    out->cls = first_vowel ? FG_PH_VOWEL : FG_PH_CONSONANT;
    out->viseme[0] = first_vowel ? first : last;
}

size_t fg_ipa_clean(const char *in, char *out, size_t cap) {
    size_t n = 0;
    if (cap == 0) return 0;
    const unsigned char *s = (const unsigned char *)(in ? in : "");
    while (*s) {
        const unsigned char *start = s;
        unsigned cp = utf8_next(&s);
        if (cp == 0x200D || cp == 0x200C) continue;
        size_t len = (size_t)(s - start);
        if (n + len + 1 > cap) break;
        memcpy(out + n, start, len);
        n += len;
    }
    out[n] = 0;
    return n;
}

static const struct {
    const char *arpa, *ipa;
} arpabet[] = {
    {"AA", "ɑ"}, {"AE", "æ"}, {"AH", "ʌ"},  {"AO", "ɔ"}, {"AW", "aʊ"}, {"AX", "ə"}, {"AXR", "ɚ"}, {"AY", "aɪ"},
    {"EH", "ɛ"}, {"ER", "ɝ"}, {"EY", "eɪ"}, {"IH", "ɪ"}, {"IX", "ɨ"},  {"IY", "i"}, {"OW", "oʊ"}, {"OY", "ɔɪ"},
    {"UH", "ʊ"}, {"UW", "u"}, {"UX", "ʉ"},  {"B", "b"},  {"CH", "tʃ"}, {"D", "d"},  {"DH", "ð"},  {"DX", "ɾ"},
    {"EL", "l̩"}, {"EM", "m̩"}, {"EN", "n̩"},  {"F", "f"},  {"G", "ɡ"},   {"HH", "h"}, {"H", "h"},   {"JH", "dʒ"},
    {"K", "k"},  {"L", "l"},  {"M", "m"},   {"N", "n"},  {"NG", "ŋ"},  {"NX", "ɾ̃"}, {"P", "p"},   {"Q", "ʔ"},
    {"R", "ɹ"},  {"S", "s"},  {"SH", "ʃ"},  {"T", "t"},  {"TH", "θ"},  {"V", "v"},  {"W", "w"},   {"WH", "ʍ"},
    {"Y", "j"},  {"Z", "z"},  {"ZH", "ʒ"},
};

const char *fg_ipa_from_arpabet(const char *label, int any_case) {
    char up[8];
    size_t n = 0;
    int digit = -1;
    if (!label) return NULL;
    for (const char *p = label; *p; p++) {
        unsigned char c = (unsigned char)*p;
        if (isdigit(c) && p[1] == 0 && n > 0) {
            digit = c - '0';
            break;
        }
        if (!isalpha(c) || c >= 0x80) return NULL;
        if (!any_case && !isupper(c)) return NULL;
        if (n + 1 >= sizeof up) return NULL;
        up[n++] = (char)toupper(c);
    }
    up[n] = 0;
    if (n == 0) return NULL;
    if (digit == 0 && strcmp(up, "AH") == 0) return "ə";
    if (digit == 0 && strcmp(up, "ER") == 0) return "ɚ";
    for (size_t i = 0; i < sizeof arpabet / sizeof arpabet[0]; i++)
        if (strcmp(arpabet[i].arpa, up) == 0) return arpabet[i].ipa;
    return NULL;
}

const char *fg_viseme_name(int v) {
    static const char *const names[FG_VIS_COUNT] = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                                    "nn",  "RR", "aa", "E",  "I",  "O",  "U"};
    return v >= 0 && v < FG_VIS_COUNT ? names[v] : "?";
}
