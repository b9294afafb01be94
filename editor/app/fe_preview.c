/* fe_preview — see fe_preview.h. */
#include "fe_preview.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fe_app.h"
#include "fe_eval.h"
#include "fe_ui.h"
#include "fg_audio_clock.h"
#include "fg_pose.h"
#include "fg_raster.h"

struct fe_preview {
    int max_w, max_h;
    fe_eval_result *shown; /* retained                                  */
    double playhead;       /* seconds, while paused                     */
    int playing, loop;
    fg_audio_clock *clock;       /* while playing (or paused after playing)   */
    const fg_audio *clock_audio; /* the samples the clock borrows           */
    fe_eval_result *clock_owner; /* retained: the result those samples are in */
    /* The picture: rendered when the frame, the result or the size change. */
    fg_raster *raster;
    const fg_mesh *raster_mesh;
    float *pos;
    size_t pos_cap;
    uint8_t *rgb, *rgba;
    int img_w, img_h;
    fe_image *image;
    const fe_eval_result *drawn_result;
    long drawn_frame;
    int scrubbing;
};

fe_preview *fe_preview_new(int max_width, int max_height) {
    fe_preview *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->max_w = max_width > 0 ? max_width : 1280;
    p->max_h = max_height > 0 ? max_height : 720;
    p->drawn_frame = -1;
    return p;
}

static void close_clock(fe_preview *p) {
    fg_audio_clock_free(p->clock);
    p->clock = NULL;
    p->clock_audio = NULL;
    fe_eval_result_release(p->clock_owner);
    p->clock_owner = NULL;
}

/* 1 if two clips sound the same (an edit of the face keeps the audio:
 * the clock plays on without a gap). */
static int same_audio(const fg_audio *a, const fg_audio *b) {
    if (a == b) return 1;
    if (!a || !b || a->count != b->count || a->sample_rate != b->sample_rate) return 0;
    return a->count == 0 || memcmp(a->samples, b->samples, a->count * sizeof *a->samples) == 0;
}

void fe_preview_free(fe_preview *p) {
    if (!p) return;
    close_clock(p);
    fe_eval_result_release(p->shown);
    fg_raster_destroy(p->raster);
    free(p->pos);
    free(p->rgb);
    free(p->rgba);
    fe_image_free(p->image);
    free(p);
}

static const fe_preview_data *data_of(const fe_preview *p) { return p->shown ? &p->shown->preview : NULL; }

static double duration_of(const fe_preview *p) {
    const fe_preview_data *d = data_of(p);
    return d ? d->duration : 0;
}

static double fps_of(const fe_preview *p) {
    const fe_preview_data *d = data_of(p);
    return d && d->fps > 0 ? d->fps : 100;
}

double fe_preview_playhead(const fe_preview *p) {
    if (p->playing && p->clock) return fg_audio_clock_now(p->clock, NULL);
    return p->playhead;
}

/* Keep the clock on the shown result's audio (a new clip's samples need a
 * new device feed), at the same time and play state. */
static void sync_clock(fe_preview *p) {
    const fe_preview_data *d = data_of(p);
    const fg_audio *au = d ? d->audio : NULL;
    if (p->clock && same_audio(p->clock_audio, au) && fabs(fg_audio_clock_duration(p->clock) - duration_of(p)) < 1e-9)
        return;
    double t = fe_preview_playhead(p);
    close_clock(p);
    if (!p->playing) return; /* opened on the next play */
    p->clock = fg_audio_clock_new(au, duration_of(p), p->loop, NULL, 0);
    p->clock_audio = au;
    p->clock_owner = p->shown;
    fe_eval_result_retain(p->clock_owner);
    if (!p->clock) {
        p->playing = 0;
        return;
    }
    fg_audio_clock_seek(p->clock, t);
    fg_audio_clock_play(p->clock, 1);
}

void fe_preview_set_result(fe_preview *p, fe_eval_result *r) {
    if (r == p->shown) return;
    double t = fe_preview_playhead(p);
    fe_eval_result_retain(r);
    fe_eval_result *old = p->shown;
    p->shown = r;
    p->playhead = t;
    sync_clock(p); /* before the old result (and its samples) go */
    fe_eval_result_release(old);
    p->drawn_result = NULL;
}

void fe_preview_seek(fe_preview *p, double seconds) {
    double d = duration_of(p);
    if (seconds > d) seconds = d;
    if (seconds < 0) seconds = 0;
    p->playhead = seconds;
    if (p->clock) fg_audio_clock_seek(p->clock, seconds);
}

