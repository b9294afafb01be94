/* fe_eval — the editor's evaluation worker: one thread, one runtime. */
#define _POSIX_C_SOURCE 200809L
#include "fe_eval.h"
#include "fg_clock.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fg_buffer.h"
#include "fg_buffer_io.h"
#include "fg_graph.h"
#include "fg_node_cache.h"
#include "fg_runtime.h"

#define PLAYBACK_TYPE "fg.playback"

/* A copied buffer that consecutive results share while the node that
 * made it is reused from memory (the head's mesh, the audio): copied once,
 * not after every edit. */
typedef struct shared_buf {
    atomic_int refs;
    fg_buffer *copy;
} shared_buf;

static shared_buf *shared_new(fg_buffer *copy) {
    shared_buf *s = copy ? malloc(sizeof *s) : NULL;
    if (!s) {
        fg_buffer_free(copy);
        return NULL;
    }
    atomic_init(&s->refs, 1);
    s->copy = copy;
    return s;
}

static shared_buf *shared_ref(shared_buf *s) {
    if (s) atomic_fetch_add(&s->refs, 1);
    return s;
}

static void shared_unref(shared_buf *s) {
    if (s && atomic_fetch_sub(&s->refs, 1) == 1) {
        fg_buffer_free(s->copy);
        free(s);
    }
}

/* The preview's buffers, each copied from one runtime output. */
enum { SLOT_MESH, SLOT_MOTION, SLOT_AUDIO, SLOT_POSE, SLOT_PHONEMES, SLOT_WEIGHTS, SLOTS };

/* What the last result copied: the runtime's buffer and the copy. */
typedef struct slot_memo {
    const fg_buffer *src;
    shared_buf *held;
} slot_memo;

/* The public result and the copies it holds. */
typedef struct result_priv {
    fe_eval_result pub;
    shared_buf *held[SLOTS];
} result_priv;

/* A submission waiting for the worker. */
typedef struct job {
    char *text;
    char *base_dir;
    uint64_t revision;
    double playhead;
    double submitted_ms;
} job;

struct fe_eval {
    const fg_registry *reg;
    fg_runtime *rt;
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t work;     /* a job, an outputs request or quit */
    pthread_cond_t finished; /* a result or the outputs are ready */
    int has_job;
    job pending;
    int busy; /* the worker evaluates (interactive)   */
    int quit;
    /* The last document submitted, for fe_eval_run_outputs. */
    char *last_text, *last_base;
    /* fe_eval_run_outputs: request and answer. */
    const char *outputs_dir;
    int outputs_requested, outputs_done, outputs_rc;
    int exporting; /* fe_eval_run_outputs' evaluation runs */
    fg_diags outputs_diags;
    /* The newest finished result not yet polled (one reference). */
    fe_eval_result *newest;
    fe_eval_stats stats;
    slot_memo memo[SLOTS]; /* worker only */
    /* The playhead's first look: the same graph at FAST_FPS in a runtime
     * of its own (memory only), evaluated before the whole clip once it
     * has been evaluated there (warm). */
    fg_runtime *fast;
    slot_memo fast_memo[SLOTS];
    int fast_warm;
};

/* The first look's rate: a quarter of the usual 100 fps (the deformer's
 * time grows with the frames), one of the rates a graph may run at. */
#define FAST_FPS 25

static void job_clear(job *j) {
    free(j->text);
    free(j->base_dir);
    memset(j, 0, sizeof *j);
}

/* ---- results -------------------------------------------------------- */

/* The region tracks (the buffers belong to the shared copies). */
static void regions_clear(fe_preview_data *p) {
    free(p->motion_node);
    for (size_t i = 0; i < p->region_count; i++) {
        free(p->regions[i].region);
        free(p->regions[i].node);
        free(p->regions[i].values);
    }
    free(p->regions);
}

static void result_free(fe_eval_result *r) {
    for (size_t i = 0; i < r->node_count; i++) {
        free(r->nodes[i].id);
        free(r->nodes[i].type);
        free(r->nodes[i].error);
        free(r->nodes[i].error_path);
    }
    free(r->nodes);
    fg_diags_free(&r->diags);
    regions_clear(&r->preview);
    result_priv *rp = (result_priv *)r;
    for (int i = 0; i < SLOTS; i++) shared_unref(rp->held[i]);
    free(r);
}

