#include "fg_resample.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int fg_resample_rate_ok(double fps) {
    static const double rates[] = {24, 25, 30, 50, 60, 100};
    for (size_t i = 0; i < sizeof rates / sizeof *rates; i++)
        if (fps == rates[i]) return 1;
    return 0;
}

static void vertex_at(const fg_mesh *mesh, const fg_motion *m, size_t f, uint32_t v, double p[3]) {
    for (int c = 0; c < 3; c++) p[c] = mesh->positions[3 * v + c];
    for (size_t j = 0; j < m->shape_count; j++) {
        double w = m->weights[f * m->shape_count + j];
        if (w == 0) continue;
        for (int c = 0; c < 3; c++) p[c] += w * m->shapes[j * m->dim + 3 * v + c];
    }
}

float *fg_resample_mouth_opening(const fg_mesh *mesh, const fg_motion *m) {
    uint32_t up = mesh->feature_vertex[FG_FP_UPPER_LIP_INNER];
    uint32_t lo = mesh->feature_vertex[FG_FP_LOWER_LIP_INNER];
    if (up >= mesh->vertex_count || lo >= mesh->vertex_count || up == lo || m->frames == 0) return NULL;
    float *a = malloc(m->frames * sizeof *a);
    for (size_t f = 0; a && f < m->frames; f++) {
        double p[3], q[3];
        vertex_at(mesh, m, f, up, p);
        vertex_at(mesh, m, f, lo, q);
        a[f] =
            (float)sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
    }
    return a;
}

typedef struct extremum {
    size_t frame;
    double prominence;
} extremum;

static int by_prominence(const void *a, const void *b) {
    const extremum *x = a, *y = b;
    if (x->prominence != y->prominence) return x->prominence < y->prominence ? 1 : -1;
    return x->frame < y->frame ? -1 : x->frame > y->frame;
}

/* Turning points of a (plateaus count once, at their middle), each with
 * its prominence: how far it stands from its neighbouring turning points
 * (the lesser side).  Those under `floor` are dropped.  Returns the count. */
static size_t find_extrema(const float *a, size_t F, double floor_, extremum *out) {
    size_t n = 0, *turn = malloc((F + 2) * sizeof *turn);
    if (!turn) return 0;
    turn[n++] = 0;
    int dir = 0; /* +1 rising, -1 falling */
    size_t flat_start = 0;
    for (size_t f = 1; f < F; f++) {
        int d = a[f] > a[f - 1] ? 1 : a[f] < a[f - 1] ? -1 : 0;
        if (d == 0) continue;
        if (dir != 0 && d != dir) turn[n++] = (flat_start + f - 1) / 2;
        dir = d, flat_start = f; /* a new level starts at f */
    }
    turn[n++] = F - 1;
    size_t m = 0;
    for (size_t k = 1; k + 1 < n; k++) {
        double v = a[turn[k]];
        double p = fmin(fabs(v - a[turn[k - 1]]), fabs(v - a[turn[k + 1]]));
        if (p >= floor_) out[m++] = (extremum){turn[k], p};
    }
    free(turn);
    return m;
}

static void lerp_row(const fg_motion *in, double x, float *row) {
    size_t J = in->shape_count, a = (size_t)floor(x);
    if (a >= in->frames - 1) {
        memcpy(row, in->weights + (in->frames - 1) * J, J * sizeof *row);
        return;
    }
    double u = x - (double)a;
    const float *w0 = in->weights + a * J, *w1 = w0 + J;
    for (size_t j = 0; j < J; j++) row[j] = (float)((1 - u) * w0[j] + u * w1[j]);
}

int fg_resample_motion(const fg_motion *in, const float *opening, double fps, fg_resampled *out) {
    memset(out, 0, sizeof *out);
    out->motion = *in;
    const size_t F = in->frames, J = in->shape_count;
    const double T = F ? (double)(F - 1) / in->fps : 0;
    const size_t N = F ? fg_frame_count(T, fps) : 0;
    out->motion.fps = fps;
    out->motion.frames = N;
    out->motion.weights = malloc((N > 0 && J > 0 ? N * J : 1) * sizeof(float));
    uint8_t *taken = calloc(N ? N : 1, 1);
    extremum *ex = opening && F > 2 ? malloc(F * sizeof *ex) : NULL;
    if (!out->motion.weights || !taken || (opening && F > 2 && !ex)) {
        free(taken);
        free(ex);
        fg_resampled_free(out);
        return FG_ENOMEM;
    }
    const double step = in->fps / fps; /* input frames per output frame */
    for (size_t i = 0; i < N; i++) lerp_row(in, (double)i * step, out->motion.weights + i * J);
    if (ex && fps != in->fps) {
        float lo = opening[0], hi = opening[0];
        for (size_t f = 1; f < F; f++) lo = fminf(lo, opening[f]), hi = fmaxf(hi, opening[f]);
        size_t n = find_extrema(opening, F, 0.02 * (double)(hi - lo), ex);
        qsort(ex, n, sizeof *ex, by_prominence); /* the clearest first */
        for (size_t k = 0; k < n; k++) {
            double x = (double)ex[k].frame / step;
            size_t near = (size_t)lround(x), other = x < (double)near ? near - 1 : near + 1;
            size_t at = near < N && !taken[near] ? near : other < N && !taken[other] ? other : N;
            if (at == N) {
                out->lost++;
                continue;
            }
            taken[at] = 1;
            memcpy(out->motion.weights + at * J, in->weights + ex[k].frame * J, J * sizeof(float));
            out->kept++;
        }
    }
    free(taken);
    free(ex);
    return FG_OK;
}

void fg_resampled_free(fg_resampled *r) {
    free(r->motion.weights);
    memset(r, 0, sizeof *r);
}
