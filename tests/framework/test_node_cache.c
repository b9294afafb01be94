/* The node cache's two layers without the runner: every buffer type to
 * bytes and back (field for field, array bytes identical), every corrupted
 * or truncated blob refused, and the cache directory — hit, miss, refused
 * files, least-recently-used eviction, abandoned temporary files. */
#define _POSIX_C_SOURCE 200809L
#include <fcntl.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fg_buffer.h"
#include "fg_buffer_io.h"
#include "fg_error.h"
#include "fg_host.h"
#include "fg_node_cache.h"
#include "fg_check.h"

/* ---- building one buffer of each type ---------------------------------- */

static void *fill(fg_buffer *b, size_t bytes, unsigned seed) {
    unsigned char *p = fg_buffer_alloc(b, bytes);
    for (size_t i = 0; p && i < bytes; i++) p[i] = (unsigned char)(seed * 31 + i * 7);
    return p;
}

static float *floats(fg_buffer *b, size_t n, float base) {
    float *f = fg_buffer_alloc(b, n * sizeof *f);
    for (size_t i = 0; f && i < n; i++) f[i] = base + (float)i * 0.25f - (float)(i % 3) * 1e-7f;
    return f;
}

static const char *const *names(fg_buffer *b, size_t n, const char *stem) {
    const char **a = fg_buffer_alloc(b, n * sizeof *a);
    for (size_t i = 0; a && i < n; i++) {
        char s[64];
        snprintf(s, sizeof s, "%s%zu", stem, i);
        a[i] = fg_buffer_strdup(b, s);
    }
    return a;
}

/* full: every optional array present; otherwise the optional ones NULL. */
static fg_buffer *make(int type, int full) {
    fg_buffer *b = fg_buffer_new(type);
    switch (type) {
    case FG_TYPE_TEXT: ((fg_text *)b)->text = fg_buffer_strdup(b, full ? "Hello there, ünïcode." : ""); break;
    case FG_TYPE_PHONEMES: {
        fg_phonemes *p = (fg_phonemes *)b;
        p->count = 3;
        p->duration = 0.9;
        p->items = fg_buffer_alloc(b, 3 * sizeof *p->items);
        const char *sym[] = {"", "h", "aɪ"};
        for (int i = 0; i < 3; i++)
            p->items[i] = (fg_phoneme){fg_buffer_strdup(b, sym[i]), i * 0.3, i * 0.3 + 0.3, i ? 1 + i : 0, i - 1};
        p->text = full ? fg_buffer_strdup(b, "Hi") : NULL;
        p->language = full ? fg_buffer_strdup(b, "en-us") : NULL;
        break;
    }
    case FG_TYPE_AUDIO: {
        fg_audio *a = (fg_audio *)b;
        a->sample_rate = 22050;
        a->count = full ? 1001 : 0;
        a->samples = full ? floats(b, a->count, -0.5f) : NULL;
        break;
    }
    case FG_TYPE_TRACK: {
        fg_track *t = (fg_track *)b;
        t->fps = 29.97;
        t->frames = 5;
        t->channels = 3;
        t->data = floats(b, 15, 1.5f);
        t->names = full ? names(b, 3, "ch") : NULL;
        break;
    }
    case FG_TYPE_FIELD: {
        fg_field *f = (fg_field *)b;
        f->domain = FG_FIELD_MARKERS;
        f->count = 7;
        f->channels = 2;
        f->data = floats(b, 14, 0);
        f->names = full ? names(b, 2, "region") : NULL;
        break;
    }
    case FG_TYPE_MARKERS: {
        fg_markers *m = (fg_markers *)b;
        m->count = 4;
        m->positions = floats(b, 12, -3);
        m->names = full ? names(b, 4, "m") : NULL;
        m->groups = full ? fill(b, 4, 1) : NULL;
        m->lost = full ? fill(b, 4, 2) : NULL;
        break;
    }
    case FG_TYPE_MESH: {
        fg_mesh *m = (fg_mesh *)b;
        size_t v = 4;
        m->vertex_count = v;
        m->positions = floats(b, v * 3, 0);
        m->normals = floats(b, v * 3, 1);
        m->uvs = full ? floats(b, v * 2, 2) : NULL;
        m->colors = full ? floats(b, v * 3, 3) : NULL;
        m->parts = full ? fill(b, v, 3) : NULL;
        m->triangle_count = 2;
        m->indices = fg_buffer_alloc(b, 6 * sizeof *m->indices);
        uint32_t idx[6] = {0, 1, 2, 2, 1, 3};
        memcpy(m->indices, idx, sizeof idx);
        m->face_xy = floats(b, v * 2, 0.1f);
        for (int i = 0; i < FG_FP_COUNT; i++) {
            m->feature_vertex[i] = (uint32_t)(i % 4);
            for (int c = 0; c < 3; c++) m->feature_pos[i][c] = (float)i + 0.1f * (float)c;
        }
        m->capture_scale = 0.01f;
        for (int i = 0; i < 9; i++) m->capture_rotation[i] = (float)(i % 4 == 0);
        m->capture_translation[0] = 1, m->capture_translation[1] = -2, m->capture_translation[2] = 3;
        m->mesh_scale = 0.01f;
        m->marker_count = 3;
        m->marker_pos = floats(b, 9, 5);
        m->marker_vertex = full ? fg_buffer_alloc(b, 3 * sizeof(uint32_t)) : NULL;
        if (m->marker_vertex) m->marker_vertex[0] = 3, m->marker_vertex[1] = 1;
        m->marker_lost = full ? fill(b, 3, 4) : NULL;
        m->marker_groups = full ? fill(b, 3, 5) : NULL;
        m->marker_names = full ? names(b, 3, "mk") : NULL;
        m->cut_edge_count = full ? 1 : 0;
        if (full) {
            m->cut_edges = fg_buffer_alloc(b, 2 * sizeof(uint32_t));
            m->cut_edges[0] = 1, m->cut_edges[1] = 2;
        }
        m->lip_side = full ? fill(b, v, 6) : NULL;
        m->name = full ? fg_buffer_strdup(b, "a quad") : NULL;
        break;
    }
    case FG_TYPE_LAYOUT: {
        fg_layout *l = (fg_layout *)b;
        l->node_count = 3;
        l->nodes = fg_buffer_alloc(b, 3 * sizeof *l->nodes);
        l->nodes[0] = (fg_layout_node){FG_LAYOUT_SPLIT_X, 0.5f, 0.12f, 1, 2, -1};
        l->nodes[1] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 0};
        l->nodes[2] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 1};
        l->region_count = 2;
        l->region_names = names(b, 2, "side");
        break;
    }
    case FG_TYPE_MOTION: {
        fg_motion *m = (fg_motion *)b;
        m->space = FG_SPACE_VERTICES;
        m->fps = 100;
        m->frames = 6;
        m->shape_count = 2;
        m->dim = 9;
        m->shapes = floats(b, 18, -1);
        m->weights = floats(b, 12, 0.5f);
        m->shape_names = full ? names(b, 2, "happy.pc") : NULL;
        if (full) {
            m->shape_region = fg_buffer_alloc(b, 2 * sizeof(int32_t));
            m->shape_region[0] = -1, m->shape_region[1] = 4;
        }
        break;
    }
    }
    return b;
}

