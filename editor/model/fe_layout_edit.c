#include "fe_layout_edit.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fg_registry.h"

__attribute__((format(printf, 3, 4))) static void say(char *why, size_t size, const char *fmt, ...) {
    if (!why || !size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, size, fmt, ap);
    va_end(ap);
}

/* Six decimals: what a drag gives reads cleanly in the file, and the
 * presets' float values come back as written. */
static double round6(double x) { return round(x * 1e6) / 1e6; }
static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* ---- reading -------------------------------------------------------- */

int fe_layout_read(const cJSON *layout, fg_layout_tree *t, char *why, size_t why_size) {
    if (!layout) {
        say(why, why_size, "no layout given");
        memset(t, 0, sizeof *t);
        return -1;
    }
    char *text = cJSON_PrintUnformatted(layout);
    if (!text) {
        say(why, why_size, "out of memory");
        return -1;
    }
    char path[256], msg[400];
    int rc = fg_layout_parse(text, "layout", t, path, sizeof path, msg, sizeof msg);
    free(text);
    if (rc) {
        say(why, why_size, "%s: %s", path, msg);
        return -1;
    }
    return 0;
}

static void geometry_rec(const fg_layout_tree *t, int n, const double rect[2][2], const double core[2][2],
                         fe_layout_geom *g) {
    memcpy(g[n].rect, rect, sizeof g[n].rect);
    memcpy(g[n].core, core, sizeof g[n].core);
    const fg_layout_node *nd = &t->nodes[n];
    if (nd->kind == FG_LAYOUT_LEAF) return;
    int axis = nd->kind == FG_LAYOUT_SPLIT_Y;
    double at = nd->at, half = nd->joint / 2.0;
    double ra[2][2], ca[2][2], rb[2][2], cb[2][2];
    memcpy(ra, rect, sizeof ra), memcpy(rb, rect, sizeof rb);
    memcpy(ca, core, sizeof ca), memcpy(cb, core, sizeof cb);
    ra[axis][1] = at, ca[axis][1] = at - half;
    rb[axis][0] = at, cb[axis][0] = at + half;
    geometry_rec(t, nd->a, ra, ca, g);
    geometry_rec(t, nd->b, rb, cb, g);
}

void fe_layout_geometry(const fg_layout_tree *t, fe_layout_geom *geom) {
    static const double unit[2][2] = {{0, 1}, {0, 1}};
    if (t->node_count) geometry_rec(t, 0, unit, unit, geom);
}

/* The joint ends of the splits along `axis` under node n: the highest end
 * (*hi_end) and the lowest start (*lo_start). */
static void joint_extent(const fg_layout_tree *t, int n, int axis, double *hi_end, double *lo_start) {
    const fg_layout_node *nd = &t->nodes[n];
    if (nd->kind == FG_LAYOUT_LEAF) return;
    if ((nd->kind == FG_LAYOUT_SPLIT_Y) == axis) {
        double half = nd->joint / 2.0;
        if (nd->at + half > *hi_end) *hi_end = nd->at + half;
        if (nd->at - half < *lo_start) *lo_start = nd->at - half;
    }
    joint_extent(t, nd->a, axis, hi_end, lo_start);
    joint_extent(t, nd->b, axis, hi_end, lo_start);
}

/* The open interval a split's joint must lie in: its core from the
 * ancestors, narrowed by the same-axis joints below it on either side. */
static int joint_room(const fg_layout_tree *t, int split, double *lo, double *hi) {
    if (split < 0 || (size_t)split >= t->node_count || t->nodes[split].kind == FG_LAYOUT_LEAF) return -1;
    fe_layout_geom g[FG_LAYOUT_MAX_NODES];
    fe_layout_geometry(t, g);
    const fg_layout_node *nd = &t->nodes[split];
    int axis = nd->kind == FG_LAYOUT_SPLIT_Y;
    double a_end = -1, a_start = 2, b_end = -1, b_start = 2;
    joint_extent(t, nd->a, axis, &a_end, &a_start);
    joint_extent(t, nd->b, axis, &b_end, &b_start);
    *lo = fmax(g[split].core[axis][0], a_end);
    *hi = fmin(g[split].core[axis][1], b_start);
    return 0;
}

int fe_layout_limits(const fg_layout_tree *t, int split, double *at_lo, double *at_hi, double *joint_max) {
    double lo, hi;
    if (joint_room(t, split, &lo, &hi)) return -1;
    double at = t->nodes[split].at, half = t->nodes[split].joint / 2.0;
    if (at_lo) *at_lo = lo + half + FE_LAYOUT_MARGIN;
    if (at_hi) *at_hi = hi - half - FE_LAYOUT_MARGIN;
    if (joint_max) *joint_max = 2 * (fmin(at - lo, hi - at) - FE_LAYOUT_MARGIN);
    return 0;
}

/* ---- the JSON tree ------------------------------------------------- */

