#include "fg_sampler.h"

#include <facegraph/plugin.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__)
#define PREFETCH(p) __builtin_prefetch(p)
#else
#define PREFETCH(p) ((void)(p))
#endif

enum { FG_SAMPLER_KEY_DIMS = 3, FG_SAMPLER_KEYS_MAX = 2 * FG_SAMPLER_KEY_DIMS };

struct fg_sampler {
    fg_sampler_opts o;
    size_t dims, count; /* candidates                               */
    const fg_sampler_take *takes;
    size_t take_count;
    uint32_t *take_first;   /* first candidate of each take (count + 1;
                                    a take too short for a patch has none) */
    const float **cand_win; /* first frame of each candidate            */
    /* Bucket grid over key = first coefficient of the candidate's first
     * frame: bucket b holds items[bstart[b] .. bstart[b+1]). */
    size_t nb;
    uint32_t *bstart;
    const uint32_t *items; /* candidate ids in index order (owned, or
                                    the caller's stored order)              */
    /* Some terms of each item's distance, the window positions kpos[]
     * (ascending: the full sum's order), stored per item in index order so
     * a search reads them sequentially: keys[j * nkeys + k].  They include
     * the bucket key (position 0) and the second key (position kb2 in the
     * list: the first coefficient of the last boundary frame), which
     * ascends within each bucket. */
    size_t nkeys, kb2;
    size_t kpos[FG_SAMPLER_KEYS_MAX];
    float *keys;
    float *bmin, *bmax; /* exact key range of each bucket          */
    float key_lo;
    double inv_w;
    /* Scratch. */
    uint32_t *matches; /* separate: only its used head is touched */
    /* Per candidate: 1 + the output frame of the last patch that excluded
     * it (0: never), and the output length of the current search. */
    uint32_t *used_at;
    size_t now;
    double *query;
    uint32_t *own_items; /* room for items when they are made here */
    void *arena;         /* every other array lives in this block   */
};

static size_t bucket_of(const fg_sampler *s, double key) {
    double b = (key - s->key_lo) * s->inv_w;
    if (!(b > 0)) return 0;
    if (b >= (double)(s->nb - 1)) return s->nb - 1;
    return (size_t)b;
}

typedef struct key2_item {
    float k2;
    uint32_t id;
} key2_item;
static int cmp_key2(const void *a, const void *b) {
    const key2_item *x = a, *y = b;
    if (x->k2 != y->k2) return x->k2 < y->k2 ? -1 : 1;
    return x->id < y->id ? -1 : x->id > y->id;
}

/* Everything but the order inside the buckets: candidates, key range,
 * bucket bounds and each bucket's exact key range.  `fill` (nb entries)
 * comes back holding each bucket's size. */
