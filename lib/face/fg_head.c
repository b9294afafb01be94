/* fg_head — assembles the default head mesh (see fg_head.h). */
#include "fg_head.h"

#include "fg_capture_layout.h"
#include "fg_facecoords.h"
#include "fg_head_shape.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* Growable output arrays. */
typedef struct builder {
    float *pos, *col;
    uint8_t *part, *side;
    size_t nv, cap_v;
    uint32_t *tri;
    size_t nt, cap_t;
    int oom;
} builder;

static uint32_t add_vertex(builder *b, const double p[3], int part) {
    if (b->nv == b->cap_v) {
        size_t cap = b->cap_v ? 2 * b->cap_v : 4096;
        float *pos = realloc(b->pos, cap * 3 * sizeof(float));
        if (pos) b->pos = pos;
        float *col = realloc(b->col, cap * 3 * sizeof(float));
        if (col) b->col = col;
        uint8_t *pt = realloc(b->part, cap);
        if (pt) b->part = pt;
        uint8_t *sd = realloc(b->side, cap);
        if (sd) b->side = sd;
        if (!pos || !col || !pt || !sd) {
            b->oom = 1;
            return 0;
        }
        b->cap_v = cap;
    }
    size_t i = b->nv++;
    for (int c = 0; c < 3; c++) {
        b->pos[3 * i + c] = (float)p[c];
        b->col[3 * i + c] = 0;
    }
    b->part[i] = (uint8_t)part;
    b->side[i] = 0;
    return (uint32_t)i;
}

static void add_tri(builder *b, uint32_t a, uint32_t c, uint32_t d) {
    if (b->nt == b->cap_t) {
        size_t cap = b->cap_t ? 2 * b->cap_t : 8192;
        uint32_t *t = realloc(b->tri, cap * 3 * sizeof(uint32_t));
        if (!t) {
            b->oom = 1;
            return;
        }
        b->tri = t;
        b->cap_t = cap;
    }
    uint32_t *t = &b->tri[3 * b->nt++];
    t[0] = a;
    t[1] = c;
    t[2] = d;
}

/* Signed volume of triangles [t0, t1) (positive = outward). */
static double signed_volume(const builder *b, size_t t0, size_t t1) {
    double v = 0;
    for (size_t t = t0; t < t1; t++) {
        const float *p = &b->pos[3 * b->tri[3 * t]], *q = &b->pos[3 * b->tri[3 * t + 1]],
                    *r = &b->pos[3 * b->tri[3 * t + 2]];
        v += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) +
              p[2] * (q[0] * r[1] - q[1] * r[0])) /
             6.0;
    }
    return v;
}

/* Make a closed component [t0, t1) face outward. */
static void orient_outward(builder *b, size_t t0, size_t t1) {
    if (signed_volume(b, t0, t1) >= 0) return;
    for (size_t t = t0; t < t1; t++) {
        uint32_t x = b->tri[3 * t + 1];
        b->tri[3 * t + 1] = b->tri[3 * t + 2];
        b->tri[3 * t + 2] = x;
    }
}

/* Grid spacing: rows and columns are placed with a density that is high
 * over the face, higher still over the eyelids (their rims are cut by the
 * eyeballs, so cells there set how smooth the opening looks), and low at
 * the back and the poles.  Rows are spaced on the skin, not in angle: where
 * the ray origin rises fast (fg_head_shape_origin) one radian of latitude
 * covers more skin, and gets as many more rows. */
#define EYE_LAT 0.319 /* direction of the eye centre (fg_head_shape_origin) */
#define EYE_LON 0.459
#define FACE_RADIUS 90.0 /* typical distance of the face from the ray origins */
static double skin_per_lat(double f) {
    double c2 = cos(f) * cos(f);
    return (FACE_RADIUS + c2 * fg_head_shape_origin_rate(sin(f))) / (FACE_RADIUS + c2 * FG_HEAD_ORIGIN_RISE);
}
static double density_lat(double f) {
    double e = (f - EYE_LAT) / 0.045, m = f / 0.25;
    return (0.25 + 0.75 * cos(f)) * (1 + 2.5 * exp(-e * e) + 0.6 * exp(-m * m)) * skin_per_lat(f);
}
static double density_lon(double l) {
    double e = (fabs(l) - EYE_LON) / 0.13, m = l / 0.3;
    return (0.3 + 0.35 * (1 + cos(l))) * (1 + 0.9 * exp(-e * e) + 0.5 * exp(-m * m));
}

/* n + 1 nodes from lo to hi with spacing inversely proportional to
 * density: invert the cumulative integral (midpoint rule, fine steps). */
static void place_nodes(double (*density)(double), double lo, double hi, int n, double *out) {
    enum { STEPS = 20000 };
    double total = 0, h = (hi - lo) / STEPS;
    for (int k = 0; k < STEPS; k++) total += density(lo + (k + 0.5) * h) * h;
    double acc = 0;
    int node = 1;
    out[0] = lo;
    for (int k = 0; k < STEPS && node < n; k++) {
        double x0 = lo + k * h, step = density(x0 + 0.5 * h) * h;
        while (node < n && acc + step >= total * node / n) {
            out[node] = x0 + h * (total * node / n - acc) / step;
            node++;
        }
        acc += step;
    }
    out[n] = hi;
}

static void set_color(builder *b, uint32_t i, double r, double g, double bl) {
    b->col[3 * i] = (float)r;
    b->col[3 * i + 1] = (float)g;
    b->col[3 * i + 2] = (float)bl;
}

/* Smoothstep of x clamped to [0, 1]. */
static double smoothstep_c(double x) {
    x = x < 0 ? 0 : (x > 1 ? 1 : x);
    return x * x * (3 - 2 * x);
}

