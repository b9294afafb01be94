/* fg_gltf — glTF 2.0 (.gltf / .glb) through tinygltf, behind a C interface.
 *
 * The only C++ in the plugins (fg_gltf.cc); everything it hands back is
 * plain malloc'd arrays, so C callers never see tinygltf.
 *
 * Reader: the mesh of the first node (depth-first, in scene order) of the
 * default scene (or scene 0; with no scenes, mesh 0 untransformed) that has
 * a mesh.  All its triangle primitives are merged into one vertex/index
 * list, with the node's world transform applied (normals by the inverse
 * transpose; winding flipped for mirroring transforms).  Triangle strips and
 * fans are converted to lists; non-indexed primitives get 0..n-1; u8, u16
 * and u32 indices are accepted.  Unknown extensions and attributes other
 * than POSITION, NORMAL and TEXCOORD_0 are ignored.  Refused, with an error
 * naming the file and the glTF path: no mesh, no POSITION, points/lines
 * modes, sparse accessors, accessors outside their buffers, indices out of
 * range, non-finite values, no triangles. */
#ifndef FG_GLTF_H
#define FG_GLTF_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fg_gltf_mesh {
    size_t vertex_count;
    float *positions;      /* V × 3, node transform applied                  */
    float *normals;        /* V × 3 unit, or NULL if any primitive lacks them */
    float *uvs;            /* V × 2, or NULL if any primitive lacks them      */
    size_t triangle_count;
    uint32_t *indices;     /* T × 3                                          */
    char name[128];        /* mesh name, or the file's base name             */
} fg_gltf_mesh;

/* Read `path` into *out (zeroed first).  Returns 0; or a negative FG_E*
 * code (FG_EIO: cannot read, FG_EINVAL: bad content, FG_ENOMEM) with a
 * message in err ("<path>: meshes[0].primitives[1]: ...").  On failure
 * *out holds nothing to free. */
int fg_gltf_read(const char *path, fg_gltf_mesh *out, char *err, size_t err_size);

/* Free the arrays of *m and zero it; NULL is a no-op. */
void fg_gltf_mesh_free(fg_gltf_mesh *m);

/* ==================================================================== */
/* WRITER (reserved for the export engineer: mesh + morph targets +      */
/* animation).  Append declarations below this line.                    */
/* ==================================================================== */

#ifdef __cplusplus
}
#endif
#endif
