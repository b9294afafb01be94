#define _XOPEN_SOURCE 700 /* IOV_MAX, fileno */
/* fg_gltf_write.c — the glTF writer of fg_gltf.h in C, so a plugin that
 * only writes glTF loads no C++ runtime.
 *
 * The JSON is written directly: the document is small and fixed in shape.
 * Numbers are printed so that they read back exactly.  A failure anywhere
 * jumps back to the entry point, which frees everything the writer owns. */
#include "fg_gltf.h"

#include <facegraph/plugin.h>
#include <fg_files.h>

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/uio.h>
#include <unistd.h>

/* glTF component types and buffer-view targets. */
enum { kU8 = 5121, kU16 = 5123, kU32 = 5125, kFloat = 5126 };
enum { kArrayBuffer = 34962, kElementBuffer = 34963 };

typedef struct accessor {
    int view; /* -1: no buffer view (zeros, unless sparse) */
    int ctype;
    size_t count;
    int comps;
    int bounds;
    double lo[4], hi[4];
    size_t sparse_count; /* > 0: sparse, with these views */
    int sparse_ctype, sparse_indices, sparse_values;
} accessor;

/* The binary buffer is a list of pieces, 4-byte aligned as accessors need,
 * that point at the caller's arrays wherever they hold the bytes as glTF
 * stores them; only what is converted (unit normals, clamped colours,
 * short indices, the listed values of a pruned target) is made here.  The
 * file is written straight from the pieces, with no copy of the whole. */
typedef struct piece {
    size_t offset, bytes;
    const unsigned char *data;
    int target; /* the buffer view's target, 0: none */
} piece;

/* The entries a sparse accessor lists: entry k of (ix, val) is vertex
 * ix[k] (k when ix is NULL), skipped when `pruned` and its value is zero. */
typedef struct listed {
    const uint32_t *ix;
    const float *val;
    size_t n;
    int pruned;
    size_t count;  /* entries listed */
    uint32_t last; /* the last one's vertex */
    uint64_t hash; /* FNV-1a of their vertices */
    int view;      /* its index view, once written */
} listed;

typedef struct strbuf {
    char *p;
    size_t len, cap;
} strbuf;

typedef struct writer {
    jmp_buf on_fail;
    int code;
    char msg[512];
    piece *views; /* one piece per buffer view */
    size_t view_count, view_cap;
    accessor *accessors;
    size_t accessor_count, accessor_cap;
    listed *index_lists; /* the sparse index views written so far */
    size_t list_count, list_cap;
    void **owned;
    size_t owned_count, owned_cap;
    size_t size; /* bytes of the binary buffer so far */
    strbuf json;
    struct iovec *out;
    size_t out_count, out_cap;
    /* Written as a rig and its clip: views from split_view on (the
     * animation's) are buffer 1, which starts at split_at of the whole. */
    int split;
    size_t split_view, split_at;
    /* The rig's part as this write makes it, for its memo; NULL once
     * handed to the memo (or when there is none to fill). */
    struct rig_part *fill;
} writer;

/* Target j's positions (normal = 0) or normal deltas as a rig memo knows
 * them: the arrays the scene gives, by address. */
typedef struct target_sig {
    const void *dense, *indices, *values;
    size_t count;
    int as_given;
} target_sig;

/* The accessors of everything but the animation. */
typedef struct mesh_accessors {
    int position, normal, uv, color, indices; /* -1: none */
    int *targets;                             /* J × (POSITION, NORMAL or -1) */
} mesh_accessors;

/* What the rig's part of a write came to, and what it was made from. */
typedef struct rig_part {
    size_t vertex_count, triangle_count, target_count;
    int has_normals, has_uvs, has_colors;
    unsigned char *inputs; /* the mesh arrays' values, one after the other */
    size_t input_bytes;
    target_sig *sigs;     /* 2 × J */
    unsigned char *bytes; /* the buffer up to the clip, `size` bytes     */
    size_t size;
    piece *views; /* into bytes */
    size_t view_count;
    accessor *accessors;
    size_t accessor_count;
    mesh_accessors m;
    char *accessors_json, *views_json; /* their items, comma-separated */
    size_t accessors_json_len, views_json_len;
} rig_part;

struct fg_gltf_rig_memo {
    pthread_mutex_t lock;
    rig_part *part; /* NULL until a write fills it; then never changed */
    size_t uses;    /* writes that took it */
};

static _Noreturn void fail(writer *w, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(w->msg, sizeof w->msg, fmt, ap);
    va_end(ap);
    w->code = code;
    longjmp(w->on_fail, 1);
}

/* Room for n more elements of `elem` bytes in *arr (count used, *cap). */
static void *reserve(writer *w, void *arr, size_t count, size_t *cap, size_t n, size_t elem) {
    if (count + n <= *cap) return arr;
    size_t c = *cap ? *cap : 8;
    while (c < count + n) {
        if (c > SIZE_MAX / 2 / elem) fail(w, FG_ENOMEM, "out of memory");
        c *= 2;
    }
    void *p = realloc(arr, c * elem);
    if (!p) fail(w, FG_ENOMEM, "out of memory");
    *cap = c;
    return p;
}

#define PUSH(w, arr, count, cap, value)                                 \
    do {                                                                \
        (arr) = reserve((w), (arr), (count), &(cap), 1, sizeof *(arr)); \
        (arr)[(count)++] = (value);                                     \
    } while (0)

/* n bytes of this writer's, not zeroed. */
static void *scratch(writer *w, size_t n) {
    w->owned = reserve(w, w->owned, w->owned_count, &w->owned_cap, 1, sizeof *w->owned);
    void *p = malloc(n ? n : 1);
    if (!p) fail(w, FG_ENOMEM, "out of memory");
    w->owned[w->owned_count++] = p;
    return p;
}

/* ---- JSON text ------------------------------------------------------- */

static void put(writer *w, const char *s, size_t n) {
    strbuf *b = &w->json;
    b->p = reserve(w, b->p, b->len, &b->cap, n + 1, 1);
    memcpy(b->p + b->len, s, n);
    b->len += n;
    b->p[b->len] = 0;
}

static void puts_(writer *w, const char *s) { put(w, s, strlen(s)); }

/* Short printf-formatted text (numbers, keys), never cut. */
static void putf(writer *w, const char *fmt, ...) {
    char b[256];
    va_list ap;
    va_start(ap, fmt);
    const int n = vsnprintf(b, sizeof b, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= sizeof b) fail(w, FG_EINTERNAL, "glTF writer failed");
    put(w, b, (size_t)n);
}

