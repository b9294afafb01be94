/* OpenBLAS and LAPACKE load on the first routine that needs them, not
 * with the plugin: a graph that never factorises never pays their
 * start-up.  argv[1] is a plugin file that links lib/numerics
 * (fg_expression.so); loading it must map neither library, and the first
 * fg_pca must.
 *
 * usage: test_blas_on_demand PLUGIN_FILE */
#define _GNU_SOURCE
#include "fg_check.h"
#include "fg_linalg.h"

#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

/* Whether a mapped file's name contains `part` (/proc/self/maps). */
static int mapped(const char *part) {
    FILE *f = fopen("/proc/self/maps", "r");
    if (!f) return -1;
    char line[4096];
    int found = 0;
    while (!found && fgets(line, sizeof line, f)) found = strstr(line, part) != NULL;
    fclose(f);
    return found;
}

int main(int argc, char **argv) {
    REQUIRE(argc == 2, "usage: test_blas_on_demand PLUGIN_FILE");
    REQUIRE(mapped("libopenblas") == 0 && mapped("liblapacke") == 0, "BLAS mapped before anything was loaded");
    void *plugin = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    REQUIRE(plugin, "cannot load %s: %s", argv[1], dlerror());
    CHECK(mapped("libopenblas") == 0, "loading %s mapped OpenBLAS", argv[1]);
    CHECK(mapped("liblapacke") == 0, "loading %s mapped LAPACKE", argv[1]);
    const float data[] = {1, 0, 0, 2, 1, 0, 3, 0, 1, 4, 1, 1};
    double mean[3], basis[3], variance[1];
    CHECK(fg_pca(data, 4, 3, 1, mean, basis, variance, NULL) == FG_OK, "PCA failed: %s",
          fg_linalg_error() ? fg_linalg_error() : "LAPACK error");
    CHECK(fg_linalg_error() == NULL, "%s", fg_linalg_error());
    CHECK(mapped("libopenblas") == 1 && mapped("liblapacke") == 1, "the first PCA did not load OpenBLAS and LAPACKE");
    dlclose(plugin);
    TEST_DONE();
}
