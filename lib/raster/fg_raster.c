/* fg_raster — software rasterizer: see fg_raster.h.
 *
 * Per frame: camera transform, normals from the deformed positions, lighting
 * per vertex (Gouraud), projection to 28.4 fixed point, then half-space
 * rasterization over each triangle's bounding box with integer edge
 * functions stepped incrementally, the top-left fill rule (so shared edges
 * are drawn exactly once), an inverse-depth buffer and colours interpolated
 * as 16.16 fixed point.  Samples are 2×2 per pixel by default and resolved by
 * a box filter.  Only the rectangle touched by the head is cleared and
 * resolved; the rest of the image is a precomputed background.  Everything
 * is single-threaded and fixed-order, so pixels are reproducible. */
#include "fg_raster.h"

#include "fg_clock.h"
#include "fg_err.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FG_PI_F 3.14159265358979f
#define SUB_BITS 4 /* 28.4 fixed-point screen coordinates */
#define SUB_ONE (1 << SUB_BITS)
#define SRGB_LUT_SIZE 4096
#define CLAMP_PX 400000.0f /* keeps edge products far below 2^63 */
/* Lowest vertex colour (of 0..255).  Colours are interpolated in 16.16 fixed
 * point from gradients rounded to 2^-17; at a covered sample (inside the
 * triangle, so a convex mix of the vertices) the accumulated rounding is at
 * most (1 + rows + columns) * 2^-17 <= 0.25 for 2 × 8192 samples a side.
 * With vertex colours in [LIT_MIN, 255] every covered sample lies in
 * [0, 256): the pixel loop needs no clamping. */
#define LIT_MIN 0.3f

struct fg_raster {
    int w, h, ss, sw, sh; /* image size, samples per side, sample grid */
    fg_raster_opts o;
    float key[3], fill[3]; /* unit light directions, camera space */
    /* sw × sh samples: the bits of the inverse view depth (a positive float,
   * so its bits order like the value; 0 = empty) in the high half and the
   * packed 0x00BBGGRR colour in the low half.  One word per sample keeps a
   * triangle's row in one cache line, and the depth test is a branch-free
   * max (ties, which the fill rule makes rare, go to the larger colour). */
    uint64_t *sample;    /* one tile: TILE_W × TILE_H samples */
    int ntx, nty;        /* tiles across and down */
    uint32_t *bin_start; /* ntx × nty + 1: each tile's triangles in bin_tri */
    uint32_t *bin_fill;  /* ntx × nty scratch */
    uint32_t *bin_tri;   /* triangle ids, in triangle order per tile */
    size_t bin_cap;
    uint16_t *tri_tiles;           /* T × 4: tile range tx0, ty0, tx1, ty1 (inclusive) */
    uint8_t *tri_kind;             /* T: 0 not drawn, 1 front face, 2 back face seen through
                          the mouth */
    uint32_t *bg_row;              /* background sample colour per sample row */
    uint8_t *bg_rgb;               /* resolved background image, w × h × 3 */
    float srgb[SRGB_LUT_SIZE + 1]; /* linear [0,1] -> sRGB [0,255] */

    /* mesh */
    size_t nv, nt;
    uint32_t *idx;
    uint8_t *parts;
    float *albedo_mesh, *albedo; /* V × 3 linear */
    float *rest;                 /* V × 3 rest positions */
    float bmin[3], bmax[3], radius;
    int has_mouth;  /* parts mark lips / mouth inside / teeth */
    uint32_t *weld; /* V: first vertex at the same rest position and part */
    int has_weld;   /* any vertex welded to another (UV seams) */
    int closed;     /* every edge has two triangles: back faces never show */

    /* per-frame scratch, sized at set_mesh */
    float *pc;        /* V × 3 camera-space positions (z toward viewer) */
    float *nrm;       /* V × 3 */
    float *lit;       /* V × 3 sRGB 0..255 */
    int64_t *fx, *fy; /* V fixed-point sample coordinates */
    float *iz;        /* V inverse view depth */

    fg_raster_timing timing; /* phases of the last draw */
    char err[FG_RASTER_ERR_LEN];
};

void fg_raster_last_timing(const fg_raster *r, fg_raster_timing *t) { *t = r->timing; }

#define RERR(r, ...) fg_err_set((r)->err, sizeof(r)->err, __VA_ARGS__)

fg_camera fg_camera_default(void) {
    fg_camera c;
    memset(&c, 0, sizeof c);
    c.fov_deg = 25.0f;
    c.auto_frame = 1;
    return c;
}

void fg_raster_opts_default(fg_raster_opts *o) {
    memset(o, 0, sizeof *o);
    const float top[3] = {0.30f, 0.33f, 0.38f}, bottom[3] = {0.10f, 0.11f, 0.13f};
    memcpy(o->background_top, top, sizeof top);
    memcpy(o->background_bottom, bottom, sizeof bottom);
    o->antialias = 2;
    const float key[3] = {-0.55f, 0.55f, 0.65f}, fill[3] = {0.7f, -0.1f, 0.5f};
    memcpy(o->key_dir, key, sizeof key);
    memcpy(o->fill_dir, fill, sizeof fill);
    o->key_intensity = 0.95f;
    o->fill_intensity = 0.35f;
    o->ambient = 0.16f;
    o->specular = 0.12f;
    o->shininess = 24.0f;
}

static uint32_t float_bits(float f) {
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static int finite3(const float *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static int normalize3(float *v) {
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(l > 0.0f)) return -1;
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
    return 0;
}

static uint32_t pack_srgb(const float c[3]) {
    uint32_t p = 0;
    for (int k = 0; k < 3; k++) {
        float v = c[k] < 0 ? 0 : c[k] > 1 ? 1 : c[k];
        p |= (uint32_t)lrintf(v * 255.0f) << (8 * k);
    }
    return p;
}

/* Tiles: the image is drawn a tile of samples at a time (clear, triangles,
 * resolve), so the samples stay in the core's cache; a frame's memory
 * traffic is little more than writing the output image. */
#define TILE_W 128
#define TILE_H \
    128 /* 128 KiB of samples: fits a core's L2; fewer triangles                 \
       * cross a tile edge (and are set up twice) than at 64 */

/* The sample rectangle [*x0,*x1) × [*y0,*y1) of tile (tx, ty). */
static void tile_rect(const fg_raster *r, int tx, int ty, int *x0, int *y0, int *x1, int *y1) {
    *x0 = tx * TILE_W;
    *y0 = ty * TILE_H;
    *x1 = *x0 + TILE_W < r->sw ? *x0 + TILE_W : r->sw;
    *y1 = *y0 + TILE_H < r->sh ? *y0 + TILE_H : r->sh;
}

/* Resolve the tile whose samples start at (sx0, sy0) into rgb: pixel rows
 * [y0,y1) × [x0,x1). */
static void resolve_tile(const fg_raster *r, uint8_t *rgb, int sx0, int sy0, int x0, int x1, int y0, int y1) {
    for (int y = y0; y < y1; y++) {
        uint8_t *o = rgb + ((size_t)y * r->w + x0) * 3;
        if (r->ss == 1) {
            const uint64_t *s = r->sample + (size_t)(y - sy0) * TILE_W + (x0 - sx0);
            for (int x = x0; x < x1; x++, s++, o += 3) {
                o[0] = (uint8_t)(*s);
                o[1] = (uint8_t)(*s >> 8);
                o[2] = (uint8_t)(*s >> 16);
            }
            continue;
        }
        const uint64_t *s0 = r->sample + (size_t)(2 * y - sy0) * TILE_W + (2 * x0 - sx0);
        const uint64_t *s1 = s0 + TILE_W;
        for (int x = x0; x < x1; x++, s0 += 2, s1 += 2, o += 3) {
            /* Sum R and B in separate 16-bit lanes and G on its own: no carries. */
            const uint32_t a = (uint32_t)s0[0], b = (uint32_t)s0[1], c = (uint32_t)s1[0], d = (uint32_t)s1[1];
            uint32_t rb = (a & 0xFF00FFu) + (b & 0xFF00FFu) + (c & 0xFF00FFu) + (d & 0xFF00FFu);
            uint32_t g = (a & 0xFF00u) + (b & 0xFF00u) + (c & 0xFF00u) + (d & 0xFF00u);
            o[0] = (uint8_t)(((rb & 0x3FFu) + 2) >> 2);
            o[1] = (uint8_t)((((g >> 8) & 0x3FFu) + 2) >> 2);
            o[2] = (uint8_t)((((rb >> 16) & 0x3FFu) + 2) >> 2);
        }
    }
}

/* Background into the tile buffer for sample rows [y0,y1), x0..x1. */
static void clear_tile(fg_raster *r, int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; y++) {
        uint64_t *c = r->sample + (size_t)(y - y0) * TILE_W;
        const uint64_t bg = r->bg_row[y]; /* depth 0: empty */
        for (int x = 0; x < x1 - x0; x++) c[x] = bg;
    }
}

