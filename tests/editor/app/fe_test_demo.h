/* Building graphs/demo.json from an empty canvas with real input, shared
 * by the scripted tests. */
#ifndef FE_TEST_DEMO_H
#define FE_TEST_DEMO_H

#include <cjson/cJSON.h>

#include "fe_test_driver.h"

/* The demo's node ids and the ids the editor gave the nodes it added. */
typedef struct fe_demo_map {
    char **demo_ids, **ids;
    size_t count;
} fe_demo_map;

/* Build the graph in `graph_path` (its nodes, params and links) in an
 * empty editor: each node added through the palette (Tab, its type,
 * Enter) at a grid cell, its params set through the model (the params
 * panel is tested on its own), then every link dragged port to port. */
void fe_demo_build(fe_app *app, const char *graph_path, fe_demo_map *map);
void fe_demo_map_free(fe_demo_map *map);
/* 1 when the document's nodes equal the graph file's nodes (types,
 * params, inputs) once its ids are renamed through map; else 0 and the
 * first difference printed. */
int fe_demo_equal(const fe_app *app, const char *graph_path, const fe_demo_map *map);

#endif
