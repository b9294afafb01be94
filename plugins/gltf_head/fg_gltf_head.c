/* fg.head.gltf/1 — any head from glTF 2.0 plus a binding file (fg_bind.h,
 * docs/binding.md): feature points, D (eq. 1), the marker binding and the
 * cuts that let a closed mouth open. */
#define _POSIX_C_SOURCE 200809L
#include <facegraph/fg_file.h>
#include <facegraph/plugin.h>

#include "fg_bind.h"
#include "fg_bind_propose.h"
#include "fg_files.h"
#include "fg_gltf.h"

#include <errno.h>
#include <fcntl.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


static const fg_param_desc params[] = {
    FG_PARAM_PATH_REQUIRED("file",
                           "The head: a glTF 2.0 file (.gltf or .glb).  The first mesh of the scene is used, all its "
                           "triangle primitives merged, node transforms applied."),
    FG_PARAM_PATH_REQUIRED("binding",
                           "Binding file (JSON, docs/binding.md): feature points by vertex index or position, and the "
                           "inner lip contours where the mouth is not a hole."),
    FG_PARAM_STRING("mesh", "",
                    "The face mesh of a character with several: the name of its node or mesh.  Empty: the first "
                    "mesh of the scene."),
};

static const fg_port_desc outputs[] = {
    FG_OUTPUT("mesh", FG_TYPE_MESH,
              "The head with feature points, capture transform D, marker binding, face coordinates, cuts."),
    FG_OUTPUT("targets", FG_TYPE_MOTION,
              "The face mesh's own morph targets as a vertex-space basis (shapes named as in the file, "
              "no frames): what fg.blendshape.solve/1 solves onto."),
};

typedef struct buf_alloc {
    const fg_host *h;
    fg_buffer *b;
} buf_alloc;

static void *alloc_in_buffer(void *ctx, size_t bytes) {
    buf_alloc *a = ctx;
    return a->h->buffer_alloc(a->h, a->b, bytes ? bytes : 1);
}

/* A plain allocator for fg_bind_head outside a node: every block is kept
 * on a list (its first word) and freed together. */
static void *alloc_plain(void *ctx, size_t bytes) {
    void ***list = ctx;
    void **b = calloc(1, sizeof(void *) + (bytes ? bytes : 1));
    if (!b) return NULL;
    b[0] = *list;
    *list = b;
    return b + 1;
}

static void free_plain(void **list) {
    while (list) {
        void **next = list[0];
        free(list);
        list = next;
    }
}

/* The whole binding file as a NUL-terminated string (malloc'd). */
static char *read_text(const char *path, char *err, size_t n) {
    const char *why = NULL;
    FILE *f = fg_file_fopen_read(path, &why);
    if (!f) {
        snprintf(err, n, "%s: cannot open: %s", path, why);
        return NULL;
    }
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (len < cap - 1) break;
        if (cap > (64u << 20)) { /* a binding is a few KB: refuse absurd files */
            snprintf(err, n, "%s: file too large for a binding (over 64 MB)", path);
            free(buf);
            buf = NULL;
            break;
        }
        char *nb = realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            snprintf(err, n, "%s: out of memory", path);
            break;
        }
        buf = nb;
        cap *= 2;
    }
    if (buf && ferror(f)) {
        snprintf(err, n, "%s: read error", path);
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) buf[len] = 0;
    return buf;
}

/* The mesh's morph targets as a motion in vertex space with no frames. */
static int targets_output(const fg_host *h, const fg_gltf_mesh *gm, const fg_mesh *m, fg_buffer **out) {
    fg_motion *t = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    if (!t) return FG_ENOMEM;
    *out = &t->header;
    t->space = FG_SPACE_VERTICES;
    t->fps = 30;
    t->dim = 3 * gm->vertex_count;
    t->shape_count = gm->target_count;
    if (!gm->target_count) return FG_OK;
    t->shapes = h->buffer_alloc(h, &t->header, gm->target_count * t->dim * sizeof(float));
    const char **names = h->buffer_alloc(h, &t->header, gm->target_count * sizeof *names);
    if (!t->shapes || !names) return FG_ENOMEM;
    memcpy(t->shapes, gm->targets, gm->target_count * t->dim * sizeof(float));
    for (size_t j = 0; j < gm->target_count; j++) {
        char fallback[32];
        snprintf(fallback, sizeof fallback, "target%zu", j);
        names[j] = h->buffer_strdup(h, &t->header, *gm->target_names[j] ? gm->target_names[j] : fallback);
        if (!names[j]) return FG_ENOMEM;
    }
    t->shape_names = names;
    h->log(h, FG_LOG_INFO, "%s: %zu morph targets", m->name, gm->target_count);
    return FG_OK;
}