void fe_eval_result_retain(fe_eval_result *r) {
    if (r) atomic_fetch_add((atomic_int *)&r->refs_, 1);
}

void fe_eval_result_release(fe_eval_result *r) {
    if (r && atomic_fetch_sub((atomic_int *)&r->refs_, 1) == 1) result_free(r);
}

const fe_node_result *fe_eval_result_node(const fe_eval_result *r, const char *id) {
    for (size_t i = 0; r && i < r->node_count; i++)
        if (strcmp(r->nodes[i].id, id) == 0) return &r->nodes[i];
    return NULL;
}

/* ---- the graph the editor evaluates ---------------------------------- */

/* 1 if the node exists for what it writes or shows: an OUTPUT param, or
 * a playback window. */
static int writes_files(const fg_node_type *t) {
    for (size_t i = 0; i < t->desc->param_count; i++)
        if (fg_desc_param(t->desc, i)->type == FG_PARAM_OUTPUT) return 1;
    return 0;
}

static int is_playback(const fg_node_type *t) { return strcmp(t->desc->id, PLAYBACK_TYPE) == 0; }

/* Remove the nodes interactive evaluation leaves out (writers too unless
 * keep_writers); their ids go to skipped[] (malloc'ed strings). */
static void drop_nodes(fg_graph *g, const fg_registry *reg, int keep_writers, char ***skipped, size_t *skipped_count) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(g), "nodes");
    size_t n = (size_t)cJSON_GetArraySize(nodes);
    char **ids = calloc(n ? n : 1, sizeof *ids);
    size_t count = 0;
    const cJSON *node;
    cJSON_ArrayForEach(node, nodes) {
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(node, "type");
        if (!ids || !cJSON_IsString(type) || !node->string) continue;
        const fg_node_type *t = fg_registry_find(reg, type->valuestring, NULL);
        if (t && (is_playback(t) || (!keep_writers && writes_files(t)))) ids[count++] = fg_strdup(node->string);
    }
    for (size_t i = 0; i < count; i++)
        if (ids[i]) fg_graph_remove_node(g, ids[i]);
    *skipped = ids;
    *skipped_count = count;
}

/* The node id a diagnostic's JSON path names ("nodes.ID..."), copied into
 * id (empty if none). */
static void path_node(const char *path, char *id, size_t size) {
    id[0] = 0;
    if (!path || strncmp(path, "nodes.", 6) != 0) return;
    const char *s = path + 6, *e = strchr(s, '.');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    if (n >= size) n = size - 1;
    memcpy(id, s, n);
    id[n] = 0;
}

/* The node id a runtime diagnostic names ("node 'ID' (...): ..." or
 * "cancelled before node 'ID' ..."). */
static void message_node(const char *msg, char *id, size_t size) {
    id[0] = 0;
    const char *s = msg ? strstr(msg, "node '") : NULL;
    if (!s) return;
    s += 6;
    const char *e = strchr(s, '\'');
    size_t n = e ? (size_t)(e - s) : 0;
    if (n >= size) n = size - 1;
    memcpy(id, s, n);
    id[n] = 0;
}

/* Per-node entries, in document order, from the graph text (so a plan
 * that fails still lists every node). */
static void list_nodes(fe_eval_result *r, const fg_graph *g) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(fg_graph_json(g), "nodes");
    size_t n = (size_t)cJSON_GetArraySize(nodes);
    r->nodes = calloc(n ? n : 1, sizeof *r->nodes);
    if (!r->nodes) return;
    const cJSON *node;
    cJSON_ArrayForEach(node, nodes) {
        if (!node->string) continue;
        const cJSON *type = cJSON_GetObjectItemCaseSensitive(node, "type");
        fe_node_result *nr = &r->nodes[r->node_count++];
        nr->id = fg_strdup(node->string);
        nr->type = fg_strdup(cJSON_IsString(type) ? type->valuestring : "");
    }
}

/* Give each diagnostic that names a node to that node (the first wins). */
static void attach_diags(fe_eval_result *r) {
    char id[256];
    for (size_t i = 0; i < r->diags.count; i++) {
        const fg_diag *dg = &r->diags.items[i];
        path_node(dg->path, id, sizeof id);
        if (!id[0]) message_node(dg->msg, id, sizeof id);
        fe_node_result *nr = (fe_node_result *)fe_eval_result_node(r, id);
        if (!nr || nr->error) continue;
        nr->error = fg_diag_format(dg);
        nr->error_path = fg_strdup(dg->path ? dg->path : "");
        if (nr->error_path && !nr->error_path[0]) {
            free(nr->error_path);
            nr->error_path = fg_strfmt("nodes.%s", id);
        }
        if (nr->state == FE_NODE_PENDING && !strstr(dg->msg, "cancelled")) nr->state = FE_NODE_FAILED;
    }
}

