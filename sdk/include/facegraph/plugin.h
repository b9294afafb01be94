/*
 * facegraph/plugin.h — the one public header a facegraph plugin includes.
 *
 * ABI 1.  A plugin is a shared object that exports one symbol,
 * `facegraph_plugin_v1` (FG_PLUGIN_ENTRY_SYMBOL), of type `fg_plugin_entry`.
 * Everything the host needs to know about a plugin — its node types, their
 * ports and parameters — is plain const data reachable from that symbol, so
 * `facegraph plugins` and the editor can list a plugin without running it.
 *
 * Conventions used throughout (read once):
 *  - Every struct the host or a plugin hands across starts with
 *    `uint32_t struct_size` (sizeof the struct as the writer compiled it).
 *    Structs only grow at the end; a reader never touches a field that lies
 *    beyond the struct_size it was given.  Zero in any optional field means
 *    "absent" / "default".
 *  - Strings are UTF-8 and NUL-terminated.
 *  - "borrowed" means: the pointer stays owned by whoever handed it over and
 *    is valid only for the duration stated; do not free it, copy it if you
 *    need it longer.
 *  - Descriptor data (fg_plugin_entry and everything it points to) must live
 *    as long as the shared object is loaded: use static const data.
 *  - Lifecycle of a node: create (or start, ABI 1.5) → process (once per
 *    evaluation, whole clip) → destroy.  The host calls a node from one
 *    thread at a time; different nodes may run on different threads, so
 *    keep no mutable globals.
 *  - Status: functions return FG_OK (0) or a negative FG_E* code.
 *
 * Data on wires (docs/architecture.md §3) is a small closed set of typed buffers
 * (fg_text, fg_phonemes, fg_audio, fg_track, fg_field, fg_markers, fg_mesh,
 * fg_layout, fg_motion).  Each starts with an fg_buffer header carrying its
 * type and version.  Buffers are created by the host (host->buffer_new) and
 * every array inside one is allocated from that buffer
 * (host->buffer_alloc), so the host frees a buffer and everything in it at
 * once.  Input buffers are read-only and valid during process(); outputs are
 * owned by the host once process() returns.
 */
#ifndef FACEGRAPH_PLUGIN_H
#define FACEGRAPH_PLUGIN_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------- */
/* ABI version and entry point                                             */

#define FG_ABI_MAJOR 1
#define FG_ABI_MINOR 7
#define FG_PLUGIN_ENTRY_SYMBOL "facegraph_plugin_v1"

#if defined(__GNUC__)
#define FG_EXPORT __attribute__((visibility("default")))
#else
#define FG_EXPORT
#endif
/* A const object has internal linkage in C++: the entry must say extern. */
#ifdef __cplusplus
#define FG_ENTRY_LINKAGE_ extern "C"
#else
#define FG_ENTRY_LINKAGE_
#endif

/* Status codes. */
enum {
    FG_OK = 0,
    FG_EINVAL = -1,    /* bad input or parameters (user error) */
    FG_ENOMEM = -2,    /* allocation failed */
    FG_EIO = -3,       /* file could not be read or written */
    FG_ECANCELED = -4, /* host asked to stop (progress returned non-zero) */
    FG_EINTERNAL = -5  /* a bug or an unexpected library failure */
};

/* ---------------------------------------------------------------------- */
/* Buffer types                                                            */
/*
 * Ownership of every pointer field in the buffer structs below (arrays and
 * strings alike): the buffer.  A producer fills them with memory from
 * host->buffer_alloc / host->buffer_strdup on that same buffer (or points
 * them at static const data such as string literals); nobody frees them
 * one by one — the host frees the buffer with everything in it.  Lifetime:
 * the buffer's.  A consumer gets a buffer as a const input, valid during
 * its process() call only; copy what it needs to keep.  Array lengths are
 * the counts named in each comment; a count of 0 may come with NULL.
 * Type versions: every type below is version 1 in ABI 1 (fg_type_name);
 * a type only changes by growing at the end, with a new version.
 */

typedef enum fg_type {
    FG_TYPE_NONE = 0,
    FG_TYPE_TEXT = 1,     /* "fg.text/1"     a UTF-8 string                   */
    FG_TYPE_PHONEMES = 2, /* "fg.phonemes/1" timed phonemes                   */
    FG_TYPE_AUDIO = 3,    /* "fg.audio/1"    mono float PCM                   */
    FG_TYPE_TRACK = 4,    /* "fg.track/1"    frames × channels over time      */
    FG_TYPE_FIELD = 5,    /* "fg.field/1"    elements × channels, no time     */
    FG_TYPE_MARKERS = 6,  /* "fg.markers/1"  a marker layout                  */
    FG_TYPE_MESH = 7,     /* "fg.mesh/1"     a head mesh with marker binding  */
    FG_TYPE_LAYOUT = 8,   /* "fg.layout/1"   a region split tree              */
    FG_TYPE_MOTION = 9,   /* "fg.motion/1"   shapes × weights over time       */
    FG_TYPE_COUNT_,
    /* Only valid for an input port: accepts a buffer of any type (probes). */
    FG_TYPE_ANY = 0x7fff
} fg_type;

