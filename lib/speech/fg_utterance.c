/* fg_utterance — the phoneme list shared by every speech source. */
#include "fg_speech.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TOL 5e-4 /* 0.5 ms: float noise in alignment files */

static char *dupstr(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

int fg_utterance_push(fg_utterance *u, const char *symbol, double start, double end, int word) {
    /* Grow by doubling; capacity is implicit in powers of two. */
    size_t n = u->count, cap = 16;
    while (cap < n) cap *= 2;
    if (n == 0 || n == cap) {
        size_t ncap = n == 0 ? 16 : cap * 2;
        fg_phoneme *p = realloc(u->phonemes, ncap * sizeof *p);
        if (!p) return -1;
        u->phonemes = p;
    }
    char *sym = dupstr(symbol ? symbol : "");
    if (!sym) return -1;
    fg_ipa_info info;
    fg_ipa_classify(sym, &info);
    fg_phoneme *ph = &u->phonemes[n];
    ph->symbol = sym;
    ph->start = start;
    ph->end = end;
    ph->cls = info.cls;
    ph->word = info.cls == FG_PH_PAUSE ? -1 : word;
    u->count = n + 1;
    return 0;
}

int fg_utterance_copy(const fg_utterance *src, fg_utterance *dst) {
    memset(dst, 0, sizeof *dst);
    memcpy(dst->language, src->language, sizeof dst->language);
    dst->duration = src->duration;
    dst->sample_rate = src->sample_rate;
    dst->sample_count = src->sample_count;
    dst->samples = malloc((src->sample_count ? src->sample_count : 1) * sizeof *dst->samples);
    dst->phonemes = malloc((src->count ? src->count : 1) * sizeof *dst->phonemes);
    if (!dst->samples || !dst->phonemes) goto nomem;
    if (src->sample_count) memcpy(dst->samples, src->samples, src->sample_count * sizeof *dst->samples);
    for (size_t i = 0; i < src->count; i++) {
        dst->phonemes[i] = src->phonemes[i];
        if (!(dst->phonemes[i].symbol = dupstr(src->phonemes[i].symbol))) goto nomem;
        dst->count = i + 1;
    }
    return 0;
nomem:
    fg_utterance_free(dst);
    return -1;
}

void fg_utterance_free(fg_utterance *u) {
    if (!u) return;
    for (size_t i = 0; i < u->count; i++) free((char *)u->phonemes[i].symbol);
    free(u->phonemes);
    if (!u->samples_borrowed) free(u->samples);
    memset(u, 0, sizeof *u);
}

int fg_utterance_finish(fg_utterance *u, double T, const char *where, char *err, size_t errlen) {
    fg_utterance out;
    memset(&out, 0, sizeof out);
    double t = 0;
    if (!(T >= 0) || !isfinite(T)) {
        snprintf(err, errlen, "%s: speech duration %g is not a valid length", where, T);
        return FG_EINVAL;
    }
    for (size_t i = 0; i < u->count; i++) {
        const fg_phoneme *p = &u->phonemes[i];
        if (!isfinite(p->start) || !isfinite(p->end) || p->start < -TOL) {
            snprintf(err, errlen, "%s: phoneme %zu (\"%s\"): times %g..%g are not valid", where, i + 1, p->symbol,
                     p->start, p->end);
            goto fail;
        }
        if (p->end < p->start - TOL) {
            snprintf(err, errlen, "%s: phoneme %zu (\"%s\") ends at %.4f s before it starts at %.4f s", where, i + 1,
                     p->symbol, p->end, p->start);
            goto fail;
        }
        if (p->start < t - TOL) {
            snprintf(err, errlen,
                     "%s: phoneme %zu (\"%s\") starts at %.4f s, before the previous one ends at %.4f s "
                     "(phonemes overlap or are not sorted)",
                     where, i + 1, p->symbol, p->start, t);
            goto fail;
        }
        if (p->end > T + TOL) {
            snprintf(err, errlen, "%s: phoneme %zu (\"%s\") ends at %.4f s, after the speech ends at %.4f s", where,
                     i + 1, p->symbol, p->end, T);
            goto fail;
        }
        double s = p->start < t + TOL ? t : p->start; /* snap float noise */
        if (s > t && fg_utterance_push(&out, "", t, s, -1) != 0) goto nomem;
        double e = p->end < s ? s : p->end;
        if (e > T) e = T;
        if (fg_utterance_push(&out, p->symbol, s, e, p->word) != 0) goto nomem;
        out.phonemes[out.count - 1].cls = p->cls; /* the source may know better */
        if (p->cls == FG_PH_PAUSE) out.phonemes[out.count - 1].word = -1;
        t = e;
    }
    if (T > t + TOL || out.count == 0) {
        if (fg_utterance_push(&out, "", t, T, -1) != 0) goto nomem;
    } else if (out.count) {
        out.phonemes[out.count - 1].end = T;
    }
    /* Merge neighbouring pauses; drop zero-length pauses between others. */
    size_t w = 0;
    for (size_t i = 0; i < out.count; i++) {
        fg_phoneme *p = &out.phonemes[i];
        int pause = p->cls == FG_PH_PAUSE;
        if (pause && w > 0 && out.phonemes[w - 1].cls == FG_PH_PAUSE) {
            out.phonemes[w - 1].end = p->end;
            free((char *)p->symbol);
            continue;
        }
        if (pause && p->end <= p->start && out.count > 1) {
            /* keep time continuity: the neighbour already ends here */
            free((char *)p->symbol);
            continue;
        }
        out.phonemes[w++] = *p;
    }
    out.count = w;
    if (out.count == 0 && fg_utterance_push(&out, "", 0, T, -1) != 0) goto nomem;
    /* Swap the phonemes in; keep u's audio. */
    for (size_t i = 0; i < u->count; i++) free((char *)u->phonemes[i].symbol);
    free(u->phonemes);
    u->phonemes = out.phonemes;
    u->count = out.count;
    u->duration = T;
    return 0;
nomem:
    snprintf(err, errlen, "%s: out of memory", where);
    fg_utterance_free(&out);
    return FG_ENOMEM;
fail:
    fg_utterance_free(&out);
    return FG_EINVAL;
}
