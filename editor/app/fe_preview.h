/*
 * fe_preview.h — the preview panel: the face under the playhead drawn with
 * lib/raster, its audio played through lib/playback's audio clock (the one
 * fg.playback/1 uses), the transport (play/pause, loop, frame step, scrub)
 * and a time ruler with the phonemes, the words and each region's
 * intensity as a small curve.
 *
 * The app owns one fe_preview (app->preview) and calls fe_preview_panel
 * each frame; the preview draws the newest result the app holds
 * (app->result) and keeps its own reference to the one it shows.  Keys are
 * the app's to map: Space → fe_preview_toggle_play, Left/Right →
 * fe_preview_step(p, -1/+1).
 */
#ifndef FE_PREVIEW_H
#define FE_PREVIEW_H

#include <stdint.h>

#include "fe_draw.h"

struct fe_app;
struct fe_eval_result;
typedef struct fe_preview fe_preview;

/* A preview drawing at most max_width × max_height pixels (0: 1280×720).
 * Audio opens lazily on the first play; without an audio device the clip
 * plays on the wall clock. */
fe_preview *fe_preview_new(int max_width, int max_height);
void fe_preview_free(fe_preview *p); /* NULL ok; closes the audio device */

/* Draw the panel into r (drawable pixels) from app->result, handle its
 * mouse input (transport buttons, scrubbing on the ruler). */
void fe_preview_panel(struct fe_app *app, fe_rect r);

/* Show this result (retained; the previous one is released).  The panel
 * does it itself with app->result; tests and the benchmark call it. */
void fe_preview_set_result(fe_preview *p, struct fe_eval_result *r);

void fe_preview_toggle_play(fe_preview *p);
int fe_preview_playing(const fe_preview *p);
void fe_preview_set_loop(fe_preview *p, int loop);
int fe_preview_loop(const fe_preview *p);
/* Move the playhead by `frames` frames (stops playback). */
void fe_preview_step(fe_preview *p, int frames);
/* Put the playhead at `seconds` (clamped to the clip). */
void fe_preview_seek(fe_preview *p, double seconds);
double fe_preview_playhead(const fe_preview *p);
/* The frame index under the playhead in the shown result (0 without one). */
long fe_preview_frame(const fe_preview *p);

/* Render the frame under the playhead of the shown result into rgb
 * (width × height × 3 bytes).  Returns 0, or -1 when there is nothing to
 * draw (no mesh) or the renderer failed.  Headless: no SDL needed. */
int fe_preview_render(fe_preview *p, int width, int height, uint8_t *rgb);

#endif
