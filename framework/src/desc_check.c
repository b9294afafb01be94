#include "fg_desc_check.h"

#include "fg_error.h"
#include "fg_registry.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One walk: where findings go, and whether it must stop. */
typedef struct walk {
    const fg_desc_sink *sink;
    const char *subject;
    int refused; /* a REFUSE was reported */
    int stopped; /* the sink asked to stop: report nothing more */
} walk;

static int say(walk *w, fg_desc_level level, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* Returns 1 when the walk must end (the sink stopped it). */
static int say(walk *w, fg_desc_level level, const char *fmt, ...) {
    if (level == FG_DESC_REFUSE) w->refused = 1;
    if (w->stopped) return 1;
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (w->sink->fn(w->sink->user, level, w->subject, msg)) w->stopped = 1;
    return w->stopped;
}

static int result(const walk *w) { return w->refused || w->stopped ? -1 : 0; }

static const char *str_or(const char *s, const char *alt) { return s ? s : alt; }

static int known_param_type(int t) { return t >= FG_PARAM_BOOL && t <= FG_PARAM_LIST; }

static int known_buffer_type(int t, int input) {
    return (t > FG_TYPE_NONE && t < FG_TYPE_COUNT_) || (input && t == FG_TYPE_ANY);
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
            if (!((*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '.' ||
                  *p == '-'))
                return 0;
    }
    return *p == 0;
}

int fg_desc_check_entry(const fg_plugin_entry *e, const fg_desc_sink *sink) {
    walk w = {sink, NULL, 0, 0};
    if (e->struct_size < sizeof(fg_plugin_entry)) {
        say(&w, FG_DESC_REFUSE, "entry struct_size %u is smaller than fg_plugin_entry (%zu)", e->struct_size,
            sizeof(fg_plugin_entry));
        return -1;
    }
    if (e->abi_major != FG_ABI_MAJOR) {
        say(&w, FG_DESC_REFUSE, "built for ABI %u (this host speaks ABI %d)", e->abi_major, FG_ABI_MAJOR);
        return -1;
    }
    say(&w, FG_DESC_PASS, "exports %s, ABI %u.%u (host %d.%d)", FG_PLUGIN_ENTRY_SYMBOL, e->abi_major, e->abi_minor,
        FG_ABI_MAJOR, FG_ABI_MINOR);
    if (e->abi_minor > FG_ABI_MINOR)
        say(&w, FG_DESC_WARN,
            "built with SDK %u.%u, newer than this host (%d.%d): it must check h->struct_size before "
            "using a host service this host lacks",
            e->abi_major, e->abi_minor, FG_ABI_MAJOR, FG_ABI_MINOR);
    if (!fg_is_type_id(e->id)) {
        say(&w, FG_DESC_REFUSE, "malformed plugin id \"%s\" (expected lowercase dotted)", str_or(e->id, "(null)"));
        return -1;
    }
    say(&w, FG_DESC_PASS, "plugin id \"%s\"", e->id);
    if (!e->version || !*e->version) say(&w, FG_DESC_FAIL, "no version string");
    else if (!version_well_formed(e->version))
        say(&w, FG_DESC_FAIL,
            "malformed plugin version \"%s\" (expected dotted numbers such as \"1.2.0\", optionally with a -suffix)",
            e->version);
    else say(&w, FG_DESC_PASS, "plugin version \"%s\"", e->version);
    if (!e->description || !*e->description) say(&w, FG_DESC_WARN, "no description");
    if (e->node_count == 0 && e->command_count == 0) say(&w, FG_DESC_WARN, "declares no nodes and no commands");
    if (e->node_count && !e->nodes) say(&w, FG_DESC_REFUSE, "node_count is %zu but nodes is NULL", e->node_count);
    if (e->command_count && !e->commands)
        say(&w, FG_DESC_REFUSE, "command_count is %zu but commands is NULL", e->command_count);
    return result(&w);
}

/* A default against its descriptor: NULL, or a message (malloc'ed). */
static char *default_problem(const fg_param_desc *p) {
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
    case FG_PARAM_LIST: {
        int k = 0;
        if (!cJSON_IsArray(v)) why = fg_strfmt("default %s is not a JSON array", p->default_json);
        else if (cJSON_GetArraySize(v) > FG_PARAM_LIST_MAX)
            why = fg_strfmt("default has more than %d elements", FG_PARAM_LIST_MAX);
        else
            for (const cJSON *e = v->child; e && !why; e = e->next, k++)
                if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
                    why = fg_strfmt("default element [%d] is not a number", k);
                else if (ranged && (e->valuedouble < p->min || e->valuedouble > p->max))
                    why =
                        fg_strfmt("default element [%d] = %g lies outside [%g, %g]", k, e->valuedouble, p->min, p->max);
        break;
    }
    default: /* CURVE, LAYOUT: any JSON value */ break;
    }
    cJSON_Delete(v);
    return why;
}