static int index_common(const fg_sampler_take *takes, size_t count, size_t dims, const fg_sampler_opts *opts,
                        fg_sampler **out, char *err, size_t err_len) {
    *out = NULL;
    if (opts->boundary < 1 || opts->boundary >= opts->patch) {
        fg_eerr_set(err, err_len, "boundary_frames (%zu) must be at least 1 and below patch_frames (%zu)",
                    opts->boundary, opts->patch);
        return FG_EINVAL;
    }
    if (dims < 1) {
        fg_eerr_set(err, err_len, "no coefficient dimensions");
        return FG_EINVAL;
    }
    size_t n = 0, longest = 0;
    for (size_t t = 0; t < count; t++) {
        if (takes[t].frames > longest) longest = takes[t].frames;
        if (takes[t].frames >= opts->patch) n += takes[t].frames - opts->patch + 1;
    }
    if (n == 0) {
        fg_eerr_set(err, err_len, "no take is as long as one patch (%zu frames; the longest of %zu takes has %zu)",
                    opts->patch, count, longest);
        return FG_EINVAL;
    }
    if (n > UINT32_MAX / 2) {
        fg_eerr_set(err, err_len, "too many candidate patches (%zu)", n);
        return FG_EINVAL;
    }
    fg_sampler *s = calloc(1, sizeof *s);
    if (!s) return FG_ENOMEM;
    s->o = *opts;
    s->dims = dims;
    s->count = n;
    s->takes = takes;
    s->nb = n / FG_SAMPLER_BUCKET_ITEMS + 1;
    /* The key terms: the first FG_SAMPLER_KEY_DIMS coefficients of the first
     * and the last boundary frame (the leading PCs carry most variance). */
    size_t B = opts->boundary, nk = 0, kd = dims < FG_SAMPLER_KEY_DIMS ? dims : FG_SAMPLER_KEY_DIMS;
    for (size_t d = 0; d < kd; d++) s->kpos[nk++] = d;
    s->kb2 = 0;
    if (B > 1) {
        s->kb2 = nk;
        for (size_t d = 0; d < kd; d++) s->kpos[nk++] = (B - 1) * dims + d;
    }
    s->nkeys = nk;
    /* One block for the arrays (see fg_big_alloc: few page faults). */
    size_t nb = s->nb, BD = opts->boundary * dims;
    size_t bytes =
        n * sizeof(const float *) + BD * sizeof(double) + (nk * n + n + 3 * nb + 1 + count + 1) * sizeof(uint32_t) + 64;
    char *a = s->arena = fg_big_alloc(bytes);
    s->matches = malloc(n * sizeof *s->matches);
    s->used_at = malloc(n * sizeof *s->used_at);
    if (!a || !s->matches || !s->used_at) {
        fg_sampler_destroy(s);
        return FG_ENOMEM;
    }
    s->cand_win = (const float **)(void *)a;
    a += n * sizeof(const float *);
    s->query = (double *)(void *)a;
    a += BD * sizeof(double);
    s->bstart = (uint32_t *)(void *)a;
    a += (nb + 1) * sizeof(uint32_t);
    s->take_first = (uint32_t *)(void *)a;
    a += (count + 1) * sizeof(uint32_t);
    s->keys = (float *)(void *)a;
    a += nk * n * sizeof(float);
    s->bmin = (float *)(void *)a;
    a += nb * sizeof(float);
    s->bmax = (float *)(void *)a;
    a += nb * sizeof(float);
    s->own_items = (uint32_t *)(void *)a; /* n entries, if not borrowed */
    s->take_count = count;
    memset(s->bstart, 0, (nb + 1) * sizeof *s->bstart);
    size_t c = 0;
    float lo = INFINITY, hi = -INFINITY;
    for (size_t t = 0; t < count; t++) {
        s->take_first[t] = (uint32_t)c;
        if (takes[t].frames < opts->patch) continue;
        for (size_t f = 0; f + opts->patch <= takes[t].frames; f++, c++) {
            s->cand_win[c] = takes[t].coeffs + f * dims;
            float k = s->cand_win[c][0];
            if (!isfinite(k)) {
                fg_eerr_set(err, err_len, "take %lld frame %zu: non-finite coefficient", (long long)takes[t].id, f);
                fg_sampler_destroy(s);
                return FG_EINVAL;
            }
            if (k < lo) lo = k;
            if (k > hi) hi = k;
        }
    }
    s->take_first[count] = (uint32_t)c;
    s->key_lo = lo;
    s->inv_w = hi > lo ? (double)s->nb / ((double)hi - (double)lo) : 0;
    for (size_t b = 0; b < s->nb; b++) {
        s->bmin[b] = INFINITY;
        s->bmax[b] = -INFINITY;
    }
    *out = s;
    return FG_OK;
}

/* Bucket sizes and key ranges by a pass over the candidates. */
static void count_buckets(fg_sampler *s) {
    for (size_t i = 0; i < s->count; i++) {
        float k = s->cand_win[i][0];
        size_t b = bucket_of(s, k);
        s->bstart[b + 1]++;
        if (k < s->bmin[b]) s->bmin[b] = k;
        if (k > s->bmax[b]) s->bmax[b] = k;
    }
    for (size_t b = 0; b < s->nb; b++) s->bstart[b + 1] += s->bstart[b];
}