static cJSON *tree_json(const fg_layout_tree *t, int n) {
    const fg_layout_node *nd = &t->nodes[n];
    if (nd->kind == FG_LAYOUT_LEAF) return cJSON_CreateString(t->region_names[nd->region]);
    cJSON *o = cJSON_CreateObject(), *a = tree_json(t, nd->a), *b = tree_json(t, nd->b);
    if (!o || !a || !b || !cJSON_AddStringToObject(o, "split", nd->kind == FG_LAYOUT_SPLIT_Y ? "y" : "x") ||
        !cJSON_AddNumberToObject(o, "at", round6(nd->at)) || !cJSON_AddNumberToObject(o, "joint", round6(nd->joint)) ||
        !cJSON_AddItemToObject(o, "a", a)) {
        cJSON_Delete(o), cJSON_Delete(a), cJSON_Delete(b);
        return NULL;
    }
    if (!cJSON_AddItemToObject(o, "b", b)) {
        cJSON_Delete(o), cJSON_Delete(b);
        return NULL;
    }
    return o;
}

cJSON *fe_layout_expand(const cJSON *layout, char *why, size_t why_size) {
    fg_layout_tree t;
    if (fe_layout_read(layout, &t, why, why_size)) return NULL;
    cJSON *out = cJSON_IsString(layout) ? tree_json(&t, 0) : cJSON_Duplicate(layout, 1);
    if (!out) say(why, why_size, "out of memory");
    return out;
}

cJSON *fe_layout_preset(const char *name, char *why, size_t why_size) {
    for (int i = 0; fg_layout_presets[i]; i++)
        if (name && strcmp(name, fg_layout_presets[i]) == 0) {
            cJSON *s = cJSON_CreateString(name);
            cJSON *out = s ? fe_layout_expand(s, why, why_size) : NULL;
            if (!s) say(why, why_size, "out of memory");
            cJSON_Delete(s);
            return out;
        }
    say(why, why_size, "unknown layout preset \"%s\"", name ? name : "");
    return NULL;
}

/* The JSON node with pre-order index `want` (fg_layout_parse's numbering),
 * its parent and the key it sits under in the parent. */
typedef struct found_node {
    cJSON *node, *parent;
    const char *side;
} found_node;

static int find_rec(cJSON *j, cJSON *parent, const char *side, int want, int *next, found_node *f) {
    int me = (*next)++;
    if (me == want) {
        f->node = j, f->parent = parent, f->side = side;
        return 1;
    }
    if (!cJSON_IsObject(j)) return 0;
    return find_rec(cJSON_GetObjectItemCaseSensitive(j, "a"), j, "a", want, next, f) ||
           find_rec(cJSON_GetObjectItemCaseSensitive(j, "b"), j, "b", want, next, f);
}

static int find_node(cJSON *root, int want, found_node *f) {
    int next = 0;
    memset(f, 0, sizeof *f);
    return find_rec(root, NULL, NULL, want, &next, f);
}

static int leaf_index(const fg_layout_tree *t, const char *region) {
    for (size_t n = 0; region && n < t->node_count; n++)
        if (t->nodes[n].kind == FG_LAYOUT_LEAF && strcmp(t->region_names[t->nodes[n].region], region) == 0)
            return (int)n;
    return -1;
}

/* Put `with` where f.node is (in root, or as root).  Returns the root. */
/* The first y at or below `y` where a band [x0, x1] x [y, y + h] meets no
 * node, so that a new chain never lands on top of another node. */
static double free_band_y(const fe_doc *doc, double x0, double x1, double y, double h) {
    for (int moved = 1; moved;) {
        moved = 0;
        for (size_t i = 0; i < fe_doc_node_count(doc); i++) {
            const char *id = fe_doc_node_id(doc, i);
            double nx = 0, ny = 0, nw = 0, nh = 0;
            fe_doc_node_pos(doc, id, &nx, &ny);
            fe_doc_node_size(doc, id, &nw, &nh);
            if (nx < x1 && nx + nw > x0 && ny < y + h && ny + nh > y) {
                y = ny + nh + FE_NODE_GAP_Y;
                moved = 1;
            }
        }
    }
    return y;
}

static cJSON *replace_node(cJSON *root, const found_node *f, cJSON *with) {
    if (!f->parent) {
        cJSON_Delete(root);
        return with;
    }
    cJSON_ReplaceItemInObjectCaseSensitive(f->parent, f->side, with);
    return root;
}

/* The edited tree must still be a layout the mixer accepts. */
static cJSON *checked(cJSON *out, char *why, size_t why_size) {
    if (!out) {
        say(why, why_size, "out of memory");
        return NULL;
    }
    fg_layout_tree t;
    if (fe_layout_read(out, &t, why, why_size)) {
        cJSON_Delete(out);
        return NULL;
    }
    return out;
}

/* The layout with node `node` (a split or a leaf) replaced by the leaf
 * `name`, checked; NULL with why said (root freed) when it fails. */
static cJSON *replace_with_leaf(cJSON *root, int node, const char *name, char *why, size_t why_size) {
    cJSON *leaf = cJSON_CreateString(name);
    if (!leaf) {
        say(why, why_size, "out of memory");
        cJSON_Delete(root);
        return NULL;
    }
    found_node f;
    find_node(root, node, &f);
    return checked(replace_node(root, &f, leaf), why, why_size);
}