/* Resolve tile (tx, ty) of the current sample buffer into rgb. */
static void resolve_whole_tile(const fg_raster *r, uint8_t *rgb, int x0, int y0, int x1, int y1) {
    resolve_tile(r, rgb, x0, y0, x0 / r->ss, x1 / r->ss, y0 / r->ss, y1 / r->ss);
}

fg_raster *fg_raster_create(int width, int height, const fg_raster_opts *opts, char *err, size_t err_len) {
    if (width < 1 || height < 1 || width > FG_RASTER_MAX_SIDE || height > FG_RASTER_MAX_SIDE) {
        fg_err_set(err, err_len, "image size %d×%d is out of range: width and height must be 1..%d", width, height,
                   FG_RASTER_MAX_SIDE);
        return NULL;
    }
    fg_raster_opts o;
    if (opts) o = *opts;
    else fg_raster_opts_default(&o);
    if (o.antialias != 1 && o.antialias != 2) {
        fg_err_set(err, err_len, "antialias must be 1 (off) or 2 (2×2 supersampling), got %d", o.antialias);
        return NULL;
    }
    float key[3] = {o.key_dir[0], o.key_dir[1], o.key_dir[2]};
    float fill[3] = {o.fill_dir[0], o.fill_dir[1], o.fill_dir[2]};
    if (!finite3(key) || !finite3(fill) || normalize3(key) || normalize3(fill)) {
        fg_err_set(err, err_len, "light directions must be finite and non-zero");
        return NULL;
    }
    const float scal[5] = {o.key_intensity, o.fill_intensity, o.ambient, o.specular, o.shininess};
    for (int k = 0; k < 5; k++)
        if (!isfinite(scal[k]) || scal[k] < 0) {
            fg_err_set(err, err_len, "light intensities and shininess must be finite and >= 0");
            return NULL;
        }
    if (!finite3(o.background_top) || !finite3(o.background_bottom)) {
        fg_err_set(err, err_len, "background colours must be finite");
        return NULL;
    }
    fg_raster *r = calloc(1, sizeof *r);
    if (!r) goto nomem;
    r->w = width;
    r->h = height;
    r->ss = o.antialias;
    r->sw = width * r->ss;
    r->sh = height * r->ss;
    r->o = o;
    memcpy(r->key, key, sizeof key);
    memcpy(r->fill, fill, sizeof fill);
    size_t ns = (size_t)r->sw * (size_t)r->sh;
    (void)ns;
    r->ntx = (r->sw + TILE_W - 1) / TILE_W;
    r->nty = (r->sh + TILE_H - 1) / TILE_H;
    r->sample = malloc((size_t)TILE_W * TILE_H * sizeof *r->sample);
    r->bin_start = malloc(((size_t)r->ntx * r->nty + 1) * sizeof *r->bin_start);
    r->bin_fill = malloc((size_t)r->ntx * r->nty * sizeof *r->bin_fill);
    r->bg_row = malloc((size_t)r->sh * sizeof *r->bg_row);
    r->bg_rgb = malloc((size_t)width * height * 3);
    if (!r->sample || !r->bin_start || !r->bin_fill || !r->bg_row || !r->bg_rgb) goto nomem;
    for (int i = 0; i <= SRGB_LUT_SIZE; i++) {
        double l = (double)i / SRGB_LUT_SIZE;
        double s = l <= 0.0031308 ? 12.92 * l : 1.055 * pow(l, 1.0 / 2.4) - 0.055;
        r->srgb[i] = (float)(s * 255.0);
    }
    for (int y = 0; y < r->sh; y++) {
        float t = r->sh > 1 ? (float)y / (float)(r->sh - 1) : 0.0f, c[3];
        for (int k = 0; k < 3; k++) c[k] = o.background_top[k] + t * (o.background_bottom[k] - o.background_top[k]);
        r->bg_row[y] = pack_srgb(c);
    }
    for (int ty = 0; ty < r->nty; ty++)
        for (int tx = 0; tx < r->ntx; tx++) {
            int x0, y0, x1, y1;
            tile_rect(r, tx, ty, &x0, &y0, &x1, &y1);
            clear_tile(r, x0, y0, x1, y1);
            resolve_whole_tile(r, r->bg_rgb, x0, y0, x1, y1);
        }
    return r;
nomem:
    fg_raster_destroy(r);
    fg_err_set(err, err_len, "out of memory for a %d×%d renderer", width, height);
    return NULL;
}

static void free_mesh(fg_raster *r) {
    free(r->idx);
    free(r->parts);
    free(r->albedo_mesh);
    free(r->albedo);
    free(r->rest);
    free(r->weld);
    r->weld = NULL;
    free(r->pc);
    free(r->nrm);
    free(r->lit);
    free(r->fx);
    free(r->fy);
    free(r->iz);
    free(r->tri_tiles);
    free(r->tri_kind);
    free(r->bin_tri);
    r->tri_tiles = NULL;
    r->tri_kind = NULL;
    r->bin_tri = NULL;
    r->bin_cap = 0;
    r->idx = NULL;
    r->parts = NULL;
    r->albedo_mesh = r->albedo = r->rest = NULL;
    r->pc = r->nrm = r->lit = r->iz = NULL;
    r->fx = r->fy = NULL;
    r->nv = r->nt = 0;
}

void fg_raster_destroy(fg_raster *r) {
    if (!r) return;
    free_mesh(r);
    free(r->sample);
    free(r->bin_start);
    free(r->bin_fill);
    free(r->bg_row);
    free(r->bg_rgb);
    free(r);
}

const char *fg_raster_error(const fg_raster *r) { return r ? r->err : "no renderer"; }
int fg_raster_width(const fg_raster *r) { return r->w; }
int fg_raster_height(const fg_raster *r) { return r->h; }

/* Linear albedo used when a mesh carries no colours. */
static void part_default_color(int part, float c[3]) {
    static const float tab[FG_PART_COUNT_][3] = {
        {0.60f, 0.38f, 0.29f}, /* skin */
        {0.50f, 0.17f, 0.16f}, /* lip */
        {0.10f, 0.07f, 0.05f}, /* brow */
        {0.80f, 0.78f, 0.74f}, /* eye */
        {0.58f, 0.36f, 0.28f}, /* eyelid */
        {0.82f, 0.78f, 0.68f}, /* teeth */
        {0.30f, 0.07f, 0.07f}, /* mouth inside */
    };
    int p = part >= 0 && part < FG_PART_COUNT_ ? part : 0;
    memcpy(c, tab[p], sizeof tab[p]);
}

