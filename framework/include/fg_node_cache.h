/*
 * fg_node_cache.h — node outputs kept on disk between runner processes.
 *
 * One file per node key in one directory (default: the cache dir of
 * fg_host_cache_dir_path() + "/nodes"), named <key as 16 hex digits>.fgn:
 *   "FGNC"  u32 format  u64 key  node type ("fg.tts.espeak/1", string)
 *   u32 output count  u32 warning count  warnings (strings)
 *   u32 file count  per file the node named with depends_on_file (or
 *   "$NAME", a variable named with depends_on_env): its path (string) and
 *   u64 identity (fg_file_deps)
 *   per output: port id (string) and its blob (fg_buffer_io.h)
 *   u32 CRC-32 of everything before it but the blobs, which carry their
 *   own (so each byte is checked once)
 * Written to a temporary file in the same directory and renamed, so a
 * reader sees a whole file or none, and runners racing on one key just
 * both compute it (the last rename wins; both files are right).
 *
 * Reading validates everything (sizes, checksums, port ids and types,
 * fg_buffer_check), and each listed file is stat'ed again: any mismatch,
 * or a file changed (or gone, or now present), is a miss, and the caller
 * recomputes and overwrites.  A hit refreshes the file's mtime, which is what eviction
 * goes by: after a run that wrote files, the least recently used ones are
 * removed until the directory fits its budget.  The directory's total is
 * kept in a note (.usage) so that a run adding a little stats no entry: it
 * is scanned when the note says the budget is reached, is missing or
 * damaged, or is an hour old.
 */
#ifndef FG_NODE_CACHE_H
#define FG_NODE_CACHE_H

#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

#include "fg_graph.h"
#include "fg_host.h"

#define FG_NODE_CACHE_FORMAT 2
/* Default budget of the directory: 2 GiB. */
#define FG_NODE_CACHE_DEFAULT_MAX ((uint64_t)2 << 30)

typedef struct fg_node_cache fg_node_cache;

/* A cache in dir (created when first written), holding at most max_bytes
 * after each eviction.  NULL on OOM. */
fg_node_cache *fg_node_cache_new(const char *dir, uint64_t max_bytes);
void fg_node_cache_free(fg_node_cache *c); /* NULL ok */
const char *fg_node_cache_dir(const fg_node_cache *c);

/* The warnings a node logged when it ran, kept with its outputs so a hit
 * shows them again. */
typedef struct fg_node_warnings {
    char **items;
    size_t count, cap;
} fg_node_warnings;
int fg_node_warnings_add(fg_node_warnings *w, const char *msg);
void fg_node_warnings_free(fg_node_warnings *w);

/* Outputs of a node of `type` (its full id) stored under key.  On a hit returns 0 with out[0..n) set (new
 * buffers, the caller's), *warnings filled and *deps (empty before) the
 * files they depend on, all verified unchanged; on a miss -1 (out zeroed,
 * warnings and deps emptied; if why is given, the reason a file that was
 * there was refused). */
int fg_node_cache_load(fg_node_cache *c, uint64_t key, const char *type, size_t n, const fg_plan_port *ports,
                       fg_buffer **out, fg_node_warnings *warnings, fg_file_deps *deps, char *why, size_t why_size);
/* 1 if there is an entry file for key (it may still be refused when
 * loaded): a cheap look before starting work the entry would save. */
int fg_node_cache_has(const fg_node_cache *c, uint64_t key);
/* Store outputs under key, with the files they depend on (the caller
 * stores nothing for an unsettled or incomplete list).  Returns 0, or -1
 * with a reason (the run goes on without it). */
int fg_node_cache_store(fg_node_cache *c, uint64_t key, const char *type, size_t n, const fg_plan_port *ports,
                        fg_buffer *const *out, const fg_node_warnings *warnings, const fg_file_deps *deps, char *why,
                        size_t why_size);
/* Bytes written by store since the last evict. */
uint64_t fg_node_cache_written(const fg_node_cache *c);
/* Remove least recently used files until the directory holds at most the
 * budget, and temporary files abandoned more than an hour ago.  Returns
 * the bytes the directory holds afterwards (the note's estimate when no
 * scan was needed). */
uint64_t fg_node_cache_evict(fg_node_cache *c);
/* 1 when dir holds at least one entry (it has been used), else 0. */
int fg_node_cache_dir_used(const char *dir);

/* The runner's defaults: <fg_host_cache_dir_path()>/nodes (malloc'ed),
 * and the budget from $FACEGRAPH_CACHE_MAX (a size, 0: no disk cache) or
 * FG_NODE_CACHE_DEFAULT_MAX; -1 if the variable is not a size. */
char *fg_node_cache_default_dir(void);
int fg_node_cache_env_max(uint64_t *bytes);

/* A size such as "2G", "500M", "64k", "1048576" or "0" (binary units).
 * Returns 0, or -1 if s is not one. */
int fg_node_cache_parse_size(const char *s, uint64_t *bytes);

#endif
