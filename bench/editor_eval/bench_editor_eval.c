/* bench_editor_eval — the editor's re-evaluation after one intensity key.
 *
 * The demo graph with a ~10 s line (three regions).  After the first
 * evaluation, each run moves one key of one region's intensity curve and
 * times, in the editor's evaluator (fe_eval, disk cache as the runner's):
 *   (a) submit → the frame under the playhead drawn (lib/raster, the
 *       preview's size), target < 100 ms;
 *   (b) submit → the whole clip re-evaluated, target < ½ of
 *   the baseline: a fresh `facegraph run GRAPH --no-cache` of the same
 * graph, measured in the same run (and, for reference, the same run with
 * the file writers skipped, which is what the editor evaluates).
 *
 * Run: build/bin/bench_editor_eval [--runs N] [--base-runs N]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../bench_stats.h"
#include <cjson/cJSON.h>

#include "fe_eval.h"
#include "fg_raster.h"

#define LINE                                                                                      \
    "Well, I really did not expect to see you here today, after all these years away from home, " \
    "but it is wonderful to see you again, my old friend."
#define PREVIEW_W 640
#define PREVIEW_H 360

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static char *read_text(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* The demo graph with the long line and lower_left_curve's second key at v. */
static char *graph_with_key(const cJSON *demo, double v) {
    cJSON *g = cJSON_Duplicate(demo, 1);
    cJSON *nodes = cJSON_GetObjectItem(g, "nodes");
    cJSON *speech = cJSON_GetObjectItem(cJSON_GetObjectItem(nodes, "speech"), "params");
    cJSON_ReplaceItemInObject(speech, "text", cJSON_CreateString(LINE));
    cJSON *curve =
        cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(nodes, "lower_left_curve"), "params"), "curve");
    cJSON *key = cJSON_GetArrayItem(cJSON_GetObjectItem(curve, "keys"), 1);
    cJSON_ReplaceItemInArray(key, 1, cJSON_CreateNumber(v));
    char *text = cJSON_Print(g);
    cJSON_Delete(g);
    return text;
}

/* Draw the frame under the playhead of r as the preview does; 0 or -1. */
static int draw_playhead(const fe_eval_result *r, fg_raster *ras, float *pos, uint8_t *rgb, double *raster_ms) {
    const fe_preview_data *pv = &r->preview;
    if (!pv->mesh || !pv->motion) return -1;
    double t0 = now_ms();
    size_t f = (size_t)(r->playhead * pv->motion->fps);
    if (f >= pv->motion->frames) f = pv->motion->frames - 1;
    char err[256];
    if (fg_raster_set_mesh(ras, pv->mesh)) return -1;
    if (fg_raster_eval_motion(pv->motion, pv->mesh->positions, pv->mesh->vertex_count, f, pos, err, sizeof err))
        return -1;
    fg_camera cam = fg_camera_default();
    if (fg_raster_draw(ras, pos, &cam, rgb)) return -1;
    *raster_ms = now_ms() - t0;
    return 0;
}

/* Largest vertex distance (mm) between the first look's frame under the
 * playhead and the whole clip's. */