/* The key terms of item j (candidate window w). */
static void put_keys(fg_sampler *s, size_t j, const float *w) {
    float *k = s->keys + j * s->nkeys;
    for (size_t q = 0; q < s->nkeys; q++) k[q] = w[s->kpos[q]];
}
static float key2(const fg_sampler *s, size_t j) { return s->keys[j * s->nkeys + s->kb2]; }

int fg_sampler_create(const fg_sampler_take *takes, size_t count, size_t dims, const fg_sampler_opts *opts,
                      fg_sampler **out, char *err, size_t err_len) {
    fg_sampler *s;
    int rc = index_common(takes, count, dims, opts, &s, err, err_len);
    if (rc) return rc;
    size_t n = s->count;
    uint32_t *items = s->own_items;
    count_buckets(s);
    /* Counting sort of candidates into buckets (stable: ids ascend). */
    uint32_t *fill = calloc(s->nb, sizeof *fill);
    if (!fill) {
        fg_sampler_destroy(s);
        return FG_ENOMEM;
    }
    for (size_t i = 0; i < n; i++) {
        size_t b = bucket_of(s, s->cand_win[i][0]);
        items[s->bstart[b] + fill[b]++] = (uint32_t)i;
    }
    free(fill);
    /* Within a bucket, order by the second key so a search can cut the
     * bucket to the slice whose second term still fits the budget. */
    size_t B1 = (opts->boundary - 1) * dims;
    key2_item *tmp = malloc(n * sizeof *tmp);
    if (!tmp) {
        fg_sampler_destroy(s);
        return FG_ENOMEM;
    }
    for (size_t b = 0; b < s->nb; b++) {
        size_t lo = s->bstart[b], m = s->bstart[b + 1] - lo;
        for (size_t j = 0; j < m; j++) tmp[j] = (key2_item){s->cand_win[items[lo + j]][B1], items[lo + j]};
        if (m > 1) qsort(tmp, m, sizeof *tmp, cmp_key2);
        for (size_t j = 0; j < m; j++) items[lo + j] = tmp[j].id;
    }
    free(tmp);
    s->items = items;
    for (size_t j = 0; j < n; j++) put_keys(s, j, s->cand_win[items[j]]);
    *out = s;
    return FG_OK;
}

int fg_sampler_create_ordered(const fg_sampler_take *takes, size_t count, size_t dims, const fg_sampler_opts *opts,
                              const uint32_t *order, size_t order_count, fg_sampler **out, char *err, size_t err_len) {
    fg_sampler *s;
    int rc = index_common(takes, count, dims, opts, &s, err, err_len);
    if (rc) return rc;
    size_t n = s->count, B1 = (opts->boundary - 1) * dims;
    if (order_count != n) {
        fg_eerr_set(err, err_len, "stored candidate order has %zu entries for %zu candidates", order_count, n);
        fg_sampler_destroy(s);
        return FG_EINVAL;
    }
    /* Trust nothing: each entry a distinct candidate, the entries' buckets
     * non-decreasing, (second key, id) strictly ascending within a bucket.
     * With n distinct entries that is exactly the order fg_sampler_create
     * makes, so results are the same; bucket bounds and key ranges come
     * from the same pass. */
    uint8_t *seen = calloc(n / 8 + 1, 1);
    if (!seen) {
        fg_sampler_destroy(s);
        return FG_ENOMEM;
    }
    size_t bad = n, cur = 0;
    float p2 = 0;
    for (size_t j = 0; j < n; j++) {
        /* The order visits windows at random: fetch ahead (the pointer
         * 16 entries on, the window 8 on) so the misses overlap. */
        if (j + 16 < n && order[j + 16] < n) PREFETCH(&s->cand_win[order[j + 16]]);
        if (j + 8 < n && order[j + 8] < n) {
            const float *ahead = s->cand_win[order[j + 8]];
            PREFETCH(ahead);
            PREFETCH(ahead + B1);
        }
        uint32_t i = order[j];
        if (i >= n || (seen[i >> 3] >> (i & 7) & 1)) {
            bad = j;
            break;
        }
        seen[i >> 3] |= (uint8_t)(1u << (i & 7));
        const float *w = s->cand_win[i];
        float k = w[0], k2 = w[B1];
        size_t b = bucket_of(s, k);
        if (b < cur || (j > 0 && b == cur && !(p2 < k2 || (p2 == k2 && order[j - 1] < i)))) {
            bad = j;
            break;
        }
        while (cur < b) s->bstart[++cur] = (uint32_t)j; /* buckets cur+1 .. b start here */
        p2 = k2;
        if (k < s->bmin[b]) s->bmin[b] = k;
        if (k > s->bmax[b]) s->bmax[b] = k;
        put_keys(s, j, w); /* in the same pass: one visit per window */
    }
    while (cur < s->nb) s->bstart[++cur] = (uint32_t)n;
    free(seen);
    if (bad != n) {
        fg_eerr_set(err, err_len, "stored candidate order is wrong at entry %zu (not the order of these coefficients)",
                    bad);
        fg_sampler_destroy(s);
        return FG_EINVAL;
    }
    s->items = order;
    *out = s;
    return FG_OK;
}