/* Parse and expand: the tree to edit, with t its parsed form. */
static cJSON *begin_edit(const cJSON *layout, fg_layout_tree *t, char *why, size_t why_size) {
    if (fe_layout_read(layout, t, why, why_size)) return NULL;
    return fe_layout_expand(layout, why, why_size);
}

static int valid_region_name(const char *s) {
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= FG_LAYOUT_NAME_MAX || !(s[0] >= 'a' && s[0] <= 'z')) return 0;
    for (size_t i = 1; i < n; i++)
        if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_')) return 0;
    return strcmp(s, "mesh") != 0;
}

/* A new region name: "<region>_left" / "<region>_upper" (the b side lies
 * to the subject's left, or above), else numbered. */
static void new_region_name(const fg_layout_tree *t, const char *region, int axis, char out[FG_LAYOUT_NAME_MAX]) {
    char cand[64];
    snprintf(cand, sizeof cand, "%s_%s", region, axis ? "upper" : "left");
    for (int i = 2; !valid_region_name(cand) || fg_layout_region(t, cand) >= 0; i++) {
        snprintf(cand, sizeof cand, "%.18s_%d", region, i);
        if (!valid_region_name(cand)) snprintf(cand, sizeof cand, "region_%d", i);
    }
    memcpy(out, cand, strlen(cand) + 1); /* valid: shorter than FG_LAYOUT_NAME_MAX */
}

/* ---- edits ---------------------------------------------------------- */

cJSON *fe_layout_split(const cJSON *layout, const char *region, int axis, char *new_name, char *why, size_t why_size) {
    fg_layout_tree t;
    cJSON *root = begin_edit(layout, &t, why, why_size);
    if (!root) return NULL;
    int leaf = leaf_index(&t, region);
    if (leaf < 0) {
        say(why, why_size, "no region \"%s\" in the layout", region ? region : "");
        goto fail;
    }
    if (t.region_count >= FG_LAYOUT_MAX_REGIONS) {
        say(why, why_size, "a layout has at most %d regions", FG_LAYOUT_MAX_REGIONS);
        goto fail;
    }
    axis = axis ? 1 : 0;
    fe_layout_geom g[FG_LAYOUT_MAX_NODES];
    fe_layout_geometry(&t, g);
    double lo = g[leaf].core[axis][0], hi = g[leaf].core[axis][1], width = hi - lo;
    /* The new joint needs room inside the core, with a margin either side. */
    if (width < 2 * FE_LAYOUT_MIN_JOINT + 4 * FE_LAYOUT_MARGIN) {
        say(why, why_size, "region \"%s\" is too narrow to split in %c (its core spans %.3g to %.3g)", region,
            axis ? 'y' : 'x', lo, hi);
        goto fail;
    }
    double joint = round6(fmin(FG_LAYOUT_DEFAULT_JOINT, width / 2));
    double at = round6((lo + hi) / 2);
    char name[FG_LAYOUT_NAME_MAX];
    new_region_name(&t, region, axis, name);
    cJSON *split = cJSON_CreateObject();
    if (!split || !cJSON_AddStringToObject(split, "split", axis ? "y" : "x") ||
        !cJSON_AddNumberToObject(split, "at", at) || !cJSON_AddNumberToObject(split, "joint", joint) ||
        !cJSON_AddStringToObject(split, "a", region) || !cJSON_AddStringToObject(split, "b", name)) {
        cJSON_Delete(split);
        say(why, why_size, "out of memory");
        goto fail;
    }
    found_node f;
    find_node(root, leaf, &f);
    root = replace_node(root, &f, split);
    if (new_name) snprintf(new_name, FG_LAYOUT_NAME_MAX, "%s", name);
    return checked(root, why, why_size);
fail:
    cJSON_Delete(root);
    return NULL;
}

cJSON *fe_layout_merge(const cJSON *layout, const char *keep, const char *drop, char *why, size_t why_size) {
    fg_layout_tree t;
    cJSON *root = begin_edit(layout, &t, why, why_size);
    if (!root) return NULL;
    int lk = leaf_index(&t, keep), ld = leaf_index(&t, drop);
    int parent = -1;
    for (size_t n = 0; n < t.node_count; n++)
        if (t.nodes[n].kind != FG_LAYOUT_LEAF &&
            ((t.nodes[n].a == lk && t.nodes[n].b == ld) || (t.nodes[n].a == ld && t.nodes[n].b == lk)))
            parent = (int)n;
    if (lk < 0 || ld < 0) {
        say(why, why_size, "no region \"%s\" in the layout", lk < 0 ? (keep ? keep : "") : (drop ? drop : ""));
        goto fail;
    }
    if (parent < 0) {
        say(why, why_size, "regions \"%s\" and \"%s\" are not the two sides of one split", keep, drop);
        goto fail;
    }
    if (t.region_count <= 2) {
        say(why, why_size, "a layout needs at least two regions: merging \"%s\" and \"%s\" would leave one", keep,
            drop);
        goto fail;
    }
    return replace_with_leaf(root, parent, keep, why, why_size);
fail:
    cJSON_Delete(root);
    return NULL;
}

