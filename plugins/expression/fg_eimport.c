#define _POSIX_C_SOURCE 200809L /* strdup, strcasecmp */
#include "fg_eimport.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "fg_capture_layout.h"
#include "fg_edb.h"
#include "fg_esim.h"
#include "fg_speech.h"
#include "fg_tracks.h"

static int ends_with(const char *s, const char *suf) {
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcasecmp(s + a - b, suf) == 0;
}

/* ---- one take ---- */

typedef struct take_spec {
    int emotion;
    char *sentence, *markers, *align; /* point into a strdup'd copy      */
    char *copy;
} take_spec;

/* EMOTION:SENTENCE:MARKERS[:ALIGNMENT], split from both ends so the
 * sentence may itself hold colons. */
static int parse_spec(const char *arg, take_spec *s, char *err, size_t err_len) {
    memset(s, 0, sizeof *s);
    s->copy = strdup(arg);
    if (!s->copy) return FG_ENOMEM;
    char *c1 = strchr(s->copy, ':'), *cl = strrchr(s->copy, ':');
    if (!c1 || c1 == cl) goto bad;
    *c1 = 0;
    s->emotion = fg_emotion_lookup(s->copy);
    if (s->emotion < 0) {
        fg_eerr_set(
            err, err_len,
            "db import: take '%.200s': unknown emotion '%s' (neutral, happy, sad, angry, fear, surprised, disgusted)",
            arg, s->copy);
        return FG_EINVAL;
    }
    char *last = cl + 1;
    *cl = 0;
    if (ends_with(last, ".textgrid") || ends_with(last, ".json")) {
        s->align = last;
        char *c2 = strrchr(c1 + 1, ':');
        if (!c2) goto bad;
        *c2 = 0;
        s->markers = c2 + 1;
    } else {
        s->markers = last;
    }
    s->sentence = c1 + 1;
    while (*s->sentence == ' ') s->sentence++;
    if (!s->sentence[0] || !s->markers[0]) goto bad;
    return FG_OK;
bad:
    fg_eerr_set(err, err_len,
                "db import: take '%.300s': expected EMOTION:SENTENCE:MARKERS.c3d|.csv[:ALIGNMENT.TextGrid|.json]", arg);
    return FG_EINVAL;
}

static void warn_fn(void *ctx, const char *msg) {
    const fg_host *h = ctx;
    if (h && h->log) h->log(h, FG_LOG_WARN, "%s", msg);
}

/* Phoneme timing of the take: its alignment file, or the sentence through
 * the TTS with the timing stretched onto the take's duration. */
static int take_phones(const take_spec *s, double T, const fg_host *h, fg_edb_take *take, char **phs, char *err,
                       size_t err_len) {
    fg_utterance u;
    memset(&u, 0, sizeof u);
    char msg[512];
    int rc;
    double k = 1;
    if (s->align) {
        rc = fg_alignment_read(s->align, FG_ALIGN_AUTO, NULL, &u, warn_fn, (void *)h, msg, sizeof msg);
        if (rc) {
            fg_eerr_set(err, err_len, "%s", msg);
            return FG_EINVAL;
        }
        if (u.duration > T + 0.02) {
            fg_eerr_set(err, err_len, "%s: the alignment ends at %.3f s, after the take's %.3f s of markers (%s)",
                        s->align, u.duration, T, s->markers);
            fg_utterance_free(&u);
            return FG_EINVAL;
        }
        /* An alignment may end up to 20 ms past the last marker frame
         * (the audio runs to the end of that frame): clip it there. */
        if (fg_utterance_finish(&u, u.duration > T ? u.duration : T, s->align, msg, sizeof msg)) {
            fg_eerr_set(err, err_len, "%s", msg);
            fg_utterance_free(&u);
            return FG_EINVAL;
        }
        while (u.count > 1 && u.phonemes[u.count - 1].start >= T - 1e-9) {
            free((char *)u.phonemes[u.count - 1].symbol);
            u.count--;
        }
        u.duration = T;
    } else {
        rc = fg_espeak_synth(s->sentence, "en-us", fg_esim_rates[0], 50, &u, msg, sizeof msg);
        if (rc) {
            fg_eerr_set(err, err_len, "%s: no alignment given, and the TTS failed: %s", s->markers, msg);
            return rc;
        }
        k = u.duration > 0 ? T / u.duration : 1;
    }
    take->phones = calloc(u.count + 1, sizeof *take->phones);
    *phs = malloc(u.count * 25 + 1);
    if (!take->phones || !*phs) {
        fg_utterance_free(&u);
        return FG_ENOMEM;
    }
    (*phs)[0] = 0;
    take->phone_count = u.count;
    for (size_t i = 0; i < u.count; i++) {
        snprintf(take->phones[i].symbol, sizeof take->phones[i].symbol, "%s", u.phonemes[i].symbol);
        take->phones[i].start = u.phonemes[i].start * k;
        take->phones[i].end = i + 1 == u.count ? T : u.phonemes[i].end * k;
        take->phones[i].cls = u.phonemes[i].cls;
        if (u.phonemes[i].cls == FG_PH_PAUSE) continue;
        if ((*phs)[0]) strcat(*phs, " ");
        strncat(*phs, u.phonemes[i].symbol, 24);
    }
    fg_utterance_free(&u);
    return FG_OK;
}

