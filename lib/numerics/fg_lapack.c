/* fg_lapack — OpenBLAS and LAPACKE on first use (see fg_lapack.h). */
#include "fg_lapack.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>

static fg_lapack routines;
static const fg_lapack *loaded;
static char load_error[512];
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* RTLD_LOCAL: the symbols stay out of the global namespace, so a plugin
 * or host with its own BLAS keeps it. */
static void *open_library(const char *soname) {
    void *h = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
    if (!h && !load_error[0]) {
        const char *e = dlerror();
        snprintf(load_error, sizeof load_error, "cannot load %s: %s", soname, e ? e : "unknown error");
    }
    return h;
}

static void *symbol(void *h, const char *soname, const char *name) {
    void *p = h ? dlsym(h, name) : NULL;
    if (h && !p && !load_error[0]) snprintf(load_error, sizeof load_error, "%s has no %s", soname, name);
    return p;
}

static void load(void) {
    void *blas = open_library(FG_OPENBLAS_SONAME), *lapacke = open_library(FG_LAPACKE_SONAME);
    *(void **)&routines.dsyrk = symbol(blas, FG_OPENBLAS_SONAME, "cblas_dsyrk");
    *(void **)&routines.get_num_threads = symbol(blas, FG_OPENBLAS_SONAME, "openblas_get_num_threads");
    *(void **)&routines.set_num_threads = symbol(blas, FG_OPENBLAS_SONAME, "openblas_set_num_threads");
    *(void **)&routines.dsyevr = symbol(lapacke, FG_LAPACKE_SONAME, "LAPACKE_dsyevr");
    *(void **)&routines.dgesvd = symbol(lapacke, FG_LAPACKE_SONAME, "LAPACKE_dgesvd");
    /* Kept open for the process's life either way: a half-loaded pair is
     * never offered. */
    if (!load_error[0]) loaded = &routines;
}

const fg_lapack *fg_lapack_get(void) {
    pthread_once(&once, load);
    return loaded;
}

const char *fg_lapack_error(void) {
    pthread_once(&once, load);
    return load_error[0] ? load_error : NULL;
}
