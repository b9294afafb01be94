/*
 * fg_file_identity.h — the identity of a file a node's outputs depend on
 * (fg_hash_file_identity's stamps, hashed), and a memo of recent ones.
 *
 * A node that names a hundred files (espeak-ng's dictionaries) would stat
 * each of them twice per evaluation: once when it names them, once before
 * its outputs are stored.  On a batch's row after row that is hundreds of
 * syscalls a row.  What is recorded may come from the memo: an identity
 * older than the file cannot match the file again (its ctime moved), so a
 * stale one only makes an entry that is never reused.  Whether a stored
 * entry may be reused is always asked of the file itself.
 */
#ifndef FG_FILE_IDENTITY_H
#define FG_FILE_IDENTITY_H

#include <stdint.h>

/* How long a settled identity is taken from the memo. */
#define FG_FILE_IDENTITY_RECENT_SECONDS 1.0

/* The file's identity now (and the memo's); *unsettled (may be NULL) as
 * fg_hash_file_identity returns. */
uint64_t fg_file_identity(const char *path, int *unsettled);
/* The same from the memo when it was taken in the last
 * FG_FILE_IDENTITY_RECENT_SECONDS and the file was settled then; else
 * fg_file_identity.  For what is recorded, never for what is reused. */
uint64_t fg_file_identity_recent(const char *path, int *unsettled);

#endif