static int set_number(cJSON *o, const char *key, double v) {
    cJSON *it = cJSON_GetObjectItemCaseSensitive(o, key);
    if (it) {
        cJSON_SetNumberValue(it, v);
        return 0;
    }
    return cJSON_AddNumberToObject(o, key, v) ? 0 : -1;
}

cJSON *fe_layout_set_at(const cJSON *layout, int split, double at, double *at_out, char *why, size_t why_size) {
    fg_layout_tree t;
    cJSON *root = begin_edit(layout, &t, why, why_size);
    if (!root) return NULL;
    double lo, hi;
    if (fe_layout_limits(&t, split, &lo, &hi, NULL)) {
        say(why, why_size, "node %d of the layout is not a split", split);
        goto fail;
    }
    if (lo > hi) {
        say(why, why_size, "split %d cannot move: its joint fills the room between its neighbours", split);
        goto fail;
    }
    at = round6(clampd(isfinite(at) ? at : t.nodes[split].at, lo, hi));
    found_node f;
    find_node(root, split, &f);
    if (set_number(f.node, "at", at)) {
        say(why, why_size, "out of memory");
        goto fail;
    }
    if (at_out) *at_out = at;
    return checked(root, why, why_size);
fail:
    cJSON_Delete(root);
    return NULL;
}

cJSON *fe_layout_set_joint(const cJSON *layout, int split, double joint, double *joint_out, char *why,
                           size_t why_size) {
    fg_layout_tree t;
    cJSON *root = begin_edit(layout, &t, why, why_size);
    if (!root) return NULL;
    double jmax;
    if (fe_layout_limits(&t, split, NULL, NULL, &jmax)) {
        say(why, why_size, "node %d of the layout is not a split", split);
        goto fail;
    }
    if (jmax < FE_LAYOUT_MIN_JOINT) {
        say(why, why_size, "split %d has no room for a joint of %g or more", split, FE_LAYOUT_MIN_JOINT);
        goto fail;
    }
    /* Round down so the rounding cannot push it past the limit. */
    joint = floor(clampd(isfinite(joint) ? joint : t.nodes[split].joint, FE_LAYOUT_MIN_JOINT, jmax) * 1e6) / 1e6;
    found_node f;
    find_node(root, split, &f);
    if (set_number(f.node, "joint", joint)) {
        say(why, why_size, "out of memory");
        goto fail;
    }
    if (joint_out) *joint_out = joint;
    return checked(root, why, why_size);
fail:
    cJSON_Delete(root);
    return NULL;
}

cJSON *fe_layout_rename(const cJSON *layout, const char *from, const char *to, char *why, size_t why_size) {
    fg_layout_tree t;
    cJSON *root = begin_edit(layout, &t, why, why_size);
    if (!root) return NULL;
    int leaf = leaf_index(&t, from);
    if (leaf < 0) {
        say(why, why_size, "no region \"%s\" in the layout", from ? from : "");
        goto fail;
    }
    if (!valid_region_name(to)) {
        say(why, why_size, "invalid region name \"%s\": expected [a-z][a-z0-9_]* (at most %d bytes, not \"mesh\")",
            to ? to : "", FG_LAYOUT_NAME_MAX - 1);
        goto fail;
    }
    if (strcmp(from, to) != 0 && fg_layout_region(&t, to) >= 0) {
        say(why, why_size, "a region \"%s\" already exists", to);
        goto fail;
    }
    return replace_with_leaf(root, leaf, to, why, why_size);
fail:
    cJSON_Delete(root);
    return NULL;
}

/* ---- on the document ------------------------------------------------ */

#define SAMPLER_TYPE "fg.expression.sampler/1"
#define CURVE_TYPE "fg.intensity.curve/1"

static int type_is(const fe_doc *doc, const char *node, const char *full_id) {
    const char *t = node ? fe_doc_node_type_id(doc, node) : NULL;
    if (!t) return 0;
    size_t n = strcspn(full_id, "/");
    /* "fg.intensity.curve/1" or "fg.intensity.curve" */
    return strcmp(t, full_id) == 0 || (strlen(t) == n && strncmp(t, full_id, n) == 0);
}

static const fg_param_desc *param_of_type(const fe_doc *doc, const char *node, int type, char *why, size_t why_size) {
    if (!fe_doc_has_node(doc, node)) {
        say(why, why_size, "no node \"%s\"", node ? node : "");
        return NULL;
    }
    const fg_node_type *nt = fe_doc_node_type(doc, node);
    if (!nt) {
        say(why, why_size, "node \"%s\": %s", node, fe_doc_node_missing(doc, node));
        return NULL;
    }
    for (size_t i = 0; i < nt->desc->param_count; i++)
        if (fg_desc_param(nt->desc, i)->type == type) return fg_desc_param(nt->desc, i);
    say(why, why_size, "node \"%s\" (%s) has no layout param", node, nt->full_id);
    return NULL;
}

cJSON *fe_layout_doc_get(const fe_doc *doc, const char *mixer, char *why, size_t why_size) {
    const fg_param_desc *p = param_of_type(doc, mixer, FG_PARAM_LAYOUT, why, why_size);
    if (!p) return NULL;
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, mixer), p->id);
    cJSON *out = v ? cJSON_Duplicate(v, 1) : cJSON_Parse(p->default_json ? p->default_json : "\"left_right\"");
    if (!out) say(why, why_size, "out of memory");
    return out;
}

