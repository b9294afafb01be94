/* fg_rig_glb — append a morph-weight animation to a .glb (fg_rig_glb.h). */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include "fg_rig_glb.h"

#include <cjson/cJSON.h>

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GLB_MAGIC 0x46546C67u
#define CHUNK_JSON 0x4E4F534Au
#define CHUNK_BIN 0x004E4942u

static int fail(char *err, size_t n, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    if (err && n) vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return -1;
}

static uint32_t get_u32(const unsigned char *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_u32(unsigned char *p, uint32_t v) {
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}

/* The glb's chunks: JSON text and BIN bytes (bin NULL when absent). */
typedef struct glb_parts {
    const char *json;
    size_t json_size;
    const unsigned char *bin;
    size_t bin_size;
} glb_parts;

static int split_glb(const unsigned char *s, size_t n, glb_parts *g, char *err, size_t en) {
    memset(g, 0, sizeof *g);
    if (n < 20 || get_u32(s) != GLB_MAGIC) return fail(err, en, "not a .glb (no binary glTF header)");
    if (get_u32(s + 4) != 2) return fail(err, en, "glTF container version %u, expected 2", get_u32(s + 4));
    if (get_u32(s + 8) != n) return fail(err, en, "the header says %u bytes, the file has %zu", get_u32(s + 8), n);
    size_t jl = get_u32(s + 12);
    if (get_u32(s + 16) != CHUNK_JSON || jl > n - 20)
        return fail(err, en, "the first chunk is not a JSON chunk that fits");
    g->json = (const char *)s + 20;
    g->json_size = jl;
    size_t at = 20 + jl;
    if (at + 8 <= n && get_u32(s + at + 4) == CHUNK_BIN) {
        size_t bl = get_u32(s + at);
        if (bl > n - at - 8) return fail(err, en, "the BIN chunk runs past the end of the file");
        g->bin = s + at + 8;
        g->bin_size = bl;
    }
    return 0;
}

/* Number of morph targets of nodes[node]'s mesh, or -1 with err. */
static long node_targets(const cJSON *root, int node, char *err, size_t en) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(root, "nodes");
    const cJSON *nd = cJSON_IsArray(nodes) ? cJSON_GetArrayItem(nodes, node) : NULL;
    if (node < 0 || !nd) return fail(err, en, "nodes[%d] does not exist", node);
    const cJSON *mi = cJSON_GetObjectItemCaseSensitive(nd, "mesh");
    const cJSON *meshes = cJSON_GetObjectItemCaseSensitive(root, "meshes");
    const cJSON *me = cJSON_IsNumber(mi) && cJSON_IsArray(meshes) ? cJSON_GetArrayItem(meshes, mi->valueint) : NULL;
    if (!me) return fail(err, en, "nodes[%d] has no mesh", node);
    const cJSON *prims = cJSON_GetObjectItemCaseSensitive(me, "primitives");
    const cJSON *p0 = cJSON_IsArray(prims) ? cJSON_GetArrayItem(prims, 0) : NULL;
    const cJSON *targets = p0 ? cJSON_GetObjectItemCaseSensitive(p0, "targets") : NULL;
    if (!cJSON_IsArray(targets) || cJSON_GetArraySize(targets) == 0)
        return fail(err, en, "meshes[%d] (at nodes[%d]) has no morph targets", mi->valueint, node);
    return cJSON_GetArraySize(targets);
}

static cJSON *view_json(size_t offset, size_t bytes) {
    cJSON *v = cJSON_CreateObject();
    if (v) {
        cJSON_AddNumberToObject(v, "buffer", 0);
        cJSON_AddNumberToObject(v, "byteOffset", (double)offset);
        cJSON_AddNumberToObject(v, "byteLength", (double)bytes);
    }
    return v;
}

static cJSON *accessor_json(int view, size_t count, const double *min, const double *max) {
    cJSON *a = cJSON_CreateObject();
    if (!a) return NULL;
    cJSON_AddNumberToObject(a, "bufferView", view);
    cJSON_AddNumberToObject(a, "componentType", 5126);
    cJSON_AddNumberToObject(a, "count", (double)count);
    cJSON_AddStringToObject(a, "type", "SCALAR");
    if (min) cJSON_AddItemToObject(a, "min", cJSON_CreateDoubleArray(min, 1));
    if (max) cJSON_AddItemToObject(a, "max", cJSON_CreateDoubleArray(max, 1));
    return a;
}

/* ---- Splicing the JSON text: the file's own bytes stay as they are. ---- */

/* The end of the JSON value starting at text[i] (valid JSON: cJSON parsed
 * it first), skipping strings and nesting by counting brackets. */
