/* fg_layout — region layouts in face coordinates (paper §V.C; docs/architecture.md §3.1).
 *
 * A layout is a preset name or a split tree, as JSON:
 *   "left_right" | "upper_lower" | "left_middle_right" | "upper_middle_lower"
 *   | "left_upperright_lowerright" | "quadrants"
 *   {"split": "x"|"y", "at": 0..1, "joint": width, "a": <leaf|split>, "b": ...}
 * A leaf is a region name ([a-z][a-z0-9_]*, at most 31 bytes, not "mesh":
 * names become input ports beside `mesh`).  Face coordinates: x from the
 * subject's right (0) to left (1), y from chin (0) to forehead (1); `a` is
 * the low side.  "joint" is optional (default FG_LAYOUT_DEFAULT_JOINT).
 *
 * Weights (eq. 4–5): across a split's joint [at - joint/2, at + joint/2]
 * the a side's weight falls linearly, w_a = (end - t)/(end - start), and
 * w_b = 1 - w_a; outside the joint they are exactly 1 and 0.  Nested
 * splits multiply, so the regions sum to 1 everywhere.
 *
 * Validity (so every region has a core where its weight is exactly 1): a
 * split's joint must lie strictly inside the core of the region it splits,
 * i.e. the part of its parent side outside every ancestor joint. */
#ifndef FG_LAYOUT_H
#define FG_LAYOUT_H
#include <facegraph/plugin.h>

#define FG_LAYOUT_MAX_REGIONS 16
#define FG_LAYOUT_MAX_NODES (2 * FG_LAYOUT_MAX_REGIONS - 1)
#define FG_LAYOUT_NAME_MAX 32
#define FG_LAYOUT_DEFAULT_JOINT 0.1

typedef struct fg_layout_tree {
    size_t node_count;
    fg_layout_node nodes[FG_LAYOUT_MAX_NODES]; /* node 0 is the root        */
    size_t region_count;                       /* leaves, depth-first a→b   */
    char region_names[FG_LAYOUT_MAX_REGIONS][FG_LAYOUT_NAME_MAX];
} fg_layout_tree;

/* NULL-terminated preset names. */
extern const char *const fg_layout_presets[];

/* Parse layout JSON text.  On error returns FG_EINVAL, writes the JSON path
 * of the fault to path ("<base>.b.joint", base e.g. "params.layout") and a
 * message to msg. */
int fg_layout_parse(const char *json_text, const char *base, fg_layout_tree *out, char *path, size_t path_size,
                    char *msg, size_t msg_size);

/* Region weights at face coordinates (x, y) into w[region_count]. */
void fg_layout_weights(const fg_layout_tree *t, double x, double y, float *w);

/* Index of region `name`, or -1. */
int fg_layout_region(const fg_layout_tree *t, const char *name);

#endif