static void mix(double *c, const double *o, double w) {
    for (int k = 0; k < 3; k++) c[k] = c[k] * (1 - w) + o[k] * w;
}

static const double SKIN[3] = {0.62, 0.40, 0.30}, LIP[3] = {0.50, 0.19, 0.17}, BROW[3] = {0.11, 0.065, 0.04},
                    LID[3] = {0.58, 0.365, 0.28}, NOSTRIL[3] = {0.16, 0.07, 0.05}, MOUTH[3] = {0.20, 0.035, 0.035},
                    TEETH[3] = {0.80, 0.77, 0.66}, LASH[3] = {0.16, 0.09, 0.07};

/* Part and colour of a skin grid vertex from where it lies. */
static void classify_skin(builder *b, uint32_t i, double mouth_lon) {
    double p[3] = {b->pos[3 * i], b->pos[3 * i + 1], b->pos[3 * i + 2]};
    double c[3] = {SKIN[0], SKIN[1], SKIN[2]};
    int part = FG_PART_SKIN;
    double lid = fg_head_shape_eyelid(p), brow = fg_head_shape_brow(p), nos = fg_head_shape_nostril(p);
    int lip_side;
    double lip = fg_head_shape_lip(p, mouth_lon, &lip_side);
    if (lid > 0) mix(c, LID, lid);
    if (lid > 0.5) part = FG_PART_EYELID;
    if (p[2] > 10) {
        /* The lid margin darkens smoothly toward the opening (a lash line);
         * deep under the eyeball the hidden lid skin is dark.  Both ramps
         * span several grid cells: a colour step at the rim, which the
         * eyeball cuts across cell by cell, showed as a dark sawtooth. */
        double sd = fg_head_shape_eye_sd(p);
        if (sd < 2.5) mix(c, LASH, 0.45 * (1 - smoothstep_c((sd + 1.0) / 3.5)));
        if (sd < -2.0) mix(c, MOUTH, 0.8);
    }
    if (brow > 0) mix(c, BROW, 0.85 * brow);
    if (brow > 0.5) part = FG_PART_BROW;
    if (nos > 0) mix(c, NOSTRIL, 0.8 * nos);
    if (lip > 0) mix(c, LIP, lip);
    if (lip >= 0.5) {
        part = FG_PART_LIP;
        b->side[i] = (uint8_t)lip_side;
    }
    b->part[i] = (uint8_t)part;
    set_color(b, i, c[0], c[1], c[2]);
}

/* Mouth bag ellipsoid, centred on the lips' contact line.  Its opening (the
 * ring at BAG_BETA0 from the front) is about 0.7 of the mouth's width, lies
 * behind the front teeth (z 35.4) and spans more than their height, so the
 * inner lips run above and below the teeth into it. */
static const double BAG_C[3] = {0, FG_HEAD_CENTER_Y, 17}, BAG_A[3] = {26, 17, 26};
#define BAG_BETA0 (PI / 4)

static void bag_point(double beta, double gamma, double out[3]) {
    out[0] = BAG_C[0] + BAG_A[0] * sin(beta) * cos(gamma);
    out[1] = BAG_C[1] + BAG_A[1] * sin(beta) * sin(gamma);
    out[2] = BAG_C[2] + BAG_A[2] * cos(beta);
}

typedef struct grid {
    int nlon, nlat, jm, i0, i1, ic;
    double *lat, *lon; /* nlat + 1 row latitudes, nlon + 1 column longitudes */
    size_t row0, top, dup0;
    double mouth_lon;
} grid;

static uint32_t gvid(const grid *g, int j, int i, int below_mouth) {
    i = ((i % g->nlon) + g->nlon) % g->nlon;
    if (j == 0) return 0;
    if (j == g->nlat) return (uint32_t)g->top;
    if (j == g->jm && below_mouth && i > g->i0 && i < g->i1) return (uint32_t)(g->dup0 + (size_t)(i - g->i0 - 1));
    return (uint32_t)(g->row0 + (size_t)(j - 1) * (size_t)g->nlon + (size_t)i);
}

static double dir_lon(const grid *g, int i) { return g->lon[((i % g->nlon) + g->nlon) % g->nlon]; }

static void skin_point(double lat, double lon, double mouth_lon, double p[3]) {
    double d[3] = {cos(lat) * sin(lon), sin(lat), cos(lat) * cos(lon)};
    double r = fg_head_shape_radius(d, mouth_lon), o[3];
    fg_head_shape_origin(d, o);
    for (int c = 0; c < 3; c++) p[c] = o[c] + r * d[c];
}

/* Eye rims.  Inside the opening the lid skin dives behind the eyeball
 * within about a millimetre, less than a grid cell, so where the eyeball
 * cuts the skin depends on how each cell straddles the opening: the lid
 * edge came out as a stair-step.  Along every column, of the two rows on
 * either side of a rim, the vertex nearer the rim is moved along its
 * column onto it (bisection in latitude), so the edge runs through grid
 * vertices and follows the opening's curve. */
