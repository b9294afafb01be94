#define _GNU_SOURCE
#include "fg_registry.h"
#include "fg_clock.h"
#include "fg_desc_check.h"
#include "fg_suggest.h"
#include "fg_error.h"
#include "fg_hash.h"
#include "fg_host.h"
#include "fg_plugin_index.h"
#include "fg_plugin_probe.h"
#include "fg_crash_guard.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifndef FG_INSTALL_PLUGIN_DIR
#define FG_INSTALL_PLUGIN_DIR "/usr/local/lib/facegraph/plugins"
#endif
#ifndef FG_VERSION
#define FG_VERSION "0.0.0"
#endif

/* Bump when the checks below change what they accept or how they word a
 * refusal: an index written under other rules is then ignored. */
#define FG_REGISTRY_RULES 2
/* Plugin files a dir scan reads in child processes at the same time. */
#define PROBES_AT_ONCE 4
/* Entries kept in the index for files outside the current search path
 * (other build trees, other FACEGRAPH_PLUGIN_PATHs), at most. */
#define FG_INDEX_MAX_ENTRIES 256

/* Names the CLI uses itself: a plugin command may not shadow them. */
static const char *const builtin_commands[] = {"run",          "validate", "plugins", "inspect",
                                               "check-plugin", "help",     "version", NULL};

/* A loaded plugin and the node types it owns (stable addresses: plans keep
 * pointers to them while more plugins load). */
typedef struct loaded_plugin {
    fg_plugin pub; /* first: a fg_plugin * is a loaded_plugin * */
    fg_node_type *types;
    size_t type_count;
    size_t ord; /* position of its file in the scan */
} loaded_plugin;

enum { PF_PENDING, PF_LOADED, PF_REFUSED };

/* Every plugin file the registry has considered, in search order. */
typedef struct pfile {
    char *path;           /* as found (dir/name): what messages show */
    fg_index_entry facts; /* facts.file is the real path */
    int state;
    int cacheable; /* facts belong in the index (not a dlopen failure) */
    loaded_plugin *plugin;
    uint64_t load_identity; /* taken before its last dlopen (fg_plugin) */
    int load_unsettled;
} pfile;