static void take_report(fe_eval_result *r, const fg_run_report *rep) {
    for (size_t i = 0; i < rep->count; i++) {
        fe_node_result *nr = (fe_node_result *)fe_eval_result_node(r, rep->nodes[i].id);
        if (!nr) continue;
        const fg_node_report *nrep = &rep->nodes[i];
        nr->ms = nrep->ms;
        nr->state = nrep->status == FG_NODE_RAN      ? FE_NODE_RAN
                    : nrep->status == FG_NODE_FAILED ? FE_NODE_FAILED
                    : nrep->status == FG_NODE_CACHED
                        ? (nrep->cached_from == FG_CACHED_DISK ? FE_NODE_CACHED_DISK : FE_NODE_CACHED_MEMORY)
                        : FE_NODE_PENDING;
    }
}

/* ---- the preview's data ---------------------------------------------- */

/* A motion copied field by field: one memcpy per array instead of the
 * serialised round trip (a deformer's motion is tens of megabytes). */
static fg_buffer *copy_motion(const fg_motion *m) {
    fg_motion *c = (fg_motion *)fg_buffer_new(FG_TYPE_MOTION);
    if (!c) return NULL;
    fg_buffer header = c->header;
    *c = *m;
    c->header = header;
    size_t nshapes = m->shape_count * m->dim, nweights = m->frames * m->shape_count;
    c->shapes = m->shapes ? fg_buffer_alloc(&c->header, nshapes * sizeof *c->shapes) : NULL;
    c->weights = m->weights ? fg_buffer_alloc(&c->header, nweights * sizeof *c->weights) : NULL;
    c->shape_region = m->shape_region ? fg_buffer_alloc(&c->header, m->shape_count * sizeof *c->shape_region) : NULL;
    c->shape_names = NULL;
    if ((m->shapes && nshapes && !c->shapes) || (m->weights && nweights && !c->weights) ||
        (m->shape_region && m->shape_count && !c->shape_region)) {
        fg_buffer_free(&c->header);
        return NULL;
    }
    if (c->shapes && nshapes) memcpy(c->shapes, m->shapes, nshapes * sizeof *c->shapes);
    if (c->weights && nweights) memcpy(c->weights, m->weights, nweights * sizeof *c->weights);
    if (c->shape_region && m->shape_count)
        memcpy(c->shape_region, m->shape_region, m->shape_count * sizeof *c->shape_region);
    return &c->header;
}

static fg_buffer *copy_buffer(const fg_buffer *b) {
    if (!b) return NULL;
    if (b->type == FG_TYPE_MOTION) return copy_motion((const fg_motion *)b);
    fg_bytes bytes = {0};
    fg_buffer *copy = NULL;
    if (fg_buffer_serialize(b, &bytes) == 0 && !bytes.failed) {
        size_t used = 0;
        char why[128];
        copy = fg_buffer_deserialize(bytes.data, bytes.len, &used, why, sizeof why);
    }
    fg_bytes_free(&bytes);
    return copy;
}

static int type_is(const fg_plan_node *pn, const char *id) { return strcmp(pn->type->desc->id, id) == 0; }

static int input_index(const fg_plan_node *pn, const char *port) {
    for (size_t i = 0; i < pn->input_count; i++)
        if (strcmp(pn->inputs[i].id, port) == 0) return (int)i;
    return -1;
}

static const fg_plan_node *input_node(const fg_plan *p, const fg_plan_node *pn, const char *port) {
    int i = input_index(pn, port);
    return i >= 0 && pn->src_node[i] >= 0 ? &p->nodes[pn->src_node[i]] : NULL;
}

/* The deformer whose motion the graph shows or exports (the one feeding a
 * video, playback or glTF node), else the last one in evaluation order. */