/* Order of vertices for finding duplicates: by rest position, then part,
 * then index (so the result does not depend on qsort's stability). */
typedef struct weld_key {
    int64_t p[3];
    uint32_t part, i;
} weld_key;
static int weld_cmp(const void *a_, const void *b_) {
    const weld_key *a = a_, *b = b_;
    for (int k = 0; k < 3; k++)
        if (a->p[k] != b->p[k]) return a->p[k] < b->p[k] ? -1 : 1;
    if (a->part != b->part) return a->part < b->part ? -1 : 1;
    return a->i < b->i ? -1 : a->i > b->i;
}

/* Vertices duplicated along UV seams share one smooth normal: map each to
 * the lowest-index vertex with the same rest position and part. */
static int build_weld(fg_raster *r) {
    weld_key *k = malloc(r->nv * sizeof *k);
    if (!k) return FG_ENOMEM;
    for (size_t i = 0; i < r->nv; i++) {
        /* Quantized to a millionth of the mesh size: seams written with
     * rounding noise (sin 2π != 0) still weld. */
        for (int c = 0; c < 3; c++) k[i].p[c] = (int64_t)llrint((double)r->rest[3 * i + c] / (1e-6 * r->radius));
        k[i].part = r->parts[i];
        k[i].i = (uint32_t)i;
        r->weld[i] = (uint32_t)i;
    }
    qsort(k, r->nv, sizeof *k, weld_cmp);
    r->has_weld = 0;
    for (size_t i = 1; i < r->nv; i++)
        if (!memcmp(k[i].p, k[i - 1].p, sizeof k[i].p) && k[i].part == k[i - 1].part) {
            r->weld[k[i].i] = r->weld[k[i - 1].i];
            r->has_weld = 1;
        }
    free(k);
    return FG_OK;
}

static int edge_cmp(const void *a_, const void *b_) {
    const uint64_t a = *(const uint64_t *)a_, b = *(const uint64_t *)b_;
    return a < b ? -1 : a > b;
}

/* A closed surface (each edge, after welding seams, used by exactly two
 * triangles) shows no back faces from outside, so they need not be drawn. */
static int mesh_is_closed(const fg_raster *r, int *closed) {
    uint64_t *e = malloc(3 * r->nt * sizeof *e);
    if (!e) return FG_ENOMEM;
    size_t ne = 0;
    for (size_t t = 0; t < r->nt; t++) {
        const uint64_t v[3] = {r->weld[r->idx[3 * t]], r->weld[r->idx[3 * t + 1]], r->weld[r->idx[3 * t + 2]]};
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue; /* collapsed (e.g. at a pole) */
        for (int k = 0; k < 3; k++) {
            uint64_t a = v[k], b = v[(k + 1) % 3];
            e[ne++] = a < b ? a << 32 | b : b << 32 | a;
        }
    }
    qsort(e, ne, sizeof *e, edge_cmp);
    *closed = 1;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && e[j] == e[i]) j++;
        if (j - i != 2) {
            *closed = 0;
            break;
        }
        i = j;
    }
    free(e);
    return FG_OK;
}

int fg_raster_set_mesh(fg_raster *r, const fg_mesh *m) {
    r->err[0] = 0;
    if (!m || m->vertex_count == 0 || m->triangle_count == 0 || !m->positions || !m->indices) {
        RERR(r, "mesh has no %s", !m || m->vertex_count == 0 || !m->positions ? "vertices" : "triangles");
        return FG_EINVAL;
    }
    if (m->vertex_count > (size_t)UINT32_MAX) {
        RERR(r, "mesh has too many vertices (%zu)", m->vertex_count);
        return FG_EINVAL;
    }
    size_t nv = m->vertex_count, nt = m->triangle_count;
    for (size_t t = 0; t < 3 * nt; t++)
        if (m->indices[t] >= nv) {
            RERR(r,
                 "mesh triangle %zu has vertex index %u out of range (vertex count "
                 "%zu)",
                 t / 3, m->indices[t], nv);
            return FG_EINVAL;
        }
    for (size_t i = 0; i < nv; i++)
        if (!finite3(m->positions + 3 * i)) {
            RERR(r, "mesh vertex %zu has a non-finite position", i);
            return FG_EINVAL;
        }
    if (m->colors)
        for (size_t i = 0; i < 3 * nv; i++)
            if (!isfinite(m->colors[i])) {
                RERR(r, "mesh vertex %zu has a non-finite colour", i / 3);
                return FG_EINVAL;
            }
    free_mesh(r);
    r->idx = malloc(nt * 3 * sizeof *r->idx);
    r->parts = calloc(nv, 1);
    r->albedo_mesh = malloc(nv * 3 * sizeof(float));
    r->albedo = malloc(nv * 3 * sizeof(float));
    r->rest = malloc(nv * 3 * sizeof(float));
    r->pc = malloc(nv * 3 * sizeof(float));
    r->nrm = malloc(nv * 3 * sizeof(float));
    r->lit = malloc(nv * 3 * sizeof(float));
    r->fx = malloc(nv * sizeof(int64_t));
    r->fy = malloc(nv * sizeof(int64_t));
    r->iz = malloc(nv * sizeof(float));
    r->weld = malloc(nv * sizeof(uint32_t));
    r->tri_tiles = malloc(nt * 4 * sizeof *r->tri_tiles);
    r->tri_kind = malloc(nt);
    r->bin_cap = 2 * nt; /* grows in a frame that needs more (large triangles) */
    r->bin_tri = malloc(r->bin_cap * sizeof *r->bin_tri);
    if (!r->tri_tiles || !r->tri_kind || !r->bin_tri || !r->weld || !r->idx || !r->parts || !r->albedo_mesh ||
        !r->albedo || !r->rest || !r->pc || !r->nrm || !r->lit || !r->fx || !r->fy || !r->iz) {
        free_mesh(r);
        RERR(r, "out of memory for a mesh of %zu vertices", nv);
        return FG_ENOMEM;
    }
    r->nv = nv;
    r->nt = nt;
    memcpy(r->idx, m->indices, nt * 3 * sizeof *r->idx);
    if (m->parts) memcpy(r->parts, m->parts, nv);
    memcpy(r->rest, m->positions, nv * 3 * sizeof(float));
    r->has_mouth = 0;
    for (size_t i = 0; i < nv; i++) {
        int p = r->parts[i];
        if (p == FG_PART_LIP || p == FG_PART_MOUTH_INSIDE || p == FG_PART_TEETH) r->has_mouth = 1;
        float c[3];
        if (m->colors) {
            for (int k = 0; k < 3; k++)
                c[k] = m->colors[3 * i + k] < 0 ? 0 : m->colors[3 * i + k] > 1 ? 1 : m->colors[3 * i + k];
        } else {
            part_default_color(p, c);
        }
        memcpy(r->albedo_mesh + 3 * i, c, sizeof c);
    }
    memcpy(r->albedo, r->albedo_mesh, nv * 3 * sizeof(float));
    for (int k = 0; k < 3; k++) r->bmin[k] = r->bmax[k] = r->rest[k];
    for (size_t i = 1; i < nv; i++)
        for (int k = 0; k < 3; k++) {
            float v = r->rest[3 * i + k];
            if (v < r->bmin[k]) r->bmin[k] = v;
            if (v > r->bmax[k]) r->bmax[k] = v;
        }
    float d[3] = {r->bmax[0] - r->bmin[0], r->bmax[1] - r->bmin[1], r->bmax[2] - r->bmin[2]};
    r->radius = 0.5f * sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(r->radius > 0.0f)) {
        free_mesh(r);
        RERR(r, "mesh has zero size (all vertices at one point)");
        return FG_EINVAL;
    }
    if (build_weld(r) != FG_OK || mesh_is_closed(r, &r->closed) != FG_OK) {
        free_mesh(r);
        RERR(r, "out of memory for a mesh of %zu vertices", nv);
        return FG_ENOMEM;
    }
    return FG_OK;
}

