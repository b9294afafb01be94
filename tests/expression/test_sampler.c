/* Patch sampler on synthetic coefficient takes: patch length, boundary and
 * tolerance exactly as specified (checked by re-deriving every patch from
 * the debug records), no patch across takes, determinism, the fallback,
 * the indexed search agreeing with the exhaustive one, and an index from a
 * stored order giving the same output (a tampered order refused). */
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"
#include "fg_sampler.h"

enum { D = 5, NT = 12 };

/* Smooth pseudo-random curves: a few sinusoids per dimension. */
static float *make_take(size_t frames, uint64_t seed) {
    float *c = malloc(frames * D * sizeof *c);
    fg_rng r;
    fg_rng_seed(&r, seed);
    double fr[D][3], ph[D][3], amp[D];
    for (int d = 0; d < D; d++) {
        amp[d] = 10.0 / (1 + d);
        for (int k = 0; k < 3; k++) {
            fr[d][k] = 0.2 + 1.5 * fg_rng_uniform(&r);
            ph[d][k] = 6.28 * fg_rng_uniform(&r);
        }
    }
    for (size_t f = 0; f < frames; f++)
        for (int d = 0; d < D; d++) {
            double t = (double)f / 100.0, v = 0;
            for (int k = 0; k < 3; k++) v += sin(6.283 * fr[d][k] * t + ph[d][k]);
            c[f * D + d] = (float)(amp[d] * v / 3 + 2.0);
        }
    return c;
}

static double dist2(const float *a, const float *b, size_t n) {
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        double e = (double)a[i] - b[i];
        s += e * e;
    }
    return s;
}

/* 1 + the output frame of the last patch before patch i that excludes
 * candidate (take tk, start st): same take, new frames overlapping. */
static size_t stamp_of(const fg_sampler_opts *o, const fg_sampler_patch *pl, size_t i, size_t tk, size_t st) {
    size_t P = o->patch, B = o->boundary, u = 0;
    for (size_t j = 0; j < i; j++)
        if (pl[j].take == tk && st + P > pl[j].src_start && st + B < pl[j].src_start + P) u = pl[j].out_start + 1;
    return u;
}

static size_t n_takes = NT;      /* takes the sampler gets (a prefix of the array) */
static size_t all_excluded_seen; /* patches verified with every candidate excluded */