/* One param; returns 1 when it has a problem. */
static int check_param(walk *w, const fg_node_desc *d, size_t i) {
    const fg_param_desc *p = fg_desc_param(d, i);
    if (!fg_is_ident(p->id)) {
        say(w, FG_DESC_REFUSE, "params[%zu]: malformed param id \"%s\" (expected [a-z][a-z0-9_]*)", i,
            str_or(p->id, "(null)"));
        return 1;
    }
    int bad = 0;
    for (size_t j = 0; j < i; j++)
        if (fg_desc_param(d, j)->id && strcmp(fg_desc_param(d, j)->id, p->id) == 0) {
            say(w, FG_DESC_REFUSE, "param %s is declared twice", p->id);
            bad = 1;
        }
    if (!known_param_type(p->type)) {
        say(w, FG_DESC_REFUSE, "param %s: unknown param type %d", p->id, p->type);
        return 1;
    }
    if ((p->type == FG_PARAM_INT || p->type == FG_PARAM_FLOAT) && p->min <= p->max &&
        (!isfinite(p->min) || !isfinite(p->max))) {
        say(w, FG_DESC_FAIL, "param %s: range [%g, %g] is not finite", p->id, p->min, p->max);
        bad = 1;
    }
    if (p->type == FG_PARAM_ENUM) {
        size_t n = 0;
        for (const char *const *l = p->enum_labels; l && *l; l++, n++)
            for (const char *const *m = p->enum_labels; m < l; m++)
                if (strcmp(*m, *l) == 0) {
                    say(w, FG_DESC_FAIL, "param %s: enum label \"%s\" repeats", p->id, *l);
                    bad = 1;
                }
        if (n == 0) {
            say(w, FG_DESC_REFUSE, "param %s: enum without labels", p->id);
            return 1;
        }
    }
    if (!p->default_json && !p->required) {
        say(w, FG_DESC_REFUSE, "param %s: no default and not required", p->id);
        bad = 1;
    } else if (p->default_json) {
        if (p->required)
            say(w, FG_DESC_WARN, "param %s is required but has a default (the default is never used)", p->id);
        char *why = default_problem(p);
        if (why) {
            say(w, FG_DESC_FAIL, "param %s: %s", p->id, why);
            free(why);
            bad = 1;
        }
    }
    if (!p->doc || !*p->doc) say(w, FG_DESC_WARN, "param %s has no doc", p->id);
    return bad;
}

static void check_params(walk *w, const fg_node_desc *d) {
    if (d->param_count && !d->params) {
        say(w, FG_DESC_REFUSE, "param_count is %zu but params is NULL", d->param_count);
        return;
    }
    if (d->param_count && d->params[0].struct_size < sizeof(fg_param_desc)) {
        say(w, FG_DESC_REFUSE, "params: struct_size %u is smaller than fg_param_desc (%zu)", d->params[0].struct_size,
            sizeof(fg_param_desc));
        return;
    }
    int bad = 0;
    for (size_t i = 0; i < d->param_count && !w->stopped; i++) bad |= check_param(w, d, i);
    if (!bad) say(w, FG_DESC_PASS, "%zu params: ids, types, defaults and ranges", d->param_count);
}

/* Returns 1 when the list has a problem. */
static int check_port_list(walk *w, const char *kind, const fg_port_desc *a, size_t n, int input) {
    if (n && !a) {
        say(w, FG_DESC_REFUSE, "%s_count is %zu but the %s array is NULL", kind, n, kind);
        return 1;
    }
    if (n && a[0].struct_size < sizeof(fg_port_desc)) {
        say(w, FG_DESC_REFUSE, "%s ports: struct_size %u is smaller than fg_port_desc (%zu)", kind, a[0].struct_size,
            sizeof(fg_port_desc));
        return 1;
    }
    int bad = 0;
    for (size_t i = 0; i < n && !w->stopped; i++) {
        const fg_port_desc *p = fg_port_at(a, i);
        if (!fg_is_ident(p->id)) {
            say(w, FG_DESC_REFUSE, "%s[%zu]: malformed port id \"%s\" (expected [a-z][a-z0-9_]*)", kind, i,
                str_or(p->id, "(null)"));
            bad = 1;
            continue;
        }
        for (size_t j = 0; j < i; j++)
            if (fg_port_at(a, j)->id && strcmp(fg_port_at(a, j)->id, p->id) == 0) {
                say(w, FG_DESC_REFUSE, "%s port %s is declared twice", kind, p->id);
                bad = 1;
            }
        if (!known_buffer_type(p->type, input)) {
            say(w, FG_DESC_REFUSE, "%s port %s: unknown buffer type %d%s", kind, p->id, p->type,
                p->type == FG_TYPE_ANY ? " (\"any\" is for inputs only)" : "");
            bad = 1;
        }
        if (!input && p->optional)
            say(w, FG_DESC_WARN, "output port %s is marked optional (only inputs can be)", p->id);
        if (!p->doc || !*p->doc) say(w, FG_DESC_WARN, "%s port %s has no doc", kind, p->id);
    }
    return bad;
}