int fg_raster_set_albedo(fg_raster *r, const float *colors) {
    r->err[0] = 0;
    if (!r->nv) {
        RERR(r, "no mesh set");
        return FG_EINVAL;
    }
    if (!colors) {
        memcpy(r->albedo, r->albedo_mesh, r->nv * 3 * sizeof(float));
        return FG_OK;
    }
    for (size_t i = 0; i < 3 * r->nv; i++) {
        if (!isfinite(colors[i])) {
            RERR(r, "albedo of vertex %zu is not finite", i / 3);
            return FG_EINVAL;
        }
        r->albedo[i] = colors[i] < 0 ? 0 : colors[i] > 1 ? 1 : colors[i];
    }
    return FG_OK;
}

static float fov_or_default(float f) { return f > 0 ? f : 25.0f; }

int fg_raster_frame_camera(const fg_raster *r, fg_camera *cam) {
    if (!r->nv) return FG_EINVAL;
    float fov = fov_or_default(cam->fov_deg);
    if (!(fov < 170.0f)) return FG_EINVAL;
    const float fill = 0.85f; /* fraction of the frame the head's front fills */
    float ty = tanf(fov * 0.5f * FG_PI_F / 180.0f), tx = ty * (float)r->w / (float)r->h;
    float hx = 0.5f * (r->bmax[0] - r->bmin[0]), hy = 0.5f * (r->bmax[1] - r->bmin[1]);
    float hz = 0.5f * (r->bmax[2] - r->bmin[2]);
    float dy = hy / (ty * fill), dx = hx / (tx * fill);
    for (int k = 0; k < 3; k++) cam->target[k] = 0.5f * (r->bmin[k] + r->bmax[k]);
    cam->distance = (dx > dy ? dx : dy) + hz;
    cam->fov_deg = fov;
    cam->auto_frame = 0;
    return FG_OK;
}

/* lrint(x) in the default rounding mode, without a library call: adding
 * and removing 1.5 * 2^52 leaves x rounded to an integer, ties to even. */
static int64_t round_to_int(double x) {
    const double shifter = 6755399441055744.0;                      /* 1.5 * 2^52 */
    if (!(fabs(x) < 2251799813685248.0)) return (int64_t)llrint(x); /* 2^51 and beyond, NaN */
    return (int64_t)((x + shifter) - shifter);
}

/* floor(a / b) for b > 0 and |a|, |b| < 2^52, given inv_b ~ 1 / b: a
 * floating-point estimate (cheaper than an integer division), corrected to
 * the exact result. */
static int64_t floor_div(int64_t a, int64_t b, double inv_b) {
    int64_t q = (int64_t)((double)a * inv_b);
    while (q * b > a) q--;
    while ((q + 1) * b <= a) q++;
    return q;
}

/* An edge's covered-span bound walked down the rows (see draw_tri). */
typedef struct edge_walk {
    int64_t n, rem, t, q, m, c;
} edge_walk;

/* Sample bounds of the triangle (inclusive), clipped to the image; returns
 * 0 if it covers no sample centre's bounding box. */
static int tri_bounds(const fg_raster *r, int ia, int ib, int ic, int64_t b[4]) {
    const int64_t x0 = r->fx[ia], y0 = r->fy[ia], x1 = r->fx[ib], y1 = r->fy[ib];
    const int64_t x2 = r->fx[ic], y2 = r->fy[ic];
    int64_t minx = x0 < x1 ? (x0 < x2 ? x0 : x2) : (x1 < x2 ? x1 : x2);
    int64_t maxx = x0 > x1 ? (x0 > x2 ? x0 : x2) : (x1 > x2 ? x1 : x2);
    int64_t miny = y0 < y1 ? (y0 < y2 ? y0 : y2) : (y1 < y2 ? y1 : y2);
    int64_t maxy = y0 > y1 ? (y0 > y2 ? y0 : y2) : (y1 > y2 ? y1 : y2);
    b[0] = (minx - SUB_ONE / 2 + SUB_ONE - 1) >> SUB_BITS;
    b[2] = (maxx - SUB_ONE / 2) >> SUB_BITS;
    b[1] = (miny - SUB_ONE / 2 + SUB_ONE - 1) >> SUB_BITS;
    b[3] = (maxy - SUB_ONE / 2) >> SUB_BITS;
    if (b[0] < 0) b[0] = 0;
    if (b[1] < 0) b[1] = 0;
    if (b[2] > r->sw - 1) b[2] = r->sw - 1;
    if (b[3] > r->sh - 1) b[3] = r->sh - 1;
    return b[0] <= b[2] && b[1] <= b[3];
}

/* An edge's span bound at a row whose edge value is e: for an edge whose
 * function grows along x ("left" edge) the first sample n with
 * e + t·n >= 0, for one that shrinks ("right") the last n with
 * e - t·n >= 0 (t = |stepx|), each with its remainder in [0, t).  A row
 * step adds stepy to e: q·t + m with m in [0, t), so n moves by q and the
 * remainder by m, with at most one carry.  Integer only, so the top-left
 * fill rule holds exactly, and no division per row. */
static edge_walk edge_start(int64_t e, int64_t stepx, int64_t stepy) {
    const int64_t t = stepx < 0 ? -stepx : stepx;
    /* left: n = ceil(-e/t) = -floor(e/t); right: n = floor(e/t) */
    const double inv_t = 1.0 / (double)t;
    const int64_t q = floor_div(e, t, inv_t), qs = floor_div(stepy, t, inv_t);
    edge_walk w;
    w.n = stepx > 0 ? -q : q;
    w.rem = e - t * q;
    w.t = t;
    w.q = stepx > 0 ? -qs : qs; /* n moves by this per row, plus the carry */
    w.m = stepy - qs * t;
    w.c = stepx > 0 ? 1 : -1; /* the carry moves left bounds down one, right bounds up one */
    return w;
}

/* A triangle's interpolation constants for its rows. */
typedef struct span_planes {
    double zdx, zdy; /* inverse depth per sample across and down */
    float fzdx;
    uint32_t cdx[3], cdy[3]; /* 16.16 colour per sample across and down */
    uint32_t flat;           /* the colour when flat_only */
    int flat_only;
    int64_t width; /* last sample of the clipped bounding box, from its first */
    int64_t hz_dy; /* the horizontal edge's change per row (0: none) */
} span_planes;

/* What carries from one run of rows to the next: the row's inverse depth
 * and colour at the box's first sample, and the horizontal edge's value. */
typedef struct row_state {
    double z;
    uint32_t c[3];
    int64_t hz;
} row_state;

/* Draw n rows, the first at rows (the bounding box's first sample), each
 * between the left edge lw and the right edge rw.  lw, rw and st are left
 * at the row after the last (the next run goes on from there). */