/* A document edit made of several steps: on failure, put the text back. */
typedef struct doc_txn {
    fe_doc *doc;
    char *before;
} doc_txn;

static int txn_begin(doc_txn *x, fe_doc *doc, char *why, size_t why_size) {
    x->doc = doc;
    x->before = fe_doc_text(doc);
    if (!x->before) say(why, why_size, "out of memory");
    return x->before ? 0 : -1;
}

static int txn_end(doc_txn *x, int rc) {
    if (rc) {
        char *now = fe_doc_text(x->doc);
        if (!now || strcmp(now, x->before) != 0) {
            fg_diags d = {0};
            fe_doc_set_text(x->doc, x->before, &d);
            fg_diags_free(&d);
        }
        free(now);
    }
    free(x->before);
    return rc ? -1 : 0;
}

static int set_layout(fe_doc *doc, const char *mixer, cJSON *value, char *why, size_t why_size) {
    if (!value) return -1;
    const fg_param_desc *p = param_of_type(doc, mixer, FG_PARAM_LAYOUT, why, why_size);
    if (!p) {
        cJSON_Delete(value);
        return -1;
    }
    if (fe_doc_set_param(doc, mixer, p->id, value)) {
        say(why, why_size, "node \"%s\": could not set %s", mixer, p->id);
        return -1;
    }
    return 0;
}

/* "node.port" into its parts (node into buf). */
static int split_source(const char *src, char *node, size_t node_size, const char **port) {
    const char *dot = src ? strrchr(src, '.') : NULL;
    if (!dot || (size_t)(dot - src) >= node_size) return -1;
    memcpy(node, src, (size_t)(dot - src));
    node[dot - src] = 0;
    *port = dot + 1;
    return 0;
}

/* How many wires leave node.port (port NULL: any output of node). */
static size_t consumers(const fe_doc *doc, const char *node, const char *port) {
    size_t n = 0, count = fe_doc_wire_count(doc);
    for (size_t i = 0; i < count; i++) {
        fe_wire w;
        if (fe_doc_wire(doc, i, &w) == 0 && strcmp(w.src_node, node) == 0 && (!port || strcmp(w.src_port, port) == 0))
            n++;
    }
    return n;
}

/* The sampler -> curve chain feeding mixer.region, if there is one. */
typedef struct chain {
    char curve[FE_ID_MAX * 2], sampler[FE_ID_MAX * 2];
    int has_curve, has_sampler;
} chain;

static void find_chain(const fe_doc *doc, const char *mixer, const char *region, chain *c) {
    memset(c, 0, sizeof *c);
    const char *port;
    if (split_source(fe_doc_input_source(doc, mixer, region), c->curve, sizeof c->curve, &port) ||
        !type_is(doc, c->curve, CURVE_TYPE) || strcmp(port, "motion") != 0)
        return;
    c->has_curve = 1;
    if (split_source(fe_doc_input_source(doc, c->curve, "motion"), c->sampler, sizeof c->sampler, &port) ||
        !type_is(doc, c->sampler, SAMPLER_TYPE) || strcmp(port, "motion") != 0)
        return;
    c->has_sampler = 1;
}

const char *fe_layout_region_emotion(const fe_doc *doc, const char *mixer, const char *region) {
    chain c;
    find_chain(doc, mixer, region, &c);
    if (!c.has_sampler) return NULL;
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, c.sampler), "emotion");
    if (cJSON_IsString(e)) return e->valuestring;
    const fg_node_type *t = fe_doc_node_type(doc, c.sampler);
    for (size_t i = 0; t && i < t->desc->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(t->desc, i);
        /* The default, "\"happy\"", is one of the labels: return the label. */
        for (size_t k = 0; strcmp(p->id, "emotion") == 0 && p->enum_labels && p->enum_labels[k]; k++) {
            size_t n = strlen(p->enum_labels[k]);
            if (p->default_json && strlen(p->default_json) == n + 2 &&
                strncmp(p->default_json + 1, p->enum_labels[k], n) == 0)
                return p->enum_labels[k];
        }
    }
    return NULL;
}

static const char *unique_id(const fe_doc *doc, const char *base, char out[FE_ID_MAX]) {
    snprintf(out, FE_ID_MAX, "%.*s", FE_ID_MAX - 12, base);
    for (int i = 2; fe_doc_has_node(doc, out); i++) snprintf(out, FE_ID_MAX, "%.*s_%d", FE_ID_MAX - 12, base, i);
    return out;
}

/* The source the other samplers' phonemes come from, or any phonemes
 * output in the document; NULL if none (copied to out). */
