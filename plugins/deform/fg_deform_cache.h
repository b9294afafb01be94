/* fg_deform_cache — the deformer's weights and deformed shapes kept on
 * disk between runs.
 *
 * The weights depend only on the mesh and the deformer's params, yet cost
 * more to build than a whole new line's deformation: a new process reads
 * them back from <cache dir>/deform-weights/<key>.bin instead.  The key is
 * the caller's hash of mesh and params mixed with this plugin file's size,
 * mtime and inode, so a rebuilt deformer never reads an older one's
 * weights.  The newest FG_DEFORM_CACHE_KEEP files are kept.
 *
 * The deformed shapes depend on the weights and the input shapes, which
 * are the same for every line of one graph (an emotion's basis, the
 * viseme model's, the region weights): only the weights over time are the
 * line's.  Mapping them onto the mesh is most of a line's deformation
 * (2.9 of 4.3 ms on the default head with three regions), reading them
 * back a fraction of it: <cache dir>/deform-shapes/<key>.bin, the key
 * the caller's hash of everything they are made from, mixed as above.
 *
 * The last entry of each kind a process stored or read stays in memory
 * too: the next load of it (a batch's next line) is a copy, without the
 * file.  A store is kept in memory even when the folder refuses it. */
#ifndef FG_DEFORM_CACHE_H
#define FG_DEFORM_CACHE_H
#include "fg_deform.h"

#include <stdint.h>

#define FG_DEFORM_CACHE_KEEP 8

/* key mixed with the plugin file's identity. */
uint64_t fg_deform_cache_key(uint64_t key);

/* 0 and *w filled (free with fg_deform_free) when dir holds valid weights
 * for key, V vertices and K markers; -1 otherwise (*w untouched). */
int fg_deform_cache_load(const char *dir, uint64_t key, size_t V, size_t K, fg_deform_weights *w);

/* Write w for key atomically (best effort: a failure only costs the next
 * run a rebuild). */
void fg_deform_cache_store(const char *dir, uint64_t key, const fg_deform_weights *w);

/* The deformed shapes for key: J shapes of V vertices (J × 3V floats) and
 * the n_coef floats and n_region ints computed with them.  0 when dir
 * holds them for key with these sizes and every float finite; -1
 * otherwise (the arrays may have been written). */
int fg_deform_shapes_load(const char *dir, uint64_t key, size_t V, size_t J, float *shapes, size_t n_coef, float *coef,
                          size_t n_region, int32_t *region);

/* Write them for key atomically (best effort). */
void fg_deform_shapes_store(const char *dir, uint64_t key, size_t V, size_t J, const float *shapes, size_t n_coef,
                            const float *coef, size_t n_region, const int32_t *region);

#endif