static const fg_plan_node *shown_deformer(const fg_plan *full) {
    const fg_plan_node *last = NULL;
    for (size_t k = 0; k < full->node_count; k++) {
        const fg_plan_node *pn = &full->nodes[full->order[k]];
        if (type_is(pn, "fg.face.deformer")) last = pn;
    }
    for (size_t k = 0; k < full->node_count; k++) {
        const fg_plan_node *pn = &full->nodes[full->order[k]];
        if (!type_is(pn, "fg.export.video") && !type_is(pn, PLAYBACK_TYPE) && !type_is(pn, "fg.export.gltf")) continue;
        const fg_plan_node *src = input_node(full, pn, "motion");
        if (src && type_is(src, "fg.face.deformer")) return src;
    }
    return last;
}

/* A node's output port, named. */
typedef struct port_ref {
    const char *node, *port;
} port_ref;

static port_ref input_source(const fg_plan *p, const fg_plan_node *pn, const char *port) {
    int i = input_index(pn, port);
    if (i < 0 || pn->src_node[i] < 0) return (port_ref){0};
    const fg_plan_node *src = &p->nodes[pn->src_node[i]];
    return (port_ref){src->id, src->outputs[pn->src_port[i]].id};
}

/* The first output of `type` in evaluation order. */
static port_ref find_output(const fg_plan *p, int type) {
    for (size_t k = 0; k < p->node_count; k++) {
        const fg_plan_node *pn = &p->nodes[p->order[k]];
        for (size_t o = 0; o < pn->output_count; o++)
            if (pn->outputs[o].type == type) return (port_ref){pn->id, pn->outputs[o].id};
    }
    return (port_ref){0};
}

static port_ref find_pose(const fg_plan *p) {
    for (size_t k = 0; k < p->node_count; k++) {
        const fg_plan_node *pn = &p->nodes[p->order[k]];
        if (type_is(pn, "fg.life.head")) return (port_ref){pn->id, "pose"};
    }
    return (port_ref){0};
}

/* 1 if node's outputs were reused from memory in the last evaluation (so
 * the buffers are the ones an earlier result copied). */
static int reused_from_memory(const fg_runtime *rt, const char *node) {
    const fg_run_report *rep = fg_runtime_report(rt);
    for (size_t i = 0; i < rep->count; i++)
        if (strcmp(rep->nodes[i].id, node) == 0)
            return rep->nodes[i].status == FG_NODE_CACHED && rep->nodes[i].cached_from == FG_CACHED_MEMORY;
    return 0;
}

/* A runtime and what the last result taken from it copied. */
typedef struct pass {
    fg_runtime *rt;
    slot_memo *memo;
} pass;

/* The copy of `ref`'s buffer for the result's slot: the previous result's
 * when the node was reused from memory, else a fresh copy. */
static fg_buffer *take_slot(const pass *ps, result_priv *rp, int slot, port_ref ref) {
    if (!ref.node) return NULL;
    const fg_buffer *b = fg_runtime_output(ps->rt, ref.node, ref.port);
    if (!b) return NULL;
    slot_memo *m = &ps->memo[slot];
    if (!(m->held && m->src == b && reused_from_memory(ps->rt, ref.node))) {
        shared_unref(m->held);
        m->src = b;
        m->held = shared_new(copy_buffer(b));
    }
    rp->held[slot] = shared_ref(m->held);
    return rp->held[slot] ? rp->held[slot]->copy : NULL;
}

/* Each mixer region fed by an intensity-curve node: its `curve` track. */
static void copy_regions(fe_preview_data *pv, const fg_runtime *rt, const fg_plan *p, const fg_plan_node *mixer) {
    pv->regions = calloc(mixer->input_count ? mixer->input_count : 1, sizeof *pv->regions);
    if (!pv->regions) return;
    for (size_t i = 0; i < mixer->input_count; i++) {
        if (mixer->src_node[i] < 0 || mixer->inputs[i].type != FG_TYPE_MOTION) continue;
        const fg_plan_node *src = &p->nodes[mixer->src_node[i]];
        if (!type_is(src, "fg.intensity.curve")) continue;
        const fg_buffer *b = fg_runtime_output(rt, src->id, "curve");
        if (!b || b->type != FG_TYPE_TRACK) continue;
        const fg_track *t = (const fg_track *)b;
        fe_region_track *rt_out = &pv->regions[pv->region_count];
        rt_out->region = fg_strdup(mixer->inputs[i].id);
        rt_out->node = fg_strdup(src->id);
        rt_out->fps = t->fps;
        rt_out->frames = t->frames;
        rt_out->values = malloc((t->frames ? t->frames : 1) * sizeof *rt_out->values);
        if (!rt_out->region || !rt_out->node || !rt_out->values) {
            free(rt_out->region);
            free(rt_out->node);
            free(rt_out->values);
            memset(rt_out, 0, sizeof *rt_out);
            continue;
        }
        for (size_t f = 0; f < t->frames; f++) rt_out->values[f] = t->channels ? t->data[f * t->channels] : 0;
        pv->region_count++;
    }
}

