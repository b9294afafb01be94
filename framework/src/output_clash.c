#define _XOPEN_SOURCE 700 /* realpath */
/* Outputs that would overwrite what the graph reads, or each other: the
 * graph file itself, a file a PATH param names, another node's output.
 * Paths are compared by the directory entry they reach, with links in the
 * way resolved where the folders exist. */
#include "fg_error.h"
#include "fg_graph.h"
#include "fg_host.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The physical name of the entry `path` (absolute, normalised) reaches: a
 * file read follows its last link (`follow_last`); a written one replaces
 * that entry.  Falls back to the normalised path where nothing exists. */
static char *entry_of(const char *path, int follow_last) {
    if (follow_last) {
        char *r = realpath(path, NULL);
        if (r) return r;
    }
    const char *slash = strrchr(path, '/');
    char *dir = fg_strfmt("%.*s", (int)(slash - path), path);
    char *rdir = dir ? realpath(*dir ? dir : "/", NULL) : NULL;
    char *out = rdir ? fg_strfmt("%s/%s", strcmp(rdir, "/") ? rdir : "", slash + 1) : fg_strdup(path);
    free(dir);
    free(rdir);
    return out;
}

typedef struct file_use {
    char *entry;
    const char *path; /* as resolved by the params: what messages show */
    const char *node, *param;
    int output;
} file_use;

static void diag_clash(const fg_graph *g, fg_diags *d, const file_use *out, const file_use *other) {
    const char *shown = out->path;
    char *at = fg_strfmt("nodes.%s.params.%s", out->node, out->param);
    if (!other) fg_graph_diag(g, d, at ? at : "", 0, "output %s would overwrite the graph file itself", shown);
    else if (other->output)
        fg_graph_diag(g, d, at ? at : "", 0, "output %s is also written by node '%s' (params.%s)", shown, other->node,
                      other->param);
    else
        fg_graph_diag(g, d, at ? at : "", 0, "output %s would overwrite a file that node '%s' reads (params.%s)", shown,
                      other->node, other->param);
    free(at);
}

static int by_entry_then_order(const void *x, const void *y) {
    const file_use *a = *(const file_use *const *)x, *b = *(const file_use *const *)y;
    int c = strcmp(a->entry, b->entry);
    return c ? c : (a < b ? -1 : a > b);
}

void fg_plan_check_output_clashes(const fg_graph *g, const fg_plan *p, fg_diags *d) {
    size_t n = 0;
    for (size_t i = 0; i < p->node_count; i++)
        if (p->nodes[i].type && p->nodes[i].strings) n += p->nodes[i].params.count;
    file_use *uses = calloc(n ? n : 1, sizeof *uses);
    if (!uses) return;
    size_t k = 0;
    for (size_t i = 0; i < p->node_count; i++) {
        const fg_plan_node *pn = &p->nodes[i];
        if (!pn->type || !pn->strings) continue;
        for (size_t j = 0; j < pn->params.count; j++) {
            const fg_param_desc *pd = fg_desc_param(pn->type->desc, j);
            const char *s = pn->strings[j];
            if (!s || !*s || (pd->type != FG_PARAM_PATH && pd->type != FG_PARAM_OUTPUT)) continue;
            int output = pd->type == FG_PARAM_OUTPUT;
            uses[k] = (file_use){entry_of(s, !output), s, pn->id, pd->id, output};
            if (uses[k].entry) k++;
        }
    }
    char *graph = NULL;
    if (fg_graph_name(g)) {
        char *cwd = getcwd(NULL, 0);
        char *norm = fg_path_join_normalize(cwd ? cwd : "/", fg_graph_name(g));
        graph = norm ? entry_of(norm, 1) : NULL;
        free(norm);
        free(cwd);
    }
    /* Uses sorted by entry, so each output meets only the uses of its own
     * entry (n log n in the graph's size); reported in graph order. */
    const file_use **by_entry = malloc((k ? k : 1) * sizeof *by_entry);
    for (size_t i = 0; by_entry && i < k; i++) by_entry[i] = &uses[i];
    if (by_entry) qsort(by_entry, k, sizeof *by_entry, by_entry_then_order);
    for (size_t a = 0; by_entry && a < k; a++) {
        if (!uses[a].output) continue;
        if (graph && strcmp(uses[a].entry, graph) == 0) diag_clash(g, d, &uses[a], NULL);
        size_t lo = 0, hi = k; /* the first use whose entry is not below a's */
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (strcmp(by_entry[mid]->entry, uses[a].entry) < 0) lo = mid + 1;
            else hi = mid;
        }
        for (size_t i = lo; i < k && strcmp(by_entry[i]->entry, uses[a].entry) == 0; i++) {
            size_t b = (size_t)(by_entry[i] - uses);
            /* Each pair of outputs once: at the later one. */
            if (b == a || (uses[b].output && b > a)) continue;
            diag_clash(g, d, &uses[a], &uses[b]);
        }
    }
    free(by_entry);
    for (size_t i = 0; i < k; i++) free(uses[i].entry);
    free(uses);
    free(graph);
}