/* The shortest of 15..17 significant digits that reads back as x. */
static void put_num(writer *w, double x) {
    char b[32];
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(b, sizeof b, "%.*g", digits, x);
        if (strtod(b, NULL) == x) break;
    }
    puts_(w, b);
}

static void put_vec(writer *w, const double *x, int n) {
    puts_(w, "[");
    for (int i = 0; i < n; i++) {
        if (i) puts_(w, ",");
        put_num(w, x[i]);
    }
    puts_(w, "]");
}

/* Names are JSON strings: valid UTF-8, with quotes, backslashes and control
 * characters escaped. */
static int valid_utf8(const char *s) {
    const size_t size = strlen(s);
    for (size_t i = 0; i < size;) {
        const unsigned char c = (unsigned char)s[i];
        const size_t tail = c < 0x80 ? 0 : (c & 0xe0) == 0xc0 ? 1 : (c & 0xf0) == 0xe0 ? 2 : (c & 0xf8) == 0xf0 ? 3 : 4;
        if (tail == 4 || tail >= size - i) return 0;
        for (size_t k = 1; k <= tail; k++)
            if (((unsigned char)s[i + k] & 0xc0) != 0x80) return 0;
        i += tail + 1;
    }
    return 1;
}

static void check_name(writer *w, const char *s, const char *what) {
    if (!valid_utf8(s)) fail(w, FG_EINVAL, "%s \"%s\" is not valid UTF-8", what, s);
}

static void put_quoted(writer *w, const char *s) {
    puts_(w, "\"");
    for (; *s; s++) {
        const unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            char e[2] = {'\\', (char)c};
            put(w, e, 2);
        } else if (c < 0x20) {
            putf(w, "\\u%04x", c);
        } else {
            put(w, (const char *)&c, 1);
        }
    }
    puts_(w, "\"");
}

/* ---- binary buffer and accessors -------------------------------------- */

/* Sparse indices: the smallest unsigned type that holds `max`. */
static int sparse_index_type(uint32_t max) { return max <= 0xffu ? kU8 : max <= 0xffffu ? kU16 : kU32; }

/* Triangle indices: unsigned short or int (glTF reserves each type's
 * largest value for primitive restart; bytes are legal but poorly
 * supported). */
static int triangle_index_type(uint32_t max) { return max < 0xffffu ? kU16 : kU32; }

static size_t component_bytes(int ctype) { return ctype == kU8 ? 1 : ctype == kU16 ? 2 : 4; }

static void store_index(unsigned char *d, int ctype, uint32_t v) {
    if (ctype == kU8) {
        *d = (unsigned char)v;
    } else if (ctype == kU16) {
        const uint16_t u = (uint16_t)v;
        memcpy(d, &u, 2);
    } else {
        memcpy(d, &v, 4);
    }
}

