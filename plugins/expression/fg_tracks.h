/* fg_tracks — labelled 3-D marker tracks of one capture take, as read from
 * a C3D file (fg_c3d.h) or a CSV track, and the bounds every take must keep
 * to before `db import` resamples it into a database.
 *
 * CSV: a header `time,<name>_x,<name>_y,<name>_z,...` (time in seconds,
 * coordinates in millimetres; other columns such as `frame` are ignored),
 * then one row per frame with exactly as many cells as the header; an
 * empty cell or `nan` is a missing sample.  Errors name FILE:ROW and the
 * column.
 *
 * Bounds (a cell or sample outside them is refused where it is read, not
 * clamped): every present coordinate finite and within ±FG_TRACKS_MAX_MM
 * (100 m: a face is captured within a few metres of the origin, and a
 * value beyond that is a corrupt or mis-scaled file); a rate of
 * FG_TRACKS_MIN_RATE..FG_TRACKS_MAX_RATE frames per second; at least
 * FG_TRACKS_MIN_FRAMES frames (a take needs a first and a last frame to be
 * resampled) and at most FG_TRACKS_MAX_SECONDS seconds (one recorded line:
 * this bounds the memory of the take at any database rate). */
#ifndef FG_TRACKS_H
#define FG_TRACKS_H
#include <stddef.h>
#include <stdio.h>

#include "fg_eutil.h"

#define FG_TRACKS_MAX_MM 1e5
#define FG_TRACKS_MIN_RATE 10.0
#define FG_TRACKS_MAX_RATE 10000.0
#define FG_TRACKS_MAX_POINTS 100000 /* markers, as C3D's POINT:USED */
#define FG_TRACKS_MIN_FRAMES 2
#define FG_TRACKS_MAX_SECONDS 120.0
/* The most frames a take within the bounds can have. */
#define FG_TRACKS_MAX_FRAMES ((size_t)(FG_TRACKS_MAX_SECONDS * FG_TRACKS_MAX_RATE) + 1)

typedef struct fg_tracks {
    size_t points, frames;
    double rate;        /* frames per second                 */
    char (*labels)[32]; /* points labels                     */
    float *xyz;         /* frames × points × 3 mm, NaN = missing */
} fg_tracks;

/* Open a capture file for reading: a regular file only (a FIFO or device
 * would hang or never end), with the error set otherwise. */
FILE *fg_tracks_open(const char *path, char *err, size_t err_len);
/* Read a .c3d or .csv file (by its extension). */
int fg_tracks_read(const char *path, fg_tracks *t, char *err, size_t err_len);
/* Read a CSV track from an open stream; `path` names it in errors. */
int fg_tracks_read_csv(FILE *f, const char *path, fg_tracks *t, char *err, size_t err_len);
/* The rate and duration bounds, shared by both formats (error names `path`). */
int fg_tracks_check_timing(const char *path, size_t frames, double rate, char *err, size_t err_len);
void fg_tracks_free(fg_tracks *t);

#endif
