#define _POSIX_C_SOURCE 200809L /* strdup */
#include "fg_vocab.h"

#include <facegraph/plugin.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The vocabulary: common words chosen to cover English phonemes (θ ð ʃ ʒ
 * tʃ dʒ ŋ, rounded and spread vowels, diphthongs). */
static const char *const det[] = {"the", "a",   "my",  "your", "this", "that", "every",
                                  "our", "her", "his", "one",  "each", NULL};
static const char *const adj[] = {
    "old",     "young",   "quiet",  "bright",  "heavy",  "yellow", "tired",   "cheerful", "huge",   "tiny",  "smooth",
    "rough",   "strange", "gentle", "thick",   "thin",   "wet",    "dusty",   "golden",   "frozen", "noisy", "shy",
    "brave",   "lazy",    "royal",  "careful", "vivid",  "usual",  "ancient", "wooden",   "purple", "jolly", "clever",
    "genuine", "awkward", "foggy",  "zealous", "bitter", "choosy", "weary",   NULL};
static const char *const noun[] = {
    "sailor",   "teacher", "garden",   "window",     "mountain", "kitchen", "village", "judge",  "thumb",
    "treasure", "measure", "vision",   "engine",     "orange",   "boy",     "cow",     "house",  "mouth",
    "shoe",     "chair",   "voice",    "church",     "bridge",   "river",   "fish",    "wolf",   "bottle",
    "feather",  "leather", "father",   "mother",     "brother",  "doctor",  "farmer",  "singer", "butcher",
    "picture",  "puzzle",  "pleasure", "journey",    "island",   "ocean",   "pillow",  "hammer", "zebra",
    "yacht",    "kettle",  "oyster",   "beige coat", "queen",    "lawyer",  "nephew",  NULL};
static const char *const verb_t[] = {"found",  "watched", "pushed",   "carried",  "painted", "washed",  "fixed",
                                     "judged", "thanked", "moved",    "saw",      "caught",  "bought",  "brought",
                                     "showed", "joined",  "borrowed", "measured", "visited", "changed", "gave away",
                                     "threw",  "pulled",  "chose",    "admired",  "enjoyed", NULL};
static const char *const verb_i[] = {"waited",    "smiled", "laughed", "arrived",  "vanished", "shouted",
                                     "whispered", "sang",   "slept",   "worked",   "jumped",   "stayed",
                                     "travelled", "argued", "hurried", "wandered", NULL};
static const char *const prep[] = {"near",   "behind", "under",  "beside", "through", "with", "without",
                                   "toward", "above",  "beyond", "into",   "around",  NULL};
static const char *const adv[] = {"slowly",   "quickly", "today",  "outside", "again",  "often", "yesterday",
                                  "together", "happily", "enough", "always",  "anyway", NULL};

static size_t count_of(const char *const *w) {
    size_t n = 0;
    while (w[n]) n++;
    return n;
}

static const char *pick(fg_rng *r, const char *const *w) { return w[fg_rng_below(r, count_of(w))]; }

void fg_vocab_sentence(uint64_t seed, size_t index, char *buf, size_t len) {
    fg_rng r;
    fg_rng_seed(&r, seed * 0x9E3779B97F4A7C15ull + index * 0xD1B54A32D192ED03ull + 1);
    const char *d1 = pick(&r, det), *a1 = pick(&r, adj), *n1 = pick(&r, noun), *vt = pick(&r, verb_t);
    const char *d2 = pick(&r, det), *a2 = pick(&r, adj), *n2 = pick(&r, noun), *vi = pick(&r, verb_i);
    const char *p = pick(&r, prep), *d3 = pick(&r, det), *n3 = pick(&r, noun), *av = pick(&r, adv);
    switch (fg_rng_below(&r, 5)) {
    case 0: snprintf(buf, len, "%s %s %s %s %s %s %s %s %s.", d1, a1, n1, vt, d2, n2, p, d3, n3); break;
    case 1: snprintf(buf, len, "%s %s %s %s %s %s %s.", d1, n1, vi, av, p, d2, n2); break;
    case 2: snprintf(buf, len, "%s %s %s %s %s %s %s.", d1, a1, n1, vt, d2, a2, n2); break;
    case 3: snprintf(buf, len, "%s %s and %s %s %s %s.", d1, n1, d2, n2, vi, av); break;
    default:
        snprintf(buf, len, "%s %s %s %s %s %s %s %s.", av, d1, n1, vt, d2, a2, n2, av[0] == 'a' ? "twice" : "again");
        break;
    }
    if (buf[0] >= 'a' && buf[0] <= 'z') buf[0] = (char)(buf[0] - 'a' + 'A');
}

