/*
 * fuzz_bind.c — libFuzzer target over the binding reader (fg_bind_head):
 * the input is a binding file (JSON), applied to a fixed synthetic face (a
 * 21 x 27 grid with a nose).  Any crash, leak or sanitizer report is a
 * failure, and so is an accepted binding that breaks fg_bind's promises:
 * feature and marker vertices in range, finite marker positions, cut edges
 * between real vertices.
 */
#include "fg_bind.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 21
#define H 27
static float positions[3 * W * H];
static uint32_t indices[6 * (W - 1) * (H - 1)];

static void build_face(void) {
    for (int r = 0; r < H; r++)
        for (int c = 0; c < W; c++) {
            float x = -1 + 0.1f * c, y = -1.3f + 0.1f * r, *p = positions + 3 * (r * W + c);
            p[0] = x;
            p[1] = y;
            p[2] = 0.5f * (1 - x * x) + 0.3f * expf(-(x * x + y * y) / 0.1f);
        }
    size_t k = 0;
    for (int r = 0; r + 1 < H; r++)
        for (int c = 0; c + 1 < W; c++) {
            uint32_t a = (uint32_t)(r * W + c), b = a + 1, d = a + W, e = d + 1;
            uint32_t t[6] = {a, b, e, a, e, d};
            memcpy(indices + k, t, sizeof t);
            k += 6;
        }
}

/* Everything fg_bind allocates, freed after each input. */
typedef struct arena {
    void **p;
    size_t n, cap;
} arena;

static void *arena_alloc(void *ctx, size_t bytes) {
    arena *a = ctx;
    if (a->n == a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 256;
        void **p = realloc(a->p, cap * sizeof *p);
        if (!p) return NULL;
        a->p = p;
        a->cap = cap;
    }
    void *m = calloc(1, bytes ? bytes : 1);
    if (m) a->p[a->n++] = m;
    return m;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static int built;
    if (!built++) build_face();
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = 0;
    const size_t V = W * H, T = 2 * (W - 1) * (H - 1);
    fg_bind_input in = {V, positions, NULL, NULL, T, indices, "fuzz", NULL};
    fg_mesh m;
    memset(&m, 0, sizeof m);
    arena a = {NULL, 0, 0};
    char err[600] = "";
    int rc = fg_bind_head(&in, "fuzz.json", text, &m, arena_alloc, &a, err, sizeof err);
    if (getenv("FG_FUZZ_VERBOSE")) fprintf(stderr, "%s\n", rc ? err : "bound");
    if (rc == FG_OK) {
        for (int i = 0; i < FG_FP_COUNT; i++)
            if (m.feature_vertex[i] >= V) abort();
        for (size_t k = 0; k < m.marker_count; k++)
            if (m.marker_vertex[k] >= V || !isfinite(m.marker_pos[3 * k]) || !isfinite(m.marker_pos[3 * k + 1]) ||
                !isfinite(m.marker_pos[3 * k + 2]))
                abort();
        for (size_t e = 0; e < 2 * m.cut_edge_count; e++)
            if (m.cut_edges[e] >= V) abort();
    } else if (!err[0]) {
        abort();
    }
    for (size_t i = 0; i < a.n; i++) free(a.p[i]);
    free(a.p);
    free(text);
    return 0;
}
