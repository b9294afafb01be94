/* facegraph-editor [GRAPH]: the node editor's window. */
#include <stdio.h>
#include <string.h>

#include "fe_app.h"

int main(int argc, char **argv) {
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            puts("usage: facegraph-editor [--size WxH] [--ui-scale S] [--no-eval] [--hidden] [GRAPH]\n"
                 "Opens GRAPH (or an empty graph) in the node editor; F1 in the window lists the shortcuts.\n"
                 "See docs/editor.md.");
            return 0;
        }
    char err[512];
    fe_app *app = fe_app_new(argc, argv, err, sizeof err);
    if (!app) {
        fprintf(stderr, "facegraph-editor: %s\n", err);
        return 2;
    }
    while (fe_app_frame(app)) {}
    fe_app_free(app);
    return 0;
}
