/* The deformer's cache in one process: what was stored or read last is
 * given back from memory, as a copy of its own, for its key and sizes
 * only; other keys, sizes or folders go to the disk. */
#define _GNU_SOURCE
#include "fg_check.h"
#include "fg_deform_cache.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* V = 3 vertices, K = 2 markers, 4 weights. */
static fg_deform_weights sample_weights(void) {
    fg_deform_weights w = {.vertex_count = 3, .marker_count = 2, .c = 1.5, .p = 2.5, .radius = 30, .fade = 10};
    static const uint32_t row[] = {0, 2, 3, 4}, col[] = {0, 1, 1, 0};
    static const float ww[] = {0.5f, 0.25f, 1, 0.75f}, rel[] = {1, 0.5f, 1, 1}, dist[] = {3, 4, 5, 6},
                       phi[] = {1, 0.5f, 0};
    w.row = malloc(sizeof row), w.col = malloc(sizeof col), w.w = malloc(sizeof ww), w.rel = malloc(sizeof rel);
    w.dist = malloc(sizeof dist), w.phi = malloc(sizeof phi);
    memcpy(w.row, row, sizeof row), memcpy(w.col, col, sizeof col), memcpy(w.w, ww, sizeof ww);
    memcpy(w.rel, rel, sizeof rel), memcpy(w.dist, dist, sizeof dist), memcpy(w.phi, phi, sizeof phi);
    for (int i = 0; i < 9; i++) w.lin[i] = (float)i;
    return w;
}

static int same_weights(const fg_deform_weights *a, const fg_deform_weights *b) {
    size_t V = a->vertex_count, nnz = a->row[V];
    return a->vertex_count == b->vertex_count && a->marker_count == b->marker_count && a->c == b->c && a->p == b->p &&
           a->radius == b->radius && a->fade == b->fade && !memcmp(a->lin, b->lin, sizeof a->lin) &&
           !memcmp(a->row, b->row, (V + 1) * sizeof *a->row) && !memcmp(a->col, b->col, nnz * sizeof *a->col) &&
           !memcmp(a->w, b->w, nnz * sizeof *a->w) && !memcmp(a->rel, b->rel, nnz * sizeof *a->rel) &&
           !memcmp(a->dist, b->dist, nnz * sizeof *a->dist) && !memcmp(a->phi, b->phi, V * sizeof *a->phi);
}

static void remove_tree(const char *dir) {
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    CHECK(system(cmd) == 0, "%s", cmd);
}

static void test_weights(const char *dir, const char *other) {
    fg_deform_weights w = sample_weights(), got = {0}, again = {0}, none = {0};
    fg_deform_cache_store(dir, 7, &w);
    CHECK(fg_deform_cache_load(dir, 7, 3, 2, &got) == 0 && same_weights(&w, &got), "stored weights read back");
    CHECK(got.row != w.row && got.phi != w.phi, "the weights read back are a copy of their own");
    got.w[0] = 99, got.phi[1] = 99; /* the caller's to change */
    remove_tree(dir);               /* and the file gone: the copy in memory still answers */
    CHECK(fg_deform_cache_load(dir, 7, 3, 2, &again) == 0 && same_weights(&w, &again), "weights kept as stored");
    CHECK(fg_deform_cache_load(dir, 8, 3, 2, &none) != 0, "another key is not the kept one");
    CHECK(fg_deform_cache_load(dir, 7, 4, 2, &none) != 0, "other sizes are not the kept ones");
    CHECK(fg_deform_cache_load(other, 7, 3, 2, &none) != 0, "another folder is not the kept one");
    fg_deform_free(&w), fg_deform_free(&got), fg_deform_free(&again);
}

static void test_shapes(const char *dir, const char *other) {
    enum { V = 4, J = 2, NC = 3, NR = 2 };
    float shapes[J * 3 * V], coef[NC], got[J * 3 * V], gc[NC];
    int32_t region[NR] = {1, 0}, gr[NR];
    for (int i = 0; i < J * 3 * V; i++) shapes[i] = (float)i / 8;
    for (int i = 0; i < NC; i++) coef[i] = (float)(i + 1);
    fg_deform_shapes_store(dir, 11, V, J, shapes, NC, coef, NR, region);
    remove_tree(dir);
    memset(got, 0, sizeof got);
    CHECK(fg_deform_shapes_load(dir, 11, V, J, got, NC, gc, NR, gr) == 0 && !memcmp(got, shapes, sizeof got) &&
              !memcmp(gc, coef, sizeof gc) && !memcmp(gr, region, sizeof gr),
          "shapes kept as stored");
    CHECK(fg_deform_shapes_load(dir, 12, V, J, got, NC, gc, NR, gr) != 0, "another key is not the kept one");
    CHECK(fg_deform_shapes_load(dir, 11, V, J + 1, got, NC, gc, NR, gr) != 0, "other sizes are not the kept ones");
    CHECK(fg_deform_shapes_load(other, 11, V, J, got, NC, gc, NR, gr) != 0, "another folder is not the kept one");
    CHECK(fg_deform_shapes_load("", 11, V, J, got, NC, gc, NR, gr) != 0, "no folder, no cache");
    /* No coefficients or regions: the deformer passes NULL for them. */
    fg_deform_shapes_store(dir, 13, V, J, shapes, 0, NULL, 0, NULL);
    memset(got, 0, sizeof got);
    CHECK(fg_deform_shapes_load(dir, 13, V, J, got, 0, NULL, 0, NULL) == 0 && !memcmp(got, shapes, sizeof got),
          "shapes without coefficients kept as stored");
}

int main(void) {
    char dir[] = "/tmp/fg_deform_cache_XXXXXX", other[4200];
    REQUIRE(mkdtemp(dir) != NULL, "mkdtemp");
    snprintf(other, sizeof other, "%s-other", dir);
    test_weights(dir, other);
    test_shapes(dir, other);
    remove_tree(dir);
    TEST_DONE();
}
