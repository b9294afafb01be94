/* fg_video — encode rendered frames to MP4 by piping rgb24 into the ffmpeg
 * command-line program (libx264, yuv420p; the audio, if any, goes through a
 * scratch WAV and is encoded as AAC).
 *
 * Frames are produced by a callback on the calling thread while a second
 * thread writes finished frames into ffmpeg's pipe from a ring of up to 8
 * (64 MB at most), so rendering and encoding overlap and the renderer can
 * run ahead while x264 takes frames in bursts. */
#ifndef FG_VIDEO_H
#define FG_VIDEO_H
#include <stddef.h>
#include <stdint.h>

/* Fill rgb (width × height × 3 bytes, top row first) with frame `frame`.
 * Return 0, or non-zero with a message in err. */
typedef int (*fg_video_frame_fn)(void *ctx, size_t frame, uint8_t *rgb, char *err, size_t err_size);
/* Progress in [0,1]; return non-zero to cancel. */
typedef int (*fg_video_progress_fn)(void *ctx, double fraction);

typedef struct fg_video_opts {
    int width, height;  /* even, >= 2 (yuv420p)                       */
    double fps;         /* > 0                                        */
    size_t frames;      /* >= 1                                       */
    int crf;            /* x264 constant rate factor, 0..51           */
    const char *preset; /* x264 preset, e.g. "medium"                 */
    const float *audio; /* mono samples or NULL                       */
    size_t audio_count;
    int audio_rate; /* Hz                                         */
} fg_video_opts;

enum {
    FG_VIDEO_OK = 0,
    FG_VIDEO_EINVAL = -1,
    FG_VIDEO_ENOFFMPEG = -2,
    FG_VIDEO_EIO = -3,
    FG_VIDEO_ECANCELED = -4,
    FG_VIDEO_EFRAME = -5
};

/* Find `name` in $PATH like execvp would; writes the full path.  Returns 0,
 * or -1 when it is not there (or PATH is unset). */
int fg_video_find_program(const char *name, char *out, size_t out_size);

/* Encode opts->frames frames into the open regular file out_fd (ffmpeg
 * reaches it as /proc/self/fd/N; the descriptor is not closed); `path`
 * names it in messages.  The audio and ffmpeg's log go to unnamed scratch
 * files in $TMPDIR, so nothing else is created.  ffmpeg dies with the
 * calling process.  Returns FG_VIDEO_OK or a negative code with a message
 * in err:
 *   FG_VIDEO_ENOFFMPEG  ffmpeg is not on PATH,
 *   FG_VIDEO_EINVAL     bad options,
 *   FG_VIDEO_EIO        ffmpeg failed (its last error line is quoted),
 *   FG_VIDEO_EFRAME     the frame callback failed (its message),
 *   FG_VIDEO_ECANCELED  progress asked to stop. */
int fg_video_encode_fd(int out_fd, const char *path, const fg_video_opts *o, fg_video_frame_fn frame, void *frame_ctx,
                       fg_video_progress_fn progress, void *progress_ctx, char *err, size_t err_size);
/* The same into `path`, created or truncated (atomic placement is the
 * caller's business). */
int fg_video_encode(const char *path, const fg_video_opts *o, fg_video_frame_fn frame, void *frame_ctx,
                    fg_video_progress_fn progress, void *progress_ctx, char *err, size_t err_size);

#endif