static void snap_eye_rims(builder *b, const grid *g) {
    for (int i = 0; i < g->nlon; i++) {
        double lon = dir_lon(g, i);
        /* Signs from the unmoved grid: a vertex moved onto one rim must
         * not be taken for a crossing of the next pair.  pa, pb: rows j,
         * j + 1 as placed (row j + 1 is read before anything in this pair
         * moves). */
        int moved_row = -1;
        double pa[3], pb[3];
        uint32_t v1 = gvid(g, 1, i, 0);
        for (int c = 0; c < 3; c++) pa[c] = b->pos[3 * v1 + c];
        for (int j = 1; j + 1 < g->nlat; j++, memcpy(pa, pb, sizeof pa)) {
            uint32_t vb = gvid(g, j + 1, i, 0);
            for (int c = 0; c < 3; c++) pb[c] = b->pos[3 * vb + c];
            if (pa[2] < 10 || pb[2] < 10) continue;
            double sa = fg_head_shape_eye_sd(pa), sb = fg_head_shape_eye_sd(pb);
            if ((sa < 0) == (sb < 0)) continue;
            int row = fabs(sa) < fabs(sb) ? j : j + 1;
            if (row == moved_row) row = row == j ? j + 1 : j; /* each vertex moves once */
            /* Root of sd along the column: false position with the
             * Illinois rule (a few skin evaluations; each costs a ray
             * march).  Where the surface jumps across the rim instead, the
             * vertex goes to the jump's outer end: on the lid, not under
             * the eyeball. */
            double lo = g->lat[j], hi = g->lat[j + 1], slo = sa, shi = sb, q[3], out_lat = NAN;
            int side = 0;
            for (int it = 0; it < 24 && fabs(hi - lo) > 1e-9; it++) {
                double mid = (lo * shi - hi * slo) / (shi - slo);
                if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
                skin_point(mid, lon, g->mouth_lon, q);
                double sm = fg_head_shape_eye_sd(q);
                if ((sm < 0) == (slo < 0)) {
                    lo = mid;
                    slo = sm;
                    if (side == -1) shi *= 0.5;
                    side = -1;
                } else {
                    hi = mid;
                    shi = sm;
                    if (side == 1) slo *= 0.5;
                    side = 1;
                }
                if (fabs(sm) < 1e-4) {
                    out_lat = mid;
                    break;
                } /* on the rim within 0.1 um */
            }
            int jump = isnan(out_lat);
            if (jump) out_lat = slo < 0 ? hi : lo; /* a jump, not a root: its outer end */
            skin_point(out_lat, lon, g->mouth_lon, q);
            /* Across a jump the rays skip the lid's last millimetres: the
             * outer row goes onto the rim over the lid's skin instead. */
            if (jump) {
                double r[3];
                if (fg_head_shape_onto_rim(q, g->mouth_lon, r) == 0) memcpy(q, r, sizeof q);
                row = sa < 0 ? j + 1 : j;
            }
            uint32_t v = gvid(g, row, i, 0);
            for (int c = 0; c < 3; c++) b->pos[3 * v + c] = (float)q[c];
            moved_row = row;
        }
    }
}

/* Which diagonal splits a grid quad a, bb, c, d across an eye rim: the
 * one whose ends lie nearer the rim (1: a-c, 0: bb-d), so the lid edge
 * runs along it; a diagonal from the rim to a vertex behind the eyeball
 * would cut a notch into the lid.  -1 for quads that do not cross a rim. */
static int rim_diagonal(const builder *b, uint32_t a, uint32_t bb, uint32_t c, uint32_t d) {
    const uint32_t q[4] = {a, bb, c, d};
    double sd[4];
    int inside = 0;
    for (int k = 0; k < 4; k++) {
        const float *p = &b->pos[3 * q[k]];
        if (p[2] < 10) return -1;
        double pd[3] = {p[0], p[1], p[2]};
        sd[k] = fg_head_shape_eye_sd(pd);
        inside += sd[k] < 0;
    }
    if (inside == 0 || inside == 4) return -1;
    double ac = fmax(fabs(sd[0]), fabs(sd[2])), bd = fmax(fabs(sd[1]), fabs(sd[3]));
    return ac < bd;
}

static void build_skin(builder *b, grid *g) {
    double pole[3];
    skin_point(-0.5 * PI, 0, g->mouth_lon, pole);
    add_vertex(b, pole, FG_PART_SKIN);
    g->row0 = b->nv;
    for (int j = 1; j < g->nlat; j++) {
        double lat = g->lat[j];
        for (int i = 0; i < g->nlon; i++) {
            double p[3];
            skin_point(lat, dir_lon(g, i), g->mouth_lon, p);
            add_vertex(b, p, FG_PART_SKIN);
        }
    }
    skin_point(0.5 * PI, 0, g->mouth_lon, pole);
    g->top = add_vertex(b, pole, FG_PART_SKIN);
    if (!b->oom) snap_eye_rims(b, g);
    /* The lower rim of the mouth: copies of the slit vertices between the
     * corners (same positions, the lower lip's side). */
    g->dup0 = b->nv;
    for (int i = g->i0 + 1; i < g->i1; i++) {
        uint32_t src = gvid(g, g->jm, i, 0);
        double p[3] = {b->pos[3 * src], b->pos[3 * src + 1], b->pos[3 * src + 2]};
        add_vertex(b, p, FG_PART_LIP);
    }
    if (b->oom) return;
    for (size_t v = 0; v < b->nv; v++) classify_skin(b, (uint32_t)v, g->mouth_lon);
    for (int i = g->i0 + 1; i < g->i1; i++) {
        uint32_t up = gvid(g, g->jm, i, 0), lo = gvid(g, g->jm, i, 1);
        b->part[up] = b->part[lo] = FG_PART_LIP;
        b->side[up] = 1;
        b->side[lo] = 2;
        set_color(b, up, LIP[0], LIP[1], LIP[2]);
        set_color(b, lo, LIP[0], LIP[1], LIP[2]);
    }
    /* Quads; the diagonal is mirrored about the front column so the mesh
     * is left/right symmetric. */
    for (int j = 0; j < g->nlat; j++) {
        for (int i = 0; i < g->nlon; i++) {
            int below = (j + 1 == g->jm);
            uint32_t a = gvid(g, j, i, j == g->jm ? 0 : below), bb = gvid(g, j, i + 1, j == g->jm ? 0 : below);
            uint32_t c = gvid(g, j + 1, i + 1, below), d = gvid(g, j + 1, i, below);
            if (j == 0) {
                add_tri(b, a, c, d);
                continue;
            }
            if (j + 1 == g->nlat) {
                add_tri(b, a, bb, c);
                continue;
            }
            int diag = rim_diagonal(b, a, bb, c, d);
            if (diag < 0) diag = i >= g->ic;
            if (diag) {
                add_tri(b, a, bb, c);
                add_tri(b, a, c, d);
            } else {
                add_tri(b, a, bb, d);
                add_tri(b, bb, c, d);
            }
        }
    }
}

