#define _POSIX_C_SOURCE 200809L
#include "fg_cli.h"
#include "fg_clock.h"
#include "fg_batch_run.h"
#include "fg_buffer.h"
#include "fg_cache_cmd.h"
#include "fg_espeak_ready.h"
#include "fg_crash_guard.h"
#include "fg_default_ports.h"
#include "fg_error.h"
#include "fg_fs.h"
#include "fg_graph.h"
#include "fg_host.h"
#include "fg_node_cache.h"
#include "fg_registry.h"
#include "fg_runtime.h"
#include "fg_suggest.h"

#include <cjson/cJSON.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "check_plugin.h"

#ifndef FG_VERSION
#define FG_VERSION "0.0.0"
#endif

static const char *const type_names[] = {"bool", "int",    "float", "enum",   "string",
                                         "path", "output", "curve", "layout", "list"};

static const char *param_type(int t) { return t >= 0 && t <= FG_PARAM_LIST ? type_names[t] : "?"; }

/* Types whose min/max mean something: numbers, and a list's elements. */
static int param_ranged(const fg_param_desc *p) {
    return p->min <= p->max && (p->type == FG_PARAM_INT || p->type == FG_PARAM_FLOAT || p->type == FG_PARAM_LIST);
}

static void usage(FILE *f, const fg_registry *r) {
    fprintf(f, "usage: facegraph <command> [args]\n"
               "\n"
               "commands:\n"
               "  run GRAPH [--out DIR] [--set node.param=value]... [--allow-outside-out]\n"
               "            [--report] [--quiet]      validate and evaluate a graph\n"
               "            [--no-cache] [--cache-dir DIR]  node outputs are reused from the\n"
               "                                      disk cache (~/.cache/facegraph/nodes)\n"
               "            [--fps N] [--skip NODE]   one frame rate for the graph; leave a node out\n"
               "  validate GRAPH [--set ...] [--out DIR] [--allow-outside-out] [--fps N] [--skip NODE]\n"
               "                                      check a graph, run nothing\n"
               "  plugins [--json]                    what loaded, and what did not and why\n"
               "  inspect TYPE [--json]               a node type's params and ports\n"
               "  check-plugin FILE.so                check a plugin against the ABI\n"
               "  cache info | clear [--nodes|--all]  sizes of facegraph's cache files; remove them\n"
               "  batch MANIFEST --graph TEMPLATE [--out DIR] [--jobs N] [--shard K/N]\n"
               "                                      one template over many lines (CSV, JSON Lines)\n");
    size_t nc = r ? fg_registry_command_count(r) : 0;
    for (size_t i = 0; i < nc; i++) {
        const fg_plugin *owner;
        const fg_command_desc *c = fg_registry_command_at(r, i, &owner);
        fprintf(f, "  %-34s  %s (%s)\n", c->name, c->summary ? c->summary : "", owner->entry->id);
    }
    fprintf(f,
            "  --help, --version\n"
            "\n"
            "facegraph COMMAND --help says a command's arguments.\n"
            "Outputs go under --out (default out/).  Plugins load from $FACEGRAPH_PLUGIN_PATH,\n"
            "then %s, then <bindir>/../lib/facegraph/plugins.\n"
            "Exit codes: 0 ok, 1 a stage failed at run time, 2 invalid input.\n",
            FG_INSTALL_PLUGIN_DIR);
}

static const char run_help[] =
    "usage: facegraph run GRAPH [options]\n"
    "Validate a graph, then evaluate it.\n"
    "\n"
    "options:\n"
    "  --out DIR                outputs go under DIR (default out/)\n"
    "  --set NODE.PARAM=VALUE   override a param; repeatable\n"
    "  --allow-outside-out      let outputs name paths outside --out\n"
    "  --fps N                  the graph's frame rate (24, 25, 30, 50, 60 or 100): every\n"
    "                           node with an `fps` param that does not set it follows it\n"
    "  --skip NODE              leave NODE out of the run (e.g. the video); repeatable\n"
    "  --report                 print each node's status, time and bytes\n"
    "  --quiet, -q              no progress bar, log lines or summary\n"
    "  --no-cache               keep node outputs in memory only\n"
    "  --cache-dir DIR          the node cache's directory (default ~/.cache/facegraph/nodes)\n"
    "  --help, -h               this help\n";