static size_t skip_value(const char *t, size_t n, size_t i) {
    int depth = 0;
    for (; i < n; i++) {
        char c = t[i];
        if (c == '"') {
            for (i++; i < n && t[i] != '"'; i++)
                if (t[i] == '\\') i++;
            if (depth == 0) return i + 1;
        } else if (c == '{' || c == '[') {
            depth++;
        } else if (c == '}' || c == ']') {
            if (--depth == 0) return i + 1;
            if (depth < 0) return i;
        } else if (depth == 0 && (c == ',' || c == ' ' || c == '\t' || c == '\n' || c == '\r')) {
            return i;
        }
    }
    return i;
}

static size_t skip_space(const char *t, size_t n, size_t i) {
    while (i < n && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r')) i++;
    return i;
}

/* The value of member `key` of the object spanning t[o, end): its start and
 * end, or 0 when absent. */
static int member(const char *t, size_t o, size_t end, const char *key, size_t *vs, size_t *ve) {
    size_t i = skip_space(t, end, o + 1), klen = strlen(key);
    while (i < end && t[i] == '"') {
        size_t ks = i + 1, ke = skip_value(t, end, i) - 1;
        i = skip_space(t, end, ke + 1);
        i = skip_space(t, end, i + 1); /* past ':' */
        size_t ve_ = skip_value(t, end, i);
        if (ke - ks == klen && memcmp(t + ks, key, klen) == 0) {
            *vs = i;
            *ve = ve_;
            return 1;
        }
        i = skip_space(t, end, ve_);
        if (i < end && t[i] == ',') i = skip_space(t, end, i + 1);
    }
    return 0;
}

/* An edit: replace t[at, at+del) by `ins`. */
typedef struct edit {
    size_t at, del;
    char *ins;
} edit;

/* The edit that appends `item` (JSON text) to the array spanning
 * t[vs, ve), or, when the array is absent (vs == ve == 0), adds
 * "key":[item] before the closing brace at `root_end`. */
static int append_edit(const char *t, size_t vs, size_t ve, size_t root_end, const char *key, const char *items,
                       edit *e) {
    size_t need = strlen(items) + strlen(key) + 8;
    if (!(e->ins = malloc(need))) return -1;
    e->del = 0;
    if (ve == 0) {
        size_t before = root_end - 1; /* the root's '}' (the root spans at least "{}") */
        while (before > 1 && strchr(" \t\n\r", t[before - 1])) before--;
        int empty = t[before - 1] == '{';
        snprintf(e->ins, need, "%s\"%s\":[%s]", empty ? "" : ",", key, items);
        e->at = before;
        return 0;
    }
    size_t before = ve - 1; /* the array's ']' */
    while (before > vs + 1 && strchr(" \t\n\r", t[before - 1])) before--;
    int empty = t[before - 1] == '[';
    snprintf(e->ins, need, "%s%s", empty ? "" : ",", items);
    e->at = before;
    return 0;
}

static char *print_items(cJSON *const *items, int n) {
    size_t len = 0;
    char *parts[4] = {0};
    for (int i = 0; i < n; i++) {
        if (!(parts[i] = cJSON_PrintUnformatted(items[i]))) goto fail;
        len += strlen(parts[i]) + 1;
    }
    char *out = malloc(len + 1);
    if (!out) goto fail;
    out[0] = 0;
    for (int i = 0; i < n; i++) {
        if (i) strcat(out, ",");
        strcat(out, parts[i]);
        free(parts[i]);
    }
    return out;
fail:
    for (int i = 0; i < n; i++) free(parts[i]);
    return NULL;
}

static cJSON *animation_json(const fg_rig_animation *an, int input, int output) {
    cJSON *anim = cJSON_CreateObject();
    if (!anim) return NULL;
    cJSON_AddStringToObject(anim, "name", an->name ? an->name : "facegraph");
    cJSON *channels = cJSON_AddArrayToObject(anim, "channels"), *samplers = cJSON_AddArrayToObject(anim, "samplers");
    cJSON *c = cJSON_CreateObject(), *s = cJSON_CreateObject(), *t = cJSON_CreateObject();
    if (!channels || !samplers || !c || !s || !t) {
        cJSON_Delete(anim);
        cJSON_Delete(c);
        cJSON_Delete(s);
        cJSON_Delete(t);
        return NULL;
    }
    cJSON_AddNumberToObject(c, "sampler", 0);
    cJSON_AddNumberToObject(t, "node", an->node);
    cJSON_AddStringToObject(t, "path", "weights");
    cJSON_AddItemToObject(c, "target", t);
    cJSON_AddItemToArray(channels, c);
    cJSON_AddNumberToObject(s, "input", input);
    cJSON_AddStringToObject(s, "interpolation", "LINEAR");
    cJSON_AddNumberToObject(s, "output", output);
    cJSON_AddItemToArray(samplers, s);
    return anim;
}

static int count_of(const cJSON *root, const char *key) {
    return cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(root, key));
}