static void copy_preview(const pass *ev, result_priv *rp, const fg_plan *p) {
    fe_preview_data *pv = &rp->pub.preview;
    const fg_runtime *rt = ev->rt;
    const fg_plan_node *def = shown_deformer(p);
    port_ref mesh = {0}, phonemes = {0};
    if (def) {
        pv->motion = (fg_motion *)take_slot(ev, rp, SLOT_MOTION, (port_ref){def->id, "motion"});
        pv->motion_node = pv->motion ? fg_strdup(def->id) : NULL;
        mesh = input_source(p, def, "mesh");
        phonemes = input_source(p, def, "phonemes");
    }
    if (!mesh.node) mesh = find_output(p, FG_TYPE_MESH);
    if (!phonemes.node) phonemes = find_output(p, FG_TYPE_PHONEMES);
    pv->mesh = (fg_mesh *)take_slot(ev, rp, SLOT_MESH, mesh);
    pv->phonemes = (fg_phonemes *)take_slot(ev, rp, SLOT_PHONEMES, phonemes);
    pv->audio = (fg_audio *)take_slot(ev, rp, SLOT_AUDIO, find_output(p, FG_TYPE_AUDIO));
    pv->pose = (fg_track *)take_slot(ev, rp, SLOT_POSE, find_pose(p));
    for (size_t k = 0; k < p->node_count; k++) {
        const fg_plan_node *pn = &p->nodes[p->order[k]];
        if (!type_is(pn, "fg.face.mixer")) continue;
        if (!pv->weights) pv->weights = (fg_field *)take_slot(ev, rp, SLOT_WEIGHTS, (port_ref){pn->id, "weights"});
        if (!pv->region_count) {
            free(pv->regions);
            pv->regions = NULL;
            copy_regions(pv, rt, p, pn);
        }
    }
    if (pv->motion) pv->fps = pv->motion->fps;
    if (pv->phonemes) pv->duration = pv->phonemes->duration;
    else if (pv->audio && pv->audio->sample_rate > 0) pv->duration = (double)pv->audio->count / pv->audio->sample_rate;
    else if (pv->motion && pv->motion->fps > 0) pv->duration = (double)(pv->motion->frames - 1) / pv->motion->fps;
}

/* ---- evaluating ------------------------------------------------------ */

static void cancel_all(fe_eval *ev) {
    fg_runtime_cancel(ev->rt);
    if (ev->fast) fg_runtime_cancel(ev->fast);
}

/* After each node: a newer submission waiting stops this evaluation. */
static void on_node_done(void *user, const fg_node_report *r) {
    (void)r;
    fe_eval *ev = user;
    pthread_mutex_lock(&ev->mu);
    int stop = (ev->has_job && !ev->exporting) || ev->quit; /* writing the files is finished first */
    pthread_mutex_unlock(&ev->mu);
    if (stop) cancel_all(ev);
}

static fg_graph *load(const char *text, const char *base_dir, fg_diags *d) {
    return fg_graph_load_text("graph", base_dir ? base_dir : ".", text, strlen(text), d);
}

/* 1 if the runtime stopped because it was told to. */
static int was_cancelled(const fg_diags *d) {
    for (size_t i = 0; i < d->count; i++) {
        const char *m = d->items[i].msg;
        if (strncmp(m, "cancelled before node", 21) == 0) return 1;
        const char *tail = "): cancelled";
        size_t n = strlen(m), t = strlen(tail);
        if (n > t && strcmp(m + n - t, tail) == 0) return 1;
    }
    return 0;
}

static int newer_waiting(fe_eval *ev) {
    pthread_mutex_lock(&ev->mu);
    int waiting = ev->has_job || ev->quit;
    pthread_mutex_unlock(&ev->mu);
    return waiting;
}

/* Evaluate g at FAST_FPS in the first look's runtime; with rp, copy the
 * preview's data into it.  0, or -1 (cancelled, or the graph does not
 * run at that rate, e.g. a node sets its own fps). */