/* Inner lips and the mouth bag, hung on the slit's rim loop. */
static void build_mouth(builder *b, const grid *g, uint32_t **rim_up, uint32_t **rim_lo, size_t *rim_n) {
    int n = g->i1 - g->i0, L = 2 * n;
    enum { K = 4, M = 6 };
    uint32_t *ring = malloc(sizeof(uint32_t) * (size_t)L * (K + M + 1));
    double *t = malloc(sizeof(double) * (size_t)L);
    int *sd = malloc(sizeof(int) * (size_t)L);
    *rim_up = malloc(sizeof(uint32_t) * (size_t)(n + 1));
    *rim_lo = malloc(sizeof(uint32_t) * (size_t)(n + 1));
    if (!ring || !t || !sd || !*rim_up || !*rim_lo) {
        b->oom = 1;
        free(ring);
        free(t);
        free(sd);
        return;
    }
    *rim_n = (size_t)n + 1;
    for (int m = 0; m < L; m++) {
        int col = m <= n ? g->i0 + m : g->i1 - (m - n);
        sd[m] = (m == 0 || m == n) ? 0 : (m < n ? 1 : -1);
        ring[m] = gvid(g, g->jm, col, sd[m] < 0);
        t[m] = dir_lon(g, col) / g->mouth_lon;
        if (t[m] > 1) t[m] = 1;
        if (t[m] < -1) t[m] = -1;
    }
    for (int m = 0; m <= n; m++) {
        (*rim_up)[m] = ring[m];
        (*rim_lo)[m] = ring[(L - m) % L];
    }
    for (int k = 1; k <= K + M; k++) {
        for (int m = 0; m < L; m++) {
            double gam = sd[m] > 0 ? acos(t[m]) : (sd[m] < 0 ? -acos(t[m]) : (t[m] < 0 ? PI : 0));
            double q[3];
            if (k <= K) {
                /* Quadratic Bezier from the slit to the bag opening: the
                 * lips part at once, and the sheet arrives heading back,
                 * so it turns into the bag by less than 90 degrees (a
                 * flat arrival folded back at the corners). */
                double p2[3], tau = (double)k / K;
                const float *p0f = &b->pos[3 * ring[m]];
                double p0[3] = {p0f[0], p0f[1], p0f[2]};
                bag_point(BAG_BETA0, gam, p2);
                double p1[3] = {0.5 * (p0[0] + p2[0]), 0.5 * (p0[1] + p2[1]), p0[2]};
                for (int c = 0; c < 3; c++)
                    q[c] = (1 - tau) * (1 - tau) * p0[c] + 2 * tau * (1 - tau) * p1[c] + tau * tau * p2[c];
            } else {
                double beta = BAG_BETA0 + (PI - BAG_BETA0) * (k - K) / (M + 1.0);
                bag_point(beta, gam, q);
            }
            int part = k <= 2 ? FG_PART_LIP : FG_PART_MOUTH_INSIDE;
            uint32_t v = add_vertex(b, q, part);
            if (b->oom) goto done;
            ring[(size_t)k * L + m] = v;
            const double *c = k <= 2 ? LIP : MOUTH;
            double cc[3] = {c[0], c[1], c[2]};
            if (k == 3) mix(cc, LIP, 0.4);
            set_color(b, v, cc[0], cc[1], cc[2]);
            b->side[v] = (uint8_t)(sd[m] > 0 ? 1 : (sd[m] < 0 ? 2 : 0));
        }
    }
    {
        double back[3];
        bag_point(PI, 0, back);
        uint32_t pole = add_vertex(b, back, FG_PART_MOUTH_INSIDE);
        if (b->oom) goto done;
        set_color(b, pole, MOUTH[0], MOUTH[1], MOUTH[2]);
        for (int k = 0; k < K + M; k++) {
            for (int m = 0; m < L; m++) {
                int m1 = (m + 1) % L;
                uint32_t a0 = ring[(size_t)k * L + m], a1 = ring[(size_t)k * L + m1];
                uint32_t b0 = ring[(size_t)(k + 1) * L + m], b1 = ring[(size_t)(k + 1) * L + m1];
                /* Beside a corner the sheet twists (the lips part there):
                 * split those quads on the other diagonal, which keeps
                 * both halves facing the cavity. */
                if (k == 0 && (m == n - 1 || m == L - 1)) {
                    add_tri(b, a0, b0, b1);
                    add_tri(b, a0, b1, a1);
                } else {
                    add_tri(b, a1, a0, b0);
                    add_tri(b, a1, b0, b1);
                }
            }
        }
        for (int m = 0; m < L; m++)
            add_tri(b, ring[(size_t)(K + M) * L + (m + 1) % L], ring[(size_t)(K + M) * L + m], pole);
    }
done:
    free(ring);
    free(t);
    free(sd);
}

/* A UV sphere eyeball looking along +z, with iris and pupil rings.  The
 * back mirrors the front's rings, so the vertices' centroid is the
 * sphere's centre: an eye turned about its vertices' centre stays in its
 * socket. */
