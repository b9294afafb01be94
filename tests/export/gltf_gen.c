/* Writes a test mesh + motion through fg_gltf_export as DIR/sphere.glb and
 * DIR/sphere.gltf, and our own vertex positions at some frames as
 * DIR/expect.json, for gltf_check.py and the validator.  Also checks the
 * writer's errors. */
/* Each step uses what the one before made: the first failed CHECK ends the
 * test. */
#define FG_CHECK_STOP
#include "fg_check.h"
#include "fg_test_scene.h"

#include "fg_gltf_export.h"

#include <fg_gltf.h>
#include <fcntl.h>
#include <unistd.h>

static unsigned char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    CHECK(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *d = malloc(*n ? *n : 1);
    CHECK(d && fread(d, 1, *n, f) == *n);
    fclose(f);
    return d;
}

/* targets: the target names the file should give, as a JSON list. */
static void write_expect_named(const test_scene *s, const char *path, const char *targets) {
    FILE *f = fopen(path, "w");
    CHECK(f);
    const size_t frames[] = {0, 1, 37, 100, 149};
    float *pos = malloc(s->motion.dim * sizeof *pos);
    fprintf(f, "{\"fps\": %.17g, \"frames\": %zu, \"targets\": %s, \"positions\": {", s->motion.fps, s->motion.frames,
            targets);
    for (size_t i = 0; i < sizeof frames / sizeof *frames; i++) {
        test_scene_positions(s, frames[i], pos);
        fprintf(f, "%s\"%zu\": [", i ? ", " : "", frames[i]);
        for (size_t d = 0; d < s->motion.dim; d++) fprintf(f, "%s%.9g", d ? "," : "", pos[d]);
        fprintf(f, "]");
    }
    fprintf(f, "}}\n");
    fclose(f);
    free(pos);
}

static void write_expect(const test_scene *s, const char *path) {
    write_expect_named(s, path,
                       "[\"shape1+\", \"shape1-\", \"shape2+\", \"shape2-\", \"shape3+\", \"shape3-\", "
                       "\"shape4+\", \"shape4-\"]");
}

/* One shape that pulls the sphere's top cap (rings 1..3 of 12) onto its
 * pole, exactly in floats, its weight rising to 1: at weight 1 the
 * vertices inside the cap have no triangle with an area left, so their
 * normal sums vanish (+z) however the sums are formed. */
static void make_collapse(test_scene *s, const char *dir) {
    test_scene_make(s, 12, 16, 2, 150, 100.0);
    float *sh = s->motion.shapes + s->motion.dim;
    for (size_t v = 17; v < 4 * 17; v++) { /* rings 1..3 of 17 vertices each */
        const float *p = s->mesh.positions + 3 * v;
        sh[3 * v] = -p[0], sh[3 * v + 1] = 80.0f - p[1], sh[3 * v + 2] = -p[2];
    }
    for (size_t f = 0; f < 150; f++) s->motion.weights[2 * f + 1] = (float)f / 149.0f;
    char path[1024], err[512];
    fg_gltf_export_opts o = {.binary = 1, .metres = 1};
    snprintf(path, sizeof path, "%s/collapse.glb", dir);
    CHECK(fg_gltf_export(&s->mesh, &s->motion, path, &o, err, sizeof err) == FG_OK, "%s", err);
    snprintf(path, sizeof path, "%s/expect_collapse.json", dir);
    write_expect_named(s, path, "[\"shape1\"]");
}

/* Each bump cut to its cap (zero where under a quarter of its height), so
 * every target moves a few vertices and is written sparse. */
static void make_local(test_scene *s) {
    const size_t D = s->motion.dim;
    for (size_t j = 0; j < s->motion.shape_count; j++) {
        float *sh = s->motion.shapes + j * D;
        for (size_t v = 0; v < D / 3; v++) {
            double l = sqrt((double)sh[3 * v] * sh[3 * v] + (double)sh[3 * v + 1] * sh[3 * v + 1] +
                            (double)sh[3 * v + 2] * sh[3 * v + 2]);
            if (l < 1.5) sh[3 * v] = sh[3 * v + 1] = sh[3 * v + 2] = 0;
        }
    }
}