struct fg_registry {
    pfile **files;
    size_t file_count, file_cap;
    fg_plugin **plugins; /* loaded, in file order */
    size_t plugin_count, plugin_cap;
    fg_node_type **types; /* of the loaded plugins, in file order */
    size_t type_count, type_cap;
    fg_refusal *refusals;
    size_t refusal_count, refusal_cap;
    /* Refusals withdrawn (reopen_claims): kept, since load_file lent out
     * their reasons for the registry's lifetime. */
    fg_refusal *withdrawn;
    size_t withdrawn_count, withdrawn_cap;
    int keep_loaded;       /* fg_registry_free leaves the libraries mapped */
    char *index_path;      /* NULL: no index, every file is opened */
    fg_plugin_index index; /* as read at the scan */
    int index_dirty;
    fg_registry_stats stats;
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
    for (size_t i = 0; i < r->plugin_count; i++) {
        loaded_plugin *p = (loaded_plugin *)r->plugins[i];
        if (p->pub.handle && !r->keep_loaded) dlclose(p->pub.handle);
        for (size_t t = 0; t < p->type_count; t++) free(p->types[t].full_id);
        free(p->types);
        free(p->pub.file);
        free(p->pub.dir);
        free(p);
    }
    for (size_t i = 0; i < r->file_count; i++) {
        free(r->files[i]->path);
        fg_index_entry_clear(&r->files[i]->facts);
        free(r->files[i]);
    }
    for (size_t i = 0; i < r->refusal_count; i++) {
        free(r->refusals[i].file);
        free(r->refusals[i].reason);
    }
    for (size_t i = 0; i < r->withdrawn_count; i++) {
        free(r->withdrawn[i].file);
        free(r->withdrawn[i].reason);
    }
    free(r->withdrawn);
    fg_plugin_index_free(&r->index);
    free(r->index_path);
    free(r->files);
    free(r->plugins);
    free(r->types);
    free(r->refusals);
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
const fg_port_desc *fg_port_at(const fg_port_desc *a, size_t i) { return stride_at(a, i, sizeof(fg_port_desc)); }
const fg_port_desc *fg_desc_input(const fg_node_desc *d, size_t i) { return fg_port_at(d->inputs, i); }
const fg_port_desc *fg_desc_output(const fg_node_desc *d, size_t i) { return fg_port_at(d->outputs, i); }

/* Record a refusal (takes reason).  Out of memory, nothing is recorded
 * (a refusal never has a NULL file or reason: lookups strcmp them). */
static int refuse(fg_registry *r, const char *file, char *reason, const char **out) {
    char *f = reason ? fg_strdup(file) : NULL;
    if (f && grow((void **)&r->refusals, &r->refusal_cap, r->refusal_count, sizeof *r->refusals) == 0) {
        r->refusals[r->refusal_count].file = f;
        r->refusals[r->refusal_count].reason = reason;
        if (out) *out = reason;
        r->refusal_count++;
    } else {
        free(f);
        free(reason);
        if (out) *out = "refused (out of memory)";
    }
    return -1;
}

/* ---- what a file declares by itself --------------------------------- */

/* A descriptor sink that keeps the first REFUSE as the reason and stops. */
static int first_refusal(void *user, fg_desc_level level, const char *subject, const char *message) {
    char **reason = user;
    if (level != FG_DESC_REFUSE) return 0;
    if (!subject) *reason = fg_strdup(message);
    else if (strncmp(subject, "nodes[", 6) == 0) *reason = fg_strfmt("%s: %s", subject, message);
    else *reason = fg_strfmt("node %s: %s", subject, message);
    if (!*reason) *reason = fg_strdup("out of memory");
    return 1;
}

/* The checks that depend on the file alone (fg_desc_check.h), in the
 * order a load runs them.  Fills f->types and f->commands with what passed
 * before the first failure, f->refused with that failure. */
static void self_check(const fg_plugin_entry *e, fg_index_entry *f) {
    fg_desc_sink sink = {first_refusal, &f->refused};
    if (fg_desc_check_entry(e, &sink) != 0) {
        if (!f->refused) f->refused = fg_strdup("out of memory");
        return;
    }
    f->plugin = fg_strdup(e->id);
    for (size_t i = 0; i < e->node_count; i++) {
        if (fg_desc_check_node(e, i, &sink) != 0) {
            if (!f->refused) f->refused = fg_strdup("out of memory");
            return;
        }
        const fg_node_desc *d = e->nodes[i];
        char *full = fg_strfmt("%s/%u", d->id, d->version_major);
        if (!full || fg_index_list_add(&f->types, &f->type_count, full)) {
            free(full);
            f->refused = fg_strdup("out of memory");
            return;
        }
        free(full);
    }
    for (size_t i = 0; i < e->command_count; i++) {
        if (fg_desc_check_command(e, i, &sink) != 0) {
            if (!f->refused) f->refused = fg_strdup("out of memory");
            return;
        }
        const fg_command_desc *c = e->commands[i];
        for (const char *const *b = builtin_commands; *b; b++)
            if (strcmp(*b, c->name) == 0) {
                f->refused = fg_strfmt("command \"%s\" would shadow a built-in command", c->name);
                return;
            }
        if (fg_index_list_add(&f->commands, &f->command_count, c->name)) {
            f->refused = fg_strdup("out of memory");
            return;
        }
    }
}

/* dlopen a file and check it by itself.  Returns the handle when the file
 * passed (the caller still checks it against the other files), else NULL
 * with f->refused set.  *cacheable is 0 when the library did not load: the
 * cause may lie outside the file (a missing dependency), so the next start
 * tries again. */
static void *load_checked(const char *shown, const char *path, fg_index_entry *f, int *cacheable,
                          const fg_plugin_entry **entry) {
    *entry = NULL;
    fg_plugin_call outer = fg_plugin_call_enter_load(shown); /* its constructors run now */
    dlerror();
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        f->refused = fg_strfmt("cannot load: %s", e ? e : "unknown dlopen error");
        *cacheable = 0;
        fg_plugin_call_leave(outer);
        return NULL;
    }
    const fg_plugin_entry *e = dlsym(h, FG_PLUGIN_ENTRY_SYMBOL);
    if (!e) {
        /* Tell an ABI mismatch apart from a library that is no plugin. */
        for (int v = 2; v <= 9 && !f->refused; v++) {
            char sym[32];
            snprintf(sym, sizeof sym, "facegraph_plugin_v%d", v);
            if (dlsym(h, sym))
                f->refused = fg_strfmt("built for ABI %d (no %s; this host speaks ABI %d)", v, FG_PLUGIN_ENTRY_SYMBOL,
                                       FG_ABI_MAJOR);
        }
        if (!f->refused) f->refused = fg_strfmt("not a facegraph plugin: no %s symbol", FG_PLUGIN_ENTRY_SYMBOL);
    } else {
        self_check(e, f);
    }
    if (f->refused) {
        dlclose(h);
        h = NULL;
    } else {
        *entry = e;
    }
    fg_plugin_call_leave(outer);
    return h;
}

/* What the probe child runs (fg_plugin_probe.h): the child exits next, so
 * the library stays mapped. */
static void probe_read(const char *path, fg_index_entry *f, int *cacheable) {
    const fg_plugin_entry *e;
    load_checked(path, path, f, cacheable, &e);
}

char *fg_registry_probe_file(const char *path) {
    fg_index_entry f = {0};
    int cacheable;
    char *why = NULL;
    if (fg_plugin_probe(path, probe_read, &f, &cacheable)) why = fg_strdup(f.refused ? f.refused : "cannot probe");
    fg_index_entry_clear(&f);
    return why;
}

/* Take the identity of the file about to be read: a file changed within
 * the clock's resolution may change again unseen, so its facts stay out
 * of the index. */
