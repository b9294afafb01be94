/* facegraph-editor [GRAPH]: the node editor's window. */
#include <stdio.h>

#include "fe_app.h"

int main(int argc, char **argv) {
    char err[512];
    fe_app *app = fe_app_new(argc, argv, err, sizeof err);
    if (!app) {
        fprintf(stderr, "facegraph-editor: %s\n", err);
        return 2;
    }
    while (fe_app_frame(app)) {
    }
    fe_app_free(app);
    return 0;
}
