/* fg_c3d — read the labelled 3-D marker trajectories of a C3D file (the
 * format VICON and most optical capture systems write; c3d.org).
 *
 * Read: the header block (first 3-D frame, last frame, scale), the
 * parameter section (POINT:USED, POINT:LABELS (+ LABELS2..), POINT:RATE,
 * POINT:SCALE, POINT:UNITS, POINT:DATA_START, ANALOG:USED/RATE to skip the
 * analog samples) and the 3-D data, integer (scaled) or float, from
 * Intel, DEC or MIPS processors.  A sample whose residual word is negative
 * (the C3D "invalid point" flag) or with a NaN coordinate comes back as
 * NaN.  Units: metres and centimetres are converted to millimetres.
 *
 * Every offset and count is checked against the file size: a truncated or
 * corrupted file gives an error naming the file and what was wrong, never
 * a read past the buffer.  The take must keep to the bounds of fg_tracks.h
 * (rate, frames, duration; a valid sample's coordinates, else an error
 * naming the frame and marker); POINT:USED and POINT:DATA_START must be
 * whole numbers in range. */
#ifndef FG_C3D_H
#define FG_C3D_H
#include <stddef.h>

#include "fg_eutil.h"

typedef struct fg_c3d {
    size_t points; /* markers                                       */
    size_t frames;
    double rate;        /* frames per second                             */
    char (*labels)[32]; /* points labels, trimmed                        */
    float *xyz;         /* frames × points × 3, mm, NaN = invalid sample */
} fg_c3d;

int fg_c3d_read(const char *path, fg_c3d *out, char *err, size_t err_len);
/* The same on a file's bytes already in memory; `path` names it in errors. */
int fg_c3d_parse(const unsigned char *buf, size_t n, const char *path, fg_c3d *out, char *err, size_t err_len);
void fg_c3d_free(fg_c3d *c);

#endif