/* Read both files before anything runs, so that a bad head is invalid
 * input (exit 2) naming the param, not a failure half-way through a run. */
static int validate(const fg_params *prm, const fg_host *h) {
    char err[600];
    fg_gltf_mesh gm;
    if (fg_gltf_read_named(fg_param(prm, "file")->s, fg_param(prm, "mesh")->s, &gm, err, sizeof err) != 0) {
        h->error(h, "params.file", "%s", err);
        return FG_EINVAL;
    }
    fg_gltf_mesh_free(&gm);
    char *text = read_text(fg_param(prm, "binding")->s, err, sizeof err);
    if (!text) {
        h->error(h, "params.binding", "%s", err);
        return FG_EINVAL;
    }
    free(text);
    return FG_OK;
}

static int process(void *instance, const fg_params *prm, const fg_buffer *const *inputs, fg_buffer **outs,
                   const fg_host *h) {
    (void)instance;
    (void)inputs;
    const char *file = fg_param(prm, "file")->s, *bpath = fg_param(prm, "binding")->s;
    char err[600];
    fg_gltf_mesh gm;
    int rc = fg_gltf_read_named(file, fg_param(prm, "mesh")->s, &gm, err, sizeof err);
    if (rc) {
        h->error(h, "params.file", "%s", err);
        return rc;
    }
    /* Its external buffers and images are inputs too, though no param
     * names them.  (Out of memory there, the host just keeps nothing of
     * this run: no reason to fail.) */
    for (size_t i = 0; i < gm.file_count && FG_HOST_HAS(h, depends_on_file); i++) h->depends_on_file(h, gm.files[i]);
    char *text = read_text(bpath, err, sizeof err);
    if (!text) {
        fg_gltf_mesh_free(&gm);
        h->error(h, "params.binding", "%s", err);
        return FG_EIO;
    }
    fg_mesh *m = (fg_mesh *)h->buffer_new(h, FG_TYPE_MESH);
    if (!m) {
        rc = FG_ENOMEM;
        goto done;
    }
    outs[0] = &m->header;
    fg_bind_input in = {gm.vertex_count,   gm.positions, gm.normals, gm.uvs,
                        gm.triangle_count, gm.indices,   gm.name,    gm.colors};
    buf_alloc ba = {h, &m->header};
    rc = fg_bind_head(&in, bpath, text, m, alloc_in_buffer, &ba, err, sizeof err);
    if (rc) h->error(h, "params.binding", "%s", err);
    else if ((rc = targets_output(h, &gm, m, &outs[1])) != FG_OK) goto done;
    else
        h->log(h, FG_LOG_INFO, "%s: %zu vertices, %zu triangles, scale %.4g model units/mm, %zu cut edges", m->name,
               m->vertex_count, m->triangle_count, (double)m->mesh_scale, m->cut_edge_count);
done:
    free(text);
    fg_gltf_mesh_free(&gm);
    return rc;
}

static const fg_node_desc node =
    FG_NODE("fg.head.gltf", 1, 0, "glTF head", "face",
            "Reads a head mesh from glTF 2.0 and binds the capture markers to it through a binding file.",
            FG_NODE_PARAMS(params), FG_NODE_OUTPUTS(outputs), .validate = validate, .process = process);

/* ====================================================================== */
/* facegraph bind propose MESH [--mesh NAME] --out BINDING.json            */

static const char bind_usage[] =
    "usage: facegraph bind propose MESH.glb|MESH.gltf [--mesh NAME] --out BINDING.json\n"
    "  Proposes a binding file for a new head: the default head's face is fitted to the mesh\n"
    "  (glTF axes: +y up, the face looking toward +z) and its 11 feature points name the\n"
    "  nearest vertices.  Check them (the table printed gives each one's position), edit the\n"
    "  file where a point is off, then use it as fg.head.gltf/1's 'binding' (docs/binding.md).\n";

/* The binding text for a proposal. */
static void binding_json(FILE *f, const char *mesh_file, const fg_bind_proposal *p) {
    const char *base = strrchr(mesh_file, '/');
    base = base ? base + 1 : mesh_file;
    fprintf(f, "{\n  \"fg_binding\": 1,\n  \"mesh\": \"");
    for (const char *c = base; *c; c++)
        if (*c == '"' || *c == '\\') fprintf(f, "\\%c", *c);
        else if ((unsigned char)*c >= 0x20) fputc(*c, f);
    fprintf(f, "\",\n  \"features\": {\n");
    for (int i = 0; i < FG_FP_COUNT; i++)
        fprintf(f, "    \"%s\": %u%s\n", fg_feature_names[i], p->vertex[i], i + 1 < FG_FP_COUNT ? "," : "");
    fprintf(f, "  }\n}\n");
}