/* The new JSON text: the old one with the keyframes' views, accessors and
 * animation appended and buffers[0].byteLength set to `bin_size`.
 * Returns malloc'd text or NULL with err. */
static char *spliced_json(const glb_parts *g, const cJSON *root, const fg_rig_animation *an, size_t data_at,
                          size_t bin_size, char *err, size_t en) {
    const char *t = g->json;
    size_t n = g->json_size;
    while (n > 0 && (t[n - 1] == ' ' || t[n - 1] == 0)) n--; /* the chunk's padding */
    size_t root_s = skip_space(t, n, 0), root_e = skip_value(t, n, root_s);
    if (root_s >= n || t[root_s] != '{' || root_e <= root_s + 1 || t[root_e - 1] != '}') {
        fail(err, en, "the JSON chunk is not one plain JSON object");
        return NULL;
    }
    const cJSON *bufs = cJSON_GetObjectItemCaseSensitive(root, "buffers");
    const cJSON *b0 = cJSON_GetArrayItem(bufs, 0);
    if (b0 && (cJSON_GetObjectItemCaseSensitive(b0, "uri") || !g->bin)) {
        fail(err, en, "buffers[0] is not the .glb's BIN chunk (%s): cannot add the keyframes",
             g->bin ? "it has a uri" : "the file has no BIN chunk");
        return NULL;
    }
    if (!b0 && cJSON_GetArraySize(bufs) == 0 && bufs) {
        fail(err, en, "buffers is an empty array");
        return NULL;
    }
    int v0 = count_of(root, "bufferViews"), a0 = count_of(root, "accessors");
    size_t tbytes = an->frames * 4, wbytes = an->frames * an->target_count * 4;
    double t_min = 0, t_max = (double)(float)((double)(an->frames - 1) / an->fps);
    cJSON *views[2] = {view_json(data_at, tbytes), view_json(data_at + tbytes, wbytes)};
    cJSON *accs[2] = {accessor_json(v0, an->frames, &t_min, &t_max),
                      accessor_json(v0 + 1, an->frames * an->target_count, NULL, NULL)};
    cJSON *anim = animation_json(an, a0, a0 + 1);
    char *vtext = views[0] && views[1] ? print_items(views, 2) : NULL;
    char *atext = accs[0] && accs[1] ? print_items(accs, 2) : NULL;
    char *ntext = anim ? cJSON_PrintUnformatted(anim) : NULL;
    cJSON_Delete(views[0]);
    cJSON_Delete(views[1]);
    cJSON_Delete(accs[0]);
    cJSON_Delete(accs[1]);
    cJSON_Delete(anim);
    edit e[4] = {{0}};
    int ne = 0;
    char *out = NULL;
    if (!vtext || !atext || !ntext) {
        fail(err, en, "out of memory");
        goto done;
    }
    const char *keys[3] = {"bufferViews", "accessors", "animations"};
    const char *texts[3] = {vtext, atext, ntext};
    for (int k = 0; k < 3; k++) {
        size_t vs = 0, ve = 0;
        member(t, root_s, root_e, keys[k], &vs, &ve);
        if (append_edit(t, vs, ve, root_e, keys[k], texts[k], &e[ne++])) {
            fail(err, en, "out of memory");
            goto done;
        }
    }
    size_t bs = 0, be = 0;
    if (member(t, root_s, root_e, "buffers", &bs, &be)) {
        size_t o = skip_space(t, be, bs + 1), oe = skip_value(t, be, o), ls = 0, le = 0;
        char num[32];
        snprintf(num, sizeof num, "%zu", bin_size);
        if (!(e[ne].ins = strdup(num))) {
            fail(err, en, "out of memory");
            goto done;
        }
        if (member(t, o, oe, "byteLength", &ls, &le)) {
            e[ne].at = ls;
            e[ne].del = le - ls;
        } else { /* a byteLength is required; add it anyway */
            free(e[ne].ins);
            if (!(e[ne].ins = malloc(48))) {
                fail(err, en, "out of memory");
                goto done;
            }
            snprintf(e[ne].ins, 48, "\"byteLength\":%zu%s", bin_size, t[skip_space(t, oe, o + 1)] == '}' ? "" : ",");
            e[ne].at = o + 1;
            e[ne].del = 0;
        }
        ne++;
    } else {
        size_t need = 64;
        if (!(e[ne].ins = malloc(need))) {
            fail(err, en, "out of memory");
            goto done;
        }
        snprintf(e[ne].ins, need, ",\"buffers\":[{\"byteLength\":%zu}]", bin_size);
        e[ne].at = root_e - 1;
        e[ne].del = 0;
        ne++;
    }
    /* Apply in order of position. */
    for (int i = 1; i < ne; i++)
        for (int j = i; j > 0 && e[j].at < e[j - 1].at; j--) {
            edit x = e[j];
            e[j] = e[j - 1];
            e[j - 1] = x;
        }
    size_t len = n + 1;
    for (int i = 0; i < ne; i++) len += strlen(e[i].ins);
    if (!(out = malloc(len))) {
        fail(err, en, "out of memory");
        goto done;
    }
    size_t w = 0, r = 0;
    for (int i = 0; i < ne; i++) {
        memcpy(out + w, t + r, e[i].at - r);
        w += e[i].at - r;
        size_t k = strlen(e[i].ins);
        memcpy(out + w, e[i].ins, k);
        w += k;
        r = e[i].at + e[i].del;
    }
    memcpy(out + w, t + r, n - r);
    out[w + n - r] = 0;
done:
    for (int i = 0; i < ne; i++) free(e[i].ins);
    free(vtext);
    free(atext);
    free(ntext);
    return out;
}