static const char validate_help[] = "usage: facegraph validate GRAPH [options]\n"
                                    "Check a graph (types, params, links, outputs); run nothing.\n"
                                    "\n"
                                    "options:\n"
                                    "  --out DIR                where outputs would go (default out/)\n"
                                    "  --set NODE.PARAM=VALUE   override a param; repeatable\n"
                                    "  --allow-outside-out      let outputs name paths outside --out\n"
                                    "  --fps N                  the graph's frame rate, as for run\n"
                                    "  --skip NODE              leave NODE out, as for run; repeatable\n"
                                    "  --quiet, -q              no \"ok\" line\n"
                                    "  --help, -h               this help\n";

static const char plugins_help[] =
    "usage: facegraph plugins [--json]\n"
    "List the plugin search path, what loaded (node types, commands) and what was refused and why.\n"
    "\n"
    "options:\n"
    "  --json                   the same as JSON\n"
    "  --help, -h               this help\n";

static const char inspect_help[] = "usage: facegraph inspect TYPE [--json]\n"
                                   "Show a node type's params (types, defaults, ranges, enum values) and ports.\n"
                                   "TYPE is an id (fg.viseme.spline) or an id and major version (fg.viseme.spline/1).\n"
                                   "\n"
                                   "options:\n"
                                   "  --json                   the same as JSON\n"
                                   "  --help, -h               this help\n";

static int is_help(const char *a) { return strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0; }

/* all: open every plugin file (listings); otherwise the plugin index lets
 * a graph open only the files whose types it uses. */
static fg_registry *load_plugins(int warn, int all) {
    fg_registry *r = fg_registry_new();
    if (!r) return NULL;
    fg_registry_keep_loaded(r); /* the runner exits right after */
    if (all) fg_registry_load_default(r);
    else fg_registry_scan_default(r);
    for (size_t i = 0; warn && i < fg_registry_refusal_count(r); i++) {
        const fg_refusal *x = fg_registry_refusal(r, i);
        fprintf(stderr, "facegraph: warning: plugin %s refused: %s\n", x->file, x->reason);
    }
    return r;
}

/* ---- run / validate ------------------------------------------------ */

typedef struct run_opts {
    const char *graph;
    const char *out;
    const char **sets;
    size_t set_count;
    int allow_outside, report, quiet;
    const char *cache_dir; /* --cache-dir: the node cache's directory */
    int no_cache;          /* --no-cache: memory only for this run     */
    const char *fps;       /* --fps: the graph's frame rate            */
    const char **skips;    /* --skip NODE: left out of the run         */
    size_t skip_count;
} run_opts;

/* The progress bar: one line on a terminal's stderr, redrawn at most ten
 * times a second, erased when the node finishes; log lines are printed
 * above it.  Nothing at all when stderr is not a terminal (logs, CI). */
typedef struct progress_state {
    int tty;
    int shown;    /* a bar is on the line now */
    double last;  /* when it was drawn */
    double start; /* when the current node's bar started */
    char node[64];
    double fraction;
} progress_state;

static void draw_bar(progress_state *ps) {
    int w = 30, fill = (int)(ps->fraction * w + 0.5);
    fprintf(stderr, "\r\033[K%s [%.*s%*s] %3d%%  %.1f s", ps->node, fill, "##############################", w - fill,
            "", (int)(ps->fraction * 100 + 0.5), fg_clock_mono() - ps->start);
    fflush(stderr);
    ps->shown = 1;
}

static void erase_bar(progress_state *ps) {
    if (!ps->shown) return;
    fputs("\r\033[K", stderr);
    fflush(stderr);
    ps->shown = 0;
}

static void on_progress(void *user, const char *node, double f) {
    progress_state *ps = user;
    if (!ps->tty) return;
    double t = fg_clock_mono();
    if (strncmp(ps->node, node, sizeof ps->node - 1) != 0) {
        snprintf(ps->node, sizeof ps->node, "%s", node);
        ps->start = t;
        ps->last = 0;
    }
    ps->fraction = f;
    if (t - ps->last < 0.1 && f < 1) return;
    ps->last = t;
    draw_bar(ps);
}

static void on_log(void *user, const char *node, int level, const char *msg) {
    progress_state *ps = user;
    int had_bar = ps->shown;
    erase_bar(ps);
    fprintf(stderr, "%s: %s%s\n", node, level >= FG_LOG_WARN ? "warning: " : "", msg);
    if (had_bar) draw_bar(ps);
}

