/* fg_head — the generated default head.
 *
 * A closed, deterministic triangle mesh in capture space (mm; +x the
 * subject's left, +y up, +z out of the face), so the capture -> model map
 * is the identity.  Components, each a closed surface (no boundary edges):
 *  - the skin: a grid of rays from an axis through FG_HEAD_CENTER (fg_head_shape.h)
 *    with the mouth cut open along the lips' contact line; the cut's upper
 *    and lower rims roll inward (inner lips) into a closed mouth bag, so
 *    skin + lips + mouth bag form one closed surface and an opened mouth
 *    shows the dark mouth inside;
 *  - two eyeballs (spheres with iris and pupil) that sit in the sockets and
 *    show through the eyelid opening: the lid skin lies in front of the
 *    eyeball outside the opening and behind it inside, so the visible
 *    opening is where the eyeball pierces the skin;
 *  - upper and lower teeth (closed arch-shaped bars) inside the mouth bag;
 *  - two ears (closed shells set into the side of the cranium).
 * Every array is malloc'd and owned by the fg_head_mesh. */
#ifndef FG_HEAD_H
#define FG_HEAD_H
#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

#define FG_HEAD_DETAIL_MIN 1
#define FG_HEAD_DETAIL_MAX 6
#define FG_HEAD_DETAIL_DEFAULT 3

typedef struct fg_head_mesh {
    size_t vertex_count;
    float *positions;  /* V x 3 */
    float *normals;    /* V x 3, unit */
    float *uvs;        /* V x 2: front projection, u = 0.5 + x/220, v = 0.5 + (y - 10)/300 */
    float *colors;     /* V x 3 linear RGB */
    uint8_t *parts;    /* V fg_part */
    uint8_t *lip_side; /* V: 1 upper lip side, 2 lower, 0 neither */
    float *face_xy;    /* V x 2 */
    size_t triangle_count;
    uint32_t *indices; /* T x 3, CCW seen from outside */
    /* Vertices [0, skin_vertex_count) are the skin grid (skin, lips, brows,
     * eyelids), then the inner lips and mouth bag, eyeballs, teeth, ears. */
    size_t skin_vertex_count;
    size_t skin_triangle_count; /* triangles [0, n) lie on the skin grid */
    uint32_t feature_vertex[FG_FP_COUNT];
    float feature_pos[FG_FP_COUNT][3];
    /* Eyelid slits: under each eyeball the lid skin joins the lids; these
     * skin edges (between the grid row at the eye line and the row above,
     * inside the opening) must not be crossed by a surface distance, so
     * without them the lids connect only around the eye corners. */
    size_t cut_edge_count;
    uint32_t *cut_edges; /* cut_edge_count x 2 */
    /* Mouth: the rim vertices (corner, upper rim..., corner) and (corner,
     * lower rim..., corner), each mouth_rim_count long. */
    size_t mouth_rim_count;
    uint32_t *mouth_upper_rim;
    uint32_t *mouth_lower_rim;
    /* The capture markers bound to the skin (fg_capture_layout order). */
    size_t marker_count;
    float *marker_pos;       /* K x 3, closest points on the skin surface */
    uint32_t *marker_vertex; /* K nearest skin vertex */
    int grid_lon, grid_lat;  /* skin grid resolution used */
} fg_head_mesh;

/* Build the head at `detail` (FG_HEAD_DETAIL_MIN..MAX; 3 gives about 12k
 * vertices).  Returns 0, -1 for a detail out of range, -2 if out of
 * memory.  On failure *out is left empty (safe to fg_head_free). */
int fg_head_build(int detail, fg_head_mesh *out);

void fg_head_free(fg_head_mesh *m);

/* Closest point on the skin (triangles [0, skin_triangle_count)) to p:
 * writes it to q and returns the index of the triangle, or -1. */
long fg_head_closest_skin_point(const fg_head_mesh *m, const float p[3], float q[3]);

#endif