static void build_eye(builder *b, double cx) {
    static const double theta_deg[] = {0,   4.5, 9.0, 11.0, 15,  20,    25,  28.6, 31,  38,    48,  60,    75, 90,
                                       105, 120, 132, 142,  149, 151.4, 155, 160,  165, 169.0, 171, 175.5, 180};
    const int ns = (int)(sizeof theta_deg / sizeof theta_deg[0]), nl = 28;
    size_t t0 = b->nt, v0 = b->nv;
    for (int s = 0; s < ns; s++) {
        double th = theta_deg[s] * PI / 180;
        int count = (s == 0 || s == ns - 1) ? 1 : nl;
        for (int l = 0; l < count; l++) {
            double ph = 2 * PI * l / nl;
            double p[3] = {cx + FG_HEAD_EYEBALL_R * sin(th) * cos(ph),
                           FG_HEAD_EYE_Y + FG_HEAD_EYEBALL_R * sin(th) * sin(ph),
                           FG_HEAD_EYEBALL_Z + FG_HEAD_EYEBALL_R * cos(th)};
            uint32_t v = add_vertex(b, p, FG_PART_EYE);
            if (b->oom) return;
            double deg = theta_deg[s];
            if (deg < 10) set_color(b, v, 0.015, 0.012, 0.010);
            else if (deg < 29) set_color(b, v, 0.16, 0.085, 0.035);
            else set_color(b, v, 0.78, 0.74, 0.70);
        }
    }
    /* vertex of stack s (1..ns-2), slice l */
#define EYE_V(s, l) ((uint32_t)(v0 + 1 + (size_t)((s)-1) * nl + (size_t)(((l) % nl))))
    uint32_t front = (uint32_t)v0, back = (uint32_t)(v0 + 1 + (size_t)(ns - 2) * nl);
    for (int l = 0; l < nl; l++) add_tri(b, front, EYE_V(1, l), EYE_V(1, l + 1));
    for (int s = 1; s + 2 < ns; s++)
        for (int l = 0; l < nl; l++) {
            add_tri(b, EYE_V(s, l), EYE_V(s + 1, l), EYE_V(s + 1, l + 1));
            add_tri(b, EYE_V(s, l), EYE_V(s + 1, l + 1), EYE_V(s, l + 1));
        }
    for (int l = 0; l < nl; l++) add_tri(b, EYE_V(ns - 2, l), back, EYE_V(ns - 2, l + 1));
#undef EYE_V
    orient_outward(b, t0, b->nt);
}

/* A row of teeth: a bar of rounded-rectangle section swept along an arch
 * x = w s, z = zf - depth s^2, s in [-1, 1], between heights y0 < y1. */
static void build_teeth(builder *b, double w, double depth, double zf, double y0, double y1, double thick) {
    enum { NS = 24, NC = 8 };
    static const double sec[NC][2] = {{0, 0.15}, {0.15, 0}, {0.85, 0}, {1, 0.15},
                                      {1, 0.85}, {0.85, 1}, {0.15, 1}, {0, 0.85}};
    size_t t0 = b->nt, v0 = b->nv;
    for (int k = 0; k <= NS; k++) {
        double s = -1 + 2.0 * k / NS;
        double cx = w * s, cz = zf - depth * s * s;
        double tx = w, tz = -2 * depth * s, tl = sqrt(tx * tx + tz * tz);
        double nx = -tz / tl, nz = tx / tl; /* outward (front) normal of the arch */
        if (nz < 0) {
            nx = -nx;
            nz = -nz;
        }
        for (int c = 0; c < NC; c++) {
            double a = sec[c][0], hgt = sec[c][1];
            double off = -a * thick; /* from the front face back */
            double p[3] = {cx + off * nx, y0 + hgt * (y1 - y0), cz + off * nz};
            uint32_t v = add_vertex(b, p, FG_PART_TEETH);
            if (b->oom) return;
            set_color(b, v, TEETH[0], TEETH[1], TEETH[2]);
        }
    }
    for (int k = 0; k < NS; k++)
        for (int c = 0; c < NC; c++) {
            uint32_t a0 = (uint32_t)(v0 + (size_t)k * NC + c), a1 = (uint32_t)(v0 + (size_t)k * NC + (c + 1) % NC);
            uint32_t b0 = a0 + NC, b1 = a1 + NC;
            add_tri(b, a0, b0, b1);
            add_tri(b, a0, b1, a1);
        }
    for (int e = 0; e < 2; e++) {
        size_t base = v0 + (size_t)(e ? NS : 0) * NC;
        double p[3] = {0, 0, 0};
        for (int c = 0; c < NC; c++)
            for (int q = 0; q < 3; q++) p[q] += b->pos[3 * (base + c) + q] / NC;
        uint32_t ctr = add_vertex(b, p, FG_PART_TEETH);
        if (b->oom) return;
        set_color(b, ctr, TEETH[0], TEETH[1], TEETH[2]);
        for (int c = 0; c < NC; c++) {
            uint32_t a0 = (uint32_t)(base + c), a1 = (uint32_t)(base + (c + 1) % NC);
            if (e) add_tri(b, ctr, a1, a0);
            else add_tri(b, ctr, a0, a1);
        }
    }
    orient_outward(b, t0, b->nt);
}

/* An ear: a flattened ellipsoid on the side of the cranium, with the
 * concha pressed into its outer face and its top tilted back. */
