/* fg_lapack — OpenBLAS and LAPACKE, loaded on first use.
 *
 * Most graphs never call LAPACK (the viseme table is built at compile time;
 * only making an expression database or binding a new head factorises), yet
 * linking OpenBLAS costs every process that loads a plugin ~8 ms: its
 * constructor detects the CPU, starts its threads and maps its buffers.  So
 * the few routines fg_linalg uses are looked up with dlopen/dlsym the first
 * time one is needed, once per process. */
#ifndef FG_LAPACK_H
#define FG_LAPACK_H
#include <cblas.h>
#include <lapacke.h>

typedef struct fg_lapack {
    __typeof__(cblas_dsyrk) *dsyrk;
    __typeof__(LAPACKE_dsyevr) *dsyevr;
    __typeof__(LAPACKE_dgesvd) *dgesvd;
    __typeof__(openblas_get_num_threads) *get_num_threads;
    __typeof__(openblas_set_num_threads) *set_num_threads;
} fg_lapack;

/* The routines, or NULL when a library or symbol is missing (then
 * fg_lapack_error() says which).  Thread-safe. */
const fg_lapack *fg_lapack_get(void);
const char *fg_lapack_error(void);

#endif