/* Header every buffer starts with.  `type` and `version` are set by
 * host->buffer_new and must not be changed. */
typedef struct fg_buffer {
    uint32_t struct_size; /* sizeof the concrete buffer struct */
    uint32_t type;        /* fg_type */
    uint32_t version;     /* version of that buffer type; all are 1 in ABI 1 */
    uint32_t reserved_;
} fg_buffer;

/* fg.text/1 */
typedef struct fg_text {
    fg_buffer header;
    const char *text; /* UTF-8, owned by the buffer */
} fg_text;

/* Phoneme classes (paper §IV). */
typedef enum fg_phoneme_class {
    FG_PH_PAUSE = 0,
    FG_PH_VOWEL = 1,     /* monophthong: one viseme at the median            */
    FG_PH_DIPHTHONG = 2, /* two visemes, at the first and third quartiles    */
    FG_PH_CONSONANT = 3, /* one viseme at the median                         */
    FG_PH_H = 4          /* /h/: no viseme                                   */
} fg_phoneme_class;

typedef struct fg_phoneme {
    const char *symbol; /* IPA, UTF-8, owned by the buffer; "" for a pause   */
    double start;       /* seconds from the start of the utterance           */
    double end;         /* seconds; end >= start                             */
    int32_t cls;        /* fg_phoneme_class                                  */
    int32_t word;       /* 0-based word index, -1 for pauses                 */
} fg_phoneme;

/* fg.phonemes/1: sorted, non-overlapping, covering [0, duration]. */
typedef struct fg_phonemes {
    fg_buffer header;
    double duration; /* T: the speech duration in seconds (audio length) */
    size_t count;
    fg_phoneme *items;    /* count items, owned by the buffer                 */
    const char *text;     /* the text spoken, if known; may be NULL; buffer's */
    const char *language; /* e.g. "en-us"; may be NULL; buffer's              */
} fg_phonemes;

/* fg.audio/1: mono PCM. */
typedef struct fg_audio {
    fg_buffer header;
    int32_t sample_rate; /* Hz */
    size_t count;        /* samples */
    float *samples;      /* count samples in [-1, 1], owned by the buffer */
} fg_audio;

/* The timebase rule.  A timed buffer (fg.track/1, fg.motion/1) sampled at
 * fps has frame f at time f / fps; a clip of T seconds has
 * fg_frame_count(T, fps) frames (the last at or just before T).  A node
 * that combines timed inputs needs them at one rate and one frame count:
 * `facegraph validate` refuses rates it can work out that disagree (each
 * node's own `fps` param, or the rate of its inputs), and such a node
 * refuses at run time what validation could not see, naming its ports.
 * A graph's "fps" (or `run --fps`) sets every node's `fps` left unset. */
static inline size_t fg_frame_count(double seconds, double fps) {
    double n = seconds * fps + 1e-9;
    return n > 0 ? (size_t)n + 1 : 1;
}

/* fg.track/1: a multichannel signal sampled at fps; frame f is at time f/fps. */
typedef struct fg_track {
    fg_buffer header;
    double fps;
    size_t frames;
    size_t channels;
    float *data;              /* frames × channels, row-major            */
    const char *const *names; /* channels names or NULL                  */
} fg_track;

/* fg.field/1: a value per element (vertex or marker), several channels —
 * e.g. per-vertex region weights (V × R) or per-marker masks (K × R). */
typedef enum fg_field_domain { FG_FIELD_VERTICES = 0, FG_FIELD_MARKERS = 1 } fg_field_domain;

typedef struct fg_field {
    fg_buffer header;
    int32_t domain; /* fg_field_domain                         */
    size_t count;   /* elements                                */
    size_t channels;
    float *data;              /* count × channels, row-major             */
    const char *const *names; /* channel names or NULL                   */
} fg_field;

/* Marker groups of the capture layout. */
typedef enum fg_marker_group {
    FG_MG_FOREHEAD = 0,
    FG_MG_BROW,
    FG_MG_EYELID,
    FG_MG_CHEEK,
    FG_MG_NOSE,
    FG_MG_UPPER_LIP,
    FG_MG_LOWER_LIP,
    FG_MG_MOUTH_CORNER,
    FG_MG_CHIN,
    FG_MG_JAW,
    FG_MG_COUNT_
} fg_marker_group;

