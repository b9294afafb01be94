#define _POSIX_C_SOURCE 200809L
#include "fg_graph.h"
#include "fg_files.h"
#include "fg_suggest.h"
#include "fg_fs.h"
#include "fg_host.h"
#include "fg_json_pos.h"

#include <errno.h>
#include <facegraph/fg_file.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Largest graph file read.  A graph is small (the biggest shipped one is a
 * few KB; 1 MiB holds a curve of ~150,000 keys); the bound keeps hostile
 * input from costing seconds and hundreds of MB to index. */
#define FG_GRAPH_MAX_BYTES (1u << 20)

typedef struct override {
    char *path;     /* JSON path whose value (and below) was edited        */
    char *origin;   /* e.g. "--set lips.fps=abc", or NULL                  */
    char *base_dir; /* PATH values there are relative to this              */
    char *raw;      /* the value as the user typed it (--set), or NULL     */
} override;

struct fg_graph {
    char *name; /* file as given, or NULL                              */
    char *dir;  /* absolute                                            */
    char *text; /* source text, kept for "got" excerpts                */
    size_t text_len;
    cJSON *doc;
    fg_jpos pos;
    override *ovr;
    size_t ovr_count, ovr_cap;
};

static char *cwd_dup(void) {
    char *c = getcwd(NULL, 0);
    return c ? c : fg_strdup("/");
}

static fg_graph *graph_alloc(const char *name, const char *dir) {
    fg_graph *g = calloc(1, sizeof *g);
    if (!g) return NULL;
    g->name = name ? fg_strdup(name) : NULL;
    char *cwd = cwd_dup();
    g->dir = fg_path_join_normalize(cwd, dir ? dir : ".");
    free(cwd);
    return g;
}

fg_graph *fg_graph_load_text(const char *name, const char *dir, const char *text, size_t len, fg_diags *d) {
    fg_graph *g = graph_alloc(name, dir);
    if (!g) return NULL;
    g->text = malloc(len + 1);
    if (!g->text) goto oom;
    memcpy(g->text, text, len);
    g->text[len] = 0;
    g->text_len = len;
    int line = 0, col = 0;
    char err[200];
    if (fg_jpos_build(&g->pos, g->text, len, &line, &col, err, sizeof err)) {
        fg_diags_add(d, name, line, col, NULL, "malformed JSON: %s", err);
        fg_graph_free(g);
        return NULL;
    }
    const char *end = NULL;
    g->doc = cJSON_ParseWithLengthOpts(g->text, len, &end, 0);
    if (!g->doc) {
        /* The position index accepted it, so this is a cJSON limit. */
        fg_diags_add(d, name, 1, 1, NULL, "malformed JSON: cJSON could not parse it (near byte %ld)",
                     end ? (long)(end - g->text) : -1L);
        fg_graph_free(g);
        return NULL;
    }
    return g;
oom:
    fg_diags_add(d, name, 0, 0, NULL, "out of memory");
    fg_graph_free(g);
    return NULL;
}

fg_graph *fg_graph_load_file(const char *path, fg_diags *d) {
    const char *why = NULL;
    FILE *f = fg_file_fopen_read(path, &why);
    if (!f) {
        fg_diags_add(d, path, 0, 0, NULL, "cannot open graph file: %s", why);
        return NULL;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            cap = cap ? cap * 2 : 8192;
            if (cap > FG_GRAPH_MAX_BYTES + 1) cap = FG_GRAPH_MAX_BYTES + 1;
            char *nb = realloc(buf, cap);
            if (!nb) break;
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0 || n > FG_GRAPH_MAX_BYTES) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad || !buf || n > FG_GRAPH_MAX_BYTES) {
        fg_diags_add(d, path, 0, 0, NULL, bad ? "cannot read graph file" : "graph file is larger than %u MiB",
                     FG_GRAPH_MAX_BYTES >> 20);
        free(buf);
        return NULL;
    }
    const char *slash = strrchr(path, '/');
    char *dir = slash ? fg_strfmt("%.*s", (int)(slash - path + (slash == path)), path) : fg_strdup(".");
    fg_graph *g = fg_graph_load_text(path, dir, buf, n, d);
    free(dir);
    free(buf);
    return g;
}

