/* fg_playback — see fg_playback.h. */
#include "fg_playback.h"
#include "fg_audio_clock.h"

#include <SDL.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct player {
    const fg_playback_config *cfg;
    SDL_Window *win;
    SDL_Renderer *ren;
    SDL_Texture *tex;
    fg_audio_clock *clock; /* the master clock: the audio heard, else the wall clock */
    fg_raster *raster;
    float *pos;
    uint8_t *rgb;
    size_t frames, shown;
    double fps, duration; /* clip length in seconds */
    int playing, loop, scrubbing, have_shown;
    fg_playback_state st;
    uint64_t t_open;
} player;

static void say(const player *p, const char *fmt, ...) {
    if (!p->cfg->log) return;
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    p->cfg->log(p->cfg->user, line);
}

static double perf_seconds(uint64_t a, uint64_t b) { return (double)(b - a) / (double)SDL_GetPerformanceFrequency(); }

/* Seconds on the master clock. */
static double clock_now(player *p, int64_t *samples_out) { return fg_audio_clock_now(p->clock, samples_out); }

static size_t frame_at(const player *p, double t) {
    double f = floor(t * p->fps + 1e-9);
    if (f < 0) f = 0;
    if (f > (double)(p->frames - 1)) f = (double)(p->frames - 1);
    return (size_t)f;
}

static void seek(player *p, double t) { fg_audio_clock_seek(p->clock, t); }

/* The middle of frame f, so floor(t·fps) is f despite rounding. */
static void seek_frame(player *p, size_t f) { seek(p, ((double)f + 0.5) / p->fps); }

static void set_playing(player *p, int on) {
    if (on && !p->playing && clock_now(p, NULL) >= p->duration - 0.5 / p->fps)
        seek(p, 0); /* play again from the start */
    fg_audio_clock_play(p->clock, on);
    p->playing = on;
}

static int draw_picture(player *p, size_t f, char *err, size_t err_len) {
    const fg_playback_config *c = p->cfg;
    if (fg_raster_eval_motion(c->motion, c->mesh->positions, c->mesh->vertex_count, c->motion ? f : 0, p->pos, err,
                              err_len))
        return FG_EINVAL;
    if (c->pose) fg_pose_apply(c->pose, &c->pose_ch, c->motion ? f : 0, p->pos, c->mesh->vertex_count);
    if (fg_raster_draw(p->raster, p->pos, &c->camera, p->rgb)) {
        snprintf(err, err_len, "frame %zu: %s", f, fg_raster_error(p->raster));
        return FG_EINVAL;
    }
    if (SDL_UpdateTexture(p->tex, NULL, p->rgb, c->width * 3)) {
        snprintf(err, err_len, "SDL_UpdateTexture: %s", SDL_GetError());
        return FG_EINTERNAL;
    }
    p->st.frames_drawn++;
    return FG_OK;
}

/* A 5×7 pixel font for the transport read-out (digits and the few
 * characters it uses): no font file needed, the same pixels everywhere. */
static const char font_chars[] = "0123456789/.:sLOP";
static const uint8_t font_rows[][7] = {
    {14, 17, 19, 21, 25, 17, 14}, {4, 12, 4, 4, 4, 4, 14},      {14, 17, 1, 2, 4, 8, 31},
    {30, 1, 1, 14, 1, 1, 30},     {2, 6, 10, 18, 31, 2, 2},     {31, 16, 30, 1, 1, 17, 14},
    {6, 8, 16, 30, 17, 17, 14},   {31, 1, 2, 4, 8, 8, 8},       {14, 17, 17, 14, 17, 17, 14},
    {14, 17, 17, 15, 1, 2, 12},   {1, 2, 2, 4, 8, 8, 16},       {0, 0, 0, 0, 0, 12, 12},
    {0, 12, 12, 0, 12, 12, 0},    {0, 0, 15, 16, 14, 1, 30},    {16, 16, 16, 16, 16, 16, 31},
    {14, 17, 17, 17, 17, 17, 14}, {30, 17, 17, 30, 16, 16, 16},
};
#define GLYPH_ADVANCE 6

static int text_width(const char *t) { return (int)strlen(t) * GLYPH_ADVANCE - 1; }