/* fg.markers/1: the marker layout in capture space (the actress's markers
 * at the neutral closed-mouth reference frame).  Units: millimetres;
 * +x is the subject's left, +y up, +z out of the face. */
typedef struct fg_markers {
    fg_buffer header;
    size_t count;             /* all sites, including lost ones (103)    */
    float *positions;         /* count × 3                               */
    const char *const *names; /* count names                             */
    uint8_t *groups;          /* count fg_marker_group                   */
    uint8_t *lost;            /* count flags: 1 = lost to tracking       */
} fg_markers;

/* Feature points that fix face coordinates and the capture→model map. */
typedef enum fg_feature {
    FG_FP_RIGHT_EYE_OUTER = 0,
    FG_FP_RIGHT_EYE_INNER,
    FG_FP_LEFT_EYE_INNER,
    FG_FP_LEFT_EYE_OUTER,
    FG_FP_NOSE_TIP,
    FG_FP_RIGHT_MOUTH_CORNER,
    FG_FP_LEFT_MOUTH_CORNER,
    FG_FP_UPPER_LIP_INNER,
    FG_FP_LOWER_LIP_INNER,
    FG_FP_CHIN,
    FG_FP_FOREHEAD,
    FG_FP_COUNT
} fg_feature;

/* Vertex parts, for shading and for the deformer's distance rule. */
typedef enum fg_part {
    FG_PART_SKIN = 0,
    FG_PART_LIP,
    FG_PART_BROW,
    FG_PART_EYE,
    FG_PART_EYELID,
    FG_PART_TEETH,
    FG_PART_MOUTH_INSIDE,
    FG_PART_COUNT_
} fg_part;

/* fg.mesh/1: a triangle mesh with everything the face stages need.
 * Positions are in model units (mesh_scale tells how many model units one
 * millimetre of face is, so defaults can be scaled to the face). */
typedef struct fg_mesh {
    fg_buffer header;
    size_t vertex_count;
    float *positions; /* V × 3                                          */
    float *normals;   /* V × 3, unit length                             */
    float *uvs;       /* V × 2 or NULL                                  */
    float *colors;    /* V × 3 linear RGB in [0,1] or NULL              */
    uint8_t *parts;   /* V fg_part or NULL (all skin)                   */
    size_t triangle_count;
    uint32_t *indices; /* T × 3, counter-clockwise seen from outside     */
    /* Face coordinates (docs/architecture.md §3.1) per vertex: x from the subject's right
     * (0) to left (1), y from chin (0) to forehead (1), from the feature
     * points of the neutral face. */
    float *face_xy; /* V × 2                                          */
    /* Feature points: a vertex index each, and their positions. */
    uint32_t feature_vertex[FG_FP_COUNT];
    float feature_pos[FG_FP_COUNT][3];
    /* Capture → model similarity D (eq. 1): m = s·R·c + t.  For a
     * displacement y in capture space, M = s·R·y. */
    float capture_scale;       /* s                                          */
    float capture_rotation[9]; /* R, row-major                               */
    float capture_translation[3];
    float mesh_scale; /* model units per capture millimetre (= s)   */
    /* Marker binding: every capture marker bound to the surface.          */
    size_t marker_count;             /* same as the capture layout's count         */
    float *marker_pos;               /* K × 3 bound positions on the surface       */
    uint32_t *marker_vertex;         /* K nearest vertex of each bound position    */
    uint8_t *marker_lost;            /* K flags copied from the layout             */
    uint8_t *marker_groups;          /* K fg_marker_group                          */
    const char *const *marker_names; /* K names                              */
    /* Edges a surface distance must not cross (the inner lip contour of a
     * mesh whose mouth is not a hole, the eyelid slits): pairs of vertex
     * indices; and a side label per vertex: 0 none, 1 upper lip side,
     * 2 lower lip side (so a cut can be enforced even through triangles). */
    size_t cut_edge_count;
    uint32_t *cut_edges; /* cut_edge_count × 2                         */
    uint8_t *lip_side;   /* V or NULL                                  */
    const char *name;    /* e.g. "default head"; owned by the buffer   */
} fg_mesh;

/* fg.layout/1: a tree of splits in face coordinates.  Node 0 is the root.
 * A split node divides along x or y at `at`; its `a` side is the lower
 * coordinate (subject's right, or below), `b` the higher.  Across the joint
 * [at - joint/2, at + joint/2] weights ramp linearly (eq. 4–5). */
typedef enum fg_layout_kind { FG_LAYOUT_LEAF = 0, FG_LAYOUT_SPLIT_X = 1, FG_LAYOUT_SPLIT_Y = 2 } fg_layout_kind;

