/* The generated default head as an fg_mesh, filled as fg.head.default/1
 * fills it: for the deform tests and the deform benchmark. */
#ifndef FG_DEFORM_DEFAULT_HEAD_MESH_H
#define FG_DEFORM_DEFAULT_HEAD_MESH_H
#include <facegraph/plugin.h>

#include "fg_capture_layout.h"
#include "fg_head.h"

#include <stdlib.h>
#include <string.h>

/* Capture space = model space.  The arrays stay owned by *hm (and by the
 * two malloc'd arrays freed in default_head_free). */
static inline int default_head(fg_head_mesh *hm, fg_mesh *m) {
    if (fg_head_build(FG_HEAD_DETAIL_DEFAULT, hm)) return -1;
    memset(m, 0, sizeof *m);
    m->name = "default head";
    m->vertex_count = hm->vertex_count;
    m->positions = hm->positions;
    m->normals = hm->normals;
    m->uvs = hm->uvs;
    m->colors = hm->colors;
    m->parts = hm->parts;
    m->triangle_count = hm->triangle_count;
    m->indices = hm->indices;
    m->face_xy = hm->face_xy;
    m->lip_side = hm->lip_side;
    m->cut_edge_count = hm->cut_edge_count;
    m->cut_edges = hm->cut_edges;
    memcpy(m->feature_vertex, hm->feature_vertex, sizeof m->feature_vertex);
    memcpy(m->feature_pos, hm->feature_pos, sizeof m->feature_pos);
    m->capture_scale = 1.0f;
    m->capture_rotation[0] = m->capture_rotation[4] = m->capture_rotation[8] = 1.0f;
    m->mesh_scale = 1.0f;
    m->marker_count = hm->marker_count;
    m->marker_pos = hm->marker_pos;
    m->marker_vertex = hm->marker_vertex;
    uint8_t *lost = malloc(hm->marker_count), *groups = malloc(hm->marker_count);
    if (!lost || !groups) {
        free(lost);
        free(groups);
        fg_head_free(hm);
        return -1;
    }
    const fg_capture_marker *site = fg_capture_layout();
    for (size_t k = 0; k < hm->marker_count; k++) {
        lost[k] = (uint8_t)site[k].lost;
        groups[k] = (uint8_t)site[k].group;
    }
    m->marker_lost = lost;
    m->marker_groups = groups;
    return 0;
}

static inline void default_head_free(fg_head_mesh *hm, fg_mesh *m) {
    free((void *)m->marker_lost);
    free((void *)m->marker_groups);
    fg_head_free(hm);
    memset(m, 0, sizeof *m);
}

#endif