static void take_load_identity(pfile *pf, const char *path, int *cacheable) {
    fg_hasher hs;
    fg_hash_init(&hs);
    pf->load_unsettled = fg_hash_file_identity(&hs, path);
    pf->load_identity = fg_hash_final(&hs);
    if (pf->load_unsettled) *cacheable = 0;
}

/* dlopen a file in this process and check it by itself (load_checked),
 * noting what the code about to be mapped was loaded from. */
static void *open_and_check(fg_registry *r, pfile *pf, const char *path, fg_index_entry *f, int *cacheable,
                            const fg_plugin_entry **entry, double *ms) {
    *cacheable = 1;
    take_load_identity(pf, path, cacheable);
    double t0 = 1e3 * fg_clock_mono();
    void *h = load_checked(pf->path, path, f, cacheable, entry);
    *ms = 1e3 * fg_clock_mono() - t0;
    r->stats.opened++;
    return h;
}

/* Forget what a file declares, keeping which file it is. */
static void clear_facts(fg_index_entry *f) {
    fg_index_entry keep = {.file = f->file, .id = f->id};
    f->file = NULL;
    fg_index_entry_clear(f);
    *f = keep;
}

/* Read a new or changed file's facts in a child process: a file whose
 * constructor crashes, hangs or exits is refused for that, and the
 * runner goes on.  *started is a probe of it already running (a dir
 * scan starts several at once), or NULL; it is used up.  Returns 0 when
 * the file may be opened here. */
static int probe_file(fg_registry *r, pfile *pf, const char *path, fg_probe **started) {
    int cacheable = 1;
    take_load_identity(pf, path, &cacheable);
    int probe_cacheable;
    fg_probe *p = *started ? *started : fg_plugin_probe_start(path, probe_read);
    *started = NULL;
    int rc = fg_plugin_probe_finish(p, &pf->facts, &probe_cacheable);
    r->stats.probed++;
    pf->cacheable = cacheable && probe_cacheable;
    return rc == 0 && !pf->facts.refused ? 0 : -1;
}

/* ---- a file against the others -------------------------------------- */

static int in_list(char **list, size_t n, const char *s) {
    for (size_t i = 0; i < n; i++)
        if (strcmp(list[i], s) == 0) return 1;
    return 0;
}

/* The first file other than self in use (loaded, or left for its first
 * use) that declares s. */
static const pfile *provider(const fg_registry *r, const pfile *self, const char *s, int command) {
    for (size_t i = 0; i < r->file_count; i++) {
        const pfile *o = r->files[i];
        if (o == self || o->state == PF_REFUSED) continue;
        if (command ? in_list(o->facts.commands, o->facts.command_count, s)
                    : in_list(o->facts.types, o->facts.type_count, s))
            return o;
    }
    return NULL;
}

/* Why f cannot be used beside the files already in use (or its own
 * reason); NULL if it can.  Same order and wording as loading it. */
static char *conflicts(const fg_registry *r, const pfile *self) {
    const fg_index_entry *f = &self->facts;
    for (size_t i = 0; i < f->type_count; i++) {
        const pfile *o = provider(r, self, f->types[i], 0);
        if (o) return fg_strfmt("duplicate node type %s: already provided by %s", f->types[i], o->path);
    }
    for (size_t i = 0; i < f->command_count; i++) {
        const pfile *o = provider(r, self, f->commands[i], 1);
        if (o) return fg_strfmt("duplicate command \"%s\": already provided by %s", f->commands[i], o->path);
    }
    return f->refused ? fg_strdup(f->refused) : NULL;
}

static void rebuild_types(fg_registry *r) {
    r->type_count = 0;
    for (size_t i = 0; i < r->plugin_count; i++) {
        loaded_plugin *p = (loaded_plugin *)r->plugins[i];
        for (size_t t = 0; t < p->type_count; t++) {
            if (grow((void **)&r->types, &r->type_cap, r->type_count, sizeof *r->types)) return;
            r->types[r->type_count++] = &p->types[t];
        }
    }
}

