/*
 * fe_history.h — undo/redo by snapshots of the document text (like
 * Blender's memfile undo): undo and redo give the document back byte for
 * byte.  One step per gesture: fe_history_begin before the first edit of a
 * gesture (a whole slider drag, one wire drag, one layout split),
 * fe_history_end after the last.  Begin/end pairs nest; only the outermost
 * pair makes a step, and a gesture that changed nothing makes none.
 * Plain C, no SDL.
 */
#ifndef FE_HISTORY_H
#define FE_HISTORY_H

#include <stddef.h>

#include "fe_doc.h"

typedef struct fe_history fe_history;

/* Keeps at most max_steps undo steps (0: 200) and drops the oldest beyond
 * that or beyond 64 MiB of snapshots. */
fe_history *fe_history_new(size_t max_steps);
void fe_history_free(fe_history *h);
/* Forget every step (after opening another file). */
void fe_history_clear(fe_history *h);

/* label (copied) names the step in the menu: "Undo <label>". */
void fe_history_begin(fe_history *h, const fe_doc *doc, const char *label);
/* Records a step when the document text differs from the one at begin;
 * clears the redo steps then.  Returns 1 when a step was recorded. */
int fe_history_end(fe_history *h, const fe_doc *doc);
/* Ends the gesture putting the document back as it was at begin (an
 * Escape during a drag); no step. */
void fe_history_cancel(fe_history *h, fe_doc *doc);
int fe_history_in_gesture(const fe_history *h);

/* 0, or -1 when there is nothing to undo/redo (or inside a gesture). */
int fe_history_undo(fe_history *h, fe_doc *doc);
int fe_history_redo(fe_history *h, fe_doc *doc);
int fe_history_can_undo(const fe_history *h);
int fe_history_can_redo(const fe_history *h);
/* Label of the step undo/redo would apply, or NULL. */
const char *fe_history_undo_label(const fe_history *h);
const char *fe_history_redo_label(const fe_history *h);
size_t fe_history_undo_count(const fe_history *h);
size_t fe_history_bytes(const fe_history *h); /* memory held by snapshots */

#endif
