/*
 * check_plugin.c — `facegraph check-plugin FILE.so`.
 *
 * Checks one plugin file against the ABI, as a plugin author would want
 * before shipping it:
 *   1. the file loads (RTLD_NOW), exports facegraph_plugin_v1, speaks ABI 1,
 *      and the framework's registry accepts it;
 *   2. every descriptor: plugin/node ids well formed, versions >= 1, names
 *      and docs present, params (ids unique and well formed, known types,
 *      defaults that parse, lie inside their range, enum defaults among the
 *      labels), ports (known types, unique ids), commands;
 *   3. every node, in a child process (so a crash or a hang becomes a FAIL
 *      line instead of killing the checker): validate() accepts the
 *      defaults, ports() works for them, create() with the defaults,
 *      process() on generated inputs of its port types (phonemes of a 1 s
 *      utterance, a small head mesh, motions, tracks ...) sets every output
 *      to a well-formed buffer of the declared type with finite numbers,
 *      twice with identical results (determinism), with optional inputs
 *      left unconnected and with empty inputs; failures are reported
 *      through host->error and nothing is printed; destroy() frees what
 *      create()/process() took from host->alloc; destroy(NULL) is safe;
 *      and each allocation the node makes is failed once on purpose
 *      (SQLite-style fault injection): no crash, no leak, an error code.
 * One line per check: PASS / FAIL / WARN; exit 0 only if nothing FAILed.
 *
 * Uses the framework's own loader (fg_registry), host (fg_host_ctx) and
 * buffer checks (fg_buffer_check), so a plugin that passes here behaves the
 * same under `facegraph run`.  The host is wrapped, not reimplemented: the
 * allocation services are interposed to count, fail on demand and find
 * leaks.
 */
#define _GNU_SOURCE
#include "check_plugin.h"

#include "fg_buffer.h"
#include "fg_error.h"
#include "fg_graph.h"
#include "fg_host.h"
#include "fg_registry.h"

#include <cjson/cJSON.h>
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* Per node: wall-clock limit of the child, and of the fault-injection loop. */
#define CK_NODE_TIMEOUT_S 120
#define CK_FAULT_BUDGET_S 3.0
#define CK_FAULT_MAX 64
/* A node whose run takes longer is re-run less (see the determinism check). */
#define CK_SLOW_RUN_S 2.0

/* ====================================================================== */
/* Report                                                                  */

typedef struct ck_report {
    int pass, fail, warn;
    int phase_fd; /* child → parent: "phase" lines, -1 in the parent */
} ck_report;

static void say(ck_report *r, const char *level, const char *subject, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void say(ck_report *r, const char *level, const char *subject, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    printf("%-4s %s: ", level, subject);
    vprintf(fmt, ap);
    putchar('\n');
    fflush(stdout);
    va_end(ap);
    if (level[0] == 'P') r->pass++;
    else if (level[0] == 'F') r->fail++;
    else r->warn++;
}
#define PASS(r, s, ...) say(r, "PASS", s, __VA_ARGS__)
#define FAIL(r, s, ...) say(r, "FAIL", s, __VA_ARGS__)
#define WARN(r, s, ...) say(r, "WARN", s, __VA_ARGS__)

/* Tell the parent what the child is about to do, so a crash can be named. */
static void phase(ck_report *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void phase(ck_report *r, const char *fmt, ...) {
    if (r->phase_fd < 0) return;
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line - 1, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n > sizeof line - 2) n = (int)sizeof line - 2;
    line[n++] = '\n';
    ssize_t w = write(r->phase_fd, line, (size_t)n);
    (void)w;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *str_or(const char *s, const char *alt) { return s ? s : alt; }

/* ====================================================================== */
/* Descriptor checks (static data only; nothing runs)                     */

static int known_param_type(int t) { return t >= FG_PARAM_BOOL && t <= FG_PARAM_LAYOUT; }
static int known_buffer_type(int t, int input) {
    return (t > FG_TYPE_NONE && t < FG_TYPE_COUNT_) || (input && t == FG_TYPE_ANY);
}

/* Checks one default against its descriptor; returns NULL or a message
 * (malloc'ed). */
static char *default_problem(const fg_param_desc *p) {
    if (!p->default_json) return p->required ? NULL : fg_strdup("no default_json and not required");
    cJSON *v = cJSON_Parse(p->default_json);
    char *why = NULL;
    int ranged = p->min <= p->max;
    if (!v) return fg_strfmt("default_json %s is not valid JSON", p->default_json);
    switch (p->type) {
    case FG_PARAM_BOOL:
        if (!cJSON_IsBool(v)) why = fg_strfmt("default %s is not true/false", p->default_json);
        break;
    case FG_PARAM_INT:
    case FG_PARAM_FLOAT: {
        if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble)) {
            why = fg_strfmt("default %s is not a number", p->default_json);
            break;
        }
        double d = v->valuedouble;
        if (p->type == FG_PARAM_INT && (d != floor(d) || fabs(d) > 9007199254740992.0))
            why = fg_strfmt("default %s is not an integer", p->default_json);
        else if (ranged && (d < p->min || d > p->max))
            why = fg_strfmt("default %s lies outside [%g, %g]", p->default_json, p->min, p->max);
        break;
    }
    case FG_PARAM_ENUM: {
        if (!cJSON_IsString(v)) {
            why = fg_strfmt("default %s is not a string label", p->default_json);
            break;
        }
        int found = 0;
        for (const char *const *l = p->enum_labels; l && *l; l++) found |= strcmp(*l, v->valuestring) == 0;
        if (!found) why = fg_strfmt("default \"%s\" is not one of the enum labels", v->valuestring);
        break;
    }
    case FG_PARAM_STRING:
    case FG_PARAM_PATH:
    case FG_PARAM_OUTPUT:
        if (!cJSON_IsString(v)) why = fg_strfmt("default %s is not a JSON string", p->default_json);
        break;
    default: /* CURVE, LAYOUT: any JSON value */
        break;
    }
    cJSON_Delete(v);
    return why;
}

static void check_param_descs(ck_report *r, const fg_node_desc *d, const char *subj) {
    int ok = 1;
    for (size_t i = 0; i < d->param_count; i++) {
        const fg_param_desc *p = fg_desc_param(d, i);
        const char *id = str_or(p->id, "(null)");
        if (!fg_is_ident(p->id)) { FAIL(r, subj, "params[%zu]: malformed id \"%s\" (expected [a-z][a-z0-9_]*)", i, id); ok = 0; continue; }
        for (size_t j = 0; j < i; j++)
            if (fg_desc_param(d, j)->id && strcmp(fg_desc_param(d, j)->id, p->id) == 0) {
                FAIL(r, subj, "param %s is declared twice", id);
                ok = 0;
            }
        if (!known_param_type(p->type)) { FAIL(r, subj, "param %s: unknown param type %d", id, p->type); ok = 0; continue; }
        if ((p->type == FG_PARAM_INT || p->type == FG_PARAM_FLOAT) && p->min <= p->max &&
            (!isfinite(p->min) || !isfinite(p->max))) {
            FAIL(r, subj, "param %s: range [%g, %g] is not finite", id, p->min, p->max);
            ok = 0;
        }
        if (p->type == FG_PARAM_ENUM) {
            size_t n = 0;
            for (const char *const *l = p->enum_labels; l && *l; l++, n++)
                for (const char *const *m = p->enum_labels; m < l; m++)
                    if (strcmp(*m, *l) == 0) { FAIL(r, subj, "param %s: enum label \"%s\" repeats", id, *l); ok = 0; }
            if (n == 0) { FAIL(r, subj, "param %s: enum without labels", id); ok = 0; continue; }
        }
        if (p->required && p->default_json)
            WARN(r, subj, "param %s is required but has a default (the default is never used)", id);
        char *why = default_problem(p);
        if (why) { FAIL(r, subj, "param %s: %s", id, why); ok = 0; free(why); }
        if (!p->doc || !*p->doc) WARN(r, subj, "param %s has no doc", id);
    }
    if (ok) PASS(r, subj, "%zu params: ids, types, defaults and ranges", d->param_count);
}

/* at(array, i) reads a port array with the plugin's element size. */
static int check_port_list(ck_report *r, const char *subj, const char *kind, const fg_port_desc *a,
                           size_t n, int input) {
    int ok = 1;
    if (n && !a) { FAIL(r, subj, "%s: %zu declared but the array is NULL", kind, n); return 0; }
    for (size_t i = 0; i < n; i++) {
        const fg_port_desc *p = fg_port_at(a, i);
        const char *id = str_or(p->id, "(null)");
        if (!fg_is_ident(p->id)) { FAIL(r, subj, "%s[%zu]: malformed port id \"%s\"", kind, i, id); ok = 0; continue; }
        for (size_t j = 0; j < i; j++)
            if (fg_port_at(a, j)->id && strcmp(fg_port_at(a, j)->id, p->id) == 0) {
                FAIL(r, subj, "%s port %s is declared twice", kind, id);
                ok = 0;
            }
        if (!known_buffer_type(p->type, input)) {
            FAIL(r, subj, "%s port %s: unknown buffer type %d%s", kind, id, p->type,
                 p->type == FG_TYPE_ANY ? " (\"any\" is for inputs only)" : "");
            ok = 0;
        }
        if (!input && p->optional) WARN(r, subj, "output port %s is marked optional (only inputs can be)", id);
        if (!p->doc || !*p->doc) WARN(r, subj, "%s port %s has no doc", kind, id);
    }
    return ok;
}