fg_graph *fg_graph_new(void) {
    fg_graph *g = graph_alloc(NULL, NULL);
    if (!g) return NULL;
    g->doc = cJSON_CreateObject();
    if (!g->doc || !cJSON_AddNumberToObject(g->doc, "facegraph", FG_GRAPH_FORMAT) ||
        !cJSON_AddObjectToObject(g->doc, "nodes")) {
        fg_graph_free(g);
        return NULL;
    }
    return g;
}

void fg_graph_free(fg_graph *g) {
    if (!g) return;
    for (size_t i = 0; i < g->ovr_count; i++) {
        free(g->ovr[i].path);
        free(g->ovr[i].origin);
        free(g->ovr[i].base_dir);
        free(g->ovr[i].raw);
    }
    free(g->ovr);
    fg_jpos_free(&g->pos);
    cJSON_Delete(g->doc);
    free(g->text);
    free(g->name);
    free(g->dir);
    free(g);
}

const char *fg_graph_name(const fg_graph *g) { return g->name; }
const char *fg_graph_dir(const fg_graph *g) { return g->dir; }
const cJSON *fg_graph_json(const fg_graph *g) { return g->doc; }

/* The override covering path (the deepest one), or NULL. */
static const override *override_of(const fg_graph *g, const char *path) {
    const override *best = NULL;
    for (size_t i = 0; i < g->ovr_count; i++) {
        size_t n = strlen(g->ovr[i].path);
        if (strncmp(path, g->ovr[i].path, n) == 0 && (path[n] == 0 || path[n] == '.' || path[n] == '['))
            if (!best || n > strlen(best->path)) best = &g->ovr[i];
    }
    return best;
}

static int add_override(fg_graph *g, const char *path, const char *origin, const char *base_dir) {
    /* The editor sets the same value many times (a slider drag): one
     * entry per edited path keeps lookups short. */
    for (size_t i = 0; !origin && !base_dir && i < g->ovr_count; i++)
        if (!g->ovr[i].origin && !g->ovr[i].base_dir && strcmp(g->ovr[i].path, path) == 0) return 0;
    if (g->ovr_count == g->ovr_cap) {
        size_t cap = g->ovr_cap ? g->ovr_cap * 2 : 8;
        override *n = realloc(g->ovr, cap * sizeof *n);
        if (!n) return -1;
        g->ovr = n;
        g->ovr_cap = cap;
    }
    override *o = &g->ovr[g->ovr_count++];
    o->path = fg_strdup(path);
    o->origin = origin ? fg_strdup(origin) : NULL;
    o->base_dir = base_dir ? fg_strdup(base_dir) : NULL;
    o->raw = NULL;
    return 0;
}

void fg_graph_diag(const fg_graph *g, fg_diags *d, const char *path, int at_key, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    const override *o = override_of(g, path);
    if (o) {
        fg_diags_vadd(d, o->origin ? o->origin : g->name, 0, 0, path, fmt, ap);
    } else {
        const fg_jpos_entry *e = g->pos.count ? fg_jpos_nearest(&g->pos, path) : NULL;
        int line = 0, col = 0;
        if (e) {
            int exact = strcmp(e->path, path) == 0 || fg_jpos_find(&g->pos, path) == e;
            if (at_key && exact && e->key_line) {
                line = e->key_line;
                col = e->key_col;
            } else {
                line = e->line;
                col = e->col;
            }
        }
        fg_diags_vadd(d, g->name, line, col, path, fmt, ap);
    }
    va_end(ap);
}

