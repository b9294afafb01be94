/* fg.probe/1: a sink that writes whatever reaches its input as .npy + .json
 * files, so any stage's output can be checked without facegraph. */
#include <facegraph/plugin.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fg_probe_core.h"

static const fg_param_desc probe_params[] = {
    FG_PARAM_OUTPUT_REQUIRED("path",
                             "Output path without extension, under --out: writes PATH.json and PATH.npy (one array) or "
                             "PATH.<array>.npy (several)."),
};

static const fg_port_desc probe_inputs[] = {
    FG_INPUT("in", FG_TYPE_ANY, "Any buffer."),
};

/* Write one file through the host's atomic output protocol. */
static int write_file(const fg_host *h, const char *path, const fg_probe_array *arr, const char *json) {
    const char *tmp = h->output_begin(h, path);
    if (!tmp) return FG_EIO;
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        h->error(h, NULL, "cannot write %s: %s", path, strerror(errno));
        h->output_abort(h, path);
        return FG_EIO;
    }
    int bad = arr ? fg_npy_write(f, arr->descr, arr->elem_size, arr->ndim, arr->shape, arr->data)
                  : (fputs(json, f) < 0 || fputc('\n', f) < 0);
    if (fclose(f)) bad = 1;
    if (bad) {
        h->error(h, NULL, "cannot write %s: %s", path, strerror(errno));
        h->output_abort(h, path);
        return FG_EIO;
    }
    return h->output_commit(h, path);
}

static int probe_process(void *instance, const fg_params *params, const fg_buffer *const *inputs, fg_buffer **outputs,
                         const fg_host *h) {
    (void)instance;
    (void)outputs;
    const char *base = fg_param(params, "path")->s;
    const fg_buffer *b = inputs[0];
    if (!base || !*base) {
        h->error(h, "params.path", "path is empty");
        return FG_EINVAL;
    }
    fg_probe_array arrays[FG_PROBE_MAX_ARRAYS];
    size_t n = fg_probe_arrays(b, arrays);
    cJSON *meta = fg_probe_json(b);
    if (!meta) {
        h->error(h, NULL, "cannot describe a buffer of type %u", b->type);
        return FG_EINVAL;
    }
    cJSON *files = cJSON_AddObjectToObject(meta, "arrays");
    int rc = FG_OK;
    size_t blen = strlen(base);
    for (size_t i = 0; i < n && rc == FG_OK; i++) {
        char *path = malloc(blen + (arrays[i].name ? strlen(arrays[i].name) : 0) + 8);
        if (!path) {
            rc = FG_ENOMEM;
            break;
        }
        if (arrays[i].name) sprintf(path, "%s.%s.npy", base, arrays[i].name);
        else sprintf(path, "%s.npy", base);
        const char *leaf = strrchr(path, '/');
        cJSON_AddStringToObject(files, arrays[i].name ? arrays[i].name : "data", leaf ? leaf + 1 : path);
        rc = write_file(h, path, &arrays[i], NULL);
        free(path);
    }
    if (rc == FG_OK) {
        char *text = cJSON_Print(meta);
        char *path = malloc(blen + 6);
        if (!text || !path) rc = FG_ENOMEM;
        else {
            sprintf(path, "%s.json", base);
            rc = write_file(h, path, NULL, text);
        }
        free(path);
        cJSON_free(text);
    }
    cJSON_Delete(meta);
    if (rc == FG_ENOMEM) h->error(h, NULL, "out of memory");
    return rc;
}

static const fg_node_desc probe_node =
    FG_NODE("fg.probe", 1, 0, "Probe", "output",
            "Writes its input to files: numeric arrays as NumPy .npy, metadata and structured data "
            "(phonemes, names, text) as JSON.",
            FG_NODE_PARAMS(probe_params), FG_NODE_INPUTS(probe_inputs), .process = probe_process);

static const fg_node_desc *const probe_nodes[] = {&probe_node};

FG_PLUGIN("fg.probe", "0.1.0", "Probe sink: any buffer to .npy and .json files", probe_nodes, 1, NULL, 0);