static void check_node_desc(ck_report *r, const fg_node_desc *d, size_t idx, char *subj, size_t subj_size) {
    snprintf(subj, subj_size, "nodes[%zu]", idx);
    if (!d) { FAIL(r, subj, "descriptor is NULL"); return; }
    if (d->struct_size < sizeof(fg_node_desc)) {
        FAIL(r, subj, "struct_size %u is smaller than fg_node_desc (%zu): not built against this SDK?",
             d->struct_size, sizeof(fg_node_desc));
        return;
    }
    if (fg_is_type_id(d->id)) snprintf(subj, subj_size, "%s/%u", d->id, d->version_major);
    int ok = 1;
    if (!fg_is_type_id(d->id)) {
        FAIL(r, subj, "malformed node type id \"%s\" (expected lowercase dotted: [a-z][a-z0-9_]*(.[a-z0-9_]+)*)",
             str_or(d->id, "(null)"));
        ok = 0;
    }
    if (d->version_major < 1) { FAIL(r, subj, "version_major is %u (must be >= 1)", d->version_major); ok = 0; }
    if (!d->name || !*d->name) { FAIL(r, subj, "no name"); ok = 0; }
    if (!d->doc || !*d->doc) { FAIL(r, subj, "no doc"); ok = 0; }
    if (!d->category || !*d->category) WARN(r, subj, "no category");
    if (!d->process) { FAIL(r, subj, "process is NULL"); ok = 0; }
    if (d->create && !d->destroy)
        WARN(r, subj, "create is set but destroy is NULL: whatever create() allocates is never freed");
    if (ok) PASS(r, subj, "descriptor: id, version, name, doc, callbacks");
    if (d->param_count && !d->params) FAIL(r, subj, "param_count %zu but params is NULL", d->param_count);
    else if (d->param_count && d->params[0].struct_size < sizeof(fg_param_desc))
        FAIL(r, subj, "params: struct_size %u is smaller than fg_param_desc (%zu)", d->params[0].struct_size,
             sizeof(fg_param_desc));
    else check_param_descs(r, d, subj);
    /* With ports() the static lists are optional (inspect shows them). */
    if (!d->ports || d->input_count || d->output_count) {
        int a = check_port_list(r, subj, "input", d->inputs, d->input_count, 1);
        int b = check_port_list(r, subj, "output", d->outputs, d->output_count, 0);
        if (a && b)
            PASS(r, subj, "static ports%s: %zu inputs, %zu outputs, known types, unique ids",
                 d->ports ? " (shown by inspect; ports() gives a graph's)" : "", d->input_count, d->output_count);
    }
}

/* "1", "0.1.0", "2.0.0-rc1": dotted numbers, an optional -suffix of
 * [0-9A-Za-z.-] (semantic versioning's shape, without build metadata). */