static int find_sentence(fg_edb *db, const char *text, const char *phs, int64_t *id, char *err, size_t err_len) {
    int rc = fg_edb_find_sentence(db, text, id, err, err_len);
    if (rc == FG_OK && *id >= 0) return FG_OK;
    if (rc) return rc;
    return fg_edb_put_sentence(db, text, phs, id, err, err_len);
}

static int import_take(fg_edb *db, const fg_edb_markers *m, double fps, const take_spec *s, const fg_host *h, char *err,
                       size_t err_len) {
    fg_tracks t;
    int rc = fg_tracks_read(s->markers, &t, err, err_len);
    if (rc) return rc;
    size_t K = m->count;
    int *col = malloc(K * sizeof *col);
    float *raw = NULL;
    char *phs = NULL;
    fg_edb_take take;
    memset(&take, 0, sizeof take);
    if (!col) {
        rc = FG_ENOMEM;
        goto done;
    }
    /* Labels → layout markers (exact name, else case-insensitive). */
    for (size_t k = 0; k < K; k++) {
        col[k] = -1;
        for (size_t i = 0; i < t.points && col[k] < 0; i++)
            if (strcmp(t.labels[i], m->names[k]) == 0) col[k] = (int)i;
        for (size_t i = 0; i < t.points && col[k] < 0; i++)
            if (strcasecmp(t.labels[i], m->names[k]) == 0) col[k] = (int)i;
        if (col[k] < 0 && !m->lost[k]) {
            fg_eerr_set(err, err_len,
                        "%s: no marker '%s' (a used marker of the capture layout; if it was lost in the whole "
                        "session, name it with --lost when creating the database)",
                        s->markers, m->names[k]);
            rc = FG_EINVAL;
            goto done;
        }
        /* Two points that both name a layout marker: either could be it. */
        for (size_t i = 0; col[k] >= 0 && i < t.points; i++)
            if (i != (size_t)col[k] && strcasecmp(t.labels[i], m->names[k]) == 0) {
                fg_eerr_set(err, err_len, "%s: marker '%s' is there twice (points %d '%s' and %zu '%s')", s->markers,
                            m->names[k], col[k] + 1, t.labels[col[k]], i + 1, t.labels[i]);
                rc = FG_EINVAL;
                goto done;
            }
    }
    /* Gaps are not invented: a missing sample of a used marker is an error. */
    for (size_t f = 0; f < t.frames; f++)
        for (size_t k = 0; k < K; k++) {
            if (m->lost[k]) continue;
            const float *p = t.xyz + (f * t.points + (size_t)col[k]) * 3;
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
                fg_eerr_set(err, err_len,
                            "%s: frame %zu: marker '%s' has no sample (missing, NaN or flagged invalid); fill "
                            "the gap in the capture software first",
                            s->markers, f + 1, m->names[k]);
                rc = FG_EINVAL;
                goto done;
            }
        }
    /* Resample onto the database rate (linear: capture rates are high). */
    double T = (double)(t.frames - 1) / t.rate;
    size_t F = (size_t)floor(T * fps + 1e-6) + 1;
    if (F < 2) {
        fg_eerr_set(err, err_len, "%s: %zu frames at %g fps last %.4f s: less than 2 frames at the database's %g fps",
                    s->markers, t.frames, t.rate, T, fps);
        rc = FG_EINVAL;
        goto done;
    }
    raw = malloc(F * K * 3 * sizeof *raw);
    if (!raw) {
        rc = FG_ENOMEM;
        goto done;
    }
    for (size_t f = 0; f < F; f++) {
        double x = (double)f / fps * t.rate;
        size_t f0 = (size_t)x;
        if (f0 >= t.frames - 1) f0 = t.frames - 2;
        double a = x - (double)f0;
        if (a > 1) a = 1;
        for (size_t k = 0; k < K; k++) {
            float *o = raw + (f * K + k) * 3;
            if (m->lost[k]) {
                o[0] = o[1] = o[2] = NAN;
                continue;
            }
            const float *p0 = t.xyz + (f0 * t.points + (size_t)col[k]) * 3, *p1 = p0 + t.points * 3;
            for (int c = 0; c < 3; c++) o[c] = (float)((1 - a) * p0[c] + a * p1[c]);
        }
    }
    T = (double)(F - 1) / fps;
    if ((rc = take_phones(s, T, h, &take, &phs, err, err_len))) goto done;
    int64_t sid;
    if ((rc = find_sentence(db, s->sentence, phs, &sid, err, err_len))) goto done;
    take.emotion = s->emotion;
    take.sentence_id = sid;
    take.fps = fps;
    take.frames = F;
    take.markers = K;
    snprintf(take.source, sizeof take.source, "%s", s->markers);
    rc = fg_edb_put_take(db, &take, raw, err, err_len);
    if (!rc && h && h->log)
        h->log(h, FG_LOG_INFO, "%s: %s take of \"%.60s\": %zu frames at %g fps -> %zu at %g fps, %zu phonemes%s",
               s->markers, fg_emotion_names[s->emotion], s->sentence, t.frames, t.rate, F, fps, take.phone_count,
               s->align ? "" : " (timing from the TTS)");