/* ---- comparing field for field ----------------------------------------- */

static int same_str(const char *a, const char *b) { return (!a && !b) || (a && b && strcmp(a, b) == 0); }

static int same_arr(const void *a, const void *b, size_t bytes) {
    return (!a && !b) || (a && b && memcmp(a, b, bytes) == 0);
}

static int same_names(const char *const *a, const char *const *b, size_t n) {
    if (!a || !b) return !a && !b;
    for (size_t i = 0; i < n; i++)
        if (!same_str(a[i], b[i])) return 0;
    return 1;
}

static int same(const fg_buffer *x, const fg_buffer *y) {
    if (x->type != y->type || x->version != y->version || x->struct_size != y->struct_size) return 0;
    switch (x->type) {
    case FG_TYPE_TEXT: return same_str(((const fg_text *)x)->text, ((const fg_text *)y)->text);
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *a = (const fg_phonemes *)x, *b = (const fg_phonemes *)y;
        if (a->count != b->count || memcmp(&a->duration, &b->duration, 8) || !same_str(a->text, b->text) ||
            !same_str(a->language, b->language))
            return 0;
        for (size_t i = 0; i < a->count; i++) {
            const fg_phoneme *p = &a->items[i], *q = &b->items[i];
            if (!same_str(p->symbol, q->symbol) || memcmp(&p->start, &q->start, 8) || memcmp(&p->end, &q->end, 8) ||
                p->cls != q->cls || p->word != q->word)
                return 0;
        }
        return 1;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)x, *b = (const fg_audio *)y;
        return a->sample_rate == b->sample_rate && a->count == b->count &&
               same_arr(a->samples, b->samples, a->count * 4);
    }
    case FG_TYPE_TRACK: {
        const fg_track *a = (const fg_track *)x, *b = (const fg_track *)y;
        return !memcmp(&a->fps, &b->fps, 8) && a->frames == b->frames && a->channels == b->channels &&
               same_arr(a->data, b->data, a->frames * a->channels * 4) && same_names(a->names, b->names, a->channels);
    }
    case FG_TYPE_FIELD: {
        const fg_field *a = (const fg_field *)x, *b = (const fg_field *)y;
        return a->domain == b->domain && a->count == b->count && a->channels == b->channels &&
               same_arr(a->data, b->data, a->count * a->channels * 4) && same_names(a->names, b->names, a->channels);
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *a = (const fg_markers *)x, *b = (const fg_markers *)y;
        return a->count == b->count && same_arr(a->positions, b->positions, a->count * 12) &&
               same_names(a->names, b->names, a->count) && same_arr(a->groups, b->groups, a->count) &&
               same_arr(a->lost, b->lost, a->count);
    }
    case FG_TYPE_MESH: {
        const fg_mesh *a = (const fg_mesh *)x, *b = (const fg_mesh *)y;
        size_t v = a->vertex_count, k = a->marker_count;
        return v == b->vertex_count && same_arr(a->positions, b->positions, v * 12) &&
               same_arr(a->normals, b->normals, v * 12) && same_arr(a->uvs, b->uvs, v * 8) &&
               same_arr(a->colors, b->colors, v * 12) && same_arr(a->parts, b->parts, v) &&
               a->triangle_count == b->triangle_count && same_arr(a->indices, b->indices, a->triangle_count * 12) &&
               same_arr(a->face_xy, b->face_xy, v * 8) &&
               !memcmp(a->feature_vertex, b->feature_vertex, sizeof a->feature_vertex) &&
               !memcmp(a->feature_pos, b->feature_pos, sizeof a->feature_pos) &&
               !memcmp(&a->capture_scale, &b->capture_scale, 4) &&
               !memcmp(a->capture_rotation, b->capture_rotation, sizeof a->capture_rotation) &&
               !memcmp(a->capture_translation, b->capture_translation, sizeof a->capture_translation) &&
               !memcmp(&a->mesh_scale, &b->mesh_scale, 4) && k == b->marker_count &&
               same_arr(a->marker_pos, b->marker_pos, k * 12) && same_arr(a->marker_vertex, b->marker_vertex, k * 4) &&
               same_arr(a->marker_lost, b->marker_lost, k) && same_arr(a->marker_groups, b->marker_groups, k) &&
               same_names(a->marker_names, b->marker_names, k) && a->cut_edge_count == b->cut_edge_count &&
               same_arr(a->cut_edges, b->cut_edges, a->cut_edge_count * 8) && same_arr(a->lip_side, b->lip_side, v) &&
               same_str(a->name, b->name);
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *a = (const fg_layout *)x, *b = (const fg_layout *)y;
        if (a->node_count != b->node_count || a->region_count != b->region_count ||
            !same_names(a->region_names, b->region_names, a->region_count))
            return 0;
        for (size_t i = 0; i < a->node_count; i++) {
            const fg_layout_node *p = &a->nodes[i], *q = &b->nodes[i];
            if (p->kind != q->kind || memcmp(&p->at, &q->at, 4) || memcmp(&p->joint, &q->joint, 4) || p->a != q->a ||
                p->b != q->b || p->region != q->region)
                return 0;
        }
        return 1;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *a = (const fg_motion *)x, *b = (const fg_motion *)y;
        return a->space == b->space && !memcmp(&a->fps, &b->fps, 8) && a->frames == b->frames &&
               a->shape_count == b->shape_count && a->dim == b->dim &&
               same_arr(a->shapes, b->shapes, a->shape_count * a->dim * 4) &&
               same_arr(a->weights, b->weights, a->frames * a->shape_count * 4) &&
               same_names(a->shape_names, b->shape_names, a->shape_count) &&
               same_arr(a->shape_region, b->shape_region, a->shape_count * 4);
    }
    }
    return 0;
}

