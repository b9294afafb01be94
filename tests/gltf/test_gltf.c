#define _POSIX_C_SOURCE 200809L
/* fg_gltf reader: both MediaPipe files (different vertex orders, extensions)
 * give the same surface; crafted files check transforms, index types,
 * strips, and every refusal with its message. */
#include "test_util.h"

#include <stdint.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *g_dir; /* the shared MediaPipe asset folder */
static char g_tmp[256];

static int cmp_tri(const void *a, const void *b) {
    const uint32_t *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x[i] != y[i]) return x[i] < y[i] ? -1 : 1;
    return 0;
}

/* Triangles as sorted-rotation index triples in the reference numbering. */
static void canonical_tris(const fg_gltf_mesh *m, const uint32_t *to_ref, uint32_t *out) {
    for (size_t t = 0; t < m->triangle_count; t++) {
        uint32_t a = to_ref[m->indices[3 * t]], b = to_ref[m->indices[3 * t + 1]], c = to_ref[m->indices[3 * t + 2]];
        /* rotate so the smallest comes first, keeping the winding */
        for (int r = 0; r < 2 && !(a <= b && a <= c); r++) {
            uint32_t x = a;
            a = b;
            b = c;
            c = x;
        }
        out[3 * t] = a;
        out[3 * t + 1] = b;
        out[3 * t + 2] = c;
    }
    qsort(out, m->triangle_count, 3 * sizeof(uint32_t), cmp_tri);
}

static void test_mediapipe(void) {
    char p1[512], p2[512], err[600];
    snprintf(p1, sizeof p1, "%s/canonical_face_model.glb", g_dir);
    snprintf(p2, sizeof p2, "%s/canonical_face_model.assimp.glb", g_dir);
    fg_gltf_mesh a, b;
    int ra = fg_gltf_read(p1, &a, err, sizeof err);
    CHECK(ra == 0, "%s", err);
    int rb = fg_gltf_read(p2, &b, err, sizeof err);
    CHECK(rb == 0, "%s", err);
    if (ra || rb) return;
    CHECK(a.vertex_count == 468 && a.triangle_count == 898, "glb: %zu vertices %zu triangles", a.vertex_count,
          a.triangle_count);
    CHECK(b.vertex_count == 468 && b.triangle_count == 898, "assimp: %zu vertices %zu triangles", b.vertex_count,
          b.triangle_count);
    CHECK(a.uvs && b.uvs, "both files have TEXCOORD_0");
    CHECK(a.normals == NULL, "the MediaPipe glb has no normals");
    /* README landmark facts (cm): nose tip 4 is the largest z, chin 152 lowest y. */
    CHECK_NEAR(a.positions[3 * 4 + 2], 7.58658, 1e-4, "nose tip z");
    CHECK_NEAR(a.positions[3 * 152 + 1], -9.403378, 1e-4, "chin y");
    /* Same vertex set (to float rounding: assimp rewrote the values), in a
     * different order: a bijection by nearest position. */
    int reordered = memcmp(a.positions, b.positions, 3 * 468 * sizeof(float)) != 0;
    CHECK(reordered, "assimp's vertex order differs from the OBJ's");
    uint32_t map_a[468], map_b[468];
    int used[468] = {0};
    for (uint32_t i = 0; i < 468; i++) map_a[i] = i;
    for (uint32_t i = 0; i < 468; i++) {
        double best = 1e30;
        map_b[i] = 0;
        for (uint32_t j = 0; j < 468; j++) {
            const float *p = b.positions + 3 * i, *q = a.positions + 3 * j;
            double d = fabs(p[0] - q[0]) + fabs(p[1] - q[1]) + fabs(p[2] - q[2]);
            if (d < best) {
                best = d;
                map_b[i] = j;
            }
        }
        CHECK(best < 1e-5, "assimp vertex %u: nearest OBJ vertex %g away", i, best);
        used[map_b[i]]++;
    }
    int bijective = 1;
    for (int j = 0; j < 468; j++) bijective &= used[j] == 1;
    CHECK(bijective, "position matching is one-to-one");
    uint32_t *ta = malloc(898 * 3 * sizeof(uint32_t)), *tb = malloc(898 * 3 * sizeof(uint32_t));
    canonical_tris(&a, map_a, ta);
    canonical_tris(&b, map_b, tb);
    CHECK(memcmp(ta, tb, 898 * 3 * sizeof(uint32_t)) == 0, "same triangles with the same winding");
    free(ta);
    free(tb);
    fg_gltf_mesh_free(&a);
    fg_gltf_mesh_free(&b);
}

