/* What the model tests share: checks (tests/support/fg_check.h), the
 * built plugins, and small file helpers. */
#ifndef FE_MODEL_TEST_H
#define FE_MODEL_TEST_H

#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_history.h"
#include "fe_recovery.h"
#include "fe_selection.h"
#include "fg_check.h"

/* The built-in plugins of this build. */
static inline fg_registry *test_registry(void) {
    fg_registry *r = fg_registry_new();
    fg_registry_load_dir(r, FG_PLUGIN_BUILD_DIR);
    return r;
}

static inline char *test_read(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

static inline int test_write(const char *path, const char *text) {
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    int ok = fputs(text, f) >= 0;
    return fclose(f) == 0 && ok ? 0 : -1;
}

/* All diagnostics as one string (for CHECKs on messages), malloc'ed. */
static inline char *test_diags_text(const fg_diags *d) {
    char *all = fg_strdup("");
    for (size_t i = 0; all && i < d->count; i++) {
        char *line = fg_diag_format(&d->items[i]);
        char *n = fg_strfmt("%s%s\n", all, line ? line : "");
        free(line);
        free(all);
        all = n;
    }
    return all;
}

#endif