static const char *phonemes_source(const fe_doc *doc, char *out, size_t out_size) {
    size_t n = fe_doc_node_count(doc);
    for (size_t i = 0; i < n; i++) {
        const char *id = fe_doc_node_id(doc, i);
        const char *src = type_is(doc, id, SAMPLER_TYPE) ? fe_doc_input_source(doc, id, "phonemes") : NULL;
        if (src) {
            snprintf(out, out_size, "%s", src);
            return out;
        }
    }
    for (size_t i = 0; i < n; i++) {
        const char *id = fe_doc_node_id(doc, i);
        const fe_port *ports;
        size_t np = fe_doc_outputs(doc, id, &ports);
        for (size_t k = 0; k < np; k++)
            if (ports[k].type == FG_TYPE_PHONEMES) {
                snprintf(out, out_size, "%s.%s", id, ports[k].id);
                return out;
            }
    }
    return NULL;
}

static int connect_source(fe_doc *doc, const char *node, const char *port, const char *src, char *why,
                          size_t why_size) {
    char src_node[FE_ID_MAX * 2];
    const char *src_port;
    if (split_source(src, src_node, sizeof src_node, &src_port)) {
        say(why, why_size, "malformed source \"%s\"", src ? src : "");
        return -1;
    }
    return fe_doc_connect(doc, node, port, src_node, src_port, why, why_size);
}

/* Seed for a new sampler: one above every sampler's, so regions differ. */
static int next_seed(const fe_doc *doc) {
    int seed = 0;
    for (size_t i = 0; i < fe_doc_node_count(doc); i++) {
        const char *id = fe_doc_node_id(doc, i);
        const cJSON *s = type_is(doc, id, SAMPLER_TYPE)
                             ? cJSON_GetObjectItemCaseSensitive(fe_doc_node_params(doc, id), "seed")
                             : NULL;
        if (cJSON_IsNumber(s) && s->valuedouble > seed && s->valuedouble < 2147483647.0) seed = (int)s->valuedouble;
    }
    return seed + 1;
}

/* Add a sampler -> curve chain for mixer.region and wire it in.
 * sampler_params / curve_params are copied (NULL: defaults);
 * inputs_like: a sampler whose inputs the new one copies (NULL: the
 * phonemes the other samplers use). */
static int add_chain(fe_doc *doc, const char *mixer, const char *region, const cJSON *sampler_params,
                     const cJSON *curve_params, const char *emotion, const char *inputs_like, char *why,
                     size_t why_size) {
    const fg_registry *reg = fe_doc_registry(doc);
    const fg_node_type *st = fg_registry_find(reg, SAMPLER_TYPE, NULL);
    const fg_node_type *ct = fg_registry_find(reg, CURVE_TYPE, NULL);
    if (!st || !ct) {
        say(why, why_size, "cannot add a %s chain: %s is not loaded", region, !st ? SAMPLER_TYPE : CURVE_TYPE);
        return -1;
    }
    char base[FE_ID_MAX * 2], sid[FE_ID_MAX], cid[FE_ID_MAX];
    const cJSON *e = sampler_params ? cJSON_GetObjectItemCaseSensitive(sampler_params, "emotion") : NULL;
    snprintf(base, sizeof base, "%s_%s", region, emotion ? emotion : cJSON_IsString(e) ? e->valuestring : "expression");
    unique_id(doc, base, sid);
    snprintf(base, sizeof base, "%s_curve", region);
    unique_id(doc, base, cid);

    cJSON *g = cJSON_CreateObject(), *nodes = cJSON_AddObjectToObject(g, "nodes");
    cJSON *sn = cJSON_AddObjectToObject(nodes, sid), *cn = cJSON_AddObjectToObject(nodes, cid);
    cJSON *sp = sampler_params ? cJSON_Duplicate(sampler_params, 1) : cJSON_CreateObject();
    cJSON *cp = curve_params ? cJSON_Duplicate(curve_params, 1) : cJSON_CreateObject();
    char motion[FE_ID_MAX + 8];
    snprintf(motion, sizeof motion, "%s.motion", sid);
    int ok = g && sn && cn && sp && cp && cJSON_AddNumberToObject(g, "facegraph", 1) &&
             cJSON_AddStringToObject(sn, "type", st->full_id) && cJSON_AddStringToObject(cn, "type", ct->full_id);
    if (ok && emotion) {
        cJSON_DeleteItemFromObjectCaseSensitive(sp, "emotion");
        ok = cJSON_AddStringToObject(sp, "emotion", emotion) != NULL;
    }
    if (ok && !sampler_params) ok = cJSON_AddNumberToObject(sp, "seed", next_seed(doc)) != NULL;
    cJSON *in = ok ? cJSON_AddObjectToObject(cn, "inputs") : NULL;
    ok = in && cJSON_AddStringToObject(in, "motion", motion) && cJSON_AddItemToObject(sn, "params", sp);
    if (ok) sp = NULL;
    ok = ok && cJSON_AddItemToObject(cn, "params", cp);
    if (ok) cp = NULL;
    char *text = ok ? cJSON_Print(g) : NULL;
    cJSON_Delete(g), cJSON_Delete(sp), cJSON_Delete(cp);
    if (!text) {
        say(why, why_size, "out of memory");
        return -1;
    }
    /* Left of the mixer, a row per region. */
    double mx = 0, my = 0;
    fe_doc_node_pos(doc, mixer, &mx, &my);
    fg_layout_tree t;
    cJSON *lay = fe_layout_doc_get(doc, mixer, NULL, 0);
    int row = lay && fe_layout_read(lay, &t, NULL, 0) == 0 ? fg_layout_region(&t, region) : 0;
    cJSON_Delete(lay);
    double y = my + (row < 0 ? 0 : row) * (FE_NODE_HEADER + 4 * FE_NODE_ROW + FE_NODE_GAP_Y);
    double x_curve = mx - (FE_NODE_WIDTH + FE_NODE_GAP_X), x_sampler = x_curve - (FE_NODE_WIDTH + FE_NODE_GAP_X);
    y = free_band_y(doc, x_sampler, x_curve + FE_NODE_WIDTH, y, FE_NODE_HEADER + 4 * FE_NODE_ROW);
    fg_diags d = {0};
    int rc = fe_doc_paste(doc, text, x_sampler, y, NULL, &d);
    free(text);
    if (rc) {
        say(why, why_size, "could not add the %s chain: %s", region, d.count ? d.items[0].msg : "paste failed");
        fg_diags_free(&d);
        return -1;
    }
    fg_diags_free(&d);
    fe_doc_set_node_pos(doc, sid, x_sampler, y);
    fe_doc_set_node_pos(doc, cid, x_curve, y);

    if (inputs_like) {
        const fe_port *ports;
        size_t np = fe_doc_inputs(doc, inputs_like, &ports);
        for (size_t k = 0; k < np; k++) {
            const char *src = fe_doc_input_source(doc, inputs_like, ports[k].id);
            char copy[FE_ID_MAX * 3];
            snprintf(copy, sizeof copy, "%s", src ? src : "");
            if (src && connect_source(doc, sid, ports[k].id, copy, why, why_size)) return -1;
        }
    } else {
        char src[FE_ID_MAX * 3];
        if (phonemes_source(doc, src, sizeof src) && connect_source(doc, sid, "phonemes", src, why, why_size))
            return -1;
    }
    return fe_doc_connect(doc, mixer, region, cid, "motion", why, why_size);
}