static void test_round_trips(void) {
    for (int type = FG_TYPE_TEXT; type < FG_TYPE_COUNT_; type++) {
        for (int full = 0; full < 2; full++) {
            fg_buffer *b = make(type, full);
            char why[200] = "";
            CHECK(b && fg_buffer_check(b, why, sizeof why) == 0);
            fg_bytes bytes = {0};
            CHECK(fg_buffer_serialize(b, &bytes) == 0 && !bytes.failed);
            size_t used = 0;
            fg_buffer *c = fg_buffer_deserialize(bytes.data, bytes.len, &used, why, sizeof why);
            if (!c) fprintf(stderr, "%s (full %d): %s\n", fg_type_name(type), full, why);
            CHECK(c && used == bytes.len);
            CHECK(c && same(b, c));
            /* Written again, the bytes are the same: nothing is lost or
             * made up on the way. */
            fg_bytes again = {0};
            CHECK(c && fg_buffer_serialize(c, &again) == 0 && again.len == bytes.len &&
                  memcmp(again.data, bytes.data, bytes.len) == 0);
            /* Every single flipped byte and every truncation is refused. */
            int accepted = 0;
            for (size_t i = 0; i < bytes.len; i++) {
                bytes.data[i] ^= 0x20;
                fg_buffer *x = fg_buffer_deserialize(bytes.data, bytes.len, &used, why, sizeof why);
                if (x) accepted++;
                fg_buffer_free(x);
                bytes.data[i] ^= 0x20;
            }
            for (size_t n = 0; n < bytes.len; n++) {
                fg_buffer *x = fg_buffer_deserialize(bytes.data, n, &used, why, sizeof why);
                if (x) accepted++;
                fg_buffer_free(x);
            }
            if (accepted) fprintf(stderr, "%s: %d damaged blobs accepted\n", fg_type_name(type), accepted);
            CHECK(accepted == 0);
            fg_bytes_free(&again);
            fg_bytes_free(&bytes);
            fg_buffer_free(c);
            fg_buffer_free(b);
        }
    }
}

