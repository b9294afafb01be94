/* fg_deform — marker motion → mesh vertex motion (paper §V.B, eq. 1–3).
 *
 *   W_k,i = C·exp(−r_k,i / p)   for used markers k with r_k,i <= radius
 *   δ_i   = φ_i · Σ_k M_k W_k,i / Σ_k W_k,i,   M_k = s·R·y_k   (eq. 1, D's linear part)
 * A vertex that no marker reaches does not move.  φ_i is 1 (eq. 3 exactly)
 * where the nearest marker is within radius − fade, and falls smoothly to 0
 * at the radius: φ = 1 − smoothstep((r_min − (radius − fade)) / fade).
 * Without it (fade = 0, the paper's hard threshold) a vertex just inside
 * the reach of a single marker moves fully with it and its neighbour just
 * outside does not: on a whole head the skin tears along that line (under
 * the jaw while speaking, across the scalp).  Where the markers are (any
 * vertex within 12 mm of one) eq. (3) holds exactly; the band lies on the
 * skull, the neck and the sides of the head (tests/deform/test_deform.c
 * checks it on both heads).  C cancels in
 * eq. (3), and so does a factor common to a vertex's row: the weights keep
 * W_k,i / max_k W_k,i = exp(−(r_k,i − r_min,i)/p), which cannot underflow
 * for the nearest markers however large r/p is (C·exp(−r/p) in float is 0
 * beyond r/p ≈ 103, and a vertex whose weights are all 0 would not move).
 *
 * r_k,i is measured along the surface: Dijkstra over mesh edges, from the
 * marker's bound point.  Seeds are the marker's vertex and its neighbours,
 * each at its straight-line distance from the bound point.  Edges that may
 * not be crossed are removed: the mesh's cut_edges, and edges joining
 * lip_side 1 to lip_side 2 (so distance never crosses the mouth or an eye
 * slit).  Lip sides are exclusive: upper-lip markers never reach lip_side
 * 2 vertices, lower-lip, chin and jaw markers never side 1, mouth-corner
 * markers reach both, other markers never the side opposite their own
 * vertex's — not even by a path around the mouth corner, so a closed mouth
 * opens with the upper lip in place.  Vertices of parts eye, teeth and mouth
 * inside receive distance but never relay it (a path may not run through
 * the mouth cavity from one lip to the other).
 *
 * The map is linear, so the weights are built once per (mesh, params) as a
 * sparse V × K matrix of normalised weights and applied to every shape. */
#ifndef FG_DEFORM_H
#define FG_DEFORM_H
#include <facegraph/plugin.h>

/* Defaults in capture millimetres (multiplied by the mesh's mesh_scale).
 * The paper's p = 64 is in its model's units; markers here sit 10-20 mm
 * apart on a ~150 mm wide face.  Eq. (3) is a weighted mean, so a large p
 * averages a marker with its neighbours and flattens every local peak: on
 * the default head with a sampled expression, the vertex under a marker
 * moved a median 0.86 of the marker's displacement at p = 12 mm (peaks
 * 0.70), 0.97 at p = 6 mm (tests/deform/check_graphs.py measures it).  So
 * p = 6 mm: a vertex follows its nearest markers and still blends the ones
 * around it (one 6 mm further away weighs e^-1 as much).  The radius
 * stays wide (8p, weights below e^-8 of a zero-distance one are dropped)
 * so that every face vertex is reached by some marker. */
#define FG_DEFORM_DEFAULT_P_MM 6.0
#define FG_DEFORM_DEFAULT_RADIUS_MM 48.0
#define FG_DEFORM_DEFAULT_FADE_MM 24.0
#define FG_DEFORM_DEFAULT_P_JSON "6"
#define FG_DEFORM_DEFAULT_RADIUS_JSON "48"
#define FG_DEFORM_DEFAULT_FADE_JSON "24"

typedef struct fg_deform_weights {
    size_t vertex_count, marker_count;
    uint32_t *row;             /* V + 1 offsets into col/w/rel/dist                  */
    uint32_t *col;             /* marker index of each entry                         */
    float *w;                  /* φ_i · W_k,i / Σ_k W_k,i                            */
    float *rel;                /* W_k,i / max_k W_k,i = exp(−(r − r_min,i)/p), <= 1 */
    float *dist;               /* r_k,i in model units                               */
    float *phi;                /* V: the fade φ_i                                     */
    float lin[9];              /* s·R, row-major: capture displacement → model       */
    double c, p, radius, fade; /* in model units                             */
} fg_deform_weights;

/* Build the weights for `m`; c, p, radius, fade (0 <= fade <= radius) in
 * model units.  Returns FG_OK, FG_EINVAL (message in err) or FG_ENOMEM. */
int fg_deform_build(const fg_mesh *m, double c, double p, double radius, double fade, fg_deform_weights *out, char *err,
                    size_t err_size);

/* Where one build spends its time, for the benchmark: CPU seconds of this
 * thread and page faults (of the process) per phase.  On a virtual machine
 * a fault on fresh memory can cost more than the arithmetic. */
enum {
    FG_DEFORM_PHASE_CHECK,     /* validating the mesh and params             */
    FG_DEFORM_PHASE_GRAPH,     /* the vertex graph without blocked edges     */
    FG_DEFORM_PHASE_DISTANCES, /* surface distances (Dijkstra per marker)    */
    FG_DEFORM_PHASE_WEIGHTS,   /* per-vertex rows: W of eq. (2)              */
    FG_DEFORM_PHASE_NORMALISE, /* W / sum W times phi                        */
    FG_DEFORM_PHASE_FREES,     /* releasing the scratch buffers              */
    FG_DEFORM_PHASES
};
typedef struct fg_deform_build_times {
    double cpu[FG_DEFORM_PHASES];
    long faults[FG_DEFORM_PHASES];
} fg_deform_build_times;

/* fg_deform_build, adding each phase's CPU time to *times (if non-NULL). */
int fg_deform_build_timed(const fg_mesh *m, double c, double p, double radius, double fade, fg_deform_weights *out,
                          char *err, size_t err_size, fg_deform_build_times *times);

void fg_deform_free(fg_deform_weights *w);

/* Deform `n` marker-space shapes (n × 3K, capture mm) into vertex-space
 * shapes (n × 3V, model units).  If region_w is non-NULL (V × channels)
 * and region[j] >= 0, shape j is multiplied per vertex by
 * region_w[v*channels + region[j]]. */
void fg_deform_shapes(const fg_deform_weights *w, const float *marker_shapes, size_t n, const float *region_w,
                      size_t channels, const int32_t *region, float *vertex_shapes);

/* As fg_deform_shapes, but a shape of region r (region[j] = r >= 0) is
 * deformed from the markers region r keeps only (marker_keep, K ×
 * channels, 1 = kept): eq. (3)'s mean runs over the kept markers,
 *   δ_i = φ_i Σ_{k kept} W_k,i M_k / Σ_{k kept} W_k,i,
 * so the zeroed markers of the other regions do not pull a region's
 * motion towards zero inside its joints (paper §V.C: a region's vertex
 * displacement is computed from its own expression only).  A vertex no
 * kept marker reaches gets 0 for that region.  Shapes with region[j] < 0
 * are deformed as by fg_deform_shapes.  Returns FG_OK or FG_ENOMEM. */
int fg_deform_region_shapes(const fg_deform_weights *w, const float *marker_shapes, size_t n, const float *region_w,
                            size_t channels, const int32_t *region, const float *marker_keep, float *vertex_shapes);

#endif