size_t fg_vocab_words(const char **out, size_t cap) {
    static const char *const extra[] = {"and", "twice", "again", NULL};
    const char *const *lists[] = {det, adj, noun, verb_t, verb_i, prep, adv, extra};
    size_t n = 0;
    for (size_t l = 0; l < sizeof lists / sizeof lists[0]; l++)
        for (const char *const *w = lists[l]; *w; w++) {
            size_t k = 0;
            while (k < n && strcmp(out[k], *w) != 0) k++;
            if (k < n) continue;
            if (n == cap) return cap + 1; /* too small */
            out[n++] = *w;
        }
    return n;
}

void fg_vocab_free(char **s, size_t n) {
    if (!s) return;
    for (size_t i = 0; i < n; i++) free(s[i]);
    free(s);
}

/* Unit table: phoneme symbols and diphones as strings, with counts. */
enum { SLOTS = 1 << 15 };
typedef struct unit_tab {
    char (*key)[52];
    size_t *count;
    size_t n, cap;
    size_t slot[SLOTS]; /* open addressing: unit index + 1, 0 = empty */
} unit_tab;

static size_t unit_id(unit_tab *t, const char *k) {
    uint64_t h = 1469598103934665603ull;
    for (const char *c = k; *c; c++) h = (h ^ (unsigned char)*c) * 1099511628211ull;
    size_t s = (size_t)(h & (SLOTS - 1));
    while (t->slot[s]) {
        if (strcmp(t->key[t->slot[s] - 1], k) == 0) return t->slot[s] - 1;
        s = (s + 1) & (SLOTS - 1);
    }
    if (t->n >= SLOTS / 2) return (size_t)-1;
    t->slot[s] = t->n + 1;
    if (t->n == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 256;
        void *a = realloc(t->key, cap * sizeof *t->key), *b = realloc(t->count, cap * sizeof *t->count);
        if (a) t->key = a;
        if (b) t->count = b;
        if (!a || !b) return (size_t)-1;
        t->cap = cap;
    }
    snprintf(t->key[t->n], sizeof t->key[t->n], "%s", k);
    t->count[t->n] = 0;
    return t->n++;
}

typedef struct word_ph {
    char word[32];
    char (*syms)[24];
    size_t n;
} word_ph;

