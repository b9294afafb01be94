/* fe_test_demo.c — building a graph file's graph with real input. */
#include "fe_test_demo.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_doc.h"
#include "fe_history.h"

static cJSON *load_nodes(const char *path, cJSON **root) {
    char *text = fe_test_read_file(path);
    *root = text ? cJSON_Parse(text) : NULL;
    free(text);
    cJSON *nodes = cJSON_GetObjectItemCaseSensitive(*root, "nodes");
    if (!cJSON_IsObject(nodes)) {
        fprintf(stderr, "fe_test: cannot read the nodes of %s\n", path);
        exit(1);
    }
    return nodes;
}

static const char *mapped(const fe_demo_map *map, const char *demo_id) {
    for (size_t i = 0; i < map->count; i++)
        if (!strcmp(map->demo_ids[i], demo_id)) return map->ids[i];
    return NULL;
}

/* Grid cells in world units, for a view zoomed out to fit five columns. */
static fe_vec2 cell(size_t i) { return (fe_vec2){40 + (float)(i % 5) * 520, 40 + (float)(i / 5) * 380}; }

static void set_params(fe_app *app, const char *id, const cJSON *params) {
    const cJSON *p;
    if (!cJSON_IsObject(params)) return;
    fe_history_begin(app->history, app->doc, "Set params");
    cJSON_ArrayForEach(p, params) fe_doc_set_param(app->doc, id, p->string, cJSON_Duplicate(p, 1));
    fe_history_end(app->history, app->doc);
    fe_test_frames(app, 1);
}

void fe_demo_build(fe_app *app, const char *graph_path, fe_demo_map *map) {
    cJSON *root, *nodes = load_nodes(graph_path, &root), *n;
    size_t count = (size_t)cJSON_GetArraySize(nodes);
    map->demo_ids = calloc(count, sizeof *map->demo_ids);
    map->ids = calloc(count, sizeof *map->ids);
    map->count = 0;
    /* Zoom out about the canvas's top-left so the world origin stays put. */
    fe_test_wheel(app, (fe_vec2){1, 1}, -4);
    cJSON_ArrayForEach(n, nodes) {
        const char *type = cJSON_GetObjectItemCaseSensitive(n, "type")->valuestring;
        fe_vec2 at = fe_test_world_to_window(app, cell(map->count));
        char *id = fe_test_add_node(app, at, type);
        CHECK(!strcmp(fe_doc_node_type_id(app->doc, id), type));
        map->demo_ids[map->count] = fg_strdup(n->string);
        map->ids[map->count++] = id;
        set_params(app, id, cJSON_GetObjectItemCaseSensitive(n, "params"));
    }
    cJSON_ArrayForEach(n, nodes) {
        const cJSON *in, *inputs = cJSON_GetObjectItemCaseSensitive(n, "inputs");
        cJSON_ArrayForEach(in, inputs) {
            char src[128];
            snprintf(src, sizeof src, "%s", in->valuestring);
            char *dot = strchr(src, '.');
            *dot = 0;
            fe_test_connect(app, mapped(map, src), dot + 1, mapped(map, n->string), in->string);
        }
    }
    cJSON_Delete(root);
}

void fe_demo_map_free(fe_demo_map *map) {
    for (size_t i = 0; i < map->count; i++) {
        free(map->demo_ids[i]);
        free(map->ids[i]);
    }
    free(map->demo_ids);
    free(map->ids);
}

static int differs(const char *what, const char *id, const cJSON *want, const cJSON *got) {
    if ((!want && !got) || cJSON_Compare(want, got, 1)) return 0;
    char *a = want ? cJSON_PrintUnformatted(want) : NULL, *b = got ? cJSON_PrintUnformatted(got) : NULL;
    fprintf(stderr, "node %s: %s differ: want %s, got %s\n", id, what, a ? a : "nothing", b ? b : "nothing");
    free(a);
    free(b);
    return 1;
}

int fe_demo_equal(const fe_app *app, const char *graph_path, const fe_demo_map *map) {
    cJSON *root, *nodes = load_nodes(graph_path, &root), *n;
    char *text = fe_doc_text(app->doc);
    cJSON *doc = cJSON_Parse(text), *got_nodes = cJSON_GetObjectItemCaseSensitive(doc, "nodes");
    free(text);
    int same = cJSON_GetArraySize(nodes) == cJSON_GetArraySize(got_nodes);
    if (!same) fprintf(stderr, "want %d nodes, got %d\n", cJSON_GetArraySize(nodes), cJSON_GetArraySize(got_nodes));
    cJSON_ArrayForEach(n, nodes) {
        if (!same) break;
        const char *id = mapped(map, n->string);
        cJSON *got = id ? cJSON_GetObjectItemCaseSensitive(got_nodes, id) : NULL;
        if (!got) {
            fprintf(stderr, "node %s is missing\n", n->string);
            same = 0;
            break;
        }
        /* The file's inputs with their sources renamed. */
        cJSON *want_inputs = cJSON_Duplicate(cJSON_GetObjectItemCaseSensitive(n, "inputs"), 1), *in;
        cJSON_ArrayForEach(in, want_inputs) {
            char src[128];
            snprintf(src, sizeof src, "%s", in->valuestring);
            char *dot = strchr(src, '.');
            *dot = 0;
            char renamed[256];
            snprintf(renamed, sizeof renamed, "%s.%s", mapped(map, src), dot + 1);
            cJSON_SetValuestring(in, renamed);
        }
        const cJSON *got_inputs = cJSON_GetObjectItemCaseSensitive(got, "inputs");
        const cJSON *want_params = cJSON_GetObjectItemCaseSensitive(n, "params");
        const cJSON *got_params = cJSON_GetObjectItemCaseSensitive(got, "params");
        /* No inputs / params and an empty object are the same thing. */
        if (got_inputs && !got_inputs->child && !want_inputs) got_inputs = NULL;
        if (got_params && !got_params->child && !want_params) got_params = NULL;
        if (differs("types", n->string, cJSON_GetObjectItemCaseSensitive(n, "type"),
                    cJSON_GetObjectItemCaseSensitive(got, "type")) ||
            differs("params", n->string, want_params, got_params) ||
            differs("inputs", n->string, want_inputs, got_inputs))
            same = 0;
        cJSON_Delete(want_inputs);
    }
    cJSON_Delete(doc);
    cJSON_Delete(root);
    return same;
}
