#include "fg_layout.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *const fg_layout_presets[] = {
    "left_right", "upper_lower", "left_middle_right", "upper_middle_lower", "left_upperright_lowerright",
    "quadrants",  NULL};

/* Preset trees.  Heights come from the capture layout's face coordinates:
 * eyes at y ≈ 0.68, nose tip ≈ 0.51, mouth ≈ 0.29 — so upper/lower splits
 * between nose and eyes (eyes above, mouth below, as in the paper's Fig. 6)
 * and the three-way split keeps nose and cheeks in the middle. */
static const char *const preset_json[] = {
    "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,\"a\":\"right\",\"b\":\"left\"}",
    "{\"split\":\"y\",\"at\":0.55,\"joint\":0.1,\"a\":\"lower\",\"b\":\"upper\"}",
    "{\"split\":\"x\",\"at\":0.38,\"joint\":0.08,\"a\":\"right\","
    "\"b\":{\"split\":\"x\",\"at\":0.62,\"joint\":0.08,\"a\":\"middle\",\"b\":\"left\"}}",
    "{\"split\":\"y\",\"at\":0.42,\"joint\":0.08,\"a\":\"lower\","
    "\"b\":{\"split\":\"y\",\"at\":0.6,\"joint\":0.08,\"a\":\"middle\",\"b\":\"upper\"}}",
    "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,"
    "\"a\":{\"split\":\"y\",\"at\":0.55,\"joint\":0.1,\"a\":\"lower_right\",\"b\":\"upper_right\"},"
    "\"b\":\"left\"}",
    "{\"split\":\"x\",\"at\":0.5,\"joint\":0.1,"
    "\"a\":{\"split\":\"y\",\"at\":0.55,\"joint\":0.1,\"a\":\"lower_right\",\"b\":\"upper_right\"},"
    "\"b\":{\"split\":\"y\",\"at\":0.55,\"joint\":0.1,\"a\":\"lower_left\",\"b\":\"upper_left\"}}",
};

typedef struct parse_ctx {
    fg_layout_tree *t;
    char *path;
    size_t path_size;
    char *msg;
    size_t msg_size;
} parse_ctx;

static int fail(parse_ctx *c, const char *where, const char *fmt, ...) {
    if (c->path && c->path_size) snprintf(c->path, c->path_size, "%s", where);
    if (c->msg && c->msg_size) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(c->msg, c->msg_size, fmt, ap);
        va_end(ap);
    }
    return FG_EINVAL;
}

static int valid_name(const char *s) {
    size_t n = strlen(s);
    if (n == 0 || n >= FG_LAYOUT_NAME_MAX || !(s[0] >= 'a' && s[0] <= 'z')) return 0;
    for (size_t i = 1; i < n; i++)
        if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_')) return 0;
    return strcmp(s, "mesh") != 0;
}

/* core[axis] = [lo, hi]: where this subtree's ancestors give weight 1. */
static int parse_node(parse_ctx *c, const cJSON *j, const char *where, double core[2][2], int depth, int *index) {
    fg_layout_tree *t = c->t;
    if (depth > 8) return fail(c, where, "layout nested too deeply (more than 8 levels)");
    if (cJSON_IsString(j)) {
        const char *name = j->valuestring;
        if (!valid_name(name))
            return fail(c, where,
                        "invalid region name \"%s\": expected [a-z][a-z0-9_]* (at most %d bytes, not \"mesh\")", name,
                        FG_LAYOUT_NAME_MAX - 1);
        if (fg_layout_region(t, name) >= 0)
            return fail(c, where, "region \"%s\" appears twice (regions may not overlap)", name);
        if (t->region_count >= FG_LAYOUT_MAX_REGIONS || t->node_count >= FG_LAYOUT_MAX_NODES)
            return fail(c, where, "too many regions (at most %d)", FG_LAYOUT_MAX_REGIONS);
        int n = (int)t->node_count++;
        fg_layout_node *nd = &t->nodes[n];
        nd->kind = FG_LAYOUT_LEAF;
        nd->at = nd->joint = 0;
        nd->a = nd->b = -1;
        nd->region = (int)t->region_count;
        snprintf(t->region_names[t->region_count++], FG_LAYOUT_NAME_MAX, "%s", name);
        *index = n;
        return FG_OK;
    }
    if (!cJSON_IsObject(j))
        return fail(c, where,
                    "expected a region name (string) or a split object {\"split\", \"at\", \"joint\", \"a\", \"b\"}");
    char sub[256];
    for (const cJSON *k = j->child; k; k = k->next) {
        if (strcmp(k->string, "split") && strcmp(k->string, "at") && strcmp(k->string, "joint") &&
            strcmp(k->string, "a") && strcmp(k->string, "b")) {
            snprintf(sub, sizeof sub, "%s.%s", where, k->string);
            return fail(c, sub, "unknown key \"%s\" (expected split, at, joint, a, b)", k->string);
        }
    }
    const cJSON *split = cJSON_GetObjectItemCaseSensitive(j, "split");
    snprintf(sub, sizeof sub, "%s.split", where);
    if (!split) return fail(c, sub, "missing \"split\" (\"x\" or \"y\")");
    if (!cJSON_IsString(split) || (strcmp(split->valuestring, "x") && strcmp(split->valuestring, "y")))
        return fail(c, sub, "split axis must be \"x\" or \"y\"");
    int axis = split->valuestring[0] == 'x' ? 0 : 1;
    const cJSON *at = cJSON_GetObjectItemCaseSensitive(j, "at");
    snprintf(sub, sizeof sub, "%s.at", where);
    if (!at) return fail(c, sub, "missing \"at\" (a number in (0, 1))");
    if (!cJSON_IsNumber(at) || !isfinite(at->valuedouble))
        return fail(c, sub, "\"at\" must be a finite number in (0, 1)");
    double a_at = at->valuedouble;
    if (!(a_at > 0 && a_at < 1)) return fail(c, sub, "\"at\" is %g, outside (0, 1)", a_at);
    if (!(a_at > core[axis][0] && a_at < core[axis][1]))
        return fail(c, sub, "\"at\" is %g, outside the region it splits (%s from %g to %g)", a_at, axis ? "y" : "x",
                    core[axis][0], core[axis][1]);
    double joint = FG_LAYOUT_DEFAULT_JOINT;
    const cJSON *jj = cJSON_GetObjectItemCaseSensitive(j, "joint");
    snprintf(sub, sizeof sub, "%s.joint", where);
    if (jj) {
        if (!cJSON_IsNumber(jj) || !isfinite(jj->valuedouble))
            return fail(c, sub, "\"joint\" must be a finite number > 0");
        joint = jj->valuedouble;
        if (!(joint > 0)) return fail(c, sub, "\"joint\" is %g; it must be > 0", joint);
    }
    double s = a_at - joint / 2, e = a_at + joint / 2;
    if (!(s > core[axis][0] && e < core[axis][1]))
        return fail(c, sub, "joint %g is wider than the region it splits: [%g, %g] must lie inside %s (%g, %g)", joint,
                    s, e, axis ? "y" : "x", core[axis][0], core[axis][1]);
    if (t->node_count >= FG_LAYOUT_MAX_NODES) return fail(c, where, "too many splits");
    int n = (int)t->node_count++;
    t->nodes[n].kind = axis ? FG_LAYOUT_SPLIT_Y : FG_LAYOUT_SPLIT_X;
    t->nodes[n].at = (float)a_at;
    t->nodes[n].joint = (float)joint;
    t->nodes[n].region = -1;
    for (int side = 0; side < 2; side++) {
        const char *key = side ? "b" : "a";
        const cJSON *ch = cJSON_GetObjectItemCaseSensitive(j, key);
        snprintf(sub, sizeof sub, "%s.%s", where, key);
        if (!ch) return fail(c, sub, "missing \"%s\" (a region name or a split)", key);
        double cc[2][2] = {{core[0][0], core[0][1]}, {core[1][0], core[1][1]}};
        if (side) cc[axis][0] = e;
        else cc[axis][1] = s;
        int child = -1;
        int rc = parse_node(c, ch, sub, cc, depth + 1, &child);
        if (rc) return rc;
        if (side) t->nodes[n].b = child;
        else t->nodes[n].a = child;
    }
    *index = n;
    return FG_OK;
}