void fe_preview_toggle_play(fe_preview *p) {
    if (p->playing) {
        p->playhead = fe_preview_playhead(p);
        p->playing = 0;
        if (p->clock) fg_audio_clock_play(p->clock, 0);
        return;
    }
    if (!p->shown) return;
    double d = duration_of(p);
    if (p->playhead >= d - 0.5 / fps_of(p)) p->playhead = 0; /* play again from the start */
    p->playing = 1;
    sync_clock(p);
    if (p->clock) {
        fg_audio_clock_seek(p->clock, p->playhead);
        fg_audio_clock_play(p->clock, 1);
    }
}

int fe_preview_playing(const fe_preview *p) { return p->playing; }

void fe_preview_set_loop(fe_preview *p, int loop) {
    p->loop = loop != 0;
    if (p->clock) fg_audio_clock_set_loop(p->clock, p->loop);
}

int fe_preview_loop(const fe_preview *p) { return p->loop; }

long fe_preview_frame(const fe_preview *p) {
    const fe_preview_data *d = data_of(p);
    if (!d || !d->motion || !d->motion->frames) return 0;
    double f = floor(fe_preview_playhead(p) * d->motion->fps + 1e-9);
    if (f < 0) f = 0;
    if (f > (double)(d->motion->frames - 1)) f = (double)(d->motion->frames - 1);
    return (long)f;
}

void fe_preview_step(fe_preview *p, int frames) {
    if (p->playing) fe_preview_toggle_play(p);
    double fps = fps_of(p);
    long f = fe_preview_frame(p) + frames;
    if (f < 0) f = 0;
    fe_preview_seek(p, ((double)f + 0.5) / fps); /* the middle of the frame */
}

/* At the end of the clip: loop, or stop there. */
static void follow_end(fe_preview *p) {
    if (!p->playing) return;
    double t = fe_preview_playhead(p), d = duration_of(p);
    if (t < d - 1e-9) return;
    if (p->loop) fe_preview_seek(p, 0);
    else {
        fe_preview_toggle_play(p);
        p->playhead = d;
    }
}

/* ---- the picture ----------------------------------------------------- */

int fe_preview_render(fe_preview *p, int width, int height, uint8_t *rgb) {
    const fe_preview_data *d = data_of(p);
    if (!d || !d->mesh || width < 1 || height < 1) return -1;
    if (!p->raster || fg_raster_width(p->raster) != width || fg_raster_height(p->raster) != height) {
        fg_raster_destroy(p->raster);
        p->raster = fg_raster_create(width, height, NULL, NULL, 0);
        p->raster_mesh = NULL;
        if (!p->raster) return -1;
    }
    if (p->raster_mesh != d->mesh) {
        if (fg_raster_set_mesh(p->raster, d->mesh)) return -1;
        p->raster_mesh = d->mesh;
    }
    size_t V = d->mesh->vertex_count;
    if (p->pos_cap < V * 3) {
        float *n = realloc(p->pos, V * 3 * sizeof *n);
        if (!n) return -1;
        p->pos = n;
        p->pos_cap = V * 3;
    }
    size_t f = (size_t)fe_preview_frame(p);
    char err[256];
    if (fg_raster_eval_motion(d->motion, d->mesh->positions, V, f, p->pos, err, sizeof err)) return -1;
    fg_pose_channels ch;
    if (d->pose && d->motion && fg_pose_check(d->pose, d->motion->fps, &ch, err, sizeof err) == FG_OK)
        fg_pose_apply(d->pose, &ch, f, p->pos, V);
    fg_camera cam = fg_camera_default();
    return fg_raster_draw(p->raster, p->pos, &cam, rgb) == FG_OK ? 0 : -1;
}

