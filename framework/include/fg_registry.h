/*
 * fg_registry.h — loading plugins and finding node types.
 *
 * Plugins load only from directories the user controls: each dir of
 * FACEGRAPH_PLUGIN_PATH (colon-separated), then the install dir, then
 * <dir of the running executable>/../lib/facegraph/plugins — never from a
 * path named in a graph.  A plugin that cannot be used is refused with a
 * reason and the others still load.
 *
 * A start need not open every plugin: fg_registry_scan_default reads the
 * plugin index (fg_plugin_index.h) and stats each plugin file; a file the
 * index describes unchanged is only dlopened when a type or command it
 * provides is first asked for (fg_registry_find, fg_registry_command).
 * New or changed files are opened and checked at once, and the index is
 * rewritten.  Refusals are the same as with every file opened: in search
 * order, the first file to declare a type keeps it.  One difference: an
 * indexed file that no longer loads when first used (a dependency gone,
 * the file replaced) held its types at the scan, so a later file that
 * declares one was refused as a duplicate; it is then un-refused (its
 * refusal leaves the list) and loaded on use, unless it also clashes
 * with a file loaded meanwhile.  The start's warnings already named it.
 */
#ifndef FG_REGISTRY_H
#define FG_REGISTRY_H

#include <facegraph/plugin.h>
#include <stddef.h>

typedef struct fg_plugin {
    char *file;   /* path of the .so as found                   */
    char *dir;    /* its directory: the plugin's resource dir   */
    void *handle; /* dlopen handle                              */
    const fg_plugin_entry *entry;
    double open_ms; /* wall time its dlopen took                  */
    /* The file's identity (fg_hash_file_identity) taken just before its
     * dlopen: what the code in memory was loaded from, for cache keys. */
    uint64_t load_identity;
    int load_unsettled; /* the file had changed within FG_FILE_SETTLE_SECONDS */
} fg_plugin;

typedef struct fg_node_type {
    const fg_node_desc *desc;
    const fg_plugin *plugin;
    char *full_id; /* "fg.viseme.spline/1"                       */
} fg_node_type;

typedef struct fg_refusal {
    char *file;
    char *reason;
} fg_refusal;

typedef struct fg_registry fg_registry;

fg_registry *fg_registry_new(void);
void fg_registry_free(fg_registry *r); /* dlcloses everything; NULL ok */
/* For a process about to exit: fg_registry_free then frees the registry
 * but leaves the libraries loaded (unmapping them and joining their
 * threads, e.g. OpenBLAS's, costs the runner ~10-20 ms at every start). */
void fg_registry_keep_loaded(fg_registry *r);

/* Load one plugin file.  Returns 0 when loaded; otherwise -1, records a
 * refusal and, if reason is non-NULL, sets *reason to a borrowed string
 * (valid while the registry lives).  A file already seen (same real path)
 * returns 0 without loading it twice. */
int fg_registry_load_file(fg_registry *r, const char *path, const char **reason);
/* Load path in a child process only (fg_plugin_probe.h), as a scan does
 * for a new file.  NULL when the child read it (whether or not the file
 * would be accepted); else why not, malloc'ed: "crashed with SIGSEGV
 * while loading", ... */
char *fg_registry_probe_file(const char *path);
/* Load every *.so in dir, in name order (each new file read in a child
 * first; with an index from an earlier scan, left for its first use).
 * A missing dir is not an error. */
void fg_registry_load_dir(fg_registry *r, const char *dir);
/* The standard search: FACEGRAPH_PLUGIN_PATH, install dir, exe-relative,
 * with the index in the cache dir (fg_registry_index_path).  Files the
 * index describes are left unloaded until first use; without a writable
 * cache dir every file is loaded now. */
void fg_registry_scan_default(fg_registry *r);
/* The same over given dirs, with the index file index_path (NULL: no index,
 * every file is loaded now, like fg_registry_load_dir). */
