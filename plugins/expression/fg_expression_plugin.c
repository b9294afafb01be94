/* The expression plugin: fg.expression.sampler/1, fg.intensity.curve/1 and
 * the command `facegraph db` (simulate, import, build, info, check), whose
 * simulation also makes the default database on first use. */
#define _POSIX_C_SOURCE 200809L /* stat */
#include <facegraph/fg_file.h>
#include <facegraph/plugin.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fg_curve.h"
#include "fg_dbcmd.h"
#include "fg_default_db.h"
#include "fg_edb.h"
#include "fg_sampler.h"

/* ---- fg.expression.sampler ---- */

static const char *const emotion_labels[] = {"neutral", "happy",     "sad",       "angry",
                                             "fear",    "surprised", "disgusted", NULL};

static const fg_param_desc sampler_params[] = {
    FG_PARAM_PATH(
        "database", "",
        "Expression database (SQLite, from 'facegraph db'); empty = the default database, simulated and built on first "
        "use in the cache directory."),
    FG_PARAM_ENUM("emotion", "happy", emotion_labels, "Emotion to synthesize; neutral gives zero expression motion."),
    FG_PARAM_INT("seed", "1", 0, 2147483647.0, NULL, "Random seed: the same seed gives byte-identical motion."),
    FG_PARAM_INT("patch_frames", "30", 2, 10000, "frames", "Frames per patch (one take, never across takes)."),
    FG_PARAM_INT("boundary_frames", "5", 1, 9999, "frames",
                 "Boundary zone matched against the motion so far and cross-faded."),
    FG_PARAM_FLOAT(
        "tolerance", "0.1", 0, 100, NULL,
        "Relative tolerance: a candidate matches when its boundary RMS distance is below tolerance x the RMS of the "
        "output boundary."),
    FG_PARAM_FLOAT("fps", "0", 0, 1000, "Hz", "Output frame rate; 0 = the database's."),
};

static const fg_port_desc sampler_inputs[] = {
    FG_INPUT_OPTIONAL("phonemes", FG_TYPE_PHONEMES, "Speech phonemes: the duration T to fill (connect this or audio)."),
    FG_INPUT_OPTIONAL("audio", FG_TYPE_AUDIO, "Speech audio: the duration T to fill (connect this or phonemes)."),
};
static const fg_port_desc sampler_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION,
              "Marker-space expression motion: the emotion's 5 PCA basis vectors and its mean shape (weight 1)."),
    FG_OUTPUT("patches", FG_TYPE_TRACK,
              "Debug: one row per patch: out_start, take_id, src_start, matches, fallback, distance (RMS ratio)."),
};

/* src into dst (size n) whole; 0 if it does not fit: a shortened path
 * would name another file. */
static int copy_path(char *dst, size_t n, const char *src) {
    size_t len = strlen(src);
    if (len >= n) return 0;
    memcpy(dst, src, len + 1);
    return 1;
}

/* An empty param (or a directory) means the default database. */
static int uses_default(const char *dbp) {
    struct stat sb;
    return !dbp || !dbp[0] || (stat(dbp, &sb) == 0 && S_ISDIR(sb.st_mode));
}

/* The database the samplers read, shared by every sampler of the process:
 * a graph's samplers (and their validate()) all read the same file, which
 * is then opened and checked once instead of once per node.  A file
 * replaced or changed (its identity or stamps differ) is opened again; the
 * checks' result is kept only for a file whose last change is old enough
 * that a change within the same stamps would show.  The lock serializes
 * readings: the connection is one SQLite connection. */
static struct {
    pthread_mutex_t lock;
    fg_edb *db;     /* open read-only, or NULL                  */
    pid_t owner;    /* the process that opened it              */
    struct stat sb; /* the file when it was opened             */
    int checked;    /* the probe passed and the file had settled */
    unsigned models, samplers;
    /* An emotion's model and sampler arrays, read once (by validate(),
     * while the speech is made, or by the first process()) and kept with
     * the connection. */
    struct {
        int loaded;
        fg_edb_model mdl;
        fg_edb_sampler sx;
    } emotion[FG_EMOTION_COUNT];
} shared = {.lock = PTHREAD_MUTEX_INITIALIZER};