/* Draw t with its top-left corner at (x, y) in the current draw colour. */
static void draw_text(SDL_Renderer *ren, int x, int y, const char *t) {
    SDL_Rect px[5 * 7];
    for (; *t; t++, x += GLYPH_ADVANCE) {
        const char *c = strchr(font_chars, *t);
        if (*t == ' ' || !c) continue;
        const uint8_t *g = font_rows[c - font_chars];
        int n = 0;
        for (int r = 0; r < 7; r++)
            for (int b = 0; b < 5; b++)
                if (g[r] >> (4 - b) & 1) px[n++] = (SDL_Rect){x + b, y + r, 1, 1};
        SDL_RenderFillRects(ren, px, n);
    }
}

/* The read-out's widest form for a clip: it fixes the timeline's extent,
 * so the bar does not move as the digits change.  Empty when a window
 * `width` wide has no room for it. */
static void layout_text(int width, size_t frames, double duration, char *out, size_t n) {
    snprintf(out, n, "%zu/%zu %.2f/%.2fs LOOP", frames, frames, duration, duration);
    if (text_width(out) + 8 > width / 2) out[0] = 0;
}

/* The read-out right of the timeline: "frame/frames t/duration s", and
 * LOOP when looping. */
static void status_text(const player *p, char *out, size_t n) {
    char layout[64];
    layout_text(p->cfg->width, p->frames, p->duration, layout, sizeof layout);
    if (!layout[0]) {
        out[0] = 0;
        return;
    }
    snprintf(out, n, "%zu/%zu %.2f/%.2fs%s", p->shown, p->frames, ((double)p->shown + 0.5) / p->fps, p->duration,
             p->loop ? " LOOP" : "");
}

void fg_playback_timeline(int width, size_t frames, double duration, int *x0, int *x1) {
    char layout[64];
    layout_text(width, frames, duration, layout, sizeof layout);
    const int right = layout[0] ? text_width(layout) + 12 : 6;
    *x0 = FG_PLAYBACK_BAR_HEIGHT; /* the play/pause icon sits left of it */
    *x1 = width - right > *x0 + 8 ? width - right : *x0 + 8;
}

static void compose(player *p) {
    const int w = p->cfg->width, h = p->cfg->height, bh = FG_PLAYBACK_BAR_HEIGHT;
    SDL_SetRenderDrawColor(p->ren, 0, 0, 0, 255);
    SDL_RenderClear(p->ren);
    SDL_Rect pic = {0, 0, w, h};
    SDL_RenderCopy(p->ren, p->tex, NULL, &pic);
    SDL_Rect bar = {0, h, w, bh};
    SDL_SetRenderDrawColor(p->ren, 38, 40, 46, 255);
    SDL_RenderFillRect(p->ren, &bar);
    char status[64];
    status_text(p, status, sizeof status);
    int x0, x1;
    fg_playback_timeline(w, p->frames, p->duration, &x0, &x1);
    /* Play state: a triangle while playing, two bars while paused. */
    SDL_SetRenderDrawColor(p->ren, 230, 230, 230, 255);
    const int iy = h + 6, ih = bh - 12;
    if (p->playing) {
        for (int r = 0; r < ih; r++) {
            const int half = ih / 2, len = r <= half ? r : ih - 1 - r;
            SDL_Rect ln = {8, iy + r, 1 + len, 1};
            SDL_RenderFillRect(p->ren, &ln);
        }
    } else {
        SDL_Rect b1 = {7, iy, 3, ih}, b2 = {13, iy, 3, ih};
        SDL_RenderFillRect(p->ren, &b1);
        SDL_RenderFillRect(p->ren, &b2);
    }
    /* Timeline: track, the played part, and the play head. */
    const double frac = p->frames > 1 ? (double)p->shown / (double)(p->frames - 1) : 0.0;
    SDL_Rect track = {x0, h + bh / 2 - 2, x1 - x0, 4};
    SDL_SetRenderDrawColor(p->ren, 70, 74, 84, 255);
    SDL_RenderFillRect(p->ren, &track);
    SDL_Rect done = {x0, h + bh / 2 - 2, (int)lround(frac * (x1 - x0)), 4};
    SDL_SetRenderDrawColor(p->ren, 90, p->playing ? 160 : 120, 220, 255);
    SDL_RenderFillRect(p->ren, &done);
    SDL_Rect head = {x0 + (int)lround(frac * (x1 - x0 - 1)) - 1, h + 4, 3, bh - 8};
    SDL_SetRenderDrawColor(p->ren, 240, 240, 240, 255);
    SDL_RenderFillRect(p->ren, &head);
    if (status[0]) {
        SDL_SetRenderDrawColor(p->ren, 210, 214, 222, 255);
        draw_text(p->ren, x1 + 8, h + (bh - 7) / 2, status);
    }
}