static int version_well_formed(const char *v) {
    const char *p = v;
    for (;;) {
        if (*p < '0' || *p > '9') return 0;
        while (*p >= '0' && *p <= '9') p++;
        if (*p != '.') break;
        p++;
    }
    if (*p == '-') {
        if (!p[1]) return 0;
        for (p++; *p; p++)
            if (!((*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '.' || *p == '-'))
                return 0;
    }
    return *p == 0;
}

static void check_entry(ck_report *r, const fg_plugin_entry *e, const char *file) {
    char subj[512];
    snprintf(subj, sizeof subj, "%s", file);
    if (e->struct_size < sizeof(fg_plugin_entry)) {
        FAIL(r, subj, "entry struct_size %u is smaller than fg_plugin_entry (%zu)", e->struct_size, sizeof(fg_plugin_entry));
        return;
    }
    if (e->abi_major != FG_ABI_MAJOR) {
        FAIL(r, subj, "built for ABI %u.%u, this host speaks ABI %d", e->abi_major, e->abi_minor, FG_ABI_MAJOR);
        return;
    }
    PASS(r, subj, "exports %s, ABI %u.%u (host %d.%d)", FG_PLUGIN_ENTRY_SYMBOL, e->abi_major, e->abi_minor,
         FG_ABI_MAJOR, FG_ABI_MINOR);
    if (e->abi_minor > FG_ABI_MINOR)
        WARN(r, subj, "built with SDK %u.%u, newer than this host (%d.%d): it must check h->struct_size before "
             "using a host service this host lacks", e->abi_major, e->abi_minor, FG_ABI_MAJOR, FG_ABI_MINOR);
    if (!fg_is_type_id(e->id)) FAIL(r, subj, "malformed plugin id \"%s\" (expected lowercase dotted)", str_or(e->id, "(null)"));
    else PASS(r, subj, "plugin id \"%s\"", e->id);
    if (!e->version || !*e->version) FAIL(r, subj, "no version string");
    else if (!version_well_formed(e->version))
        FAIL(r, subj, "malformed plugin version \"%s\" (expected dotted numbers such as \"1.2.0\", optionally "
             "with a -suffix)", e->version);
    else PASS(r, subj, "plugin version \"%s\"", e->version);
    if (!e->description || !*e->description) WARN(r, subj, "no description");
    if (e->node_count == 0 && e->command_count == 0) WARN(r, subj, "declares no nodes and no commands");
    if (e->node_count && !e->nodes) { FAIL(r, subj, "node_count %zu but nodes is NULL", e->node_count); return; }
    if (e->command_count && !e->commands) FAIL(r, subj, "command_count %zu but commands is NULL", e->command_count);
    for (size_t i = 0; i < e->node_count; i++) {
        char ns[300];
        check_node_desc(r, e->nodes[i], i, ns, sizeof ns);
        for (size_t j = 0; j < i && e->nodes[i]; j++)
            if (e->nodes[j] && e->nodes[j]->id && e->nodes[i]->id && strcmp(e->nodes[j]->id, e->nodes[i]->id) == 0 &&
                e->nodes[j]->version_major == e->nodes[i]->version_major)
                FAIL(r, ns, "declared twice in this plugin");
    }
    for (size_t i = 0; i < e->command_count && e->commands; i++) {
        const fg_command_desc *c = e->commands[i];
        if (!c || c->struct_size < sizeof(fg_command_desc) || !c->main || !fg_is_ident(c->name))
            FAIL(r, subj, "commands[%zu]: NULL, too small, without main, or with a malformed name", i);
        else if (!c->summary || !*c->summary) WARN(r, subj, "command %s has no summary", c->name);
        else PASS(r, subj, "command \"%s\"", c->name);
    }
}

/* ====================================================================== */
/* Param values from the defaults                                         */

typedef struct ck_params {
    fg_params p;
    char generated[256]; /* ", required: text=..." when values were made up */
    fg_param_value *values;
    char **strings; /* owned */
    size_t string_count;
} ck_params;

static void params_free(ck_params *cp) {
    for (size_t i = 0; i < cp->string_count; i++) free(cp->strings[i]);
    free(cp->strings);
    free(cp->values);
    memset(cp, 0, sizeof *cp);
}

static const char *keep(ck_params *cp, char *s) {
    if (s) cp->strings[cp->string_count++] = s;
    return s;
}

/* Builds the values a graph that gives no params would get, with the
 * runner's own parser (fg_param_parse): PATH defaults resolve against the
 * plugin's dir, OUTPUT defaults under out_dir.  Returns 0, or -1 with a
 * message in why (e.g. a required param: there is nothing to run). */
static int params_with(const fg_node_desc *d, const char *plugin_dir, const char *out_dir, size_t ov_index,
                       const char *ov_text, ck_params *cp, char *why, size_t n) {
    memset(cp, 0, sizeof *cp);
    size_t count = d->param_count;
    cp->values = calloc(count ? count : 1, sizeof *cp->values);
    cp->strings = calloc(count + 1, sizeof *cp->strings);
    /* The host hands params in descriptor order; copy the descs to a plain
     * array in case the plugin's element size differs from ours. */
    fg_param_desc *descs = calloc(count ? count : 1, sizeof *descs);
    if (!cp->values || !cp->strings || !descs) {
        free(descs);
        snprintf(why, n, "out of memory");
        return -1;
    }
    keep(cp, (char *)descs);
    cp->p.count = count;
    cp->p.values = cp->values;
    cp->p.descs = descs;
    for (size_t i = 0; i < count; i++) {
        const fg_param_desc *p = fg_desc_param(d, i);
        descs[i] = *p;
        const char *text = i == ov_index ? ov_text : p->default_json;
        char made[128];
        if (!text) {
            /* A required param: make up a plausible value where one exists. */
            switch (p->type) {
            case FG_PARAM_BOOL: text = "false"; break;
            case FG_PARAM_INT:
            case FG_PARAM_FLOAT:
                snprintf(made, sizeof made, "%.17g", p->min <= p->max ? p->min : 1.0);
                text = made;
                break;
            case FG_PARAM_ENUM:
                snprintf(made, sizeof made, "\"%s\"", p->enum_labels && p->enum_labels[0] ? p->enum_labels[0] : "");
                text = made;
                break;
            case FG_PARAM_STRING: text = "\"Hello there.\""; break;
            case FG_PARAM_OUTPUT: text = "\"check-plugin-output\""; break;
            default:
                snprintf(why, n, "param %s is required and of a type check-plugin cannot invent (%s): not run", p->id,
                         p->type == FG_PARAM_PATH ? "an input file" : "a JSON value");
                return -1;
            }
            size_t used = strlen(cp->generated);
            snprintf(cp->generated + used, sizeof cp->generated - used, "%s%s=%s", used ? ", " : " (required: ", p->id, text);
        }
        cJSON *j = cJSON_Parse(text);
        char *owned = NULL, *msg = NULL;
        int rc = j ? fg_param_parse(p, j, text, plugin_dir, out_dir, 0, &cp->values[i], &owned, &msg) : -1;
        cJSON_Delete(j);
        keep(cp, owned);
        if (rc != 0) {
            snprintf(why, n, "param %s: the runner cannot use the %s %s: %s", p->id,
                     i == ov_index ? "value" : p->default_json ? "default" : "made-up value", text,
                     msg ? msg : "does not parse");
            free(msg);
            return -1;
        }
    }
    if (cp->generated[0]) {
        size_t used = strlen(cp->generated);
        snprintf(cp->generated + used, sizeof cp->generated - used, ")");
    }
    return 0;
}

/* The values a graph that gives no params would get. */
static int params_from_defaults(const fg_node_desc *d, const char *plugin_dir, const char *out_dir, ck_params *cp,
                                char *why, size_t n) {
    return params_with(d, plugin_dir, out_dir, SIZE_MAX, NULL, cp, why, n);
}

/* ====================================================================== */
/* Generated inputs                                                        */

enum { GEN_A = 0, GEN_B = 1, GEN_EMPTY = 2 };
#define GEN_K 103   /* capture markers, as the real layout */
#define GEN_NX 14   /* mesh grid */
#define GEN_NY 16
#define GEN_FPS 100.0
#define GEN_FRAMES 100 /* 1 s */

static float *falloc(fg_buffer *b, size_t n) { return fg_buffer_alloc(b, n * sizeof(float)); }

static const char **names_alloc(fg_buffer *b, size_t n, const char *prefix) {
    const char **names = fg_buffer_alloc(b, (n ? n : 1) * sizeof *names);
    for (size_t i = 0; names && i < n; i++) {
        char s[32];
        snprintf(s, sizeof s, "%s%zu", prefix, i);
        names[i] = fg_buffer_strdup(b, s);
    }
    return names;
}

/* A small closed half-ellipsoid "face" (mm), facing +z, in capture space. */
static fg_buffer *gen_mesh(int empty) {
    fg_mesh *m = (fg_mesh *)fg_buffer_new(FG_TYPE_MESH);
    if (!m || empty) return (fg_buffer *)m;
    fg_buffer *b = &m->header;
    const size_t V = GEN_NX * GEN_NY, T = 2 * (GEN_NX - 1) * (GEN_NY - 1);
    const double A = 70, B = 95, C = 60, pi = 3.14159265358979323846;
    m->vertex_count = V;
    m->triangle_count = T;
    m->positions = falloc(b, V * 3);
    m->normals = falloc(b, V * 3);
    m->uvs = falloc(b, V * 2);
    m->colors = falloc(b, V * 3);
    m->face_xy = falloc(b, V * 2);
    m->parts = fg_buffer_alloc(b, V);
    m->indices = fg_buffer_alloc(b, T * 3 * sizeof(uint32_t));
    m->lip_side = fg_buffer_alloc(b, V);
    for (size_t j = 0; j < GEN_NY; j++)
        for (size_t i = 0; i < GEN_NX; i++) {
            size_t v = j * GEN_NX + i;
            double u = (double)i / (GEN_NX - 1), w = (double)j / (GEN_NY - 1);
            double th = (u - 0.5) * pi * 0.9, ph = (w - 0.5) * pi * 0.8;
            double x = A * cos(ph) * sin(th), y = B * sin(ph), z = C * cos(ph) * cos(th);
            double nx = x / (A * A), ny = y / (B * B), nz = z / (C * C), nl = sqrt(nx * nx + ny * ny + nz * nz);
            float *p = &m->positions[3 * v], *n = &m->normals[3 * v];
            p[0] = (float)x; p[1] = (float)y; p[2] = (float)z;
            n[0] = (float)(nx / nl); n[1] = (float)(ny / nl); n[2] = (float)(nz / nl);
            m->uvs[2 * v] = m->face_xy[2 * v] = (float)u;
            m->uvs[2 * v + 1] = m->face_xy[2 * v + 1] = (float)w;
            m->colors[3 * v] = 0.8f; m->colors[3 * v + 1] = 0.6f; m->colors[3 * v + 2] = 0.5f;
            int lip = fabs(u - 0.5) < 0.15 && fabs(w - 0.3) < 0.06;
            m->parts[v] = lip ? FG_PART_LIP : FG_PART_SKIN;
            m->lip_side[v] = lip ? (w >= 0.3 ? 1 : 2) : 0;
        }
    size_t t = 0;
    for (size_t j = 0; j + 1 < GEN_NY; j++)
        for (size_t i = 0; i + 1 < GEN_NX; i++) {
            uint32_t a = (uint32_t)(j * GEN_NX + i), b1 = a + 1, c = a + GEN_NX, d = c + 1;
            uint32_t *q = &m->indices[6 * t++];
            q[0] = a; q[1] = b1; q[2] = d; q[3] = a; q[4] = d; q[5] = c; /* CCW from +z */
        }
    static const float fxy[FG_FP_COUNT][2] = {{0.25f, 0.62f}, {0.40f, 0.62f}, {0.60f, 0.62f}, {0.75f, 0.62f},
                                              {0.50f, 0.45f}, {0.38f, 0.30f}, {0.62f, 0.30f}, {0.50f, 0.32f},
                                              {0.50f, 0.28f}, {0.50f, 0.05f}, {0.50f, 0.95f}};
    for (int f = 0; f < FG_FP_COUNT; f++) {
        size_t i = (size_t)lrintf(fxy[f][0] * (GEN_NX - 1)), j = (size_t)lrintf(fxy[f][1] * (GEN_NY - 1));
        uint32_t v = (uint32_t)(j * GEN_NX + i);
        m->feature_vertex[f] = v;
        memcpy(m->feature_pos[f], &m->positions[3 * v], 3 * sizeof(float));
    }
    m->capture_scale = m->mesh_scale = 1.0f;
    m->capture_rotation[0] = m->capture_rotation[4] = m->capture_rotation[8] = 1.0f;
    m->marker_count = GEN_K;
    m->marker_pos = falloc(b, GEN_K * 3);
    m->marker_vertex = fg_buffer_alloc(b, GEN_K * sizeof(uint32_t));
    m->marker_lost = fg_buffer_alloc(b, GEN_K);
    m->marker_groups = fg_buffer_alloc(b, GEN_K);
    m->marker_names = names_alloc(b, GEN_K, "m");
    for (size_t k = 0; k < GEN_K; k++) {
        uint32_t v = (uint32_t)(k * (V - 1) / (GEN_K - 1));
        m->marker_vertex[k] = v;
        memcpy(&m->marker_pos[3 * k], &m->positions[3 * v], 3 * sizeof(float));
        m->marker_lost[k] = k % 9 == 8; /* 11 lost, like the real layout */
        m->marker_groups[k] = (uint8_t)(k % FG_MG_COUNT_);
    }
    m->name = fg_buffer_strdup(b, "check-plugin generated head");
    return b;
}

static fg_buffer *gen_phonemes(int empty) {
    static const struct { const char *sym; double end; int cls, word; } ph[] = {
        {"", 0.10, FG_PH_PAUSE, -1}, {"h", 0.18, FG_PH_H, 0}, {"ɛ", 0.30, FG_PH_VOWEL, 0},
        {"l", 0.40, FG_PH_CONSONANT, 0}, {"oʊ", 0.62, FG_PH_DIPHTHONG, 0}, {"ð", 0.70, FG_PH_CONSONANT, 1},
        {"ɛ", 0.80, FG_PH_VOWEL, 1}, {"ɹ", 0.90, FG_PH_CONSONANT, 1}, {"", 1.00, FG_PH_PAUSE, -1}};
    fg_phonemes *p = (fg_phonemes *)fg_buffer_new(FG_TYPE_PHONEMES);
    if (!p || empty) return (fg_buffer *)p;
    size_t n = sizeof ph / sizeof ph[0];
    p->duration = 1.0;
    p->count = n;
    p->items = fg_buffer_alloc(&p->header, n * sizeof *p->items);
    for (size_t i = 0; p->items && i < n; i++) {
        p->items[i].symbol = fg_buffer_strdup(&p->header, ph[i].sym);
        p->items[i].start = i ? ph[i - 1].end : 0.0;
        p->items[i].end = ph[i].end;
        p->items[i].cls = ph[i].cls;
        p->items[i].word = ph[i].word;
    }
    p->text = fg_buffer_strdup(&p->header, "hello there");
    p->language = fg_buffer_strdup(&p->header, "en-us");
    return &p->header;
}

static fg_buffer *gen_motion(int space, int empty) {
    fg_motion *m = (fg_motion *)fg_buffer_new(FG_TYPE_MOTION);
    if (!m) return NULL;
    size_t elems = space == FG_SPACE_MARKERS ? GEN_K : GEN_NX * GEN_NY, J = 4;
    m->space = space;
    m->fps = GEN_FPS;
    if (empty) return &m->header;
    m->frames = GEN_FRAMES;
    m->shape_count = J;
    m->dim = 3 * elems;
    m->shapes = falloc(&m->header, J * m->dim);
    m->weights = falloc(&m->header, GEN_FRAMES * J);
    m->shape_names = names_alloc(&m->header, J, "s");
    if (!m->shapes || !m->weights) return &m->header;
    for (size_t j = 0; j < J; j++)
        for (size_t e = 0; e < elems; e++) {
            if (space == FG_SPACE_MARKERS && e % 9 == 8) continue; /* lost markers: zero rows */
            for (size_t c = 0; c < 3; c++)
                m->shapes[j * m->dim + 3 * e + c] = (float)(0.5 * sin(0.37 * (double)(e + 1) * (double)(j + 1) + (double)c));
        }
    for (size_t f = 0; f < GEN_FRAMES; f++)
        for (size_t j = 0; j < J; j++)
            m->weights[f * J + j] = j == J - 1 ? 1.0f : (float)(0.5 + 0.5 * sin(0.1 * (double)f * (double)(j + 1)));
    return &m->header;
}

static fg_buffer *gen_input(int type, int variant) {
    int empty = variant == GEN_EMPTY;
    switch (type) {
    case FG_TYPE_TEXT: {
        fg_text *t = (fg_text *)fg_buffer_new(type);
        if (t) t->text = fg_buffer_strdup(&t->header, empty ? "" : "Hello there.");
        return (fg_buffer *)t;
    }
    case FG_TYPE_PHONEMES: return gen_phonemes(empty);
    case FG_TYPE_AUDIO: {
        fg_audio *a = (fg_audio *)fg_buffer_new(type);
        if (!a) return NULL;
        a->sample_rate = 22050;
        if (empty) return &a->header;
        a->count = 22050;
        a->samples = falloc(&a->header, a->count);
        for (size_t i = 0; a->samples && i < a->count; i++)
            a->samples[i] = (float)(0.25 * sin(2 * 3.14159265358979 * 220.0 * (double)i / 22050.0));
        return &a->header;
    }
    case FG_TYPE_ANY: /* a probe-like node gets a track */
    case FG_TYPE_TRACK: {
        fg_track *t = (fg_track *)fg_buffer_new(FG_TYPE_TRACK);
        if (!t) return NULL;
        t->fps = GEN_FPS;
        t->channels = 6;
        t->names = names_alloc(&t->header, 6, "c");
        if (empty) return &t->header;
        t->frames = GEN_FRAMES;
        t->data = falloc(&t->header, GEN_FRAMES * 6);
        for (size_t i = 0; t->data && i < GEN_FRAMES * 6; i++) t->data[i] = (float)(0.5 + 0.5 * sin(0.05 * (double)i));
        return &t->header;
    }
    case FG_TYPE_FIELD: {
        fg_field *f = (fg_field *)fg_buffer_new(type);
        if (!f) return NULL;
        f->domain = variant == GEN_B ? FG_FIELD_MARKERS : FG_FIELD_VERTICES;
        f->channels = 2;
        f->names = names_alloc(&f->header, 2, "r");
        if (empty) return &f->header;
        f->count = f->domain == FG_FIELD_MARKERS ? GEN_K : GEN_NX * GEN_NY;
        f->data = falloc(&f->header, f->count * 2);
        for (size_t e = 0; f->data && e < f->count; e++) {
            /* Two regions split at x = 0.5 with a 0.2 joint; they sum to 1. */
            double x = f->domain == FG_FIELD_MARKERS ? (double)e / (GEN_K - 1) : (double)(e % GEN_NX) / (GEN_NX - 1);
            double w = x < 0.4 ? 1.0 : x > 0.6 ? 0.0 : (0.6 - x) / 0.2;
            f->data[2 * e] = (float)w;
            f->data[2 * e + 1] = (float)(1.0 - w);
        }
        return &f->header;
    }
    case FG_TYPE_MARKERS: {
        fg_markers *mk = (fg_markers *)fg_buffer_new(type);
        if (!mk || empty) return (fg_buffer *)mk;
        fg_mesh *mesh = (fg_mesh *)gen_mesh(0);
        if (!mesh) return &mk->header;
        mk->count = GEN_K;
        mk->positions = falloc(&mk->header, GEN_K * 3);
        mk->names = names_alloc(&mk->header, GEN_K, "m");
        mk->groups = fg_buffer_alloc(&mk->header, GEN_K);
        mk->lost = fg_buffer_alloc(&mk->header, GEN_K);
        if (mk->positions && mk->groups && mk->lost && mesh->marker_pos) {
            memcpy(mk->positions, mesh->marker_pos, GEN_K * 3 * sizeof(float));
            memcpy(mk->groups, mesh->marker_groups, GEN_K);
            memcpy(mk->lost, mesh->marker_lost, GEN_K);
        }
        fg_buffer_free(&mesh->header);
        return &mk->header;
    }
    case FG_TYPE_MESH: return gen_mesh(empty);
    case FG_TYPE_LAYOUT: {
        fg_layout *l = (fg_layout *)fg_buffer_new(type);
        if (!l || empty) return (fg_buffer *)l;
        l->node_count = 3;
        l->nodes = fg_buffer_alloc(&l->header, 3 * sizeof *l->nodes);
        l->region_count = 2;
        const char **names = fg_buffer_alloc(&l->header, 2 * sizeof *names);
        if (!l->nodes || !names) return &l->header;
        names[0] = fg_buffer_strdup(&l->header, "right");
        names[1] = fg_buffer_strdup(&l->header, "left");
        l->region_names = names;
        l->nodes[0] = (fg_layout_node){FG_LAYOUT_SPLIT_X, 0.5f, 0.2f, 1, 2, -1};
        l->nodes[1] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 0};
        l->nodes[2] = (fg_layout_node){FG_LAYOUT_LEAF, 0, 0, -1, -1, 1};
        return &l->header;
    }
    case FG_TYPE_MOTION: return gen_motion(variant == GEN_B ? FG_SPACE_VERTICES : FG_SPACE_MARKERS, empty);
    default: return NULL;
    }
}

