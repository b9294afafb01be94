/*
 * fg_batch_record.h — the result record a batch row leaves behind:
 * OUT/.records/<id>.json, written atomically after the row's outputs, with
 * its status, every output file with its size and SHA-256, the files in
 * OUT/shared it uses (a rig its glTF reads) likewise, and times.  A re-run
 * skips a row whose record says done for the same row key and whose files
 * are all there with the same bytes.
 */
#ifndef FG_BATCH_RECORD_H
#define FG_BATCH_RECORD_H

#include <stddef.h>
#include <stdint.h>

#include "fg_host.h"


#define FG_BATCH_RECORDS_DIR ".records"

typedef struct fg_batch_output {
    char *path; /* relative to the row's folder              */
    uint64_t bytes;
    char sha256[65];  /* lowercase hex                              */
    int64_t mtime_ns; /* stamps when hashed: unchanged stamps spare */
    uint64_t inode;   /* a re-run reading every byte again          */
} fg_batch_output;

typedef struct fg_batch_record {
    char *id;
    size_t row;   /* 1-based, as messages count rows           */
    int done;     /* else failed                               */
    char *reason; /* failed: "invalid", "runtime", "crashed"   */
    char *error;  /* failed: the message                       */
    uint64_t key; /* fg_batch_row_key                          */
    uint64_t seed;
    fg_batch_output *outputs;
    size_t output_count;
    fg_batch_output *shared; /* paths relative to OUT/shared               */
    size_t shared_count;
    double started, finished; /* Unix time, seconds                      */
    double build_ms;          /* building (and validating) its plan         */
    double eval_ms;           /* evaluating the graph                       */
    double cpu_ms;            /* the CPU time that took (with children)     */
    double overhead_ms;       /* the batch's own besides hashing            */
    double hash_ms;           /* hashing the outputs, writing the record    */
    double hash_cpu_ms;       /* the CPU time that took (its wall time)     */
    long worker;              /* pid                                        */
} fg_batch_record;

void fg_batch_record_free(fg_batch_record *rec);

/* Load the SHA-256 code (libgcrypt) now, while one thread runs: NULL, or
 * why it cannot be loaded.  fg_batch_sha256_file loads it when not. */
const char *fg_batch_hash_load(void);

/* SHA-256 of a regular file (not followed if a link), and its stamps
 * (o->path is left alone).  0, or -1 with errno. */
int fg_batch_sha256_file(const char *path, fg_batch_output *o);

/* The files a row's nodes wrote, each hashed as it was written, while
 * its bytes were fresh (an output hook of the runtime): paths absolute,
 * with the time that took (on the monotonic clock: reading the thread's
 * CPU clock is a syscall, two per file would cost a tenth of the
 * hashing; the hashing is all CPU, so the two agree but when the thread
 * is preempted). */
typedef struct fg_batch_written {
    fg_batch_output *files;
    size_t count;
    double ms;
} fg_batch_written;

/* fg_output_hook_fn for a fg_batch_written: hash the file being written.
 * A file it cannot hash is left out (and hashed after the row). */
void fg_batch_hash_written(void *written, const fg_output_written *ow);
void fg_batch_written_clear(fg_batch_written *w);

/* Every file in the row's folder (only the row writes there; exporters
 * may write several files from one OUTPUT param), hashed, in name order,
 * into rec->outputs.  A file in `w` (NULL: none) whose size and stamps
 * are still those it was hashed with is not read again.  0, or -1 with
 * *why. */
int fg_batch_collect_outputs(const char *row_dir, const fg_batch_written *w, fg_batch_record *rec, char **why);

/* The shared files the row used (absolute paths under OUT/shared), each
 * hashed once per process while its stamps stay the same (or taken from
 * w when the row wrote it), into rec->shared.  0, or -1 with *why. */
int fg_batch_collect_shared(const char *out_root, const char *const *paths, size_t count, const fg_batch_written *w,
                            fg_batch_record *rec, char **why);

/* Write OUT/.records/<id>.json atomically.  0, or -1 with *why. */
int fg_batch_record_write(const char *out_root, const fg_batch_record *rec, char **why);
/* Read it back.  0, or -1 when missing or unreadable. */
int fg_batch_record_read(const char *out_root, const char *id, fg_batch_record *rec);
/* 1 when rec says done for `key` and every output is as recorded: the
 * same size, and the same inode and mtime or else the same SHA-256. */
int fg_batch_record_intact(const fg_batch_record *rec, const char *out_root, uint64_t key);

#endif
