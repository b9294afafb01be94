#define _POSIX_C_SOURCE 200809L
#include "fg_node_ports.h"

#include "fg_crash_guard.h"
#include "fg_error.h"
#include "fg_graph.h"
#include "fg_host.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A ports() result is plugin output: check it as the plan does. */
static const char *check_ports(const fg_port_desc *a, size_t n, int input) {
    if (n && (!a || a[0].struct_size < sizeof(fg_port_desc))) return "a NULL or too small port array";
    for (size_t i = 0; i < n; i++) {
        if (!fg_is_ident(a[i].id)) return "a malformed port id";
        int t = a[i].type;
        if (!((t > FG_TYPE_NONE && t < FG_TYPE_COUNT_) || (input && t == FG_TYPE_ANY))) return "an unknown port type";
        for (size_t j = 0; j < i; j++)
            if (strcmp(a[j].id, a[i].id) == 0) return "a duplicate port id";
    }
    return NULL;
}

/* Parse every param of t from params (defaults for those not set).  With
 * `defaults` the values are the type's defaults alone, and a fault is the
 * plugin's. */
static int parse_params(const fg_node_type *t, const cJSON *params, int defaults, const char *base_dir,
                        const char *out_dir, fg_param_value *values, char **strings, char **why) {
    const fg_node_desc *nd = t->desc;
    for (size_t i = 0; i < nd->param_count; i++) {
        const fg_param_desc *pd = fg_desc_param(nd, i);
        const cJSON *item = cJSON_IsObject(params) ? cJSON_GetObjectItemCaseSensitive(params, pd->id) : NULL;
        cJSON *deflt = NULL;
        if (!item && pd->required) {
            *why = defaults ? fg_strfmt("they depend on the required param \"%s\"", pd->id)
                            : fg_strfmt("missing required param \"%s\"", pd->id);
            return -1;
        }
        if (!item) item = deflt = cJSON_Parse(pd->default_json);
        char *printed = item ? cJSON_PrintUnformatted(item) : NULL;
        char *bad = NULL;
        int rc = !item ||
                 fg_param_parse(pd, item, printed ? printed : "?", base_dir, out_dir, 1, &values[i], &strings[i], &bad);
        if (rc && defaults)
            *why = fg_strfmt("the default of param \"%s\" is invalid: %s (plugin bug)", pd->id, bad ? bad : "not JSON");
        else if (rc) *why = fg_strfmt("param \"%s\": %s", pd->id, bad ? bad : "not valid JSON");
        free(bad);
        cJSON_free(printed);
        cJSON_Delete(deflt);
        if (rc) return -1;
    }
    return 0;
}

/* t's ports for params (the defaults alone with `defaults`). */
static int node_ports(const fg_node_type *t, const cJSON *params, const char *base_dir, int defaults,
                      fg_default_ports *dp, char **why) {
    const fg_node_desc *nd = t->desc;
    memset(dp, 0, sizeof *dp);
    *why = NULL;
    if (!nd->ports) {
        dp->inputs = nd->inputs;
        dp->outputs = nd->outputs;
        dp->input_count = nd->input_count;
        dp->output_count = nd->output_count;
        return 0;
    }
    size_t n = nd->param_count;
    fg_param_value *values = calloc(n ? n : 1, sizeof *values);
    char **strings = calloc(n ? n : 1, sizeof *strings);
    char *cwd = getcwd(NULL, 0);
    const char *base = base_dir ? base_dir : cwd;
    char *out = base ? fg_path_join_normalize(base, "out") : NULL;
    int rc = -1;
    if (!values || !strings || !base || !out) {
        *why = fg_strdup("out of memory");
        goto done;
    }
    if (parse_params(t, params, defaults, base, out, values, strings, why)) goto done;
    fg_params fp = {n, values, nd->params};
    fg_host_ctx h;
    fg_host_init(&h, defaults ? "inspect" : "ports", t->full_id, t->plugin, 0);
    h.log_level = FG_LOG_WARN;
    fg_port_list list = {0};
    fg_host_begin_call(&h);
    h.tracking = 1;
    fg_plugin_call outer =
        fg_plugin_call_enter(t->plugin ? t->plugin->file : NULL, "node type", t->full_id, "ports", &h);
    int prc = nd->ports(&fp, &list, &h.host);
    fg_plugin_call_leave(outer);
    h.tracking = 0;
    dp->mem = h.tracked;
    dp->mem_count = h.tracked_count;
    h.tracked = NULL;
    h.tracked_count = h.tracked_cap = 0;
    const char *bad = NULL;
    if (prc != FG_OK) {
        const char *msg = h.error ? h.error : defaults ? "no message" : "ports() failed without a message";
        *why = defaults ? fg_strfmt("ports() failed for the default params: %s", msg) : fg_strdup(msg);
    } else if ((bad = check_ports(list.inputs, list.input_count, 1)) ||
               (bad = check_ports(list.outputs, list.output_count, 0))) {
        *why = fg_strfmt("ports() returned %s (plugin bug)", bad);
    } else {
        dp->inputs = list.inputs;
        dp->outputs = list.outputs;
        dp->input_count = list.input_count;
        dp->output_count = list.output_count;
        rc = 0;
    }
    fg_host_cleanup(&h);
    if (rc) fg_default_ports_free(dp);
done:
    for (size_t i = 0; strings && i < n; i++) free(strings[i]);
    free(strings);
    free(values);
    free(cwd);
    free(out);
    return rc;
}

int fg_node_ports_get(const fg_node_type *t, const cJSON *params, const char *base_dir, fg_default_ports *dp,
                      char **why) {
    return node_ports(t, params, base_dir, 0, dp, why);
}

int fg_default_ports_get(const fg_node_type *t, fg_default_ports *dp, char **why) {
    return node_ports(t, NULL, NULL, 1, dp, why);
}

void fg_default_ports_free(fg_default_ports *dp) {
    fg_host_free_tracked(dp->mem, dp->mem_count);
    memset(dp, 0, sizeof *dp);
}