const uint32_t *fg_sampler_order(const fg_sampler *s) { return s->items; }

void fg_sampler_destroy(fg_sampler *s) {
    if (!s) return;
    free(s->arena);
    free(s->matches);
    free(s->used_at);
    free(s);
}

size_t fg_sampler_candidates(const fg_sampler *s) { return s->count; }

/* Squared distance of a candidate's boundary zone to the query, summed
 * frame by frame in a fixed order; stops early once above `bound` (or at
 * `bound` itself when `inclusive`), returning the partial sum. */
static double dist(const fg_sampler *s, const float *w, double bound, int inclusive) {
    size_t B = s->o.boundary, D = s->dims;
    double acc = 0;
    for (size_t k = 0; k < B; k++) {
        const float *wk = w + k * D;
        const double *qk = s->query + k * D;
        for (size_t d = 0; d < D; d++) {
            double e = (double)wk[d] - qk[d];
            acc += e * e;
        }
        if (inclusive ? acc >= bound : acc > bound) return acc;
    }
    return acc;
}

/* A candidate used, or a take neighbour of one used, `recent` frames ago
 * or less. */
static int excluded(const fg_sampler *s, uint32_t c) {
    uint32_t u = s->used_at[c];
    return u != 0 && s->now - (u - 1) < s->o.recent; /* stamps are never ahead of now */
}