static const char *variant_name(int v) {
    return v == GEN_A ? "marker-space motions, vertex fields" : v == GEN_B ? "vertex-space motions, marker fields"
                                                                          : "empty buffers";
}

/* ====================================================================== */
/* Output checks: structure (fg_buffer_check), finite numbers, a hash     */

typedef struct ck_hash { uint64_t h; size_t nonfinite; } ck_hash;

static void hbytes(ck_hash *s, const void *p, size_t n) {
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) s->h = (s->h ^ c[i]) * 0x100000001b3ull;
}
static void hstr(ck_hash *s, const char *str) {
    if (str) hbytes(s, str, strlen(str) + 1);
    else hbytes(s, "\xff", 1);
}
static void hfloats(ck_hash *s, const float *f, size_t n) {
    if (!f) return;
    for (size_t i = 0; i < n; i++) s->nonfinite += !isfinite(f[i]);
    hbytes(s, f, n * sizeof *f);
}
static void hnames(ck_hash *s, const char *const *names, size_t n) {
    for (size_t i = 0; names && i < n; i++) hstr(s, names[i]);
}
#define HV(s, v) hbytes(s, &(v), sizeof(v))

/* Only called after fg_buffer_check passed, so declared arrays exist. */
static ck_hash hash_buffer(const fg_buffer *b) {
    ck_hash s = {0xcbf29ce484222325ull, 0};
    HV(&s, b->type);
    switch (b->type) {
    case FG_TYPE_TEXT: hstr(&s, ((const fg_text *)b)->text); break;
    case FG_TYPE_PHONEMES: {
        const fg_phonemes *p = (const fg_phonemes *)b;
        HV(&s, p->duration); HV(&s, p->count);
        for (size_t i = 0; i < p->count; i++) {
            hstr(&s, p->items[i].symbol);
            HV(&s, p->items[i].start); HV(&s, p->items[i].end); HV(&s, p->items[i].cls); HV(&s, p->items[i].word);
        }
        hstr(&s, p->text); hstr(&s, p->language);
        break;
    }
    case FG_TYPE_AUDIO: {
        const fg_audio *a = (const fg_audio *)b;
        HV(&s, a->sample_rate); HV(&s, a->count); hfloats(&s, a->samples, a->count);
        break;
    }
    case FG_TYPE_TRACK: {
        const fg_track *t = (const fg_track *)b;
        HV(&s, t->fps); HV(&s, t->frames); HV(&s, t->channels);
        hfloats(&s, t->data, t->frames * t->channels); hnames(&s, t->names, t->channels);
        break;
    }
    case FG_TYPE_FIELD: {
        const fg_field *f = (const fg_field *)b;
        HV(&s, f->domain); HV(&s, f->count); HV(&s, f->channels);
        hfloats(&s, f->data, f->count * f->channels); hnames(&s, f->names, f->channels);
        break;
    }
    case FG_TYPE_MARKERS: {
        const fg_markers *m = (const fg_markers *)b;
        HV(&s, m->count); hfloats(&s, m->positions, 3 * m->count); hnames(&s, m->names, m->count);
        if (m->groups) hbytes(&s, m->groups, m->count);
        if (m->lost) hbytes(&s, m->lost, m->count);
        break;
    }
    case FG_TYPE_MESH: {
        const fg_mesh *m = (const fg_mesh *)b;
        size_t V = m->vertex_count;
        HV(&s, V); HV(&s, m->triangle_count);
        hfloats(&s, m->positions, 3 * V); hfloats(&s, m->normals, 3 * V);
        hfloats(&s, m->uvs, 2 * V); hfloats(&s, m->colors, 3 * V); hfloats(&s, m->face_xy, 2 * V);
        if (m->parts) hbytes(&s, m->parts, V);
        hbytes(&s, m->indices, 3 * m->triangle_count * sizeof(uint32_t));
        hbytes(&s, m->feature_vertex, sizeof m->feature_vertex);
        hfloats(&s, &m->feature_pos[0][0], 3 * FG_FP_COUNT);
        hfloats(&s, &m->capture_scale, 1); hfloats(&s, m->capture_rotation, 9);
        hfloats(&s, m->capture_translation, 3); hfloats(&s, &m->mesh_scale, 1);
        HV(&s, m->marker_count); hfloats(&s, m->marker_pos, 3 * m->marker_count);
        if (m->marker_vertex) hbytes(&s, m->marker_vertex, m->marker_count * sizeof(uint32_t));
        if (m->marker_lost) hbytes(&s, m->marker_lost, m->marker_count);
        hnames(&s, m->marker_names, m->marker_count);
        HV(&s, m->cut_edge_count);
        if (m->cut_edges) hbytes(&s, m->cut_edges, 2 * m->cut_edge_count * sizeof(uint32_t));
        hstr(&s, m->name);
        break;
    }
    case FG_TYPE_LAYOUT: {
        const fg_layout *l = (const fg_layout *)b;
        HV(&s, l->node_count);
        for (size_t i = 0; i < l->node_count; i++) {
            const fg_layout_node *n = &l->nodes[i];
            HV(&s, n->kind); hfloats(&s, &n->at, 1); hfloats(&s, &n->joint, 1); HV(&s, n->a); HV(&s, n->b); HV(&s, n->region);
        }
        hnames(&s, l->region_names, l->region_count);
        break;
    }
    case FG_TYPE_MOTION: {
        const fg_motion *m = (const fg_motion *)b;
        HV(&s, m->space); HV(&s, m->fps); HV(&s, m->frames); HV(&s, m->shape_count); HV(&s, m->dim);
        hfloats(&s, m->shapes, m->shape_count * m->dim); hfloats(&s, m->weights, m->frames * m->shape_count);
        hnames(&s, m->shape_names, m->shape_count);
        if (m->shape_region) hbytes(&s, m->shape_region, m->shape_count * sizeof(int32_t));
        break;
    }
    default: break;
    }
    return s;
}