/* A file whose last change is this close to now may still change within
 * the same time stamp. */
#define SETTLED_SECONDS 2

static void shared_forget(void) {
    /* A connection is never used across fork(): a child leaves its
     * parent's alone. */
    if (shared.owner == getpid()) fg_edb_close(shared.db);
    shared.db = NULL;
    shared.checked = 0;
    for (int e = 0; e < FG_EMOTION_COUNT; e++) {
        if (!shared.emotion[e].loaded) continue;
        fg_edb_model_free(&shared.emotion[e].mdl);
        fg_edb_sampler_free(&shared.emotion[e].sx);
        shared.emotion[e].loaded = 0;
    }
}

/* Emotion e's model and sampler arrays from the shared connection db,
 * read on first use, with the lock held; valid until shared_release. */
static int shared_emotion(fg_edb *db, int e, const fg_edb_model **mdl, const fg_edb_sampler **sx, char *err,
                          size_t err_len) {
    if (!shared.emotion[e].loaded) {
        fg_edb_model m;
        fg_edb_sampler x;
        memset(&m, 0, sizeof m);
        memset(&x, 0, sizeof x);
        int rc = fg_edb_get_model(db, e, &m, err, err_len);
        if (!rc) rc = fg_edb_get_sampler(db, e, &x, err, err_len);
        if (rc) {
            fg_edb_model_free(&m);
            fg_edb_sampler_free(&x);
            return rc;
        }
        shared.emotion[e].mdl = m;
        shared.emotion[e].sx = x;
        shared.emotion[e].loaded = 1;
    }
    *mdl = &shared.emotion[e].mdl;
    *sx = &shared.emotion[e].sx;
    return FG_OK;
}

/* The shared connection to path, open and probed, in a snapshot, with the
 * lock held (FG_OK; release with shared_release), or an error in err with
 * the lock free.  *models / *samplers as fg_edb_probe gives them. */
static int shared_acquire(const char *path, fg_edb **db, unsigned *models, unsigned *samplers, char *err,
                          size_t err_len) {
    struct stat now;
    int known = stat(path, &now) == 0;
    pthread_mutex_lock(&shared.lock);
    if (shared.db && !(known && shared.owner == getpid() && strcmp(fg_edb_path(shared.db), path) == 0 &&
                       fg_file_same(&shared.sb, &now)))
        shared_forget();
    int rc = FG_OK;
    if (!shared.db) {
        rc = fg_edb_open(path, 1, &shared.db, err, err_len);
        shared.owner = getpid();
        shared.sb = now;
    }
    if (!rc) {
        fg_edb_snapshot(shared.db);
        if (!shared.checked) {
            rc = fg_edb_probe_open(shared.db, &shared.models, &shared.samplers, err, err_len);
            shared.checked = !rc && known && now.st_mtim.tv_sec + SETTLED_SECONDS <= time(NULL);
        }
        if (rc) fg_edb_snapshot_end(shared.db);
    }
    if (rc) {
        shared_forget();
        pthread_mutex_unlock(&shared.lock);
        return rc;
    }
    *db = shared.db;
    *models = shared.models;
    *samplers = shared.samplers;
    return FG_OK;
}

static void shared_release(void) {
    fg_edb_snapshot_end(shared.db);
    pthread_mutex_unlock(&shared.lock);
}

/* When the plugin is unloaded (or the process exits). */
__attribute__((destructor)) static void shared_close(void) { shared_forget(); }

/* Before anything runs: the database opens read-only with this schema, is
 * built and has the emotion (a few small queries; the arrays are read in
 * process()).  The default database is checked once it exists; until then
 * process() makes it. */