typedef struct fg_layout_node {
    int32_t kind;   /* fg_layout_kind                                 */
    float at;       /* split position in face coordinates (0..1)      */
    float joint;    /* joint width in face coordinates                */
    int32_t a, b;   /* child node indices (splits), -1 for leaves     */
    int32_t region; /* region index (leaves), -1 for splits           */
} fg_layout_node;

typedef struct fg_layout {
    fg_buffer header;
    size_t node_count;
    fg_layout_node *nodes;
    size_t region_count;
    const char *const *region_names; /* region_count names, e.g. "left"      */
} fg_layout;

/* fg.motion/1: a linear motion.  At frame f the displacement of element e
 * (marker or vertex), coordinate c, is
 *     sum_j weights[f*J + j] * shapes[j*D + 3*e + c]
 * with D = 3 × element count.  A constant offset (e.g. a PCA mean) is a
 * shape whose weight is 1 in every frame. */
typedef enum fg_motion_space {
    FG_SPACE_MARKERS = 0, /* D = 3 × marker count, capture mm              */
    FG_SPACE_VERTICES = 1 /* D = 3 × vertex count, model units             */
} fg_motion_space;

typedef struct fg_motion {
    fg_buffer header;
    int32_t space; /* fg_motion_space                            */
    double fps;
    size_t frames;                  /* F                                          */
    size_t shape_count;             /* J                                          */
    size_t dim;                     /* D                                          */
    float *shapes;                  /* J × D                                      */
    float *weights;                 /* F × J                                      */
    const char *const *shape_names; /* J names (e.g. "happy.pc1") or NULL    */
    int32_t *shape_region;          /* J region indices (-1: whole face) or NULL  */
} fg_motion;

/* ---------------------------------------------------------------------- */
/* Parameters                                                              */

typedef enum fg_param_type {
    FG_PARAM_BOOL = 0,
    FG_PARAM_INT = 1,
    FG_PARAM_FLOAT = 2,
    FG_PARAM_ENUM = 3, /* one of enum_labels; the value is the label      */
    FG_PARAM_STRING = 4,
    FG_PARAM_PATH = 5,   /* an input file, resolved relative to the graph   */
    FG_PARAM_OUTPUT = 6, /* an output path, resolved under the output dir   */
    FG_PARAM_CURVE = 7,  /* JSON value (keyframes), passed as JSON text     */
    FG_PARAM_LAYOUT = 8, /* JSON value (preset name or split tree), as text */
    FG_PARAM_LIST = 9    /* ABI 1.3: a JSON array of numbers, each in [min, max] */
} fg_param_type;

/* Most elements a LIST param holds. */
#define FG_PARAM_LIST_MAX 65536

/* Part of a node descriptor: static const data of the plugin (every
 * pointer too), valid while the shared object is loaded. */
typedef struct fg_param_desc {
    uint32_t struct_size;
    const char *id;   /* [a-z][a-z0-9_]*, unique in the node        */
    int32_t type;     /* fg_param_type                              */
    int32_t required; /* 1: the graph must give it (no default)     */
    /* Default, as JSON text ("0.5", "true", "\"en-us\"", "[...]"); NULL only
     * when required. */
    const char *default_json;
    double min, max;                /* inclusive range for INT/FLOAT (LIST: of each
                                       element); ignored if
                                  min > max (i.e. set min=1, max=0 for none) */
    const char *unit;               /* e.g. "s", "Hz", "mm", "frames"; or NULL     */
    const char *doc;                /* one or two sentences for users             */
    const char *const *enum_labels; /* NULL-terminated, for ENUM             */
} fg_param_desc;

/* A parameter value after validation: of its descriptor's type, inside its
 * range, an enum label among enum_labels.  `s` is borrowed from the host,
 * valid as long as the fg_params holding it (see fg_params). */
typedef struct fg_param_value {
    int32_t type; /* fg_param_type of the descriptor               */
    int32_t b;    /* BOOL                                           */
    int64_t i;    /* INT; ENUM: index into enum_labels; LIST: count */
    double f;     /* FLOAT                                          */
    /* STRING, ENUM label, PATH (absolute, resolved), OUTPUT (absolute,
     * resolved and checked), CURVE/LAYOUT/LIST (compact JSON text). */
    const char *s;
} fg_param_value;

/* The numbers of a LIST value (ABI 1.3): writes the first `cap` of them to
 * out (which may be NULL when cap is 0) and returns how many the list holds
 * (v->i), or -1 if v is not a LIST value.  Parses v->s, which the host
 * wrote: in the C locale strtod reads back exactly the doubles the graph
 * gave (a plugin that calls setlocale for LC_NUMERIC gets -1, not a wrong
 * number). */
