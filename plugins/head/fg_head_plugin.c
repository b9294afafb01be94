/* fg.head.default/1 — the generated default head (lib/face/fg_head)
 * as an fg.mesh, and the 103-site capture layout as an fg.markers. */
#include <facegraph/plugin.h>

#include "fg_arkit_shapes.h"
#include "fg_capture_layout.h"
#include "fg_head.h"

#include <string.h>

static const fg_param_desc params[] = {
    FG_PARAM_INT("detail", "3", FG_HEAD_DETAIL_MIN, FG_HEAD_DETAIL_MAX, NULL,
                 "Skin grid resolution: level d has 32(d+1) x 22(d+1) cells; 3 gives about 13,000 vertices."),
};

static const fg_port_desc outputs[] = {
    FG_OUTPUT("mesh", FG_TYPE_MESH,
              "The head in capture space (mm): skin with an open mouth, inner lips and mouth bag, eyeballs, teeth; "
              "feature points and the 103 markers bound to the skin."),
    FG_OUTPUT("markers", FG_TYPE_MARKERS, "The capture marker layout (103 sites, 11 lost)."),
    FG_OUTPUT("arkit", FG_TYPE_MOTION,
              "The ARKit 52 blendshapes of this head as marker-space shapes (one frame, weights 0); through "
              "fg.face.deformer/1 they become its vertex-space morph targets."),
};

/* The 52 ARKit shapes over the capture markers, one frame of zeros. */
static int arkit_motion(const fg_host *h, fg_motion **out) {
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!mo) return FG_ENOMEM;
    *out = mo;
    const fg_capture_marker *site = fg_capture_layout();
    size_t K = FG_CAPTURE_MARKER_COUNT;
    float pos[FG_CAPTURE_MARKER_COUNT * 3];
    uint8_t groups[FG_CAPTURE_MARKER_COUNT], lost[FG_CAPTURE_MARKER_COUNT];
    for (size_t k = 0; k < K; k++) {
        memcpy(pos + 3 * k, site[k].pos, sizeof site[k].pos);
        groups[k] = (uint8_t)site[k].group;
        lost[k] = (uint8_t)site[k].lost;
    }
    mo->space = FG_SPACE_MARKERS;
    mo->fps = 100;
    mo->frames = 1;
    mo->shape_count = FG_ARKIT_COUNT;
    mo->dim = 3 * K;
    mo->shapes = h->buffer_alloc(h, &mo->header, FG_ARKIT_COUNT * 3 * K * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, FG_ARKIT_COUNT * sizeof(float));
    const char **names = h->buffer_alloc(h, &mo->header, FG_ARKIT_COUNT * sizeof *names);
    if (!mo->shapes || !mo->weights || !names) return FG_ENOMEM;
    for (int j = 0; j < FG_ARKIT_COUNT; j++)
        if (!(names[j] = h->buffer_strdup(h, &mo->header, fg_arkit_names[j]))) return FG_ENOMEM;
    mo->shape_names = names;
    fg_arkit_marker_shapes(pos, groups, lost, K, mo->shapes);
    return FG_OK;
}

/* Copy n elements of `size` bytes into the buffer. */
static void *dup_into(const fg_host *h, fg_buffer *b, const void *src, size_t bytes) {
    void *p = h->buffer_alloc(h, b, bytes ? bytes : 1);
    if (p && bytes) memcpy(p, src, bytes);
    return p;
}