static void draw_rows(const span_planes *sp, uint64_t *rows, int64_t n, edge_walk *lw, edge_walk *rw, row_state *st) {
    /* Locals, so that stores to the samples need not reload them. */
    const double zdx = sp->zdx, zdy = sp->zdy;
    const float fzdx = sp->fzdx;
    const uint32_t cdx0 = sp->cdx[0], cdx1 = sp->cdx[1], cdx2 = sp->cdx[2];
    const uint32_t cdy0 = sp->cdy[0], cdy1 = sp->cdy[1], cdy2 = sp->cdy[2], flat = sp->flat;
    const int flat_only = sp->flat_only;
    const int64_t width = sp->width, hz_dy = sp->hz_dy;
    const int64_t lq = lw->q, lm = lw->m, lt = lw->t, lc = lw->c, rq = rw->q, rm = rw->m, rt = rw->t, rc = rw->c;
    int64_t ln = lw->n, lr = lw->rem, rn = rw->n, rr = rw->rem, hz = st->hz;
    double zrow = st->z;
    uint32_t crow0 = st->c[0], crow1 = st->c[1], crow2 = st->c[2];
/* One row step of an edge: remainder += m, n += q, and the carry (taken
 * at irregular rows, so computed without a branch) moves n by c. */
#define EDGE_STEP(n, rem, q, m, t, c)                                  \
    do {                                                               \
        const int64_t rm_ = (rem) + (m), cy_ = -(int64_t)(rm_ >= (t)); \
        (rem) = rm_ - ((t)&cy_);                                       \
        (n) += (q) - ((c)&cy_);                                        \
    } while (0)
    for (int64_t i = 0; i < n; i++, rows += TILE_W) {
        int64_t lo = ln > 0 ? ln : 0, hi = rn < width ? rn : width;
        if (hz < 0) hi = -1;
        EDGE_STEP(ln, lr, lq, lm, lt, lc);
        EDGE_STEP(rn, rr, rq, rm, rt, rc);
        hz += hz_dy;
        const double zr = zrow;
        const uint32_t cr0 = crow0, cg0 = crow1, cb0 = crow2;
        zrow += zdy;
        crow0 += cdy0;
        crow1 += cdy1;
        crow2 += cdy2;
        if (lo > hi) continue;
        float z = (float)(zr + zdx * (double)lo);
        uint64_t *srow = rows;
        if (flat_only) {
            for (int64_t x = lo; x <= hi; x++, z += fzdx) {
                const uint64_t v = (uint64_t)float_bits(z) << 32 | flat;
                srow[x] = v > srow[x] ? v : srow[x];
            }
            continue;
        }
        uint32_t cr = cr0 + cdx0 * (uint32_t)lo;
        uint32_t cg = cg0 + cdx1 * (uint32_t)lo;
        uint32_t cbl = cb0 + cdx2 * (uint32_t)lo;
        for (int64_t x = lo; x <= hi; x++) {
            /* In range without clamping: see LIT_MIN. */
            const uint32_t col = (cr >> 16 & 0xFFu) | (cg >> 8 & 0xFF00u) | (cbl & 0xFF0000u);
            const uint64_t v = (uint64_t)float_bits(z) << 32 | col;
            srow[x] = v > srow[x] ? v : srow[x];
            z += fzdx;
            cr += cdx0;
            cg += cdx1;
            cbl += cdx2;
        }
    }
#undef EDGE_STEP
    lw->n = ln;
    lw->rem = lr;
    rw->n = rn;
    rw->rem = rr;
    st->z = zrow;
    st->c[0] = crow0;
    st->c[1] = crow1;
    st->c[2] = crow2;
    st->hz = hz;
}

/* Rasterize one triangle whose fixed-point vertices a,b,c have positive
 * area in sample space (x right, y down) into the tile buffer, whose
 * samples are [tx0,tx1) × [ty0,ty1).  col = per-vertex sRGB*256 (NULL:
 * flat colour `flat`). */
static void draw_tri(fg_raster *r, int tx0, int ty0, int tx1, int ty1, int ia, int ib, int ic, const float *ca,
                     const float *cb, const float *cc, uint32_t flat, int flat_only, int64_t area) {
    const int64_t x0 = r->fx[ia], y0 = r->fy[ia], x1 = r->fx[ib], y1 = r->fy[ib];
    const int64_t x2 = r->fx[ic], y2 = r->fy[ic];
    /* Pixel range whose sample centres (px*16+8) may lie inside. */
    int64_t minx = x0 < x1 ? (x0 < x2 ? x0 : x2) : (x1 < x2 ? x1 : x2);
    int64_t maxx = x0 > x1 ? (x0 > x2 ? x0 : x2) : (x1 > x2 ? x1 : x2);
    int64_t miny = y0 < y1 ? (y0 < y2 ? y0 : y2) : (y1 < y2 ? y1 : y2);
    int64_t maxy = y0 > y1 ? (y0 > y2 ? y0 : y2) : (y1 > y2 ? y1 : y2);
    int64_t px0 = (minx - SUB_ONE / 2 + SUB_ONE - 1) >> SUB_BITS;
    int64_t px1 = (maxx - SUB_ONE / 2) >> SUB_BITS;
    int64_t py0 = (miny - SUB_ONE / 2 + SUB_ONE - 1) >> SUB_BITS;
    int64_t py1 = (maxy - SUB_ONE / 2) >> SUB_BITS;
    if (px0 < tx0) px0 = tx0;
    if (py0 < ty0) py0 = ty0;
    if (px1 > tx1 - 1) px1 = tx1 - 1;
    if (py1 > ty1 - 1) py1 = ty1 - 1;
    if (px0 > px1 || py0 > py1) return;

    /* Edge k is opposite vertex k: e0 = b->c, e1 = c->a, e2 = a->b. */
    const int64_t ex[3] = {x2 - x1, x0 - x2, x1 - x0}, ey[3] = {y2 - y1, y0 - y2, y1 - y0};
    const int64_t ox[3] = {x1, x2, x0}, oy[3] = {y1, y2, y0};
    int64_t row[3], bias[3], stepx[3], stepy[3];
    const int64_t sx = px0 * SUB_ONE + SUB_ONE / 2, sy = py0 * SUB_ONE + SUB_ONE / 2;
    double wstart[3];
    for (int k = 0; k < 3; k++) {
        /* Top-left rule for this (clockwise on screen) winding. */
        int top_left = (ey[k] == 0 && ex[k] > 0) || ey[k] < 0;
        bias[k] = top_left ? 0 : -1;
        int64_t e = ex[k] * (sy - oy[k]) - ey[k] * (sx - ox[k]);
        wstart[k] = (double)e;
        row[k] = e + bias[k];
        stepx[k] = -ey[k] * SUB_ONE;
        stepy[k] = ex[k] * SUB_ONE;
    }
    const double inv_area = 1.0 / (double)area;
    /* Attribute planes over pixels: a(p) = sum_k a_k * w_k(p) / area. */
    const float za = r->iz[ia], zb = r->iz[ib], zc = r->iz[ic];
    double zdx = (za * (double)stepx[0] + zb * (double)stepx[1] + zc * (double)stepx[2]) * inv_area;
    double zdy = (za * (double)stepy[0] + zb * (double)stepy[1] + zc * (double)stepy[2]) * inv_area;
    double z0 = (za * wstart[0] + zb * wstart[1] + zc * wstart[2]) * inv_area;
    const float fzdx = (float)zdx;
    /* Unsigned so that extrapolation outside the triangle wraps instead of
   * overflowing; values at covered samples are always in range. */
    uint32_t cdx[3] = {0, 0, 0}, cdy[3] = {0, 0, 0}, c0[3] = {0, 0, 0};
    if (!flat_only)
        for (int k = 0; k < 3; k++) {
            double dx = (ca[k] * (double)stepx[0] + cb[k] * (double)stepx[1] + cc[k] * (double)stepx[2]) * inv_area;
            double dy = (ca[k] * (double)stepy[0] + cb[k] * (double)stepy[1] + cc[k] * (double)stepy[2]) * inv_area;
            double v0 = (ca[k] * wstart[0] + cb[k] * wstart[1] + cc[k] * wstart[2]) * inv_area;
            cdx[k] = (uint32_t)(int32_t)round_to_int(dx * 65536.0);
            cdy[k] = (uint32_t)(int32_t)round_to_int(dy * 65536.0);
            c0[k] = (uint32_t)(int32_t)round_to_int(v0 * 65536.0);
        }

    /* Each row's covered span, exactly, kept incrementally: see draw_rows.
   * A triangle has one horizontal edge and one edge of each kind, or two
   * edges of one kind; those two meet at the middle vertex, and above it
   * the upper one binds, below it the lower one (the triangle is convex,
   * and at the vertex's own row both give the same bound), so each row
   * walks just one left and one right edge. */
    int kl[2], kr[2], nl = 0, nr = 0;
    row_state st = {z0, {c0[0], c0[1], c0[2]}, 0};
    span_planes sp = {zdx,       zdy,       fzdx, {cdx[0], cdx[1], cdx[2]}, {cdy[0], cdy[1], cdy[2]}, flat,
                      flat_only, px1 - px0, 0};
    for (int k = 0; k < 3; k++) {
        if (stepx[k] == 0) {
            st.hz = row[k];
            sp.hz_dy = stepy[k];
        } else if (stepx[k] > 0) kl[nl++] = k;
        else kr[nr++] = k;
    }
    if (nl == 0 || nr == 0) return; /* no area (callers draw only triangles with some) */
    uint64_t *rows = r->sample + (size_t)(py0 - ty0) * TILE_W + (px0 - tx0);
    if (nl == 1 && nr == 1) { /* and a horizontal edge */
        edge_walk lw = edge_start(row[kl[0]], stepx[kl[0]], stepy[kl[0]]);
        edge_walk rw = edge_start(row[kr[0]], stepx[kr[0]], stepy[kr[0]]);
        draw_rows(&sp, rows, py1 - py0 + 1, &lw, &rw, &st);
        return;
    }
    const int *pair = nl == 2 ? kl : kr, single = nl == 2 ? kr[0] : kl[0];
    const int64_t vy[3] = {y0, y1, y2};
    const int mid = 3 - pair[0] - pair[1]; /* the vertex the pair shares */
    /* Edge pair[0] joins the middle vertex and vertex pair[1]. */
    const int upper = vy[pair[1]] < vy[mid] ? pair[0] : pair[1], lower = pair[0] + pair[1] - upper;
    int64_t split = (vy[mid] - SUB_ONE / 2 + SUB_ONE - 1) >> SUB_BITS; /* first row at or below it */
    split = split < py0 ? py0 : split > py1 + 1 ? py1 + 1 : split;
    edge_walk one = edge_start(row[single], stepx[single], stepy[single]), two;
    if (split > py0) {
        two = edge_start(row[upper], stepx[upper], stepy[upper]);
        draw_rows(&sp, rows, split - py0, nl == 2 ? &two : &one, nl == 2 ? &one : &two, &st);
    }
    if (split <= py1) {
        two = edge_start(row[lower] + stepy[lower] * (split - py0), stepx[lower], stepy[lower]);
        draw_rows(&sp, rows + (size_t)(split - py0) * TILE_W, py1 - split + 1, nl == 2 ? &two : &one,
                  nl == 2 ? &one : &two, &st);
    }
}