/* The writer makes the same file of a target given dense or sparse: a
 * local target (sparse in the file) and a dense one (dense in the file),
 * each given both ways; a sparse target whose indices do not increase is
 * refused. */
static void check_sparse_input(const test_scene *local, const test_scene *s, const char *dir) {
    const size_t V = s->mesh.vertex_count, D = 3 * V;
    const float *dense[2] = {local->motion.shapes + 1 * D, s->motion.shapes + 2 * D};
    uint32_t *idx[2];
    float *val[2];
    fg_gltf_sparse sp[2];
    for (int k = 0; k < 2; k++) {
        idx[k] = malloc(V * sizeof **idx);
        val[k] = malloc(D * sizeof **val);
        size_t n = 0;
        for (size_t v = 0; v < V; v++)
            if (dense[k][3 * v] != 0 || dense[k][3 * v + 1] != 0 || dense[k][3 * v + 2] != 0) {
                idx[k][n] = (uint32_t)v;
                memcpy(val[k] + 3 * n++, dense[k] + 3 * v, 3 * sizeof(float));
            }
        sp[k] = (fg_gltf_sparse){n, idx[k], val[k], 0};
    }
    CHECK(fg_gltf_sparse_pays(sp[0].count, V) && !fg_gltf_sparse_pays(sp[1].count, V));
    const float w[2 * 3] = {0, 0, 0.5f, 0.25f, 1, 1};
    fg_gltf_scene sc = {.name = "sparse",
                        .vertex_count = V,
                        .positions = s->mesh.positions,
                        .normals = s->mesh.normals,
                        .triangle_count = s->mesh.triangle_count,
                        .indices = s->mesh.indices,
                        .target_count = 2,
                        .targets = dense,
                        .target_normals = dense,
                        .frames = 3,
                        .fps = 30,
                        .weights = w};
    char a[1024], b[1024], err[512];
    snprintf(a, sizeof a, "%s/given_dense.glb", dir);
    snprintf(b, sizeof b, "%s/given_sparse.glb", dir);
    CHECK(fg_gltf_write(&sc, a, 1, err, sizeof err) == 0);
    sc.targets = NULL;
    sc.target_normals = NULL;
    sc.sparse_targets = sp;
    sc.sparse_normals = sp;
    CHECK(fg_gltf_write(&sc, b, 1, err, sizeof err) == 0);
    size_t na, nb;
    unsigned char *da = slurp(a, &na), *db = slurp(b, &nb);
    CHECK(na == nb && memcmp(da, db, na) == 0);
    free(da);
    free(db);
    idx[0][1] = idx[0][0];
    CHECK(fg_gltf_write(&sc, b, 1, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "targets[0]: sparse index 1") != NULL);
    idx[0][1] = idx[0][0] + 1;
    val[0][4] = NAN;
    CHECK(fg_gltf_write(&sc, b, 1, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "not finite") != NULL);
    val[0][4] = 1;
    /* Whole messages: "<name>: <problem>". */
    const char *const names[2] = {"ok", "bad\xff"};
    sc.target_names = names;
    char want[1200];
    snprintf(want, sizeof want, "%s: a target name \"bad\xff\" is not valid UTF-8", b);
    CHECK(fg_gltf_write(&sc, b, 1, err, sizeof err) == FG_EINVAL && strcmp(err, want) == 0, "%s", err);
    sc.target_names = NULL;
    CHECK(fg_gltf_write_fd(&sc, -1, 1, "x.glb", err, sizeof err) == FG_EIO);
    CHECK(strcmp(err, "x.glb: write error: Bad file descriptor") == 0, "%s", err);
    for (int k = 0; k < 2; k++) free(idx[k]), free(val[k]);
}