done:
    free(take.phones);
    free(phs);
    free(raw);
    free(col);
    fg_tracks_free(&t);
    return rc;
}

/* Layout markers for a new database, with the extra lost ones named. */
static int new_markers(const char *lost_list, fg_edb_markers *m, char *err, size_t err_len) {
    int rc = fg_edb_markers_alloc(m, FG_CAPTURE_MARKER_COUNT);
    if (rc) return rc;
    const fg_capture_marker *lay = fg_capture_layout();
    for (size_t k = 0; k < m->count; k++) {
        snprintf(m->names[k], sizeof m->names[k], "%s", lay[k].name);
        m->groups[k] = (uint8_t)lay[k].group;
        m->lost[k] = (uint8_t)lay[k].lost;
        memcpy(m->pos + 3 * k, lay[k].pos, 3 * sizeof(float));
    }
    if (!lost_list) return FG_OK;
    char *copy = strdup(lost_list), *save = NULL;
    if (!copy) return FG_ENOMEM;
    for (char *n = strtok_r(copy, ",", &save); n; n = strtok_r(NULL, ",", &save)) {
        int k = fg_capture_find(n);
        if (k < 0) {
            fg_eerr_set(err, err_len, "db import: --lost: no marker '%s' in the capture layout", n);
            free(copy);
            return FG_EINVAL;
        }
        m->lost[k] = 1;
    }
    free(copy);
    return FG_OK;
}

