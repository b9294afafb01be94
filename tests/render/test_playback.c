/* The playback window driven through SDL events under the offscreen video
 * driver and the dummy audio driver: play, pause, frame step, scrub on the
 * timeline, resume, Home, Esc; at every tick the frame shown and the audio
 * position agree within one frame, and while paused neither moves.
 * usage: test_playback SCREENSHOT.png */
#define _POSIX_C_SOURCE 200809L
#include "fg_playback.h"
#include "fg_test_image.h"
#include "fg_test_mesh.h"

#include <SDL.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <stb_image.h>

#include "fg_check.h"

enum { W = 320, H = 240, FRAMES = 300 };

typedef struct script {
    int phase;
    double phase_start;
    size_t paused_frame;
    int64_t paused_samples;
    size_t resume_frame;
    int64_t resume_samples;
    int ticks, agree_checked, max_skew, max_device_skew;
    int saw_audio;
} script;

static void key(SDL_Keycode k) {
    SDL_Event e;
    SDL_zero(e);
    e.type = SDL_KEYDOWN;
    e.key.keysym.sym = k;
    SDL_PushEvent(&e);
}

/* Click at the fraction f of the timeline (as the window lays it out). */
static void click_timeline(double f) {
    int x0, x1;
    fg_playback_timeline(W, FRAMES, FRAMES / 100.0, &x0, &x1);
    const int x = x0 + (int)lround(f * (x1 - x0 - 1));
    SDL_Event e;
    SDL_zero(e);
    e.type = SDL_MOUSEBUTTONDOWN;
    e.button.button = SDL_BUTTON_LEFT;
    e.button.x = x;
    e.button.y = H + FG_PLAYBACK_BAR_HEIGHT / 2;
    printf("render.playback: click on the timeline [%d, %d) at x = %d (%.2f of the clip)\n", x0, x1, x, f);
    SDL_PushEvent(&e);
    e.type = SDL_MOUSEBUTTONUP;
    SDL_PushEvent(&e);
}

static void next(script *s, const fg_playback_state *st) {
    s->phase++;
    s->phase_start = st->wall;
}

