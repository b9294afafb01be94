#include "fg_sampler.h"

#include <facegraph/plugin.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct fg_sampler {
    fg_sampler_opts o;
    size_t dims, count;          /* candidates                               */
    const fg_sampler_take *takes;
    uint32_t *cand_take, *cand_start;
    const float **cand_win;      /* first frame of each candidate            */
    /* Bucket grid over key = first coefficient of the candidate's first
     * frame: bucket b holds items[bstart[b] .. bstart[b+1]). */
    size_t nb;
    uint32_t *bstart, *items;
    float *items_k2;             /* second key of items[i], ascending within
                                    each bucket: first coefficient of the
                                    candidate's last boundary frame         */
    float *bmin, *bmax;          /* exact key range of each bucket          */
    float key_lo;
    double inv_w;
    /* Scratch. */
    uint32_t *matches;
    double *query;
};

static size_t bucket_of(const fg_sampler *s, double key) {
    double b = (key - s->key_lo) * s->inv_w;
    if (!(b > 0)) return 0;
    if (b >= (double)(s->nb - 1)) return s->nb - 1;
    return (size_t)b;
}

typedef struct key2_item { float k2; uint32_t id; } key2_item;
static int cmp_key2(const void *a, const void *b) {
    const key2_item *x = a, *y = b;
    if (x->k2 != y->k2) return x->k2 < y->k2 ? -1 : 1;
    return x->id < y->id ? -1 : x->id > y->id;
}

int fg_sampler_create(const fg_sampler_take *takes, size_t count, size_t dims,
                      const fg_sampler_opts *opts, fg_sampler **out, fg_eerr *err) {
    *out = NULL;
    if (opts->boundary < 1 || opts->boundary >= opts->patch) {
        fg_eerr_set(err, "boundary_frames (%zu) must be at least 1 and below patch_frames (%zu)",
                    opts->boundary, opts->patch);
        return FG_EINVAL;
    }
    if (dims < 1) {
        fg_eerr_set(err, "no coefficient dimensions");
        return FG_EINVAL;
    }
    size_t n = 0, longest = 0;
    for (size_t t = 0; t < count; t++) {
        if (takes[t].frames > longest) longest = takes[t].frames;
        if (takes[t].frames >= opts->patch) n += takes[t].frames - opts->patch + 1;
    }
    if (n == 0) {
        fg_eerr_set(err, "no take is as long as one patch (%zu frames; the longest of %zu takes has %zu)",
                    opts->patch, count, longest);
        return FG_EINVAL;
    }
    if (n > UINT32_MAX / 2) {
        fg_eerr_set(err, "too many candidate patches (%zu)", n);
        return FG_EINVAL;
    }
    fg_sampler *s = calloc(1, sizeof *s);
    if (!s) return FG_ENOMEM;
    s->o = *opts;
    s->dims = dims;
    s->count = n;
    s->takes = takes;
    s->nb = n / 8 + 1;
    s->cand_take = malloc(n * sizeof *s->cand_take);
    s->cand_start = malloc(n * sizeof *s->cand_start);
    s->cand_win = malloc(n * sizeof *s->cand_win);
    s->items = malloc(n * sizeof *s->items);
    s->items_k2 = malloc(n * sizeof *s->items_k2);
    s->matches = malloc(n * sizeof *s->matches);
    s->bstart = calloc(s->nb + 1, sizeof *s->bstart);
    s->bmin = malloc(s->nb * sizeof *s->bmin);
    s->bmax = malloc(s->nb * sizeof *s->bmax);
    s->query = malloc(opts->boundary * dims * sizeof *s->query);
    if (!s->cand_take || !s->cand_start || !s->cand_win || !s->items || !s->items_k2 || !s->matches || !s->bstart ||
        !s->bmin || !s->bmax || !s->query) {
        fg_sampler_destroy(s);
        return FG_ENOMEM;
    }
    size_t c = 0;
    float lo = INFINITY, hi = -INFINITY;
    for (size_t t = 0; t < count; t++) {
        if (takes[t].frames < opts->patch) continue;
        for (size_t f = 0; f + opts->patch <= takes[t].frames; f++, c++) {
            s->cand_take[c] = (uint32_t)t;
            s->cand_start[c] = (uint32_t)f;
            s->cand_win[c] = takes[t].coeffs + f * dims;
            float k = s->cand_win[c][0];
            if (!isfinite(k)) {
                fg_eerr_set(err, "take %lld frame %zu: non-finite coefficient", (long long)takes[t].id, f);
                fg_sampler_destroy(s);
                return FG_EINVAL;
            }
            if (k < lo) lo = k;
            if (k > hi) hi = k;
        }
    }
    s->key_lo = lo;
    s->inv_w = hi > lo ? (double)s->nb / ((double)hi - (double)lo) : 0;
    /* Counting sort of candidates into buckets (stable: ids ascend). */
    for (size_t i = 0; i < n; i++) s->bstart[bucket_of(s, s->cand_win[i][0]) + 1]++;
    for (size_t b = 0; b < s->nb; b++) s->bstart[b + 1] += s->bstart[b];
    uint32_t *fill = calloc(s->nb, sizeof *fill);
    if (!fill) { fg_sampler_destroy(s); return FG_ENOMEM; }
    for (size_t b = 0; b < s->nb; b++) { s->bmin[b] = INFINITY; s->bmax[b] = -INFINITY; }
    for (size_t i = 0; i < n; i++) {
        float k = s->cand_win[i][0];
        size_t b = bucket_of(s, k);
        s->items[s->bstart[b] + fill[b]++] = (uint32_t)i;
        if (k < s->bmin[b]) s->bmin[b] = k;
        if (k > s->bmax[b]) s->bmax[b] = k;
    }
    free(fill);
    /* Within a bucket, order by the second key so a search can cut the
     * bucket to the slice whose second term still fits the budget. */
    size_t B1 = (opts->boundary - 1) * dims;
    key2_item *tmp = malloc(n * sizeof *tmp);
    if (!tmp) { fg_sampler_destroy(s); return FG_ENOMEM; }
    for (size_t b = 0; b < s->nb; b++) {
        size_t lo = s->bstart[b], m = s->bstart[b + 1] - lo;
        for (size_t j = 0; j < m; j++) tmp[j] = (key2_item){s->cand_win[s->items[lo + j]][B1], s->items[lo + j]};
        qsort(tmp, m, sizeof *tmp, cmp_key2);
        for (size_t j = 0; j < m; j++) { s->items[lo + j] = tmp[j].id; s->items_k2[lo + j] = tmp[j].k2; }
    }
    free(tmp);
    *out = s;
    return FG_OK;
}