static int fast_pass(fe_eval *ev, const fg_graph *g, result_priv *rp) {
    fg_diags d = {0};
    fg_plan *p = fg_plan_build(g, ev->reg, &(fg_plan_opts){.fps = FAST_FPS}, &d);
    int rc = p ? fg_runtime_evaluate(ev->fast, p, &d) : -1;
    if (rc == 0 && rp) copy_preview(&(pass){ev->fast, ev->fast_memo}, rp, p);
    fg_plan_free(p);
    fg_diags_free(&d);
    return rc;
}

/* The frame under the playhead first: a result at FAST_FPS handed to
 * poll before the whole clip is evaluated.  Returns its time since the
 * submission, or -1 when there is none. */
static double first_look(fe_eval *ev, const fg_graph *g, const job *j) {
    result_priv *rp = calloc(1, sizeof *rp);
    if (!rp) return -1;
    fe_eval_result *r = &rp->pub;
    r->refs_ = 1;
    r->revision = j->revision;
    r->playhead = j->playhead;
    r->partial = 1;
    r->ok = 1;
    if (fast_pass(ev, g, rp) != 0) {
        fe_eval_result_release(r);
        return -1;
    }
    r->ms = r->first_frame_ms = 1e3 * fg_clock_mono() - j->submitted_ms;
    double ms = r->ms;
    pthread_mutex_lock(&ev->mu);
    if (ev->has_job || ev->quit) {
        fe_eval_result_release(r);
    } else {
        fe_eval_result_release(ev->newest);
        ev->newest = r;
        pthread_cond_broadcast(&ev->finished);
    }
    pthread_mutex_unlock(&ev->mu);
    return ms;
}

/* Evaluate one submission; returns the result (one reference). */
static fe_eval_result *evaluate(fe_eval *ev, const job *j, size_t *ran) {
    result_priv *rp = calloc(1, sizeof *rp);
    if (!rp) return NULL;
    fe_eval_result *r = &rp->pub;
    r->refs_ = 1;
    r->revision = j->revision;
    r->playhead = j->playhead;
    char **skipped = NULL;
    size_t skipped_count = 0;
    fg_graph *g = load(j->text, j->base_dir, &r->diags);
    fg_plan *p = NULL;
    if (g) {
        list_nodes(r, g);
        drop_nodes(g, ev->reg, 0, &skipped, &skipped_count);
        for (size_t i = 0; i < skipped_count; i++) {
            fe_node_result *nr = skipped[i] ? (fe_node_result *)fe_eval_result_node(r, skipped[i]) : NULL;
            if (nr) nr->state = FE_NODE_SKIPPED;
        }
        p = fg_plan_build(g, ev->reg, &(fg_plan_opts){0}, &r->diags);
    }
    if (p && ev->fast_warm) {
        r->first_frame_ms = first_look(ev, g, j);
        if (r->first_frame_ms < 0) ev->fast_warm = 0;
    }
    if (p) {
        int rc = fg_runtime_evaluate(ev->rt, p, &r->diags);
        take_report(r, fg_runtime_report(ev->rt));
        r->ok = rc == 0;
        const fg_run_report *rep = fg_runtime_report(ev->rt);
        r->cancelled = rc != 0 && rep->failed == 0 && was_cancelled(&r->diags);
        if (!r->cancelled) copy_preview(&(pass){ev->rt, ev->memo}, rp, p);
        *ran = rep->ran;
    }
    r->ms = 1e3 * fg_clock_mono() - j->submitted_ms;
    if (r->first_frame_ms <= 0) r->first_frame_ms = r->ms;
    /* The first look's runtime learns the graph while the user looks. */
    if (p && r->ok && ev->fast && !ev->fast_warm && !newer_waiting(ev)) ev->fast_warm = fast_pass(ev, g, NULL) == 0;
    attach_diags(r);
    for (size_t i = 0; i < skipped_count; i++) free(skipped[i]);
    free(skipped);
    fg_plan_free(p);
    fg_graph_free(g);
    return r;
}

