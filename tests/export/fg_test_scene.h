/* Test fixtures for tests/export: a small closed head-sized mesh (a UV
 * sphere, radius 80 model units, triangles counter-clockwise from outside)
 * and a deterministic vertex-space motion over it.  Header-only, static. */
#ifndef FG_TEST_SCENE_H
#define FG_TEST_SCENE_H
#include <facegraph/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FG_TEST_PI 3.14159265358979323846

typedef struct test_scene {
    fg_mesh mesh;
    fg_motion motion;
    const char *names[32];
    char name_buf[32][16];
} test_scene;

static inline void test_scene_motion(test_scene *s, size_t J, size_t F, double fps, double radius);

/* rings × segments sphere; J shapes (shape 0 all zero, to test that zero
 * shapes are dropped), F frames at fps. */
static inline void test_scene_make(test_scene *s, int rings, int segs, size_t J, size_t F, double fps) {
    memset(s, 0, sizeof *s);
    size_t V = (size_t)(rings + 1) * (size_t)(segs + 1), T = (size_t)rings * (size_t)segs * 2;
    fg_mesh *m = &s->mesh;
    m->header = (fg_buffer){sizeof(fg_mesh), FG_TYPE_MESH, 1, 0};
    m->vertex_count = V;
    m->positions = calloc(3 * V, sizeof(float));
    m->normals = calloc(3 * V, sizeof(float));
    m->uvs = calloc(2 * V, sizeof(float));
    m->colors = calloc(3 * V, sizeof(float));
    m->indices = calloc(3 * T, sizeof(uint32_t));
    m->mesh_scale = 1;
    m->name = "test sphere";
    size_t v = 0;
    for (int i = 0; i <= rings; i++) {
        double th = FG_TEST_PI * i / rings; /* 0 at the top (+y) */
        for (int j = 0; j <= segs; j++, v++) {
            double ph = 2 * FG_TEST_PI * j / segs;
            double n[3] = {sin(th) * sin(ph), cos(th), sin(th) * cos(ph)};
            for (int c = 0; c < 3; c++) {
                m->normals[3 * v + c] = (float)n[c];
                m->positions[3 * v + c] = (float)(80.0 * n[c]);
                m->colors[3 * v + c] = c == 0 ? 0.8f : 0.55f;
            }
            m->uvs[2 * v] = (float)j / segs;
            m->uvs[2 * v + 1] = (float)i / rings;
        }
    }
    size_t t = 0;
    for (int i = 0; i < rings; i++)
        for (int j = 0; j < segs; j++) {
            uint32_t a = (uint32_t)(i * (segs + 1) + j), b = a + 1;
            uint32_t c = a + (uint32_t)(segs + 1), d = c + 1;
            uint32_t tri[6] = {a, c, b, b, c, d};
            for (int k = 0; k < 6; k++) m->indices[3 * t + k] = tri[k];
            t += 2;
        }
    m->triangle_count = T;

    test_scene_motion(s, J, F, fps, 80.0);
}

/* s->motion over s->mesh (positions and unit normals set): J shapes (shape
 * 0 all zero, to test that zero shapes are dropped), smooth bumps of a few
 * model units along the normals, one centre per shape in x/y over a mesh of
 * about `radius`; F frames of sinusoidal weights at fps. */
static inline void test_scene_motion(test_scene *s, size_t J, size_t F, double fps, double radius) {
    const fg_mesh *m = &s->mesh;
    size_t V = m->vertex_count;
    fg_motion *mo = &s->motion;
    mo->header = (fg_buffer){sizeof(fg_motion), FG_TYPE_MOTION, 1, 0};
    mo->space = FG_SPACE_VERTICES;
    mo->fps = fps;
    mo->frames = F;
    mo->shape_count = J;
    mo->dim = 3 * V;
    mo->shapes = calloc(J * 3 * V, sizeof(float));
    mo->weights = calloc(F * J, sizeof(float));
    for (size_t j = 1; j < J; j++)
        for (size_t k = 0; k < V; k++) {
            double cx = sin((double)j), cy = cos(1.7 * (double)j);
            const float *p = m->positions + 3 * k;
            double d2 = (p[0] / radius - cx * 0.5) * (p[0] / radius - cx * 0.5) +
                        (p[1] / radius - cy * 0.5) * (p[1] / radius - cy * 0.5);
            double g = 6.0 * radius / 80.0 * exp(-d2 * 6.0);
            for (int c = 0; c < 3; c++) mo->shapes[j * 3 * V + 3 * k + c] = (float)(g * m->normals[3 * k + c]);
        }
    for (size_t f = 0; f < F; f++)
        for (size_t j = 0; j < J; j++)
            mo->weights[f * J + j] = (float)sin(0.05 * (double)f * (double)(j + 1) + (double)j);
    for (size_t j = 0; j < J && j < 32; j++) {
        snprintf(s->name_buf[j], sizeof s->name_buf[j], "shape%zu", j);
        s->names[j] = s->name_buf[j];
    }
    mo->shape_names = J <= 32 ? s->names : NULL;
}

static inline void test_scene_free(test_scene *s) {
    free(s->mesh.positions);
    free(s->mesh.normals);
    free(s->mesh.uvs);
    free(s->mesh.colors);
    free(s->mesh.indices);
    free(s->motion.shapes);
    free(s->motion.weights);
}

/* Our own vertex positions at frame f (double accumulation). */
static inline void test_scene_positions(const test_scene *s, size_t f, float *out) {
    size_t D = s->motion.dim, J = s->motion.shape_count;
    for (size_t d = 0; d < D; d++) {
        double x = s->mesh.positions[d];
        for (size_t j = 0; j < J; j++) x += (double)s->motion.weights[f * J + j] * s->motion.shapes[j * D + d];
        out[d] = (float)x;
    }
}

#endif