/* ====================================================================== */
/* The instrumented host                                                   */

typedef struct ck_ctx {
    fg_host_ctx fw;  /* first member: the plugin's h is &fw.host          */
    fg_host base;    /* the framework's own services, which we wrap       */
    long allocs;     /* allocation requests since the counter was reset   */
    long fail_at;    /* 1-based request that fails on purpose; 0: none    */
    int injected;    /* a request was failed on purpose                   */
    void **live;     /* scratch blocks from alloc/strdup not yet freed    */
    size_t live_count, live_cap;
} ck_ctx;

static ck_ctx *ck_of(const fg_host *h) { return (ck_ctx *)(void *)(uintptr_t)h; }

static int ck_fault(ck_ctx *c) {
    c->allocs++;
    if (c->fail_at && c->allocs == c->fail_at) { c->injected = 1; return 1; }
    return 0;
}

static void *ck_alloc(const fg_host *h, size_t bytes) {
    ck_ctx *c = ck_of(h);
    if (ck_fault(c)) return NULL;
    void *p = c->base.alloc(h, bytes);
    if (!p) return NULL;
    if (c->live_count == c->live_cap) {
        size_t nc = c->live_cap ? 2 * c->live_cap : 64;
        void **n = realloc(c->live, nc * sizeof *n);
        if (!n) { c->base.free(h, p); return NULL; }
        c->live = n;
        c->live_cap = nc;
    }
    c->live[c->live_count++] = p;
    return p;
}

static void ck_free(const fg_host *h, void *p) {
    ck_ctx *c = ck_of(h);
    if (!p) return;
    for (size_t i = c->live_count; i-- > 0;)
        if (c->live[i] == p) {
            /* Keep the order: blocks older than a baseline stay in front. */
            memmove(&c->live[i], &c->live[i + 1], (c->live_count - i - 1) * sizeof *c->live);
            c->live_count--;
            c->base.free(h, p);
            return;
        }
    /* Not ours: freeing it would corrupt the heap.  Remember the fact. */
    c->base.error(h, NULL, "host->free called on a pointer that host->alloc did not return");
}

static char *ck_strdup(const fg_host *h, const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = ck_alloc(h, n);
    if (d) memcpy(d, s, n);
    return d;
}

static fg_buffer *ck_buffer_new(const fg_host *h, int type) {
    ck_ctx *c = ck_of(h);
    return ck_fault(c) ? NULL : c->base.buffer_new(h, type);
}

static void *ck_buffer_alloc(const fg_host *h, fg_buffer *b, size_t bytes) {
    ck_ctx *c = ck_of(h);
    return ck_fault(c) ? NULL : c->base.buffer_alloc(h, b, bytes);
}

static char *ck_buffer_strdup(const fg_host *h, fg_buffer *b, const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = ck_buffer_alloc(h, b, n);
    if (d) memcpy(d, s, n);
    return d;
}

static void ck_init(ck_ctx *c, const fg_node_type *t, const char *out_dir) {
    memset(c, 0, sizeof *c);
    fg_host_init(&c->fw, "check", t->full_id, t->plugin, 0);
    c->fw.log_level = 99; /* the plugin's log lines are not the report */
    c->fw.out_dir = out_dir;
    c->base = c->fw.host;
    c->fw.host.alloc = ck_alloc;
    c->fw.host.free = ck_free;
    c->fw.host.strdup = ck_strdup;
    c->fw.host.buffer_new = ck_buffer_new;
    c->fw.host.buffer_alloc = ck_buffer_alloc;
    c->fw.host.buffer_strdup = ck_buffer_strdup;
}

/* Frees scratch blocks still live (after the leak check has looked). */
static void ck_release_live(ck_ctx *c, size_t from) {
    while (c->live_count > from) c->base.free(&c->fw.host, c->live[--c->live_count]);
}

static void ck_cleanup(ck_ctx *c) {
    ck_release_live(c, 0);
    free(c->live);
    fg_host_cleanup(&c->fw);
}

/* ---- stdout/stderr capture: a plugin must not print ---- */

static int cap_fd = -1;
static int saved_out = -1, saved_err = -1;

static void capture_begin(void) {
    if (cap_fd < 0) return;
    fflush(stdout);
    fflush(stderr);
    if (ftruncate(cap_fd, 0) != 0 || lseek(cap_fd, 0, SEEK_SET) < 0) return;
    saved_out = dup(1);
    saved_err = dup(2);
    dup2(cap_fd, 1);
    dup2(cap_fd, 2);
}

/* Restores the streams; returns the first bytes printed (0 if none). */
static size_t capture_end(char *buf, size_t n) {
    if (cap_fd < 0 || saved_out < 0) { buf[0] = 0; return 0; }
    fflush(stdout);
    fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(saved_out);
    close(saved_err);
    saved_out = saved_err = -1;
    ssize_t got = pread(cap_fd, buf, n - 1, 0);
    buf[got > 0 ? got : 0] = 0;
    for (char *p = buf; *p; p++)
        if (*p == '\n') { *p = 0; break; }
    return got > 0 ? (size_t)got : 0;
}

/* ---- one callback ---- */

typedef struct ck_call {
    int rc;
    int reported;        /* host->error was called                        */
    char error[512];     /* its message                                   */
    char printed[200];   /* what the plugin printed, if anything          */
    int left_open;       /* outputs begun and not committed               */
} ck_call;

static void call_begin(ck_ctx *c) {
    fg_host_begin_call(&c->fw);
    capture_begin();
}

static void call_end(ck_ctx *c, ck_call *k, fg_buffer *const *keep, size_t keep_count) {
    capture_end(k->printed, sizeof k->printed);
    k->reported = c->fw.error != NULL;
    snprintf(k->error, sizeof k->error, "%s%s%s", c->fw.error_path ? c->fw.error_path : "",
             c->fw.error_path ? ": " : "", c->fw.error ? c->fw.error : "");
    k->left_open = (int)c->fw.open_count;
    fg_host_end_call(&c->fw, k->rc == FG_OK, keep, keep_count);
}

/* A failing call must have said why; a call must not print. */
static void judge_call(ck_report *r, const char *subj, const char *what, const ck_call *k) {
    if (k->rc != FG_OK && !k->reported)
        FAIL(r, subj, "%s returned %d without reporting an error through host->error", what, k->rc);
    if (k->printed[0]) WARN(r, subj, "%s printed to stdout/stderr (use host->log / host->error): \"%s\"", what, k->printed);
    if (k->rc == FG_OK && k->left_open)
        FAIL(r, subj, "%s succeeded but left %d output(s) begun and not committed", what, k->left_open);
}

/* ====================================================================== */
/* Running one node                                                        */

typedef struct ck_ports {
    size_t nin, nout;
    const fg_port_desc *in, *out; /* read with fg_port_at */
} ck_ports;

typedef struct ck_run {
    ck_call call;
    fg_buffer **outputs; /* nout, owned when rc == FG_OK */
    size_t nout;
    uint64_t hash;       /* of all outputs                                */
    uint64_t *hashes;    /* per output                                    */
    int bad;             /* outputs failed a check (reported)             */
    double seconds;
    long allocs;
} ck_run;

static void run_free(ck_run *run) {
    for (size_t o = 0; run->outputs && o < run->nout; o++) fg_buffer_free(run->outputs[o]);
    free(run->outputs);
    free(run->hashes);
    run->outputs = NULL;
    run->hashes = NULL;
}

/* The outputs two runs disagree on, as "a, b" (empty if none). */
static void differing(const ck_run *x, const ck_run *y, const ck_ports *ports, char *buf, size_t n) {
    buf[0] = 0;
    for (size_t o = 0; o < ports->nout && x->hashes && y->hashes; o++)
        if (x->hashes[o] != y->hashes[o]) {
            size_t used = strlen(buf);
            snprintf(buf + used, n - used, "%s%s", used ? ", " : "", fg_port_at(ports->out, o)->id);
        }
}

/* process() once; on success checks every output.  `quiet` suppresses the
 * per-output PASS lines (repeat runs). */
