#define _GNU_SOURCE
#include "fg_registry.h"
#include "fg_error.h"

#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef FG_INSTALL_PLUGIN_DIR
#define FG_INSTALL_PLUGIN_DIR "/usr/local/lib/facegraph/plugins"
#endif

/* Names the CLI uses itself: a plugin command may not shadow them. */
static const char *const builtin_commands[] = {
    "run", "validate", "plugins", "inspect", "check-plugin", "help", "version", NULL};

struct fg_registry {
    fg_plugin **plugins;
    size_t plugin_count, plugin_cap;
    fg_node_type *types;
    size_t type_count, type_cap;
    fg_refusal *refusals;
    size_t refusal_count, refusal_cap;
    char **seen; /* real paths of files already tried */
    size_t seen_count, seen_cap;
    int keep_loaded; /* fg_registry_free leaves the libraries mapped */
};

static int grow(void **arr, size_t *cap, size_t count, size_t elem) {
    if (count < *cap) return 0;
    size_t nc = *cap ? *cap * 2 : 8;
    void *n = realloc(*arr, nc * elem);
    if (!n) return -1;
    *arr = n;
    *cap = nc;
    return 0;
}

fg_registry *fg_registry_new(void) { return calloc(1, sizeof(fg_registry)); }

void fg_registry_keep_loaded(fg_registry *r) { r->keep_loaded = 1; }

void fg_registry_free(fg_registry *r) {
    if (!r) return;
    for (size_t i = 0; i < r->type_count; i++) free(r->types[i].full_id);
    for (size_t i = 0; i < r->plugin_count; i++) {
        fg_plugin *p = r->plugins[i];
        if (p->handle && !r->keep_loaded) dlclose(p->handle);
        free(p->file);
        free(p->dir);
        free(p);
    }
    for (size_t i = 0; i < r->refusal_count; i++) {
        free(r->refusals[i].file);
        free(r->refusals[i].reason);
    }
    for (size_t i = 0; i < r->seen_count; i++) free(r->seen[i]);
    free(r->plugins);
    free(r->types);
    free(r->refusals);
    free(r->seen);
    free(r);
}

int fg_is_ident(const char *s) {
    if (!s || !(*s >= 'a' && *s <= 'z')) return 0;
    for (s++; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || *s == '_')) return 0;
    return 1;
}

int fg_is_type_id(const char *s) {
    if (!s || !*s) return 0;
    for (;;) {
        const char *dot = strchr(s, '.');
        size_t n = dot ? (size_t)(dot - s) : strlen(s);
        if (n == 0 || !(*s >= 'a' && *s <= 'z')) return 0;
        for (size_t k = 1; k < n; k++)
            if (!((s[k] >= 'a' && s[k] <= 'z') || (s[k] >= '0' && s[k] <= '9') || s[k] == '_')) return 0;
        if (!dot) return 1;
        s = dot + 1;
    }
}

static const void *stride_at(const void *base, size_t i, size_t min_size) {
    const uint32_t size = *(const uint32_t *)base;
    return (const char *)base + i * (size >= min_size ? size : min_size);
}

const fg_param_desc *fg_desc_param(const fg_node_desc *d, size_t i) {
    return stride_at(d->params, i, sizeof(fg_param_desc));
}
const fg_port_desc *fg_port_at(const fg_port_desc *a, size_t i) {
    return stride_at(a, i, sizeof(fg_port_desc));
}
const fg_port_desc *fg_desc_input(const fg_node_desc *d, size_t i) { return fg_port_at(d->inputs, i); }
const fg_port_desc *fg_desc_output(const fg_node_desc *d, size_t i) { return fg_port_at(d->outputs, i); }