static void on_node_done(void *user, const fg_node_report *r) {
    progress_state *ps = user;
    (void)r;
    erase_bar(ps);
    ps->node[0] = 0;
}

static int parse_run_args(int argc, char **argv, run_opts *o, int allow_report) {
    memset(o, 0, sizeof *o);
    o->sets = calloc((size_t)argc + 1, sizeof *o->sets);
    o->skips = calloc((size_t)argc + 1, sizeof *o->skips);
    if (!o->sets || !o->skips) return -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = NULL;
        if (is_help(a)) {
            fputs(allow_report ? run_help : validate_help, stdout);
            return 1;
        }
        if (strncmp(a, "--out=", 6) == 0) o->out = a + 6;
        else if (strncmp(a, "--set=", 6) == 0) o->sets[o->set_count++] = a + 6;
        else if (strcmp(a, "--out") == 0 || strcmp(a, "--set") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "facegraph %s: %s needs a value\n", argv[0], a);
                return -1;
            }
            val = argv[++i];
            if (a[2] == 'o') o->out = val;
            else o->sets[o->set_count++] = val;
        } else if (strcmp(a, "--allow-outside-out") == 0) o->allow_outside = 1;
        else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) o->quiet = 1;
        else if (strncmp(a, "--fps=", 6) == 0) o->fps = a + 6;
        else if (strncmp(a, "--skip=", 7) == 0) o->skips[o->skip_count++] = a + 7;
        else if (strcmp(a, "--fps") == 0 || strcmp(a, "--skip") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "facegraph %s: %s needs a value\n", argv[0], a);
                return -1;
            }
            if (a[2] == 'f') o->fps = argv[++i];
            else o->skips[o->skip_count++] = argv[++i];
        } else if (allow_report && strcmp(a, "--report") == 0) o->report = 1;
        else if (allow_report && strcmp(a, "--no-cache") == 0) o->no_cache = 1;
        else if (allow_report && strncmp(a, "--cache-dir=", 12) == 0) o->cache_dir = a + 12;
        else if (allow_report && strcmp(a, "--cache-dir") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "facegraph %s: %s needs a value\n", argv[0], a);
                return -1;
            }
            o->cache_dir = argv[++i];
        } else if (a[0] == '-' && a[1]) {
            static const char *const common[] = {"--out",  "--set", "--allow-outside-out", "--quiet", "--help", "--fps",
                                                 "--skip", NULL};
            static const char *const run_only[] = {"--report", "--no-cache", "--cache-dir", NULL};
            fg_nearest near;
            fg_nearest_init(&near, a);
            for (const char *const *k = common; *k; k++) fg_nearest_offer(&near, *k);
            for (const char *const *k = run_only; allow_report && *k; k++) fg_nearest_offer(&near, *k);
            if (fg_nearest_get(&near))
                fprintf(stderr, "facegraph %s: unknown option %s (did you mean %s?)\n", argv[0], a,
                        fg_nearest_get(&near));
            else fprintf(stderr, "facegraph %s: unknown option %s (see facegraph %s --help)\n", argv[0], a, argv[0]);
            return -1;
        } else if (!o->graph) o->graph = a;
        else {
            fprintf(stderr, "facegraph %s: unexpected argument %s (one graph at a time)\n", argv[0], a);
            return -1;
        }
    }
    if (!o->graph) {
        fprintf(stderr, "facegraph %s: missing GRAPH (usage: facegraph %s GRAPH [options])\n", argv[0], argv[0]);
        return -1;
    }
    return 0;
}

static void print_report(const fg_run_report *rep) {
    printf("%-20s %-28s %-15s %10s %12s\n", "node", "type", "status", "ms", "bytes");
    static const char *const st[] = {"-", "ran", "cached", "FAILED"};
    for (size_t i = 0; i < rep->count; i++) {
        const fg_node_report *n = &rep->nodes[i];
        const char *s = n->status != FG_NODE_CACHED        ? st[n->status & 3]
                        : n->cached_from == FG_CACHED_DISK ? "cached (disk)"
                                                           : "cached (memory)";
        printf("%-20s %-28s %-15s %10.2f %12zu\n", n->id, n->type, s, n->ms, n->bytes);
    }
    printf("%-20s %-28s %-15s %10.2f\n", "total", "", "", rep->total_ms);
}

/* --skip NODE: the node leaves the graph before validation, so a node
 * that reads from it is reported as linking to an unknown node. */
