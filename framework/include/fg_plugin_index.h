/*
 * fg_plugin_index.h — what each plugin file provides, remembered by file
 * identity, so a start of the runner need not dlopen a file it has seen.
 *
 * The index is a JSON file in the cache dir (plugin-index-2.json): one
 * entry per plugin file — its real path, size, mtime and ctime (with
 * nanoseconds), inode and device, the node types ("id/major") and command
 * names it declares, or the reason it was refused, and a checksum of all
 * that.  The identity numbers are decimal strings (JSON numbers are
 * doubles: inodes above 2^53, as on overlayfs, would not round-trip).  A
 * file changed within FG_FILE_SETTLE_SECONDS is not entered (fg_hash.h).
 * An entry is only trusted while the file's identity still matches
 * and its checksum is right; an index written by a host with other rules
 * (ABI, struct sizes, checks) is ignored as a whole, and so is one that
 * does not parse.  It is a cache: losing it costs time, never results.
 */
#ifndef FG_PLUGIN_INDEX_H
#define FG_PLUGIN_INDEX_H

#include <stddef.h>
#include <stdint.h>

typedef struct fg_file_id {
    uint64_t size, ino, dev;
    int64_t mtime_s, mtime_ns;
    int64_t ctime_s, ctime_ns; /* a file edited with its mtime put back */
} fg_file_id;

/* stat() the file (following links).  0 ok, -1 with errno. */
int fg_file_id_of(const char *path, fg_file_id *id);
int fg_file_id_equal(const fg_file_id *a, const fg_file_id *b);

/* The facts about one file: what it declares, as far as it passed the
 * checks (a refused file keeps the types and commands declared before the
 * one that failed, so duplicate checks against other files run in the
 * same order as when the file is loaded). */
typedef struct fg_index_entry {
    char *file; /* real path: the key                                  */
    fg_file_id id;
    char *plugin; /* plugin id ("fg.render"), NULL if unknown            */
    char **types; /* "fg.render.frames/1", in declaration order          */
    size_t type_count;
    char **commands;
    size_t command_count;
    char *refused; /* the file's own reason for refusal, NULL if none     */
} fg_index_entry;

typedef struct fg_plugin_index {
    fg_index_entry *entries;
    size_t count, cap;
} fg_plugin_index;

/* Read the index at path into ix (which must be empty).  Returns 0 when it
 * was read; -1 when it is missing, unreadable, corrupt or from a host with
 * other rules (ix stays empty).  Entries that are malformed are dropped. */
int fg_plugin_index_read(fg_plugin_index *ix, const char *path, const char *host_key);
/* Write it atomically (a temporary file in the same dir, then rename).
 * 0 ok, -1 on any failure (nothing is left behind). */
int fg_plugin_index_write(const fg_plugin_index *ix, const char *path, const char *host_key);

const fg_index_entry *fg_plugin_index_find(const fg_plugin_index *ix, const char *file);
/* Append a deep copy of e.  0 ok, -1 out of memory. */
int fg_plugin_index_add(fg_plugin_index *ix, const fg_index_entry *e);
void fg_plugin_index_free(fg_plugin_index *ix);

/* Entry helpers.  copy: 0 ok, -1 out of memory (dst is then cleared). */
int fg_index_entry_copy(fg_index_entry *dst, const fg_index_entry *src);
int fg_index_entry_same_facts(const fg_index_entry *a, const fg_index_entry *b);
void fg_index_entry_clear(fg_index_entry *e);
/* Append a string to a list.  0 ok, -1 out of memory. */
int fg_index_list_add(char ***list, size_t *count, const char *s);

#endif
