#include "fg_test_mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fg_mesh *mesh_alloc(size_t nv, size_t nt) {
    fg_mesh *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->header.struct_size = sizeof *m;
    m->header.type = FG_TYPE_MESH;
    m->header.version = 1;
    m->vertex_count = nv;
    m->triangle_count = nt;
    m->positions = calloc(nv * 3, sizeof(float));
    m->normals = calloc(nv * 3, sizeof(float));
    m->indices = calloc(nt * 3, sizeof(uint32_t));
    m->mesh_scale = 1.0f;
    if (!m->positions || !m->normals || !m->indices) {
        fg_test_mesh_free(m);
        return NULL;
    }
    return m;
}

void fg_test_mesh_free(fg_mesh *m) {
    if (!m) return;
    free(m->positions);
    free(m->normals);
    free(m->indices);
    free(m->colors);
    free(m->parts);
    free(m);
}

fg_mesh *fg_test_mesh_obj(const char *path, float scale) {
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "%s: cannot open\n", path);
        return NULL;
    }
    size_t nv = 0, nt = 0, capv = 1024, capt = 2048, line_no = 0;
    float *v = malloc(capv * 3 * sizeof *v);
    uint32_t *t = malloc(capt * 3 * sizeof *t);
    char line[512];
    fg_mesh *m = NULL;
    if (!v || !t) goto done;
    while (fgets(line, sizeof line, f)) {
        line_no++;
        if (line[0] == 'v' && line[1] == ' ') {
            if (nv == capv) {
                capv *= 2;
                float *n = realloc(v, capv * 3 * sizeof *v);
                if (!n) goto done;
                v = n;
            }
            if (sscanf(line + 2, "%f %f %f", &v[3 * nv], &v[3 * nv + 1], &v[3 * nv + 2]) != 3) {
                fprintf(stderr, "%s:%zu: bad vertex\n", path, line_no);
                goto done;
            }
            for (int k = 0; k < 3; k++) v[3 * nv + k] *= scale;
            nv++;
        } else if (line[0] == 'f' && line[1] == ' ') {
            long a[3];
            char *p = line + 2;
            for (int k = 0; k < 3; k++) {
                char *end;
                a[k] = strtol(p, &end, 10);
                if (end == p || a[k] < 1) {
                    fprintf(stderr, "%s:%zu: bad face\n", path, line_no);
                    goto done;
                }
                p = end;
                while (*p && *p != ' ' && *p != '\t') p++; /* skip /uv/normal */
            }
            if (nt == capt) {
                capt *= 2;
                uint32_t *n = realloc(t, capt * 3 * sizeof *t);
                if (!n) goto done;
                t = n;
            }
            for (int k = 0; k < 3; k++) t[3 * nt + k] = (uint32_t)(a[k] - 1);
            nt++;
        }
    }
    m = mesh_alloc(nv, nt);
    if (!m) goto done;
    memcpy(m->positions, v, nv * 3 * sizeof *v);
    memcpy(m->indices, t, nt * 3 * sizeof *t);
    m->mesh_scale = 1.0f;
    m->name = "MediaPipe canonical face";
done:
    free(v);
    free(t);
    fclose(f);
    return m;
}

fg_mesh *fg_test_mesh_sphere(float radius, const float c[3], int rings, int segs) {
    size_t nv = (size_t)(rings + 1) * (size_t)(segs + 1), nt = (size_t)rings * (size_t)segs * 2;
    fg_mesh *m = mesh_alloc(nv, nt);
    if (!m) return NULL;
    for (int i = 0; i <= rings; i++)
        for (int j = 0; j <= segs; j++) {
            double th = 3.14159265358979323846 * i / rings, ph = 2 * 3.14159265358979323846 * j / segs;
            float *p = m->positions + 3 * ((size_t)i * (segs + 1) + j);
            p[0] = c[0] + radius * (float)(sin(th) * sin(ph));
            p[1] = c[1] + radius * (float)cos(th);
            p[2] = c[2] + radius * (float)(sin(th) * cos(ph));
        }
    size_t k = 0;
    for (int i = 0; i < rings; i++)
        for (int j = 0; j < segs; j++) {
            uint32_t a = (uint32_t)(i * (segs + 1) + j), b = a + 1, d = a + (uint32_t)(segs + 1), e = d + 1;
            /* Rows go from the north pole down, columns around +y: (a, d, b)
             * is counter-clockwise seen from outside. */
            m->indices[k++] = a;
            m->indices[k++] = d;
            m->indices[k++] = b;
            m->indices[k++] = b;
            m->indices[k++] = d;
            m->indices[k++] = e;
        }
    return m;
}

fg_mesh *fg_test_mesh_quad(float x0, float y0, float x1, float y1, float z, const float rgb[3]) {
    fg_mesh *m = mesh_alloc(4, 2);
    if (!m) return NULL;
    const float p[12] = {x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z};
    memcpy(m->positions, p, sizeof p);
    const uint32_t t[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->indices, t, sizeof t);
    m->colors = malloc(12 * sizeof(float));
    if (!m->colors) {
        fg_test_mesh_free(m);
        return NULL;
    }
    for (int i = 0; i < 4; i++) memcpy(m->colors + 3 * i, rgb, 3 * sizeof(float));
    return m;
}

static float smooth01(float t) {
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

void fg_test_jaw_shape(const fg_mesh *m, float angle_deg, float *shape) {
    const float *up = m->feature_pos[FG_FP_UPPER_LIP_INNER], *lo = m->feature_pos[FG_FP_LOWER_LIP_INNER];
    const float mouth_y = 0.5f * (up[1] + lo[1]), mouth_z = 0.5f * (up[2] + lo[2]);
    const float pivot[2] = {mouth_y + 15.0f, mouth_z - 85.0f}; /* (y, z): near the ear line */
    const float a = angle_deg * 3.14159265f / 180.0f, ca = cosf(a), sa = sinf(a);
    for (size_t i = 0; i < m->vertex_count; i++) {
        const float *p = m->positions + 3 * i;
        int side = m->lip_side ? m->lip_side[i] : 0, part = m->parts ? m->parts[i] : 0;
        float w;
        if (side == 1) w = 0;
        else if (side == 2) w = 1;
        else if (part == FG_PART_TEETH) w = p[1] < mouth_y ? 1.0f : 0.0f;
        else if (part == FG_PART_EYE) w = 0;
        else w = smooth01((mouth_y - 2.0f - p[1]) / 18.0f) * smooth01((p[2] - (mouth_z - 70.0f)) / 30.0f);
        /* Rotate (y, z) about the pivot: positive angle drops the chin. */
        float y = p[1] - pivot[0], z = p[2] - pivot[1];
        float ny = ca * y - sa * z, nz = sa * y + ca * z;
        shape[3 * i] = 0;
        shape[3 * i + 1] = w * (ny - y);
        shape[3 * i + 2] = w * (nz - z);
    }
}