static int refuse(fg_registry *r, const char *file, char *reason, const char **out) {
    if (!reason) reason = fg_strdup("refused (out of memory)");
    if (grow((void **)&r->refusals, &r->refusal_cap, r->refusal_count, sizeof *r->refusals) == 0) {
        r->refusals[r->refusal_count].file = fg_strdup(file);
        r->refusals[r->refusal_count].reason = reason;
        if (out) *out = reason;
        r->refusal_count++;
    } else {
        free(reason);
        if (out) *out = "out of memory";
    }
    return -1;
}

static int valid_type(int t, int input) {
    if (t > FG_TYPE_NONE && t < FG_TYPE_COUNT_) return 1;
    return input && t == FG_TYPE_ANY;
}

/* Check one port array; returns a reason or NULL. */
static char *check_ports(const char *node, const char *kind, size_t n, const fg_port_desc *a, int input) {
    if (n && !a) return fg_strfmt("node %s: %s_count is %zu but %s is NULL", node, kind, n, kind);
    if (n && a[0].struct_size < sizeof(fg_port_desc))
        return fg_strfmt("node %s: %s: struct_size %u is smaller than fg_port_desc (%zu)", node, kind,
                         a[0].struct_size, sizeof(fg_port_desc));
    for (size_t i = 0; i < n; i++) {
        const fg_port_desc *p = fg_port_at(a, i);
        if (!fg_is_ident(p->id))
            return fg_strfmt("node %s: %s[%zu]: malformed port id \"%s\" (expected [a-z][a-z0-9_]*)", node,
                             kind, i, p->id ? p->id : "(null)");
        if (!valid_type(p->type, input))
            return fg_strfmt("node %s: %s %s: unknown buffer type %d", node, kind, p->id, p->type);
        for (size_t j = 0; j < i; j++)
            if (strcmp(fg_port_at(a, j)->id, p->id) == 0)
                return fg_strfmt("node %s: duplicate %s port \"%s\"", node, kind, p->id);
    }
    return NULL;
}

static char *check_node(const fg_node_desc *d, size_t idx) {
    if (!d) return fg_strfmt("nodes[%zu] is NULL", idx);
    if (d->struct_size < sizeof(fg_node_desc))
        return fg_strfmt("nodes[%zu]: struct_size %u is smaller than fg_node_desc (%zu)", idx, d->struct_size,
                         sizeof(fg_node_desc));
    if (!fg_is_type_id(d->id))
        return fg_strfmt("nodes[%zu]: malformed node type id \"%s\" (expected lowercase dotted, e.g. fg.viseme.spline)",
                         idx, d->id ? d->id : "(null)");
    if (d->version_major < 1) return fg_strfmt("node %s: version_major must be >= 1", d->id);
    if (!d->process) return fg_strfmt("node %s: process is NULL", d->id);
    if (d->param_count && !d->params) return fg_strfmt("node %s: param_count is %zu but params is NULL", d->id, d->param_count);
    if (d->param_count && d->params[0].struct_size < sizeof(fg_param_desc))
        return fg_strfmt("node %s: params: struct_size %u is smaller than fg_param_desc (%zu)", d->id,
                         d->params[0].struct_size, sizeof(fg_param_desc));
    for (size_t i = 0; i < d->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(d, i);
        if (!fg_is_ident(p->id))
            return fg_strfmt("node %s: params[%zu]: malformed param id \"%s\" (expected [a-z][a-z0-9_]*)", d->id, i,
                             p->id ? p->id : "(null)");
        if (p->type < FG_PARAM_BOOL || p->type > FG_PARAM_LAYOUT)
            return fg_strfmt("node %s: param %s: unknown param type %d", d->id, p->id, p->type);
        if (p->type == FG_PARAM_ENUM && (!p->enum_labels || !p->enum_labels[0]))
            return fg_strfmt("node %s: param %s: enum without labels", d->id, p->id);
        if (!p->required && !p->default_json)
            return fg_strfmt("node %s: param %s: no default and not required", d->id, p->id);
        for (size_t j = 0; j < i; j++)
            if (strcmp(fg_desc_param(d, j)->id, p->id) == 0)
                return fg_strfmt("node %s: duplicate param \"%s\"", d->id, p->id);
    }
    char *why = check_ports(d->id, "inputs", d->input_count, d->inputs, 1);
    if (!why) why = check_ports(d->id, "outputs", d->output_count, d->outputs, 0);
    return why;
}