char *fg_graph_got(const fg_graph *g, const char *path, const cJSON *item) {
    enum { MAX = 48 };
    const override *o = override_of(g, path);
    const fg_jpos_entry *e = o ? NULL : fg_jpos_find(&g->pos, path);
    char *raw = NULL;
    if (o && o->raw && strcmp(o->path, path) == 0) {
        /* Quote it as typed: a JSON print would show 1e400 as null. */
        raw = cJSON_IsString(item) ? fg_strfmt("\"%s\"", o->raw) : fg_strdup(o->raw);
    } else if (e && e->end > e->start) {
        raw = fg_strfmt("%.*s", (int)(e->end - e->start), g->text + e->start);
    } else if (item) {
        char *p = cJSON_PrintUnformatted(item);
        raw = fg_strdup(p);
        cJSON_free(p);
    }
    if (!raw) return fg_strdup("?");
    /* One line, bounded, so a huge value does not flood the terminal. */
    for (char *s = raw; *s; s++)
        if (*s == '\n' || *s == '\r' || *s == '\t') *s = ' ';
    if (strlen(raw) > MAX) {
        int cut = MAX - 4;
        while (cut > 0 && ((unsigned char)raw[cut] & 0xC0) == 0x80) cut--; /* whole characters */
        char *t = fg_strfmt("%.*s...%s", cut, raw, raw[0] == '"' ? "\"" : "");
        free(raw);
        return t;
    }
    return raw;
}

const char *fg_graph_base_dir(const fg_graph *g, const char *path) {
    const override *o = override_of(g, path);
    return o && o->base_dir ? o->base_dir : g->dir;
}

size_t fg_graph_dup_count(const fg_graph *g) { return g->pos.dup_count; }

void fg_graph_dup(const fg_graph *g, size_t i, const char **path, int *line, int *col, int *first_line,
                  int *first_col) {
    const fg_jpos_dup *d = &g->pos.dups[i];
    *path = d->path;
    *line = d->line;
    *col = d->col;
    *first_line = d->first_line;
    *first_col = d->first_col;
}

/* ---- edits ------------------------------------------------------- */

static cJSON *node_obj(const fg_graph *g, const char *node) {
    cJSON *nodes = cJSON_GetObjectItemCaseSensitive(g->doc, "nodes");
    return cJSON_IsObject(nodes) ? cJSON_GetObjectItemCaseSensitive(nodes, node) : NULL;
}

static cJSON *child_obj(cJSON *parent, const char *key) {
    cJSON *c = cJSON_GetObjectItemCaseSensitive(parent, key);
    if (c && !cJSON_IsObject(c)) return NULL;
    if (!c) c = cJSON_AddObjectToObject(parent, key);
    return c;
}

/* "no node X in the graph", with the node id nearest to X if one is close. */
static void no_node(const fg_graph *g, const char *where, const char *node, fg_diags *d) {
    fg_nearest near;
    fg_nearest_init(&near, node);
    cJSON *nodes = cJSON_GetObjectItemCaseSensitive(g->doc, "nodes");
    const cJSON *it;
    if (cJSON_IsObject(nodes)) cJSON_ArrayForEach(it, nodes) fg_nearest_offer(&near, it->string);
    if (fg_nearest_get(&near))
        fg_diags_add(d, where, 0, 0, NULL, "no node \"%s\" in the graph (did you mean \"%s\"?)", node,
                     fg_nearest_get(&near));
    else fg_diags_add(d, where, 0, 0, NULL, "no node \"%s\" in the graph", node);
}

