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

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image_write.h>

#define FG_PI_F 3.14159265358979f
#define SUB_BITS 4                 /* 28.4 fixed-point screen coordinates */
#define SUB_ONE (1 << SUB_BITS)
#define SRGB_LUT_SIZE 4096
#define CLAMP_PX 400000.0f         /* keeps edge products far below 2^63 */

struct fg_raster {
    int w, h, ss, sw, sh;          /* image size, samples per side, sample grid */
    fg_raster_opts o;
    float key[3], fill[3];         /* unit light directions, camera space */
    uint32_t *color;               /* sw × sh packed 0x00BBGGRR samples */
    float *depth;                  /* sw × sh inverse view depth, 0 = empty */
    uint32_t *bg_row;              /* background sample colour per sample row */
    uint8_t *bg_rgb;               /* resolved background image, w × h × 3 */
    int dx0, dy0, dx1, dy1;        /* sample rect drawn last frame, [x0,x1) */
    float srgb[SRGB_LUT_SIZE + 1]; /* linear [0,1] -> sRGB [0,255] */

    /* mesh */
    size_t nv, nt;
    uint32_t *idx;
    uint8_t *parts;
    float *albedo_mesh, *albedo;   /* V × 3 linear */
    float *rest;                   /* V × 3 rest positions */
    float bmin[3], bmax[3], radius;
    int has_mouth;                 /* parts mark lips / mouth inside / teeth */
    uint32_t *weld;                /* V: first vertex at the same rest position and part */
    int has_weld;                  /* any vertex welded to another (UV seams) */
    int closed;                    /* every edge has two triangles: back faces never show */

    /* per-frame scratch, sized at set_mesh */
    float *pc;                     /* V × 3 camera-space positions (z toward viewer) */
    float *nrm;                    /* V × 3 */
    float *lit;                    /* V × 3 sRGB 0..255 */
    int64_t *fx, *fy;              /* V fixed-point sample coordinates */
    float *iz;                     /* V inverse view depth */

    char err[FG_RASTER_ERR_LEN];
};

static void set_err(char *dst, size_t n, const char *fmt, ...) {
    if (!dst || n == 0) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dst, n, fmt, ap);
    va_end(ap);
}
#define RERR(r, ...) set_err((r)->err, sizeof (r)->err, __VA_ARGS__)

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

static int finite3(const float *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static int normalize3(float *v) {
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(l > 0.0f)) return -1;
    v[0] /= l; v[1] /= l; v[2] /= l;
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

/* Resolve samples of rows [y0,y1) × [x0,x1) (pixel coordinates) into rgb. */
static void resolve_rect(const fg_raster *r, uint8_t *rgb, int x0, int x1, int y0, int y1) {
    for (int y = y0; y < y1; y++) {
        uint8_t *o = rgb + ((size_t)y * r->w + x0) * 3;
        if (r->ss == 1) {
            const uint32_t *s = r->color + (size_t)y * r->sw + x0;
            for (int x = x0; x < x1; x++, s++, o += 3) {
                o[0] = (uint8_t)(*s); o[1] = (uint8_t)(*s >> 8); o[2] = (uint8_t)(*s >> 16);
            }
            continue;
        }
        const uint32_t *s0 = r->color + (size_t)(2 * y) * r->sw + 2 * x0;
        const uint32_t *s1 = s0 + r->sw;
        for (int x = x0; x < x1; x++, s0 += 2, s1 += 2, o += 3) {
            /* Sum R and B in separate 16-bit lanes and G on its own: no carries. */
            uint32_t rb = (s0[0] & 0xFF00FFu) + (s0[1] & 0xFF00FFu) + (s1[0] & 0xFF00FFu) + (s1[1] & 0xFF00FFu);
            uint32_t g = (s0[0] & 0xFF00u) + (s0[1] & 0xFF00u) + (s1[0] & 0xFF00u) + (s1[1] & 0xFF00u);
            o[0] = (uint8_t)(((rb & 0x3FFu) + 2) >> 2);
            o[1] = (uint8_t)((((g >> 8) & 0x3FFu) + 2) >> 2);
            o[2] = (uint8_t)((((rb >> 16) & 0x3FFu) + 2) >> 2);
        }
    }
}

static void clear_rect(fg_raster *r, int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; y++) {
        uint32_t *c = r->color + (size_t)y * r->sw;
        float *d = r->depth + (size_t)y * r->sw;
        uint32_t bg = r->bg_row[y];
        for (int x = x0; x < x1; x++) c[x] = bg;
        memset(d + x0, 0, (size_t)(x1 - x0) * sizeof *d);
    }
}

