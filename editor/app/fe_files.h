/*
 * fe_files.h — files: open, save (atomic, through the model), save as,
 * revert, new; a path prompt with Tab completion and the recent files
 * (kept in $XDG_CONFIG_HOME/facegraph/recent, ~/.config when unset); the
 * question asked before unsaved changes would be lost; the offer to
 * restore a recovery file left by a session that did not quit cleanly.
 */
#ifndef FE_FILES_H
#define FE_FILES_H

#include <SDL.h>

#include "fe_app.h"

struct fe_files *fe_files_new(void);
void fe_files_free(struct fe_files *f);

/* Replace the document by the file at path (no question asked: see
 * fe_files_request).  On failure the current document stays, the reasons
 * go to the error list and the status line; -1.  At start-up a file that
 * does not open leaves an empty document, so `startup` is 1 there. */
int fe_files_open(fe_app *app, const char *path, int startup);
/* An empty untitled document. */
void fe_files_new_doc(fe_app *app);
/* Save to the document's path; an untitled one opens the save-as prompt
 * (returns 1 then).  0 saved, -1 failed (the reason shown). */
int fe_files_save(fe_app *app);
int fe_files_save_as(fe_app *app, const char *path);

/* Ask before an action that drops unsaved changes: quit, open path, new,
 * revert.  Unmodified documents act at once. */
enum fe_files_action { FE_ACT_NONE, FE_ACT_QUIT, FE_ACT_OPEN, FE_ACT_NEW, FE_ACT_REVERT, FE_ACT_RESTORE };
void fe_files_request(fe_app *app, enum fe_files_action action, const char *path);
/* 1 while a question (modal) is up: the rest of the window takes no input. */
int fe_files_modal_open(const fe_app *app);
/* Keys while the question is up (D: Discard). */
void fe_files_modal_key(fe_app *app, const SDL_Event *e);
/* Called every frame: shows the question and acts on the answer. */
void fe_files_modal(fe_app *app);
/* After opening, offer a recovery file left for the document, if any. */
void fe_files_offer_recovery(fe_app *app);

/* The path prompt (Ctrl+O open, Ctrl+Shift+S save as). */
void fe_files_prompt_open(fe_app *app);
void fe_files_prompt_save_as(fe_app *app);
int fe_files_prompt_is_open(const fe_app *app);
int fe_files_event(fe_app *app, const SDL_Event *e);
void fe_files_draw(fe_app *app);

/* Recent files, newest first. */
size_t fe_files_recent_count(const fe_app *app);
const char *fe_files_recent(const fe_app *app, size_t i);
/* The recent-files file, malloc'ed (NULL without $XDG_CONFIG_HOME/$HOME). */
char *fe_files_recent_path(void);

/* Tab completion of a path typed so far: the longest unambiguous
 * extension (a "/" after a single folder), malloc'ed; a copy of typed
 * when nothing extends it. */
char *fe_path_complete(const char *typed);

/* The window title: "name — facegraph-editor", "*" when modified. */
void fe_files_update_title(fe_app *app);

#endif
