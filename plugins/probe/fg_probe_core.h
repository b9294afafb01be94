/*
 * fg_probe_core.h — writing any facegraph buffer as files other tools read:
 * numeric arrays as NumPy .npy (format 1.0), the rest as JSON.
 *
 * Buffers with one numeric array (audio: samples, track: data, field: data,
 * markers: positions) write PATH.npy; buffers with several (motion: shapes,
 * weights; mesh: positions, normals, indices, ...) write PATH.<array>.npy.
 * Every buffer also writes PATH.json with its type, sizes and the
 * structured data (phonemes, names, text, layout nodes, mesh metadata).
 */
#ifndef FG_PROBE_CORE_H
#define FG_PROBE_CORE_H

#include <cjson/cJSON.h>
#include <facegraph/plugin.h>
#include <stdio.h>

typedef struct fg_probe_array {
    const char *name;  /* "shapes"; NULL for the single array of a buffer */
    const char *descr; /* NumPy dtype: "<f4", "<u4", "<u1", "<i4"         */
    size_t elem_size;
    int ndim;
    size_t shape[2];
    const void *data; /* may be NULL when the array is empty             */
} fg_probe_array;

#define FG_PROBE_MAX_ARRAYS 16

/* Write one .npy file.  Returns 0 or -1 (errno from stdio). */
int fg_npy_write(FILE *f, const char *descr, size_t elem_size, int ndim, const size_t *shape, const void *data);

/* The numeric arrays of b (present ones only); returns the count. */
size_t fg_probe_arrays(const fg_buffer *b, fg_probe_array *out);
/* Metadata and structured data of b as a JSON object (caller deletes);
 * NULL on OOM or an unknown type. */
cJSON *fg_probe_json(const fg_buffer *b);

#endif