static void build_ear(builder *b, double side) {
    enum { NT = 14, NP = 24 };
    size_t t0 = b->nt, v0 = b->nv;
    const double tilt = 15.0 * PI / 180;
    for (int s = 0; s <= NT; s++) {
        double th = PI * s / NT;
        int count = (s == 0 || s == NT) ? 1 : NP;
        for (int l = 0; l < count; l++) {
            double ph = 2 * PI * l / NP;
            double ux = cos(th), uy = sin(th) * cos(ph), uz = sin(th) * sin(ph);
            double X = 6.5 * ux, Y = 31.0 * uy, Z = 16.0 * uz;
            if (ux > 0) {
                double q = ((Y + 5) / 17.0) * ((Y + 5) / 17.0) + ((Z - 1.5) / 10.0) * ((Z - 1.5) / 10.0);
                double bowl = q < 1 ? (1 - q) * (1 - q) : 0;
                X -= 7.5 * ux * bowl; /* stays in front of the back face (X > -6.5) */
            }
            double p[3] = {side * (79.0 + X), 10.0 + Y * cos(tilt) + Z * sin(tilt),
                           -44.0 + Z * cos(tilt) - Y * sin(tilt)};
            uint32_t v = add_vertex(b, p, FG_PART_SKIN);
            if (b->oom) return;
            set_color(b, v, 0.62, 0.385, 0.30);
        }
    }
#define EAR_V(s, l) ((uint32_t)(v0 + 1 + (size_t)((s)-1) * NP + (size_t)((l) % NP)))
    uint32_t top = (uint32_t)v0, bot = (uint32_t)(v0 + 1 + (size_t)(NT - 1) * NP);
    for (int l = 0; l < NP; l++) add_tri(b, top, EAR_V(1, l), EAR_V(1, l + 1));
    for (int s = 1; s + 1 < NT; s++)
        for (int l = 0; l < NP; l++) {
            add_tri(b, EAR_V(s, l), EAR_V(s + 1, l), EAR_V(s + 1, l + 1));
            add_tri(b, EAR_V(s, l), EAR_V(s + 1, l + 1), EAR_V(s, l + 1));
        }
    for (int l = 0; l < NP; l++) add_tri(b, EAR_V(NT - 1, l), bot, EAR_V(NT - 1, l + 1));
#undef EAR_V
    orient_outward(b, t0, b->nt);
}

static void compute_normals(const float *pos, size_t nv, const uint32_t *tri, size_t nt, float *nrm) {
    double *acc = calloc(nv * 3, sizeof(double));
    if (!acc) return;
    for (size_t t = 0; t < nt; t++) {
        const uint32_t *f = &tri[3 * t];
        const float *p = &pos[3 * f[0]], *q = &pos[3 * f[1]], *r = &pos[3 * f[2]];
        double e1[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, e2[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++) acc[3 * f[k] + c] += n[c]; /* area weighted */
    }
    for (size_t v = 0; v < nv; v++) {
        double *a = &acc[3 * v], l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        for (int c = 0; c < 3; c++) nrm[3 * v + c] = l > 0 ? (float)(a[c] / l) : (c == 2 ? 1.0f : 0.0f);
    }
    free(acc);
}

/* Closest point on triangle abc to p (Ericson, Real-Time Collision
 * Detection §5.1.5, written from the description). */
static void closest_on_triangle(const double p[3], const double a[3], const double b[3], const double c[3],
                                double q[3]) {
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ap[k] = p[k] - a[k];
        bp[k] = p[k] - b[k];
        cp[k] = p[k] - c[k];
    }
#define DOT(u, v) ((u)[0] * (v)[0] + (u)[1] * (v)[1] + (u)[2] * (v)[2])
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(q, a, 3 * sizeof(double));
        return;
    }
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp);
    if (d3 >= 0 && d4 <= d3) {
        memcpy(q, b, 3 * sizeof(double));
        return;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        for (int k = 0; k < 3; k++) q[k] = a[k] + v * ab[k];
        return;
    }
    double d5 = DOT(ab, cp), d6 = DOT(ac, cp);
    if (d6 >= 0 && d5 <= d6) {
        memcpy(q, c, 3 * sizeof(double));
        return;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        for (int k = 0; k < 3; k++) q[k] = a[k] + w * ac[k];
        return;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int k = 0; k < 3; k++) q[k] = b[k] + w * (c[k] - b[k]);
        return;
    }
    double den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
    for (int k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * w;
#undef DOT
}

long fg_head_closest_skin_point(const fg_head_mesh *m, const float pf[3], float qf[3]) {
    double p[3] = {pf[0], pf[1], pf[2]}, best = DBL_MAX;
    long bi = -1;
    for (size_t t = 0; t < m->skin_triangle_count; t++) {
        double v[3][3], lo[3], hi[3];
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++) v[k][c] = m->positions[3 * m->indices[3 * t + k] + c];
        /* Cheap reject: the box around the triangle is farther than best. */
        double dist2 = 0;
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(v[0][c], fmin(v[1][c], v[2][c]));
            hi[c] = fmax(v[0][c], fmax(v[1][c], v[2][c]));
            double e = p[c] < lo[c] ? lo[c] - p[c] : (p[c] > hi[c] ? p[c] - hi[c] : 0);
            dist2 += e * e;
        }
        if (dist2 >= best) continue;
        double q[3];
        closest_on_triangle(p, v[0], v[1], v[2], q);
        double d2 = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
        if (d2 < best) {
            best = d2;
            bi = (long)t;
            for (int c = 0; c < 3; c++) qf[c] = (float)q[c];
        }
    }
    return bi;
}

/* Nearest skin vertex to (x, y) among front-facing ones (z > zmin). */
static uint32_t nearest_xy(const builder *b, size_t nskin, double x, double y, double zmin) {
    double best = DBL_MAX;
    uint32_t bi = 0;
    for (size_t v = 0; v < nskin; v++) {
        const float *p = &b->pos[3 * v];
        if (p[2] <= zmin) continue;
        double d = (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y);
        if (d < best) {
            best = d;
            bi = (uint32_t)v;
        }
    }
    return bi;
}

