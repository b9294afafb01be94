/*
 * fg_buffer_io.h — buffers to bytes and back, for the node cache on disk.
 *
 * One serialized buffer ("blob"), all integers little-endian:
 *   "FGBF"  u32 format (FG_BUFFER_IO_FORMAT)  u32 type  u32 type version
 *   u32 struct size (the writer's sizeof of the concrete struct)
 *   u64 payload length   payload   u32 CRC-32 of everything before it
 * The payload holds every field and every array of the buffer in a fixed
 * order (see buffer_io.c), arrays with a presence flag so NULL stays NULL.
 *
 * Reading checks all of it — magic, versions, sizes against the bytes that
 * are really there (a corrupt count cannot make it allocate more than the
 * file holds), the checksum, then fg_buffer_check — and returns NULL with
 * a reason on any mismatch: a bad cache file is a miss, never a crash.
 */
#ifndef FG_BUFFER_IO_H
#define FG_BUFFER_IO_H

#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

#define FG_BUFFER_IO_FORMAT 1

/* A growable byte array.  `failed` is set (and stays set) when an append
 * ran out of memory; check it once at the end. */
typedef struct fg_bytes {
    unsigned char *data;
    size_t len, cap;
    int failed;
} fg_bytes;

void fg_bytes_free(fg_bytes *b);
void fg_bytes_put(fg_bytes *b, const void *p, size_t n);
/* Room for n more bytes in one allocation (a record whose size is about
 * known is then built without regrowing); sets failed on OOM. */
void fg_bytes_reserve(fg_bytes *b, size_t n);
void fg_bytes_u32(fg_bytes *b, uint32_t v);
void fg_bytes_u64(fg_bytes *b, uint64_t v);
/* A string as u64 (length + 1, 0 for NULL) and its bytes without the NUL. */
void fg_bytes_str(fg_bytes *b, const char *s);

/* A reader over bytes it does not own.  Every get fails (returns -1) once
 * the bytes run out, and leaves the reader failed. */
typedef struct fg_reader {
    const unsigned char *p;
    size_t left;
    int failed;
} fg_reader;

int fg_read_bytes(fg_reader *r, void *dst, size_t n);
int fg_read_u32(fg_reader *r, uint32_t *v);
int fg_read_u64(fg_reader *r, uint64_t *v);
/* A string written by fg_bytes_str, copied with malloc (NULL stays NULL:
 * *s is NULL and 0 is returned).  Strings above max_len fail. */
int fg_read_str_alloc(fg_reader *r, char **s, size_t max_len);

/* CRC-32 (zlib's) of n bytes; _update continues one (start from 0). */
uint32_t fg_crc32(const void *p, size_t n);
uint32_t fg_crc32_update(uint32_t crc, const void *p, size_t n);

/* Append b serialized.  Returns 0, or -1 for an unknown type or OOM. */
int fg_buffer_serialize(const fg_buffer *b, fg_bytes *out);
/* Read one blob from the start of data[0..len).  Returns a new buffer
 * (free with fg_buffer_free) and sets *used to the blob's length; or NULL
 * with a one-line reason in why. */
fg_buffer *fg_buffer_deserialize(const unsigned char *data, size_t len, size_t *used, char *why, size_t why_size);

#endif
