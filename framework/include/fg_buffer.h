/*
 * fg_buffer.h — the host side of buffers: each buffer is one arena, so the
 * host frees a buffer and every array a plugin allocated in it at once.
 */
#ifndef FG_BUFFER_H
#define FG_BUFFER_H

#include <facegraph/plugin.h>
#include <stddef.h>

/* Largest single allocation a plugin may ask for (guards against a size
 * computed from corrupt input wrapping around). */
#define FG_BUFFER_MAX_ALLOC ((size_t)1 << 34)

/* sizeof the concrete struct for a buffer type; 0 if unknown. */
size_t fg_buffer_struct_size(int type);
/* A zeroed buffer with its header set; NULL for an unknown type or OOM. */
fg_buffer *fg_buffer_new(int type);
/* Zeroed memory owned by b; NULL on OOM or a size above the limit. */
void *fg_buffer_alloc(fg_buffer *b, size_t bytes);
/* The same not zeroed, for a caller that fills every byte at once (the
 * cache reader: zeroing a megabyte first cost as much as copying it). */
void *fg_buffer_alloc_uninit(fg_buffer *b, size_t bytes);
char *fg_buffer_strdup(fg_buffer *b, const char *s);
/* Bytes allocated inside b (struct + arrays). */
size_t fg_buffer_bytes(const fg_buffer *b);
void fg_buffer_free(fg_buffer *b); /* NULL ok */

/* Structural check of a buffer a plugin produced, so a downstream stage
 * never dereferences a missing array or an index out of range.  Returns 0,
 * or -1 with a one-line reason in why. */
int fg_buffer_check(const fg_buffer *b, char *why, size_t why_size);

#endif