/* ---- crafted .gltf files with an embedded buffer -------------------- */

static void b64(const unsigned char *in, size_t n, char *out) {
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16 | (i + 1 < n ? (uint32_t)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = t[v >> 18 & 63];
        out[o++] = t[v >> 12 & 63];
        out[o++] = i + 1 < n ? t[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? t[v & 63] : '=';
    }
    out[o] = 0;
}

/* Write a one-primitive file: `nv` float positions, then `ni` indices of
 * component type ctype (0: non-indexed).  extra_node: JSON members added to
 * the node; prim_extra: members added to the primitive. */
static const char *craft(const float *pos, size_t nv, const void *idx, size_t ni, int ctype, const char *extra_node,
                         const char *prim_extra, int with_position) {
    static unsigned char buf[4096];
    static char data[8192], json[16384];
    size_t pb = nv * 12, isz = ctype == 5121 ? 1 : ctype == 5123 ? 2 : 4, ib = ni * isz, pad = (4 - pb % 4) % 4;
    memcpy(buf, pos, pb);
    memset(buf + pb, 0, pad);
    if (ni) memcpy(buf + pb + pad, idx, ib);
    size_t total = pb + pad + (ib ? ib : 4);
    if (!ib) memset(buf + pb + pad, 0, 4);
    b64(buf, total, data);
    char indices[256] = "";
    if (ctype) snprintf(indices, sizeof indices, ",\"indices\":1");
    snprintf(json, sizeof json,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"FB_ngon_encoding\"],\"scene\":0,"
             "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0%s}],"
             "\"meshes\":[{\"name\":\"crafted\",\"primitives\":[{\"attributes\":{%s\"TEXCOORD_3\":0}%s%s}]}],"
             "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\"}%s]}",
             extra_node ? extra_node : "", with_position ? "\"POSITION\":0," : "", indices,
             prim_extra ? prim_extra : "", total, data, pb, pb + pad, ib ? ib : 4, nv, "");
    if (ctype) {
        /* append the index accessor */
        char *end = strrchr(json, ']');
        char tail[256];
        snprintf(tail, sizeof tail, ",{\"bufferView\":1,\"componentType\":%d,\"count\":%zu,\"type\":\"SCALAR\"}]}",
                 ctype, ni);
        strcpy(end, tail);
    }
    FILE *f = fopen(g_tmp, "w");
    fputs(json, f);
    fclose(f);
    return g_tmp;
}

static const float quad[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

static void expect_error(const char *path, int code, const char *needle, const char *what) {
    fg_gltf_mesh m;
    char err[600] = "";
    int rc = fg_gltf_read(path, &m, err, sizeof err);
    CHECK(rc == code, "%s: rc %d, expected %d (%s)", what, rc, code, err);
    CHECK(strstr(err, needle) != NULL, "%s: message \"%s\" lacks \"%s\"", what, err, needle);
    CHECK(strncmp(err, path, strlen(path)) == 0, "%s: message \"%s\" does not start with the file name", what, err);
    CHECK(m.positions == NULL && m.vertex_count == 0, "%s: nothing handed back on failure", what);
}

static void test_crafted(void) {
    char err[600];
    fg_gltf_mesh m;
    /* u8, u16, u32 indices and a node transform (translate + scale). */
    uint8_t i8[] = {0, 1, 2, 0, 2, 3};
    uint16_t i16[] = {0, 1, 2, 0, 2, 3};
    uint32_t i32[] = {0, 1, 2, 0, 2, 3};
    const void *ix[] = {i8, i16, i32};
    int ct[] = {5121, 5123, 5125};
    for (int k = 0; k < 3; k++) {
        const char *p = craft(quad, 4, ix[k], 6, ct[k], ",\"translation\":[10,0,0],\"scale\":[2,2,2]", NULL, 1);
        int rc = fg_gltf_read(p, &m, err, sizeof err);
        CHECK(rc == 0, "index type %d: %s", ct[k], err);
        if (rc) continue;
        CHECK(m.vertex_count == 4 && m.triangle_count == 2, "index type %d: %zu/%zu", ct[k], m.vertex_count,
              m.triangle_count);
        CHECK(m.positions[3 * 2] == 12.0f && m.positions[3 * 2 + 1] == 2.0f, "transform applied: (%g, %g)",
              m.positions[6], m.positions[7]);
        CHECK(m.indices[3] == 0 && m.indices[4] == 2 && m.indices[5] == 3, "indices kept");
        CHECK(m.uvs == NULL && m.normals == NULL, "no TEXCOORD_0 / NORMAL: NULL (TEXCOORD_3 ignored)");
        CHECK(strcmp(m.name, "crafted") == 0, "mesh name %s", m.name);
        fg_gltf_mesh_free(&m);
    }
    /* Non-indexed, mirrored: winding flipped so faces still face out. */
    const float tri[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const char *p = craft(tri, 3, NULL, 0, 0, ",\"scale\":[-1,1,1]", NULL, 1);
    CHECK(fg_gltf_read(p, &m, err, sizeof err) == 0, "non-indexed: %s", err);
    CHECK(m.triangle_count == 1 && m.indices[0] == 0 && m.indices[1] == 2 && m.indices[2] == 1,
          "mirror flips winding: %u %u %u", m.indices[0], m.indices[1], m.indices[2]);
    fg_gltf_mesh_free(&m);
    /* Triangle strip of 4 vertices: 2 triangles, alternating winding fixed. */
    p = craft(quad, 4, (uint16_t[]){0, 1, 3, 2}, 4, 5123, NULL, ",\"mode\":5", 1);
    CHECK(fg_gltf_read(p, &m, err, sizeof err) == 0, "strip: %s", err);
    CHECK(m.triangle_count == 2 && m.indices[3] == 3 && m.indices[4] == 1 && m.indices[5] == 2,
          "strip second triangle %u %u %u", m.indices[3], m.indices[4], m.indices[5]);
    fg_gltf_mesh_free(&m);

    expect_error(craft(quad, 4, i16, 6, 5123, NULL, ",\"mode\":1", 1), FG_EINVAL,
                 "meshes[0].primitives[0]: mode 1 is not triangles", "lines");
    expect_error(craft(quad, 4, i16, 6, 5123, NULL, NULL, 0), FG_EINVAL,
                 "meshes[0].primitives[0]: no POSITION attribute", "no positions");
    const float nan_pos[] = {0, 0, 0, NAN, 0, 0, 1, 1, 0, 0, 1, 0};
    expect_error(craft(nan_pos, 4, i16, 6, 5123, NULL, NULL, 1), FG_EINVAL, "POSITION of vertex 1 is not finite",
                 "NaN");
    uint16_t bad[] = {0, 1, 2, 0, 2, 7};
    expect_error(craft(quad, 4, bad, 6, 5123, NULL, NULL, 1), FG_EINVAL, "index 5 is 7, out of range (4 vertices)",
                 "index out of range");
    uint16_t degenerate[] = {0, 0, 1, 2, 2, 2};
    expect_error(craft(quad, 4, degenerate, 6, 5123, NULL, NULL, 1), FG_EINVAL, "meshes[0]: no triangles",
                 "no triangles");
    expect_error(craft(quad, 4, i16, 5, 5123, NULL, NULL, 1), FG_EINVAL, "5 indices is not a multiple of 3",
                 "5 indices");
    FILE *f = fopen(g_tmp, "w");
    fputs("{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [", f);
    fclose(f);
    expect_error(g_tmp, FG_EINVAL, "not a readable glTF 2.0 file", "truncated JSON");
    f = fopen(g_tmp, "w");
    fputs("{\"asset\": {\"version\": \"2.0\"}}", f);
    fclose(f);
    expect_error(g_tmp, FG_EINVAL, "the file has no mesh", "no mesh");
    expect_error("/nonexistent/head.glb", FG_EIO, "cannot open", "missing file");
}

/* A one-triangle glTF (buffer in a data URI) with `nodes`, `scenes` and
 * `more` (extra top-level members, after a comma) spliced in. */
static const char *write_gltf(const char *path, const char *nodes, const char *scenes, const char *more) {
    static const float tri[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    char data[64];
    b64((const unsigned char *)tri, sizeof tri, data);
    FILE *f = fopen(path, "w");
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":%s,\"nodes\":%s,"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
            "\"buffers\":[{\"byteLength\":36,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}]%s%s}",
            scenes, nodes, data, more ? "," : "", more ? more : "");
    fclose(f);
    return path;
}

/* One triangle whose COLOR_0 is accessor `color`: 1 VEC4 normalized
 * bytes, 2 VEC3 floats, 3 VEC3 floats out of [0, 1], 4 VEC4 bytes for two
 * vertices only. */
static const char *write_colored(const char *path, int color) {
    unsigned char buf[36 + 12 + 36 + 36];
    const float tri[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const unsigned char rgba[] = {255, 0, 0, 255, 0, 51, 0, 255, 0, 0, 255, 128};
    const float rgb[] = {0.25f, 0.5f, 0.75f, 1, 1, 1, 0, 0, 0}, hot[] = {0, 0, 0, 1.5f, 0, 0, 0, 0, 0};
    memcpy(buf, tri, 36);
    memcpy(buf + 36, rgba, 12);
    memcpy(buf + 48, rgb, 36);
    memcpy(buf + 84, hot, 36);
    char data[256];
    b64(buf, sizeof buf, data);
    FILE *f = fopen(path, "w");
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"COLOR_0\":%d}}]}],"
            "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12},"
            "{\"buffer\":0,\"byteOffset\":48,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":84,\"byteLength\":36}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":1,\"componentType\":5121,\"normalized\":true,\"count\":3,\"type\":\"VEC4\"},"
            "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":3,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":1,\"componentType\":5121,\"normalized\":true,\"count\":2,\"type\":\"VEC4\"}]}",
            color, sizeof buf, data);
    fclose(f);
    return path;
}

/* COLOR_0 is read as RGB (alpha dropped), from bytes or floats; colours
 * that do not fit the vertices or [0, 1] are refused. */
static void test_colors(const char *dir) {
    char path[512], err[600];
    snprintf(path, sizeof path, "%s/colored.gltf", dir);
    fg_gltf_mesh m;
    CHECK(fg_gltf_read(write_colored(path, 1), &m, err, sizeof err) == 0, "COLOR_0 bytes: %s", err);
    if (m.colors) {
        CHECK(m.colors[0] == 1.0f && m.colors[1] == 0 && m.colors[2] == 0, "vertex 0 red: %g %g %g", m.colors[0],
              m.colors[1], m.colors[2]);
        CHECK_NEAR(m.colors[3 + 1], 51.0 / 255.0, 1e-7, "vertex 1 green");
        CHECK(m.colors[6 + 2] == 1.0f, "vertex 2 blue (its alpha 128 dropped)");
    } else {
        CHECK(0, "COLOR_0 bytes: no colours read");
    }
    fg_gltf_mesh_free(&m);
    CHECK(fg_gltf_read(write_colored(path, 2), &m, err, sizeof err) == 0, "COLOR_0 floats: %s", err);
    CHECK(m.colors && m.colors[0] == 0.25f && m.colors[1] == 0.5f && m.colors[2] == 0.75f, "COLOR_0 floats as given");
    fg_gltf_mesh_free(&m);
    expect_error(write_colored(path, 3), FG_EINVAL, "COLOR_0 of vertex 1 is not in [0, 1]", "colour above 1");
    expect_error(write_colored(path, 4), FG_EINVAL, "COLOR_0 does not match POSITION", "colours for 2 of 3 vertices");
    unlink(path);
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* Peak RSS (MB) of reading `path`, in a process of its own (this one
 * run again with --rss), as VmHWM: getrusage's peak would include this
 * process's, which the child had before exec. */
static void rss_mode(const char *path) {
    fg_gltf_mesh m;
    char err[600], line[256];
    if (fg_gltf_read(path, &m, err, sizeof err) == 0) fg_gltf_mesh_free(&m);
    else fprintf(stderr, "%s\n", err);
    FILE *f = fopen("/proc/self/status", "r");
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
    if (f) fclose(f);
    printf("%.1f\n", kb / 1024.0);
}

static double read_rss_mb(const char *path) {
    int fds[2];
    if (pipe(fds)) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 1);
        execl("/proc/self/exe", "test_deform_gltf", "--rss", path, (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    char buf[64] = "";
    ssize_t n = read(fds[0], buf, sizeof buf - 1);
    close(fds[0]);
    waitpid(pid, NULL, 0);
    return n > 0 ? atof(buf) : -1;
}

/* Hostile files end quickly with a clear error (an alarm fails the test
 * where they would hang); unused images are never read. */
static void test_hostile(const char *dir) {
    char path[512], fifo[512], big[512], err[600];
    fg_gltf_mesh m;
    snprintf(path, sizeof path, "%s/h.gltf", dir);
    alarm(30);
    /* Each node lists the next one twice: 2^40 paths through 41 nodes
     * without a mesh before the root that has one. */
    char nodes[2048] = "[", *w = nodes + 1;
    for (int i = 0; i < 40; i++) w += sprintf(w, "{\"children\":[%d,%d]},", i + 1, i + 1);
    strcpy(w, "{},{\"mesh\":0}]");
    double t0 = now_s();
    expect_error(write_gltf(path, nodes, "[{\"nodes\":[0,41]}]", NULL), FG_EINVAL,
                 "nodes[1] is a child of both nodes[0] and nodes[0] (the node hierarchy must be a tree)",
                 "shared children");
    CHECK(now_s() - t0 < 5, "shared children took %.1f s", now_s() - t0);
    expect_error(write_gltf(path, "[{\"mesh\":0},{\"children\":[2]},{\"children\":[1]}]", "[{\"nodes\":[0]}]", NULL),
                 FG_EINVAL, "the node hierarchy has a cycle", "cycle");
    expect_error(write_gltf(path, "[{\"children\":[1]},{\"mesh\":0}]", "[{\"nodes\":[0,1]}]", NULL), FG_EINVAL,
                 "scenes[0].nodes[1]: nodes[1] is a root of the scene but a child of nodes[0]", "root with a parent");
    expect_error(write_gltf(path, "[{\"children\":[7]}]", "[{\"nodes\":[0]}]", NULL), FG_EINVAL,
                 "nodes[0].children[0]: node 7 does not exist", "missing child");
    expect_error(write_gltf(path, "[{\"mesh\":0}]", "[{\"nodes\":[0,0]}]", NULL), FG_EINVAL,
                 "scenes[0].nodes[1]: nodes[0] is listed twice", "root twice");
    /* A key twice (cJSON would check the first, tinygltf load the last). */
    expect_error(write_gltf(path, "[{\"mesh\":0}]", "[{\"nodes\":[0]}]", "\"buffers\":[{\"byteLength\":36}]"),
                 FG_EINVAL, "the top-level object: the key \"buffers\" appears twice", "buffers twice");
    /* 200k nested arrays overflowed tinygltf's recursive parser. */
    FILE *deep = fopen(path, "w");
    fputs("{\"asset\":{\"version\":\"2.0\"},\"extras\":", deep);
    for (int i = 0; i < 200000; i++) fputc('[', deep);
    for (int i = 0; i < 200000; i++) fputc(']', deep);
    fputs("}", deep);
    fclose(deep);
    expect_error(path, FG_EINVAL, "malformed JSON, or nested deeper than 1000 levels, at 1:", "deep nesting");
    /* 100k external images: listed (as dependencies) in n log n, not n^2
     * (CPU time: the machine may be busy). */
    static char images[4 << 20];
    w = images + sprintf(images, "\"images\":[");
    for (int i = 0; i < 100000; i++) w += sprintf(w, "%s{\"uri\":\"i%d.png\"}", i ? "," : "", i);
    strcpy(w, "]");
    write_gltf(path, "[{\"mesh\":0}]", "[{\"nodes\":[0]}]", images);
    clock_t c0 = clock();
    CHECK(fg_gltf_read(path, &m, err, sizeof err) == 0, "100k images: %s", err);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    CHECK(m.file_count == 100000 && cpu < 4, "100k images: %zu files listed in %.1f s of CPU", m.file_count, cpu);
    fg_gltf_mesh_free(&m);
    /* A deep chain is walked without recursion and the mesh found. */
    static char chain[1 << 20];
    w = chain + sprintf(chain, "[");
    for (int i = 0; i < 20000; i++) w += sprintf(w, "{\"children\":[%d]},", i + 1);
    strcpy(w, "{\"mesh\":0}]");
    CHECK(fg_gltf_read(write_gltf(path, chain, "[{\"nodes\":[0]}]", NULL), &m, err, sizeof err) == 0, "chain: %s", err);
    CHECK(m.triangle_count == 1, "chain: %zu triangles", m.triangle_count);
    fg_gltf_mesh_free(&m);

    /* FIFOs where the file or its buffer should be. */
    snprintf(fifo, sizeof fifo, "%s/fifo.bin", dir);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo %s", fifo);
    expect_error(fifo, FG_EIO, "cannot open: not a regular file", "FIFO as the glTF");
    write_gltf(path, "[{\"mesh\":0}]", "[{\"nodes\":[0]}]", NULL);
    FILE *f = fopen(path, "w");
    fputs("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"buffers\":[{\"byteLength\":36,\"uri\":\"fifo.bin\"}]}",
          f);
    fclose(f);
    expect_error(path, FG_EIO, "buffers[0]: ", "FIFO as a buffer");
    expect_error(path, FG_EIO, "fifo.bin: not a regular file", "FIFO as a buffer");

    /* Buffer sizes are checked against the files before reading. */
    char bin[512];
    snprintf(bin, sizeof bin, "%s/small.bin", dir);
    f = fopen(bin, "w");
    fwrite(quad, 1, 36, f);
    fclose(f);
    f = fopen(path, "w");
    fputs("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"buffers\":[{\"byteLength\":1000000,\"uri\":\"small.bin\"}]}",
          f);
    fclose(f);
    expect_error(path, FG_EINVAL, "buffers[0]: ", "byteLength against the file");
    expect_error(path, FG_EINVAL, "small.bin has 36 bytes, byteLength says 1000000", "byteLength against the file");
    f = fopen(path, "w");
    fputs("{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"buffers\":[{\"byteLength\":36,\"uri\":\"small.bin\"},{\"byteLength\":600000000,\"uri\":\"small.bin\"}]}",
          f);
    fclose(f);
    expect_error(path, FG_EINVAL, "buffers: 600000036 bytes or more in all: larger than the 512 MB a head may have",
                 "buffers in all");
    unlink(bin);

    /* A 1 GiB (sparse) image the reader does not use: never read. */
    snprintf(big, sizeof big, "%s/big.png", dir);
    f = fopen(big, "w");
    fclose(f);
    CHECK(truncate(big, (off_t)1 << 30) == 0, "truncate %s", big);
    write_gltf(path, "[{\"mesh\":0}]", "[{\"nodes\":[0]}]", "\"images\":[{\"uri\":\"big.png\"}]");
    double mb = read_rss_mb(path);
    CHECK(mb > 0 && mb < 200, "reading a glTF with a 1 GiB image: peak RSS %.0f MB", mb);
    CHECK(fg_gltf_read(path, &m, err, sizeof err) == 0, "with an unused image: %s", err);
    CHECK(m.file_count == 1 && strstr(m.files[0], "big.png"), "the image is still named as a dependency");
    fg_gltf_mesh_free(&m);
    alarm(0);
    unlink(big);
    unlink(fifo);
    unlink(path);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s MEDIAPIPE_ASSET_DIR\n", argv[0]);
        return 2;
    }
    if (argc == 3 && strcmp(argv[1], "--rss") == 0) {
        rss_mode(argv[2]);
        return 0;
    }
    g_dir = argv[1];
    snprintf(g_tmp, sizeof g_tmp, "/tmp/fg_test_gltf_%d.gltf", (int)getpid());
    test_mediapipe();
    test_crafted();
    char dir[] = "/tmp/fg_test_gltf_XXXXXX";
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    test_hostile(dir);
    test_colors(dir);
    rmdir(dir);
    unlink(g_tmp);
    TEST_DONE();
}