static inline int64_t fg_param_list(const fg_param_value *v, double *out, size_t cap) {
    if (!v || v->type != FG_PARAM_LIST || !v->s || v->s[0] != '[') return -1;
    const char *p = v->s + 1;
    int64_t n = 0;
    if (*p == ']') return 0;
    for (;;) {
        char *end;
        double x = strtod(p, &end);
        if (end == p || (*end != ',' && *end != ']')) return -1;
        if ((size_t)n < cap) out[n] = x;
        n++;
        if (*end == ']') return n;
        p = end + 1;
    }
}

/* The params of one node, in descriptor order.  Owned by the host.
 * Lifetime: in ports() and validate(), the call only; from create() until
 * destroy() for create(), process() and destroy() (the same pointer each
 * time, so an instance may keep it or pointers into it). */
typedef struct fg_params {
    size_t count;
    const fg_param_value *values; /* count values, borrowed                  */
    const fg_param_desc *descs;   /* the node descriptor's params              */
} fg_params;

/* ---------------------------------------------------------------------- */
/* Ports                                                                   */

/* In a node descriptor: static const data, valid while the shared object
 * is loaded.  In an fg_port_list: see there. */
typedef struct fg_port_desc {
    uint32_t struct_size;
    const char *id;   /* [a-z][a-z0-9_]*, unique among the node's
                                  inputs and among its outputs               */
    int32_t type;     /* fg_type (inputs may use FG_TYPE_ANY)       */
    int32_t optional; /* inputs only: 1 = may be left unconnected   */
    const char *doc;
} fg_port_desc;

/* Filled by a node's `ports` callback when its ports depend on params.
 * The host zeroes it before the call, copies what it needs after, and frees
 * the arrays and strdup'ed strings itself, also when ports() fails; the
 * plugin keeps no pointer into it. */
typedef struct fg_port_list {
    size_t input_count;
    fg_port_desc *inputs; /* allocated with host->alloc; host frees     */
    size_t output_count;
    fg_port_desc *outputs; /* allocated with host->alloc; host frees     */
    /* Port ids and docs may point into static data or into strings made
     * with host->strdup, which the host frees with the list. */
} fg_port_list;

/* ---------------------------------------------------------------------- */
/* Host services                                                           */

typedef enum fg_log_level { FG_LOG_DEBUG = 0, FG_LOG_INFO, FG_LOG_WARN } fg_log_level;

/* Some bytes of a file, in place: services that take a file's contents
 * in pieces take an array of them (ABI 1.6). */
typedef struct fg_file_part {
    const void *data;
    size_t size;
} fg_file_part;

/* Handed to every callback; valid for the duration of that call only (the
 * same pointer may be reused, never store it past the call).  Each service
 * knows which node is calling and prefixes messages with its id. */
typedef struct fg_host fg_host;
struct fg_host {
    uint32_t struct_size;
    uint32_t abi_major, abi_minor;

    /* Log a message for the user ("node: message").  printf-style. */
    void (*log)(const fg_host *h, int level, const char *fmt, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 3, 4)))
#endif
        ;
    /* Report an error for the user; call before returning a negative code.
     * The first error of a call is kept.  In validate() set `json_path` to
     * the part of the params at fault relative to the node ("params.layout
     * .b.joint") so the host can give file:line:col; NULL otherwise. */
    void (*error)(const fg_host *h, const char *json_path, const char *fmt, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 3, 4)))
