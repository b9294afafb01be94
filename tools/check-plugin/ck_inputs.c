#define _GNU_SOURCE
#include "ck_inputs.h"

#include "ck_host.h"
#include "ck_report.h"

#include "fg_buffer.h"
#include "fg_registry.h"

#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

/* ---- pages of their own for each input ---- */

/* One input's pages: far more than the largest generated input needs. */
#define CK_REGION_BYTES ((size_t)1 << 20)
/* Regions kept; the oldest retired one is unmapped to make room. */
#define CK_REGIONS 256

enum { R_UNUSED, R_FILLING, R_SEALED, R_RETIRED };

typedef struct region {
    unsigned char *base;
    size_t used;
    int state;
    char port[64]; /* the input port it was made for */
} region;

static region regions[CK_REGIONS];
static size_t next_region;
static region *filling; /* where in_new/in_alloc put memory now */

static region *region_at(const void *p) {
    const unsigned char *q = p;
    for (size_t i = 0; i < CK_REGIONS; i++)
        if (regions[i].base && q >= regions[i].base && q < regions[i].base + CK_REGION_BYTES) return &regions[i];
    return NULL;
}

static region *take_region(const char *port) {
    region *r = &regions[next_region++ % CK_REGIONS];
    if (r->base) munmap(r->base, CK_REGION_BYTES);
    memset(r, 0, sizeof *r);
    void *m = mmap(NULL, CK_REGION_BYTES, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (m == MAP_FAILED) return NULL;
    r->base = m;
    r->state = R_FILLING;
    snprintf(r->port, sizeof r->port, "%s", port);
    return r;
}

/* Zeroed memory in the region being filled (fresh pages are zero). */
static void *in_alloc(fg_buffer *b, size_t bytes) {
    (void)b;
    const size_t align = 16, at = (filling ? filling->used + align - 1 : 0) / align * align;
    if (!filling || bytes > CK_REGION_BYTES - at) return NULL;
    filling->used = at + (bytes ? bytes : 1);
    return filling->base + at;
}

static fg_buffer *in_new(int type) {
    size_t size = fg_buffer_struct_size(type);
    fg_buffer *b = size ? in_alloc(NULL, size) : NULL;
    if (!b) return NULL;
    b->struct_size = (uint32_t)size;
    b->type = (uint32_t)type;
    b->version = 1;
    return b;
}

static char *in_strdup(fg_buffer *b, const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = in_alloc(b, n);
    if (d) memcpy(d, s, n);
    return d;
}

static void set_state(fg_buffer **in, size_t n, int state, int prot) {
    for (size_t i = 0; in && i < n; i++) {
        region *r = in[i] ? region_at(in[i]) : NULL;
        if (!r) continue;
        mprotect(r->base, CK_REGION_BYTES, prot);
        r->state = state;
    }
}

void ck_inputs_seal(fg_buffer **in, size_t n) { set_state(in, n, R_SEALED, PROT_READ); }
void ck_inputs_retire(fg_buffer **in, size_t n) { set_state(in, n, R_RETIRED, PROT_NONE); }

void ck_free_inputs(fg_buffer **in, size_t n) {
    ck_inputs_retire(in, n);
    for (size_t i = 0; in && i < n; i++) {
        region *r = in[i] ? region_at(in[i]) : NULL;
        if (r) madvise(r->base, CK_REGION_BYTES, MADV_DONTNEED); /* no access either way */
    }
    free(in);
}

const char *ck_input_holding(const void *p) {
    const region *r = p ? region_at(p) : NULL;
    return r ? r->port : NULL;
}

/* ---- the input guard: a fault on an input's pages is a finding ---- */

static int guard_fd = -1;
static struct sigaction old_segv, old_bus;

static void append(char *buf, size_t size, const char *s) {
    size_t used = strlen(buf), n = strlen(s);
    if (n > size - 1 - used) n = size - 1 - used;
    memcpy(buf + used, s, n);
    buf[used + n] = 0;
}

/* Only async-signal-safe calls here. */
static void on_fault(int sig, siginfo_t *si, void *uc) {
    (void)uc;
    const region *r = region_at(si->si_addr);
    if (r && (r->state == R_SEALED || r->state == R_RETIRED)) {
        char msg[512] = "";
        if (ck_running_call == CK_CHECKER_RUNNING) {
            /* Only reading an output leads the checker into an input. */
            append(msg, sizeof msg, "an output of process() points into the memory of input ");
            append(msg, sizeof msg, r->port);
            append(msg, sizeof msg, " (found reading the output after the call: an output must own its memory)");
        } else if (r->state == R_SEALED) {
            append(msg, sizeof msg, (const char *)ck_running_call);
            append(msg, sizeof msg, " wrote into its input ");
            append(msg, sizeof msg, r->port);
            append(msg, sizeof msg, " (inputs are read-only: copy what you change into an output)");
        } else {
            append(msg, sizeof msg, (const char *)ck_running_call);
            append(msg, sizeof msg, " used the memory of input ");
            append(msg, sizeof msg, r->port);
            append(msg, sizeof msg,
                   " after the process() call that received it had returned (an input pointer "
                   "kept across calls: inputs live only during that call)");
        }
        ck_fatal_finding(guard_fd, msg);
        _exit(3);
    }
    /* Not ours: the previous handler (or the default) sees the re-run fault. */
    sigaction(sig, sig == SIGSEGV ? &old_segv : &old_bus, NULL);
}

void ck_install_input_guard(int fd) {
    guard_fd = fd;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_fault;
    sa.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGSEGV, &sa, &old_segv);
    sigaction(SIGBUS, &sa, &old_bus);
}

