/* Every node that draws the head declares the same camera params: the
 * render, playback and video-export plugins are loaded through the
 * registry, as the runner loads them, and their yaw, pitch, distance and
 * fov descriptors must agree field by field with fg.render.frames/1's. */
#include "fg_registry.h"
#include "fg_check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const plugin_files[] = {"fg_render.so", "fg_playback.so", "fg_export.so"};
static const char *const drawing_nodes[] = {"fg.render.frames/1", "fg.playback/1", "fg.export.video/1"};
static const char *const camera_params[] = {"yaw", "pitch", "distance", "fov"};

static const fg_param_desc *find_param(const fg_node_desc *d, const char *id) {
    for (size_t i = 0; i < d->param_count; i++)
        if (strcmp(fg_desc_param(d, i)->id, id) == 0) return fg_desc_param(d, i);
    return NULL;
}

static int same_text(const char *a, const char *b) { return (!a && !b) || (a && b && strcmp(a, b) == 0); }

/* One line per field that differs, naming the node and the param. */
static void check_same(const char *node, const fg_param_desc *p, const fg_param_desc *ref) {
    int ok = 1;
    if (p->type != ref->type || p->required != ref->required) ok = 0;
    if (p->min != ref->min || p->max != ref->max) {
        fprintf(stderr, "%s %s: range [%g, %g], fg.render.frames/1 has [%g, %g]\n", node, p->id, p->min, p->max,
                ref->min, ref->max);
        ok = 0;
    }
    if (!same_text(p->default_json, ref->default_json)) {
        fprintf(stderr, "%s %s: default %s, fg.render.frames/1 has %s\n", node, p->id, p->default_json,
                ref->default_json);
        ok = 0;
    }
    if (!same_text(p->unit, ref->unit) || !same_text(p->doc, ref->doc)) {
        fprintf(stderr, "%s %s: unit or doc differs from fg.render.frames/1's\n", node, p->id);
        ok = 0;
    }
    CHECK(ok);
}

int main(void) {
    fg_registry *r = fg_registry_new();
    for (size_t i = 0; i < sizeof plugin_files / sizeof *plugin_files; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", FG_PLUGIN_BUILD_DIR, plugin_files[i]);
        const char *reason = NULL;
        CHECK(fg_registry_load_file(r, path, &reason) == 0);
        if (reason) fprintf(stderr, "%s: %s\n", path, reason);
    }
    const fg_node_desc *ref = NULL;
    for (size_t n = 0; n < sizeof drawing_nodes / sizeof *drawing_nodes; n++) {
        char *why = NULL;
        const fg_node_type *t = fg_registry_find(r, drawing_nodes[n], &why);
        if (!t) {
            fprintf(stderr, "%s\n", why ? why : drawing_nodes[n]);
            free(why);
            CHECK(t != NULL);
            continue;
        }
        if (!ref) ref = t->desc;
        for (size_t c = 0; c < sizeof camera_params / sizeof *camera_params; c++) {
            const fg_param_desc *p = find_param(t->desc, camera_params[c]);
            const fg_param_desc *q = ref ? find_param(ref, camera_params[c]) : NULL;
            if (!p) fprintf(stderr, "%s has no param %s\n", drawing_nodes[n], camera_params[c]);
            CHECK(p && q);
            if (p && q) check_same(drawing_nodes[n], p, q);
        }
    }
    fg_registry_free(r);
    TEST_DONE();
}