static int skip_nodes(fg_graph *g, const run_opts *o, fg_diags *d) {
    for (size_t i = 0; i < o->skip_count; i++)
        if (fg_graph_remove_node(g, o->skips[i]) != 0) {
            fg_diags_add(d, "--skip", 0, 0, NULL, "no node \"%s\" in %s", o->skips[i], o->graph);
            return -1;
        }
    return 0;
}

static int parse_fps(const char *text, double *fps) {
    char *end = NULL;
    *fps = strtod(text, &end);
    if (end == text || *end || !(*fps > 0)) {
        fprintf(stderr, "facegraph: --fps: expected a frame rate of 24, 25, 30, 50, 60 or 100, got \"%s\"\n", text);
        return -1;
    }
    return 0;
}

/* The runtime of a run: the node cache (unless --no-cache) and the log.
 * NULL on failure (said on stderr). */
static fg_runtime *make_runtime(const run_opts *o, progress_state *ps) {
    fg_runtime *rt = fg_runtime_new();
    if (!rt) return NULL;
    if (!o->no_cache) {
        uint64_t max;
        if (fg_node_cache_env_max(&max)) {
            fprintf(stderr, "facegraph run: FACEGRAPH_CACHE_MAX: expected a size such as 2G, 500M or 0, got \"%s\"\n",
                    getenv("FACEGRAPH_CACHE_MAX"));
            fg_runtime_free(rt);
            return NULL;
        }
        char *dir = o->cache_dir ? fg_strdup(o->cache_dir) : fg_node_cache_default_dir();
        int bad = !dir || fg_runtime_set_disk_cache(rt, dir, max);
        free(dir);
        if (bad) {
            fg_runtime_free(rt);
            return NULL;
        }
    }
    fg_runtime_set_progress(rt, on_progress, on_node_done, ps);
    fg_runtime_set_log(rt, on_log, ps);
    fg_runtime_set_log_level(rt, o->quiet ? FG_LOG_WARN : FG_LOG_INFO);
    return rt;
}

/* A node without inputs passed its checks: its work (a speech synthesis
 * child) may start while the rest of the graph is checked and the nodes
 * that do not need it run. */
static void start_source(void *rt, const fg_plan *p, const fg_plan_node *pn) { fg_runtime_start(rt, p, pn); }

/* How deep below --out stale temporary files are looked for. */
#define STALE_SWEEP_DEPTH 8

static int cmd_run(int argc, char **argv, int execute) {
    run_opts o;
    int code = FG_EXIT_INVALID;
    fg_registry *r = NULL;
    fg_graph *g = NULL;
    fg_plan *p = NULL;
    fg_runtime *rt = NULL;
    fg_diags d = {0};
    progress_state ps = {0};
    int parsed = parse_run_args(argc, argv, &o, execute);
    if (parsed > 0) code = FG_EXIT_OK; /* --help */
    if (parsed) goto done;
    ps.tty = !o.quiet && isatty(2);
    if (execute) fg_espeak_ready_start(o.graph);
    r = load_plugins(!o.quiet, 0);
    if (!r) goto done;
    g = fg_graph_load_file(o.graph, &d);
    if (!g) goto done;
    for (size_t i = 0; i < o.set_count; i++) fg_graph_apply_set(g, r, o.sets[i], &d);
    if (skip_nodes(g, &o, &d) || d.count) goto done;
    double fps = 0;
    if (o.fps && parse_fps(o.fps, &fps)) goto done;
    if (execute && !(rt = make_runtime(&o, &ps))) goto done;
    fg_plan_opts po = {.out_dir = o.out,
                       .allow_outside_out = o.allow_outside,
                       .fps = fps,
                       .source_ready = rt ? start_source : NULL,
                       .source_user = rt};
    p = fg_plan_build(g, r, &po, &d);
    if (!p) goto done;
    if (!execute) {
        if (!o.quiet) fprintf(stderr, "%s: ok (%zu nodes)\n", o.graph, p->node_count);
        code = FG_EXIT_OK;
        goto done;
    }
    fg_host_install_sigint();
    /* Temporary files of runs that were killed: their processes are gone.
     * Outputs a plugin writes into the cache dir are named the same way. */
    fg_files_sweep_stale(p->out_dir, STALE_SWEEP_DEPTH);
    char *cache_root = fg_host_cache_dir_path();
    if (cache_root) fg_files_sweep_stale(cache_root, 0);
    free(cache_root);
    int rc = fg_runtime_evaluate(rt, p, &d);
    const fg_run_report *rep = fg_runtime_report(rt);
    if (o.report) print_report(rep);
    if (!o.quiet)
        fprintf(stderr, "facegraph: %s: %zu nodes, %zu ran, %zu cached%s, %.1f ms\n", o.graph, rep->count, rep->ran,
                rep->cached, rc ? ", FAILED" : "", rep->total_ms);
    code = fg_cancel_requested ? 128 + SIGINT : rc ? FG_EXIT_RUNTIME : FG_EXIT_OK;
done:
    fg_diags_print(&d, stderr);
    fg_diags_free(&d);
    fg_runtime_free(rt); /* stops work started for a graph that did not run */
    fg_espeak_ready_stop();
    fg_plan_free(p);
    fg_graph_free(g);
    fg_registry_free(r);
    free(o.sets);
    free(o.skips);
    return code;
}