static int fill_mesh(const fg_head_mesh *hm, fg_mesh *m, const fg_host *h) {
    fg_buffer *b = &m->header;
    size_t V = hm->vertex_count, T = hm->triangle_count, K = hm->marker_count;
    m->vertex_count = V;
    m->positions = dup_into(h, b, hm->positions, V * 3 * sizeof(float));
    m->normals = dup_into(h, b, hm->normals, V * 3 * sizeof(float));
    m->uvs = dup_into(h, b, hm->uvs, V * 2 * sizeof(float));
    m->colors = dup_into(h, b, hm->colors, V * 3 * sizeof(float));
    m->parts = dup_into(h, b, hm->parts, V);
    m->triangle_count = T;
    m->indices = dup_into(h, b, hm->indices, T * 3 * sizeof(uint32_t));
    m->face_xy = dup_into(h, b, hm->face_xy, V * 2 * sizeof(float));
    m->lip_side = dup_into(h, b, hm->lip_side, V);
    m->cut_edge_count = hm->cut_edge_count;
    m->cut_edges = dup_into(h, b, hm->cut_edges, hm->cut_edge_count * 2 * sizeof(uint32_t));
    memcpy(m->feature_vertex, hm->feature_vertex, sizeof m->feature_vertex);
    memcpy(m->feature_pos, hm->feature_pos, sizeof m->feature_pos);
    /* Capture space is this head's model space. */
    m->capture_scale = 1.0f;
    memset(m->capture_rotation, 0, sizeof m->capture_rotation);
    m->capture_rotation[0] = m->capture_rotation[4] = m->capture_rotation[8] = 1.0f;
    memset(m->capture_translation, 0, sizeof m->capture_translation);
    m->mesh_scale = 1.0f;
    m->marker_count = K;
    m->marker_pos = dup_into(h, b, hm->marker_pos, K * 3 * sizeof(float));
    m->marker_vertex = dup_into(h, b, hm->marker_vertex, K * sizeof(uint32_t));
    m->marker_lost = h->buffer_alloc(h, b, K);
    m->marker_groups = h->buffer_alloc(h, b, K);
    const char **names = h->buffer_alloc(h, b, K * sizeof(char *));
    m->name = h->buffer_strdup(h, b, "default head");
    if (!m->positions || !m->normals || !m->uvs || !m->colors || !m->parts || !m->indices || !m->face_xy ||
        !m->lip_side || !m->cut_edges || !m->marker_pos || !m->marker_vertex || !m->marker_lost || !m->marker_groups ||
        !names || !m->name)
        return FG_ENOMEM;
    const fg_capture_marker *site = fg_capture_layout();
    for (size_t k = 0; k < K; k++) {
        m->marker_lost[k] = (uint8_t)site[k].lost;
        m->marker_groups[k] = (uint8_t)site[k].group;
        if (!(names[k] = h->buffer_strdup(h, b, site[k].name))) return FG_ENOMEM;
    }
    m->marker_names = names;
    return FG_OK;
}

static int head_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out, const fg_host *h) {
    (void)inst;
    (void)in;
    const fg_param_value *dv = fg_param(p, "detail");
    int detail = dv ? (int)dv->i : FG_HEAD_DETAIL_DEFAULT;
    fg_head_mesh hm;
    int rc = fg_head_build(detail, &hm);
    if (rc == -1) {
        h->error(h, "params.detail", "detail %d is out of range %d..%d", detail, FG_HEAD_DETAIL_MIN,
                 FG_HEAD_DETAIL_MAX);
        return FG_EINVAL;
    }
    if (rc != 0) {
        h->error(h, NULL, "out of memory building the default head (detail %d)", detail);
        return FG_ENOMEM;
    }
    fg_mesh *m = (fg_mesh *)h->buffer_new(h, FG_TYPE_MESH);
    fg_markers *mk = (fg_markers *)h->buffer_new(h, FG_TYPE_MARKERS);
    fg_motion *ak = NULL;
    rc = (m && mk) ? fill_mesh(&hm, m, h) : FG_ENOMEM;
    if (rc == FG_OK) rc = fg_capture_fill_markers(mk, h);
    if (rc == FG_OK) rc = arkit_motion(h, &ak);
    fg_head_free(&hm);
    if (rc != FG_OK) {
        h->error(h, NULL, "out of memory filling the default head's buffers");
        return rc;
    }
    out[0] = &m->header;
    out[1] = &mk->header;
    out[2] = &ak->header;
    return FG_OK;
}

static int head_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    (void)h;
    *inst = NULL;
    return FG_OK;
}

static void head_destroy(void *inst, const fg_host *h) {
    (void)inst;
    (void)h;
}

static const fg_node_desc head_node =
    FG_NODE("fg.head.default", 1, 0, "Default head", "face",
            "The built-in head, generated (no mesh file): skin, lips with a real mouth opening, mouth bag, teeth, "
            "eyeballs and eyelids, in capture space (millimetres), with its feature points, face coordinates and the "
            "103 capture markers bound to the skin.",
            FG_NODE_PARAMS(params), FG_NODE_OUTPUTS(outputs), .create = head_create, .process = head_process,
            .destroy = head_destroy);

static const fg_node_desc *const nodes[] = {&head_node};

FG_PLUGIN("fg.head", "0.1.0", "The generated default head and the 103-site capture marker layout", nodes, 1, NULL, 0);