/* The picture for a w × h area, rendered when anything it shows changed. */
static void update_image(fe_preview *p, fe_ui *ui, int w, int h) {
    if (w > p->max_w) w = p->max_w;
    if (h > p->max_h) h = p->max_h;
    if (w < 8 || h < 8 || !data_of(p) || !data_of(p)->mesh) return;
    long f = fe_preview_frame(p);
    if (p->image && p->img_w == w && p->img_h == h && p->drawn_result == p->shown && p->drawn_frame == f) return;
    if (p->img_w != w || p->img_h != h || !p->image) {
        fe_image_free(p->image);
        free(p->rgb);
        free(p->rgba);
        p->image = fe_image_new(ui, w, h);
        p->rgb = malloc((size_t)w * h * 3);
        p->rgba = malloc((size_t)w * h * 4);
        p->img_w = w;
        p->img_h = h;
        if (!p->image || !p->rgb || !p->rgba) return;
    }
    if (fe_preview_render(p, w, h, p->rgb)) return;
    for (size_t i = 0; i < (size_t)w * h; i++) {
        p->rgba[4 * i] = p->rgb[3 * i];
        p->rgba[4 * i + 1] = p->rgb[3 * i + 1];
        p->rgba[4 * i + 2] = p->rgb[3 * i + 2];
        p->rgba[4 * i + 3] = 255;
    }
    fe_image_update(p->image, p->rgba, w, h, w * 4);
    p->drawn_result = p->shown;
    p->drawn_frame = f;
}

/* ---- the ruler ------------------------------------------------------- */

static const fe_color region_colors[] = {{230, 120, 90, 255}, {110, 190, 110, 255}, {100, 150, 230, 255},
                                         {220, 190, 80, 255}, {190, 110, 210, 255}, {90, 200, 200, 255}};

/* The n-th word (0-based) of text into out. */
static void nth_word(const char *text, int n, char *out, size_t size) {
    out[0] = 0;
    if (!text || n < 0) return;
    const char *s = text;
    for (int i = 0; *s; i++) {
        while (*s == ' ' || *s == '\t' || *s == '\n') s++;
        const char *e = s;
        while (*e && *e != ' ' && *e != '\t' && *e != '\n') e++;
        if (i == n) {
            size_t len = (size_t)(e - s) < size - 1 ? (size_t)(e - s) : size - 1;
            memcpy(out, s, len);
            out[len] = 0;
            return;
        }
        s = e;
    }
}

static void draw_ruler(fe_preview *p, fe_ui *ui, fe_rect r, float s) {
    const fe_preview_data *d = data_of(p);
    double dur = duration_of(p);
    fe_draw_rect(ui, r, fe_rgba(24, 25, 29, 255));
    if (!d || dur <= 0) return;
    int px = (int)(11 * s);
    float row = 16 * s;
    fe_draw_push_clip(ui, r);
    /* Phonemes and words. */
    if (d->phonemes) {
        const fg_phonemes *ph = d->phonemes;
        int word = -1;
        double word_start = 0;
        for (size_t i = 0; i <= ph->count; i++) {
            const fg_phoneme *it = i < ph->count ? &ph->items[i] : NULL;
            if (it && it->symbol && it->symbol[0]) {
                float x0 = r.x + (float)(it->start / dur) * r.w, x1 = r.x + (float)(it->end / dur) * r.w;
                fe_draw_line(ui, x0, r.y, x0, r.y + row, 1, fe_rgba(60, 62, 70, 255));
                if (x1 - x0 > fe_text_width(ui, px, it->symbol) + 2)
                    fe_draw_text(ui, x0 + 2, r.y + 1, px, it->symbol, fe_rgba(170, 174, 184, 255));
            }
            int w = it ? it->word : -1;
            if (w != word) {
                if (word >= 0 && i > 0) {
                    char text[64];
                    nth_word(ph->text, word, text, sizeof text);
                    float x0 = r.x + (float)(word_start / dur) * r.w;
                    float x1 = r.x + (float)(ph->items[i - 1].end / dur) * r.w;
                    fe_draw_rect(ui, fe_rect_make(x0, r.y + row + 1, x1 - x0 - 1, row - 2), fe_rgba(44, 48, 60, 255));
                    if (text[0] && x1 - x0 > fe_text_width(ui, px, text) + 2)
                        fe_draw_text(ui, x0 + 2, r.y + row + 1, px, text, fe_rgba(200, 204, 214, 255));
                }
                word = w;
                word_start = it ? it->start : 0;
            }
        }
    }
    /* Each region's intensity as a small curve. */
    float cy = r.y + 2 * row + 2, ch = r.h - 2 * row - 4;
    for (size_t k = 0; k < d->region_count && ch > 4; k++) {
        const fe_region_track *t = &d->regions[k];
        fe_color c = region_colors[k % (sizeof region_colors / sizeof *region_colors)];
        float pts[2 * 256];
        int n = 0;
        for (int i = 0; i < 256 && t->frames; i++) {
            size_t f = (size_t)((double)i / 255.0 * (double)(t->frames - 1));
            double time = t->fps > 0 ? (double)f / t->fps : 0;
            pts[2 * n] = r.x + (float)(time / dur) * r.w;
            float v = t->values[f] < 0 ? 0 : t->values[f] > 1.5f ? 1.5f : t->values[f];
            pts[2 * n + 1] = cy + ch - v / 1.5f * ch;
            n++;
        }
        if (n > 1) fe_draw_polyline(ui, pts, n, 1.5f * s, c);
        fe_draw_text(ui, r.x + r.w - fe_text_width(ui, px, t->region) - 4, cy + (float)k * (px + 2), px, t->region, c);
    }
    /* The playhead. */
    float x = r.x + (float)(fe_preview_playhead(p) / dur) * r.w;
    fe_draw_line(ui, x, r.y, x, r.y + r.h, 2 * s, fe_rgba(240, 90, 80, 255));
    fe_draw_pop_clip(ui);
}