/* Make a checked, opened file a loaded plugin, in file order. */
static int add_loaded(fg_registry *r, pfile *pf, size_t ord, void *h, const fg_plugin_entry *e, double ms) {
    loaded_plugin *p = calloc(1, sizeof *p);
    if (!p || grow((void **)&r->plugins, &r->plugin_cap, r->plugin_count, sizeof *r->plugins)) goto oom;
    const char *real = pf->facts.file;
    const char *slash = strrchr(real, '/');
    p->pub.file = fg_strdup(pf->path);
    p->pub.dir = slash ? fg_strfmt("%.*s", (int)(slash - real), real) : fg_strdup(".");
    p->pub.handle = h;
    p->pub.entry = e;
    p->pub.open_ms = ms;
    p->pub.load_identity = pf->load_identity;
    p->pub.load_unsettled = pf->load_unsettled;
    p->ord = ord;
    p->types = calloc(e->node_count ? e->node_count : 1, sizeof *p->types);
    if (!p->pub.file || !p->pub.dir || !p->types) goto oom;
    for (size_t i = 0; i < e->node_count; i++) {
        fg_node_type *t = &p->types[p->type_count];
        t->desc = e->nodes[i];
        t->plugin = &p->pub;
        if (!(t->full_id = fg_strfmt("%s/%u", t->desc->id, t->desc->version_major))) goto oom;
        p->type_count++;
    }
    size_t at = r->plugin_count;
    while (at > 0 && ((loaded_plugin *)r->plugins[at - 1])->ord > ord) at--;
    memmove(r->plugins + at + 1, r->plugins + at, (r->plugin_count - at) * sizeof *r->plugins);
    r->plugins[at] = &p->pub;
    r->plugin_count++;
    pf->plugin = p;
    pf->state = PF_LOADED;
    rebuild_types(r);
    return 0;
oom:
    if (p) {
        for (size_t t = 0; t < p->type_count; t++) free(p->types[t].full_id);
        free(p->types);
        free(p->pub.file);
        free(p->pub.dir);
        free(p);
    }
    dlclose(h);
    pf->state = PF_REFUSED;
    return refuse(r, pf->path, fg_strdup("out of memory"), NULL);
}

/* Decide about a file whose facts are known: refuse it, load it (when it
 * was opened) or leave it for its first use. */
static int settle(fg_registry *r, pfile *pf, size_t ord, void *h, const fg_plugin_entry *e, double ms,
                  const char **reason) {
    char *why = conflicts(r, pf);
    if (why) {
        pf->state = PF_REFUSED;
        if (h) dlclose(h);
        return refuse(r, pf->path, why, reason);
    }
    if (h) return add_loaded(r, pf, ord, h, e, ms);
    pf->state = PF_PENDING;
    return 0;
}

static size_t ord_of(const fg_registry *r, const pfile *pf) {
    for (size_t i = 0; i < r->file_count; i++)
        if (r->files[i] == pf) return i;
    return r->file_count;
}

/* ---- the index file ------------------------------------------------- */

static const char *host_key(void) {
    static char key[256];
    if (!key[0])
        snprintf(key, sizeof key, "facegraph %s; abi %d.%d; rules %d; sizes %zu %zu %zu %zu %zu; types %d; params %d",
                 FG_VERSION, FG_ABI_MAJOR, FG_ABI_MINOR, FG_REGISTRY_RULES, sizeof(fg_plugin_entry),
                 sizeof(fg_node_desc), sizeof(fg_param_desc), sizeof(fg_port_desc), sizeof(fg_command_desc),
                 (int)FG_TYPE_COUNT_, (int)FG_PARAM_LIST);
    return key;
}

/* Write what this registry knows, plus the entries read for files outside
 * its search path that are still there unchanged. */
static void save_index(fg_registry *r) {
    if (!r->index_path || !r->index_dirty) return;
    fg_plugin_index out = {0};
    int bad = 0;
    for (size_t i = 0; !bad && i < r->file_count; i++)
        if (r->files[i]->cacheable) bad = fg_plugin_index_add(&out, &r->files[i]->facts);
    for (size_t i = 0; !bad && i < r->index.count && out.count < FG_INDEX_MAX_ENTRIES; i++) {
        const fg_index_entry *e = &r->index.entries[i];
        fg_file_id now;
        if (fg_plugin_index_find(&out, e->file) || fg_file_id_of(e->file, &now) || !fg_file_id_equal(&now, &e->id))
            continue;
        bad = fg_plugin_index_add(&out, e);
    }
    if (!bad && fg_plugin_index_write(&out, r->index_path, host_key()) == 0) r->stats.index_writes++;
    r->index_dirty = 0;
    fg_plugin_index_free(&out);
}

char *fg_registry_index_path(void) {
    char *dir = fg_host_cache_dir_path();
    char *p = dir ? fg_strfmt("%s/plugin-index-2.json", dir) : NULL;
    free(dir);
    return p;
}

/* ---- loading -------------------------------------------------------- */

static void load_pending(fg_registry *r, pfile *pf);

/* The index describes the file at real path, as it is now. */
static int indexed_unchanged(const fg_registry *r, const char *real) {
    fg_file_id id;
    const fg_index_entry *known = r->index_path ? fg_plugin_index_find(&r->index, real) : NULL;
    return known && fg_file_id_of(real, &id) == 0 && fg_file_id_equal(&known->id, &id);
}

static int seen_file(const fg_registry *r, const char *real) {
    for (size_t i = 0; i < r->file_count; i++)
        if (strcmp(r->files[i]->facts.file, real) == 0) return 1;
    return 0;
}

/* by_name: fg_registry_load_file (load it now, even if a scan left it for
 * later); else a dir scan.  *started: a probe of the file already
 * running, or NULL; used up when the file needs it. */