static int sampler_validate(const fg_params *p, const fg_host *h) {
    int64_t P = fg_param(p, "patch_frames")->i, B = fg_param(p, "boundary_frames")->i;
    if (B >= P) {
        h->error(h, "params.boundary_frames", "boundary_frames (%lld) must be below patch_frames (%lld)", (long long)B,
                 (long long)P);
        return FG_EINVAL;
    }
    const char *dbp = fg_param(p, "database")->s;
    char path[FG_DEFAULT_DB_PATH_MAX];
    char err[FG_EMSG_LEN] = "";
    if (uses_default(dbp)) {
        struct stat sb;
        if (fg_default_db_path(h, path, sizeof path, err, sizeof err) || stat(path, &sb) != 0) return FG_OK;
    } else if (!copy_path(path, sizeof path, dbp)) {
        h->error(h, "params.database", "the path is longer than %zu bytes", sizeof path - 1);
        return FG_EINVAL;
    }
    unsigned models, samplers;
    fg_edb *db;
    if (shared_acquire(path, &db, &models, &samplers, err, sizeof err)) {
        h->error(h, "params.database", "%s", err);
        return FG_EINVAL;
    }
    int e = (int)fg_param(p, "emotion")->i;
    /* Read now, while a run's speech is still being made, what process()
     * needs of the database; a failure is process()'s to report. */
    const fg_edb_model *mdl;
    const fg_edb_sampler *sx;
    if (e > 0 && (models & samplers & (1u << e))) (void)shared_emotion(db, e, &mdl, &sx, err, sizeof err);
    shared_release();
    if (e > 0 && !(models & (1u << e))) {
        h->error(h, "params.emotion", "%s has no PCA model for emotion '%s' (no such takes, or not built)", path,
                 emotion_labels[e]);
        return FG_EINVAL;
    }
    if (e > 0 && !(samplers & (1u << e))) {
        h->error(h, "params.emotion",
                 "%s has no sampler index for emotion '%s'; rebuild it with 'facegraph db build %s'", path,
                 emotion_labels[e], path);
        return FG_EINVAL;
    }
    return FG_OK;
}

static int sampler_create(const fg_params *p, void **inst, const fg_host *h) {
    (void)p;
    (void)h;
    *inst = NULL;
    return FG_OK;
}
static void sampler_destroy(void *inst, const fg_host *h) {
    (void)inst;
    (void)h;
}

static const char *const patch_channels[] = {"out_start", "take_id", "src_start", "matches", "fallback", "distance"};