/* ---- the panel ------------------------------------------------------- */

static void transport(fe_preview *p, fe_ui *ui, fe_rect r, float s) {
    fe_ui_panel_begin(ui, "preview.transport", r, 0);
    fe_ui_width w[5] = {fe_ui_fixed(60), fe_ui_fixed(34), fe_ui_fixed(34), fe_ui_fixed(70), fe_ui_fill()};
    fe_ui_row(ui, 5, w, 24);
    if (fe_ui_button(ui, p->playing ? "Pause" : "Play")) fe_preview_toggle_play(p);
    if (fe_ui_button(ui, "<")) fe_preview_step(p, -1);
    if (fe_ui_button(ui, ">")) fe_preview_step(p, 1);
    bool loop = p->loop;
    if (fe_ui_checkbox(ui, "Loop", &loop)) fe_preview_set_loop(p, loop);
    const fe_preview_data *d = data_of(p);
    const fg_motion *mo = d ? d->motion : NULL;
    fe_ui_labelf(ui, "%ld/%zu  %.2f/%.2f s%s", fe_preview_frame(p), mo ? mo->frames : (size_t)0, fe_preview_playhead(p),
                 duration_of(p), p->shown && p->shown->partial ? "  (first look)" : "");
    fe_ui_panel_end(ui);
    (void)s;
}

void fe_preview_panel(fe_app *app, fe_rect r) {
    fe_preview *p = app->preview;
    fe_ui *ui = app->ui;
    if (!p || !ui) return;
    float s = app->scale > 0 ? app->scale : 1;
    if (app->result && app->result != p->shown) fe_preview_set_result(p, app->result);
    follow_end(p);
    fe_draw_rect(ui, r, fe_rgba(30, 31, 36, 255));
    float ruler_h = 2 * 16 * s + 48 * s, bar_h = 30 * s;
    fe_rect pic = fe_rect_make(r.x, r.y, r.w, r.h - ruler_h - bar_h);
    if (pic.h < 8) return;
    /* The picture keeps the renderer's 16:9, centred. */
    float pw = pic.w, ph = pw * 9 / 16;
    if (ph > pic.h) {
        ph = pic.h;
        pw = ph * 16 / 9;
    }
    fe_rect img = fe_rect_make(pic.x + (pic.w - pw) / 2, pic.y + (pic.h - ph) / 2, pw, ph);
    update_image(p, ui, (int)pw, (int)ph);
    if (p->image && p->drawn_result) fe_draw_image(ui, p->image, img, fe_rgba(255, 255, 255, 255));
    else
        fe_draw_text(ui, pic.x + 10 * s, pic.y + 8 * s, fe_ui_font_px(ui),
                     p->shown ? "nothing to show: no head mesh in the graph" : "Preview: evaluating...",
                     fe_rgba(110, 114, 122, 255));
    transport(p, ui, fe_rect_make(r.x, pic.y + pic.h, r.w, bar_h), s);
    fe_rect ruler = fe_rect_make(r.x + 4 * s, pic.y + pic.h + bar_h, r.w - 8 * s, ruler_h - 4 * s);
    /* Scrub: press or drag on the ruler. */
    unsigned it = fe_ui_panel_item(ui, fe_ui_id(ui, "preview.ruler"), ruler);
    if ((it & (FE_UI_PRESSED | FE_UI_DRAGGING)) && duration_of(p) > 0) {
        float mx, my;
        fe_ui_mouse(ui, &mx, &my);
        if (p->playing) fe_preview_toggle_play(p);
        fe_preview_seek(p, (double)(mx - ruler.x) / ruler.w * duration_of(p));
    }
    draw_ruler(p, ui, ruler, s);
}