int fg_eimport_main(int argc, char **argv, const fg_host *h, char *err, size_t err_len) {
    const char *dbp = NULL, *lost = NULL;
    double fps = 0;
    int first_take = argc, rc;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--db") == 0 && v) {
            dbp = v;
            i++;
        } else if (strcmp(a, "--lost") == 0 && v) {
            lost = v;
            i++;
        } else if (strcmp(a, "--fps") == 0 && v) {
            char *end;
            fps = strtod(v, &end);
            if (*end || !(fps >= 10 && fps <= 1000)) {
                fg_eerr_set(err, err_len, "db import: --fps: expected 10..1000, got '%s'", v);
                return FG_EINVAL;
            }
            i++;
        } else if (a[0] == '-' && a[1] == '-') {
            fg_eerr_set(err, err_len, "db import: unknown or incomplete option '%s'", a);
            return FG_EINVAL;
        } else {
            first_take = i;
            break;
        }
    }
    if (!dbp) {
        fg_eerr_set(err, err_len, "db import: --db FILE is required");
        return FG_EINVAL;
    }
    if (first_take >= argc) {
        fg_eerr_set(err, err_len, "db import: no takes (EMOTION:SENTENCE:MARKERS[:ALIGNMENT] ...)");
        return FG_EINVAL;
    }
    size_t nt = (size_t)(argc - first_take);
    take_spec *specs = calloc(nt, sizeof *specs);
    if (!specs) return FG_ENOMEM;
    fg_edb *db = NULL;
    fg_edb_markers m;
    memset(&m, 0, sizeof m);
    int created = 0, in_tx = 0;
    for (size_t i = 0; i < nt; i++)
        if ((rc = parse_spec(argv[first_take + (int)i], &specs[i], err, err_len))) goto done;
    struct stat sb;
    if (stat(dbp, &sb) != 0) {
        if ((rc = new_markers(lost, &m, err, err_len))) goto done;
        if (fps == 0) fps = 100;
        if ((rc = fg_edb_create(dbp, &db, err, err_len))) goto done;
        created = 1;
        if ((rc = fg_edb_begin(db, err, err_len))) goto done;
        in_tx = 1;
        char buf[32];
        snprintf(buf, sizeof buf, "%g", fps);
        if ((rc = fg_edb_set_meta(db, "fps", buf, err, err_len)) ||
            (rc = fg_edb_set_meta(db, "source", "imported", err, err_len)) ||
            (rc = fg_edb_put_markers(db, &m, err, err_len)))
            goto done;
    } else {
        if ((rc = fg_edb_open(dbp, 0, &db, err, err_len))) goto done;
        if ((rc = fg_edb_get_markers(db, &m, err, err_len))) goto done;
        char buf[32];
        if ((rc = fg_edb_get_meta(db, "fps", buf, sizeof buf, err, err_len))) goto done;
        char *end;
        double have = strtod(buf, &end);
        if (end == buf || *end || !(have >= 10 && have <= 1000)) {
            fg_eerr_set(err, err_len, "%s: bad fps '%s' in the database's meta (expected 10..1000)", dbp, buf);
            rc = FG_EINVAL;
            goto done;
        }
        if (fps != 0 && fabs(fps - have) > 1e-9) {
            fg_eerr_set(
                err, err_len,
                "%s: the database runs at %g fps; --fps %g differs (takes are resampled to the database's rate)", dbp,
                have, fps);
            rc = FG_EINVAL;
            goto done;
        }
        if (lost) {
            fg_eerr_set(err, err_len, "%s: --lost only applies when creating a database (its marker set is fixed)",
                        dbp);
            rc = FG_EINVAL;
            goto done;
        }
        fps = have;
        if ((rc = fg_edb_begin(db, err, err_len))) goto done;
        in_tx = 1;
        /* New takes make any earlier build stale. */
        if (fg_edb_is_built(db) && (rc = fg_edb_clear_processed(db, err, err_len))) goto done;
    }
    for (size_t i = 0; i < nt; i++) {
        if ((rc = import_take(db, &m, fps, &specs[i], h, err, err_len))) goto done;
        if (h && h->progress && h->progress(h, (double)(i + 1) / (double)nt)) {
            fg_eerr_set(err, err_len, "db import: cancelled");
            rc = FG_ECANCELED;
            goto done;
        }
    }
    rc = fg_edb_commit(db, err, err_len);
    in_tx = 0;
    if (!rc) printf("%s: imported %zu take(s); run 'facegraph db build %s' to process them\n", dbp, nt, dbp);
done:
    /* Out-of-memory paths set no message; the first one set wins. */
    if (rc == FG_ENOMEM) fg_eerr_set(err, err_len, "db import: out of memory");
    if (in_tx) fg_edb_rollback(db);
    fg_edb_close(db);
    if (rc && created) remove(dbp);
    for (size_t i = 0; i < nt; i++) free(specs[i].copy);
    free(specs);
    fg_edb_markers_free(&m);
    return rc;
}