static void find_features(const builder *b, const grid *g, size_t nskin, uint32_t fv[FG_FP_COUNT]) {
    double mx_in = FG_HEAD_EYE_X - FG_HEAD_EYE_HALF_W, mx_out = FG_HEAD_EYE_X + FG_HEAD_EYE_HALF_W;
    double y_in = FG_HEAD_EYE_Y - 0.35, y_out = FG_HEAD_EYE_Y + 0.35;
    fv[FG_FP_RIGHT_EYE_OUTER] = nearest_xy(b, nskin, -mx_out, y_out, 10);
    fv[FG_FP_RIGHT_EYE_INNER] = nearest_xy(b, nskin, -mx_in, y_in, 10);
    fv[FG_FP_LEFT_EYE_INNER] = nearest_xy(b, nskin, mx_in, y_in, 10);
    fv[FG_FP_LEFT_EYE_OUTER] = nearest_xy(b, nskin, mx_out, y_out, 10);
    /* Nose tip: the most forward midline vertex. */
    uint32_t tip = 0;
    float best = -FLT_MAX;
    for (int j = 1; j < g->nlat; j++) {
        uint32_t v = gvid(g, j, g->ic, 0);
        if (b->pos[3 * v + 2] > best) {
            best = b->pos[3 * v + 2];
            tip = v;
        }
    }
    fv[FG_FP_NOSE_TIP] = tip;
    fv[FG_FP_RIGHT_MOUTH_CORNER] = gvid(g, g->jm, g->i0, 0);
    fv[FG_FP_LEFT_MOUTH_CORNER] = gvid(g, g->jm, g->i1, 0);
    fv[FG_FP_UPPER_LIP_INNER] = gvid(g, g->jm, g->ic, 0);
    fv[FG_FP_LOWER_LIP_INNER] = gvid(g, g->jm, g->ic, 1);
    /* Chin (menton) and forehead: midline vertices at the MediaPipe
     * landmark heights. */
    uint32_t chin = 0, fh = 0;
    double bc = DBL_MAX, bf = DBL_MAX;
    for (int j = 1; j < g->nlat; j++) {
        uint32_t v = gvid(g, j, g->ic, 0);
        const float *p = &b->pos[3 * v];
        if (p[2] < 20) continue;
        if (fabs(p[1] + 94.0) < bc) {
            bc = fabs(p[1] + 94.0);
            chin = v;
        }
        if (fabs(p[1] - 82.6) < bf) {
            bf = fabs(p[1] - 82.6);
            fh = v;
        }
    }
    fv[FG_FP_CHIN] = chin;
    fv[FG_FP_FOREHEAD] = fh;
}

/* Eyelid slits.  Under each eyeball the lid skin runs from the upper lid
 * to the lower one; a surface distance must not take that short cut.  The
 * cut is every skin edge between the grid row nearest the eye line and the
 * row above it, inside the opening: removing them leaves the lids joined
 * only around the eye corners, as the mouth's lips are. */
static int edge_u64_cmp(const void *x, const void *y) {
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return a < b ? -1 : a > b;
}

static int grid_row(const grid *g, uint32_t v) {
    if (v == 0) return 0;
    if (v == g->top) return g->nlat;
    if (v >= g->dup0) return g->jm;
    return (int)((v - g->row0) / (size_t)g->nlon) + 1;
}

static int build_cuts(const builder *b, const grid *g, size_t tskin, fg_head_mesh *out) {
    int row[2];
    for (int e = 0; e < 2; e++) {
        uint32_t cv = nearest_xy(b, g->dup0, (e ? 1 : -1) * FG_HEAD_EYE_X, FG_HEAD_EYE_Y, 10);
        row[e] = grid_row(g, cv);
    }
    uint64_t *keys = malloc(tskin * 3 * sizeof *keys);
    if (!keys) return -2;
    size_t n = 0;
    for (size_t t = 0; t < tskin; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = b->tri[3 * t + k], c = b->tri[3 * t + (k + 1) % 3];
            const float *pa = &b->pos[3 * a], *pc = &b->pos[3 * c];
            int e = pa[0] > 0;
            int ra = grid_row(g, a), rc = grid_row(g, c);
            if (!((ra == row[e] && rc == row[e] + 1) || (rc == row[e] && ra == row[e] + 1))) continue;
            if (pa[2] < 10 || (pc[0] > 0) != e) continue;
            double qa[3] = {pa[0], pa[1], pa[2]}, qc[3] = {pc[0], pc[1], pc[2]};
            if (fg_head_shape_eye_sd(qa) >= 0 || fg_head_shape_eye_sd(qc) >= 0) continue;
            keys[n++] = a < c ? ((uint64_t)a << 32) | c : ((uint64_t)c << 32) | a;
        }
    qsort(keys, n, sizeof *keys, edge_u64_cmp);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (i == 0 || keys[i] != keys[i - 1]) keys[u++] = keys[i];
    out->cut_edges = malloc((u ? u : 1) * 2 * sizeof(uint32_t));
    if (!out->cut_edges) {
        free(keys);
        return -2;
    }
    for (size_t i = 0; i < u; i++) {
        out->cut_edges[2 * i] = (uint32_t)(keys[i] >> 32);
        out->cut_edges[2 * i + 1] = (uint32_t)(keys[i] & 0xffffffffu);
    }
    out->cut_edge_count = u;
    free(keys);
    return 0;
}

void fg_head_free(fg_head_mesh *m) {
    if (!m) return;
    free(m->positions);
    free(m->normals);
    free(m->uvs);
    free(m->colors);
    free(m->parts);
    free(m->lip_side);
    free(m->face_xy);
    free(m->indices);
    free(m->cut_edges);
    free(m->mouth_upper_rim);
    free(m->mouth_lower_rim);
    free(m->marker_pos);
    free(m->marker_vertex);
    memset(m, 0, sizeof *m);
}