/* Write `out` through a new temporary file beside it, renamed into place. */
static int write_binding(const char *out, const char *mesh_file, const fg_bind_proposal *p) {
    char err[1200];
    fg_files_out o;
    if (fg_files_begin(&o, out, 0644, err, sizeof err)) {
        fprintf(stderr, "facegraph bind: %s\n", err);
        return 1;
    }
    binding_json(o.f, mesh_file, p);
    if (fg_files_commit(&o, 0, err, sizeof err)) {
        fprintf(stderr, "facegraph bind: %s\n", err);
        return 1;
    }
    return 0;
}

/* The proposal must also bind: the same checks fg.head.gltf/1 makes. */
static int check_binding(const fg_gltf_mesh *gm, const char *out, const fg_bind_proposal *p) {
    char *text = NULL, err[600];
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) return -1;
    binding_json(mem, out, p);
    fclose(mem);
    fg_mesh m;
    memset(&m, 0, sizeof m);
    fg_bind_input in = {gm->vertex_count,   gm->positions, gm->normals, gm->uvs,
                        gm->triangle_count, gm->indices,   gm->name,    gm->colors};
    void **blocks = NULL;
    int rc = fg_bind_head(&in, out, text, &m, alloc_plain, &blocks, err, sizeof err);
    if (rc) fprintf(stderr, "facegraph bind: warning: the proposal does not bind as it is: %s\n", err);
    free_plain(blocks);
    free(text);
    return rc;
}

static int bind_main(int argc, char **argv, const fg_host *h) {
    (void)h;
    const char *mesh_file = NULL, *out = NULL, *mesh_name = "";
    if (argc < 2 || strcmp(argv[1], "propose") != 0) {
        fputs(bind_usage, argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) ? stdout : stderr);
        return argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) ? 0 : 2;
    }
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(bind_usage, stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "--mesh") && i + 1 < argc) mesh_name = argv[++i];
        else if (argv[i][0] != '-' && !mesh_file) mesh_file = argv[i];
        else {
            fprintf(stderr, "facegraph bind propose: unexpected argument \"%s\"\n%s", argv[i], bind_usage);
            return 2;
        }
    }
    if (!mesh_file || !out) {
        fprintf(stderr, "facegraph bind propose: %s\n%s", !mesh_file ? "no mesh file given" : "no --out given",
                bind_usage);
        return 2;
    }
    char err[600];
    fg_gltf_mesh gm;
    int rc = fg_gltf_read_named(mesh_file, mesh_name, &gm, err, sizeof err);
    if (rc) {
        fprintf(stderr, "facegraph bind propose: %s\n", err);
        return rc == FG_EIO || rc == FG_EINVAL ? 2 : 1;
    }
    fg_bind_proposal p;
    if (fg_bind_propose(gm.positions, gm.vertex_count, gm.indices, gm.triangle_count, &p, err, sizeof err) != 0) {
        fprintf(stderr, "facegraph bind propose: %s: %s\n", mesh_file, err);
        fg_gltf_mesh_free(&gm);
        return 1;
    }
    printf("%s: %zu vertices; the default face fitted at %.4g model units/mm (rms %.3g) in %d steps\n", mesh_file,
           gm.vertex_count, p.scale, p.rms, p.iterations);
    printf("%-20s %8s  %-36s %s\n", "feature", "vertex", "position", "off the fitted point");
    for (int i = 0; i < FG_FP_COUNT; i++) {
        const float *x = gm.positions + 3 * (size_t)p.vertex[i];
        printf("%-20s %8u  %10.4g %10.4g %10.4g       %.3g\n", fg_feature_names[i], p.vertex[i], (double)x[0],
               (double)x[1], (double)x[2], (double)p.distance[i]);
    }
    check_binding(&gm, out, &p);
    rc = write_binding(out, mesh_file, &p);
    if (rc == 0) printf("wrote %s: check the points above, edit any that is off\n", out);
    fg_gltf_mesh_free(&gm);
    return rc;
}

static const fg_command_desc bind_command = {
    sizeof(fg_command_desc),
    "bind",
    "bind propose MESH --out FILE: a binding file for a new head, to edit",
    bind_main,
};
static const fg_command_desc *const commands[] = {&bind_command};

static const fg_node_desc *const nodes[] = {&node};
FG_PLUGIN("fg.gltf_head", "0.1.0", "Heads from glTF 2.0 files with a marker binding", nodes, 1, commands, 1);
