/*
 * fuzz_gltf.c — libFuzzer target over the glTF head reader (fg_gltf_read,
 * tinygltf underneath): the input is a whole .gltf or .glb file (a .glb by
 * its magic).  Any crash, leak or sanitizer report is a failure, and so is
 * an accepted file that breaks the reader's promises: triangles whose
 * indices are in range, finite positions, unit-ish normals.
 */
#define _POSIX_C_SOURCE 200809L
#include "fg_gltf.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz_input.h"

/* Each input is written to one file in a directory of its own (external
 * URIs resolve there). */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fg_fuzz_input_file("head.gltf", data, size);
    fg_gltf_mesh m;
    char err[600] = "";
    int rc = fg_gltf_read(path, &m, err, sizeof err);
    if (getenv("FG_FUZZ_VERBOSE")) fprintf(stderr, "%s\n", rc ? err : "read");
    if (rc == 0) {
        if (m.vertex_count == 0 || m.triangle_count == 0 || !m.positions || !m.indices) abort();
        for (size_t i = 0; i < 3 * m.vertex_count; i++)
            if (!isfinite(m.positions[i])) abort();
        for (size_t i = 0; i < 3 * m.triangle_count; i++)
            if (m.indices[i] >= m.vertex_count) abort();
        for (size_t v = 0; m.normals && v < m.vertex_count; v++) {
            const float *n = m.normals + 3 * v;
            if (!(fabs(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1) < 1e-3)) abort();
        }
        fg_gltf_mesh_free(&m);
    } else if (!err[0]) {
        abort();
    }
    return 0;
}
