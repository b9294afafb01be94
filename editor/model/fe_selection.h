/*
 * fe_selection.h — a set of node ids, in the order they were added (the
 * last one added is the "active" node the params panel shows).  Ids are
 * copied.  Plain C, no SDL.
 */
#ifndef FE_SELECTION_H
#define FE_SELECTION_H

#include <stddef.h>

#include "fe_doc.h"

typedef struct fe_selection fe_selection;

fe_selection *fe_selection_new(void);
void fe_selection_free(fe_selection *s);
void fe_selection_clear(fe_selection *s);
/* Adding an id already there makes it the active one. */
int fe_selection_add(fe_selection *s, const char *id);
void fe_selection_remove(fe_selection *s, const char *id);
void fe_selection_toggle(fe_selection *s, const char *id);
int fe_selection_has(const fe_selection *s, const char *id);
size_t fe_selection_count(const fe_selection *s);
const char *fe_selection_at(const fe_selection *s, size_t i);
/* The ids as an array (for fe_doc_remove_nodes, fe_doc_copy, ...);
 * valid until the selection changes. */
const char *const *fe_selection_ids(const fe_selection *s);
/* The last added id, or NULL. */
const char *fe_selection_active(const fe_selection *s);
/* Drop ids no longer in doc (after undo, redo, remove). */
void fe_selection_prune(fe_selection *s, const fe_doc *doc);

#endif
