#define _GNU_SOURCE
#include "ck_run.h"
#include "fg_clock.h"

#include "ck_descriptors.h"
#include "ck_host.h"
#include "ck_inputs.h"
#include "ck_outputs.h"
#include "ck_params.h"

#include "fg_buffer.h"
#include "fg_graph.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CK_FAULT_BUDGET_S 3.0
#define CK_FAULT_MAX 64
/* A node whose run takes longer is re-run less (determinism, params). */
#define CK_SLOW_RUN_S 2.0

typedef struct ck_run {
    ck_call call;
    fg_buffer **outputs; /* nout, owned when rc == FG_OK */
    size_t nout;
    uint64_t hash;    /* of all outputs                                */
    uint64_t *hashes; /* per output                                    */
    int bad;          /* outputs failed a check (reported)             */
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

/* Checks output o of a successful call; returns 1 if it is bad. */
static int check_output(ck_report *r, ck_ctx *c, const ck_ports *ports, ck_run *run, size_t o, ck_hash *all,
                        int quiet) {
    const char *subj = c->subj;
    const fg_port_desc *p = fg_port_at(ports->out, o);
    const fg_buffer *b = run->outputs[o];
    char why[256];
    if (!b) {
        if (!run->bad) FAIL(r, subj, "process() returned FG_OK but did not set output %s%s", p->id, c->with);
        return 1;
    }
    if ((int)b->type != p->type) {
        FAIL(r, subj, "output %s is %s, the port declares %s%s", p->id,
             ck_str_or(fg_type_name((int)b->type), "(unknown)"), ck_str_or(fg_type_name(p->type), "(unknown)"),
             c->with);
        return 1;
    }
    /* Before anything reads the arrays: they must lie where they may. */
    if (ck_output_memory_bad(c, ports, run->outputs, o)) return 1;
    if (fg_buffer_check(b, why, sizeof why) != 0) {
        FAIL(r, subj, "output %s (%s) is malformed: %s%s", p->id, fg_type_name(p->type), why, c->with);
        return 1;
    }
    ck_hash h = ck_hash_buffer(b);
    if (h.nonfinite) {
        FAIL(r, subj, "output %s (%s) holds %zu NaN/infinite numbers%s", p->id, fg_type_name(p->type), h.nonfinite,
             c->with);
        return 1;
    }
    ck_hash_bytes(all, &h.h, sizeof h.h);
    run->hashes[o] = h.h;
    if (!quiet) PASS(r, subj, "output %s: a well-formed %s with finite numbers", p->id, fg_type_name(p->type));
    return 0;
}

/* process() once on inputs (read-only during the call, inaccessible
 * after); on success checks every output.  `quiet` suppresses the
 * per-output PASS lines (repeat runs). */
static void run_process(ck_report *r, ck_ctx *c, const char *subj, const fg_node_desc *d, void *inst,
                        const ck_params *cp, const ck_ports *ports, fg_buffer **inputs, ck_run *run, int quiet) {
    memset(run, 0, sizeof *run);
    run->nout = ports->nout;
    run->outputs = calloc(ports->nout ? ports->nout : 1, sizeof *run->outputs);
    run->hashes = calloc(ports->nout ? ports->nout : 1, sizeof *run->hashes);
    if (!run->outputs || !run->hashes) {
        run->call.rc = FG_ENOMEM;
        return;
    }
    c->allocs = 0;
    double t0 = fg_clock_mono();
    ck_inputs_seal(inputs, ports->nin);
    ck_call_begin(c, "process()");
    run->call.rc = d->process(inst, &cp->p, (const fg_buffer *const *)inputs, run->outputs, &c->fw.host);
    run->seconds = fg_clock_mono() - t0;
    run->allocs = c->allocs;
    int ok = run->call.rc == FG_OK;
    /* Keep only distinct outputs the host made in this call; the rest it frees. */
    if (ck_outputs_distinct(c, ports, run->outputs) && ok) run->bad = 1;
    for (size_t o = 0; o < ports->nout; o++)
        if (run->outputs[o] && !fg_host_made(&c->fw, run->outputs[o])) {
            if (ok)
                FAIL(r, subj, "output %s is not a buffer made by host->buffer_new in this call",
                     fg_port_at(ports->out, o)->id);
            run->outputs[o] = NULL;
            run->bad = 1;
        }
    ck_call_end(c, &run->call, run->outputs, ok ? ports->nout : 0);
    ck_inputs_retire(inputs, ports->nin);
    if (!ok) {
        memset(run->outputs, 0, ports->nout * sizeof *run->outputs); /* the host freed them */
        return;
    }
    ck_hash all = {0xcbf29ce484222325ull, 0};
    for (size_t o = 0; o < ports->nout; o++)
        if (check_output(r, c, ports, run, o, &all, quiet)) {
            run->bad = 1;
            /* Its arrays may not be what its counts say: never read them. */
            fg_buffer_free(run->outputs[o]);
            run->outputs[o] = NULL;
        }
    run->hash = all.h;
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
    ck_call_begin(c, "create()");
    k.rc = d->create(&cp->p, &inst, &c->fw.host);
    ck_call_end(c, &k, NULL, 0);
    if (judge) ck_judge_call(r, subj, "create()", &k);
    if (judge && k.rc != FG_OK) FAIL(r, subj, "create() with the default params failed (%d): %s", k.rc, k.error);
    *rc = k.rc;
    return k.rc == FG_OK ? inst : NULL;
}

static void destroy_instance(ck_ctx *c, const fg_node_desc *d, void *inst) {
    ck_call k = {0};
    if (!d->destroy) return;
    ck_call_begin(c, "destroy()");
    d->destroy(inst, &c->fw.host);
    ck_call_end(c, &k, NULL, 0);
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
    ck_call_begin(c, "ports()");
    k.rc = d->ports(&cp->p, list, &c->fw.host);
    ck_call_end(c, &k, NULL, 0);
    ck_judge_call(r, subj, "ports()", &k);
    if (k.rc != FG_OK) {
        FAIL(r, subj, "ports() failed for the default params (%d): %s", k.rc, k.error);
        return -1;
    }
    int a = ck_check_port_list(r, subj, "input", list->inputs, list->input_count, 1);
    int b = ck_check_port_list(r, subj, "output", list->outputs, list->output_count, 0);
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
    double t0 = fg_clock_mono();
    for (long k = 1; k <= n && fg_clock_mono() - t0 < CK_FAULT_BUDGET_S; k++, tried++) {
        ck_phase(r, "fault injection: allocation %ld of %ld fails", k, total);
        size_t live0 = c->live_count;
        c->allocs = 0;
        c->fail_at = k;
        c->injected = 0;
        int rc;
        void *inst = make_instance(r, c, subj, d, cp, &rc, 0);
        long used = c->allocs;
        if (rc == FG_OK) {
            fg_buffer **in = ck_make_inputs(ports, variant, conn);
            ck_run run;
            c->fail_at = k > used ? k - used : 0; /* process() counts from 0 again */
            run_process(r, c, subj, d, inst, cp, ports, in, &run, 1);
            rc = run.call.rc;
            if (rc != FG_OK && !run.call.reported) unreported++;
            if (rc == FG_OK && c->injected && run.bad) failed = 1; /* reported by run_process */
            run_free(&run);
            ck_free_inputs(in, ports->nin);
            destroy_instance(c, d, inst);
        }
        c->fail_at = 0;
        if (c->live_count > live0) {
            if (!leaky++) first_leak = k;
            ck_release_live(c, live0);
        }
    }
    if (leaky) {
        FAIL(r, subj,
             "leaks host->alloc blocks after a failed allocation (%ld of %ld cases, first when allocation %ld failed)",
             leaky, tried, first_leak);
        failed = 1;
    }
    if (unreported)
        WARN(r, subj, "%ld failed allocation(s) ended in an error code without a host->error message", unreported);
    if (!failed)
        PASS(r, subj, "allocation failure injected at each of %ld/%ld allocations: no crash, no leak", tried, total);
}

/* ---- other param values: one param at a time ---- */

#define CK_VARIATIONS_MAX 48
#define CK_VARIATION_BUDGET_S 8.0

static int same_list(const fg_port_desc *a, const fg_port_desc *b, size_t n) {
    for (size_t q = 0; q < n; q++)
        if (fg_port_at(a, q)->type != fg_port_at(b, q)->type || strcmp(fg_port_at(a, q)->id, fg_port_at(b, q)->id) != 0)
            return 0;
    return 1;
}

static int same_ports(const ck_ports *a, const ck_ports *b) {
    return a->nin == b->nin && a->nout == b->nout && same_list(a->in, b->in, a->nin) &&
           same_list(a->out, b->out, a->nout);
}

/* How the node ran with its defaults, for the runs with other values. */
typedef struct ck_default_run {
    const ck_ports *ports;
    int variant, conn; /* the generated inputs it accepted; variant -1: none */
    double seconds;
} ck_default_run;

/* create() and process() with the params of c's run; a suffix for the
 * report in ran.  Returns 1 if process() gave bad outputs. */
static int run_variation(ck_report *r, ck_ctx *c, const fg_node_desc *d, const ck_params *cp, const ck_ports *ports,
                         const ck_default_run *def, char *ran, size_t n) {
    const size_t blocks = c->live_count;
    int rc, bad = 0;
    void *inst = make_instance(r, c, c->subj, d, cp, &rc, 1);
    if (rc != FG_OK) {
        snprintf(ran, n, "; create() failed");
        return 0;
    }
    const int same = same_ports(ports, def->ports);
    ck_run run = {0};
    for (int v = GEN_A; v <= GEN_B; v++) {
        if (same && v != def->variant) continue;
        fg_buffer **in = ck_make_inputs(ports, v, same ? def->conn : CONN_ALL);
        run_process(r, c, c->subj, d, inst, cp, ports, in, &run, 1);
        ck_free_inputs(in, ports->nin);
        ck_judge_call(r, c->subj, "process()", &run.call);
        if (run.call.rc == FG_OK) break;
        run_free(&run);
    }
    if (run.call.rc == FG_OK && !run.bad) snprintf(ran, n, "; process() on generated inputs set every output");
    else if (run.call.rc != FG_OK) snprintf(ran, n, "; process() refused the generated inputs");
    else snprintf(ran, n, "; process() gave bad outputs (above)");
    bad = run.call.rc == FG_OK && run.bad;
    run_free(&run);
    destroy_instance(c, d, inst);
    if (c->live_count > blocks)
        FAIL(r, c->subj, "after destroy(), %zu block(s) from host->alloc were never freed%s", c->live_count - blocks,
             c->with);
    return bad;
}

/* Each other value of each param (range ends and middle, every enum label,
 * the other bool), one param at a time: validate() may refuse the value
 * (that is its right); ports(), if any, must succeed or say why and give
 * well-formed lists; then the node is created and run on generated inputs,
 * so that a NaN, a crash or a bad output only some value causes is found. */
static void check_param_variations(ck_report *r, const fg_node_type *t, const char *out_dir,
                                   const ck_default_run *def) {
    const fg_node_desc *d = t->desc;
    const char *subj = t->full_id;
    const int can_run = def->variant >= 0 && def->seconds <= CK_SLOW_RUN_S;
    size_t tried = 0, ran = 0, refused = 0, skipped = 0, bad = 0;
    char shown[300] = "";
    const double t0 = fg_clock_mono();
    for (size_t i = 0; i < d->param_count && tried < CK_VARIATIONS_MAX; i++) {
        const fg_param_desc *pd = fg_desc_param(d, i);
        char vals[CK_VARIATIONS_MAX][CK_PARAM_VALUE_MAX];
        size_t nv = ck_param_variations(pd, vals, CK_VARIATIONS_MAX - tried);
        for (size_t k = 0; k < nv; k++, tried++) {
            char what[300], with[320], why[512];
            snprintf(what, sizeof what, "%s=%s", pd->id, vals[k]);
            snprintf(with, sizeof with, " (with %s)", what);
            ck_phase(r, "%s for %s", d->ports ? "ports()" : "validate()", what);
            ck_params cp;
            if (ck_params_with(d, t->plugin->dir, out_dir, i, vals[k], &cp, why, sizeof why) != 0) {
                FAIL(r, subj, "%s", why);
                ck_params_free(&cp);
                continue;
            }
            ck_ctx c;
            ck_init(&c, r, t, out_dir);
            c.with = with;
            ck_call k1 = {0};
            if (d->validate) {
                ck_call_begin(&c, "validate()");
                k1.rc = d->validate(&cp.p, &c.fw.host);
                ck_call_end(&c, &k1, NULL, 0);
                ck_judge_call(r, subj, "validate()", &k1);
            }
            ck_ports ports = *def->ports;
            int listed = 1;
            if (k1.rc != FG_OK) {
                refused++;
                listed = 0;
            } else if (d->ports) {
                ck_call k2 = {0};
                fg_port_list list = {0};
                ck_call_begin(&c, "ports()");
                k2.rc = d->ports(&cp.p, &list, &c.fw.host);
                ck_call_end(&c, &k2, NULL, 0);
                char sub[400];
                snprintf(sub, sizeof sub, "ports() for %s", what);
                ck_judge_call(r, subj, sub, &k2);
                listed = 0;
                if (k2.rc != FG_OK) {
                    if (k2.reported) PASS(r, subj, "ports() for %s: refused with \"%s\"", what, k2.error);
                } else if (ck_check_port_list(r, subj, "input", list.inputs, list.input_count, 1) &&
                           ck_check_port_list(r, subj, "output", list.outputs, list.output_count, 0)) {
                    ports = (ck_ports){list.input_count, list.output_count, list.inputs, list.outputs};
                    listed = 1;
                }
            }
            char note[200] = "";
            if (listed) {
                const int same = same_ports(&ports, def->ports);
                /* A new port list is always run: an input index computed
                 * from a param must be exercised. */
                if ((can_run || (!same && def->seconds <= CK_SLOW_RUN_S)) &&
                    fg_clock_mono() - t0 < CK_VARIATION_BUDGET_S) {
                    ck_phase(r, "create() and process() for %s", what);
                    bad += run_variation(r, &c, d, &cp, &ports, def, note, sizeof note);
                    ran++;
                    if (ran <= 4) {
                        size_t used = strlen(shown);
                        snprintf(shown + used, sizeof shown - used, "%s%.60s", used ? ", " : "", what);
                    }
                } else {
                    skipped++;
                }
                if (d->ports)
                    PASS(r, subj, "ports() for %s: %zu inputs, %zu outputs%s%s", what, ports.nin, ports.nout,
                         same ? " (as for the defaults)" : "", note);
            }
            ck_cleanup(&c);
            ck_params_free(&cp);
        }
    }
    if (!tried) return;
    if (skipped && def->variant >= 0 && def->seconds > CK_SLOW_RUN_S)
        WARN(r, subj, "one run takes %.0f ms: %zu other param value(s) only validated, not run", 1e3 * def->seconds,
             skipped);
    else if (skipped && def->variant >= 0)
        WARN(r, subj, "other param values limited to %.0f s: %zu of %zu run", CK_VARIATION_BUDGET_S, ran, tried);
    if (ran && !bad)
        PASS(r, subj, "ran with %zu other param value(s) (%s%s)%s: every output well-formed and finite", ran, shown,
             ran > 4 ? ", ..." : "", refused ? ", others refused by validate()" : "");
}

/* One node's run with its default params: what the steps below share. */
typedef struct ck_node_run {
    ck_report *r;
    ck_ctx *c;
    const fg_node_desc *d;
    const char *subj;
    const ck_params *cp;
    const ck_ports *ports;
    void *inst;
    size_t optional;   /* optional inputs */
    ck_run first;      /* the first run that process() accepted */
    int variant, conn; /* its generated inputs; variant -1: none accepted */
} ck_node_run;

/* The two consistent input sets with every input connected; if both are
 * refused, the optional inputs one at a time, then none of them.  Leaves
 * the accepted run in n->first, or reports why none was. */
static void first_accepted_run(ck_node_run *n) {
    ck_report *r = n->r;
    const ck_ports *ports = n->ports;
    char refused[2][512] = {"", ""};
    int *choices = malloc((ports->nin + 2) * sizeof *choices);
    size_t nchoices = 0;
    if (choices) {
        choices[nchoices++] = CONN_ALL;
        for (size_t i = 0; n->optional && i < ports->nin; i++)
            if (fg_port_at(ports->in, i)->optional) choices[nchoices++] = (int)i;
        if (n->optional) choices[nchoices++] = CONN_NO_OPTIONAL;
    }
    for (size_t ci = 0; ci < nchoices && n->variant < 0; ci++) {
        char cn[160];
        ck_conn_name(ports, choices[ci], cn, sizeof cn);
        for (int v = GEN_A; v <= GEN_B && n->variant < 0; v++) {
            ck_phase(r, "process() on generated inputs (%s%s)", ck_variant_name(v), cn);
            fg_buffer **in = ck_make_inputs(ports, v, choices[ci]);
            run_process(r, n->c, n->subj, n->d, n->inst, n->cp, ports, in, &n->first, 0);
            ck_free_inputs(in, ports->nin);
            ck_judge_call(r, n->subj, "process()", &n->first.call);
            if (n->first.call.rc == FG_OK) {
                n->variant = v;
                n->conn = choices[ci];
                if (!n->first.bad)
                    PASS(r, n->subj, "process() on generated inputs (%s%s) set every output (%.1f ms)",
                         ck_variant_name(v), cn, 1e3 * n->first.seconds);
            } else {
                if (ci == 0) snprintf(refused[v], sizeof refused[v], "%s", n->first.call.error);
                run_free(&n->first);
            }
        }
    }
    free(choices);
    if (n->variant >= 0) return;
    if (ports->nin == 0) FAIL(r, n->subj, "process() failed with the default params and no inputs: %s", refused[0]);
    else if (strcmp(refused[0], refused[1]) == 0)
        WARN(r, n->subj, "process() refused every generated input set (%s): not run further", refused[0]);
    else
        WARN(r, n->subj, "process() refused every generated input set (%s: %s; %s: %s): not run further",
             ck_variant_name(GEN_A), refused[0], ck_variant_name(GEN_B), refused[1]);
}

/* Same instance again, then a fresh instance (what the runtime makes for
 * every evaluation).  A slow node gets only the fresh instance, to keep
 * the check short. */
static void check_determinism(ck_node_run *n) {
    ck_report *r = n->r;
    const int slow = n->first.seconds > CK_SLOW_RUN_S;
    fg_buffer **in = ck_make_inputs(n->ports, n->variant, n->conn);
    ck_run again;
    char diff[256] = "";
    int det = 1, rc;
    if (!slow) {
        ck_phase(r, "process() again (determinism)");
        run_process(r, n->c, n->subj, n->d, n->inst, n->cp, n->ports, in, &again, 1);
        det = again.call.rc == FG_OK && again.hash == n->first.hash;
        if (!det) differing(&n->first, &again, n->ports, diff, sizeof diff);
        run_free(&again);
    }
    ck_phase(r, "a second instance (determinism)");
    void *inst2 = make_instance(r, n->c, n->subj, n->d, n->cp, &rc, 1);
    if (inst2 || rc == FG_OK) {
        run_process(r, n->c, n->subj, n->d, inst2, n->cp, n->ports, in, &again, 1);
        if (det && !(again.call.rc == FG_OK && again.hash == n->first.hash)) {
            det = 0;
            differing(&n->first, &again, n->ports, diff, sizeof diff);
            size_t used = strlen(diff);
            snprintf(diff + used, sizeof diff - used, " (second instance)");
        }
        run_free(&again);
        destroy_instance(n->c, n->d, inst2);
    }
    ck_free_inputs(in, n->ports->nin);
    if (det && slow)
        PASS(r, n->subj,
             "deterministic: a second instance gives identical outputs (one run takes %.0f ms: no re-run "
             "of the same instance)",
             1e3 * n->first.seconds);
    else if (det) PASS(r, n->subj, "deterministic: a second run and a second instance give identical outputs");
    else FAIL(r, n->subj, "not deterministic: the same inputs and params gave different outputs: %s", diff);
}

static void check_optional_unconnected(ck_node_run *n) {
    ck_report *r = n->r;
    ck_phase(r, "process() with optional inputs unconnected");
    fg_buffer **in = ck_make_inputs(n->ports, n->variant, CONN_NO_OPTIONAL);
    ck_run opt;
    run_process(r, n->c, n->subj, n->d, n->inst, n->cp, n->ports, in, &opt, 1);
    ck_free_inputs(in, n->ports->nin);
    ck_judge_call(r, n->subj, "process() with optional inputs unconnected", &opt.call);
    if (opt.call.rc == FG_OK && !opt.bad)
        PASS(r, n->subj, "runs with its %zu optional input(s) unconnected", n->optional);
    else if (opt.call.rc != FG_OK && opt.call.reported && n->conn == CONN_ALL)
        WARN(r, n->subj, "fails with optional inputs unconnected: %s", opt.call.error);
    else if (opt.call.rc != FG_OK && opt.call.reported) /* it already showed it needs some of them */
        PASS(r, n->subj, "with optional inputs unconnected: refused with \"%s\"", opt.call.error);
    run_free(&opt);
}

static void check_empty_inputs(ck_node_run *n) {
    ck_report *r = n->r;
    ck_phase(r, "process() on empty inputs");
    fg_buffer **in = ck_make_inputs(n->ports, GEN_EMPTY, n->variant >= 0 ? n->conn : CONN_ALL);
    ck_run empty;
    run_process(r, n->c, n->subj, n->d, n->inst, n->cp, n->ports, in, &empty, 1);
    ck_free_inputs(in, n->ports->nin);
    ck_judge_call(r, n->subj, "process() on empty inputs", &empty.call);
    if (empty.call.rc == FG_OK && !empty.bad) PASS(r, n->subj, "empty inputs: runs and gives well-formed outputs");
    else if (empty.call.rc != FG_OK && empty.call.reported)
        PASS(r, n->subj, "empty inputs: refused with \"%s\"", empty.call.error);
    run_free(&empty);
}

/* destroy() frees everything but the port list (port_blocks blocks). */
static void check_destroy(ck_node_run *n, size_t port_blocks) {
    ck_report *r = n->r;
    ck_ctx *c = n->c;
    ck_phase(r, "destroy()");
    destroy_instance(c, n->d, n->inst);
    n->inst = NULL;
    if (c->live_count > port_blocks) {
        FAIL(r, n->subj, "after destroy(), %zu block(s) from host->alloc were never freed",
             c->live_count - port_blocks);
        ck_release_live(c, port_blocks);
    } else {
        PASS(r, n->subj, "destroy() freed everything taken from host->alloc");
    }
    if (n->d->destroy) {
        ck_phase(r, "destroy(NULL)");
        destroy_instance(c, n->d, NULL);
        PASS(r, n->subj, "destroy(NULL) is safe");
    }
}

/* start() and what must follow it (a node type's start, ABI 1.5): process()
 * on the instance it made gives the outputs of the usual create() and
 * process(), and destroy() without process() frees everything (the run
 * stopped before collecting it).  After check_destroy: blocks beyond
 * port_blocks are this check's. */
static void check_start(ck_node_run *n, size_t port_blocks) {
    ck_report *r = n->r;
    ck_ctx *c = n->c;
    const fg_node_desc *d = n->d;
    for (int collect = 1; collect >= 0; collect--) {
        ck_phase(r, collect ? "start(), then process()" : "start(), then destroy() without process()");
        void *inst = NULL;
        ck_call k = {0};
        ck_call_begin(c, "start()");
        k.rc = d->start(&n->cp->p, &inst, &c->fw.host);
        ck_call_end(c, &k, NULL, 0);
        ck_judge_call(r, n->subj, "start()", &k);
        if (k.rc != FG_OK) {
            WARN(r, n->subj, "start() with the default params failed (%d): %s (the host then runs the node as usual)",
                 k.rc, k.error);
            return;
        }
        if (collect && n->variant >= 0) {
            fg_buffer **in = ck_make_inputs(n->ports, n->variant, n->conn);
            ck_run run;
            run_process(r, c, n->subj, d, inst, n->cp, n->ports, in, &run, 1);
            ck_free_inputs(in, n->ports->nin);
            if (run.call.rc == FG_OK && run.hash == n->first.hash)
                PASS(r, n->subj, "start() then process() gives the outputs of create() and process()");
            else FAIL(r, n->subj, "start() then process() %s", run.call.rc == FG_OK ? "gives other outputs" : "failed");
            run_free(&run);
        }
        destroy_instance(c, d, inst);
        if (c->live_count > port_blocks) {
            FAIL(r, n->subj, "after start()%s and destroy(), %zu block(s) from host->alloc were never freed",
                 collect ? ", process()" : " without process()", c->live_count - port_blocks);
            ck_release_live(c, port_blocks);
        } else if (!collect) {
            PASS(r, n->subj, "destroy() after start() without process() frees everything");
        }
    }
}

static void check_validate_defaults(ck_report *r, ck_ctx *c, const fg_node_desc *d, const ck_params *cp) {
    ck_phase(r, "validate() with the default params");
    ck_call k = {0};
    ck_call_begin(c, "validate()");
    k.rc = d->validate(&cp->p, &c->fw.host);
    ck_call_end(c, &k, NULL, 0);
    ck_judge_call(r, c->subj, "validate()", &k);
    if (k.rc != FG_OK) FAIL(r, c->subj, "validate() rejects the default params (%d): %s", k.rc, k.error);
    else PASS(r, c->subj, "validate() accepts the default params");
}

void ck_check_node(ck_report *r, const fg_node_type *t, const char *out_dir) {
    const fg_node_desc *d = t->desc;
    const char *subj = t->full_id;
    ck_params cp;
    char why[512];
    ck_phase(r, "building the default params");
    if (ck_params_from_defaults(d, t->plugin->dir, out_dir, &cp, why, sizeof why) != 0) {
        WARN(r, subj, "%s", why);
        ck_params_free(&cp);
        return;
    }
    ck_ctx c;
    ck_init(&c, r, t, out_dir);
    if (d->validate) check_validate_defaults(r, &c, d, &cp);
    ck_ports ports;
    fg_port_list list;
    ck_phase(r, "ports() with the default params");
    if (get_ports(r, &c, subj, d, &cp, &ports, &list) != 0) goto out;
    const size_t port_blocks = c.live_count; /* the port list: not a leak */

    ck_phase(r, "create() with the default params");
    int rc;
    c.allocs = 0;
    ck_node_run n = {
        .r = r, .c = &c, .d = d, .subj = subj, .cp = &cp, .ports = &ports, .variant = -1, .conn = CONN_ALL};
    n.inst = make_instance(r, &c, subj, d, &cp, &rc, 1);
    const long create_allocs = c.allocs; /* with first.allocs: what fault injection walks */
    if (rc != FG_OK) goto out;
    if (d->create) PASS(r, subj, "create() with the default params%s", cp.generated);
    for (size_t i = 0; i < ports.nin; i++) n.optional += fg_port_at(ports.in, i)->optional != 0;

    first_accepted_run(&n);
    if (n.variant >= 0) {
        check_determinism(&n);
        if (n.optional && n.conn != CONN_NO_OPTIONAL) check_optional_unconnected(&n);
    }
    if (ports.nin) check_empty_inputs(&n);
    check_destroy(&n, port_blocks);
    if (FG_NODE_HAS(d, start) && ports.nin == 0) check_start(&n, port_blocks);

    if (n.variant >= 0 && n.first.call.rc == FG_OK) {
        /* The allocations of a clean create()+process(), counted in the
         * first run (a deterministic node makes the same ones each time). */
        long total = create_allocs + n.first.allocs;
        double secs = n.first.seconds;
        if (secs * (double)(total < CK_FAULT_MAX ? total : CK_FAULT_MAX) > 4 * CK_FAULT_BUDGET_S)
            WARN(r, subj, "one run takes %.0f ms: allocation-failure injection limited to %.0f s", 1e3 * secs,
                 CK_FAULT_BUDGET_S);
        if (total) fault_injection(r, &c, subj, d, &cp, &ports, n.variant, n.conn, total);
    }
    run_free(&n.first);
    ck_default_run dr = {&ports, n.variant, n.conn, n.first.seconds};
    check_param_variations(r, t, out_dir, &dr);
out:
    /* The port list and its strdup'ed strings came from host->alloc. */
    ck_cleanup(&c);
    ck_params_free(&cp);
}
