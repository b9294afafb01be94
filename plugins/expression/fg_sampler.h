/* fg_sampler — patch-based sampling of expression motion (paper §V.A,
 * after Liang et al. 2001) in an emotion's PCA coefficient space.
 *
 * A patch is `patch` consecutive frames of one take.  The last `boundary`
 * output frames are the query; a candidate patch matches when the RMS
 * distance of its first `boundary` frames to the query is below
 * tolerance × RMS of the query (squared: sum d² < ε²·sum q²).  One match is
 * chosen uniformly (seeded).  The boundary zone is cross-faded linearly, so
 * every patch after the first adds patch − boundary frames.
 *
 * So that no stretch of output repeats, a patch and its take neighbours
 * are excluded from the search for `recent` output frames after its use:
 * every candidate of the same take whose new frames (those after its
 * boundary zone) overlap the used patch's frames, i.e. whose start lies
 * in (start − patch, start + patch − boundary) — the take's own
 * continuation stays allowed (the node excludes for
 * FG_SAMPLER_RECENT_SECONDS of output).  With no match among the others (the
 * fallback), one is chosen uniformly (seeded) among those whose RMS
 * distance is under FG_SAMPLER_NEAR times the closest's (the closest alone when
 * that distance is 0); when every candidate is excluded, the least
 * recently used (lowest index on ties).  recent = 0 is the paper's rule
 * alone: no exclusion, and the fallback is the closest candidate (lowest
 * index on ties), which can cycle.
 *
 * Two searches give identical results: an exhaustive scan, and the
 * default indexed search: a bucket grid over the first coefficient of the
 * candidate's first boundary frame, each bucket sorted by the first
 * coefficient of its last boundary frame.  Those two squared differences
 * are terms of the full distance, so they bound it from below: a search
 * walks buckets outward from the query while the first term fits under
 * the threshold, binary-searches each bucket for the slice whose second
 * term still fits, then bounds each candidate of the slice by six terms
 * (the first three coefficients of the first and the last boundary frame,
 * kept in index order so they are read sequentially) summed in the full
 * sum's order — never above the full distance — and computes the full
 * distance, abandoned once above the bound, only for those that pass.
 *
 * The index can be built (fg_sampler_create: a sort) or taken from an
 * order `db build` stored (fg_sampler_create_ordered: checked in O(n)). */
#ifndef FG_SAMPLER_H
#define FG_SAMPLER_H
#include <stddef.h>
#include <stdint.h>

#include "fg_eutil.h"

/* The paper's patch and boundary (§V.A): `db build` stores the
 * index for these. */
#define FG_SAMPLER_DEFAULT_PATCH 30
#define FG_SAMPLER_DEFAULT_BOUNDARY 5
/* Candidates per bucket of the index grid, on average (n / this + 1
 * buckets): a stored order is only valid for the grid it was made for.
 * Wide buckets cost a longer bisection but far fewer bucket visits. */
#define FG_SAMPLER_BUCKET_ITEMS 256
/* How long a used patch stays excluded (the node's `recent`: this many
 * seconds of output), and the fallback's "near-best" RMS ratio. */
#define FG_SAMPLER_RECENT_SECONDS 3.0
#define FG_SAMPLER_NEAR 1.25

typedef struct fg_sampler_take {
    int64_t id; /* the database take id (reported in patches)  */
    size_t frames;
    const float *coeffs; /* frames × dims, borrowed                     */
} fg_sampler_take;

typedef enum fg_sampler_search { FG_SEARCH_INDEXED = 0, FG_SEARCH_EXHAUSTIVE = 1 } fg_sampler_search;

typedef struct fg_sampler_opts {
    size_t patch;     /* 30                                          */
    size_t boundary;  /* 5; 1 <= boundary < patch                    */
    double tolerance; /* 0.1                                         */
    uint64_t seed;
    int search;    /* fg_sampler_search                           */
    size_t recent; /* output frames a used patch stays excluded
                              (0: no exclusion)                           */
} fg_sampler_opts;

typedef struct fg_sampler_patch {
    size_t out_start; /* output frame where the patch begins (its
                              boundary zone included)                     */
    size_t take;      /* index into the takes array                  */
    int64_t take_id;
    size_t src_start; /* first frame of the patch in the take        */
    size_t matches;   /* candidates under the tolerance (excluded
                              ones not counted)                           */
    int fallback;     /* 1: none matched: near-best (or least
                              recently used) taken                        */
    double distance;  /* RMS distance / RMS of the query (0 first,
                              -1 when the query is all zero)             */
} fg_sampler_patch;

typedef struct fg_sampler fg_sampler;

/* Index the takes (those shorter than one patch are skipped; FG_EINVAL if
 * no take is long enough).  The takes' arrays must outlive the sampler. */
int fg_sampler_create(const fg_sampler_take *takes, size_t count, size_t dims, const fg_sampler_opts *opts,
                      fg_sampler **out, char *err, size_t err_len);
/* The same sampler from an order stored by `db build` (the candidates of
 * each bucket, as fg_sampler_order gives them): no sorting, only an O(n)
 * check that the order is exactly the one fg_sampler_create would make
 * (FG_EINVAL naming the first wrong entry otherwise).  `order` is used in
 * place: like the takes' arrays it must outlive the sampler. */
int fg_sampler_create_ordered(const fg_sampler_take *takes, size_t count, size_t dims, const fg_sampler_opts *opts,
                              const uint32_t *order, size_t order_count, fg_sampler **out, char *err, size_t err_len);
/* The candidate order of the index: fg_sampler_candidates() entries. */
const uint32_t *fg_sampler_order(const fg_sampler *s);
void fg_sampler_destroy(fg_sampler *s);
/* Candidate patches indexed. */
size_t fg_sampler_candidates(const fg_sampler *s);

/* Synthesize `frames` frames into out (frames × dims).  *patches (malloc'd)
 * receives one record per patch. */
int fg_sampler_run(fg_sampler *s, size_t frames, float *out, fg_sampler_patch **patches, size_t *patch_count, char *err,
                   size_t err_len);

#endif