static int is_regular_file(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int consider(fg_registry *r, const char *path, const char *known_real, const char **reason, int by_name,
                    fg_probe **started) {
    char buf[PATH_MAX];
    const char *real = known_real;
    if (!real && !(real = realpath(path, buf)))
        return refuse(r, path, fg_strfmt("cannot load: file not found"), reason);
    /* dlopen of a FIFO waits for a writer forever; a device or folder is
     * no plugin either. */
    if (!is_regular_file(real)) return refuse(r, path, fg_strfmt("cannot load: not a regular file"), reason);
    for (size_t i = 0; i < r->file_count; i++) {
        pfile *seen = r->files[i];
        if (strcmp(seen->facts.file, real) != 0) continue;
        if (seen->state != PF_PENDING || !by_name) return 0; /* one entry per file */
        load_pending(r, seen);
        if (seen->state == PF_LOADED) return 0;
        if (reason) *reason = "refused (out of memory)"; /* unless a refusal is recorded */
        for (size_t k = r->refusal_count; reason && k-- > 0;)
            if (strcmp(r->refusals[k].file, seen->path) == 0) {
                *reason = r->refusals[k].reason;
                break;
            }
        return -1;
    }
    pfile *pf = calloc(1, sizeof *pf);
    if (!pf || grow((void **)&r->files, &r->file_cap, r->file_count, sizeof *r->files) ||
        !(pf->path = fg_strdup(path)) || !(pf->facts.file = fg_strdup(real))) {
        if (pf) {
            free(pf->path);
            free(pf);
        }
        return refuse(r, path, fg_strfmt("out of memory"), reason);
    }
    size_t ord = r->file_count;
    r->files[r->file_count++] = pf;
    r->stats.files++;
    int have_id = fg_file_id_of(real, &pf->facts.id) == 0;
    const fg_index_entry *known = r->index_path && have_id ? fg_plugin_index_find(&r->index, real) : NULL;
    /* Described by the index, unchanged: no dlopen now.  (If copying the
     * entry fails, the file is opened as if new.) */
    fg_index_entry copy;
    if (known && fg_file_id_equal(&known->id, &pf->facts.id) && fg_index_entry_copy(&copy, known) == 0) {
        fg_index_entry_clear(&pf->facts);
        pf->facts = copy;
        pf->cacheable = 1;
        r->stats.from_index++;
        return settle(r, pf, ord, NULL, NULL, 0, reason);
    }
    /* New or changed: read in a child first.  That is all a scan needs
     * (the file is opened here on first use, as an indexed one, or at the
     * end of a scan without an index); a file asked for by name opens now. */
    int usable = probe_file(r, pf, path, started) == 0;
    if (!have_id) pf->cacheable = 0;
    if (pf->cacheable && r->index_path) r->index_dirty = 1;
    if (!usable || !by_name) return settle(r, pf, ord, NULL, NULL, 0, reason);
    const fg_plugin_entry *e;
    double ms;
    clear_facts(&pf->facts); /* this process reads them again */
    void *h = open_and_check(r, pf, path, &pf->facts, &pf->cacheable, &e, &ms);
    if (!have_id) pf->cacheable = 0;
    if (pf->cacheable && r->index_path) r->index_dirty = 1;
    return settle(r, pf, ord, h, e, ms, reason);
}

/* A file the scan left for its first use turned out unusable, so its
 * types and commands are free again: a file refused only because it
 * declared one of them first (no reason of its own) is left for its
 * first use instead, as it would have loaded had every file been opened
 * at the scan.  Files already loaded keep what they have: a file that
 * also clashes with one of them stays refused. */
static void reopen_claims(fg_registry *r) {
    for (size_t i = 0; i < r->file_count; i++) {
        pfile *o = r->files[i];
        if (o->state != PF_REFUSED || o->facts.refused || o->plugin) continue;
        char *why = conflicts(r, o);
        if (why) {
            free(why);
            continue;
        }
        size_t need = r->withdrawn_count + r->refusal_count;
        if (need > r->withdrawn_cap) { /* room first: out of memory, it stays refused */
            fg_refusal *n = realloc(r->withdrawn, need * sizeof *n);
            if (!n) continue;
            r->withdrawn = n;
            r->withdrawn_cap = need;
        }
        size_t keep = 0;
        for (size_t k = 0; k < r->refusal_count; k++) {
            if (strcmp(r->refusals[k].file, o->path) != 0) r->refusals[keep++] = r->refusals[k];
            else r->withdrawn[r->withdrawn_count++] = r->refusals[k];
        }
        r->refusal_count = keep;
        o->state = PF_PENDING;
    }
}

/* First use of a file the index described: open it now.  If it no longer
 * matches what the index said (changed since the scan), the index is
 * corrected. */
static void load_pending(fg_registry *r, pfile *pf) {
    fg_index_entry now = {0};
    now.file = fg_strdup(pf->facts.file);
    if (!now.file || fg_file_id_of(now.file, &now.id)) now.id = pf->facts.id;
    int cacheable;
    const fg_plugin_entry *e;
    double ms;
    void *h = open_and_check(r, pf, pf->path, &now, &cacheable, &e, &ms);
    if (!cacheable || !now.file || !fg_index_entry_same_facts(&now, &pf->facts) ||
        !fg_file_id_equal(&now.id, &pf->facts.id)) {
        if (now.file) {
            fg_index_entry_clear(&pf->facts);
            pf->facts = now;
            memset(&now, 0, sizeof now);
        }
        pf->cacheable = cacheable;
        r->index_dirty = 1; /* the file's entry changed or (not cacheable) goes */
    }
    fg_index_entry_clear(&now);
    settle(r, pf, ord_of(r, pf), h, e, ms, NULL);
    if (pf->state == PF_REFUSED) reopen_claims(r);
    save_index(r);
}

int fg_registry_load_file(fg_registry *r, const char *path, const char **reason) {
    fg_probe *none = NULL;
    return consider(r, path, NULL, reason, 1, &none);
}

/* By name, ignoring the regular-file mark. */
static int cmp_names(const void *a, const void *b) {
    const char *x = *(char *const *)a, *y = *(char *const *)b;
    return strcmp(x + (x[0] == '/'), y + (y[0] == '/'));
}

/* Consider every *.so in dir, in name order; the files to open are left
 * pending. */
static void scan_dir(fg_registry *r, const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *de;
    while ((de = readdir(d))) {
        size_t len = strlen(de->d_name);
        if (len < 4 || strcmp(de->d_name + len - 3, ".so") != 0 || de->d_name[0] == '.') continue;
        if (grow((void **)&names, &cap, n, sizeof *names)) break;
        /* A leading '/' marks a regular file (not a link): its real path is
         * the dir's real path plus its name, no realpath() per file. */
        if ((names[n] = fg_strfmt("%s%s", de->d_type == DT_REG ? "/" : "", de->d_name))) n++;
    }
    closedir(d);
    if (n) qsort(names, n, sizeof *names, cmp_names); /* same order on every machine */
    char realdir[PATH_MAX];
    int have_realdir = realpath(dir, realdir) != NULL;
    /* Each file's path as found and its real path (NULL: not found). */
    char **paths = calloc(n ? n : 1, sizeof *paths), **reals = calloc(n ? n : 1, sizeof *reals);
    fg_probe **probes = calloc(n ? n : 1, sizeof *probes);
    for (size_t i = 0; paths && reals && probes && i < n; i++) {
        int plain = names[i][0] == '/';
        const char *name = names[i] + plain;
        paths[i] = fg_strfmt("%s/%s", dir, name);
        if (plain && have_realdir) reals[i] = fg_strfmt("%s/%s", strcmp(realdir, "/") ? realdir : "", name);
        else if (paths[i]) reals[i] = realpath(paths[i], NULL);
    }
    /* New and changed files are read in child processes, a few at once:
     * the scan waits for the slowest of them rather than for their sum. */
    size_t started = 0;
    for (size_t i = 0; paths && reals && probes && i < n; i++) {
        for (; started < n && started < i + PROBES_AT_ONCE; started++)
            if (paths[started] && reals[started] && !seen_file(r, reals[started]) && is_regular_file(reals[started]) &&
                !indexed_unchanged(r, reals[started]))
                probes[started] = fg_plugin_probe_start(paths[started], probe_read);
        if (paths[i]) consider(r, paths[i], reals[i], NULL, 0, &probes[i]);
        if (probes[i]) { /* not needed after all (a second link to a file read just now) */
            fg_index_entry scratch = {0};
            int c;
            fg_plugin_probe_finish(probes[i], &scratch, &c);
            fg_index_entry_clear(&scratch);
        }
    }
    for (size_t i = 0; i < n; i++) {
        if (paths) free(paths[i]);
        if (reals) free(reals[i]);
        free(names[i]);
    }
    free(paths);
    free(reals);
    free(probes);
    free(names);
}

/* Without an index every file is opened at the scan, but only once all
 * are probed: no probe forks a process that runs plugin code already
 * (threads a plugin started, locks they hold). */
static void open_unindexed(fg_registry *r) {
    if (!r->index_path) fg_registry_load_all(r);
}

void fg_registry_load_dir(fg_registry *r, const char *dir) {
    scan_dir(r, dir);
    open_unindexed(r);
}

void fg_registry_scan_dirs(fg_registry *r, char *const *dirs, size_t n, const char *index_path) {
    double t0 = 1e3 * fg_clock_mono();
    if (index_path && !r->index_path && (r->index_path = fg_strdup(index_path))) {
        /* Missing, corrupt or from other rules: start from nothing and
         * write a good one. */
        if (fg_plugin_index_read(&r->index, index_path, host_key())) r->index_dirty = 1;
    }
    for (size_t i = 0; i < n; i++)
        if (dirs[i]) scan_dir(r, dirs[i]);
    open_unindexed(r);
    save_index(r);
    r->stats.scan_ms += 1e3 * fg_clock_mono() - t0;
}

void fg_registry_scan_default(fg_registry *r) {
    size_t n;
    char **dirs = fg_registry_search_dirs(&n);
    /* No writable cache dir: no index, every file is opened now. */
    char *cache = fg_host_cache_dir_path();
    char *index = cache && fg_mkdirs(cache) == 0 && access(cache, W_OK) == 0 ? fg_registry_index_path() : NULL;
    fg_registry_scan_dirs(r, dirs, n, index);
    free(index);
    free(cache);
    fg_registry_search_dirs_free(dirs, n);
}

void fg_registry_load_all(fg_registry *r) {
    for (size_t i = 0; i < r->file_count; i++)
        if (r->files[i]->state == PF_PENDING) load_pending(r, r->files[i]);
}

void fg_registry_load_default(fg_registry *r) {
    fg_registry_scan_default(r);
    fg_registry_load_all(r);
}

void fg_registry_get_stats(const fg_registry *r, fg_registry_stats *s) { *s = r->stats; }

/* Append s (taken) to *dirs; NULL s (out of memory) is kept as a NULL
 * entry, which the scan skips. */
static int add_dir(char ***dirs, size_t *n, size_t *cap, char *s) {
    if (grow((void **)dirs, cap, *n, sizeof **dirs)) {
        free(s);
        return -1;
    }
    (*dirs)[(*n)++] = s;
    return 0;
}

/* The directory next to the running executable: ../lib/facegraph/plugins. */
static char *exe_relative_dir(void) {
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) return NULL;
    exe[len] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash) return NULL;
    *slash = 0;
    char *rel = fg_strfmt("%s/../lib/facegraph/plugins", exe);
    char real[PATH_MAX];
    if (rel && realpath(rel, real)) {
        free(rel);
        return fg_strdup(real);
    }
    return rel;
}