/* ---- the generated buffers ---- */

#define GEN_K 103 /* capture markers, as the real layout */
#define GEN_NX 14 /* mesh grid */
#define GEN_NY 16
#define GEN_FPS 100.0
#define GEN_FRAMES 100 /* 1 s */

static float *falloc(fg_buffer *b, size_t n) { return in_alloc(b, n * sizeof(float)); }

static const char **names_alloc(fg_buffer *b, size_t n, const char *prefix) {
    const char **names = in_alloc(b, (n ? n : 1) * sizeof *names);
    for (size_t i = 0; names && i < n; i++) {
        char s[32];
        snprintf(s, sizeof s, "%s%zu", prefix, i);
        names[i] = in_strdup(b, s);
    }
    return names;
}

/* A small closed half-ellipsoid "face" (mm), facing +z, in capture space. */
static fg_buffer *gen_mesh(int empty) {
    fg_mesh *m = (fg_mesh *)in_new(FG_TYPE_MESH);
    if (!m || empty) return (fg_buffer *)m;
    fg_buffer *b = &m->header;
    const size_t V = GEN_NX * GEN_NY, T = 2 * (GEN_NX - 1) * (GEN_NY - 1);
    const double A = 70, B = 95, C = 60, pi = 3.14159265358979323846;
    m->vertex_count = V;
    m->triangle_count = T;
    m->positions = falloc(b, V * 3);
    m->normals = falloc(b, V * 3);
    m->uvs = falloc(b, V * 2);
    m->colors = falloc(b, V * 3);
    m->face_xy = falloc(b, V * 2);
    m->parts = in_alloc(b, V);
    m->indices = in_alloc(b, T * 3 * sizeof(uint32_t));
    m->lip_side = in_alloc(b, V);
    for (size_t j = 0; j < GEN_NY; j++)
        for (size_t i = 0; i < GEN_NX; i++) {
            size_t v = j * GEN_NX + i;
            double u = (double)i / (GEN_NX - 1), w = (double)j / (GEN_NY - 1);
            double th = (u - 0.5) * pi * 0.9, ph = (w - 0.5) * pi * 0.8;
            double x = A * cos(ph) * sin(th), y = B * sin(ph), z = C * cos(ph) * cos(th);
            double nx = x / (A * A), ny = y / (B * B), nz = z / (C * C), nl = sqrt(nx * nx + ny * ny + nz * nz);
            float *p = &m->positions[3 * v], *n = &m->normals[3 * v];
            p[0] = (float)x;
            p[1] = (float)y;
            p[2] = (float)z;
            n[0] = (float)(nx / nl);
            n[1] = (float)(ny / nl);
            n[2] = (float)(nz / nl);
            m->uvs[2 * v] = m->face_xy[2 * v] = (float)u;
            m->uvs[2 * v + 1] = m->face_xy[2 * v + 1] = (float)w;
            m->colors[3 * v] = 0.8f;
            m->colors[3 * v + 1] = 0.6f;
            m->colors[3 * v + 2] = 0.5f;
            int lip = fabs(u - 0.5) < 0.15 && fabs(w - 0.3) < 0.06;
            m->parts[v] = lip ? FG_PART_LIP : FG_PART_SKIN;
            m->lip_side[v] = lip ? (w >= 0.3 ? 1 : 2) : 0;
        }
    size_t t = 0;
    for (size_t j = 0; j + 1 < GEN_NY; j++)
        for (size_t i = 0; i + 1 < GEN_NX; i++) {
            uint32_t a = (uint32_t)(j * GEN_NX + i), b1 = a + 1, c = a + GEN_NX, d = c + 1;
            uint32_t *q = &m->indices[6 * t++];
            q[0] = a;
            q[1] = b1;
            q[2] = d;
            q[3] = a;
            q[4] = d;
            q[5] = c; /* CCW from +z */
        }
    static const float fxy[FG_FP_COUNT][2] = {{0.25f, 0.62f}, {0.40f, 0.62f}, {0.60f, 0.62f}, {0.75f, 0.62f},
                                              {0.50f, 0.45f}, {0.38f, 0.30f}, {0.62f, 0.30f}, {0.50f, 0.32f},
                                              {0.50f, 0.28f}, {0.50f, 0.05f}, {0.50f, 0.95f}};
    for (int f = 0; f < FG_FP_COUNT; f++) {
        size_t i = (size_t)lrintf(fxy[f][0] * (GEN_NX - 1)), j = (size_t)lrintf(fxy[f][1] * (GEN_NY - 1));
        uint32_t v = (uint32_t)(j * GEN_NX + i);
        m->feature_vertex[f] = v;
        memcpy(m->feature_pos[f], &m->positions[3 * v], 3 * sizeof(float));
    }
    m->capture_scale = m->mesh_scale = 1.0f;
    m->capture_rotation[0] = m->capture_rotation[4] = m->capture_rotation[8] = 1.0f;
    m->marker_count = GEN_K;
    m->marker_pos = falloc(b, GEN_K * 3);
    m->marker_vertex = in_alloc(b, GEN_K * sizeof(uint32_t));
    m->marker_lost = in_alloc(b, GEN_K);
    m->marker_groups = in_alloc(b, GEN_K);
    m->marker_names = names_alloc(b, GEN_K, "m");
    for (size_t k = 0; k < GEN_K; k++) {
        uint32_t v = (uint32_t)(k * (V - 1) / (GEN_K - 1));
        m->marker_vertex[k] = v;
        memcpy(&m->marker_pos[3 * k], &m->positions[3 * v], 3 * sizeof(float));
        m->marker_lost[k] = k % 9 == 8; /* 11 lost, like the real layout */
        m->marker_groups[k] = (uint8_t)(k % FG_MG_COUNT_);
    }
    m->name = in_strdup(b, "check-plugin generated head");
    return b;
}