#endif
        ;

    /* Memory with no buffer attached (instance state, scratch, port lists).
     * Owned by the plugin until it calls free (any callback may free what
     * another allocated); only port-list memory is freed by the host.
     * free(NULL) is a no-op.  Requests above 16 GiB return NULL. */
    void *(*alloc)(const fg_host *h, size_t bytes); /* zeroed; NULL on failure */
    void (*free)(const fg_host *h, void *p);
    char *(*strdup)(const fg_host *h, const char *s); /* via alloc          */

    /* Buffers: a new zeroed buffer of `type` with its header set, owned by
     * the host from the start; memory inside it comes from buffer_alloc and
     * is freed with it.  buffer_strdup copies a string into the buffer.
     * Only in process(), and only on buffers made in the same call.  When
     * process() returns FG_OK the buffers set in outputs[] live on (read-only
     * for everyone); every other buffer made in the call — all of them if it
     * fails — is freed by the host then. */
    fg_buffer *(*buffer_new)(const fg_host *h, int type);
    void *(*buffer_alloc)(const fg_host *h, fg_buffer *b, size_t bytes); /* zeroed */
    char *(*buffer_strdup)(const fg_host *h, fg_buffer *b, const char *s);

    /* Progress in [0, 1] for long work.  Returns non-zero when the user
     * cancelled: stop and return FG_ECANCELED. */
    int (*progress)(const fg_host *h, double fraction);

    /* A deterministic random stream for this node, seeded from the graph's
     * seed and the node id and restarted at every callback, so each
     * evaluation draws the same values; next value in [0, 2^64). */
    uint64_t (*random)(const fg_host *h);

    /* The plugin's resource directory (where it may find data files shipped
     * beside it), borrowed for the plugin's lifetime; "" if none. */
    const char *(*resource_dir)(const fg_host *h);
    /* A writable directory for caches that outlive a run (e.g. a default
     * database built on first use); created on demand; borrowed for the
     * call ("" if there is none).  Write into it atomically. */
    const char *(*cache_dir)(const fg_host *h);

    /* Outputs are written atomically: write to the temporary path returned
     * by output_begin, then call output_commit (rename into place) or
     * output_abort (delete).  `path` is an OUTPUT param's value.  Returns
     * the temporary path (borrowed until commit/abort) or NULL with the
     * error already reported.  The host also aborts every output a failed
     * process() left open.  The temporary file already exists (a new file
     * of the host's, never a link): open it for writing, with O_TRUNC if
     * need be, and check every write and the close.  From ABI 1.2 prefer
     * output_open, which hands over the open descriptor. */
    const char *(*output_begin)(const fg_host *h, const char *path);
    int (*output_commit)(const fg_host *h, const char *path);
    void (*output_abort)(const fg_host *h, const char *path);

    /* ABI 1.1.  This node's outputs also depend on a file that no PATH
     * param names: a library or data it loads, a glTF's external buffers, a
     * database in the cache dir.  The host then reuses a cached output only
     * while that file is unchanged.  Call it from process(), once per file
     * (a missing file may be named too: its appearing counts as a change).
     * `path` is borrowed for the call.  Returns FG_OK, or FG_ENOMEM, after
     * which the host keeps nothing of this node's outputs across runs.
     * A host older than 1.1 lacks it: check FG_HOST_HAS(h, depends_on_file). */
    int (*depends_on_file)(const fg_host *h, const char *path);

    /* ABI 1.2.  output_begin that returns the temporary file open for
     * writing (O_WRONLY|O_CLOEXEC) instead of its path, so no path is
     * opened again: give the descriptor to the writer (libsndfile's
     * sf_open_fd, fdopen, a write callback).  The plugin owns it: close it,
     * checking close's result, before output_commit or output_abort, which
     * take `path` as for output_begin.  -1 with the error reported.
     * A host older than 1.2 lacks it: check FG_HOST_HAS(h, output_open). */
    int (*output_open)(const fg_host *h, const char *path);

    /* ABI 1.2.  This node's outputs also depend on the environment
     * variable `name` (e.g. one that tells a library where its data is):
     * the host reuses a cached output only while the variable is as it was
     * (set or not, and its value).  Call it from process(), once per
     * variable.  Returns FG_OK; FG_EINVAL for a name that is empty or holds
     * '='; FG_ENOMEM, after which the host keeps nothing of this node's
     * outputs across runs.  Check FG_HOST_HAS(h, depends_on_env). */
    int (*depends_on_env)(const fg_host *h, const char *name);

    /* ABI 1.3.  The intensity-curve format, evaluated by the host so a
     * plugin with a CURVE param need not reparse it: the JSON that
     * fg.intensity.curve's `curve` takes ({"keys": [[t, v], ...], "interp":
     * "step"|"linear"|"monotone"} or {"generator": "constant"|"ease_in_out"
     * |"pulse"|"random_walk", ...}, values in [0, 2]).  Writes the curve at
     * t = f / fps to out[f] for every f < frames (a random walk drawn for a
     * clip of frames / fps seconds): the numbers fg.intensity.curve gives.
     * With frames 0 (out may be NULL) it only checks the curve, e.g. in
     * validate().  A bad curve is reported at json_path followed by the
     * curve's own path ("params.curve" + ".keys[2][1]"; json_path may be
     * NULL) and gives FG_EINVAL; FG_ENOMEM when memory runs out.
     * Check FG_HOST_HAS(h, curve_eval). */
    int (*curve_eval)(const fg_host *h, const char *curve_json, const char *json_path, double fps, size_t frames,
                      float *out);

    /* ABI 1.4.  This call's outputs are cheaper to compute again than to
     * write to the disk cache and read back (e.g. a large product of inputs
     * that are cached themselves): the host keeps them in memory for the
     * process only and never writes them to disk.  Nodes downstream are
     * cached as usual.  Call it from process().
     * Check FG_HOST_HAS(h, keep_in_memory). */
    void (*keep_in_memory)(const fg_host *h);

    /* ABI 1.6.  Keep the bytes of parts[0 .. part_count) one after the
     * other as a file that many runs share, such as the rig every line of
     * a batch animates: in the run's shared folder (a batch's OUT/shared,
     * else the output folder), named by its contents,
     * `<stem>-<32 hex digits><ext>` for `name` "<stem><ext>" ("rig.bin").
     * It is written atomically unless a file of that name and size is
     * there, and either way the run is recorded as using it.  `beside` is
     * the output (an OUTPUT param's path) that will refer to it: rel
     * (rel_size bytes) gets the file's path relative to beside's folder,
     * for a URI.  Call it from process().  Returns 0, or FG_E* with the
     * error set.  Check FG_HOST_HAS(h, shared_file). */
    int (*shared_file)(const fg_host *h, const char *name, const fg_file_part *parts, size_t part_count,
                       const char *beside, char *rel, size_t rel_size);

    /* ABI 1.7.  Write the output `path` (an OUTPUT param's path) whole, from
     * memory: the bytes of parts[0 .. part_count) one after the other go to
     * a temporary file that is renamed into place, as output_open, a write
     * and output_commit would do, in one call.  The host sees the bytes
     * as they go (a batch hashes them there instead of reading the file
     * back).  Returns 0, or FG_E* with the error set and nothing left
     * behind.  Check FG_HOST_HAS(h, output_write). */
    int (*output_write)(const fg_host *h, const char *path, const fg_file_part *parts, size_t part_count);
};

