/* fe_layout_edit — edits of a region layout (the `layout` param of an
 * fg.face.mixer/1 node), in the JSON forms lib/layout reads.
 *
 * Two layers.  The pure functions take a layout value (a preset name or a
 * split tree, cJSON, not changed) and return a new split tree (the caller
 * owns it), or NULL with a one-line reason in why[why_size]; every tree
 * they return parses with fg_layout_parse.  A preset is expanded to its
 * tree first, so it can be edited.
 *
 * Splits are named by their node index in fg_layout_tree (depth first, a
 * before b, node 0 the root), as fg_layout_parse numbers them; regions by
 * name.  Values that would break the layout's validity (every joint inside
 * the core of the region it splits) are clamped to the nearest valid one,
 * FE_LAYOUT_MARGIN inside the limit, or refused when none exists.
 *
 * The fe_layout_doc_* wrappers edit the mixer node in the document and keep
 * its wiring whole: a split region's new half gets a copy of the split
 * region's sampler -> intensity curve chain, a renamed region keeps its
 * wire, a merged-away region's wire is removed.  Each is one gesture: a
 * caller brackets it with fe_history_begin/end for one undo step.  On
 * failure the document is left as it was. */
#ifndef FE_LAYOUT_EDIT_H
#define FE_LAYOUT_EDIT_H

#include <cjson/cJSON.h>
#include <stddef.h>

#include "fg_layout.h"

#define FE_LAYOUT_MARGIN 1e-3
#define FE_LAYOUT_MIN_JOINT 0.01

typedef struct fe_doc fe_doc;

/* Where a node of a parsed layout lies in face coordinates: rect is the
 * part of the face it covers (bounded by its ancestors' `at`), core the
 * part where its weight is 1 (outside every ancestor joint); [axis][lo,hi],
 * axis 0 = x, 1 = y. */
typedef struct fe_layout_geom {
    double rect[2][2];
    double core[2][2];
} fe_layout_geom;
/* geom[t->node_count] for every node of t. */
void fe_layout_geometry(const fg_layout_tree *t, fe_layout_geom *geom);
/* The range `at` of split `split` may take with its current joint, and the
 * widest joint at its current `at` (both FE_LAYOUT_MARGIN inside the
 * limits).  Returns 0, or -1 if `split` is not a split node. */
int fe_layout_limits(const fg_layout_tree *t, int split, double *at_lo, double *at_hi, double *joint_max);

/* Parse a layout value (JSON) into t.  Returns 0, or -1 with the reason. */
int fe_layout_read(const cJSON *layout, fg_layout_tree *t, char *why, size_t why_size);
/* The split tree of a layout value (a preset expanded; a tree copied). */
cJSON *fe_layout_expand(const cJSON *layout, char *why, size_t why_size);
/* The split tree of preset `name` (one of fg_layout_presets). */
cJSON *fe_layout_preset(const char *name, char *why, size_t why_size);

/* Split region `region` along axis (0 = x, 1 = y) at the middle of its
 * core, joint FG_LAYOUT_DEFAULT_JOINT or narrower to fit.  The region keeps
 * its name on the low side (a); the high side (b) gets a new unique name,
 * written to new_name[FG_LAYOUT_NAME_MAX] if given. */
cJSON *fe_layout_split(const cJSON *layout, const char *region, int axis, char *new_name, char *why, size_t why_size);
/* Merge two sibling leaves into one region named `keep` (the other name
 * goes).  Refused when they are not the two sides of one split, or when
 * only one region would be left. */
cJSON *fe_layout_merge(const cJSON *layout, const char *keep, const char *drop, char *why, size_t why_size);
/* Move split `split`'s `at` (clamped to fe_layout_limits); *at_out gets the
 * value set if given. */
cJSON *fe_layout_set_at(const cJSON *layout, int split, double at, double *at_out, char *why, size_t why_size);
/* Set split `split`'s joint width (clamped to [FE_LAYOUT_MIN_JOINT, the
 * widest valid]). */
cJSON *fe_layout_set_joint(const cJSON *layout, int split, double joint, double *joint_out, char *why, size_t why_size);
/* Rename a region (a valid, unused region name). */
cJSON *fe_layout_rename(const cJSON *layout, const char *from, const char *to, char *why, size_t why_size);

/* ---- on the document: mixer is an fg.face.mixer/1 node id ------------ */

/* The mixer's layout value (its param or the default), caller-owned. */
cJSON *fe_layout_doc_get(const fe_doc *doc, const char *mixer, char *why, size_t why_size);
int fe_layout_doc_apply_preset(fe_doc *doc, const char *mixer, const char *preset, char *why, size_t why_size);
int fe_layout_doc_split(fe_doc *doc, const char *mixer, const char *region, int axis, char *new_name, char *why,
                        size_t why_size);
int fe_layout_doc_merge(fe_doc *doc, const char *mixer, const char *keep, const char *drop, char *why, size_t why_size);
int fe_layout_doc_set_at(fe_doc *doc, const char *mixer, int split, double at, char *why, size_t why_size);
int fe_layout_doc_set_joint(fe_doc *doc, const char *mixer, int split, double joint, char *why, size_t why_size);
int fe_layout_doc_rename(fe_doc *doc, const char *mixer, const char *from, const char *to, char *why, size_t why_size);

/* Feed region `region` of the mixer with `emotion` (an enum label of
 * fg.expression.sampler/1): when its input comes from an
 * fg.intensity.curve/1 fed by a sampler that feeds nothing else, that
 * sampler's emotion is set; otherwise a new sampler -> curve chain is
 * added left of the mixer (ids from the region name, phonemes from the
 * node the other samplers use) and wired in. */
int fe_layout_set_emotion(fe_doc *doc, const char *mixer, const char *region, const char *emotion, char *why,
                          size_t why_size);
/* The emotion feeding a region through such a chain, or NULL (borrowed
 * from the document until its next change). */
const char *fe_layout_region_emotion(const fe_doc *doc, const char *mixer, const char *region);

#endif