static double frame_difference(const fe_eval_result *look, const fe_eval_result *full) {
    const fe_preview_data *a = &look->preview, *b = &full->preview;
    if (!a->mesh || !a->motion || !b->mesh || !b->motion) return -1;
    size_t V = b->mesh->vertex_count;
    float *pa = malloc(V * 3 * sizeof *pa), *pb = malloc(V * 3 * sizeof *pb);
    char err[256];
    size_t fa = (size_t)llround(look->playhead * a->motion->fps), fb = (size_t)llround(full->playhead * b->motion->fps);
    double worst = -1;
    if (pa && pb && fa < a->motion->frames && fb < b->motion->frames &&
        !fg_raster_eval_motion(a->motion, a->mesh->positions, V, fa, pa, err, sizeof err) &&
        !fg_raster_eval_motion(b->motion, b->mesh->positions, V, fb, pb, err, sizeof err)) {
        worst = 0;
        for (size_t v = 0; v < V; v++) {
            double dx = pa[3 * v] - pb[3 * v], dy = pa[3 * v + 1] - pb[3 * v + 1], dz = pa[3 * v + 2] - pb[3 * v + 2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (d > worst) worst = d;
        }
        worst /= b->mesh->mesh_scale > 0 ? b->mesh->mesh_scale : 1;
    }
    free(pa);
    free(pb);
    return worst;
}

static double run_process(const char *cmd) {
    double t0 = now_ms();
    int rc = system(cmd);
    double ms = now_ms() - t0;
    if (rc) fprintf(stderr, "bench_editor_eval: `%s` failed (%d)\n", cmd, rc);
    return rc ? -1 : ms;
}

int main(int argc, char **argv) {
    int runs = 9, base_runs = 3;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--runs")) runs = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--base-runs")) base_runs = atoi(argv[i + 1]);
    }
    if (runs < 1 || base_runs < 1) return 2;
    char runner[4096];
    if (!bench_runner_beside_self(runner, sizeof runner)) return 1;
    char *demo_text = read_text(FG_BENCH_DEMO);
    cJSON *demo = demo_text ? cJSON_Parse(demo_text) : NULL;
    if (!demo) {
        fprintf(stderr, "bench_editor_eval: cannot read %s\n", FG_BENCH_DEMO);
        return 1;
    }
    char dir[] = "/tmp/bench_editor_eval.XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char graph_path[4200], cmd[9000];
    snprintf(graph_path, sizeof graph_path, "%s/demo10.json", dir);
    char *text = graph_with_key(demo, 1.0);
    FILE *f = fopen(graph_path, "w");
    if (!f) return 1;
    fputs(text, f);
    fclose(f);

    fg_registry *reg = fg_registry_new();
    fg_registry_load_default(reg);
    fe_eval *ev = fe_eval_new(reg, NULL);
    fe_eval_submit(ev, text, dir, 1, 4.0);
    free(text);
    fe_eval_result *r = fe_eval_wait(ev, 1, 300000);
    if (!r || !r->ok) {
        fprintf(stderr, "bench_editor_eval: the first evaluation failed\n");
        if (r) fg_diags_print(&r->diags, stderr);
        return 1;
    }
    double clip = r->preview.duration;
    size_t frames = r->preview.motion ? r->preview.motion->frames : 0;
    fe_eval_result_release(r);

    fg_raster *ras = fg_raster_create(PREVIEW_W, PREVIEW_H, NULL, NULL, 0);
    float *pos = NULL;
    uint8_t *rgb = malloc((size_t)PREVIEW_W * PREVIEW_H * 3);
    double *a = calloc((size_t)runs, sizeof *a), *b = calloc((size_t)runs, sizeof *b);
    double *deform = calloc((size_t)runs, sizeof *deform), *raster = calloc((size_t)runs, sizeof *raster);
    double *nodes = calloc((size_t)runs, sizeof *nodes), *firsts = calloc((size_t)runs, sizeof *firsts);
    unsigned salt = (unsigned)time(NULL);
    double max_diff = 0;
    int looks = 0;
    for (int i = 0; i < runs; i++) {
        /* A value no earlier run left in the disk cache. */
        double v = 0.5 + (double)((salt + (unsigned)i * 7919u) % 100000u) / 250000.0;
        text = graph_with_key(demo, v);
        double t0 = now_ms();
        fe_eval_submit(ev, text, dir, (uint64_t)i + 2, 4.0);
        free(text);
        /* Take the first look as the preview would (poll), then the clip. */
        fe_eval_result *look = NULL;
        r = NULL;
        while (!r && now_ms() - t0 < 60000) {
            fe_eval_result *got = fe_eval_poll(ev);
            if (got && got->partial && !look) look = got;
            else if (got && !got->partial && got->revision == (uint64_t)i + 2) r = got;
            else fe_eval_result_release(got);
            if (!r) {
                struct timespec ts = {0, 1000000L};
                nanosleep(&ts, NULL);
            }
        }
        if (!r || !r->ok) return 1;
        if (look) {
            double diff = frame_difference(look, r);
            if (diff > max_diff) max_diff = diff;
            looks++;
        }
        fe_eval_result_release(look);
        b[i] = now_ms() - t0;
        double first = r->first_frame_ms;
        if (!pos) pos = malloc(r->preview.mesh->vertex_count * 3 * sizeof *pos);
        if (draw_playhead(r, ras, pos, rgb, &raster[i])) return 1;
        /* The first look at 25 fps came at `first`; drawing a frame costs
         * the same at any rate. */
        a[i] = first + raster[i];
        firsts[i] = first;
        const fe_node_result *d = fe_eval_result_node(r, "deform");
        deform[i] = d ? d->ms : 0;
        for (size_t k = 0; k < r->node_count; k++) nodes[i] += r->nodes[k].ms;
        fe_eval_result_release(r);
    }

    /* The baselines: fresh processes. */
    double *base = calloc((size_t)base_runs, sizeof *base), *base_nw = calloc((size_t)base_runs, sizeof *base_nw);
    for (int i = 0; i < base_runs; i++) {
        snprintf(cmd, sizeof cmd, "'%s' run --quiet --no-cache '%s' --out '%s/out' > /dev/null 2>&1", runner,
                 graph_path, dir);
        base[i] = run_process(cmd);
        snprintf(cmd, sizeof cmd,
                 "'%s' run --quiet --no-cache '%s' --out '%s/out' --skip video --skip gltf --skip regions"
                 " --skip cues --skip wav > /dev/null 2>&1",
                 runner, graph_path, dir);
        base_nw[i] = run_process(cmd);
        if (base[i] < 0 || base_nw[i] < 0) return 1;
    }
    double ma = bench_median(a, (size_t)runs), mb = bench_median(b, (size_t)runs);
    double md = bench_median(deform, (size_t)runs), mr = bench_median(raster, (size_t)runs);
    double mn = bench_median(nodes, (size_t)runs), mf = bench_median(firsts, (size_t)runs);
    double mbase = bench_median(base, (size_t)base_runs), mbase_nw = bench_median(base_nw, (size_t)base_runs);
    printf("editor re-evaluation after one intensity key: demo graph, %.2f s line, %zu frames, 3 regions\n", clip,
           frames);
    printf("  medians of %d runs (baseline: %d fresh runs)\n", runs, base_runs);
    printf("  (a) submit -> playhead frame drawn   %8.1f ms   target < 100 ms   %s\n", ma, ma < 100 ? "ok" : "MISSED");
    printf("      of which: the first look at 25 fps %.1f ms, one %dx%d frame %.1f ms\n", mf, PREVIEW_W, PREVIEW_H, mr);
    printf("      the first look's face at the playhead vs the whole clip's: at most %.3f mm apart (%d looks)\n",
           max_diff, looks);
    printf("  (b) submit -> whole clip evaluated   %8.1f ms\n", mb);
    printf("      of which: the first look %.1f, nodes at 100 fps %.1f (deform %.1f, with its disk-cache write),"
           " copy-out %.1f ms\n",
           mf, mn, md, mb - mn - mf);
    printf("  baseline: fresh `facegraph run --no-cache`  %8.1f ms   ratio (b)/baseline %.3f   target < 0.5   %s\n",
           mbase, mb / mbase, mb / mbase < 0.5 ? "ok" : "MISSED");
    printf("  reference: the same without the file writers %8.1f ms   ratio (b)/that %.3f\n", mbase_nw, mb / mbase_nw);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd)) return 1;
    fe_eval_free(ev);
    fg_registry_free(reg);
    fg_raster_destroy(ras);
    free(pos);
    free(rgb);
    free(a), free(b), free(deform), free(raster), free(nodes), free(firsts), free(base), free(base_nw);
    cJSON_Delete(demo);
    free(demo_text);
    return 0;
}