/* Rewrite a blob's checksum after patching it, as a careless writer (or a
 * malicious file) would: only the content checks stand in the way. */
static void reseal(fg_bytes *b) {
    uint32_t crc = fg_crc32(b->data, b->len - 4);
    for (int i = 0; i < 4; i++) b->data[b->len - 4 + i] = (unsigned char)(crc >> (8 * i));
}

static void test_checked_content(void) {
    char why[200];
    size_t used;
    /* A huge frame count behind a valid checksum: refused, nothing huge
     * allocated (the data would have to be in the file). */
    fg_buffer *t = make(FG_TYPE_TRACK, 1);
    fg_bytes b = {0};
    CHECK(fg_buffer_serialize(t, &b) == 0);
    size_t frames_at = 28 + 8; /* header, then fps */
    for (int i = 0; i < 8; i++) b.data[frames_at + i] = (unsigned char)(((uint64_t)1 << 40) >> (8 * i));
    reseal(&b);
    fg_buffer *x = fg_buffer_deserialize(b.data, b.len, &used, why, sizeof why);
    CHECK(x == NULL && strstr(why, "malformed fg.track/1") != NULL);
    fg_buffer_free(x);
    fg_bytes_free(&b);
    fg_buffer_free(t);
    /* A mesh whose index points past its vertices: fg_buffer_check says no. */
    fg_buffer *m = make(FG_TYPE_MESH, 1);
    ((fg_mesh *)m)->indices[4] = 99;
    CHECK(fg_buffer_serialize(m, &b) == 0);
    x = fg_buffer_deserialize(b.data, b.len, &used, why, sizeof why);
    CHECK(x == NULL && strstr(why, "inconsistent fg.mesh/1: indices[4] = 99 is out of range") != NULL);
    fg_buffer_free(x);
    fg_bytes_free(&b);
    fg_buffer_free(m);
    /* Another format version or type version: a miss, with the reason. */
    fg_buffer *a = make(FG_TYPE_AUDIO, 1);
    CHECK(fg_buffer_serialize(a, &b) == 0);
    b.data[4] = 9;
    reseal(&b);
    x = fg_buffer_deserialize(b.data, b.len, &used, why, sizeof why);
    CHECK(x == NULL && strcmp(why, "buffer format 9, this build reads 1") == 0);
    b.data[4] = 1;
    b.data[12] = 2;
    reseal(&b);
    x = fg_buffer_deserialize(b.data, b.len, &used, why, sizeof why);
    CHECK(x == NULL && strcmp(why, "fg.audio/1 version 2, this build has 1") == 0);
    fg_bytes_free(&b);
    fg_buffer_free(a);
}

/* ---- the cache directory ---------------------------------------------- */

