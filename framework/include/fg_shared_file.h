/*
 * fg_shared_file.h — files that many runs share (the host's shared_file
 * service): named by their contents, so that rows of a batch writing the
 * same rig write one file, and checked against the bytes once per process.
 */
#ifndef FG_SHARED_FILE_H
#define FG_SHARED_FILE_H

#include <facegraph/plugin.h>
#include <stddef.h>

/* The shared files a run used (absolute paths, each once). */
typedef struct fg_shared_used {
    char **paths;
    size_t count, cap;
} fg_shared_used;

/* Add path unless listed.  0, or -1 on OOM. */
int fg_shared_used_add(fg_shared_used *u, const char *path);
void fg_shared_used_clear(fg_shared_used *u);

/* The bytes of parts[0 .. count), one after the other, are "the bytes"
 * below. */

/* "<stem>-<32 hex digits><ext>" for name "<stem><ext>" (ext from its last
 * dot, or none): the digits are a 128-bit XXH3 hash of the bytes.  NULL
 * when name is empty, has a '/' or starts with a dot, or on OOM. */
char *fg_shared_file_name(const char *name, const fg_file_part *parts, size_t count);
/* Their total size. */
size_t fg_file_parts_size(const fg_file_part *parts, size_t count);

/* 1 when the regular file at path, named by fg_shared_file_name for these
 * bytes, holds exactly them: known without reading when this process wrote
 * or checked that very file (its inode, size and mtime unchanged; the name
 * stands for the bytes), else read and compared.  0 otherwise (a link,
 * another size, other bytes, missing). */
int fg_shared_file_holds(const char *path, const fg_file_part *parts, size_t count);
/* Remember that the file at path, as it is now, holds what was written. */
void fg_shared_file_vouch(const char *path);

/* path relative to the folder dir, both absolute and normalised:
 * "../shared/rig-….bin".  NULL on OOM. */
char *fg_path_relative(const char *dir, const char *path);

#endif