void fg_registry_scan_dirs(fg_registry *r, char *const *dirs, size_t n, const char *index_path);
/* Load every file a scan left unloaded (`facegraph plugins`, help, an
 * editor's palette: whatever lists everything). */
void fg_registry_load_all(fg_registry *r);
/* fg_registry_scan_default, then fg_registry_load_all. */
void fg_registry_load_default(fg_registry *r);
/* <cache dir>/plugin-index-2.json, malloc'ed. */
char *fg_registry_index_path(void);

typedef struct fg_registry_stats {
    size_t files;        /* plugin files considered                         */
    size_t from_index;   /* of these, described by the index (not opened)   */
    size_t opened;       /* dlopen calls here so far (at the scan or on first use) */
    size_t probed;       /* files read in a child process (new or changed)  */
    size_t index_writes; /* times the index file was rewritten              */
    double scan_ms;      /* wall time of the scans                          */
} fg_registry_stats;
void fg_registry_get_stats(const fg_registry *r, fg_registry_stats *s);
/* The directories fg_registry_load_default searches, in order (for help
 * and `facegraph plugins`): every entry of FACEGRAPH_PLUGIN_PATH, however
 * many, then the two built-in dirs.  A malloc'ed array of *count
 * malloc'ed strings (an entry may be NULL when memory ran out); free it
 * with fg_registry_search_dirs_free. */
char **fg_registry_search_dirs(size_t *count);
void fg_registry_search_dirs_free(char **dirs, size_t count);

/* What is loaded now (after a scan, files not used yet are not listed:
 * call fg_registry_load_all first to list everything). */
size_t fg_registry_plugin_count(const fg_registry *r);
const fg_plugin *fg_registry_plugin(const fg_registry *r, size_t i);
size_t fg_registry_type_count(const fg_registry *r);
const fg_node_type *fg_registry_type(const fg_registry *r, size_t i);
size_t fg_registry_refusal_count(const fg_registry *r);
const fg_refusal *fg_registry_refusal(const fg_registry *r, size_t i);

/* Find a type by "id/major" or by "id" (the highest major loaded).  NULL
 * if none; then if why is non-NULL it receives a one-line explanation
 * (malloc'ed) such as: unknown node type "x" or: malformed type "a/b".
 * It loads the files that provide the type if the scan left them unloaded
 * (so the registry changes behind the const pointer: not thread-safe).
 * Types found stay at the same address while the registry lives. */
const fg_node_type *fg_registry_find(const fg_registry *r, const char *type, char **why);

/* The plugin file the index read at the scan says declares type ("id/major"
 * or "id"), whether or not it loads now (it may be gone); NULL if none.
 * For messages about a type that is not loaded. */
const char *fg_registry_indexed_file(const fg_registry *r, const char *type);

/* A plugin command by name (`facegraph db`), and which plugin has it;
 * loads its file on first use, as fg_registry_find.  The count and _at
 * list the loaded plugins' commands only. */
const fg_command_desc *fg_registry_command(const fg_registry *r, const char *name, const fg_plugin **owner);
size_t fg_registry_command_count(const fg_registry *r);
const fg_command_desc *fg_registry_command_at(const fg_registry *r, size_t i, const fg_plugin **owner);

/* Descriptor arrays are read with the element size the plugin was built
 * with (the first element's struct_size), so a plugin built against a
 * later minor ABI, whose structs grew, is still read correctly. */
const fg_param_desc *fg_desc_param(const fg_node_desc *d, size_t i);
const fg_port_desc *fg_desc_input(const fg_node_desc *d, size_t i);
const fg_port_desc *fg_desc_output(const fg_node_desc *d, size_t i);
const fg_port_desc *fg_port_at(const fg_port_desc *array, size_t i);

/* Well-formedness: lowercase dotted type ids ("fg.viseme.spline") and
 * param/port ids ([a-z][a-z0-9_]*). */
int fg_is_type_id(const char *s);
int fg_is_ident(const char *s);

#endif