char **fg_registry_search_dirs(size_t *count) {
    char **dirs = NULL;
    size_t n = 0, cap = 0;
    const char *env = getenv("FACEGRAPH_PLUGIN_PATH");
    for (const char *s = env; s && *s;) {
        const char *c = strchr(s, ':');
        size_t len = c ? (size_t)(c - s) : strlen(s);
        if (len && add_dir(&dirs, &n, &cap, fg_strfmt("%.*s", (int)len, s))) break;
        if (!c) break;
        s = c + 1;
    }
    add_dir(&dirs, &n, &cap, fg_strdup(FG_INSTALL_PLUGIN_DIR));
    char *rel = exe_relative_dir();
    if (rel) add_dir(&dirs, &n, &cap, rel);
    *count = n;
    return dirs;
}

void fg_registry_search_dirs_free(char **dirs, size_t count) {
    for (size_t i = 0; i < count; i++) free(dirs[i]);
    free(dirs);
}

size_t fg_registry_plugin_count(const fg_registry *r) { return r->plugin_count; }
const fg_plugin *fg_registry_plugin(const fg_registry *r, size_t i) { return r->plugins[i]; }
size_t fg_registry_type_count(const fg_registry *r) { return r->type_count; }
const fg_node_type *fg_registry_type(const fg_registry *r, size_t i) { return r->types[i]; }
size_t fg_registry_refusal_count(const fg_registry *r) { return r->refusal_count; }
const fg_refusal *fg_registry_refusal(const fg_registry *r, size_t i) { return &r->refusals[i]; }