static const fg_node_type *find_exact(const fg_registry *r, const char *id, uint32_t major) {
    for (size_t i = 0; i < r->type_count; i++)
        if (r->types[i].desc->version_major == major && strcmp(r->types[i].desc->id, id) == 0)
            return &r->types[i];
    return NULL;
}

/* Everything a plugin declares must be usable before any of it is. */
static char *check_entry(const fg_registry *r, const fg_plugin_entry *e) {
    if (e->struct_size < sizeof(fg_plugin_entry))
        return fg_strfmt("entry struct_size %u is smaller than fg_plugin_entry (%zu)", e->struct_size,
                         sizeof(fg_plugin_entry));
    if (e->abi_major != FG_ABI_MAJOR)
        return fg_strfmt("built for ABI %u (this host speaks ABI %d)", e->abi_major, FG_ABI_MAJOR);
    if (!fg_is_type_id(e->id)) return fg_strfmt("malformed plugin id \"%s\"", e->id ? e->id : "(null)");
    if (e->node_count && !e->nodes) return fg_strfmt("node_count is %zu but nodes is NULL", e->node_count);
    if (e->command_count && !e->commands)
        return fg_strfmt("command_count is %zu but commands is NULL", e->command_count);
    for (size_t i = 0; i < e->node_count; i++) {
        char *why = check_node(e->nodes[i], i);
        if (why) return why;
        const fg_node_desc *d = e->nodes[i];
        for (size_t j = 0; j < i; j++)
            if (e->nodes[j]->version_major == d->version_major && strcmp(e->nodes[j]->id, d->id) == 0)
                return fg_strfmt("node type %s/%u declared twice", d->id, d->version_major);
        const fg_node_type *old = find_exact(r, d->id, d->version_major);
        if (old)
            return fg_strfmt("duplicate node type %s/%u: already provided by %s", d->id, d->version_major,
                             old->plugin->file);
    }
    for (size_t i = 0; i < e->command_count; i++) {
        const fg_command_desc *c = e->commands[i];
        if (!c || c->struct_size < sizeof(fg_command_desc) || !c->main)
            return fg_strfmt("commands[%zu]: NULL, too small or without main", i);
        if (!fg_is_ident(c->name)) return fg_strfmt("commands[%zu]: malformed command name", i);
        for (const char *const *b = builtin_commands; *b; b++)
            if (strcmp(*b, c->name) == 0) return fg_strfmt("command \"%s\" would shadow a built-in command", c->name);
        const fg_plugin *owner;
        if (fg_registry_command(r, c->name, &owner))
            return fg_strfmt("duplicate command \"%s\": already provided by %s", c->name, owner->file);
    }
    return NULL;
}