static int cmp_u32(const void *a, const void *b) {
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* Exhaustive: every candidate's full distance. */
static void search_all(fg_sampler *s, double thr, size_t *nmatch, uint32_t *best, double *best_d) {
    size_t m = 0;
    double bd = INFINITY;
    uint32_t bi = UINT32_MAX;
    for (size_t i = 0; i < s->count; i++) {
        if (excluded(s, (uint32_t)i)) continue;
        double d = dist(s, s->cand_win[i], INFINITY, 0);
        if (d < thr) s->matches[m++] = (uint32_t)i;
        if (d < bd) {
            bd = d;
            bi = (uint32_t)i;
        }
    }
    *nmatch = m;
    *best = bi;
    *best_d = bd;
}

/* Indexed: walk buckets outward from the query's key.  (key - q0)² is the
 * first term of the distance, so a bucket whose whole key range is at
 * least that far cannot hold a match (pass 1) or a closer one (pass 2). */
static void search_indexed(fg_sampler *s, double thr, size_t *nmatch, uint32_t *best, double *best_d) {
    size_t B1 = (s->o.boundary - 1) * s->dims, K = s->nkeys;
    double q0 = s->query[0], q2 = s->query[B1], qk[FG_SAMPLER_KEYS_MAX];
    for (size_t k = 0; k < K; k++) qk[k] = s->query[s->kpos[k]];
    size_t b0 = bucket_of(s, q0), m = 0;
    double bd = INFINITY;
    uint32_t bi = UINT32_MAX;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1 && m > 0) break; /* matches found: no fallback needed */
        for (int side = 0; side < 2; side++) {
            for (size_t step = side;; step++) {
                if (side == 0 ? step > b0 : b0 + step >= s->nb) break;
                size_t b = side == 0 ? b0 - step : b0 + step;
                if (s->bstart[b] == s->bstart[b + 1]) continue;
                double gap = q0 < s->bmin[b] ? s->bmin[b] - q0 : q0 > s->bmax[b] ? q0 - s->bmax[b] : 0;
                double g2 = gap * gap;
                if (pass == 0 ? g2 >= thr : g2 > bd) break;
                /* The second key's term must fit in what the first left:
                 * binary-search that slice.  The full sum's rounding error
                 * scales with the bound, not with what is left of it (at a
                 * near-tie that is 0), so the slack is 64 ulps of the
                 * bound; the factor covers sqrt and the bisection's
                 * subtractions. */
                double lim0 = pass == 0 ? thr : bd;
                double r = sqrt(fmax(0, lim0 - g2 + 64 * DBL_EPSILON * lim0)) * (1 + 1e-9);
                uint32_t j0 = s->bstart[b], j1 = s->bstart[b + 1];
                if (isfinite(r) && s->o.boundary > 1) {
                    uint32_t lo = j0, hi = j1;
                    while (lo < hi) {
                        uint32_t mid = lo + (hi - lo) / 2;
                        if ((double)key2(s, mid) < q2 - r) lo = mid + 1;
                        else hi = mid;
                    }
                    j0 = lo;
                    hi = j1;
                    while (lo < hi) {
                        uint32_t mid = lo + (hi - lo) / 2;
                        if ((double)key2(s, mid) <= q2 + r) lo = mid + 1;
                        else hi = mid;
                    }
                    j1 = lo;
                }
                double lim = pass == 0 ? thr : bd;
                for (uint32_t j = j0; j < j1; j++) {
                    /* Some of the distance's terms, added in the order the
                     * full sum adds them: never above it (rounding is
                     * monotone), so a candidate they exclude is excluded. */
                    const float *kj = s->keys + (size_t)j * K;
                    double lb = 0;
                    for (size_t k = 0; k < K; k++) {
                        double e = (double)kj[k] - qk[k];
                        lb += e * e;
                    }
                    if (pass == 0 ? lb >= lim : lb > lim) continue;
                    uint32_t i = s->items[j];
                    if (excluded(s, i)) continue;
                    if (pass == 0) {
                        double d = dist(s, s->cand_win[i], thr, 1);
                        if (d < thr) {
                            s->matches[m++] = i;
                            if (d < bd || (d == bd && i < bi)) {
                                bd = d;
                                bi = i;
                            }
                        }
                    } else {
                        double d = dist(s, s->cand_win[i], bd, 0);
                        if (d < bd || (d == bd && i < bi)) {
                            bd = d;
                            bi = i;
                            lim = bd;
                        }
                    }
                }
            }
        }
    }
    if (m > 1) qsort(s->matches, m, sizeof *s->matches, cmp_u32);
    *nmatch = m;
    *best = bi;
    *best_d = bd;
}

/* The take of candidate c (binary search over take_first) and its start. */
static size_t take_of(const fg_sampler *s, uint32_t c, size_t *start) {
    size_t lo = 0, hi = s->take_count; /* last t with take_first[t] <= c, among takes with candidates */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->take_first[mid] <= c) lo = mid;
        else hi = mid;
    }
    while (s->take_first[lo + 1] <= c) lo++; /* skip takes with no candidate */
    *start = c - s->take_first[lo];
    return lo;
}

static void search(fg_sampler *s, double thr, size_t *nmatch, uint32_t *best, double *best_d) {
    if (s->o.search == FG_SEARCH_EXHAUSTIVE) search_all(s, thr, nmatch, best, best_d);
    else search_indexed(s, thr, nmatch, best, best_d);
}

/* Exclude candidate c, used at output frame `at`, and its take
 * neighbours: those whose frames after the boundary zone overlap c's. */