int fg_rig_glb_add_animation(const unsigned char *src, size_t n, const fg_rig_animation *an, unsigned char **out,
                             size_t *out_size, char *err, size_t en) {
    *out = NULL;
    *out_size = 0;
    if (!an->frames || !an->target_count || !(an->fps > 0) || !isfinite(an->fps))
        return fail(err, en, "nothing to animate (%zu frames of %zu weights at %g fps)", an->frames, an->target_count,
                    an->fps);
    for (size_t i = 0; i < an->frames * an->target_count; i++)
        if (!isfinite(an->weights[i])) return fail(err, en, "weight %zu is not finite", i);
    glb_parts g;
    if (split_glb(src, n, &g, err, en)) return -1;
    cJSON *root = cJSON_ParseWithLength(g.json, g.json_size);
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        return fail(err, en, "the JSON chunk is not a JSON object");
    }
    int rc = -1;
    char *text = NULL;
    long J = node_targets(root, an->node, err, en);
    if (J < 0) goto done;
    if ((size_t)J != an->target_count) {
        fail(err, en, "nodes[%d]'s mesh has %ld morph targets, the animation %zu", an->node, J, an->target_count);
        goto done;
    }
    const char *arrays[4] = {"bufferViews", "accessors", "animations", "buffers"};
    for (int k = 0; k < 4; k++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, arrays[k]);
        if (a && !cJSON_IsArray(a)) {
            fail(err, en, "%s is not an array", arrays[k]);
            goto done;
        }
    }
    size_t data_at = (g.bin_size + 3) & ~(size_t)3, tbytes = an->frames * 4, wbytes = an->frames * an->target_count * 4;
    size_t bin_size = data_at + tbytes + wbytes;
    if (bin_size > UINT32_MAX / 2) {
        fail(err, en, "the result would be larger than a .glb may be");
        goto done;
    }
    if (!(text = spliced_json(&g, root, an, data_at, bin_size, err, en))) goto done;
    size_t jl = strlen(text), jpad = (jl + 3) & ~(size_t)3;
    size_t total = 12 + 8 + jpad + 8 + bin_size;
    if (total > UINT32_MAX) {
        fail(err, en, "the result would be larger than a .glb may be");
        goto done;
    }
    unsigned char *o = calloc(1, total);
    if (!o) {
        fail(err, en, "out of memory");
        goto done;
    }
    put_u32(o, GLB_MAGIC);
    put_u32(o + 4, 2);
    put_u32(o + 8, (uint32_t)total);
    put_u32(o + 12, (uint32_t)jpad);
    put_u32(o + 16, CHUNK_JSON);
    memcpy(o + 20, text, jl);
    memset(o + 20 + jl, ' ', jpad - jl);
    unsigned char *b = o + 20 + jpad;
    put_u32(b, (uint32_t)bin_size);
    put_u32(b + 4, CHUNK_BIN);
    b += 8;
    if (g.bin_size) memcpy(b, g.bin, g.bin_size);
    for (size_t f = 0; f < an->frames; f++) {
        float t = (float)((double)f / an->fps);
        memcpy(b + data_at + 4 * f, &t, 4);
    }
    memcpy(b + data_at + tbytes, an->weights, wbytes);
    *out = o;
    *out_size = total;
    rc = 0;
done:
    free(text);
    cJSON_Delete(root);
    return rc;
}