/* ---- plugins / inspect --------------------------------------------- */

static cJSON *ports_json(const fg_port_desc *a, size_t n, int input) {
    cJSON *arr = cJSON_CreateArray();
    for (size_t i = 0; arr && i < n; i++) {
        const fg_port_desc *p = fg_port_at(a, i);
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "id", p->id);
        cJSON_AddStringToObject(o, "type", fg_type_name(p->type));
        if (input) cJSON_AddBoolToObject(o, "optional", p->optional != 0);
        if (p->doc) cJSON_AddStringToObject(o, "doc", p->doc);
        cJSON_AddItemToArray(arr, o);
    }
    return arr;
}

static cJSON *type_json(const fg_node_type *t) {
    const fg_node_desc *d = t->desc;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "type", t->full_id);
    cJSON_AddStringToObject(o, "id", d->id);
    cJSON_AddNumberToObject(o, "version_major", d->version_major);
    cJSON_AddNumberToObject(o, "version_minor", d->version_minor);
    if (d->name) cJSON_AddStringToObject(o, "name", d->name);
    if (d->category) cJSON_AddStringToObject(o, "category", d->category);
    if (d->doc) cJSON_AddStringToObject(o, "doc", d->doc);
    cJSON_AddStringToObject(o, "plugin", t->plugin->entry->id);
    cJSON *params = cJSON_AddArrayToObject(o, "params");
    for (size_t i = 0; i < d->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(d, i);
        cJSON *po = cJSON_CreateObject();
        cJSON_AddStringToObject(po, "id", p->id);
        cJSON_AddStringToObject(po, "type", param_type(p->type));
        cJSON_AddBoolToObject(po, "required", p->required != 0);
        cJSON *def = p->default_json ? cJSON_Parse(p->default_json) : NULL;
        if (def) cJSON_AddItemToObject(po, "default", def);
        if (param_ranged(p)) {
            cJSON_AddNumberToObject(po, "min", p->min);
            cJSON_AddNumberToObject(po, "max", p->max);
        }
        if (p->unit) cJSON_AddStringToObject(po, "unit", p->unit);
        if (p->doc) cJSON_AddStringToObject(po, "doc", p->doc);
        if (p->type == FG_PARAM_ENUM) {
            cJSON *labels = cJSON_AddArrayToObject(po, "enum");
            for (const char *const *l = p->enum_labels; *l; l++) cJSON_AddItemToArray(labels, cJSON_CreateString(*l));
        }
        cJSON_AddItemToArray(params, po);
    }
    cJSON_AddBoolToObject(o, "dynamic_ports", d->ports != NULL);
    /* Ports that depend on params: those of the default params. */
    fg_default_ports dp;
    char *why = NULL;
    int have = fg_default_ports_get(t, &dp, &why) == 0;
    cJSON_AddItemToObject(o, "inputs",
                          ports_json(have ? dp.inputs : d->inputs, have ? dp.input_count : d->input_count, 1));
    cJSON_AddItemToObject(o, "outputs",
                          ports_json(have ? dp.outputs : d->outputs, have ? dp.output_count : d->output_count, 0));
    if (why) cJSON_AddStringToObject(o, "ports_unknown", why);
    if (have) fg_default_ports_free(&dp);
    free(why);
    return o;
}

static int print_json(cJSON *root) {
    char *s = root ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!s) return FG_EXIT_RUNTIME;
    puts(s);
    cJSON_free(s);
    return FG_EXIT_OK;
}