static fg_buffer *gen_phonemes(int empty) {
    static const struct {
        const char *sym;
        double end;
        int cls, word;
    } ph[] = {{"", 0.10, FG_PH_PAUSE, -1},     {"h", 0.18, FG_PH_H, 0},          {"ɛ", 0.30, FG_PH_VOWEL, 0},
              {"l", 0.40, FG_PH_CONSONANT, 0}, {"oʊ", 0.62, FG_PH_DIPHTHONG, 0}, {"ð", 0.70, FG_PH_CONSONANT, 1},
              {"ɛ", 0.80, FG_PH_VOWEL, 1},     {"ɹ", 0.90, FG_PH_CONSONANT, 1},  {"", 1.00, FG_PH_PAUSE, -1}};
    fg_phonemes *p = (fg_phonemes *)in_new(FG_TYPE_PHONEMES);
    if (!p || empty) return (fg_buffer *)p;
    size_t n = sizeof ph / sizeof ph[0];
    p->duration = 1.0;
    p->count = n;
    p->items = in_alloc(&p->header, n * sizeof *p->items);
    for (size_t i = 0; p->items && i < n; i++) {
        p->items[i].symbol = in_strdup(&p->header, ph[i].sym);
        p->items[i].start = i ? ph[i - 1].end : 0.0;
        p->items[i].end = ph[i].end;
        p->items[i].cls = ph[i].cls;
        p->items[i].word = ph[i].word;
    }
    p->text = in_strdup(&p->header, "hello there");
    p->language = in_strdup(&p->header, "en-us");
    return &p->header;
}