int fg_graph_set_param(fg_graph *g, const char *node, const char *param, cJSON *value, const char *origin,
                       fg_diags *d) {
    cJSON *n = node_obj(g, node);
    const char *where = origin ? origin : g->name;
    if (!cJSON_IsObject(n)) {
        no_node(g, where, node, d);
        cJSON_Delete(value);
        return -1;
    }
    cJSON *params = child_obj(n, "params");
    if (!params) {
        fg_diags_add(d, where, 0, 0, NULL, "nodes.%s.params is not an object", node);
        cJSON_Delete(value);
        return -1;
    }
    char *path = fg_strfmt("nodes.%s.params.%s", node, param);
    char *cwd = cwd_dup();
    add_override(g, path ? path : "", origin, origin ? cwd : NULL);
    free(cwd);
    free(path);
    if (cJSON_GetObjectItemCaseSensitive(params, param)) cJSON_ReplaceItemInObjectCaseSensitive(params, param, value);
    else cJSON_AddItemToObject(params, param, value);
    return 0;
}

int fg_graph_unset_param(fg_graph *g, const char *node, const char *param) {
    cJSON *params = cJSON_GetObjectItemCaseSensitive(node_obj(g, node), "params");
    if (!cJSON_IsObject(params) || !cJSON_GetObjectItemCaseSensitive(params, param)) return -1;
    cJSON_DeleteItemFromObjectCaseSensitive(params, param);
    char *path = fg_strfmt("nodes.%s.params.%s", node, param);
    add_override(g, path ? path : "", NULL, NULL);
    free(path);
    return 0;
}

/* The param descriptor a node's type declares, if the type is loaded. */
static const fg_param_desc *find_param(const fg_graph *g, const fg_registry *r, const char *node, const char *param) {
    cJSON *n = node_obj(g, node);
    cJSON *type = n ? cJSON_GetObjectItemCaseSensitive(n, "type") : NULL;
    if (!r || !cJSON_IsString(type)) return NULL;
    const fg_node_type *t = fg_registry_find(r, type->valuestring, NULL);
    if (!t) return NULL;
    for (size_t i = 0; i < t->desc->param_count; i++)
        if (strcmp(fg_desc_param(t->desc, i)->id, param) == 0) return fg_desc_param(t->desc, i);
    return NULL;
}

int fg_graph_apply_set(fg_graph *g, const fg_registry *r, const char *assignment, fg_diags *d) {
    char *origin = fg_strfmt("--set %s", assignment);
    const char *eq = strchr(assignment, '=');
    const char *dot = strchr(assignment, '.');
    if (!origin || !eq || !dot || dot > eq || dot == assignment || dot + 1 == eq) {
        fg_diags_add(d, origin ? origin : "--set", 0, 0, NULL, "expected node.param=value");
        free(origin);
        return -1;
    }
    char *node = fg_strfmt("%.*s", (int)(dot - assignment), assignment);
    char *param = fg_strfmt("%.*s", (int)(eq - dot - 1), dot + 1);
    const char *text = eq + 1;
    const fg_param_desc *pd = node && param ? find_param(g, r, node, param) : NULL;
    int textual = pd && (pd->type == FG_PARAM_STRING || pd->type == FG_PARAM_PATH || pd->type == FG_PARAM_OUTPUT ||
                         pd->type == FG_PARAM_ENUM);
    cJSON *value = NULL;
    if (!textual || text[0] == '"') value = cJSON_Parse(text); /* JSON if it reads as JSON */
    if (textual && value && !cJSON_IsString(value)) {
        cJSON_Delete(value);
        value = NULL;
    }
    if (!value) value = cJSON_CreateString(text);
    int rc = node && param && value ? fg_graph_set_param(g, node, param, value, origin, d) : -1;
    if (rc == 0 && g->ovr_count) g->ovr[g->ovr_count - 1].raw = fg_strdup(text);
    free(node);
    free(param);
    free(origin);
    return rc;
}

int fg_graph_add_node(fg_graph *g, const char *id, const char *type, fg_diags *d) {
    cJSON *nodes = child_obj(g->doc, "nodes");
    if (!nodes || cJSON_GetObjectItemCaseSensitive(nodes, id)) {
        fg_diags_add(d, g->name, 0, 0, NULL, "node \"%s\" already exists", id);
        return -1;
    }
    cJSON *n = cJSON_CreateObject();
    if (!n || !cJSON_AddStringToObject(n, "type", type)) {
        cJSON_Delete(n);
        return -1;
    }
    cJSON_AddItemToObject(nodes, id, n);
    char *path = fg_strfmt("nodes.%s", id);
    add_override(g, path ? path : "", NULL, NULL);
    free(path);
    return 0;
}