/* Read a written file back through fg_gltf_read (what fg.head.gltf/1
 * uses): the same positions, triangles and (targets != NULL) targets. */
/* n floats equal as numbers (the reader's transform makes -0 +0). */
static int same_floats(const float *a, const float *b, size_t n) {
    for (size_t i = 0; i < n; i++)
        if (a[i] != b[i]) return 0;
    return 1;
}

static void check_reads_back(const char *path, const fg_mesh *mesh, size_t J, const float *const *targets) {
    fg_gltf_mesh g;
    char err[512];
    CHECK(fg_gltf_read(path, &g, err, sizeof err) == 0, "%s", err);
    const size_t V = mesh->vertex_count;
    CHECK(g.vertex_count == V && g.triangle_count == mesh->triangle_count && g.target_count == J);
    CHECK(same_floats(g.positions, mesh->positions, 3 * V));
    CHECK(memcmp(g.indices, mesh->indices, 3 * mesh->triangle_count * sizeof(uint32_t)) == 0);
    for (size_t j = 0; targets && j < J; j++)
        CHECK(same_floats(g.targets + j * 3 * V, targets[j], 3 * V), "target %zu", j);
    fg_gltf_mesh_free(&g);
}

/* Targets the writer stores in its smallest forms read back as given: a
 * local one (sparse, byte indices), a dense one, one that is zero
 * everywhere (no data at all) and one listing zero values (left out),
 * sharing the first one's indices; the triangles as shorts. */
static void check_round_trip(const test_scene *local, const test_scene *s, const char *dir) {
    const size_t V = s->mesh.vertex_count, D = 3 * V;
    float *zero = calloc(D, sizeof *zero), *cut = malloc(D * sizeof *cut);
    const float *local_shape = local->motion.shapes + 1 * D;
    uint32_t *idx = malloc(V * sizeof *idx);
    float *val = malloc(D * sizeof *val);
    size_t n = 0;
    for (size_t v = 0; v < V; v++)
        if (local_shape[3 * v] != 0 || local_shape[3 * v + 1] != 0 || local_shape[3 * v + 2] != 0) {
            idx[n] = (uint32_t)v;
            for (int c = 0; c < 3; c++) val[3 * n + c] = n % 2 ? 0 : 2 * local_shape[3 * v + c];
            n++;
        }
    memset(cut, 0, D * sizeof *cut);
    for (size_t k = 0; k < n; k++) memcpy(cut + 3 * idx[k], val + 3 * k, 3 * sizeof(float));
    const float *dense[4] = {local_shape, s->motion.shapes + 2 * D, zero, NULL};
    const fg_gltf_sparse sp[4] = {{0}, {0}, {0}, {n, idx, val, 0}};
    const float *expect[4] = {local_shape, s->motion.shapes + 2 * D, zero, cut};
    const float w[4] = {0.5f, 0.25f, 1, 0.75f};
    fg_gltf_scene sc = {.name = "round trip",
                        .vertex_count = V,
                        .positions = s->mesh.positions,
                        .normals = s->mesh.normals,
                        .triangle_count = s->mesh.triangle_count,
                        .indices = s->mesh.indices,
                        .target_count = 4,
                        .targets = dense,
                        .target_normals = dense,
                        .sparse_targets = sp,
                        .sparse_normals = sp,
                        .frames = 1,
                        .fps = 30,
                        .weights = w};
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/round_trip.glb", dir);
    CHECK(fg_gltf_write(&sc, path, 1, err, sizeof err) == 0, "%s", err);
    check_reads_back(path, &s->mesh, 4, expect);
    free(zero);
    free(cut);
    free(idx);
    free(val);
}

