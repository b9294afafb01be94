/*
 * fg_audio_clock.h — the playback clock of facegraph: a clip's audio fed to
 * an SDL audio device, and the position heard, which every picture follows.
 *
 * The device takes a buffer of samples at a time; what has been heard is
 * what it consumed minus one device buffer (queued, not yet played),
 * advanced by the wall clock between takes (never past what it was given),
 * so the picture moves every frame rather than in buffer-sized jumps.
 * Without audio, or without an audio device, the clock runs on the wall
 * clock.  Used by fg.playback/1 and by the editor's preview, so both play
 * a clip the same way.
 *
 *   fg_audio_clock *c = fg_audio_clock_new(audio, duration, loop, why, sizeof why);
 *   fg_audio_clock_play(c, 1);
 *   each picture: t = fg_audio_clock_now(c, NULL); draw the frame at t;
 *   fg_audio_clock_free(c);
 *
 * The clock initialises SDL's audio subsystem and quits it when freed.
 * One thread calls these (the audio thread is SDL's).
 */
#ifndef FG_AUDIO_CLOCK_H
#define FG_AUDIO_CLOCK_H

#include <facegraph/plugin.h>
#include <stddef.h>
#include <stdint.h>

typedef struct fg_audio_clock fg_audio_clock;

/* A paused clock at 0 for a clip of `duration` seconds (at least the
 * audio's length) playing `audio` (NULL or empty: silent, on the wall
 * clock).  The samples are borrowed and must outlive the clock.  When no
 * device opens, the clock still works on the wall clock and why_silent
 * (if given) says why.  NULL only on OOM. */
fg_audio_clock *fg_audio_clock_new(const fg_audio *audio, double duration, int loop, char *why_silent, size_t why_size);
void fg_audio_clock_free(fg_audio_clock *c); /* NULL ok; closes the device */

/* Seconds heard; *heard_samples gets the sample position (-1 without a
 * device). */
double fg_audio_clock_now(fg_audio_clock *c, int64_t *heard_samples);
/* Start (1) or pause (0).  Pausing freezes the clock where it is. */
void fg_audio_clock_play(fg_audio_clock *c, int on);
int fg_audio_clock_playing(const fg_audio_clock *c);
/* Put the clock at t seconds (clamped to the clip). */
void fg_audio_clock_seek(fg_audio_clock *c, double t);
/* Looping audio wraps to the start at the end of the clip. */
void fg_audio_clock_set_loop(fg_audio_clock *c, int loop);
double fg_audio_clock_duration(const fg_audio_clock *c);

/* The device, for tests and the state fg.playback/1 reports: 1 if sound
 * plays; its buffer (samples); its sample rate; the samples it had taken
 * when the clock was last read. */
int fg_audio_clock_has_device(const fg_audio_clock *c);
int fg_audio_clock_latency(const fg_audio_clock *c);
int32_t fg_audio_clock_rate(const fg_audio_clock *c);
int64_t fg_audio_clock_given(const fg_audio_clock *c);

#endif