static const char *const T = "test.pair/1";
static const fg_plan_port ports2[] = {{"motion", FG_TYPE_MOTION, 0}, {"words", FG_TYPE_TEXT, 0}};

static char *entry(const char *dir, uint64_t key) { return fg_strfmt("%s/%016llx.fgn", dir, (unsigned long long)key); }

static long file_size(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void set_mtime(const char *path, time_t t) {
    struct timespec ts[2] = {{t, 0}, {t, 0}};
    utimensat(AT_FDCWD, path, ts, 0);
}

static int copy_file(const char *from, const char *to) {
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    int c, ok = a && b;
    while (ok && (c = fgetc(a)) != EOF) fputc(c, b);
    if (a) fclose(a);
    if (b) fclose(b);
    return ok ? 0 : -1;
}

static void test_directory(void) {
    const char *dir = "node-cache-test/nodes";
    system("rm -rf node-cache-test");
    fg_node_cache *c = fg_node_cache_new(dir, FG_NODE_CACHE_DEFAULT_MAX);
    fg_buffer *outs[2] = {make(FG_TYPE_MOTION, 1), make(FG_TYPE_TEXT, 1)};
    fg_node_warnings w = {0}, got = {0};
    fg_file_deps wd = {0}, gotd = {0};
    fg_node_warnings_add(&w, "clipped 3 samples");
    fg_node_warnings_add(&w, "");
    char why[256];
    fg_buffer *in[2];
    /* A miss on an empty (even absent) directory, with no complaint. */
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 && why[0] == 0 && !in[0]);
    CHECK(!fg_node_cache_dir_used(dir));
    CHECK(fg_node_cache_store(c, 42, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_dir_used(dir)); /* a batch's workers then start their rows at once */
    CHECK(fg_node_cache_written(c) == (uint64_t)file_size("node-cache-test/nodes/000000000000002a.fgn"));
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
    CHECK(in[0] && in[1] && same(in[0], outs[0]) && same(in[1], outs[1]));
    CHECK(got.count == 2 && strcmp(got.items[0], "clipped 3 samples") == 0 && strcmp(got.items[1], "") == 0);
    fg_buffer_free(in[0]);
    fg_buffer_free(in[1]);
    fg_node_warnings_free(&got);
    fg_file_deps_free(&gotd);
    /* The node's ports changed (another version of the plugin): refused. */
    const fg_plan_port renamed[] = {{"motion", FG_TYPE_MOTION, 0}, {"text", FG_TYPE_TEXT, 0}};
    CHECK(fg_node_cache_load(c, 42, T, 2, renamed, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "output 1 is \"words\", the node's is \"text\"") == 0 && !in[0] && !in[1]);
    const fg_plan_port retyped[] = {{"motion", FG_TYPE_TRACK, 0}, {"words", FG_TYPE_TEXT, 0}};
    CHECK(fg_node_cache_load(c, 42, T, 2, retyped, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "output \"motion\" is fg.motion/1, the port is fg.track/1") == 0);
    CHECK(fg_node_cache_load(c, 42, T, 1, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "2 outputs, the node has 1") == 0);
    /* Another node type under the same key (a collision of 64-bit keys,
     * however unlikely): refused. */
    CHECK(fg_node_cache_load(c, 42, "test.other/1", 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "holds a test.pair/1 node's outputs, not test.other/1's") == 0);
    /* A file renamed to another key is not that key's. */
    char *p42 = entry(dir, 42), *p43 = entry(dir, 43);
    CHECK(copy_file(p42, p43) == 0);
    CHECK(fg_node_cache_load(c, 43, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "holds key 000000000000002a") == 0);
    /* Damage anywhere, or a cut, is a miss; storing again repairs it. */
    long size = file_size(p42);
    int accepted = 0;
    for (long i = 0; i < size; i += 7) {
        FILE *f = fopen(p42, "r+b");
        fseek(f, i, SEEK_SET);
        int ch = fgetc(f);
        fseek(f, i, SEEK_SET);
        fputc(ch ^ 0x01, f);
        fclose(f);
        if (fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0) {
            accepted++;
            fg_buffer_free(in[0]);
            fg_buffer_free(in[1]);
            fg_node_warnings_free(&got);
            fg_file_deps_free(&gotd);
        }
        f = fopen(p42, "r+b");
        fseek(f, i, SEEK_SET);
        fputc(ch, f);
        fclose(f);
    }
    CHECK(accepted == 0);
    CHECK(truncate(p42, size - 1) == 0);
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "output \"words\": truncated: 31 payload and 4 checksum bytes declared, 34 left") == 0);
    CHECK(truncate(p42, size / 2) == 0);
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
          strcmp(why, "output \"motion\": truncated: 202 payload and 4 checksum bytes declared, 78 left") == 0);
    CHECK(truncate(p42, 0) == 0);
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1);
    CHECK(fg_node_cache_store(c, 42, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0 && file_size(p42) == size);
    CHECK(fg_node_cache_load(c, 42, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
    fg_buffer_free(in[0]);
    fg_buffer_free(in[1]);
    fg_node_warnings_free(&got);
    fg_file_deps_free(&gotd);

    /* The files a node depends on are kept with its outputs and stat'ed
     * again on load: changed, removed or (named while missing) created,
     * the entry is refused. */
    {
        const char *dep = "node-cache-test/lib.dat", *absent = "node-cache-test/absent.dat";
        FILE *f = fopen(dep, "w");
        fputs("one", f);
        fclose(f);
        fg_file_deps d = {0};
        CHECK(fg_file_deps_add(&d, dep) == 0 && fg_file_deps_add(&d, absent) == 0 && fg_file_deps_add(&d, dep) == 0);
        CHECK(d.count == 2 && d.items[0].path[0] == '/' && strstr(d.items[0].path, "/node-cache-test/lib.dat"));
        CHECK(fg_node_cache_store(c, 44, T, 2, ports2, outs, &w, &d, why, sizeof why) == 0);
        CHECK(fg_node_cache_load(c, 44, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
        CHECK(gotd.count == 2 && strcmp(gotd.items[1].path, d.items[1].path) == 0 &&
              gotd.items[0].identity == d.items[0].identity && fg_file_deps_hash(&gotd) == fg_file_deps_hash(&d));
        fg_buffer_free(in[0]);
        fg_buffer_free(in[1]);
        fg_node_warnings_free(&got);
        fg_file_deps_free(&gotd);
        f = fopen(dep, "w");
        fputs("two!", f);
        fclose(f);
        CHECK(fg_node_cache_load(c, 44, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
              strstr(why, "/node-cache-test/lib.dat changed since") && !in[0] && gotd.count == 0 && got.count == 0);
        fg_file_deps_free(&d);
        CHECK(fg_file_deps_add(&d, dep) == 0 && fg_file_deps_add(&d, absent) == 0);
        CHECK(fg_node_cache_store(c, 44, T, 2, ports2, outs, &w, &d, why, sizeof why) == 0);
        fclose(fopen(absent, "w"));
        CHECK(fg_node_cache_load(c, 44, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
              strstr(why, "/node-cache-test/absent.dat changed since"));
        unlink(absent);
        CHECK(fg_node_cache_load(c, 44, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
        fg_buffer_free(in[0]);
        fg_buffer_free(in[1]);
        fg_node_warnings_free(&got);
        fg_file_deps_free(&gotd);
        unlink(dep);
        CHECK(fg_node_cache_load(c, 44, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
              strstr(why, "/node-cache-test/lib.dat changed since"));
        fg_file_deps_free(&d);
        char *p44 = entry(dir, 44);
        unlink(p44);
        free(p44);
    }

    /* Environment variables a node named (depends_on_env) are kept the
     * same way, as "$NAME", and compared on load: set, changed or unset
     * since, the entry is refused. */
    {
        unsetenv("FG_TEST_DEP_VAR");
        fg_file_deps d = {0};
        CHECK(fg_file_deps_add_env(&d, "FG_TEST_DEP_VAR") == 0 && fg_file_deps_add_env(&d, "FG_TEST_DEP_VAR") == 0);
        CHECK(d.count == 1 && strcmp(d.items[0].path, "$FG_TEST_DEP_VAR") == 0 && !fg_file_deps_changed(&d));
        uint64_t unset_hash = fg_file_deps_hash(&d);
        CHECK(fg_node_cache_store(c, 45, T, 2, ports2, outs, &w, &d, why, sizeof why) == 0);
        CHECK(fg_node_cache_load(c, 45, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
        CHECK(gotd.count == 1 && fg_file_deps_hash(&gotd) == unset_hash);
        fg_buffer_free(in[0]);
        fg_buffer_free(in[1]);
        fg_node_warnings_free(&got);
        fg_file_deps_free(&gotd);
        setenv("FG_TEST_DEP_VAR", "", 1); /* set, even empty, is not unset */
        CHECK(fg_node_cache_load(c, 45, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
              strcmp(why, "$FG_TEST_DEP_VAR changed since") == 0);
        CHECK(fg_file_deps_changed(&d) != NULL);
        fg_file_deps_free(&d);
        setenv("FG_TEST_DEP_VAR", "/data/one", 1);
        CHECK(fg_file_deps_add_env(&d, "FG_TEST_DEP_VAR") == 0 && fg_file_deps_hash(&d) != unset_hash);
        CHECK(fg_node_cache_store(c, 45, T, 2, ports2, outs, &w, &d, why, sizeof why) == 0);
        setenv("FG_TEST_DEP_VAR", "/data/two", 1);
        CHECK(fg_node_cache_load(c, 45, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1 &&
              strcmp(why, "$FG_TEST_DEP_VAR changed since") == 0);
        setenv("FG_TEST_DEP_VAR", "/data/one", 1);
        CHECK(fg_node_cache_load(c, 45, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0);
        fg_buffer_free(in[0]);
        fg_buffer_free(in[1]);
        fg_node_warnings_free(&got);
        fg_file_deps_free(&gotd);
        unsetenv("FG_TEST_DEP_VAR");
        CHECK(fg_node_cache_load(c, 45, T, 2, ports2, in, &got, &gotd, why, sizeof why) == -1);
        fg_file_deps_free(&d);
        char *p45 = entry(dir, 45);
        unlink(p45);
        free(p45);
    }

    /* Eviction: least recently used first, down to the budget; a hit
     * counts as a use. */
    fg_node_cache_evict(c);
    fg_node_cache_free(c);
    unlink(p43);
    c = fg_node_cache_new(dir, (uint64_t)size * 2);
    for (uint64_t k = 1; k <= 3; k++)
        CHECK(fg_node_cache_store(c, k, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    char *p1 = entry(dir, 1), *p2 = entry(dir, 2), *p3 = entry(dir, 3);
    set_mtime(p42, 1000);
    set_mtime(p1, 2000);
    set_mtime(p2, 3000);
    set_mtime(p3, 4000);
    CHECK(fg_node_cache_load(c, 1, T, 2, ports2, in, &got, &gotd, why, sizeof why) == 0); /* 1 is now the newest */
    fg_buffer_free(in[0]);
    fg_buffer_free(in[1]);
    fg_node_warnings_free(&got);
    fg_file_deps_free(&gotd);
    /* An abandoned temporary file goes; a fresh one (a writer at work) stays. */
    const char *old_tmp = "node-cache-test/nodes/.000000000000002a.fgn.tmp-1-0123456789abcdef";
    const char *new_tmp = "node-cache-test/nodes/.000000000000002a.fgn.tmp-2-0123456789abcdef";
    const char *other = "node-cache-test/nodes/README";
    fclose(fopen(old_tmp, "w"));
    fclose(fopen(new_tmp, "w"));
    fclose(fopen(other, "w"));
    set_mtime(old_tmp, 1000);
    uint64_t left = fg_node_cache_evict(c);
    CHECK(left == (uint64_t)size * 2);
    CHECK(file_size(p42) < 0 && file_size(p2) < 0 && file_size(p1) == size && file_size(p3) == size);
    CHECK(file_size(old_tmp) < 0 && file_size(new_tmp) == 0 && file_size(other) == 0);
    CHECK(fg_node_cache_written(c) == 0);
    /* An entry bigger than the whole budget is not written at all. */
    fg_node_cache_free(c);
    c = fg_node_cache_new(dir, 100);
    CHECK(fg_node_cache_store(c, 7, T, 2, ports2, outs, &w, &wd, why, sizeof why) == -1 &&
          strstr(why, "budget") != NULL);
    fg_node_cache_free(c);
    /* A directory that cannot be made: the reason, no crash. */
    fclose(fopen("node-cache-test/file", "w"));
    c = fg_node_cache_new("node-cache-test/file/nodes", FG_NODE_CACHE_DEFAULT_MAX);
    CHECK(fg_node_cache_store(c, 7, T, 2, ports2, outs, &w, &wd, why, sizeof why) == -1 &&
          strstr(why, "cannot create node-cache-test/file/nodes") != NULL);
    fg_node_cache_free(c);
    free(p1), free(p2), free(p3), free(p42), free(p43);
    fg_node_warnings_free(&w);
    fg_file_deps_free(&wd);
    fg_buffer_free(outs[0]);
    fg_buffer_free(outs[1]);
}

static void test_sizes(void) {
    uint64_t v = 1;
    CHECK(fg_node_cache_parse_size("0", &v) == 0 && v == 0);
    CHECK(fg_node_cache_parse_size("1048576", &v) == 0 && v == 1048576);
    CHECK(fg_node_cache_parse_size("64k", &v) == 0 && v == 65536);
    CHECK(fg_node_cache_parse_size("500M", &v) == 0 && v == 500ull << 20);
    CHECK(fg_node_cache_parse_size("2G", &v) == 0 && v == 2ull << 30);
    CHECK(fg_node_cache_parse_size("2GiB", &v) == 0 && v == 2ull << 30);
    CHECK(fg_node_cache_parse_size("1T", &v) == 0 && v == 1ull << 40);
    const char *bad[] = {"", "-1", "G", "2X", "1.5G", "2 G", "99999999999999999999", "20000000000T"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) CHECK(fg_node_cache_parse_size(bad[i], &v) == -1);
    setenv("FACEGRAPH_CACHE_MAX", "3M", 1);
    CHECK(fg_node_cache_env_max(&v) == 0 && v == 3u << 20);
    setenv("FACEGRAPH_CACHE_MAX", "lots", 1);
    CHECK(fg_node_cache_env_max(&v) == -1);
    unsetenv("FACEGRAPH_CACHE_MAX");
    CHECK(fg_node_cache_env_max(&v) == 0 && v == FG_NODE_CACHE_DEFAULT_MAX);
    setenv("FACEGRAPH_CACHE_DIR", "/somewhere/cache", 1);
    char *d = fg_node_cache_default_dir();
    CHECK_STR(d, "/somewhere/cache/nodes");
    free(d);
}

static void write_note(const char *path, unsigned long long total, unsigned long long scanned) {
    FILE *f = fopen(path, "w");
    CHECK(f);
    fprintf(f, "%020llu %020llu\n", total, scanned);
    fclose(f);
}

/* Eviction keeps the directory's total in a note, so a run that adds a
 * little does not stat every entry: the note is trusted while the budget
 * holds and its scan is recent; a note that says the budget is reached, a
 * damaged one and an old one make a full scan, which corrects it. */
static void test_usage_note(void) {
    const char *dir = "node-cache-usage/nodes", *note = "node-cache-usage/nodes/.usage";
    system("rm -rf node-cache-usage");
    fg_buffer *outs[2] = {make(FG_TYPE_MOTION, 1), make(FG_TYPE_TEXT, 1)};
    fg_node_warnings w = {0};
    fg_file_deps wd = {0};
    char why[256];
    fg_node_cache *c = fg_node_cache_new(dir, (uint64_t)1 << 30);
    CHECK(fg_node_cache_store(c, 1, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    char *p1 = entry(dir, 1);
    const uint64_t size = (uint64_t)file_size(p1);
    CHECK(fg_node_cache_evict(c) == size); /* no note yet: a scan */
    CHECK(file_size(note) == 42);
    /* A recent note is trusted: its total plus what was written. */
    write_note(note, 1000, (unsigned long long)time(NULL));
    CHECK(fg_node_cache_store(c, 2, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_evict(c) == 1000 + size);
    /* An old scan, a damaged note, a total over the budget: scanned again. */
    const unsigned long long old = (unsigned long long)time(NULL) - 7200;
    write_note(note, 1000, old);
    CHECK(fg_node_cache_store(c, 3, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_evict(c) == 3 * size);
    FILE *f = fopen(note, "w");
    fputs("garbage\n", f);
    fclose(f);
    CHECK(fg_node_cache_store(c, 4, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_evict(c) == 4 * size);
    fg_node_cache_free(c);
    c = fg_node_cache_new(dir, 3 * size);
    write_note(note, 0, (unsigned long long)time(NULL)); /* says empty; holds 4 */
    CHECK(fg_node_cache_store(c, 1, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_evict(c) == size); /* trusted: 0 + one entry */
    write_note(note, 3 * size, (unsigned long long)time(NULL));
    CHECK(fg_node_cache_store(c, 1, T, 2, ports2, outs, &w, &wd, why, sizeof why) == 0);
    CHECK(fg_node_cache_evict(c) == 3 * size); /* over the budget: scanned, one evicted */
    fg_node_cache_free(c);
    free(p1);
    fg_buffer_free(outs[0]);
    fg_buffer_free(outs[1]);
    system("rm -rf node-cache-usage");
}

int main(void) {
    test_round_trips();
    test_checked_content();
    test_directory();
    test_usage_note();
    test_sizes();
    TEST_DONE();
}