/* Re-derive the output from the patch records and check every rule. */
static void verify(const fg_sampler_take *takes, const fg_sampler_opts *o, const float *out, size_t frames,
                   const fg_sampler_patch *pl, size_t np) {
    size_t P = o->patch, B = o->boundary;
    float *re = calloc(frames * D, sizeof *re);
    CHECK(np == (frames <= P ? 1 : 1 + (frames - P + (P - B) - 1) / (P - B)), "patch count %zu for %zu frames", np,
          frames);
    for (size_t i = 0; i < np; i++) {
        const fg_sampler_take *t = &takes[pl[i].take];
        CHECK(pl[i].take_id == t->id, "take id");
        CHECK(pl[i].src_start + P <= t->frames, "patch %zu crosses the end of take %lld (%zu + %zu > %zu)", i,
              (long long)t->id, pl[i].src_start, P, t->frames);
        const float *src = t->coeffs + pl[i].src_start * D;
        if (i == 0) {
            CHECK(pl[i].out_start == 0, "first patch at 0");
            memcpy(re, src, (frames < P ? frames : P) * D * sizeof *re);
            continue;
        }
        size_t start = pl[i].out_start;
        CHECK(start == P - B + (i - 1) * (P - B), "patch %zu starts at %zu", i, start);
        /* Tolerance: recount matches over every candidate by brute force. */
        const float *q = re + start * D;
        double qq = 0;
        for (size_t j = 0; j < B * D; j++) qq += (double)q[j] * q[j];
        double thr = o->tolerance * o->tolerance * qq, best = INFINITY;
        size_t matches = 0, now = start + B, oldest = SIZE_MAX;
        for (size_t tk = 0; tk < n_takes; tk++)
            for (size_t s = 0; s + P <= takes[tk].frames; s++) {
                size_t u = stamp_of(o, pl, i, tk, s);
                if (u < oldest) oldest = u;
                if (u && now - (u - 1) < o->recent) continue; /* excluded */
                double d = dist2(takes[tk].coeffs + s * D, q, B * D);
                if (d < thr) matches++;
                if (d < best) best = d;
            }
        double dchosen = dist2(src, q, B * D);
        size_t uchosen = stamp_of(o, pl, i, pl[i].take, pl[i].src_start);
        int chosen_free = !(uchosen && now - (uchosen - 1) < o->recent);
        CHECK(pl[i].matches == matches, "patch %zu: %zu matches reported, %zu by brute force", i, pl[i].matches,
              matches);
        all_excluded_seen += best == INFINITY;
        if (matches) CHECK(!pl[i].fallback && chosen_free && dchosen < thr, "patch %zu: chosen is not a match", i);
        else if (best == INFINITY)
            CHECK(pl[i].fallback && uchosen == oldest, "patch %zu: not the least recently used", i);
        else if (best == 0 || o->recent == 0)
            CHECK(pl[i].fallback && chosen_free && dchosen == best, "patch %zu: fallback is not the closest", i);
        else
            CHECK(pl[i].fallback && chosen_free && dchosen < FG_SAMPLER_NEAR * FG_SAMPLER_NEAR * best,
                  "patch %zu: fallback %g is not near the closest %g", i, dchosen, best);
        CHECK(fabs(pl[i].distance - sqrt(dchosen / qq)) < 1e-9, "distance field");
        for (size_t k = 0; k < B; k++) {
            double a = (double)(k + 1) / (double)(B + 1);
            for (size_t j = 0; j < D; j++) {
                float *r = &re[(start + k) * D + j];
                *r = (float)((1 - a) * *r + a * src[k * D + j]);
            }
        }
        size_t add = P - B;
        if (start + B + add > frames) add = frames - start - B;
        memcpy(re + (start + B) * D, src + B * D, add * D * sizeof *re);
    }
    CHECK(memcmp(re, out, frames * D * sizeof *re) == 0, "output differs from the patches re-applied");
    free(re);
}

static size_t run(fg_sampler_take *takes, fg_sampler_opts *o, size_t frames, float *out, fg_sampler_patch **pl) {
    fg_sampler *s;
    char err[FG_EMSG_LEN] = "";
    REQUIRE(fg_sampler_create(takes, n_takes, D, o, &s, err, sizeof err) == 0, "%s", err);
    size_t np;
    REQUIRE(fg_sampler_run(s, frames, out, pl, &np, err, sizeof err) == 0, "%s", err);
    fg_sampler_destroy(s);
    return np;
}

