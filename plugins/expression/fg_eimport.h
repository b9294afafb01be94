/* fg_eimport — `facegraph db import`: real captures into a database.
 *
 *   facegraph db import --db FILE [--fps F] [--lost NAME,...] TAKE...
 *   TAKE = EMOTION:SENTENCE:MARKERS[:ALIGNMENT]
 * MARKERS is a C3D file (fg_c3d.h) or a CSV track (header
 * frame,time,<name>_x,<name>_y,<name>_z,...; millimetres).  Labels map to
 * the capture layout's names (fg_capture_layout.h).  ALIGNMENT is a
 * TextGrid or JSON phoneme list (fg_alignment_read); without one the
 * sentence is synthesized and its TTS timing scaled to the take.
 * Decisions: a layout marker absent from the file is an error unless it is
 * one the layout flags lost (or named with --lost); a missing (NaN, C3D
 * invalid-residual) sample of a used marker is an error naming file,
 * marker and frame — gaps are not silently invented.  The file is created
 * if missing; every take is added in one transaction. */
#ifndef FG_EIMPORT_H
#define FG_EIMPORT_H
#include <facegraph/plugin.h>

#include "fg_eutil.h"

int fg_eimport_main(int argc, char **argv, const fg_host *h, fg_eerr *err);

#endif