static const char *type_name(int comps) {
    static const char *const names[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    return names[comps];
}

/* Whether a target moves the vertex with these values (any one non-zero). */
static int moves(const float *v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

static accessor new_accessor(size_t count, int comps) {
    accessor a = {.view = -1, .ctype = kFloat, .count = count, .comps = comps, .sparse_ctype = kU32};
    a.sparse_indices = a.sparse_values = -1;
    return a;
}

static int add_view(writer *w, size_t bytes, int target, const void *data) {
    w->size = (w->size + 3) & ~(size_t)3;
    const piece p = {w->size, bytes, data, target};
    PUSH(w, w->views, w->view_count, w->view_cap, p);
    w->size += bytes;
    return (int)w->view_count - 1;
}

static int add_accessor(writer *w, const accessor *a) {
    PUSH(w, w->accessors, w->accessor_count, w->accessor_cap, *a);
    return (int)w->accessor_count - 1;
}

/* A float accessor of `count` elements of `comps` components; min/max when
 * asked (POSITION and animation inputs require them). */
static int add_floats(writer *w, const float *data, size_t count, int comps, int bounds, int target) {
    accessor a = new_accessor(count, comps);
    a.view = add_view(w, count * comps * sizeof(float), target, data);
    if (bounds && count) {
        a.bounds = 1;
        float lo[4], hi[4];
        for (int c = 0; c < comps; c++) lo[c] = hi[c] = data[c];
        for (size_t i = 1; i < count; i++)
            for (int c = 0; c < comps; c++) {
                const float x = data[i * comps + c];
                lo[c] = x < lo[c] ? x : lo[c];
                hi[c] = x > hi[c] ? x : hi[c];
            }
        for (int c = 0; c < comps; c++) a.lo[c] = lo[c], a.hi[c] = hi[c];
    }
    return add_accessor(w, &a);
}

static listed new_listed(const uint32_t *ix, const float *val, size_t n, int pruned) {
    listed l = {.ix = ix, .val = val, .n = n, .pruned = pruned, .view = -1};
    return l;
}

static int lists(const listed *l, size_t k) { return !l->pruned || moves(l->val + 3 * k); }
static uint32_t vertex_of(const listed *l, size_t k) { return l->ix ? l->ix[k] : (uint32_t)k; }

/* The next listed entry from k on (n: none). */
static size_t next_listed(const listed *l, size_t k) {
    while (k < l->n && !lists(l, k)) k++;
    return k;
}

static void summarise(listed *l) {
    l->hash = 14695981039346656037ull;
    for (size_t k = next_listed(l, 0); k < l->n; k = next_listed(l, k + 1)) {
        l->count++;
        l->last = vertex_of(l, k);
        l->hash = (l->hash ^ l->last) * 1099511628211ull;
    }
}

static int same_vertices(const listed *a, const listed *b) {
    if (a->count != b->count || a->hash != b->hash) return 0;
    if (a->ix && a->ix == b->ix && a->count == a->n && b->count == b->n) return 1; /* the same array, all listed */
    for (size_t i = next_listed(a, 0), k = next_listed(b, 0); i < a->n;
         i = next_listed(a, i + 1), k = next_listed(b, k + 1))
        if (vertex_of(a, i) != vertex_of(b, k)) return 0;
    return 1;
}

/* Summarise l, or copy the summary of a list written earlier that lists
 * every vertex of the same index array: targets of one region share it,
 * and hashing it again for each would cost a pass over it per target. */
static void summarise_shared(const writer *w, listed *l) {
    for (size_t i = 0; l->ix && !l->pruned && i < w->list_count; i++) {
        const listed *e = &w->index_lists[i];
        if (e->ix == l->ix && e->n == l->n && !e->pruned) {
            l->count = e->count, l->last = e->last, l->hash = e->hash;
            return;
        }
    }
    summarise(l);
}

/* The index view of a sparse list written earlier with the same vertices, or -1. */
static int written(const writer *w, const listed *l) {
    for (size_t i = 0; i < w->list_count; i++)
        if (same_vertices(&w->index_lists[i], l)) return w->index_lists[i].view;
    return -1;
}

/* A morph target's VEC3 floats over `count` vertices, n of them given at
 * ix (increasing; NULL: all) with values val (n × 3).  Written sparse when
 * that pays, dense otherwise, and with no data at all when nothing moves
 * (an accessor without a buffer view is zeros).  A sparse one shares the
 * index list of an earlier target that lists the same vertices (a region's
 * shapes move the same ones); given vertices whose values are zero are left
 * out unless keeping them lets it share, or costs less than the indices a
 * later target could share.  min/max cover every vertex, the unlisted
 * ones' zeros too. */
static int target_floats(writer *w, const uint32_t *ix, const float *val, size_t n, size_t count, int bounds,
                         int as_given) {
    accessor a = new_accessor(count, 3);
    a.bounds = bounds;
    if (bounds) { /* in floats, as the values are: the same bounds, and cheaper */
        float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        for (size_t k = 0; k < n; k++)
            for (int c = 0; c < 3; c++) {
                const float x = val[3 * k + c];
                lo[c] = x < lo[c] ? x : lo[c];
                hi[c] = hi[c] < x ? x : hi[c];
            }
        for (int c = 0; c < 3; c++) a.lo[c] = lo[c], a.hi[c] = hi[c];
    }
    listed moved = new_listed(ix, val, n, !(as_given && ix)), given = new_listed(ix, val, n, 0);
    summarise_shared(w, &moved);
    if (moved.count == 0) return add_accessor(w, &a);
    if (!fg_gltf_sparse_pays(moved.count, count)) {
        const void *dense = val; /* as given when it lists every vertex */
        if (n < count) {
            unsigned char *d = scratch(w, 12 * count);
            memset(d, 0, 12 * count);
            for (size_t k = 0; k < n; k++) memcpy(d + 12 * (size_t)ix[k], val + 3 * k, 12);
            dense = d;
        }
        a.view = add_view(w, 12 * count, kArrayBuffer, dense);
        return add_accessor(w, &a);
    }
    if (moved.pruned) summarise_shared(w, &given);
    else given = moved; /* as given: the same list, scanned once (indices only) */
    listed l = moved;
    int shared = ix ? written(w, &given) : -1;
    if (shared >= 0) l = given;
    else if ((shared = written(w, &moved)) < 0 && ix && (given.count - moved.count) * 12 <= given.count * 2)
        l = given; /* its zeros cost no more than the indices a later target may share */
    const int ctype = sparse_index_type(l.last);
    const size_t isz = component_bytes(ctype);
    l.view = shared;
    if (l.view < 0) {
        const void *indices = ix;
        if (!ix || ctype != kU32 || l.count < n) {
            unsigned char *d = scratch(w, l.count * isz);
            for (size_t k = next_listed(&l, 0), i = 0; k < n; k = next_listed(&l, k + 1), i++)
                store_index(d + i * isz, ctype, vertex_of(&l, k));
            indices = d;
        }
        l.view = add_view(w, l.count * isz, 0, indices);
        PUSH(w, w->index_lists, w->list_count, w->list_cap, l);
    }
    const void *values = val;
    if (l.count < n) {
        unsigned char *d = scratch(w, 12 * l.count);
        for (size_t k = next_listed(&l, 0), i = 0; k < n; k = next_listed(&l, k + 1), i++)
            memcpy(d + 12 * i, val + 3 * k, 12);
        values = d;
    }
    a.sparse_count = l.count;
    a.sparse_ctype = ctype;
    a.sparse_indices = l.view;
    a.sparse_values = add_view(w, 12 * l.count, 0, values);
    return add_accessor(w, &a);
}

/* The triangle indices, in the smallest type that holds them. */
static int add_indices(writer *w, const uint32_t *idx, size_t n, size_t vertex_count) {
    const int ctype = triangle_index_type((uint32_t)(vertex_count - 1));
    const size_t isz = component_bytes(ctype);
    accessor a = new_accessor(n, 1);
    a.ctype = ctype;
    const void *data = idx;
    if (ctype != kU32) {
        unsigned char *d = scratch(w, n * isz);
        for (size_t i = 0; i < n; i++) store_index(d + isz * i, ctype, idx[i]);
        data = d;
    }
    a.view = add_view(w, n * isz, kElementBuffer, data);
    return add_accessor(w, &a);
}

/* Text of w->json from `at` on, as a string of its own, or NULL (out of
 * memory: the memo is then not filled). */
static char *json_since(const writer *w, size_t at, size_t *len) {
    *len = w->json.len - at;
    char *t = malloc(*len + 1);
    if (t) memcpy(t, w->json.p + at, *len), t[*len] = 0;
    return t;
}

static void put_accessor(writer *w, size_t i) {
    const accessor *a = &w->accessors[i];
    puts_(w, i ? ",{" : "{");
    if (a->view >= 0) putf(w, "\"bufferView\":%d,", a->view);
    putf(w, "\"componentType\":%d,\"count\":%zu,\"type\":\"%s\"", a->ctype, a->count, type_name(a->comps));
    if (a->bounds) {
        puts_(w, ",\"min\":");
        put_vec(w, a->lo, a->comps);
        puts_(w, ",\"max\":");
        put_vec(w, a->hi, a->comps);
    }
    if (a->sparse_count) {
        putf(w, ",\"sparse\":{\"count\":%zu,\"indices\":{\"bufferView\":%d,", a->sparse_count, a->sparse_indices);
        putf(w, "\"componentType\":%d},\"values\":{\"bufferView\":%d}}", a->sparse_ctype, a->sparse_values);
    }
    puts_(w, "}");
}

/* The accessors; the rig's from its memo (kept), or kept for it (w->fill). */
static void put_accessors(writer *w, const rig_part *kept) {
    puts_(w, "[");
    size_t i = 0;
    if (kept) put(w, kept->accessors_json, kept->accessors_json_len), i = kept->accessor_count;
    const size_t at = w->json.len;
    for (; i < w->accessor_count; i++) {
        put_accessor(w, i);
        if (w->fill && i + 1 == w->fill->accessor_count)
            w->fill->accessors_json = json_since(w, at, &w->fill->accessors_json_len);
    }
    puts_(w, "]");
}

static void put_view(writer *w, size_t i) {
    const piece *v = &w->views[i];
    const int second = w->split && i >= w->split_view;
    putf(w, "%s{\"buffer\":%d,\"byteOffset\":%zu,\"byteLength\":%zu", i ? "," : "", second,
         v->offset - (second ? w->split_at : 0), v->bytes);
    if (v->target) putf(w, ",\"target\":%d", v->target);
    puts_(w, "}");
}

static void put_views(writer *w, const rig_part *kept) {
    puts_(w, "[");
    size_t i = 0;
    if (kept) put(w, kept->views_json, kept->views_json_len), i = kept->view_count;
    const size_t at = w->json.len;
    for (; i < w->view_count; i++) {
        put_view(w, i);
        if (w->fill && i + 1 == w->fill->view_count) w->fill->views_json = json_since(w, at, &w->fill->views_json_len);
    }
    puts_(w, "]");
}

/* ---- checks ----------------------------------------------------------- */

static void check_finite(writer *w, const float *p, size_t n, const char *what) {
    for (size_t i = 0; i < n; i++)
        if (!isfinite(p[i])) fail(w, FG_EINVAL, "%s[%zu] is not finite", what, i);
}

/* Target j's positions (normals: its normal deltas) as given: dense, or
 * sparse, or neither (NULL both). */
static void target_of(const fg_gltf_scene *s, size_t j, int normal, const float **dense,
                      const fg_gltf_sparse **sparse) {
    const float *const *d = normal ? s->target_normals : s->targets;
    const fg_gltf_sparse *sp = normal ? s->sparse_normals : s->sparse_targets;
    *dense = d ? d[j] : NULL;
    *sparse = !*dense && sp ? &sp[j] : NULL;
}

static int has_target(const fg_gltf_scene *s, size_t j, int normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    return dense || sp;
}

/* A target's values are finite, and a sparse one's indices increasing
 * vertex numbers (as a sparse accessor requires); messages index the dense
 * V × 3 array either way. */
static void check_target(writer *w, const fg_gltf_scene *s, size_t j, int normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    char what[48];
    snprintf(what, sizeof what, "%s[%zu]", normal ? "target_normals" : "targets", j);
    const size_t V = s->vertex_count;
    if (dense) {
        check_finite(w, dense, 3 * V, what);
        return;
    }
    if (!sp) return;
    if (sp->count && (!sp->indices || !sp->values)) fail(w, FG_EINVAL, "%s: sparse without data", what);
    for (size_t k = 0; k < sp->count; k++) {
        const uint32_t v = sp->indices[k];
        if (v >= V || (k && v <= sp->indices[k - 1]))
            fail(w, FG_EINVAL, "%s: sparse index %zu (vertex %u) is not increasing below %zu", what, k, v, V);
        for (int c = 0; c < 3; c++)
            if (!isfinite(sp->values[3 * k + c])) fail(w, FG_EINVAL, "%s[%zu] is not finite", what, 3 * (size_t)v + c);
    }
}

/* The scene's values are writable.  `rig_checked`: its mesh and targets
 * are those of a rig memo's part, checked when that was made. */
static void check_scene(writer *w, const fg_gltf_scene *s, int rig_checked) {
    const size_t V = s->vertex_count, T = s->triangle_count, J = s->target_count;
    if (V == 0 || !s->positions) fail(w, FG_EINVAL, "the mesh has no vertices");
    if (T == 0 || !s->indices) fail(w, FG_EINVAL, "the mesh has no triangles");
    if (V > UINT32_MAX / 3 || T > SIZE_MAX / 12) fail(w, FG_EINVAL, "the mesh is too large");
    for (size_t i = 0; !rig_checked && i < 3 * T; i++)
        if (s->indices[i] >= V) fail(w, FG_EINVAL, "triangle %zu uses vertex %u of %zu", i / 3, s->indices[i], V);
    if (!rig_checked) check_finite(w, s->positions, 3 * V, "positions");
    if (s->uvs && !rig_checked) check_finite(w, s->uvs, 2 * V, "uvs");
    if (!(s->node_scale >= 0) || !isfinite(s->node_scale)) fail(w, FG_EINVAL, "bad node scale %g", s->node_scale);
    if (s->pose_rotation && (s->frames == 0 || !(s->fps > 0) || !isfinite(s->fps)))
        fail(w, FG_EINVAL, "a head pose needs frames at a positive frame rate");
    if (s->pose_rotation) {
        if (!s->pose_translation) fail(w, FG_EINVAL, "a head pose without translation");
        check_finite(w, s->pose_rotation, 4 * s->frames, "pose rotation");
        check_finite(w, s->pose_translation, 3 * s->frames, "pose translation");
    }
    if (!J) return;
    if ((!s->targets && !s->sparse_targets) || !s->weights) fail(w, FG_EINVAL, "morph targets without data");
    if (s->frames == 0) fail(w, FG_EINVAL, "the motion has no frames (zero-length clip)");
    if (!(s->fps > 0) || !isfinite(s->fps)) fail(w, FG_EINVAL, "bad frame rate %g", s->fps);
    for (size_t j = 0; !rig_checked && j < J; j++) {
        if (!has_target(s, j, 0)) fail(w, FG_EINVAL, "morph target %zu has no data", j);
        check_target(w, s, j, 0);
        check_target(w, s, j, 1);
    }
    check_finite(w, s->weights, s->frames * J, "weights");
}

/* ---- the rig memo ----------------------------------------------------- */

static target_sig sig_of(const fg_gltf_scene *s, size_t j, int normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    target_sig g = {dense, NULL, NULL, 0, 0};
    if (!dense && sp) g.indices = sp->indices, g.values = sp->values, g.count = sp->count, g.as_given = sp->as_given;
    return g;
}

static int same_sig(const target_sig *a, const target_sig *b) {
    return a->dense == b->dense && a->indices == b->indices && a->values == b->values && a->count == b->count &&
           a->as_given == b->as_given;
}

/* The mesh arrays a rig's part is made from, as (data, bytes); the count. */
static size_t mesh_inputs(const fg_gltf_scene *s, const void *data[5], size_t bytes[5]) {
    const size_t V = s->vertex_count;
    size_t n = 0;
    data[n] = s->positions, bytes[n++] = 12 * V;
    if (s->normals) data[n] = s->normals, bytes[n++] = 12 * V;
    if (s->uvs) data[n] = s->uvs, bytes[n++] = 8 * V;
    if (s->colors) data[n] = s->colors, bytes[n++] = 12 * V;
    data[n] = s->indices, bytes[n++] = 12 * s->triangle_count;
    return n;
}

static void rig_part_free(rig_part *p) {
    if (!p) return;
    free(p->inputs);
    free(p->sigs);
    free(p->bytes);
    free(p->views);
    free(p->accessors);
    free(p->m.targets);
    free(p->accessors_json);
    free(p->views_json);
    free(p);
}

static rig_part *memo_part(fg_gltf_rig_memo *memo) {
    pthread_mutex_lock(&memo->lock);
    rig_part *p = memo->part;
    pthread_mutex_unlock(&memo->lock);
    return p;
}

/* The part of s's memo when it was made from what s holds, or NULL: the
 * same mesh values (compared: ~1 MB for a head, far less than remaking
 * it) and the same target arrays. */
static const rig_part *kept_part(const fg_gltf_scene *s) {
    const rig_part *p = s->rig_memo ? memo_part(s->rig_memo) : NULL;
    if (!p || p->vertex_count != s->vertex_count || p->triangle_count != s->triangle_count ||
        p->target_count != s->target_count || p->has_normals != (s->normals != NULL) ||
        p->has_uvs != (s->uvs != NULL) || p->has_colors != (s->colors != NULL))
        return NULL;
    for (size_t j = 0; j < 2 * p->target_count; j++) {
        const target_sig g = sig_of(s, j / 2, (int)(j % 2));
        if (!same_sig(&g, &p->sigs[j])) return NULL;
    }
    const void *data[5];
    size_t bytes[5];
    const size_t n = mesh_inputs(s, data, bytes);
    for (size_t i = 0, at = 0; i < n; at += bytes[i++])
        if (at + bytes[i] > p->input_bytes || memcmp(p->inputs + at, data[i], bytes[i])) return NULL;
    pthread_mutex_lock(&s->rig_memo->lock);
    s->rig_memo->uses++;
    pthread_mutex_unlock(&s->rig_memo->lock);
    return p;
}

/* ---- the document ----------------------------------------------------- */

/* Target j's POSITION (or NORMAL) accessor.  min/max only for POSITION,
 * where glTF requires them. */
static int target_accessor(writer *w, const fg_gltf_scene *s, size_t j, int normal) {
    const float *dense;
    const fg_gltf_sparse *sp;
    target_of(s, j, normal, &dense, &sp);
    const size_t V = s->vertex_count;
    if (dense) return target_floats(w, NULL, dense, V, V, !normal, 0);
    return target_floats(w, sp->indices, sp->values, sp->count, V, !normal, sp->as_given);
}

/* The accessors of the animation: one LINEAR key per frame at time f / fps
 * for the weights and, with a pose, the node's rotation and translation, so
 * a viewer moves the head exactly as the renderer does (LINEAR slerps
 * between keys; at the keys it is exact). */
typedef struct anim_accessors {
    int input, weights, rotation, translation; /* -1: none */
} anim_accessors;

static const char *target_name(const fg_gltf_scene *s, size_t j, char *fallback, size_t size) {
    snprintf(fallback, size, "target%zu", j);
    return s->target_names && s->target_names[j] ? s->target_names[j] : fallback;
}

static void add_mesh(writer *w, const fg_gltf_scene *s, mesh_accessors *m) {
    const size_t V = s->vertex_count, J = s->target_count;
    m->position = add_floats(w, s->positions, V, 3, 1, kArrayBuffer);
    m->normal = m->uv = m->color = -1;
    if (s->normals) {
        /* The validator requires unit normals; a degenerate one becomes +z. */
        float *n = scratch(w, 12 * V);
        for (size_t i = 0; i < V; i++) {
            const float *v = s->normals + 3 * i;
            float *u = n + 3 * i;
            const double l = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
            u[0] = u[1] = 0, u[2] = 1;
            if (l > 1e-12 && isfinite(l))
                for (int c = 0; c < 3; c++) u[c] = (float)(v[c] / l);
        }
        m->normal = add_floats(w, n, V, 3, 0, kArrayBuffer);
    }
    if (s->uvs) m->uv = add_floats(w, s->uvs, V, 2, 0, kArrayBuffer);
    if (s->colors) {
        float *c = scratch(w, 12 * V);
        for (size_t i = 0; i < 3 * V; i++) {
            const float x = s->colors[i];
            c[i] = isfinite(x) ? fminf(1.f, fmaxf(0.f, x)) : 0.f;
        }
        m->color = add_floats(w, c, V, 3, 0, kArrayBuffer);
    }
    m->indices = add_indices(w, s->indices, 3 * s->triangle_count, V);
    m->targets = scratch(w, (2 * J + 1) * sizeof(int));
    for (size_t j = 0; j < J; j++) {
        m->targets[2 * j] = target_accessor(w, s, j, 0);
        m->targets[2 * j + 1] = s->normals && has_target(s, j, 1) ? target_accessor(w, s, j, 1) : -1;
        char fallback[32];
        check_name(w, target_name(s, j, fallback, sizeof fallback), "a target name");
    }
}

/* add_mesh's accessors and views as a rig memo's part holds them. */
static void restore_mesh(writer *w, const fg_gltf_scene *s, const rig_part *p, mesh_accessors *m) {
    for (size_t i = 0; i < p->view_count; i++) PUSH(w, w->views, w->view_count, w->view_cap, p->views[i]);
    for (size_t i = 0; i < p->accessor_count; i++)
        PUSH(w, w->accessors, w->accessor_count, w->accessor_cap, p->accessors[i]);
    w->size = p->size;
    *m = p->m;
    for (size_t j = 0; j < s->target_count; j++) {
        char fallback[32];
        check_name(w, target_name(s, j, fallback, sizeof fallback), "a target name");
    }
}

/* What add_mesh just made, and from what, as the part for s's memo
 * (w->fill; its JSON is added as it is printed).  Out of memory, there is
 * none: the write goes on without. */
static void start_fill(writer *w, const fg_gltf_scene *s, const mesh_accessors *m) {
    const size_t J = s->target_count;
    rig_part *p = calloc(1, sizeof *p);
    if (!p) return;
    p->vertex_count = s->vertex_count, p->triangle_count = s->triangle_count, p->target_count = J;
    p->has_normals = s->normals != NULL, p->has_uvs = s->uvs != NULL, p->has_colors = s->colors != NULL;
    const void *data[5];
    size_t bytes[5];
    const size_t n = mesh_inputs(s, data, bytes);
    for (size_t i = 0; i < n; i++) p->input_bytes += bytes[i];
    p->inputs = malloc(p->input_bytes);
    p->sigs = malloc((2 * J + 1) * sizeof *p->sigs);
    p->size = w->size;
    p->bytes = calloc(p->size + 1, 1); /* the gaps between views are zeros */
    p->view_count = w->view_count;
    p->views = malloc((p->view_count + 1) * sizeof *p->views);
    p->accessor_count = w->accessor_count;
    p->accessors = malloc((p->accessor_count + 1) * sizeof *p->accessors);
    p->m = *m;
    p->m.targets = malloc((2 * J + 1) * sizeof *p->m.targets);
    if (!p->inputs || !p->sigs || !p->bytes || !p->views || !p->accessors || !p->m.targets) {
        rig_part_free(p);
        return;
    }
    for (size_t i = 0, at = 0; i < n; at += bytes[i++]) memcpy(p->inputs + at, data[i], bytes[i]);
    for (size_t j = 0; j < 2 * J; j++) p->sigs[j] = sig_of(s, j / 2, (int)(j % 2));
    for (size_t i = 0; i < p->view_count; i++) {
        piece v = w->views[i];
        if (v.bytes) memcpy(p->bytes + v.offset, v.data, v.bytes);
        v.data = p->bytes + v.offset;
        p->views[i] = v;
    }
    memcpy(p->accessors, w->accessors, p->accessor_count * sizeof *p->accessors);
    memcpy(p->m.targets, m->targets, 2 * J * sizeof *p->m.targets);
    w->fill = p;
}

/* Hand w->fill to s's memo when it is whole and the memo still empty. */
static void finish_fill(writer *w, const fg_gltf_scene *s) {
    rig_part *p = w->fill;
    if (!p || !p->accessors_json || !p->views_json) return;
    pthread_mutex_lock(&s->rig_memo->lock);
    if (!s->rig_memo->part) s->rig_memo->part = p, w->fill = NULL;
    pthread_mutex_unlock(&s->rig_memo->lock);
}

fg_gltf_rig_memo *fg_gltf_rig_memo_new(void) {
    fg_gltf_rig_memo *m = calloc(1, sizeof *m);
    if (m && pthread_mutex_init(&m->lock, NULL)) {
        free(m);
        return NULL;
    }
    return m;
}

void fg_gltf_rig_memo_free(fg_gltf_rig_memo *m) {
    if (!m) return;
    rig_part_free(m->part);
    pthread_mutex_destroy(&m->lock);
    free(m);
}

size_t fg_gltf_rig_memo_uses(fg_gltf_rig_memo *m) {
    if (!m) return 0;
    pthread_mutex_lock(&m->lock);
    const size_t n = m->uses;
    pthread_mutex_unlock(&m->lock);
    return n;
}

static void add_animation(writer *w, const fg_gltf_scene *s, anim_accessors *an) {
    const size_t F = s->frames, J = s->target_count;
    float *times = scratch(w, F * sizeof(float));
    for (size_t f = 0; f < F; f++) times[f] = (float)((double)f / s->fps);
    for (size_t f = 1; f < F; f++)
        if (!(times[f] > times[f - 1]))
            fail(w, FG_EINVAL, "%zu frames at %g fps do not give increasing float times", F, s->fps);
    an->input = add_floats(w, times, F, 1, 1, 0);
    an->weights = J ? add_floats(w, s->weights, F * J, 1, 0, 0) : -1;
    an->rotation = an->translation = -1;
    if (s->pose_rotation) {
        an->rotation = add_floats(w, s->pose_rotation, F, 4, 0, 0);
        an->translation = add_floats(w, s->pose_translation, F, 3, 0, 0);
    }
}

static void put_mesh(writer *w, const fg_gltf_scene *s, const mesh_accessors *m, const char *name) {
    const size_t J = s->target_count;
    puts_(w, "{\"name\":");
    put_quoted(w, name);
    putf(w, ",\"primitives\":[{\"attributes\":{\"POSITION\":%d", m->position);
    if (m->normal >= 0) putf(w, ",\"NORMAL\":%d", m->normal);
    if (m->uv >= 0) putf(w, ",\"TEXCOORD_0\":%d", m->uv);
    if (m->color >= 0) putf(w, ",\"COLOR_0\":%d", m->color);
    putf(w, "},\"indices\":%d,\"material\":0,\"mode\":4", m->indices);
    if (J) {
        puts_(w, ",\"targets\":[");
        for (size_t j = 0; j < J; j++) {
            putf(w, "%s{\"POSITION\":%d", j ? "," : "", m->targets[2 * j]);
            if (m->targets[2 * j + 1] >= 0) putf(w, ",\"NORMAL\":%d", m->targets[2 * j + 1]);
            puts_(w, "}");
        }
        puts_(w, "]");
    }
    puts_(w, "}]");
    if (J) {
        puts_(w, ",\"weights\":["); /* rest weights = frame 0 */
        for (size_t j = 0; j < J; j++) {
            if (j) puts_(w, ",");
            put_num(w, (double)s->weights[j]);
        }
        puts_(w, "],\"extras\":{\"targetNames\":[");
        for (size_t j = 0; j < J; j++) {
            char fallback[32];
            if (j) puts_(w, ",");
            put_quoted(w, target_name(s, j, fallback, sizeof fallback));
        }
        puts_(w, "]}");
    }
    puts_(w, "}");
}

static void put_animation(writer *w, const anim_accessors *an, const char *name) {
    static const char *const paths[3] = {"weights", "rotation", "translation"};
    const int outputs[3] = {an->weights, an->rotation, an->translation};
    puts_(w, ",\"animations\":[{\"name\":");
    put_quoted(w, name);
    puts_(w, ",\"samplers\":[");
    int n = 0;
    for (int i = 0; i < 3; i++)
        if (outputs[i] >= 0)
            putf(w, "%s{\"input\":%d,\"output\":%d,\"interpolation\":\"LINEAR\"}", n++ ? "," : "", an->input,
                 outputs[i]);
    puts_(w, "],\"channels\":[");
    n = 0;
    for (int i = 0; i < 3; i++)
        if (outputs[i] >= 0) {
            putf(w, "%s{\"sampler\":%d,", n ? "," : "", n);
            putf(w, "\"target\":{\"node\":0,\"path\":\"%s\"}}", paths[i]);
            n++;
        }
    puts_(w, "]}]");
}

/* The JSON up to the buffer, which the caller adds and closes the object. */
static void build(writer *w, const fg_gltf_scene *s) {
    const rig_part *kept = w->split ? kept_part(s) : NULL;
    check_scene(w, s, kept != NULL);
    const char *name = s->name && *s->name ? s->name : "face";
    check_name(w, name, "the mesh name");
    mesh_accessors m;
    if (kept) {
        restore_mesh(w, s, kept, &m);
    } else {
        add_mesh(w, s, &m);
        if (w->split && s->rig_memo && !memo_part(s->rig_memo)) start_fill(w, s, &m);
    }
    w->split_view = w->view_count;
    if (w->split) w->size = (w->size + 3) & ~(size_t)3; /* buffer 1 starts aligned */
    w->split_at = w->size;
    anim_accessors an = {-1, -1, -1, -1};
    const int animated = s->target_count || s->pose_rotation;
    if (animated) add_animation(w, s, &an);

    puts_(w, "{\"asset\":{\"generator\":\"facegraph fg.export.gltf/1\",\"version\":\"2.0\"},\"scene\":0,"
             "\"scenes\":[{\"name\":");
    put_quoted(w, name);
    puts_(w, ",\"nodes\":[0]}],\"nodes\":[{\"name\":");
    put_quoted(w, name);
    puts_(w, ",\"mesh\":0");
    if (s->node_scale > 0 && s->node_scale != 1) {
        const double k[3] = {s->node_scale, s->node_scale, s->node_scale};
        puts_(w, ",\"scale\":");
        put_vec(w, k, 3);
    }
    puts_(w, "}],\"meshes\":[");
    /* Vertex colours carry the look (skin, lips, eyes); the material only
     * makes the surface a matte dielectric instead of glTF's default metal. */
    put_mesh(w, s, &m, name);
    puts_(w, "],\"materials\":[{\"name\":\"skin\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,1,1,1],"
             "\"metallicFactor\":0,\"roughnessFactor\":0.6}}],\"accessors\":");
    put_accessors(w, kept);
    puts_(w, ",\"bufferViews\":");
    put_views(w, kept);
    if (animated) put_animation(w, &an, name);
    if (w->fill) finish_fill(w, s);
}

/* ---- the file --------------------------------------------------------- */

static void put_u32(unsigned char *d, uint32_t v) {
    for (int k = 0; k < 4; k++) d[k] = (unsigned char)(v >> (8 * k));
}

static void add_out(writer *w, const void *p, size_t n) {
    const struct iovec v = {(void *)p, n};
    PUSH(w, w->out, w->out_count, w->out_cap, v);
}

/* The buffer's bytes [from, to) as pieces, in place: the views that lie
 * there, and zeros in the gaps between them and after the last (alignment,
 * under 4 bytes each).  Returns the count, at most 2 × views + 1. */
static size_t buffer_pieces(writer *w, size_t from, size_t to, fg_gltf_piece **out) {
    static const unsigned char zeros[4] = {0, 0, 0, 0};
    fg_gltf_piece *pieces = *out = scratch(w, (2 * w->view_count + 1) * sizeof *pieces);
    size_t n = 0, at = from;
    for (size_t i = 0; i < w->view_count; i++) {
        const piece *p = &w->views[i];
        if (p->offset < from || p->offset + p->bytes > to) continue;
        if (p->offset > at) pieces[n++] = (fg_gltf_piece){zeros, p->offset - at};
        if (p->bytes) pieces[n++] = (fg_gltf_piece){p->data, p->bytes};
        at = p->offset + p->bytes;
    }
    if (to > at) pieces[n++] = (fg_gltf_piece){zeros, to - at};
    return n;
}

/* The buffer as pieces to write, the end padded with zeros to `padded`. */
static void add_buffer(writer *w, size_t padded) {
    fg_gltf_piece *pieces;
    const size_t n = buffer_pieces(w, 0, padded, &pieces);
    for (size_t i = 0; i < n; i++) add_out(w, pieces[i].data, pieces[i].size);
}

/* GLB (glTF 2.0 binary container): a 12-byte header, a JSON chunk padded
 * with spaces and a BIN chunk padded with zeros, lengths little-endian.
 * The headers are written into the JSON text's buffer around it. */
static void glb(writer *w) {
    putf(w, ",\"buffers\":[{\"byteLength\":%zu}]}", w->size);
    while (w->json.len % 4) puts_(w, " ");
    const size_t json = w->json.len, bin = (w->size + 3) & ~(size_t)3;
    const size_t total = 12 + 8 + json + 8 + bin;
    if (total > UINT32_MAX) fail(w, FG_EINVAL, "the file would exceed the 4 GB limit of .glb");
    unsigned char *h = scratch(w, 20 + json + 8);
    memcpy(h, "glTF", 4);
    put_u32(h + 4, 2);
    put_u32(h + 8, (uint32_t)total);
    put_u32(h + 12, (uint32_t)json);
    memcpy(h + 16, "JSON", 4);
    memcpy(h + 20, w->json.p, json);
    put_u32(h + 20 + json, (uint32_t)bin);
    memcpy(h + 24 + json, "BIN\0", 4);
    add_out(w, h, 20 + json + 8);
    add_buffer(w, bin);
}

/* The buffer's bytes [from, to) in one block (the pieces copied). */
static unsigned char *buffer_bytes(writer *w, size_t from, size_t to) {
    unsigned char *bin = scratch(w, to - from ? to - from : 1);
    fg_gltf_piece *pieces;
    const size_t n = buffer_pieces(w, from, to, &pieces);
    for (size_t i = 0, at = 0; i < n; at += pieces[i++].size) memcpy(bin + at, pieces[i].data, pieces[i].size);
    return bin;
}

/* A buffer of n bytes embedded as a base64 data URI. */
static void put_data_buffer(writer *w, const unsigned char *bin, size_t n) {
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    putf(w, "{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,", n);
    w->json.p = reserve(w, w->json.p, w->json.len, &w->json.cap, (n + 2) / 3 * 4 + 1, 1);
    for (size_t i = 0; i < n; i += 3) {
        const uint32_t v =
            (uint32_t)bin[i] << 16 | (i + 1 < n ? (uint32_t)bin[i + 1] << 8 : 0) | (i + 2 < n ? bin[i + 2] : 0);
        const char q[4] = {digits[v >> 18], digits[(v >> 12) & 63], i + 1 < n ? digits[(v >> 6) & 63] : '=',
                           i + 2 < n ? digits[v & 63] : '='};
        put(w, q, 4);
    }
    puts_(w, "\"}");
}

/* .gltf: the buffer embedded as a base64 data URI. */
static void gltf_text(writer *w) {
    puts_(w, ",\"buffers\":[");
    put_data_buffer(w, buffer_bytes(w, 0, w->size), w->size);
    puts_(w, "]}");
    add_out(w, w->json.p, w->json.len);
}

/* A URI reference for a relative path: everything but unreserved
 * characters and '/' percent-encoded. */
static void put_uri(writer *w, const char *path) {
    for (const unsigned char *c = (const unsigned char *)path; *c; c++) {
        if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || strchr("-._~/", *c))
            put(w, (const char *)c, 1);
        else putf(w, "%%%02X", *c);
    }
}

/* .gltf of a rig and its clip: buffer 0 (the mesh and its targets) goes to
 * the caller's rig callback, which says what URI it is read from; buffer 1
 * (the animation) is embedded. */
static void gltf_rigged(writer *w, fg_gltf_rig_fn rig, void *user) {
    const size_t rig_bytes = w->split_at, clip_bytes = w->size - w->split_at;
    fg_gltf_piece *pieces;
    const size_t n = buffer_pieces(w, 0, rig_bytes, &pieces);
    char uri[4096], why[512] = "";
    if (rig(user, pieces, n, uri, sizeof uri, why, sizeof why))
        fail(w, FG_EIO, "%s", why[0] ? why : "the rig could not be written");
    if (!uri[0] || memchr(uri, 0, sizeof uri) == NULL) fail(w, FG_EINVAL, "the rig's URI is empty or too long");
    putf(w, ",\"buffers\":[{\"byteLength\":%zu,\"uri\":\"", rig_bytes);
    put_uri(w, uri);
    puts_(w, "\"}");
    if (clip_bytes) {
        puts_(w, ",");
        put_data_buffer(w, buffer_bytes(w, w->split_at, w->size), clip_bytes);
    }
    puts_(w, "]}");
    add_out(w, w->json.p, w->json.len);
}

/* Write every piece to fd, IOV_MAX at a time, resuming after short writes. */
static void write_all(writer *w, int fd) {
    struct iovec *v = w->out;
    size_t i = 0;
    while (i < w->out_count) {
        const size_t left = w->out_count - i;
        const ssize_t n = writev(fd, &v[i], (int)(left < IOV_MAX ? left : IOV_MAX));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(w, FG_EIO, "write error: %s", n < 0 ? strerror(errno) : "nothing written");
        size_t done = (size_t)n;
        while (i < w->out_count && done >= v[i].iov_len) done -= v[i++].iov_len;
        if (done) {
            v[i].iov_base = (char *)v[i].iov_base + done;
            v[i].iov_len -= done;
        }
    }
}

static void free_writer(writer *w) {
    rig_part_free(w->fill);
    for (size_t i = 0; i < w->owned_count; i++) free(w->owned[i]);
    free(w->owned);
    free(w->views);
    free(w->accessors);
    free(w->index_lists);
    free(w->json.p);
    free(w->out);
}

/* Hand every piece to the sink, in order. */
static void hand_over(writer *w, fg_gltf_sink_fn sink, void *user) {
    fg_gltf_piece *p = malloc((w->out_count ? w->out_count : 1) * sizeof *p);
    if (!p) fail(w, FG_ENOMEM, "out of memory");
    for (size_t i = 0; i < w->out_count; i++) p[i] = (fg_gltf_piece){w->out[i].iov_base, w->out[i].iov_len};
    char msg[sizeof w->msg] = "";
    const int rc = sink(user, p, w->out_count, msg, sizeof msg);
    free(p);
    if (rc) fail(w, FG_EIO, "%s", msg[0] ? msg : "the file could not be written");
}

/* Where the file goes: to fd, or handed to sink. */
typedef struct target {
    int fd;
    fg_gltf_sink_fn sink;
    void *user;
} target;

/* Build `scene` and write it with the writer w; 0 or w->code. */
static int run(writer *w, const fg_gltf_scene *scene, int binary, fg_gltf_rig_fn rig, void *user, const target *t) {
    if (setjmp(w->on_fail)) return w->code;
    w->split = rig != NULL;
    build(w, scene);
    if (rig) gltf_rigged(w, rig, user);
    else if (binary) glb(w);
    else gltf_text(w);
    if (t->sink) hand_over(w, t->sink, t->user);
    else write_all(w, t->fd);
    return 0;
}

/* Build `scene` and write it; a failure is "<name>: <message>" in err. */
static int write_scene(const fg_gltf_scene *scene, int binary, fg_gltf_rig_fn rig, void *user, const target *t,
                       const char *name, char *err, size_t err_size) {
    if (err && err_size) err[0] = 0;
    writer *w = calloc(1, sizeof *w);
    if (!w) {
        if (err && err_size) snprintf(err, err_size, "%s: out of memory", name);
        return FG_ENOMEM;
    }
    const int rc = run(w, scene, binary, rig, user, t);
    if (rc && err && err_size) snprintf(err, err_size, "%s: %s", name, w->msg);
    free_writer(w);
    free(w);
    return rc;
}

int fg_gltf_sparse_pays(size_t moved, size_t vertex_count) {
    const size_t index_bytes = vertex_count <= 0x100 ? 1 : vertex_count <= 0x10000 ? 2 : 4;
    return moved > 0 && moved * (index_bytes + 12) * 4 < vertex_count * 12 * 3;
}

int fg_gltf_write(const fg_gltf_scene *scene, const char *path, int binary, char *err, size_t err_size) {
    /* Through lib/sys: a temporary file beside path, renamed into place. */
    fg_files_out file;
    char why[512];
    if (fg_files_begin(&file, path, 0666, why, sizeof why)) {
        if (err && err_size) snprintf(err, err_size, "%s", why);
        return FG_EIO;
    }
    const int rc = write_scene(scene, binary, NULL, NULL, &(target){fileno(file.f), NULL, NULL}, path, err, err_size);
    if (rc) {
        fg_files_abort(&file);
        return rc;
    }
    if (fg_files_commit(&file, 0, why, sizeof why)) {
        if (err && err_size) snprintf(err, err_size, "%s", why);
        return FG_EIO;
    }
    return 0;
}

int fg_gltf_write_fd(const fg_gltf_scene *scene, int fd, int binary, const char *name, char *err, size_t err_size) {
    return write_scene(scene, binary, NULL, NULL, &(target){fd, NULL, NULL}, name, err, err_size);
}

int fg_gltf_write_rigged_fd(const fg_gltf_scene *scene, int fd, fg_gltf_rig_fn rig, void *user, const char *name,
                            char *err, size_t err_size) {
    if (!rig) {
        if (err && err_size) snprintf(err, err_size, "%s: no rig callback", name);
        return FG_EINVAL;
    }
    return write_scene(scene, 0, rig, user, &(target){fd, NULL, NULL}, name, err, err_size);
}

int fg_gltf_write_to(const fg_gltf_scene *scene, int binary, fg_gltf_rig_fn rig, void *rig_user, fg_gltf_sink_fn sink,
                     void *sink_user, const char *name, char *err, size_t err_size) {
    if (!sink) {
        if (err && err_size) snprintf(err, err_size, "%s: no sink", name);
        return FG_EINVAL;
    }
    return write_scene(scene, binary && !rig, rig, rig_user, &(target){-1, sink, sink_user}, name, err, err_size);
}