static int cmd_plugins(int argc, char **argv) {
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (is_help(argv[i])) {
            fputs(plugins_help, stdout);
            return FG_EXIT_OK;
        }
        if (strcmp(argv[i], "--json") == 0) json = 1;
        else {
            fprintf(stderr, "facegraph plugins: unknown argument %s (usage: facegraph plugins [--json])\n", argv[i]);
            return FG_EXIT_INVALID;
        }
    }
    fg_registry *r = load_plugins(0, 1);
    if (!r) return FG_EXIT_RUNTIME;
    size_t nd;
    char **dirs = fg_registry_search_dirs(&nd);
    int code = FG_EXIT_OK;
    if (json) {
        cJSON *root = cJSON_CreateObject();
        cJSON *sp = cJSON_AddArrayToObject(root, "search_path");
        for (size_t i = 0; i < nd; i++) cJSON_AddItemToArray(sp, cJSON_CreateString(dirs[i] ? dirs[i] : ""));
        cJSON *pl = cJSON_AddArrayToObject(root, "plugins");
        for (size_t i = 0; i < fg_registry_plugin_count(r); i++) {
            const fg_plugin *p = fg_registry_plugin(r, i);
            cJSON *o = cJSON_CreateObject();
            cJSON_AddStringToObject(o, "id", p->entry->id);
            cJSON_AddStringToObject(o, "version", p->entry->version ? p->entry->version : "");
            if (p->entry->description) cJSON_AddStringToObject(o, "description", p->entry->description);
            cJSON_AddStringToObject(o, "file", p->file);
            cJSON_AddNumberToObject(o, "abi_major", p->entry->abi_major);
            cJSON_AddNumberToObject(o, "abi_minor", p->entry->abi_minor);
            cJSON *types = cJSON_AddArrayToObject(o, "nodes");
            for (size_t t = 0; t < fg_registry_type_count(r); t++)
                if (fg_registry_type(r, t)->plugin == p) cJSON_AddItemToArray(types, type_json(fg_registry_type(r, t)));
            cJSON *cmds = cJSON_AddArrayToObject(o, "commands");
            for (size_t c = 0; c < p->entry->command_count; c++) {
                cJSON *co = cJSON_CreateObject();
                cJSON_AddStringToObject(co, "name", p->entry->commands[c]->name);
                if (p->entry->commands[c]->summary)
                    cJSON_AddStringToObject(co, "summary", p->entry->commands[c]->summary);
                cJSON_AddItemToArray(cmds, co);
            }
            cJSON_AddItemToArray(pl, o);
        }
        cJSON *ref = cJSON_AddArrayToObject(root, "refused");
        for (size_t i = 0; i < fg_registry_refusal_count(r); i++) {
            cJSON *o = cJSON_CreateObject();
            cJSON_AddStringToObject(o, "file", fg_registry_refusal(r, i)->file);
            cJSON_AddStringToObject(o, "reason", fg_registry_refusal(r, i)->reason);
            cJSON_AddItemToArray(ref, o);
        }
        code = print_json(root);
    } else {
        printf("search path:\n");
        for (size_t i = 0; i < nd; i++) printf("  %s\n", dirs[i] ? dirs[i] : "");
        printf("loaded (%zu plugins, %zu node types):\n", fg_registry_plugin_count(r), fg_registry_type_count(r));
        for (size_t i = 0; i < fg_registry_plugin_count(r); i++) {
            const fg_plugin *p = fg_registry_plugin(r, i);
            printf("  %s %s  %s\n", p->entry->id, p->entry->version ? p->entry->version : "", p->file);
            for (size_t t = 0; t < fg_registry_type_count(r); t++) {
                const fg_node_type *ty = fg_registry_type(r, t);
                if (ty->plugin != p) continue;
                printf("    %-28s %s\n", ty->full_id, ty->desc->name ? ty->desc->name : "");
                const fg_node_desc *d = ty->desc;
                printf("      params:");
                for (size_t k = 0; k < d->param_count; k++)
                    printf(" %s:%s", fg_desc_param(d, k)->id, param_type(fg_desc_param(d, k)->type));
                fg_default_ports dp;
                char *pwhy = NULL;
                int have = fg_default_ports_get(ty, &dp, &pwhy) == 0;
                const fg_port_desc *in = have ? dp.inputs : d->inputs, *out = have ? dp.outputs : d->outputs;
                size_t nin = have ? dp.input_count : d->input_count, nout = have ? dp.output_count : d->output_count;
                printf("%s\n      inputs:", d->param_count ? "" : " none");
                for (size_t k = 0; k < nin; k++)
                    printf(" %s:%s", fg_port_at(in, k)->id, fg_type_name(fg_port_at(in, k)->type));
                printf("%s%s\n      outputs:", nin ? "" : " none",
                       d->ports ? " (with the default params; depend on params)" : "");
                for (size_t k = 0; k < nout; k++)
                    printf(" %s:%s", fg_port_at(out, k)->id, fg_type_name(fg_port_at(out, k)->type));
                printf("%s\n", nout ? "" : " none");
                if (have) fg_default_ports_free(&dp);
                free(pwhy);
            }
            for (size_t c = 0; c < p->entry->command_count; c++)
                printf("    command %-20s %s\n", p->entry->commands[c]->name,
                       p->entry->commands[c]->summary ? p->entry->commands[c]->summary : "");
        }
        printf("refused (%zu):\n", fg_registry_refusal_count(r));
        for (size_t i = 0; i < fg_registry_refusal_count(r); i++)
            printf("  %s: %s\n", fg_registry_refusal(r, i)->file, fg_registry_refusal(r, i)->reason);
    }
    fg_registry_search_dirs_free(dirs, nd);
    fg_registry_free(r);
    return code;
}

