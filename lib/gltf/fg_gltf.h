/* fg_gltf — glTF 2.0 (.gltf / .glb) through tinygltf, behind a C interface.
 *
 * The reader is the only C++ in the plugins (fg_gltf.cc, library fg_gltf);
 * everything it hands back is plain malloc'd arrays, so C callers never see
 * tinygltf.  The writer is C (fg_gltf_write.c, library fg_gltf_write, which
 * fg_gltf includes): a plugin that only writes loads no C++.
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
 * range, non-finite values, no triangles.
 *
 * Morph targets: the POSITION displacements of every target (dense or
 * sparse accessors, or none: zeros), merged over the primitives like the positions and
 * mapped by the node's transform, with their names from
 * mesh.extras.targetNames.  Every primitive must have the same number of
 * targets (as glTF requires). */
#ifndef FG_GLTF_H
#define FG_GLTF_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fg_gltf_mesh {
    size_t vertex_count;
    float *positions; /* V × 3, node transform applied                  */
    float *normals;   /* V × 3 unit, or NULL if any primitive lacks them */
    float *uvs;       /* V × 2, or NULL if any primitive lacks them      */
    float *colors;    /* V × 3 linear RGB of COLOR_0 (its alpha dropped),
                         or NULL if any primitive lacks them           */
    size_t triangle_count;
    uint32_t *indices; /* T × 3                                          */
    char name[128];    /* mesh name, or the file's base name             */
    /* The other files the glTF references (external buffers and images,
     * not data: URIs), each as read: the glTF's directory joined with the
     * decoded URI.  A cache must watch them as well as the file itself. */
    size_t file_count;
    char **files;
    /* Morph targets of the mesh: J × (V × 3) displacements, target j at
     * targets[j·3V]; names "" where the file gives none. */
    size_t target_count;
    float *targets;
    char **target_names;        /* J strings                                  */
    int mesh_index, node_index; /* glTF indices of the mesh read and of the
                                   node it was found at (-1: none)           */
} fg_gltf_mesh;

/* Read `path` into *out (zeroed first).  Returns 0; or a negative FG_E*
 * code (FG_EIO: cannot read, FG_EINVAL: bad content, FG_ENOMEM) with a
 * message in err ("<path>: meshes[0].primitives[1]: ...").  On failure
 * *out holds nothing to free. */
int fg_gltf_read(const char *path, fg_gltf_mesh *out, char *err, size_t err_size);

/* fg_gltf_read of the first node (same order) whose mesh or node is named
 * `mesh_name`; NULL or "" reads the first mesh as fg_gltf_read does.  No
 * such mesh is FG_EINVAL. */
int fg_gltf_read_named(const char *path, const char *mesh_name, fg_gltf_mesh *out, char *err, size_t err_size);

/* Free the arrays of *m and zero it; NULL is a no-op. */
void fg_gltf_mesh_free(fg_gltf_mesh *m);

/* ==================================================================== */
/* WRITER: mesh + morph targets + animation.                            */
/* ==================================================================== */

/* Writer: one mesh with morph targets and an animation of their weights.
 * The motions of facegraph are linear, so this is exact: the position of
 * vertex v at frame f in any glTF viewer is
 *     positions[v] + sum_j weights[f*J + j] * targets[j][3v ..]
 * (LINEAR sampler, one keyframe per frame at time f / fps).  Targets carry
 * POSITION displacements and, when given, NORMAL deltas; a target whose
 * moved vertices make fg_gltf_sparse_pays true is written as a sparse
 * accessor (those vertices' indices and values only), a target that is zero
 * everywhere as an accessor without data.  A target may come in dense
 * (V × 3) or already sparse (fg_gltf_sparse): the file means the same.
 * Indices take the smallest type that holds them, and sparse targets that
 * list the same vertices share one index list. */

/* Some vertices of a target, in increasing order, and their values (zero
 * ones allowed: the writer keeps them only where that lets targets share
 * an index list); every other vertex is zero. */
typedef struct fg_gltf_sparse {
    size_t count;
    const uint32_t *indices; /* count, strictly increasing, < V            */
    const float *values;     /* count × 3                                  */
    int as_given;            /* 1: written as listed, zeros too (the caller
                                chose them): no scan of the values for
                                zeros; targets given the same indices share
                                them as before                            */
} fg_gltf_sparse;

/* 1 if a target moving `moved` of `vertex_count` vertices is written
 * sparse (indices and values under 3/4 of the dense bytes), 0: dense. */
int fg_gltf_sparse_pays(size_t moved, size_t vertex_count);