int fe_layout_doc_apply_preset(fe_doc *doc, const char *mixer, const char *preset, char *why, size_t why_size) {
    cJSON *tree = fe_layout_preset(preset, why, why_size);
    if (!tree) return -1;
    doc_txn x;
    if (txn_begin(&x, doc, why, why_size)) {
        cJSON_Delete(tree);
        return -1;
    }
    return txn_end(&x, set_layout(doc, mixer, tree, why, why_size));
}

/* Copy params of a node (NULL when it has none). */
static cJSON *params_copy(const fe_doc *doc, const char *node) {
    const cJSON *p = fe_doc_node_params(doc, node);
    return p ? cJSON_Duplicate(p, 1) : NULL;
}

int fe_layout_doc_split(fe_doc *doc, const char *mixer, const char *region, int axis, char *new_name, char *why,
                        size_t why_size) {
    cJSON *cur = fe_layout_doc_get(doc, mixer, why, why_size);
    if (!cur) return -1;
    char name[FG_LAYOUT_NAME_MAX];
    cJSON *next = fe_layout_split(cur, region, axis, name, why, why_size);
    cJSON_Delete(cur);
    if (!next) return -1;
    doc_txn x;
    if (txn_begin(&x, doc, why, why_size)) {
        cJSON_Delete(next);
        return -1;
    }
    /* Read the split region's chain before the edit changes the doc. */
    chain c;
    find_chain(doc, mixer, region, &c);
    char src[FE_ID_MAX * 3];
    const char *s = fe_doc_input_source(doc, mixer, region);
    snprintf(src, sizeof src, "%s", s ? s : "");
    cJSON *sp = c.has_sampler ? params_copy(doc, c.sampler) : NULL;
    cJSON *cp = c.has_curve ? params_copy(doc, c.curve) : NULL;
    int rc = set_layout(doc, mixer, next, why, why_size);
    if (rc == 0 && c.has_sampler) {
        /* A copy of the chain, so the new half looks as the region did. */
        if (!sp) sp = cJSON_CreateObject();
        rc = add_chain(doc, mixer, name, sp, cp, NULL, c.sampler, why, why_size);
    } else if (rc == 0 && src[0]) {
        rc = connect_source(doc, mixer, name, src, why, why_size);
    }
    cJSON_Delete(sp), cJSON_Delete(cp);
    if (rc == 0 && new_name) snprintf(new_name, FG_LAYOUT_NAME_MAX, "%s", name);
    return txn_end(&x, rc);
}

int fe_layout_doc_merge(fe_doc *doc, const char *mixer, const char *keep, const char *drop, char *why,
                        size_t why_size) {
    cJSON *cur = fe_layout_doc_get(doc, mixer, why, why_size);
    if (!cur) return -1;
    cJSON *next = fe_layout_merge(cur, keep, drop, why, why_size);
    cJSON_Delete(cur);
    if (!next) return -1;
    doc_txn x;
    if (txn_begin(&x, doc, why, why_size)) {
        cJSON_Delete(next);
        return -1;
    }
    int wired = fe_doc_input_source(doc, mixer, drop) != NULL;
    int rc = set_layout(doc, mixer, next, why, why_size);
    /* The port is gone with the region: drop its wire rather than leave it dangling. */
    if (rc == 0 && wired && fe_doc_disconnect(doc, mixer, drop)) {
        say(why, why_size, "could not remove the wire into %s.%s", mixer, drop);
        rc = -1;
    }
    return txn_end(&x, rc);
}