static void print_ports(const char *title, const fg_port_desc *a, size_t n, int input) {
    printf("%s:%s\n", title, n ? "" : " none");
    for (size_t i = 0; i < n; i++) {
        const fg_port_desc *p = fg_port_at(a, i);
        printf("  %-16s %-14s%s %s\n", p->id, fg_type_name(p->type), input && p->optional ? " optional" : "",
               p->doc ? p->doc : "");
    }
}

static int cmd_inspect(int argc, char **argv) {
    const char *type = NULL;
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (is_help(argv[i])) {
            fputs(inspect_help, stdout);
            return FG_EXIT_OK;
        }
        if (strcmp(argv[i], "--json") == 0) json = 1;
        else if (!type && argv[i][0] != '-') type = argv[i];
        else {
            fprintf(stderr, "facegraph inspect: unexpected argument %s (usage: facegraph inspect TYPE [--json])\n",
                    argv[i]);
            return FG_EXIT_INVALID;
        }
    }
    if (!type) {
        fprintf(stderr, "facegraph inspect: missing TYPE (usage: facegraph inspect TYPE [--json])\n");
        return FG_EXIT_INVALID;
    }
    fg_registry *r = load_plugins(0, 0);
    if (!r) return FG_EXIT_RUNTIME;
    char *why = NULL;
    const fg_node_type *t = fg_registry_find(r, type, &why);
    int code = FG_EXIT_OK;
    if (!t) {
        fprintf(stderr, "facegraph inspect: %s\n", why ? why : "unknown node type");
        code = FG_EXIT_INVALID;
    } else if (json) {
        cJSON *o = type_json(t);
        cJSON_AddStringToObject(o, "file", t->plugin->file);
        code = print_json(o);
    } else {
        const fg_node_desc *d = t->desc;
        printf("%s — %s\n", t->full_id, d->name ? d->name : "");
        printf("category: %s\nplugin: %s %s (%s)\nversion: %u.%u\n", d->category ? d->category : "-",
               t->plugin->entry->id, t->plugin->entry->version ? t->plugin->entry->version : "", t->plugin->file,
               d->version_major, d->version_minor);
        if (d->doc) printf("\n%s\n", d->doc);
        printf("\nparams:%s\n", d->param_count ? "" : " none");
        for (size_t i = 0; i < d->param_count; i++) {
            const fg_param_desc *p = fg_desc_param(d, i);
            printf("  %-16s %-7s", p->id, param_type(p->type));
            if (p->required) printf(" required");
            else printf(" default %s", p->default_json);
            if (param_ranged(p)) printf(", %sin [%g, %g]", p->type == FG_PARAM_LIST ? "each " : "", p->min, p->max);
            if (p->unit) printf(" %s", p->unit);
            if (p->type == FG_PARAM_ENUM) {
                printf(", one of");
                for (const char *const *l = p->enum_labels; *l; l++) printf(" %s", *l);
            }
            printf("\n");
            if (p->doc) printf("      %s\n", p->doc);
        }
        printf("\n");
        fg_default_ports dp;
        char *pwhy = NULL;
        if (fg_default_ports_get(t, &dp, &pwhy) == 0) {
            if (d->ports) printf("(ports depend on the params; shown: those of the default params)\n");
            print_ports("inputs", dp.inputs, dp.input_count, 1);
            print_ports("outputs", dp.outputs, dp.output_count, 0);
            fg_default_ports_free(&dp);
        } else {
            printf("(ports depend on the params; %s; shown: the declared ones)\n", pwhy);
            print_ports("inputs", d->inputs, d->input_count, 1);
            print_ports("outputs", d->outputs, d->output_count, 0);
        }
        free(pwhy);
    }
    free(why);
    fg_registry_free(r);
    return code;
}