/* Column offset of the mouth corners: the column nearest the corner angle. */
static int mouth_columns(const grid *g) {
    int best = 2;
    for (int k = 2; k < g->nlon / 4; k++)
        if (fabs(g->lon[g->ic + k] - FG_HEAD_MOUTH_LON) < fabs(g->lon[g->ic + best] - FG_HEAD_MOUTH_LON)) best = k;
    return best;
}

/* Build every component on the prepared grid and derive the rest. */
static int assemble(grid *g, fg_head_mesh *out) {
    builder b = {0};
    build_skin(&b, g);
    size_t nskin = b.nv, tskin = b.nt;
    if (!b.oom) build_mouth(&b, g, &out->mouth_upper_rim, &out->mouth_lower_rim, &out->mouth_rim_count);
    if (!b.oom) build_eye(&b, -FG_HEAD_EYE_X);
    if (!b.oom) build_eye(&b, FG_HEAD_EYE_X);
    if (!b.oom) build_teeth(&b, 20.0, 17.0, 38.0, -45.6, -35.6, 4.5);
    if (!b.oom) build_teeth(&b, 18.0, 15.0, 33.0, -50.0, -43.5, 4.0);
    if (!b.oom) build_ear(&b, -1.0);
    if (!b.oom) build_ear(&b, 1.0);
    int rc = b.oom ? -2 : 0;
    out->vertex_count = b.nv;
    out->positions = b.pos;
    out->colors = b.col;
    out->parts = b.part;
    out->lip_side = b.side;
    out->triangle_count = b.nt;
    out->indices = b.tri;
    out->skin_vertex_count = nskin;
    out->skin_triangle_count = tskin;
    out->grid_lon = g->nlon;
    out->grid_lat = g->nlat;
    if (rc) {
        fg_head_free(out);
        return rc;
    }
    size_t nv = b.nv;
    out->normals = malloc(nv * 3 * sizeof(float));
    out->uvs = malloc(nv * 2 * sizeof(float));
    out->face_xy = malloc(nv * 2 * sizeof(float));
    out->marker_count = FG_CAPTURE_MARKER_COUNT;
    out->marker_pos = malloc(FG_CAPTURE_MARKER_COUNT * 3 * sizeof(float));
    out->marker_vertex = malloc(FG_CAPTURE_MARKER_COUNT * sizeof(uint32_t));
    if (!out->normals || !out->uvs || !out->face_xy || !out->marker_pos || !out->marker_vertex) {
        fg_head_free(out);
        return -2;
    }
    compute_normals(b.pos, nv, b.tri, b.nt, out->normals);
    for (size_t v = 0; v < nv; v++) {
        out->uvs[2 * v] = (float)(0.5 + b.pos[3 * v] / 220.0);
        out->uvs[2 * v + 1] = (float)(0.5 + (b.pos[3 * v + 1] - 10.0) / 300.0);
    }
    find_features(&b, g, nskin, out->feature_vertex);
    for (int f = 0; f < FG_FP_COUNT; f++)
        memcpy(out->feature_pos[f], &b.pos[3 * out->feature_vertex[f]], 3 * sizeof(float));
    fg_face_frame frame;
    float fp[FG_FP_COUNT][3];
    memcpy(fp, out->feature_pos, sizeof fp);
    if (fg_face_frame_from_features((const float(*)[3])fp, &frame) != 0) {
        fg_head_free(out);
        return -2;
    }
    fg_face_coords(&frame, b.pos, nv, out->face_xy);
    if (build_cuts(&b, g, tskin, out) != 0) {
        fg_head_free(out);
        return -2;
    }
    const fg_capture_marker *site = fg_capture_layout();
    for (int k = 0; k < FG_CAPTURE_MARKER_COUNT; k++) {
        float *q = &out->marker_pos[3 * k];
        long t = fg_head_closest_skin_point(out, site[k].pos, q);
        uint32_t best_v = 0;
        double bd = DBL_MAX;
        for (int c = 0; c < 3 && t >= 0; c++) {
            uint32_t v = out->indices[3 * t + c];
            const float *p = &b.pos[3 * v];
            double d = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
            if (d < bd) {
                bd = d;
                best_v = v;
            }
        }
        out->marker_vertex[k] = best_v;
    }
    return 0;
}

int fg_head_build(int detail, fg_head_mesh *out) {
    memset(out, 0, sizeof *out);
    if (detail < FG_HEAD_DETAIL_MIN || detail > FG_HEAD_DETAIL_MAX) return -1;
    grid g = {0};
    g.nlon = 32 * (detail + 1);
    g.nlat = 30 * (detail + 1);
    g.jm = g.nlat / 2;
    g.ic = g.nlon / 2;
    g.lat = malloc(sizeof(double) * (size_t)(g.nlat + 1));
    g.lon = malloc(sizeof(double) * (size_t)(g.nlon + 1));
    if (!g.lat || !g.lon) {
        free(g.lat);
        free(g.lon);
        return -2;
    }
    /* Each hemisphere on its own, so the middle row is exactly the
     * horizontal through the lips; columns symmetric about the front. */
    place_nodes(density_lat, -0.5 * PI, 0, g.jm, g.lat);
    place_nodes(density_lat, 0, 0.5 * PI, g.nlat - g.jm, g.lat + g.jm);
    place_nodes(density_lon, 0, PI, g.ic, g.lon + g.ic);
    for (int i = 0; i < g.ic; i++) g.lon[i] = -g.lon[g.nlon - i];
    int km = mouth_columns(&g);
    g.i0 = g.ic - km;
    g.i1 = g.ic + km;
    g.mouth_lon = dir_lon(&g, g.i1);
    int rc = assemble(&g, out);
    free(g.lat);
    free(g.lon);
    return rc;
}