static void run_process(ck_report *r, ck_ctx *c, const char *subj, const fg_node_desc *d, void *inst,
                        const ck_params *cp, const ck_ports *ports, fg_buffer **inputs, ck_run *run, int quiet) {
    memset(run, 0, sizeof *run);
    run->nout = ports->nout;
    run->outputs = calloc(ports->nout ? ports->nout : 1, sizeof *run->outputs);
    run->hashes = calloc(ports->nout ? ports->nout : 1, sizeof *run->hashes);
    if (!run->outputs || !run->hashes) { run->call.rc = FG_ENOMEM; return; }
    c->allocs = 0;
    double t0 = now_s();
    call_begin(c);
    run->call.rc = d->process(inst, &cp->p, (const fg_buffer *const *)inputs, run->outputs, &c->fw.host);
    run->seconds = now_s() - t0;
    run->allocs = c->allocs;
    int ok = run->call.rc == FG_OK;
    /* Keep only outputs the host made in this call; the rest it frees. */
    for (size_t o = 0; o < ports->nout; o++)
        if (run->outputs[o] && !fg_host_made(&c->fw, run->outputs[o])) {
            if (ok) FAIL(r, subj, "output %s is not a buffer made by host->buffer_new in this call", fg_port_at(ports->out, o)->id);
            run->outputs[o] = NULL;
            run->bad = 1;
        }
    call_end(c, &run->call, run->outputs, ok ? ports->nout : 0);
    if (!ok) {
        memset(run->outputs, 0, ports->nout * sizeof *run->outputs); /* the host freed them */
        return;
    }
    ck_hash all = {0xcbf29ce484222325ull, 0};
    for (size_t o = 0; o < ports->nout; o++) {
        const fg_port_desc *p = fg_port_at(ports->out, o);
        const fg_buffer *b = run->outputs[o];
        char why[256];
        if (!b) {
            if (!run->bad) FAIL(r, subj, "process() returned FG_OK but did not set output %s", p->id);
            run->bad = 1;
            continue;
        }
        if ((int)b->type != p->type) {
            FAIL(r, subj, "output %s is %s, the port declares %s", p->id, str_or(fg_type_name((int)b->type), "(unknown)"),
                 str_or(fg_type_name(p->type), "(unknown)"));
            run->bad = 1;
            continue;
        }
        if (fg_buffer_check(b, why, sizeof why) != 0) {
            FAIL(r, subj, "output %s (%s) is malformed: %s", p->id, fg_type_name(p->type), why);
            run->bad = 1;
            continue;
        }
        ck_hash h = hash_buffer(b);
        if (h.nonfinite) {
            FAIL(r, subj, "output %s (%s) holds %zu NaN/infinite numbers", p->id, fg_type_name(p->type), h.nonfinite);
            run->bad = 1;
            continue;
        }
        hbytes(&all, &h.h, sizeof h.h);
        run->hashes[o] = h.h;
        if (!quiet) PASS(r, subj, "output %s: a well-formed %s with finite numbers", p->id, fg_type_name(p->type));
    }
    run->hash = all.h;
}

/* Which optional inputs get a buffer: all, none, or only input k (>= 0);
 * required inputs always do.  A node may need e.g. exactly one of two
 * optional inputs, so when "all" is refused each one alone is tried. */
enum { CONN_ALL = -1, CONN_NO_OPTIONAL = -2 };

static fg_buffer **make_inputs(const ck_ports *ports, int variant, int conn) {
    fg_buffer **in = calloc(ports->nin ? ports->nin : 1, sizeof *in);
    for (size_t i = 0; in && i < ports->nin; i++) {
        const fg_port_desc *p = fg_port_at(ports->in, i);
        int wired = !p->optional || conn == CONN_ALL || conn == (int)i;
        in[i] = wired ? gen_input(p->type, variant) : NULL;
    }
    return in;
}

/* ", only optional input audio connected" etc., for the report. */
static void conn_name(const ck_ports *ports, int conn, char *buf, size_t n) {
    if (conn == CONN_ALL) buf[0] = 0;
    else if (conn == CONN_NO_OPTIONAL) snprintf(buf, n, ", optional inputs unconnected");
    else snprintf(buf, n, ", of the optional inputs only %s connected", fg_port_at(ports->in, (size_t)conn)->id);
}

static void free_inputs(fg_buffer **in, size_t n) {
    for (size_t i = 0; in && i < n; i++) fg_buffer_free(in[i]);
    free(in);
}

/* create() with the defaults; NULL instance with rc in *rc on failure. */
static void *make_instance(ck_report *r, ck_ctx *c, const char *subj, const fg_node_desc *d, const ck_params *cp,
                           int *rc, int judge) {
    void *inst = NULL;
    ck_call k = {0};
    if (!d->create) { /* a stateless node: the runtime passes NULL */
        *rc = FG_OK;
        return NULL;
    }
    call_begin(c);
    k.rc = d->create(&cp->p, &inst, &c->fw.host);
    call_end(c, &k, NULL, 0);
    if (judge) judge_call(r, subj, "create()", &k);
    if (judge && k.rc != FG_OK) FAIL(r, subj, "create() with the default params failed (%d): %s", k.rc, k.error);
    *rc = k.rc;
    return k.rc == FG_OK ? inst : NULL;
}

static void destroy_instance(ck_ctx *c, const fg_node_desc *d, void *inst) {
    ck_call k = {0};
    if (!d->destroy) return;
    call_begin(c);
    d->destroy(inst, &c->fw.host);
    call_end(c, &k, NULL, 0);
}

/* ports() for the defaults, or the static lists. */
static int get_ports(ck_report *r, ck_ctx *c, const char *subj, const fg_node_desc *d, const ck_params *cp,
                     ck_ports *ports, fg_port_list *list) {
    memset(list, 0, sizeof *list);
    if (!d->ports) {
        *ports = (ck_ports){d->input_count, d->output_count, d->inputs, d->outputs};
        return 0;
    }
    ck_call k = {0};
    call_begin(c);
    k.rc = d->ports(&cp->p, list, &c->fw.host);
    call_end(c, &k, NULL, 0);
    judge_call(r, subj, "ports()", &k);
    if (k.rc != FG_OK) {
        FAIL(r, subj, "ports() failed for the default params (%d): %s", k.rc, k.error);
        return -1;
    }
    int a = check_port_list(r, subj, "input", list->inputs, list->input_count, 1);
    int b = check_port_list(r, subj, "output", list->outputs, list->output_count, 0);
    if (!a || !b) return -1;
    PASS(r, subj, "ports() for the defaults: %zu inputs, %zu outputs, known types, unique ids", list->input_count,
         list->output_count);
    *ports = (ck_ports){list->input_count, list->output_count, list->inputs, list->outputs};
    return 0;
}

/* Fail each allocation of create()+process() once, in turn. */
static void fault_injection(ck_report *r, ck_ctx *c, const char *subj, const fg_node_desc *d, const ck_params *cp,
                            const ck_ports *ports, int variant, int conn, long total) {
    long n = total < CK_FAULT_MAX ? total : CK_FAULT_MAX, tried = 0, unreported = 0, leaky = 0, first_leak = 0;
    int failed = 0;
    double t0 = now_s();
    for (long k = 1; k <= n && now_s() - t0 < CK_FAULT_BUDGET_S; k++, tried++) {
        phase(r, "fault injection: allocation %ld of %ld fails", k, total);
        size_t live0 = c->live_count;
        c->allocs = 0;
        c->fail_at = k;
        c->injected = 0;
        int rc;
        void *inst = make_instance(r, c, subj, d, cp, &rc, 0);
        long used = c->allocs;
        if (rc == FG_OK) {
            fg_buffer **in = make_inputs(ports, variant, conn);
            ck_run run;
            c->fail_at = k > used ? k - used : 0; /* process() counts from 0 again */
            run_process(r, c, subj, d, inst, cp, ports, in, &run, 1);
            rc = run.call.rc;
            if (rc != FG_OK && !run.call.reported) unreported++;
            if (rc == FG_OK && c->injected && run.bad) failed = 1; /* reported by run_process */
            run_free(&run);
            free_inputs(in, ports->nin);
            destroy_instance(c, d, inst);
        }
        c->fail_at = 0;
        if (c->live_count > live0) {
            if (!leaky++) first_leak = k;
            ck_release_live(c, live0);
        }
    }
    if (leaky) {
        FAIL(r, subj, "leaks host->alloc blocks after a failed allocation (%ld of %ld cases, first when allocation %ld failed)",
             leaky, tried, first_leak);
        failed = 1;
    }
    if (unreported)
        WARN(r, subj, "%ld failed allocation(s) ended in an error code without a host->error message", unreported);
    if (!failed)
        PASS(r, subj, "allocation failure injected at each of %ld/%ld allocations: no crash, no leak", tried, total);
}

/* ---- ports() that depend on params: try other values than the defaults ---- */

#define CK_PORT_VARIATIONS 16

/* Up to `max` other values of param i as JSON text: the ends of an INT or
 * FLOAT range, the other bool, every other enum label. */
static size_t param_variations(const fg_param_desc *p, char vals[][128], size_t max) {
    size_t n = 0;
    int ranged = p->min <= p->max && isfinite(p->min) && isfinite(p->max);
    switch (p->type) {
    case FG_PARAM_BOOL:
        snprintf(vals[n++], 128, "%s", p->default_json && strcmp(p->default_json, "true") == 0 ? "false" : "true");
        break;
    case FG_PARAM_INT:
    case FG_PARAM_FLOAT:
        if (!ranged) break;
        snprintf(vals[n++], 128, p->type == FG_PARAM_INT ? "%.0f" : "%.17g", p->type == FG_PARAM_INT ? ceil(p->min) : p->min);
        if (p->max != p->min && n < max)
            snprintf(vals[n++], 128, p->type == FG_PARAM_INT ? "%.0f" : "%.17g", p->type == FG_PARAM_INT ? floor(p->max) : p->max);
        break;
    case FG_PARAM_ENUM:
        for (const char *const *l = p->enum_labels; l && *l && n < max; l++) {
            char lab[128];
            snprintf(lab, sizeof lab, "\"%s\"", *l);
            if (!p->default_json || strcmp(lab, p->default_json) != 0) memcpy(vals[n++], lab, sizeof lab);
        }
        break;
    default: break; /* strings, paths, curves, layouts: no generic other value */
    }
    return n;
}

/* For each other value of one param at a time: validate() (it may refuse
 * the value, that is its right), ports() must succeed or report why and
 * give well-formed lists; when they differ from the defaults' lists, the
 * node is created and run on generated inputs for those ports too, so an
 * input index computed from a param is exercised. */