static int cmd_plugin_command(const fg_registry *r, const fg_command_desc *c, const fg_plugin *owner, int argc,
                              char **argv) {
    fg_host_ctx h;
    fg_host_init(&h, c->name, c->name, owner, 0);
    h.allow_outside = 1; /* paths on a command line are the user's own choice */
    fg_host_install_sigint();
    (void)r;
    /* Long commands (building a database) show the same progress bar. */
    progress_state ps = {.tty = isatty(2)};
    h.progress_fn = on_progress;
    h.progress_user = &ps;
    h.log_fn = on_log;
    h.log_user = &ps;
    fg_host_begin_call(&h);
    fg_plugin_call outer = fg_plugin_call_enter_host(&h, "command", "main");
    int code = c->main(argc, argv, &h.host);
    fg_plugin_call_leave(outer);
    erase_bar(&ps);
    if (h.error) fprintf(stderr, "facegraph %s: %s\n", c->name, h.error);
    fg_host_cleanup(&h);
    return code;
}

static void unknown_command(const char *cmd) {
    static const char *const builtin[] = {"run",          "validate", "plugins", "inspect",
                                          "check-plugin", "cache",    "batch",   "version"};
    fg_registry *r = load_plugins(0, 1); /* every plugin command, not just the indexed match */
    fg_nearest near;
    fg_nearest_init(&near, cmd);
    for (size_t i = 0; i < sizeof builtin / sizeof *builtin; i++) fg_nearest_offer(&near, builtin[i]);
    for (size_t i = 0; r && i < fg_registry_command_count(r); i++)
        fg_nearest_offer(&near, fg_registry_command_at(r, i, NULL)->name);
    if (fg_nearest_get(&near))
        fprintf(stderr, "facegraph: unknown command \"%s\" (did you mean \"%s\"?)\n", cmd, fg_nearest_get(&near));
    else fprintf(stderr, "facegraph: unknown command \"%s\" (see facegraph --help)\n", cmd);
    fg_registry_free(r);
}

int fg_cli_main(int argc, char **argv) {
    if (argc < 2) {
        fg_registry *r = load_plugins(0, 1); /* the usage lists every plugin command */
        usage(stderr, r);
        fg_registry_free(r);
        return FG_EXIT_INVALID;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("facegraph %s (plugin ABI %d.%d, graph format %d)\n", FG_VERSION, FG_ABI_MAJOR, FG_ABI_MINOR,
               FG_GRAPH_FORMAT);
        return FG_EXIT_OK;
    }
    if (strcmp(cmd, "batch") == 0) return fg_batch_main(argc - 1, argv + 1);
    if (strcmp(cmd, "run") == 0) return cmd_run(argc - 1, argv + 1, 1);
    if (strcmp(cmd, "validate") == 0) return cmd_run(argc - 1, argv + 1, 0);
    if (strcmp(cmd, "plugins") == 0) return cmd_plugins(argc - 1, argv + 1);
    if (strcmp(cmd, "inspect") == 0) return cmd_inspect(argc - 1, argv + 1);
    if (strcmp(cmd, "cache") == 0) return fg_cache_cmd_main(argc - 1, argv + 1);
    if (strcmp(cmd, "check-plugin") == 0) return fg_check_plugin_main(argc - 1, argv + 1);
    int help = strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0;
    fg_registry *r = load_plugins(0, help); /* help lists every plugin command */
    int code;
    if (help) {
        usage(stdout, r);
        code = FG_EXIT_OK;
    } else {
        const fg_plugin *owner = NULL;
        const fg_command_desc *c = r && cmd[0] != '-' ? fg_registry_command(r, cmd, &owner) : NULL;
        if (c) {
            code = cmd_plugin_command(r, c, owner, argc - 1, argv + 1);
        } else {
            unknown_command(cmd);
            code = FG_EXIT_INVALID;
        }
    }
    fg_registry_free(r);
    return code;
}