static int tick(void *user, const fg_playback_state *st) {
    script *s = user;
    s->ticks++;
    if (st->audio_samples >= 0) {
        s->saw_audio = 1;
        /* The audio clock is the master: the frame shown is the audio's. */
        double af = floor((double)st->audio_samples / st->sample_rate * st->fps + 1e-9);
        if (af > (double)(st->frames - 1)) af = (double)(st->frames - 1);
        int skew = (int)fabs(af - (double)st->frame);
        if (skew > s->max_skew) s->max_skew = skew;
        /* And against what the device has taken: the sound being heard is
         * at most one device buffer behind that. */
        double lo = floor((double)(st->audio_given - st->audio_latency) / st->sample_rate * st->fps);
        double hi = floor((double)st->audio_given / st->sample_rate * st->fps);
        if (hi > (double)(st->frames - 1)) hi = (double)(st->frames - 1);
        if (lo > hi) lo = hi;
        int dskew = (double)st->frame < lo   ? (int)(lo - (double)st->frame)
                    : (double)st->frame > hi ? (int)((double)st->frame - hi)
                                             : 0;
        if (dskew > s->max_device_skew) s->max_device_skew = dskew;
        s->agree_checked++;
    }
    const double in = st->wall - s->phase_start;
    switch (s->phase) {
    case 0: /* playing from the start */
        CHECK(st->playing, "autoplay did not start playing");
        /* The 0.5 s count starts when the device has begun taking sound (on
         * a loaded machine its thread may start late); until then the
         * picture must wait at frame 0 with the audio. */
        if (st->audio_given <= 0) {
            CHECK(st->frame == 0, "frame %zu shown before any sound was played", st->frame);
            s->phase_start = st->wall;
            break;
        }
        if (in > 0.5) {
            /* The dummy device is a timer thread: on a loaded machine it takes
             * sound in bursts, so the rate against the wall clock is loose;
             * the picture must follow the sound exactly (checked every tick). */
            CHECK(st->frame >= 10 && st->frame <= 200, "after 0.5 s of play the frame is %zu (want 10..200)",
                  st->frame);
            key(SDLK_SPACE);
            next(s, st);
        }
        break;
    case 1: /* pause takes effect on the next tick */
        if (in > 0.05) {
            CHECK(!st->playing, "space did not pause");
            s->paused_frame = st->frame;
            s->paused_samples = st->audio_samples;
            next(s, st);
        }
        break;
    case 2: /* paused: nothing moves */
        CHECK(st->frame == s->paused_frame, "paused, but the frame moved from %zu to %zu", s->paused_frame, st->frame);
        CHECK(st->audio_samples == s->paused_samples, "paused, but the audio moved from %lld to %lld",
              (long long)s->paused_samples, (long long)st->audio_samples);
        if (in > 0.3) {
            key(SDLK_RIGHT);
            next(s, st);
        }
        break;
    case 3:
        if (in > 0.05) {
            CHECK(st->frame == s->paused_frame + 1, "right arrow: frame %zu, want %zu", st->frame, s->paused_frame + 1);
            key(SDLK_LEFT);
            key(SDLK_LEFT);
            next(s, st);
        }
        break;
    case 4:
        if (in > 0.05) {
            CHECK(st->frame + 1 == s->paused_frame, "two left arrows: frame %zu, want %zu", st->frame,
                  s->paused_frame - 1);
            click_timeline(0.75); /* scrub to 3/4 of the clip */
            next(s, st);
        }
        break;
    case 5:
        if (in > 0.05) {
            size_t want = (size_t)lround(0.75 * (FRAMES - 1));
            CHECK(st->frame + 1 >= want && st->frame <= want + 1, "scrub to 3/4: frame %zu, want %zu±1", st->frame,
                  want);
            CHECK(!st->playing, "scrubbing started playback");
            key(SDLK_SPACE);
            next(s, st);
        }
        break;
    case 6:
        if (in > 0.05 && !s->resume_frame) {
            CHECK(st->playing, "space did not resume");
            s->resume_frame = st->frame;
            s->resume_samples = st->audio_samples;
            s->phase_start = st->wall;
        } else if (s->resume_frame && in > 0.4) {
            long adv = (long)st->frame - (long)s->resume_frame;
            double secs = (double)(st->audio_samples - s->resume_samples) / st->sample_rate;
            CHECK(secs > 0.1 && secs < 1.6, "0.4 s after resuming the audio advanced %.3f s", secs);
            CHECK(fabs((double)adv - secs * st->fps) <= 1.0,
                  "after resuming the frame advanced %ld but the audio %.3f s", adv, secs);
            key(SDLK_HOME);
            next(s, st);
        }
        break;
    case 7:
        if (in > 0.05) {
            CHECK(st->frame <= 8, "Home: frame %zu, want the start", st->frame);
            key(SDLK_ESCAPE);
            next(s, st);
        }
        break;
    default: break;
    }
    /* A safety net: never hang the test suite. */
    return st->wall > 20.0;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: test_playback SCREENSHOT.png\n");
        return 2;
    }
    setenv("SDL_VIDEODRIVER", "offscreen", 1);
    setenv("SDL_AUDIODRIVER", "dummy", 1);
    /* The offscreen driver loads the system's EGL (Mesa), which leaks at
     * exit under LeakSanitizer; the window draws with SDL's software
     * renderer and needs no EGL, so none is loaded. */
    setenv("SDL_VIDEO_EGL_DRIVER", "libfacegraph-no-egl.so", 1);
    const float c[3] = {0, 0, 0};
    fg_mesh *m = fg_test_mesh_sphere(60, c, 24, 48);
    /* A 3 s clip: the sphere squashes and stretches. */
    float *shape = malloc(m->vertex_count * 3 * sizeof(float)), *weights = malloc(FRAMES * sizeof(float));
    for (size_t i = 0; i < m->vertex_count; i++) {
        shape[3 * i] = 0;
        shape[3 * i + 1] = 0.3f * m->positions[3 * i + 1];
        shape[3 * i + 2] = 0;
    }
    for (int f = 0; f < FRAMES; f++) weights[f] = sinf(0.05f * f);
    fg_motion mo;
    memset(&mo, 0, sizeof mo);
    mo.space = FG_SPACE_VERTICES;
    mo.fps = 100;
    mo.frames = FRAMES;
    mo.shape_count = 1;
    mo.dim = 3 * m->vertex_count;
    mo.shapes = shape;
    mo.weights = weights;
    fg_audio au;
    memset(&au, 0, sizeof au);
    au.sample_rate = 22050;
    au.count = 3 * 22050;
    au.samples = malloc(au.count * sizeof(float));
    for (size_t i = 0; i < au.count; i++) au.samples[i] = 0.2f * sinf(2 * 3.14159265f * 220.0f * (float)i / 22050.0f);

    script s;
    memset(&s, 0, sizeof s);
    fg_playback_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.mesh = m;
    cfg.motion = &mo;
    cfg.audio = &au;
    cfg.width = W;
    cfg.height = H;
    cfg.camera = fg_camera_default();
    fg_raster_opts_default(&cfg.opts);
    cfg.autoplay = 1;
    cfg.tick = tick;
    cfg.user = &s;
    cfg.screenshot_path = argv[1];
    char err[256];
    fg_playback_state st;
    int rc = fg_playback_run(&cfg, &st, err, sizeof err);
    CHECK(rc == FG_OK, "fg_playback_run: %s", err);
    CHECK(s.phase == 8, "the script stopped in phase %d after %d ticks", s.phase, s.ticks);
    /* About 1 s of playing at 100 fps; on a loaded machine fewer pictures
     * are drawn (frames are skipped to follow the audio), but it animates. */
    CHECK(st.frames_drawn >= 20, "only %llu pictures drawn in about 1 s of playing",
          (unsigned long long)st.frames_drawn);
    CHECK(s.saw_audio, "no audio clock (the dummy audio device did not open)");
    CHECK(s.max_skew <= 1, "frame shown and audio position differ by %d frames", s.max_skew);
    CHECK(s.max_device_skew <= 1, "frame shown is %d frames outside the audio the device has taken", s.max_device_skew);
    printf("render.playback: %d ticks, %d audio/frame checks, largest skew %d frame(s) (%d against the device), %llu "
           "pictures drawn\n",
           s.ticks, s.agree_checked, s.max_skew, s.max_device_skew, (unsigned long long)st.frames_drawn);
    /* The screenshot is the window: picture plus timeline bar. */
    int w, h, n;
    uint8_t *px = stbi_load(argv[1], &w, &h, &n, 3);
    CHECK(px && w == W && h == H + FG_PLAYBACK_BAR_HEIGHT, "screenshot %s: %dx%d", argv[1], px ? w : 0, px ? h : 0);
    if (px) {
        const uint8_t *centre = px + 3 * ((H / 2) * W + W / 2);
        CHECK(centre[0] > 60 && centre[0] > centre[2], "screenshot centre is %u,%u,%u, not the lit sphere", centre[0],
              centre[1], centre[2]);
        /* The bar: the play icon (still playing after Home), the play head at
         * the start of the timeline, and the frame/time read-out. */
        int x0, x1, icon = 0, text = 0, head = 0;
        fg_playback_timeline(W, FRAMES, FRAMES / 100.0, &x0, &x1);
        for (int y = H; y < H + FG_PLAYBACK_BAR_HEIGHT; y++)
            for (int x = 0; x < W; x++) {
                const uint8_t *q = px + 3 * (y * W + x);
                const int bright = q[0] > 180 && q[1] > 180 && q[2] > 180;
                icon += bright && x < x0;
                head += bright && x >= x0 && x < x0 + 12;
                text += bright && x > x1;
            }
        CHECK(icon >= 20, "no play icon in the bar (%d bright pixels)", icon);
        CHECK(head >= 10, "no play head at the start of the timeline (%d bright pixels)", head);
        CHECK(text >= 60, "no frame/time read-out in the bar (%d bright pixels)", text);
        stbi_image_free(px);
    }

    /* Bad input is refused before a window opens. */
    fg_motion bad = mo;
    bad.space = FG_SPACE_MARKERS;
    cfg.motion = &bad;
    cfg.tick = NULL;
    cfg.screenshot_path = NULL;
    CHECK(fg_playback_run(&cfg, NULL, err, sizeof err) == FG_EINVAL && strstr(err, "marker space"), "marker motion: %s",
          err);
    bad = mo;
    bad.frames = 0;
    cfg.motion = &bad;
    CHECK(fg_playback_run(&cfg, NULL, err, sizeof err) == FG_EINVAL && strstr(err, "zero-length"), "no frames: %s",
          err);

    free(shape);
    free(weights);
    free(au.samples);
    fg_test_mesh_free(m);
    TEST_DONE();
}