int fg_graph_remove_node(fg_graph *g, const char *id) {
    cJSON *nodes = cJSON_GetObjectItemCaseSensitive(g->doc, "nodes");
    if (!cJSON_IsObject(nodes) || !cJSON_GetObjectItemCaseSensitive(nodes, id)) return -1;
    cJSON_DeleteItemFromObjectCaseSensitive(nodes, id);
    size_t n = strlen(id);
    cJSON *node;
    cJSON_ArrayForEach(node, nodes) {
        cJSON *inputs = cJSON_GetObjectItemCaseSensitive(node, "inputs");
        if (!cJSON_IsObject(inputs)) continue;
        for (cJSON *in = inputs->child, *next; in; in = next) {
            next = in->next;
            if (cJSON_IsString(in) && strncmp(in->valuestring, id, n) == 0 && in->valuestring[n] == '.')
                cJSON_DeleteItemFromObjectCaseSensitive(inputs, in->string);
        }
    }
    return 0;
}

int fg_graph_connect(fg_graph *g, const char *node, const char *port, const char *src, fg_diags *d) {
    cJSON *n = node_obj(g, node);
    if (!cJSON_IsObject(n)) {
        no_node(g, g->name, node, d);
        return -1;
    }
    cJSON *inputs = child_obj(n, "inputs");
    if (!inputs) {
        fg_diags_add(d, g->name, 0, 0, NULL, "nodes.%s.inputs is not an object", node);
        return -1;
    }
    cJSON_DeleteItemFromObjectCaseSensitive(inputs, port);
    if (src && !cJSON_AddStringToObject(inputs, port, src)) return -1;
    char *path = fg_strfmt("nodes.%s.inputs.%s", node, port);
    add_override(g, path ? path : "", NULL, NULL);
    free(path);
    return 0;
}

cJSON *fg_graph_ui(fg_graph *g) { return child_obj(g->doc, "ui"); }

char *fg_graph_to_text(const fg_graph *g) {
    char *s = cJSON_Print(g->doc);
    if (!s) return NULL;
    char *t = fg_strfmt("%s\n", s);
    cJSON_free(s);
    return t;
}

int fg_graph_save(const fg_graph *g, const char *path, fg_diags *d) {
    char *text = fg_graph_to_text(g);
    const char *slash = strrchr(path, '/');
    char *dir = slash ? fg_strfmt("%.*s", (int)(slash - path), path) : fg_strdup(".");
    const char *name = slash ? slash + 1 : path;
    int dfd = -1, fd = -1, ok = 0;
    char *tmp = NULL;
    if (!text || !dir) {
        errno = ENOMEM;
    } else if ((dfd = open(*dir ? dir : "/", O_RDONLY | O_DIRECTORY | O_CLOEXEC)) >= 0 &&
               (fd = fg_files_temp_create(dfd, name, 0666, &tmp)) >= 0) {
        /* The graph is the user's work: on disk before it replaces the old one. */
        ok = fg_files_write_all(fd, text, strlen(text)) == 0 && fsync(fd) == 0;
        int e = errno;
        if (close(fd) != 0 && ok) {
            ok = 0;
            e = errno;
        }
        if (ok && renameat(dfd, tmp, dfd, name) != 0) {
            ok = 0;
            e = errno;
        }
        if (!ok) unlinkat(dfd, tmp, 0);
        errno = e;
    }
    if (!ok) fg_diags_add(d, path, 0, 0, NULL, "cannot write graph: %s", strerror(errno));
    if (dfd >= 0) close(dfd);
    free(text);
    free(dir);
    free(tmp);
    return ok ? 0 : -1;
}