static int same_file(const char *a, const char *b) {
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    for (int ca = 0, cb = 0; same && ca != EOF;) {
        ca = fgetc(fa), cb = fgetc(fb);
        same = ca == cb;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return same;
}

/* The rig callback of the tests: the rig's bytes kept in memory and
 * written to DIR/<name>, which is the URI. */
typedef struct test_rig {
    const char *dir, *name;
    unsigned char *bytes;
    size_t n;
} test_rig;

static int keep_rig(void *user, const fg_gltf_piece *pieces, size_t count, char *uri, size_t uri_size, char *err,
                    size_t err_size) {
    test_rig *r = user;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", r->dir, r->name);
    size_t n = 0;
    for (size_t i = 0; i < count; i++) n += pieces[i].size;
    free(r->bytes);
    r->bytes = malloc(n ? n : 1);
    r->n = 0;
    for (size_t i = 0; i < count; i++) {
        memcpy(r->bytes + r->n, pieces[i].data, pieces[i].size);
        r->n += pieces[i].size;
    }
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(r->bytes, 1, n, f) != n || fclose(f)) {
        snprintf(err, err_size, "cannot write %s", path);
        return -1;
    }
    snprintf(uri, uri_size, "%s", r->name);
    return 0;
}

/* The sphere as a rig and its clip (sphere_rig.gltf reading sphere-rig.bin),
 * and the rig being the same whatever the line: another clip of the same
 * shapes, its weights halved and one flipped, made afresh, gives the same
 * rig bytes; and a rig kept from the line before writes the same file as
 * one made for it. */