static int sampler_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                           const fg_host *h) {
    (void)inst;
    const fg_phonemes *ph = (const fg_phonemes *)in[0];
    const fg_audio *au = (const fg_audio *)in[1];
    if ((ph != NULL) == (au != NULL)) {
        h->error(h, NULL, "connect exactly one of 'phonemes' and 'audio' (it gives the duration)");
        return FG_EINVAL;
    }
    double T = ph ? ph->duration : (au->sample_rate > 0 ? (double)au->count / au->sample_rate : -1);
    if (!(T >= 0) || T > 3600) {
        h->error(h, NULL, "input duration %g s is not usable (0..3600 s)", T);
        return FG_EINVAL;
    }
    const char *dbp = fg_param(p, "database")->s;
    char path[FG_DEFAULT_DB_PATH_MAX];
    char err[FG_EMSG_LEN] = "";
    int rc;
    if (uses_default(dbp)) {
        if ((rc = fg_default_db_ensure(h, path, sizeof path, err, sizeof err))) {
            h->error(h, NULL, "default database: %s", err);
            return rc;
        }
        /* No PATH param names this file: tell the host, so an output it
         * keeps is reused only while the file is unchanged.  FG_ENOMEM
         * only makes the host keep nothing: not an error here. */
        if (FG_HOST_HAS(h, depends_on_file)) (void)h->depends_on_file(h, path);
    } else if (!copy_path(path, sizeof path, dbp)) {
        h->error(h, "params.database", "the path is longer than %zu bytes", sizeof path - 1);
        return FG_EINVAL;
    }
    int emotion = (int)fg_param(p, "emotion")->i;
    fg_sampler_opts so = {(size_t)fg_param(p, "patch_frames")->i,
                          (size_t)fg_param(p, "boundary_frames")->i,
                          fg_param(p, "tolerance")->f,
                          (uint64_t)fg_param(p, "seed")->i,
                          FG_SEARCH_INDEXED,
                          0};
    fg_edb *db = NULL;
    const fg_edb_model *mdl = NULL;
    const fg_edb_sampler *sx = NULL;
    float *syn = NULL;
    fg_sampler_take *st = NULL;
    fg_sampler *s = NULL;
    fg_sampler_patch *pl = NULL;
    size_t np = 0;
    char fbuf[32];
    unsigned models, samplers;
    if ((rc = shared_acquire(path, &db, &models, &samplers, err, sizeof err))) goto fail;
    if ((rc = fg_edb_get_meta(db, "fps", fbuf, sizeof fbuf, err, sizeof err))) goto fail;
    char *fend = NULL;
    double dbfps = strtod(fbuf, &fend);
    if (fend == fbuf || *fend || !(dbfps > 0 && dbfps <= 10000)) {
        fg_eerr_set(err, sizeof err, "%s: bad fps '%s' in meta", path, fbuf);
        rc = FG_EINVAL;
        goto fail;
    }
    double fps = fg_param(p, "fps")->f > 0 ? fg_param(p, "fps")->f : dbfps;
    so.recent = (size_t)lround(FG_SAMPLER_RECENT_SECONDS * dbfps);
    size_t F = fg_frame_count(T, fps), Fdb = fg_frame_count(T, dbfps);
    const size_t K5 = FG_EDB_PCA_DIMS, J = K5 + 1;
    size_t D;
    if (emotion != 0) {
        /* The arrays are the connection's: the lock is held until the end. */
        if ((rc = shared_emotion(db, emotion, &mdl, &sx, err, sizeof err))) goto fail;
        D = mdl->dims;
        if (sx->take_count == 0) {
            fg_eerr_set(err, sizeof err, "%s: no coefficient sequences for '%s'", path, emotion_labels[emotion]);
            rc = FG_EINVAL;
            goto fail;
        }
        st = calloc(sx->take_count, sizeof *st);
        syn = malloc(Fdb * K5 * sizeof *syn);
        if (!st || !syn) {
            rc = FG_ENOMEM;
            goto fail;
        }
        for (size_t i = 0, off = 0; i < sx->take_count; off += sx->take_frames[i++] * K5)
            st[i] = (fg_sampler_take){sx->take_ids[i], sx->take_frames[i], sx->coeffs + off};
        /* The stored order serves the patch, boundary and grid it was made
         * for; otherwise the index is built here (same result, slower). */
        if (sx->candidates && sx->patch == so.patch && sx->boundary == so.boundary &&
            sx->bucket_items == FG_SAMPLER_BUCKET_ITEMS)
            rc = fg_sampler_create_ordered(st, sx->take_count, K5, &so, sx->order, sx->candidates, &s, err, sizeof err);
        else rc = fg_sampler_create(st, sx->take_count, K5, &so, &s, err, sizeof err);
        if (rc) {
            char m2[sizeof err];
            memcpy(m2, err, sizeof m2);
            snprintf(err, sizeof err, "%.400s: emotion '%s': %.500s", path, emotion_labels[emotion], m2);
            goto fail;
        }
        if ((rc = fg_sampler_run(s, Fdb, syn, &pl, &np, err, sizeof err))) goto fail;
    } else {
        fg_edb_markers m;
        if ((rc = fg_edb_get_markers(db, &m, err, sizeof err))) goto fail;
        D = 3 * m.count;
        fg_edb_markers_free(&m);
        shared_release();
        db = NULL;
    }
    /* Motion: 5 basis vectors + the mean (weight 1); neutral is all zero. */
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    fg_track *tr = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    if (!mo || !tr) {
        rc = FG_ENOMEM;
        goto fail;
    }
    out[0] = &mo->header;
    out[1] = &tr->header;
    mo->space = FG_SPACE_MARKERS;
    mo->fps = fps;
    mo->frames = F;
    mo->shape_count = J;
    mo->dim = D;
    mo->shapes = h->buffer_alloc(h, &mo->header, J * D * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, F * J * sizeof(float));
    const char **names = h->buffer_alloc(h, &mo->header, J * sizeof(char *));
    int32_t *reg = h->buffer_alloc(h, &mo->header, J * sizeof(int32_t));
    if (!mo->shapes || !mo->weights || !names || !reg) {
        rc = FG_ENOMEM;
        goto fail;
    }
    for (size_t j = 0; j < J; j++) {
        char nm[48];
        if (j < K5) snprintf(nm, sizeof nm, "%s.pc%zu", emotion_labels[emotion], j + 1);
        else snprintf(nm, sizeof nm, "%s.mean", emotion_labels[emotion]);
        names[j] = h->buffer_strdup(h, &mo->header, nm);
        reg[j] = -1;
        if (!names[j]) {
            rc = FG_ENOMEM;
            goto fail;
        }
    }
    mo->shape_names = names;
    mo->shape_region = reg;
    if (emotion != 0) {
        memcpy(mo->shapes, mdl->basis, K5 * D * sizeof(float));
        memcpy(mo->shapes + K5 * D, mdl->mean, D * sizeof(float));
        for (size_t f = 0; f < F; f++) {
            /* Resample from the database rate when fps differs. */
            double x = (double)f * dbfps / fps;
            size_t f0 = (size_t)x;
            if (f0 >= Fdb - 1) f0 = Fdb > 1 ? Fdb - 2 : 0;
            double a = Fdb > 1 ? x - (double)f0 : 0;
            if (a > 1) a = 1;
            for (size_t j = 0; j < K5; j++) {
                float v0 = syn[f0 * K5 + j], v1 = syn[(Fdb > 1 ? f0 + 1 : f0) * K5 + j];
                mo->weights[f * J + j] = fps == dbfps ? syn[f * K5 + j] : (float)((1 - a) * v0 + a * v1);
            }
            mo->weights[f * J + K5] = 1.0f;
        }
    } else {
        for (size_t f = 0; f < F; f++) mo->weights[f * J + K5] = 1.0f; /* zero mean shape */
    }
    tr->fps = fps;
    tr->frames = np;
    tr->channels = 6;
    tr->data = h->buffer_alloc(h, &tr->header, (np ? np : 1) * 6 * sizeof(float));
    const char **cn = h->buffer_alloc(h, &tr->header, 6 * sizeof(char *));
    if (!tr->data || !cn) {
        rc = FG_ENOMEM;
        goto fail;
    }
    for (int c = 0; c < 6; c++) cn[c] = patch_channels[c];
    tr->names = cn;
    for (size_t i = 0; i < np; i++) {
        float *row = tr->data + i * 6;
        row[0] = (float)pl[i].out_start;
        row[1] = (float)pl[i].take_id;
        row[2] = (float)pl[i].src_start;
        row[3] = (float)pl[i].matches;
        row[4] = (float)pl[i].fallback;
        row[5] = (float)pl[i].distance;
    }
    if (np && h->log) {
        size_t fallbacks = 0;
        for (size_t i = 0; i < np; i++) fallbacks += (size_t)pl[i].fallback;
        h->log(h, FG_LOG_DEBUG, "%s: %zu frames from %zu patches of %zu candidates", emotion_labels[emotion], F, np,
               fg_sampler_candidates(s));
        h->log(h, FG_LOG_INFO, "%s: fallback used %zu of %zu patches", emotion_labels[emotion], fallbacks, np);
    }
    fg_sampler_destroy(s);
    free(pl);
    free(syn);
    free(st);
    if (db) shared_release();
    return FG_OK;
fail:
    if (rc != FG_ENOMEM || err[0]) h->error(h, NULL, "%s", err[0] ? err : "failed");
    else h->error(h, NULL, "out of memory");
    fg_sampler_destroy(s);
    free(pl);
    free(syn);
    free(st);
    if (db) shared_release();
    return rc ? rc : FG_ENOMEM;
}