int fg_vocab_select(size_t n, uint64_t seed, fg_vocab_phonemize_fn ph, void *ctx, char ***out, size_t coverage[2],
                    char *err, size_t err_len) {
    size_t pool = 4 * n + 100;
    char(*cand)[160] = calloc(pool, sizeof *cand);
    size_t **units = calloc(pool, sizeof *units), *nunits = calloc(pool, sizeof *nunits);
    size_t *nph = calloc(pool, sizeof *nph);
    unsigned char *used = calloc(pool, 1);
    word_ph *words = NULL;
    size_t nwords = 0, wcap = 0;
    unit_tab *tabp = calloc(1, sizeof *tabp);
    char **sel = calloc(n + 1, sizeof *sel);
    int rc = FG_ENOMEM;
    *out = NULL;
    if (!cand || !units || !nunits || !nph || !used || !sel || !tabp) goto done;
    unit_tab *const tab = tabp;
    for (size_t c = 0; c < pool; c++) {
        fg_vocab_sentence(seed, c, cand[c], sizeof cand[c]);
        /* Phoneme sequence of the sentence: its words' phonemes in order. */
        char prev[24] = "";
        size_t cap = 0;
        char tmp[160];
        snprintf(tmp, sizeof tmp, "%s", cand[c]);
        for (char *w = tmp; *w;) {
            while (*w == ' ') w++;
            char *e = w;
            while (*e && *e != ' ' && *e != '.') e++;
            if (e == w) {
                if (*e) {
                    w = e + 1;
                    continue;
                }
                break;
            }
            char save = *e;
            *e = 0;
            char lower[32];
            snprintf(lower, sizeof lower, "%.31s", w);
            for (char *q = lower; *q; q++)
                if (*q >= 'A' && *q <= 'Z') *q = (char)(*q - 'A' + 'a');
            size_t wi = 0;
            while (wi < nwords && strcmp(words[wi].word, lower) != 0) wi++;
            if (wi == nwords) {
                if (nwords == wcap) {
                    wcap = wcap ? 2 * wcap : 128;
                    word_ph *g = realloc(words, wcap * sizeof *g);
                    if (!g) goto done;
                    words = g;
                }
                memset(&words[nwords], 0, sizeof words[nwords]);
                snprintf(words[nwords].word, sizeof words[nwords].word, "%s", lower);
                rc = ph(ctx, lower, &words[nwords].syms, &words[nwords].n, err, err_len);
                nwords++;
                if (rc) goto done;
                rc = FG_ENOMEM;
            }
            for (size_t k = 0; k < words[wi].n; k++) {
                const char *s = words[wi].syms[k];
                char di[52];
                size_t ids[2];
                int m = 0;
                ids[m++] = unit_id(tab, s);
                if (prev[0]) {
                    snprintf(di, sizeof di, "%s+%s", prev, s);
                    ids[m++] = unit_id(tab, di);
                }
                for (int q = 0; q < m; q++) {
                    if (ids[q] == (size_t)-1) goto done;
                    if (nunits[c] == cap) {
                        cap = cap ? 2 * cap : 64;
                        size_t *g = realloc(units[c], cap * sizeof *g);
                        if (!g) goto done;
                        units[c] = g;
                    }
                    units[c][nunits[c]++] = ids[q];
                }
                snprintf(prev, sizeof prev, "%s", s);
                nph[c]++;
            }
            *e = save;
            w = *e ? e + 1 : e;
        }
    }
    /* Greedy: gain = sum over units of 1/(1 + times already covered),
     * per phoneme, so rare phonemes and diphones pull sentences in. */
    for (size_t k = 0; k < n; k++) {
        double best = -1;
        size_t bi = 0;
        for (size_t c = 0; c < pool; c++) {
            if (used[c] || nph[c] == 0) continue;
            double g = 0;
            for (size_t u = 0; u < nunits[c]; u++) g += 1.0 / (1.0 + (double)tab->count[units[c][u]]);
            g /= (double)nph[c];
            if (g > best) {
                best = g;
                bi = c;
            }
        }
        if (best < 0) {
            fg_eerr_set(err, err_len, "sentence pool exhausted after %zu sentences", k);
            rc = FG_EINTERNAL;
            goto done;
        }
        used[bi] = 1;
        for (size_t u = 0; u < nunits[bi]; u++) tab->count[units[bi][u]]++;
        if (!(sel[k] = strdup(cand[bi]))) goto done;
    }
    coverage[0] = coverage[1] = 0;
    for (size_t u = 0; u < tab->n; u++)
        if (tab->count[u]) coverage[strchr(tab->key[u], '+') ? 1 : 0]++;
    *out = sel;
    sel = NULL;
    rc = FG_OK;
done:
    fg_vocab_free(sel, n);
    for (size_t c = 0; units && c < pool; c++) free(units[c]);
    for (size_t w = 0; w < nwords; w++) free(words[w].syms);
    free(words);
    free(cand);
    free(units);
    free(nunits);
    free(nph);
    free(used);
    if (tabp) {
        free(tabp->key);
        free(tabp->count);
    }
    free(tabp);
    return rc;
}