static void check_port_variations(ck_report *r, const fg_node_type *t, const char *out_dir, const ck_ports *def) {
    const fg_node_desc *d = t->desc;
    const char *subj = t->full_id;
    size_t tried = 0;
    for (size_t i = 0; i < d->param_count && tried < CK_PORT_VARIATIONS; i++) {
        const fg_param_desc *pd = fg_desc_param(d, i);
        char vals[CK_PORT_VARIATIONS][128];
        size_t nv = param_variations(pd, vals, CK_PORT_VARIATIONS - tried);
        for (size_t k = 0; k < nv; k++, tried++) {
            char what[300], why[512];
            snprintf(what, sizeof what, "%s=%s", pd->id, vals[k]);
            phase(r, "ports() for %s", what);
            ck_params cp;
            if (params_with(d, t->plugin->dir, out_dir, i, vals[k], &cp, why, sizeof why) != 0) {
                FAIL(r, subj, "%s", why);
                params_free(&cp);
                continue;
            }
            ck_ctx c;
            ck_init(&c, t, out_dir);
            ck_call k1 = {0};
            if (d->validate) {
                call_begin(&c);
                k1.rc = d->validate(&cp.p, &c.fw.host);
                call_end(&c, &k1, NULL, 0);
                judge_call(r, subj, "validate()", &k1);
            }
            if (k1.rc == FG_OK) {
                ck_call k2 = {0};
                fg_port_list list = {0};
                call_begin(&c);
                k2.rc = d->ports(&cp.p, &list, &c.fw.host);
                call_end(&c, &k2, NULL, 0);
                char sub[400];
                snprintf(sub, sizeof sub, "ports() for %s", what);
                judge_call(r, subj, sub, &k2);
                if (k2.rc != FG_OK) {
                    if (k2.reported) PASS(r, subj, "ports() for %s: refused with \"%s\"", what, k2.error);
                } else if (check_port_list(r, subj, "input", list.inputs, list.input_count, 1) &&
                           check_port_list(r, subj, "output", list.outputs, list.output_count, 0)) {
                    ck_ports ports = {list.input_count, list.output_count, list.inputs, list.outputs};
                    int same = ports.nin == def->nin && ports.nout == def->nout;
                    for (size_t q = 0; same && q < ports.nin; q++)
                        same = fg_port_at(ports.in, q)->type == fg_port_at(def->in, q)->type &&
                               strcmp(fg_port_at(ports.in, q)->id, fg_port_at(def->in, q)->id) == 0;
                    for (size_t q = 0; same && q < ports.nout; q++)
                        same = fg_port_at(ports.out, q)->type == fg_port_at(def->out, q)->type &&
                               strcmp(fg_port_at(ports.out, q)->id, fg_port_at(def->out, q)->id) == 0;
                    char ran[200] = "";
                    if (!same) {
                        phase(r, "create() and process() for %s", what);
                        const size_t port_blocks = c.live_count;
                        int rc;
                        void *inst = make_instance(r, &c, subj, d, &cp, &rc, 1);
                        if (rc == FG_OK) {
                            ck_run run = {0};
                            for (int v = GEN_A; v <= GEN_B; v++) {
                                fg_buffer **in = make_inputs(&ports, v, CONN_ALL);
                                run_process(r, &c, subj, d, inst, &cp, &ports, in, &run, 1);
                                free_inputs(in, ports.nin);
                                judge_call(r, subj, "process()", &run.call);
                                if (run.call.rc == FG_OK) break;
                                run_free(&run);
                            }
                            if (run.call.rc == FG_OK && !run.bad) snprintf(ran, sizeof ran, "; process() on generated inputs set every output");
                            else if (run.call.rc != FG_OK) snprintf(ran, sizeof ran, "; process() refused the generated inputs");
                            else snprintf(ran, sizeof ran, "; process() gave bad outputs (above)");
                            run_free(&run);
                            destroy_instance(&c, d, inst);
                            if (c.live_count > port_blocks)
                                FAIL(r, subj, "for %s, after destroy(), %zu block(s) from host->alloc were never freed", what,
                                     c.live_count - port_blocks);
                        }
                    }
                    PASS(r, subj, "ports() for %s: %zu inputs, %zu outputs%s%s", what, ports.nin, ports.nout,
                         same ? " (as for the defaults)" : "", ran);
                }
            }
            ck_cleanup(&c);
            params_free(&cp);
        }
    }
}

static void check_node_run(ck_report *r, const fg_node_type *t, const char *out_dir) {
    const fg_node_desc *d = t->desc;
    const char *subj = t->full_id;
    ck_params cp;
    char why[512];
    phase(r, "building the default params");
    if (params_from_defaults(d, t->plugin->dir, out_dir, &cp, why, sizeof why) != 0) {
        WARN(r, subj, "%s", why);
        params_free(&cp);
        return;
    }
    ck_ctx c;
    ck_init(&c, t, out_dir);
    if (d->validate) {
        phase(r, "validate() with the default params");
        ck_call k = {0};
        call_begin(&c);
        k.rc = d->validate(&cp.p, &c.fw.host);
        call_end(&c, &k, NULL, 0);
        judge_call(r, subj, "validate()", &k);
        if (k.rc != FG_OK) FAIL(r, subj, "validate() rejects the default params (%d): %s", k.rc, k.error);
        else PASS(r, subj, "validate() accepts the default params");
    }
    ck_ports ports;
    fg_port_list list;
    phase(r, "ports() with the default params");
    if (get_ports(r, &c, subj, d, &cp, &ports, &list) != 0) goto out;
    const size_t port_blocks = c.live_count; /* the port list: not a leak */

    phase(r, "create() with the default params");
    int rc;
    c.allocs = 0;
    void *inst = make_instance(r, &c, subj, d, &cp, &rc, 1);
    const long create_allocs = c.allocs; /* with first.allocs: what fault injection walks */
    if (rc != FG_OK) goto out;
    if (d->create) PASS(r, subj, "create() with the default params%s", cp.generated);

    /* Generated inputs: the two consistent input sets with every input
     * connected; if both are refused, the optional inputs one at a time,
     * then none of them. */
    ck_run first = {0};
    int variant = -1, conn = CONN_ALL;
    size_t optional = 0;
    for (size_t i = 0; i < ports.nin; i++) optional += fg_port_at(ports.in, i)->optional != 0;
    char refused[2][512] = {"", ""};
    int *choices = malloc((ports.nin + 2) * sizeof *choices);
    size_t nchoices = 0;
    if (choices) {
        choices[nchoices++] = CONN_ALL;
        for (size_t i = 0; optional && i < ports.nin; i++)
            if (fg_port_at(ports.in, i)->optional) choices[nchoices++] = (int)i;
        if (optional) choices[nchoices++] = CONN_NO_OPTIONAL;
    }
    for (size_t ci = 0; ci < nchoices && variant < 0; ci++) {
        char cn[160];
        conn_name(&ports, choices[ci], cn, sizeof cn);
        for (int v = GEN_A; v <= GEN_B && variant < 0; v++) {
            phase(r, "process() on generated inputs (%s%s)", variant_name(v), cn);
            fg_buffer **in = make_inputs(&ports, v, choices[ci]);
            run_process(r, &c, subj, d, inst, &cp, &ports, in, &first, 0);
            free_inputs(in, ports.nin);
            judge_call(r, subj, "process()", &first.call);
            if (first.call.rc == FG_OK) {
                variant = v;
                conn = choices[ci];
                if (!first.bad)
                    PASS(r, subj, "process() on generated inputs (%s%s) set every output (%.1f ms)", variant_name(v), cn,
                         1e3 * first.seconds);
            } else {
                if (ci == 0) snprintf(refused[v], sizeof refused[v], "%s", first.call.error);
                run_free(&first);
            }
        }
    }
    free(choices);
    if (variant < 0) {
        if (ports.nin == 0)
            FAIL(r, subj, "process() failed with the default params and no inputs: %s", refused[0]);
        else if (strcmp(refused[0], refused[1]) == 0)
            WARN(r, subj, "process() refused every generated input set (%s): not run further", refused[0]);
        else
            WARN(r, subj, "process() refused every generated input set (%s: %s; %s: %s): not run further",
                 variant_name(GEN_A), refused[0], variant_name(GEN_B), refused[1]);
    } else {
        /* Determinism: same instance again, then a fresh instance (what the
         * runtime makes for every evaluation).  A slow node gets only the
         * fresh instance, to keep the check short. */
        const int slow = first.seconds > CK_SLOW_RUN_S;
        fg_buffer **in = make_inputs(&ports, variant, conn);
        ck_run again;
        char diff[256] = "";
        int det = 1;
        if (!slow) {
            phase(r, "process() again (determinism)");
            run_process(r, &c, subj, d, inst, &cp, &ports, in, &again, 1);
            det = again.call.rc == FG_OK && again.hash == first.hash;
            if (!det) differing(&first, &again, &ports, diff, sizeof diff);
            run_free(&again);
        }
        phase(r, "a second instance (determinism)");
        void *inst2 = make_instance(r, &c, subj, d, &cp, &rc, 1);
        if (inst2 || rc == FG_OK) {
            run_process(r, &c, subj, d, inst2, &cp, &ports, in, &again, 1);
            if (det && !(again.call.rc == FG_OK && again.hash == first.hash)) {
                det = 0;
                differing(&first, &again, &ports, diff, sizeof diff);
                size_t used = strlen(diff);
                snprintf(diff + used, sizeof diff - used, " (second instance)");
            }
            run_free(&again);
            destroy_instance(&c, d, inst2);
        }
        free_inputs(in, ports.nin);
        if (det && slow)
            PASS(r, subj, "deterministic: a second instance gives identical outputs (one run takes %.0f ms: no re-run of the same instance)",
                 1e3 * first.seconds);
        else if (det) PASS(r, subj, "deterministic: a second run and a second instance give identical outputs");
        else FAIL(r, subj, "not deterministic: the same inputs and params gave different outputs: %s", diff);

        if (optional && conn != CONN_NO_OPTIONAL) {
            phase(r, "process() with optional inputs unconnected");
            in = make_inputs(&ports, variant, CONN_NO_OPTIONAL);
            ck_run opt;
            run_process(r, &c, subj, d, inst, &cp, &ports, in, &opt, 1);
            free_inputs(in, ports.nin);
            judge_call(r, subj, "process() with optional inputs unconnected", &opt.call);
            if (opt.call.rc == FG_OK && !opt.bad) PASS(r, subj, "runs with its %zu optional input(s) unconnected", optional);
            else if (opt.call.rc != FG_OK && opt.call.reported && conn == CONN_ALL)
                WARN(r, subj, "fails with optional inputs unconnected: %s", opt.call.error);
            else if (opt.call.rc != FG_OK && opt.call.reported) /* it already showed it needs some of them */
                PASS(r, subj, "with optional inputs unconnected: refused with \"%s\"", opt.call.error);
            run_free(&opt);
        }
    }
    if (ports.nin) {
        phase(r, "process() on empty inputs");
        fg_buffer **in = make_inputs(&ports, GEN_EMPTY, variant >= 0 ? conn : CONN_ALL);
        ck_run empty;
        run_process(r, &c, subj, d, inst, &cp, &ports, in, &empty, 1);
        free_inputs(in, ports.nin);
        judge_call(r, subj, "process() on empty inputs", &empty.call);
        if (empty.call.rc == FG_OK && !empty.bad) PASS(r, subj, "empty inputs: runs and gives well-formed outputs");
        else if (empty.call.rc != FG_OK && empty.call.reported) PASS(r, subj, "empty inputs: refused with \"%s\"", empty.call.error);
        run_free(&empty);
    }

    phase(r, "destroy()");
    destroy_instance(&c, d, inst);
    if (c.live_count > port_blocks) {
        FAIL(r, subj, "after destroy(), %zu block(s) from host->alloc were never freed", c.live_count - port_blocks);
        ck_release_live(&c, port_blocks);
    } else {
        PASS(r, subj, "destroy() freed everything taken from host->alloc");
    }
    if (d->destroy) {
        phase(r, "destroy(NULL)");
        destroy_instance(&c, d, NULL);
        PASS(r, subj, "destroy(NULL) is safe");
    }

    if (variant >= 0 && first.call.rc == FG_OK) {
        /* The allocations of a clean create()+process(), counted in the
         * first run (a deterministic node makes the same ones each time). */
        long total = create_allocs + first.allocs;
        double secs = first.seconds;
        if (secs * (double)(total < CK_FAULT_MAX ? total : CK_FAULT_MAX) > 4 * CK_FAULT_BUDGET_S)
            WARN(r, subj, "one run takes %.0f ms: allocation-failure injection limited to %.0f s", 1e3 * secs,
                 CK_FAULT_BUDGET_S);
        if (total) fault_injection(r, &c, subj, d, &cp, &ports, variant, conn, total);
    }
    run_free(&first);
    if (d->ports) check_port_variations(r, t, out_dir, &ports);
out:
    /* The port list and its strdup'ed strings came from host->alloc. */
    ck_cleanup(&c);
    params_free(&cp);
}