static int save_screenshot(player *p, char *err, size_t err_len) {
    const int w = p->cfg->width, h = p->cfg->height + FG_PLAYBACK_BAR_HEIGHT;
    uint8_t *px = malloc((size_t)w * h * 3);
    if (!px) {
        snprintf(err, err_len, "out of memory for the screenshot");
        return FG_ENOMEM;
    }
    compose(p);
    int rc = FG_OK;
    /* Read before presenting: after SDL_RenderPresent the back buffer is undefined. */
    if (SDL_RenderReadPixels(p->ren, NULL, SDL_PIXELFORMAT_RGB24, px, w * 3)) {
        snprintf(err, err_len, "screenshot: SDL_RenderReadPixels: %s", SDL_GetError());
        rc = FG_EINTERNAL;
    } else {
        rc = fg_raster_write_png(p->cfg->screenshot_path, w, h, px, err, err_len);
    }
    free(px);
    return rc;
}

static void scrub_to(player *p, int x) {
    int x0, x1;
    fg_playback_timeline(p->cfg->width, p->frames, p->duration, &x0, &x1);
    double frac = x1 - x0 > 1 ? (double)(x - x0) / (double)(x1 - x0 - 1) : 0.0;
    frac = frac < 0 ? 0 : frac > 1 ? 1 : frac;
    size_t f = (size_t)lround(frac * (double)(p->frames - 1));
    seek_frame(p, f);
}

/* Returns 1 to quit. */
static int handle_event(player *p, const SDL_Event *e) {
    const int h = p->cfg->height;
    switch (e->type) {
    case SDL_QUIT: return 1;
    case SDL_WINDOWEVENT:
        if (e->window.event == SDL_WINDOWEVENT_CLOSE) return 1;
        break;
    case SDL_KEYDOWN:
        switch (e->key.keysym.sym) {
        case SDLK_ESCAPE: return 1;
        case SDLK_SPACE:
            set_playing(p, !p->playing);
            say(p, "%s at frame %zu", p->playing ? "play" : "pause", frame_at(p, clock_now(p, NULL)));
            break;
        case SDLK_LEFT:
        case SDLK_RIGHT: {
            set_playing(p, 0);
            size_t f = frame_at(p, clock_now(p, NULL));
            if (e->key.keysym.sym == SDLK_LEFT) f = f > 0 ? f - 1 : 0;
            else f = f + 1 < p->frames ? f + 1 : f;
            seek_frame(p, f);
            say(p, "step to frame %zu", f);
            break;
        }
        case SDLK_HOME:
            seek(p, 0);
            say(p, "seek to frame 0");
            break;
        case SDLK_l:
            p->loop = !p->loop;
            fg_audio_clock_set_loop(p->clock, p->loop);
            say(p, "loop %s", p->loop ? "on" : "off");
            break;
        default: break;
        }
        break;
    case SDL_MOUSEBUTTONDOWN:
        if (e->button.button == SDL_BUTTON_LEFT && e->button.y >= h) {
            int x0, x1;
            fg_playback_timeline(p->cfg->width, p->frames, p->duration, &x0, &x1);
            if (e->button.x < x0 - 2) { /* the play/pause icon */
                set_playing(p, !p->playing);
                say(p, "%s at frame %zu", p->playing ? "play" : "pause", frame_at(p, clock_now(p, NULL)));
                break;
            }
            p->scrubbing = 1;
            scrub_to(p, e->button.x);
            say(p, "scrub to frame %zu", frame_at(p, clock_now(p, NULL)));
        }
        break;
    case SDL_MOUSEMOTION:
        if (p->scrubbing) scrub_to(p, e->motion.x);
        break;
    case SDL_MOUSEBUTTONUP:
        if (p->scrubbing && e->button.button == SDL_BUTTON_LEFT) {
            p->scrubbing = 0;
            say(p, "scrub to frame %zu", frame_at(p, clock_now(p, NULL)));
        }
        break;
    default: break;
    }
    return 0;
}

