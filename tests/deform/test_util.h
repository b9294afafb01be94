/* Shared helpers of the deform tests: an arena for fg_bind's allocations
 * and loading a MediaPipe head (with fg_check.h's checks). */
#ifndef FG_DEFORM_TEST_UTIL_H
#define FG_DEFORM_TEST_UTIL_H
#include <facegraph/plugin.h>

#include "fg_bind.h"
#include "default_head_mesh.h"
#include "fg_gltf.h"
#include "fg_check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Relative closeness with an absolute floor for values near zero. */
static inline int rel_close(double a, double b, double rel, double abs_floor) {
    return fabs(a - b) <= rel * fmax(fabs(a), fabs(b)) + abs_floor;
}

typedef struct arena {
    void **p;
    size_t n, cap;
} arena;

static inline void *arena_alloc(void *ctx, size_t bytes) {
    arena *a = ctx;
    if (a->n == a->cap) {
        size_t nc = a->cap ? 2 * a->cap : 64;
        void **np = realloc(a->p, nc * sizeof *np);
        if (!np) return NULL;
        a->p = np;
        a->cap = nc;
    }
    void *m = calloc(1, bytes ? bytes : 1);
    if (m) a->p[a->n++] = m;
    return m;
}

static inline void arena_free(arena *a) {
    for (size_t i = 0; i < a->n; i++) free(a->p[i]);
    free(a->p);
    memset(a, 0, sizeof *a);
}

static inline char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* glTF file + binding text → bound fg_mesh (arrays in *a).  Returns the
 * fg_bind status; err gets the message. */
static inline int bind_text(const char *gltf, const char *binding_name, const char *text, fg_mesh *m, arena *a,
                            char *err, size_t n) {
    fg_gltf_mesh g;
    int rc = fg_gltf_read(gltf, &g, err, n);
    if (rc) return rc;
    fg_bind_input in = {g.vertex_count, g.positions, g.normals, g.uvs, g.triangle_count, g.indices, g.name, g.colors};
    memset(m, 0, sizeof *m);
    rc = fg_bind_head(&in, binding_name, text, m, arena_alloc, a, err, n);
    fg_gltf_mesh_free(&g);
    return rc;
}

static inline int bind_files(const char *gltf, const char *binding, fg_mesh *m, arena *a, char *err, size_t n) {
    char *text = slurp(binding);
    if (!text) {
        snprintf(err, n, "cannot read %s", binding);
        return -3;
    }
    int rc = bind_text(gltf, binding, text, m, a, err, n);
    free(text);
    return rc;
}

#endif