static const fg_node_desc sampler_node = FG_NODE(
    "fg.expression.sampler", 1, 0, "Expression sampler", "expression",
    "Synthesizes non-repeating expression motion of one emotion for the speech duration by patch-based "
    "sampling (Liang et al. 2001) of the capture database's PCA coefficient sequences.",
    FG_NODE_PARAMS(sampler_params), FG_NODE_INPUTS(sampler_inputs), FG_NODE_OUTPUTS(sampler_outputs),
    .validate = sampler_validate, .create = sampler_create, .process = sampler_process, .destroy = sampler_destroy);

/* ---- fg.intensity.curve ---- */

static const fg_param_desc curve_params[] = {
    FG_PARAM_CURVE(
        "curve", "{\"generator\": \"constant\", \"value\": 1}",
        "Intensity over time in [0, 2] (1 = as captured, 2 = exaggerated): {\"keys\": [[t, v], ...], \"interp\": "
        "\"step\"|\"linear\"|\"monotone\"} or "
        "{\"generator\": \"constant\"|\"ease_in_out\"|\"pulse\"|\"random_walk\", ...}."),
};
static const fg_port_desc curve_inputs[] = {
    FG_INPUT("motion", FG_TYPE_MOTION, "Expression motion to scale toward neutral."),
    FG_INPUT_OPTIONAL(
        "control", FG_TYPE_TRACK,
        "A track that drives the intensity (e.g. loudness): its first channel multiplies the curve, frame by frame "
        "(same frame rate as the motion; its last frame holds)."),
};
static const fg_port_desc curve_outputs[] = {
    FG_OUTPUT("motion", FG_TYPE_MOTION, "The input with every weight scaled by intensity(t)."),
    FG_OUTPUT("curve", FG_TYPE_TRACK, "The intensity per frame (F x 1)."),
};