typedef struct fg_gltf_scene {
    const char *name; /* mesh and node name, or NULL                */
    size_t vertex_count;
    const float *positions; /* V × 3                                      */
    const float *normals;   /* V × 3 or NULL (re-normalised on write)     */
    const float *uvs;       /* V × 2 or NULL                              */
    const float *colors;    /* V × 3 linear RGB or NULL (COLOR_0)         */
    size_t triangle_count;
    const uint32_t *indices;            /* T × 3                                      */
    size_t target_count;                /* J (0: a still mesh, no animation)          */
    const float *const *targets;        /* J pointers, each V × 3 displacements     */
    const char *const *target_names;    /* J names or NULL                      */
    const float *const *target_normals; /* J pointers (V × 3 normal deltas) or NULL */
    size_t frames;                      /* F >= 1 when J > 0                          */
    double fps;                         /* > 0                                        */
    const float *weights;               /* F × J                                      */
    double node_scale;                  /* uniform node scale (model units → metres); 0 = 1 */
    /* Rigid node animation, or NULL: per frame a unit quaternion (x y z w)
     * and a translation (already in the node's parent units), F frames at
     * fps — the node's rotation and translation channels, LINEAR. */
    const float *pose_rotation;    /* F × 4                                 */
    const float *pose_translation; /* F × 3                                 */
    /* Targets given sparse: where targets (target_normals) or its entry j
     * is NULL, sparse_targets[j] (sparse_normals[j]) holds target j. */
    const fg_gltf_sparse *sparse_targets; /* J or NULL                      */
    const fg_gltf_sparse *sparse_normals; /* J or NULL                      */
    /* Written as a rig (fg_gltf_write_rigged_fd, fg_gltf_write_to with a
     * rig): a memo of the rig's part, or NULL.  See fg_gltf_rig_memo. */
    struct fg_gltf_rig_memo *rig_memo;
} fg_gltf_scene;

/* The rig's part of a rigged write (its buffer's bytes, their accessors
 * and views as JSON), kept for the next write of the same rig: lines that
 * animate one head repeat all of it, and only their clips differ.  A memo
 * is filled by the first rigged write that is given it and used by the
 * writes after it whose mesh arrays hold the same values (compared) and
 * whose targets are the same arrays (the same pointers and counts, whose
 * contents the caller keeps unchanged while the memo lives).  Any other
 * write is made in full and leaves the memo as it is.  The file is the
 * same byte for byte either way.  Safe to share between threads. */
typedef struct fg_gltf_rig_memo fg_gltf_rig_memo;
/* A new empty memo, or NULL (out of memory). */
fg_gltf_rig_memo *fg_gltf_rig_memo_new(void);
/* Free it; NULL is a no-op. */
void fg_gltf_rig_memo_free(fg_gltf_rig_memo *m);
/* How many writes took the rig's part from it (for tests). */
size_t fg_gltf_rig_memo_uses(fg_gltf_rig_memo *m);

/* Write `scene` to `path`: binary glTF (.glb) if `binary`, else .gltf with
 * the buffer embedded as a data URI.  Returns 0, or FG_EINVAL (inconsistent
 * scene, non-finite values), FG_EIO (cannot write), FG_ENOMEM, with a
 * message naming `path` in err. */
int fg_gltf_write(const fg_gltf_scene *scene, const char *path, int binary, char *err, size_t err_size);

/* The same written to the open descriptor fd (a file the caller commits,
 * such as a host's temporary output) in one write; messages name `name`. */
int fg_gltf_write_fd(const fg_gltf_scene *scene, int fd, int binary, const char *name, char *err, size_t err_size);

/* Some of a buffer's bytes, in place. */
typedef struct fg_gltf_piece {
    const void *data;
    size_t size;
} fg_gltf_piece;

/* Puts the rig's bytes (pieces[0 .. count), one after the other) where
 * they belong and sets uri (a relative URI reference, at most uri_size
 * bytes with its NUL) to where the .gltf reads them from.  0, or -1 with
 * a message in err. */
typedef int (*fg_gltf_rig_fn)(void *user, const fg_gltf_piece *pieces, size_t count, char *uri, size_t uri_size,
                              char *err, size_t err_size);

/* A rig and its clip: the .gltf written to fd reads buffer 0 — the mesh,
 * its targets and their normals, every byte of the file but the JSON and
 * the animation — from the URI `rig` gives it after being handed those
 * bytes (in place, not copied), and carries the animation (times, weights, pose) embedded as
 * buffer 1.  Lines animating the same mesh and targets give the same rig
 * bytes, so they can share one file.  Codes as fg_gltf_write; a failing
 * rig callback is FG_EIO with its message. */
int fg_gltf_write_rigged_fd(const fg_gltf_scene *scene, int fd, fg_gltf_rig_fn rig, void *user, const char *name,
                            char *err, size_t err_size);

/* Takes a written file's bytes (pieces[0 .. count), one after the
 * other, in place) and puts them where they belong.  0, or -1 with a
 * message in err. */
typedef int (*fg_gltf_sink_fn)(void *user, const fg_gltf_piece *pieces, size_t count, char *err, size_t err_size);

/* fg_gltf_write_fd, or with `rig` fg_gltf_write_rigged_fd (binary is then
 * ignored), handing the file to `sink` instead of a descriptor.  Codes as
 * fg_gltf_write; a failing sink is FG_EIO with its message. */
int fg_gltf_write_to(const fg_gltf_scene *scene, int binary, fg_gltf_rig_fn rig, void *rig_user, fg_gltf_sink_fn sink,
                     void *sink_user, const char *name, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif
#endif