static int open_video(char *err, size_t err_len) {
    if (SDL_InitSubSystem(SDL_INIT_VIDEO) == 0) return 0;
    /* No display and no driver asked for: fall back to the offscreen driver. */
    if (!getenv("SDL_VIDEODRIVER")) {
        SDL_SetHint(SDL_HINT_VIDEODRIVER, "offscreen");
        if (SDL_InitSubSystem(SDL_INIT_VIDEO) == 0) return 0;
    }
    snprintf(err, err_len, "cannot open a video device: %s (set SDL_VIDEODRIVER=offscreen to run without a display)",
             SDL_GetError());
    return -1;
}

int fg_playback_run(const fg_playback_config *cfg, fg_playback_state *final, char *err, size_t err_len) {
    err[0] = 0;
    if (!cfg->mesh) {
        snprintf(err, err_len, "no mesh to play");
        return FG_EINVAL;
    }
    if (cfg->width < 16 || cfg->height < 16 || cfg->width > 4096 || cfg->height > 4096) {
        snprintf(err, err_len, "window picture size %d×%d is out of range (16..4096)", cfg->width, cfg->height);
        return FG_EINVAL;
    }
    const fg_motion *mo = cfg->motion;
    const fg_audio *au = cfg->audio;
    if (mo && !(mo->fps > 0 && isfinite(mo->fps))) {
        snprintf(err, err_len, "motion has a bad frame rate %g", mo->fps);
        return FG_EINVAL;
    }
    if (mo && mo->frames == 0) {
        snprintf(err, err_len, "motion has no frames (zero-length clip)");
        return FG_EINVAL;
    }
    if (au && (au->sample_rate <= 0 || (au->count && !au->samples))) {
        snprintf(err, err_len, "audio has a bad sample rate %d or no samples", (int)au->sample_rate);
        return FG_EINVAL;
    }
    if (au && au->count == 0) au = NULL; /* silent: play on the wall clock */

    player p;
    memset(&p, 0, sizeof p);
    p.cfg = cfg;
    p.fps = mo ? mo->fps : 100.0;
    double audio_len = au ? (double)au->count / au->sample_rate : 0.0;
    p.frames = mo ? mo->frames : (size_t)(audio_len > 0 ? ceil(audio_len * p.fps) : 1);
    if (p.frames == 0) p.frames = 1;
    p.duration = (double)p.frames / p.fps;
    if (audio_len > p.duration) p.duration = audio_len;
    p.loop = cfg->loop;
    int rc = FG_OK;

    char rerr[FG_RASTER_ERR_LEN];
    p.raster = fg_raster_create(cfg->width, cfg->height, &cfg->opts, rerr, sizeof rerr);
    if (!p.raster) {
        snprintf(err, err_len, "%s", rerr);
        return FG_EINVAL;
    }
    if (fg_raster_set_mesh(p.raster, cfg->mesh)) {
        snprintf(err, err_len, "%s", fg_raster_error(p.raster));
        fg_raster_destroy(p.raster);
        return FG_EINVAL;
    }
    p.pos = malloc(cfg->mesh->vertex_count * 3 * sizeof(float));
    p.rgb = malloc((size_t)cfg->width * cfg->height * 3);
    if (!p.pos || !p.rgb) {
        snprintf(err, err_len, "out of memory");
        rc = FG_ENOMEM;
        goto done_raster;
    }
    /* Check the motion and camera before any window appears. */
    if (fg_raster_eval_motion(mo, cfg->mesh->positions, cfg->mesh->vertex_count, 0, p.pos, err, err_len)) {
        rc = FG_EINVAL;
        goto done_raster;
    }
    if (fg_raster_draw(p.raster, p.pos, &cfg->camera, p.rgb)) {
        snprintf(err, err_len, "%s", fg_raster_error(p.raster));
        rc = FG_EINVAL;
        goto done_raster;
    }

    if (open_video(err, err_len)) {
        rc = FG_EIO;
        goto done_raster;
    }
    p.win = SDL_CreateWindow(cfg->title ? cfg->title : "facegraph", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                             cfg->width, cfg->height + FG_PLAYBACK_BAR_HEIGHT, 0);
    if (p.win) p.ren = SDL_CreateRenderer(p.win, -1, SDL_RENDERER_SOFTWARE);
    if (p.ren)
        p.tex = SDL_CreateTexture(p.ren, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING, cfg->width, cfg->height);
    if (!p.tex) {
        snprintf(err, err_len, "cannot open the playback window: %s", SDL_GetError());
        rc = FG_EIO;
        goto done_sdl;
    }
    char why[256];
    p.clock = fg_audio_clock_new(au, p.duration, p.loop, why, sizeof why);
    if (!p.clock) {
        snprintf(err, err_len, "out of memory");
        rc = FG_ENOMEM;
        goto done_sdl;
    }
    const int sound = fg_audio_clock_has_device(p.clock);
    if (au && !sound) say(&p, "no audio device: playing silently (%s)", why);

    /* Nobody can close an offscreen window: without a time limit it closes
     * at the end of the clip (played once even when looping). */
    const char *vd = SDL_GetCurrentVideoDriver();
    const int unattended =
        cfg->max_seconds <= 0 && !cfg->tick && vd && (!strcmp(vd, "offscreen") || !strcmp(vd, "dummy"));
    if (unattended) say(&p, "no display (%s video driver): closing at the end of the clip", vd);

    p.t_open = SDL_GetPerformanceCounter();
    if (cfg->autoplay) set_playing(&p, 1);
    say(&p, "%zu frames at %g fps, %.3f s, audio %s, %s", p.frames, p.fps, p.duration, sound ? "on" : "off",
        p.playing ? "playing" : "paused");

    for (;;) {
        SDL_Event e;
        int quit = 0;
        while (!quit && SDL_PollEvent(&e)) quit = handle_event(&p, &e);
        if (quit) break;
        int64_t samples;
        double t = clock_now(&p, &samples);
        int at_end = 0;
        if (p.playing && t >= p.duration - 1e-9) {
            at_end = 1;
            if (p.loop && !unattended) {
                seek(&p, 0);
                t = 0;
                say(&p, "loop to frame 0");
            } else {
                set_playing(&p, 0);
                say(&p, "end of clip at frame %zu", p.frames - 1);
            }
        }
        size_t f = frame_at(&p, t);
        if (!p.have_shown || f != p.shown) {
            if ((rc = draw_picture(&p, f, err, err_len)) != FG_OK) goto done_sdl;
            p.shown = f;
            p.have_shown = 1;
        }
        compose(&p);
        SDL_RenderPresent(p.ren);
        p.st.frame = p.shown;
        p.st.frames = p.frames;
        p.st.fps = p.fps;
        p.st.clock = t;
        p.st.audio_samples = sound ? samples : -1;
        p.st.audio_given = sound ? fg_audio_clock_given(p.clock) : -1;
        p.st.audio_latency = fg_audio_clock_latency(p.clock);
        p.st.sample_rate = sound ? au->sample_rate : 0;
        p.st.playing = p.playing;
        p.st.loop = p.loop;
        p.st.wall = perf_seconds(p.t_open, SDL_GetPerformanceCounter());
        if (cfg->tick && cfg->tick(cfg->user, &p.st)) break;
        if (cfg->max_seconds > 0 && p.st.wall >= cfg->max_seconds) break;
        if (unattended && (at_end || !p.playing)) break;
        SDL_Delay(2);
    }
    if (cfg->screenshot_path && *cfg->screenshot_path) rc = save_screenshot(&p, err, err_len);
    say(&p, "closed at frame %zu of %zu after %.2f s (%llu pictures drawn)", p.shown, p.frames, p.st.wall,
        (unsigned long long)p.st.frames_drawn);
    if (final) *final = p.st;
done_sdl:
    fg_audio_clock_free(p.clock);
    if (p.tex) SDL_DestroyTexture(p.tex);
    if (p.ren) SDL_DestroyRenderer(p.ren);
    if (p.win) SDL_DestroyWindow(p.win);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
done_raster:
    free(p.pos);
    free(p.rgb);
    fg_raster_destroy(p.raster);
    return rc;
}
