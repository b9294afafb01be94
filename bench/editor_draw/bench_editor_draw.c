/* bench_editor_draw: frames per second of the editor's window drawing a
 * 30-node graph (graphs/demo.json and 11 duplicated nodes, framed, every
 * wire on screen) at 1920×1080 with SDL's software renderer on one core,
 * against the 60 fps target and a baseline measured in the same run: the
 * same window with an empty canvas (panels, status line, clear and
 * present — what every frame costs with no graph).
 *
 * Each frame is fe_app_frame: events, the model's per-frame work, drawing
 * every layer and presenting.  The process pins itself to one CPU;
 * evaluation is off (it runs on its own thread in the editor).  Reported:
 * median frames per second over the runs, wall clock and thread CPU time.
 *
 * usage: bench_editor_draw DEMO_GRAPH PLUGIN_DIR [frames] [runs] [cpu] */
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET, setenv */
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../bench_stats.h"
#include "fe_app.h"
#include "fe_canvas.h"
#include "fe_doc.h"
#include "fe_files.h"
#include "fe_recovery.h"
#include "fe_selection.h"

static double clock_s(clockid_t id) {
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Frames per second of n frames, wall and CPU. */
static void time_frames(fe_app *app, int n, double *wall_fps, double *cpu_fps) {
    double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_THREAD_CPUTIME_ID);
    for (int i = 0; i < n; i++) fe_app_frame(app);
    double w = clock_s(CLOCK_MONOTONIC) - w0, c = clock_s(CLOCK_THREAD_CPUTIME_ID) - c0;
    *wall_fps = n / (w > 0 ? w : 1e-9);
    *cpu_fps = n / (c > 0 ? c : 1e-9);
}

/* demo.json's 19 nodes and 11 copies: 30 nodes. */
static void make_30_nodes(fe_app *app) {
    const char *ids[11];
    size_t n = 0;
    for (size_t i = 0; i < fe_doc_node_count(app->doc) && n < 11; i++) ids[n++] = fe_doc_node_id(app->doc, i);
    char *copies[11];
    for (size_t i = 0; i < n; i++) copies[i] = fg_strdup(ids[i]);
    fe_doc_duplicate(app->doc, (const char *const *)copies, n, NULL);
    for (size_t i = 0; i < n; i++) free(copies[i]);
    /* Put the copies below the originals so nothing overlaps. */
    for (size_t i = 19; i < fe_doc_node_count(app->doc); i++) {
        const char *id = fe_doc_node_id(app->doc, i);
        double x, y;
        if (fe_doc_node_pos(app->doc, id, &x, &y) == 0) fe_doc_set_node_pos(app->doc, id, x, y + 1400);
    }
    fe_canvas_frame_all(app);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s DEMO_GRAPH PLUGIN_DIR [frames] [runs] [cpu]\n", argv[0]);
        return 2;
    }
    int frames = argc > 3 ? atoi(argv[3]) : 120, runs = argc > 4 ? atoi(argv[4]) : 5,
        cpu = argc > 5 ? atoi(argv[5]) : 0;
    if (frames < 1) frames = 1;
    if (runs < 1) runs = 1;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) perror("sched_setaffinity (timing on any core)");
    setenv("SDL_VIDEODRIVER", "offscreen", 0);
    setenv("SDL_RENDER_DRIVER", "software", 1);
    /* Else SDL backs the window surface with an OpenGL texture (Mesa's
     * llvmpipe here): the software renderer's frames would go through GL. */
    setenv("SDL_FRAMEBUFFER_ACCELERATION", "0", 1);
    setenv("SDL_AUDIODRIVER", "dummy", 0);
    setenv("FACEGRAPH_PLUGIN_PATH", argv[2], 1);
    /* The graph is loaded as an untitled document, so its autosave goes to
     * a temporary state folder, not beside the source tree's graph. */
    char state[] = "/tmp/bench_editor_draw.XXXXXX";
    if (!mkdtemp(state)) {
        perror("mkdtemp");
        return 1;
    }
    setenv("XDG_STATE_HOME", state, 1);
    char *args[] = {"facegraph-editor", "--size", "1920x1080", "--no-eval", "--hidden", NULL};
    char err[512];
    fe_app *app = fe_app_new(5, args, err, sizeof err);
    if (!app) {
        fprintf(stderr, "bench_editor_draw: %s\n", err);
        return 1;
    }
    FILE *in = fopen(argv[1], "rb");
    char text[1 << 16];
    size_t len = in ? fread(text, 1, sizeof text - 1, in) : 0;
    if (in) fclose(in);
    text[len] = 0;
    fg_diags d = {0};
    if (!len || fe_doc_set_text(app->doc, text, &d) != 0) {
        fprintf(stderr, "bench_editor_draw: cannot load %s\n", argv[1]);
        return 1;
    }
    fg_diags_free(&d);
    if (!fe_doc_has_positions(app->doc)) fe_doc_auto_layout(app->doc);
    make_30_nodes(app);
    size_t nodes = fe_doc_node_count(app->doc), wires = fe_doc_wire_count(app->doc);
    char *graph_text = fe_doc_text(app->doc);
    fe_doc *graph = app->doc;
    fe_doc *empty = fe_doc_new(app->reg);

    double *g_wall = calloc((size_t)runs, sizeof(double)), *g_cpu = calloc((size_t)runs, sizeof(double));
    double *e_wall = calloc((size_t)runs, sizeof(double)), *e_cpu = calloc((size_t)runs, sizeof(double));
    for (int r = 0; r < runs; r++) {
        /* Swap documents under the same window: same panels, same size. */
        app->doc = empty;
        fe_selection_clear(app->selection);
        fe_app_frame(app);
        time_frames(app, frames, &e_wall[r], &e_cpu[r]);
        app->doc = graph;
        fe_app_frame(app);
        time_frames(app, frames, &g_wall[r], &g_cpu[r]);
    }
    double gw = bench_median(g_wall, (size_t)runs), gc = bench_median(g_cpu, (size_t)runs);
    double ew = bench_median(e_wall, (size_t)runs), ec = bench_median(e_cpu, (size_t)runs);
    SDL_RendererInfo info = {0};
    SDL_GetRendererInfo(app->renderer, &info);
    printf("editor draw, %dx%d, %s renderer, one core, %d frames x %d runs (medians)\n", app->width, app->height,
           info.name ? info.name : "?", frames, runs);
    printf("  %zu nodes, %zu wires: %7.1f fps wall, %7.1f fps cpu   (target >= 60)\n", nodes, wires, gw, gc);
    printf("  empty canvas baseline: %7.1f fps wall, %7.1f fps cpu\n", ew, ec);
    printf("  graph frame / empty frame: %.2fx the time (cpu)\n", ec / gc);
    app->doc = graph;
    fe_recovery_quit(app->recovery, graph);
    fe_doc_free(empty);
    free(graph_text);
    free(g_wall);
    free(g_cpu);
    free(e_wall);
    free(e_cpu);
    fe_app_free(app);
    char sub[sizeof state + 16];
    snprintf(sub, sizeof sub, "%s/facegraph", state);
    rmdir(sub);
    rmdir(state);
    return 0;
}