int fg_registry_load_file(fg_registry *r, const char *path, const char **reason) {
    char real[PATH_MAX];
    if (!realpath(path, real)) return refuse(r, path, fg_strfmt("cannot load: file not found"), reason);
    for (size_t i = 0; i < r->seen_count; i++)
        if (strcmp(r->seen[i], real) == 0) return 0;
    if (grow((void **)&r->seen, &r->seen_cap, r->seen_count, sizeof *r->seen) == 0)
        if ((r->seen[r->seen_count] = fg_strdup(real))) r->seen_count++;

    dlerror();
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        return refuse(r, path, fg_strfmt("cannot load: %s", e ? e : "unknown dlopen error"), reason);
    }
    const fg_plugin_entry *e = dlsym(h, FG_PLUGIN_ENTRY_SYMBOL);
    if (!e) {
        /* Tell an ABI mismatch apart from a library that is no plugin. */
        for (int v = 2; v <= 9; v++) {
            char sym[32];
            snprintf(sym, sizeof sym, "facegraph_plugin_v%d", v);
            if (dlsym(h, sym)) {
                dlclose(h);
                return refuse(r, path, fg_strfmt("built for ABI %d (no %s; this host speaks ABI %d)", v,
                                                 FG_PLUGIN_ENTRY_SYMBOL, FG_ABI_MAJOR), reason);
            }
        }
        dlclose(h);
        return refuse(r, path, fg_strfmt("not a facegraph plugin: no %s symbol", FG_PLUGIN_ENTRY_SYMBOL), reason);
    }
    char *why = check_entry(r, e);
    if (why) {
        dlclose(h);
        return refuse(r, path, why, reason);
    }
    fg_plugin *p = calloc(1, sizeof *p);
    if (!p || grow((void **)&r->plugins, &r->plugin_cap, r->plugin_count, sizeof *r->plugins)) goto oom;
    p->file = fg_strdup(path);
    char *slash = strrchr(real, '/');
    p->dir = slash ? fg_strfmt("%.*s", (int)(slash - real), real) : fg_strdup(".");
    p->handle = h;
    p->entry = e;
    if (!p->file || !p->dir) goto oom;
    for (size_t i = 0; i < e->node_count; i++) {
        if (grow((void **)&r->types, &r->type_cap, r->type_count, sizeof *r->types)) goto oom_types;
        fg_node_type *t = &r->types[r->type_count];
        t->desc = e->nodes[i];
        t->plugin = p;
        t->full_id = fg_strfmt("%s/%u", t->desc->id, t->desc->version_major);
        if (!t->full_id) goto oom_types;
        r->type_count++;
    }
    r->plugins[r->plugin_count++] = p;
    return 0;
oom_types:
    while (r->type_count && r->types[r->type_count - 1].plugin == p) free(r->types[--r->type_count].full_id);
oom:
    if (p) { free(p->file); free(p->dir); free(p); }
    dlclose(h);
    return refuse(r, path, fg_strfmt("out of memory"), reason);
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

void fg_registry_load_dir(fg_registry *r, const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *de;
    while ((de = readdir(d))) {
        size_t len = strlen(de->d_name);
        if (len < 4 || strcmp(de->d_name + len - 3, ".so") != 0 || de->d_name[0] == '.') continue;
        if (grow((void **)&names, &cap, n, sizeof *names)) break;
        if ((names[n] = fg_strdup(de->d_name))) n++;
    }
    closedir(d);
    if (n) qsort(names, n, sizeof *names, cmp_str); /* same order on every machine */
    for (size_t i = 0; i < n; i++) {
        char *path = fg_strfmt("%s/%s", dir, names[i]);
        if (path) fg_registry_load_file(r, path, NULL);
        free(path);
        free(names[i]);
    }
    free(names);
}

size_t fg_registry_search_dirs(char **dirs, size_t max) {
    size_t n = 0;
    const char *env = getenv("FACEGRAPH_PLUGIN_PATH");
    if (env) {
        const char *s = env;
        while (*s && n < max) {
            const char *c = strchr(s, ':');
            size_t len = c ? (size_t)(c - s) : strlen(s);
            if (len) dirs[n++] = fg_strfmt("%.*s", (int)len, s);
            if (!c) break;
            s = c + 1;
        }
    }
    if (n < max) dirs[n++] = fg_strdup(FG_INSTALL_PLUGIN_DIR);
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0 && n < max) {
        exe[len] = 0;
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = 0;
            char *rel = fg_strfmt("%s/../lib/facegraph/plugins", exe);
            char real[PATH_MAX];
            if (rel && realpath(rel, real)) {
                dirs[n++] = fg_strdup(real);
                free(rel);
            } else {
                dirs[n++] = rel;
            }
        }
    }
    return n;
}

