/*
 * fe_recovery.h — autosave for crashes.  While the document has unsaved
 * changes its text is written every few seconds, atomically, to a
 * recovery file: "<graph>.recovery" beside the graph file, or
 * $XDG_STATE_HOME/facegraph/untitled.recovery (~/.local/state when unset)
 * for an untitled document.  On the next start fe_recovery_find says
 * whether there is one to offer; it is removed on save and clean quit.
 * Plain C, no SDL.
 */
#ifndef FE_RECOVERY_H
#define FE_RECOVERY_H

#include "fe_doc.h"

#define FE_RECOVERY_INTERVAL 3.0 /* seconds between writes while modified */

typedef struct fe_recovery fe_recovery;

/* The recovery file of a graph path (NULL: untitled), malloc'ed. */
char *fe_recovery_path(const char *graph_path);
/* The recovery file left for graph_path (NULL: untitled) by a session that
 * did not quit cleanly, malloc'ed; NULL when there is none. */
char *fe_recovery_find(const char *graph_path);
/* Load a recovery file into doc (fe_doc_set_text): the doc keeps its path
 * and is modified.  -1 with a diagnostic naming the file. */
int fe_recovery_restore(fe_doc *doc, const char *recovery_path, fg_diags *d);
/* Write doc's text now to its recovery file; -1 with a diagnostic. */
int fe_recovery_write(const fe_doc *doc, fg_diags *d);
/* Remove the recovery file of graph_path (NULL: untitled), if any. */
void fe_recovery_remove(const char *graph_path);

/* The autosave timer.  interval <= 0: FE_RECOVERY_INTERVAL. */
fe_recovery *fe_recovery_new(double interval);
/* Call often (every frame) with a monotonic clock in seconds: writes when
 * the doc is modified, changed since the last write and the interval has
 * passed; removes the file when the doc is no longer modified or moved to
 * another path.  Returns 1 when it wrote, 0 when not, -1 on a write error
 * (with a diagnostic, once per error). */
int fe_recovery_tick(fe_recovery *r, const fe_doc *doc, double now, fg_diags *d);
/* Clean quit: remove the file written for the doc. */
void fe_recovery_quit(fe_recovery *r, const fe_doc *doc);
void fe_recovery_free(fe_recovery *r);

#endif