/* Does "id/major" name id (and major, when major > 0)? */
static int names_type(const char *full, const char *id, long major) {
    size_t n = strlen(id);
    if (strncmp(full, id, n) != 0 || full[n] != '/') return 0;
    return major <= 0 || strtol(full + n + 1, NULL, 10) == major;
}

/* Open the files not loaded yet that declare id (and major).  Returns the
 * first of them that turned out unusable (changed since it was indexed),
 * if any: its refusal comes after the start's warnings. */
static const pfile *load_providers(fg_registry *r, const char *id, long major) {
    const pfile *late = NULL;
    for (size_t i = 0; i < r->file_count; i++) {
        pfile *pf = r->files[i];
        if (pf->state != PF_PENDING) continue;
        for (size_t t = 0; t < pf->facts.type_count; t++)
            if (names_type(pf->facts.types[t], id, major)) {
                load_pending(r, pf);
                if (pf->state == PF_REFUSED && !late) late = pf;
                break;
            }
    }
    return late;
}

/* Offers one declared type to a "did you mean": with its version when the
 * misspelled type had one, else its id alone. */
static void offer_type(fg_nearest *n, const char *full, int versioned, char *buf, size_t len) {
    const char *slash = strchr(full, '/');
    if (versioned || !slash) {
        fg_nearest_offer(n, full);
        return;
    }
    snprintf(buf, len, "%.*s", (int)(slash - full), full);
    const char *before = n->best;
    fg_nearest_offer(n, buf);
    if (n->best != before) n->best = full; /* buf is reused: keep the stable full id */
}

/* The declared node type nearest to a misspelled one (every file the scan
 * found, opened or not), allocated; NULL when none is close. */