/* The whole graph into out_dir, as `facegraph run` writes it. */
static int run_outputs(fe_eval *ev, const char *out_dir, fg_diags *d) {
    if (!ev->last_text) {
        fg_diags_add(d, NULL, 0, 0, NULL, "nothing submitted to evaluate");
        return -1;
    }
    char **skipped = NULL;
    size_t skipped_count = 0;
    fg_graph *g = load(ev->last_text, ev->last_base, d);
    if (!g) return -1;
    drop_nodes(g, ev->reg, 1, &skipped, &skipped_count);
    for (size_t i = 0; i < skipped_count; i++) free(skipped[i]);
    free(skipped);
    fg_plan *p = fg_plan_build(g, ev->reg, &(fg_plan_opts){.out_dir = out_dir}, d);
    int rc = p ? fg_runtime_evaluate(ev->rt, p, d) : -1;
    fg_plan_free(p);
    fg_graph_free(g);
    return rc;
}

static void *worker(void *arg) {
    fe_eval *ev = arg;
    pthread_mutex_lock(&ev->mu);
    for (;;) {
        while (!ev->quit && !ev->has_job && !ev->outputs_requested) pthread_cond_wait(&ev->work, &ev->mu);
        if (ev->quit) break;
        if (ev->outputs_requested) {
            ev->outputs_requested = 0;
            const char *dir = ev->outputs_dir;
            ev->exporting = 1;
            pthread_mutex_unlock(&ev->mu);
            fg_diags d = {0};
            int rc = run_outputs(ev, dir, &d);
            pthread_mutex_lock(&ev->mu);
            ev->exporting = 0;
            ev->outputs_rc = rc;
            ev->outputs_diags = d;
            ev->outputs_done = 1;
            pthread_cond_broadcast(&ev->finished);
            continue;
        }
        job j = ev->pending;
        memset(&ev->pending, 0, sizeof ev->pending);
        ev->has_job = 0;
        ev->busy = 1;
        ev->stats.started++;
        free(ev->last_text);
        free(ev->last_base);
        ev->last_text = fg_strdup(j.text);
        ev->last_base = j.base_dir ? fg_strdup(j.base_dir) : NULL;
        pthread_mutex_unlock(&ev->mu);
        size_t ran = 0;
        fe_eval_result *r = evaluate(ev, &j, &ran);
        job_clear(&j);
        pthread_mutex_lock(&ev->mu);
        ev->busy = 0;
        ev->stats.last_ran = ran;
        if (r && r->cancelled) {
            ev->stats.cancelled++;
            fe_eval_result_release(r);
        } else if (r) {
            ev->stats.finished++;
            fe_eval_result_release(ev->newest);
            ev->newest = r;
            pthread_cond_broadcast(&ev->finished);
        }
    }
    pthread_mutex_unlock(&ev->mu);
    return NULL;
}

/* ---- the API --------------------------------------------------------- */

static int setup_disk_cache(fg_runtime *rt, const fe_eval_opts *o) {
    if (o && o->no_disk_cache) return 0;
    uint64_t max = o && o->disk_cache_max_bytes ? o->disk_cache_max_bytes : 0;
    if (!max && fg_node_cache_env_max(&max)) return 0; /* a bad FACEGRAPH_CACHE_MAX: memory only */
    char *dir = o && o->cache_dir ? fg_strdup(o->cache_dir) : fg_node_cache_default_dir();
    int rc = dir ? fg_runtime_set_disk_cache(rt, dir, max) : -1;
    free(dir);
    return rc;
}

static void quiet_log(void *user, const char *node, int level, const char *msg) {
    (void)user;
    (void)node;
    (void)level;
    (void)msg;
}

fe_eval *fe_eval_new(const fg_registry *reg, const fe_eval_opts *opts) {
    fe_eval *ev = calloc(1, sizeof *ev);
    if (!ev) return NULL;
    ev->reg = reg;
    ev->rt = fg_runtime_new();
    if (!ev->rt || setup_disk_cache(ev->rt, opts)) {
        fg_runtime_free(ev->rt);
        free(ev);
        return NULL;
    }
    /* Plugins' log lines would scribble over the terminal the editor was
     * started from; failures come back as diagnostics. */
    fg_runtime_set_log(ev->rt, quiet_log, NULL);
    fg_runtime_set_log_level(ev->rt, FG_LOG_WARN);
    fg_runtime_set_progress(ev->rt, NULL, on_node_done, ev);
    ev->fast = fg_runtime_new();
    if (ev->fast) {
        fg_runtime_set_log(ev->fast, quiet_log, NULL);
        fg_runtime_set_log_level(ev->fast, FG_LOG_WARN);
        fg_runtime_set_progress(ev->fast, NULL, on_node_done, ev);
    }
    pthread_mutex_init(&ev->mu, NULL);
    pthread_cond_init(&ev->work, NULL);
    pthread_cond_init(&ev->finished, NULL);
    if (pthread_create(&ev->thread, NULL, worker, ev) != 0) {
        pthread_mutex_destroy(&ev->mu);
        pthread_cond_destroy(&ev->work);
        pthread_cond_destroy(&ev->finished);
        fg_runtime_free(ev->rt);
        free(ev);
        return NULL;
    }
    return ev;
}