static int curve_validate(const fg_params *p, const fg_host *h) {
    fg_curve c;
    char path[64], full[96];
    char err[512] = "";
    int rc = fg_curve_parse(fg_param(p, "curve")->s, &c, path, sizeof path, err, sizeof err);
    fg_curve_free(&c);
    if (rc) {
        snprintf(full, sizeof full, path[0] ? "params.curve.%s" : "params.curve", path);
        /* keys[0] reads better as params.curve.keys[0] */
        h->error(h, full, "%s", err);
        return FG_EINVAL;
    }
    return FG_OK;
}

static size_t F_of(const fg_motion *m) { return m->frames; }

/* A control track fits when it has a channel, frames and the motion's rate. */
static int check_control(const fg_track *c, const fg_motion *m, const fg_host *h) {
    if (c->channels == 0 || c->frames == 0 || !c->data) {
        h->error(h, "inputs.control", "the control track is empty (%zu frames, %zu channels)", c->frames, c->channels);
        return FG_EINVAL;
    }
    if (!(c->fps > 0) || fabs(c->fps - m->fps) > 1e-9 * m->fps) {
        h->error(h, "inputs.control", "the control track runs at %g fps but the motion at %g fps", c->fps, m->fps);
        return FG_EINVAL;
    }
    for (size_t f = 0; f < c->frames; f++)
        if (!isfinite(c->data[f * c->channels])) {
            h->error(h, "inputs.control", "the control track's frame %zu is not finite", f);
            return FG_EINVAL;
        }
    return FG_OK;
}

static float control_at(const fg_track *c, size_t f) {
    return c ? c->data[(f < c->frames ? f : c->frames - 1) * c->channels] : 1.0f;
}