static char *nearest_type(const fg_registry *r, const char *type, int versioned) {
    fg_nearest n;
    fg_nearest_init(&n, type);
    char buf[256];
    for (size_t i = 0; i < r->type_count; i++) offer_type(&n, r->types[i]->full_id, versioned, buf, sizeof buf);
    for (size_t i = 0; i < r->file_count; i++)
        for (size_t t = 0; r->files[i]->state != PF_REFUSED && t < r->files[i]->facts.type_count; t++)
            offer_type(&n, r->files[i]->facts.types[t], versioned, buf, sizeof buf);
    const char *best = fg_nearest_get(&n);
    if (!best) return NULL;
    if (versioned) return fg_strdup(best);
    const char *slash = strchr(best, '/');
    return fg_strfmt("%.*s", slash ? (int)(slash - best) : (int)strlen(best), best);
}

const fg_node_type *fg_registry_find(const fg_registry *cr, const char *type, char **why) {
    fg_registry *r = (fg_registry *)cr; /* loading on first use is invisible to the caller */
    if (why) *why = NULL;
    if (!type) return NULL;
    const char *slash = strchr(type, '/');
    size_t idlen = slash ? (size_t)(slash - type) : strlen(type);
    /* As long as the graph has it: a plugin may declare any length. */
    char *id = fg_strfmt("%.*s", (int)(idlen < INT_MAX ? idlen : INT_MAX), type);
    long major = -1;
    int ok = id && idlen > 0 && fg_is_type_id(id);
    if (ok && slash) {
        char *end;
        const char *num = slash + 1;
        major = (*num >= '1' && *num <= '9') ? strtol(num, &end, 10) : -1;
        ok = major > 0 && major < 1000000 && *end == 0;
    }
    if (!ok) {
        if (why && id)
            *why = fg_strfmt(
                "malformed node type \"%s\" (expected an id like \"fg.viseme.spline\" or \"fg.viseme.spline/1\")",
                type);
        else if (why) *why = fg_strdup("out of memory");
        free(id);
        return NULL;
    }
    const pfile *late = load_providers(r, id, major);
    const fg_node_type *best = NULL;
    for (size_t i = 0; i < r->type_count; i++) {
        const fg_node_type *t = r->types[i];
        if (strcmp(t->desc->id, id) != 0) continue;
        if (major > 0 ? t->desc->version_major == (uint32_t)major
                      : (!best || t->desc->version_major > best->desc->version_major))
            best = t;
    }
    if (best || !why) {
        free(id);
        return best;
    }
    /* Say which versions exist, or suggest a near name. */
    if (major > 0) {
        const pfile *other = load_providers(r, id, -1);
        if (!late) late = other;
    }
    char *have = NULL; /* every version loaded, however many */
    for (size_t i = 0; i < r->type_count; i++)
        if (strcmp(r->types[i]->desc->id, id) == 0) {
            char *more = have ? fg_strfmt("%s, %s", have, r->types[i]->full_id) : fg_strdup(r->types[i]->full_id);
            free(have);
            have = more;
        }
    free(id);
    if (have) *why = fg_strfmt("unknown node type \"%s\" (loaded: %s)", type, have);
    else if (late) {
        const char *reason = "refused";
        for (size_t i = 0; i < r->refusal_count; i++)
            if (strcmp(r->refusals[i].file, late->path) == 0) reason = r->refusals[i].reason;
        *why = fg_strfmt("unknown node type \"%s\" (its plugin %s was refused: %s)", type, late->path, reason);
    } else {
        char *near = nearest_type(r, type, slash != NULL);
        if (near) *why = fg_strfmt("unknown node type \"%s\" (did you mean \"%s\"?)", type, near);
        else *why = fg_strfmt("unknown node type \"%s\" (see `facegraph plugins`)", type);
        free(near);
    }
    free(have);
    return NULL;
}

const char *fg_registry_indexed_file(const fg_registry *r, const char *type) {
    if (!type) return NULL;
    size_t idlen = strcspn(type, "/");
    for (size_t i = 0; i < r->index.count; i++) {
        const fg_index_entry *e = &r->index.entries[i];
        for (size_t k = 0; k < e->type_count; k++) {
            const char *t = e->types[k];
            int same = type[idlen] ? strcmp(t, type) == 0 : strncmp(t, type, idlen) == 0 && t[idlen] == '/';
            if (same) return e->file;
        }
    }
    return NULL;
}

static const fg_command_desc *loaded_command(const fg_registry *r, const char *name, const fg_plugin **owner) {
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

const fg_command_desc *fg_registry_command(const fg_registry *cr, const char *name, const fg_plugin **owner) {
    fg_registry *r = (fg_registry *)cr; /* as fg_registry_find */
    const fg_command_desc *c = loaded_command(r, name, owner);
    for (size_t i = 0; !c && i < r->file_count; i++) {
        pfile *pf = r->files[i];
        if (pf->state == PF_PENDING && in_list(pf->facts.commands, pf->facts.command_count, name)) {
            load_pending(r, pf);
            c = loaded_command(r, name, owner);
        }
    }
    return c;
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