fg_raster *fg_raster_create(int width, int height, const fg_raster_opts *opts,
                            char err[FG_RASTER_ERR_LEN]) {
    if (width < 1 || height < 1 || width > FG_RASTER_MAX_SIDE || height > FG_RASTER_MAX_SIDE) {
        set_err(err, FG_RASTER_ERR_LEN, "image size %d×%d is out of range: width and height must be 1..%d",
                width, height, FG_RASTER_MAX_SIDE);
        return NULL;
    }
    fg_raster_opts o;
    if (opts) o = *opts; else fg_raster_opts_default(&o);
    if (o.antialias != 1 && o.antialias != 2) {
        set_err(err, FG_RASTER_ERR_LEN, "antialias must be 1 (off) or 2 (2×2 supersampling), got %d", o.antialias);
        return NULL;
    }
    float key[3] = {o.key_dir[0], o.key_dir[1], o.key_dir[2]};
    float fill[3] = {o.fill_dir[0], o.fill_dir[1], o.fill_dir[2]};
    if (!finite3(key) || !finite3(fill) || normalize3(key) || normalize3(fill)) {
        set_err(err, FG_RASTER_ERR_LEN, "light directions must be finite and non-zero");
        return NULL;
    }
    const float scal[5] = {o.key_intensity, o.fill_intensity, o.ambient, o.specular, o.shininess};
    for (int k = 0; k < 5; k++)
        if (!isfinite(scal[k]) || scal[k] < 0) {
            set_err(err, FG_RASTER_ERR_LEN, "light intensities and shininess must be finite and >= 0");
            return NULL;
        }
    if (!finite3(o.background_top) || !finite3(o.background_bottom)) {
        set_err(err, FG_RASTER_ERR_LEN, "background colours must be finite");
        return NULL;
    }
    fg_raster *r = calloc(1, sizeof *r);
    if (!r) goto nomem;
    r->w = width; r->h = height; r->ss = o.antialias;
    r->sw = width * r->ss; r->sh = height * r->ss;
    r->o = o;
    memcpy(r->key, key, sizeof key);
    memcpy(r->fill, fill, sizeof fill);
    size_t ns = (size_t)r->sw * (size_t)r->sh;
    r->color = malloc(ns * sizeof *r->color);
    r->depth = malloc(ns * sizeof *r->depth);
    r->bg_row = malloc((size_t)r->sh * sizeof *r->bg_row);
    r->bg_rgb = malloc((size_t)width * height * 3);
    if (!r->color || !r->depth || !r->bg_row || !r->bg_rgb) goto nomem;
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
    clear_rect(r, 0, 0, r->sw, r->sh);
    resolve_rect(r, r->bg_rgb, 0, width, 0, height);
    return r;
nomem:
    fg_raster_destroy(r);
    set_err(err, FG_RASTER_ERR_LEN, "out of memory for a %d×%d renderer", width, height);
    return NULL;
}

static void free_mesh(fg_raster *r) {
    free(r->idx); free(r->parts); free(r->albedo_mesh); free(r->albedo); free(r->rest);
    free(r->weld); r->weld = NULL;
    free(r->pc); free(r->nrm); free(r->lit); free(r->fx); free(r->fy); free(r->iz);
    r->idx = NULL; r->parts = NULL; r->albedo_mesh = r->albedo = r->rest = NULL;
    r->pc = r->nrm = r->lit = r->iz = NULL; r->fx = r->fy = NULL;
    r->nv = r->nt = 0;
}

