/* What the edits tests share: checks, the built plugins, JSON as text. */
#ifndef FE_EDITS_TEST_H
#define FE_EDITS_TEST_H


#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_history.h"
#include "fg_graph.h"
#include "fg_check.h"

static inline fg_registry *test_registry(void) {
    fg_registry *r = fg_registry_new();
    fg_registry_load_dir(r, FG_PLUGIN_BUILD_DIR);
    return r;
}

/* The compact JSON of v, then v freed; "(null)" for NULL. */
static inline char *test_json(cJSON *v) {
    char *s = v ? cJSON_PrintUnformatted(v) : NULL;
    cJSON_Delete(v);
    return s ? s : strdup("(null)");
}

#define CHECK_JSON(value, expected)    \
    do {                               \
        char *got_ = test_json(value); \
        CHECK_STR(got_, expected);     \
        free(got_);                    \
    } while (0)

/* A refusal: NULL and a reason containing `part`. */
#define CHECK_REFUSED(value, why, part) \
    do {                                \
        cJSON *v_ = (value);            \
        CHECK(v_ == NULL);              \
        cJSON_Delete(v_);               \
        CHECK_CONTAINS(why, part);      \
    } while (0)

static inline cJSON *J(const char *text) {
    cJSON *v = cJSON_Parse(text);
    if (!v) fprintf(stderr, "bad test JSON: %s\n", text);
    return v;
}

/* The plan of the document builds (every node validates). */
static inline fg_plan *test_plan(const fe_doc *doc, const fg_registry *reg) {
    fg_diags d = {0};
    fg_plan_opts o = {.out_dir = FE_TEST_WORK "/out"};
    fg_plan *p = fg_plan_build(fe_doc_graph(doc), reg, &o, &d);
    if (!p) fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return p;
}

static inline fe_doc *test_open(const fg_registry *reg, const char *path) {
    fg_diags d = {0};
    fe_doc *doc = fe_doc_open(reg, path, &d);
    if (!doc) fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    return doc;
}

#endif