void fg_registry_load_default(fg_registry *r) {
    char *dirs[64];
    size_t n = fg_registry_search_dirs(dirs, 64);
    for (size_t i = 0; i < n; i++) {
        if (dirs[i]) fg_registry_load_dir(r, dirs[i]);
        free(dirs[i]);
    }
}

size_t fg_registry_plugin_count(const fg_registry *r) { return r->plugin_count; }
const fg_plugin *fg_registry_plugin(const fg_registry *r, size_t i) { return r->plugins[i]; }
size_t fg_registry_type_count(const fg_registry *r) { return r->type_count; }
const fg_node_type *fg_registry_type(const fg_registry *r, size_t i) { return &r->types[i]; }
size_t fg_registry_refusal_count(const fg_registry *r) { return r->refusal_count; }
const fg_refusal *fg_registry_refusal(const fg_registry *r, size_t i) { return &r->refusals[i]; }

const fg_node_type *fg_registry_find(const fg_registry *r, const char *type, char **why) {
    if (why) *why = NULL;
    if (!type) return NULL;
    const char *slash = strchr(type, '/');
    size_t idlen = slash ? (size_t)(slash - type) : strlen(type);
    char id[256];
    long major = -1;
    int ok = idlen > 0 && idlen < sizeof id;
    if (ok) {
        memcpy(id, type, idlen);
        id[idlen] = 0;
        ok = fg_is_type_id(id);
    }
    if (ok && slash) {
        char *end;
        const char *num = slash + 1;
        major = (*num >= '1' && *num <= '9') ? strtol(num, &end, 10) : -1;
        ok = major > 0 && major < 1000000 && *end == 0;
    }
    if (!ok) {
        if (why) *why = fg_strfmt("malformed node type \"%s\" (expected an id like \"fg.viseme.spline\" or \"fg.viseme.spline/1\")", type);
        return NULL;
    }
    const fg_node_type *best = NULL;
    for (size_t i = 0; i < r->type_count; i++) {
        const fg_node_type *t = &r->types[i];
        if (strcmp(t->desc->id, id) != 0) continue;
        if (major > 0 ? t->desc->version_major == (uint32_t)major
                      : (!best || t->desc->version_major > best->desc->version_major))
            best = t;
    }
    if (best || !why) return best;
    /* Say which versions exist, or suggest a near name. */
    char have[256] = "";
    for (size_t i = 0; i < r->type_count; i++)
        if (strcmp(r->types[i].desc->id, id) == 0 && strlen(have) + strlen(r->types[i].full_id) + 3 < sizeof have) {
            if (*have) strcat(have, ", ");
            strcat(have, r->types[i].full_id);
        }
    if (*have)
        *why = fg_strfmt("unknown node type \"%s\" (loaded: %s)", type, have);
    else
        *why = fg_strfmt("unknown node type \"%s\" (see `facegraph plugins`)", type);
    return NULL;
}

const fg_command_desc *fg_registry_command(const fg_registry *r, const char *name, const fg_plugin **owner) {
    for (size_t i = 0; i < r->plugin_count; i++) {
        const fg_plugin_entry *e = r->plugins[i]->entry;
        for (size_t c = 0; c < e->command_count; c++)
            if (strcmp(e->commands[c]->name, name) == 0) {
                if (owner) *owner = r->plugins[i];
                return e->commands[c];
            }
    }
    return NULL;
}

size_t fg_registry_command_count(const fg_registry *r) {
    size_t n = 0;
    for (size_t i = 0; i < r->plugin_count; i++) n += r->plugins[i]->entry->command_count;
    return n;
}

const fg_command_desc *fg_registry_command_at(const fg_registry *r, size_t k, const fg_plugin **owner) {
    for (size_t i = 0; i < r->plugin_count; i++) {
        const fg_plugin_entry *e = r->plugins[i]->entry;
        if (k < e->command_count) {
            if (owner) *owner = r->plugins[i];
            return e->commands[k];
        }
        k -= e->command_count;
    }
    return NULL;
}