int fg_raster_draw(fg_raster *r, const float *pos, const fg_camera *cam, uint8_t *rgb) {
    const double t_start = fg_clock_mono();
    r->err[0] = 0;
    if (!r->nv) {
        RERR(r, "no mesh set");
        return FG_EINVAL;
    }
    if (!pos || !cam || !rgb) {
        RERR(r, "missing positions, camera or output image");
        return FG_EINVAL;
    }
    if (!isfinite(cam->yaw_deg) || !isfinite(cam->pitch_deg) || !isfinite(cam->distance) || !isfinite(cam->fov_deg) ||
        !finite3(cam->target)) {
        RERR(r, "camera has a non-finite value");
        return FG_EINVAL;
    }
    float fov = fov_or_default(cam->fov_deg);
    if (!(fov < 170.0f)) {
        RERR(r, "camera fov %g° is out of range (0, 170)", (double)fov);
        return FG_EINVAL;
    }
    if (cam->pitch_deg <= -89.9f || cam->pitch_deg >= 89.9f) {
        RERR(r, "camera pitch %g° is out of range (-89.9, 89.9)", (double)cam->pitch_deg);
        return FG_EINVAL;
    }
    const size_t nv = r->nv;
    for (size_t i = 0; i < nv; i++)
        if (!finite3(pos + 3 * i)) {
            RERR(r, "vertex %zu has a non-finite position (%g, %g, %g)", i, (double)pos[3 * i], (double)pos[3 * i + 1],
                 (double)pos[3 * i + 2]);
            return FG_EINVAL;
        }

    /* Camera frame. */
    fg_camera framed = *cam;
    if (cam->auto_frame || cam->distance <= 0) {
        fg_camera f = *cam;
        fg_raster_frame_camera(r, &f);
        if (cam->auto_frame) memcpy(framed.target, f.target, sizeof f.target);
        if (cam->distance <= 0) framed.distance = f.distance;
    }
    const float yaw = framed.yaw_deg * FG_PI_F / 180.0f, pitch = framed.pitch_deg * FG_PI_F / 180.0f;
    /* back = unit vector from target to eye; right and up complete the frame. */
    const float back[3] = {sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch)};
    const float right[3] = {cosf(yaw), 0.0f, -sinf(yaw)};
    const float up[3] = {back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
                         back[0] * right[1] - back[1] * right[0]};
    const float eye[3] = {framed.target[0] + framed.distance * back[0], framed.target[1] + framed.distance * back[1],
                          framed.target[2] + framed.distance * back[2]};
    const float near = 0.01f * r->radius;
    for (size_t i = 0; i < nv; i++) {
        const float d[3] = {pos[3 * i] - eye[0], pos[3 * i + 1] - eye[1], pos[3 * i + 2] - eye[2]};
        float *p = r->pc + 3 * i;
        p[0] = d[0] * right[0] + d[1] * right[1] + d[2] * right[2];
        p[1] = d[0] * up[0] + d[1] * up[1] + d[2] * up[2];
        p[2] = d[0] * back[0] + d[1] * back[1] + d[2] * back[2];
        if (-p[2] < near) {
            RERR(r,
                 "camera is inside or too close to the mesh: vertex %zu is %.4g "
                 "units in front of the "
                 "camera (needs > %.4g); move the camera back (distance %.4g)",
                 i, (double)-p[2], (double)near, (double)framed.distance);
            return FG_EINVAL;
        }
    }

    const double t_xf = fg_clock_mono();
    /* Smooth normals from the deformed positions (area weighted). */
    memset(r->nrm, 0, nv * 3 * sizeof(float));
    for (size_t t = 0; t < r->nt; t++) {
        const uint32_t a = r->idx[3 * t], b = r->idx[3 * t + 1], c = r->idx[3 * t + 2];
        const float *pa = r->pc + 3 * a, *pb = r->pc + 3 * b, *pcc = r->pc + 3 * c;
        const float u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        const float v[3] = {pcc[0] - pa[0], pcc[1] - pa[1], pcc[2] - pa[2]};
        const float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        for (int k = 0; k < 3; k++) {
            r->nrm[3 * a + k] += n[k];
            r->nrm[3 * b + k] += n[k];
            r->nrm[3 * c + k] += n[k];
        }
    }

    if (r->has_weld) {
        /* weld[i] <= i and weld[weld[i]] == weld[i]: gather, then scatter. */
        for (size_t i = 0; i < nv; i++) {
            const uint32_t w = r->weld[i];
            if (w != i)
                for (int k = 0; k < 3; k++) r->nrm[3 * w + k] += r->nrm[3 * i + k];
        }
        for (size_t i = 0; i < nv; i++) {
            const uint32_t w = r->weld[i];
            if (w != i) memcpy(r->nrm + 3 * i, r->nrm + 3 * w, 3 * sizeof(float));
        }
    }

    const double t_nrm = fg_clock_mono();
    /* Lighting per vertex, then projection. */
    const float focal = (float)r->sh * 0.5f / tanf(fov * 0.5f * FG_PI_F / 180.0f);
    const float cx = (float)r->sw * 0.5f, cy = (float)r->sh * 0.5f;
    const fg_raster_opts *o = &r->o;
    float hk[3];
    for (size_t i = 0; i < nv; i++) {
        float *n = r->nrm + 3 * i;
        const float *p = r->pc + 3 * i;
        if (normalize3(n)) {
            n[0] = 0;
            n[1] = 0;
            n[2] = 1;
        }
        float v[3] = {-p[0], -p[1], -p[2]};
        normalize3(v);
        float dk = n[0] * r->key[0] + n[1] * r->key[1] + n[2] * r->key[2];
        float df = n[0] * r->fill[0] + n[1] * r->fill[1] + n[2] * r->fill[2];
        /* Wrapped diffuse (a cheap stand-in for skin's light bleeding) moves
     * the terminators, whose kinks show as lines, toward the silhouette. */
        const float onset = dk * 4.0f > 1.0f ? 1.0f : dk * 4.0f; /* fades the highlight in */
        dk = (dk + 0.2f) * (1.0f / 1.2f);
        df = (df + 0.6f) * (1.0f / 1.6f);
        dk = dk > 0 ? dk : 0;
        df = df > 0 ? df : 0;
        const int part = r->parts[i];
        float occl = 1.0f, spec_k = o->specular, shin = o->shininess;
        if (part == FG_PART_MOUTH_INSIDE) {
            occl = 0.28f;
            spec_k = 0.0f;
        } else if (part == FG_PART_TEETH) {
            occl = 0.7f;
            spec_k *= 0.5f;
        } else if (part == FG_PART_EYE) {
            spec_k *= 3.0f;
            shin *= 4.0f;
        } else if (part == FG_PART_LIP) {
            spec_k *= 1.5f;
        }
        float spec = 0.0f;
        if (onset > 0 && spec_k > 0) {
            for (int k = 0; k < 3; k++) hk[k] = r->key[k] + v[k];
            if (!normalize3(hk)) {
                float nh = n[0] * hk[0] + n[1] * hk[1] + n[2] * hk[2];
                /* nh^shin < 2e-5 below 0.5 for shin >= 16: skip the powf. */
                if (nh > 0 && (nh >= 0.5f || shin < 16.0f)) spec = onset * spec_k * o->key_intensity * powf(nh, shin);
            }
        }
        const float shade = (o->ambient + o->key_intensity * dk + o->fill_intensity * df) * occl;
        for (int k = 0; k < 3; k++) {
            float l = r->albedo[3 * i + k] * shade + spec;
            l = l < 0 ? 0 : l > 1 ? 1 : l;
            const float v = r->srgb[(int)(l * SRGB_LUT_SIZE + 0.5f)];
            r->lit[3 * i + k] = v < LIT_MIN ? LIT_MIN : v;
        }
        const float zv = -p[2];
        float sxf = cx + focal * p[0] / zv, syf = cy - focal * p[1] / zv;
        sxf = sxf < -CLAMP_PX ? -CLAMP_PX : sxf > CLAMP_PX ? CLAMP_PX : sxf;
        syf = syf < -CLAMP_PX ? -CLAMP_PX : syf > CLAMP_PX ? CLAMP_PX : syf;
        const float sx_fixed = sxf * SUB_ONE, sy_fixed = syf * SUB_ONE;
        r->fx[i] = round_to_int(sx_fixed);
        r->fy[i] = round_to_int(sy_fixed);
        r->iz[i] = 1.0f / zv;
    }

    /* The mouth's screen rectangle (where back faces may show through the
   * opening of a mesh that is not closed). */
    int64_t mx0 = INT64_MAX, my0 = INT64_MAX, mx1 = INT64_MIN, my1 = INT64_MIN;
    if (!r->closed && r->has_mouth)
        for (size_t i = 0; i < nv; i++) {
            const int p = r->parts[i];
            if (p == FG_PART_LIP || p == FG_PART_MOUTH_INSIDE || p == FG_PART_TEETH) {
                const int64_t x = r->fx[i], y = r->fy[i];
                if (x < mx0) mx0 = x;
                if (x > mx1) mx1 = x;
                if (y < my0) my0 = y;
                if (y > my1) my1 = y;
            }
        }
    const double t_shade = fg_clock_mono();

    /* Bin: which triangles each tile draws, in triangle order. */
    const size_t ntiles = (size_t)r->ntx * (size_t)r->nty;
    memset(r->bin_start, 0, (ntiles + 1) * sizeof *r->bin_start);
    size_t entries = 0;
    for (size_t t = 0; t < r->nt; t++) {
        const int a = (int)r->idx[3 * t], b = (int)r->idx[3 * t + 1], c = (int)r->idx[3 * t + 2];
        const int64_t area =
            (r->fx[b] - r->fx[a]) * (r->fy[c] - r->fy[a]) - (r->fx[c] - r->fx[a]) * (r->fy[b] - r->fy[a]);
        int64_t bb[4];
        uint8_t kind = 0;
        /* Counter-clockwise in the model = clockwise on a y-down screen: front. */
        if (area < 0) kind = 1;
        else if (area > 0 && !r->closed) kind = 2;
        if (kind && !tri_bounds(r, a, b, c, bb)) kind = 0;
        if (kind == 2 && r->has_mouth &&
            ((bb[2] << SUB_BITS) + 2 * SUB_ONE < mx0 || (bb[0] << SUB_BITS) > mx1 + 2 * SUB_ONE ||
             (bb[3] << SUB_BITS) + 2 * SUB_ONE < my0 || (bb[1] << SUB_BITS) > my1 + 2 * SUB_ONE))
            kind = 0; /* a back face far from the mouth cannot show */
        r->tri_kind[t] = kind;
        if (!kind) continue;
        uint16_t *tt = r->tri_tiles + 4 * t;
        tt[0] = (uint16_t)(bb[0] / TILE_W);
        tt[1] = (uint16_t)(bb[1] / TILE_H);
        tt[2] = (uint16_t)(bb[2] / TILE_W);
        tt[3] = (uint16_t)(bb[3] / TILE_H);
        for (int ty = tt[1]; ty <= tt[3]; ty++)
            for (int tx = tt[0]; tx <= tt[2]; tx++) r->bin_start[(size_t)ty * r->ntx + tx + 1]++;
        entries += (size_t)(tt[2] - tt[0] + 1) * (size_t)(tt[3] - tt[1] + 1);
    }
    if (entries > r->bin_cap) {
        uint32_t *nb = realloc(r->bin_tri, entries * sizeof *nb);
        if (!nb) {
            RERR(r, "out of memory for %zu tile entries", entries);
            return FG_ENOMEM;
        }
        r->bin_tri = nb;
        r->bin_cap = entries;
    }
    for (size_t i = 0; i < ntiles; i++) {
        r->bin_start[i + 1] += r->bin_start[i];
        r->bin_fill[i] = r->bin_start[i];
    }
    for (size_t t = 0; t < r->nt; t++) {
        if (!r->tri_kind[t]) continue;
        const uint16_t *tt = r->tri_tiles + 4 * t;
        for (int ty = tt[1]; ty <= tt[3]; ty++)
            for (int tx = tt[0]; tx <= tt[2]; tx++) r->bin_tri[r->bin_fill[(size_t)ty * r->ntx + tx]++] = (uint32_t)t;
    }
    const double t_bin = fg_clock_mono();

    /* Tiles: background, triangles, resolve; an empty tile is background. */
    const uint32_t dark = 0x0A0C1Au; /* back faces seen through an opening */
    double t_resolve = 0.0;
    for (int ty = 0; ty < r->nty; ty++)
        for (int tx = 0; tx < r->ntx; tx++) {
            const size_t tile = (size_t)ty * r->ntx + tx;
            int x0, y0, x1, y1;
            tile_rect(r, tx, ty, &x0, &y0, &x1, &y1);
            const uint32_t *list = r->bin_tri + r->bin_start[tile], n = r->bin_start[tile + 1] - r->bin_start[tile];
            if (!n) {
                const double q = fg_clock_mono();
                const size_t bytes = (size_t)(x1 - x0) / (size_t)r->ss * 3;
                for (int y = y0 / r->ss; y < y1 / r->ss; y++) {
                    const size_t off = ((size_t)y * r->w + (size_t)(x0 / r->ss)) * 3;
                    memcpy(rgb + off, r->bg_rgb + off, bytes);
                }
                t_resolve += fg_clock_mono() - q;
                continue;
            }
            clear_tile(r, x0, y0, x1, y1);
            for (uint32_t k = 0; k < n; k++) {
                const size_t t = list[k];
                const int a = (int)r->idx[3 * t], b = (int)r->idx[3 * t + 1], c = (int)r->idx[3 * t + 2];
                const int64_t area =
                    (r->fx[b] - r->fx[a]) * (r->fy[c] - r->fy[a]) - (r->fx[c] - r->fx[a]) * (r->fy[b] - r->fy[a]);
                if (r->tri_kind[t] == 1)
                    draw_tri(r, x0, y0, x1, y1, a, c, b, r->lit + 3 * a, r->lit + 3 * c, r->lit + 3 * b, 0, 0, -area);
                else draw_tri(r, x0, y0, x1, y1, a, b, c, NULL, NULL, NULL, dark, 1, area);
            }
            const double q = fg_clock_mono();
            resolve_whole_tile(r, rgb, x0, y0, x1, y1);
            t_resolve += fg_clock_mono() - q;
        }
    const double t_end = fg_clock_mono();
    r->timing.transform = t_xf - t_start;
    r->timing.normals = t_nrm - t_xf;
    r->timing.shade = t_shade - t_nrm;
    r->timing.bin = t_bin - t_shade;
    r->timing.raster = t_end - t_bin - t_resolve;
    r->timing.resolve = t_resolve;
    return FG_OK;
}

