/* fg_playback — the SDL2 playback window: the face talking with its audio.
 *
 * The audio clock is the master: while sound plays, the frame shown is
 * floor(t × fps) with t = samples the audio device has consumed, minus one
 * device buffer (the part queued but not yet heard), over the sample rate.
 * Without audio a wall clock stands in.  Keys: space play/pause, left/right
 * one frame back/forward (pauses), Home to the start, L toggles looping,
 * Esc or closing the window quits; clicking or dragging on the timeline bar
 * under the picture scrubs.  The bar shows the play state (triangle or two
 * bars), the timeline with the play head, and "frame/frames t/duration s"
 * (plus LOOP) when the window is wide enough.  The picture comes from fg_raster through a
 * streaming texture on SDL's software renderer, so its pixels are the
 * renderer's exactly.  With no display, SDL's offscreen video driver is
 * used (and SDL_AUDIODRIVER=dummy or disk works for sound). */
#ifndef FG_PLAYBACK_H
#define FG_PLAYBACK_H

#include "fg_pose.h"
#include "fg_raster.h"

#include <stddef.h>
#include <stdint.h>

#define FG_PLAYBACK_BAR_HEIGHT 24 /* timeline bar under the picture, pixels */

typedef struct fg_playback_state {
    size_t frame;  /* frame shown                                  */
    size_t frames; /* frames in the clip                           */
    double fps;
    double clock;          /* seconds on the master clock                  */
    int64_t audio_samples; /* audio position (samples heard), -1: no audio */
    int64_t audio_given;   /* samples the audio device had taken when the clock was
                                read (-1: no audio); what has been heard lies within
                                audio_latency below it */
    int audio_latency;     /* the device's buffer, samples                 */
    int32_t sample_rate;   /* 0: no audio                                  */
    int playing, loop;
    uint64_t frames_drawn; /* pictures rendered so far                     */
    double wall;           /* seconds since the window opened              */
} fg_playback_state;

typedef struct fg_playback_config {
    const fg_mesh *mesh;     /* required                                    */
    const fg_motion *motion; /* vertex-space, or NULL (still face)          */
    const fg_audio *audio;   /* or NULL                                     */
    int width, height;       /* picture size; the window adds the bar       */
    fg_camera camera;
    fg_raster_opts opts;
    int autoplay, loop;
    double max_seconds; /* > 0: quit after this much wall time         */
    const char *title;  /* window title or NULL                        */
    /* Where to save the window's pixels (PNG) on exit, or NULL. */
    const char *screenshot_path;
    /* Called once per loop iteration after the picture is up to date; may
     * push SDL events (tests).  Return non-zero to quit. */
    int (*tick)(void *user, const fg_playback_state *state);
    void *user;
    /* Called on every state change worth a log line (play, pause, seek, loop,
     * end), e.g. host->log. */
    void (*log)(void *user, const char *line);
    /* Rigid head pose track (checked with fg_pose_check) or NULL. */
    const fg_track *pose;
    fg_pose_channels pose_ch;
} fg_playback_config;

/* The timeline's horizontal extent [*x0, *x1) in a window `width` wide
 * playing a clip of `frames` frames lasting `duration` seconds: left of it
 * the play/pause icon, right of it room for the frame and time read-out.
 * Clicking at x0 + f·(x1 − x0 − 1) seeks to the fraction f of the clip. */
void fg_playback_timeline(int width, size_t frames, double duration, int *x0, int *x1);

/* Open the window and run until the user quits, max_seconds pass or tick
 * asks to stop.  *final (if non-NULL) gets the last state.  Returns FG_OK or
 * a negative FG_E* code with err filled (bad motion, no video device, ...). */
int fg_playback_run(const fg_playback_config *cfg, fg_playback_state *final, char *err, size_t err_len);

#endif