static int doc_set_number(fe_doc *doc, const char *mixer, int split, double v, int joint, char *why, size_t why_size) {
    cJSON *cur = fe_layout_doc_get(doc, mixer, why, why_size);
    if (!cur) return -1;
    cJSON *next = joint ? fe_layout_set_joint(cur, split, v, NULL, why, why_size)
                        : fe_layout_set_at(cur, split, v, NULL, why, why_size);
    cJSON_Delete(cur);
    if (!next) return -1;
    return set_layout(doc, mixer, next, why, why_size);
}

int fe_layout_doc_set_at(fe_doc *doc, const char *mixer, int split, double at, char *why, size_t why_size) {
    return doc_set_number(doc, mixer, split, at, 0, why, why_size);
}

int fe_layout_doc_set_joint(fe_doc *doc, const char *mixer, int split, double joint, char *why, size_t why_size) {
    return doc_set_number(doc, mixer, split, joint, 1, why, why_size);
}

int fe_layout_doc_rename(fe_doc *doc, const char *mixer, const char *from, const char *to, char *why, size_t why_size) {
    cJSON *cur = fe_layout_doc_get(doc, mixer, why, why_size);
    if (!cur) return -1;
    cJSON *next = fe_layout_rename(cur, from, to, why, why_size);
    cJSON_Delete(cur);
    if (!next) return -1;
    if (strcmp(from, to) == 0) return set_layout(doc, mixer, next, why, why_size);
    doc_txn x;
    if (txn_begin(&x, doc, why, why_size)) {
        cJSON_Delete(next);
        return -1;
    }
    char src[FE_ID_MAX * 3];
    const char *s = fe_doc_input_source(doc, mixer, from);
    snprintf(src, sizeof src, "%s", s ? s : "");
    int rc = set_layout(doc, mixer, next, why, why_size);
    /* The wire follows the region to its new port. */
    if (rc == 0 && src[0]) {
        rc = connect_source(doc, mixer, to, src, why, why_size);
        if (rc == 0 && fe_doc_disconnect(doc, mixer, from)) {
            say(why, why_size, "could not remove the wire into %s.%s", mixer, from);
            rc = -1;
        }
    }
    return txn_end(&x, rc);
}

static int valid_emotion(const fe_doc *doc, const char *emotion, char *why, size_t why_size) {
    const fg_node_type *st = fg_registry_find(fe_doc_registry(doc), SAMPLER_TYPE, NULL);
    if (!st) {
        say(why, why_size, "%s is not loaded", SAMPLER_TYPE);
        return -1;
    }
    for (size_t i = 0; i < st->desc->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(st->desc, i);
        if (strcmp(p->id, "emotion") || !p->enum_labels) continue;
        for (size_t k = 0; p->enum_labels[k]; k++)
            if (emotion && strcmp(emotion, p->enum_labels[k]) == 0) return 0;
        char list[256] = "";
        for (size_t k = 0; p->enum_labels[k]; k++)
            snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k ? ", " : "", p->enum_labels[k]);
        say(why, why_size, "unknown emotion \"%s\" (expected %s)", emotion ? emotion : "", list);
        return -1;
    }
    say(why, why_size, "%s has no emotion param", SAMPLER_TYPE);
    return -1;
}

int fe_layout_set_emotion(fe_doc *doc, const char *mixer, const char *region, const char *emotion, char *why,
                          size_t why_size) {
    if (valid_emotion(doc, emotion, why, why_size)) return -1;
    cJSON *cur = fe_layout_doc_get(doc, mixer, why, why_size);
    if (!cur) return -1;
    fg_layout_tree t;
    int rc = fe_layout_read(cur, &t, why, why_size);
    cJSON_Delete(cur);
    if (rc) return -1;
    if (fg_layout_region(&t, region ? region : "") < 0) {
        say(why, why_size, "mixer \"%s\" has no region \"%s\"", mixer, region ? region : "");
        return -1;
    }
    chain c;
    find_chain(doc, mixer, region, &c);
    /* Reuse the chain when changing its sampler changes only this region. */
    if (c.has_sampler && consumers(doc, c.sampler, NULL) == 1 && consumers(doc, c.curve, "motion") == 1) {
        cJSON *v = cJSON_CreateString(emotion);
        if (!v || fe_doc_set_param(doc, c.sampler, "emotion", v)) {
            say(why, why_size, "node \"%s\": could not set emotion", c.sampler);
            return -1;
        }
        return 0;
    }
    doc_txn x;
    if (txn_begin(&x, doc, why, why_size)) return -1;
    cJSON *cp = c.has_curve ? params_copy(doc, c.curve) : NULL;
    rc = add_chain(doc, mixer, region, NULL, cp, emotion, NULL, why, why_size);
    cJSON_Delete(cp);
    return txn_end(&x, rc);
}
