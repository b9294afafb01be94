/* Morph targets through the glTF reader (dense and sparse, named) and the
 * character export's splice (fg_rig_glb): the seed triangle with two
 * targets reads back exactly; the spliced file keeps the old JSON text
 * and BIN bytes and reads back; bad sources are refused with a message. */
#define _POSIX_C_SOURCE 200809L
#include "fg_gltf.h"
#include "fg_rig_glb.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_check.h"

static unsigned char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)size);
    *n = fread(b, 1, (size_t)size, f);
    fclose(f);
    return b;
}

static uint32_t u32(const unsigned char *p) { return p[0] | p[1] << 8 | p[2] << 16 | (uint32_t)p[3] << 24; }

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s SEED.glb WORK_DIR\n", argv[0]);
        return 2;
    }
    char err[600] = "";
    fg_gltf_mesh m;
    CHECK(fg_gltf_read(argv[1], &m, err, sizeof err) == 0, "read: %s", err);
    CHECK(m.target_count == 2, "%zu targets", m.target_count);
    CHECK(m.target_count == 2 && !strcmp(m.target_names[0], "jawOpen") && !strcmp(m.target_names[1], "eyeBlink_L"),
          "target names");
    CHECK(m.node_index == 0 && m.mesh_index == 0, "node %d mesh %d", m.node_index, m.mesh_index);
    if (m.target_count == 2) {
        const float *t0 = m.targets, *t1 = m.targets + 9;
        CHECK(t0[1] == 0.1f && t0[4] == 0.1f && t0[7] == 0, "dense target: %g %g %g", t0[1], t0[4], t0[7]);
        CHECK(t1[6] == 0.2f && t1[0] == 0 && t1[3] == 0 && t1[7] == 0, "sparse target: vertex 2 x = %g", t1[6]);
    }

    /* Splice: the old JSON text stays, with insertions only. */
    size_t n = 0;
    unsigned char *src = slurp(argv[1], &n);
    float w[6] = {0, 0, 0.5f, 1, 0, 0}; /* room for the 2 x 3 of the count-mismatch case */
    fg_rig_animation an = {0, 2, 2, 30, w, "talk"};
    unsigned char *out = NULL;
    size_t out_n = 0;
    CHECK(fg_rig_glb_add_animation(src, n, &an, &out, &out_n, err, sizeof err) == 0, "splice: %s", err);
    if (out) {
        const char *oj = (const char *)out + 20, *sj = (const char *)src + 20;
        size_t ol = u32(out + 12), sl = u32(src + 12);
        /* Every character of the old JSON appears in order in the new one
         * (digits aside: buffers[0].byteLength changes). */
        size_t i = 0;
        for (size_t k = 0; k < ol && i < sl; k++) {
            while (i < sl && sj[i] >= '0' && sj[i] <= '9') i++;
            if (i < sl && oj[k] == sj[i]) i++;
        }
        while (i < sl && (sj[i] == ' ' || (sj[i] >= '0' && sj[i] <= '9'))) i++; /* the old chunk's padding */
        CHECK(i == sl, "the old JSON text is not kept (%zu of %zu bytes found in order)", i, sl);
        CHECK(strstr(oj, "\"animations\":[{\"name\":\"talk\"") != NULL, "animation added: %.*s", (int)ol, oj);
        const unsigned char *ob = out + 20 + ol + 8, *sb = src + 20 + sl + 8;
        CHECK(memcmp(ob, sb, u32(src + 20 + sl)) == 0, "the old BIN bytes are not kept");
        char path[4096];
        snprintf(path, sizeof path, "%s/spliced.glb", argv[2]);
        FILE *f = fopen(path, "wb");
        fwrite(out, 1, out_n, f);
        fclose(f);
        fg_gltf_mesh back;
        CHECK(fg_gltf_read(path, &back, err, sizeof err) == 0, "spliced file: %s", err);
        CHECK(back.target_count == 2 && back.vertex_count == m.vertex_count, "spliced file's mesh");
        fg_gltf_mesh_free(&back);
        free(out);
    }

    /* Refusals. */
    an.target_count = 3;
    CHECK(fg_rig_glb_add_animation(src, n, &an, &out, &out_n, err, sizeof err) == -1 &&
              strstr(err, "has 2 morph targets, the animation 3"),
          "count mismatch: %s", err);
    an.target_count = 2;
    an.node = 5;
    CHECK(fg_rig_glb_add_animation(src, n, &an, &out, &out_n, err, sizeof err) == -1 &&
              strstr(err, "nodes[5] does not exist"),
          "missing node: %s", err);
    an.node = 0;
    CHECK(fg_rig_glb_add_animation((const unsigned char *)"{\"asset\":{}}", 12, &an, &out, &out_n, err, sizeof err) ==
                  -1 &&
              strstr(err, "not a .glb"),
          "not a glb: %s", err);
    w[0] = NAN;
    CHECK(fg_rig_glb_add_animation(src, n, &an, &out, &out_n, err, sizeof err) == -1 && strstr(err, "not finite"),
          "NaN weight: %s", err);
    free(src);
    fg_gltf_mesh_free(&m);
    TEST_DONE();
}