static void check_rig(test_scene *s, const char *dir) {
    char path[1024], err[768];
    test_rig r = {dir, "sphere-rig.bin", NULL, 0}, again = {dir, "sphere-rig2.bin", NULL, 0};
    double peak = 0;
    fg_gltf_export_opts o = {.metres = 1, .rig = keep_rig, .rig_user = &r, .peak = &peak};
    snprintf(path, sizeof path, "%s/sphere_rig.gltf", dir);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(fd >= 0 && fg_gltf_export_fd(&s->mesh, &s->motion, fd, path, &o, err, sizeof err) == FG_OK, "%s", err);
    close(fd);
    CHECK(peak > 0 && peak <= 1, "peak weight %g", peak);
    CHECK(fg_gltf_export_target_count(&s->motion, 1) == 8);
    /* Without a descriptor there is nowhere to say where the rig went. */
    CHECK(fg_gltf_export(&s->mesh, &s->motion, path, &o, err, sizeof err) == FG_EINVAL);

    const size_t n = s->motion.frames * s->motion.shape_count;
    float *keep = malloc(n * sizeof *keep);
    memcpy(keep, s->motion.weights, n * sizeof *keep);
    for (size_t i = 0; i < n; i++) s->motion.weights[i] *= (i % s->motion.shape_count == 1) ? -0.5f : 0.5f;
    o.rig_user = &again;
    char kept[1024];
    snprintf(kept, sizeof kept, "%s/sphere_rig2_kept.gltf", dir);
    fd = open(kept, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(fd >= 0 && fg_gltf_export_fd(&s->mesh, &s->motion, fd, kept, &o, err, sizeof err) == FG_OK, "%s", err);
    close(fd);
    fg_gltf_export_forget_rig();
    snprintf(path, sizeof path, "%s/sphere_rig2.gltf", dir);
    fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(fd >= 0 && fg_gltf_export_fd(&s->mesh, &s->motion, fd, path, &o, err, sizeof err) == FG_OK, "%s", err);
    close(fd);
    CHECK(again.n == r.n && memcmp(again.bytes, r.bytes, r.n) == 0, "another clip changed the rig");
    CHECK(same_file(kept, path), "the kept rig wrote another file than a rig made afresh");
    memcpy(s->motion.weights, keep, n * sizeof *keep);
    free(keep);
    free(r.bytes);
    free(again.bytes);
}

/* Bytes handed over by the writer: a file's, or a rig's. */
typedef struct held {
    unsigned char *p;
    size_t n;
} held;

static void hold(held *h, const fg_gltf_piece *pieces, size_t count) {
    h->n = 0;
    for (size_t i = 0; i < count; i++) h->n += pieces[i].size;
    free(h->p);
    h->p = malloc(h->n + 1);
    for (size_t i = 0, at = 0; i < count; at += pieces[i++].size) memcpy(h->p + at, pieces[i].data, pieces[i].size);
}

static int hold_file(void *user, const fg_gltf_piece *pieces, size_t count, char *err, size_t err_size) {
    (void)err, (void)err_size;
    hold(user, pieces, count);
    return 0;
}

static int hold_rig(void *user, const fg_gltf_piece *pieces, size_t count, char *uri, size_t uri_size, char *err,
                    size_t err_size) {
    (void)err, (void)err_size;
    hold(user, pieces, count);
    snprintf(uri, uri_size, "rig.bin");
    return 0;
}

/* s written as a rig and its clip: 1 when the file and the rig are the
 * same bytes as s written without a memo. */
static int same_as_fresh(const fg_gltf_scene *s) {
    held file = {0}, rig = {0}, file0 = {0}, rig0 = {0};
    char err[512];
    fg_gltf_scene fresh = *s;
    fresh.rig_memo = NULL;
    CHECK(fg_gltf_write_to(s, 0, hold_rig, &rig, hold_file, &file, "memo.gltf", err, sizeof err) == 0, "%s", err);
    CHECK(fg_gltf_write_to(&fresh, 0, hold_rig, &rig0, hold_file, &file0, "fresh.gltf", err, sizeof err) == 0, "%s",
          err);
    const int same = file.n == file0.n && memcmp(file.p, file0.p, file.n) == 0 && rig.n == rig0.n &&
                     memcmp(rig.p, rig0.p, rig.n) == 0;
    free(file.p), free(rig.p), free(file0.p), free(rig0.p);
    return same;
}

static float *copy_floats(const float *p, size_t n) {
    float *c = malloc(n * sizeof *c);
    memcpy(c, p, n * sizeof *c);
    return c;
}

/* A rig memo gives the file a write made afresh gives, for another clip
 * of the same rig; and it is not taken for a mesh with other values, nor
 * for targets in other arrays. */
static void check_rig_memo(test_scene *t) {
    const fg_mesh *m = &t->mesh;
    const fg_motion *mo = &t->motion;
    const size_t J = mo->shape_count, V = m->vertex_count;
    const float *targets[32];
    for (size_t j = 0; j < J; j++) targets[j] = mo->shapes + j * mo->dim;
    fg_gltf_rig_memo *memo = fg_gltf_rig_memo_new();
    CHECK(memo != NULL);
    fg_gltf_scene s = {.name = "memo",
                       .vertex_count = V,
                       .positions = m->positions,
                       .normals = m->normals,
                       .uvs = m->uvs,
                       .colors = m->colors,
                       .triangle_count = m->triangle_count,
                       .indices = m->indices,
                       .target_count = J,
                       .targets = targets,
                       .frames = mo->frames,
                       .fps = mo->fps,
                       .weights = mo->weights,
                       .rig_memo = memo};
    CHECK(same_as_fresh(&s), "the write that fills a memo differs from one without");
    CHECK(fg_gltf_rig_memo_uses(memo) == 0, "a memo was used before it was filled");
    float *weights = copy_floats(mo->weights, mo->frames * J);
    for (size_t i = 0; i < mo->frames * J; i++) weights[i] *= i % J == 2 ? -0.5f : 0.5f;
    s.weights = weights;
    CHECK(same_as_fresh(&s), "another clip of the memo's rig differs from one made afresh");
    CHECK(fg_gltf_rig_memo_uses(memo) == 1, "the memo was not used for the same rig");
    float *positions = copy_floats(m->positions, 3 * V);
    s.positions = positions;
    CHECK(same_as_fresh(&s) && fg_gltf_rig_memo_uses(memo) == 2, "the same values in another array");
    float *colors = copy_floats(m->colors, 3 * V);
    colors[3 * V - 1] = colors[3 * V - 1] > 0.5f ? 0.25f : 0.75f;
    s.colors = colors;
    CHECK(same_as_fresh(&s), "other colours written with the memo's");
    CHECK(fg_gltf_rig_memo_uses(memo) == 2, "the memo was taken for other colours");
    s.colors = m->colors;
    const float *moved[32];
    float *copies[32];
    for (size_t j = 0; j < J; j++) moved[j] = copies[j] = copy_floats(targets[j], mo->dim);
    s.targets = moved;
    CHECK(same_as_fresh(&s) && fg_gltf_rig_memo_uses(memo) == 2, "the memo was taken for other target arrays");
    s.targets = targets;
    CHECK(same_as_fresh(&s) && fg_gltf_rig_memo_uses(memo) == 3, "the memo was lost to another rig's write");
    for (size_t j = 0; j < J; j++) free(copies[j]);
    free(weights);
    free(positions);
    free(colors);
    fg_gltf_rig_memo_free(memo);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    test_scene s;
    test_scene_make(&s, 12, 16, 5, 150, 100.0);
    char path[1024], err[768];
    fg_gltf_export_opts o = {.binary = 1, .metres = 1};
    snprintf(path, sizeof path, "%s/sphere.glb", dir);
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_OK);
    o.binary = 0;
    snprintf(path, sizeof path, "%s/sphere.gltf", dir);
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_OK);
    /* Shape 0 is zero: dropped; each other one's weight takes both signs. */
    CHECK(fg_gltf_export_target_count(&s.motion, 0) == 8);
    check_rig(&s, dir);
    check_rig_memo(&s);

    snprintf(path, sizeof path, "%s/expect.json", dir);
    write_expect(&s, path);

    /* Local bumps: sparse targets, and the writer's sparse input. */
    test_scene local;
    test_scene_make(&local, 12, 16, 5, 150, 100.0);
    make_local(&local);
    check_sparse_input(&local, &s, dir);
    check_round_trip(&local, &s, dir);
    o.binary = 1;
    snprintf(path, sizeof path, "%s/local.glb", dir);
    CHECK(fg_gltf_export(&local.mesh, &local.motion, path, &o, err, sizeof err) == FG_OK);
    o.metres = 0; /* model units: the positions read back as they are */
    snprintf(path, sizeof path, "%s/local_model.glb", dir);
    CHECK(fg_gltf_export(&local.mesh, &local.motion, path, &o, err, sizeof err) == FG_OK);
    check_reads_back(path, &local.mesh, fg_gltf_export_target_count(&local.motion, 0), NULL);
    o.metres = 1;
    snprintf(path, sizeof path, "%s/expect_local.json", dir);
    write_expect(&local, path);
    test_scene_free(&local);
    make_collapse(&local, dir);
    test_scene_free(&local);
    o.binary = 0;

    /* Errors name the problem and write nothing. */
    snprintf(path, sizeof path, "%s/bad.glb", dir);
    s.motion.space = FG_SPACE_MARKERS;
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "marker space") != NULL);
    s.motion.space = FG_SPACE_VERTICES;
    s.motion.frames = 0;
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "zero-length") != NULL);
    s.motion.frames = 150;
    s.motion.weights[7] = NAN;
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "weights[") != NULL && strstr(err, "not finite") != NULL);
    s.motion.weights[7] = 0;
    s.mesh.indices[5] = 99999;
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_EINVAL);
    CHECK(strstr(err, "triangle 1 uses vertex 99999") != NULL);
    CHECK(access(path, F_OK) != 0);
    s.mesh.indices[5] = 0;
    snprintf(path, sizeof path, "%s/no/such/dir/x.glb", dir);
    CHECK(fg_gltf_export(&s.mesh, &s.motion, path, &o, err, sizeof err) == FG_EIO);
    CHECK(strstr(err, path) != NULL);
    test_scene_free(&s);
    printf("ok gltf_gen\n");
    return 0;
}
