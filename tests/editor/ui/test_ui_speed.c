/* A canvas-like frame at 1920x1080 with SDL's software renderer: 30 node
 * boxes with shadows, titles, port dots and labels, 40 Bézier wires and a
 * side panel of widgets, at three zooms.  Prints the median frame time;
 * fails when the CPU median is above LIMIT_MS (0: no limit).
 * Usage: test_ui_speed LIMIT_MS */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include "ui_harness.h"

enum { NODES = 30, WIRES = 40, FRAMES = 40 };

typedef struct scene {
    float zoom;
    float panel_x, panel_w, height;
    double gain;
    bool loop;
    char name[64];
} scene;

static void node_pos(int i, float zoom, float *x, float *y) {
    *x = 40 + (float)(i % 6) * 240 * zoom;
    *y = 40 + (float)(i / 6) * 200 * zoom;
}

static void scene_frame(fe_ui *ui, void *ctx) {
    scene *s = ctx;
    float z = s->zoom;
    int title_px = (int)lroundf(13 * z), label_px = (int)lroundf(11 * z);
    fe_color wire = fe_rgba(200, 200, 120, 255), box = fe_rgba(58, 58, 62, 255);
    fe_color header = fe_rgba(70, 100, 150, 255), text = fe_rgba(230, 230, 230, 255);
    for (int w = 0; w < WIRES; w++) {
        float x0, y0, x1, y1;
        node_pos(w % NODES, z, &x0, &y0);
        node_pos((w * 7 + 3) % NODES, z, &x1, &y1);
        x0 += 180 * z;
        y0 += 50 * z;
        y1 += 70 * z;
        float dx = fmaxf(60 * z, fabsf(x1 - x0) * 0.5f);
        fe_draw_bezier(ui, x0, y0, x0 + dx, y0, x1 - dx, y1, x1, y1, 2.5f * z, wire);
    }
    for (int i = 0; i < NODES; i++) {
        float x, y;
        node_pos(i, z, &x, &y);
        fe_rect r = {x, y, 180 * z, 140 * z};
        fe_draw_drop_shadow(ui, r, 6 * z, 3, 4, fe_rgba(0, 0, 0, 80));
        fe_draw_rounded_rect(ui, r, 6 * z, box);
        fe_draw_rounded_rect(ui, fe_rect_make(r.x, r.y, r.w, 24 * z), 6 * z, header);
        fe_draw_text(ui, r.x + 8 * z, r.y + 4 * z, title_px, "fg.intensity.curve", text);
        for (int p = 0; p < 4; p++) {
            float py = r.y + (44 + 24 * (float)p) * z;
            fe_draw_circle(ui, r.x, py, 5 * z, fe_rgba(120, 200, 120, 255));
            fe_draw_circle(ui, r.x + r.w, py, 5 * z, fe_rgba(200, 150, 90, 255));
            fe_draw_text(ui, r.x + 10 * z, py - 7 * z, label_px, p % 2 ? "weights" : "Grüße", text);
        }
        fe_draw_text_mono(ui, r.x + 8 * z, r.y + r.h - 18 * z, label_px, "12.5 ms", text);
        if (i == 4) fe_draw_rounded_rect_outline(ui, r, 6 * z, 2, fe_rgba(255, 180, 60, 255));
    }
    fe_ui_panel_begin(ui, "params", fe_rect_make(s->panel_x, 0, s->panel_w, s->height), 0);
    fe_ui_heading(ui, "Parameters");
    for (int i = 0; i < 12; i++) {
        fe_ui_push_id_int(ui, i);
        fe_ui_width w[2] = {fe_ui_fixed(110), fe_ui_fill()};
        fe_ui_row(ui, 2, w, 0);
        fe_ui_label(ui, "Gain");
        fe_ui_slider(ui, "##gain", &s->gain, 0, 10, "%.2f");
        fe_ui_label(ui, "Loop");
        fe_ui_checkbox(ui, "##loop", &s->loop);
        fe_ui_label(ui, "Name");
        fe_ui_text_field(ui, "##name", s->name, sizeof s->name);
        fe_ui_pop_id(ui);
    }
    fe_ui_panel_end(ui);
}

static int compare_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* CPU time of this thread: the machine is shared, so wall time would
 * count the other processes' turns too. */
static double thread_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1000.0 + (double)t.tv_nsec / 1e6;
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof v[0], compare_double);
    return v[n / 2];
}

/* Median CPU and wall milliseconds of a frame (events, draw, render,
 * present). */
static void time_frames(ui_harness *h, scene *s, double *cpu_ms, double *wall_ms) {
    double cpu[FRAMES], wall[FRAMES];
    for (int i = 0; i < 3; i++) /* warm the glyph atlas */
        harness_frame(h, scene_frame, s);
    for (int i = 0; i < FRAMES; i++) {
        double c0 = thread_ms();
        Uint64 t0 = SDL_GetPerformanceCounter();
        harness_frame(h, scene_frame, s);
        harness_present(h);
        Uint64 t1 = SDL_GetPerformanceCounter();
        cpu[i] = thread_ms() - c0;
        wall[i] = (double)(t1 - t0) * 1000.0 / (double)SDL_GetPerformanceFrequency();
    }
    *cpu_ms = median(cpu, FRAMES);
    *wall_ms = median(wall, FRAMES);
}

/* Runs the scene at one window size and UI scale; returns the worst CPU
 * median over the zooms, or -1 when the window cannot be made. */
static double run_size(int width, int height, float scale, const float *zooms, int nzooms, bool antialias) {
    ui_harness h;
    if (!harness_open(&h, width, height)) {
        harness_close(&h);
        return -1;
    }
    fe_ui_set_scale(h.ui, scale);
    fe_draw_set_antialias(h.ui, antialias);
    scene s = {.gain = 3, .loop = true};
    s.panel_w = 400 * scale;
    s.panel_x = (float)width - s.panel_w;
    s.height = (float)height;
    snprintf(s.name, sizeof s.name, "jaw");
    double worst = 0;
    for (int i = 0; i < nzooms; i++) {
        s.zoom = zooms[i];
        double cpu, wall;
        time_frames(&h, &s, &cpu, &wall);
        printf("%dx%d, scale %.0f, zoom %.1f%s: median %.2f ms CPU, %.2f ms wall per frame "
               "(%d nodes, %d wires, software renderer)\n",
               width, height, scale, zooms[i], antialias ? ", antialiased" : "", cpu, wall, NODES, WIRES);
        worst = fmax(worst, cpu);
    }
    const char *shot = getenv("FE_UI_SCREENSHOT");
    if (shot && width == 1920 && !antialias) {
        s.zoom = 1;
        harness_frame(&h, scene_frame, &s);
        harness_screenshot(&h, shot);
    }
    harness_close(&h);
    return worst;
}

int main(int argc, char **argv) {
    double limit = argc > 1 ? atof(argv[1]) : 0;
    const float zooms[] = {1.0f, 0.6f, 1.7f};
    double full_hd = run_size(1920, 1080, 1, zooms, 3, false);
    run_size(1920, 1080, 1, zooms, 1, true); /* what antialiased wires cost */
    /* A 4K screen at scale 2: the same graph, twice the pixels each way. */
    const float zooms_4k[] = {2.0f};
    double uhd = run_size(3840, 2160, 2, zooms_4k, 1, false);
    if (full_hd < 0 || uhd < 0) return 1;
    if (limit > 0 && full_hd > limit) {
        fprintf(stderr, "editor.ui.draw_speed: median %.2f ms at 1920x1080 is over %.1f ms\n", full_hd, limit);
        return 1;
    }
    return 0;
}