/* out += ws[0] * s[0] + ... + ws[n-1] * s[n-1], n = 1..4, added in that order.
 */
static void add_shapes(float *restrict out, size_t d, const float *const s[4], const float ws[4], int n) {
    const float *restrict s0 = s[0], *restrict s1 = s[n > 1 ? 1 : 0], *restrict s2 = s[n > 2 ? 2 : 0],
                          *restrict s3 = s[n > 3 ? 3 : 0];
    const float w0 = ws[0], w1 = ws[1], w2 = ws[2], w3 = ws[3];
    switch (n) {
    case 1:
        for (size_t k = 0; k < d; k++) out[k] += w0 * s0[k];
        break;
    case 2:
        for (size_t k = 0; k < d; k++) out[k] = out[k] + w0 * s0[k] + w1 * s1[k];
        break;
    case 3:
        for (size_t k = 0; k < d; k++) out[k] = out[k] + w0 * s0[k] + w1 * s1[k] + w2 * s2[k];
        break;
    default:
        for (size_t k = 0; k < d; k++) out[k] = out[k] + w0 * s0[k] + w1 * s1[k] + w2 * s2[k] + w3 * s3[k];
        break;
    }
}

int fg_raster_eval_motion(const fg_motion *m, const float *base, size_t nv, size_t frame, float *out, char *err,
                          size_t err_len) {
    const size_t d = 3 * nv;
    if (!m) {
        memcpy(out, base, d * sizeof(float));
        return FG_OK;
    }
    if (m->space != FG_SPACE_VERTICES) {
        fg_err_set(err, err_len,
                   "motion is in marker space; the renderer needs a vertex-space motion "
                   "(connect the deformer's output)");
        return FG_EINVAL;
    }
    if (m->dim != d) {
        fg_err_set(err, err_len, "motion has dimension %zu but the mesh has %zu vertices (needs %zu)", m->dim, nv, d);
        return FG_EINVAL;
    }
    if (frame >= m->frames) {
        fg_err_set(err, err_len, "frame %zu is past the motion's %zu frames", frame, m->frames);
        return FG_EINVAL;
    }
    if (m->shape_count && (!m->shapes || !m->weights)) {
        fg_err_set(err, err_len, "motion has %zu shapes but no shape or weight data", m->shape_count);
        return FG_EINVAL;
    }
    memcpy(out, base, d * sizeof(float)); /* only once the sizes are known to agree */
    const float *w = m->weights + frame * m->shape_count;
    /* Up to four shapes per pass over the output, so it is read and
   * written a quarter as often (each value still adds its shapes in
   * order, so the sums are those of one pass per shape). */
    const float *s[4] = {NULL, NULL, NULL, NULL};
    float ws[4] = {0, 0, 0, 0};
    int ns = 0;
    for (size_t j = 0; j <= m->shape_count; j++) {
        if (j < m->shape_count && w[j] != 0.0f) { /* region / viseme shapes are often idle */
            s[ns] = m->shapes + j * d;
            ws[ns++] = w[j];
        }
        if (ns == 4 || (j == m->shape_count && ns > 0)) {
            add_shapes(out, d, s, ws, ns);
            ns = 0;
        }
    }
    return FG_OK;
}