/* ====================================================================== */
/* Driver: each node in a child process                                    */

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
    (void)sb; (void)flag; (void)ftw;
    return remove(path);
}

static void print_tail(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return;
    char line[512];
    int n = 0;
    while (fgets(line, sizeof line, f) && n++ < 12) printf("     | %s", line);
    fclose(f);
}

static void check_node_isolated(ck_report *r, const fg_node_type *t, const char *tmp) {
    int pfd[2];
    char out_dir[4096], cap_path[4096];
    snprintf(out_dir, sizeof out_dir, "%s/out", tmp);
    snprintf(cap_path, sizeof cap_path, "%s/printed.txt", tmp);
    fflush(stdout);
    if (pipe(pfd) != 0) { FAIL(r, t->full_id, "pipe: %s", strerror(errno)); return; }
    pid_t pid = fork();
    if (pid < 0) { FAIL(r, t->full_id, "fork: %s", strerror(errno)); close(pfd[0]); close(pfd[1]); return; }
    if (pid == 0) {
        close(pfd[0]);
        ck_report cr = {0, 0, 0, pfd[1]};
        alarm(CK_NODE_TIMEOUT_S);
        fg_mkdirs(out_dir);
        cap_fd = open(cap_path, O_RDWR | O_CREAT | O_TRUNC, 0600);
        check_node_run(&cr, t, out_dir);
        char line[64];
        int n = snprintf(line, sizeof line, "=%d %d %d\n", cr.pass, cr.fail, cr.warn);
        ssize_t w = write(pfd[1], line, (size_t)n);
        (void)w;
        fflush(stdout);
        _exit(0);
    }
    close(pfd[1]);
    /* Read everything the child says, then reap it. */
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 512 > cap) {
            char *nb = realloc(buf, cap = cap ? 2 * cap : 4096);
            if (!nb) break;
            buf = nb;
        }
        ssize_t got = read(pfd[0], buf + len, cap - len - 1);
        if (got <= 0) break;
        len += (size_t)got;
    }
    close(pfd[0]);
    if (buf) buf[len] = 0;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    const char *last_phase = "starting", *counts = NULL;
    for (char *line = buf ? strtok(buf, "\n") : NULL; line; line = strtok(NULL, "\n"))
        if (line[0] == '=') counts = line;
        else last_phase = line;
    int p = 0, f = 0, w = 0;
    if (counts && sscanf(counts, "=%d %d %d", &p, &f, &w) == 3 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        r->pass += p; r->fail += f; r->warn += w;
    } else if (WIFSIGNALED(status)) {
        if (WTERMSIG(status) == SIGALRM)
            FAIL(r, t->full_id, "did not finish within %d s (during: %s)", CK_NODE_TIMEOUT_S, last_phase);
        else
            FAIL(r, t->full_id, "crashed with signal %d (%s) during: %s", WTERMSIG(status), strsignal(WTERMSIG(status)),
                 last_phase);
        print_tail(cap_path);
    } else {
        FAIL(r, t->full_id, "exited with status %d during: %s", WIFEXITED(status) ? WEXITSTATUS(status) : -1, last_phase);
        print_tail(cap_path);
    }
    free(buf);
    nftw(out_dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    remove(cap_path);
}

static void usage(FILE *f) {
    fprintf(f,
            "usage: facegraph check-plugin FILE.so\n"
            "Loads one plugin file and checks it against the plugin ABI: descriptors,\n"
            "param defaults, ports, and each node created and run on generated inputs\n"
            "(with allocation-failure injection).  One line per check: PASS, FAIL or WARN.\n"
            "Exit status: 0 no FAIL, 1 a check failed, 2 bad usage.\n");
}

int fg_check_plugin_main(int argc, char **argv) {
    if (argc == 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc != 2 || argv[1][0] == '-') {
        usage(stderr);
        return 2;
    }
    const char *file = argv[1];
    ck_report r = {0, 0, 0, -1};
    struct stat st;
    if (stat(file, &st) != 0) {
        fprintf(stderr, "facegraph check-plugin: %s: %s\n", file, strerror(errno));
        return 2;
    }
    printf("check-plugin %s\n", file);

    /* 0. Loaded in a child first: a constructor that crashes, hangs or
     *    exits is reported, not fatal. */
    char *probe_why = fg_registry_probe_file(file);
    if (probe_why) {
        FAIL(&r, file, "cannot load: %s", probe_why);
        free(probe_why);
        goto summary;
    }

    /* 1. Our own look at the entry, so every descriptor problem is listed
     *    even when the registry refuses the file at the first one. */
    dlerror();
    void *h = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *e = dlerror();
        FAIL(&r, file, "cannot load: %s", e ? e : "unknown dlopen error");
        goto summary;
    }
    const fg_plugin_entry *e = dlsym(h, FG_PLUGIN_ENTRY_SYMBOL);
    if (!e) {
        FAIL(&r, file, "no %s symbol: not a facegraph plugin of ABI %d (built without FG_PLUGIN, or symbols hidden?)",
             FG_PLUGIN_ENTRY_SYMBOL, FG_ABI_MAJOR);
        dlclose(h);
        goto summary;
    }
    check_entry(&r, e, file);

    /* 2. The framework's verdict: what `facegraph run` would do with it. */
    fg_registry *reg = fg_registry_new();
    const char *reason = NULL;
    if (!reg) { FAIL(&r, file, "out of memory"); dlclose(h); goto summary; }
    if (fg_registry_load_file(reg, file, &reason) != 0) {
        FAIL(&r, file, "the runner refuses it: %s", str_or(reason, "(no reason)"));
    } else {
        PASS(&r, file, "the runner's loader accepts it (%zu node types)", fg_registry_type_count(reg));
        /* 3. Run every node, each in its own process. */
        char tmp[] = "/tmp/fg-check-plugin-XXXXXX";
        if (!mkdtemp(tmp)) {
            FAIL(&r, file, "cannot make a temporary directory: %s", strerror(errno));
        } else {
            for (size_t i = 0; i < fg_registry_type_count(reg); i++) check_node_isolated(&r, fg_registry_type(reg, i), tmp);
            nftw(tmp, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
        }
    }
    fg_registry_free(reg);
    dlclose(h);
summary:
    printf("check-plugin: %d passed, %d failed, %d warnings: %s\n", r.pass, r.fail, r.warn, r.fail ? "FAIL" : "OK");
    return r.fail ? 1 : 0;
}