static fg_buffer *gen_motion(int space, int empty) {
    fg_motion *m = (fg_motion *)in_new(FG_TYPE_MOTION);
    if (!m) return NULL;
    size_t elems = space == FG_SPACE_MARKERS ? GEN_K : GEN_NX * GEN_NY, J = 4;
    m->space = space;
    m->fps = GEN_FPS;
    if (empty) return &m->header;
    m->frames = GEN_FRAMES;
    m->shape_count = J;
    m->dim = 3 * elems;
    m->shapes = falloc(&m->header, J * m->dim);
    m->weights = falloc(&m->header, GEN_FRAMES * J);
    m->shape_names = names_alloc(&m->header, J, "s");
    if (!m->shapes || !m->weights) return &m->header;
    for (size_t j = 0; j < J; j++)
        for (size_t e = 0; e < elems; e++) {
            if (space == FG_SPACE_MARKERS && e % 9 == 8) continue; /* lost markers: zero rows */
            for (size_t c = 0; c < 3; c++)
                m->shapes[j * m->dim + 3 * e + c] =
                    (float)(0.5 * sin(0.37 * (double)(e + 1) * (double)(j + 1) + (double)c));
        }
    for (size_t f = 0; f < GEN_FRAMES; f++)
        for (size_t j = 0; j < J; j++)
            m->weights[f * J + j] = j == J - 1 ? 1.0f : (float)(0.5 + 0.5 * sin(0.1 * (double)f * (double)(j + 1)));
    return &m->header;
}