static void mark_used(fg_sampler *s, uint32_t c, size_t at) {
    size_t P = s->o.patch, B = s->o.boundary, start, t = take_of(s, c, &start);
    size_t first = s->take_first[t], last = s->take_first[t + 1] - 1; /* candidates of take t */
    size_t lo = start + 1 > P ? first + start + 1 - P : first, hi = c + (P - B) - 1;
    if (hi > last) hi = last;
    for (size_t i = lo; i <= hi; i++) s->used_at[i] = (uint32_t)(at + 1);
}

/* Every candidate excluded: the least recently used, lowest index on ties. */
static uint32_t least_recent(const fg_sampler *s) {
    uint32_t bi = 0;
    for (uint32_t i = 1; i < s->count; i++)
        if (s->used_at[i] < s->used_at[bi]) bi = i;
    return bi;
}

/* The next patch: a uniform choice among the matches; without any, among
 * the near-best (fallback). */
static uint32_t choose(fg_sampler *s, fg_rng *rng, double thr, size_t *nmatch) {
    uint32_t best;
    double bd;
    search(s, thr, nmatch, &best, &bd);
    if (*nmatch) return s->matches[fg_rng_below(rng, *nmatch)];
    if (best == UINT32_MAX) return least_recent(s);
    if (!(bd > 0) || s->o.recent == 0) return best; /* recent 0: the paper's rule alone */
    size_t near;
    search(s, FG_SAMPLER_NEAR * FG_SAMPLER_NEAR * bd, &near, &best, &bd);
    return near ? s->matches[fg_rng_below(rng, near)] : best;
}

int fg_sampler_run(fg_sampler *s, size_t frames, float *out, fg_sampler_patch **patches, size_t *patch_count, char *err,
                   size_t err_len) {
    size_t P = s->o.patch, B = s->o.boundary, D = s->dims;
    size_t cap = frames / (P - B) + 2, np = 0;
    fg_sampler_patch *pl = calloc(cap, sizeof *pl);
    *patches = NULL;
    *patch_count = 0;
    if (!pl) return FG_ENOMEM;
    if (frames >= UINT32_MAX) { /* the exclusion stamps are 32-bit */
        free(pl);
        fg_eerr_set(err, err_len, "%zu output frames: too many", frames);
        return FG_EINVAL;
    }
    fg_rng rng;
    fg_rng_seed(&rng, s->o.seed);
    uint32_t c = (uint32_t)fg_rng_below(&rng, s->count);
    memset(s->used_at, 0, s->count * sizeof *s->used_at);
    mark_used(s, c, 0);
    size_t len = P < frames ? P : frames;
    memcpy(out, s->cand_win[c], len * D * sizeof *out);
    size_t src, t = take_of(s, c, &src);
    pl[np++] = (fg_sampler_patch){0, t, s->takes[t].id, src, s->count, 0, 0};
    while (len < frames) {
        double qq = 0;
        for (size_t i = 0; i < B * D; i++) {
            s->query[i] = out[(len - B) * D + i];
            qq += s->query[i] * s->query[i];
        }
        double thr = s->o.tolerance * s->o.tolerance * qq;
        size_t nm, start = len - B;
        s->now = len;
        c = choose(s, &rng, thr, &nm);
        mark_used(s, c, start);
        double d = dist(s, s->cand_win[c], INFINITY, 0);
        const float *w = s->cand_win[c];
        for (size_t k = 0; k < B; k++) {
            double a = (double)(k + 1) / (double)(B + 1); /* linear cross-fade */
            for (size_t j = 0; j < D; j++) {
                float *o = &out[(start + k) * D + j];
                *o = (float)((1 - a) * *o + a * w[k * D + j]);
            }
        }
        size_t add = P - B;
        if (len + add > frames) add = frames - len;
        memcpy(out + len * D, w + B * D, add * D * sizeof *out);
        t = take_of(s, c, &src);
        pl[np++] = (fg_sampler_patch){start, t, s->takes[t].id, src, nm, nm == 0, qq > 0 ? sqrt(d / qq) : -1};
        len += add;
    }
    *patches = pl;
    *patch_count = np;
    return FG_OK;
}