static int curve_process(void *inst, const fg_params *p, const fg_buffer *const *in, fg_buffer **out,
                         const fg_host *h) {
    (void)inst;
    const fg_motion *mi = (const fg_motion *)in[0];
    const fg_track *control = (const fg_track *)in[1];
    if (control && check_control(control, mi, h)) return FG_EINVAL;
    fg_curve c;
    char path[64];
    char err[512] = "";
    if (fg_curve_parse(fg_param(p, "curve")->s, &c, path, sizeof path, err, sizeof err)) {
        h->error(h, NULL, "curve: %s", err);
        return FG_EINVAL;
    }
    double fps = mi->fps > 0 ? mi->fps : 100;
    if (fg_curve_prepare(&c, (double)mi->frames / fps)) {
        fg_curve_free(&c);
        h->error(h, NULL, "out of memory");
        return FG_ENOMEM;
    }
    fg_motion *mo = (fg_motion *)h->buffer_new(h, FG_TYPE_MOTION);
    fg_track *tr = (fg_track *)h->buffer_new(h, FG_TYPE_TRACK);
    int rc = FG_ENOMEM;
    if (!mo || !tr) goto done;
    out[0] = &mo->header;
    out[1] = &tr->header;
    size_t J = mi->shape_count, D = mi->dim, F = mi->frames;
    mo->space = mi->space;
    mo->fps = mi->fps;
    mo->frames = F;
    mo->shape_count = J;
    mo->dim = D;
    mo->shapes = h->buffer_alloc(h, &mo->header, (J * D > 0 ? J * D : 1) * sizeof(float));
    mo->weights = h->buffer_alloc(h, &mo->header, (F * J > 0 ? F * J : 1) * sizeof(float));
    tr->data = h->buffer_alloc(h, &tr->header, (F ? F : 1) * sizeof(float));
    if (!mo->shapes || !mo->weights || !tr->data) goto done;
    if (J * D > 0) memcpy(mo->shapes, mi->shapes, J * D * sizeof(float));
    if (mi->shape_names) {
        const char **nm = h->buffer_alloc(h, &mo->header, J * sizeof(char *) + 1);
        if (!nm) goto done;
        for (size_t j = 0; j < J; j++)
            nm[j] = mi->shape_names[j] ? h->buffer_strdup(h, &mo->header, mi->shape_names[j]) : NULL;
        mo->shape_names = nm;
    }
    if (mi->shape_region) {
        int32_t *r = h->buffer_alloc(h, &mo->header, J * sizeof(int32_t) + 1);
        if (!r) goto done;
        memcpy(r, mi->shape_region, J * sizeof(int32_t));
        mo->shape_region = r;
    }
    tr->fps = mi->fps;
    tr->frames = F;
    tr->channels = 1;
    static const char *const cname[] = {"intensity"};
    tr->names = cname;
    for (size_t f = 0; f < F; f++) {
        float v = (float)fg_curve_eval(&c, (double)f / fps) * control_at(control, f);
        tr->data[f] = v;
        for (size_t j = 0; j < J; j++) mo->weights[f * J + j] = v * mi->weights[f * J + j];
    }
    rc = FG_OK;
done:
    if (rc == FG_ENOMEM) h->error(h, NULL, "out of memory (%zu frames x %zu shapes)", F_of(mi), mi->shape_count);
    fg_curve_free(&c);
    return rc;
}

static const fg_node_desc curve_node =
    FG_NODE("fg.intensity.curve", 1, 0, "Intensity curve", "expression",
            "The changing-expression curve: scales an expression motion by an intensity in [0, 2] over time "
            "(0 = neutral, 1 = as captured, 2 = twice that, for exaggeration), times a control track's first "
            "channel when one is connected.",
            FG_NODE_PARAMS(curve_params), FG_NODE_INPUTS(curve_inputs), FG_NODE_OUTPUTS(curve_outputs),
            .validate = curve_validate, .process = curve_process);

static const fg_node_desc *const nodes[] = {&sampler_node, &curve_node};

/* ---- facegraph db ---- */

static const fg_command_desc db_command = {
    sizeof(fg_command_desc), "db", "expression capture database: simulate, import, build, info, check", fg_dbcmd_main};
static const fg_command_desc *const commands[] = {&db_command};

FG_PLUGIN("fg.expression", "0.1.0", "Expression motion: patch sampler, intensity curve, capture database", nodes, 2,
          commands, 1);