static fg_buffer *gen_input(int type, int variant) {
    int empty = variant == GEN_EMPTY;
    switch (type) {
    case FG_TYPE_TEXT: {
        fg_text *t = (fg_text *)in_new(type);
        if (t) t->text = in_strdup(&t->header, empty ? "" : "Hello there.");
        return (fg_buffer *)t;
    }
    case FG_TYPE_PHONEMES: return gen_phonemes(empty);
    case FG_TYPE_AUDIO: {
        fg_audio *a = (fg_audio *)in_new(type);
        if (!a) return NULL;
        a->sample_rate = 22050;
        if (empty) return &a->header;
        a->count = 22050;
        a->samples = falloc(&a->header, a->count);
        for (size_t i = 0; a->samples && i < a->count; i++)
            a->samples[i] = (float)(0.25 * sin(2 * 3.14159265358979 * 220.0 * (double)i / 22050.0));
        return &a->header;
    }
    case FG_TYPE_ANY: /* a probe-like node gets a track */
    case FG_TYPE_TRACK: {
        fg_track *t = (fg_track *)in_new(FG_TYPE_TRACK);
        if (!t) return NULL;
        t->fps = GEN_FPS;
        t->channels = 6;
        t->names = names_alloc(&t->header, 6, "c");
        if (empty) return &t->header;
        t->frames = GEN_FRAMES;
        t->data = falloc(&t->header, GEN_FRAMES * 6);
        for (size_t i = 0; t->data && i < GEN_FRAMES * 6; i++) t->data[i] = (float)(0.5 + 0.5 * sin(0.05 * (double)i));
        return &t->header;
    }
    case FG_TYPE_FIELD: {
        fg_field *f = (fg_field *)in_new(type);
        if (!f) return NULL;
        f->domain = variant == GEN_B ? FG_FIELD_MARKERS : FG_FIELD_VERTICES;
        f->channels = 2;
        f->names = names_alloc(&f->header, 2, "r");
        if (empty) return &f->header;
        f->count = f->domain == FG_FIELD_MARKERS ? GEN_K : GEN_NX * GEN_NY;
        f->data = falloc(&f->header, f->count * 2);
        for (size_t e = 0; f->data && e < f->count; e++) {
            /* Two regions split at x = 0.5 with a 0.2 joint; they sum to 1. */
            double x = f->domain == FG_FIELD_MARKERS ? (double)e / (GEN_K - 1) : (double)(e % GEN_NX) / (GEN_NX - 1);
            double w = x < 0.4 ? 1.0 : x > 0.6 ? 0.0 : (0.6 - x) / 0.2;
            f->data[2 * e] = (float)w;
            f->data[2 * e + 1] = (float)(1.0 - w);
        }
        return &f->header;
    }
    case FG_TYPE_MARKERS: {
        fg_markers *mk = (fg_markers *)in_new(type);
        if (!mk || empty) return (fg_buffer *)mk;
        fg_mesh *mesh = (fg_mesh *)gen_mesh(0);
        if (!mesh) return &mk->header;
        mk->count = GEN_K;
        mk->positions = falloc(&mk->header, GEN_K * 3);
        mk->names = names_alloc(&mk->header, GEN_K, "m");
        mk->groups = in_alloc(&mk->header, GEN_K);
        mk->lost = in_alloc(&mk->header, GEN_K);
        if (mk->positions && mk->groups && mk->lost && mesh->marker_pos) {
            memcpy(mk->positions, mesh->marker_pos, GEN_K * 3 * sizeof(float));
            memcpy(mk->groups, mesh->marker_groups, GEN_K);
            memcpy(mk->lost, mesh->marker_lost, GEN_K);
        }
        return &mk->header;
    }
    case FG_TYPE_MESH: return gen_mesh(empty);
    case FG_TYPE_LAYOUT: {
        fg_layout *l = (fg_layout *)in_new(type);
        if (!l || empty) return (fg_buffer *)l;
        l->node_count = 3;
        l->nodes = in_alloc(&l->header, 3 * sizeof *l->nodes);
        l->region_count = 2;
        const char **names = in_alloc(&l->header, 2 * sizeof *names);
        if (!l->nodes || !names) return &l->header;
        names[0] = in_strdup(&l->header, "right");
        names[1] = in_strdup(&l->header, "left");
        l->region_names = names;
        l->nodes[0] = (fg_layout_node){FG_LAYOUT_SPLIT_X, 0.5f, 0.2f, 1, 2, -1};
        l->nodes[1] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 0};
        l->nodes[2] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 1};
        return &l->header;
    }
    case FG_TYPE_MOTION: return gen_motion(variant == GEN_B ? FG_SPACE_VERTICES : FG_SPACE_MARKERS, empty);
    default: return NULL;
    }
}

const char *ck_variant_name(int v) {
    return v == GEN_A   ? "marker-space motions, vertex fields"
           : v == GEN_B ? "vertex-space motions, marker fields"
                        : "empty buffers";
}


/* ", optional inputs unconnected" etc., for the report. */
void ck_conn_name(const ck_ports *ports, int conn, char *buf, size_t n) {
    if (conn == CONN_ALL) buf[0] = 0;
    else if (conn == CONN_NO_OPTIONAL) snprintf(buf, n, ", optional inputs unconnected");
    else snprintf(buf, n, ", of the optional inputs only %s connected", fg_port_at(ports->in, (size_t)conn)->id);
}

fg_buffer **ck_make_inputs(const ck_ports *ports, int variant, int conn) {
    fg_buffer **in = calloc(ports->nin ? ports->nin : 1, sizeof *in);
    for (size_t i = 0; in && i < ports->nin; i++) {
        const fg_port_desc *p = fg_port_at(ports->in, i);
        int wired = !p->optional || conn == CONN_ALL || conn == (int)i;
        if (!wired) continue;
        filling = take_region(p->id);
        in[i] = gen_input(p->type, variant);
        filling = NULL;
    }
    return in;
}
