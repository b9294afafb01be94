/* fg_eimport — `facegraph db import`: real captures into a database.
 *
 *   facegraph db import --db FILE [--fps F] [--lost NAME,...] TAKE...
 *   TAKE = EMOTION:SENTENCE:MARKERS[:ALIGNMENT]
 * MARKERS is a C3D file (fg_c3d.h: labelled markers, any frame rate, mm/cm/m)
 * or a CSV track (header time,<name>_x,<name>_y,<name>_z,... in seconds and
 * millimetres; a `frame` column may be there too; empty or nan = missing).
 * Labels map to the capture layout's names (fg_capture_layout.h), exactly
 * or ignoring case; other labels are ignored.  Every take is resampled to
 * the database's rate (--fps when creating it, default 100).  ALIGNMENT is
 * a TextGrid or JSON phoneme list (fg_alignment_read); without one the
 * sentence is synthesized and its TTS timing stretched onto the take.
 * The sentence may hold colons: the fields are split from both ends.
 * Decisions: a layout marker absent from the file is an error unless the
 * layout flags it lost (or --lost names it when the database is created);
 * a missing (NaN, C3D invalid-residual) sample of a used marker is an
 * error naming file, marker and frame — gaps are not silently invented.
 * Samples and rates outside the bounds of fg_tracks.h (coordinates within
 * ±1e5 mm, 10..10000 fps, 2 frames to 120 s; CSV rows exactly as wide as
 * the header) are refused where they are read; a take must also give at
 * least 2 frames at the database's rate.
 * The file is created if missing; every take is added in one transaction
 * (a failure adds none), and a previous build is cleared as stale. */
#ifndef FG_EIMPORT_H
#define FG_EIMPORT_H
#include <facegraph/plugin.h>

#include "fg_eutil.h"

int fg_eimport_main(int argc, char **argv, const fg_host *h, char *err, size_t err_len);

#endif