/* 1 if the host h provides the service `member` (a field added in a later
 * minor ABI version and set). */
#define FG_HOST_HAS(h, member) \
    ((h)->struct_size >= offsetof(fg_host, member) + sizeof((h)->member) && (h)->member != NULL)

/* ---------------------------------------------------------------------- */
/* Node descriptors                                                        */

typedef struct fg_node_desc fg_node_desc;
struct fg_node_desc {
    uint32_t struct_size;
    /* Stable type id: lowercase dotted, e.g. "fg.viseme.spline".  Graph
     * files name it as "fg.viseme.spline/1" (id/version_major) or without
     * the version. */
    const char *id;
    uint32_t version_major; /* bump when outputs change for the same input */
    uint32_t version_minor;
    const char *name;     /* short human name, "Viseme spline"          */
    const char *category; /* "speech", "expression", "face", "output"...*/
    const char *doc;

    size_t param_count;
    const fg_param_desc *params;

    /* Static ports; used when `ports` is NULL. */
    size_t input_count;
    const fg_port_desc *inputs;
    size_t output_count;
    const fg_port_desc *outputs;

    /* Optional: ports that depend on the params (a mixer with three regions
     * has three inputs).  Fill `out`; return FG_OK or an error. */
    int (*ports)(const fg_params *params, fg_port_list *out, const fg_host *h);

    /* Optional: check params beyond type and range, before anything runs
     * (report with h->error and a json_path).  Return FG_OK or FG_EINVAL. */
    int (*validate)(const fg_params *params, const fg_host *h);

    /* Make an instance.  `params` stays valid until destroy.  Return FG_OK
     * and set *instance (may be NULL if the node keeps no state).
     * Optional: NULL for a stateless node (process() gets instance NULL). */
    int (*create)(const fg_params *params, void **instance, const fg_host *h);

    /* Compute the whole clip.  inputs[i] follows the input port order (NULL
     * for an unconnected optional input); set outputs[o] for every output
     * port to a buffer from h->buffer_new of the port's type.  Sinks (no
     * outputs) write files through h->output_begin/commit. */
    int (*process)(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                   const fg_host *h);

    /* Free the instance.  destroy(NULL) must be a no-op.  Optional: may be
     * NULL when create is NULL (or never allocates). */
    void (*destroy)(void *instance, const fg_host *h);

    /* ABI 1.5.  Optional, for a node without inputs whose work waits on
     * something outside the process (a child process, a device): create
     * the instance and set that work going from the params alone, before
     * the evaluation reaches the node, so that the host can do other work
     * meanwhile.  The host may call it in place of create, once, while the
     * rest of the graph is still being checked and only when the node's
     * outputs are not cached; process() then gets this instance and
     * collects the work.  destroy() may follow without process() (the run
     * stopped first): it must then stop the work.  `params` is valid
     * during the call only (process gets the same values again).  Return
     * FG_OK and set *instance, or an error: the host then creates and runs
     * the node as usual.  Check FG_NODE_HAS(desc, start). */
    int (*start)(const fg_params *params, void **instance, const fg_host *h);
};