int fg_layout_parse(const char *json_text, const char *base, fg_layout_tree *out, char *path, size_t path_size,
                    char *msg, size_t msg_size) {
    parse_ctx c = {out, path, path_size, msg, msg_size};
    memset(out, 0, sizeof *out);
    if (!base) base = "layout";
    if (!json_text) return fail(&c, base, "no layout given");
    cJSON *j = cJSON_Parse(json_text);
    if (!j) return fail(&c, base, "layout is not valid JSON");
    cJSON *tree = NULL;
    int rc = FG_OK;
    if (cJSON_IsString(j)) {
        int found = -1;
        for (int i = 0; fg_layout_presets[i]; i++)
            if (strcmp(j->valuestring, fg_layout_presets[i]) == 0) found = i;
        if (found < 0) {
            rc = fail(&c, base,
                      "unknown layout preset \"%s\" (expected left_right, upper_lower, left_middle_right, "
                      "upper_middle_lower, left_upperright_lowerright, quadrants, or a split object)",
                      j->valuestring);
            goto done;
        }
        tree = cJSON_Parse(preset_json[found]);
        if (!tree) {
            rc = fail(&c, base, "out of memory");
            goto done;
        }
    }
    double core[2][2] = {{0, 1}, {0, 1}};
    int root = -1;
    rc = parse_node(&c, tree ? tree : j, base, core, 0, &root);
    if (rc == FG_OK && out->region_count < 2) rc = fail(&c, base, "a layout needs at least one split (two regions)");
    if (rc != FG_OK) memset(out, 0, sizeof *out);
done:
    cJSON_Delete(tree);
    cJSON_Delete(j);
    return rc;
}

static void weights_rec(const fg_layout_tree *t, int n, double x, double y, double w_in, float *w) {
    const fg_layout_node *nd = &t->nodes[n];
    if (nd->kind == FG_LAYOUT_LEAF) {
        w[nd->region] = (float)w_in;
        return;
    }
    double v = nd->kind == FG_LAYOUT_SPLIT_X ? x : y;
    double s = (double)nd->at - (double)nd->joint / 2, e = (double)nd->at + (double)nd->joint / 2;
    /* eq. (5): w = (x_end - x) / (x_end - x_start) for the a side. */
    double wa = v <= s ? 1.0 : v >= e ? 0.0 : (e - v) / (e - s);
    weights_rec(t, nd->a, x, y, w_in * wa, w);
    weights_rec(t, nd->b, x, y, w_in * (1.0 - wa), w);
}

void fg_layout_weights(const fg_layout_tree *t, double x, double y, float *w) {
    if (t->node_count == 0) return;
    weights_rec(t, 0, x, y, 1.0, w);
}

int fg_layout_region(const fg_layout_tree *t, const char *name) {
    for (size_t r = 0; r < t->region_count; r++)
        if (strcmp(t->region_names[r], name) == 0) return (int)r;
    return -1;
}