int main(void) {
    fg_sampler_take takes[NT];
    float *data[NT];
    double maxstep_db = 0;
    for (int t = 0; t < NT; t++) {
        size_t n = 120 + 37 * (size_t)t;
        if (t == 3) n = 20; /* shorter than one patch: never a candidate */
        data[t] = make_take(n, 100 + (uint64_t)t);
        takes[t] = (fg_sampler_take){1000 + t, n, data[t]};
        for (size_t f = 1; f < n; f++)
            maxstep_db = fmax(maxstep_db, sqrt(dist2(data[t] + f * D, data[t] + (f - 1) * D, D)));
    }
    /* The exclusion window of 3 s at 100 fps. */
    fg_sampler_opts o = {30, 5, 0.1, 42, FG_SEARCH_INDEXED, 300};
    size_t frames = 1001;
    float *out = malloc(frames * D * sizeof *out), *out2 = malloc(frames * D * sizeof *out2);
    fg_sampler_patch *pl, *pl2;
    size_t np = run(takes, &o, frames, out, &pl);
    verify(takes, &o, out, frames, pl, np);
    size_t fallbacks = 0, short_take = 0;
    for (size_t i = 0; i < np; i++) {
        fallbacks += (size_t)pl[i].fallback;
        short_take += pl[i].take == 3;
    }
    CHECK(short_take == 0, "a take shorter than a patch was used");
    printf("%zu patches, %zu fallbacks\n", np, fallbacks);
    /* Seams: no jump larger than the database's own frame-to-frame changes. */
    double maxstep_out = 0;
    for (size_t f = 1; f < frames; f++) maxstep_out = fmax(maxstep_out, sqrt(dist2(out + f * D, out + (f - 1) * D, D)));
    CHECK(maxstep_out <= maxstep_db, "output jumps %g, database at most %g", maxstep_out, maxstep_db);

    /* Same seed: byte-identical; the exhaustive search: identical too. */
    o.search = FG_SEARCH_EXHAUSTIVE;
    size_t np2 = run(takes, &o, frames, out2, &pl2);
    CHECK(np2 == np && memcmp(out, out2, frames * D * sizeof *out) == 0, "exhaustive search differs");
    CHECK(memcmp(pl, pl2, np * sizeof *pl) == 0, "patch records differ between searches");
    free(pl2);
    for (uint64_t seed = 1; seed < 6; seed++) {
        o.seed = seed;
        o.search = FG_SEARCH_INDEXED;
        np2 = run(takes, &o, frames, out2, &pl2);
        verify(takes, &o, out2, frames, pl2, np2);
        fg_sampler_patch *pl3;
        float *out3 = malloc(frames * D * sizeof *out3);
        o.search = FG_SEARCH_EXHAUSTIVE;
        size_t np3 = run(takes, &o, frames, out3, &pl3);
        CHECK(np3 == np2 && memcmp(out3, out2, frames * D * sizeof *out3) == 0, "seed %d: searches differ", (int)seed);
        CHECK(memcmp(out2, out, frames * D * sizeof *out) != 0, "seed %d gives the output of seed 42", (int)seed);
        free(pl3);
        free(out3);
        free(pl2);
    }
    o.seed = 42;
    o.search = FG_SEARCH_INDEXED;
    np2 = run(takes, &o, frames, out2, &pl2);
    CHECK(memcmp(out, out2, frames * D * sizeof *out) == 0, "same seed, different output");
    free(pl2);

    /* Tolerance 0: nothing can match, every patch is a fallback; without
     * the exclusion, the closest one (the paper's rule alone). */
    o.tolerance = 0;
    np2 = run(takes, &o, frames, out2, &pl2);
    verify(takes, &o, out2, frames, pl2, np2);
    for (size_t i = 1; i < np2; i++) CHECK(pl2[i].fallback == 1 && pl2[i].matches == 0, "patch %zu not a fallback", i);
    free(pl2);
    o.recent = 0;
    np2 = run(takes, &o, frames, out2, &pl2);
    verify(takes, &o, out2, frames, pl2, np2);
    free(pl2);
    /* Everything excluded (three takes, 384 candidates, and a window
     * longer than the output, which uses 120 patches): the least recently
     * used, the same for both searches. */
    o.tolerance = 0.1;
    o.recent = 100000;
    n_takes = 3;
    {
        size_t fl = 3001;
        float *la = malloc(fl * D * sizeof *la), *lb = malloc(fl * D * sizeof *lb);
        fg_sampler_patch *pa, *pb;
        size_t na = run(takes, &o, fl, la, &pa);
        verify(takes, &o, la, fl, pa, na);
        o.search = FG_SEARCH_EXHAUSTIVE;
        size_t nb = run(takes, &o, fl, lb, &pb);
        o.search = FG_SEARCH_INDEXED;
        CHECK(na == nb && memcmp(la, lb, fl * D * sizeof *la) == 0 && memcmp(pa, pb, na * sizeof *pa) == 0,
              "everything excluded: searches differ");
        CHECK(all_excluded_seen > 0, "no patch had every candidate excluded");
        n_takes = NT;
        free(pa);
        free(pb);
        free(la);
        free(lb);
    }
    o.recent = 300;
    /* A huge tolerance: everything matches. */
    o.tolerance = 1e6;
    np2 = run(takes, &o, frames, out2, &pl2);
    verify(takes, &o, out2, frames, pl2, np2);
    free(pl2);
    /* Other patch / boundary sizes, and outputs shorter than one patch. */
    fg_sampler_opts o2 = {12, 3, 0.2, 9, FG_SEARCH_INDEXED, 120};
    np2 = run(takes, &o2, 500, out2, &pl2);
    verify(takes, &o2, out2, 500, pl2, np2);
    free(pl2);
    np2 = run(takes, &o, 7, out2, &pl2);
    CHECK(np2 == 1, "7 frames: %zu patches", np2);
    free(pl2);

    /* A stored order (what `db build` keeps): the same output as a fresh
     * index, for both the paper's sizes and others, with one and with
     * many dimensions; a tampered order is refused. */
    fg_sampler *s;
    char err[FG_EMSG_LEN] = "";
    fg_sampler_opts oo[3] = {{30, 5, 0.1, 42, FG_SEARCH_INDEXED, 300},
                             {12, 1, 0.3, 3, FG_SEARCH_INDEXED, 0},
                             {30, 5, 0.1, 7, FG_SEARCH_INDEXED, 300}};
    for (int k = 0; k < 3; k++) {
        size_t dims = k == 2 ? 1 : D; /* k == 2: the first coefficient alone, as a 1-D sequence */
        fg_sampler_take tk[NT];
        float *one[NT];
        for (int t = 0; t < NT; t++) {
            one[t] = malloc(takes[t].frames * sizeof *one[t]);
            for (size_t f = 0; f < takes[t].frames; f++) one[t][f] = data[t][f * D];
            tk[t] = takes[t];
            if (dims == 1) tk[t].coeffs = one[t];
        }
        fg_sampler *fresh, *stored;
        REQUIRE(fg_sampler_create(tk, NT, dims, &oo[k], &fresh, err, sizeof err) == 0, "%s", err);
        size_t n = fg_sampler_candidates(fresh);
        uint32_t *order = malloc(n * sizeof *order);
        memcpy(order, fg_sampler_order(fresh), n * sizeof *order);
        REQUIRE(fg_sampler_create_ordered(tk, NT, dims, &oo[k], order, n, &stored, err, sizeof err) == 0, "%s", err);
        fg_sampler_patch *pa, *pb;
        size_t na, nb;
        float *oa = malloc(frames * dims * sizeof *oa), *ob = malloc(frames * dims * sizeof *ob);
        REQUIRE(fg_sampler_run(fresh, frames, oa, &pa, &na, err, sizeof err) == 0 &&
                    fg_sampler_run(stored, frames, ob, &pb, &nb, err, sizeof err) == 0,
                "%s", err);
        CHECK(na == nb && memcmp(oa, ob, frames * dims * sizeof *oa) == 0 && memcmp(pa, pb, na * sizeof *pa) == 0,
              "case %d: stored order gives other output", k);
        fg_sampler_opts ex = oo[k];
        ex.search = FG_SEARCH_EXHAUSTIVE;
        fg_sampler *exh;
        REQUIRE(fg_sampler_create(tk, NT, dims, &ex, &exh, err, sizeof err) == 0, "%s", err);
        free(pb);
        REQUIRE(fg_sampler_run(exh, frames, ob, &pb, &nb, err, sizeof err) == 0, "%s", err);
        CHECK(na == nb && memcmp(oa, ob, frames * dims * sizeof *oa) == 0, "case %d: indexed and exhaustive differ", k);
        fg_sampler_destroy(exh);
        fg_sampler_destroy(stored);
        /* Two entries swapped, an entry out of range, a duplicate, too short. */
        for (int bad = 0; bad < 4; bad++) {
            uint32_t *o2 = malloc(n * sizeof *o2);
            memcpy(o2, order, n * sizeof *o2);
            size_t at = n / 3;
            if (bad == 0) {
                uint32_t t = o2[at];
                o2[at] = o2[at + 1];
                o2[at + 1] = t;
            }
            if (bad == 1) o2[at] = (uint32_t)n;
            if (bad == 2) o2[at + 1] = o2[at];
            char e3[FG_EMSG_LEN] = "";
            int rc = fg_sampler_create_ordered(tk, NT, dims, &oo[k], o2, bad == 3 ? n - 1 : n, &stored, e3, sizeof e3);
            CHECK(rc == FG_EINVAL && strstr(e3, bad == 3 ? "entries for" : "stored candidate order is wrong at entry"),
                  "case %d, tampered order %d: rc %d '%s'", k, bad, rc, e3);
            free(o2);
        }
        fg_sampler_destroy(fresh);
        free(order);
        free(pa);
        free(pb);
        free(oa);
        free(ob);
        for (int t = 0; t < NT; t++) free(one[t]);
    }

    /* A near-tie across buckets (fallback pass, query all zero): candidate 0
     * at key -1000 with a second term of 2.5e-11 sums to exactly 1e6 (below
     * half an ulp of 1e6), the same as candidate 1 at +1000, whose bucket
     * the search visits first.  The exhaustive rule takes the lowest index
     * (0): the slice of candidate 0's bucket must keep a second key 5e-6
     * from the query although 1e6 - g2 is 0. */
    {
        enum { NTIE = 302, PT = 4 };
        static float tie[NTIE][PT];
        fg_sampler_take tk[NTIE];
        for (int t = 0; t < NTIE; t++) {
            /* frames 2 and 3 are zero: every query after the first patch is 0 */
            tie[t][0] = t == 0 ? -1000.0f : t == 1 ? 1000.0f : (t % 2 ? 2000.0f : -2000.0f);
            tie[t][1] = t == 0 ? 5e-6f : 0.0f;
            tk[t] = (fg_sampler_take){t, PT, tie[t]};
        }
        fg_sampler_opts to = {PT, 2, 0.1, 7, FG_SEARCH_INDEXED, 0};
        float ta[10], tb[10];
        fg_sampler_patch *pa, *pb;
        size_t na, nb;
        for (int mode = 0; mode < 2; mode++) {
            to.search = mode ? FG_SEARCH_EXHAUSTIVE : FG_SEARCH_INDEXED;
            REQUIRE(fg_sampler_create(tk, NTIE, 1, &to, &s, err, sizeof err) == 0, "%s", err);
            REQUIRE(fg_sampler_run(s, 10, mode ? tb : ta, mode ? &pb : &pa, mode ? &nb : &na, err, sizeof err) == 0,
                    "%s", err);
            fg_sampler_destroy(s);
        }
        CHECK(na == 4 && nb == 4 && pb[1].take == 0 && pb[1].fallback && pb[1].distance == -1,
              "tie: exhaustive took take %zu", nb > 1 ? pb[1].take : 99);
        for (size_t i = 1; i < na && i < nb; i++)
            CHECK(pa[i].take == pb[i].take, "tie: patch %zu from take %zu indexed, %zu exhaustive", i, pa[i].take,
                  pb[i].take);
        CHECK(memcmp(ta, tb, sizeof ta) == 0, "tie: indexed and exhaustive outputs differ");
        free(pa);
        free(pb);
    }

    /* Errors. */
    CHECK(fg_sampler_create(&takes[3], 1, D, &o, &s, err, sizeof err) == FG_EINVAL, "short take accepted");
    CHECK(strcmp(err, "no take is as long as one patch (30 frames; the longest of 1 takes has 20)") == 0, "%s", err);
    char err2[FG_EMSG_LEN] = "";
    fg_sampler_opts bad = {30, 30, 0.1, 1, 0, 0};
    CHECK(fg_sampler_create(takes, NT, D, &bad, &s, err2, sizeof err2) == FG_EINVAL, "boundary == patch accepted");
    CHECK(strstr(err2, "boundary_frames (30) must be at least 1 and below patch_frames (30)") != NULL, "%s", err2);
    free(pl);
    free(out);
    free(out2);
    for (int t = 0; t < NT; t++) free(data[t]);
    TEST_DONE();
}