int fg_desc_check_ports(const char *subject, const char *kind, const fg_port_desc *a, size_t n, int input,
                        const fg_desc_sink *sink) {
    walk w = {sink, subject, 0, 0};
    check_port_list(&w, kind, a, n, input);
    return result(&w);
}

/* The descriptor of ABI 1.0 to 1.4 (up to destroy): later fields are read
 * only when struct_size covers them (FG_NODE_HAS). */
#define NODE_DESC_MIN_SIZE offsetof(fg_node_desc, start)

int fg_desc_check_node(const fg_plugin_entry *e, size_t idx, const fg_desc_sink *sink) {
    char subject[300];
    snprintf(subject, sizeof subject, "nodes[%zu]", idx);
    walk w = {sink, subject, 0, 0};
    const fg_node_desc *d = e->nodes[idx];
    if (!d) {
        say(&w, FG_DESC_REFUSE, "descriptor is NULL");
        return -1;
    }
    if (d->struct_size < NODE_DESC_MIN_SIZE) {
        say(&w, FG_DESC_REFUSE, "struct_size %u is smaller than fg_node_desc (%zu): not built against this SDK?",
            d->struct_size, NODE_DESC_MIN_SIZE);
        return -1;
    }
    if (fg_is_type_id(d->id)) snprintf(subject, sizeof subject, "%s/%u", d->id, d->version_major);
    else
        say(&w, FG_DESC_REFUSE, "malformed node type id \"%s\" (expected lowercase dotted, e.g. fg.viseme.spline)",
            str_or(d->id, "(null)"));
    int bad = w.refused;
    if (d->version_major < 1) {
        say(&w, FG_DESC_REFUSE, "version_major is %u (must be >= 1)", d->version_major);
        bad = 1;
    }
    if (!d->process) {
        say(&w, FG_DESC_REFUSE, "process is NULL");
        bad = 1;
    }
    if (!d->name || !*d->name) {
        say(&w, FG_DESC_FAIL, "no name");
        bad = 1;
    }
    if (!d->doc || !*d->doc) {
        say(&w, FG_DESC_FAIL, "no doc");
        bad = 1;
    }
    if (!d->category || !*d->category) say(&w, FG_DESC_WARN, "no category");
    if (d->create && !d->destroy)
        say(&w, FG_DESC_WARN, "create is set but destroy is NULL: whatever create() allocates is never freed");
    if (!bad) say(&w, FG_DESC_PASS, "descriptor: id, version, name, doc, callbacks");
    check_params(&w, d);
    /* With ports() the static lists are optional (inspect shows them). */
    if (!w.stopped && (!d->ports || d->input_count || d->output_count)) {
        int a = check_port_list(&w, "input", d->inputs, d->input_count, 1);
        int b = !w.stopped && check_port_list(&w, "output", d->outputs, d->output_count, 0);
        if (!a && !b)
            say(&w, FG_DESC_PASS, "static ports%s: %zu inputs, %zu outputs, known types, unique ids",
                d->ports ? " (shown by inspect; ports() gives a graph's)" : "", d->input_count, d->output_count);
    }
    for (size_t j = 0; j < idx && d->id; j++) {
        const fg_node_desc *o = e->nodes[j];
        if (o && o->id && o->version_major == d->version_major && strcmp(o->id, d->id) == 0) {
            say(&w, FG_DESC_REFUSE, "node type %s/%u is declared twice in this plugin", d->id, d->version_major);
            break;
        }
    }
    return result(&w);
}

int fg_desc_check_command(const fg_plugin_entry *e, size_t i, const fg_desc_sink *sink) {
    walk w = {sink, NULL, 0, 0};
    const fg_command_desc *c = e->commands[i];
    if (!c || c->struct_size < sizeof(fg_command_desc) || !c->main)
        say(&w, FG_DESC_REFUSE, "commands[%zu]: NULL, too small or without main", i);
    else if (!fg_is_ident(c->name))
        say(&w, FG_DESC_REFUSE, "commands[%zu]: malformed command name \"%s\"", i, str_or(c->name, "(null)"));
    else if (!c->summary || !*c->summary) say(&w, FG_DESC_WARN, "command %s has no summary", c->name);
    else say(&w, FG_DESC_PASS, "command \"%s\"", c->name);
    return result(&w);
}