void fg_sampler_destroy(fg_sampler *s) {
    if (!s) return;
    free(s->cand_take); free(s->cand_start); free(s->cand_win); free(s->items); free(s->items_k2);
    free(s->matches); free(s->bstart); free(s->bmin); free(s->bmax); free(s->query);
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

static int cmp_u32(const void *a, const void *b) {
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* Exhaustive: every candidate's full distance. */
static void search_all(fg_sampler *s, double thr, size_t *nmatch, uint32_t *best, double *best_d) {
    size_t m = 0;
    double bd = INFINITY;
    uint32_t bi = 0;
    for (size_t i = 0; i < s->count; i++) {
        double d = dist(s, s->cand_win[i], INFINITY, 0);
        if (d < thr) s->matches[m++] = (uint32_t)i;
        if (d < bd) { bd = d; bi = (uint32_t)i; }
    }
    *nmatch = m;
    *best = bi;
    *best_d = bd;
}

/* Indexed: walk buckets outward from the query's key.  (key - q0)² is the
 * first term of the distance, so a bucket whose whole key range is at
 * least that far cannot hold a match (pass 1) or a closer one (pass 2). */
static void search_indexed(fg_sampler *s, double thr, size_t *nmatch, uint32_t *best, double *best_d) {
    double q0 = s->query[0], q2 = s->query[(s->o.boundary - 1) * s->dims];
    size_t b0 = bucket_of(s, q0), m = 0;
    double bd = INFINITY;
    uint32_t bi = UINT32_MAX;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1 && m > 0) break; /* matches found: no fallback needed */
        for (int side = 0; side < 2; side++) {
            for (size_t step = side; ; step++) {
                if (side == 0 ? step > b0 : b0 + step >= s->nb) break;
                size_t b = side == 0 ? b0 - step : b0 + step;
                if (s->bstart[b] == s->bstart[b + 1]) continue;
                double gap = q0 < s->bmin[b] ? s->bmin[b] - q0 : q0 > s->bmax[b] ? q0 - s->bmax[b] : 0;
                double g2 = gap * gap;
                if (pass == 0 ? g2 >= thr : g2 > bd) break;
                /* The second key's term must fit in what the first left
                 * (a hair wider, for rounding): binary-search that slice. */
                double r = sqrt((pass == 0 ? thr : bd) - g2) * (1 + 1e-9) + 1e-12;
                uint32_t j0 = s->bstart[b], j1 = s->bstart[b + 1];
                if (isfinite(r) && s->o.boundary > 1) {
                    uint32_t lo = j0, hi = j1;
                    while (lo < hi) {
                        uint32_t mid = lo + (hi - lo) / 2;
                        if ((double)s->items_k2[mid] < q2 - r) lo = mid + 1; else hi = mid;
                    }
                    j0 = lo;
                    hi = j1;
                    while (lo < hi) {
                        uint32_t mid = lo + (hi - lo) / 2;
                        if ((double)s->items_k2[mid] <= q2 + r) lo = mid + 1; else hi = mid;
                    }
                    j1 = lo;
                }
                for (uint32_t j = j0; j < j1; j++) {
                    uint32_t i = s->items[j];
                    if (pass == 0) {
                        double d = dist(s, s->cand_win[i], thr, 1);
                        if (d < thr) {
                            s->matches[m++] = i;
                            if (d < bd || (d == bd && i < bi)) { bd = d; bi = i; }
                        }
                    } else {
                        double d = dist(s, s->cand_win[i], bd, 0);
                        if (d < bd || (d == bd && i < bi)) { bd = d; bi = i; }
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

int fg_sampler_run(fg_sampler *s, size_t frames, float *out, fg_sampler_patch **patches,
                   size_t *patch_count, fg_eerr *err) {
    size_t P = s->o.patch, B = s->o.boundary, D = s->dims;
    size_t cap = frames / (P - B) + 2, np = 0;
    fg_sampler_patch *pl = calloc(cap, sizeof *pl);
    *patches = NULL;
    *patch_count = 0;
    if (!pl) return FG_ENOMEM;
    (void)err;
    fg_rng rng;
    fg_rng_seed(&rng, s->o.seed);
    uint32_t c = (uint32_t)fg_rng_below(&rng, s->count);
    size_t len = P < frames ? P : frames;
    memcpy(out, s->cand_win[c], len * D * sizeof *out);
    pl[np++] = (fg_sampler_patch){0, s->cand_take[c], s->takes[s->cand_take[c]].id, s->cand_start[c],
                                  s->count, 0, 0};
    while (len < frames) {
        double qq = 0;
        for (size_t i = 0; i < B * D; i++) {
            s->query[i] = out[(len - B) * D + i];
            qq += s->query[i] * s->query[i];
        }
        double thr = s->o.tolerance * s->o.tolerance * qq;
        size_t nm;
        uint32_t best;
        double best_d;
        if (s->o.search == FG_SEARCH_EXHAUSTIVE) search_all(s, thr, &nm, &best, &best_d);
        else search_indexed(s, thr, &nm, &best, &best_d);
        c = nm ? s->matches[fg_rng_below(&rng, nm)] : best;
        double d = nm ? dist(s, s->cand_win[c], INFINITY, 0) : best_d;
        const float *w = s->cand_win[c];
        size_t start = len - B;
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
        pl[np++] = (fg_sampler_patch){start, s->cand_take[c], s->takes[s->cand_take[c]].id,
                                      s->cand_start[c], nm, nm == 0,
                                      qq > 0 ? sqrt(d / qq) : -1};
        len += add;
    }
    *patches = pl;
    *patch_count = np;
    return FG_OK;
}