void fe_eval_free(fe_eval *ev) {
    if (!ev) return;
    pthread_mutex_lock(&ev->mu);
    ev->quit = 1;
    if (ev->busy) cancel_all(ev);
    pthread_cond_broadcast(&ev->work);
    pthread_mutex_unlock(&ev->mu);
    pthread_join(ev->thread, NULL);
    job_clear(&ev->pending);
    for (int i = 0; i < SLOTS; i++) {
        shared_unref(ev->memo[i].held);
        shared_unref(ev->fast_memo[i].held);
    }
    fg_runtime_free(ev->fast);
    fe_eval_result_release(ev->newest);
    fg_diags_free(&ev->outputs_diags);
    free(ev->last_text);
    free(ev->last_base);
    fg_runtime_free(ev->rt);
    pthread_mutex_destroy(&ev->mu);
    pthread_cond_destroy(&ev->work);
    pthread_cond_destroy(&ev->finished);
    free(ev);
}

int fe_eval_submit(fe_eval *ev, const char *doc_text, const char *base_dir, uint64_t revision,
                   double playhead_seconds) {
    job j = {fg_strdup(doc_text ? doc_text : ""), base_dir ? fg_strdup(base_dir) : NULL, revision, playhead_seconds,
             1e3 * fg_clock_mono()};
    if (!j.text || (base_dir && !j.base_dir)) {
        job_clear(&j);
        return -1;
    }
    pthread_mutex_lock(&ev->mu);
    job_clear(&ev->pending); /* coalesce: only the newest waits */
    ev->pending = j;
    ev->has_job = 1;
    if (ev->busy) cancel_all(ev);
    pthread_cond_broadcast(&ev->work);
    pthread_mutex_unlock(&ev->mu);
    return 0;
}

fe_eval_result *fe_eval_poll(fe_eval *ev) {
    pthread_mutex_lock(&ev->mu);
    fe_eval_result *r = ev->newest;
    ev->newest = NULL;
    pthread_mutex_unlock(&ev->mu);
    return r;
}

fe_eval_result *fe_eval_wait(fe_eval *ev, uint64_t revision, int timeout_ms) {
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += timeout_ms / 1000;
    until.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    pthread_mutex_lock(&ev->mu);
    fe_eval_result *r = NULL;
    for (;;) {
        if (ev->newest && ev->newest->revision >= revision && !ev->newest->partial) {
            r = ev->newest;
            ev->newest = NULL;
            break;
        }
        if (pthread_cond_timedwait(&ev->finished, &ev->mu, &until) == ETIMEDOUT) break;
    }
    pthread_mutex_unlock(&ev->mu);
    return r;
}

int fe_eval_run_outputs(fe_eval *ev, const char *out_dir, fg_diags *d) {
    pthread_mutex_lock(&ev->mu);
    ev->outputs_dir = out_dir;
    ev->outputs_done = 0;
    ev->outputs_requested = 1; /* after the interactive run in progress, before the next */
    pthread_cond_broadcast(&ev->work);
    while (!ev->outputs_done) pthread_cond_wait(&ev->finished, &ev->mu);
    int rc = ev->outputs_rc;
    fg_diags dg = ev->outputs_diags;
    memset(&ev->outputs_diags, 0, sizeof ev->outputs_diags);
    pthread_mutex_unlock(&ev->mu);
    for (size_t i = 0; d && i < dg.count; i++) {
        const fg_diag *x = &dg.items[i];
        fg_diags_add(d, x->file, x->line, x->col, x->path, "%s", x->msg);
    }
    fg_diags_free(&dg);
    return rc;
}

void fe_eval_get_stats(fe_eval *ev, fe_eval_stats *s) {
    pthread_mutex_lock(&ev->mu);
    *s = ev->stats;
    pthread_mutex_unlock(&ev->mu);
}