/* 1 if the node descriptor d has the field `member` (one added in a later
 * minor ABI version) and it is set. */
#define FG_NODE_HAS(d, member) \
    ((d)->struct_size >= offsetof(fg_node_desc, member) + sizeof((d)->member) && (d)->member != NULL)

/* A command a plugin adds to the runner: `facegraph <name> args...`
 * (e.g. the expression plugin's `facegraph db`).  argv[0] is the name.
 * Return a process exit code: 0 ok, 1 failure at run time, 2 bad input. */
typedef struct fg_command_desc {
    uint32_t struct_size;
    const char *name;
    const char *summary; /* one line for `facegraph --help`            */
    int (*main)(int argc, char **argv, const fg_host *h);
} fg_command_desc;

/* The exported entry (FG_PLUGIN makes it).  Static const data, like
 * everything it points to, valid while the shared object is loaded. */
typedef struct fg_plugin_entry {
    uint32_t struct_size;
    uint32_t abi_major; /* FG_ABI_MAJOR the plugin was built with     */
    uint32_t abi_minor;
    const char *id;      /* plugin id, e.g. "fg.speech"                */
    const char *version; /* plugin version: dotted numbers, optionally
                                  with a -suffix: "0.1.0", "2.0.0-rc1"       */
    const char *description;
    size_t node_count;
    const fg_node_desc *const *nodes;
    size_t command_count;
    const fg_command_desc *const *commands;
} fg_plugin_entry;

/* Use once per plugin:
 *   FG_PLUGIN("fg.example", "1.0.0", "An example", nodes, 1, NULL, 0);  */
#define FG_PLUGIN(id_, ver_, desc_, nodes_, ncount_, cmds_, ccount_)                                  \
    FG_ENTRY_LINKAGE_ FG_EXPORT const fg_plugin_entry facegraph_plugin_v1 = {sizeof(fg_plugin_entry), \
                                                                             FG_ABI_MAJOR,            \
                                                                             FG_ABI_MINOR,            \
                                                                             (id_),                   \
                                                                             (ver_),                  \
                                                                             (desc_),                 \
                                                                             (ncount_),               \
                                                                             (nodes_),                \
                                                                             (ccount_),               \
                                                                             (cmds_)}

/* ---------------------------------------------------------------------- */
/* Small helpers (header-only, no host needed)                             */

/* Type id string of a buffer type ("fg.motion/1"), or NULL. */
static inline const char *fg_type_name(int type) {
    switch (type) {
    case FG_TYPE_TEXT: return "fg.text/1";
    case FG_TYPE_PHONEMES: return "fg.phonemes/1";
    case FG_TYPE_AUDIO: return "fg.audio/1";
    case FG_TYPE_TRACK: return "fg.track/1";
    case FG_TYPE_FIELD: return "fg.field/1";
    case FG_TYPE_MARKERS: return "fg.markers/1";
    case FG_TYPE_MESH: return "fg.mesh/1";
    case FG_TYPE_LAYOUT: return "fg.layout/1";
    case FG_TYPE_MOTION: return "fg.motion/1";
    case FG_TYPE_ANY: return "any";
    default: return NULL;
    }
}

/* A small deterministic generator (splitmix64) for plugins that take their
 * own seed param: same seed, same stream, on every machine. */
typedef struct fg_rng {
    uint64_t state;
} fg_rng;
static inline void fg_rng_seed(fg_rng *r, uint64_t seed) { r->state = seed; }
static inline uint64_t fg_rng_next(fg_rng *r) {
    uint64_t z = (r->state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
/* Uniform double in [0, 1). */
static inline double fg_rng_uniform(fg_rng *r) { return (double)(fg_rng_next(r) >> 11) * (1.0 / 9007199254740992.0); }
/* Uniform integer in [0, n), n > 0, without modulo bias. */
static inline uint64_t fg_rng_below(fg_rng *r, uint64_t n) {
    uint64_t limit = UINT64_MAX - UINT64_MAX % n, x;
    do { x = fg_rng_next(r); } while (x >= limit);
    return x % n;
}

/* Look up a param value by id (NULL if the node has no such param). */
static inline const fg_param_value *fg_param(const fg_params *p, const char *id) {
    for (size_t i = 0; i < p->count; i++) {
        const char *a = p->descs[i].id, *b = id;
        while (*a && *a == *b) {
            a++;
            b++;
        }
        if (*a == 0 && *b == 0) return &p->values[i];
    }
    return NULL;
}

#ifdef __cplusplus
}
#endif

/* The descriptor macros: FG_PARAM_FLOAT, FG_INPUT, FG_NODE, ... */
#include <facegraph/describe.h>

#endif /* FACEGRAPH_PLUGIN_H */