void fg_raster_palette(size_t i, float rgb[3]) {
    /* Distinct, mid-bright colours (linear) that read well under lighting. */
    static const float pal[8][3] = {
        {0.85f, 0.12f, 0.10f}, {0.10f, 0.35f, 0.90f}, {0.10f, 0.70f, 0.15f}, {0.90f, 0.70f, 0.05f},
        {0.60f, 0.15f, 0.75f}, {0.05f, 0.70f, 0.70f}, {0.90f, 0.40f, 0.05f}, {0.80f, 0.80f, 0.80f},
    };
    memcpy(rgb, pal[i % 8], sizeof pal[0]);
}

int fg_raster_paint_field(const fg_field *f, size_t nv, float *out, char *err, size_t err_len) {
    if (!f || f->domain != FG_FIELD_VERTICES) {
        fg_err_set(err, err_len,
                   "paint field must be a per-vertex field (fg.field with domain "
                   "vertices)");
        return FG_EINVAL;
    }
    if (f->count != nv || f->channels == 0 || !f->data) {
        fg_err_set(err, err_len,
                   "paint field has %zu elements × %zu channels but the mesh has %zu "
                   "vertices",
                   f->count, f->channels, nv);
        return FG_EINVAL;
    }
    for (size_t i = 0; i < nv; i++) {
        float c[3] = {0, 0, 0}, sum = 0;
        for (size_t ch = 0; ch < f->channels; ch++) {
            float w = f->data[i * f->channels + ch], p[3];
            if (!isfinite(w)) {
                fg_err_set(err, err_len, "paint field value at vertex %zu, channel %zu is not finite", i, ch);
                return FG_EINVAL;
            }
            fg_raster_palette(ch, p);
            for (int k = 0; k < 3; k++) c[k] += w * p[k];
            sum += w;
        }
        if (sum <= 0) { c[0] = c[1] = c[2] = 0.35f; }
        memcpy(out + 3 * i, c, sizeof c);
    }
    return FG_OK;
}