void fg_raster_destroy(fg_raster *r) {
    if (!r) return;
    free_mesh(r);
    free(r->color); free(r->depth); free(r->bg_row); free(r->bg_rgb);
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
typedef struct weld_key { int64_t p[3]; uint32_t part, i; } weld_key;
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
        if (j - i != 2) { *closed = 0; break; }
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
            RERR(r, "mesh triangle %zu has vertex index %u out of range (vertex count %zu)",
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
    if (!r->weld || !r->idx || !r->parts || !r->albedo_mesh || !r->albedo || !r->rest || !r->pc || !r->nrm ||
        !r->lit || !r->fx || !r->fy || !r->iz) {
        free_mesh(r);
        RERR(r, "out of memory for a mesh of %zu vertices", nv);
        return FG_ENOMEM;
    }
    r->nv = nv; r->nt = nt;
    memcpy(r->idx, m->indices, nt * 3 * sizeof *r->idx);
    if (m->parts) memcpy(r->parts, m->parts, nv);
    memcpy(r->rest, m->positions, nv * 3 * sizeof(float));
    r->has_mouth = 0;
    for (size_t i = 0; i < nv; i++) {
        int p = r->parts[i];
        if (p == FG_PART_LIP || p == FG_PART_MOUTH_INSIDE || p == FG_PART_TEETH) r->has_mouth = 1;
        float c[3];
        if (m->colors) {
            for (int k = 0; k < 3; k++) c[k] = m->colors[3 * i + k] < 0 ? 0 : m->colors[3 * i + k] > 1 ? 1 : m->colors[3 * i + k];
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
    if (!r->nv) { RERR(r, "no mesh set"); return FG_EINVAL; }
    if (!colors) {
        memcpy(r->albedo, r->albedo_mesh, r->nv * 3 * sizeof(float));
        return FG_OK;
    }
    for (size_t i = 0; i < 3 * r->nv; i++) {
        if (!isfinite(colors[i])) { RERR(r, "albedo of vertex %zu is not finite", i / 3); return FG_EINVAL; }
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

/* Rasterize one triangle whose fixed-point vertices a,b,c have positive
 * area in sample space (x right, y down).  col = per-vertex sRGB*256 (NULL:
 * flat colour `flat`). */
static void draw_tri(fg_raster *r, int ia, int ib, int ic, const float *ca, const float *cb,
                     const float *cc, uint32_t flat, int flat_only, int64_t area) {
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
    if (px0 < 0) px0 = 0;
    if (py0 < 0) py0 = 0;
    if (px1 > r->sw - 1) px1 = r->sw - 1;
    if (py1 > r->sh - 1) py1 = r->sh - 1;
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
            cdx[k] = (uint32_t)(int32_t)lrint(dx * 65536.0);
            cdy[k] = (uint32_t)(int32_t)lrint(dy * 65536.0);
            c0[k] = (uint32_t)(int32_t)lrint(v0 * 65536.0);
        }

    const int64_t width = px1 - px0;
    for (int64_t y = py0; y <= py1; y++) {
        /* The covered span of this row, exactly: for each edge the first or
         * last step n where row + stepx*n >= 0 (integer division, no
         * rounding, so the fill rule holds). */
        int64_t lo = 0, hi = width;
        for (int k = 0; k < 3; k++) {
            const int64_t e = row[k], s = stepx[k];
            if (s > 0) {
                if (e < 0) { int64_t n = (-e + s - 1) / s; if (n > lo) lo = n; }
            } else if (s < 0) {
                if (e < 0) { hi = -1; break; }
                int64_t n = e / -s;
                if (n < hi) hi = n;
            } else if (e < 0) {
                hi = -1;
                break;
            }
        }
        const int64_t n = y - py0;
        row[0] += stepy[0]; row[1] += stepy[1]; row[2] += stepy[2];
        if (lo > hi) continue;
        float z = (float)(z0 + zdy * (double)n + zdx * (double)lo);
        uint32_t *crow = r->color + (size_t)y * r->sw + px0;
        float *drow = r->depth + (size_t)y * r->sw + px0;
        if (flat_only) {
            for (int64_t x = lo; x <= hi; x++, z += fzdx)
                if (z > drow[x]) { drow[x] = z; crow[x] = flat; }
            continue;
        }
        uint32_t cr = c0[0] + cdy[0] * (uint32_t)n + cdx[0] * (uint32_t)lo;
        uint32_t cg = c0[1] + cdy[1] * (uint32_t)n + cdx[1] * (uint32_t)lo;
        uint32_t cbl = c0[2] + cdy[2] * (uint32_t)n + cdx[2] * (uint32_t)lo;
        for (int64_t x = lo; x <= hi; x++) {
            if (z > drow[x]) {
                int32_t vr = (int32_t)cr >> 16, vg = (int32_t)cg >> 16, vb = (int32_t)cbl >> 16;
                vr = vr < 0 ? 0 : vr > 255 ? 255 : vr;
                vg = vg < 0 ? 0 : vg > 255 ? 255 : vg;
                vb = vb < 0 ? 0 : vb > 255 ? 255 : vb;
                drow[x] = z;
                crow[x] = (uint32_t)vr | (uint32_t)vg << 8 | (uint32_t)vb << 16;
            }
            z += fzdx;
            cr += cdx[0]; cg += cdx[1]; cbl += cdx[2];
        }
    }
}

int fg_raster_draw(fg_raster *r, const float *pos, const fg_camera *cam, uint8_t *rgb) {
    r->err[0] = 0;
    if (!r->nv) { RERR(r, "no mesh set"); return FG_EINVAL; }
    if (!pos || !cam || !rgb) { RERR(r, "missing positions, camera or output image"); return FG_EINVAL; }
    if (!isfinite(cam->yaw_deg) || !isfinite(cam->pitch_deg) || !isfinite(cam->distance) ||
        !isfinite(cam->fov_deg) || !finite3(cam->target)) {
        RERR(r, "camera has a non-finite value");
        return FG_EINVAL;
    }
    float fov = fov_or_default(cam->fov_deg);
    if (!(fov < 170.0f)) { RERR(r, "camera fov %g° is out of range (0, 170)", (double)fov); return FG_EINVAL; }
    if (cam->pitch_deg <= -89.9f || cam->pitch_deg >= 89.9f) {
        RERR(r, "camera pitch %g° is out of range (-89.9, 89.9)", (double)cam->pitch_deg);
        return FG_EINVAL;
    }
    const size_t nv = r->nv;
    for (size_t i = 0; i < nv; i++)
        if (!finite3(pos + 3 * i)) {
            RERR(r, "vertex %zu has a non-finite position (%g, %g, %g)", i,
                 (double)pos[3 * i], (double)pos[3 * i + 1], (double)pos[3 * i + 2]);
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
            RERR(r, "camera is inside or too close to the mesh: vertex %zu is %.4g units in front of the "
                 "camera (needs > %.4g); move the camera back (distance %.4g)",
                 i, (double)-p[2], (double)near, (double)framed.distance);
            return FG_EINVAL;
        }
    }

    /* Smooth normals from the deformed positions (area weighted). */
    memset(r->nrm, 0, nv * 3 * sizeof(float));
    for (size_t t = 0; t < r->nt; t++) {
        const uint32_t a = r->idx[3 * t], b = r->idx[3 * t + 1], c = r->idx[3 * t + 2];
        const float *pa = r->pc + 3 * a, *pb = r->pc + 3 * b, *pcc = r->pc + 3 * c;
        const float u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        const float v[3] = {pcc[0] - pa[0], pcc[1] - pa[1], pcc[2] - pa[2]};
        const float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        for (int k = 0; k < 3; k++) { r->nrm[3 * a + k] += n[k]; r->nrm[3 * b + k] += n[k]; r->nrm[3 * c + k] += n[k]; }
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

    /* Lighting per vertex, then projection. */
    const float focal = (float)r->sh * 0.5f / tanf(fov * 0.5f * FG_PI_F / 180.0f);
    const float cx = (float)r->sw * 0.5f, cy = (float)r->sh * 0.5f;
    const fg_raster_opts *o = &r->o;
    float hk[3];
    for (size_t i = 0; i < nv; i++) {
        float *n = r->nrm + 3 * i;
        const float *p = r->pc + 3 * i;
        if (normalize3(n)) { n[0] = 0; n[1] = 0; n[2] = 1; }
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
        if (part == FG_PART_MOUTH_INSIDE) { occl = 0.28f; spec_k = 0.0f; }
        else if (part == FG_PART_TEETH) { occl = 0.7f; spec_k *= 0.5f; }
        else if (part == FG_PART_EYE) { spec_k *= 3.0f; shin *= 4.0f; }
        else if (part == FG_PART_LIP) { spec_k *= 1.5f; }
        float spec = 0.0f;
        if (onset > 0 && spec_k > 0) {
            for (int k = 0; k < 3; k++) hk[k] = r->key[k] + v[k];
            if (!normalize3(hk)) {
                float nh = n[0] * hk[0] + n[1] * hk[1] + n[2] * hk[2];
                if (nh > 0) spec = onset * spec_k * o->key_intensity * powf(nh, shin);
            }
        }
        const float shade = (o->ambient + o->key_intensity * dk + o->fill_intensity * df) * occl;
        for (int k = 0; k < 3; k++) {
            float l = r->albedo[3 * i + k] * shade + spec;
            l = l < 0 ? 0 : l > 1 ? 1 : l;
            r->lit[3 * i + k] = r->srgb[(int)(l * SRGB_LUT_SIZE + 0.5f)];
        }
        const float zv = -p[2];
        float sxf = cx + focal * p[0] / zv, syf = cy - focal * p[1] / zv;
        sxf = sxf < -CLAMP_PX ? -CLAMP_PX : sxf > CLAMP_PX ? CLAMP_PX : sxf;
        syf = syf < -CLAMP_PX ? -CLAMP_PX : syf > CLAMP_PX ? CLAMP_PX : syf;
        r->fx[i] = (int64_t)lrintf(sxf * SUB_ONE);
        r->fy[i] = (int64_t)lrintf(syf * SUB_ONE);
        r->iz[i] = 1.0f / zv;
    }

    /* Screen rectangles: everything drawn, and the mouth (where back faces
     * may show through the opening). */
    int64_t bx0 = INT64_MAX, by0 = INT64_MAX, bx1 = INT64_MIN, by1 = INT64_MIN;
    int64_t mx0 = INT64_MAX, my0 = INT64_MAX, mx1 = INT64_MIN, my1 = INT64_MIN;
    for (size_t i = 0; i < nv; i++) {
        const int64_t x = r->fx[i], y = r->fy[i];
        if (x < bx0) bx0 = x;
        if (x > bx1) bx1 = x;
        if (y < by0) by0 = y;
        if (y > by1) by1 = y;
        const int p = r->parts[i];
        if (p == FG_PART_LIP || p == FG_PART_MOUTH_INSIDE || p == FG_PART_TEETH) {
            if (x < mx0) mx0 = x;
            if (x > mx1) mx1 = x;
            if (y < my0) my0 = y;
            if (y > my1) my1 = y;
        }
    }
    clear_rect(r, r->dx0, r->dy0, r->dx1, r->dy1);
    {
        int64_t x0 = (bx0 >> SUB_BITS) - 1, y0 = (by0 >> SUB_BITS) - 1;
        int64_t x1 = (bx1 >> SUB_BITS) + 2, y1 = (by1 >> SUB_BITS) + 2;
        /* Whole pixels only, so the resolve covers every touched sample. */
        x0 -= x0 % r->ss; y0 -= y0 % r->ss;
        r->dx0 = (int)(x0 < 0 ? 0 : x0 > r->sw ? r->sw : x0);
        r->dy0 = (int)(y0 < 0 ? 0 : y0 > r->sh ? r->sh : y0);
        r->dx1 = (int)(x1 < r->dx0 ? r->dx0 : x1 > r->sw ? r->sw : x1);
        r->dy1 = (int)(y1 < r->dy0 ? r->dy0 : y1 > r->sh ? r->sh : y1);
    }

    const uint32_t dark = 0x0A0C1Au; /* back faces seen through an opening */
    for (size_t t = 0; t < r->nt; t++) {
        int a = (int)r->idx[3 * t], b = (int)r->idx[3 * t + 1], c = (int)r->idx[3 * t + 2];
        int64_t area = (r->fx[b] - r->fx[a]) * (r->fy[c] - r->fy[a]) - (r->fx[c] - r->fx[a]) * (r->fy[b] - r->fy[a]);
        if (area == 0) continue;
        if (area < 0) {
            /* Counter-clockwise in the model = clockwise on a y-down screen: front. */
            draw_tri(r, a, c, b, r->lit + 3 * a, r->lit + 3 * c, r->lit + 3 * b, 0, 0, -area);
        } else if (!r->closed) {
            if (r->has_mouth) {
                int64_t tx0 = r->fx[a], tx1 = r->fx[a], ty0 = r->fy[a], ty1 = r->fy[a];
                const int o2[2] = {b, c};
                for (int k = 0; k < 2; k++) {
                    if (r->fx[o2[k]] < tx0) tx0 = r->fx[o2[k]];
                    if (r->fx[o2[k]] > tx1) tx1 = r->fx[o2[k]];
                    if (r->fy[o2[k]] < ty0) ty0 = r->fy[o2[k]];
                    if (r->fy[o2[k]] > ty1) ty1 = r->fy[o2[k]];
                }
                if (tx1 < mx0 || tx0 > mx1 || ty1 < my0 || ty0 > my1) continue;
            }
            draw_tri(r, a, b, c, NULL, NULL, NULL, dark, 1, area);
        }
    }

    /* Resolve: background outside the drawn rectangle. */
    const int ox0 = r->dx0 / r->ss, oy0 = r->dy0 / r->ss;
    const int ox1 = (r->dx1 + r->ss - 1) / r->ss, oy1 = (r->dy1 + r->ss - 1) / r->ss;
    const size_t row_bytes = (size_t)r->w * 3;
    for (int y = 0; y < r->h; y++) {
        uint8_t *dst = rgb + (size_t)y * row_bytes;
        const uint8_t *bg = r->bg_rgb + (size_t)y * row_bytes;
        if (y < oy0 || y >= oy1 || ox0 >= ox1) { memcpy(dst, bg, row_bytes); continue; }
        memcpy(dst, bg, (size_t)ox0 * 3);
        memcpy(dst + (size_t)ox1 * 3, bg + (size_t)ox1 * 3, (size_t)(r->w - ox1) * 3);
    }
    if (ox0 < ox1 && oy0 < oy1) resolve_rect(r, rgb, ox0, ox1, oy0, oy1);
    return FG_OK;
}

int fg_raster_eval_motion(const fg_motion *m, const float *base, size_t nv, size_t frame,
                          float *out, char *err, size_t err_len) {
    const size_t d = 3 * nv;
    memcpy(out, base, d * sizeof(float));
    if (!m) return FG_OK;
    if (m->space != FG_SPACE_VERTICES) {
        set_err(err, err_len, "motion is in marker space; the renderer needs a vertex-space motion "
                "(connect the deformer's output)");
        return FG_EINVAL;
    }
    if (m->dim != d) {
        set_err(err, err_len, "motion has dimension %zu but the mesh has %zu vertices (needs %zu)",
                m->dim, nv, d);
        return FG_EINVAL;
    }
    if (frame >= m->frames) {
        set_err(err, err_len, "frame %zu is past the motion's %zu frames", frame, m->frames);
        return FG_EINVAL;
    }
    if (m->shape_count && (!m->shapes || !m->weights)) {
        set_err(err, err_len, "motion has %zu shapes but no shape or weight data", m->shape_count);
        return FG_EINVAL;
    }
    const float *w = m->weights + frame * m->shape_count;
    for (size_t j = 0; j < m->shape_count; j++) {
        const float wj = w[j];
        if (wj == 0.0f) continue; /* region / viseme shapes are often idle */
        const float *s = m->shapes + j * d;
        for (size_t k = 0; k < d; k++) out[k] += wj * s[k];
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
        set_err(err, err_len, "paint field must be a per-vertex field (fg.field with domain vertices)");
        return FG_EINVAL;
    }
    if (f->count != nv || f->channels == 0 || !f->data) {
        set_err(err, err_len, "paint field has %zu elements × %zu channels but the mesh has %zu vertices",
                f->count, f->channels, nv);
        return FG_EINVAL;
    }
    for (size_t i = 0; i < nv; i++) {
        float c[3] = {0, 0, 0}, sum = 0;
        for (size_t ch = 0; ch < f->channels; ch++) {
            float w = f->data[i * f->channels + ch], p[3];
            if (!isfinite(w)) {
                set_err(err, err_len, "paint field value at vertex %zu, channel %zu is not finite", i, ch);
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

int fg_raster_write_png(const char *path, int w, int h, const uint8_t *rgb, char *err, size_t err_len) {
    if (w < 1 || h < 1 || !rgb) {
        set_err(err, err_len, "%s: cannot write an empty %d×%d image", path, w, h);
        return FG_EINVAL;
    }
    errno = 0;
    if (!stbi_write_png(path, w, h, 3, rgb, w * 3)) {
        set_err(err, err_len, "%s: cannot write PNG%s%s", path, errno ? ": " : "", errno ? strerror(errno) : "");
        return FG_EIO;
    }
    return FG_OK;
}

int fg_raster_write_png_atomic(const char *path, int w, int h, const uint8_t *rgb, char *err, size_t err_len) {
    size_t n = strlen(path) + 5;
    char *tmp = malloc(n);
    if (!tmp) { set_err(err, err_len, "%s: out of memory", path); return FG_ENOMEM; }
    snprintf(tmp, n, "%s.tmp", path);
    int rc = fg_raster_write_png(tmp, w, h, rgb, err, err_len);
    if (rc == FG_OK && rename(tmp, path) != 0) {
        set_err(err, err_len, "%s: cannot rename %s into place: %s", path, tmp, strerror(errno));
        rc = FG_EIO;
    }
    if (rc != FG_OK) remove(tmp);
    free(tmp);
    return rc;
}
